// The explorer page: one state (pagestate.js) drives every view. This module starts the wasm
// core and the workers, builds the views, and commits each new state: the controls
// (controls.js), the URL and the share field (pagestate.js, share.js), the layout, and the
// views (renderers.js, the page's and the element's, which redo what changed; the runs of a Fig. 4
// or 6 preset beside the animated one). Text from the URL or an input is only ever put on the page
// with textContent or as an input's value.
import * as core from './pkg/linkfish.js';
import { usePalette } from './colors.js';
import { bindControls, clearErrors, errorSlot, showError, showErrors, showUrlErrors, syncControls } from './controls.js';
import { BUILD, wasmModule } from './env.js';
import { runLabel } from './describe.js';
import { $, afterPaint, debounce, h, messageOf, uniform } from './format.js';
import { firstMapOnThisThread } from './mapview.js';
import { compareKey, newPage, propose, queryOf, urlFor, writeUrl } from './pagestate.js';
import { Cancelled } from './pool.js';
import { RENDERERS, StateResults } from './renderers.js';
import { SharedPool, workerCount } from './scheduler.js';
import { bindShare, say, updateShare } from './share.js';
import { buildView, pageFrame } from './viewparts.js';

const sameList = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);

/**
 * Applies a validated state: controls, URL, the map, then the views that depend on what changed.
 * `mapFirst` (the page's first state, `mapFirst()` building the other views): the map is drawn
 * and painted before the other views are built and given the state; the returned promise
 * settles once they have it.
 */
function commit(page, next, { source = null, url = true, mapFirst = null } = {}) {
  page.state = next;
  if (next.k.length) page.lastK = next.k[0];
  syncControls(page, source);
  if (url) writeUrl(page);
  updateShare(page);
  applyLayout(page);
  // The map first: its work starts in the workers while this thread finds the verdict.
  page.views.map.update(next);
  if (!mapFirst) return commitViews(page);
  return afterPaint().then(() => {
    mapFirst();
    applyLayout(page);
    // Whatever state is current by then.
    commitViews(page);
  });
}

/** Gives the views but the map the current state (each redoes what changed); a new run's comparisons. */
function commitViews(page) {
  const state = page.state;
  for (const [name, r] of Object.entries(page.views)) if (name !== 'map') r.update(state);
  const run = page.results.compute('simulation', state);
  if (run !== page.compared) {
    page.compared = run;
    run.then(() => runComparisons(page, page.state), () => {});
  }
  document.body.dataset.state = queryOf(page);
}

/** The other runs of the active Fig. 4 or 6 preset, for the energy plot. */
async function runComparisons(page, s) {
  const { comparer } = page;
  if (!page.compare || page.compare.key !== compareKey(s) || !uniform(s.k)) {
    page.compare = null;
    comparer.cancel();
    return;
  }
  const args = core.stateRequests(s).simulation;
  const list = [];
  try {
    for (const k of page.compare.ks.filter((k) => k !== s.k[0])) {
      const other = await comparer.run('simulate', { ...args, k });
      if (s !== page.state) return;
      // The verdict of the run's own model (the state's fluid fields).
      const verdict = core.eigen({ ...core.stateRequests(s).eigen, k }).verdict;
      list.push({ label: runLabel({ ...s, k: [k] }, verdict), k, t: other.t, kineticEnergy: other.kineticEnergy });
    }
  } catch (err) {
    if (!(err instanceof Cancelled)) say(`The comparison runs failed: ${messageOf(err)}`);
    return;
  }
  list.sort((a, b) => a.k - b.k);
  page.views.energy.view.setComparisons(list);
}

/** Proposes changes from a control; shows the errors next to it or commits. */
function apply(page, changes, { source = null, keys = Object.keys(changes), inputs = [] } = {}) {
  let result;
  try {
    result = propose(page, changes);
  } catch (err) {
    showErrors(keys.map((field) => ({ field, message: messageOf(err) })), { inputs });
    return false;
  }
  clearErrors(keys);
  for (const input of inputs) input.removeAttribute('aria-invalid');
  if (result.errors.length) {
    const general = showErrors(result.errors, { inputs });
    if (general.length) showUrlErrors(general, 'Not applied; the last good state stays on screen:');
    return false;
  }
  $('url-errors').hidden = true;
  commit(page, result.state, { source });
  return true;
}

function applyPreset(page, p) {
  const { state } = page;
  const params = new URLSearchParams(p.query);
  if (!sameList(state.views, page.defaults.defaultViews)) params.set('views', state.views.join(','));
  if (state.embed) params.set('embed', '');
  const { state: next, errors } = core.parseState(params.toString());
  if (errors.length) {
    showUrlErrors(errors, 'The preset was not applied:');
    return;
  }
  clearErrors(page.defaults.keys);
  $('url-errors').hidden = true;
  page.compare = p.compare ? { ks: p.compare, key: compareKey(next) } : null;
  // The comparisons, even of the run already shown.
  page.compared = null;
  commit(page, next);
  say(`${p.figure}: ${p.label}.`);
}

function applyLayout(page) {
  const { state, defaults } = page;
  document.body.classList.toggle('embed', Boolean(state.embed));
  $('views').classList.toggle('views-all', defaults.defaultViews.every((v) => state.views.includes(v)));
  for (const view of defaults.views) {
    const el = document.querySelector(`[data-view="${view}"]`);
    if (el) el.hidden = !state.views.includes(view);
  }
  $('energy-hint').hidden = !state.views.includes('animation');
  // (Not built yet while the page's first map is drawn: see main.)
  page.views.limit?.view.setActive(state.views.includes('limit'));
  $('open-full').href = urlFor(page, { embed: false });
}

/**
 * What the page does when a view's computation starts, is drawn or failed, or a point is
 * picked (renderers.js), for the page `pageOf()`: data-map-ready is "1" once the first full map
 * of the current N and ranges is drawn (removed while a new one is computed), data-limit-ready
 * the long-chains view's; data-sim-ready once a run is drawn.
 */
function pageHost(pageOf) {
  let computation = 0;
  return {
    busy(view) {
      if (view === 'limit') delete document.body.dataset.limitReady;
      if (view !== 'map') return;
      computation++;
      delete document.body.dataset.mapReady;
    },
    drawn(view) {
      if (view === 'animation') document.body.dataset.simReady = '1';
      if (view === 'limit') document.body.dataset.limitReady = '1';
      if (view !== 'map') return;
      // The plot draws in a microtask queued before this one (uPlot's commit): the map is on
      // the canvas when the mark and the attribute are set (unless a new map was asked for).
      const current = computation;
      queueMicrotask(() => {
        if (current !== computation) return;
        if (!performance.getEntriesByName('linkfish:map-ready').length) performance.mark('linkfish:map-ready');
        document.body.dataset.mapReady = '1';
      });
    },
    failed() {},
    pick: (changesOf) => pageOf().apply(changesOf(pageOf().state)),
  };
}

/** The views of the page but the map, on their sections' elements (`parts`), linked to one another. */
function buildViews(page, parts, host) {
  const { views } = page;
  // One time input a snapshot, labelled by the core's time of it (0, T/3, ...).
  const snapInputs = page.defaults.snapshotLabels.map((label, j) => h('input', { class: 'snap-time', type: 'text', inputmode: 'decimal', spellcheck: 'false', 'aria-label': `snapshot ${j + 1} time (empty: ${label})`, 'aria-describedby': 'err-snap' }));
  $('snap-times').append(...snapInputs);
  const extra = {
    animation: {
      onTime: (t) => views.energy?.view.setCursor(t),
      // While the body moves, one core stays free for drawing it.
      onPlaying: (playing) => page.pool.keepFree(playing ? 1 : 0),
    },
    energy: {
      onSeek: (t) => {
        views.animation.view.pause();
        views.animation.view.seekTime(t);
      },
    },
    snapshots: { inputs: snapInputs },
  };
  const ctx = { core, pool: page.pool, results: page.results, defaults: page.defaults, host, page: true };
  for (const [name, viewParts] of Object.entries(parts)) {
    // The verdict line is index.html's (it says what loads until the core has started).
    if (name !== 'map') views[name] = RENDERERS[name](name === 'verdict' ? $('verdict') : null, { ...ctx, parts: viewParts, extra: extra[name] });
  }
}

/**
 * Starts the page. Its start-up sets performance marks `linkfish:NAME` (read by
 * bench/page.mjs): `modules` (every module evaluated), `map-view` (the map's view built, while
 * the wasm compiles), `compiled` (the wasm), `instantiated`, `map-start` and `map-computed`
 * (the first map on this thread, www/mapview.js), `map-ready` (the first complete map drawn
 * on the plot's canvas), `views` (the other
 * views built and the controls bound, once the map is painted), `committed` (the first state
 * applied) and `ready`.
 */
async function main() {
  performance.mark('linkfish:modules');
  // One pool of workers for everything (the map, the sweep, the runs, the long-chains view);
  // each user is a client whose cancelling stops only its own work. The workers get the
  // compiled module (none of them compiles the wasm again). They start loading once it is
  // compiled if the first map needs them, else once it is drawn: a first map computed on this
  // thread has the cores to itself. While the wasm compiles, the map's view is built.
  const workers = workerCount();
  const pool = new SharedPool(null, workers);
  let page = null;
  // Every view's elements at once (the page's layout is final before the first map is drawn).
  const parts = { verdict: null };
  for (const section of document.querySelectorAll('section[data-view]')) {
    parts[section.dataset.view] = buildView(section.dataset.view, pageFrame(section), { page: true });
  }
  const host = pageHost(() => page);
  // The page's map calls the core only once given a state.
  const map = RENDERERS.map(null, { core, pool, host, page: true, parts: parts.map });
  performance.mark('linkfish:map-view');
  const module = await wasmModule();
  performance.mark('linkfish:compiled');
  core.initSync({ module });
  pool.setWasm(module);
  performance.mark('linkfish:instantiated');
  const { state: initial, errors } = core.parseState(location.search);
  if (!firstMapOnThisThread(initial)) pool.warm();
  page = newPage(core);
  usePalette(page.defaults, document.documentElement);
  page.views.map = map;
  page.apply = (changes, opts) => apply(page, changes, opts);
  page.applyPreset = (p) => applyPreset(page, p);
  const { limits } = page;
  $('version').textContent = `${core.version()} (${BUILD === 'site' ? 'static site' : 'single file'})`;
  $('slider-n').max = String(limits.maxLinksPage);
  $('n-hint').textContent = `1 to ${limits.maxLinksPage}`;
  $('b-hint').textContent = `${limits.bMin} to ${limits.bMax}`;
  // The core's added-mass models, the paper's first.
  $('in-hydro').replaceChildren(...page.defaults.hydros.map(([name, summary]) => h('option', { value: name }, `${name} (${summary})`)));

  page.pool = pool;
  page.results = new StateResults(core, pool, { sweep: 60, simulation: 200 });
  page.comparer = pool.client();

  showUrlErrors(errors);
  // The first map is drawn and painted before the other views are built and the controls
  // bound (nothing on the page answers a control before data-ready anyway).
  const buildTheRest = () => {
    buildViews(page, parts, host);
    bindControls(page);
    bindShare(page);
    performance.mark('linkfish:views');
  };
  await commit(page, initial, { url: errors.length === 0 && location.search.length > 1, mapFirst: buildTheRest });
  performance.mark('linkfish:committed');
  pool.warm();
  // Each rejected value of the link next to its control (the control shows the default).
  for (const e of errors) {
    const slot = errorSlot(e.field);
    if (slot) showError(slot, `From the link: ${e.message}`);
  }

  // Back and forward: the state of that history entry.
  window.addEventListener('popstate', () => {
    const { state: next, errors } = core.parseState(location.search);
    showUrlErrors(errors);
    commit(page, next, { url: false });
  });

  const views = Object.values(page.views);
  new ResizeObserver(debounce(() => views.forEach((v) => v.resize()), 120)).observe($('views'));
  matchMedia('(prefers-color-scheme: dark)').addEventListener('change', () => {
    views.forEach((v) => v.rebuild());
    page.views.map.update(page.state);
    page.views.limit.update(page.state);
  });

  const [limit, eigen] = ['limit', 'eigen'].map((name) => page.views[name].view);
  const mapView = map.view;
  // Where the element has them, the read-outs are the renderers' probes (renderers.js).
  window.linkfishDebug = {
    state: () => JSON.parse(JSON.stringify(page.state)),
    presets: () => JSON.parse(JSON.stringify(page.presets)),
    query: () => queryOf(page),
    palette: page.defaults.palette,
    mapCanvas: () => map.canvases()[0],
    mapPixel: map.probe.pixelOf,
    // The map on screen: its cell centres and verdict codes.
    mapLevel: () => {
      const l = mapView.render.level;
      return l && { nb: l.nb, nk: l.nk, b: Array.from(l.b), k: Array.from(l.k), verdict: Array.from(l.verdict) };
    },
    // The finest grid worth computing on the plot as it is (MapRenderer.fullGrid).
    mapWant: () => mapView.render.fullGrid(),
    // The drawn edges' tracks: the b of their first and last boundary columns and where their
    // ends in b were located (MapView.locateTrackEnds).
    mapEdges: () => mapView.render.tracks.map((t) => ({ firstB: t.points[0].b, lastB: t.points[t.points.length - 1].b, capStart: t.capStart ?? null, capEnd: t.capEnd ?? null })),
    limit: page.views.limit.probe.limit,
    // The stable intervals the eigenvalue view shades along k (the core's interval search).
    eigenBands: () => eigen.bands.map((band) => band.slice()),
    limitPixel: (b, kappa) => {
      const u = limit.u;
      const r = u.over.getBoundingClientRect();
      return { x: r.left + u.valToPos(b, 'x'), y: r.top + u.valToPos(kappa, 'y') };
    },
    animation: page.views.animation.probe.animation,
    workers,
    build: BUILD,
  };
  performance.mark('linkfish:ready');
  document.body.dataset.ready = '1';
}

main().catch((err) => {
  console.error(err);
  const box = $('load-error');
  box.textContent = `Error: ${messageOf(err)}`;
  box.hidden = false;
  document.body.dataset.ready = 'error';
});
