// linkfish's WebAssembly build under Node, for `npm run bench` (driven by bench/run.sh).
//
//   node bench/wasm.mjs maps|boundaries|sim|coupled [--pkg target/bench-pkg] [--out FILE] [--quick]
//                       [--procs P] [--links N (only the rows of that chain length)]
//
// Loads the package that `wasm-pack build --release --target nodejs --out-dir
// target/bench-pkg` writes and calls the public API exactly as a page or a notebook would:
// stabilityMap({links, b: [lo, hi, count], k: [lo, hi, count]}), stableIntervals({links, b,
// kMax}) and new Simulation({...}).energyDrift(). Figures only; nothing is asserted. The grids
// are those of bench/native.rs, so the two are side by side.
//
// Each case runs in P fresh Node processes, one after another (3 by default, 1 with --quick):
// the same code measured in two processes differs by more than it does within one (see
// bench/README.md), so one process is one sample. Every `time` in the output is then the
// median over the processes of each process's median (`median`, what the report judges),
// with `process_medians` (the spread), `min` / `max` over every repetition and `reps` in all.
// `cpu` is the main thread's CPU time (Linux: /proc/thread-self/schedstat), which neither
// the background compiler threads nor other tenants' use of the cores inflate.
import { createRequire } from 'node:module';
import { readFileSync, writeFileSync, mkdtempSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const quick = args.includes('--quick');
const child = args.includes('--child');
const cas = args[0];
const pkgDir = resolve(opt('--pkg', 'target/bench-pkg'));
const out = opt('--out');
const procs = Number(opt('--procs', quick ? 1 : 3));
const onlyLinks = opt('--links') === undefined ? null : Number(opt('--links'));
const wants = (links) => onlyLinks === null || links === onlyLinks;
const require = createRequire(import.meta.url);

const log = (msg) => process.stderr.write(`bench wasm: ${msg}\n`);
let wasm = null;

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
// PAGE_MAP_CASE in bench/native.rs: the N = 64 map at the page's resolution (information; the
// target is read on the 32 x 32 row).
const PAGE_MAP_CASE = [64, 128, 480.0];
const BOUNDARY_CASES = [
  [2, 3.0, 1],
  [3, 3.0, 1],
  [8, 10.0, 1],
  [16, 30.0, 1],
];
const BOUNDARY_B_COUNT = 200;

// Repetitions in each process, after the warm-up.
const FAST = { minReps: 3, maxReps: 10, minTotal: 0.7 };
const SLOW = { minReps: 1, maxReps: 1, minTotal: 0.0 };
const QUICK = { minReps: 1, maxReps: 1, minTotal: 0.0 };

// CPU seconds of this thread (Linux), else of the whole process.
function threadCpu() {
  try {
    return Number(readFileSync('/proc/thread-self/schedstat', 'utf8').split(' ')[0]) / 1e9;
  } catch {
    const c = process.cpuUsage();
    return (c.user + c.system) / 1e6;
  }
}
const processCpu = () => {
  const c = process.cpuUsage();
  return (c.user + c.system) / 1e6;
};

// Untimed warm-ups, then at least minReps runs and minTotal seconds (or maxReps). Seconds.
// V8 starts every wasm function in its baseline compiler (Liftoff) and compiles the ones that
// run hot again with TurboFan on background threads; a call keeps the code it started in (no
// on-stack replacement). A first run is therefore partly baseline code and shares the two
// cores with those compiles, so it never counts, and the warm-ups go on (up to 5, within
// 2 s) while the last one still spent over 5 % beside its main thread's CPU time on other
// threads. `reps.keepFirstOver` (seconds) keeps a first run longer than that: the compiles
// are then a small part of it. `cpu` collects each counted run's main-thread CPU time.
function timeIt(reps, f, cpu = []) {
  const once = () => {
    const m0 = threadCpu();
    const p0 = processCpu();
    const t0 = performance.now();
    f();
    const wall = (performance.now() - t0) / 1000;
    const main = threadCpu() - m0;
    return { wall, main, others: processCpu() - p0 - main };
  };
  const samples = [];
  let warm = once();
  if (warm.wall > (reps.keepFirstOver ?? Infinity)) {
    samples.push(warm.wall);
    cpu.push(warm.main);
  } else {
    let spent = warm.wall;
    for (let n = 1; n < 5 && spent < 2.0 && warm.others > 0.05 * warm.main; n++) {
      warm = once();
      spent += warm.wall;
    }
  }
  const sum = () => samples.reduce((a, b) => a + b, 0);
  while (samples.length < reps.minReps || (sum() < reps.minTotal && samples.length < reps.maxReps)) {
    const r = once();
    samples.push(r.wall);
    cpu.push(r.main);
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
  const cases = [...MAP_CASES.map((c) => [...c, false]), [...PAGE_MAP_CASE, true]];
  for (const [links, side0, kHi, pageGrid] of cases.filter((c) => wants(c[0]))) {
    const side = quick ? Math.floor(side0 / 8) : side0;
    const req = { links, b: [B_LO, B_HI, side], k: [0, kHi, side] };
    // The page-grid map in one call per column, as in bench/native.rs (one call of the whole
    // grid exceeds the core's cost guard at N = 64; the columns are independent).
    const reqs = pageGrid
      ? Array.from({ length: side }, (_, i) => {
        const b = axisValue(B_LO, B_HI, side, i);
        return { ...req, b: [b, b, 1] };
      })
      : [req];
    let stable = 0;
    const cpu = [];
    // A first run over 5 s is kept: its compiles cost the main thread under 0.1 s (measured
    // at N = 2 and 16, bench/README.md).
    // The page-grid row runs the code the 32 x 32 row of the same N has just compiled, so its
    // first run counts: one run a process, three in all.
    const reps = quick ? QUICK : links <= 3 ? FAST : { ...SLOW, keepFirstOver: pageGrid ? 0 : 5 };
    const samples = timeIt(reps, () => {
      stable = 0;
      for (const r of reqs) {
        const m = wasm.stabilityMap(r);
        for (const v of m.verdict) stable += v === 0 ? 1 : 0;
      }
    }, cpu);
    const points = side * side;
    log(`map N = ${links} ${side} x ${side}: ${median(samples).toFixed(4)} s median, ` +
      `${(points / median(samples)).toExponential(3)} points/s`);
    rows.push({
      links, b: req.b, k: req.k, points, stable_cells: stable, time: stats(samples), cpu: stats(cpu),
      points_per_s: points / median(samples), page_grid: pageGrid,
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
    const cpu = [];
    const samples = timeIt(quick ? QUICK : { ...SLOW, keepFirstOver: 5 }, () => {
      intervals = 0;
      for (const b of bs) intervals += wasm.stableIntervals({ links, b, kMax }).length / 2;
    }, cpu);
    const perB = median(samples) / bs.length;
    log(`boundaries N = ${links}: ${bs.length} values of b, ${median(samples).toFixed(4)} s median ` +
      `(${(1e3 * perB).toFixed(2)} ms per b)`);
    const row = {
      links, k_max: kMax, b_count: bs.length, stride, intervals, time: stats(samples), cpu: stats(cpu),
      per_b_s: perB, projected_200_s: perB * BOUNDARY_B_COUNT,
    };
    // All 200 values by continuation in b, one call (N <= 16: N = 32 and 64 would take minutes).
    if (links <= 16) {
      const count = quick ? 20 : BOUNDARY_B_COUNT;
      let cIntervals = 0;
      const cCpu = [];
      const cSamples = timeIt(quick ? QUICK : SLOW, () => {
        const r = wasm.stabilityBoundaries({ links, b: [B_LO, B_HI, count], kMax });
        cIntervals = r.intervals.length / 2;
      }, cCpu);
      log(`boundary curves N = ${links}: ${count} values of b by continuation, ` +
        `${median(cSamples).toFixed(4)} s median`);
      row.continued = { b_count: count, time: stats(cSamples), cpu: stats(cCpu), intervals: cIntervals };
    }
    rows.push(row);
  }
  return { boundaries: rows };
}

function sim() {
  const req = { links: 3, b: 0.2, k: 0.8, theta0: [0.01, -0.02], tEnd: 100 };
  return {
    sim: runCase(req, quick ? QUICK : FAST),
    gauss: runCase({ ...req, method: 'gauss' }, quick ? QUICK : FAST),
    // The long-chain run of the targets (long_config in bench/native.rs).
    long: runCase({
      links: 64, b: 0.2, k: 330, theta0: new Array(63).fill(0.001), tEnd: 50, samples: 2001,
    }, quick ? QUICK : SLOW),
  };
}

// One simulation request: its time (fresh Simulation each repetition), steps, energy error.
function runCase(req, reps) {
  let result = null;
  const cpu = [];
  const samples = timeIt(reps, () => {
    const r = new wasm.Simulation(req);
    result = { request: req, energy_drift: r.energyDrift(), steps: r.steps(), error: r.error() ?? null };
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
    // One run, the first: informational (no target is judged on it), and a warm-up would
    // double the suite's longest wasm case. run.sh runs this case in one process.
    const samples = timeIt(quick ? QUICK : { ...SLOW, keepFirstOver: 0 }, () => {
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

// Merges the results of the processes: a repetition statistic ({median, samples, ...}) into
// the median of the processes' medians, with their spread; anything else is the same in every
// process (the same requests, deterministic results), which is checked.
function merge(parts, path = '') {
  const [first] = parts;
  if (first && typeof first === 'object' && Array.isArray(first.samples) && 'median' in first) {
    const all = parts.flatMap((p) => p.samples);
    const medians = parts.map((p) => p.median);
    return {
      median: median(medians), min: Math.min(...all), max: Math.max(...all),
      reps: all.length, procs: parts.length, process_medians: medians, samples: all,
    };
  }
  if (Array.isArray(first)) return first.map((_, i) => merge(parts.map((p) => p[i]), `${path}[${i}]`));
  if (first && typeof first === 'object') {
    return Object.fromEntries(Object.keys(first).map((k) => [k, merge(parts.map((p) => p[k]), `${path}.${k}`)]));
  }
  if (!DERIVED.some((k) => path.endsWith(`.${k}`)) && parts.some((p) => JSON.stringify(p) !== JSON.stringify(first))) {
    log(`${path} differs between processes: ${parts.map((p) => JSON.stringify(p)).join(', ')}`);
  }
  return first;
}

// Figures derived from a median, once the medians are merged.
const DERIVED = ['points_per_s', 'per_b_s', 'projected_200_s'];
function derive(result) {
  for (const r of result.maps ?? []) r.points_per_s = r.points / r.time.median;
  for (const r of result.boundaries ?? []) {
    r.per_b_s = r.time.median / r.b_count;
    r.projected_200_s = r.per_b_s * BOUNDARY_B_COUNT;
  }
  return result;
}

const cases = { maps, boundaries, sim, coupled };
if (!cases[cas] || !(procs >= 1)) {
  log('usage: node bench/wasm.mjs maps|boundaries|sim|coupled [--pkg DIR] [--out FILE] [--quick] [--procs P]');
  process.exit(2);
}
let result;
if (child || procs === 1) {
  wasm = require(`${pkgDir}/linkfish.js`);
  result = { ...cases[cas](), node: process.version, linkfish: wasm.version(), procs: 1 };
} else {
  const dir = mkdtempSync(join(tmpdir(), 'linkfish-bench-wasm-'));
  const parts = [];
  try {
    for (let i = 0; i < procs; i++) {
      log(`${cas}: process ${i + 1} of ${procs}`);
      const file = join(dir, `${i}.json`);
      execFileSync(process.execPath, [fileURLToPath(import.meta.url), cas, '--pkg', pkgDir, '--out', file,
        '--child', ...(quick ? ['--quick'] : []), ...(onlyLinks === null ? [] : ['--links', String(onlyLinks)])], { stdio: ['ignore', 'ignore', 'inherit'] });
      parts.push(JSON.parse(readFileSync(file, 'utf8')));
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
  result = { ...derive(merge(parts)), procs };
}
const text = JSON.stringify(result, null, 2) + '\n';
if (out) writeFileSync(out, text);
else process.stdout.write(text);
