// How this build of the page gets the wasm bytes and starts its workers: the static site
// (index.html next to www/). The bundled builds (the single-file page dist/linkfish.html and
// the <linkfish-view> element, written by scripts/bundle.mjs) swap this module for
// www/env-embed.js.

export const BUILD = 'site';

/** Fetches the wasm and compiles it as it arrives (compileStreaming, for a server that sends it
 * as application/wasm; else from its bytes). */
async function compile() {
  const url = new URL('./pkg/linkfish_bg.wasm', import.meta.url);
  const res = await fetch(url);
  if (!res.ok) throw new Error(`cannot load the WebAssembly module (HTTP ${res.status} for ${url.pathname})`);
  if (WebAssembly.compileStreaming && res.headers.get('content-type') === 'application/wasm') return WebAssembly.compileStreaming(res);
  return WebAssembly.compile(await res.arrayBuffer());
}

// Started when this module is evaluated: index.html loads it on its own as an async module,
// so the wasm compiles while the rest of the page's modules are still being fetched.
const compiled = compile();
compiled.catch(() => {}); // reported by whoever awaits wasmModule()

/** The compiled WebAssembly module (one compilation per page). */
export function wasmModule() {
  return compiled;
}

/** A new compute worker (www/worker.js); it waits for the compiled module in an `init` message. */
export function newWorker() {
  return new Worker(new URL('./worker.js', import.meta.url), { type: 'module', name: 'linkfish' });
}
