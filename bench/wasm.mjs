// linkfish's WebAssembly build under Node, for `npm run bench` (driven by bench/run.sh).
//
//   node bench/wasm.mjs maps|boundaries|sim|coupled [--pkg target/bench-pkg] [--out FILE] [--quick]
//
// Loads the package that `wasm-pack build --release --target nodejs --out-dir
// target/bench-pkg` writes and calls the public API exactly as a page or a notebook would:
// stabilityMap({links, b: [lo, hi, count], k: [lo, hi, count]}), stableIntervals({links, b,
// kMax}) and new Simulation({...}).energyDrift(). Figures only; nothing is asserted. The grids
// and repetition policy are those of bench/native.rs, so the two are side by side.
import { createRequire } from 'node:module';
import { writeFileSync } from 'node:fs';
import { resolve } from 'node:path';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const quick = args.includes('--quick');
const cas = args[0];
const pkgDir = resolve(opt('--pkg', 'target/bench-pkg'));
const out = opt('--out');
const require = createRequire(import.meta.url);
const wasm = require(`${pkgDir}/linkfish.js`);

const log = (msg) => process.stderr.write(`bench wasm: ${msg}\n`);

const B_LO = 0.01;
const B_HI = 1.5;
// Same as MAP_CASES / BOUNDARY_CASES in bench/native.rs.
const MAP_CASES = [
  [2, 1000, 3.0],
  [3, 1000, 3.0],
  [8, 256, 8.0],
  [16, 256, 30.0],
  [32, 64, 120.0],
  [64, 32, 480.0],
];
const BOUNDARY_CASES = [
  [2, 3.0, 1],
  [3, 3.0, 1],
  [8, 10.0, 1],
  [16, 30.0, 1],
];
const BOUNDARY_B_COUNT = 200;

const FAST = { minReps: 5, maxReps: 30, minTotal: 2.0 };
const SLOW = { minReps: 3, maxReps: 5, minTotal: 0.0 };
const QUICK = { minReps: 1, maxReps: 1, minTotal: 0.0 };

// One untimed warm-up unless it took over `reps.keepFirstOver` seconds (1 by default), then at
// least minReps runs and minTotal seconds (or maxReps). Seconds. V8 runs a function in its
// baseline compiler (Liftoff) until it has tiered up, and a wasm function that is running when
// its optimised code is ready finishes in baseline code (no on-stack replacement), so a first
// run is partly baseline code: the runs, whose single `simulate` call lasts seconds at N = 64,
// never count it.
// `cpu` collects each run's CPU time of this process (process.cpuUsage), which a loaded
// machine inflates less than the wall time.
function timeIt(reps, f, cpu = []) {
  const once = () => {
    const c0 = process.cpuUsage();
    const t0 = performance.now();
    f();
    const c = process.cpuUsage(c0);
    cpu.push((c.user + c.system) / 1e6);
    return (performance.now() - t0) / 1000;
  };
  const samples = [];
  const first = once();
  if (first > (reps.keepFirstOver ?? 1.0)) samples.push(first);
  else cpu.length = 0;
  const sum = () => samples.reduce((a, b) => a + b, 0);
  while (samples.length < reps.minReps || (sum() < reps.minTotal && samples.length < reps.maxReps)) {
    samples.push(once());
  }
  return samples;
}

function median(v) {
  const s = [...v].sort((a, b) => a - b);
  const n = s.length;
  return n % 2 ? s[(n - 1) / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}

const stats = (s) => ({
  median: median(s),
  min: Math.min(...s),
  max: Math.max(...s),
  reps: s.length,
  samples: s,
});

// Same values as Axis::b(B_LO, B_HI, n).values() in the core.
const axisValue = (lo, hi, n, i) => (n === 1 ? lo : lo + ((hi - lo) * i) / (n - 1));

function maps() {
  const rows = [];
  for (const [links, side0, kHi] of MAP_CASES) {
    const side = quick ? Math.floor(side0 / 8) : side0;
    const req = { links, b: [B_LO, B_HI, side], k: [0, kHi, side] };
    const m = wasm.stabilityMap(req);
    let stable = 0;
    for (const v of m.verdict) stable += v === 0 ? 1 : 0;
    const reps = quick ? QUICK : links <= 3 ? FAST : SLOW;
    const samples = timeIt(reps, () => wasm.stabilityMap(req));
    const points = side * side;
    log(`map N = ${links} ${side} x ${side}: ${median(samples).toFixed(4)} s median, ` +
      `${(points / median(samples)).toExponential(3)} points/s`);
    rows.push({
      links, b: req.b, k: req.k, points, stable_cells: stable, time: stats(samples),
      points_per_s: points / median(samples),
    });
  }
  return { maps: rows };
}

function boundaries() {
  const rows = [];
  for (const [links, kMax, stride0] of BOUNDARY_CASES) {
    const stride = quick ? Math.min(stride0 * 20, BOUNDARY_B_COUNT) : stride0;
    const bs = [];
    for (let i = Math.floor(stride / 2); i < BOUNDARY_B_COUNT; i += stride) {
      bs.push(axisValue(B_LO, B_HI, BOUNDARY_B_COUNT, i));
    }
    let intervals = 0;
    const samples = timeIt(quick ? QUICK : SLOW, () => {
      intervals = 0;
      for (const b of bs) intervals += wasm.stableIntervals({ links, b, kMax }).length / 2;
    });
    const perB = median(samples) / bs.length;
    log(`boundaries N = ${links}: ${bs.length} values of b, ${median(samples).toFixed(4)} s median ` +
      `(${(1e3 * perB).toFixed(2)} ms per b)`);
    const row = {
      links, k_max: kMax, b_count: bs.length, stride, intervals, time: stats(samples),
      per_b_s: perB, projected_200_s: perB * BOUNDARY_B_COUNT,
    };
    // All 200 values by continuation in b, one call (N <= 16: N = 32 and 64 would take minutes).
    if (links <= 16) {
      const count = quick ? 20 : BOUNDARY_B_COUNT;
      let cIntervals = 0;
      const cSamples = timeIt(quick ? QUICK : SLOW, () => {
        const r = wasm.stabilityBoundaries({ links, b: [B_LO, B_HI, count], kMax });
        cIntervals = r.intervals.length / 2;
      });
      log(`boundary curves N = ${links}: ${count} values of b by continuation, ` +
        `${median(cSamples).toFixed(4)} s median`);
      row.continued = { b_count: count, time: stats(cSamples), intervals: cIntervals };
    }
    rows.push(row);
  }
  return { boundaries: rows };
}

function sim() {
  const req = { links: 3, b: 0.2, k: 0.8, theta0: [0.01, -0.02], tEnd: 100 };
  const s = new wasm.Simulation(req);
  const drift = s.energyDrift();
  const steps = s.steps();
  const error = s.error() ?? null;
  s.free();
  const cpu = [];
  const samples = timeIt({ ...(quick ? QUICK : FAST), keepFirstOver: Infinity }, () => {
    const r = new wasm.Simulation(req);
    r.energyDrift();
    r.free();
  }, cpu);
  log(`simulation N = 3 to t = 100: ${median(samples).toFixed(4)} s median (CPU ${median(cpu).toFixed(4)} s), ` +
    `energy error ${drift.toExponential(2)}`);
  return {
    sim: { request: req, time: stats(samples), cpu: stats(cpu), energy_drift: drift, steps, error },
    gauss: runCase({ ...req, method: 'gauss' }, quick ? QUICK : FAST),
    // The long-chain run of the targets (long_config in bench/native.rs).
    long: runCase({
      links: 64, b: 0.2, k: 330, theta0: new Array(63).fill(0.001), tEnd: 50, samples: 2001,
    }, quick ? QUICK : SLOW),
  };
}

// One simulation request: its time (fresh Simulation each repetition), steps, energy error.
function runCase(req, reps) {
  const s = new wasm.Simulation(req);
  const result = { request: req, energy_drift: s.energyDrift(), steps: s.steps(), error: s.error() ?? null };
  s.free();
  const cpu = [];
  const samples = timeIt({ ...reps, keepFirstOver: Infinity }, () => {
    const r = new wasm.Simulation(req);
    r.energyDrift();
    r.free();
  }, cpu);
  log(`simulation N = ${req.links}, method ${req.method ?? 'default'}: ${median(samples).toFixed(4)} s median ` +
    `(CPU ${median(cpu).toFixed(4)} s), ${result.steps} steps, energy error ${result.energy_drift.toExponential(2)}`);
  return { ...result, time: stats(samples), cpu: stats(cpu) };
}

// The coupled hydrodynamics (case_coupled in bench/native.rs): one added-mass call and the
// 256 x 256 maps, gap 0.1, b in [0.1, 1.5], on one thread (the page shares a map's columns
// among its workers).
function coupled() {
  const side = quick ? 32 : 256;
  const maps = [];
  for (const [links, kHi] of [[2, 2.0], [3, 3.0]]) {
    const req = { links, b: [0.1, 1.5, side], k: [0, kHi, side], hydro: 'coupled', gap: 0.1 };
    let stable = 0;
    const samples = timeIt(quick ? QUICK : { minReps: 1, maxReps: 1, minTotal: 0 }, () => {
      const m = wasm.stabilityMap(req);
      stable = 0;
      for (const v of m.verdict) stable += v === 0 ? 1 : 0;
    });
    log(`coupled map N = ${links} ${side} x ${side}: ${median(samples).toFixed(3)} s, ${stable} stable cells`);
    maps.push({ links, side, b: req.b, k: req.k, gap: req.gap, stable_cells: stable, time: stats(samples) });
  }
  const req = { links: 3, b: 0.2, theta: [0.1, -0.2], hydro: 'coupled', gap: 0.1 };
  const samples = timeIt(quick ? QUICK : SLOW, () => wasm.addedMass(req));
  log(`coupled added mass N = 3 (mesh included): ${(1e3 * median(samples)).toFixed(2)} ms`);
  return { coupled: { maps, added_mass: { request: req, time: stats(samples) } } };
}

const cases = { maps, boundaries, sim, coupled };
if (!cases[cas]) {
  log('usage: node bench/wasm.mjs maps|boundaries|sim|coupled [--pkg DIR] [--out FILE] [--quick]');
  process.exit(2);
}
const result = { ...cases[cas](), node: process.version, linkfish: wasm.version() };
const text = JSON.stringify(result, null, 2) + '\n';
if (out) writeFileSync(out, text);
else process.stdout.write(text);
