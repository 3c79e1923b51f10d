//! The stable region as `N -> infinity` (the paper's "future work", Sec. 5): the reference
//! stiffness `k_ref(N)`, the ladder of chains `N = 2, 3, 4, 6, ..., 64`, Richardson
//! extrapolation of each window end in its measured order, and the comparison with the
//! continuum model of [`crate::continuum`]. Derivations and tables: `docs/continuum.md`.
//!
//! # The reference stiffness
//! A divergence end is where `det A' = 0`: a steady, deformed state exists (`lambda = 0`).
//! In it every link translates without rotating (`v_y` row: `P_xe dOmega = 0`), so each link's
//! momentum is constant and the hinge forces vanish; the `Omega` row then makes the mean angle
//! of attack zero, and each link balances its Munk moment `(m2 - m1) U^2 beta_i` against the
//! springs: `k (theta_i - theta_{i-1}) + (m2 - m1) U^2 beta_i = 0`, `theta_i = beta_{i+1} -
//! beta_i`, `theta_0 = theta_N = 0`. That is `k L beta = (m2 - m1) U^2 beta` with `L` the
//! path-graph Laplacian on `N` nodes, whose eigenvalues are `4 sin^2(j pi / 2N)`,
//! `j = 0..N-1` (`j = 0`, the rigid rotation, has zero mean only if `beta = 0`). So the
//! divergence points are, exactly and for every `b` (in paper units `m2 - m1 = 1 - b^2`),
//!
//! ```text
//! k_j(N, b) = (1 - b^2) / (4 sin^2(j pi / 2N)),   j = 1, ..., N - 1,
//! ```
//!
//! and the window's upper end is `j = 1`. Its limit `b -> 0` is the reference stiffness
//! [`k_ref`]`(N) = 1 / (4 sin^2(pi / 2N)) = N^2/pi^2 + 1/12 + O(1/N^2)` (`1/2` for two links,
//! `1` for three, as observed), and in `kappa = k / k_ref(N)` the upper end is `1 - b^2` at
//! every `N`.

use crate::boundary;
use crate::continuum::{self, Beam, BeamLength};
use crate::dynamics::Dynamics;
use crate::error::Result;
use crate::kinematics::theta_dot;
use crate::linearize::Linearization;
use crate::params::{Model, check_count, check_range, limits};
use crate::stability;

/// The ladder of chain lengths: two interleaved doubling sequences (2, 4, 8, ... and
/// 3, 6, 12, ...), so that every `N >= 8` of it ends a Richardson triple `(N/4, N/2, N)`.
pub const LADDER: [usize; 13] = [2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128];
/// Default largest `N` of the ladder.
pub const DEFAULT_N_MAX: usize = 64;
/// Smallest `n_max` accepted: the first Richardson triple is `(2, 4, 8)`.
pub const MIN_N_MAX: usize = 8;
/// The window is searched for `kappa` in `(0, KAPPA_MAX]`, i.e. `k` up to `KAPPA_MAX k_ref(N)`.
pub const KAPPA_MAX: f64 = continuum::KAPPA_MAX;
/// Top of the `kappa` axis the regions are drawn on (`limit.svg` of `linkfish figures`, the
/// long-chains view of the page and of `linkfish snapshot`): just above the window's divergence
/// end, `kappa = 1 - b^2 <= 1`.
pub const KAPPA_AXIS_MAX: f64 = 1.05;
/// Successive values of an end that differ by less than this (relative) are equal: the end
/// does not depend on `N` (the divergence end, exactly `1 - b^2`) and has no order to measure.
pub const CONVERGED_RELATIVE: f64 = 1e-10;

/// The reference stiffness `k_ref(N) = 1 / (4 sin^2(pi / 2N))`: the divergence (upper) end of
/// the stable window of `N` links in the limit `b -> 0` (see the module docs).
pub fn k_ref(links: usize) -> f64 {
    let s = (std::f64::consts::PI / (2.0 * links as f64)).sin();
    1.0 / (4.0 * s * s)
}

/// The chains the long-chains view overlays in the `(b, kappa)` plane (the page's
/// `views=limit`, `linkfish snapshot --view limit`); the current `N` is drawn too.
pub const VIEW_LINKS: [usize; 4] = [2, 3, 8, 16];

/// The `b` columns the long-chains view computes for a chain of `links` links: the cost of a
/// column grows like `N^3`, so longer chains get fewer.
pub fn view_columns(links: usize) -> usize {
    match links {
        0..=16 => 33,
        17..=32 => 17,
        _ => 9,
    }
}

/// The stable region of `links` links in the `(b, kappa)` plane: at every `b` of `b`, the
/// stable `kappa`-intervals on `(0, KAPPA_MAX]` (the boundary curves of `k` on
/// `(0, KAPPA_MAX k_ref(N)]`, divided by `k_ref(N)`).
pub fn kappa_region(links: usize, b: &crate::map::Axis) -> Result<Vec<crate::map::BoundaryColumn>> {
    let kr = k_ref(links);
    let mut cols = crate::map::boundary_curves(links, b, KAPPA_MAX * kr)?;
    for c in &mut cols {
        for iv in &mut c.intervals {
            *iv = [iv[0] / kr, iv[1] / kr];
        }
    }
    Ok(cols)
}

/// Every divergence point `k_j = (1 - b^2) / (4 sin^2(j pi / 2N))`, `j = 1..N-1`, in
/// decreasing order (empty for `b >= 1`, where the Munk moment is not destabilising).
pub fn divergence_points(links: usize, b: f64) -> Vec<f64> {
    let c = 1.0 - b * b;
    if c <= 0.0 {
        return Vec::new();
    }
    (1..links)
        .map(|j| {
            let s = (std::f64::consts::PI * j as f64 / (2.0 * links as f64)).sin();
            c / (4.0 * s * s)
        })
        .collect()
}

/// Zeros of `det A'(k)` for `k` in `[k_lo, k_hi]`, from sign changes of an LU determinant on
/// `scan` equally spaced points refined by Brent's method: no eigenvalues, so independent of
/// the verdict. Since `A' = C'^-1 D'` with `C'` positive definite (a principal block of the
/// mass matrix, and the identity), `det A'` has the sign of `det D'`, which is affine in `k`
/// entry by entry and needs no solve; `sign(det) |det|^(1/dim)` keeps long chains in range.
pub fn determinant_zeros(
    links: usize,
    b: f64,
    k_lo: f64,
    k_hi: f64,
    scan: usize,
) -> Result<Vec<f64>> {
    let dynamics = Dynamics::with_default_reference(&Model::uniform(links, b, 0.0)?)?;
    let d0 = Linearization::at_equilibrium(&dynamics).d;
    let nu = dynamics.velocity_dim();
    let g = |k: f64| -> f64 {
        let mut d = d0.clone();
        for j in 0..links - 1 {
            d[(theta_dot(j), nu + j)] -= k;
        }
        stability::root_determinant(stability::reduce(&d))
    };
    let scan = scan.max(2);
    let ks: Vec<f64> = (0..=scan)
        .map(|i| k_lo + (k_hi - k_lo) * i as f64 / scan as f64)
        .collect();
    let vals: Vec<f64> = ks.iter().map(|&k| g(k)).collect();
    let mut zeros = Vec::new();
    for i in 1..ks.len() {
        if vals[i - 1] * vals[i] < 0.0
            && let Some(z) = continuum::brent(&g, ks[i - 1], ks[i])
        {
            zeros.push(z);
        }
    }
    Ok(zeros)
}

/// One chain of the ladder.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LadderRow {
    /// Number of links N.
    pub links: usize,
    /// `k_ref(N)`.
    pub k_ref: f64,
    /// Stable intervals of `kappa = k / k_ref(N)` in `(0, KAPPA_MAX]`.
    pub kappa_intervals: Vec<[f64; 2]>,
}

/// The ladder's rows for one `b`: [`boundary::stable_intervals`] for every `N` of [`LADDER`]
/// up to `n_max`, searched for `k` in `(0, KAPPA_MAX k_ref(N)]` and divided by `k_ref(N)`.
pub fn ladder(b: f64, n_max: usize) -> Result<Vec<LadderRow>> {
    check_range("b", b, limits::B_MIN, limits::B_MAX)?;
    check_n_max(n_max)?;
    LADDER
        .iter()
        .copied()
        .filter(|&n| n <= n_max)
        .map(|n| ladder_row(n, b))
        .collect()
}

/// One row of [`ladder`].
pub fn ladder_row(links: usize, b: f64) -> Result<LadderRow> {
    let kr = k_ref(links);
    let iv = boundary::stable_intervals(links, b, KAPPA_MAX * kr)?;
    Ok(LadderRow {
        links,
        k_ref: kr,
        kappa_intervals: iv.iter().map(|[lo, hi]| [lo / kr, hi / kr]).collect(),
    })
}

/// Checks `n_max` against `[MIN_N_MAX, limits::MAX_LINKS]`.
pub fn check_n_max(n_max: usize) -> Result<usize> {
    check_count("n_max", n_max, MIN_N_MAX, limits::MAX_LINKS)
}

/// One Richardson step on the triple `(N, 2N, 4N)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Richardson {
    /// The largest `N` of the triple (`4N`).
    pub links: usize,
    /// The measured order `p = log2((v(2N) - v(N)) / (v(4N) - v(2N)))`; `None` when the end
    /// does not change with `N` (to [`CONVERGED_RELATIVE`]) or does not converge monotonically.
    pub order: Option<f64>,
    /// The extrapolant `v(4N) + (v(4N) - v(2N)) / (2^p - 1)` (or `v(4N)` without an order).
    pub value: f64,
}

/// Extrapolation of one sequence of window ends.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Extrapolation {
    /// Every Richardson step, by increasing `N`.
    pub steps: Vec<Richardson>,
    /// The extrapolant of the largest triple.
    pub value: f64,
    /// The spread: the largest difference between it and the extrapolants of the two previous
    /// triples (or, with a single triple, its distance to the last chain's value).
    pub error: f64,
}

/// Richardson extrapolation in the measured order of `values[i]` at `links[i]` (the triples
/// `(N, 2N, 4N)` found among `links`). `None` if there is no triple.
pub fn extrapolate(links: &[usize], values: &[f64]) -> Option<Extrapolation> {
    let at = |n: usize| links.iter().position(|&m| m == n).map(|i| values[i]);
    let mut steps = Vec::new();
    let mut sorted: Vec<usize> = links.to_vec();
    sorted.sort_unstable();
    for &n4 in &sorted {
        if n4 % 4 != 0 {
            continue;
        }
        let (Some(v1), Some(v2), Some(v3)) = (at(n4 / 4), at(n4 / 2), at(n4)) else {
            continue;
        };
        let (d1, d2) = (v2 - v1, v3 - v2);
        let scale = v3.abs().max(f64::MIN_POSITIVE);
        let step = if d2.abs() <= CONVERGED_RELATIVE * scale || d1 / d2 <= 1.0 {
            Richardson {
                links: n4,
                order: None,
                value: v3,
            }
        } else {
            let r = d1 / d2;
            Richardson {
                links: n4,
                order: Some(r.log2()),
                value: v3 + d2 / (r - 1.0),
            }
        };
        steps.push(step);
    }
    let best = *steps.last()?;
    let error = if steps.len() == 1 {
        (best.value - values[links.iter().position(|&m| m == best.links)?]).abs()
    } else {
        steps[steps.len().saturating_sub(3)..]
            .iter()
            .map(|s| (s.value - best.value).abs())
            .fold(0.0, f64::max)
    };
    Some(Extrapolation {
        steps,
        value: best.value,
        error,
    })
}

/// The limit of the stable region at one `b`: what `linkfish limit` prints.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Limit {
    /// The aspect ratio.
    pub b: f64,
    /// The chains of the ladder.
    pub ladder: Vec<LadderRow>,
    /// The extrapolated stable `kappa`-intervals as `N -> infinity`.
    pub kappa_limit: Vec<[f64; 2]>,
    /// The error estimate of each end of [`Limit::kappa_limit`].
    pub kappa_limit_error: Vec<[f64; 2]>,
    /// The continuum model's stable `kappa`-intervals ([`continuum::limit_intervals`]).
    pub continuum_intervals: Vec<[f64; 2]>,
    /// The extrapolation of each end (`[lower, upper]` per interval), with its measured orders.
    #[serde(skip)]
    pub extrapolations: Vec<[Extrapolation; 2]>,
}

/// Extrapolates the ladder's intervals: the rows whose interval count equals that of the
/// largest `N` (a contiguous tail of the ladder) are matched interval by interval, and each
/// end is extrapolated by [`extrapolate`]. Empty if the tail has no Richardson triple.
pub fn extrapolate_ladder(rows: &[LadderRow]) -> Vec<[Extrapolation; 2]> {
    let Some(last) = rows.last() else {
        return Vec::new();
    };
    let count = last.kappa_intervals.len();
    let tail: Vec<&LadderRow> = rows
        .iter()
        .rev()
        .take_while(|r| r.kappa_intervals.len() == count)
        .collect();
    let links: Vec<usize> = tail.iter().map(|r| r.links).collect();
    let mut out = Vec::new();
    for i in 0..count {
        let ends =
            |e: usize| -> Vec<f64> { tail.iter().map(|r| r.kappa_intervals[i][e]).collect() };
        match (extrapolate(&links, &ends(0)), extrapolate(&links, &ends(1))) {
            (Some(lo), Some(hi)) => out.push([lo, hi]),
            _ => return Vec::new(),
        }
    }
    out
}

/// The ladder up to `n_max`, its extrapolation and the continuum model at aspect ratio `b`.
pub fn continuum_limit(b: f64, n_max: usize) -> Result<Limit> {
    let rows = ladder(b, n_max)?;
    let extrapolations = extrapolate_ladder(&rows);
    let continuum_intervals = continuum::limit_intervals(b)?;
    Ok(Limit {
        b,
        kappa_limit: extrapolations
            .iter()
            .map(|[lo, hi]| [lo.value, hi.value])
            .collect(),
        kappa_limit_error: extrapolations
            .iter()
            .map(|[lo, hi]| [lo.error, hi.error])
            .collect(),
        ladder: rows,
        continuum_intervals,
        extrapolations,
    })
}

/// Offset below the divergence end, relative, at which [`closing_b`] tests for a window:
/// outside the verdict's dead band (~1e-9 relative) and far inside any window worth the name.
pub const CLOSING_OFFSET: f64 = 1e-7;

/// A body whose window is tested by [`closing_b`]: a chain of `N` links or the limit beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Body {
    /// `N` links.
    Chain(usize),
    /// The continuum limit ([`continuum::BeamLength::Limit`]).
    Continuum,
}

/// Whether `body` is stable just below its divergence end, at
/// `kappa = (1 - b^2)(1 - CLOSING_OFFSET)`: near the tip of the region the window is
/// `[kappa_flutter, 1 - b^2]`, so this is whether the window is still open.
pub fn open_below_divergence(body: Body, b: f64) -> Result<bool> {
    let kappa = (1.0 - b * b) * (1.0 - CLOSING_OFFSET);
    if kappa <= 0.0 {
        return Ok(false);
    }
    Ok(match body {
        Body::Chain(n) => boundary::KLine::new(n, b)?
            .judge(kappa * k_ref(n))?
            .0
            .is_stable(),
        Body::Continuum => {
            Beam::new(b, BeamLength::Limit, continuum::DEFAULT_MODES)?
                .judge(kappa)?
                .0
        }
    })
}

/// Where the stable region (`b < 1`) closes: the `b` in `[b_lo, b_hi]` at which the window
/// just below the divergence end shuts ([`open_below_divergence`]), by bisection to `tol`.
/// The window must be open at `b_lo` and shut at `b_hi`; otherwise an input error.
pub fn closing_b(body: Body, b_lo: f64, b_hi: f64, tol: f64) -> Result<f64> {
    if !open_below_divergence(body, b_lo)? || open_below_divergence(body, b_hi)? {
        return Err(crate::Error::input(
            "b bracket",
            format!("[{b_lo}, {b_hi}]"),
            "the window must be open at the lower end and shut at the upper",
        ));
    }
    let (mut lo, mut hi) = (b_lo, b_hi);
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if open_below_divergence(body, mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_ref_of_two_and_three_links() {
        assert!((k_ref(2) - 0.5).abs() < 1e-15);
        assert!((k_ref(3) - 1.0).abs() < 1e-15);
        // N^2/pi^2 + 1/12 + O(1/N^2).
        let n = 1000.0;
        let pi2 = std::f64::consts::PI.powi(2);
        assert!((k_ref(1000) - n * n / pi2 - 1.0 / 12.0).abs() < 1e-4);
    }

    #[test]
    fn richardson_recovers_a_known_limit_and_order() {
        let links = [2, 4, 8, 16, 32];
        let values: Vec<f64> = links
            .iter()
            .map(|&n| 0.7 + 0.3 / (n as f64).powi(2))
            .collect();
        let e = extrapolate(&links, &values).unwrap();
        assert!((e.value - 0.7).abs() < 1e-14, "{e:?}");
        for s in &e.steps {
            assert!((s.order.unwrap() - 2.0).abs() < 1e-9, "{s:?}");
        }
        // A constant sequence has no order and no error.
        let e = extrapolate(&links, &[0.96; 5]).unwrap();
        assert_eq!((e.value, e.error), (0.96, 0.0));
        assert!(e.steps.iter().all(|s| s.order.is_none()));
        assert!(extrapolate(&[2, 3, 4], &[1.0, 2.0, 3.0]).is_none());
    }
}
