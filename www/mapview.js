// (a) The stability map's scheduler: what to compute for the current N, b and k ranges and fluid
// model, in which order, on which thread; the drawing is maprender.js's.
//
// N <= 3 goes straight to the plot's size in device pixels, complete with the edges of its
// cells, which at that size are within a pixel of the true ones; the edges located by
// root-finding (stabilityBoundaries) follow. The paper's model (closed form, well under a
// microsecond a cell) computes the page's first map on its own thread (no worker round trip
// before it is on screen); the coupled fluid's (milliseconds a column) and every later map go
// to the workers, with a progress bar. Longer chains start with 32 x 32 in the workers, which
// measures the cost per cell; the first complete map is then the largest grid
// that fits a time budget, refined to the plot's size afterwards, and the edges are those of
// the computed cells or, where affordable, stabilityBoundaries. The ends of each edge in b are
// located by bisection on the core's verdict, not left at the nearest computed column. A
// progress bar appears when anything takes longer than half a second; a new N, new ranges or a
// new fluid model cancel the work in flight.
import { VERDICTS } from './colors.js';
import { describePoint, fluidArgs } from './describe.js';
import { boundaryColumns } from './edges.js';
import { afterPaint, mean, messageOf, uniform } from './format.js';
import { MapRenderer } from './maprender.js';
import { Progress } from './progress.js';
import { Cancelled } from './pool.js';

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

/** The chunks in the order ends first: c0, cn, c1, cn-1, ... (see `runLevel`). */
function endsFirst(list) {
  const out = [];
  for (let i = 0, j = list.length - 1; i <= j; i++, j--) {
    out.push(list[i]);
    if (j > i) out.push(list[j]);
  }
  return out;
}

/**
 * Whether the first map of `state` is computed on the page's thread (one link, and the paper's
 * model for N = 2, 3: see `computeFull`) rather than in the workers.
 */
export function firstMapOnThisThread(state) {
  return state.links < 2 || (state.links <= 3 && !fluidArgs(state).hydro);
}

/** Time budget (ms of wall-clock time) of the first complete map; refinement comes after. */
const FIRST_MAP_BUDGET_MS = 7000;
/** Time budget of each later refinement step. */
const REFINE_BUDGET_MS = 30000;
/** Columns of b per worker task of a coupled-fluid map. */
const COUPLED_COLUMNS_PER_TASK = 4;

export class MapView {
  /**
   * `plotEl`, `hoverEl`, `legendEl`, `onPick`: the renderer's (maprender.js);
   * `statusEl`: the status line (a progress bar is put before it); `pool`: a Pool of workers;
   * `onStart()`: a new computation started; `onReady()`: its first full map was drawn;
   * `core`: the wasm API on this thread, the renderer's too, for the map of one link (`eigen`)
   * and the first closed-form map (`stabilityMap`), `sweepGrid(state).kMax` (the upper end of
   * the interval searches) and its `limits()` (the dense eigen-solves of an interval search and
   * of each further column of the boundaries by continuation in b, for their cost).
   */
  constructor({ plotEl, hoverEl, statusEl, legendEl, pool, onPick, onReady, onStart, core }) {
    // The hover line: the core's verdict at (b, k) for the map's N and fluid.
    const describe = (b, k) => describePoint(core, this.links, b, k, this.fluid);
    this.render = new MapRenderer({ plotEl, hoverEl, legendEl, describe, onPick, core });
    this.plotEl = plotEl;
    this.statusEl = statusEl;
    this.pool = pool;
    this.core = core;
    this.limitsCache = null;
    this.onStart = onStart;
    this.onReady = onReady;
    // Until the first state: the renderer's frame.
    this.links = this.render.links;
    this.bRange = this.render.bRange.slice();
    this.kRange = this.render.kRange.slice();
    this.kMax = this.kRange[1];
    this.fluid = {};
    this.computed = null; // key of the last started computation
    this.fullSize = null;
    this.directUsed = false;
    this.bar = new Progress(statusEl, 'Progress of the map computation', 'progress map-progress');
  }

  /** The core's `limits()`, read when first needed (the view may be built before the core starts). */
  get limits() {
    this.limitsCache ??= this.core.limits();
    return this.limitsCache;
  }

  /** Re-creates the plot (theme change). */
  rebuild() {
    this.render.rebuild();
  }

  resize() {
    if (!this.render.resize()) return;
    const want = this.render.fullGrid();
    if (this.fullSize && (want.nb > this.fullSize.nb * 1.25 || want.nk > this.fullSize.nk * 1.25)) {
      clearTimeout(this.resizeTimer);
      this.resizeTimer = setTimeout(() => this.compute(true), 400);
    }
  }

  /** Applies the page state; starts a new computation when N, the ranges or the fluid changed. */
  setState(state) {
    this.links = state.links;
    this.bRange = state.bRange.slice();
    this.kRange = state.kRange.slice();
    // The upper end of the interval searches of the edges (the core's, as the sweep's).
    this.kMax = this.core.sweepGrid(state).kMax;
    this.fluid = state.links > 1 ? fluidArgs(state) : {};
    this.render.setFrame(this.links, this.bRange, this.kRange);
    this.render.setPoint({ b: state.b, k: mean(state.k), perJoint: !uniform(state.k) });
    this.compute();
  }

  cancel() {
    this.pool.cancel();
  }

  status(text, isError = false) {
    this.statusEl.textContent = text;
    this.statusEl.classList.toggle('error-text', isError);
  }

  failed(err) {
    this.bar.end();
    this.plotEl.dataset.mapStatus = 'error';
    this.status(`The map could not be computed: ${messageOf(err)}`, true);
  }

  async compute(force = false) {
    const key = JSON.stringify([this.links, this.bRange, this.kRange, this.fluid]);
    if (!force && key === this.computed) return;
    this.computed = key;
    this.pool.cancel();
    this.fullSize = null;
    this.render.clearEdges();
    this.onStart?.();
    if (this.links < 2) {
      this.computeOneLink();
      return;
    }
    this.plotEl.dataset.mapStatus = 'computing';
    this.bar.start();
    try {
      if (this.links <= 3) await this.computeFull();
      else await this.computeBudgeted();
    } catch (err) {
      if (!(err instanceof Cancelled)) this.failed(err);
    }
  }

  /** One rigid ellipse: no joint, so k plays no role; the verdict depends on b alone. */
  computeOneLink() {
    try {
      const nb = this.render.fullGrid().nb;
      const bs = centres(this.bRange[0], this.bRange[1], nb);
      const growth = new Float64Array(nb);
      const verdict = new Uint8Array(nb);
      bs.forEach((b, i) => {
        const r = this.core.eigen({ links: 1, b });
        growth[i] = r.growthRate;
        verdict[i] = Math.max(0, VERDICTS.indexOf(r.verdict));
      });
      const level = { nb, nk: 1, b: bs, k: centres(this.kRange[0], this.kRange[1], 1), growth, verdict, cpu: 0, range: [this.bRange.slice(), this.kRange.slice()] };
      this.ready(level);
      this.status('One rigid ellipse has no joint, so k plays no role: it is unstable (divergence) for b < 1 and stable for b > 1, moving along its major axis.');
    } catch (err) {
      this.failed(err);
    }
  }

  /**
   * N <= 3: the plot's size at once, complete with its cells' edges; then the edges located by
   * root-finding in the workers, a coarse set and a fine one. Only the page's first map of the
   * paper's model (the closed form: milliseconds) is computed on this thread: later ones go to
   * the workers, so that an animation running meanwhile keeps its frame rate.
   */
  async computeFull() {
    const links = this.links;
    const want = this.render.fullGrid();
    const direct = !this.directUsed && !this.fluid.hydro;
    this.directUsed = true;
    // In the workers, the first complete map goes before the other views' work (the sweep and
    // the run would otherwise take workers from it).
    const key = this.computed;
    if (direct) performance.mark('linkfish:map-start');
    const full = direct ? this.levelDirect(links, want.nb, want.nk) : await this.pool.urgently(() => this.runLevel(links, want.nb, want.nk));
    if (direct) performance.mark('linkfish:map-computed');
    else {
      // A map from the workers is shown in one go, its image and its cells' edges made in
      // tasks of their own before it, so that an animation running meanwhile keeps its frames.
      this.render.rasterize(full);
      await afterPaint();
      if (this.computed !== key) return;
      this.render.prepareContour(full);
      await afterPaint();
      if (this.computed !== key) return;
    }
    this.render.setContour(full);
    this.ready(full);
    // The page's first map is painted before the workers are started for its edges (unless a
    // new map has been asked for meanwhile).
    if (direct) {
      await afterPaint();
      if (this.computed !== key) return;
    }
    const kMax = this.kMax;
    const fine = this.render.edgeColumns();
    for (const cols of fine > 48 ? [48, fine] : [fine]) {
      const bnd = await this.runBoundaries(links, cols, kMax);
      // Drawn once, with the ends of their tracks located (one redraw of the plot less).
      this.render.setBoundaries(bnd.columns, kMax, { redraw: false });
      await this.locateTrackEnds(links);
    }
  }

  /** Longer chains: a coarse map measures the cost; budgets size the rest. */
  async computeBudgeted() {
    const links = this.links;
    const workers = this.pool.size;
    const started = performance.now();
    const want = this.render.fullGrid();
    const kMax = this.kMax;
    const first = await this.runLevel(links, 32, 32);
    this.show(first, '32 × 32');
    this.render.setContour(first);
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
    let size = fit(Math.max(0, FIRST_MAP_BUDGET_MS - (performance.now() - started)));
    let full = first;
    if (size.nb * size.nk >= 1.5 * 32 * 32) full = await this.runLevel(links, size.nb, size.nk);
    // The edges: boundaries by continuation in b where affordable (one full interval search
    // per worker's share of the columns, the core's estimate of dense solves for each further
    // column, a dense solve costing at most about twice a swept cell) at as many columns as
    // half the budget allows, else the computed cells'.
    const solve = 2 * perCell;
    const { solvesPerIntervalSearch, solvesPerContinuedColumn } = this.limits;
    const affordable = Math.floor(((0.5 * FIRST_MAP_BUDGET_MS * workers) / solve - workers * solvesPerIntervalSearch) / solvesPerContinuedColumn);
    const cols = Math.min(this.render.edgeColumns(), affordable);
    if (cols >= 16) {
      const bnd = await this.runBoundaries(links, cols, kMax);
      // Drawn once, with the ends of their tracks located (one redraw of the plot less).
      this.render.setBoundaries(bnd.columns, kMax, { redraw: false });
      await this.locateTrackEnds(links);
    } else {
      this.render.setContour(full);
    }
    this.ready(full);
    // Refine towards the plot's size, a budgeted step at a time.
    for (;;) {
      size = fit(REFINE_BUDGET_MS);
      if (size.nb * size.nk < 1.5 * full.nb * full.nk) break;
      this.bar.start();
      full = await this.runLevel(links, size.nb, size.nk);
      if (this.render.contour) this.render.setContour(full);
      this.show(full, `${full.nb} × ${full.nk}`, true);
      this.fullSize = { nb: full.nb, nk: full.nk };
      this.plotEl.dataset.mapGrid = `${full.nb}x${full.nk}`;
      this.bar.end();
    }
  }

  /** The first complete map is on screen. */
  ready(full) {
    this.fullSize = { nb: full.nb, nk: full.nk };
    if (this.render.level === full) this.statusOf(full, `${full.nb} × ${full.nk}`, true);
    else this.show(full, full.nk === 1 ? `${full.nb} values of b` : `${full.nb} × ${full.nk}`, true);
    this.plotEl.dataset.mapGrid = `${full.nb}x${full.nk}`;
    this.plotEl.dataset.mapStatus = 'ready';
    this.bar.end();
    this.onReady?.();
  }

  show(level, label, final = false) {
    this.render.setLevel(level);
    this.statusOf(level, label, final);
  }

  statusOf(level, label, final) {
    const counts = [0, 0, 0];
    const verdict = level.verdict;
    for (let i = 0; i < verdict.length; i++) counts[verdict[i]]++;
    const share = (c) => `${Math.round((100 * c) / level.verdict.length)}%`;
    this.status(
      `${final ? 'Map' : 'Refining the map'}: ${label} cells for N = ${this.links}; ` +
        `stable ${share(counts[0])}, divergence ${share(counts[1])}, flutter ${share(counts[2])}` +
        `${final ? '.' : '…'}`,
    );
  }

  /** Background work leaves the status line alone once the map is declared complete. */
  say(text) {
    if (this.plotEl.dataset.mapStatus !== 'ready') this.status(text);
  }

  /**
   * Where a track of stable intervals starts or ends between two boundary columns, its end in
   * b is located by the core (`edgeInB`: bisection on its verdict, to 2^-30 of the column
   * spacing) at the middle k of the nearest interval, so that the edge is drawn where the
   * region ends rather than at the last column computed. Redraws the plot at the end.
   */
  async locateTrackEnds(links) {
    const cols = this.render.columns;
    const last = cols.length - 1;
    const tasks = [];
    for (const t of this.render.tracks) {
      const ends = [];
      if (t.start > 0) ends.push(['capStart', t.points[0], cols[t.start - 1].b]);
      if (t.end < last) ends.push(['capEnd', t.points[t.points.length - 1], cols[t.end + 1].b]);
      for (const [key, p, outside] of ends) {
        const k = 0.5 * (p.lo + p.hi);
        tasks.push({ op: 'edgeInB', track: t, key, args: { links, k, bStable: p.b, bUnstable: outside, ...this.fluid } });
      }
    }
    if (!tasks.length) {
      this.render.redraw();
      return;
    }
    this.say('Locating the ends of the stable region in b…');
    let done = 0;
    await this.pool.runAll(tasks, (task, res) => {
      task.track[task.key] = res.b;
      this.bar.set(++done / tasks.length);
    });
    this.render.redraw();
  }

  /** A level computed in one call on this thread (the closed form only: milliseconds). */
  levelDirect(links, nb, nk) {
    const bs = centres(this.bRange[0], this.bRange[1], nb);
    const kc = centres(this.kRange[0], this.kRange[1], nk);
    const started = performance.now();
    const res = this.core.stabilityMap({ links, b: [bs[0], bs[nb - 1], nb], k: [kc[0], kc[nk - 1], nk], ...this.fluid });
    return { nb, nk, b: bs, k: kc, growth: res.growthRate, verdict: res.verdict, cpu: performance.now() - started, range: [this.bRange.slice(), this.kRange.slice()] };
  }

  async runLevel(links, nb, nk) {
    const bs = centres(this.bRange[0], this.bRange[1], nb);
    const kc = centres(this.kRange[0], this.kRange[1], nk);
    const growth = new Float64Array(nb * nk);
    const verdict = new Uint8Array(nb * nk);
    const workers = this.pool.size;
    // The coupled fluid's columns cost milliseconds each, and far more at the ends of the b
    // range (finer meshes) than in its middle: tasks of a few columns, the costly ends first,
    // keep every worker busy to the end. The closed form's columns are cheap: few tasks.
    const coupled = this.fluid.hydro === 'coupled';
    const parts = coupled ? endsFirst(chunks(nb, Math.ceil(nb / COUPLED_COLUMNS_PER_TASK))) : chunks(nb, nb >= 128 ? workers * 6 : workers);
    let done = 0;
    let cpu = 0;
    const tasks = parts.map(([i0, i1]) => ({
      op: 'map',
      i0,
      i1,
      args: { links, b: [bs[i0], bs[i1 - 1], i1 - i0], k: [kc[0], kc[nk - 1], nk], ...this.fluid },
    }));
    this.say(`Computing the map, ${nb} × ${nk} cells…`);
    await this.pool.runAll(tasks, (task, res) => {
      const w = task.i1 - task.i0;
      for (let ik = 0; ik < nk; ik++) {
        growth.set(res.growthRate.subarray(ik * w, (ik + 1) * w), ik * nb + task.i0);
        verdict.set(res.verdict.subarray(ik * w, (ik + 1) * w), ik * nb + task.i0);
      }
      cpu += res.elapsed;
      done += w;
      this.bar.set(done / nb);
      this.say(`Computing the map, ${nb} × ${nk} cells: ${Math.round((100 * done) / nb)}%`);
    });
    return { nb, nk, b: bs, k: kc, growth, verdict, cpu, range: [this.bRange.slice(), this.kRange.slice()] };
  }

  async runBoundaries(links, count, kMax) {
    const bs = centres(this.bRange[0], this.bRange[1], count);
    const columns = new Array(count);
    // One share of consecutive columns per worker: each share starts with a full interval
    // search and continues in b from there.
    const tasks = chunks(count, this.pool.size).map(([i0, i1]) => ({
      op: 'boundaries',
      i0,
      args: { links, b: [bs[i0], bs[i1 - 1], i1 - i0], kMax, ...this.fluid },
    }));
    this.say(`Locating the edges of the stable region (${count} values of b)…`);
    let finished = 0;
    this.bar.set(0);
    await this.pool.runAll(tasks, (task, res) => {
      this.bar.set(++finished / tasks.length);
      boundaryColumns(res).forEach((col, i) => {
        columns[task.i0 + i] = col;
      });
    });
    return { columns };
  }
}
