// The environment of the bundled builds (scripts/bundle.mjs writes them): the <linkfish-view>
// element's scripts and the single-file page (dist/linkfish.html). `LINKFISH_EMBED`, defined
// around the bundled modules, holds
//   build      'element', 'element-inline' or 'single-file'
//   scriptUrl  the URL of the element's own script (import.meta.url, or document.currentScript)
//   wasm       the wasm as base64 in the all-in-one builds (linkfish-view.inline.js, the single
//              file), else null: then the bytes are fetched from linkfish_bg.wasm next to the script
//   worker     the compute worker's bundled code, started from a Blob URL
//   css        uPlot's stylesheet, theme.css, views.css and the element's, for its shadow root
//   keys       the element's attributes, the core's embedKeys() when it was built
// and pool.js reaches the workers through this module, as the site's through env.js.
import { messageOf } from './format.js';

export const BUILD = LINKFISH_EMBED.build;

/** The attributes of <linkfish-view> (the core's embedKeys(): `view`, then the URL's keys). */
export const EMBED_KEYS = LINKFISH_EMBED.keys;

/** Where the wasm is fetched from (next to the element's script). */
export function wasmUrl() {
  return new URL('linkfish_bg.wasm', LINKFISH_EMBED.scriptUrl).href;
}

/** The bytes of the WebAssembly module. */
async function wasmBytes() {
  if (LINKFISH_EMBED.wasm) {
    const text = atob(LINKFISH_EMBED.wasm);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    return bytes.buffer;
  }
  const url = wasmUrl();
  let res;
  try {
    res = await fetch(url);
  } catch (err) {
    throw new Error(`cannot load ${url}: ${messageOf(err)} (opened from disk? use linkfish-view.inline.js, which carries the wasm)`);
  }
  if (!res.ok) throw new Error(`cannot load the WebAssembly module (HTTP ${res.status} for ${url}): copy linkfish_bg.wasm next to linkfish-view.js`);
  return res.arrayBuffer();
}

/** The compiled WebAssembly module. */
export async function wasmModule() {
  return WebAssembly.compile(await wasmBytes());
}

let workerUrl;

/** A new compute worker, from a Blob URL holding the bundled worker code. */
export function newWorker() {
  if (!workerUrl) workerUrl = URL.createObjectURL(new Blob([LINKFISH_EMBED.worker], { type: 'text/javascript' }));
  return new Worker(workerUrl, { name: 'linkfish' });
}

/** The element's stylesheet text (uPlot's, theme.css, views.css, then the element's own). */
export function stylesheet() {
  return LINKFISH_EMBED.css;
}
