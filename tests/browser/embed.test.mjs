// The <linkfish-view> element on the sample notes page (examples/notes.html, copied with the
// element into dist/examples/ by scripts/bundle.mjs), in headless Chromium: served from the
// test server (linkfish-view.js + linkfish_bg.wasm) and opened from disk (the ".offline"
// copy, with linkfish-view.inline.js). Every element draws, nothing fails or leaves the origin,
// a click on a linked map moves the others, a changed attribute redraws, and the bad
// attribute shows the URL's own message while the rest of the page works. The page's total
// transfer and each element's time to first draw are printed and saved in
// target/embed-figures.json.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { gzipSync } from 'node:zlib';
import { repoRoot } from '../../scripts/serve.mjs';
import { openPage, screenshotDir, useBrowser, withPage } from './helpers.mjs';

const examples = join(repoRoot, 'dist', 'examples');
/** The elements of examples/notes.html that must draw, and the one with a bad attribute. */
const GOOD = ['map2', 'verdict2', 'anim2', 'eigen2', 'energy3', 'snap3'];
const BAD = 'bad';

const suite = useBrowser();
const { sameOrigin, fromDisk } = suite;

async function waitFor(page, fn, what, arg, timeout = 120_000) {
  try {
    await page.waitForFunction(fn, arg, { timeout });
  } catch (err) {
    const shot = join(screenshotDir, 'embed-failure.png');
    await page.screenshot({ path: shot, fullPage: true }).catch(() => {});
    const status = await page.evaluate(() => [...document.querySelectorAll('linkfish-view')].map((el) => `${el.id}: ${el.dataset.status} ${el.shadowRoot?.textContent.slice(0, 160)}`)).catch(() => []);
    throw new Error(`${what} did not happen (${err.message.split('\n')[0]}); elements: ${status.join(' | ')}; screenshot ${shot}`);
  }
}

const allDrawn = (page) =>
  waitFor(page, (ids) => ids.every((id) => document.getElementById(id)?.dataset.status === 'ready'), 'every element to draw', GOOD);

/** The state attributes and read-outs of every element. */
const snapshot = (page) =>
  page.evaluate(() =>
    Object.fromEntries(
      [...document.querySelectorAll('linkfish-view')].map((el) => [
        el.id,
        { status: el.dataset.status, b: el.state?.b, k: el.state?.k, drawnAt: Number(el.dataset.firstDrawMs), view: el.dataset.view },
      ]),
    ),
  );

/** RGB of the map canvas of element `id` at (b, k). */
const mapPixel = (page, id, b, k) =>
  page.evaluate(
    ([id, b, k]) => {
      const probe = document.getElementById(id).probe;
      const p = probe.pixelOf(b, k);
      const d = probe.canvas().getContext('2d').getImageData(p.canvasX, p.canvasY, 1, 1).data;
      return { rgb: [d[0], d[1], d[2]], ...p };
    },
    [id, b, k],
  );

/** Whether a canvas holds more than one colour (something was drawn on it). */
const drawnOn = (page, id) =>
  page.evaluate((id) => {
    const probe = document.getElementById(id).probe;
    const canvases = probe.canvases ? probe.canvases() : [probe.canvas()];
    return canvases.length > 0 && canvases.every((c) => {
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      const colours = new Set();
      for (let i = 0; i < d.length && colours.size < 3; i += 4 * 97) colours.add(`${d[i]},${d[i + 1]},${d[i + 2]}`);
      return colours.size >= 3;
    });
  }, id);

test('the notes page: every element draws, shares one wasm instance, fetches nothing off the origin', () =>
  withPage(suite.browser, { allowed: sameOrigin }, async ({ page, problems, transfers }) => {
    // Count the workers the page starts (all elements share one pool).
    await page.addInitScript(() => {
      const Native = window.Worker;
      window.__workers = 0;
      window.Worker = class extends Native {
        constructor(...args) {
          super(...args);
          window.__workers++;
        }
      };
    });
    const started = Date.now();
    const response = await page.goto(new URL('dist/examples/notes.html', suite.server.url).href);
    assert.equal(response?.status(), 200);
    await allDrawn(page);
    const wall = Date.now() - started;
    const states = await snapshot(page);
    for (const id of GOOD) assert.equal(states[id].status, 'ready', id);
    for (const id of ['map2', 'eigen2', 'anim2', 'energy3', 'snap3']) assert.ok(await drawnOn(page, id), `${id} drew on its canvas`);
    // The map's colours at the paper's points for N = 2, b = 0.2 (as in the explorer's test).
    const stable = await mapPixel(page, 'map2', 0.2, 0.34);
    const flutter = await mapPixel(page, 'map2', 0.2, 0.1);
    const divergence = await mapPixel(page, 'map2', 0.2, 0.6);
    assert.ok(Math.hypot(stable.rgb[0] - 86, stable.rgb[1] - 180, stable.rgb[2] - 233) < 10, `stable colour at (0.2, 0.34): ${stable.rgb}`);
    assert.ok(flutter.rgb[0] > flutter.rgb[2] && flutter.rgb[2] > flutter.rgb[1], `flutter hue at (0.2, 0.1): ${flutter.rgb}`);
    assert.ok(divergence.rgb[0] > divergence.rgb[1] && divergence.rgb[1] > divergence.rgb[2], `divergence hue at (0.2, 0.6): ${divergence.rgb}`);
    assert.equal(await page.getAttribute('#verdict2', 'data-status'), 'ready');
    assert.equal(await page.locator('#verdict2 .verdict').getAttribute('data-verdict'), 'stable');

    // One wasm download and one module for every element.
    assert.deepEqual(transfers.filter((t) => t.url.endsWith('.svg')).map((t) => t.url), [], 'the fallback images are not fetched when the elements draw');
    const wasm = transfers.filter((t) => t.url.endsWith('.wasm'));
    assert.equal(wasm.length, 1, `one wasm fetch: ${wasm.map((t) => t.url)}`);
    assert.equal(await page.evaluate(() => document.getElementById('map2').probe.build), 'element');
    const { started: workers, cores } = await page.evaluate(() => ({ started: window.__workers, cores: navigator.hardwareConcurrency }));
    assert.equal(workers, Math.max(1, Math.min(4, cores)), `one pool of workers for the ${GOOD.length + 1} elements`);

    const total = transfers.reduce((s, t) => s + t.bytes, 0);
    const files = ['notes.html', 'notes.css', 'linkfish-view.js', 'linkfish_bg.wasm'];
    const gzip = files.reduce((s, f) => s + gzipSync(readFileSync(join(examples, f))).length, 0);
    const firstDraw = Object.fromEntries(GOOD.map((id) => [id, states[id].drawnAt]));
    const figures = { page: 'dist/examples/notes.html', transferBytes: total, transferGzipBytes: gzip, requests: transfers.length, firstDrawMs: firstDraw, allDrawnWallMs: wall, workers };
    console.log(`notes page: ${transfers.length} requests, ${(total / 1024).toFixed(0)} KiB transferred (${(gzip / 1024).toFixed(0)} KiB with gzip); first draw (ms after navigation): ${GOOD.map((id) => `${id} ${states[id].drawnAt}`).join(', ')}`);
    mkdirSync(join(repoRoot, 'target'), { recursive: true });
    writeFileSync(join(repoRoot, 'target', 'embed-figures.json'), JSON.stringify(figures, null, 2) + '\n');
    await page.screenshot({ path: join(screenshotDir, 'notes.png'), fullPage: true });
    assert.deepEqual(await page.evaluate(() => window.__trap), []);
  }));

test("on a dark host page the elements keep theme.css's light colours", async () => {
  const light = Object.fromEntries([...readFileSync(join(repoRoot, 'www', 'theme.css'), 'utf8').match(/:root, :host \{([^}]*)\}/)[1].matchAll(/(--[\w-]+):\s*([^;]+);/g)].map((m) => [m[1], m[2].trim()]));
  assert.ok(Object.keys(light).length >= 10, JSON.stringify(light));
  await withPage(suite.browser, { allowed: sameOrigin, colorScheme: 'dark' }, async ({ page, problems }) => {
    await page.goto(new URL('dist/examples/notes.html', suite.server.url).href);
    await waitFor(page, () => document.getElementById('map2')?.dataset.status === 'ready', 'the map to draw');
    const seen = await page.evaluate((names) => {
      const el = document.getElementById('map2');
      const s = getComputedStyle(el);
      return { props: Object.fromEntries(names.map((n) => [n, s.getPropertyValue(n).trim()])), frame: getComputedStyle(el.shadowRoot.querySelector('.frame')).backgroundColor };
    }, Object.keys(light));
    assert.deepEqual(seen.props, light);
    assert.equal(seen.frame, 'rgb(255, 255, 255)');
  });
});

test('attributes set before the element is defined and after both apply', () =>
  withPage(suite.browser, { allowed: sameOrigin }, async ({ page, problems }) => {
    // A page of the examples' origin that loads the element's script only after its markup.
    const url = new URL('dist/examples/late.html', suite.server.url).href;
    await page.route(url, (route) => route.fulfill({ contentType: 'text/html', body: '<!doctype html><main><linkfish-view id="late" view="verdict" n="2" b="0.2" k="0.6"></linkfish-view></main>' }));
    await page.goto(url);
    assert.equal(await page.evaluate(() => customElements.get('linkfish-view')), undefined);
    await page.evaluate(() => import('./linkfish-view.js'));
    const verdict = (want) => document.getElementById('late').shadowRoot?.querySelector('.verdict')?.dataset.verdict === want;
    await waitFor(page, verdict, 'the upgraded element to draw its attributes (k = 0.6)', 'divergence');
    await page.evaluate(() => document.getElementById('late').setAttribute('k', '0.34'));
    await waitFor(page, verdict, 'the changed k to redraw', 'stable');
  }));

test('a run still computing when an attribute it does not depend on changes (the map range) is drawn', () =>
  withPage(suite.browser, { allowed: sameOrigin }, async ({ page, problems }) => {
    // A long run (t = 2000), so that it is still computing when the attribute changes.
    const url = new URL('dist/examples/run.html', suite.server.url).href;
    await page.route(url, (route) => route.fulfill({ contentType: 'text/html', body: '<!doctype html><main><linkfish-view id="run" view="energy" n="3" b="0.2" k="0.8" t="2000"></linkfish-view></main>' }));
    await page.goto(url);
    await page.evaluate(() => import('./linkfish-view.js'));
    const status = (want) => document.getElementById('run').dataset.status === want;
    await waitFor(page, status, 'the run to start', 'computing');
    await page.evaluate(() => document.getElementById('run').setAttribute('kmax', '3'));
    await waitFor(page, status, 'the run to be drawn after the new k range', 'ready');
    const line = await page.evaluate(() => document.getElementById('run').shadowRoot.querySelector('.status-line').textContent);
    assert.match(line, /^N = 3, b = 0\.2, k = 0\.8, θ₀ = .*, initial speed 1\.$/);
    assert.equal(await page.evaluate(() => document.getElementById('run').state.kRange[1]), 3);
  }));

test('a click on a linked map moves the point of the others; attributes redraw; the bad one shows its error', () =>
  withPage(suite.browser, { allowed: sameOrigin }, async ({ page, problems }) => {
    await page.goto(new URL('dist/examples/notes.html', suite.server.url).href);
    await allDrawn(page);

    // The bad attribute: the URL's own message, inside the element, as text.
    const bad = page.locator(`#${BAD}`);
    assert.equal(await bad.getAttribute('data-status'), 'error');
    const shown = await bad.locator('.errors').textContent();
    const urlMessage = await page.evaluate(async () => {
      const { ready } = await import('./linkfish-view.js');
      const core = await ready();
      return core.parseState('n=3&b=-0.2&k=0.8').errors[0].message;
    });
    assert.match(urlMessage, /^invalid b = -0\.2: /);
    assert.equal(shown, `b: ${urlMessage}`, 'the element shows the message the URL gets');
    // The attributes the element observes are the core's keys of an embedded view.
    const keys = await page.evaluate(async () => {
      const { ready, STATE_ATTRIBUTES } = await import('./linkfish-view.js');
      const message = (await ready()).parseEmbed('zz=1').errors[0].message;
      return { core: message.split('is not one of ')[1], element: ['view', ...STATE_ATTRIBUTES].join(', ') };
    });
    assert.equal(keys.element, keys.core);

    // A click on the linked map: the verdict and the animation move with it; the eigenvalue
    // view (not linked) stays.
    const at = await page.evaluate(() => document.getElementById('map2').probe.pixelOf(0.2, 0.1));
    await page.mouse.click(at.clientX, at.clientY);
    await waitFor(page, () => document.querySelector('#verdict2').shadowRoot.querySelector('.verdict')?.dataset.verdict === 'flutter', 'the linked verdict to become flutter');
    const states = await snapshot(page);
    for (const id of ['map2', 'verdict2', 'anim2']) {
      assert.ok(Math.abs(states[id].b - 0.2) < 0.005, `${id}: b near 0.2, got ${states[id].b}`);
      assert.ok(Math.abs(states[id].k[0] - 0.1) < 0.005, `${id}: k near 0.1, got ${states[id].k}`);
      assert.equal(await page.getAttribute(`#${id}`, 'k'), String(states[id].k[0]), `${id}: the k attribute was set`);
    }
    assert.deepEqual(states.eigen2.k, [0.4], 'an element outside the group keeps its k');
    await waitFor(page, () => document.getElementById('anim2').dataset.status === 'ready', 'the linked animation to rerun');
    assert.match(await page.locator('#anim2 .status-line').textContent(), /k = 0\.1\d*/);

    // Play moves the linked animation.
    await page.locator('#anim2 button.play').click();
    await waitFor(page, () => document.getElementById('anim2').probe.animation().time > 0.5, 'the animation to advance');
    await page.locator('#anim2 button.play').click();

    // An attribute set by script redraws its view.
    await page.evaluate(() => document.getElementById('verdict2').setAttribute('k', '0.6'));
    await waitFor(page, () => document.querySelector('#verdict2').shadowRoot.querySelector('.verdict')?.dataset.verdict === 'divergence', 'k = 0.6 to give divergence');

    // Fixing the bad attribute draws the map; a new bad value keeps the last good map and says why.
    await page.evaluate(() => document.getElementById('bad').setAttribute('b', '0.2'));
    await waitFor(page, () => document.getElementById('bad').dataset.status === 'ready', 'the fixed element to draw');
    assert.equal(await bad.locator('.errors').isVisible(), false);
    await page.evaluate(() => document.getElementById('bad').setAttribute('k', '<img src=x onerror=alert(1)>'));
    await waitFor(page, () => document.getElementById('bad').dataset.status === 'error', 'the hostile k to be refused');
    assert.match(await bad.locator('.errors').textContent(), /^k: invalid k = '<img src=x onerror=alert\(1\)>': must be a number$/);
    assert.equal(await page.evaluate(() => document.getElementById('bad').shadowRoot.querySelectorAll('img').length), 0, 'the value is shown as text');
    assert.ok(await drawnOn(page, 'bad'), 'the last good map stays');
    // A misspelt attribute is named, not ignored; standard ones (id, class, data-*) are fine.
    await page.evaluate(() => {
      const el = document.getElementById('bad');
      el.setAttribute('class', 'figure');
      el.setAttribute('data-note', 'x');
      el.setAttribute('theta', '0.1');
      el.setAttribute('k', '0.8');
    });
    await waitFor(page, () => document.getElementById('bad').shadowRoot.querySelector('.errors').textContent.includes('theta'), 'the misspelt attribute to be reported');
    assert.equal(await bad.locator('.errors').textContent(), "attributes: invalid key = 'theta': is not one of view, n, b, k, theta0, speed, t, bmin, bmax, kmin, kmax, hydro, gap");
    // Text swallowed by a self-closed <linkfish-view/> (HTML has no such thing) stays visible.
    await page.evaluate(() => {
      const el = document.createElement('linkfish-view');
      el.setAttribute('view', 'verdict');
      el.id = 'swallow';
      el.innerHTML = '<p id="swallowed">The next paragraph.</p><img id="pic" src="notes-verdict.svg" alt="x">';
      document.querySelector('main').append(el);
    });
    await waitFor(page, () => document.getElementById('swallow').dataset.status === 'ready', 'the added element to draw');
    assert.equal(await page.locator('#swallowed').isVisible(), true, 'a paragraph inside the element shows');
    assert.equal(await page.locator('#pic').isVisible(), false, 'a fallback picture does not, while the element draws');
    assert.deepEqual(await page.evaluate(() => window.__trap), []);
  }));

test('the offline copy of the notes works opened from disk (linkfish-view.inline.js)', async () => {
  const file = join(examples, 'notes.offline.html');
  assert.ok(existsSync(file), 'scripts/bundle.mjs writes dist/examples/notes.offline.html');
  await withPage(suite.browser, { allowed: fromDisk }, async ({ page, problems, transfers }) => {
    await page.goto(pathToFileURL(file).href);
    await allDrawn(page);
    assert.equal(await page.evaluate(() => document.getElementById('map2').probe.build), 'element-inline');
    assert.equal(transfers.filter((t) => t.url.endsWith('.wasm')).length, 0, 'no wasm fetch: it is inline');
    assert.equal(await page.getAttribute(`#${BAD}`, 'data-status'), 'error');
  });
});

test('without JavaScript the fallback images show', () =>
  withPage(suite.browser, { allowed: sameOrigin, javaScriptEnabled: false }, async ({ page, problems }) => {
    await page.goto(new URL('dist/examples/notes.html', suite.server.url).href);
    const images = page.locator('linkfish-view > noscript > img');
    assert.equal(await images.count(), GOOD.length, 'every drawing element carries a fallback image');
    for (let i = 0; i < GOOD.length; i++) {
      const img = images.nth(i);
      await img.scrollIntoViewIfNeeded();
      await page.waitForFunction((el) => el.complete && el.naturalWidth > 0, await img.elementHandle(), { timeout: 10_000 });
      assert.equal(await img.isVisible(), true, `image ${i} is shown`);
    }
  }));

test('if linkfish cannot start, each element says why and shows its fallback image', async () => {
  const { context, page, problems } = await openPage(suite.browser, { allowed: sameOrigin });
  try {
    await page.route('**/linkfish_bg.wasm', (route) => route.fulfill({ status: 404, body: 'not here' }));
    await page.goto(new URL('dist/examples/notes.html', suite.server.url).href);
    await waitFor(page, (ids) => ids.every((id) => document.getElementById(id).dataset.status === 'error'), 'every element to report the failure', GOOD, 30_000);
    const text = await page.locator('#map2 .errors').textContent();
    assert.match(text, /^linkfish: could not start: cannot load the WebAssembly module \(HTTP 404 for .*linkfish_bg\.wasm\)/);
    const img = page.locator('#map2 > img');
    await img.scrollIntoViewIfNeeded();
    await page.waitForFunction((el) => el.complete && el.naturalWidth > 0, await img.elementHandle(), { timeout: 10_000 });
    assert.equal(await img.isVisible(), true, 'the fallback image is shown');
    assert.deepEqual(problems.filter((p) => !p.includes('linkfish_bg.wasm') && !p.includes('status of 404')), [], `problems:\n  ${problems.join('\n  ')}`);
  } finally {
    await context.close();
  }
});
