// The explorer page (index.html and www/) and its single-file build (dist/linkfish.html) in
// headless Chromium. The served page comes from scripts/serve.mjs, the server `npm start`
// uses. Every page load fails the test on any console error, page error, failed request, HTTP
// error status, or request to a host other than the test server (the single file: to
// anything but file:, blob: and data: URLs).
//
// Needs www/pkg from `bash scripts/wasm-build.sh` (npm test does it); before() runs scripts/bundle.mjs to copy uPlot into
// www/vendor and write dist/. Screenshots go to target/screenshots/ (full.png, embed.png,
// narrow.png, page.png); `npm run screenshot` also copies full.png to docs/screenshot.png for the
// README (LINKFISH_SCREENSHOT names the file), which a test run never touches.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { openPage, screenshotDir, useBrowser, withPage } from './helpers.mjs';
import { repoRoot } from '../../scripts/serve.mjs';

const singleFile = join(repoRoot, 'dist', 'linkfish.html');

const suite = useBrowser();
const { sameOrigin, fromDisk } = suite;

/** The explorer in a fresh context that records every problem (helpers.mjs). */
const open = ({ allowed, viewport = { width: 1280, height: 900 }, colorScheme = 'light' }) =>
  openPage(suite.browser, { allowed, viewport, colorScheme });

/** `fn({ page, problems })` on the explorer in a fresh context, then no problem (helpers.mjs withPage). */
const inPage = (opts, fn) => withPage(suite.browser, { viewport: { width: 1280, height: 900 }, ...opts }, fn);

const served = (query = '') => new URL(`index.html${query}`, suite.server.url).href;

async function waitFor(page, fn, what, timeout = 30_000, arg = undefined) {
  try {
    await page.waitForFunction(fn, arg, { timeout });
  } catch (err) {
    const shot = join(screenshotDir, 'failure.png');
    await page.screenshot({ path: shot, fullPage: true }).catch(() => {});
    const status = await page.evaluate(() => ({
      ready: document.body.dataset.ready,
      map: document.getElementById('map-status')?.textContent,
      error: document.getElementById('load-error')?.textContent,
    })).catch(() => ({}));
    throw new Error(`${what} did not happen (${err.message.split('\n')[0]}); page: ${JSON.stringify(status)}; screenshot ${shot}`);
  }
}

const mapReady = (page) => waitFor(page, () => document.body.dataset.mapReady === '1' || document.body.dataset.ready === 'error', 'the first full map');
const simReady = (page) => waitFor(page, () => document.body.dataset.simReady === '1', 'the first simulation');

async function expectReady(page, problems) {
  await mapReady(page);
  assert.equal(await page.getAttribute('body', 'data-ready'), '1', `the page failed: ${await page.locator('#load-error').textContent()}`);
  assert.deepEqual(problems, [], `the page had problems:\n  ${problems.join('\n  ')}`);
}

/** RGBA of the map canvas's pixel at (b, k), read through the page's own transform. */
function mapPixel(page, b, k) {
  return page.evaluate(([b, k]) => {
    const canvas = window.linkfishDebug.mapCanvas();
    const p = window.linkfishDebug.mapPixel(b, k);
    const d = canvas.getContext('2d').getImageData(p.canvasX, p.canvasY, 1, 1).data;
    return { rgb: [d[0], d[1], d[2]], palette: window.linkfishDebug.palette, ...p };
  }, [b, k]);
}

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** Checks the map's colours at the paper's points for N = 2, b = 0.2. */
async function checkMapColours(page) {
  const stable = await mapPixel(page, 0.2, 0.35);
  assert.ok(distance(stable.rgb, stable.palette[0]) < 10, `(0.2, 0.35) should be the stable colour ${stable.palette[0]}, got ${stable.rgb}`);
  const divergence = await mapPixel(page, 0.2, 0.6);
  const flutter = await mapPixel(page, 0.2, 0.1);
  for (const [name, p] of [['divergence (0.2, 0.6)', divergence], ['flutter (0.2, 0.1)', flutter]]) {
    assert.ok(distance(p.rgb, p.palette[0]) > 60, `${name} should not be the stable colour, got ${p.rgb}`);
  }
  // Orange family (r > g > b) for divergence, reddish purple (r > b > g) for flutter.
  const [r1, g1, b1] = divergence.rgb;
  assert.ok(r1 > g1 && g1 > b1, `(0.2, 0.6) should be in the divergence (orange) hue, got ${divergence.rgb}`);
  const [r2, g2, b2] = flutter.rgb;
  assert.ok(r2 > b2 && b2 > g2, `(0.2, 0.1) should be in the flutter (purple) hue, got ${flutter.rgb}`);
}

const verdictOf = (page) => page.getAttribute('#verdict', 'data-verdict');
const stateOf = (page) => page.evaluate(() => window.linkfishDebug.state());

test('loads with no console error and no foreign request; the N = 2 map shows the stable window; its three run views show one run', () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    // The operations the page sends its workers.
    await page.addInitScript(() => {
      window.__ops = [];
      const post = Worker.prototype.postMessage;
      Worker.prototype.postMessage = function (msg, ...rest) {
        if (msg?.op) window.__ops.push(msg.op);
        return post.call(this, msg, ...rest);
      };
    });
    const wasmTypes = [];
    page.on('response', (res) => {
      if (res.url().endsWith('.wasm')) wasmTypes.push(res.headers()['content-type']);
    });
    const response = await page.goto(served('?n=2&b=1.2&k=1.5'));
    assert.equal(response?.status(), 200);
    const csp = response.headers()['content-security-policy'] ?? '';
    assert.match(csp, /script-src 'self' 'wasm-unsafe-eval'/, 'serve.mjs sends the CSP header');
    await expectReady(page, problems);
    assert.deepEqual(wasmTypes, ['application/wasm']);
    assert.equal(await verdictOf(page), 'stable', 'b = 1.2, k = 1.5 is stable (b > 1)');
    await checkMapColours(page);
    const dataset = await page.evaluate(() => ({ ...window.linkfishDebug.mapCanvas().dataset }));
    assert.equal(Number(dataset.bMin), 0.01);
    assert.equal(Number(dataset.kMax), 2);
    assert.ok(Number(dataset.plotWidth) > 100, 'the map canvas exposes its plot area');
    const status = await page.locator('#map-status').textContent();
    assert.match(status, /^Map: \d+ × \d+ cells for N = 2/);
    await simReady(page);
    // One simulation and one sweep for the animation, the energy plot and the snapshots, the
    // verdict line and the eigenvalue view.
    const ops = await page.evaluate(() => window.__ops);
    assert.deepEqual([ops.filter((op) => op === 'simulate').length, ops.filter((op) => op === 'sweep').length], [1, 1], `worker operations: ${ops.join(', ')}`);
    const [energyNote, snapTimes] = await page.evaluate(() => [document.getElementById('energy-note').textContent, [...document.querySelectorAll('.snap-time')].map((input) => input.placeholder)]);
    assert.match(energyNote, /^Kinetic energy varies by/, 'the energy plot has the run');
    assert.equal(snapTimes.at(-1), '50', 'the snapshots have the run (its last at t_end)');
    assert.deepEqual(await page.evaluate(() => window.__trap), []);
  }));

test('the stable region of b > 1 is drawn from b = 1, not from its first boundary column', () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    await page.goto(served('?n=2&b=1.2&k=1.5'));
    await expectReady(page, problems);
    // The ends in b are located (by the core's edgeInB) after each set of boundary columns.
    const handle = await page.waitForFunction(
      () => window.linkfishDebug.mapEdges().find((t) => t.firstB > 1 && t.capStart !== null) ?? false,
      null,
      { timeout: 60_000 },
    );
    const track = await handle.jsonValue();
    assert.ok(track.capStart < track.firstB, `the edge should extend beyond the region's first column: ${JSON.stringify(track)}`);
    assert.ok(Math.abs(track.capStart - 1) < 1e-6, `the edge should start at b = 1: ${JSON.stringify(track)}`);
  }));

test("a long chain's first complete map: 128 x 128 cells unless its preview projected the rest past the budget, equal to the core's map of that grid", () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    await page.goto(served('?n=8'));
    await expectReady(page, problems);
    // Read at once: the first map, and the grid, projection and plot size it was chosen from.
    const seen = await page.evaluate(() => {
      const plot = document.getElementById('map-plot');
      const canvas = window.linkfishDebug.mapCanvas().dataset;
      return { level: window.linkfishDebug.mapLevel(), grid: plot.dataset.mapGrid, projected: Number(plot.dataset.mapProjected), plotWidth: Number(canvas.plotWidth), plotHeight: Number(canvas.plotHeight) };
    });
    const rules = await page.evaluate(async () => {
      const m = await import('./www/mapview.js');
      const clamp = (v) => Math.max(32, Math.min(512, Math.round(v)));
      const canvas = window.linkfishDebug.mapCanvas().dataset;
      return {
        budget: m.FIRST_MAP_BUDGET_MS,
        cells: m.FIRST_MAP_CELLS,
        plan: m.firstLevels({ nb: clamp(Number(canvas.plotWidth)), nk: clamp(Number(canvas.plotHeight)) }),
        narrow: m.firstLevels({ nb: 100, nk: 90 }),
        wide: m.firstLevels({ nb: 278, nk: 267 }),
        onTime: m.projectedEnd({ elapsed: 2000, left: 86, msPerColumn: 100, workers: 2 }),
        later: m.msPerColumnOf([{ ms: 900, columns: 3 }, { ms: 500, columns: 4 }, { ms: 200, columns: 2 }, { ms: 330, columns: 3 }]),
        cheap: m.refinedGrid({ want: { nb: 278, nk: 267 }, current: { nb: 129, nk: 128 }, rows: 128, msPerColumn: 10, workers: 2, budget: 30000 }),
        dear: m.refinedGrid({ want: { nb: 278, nk: 267 }, current: { nb: 129, nk: 128 }, rows: 128, msPerColumn: 400, workers: 2, budget: 30000 }),
        priced: m.refinedGrid({ want: { nb: 512, nk: 464 }, current: { nb: 129, nk: 128 }, rows: 128, msPerColumn: 150, workers: 2, budget: 30000 }),
      };
    });
    // The sizing rules.
    assert.deepEqual(rules.wide, { rows: 128, coarse: 43, columns: 129 });
    assert.deepEqual(rules.narrow, { rows: 90, coarse: 34, columns: 102 }, 'a plot of fewer cells: its rows, and its columns rounded up to the nesting');
    assert.equal(rules.onTime, 2000 + 4300);
    assert.equal(rules.later, 530 / 5, 'the later half of the tasks');
    assert.deepEqual(rules.cheap, { nb: 278, nk: 267 }, 'affordable: the plot itself');
    assert.equal(rules.dear, null, 'nothing finer fits the budget');
    const { nb, nk } = rules.priced;
    assert.ok((nb * 150 * (nk / 128)) / 2 <= 30000 && nb >= 129 && nk >= 128 && nb * nk >= 1.5 * 129 * 128, JSON.stringify(rules.priced));
    assert.ok(((nb + 10) * 150 * ((nk + 10) / 128)) / 2 > 30000, `the largest that fits: ${JSON.stringify(rules.priced)}`);
    // The page followed them: the first complete map is the plan's (at least 128 x 128 on this
    // plot) unless the projection from its preview ran past the budget.
    assert.ok(rules.plan.columns >= rules.cells && rules.plan.rows >= rules.cells, JSON.stringify(rules.plan));
    assert.ok(Number.isFinite(seen.projected), 'the projection is recorded');
    const columns = seen.projected <= rules.budget ? rules.plan.columns : rules.plan.coarse;
    assert.equal(seen.grid, `${columns}x${rules.plan.rows}`, `projected ${seen.projected} ms against ${rules.budget} ms`);
    const { level } = seen;
    assert.equal(`${level.nb}x${level.nk}`, seen.grid);
    // Every cell as the core computes that grid in one call (the preview's columns reused at
    // their places among the others).
    const direct = await page.evaluate(async (l) => {
      const core = await import('./www/pkg/linkfish.js');
      await core.default();
      const r = core.stabilityMap({ links: 8, b: [l.b[0], l.b[l.nb - 1], l.nb], k: [l.k[0], l.k[l.nk - 1], l.nk] });
      return { b: Array.from(r.b), verdict: Array.from(r.verdict) };
    }, level);
    direct.b.forEach((b, i) => assert.ok(Math.abs(b - level.b[i]) <= 1e-12, `column ${i}: b = ${level.b[i]}, the core's ${b}`));
    const differ = direct.verdict.flatMap((v, i) => (v === level.verdict[i] ? [] : [i]));
    assert.deepEqual(differ, [], 'cells whose verdict differs from the core map of the same grid');
    assert.ok(new Set(level.verdict).size >= 2, 'the map shows more than one verdict');
  }));

test("a long chain's map on a plot grown by more than 1.25 times is refined from the finest map done, not computed again from its first", () =>
  inPage({ allowed: sameOrigin, viewport: { width: 420, height: 900 } }, async ({ page, problems }) => {
    await page.goto(served('?n=8'));
    await expectReady(page, problems);
    const settled = () =>
      waitFor(page, () => {
        const want = window.linkfishDebug.mapWant();
        return document.getElementById('map-plot').dataset.mapGrid === `${want.nb}x${want.nk}`;
      }, 'the map refined to the plot', 60_000);
    await settled();
    const before = await page.evaluate(() => ({ want: window.linkfishDebug.mapWant(), grid: document.getElementById('map-plot').dataset.mapGrid }));
    // Every grid and status the map goes through from the resize on.
    await page.evaluate(() => {
      const plot = document.getElementById('map-plot');
      window.__mapSeen = [];
      new MutationObserver(() => window.__mapSeen.push(`${plot.dataset.mapStatus} ${plot.dataset.mapGrid}`)).observe(plot, { attributes: true, attributeFilter: ['data-map-grid', 'data-map-status'] });
    });
    await page.setViewportSize({ width: 1280, height: 900 });
    await waitFor(page, (w) => window.linkfishDebug.mapWant().nb > 1.25 * w.nb, 'the plot grew', 30_000, before.want);
    await settled();
    const after = await page.evaluate(() => ({ want: window.linkfishDebug.mapWant(), seen: window.__mapSeen, level: window.linkfishDebug.mapLevel() }));
    assert.ok(after.seen.length > 0, 'a finer map was shown');
    // Never back to computing, nor to the first map's grid: only finer complete maps.
    for (const s of after.seen) assert.match(s, /^ready \d+x\d+$/, JSON.stringify(after.seen));
    const cells = (g) => g.split(' ')[1].split('x').map(Number);
    for (const s of after.seen) {
      const [nb, nk] = cells(s);
      const [nb0, nk0] = before.grid.split('x').map(Number);
      assert.ok(nb >= nb0 && nk >= nk0 && nb * nk > nb0 * nk0, `${s} after ${before.grid}: ${JSON.stringify(after.seen)}`);
    }
    // The refined map is the core's map of its grid.
    const { level } = after;
    assert.equal(`${level.nb}x${level.nk}`, `${after.want.nb}x${after.want.nk}`);
    const direct = await page.evaluate(async (l) => {
      const core = await import('./www/pkg/linkfish.js');
      await core.default();
      return Array.from(core.stabilityMap({ links: 8, b: [l.b[0], l.b[l.nb - 1], l.nb], k: [l.k[0], l.k[l.nk - 1], l.nk] }).verdict);
    }, level);
    const differ = direct.flatMap((v, i) => (v === level.verdict[i] ? [] : [i]));
    assert.deepEqual(differ, [], 'cells whose verdict differs from the core map of the same grid');
  }));

test('clicking the map moves the current point, the verdict and the URL; a reload restores them', () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    await page.goto(served('?n=2&b=1.2&k=1.5'));
    await expectReady(page, problems);
    const at = await page.evaluate(() => window.linkfishDebug.mapPixel(0.2, 0.1));
    await page.mouse.click(at.clientX, at.clientY);
    await waitFor(page, () => document.getElementById('verdict').dataset.verdict === 'flutter', 'the flutter verdict after the click');
    const s = await stateOf(page);
    assert.ok(Math.abs(s.b - 0.2) < 0.005, `b should be near 0.2, got ${s.b}`);
    assert.ok(Math.abs(s.k[0] - 0.1) < 0.005, `k should be near 0.1, got ${s.k}`);
    assert.equal(Number(await page.inputValue('#in-b')), s.b);
    assert.equal(Number(await page.inputValue('#in-k')), s.k[0]);
    assert.match(await page.locator('#verdict').textContent(), /^flutter, growth rate \d/);
    const url = new URL(page.url());
    assert.equal(Number(url.searchParams.get('b')), s.b);
    assert.equal(Number(url.searchParams.get('k')), s.k[0]);

    await page.reload();
    await expectReady(page, problems);
    assert.deepEqual(await stateOf(page), s, 'the reloaded URL restores the state');
    assert.equal(await verdictOf(page), 'flutter');
    assert.equal(Number(await page.inputValue('#in-b')), s.b);

    // Keyboard: the map moves the point by 1% of the range per arrow key.
    await page.focus('#map-plot');
    await page.keyboard.press('ArrowUp');
    await waitFor(page, () => window.linkfishDebug.state().k[0] > 0.11, 'k to grow after ArrowUp');
    const up = await stateOf(page);
    assert.ok(Math.abs(up.k[0] - (s.k[0] + 0.02)) < 1e-3, `ArrowUp adds 1% of the k range, got ${up.k[0]}`);
  }));

test('play advances the animation and the body moves; pause stops it', () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    await page.goto(served());
    await expectReady(page, problems);
    await simReady(page);
    const pixels = () => page.evaluate(() => document.getElementById('anim-canvas').toDataURL());
    const start = await page.evaluate(() => window.linkfishDebug.animation());
    assert.equal(start.time, 0);
    assert.equal(start.playing, false);
    const before = await pixels();
    await page.click('#play');
    await waitFor(page, () => window.linkfishDebug.animation().time > 0.5, 'the animation to advance', 10_000);
    await page.click('#play');
    const paused = await page.evaluate(() => window.linkfishDebug.animation());
    assert.equal(paused.playing, false);
    assert.ok(paused.centre[0] > start.centre[0] + 0.3, `the body should have swum forward: ${start.centre} -> ${paused.centre}`);
    const afterPlay = await pixels();
    assert.notEqual(afterPlay, before, 'the animation canvas should change while playing');
    await page.waitForTimeout(400);
    const later = await page.evaluate(() => window.linkfishDebug.animation());
    assert.equal(later.time, paused.time, 'pause stops the clock');
    assert.equal(await pixels(), afterPlay, 'pause stops the drawing');
    assert.equal(await page.getAttribute('#anim-canvas', 'data-t'), String(paused.sampleTime), 'the frame drawn is a sample');
    await page.click('#step');
    assert.equal((await page.evaluate(() => window.linkfishDebug.animation())).index, paused.index + 1, 'step advances one sample');
    await page.click('#reset');
    assert.equal((await page.evaluate(() => window.linkfishDebug.animation())).time, 0);
  }));

test("a recomputed map comes from the workers: the page keeps answering requestAnimationFrame until it is drawn", () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    await page.goto(served());
    await expectReady(page, problems);
    // Frames of the page's own loop, from just before the request to the recomputed map.
    const frames = await page.evaluate(
      () =>
        new Promise((resolve) => {
          const seen = [];
          let requested = 0;
          const tick = (ts) => {
            seen.push(ts);
            if (!requested) {
              // Ask as a user would, by the map's range (a recompute, not the first map).
              requested = performance.now();
              const input = document.getElementById('in-bmin');
              input.value = '0.02';
              input.dispatchEvent(new Event('input', { bubbles: true }));
              input.dispatchEvent(new Event('change', { bubbles: true }));
            }
            if (document.body.dataset.mapReady === '1') resolve({ requested, frames: seen.filter((t) => t > requested).length, ready: performance.now() });
            else requestAnimationFrame(tick);
          };
          requestAnimationFrame(tick);
        }),
    );
    assert.ok(frames.frames >= 2, `frames while the map was recomputed (${(frames.ready - frames.requested).toFixed(0)} ms): ${frames.frames}`);
    assert.equal((await stateOf(page)).bRange[0], 0.02);
    await checkMapColours(page);
  }));

test("each preset gives the paper's verdict", () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    await page.goto(served('?n=5&b=0.7&k=2'));
    await expectReady(page, problems);
    // The presets and the verdicts the paper states for them, as the core holds them.
    const presets = await page.evaluate(() => window.linkfishDebug.presets());
    assert.equal(presets.length, 9);
    for (const preset of presets) {
      await page.click(`[data-preset="${preset.id}"]`);
      const want = new URLSearchParams(preset.query);
      await waitFor(
        page,
        (q) => {
          const s = window.linkfishDebug.state();
          const w = new URLSearchParams(q);
          return s.links === Number(w.get('n')) && s.k[0] === Number(w.get('k')) && s.tEnd === Number(w.get('t'));
        },
        `preset ${preset.id} to apply`,
        10_000,
        preset.query,
      );
      const s = await stateOf(page);
      assert.equal(s.links, Number(want.get('n')), preset.id);
      assert.equal(s.k[0], Number(want.get('k')), preset.id);
      assert.equal(s.tEnd, Number(want.get('t')), preset.id);
      assert.deepEqual(s.theta0, want.get('theta0').split(',').map(Number), preset.id);
      assert.equal(await verdictOf(page), preset.expect, `${preset.figure} ${preset.label}`);
    }
    // The last preset (Fig. 6) draws its three runs together, as the paper's Fig. 6a does.
    // Wait for Fig. 6's own legend: an earlier preset's three runs may still be on screen while
    // these are computed (a busy machine).
    await waitFor(page, () => document.getElementById('energy-legend').children.length === 3 && document.getElementById('energy-legend').textContent.includes('k = 1.2 (divergence)'), 'the three runs of Fig. 6a');
    const legend = await page.locator('#energy-legend').textContent();
    for (const k of ['0.4 (flutter)', '0.8 (stable)', '1.2 (divergence)']) assert.ok(legend.includes(`k = ${k}`), legend);
    await mapReady(page);
  }));

test('per-joint stiffness, sharing and exports', () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    await page.goto(served('?n=3&b=0.2&k=0.8&theta0=0.01,-0.02&t=20&kmax=3'));
    await expectReady(page, problems);
    await simReady(page);
    assert.equal(await verdictOf(page), 'stable');
    // The joint table: a different stiffness at joint 2.
    await page.click('#joints summary');
    await page.fill('#in-kj-1', '0.3');
    await page.press('#in-kj-1', 'Enter');
    await waitFor(page, () => window.linkfishDebug.state().k[1] === 0.3, 'the per-joint k to apply');
    assert.deepEqual((await stateOf(page)).k, [0.8, 0.3]);
    assert.equal(new URL(page.url()).searchParams.get('k'), '0.8,0.3');
    assert.equal(await page.inputValue('#in-k'), '0.8, 0.3');
    assert.notEqual(await verdictOf(page), null);

    await page.click('#copy-link');
    const link = await page.inputValue('#share-text');
    assert.ok(link.includes('n=3') && link.includes('k=0.8,0.3') && !link.includes('embed'), link);
    await page.click('#copy-embed');
    const snippet = await page.inputValue('#share-text');
    assert.match(snippet, /^<iframe src="[^"]*embed[^"]*" title="[^"]+" width="\d+" height="\d+"/);

    const save = async (selector) => {
      const [download] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
      const { readFileSync } = await import('node:fs');
      return { name: download.suggestedFilename(), bytes: readFileSync(await download.path()) };
    };
    const json = await save('#export-json');
    const data = JSON.parse(json.bytes.toString('utf8'));
    assert.equal(data.state.links, 3);
    assert.deepEqual(data.state.k, [0.8, 0.3]);
    assert.match(data.query, /^n=3&b=0\.2&k=0\.8,0\.3/);
    const mapCsv = await save('#export-map-csv');
    const mapLines = mapCsv.bytes.toString('utf8').trim().split('\n');
    assert.equal(mapLines[0], 'b,k,verdict,growth_rate');
    assert.ok(mapLines.length > 32 * 32, `${mapLines.length} map rows`);
    assert.match(mapLines[1], /^[\d.e-]+,[\d.e-]+,(stable|divergence|flutter),[\d.e-]+$/);
    await simReady(page);
    const runCsv = await save('#export-run-csv');
    const runLines = runCsv.bytes.toString('utf8').trim().split('\n');
    assert.equal(runLines[0], 't,kinetic_energy,energy,theta_1,theta_2');
    assert.ok(runLines.length > 100);
    for (const view of ['map', 'eigen', 'animation', 'energy', 'snapshots']) {
      const png = await save(`[data-png="${view}"]`);
      assert.equal(png.name, `linkfish-${view}-n3.png`);
      assert.deepEqual([...png.bytes.subarray(0, 4)], [0x89, 0x50, 0x4e, 0x47], `${view} PNG signature`);
    }
  }));

test('embed mode shows the chosen views only', () =>
  inPage({ allowed: sameOrigin, viewport: { width: 820, height: 900 } }, async ({ page, problems }) => {
    await page.goto(served('?embed&views=map,energy&n=3&k=0.8&theta0=0.01,-0.02&t=100&kmax=3'));
    await expectReady(page, problems);
    await simReady(page);
    assert.equal(await page.evaluate(() => document.body.classList.contains('embed')), true);
    for (const [selector, visible] of [
      ['.site-head', false], ['#controls', false], ['.site-foot', false],
      ['[data-view="map"]', true], ['[data-view="energy"]', true],
      ['[data-view="eigen"]', false], ['[data-view="animation"]', false], ['[data-view="snapshots"]', false],
      ['#open-full', true], ['#verdict', true],
    ]) {
      assert.equal(await page.locator(selector).isVisible(), visible, `${selector} visible: ${visible}`);
    }
    assert.equal(await verdictOf(page), 'stable');
    // The (hidden) view checkboxes show the link's views from the start.
    const checked = await page.locator('input[name="view"]').evaluateAll((boxes) => boxes.filter((b) => b.checked).map((b) => b.value));
    assert.deepEqual(checked, ['map', 'energy']);
    const full = new URL(await page.getAttribute('#open-full', 'href'));
    assert.equal(full.searchParams.has('embed'), false, 'the link out leaves embed mode');
    await page.screenshot({ path: join(screenshotDir, 'embed.png'), fullPage: true });
  }));

test('the long-chains view (views=limit, embedded): N overlaid, the continuum and the limit; a click sets b and k', () =>
  inPage({ allowed: sameOrigin, viewport: { width: 900, height: 900 } }, async ({ page, problems }) => {
    await page.goto(served('?embed&views=limit&n=4&b=0.3&k=1.2&bmin=0.05&bmax=0.9'));
    await waitFor(page, () => document.body.dataset.limitReady === '1' || document.body.dataset.ready === 'error', 'the long-chains view', 240_000);
    assert.equal(await page.getAttribute('body', 'data-ready'), '1');
    for (const [selector, visible] of [['[data-view="limit"]', true], ['[data-view="map"]', false], ['#controls', false]]) {
      assert.equal(await page.locator(selector).isVisible(), visible, `${selector} visible: ${visible}`);
    }
    const info = await page.evaluate(() => window.linkfishDebug.limit());
    assert.deepEqual(info.ns, [2, 3, 4, 8, 16]);
    assert.ok(info.continuum, 'the continuum curve is drawn');
    // At b = 0.3: the window [0.699, 0.91] of the beam, and the ladder's extrapolation near it.
    assert.equal(info.continuumIntervals.length, 2);
    assert.ok(Math.abs(info.continuumIntervals[1] - 0.91) < 1e-9, `${info.continuumIntervals}`);
    assert.ok(Math.abs(info.kappaLimit[0] - info.continuumIntervals[0]) < 5e-3, `${info.kappaLimit} vs ${info.continuumIntervals}`);
    const legend = await page.locator('#limit-legend').textContent();
    assert.match(legend, /N = 4 \(current\)/);
    assert.match(legend, /continuum/);
    // The chains' colours: the core's, the i-th chain drawn taking the i-th, as in the figures.
    const colours = await page.evaluate(async () => {
      const core = await import(new URL('www/pkg/linkfish.js', document.baseURI).href);
      await core.default();
      const drawn = [...document.querySelectorAll('#limit-legend [data-n] .swatch')].map((el) => getComputedStyle(el).backgroundColor);
      return { drawn, palette: core.defaults().chainPalette.slice(0, drawn.length).map(([r, g, b]) => `rgb(${r}, ${g}, ${b})`) };
    });
    assert.deepEqual(colours.drawn, colours.palette);
    // A click at (b, kappa) = (0.5, 0.72) sets b and k = 0.72 k_ref(4) for the current N.
    const p = await page.evaluate(() => window.linkfishDebug.limitPixel(0.5, 0.72));
    await page.mouse.click(p.x, p.y);
    await waitFor(page, () => Math.abs(window.linkfishDebug.state().b - 0.5) < 0.01, 'b set by the click');
    const s = await stateOf(page);
    const kRef4 = 1 / (4 * Math.sin(Math.PI / 8) ** 2);
    assert.ok(Math.abs(s.k[0] / kRef4 - 0.72) < 0.01, `k = ${s.k} (kappa ${s.k[0] / kRef4})`);
    // The readout at the pointer names the k that the click set (both from the core's limitPick).
    const readout = await page.locator('#limit-hover').textContent();
    const shown = /\(k = ([0-9.e+-]+) for N = 4\)/.exec(readout);
    assert.ok(shown && Math.abs(Number(shown[1]) - s.k[0]) <= 1e-4 * s.k[0], `${readout} vs k = ${s.k}`);
    assert.equal(new URL(page.url()).searchParams.get('views'), 'limit');
  }));

test('dist/linkfish.html opened from disk computes and draws a map', async () => {
  assert.ok(existsSync(singleFile), 'scripts/bundle.mjs writes dist/linkfish.html');
  const { context, page, problems } = await open({ allowed: fromDisk });
  try {
    await page.goto(`${pathToFileURL(singleFile).href}?n=2&b=1.2&k=1.5`);
    await expectReady(page, problems);
    assert.equal(await page.evaluate(() => window.linkfishDebug.build), 'single-file');
    await checkMapColours(page);
    await simReady(page);
    const csp = await page.getAttribute('meta[http-equiv="Content-Security-Policy"]', 'content');
    assert.match(csp, /default-src 'none'/);
    assert.doesNotMatch(csp, /https?:|\*/, 'the single file allows no remote host');
    assert.deepEqual(problems, [], `problems:\n  ${problems.join('\n  ')}`);
  } finally {
    await context.close();
  }
});

const HOSTILE = [
  ['b', `b=${encodeURIComponent('<script>alert(1)</script>')}`, '<script>'],
  ['k', `k=${encodeURIComponent('<img src=x onerror=alert(1)>')}`, '<img'],
  ['n', 'n=1e308&t=NaN&speed=Infinity', 'must be an integer'],
  ['k', 'k=[[[[[[[[&theta0={{{{', "'[[[["],
  ['query', `theta0=${'A'.repeat(5000)}`, 'at most 4096 characters'],
  ['views', `views=${encodeURIComponent('<svg/onload=alert(1)>')}&embed=${encodeURIComponent('<b>x</b>')}`, '<svg'],
  ['query', `${encodeURIComponent('<img src=x onerror=alert(1)>')}=1`, 'is not one of'],
  ['kmax', 'b=1e-400&kmax=1e400&bmin=2&bmax=1', 'kmax'],
];

test('hostile URL values show an error, run no injected script and leave the page working', () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    for (const [field, query, shown] of HOSTILE) {
      // A navigation while the previous page still loads its workers aborts those requests
      // (net::ERR_ABORTED), which is the test's doing, not the page's.
      await page.waitForLoadState('networkidle');
      await page.goto(served(`?${query}`));
      await expectReady(page, problems);
      const banner = page.locator('#url-errors');
      assert.equal(await banner.isVisible(), true, `an error is shown for ${query.slice(0, 60)}`);
      const text = await banner.textContent();
      assert.ok(text.includes(field), `the error names ${field}: ${text}`);
      assert.ok(text.includes(shown), `the error quotes ${shown} as text: ${text}`);
      const dom = await page.evaluate(() => ({
        trap: window.__trap,
        imgs: document.querySelectorAll('img').length,
        svgs: document.querySelectorAll('main svg, #url-errors svg, #url-errors b').length,
        inlineScripts: document.querySelectorAll('script:not([src])').length,
        verdict: document.getElementById('verdict').dataset.verdict,
      }));
      assert.deepEqual(dom, { trap: [], imgs: 0, svgs: 0, inlineScripts: 0, verdict: 'stable' }, query.slice(0, 60));
    }
    // The page keeps working after the last one: the defaults are on screen and usable.
    assert.equal(await verdictOf(page), 'stable');

    // Typed values: bad ones show an error next to their control and change nothing.
    const before = await stateOf(page);
    const url = page.url();
    for (const [input, error, value] of [
      ['#in-b', '#err-b', '<img src=x onerror=alert(1)>'],
      ['#in-n', '#err-n', '1e999'],
      ['#in-k', '#err-k', 'NaN'],
      ['#in-theta0', '#err-theta0', '1,2,3'],
      ['#in-kmin', '#err-krange', '5'],
      ['.snap-time >> nth=1', '#err-snap', '51'],
    ]) {
      await page.fill(input, value);
      await page.press(input, 'Enter');
      assert.equal(await page.locator(error).isVisible(), true, `${error} shows the error for ${value}`);
      assert.equal(await page.getAttribute(input, 'aria-invalid'), 'true');
      assert.deepEqual(await stateOf(page), before, `a bad ${input} leaves the state alone`);
      assert.equal(page.url(), url);
    }
    assert.ok((await page.locator('#err-b').textContent()).includes('<img src=x'), 'the message quotes the value as text');
    assert.match(await page.locator('#err-snap').textContent(), /snapshot 2 = '51': must be a time from 0 to 50/, "the core's message");
    // One time input a snapshot, each named by the core's label of its time.
    const labels = await page.locator('.snap-time').evaluateAll((inputs) => inputs.map((el) => el.getAttribute('aria-label')));
    assert.deepEqual(labels, ['0', 'T/3', '2T/3', 'T'].map((t, j) => `snapshot ${j + 1} time (empty: ${t})`));
    await page.fill('#in-b', '0.3');
    await page.press('#in-b', 'Enter');
    await waitFor(page, () => window.linkfishDebug.state().b === 0.3, 'a good b to apply');
    assert.equal(await page.locator('#err-b').isVisible(), false, 'a good value clears the error');
    assert.equal(new URL(page.url()).searchParams.get('b'), '0.3');
    assert.deepEqual(await page.evaluate(() => window.__trap), []);
  }));

test('screenshots: the full page (wide, light), narrow and dark', async () => {
  for (const [name, viewport, colorScheme] of [
    ['full', { width: 1280, height: 900 }, 'light'],
    ['narrow', { width: 360, height: 800 }, 'dark'],
  ]) {
    const { context, page, problems } = await open({ allowed: sameOrigin, viewport, colorScheme });
    try {
      await page.goto(served('?n=2&b=0.2&k=0.6&theta0=0.001&t=50'));
      await expectReady(page, problems);
      await simReady(page);
      // Show a moment of the run, as a student would after pressing Play.
      await page.evaluate(() => {
        const scrub = document.getElementById('anim-scrub');
        scrub.value = String(Math.round(Number(scrub.max) * 0.62));
        scrub.dispatchEvent(new Event('input'));
      });
      const width = await page.evaluate(() => document.documentElement.scrollWidth);
      assert.ok(width <= viewport.width, `no horizontal scrolling at ${viewport.width} px (content is ${width} px wide)`);
      await page.screenshot({ path: join(screenshotDir, `${name}.png`), fullPage: true });
      assert.deepEqual(problems, [], `problems:\n  ${problems.join('\n  ')}`);
    } finally {
      await context.close();
    }
  }
  copyFileSync(join(screenshotDir, 'full.png'), join(screenshotDir, 'page.png'));
  // The README's picture is replaced only on purpose, by `npm run screenshot`.
  if (process.env.LINKFISH_SCREENSHOT) copyFileSync(join(screenshotDir, 'full.png'), join(repoRoot, process.env.LINKFISH_SCREENSHOT));
});

test('coupled hydrodynamics: the toggle recomputes the verdict and the map and the URL keeps it', () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    // k = 0.43 is inside the decoupled window of b = 0.2 ([0.257, 0.48]) and outside the
    // coupled one at gap 0.1 ([0.212, 0.379], docs/hydrodynamics.md); so is the map cell
    // (0.14, 0.43), read away from the ring of the current point.
    await page.goto(served('?n=2&b=0.2&k=0.43'));
    await expectReady(page, problems);
    assert.equal(await verdictOf(page), 'stable');
    const before = await mapPixel(page, 0.14, 0.43);
    assert.ok(distance(before.rgb, before.palette[0]) < 10, `decoupled (0.14, 0.43) should be stable, got ${before.rgb}`);

    await page.selectOption('#in-hydro', 'coupled');
    await waitFor(page, () => document.getElementById('verdict').dataset.verdict === 'divergence', 'the coupled verdict');
    const s = await stateOf(page);
    assert.equal(s.hydro, 'coupled');
    assert.equal(s.gap, 0.1, 'touching tips get a gap');
    assert.equal(s.bRange[0], 0.1);
    const url = new URL(page.url());
    assert.equal(url.searchParams.get('hydro'), 'coupled');
    assert.equal(Number(url.searchParams.get('gap')), 0.1);
    await waitFor(page, () => document.body.dataset.mapReady === '1', 'the coupled map', 180_000);
    // The eigenvalue view shades the coupled window of b = 0.2 (found with its sweep, from the
    // same model), not the decoupled one.
    await waitFor(page, () => {
      const bands = window.linkfishDebug.eigenBands();
      return bands.length === 1 && bands[0][0] < 0.23;
    }, 'the coupled stable interval in the eigenvalue view', 180_000);
    const [[lo, hi]] = await page.evaluate(() => window.linkfishDebug.eigenBands());
    assert.ok(Math.abs(lo - 0.212) < 0.002 && Math.abs(hi - 0.379) < 0.002, `coupled window at b = 0.2: [${lo}, ${hi}]`);
    const after = await mapPixel(page, 0.14, 0.43);
    assert.ok(distance(after.rgb, after.palette[0]) > 60, `coupled (0.14, 0.43) should be unstable, got ${after.rgb}`);
    const inside = await mapPixel(page, 0.2, 0.3);
    assert.ok(distance(inside.rgb, inside.palette[0]) < 10, `coupled (0.2, 0.3) should be stable, got ${inside.rgb}`);
    // The hover line describes the model the map shows: the coupled one (at the current point,
    // whose decoupled verdict is stable).
    const here = await mapPixel(page, 0.2, 0.43);
    await page.mouse.move(here.clientX, here.clientY);
    await waitFor(page, () => /^b = 0\.\d+, k = 0\.\d+: divergence, growth rate \d/.test(document.getElementById('map-hover').textContent), 'the coupled hover verdict at (0.2, 0.43)');

    // A gap the coupled model cannot resolve: an error next to the control, nothing applied.
    await page.fill('#in-gap', '0.001');
    await page.press('#in-gap', 'Enter');
    await waitFor(page, () => !document.getElementById('err-hydro').hidden || !document.getElementById('err-gap').hidden, 'the gap error');
    assert.equal((await stateOf(page)).gap, 0.1);
    assert.equal(await verdictOf(page), 'divergence');

    // Back to the paper's model: the same gap, decoupled, stable again.
    await page.selectOption('#in-hydro', 'decoupled');
    await waitFor(page, () => document.getElementById('verdict').dataset.verdict === 'stable', 'the decoupled verdict');
    assert.equal(new URL(page.url()).searchParams.get('hydro'), null);
    await waitFor(page, () => document.body.dataset.mapReady === '1', 'the decoupled map again', 180_000);
    const back = await mapPixel(page, 0.2, 0.43);
    await page.mouse.move(back.clientX + 1, back.clientY);
    await page.mouse.move(back.clientX, back.clientY);
    await waitFor(page, () => /^b = 0\.\d+, k = 0\.\d+: stable$/.test(document.getElementById('map-hover').textContent), 'the decoupled hover verdict at (0.2, 0.43)');
  }));

test('coupled hydrodynamics at a thick b: a gap above the floor but below minGap(b) gets the core message from the URL and from the toggle', () =>
  inPage({ allowed: sameOrigin }, async ({ page, problems }) => {
    // b = 1.5 has flat tips: the coupled model needs gap >= minGap(1.5), above the floor over
    // every b (limits().gapMinCoupled), so a gap between the two tells a b-dependent rule from
    // the floor.
    const gap = 0.01;
    await page.goto(served(`?n=2&b=1.5&bmax=1.5&hydro=coupled&gap=${gap}`));
    await expectReady(page, problems);
    const rule = await page.evaluate(async () => {
      const core = await import(new URL('www/pkg/linkfish.js', document.baseURI).href);
      await core.default();
      return { minGap: core.minGap(1.5), floor: core.limits().gapMinCoupled };
    });
    assert.ok(rule.floor < gap && gap < rule.minGap, `expected floor < ${gap} < minGap(1.5), got ${JSON.stringify(rule)}`);
    // The link: refused by the core, shown in the banner, the paper's model kept.
    const fromUrl = await page.locator('#url-error-list li').allTextContents();
    const urlMessage = fromUrl.find((t) => t.startsWith('hydro'));
    assert.ok(urlMessage, `the banner should list the refused coupled gap, got ${JSON.stringify(fromUrl)}`);
    const expected = `hydro = coupled needs gap in [${rule.minGap}, 10] at b = 1.5`;
    assert.ok(urlMessage.includes(expected), `banner: expected "${expected}", got "${urlMessage}"`);
    assert.equal((await stateOf(page)).hydro, 'decoupled');

    // The toggle at the same body and gap: the same message next to the control, nothing applied.
    await page.selectOption('#in-hydro', 'coupled');
    await waitFor(page, () => !document.getElementById('err-hydro').hidden, 'the coupled gap error');
    const controlMessage = (await page.locator('#err-hydro').textContent()).trim();
    assert.equal(`hydro: ${controlMessage}`, urlMessage.trim(), 'the control and the link give the same message');
    const s = await stateOf(page);
    assert.equal(s.hydro, 'decoupled');
    assert.equal(s.gap, gap);
  }));
