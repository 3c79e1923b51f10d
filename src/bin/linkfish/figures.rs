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

pub(crate) mod limit;

use clap::Args;
use linkfish::boundary;
use linkfish::kinematics::SEMI_MAJOR;
use linkfish::map::{self, Axis, BoundaryColumn, StabilityMap};
use linkfish::paper::{self, FIG4, FIG6, RunSet};
use linkfish::simulate::{self, DEFAULT_RTOL, SimulationConfig, Trajectory};
use linkfish::stability::{self, Verdict};
use linkfish::{Error, Model};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use serde_json::{Value, json};
use std::fmt::{self, Write as _};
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

/// Why `linkfish figures` failed, with the exit status the CLI should use.
#[derive(Debug)]
pub struct FiguresError {
    status: u8,
    message: String,
}

impl FiguresError {
    /// Exit status: 2 when the output directory cannot be used, 1 for any other failure.
    pub fn status(&self) -> u8 {
        self.status
    }

    pub(crate) fn internal(message: impl Into<String>) -> Self {
        FiguresError {
            status: 1,
            message: message.into(),
        }
    }
}

impl FiguresError {
    /// A failure of the user's input (exit status 2).
    pub(crate) fn input(message: impl Into<String>) -> Self {
        FiguresError {
            status: 2,
            message: message.into(),
        }
    }
}

impl fmt::Display for FiguresError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<Error> for FiguresError {
    fn from(e: Error) -> Self {
        FiguresError::internal(e.to_string())
    }
}

/// The result of drawing one plot.
pub(crate) type Plot = Result<(), Box<dyn std::error::Error>>;
/// A drawing area of the SVG backend.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

// Okabe and Ito's palette, safe for the common colour-vision deficiencies.
pub(crate) const BLUE: RGBColor = RGBColor(0, 114, 178);
pub(crate) const ORANGE: RGBColor = RGBColor(230, 159, 0);
pub(crate) const VERMILLION: RGBColor = RGBColor(213, 94, 0);
pub(crate) const BLUISH_GREEN: RGBColor = RGBColor(0, 158, 115);
pub(crate) const SKY_BLUE: RGBColor = RGBColor(86, 180, 233);
pub(crate) const REDDISH_PURPLE: RGBColor = RGBColor(204, 121, 167);
pub(crate) const GREY: RGBColor = RGBColor(120, 120, 120);

const FONT: &str = "sans-serif";
pub(crate) const TITLE_SIZE: u32 = 20;
pub(crate) const LABEL_SIZE: u32 = 16;
pub(crate) const TICK_SIZE: u32 = 13;

/// Aspect ratio of the paper's eigenvalue plot and runs.
const PAPER_B: f64 = paper::B;
/// Fig. 2: `k = i / FIG2_DIVISIONS` for `i = FIG2_FIRST..=FIG2_DIVISIONS` (0.01 to 1).
const FIG2_DIVISIONS: usize = 300;
const FIG2_FIRST: usize = 3;
/// Maps: `b` in `(0, MAP_B_MAX]`, cells centred on an even grid (so `b = 1`, the circle,
/// is never a cell centre).
const MAP_B_MAX: f64 = 1.5;
const MAP_B_CELLS: usize = 120;
const MAP_K_CELLS: usize = 100;
/// Boundary curves: this many `b` values over `(0, MAP_B_MAX]` (cell centres, as for the map).
const BOUNDARY_POINTS: usize = 300;
/// Table 1: stable intervals at this many `b` values from `B_MIN` to `1 - B_MIN`.
const TABLE_B_POINTS: usize = 400;
/// Snapshots at `t = 0, T/3, 2T/3, T` must be samples: `3 SNAPSHOT_STRIDE + 1` samples.
pub(crate) const SNAPSHOT_STRIDE: usize = 400;
/// Points of each ellipse outline polygon.
pub(crate) const ELLIPSE_POINTS: usize = 72;

/// Line colours of the three runs of a set (low, middle, high `k`).
const RUN_COLOURS: [RGBColor; 3] = [VERMILLION, BLUE, BLUISH_GREEN];

/// One nonlinear run with its linear verdict.
pub(crate) struct Run {
    pub(crate) k: f64,
    pub(crate) verdict: Verdict,
    pub(crate) trajectory: Trajectory,
}

impl Run {
    /// `(max KE - min KE) / KE(0)`.
    fn ke_variation(&self) -> f64 {
        let ke = &self.trajectory.kinetic_energy;
        let (lo, hi) = min_max(ke.iter().copied());
        (hi - lo) / ke[0]
    }

    fn label(&self) -> String {
        format!("k = {} ({})", self.k, self.verdict.as_str())
    }
}

/// Files written so far, as the JSON objects printed at the end.
struct Output {
    dir: PathBuf,
    files: Vec<Value>,
}

impl Output {
    fn write(&mut self, name: &str, content: &str, summary: String) -> Result<(), FiguresError> {
        let path = self.dir.join(name);
        std::fs::write(&path, content)
            .map_err(|e| FiguresError::internal(format!("cannot write {}: {e}", path.display())))?;
        self.files
            .push(json!({"file": name, "bytes": content.len(), "summary": summary}));
        Ok(())
    }
}

/// Computes and writes every figure and the table into `args.out`; returns the JSON list.
pub fn run(args: &FiguresArgs) -> Result<String, FiguresError> {
    prepare(&args.out)?;
    let mut out = Output {
        dir: args.out.clone(),
        files: Vec::new(),
    };
    figure_2(&mut out)?;
    let two = stability_figure(&mut out, "fig3", 2, paper::MAP_K_RANGE[1], &FIG4)?;
    run_figures(&mut out, &FIG4)?;
    let three = stability_figure(&mut out, "fig5", 3, paper::MAP_K_MAX_THREE, &FIG6)?;
    run_figures(&mut out, &FIG6)?;
    table_1(&mut out, &[two, three])?;
    limit::limit_figures(&mut out)?;
    Ok(Value::Array(out.files).to_string())
}

fn prepare(dir: &Path) -> Result<(), FiguresError> {
    std::fs::create_dir_all(dir).map_err(|e| FiguresError {
        status: 2,
        message: format!(
            "out: '{}' must be a directory that exists or can be created ({e})",
            dir.display()
        ),
    })
}

pub(crate) fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// A number for CSV: rounded to 12 significant digits (far below every quantity's accuracy
/// but the grid coordinates'), then printed in the shortest form that reads back the same.
pub(crate) fn num(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{}", if v == 0.0 { 0.0 } else { v });
    }
    let rounded: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    format!("{rounded}")
}

/// A tick label with `decimals` decimals, never `-0.0`.
pub(crate) fn tick(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// An interval for display.
fn interval(iv: &[f64; 2]) -> String {
    format!("[{:.4}, {:.4}]", iv[0], iv[1])
}

pub(crate) fn intervals_text(ivs: &[[f64; 2]]) -> String {
    if ivs.is_empty() {
        "none".into()
    } else {
        ivs.iter().map(interval).collect::<Vec<_>>().join(", ")
    }
}

/// Renders an SVG of `size` pixels on a white background.
pub(crate) fn svg(
    size: (u32, u32),
    draw: impl FnOnce(&Area) -> Plot,
) -> Result<String, FiguresError> {
    let mut buf = String::new();
    let result: Plot = (|| {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
        Ok(())
    })();
    result.map_err(|e| FiguresError::internal(format!("drawing failed: {e}")))?;
    Ok(buf)
}

pub(crate) fn font(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().into()
}

// ---------------------------------------------------------------------------------------------
// Fig. 2: eigenvalues against k.

/// The non-zero eigenvalues `[re, im]` of steady swimming (the structural zero removed).
pub(crate) fn nonzero_eigenvalues(s: &stability::Spectrum) -> Vec<[f64; 2]> {
    let mut ev: Vec<[f64; 2]> = s.eigenvalues.iter().map(|z| [z.re, z.im]).collect();
    if let Some(i) = ev.iter().position(|z| z[0] == 0.0 && z[1] == 0.0) {
        ev.remove(i);
    }
    ev
}

fn figure_2(out: &mut Output) -> Result<(), FiguresError> {
    let links = 2;
    let ks: Vec<f64> = (FIG2_FIRST..=FIG2_DIVISIONS)
        .map(|i| i as f64 / FIG2_DIVISIONS as f64)
        .collect();
    let mut rows = Vec::with_capacity(ks.len());
    for &k in &ks {
        let s = stability::spectrum(&Model::uniform(links, PAPER_B, k)?)?;
        rows.push((k, s.verdict, s.growth_rate, nonzero_eigenvalues(&s)));
    }
    let k_max = ks[ks.len() - 1];
    let window = boundary::stable_intervals(links, PAPER_B, k_max)?;

    let count = rows[0].3.len();
    let mut csv = String::from("k,verdict,growth_rate");
    for j in 1..=count {
        let _ = write!(csv, ",re{j},im{j}");
    }
    csv.push('\n');
    for (k, v, g, ev) in &rows {
        let _ = write!(csv, "{},{},{}", num(*k), v.as_str(), num(*g));
        for z in ev {
            let _ = write!(csv, ",{},{}", num(z[0]), num(z[1]));
        }
        csv.push('\n');
    }

    // Sorted real (and imaginary) parts are continuous in k (order statistics of continuous
    // functions), so each rank is drawn as one line.
    let ranked = |part: usize| -> Vec<Vec<(f64, f64)>> {
        let mut lines = vec![Vec::with_capacity(rows.len()); count];
        for (k, _, _, ev) in &rows {
            let mut vals: Vec<f64> = ev.iter().map(|z| z[part]).collect();
            vals.sort_by(|a, b| b.total_cmp(a));
            for (line, v) in lines.iter_mut().zip(vals) {
                line.push((*k, v));
            }
        }
        lines
    };
    let (re_lines, im_lines) = (ranked(0), ranked(1));
    let window_label = format!("stable window {}", intervals_text(&window));
    let doc = svg((900, 760), |root| {
        let root = root.titled(
            "Fig. 2: two links, b = 0.2: non-zero eigenvalues of the linearisation",
            font(TITLE_SIZE),
        )?;
        let (top, bottom) = root.split_vertically(355);
        for (area, lines, name, colour, xdesc, legend_at) in [
            (
                &top,
                &re_lines,
                "Re(λ)",
                BLUE,
                "",
                SeriesLabelPosition::UpperRight,
            ),
            (
                &bottom,
                &im_lines,
                "Im(λ)",
                VERMILLION,
                "k (joint stiffness, paper units)",
                SeriesLabelPosition::UpperLeft,
            ),
        ] {
            let (_, hi) = min_max(lines.iter().flatten().map(|p| p.1.abs()));
            let y = 1.1 * hi.max(1e-3);
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(if xdesc.is_empty() { 30 } else { 48 })
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..1.0, -y..y)?;
            chart
                .configure_mesh()
                .x_desc(xdesc)
                .y_desc(name)
                .label_style(font(TICK_SIZE))
                .axis_desc_style(font(LABEL_SIZE))
                .x_label_formatter(&|v| tick(*v, 1))
                .y_label_formatter(&|v| tick(*v, 1))
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(BLACK.mix(0.08))
                .draw()?;
            for iv in &window {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(iv[0], -y), (iv[1], y)],
                        SKY_BLUE.mix(0.25).filled(),
                    )))?
                    .label(window_label.clone())
                    .legend(|(x, y)| {
                        Rectangle::new([(x, y - 6), (x + 18, y + 6)], SKY_BLUE.mix(0.25).filled())
                    });
            }
            for (i, line) in lines.iter().enumerate() {
                let s = chart.draw_series(LineSeries::new(
                    line.iter().copied(),
                    colour.stroke_width(2),
                ))?;
                if i == 0 {
                    s.label(format!("{name} of the {count} non-zero eigenvalues"))
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                        });
                }
            }
            let marks = FIG4
                .ks
                .map(|k| DashedPathElement::new(vec![(k, -y), (k, y)], 5, 4, GREY.stroke_width(1)));
            chart
                .draw_series(marks)?
                .label("k = 0.2, 0.4, 0.6 (the paper's runs)")
                .legend(|(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 18, y)], 5, 4, GREY.stroke_width(1))
                });
            chart
                .configure_series_labels()
                .position(legend_at)
                .label_font(font(TICK_SIZE))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
        Ok(())
    })?;
    let at = |k: f64| {
        rows.iter()
            .find(|r| (r.0 - k).abs() < 1e-12)
            .map(|r| format!("{} at k = {k}", r.1.as_str()))
            .unwrap_or_default()
    };
    let verdicts = [at(0.2), at(0.4), at(0.6)].join(", ");
    out.write(
        "fig2.svg",
        &doc,
        format!("eigenvalues against k, N = 2, b = 0.2: {window_label}; {verdicts}"),
    )?;
    out.write(
        "fig2.csv",
        &csv,
        format!(
            "{} k values from {} to {}: k, verdict, growth rate, re/im of the {count} non-zero eigenvalues",
            rows.len(),
            ks[0],
            k_max
        ),
    )
}

// ---------------------------------------------------------------------------------------------
// Figs. 3 and 5: stability maps.

/// An axis of `count` cell centres over `(0, hi]`.
fn centred(hi: f64, count: usize) -> (f64, f64) {
    let h = hi / count as f64;
    (0.5 * h, hi - 0.5 * h)
}

/// What a stability figure found, for Table 1.
struct Region {
    links: usize,
    k_max: f64,
}

/// `c` mixed with white: `alpha` of `c` (opaque, so overlapping cells show no seams).
fn tint(c: RGBColor, alpha: f64) -> RGBColor {
    let mix = |v: u8| (255.0 - alpha * (255.0 - v as f64)).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

pub(crate) fn verdict_colour(v: Verdict) -> RGBColor {
    let c = match v {
        Verdict::Stable => SKY_BLUE,
        Verdict::Divergence => ORANGE,
        Verdict::Flutter => REDDISH_PURPLE,
    };
    tint(c, 0.6)
}

fn stability_figure(
    out: &mut Output,
    name: &str,
    links: usize,
    k_max: f64,
    runs: &RunSet,
) -> Result<Region, FiguresError> {
    let (blo, bhi) = centred(MAP_B_MAX, MAP_B_CELLS);
    let (klo, khi) = centred(k_max, MAP_K_CELLS);
    let b_axis = Axis::b(blo, bhi, MAP_B_CELLS)?;
    let k_axis = Axis::k(klo, khi, MAP_K_CELLS)?;
    let m = map::stability_map(links, &b_axis, &k_axis)?;
    let (clo, chi) = centred(MAP_B_MAX, BOUNDARY_POINTS);
    let curves = map::boundary_curves(links, &Axis::b(clo, chi, BOUNDARY_POINTS)?, k_max)?;
    let tip = curves
        .iter()
        .filter(|c| c.b < 1.0 && !c.intervals.is_empty())
        .map(|c| c.b)
        .fold(0.0, f64::max);

    let nb = m.b.len();
    let mut csv = String::from("b,k,verdict,growth_rate\n");
    for (ik, k) in m.k.iter().enumerate() {
        for (ib, b) in m.b.iter().enumerate() {
            let i = ik * nb + ib;
            let _ = writeln!(
                csv,
                "{},{},{},{}",
                num(*b),
                num(*k),
                m.verdict[i].as_str(),
                num(m.growth_rate[i])
            );
        }
    }
    let mut bcsv = String::from("b,lo,hi\n");
    for c in &curves {
        for iv in &c.intervals {
            let _ = writeln!(bcsv, "{},{},{}", num(c.b), num(iv[0]), num(iv[1]));
        }
    }
    let counts = [Verdict::Stable, Verdict::Divergence, Verdict::Flutter]
        .map(|v| m.verdict.iter().filter(|&&x| x == v).count());
    let paper_verdicts: Vec<String> = runs
        .ks
        .iter()
        .map(|&k| {
            stability::spectrum(&Model::uniform(links, PAPER_B, k)?)
                .map(|s| format!("k = {k}: {}", s.verdict.as_str()))
        })
        .collect::<Result<_, _>>()?;

    let number = if name == "fig3" { 3 } else { 5 };
    let title = format!(
        "Fig. {number}: {} links: linear stability of steady swimming in the (b, k) plane",
        if links == 2 { "two" } else { "three" }
    );
    let marks = runs
        .ks
        .iter()
        .map(|&k| {
            let v = Model::uniform(runs.links, PAPER_B, k)
                .and_then(|m| stability::spectrum(&m))?
                .verdict;
            Ok(Mark {
                b: PAPER_B,
                k,
                filled: v.is_stable(),
                text: format!("k = {k}"),
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let doc = svg((900, 680), |root| {
        draw_map(
            root,
            &title,
            &m,
            &curves,
            [0.0, MAP_B_MAX],
            [0.0, k_max],
            &marks,
            "the paper's runs at b = 0.2 (filled: stable)",
        )
    })?;
    out.write(
        &format!("{name}.svg"),
        &doc,
        format!(
            "stability map, N = {links}, {} x {} cells over b in (0, {MAP_B_MAX}], k in (0, {k_max}]: {} stable, {} divergence, {} flutter; at b = 0.2 {}",
            m.b.len(),
            m.k.len(),
            counts[0],
            counts[1],
            counts[2],
            paper_verdicts.join(", ")
        ),
    )?;
    out.write(
        &format!("{name}.csv"),
        &csv,
        format!(
            "map cells: b, k, verdict, growth_rate ({} rows)",
            m.verdict.len()
        ),
    )?;
    let at = curves
        .iter()
        .min_by(|x, y| (x.b - PAPER_B).abs().total_cmp(&(y.b - PAPER_B).abs()))
        .map(|c| format!("at b = {}: {}", num(c.b), intervals_text(&c.intervals)))
        .unwrap_or_default();
    out.write(
        &format!("{name}_boundaries.csv"),
        &bcsv,
        format!(
            "stable k-intervals (b, lo, hi) at {} values of b, ends by root-finding \
             (windows narrower than the scan spacing found by the growth-rate dip search); {at}; \
             largest b < 1 with one: {}",
            curves.len(),
            num(tip)
        ),
    )?;
    Ok(Region { links, k_max })
}

/// A marked point of a map: filled when `(b, k)` is stable, with a text beside it.
pub(crate) struct Mark {
    pub(crate) b: f64,
    pub(crate) k: f64,
    pub(crate) filled: bool,
    pub(crate) text: String,
}

/// Draws a stability map of cells over `b_range` x `k_range` (the map's axes are their cell
/// centres), the boundary curves and the marks (one legend entry, `marks_label`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_map(
    root: &Area,
    title: &str,
    m: &StabilityMap,
    curves: &[BoundaryColumn],
    b_range: [f64; 2],
    k_range: [f64; 2],
    marks: &[Mark],
    marks_label: &str,
) -> Plot {
    let [b0, b1] = b_range;
    let [k0, k_max] = k_range;
    let root = root.titled(title, font(TITLE_SIZE))?;
    let mut chart = ChartBuilder::on(&root)
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(b0..b1, k0..k_max)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("b (aspect ratio b/a of each link)")
        .y_desc("k (uniform joint stiffness)")
        .x_label_formatter(&|v| tick(*v, 1))
        .y_label_formatter(&|v| tick(*v, 1))
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(LABEL_SIZE))
        .draw()?;

    // Cells, merged into vertical runs of equal verdict (one rectangle per run).
    let nb = m.b.len();
    let nk = m.k.len();
    let hb = (b1 - b0) / nb as f64;
    let hk = (k_max - k0) / nk as f64;
    let mut rects = Vec::new();
    for ib in 0..nb {
        let mut start = 0;
        for ik in 1..=nk {
            let v = m.verdict[start * nb + ib];
            if ik == nk || m.verdict[ik * nb + ib] != v {
                // Overlap the next column a little so no hairline seams show between cells.
                let x0 = b0 + ib as f64 * hb;
                let x1 = (b0 + (ib + 1) as f64 * hb + 0.3 * hb).min(b1);
                rects.push((v, [(x0, k0 + start as f64 * hk), (x1, k0 + ik as f64 * hk)]));
                start = ik;
            }
        }
    }
    for v in [Verdict::Stable, Verdict::Divergence, Verdict::Flutter] {
        let style = verdict_colour(v).filled();
        chart
            .draw_series(
                rects
                    .iter()
                    .filter(|r| r.0 == v)
                    .map(|r| Rectangle::new(r.1, style)),
            )?
            .label(match v {
                Verdict::Stable => "stable (all eigenvalues imaginary)",
                Verdict::Divergence => "divergence (real eigenvalue > 0)",
                Verdict::Flutter => "flutter (complex eigenvalues, Re > 0)",
            })
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], style));
    }

    // b = 1: a circle, where the single ellipse changes stability.
    chart
        .draw_series(std::iter::once(DashedPathElement::new(
            vec![(1.0, k0), (1.0, k_max)],
            6,
            4,
            GREY.stroke_width(1),
        )))?
        .label("b = 1 (circular links)")
        .legend(|(x, y)| {
            DashedPathElement::new(vec![(x, y), (x + 18, y)], 6, 4, GREY.stroke_width(1))
        });

    // Boundary curves: interval ends strictly inside (0, k_max), joined between neighbouring
    // b values with the same number of intervals.
    let inner = |k: f64| k > k0.max(0.0) && k < k_max;
    let mut polylines: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open: Vec<Option<usize>> = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let ends: Vec<f64> = c.intervals.iter().flat_map(|iv| [iv[0], iv[1]]).collect();
        let same = i > 0 && curves[i - 1].intervals.len() == c.intervals.len();
        if !same {
            open = vec![None; ends.len()];
        }
        for (j, &e) in ends.iter().enumerate() {
            if !inner(e) {
                open[j] = None;
                continue;
            }
            match open[j] {
                Some(p) => polylines[p].push((c.b, e)),
                None => {
                    polylines.push(vec![(c.b, e)]);
                    open[j] = Some(polylines.len() - 1);
                }
            }
        }
    }
    for (i, line) in polylines.iter().enumerate() {
        let s = chart.draw_series(std::iter::once(PathElement::new(
            line.clone(),
            BLACK.stroke_width(2),
        )))?;
        if i == 0 {
            s.label("boundary (interval ends by root-finding)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2))
                });
        }
    }

    // The marked points.
    for mark in marks {
        let style = if mark.filled {
            BLACK.filled()
        } else {
            BLACK.stroke_width(2)
        };
        chart.draw_series(std::iter::once(Circle::new((mark.b, mark.k), 5, style)))?;
        chart.draw_series(std::iter::once(Text::new(
            mark.text.clone(),
            (mark.b + 0.02 * (b1 - b0), mark.k + 0.012 * (k_max - k0)),
            font(TICK_SIZE),
        )))?;
    }
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
        .label(marks_label)
        .legend(|(x, y)| Circle::new((x + 9, y), 5, BLACK.filled()));

    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(font(TICK_SIZE))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Figs. 4 and 6: nonlinear runs.

fn simulate_set(set: &RunSet) -> Result<Vec<Run>, FiguresError> {
    set.ks
        .iter()
        .map(|&k| {
            let model = Model::uniform(set.links, PAPER_B, k)?;
            let verdict = stability::spectrum(&model)?.verdict;
            let cfg = SimulationConfig::new(
                model,
                set.theta0.to_vec(),
                paper::SPEED,
                set.t_end,
                3 * SNAPSHOT_STRIDE + 1,
                DEFAULT_RTOL,
            )?;
            let trajectory = simulate::simulate(&cfg);
            if let Some(e) = &trajectory.error {
                return Err(FiguresError::internal(format!(
                    "{} links, k = {k}: {e}",
                    set.links
                )));
            }
            Ok(Run {
                k,
                verdict,
                trajectory,
            })
        })
        .collect()
}

/// The paper's labels of the snapshot times `0, T/3, 2T/3, T` (`"50/3"`, ...).
fn snapshot_labels(t_end: f64) -> [String; 4] {
    [
        "0".into(),
        format!("{t_end}/3"),
        format!("{}/3", 2.0 * t_end),
        format!("{t_end}"),
    ]
}

fn run_figures(out: &mut Output, set: &RunSet) -> Result<(), FiguresError> {
    let runs = simulate_set(set)?;
    let number = set.figure;
    let times = snapshot_labels(set.t_end);
    let links_word = if set.links == 2 { "two" } else { "three" };
    let theta0 = set
        .theta0
        .iter()
        .map(|t| t.to_string())
        .collect::<Vec<_>>()
        .join(", ");

    // (a) kinetic energy.
    let mut csv = String::from("t");
    for r in &runs {
        let _ = write!(csv, ",ke_k{}", r.k);
    }
    csv.push('\n');
    let t = &runs[0].trajectory.t;
    for (i, &ti) in t.iter().enumerate() {
        let _ = write!(csv, "{}", num(ti));
        for r in &runs {
            let _ = write!(csv, ",{}", num(r.trajectory.kinetic_energy[i]));
        }
        csv.push('\n');
    }
    let title = format!(
        "Fig. {number}(a): {links_word} links, b = 0.2, theta0 = [{theta0}]: kinetic energy"
    );
    let doc = svg((900, 520), |root| {
        draw_energy(root, &title, &runs, set.t_end)
    })?;
    let variations = runs
        .iter()
        .map(|r| {
            format!(
                "{}: KE varies by {:.3e} of KE(0) (energy drift {:.1e})",
                r.label(),
                r.ke_variation(),
                r.trajectory.energy_drift
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    out.write(&format!("fig{number}a.svg"), &doc, variations)?;
    out.write(
        &format!("fig{number}a.csv"),
        &csv,
        format!(
            "kinetic energy at {} samples, t = 0 to {}, one column per k",
            t.len(),
            set.t_end
        ),
    )?;

    // (b) snapshots.
    let idx = [0, SNAPSHOT_STRIDE, 2 * SNAPSHOT_STRIDE, 3 * SNAPSHOT_STRIDE];
    let mut csv = String::from("k,t,link,x,y,heading\n");
    for r in &runs {
        for &i in &idx {
            for (l, p) in r.trajectory.poses[i].iter().enumerate() {
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{},{}",
                    r.k,
                    num(r.trajectory.t[i]),
                    l + 1,
                    num(p[0]),
                    num(p[1]),
                    num(p[2])
                );
            }
        }
    }
    let title = format!(
        "Fig. {number}(b): {links_word} links, b = 0.2: the body at t = {}",
        times.join(", ")
    );
    let doc = svg((1000, 860), |root| {
        draw_snapshots(root, &title, &runs, set, &idx)
    })?;
    let contact = runs
        .iter()
        .map(|r| {
            // Two links hinged tip to tip always touch at the hinge, so the core reports
            // overlaps of non-neighbouring links only (N >= 3).
            let overlap = match r.trajectory.self_intersection_time {
                Some(t) => format!(", non-neighbouring links overlap from t = {t:.2}"),
                None if set.links >= 3 => ", no overlap of non-neighbouring links".into(),
                None => String::new(),
            };
            format!("k = {}: max |theta| {:.3}{overlap}", r.k, max_abs_theta(r))
        })
        .collect::<Vec<_>>()
        .join("; ");
    out.write(&format!("fig{number}b.svg"), &doc, contact)?;
    out.write(
        &format!("fig{number}b.csv"),
        &csv,
        format!(
            "poses (x, y, heading) of every link at t = {}",
            times.join(", ")
        ),
    )
}

fn max_abs_theta(r: &Run) -> f64 {
    r.trajectory
        .theta
        .iter()
        .flatten()
        .fold(0.0, |m: f64, t| m.max(t.abs()))
}

pub(crate) fn draw_energy(root: &Area, title: &str, runs: &[Run], t_end: f64) -> Plot {
    let root = root.titled(title, font(TITLE_SIZE))?;
    let (lo, hi) = min_max(
        runs.iter()
            .flat_map(|r| r.trajectory.kinetic_energy.iter().copied()),
    );
    // Head room above the curves for the legend.
    let span = (hi - lo).max(1e-6);
    // Enough decimals to tell the ticks apart (3 for the paper's runs).
    let decimals = (3.0f64).max((-span.log10()).ceil() + 1.0) as usize;
    let mut chart = ChartBuilder::on(&root)
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..t_end, (lo - 0.05 * span)..(hi + 0.3 * span))?;
    chart
        .configure_mesh()
        .x_desc("t (paper units, a/U)")
        .y_desc("kinetic energy T (bodies and fluid)")
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(LABEL_SIZE))
        .x_label_formatter(&|v| tick(*v, 1))
        .y_label_formatter(&|v| tick(*v, decimals))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .draw()?;
    for (r, &colour) in runs.iter().zip(&RUN_COLOURS) {
        let tr = &r.trajectory;
        chart
            .draw_series(LineSeries::new(
                tr.t.iter().copied().zip(tr.kinetic_energy.iter().copied()),
                colour.stroke_width(2),
            ))?
            .label(format!(
                "{}: (max - min)/T(0) = {:.2e}",
                r.label(),
                r.ke_variation()
            ))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(font(TICK_SIZE))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The outline of a link at pose `(x, y, heading)`: an ellipse with semi-axes 1 and `b`.
pub(crate) fn ellipse_outline(b: f64, [x, y, h]: [f64; 3]) -> Vec<(f64, f64)> {
    let (sh, ch) = h.sin_cos();
    (0..ELLIPSE_POINTS)
        .map(|i| {
            let s = std::f64::consts::TAU * i as f64 / ELLIPSE_POINTS as f64;
            let (ss, cs) = s.sin_cos();
            let (px, py) = (SEMI_MAJOR * cs, b * ss);
            (x + ch * px - sh * py, y + sh * px + ch * py)
        })
        .collect()
}

/// Ranges centred on `c` covering at least `half` either way, with equal scales on both axes
/// for a plotting area of `px` pixels.
pub(crate) fn equal_aspect(c: (f64, f64), half: f64, px: (u32, u32)) -> (Range<f64>, Range<f64>) {
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let scale = 2.0 * half / w.min(h);
    let (hx, hy) = (0.5 * scale * w, 0.5 * scale * h);
    ((c.0 - hx)..(c.0 + hx), (c.1 - hy)..(c.1 + hy))
}

fn draw_snapshots(root: &Area, title: &str, runs: &[Run], set: &RunSet, idx: &[usize; 4]) -> Plot {
    let root = root.titled(title, font(TITLE_SIZE))?;
    let b = PAPER_B;
    // Half-width of each panel's window: the body's half-length plus a margin.
    let half = set.links as f64 * SEMI_MAJOR + 0.6;
    let panels = root.split_evenly((runs.len(), idx.len()));
    for (row, (r, &colour)) in runs.iter().zip(&RUN_COLOURS).enumerate() {
        for (col, &i) in idx.iter().enumerate() {
            let area = &panels[row * idx.len() + col];
            let area = area.titled(
                &format!("{}, t = {}", r.label(), snapshot_labels(set.t_end)[col]),
                font(TICK_SIZE + 1),
            )?;
            let poses = &r.trajectory.poses[i];
            let n = poses.len() as f64;
            let centre = (
                poses.iter().map(|p| p[0]).sum::<f64>() / n,
                poses.iter().map(|p| p[1]).sum::<f64>() / n,
            );
            let builder = |ranges: (Range<f64>, Range<f64>)| {
                ChartBuilder::on(&area)
                    .margin(6)
                    .x_label_area_size(34)
                    .y_label_area_size(44)
                    .build_cartesian_2d(ranges.0, ranges.1)
            };
            // Build once to learn the plotting area's size, then with equal scales.
            let px = builder((0.0..1.0, 0.0..1.0))?
                .plotting_area()
                .dim_in_pixel();
            let mut chart = builder(equal_aspect(centre, half, px))?;
            chart
                .configure_mesh()
                .x_labels(5)
                .y_labels(5)
                .x_desc("x")
                .y_desc("y")
                .label_style(font(TICK_SIZE - 2))
                .axis_desc_style(font(TICK_SIZE))
                .x_label_formatter(&|v| tick(*v, 1))
                .y_label_formatter(&|v| tick(*v, 1))
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(BLACK.mix(0.08))
                .draw()?;
            // The path of the body's centre so far (within the window).
            let path: Vec<(f64, f64)> = r.trajectory.poses[..=i]
                .iter()
                .map(|ps| {
                    (
                        ps.iter().map(|p| p[0]).sum::<f64>() / n,
                        ps.iter().map(|p| p[1]).sum::<f64>() / n,
                    )
                })
                .filter(|p| (p.0 - centre.0).abs() < half * 1.6 && (p.1 - centre.1).abs() < half)
                .collect();
            if path.len() > 1 {
                chart.draw_series(std::iter::once(PathElement::new(
                    path,
                    GREY.mix(0.7).stroke_width(1),
                )))?;
            }
            for p in poses {
                let outline = ellipse_outline(b, *p);
                chart.draw_series(std::iter::once(Polygon::new(
                    outline.clone(),
                    colour.mix(0.35).filled(),
                )))?;
                let mut closed = outline;
                closed.push(closed[0]);
                chart.draw_series(std::iter::once(PathElement::new(
                    closed,
                    colour.stroke_width(2),
                )))?;
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Table 1.

fn table_1(out: &mut Output, regions: &[Region]) -> Result<(), FiguresError> {
    // Rigid ellipse first (N = 1: no joint, so k plays no part), then the two maps' bodies.
    let mut rows = vec![(1, 2.0)];
    rows.extend(regions.iter().map(|r| (r.links, r.k_max)));
    let bmin = linkfish::params::limits::B_MIN;
    let bs = Axis::b(bmin, 1.0 - bmin, TABLE_B_POINTS)?;
    let h = (bs.hi - bs.lo) / (bs.count - 1) as f64;
    let trapezoid = |v: &[f64]| h * (v.iter().sum::<f64>() - 0.5 * (v[0] + v[v.len() - 1]));
    let mut md = String::from(
        "# Table 1: summary of stability (recomputed by `linkfish figures`)\n\n\
         | Model | Steady swimming can be stable for b < 1 | Stable k at b = 0.2 | \
         Area of the stable region for b < 1 | Mean k over that region | \
         Stable at b = 1.2 |\n|---|---|---|---|---|---|\n",
    );
    let mut summary = Vec::new();
    for &(links, k_max) in &rows {
        let columns: Vec<Vec<[f64; 2]>> = bs
            .values()
            .iter()
            .map(|&b| boundary::stable_intervals(links, b, k_max))
            .collect::<Result<_, _>>()?;
        let widths: Vec<f64> = columns
            .iter()
            .map(|c| c.iter().map(|iv| iv[1] - iv[0]).sum())
            .collect();
        let moments: Vec<f64> = columns
            .iter()
            .map(|c| {
                c.iter()
                    .map(|iv| 0.5 * (iv[1] * iv[1] - iv[0] * iv[0]))
                    .sum()
            })
            .collect();
        let area = trapezoid(&widths);
        let can = columns.iter().any(|c| !c.is_empty());
        let at = boundary::stable_intervals(links, PAPER_B, k_max)?;
        let bluff = boundary::stable_intervals(links, 1.2, k_max)?;
        let joint = links > 1;
        let model = match links {
            1 => "Rigid ellipse (N = 1)".to_string(),
            2 => "Two links (N = 2)".to_string(),
            3 => "Three links (N = 3)".to_string(),
            n => format!("{n} links"),
        };
        let at_text = match (joint, at.is_empty()) {
            (true, _) => intervals_text(&at),
            (false, true) => "none (unstable; no joint)".into(),
            (false, false) => "stable (no joint)".into(),
        };
        let bluff_text = match (joint, bluff.as_slice()) {
            (false, []) => "no".to_string(),
            (false, _) => "yes (no joint)".to_string(),
            (true, [[lo, hi]]) if *lo == 0.0 && *hi == k_max => {
                format!("yes, every k in (0, {k_max}]")
            }
            (true, _) => intervals_text(&bluff),
        };
        let mean_k = if area > 0.0 {
            format!("{:.3}", trapezoid(&moments) / area)
        } else {
            "-".into()
        };
        let _ = writeln!(
            md,
            "| {model} | {} | {at_text} | {area:.4} | {mean_k} | {bluff_text} |",
            if can { "yes" } else { "no" },
        );
        summary.push(format!(
            "N = {links}: area {area:.4}, mean k {mean_k}, stable k at b = 0.2: {}",
            intervals_text(&at)
        ));
    }
    let _ = write!(
        md,
        "\nStable intervals of uniform k in (0, k_max] (k_max = 2 for N = 1 and 2, 3 for \
         N = 3) come from `linkfish::boundary::stable_intervals` ({} scan points, ends located \
         by root-finding). The area is the trapezoidal integral of the total width of the stable \
         intervals over {TABLE_B_POINTS} equally spaced b from {bmin} to {}; the mean k is the \
         k-centroid of that region. Windows narrower than the scan spacing (the region's tip, \
         b near 0.8) are found by a search of the dips of the growth rate.\n",
        boundary::SCAN_POINTS,
        1.0 - bmin
    );
    out.write("table1.md", &md, summary.join("; "))
}
