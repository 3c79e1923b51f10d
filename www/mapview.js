// (a) The stability map's scheduler: what to compute for the current N, b and k ranges and fluid
// model, in which order, on which thread; the drawing is maprender.js's.
//
// N <= 3 goes straight to the plot's size in device pixels, complete with the edges of its
// cells, which at that size are within a pixel of the true ones; the edges located by
// root-finding (stabilityBoundaries) follow. The paper's model (closed form, well under a
// microsecond a cell) computes the page's first map on its own thread (no worker round trip
// before it is on screen); the coupled fluid's (milliseconds a column) and every later map go
// to the workers, with a progress bar. Longer chains compute their first complete map at
// 128 rows and NEST x 43 = 129 columns (fewer when the plot has fewer), ahead of the other
// views' work: first a preview of every NEST-th column, which measures the cost of a column,
// then the columns between (the preview's are reused); the preview stands as the first
// complete map only if the rest would end past FIRST_MAP_BUDGET_MS. The edges drawn are first
// those of the computed cells (exactly where the colours change); stabilityBoundaries follow
// in the background where affordable at no fewer columns than the map's (else after the
// refinements), then budgeted refinements towards the plot's size. The ends of each edge in b
// are located by bisection on the core's verdict, not left at the nearest computed column. A
// progress bar appears when anything takes longer than half a second; a new N, new ranges or a
// new fluid model cancel the work in flight.
import { describePoint, fluidOf } from './describe.js';
import { afterPaint, debounce, messageOf, uniform } from './format.js';
import { MapRenderer, MIN_CELLS } from './maprender.js';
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
  return state.links < 2 || (state.links <= 3 && state.hydro === 'decoupled');
}

/**
 * Time budget (ms of wall-clock time from the start of a long chain's map) of its first
 * complete map at FIRST_MAP_CELLS: past it, the preview is the first complete map. (About a
 * second of the page's start-up comes before: 10 s from navigation in all.)
 */
export const FIRST_MAP_BUDGET_MS = 9000;
/**
 * Time budget of the located edges of a long chain, in the background after its first map
 * (REFINE_BUDGET_MS after the refinements if they did not fit it).
 */
const EDGE_BUDGET_MS = 8000;
/** Time budget of each later refinement step. */
const REFINE_BUDGET_MS = 30000;
/** Values of k of the dense solves that measure their cost (`MapView.denseSolveMs`). */
const DENSE_SAMPLES = 6;
/** Columns of b per worker task of a coupled-fluid map. */
const COUPLED_COLUMNS_PER_TASK = 4;
/** The first complete map of a long chain has this many rows and columns (or the plot's, if fewer). */
export const FIRST_MAP_CELLS = 128;
/**
 * Columns of successive maps nest by this factor: the cell centres of n columns are the
 * centres (NEST * i + (NEST - 1) / 2) of NEST * n columns over the same range (odd NEST), so
 * a finer map reuses every column of the coarser one.
 */
const NEST = 3;
/**
 * Columns of b per worker task of a long chain's map, every one a uniform sample of the whole
 * range (columns j, j + T, j + 2T, ...): the first tasks done tell the cost of the whole map.
 */
const COLUMNS_PER_TASK = 4;

/**
 * The first maps of a long chain for a plot of `want` ({nb, nk}) cells: `rows`, the preview's
 * columns `coarse` and the first complete map's `columns` (NEST * coarse), at least
 * FIRST_MAP_CELLS each (or the plot's size when smaller).
 */
export function firstLevels(want) {
  const coarse = Math.ceil(Math.min(want.nb, FIRST_MAP_CELLS) / NEST);
  return { rows: Math.min(want.nk, FIRST_MAP_CELLS), coarse, columns: NEST * coarse };
}

/**
 * When (ms from its start, `elapsed` ms ago) a map ends whose columns `left` cost `msPerColumn`
 * worker-ms each (measured on the columns done) over `workers`.
 */
export function projectedEnd({ elapsed, left, msPerColumn, workers }) {
  return elapsed + (left * msPerColumn) / workers;
}

/**
 * Worker-ms per column of the later half of `tasks` ([{ms, columns}] in the order they ended):
 * the first tasks of fresh workers run while their wasm is still being optimised (bench/README.md)
 * and cost more than the rest will.
 */
export function msPerColumnOf(tasks) {
  const later = tasks.slice(Math.floor(tasks.length / 2));
  const ms = later.reduce((sum, t) => sum + t.ms, 0);
  const columns = later.reduce((sum, t) => sum + t.columns, 0);
  return ms / Math.max(1, columns);
}

/**
 * The next refinement of a map of `current` ({nb, nk}) cells towards the plot's `want`: the
 * largest grid of the plot's proportions whose projected time fits `budget` ms on `workers`,
 * or null if it has not 1.5 times the cells (or has fewer rows or columns). A column of nk rows
 * is projected at `msPerColumn` (measured at `rows`) times max(1, nk / rows): an upper bound
 * for more rows (the column's linearisation and the dense solves about each change of verdict do
 * not grow with them), and none is cheaper with fewer.
 */
export function refinedGrid({ want, current, rows, msPerColumn, workers, budget }) {
  const time = (nb, nk) => (nb * msPerColumn * Math.max(1, nk / rows)) / workers;
  for (let s = 1; s > 0; s -= 0.01) {
    const nb = Math.max(MIN_CELLS, Math.floor(want.nb * s));
    const nk = Math.max(MIN_CELLS, Math.floor(want.nk * s));
    if (nb < current.nb || nk < current.nk || nb * nk < 1.5 * current.nb * current.nk) return null;
    if (time(nb, nk) <= budget) return { nb, nk };
  }
  return null;
}

/** An empty level of nb x nk cells over the ranges of `frame` (the renderer's), filled by `putColumns`. */
function newLevel({ bRange, kRange }, nb, nk) {
  return {
    nb,
    nk,
    b: centres(bRange[0], bRange[1], nb),
    k: centres(kRange[0], kRange[1], nk),
    growth: new Float64Array(nb * nk),
    verdict: new Uint8Array(nb * nk),
    columnsDone: 0,
    counts: [0, 0, 0],
    maxGrowth: 0,
    range: [bRange.slice(), kRange.slice()],
  };
}

/**
 * Puts the columns of `src` ({b, growth, verdict, counts, maxGrowth: a map of
 * `width` columns and `level.nk` rows}) into `level` at columns first, first + step, ...
 */
function putColumns(level, first, step, width, src) {
  const { nb, nk, growth, verdict } = level;
  for (let ik = 0; ik < nk; ik++) {
    const to = ik * nb + first;
    const from = ik * width;
    for (let j = 0; j < width; j++) {
      growth[to + j * step] = src.growth[from + j];
      verdict[to + j * step] = src.verdict[from + j];
    }
  }
  for (let j = 0; j < width; j++) level.b[first + j * step] = src.b[j];
  for (let v = 0; v < 3; v++) level.counts[v] += src.counts[v];
  level.maxGrowth = Math.max(level.maxGrowth, src.maxGrowth);
  level.columnsDone += width;
}

/** A `stabilityMap` result as `putColumns` takes it. */
function columnsOf(res) {
  return {
    b: res.b,
    growth: res.growthRate,
    verdict: res.verdict,
    counts: res.stats.verdictCounts,
    maxGrowth: res.stats.maxGrowth,
  };
}

export class MapView {
  /**
   * `plotEl`, `hoverEl`, `legendEl`, `statusEl`, `onPick`: the renderer's (maprender.js; a
   * progress bar is put before the status line); `pool`: a Pool of workers;
   * `onStart()`: a new computation started; `onReady()`: its first full map was drawn;
   * `core`: the wasm API on this thread, the renderer's too, for the map of one link (`eigen`)
   * and the first closed-form map (`stabilityMap`), `sweepGrid(state).kMax` (the upper end of
   * the interval searches) and its `limits()` (the dense eigen-solves of an interval search and
   * of each further column of the boundaries by continuation in b, for their cost).
   */
  constructor({ plotEl, hoverEl, statusEl, legendEl, pool, onPick, onReady, onStart, core }) {
    // The hover line: the core's verdict at (b, k) for the map's N and fluid.
    const describe = (b, k) => describePoint(core, this.render.links, b, k, this.fluid);
    this.render = new MapRenderer({ plotEl, hoverEl, legendEl, statusEl, describe, onPick, core });
    Object.assign(this, { plotEl, pool, core, onStart, onReady });
    this.limitsCache = null;
    // N and the ranges are the renderer's frame (until the first state, the unit square).
    this.kMax = this.render.kRange[1];
    this.fluid = {};
    this.computed = null; // key of the last started computation
    this.fullSize = null;
    this.directUsed = false;
    this.bar = new Progress(statusEl, 'Progress of the map computation', 'progress map-progress');
    // The finest complete map of a long chain so far ({key, full, tasks}: see `refine`), and
    // the key of a long chain's computation still running (`computeBudgeted`).
    this.finest = null;
    this.running = null;
    this.refitPending = false;
    // A larger plot's finer map, once the resizing stops.
    this.recompute = debounce(() => this.refit(), 400);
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
      this.recompute();
    }
  }

  /**
   * A plot grown by more than 1.25 times: a long chain's map is refined from its finest one
   * (its columns and their measured cost kept; a computation still running reads the plot's
   * size at its next refinement), any other computed again at the new size (N <= 3 computes
   * the plot's size at once).
   */
  refit() {
    if (this.running !== null && this.running === this.computed) {
      // Once it ends (its last step may be past its refinements).
      this.refitPending = true;
      return;
    }
    const f = this.finest;
    if (!f || f.key !== this.computed) {
      this.compute(true);
      return;
    }
    this.running = f.key;
    this.refine(this.render.links, f.key, f.full, f.tasks)
      .catch((err) => {
        if (!(err instanceof Cancelled)) this.failed(err);
      })
      .finally(() => this.settled(f.key));
  }

  /** The work of `key` ended: a resize seen meanwhile is followed now. */
  settled(key) {
    if (this.running !== key) return;
    this.running = null;
    if (this.refitPending) {
      this.refitPending = false;
      if (key === this.computed) this.refit();
    }
  }

  /** Applies the page state; starts a new computation when N, the ranges or the fluid changed. */
  setState(state) {
    // The upper end of the interval searches of the edges (the core's, as the sweep's).
    this.kMax = this.core.sweepGrid(state).kMax;
    this.fluid = fluidOf(this.core, state);
    this.render.setFrame(state.links, state.bRange, state.kRange);
    this.render.setPoint({ b: state.b, k: this.core.kMark(state) ?? NaN, perJoint: !uniform(state.k) });
    this.compute();
  }

  cancel() {
    this.pool.cancel();
  }

  failed(err) {
    this.bar.end();
    this.plotEl.dataset.mapStatus = 'error';
    this.render.status(`The map could not be computed: ${messageOf(err)}`, true);
  }

  async compute(force = false) {
    const key = JSON.stringify([this.render.links, this.render.bRange, this.render.kRange, this.fluid]);
    if (!force && key === this.computed) return;
    this.computed = key;
    this.pool.cancel();
    this.fullSize = null;
    this.finest = null;
    this.refitPending = false;
    this.render.clearEdges();
    // Set again by a long chain's map (computeBudgeted) only.
    delete this.plotEl.dataset.mapProjected;
    this.onStart?.();
    if (this.render.links < 2) {
      this.computeOneLink();
      return;
    }
    this.plotEl.dataset.mapStatus = 'computing';
    this.bar.start();
    try {
      if (this.render.links <= 3) await this.computeFull();
      else {
        this.running = key;
        await this.computeBudgeted();
      }
    } catch (err) {
      if (!(err instanceof Cancelled)) this.failed(err);
    } finally {
      this.settled(key);
    }
  }

  /** One rigid ellipse: no joint, so k plays no role; the verdict depends on b alone. */
  computeOneLink() {
    try {
      const level = newLevel(this.render, this.render.fullGrid().nb, 1);
      level.b.forEach((b, i) => {
        const r = this.core.eigen({ links: 1, b });
        level.growth[i] = r.growthRate;
        level.verdict[i] = r.verdictCode;
        level.counts[level.verdict[i]]++;
      });
      this.ready(level);
      this.render.status('One rigid ellipse has no joint, so k plays no role: it is unstable (divergence) for b < 1 and stable for b > 1, moving along its major axis.');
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
    const links = this.render.links;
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
      // A map from the workers is shown in one go, its image and its cells' edges made first.
      if (!(await this.prepareInSteps(full, key))) return;
    }
    this.render.setContour(full);
    this.ready(full);
    // The page's first map is painted before the workers are started for its edges (unless a
    // new map has been asked for meanwhile).
    if (direct) {
      await afterPaint();
      if (this.computed !== key) return;
    }
    const fine = this.render.edgeColumns();
    for (const cols of fine > 48 ? [48, fine] : [fine]) await this.drawBoundaries(links, cols, this.kMax);
  }

  /**
   * Longer chains: the preview and the first complete map (`firstLevels`), measured as they
   * go; the edges of its cells at once, the located edges where affordable, then budgeted
   * refinements.
   */
  async computeBudgeted() {
    const links = this.render.links;
    const key = this.computed;
    const workers = this.pool.size;
    const started = performance.now();
    const want = this.render.fullGrid();
    const kMax = this.kMax;
    const plan = firstLevels(want);
    const coarse = newLevel(this.render, plan.coarse, plan.rows);
    let full = newLevel(this.render, plan.columns, plan.rows);
    const total = plan.columns;
    let readyAt = null;
    let solveMs = null;
    const ended = [];
    const progress = (task) => {
      ended.push(task);
      const done = coarse.columnsDone + full.columnsDone;
      this.bar.set(done / total);
      this.say(`Computing the map, ${full.nb} × ${full.nk} cells: ${Math.round((100 * done) / total)}%`);
    };
    this.say(`Computing the map, ${full.nb} × ${full.nk} cells…`);
    // The first complete map goes before the other views' work (the sweep and the run would
    // otherwise take workers from it).
    await this.pool.urgently(async () => {
      const mid = (NEST - 1) / 2;
      const first = this.runColumns(links, coarse, [[0, 1, plan.coarse]], progress);
      const rest = [];
      for (let r = 0; r < NEST; r++) if (r !== mid) rest.push([r, NEST, plan.coarse]);
      const between = this.runColumns(links, full, rest, progress);
      between.catch(() => {}); // awaited below; a cancelled preview rejects both
      await first;
      if (this.computed !== key) return;
      // The cost of a dense solve, for the budget of the located edges: measured among the
      // rest of the columns (the workers warm by now), ready when they are.
      solveMs = this.denseSolveMs(links);
      solveMs.catch(() => {}); // awaited below
      this.show(coarse, `${coarse.nb} × ${coarse.nk}`);
      this.render.setContour(coarse);
      const done = coarse.columnsDone + full.columnsDone;
      const end = projectedEnd({ elapsed: performance.now() - started, left: total - done, msPerColumn: msPerColumnOf(ended), workers });
      // The projection the choice rests on, for the tests.
      this.plotEl.dataset.mapProjected = String(end);
      if (end > FIRST_MAP_BUDGET_MS) {
        // Past the budget: the preview is the first complete map; the rest refines it.
        this.ready(coarse);
        readyAt = coarse;
        this.bar.start();
      }
      await between;
    });
    if (this.computed !== key) return;
    putColumns(full, (NEST - 1) / 2, NEST, coarse.nb, coarse);
    this.render.rasterize(full);
    this.render.setContour(full);
    if (readyAt) this.showFull(full);
    else this.ready(full);
    // The located edges, in the background, where affordable; else after the refinements,
    // on a larger budget.
    const solve = await solveMs;
    if (this.computed !== key) return;
    let edges = await this.locatedEdges(links, kMax, solve, EDGE_BUDGET_MS, full.nb);
    if (this.computed !== key || !(await this.refine(links, key, full, ended))) return;
    if (!edges) edges = await this.locatedEdges(links, kMax, solve, REFINE_BUDGET_MS, this.finest.full.nb);
  }

  /**
   * Refines the map `full` of `key` towards the plot's size, a budgeted step at a time, each
   * from the cost of the columns of the step before (`tasks`, as `runColumns` reports them);
   * the plot's size is read at each step. A finer map is shown in one go, its image and its
   * cells' edges made in tasks of their own before it (an animation running meanwhile keeps
   * its frames). Each complete map is kept as `finest`, for a larger plot to refine from
   * (`refit`). False when a new map was asked for meanwhile.
   */
  async refine(links, key, full, tasks) {
    this.finest = { key, full, tasks };
    for (;;) {
      const want = this.render.fullGrid();
      const size = refinedGrid({ want, current: full, rows: full.nk, msPerColumn: msPerColumnOf(tasks), workers: this.pool.size, budget: REFINE_BUDGET_MS });
      if (!size) return true;
      this.bar.start();
      const next = newLevel(this.render, size.nb, size.nk);
      const done = [];
      await this.runColumns(links, next, [[0, 1, size.nb]], (task) => {
        done.push(task);
        this.bar.set(next.columnsDone / next.nb);
      });
      if (this.computed !== key || !(await this.prepareInSteps(next, key))) return false;
      full = next;
      tasks = done;
      this.render.setContour(full);
      this.showFull(full);
      this.finest = { key, full, tasks };
    }
  }

  /**
   * Worker-ms of one dense eigen-solve of `links` links in the current fluid model, measured:
   * the core's spectra (`eigenSweep`, one dense solve each) at DENSE_SAMPLES values of k
   * across the map's range at the middle of its b range, over DENSE_SAMPLES + 1 (the
   * column's linearisation costs about one more). The map's time per dense cell would count
   * the work of its cells and columns that need none (a map of b > 1 only has no dense cell).
   */
  async denseSolveMs(links) {
    const [b0, b1] = this.render.bRange;
    const [k0, k1] = this.render.kRange;
    let ms = NaN;
    // One task among this view's others (`run` would cancel them).
    const task = { op: 'sweep', args: { links, b: 0.5 * (b0 + b1), k: [k0, k1, DENSE_SAMPLES], ...this.fluid } };
    await this.pool.runAll([task], (_, res) => {
      ms = res.elapsed / (DENSE_SAMPLES + 1);
    });
    return ms;
  }

  /**
   * The edges by continuation in b (`stabilityBoundaries`) at up to the plot's edge resolution,
   * if at least `fewest` columns of them fit `budget` ms of the workers (one full interval
   * search per worker's share of the columns, the core's estimate of dense solves for each
   * further column, a dense solve costing `solve` ms: `denseSolveMs`), drawn with the ends of
   * their tracks located; true if they were.
   */
  async locatedEdges(links, kMax, solve, budget, fewest) {
    const workers = this.pool.size;
    const { solvesPerIntervalSearch, solvesPerContinuedColumn } = this.limits;
    const affordable = Math.floor(((budget * workers) / solve - workers * solvesPerIntervalSearch) / solvesPerContinuedColumn);
    const cols = Math.min(this.render.edgeColumns(), affordable);
    if (cols < Math.min(fewest, this.render.edgeColumns())) return false;
    this.bar.start();
    await this.drawBoundaries(links, cols, kMax);
    this.bar.end();
    return true;
  }

  /** The edges by continuation in b at `count` columns, drawn once their tracks' ends are located. */
  async drawBoundaries(links, count, kMax) {
    // Drawn once, with the ends of their tracks located (one redraw of the plot less).
    this.render.setBoundaries(await this.runBoundaries(links, count, kMax), kMax, { redraw: false });
    await this.locateTrackEnds(links);
  }

  /**
   * Computes the columns `progressions` ([first, step, count]: columns first, first + step,
   * ...) of `level` in the workers, in tasks of about `perTask` columns each spread over the
   * whole progression, calling `onTask({ms, columns})` as each is put in.
   */
  async runColumns(links, level, progressions, onTask, perTask = COLUMNS_PER_TASK) {
    const { nk, k } = level;
    const tasks = [];
    for (const [first, step, count] of progressions) {
      const parts = Math.max(1, Math.ceil(count / perTask));
      for (let j = 0; j < parts; j++) {
        const f = first + j * step;
        const st = step * parts;
        const c = Math.ceil((count - j) / parts);
        tasks.push({ op: 'map', first: f, step: st, args: { links, b: [level.b[f], level.b[f + st * (c - 1)], c], k: [k[0], k[nk - 1], nk], ...this.fluid } });
      }
    }
    await this.pool.runAll(tasks, (task, res) => {
      putColumns(level, task.first, task.step, task.args.b[2], columnsOf(res));
      onTask?.({ ms: res.elapsed, columns: task.args.b[2] });
    });
  }

  /**
   * The image and the cells' edges of `level`, each made in a task of its own, so that an
   * animation running meanwhile keeps its frames; false when a new map was asked for meanwhile
   * (`key` is no longer the one computed).
   */
  async prepareInSteps(level, key) {
    this.render.rasterize(level);
    await afterPaint();
    if (this.computed !== key) return false;
    this.render.prepareContour(level);
    await afterPaint();
    return this.computed === key;
  }

  /** A complete map of the current frame on screen (the first, or a refinement of it). */
  showFull(full) {
    this.fullSize = { nb: full.nb, nk: full.nk };
    if (this.render.level === full) this.render.describeLevel(full, `${full.nb} × ${full.nk}`, true);
    else this.show(full, full.nk === 1 ? `${full.nb} values of b` : `${full.nb} × ${full.nk}`, true);
    this.plotEl.dataset.mapGrid = `${full.nb}x${full.nk}`;
    this.bar.end();
  }

  /** The first complete map is on screen. */
  ready(full) {
    this.showFull(full);
    this.plotEl.dataset.mapStatus = 'ready';
    this.onReady?.();
  }

  show(level, label, final = false) {
    this.render.setLevel(level);
    this.render.describeLevel(level, label, final);
  }

  /** Background work leaves the status line alone once the map is declared complete. */
  say(text) {
    if (this.plotEl.dataset.mapStatus !== 'ready') this.render.status(text);
  }

  /**
   * Where a track of stable intervals starts or ends between two boundary columns, its end in
   * b is located by the core (`edgeInB`: bisection on its verdict, to 2^-30 of the column
   * spacing) at the middle k of the nearest interval, so that the edge is drawn where the
   * region ends rather than at the last column computed. Redraws the plot at the end.
   */
  async locateTrackEnds(links) {
    const bs = this.render.columnB;
    const last = bs.length - 1;
    const tasks = [];
    for (const t of this.render.tracks) {
      const ends = [];
      if (t.start > 0) ends.push(['capStart', t.points[0], bs[t.start - 1]]);
      if (t.end < last) ends.push(['capEnd', t.points[t.points.length - 1], bs[t.end + 1]]);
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
    const level = newLevel(this.render, nb, nk);
    const { b: bs, k: kc } = level;
    const res = this.core.stabilityMap({ links, b: [bs[0], bs[nb - 1], nb], k: [kc[0], kc[nk - 1], nk], ...this.fluid });
    // The core's arrays are the level's (no copy on the way to the page's first map).
    return Object.assign(level, columnsOf(res), { b: level.b });
  }

  /** A level of nb x nk cells from the workers, one task a chunk of consecutive columns. */
  async runLevel(links, nb, nk) {
    const level = newLevel(this.render, nb, nk);
    const workers = this.pool.size;
    // The coupled fluid's columns cost milliseconds each, and far more at the ends of the b
    // range (finer meshes) than in its middle: tasks of a few columns, the costly ends first,
    // keep every worker busy to the end. The closed form's columns are cheap: few tasks.
    const coupled = this.fluid.hydro === 'coupled';
    const parts = coupled ? endsFirst(chunks(nb, Math.ceil(nb / COUPLED_COLUMNS_PER_TASK))) : chunks(nb, nb >= 128 ? workers * 6 : workers);
    this.say(`Computing the map, ${nb} × ${nk} cells…`);
    const chunked = parts.map(([i0, i1]) => [i0, 1, i1 - i0]);
    await this.runColumns(links, level, chunked, () => {
      this.bar.set(level.columnsDone / nb);
      this.say(`Computing the map, ${nb} × ${nk} cells: ${Math.round((100 * level.columnsDone) / nb)}%`);
    }, Infinity);
    return level;
  }

  /** The boundary columns at `count` values of b, in stabilityBoundaries' layout ({b, counts, intervals}). */
  async runBoundaries(links, count, kMax) {
    const bs = centres(...this.render.bRange, count);
    // One share of consecutive columns per worker: each share starts with a full interval
    // search and continues in b from there.
    const tasks = chunks(count, this.pool.size).map(([i0, i1], share) => ({
      op: 'boundaries',
      share,
      args: { links, b: [bs[i0], bs[i1 - 1], i1 - i0], kMax, ...this.fluid },
    }));
    this.say(`Locating the edges of the stable region (${count} values of b)…`);
    const shares = [];
    this.bar.set(0);
    await this.pool.runAll(tasks, (task, res) => {
      shares[task.share] = res;
      this.bar.set(shares.filter(Boolean).length / tasks.length);
    });
    const joined = (key) => shares.flatMap((res) => Array.from(res[key]));
    return { b: joined('b'), counts: joined('counts'), intervals: joined('intervals') };
  }
}
