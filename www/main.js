// The explorer page: one state (pagestate.js) drives every view. This module starts the wasm
// core and the workers, builds the views, and commits each new state: the controls
// (controls.js), the URL and the share field (pagestate.js, share.js), the layout, and the
// views that depend on what changed (the map's scheduler mapview.js, compute.js for the
// verdict, the sweep and the run). Text from the URL or an input is only ever put on the page
// with textContent or as an input's value.
import * as core from './pkg/linkfish.js';
import { AnimationView } from './animview.js';
import { usePalette } from './colors.js';
import { scheduleSimulation, scheduleSweep, updateVerdict } from './compute.js';
import { bindControls, clearErrors, errorSlot, showErrors, showUrlErrors, syncControls } from './controls.js';
import { changed } from './describe.js';
import { EigenView } from './eigenview.js';
import { EnergyView } from './energyview.js';
import { BUILD, wasmModule } from './env.js';
import { $, afterPaint, debounce, h, messageOf } from './format.js';
import { LimitView } from './limitview.js';
import { firstMapOnThisThread, MapView } from './mapview.js';
import { compareKey, newPage, propose, queryOf, urlFor, writeUrl } from './pagestate.js';
import { Progress } from './progress.js';
import { SharedPool, workerCount } from './scheduler.js';
import { bindShare, say, updateShare } from './share.js';
import { SnapshotView } from './snapview.js';
import { buildView } from './viewparts.js';

const sameList = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);

/**
 * Applies a validated state: controls, URL, the map, then the views that depend on what changed.
 * `mapFirst` (the page's first state, `mapFirst()` building the other views): the map is drawn
 * and painted before the other views are built and given the state; the returned promise
 * settles once they have it.
 */
function commit(page, next, { source = null, url = true, mapFirst = null } = {}) {
  const prev = page.state;
  page.state = next;
  if (next.k.length) page.lastK = next.k[0];
  syncControls(page, source);
  if (url) writeUrl(page);
  updateShare(page);
  applyLayout(page);
  // The map first: its work starts in the workers while this thread finds the verdict.
  page.views.map.setState(next);
  if (!mapFirst) return commitViews(page, prev);
  return afterPaint().then(() => {
    mapFirst();
    applyLayout(page);
    // Whatever state is current by then.
    commitViews(page, null);
  });
}

/** Gives the views but the map the current state, those that depend on what changed since `prev`. */
function commitViews(page, prev) {
  const state = page.state;
  const { limit, eigen } = page.views;
  if (changed(core, prev, state, 'eigen')) updateVerdict(page);
  limit.setState(state);
  eigen.setK(core.kMark(state) ?? NaN);
  if (changed(core, prev, state, 'sweep')) scheduleSweep(page);
  if (changed(core, prev, state, 'simulation')) scheduleSimulation(page);
  document.body.dataset.state = queryOf(page);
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
  commit(page, next);
  if (page.compare) scheduleSimulation(page);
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
  page.views.limit?.setActive(state.views.includes('limit'));
  $('open-full').href = urlFor(page, { embed: false });
}

/** Applies the URL keys of a point picked on a view (the core's mapPick or limitPick). */
function pick(page, changes) {
  page.apply(changes, { keys: Object.keys(changes) });
}

/**
 * The map view, on its elements, of the page `pageOf()` (built first, while the wasm compiles:
 * the page's first map needs nothing else; it calls the core only once given a state).
 */
function buildMap(pageOf, pool, parts) {
  let computation = 0;
  return new MapView({
    ...parts,
    pool: pool.client(),
    core,
    onPick: (b, k, bStep, kStep) => pick(pageOf(), core.mapPick(pageOf().state, b, k, bStep, kStep)),
    // data-map-ready: "1" once the first full map of the current N and ranges is drawn;
    // removed while a new one is being computed.
    onStart: () => {
      computation++;
      delete document.body.dataset.mapReady;
    },
    // The plot draws in a microtask queued before this one (uPlot's commit): the map is on
    // the canvas when the mark and the attribute are set (unless a new map was asked for).
    onReady: () => {
      const current = computation;
      queueMicrotask(() => {
        if (current !== computation) return;
        if (!performance.getEntriesByName('linkfish:map-ready').length) performance.mark('linkfish:map-ready');
        document.body.dataset.mapReady = '1';
      });
    },
  });
}

/** The other views of the page, on their elements (`parts`, by view). */
function buildViews(page, parts) {
  const pool = page.runners.pool;
  const views = page.views;
  views.limit = new LimitView({
    ...parts.limit,
    runner: page.runners.limiter,
    core,
    // A click sets b and the uniform k = kappa k_ref(N) of the current N.
    onPick: (b, kappa) => pick(page, core.limitPick(page.state, b, kappa)),
  });
  views.eigen = new EigenView(parts.eigen);
  views.animation = new AnimationView({
    ...parts.animation,
    onTime: (t) => views.energy?.setCursor(t),
    // While the body moves, one core stays free for drawing it.
    onPlaying: (playing) => pool.keepFree(playing ? 1 : 0),
  });
  views.energy = new EnergyView({
    ...parts.energy,
    onSeek: (t) => {
      views.animation.pause();
      views.animation.seekTime(t);
    },
  });
  // One time input a snapshot, labelled by the core's time of it (0, T/3, ...).
  const snapInputs = page.defaults.snapshotLabels.map((label, j) => h('input', { class: 'snap-time', type: 'text', inputmode: 'decimal', spellcheck: 'false', 'aria-label': `snapshot ${j + 1} time (empty: ${label})`, 'aria-describedby': 'err-snap' }));
  $('snap-times').append(...snapInputs);
  views.snapshots = new SnapshotView({ canvas: parts.snapshots.canvas, inputs: snapInputs, nearest: (times, t) => core.nearestSample(times, t) });
  views.animation.setRate(Number(parts.animation.rate.value));
  page.progress = {
    sweep: new Progress(parts.eigen.statusEl, 'Progress of the eigenvalue sweep'),
    simulation: new Progress(parts.animation.statusEl, 'Progress of the simulation'),
  };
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
  const parts = {};
  for (const section of document.querySelectorAll('section[data-view]')) {
    parts[section.dataset.view] = buildView(section.dataset.view, section.querySelector('.view-body'), { page: true });
  }
  const mapView = buildMap(() => page, pool, parts.map);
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
  page.views.map = mapView;
  page.apply = (changes, opts) => apply(page, changes, opts);
  page.applyPreset = (p) => applyPreset(page, p);
  const { limits } = page;
  $('version').textContent = `${core.version()} (${BUILD === 'site' ? 'static site' : 'single file'})`;
  $('slider-n').max = String(limits.maxLinksPage);
  $('n-hint').textContent = `1 to ${limits.maxLinksPage}`;
  $('b-hint').textContent = `${limits.bMin} to ${limits.bMax}`;
  // The core's added-mass models, the paper's first.
  $('in-hydro').replaceChildren(...page.defaults.hydros.map(([name, summary]) => h('option', { value: name }, `${name} (${summary})`)));

  page.runners = { pool, sweeper: pool.client(), simulator: pool.client(), comparer: pool.client(), limiter: pool.client() };

  showUrlErrors(errors);
  // The first map is drawn and painted before the other views are built and the controls
  // bound (nothing on the page answers a control before data-ready anyway).
  const buildTheRest = () => {
    buildViews(page, parts);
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
    if (slot) {
      $(slot).textContent = `From the link: ${e.message}`;
      $(slot).hidden = false;
    }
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
    page.views.map.setState(page.state);
    page.views.limit.setState(page.state);
  });

  const { animation, limit, map } = page.views;
  window.linkfishDebug = {
    state: () => JSON.parse(JSON.stringify(page.state)),
    presets: () => JSON.parse(JSON.stringify(page.presets)),
    query: () => queryOf(page),
    palette: page.defaults.palette,
    mapCanvas: () => map.render.canvas(),
    mapPixel: (b, k) => map.render.pixelOf(b, k),
    // The map on screen: its cell centres and verdict codes.
    mapLevel: () => {
      const l = map.render.level;
      return l && { nb: l.nb, nk: l.nk, b: Array.from(l.b), k: Array.from(l.k), verdict: Array.from(l.verdict) };
    },
    // The drawn edges' tracks: the b of their first and last boundary columns and where their
    // ends in b were located (MapView.locateTrackEnds).
    mapEdges: () => map.render.tracks.map((t) => ({ firstB: t.points[0].b, lastB: t.points[t.points.length - 1].b, capStart: t.capStart ?? null, capEnd: t.capEnd ?? null })),
    limit: () => limit.summary(),
    // The stable intervals the eigenvalue view shades along k (the core's interval search).
    eigenBands: () => page.views.eigen.bands.map((band) => band.slice()),
    limitPixel: (b, kappa) => {
      const u = limit.u;
      const r = u.over.getBoundingClientRect();
      return { x: r.left + u.valToPos(b, 'x'), y: r.top + u.valToPos(kappa, 'y') };
    },
    animation: () => ({ time: animation.time, index: animation.index, playing: animation.playing, sampleTime: animation.run ? animation.run.t[animation.index] : null, centre: animation.centre() }),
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
