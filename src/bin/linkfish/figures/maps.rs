//! Figs. 3 and 5: stability maps in the `(b, k)` plane with the boundaries of the stable region.

use super::*;
use linkfish::tracks::TrackPoint;

/// Maps: `b` in `(0, MAP_B_MAX]` (the upper end of the paper's [`paper::MAP_B_RANGE`]), cells
/// centred on an even grid (so `b = 1`, the circle, is never a cell centre).
pub(crate) const MAP_B_MAX: f64 = paper::MAP_B_RANGE[1];

pub(crate) const MAP_B_CELLS: usize = 120;

pub(crate) const MAP_K_CELLS: usize = 100;

/// Boundary curves: this many `b` values over `(0, MAP_B_MAX]` (cell centres, as for the map).
pub(crate) const BOUNDARY_POINTS: usize = 300;

/// A map as the figures and the snapshots draw it: `cells = [b cells, k cells]` centred on
/// the ranges `b` and `k`, and the boundary curves at `columns` cell centres of `b`, searched
/// up to `k_search`.
pub(crate) fn region_map(
    links: usize,
    b: [f64; 2],
    k: [f64; 2],
    cells: [usize; 2],
    columns: usize,
    k_search: f64,
) -> Result<(map::StabilityMap, Vec<map::BoundaryColumn>), Error> {
    let m = map::stability_map(
        links,
        &Axis::b_cells(b, cells[0])?,
        &Axis::k_cells(k, cells[1])?,
    )?;
    let curves = map::boundary_curves(links, &Axis::b_cells(b, columns)?, k_search)?;
    Ok((m, curves))
}

/// What a stability figure found, for Table 1.
pub(crate) struct Region {
    pub(crate) links: usize,
    pub(crate) k_max: f64,
}

/// Fig. `number`: the stability map of `links` links over `b` in `(0, MAP_B_MAX]` and `k` in
/// `(0, k_max]`, with the paper's runs `runs` marked (SVG, the cells and the boundaries as CSV).
pub(crate) fn stability_figure(
    out: &mut Output,
    number: u32,
    links: usize,
    k_max: f64,
    runs: &RunSet,
) -> Result<Region, Failure> {
    let (m, curves) = region_map(
        links,
        [0.0, MAP_B_MAX],
        [0.0, k_max],
        [MAP_B_CELLS, MAP_K_CELLS],
        BOUNDARY_POINTS,
        k_max,
    )?;
    let tip = curves
        .iter()
        .filter(|c| c.b < 1.0 && !c.intervals.is_empty())
        .map(|c| c.b)
        .fold(0.0, f64::max);

    let csv = linkfish::output::map_csv(&m.b, &m.k, &m.verdict, &m.growth_rate)?;
    let mut bcsv = String::from("b,lo,hi\n");
    interval_rows(&mut bcsv, &curves, "");
    let counts = MapStats::new(&m.verdict, &m.growth_rate, None).verdict_counts;
    let (marks, paper_verdicts): (Vec<Mark>, Vec<String>) = runs
        .ks
        .iter()
        .map(|&k| {
            let (mark, s) = Mark::of(&Model::uniform(links, PAPER_B, k)?, k, |_| {
                format!("k = {k}")
            })?;
            Ok((mark, format!("k = {k}: {}", s.verdict.as_str())))
        })
        .collect::<Result<Vec<_>, Error>>()?
        .into_iter()
        .unzip();

    let name = format!("fig{number}");
    let title = format!(
        "Fig. {number}: {} links: linear stability of steady swimming in the (b, k) plane",
        if links == 2 { "two" } else { "three" }
    );
    let ranges = [[0.0, MAP_B_MAX], [0.0, k_max]];
    let caption = "the paper's runs at b = 0.2 (filled: stable)";
    let doc = map_svg(&title, &m, &curves, ranges, &marks, caption)?;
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
        .map(|c| format!("at b = {}: {}", num(c.b), intervals_text(&c.intervals, 4)))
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

impl Mark {
    /// The point of `model` on a map of uniform `k`, at `(b, k)` (`k`: the model's uniform
    /// stiffness, or the mean of its joints'), filled when the core finds it stable, with the
    /// text `text(spectrum)`; and the spectrum.
    pub(crate) fn of(
        model: &Model,
        k: f64,
        text: impl FnOnce(&Spectrum) -> String,
    ) -> Result<(Mark, Spectrum), Error> {
        let spectrum = stability::spectrum(model)?;
        let mark = Mark {
            b: model.b(),
            k,
            filled: spectrum.verdict.is_stable(),
            text: text(&spectrum),
        };
        Ok((mark, spectrum))
    }
}

/// A stability map as Figs. 3 and 5 and the snapshot's map view draw it, as SVG: its cells
/// over `b_range` x `k_range` (the map's axes are their cell centres), the boundary curves and
/// the marks (one legend entry, `marks_label`), under `title`.
pub(crate) fn map_svg(
    title: &str,
    m: &StabilityMap,
    curves: &[BoundaryColumn],
    [b_range, k_range]: [[f64; 2]; 2],
    marks: &[Mark],
    marks_label: &str,
) -> Result<String, Failure> {
    svg((900, 680), |root| {
        draw_map(root, title, m, curves, b_range, k_range, marks, marks_label)
    })
}

#[allow(clippy::too_many_arguments)]
fn draw_map(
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
    let desc = [
        "b (aspect ratio b/a of each link)",
        "k (uniform joint stiffness)",
    ];
    draw_axes(&mut chart, desc, [1, 1], false, Grid::None)?;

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
    for v in Verdict::ALL {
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

    // Boundary curves: the lower and the upper ends of each track of stable intervals (the
    // core's edges, as the page draws them: linkfish::tracks) where strictly inside (0, k_max).
    let inner = |k: f64| k > k0.max(0.0) && k < k_max;
    let mut polylines: Vec<Vec<(f64, f64)>> = Vec::new();
    for track in linkfish::tracks::tracks(curves) {
        for end in [|p: &TrackPoint| p.lo, |p: &TrackPoint| p.hi] {
            let mut line = Vec::new();
            for p in &track.points {
                if inner(end(p)) {
                    line.push((p.b, end(p)));
                } else if !line.is_empty() {
                    polylines.push(std::mem::take(&mut line));
                }
            }
            if !line.is_empty() {
                polylines.push(line);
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

    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
}
