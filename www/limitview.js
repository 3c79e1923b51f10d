// (f) Long chains: the stable region in the (b, kappa) plane, kappa = k / k_ref(N), for several
// N overlaid, the continuum (beam) model's region as N -> infinity, and the Richardson
// extrapolation of the ladder of chains at the current b with its error estimate. Every number
// comes from the core (kappaRegion, continuumBoundaries, continuumLimit, kRef, and the chains
// and columns of the view: viewLinks, viewColumns); uPlot draws the axes and a hook draws the
// curves in data coordinates.
import { axes, css, fitWidth, newPlot, theme } from './colors.js';
import { fmt, h, messageOf, pairs, showStatus, widthOf } from './format.js';
import { tracksOf } from './maprender.js';
import { Cancelled } from './pool.js';
import { Progress } from './progress.js';

/** Largest N of the ladder extrapolated in the page (a 32-link ladder takes about 2 s). */
const PAGE_N_MAX = 32;

export class LimitView {
  /**
   * `runner`: a client of the shared pool (`run(op, args)`, `cancel()`); `core`: the wasm API
   * on this thread (kRef, kMark, limitPick, viewLinks, viewColumns, the kappa axis of its
   * limits(), the chain colours of its defaults()); `onPick(b, kappa)`: a click in the plot;
   * `onStart()`, `onReady()`: a computation starts, everything is drawn.
   */
  constructor({ plotEl, statusEl, legendEl, readoutEl, runner, core, onPick, onStart = () => {}, onReady = () => {} }) {
    Object.assign(this, { plotEl, statusEl, legendEl, readoutEl, runner, core, onPick, onStart, onReady });
    this.bar = new Progress(statusEl, 'Progress of the long-chains view');
    /** The kappa axis (the core's, the figures'). */
    this.kappaAxis = [0, core.limits().kappaAxisMax];
    /** The chains always shown (the current N is added). */
    this.viewLinks = Array.from(core.viewLinks());
    this.chainPalette = core.defaults().chainPalette;
    this.curves = new Map(); // N -> the tracks of its region in kappa (boundaryTracks)
    this.continuum = null;
    this.limit = null;
    this.key = '';
    this.limitKey = '';
    this.state = null;
    this.u = null;
    this.active = false;
  }

  /** Shows or hides the view; hidden views compute nothing. */
  setActive(active) {
    if (active === this.active) return;
    this.active = active;
    if (active && this.state) this.setState(this.state, { force: true });
    if (!active) {
      this.runner.cancel();
      this.bar.end();
      this.key = '';
      this.limitKey = '';
    }
  }

  ns(links) {
    const list = this.viewLinks.slice();
    if (links >= 2 && !list.includes(links)) list.push(links);
    return list.sort((a, b) => a - b);
  }

  /** Chain `n`'s colour: the core's `i`-th chain colour for the `i`-th chain drawn, as the figures'. */
  color(n) {
    const i = this.ns(this.state?.links ?? 0).indexOf(n);
    return css(this.chainPalette[i >= 0 ? i : this.chainPalette.length - 1]);
  }

  /** Follows the page state: recomputes what changed (N, the b range, b), redraws the marker. */
  setState(s, { force = false } = {}) {
    this.state = s;
    // The k the current point marks (the core's: the mean of per-joint values).
    this.kMark = this.core.kMark(s) ?? NaN;
    if (!this.u) this.build();
    const key = `${s.links}|${s.bRange.join(',')}`;
    const limitKey = `${s.b}`;
    const changed = force || key !== this.key;
    const limitChanged = changed || limitKey !== this.limitKey;
    this.key = key;
    this.limitKey = limitKey;
    this.drawLegend();
    this.u?.redraw(false);
    if (this.active && (changed || limitChanged)) this.compute(s, changed).catch(() => {});
  }

  async compute(s, everything) {
    const [b0, b1] = s.bRange;
    const started = performance.now();
    this.onStart();
    this.bar.start();
    try {
      if (everything) {
        this.curves = new Map();
        this.continuum = null;
        this.say('Computing the continuum model…');
        const cont = await this.runner.run('continuumBoundaries', { b: [b0, b1, this.core.viewColumns({ links: 2 })] });
        if (s !== this.state) return;
        this.continuum = tracksOf(this.core, cont);
        this.u?.redraw(false);
        for (const n of this.ns(s.links)) {
          this.say(`Computing the stable region of N = ${n}…`);
          const res = await this.runner.run('kappaRegion', { links: n, b: [b0, b1, this.core.viewColumns({ links: n })] });
          if (s !== this.state) return;
          this.curves.set(n, tracksOf(this.core, res));
          this.u?.redraw(false);
        }
      }
      this.limit = null;
      if (s.b < 1) {
        this.say(`Extrapolating the ladder N = 2 … ${PAGE_N_MAX} at b = ${fmt(s.b, 6)}…`);
        const lim = await this.runner.run('continuumLimit', { b: s.b, nMax: PAGE_N_MAX });
        if (s !== this.state) return;
        this.limit = lim;
      }
      this.u?.redraw(false);
      this.drawLegend();
      this.say(`N = ${this.ns(s.links).join(', ')} and the continuum model, in ${fmt((performance.now() - started) / 1000, 2)} s.`);
      this.bar.end();
      this.onReady();
    } catch (err) {
      if (err instanceof Cancelled) return;
      this.bar.end();
      this.say(`The long-chains view failed: ${messageOf(err)}`, true);
    }
  }

  /** What is drawn, for tests: the N shown, whether the beam is, the limit at the current b. */
  summary() {
    return {
      ns: [...this.curves.keys()],
      continuum: Boolean(this.continuum),
      kappaLimit: this.limit ? Array.from(this.limit.kappaLimit) : null,
      continuumIntervals: this.limit ? Array.from(this.limit.continuumIntervals) : null,
    };
  }

  say(text, isError = false) {
    showStatus(this.statusEl, text, isError);
  }

  build() {
    const th = theme();
    this.u?.destroy();
    const opts = {
      height: 320,
      scales: {
        x: { time: false, auto: false, range: () => (this.state ? this.state.bRange : [0, 1]) },
        y: { auto: false, range: () => this.kappaAxis },
      },
      axes: axes(th, 'b (aspect ratio)', 'κ = k / k_ref(N)'),
      series: [{}, { stroke: 'transparent', points: { show: false } }],
      hooks: {
        draw: [(u) => this.draw(u)],
        setCursor: [(u) => this.hover(u)],
      },
    };
    this.u = newPlot(this.plotEl, opts, [[0, 1], [null, null]], widthOf(this.plotEl, 280, 600));
    this.hover(this.u);
    this.u.over.addEventListener('click', (event) => {
      const rect = this.u.over.getBoundingClientRect();
      const b = this.u.posToVal(event.clientX - rect.left, 'x');
      const kappa = this.u.posToVal(event.clientY - rect.top, 'y');
      if (Number.isFinite(b) && Number.isFinite(kappa)) this.onPick(b, Math.max(0, kappa));
    });
  }

  rebuild() {
    this.build();
  }

  resize() {
    fitWidth(this.u, this.plotEl, widthOf(this.plotEl, 280, 600));
  }

  hover(u) {
    const { left, top } = u.cursor;
    if (!(left >= 0) || !(top >= 0)) {
      this.readoutEl.textContent = 'Click to set b and the k of the current N (k = κ k_ref(N)).';
      return;
    }
    const b = u.posToVal(left, 'x');
    const kappa = u.posToVal(top, 'y');
    // The k a click there sets (the core's limitPick; none for one link).
    const picked = this.state ? (this.core.limitPick(this.state, b, kappa).k ?? null) : null;
    const k = picked !== null ? ` (k = ${fmt(Number(picked), 5)} for N = ${this.state.links})` : '';
    this.readoutEl.textContent = `b = ${fmt(b, 4)}, κ = ${fmt(kappa, 4)}${k}`;
  }

  /** Canvas pixel of a data point. */
  px(u, b, kappa) {
    return [u.valToPos(b, 'x', true), u.valToPos(kappa, 'y', true)];
  }

  draw(u) {
    const th = theme();
    const ctx = u.ctx;
    const dpr = devicePixelRatio || 1;
    ctx.save();
    ctx.beginPath();
    ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
    ctx.clip();
    const current = this.state?.links ?? 0;
    // Each track of a region: its lower and upper ends (searched up to the core's kappaMax).
    const line = (points) => {
      ctx.beginPath();
      points.forEach(([b, kappa], i) => ctx[i ? 'lineTo' : 'moveTo'](...this.px(u, b, kappa)));
    };
    const edges = (tracks, stroke, width, dash = []) => {
      ctx.strokeStyle = stroke;
      ctx.lineWidth = width * dpr;
      ctx.setLineDash(dash.map((d) => d * dpr));
      for (const t of tracks) {
        for (const end of ['lo', 'hi']) {
          line(t.points.map((p) => [p.b, p[end]]));
          ctx.stroke();
        }
      }
      ctx.setLineDash([]);
    };
    // The continuum region, filled: each track's lower ends, then its upper ends back.
    ctx.fillStyle = th.grid;
    for (const t of this.continuum ?? []) {
      line([...t.points.map((p) => [p.b, p.lo]), ...t.points.map((p) => [p.b, p.hi]).reverse()]);
      ctx.fill();
    }
    for (const [n, col] of this.curves) edges(col, this.color(n), n === current ? 3.5 : 1.5);
    if (this.continuum) edges(this.continuum, th.fg, 2, [6, 3]);
    // The extrapolated limit at the current b: a diamond with its error bar at each end.
    if (this.limit && this.state) {
      ctx.strokeStyle = th.fg;
      ctx.fillStyle = th.fg;
      ctx.lineWidth = 1.5 * dpr;
      const lim = this.limit.kappaLimit;
      const err = this.limit.kappaLimitError;
      for (let i = 0; i < lim.length; i++) {
        const [x, y] = this.px(u, this.state.b, lim[i]);
        const [, y0] = this.px(u, this.state.b, lim[i] - err[i]);
        const [, y1] = this.px(u, this.state.b, lim[i] + err[i]);
        ctx.beginPath();
        ctx.moveTo(x, y0 + 3 * dpr);
        ctx.lineTo(x, y1 - 3 * dpr);
        ctx.stroke();
        const r = 4 * dpr;
        ctx.beginPath();
        ctx.moveTo(x, y - r);
        ctx.lineTo(x + r, y);
        ctx.lineTo(x, y + r);
        ctx.lineTo(x - r, y);
        ctx.closePath();
        ctx.fill();
      }
    }
    // The current point (b, k / k_ref(N)).
    if (this.state && current >= 2) {
      const kappa = this.kMark / this.core.kRef({ links: current });
      const [x, y] = this.px(u, this.state.b, Math.min(kappa, this.kappaAxis[1]));
      ctx.strokeStyle = th.fg;
      ctx.lineWidth = 2 * dpr;
      ctx.beginPath();
      ctx.arc(x, y, 6 * dpr, 0, 2 * Math.PI);
      ctx.stroke();
    }
    ctx.restore();
  }

  drawLegend() {
    const current = this.state?.links ?? 0;
    const items = this.ns(current).map((n) => {
      const swatch = h('span', { class: 'swatch', style: { backgroundColor: this.color(n) } });
      return h('span', { class: n === current ? 'legend-item legend-current' : 'legend-item', dataset: { n: String(n) } },
        swatch, `N = ${n}${n === current ? ' (current)' : ''}`);
    });
    items.push(h('span', { class: 'legend-item' }, h('span', { class: 'swatch swatch-dashed' }), 'continuum (N → ∞)'));
    if (this.limit && this.limit.kappaLimit.length) {
      const err = pairs(this.limit.kappaLimitError);
      const parts = pairs(this.limit.kappaLimit).map(([lo, hi], i) => `[${fmt(lo, 6)} ± ${fmt(err[i][0], 2)}, ${fmt(hi, 6)} ± ${fmt(err[i][1], 2)}]`);
      const cparts = pairs(this.limit.continuumIntervals).map(([lo, hi]) => `[${fmt(lo, 6)}, ${fmt(hi, 6)}]`);
      items.push(h('span', { class: 'legend-item' }, `◆ extrapolated from N ≤ ${PAGE_N_MAX} at b = ${fmt(this.state.b, 6)}: κ ∈ ${parts.join(' ∪ ')}; beam: ${cparts.join(' ∪ ') || 'none'}`));
    }
    this.legendEl.replaceChildren(...items);
  }
}
