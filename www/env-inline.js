// The single-file build's environment (dist/linkfish.html, which works opened from disk):
// the wasm travels inline as base64 and the worker's code as a string; the worker is started
// from a Blob URL and gets the wasm bytes in a message, as in the served site.
// `LINKFISH_INLINE` is defined by scripts/bundle.mjs around the bundled modules.

export const BUILD = 'single-file';

/** The bytes of the WebAssembly module (decoded from the inline base64). */
async function wasmBytes() {
  const text = atob(LINKFISH_INLINE.wasm);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  return bytes.buffer;
}

/** The compiled WebAssembly module. */
export async function wasmModule() {
  return WebAssembly.compile(await wasmBytes());
}

let workerUrl;

/** A new compute worker, from a Blob URL holding the bundled worker code. */
export function newWorker() {
  if (!workerUrl) {
    workerUrl = URL.createObjectURL(new Blob([LINKFISH_INLINE.worker], { type: 'text/javascript' }));
  }
  return new Worker(workerUrl, { name: 'linkfish' });
}
