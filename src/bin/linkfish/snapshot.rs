//! `linkfish snapshot --view VIEW --state QUERY --out FILE.svg`: one view of the explorer (or of
//! a `<linkfish-view>` element) for one state, as a static SVG: the picture to ship in printed
//! notes, or inside the element as its fallback for readers without JavaScript.
//!
//! The state is the explorer's URL query (`n=2&b=0.2&k=0.4&...`, the element's attributes),
//! parsed by the core's [`linkfish::embed::EmbedState`], so the CLI, a link and an element
//! accept the same values with the same messages. The views:
//!
//! | view | picture |
//! |---|---|
//! | `map` | stability map over the state's `b` and `k` ranges, boundary curves, the point |
//! | `eigen` | real and imaginary parts of the eigenvalues against a uniform `k`, stable `k` shaded |
//! | `animation` | the body at eight times of the run, in the inertial frame, with the head's path |
//! | `energy` | kinetic energy against time |
//! | `snapshots` | the body at `t = 0, T/3, 2T/3, T`, each centred on itself |
//! | `limit` | the stable regions in the `(b, kappa)` plane of the long-chains view's chains and the state's `N` over the state's `b` range, the continuum (beam) model, the state's point |
//! | `verdict` | the verdict and growth rate in words |
//!
//! On success stdout carries one JSON object `{"file", "bytes", "view", "state", "summary"}`.

use crate::figures::{
    self, BLUE, Failure, GREY, Grid, Mark, Plot, Run, TICK_SIZE, TITLE_SIZE, draw_axes, draw_body,
    font, min_max, svg,
};
use clap::Args;
use linkfish::embed::{self, EmbedState};
use linkfish::stability::{self, Verdict};
use linkfish::state::PageState;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use serde_json::json;
use std::path::PathBuf;

/// Renders one view for one state to SVG (a static copy of a `<linkfish-view>` element).
#[derive(Args, Debug)]
#[command(after_help = format!(
    "The state takes the explorer URL's keys ({}), with the same defaults and checks, e.g. \
     --state 'n=3&b=0.2&k=0.8&theta0=0.01,-0.02&t=100'. Output: on success, stdout carries one \
     JSON object {{\"file\", \"bytes\", \"view\", \"state\", \"summary\"}}. Bad input exits \
     with status 2 and one error line on stderr.",
    embed::keys()[1..].join(", ")
))]
pub struct SnapshotArgs {
    #[arg(long, value_name = "VIEW", default_value = embed::DEFAULT_VIEW,
          help = format!("The view: {}", embed::views().join(", ")))]
    pub view: String,
    /// The state as a URL query (the element's attributes), e.g. 'n=2&b=0.2&k=0.4'
    #[arg(
        long,
        value_name = "QUERY",
        default_value = "",
        allow_hyphen_values = true
    )]
    pub state: String,
    /// The SVG file to write (its directory must exist)
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

/// Map cells per axis, and the number of b values of the boundary curves.
const MAP_B_CELLS: usize = 120;
const MAP_K_CELLS: usize = 90;
const BOUNDARY_COLUMNS: usize = 160;
/// Bodies drawn along the path in the animation picture.
const STROBE: usize = 8;

/// Renders the view, writes the file and returns the JSON line.
pub fn run(args: &SnapshotArgs) -> Result<String, Failure> {
    let query = format!("view={}&{}", args.view, args.state.trim_start_matches('?'));
    let (embed, errors) = EmbedState::parse(&query);
    if !errors.is_empty() {
        let all: Vec<String> = errors.iter().map(|e| e.message.clone()).collect();
        return Err(Failure::input(all.join("; ")));
    }
    let s = &embed.state;
    let decoupled_only = ["map", "limit"].contains(&embed.view.as_str());
    if decoupled_only && s.hydro != linkfish::Hydro::Decoupled {
        return Err(Failure::input(format!(
            "view: the static {} view computes the decoupled model only (hydro = decoupled)",
            embed.view
        )));
    }
    let (doc, summary) = match embed.view.as_str() {
        "map" => map_view(s)?,
        "eigen" => eigen_view(s)?,
        "animation" | "energy" | "snapshots" => run_view(s, &embed.view)?,
        "limit" => figures::limit::view(s.links, s.b, mean(s), s.b_range)?,
        "verdict" => verdict_view(s)?,
        other => {
            return Err(Failure::input(format!(
                "view: '{other}' has no static picture in this version of linkfish"
            )));
        }
    };
    std::fs::write(&args.out, &doc)
        .map_err(|e| Failure::input(format!("out: cannot write '{}' ({e})", args.out.display())))?;
    Ok(json!({
        "file": args.out.display().to_string(),
        "bytes": doc.len(),
        "view": embed.view,
        "state": s.to_query(),
        "summary": summary,
    })
    .to_string())
}

/// The state's `k` as a view of uniform `k` marks it ([`PageState::k_mark`]; 0 for one link,
/// which has none).
fn mean(s: &PageState) -> f64 {
    s.k_mark().unwrap_or(0.0)
}

fn verdict_text(v: Verdict, growth: f64) -> String {
    if v.is_stable() {
        "stable".into()
    } else {
        format!("{}, growth rate {growth:.3}", v.as_str())
    }
}

/// Refuses a view of uniform `k` (`what` names it) for one link, which has no joint.
fn needs_joint(s: &PageState, what: &str) -> Result<(), Failure> {
    if s.links >= 2 {
        return Ok(());
    }
    let why = format!("view: the {what} needs at least 2 links (one rigid ellipse has no k)");
    Err(Failure::input(why))
}

fn map_view(s: &PageState) -> Result<(String, String), Failure> {
    needs_joint(s, "map")?;
    let k_search = s.k_search();
    let (m, curves) = figures::region_map(
        s.links,
        s.b_range,
        s.k_range,
        [MAP_B_CELLS, MAP_K_CELLS],
        BOUNDARY_COLUMNS,
        k_search,
    )?;
    let (mark, spectrum) = Mark::of(&s.model()?, mean(s), |sp| {
        verdict_text(sp.verdict, sp.growth_rate)
    })?;
    let marks = [mark];
    let title = format!("Stability map, N = {}", s.links);
    let caption = format!("{} (filled: stable)", s.summary());
    let doc = figures::map_svg(
        &title,
        &m,
        &curves,
        [s.b_range, s.k_range],
        &marks,
        &caption,
    )?;
    let stable = m.verdict.iter().filter(|v| v.is_stable()).count();
    Ok((
        doc,
        format!(
            "stability map, {} x {} cells, {stable} stable; {}: {}",
            m.b.len(),
            m.k.len(),
            s.summary(),
            spectrum.verdict.as_str()
        ),
    ))
}

fn eigen_view(s: &PageState) -> Result<(String, String), Failure> {
    needs_joint(s, "eigenvalue sweep")?;
    // The page's sweep of this state (its eigenSweep request).
    let sweep = s.sweep_request()?.run()?;
    let ks = sweep.k.values();
    let rows: Vec<_> = sweep
        .spectra
        .iter()
        .map(|sp| sp.nonzero_eigenvalues())
        .collect();
    let window = sweep.intervals.unwrap_or(Ok(Vec::new()))?;
    let spectra: Vec<_> = ks
        .iter()
        .copied()
        .zip(rows.iter().map(Vec::as_slice))
        .collect();
    let k_now = mean(s);
    let title = format!(
        "Eigenvalues against uniform k, N = {}, b = {}",
        s.links, s.b
    );
    let doc = svg((900, 700), |root| {
        figures::sweep_panels(
            root,
            &title,
            330,
            (s.k_range, 2, "k (uniform joint stiffness)"),
            &spectra,
            &window,
            None,
            |chart, y| {
                let now = DashedPathElement::new(vec![(k_now, -y), (k_now, y)], 5, 4, BLACK);
                chart.draw_series(std::iter::once(now))?;
                Ok(())
            },
        )
    })?;
    Ok((
        doc,
        format!(
            "eigenvalues at {} values of k, N = {}, b = {}: stable k {}",
            ks.len(),
            s.links,
            s.b,
            figures::intervals_text(&window, 4)
        ),
    ))
}

fn run_view(s: &PageState, view: &str) -> Result<(String, String), Failure> {
    let run = Run::new(mean(s), s.model()?, s.theta0.clone(), s.speed, s.t_end)?;
    let stopped = run.trajectory.error.as_ref().map(|e| e.to_string());
    let title = format!(
        "{}, theta0 = {:?}, t = 0 to {}",
        s.summary(),
        s.theta0,
        s.t_end
    );
    let doc = match view {
        "energy" => svg((900, 480), |root| {
            figures::draw_energy(root, &title, std::slice::from_ref(&run), s.t_end)
        })?,
        "snapshots" => svg((1000, 300), |root| draw_snapshots(root, &title, &run, s))?,
        _ => svg((1000, 420), |root| draw_strobe(root, &title, &run, s))?,
    };
    let mut summary = format!(
        "{view} of a run to t = {}: {}; energy drift {:.1e}",
        s.t_end,
        s.summary(),
        run.trajectory.energy_drift
    );
    if let Some(e) = stopped {
        summary.push_str(&format!("; stopped early: {e}"));
    }
    Ok((doc, summary))
}

fn draw_snapshots(root: &figures::Area, title: &str, run: &Run, s: &PageState) -> Plot {
    let root = root.titled(title, font(TICK_SIZE + 3))?;
    let tr = &run.trajectory;
    let idx = tr.snapshot_indices();
    let half = figures::body_reach(s.links);
    let panels = root.split_evenly((1, idx.len()));
    for (area, &i) in panels.iter().zip(&idx) {
        let area = area.titled(&format!("t = {:.4}", tr.t[i]), font(TICK_SIZE))?;
        let centre = figures::centroid(&tr.poses[i]);
        let mut chart = figures::centred_chart(&area, centre, (half, half), 6, false)?;
        draw_body(&mut chart, &tr.poses[i], s.b, BLUE, 1.0)?;
    }
    Ok(())
}

fn draw_strobe(root: &figures::Area, title: &str, run: &Run, s: &PageState) -> Plot {
    let root = root.titled(title, font(TICK_SIZE + 3))?;
    let tr = &run.trajectory;
    let centres: Vec<(f64, f64)> = tr.poses.iter().map(|p| figures::centroid(p)).collect();
    let reach = figures::body_reach(s.links);
    let (x0, x1) = min_max(centres.iter().map(|c| c.0));
    let (y0, y1) = min_max(centres.iter().map(|c| c.1));
    let mid = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    // The whole path and the body's reach inside.
    let half = (0.5 * (x1 - x0) + reach, 0.5 * (y1 - y0) + reach);
    let mut chart = figures::centred_chart(&root, mid, half, 10, true)?;
    draw_axes(&mut chart, ["x", "y"], [0, 0], true, Grid::Faint)?;
    chart.draw_series(std::iter::once(PathElement::new(
        centres.clone(),
        GREY.mix(0.8).stroke_width(1),
    )))?;
    let last = tr.t.len() - 1;
    for j in 0..STROBE {
        let i = j * last / (STROBE - 1);
        let alpha = 0.25 + 0.75 * j as f64 / (STROBE - 1) as f64;
        draw_body(&mut chart, &tr.poses[i], s.b, BLUE, alpha)?;
    }
    Ok(())
}

fn verdict_view(s: &PageState) -> Result<(String, String), Failure> {
    let sp = stability::spectrum(&s.model()?)?;
    let word = verdict_text(sp.verdict, sp.growth_rate);
    let colour = figures::verdict_hue(sp.verdict);
    let line = format!("{word} — {}", s.summary());
    let doc = svg((760, 56), |root| -> Plot {
        root.draw(&Rectangle::new([(8, 10), (22, 46)], colour.filled()))?;
        root.draw(&Text::new(line.clone(), (32, 18), font(TITLE_SIZE)))?;
        Ok(())
    })?;
    Ok((doc, line))
}
