// The controls: the inputs and sliders of the state, the per-joint table, the presets and the
// snapshot times (the animation wires its own buttons and speed menu); each error shown next to
// the control it belongs to. A control proposes URL keys to `page.apply` (main.js), which the core validates.
import { errorItems } from './describe.js';
import { $, h, messageOf, uniform } from './format.js';
import { defaultKRange } from './pagestate.js';

/** The input of a URL key (of the core's `defaults().keys`), `in-KEY`, if it has one. */
const inputOf = (key) => document.getElementById(`in-${key}`);
/** The id of the element that shows a URL key's errors: the `err-` one its input names, else `err-KEY`. */
export function errorSlot(key) {
  const named = inputOf(key)?.getAttribute('aria-describedby')?.split(' ').find((id) => id.startsWith('err-'));
  return named ?? (document.getElementById(`err-${key}`) ? `err-${key}` : null);
}
const SLIDER_STEPS = 1000;

// ---------------------------------------------------------------------------------------------
// Errors next to controls

/** Writes the error line `slot` (an element id): `text`, hidden when empty. */
export function showError(slot, text) {
  const el = $(slot);
  el.textContent = text;
  el.hidden = !text;
}

export function clearErrors(keys) {
  for (const key of keys) {
    const slot = errorSlot(key);
    if (slot) showError(slot, '');
    inputOf(key)?.removeAttribute('aria-invalid');
  }
}

/** Shows each error next to its control; returns those that have none. */
export function showErrors(errors, { inputs = [] } = {}) {
  const bySlot = new Map();
  const general = [];
  for (const e of errors) {
    const slot = errorSlot(e.field);
    if (!slot) {
      general.push(e);
      continue;
    }
    if (!bySlot.has(slot)) bySlot.set(slot, []);
    bySlot.get(slot).push(e.message);
    inputOf(e.field)?.setAttribute('aria-invalid', 'true');
  }
  for (const [slot, messages] of bySlot) showError(slot, messages.join(' '));
  for (const input of inputs) input.setAttribute('aria-invalid', 'true');
  return general;
}

export function showUrlErrors(errors, title = 'Some values in the link were not accepted; their defaults are shown instead:') {
  $('url-errors-title').textContent = title;
  $('url-error-list').replaceChildren(...errorItems(errors));
  $('url-errors').hidden = errors.length === 0;
}

// ---------------------------------------------------------------------------------------------
// The controls follow the state

function sliderToValue(core, slider, [lo, hi]) {
  const x = lo + ((hi - lo) * Number(slider.value)) / SLIDER_STEPS;
  return core.roundToStep(x, (hi - lo) / SLIDER_STEPS);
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

/** Shows the state in every control but `source` (the one being typed in). */
export function syncControls(page, source) {
  const s = page.state;
  const skip = (el) => el === source;
  $('slider-n').value = String(s.links);
  $('slider-b').value = valueToSlider(s.b, s.bRange);
  const joints = s.links - 1;
  $('slider-k').disabled = joints === 0;
  if (joints) $('slider-k').value = valueToSlider(page.core.kMark(s), s.kRange);
  for (const input of [$('in-k'), $('in-theta0')]) {
    input.disabled = joints === 0;
    input.placeholder = joints === 0 ? 'no joint' : '';
  }
  $('k-note').textContent =
    joints === 0 ? 'One link: no joint, no stiffness.'
      : !uniform(s.k) ? 'Per-joint stiffness: the map and the sweep are for uniform k, their markers show the mean.'
        : joints === 1 ? 'One joint.' : `The same k at all ${joints} joints.`;
  // Each URL key's input shows the core's text of it (k and theta0: one value if uniform, else
  // the list, spaced for reading; none for one link).
  const values = page.core.stateValues(s);
  for (const key of page.defaults.keys.filter((key) => inputOf(key) && !skip(inputOf(key)))) {
    const text = values[key] ?? '';
    if (inputOf(key).tagName === 'SELECT') inputOf(key).value = text;
    else setText(inputOf(key), text.replaceAll(',', ', '), text !== '' && !text.includes(','));
  }
  syncJointTable(page, source);
  for (const box of document.querySelectorAll('input[name="view"]')) box.checked = s.views.includes(box.value);
}

function syncJointTable(page, source) {
  const { state } = page;
  const body = $('joint-rows');
  const joints = state.links - 1;
  if (body.children.length !== joints) {
    const rows = [];
    const input = (id, label, cls) => h('input', { id, type: 'text', inputmode: 'decimal', autocomplete: 'off', spellcheck: 'false', 'aria-label': label, class: cls });
    for (let j = 0; j < joints; j++) {
      const kInput = input(`in-kj-${j}`, `stiffness k of joint ${j + 1}`, 'joint-k');
      const tInput = input(`in-thj-${j}`, `initial angle θ₀ of joint ${j + 1} (radians)`, 'joint-theta');
      for (const el of [kInput, tInput]) onCommit(el, () => applyJoints(page, el));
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

function applyJoints(page, source) {
  const joints = page.state.links - 1;
  const ks = [];
  const ts = [];
  for (let j = 0; j < joints; j++) {
    ks.push($(`in-kj-${j}`).value.trim());
    ts.push($(`in-thj-${j}`).value.trim());
  }
  page.apply({ k: ks.join(','), theta0: ts.join(',') }, { source, inputs: [source] });
}

// ---------------------------------------------------------------------------------------------
// The controls change the state

/** Calls `fn(input)` when the input's value is committed (change, or Enter). */
function onCommit(input, fn) {
  input.addEventListener('change', () => fn(input));
  input.addEventListener('keydown', (event) => {
    if (event.key === 'Enter') {
      event.preventDefault();
      fn(input);
    }
  });
}

/** A new N: k, theta0 and (while it is the default) the map's k range follow it (the core's rule). */
function applyLinks(page, input) {
  const changes = page.core.linksChanges(page.state, input.value.trim(), page.lastK);
  page.apply(changes, { source: input, keys: Object.keys(changes) });
}

/** The fluid model: into the coupled model's ranges when it is chosen (the core's rule). */
function applyHydro(page, select) {
  const changes = page.core.hydroChanges(page.state, select.value);
  if (!page.apply(changes, { source: select, keys: Object.keys(changes) })) select.value = page.state.hydro;
}

/** A snapshot time typed in (empty: the core's). */
function applySnapshotTime(page, input, j) {
  let t;
  try {
    t = page.core.snapshotTime(page.state, j, input.value) ?? null;
  } catch (e) {
    input.setAttribute('aria-invalid', 'true');
    showError('err-snap', messageOf(e));
    return;
  }
  input.removeAttribute('aria-invalid');
  showError('err-snap', '');
  page.views.snapshots.view.setTime(j, t);
}

/** Wires every control of the page to `page.apply` and the views. */
export function bindControls(page) {
  const apply = (changes, opts) => page.apply(changes, opts);
  onCommit($('in-n'), (input) => applyLinks(page, input));
  $('slider-n').addEventListener('input', (event) => {
    $('in-n').value = event.target.value;
    $('in-n').dispatchEvent(new Event('change'));
  });
  // The inputs of one URL key each (n: applyLinks; hydro and gap: the fluid's rules).
  for (const key of page.defaults.keys.filter((key) => !['n', 'hydro', 'gap'].includes(key) && inputOf(key))) {
    onCommit($(`in-${key}`), (input) => apply({ [key]: input.value.trim() }, { source: input }));
  }
  $('in-hydro').addEventListener('change', (event) => applyHydro(page, event.target));
  onCommit($('in-gap'), (input) => apply({ gap: input.value.trim() }, { source: input, keys: ['gap', 'hydro'], inputs: [input] }));
  $('slider-b').addEventListener('input', (event) => apply({ b: String(sliderToValue(page.core, event.target, page.state.bRange)) }));
  $('slider-k').addEventListener('input', (event) => apply({ k: String(sliderToValue(page.core, event.target, page.state.kRange)) }));
  $('reset-ranges').addEventListener('click', () => {
    const [bmin, bmax] = page.defaults.state.bRange;
    const [kmin, kmax] = defaultKRange(page, page.state.links);
    apply({ bmin: String(bmin), bmax: String(bmax), kmin: String(kmin), kmax: String(kmax) }, { keys: ['bmin', 'bmax', 'kmin', 'kmax'] });
  });
  // One checkbox for each of the core's views, labelled by its section (`data-label`).
  const boxes = page.defaults.views.map((view) => h('input', { type: 'checkbox', name: 'view', value: view, checked: page.state.views.includes(view) }));
  $('view-checks').replaceChildren(...boxes.map((box) => h('label', {}, box, ` ${document.querySelector(`[data-view="${box.value}"]`)?.dataset.label ?? box.value}`)));
  for (const box of boxes) {
    box.addEventListener('change', () => {
      const views = boxes.filter((b) => b.checked).map((b) => b.value);
      if (!apply({ views: views.join(',') }, { keys: ['views'] })) box.checked = !box.checked;
    });
  }
  $('controls').addEventListener('submit', (event) => event.preventDefault());

  $('preset-list').replaceChildren(
    ...page.presets.map((p) => {
      const button = h('button', { type: 'button', class: 'preset', dataset: { preset: p.id, expect: p.expect } }, h('span', { class: 'preset-fig' }, p.figure), ' ', h('span', { class: 'preset-label' }, p.label));
      button.addEventListener('click', () => page.applyPreset(p));
      return h('li', {}, button);
    }),
  );

  page.views.snapshots.view.inputs.forEach((input, j) => onCommit(input, () => applySnapshotTime(page, input, j)));
}
