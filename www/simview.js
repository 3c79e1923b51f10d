// (c) The animation of the chain of ellipses in the inertial frame, (d) its kinetic energy
// against time with a cursor synced to the animation, and snapshots at four chosen times.
// Every drawn pose is a sample returned by the wasm simulation: nothing is interpolated.
/* global uPlot */
import { axisStyle, theme } from './colors.js';
import { fmt } from './format.js';

/** Index of the last sample at or before time `t` (samples sorted by time). */
function sampleAt(times, t) {
  let lo = 0;
  let hi = times.length - 1;
  if (hi < 0) return -1;
  if (t <= times[0]) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}

/** Sample index nearest to time `t`. */
function nearestSample(times, t) {
  const i = sampleAt(times, t);
  if (i < 0) return -1;
  if (i + 1 < times.length && Math.abs(times[i + 1] - t) < Math.abs(times[i] - t)) return i + 1;
  return i;
}

/** Draws the chain at sample `i` with the world point (cx, cy) at canvas (ox, oy), `s` px/unit. */
function drawBody(ctx, run, i, b, { ox, oy, cx, cy, s, th, overlap }) {
  const n = run.links;
  const base = i * n * 3;
  const P = run.poses;
  const X = (x) => ox + (x - cx) * s;
  const Y = (y) => oy - (y - cy) * s;
  for (let j = 0; j < n; j++) {
    const x = P[base + 3 * j];
    const y = P[base + 3 * j + 1];
    const phi = P[base + 3 * j + 2];
    ctx.beginPath();
    ctx.ellipse(X(x), Y(y), s, Math.max(0.6, s * b), -phi, 0, 2 * Math.PI);
    ctx.fillStyle = j % 2 ? th.linkAlt : th.link;
    ctx.globalAlpha = 0.88;
    ctx.fill();
    ctx.globalAlpha = 1;
    ctx.lineWidth = overlap ? 2.5 : 1;
    ctx.strokeStyle = overlap ? th.warn : th.fg;
    ctx.stroke();
  }
  // Hinges, as the core places them.
  ctx.fillStyle = th.fg;
  const H = run.hinges;
  for (let j = 0; j + 1 < n; j++) {
    const p = 2 * (i * (n - 1) + j);
    ctx.beginPath();
    ctx.arc(X(H[p]), Y(H[p + 1]), Math.max(2, s * 0.09), 0, 2 * Math.PI);
    ctx.fill();
  }
  // The head: a dot near the front of the last link.
  const hd = base + 3 * (n - 1);
  const ex = P[hd] + 0.6 * Math.cos(P[hd + 2]);
  const ey = P[hd + 1] + 0.6 * Math.sin(P[hd + 2]);
  ctx.beginPath();
  ctx.arc(X(ex), Y(ey), Math.max(1.5, s * 0.07), 0, 2 * Math.PI);
  ctx.fillStyle = '#fff';
  ctx.fill();
}

/** Point `i` of one of the run's `samples x 2` series (the core's landmarks). */
const pointOf = (series) => (run, i) => [run[series][2 * i], run[series][2 * i + 1]];
/** Centroid of the link centres, front tip of the head link, rear tip of the tail link. */
const centroid = pointOf('centroids');
const headTip = pointOf('headTips');
const tailTip = pointOf('tailTips');

export class SimView {
  /**
   * Every element is optional except what the views shown need: the animation needs `canvas`
   * (its controls `timeEl`, `scrub`, `playBtn`, `warnEl` are optional), the energy plot
   * `energyEl`, the snapshots `snapCanvas` (the <linkfish-view> element shows one of them).
   */
  constructor({ canvas, timeEl, scrub, playBtn, warnEl, infoEl, energyEl, energyNoteEl, energyLegendEl, snapCanvas, snapInputs, onTime }) {
    this.energyLegendEl = energyLegendEl;
    this.comparisons = [];
    this.label = '';
    this.canvas = canvas;
    this.timeEl = timeEl;
    this.scrub = scrub;
    this.playBtn = playBtn;
    this.warnEl = warnEl;
    this.infoEl = infoEl;
    this.energyEl = energyEl;
    this.energyNoteEl = energyNoteEl;
    this.snapCanvas = snapCanvas;
    this.snapInputs = snapInputs ?? [];
    this.onTime = onTime;
    this.run = null;
    this.b = 0.2;
    this.index = 0;
    this.time = 0;
    this.playing = false;
    this.rate = 2; // simulated time units per second
    this.frame = 0;
    this.lastStamp = null;
    this.energyPlot = null;
    this.snapTimes = [null, null, null, null];
    this.scrub?.addEventListener('input', () => this.seekIndex(Number(this.scrub.value)));
  }

  /** A finished run (worker result) for aspect ratio `b`. */
  setRun(run, b, label = '') {
    this.run = run;
    this.b = b;
    this.label = label;
    this.comparisons = [];
    const wasPlaying = this.playing;
    this.pause();
    if (this.scrub) {
      this.scrub.max = String(Math.max(0, run.samples - 1));
      this.scrub.disabled = run.samples < 2;
    }
    this.seekIndex(0);
    this.buildEnergy();
    this.drawSnapshots();
    const parts = [];
    const ke = run.kineticEnergy;
    if (ke.length) {
      let lo = Infinity;
      let hi = -Infinity;
      for (const v of ke) {
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
      }
      parts.push(`Kinetic energy varies by ${fmt((100 * (hi - lo)) / ke[0], 3)}% of its initial value.`);
    }
    parts.push(`Energy drift (max |E − E₀| / |E₀|): ${fmt(run.energyDrift, 2)}.`);
    if (this.energyNoteEl) this.energyNoteEl.textContent = parts.join(' ');
    const info = [`${run.samples} samples up to t = ${fmt(run.t[run.samples - 1] ?? 0, 5)}.`];
    if (run.selfIntersectionTime !== null) info.push(`Links first overlap at t = ${fmt(run.selfIntersectionTime, 4)}: the model has no contact forces, so the motion after that is not physical.`);
    if (run.error) info.push(`The integration stopped early: ${run.error}`);
    if (this.infoEl) {
      this.infoEl.textContent = info.join(' ');
      this.infoEl.classList.toggle('error-text', Boolean(run.error));
    }
    if (wasPlaying) this.play();
  }

  clear(message, isError = false) {
    this.pause();
    if (!this.infoEl) return;
    this.infoEl.textContent = message;
    this.infoEl.classList.toggle('error-text', isError);
  }

  /** Centroid of the link centres at the current sample (world units), or null. */
  centre() {
    return this.run ? centroid(this.run, this.index) : null;
  }

  get times() {
    return this.run?.t ?? [];
  }

  seekIndex(i) {
    if (!this.run) return;
    this.index = Math.max(0, Math.min(this.run.samples - 1, Math.round(i)));
    this.time = this.run.t[this.index];
    this.render();
  }

  seekTime(t) {
    if (!this.run) return;
    this.time = Math.max(0, Math.min(t, this.run.t[this.run.samples - 1]));
    this.index = sampleAt(this.run.t, this.time);
    this.render();
  }

  play() {
    if (!this.run || this.run.samples < 2) return;
    if (this.index >= this.run.samples - 1) this.seekIndex(0);
    this.playing = true;
    this.lastStamp = null;
    this.updateButton();
    if (!this.frame) this.frame = requestAnimationFrame((ts) => this.tick(ts));
  }

  pause() {
    this.playing = false;
    if (this.frame) cancelAnimationFrame(this.frame);
    this.frame = 0;
    this.updateButton();
  }

  toggle() {
    if (this.playing) this.pause();
    else this.play();
  }

  step(delta) {
    this.pause();
    this.seekIndex(this.index + delta);
  }

  reset() {
    this.pause();
    this.seekIndex(0);
  }

  /** Keyboard on the animation: Space plays or pauses, arrows step, Home resets. */
  key(event) {
    const actions = { ' ': () => this.toggle(), ArrowRight: () => this.step(1), ArrowLeft: () => this.step(-1), Home: () => this.reset() };
    const action = actions[event.key];
    if (!action) return false;
    action();
    return true;
  }

  setRate(rate) {
    this.rate = rate;
    this.render();
  }

  updateButton() {
    if (this.playBtn) {
      this.playBtn.textContent = this.playing ? 'Pause' : 'Play';
      this.playBtn.setAttribute('aria-pressed', String(this.playing));
    }
    if (this.canvas) this.canvas.dataset.playing = this.playing ? '1' : '0';
  }

  tick(stamp) {
    this.frame = 0;
    if (!this.playing || !this.run) return;
    if (this.lastStamp !== null) {
      const dt = Math.min(0.1, (stamp - this.lastStamp) / 1000);
      this.time += dt * this.rate;
      const end = this.run.t[this.run.samples - 1];
      if (this.time >= end) {
        this.time = end;
        this.index = this.run.samples - 1;
        this.render();
        this.pause();
        return;
      }
      this.index = sampleAt(this.run.t, this.time);
      this.render();
    }
    this.lastStamp = stamp;
    this.frame = requestAnimationFrame((ts) => this.tick(ts));
  }

  render() {
    this.drawFrame();
    const t = this.run ? this.run.t[this.index] : 0;
    if (this.timeEl) this.timeEl.textContent = `t = ${t.toFixed(2)}`;
    if (this.scrub) {
      if (String(this.index) !== this.scrub.value) this.scrub.value = String(this.index);
      this.scrub.setAttribute('aria-valuetext', `t = ${t.toFixed(2)}`);
    }
    const sit = this.run?.selfIntersectionTime;
    const overlap = sit !== null && sit !== undefined && t >= sit;
    if (this.warnEl) {
      this.warnEl.hidden = !overlap;
      if (overlap) this.warnEl.textContent = `⚠ Links overlap since t = ${fmt(sit, 4)}: the model has no contact, so this is not physical.`;
    }
    this.energyPlot?.redraw(false, false);
    if (this.canvas) {
      this.canvas.dataset.t = String(t);
      this.canvas.dataset.index = String(this.index);
    }
    this.onTime?.(t);
  }

  fitCanvas(canvas, cssHeight) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(200, Math.floor(canvas.clientWidth || 480));
    const hgt = cssHeight(w);
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(hgt * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(hgt * dpr);
      canvas.style.height = `${hgt}px`;
    }
    const ctx = canvas.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { ctx, w, h: hgt };
  }

  drawFrame() {
    if (!this.canvas) return;
    const th = theme();
    const { ctx, w, h } = this.fitCanvas(this.canvas, (cw) => Math.round(Math.min(420, Math.max(200, cw * 0.56))));
    ctx.fillStyle = th.panel;
    ctx.fillRect(0, 0, w, h);
    const run = this.run;
    if (!run || run.samples < 1) {
      ctx.fillStyle = th.muted;
      ctx.font = '14px system-ui, sans-serif';
      ctx.fillText('Simulating…', 16, 28);
      return;
    }
    const n = run.links;
    const s = Math.min(w / (2 * n + 5), h / (n + 2.5));
    const [cx, cy] = centroid(run, this.index);
    const ox = w / 2;
    const oy = h / 2;
    // World grid (the camera follows the body, so the grid shows the motion).
    let g = 1;
    for (const step of [1, 2, 5, 10, 20, 50]) {
      g = step;
      if (step * s >= 36) break;
    }
    ctx.strokeStyle = th.grid;
    ctx.lineWidth = 1;
    ctx.beginPath();
    const xMin = cx - ox / s;
    const xMax = cx + ox / s;
    const yMin = cy - oy / s;
    const yMax = cy + oy / s;
    for (let x = Math.ceil(xMin / g) * g; x <= xMax; x += g) {
      const X = Math.round(ox + (x - cx) * s) + 0.5;
      ctx.moveTo(X, 0);
      ctx.lineTo(X, h);
    }
    for (let y = Math.ceil(yMin / g) * g; y <= yMax; y += g) {
      const Y = Math.round(oy - (y - cy) * s) + 0.5;
      ctx.moveTo(0, Y);
      ctx.lineTo(w, Y);
    }
    ctx.stroke();
    // Fading trails of the head and tail tips over the last 15 time units.
    const t0 = run.t[this.index] - 15;
    const first = Math.max(0, sampleAt(run.t, t0));
    const stride = Math.max(1, Math.floor((this.index - first) / 300));
    for (const [tip, color, width] of [[headTip, th.trail, 2.5], [tailTip, th.muted, 1.5]]) {
      ctx.strokeStyle = color;
      ctx.lineWidth = width;
      let prev = null;
      for (let i = first; i <= this.index; i += stride) {
        const [x, y] = tip(run, i);
        const P = [ox + (x - cx) * s, oy - (y - cy) * s];
        if (prev) {
          ctx.globalAlpha = 0.05 + 0.85 * ((i - first) / Math.max(1, this.index - first));
          ctx.beginPath();
          ctx.moveTo(prev[0], prev[1]);
          ctx.lineTo(P[0], P[1]);
          ctx.stroke();
        }
        prev = P;
      }
      ctx.globalAlpha = 1;
    }
    const sit = run.selfIntersectionTime;
    const overlap = sit !== null && run.t[this.index] >= sit;
    drawBody(ctx, run, this.index, this.b, { ox, oy, cx, cy, s, th, overlap });
    // Captions.
    ctx.fillStyle = th.fg;
    ctx.font = '13px system-ui, sans-serif';
    ctx.fillText(`t = ${run.t[this.index].toFixed(2)}   (×${this.rate} real time)`, 10, 20);
    if (w >= 440) {
      ctx.fillStyle = th.muted;
      ctx.textAlign = 'right';
      ctx.fillText(`grid: ${g} a · camera follows the body`, w - 10, 20);
      ctx.textAlign = 'left';
    }
    if (overlap) {
      ctx.strokeStyle = th.warn;
      ctx.lineWidth = 4;
      ctx.strokeRect(2, 2, w - 4, h - 4);
    }
  }

  /**
   * Other runs to draw beside the current one in the energy plot (the paper's Figs. 4a and
   * 6a show three): `[{label, t, kineticEnergy}]` on the same time samples.
   */
  setComparisons(list) {
    this.comparisons = list;
    this.buildEnergy();
  }

  buildEnergy() {
    const th = theme();
    this.energyPlot?.destroy();
    this.energyPlot = null;
    const run = this.run;
    if (!this.energyEl) return;
    this.energyLegendEl?.replaceChildren();
    if (!run || run.samples < 2) return;
    const t = Array.from(run.t);
    const ke = Array.from(run.kineticEnergy);
    const ke0 = ke[0];
    const others = this.comparisons.map((c) => Array.from({ length: t.length }, (_, i) => (i < c.kineticEnergy.length ? c.kineticEnergy[i] : null)));
    const colours = [th.warn, th.trail, '#cc79a7'];
    if (this.comparisons.length) {
      const item = (colour, text, dashed) => {
        const line = document.createElement('span');
        line.className = dashed ? 'legend-line dashed' : 'legend-line';
        line.style.borderTopColor = colour;
        const span = document.createElement('span');
        span.className = 'legend-item';
        span.append(line, text);
        return span;
      };
      this.energyLegendEl?.append(
        item(th.accent, `${this.label}, animated`, false),
        ...this.comparisons.map((c, j) => item(colours[j % colours.length], c.label, true)),
      );
    }
    const common = axisStyle(th);
    const opts = {
      width: Math.max(240, Math.floor(this.energyEl.clientWidth || 400)),
      height: 220,
      legend: { show: false },
      cursor: { drag: { x: false, y: false, setScale: false }, points: { show: false } },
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
      axes: [
        { ...common, label: 'time t' },
        { ...common, label: 'kinetic energy', size: 64 },
      ],
      series: [
        {},
        ...this.comparisons.map((c, j) => ({ stroke: colours[j % colours.length], width: 1.5, dash: [6, 4], points: { show: false } })),
        { stroke: th.accent, width: 2, points: { show: false } },
      ],
      hooks: {
        draw: [
          (u) => {
            const { ctx } = u;
            const { top, height } = u.bbox;
            const px = uPlot.pxRatio ?? 1;
            ctx.save();
            const sit = this.run?.selfIntersectionTime;
            if (sit !== null && sit !== undefined) {
              const xs = u.valToPos(sit, 'x', true);
              ctx.strokeStyle = th.warn;
              ctx.setLineDash([4 * px, 3 * px]);
              ctx.lineWidth = 1.5 * px;
              ctx.beginPath();
              ctx.moveTo(xs, top);
              ctx.lineTo(xs, top + height);
              ctx.stroke();
              ctx.setLineDash([]);
            }
            const x = u.valToPos(this.run ? this.run.t[this.index] : 0, 'x', true);
            ctx.strokeStyle = th.fg;
            ctx.lineWidth = 1.5 * px;
            ctx.beginPath();
            ctx.moveTo(x, top);
            ctx.lineTo(x, top + height);
            ctx.stroke();
            ctx.restore();
          },
        ],
      },
    };
    this.energyPlot = new uPlot(opts, [t, ...others, ke], this.energyEl);
    this.energyPlot.root.setAttribute('aria-hidden', 'true');
    this.energyPlot.over.addEventListener('click', (event) => {
      const rect = this.energyPlot.over.getBoundingClientRect();
      this.pause();
      this.seekTime(this.energyPlot.posToVal(event.clientX - rect.left, 'x'));
    });
  }

  /** The four snapshot times: the chosen ones, or 0, T/3, 2T/3, T. */
  snapshotTimes() {
    const end = this.run ? this.run.t[this.run.samples - 1] : 0;
    return this.snapTimes.map((t, j) => (t === null ? (end * j) / 3 : t));
  }

  setSnapshotTime(j, t) {
    this.snapTimes[j] = t;
    this.drawSnapshots();
  }

  drawSnapshots() {
    if (!this.snapCanvas) return;
    const th = theme();
    const { ctx, w, h } = this.fitCanvas(this.snapCanvas, (cw) => (cw < 520 ? Math.round(cw * 0.9) : Math.round(Math.max(130, cw * 0.22))));
    ctx.fillStyle = th.bg;
    ctx.fillRect(0, 0, w, h);
    const run = this.run;
    if (!run || run.samples < 1) return;
    const twoRows = w < 520;
    const cols = twoRows ? 2 : 4;
    const rows = twoRows ? 2 : 1;
    const pw = w / cols;
    const ph = h / rows;
    const n = run.links;
    const s = Math.min(pw / (2 * n + 1.5), ph / (n + 2));
    const times = this.snapshotTimes();
    times.forEach((t, j) => {
      const i = nearestSample(run.t, t);
      const col = j % cols;
      const row = Math.floor(j / cols);
      const x0 = col * pw;
      const y0 = row * ph;
      ctx.fillStyle = th.panel;
      ctx.fillRect(x0 + 3, y0 + 3, pw - 6, ph - 6);
      const [cx, cy] = centroid(run, i);
      ctx.save();
      ctx.beginPath();
      ctx.rect(x0 + 3, y0 + 3, pw - 6, ph - 6);
      ctx.clip();
      const sit = run.selfIntersectionTime;
      drawBody(ctx, run, i, this.b, { ox: x0 + pw / 2, oy: y0 + ph / 2 + 8, cx, cy, s, th, overlap: sit !== null && run.t[i] >= sit });
      ctx.restore();
      ctx.fillStyle = th.fg;
      ctx.font = '12px system-ui, sans-serif';
      ctx.fillText(`t = ${fmt(run.t[i], 4)}`, x0 + 10, y0 + 20);
      const [x, y] = centroid(run, i);
      ctx.fillStyle = th.muted;
      const one = (v) => (Math.abs(v) < 0.05 ? 0 : v).toFixed(1);
      ctx.fillText(`centre (${one(x)}, ${one(y)})`, x0 + 10, y0 + ph - 12);
    });
    this.snapInputs.forEach((input, j) => {
      if (document.activeElement !== input && this.snapTimes[j] === null) input.placeholder = fmt(times[j], 4);
    });
  }

  resize() {
    this.render();
    this.drawSnapshots();
    if (this.energyPlot) {
      const width = Math.max(240, Math.floor(this.energyEl.clientWidth || 400));
      if (width !== this.energyPlot.width) this.energyPlot.setSize({ width, height: this.energyPlot.height });
    }
  }

  rebuild() {
    this.buildEnergy();
    this.render();
    this.drawSnapshots();
  }

  csv() {
    const run = this.run;
    if (!run) return null;
    const joints = run.links - 1;
    const head = ['t', 'kinetic_energy', 'energy', ...Array.from({ length: joints }, (_, j) => `theta_${j + 1}`)];
    const lines = [head.join(',')];
    for (let i = 0; i < run.samples; i++) {
      const row = [run.t[i], run.kineticEnergy[i], run.energy[i]];
      for (let j = 0; j < joints; j++) row.push(run.theta[i * joints + j]);
      lines.push(row.join(','));
    }
    return lines.join('\n') + '\n';
  }
}
