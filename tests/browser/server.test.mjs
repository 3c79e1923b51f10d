// The static server behind `npm start` and the browser tests (scripts/serve.mjs).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, statSync, utimesSync } from 'node:fs';
import { join } from 'node:path';
import { PAGE_BUNDLE, pageBundle } from '../../scripts/bundle.mjs';
import { repoRoot, startServer } from '../../scripts/serve.mjs';

let server;
before(async () => {
  server = await startServer({ port: 0 });
});
after(async () => {
  await server?.close();
});

const get = (path, init) => fetch(new URL(path, server.url), init);

test('binds a loopback address on the port it was given (0: a free one)', () => {
  const { address, port } = server.server.address();
  assert.equal(address, '127.0.0.1');
  assert.ok(port > 0);
  assert.equal(server.url, `http://127.0.0.1:${port}/`);
});

test('refuses to bind a non-loopback address', () => {
  assert.throws(() => startServer({ host: '0.0.0.0' }), /only loopback/);
});

test('serves index.html for / and the repository files with their types', async () => {
  const root = await get('/');
  assert.equal(root.status, 200);
  assert.match(root.headers.get('content-type'), /^text\/html/);
  assert.match(await root.text(), /www\/page\.bundle\.js/);

  const js = await get('/www/main.js');
  assert.equal(js.status, 200);
  assert.match(js.headers.get('content-type'), /^text\/javascript/);
  assert.equal(js.headers.get('cache-control'), 'no-store');
  await js.arrayBuffer();

  const css = await get('/www/style.css');
  assert.match(css.headers.get('content-type'), /^text\/css/);
  await css.arrayBuffer();
});

test('serves .wasm as application/wasm', async () => {
  const res = await get('/www/pkg/linkfish_bg.wasm');
  assert.equal(res.status, 200, 'www/pkg/linkfish_bg.wasm should exist (wasm-pack build)');
  assert.equal(res.headers.get('content-type'), 'application/wasm');
  const bytes = new Uint8Array(await res.arrayBuffer());
  assert.deepEqual([...bytes.subarray(0, 4)], [0x00, 0x61, 0x73, 0x6d], 'wasm magic number');
});

test('refuses dot-files, escapes from the root and other methods', async () => {
  for (const path of ['/.git/config', '/.gitignore', '/%2e%2e/%2e%2e/etc/passwd', '/www/../../etc/passwd', '/no-such-file']) {
    const res = await get(path);
    assert.equal(res.status, 404, path);
    await res.arrayBuffer();
  }
  const post = await get('/', { method: 'POST' });
  assert.equal(post.status, 405);
  await post.arrayBuffer();
});

test('the page bundle served is rebuilt from the current modules, with env.js left apart', async () => {
  // A module newer than the bundle: the server rebuilds it before serving it.
  const main = join(repoRoot, 'www', 'main.js');
  const now = new Date();
  utimesSync(main, now, now);
  const res = await get(`/${PAGE_BUNDLE}`);
  assert.equal(res.status, 200);
  assert.match(res.headers.get('content-type'), /^text\/javascript/);
  const served = await res.text();
  assert.ok(statSync(join(repoRoot, PAGE_BUNDLE)).mtimeMs >= now.getTime() - 1000, 'the bundle was rebuilt');
  const { code, inputs } = await pageBundle();
  assert.equal(served, code, 'the served bundle is that of the current modules');
  assert.ok(inputs.length > 10 && inputs.includes('www/mapview.js'), inputs.join(', '));
  assert.ok(!inputs.includes('www/env.js'));
  // env.js is imported as is: one module instance with the one index.html runs first.
  assert.match(served, /from "\.\/env\.js"/);
  const html = readFileSync(join(repoRoot, 'index.html'), 'utf8');
  assert.match(html, /<script type="module" async src="www\/env\.js"><\/script>/);
});
