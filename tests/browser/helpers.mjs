// Shared by every browser test: the set-up of a test file (the built page, the test server and
// Chromium), and a Chromium context that records every problem (console error, page error,
// failed request, HTTP error status, request outside the allowed URLs) and the bytes each
// response transferred.
import { after, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { CHROMIUM, CHROMIUM_ARGS } from '../../scripts/chromium.mjs';
import { repoRoot, startServer } from '../../scripts/serve.mjs';

/** Where the browser tests put their screenshots. */
export const screenshotDir = join(repoRoot, 'target', 'screenshots');

export function launch() {
  return chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS, timeout: 60_000 });
}

/**
 * The set-up of a browser test file (node:test's before and after): www/pkg and Chromium
 * checked, dist/ and www/vendor written (scripts/bundle.mjs), the test server started
 * (scripts/serve.mjs, on a free port) and Chromium launched (with a fresh temporary profile of
 * its own, removed on close); both closed after the file's tests. Returns `suite`: its `server`
 * and `browser` once started, and the URL filters `sameOrigin` (the server's pages, blob: and
 * data:) and `fromDisk` (file:, blob: and data:) for `openPage`.
 */
export function useBrowser() {
  const suite = {
    server: null,
    browser: null,
    sameOrigin: (href) => href.startsWith(`${new URL(suite.server.url).origin}/`) || /^(blob|data):/.test(href),
    fromDisk: (href) => /^(file|blob|data):/.test(href),
  };
  before(async () => {
    for (const f of ['www/pkg/linkfish.js', 'www/pkg/linkfish_bg.wasm']) {
      assert.ok(existsSync(join(repoRoot, f)), `${f} is missing: run bash scripts/wasm-build.sh`);
    }
    assert.ok(existsSync(CHROMIUM), `${CHROMIUM} is missing: run scripts/setup.sh --browser`);
    execFileSync(process.execPath, [join(repoRoot, 'scripts', 'bundle.mjs')], { cwd: repoRoot, stdio: 'pipe' });
    mkdirSync(screenshotDir, { recursive: true });
    suite.server = await startServer({ port: 0 });
    suite.browser = await launch();
  });
  after(async () => {
    await suite.browser?.close();
    await suite.server?.close();
  });
  return suite;
}

/**
 * A fresh context and page that records every problem; `allowed(url)` says which URLs are the
 * page's own. The page gets a trap: `alert`, `confirm` and `prompt` record their calls in
 * `window.__trap`, so an injected script that runs is caught.
 */
export async function openPage(browser, { allowed, viewport = { width: 1100, height: 900 }, javaScriptEnabled = true, colorScheme = 'light', acceptDownloads = true }) {
  const problems = [];
  const problem = (text) => {
    if (!problems.includes(text)) problems.push(text);
  };
  const transfers = [];
  // A navigation cancels what the document it replaces still had in flight (the icon Chromium
  // fetches lazily, a worker that was starting): a request issued by a document that has since
  // been replaced, or failing so while the main frame navigates (the new document has issued
  // nothing yet but the navigation request), with net::ERR_ABORTED is the navigation's doing,
  // not the page's. The old document lives (and its workers issue requests) until the new one
  // commits, after the navigation request, so documents are counted by commits: a main-frame
  // `framenavigated` that follows a main-frame navigation request (a same-document change of
  // the URL, such as `history.replaceState`, sends no request and replaces nothing). A
  // navigation request that fails (a download, a refused URL) ends the navigation uncommitted.
  let documents = 0;
  let navigating = false;
  const issuedBy = new WeakMap();
  const isMainNavigation = (req) => {
    try {
      return req.isNavigationRequest() && !req.frame().parentFrame();
    } catch {
      return false; // a request with no frame (a service worker's)
    }
  };
  const context = await browser.newContext({ viewport, javaScriptEnabled, colorScheme, acceptDownloads });
  await context.route((url) => !allowed(url.href), (route) => {
    problem(`request outside the page's origin: ${route.request().url()}`);
    return route.abort();
  });
  context.on('request', (req) => {
    if (isMainNavigation(req)) navigating = true;
    issuedBy.set(req, documents);
    if (!allowed(req.url())) problem(`request outside the page's origin: ${req.url()}`);
  });
  context.on('requestfailed', (req) => {
    const error = req.failure()?.errorText ?? '?';
    if (isMainNavigation(req)) navigating = false;
    if (error === 'net::ERR_ABORTED' && (navigating || (issuedBy.get(req) ?? documents) < documents)) return;
    problem(`request failed: ${req.url()} (${error})`);
  });
  context.on('response', (res) => {
    if (res.status() >= 400) problem(`HTTP ${res.status()} for ${res.url()}`);
  });
  context.on('requestfinished', async (req) => {
    const sizes = await req.sizes().catch(() => null);
    if (sizes) transfers.push({ url: req.url(), bytes: sizes.responseBodySize + sizes.responseHeadersSize });
  });
  await context.addInitScript(() => {
    window.__trap = [];
    for (const name of ['alert', 'confirm', 'prompt']) {
      window[name] = (...args) => {
        window.__trap.push([name, ...args.map(String)]);
      };
    }
  });
  const page = await context.newPage();
  page.on('framenavigated', (frame) => {
    if (frame !== page.mainFrame() || !navigating) return;
    navigating = false;
    documents += 1;
  });
  page.on('console', (msg) => {
    if (msg.type() === 'error') problem(`console error: ${msg.text()}`);
  });
  page.on('pageerror', (err) => problem(`page error: ${err.message}`));
  return { context, page, problems, transfers };
}

/**
 * Runs `fn(p)` on a fresh `openPage(browser, opts)` (`p`: its page, problems, transfers and
 * context), then checks that the page had no problem and closes the context.
 */
export async function withPage(browser, opts, fn) {
  const p = await openPage(browser, opts);
  try {
    await fn(p);
    assert.deepEqual(p.problems, [], `problems:\n  ${p.problems.join('\n  ')}`);
  } finally {
    await p.context.close();
  }
}
