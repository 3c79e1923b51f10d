//! Fig. 2: the eigenvalues of steady swimming against a uniform `k`, two links, `b = 0.2`.

use super::*;

/// Fig. 2: `k = i / FIG2_DIVISIONS` for `i = FIG2_FIRST..=FIG2_DIVISIONS` (0.01 to 1).
pub(crate) const FIG2_DIVISIONS: usize = 300;

pub(crate) const FIG2_FIRST: usize = 3;

/// An eigenvalue sweep in `k` as Fig. 2 and the snapshot's eigenvalue view draw it, under
/// `title`: the real parts above (`split` pixels high), the imaginary parts below with the `k`
/// axis `xdesc`, each a [`sweep_panel`] of the ranked lines ([`ranked_lines`]) of the
/// non-zero eigenvalues `spectra` (`(k, eigenvalues)`) over `k` with the stable `window`
/// shaded; `each(chart, half-height)` adds to a panel. With a `legend` (the window's label, each panel's legend position), the
/// window and the lines are labelled and each panel's legend drawn.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep_panels<'b>(
    root: &Area<'b>,
    title: &str,
    split: u32,
    (k, decimals, xdesc): ([f64; 2], usize, &str),
    spectra: &[(f64, &[[f64; 2]])],
    window: &[[f64; 2]],
    legend: Option<(&str, [SeriesLabelPosition; 2])>,
    mut each: impl for<'a> FnMut(&mut Chart<'a, 'b>, f64) -> Plot,
) -> Plot {
    let root = root.titled(title, font(TITLE_SIZE))?;
    let (top, bottom) = root.split_vertically(split);
    let panels = [
        (&top, "Re(λ)", BLUE, ""),
        (&bottom, "Im(λ)", VERMILLION, xdesc),
    ];
    for (i, (area, name, colour, xdesc)) in panels.into_iter().enumerate() {
        let panel = (name, colour, xdesc);
        let lines = ranked_lines(spectra.iter().copied(), i);
        let count = lines.len();
        let labels = legend.as_ref().map(|(w, _)| {
            (
                w.to_string(),
                format!("{name} of the {count} non-zero eigenvalues"),
            )
        });
        let (mut chart, y) = sweep_panel(area, k, decimals, panel, &lines, window, labels)?;
        each(&mut chart, y)?;
        if let Some((_, at)) = &legend {
            draw_legend(&mut chart, at[i].clone())?;
        }
    }
    Ok(())
}

/// One panel of [`sweep_panels`]: axes over `k` (ticks with `decimals` decimals) and a
/// symmetric range holding every line, the stable `window` shaded, and the ranked eigenvalue
/// `lines` drawn in `colour`. `labels` (window, first line) label them for a legend. Returns
/// the chart and the half-height of its range.
fn sweep_panel<'a, 'b>(
    area: &'a Area<'b>,
    [k0, k1]: [f64; 2],
    decimals: usize,
    (name, colour, xdesc): (&str, RGBColor, &str),
    lines: &[Vec<(f64, f64)>],
    window: &[[f64; 2]],
    labels: Option<(String, String)>,
) -> Result<(Chart<'a, 'b>, f64), Box<dyn std::error::Error>> {
    let (_, hi) = min_max(lines.iter().flatten().map(|p| p.1.abs()));
    let y = 1.1 * hi.max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(if xdesc.is_empty() { 30 } else { 48 })
        .y_label_area_size(70)
        .build_cartesian_2d(k0..k1, -y..y)?;
    draw_axes(&mut chart, [xdesc, name], [decimals, 1], false, Grid::Faint)?;
    let shade = SKY_BLUE.mix(0.25).filled();
    for (i, iv) in window.iter().enumerate() {
        let s = chart.draw_series(std::iter::once(Rectangle::new(
            [(iv[0].max(k0), -y), (iv[1].min(k1), y)],
            shade,
        )))?;
        if let (0, Some((text, _))) = (i, &labels) {
            s.label(text.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], shade));
        }
    }
    for (i, line) in lines.iter().enumerate() {
        let s = chart.draw_series(LineSeries::new(
            line.iter().copied(),
            colour.stroke_width(2),
        ))?;
        if let (0, Some((_, text))) = (i, &labels) {
            s.label(text.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
        }
    }
    Ok((chart, y))
}

pub(crate) fn figure_2(out: &mut Output) -> Result<(), Failure> {
    let links = 2;
    let ks: Vec<f64> = (FIG2_FIRST..=FIG2_DIVISIONS)
        .map(|i| i as f64 / FIG2_DIVISIONS as f64)
        .collect();
    let mut rows = Vec::with_capacity(ks.len());
    for &k in &ks {
        let s = stability::spectrum(&Model::uniform(links, PAPER_B, k)?)?;
        rows.push((k, s.verdict, s.growth_rate, s.nonzero_eigenvalues()));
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

    let spectra: Vec<_> = rows.iter().map(|r| (r.0, r.3.as_slice())).collect();
    let window_label = format!("stable window {}", intervals_text(&window, 4));
    let doc = svg((900, 760), |root| {
        sweep_panels(
            root,
            "Fig. 2: two links, b = 0.2: non-zero eigenvalues of the linearisation",
            355,
            ([0.0, 1.0], 1, "k (joint stiffness, paper units)"),
            &spectra,
            &window,
            Some((
                &window_label,
                [
                    SeriesLabelPosition::UpperRight,
                    SeriesLabelPosition::UpperLeft,
                ],
            )),
            |chart, y| {
                let marks = FIG4.ks.map(|k| {
                    DashedPathElement::new(vec![(k, -y), (k, y)], 5, 4, GREY.stroke_width(1))
                });
                chart
                    .draw_series(marks)?
                    .label("k = 0.2, 0.4, 0.6 (the paper's runs)")
                    .legend(|(x, y)| {
                        DashedPathElement::new(
                            vec![(x, y), (x + 18, y)],
                            5,
                            4,
                            GREY.stroke_width(1),
                        )
                    });
                Ok(())
            },
        )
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
