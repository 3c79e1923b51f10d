//! The paper's parameter sets, in one place: the body and runs of Figs. 2 to 6 of Jing & Kanso,
//! "Stability of a submerged deformable body" (DETC2009-86911), the verdicts the paper states
//! for them, the explorer page's one-click presets built from them, and the page's default
//! state and map ranges. The figures (`linkfish figures`), the tests and the page (through the
//! wasm `presets()` and `defaults()`) all read them here.

use crate::error::Result;
use crate::stability::Verdict;

/// Aspect ratio of the paper's eigenvalue plot (Fig. 2) and of all its runs (Figs. 4 and 6).
pub const B: f64 = 0.2;
/// Initial speed of the paper's runs (every link translating along the axis of link
/// `ceil(N/2)`), in units of `U`.
pub const SPEED: f64 = 1.0;
/// The `b` range of the paper's maps (Figs. 3 and 5), from just above 0.
pub const MAP_B_RANGE: [f64; 2] = [0.01, 1.5];
/// The `k` range of the two-link map (Fig. 3).
pub const MAP_K_RANGE: [f64; 2] = [0.0, 2.0];
/// The upper end of `k` of the three-link map (Fig. 5).
pub const MAP_K_MAX_THREE: f64 = 3.0;
/// The upper end of `k` of the eigenvalue plot (Fig. 2).
pub const EIGEN_K_MAX: f64 = 1.0;

/// One of the paper's sets of three nonlinear runs: one body, one initial shape, three
/// stiffnesses, of which the middle one is stable (Fig. 4: two links, Fig. 6: three).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSet {
    /// The paper's figure number.
    pub figure: u32,
    /// Number of links.
    pub links: usize,
    /// The three uniform stiffnesses, ascending.
    pub ks: [f64; 3],
    /// The verdict the paper states for each.
    pub expect: [Verdict; 3],
    /// Initial joint angles (radians).
    pub theta0: &'static [f64],
    /// Length of the runs.
    pub t_end: f64,
}

/// Fig. 4: two links, b = 0.2, `q0 = [1, 0, 0, 0.001, 0]`, t in [0, 50]; k = 0.2 unstable,
/// 0.4 stable, 0.6 unstable.
pub const FIG4: RunSet = RunSet {
    figure: 4,
    links: 2,
    ks: [0.2, 0.4, 0.6],
    expect: [Verdict::Flutter, Verdict::Stable, Verdict::Divergence],
    theta0: &[0.001],
    t_end: 50.0,
};

/// Fig. 6: three links, b = 0.2, `q0 = [1, 0, 0, 0.01, 0, -0.02, 0]`, t in [0, 100]; k = 0.4
/// unstable, 0.8 stable, 1.2 unstable.
pub const FIG6: RunSet = RunSet {
    figure: 6,
    links: 3,
    ks: [0.4, 0.8, 1.2],
    expect: [Verdict::Flutter, Verdict::Stable, Verdict::Divergence],
    theta0: &[0.01, -0.02],
    t_end: 100.0,
};

/// One of the page's one-click presets: a state of the paper and the verdict it states.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    /// Identifier (`fig2`, `fig4-k0.2`, ...).
    pub id: String,
    /// The figure it reproduces (`Fig. 2`, ...).
    pub figure: String,
    /// What it shows, in words.
    pub label: String,
    /// Number of links.
    pub links: usize,
    /// Uniform stiffness.
    pub k: f64,
    /// Initial joint angles.
    pub theta0: &'static [f64],
    /// Simulation length.
    pub t_end: f64,
    /// Upper end of the map's `k` range.
    pub k_max: f64,
    /// The verdict the paper states.
    pub expect: Verdict,
    /// The stiffnesses whose runs the figure draws together (Figs. 4a and 6a), if any.
    pub compare: Option<[f64; 3]>,
}

/// The presets of Figs. 2 to 6, in order.
pub fn presets() -> Vec<Preset> {
    let words = |links: usize| if links == 2 { "two" } else { "three" };
    let fig2 = Preset {
        id: "fig2".into(),
        figure: "Fig. 2".into(),
        label: format!("eigenvalues against k, N = 2, b = {B}"),
        links: FIG4.links,
        k: FIG4.ks[1],
        theta0: FIG4.theta0,
        t_end: FIG4.t_end,
        k_max: EIGEN_K_MAX,
        expect: FIG4.expect[1],
        compare: None,
    };
    let map = |set: &RunSet, figure: u32, k_max: f64| Preset {
        id: format!("fig{figure}"),
        figure: format!("Fig. {figure}"),
        label: format!("(b, k) map, {} links", words(set.links)),
        k: set.ks[1],
        expect: set.expect[1],
        k_max,
        ..run(set, 1, k_max)
    };
    let mut all = vec![fig2, map(&FIG4, 3, MAP_K_RANGE[1])];
    all.extend((0..3).map(|i| run(&FIG4, i, MAP_K_RANGE[1])));
    all.push(map(&FIG6, 5, MAP_K_MAX_THREE));
    all.extend((0..3).map(|i| run(&FIG6, i, MAP_K_MAX_THREE)));
    all
}

fn run(set: &RunSet, i: usize, k_max: f64) -> Preset {
    let k = set.ks[i];
    let expect = set.expect[i];
    Preset {
        id: format!("fig{}-k{k}", set.figure),
        figure: format!("Fig. {}", set.figure),
        label: format!(
            "N = {}, k = {k} ({})",
            set.links,
            if expect.is_stable() {
                "stable"
            } else {
                "unstable"
            }
        ),
        links: set.links,
        k,
        theta0: set.theta0,
        t_end: set.t_end,
        k_max,
        expect,
        compare: Some(set.ks),
    }
}

/// Number of equally spaced `b` of the trapezoidal rule of [`region_stats`] (the paper's
/// Table 1 as `linkfish figures` recomputes it).
pub const TABLE_B_POINTS: usize = 400;

/// The statistics of the stable region of uniform `k` for `b < 1` that the paper's Table 1
/// summarises, with `b` from `B_MIN` to `1 - B_MIN` and `k` in `(0, k_max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionStats {
    /// Whether some `b < 1` has a stable `k` (for one link: whether it is stable at all).
    pub can_be_stable: bool,
    /// Area of the stable region in the `(b, k)` plane: the trapezoidal integral over `b` of
    /// the total width of the stable intervals.
    pub area: f64,
    /// The `k`-centroid of that region, `None` if it is empty.
    pub mean_k: Option<f64>,
}

/// [`RegionStats`] of `links` links from the stable intervals
/// ([`crate::boundary::stable_intervals`]) at `points` equally spaced `b` (at least 2).
pub fn region_stats(links: usize, k_max: f64, points: usize) -> Result<RegionStats> {
    let b_min = crate::params::limits::B_MIN;
    let bs = crate::map::Axis::b(b_min, 1.0 - b_min, points.max(2))?;
    let h = (bs.hi - bs.lo) / (bs.count - 1) as f64;
    let trapezoid = |v: &[f64]| h * (v.iter().sum::<f64>() - 0.5 * (v[0] + v[v.len() - 1]));
    let columns = bs
        .values()
        .iter()
        .map(|&b| crate::boundary::stable_intervals(links, b, k_max))
        .collect::<Result<Vec<_>>>()?;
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
    Ok(RegionStats {
        can_be_stable: columns.iter().any(|c| !c.is_empty()),
        area,
        mean_k: (area > 0.0).then(|| trapezoid(&moments) / area),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Model;

    #[test]
    fn every_preset_has_the_paper_verdict() {
        let presets = presets();
        assert_eq!(presets.len(), 9);
        for p in &presets {
            let s = crate::stability::spectrum(&Model::uniform(p.links, B, p.k).unwrap()).unwrap();
            assert_eq!(s.verdict, p.expect, "{}", p.id);
            assert_eq!(p.theta0.len(), p.links - 1, "{}", p.id);
        }
        let ids: Vec<&str> = presets.iter().map(|p| p.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "fig2",
                "fig3",
                "fig4-k0.2",
                "fig4-k0.4",
                "fig4-k0.6",
                "fig5",
                "fig6-k0.4",
                "fig6-k0.8",
                "fig6-k1.2"
            ]
        );
    }

    #[test]
    fn region_stats_of_table_1() {
        // One rigid ellipse is never stable for b < 1; two links have a region of positive
        // area whose k-centroid lies inside the searched range.
        let one = region_stats(1, 2.0, 21).unwrap();
        assert_eq!(
            (one.can_be_stable, one.area, one.mean_k),
            (false, 0.0, None)
        );
        let two = region_stats(2, 2.0, 21).unwrap();
        assert!(two.can_be_stable && two.area > 0.01, "{two:?}");
        let mean = two.mean_k.unwrap();
        assert!(mean > 0.0 && mean < 2.0, "{two:?}");
    }
}
