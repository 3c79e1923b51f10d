//! Figs. 4 and 6: the paper's nonlinear runs, kinetic energy (a) and snapshots (b).

use super::*;

pub(crate) fn simulate_set(set: &RunSet) -> Result<Vec<Run>, Failure> {
    set.ks
        .iter()
        .map(|&k| {
            let model = Model::uniform(set.links, PAPER_B, k)?;
            let run = Run::new(k, model, set.theta0.to_vec(), paper::SPEED, set.t_end)?;
            match &run.trajectory.error {
                Some(e) => Err(Failure::internal(format!(
                    "{} links, k = {k}: {e}",
                    set.links
                ))),
                None => Ok(run),
            }
        })
        .collect()
}

pub(crate) fn run_figures(out: &mut Output, set: &RunSet) -> Result<(), Failure> {
    let runs = simulate_set(set)?;
    let number = set.figure;
    let times: Vec<String> = (0..simulate::SNAPSHOTS)
        .map(|j| simulate::snapshot_label(j, Some(set.t_end)))
        .collect();
    let links_word = if set.links == 2 { "two" } else { "three" };
    let theta0 = list(set.theta0);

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
                r.trajectory.kinetic_energy_variation(),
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
    // Every run of a set has the same samples, so the same snapshots.
    let idx = runs[0].trajectory.snapshot_indices();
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

pub(crate) fn max_abs_theta(r: &Run) -> f64 {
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
    let desc = [
        "t (paper units, a/U)",
        "kinetic energy T (bodies and fluid)",
    ];
    draw_axes(&mut chart, desc, [1, decimals], false, Grid::Faint)?;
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
                r.trajectory.kinetic_energy_variation()
            ))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

pub(crate) fn draw_snapshots(
    root: &Area,
    title: &str,
    runs: &[Run],
    set: &RunSet,
    idx: &[usize; 4],
) -> Plot {
    let root = root.titled(title, font(TITLE_SIZE))?;
    let b = PAPER_B;
    let half = body_reach(set.links);
    let panels = root.split_evenly((runs.len(), idx.len()));
    for (row, (r, &colour)) in runs.iter().zip(&RUN_COLOURS).enumerate() {
        for (col, &i) in idx.iter().enumerate() {
            let area = &panels[row * idx.len() + col];
            let area = area.titled(
                &format!(
                    "{}, t = {}",
                    r.label(),
                    simulate::snapshot_label(col, Some(set.t_end))
                ),
                font(TICK_SIZE + 1),
            )?;
            let poses = &r.trajectory.poses[i];
            let centre = centroid(poses);
            let mut chart = centred_chart(&area, centre, (half, half), 6, true)?;
            draw_axes(&mut chart, ["x", "y"], [1, 1], true, Grid::Faint)?;
            // The path of the body's centre so far (within the window).
            let path: Vec<(f64, f64)> = r.trajectory.poses[..=i]
                .iter()
                .map(|ps| centroid(ps))
                .filter(|p| (p.0 - centre.0).abs() < half * 1.6 && (p.1 - centre.1).abs() < half)
                .collect();
            if path.len() > 1 {
                chart.draw_series(std::iter::once(PathElement::new(
                    path,
                    GREY.mix(0.7).stroke_width(1),
                )))?;
            }
            draw_body(&mut chart, poses, b, colour, 1.0)?;
        }
    }
    Ok(())
}
