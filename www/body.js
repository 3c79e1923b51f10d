// The chain of ellipses as the simulation views draw it: the landmarks of a run's samples and
// one pose drawn on a canvas. Every point and length drawn is one the core returned (poses,
// hinges, tips and centroids of the run's samples, the links' semi-axes; the sample of a time
// is the core's nearestSample); nothing is interpolated or derived here.
import { widthOf } from './format.js';

/** Point `i` of one of the run's `samples x 2` series (the core's landmarks). */
const pointOf = (series) => (run, i) => [run[series][2 * i], run[series][2 * i + 1]];
/** Centroid of the link centres, front tip of the head link, rear tip of the tail link. */
export const centroid = pointOf('centroids');
export const headTip = pointOf('headTips');
export const tailTip = pointOf('tailTips');

/** Whether the links of `run` overlap at sample `i` (from the core's first overlap time). */
export function overlapsAt(run, i) {
  const sit = run.selfIntersectionTime;
  return sit !== null && sit !== undefined && run.t[i] >= sit;
}

/**
 * Sizes `canvas` to its CSS width (height `cssHeight(width)`) in device pixels and returns its
 * context scaled to CSS pixels: `{ctx, w, h}`.
 */
export function fitCanvas(canvas, cssHeight) {
  const dpr = window.devicePixelRatio || 1;
  const w = widthOf(canvas, 200, 480);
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

/** The canvas `X(x)` and `Y(y)` of world coordinates in the view with the world point (cx, cy) at canvas (ox, oy), `s` px/unit. */
export const canvasOf = ({ ox, oy, cx, cy, s }) => ({ X: (x) => ox + (x - cx) * s, Y: (y) => oy - (y - cy) * s });

/** Draws the chain at sample `i` in the view `{ox, oy, cx, cy, s}` (`canvasOf`), in theme `th`. */
export function drawBody(ctx, run, i, { s, th, overlap, ...view }) {
  const n = run.links;
  const [a, b] = run.semiAxes;
  const base = i * n * 3;
  const P = run.poses;
  const { X, Y } = canvasOf({ s, ...view });
  for (let j = 0; j < n; j++) {
    const x = P[base + 3 * j];
    const y = P[base + 3 * j + 1];
    const phi = P[base + 3 * j + 2];
    ctx.beginPath();
    ctx.ellipse(X(x), Y(y), s * a, Math.max(0.6, s * b), -phi, 0, 2 * Math.PI);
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
  // The head: a dot 60% of the way from the head link's centre to its front tip.
  const hd = base + 3 * (n - 1);
  const [tx, ty] = headTip(run, i);
  const ex = P[hd] + 0.6 * (tx - P[hd]);
  const ey = P[hd + 1] + 0.6 * (ty - P[hd + 1]);
  ctx.beginPath();
  ctx.arc(X(ex), Y(ey), Math.max(1.5, s * 0.07), 0, 2 * Math.PI);
  ctx.fillStyle = '#fff';
  ctx.fill();
}
