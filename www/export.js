// Downloads: PNG of a view's canvases, CSV and JSON text. Files are made in the page (Blob
// URLs); nothing is sent anywhere.
import { theme } from './colors.js';

export function download(name, blob) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  a.rel = 'noopener';
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

export function downloadText(name, text, type) {
  download(name, new Blob([text], { type }));
}

/** Stacks the canvases under a title on the page's background and downloads them as PNG. */
export function downloadPng(name, canvases, title) {
  const list = canvases.filter((c) => c && c.width > 0 && c.height > 0);
  if (!list.length) return false;
  const dpr = window.devicePixelRatio || 1;
  const pad = Math.round(12 * dpr);
  const titleH = Math.round(28 * dpr);
  const width = Math.max(...list.map((c) => c.width)) + 2 * pad;
  const height = list.reduce((s, c) => s + c.height + pad, pad + titleH);
  const out = document.createElement('canvas');
  out.width = width;
  out.height = height;
  const ctx = out.getContext('2d');
  const th = theme();
  ctx.fillStyle = th.bg;
  ctx.fillRect(0, 0, width, height);
  ctx.fillStyle = th.fg;
  ctx.font = `${Math.round(15 * dpr)}px system-ui, sans-serif`;
  ctx.fillText(title, pad, pad + Math.round(16 * dpr));
  let y = pad + titleH;
  for (const c of list) {
    ctx.drawImage(c, pad, y);
    y += c.height + pad;
  }
  out.toBlob((blob) => blob && download(name, blob), 'image/png');
  return true;
}
