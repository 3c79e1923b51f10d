// (c) The animation of the chain of ellipses in the inertial frame: play, pause, step, scrub,
// the camera following the body, fading trails of the tips. Every drawn pose is a sample
// returned by the wasm simulation: nothing is interpolated.
import { canvasOf, centroid, drawBody, fitCanvas, headTip, overlapsAt, tailTip } from './body.js';
import { theme } from './colors.js';
import { fmt } from './format.js';

/** Trails show the tips over this much simulated time. */
const TRAIL_TIME = 15;
/** Opacity steps of the trails (one stroke each). */
const TRAIL_SHADES = 12;
/** The speeds (simulated time units per second; the page's menu), and the one it starts at. */
export const RATES = [0.5, 1, 2, 5, 10, 25];
export const START_RATE = 2;

export class AnimationView {
  /**
   * `canvas`: where the body is drawn (its keys: `key`); `timeEl`, `scrub`, `playBtn`,
   * `backBtn`, `stepBtn`, `resetBtn`, `rate` (the speed menu), `warnEl`, `infoEl`: its optional
   * controls (wired here) and captions; `nearest(times, t)`: the core's sample nearest to a
   * time (the one shown at that time); `onTime(t)`: the shown sample's time changed;
   * `onPlaying(playing)`: the animation started or stopped.
   */
  constructor({ canvas, timeEl, scrub, playBtn, backBtn, stepBtn, resetBtn, rate, warnEl, infoEl, nearest, onTime, onPlaying }) {
    Object.assign(this, { canvas, timeEl, scrub, playBtn, warnEl, infoEl, nearest, onTime, onPlaying });
    this.run = null;
    this.index = 0;
    this.time = 0;
    this.playing = false;
    this.rate = rate ? Number(rate.value) : START_RATE;
    this.frame = 0;
    this.lastStamp = null;
    this.scrub?.addEventListener('input', () => this.seekIndex(Number(this.scrub.value)));
    playBtn?.addEventListener('click', () => this.toggle());
    backBtn?.addEventListener('click', () => this.step(-1));
    stepBtn?.addEventListener('click', () => this.step(1));
    resetBtn?.addEventListener('click', () => this.reset());
    rate?.addEventListener('change', () => this.setRate(Number(rate.value)));
    canvas.addEventListener('keydown', (event) => {
      if (this.key(event)) event.preventDefault();
    });
  }

  /** A finished run (the core's trajectory object). */
  setRun(run) {
    this.run = run;
    const wasPlaying = this.playing;
    this.pause();
    if (this.scrub) {
      this.scrub.max = String(Math.max(0, run.samples - 1));
      this.scrub.disabled = run.samples < 2;
    }
    this.seekIndex(0);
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

  seekIndex(i) {
    if (!this.run) return;
    this.index = Math.max(0, Math.min(this.run.samples - 1, Math.round(i)));
    this.time = this.run.t[this.index];
    this.render();
  }

  seekTime(t) {
    if (!this.run) return;
    this.time = Math.max(0, Math.min(t, this.run.t[this.run.samples - 1]));
    this.index = this.nearest(this.run.t, this.time);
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
    if (this.playing !== this.wasPlaying) {
      this.wasPlaying = this.playing;
      this.onPlaying?.(this.playing);
    }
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
      this.index = this.nearest(this.run.t, this.time);
      this.render();
    }
    this.lastStamp = stamp;
    this.frame = requestAnimationFrame((ts) => this.tick(ts));
  }

  render() {
    this.draw();
    const run = this.run;
    const t = run ? run.t[this.index] : 0;
    const label = `t = ${t.toFixed(2)}`;
    if (this.timeEl) this.timeEl.textContent = label;
    if (this.scrub) {
      if (String(this.index) !== this.scrub.value) this.scrub.value = String(this.index);
      this.scrub.setAttribute('aria-valuetext', label);
    }
    const overlap = Boolean(run) && overlapsAt(run, this.index);
    if (this.warnEl) {
      this.warnEl.hidden = !overlap;
      if (overlap) this.warnEl.textContent = `⚠ Links overlap since t = ${fmt(run.selfIntersectionTime, 4)}: the model has no contact, so this is not physical.`;
    }
    if (this.canvas) {
      this.canvas.dataset.t = String(t);
      this.canvas.dataset.index = String(this.index);
    }
    this.onTime?.(t);
  }

  draw() {
    if (!this.canvas) return;
    const th = theme();
    const { ctx, w, h } = fitCanvas(this.canvas, (cw) => Math.round(Math.min(420, Math.max(200, cw * 0.56))));
    ctx.fillStyle = th.panel;
    ctx.fillRect(0, 0, w, h);
    const run = this.run;
    if (!run || run.samples < 1) {
      ctx.fillStyle = th.muted;
      ctx.font = '14px system-ui, sans-serif';
      ctx.fillText('Simulating…', 16, 28);
      return;
    }
    // The straight body (2 N a long) and a margin, across the canvas.
    const reach = run.links * run.semiAxes[0];
    const s = Math.min(w / (2 * reach + 5), h / (reach + 2.5));
    const [cx, cy] = centroid(run, this.index);
    const ox = w / 2;
    const oy = h / 2;
    const { X, Y } = canvasOf({ ox, oy, cx, cy, s });
    // World grid (the camera follows the body, so the grid shows the motion).
    let g = 1;
    for (const step of [1, 2, 5, 10, 20, 50]) {
      g = step;
      if (step * s >= 36) break;
    }
    ctx.strokeStyle = th.grid;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let x = Math.ceil((cx - ox / s) / g) * g; x <= cx + ox / s; x += g) {
      const gx = Math.round(X(x)) + 0.5;
      ctx.moveTo(gx, 0);
      ctx.lineTo(gx, h);
    }
    for (let y = Math.ceil((cy - oy / s) / g) * g; y <= cy + oy / s; y += g) {
      const gy = Math.round(Y(y)) + 0.5;
      ctx.moveTo(0, gy);
      ctx.lineTo(w, gy);
    }
    ctx.stroke();
    // Fading trails of the head and tail tips: TRAIL_SHADES strokes of growing opacity.
    const first = this.nearest(run.t, run.t[this.index] - TRAIL_TIME);
    const stride = Math.max(1, Math.floor((this.index - first) / 300));
    const span = Math.max(1, this.index - first);
    for (const [tip, color, width] of [[headTip, th.trail, 2.5], [tailTip, th.muted, 1.5]]) {
      ctx.strokeStyle = color;
      ctx.lineWidth = width;
      for (let shade = 0; shade < TRAIL_SHADES; shade++) {
        ctx.globalAlpha = 0.05 + (0.85 * (shade + 1)) / TRAIL_SHADES;
        ctx.beginPath();
        for (let i = first + stride; i <= this.index; i += stride) {
          if (Math.min(TRAIL_SHADES - 1, Math.floor(((i - first) / span) * TRAIL_SHADES)) !== shade) continue;
          const [x0, y0] = tip(run, i - stride);
          const [x1, y1] = tip(run, i);
          ctx.moveTo(X(x0), Y(y0));
          ctx.lineTo(X(x1), Y(y1));
        }
        ctx.stroke();
      }
      ctx.globalAlpha = 1;
    }
    const overlap = overlapsAt(run, this.index);
    drawBody(ctx, run, this.index, { ox, oy, cx, cy, s, th, overlap });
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

  resize() {
    this.render();
  }

  rebuild() {
    this.render();
  }
}
