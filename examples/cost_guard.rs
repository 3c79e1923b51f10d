//! The figures behind the cost guard of maps (`map::check_map_cost`, RELIABILITY.md section 3):
//! `cargo run --release --example cost_guard [dense|maps|all] [--links N]`. It prints, natively
//! and on one thread, the time of one dense eigen-solve of a map cell (`KLine::judge`, and
//! `KLine::spectrum` as the sweep's anchors take it) and of one shifted factorisation of the
//! quadratic pencil with eight solves (what one refinement of a tracked eigenvalue costs at
//! most per factorisation), then the time of swept maps on a few grids against the time every
//! cell dense would take. It measures and asserts nothing; run it on a quiet machine and note
//! the load.

use linkfish::boundary::KLine;
use linkfish::map::{Axis, EIGEN_COST_BUDGET, dense_solve_cost, stability_map_with_stats};
use linkfish::pencil::AffinePencil;
use linkfish::state::default_k_range;
use nalgebra::{Complex, DVector};
use std::hint::black_box;
use std::time::Instant;

fn seconds<T>(reps: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        for _ in 0..reps {
            black_box(f());
        }
        best = best.min(t.elapsed().as_secs_f64() / reps as f64);
    }
    best
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// Seconds of one `judge`, one `spectrum` and one factorisation with eight solves at `links`
/// links (b = 0.2, k over the page's default range).
fn dense(links: usize) -> (f64, f64, f64) {
    let line = KLine::new(links, 0.2).expect("k-line");
    let k_hi = default_k_range(links)[1];
    let ks: Vec<f64> = (1..=8).map(|i| k_hi * i as f64 / 8.0).collect();
    let reps = (2_000_000 / (links * links * links)).clamp(1, 200);
    let judge = seconds(reps, || {
        ks.iter()
            .map(|&k| line.judge(k).expect("judge").1)
            .sum::<f64>()
    }) / ks.len() as f64;
    let spectrum = seconds(reps, || {
        ks.iter()
            .map(|&k| line.spectrum(k).expect("spectrum").growth_rate)
            .sum::<f64>()
    }) / ks.len() as f64;
    let family = AffinePencil::of_reduced(&line.reduced_jacobian(0.0), &line.reduced_jacobian(1.0))
        .expect("pencil");
    let pencil = family.at(0.5 * k_hi);
    let x = DVector::from_fn(pencil.dim(), |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.0));
    let factor = seconds(reps, || {
        let lu = pencil.factor(Complex::new(0.01, 1.0));
        let mut y = x.clone();
        for _ in 0..8 {
            y = lu.solve(&y).unwrap_or_else(|| x.clone());
            y.unscale_mut(y.norm());
            y = pencil.apply(&y);
        }
        y[0]
    });
    (judge, spectrum, factor)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let what = args
        .iter()
        .find(|a| !a.starts_with("--") && a.parse::<usize>().is_err())
        .cloned()
        .unwrap_or_else(|| "all".into());
    let only: Option<usize> = args
        .iter()
        .position(|a| a == "--links")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok());
    let wants = |n: usize| only.is_none_or(|m| m == n);
    if what == "dense" || what == "all" {
        println!("# dense eigen-solve per cell (b = 0.2), load {}", load());
        println!("N\tjudge\tspectrum\tfactor+8 solves\tjudge / cost unit (s)");
        for n in [4, 8, 16, 32, 64, 128].into_iter().filter(|&n| wants(n)) {
            let (j, s, f) = dense(n);
            println!(
                "{n}\t{:.3e}\t{:.3e}\t{:.3e}\t{:.3e}",
                j,
                s,
                f,
                j / dense_solve_cost(n)
            );
        }
    }
    if what == "setup" || what == "all" {
        println!("# one column's setup (KLine::new), load {}", load());
        println!("N\tsetup (s)\tsetup / judge");
        for n in [4, 8, 16, 32, 64, 128].into_iter().filter(|&n| wants(n)) {
            let (t_judge, _, _) = dense(n);
            let reps = (200_000 / (n * n * n)).clamp(1, 50);
            let t = seconds(reps, || KLine::new(n, 0.3).expect("k-line"));
            println!("{n}\t{t:.3e}\t{:.2}", t / t_judge);
        }
    }
    if what == "maps" || what == "all" {
        println!("# swept maps, load {}", load());
        println!("N\tgrid\tcells\tdense cells\ttime (s)\tevery cell dense (s)\tratio");
        for n in [16, 32, 64].into_iter().filter(|&n| wants(n)) {
            let (t_judge, _, _) = dense(n);
            let bench_k = match n {
                16 => (30.0, 256),
                32 => (120.0, 64),
                _ => (480.0, 32),
            };
            let page_k = default_k_range(n)[1];
            // Below every stable window: k up to half the smallest lower end over b in
            // [0.05, 0.9] (every cell unstable, checked below).
            let low_k = 0.5 * linkfish::limit::k_ref(n);
            let mut grids: Vec<(&str, f64, f64, usize, f64, f64, usize)> = vec![
                ("bench", 0.01, 1.5, bench_k.1, 0.0, bench_k.0, bench_k.1),
                ("page", 0.01, 1.5, 129, 0.0, page_k, 128),
                ("unstable", 0.05, 0.9, 32, low_k / 128.0, low_k, 128),
                ("one row", 0.05, 0.9, 256, 0.5 * page_k, 0.5 * page_k, 1),
                ("two rows", 0.05, 0.9, 256, 0.25 * page_k, 0.5 * page_k, 2),
            ];
            for rows in [5, 9, 17, 33] {
                grids.push((
                    "unstable",
                    0.05,
                    0.9,
                    4096 / rows / 8,
                    low_k / 8.0,
                    low_k,
                    rows,
                ));
                grids.push(("page k", 0.05, 0.9, 4096 / rows / 8, 0.0, page_k, rows));
            }
            for (name, b0, b1, nb, k0, k1, nk) in grids {
                let b = Axis::b(b0, b1, nb).expect("b axis");
                let k = Axis::k(k0, k1, nk).expect("k axis");
                // One call per column: the guard of the whole grid is what is measured.
                let t = Instant::now();
                let mut stats = linkfish::map::SweepStats::default();
                let mut stable = 0;
                for i in 0..nb {
                    let col = Axis::b(b.value(i), b.value(i), 1).expect("column");
                    let (m, s) = stability_map_with_stats(n, &col, &k).expect("map");
                    stable += m.verdict.iter().filter(|v| v.is_stable()).count();
                    stats.add(s);
                }
                let time = t.elapsed().as_secs_f64();
                let cells = nb * nk;
                let all_dense = cells as f64 * t_judge;
                println!(
                    "{n}\t{name} {nb}x{nk} b [{b0}, {b1}] k [{k0:.4}, {k1:.4}] ({stable} stable)\t{cells}\t{}\t{time:.3}\t{all_dense:.3}\t{:.3}",
                    stats.dense,
                    time / all_dense
                );
            }
        }
        println!(
            "# budget {EIGEN_COST_BUDGET:.3e} cost units; load {}",
            load()
        );
    }
}
