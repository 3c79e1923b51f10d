// The npm package that `npm run build` leaves in dist/npm (scripts/bundle.mjs): `npm pack`
// turns it into a tarball, which installs offline into a fresh project; there the JS API runs
// under Node (the real wasm) and the element draws in headless Chromium, served from
// node_modules as a notes project would serve it. The tarball's size is printed and saved in
// target/package-figures.json.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { repoRoot, startServer } from '../../scripts/serve.mjs';
import { launch, openPage } from './helpers.mjs';

let work;
let app;
let tarball;
let browser;

const npm = (args, cwd) => execFileSync('npm', args, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, npm_config_audit: 'false', npm_config_fund: 'false', npm_config_update_notifier: 'false' } });

before(async () => {
  assert.ok(existsSync(join(repoRoot, 'www/pkg/linkfish_bg.wasm')), 'www/pkg is missing: build the wasm first (npm run build)');
  execFileSync(process.execPath, [join(repoRoot, 'scripts', 'bundle.mjs')], { cwd: repoRoot, stdio: 'pipe' });
  work = mkdtempSync(join(tmpdir(), 'linkfish-package-'));
  const packed = JSON.parse(npm(['pack', join(repoRoot, 'dist', 'npm'), '--pack-destination', work, '--json'], work));
  tarball = join(work, packed[0].filename);
  app = join(work, 'notes');
  mkdirSync(app);
  writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'course-notes', version: '1.0.0', private: true, type: 'module' }));
  npm(['install', '--offline', '--no-audit', '--no-fund', tarball], app);
  browser = await launch();
});

after(async () => {
  await browser?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

test('npm pack gives a tarball with the API, the element, the wasm and their types', () => {
  const manifest = JSON.parse(readFileSync(join(app, 'node_modules', 'linkfish', 'package.json'), 'utf8'));
  assert.equal(manifest.name, 'linkfish');
  assert.equal(manifest.type, 'module');
  for (const [entry, target] of Object.entries(manifest.exports)) {
    const files = typeof target === 'string' ? [target] : Object.values(target);
    for (const f of files) assert.ok(existsSync(join(app, 'node_modules', 'linkfish', f)), `export ${entry}: ${f} is in the package`);
  }
  assert.equal(manifest.exports['./element'].types, './linkfish-view.d.ts');
  const types = readFileSync(join(app, 'node_modules', 'linkfish', 'linkfish.d.ts'), 'utf8');
  for (const name of ['eigen', 'stabilityMap', 'parseState', 'parseEmbed', 'Simulation']) assert.match(types, new RegExp(`\\b${name}\\b`), `linkfish.d.ts declares ${name}`);
  // The state's type, declared from the core's serde type (the element's LinkfishState is it).
  assert.match(types, /export interface PageState \{[\s\S]*?\btEnd: number;[\s\S]*?\bhydro\?: Hydro;/);
  // The functions of a state take it as that type.
  assert.match(types, /export function kMark\(state: PageState\)/);
  assert.doesNotMatch(types, /\bstate: any\b/);
  assert.match(readFileSync(join(app, 'node_modules', 'linkfish', 'linkfish-view.d.ts'), 'utf8'), /LinkfishState = linkfish\.PageState;/);
  const bytes = statSync(tarball).size;
  const unpacked = JSON.parse(npm(['pack', join(repoRoot, 'dist', 'npm'), '--dry-run', '--json'], work))[0];
  console.log(`npm package: ${(bytes / 1024).toFixed(0)} KiB tarball, ${(unpacked.unpackedSize / 1024).toFixed(0)} KiB unpacked, ${unpacked.entryCount} files`);
  mkdirSync(join(repoRoot, 'target'), { recursive: true });
  writeFileSync(join(repoRoot, 'target', 'package-figures.json'), JSON.stringify({ tarballBytes: bytes, unpackedBytes: unpacked.unpackedSize, files: unpacked.entryCount }, null, 2) + '\n');
});

test('the installed package runs under Node: the JS API with the real wasm', () => {
  const script = `
    import { readFileSync } from 'node:fs';
    import init, { eigen, parseEmbed, version } from 'linkfish';
    await init({ module_or_path: readFileSync(new URL(import.meta.resolve('linkfish/linkfish_bg.wasm'))) });
    const r = eigen({ links: 2, b: 0.2, k: 0.4 });
    const bad = parseEmbed('view=map&b=-1');
    console.log(JSON.stringify({ version: version(), verdict: r.verdict, errors: bad.errors }));
  `;
  const out = JSON.parse(execFileSync(process.execPath, ['--input-type=module', '-e', script], { cwd: app, encoding: 'utf8' }));
  assert.equal(out.verdict, 'stable');
  assert.equal(out.version, JSON.parse(readFileSync(join(repoRoot, 'package.json'), 'utf8')).version);
  assert.deepEqual(out.errors.map((e) => e.field), ['b']);
  assert.match(out.errors[0].message, /^invalid b = -1: /);
});

test('the installed element draws in Chromium, served from node_modules', async () => {
  writeFileSync(
    join(app, 'index.html'),
    `<!doctype html><html lang="en"><head><meta charset="utf-8"><title>notes</title>
<script type="module" src="node_modules/linkfish/linkfish-view.js"></script></head>
<body><p>Two links:</p>
<linkfish-view id="v" view="verdict" n="2" b="0.2" k="0.6"></linkfish-view>
<linkfish-view id="m" view="map" n="3" kmax="3"></linkfish-view></body></html>`,
  );
  const server = await startServer({ root: app, port: 0 });
  const origin = new URL(server.url).origin;
  const { context, page, problems } = await openPage(browser, { allowed: (href) => href.startsWith(origin + '/') || href.startsWith('blob:') });
  try {
    await page.goto(new URL('index.html', server.url).href);
    await page.waitForFunction(() => ['v', 'm'].every((id) => document.getElementById(id).dataset.status === 'ready'), null, { timeout: 120_000 });
    assert.equal(await page.locator('#v .verdict').getAttribute('data-verdict'), 'divergence');
    const ready = await page.evaluate(async () => {
      const { ready } = await import('./node_modules/linkfish/linkfish-view.js');
      return (await ready()).eigen({ links: 3, b: 0.2, k: 0.8 }).verdict;
    });
    assert.equal(ready, 'stable', 'the module exports the initialised API');
    assert.deepEqual(problems, [], `problems:\n  ${problems.join('\n  ')}`);
  } finally {
    await context.close();
    await server.close();
  }
});
