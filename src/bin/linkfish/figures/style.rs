//! The figures' common style: Okabe and Ito's palette, fonts, the SVG canvas, the verdict
//! colours and the drawing of a link.

use super::*;
use linkfish::output::{CHAIN_RGB, VERDICT_RGB};

/// The result of drawing one plot.
pub(crate) type Plot = Result<(), Box<dyn std::error::Error>>;

/// A drawing area of the SVG backend.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A chart with two real axes on an SVG area.
pub(crate) type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// An `[r, g, b]` colour of the core as a plotters colour.
pub(crate) const fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

// Okabe and Ito's palette, safe for the common colour-vision deficiencies, as the core lists it:
// the long-chains colours (`CHAIN_RGB`: orange, bluish green, sky blue, blue, reddish purple,
// vermillion), of which the verdicts' (`VERDICT_RGB`) are sky blue, orange and reddish purple.
pub(crate) const BLUE: RGBColor = rgb(CHAIN_RGB[3]);

pub(crate) const VERMILLION: RGBColor = rgb(CHAIN_RGB[5]);

pub(crate) const BLUISH_GREEN: RGBColor = rgb(CHAIN_RGB[1]);

pub(crate) const SKY_BLUE: RGBColor = rgb(VERDICT_RGB[0]);

pub(crate) const GREY: RGBColor = RGBColor(120, 120, 120);

pub(crate) const FONT: &str = "sans-serif";

pub(crate) const TITLE_SIZE: u32 = 20;

pub(crate) const LABEL_SIZE: u32 = 16;

pub(crate) const TICK_SIZE: u32 = 13;

/// Points of each ellipse outline polygon.
pub(crate) const ELLIPSE_POINTS: usize = 72;

/// Line colours of the three runs of a set (low, middle, high `k`).
pub(crate) const RUN_COLOURS: [RGBColor; 3] = [VERMILLION, BLUE, BLUISH_GREEN];

pub(crate) fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// A tick label with `decimals` decimals, never `-0.0`.
pub(crate) fn tick(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// Renders an SVG of `size` pixels on a white background.
pub(crate) fn svg(size: (u32, u32), draw: impl FnOnce(&Area) -> Plot) -> Result<String, Failure> {
    let mut buf = String::new();
    let result: Plot = (|| {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
        Ok(())
    })();
    result.map_err(|e| Failure::internal(format!("drawing failed: {e}")))?;
    Ok(buf)
}

pub(crate) fn font(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().into()
}

/// `c` mixed with white: `alpha` of `c` (opaque, so overlapping cells show no seams).
pub(crate) fn tint(c: RGBColor, alpha: f64) -> RGBColor {
    let mix = |v: u8| (255.0 - alpha * (255.0 - v as f64)).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// The colour of a verdict at full strength (the verdict swatch of a snapshot).
pub(crate) fn verdict_hue(v: Verdict) -> RGBColor {
    rgb(VERDICT_RGB[v.code() as usize])
}

/// The colour of a verdict's map cells: its hue, tinted.
pub(crate) fn verdict_colour(v: Verdict) -> RGBColor {
    tint(verdict_hue(v), 0.6)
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

/// The grid behind a chart's data.
pub(crate) enum Grid {
    /// None (the maps, whose cells fill the plot).
    None,
    /// Faint lines at the labelled ticks.
    Faint,
    /// Grey lines at the labelled ticks, white between them.
    Grey,
}

/// Draws the axes every chart has: the descriptions `desc` (x, y), tick labels with
/// `decimals` (x, y) decimals, and `grid`; `small` for the small panels of the body (smaller
/// fonts, five labels an axis).
pub(crate) fn draw_axes(
    chart: &mut Chart,
    desc: [&str; 2],
    decimals: [usize; 2],
    small: bool,
    grid: Grid,
) -> Plot {
    let (labels, descs) = if small {
        (TICK_SIZE - 2, TICK_SIZE)
    } else {
        (TICK_SIZE, LABEL_SIZE)
    };
    let x = |v: &f64| tick(*v, decimals[0]);
    let y = |v: &f64| tick(*v, decimals[1]);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(desc[0])
        .y_desc(desc[1])
        .label_style(font(labels))
        .axis_desc_style(font(descs))
        .x_label_formatter(&x)
        .y_label_formatter(&y);
    if small {
        mesh.x_labels(5).y_labels(5);
    }
    match grid {
        Grid::None => mesh.disable_mesh(),
        Grid::Faint => mesh
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08)),
        Grid::Grey => mesh.light_line_style(WHITE).bold_line_style(GREY.mix(0.2)),
    };
    mesh.draw()?;
    Ok(())
}

/// The links at `poses` on `chart`: each outline filled with `colour` and drawn in it, at
/// opacity `alpha`.
pub(crate) fn draw_body(
    chart: &mut Chart,
    poses: &[[f64; 3]],
    b: f64,
    colour: RGBColor,
    alpha: f64,
) -> Plot {
    for p in poses {
        let mut outline = ellipse_outline(b, *p);
        let fill = Polygon::new(outline.clone(), colour.mix(0.35 * alpha).filled());
        chart.draw_series(std::iter::once(fill))?;
        outline.push(outline[0]);
        let edge = PathElement::new(outline, colour.mix(alpha).stroke_width(2));
        chart.draw_series(std::iter::once(edge))?;
    }
    Ok(())
}

/// How far a picture of a chain of `links` links reaches from its centre: the straight body's
/// half-length plus a margin (the half-width of a snapshot's window).
pub(crate) fn body_reach(links: usize) -> f64 {
    links as f64 * SEMI_MAJOR + 0.6
}

/// A chart on `area` (`margin` pixels around it, label areas for axes if `axes`) centred on
/// `c` with equal scales on both axes, covering at least `half` (x, y) either way: built once
/// to learn its plotting area's size, then with the ranges that fit.
pub(crate) fn centred_chart<'a, 'b>(
    area: &'a Area<'b>,
    c: (f64, f64),
    half: (f64, f64),
    margin: u32,
    axes: bool,
) -> Result<Chart<'a, 'b>, Box<dyn std::error::Error>> {
    let labels = if axes { (34, 44) } else { (0, 0) };
    let builder = |ranges: (Range<f64>, Range<f64>)| {
        ChartBuilder::on(area)
            .margin(margin)
            .x_label_area_size(labels.0)
            .y_label_area_size(labels.1)
            .build_cartesian_2d(ranges.0, ranges.1)
    };
    let px = builder((0.0..1.0, 0.0..1.0))?
        .plotting_area()
        .dim_in_pixel();
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let scale = (2.0 * half.0 / w).max(2.0 * half.1 / h);
    let (hx, hy) = (0.5 * scale * w, 0.5 * scale * h);
    Ok(builder(((c.0 - hx)..(c.0 + hx), (c.1 - hy)..(c.1 + hy)))?)
}

/// The eigenvalues of a sweep in `k` as lines by rank: `points` are `(k, eigenvalues as
/// [re, im])`, and line `j` joins the `j`-th largest `part` (0 real, 1 imaginary) at every `k`
/// (the core's rule, [`linkfish::output::ranked`]).
pub(crate) fn ranked_lines<'a>(
    points: impl Iterator<Item = (f64, &'a [[f64; 2]])>,
    part: usize,
) -> Vec<Vec<(f64, f64)>> {
    let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
    for (k, ev) in points {
        let vals = linkfish::output::ranked(ev, part);
        lines.resize_with(lines.len().max(vals.len()), Vec::new);
        for (line, v) in lines.iter_mut().zip(vals) {
            line.push((k, v));
        }
    }
    lines
}

/// The legend box every figure uses: at `position`, tick-size labels, white, black border.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Plot
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font(font(TICK_SIZE))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
