// One renderer per view, for the explorer page and the <linkfish-view> element alike:
// `RENDERERS[view](root, ctx)` builds the view's elements (viewparts.js) and its class in
// `root` and returns { view, update(state), resize(), rebuild(), destroy(), canvases(), probe }.
// `update` draws a state, redoing only what the core's requests for it (stateRequests) change;
// what it waits for comes from `ctx.results` (StateResults), which asks the core once a request:
// the page hands one to all its views, so its verdict line, eigenvalue view and energy legend
// share one spectrum and its three run views one run; an element has its own. `ctx`:
//   core, pool, defaults   the wasm API, the shared pool of workers, the core's defaults();
//   host     busy(view), drawn(view), failed(view): a computation started, was drawn or
//            failed; pick(changesOf): a point was picked (changesOf(state): its URL keys);
//   page     true on the explorer (its ids and speed menu, viewparts.js; its verdict line is
//            `root`; the long-chains view is shown and hidden by its layout);
//   parts    the view's elements if already built (the page builds all before its first map);
//   extra    options for the view's class (the page's links between its views).
// A view the core accepts but this table lacks is reported by the element as not available in
// its build; adding it here is all an embeddable view needs.
import { AnimationView } from './animview.js';
import { describeRun, runLabel, showVerdict, sweepStatus } from './describe.js';
import { EigenView } from './eigenview.js';
import { EnergyView } from './energyview.js';
import { fmt, h, messageOf, showStatus } from './format.js';
import { LimitView } from './limitview.js';
import { MapView } from './mapview.js';
import { Cancelled } from './pool.js';
import { Progress } from './progress.js';
import { SnapshotView } from './snapview.js';
import { buildView } from './viewparts.js';

/** The pool's operation of each computation a view waits for, by its stateRequests name. */
const OPS = { sweep: 'sweep', simulation: 'simulate' };

/**
 * What the views of a state share, each asked of the core once a request (stateRequests): the
 * spectrum (on this thread: one small eigen-solve) and, on the pool, the eigenvalue sweep and
 * the run, each started `wait[kind]` ms after its request unless a newer one came (the page's
 * controls send many), the latest request winning.
 */
export class StateResults {
  constructor(core, pool, wait = {}) {
    Object.assign(this, { core, wait, memo: {}, timers: {} });
    this.clients = { sweep: pool.client(), simulation: pool.client() };
  }

  /** `make(args)` for the state's request `kind`, made again only for a new request. */
  once(kind, s, make) {
    const args = this.core.stateRequests(s)[kind];
    const key = JSON.stringify(args);
    if (this.memo[kind]?.key !== key) this.memo[kind] = { key, value: make(args) };
    return this.memo[kind].value;
  }

  /** The state's eigen(): `{ result }` or `{ error }` (the core's message), one object a request. */
  spectrum(s) {
    return this.once('eigen', s, (args) => {
      try {
        return { result: this.core.eigen(args) };
      } catch (err) {
        return { error: messageOf(err) };
      }
    });
  }

  /**
   * A promise of the state's `kind` ('sweep' or 'simulation'), one a request (null if the state
   * has none: one link has no sweep). A new request stops the previous one's: waiting, it never
   * settles; running, it rejects with Cancelled.
   */
  compute(kind, s) {
    return this.once(kind, s, (args) => {
      this.stop(kind);
      if (!args) return null;
      const start = new Promise((resolve) => {
        this.timers[kind] = setTimeout(resolve, this.wait[kind] ?? 0);
      });
      const promise = start.then(() => this.clients[kind].run(OPS[kind], args));
      // Each view that waits for it handles a failure; none is left unhandled.
      promise.catch(() => {});
      return promise;
    });
  }

  stop(kind) {
    clearTimeout(this.timers[kind]);
    this.clients[kind].cancel();
  }

  /** Stops every computation; the next request of each starts anew. */
  cancel() {
    Object.keys(this.clients).forEach((kind) => this.stop(kind));
    this.memo = {};
  }
}

/** A renderer of `view` (an instance of a view class, or null) with `methods` and the defaults. */
const renderer = (view, methods) => ({ view, resize: () => view?.resize(), rebuild: () => view?.rebuild(), destroy() {}, canvases: () => [], probe: {}, ...methods });

/** The elements of `view` in `root` (viewparts.js), unless `ctx.parts` has them already. */
const partsOf = (view, root, ctx) => ctx.parts ?? buildView(view, root, { page: ctx.page, times: ctx.defaults?.snapshotLabels });

/**
 * Follows what `results` computes of `kind` for the states the view `name` is given (`follow(s)`)
 * in its status line `statusEl` (if any, with a progress bar named `label`): a new request says
 * `busy(s)`; once done, `onDone(result, s)` (s: the latest state) and the line says `done(s)`; if
 * it failed, `onFail(message)` or the line says why; nothing if cancelled or a newer one came.
 * `follow(s)` returns whether the view waits for the state's request (new, or still running).
 */
function follower(ctx, name, kind, statusEl, { label, busy, done, onDone, onFail, failed }) {
  const bar = statusEl && new Progress(statusEl, label);
  const say = (text, isError = false) => statusEl && showStatus(statusEl, text, isError);
  let latest = null;
  let followed;
  let settled = false;
  return (s) => {
    latest = s;
    const promise = ctx.results.compute(kind, s);
    if (promise === followed) return Boolean(promise) && !settled;
    [followed, settled] = [promise, false];
    bar?.end();
    if (!promise) return false;
    ctx.host.busy(name);
    say(busy(s));
    bar?.start();
    const settle = (then) => (value) => {
      if (promise !== followed || value instanceof Cancelled) return;
      settled = true;
      bar?.end();
      then(value);
    };
    const ok = (result) => {
      onDone(result, latest);
      say(done(latest));
      ctx.host.drawn(name);
    };
    const notOk = (err) => {
      const message = `${failed}: ${messageOf(err)}`;
      if (onFail) {
        onFail(message);
        say('');
      } else say(message, true);
      ctx.host.failed(name);
    };
    promise.then(settle(ok), settle(notOk));
    return true;
  };
}

function mapRenderer(root, ctx) {
  const { core, pool, host } = ctx;
  const view = new MapView({
    ...partsOf('map', root, ctx),
    pool: pool.client(),
    core,
    onPick: (b, k, bStep, kStep) => host.pick((s) => core.mapPick(s, b, k, bStep, kStep)),
    onStart: () => host.busy('map'),
    onReady: () => host.drawn('map'),
  });
  return renderer(view, {
    update: (s) => view.setState(s),
    destroy: () => view.cancel(),
    canvases: () => [view.render.canvas()],
    probe: { pixelOf: (b, k) => view.render.pixelOf(b, k) },
  });
}

function eigenRenderer(root, ctx) {
  const { core, results, host } = ctx;
  const parts = partsOf('eigen', root, ctx);
  const view = new EigenView(parts);
  const sweep = follower(ctx, 'eigen', 'sweep', parts.statusEl, {
    label: 'Progress of the eigenvalue sweep',
    busy: () => 'Computing the eigenvalues along k…',
    done: (s) => sweepStatus(core, s),
    onDone(result, s) {
      view.setSweep(result, s.kRange);
      view.setK(core.kMark(s) ?? NaN);
    },
    failed: 'The eigenvalue sweep failed',
  });
  let shown = null;
  return renderer(view, {
    update(s) {
      const spectrum = results.spectrum(s);
      if (spectrum !== shown) {
        if (spectrum.result) view.setSpectrum(spectrum.result);
        else showStatus(parts.statusEl, `No spectrum: ${spectrum.error}`, true);
        shown = spectrum;
      }
      view.setK(core.kMark(s) ?? NaN);
      if (sweep(s)) return;
      if (s.links < 2) view.clearSweep('One rigid ellipse has no joint and no k: only its spectrum is shown.');
      host.drawn('eigen');
    },
    destroy: () => results.cancel(),
    canvases: () => view.canvases(),
  });
}

const RUN_VIEWS = { animation: AnimationView, energy: EnergyView, snapshots: SnapshotView };

/** The three views of a run: `kind` is 'animation', 'energy' or 'snapshots'. */
function runRenderer(kind) {
  return (root, ctx) => {
    const { core, results, page } = ctx;
    const parts = partsOf(kind, root, ctx);
    const view = new RUN_VIEWS[kind]({ ...parts, nearest: (times, t) => core.nearestSample(times, t), ...ctx.extra });
    // The run's progress: on every run view of an element, on the page on the animation's.
    const statusEl = parts.statusEl ?? (page ? null : root.appendChild(h('p', { class: 'status-line' })));
    const run = follower(ctx, kind, 'simulation', statusEl, {
      label: 'Progress of the simulation',
      busy: (s) => `Simulating ${core.describeState(s)} up to t = ${fmt(s.tEnd, 6)}…`,
      done: (s) => describeRun(core, s),
      onDone: (result, s) => view.setRun(result, kind === 'energy' ? runLabel(s, results.spectrum(s).result?.verdict) : undefined),
      // The animation says why it has no run in its own caption.
      onFail: view.clear && ((message) => view.clear(message, true)),
      failed: 'The simulation failed',
    });
    return renderer(view, {
      update: run,
      destroy() {
        view.pause?.();
        results.cancel();
      },
      canvases: () => [parts.canvas ?? view.canvas()],
      probe: { animation: () => ({ time: view.time, index: view.index, playing: view.playing, sampleTime: view.run?.t[view.index] ?? null, centre: view.centre?.() ?? null }) },
    });
  };
}

function verdictRenderer(root, { core, results, host, page }) {
  const el = page ? root : root.appendChild(h('p', { class: 'verdict', role: 'status', 'aria-live': 'polite', 'aria-atomic': 'true' }));
  let shown = null;
  return renderer(null, {
    update(s) {
      const spectrum = results.spectrum(s);
      // A new line only for a new spectrum: the line is announced whenever it changes.
      if (spectrum !== shown) showVerdict(core, el, s, spectrum);
      shown = spectrum;
      host.drawn('verdict');
    },
    probe: { verdict: () => el.dataset.verdict },
  });
}

function limitRenderer(root, ctx) {
  const { core, pool, host, page } = ctx;
  const view = new LimitView({
    ...partsOf('limit', root, ctx),
    runner: pool.client(),
    core,
    // A click sets b and the uniform k = kappa k_ref(N) of the current N (b alone for N = 1).
    onPick: (b, kappa) => host.pick((s) => core.limitPick(s, b, kappa)),
    onStart: () => host.busy('limit'),
    onReady: () => host.drawn('limit'),
  });
  // Shown from the start in an element; on the page, while its layout shows it.
  view.setActive(!page);
  return renderer(view, {
    update: (s) => view.setState(s),
    destroy: () => view.setActive(false),
    canvases: () => [view.u?.ctx.canvas],
    probe: { limit: () => view.summary() },
  });
}

/** The renderers by view name (every view of the page's list, embed::views, and verdict). */
export const RENDERERS = {
  map: mapRenderer,
  eigen: eigenRenderer,
  animation: runRenderer('animation'),
  energy: runRenderer('energy'),
  snapshots: runRenderer('snapshots'),
  limit: limitRenderer,
  verdict: verdictRenderer,
};
