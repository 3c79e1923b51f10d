// Number formatting and small DOM helpers shared by the views. Text only: nothing here ever
// builds markup from strings.

/** `x` with `digits` significant digits, without trailing zeros ("0.257", "1e-15"). */
export function fmt(x, digits = 4) {
  if (typeof x !== 'number' || Number.isNaN(x)) return String(x);
  if (!Number.isFinite(x)) return x > 0 ? '∞' : '−∞';
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a < 1e-4 || a >= 1e6) {
    const [m, e] = x.toExponential(Math.max(0, digits - 2)).split('e');
    return `${Number(m)}e${Number(e)}`;
  }
  return String(Number(x.toPrecision(digits)));
}

/** `document.getElementById` that fails loudly. */
export function $(id) {
  const el = document.getElementById(id);
  if (!el) throw new Error(`the page has no element #${id}`);
  return el;
}

/**
 * Creates an element with properties and children (strings become text nodes). `style` (an
 * object) is set through the CSSOM: the page's CSP allows no inline style attribute.
 */
export function h(tag, props = {}, ...children) {
  const el = document.createElement(tag);
  for (const [key, value] of Object.entries(props)) {
    if (value === undefined || value === null || value === false) continue;
    if (key === 'class') el.className = value;
    else if (key === 'text') el.textContent = value;
    else if (key === 'dataset') Object.assign(el.dataset, value);
    else if (key === 'style') Object.assign(el.style, value);
    else if (key.startsWith('on') && typeof value === 'function') el.addEventListener(key.slice(2), value);
    else if (key in el && typeof value !== 'string') el[key] = value;
    else el.setAttribute(key, value === true ? '' : String(value));
  }
  for (const child of children.flat()) {
    if (child === null || child === undefined || child === false) continue;
    el.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return el;
}

/** The CSS width to draw `el` at: its own, at least `min` (`fallback` while it has none). */
export function widthOf(el, min = 240, fallback = 400) {
  return Math.max(min, Math.floor(el.clientWidth || fallback));
}

/** [a0, b0, a1, b1, ...] (the core's flat pairs: intervals, eigenvalues) as [[a0, b0], ...]. */
export function pairs(flat) {
  return Array.from({ length: Math.floor(flat.length / 2) }, (_, i) => [flat[2 * i], flat[2 * i + 1]]);
}

/** Writes a view's status line `el`: `text`, as an error if `isError`. */
export function showStatus(el, text, isError = false) {
  el.textContent = text;
  el.classList.toggle('error-text', isError);
}

/** `fn` run `ms` after the last of a burst of calls (with that call's arguments). */
export function debounce(fn, ms) {
  let timer = 0;
  return (...args) => {
    clearTimeout(timer);
    timer = setTimeout(() => fn(...args), ms);
  };
}

/** The message of anything thrown. */
export function messageOf(err) {
  if (err instanceof Error) return err.message;
  return String(err);
}

/** Whether every value of the list equals the first. */
export function uniform(values) {
  return values.every((v) => v === values[0]);
}

/** Resolves after the next frame is painted (or 100 ms, in a tab that draws no frames). */
export function afterPaint() {
  return new Promise((resolve) => {
    const done = () => setTimeout(resolve, 0);
    const timer = setTimeout(done, 100);
    requestAnimationFrame(() => {
      clearTimeout(timer);
      done();
    });
  });
}
