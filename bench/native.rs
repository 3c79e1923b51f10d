//! Native figures of the benchmark suite (`npm run bench`, driven by `bench/run.sh`).
//!
//! Prints one JSON document per case on stdout (or into `--out FILE`); it measures and never
//! asserts anything about time. Cases:
//!
//! * `maps`: `linkfish::map::stability_map` on the benchmark grids, points per second, with
//!   the dense cells by reason; and the N = 64 map also at the page's 128 x 128 cells;
//! * `export --dir DIR`: for the numpy baselines, `A0(b)` and `A1(b)` (the reduced `2N x 2N`
//!   Jacobians, `A(k) = A0 + k A1`) per `b` column of each numpy grid as `.npy`, and
//!   linkfish's own verdicts on the same grids (to count agreeing cells);
//! * `boundaries`: `linkfish::boundary::stable_intervals` at 200 values of `b` (one column at a
//!   time), and `linkfish::map::boundary_curves` (continuation in `b`) over the same 200;
//! * `sim --dir DIR`: the N = 3 run to `t = 100`, and the data the Python model is checked
//!   against (right-hand sides at fixed states, the kinetic-energy series);
//! * `scaling`: one Jacobian, one eigen-solve, one spectrum and one interval search against N;
//! * `rhs`: one right-hand side of the equations of motion against N, by the articulated-body
//!   algorithm (what simulations use) and by the dense mass matrix (the oracle);
//! * `long`: the N = 64 run (b = 0.2, k = 330 in its stable window, t = 50) with both
//!   integrators;
//! * `coupled`: the coupled hydrodynamics (`hydro = coupled`): one added-mass evaluation for
//!   N = 2 and 3 with its accuracy, one map column (the linearisation's solves) against b, the
//!   256 x 256 maps for N = 2 and 3, and the coupled runs of Figs. 4 and 6.
//!
//! `--quick` shrinks every grid and repetition count (a smoke test of the suite, not figures);
//! `--links N` runs only the rows of that chain length (to rerun or profile one of them).
//! Cargo passes `--bench` to a `harness = false` target; it is ignored.

use linkfish::Model;
use linkfish::articulated::Articulated;
use linkfish::boundary::stable_intervals;
use linkfish::dynamics::Dynamics;
use linkfish::hydro::{CoupledAddedMass, Resolution};
use linkfish::linearize::{self, StiffnessFamily};
use linkfish::map::{Axis, DenseReasons, SweepStats, boundary_curves};
use linkfish::map::{PolynomialColumn, stability_map_in};
use linkfish::map::{stability_map, stability_map_with_stats};
use linkfish::params::{Fluid, Hydro};
use linkfish::simulate::{DEFAULT_RTOL, DEFAULT_SAMPLES, Method, SimulationConfig, simulate};
use linkfish::stability;
use serde_json::{Value, json};
use std::hint::black_box;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The map grid of the suite: `b` in `[B_LO, B_HI]`.
const B_LO: f64 = 0.01;
const B_HI: f64 = 1.5;

/// `(links, grid side, k_hi)` of the map case; `k` runs over `[0, k_hi]`.
const MAP_CASES: [(usize, usize, f64); 6] = [
    (2, 1000, 3.0),
    (3, 1000, 3.0),
    (8, 256, 8.0),
    (16, 256, 30.0),
    (32, 64, 120.0),
    (64, 32, 480.0),
];

/// `(links, grid side, k_hi)` of the map at the page's resolution: the N = 64 map over the
/// same `b` and `k` ranges as its row of [`MAP_CASES`] (whose 32 x 32 grid the target is read
/// on), at the 128 x 128 cells the page plots. Information, timed against the same numpy rate
/// per cell; three repetitions.
const PAGE_MAP_CASE: (usize, usize, f64) = (64, 128, 480.0);

/// `(links, numpy grid side)`: the numpy baselines use smaller grids where the full one would
/// take minutes; the comparison is in points per second.
const NUMPY_GRIDS: [(usize, usize); 6] =
    [(2, 500), (3, 250), (8, 128), (16, 96), (32, 48), (64, 24)];

/// `(links, k_max, stride)` of the boundary case: `stride` > 1 measures every `stride`-th of
/// the 200 values of `b` only (the full sweep would exceed the suite's time budget).
const BOUNDARY_CASES: [(usize, f64, usize); 6] = [
    (2, 3.0, 1),
    (3, 3.0, 1),
    (8, 10.0, 1),
    (16, 30.0, 1),
    (32, 120.0, 10),
    (64, 480.0, 25),
];
const BOUNDARY_B_COUNT: usize = 200;

/// Chain lengths of the scaling case.
const SCALING_N: [usize; 7] = [2, 3, 4, 8, 16, 32, 64];
/// Chain lengths of the right-hand-side case.
const RHS_N: [usize; 9] = [2, 3, 4, 8, 16, 32, 64, 96, 128];

struct Options {
    case: String,
    out: Option<PathBuf>,
    dir: PathBuf,
    quick: bool,
    /// Only this chain length (`--links N`), to rerun or profile one row.
    links: Option<usize>,
}

impl Options {
    fn wants(&self, links: usize) -> bool {
        self.links.is_none_or(|n| n == links)
    }
}

fn parse_args() -> Options {
    let mut args = std::env::args().skip(1);
    let mut o = Options {
        case: String::new(),
        out: None,
        dir: PathBuf::from("target/bench-results"),
        quick: false,
        links: None,
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--bench" => {}
            "--quick" => o.quick = true,
            "--out" => o.out = args.next().map(PathBuf::from),
            "--dir" => o.dir = args.next().map(PathBuf::from).unwrap_or(o.dir),
            "--links" => o.links = args.next().and_then(|v| v.parse().ok()),
            c if !c.starts_with('-') && o.case.is_empty() => o.case = c.to_string(),
            other => die(&format!("unknown argument {other}")),
        }
    }
    if o.case.is_empty() {
        die(
            "usage: native maps|export|boundaries|sim|scaling|rhs|long|coupled [--dir DIR] [--out FILE] [--quick] [--links N]",
        );
    }
    o
}

fn die(msg: &str) -> ! {
    eprintln!("bench native: {msg}");
    std::process::exit(2)
}

fn must<T, E: std::fmt::Display>(r: Result<T, E>, what: &str) -> T {
    r.unwrap_or_else(|e| die(&format!("{what}: {e}")))
}

/// Repetition policy: one untimed warm-up run unless the first run took over a second (then it
/// counts), then runs until at least `min_reps` and either `min_total` seconds or `max_reps`.
#[derive(Clone, Copy)]
struct Reps {
    min_reps: usize,
    max_reps: usize,
    min_total: f64,
}

impl Reps {
    const FAST: Reps = Reps {
        min_reps: 5,
        max_reps: 30,
        min_total: 2.0,
    };
    const SLOW: Reps = Reps {
        min_reps: 3,
        max_reps: 5,
        min_total: 0.0,
    };
    const QUICK: Reps = Reps::exactly(1);

    /// Exactly `n` timed runs.
    const fn exactly(n: usize) -> Reps {
        Reps {
            min_reps: n,
            max_reps: n,
            min_total: 0.0,
        }
    }

    /// The policy of the per-call timings against N and its target seconds per sample: one
    /// run of 0.01 s with `--quick`, else five of 0.2 s.
    fn per_call(o: &Options) -> (Reps, f64) {
        if o.quick {
            (Reps::QUICK, 0.01)
        } else {
            (Reps::exactly(5), 0.2)
        }
    }
}

fn time_it<T>(reps: Reps, mut f: impl FnMut() -> T) -> Vec<f64> {
    let once = |f: &mut dyn FnMut() -> T| {
        let t0 = Instant::now();
        black_box(f());
        t0.elapsed().as_secs_f64()
    };
    let mut samples = Vec::new();
    let first = once(&mut f);
    if first > 1.0 {
        samples.push(first);
    }
    while samples.len() < reps.min_reps
        || (samples.iter().sum::<f64>() < reps.min_total && samples.len() < reps.max_reps)
    {
        samples.push(once(&mut f));
    }
    samples
}

/// Seconds per call of a cheap `f`, from repetitions of an inner loop of ~`target` seconds.
fn time_per_call<T>(reps: Reps, target: f64, mut f: impl FnMut() -> T) -> Vec<f64> {
    let t0 = Instant::now();
    let mut calls = 0usize;
    while t0.elapsed().as_secs_f64() < target.min(0.05) || calls == 0 {
        black_box(f());
        calls += 1;
    }
    let per = t0.elapsed().as_secs_f64() / calls as f64;
    let inner = ((target / per).ceil() as usize).max(1);
    time_it(reps, || {
        for _ in 0..inner {
            black_box(f());
        }
    })
    .into_iter()
    .map(|t| t / inner as f64)
    .collect()
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

fn stats(samples: &[f64]) -> Value {
    json!({
        "median": median(samples),
        "min": samples.iter().copied().fold(f64::INFINITY, f64::min),
        "max": samples.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        "reps": samples.len(),
        "samples": samples,
    })
}

fn grid(side: usize, k_hi: f64) -> (Axis, Axis) {
    (
        must(Axis::b(B_LO, B_HI, side), "b axis"),
        must(Axis::k(0.0, k_hi, side), "k axis"),
    )
}

fn k_hi_of(links: usize) -> f64 {
    MAP_CASES
        .iter()
        .find(|c| c.0 == links)
        .map(|c| c.2)
        .unwrap_or(3.0)
}

fn case_maps(o: &Options) -> Value {
    let mut rows = Vec::new();
    let cases = MAP_CASES.iter().map(|&c| (c, false));
    let page = std::iter::once((PAGE_MAP_CASE, true));
    for ((links, side, k_hi), page_grid) in cases.chain(page).filter(|c| o.wants(c.0.0)) {
        let side = if o.quick { side / 8 } else { side };
        let (b, k) = grid(side, k_hi);
        let reps = if o.quick {
            Reps::QUICK
        } else if links <= 3 {
            Reps::FAST
        } else {
            Reps::SLOW
        };
        // The page-grid map in one call per column: one call of the whole grid exceeds the
        // cost guard at N = 64 (`map::check_map_cost`), and the columns are independent, so
        // the work is the map's (the page splits it among its workers by columns too).
        let strips: Vec<Axis> = if page_grid {
            (0..side)
                .map(|i| must(Axis::b(b.value(i), b.value(i), 1), "b column"))
                .collect()
        } else {
            vec![b]
        };
        let (mut stable, mut sweep) = (0, SweepStats::default());
        for strip in &strips {
            let (m, s) = must(stability_map_with_stats(links, strip, &k), "stability_map");
            stable += m.verdict.iter().filter(|v| v.is_stable()).count();
            sweep.add(s);
        }
        eprintln!("bench native: map N = {links} {side} x {side} cells: {sweep:?}");
        let samples = time_it(reps, || {
            strips
                .iter()
                .map(|strip| stability_map(links, strip, &k).map(|m| m.verdict.len()))
                .collect::<Vec<_>>()
        });
        let points = (side * side) as f64;
        eprintln!(
            "bench native: map N = {links} {side} x {side}: {:.4} s median, {:.3e} points/s",
            median(&samples),
            points / median(&samples)
        );
        rows.push(json!({
            "links": links, "b": [B_LO, B_HI, side], "k": [0.0, k_hi, side],
            "points": points, "stable_cells": stable, "time": stats(&samples),
            "cells_dense": sweep.dense, "cells_stable_between": sweep.stable_between,
            "cells_seeded": sweep.seeded,
            "cells_tracked": sweep.tracked, "cells_closed_form": sweep.closed_form,
            "points_per_s": points / median(&samples),
            "cells_dense_by_reason": reasons_json(&sweep.dense_by_reason),
            "page_grid": page_grid,
        }));
    }
    json!({ "maps": rows })
}

/// The dense cells of a swept map by why they were solved ([`DenseReasons`]).
fn reasons_json(r: &DenseReasons) -> Value {
    json!({
        "anchors": r.anchors, "zero_row": r.zero_row, "count_unstable": r.count_unstable,
        "count_stable_unstable": r.count_stable_unstable, "det_sign": r.det_sign,
        "moved": r.moved, "verified_gap": r.verified_gap, "tracked": r.tracked, "wide": r.wide,
        "seeded_end": r.seeded_end,
    })
}

/// Writes a little-endian `.npy` file (format version 1.0).
fn write_npy(path: &Path, descr: &str, shape: &[usize], bytes: &[u8]) {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_txt = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_txt}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut f = must(std::fs::File::create(path), "create .npy");
    let mut out = Vec::with_capacity(10 + header.len() + bytes.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(bytes);
    must(f.write_all(&out), "write .npy");
}

fn f64_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn case_export(o: &Options) -> Value {
    let dir = o.dir.join("npy");
    must(std::fs::create_dir_all(&dir), "create export dir");
    let mut rows = Vec::new();
    for &(links, side) in NUMPY_GRIDS.iter().filter(|c| o.wants(c.0)) {
        let side = if o.quick { side / 4 } else { side };
        let k_hi = k_hi_of(links);
        let (b, k) = grid(side, k_hi);
        // A0(b), A1(b) per column, row-major (b, row, col), as linkfish's map builds them.
        let t0 = Instant::now();
        let dim = 2 * links;
        let mut a0 = Vec::with_capacity(side * dim * dim);
        let mut a1 = Vec::with_capacity(side * dim * dim);
        for bv in b.values() {
            let fam = must(
                StiffnessFamily::new(&must(Model::uniform(links, bv, 0.0), "model")),
                "family",
            );
            let m0 = stability::reduce(&fam.jacobian_uniform(0.0));
            let m1 = stability::reduce(&fam.jacobian_uniform(1.0)) - &m0;
            for r in 0..dim {
                for c in 0..dim {
                    a0.push(m0[(r, c)]);
                    a1.push(m1[(r, c)]);
                }
            }
        }
        let build_s = t0.elapsed().as_secs_f64();
        write_npy(
            &dir.join(format!("A0_N{links}.npy")),
            "<f8",
            &[side, dim, dim],
            &f64_bytes(&a0),
        );
        write_npy(
            &dir.join(format!("A1_N{links}.npy")),
            "<f8",
            &[side, dim, dim],
            &f64_bytes(&a1),
        );
        let t1 = Instant::now();
        let m = must(stability_map(links, &b, &k), "stability_map");
        let same_grid_s = t1.elapsed().as_secs_f64();
        let codes: Vec<u8> = m.verdict.iter().map(|v| v.code()).collect();
        write_npy(
            &dir.join(format!("verdict_N{links}.npy")),
            "|u1",
            &[side, side],
            &codes,
        );
        rows.push(json!({
            "links": links, "b": [B_LO, B_HI, side], "k": [0.0, k_hi, side],
            "a0_a1_build_s": build_s, "linkfish_same_grid_s": same_grid_s,
            "files": [format!("A0_N{links}.npy"), format!("A1_N{links}.npy"),
                      format!("verdict_N{links}.npy")],
        }));
    }
    // Spot checks of the verdict for long chains, against LAPACK in bench/baseline.py: the
    // reduced Jacobians and linkfish's verdicts at a few (b, k).
    let mut spots = Vec::new();
    for links in [32usize, 64].into_iter().filter(|&n| o.wants(n)) {
        let n2 = (links * links) as f64;
        let mut mats = Vec::new();
        let mut points = Vec::new();
        for b in [0.2, 0.5] {
            let fam = must(
                StiffnessFamily::new(&must(Model::uniform(links, b, 0.0), "model")),
                "family",
            );
            for k in [n2 / 50.0, n2 / 10.0, n2 / 5.0] {
                let a = stability::reduce(&fam.jacobian_uniform(k));
                let s = must(stability::analyze_reduced(&a), "analyze_reduced");
                for r in 0..a.nrows() {
                    for c in 0..a.ncols() {
                        mats.push(a[(r, c)]);
                    }
                }
                points.push(json!({
                    "b": b, "k": k, "verdict": s.verdict.as_str(), "growth_rate": s.growth_rate,
                    "scale": s.scale,
                }));
            }
        }
        let dim = 2 * links;
        let file = format!("A_spot_N{links}.npy");
        write_npy(
            &dir.join(&file),
            "<f8",
            &[points.len(), dim, dim],
            &f64_bytes(&mats),
        );
        spots.push(json!({ "links": links, "file": file, "points": points }));
    }
    json!({ "export": rows, "spots": spots, "dir": dir })
}

fn boundary_bs(stride: usize) -> Vec<f64> {
    let all = must(Axis::b(B_LO, B_HI, BOUNDARY_B_COUNT), "b axis").values();
    all.into_iter().skip(stride / 2).step_by(stride).collect()
}

fn case_boundaries(o: &Options) -> Value {
    let mut rows = Vec::new();
    for &(links, k_max, stride) in BOUNDARY_CASES.iter().filter(|c| o.wants(c.0)) {
        let stride = if o.quick {
            (stride * 20).min(BOUNDARY_B_COUNT)
        } else {
            stride
        };
        let bs = boundary_bs(stride);
        let reps = if o.quick { Reps::QUICK } else { Reps::SLOW };
        let mut intervals = 0usize;
        let mut per_column: Vec<Vec<[f64; 2]>> = Vec::new();
        let samples = time_it(reps, || {
            intervals = 0;
            per_column.clear();
            for &b in &bs {
                let iv = must(stable_intervals(links, b, k_max), "stable_intervals");
                intervals += iv.len();
                per_column.push(iv);
            }
        });
        let per_b = median(&samples) / bs.len() as f64;
        eprintln!(
            "bench native: boundaries N = {links}: {} values of b, {:.4} s median ({:.2} ms per b)",
            bs.len(),
            median(&samples),
            1e3 * per_b
        );
        // The same 200 values by continuation in b (one call), compared with the per-column
        // search at the columns measured above.
        let count = if o.quick { 20 } else { BOUNDARY_B_COUNT };
        let axis = must(Axis::b(B_LO, B_HI, count), "b axis");
        let creps = if o.quick || links >= 32 {
            Reps::QUICK
        } else {
            Reps::SLOW
        };
        let mut curves = Vec::new();
        let csamples = time_it(creps, || {
            curves = must(boundary_curves(links, &axis, k_max), "boundary_curves");
        });
        let mut worst = 0.0f64;
        let mut mismatched = 0usize;
        for (b, iv) in bs.iter().zip(&per_column) {
            let Some(col) = curves.iter().find(|c| c.b == *b) else {
                continue;
            };
            if col.intervals.len() != iv.len() {
                mismatched += 1;
                continue;
            }
            for (x, y) in col.intervals.iter().flatten().zip(iv.iter().flatten()) {
                if *y > 0.0 {
                    worst = worst.max((x - y).abs() / y);
                }
            }
        }
        let c_intervals: usize = curves.iter().map(|c| c.intervals.len()).sum();
        eprintln!(
            "bench native: boundary curves N = {links}: {count} values of b by continuation, {:.4} s; \
             largest relative difference from the per-column search {worst:.1e}, {mismatched} columns differ in count",
            median(&csamples)
        );
        rows.push(json!({
            "links": links, "k_max": k_max, "b_count": bs.len(), "stride": stride,
            "intervals": intervals, "time": stats(&samples), "per_b_s": per_b,
            "projected_200_s": per_b * BOUNDARY_B_COUNT as f64,
            "continued": { "b_count": count, "time": stats(&csamples), "intervals": c_intervals,
                           "max_rel_diff": worst, "count_mismatches": mismatched },
        }));
    }
    json!({ "boundaries": rows, "b": [B_LO, B_HI, BOUNDARY_B_COUNT] })
}

/// The simulation case of the suite.
fn sim_config() -> SimulationConfig {
    let model = must(Model::uniform(3, 0.2, 0.8), "model");
    must(
        SimulationConfig::new(
            model,
            vec![0.01, -0.02],
            1.0,
            100.0,
            DEFAULT_SAMPLES,
            DEFAULT_RTOL,
        ),
        "simulation config",
    )
}

fn case_sim(o: &Options) -> Value {
    let cfg = sim_config();
    let tr = simulate(&cfg);
    if let Some(e) = &tr.error {
        die(&format!("simulation failed: {e}"));
    }
    let reps = if o.quick { Reps::QUICK } else { Reps::FAST };
    let samples = time_it(reps, || simulate(&cfg).steps);
    // For reference only: the same run at solve_ivp's rtol (and atol = rtol, as linkfish has).
    let loose_cfg = SimulationConfig {
        rtol: 1e-10,
        ..cfg.clone()
    };
    let loose = simulate(&loose_cfg);
    let loose_samples = time_it(reps, || simulate(&loose_cfg).steps);
    // The same run with the Gauss-Legendre integrator.
    let gauss_cfg = must(cfg.clone().with_method(Method::Gauss), "gauss config");
    let gauss = simulate(&gauss_cfg);
    let gauss_samples = time_it(reps, || simulate(&gauss_cfg).steps);
    eprintln!(
        "bench native: simulation N = 3 to t = 100: {:.4} s median, energy error {:.2e}",
        median(&samples),
        tr.energy_drift
    );
    // Data the Python model is checked against: right-hand sides at fixed states.
    let dynamics = Dynamics::with_default_reference(&cfg.model).unwrap();
    let states: Vec<Vec<f64>> = vec![
        vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.01, -0.02],
        vec![0.13, 0.97, -0.21, 0.35, -0.4, 0.3, -0.7],
        vec![-0.5, 1.2, 0.4, -0.9, 0.6, 1.1, 0.8],
        vec![0.02, 0.8, 0.05, 0.07, -0.03, -2.0, 2.5],
    ];
    let checks: Vec<Value> = states
        .iter()
        .map(|x| {
            let mut f = vec![0.0; x.len()];
            must(dynamics.rhs(x, &mut f), "rhs");
            json!({ "x": x, "rhs": f, "kinetic_energy": dynamics.kinetic_energy(x) })
        })
        .collect();
    let check = json!({
        "links": 3, "b": 0.2, "k": 0.8, "theta0": [0.01, -0.02], "t_end": 100.0,
        "samples": DEFAULT_SAMPLES, "rtol": DEFAULT_RTOL,
        "t": tr.t, "kinetic_energy": tr.kinetic_energy, "energy": tr.energy,
        "rhs_checks": checks,
    });
    must(std::fs::create_dir_all(&o.dir), "create dir");
    must(
        std::fs::write(o.dir.join("sim_check.json"), check.to_string()),
        "write sim_check.json",
    );
    json!({ "sim": {
        "links": 3, "b": 0.2, "k": 0.8, "theta0": [0.01, -0.02], "t_end": 100.0,
        "samples": DEFAULT_SAMPLES, "rtol": DEFAULT_RTOL, "atol": DEFAULT_RTOL,
        "time": stats(&samples), "energy_drift": tr.energy_drift, "steps": tr.steps,
        "loose": { "rtol": 1e-10, "atol": 1e-10, "time": stats(&loose_samples),
                   "energy_drift": loose.energy_drift, "steps": loose.steps },
        "gauss": { "rtol": DEFAULT_RTOL, "time": stats(&gauss_samples),
                   "energy_drift": gauss.energy_drift, "steps": gauss.steps },
    }})
}

/// The fitted exponent of `y` against `N` (`ns`) over the rows with `N >= min_n`: the
/// least-squares slope of `ln y` against `ln N`, `NaN` with fewer than two rows.
fn exponent(ns: &[usize], y: &[f64], min_n: usize) -> f64 {
    let (x, y): (Vec<f64>, Vec<f64>) = ns
        .iter()
        .zip(y)
        .filter(|&(&n, _)| n >= min_n)
        .map(|(&n, &y)| (n as f64, y))
        .unzip();
    if x.len() < 2 {
        return f64::NAN;
    }
    loglog_slope(&x, &y)
}

/// Least-squares slope of `ln y` against `ln x`.
fn loglog_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

fn scaling_k(links: usize) -> f64 {
    0.1 * (links * links) as f64
}

fn scaling_kmax(links: usize) -> f64 {
    (0.12 * (links * links) as f64).max(3.0)
}

fn case_scaling(o: &Options) -> Value {
    let b = 0.2;
    let (reps, target) = Reps::per_call(o);
    let mut rows = Vec::new();
    let mut cols: [Vec<f64>; 4] = Default::default();
    let ns: Vec<usize> = if o.quick {
        SCALING_N[..5].to_vec()
    } else {
        SCALING_N.iter().copied().filter(|&n| o.wants(n)).collect()
    };
    for &links in &ns {
        let model = must(Model::uniform(links, b, scaling_k(links)), "model");
        let jac = time_per_call(reps, target, || linearize::jacobian(&model));
        let reduced = stability::reduce(&must(linearize::jacobian(&model), "jacobian"));
        let eig = time_per_call(reps, target, || stability::eigenvalues(&reduced));
        let spec = time_per_call(reps, target, || stability::spectrum(&model));
        let k_max = scaling_kmax(links);
        let iv_reps = if o.quick { Reps::QUICK } else { Reps::SLOW };
        let iv = time_it(iv_reps, || stable_intervals(links, b, k_max));
        let meds = [median(&jac), median(&eig), median(&spec), median(&iv)];
        for (c, m) in cols.iter_mut().zip(meds) {
            c.push(m);
        }
        eprintln!(
            "bench native: scaling N = {links}: jacobian {:.3e} s, eigen {:.3e} s, spectrum {:.3e} s, intervals {:.3e} s",
            meds[0], meds[1], meds[2], meds[3]
        );
        rows.push(json!({
            "links": links, "b": b, "k": scaling_k(links), "k_max": k_max,
            "jacobian": stats(&jac), "eigenvalues": stats(&eig),
            "spectrum": stats(&spec), "intervals": stats(&iv),
        }));
    }
    let names = ["jacobian", "eigenvalues", "spectrum", "intervals"];
    let mut exps = serde_json::Map::new();
    for (name, c) in names.iter().zip(&cols) {
        exps.insert(
            name.to_string(),
            json!({ "all": exponent(&ns, c, 0), "n_ge_8": exponent(&ns, c, 8) }),
        );
    }
    json!({ "scaling": { "rows": rows, "exponents": exps } })
}

/// Seconds per right-hand side of both formulations against N, and the fitted exponents.
fn case_rhs(o: &Options) -> Value {
    let (reps, target) = Reps::per_call(o);
    let ns: Vec<usize> = RHS_N.iter().copied().filter(|&n| o.wants(n)).collect();
    let (mut fast_t, mut dense_t) = (Vec::new(), Vec::new());
    let mut rows = Vec::new();
    for &links in &ns {
        let model = must(Model::uniform(links, 0.2, scaling_k(links)), "model");
        let fast = Articulated::with_default_reference(&model);
        let dense = Dynamics::with_default_reference(&model).unwrap();
        // A bent, moving state (not the equilibrium).
        let mut x = vec![0.0; fast.chain().state_dim()];
        x[1] = 1.0;
        for (i, v) in x.iter_mut().enumerate().skip(3) {
            *v = 0.01 * ((i as f64) * 0.7).sin();
        }
        let mut f = vec![0.0; x.len()];
        let mut ws = fast.workspace();
        let tf = time_per_call(reps, target, || fast.rhs(&x, &mut f, &mut ws).is_ok());
        let td = time_per_call(reps, target, || dense.rhs(&x, &mut f).is_ok());
        eprintln!(
            "bench native: rhs N = {links}: articulated {:.3e} s, dense {:.3e} s",
            median(&tf),
            median(&td)
        );
        fast_t.push(median(&tf));
        dense_t.push(median(&td));
        rows.push(json!({ "links": links, "articulated": stats(&tf), "dense": stats(&td) }));
    }
    let fit = |y: &[f64], min_n| exponent(&ns, y, min_n);
    json!({ "rhs": { "rows": rows, "b": 0.2, "k": "0.1 N^2",
        "exponents": {
            "articulated": { "all": fit(&fast_t, 0), "n_ge_8": fit(&fast_t, 8) },
            "dense": { "all": fit(&dense_t, 0), "n_ge_8": fit(&dense_t, 8) },
        } } })
}

/// The long-chain run of the targets: N = 64, b = 0.2, k = 330 (stable window at b = 0.2:
/// about [287, 452]), theta0 = 0.001 at every joint, to t = 50 with 2001 samples (the page's
/// density of 40 per unit time), with both integrators.
pub fn long_config() -> SimulationConfig {
    let model = must(Model::uniform(64, 0.2, 330.0), "model");
    must(
        SimulationConfig::new(model, vec![0.001; 63], 1.0, 50.0, 2001, DEFAULT_RTOL),
        "long config",
    )
}

fn case_long(o: &Options) -> Value {
    let mut rows = Vec::new();
    for method in [Method::Dop853, Method::Gauss] {
        let cfg = must(long_config().with_method(method), "long config");
        let reps = if o.quick {
            Reps::QUICK
        } else {
            Reps::exactly(3)
        };
        let tr = simulate(&cfg);
        let samples = time_it(reps, || simulate(&cfg).steps);
        eprintln!(
            "bench native: N = 64 run to t = 50, {}: {:.3} s median, {} steps, energy error {:.2e}",
            method.as_str(),
            median(&samples),
            tr.steps,
            tr.energy_drift
        );
        rows.push(json!({
            "method": method.as_str(), "time": stats(&samples), "steps": tr.steps,
            "energy_drift": tr.energy_drift, "momentum_drift": tr.momentum_drift,
            "error": tr.error.as_ref().map(|e| e.to_string()),
        }));
    }
    json!({ "long": { "links": 64, "b": 0.2, "k": 330.0, "theta0": 0.001, "t_end": 50.0,
                      "samples": 2001, "rtol": DEFAULT_RTOL, "rows": rows } })
}

/// The coupled model's gap in every case below (the page's default when coupled is chosen).
const COUPLED_GAP: f64 = 0.1;
/// The map's b range for the coupled maps (the page's when coupled is chosen).
const COUPLED_B: (f64, f64) = (0.1, 1.5);

fn coupled_fluid(gap: f64) -> Fluid {
    Fluid {
        hydro: Hydro::Coupled,
        gap,
    }
}

fn case_coupled(o: &Options) -> Value {
    let reps = if o.quick { Reps::QUICK } else { Reps::SLOW };
    // 1. One added-mass evaluation at a bent configuration (a new LU each call: the two angle
    //    sets alternate, so the solver's cache of the last factorisation never hits).
    let mut evals = Vec::new();
    for (links, theta) in [(2, vec![0.1]), (3, vec![0.1, -0.2])] {
        if !o.wants(links) {
            continue;
        }
        let (b, gap) = (0.2, COUPLED_GAP);
        let build = time_it(reps, || {
            must(CoupledAddedMass::new(links, b, gap), "solver")
        });
        let solver = must(CoupledAddedMass::new(links, b, gap), "solver");
        let res = solver.resolution();
        let other: Vec<f64> = theta.iter().map(|t| t + 1e-3).collect();
        let mut flip = false;
        let t = time_per_call(reps, if o.quick { 0.01 } else { 0.3 }, || {
            flip = !flip;
            must(
                solver.added_mass_at(if flip { &theta } else { &other }),
                "added mass",
            )
        });
        let fine_points = (res.points * 3 / 2).div_ceil(2) * 2;
        let fine = must(
            CoupledAddedMass::with_resolution(
                links,
                b,
                gap,
                must(Resolution::new(fine_points, res.beta), "resolution"),
            ),
            "fine solver",
        );
        let exact = must(fine.added_mass_at(&theta), "fine added mass");
        let m = must(solver.added_mass_at(&theta), "added mass");
        let error = (&m - &exact).amax() / exact.amax();
        eprintln!(
            "bench native: coupled added mass N = {links}: {:.3e} s per evaluation (P = {}), error {error:.1e}",
            median(&t),
            res.points
        );
        evals.push(json!({ "links": links, "b": b, "gap": gap, "theta": theta,
            "points": res.points, "beta": res.beta, "time": stats(&t), "build": stats(&build),
            "error": error, "reference_points": fine_points }));
    }
    // 2. One map column: the linearisation at theta = 0 (one mesh, one LU split by the
    //    reflection, a hyper-dual solve per pair of joints up to the chain's reversal: 1 for
    //    N = 2, 2 for N = 3), against b.
    let mut columns = Vec::new();
    for links in [2, 3].into_iter().filter(|&n| o.wants(n)) {
        for b in [0.05, 0.1, 0.2, 0.5, 1.0, 1.5] {
            let t = time_it(reps, || {
                must(
                    PolynomialColumn::with_fluid(links, b, coupled_fluid(COUPLED_GAP)),
                    "column",
                )
            });
            let points = Resolution::auto(b, COUPLED_GAP).points;
            eprintln!(
                "bench native: coupled column N = {links}, b = {b}: {:.3e} s (P = {points})",
                median(&t)
            );
            columns.push(json!({ "links": links, "b": b, "points": points, "time": stats(&t) }));
        }
    }
    // 3. The 256 x 256 maps of the targets.
    let side = if o.quick { 32 } else { 256 };
    let mut maps = Vec::new();
    for (links, k_hi) in [(2, 2.0), (3, 3.0)] {
        if !o.wants(links) {
            continue;
        }
        let b = must(Axis::b(COUPLED_B.0, COUPLED_B.1, side), "b axis");
        let k = must(Axis::k(0.0, k_hi, side), "k axis");
        let t = time_it(reps, || {
            must(
                stability_map_in(links, &b, &k, coupled_fluid(COUPLED_GAP)),
                "coupled map",
            )
        });
        let m = must(
            stability_map_in(links, &b, &k, coupled_fluid(COUPLED_GAP)),
            "coupled map",
        );
        let stable = m.verdict.iter().filter(|v| v.is_stable()).count();
        eprintln!(
            "bench native: coupled map N = {links}, {side} x {side}: {:.3} s median, {stable} stable cells",
            median(&t)
        );
        maps.push(
            json!({ "links": links, "side": side, "b": [COUPLED_B.0, COUPLED_B.1],
            "k": [0.0, k_hi], "gap": COUPLED_GAP, "time": stats(&t), "stable": stable }),
        );
    }
    // 4. The coupled runs of Figs. 4 and 6 (the interpolant's construction included).
    let mut runs = Vec::new();
    for (links, k, theta0, t_end) in [
        (2, 0.3, vec![0.001], 50.0),
        (3, 0.8, vec![0.01, -0.02], 100.0),
    ] {
        if !o.wants(links) {
            continue;
        }
        let model = must(
            must(Model::uniform(links, 0.2, k), "model").with_fluid(coupled_fluid(COUPLED_GAP)),
            "coupled model",
        );
        let t_end = if o.quick { t_end / 10.0 } else { t_end };
        let cfg = must(
            SimulationConfig::new(
                model,
                theta0.clone(),
                1.0,
                t_end,
                DEFAULT_SAMPLES,
                DEFAULT_RTOL,
            ),
            "coupled run",
        );
        let mut tr = None;
        let t = time_it(Reps::exactly(1), || tr = Some(simulate(&cfg)));
        let tr = tr.unwrap_or_else(|| simulate(&cfg));
        let theta_max = tr
            .theta
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        eprintln!(
            "bench native: coupled run N = {links}, k = {k} to t = {t_end}: {:.3} s, {} steps, energy error {:.1e}",
            median(&t),
            tr.steps,
            tr.energy_drift
        );
        runs.push(
            json!({ "links": links, "b": 0.2, "k": k, "theta0": theta0, "t_end": t_end,
            "gap": COUPLED_GAP, "time": stats(&t), "steps": tr.steps,
            "energy_drift": tr.energy_drift, "theta_max": theta_max,
            "error": tr.error.as_ref().map(|e| e.to_string()) }),
        );
    }
    json!({ "coupled": { "evaluations": evals, "columns": columns, "maps": maps, "runs": runs } })
}

fn main() {
    let o = parse_args();
    let v = match o.case.as_str() {
        "maps" => case_maps(&o),
        "export" => case_export(&o),
        "boundaries" => case_boundaries(&o),
        "sim" => case_sim(&o),
        "scaling" => case_scaling(&o),
        "rhs" => case_rhs(&o),
        "long" => case_long(&o),
        "coupled" => case_coupled(&o),
        other => die(&format!("unknown case {other}")),
    };
    let text = serde_json::to_string_pretty(&v).unwrap_or_default();
    match &o.out {
        Some(p) => must(std::fs::write(p, text + "\n"), "write --out"),
        None => println!("{text}"),
    }
}
