// What the explorer page and the <linkfish-view> element say about a state: one place for the
// verdict wording, the hover line of the map and the status lines of the eigenvalue sweep and
// the run (the state's own summary, "N = 2, b = 0.2, k = 0.4", is the core's describeState).
// Nothing here computes physics; every number comes from the wasm core.
import { fmt, h, messageOf, uniform } from './format.js';

/** The fluid fields of a state's requests, the core's (none for the paper's model or one link). */
export function fluidOf(core, s) {
  const { hydro, gap } = core.stateRequests(s).eigen;
  return { hydro, gap };
}

/** A verdict in plain words, for each verdict of the core. */
export const EXPLAIN = {
  stable: 'small disturbances neither grow nor decay: every eigenvalue is on the imaginary axis.',
  divergence: 'a disturbance grows without oscillating (a positive real eigenvalue).',
  flutter: 'a disturbance grows while oscillating (complex eigenvalues with a positive real part).',
};

/** The core's errors ({field, message}) as list items `field: message`, a field named `name(field)`. */
export const errorItems = (errors, name = (field) => field) => errors.map((e) => h('li', {}, h('code', {}, name(e.field)), ': ', e.message));

/** "stable" or "flutter, growth rate 0.27" for an eigen() result. */
export function verdictWord(result) {
  return result.verdict === 'stable' ? 'stable' : `${result.verdict}, growth rate ${fmt(result.growthRate, 3)}`;
}

/** The verdict line's content for an eigen() result of state `s` (text nodes and elements only). */
function verdictNodes(core, result, s) {
  return [
    h('strong', { class: `verdict-word verdict-${result.verdict}` }, verdictWord(result)),
    h('span', { class: 'verdict-params' }, ` — ${core.describeState(s)}: `),
    EXPLAIN[result.verdict] ?? '',
  ];
}

/**
 * Shows the verdict of state `s` in `el`: its eigen() `result` (its verdict and growth rate also
 * in `el.dataset`), or the core's message `error` (StateResults.spectrum).
 */
export function showVerdict(core, el, s, { result, error }) {
  if (result) {
    el.replaceChildren(...verdictNodes(core, result, s));
    el.dataset.verdict = result.verdict;
    el.dataset.growthRate = String(result.growthRate);
  } else {
    el.replaceChildren(h('strong', { class: 'verdict-word verdict-error' }, 'no verdict'), `: ${error}`);
    el.dataset.verdict = 'error';
  }
}

/**
 * The map's hover line for (b, k) with `links` links, from the core's eigen() for the fluid
 * model of the map (`fluid`: `fluidOf` the state, so a coupled map is described by the
 * coupled model).
 */
export function describePoint(core, links, b, k, fluid = {}) {
  const [where, args] = links < 2 ? [`b = ${fmt(b, 4)}`, { links: 1, b }] : [`b = ${fmt(b, 4)}, k = ${fmt(k, 4)}`, { links, b, k, ...fluid }];
  let what;
  try {
    what = `${verdictWord(core.eigen(args))}${links < 2 ? ' (one link: no k)' : ''}`;
  } catch (err) {
    what = messageOf(err);
  }
  return `${where}: ${what}`;
}

/** The eigenvalue view's status line once the sweep of state `s` is drawn. */
export function sweepStatus(core, s) {
  return `${core.describeState(s)}; the dashed line is the current k${uniform(s.k) ? '' : ' (mean of the joints: the sweep is for uniform k)'}.`;
}

/** The label of a run in the energy legend: "k = 0.4 (stable)". */
export function runLabel(s, verdict) {
  const k = s.links > 1 ? (uniform(s.k) ? `k = ${fmt(s.k[0], 4)}` : 'per-joint k') : 'one link';
  return `${k}${verdict ? ` (${verdict})` : ''}`;
}

/** The initial shape and speed of a run: ", θ₀ = 0.001 at every joint, initial speed 1." */
export function describeRun(core, s) {
  const theta = s.links < 2 ? '' : uniform(s.theta0) ? `, θ₀ = ${fmt(s.theta0[0], 4)} at every joint` : `, θ₀ = [${s.theta0.map((x) => fmt(x, 4)).join(', ')}]`;
  return `${core.describeState(s)}${theta}, initial speed ${fmt(s.speed, 4)}.`;
}
