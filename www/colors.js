// Colours: Okabe and Ito's palette (safe for the common colour-vision deficiencies), the verdicts'
// hues from the core; the themes from CSS custom properties (theme.css), read for the canvases.
/* global uPlot */
import { widthOf } from './format.js';

/** The verdicts' names by code (0 stable, 1 divergence, 2 flutter), and their base hues as [r, g, b]. */
export let VERDICTS = [];
export let HUES = [];

/** Takes the core's verdicts and hues (`defaults()`), also as `el`'s CSS `--stable` etc. */
export function usePalette({ verdicts, palette }, el) {
  [VERDICTS, HUES] = [verdicts, palette];
  verdicts.forEach((verdict, code) => el.style.setProperty(`--${verdict}`, css(palette[code])));
}

const mix = (a, b, t) => a.map((x, i) => Math.round(x + (b[i] - x) * t));
const WHITE = [255, 255, 255];
const BLACK = [0, 0, 0];

/**
 * The map colour of a cell: stable cells get the plain sky blue; unstable ones their hue,
 * pale for slow growth and dark for fast growth (`t` in [0, 1], growth relative to the map's
 * largest).
 */
export function cellColor(code, t) {
  const base = HUES[code] ?? [128, 128, 128];
  if (code === 0) return base;
  const u = Math.min(1, Math.max(0, t));
  return u < 0.5 ? mix(mix(base, WHITE, 0.78), base, u * 2) : mix(base, mix(base, BLACK, 0.5), (u - 0.5) * 2);
}

/** Growth rate to the ramp parameter of `cellColor` (square root: more room for slow growth). */
export function growthShade(g, gMax) {
  if (!(gMax > 0) || !(g > 0)) return 0;
  return Math.sqrt(Math.min(1, g / gMax));
}

export const css = (rgb) => `rgb(${rgb[0]}, ${rgb[1]}, ${rgb[2]})`;

/** The theme's colours by the custom properties (theme.css) that hold them: the eigenvalues'
 * real parts and the links in the accent colour, their imaginary parts in the warning colour;
 * a preset's other runs beside the animated one in the warning, trail and third colours; the
 * unstable half of the complex plane on the warning background. */
const PROPERTY = {
  bg: '--bg',
  fg: '--fg',
  muted: '--muted',
  grid: '--grid',
  panel: '--panel',
  accent: '--accent',
  warn: '--warn',
  warnBg: '--warn-bg',
  re: '--accent',
  im: '--warn',
  link: '--accent',
  linkAlt: '--link-fill-alt',
  trail: '--trail',
  third: '--third',
};

let fixedTheme = null;

/** The theme's colours as `el` has them (theme.css's custom properties). */
export function themeOf(el) {
  const s = getComputedStyle(el);
  return Object.fromEntries(Object.entries(PROPERTY).map(([key, name]) => [key, s.getPropertyValue(name).trim()]));
}

/**
 * Draws with `colours` from now on instead of the page's: the <linkfish-view> element fixes the
 * light ones its :host has, since the host page's `--bg` or `--fg` mean something else.
 */
export function useFixedTheme(colours) {
  fixedTheme = colours;
}

/** The current theme's colours (the page's, or the fixed theme). */
export function theme() {
  return fixedTheme ?? themeOf(document.documentElement);
}

/**
 * The options every uPlot plot of the page shares (a fresh object each): no legend, no
 * drag-to-zoom, no cursor points.
 */
const plotBase = () => ({ legend: { show: false }, cursor: { drag: { x: false, y: false, setScale: false }, points: { show: false } } });

/**
 * A uPlot plot of `data` in `el` (`plotBase()`, then `opts`), `width` wide (`el`'s by default),
 * hidden from assistive technology: each view says in text what its plots show.
 */
export function newPlot(el, opts, data, width = widthOf(el)) {
  const plot = new uPlot({ width, ...plotBase(), ...opts }, data, el);
  plot.root.setAttribute('aria-hidden', 'true');
  return plot;
}

/** Gives `plot` (if any) the `width` (`el`'s by default) at its height; whether it changed. */
export function fitWidth(plot, el, width = widthOf(el)) {
  if (!plot || plot.width === width) return false;
  plot.setSize({ width, height: plot.height });
  return true;
}

/** The axis style shared by every uPlot plot, in the theme `th`. */
export function axisStyle(th) {
  return {
    stroke: th.fg,
    grid: { stroke: th.grid, width: 1 },
    ticks: { stroke: th.grid, width: 1, size: 5 },
    font: '12px system-ui, sans-serif',
    labelFont: '13px system-ui, sans-serif',
  };
}

/** A plot's x and y axes in the theme `th`, labelled; `y` adds to the y axis (56 px wide unless it says). */
export function axes(th, xLabel, yLabel, y = {}) {
  const style = axisStyle(th);
  return [
    { ...style, label: xLabel },
    { ...style, label: yLabel, size: 56, ...y },
  ];
}

/**
 * A vertical line across the plotting area of the uPlot `u` at `x` (canvas pixels): `width`
 * and `dash` in CSS pixels (the current k, the imaginary axis, the first overlap).
 */
export function vline(u, x, colour, width, dash = []) {
  const px = uPlot.pxRatio ?? 1;
  const { ctx } = u;
  const { top, height } = u.bbox;
  ctx.save();
  ctx.strokeStyle = colour;
  ctx.lineWidth = width * px;
  ctx.setLineDash(dash.map((d) => d * px));
  ctx.beginPath();
  ctx.moveTo(x, top);
  ctx.lineTo(x, top + height);
  ctx.stroke();
  ctx.restore();
}
