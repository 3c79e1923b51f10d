// The DOM each view draws into, written once for the explorer page and the <linkfish-view>
// element: `buildView(view, root, { page })` appends a view's elements to `root` and returns
// them by the names its class takes (MapView, EigenView, AnimationView, EnergyView,
// SnapshotView, LimitView), with `statusEl` where the view has a status line. On the page
// (`page: true`, into the `.view-body` `pageFrame` adds to its section in index.html) the
// elements carry the ids the controls, the exports, the tests and the benchmarks find, and the
// page's own controls come with them (the map's ranges, the animation's speed menu, the place of
// the snapshots' times, main.js's); in the element (its shadow root) they have no ids. The
// page's titles are its own, in index.html, each put beside its view's PNG button by `pageFrame`.
import { RATES, START_RATE } from './animview.js';
import { h } from './format.js';

/** The page's row of the map's range in `axis` (b or k): inputs `in-AXISmin` and `in-AXISmax`. */
function rangeRow(axis) {
  const input = (end, word) => h('input', { id: `in-${axis}${end}`, type: 'text', inputmode: 'decimal', spellcheck: 'false', 'aria-label': `map: ${word} ${axis}`, 'aria-describedby': `err-${axis}range` });
  return h('div', { class: 'range' }, h('span', { class: 'range-name' }, h('var', {}, axis), ' from'), input('min', 'smallest'), h('span', {}, 'to'), input('max', 'largest'));
}

/** The page's line for the errors of its control `key` (`err-KEY`). */
const errorLine = (page, key) => page && h('p', { id: `err-${key}`, class: 'field-error', hidden: true });

const BUILDERS = {
  map: (id, page) => ({
    ranges: page && h('div', { class: 'ranges' }, rangeRow('b'), rangeRow('k'), h('button', { type: 'button', id: 'reset-ranges', class: 'small' }, "Paper's ranges")),
    bRangeError: errorLine(page, 'brange'),
    kRangeError: errorLine(page, 'krange'),
    plotEl: h('div', { id: id('map-plot'), class: 'plot', tabindex: '0', role: 'group', 'aria-label': 'Stability map: click, drag or use the arrow keys (a step of 1% of the range; with Shift, 10%) to pick b and k.', 'aria-describedby': id('map-hover') }),
    hoverEl: h('p', { id: id('map-hover'), class: 'readout' }),
    legendEl: h('div', { id: id('map-legend'), class: 'legend' }),
    statusEl: h('p', { id: id('map-status'), class: 'status-line' }),
  }),
  eigen: (id) => ({
    reEl: h('div', { id: id('eigen-re'), class: 'plot', 'aria-hidden': 'true' }),
    imEl: h('div', { id: id('eigen-im'), class: 'plot', 'aria-hidden': 'true' }),
    noteEl: h('p', { id: id('eigen-note'), class: 'readout' }),
    caption: h('h3', { class: 'caption' }, 'Current spectrum'),
    planeEl: h('div', { id: id('eigen-plane'), class: 'plot', 'aria-hidden': 'true' }),
    statusEl: h('p', { id: id('eigen-status'), class: 'status-line' }),
  }),
  animation: (id, page) => {
    const canvas = h('canvas', { id: id('anim-canvas'), class: 'anim', tabindex: '0', 'aria-label': 'Animation of the chain of ellipses. Space plays or pauses, arrow keys step, Home goes back to the start.', 'aria-describedby': id('anim-time') });
    const warnEl = h('p', { id: id('overlap-warning'), class: 'overlap-warning', role: 'alert', hidden: true });
    const playBtn = h('button', { id: id('play'), type: 'button', class: 'play', 'aria-pressed': 'false' }, 'Play');
    const backBtn = h('button', { id: id('step-back'), type: 'button', 'aria-label': 'Step back one sample' }, '◀ step');
    const stepBtn = h('button', { id: id('step'), type: 'button', 'aria-label': 'Step forward one sample' }, 'step ▶');
    const resetBtn = h('button', { id: id('reset'), type: 'button' }, 'Reset');
    const rate = page ? h('select', { id: 'rate' }, RATES.map((r) => h('option', { value: String(r) }, `×${r}`))) : null;
    if (rate) rate.value = String(START_RATE);
    const speed = rate && h('span', { class: 'rate' }, h('label', { for: 'rate' }, 'speed'), rate);
    const timeEl = h('output', { id: id('anim-time') }, 't = 0');
    return {
      stage: h('div', { class: 'anim-stage' }, canvas, warnEl),
      controls: h('div', { class: 'anim-controls' }, playBtn, backBtn, stepBtn, resetBtn, speed, timeEl),
      scrub: h('input', { id: id('anim-scrub'), type: 'range', min: '0', max: '0', step: '1', value: '0', class: 'scrub', 'aria-label': 'Time' }),
      infoEl: h('p', { id: id('sim-info'), class: 'readout' }),
      statusEl: h('p', { id: id('sim-status'), class: 'status-line' }),
      canvas, warnEl, playBtn, backBtn, stepBtn, resetBtn, rate, timeEl,
    };
  },
  energy: (id, page) => ({
    plotEl: h('div', { id: id('energy-plot'), class: 'plot', 'aria-hidden': 'true' }),
    legendEl: h('p', { id: id('energy-legend'), class: 'legend' }),
    noteEl: h('p', { id: id('energy-note'), class: 'readout' }),
    // (Shown while the animation is: main.js.)
    hintEl: page && h('p', { id: 'energy-hint', class: 'hint-line' }, 'The vertical line follows the animation; click the plot to jump there.'),
  }),
  snapshots: (id, page, times) => ({
    canvas: h('canvas', { id: id('snap-canvas'), class: 'snap', role: 'img', 'aria-label': `The body at ${times ? `t = ${times.join(', ')}` : "the snapshots' times"}, each centred on itself, at one scale.` }),
    // The page's time inputs go here once the core has labelled them (main.js).
    timesEl: page && h('div', { id: 'snap-times', class: 'snap-times' }, h('span', {}, 'at times')),
    errorEl: errorLine(page, 'snap'),
  }),
  limit: (id) => ({
    plotEl: h('div', { id: id('limit-plot'), class: 'plot', role: 'group', 'aria-label': 'Stable region in the (b, kappa) plane for several N: click to set b and k.', 'aria-describedby': id('limit-hover') }),
    readoutEl: h('p', { id: id('limit-hover'), class: 'readout' }),
    legendEl: h('div', { id: id('limit-legend'), class: 'legend' }),
    statusEl: h('p', { id: id('limit-status'), class: 'status-line' }),
  }),
};

/**
 * The explorer's frame of a view around index.html's section of it: its title beside the view's
 * PNG button (`data-png`, share.js); returns the `.view-body` it appends, for `buildView`.
 */
export function pageFrame(section) {
  const title = section.querySelector('h2');
  const head = h('div', { class: 'view-head' });
  title.replaceWith(head);
  head.append(title, h('div', { class: 'view-tools' }, h('button', { type: 'button', 'data-png': section.dataset.view }, 'PNG')));
  return section.appendChild(h('div', { class: 'view-body' }));
}

/**
 * Appends the elements of `view` to `root` (in the order its builder names them; those inside
 * another are appended with it) and returns them by name. `page`: the explorer's
 * (ids, the speed menu); `times`: the snapshots' time labels (the core's), for their description.
 */
export function buildView(view, root, { page = false, times = null } = {}) {
  const parts = BUILDERS[view]((name) => (page ? name : undefined), page, times);
  root.append(...Object.values(parts).filter((el) => el && !el.parentNode));
  return parts;
}
