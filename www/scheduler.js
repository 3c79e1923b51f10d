// One pool of compute workers shared by several independent users (the page's map, sweep,
// runs and long-chains view; the <linkfish-view> elements of one page). Each user is a client
// (`size`, `runAll(tasks, onResult)`, `run(op, args)`, `cancel()`); cancelling a client only
// drops its own queued tasks and stops the workers busy with its own tasks, never another
// client's work. Clients take turns (round robin), so a large map does not hold up a small
// simulation in the element next to it; a client marked urgent (`PoolClient.urgently`: the
// page's first complete map) goes before the others while it is.
import { Cancelled, WorkerHandle } from './pool.js';

/** How many compute workers a page starts: one per core, at most 4. */
export function workerCount() {
  return Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
}

export class SharedPool {
  /**
   * `wasm`: the compiled module (or its bytes), as WorkerHandle takes it, or null until
   * `setWasm` gives it (before any call); `size` workers at most.
   */
  constructor(wasm, size) {
    this.handles = Array.from({ length: Math.max(1, size) }, () => new WorkerHandle(wasm));
    /** handle -> the job it runs */
    this.running = new Map();
    /** clients with queued jobs, in turn order */
    this.turns = [];
    /** Cores kept free for the page's own drawing (see `keepFree`). */
    this.free = 0;
  }

  /** Gives the workers their module (a pool made before the module was compiled). */
  setWasm(wasm) {
    for (const handle of this.handles) handle.wasm = wasm;
  }

  get size() {
    return this.handles.length;
  }

  /**
   * Starts every worker now (each loads its scripts and instantiates the module), so that the
   * first calls find them ready instead of starting them.
   */
  warm() {
    for (const handle of this.handles) handle.warm();
  }

  /**
   * Keeps `cores` of the workers' cores free (never the last worker) while the page draws
   * continuously, an animation playing, so that its frames are not starved; 0 gives every
   * worker work again.
   */
  keepFree(cores) {
    this.free = Math.max(0, Math.min(cores, this.handles.length - 1));
    this.pump();
  }

  /** A new client of the pool. */
  client() {
    return new PoolClient(this);
  }

  enqueue(job) {
    job.client.queue.push(job);
    if (!this.turns.includes(job.client)) this.turns.push(job.client);
    this.pump();
  }

  /**
   * Gives idle workers the next jobs, one client after the other (an urgent client first), all
   * but `free` of them.
   */
  pump() {
    for (const handle of this.handles) {
      if (this.running.size >= this.handles.length - this.free) return;
      if (this.running.has(handle)) continue;
      const urgent = this.turns.findIndex((c) => c.urgent);
      const client = urgent > 0 ? this.turns.splice(urgent, 1)[0] : this.turns.shift();
      if (!client) return;
      const job = client.queue.shift();
      if (client.queue.length) this.turns.push(client);
      this.running.set(handle, job);
      handle.call(job.op, job.args).then(job.resolve, job.reject).finally(() => {
        if (this.running.get(handle) === job) this.running.delete(handle);
        this.pump();
      });
    }
  }

  /** Drops the client's queued jobs and stops the workers running its jobs. */
  cancelClient(client) {
    const queued = client.queue;
    client.queue = [];
    this.turns = this.turns.filter((c) => c !== client);
    for (const job of queued) job.reject(new Cancelled());
    for (const [handle, job] of this.running) {
      if (job.client !== client) continue;
      // Terminates only this worker; it restarts on its next job. Its one pending call is
      // this job, which rejects with Cancelled.
      this.running.delete(handle);
      handle.cancel();
    }
    this.pump();
  }
}

/** One user of a SharedPool. */
export class PoolClient {
  constructor(pool) {
    this.pool = pool;
    this.queue = [];
    this.generation = 0;
    /** Set while `urgently` runs: this client's jobs go before every other client's. */
    this.urgent = null;
  }

  /**
   * Runs `work()` (a function returning a promise of this client's calls) with this client's
   * jobs ahead of every other client's until it settles; the others' jobs wait (in the page:
   * the sweep and the run wait for the first complete map, which they would otherwise slow).
   */
  async urgently(work) {
    const token = {};
    this.urgent = token;
    try {
      return await work();
    } finally {
      if (this.urgent === token) {
        this.urgent = null;
        this.pool.pump();
      }
    }
  }

  get size() {
    return this.pool.size;
  }

  /** Runs one call on the next free worker. */
  call(op, args) {
    return new Promise((resolve, reject) => this.pool.enqueue({ client: this, op, args, resolve, reject }));
  }

  /** Cancels this client's work: its `runAll` and `run` reject with `Cancelled`. */
  cancel() {
    this.generation++;
    this.pool.cancelClient(this);
  }

  /**
   * Runs the tasks (`{op, args}`) over the pool, calling `onResult(task, result)` as each
   * finishes. Resolves when all are done; rejects with `Cancelled` if `cancel()` was called
   * meanwhile, or with the first task's error (the rest of the list is then dropped).
   */
  async runAll(tasks, onResult) {
    const generation = this.generation;
    let failure = null;
    await Promise.all(
      tasks.map((task) =>
        this.call(task.op, task.args).then(
          (result) => {
            if (generation === this.generation && failure === null) onResult(task, result);
          },
          (err) => {
            if (failure === null && !(err instanceof Cancelled)) {
              failure = err;
              if (generation === this.generation) this.pool.cancelClient(this);
            }
          },
        ),
      ),
    );
    if (generation !== this.generation) throw new Cancelled();
    if (failure) throw failure;
  }

  /** Latest wins: cancels this client's previous work, then runs one call. */
  async run(op, args) {
    this.cancel();
    const generation = this.generation;
    const result = await this.call(op, args);
    if (generation !== this.generation) throw new Cancelled();
    return result;
  }
}
