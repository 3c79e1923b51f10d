//! The figures of the continuum limit (`docs/continuum.md`): the stable region in the
//! `(b, kappa)` plane for a ladder of chains and the beam model (`limit.svg`, `limit.csv`), the
//! ladder's window ends at a few `b` with their Richardson extrapolation (`limit_ladder.csv`)
//! and the summary table (`table2.md`), all recomputed by the core.

use super::{
    Area, BLACK, Failure, Grid, Output, Plot, TITLE_SIZE, draw_axes, draw_legend, font, num, rgb,
    svg,
};
use linkfish::continuum;
use linkfish::limit::{self, Body, KAPPA_AXIS_MAX, k_ref};
use linkfish::map::{Axis, BoundaryColumn};
use linkfish::output::CHAIN_RGB;
use linkfish::tracks::tracks;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::fmt::Write as _;

/// The chains drawn in `limit.svg`.
const REGION_NS: [usize; 6] = [2, 3, 4, 8, 16, 32];
/// `b` columns of each chain's region: `(lo, hi, count)`.
const REGION_B: (f64, f64, usize) = (0.02, 0.9, 45);
/// `b` columns of the beam's region.
const CONTINUUM_B: (f64, f64, usize) = (0.01, 0.9, 90);
/// `b` of the ladder table and `limit_ladder.csv`.
const TABLE_BS: [f64; 4] = [0.1, 0.2, 0.4, 0.6];
/// Largest `N` of those ladders.
const TABLE_N_MAX: usize = 64;
/// Chains whose region tip is located.
const CLOSING_NS: [usize; 7] = [2, 3, 4, 8, 16, 32, 64];
/// Bracket and accuracy of the tip search.
const CLOSING_BRACKET: (f64, f64, f64) = (0.5, 0.95, 1e-7);

/// One region: per `b` column, its stable `kappa`-intervals.
type Columns = Vec<BoundaryColumn>;

/// Window ends as the ladder's files write them, to 9 decimals.
fn ladder_text(iv: &[[f64; 2]]) -> String {
    super::intervals_text(iv, 9)
}

/// Writes `limit.svg`, `limit.csv`, `limit_ladder.csv` and `table2.md`.
pub(super) fn limit_figures(out: &mut Output) -> Result<(), Failure> {
    // The regions of the chains and of the beam.
    let (lo, hi, count) = REGION_B;
    let axis = Axis::b(lo, hi, count)?;
    let mut chains = Vec::new();
    for &n in &REGION_NS {
        chains.push((n, limit::kappa_region(n, &axis)?));
    }
    let (clo, chi, ccount) = CONTINUUM_B;
    let beam_cols = beam_columns(&Axis::b(clo, chi, ccount)?)?;
    let (blo, bhi, btol) = CLOSING_BRACKET;
    let mut tips = Vec::new();
    for &n in &CLOSING_NS {
        tips.push((n, limit::closing_b(Body::Chain(n), blo, bhi, btol)?));
    }
    let beam_tip = limit::closing_b(Body::Continuum, blo, bhi, btol)?;
    let tip_ns: Vec<usize> = tips.iter().map(|t| t.0).filter(|&n| n >= 4).collect();
    let tip_vals: Vec<f64> = tips.iter().filter(|t| t.0 >= 4).map(|t| t.1).collect();
    let tip_limit = limit::extrapolate(&tip_ns, &tip_vals);

    let mut csv = String::from("b,links,kappa_lo,kappa_hi\n");
    for (n, cols) in &chains {
        super::interval_rows(&mut csv, cols, &format!("{n},"));
    }
    super::interval_rows(&mut csv, &beam_cols, "inf,");
    let title = "The stable region as N grows, in kappa = k / k_ref(N)";
    let frame = Frame {
        b: (0.0, 0.9),
        highlight: None,
        point: None,
        tips: &tips,
        beam_tip: Some(beam_tip),
    };
    let doc = svg((900, 640), |root| {
        draw(root, title, &chains, &beam_cols, &frame)
    })?;
    out.write(
        "limit.svg",
        &doc,
        format!(
            "stable (b, kappa) region for N = {:?} and the beam model; region tips: {}; beam tip {}",
            REGION_NS,
            tips.iter().map(|(n, b)| format!("N = {n}: {b:.6}")).collect::<Vec<_>>().join(", "),
            num(beam_tip)
        ),
    )?;
    out.write(
        "limit.csv",
        &csv,
        format!(
            "stable kappa-intervals (b, links, lo, hi); links = inf: the beam ({} columns)",
            ccount
        ),
    )?;

    // The ladders and their extrapolation.
    let mut lcsv = String::from("b,links,k_ref,kappa_lo,kappa_hi\n");
    let mut md = String::from(
        "# Table 2: the stable window as N -> infinity (recomputed by `linkfish figures`)\n\n\
         kappa = k / k_ref(N), k_ref(N) = 1 / (4 sin^2(pi / 2N)). Each row of the ladder is \
         `linkfish::boundary::stable_intervals(N, b, 2 k_ref(N))` divided by k_ref(N); the \
         limit is Richardson's extrapolation of each end over the triples (N/4, N/2, N) in the \
         order p measured on each triple, with the spread of the last three extrapolants as its \
         error; the beam is `linkfish::continuum::limit_intervals` (Legendre Galerkin, \
         24 modes). Every row can be checked with `linkfish limit --b B`.\n",
    );
    let mut summary = Vec::new();
    for &b in &TABLE_BS {
        let l = limit::continuum_limit(b, TABLE_N_MAX)?;
        let _ = write!(
            md,
            "\n## b = {b}\n\n| N | k_ref(N) | stable kappa-intervals |\n|---|---|---|\n"
        );
        for r in &l.ladder {
            let _ = writeln!(
                md,
                "| {} | {:.9} | {} |",
                r.links,
                r.k_ref,
                ladder_text(&r.kappa_intervals)
            );
            for iv in &r.kappa_intervals {
                let _ = writeln!(
                    lcsv,
                    "{b},{},{},{},{}",
                    r.links,
                    num(r.k_ref),
                    num(iv[0]),
                    num(iv[1])
                );
            }
        }
        let _ = write!(
            md,
            "\n| end | Richardson triples: N = order p, extrapolant | limit | error | beam | limit - beam |\n|---|---|---|---|---|---|\n"
        );
        for (i, pair) in l.extrapolations.iter().enumerate() {
            for (e, name) in [(0, "lower"), (1, "upper")] {
                let ex = &pair[e];
                let steps: Vec<String> = ex
                    .steps
                    .iter()
                    .map(|s| match s.order {
                        Some(p) => format!("{}: p = {p:.3}, {:.9}", s.links, s.value),
                        None => format!("{}: constant, {:.9}", s.links, s.value),
                    })
                    .collect();
                let beam = l.continuum_intervals.get(i).map(|iv| iv[e]);
                let beam_text = beam.map_or("-".into(), |v| format!("{v:.9}"));
                let diff = beam.map_or("-".into(), |v| format!("{:.1e}", ex.value - v));
                let _ = writeln!(
                    md,
                    "| {name} | {} | {:.9} | {:.1e} | {beam_text} | {diff} |",
                    steps.join("; "),
                    ex.value,
                    ex.error
                );
            }
        }
        summary.push(format!(
            "b = {b}: limit {} +- {}, beam {}",
            ladder_text(&l.kappa_limit),
            ladder_text(&l.kappa_limit_error),
            ladder_text(&l.continuum_intervals)
        ));
    }
    let _ = write!(
        md,
        "\n## Where the region closes\n\nThe largest b < 1 with a stable window (`linkfish::limit::closing_b`: bisection to {btol:e} on whether kappa = (1 - b^2)(1 - 1e-7) is stable).\n\n| N | b at the tip |\n|---|---|\n"
    );
    for (n, b) in &tips {
        let _ = writeln!(md, "| {n} | {b:.7} |");
    }
    if let Some(e) = &tip_limit {
        let orders: Vec<String> = e
            .steps
            .iter()
            .map(|s| {
                format!(
                    "{}: p = {}",
                    s.links,
                    s.order.map_or("-".into(), |p| format!("{p:.3}"))
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "| N -> infinity (Richardson over N = 4 ... 64; {}) | {:.7} +- {:.1e} |",
            orders.join(", "),
            e.value,
            e.error
        );
    }
    let _ = writeln!(md, "| beam model | {beam_tip:.7} |");
    out.write(
        "limit_ladder.csv",
        &lcsv,
        format!(
            "ladder ends (b, links, k_ref, lo, hi) at b = {:?}, N up to {TABLE_N_MAX}",
            TABLE_BS
        ),
    )?;
    out.write("table2.md", &md, summary.join("; "))
}

/// The beam's stable `kappa`-intervals at every `b` of `axis`.
fn beam_columns(axis: &Axis) -> Result<Columns, Failure> {
    Ok(axis
        .values()
        .into_iter()
        .map(|b| {
            let intervals = continuum::limit_intervals(b)?;
            Ok(BoundaryColumn { b, intervals })
        })
        .collect::<Result<_, linkfish::Error>>()?)
}

/// What a region plot shows besides the regions: its `b` range, the chain drawn bold, the
/// state's point `(b, kappa)`, the regions' tips.
pub(crate) struct Frame<'a> {
    pub b: (f64, f64),
    pub highlight: Option<usize>,
    pub point: Option<(f64, f64)>,
    pub tips: &'a [(usize, f64)],
    pub beam_tip: Option<f64>,
}

/// The long-chains view of one state (`linkfish snapshot --view limit`): the stable regions
/// of [`limit::VIEW_LINKS`] and of the state's `N` over the state's `b` range, the beam's
/// region, the state's point `(b, kappa = mean k / k_ref(N))`; returns the SVG and a summary.
pub(crate) fn view(
    links: usize,
    b: f64,
    k_mean: f64,
    b_range: [f64; 2],
) -> Result<(String, String), Failure> {
    let mut ns = limit::VIEW_LINKS.to_vec();
    if links >= 2 && !ns.contains(&links) {
        ns.push(links);
        ns.sort_unstable();
    }
    let mut chains = Vec::new();
    for &n in &ns {
        let axis = Axis::b(b_range[0], b_range[1], limit::view_columns(n))?;
        chains.push((n, limit::kappa_region(n, &axis)?));
    }
    let beam = beam_columns(&Axis::b(b_range[0], b_range[1], limit::view_columns(2))?)?;
    let point = (links >= 2).then(|| (b, k_mean / k_ref(links)));
    let frame = Frame {
        b: (b_range[0], b_range[1]),
        highlight: (links >= 2).then_some(links),
        point,
        tips: &[],
        beam_tip: None,
    };
    let title = "The stable region as N grows, in kappa = k / k_ref(N)";
    let doc = svg((900, 640), |root| draw(root, title, &chains, &beam, &frame))?;
    let beam_here = continuum::limit_intervals(b)?;
    let summary = match point {
        Some((_, kappa)) => format!(
            "N = {}: b = {b}, kappa = {kappa:.6} (k = {k_mean}, k_ref = {:.6}); the beam's stable kappa at this b: {}",
            links,
            k_ref(links),
            ladder_text(&beam_here)
        ),
        None => format!(
            "one rigid ellipse has no k; the beam's stable kappa at b = {b}: {}",
            ladder_text(&beam_here)
        ),
    };
    Ok((doc, summary))
}

fn draw(
    root: &Area,
    title: &str,
    chains: &[(usize, Columns)],
    beam: &Columns,
    frame: &Frame,
) -> Plot {
    let tips = frame.tips;
    let root = root.titled(title, font(TITLE_SIZE))?;
    let mut chart = ChartBuilder::on(&root)
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(frame.b.0..frame.b.1, 0.0..KAPPA_AXIS_MAX)?;
    let desc = ["b (aspect ratio b/a of each link)", "kappa = k / k_ref(N)"];
    draw_axes(&mut chart, desc, [1, 1], false, Grid::Grey)?;
    // The lower (e = 0) or upper ends of each track of the region (the core's tracks, as the
    // page's), as polylines broken where they leave the axis.
    let lines = |cols: &Columns, e: usize| -> Vec<Vec<(f64, f64)>> {
        let mut out = Vec::new();
        for t in tracks(cols) {
            let mut line = Vec::new();
            for p in t.points {
                let v = if e == 0 { p.lo } else { p.hi };
                if v < KAPPA_AXIS_MAX {
                    line.push((p.b, v));
                } else {
                    out.push(std::mem::take(&mut line));
                }
            }
            out.push(line);
        }
        out.retain(|l| l.len() > 1);
        out
    };
    for ((n, cols), colour) in chains.iter().zip(CHAIN_RGB.map(rgb)) {
        let tip = tips.iter().find(|t| t.0 == *n).map(|t| t.1);
        let width = if frame.highlight == Some(*n) { 4 } else { 2 };
        for e in 0..2 {
            for (i, line) in lines(cols, e).into_iter().enumerate() {
                let s = chart.draw_series(std::iter::once(PathElement::new(
                    line,
                    colour.stroke_width(width),
                )))?;
                if e == 0 && i == 0 {
                    let current = if frame.highlight == Some(*n) {
                        " (current)"
                    } else {
                        ""
                    };
                    s.label(format!("N = {n}{current}")).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(width))
                    });
                }
            }
        }
        if let Some(t) = tip {
            let kd = 1.0 - t * t;
            chart.draw_series(std::iter::once(Circle::new((t, kd), 4, colour.filled())))?;
        }
    }
    for e in 0..2 {
        for (i, line) in lines(beam, e).into_iter().enumerate() {
            let s = chart.draw_series(std::iter::once(DashedPathElement::new(
                line,
                8,
                4,
                BLACK.stroke_width(2),
            )))?;
            if e == 0 && i == 0 {
                s.label("continuum (beam) model, N -> infinity")
                    .legend(|(x, y)| {
                        DashedPathElement::new(
                            vec![(x, y), (x + 18, y)],
                            8,
                            4,
                            BLACK.stroke_width(2),
                        )
                    });
            }
        }
    }
    if let Some(beam_tip) = frame.beam_tip {
        chart
            .draw_series(std::iter::once(Circle::new(
                (beam_tip, 1.0 - beam_tip * beam_tip),
                5,
                BLACK.filled(),
            )))?
            .label("tips of the regions (beam: black)")
            .legend(|(x, y)| Circle::new((x + 9, y), 4, BLACK.filled()));
    }
    if let Some((b, kappa)) = frame.point {
        chart
            .draw_series(std::iter::once(Cross::new(
                (b, kappa.min(KAPPA_AXIS_MAX)),
                7,
                BLACK.stroke_width(2),
            )))?
            .label(format!("the state: b = {b}, kappa = {kappa:.4}"))
            .legend(|(x, y)| Cross::new((x + 9, y), 5, BLACK.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}
