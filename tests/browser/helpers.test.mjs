// The problem recorder every browser test relies on (helpers.mjs `openPage`): it must report a
// request the page itself aborts, and must not blame the page for what a navigation cancels in
// the document it replaces, including a request that document issued after the navigation
// request had gone out (it lives until the new document commits).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import { launch, openPage } from './helpers.mjs';

let server;
let origin;
let browser;

before(async () => {
  // /hang* never answers, so such a request stays in flight until something cancels it; a
  // document asked for with ?slow arrives 600 ms late, leaving the old document alive meanwhile.
  server = http.createServer((req, res) => {
    if (req.url.startsWith('/hang')) return;
    const send = () => {
      res.writeHead(200, { 'content-type': 'text/html' });
      res.end('<!doctype html><title>recorder</title>');
    };
    if (req.url.includes('slow')) setTimeout(send, 600);
    else send();
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  origin = `http://127.0.0.1:${server.address().port}`;
  browser = await launch();
});

after(async () => {
  await browser?.close();
  server?.closeAllConnections();
  server?.close();
});

test("the problem recorder reports a request the page aborts, not the old document's requests a navigation cancels", async () => {
  const { context, page, problems } = await openPage(browser, { allowed: (href) => href.startsWith(`${origin}/`) });
  const failed = [];
  context.on('requestfailed', (req) => failed.push(new URL(req.url()).pathname));
  try {
    await page.goto(`${origin}/`);
    await page.evaluate(() => {
      const aborted = new AbortController();
      fetch('/hang-aborted', { signal: aborted.signal }).catch(() => {});
      setTimeout(() => aborted.abort(), 100);
      fetch('/hang-in-flight').catch(() => {});
      // Issued 200 ms from now, after the navigation below has sent its request.
      setTimeout(() => fetch('/hang-late').catch(() => {}), 200);
    });
    await page.waitForTimeout(150);
    await page.goto(`${origin}/?slow`);
    await page.waitForFunction(() => document.title === 'recorder');
    assert.deepEqual(failed.sort(), ['/hang-aborted', '/hang-in-flight', '/hang-late'], 'every request failed');
    assert.deepEqual(problems, [`request failed: ${origin}/hang-aborted (net::ERR_ABORTED)`]);
  } finally {
    await context.close();
  }
});
