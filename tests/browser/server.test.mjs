// The static server behind `npm start` and the browser tests (scripts/serve.mjs).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as esbuild from 'esbuild';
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
  assert.match(await root.text(), /www\/main\.js/);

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

test('index.html preloads every module the page imports, and no other', async () => {
  const built = await esbuild.build({ entryPoints: ['www/main.js'], absWorkingDir: repoRoot, bundle: true, write: false, metafile: true, format: 'esm', logLevel: 'silent' });
  const imported = Object.keys(built.metafile.inputs).filter((file) => file !== 'www/main.js').sort();
  const html = readFileSync(join(repoRoot, 'index.html'), 'utf8');
  const preloaded = [...html.matchAll(/<link rel="modulepreload" href="([^"]+)">/g)].map((m) => m[1]).sort();
  assert.ok(imported.length > 10, `the import graph of www/main.js: ${imported.join(', ')}`);
  assert.deepEqual(preloaded, imported);
  for (const file of preloaded) assert.equal((await get(file)).status, 200, file);
});
