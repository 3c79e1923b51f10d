// One worker running wasm calls (scheduler.js shares several among the page's users).
// Cancelling terminates a busy worker (a new one starts on the next call), so a long map or
// simulation never delays the work that replaced it.
import { newWorker } from './env.js';

/** Thrown (as a rejection) for work that was cancelled; callers ignore it. */
export class Cancelled extends Error {
  constructor() {
    super('cancelled');
    this.name = 'Cancelled';
  }
}

export class WorkerHandle {
  /**
   * `wasm`: the compiled module (a WebAssembly.Module, shared by every worker without being
   * compiled again) or its bytes (an ArrayBuffer; each worker gets its own copy).
   */
  constructor(wasm) {
    this.wasm = wasm;
    this.worker = null;
    this.pending = new Map();
    this.nextId = 1;
  }

  start() {
    const worker = newWorker();
    // Set once its module has loaded and the wasm started (the worker's 'ready' message).
    worker.loaded = false;
    worker.onmessage = (event) => {
      const msg = event.data;
      if (msg?.type === 'ready') {
        worker.loaded = true;
        // Cancelled while it was still loading (see cancel()): it can go now.
        if (worker !== this.worker) worker.terminate();
        return;
      }
      if (worker === this.worker) this.receive(msg);
    };
    worker.onerror = (event) => {
      event.preventDefault();
      worker.terminate();
      if (worker !== this.worker) return;
      this.failAll(new Error(`a compute worker failed: ${event.message || 'it could not start'}`));
      this.worker = null;
    };
    const wasm = this.wasm instanceof ArrayBuffer ? this.wasm.slice(0) : this.wasm;
    worker.postMessage({ type: 'init', wasm });
    this.worker = worker;
  }

  receive(msg) {
    if (msg?.type === 'init-error') {
      this.failAll(new Error(`the worker's WebAssembly did not start: ${msg.message}`));
      return;
    }
    const entry = this.pending.get(msg?.id);
    if (!entry) return;
    this.pending.delete(msg.id);
    if (msg.ok) entry.resolve(msg.result);
    else entry.reject(new Error(msg.message));
  }

  failAll(err) {
    for (const entry of this.pending.values()) entry.reject(err);
    this.pending.clear();
  }

  /** Starts the worker if it is not running (it loads and instantiates the module meanwhile). */
  warm() {
    if (!this.worker) this.start();
  }

  /** Runs `op` with `args` in the worker; resolves to its result. */
  call(op, args) {
    if (!this.worker) this.start();
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage({ id, op, args });
    });
  }

  /** Stops the work in flight (terminating the worker); its callers get `Cancelled`. */
  cancel() {
    const worker = this.worker;
    if (!worker) return;
    this.worker = null;
    // Terminating a worker whose scripts are still loading would abort their requests; such
    // a worker has run nothing yet, and is terminated as soon as it reports itself ready.
    if (worker.loaded) worker.terminate();
    this.failAll(new Cancelled());
  }
}
