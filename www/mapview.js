// (a) The stability map in the (b, k) plane for the current N (the paper's Figs. 3 and 5):
// growth rate shaded per cell, the verdicts told apart by hue, the stable region's crisp edges
// (stabilityBoundaries) drawn over the cells, and the current point. uPlot draws the axes; the
// cell raster, the curves and the marker are drawn here on uPlot's canvas.
//
// The map is computed by a pool of workers. For N <= 3 (closed form, milliseconds) it goes
// straight to the plot's size in device pixels, with the stable region's edges from
// stabilityBoundaries. Longer chains start with 32 x 32, which measures the cost per cell;
// the first complete map is then the largest grid that fits a time budget, refined to the
// plot's size afterwards, and the edges are those of the computed cells (or, where affordable,
// stabilityBoundaries). The ends of each edge in b are located by bisection on the core's
// verdict, not left at the nearest computed column. A progress bar appears when anything
// takes longer than half a second; a new N or new ranges cancel the work in flight.
/* global uPlot */
import { cellColor, css, growthShade, theme, VERDICTS } from './colors.js';
import { fluidArgs } from './describe.js';
import { fmt, h } from './format.js';
import { Cancelled } from './pool.js';
import { boundaryColumns } from './edges.js';

/** Cell centres of `n` equal cells over [lo, hi]. */
function centres(lo, hi, n) {
  const out = new Float64Array(n);
  for (let i = 0; i < n; i++) out[i] = lo + ((hi - lo) * (i + 0.5)) / n;
  return out;
}

/** Splits `n` columns into about `parts` contiguous chunks [i0, i1). */
function chunks(n, parts) {
  const count = Math.max(1, Math.min(n, parts));
  const out = [];
  for (let c = 0; c < count; c++) {
    const i0 = Math.floor((n * c) / count);
    const i1 = Math.floor((n * (c + 1)) / count);
    if (i1 > i0) out.push([i0, i1]);
  }
  return out;
}

/** Groups the stable intervals of consecutive columns into tracks (one per region edge pair). */
function tracksOf(columns) {
  const tracks = [];
  let active = [];
  columns.forEach((col, i) => {
    const used = new Set();
    const next = [];
    for (const [lo, hi] of col.intervals) {
      const t = active.find((tr) => !used.has(tr) && lo <= tr.last[1] && hi >= tr.last[0]);
      const point = { b: col.b, lo, hi };
      if (t) {
        used.add(t);
        t.points.push(point);
        t.last = [lo, hi];
        t.end = i;
        next.push(t);
      } else {
        const fresh = { points: [point], last: [lo, hi], start: i, end: i };
        tracks.push(fresh);
        next.push(fresh);
      }
    }
    active = next;
  });
  return tracks;
}

/** Time budget (ms of wall-clock time) of the first complete map; refinement comes after. */
const FIRST_MAP_BUDGET_MS = 7000;
/** Time budget of each later refinement step. */
const REFINE_BUDGET_MS = 30000;
/** The progress bar appears when a computation runs longer than this. */
const PROGRESS_DELAY_MS = 500;
/** Dense eigen-solves of one interval search (scan points and root-finding), for its cost. */
const SOLVES_PER_SEARCH = 500;
/**
 * Dense eigen-solves per column of the boundaries by continuation in b after the first column
 * of each worker's share (a full search), as the core's cost estimate
 * (map::SOLVES_PER_CONTINUED_COLUMN).
 */
const SOLVES_PER_CONTINUED_COLUMN = 40;
/** Shade steps of the cell colours (precomputed per verdict). */
const SHADES = 1024;
/** Bisection steps locating the end of an edge in b (2^-30 of the column spacing). */
const EDGE_STEPS = 30;

export class MapView {
  /**
   * `root`: the view's section; `pool`: a Pool of workers; `onPick(b, k)`: the user picked a
   * point; `describe(b, k)`: a line about (b, k) for the hover readout; `onStart()`: a new
   * computation started; `onReady()`: its first full map was drawn; `single(b)`: eigen() of
   * one link (the N = 1 "map"); `direct`: {map}, the core's stabilityMap on this thread, used
   * for the maps of N <= 3 only (closed form: milliseconds, and no worker round trip before
   * the first map).
   */
  constructor({ plotEl, hoverEl, statusEl, legendEl, pool, onPick, describe, onReady, onStart, single, direct, kMaxSearch }) {
    /** The largest upper end of an interval search (the core's limits().kMaxSearch). */
    this.kMaxSearch = kMaxSearch;
    this.onStart = onStart;
    this.direct = direct;
    this.single = single;
    this.plotEl = plotEl;
    this.hoverEl = hoverEl;
    this.statusEl = statusEl;
    this.legendEl = legendEl;
    this.pool = pool;
    this.onPick = onPick;
    this.describe = describe;
    this.onReady = onReady;
    this.links = 2;
    this.bRange = [0.01, 1.5];
    this.kRange = [0, 2];
    this.point = null; // {b, k, perJoint}
    this.level = null; // {nb, nk, b, k, growth, verdict, gMax, canvas}
    this.tracks = [];
    this.kMaxSearched = 2;
    this.computed = null; // key of the last started computation
    this.fullSize = null;
    this.u = null;
    this.dragging = false;
    this.contour = null; // edges of the computed cells, when the boundaries are too costly
    this.progressEl = document.createElement('progress');
    this.progressEl.className = 'map-progress';
    this.progressEl.max = 1;
    this.progressEl.value = 0;
    this.progressEl.hidden = true;
    this.progressEl.setAttribute('aria-label', 'Progress of the map computation');
    this.statusEl.before(this.progressEl);
    this.progressTimer = 0;
    this.build();
  }

  /** Shows the progress bar if the computation is still running after PROGRESS_DELAY_MS. */
  progressStart() {
    clearTimeout(this.progressTimer);
    this.progressEl.hidden = true;
    this.progressEl.removeAttribute('value');
    this.progressTimer = setTimeout(() => {
      this.progressEl.hidden = false;
    }, PROGRESS_DELAY_MS);
  }

  progress(fraction) {
    this.progressEl.value = Math.max(0, Math.min(1, fraction));
  }

  progressEnd() {
    clearTimeout(this.progressTimer);
    this.progressEl.hidden = true;
  }

  size() {
    const width = Math.max(260, Math.floor(this.plotEl.clientWidth || 480));
    // Narrow screens get a taller map, so that the plot area stays near square.
    const height = Math.round(Math.min(560, Math.max(260, width < 520 ? width * 0.95 : width * 0.62)));
    return { width, height };
  }

  build() {
    const th = theme();
    this.u?.destroy();
    const axis = (label) => ({
      label,
      stroke: th.fg,
      grid: { show: false },
      ticks: { stroke: th.fg, width: 1, size: 6 },
      font: '12px system-ui, sans-serif',
      labelFont: '13px system-ui, sans-serif',
    });
    const opts = {
      ...this.size(),
      legend: { show: false },
      cursor: { drag: { x: false, y: false, setScale: false }, points: { show: false } },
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
    this.u = new uPlot(opts, [this.bRange.slice(), [null, null]], this.plotEl);
    this.u.root.setAttribute('aria-hidden', 'true');
    this.attachPointer();
  }

  /** Re-creates the plot (theme change). */
  rebuild() {
    this.build();
  }

  resize() {
    const { width, height } = this.size();
    if (!this.u || (this.u.width === width && this.u.height === height)) return;
    this.u.setSize({ width, height });
    const want = this.wantedFullSize();
    if (this.fullSize && (want.nb > this.fullSize.nb * 1.25 || want.nk > this.fullSize.nk * 1.25)) {
      clearTimeout(this.resizeTimer);
      this.resizeTimer = setTimeout(() => this.compute(true), 400);
    }
  }

  /** Applies the page state; starts a new computation when N or the ranges changed. */
  setState(state) {
    const rangesChanged =
      state.bRange[0] !== this.bRange[0] || state.bRange[1] !== this.bRange[1] ||
      state.kRange[0] !== this.kRange[0] || state.kRange[1] !== this.kRange[1];
    const linksChanged = state.links !== this.links;
    this.links = state.links;
    // The fluid model (hydro, gap) changes every cell: a new computation.
    this.fluid = state.links > 1 ? fluidArgs(state) : {};
    const fluidKey = JSON.stringify(this.fluid);
    const fluidChanged = fluidKey !== this.fluidKey;
    this.fluidKey = fluidKey;
    this.bRange = state.bRange.slice();
    this.kRange = state.kRange.slice();
    const ks = state.k;
    const k = ks.length ? ks.reduce((a, x) => a + x, 0) / ks.length : NaN;
    this.point = { b: state.b, k, perJoint: ks.length > 1 && !ks.every((x) => x === ks[0]) };
    if (rangesChanged) {
      this.u.setScale('x', { min: this.bRange[0], max: this.bRange[1] });
      this.u.setScale('k', { min: this.kRange[0], max: this.kRange[1] });
    }
    if (rangesChanged || linksChanged || fluidChanged || this.computed === null) this.compute();
    else this.u.redraw(false, false);
  }

  /** Full-size grid wanted for the current plot (device pixels of the plot area, capped). */
  wantedFullSize() {
    const bbox = this.u.bbox;
    return {
      nb: Math.max(32, Math.min(512, Math.round(bbox.width))),
      nk: Math.max(32, Math.min(512, Math.round(bbox.height))),
    };
  }

  cancel() {
    this.pool.cancel();
  }

  async compute(force = false) {
    const key = JSON.stringify([this.links, this.bRange, this.kRange, this.fluidKey]);
    if (!force && key === this.computed) return;
    this.computed = key;
    this.pool.cancel();
    this.fullSize = null;
    this.onStart?.();
    if (this.links < 2) {
      // One rigid ellipse: no joint, so k plays no role; the verdict depends on b alone.
      this.columns = [];
      this.tracks = [];
      try {
        const nb = this.wantedFullSize().nb;
        const bs = centres(this.bRange[0], this.bRange[1], nb);
        const growth = new Float64Array(nb);
        const verdict = new Uint8Array(nb);
        bs.forEach((b, i) => {
          const r = this.single(b);
          growth[i] = r.growthRate;
          verdict[i] = Math.max(0, VERDICTS.indexOf(r.verdict));
        });
        const level = { nb, nk: 1, b: bs, k: centres(this.kRange[0], this.kRange[1], 1), growth, verdict, cpu: 0, range: [this.bRange.slice(), this.kRange.slice()] };
        this.fullSize = { nb, nk: 1 };
        this.show(level, `${nb} values of b`, true);
        this.status('One rigid ellipse has no joint, so k plays no role: it is unstable (divergence) for b < 1 and stable for b > 1, moving along its major axis.');
        this.plotEl.dataset.mapStatus = 'ready';
        this.onReady?.();
      } catch (err) {
        this.plotEl.dataset.mapStatus = 'error';
        this.status(`The map could not be computed: ${err instanceof Error ? err.message : String(err)}`, true);
      }
      return;
    }
    this.plotEl.dataset.mapStatus = 'computing';
    this.progressStart();
    const links = this.links;
    const kMax = Math.min(this.kRange[1], this.kMaxSearch);
    const workers = this.pool.size;
    const started = performance.now();
    const want = this.wantedFullSize();
    this.tracks = [];
    this.columns = [];
    this.contour = null;
    try {
      if (links <= 3) {
        // The closed form costs well under a microsecond a cell: the plot's size at once (the
        // first map on this thread when the page offers it: no worker round trip before the
        // map is on screen), with the edges of its cells, which at this size are within a pixel of the
        // true ones; then the edges located by root-finding (stabilityBoundaries) in the
        // workers, a coarse set (the map is then complete) and a fine one.
        // Only the page's first map: later ones go to the workers, so that an animation
        // running meanwhile keeps its frame rate.
        const direct = this.direct && !this.directUsed;
        this.directUsed = true;
        const full = direct
          ? this.levelDirect(links, want.nb, want.nk)
          : await this.runLevel(links, want.nb, want.nk, workers);
        this.setContour(full);
        this.show(full, `${full.nb} × ${full.nk}`);
        const fine = Math.max(16, Math.min(Math.round(this.u.bbox.width / 2), 320));
        for (const cols of fine > 48 ? [48, fine] : [fine]) {
          const bnd = await this.runBoundaries(links, cols, kMax, workers);
          this.setBoundaries(bnd.columns, kMax);
          await this.locateTrackEnds(links);
          if (this.plotEl.dataset.mapStatus !== 'ready') this.ready(full);
        }
        return;
      }
      const first = await this.runLevel(links, 32, 32, workers);
      this.show(first, '32 × 32');
      this.setContour(first);
      const perCell = Math.max(first.cpu / (32 * 32), 1e-4); // worker-ms per cell
      const fit = (budgetMs) => {
        let { nb, nk } = want;
        const cells = Math.min(nb * nk, (budgetMs * workers) / perCell);
        if (cells < nb * nk) {
          const scale = Math.sqrt(cells / (nb * nk));
          nb = Math.max(32, Math.floor(nb * scale));
          nk = Math.max(32, Math.floor(nk * scale));
        }
        return { nb, nk };
      };
      const left = FIRST_MAP_BUDGET_MS - (performance.now() - started);
      let size = fit(Math.max(0, left));
      let full = first;
      if (size.nb * size.nk >= 1.5 * 32 * 32) {
        full = await this.runLevel(links, size.nb, size.nk, workers);
      }
      // The edges: boundaries by continuation in b where affordable (one full interval search
      // per worker's share of the columns, SOLVES_PER_CONTINUED_COLUMN dense solves for each
      // further column, a dense solve costing at most about twice a swept cell) at as many
      // columns as half the budget allows, else the computed cells'.
      const solve = 2 * perCell;
      const affordable = Math.floor(
        ((0.5 * FIRST_MAP_BUDGET_MS * workers) / solve - workers * SOLVES_PER_SEARCH) / SOLVES_PER_CONTINUED_COLUMN,
      );
      const cols = Math.min(Math.max(16, Math.min(Math.round(this.u.bbox.width / 2), 320)), affordable);
      if (cols >= 16) {
        const bnd = await this.runBoundaries(links, cols, kMax, workers);
        this.setBoundaries(bnd.columns, kMax);
        await this.locateTrackEnds(links);
      } else {
        this.setContour(full);
      }
      this.show(full, `${full.nb} × ${full.nk}`);
      this.ready(full);
      // Refine towards the plot's size, a budgeted step at a time.
      for (;;) {
        size = fit(REFINE_BUDGET_MS);
        if (size.nb * size.nk < 1.5 * full.nb * full.nk) break;
        this.progressStart();
        const finer = await this.runLevel(links, size.nb, size.nk, workers);
        full = finer;
        if (this.contour) this.setContour(full);
        this.show(full, `${full.nb} × ${full.nk}`, true);
        this.fullSize = { nb: full.nb, nk: full.nk };
        this.plotEl.dataset.mapGrid = `${full.nb}x${full.nk}`;
        this.progressEnd();
      }
    } catch (err) {
      if (err instanceof Cancelled) return;
      this.progressEnd();
      this.plotEl.dataset.mapStatus = 'error';
      this.status(`The map could not be computed: ${err instanceof Error ? err.message : String(err)}`, true);
    }
  }

  /** The first complete map is on screen. */
  ready(full) {
    this.fullSize = { nb: full.nb, nk: full.nk };
    if (this.level === full) this.statusOf(full, `${full.nb} × ${full.nk}`, true);
    else this.show(full, `${full.nb} × ${full.nk}`, true);
    this.plotEl.dataset.mapGrid = `${full.nb}x${full.nk}`;
    this.plotEl.dataset.mapStatus = 'ready';
    this.progressEnd();
    this.onReady?.();
  }

  /**
   * Where a track of stable intervals starts or ends between two boundary columns, its end in
   * b is located by bisection on the core's verdict at the middle k of the nearest interval,
   * so that the edge is drawn where the region ends rather than at the last column computed.
   */
  async locateTrackEnds(links) {
    const tasks = this.trackEndTasks(links);
    if (!tasks.length) return;
    // Once the map is declared complete, background work leaves its status line alone.
    if (this.plotEl.dataset.mapStatus !== 'ready') this.status('Locating the ends of the stable region in b…');
    let done = 0;
    await this.pool.runAll(tasks, (task, res) => {
      task.track[task.key] = res.b;
      this.progress(++done / tasks.length);
    });
    this.u.redraw(false, false);
  }

  /** The bisections of locateTrackEnds, one per end of a track between two columns. */
  trackEndTasks(links) {
    const cols = this.columns ?? [];
    const last = cols.length - 1;
    const tasks = [];
    for (const t of this.tracks) {
      const ends = [];
      if (t.start > 0) ends.push(['capStart', t.points[0], cols[t.start - 1].b]);
      if (t.end < last) ends.push(['capEnd', t.points[t.points.length - 1], cols[t.end + 1].b]);
      for (const [key, p, outside] of ends) {
        const k = 0.5 * (p.lo + p.hi);
        tasks.push({ op: 'edgeInB', track: t, key, args: { links, k, bStable: p.b, bUnstable: outside, steps: EDGE_STEPS } });
      }
    }
    return tasks;
  }

  /** Edges of the stable cells of `level` (drawn where the colours change). */
  setContour(level) {
    this.contour = level;
    this.u.redraw(false, false);
  }

  status(text, isError = false) {
    this.statusEl.textContent = text;
    this.statusEl.classList.toggle('error-text', isError);
  }

  /** A level computed in one call on this thread (N <= 3 only: milliseconds). */
  levelDirect(links, nb, nk) {
    const [b0, b1] = this.bRange;
    const [k0, k1] = this.kRange;
    const bs = centres(b0, b1, nb);
    const kc = centres(k0, k1, nk);
    const started = performance.now();
    const res = this.direct.map({ links, b: [bs[0], bs[nb - 1], nb], k: [kc[0], kc[nk - 1], nk], ...this.fluid });
    return { nb, nk, b: bs, k: kc, growth: res.growthRate, verdict: res.verdict, cpu: performance.now() - started, range: [this.bRange.slice(), this.kRange.slice()] };
  }

  async runLevel(links, nb, nk, workers) {
    const [b0, b1] = this.bRange;
    const [k0, k1] = this.kRange;
    const bs = centres(b0, b1, nb);
    const kc = centres(k0, k1, nk);
    const growth = new Float64Array(nb * nk);
    const verdict = new Uint8Array(nb * nk);
    const parts = chunks(nb, nb >= 128 ? workers * 6 : workers);
    let done = 0;
    let cpu = 0;
    const tasks = parts.map(([i0, i1]) => ({
      op: 'map',
      i0,
      i1,
      args: { links, b: [bs[i0], bs[i1 - 1], i1 - i0], k: [kc[0], kc[nk - 1], nk], ...this.fluid },
    }));
    const quiet = this.plotEl.dataset.mapStatus === 'ready';
    if (!quiet) this.status(`Computing the map, ${nb} × ${nk} cells…`);
    await this.pool.runAll(tasks, (task, res) => {
      const w = task.i1 - task.i0;
      for (let ik = 0; ik < nk; ik++) {
        for (let ib = 0; ib < w; ib++) {
          growth[ik * nb + task.i0 + ib] = res.growthRate[ik * w + ib];
          verdict[ik * nb + task.i0 + ib] = res.verdict[ik * w + ib];
        }
      }
      cpu += res.elapsed;
      done += w;
      this.progress(done / nb);
      if (!quiet) this.status(`Computing the map, ${nb} × ${nk} cells: ${Math.round((100 * done) / nb)}%`);
    });
    return { nb, nk, b: bs, k: kc, growth, verdict, cpu, range: [this.bRange.slice(), this.kRange.slice()] };
  }

  async runBoundaries(links, count, kMax, workers) {
    const [b0, b1] = this.bRange;
    const bs = centres(b0, b1, count);
    const columns = new Array(count);
    let cpu = 0;
    // One share of consecutive columns per worker: each share starts with a full interval
    // search and continues in b from there.
    const tasks = chunks(count, workers).map(([i0, i1]) => ({
      op: 'boundaries',
      i0,
      args: { links, b: [bs[i0], bs[i1 - 1], i1 - i0], kMax, ...this.fluid },
    }));
    if (this.plotEl.dataset.mapStatus !== 'ready') this.status(`Locating the edges of the stable region (${count} values of b)…`);
    let finished = 0;
    this.progress(0);
    await this.pool.runAll(tasks, (task, res) => {
      this.progress(++finished / tasks.length);
      boundaryColumns(res).forEach((col, i) => {
        columns[task.i0 + i] = col;
      });
      cpu += res.elapsed;
    });
    return { columns, cpu };
  }

  setBoundaries(columns, kMax) {
    this.columns = columns;
    this.kMaxSearched = kMax;
    this.tracks = tracksOf(columns);
    this.u.redraw(false, false);
  }

  show(level, label, final = false) {
    let gMax = 0;
    for (let i = 0; i < level.growth.length; i++) {
      if (level.verdict[i] !== 0 && level.growth[i] > gMax) gMax = level.growth[i];
    }
    level.gMax = gMax;
    const canvas = document.createElement('canvas');
    canvas.width = level.nb;
    canvas.height = level.nk;
    const ctx = canvas.getContext('2d');
    const img = ctx.createImageData(level.nb, level.nk);
    // One colour per verdict and shade step (SHADES steps: finer than the 8 bits of a channel).
    const lut = [0, 1, 2].map((code) => Array.from({ length: SHADES + 1 }, (_, q) => cellColor(code, q / SHADES)));
    for (let ik = 0; ik < level.nk; ik++) {
      const row = level.nk - 1 - ik;
      for (let ib = 0; ib < level.nb; ib++) {
        const i = ik * level.nb + ib;
        const c = (lut[level.verdict[i]] ?? lut[0])[Math.round(growthShade(level.growth[i], gMax) * SHADES)];
        const p = 4 * (row * level.nb + ib);
        img.data[p] = c[0];
        img.data[p + 1] = c[1];
        img.data[p + 2] = c[2];
        img.data[p + 3] = 255;
      }
    }
    ctx.putImageData(img, 0, 0);
    level.canvas = canvas;
    this.level = level;
    this.u.redraw(false, false);
    this.legend();
    this.statusOf(level, label, final);
  }

  statusOf(level, label, final) {
    const counts = [0, 0, 0];
    for (const v of level.verdict) counts[v]++;
    const share = (c) => `${Math.round((100 * c) / level.verdict.length)}%`;
    this.status(
      `${final ? 'Map' : 'Refining the map'}: ${label} cells for N = ${this.links}; ` +
        `stable ${share(counts[0])}, divergence ${share(counts[1])}, flutter ${share(counts[2])}` +
        `${final ? '.' : '…'}`,
    );
  }

  legend() {
    const el = this.legendEl;
    el.replaceChildren();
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
    el.append(
      h('span', { class: 'legend-item' }, swatch(0), ' stable'),
      h('span', { class: 'legend-item' }, swatch(1), ' divergence'),
      h('span', { class: 'legend-item' }, swatch(2), ' flutter'),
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
    const c = u.ctx.canvas;
    Object.assign(c.dataset, {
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
    if (this.links >= 2 && this.tracks.length) {
      const X = (b) => u.valToPos(b, 'x', true);
      const Y = (k) => u.valToPos(k, 'k', true);
      const kTop = this.kMaxSearched * (1 - 1e-9);
      ctx.strokeStyle = '#000';
      ctx.lineWidth = 2 * px;
      ctx.lineJoin = 'round';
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
      const last = (this.columns?.length ?? 1) - 1;
      for (const t of this.tracks) {
        // Extend the edges to the located ends of the track in b (see locateTrackEnds).
        const pts = t.points.slice();
        if (t.capStart !== undefined) pts.unshift({ ...pts[0], b: t.capStart });
        if (t.capEnd !== undefined) pts.push({ ...pts[pts.length - 1], b: t.capEnd });
        edge(pts, 'lo', (v) => v <= 0);
        edge(pts, 'hi', (v) => v >= kTop);
        const cap = (p) => {
          ctx.beginPath();
          ctx.moveTo(X(p.b), Y(p.lo));
          ctx.lineTo(X(p.b), Y(p.hi));
          ctx.stroke();
        };
        if (t.start > 0) cap(pts[0]);
        if (t.end < last) cap(pts[pts.length - 1]);
      }
    }
    const c = this.contour;
    if (this.links >= 2 && c && !this.tracks.length) {
      // The staircase between stable and unstable cells: exactly where the colours change.
      const [[b0, b1], [k0, k1]] = c.range;
      const xb = (i) => u.valToPos(b0 + ((b1 - b0) * i) / c.nb, 'x', true);
      const yk = (j) => u.valToPos(k0 + ((k1 - k0) * j) / c.nk, 'k', true);
      const st = (ib, ik) => c.verdict[ik * c.nb + ib] === 0;
      ctx.strokeStyle = '#000';
      ctx.lineWidth = 2 * px;
      ctx.beginPath();
      for (let ik = 0; ik < c.nk; ik++) {
        for (let ib = 0; ib < c.nb; ib++) {
          const here = st(ib, ik);
          if (ib + 1 < c.nb && st(ib + 1, ik) !== here) {
            ctx.moveTo(xb(ib + 1), yk(ik));
            ctx.lineTo(xb(ib + 1), yk(ik + 1));
          }
          if (ik + 1 < c.nk && st(ib, ik + 1) !== here) {
            ctx.moveTo(xb(ib), yk(ik + 1));
            ctx.lineTo(xb(ib + 1), yk(ik + 1));
          }
        }
      }
      ctx.stroke();
    }
    const p = this.point;
    if (p) {
      const x = u.valToPos(p.b, 'x', true);
      // One link has no k: the marker sits mid-height.
      const y = Number.isFinite(p.k) ? u.valToPos(p.k, 'k', true) : top + height / 2;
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
    ctx.restore();
  }

  /** (b, k) under a point of the plot area given in CSS pixels relative to it. */
  valuesAt(cssX, cssY) {
    const b = this.u.posToVal(cssX, 'x');
    const k = this.u.posToVal(cssY, 'k');
    return { b, k };
  }

  hover(u) {
    const { left, top } = u.cursor;
    if (left === undefined || left < 0 || top < 0) {
      this.hoverEl.textContent = 'Point at the map for (b, k), the verdict and the growth rate; click or drag to move the current point.';
      return;
    }
    const { b, k } = this.valuesAt(left, top);
    if (this.dragging) return;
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

  /** Keyboard: arrows move the point by 1% of the range (10% with Shift). */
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
    const x = u.valToPos(b, 'x', true);
    const y = u.valToPos(k, 'k', true);
    const rect = u.over.getBoundingClientRect();
    return {
      canvasX: Math.round(x),
      canvasY: Math.round(y),
      clientX: rect.left + u.valToPos(b, 'x'),
      clientY: rect.top + u.valToPos(k, 'k'),
    };
  }

  canvas() {
    return this.u.ctx.canvas;
  }

  csv() {
    const level = this.level;
    if (!level) return null;
    const lines = ['b,k,verdict,growth_rate'];
    for (let ik = 0; ik < level.nk; ik++) {
      for (let ib = 0; ib < level.nb; ib++) {
        const i = ik * level.nb + ib;
        lines.push(`${level.b[ib]},${level.k[ik]},${VERDICTS[level.verdict[i]]},${level.growth[i]}`);
      }
    }
    return lines.join('\n') + '\n';
  }
}

