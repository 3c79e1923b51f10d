// Loads index.html in headless Chromium from a local static server (scripts/serve.mjs, the one
// `npm start` uses) and checks that the wasm core initialises and shows its results.
// Fails on any console error, page error, failed request, HTTP error status, or any request to
// a host other than the test server. Needs `wasm-pack build --release --target web
// --out-dir www/pkg --out-name linkfish` first (npm test does it).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { repoRoot, startServer } from '../../scripts/serve.mjs';

const CHROMIUM = process.env.CHROMIUM_PATH || '/usr/bin/chromium';
const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];
const screenshotDir = join(repoRoot, 'target', 'screenshots');

let server;
let browser;

before(async () => {
  for (const f of ['www/pkg/linkfish.js', 'www/pkg/linkfish_bg.wasm']) {
    assert.ok(
      existsSync(join(repoRoot, f)),
      `${f} is missing: run wasm-pack build --release --target web --out-dir www/pkg --out-name linkfish`,
    );
  }
  assert.ok(existsSync(CHROMIUM), `${CHROMIUM} is missing: run scripts/setup.sh --browser`);
  server = await startServer({ port: 0 });
  // launch() gives the browser a fresh temporary profile of its own and removes it on close.
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: CHROMIUM_ARGS,
    timeout: 60_000,
  });
});

after(async () => {
  await browser?.close();
  await server?.close();
});

test('index.html loads the wasm core and shows its results', async () => {
  const origin = new URL(server.url).origin;
  const problems = [];
  const problem = (text) => {
    if (!problems.includes(text)) problems.push(text);
  };
  const context = await browser.newContext({ viewport: { width: 1000, height: 800 } });
  try {
    // Nothing may leave the test server: record and abort any other request.
    await context.route(
      (url) => url.origin !== origin,
      (route) => {
        problem(`request to another host: ${route.request().url()}`);
        return route.abort();
      },
    );
    context.on('request', (req) => {
      if (new URL(req.url()).origin !== origin) problem(`request to another host: ${req.url()}`);
    });
    context.on('requestfailed', (req) => {
      problem(`request failed: ${req.url()} (${req.failure()?.errorText ?? 'unknown error'})`);
    });
    context.on('response', (res) => {
      if (res.status() >= 400) problem(`HTTP ${res.status()} for ${res.url()}`);
    });

    const page = await context.newPage();
    page.on('console', (msg) => {
      if (msg.type() === 'error') problem(`console error: ${msg.text()}`);
    });
    page.on('pageerror', (err) => problem(`page error: ${err.message}`));

    let wasmContentType;
    page.on('response', (res) => {
      if (res.url().endsWith('/www/pkg/linkfish_bg.wasm')) wasmContentType = res.headers()['content-type'];
    });

    const response = await page.goto(new URL('index.html', server.url).href);
    assert.equal(response?.status(), 200, 'index.html should be served with status 200');

    // Either the wasm initialised (data-ready="1") or the page reported an error.
    try {
      await page.waitForFunction(
        () => document.body.dataset.ready !== undefined || !document.getElementById('error')?.hidden,
        undefined,
        { timeout: 30_000 },
      );
    } catch (err) {
      mkdirSync(screenshotDir, { recursive: true });
      await page.screenshot({ path: join(screenshotDir, 'page.png'), fullPage: true });
      throw new Error(`the page never became ready (${err.message}); problems seen:\n  ${problems.join('\n  ') || '(none)'}`);
    }
    await page.waitForLoadState('networkidle');

    mkdirSync(screenshotDir, { recursive: true });
    await page.screenshot({ path: join(screenshotDir, 'page.png'), fullPage: true });

    assert.deepEqual(problems, [], `the page had problems:\n  ${problems.join('\n  ')}`);

    const errorText = await page.locator('#error').textContent();
    assert.equal(await page.locator('#error').isVisible(), false, `the page shows an error: ${errorText}`);
    assert.equal(await page.getAttribute('body', 'data-ready'), '1');
    assert.equal(wasmContentType, 'application/wasm', 'the .wasm must be served as application/wasm');

    const growthText = (await page.locator('#growth-rate').textContent())?.trim() ?? '';
    const growth = Number(growthText);
    assert.ok(Number.isFinite(growth), `#growth-rate should be a finite number, got ${JSON.stringify(growthText)}`);
    assert.ok(growth > 0, `one rigid ellipse at b = 0.2 should be unstable (growth rate > 0), got ${growth}`);

    const verdict = (await page.locator('#verdict').textContent())?.trim();
    assert.equal(verdict, 'stable', 'two links at b = 0.2, k = 0.4 should be stable');

    const version = (await page.locator('#version').textContent())?.trim() ?? '';
    assert.match(version, /^\d+\.\d+\.\d+/, `#version should show the crate version, got ${JSON.stringify(version)}`);
  } finally {
    await context.close();
  }
});
