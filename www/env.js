// How this build of the page gets the wasm bytes and starts its workers: the static site
// (index.html next to www/). The single-file build (dist/linkfish.html, written by
// scripts/bundle.mjs) swaps this module for www/env-inline.js.

export const BUILD = 'site';

/** The bytes of the WebAssembly module. */
export async function wasmBytes() {
  const url = new URL('./pkg/linkfish_bg.wasm', import.meta.url);
  const res = await fetch(url);
  if (!res.ok) throw new Error(`cannot load the WebAssembly module (HTTP ${res.status} for ${url.pathname})`);
  return res.arrayBuffer();
}

/** A new compute worker (www/worker.js); it waits for the wasm bytes in an `init` message. */
export function newWorker() {
  return new Worker(new URL('./worker.js', import.meta.url), { type: 'module', name: 'linkfish' });
}
