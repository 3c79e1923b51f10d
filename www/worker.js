// The compute worker: runs the long wasm calls (stability maps, boundary curves, eigenvalue
// sweeps, simulations) off the page's thread. Protocol:
//   page -> worker  {type: 'init', wasm: WebAssembly.Module}   once, first
//   page -> worker  {id, op, args}                               one call
//   worker -> page  {id, ok: true, result} | {id, ok: false, message}
//   worker -> page  {type: 'ready'}                              once the wasm has started
//   worker -> page  {type: 'init-error', message}                if the wasm cannot start (or a
//                                                                call came before it did)
// Typed arrays of results are transferred, not copied.
import { messageOf } from './format.js';
import * as core from './pkg/linkfish.js';

let ready = false;
let initError = null;

const OPS = {
  map: core.stabilityMap,
  boundaries: core.stabilityBoundaries,
  // The spectra along k and, with kMax, the stable intervals: one model (one coupled
  // added-mass expansion) for both.
  sweep: core.eigenSweep,
  // The core's trajectory object, landmarks of the drawing included.
  simulate: core.simulate,
  continuumBoundaries: core.continuumBoundaries,
  continuumLimit: core.continuumLimit,
  kappaRegion: core.kappaRegion,
  // The end of a stable region between two values of b at a fixed k (the core's bisection).
  edgeInB: (args) => ({ b: core.edgeInB(args) }),
};

function transferables(result) {
  const list = [];
  for (const value of Object.values(result)) {
    if (ArrayBuffer.isView(value) && !list.includes(value.buffer)) list.push(value.buffer);
  }
  return list;
}

self.onmessage = (event) => {
  const msg = event.data;
  if (msg && msg.type === 'init') {
    try {
      core.initSync({ module: msg.wasm });
      ready = true;
      self.postMessage({ type: 'ready' });
    } catch (err) {
      initError = messageOf(err);
      self.postMessage({ type: 'init-error', message: initError });
    }
    return;
  }
  const { id, op, args } = msg ?? {};
  if (!ready) {
    self.postMessage({ type: 'init-error', message: initError ?? 'no init message' });
    return;
  }
  const fn = OPS[op];
  if (!fn) {
    self.postMessage({ id, ok: false, message: `unknown worker operation ${String(op)}` });
    return;
  }
  try {
    const started = performance.now();
    const result = fn(args);
    result.elapsed = performance.now() - started;
    self.postMessage({ id, ok: true, result }, transferables(result));
  } catch (err) {
    self.postMessage({ id, ok: false, message: messageOf(err) });
  }
};
