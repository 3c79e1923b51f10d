// (d) The kinetic energy of a run against time, with a cursor at the animation's time and, for
// the paper's Figs. 4a and 6a, the other runs of the figure drawn beside it. uPlot draws it;
// the cursor is an element over the plot, moved (not the plot redrawn) at every frame.
import { axes, fitWidth, newPlot, theme, vline } from './colors.js';
import { fmt, h } from './format.js';

const COMPARISON_COLOURS = (th) => [th.warn, th.trail, th.third];

export class EnergyView {
  /**
   * `plotEl`: the plot's container; `legendEl`, `noteEl`: optional captions; `onSeek(t)`: a
   * click on the plot at time `t`.
   */
  constructor({ plotEl, legendEl, noteEl, onSeek }) {
    Object.assign(this, { plotEl, legendEl, noteEl, onSeek });
    this.run = null;
    this.label = '';
    this.comparisons = [];
    this.cursor = 0;
    this.plot = null;
  }

  /** A finished run (the core's trajectory object) and its legend label. */
  setRun(run, label = '') {
    this.run = run;
    this.label = label;
    this.comparisons = [];
    this.cursor = run.t[0] ?? 0;
    this.build();
    const parts = [];
    if (run.kineticEnergy.length) parts.push(`Kinetic energy varies by ${fmt(100 * run.kineticEnergyVariation, 3)}% of its initial value.`);
    parts.push(`Energy drift (max |E − E₀| / |E₀|): ${fmt(run.energyDrift, 2)}.`);
    if (this.noteEl) this.noteEl.textContent = parts.join(' ');
  }

  /**
   * Other runs to draw beside the current one (the paper's Figs. 4a and 6a show three):
   * `[{label, t, kineticEnergy}]` on the same time samples.
   */
  setComparisons(list) {
    this.comparisons = list;
    this.build();
  }

  /** Moves the cursor to time `t`. */
  setCursor(t) {
    this.cursor = t;
    if (this.plot && this.cursorEl) this.cursorEl.style.transform = `translateX(${this.plot.valToPos(t, 'x')}px)`;
  }

  canvas() {
    return this.plot?.ctx.canvas;
  }

  build() {
    const th = theme();
    this.plot?.destroy();
    this.plot = null;
    const run = this.run;
    this.legendEl?.replaceChildren();
    if (!run || run.samples < 2) return;
    const t = Array.from(run.t);
    const ke = Array.from(run.kineticEnergy);
    const ke0 = ke[0];
    const others = this.comparisons.map((c) => Array.from({ length: t.length }, (_, i) => (i < c.kineticEnergy.length ? c.kineticEnergy[i] : null)));
    const colours = COMPARISON_COLOURS(th);
    if (this.comparisons.length) {
      const item = (colour, text, dashed) =>
        h('span', { class: 'legend-item' }, h('span', { class: dashed ? 'legend-line dashed' : 'legend-line', style: { borderTopColor: colour } }), text);
      this.legendEl?.append(
        item(th.accent, `${this.label}, animated`, false),
        ...this.comparisons.map((c, j) => item(colours[j % colours.length], c.label, true)),
      );
    }
    const opts = {
      height: 220,
      scales: {
        x: { time: false },
        y: {
          range: (u, lo, hi) => {
            const a = Math.min(lo, ke0 * 0.98);
            const b = Math.max(hi, ke0 * 1.02);
            const pad = (b - a) * 0.05;
            return [a - pad, b + pad];
          },
        },
      },
      axes: axes(th, 'time t', 'kinetic energy', { size: 64 }),
      series: [
        {},
        ...this.comparisons.map((c, j) => ({ stroke: colours[j % colours.length], width: 1.5, dash: [6, 4], points: { show: false } })),
        { stroke: th.accent, width: 2, points: { show: false } },
      ],
      hooks: { draw: [(u) => this.drawMarks(u, th)] },
    };
    this.plot = newPlot(this.plotEl, opts, [t, ...others, ke]);
    this.cursorEl = h('div', { class: 'energy-cursor', style: { borderLeftColor: th.fg } });
    this.plot.over.append(this.cursorEl);
    this.setCursor(this.cursor);
    this.plot.over.addEventListener('click', (event) => {
      const rect = this.plot.over.getBoundingClientRect();
      this.onSeek?.(this.plot.posToVal(event.clientX - rect.left, 'x'));
    });
  }

  /** uPlot hook: the first overlap (dashed). */
  drawMarks(u, th) {
    const sit = this.run?.selfIntersectionTime;
    if (sit !== null && sit !== undefined) vline(u, u.valToPos(sit, 'x', true), th.warn, 1.5, [4, 3]);
  }

  resize() {
    if (fitWidth(this.plot, this.plotEl)) this.setCursor(this.cursor);
  }

  rebuild() {
    this.build();
  }
}
