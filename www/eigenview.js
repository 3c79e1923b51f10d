// (b) Eigenvalues of the linearised motion: their real and imaginary parts against a uniform
// stiffness k at the current b (the paper's Fig. 2), with the stable k shaded and a line at the
// current k, and the current spectrum in the complex plane. uPlot draws every plot.
import { axes, fitWidth, HUES, newPlot, theme, vline } from './colors.js';
import { fmt, pairs } from './format.js';

/** The Re and Im series of one sweep's non-zero eigenvalues: the core's lines by rank. */
export function sweepSeries(sweep) {
  const n = sweep.k.length;
  const ranks = n ? sweep.rankedRe.length / n : 0;
  const lines = (flat) => Array.from({ length: ranks }, (_, j) => Array.from({ length: n }, (_, i) => flat[i * ranks + j]));
  return { k: Array.from(sweep.k), re: lines(sweep.rankedRe), im: lines(sweep.rankedIm) };
}

export class EigenView {
  constructor({ reEl, imEl, planeEl, noteEl }) {
    Object.assign(this, { reEl, imEl, planeEl, noteEl });
    this.sweep = null;
    this.series = null;
    this.k = NaN;
    this.spectrum = null;
    this.plots = {};
    this.bands = [];
  }

  /**
   * A sweep result from the worker (eigenSweep's {k, rankedRe, rankedIm, ...} with the
   * core's stable intervals, or its intervalsError).
   */
  setSweep(sweep, kRange) {
    this.sweep = sweep;
    this.kRange = kRange.slice();
    this.series = sweep ? sweepSeries(sweep) : null;
    this.bands = pairs(sweep?.intervals ?? []);
    this.intervalsError = sweep?.intervalsError ?? null;
    this.buildSweepPlots();
  }

  /** No sweep (one link): the plots of k are removed, `note` says why. */
  clearSweep(note) {
    this.sweep = null;
    this.series = null;
    this.buildSweepPlots();
    this.noteEl.textContent = note;
  }

  buildSweepPlots() {
    const th = theme();
    for (const key of ['re', 'im']) {
      this.plots[key]?.destroy();
      delete this.plots[key];
    }
    this.reEl.hidden = !this.series;
    this.imEl.hidden = !this.series;
    if (!this.series) return;
    const s = this.series;
    const make = (el, key, label, color) => {
      const values = s[key];
      const opts = {
        height: 190,
        scales: {
          x: { time: false, auto: false, range: () => this.kRange },
          y: {
            range: (u, lo, hi) => {
              const m = Math.max(Math.abs(lo ?? 0), Math.abs(hi ?? 0));
              const r = m > 1e-9 ? m * 1.08 : 1;
              return [-r, r];
            },
          },
        },
        axes: axes(th, 'stiffness k (uniform)', label, { space: 24 }),
        series: [
          {},
          ...values.map(() => ({
            stroke: color,
            width: 0,
            paths: () => null,
            points: { show: true, size: 3.5, stroke: color, fill: color, width: 0 },
          })),
        ],
        hooks: {
          drawClear: [(u) => this.drawBands(u)],
          draw: [(u) => this.drawMarker(u)],
        },
      };
      return newPlot(el, opts, [s.k, ...values]);
    };
    this.plots.re = make(this.reEl, 're', 'Re λ', th.re);
    this.plots.im = make(this.imEl, 'im', 'Im λ', th.im);
    const bands = this.bands.map(([a, b]) => `[${fmt(a, 4)}, ${fmt(b, 4)}]`).join(', ');
    if (this.intervalsError) this.noteEl.textContent = `The stable k could not be located: ${this.intervalsError}`;
    else if (bands) this.noteEl.textContent = `Shaded: stable k (all real parts zero): ${bands}.`;
    else this.noteEl.textContent = 'No stable k in this range (some real part is positive everywhere).';
  }

  drawBands(u) {
    const { ctx } = u;
    const { top, height } = u.bbox;
    ctx.save();
    ctx.fillStyle = `rgba(${HUES[0].join(', ')}, 0.28)`;
    for (const [a, b] of this.bands) {
      const x0 = u.valToPos(Math.max(a, this.kRange[0]), 'x', true);
      const x1 = u.valToPos(Math.min(b, this.kRange[1]), 'x', true);
      if (x1 > x0) ctx.fillRect(x0, top, Math.max(1, x1 - x0), height);
    }
    ctx.restore();
  }

  drawMarker(u) {
    if (Number.isFinite(this.k)) vline(u, u.valToPos(this.k, 'x', true), theme().fg, 1.5, [5, 4]);
  }

  /** The current k (mean of the joints' stiffnesses) for the marker line. */
  setK(k) {
    this.k = k;
    this.plots.re?.redraw(false, false);
    this.plots.im?.redraw(false, false);
  }

  /** The current spectrum (eigen() result). */
  setSpectrum(result) {
    this.spectrum = result;
    this.buildPlane();
  }

  buildPlane() {
    const th = theme();
    this.plots.plane?.destroy();
    const pts = pairs(this.spectrum?.eigenvalues ?? []);
    pts.sort((a, b) => a[0] - b[0] || a[1] - b[1]);
    let reMax = 0;
    let imMax = 0;
    for (const [r, m] of pts) {
      reMax = Math.max(reMax, Math.abs(r));
      imMax = Math.max(imMax, Math.abs(m));
    }
    const xr = Math.max(reMax * 1.25, imMax * 0.3, 0.05);
    const yr = Math.max(imMax * 1.2, reMax * 0.3, 0.05);
    const opts = {
      height: 230,
      // (uPlot's cursor points: the eigenvalue under the pointer is marked.)
      cursor: { drag: { x: false, y: false, setScale: false } },
      scales: { x: { time: false, auto: false, range: [-xr, xr] }, y: { auto: false, range: [-yr, yr] } },
      axes: axes(th, 'Re λ', 'Im λ', { space: 24 }),
      series: [
        {},
        {
          stroke: th.accent,
          paths: () => null,
          points: { show: true, size: 8, stroke: th.fg, fill: th.accent, width: 1 },
        },
      ],
      hooks: {
        drawClear: [
          (u) => {
            const { left, top, width, height } = u.bbox;
            const x0 = u.valToPos(0, 'x', true);
            u.ctx.save();
            u.ctx.fillStyle = th.warnBg;
            u.ctx.fillRect(x0, top, left + width - x0, height);
            u.ctx.restore();
            vline(u, x0, th.fg, 1.2);
          },
        ],
      },
    };
    this.plots.plane = newPlot(this.planeEl, opts, [pts.map((p) => p[0]), pts.map((p) => p[1])]);
  }

  rebuild() {
    this.buildSweepPlots();
    if (Number.isFinite(this.k)) this.setK(this.k);
    this.buildPlane();
  }

  resize() {
    for (const [key, el] of [['re', this.reEl], ['im', this.imEl], ['plane', this.planeEl]]) fitWidth(this.plots[key], el);
  }

  canvases() {
    return ['re', 'im', 'plane'].map((key) => this.plots[key]?.ctx.canvas).filter(Boolean);
  }
}
