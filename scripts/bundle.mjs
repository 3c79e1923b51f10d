// Assembles the page's two shipped forms from index.html, www/ and the wasm-pack output in
// www/pkg (run `bash scripts/wasm-build.sh` first; `npm run build` does both):
//
//   www/vendor/        uPlot's files, copied from node_modules (the page never loads a CDN)
//   dist/              a static site any host can serve: index.html, www/*.js, www/style.css,
//                      www/pkg/ (linkfish.js, linkfish_bg.wasm), www/vendor/
//   dist/linkfish.html one self-contained file that also works opened from disk (file://):
//                      every script and stylesheet inline, the wasm inline as base64
//                      (initSync), the compute worker started from a Blob URL; its
//                      Content-Security-Policy allows only its own inline scripts (by hash),
//                      blob: workers and wasm compilation, and no remote load of any kind.
//   dist/embed/, dist/examples/, dist/npm/   the <linkfish-view> element, the sample notes and
//                      the npm package (see "The <linkfish-view> element" below)
//
// The page's ES modules are bundled by esbuild (an npm devDependency): one script per entry
// (the page, the worker, the element), `env.js` swapped for the build's own environment.
//
//   node scripts/bundle.mjs            writes www/vendor/ and dist/
//   node scripts/bundle.mjs --vendor   only copies uPlot into www/vendor/
import { createHash } from 'node:crypto';
import { copyFileSync, existsSync, mkdirSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { dirname, join, posix, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import * as esbuild from 'esbuild';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const www = join(root, 'www');
const dist = join(root, 'dist');

const VENDOR = [
  ['node_modules/uplot/dist/uPlot.iife.min.js', 'www/vendor/uPlot.iife.min.js'],
  ['node_modules/uplot/dist/uPlot.min.css', 'www/vendor/uPlot.min.css'],
  ['node_modules/uplot/LICENSE', 'www/vendor/uPlot.LICENSE'],
];

function fail(message) {
  console.error(`bundle: ${message}`);
  process.exit(1);
}

function read(rel) {
  const file = join(root, rel);
  if (!existsSync(file)) fail(`${rel} is missing`);
  return readFileSync(file, 'utf8');
}

export function copyVendor() {
  for (const [from, to] of VENDOR) {
    if (!existsSync(join(root, from))) fail(`${from} is missing: run npm ci (scripts/setup.sh) first`);
    mkdirSync(dirname(join(root, to)), { recursive: true });
    copyFileSync(join(root, from), join(root, to));
  }
}

// ---------------------------------------------------------------------------------------------
// Bundles

/**
 * Everything reachable from www/`entry` as one script (`format` 'iife', or 'esm' keeping the
 * entry's exports), with `env.js` replaced by www/`env` and `import.meta.url` by the script's
 * location. Returns `{ code, order }`, `order` the modules bundled.
 */
async function bundle(entry, { env, format = 'iife' } = {}) {
  const swapEnv = {
    name: 'env',
    setup(build) {
      build.onResolve({ filter: /^\.\/env\.js$/ }, () => ({ path: join(www, env) }));
    },
  };
  const result = await esbuild.build({
    entryPoints: [join(www, entry)],
    absWorkingDir: root,
    bundle: true,
    format,
    write: false,
    metafile: true,
    charset: 'utf8',
    logLevel: 'silent',
    define: format === 'iife' ? { 'import.meta.url': 'self.location.href' } : {},
    plugins: env ? [swapEnv] : [],
  }).catch((err) => fail(`esbuild: ${entry}: ${err.message}`));
  const order = Object.keys(result.metafile.inputs).map((file) => posix.relative('www', file));
  return { code: result.outputFiles[0].text, order };
}

// ---------------------------------------------------------------------------------------------
// The two builds

function sha256(text) {
  return `'sha256-${createHash('sha256').update(text, 'utf8').digest('base64')}'`;
}

/** Inline script text must not close its element or open an HTML comment. */
function checkInline(what, text) {
  if (/<\/script/i.test(text) || /<!--/.test(text)) fail(`${what} contains '</script' or '<!--' and cannot be inlined`);
  return text;
}

function replaceOnce(html, pattern, replacement, what) {
  if (!pattern.test(html)) fail(`index.html: cannot find ${what}`);
  return html.replace(pattern, () => replacement);
}

async function singleFile() {
  const wasm = readFileSync(join(www, 'pkg', 'linkfish_bg.wasm'));
  const worker = await bundle('worker.js');
  const workerCode = `(function () {\n'use strict';\n${worker.code}\n})();\n`;
  const app = await bundle('main.js', { env: 'env-inline.js' });
  const inline = `const LINKFISH_INLINE = { wasm: ${JSON.stringify(wasm.toString('base64'))}, worker: ${JSON.stringify(workerCode).replace(/</g, '\\u003c')} };\n`;
  const appScript = checkInline('the page bundle', `(function () {\n'use strict';\n${inline}${app.code}\n})();\n`);
  const uplotScript = checkInline('uPlot', read('www/vendor/uPlot.iife.min.js'));
  const css = `${read('www/vendor/uPlot.min.css')}\n${read('www/style.css')}`;
  if (/<\/style/i.test(css)) fail('the stylesheets contain </style');
  const favicon = `data:image/svg+xml;base64,${Buffer.from(read('www/favicon.svg')).toString('base64')}`;

  const csp = [
    "default-src 'none'",
    `script-src ${sha256(uplotScript)} ${sha256(appScript)} 'wasm-unsafe-eval'`,
    'worker-src blob:',
    `style-src ${sha256(css)}`,
    'img-src data: blob:',
    "connect-src 'none'",
    "font-src 'none'",
    "object-src 'none'",
    "base-uri 'none'",
    "form-action 'none'",
  ].join('; ');

  let html = read('index.html');
  html = replaceOnce(html, /<meta http-equiv="Content-Security-Policy" content="[^"]*">/, `<meta http-equiv="Content-Security-Policy" content="${csp}">`, 'the CSP meta tag');
  html = replaceOnce(html, /<link rel="icon" href="www\/favicon\.svg" type="image\/svg\+xml">/, `<link rel="icon" href="${favicon}" type="image/svg+xml">`, 'the icon link');
  html = replaceOnce(html, /[ \t]*<link rel="stylesheet" href="www\/vendor\/uPlot\.min\.css">\n/, '', 'the uPlot stylesheet link');
  html = replaceOnce(html, /<link rel="stylesheet" href="www\/style\.css">/, `<style>${css}</style>`, 'the stylesheet link');
  html = replaceOnce(html, /[ \t]*<script defer src="www\/vendor\/uPlot\.iife\.min\.js"><\/script>\n/, '', 'the uPlot script');
  html = replaceOnce(html, /[ \t]*<link rel="preload" href="www\/pkg\/linkfish_bg\.wasm"[^>]*>\n/, '', 'the wasm preload');
  html = replaceOnce(html, /[ \t]*<script type="module" async src="www\/env\.js"><\/script>\n/, '', 'the early wasm compile');
  html = replaceOnce(html, /[ \t]*<script type="module" src="www\/main\.js"><\/script>\n/, '', 'the page script');
  html = replaceOnce(html, /[ \t]*<!-- Every module the page imports[\s\S]*?-->\n(?:[ \t]*<link rel="modulepreload"[^>]*>\n)+/, '', 'the module preloads');
  html = replaceOnce(html, /<\/body>/, `<script>${uplotScript}</script>\n<script>${appScript}</script>\n</body>`, '</body>');
  // Any remaining reference to another file would break the promise of working from disk.
  const markup = html.replace(/<script>[\s\S]*?<\/script>|<style>[\s\S]*?<\/style>/g, '');
  const refs = [...markup.matchAll(/\b(?:src|href)="([^"]*)"/g)].map((m) => m[1]);
  const bad = refs.filter((ref) => !ref.startsWith('data:') && !ref.startsWith('#') && ref !== './');
  if (bad.length) fail(`the single file still references files: ${bad.join(', ')}`);
  return { html, modules: app.order, workerModules: worker.order, bytes: Buffer.byteLength(html) };
}

function copyTree(rel, filter = () => true) {
  const from = join(root, rel);
  for (const name of readdirSync(from, { withFileTypes: true })) {
    if (name.name.startsWith('.')) continue;
    const src = join(from, name.name);
    const dst = join(dist, rel, name.name);
    if (name.isDirectory()) continue;
    if (!filter(name.name)) continue;
    mkdirSync(dirname(dst), { recursive: true });
    copyFileSync(src, dst);
  }
}

/** Files of www/ that only the single file or the element builds use. */
const ELEMENT_ONLY = ['env-inline.js', 'env-embed.js', 'element.js', 'element.css', 'linkfish-view.d.ts'];

function site() {
  rmSync(dist, { recursive: true, force: true });
  mkdirSync(dist, { recursive: true });
  copyFileSync(join(root, 'index.html'), join(dist, 'index.html'));
  copyTree('www', (name) => /\.(js|css|svg)$/.test(name) && !ELEMENT_ONLY.includes(name));
  copyTree('www/vendor');
  copyTree('www/pkg', (name) => name === 'linkfish.js' || name === 'linkfish_bg.wasm');
}

// ---------------------------------------------------------------------------------------------
// The <linkfish-view> element (www/element.js), for course notes (docs/embedding.md)
//
//   dist/embed/linkfish-view.js         the element as one ES module; it fetches
//   dist/embed/linkfish_bg.wasm         the wasm from next to itself
//   dist/embed/linkfish-view.inline.js  the element as one classic script with the wasm inside
//                                       (pages opened from disk, hosts that take no .wasm)
//   dist/examples/                      examples/*.html and their images, with the element
//   dist/npm/                           the npm package (npm pack dist/npm)

/** The element's two scripts: `{ module, inline, modules }`. */
async function elementScripts() {
  const workerCode = `(function () {\n'use strict';\n${(await bundle('worker.js')).code}\n})();\n`;
  const app = await bundle('element.js', { env: 'env-embed.js', format: 'esm' });
  const classic = await bundle('element.js', { env: 'env-embed.js' });
  const uplot = read('www/vendor/uPlot.iife.min.js');
  const css = `${read('www/vendor/uPlot.min.css')}\n${read('www/element.css')}`;
  const wasm = readFileSync(join(www, 'pkg', 'linkfish_bg.wasm')).toString('base64');
  const version = JSON.parse(read('package.json')).version;
  const head = (what) =>
    `/*! linkfish-view ${version}: the <linkfish-view> element of linkfish (${what}); MIT OR Apache-2.0.\n` +
    ` * Contains uPlot 1.6.32 (https://github.com/leeoniya/uPlot, MIT) and the linkfish wasm bindings. */\n`;
  const env = (scriptUrl, inlineWasm) =>
    `const LINKFISH_EMBED = { scriptUrl: ${scriptUrl}, wasm: ${inlineWasm}, worker: ${JSON.stringify(workerCode)}, css: ${JSON.stringify(css)} };\n`;
  const module =
    head('ES module; fetches linkfish_bg.wasm from next to itself') +
    `${env('import.meta.url', 'null')}${uplot}\n${app.code}`;
  const inline =
    head('classic script with the wasm inside') +
    `(function () {\n${uplot}\n(function () {\n'use strict';\n` +
    `${env("(document.currentScript && document.currentScript.src) || location.href", JSON.stringify(wasm))}${classic.code}\n` +
    `})();\n})();\n`;
  return { module, inline, modules: app.order };
}

function write(rel, content) {
  const file = join(root, rel);
  mkdirSync(dirname(file), { recursive: true });
  writeFileSync(file, content);
  return Buffer.byteLength(content);
}

async function elementBuild() {
  const { module, inline, modules } = await elementScripts();
  const wasm = readFileSync(join(www, 'pkg', 'linkfish_bg.wasm'));
  const sizes = {
    module: write('dist/embed/linkfish-view.js', module),
    inline: write('dist/embed/linkfish-view.inline.js', inline),
    wasm: write('dist/embed/linkfish_bg.wasm', wasm),
  };
  // The sample notes: examples/*.html with their images, next to a copy of the element, and an
  // "offline" copy of each page that uses the classic all-in-one script (works from file://).
  const examples = join(root, 'examples');
  const pages = [];
  if (existsSync(examples)) {
    for (const name of readdirSync(examples)) {
      if (!/\.(html|css|svg|png)$/.test(name)) continue;
      let text = readFileSync(join(examples, name));
      write(`dist/examples/${name}`, text);
      if (name.endsWith('.html')) {
        pages.push(name);
        text = text.toString('utf8');
        const tag = '<script type="module" src="linkfish-view.js"></script>';
        if (!text.includes(tag)) fail(`examples/${name} must load the element with ${tag}`);
        const offline = text
          .replace(tag, '<script src="linkfish-view.inline.js"></script>')
          .replace(/<meta http-equiv="Content-Security-Policy" content="[^"]*">/, `<meta http-equiv="Content-Security-Policy" content="${OFFLINE_CSP}">`);
        write(`dist/examples/${name.replace(/\.html$/, '.offline.html')}`, offline);
      }
    }
    write('dist/examples/linkfish-view.js', module);
    write('dist/examples/linkfish-view.inline.js', inline);
    write('dist/examples/linkfish_bg.wasm', wasm);
  }
  return { sizes, modules, pages };
}

/** The policy of a notes page opened from disk with linkfish-view.inline.js. */
const OFFLINE_CSP = [
  "default-src 'none'",
  "script-src 'self' 'wasm-unsafe-eval'",
  'worker-src blob:',
  "img-src 'self' data:",
  "style-src 'self'",
  "object-src 'none'",
  "base-uri 'none'",
  "form-action 'none'",
].join('; ');

/** The npm package in dist/npm: the JS API (wasm-bindgen's), the element, their types. */
function npmPackage() {
  const out = 'dist/npm';
  rmSync(join(root, out), { recursive: true, force: true });
  const version = JSON.parse(read('package.json')).version;
  const files = {
    'linkfish.js': read('www/pkg/linkfish.js'),
    'linkfish.d.ts': read('www/pkg/linkfish.d.ts'),
    'linkfish_bg.wasm.d.ts': read('www/pkg/linkfish_bg.wasm.d.ts'),
    'linkfish-view.d.ts': read('www/linkfish-view.d.ts'),
    'README.md': read('docs/embedding.md'),
  };
  for (const [name, text] of Object.entries(files)) write(`${out}/${name}`, text);
  for (const name of ['linkfish-view.js', 'linkfish-view.inline.js', 'linkfish_bg.wasm']) {
    copyFileSync(join(root, 'dist/embed', name), join(root, out, name));
  }
  const manifest = {
    name: 'linkfish',
    version,
    description: 'Stability of a passive, flexible swimmer (N hinged ellipses in ideal fluid): the wasm core, its JavaScript API and the <linkfish-view> element for course notes',
    license: 'MIT OR Apache-2.0',
    type: 'module',
    main: './linkfish.js',
    types: './linkfish.d.ts',
    exports: {
      '.': { types: './linkfish.d.ts', default: './linkfish.js' },
      './element': { types: './linkfish-view.d.ts', default: './linkfish-view.js' },
      './element.inline': './linkfish-view.inline.js',
      './linkfish_bg.wasm': './linkfish_bg.wasm',
      './package.json': './package.json',
    },
    files: ['linkfish.js', 'linkfish.d.ts', 'linkfish_bg.wasm', 'linkfish_bg.wasm.d.ts', 'linkfish-view.js', 'linkfish-view.inline.js', 'linkfish-view.d.ts', 'README.md'],
    sideEffects: ['./linkfish-view.js', './linkfish-view.inline.js'],
    keywords: ['webassembly', 'fluid', 'stability', 'custom-element', 'course-notes'],
  };
  write(`${out}/package.json`, JSON.stringify(manifest, null, 2) + '\n');
  return out;
}

const isMain = process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url);
if (isMain) {
  copyVendor();
  if (process.argv.includes('--vendor')) {
    console.log('bundle: copied uPlot into www/vendor/');
    process.exit(0);
  }
  for (const f of ['www/pkg/linkfish.js', 'www/pkg/linkfish_bg.wasm']) {
    if (!existsSync(join(root, f))) fail(`${f} is missing: run bash scripts/wasm-build.sh first`);
  }
  site();
  const single = await singleFile();
  writeFileSync(join(dist, 'linkfish.html'), single.html);
  console.log(`bundle: wrote ${relative(root, dist)}/ (static site) and ${relative(root, join(dist, 'linkfish.html'))} (${(single.bytes / 1024).toFixed(0)} KiB; modules ${single.modules.join(', ')}; worker ${single.workerModules.join(', ')})`);
  const element = await elementBuild();
  const kib = (n) => `${(n / 1024).toFixed(0)} KiB`;
  console.log(`bundle: wrote dist/embed/ (linkfish-view.js ${kib(element.sizes.module)} + linkfish_bg.wasm ${kib(element.sizes.wasm)}; linkfish-view.inline.js ${kib(element.sizes.inline)}; modules ${element.modules.join(', ')}) and dist/examples/ (${element.pages.join(', ')})`);
  console.log(`bundle: wrote ${npmPackage()}/ (the npm package: npm pack dist/npm)`);
}
