//! `linkfish figures --out DIR`: every figure and the table of Jing & Kanso, "Stability of a
//! submerged deformable body" (ASME DETC2009-86911), recomputed by the core and written into
//! `DIR`. Each SVG has the data it plots beside it as CSV with the same base name:
//!
//! | file | content |
//! |---|---|
//! | `fig2.svg`, `fig2.csv` | non-zero eigenvalues against `k`, two links, `b = 0.2` |
//! | `fig3.svg`, `fig3.csv`, `fig3_boundaries.csv` | stability map in the `(b, k)` plane, two links |
//! | `fig4a.svg`, `fig4a.csv` | kinetic energy against time, two links, `k = 0.2, 0.4, 0.6` |
//! | `fig4b.svg`, `fig4b.csv` | snapshots of those runs at `t = 0, T/3, 2T/3, T` |
//! | `fig5.svg`, `fig5.csv`, `fig5_boundaries.csv` | stability map, three links |
//! | `fig6a.svg`, `fig6a.csv` | kinetic energy, three links, `k = 0.4, 0.8, 1.2` |
//! | `fig6b.svg`, `fig6b.csv` | snapshots of those runs |
//! | `table1.md` | the paper's Table 1: rigid ellipse, two and three links |
//! | `limit.svg`, `limit.csv` | the stable `(b, kappa)` region for N = 2 ... 32 and the beam model |
//! | `limit_ladder.csv` | the ladder's window ends at b = 0.1, 0.2, 0.4, 0.6, N up to 64 |
//! | `table2.md` | the window as N -> infinity: extrapolation, beam, where the region closes |
//!
//! On success the only output is one JSON array on stdout, one object
//! `{"file", "bytes", "summary"}` per file written, in the order above.
//!
//! Plots use Okabe and Ito's colour-blind-safe palette; every map region also has its own
//! legend entry, and boundary curves (ends of stable intervals located by root-finding,
//! [`linkfish::map::boundary_curves`]) are drawn over the grid of verdicts.

mod eigen;
pub(crate) mod limit;
mod maps;
mod runs;
mod style;
mod table;

pub(crate) use eigen::*;
pub(crate) use maps::*;
pub(crate) use runs::*;
pub(crate) use style::{
    Area, BLUE, Chart, GREY, Grid, Plot, RUN_COLOURS, SKY_BLUE, TICK_SIZE, TITLE_SIZE, VERMILLION,
    body_reach, centred_chart, draw_axes, draw_body, draw_legend, font, min_max, ranked_lines, rgb,
    svg, verdict_colour, verdict_hue,
};
pub(crate) use table::*;

pub(crate) use crate::Failure;
use clap::Args;
use linkfish::boundary;
use linkfish::kinematics::{Landmarks, SEMI_MAJOR};
use linkfish::map::{self, Axis, BoundaryColumn, StabilityMap};
use linkfish::output::MapStats;
use linkfish::paper::{self, FIG4, FIG6, RunSet};
use linkfish::simulate::{self, DEFAULT_RTOL, SimulationConfig, Trajectory};
use linkfish::stability::{self, Spectrum, Verdict};
use linkfish::{Error, Model};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Writes every figure of the paper (SVG, with the plotted data as CSV of the same base name)
/// and its Table 1 (Markdown) into a directory. Prints one JSON array on stdout, an object
/// {"file", "bytes", "summary"} per file written, and nothing else.
#[derive(Args, Debug)]
#[command(
    after_help = "Writes fig2, fig3 (+ fig3_boundaries.csv), fig4a, fig4b, fig5 \
(+ fig5_boundaries.csv), fig6a and fig6b, each as .svg with its data as .csv, table1.md, \
then the continuum limit: limit.svg, limit.csv, limit_ladder.csv and table2.md; \
files of these names already in DIR are replaced. Output: on success, stdout carries one JSON \
array with an object {\"file\", \"bytes\", \"summary\"} per file written, and nothing else \
is printed. An unusable DIR exits with status 2 and one error line on stderr."
)]
pub struct FiguresArgs {
    /// Directory to write into (created if missing)
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Aspect ratio of the paper's eigenvalue plot and runs.
const PAPER_B: f64 = paper::B;
/// Samples between snapshots: `3 SNAPSHOT_STRIDE + 1` samples, so that the snapshots at
/// `t = 0, T/3, 2T/3, T` ([`Trajectory::snapshot_indices`]) are samples.
pub(crate) const SNAPSHOT_STRIDE: usize = 400;

/// The centroid of the link centres of one pose of the chain ([`Landmarks`]).
pub(crate) fn centroid(poses: &[[f64; 3]]) -> (f64, f64) {
    let [x, y] = Landmarks::of(poses, 0.0).centroid;
    (x, y)
}

/// One nonlinear run with its linear verdict.
pub(crate) struct Run {
    pub(crate) k: f64,
    pub(crate) verdict: Verdict,
    pub(crate) trajectory: Trajectory,
}

impl Run {
    /// The run of `model` (uniform stiffness `k`, or the mean of its joints') from `theta0` at
    /// `speed` up to `t_end`, with the snapshots among its samples, and its linear verdict.
    pub(crate) fn new(
        k: f64,
        model: Model,
        theta0: Vec<f64>,
        speed: f64,
        t_end: f64,
    ) -> Result<Run, Failure> {
        let verdict = stability::spectrum(&model)?.verdict;
        let samples = 3 * SNAPSHOT_STRIDE + 1;
        let cfg = SimulationConfig::new(model, theta0, speed, t_end, samples, DEFAULT_RTOL)?;
        let trajectory = simulate::simulate(&cfg);
        Ok(Run {
            k,
            verdict,
            trajectory,
        })
    }

    fn label(&self) -> String {
        format!("k = {} ({})", self.k, self.verdict.as_str())
    }
}

/// Files written so far, as the JSON objects printed at the end.
pub(crate) struct Output {
    dir: PathBuf,
    files: Vec<Value>,
}

impl Output {
    fn write(&mut self, name: &str, content: &str, summary: String) -> Result<(), Failure> {
        let path = self.dir.join(name);
        std::fs::write(&path, content)
            .map_err(|e| Failure::internal(format!("cannot write {}: {e}", path.display())))?;
        self.files
            .push(json!({"file": name, "bytes": content.len(), "summary": summary}));
        Ok(())
    }
}

/// Computes and writes every figure and the table into `args.out`; returns the JSON list.
pub fn run(args: &FiguresArgs) -> Result<String, Failure> {
    prepare(&args.out)?;
    let mut out = Output {
        dir: args.out.clone(),
        files: Vec::new(),
    };
    figure_2(&mut out)?;
    let two = stability_figure(&mut out, 3, 2, paper::MAP_K_RANGE[1], &FIG4)?;
    run_figures(&mut out, &FIG4)?;
    let three = stability_figure(&mut out, 5, 3, paper::MAP_K_MAX_THREE, &FIG6)?;
    run_figures(&mut out, &FIG6)?;
    table_1(&mut out, &[two, three])?;
    limit::limit_figures(&mut out)?;
    Ok(Value::Array(out.files).to_string())
}

fn prepare(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| {
        Failure::input(format!(
            "out: '{}' must be a directory that exists or can be created ({e})",
            dir.display()
        ))
    })
}

/// A number for CSV, as every CSV of linkfish writes it.
pub(crate) use linkfish::output::csv_number as num;

/// Numbers for display, `a, b, c`.
pub(crate) fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(f64::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Appends the intervals of boundary columns to a CSV, one row `b,{tag}lo,hi` an interval.
pub(crate) fn interval_rows(csv: &mut String, cols: &[BoundaryColumn], tag: &str) {
    for c in cols {
        for iv in &c.intervals {
            let _ = writeln!(csv, "{},{tag}{},{}", num(c.b), num(iv[0]), num(iv[1]));
        }
    }
}

/// Intervals for display, `[lo, hi], ...` with `decimals` decimals, or `none`.
pub(crate) fn intervals_text(ivs: &[[f64; 2]], decimals: usize) -> String {
    if ivs.is_empty() {
        return "none".into();
    }
    let interval = |[lo, hi]: &[f64; 2]| format!("[{lo:.decimals$}, {hi:.decimals$}]");
    ivs.iter().map(interval).collect::<Vec<_>>().join(", ")
}
