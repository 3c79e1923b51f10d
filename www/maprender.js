// The stability map's drawing (the paper's Figs. 3 and 5): the growth rate shaded per cell, the
// verdicts told apart by hue, the stable region's edges over the cells, the current point, the
// hover readout, the status line and the pointer and keyboard picking. uPlot draws the axes;
// the cell raster, the curves and the marker are drawn here on uPlot's canvas. What to compute,
// and when, is mapview.js's; this module only draws what it is given.
/* global uPlot */
import { axisStyle, cellColor, css, growthShade, newPlot, theme, VERDICTS } from './colors.js';
import { fmt, h, showStatus, widthOf } from './format.js';

/** The fewest cells a side of a map worth drawing (the plot's pixels, refinements). */
export const MIN_CELLS = 32;

/** Shade steps of the cell colours (precomputed per verdict). */
const SHADES = 1024;

/** One RGBA pixel (as a little-endian 32-bit word) per verdict and shade step. */
let pixels = null;

/** Fills `pixels` once, with the core's hues (SHADES steps per verdict: finer than 8 bits). */
function shadeTable() {
  if (pixels) return;
  pixels = new Uint32Array(3 * (SHADES + 1));
  const bytes = new Uint8Array(pixels.buffer);
  for (let code = 0; code < 3; code++) {
    for (let q = 0; q <= SHADES; q++) {
      const c = cellColor(code, q / SHADES);
      bytes.set([c[0], c[1], c[2], 255], 4 * (code * (SHADES + 1) + q));
    }
  }
}

/**
 * The cells of a level as an image, one pixel a cell (row 0 at the top: the largest k), shaded
 * up to the largest growth rate of its unstable cells (the core's `maxGrowth` when the level
 * has it).
 */
function raster(level) {
  const { nb, nk, growth, verdict } = level;
  let gMax = level.maxGrowth;
  if (gMax === undefined) {
    gMax = 0;
    for (let i = 0, n = growth.length; i < n; i++) {
      if (verdict[i] !== 0 && growth[i] > gMax) gMax = growth[i];
    }
  }
  shadeTable();
  const canvas = document.createElement('canvas');
  canvas.width = nb;
  canvas.height = nk;
  const ctx = canvas.getContext('2d');
  const img = ctx.createImageData(nb, nk);
  const out = new Uint32Array(img.data.buffer);
  // Stable cells have one colour whatever their shade: only the unstable ones need it.
  const stable = pixels[0];
  for (let ik = 0; ik < nk; ik++) {
    const row = (nk - 1 - ik) * nb;
    const first = ik * nb;
    for (let ib = 0; ib < nb; ib++) {
      const code = verdict[first + ib];
      out[row + ib] = code === 1 || code === 2 ? pixels[code * (SHADES + 1) + Math.round(growthShade(growth[first + ib], gMax) * SHADES)] : stable;
    }
  }
  ctx.putImageData(img, 0, 0);
  return { canvas, gMax };
}

/** Boundary columns (stabilityBoundaries' or kappaRegion's {b, counts, intervals}) joined into the region's edges by the core. */
export const tracksOf = (core, res) => core.boundaryTracks(res.b, res.counts, res.intervals);

export class MapRenderer {
  /**
   * `plotEl`: the plot's container; `hoverEl`, `legendEl`, `statusEl`: the readout, the legend
   * and the status line;
   * `describe(b, k)`: the hover line for (b, k); `onPick(b, k, bStep, kStep)`: the user picked
   * a point (click, drag or arrow keys), with the resolution of the gesture; `core`: the wasm
   * API, for the edges' tracks (boundaryTracks). The view may be built before the core starts:
   * until the first `setFrame` its frame is the unit square, with nothing drawn in it.
   */
  constructor({ plotEl, hoverEl, legendEl, statusEl, describe, onPick, core }) {
    Object.assign(this, { plotEl, hoverEl, legendEl, statusEl, describe, onPick, core });
    this.links = 0;
    this.bRange = [0, 1];
    this.kRange = [0, 1];
    this.point = null; // {b, k, perJoint}
    this.level = null; // {nb, nk, b, k, growth, verdict, range, canvas, gMax}
    this.columnB = []; // the b of each boundary column
    this.tracks = [];
    this.kMaxSearched = this.kRange[1];
    this.contour = null; // a level whose cells' edges are drawn when there are no tracks
    this.dragging = false;
    this.u = null;
    this.build();
    plotEl.addEventListener('keydown', (event) => {
      if (this.key(event)) event.preventDefault();
    });
  }

  size() {
    const width = widthOf(this.plotEl, 260, 480);
    // Narrow screens get a taller map, so that the plot area stays near square.
    const height = Math.round(Math.min(560, Math.max(260, width < 520 ? width * 0.95 : width * 0.62)));
    return { width, height };
  }

  build() {
    const th = theme();
    this.u?.destroy();
    // No grid over the cells; ticks in the text colour.
    const axis = (label) => ({ ...axisStyle(th), label, grid: { show: false }, ticks: { stroke: th.fg, width: 1, size: 6 } });
    const { width, height } = this.size();
    const opts = {
      height,
      scales: {
        x: { time: false, auto: false, range: () => this.bRange },
        k: { auto: false, range: () => this.kRange },
      },
      axes: [
        { ...axis('aspect ratio b'), scale: 'x' },
        { ...axis('stiffness k'), scale: 'k' },
      ],
      series: [{}, { scale: 'k', label: 'k', stroke: 'transparent', points: { show: false } }],
      hooks: {
        drawClear: [(u) => this.drawCells(u)],
        draw: [(u) => this.drawOverlay(u)],
        setCursor: [(u) => this.hover(u)],
      },
    };
    this.u = newPlot(this.plotEl, opts, [this.bRange.slice(), [null, null]], width);
    this.attachPointer();
    this.hover(this.u);
  }

  /** Re-creates the plot (theme change). */
  rebuild() {
    this.build();
    this.legend();
  }

  /** Follows the container's size; true if the plot changed size. */
  resize() {
    const { width, height } = this.size();
    if (!this.u || (this.u.width === width && this.u.height === height)) return false;
    this.u.setSize({ width, height });
    return true;
  }

  /** The plot area's size in device pixels: the finest grid worth computing (capped). */
  fullGrid() {
    const bbox = this.u.bbox;
    return {
      nb: Math.max(MIN_CELLS, Math.min(512, Math.round(bbox.width))),
      nk: Math.max(MIN_CELLS, Math.min(512, Math.round(bbox.height))),
    };
  }

  /** The number of boundary columns worth computing across the plot (every other pixel, 16 to 320). */
  edgeColumns() {
    return Math.max(16, Math.min(Math.round(this.u.bbox.width / 2), 320));
  }

  /** The axes' ranges and the number of links (N = 1 has no edges). */
  setFrame(links, bRange, kRange) {
    const moved = bRange[0] !== this.bRange[0] || bRange[1] !== this.bRange[1] || kRange[0] !== this.kRange[0] || kRange[1] !== this.kRange[1];
    this.links = links;
    this.bRange = bRange.slice();
    this.kRange = kRange.slice();
    if (moved) {
      this.u.setScale('x', { min: this.bRange[0], max: this.bRange[1] });
      this.u.setScale('k', { min: this.kRange[0], max: this.kRange[1] });
    }
  }

  /** The current point: `{b, k, perJoint}` (k NaN for one link). */
  setPoint(point) {
    this.point = point;
    this.redraw();
  }

  /** Draws the cells of `level` ({nb, nk, b, k, growth, verdict, range}). */
  setLevel(level) {
    this.rasterize(level);
    this.level = level;
    this.redraw();
    this.legend();
  }

  /**
   * Makes the image of `level`'s cells (one pixel a cell) ahead of `setLevel`, so that a caller
   * can spread the work of showing a large map over several tasks.
   */
  rasterize(level) {
    if (!level.canvas) Object.assign(level, raster(level));
  }

  /** Builds the staircase of `level`'s cells for the current plot frame ahead of `setContour`. */
  prepareContour(level) {
    this.contourOf(this.u, level);
  }

  /**
   * The stable region's edges: boundary columns (stabilityBoundaries' {b, counts, intervals})
   * searched up to `kMax`; drawn now, or with the next redraw (`redraw: false`: the caller adds
   * to them first).
   */
  setBoundaries(columns, kMax, { redraw = true } = {}) {
    this.columnB = Array.from(columns.b);
    this.kMaxSearched = kMax;
    this.tracks = tracksOf(this.core, columns);
    if (redraw) this.redraw();
  }

  /** No edges but those of the cells of `level` (or none at all). */
  setContour(level) {
    this.contour = level;
    this.redraw();
  }

  /** Forgets the edges of the previous map. */
  clearEdges() {
    this.columnB = [];
    this.tracks = [];
    this.contour = null;
  }

  redraw() {
    this.u.redraw(false, false);
  }

  status(text, isError = false) {
    showStatus(this.statusEl, text, isError);
  }

  /** The status line of a map of `label` cells, complete (`final`) or being refined. */
  describeLevel(level, label, final) {
    // The core's counts (no pass over the cells here).
    const { counts } = level;
    const share = (c) => `${Math.round((100 * c) / level.verdict.length)}%`;
    this.status(
      `${final ? 'Map' : 'Refining the map'}: ${label} cells for N = ${this.links}; ` +
        `stable ${share(counts[0])}, divergence ${share(counts[1])}, flutter ${share(counts[2])}` +
        `${final ? '.' : '…'}`,
    );
  }

  legend() {
    const gMax = this.level?.gMax ?? 0;
    const swatch = (code) => {
      const c = document.createElement('canvas');
      c.width = 60;
      c.height = 12;
      c.className = 'swatch';
      const ctx = c.getContext('2d');
      for (let x = 0; x < 60; x++) {
        ctx.fillStyle = css(cellColor(code, code === 0 ? 0 : x / 59));
        ctx.fillRect(x, 0, 1, 12);
      }
      return c;
    };
    this.legendEl.replaceChildren(
      ...VERDICTS.map((verdict, code) => h('span', { class: 'legend-item' }, swatch(code), ` ${verdict}`)),
      h('span', { class: 'legend-note' }, `unstable cells: pale = slow growth, dark = fast (up to ${fmt(gMax, 3)}); black lines: edges of the stable region; ring: current (b, k)`),
    );
  }

  /** uPlot hook: the cells, under everything else. */
  drawCells(u) {
    const { ctx } = u;
    const { left, top, width, height } = u.bbox;
    const th = theme();
    ctx.save();
    ctx.fillStyle = th.panel;
    ctx.fillRect(left, top, width, height);
    const level = this.level;
    if (level) {
      // The level's own ranges (the axes may have moved on while it was being replaced).
      const [[b0, b1], [k0, k1]] = level.range;
      const x0 = u.valToPos(b0, 'x', true);
      const x1 = u.valToPos(b1, 'x', true);
      const y0 = u.valToPos(k1, 'k', true);
      const y1 = u.valToPos(k0, 'k', true);
      ctx.beginPath();
      ctx.rect(left, top, width, height);
      ctx.clip();
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(level.canvas, x0, y0, x1 - x0, y1 - y0);
    }
    ctx.restore();
    Object.assign(u.ctx.canvas.dataset, {
      bMin: String(this.bRange[0]),
      bMax: String(this.bRange[1]),
      kMin: String(this.kRange[0]),
      kMax: String(this.kRange[1]),
      plotLeft: String(left),
      plotTop: String(top),
      plotWidth: String(width),
      plotHeight: String(height),
      pxRatio: String(uPlot.pxRatio ?? window.devicePixelRatio ?? 1),
    });
  }

  /** uPlot hook: boundary curves and the marker, over the cells and axes. */
  drawOverlay(u) {
    const { ctx } = u;
    const { left, top, width, height } = u.bbox;
    const px = uPlot.pxRatio ?? 1;
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, width, height);
    ctx.clip();
    ctx.strokeStyle = '#000';
    ctx.lineWidth = 2 * px;
    ctx.lineJoin = 'round';
    if (this.links >= 2 && this.tracks.length) this.drawTracks(u);
    else if (this.links >= 2 && this.contour) this.drawContour(u, this.contour);
    if (this.point) this.drawMarker(u, this.point, px);
    ctx.restore();
  }

  drawTracks(u) {
    const { ctx } = u;
    const X = (b) => u.valToPos(b, 'x', true);
    const Y = (k) => u.valToPos(k, 'k', true);
    const kTop = this.kMaxSearched * (1 - 1e-9);
    const edge = (points, key, skip) => {
      ctx.beginPath();
      let pen = false;
      for (const p of points) {
        if (skip(p[key])) {
          pen = false;
          continue;
        }
        if (pen) ctx.lineTo(X(p.b), Y(p[key]));
        else ctx.moveTo(X(p.b), Y(p[key]));
        pen = true;
      }
      ctx.stroke();
    };
    const cap = (p) => {
      ctx.beginPath();
      ctx.moveTo(X(p.b), Y(p.lo));
      ctx.lineTo(X(p.b), Y(p.hi));
      ctx.stroke();
    };
    const last = this.columnB.length - 1;
    for (const t of this.tracks) {
      // Extend the edges to the located ends of the track in b (see MapView.locateTrackEnds).
      const pts = t.points.slice();
      if (t.capStart !== undefined) pts.unshift({ ...pts[0], b: t.capStart });
      if (t.capEnd !== undefined) pts.push({ ...pts[pts.length - 1], b: t.capEnd });
      edge(pts, 'lo', (v) => v <= 0);
      edge(pts, 'hi', (v) => v >= kTop);
      if (t.start > 0) cap(pts[0]);
      if (t.end < last) cap(pts[pts.length - 1]);
    }
  }

  /**
   * The staircase between stable and unstable cells: exactly where the colours change (a path
   * built once per level and plot frame, stroked at every redraw).
   */
  drawContour(u, c) {
    u.ctx.stroke(this.contourOf(u, c));
  }

  /** The staircase path of `c`'s cells in the plot frame of `u` (built once per level and frame). */
  contourOf(u, c) {
    const frame = [u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height, ...this.bRange, ...this.kRange].join();
    if (this.contourPath?.level !== c || this.contourPath.frame !== frame) {
      const [[b0, b1], [k0, k1]] = c.range;
      const xs = Array.from({ length: c.nb + 1 }, (_, i) => u.valToPos(b0 + ((b1 - b0) * i) / c.nb, 'x', true));
      const ys = Array.from({ length: c.nk + 1 }, (_, j) => u.valToPos(k0 + ((k1 - k0) * j) / c.nk, 'k', true));
      const path = new Path2D();
      // (Locals for what the loop reads at every cell: it often runs while still cold.)
      const { nb, nk, verdict: v } = c;
      for (let ik = 0; ik < nk; ik++) {
        const row = ik * nb;
        const y0 = ys[ik];
        const y1 = ys[ik + 1];
        const below = ik + 1 < nk;
        for (let ib = 0; ib < nb; ib++) {
          const i = row + ib;
          const here = v[i] === 0;
          if (ib + 1 < nb && (v[i + 1] === 0) !== here) {
            path.moveTo(xs[ib + 1], y0);
            path.lineTo(xs[ib + 1], y1);
          }
          if (below && (v[i + nb] === 0) !== here) {
            path.moveTo(xs[ib], y1);
            path.lineTo(xs[ib + 1], y1);
          }
        }
      }
      this.contourPath = { level: c, frame, path };
    }
    return this.contourPath.path;
  }

  drawMarker(u, p, px) {
    const { ctx } = u;
    const x = u.valToPos(p.b, 'x', true);
    // One link has no k: the marker sits mid-height.
    const y = Number.isFinite(p.k) ? u.valToPos(p.k, 'k', true) : u.bbox.top + u.bbox.height / 2;
    ctx.lineWidth = 3 * px;
    ctx.strokeStyle = '#fff';
    ctx.beginPath();
    ctx.arc(x, y, 7 * px, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.lineWidth = 1.6 * px;
    ctx.strokeStyle = '#000';
    ctx.setLineDash(p.perJoint ? [3 * px, 2 * px] : []);
    ctx.beginPath();
    ctx.arc(x, y, 7 * px, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = '#000';
    ctx.beginPath();
    ctx.arc(x, y, 1.8 * px, 0, 2 * Math.PI);
    ctx.fill();
  }

  /** (b, k) under a point of the plot area given in CSS pixels relative to it. */
  valuesAt(cssX, cssY) {
    return { b: this.u.posToVal(cssX, 'x'), k: this.u.posToVal(cssY, 'k') };
  }

  hover(u) {
    const { left, top } = u.cursor;
    if (left === undefined || left < 0 || top < 0) {
      this.hoverEl.textContent = 'Point at the map for (b, k), the verdict and the growth rate; click or drag to move the current point.';
      return;
    }
    if (this.dragging) return;
    const { b, k } = this.valuesAt(left, top);
    this.hoverEl.textContent = this.describe(b, k);
  }

  attachPointer() {
    const over = this.u.over;
    const pick = (event) => {
      const rect = over.getBoundingClientRect();
      const x = Math.min(Math.max(event.clientX - rect.left, 0), rect.width);
      const y = Math.min(Math.max(event.clientY - rect.top, 0), rect.height);
      const { b, k } = this.valuesAt(x, y);
      const bStep = (this.bRange[1] - this.bRange[0]) / 2000;
      const kStep = (this.kRange[1] - this.kRange[0]) / 2000;
      this.onPick(b, k, bStep, kStep);
    };
    let frame = 0;
    let lastEvent = null;
    over.addEventListener('pointerdown', (event) => {
      if (event.button !== 0) return;
      this.dragging = true;
      over.setPointerCapture?.(event.pointerId);
      pick(event);
      event.preventDefault();
    });
    over.addEventListener('pointermove', (event) => {
      if (!this.dragging) return;
      lastEvent = event;
      if (!frame) {
        frame = requestAnimationFrame(() => {
          frame = 0;
          if (lastEvent) pick(lastEvent);
        });
      }
    });
    const end = () => {
      this.dragging = false;
    };
    over.addEventListener('pointerup', end);
    over.addEventListener('pointercancel', end);
  }

  /** Keyboard (the plot's own keydown): arrows move the point by 1% of the range (10% with Shift). */
  key(event) {
    if (!this.point) return false;
    const frac = event.shiftKey ? 0.1 : 0.01;
    const db = (this.bRange[1] - this.bRange[0]) * frac;
    const dk = (this.kRange[1] - this.kRange[0]) * frac;
    let { b, k } = this.point;
    if (!Number.isFinite(k)) k = (this.kRange[0] + this.kRange[1]) / 2;
    if (event.key === 'ArrowLeft') b -= db;
    else if (event.key === 'ArrowRight') b += db;
    else if (event.key === 'ArrowUp') k += dk;
    else if (event.key === 'ArrowDown') k -= dk;
    else return false;
    b = Math.min(Math.max(b, this.bRange[0]), this.bRange[1]);
    k = Math.min(Math.max(k, this.kRange[0]), this.kRange[1]);
    this.onPick(b, k, db / 20, dk / 20);
    return true;
  }

  /** Device-pixel position of (b, k) on the plot's canvas, and its client position. */
  pixelOf(b, k) {
    const u = this.u;
    const rect = u.over.getBoundingClientRect();
    return {
      canvasX: Math.round(u.valToPos(b, 'x', true)),
      canvasY: Math.round(u.valToPos(k, 'k', true)),
      clientX: rect.left + u.valToPos(b, 'x'),
      clientY: rect.top + u.valToPos(k, 'k'),
    };
  }

  canvas() {
    return this.u.ctx.canvas;
  }
}
