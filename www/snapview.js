// (e) Snapshots: the body at the core's snapshot times of a run (the run's `snapshotIndices`,
// as in the paper's Figs. 4b and 6b and `linkfish snapshot --view snapshots`) unless the user
// picks others, each centred on itself, at one scale.
import { centroid, drawBody, fitCanvas, overlapsAt } from './body.js';
import { theme } from './colors.js';
import { fmt } from './format.js';

export class SnapshotView {
  /**
   * `canvas`: where the snapshots are drawn; `inputs`: optional time inputs, one a snapshot;
   * `nearest(times, t)`: the core's sample nearest to a chosen time (needed with inputs).
   */
  constructor({ canvas, inputs = [], nearest = null }) {
    Object.assign(this, { canvas, inputs, nearest });
    this.run = null;
    /** The user's times by snapshot (none or null: the core's). */
    this.chosen = [];
  }

  setRun(run) {
    this.run = run;
    this.draw();
  }

  /** Sets snapshot `j`'s time (null: the core's). */
  setTime(j, t) {
    this.chosen[j] = t;
    this.draw();
  }

  /** The sample of each snapshot. */
  samples() {
    const run = this.run;
    return Array.from(run.snapshotIndices, (i, j) => (this.chosen[j] == null ? i : this.nearest(run.t, this.chosen[j])));
  }

  draw() {
    const th = theme();
    const { ctx, w, h } = fitCanvas(this.canvas, (cw) => (cw < 520 ? Math.round(cw * 0.9) : Math.round(Math.max(130, cw * 0.22))));
    ctx.fillStyle = th.bg;
    ctx.fillRect(0, 0, w, h);
    const run = this.run;
    if (!run || run.samples < 1) return;
    const twoRows = w < 520;
    const cols = twoRows ? 2 : 4;
    const rows = twoRows ? 2 : 1;
    const pw = w / cols;
    const ph = h / rows;
    const reach = run.links * run.semiAxes[0];
    const s = Math.min(pw / (2 * reach + 1.5), ph / (reach + 2));
    const samples = this.samples();
    samples.forEach((i, j) => {
      const x0 = (j % cols) * pw;
      const y0 = Math.floor(j / cols) * ph;
      ctx.fillStyle = th.panel;
      ctx.fillRect(x0 + 3, y0 + 3, pw - 6, ph - 6);
      const [cx, cy] = centroid(run, i);
      ctx.save();
      ctx.beginPath();
      ctx.rect(x0 + 3, y0 + 3, pw - 6, ph - 6);
      ctx.clip();
      drawBody(ctx, run, i, { ox: x0 + pw / 2, oy: y0 + ph / 2 + 8, cx, cy, s, th, overlap: overlapsAt(run, i) });
      ctx.restore();
      ctx.fillStyle = th.fg;
      ctx.font = '12px system-ui, sans-serif';
      ctx.fillText(`t = ${fmt(run.t[i], 4)}`, x0 + 10, y0 + 20);
      ctx.fillStyle = th.muted;
      const one = (v) => (Math.abs(v) < 0.05 ? 0 : v).toFixed(1);
      ctx.fillText(`centre (${one(cx)}, ${one(cy)})`, x0 + 10, y0 + ph - 12);
    });
    this.inputs.forEach((input, j) => {
      if (document.activeElement !== input && this.chosen[j] == null) input.placeholder = fmt(run.t[samples[j]], 4);
    });
  }

  resize() {
    this.draw();
  }

  rebuild() {
    this.draw();
  }
}
