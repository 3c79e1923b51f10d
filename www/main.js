// The explorer page: one current state (N, b, k or per-joint k, theta0, speed, t_end, the map's
// ranges, the views shown) drives every view. The state travels in the URL query, parsed and
// validated by the wasm core (parseState / stateToQuery): a value typed in an input is checked
// the same way, by proposing a query to the core, so inputs, links and the CLI share one table
// of accepted ranges and one set of messages. Text from the URL or an input is only ever put
// on the page with textContent or as an input's value.
import * as core from './pkg/linkfish.js';
import { BUILD, wasmBytes } from './env.js';
import { describeParams, describePoint, describeRun, kArgs, runLabel, simulationArgs, sweepArgs, sweepStatus, verdictNodes } from './describe.js';
import { HUES } from './colors.js';
import { EigenView } from './eigenview.js';
import { LimitView } from './limitview.js';
import { downloadPng, downloadText } from './export.js';
import { $, fmt, h, mean, messageOf, roundTo, uniform } from './format.js';
import { MapView } from './mapview.js';
import { Cancelled, Latest, Pool } from './pool.js';
import { SimView } from './simview.js';

/** Which control shows the errors of each URL key. */
const ERROR_SLOT = {
  hydro: 'err-hydro',
  gap: 'err-gap',
  n: 'err-n',
  b: 'err-b',
  k: 'err-k',
  theta0: 'err-theta0',
  speed: 'err-speed',
  t: 'err-t',
  bmin: 'err-brange',
  bmax: 'err-brange',
  kmin: 'err-krange',
  kmax: 'err-krange',
  views: 'err-views',
};
const INPUT_OF = { hydro: 'in-hydro', gap: 'in-gap', n: 'in-n', b: 'in-b', k: 'in-k', theta0: 'in-theta0', speed: 'in-speed', t: 'in-t', bmin: 'in-bmin', bmax: 'in-bmax', kmin: 'in-kmin', kmax: 'in-kmax' };
const SLIDER_STEPS = 1000;
/** The gap the coupled toggle sets when the tips touch (the coupled model needs a gap). */
const COUPLED_GAP = 0.1;
/** The smallest b of the map's range the coupled toggle sets (smaller b: slow columns). */
const COUPLED_VIEW_B_MIN = 0.1;

let limits = null;
/** The core's defaults (`defaults()`: {state, views, defaultViews}) and the paper's presets. */
let defaults = null;
let presets = [];
let state = null;
let lastK = null;
let mapView;
let eigenView;
let limitView;
let limiter;
let simView;
let pool;
let sweeper;
let simulator;
let simTimer = 0;
let sweepTimer = 0;
let lastSpectrum = null;
let comparer;
/** The runs of a Fig. 4 or 6 preset, drawn together while only k differs: {ks, key}. */
let compare = null;
const compareKey = (s) => JSON.stringify([s.links, s.b, s.theta0, s.speed, s.tEnd]);

// ---------------------------------------------------------------------------------------------
// State and URL

function queryOf(s) {
  return core.stateToQuery(s);
}

/**
 * Proposes changes (URL keys to raw text; null deletes a key) on top of the current state.
 * Returns {state, errors} as parseState does; the current state is never modified.
 */
function propose(changes) {
  const params = new URLSearchParams(queryOf(state));
  for (const [key, value] of Object.entries(changes)) {
    if (value === null) params.delete(key);
    else params.set(key, value);
  }
  return core.parseState(params.toString());
}

function sameList(a, b) {
  return a.length === b.length && a.every((x, i) => x === b[i]);
}

/** The page's address for state `s` (stateToQuery's output is already safe in a URL). */
function urlFor(s, extra = {}) {
  const base = location.href.split(/[?#]/)[0];
  return `${base}?${queryOf({ ...s, ...extra })}`;
}

function writeUrl() {
  try {
    history.replaceState(null, '', `?${queryOf(state)}`);
  } catch {
    // Some file:// contexts refuse history changes; the "Copy link" field still has the link.
  }
  updateShare();
}

// ---------------------------------------------------------------------------------------------
// Errors next to controls

function clearErrors(keys) {
  for (const key of keys) {
    const slot = ERROR_SLOT[key];
    if (slot) {
      const el = $(slot);
      el.textContent = '';
      el.hidden = true;
    }
    const input = INPUT_OF[key] && document.getElementById(INPUT_OF[key]);
    input?.removeAttribute('aria-invalid');
  }
}

function showErrors(errors, { inputs = [] } = {}) {
  const bySlot = new Map();
  const general = [];
  for (const e of errors) {
    const slot = ERROR_SLOT[e.field];
    if (!slot) {
      general.push(e);
      continue;
    }
    if (!bySlot.has(slot)) bySlot.set(slot, []);
    bySlot.get(slot).push(e.message);
    const input = INPUT_OF[e.field] && document.getElementById(INPUT_OF[e.field]);
    input?.setAttribute('aria-invalid', 'true');
  }
  for (const [slot, messages] of bySlot) {
    const el = $(slot);
    el.textContent = messages.join(' ');
    el.hidden = false;
  }
  for (const input of inputs) input.setAttribute('aria-invalid', 'true');
  return general;
}

function showUrlErrors(errors, title = 'Some values in the link were not accepted; their defaults are shown instead:') {
  const box = $('url-errors');
  const list = $('url-error-list');
  $('url-errors-title').textContent = title;
  list.replaceChildren(...errors.map((e) => h('li', {}, h('code', {}, e.field), ': ', e.message)));
  box.hidden = errors.length === 0;
}

function showLoadError(err) {
  const box = $('load-error');
  box.textContent = `Error: ${messageOf(err)}`;
  box.hidden = false;
}

// ---------------------------------------------------------------------------------------------
// Committing a new state

/** Applies a validated state: controls, URL, and the views that depend on what changed. */
function commit(next, { source = null, url = true } = {}) {
  const prev = state;
  state = next;
  if (state.k.length) lastK = state.k[0];
  const changed = (keys) => !prev || keys.some((key) => JSON.stringify(prev[key]) !== JSON.stringify(state[key]));
  syncControls(source);
  if (url) writeUrl();
  else updateShare();
  applyLayout();
  if (changed(['links', 'b', 'k', 'hydro', 'gap'])) updateVerdict();
  mapView.setState(state);
  limitView.setState(state);
  eigenView.setK(state.k.length ? mean(state.k) : NaN);
  if (changed(['links', 'b', 'kRange', 'hydro', 'gap'])) scheduleSweep();
  if (changed(['links', 'b', 'k', 'theta0', 'speed', 'tEnd', 'hydro', 'gap'])) scheduleSimulation();
  document.body.dataset.state = queryOf(state);
}

/** Proposes changes from a control; shows the errors next to it or commits. */
function apply(changes, { source = null, keys = Object.keys(changes), inputs = [] } = {}) {
  let result;
  try {
    result = propose(changes);
  } catch (err) {
    showErrors(keys.map((field) => ({ field, message: messageOf(err) })), { inputs });
    return false;
  }
  clearErrors(keys);
  for (const input of inputs) input.removeAttribute('aria-invalid');
  if (!result.errors.length) $('url-errors').hidden = true;
  if (result.errors.length) {
    const general = showErrors(result.errors, { inputs });
    if (general.length) showUrlErrors(general, 'Not applied; the last good state stays on screen:');
    return false;
  }
  commit(result.state, { source });
  return true;
}

// ---------------------------------------------------------------------------------------------
// Verdict, sweep and simulation

function updateVerdict() {
  const el = $('verdict');
  let result;
  try {
    result = core.eigen({ links: state.links, b: state.b, ...kArgs(state) });
  } catch (err) {
    el.replaceChildren(h('strong', { class: 'verdict-word verdict-error' }, 'no verdict'), `: ${messageOf(err)}`);
    el.dataset.verdict = 'error';
    return;
  }
  lastSpectrum = result;
  el.replaceChildren(...verdictNodes(result, state));
  el.dataset.verdict = result.verdict;
  el.dataset.growthRate = String(result.growthRate);
  eigenView.setSpectrum(result);
}

function scheduleSweep() {
  clearTimeout(sweepTimer);
  if (state.links < 2) {
    sweeper.cancel();
    eigenView.clearSweep('One rigid ellipse has no joint and no k: only its spectrum is shown.');
    return;
  }
  sweepTimer = setTimeout(runSweep, 60);
}

async function runSweep() {
  const s = state;
  $('eigen-status').textContent = 'Computing the eigenvalues along k…';
  try {
    const sweep = await sweeper.run('sweep', sweepArgs(s, limits.kMaxSearch));
    if (s !== state) return;
    eigenView.setSweep(sweep, s.kRange);
    eigenView.setK(mean(s.k));
    $('eigen-status').textContent = sweepStatus(s);
  } catch (err) {
    if (err instanceof Cancelled) return;
    $('eigen-status').textContent = `The eigenvalue sweep failed: ${messageOf(err)}`;
  }
}

/** The other runs of the active Fig. 4 or 6 preset, for the energy plot. */
async function runComparisons(s, args) {
  if (!compare || compare.key !== compareKey(s) || !uniform(s.k)) {
    compare = null;
    comparer.cancel();
    return;
  }
  const list = [];
  try {
    for (const k of compare.ks.filter((k) => k !== s.k[0])) {
      const other = await comparer.run('simulate', { ...args, k });
      if (s !== state) return;
      const verdict = core.eigen({ links: s.links, b: s.b, k }).verdict;
      list.push({ label: `k = ${fmt(k, 4)} (${verdict})`, k, t: other.t, kineticEnergy: other.kineticEnergy });
    }
  } catch (err) {
    if (!(err instanceof Cancelled)) say(`The comparison runs failed: ${messageOf(err)}`);
    return;
  }
  list.sort((a, b) => a.k - b.k);
  simView.setComparisons(list);
}

function scheduleSimulation() {
  clearTimeout(simTimer);
  simTimer = setTimeout(runSimulation, 200);
}

async function runSimulation() {
  const s = state;
  const args = simulationArgs(s, limits.samplesMax);
  $('sim-status').textContent = `Simulating ${describeParams(s)} up to t = ${fmt(s.tEnd, 6)}…`;
  try {
    const run = await simulator.run('simulate', args);
    if (s !== state) return;
    const verdict = lastSpectrum?.verdict;
    simView.setRun(run, s.b, runLabel(s, verdict));
    runComparisons(s, args);
    $('sim-status').textContent = describeRun(s);
    document.body.dataset.simReady = '1';
  } catch (err) {
    if (err instanceof Cancelled) return;
    $('sim-status').textContent = '';
    simView.clear(`The simulation failed: ${messageOf(err)}`, true);
  }
}

// ---------------------------------------------------------------------------------------------
// Controls

function sliderToValue(slider, [lo, hi]) {
  const x = lo + ((hi - lo) * Number(slider.value)) / SLIDER_STEPS;
  return roundTo(x, (hi - lo) / SLIDER_STEPS);
}

function valueToSlider(value, [lo, hi]) {
  return String(Math.round(Math.min(1, Math.max(0, (value - lo) / (hi - lo))) * SLIDER_STEPS));
}

/** Sets an input's text unless it already reads as the same value (keeps exact typing). */
function setText(input, text, numeric = true) {
  if (numeric && input.value.trim() !== '' && Number(input.value) === Number(text)) return;
  if (input.value !== text) input.value = text;
  input.removeAttribute('aria-invalid');
}

const list = (xs) => xs.map((x) => String(x)).join(', ');

function syncControls(source) {
  const s = state;
  const skip = (el) => el === source;
  const n = $('in-n');
  if (!skip(n)) setText(n, String(s.links));
  $('slider-n').value = String(s.links);
  if (!skip($('in-b'))) setText($('in-b'), String(s.b));
  $('slider-b').value = valueToSlider(s.b, s.bRange);
  const kIn = $('in-k');
  const joints = s.links - 1;
  kIn.disabled = joints === 0;
  $('slider-k').disabled = joints === 0;
  $('in-theta0').disabled = joints === 0;
  if (joints === 0) {
    kIn.value = '';
    kIn.placeholder = 'no joint';
    $('in-theta0').value = '';
    $('in-theta0').placeholder = 'no joint';
  } else {
    kIn.placeholder = '';
    $('in-theta0').placeholder = '';
    if (!skip(kIn)) setText(kIn, uniform(s.k) ? String(s.k[0]) : list(s.k), uniform(s.k));
    $('slider-k').value = valueToSlider(mean(s.k), s.kRange);
    const th = $('in-theta0');
    if (!skip(th)) setText(th, uniform(s.theta0) ? String(s.theta0[0]) : list(s.theta0), uniform(s.theta0));
  }
  $('k-note').textContent =
    joints === 0 ? 'One link: no joint, no stiffness.'
      : !uniform(s.k) ? 'Per-joint stiffness: the map and the sweep are for uniform k, their markers show the mean.'
        : joints === 1 ? 'One joint.' : `The same k at all ${joints} joints.`;
  $('in-hydro').value = s.hydro;
  if (!skip($('in-gap'))) setText($('in-gap'), String(s.gap));
  if (!skip($('in-speed'))) setText($('in-speed'), String(s.speed));
  if (!skip($('in-t'))) setText($('in-t'), String(s.tEnd));
  for (const [id, value] of [['in-bmin', s.bRange[0]], ['in-bmax', s.bRange[1]], ['in-kmin', s.kRange[0]], ['in-kmax', s.kRange[1]]]) {
    if (!skip($(id))) setText($(id), String(value));
  }
  syncJointTable(source);
  for (const box of document.querySelectorAll('input[name="view"]')) box.checked = s.views.includes(box.value);
}

function syncJointTable(source) {
  const body = $('joint-rows');
  const joints = state.links - 1;
  if (body.children.length !== joints) {
    const rows = [];
    for (let j = 0; j < joints; j++) {
      const kInput = h('input', { id: `in-kj-${j}`, type: 'text', inputmode: 'decimal', autocomplete: 'off', spellcheck: 'false', 'aria-label': `stiffness k of joint ${j + 1}`, class: 'joint-k' });
      const tInput = h('input', { id: `in-thj-${j}`, type: 'text', inputmode: 'decimal', autocomplete: 'off', spellcheck: 'false', 'aria-label': `initial angle θ₀ of joint ${j + 1} (radians)`, class: 'joint-theta' });
      kInput.addEventListener('change', () => applyJoints(kInput));
      tInput.addEventListener('change', () => applyJoints(tInput));
      for (const input of [kInput, tInput]) input.addEventListener('keydown', (e) => e.key === 'Enter' && (e.preventDefault(), applyJoints(input)));
      rows.push(h('tr', {}, h('th', { scope: 'row' }, String(j + 1)), h('td', {}, kInput), h('td', {}, tInput)));
    }
    body.replaceChildren(...rows);
  }
  $('joints').hidden = joints === 0;
  for (let j = 0; j < joints; j++) {
    const kInput = $(`in-kj-${j}`);
    const tInput = $(`in-thj-${j}`);
    if (kInput !== source) setText(kInput, String(state.k[j]));
    if (tInput !== source) setText(tInput, String(state.theta0[j]));
  }
}

function applyJoints(source) {
  const joints = state.links - 1;
  const ks = [];
  const ts = [];
  for (let j = 0; j < joints; j++) {
    ks.push($(`in-kj-${j}`).value.trim());
    ts.push($(`in-thj-${j}`).value.trim());
  }
  apply({ k: ks.join(','), theta0: ts.join(',') }, { source, inputs: [source] });
}

function bindControls() {
  const onCommit = (input, fn) => {
    input.addEventListener('change', () => fn(input));
    input.addEventListener('keydown', (event) => {
      if (event.key === 'Enter') {
        event.preventDefault();
        fn(input);
      }
    });
  };
  onCommit($('in-n'), (input) => {
    const raw = input.value.trim();
    const n = Number(raw);
    const changes = { n: raw, k: null, theta0: null };
    const keys = ['n', 'k', 'theta0'];
    if (Number.isInteger(n) && n >= 2) {
      let k = state.k.length ? (uniform(state.k) ? state.k[0] : mean(state.k)) : lastK;
      // While the map shows the default k range of the current N (the core's default_k_range,
      // as parseState gives it), the range follows the stable window to the new N, and a
      // uniform k keeps its kappa = k / k_ref(N).
      const kRange = (links) => core.parseState(`n=${links}`).state.kRange;
      const [lo, hi] = kRange(state.links);
      if (n <= limits.maxLinksPage && state.links >= 2 && state.kRange[0] === lo && state.kRange[1] === hi) {
        changes.kmax = String(kRange(n)[1]);
        keys.push('kmax');
        if (state.k.length && uniform(state.k)) {
          const scaled = (k * core.kRef({ links: n })) / core.kRef({ links: state.links });
          k = Number(scaled.toPrecision(4));
        }
      }
      changes.k = String(k);
      if (state.theta0.length && uniform(state.theta0)) changes.theta0 = Array(n - 1).fill(String(state.theta0[0])).join(',');
    }
    apply(changes, { source: input, keys });
  });
  $('slider-n').addEventListener('input', (event) => {
    $('in-n').value = event.target.value;
    $('in-n').dispatchEvent(new Event('change'));
  });
  onCommit($('in-b'), (input) => apply({ b: input.value.trim() }, { source: input }));
  $('in-hydro').addEventListener('change', (event) => {
    const hydro = event.target.value;
    const changes = { hydro };
    if (hydro === 'coupled') {
      // Into the coupled model's ranges (the core's limits): a gap if the tips touch, and b and
      // the map's b range from COUPLED_VIEW_B_MIN (below it the columns get slow) to bMaxCoupled.
      if (state.gap < limits.gapMinCoupled) changes.gap = String(COUPLED_GAP);
      const lo = Math.max(limits.bMinCoupled, COUPLED_VIEW_B_MIN);
      if (state.bRange[0] < lo) changes.bmin = String(lo);
      if (state.bRange[1] > limits.bMaxCoupled) changes.bmax = String(limits.bMaxCoupled);
      if (state.b < limits.bMinCoupled) changes.b = String(lo);
      if (state.b > limits.bMaxCoupled) changes.b = String(limits.bMaxCoupled);
    }
    if (!apply(changes, { source: event.target, keys: Object.keys(changes) })) event.target.value = state.hydro;
  });
  onCommit($('in-gap'), (input) => apply({ gap: input.value.trim() }, { source: input, keys: ['gap', 'hydro'], inputs: [input] }));
  $('slider-b').addEventListener('input', (event) => apply({ b: String(sliderToValue(event.target, state.bRange)) }));
  onCommit($('in-k'), (input) => apply({ k: input.value.trim() }, { source: input }));
  $('slider-k').addEventListener('input', (event) => apply({ k: String(sliderToValue(event.target, state.kRange)) }));
  onCommit($('in-theta0'), (input) => apply({ theta0: input.value.trim() }, { source: input, keys: ['theta0'] }));
  onCommit($('in-speed'), (input) => apply({ speed: input.value.trim() }, { source: input }));
  onCommit($('in-t'), (input) => apply({ t: input.value.trim() }, { source: input }));
  for (const key of ['bmin', 'bmax', 'kmin', 'kmax']) {
    onCommit($(`in-${key}`), (input) => apply({ [key]: input.value.trim() }, { source: input, keys: [key] }));
  }
  $('reset-ranges').addEventListener('click', () => {
    const kmax = String(core.parseState(`n=${state.links}`).state.kRange[1]);
    apply({ bmin: '0.01', bmax: '1.5', kmin: '0', kmax }, { keys: ['bmin', 'bmax', 'kmin', 'kmax'] });
  });
  for (const box of document.querySelectorAll('input[name="view"]')) {
    box.addEventListener('change', () => {
      const views = [...document.querySelectorAll('input[name="view"]')].filter((b) => b.checked).map((b) => b.value);
      if (!apply({ views: views.join(',') }, { keys: ['views'] })) box.checked = !box.checked;
    });
  }
  $('controls').addEventListener('submit', (event) => event.preventDefault());

  // Presets.
  const presetList = $('preset-list');
  presetList.replaceChildren(
    ...presets.map((p) => {
      const button = h('button', { type: 'button', class: 'preset', dataset: { preset: p.id, expect: p.expect } }, h('span', { class: 'preset-fig' }, p.figure), ' ', h('span', { class: 'preset-label' }, p.label));
      button.addEventListener('click', () => applyPreset(p));
      return h('li', {}, button);
    }),
  );

  // Animation controls.
  $('play').addEventListener('click', () => simView.toggle());
  $('step-back').addEventListener('click', () => simView.step(-1));
  $('step').addEventListener('click', () => simView.step(1));
  $('reset').addEventListener('click', () => simView.reset());
  $('rate').addEventListener('change', (event) => simView.setRate(Number(event.target.value)));
  $('anim-canvas').addEventListener('keydown', (event) => {
    if (simView.key(event)) event.preventDefault();
  });
  document.querySelectorAll('.snap-time').forEach((input, j) => {
    onCommit(input, () => {
      const raw = input.value.trim();
      const err = $('err-snap');
      if (raw === '') {
        simView.setSnapshotTime(j, null);
        input.removeAttribute('aria-invalid');
        err.hidden = true;
        return;
      }
      const t = Number(raw);
      if (!Number.isFinite(t) || t < 0 || t > state.tEnd) {
        input.setAttribute('aria-invalid', 'true');
        err.textContent = `snapshot ${j + 1}: '${raw.slice(0, 40)}' must be a time from 0 to ${fmt(state.tEnd, 6)} (empty for the default).`;
        err.hidden = false;
        return;
      }
      input.removeAttribute('aria-invalid');
      err.hidden = true;
      simView.setSnapshotTime(j, t);
    });
  });

  // Map keyboard.
  $('map-plot').addEventListener('keydown', (event) => {
    if (mapView.key(event)) event.preventDefault();
  });

  // Share and export.
  $('copy-link').addEventListener('click', () => copy(urlFor(state, { embed: false }), 'Link'));
  $('copy-embed').addEventListener('click', () => copy(embedCode(), 'Embed code'));
  $('export-json').addEventListener('click', exportJson);
  $('export-map-csv').addEventListener('click', () => {
    const csv = mapView.csv();
    if (csv) downloadText(`linkfish-map-n${state.links}.csv`, csv, 'text/csv');
    else say('No map to export yet.');
  });
  $('export-run-csv').addEventListener('click', () => {
    const csv = simView.csv();
    if (csv) downloadText(`linkfish-run-n${state.links}.csv`, csv, 'text/csv');
    else say('No simulation to export yet.');
  });
  for (const button of document.querySelectorAll('[data-png]')) {
    button.addEventListener('click', () => exportPng(button.dataset.png));
  }
}

function applyPreset(p) {
  const params = new URLSearchParams(p.query);
  if (!sameList(state.views, defaults.defaultViews)) params.set('views', state.views.join(','));
  if (state.embed) params.set('embed', '');
  const { state: next, errors } = core.parseState(params.toString());
  if (errors.length) {
    showUrlErrors(errors, 'The preset was not applied:');
    return;
  }
  clearErrors(Object.keys(ERROR_SLOT));
  $('url-errors').hidden = true;
  compare = p.compare ? { ks: p.compare, key: compareKey(next) } : null;
  commit(next);
  if (compare) scheduleSimulation();
  say(`${p.figure}: ${p.label}.`);
}

// ---------------------------------------------------------------------------------------------
// Share and export

function embedCode() {
  const src = urlFor(state, { embed: true });
  return `<iframe src="${src.replace(/&/g, '&amp;').replace(/"/g, '&quot;')}" title="linkfish: stability of a passive swimmer" width="820" height="640" style="border:0" loading="lazy"></iframe>`;
}

function updateShare() {
  const out = $('share-text');
  if (!out.dataset.kind || out.dataset.kind === 'link') out.value = urlFor(state, { embed: false });
  else out.value = embedCode();
}

async function copy(text, what) {
  const out = $('share-text');
  out.value = text;
  out.dataset.kind = what === 'Link' ? 'link' : 'embed';
  try {
    await navigator.clipboard.writeText(text);
    say(`${what} copied to the clipboard.`);
  } catch {
    out.focus();
    out.select();
    say(`${what} selected in the field below: press Ctrl+C (⌘C) to copy it.`);
  }
}

function say(text) {
  $('notice').textContent = text;
}

function exportJson() {
  const data = {
    generator: `linkfish ${core.version()}`,
    query: queryOf(state),
    state,
    verdict: lastSpectrum ? { verdict: lastSpectrum.verdict, growthRate: lastSpectrum.growthRate, eigenvalues: Array.from(lastSpectrum.eigenvalues) } : null,
  };
  downloadText(`linkfish-state-n${state.links}.json`, JSON.stringify(data, null, 2) + '\n', 'application/json');
}

function exportPng(view) {
  const title = `linkfish — ${describeParams(state)}`;
  const canvases = {
    map: () => [mapView.canvas()],
    eigen: () => eigenView.canvases(),
    animation: () => [$('anim-canvas')],
    energy: () => [simView.energyPlot?.ctx.canvas],
    snapshots: () => [$('snap-canvas')],
    limit: () => [limitView.u?.ctx.canvas],
  }[view]?.();
  if (!canvases || !downloadPng(`linkfish-${view}-n${state.links}.png`, canvases, title)) say('Nothing to export yet.');
}

// ---------------------------------------------------------------------------------------------
// Layout

function applyLayout() {
  document.body.classList.toggle('embed', Boolean(state.embed));
  $('views').classList.toggle('views-all', defaults.defaultViews.every((v) => state.views.includes(v)));
  for (const view of defaults.views) {
    const el = document.querySelector(`[data-view="${view}"]`);
    if (el) el.hidden = !state.views.includes(view);
  }
  $('energy-hint').hidden = !state.views.includes('animation');
  limitView.setActive(state.views.includes('limit'));
  const full = $('open-full');
  full.href = urlFor(state, { embed: false });
}

function resizeAll() {
  mapView.resize();
  eigenView.resize();
  simView.resize();
  limitView.resize();
}

// ---------------------------------------------------------------------------------------------
// Start

async function main() {
  const bytes = await wasmBytes();
  const module = await WebAssembly.compile(bytes);
  core.initSync({ module });
  limits = core.limits();
  defaults = core.defaults();
  presets = core.presets();
  lastK = defaults.state.k[0];
  $('version').textContent = `${core.version()} (${BUILD === 'site' ? 'static site' : 'single file'})`;
  $('slider-n').max = String(limits.maxLinksPage);
  $('n-hint').textContent = `1 to ${limits.maxLinksPage}`;
  $('b-hint').textContent = `${limits.bMin} to ${limits.bMax}`;

  const workers = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
  // The workers get the compiled module: none of them compiles the wasm again.
  pool = new Pool(module, workers);
  sweeper = new Latest(module);
  simulator = new Latest(module);
  comparer = new Latest(module);
  limiter = new Latest(module);

  mapView = new MapView({
    plotEl: $('map-plot'),
    hoverEl: $('map-hover'),
    statusEl: $('map-status'),
    legendEl: $('map-legend'),
    pool,
    describe: (b, k) => describePoint(core, state.links, b, k),
    single: (b) => core.eigen({ links: 1, b }),
    kMaxSearch: limits.kMaxSearch,
    direct: { map: (args) => core.stabilityMap(args) },
    onPick: (b, k, bStep, kStep) =>
      state.links < 2
        ? apply({ b: String(roundTo(b, bStep)) }, { keys: ['b'] })
        : apply({ b: String(roundTo(b, bStep)), k: String(roundTo(Math.max(0, k), kStep)) }, { keys: ['b', 'k'] }),
    // data-map-ready: "1" once the first full map of the current N and ranges is drawn;
    // removed while a new one is being computed.
    onStart: () => {
      delete document.body.dataset.mapReady;
    },
    onReady: () => {
      document.body.dataset.mapReady = '1';
    },
  });
  limitView = new LimitView({
    plotEl: $('limit-plot'),
    statusEl: $('limit-status'),
    legendEl: $('limit-legend'),
    readoutEl: $('limit-hover'),
    runner: limiter,
    kRef: (links) => core.kRef({ links }),
    // A click sets b and the uniform k = kappa k_ref(N) of the current N.
    onPick: (b, kappa) =>
      state.links < 2
        ? apply({ b: String(roundTo(b, 1e-4)) }, { keys: ['b'] })
        : apply({ b: String(roundTo(b, 1e-4)), k: String(roundTo(kappa * core.kRef({ links: state.links }), 1e-5)) }, { keys: ['b', 'k'] }),
  });
  eigenView = new EigenView({ reEl: $('eigen-re'), imEl: $('eigen-im'), planeEl: $('eigen-plane'), noteEl: $('eigen-note') });
  simView = new SimView({
    canvas: $('anim-canvas'),
    timeEl: $('anim-time'),
    scrub: $('anim-scrub'),
    playBtn: $('play'),
    warnEl: $('overlap-warning'),
    infoEl: $('sim-info'),
    energyEl: $('energy-plot'),
    energyNoteEl: $('energy-note'),
    energyLegendEl: $('energy-legend'),
    snapCanvas: $('snap-canvas'),
    snapInputs: [...document.querySelectorAll('.snap-time')],
  });
  simView.setRate(Number($('rate').value));

  bindControls();

  const { state: initial, errors } = core.parseState(location.search);
  showUrlErrors(errors);
  state = null;
  commit(initial, { url: errors.length === 0 && location.search.length > 1 });
  if (errors.length) {
    for (const e of errors) {
      const slot = ERROR_SLOT[e.field];
      if (slot) {
        $(slot).textContent = `From the link: ${e.message}`;
        $(slot).hidden = false;
      }
    }
  }

  // Back and forward: the state of that history entry.
  window.addEventListener('popstate', () => {
    const { state: next, errors } = core.parseState(location.search);
    showUrlErrors(errors);
    commit(next, { url: false });
  });

  let resizeTimer = 0;
  new ResizeObserver(() => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(resizeAll, 120);
  }).observe($('views'));
  matchMedia('(prefers-color-scheme: dark)').addEventListener('change', () => {
    mapView.rebuild();
    mapView.setState(state);
    eigenView.rebuild();
    simView.rebuild();
    limitView.rebuild();
    limitView.setState(state);
  });

  window.linkfishDebug = {
    state: () => JSON.parse(JSON.stringify(state)),
    presets: () => JSON.parse(JSON.stringify(presets)),
    query: () => queryOf(state),
    palette: HUES.map((c) => c.slice()),
    mapCanvas: () => mapView.canvas(),
    mapPixel: (b, k) => mapView.pixelOf(b, k),
    limit: () => limitView.summary(),
    limitPixel: (b, kappa) => { const u = limitView.u; const r = u.over.getBoundingClientRect(); return { x: r.left + u.valToPos(b, 'x'), y: r.top + u.valToPos(kappa, 'y') }; },
    animation: () => ({ time: simView.time, index: simView.index, playing: simView.playing, sampleTime: simView.run ? simView.run.t[simView.index] : null, centre: simView.centre() }),
    workers,
    build: BUILD,
  };
  document.body.dataset.ready = '1';
}

main().catch((err) => {
  console.error(err);
  showLoadError(err);
  document.body.dataset.ready = 'error';
});
