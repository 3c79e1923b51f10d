// The explorer page in headless Chromium, for `npm run bench` (driven by bench/run.sh).
//
//   node bench/page.mjs [--out FILE] [--reps N] [--quick] [--root DIR (another site, to test)]
//                       [--only first|long|coupled (one group of cases, to rerun or profile it)]
//
// Serves the repository with scripts/serve.mjs on a free loopback port and opens index.html in
// /usr/bin/chromium (via playwright-core), a fresh profile per repetition. It measures only what
// the page exposes, and prints "not measured: ..." for whatever it lacks; it never fails
// because of the page:
//
// * time to the first complete N = 2 map: from navigation start (performance.timeOrigin) to the
//   moment `data-map-ready` is first set on <body> (document.body.dataset.mapReady), observed
//   by a MutationObserver installed before any page script runs; and, to explain it, when the
//   downloads ended and the page's own `linkfish:*` performance marks were set (modules
//   evaluated, wasm compiled, instantiated, views built, map computed, map ready, ...);
// * animation frame rate while a map is recomputed: the page's own requestAnimationFrame
//   callbacks are counted (distinct frame timestamps). A recompute is requested the way a
//   user would: by changing a map control (an element marked `data-map-control`, or an
//   input/select named or labelled for the links or the map's k or b range), else by a new URL
//   query (?n=3) announced with a popstate event. The recompute is seen as `data-map-ready`
//   being removed or changed and then set again. The rate is counted over the recompute, or
//   over one second from the request if the recompute is shorter;
// * long chains as a new user would open them: ?n=16, ?n=32 and ?n=64 (one fresh profile each),
//   time from navigation to the first complete map (`data-map-ready`), the grid it shows
//   (`data-map-grid` on the map's plot, "NBxNK"), when the progress bar (a `<progress>` in
//   the map view) first became visible, and the finest grid reached within LONG_WATCH_MS;
// * the coupled hydrodynamics as a researcher would open it: N = 2 and 3 with
//   `hydro=coupled&gap=0.1&bmin=0.1` (the page's b range when coupled is chosen), measured as
//   the long chains are, in a 420 x 900 viewport, where the page's map is about 278 x 267
//   cells (the targets' 256 x 256; at 1280 x 900 it computes 512 x 464).
import { chromium } from 'playwright-core';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { startServer } from '../scripts/serve.mjs';
import { CHROMIUM, CHROMIUM_ARGS } from '../scripts/chromium.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const quick = args.includes('--quick');
const only = opt('--only');
if (only && !['first', 'long', 'coupled'].includes(only)) throw new Error(`--only takes first, long or coupled, not ${only}`);
const inGroup = (group) => !only || only === group;
const reps = Number(opt('--reps', quick ? 1 : 5));
const out = opt('--out');
const log = (msg) => process.stderr.write(`bench page: ${msg}\n`);

const FIRST_MAP_TIMEOUT_MS = 20000;
/** Long chains timed as a new user would open them (see the header). */
const LONG_CHAINS = !inGroup('long') ? [] : quick ? [16] : [16, 32, 64];
const LONG_TIMEOUT_MS = 180000;
const LONG_WATCH_MS = 60000;
const RECOMPUTE_TIMEOUT_MS = 20000;

// Runs in the page before its own scripts.
function instrument() {
  const bench = { mapReady: [], ready: [], frames: [] };
  window.__bench = bench;
  const raf = window.requestAnimationFrame.bind(window);
  window.requestAnimationFrame = (cb) =>
    raf((ts) => {
      const f = bench.frames;
      if (f.length === 0 || f[f.length - 1] !== ts) f.push(ts);
      return cb(ts);
    });
  const watch = () => {
    const body = document.body;
    if (!body) return false;
    const record = (name) => {
      const list = name === 'data-map-ready' ? bench.mapReady : bench.ready;
      list.push({ t: performance.now(), value: body.getAttribute(name) });
    };
    if (body.hasAttribute('data-map-ready')) record('data-map-ready');
    if (body.hasAttribute('data-ready')) record('data-ready');
    new MutationObserver((muts) => {
      for (const m of muts) record(m.attributeName);
    }).observe(body, { attributes: true, attributeFilter: ['data-map-ready', 'data-ready'] });
    return true;
  };
  if (!watch()) {
    new MutationObserver((_, obs) => {
      if (watch()) obs.disconnect();
    }).observe(document, { childList: true, subtree: true });
  }
}

// Runs in the page: asks for a recompute; returns what it did, or null.
function requestRecompute() {
  const fire = (el) => {
    el.dispatchEvent(new Event('input', { bubbles: true }));
    el.dispatchEvent(new Event('change', { bubbles: true }));
  };
  const change = (el) => {
    if (el instanceof HTMLSelectElement) {
      if (el.options.length < 2) return false;
      el.selectedIndex = (el.selectedIndex + 1) % el.options.length;
      fire(el);
      return true;
    }
    if (el instanceof HTMLInputElement && ['number', 'range', 'text', ''].includes(el.type)) {
      const v = Number(el.value);
      if (!Number.isFinite(v)) return false;
      const max = el.max !== '' ? Number(el.max) : Infinity;
      const min = el.min !== '' ? Number(el.min) : -Infinity;
      const step = el.step && el.step !== 'any' ? Number(el.step) : 0;
      let next = step > 0 ? v + step : v === 0 ? 1 : Number((v * 1.1).toPrecision(6));
      if (next > max) next = step > 0 ? v - step : Number((v / 1.1).toPrecision(6));
      if (next < min) return false;
      el.value = String(next);
      fire(el);
      return true;
    }
    return false;
  };
  const controls = [...document.querySelectorAll('input, select')];
  const named = (idRe, labelRe) =>
    controls.filter((el) => {
      const label = el.labels && el.labels[0] ? el.labels[0].textContent : '';
      return idRe.test(`${el.id} ${el.name}`) || labelRe.test(`${el.getAttribute('aria-label') || ''} ${label}`);
    });
  // The map's own range first (it changes only the map), then the number of links.
  const candidates = [
    ...document.querySelectorAll('[data-map-control]'),
    ...named(/(^|[-_\s])(kmax|k-max|kmin|k-min|bmax|b-max|bmin|b-min)\b/i, /^\s*map\b.*\b(largest|smallest|max|min|range)\b/i),
    ...named(/(^|[-_\s])(n|links)\b/i, /^\s*(links|number of links)\b/i),
  ];
  for (const el of candidates) {
    if (change(el)) return `changed the control ${el.tagName.toLowerCase()}#${el.id || el.name}`;
  }
  return null;
}

function requestByUrl() {
  history.pushState(null, '', '?n=3');
  window.dispatchEvent(new PopStateEvent('popstate', { state: null }));
  return 'pushed the URL query ?n=3 and dispatched popstate';
}

/**
 * Runs in the page: when its start-up reached each step, in ms from navigation: the page's own
 * `linkfish:*` performance marks (www/main.js, www/mapview.js) and the end of the downloads of
 * the page script, uPlot and the wasm (resource timing).
 */
function phasesOf() {
  const out = {};
  for (const e of performance.getEntriesByType('resource')) {
    const m = /\/(page\.bundle\.js|uPlot\.iife\.min\.js|linkfish_bg\.wasm)$/.exec(e.name);
    if (m && !(`fetched ${m[1]}` in out)) out[`fetched ${m[1]}`] = e.responseEnd;
  }
  for (const e of performance.getEntriesByType('mark')) {
    if (e.name.startsWith('linkfish:') && !(e.name.slice(9) in out)) out[e.name.slice(9)] = e.startTime;
  }
  return out;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function waitFor(page, fn, arg, timeout) {
  const t0 = Date.now();
  while (Date.now() - t0 < timeout) {
    const v = await page.evaluate(fn, arg);
    if (v) return v;
    await sleep(25);
  }
  return null;
}

const framesIn = (frames, t0, t1) => frames.filter((t) => t >= t0 && t <= t1);

function fpsOf(frames, t0, t1) {
  const f = framesIn(frames, t0, t1);
  let gap = 0;
  const all = [t0, ...f, t1];
  for (let i = 1; i < all.length; i++) gap = Math.max(gap, all[i] - all[i - 1]);
  return { fps: (1000 * f.length) / (t1 - t0), frames: f.length, window_ms: t1 - t0, longest_gap_ms: gap };
}

async function oneRun(url, withRecompute) {
  const profile = mkdtempSync(join(tmpdir(), 'linkfish-bench-chromium-'));
  const ctx = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: CHROMIUM_ARGS,
    viewport: { width: 1280, height: 900 },
  });
  const result = {};
  try {
    await ctx.addInitScript(instrument);
    const page = ctx.pages()[0] ?? (await ctx.newPage());
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(url, { waitUntil: 'commit' });
    // The first complete map: data-map-ready set (to anything but "0"/"false"/"").
    const firstMap = await waitFor(
      page,
      () => {
        const b = window.__bench;
        if (!b) return null;
        const hit = b.mapReady.find((r) => r.value !== null && !['', '0', 'false'].includes(r.value));
        if (hit) return hit;
        // The page finished (data-ready set) more than 3 s ago and never set data-map-ready.
        const done = b.ready.find((r) => r.value !== null);
        if (done && performance.now() - done.t > 3000) return { lacks: true };
        return null;
      },
      null,
      FIRST_MAP_TIMEOUT_MS,
    );
    const pageReady = await page.evaluate(() => window.__bench?.ready.find((r) => r.value !== null) ?? null);
    result.page_ready_ms = pageReady ? pageReady.t : null;
    result.page_errors = errors;
    if (!firstMap || firstMap.lacks) {
      result.first_map_ms = null;
      result.first_map_note = 'not measured: page lacks map';
      return result;
    }
    result.first_map_ms = firstMap.t;
    result.phases = await page.evaluate(phasesOf);
    if (!withRecompute) return result;
    // Is there an animation? One idle second.
    const t0 = await page.evaluate(() => performance.now());
    await sleep(1000);
    const idle = await page.evaluate((t0) => {
      const now = performance.now();
      return { frames: window.__bench.frames.filter((t) => t >= t0), t1: now };
    }, t0);
    result.idle = fpsOf(idle.frames, t0, idle.t1);
    if (result.idle.frames < 10) {
      // Not playing: press the page's play button, if it has one, as a user would.
      const pressed = await page.evaluate(() => {
        const buttons = [...document.querySelectorAll('button, [role=button]')];
        const play = buttons.find((el) => /(^|[-_\s])play\b/i.test(`${el.id} ${el.getAttribute('aria-label') || ''} ${el.textContent}`));
        if (!play) return false;
        play.click();
        return true;
      });
      if (pressed) {
        await sleep(300);
        const t2 = await page.evaluate(() => performance.now());
        await sleep(1000);
        const again = await page.evaluate((t0) => ({ frames: window.__bench.frames.filter((t) => t >= t0), t1: performance.now() }), t2);
        result.idle = fpsOf(again.frames, t2, again.t1);
        result.pressed_play = true;
      }
    }
    if (result.idle.frames < 10) {
      result.fps_note = 'not measured: page runs no requestAnimationFrame animation';
      return result;
    }
    const before = await page.evaluate(() => window.__bench.mapReady.length);
    const trigger = await page.evaluate(() => performance.now());
    let how = await page.evaluate(requestRecompute);
    const seen = (n) => window.__bench.mapReady.length > n;
    let changed = await waitFor(page, seen, before, 3000);
    if (!changed && !how) {
      how = await page.evaluate(requestByUrl);
      changed = await waitFor(page, seen, before, 3000);
    }
    result.recompute_request = how;
    if (!changed) {
      result.fps_note = 'not measured: found no way to make the page recompute its map';
      return result;
    }
    // Wait for the recompute to finish: data-map-ready set again after the request.
    const done = await waitFor(
      page,
      (n) => {
        // Either cleared then set again, or set to a new value directly.
        const recs = window.__bench.mapReady.slice(n);
        const last = recs[recs.length - 1];
        return last && last.value !== null && !['', '0', 'false'].includes(last.value) ? last : null;
      },
      before,
      RECOMPUTE_TIMEOUT_MS,
    );
    if (!done) {
      result.fps_note = 'not measured: the recomputed map never completed';
      return result;
    }
    const end = Math.max(done.t, trigger + 1000);
    await sleep(Math.max(0, end - (await page.evaluate(() => performance.now()))) + 50);
    const frames = await page.evaluate(() => window.__bench.frames);
    result.recompute_ms = done.t - trigger;
    result.during = fpsOf(frames, trigger, end);
    return result;
  } finally {
    await ctx.close();
    rmSync(profile, { recursive: true, force: true });
  }
}

/** The coupled maps timed like the long chains: [links, query]. */
const COUPLED = !inGroup('coupled')
  ? []
  : quick
  ? [[2, 'n=2&hydro=coupled&gap=0.1&bmin=0.1']]
  : [
      [2, 'n=2&hydro=coupled&gap=0.1&bmin=0.1'],
      [3, 'n=3&hydro=coupled&gap=0.1&bmin=0.1&kmax=3'],
    ];

/** Viewport of the coupled runs: a map of at least 256 x 256 cells (278 x 267 in Chromium 156.0.8078.159; at 400 wide it was 258 x 248, short of the target's 256 rows). */
const COUPLED_VIEWPORT = { width: 420, height: 900 };

async function longRun(base, links, query = `n=${links}`, viewport = { width: 1280, height: 900 }) {
  const profile = mkdtempSync(join(tmpdir(), 'linkfish-bench-chromium-'));
  const ctx = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: CHROMIUM_ARGS,
    viewport,
  });
  const result = { links, query, viewport };
  try {
    await ctx.addInitScript(instrument);
    const page = ctx.pages()[0] ?? (await ctx.newPage());
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(`${base}?${query}`, { waitUntil: 'commit' });
    const probe = () => {
      const plot = document.getElementById('map-plot');
      const bar = document.querySelector('progress.map-progress');
      return {
        t: performance.now(),
        ready: document.body?.dataset.mapReady ?? null,
        grid: plot?.dataset.mapGrid ?? null,
        progress: bar ? !bar.hidden : null,
      };
    };
    const t0 = Date.now();
    let first = null;
    let progressAt = null;
    let finest = null;
    const cells = (g) => (g ? g.split('x').map(Number).reduce((a, b) => a * b, 1) : 0);
    while (Date.now() - t0 < (first ? first.t + LONG_WATCH_MS : LONG_TIMEOUT_MS)) {
      const p = await page.evaluate(probe);
      if (p.progress && progressAt == null) progressAt = p.t;
      if (p.ready === '1' && !first) first = p;
      if (first && p.grid && cells(p.grid) > cells(finest?.grid)) finest = p;
      if (first && p.progress === false && p.t - first.t > 1000) {
        // Refinement over (no progress bar) for a second: the finest grid is on screen.
        const again = await page.evaluate(probe);
        if (!again.progress && again.grid === (finest?.grid ?? first.grid)) break;
      }
      await sleep(100);
    }
    result.first_map_ms = first ? first.t : null;
    result.first_grid = first?.grid ?? null;
    result.progress_shown_ms = progressAt;
    result.progress_supported = (await page.evaluate(probe)).progress !== null;
    result.finest_grid = finest?.grid ?? first?.grid ?? null;
    result.finest_ms = finest?.t ?? first?.t ?? null;
    result.page_errors = errors;
  } finally {
    await ctx.close();
    rmSync(profile, { recursive: true, force: true });
  }
  return result;
}

const median = (v) => {
  const s = [...v].sort((a, b) => a - b);
  const n = s.length;
  return n === 0 ? null : n % 2 ? s[(n - 1) / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
};

const server = await startServer({ port: 0, ...(opt('--root') ? { root: opt('--root') } : {}) });
const result = { chromium: null, url: server.url, runs: [] };
try {
  const probe = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS });
  result.chromium = probe.version();
  await probe.close();
  for (let i = 0; i < (inGroup('first') ? reps : 0); i++) {
    const r = await oneRun(server.url, true);
    result.runs.push(r);
    log(`run ${i + 1}/${reps}: page ready ${r.page_ready_ms?.toFixed(0) ?? '-'} ms, first map ` +
      `${r.first_map_ms != null ? r.first_map_ms.toFixed(0) + ' ms' : r.first_map_note}` +
      (r.during ? `, ${r.during.fps.toFixed(1)} fps while recomputing (${r.recompute_request})` : '') +
      (r.fps_note ? `, ${r.fps_note}` : ''));
    if (r.first_map_ms == null) break; // nothing to repeat
  }
  result.long = [];
  for (const links of LONG_CHAINS) {
    const r = await longRun(server.url, links);
    result.long.push(r);
    log(`N = ${links}: first complete map ${r.first_map_ms != null ? `${r.first_map_ms.toFixed(0)} ms, ${r.first_grid}` : 'not seen'}` +
      `, progress bar from ${r.progress_shown_ms != null ? `${r.progress_shown_ms.toFixed(0)} ms` : 'never'}` +
      `, finest ${r.finest_grid ?? '-'} at ${r.finest_ms != null ? `${r.finest_ms.toFixed(0)} ms` : '-'}`);
  }
  result.coupled = [];
  for (const [links, query] of COUPLED) {
    const r = await longRun(server.url, links, query, COUPLED_VIEWPORT);
    result.coupled.push(r);
    log(`coupled N = ${links} (?${query}): first complete map ${r.first_map_ms != null ? `${r.first_map_ms.toFixed(0)} ms, ${r.first_grid}` : 'not seen'}` +
      `, finest ${r.finest_grid ?? '-'} at ${r.finest_ms != null ? `${r.finest_ms.toFixed(0)} ms` : '-'}`);
  }
} catch (err) {
  result.error = String(err && err.message ? err.message : err);
  log(`error: ${result.error}`);
} finally {
  await server.close();
}
const runs = result.runs;
const firstMaps = runs.map((r) => r.first_map_ms).filter((v) => v != null);
const fps = runs.map((r) => r.during?.fps).filter((v) => v != null);
result.summary = {
  first_map_ms: median(firstMaps),
  first_map_reps: firstMaps.length,
  // Each repetition is a fresh profile, so a fresh renderer that compiles the wasm anew: the
  // spread between them is that of fresh processes (bench/README.md).
  first_map_range_ms: firstMaps.length ? [Math.min(...firstMaps), Math.max(...firstMaps)] : null,
  first_map_note: firstMaps.length ? null : runs[0]?.first_map_note ?? `not measured: ${result.error ?? 'no run'}`,
  page_ready_ms: median(runs.map((r) => r.page_ready_ms).filter((v) => v != null)),
  fps_during_recompute: median(fps),
  fps_reps: fps.length,
  fps_range: fps.length ? [Math.min(...fps), Math.max(...fps)] : null,
  fps_idle: median(runs.map((r) => r.idle?.fps).filter((v) => v != null)),
  longest_gap_ms: median(runs.map((r) => r.during?.longest_gap_ms).filter((v) => v != null)),
  recompute_ms: median(runs.map((r) => r.recompute_ms).filter((v) => v != null)),
  fps_note: fps.length
    ? null
    : runs.find((r) => r.fps_note)?.fps_note ?? (firstMaps.length ? 'not measured' : 'not measured: page lacks map'),
};
const phaseNames = [...new Set(runs.flatMap((r) => Object.keys(r.phases ?? {})))];
result.summary.phases_ms = Object.fromEntries(
  phaseNames
    .map((name) => [name, median(runs.map((r) => r.phases?.[name]).filter((v) => v != null))])
    .sort((a, b) => a[1] - b[1]),
);
const s = result.summary;
log(`start-up (median ms from navigation): ${Object.entries(s.phases_ms).map(([k, v]) => `${k} ${v.toFixed(0)}`).join(', ')}`);
log(s.first_map_ms != null ? `first map: ${s.first_map_ms.toFixed(0)} ms (median of ${s.first_map_reps})` : s.first_map_note);
log(s.fps_during_recompute != null ? `fps while recomputing: ${s.fps_during_recompute.toFixed(1)}` : s.fps_note);
const text = JSON.stringify(result, null, 2) + '\n';
if (out) writeFileSync(out, text);
else process.stdout.write(text);
