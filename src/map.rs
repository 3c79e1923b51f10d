//! Stability maps over a `(b, k)` grid (paper Figs. 3 and 5) and the boundary curves that
//! give them crisp edges.
//!
//! A map is computed column by column: for each `b` one [`StiffnessFamily`] factorises the
//! `k`-independent part of the linearisation, and every `k` of the column costs one assembly and
//! one eigen-solve, except for N = 2 and N = 3 where the structure of the spectrum gives a
//! closed form ([`PolynomialColumn`]): `det(lambda I - A'(k)) = q(lambda^2; k)` with
//! `q(mu) = mu^N + e2 mu^(N-1) + e4 mu^(N-2) + ...`, whose coefficients follow from the even power
//! sums `p_2m = tr(A'^2m)` by Newton's identities (the odd ones vanish), and `A'^2 = S0 + k S1 +
//! k^2 S2` makes every `p_2m` an explicit polynomial in `k`, expanded once per column. A cell then
//! costs a few dozen flops: stable iff the discriminant of `q` is >= 0 (all roots real) and all
//! coefficients are >= 0 (then all roots are <= 0), to rounding. Boundary curves are the ends of the stable intervals of
//! [`crate::boundary`] as functions of `b`, located by root-finding rather than read off the grid.

use crate::boundary::KLine;
use crate::error::{Error, Result};
use crate::linearize::StiffnessFamily;
use crate::params::Model;
use crate::params::{check_count, check_range, limits};
use crate::stability;
use crate::stability::Verdict;
use nalgebra::{Complex, DMatrix};

/// An equally spaced axis `lo, ..., hi` with `count` points (`count = 1` means just `lo`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values.
    pub count: usize,
}

impl Axis {
    /// A validated axis named `name` whose values must lie in `[min, max]`.
    pub fn new(name: &str, lo: f64, hi: f64, count: usize, min: f64, max: f64) -> Result<Self> {
        check_range(&format!("{name} lower end"), lo, min, max)?;
        check_range(&format!("{name} upper end"), hi, min, max)?;
        check_count(&format!("{name} count"), count, 1, limits::GRID_AXIS_MAX)?;
        if (count > 1 && lo >= hi) || lo > hi {
            return Err(Error::input(
                format!("{name} range"),
                format!("{lo}:{hi}:{count}"),
                "needs lower end < upper end (or equal ends with count 1)",
            ));
        }
        Ok(Axis { lo, hi, count })
    }

    /// An axis of aspect ratios, within `[B_MIN, B_MAX]`.
    pub fn b(lo: f64, hi: f64, count: usize) -> Result<Self> {
        Axis::new("b", lo, hi, count, limits::B_MIN, limits::B_MAX)
    }

    /// An axis of stiffnesses, within `[0, K_MAX]`.
    pub fn k(lo: f64, hi: f64, count: usize) -> Result<Self> {
        Axis::new("k", lo, hi, count, 0.0, limits::K_MAX)
    }

    /// The `i`-th value.
    pub fn value(&self, i: usize) -> f64 {
        if self.count == 1 {
            self.lo
        } else {
            self.lo + (self.hi - self.lo) * i as f64 / (self.count - 1) as f64
        }
    }

    /// All values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.count).map(|i| self.value(i)).collect()
    }
}

/// A stability map: growth rate and verdict on a grid, one row per `k` value.
#[derive(Debug, Clone)]
pub struct StabilityMap {
    /// The `b` values (columns).
    pub b: Vec<f64>,
    /// The `k` values (rows).
    pub k: Vec<f64>,
    /// Growth rates, row-major: `growth_rate[ik * b.len() + ib]`.
    pub growth_rate: Vec<f64>,
    /// Verdicts, same layout.
    pub verdict: Vec<Verdict>,
}

/// Checks the total size of a grid against [`limits::GRID_CELLS_MAX`].
pub fn check_cells(b: &Axis, k: &Axis) -> Result<()> {
    let cells = b.count.saturating_mul(k.count);
    if cells > limits::GRID_CELLS_MAX {
        return Err(Error::input(
            "grid size",
            format!("{} x {} = {cells} cells", b.count, k.count),
            format!("at most {} cells", limits::GRID_CELLS_MAX),
        ));
    }
    Ok(())
}

/// Largest accepted `eigen-solves * N^3` of one request (about a minute of native computation:
/// one eigen-solve of N = 64 links takes ~7 ms). Maps of N <= 3 use the closed form and are
/// bounded by [`limits::GRID_CELLS_MAX`] alone.
pub const EIGEN_COST_BUDGET: f64 = 2.5e9;

/// Eigen-solves per interval search (scan points plus root-finding), for cost estimates.
pub const SOLVES_PER_INTERVAL_SEARCH: f64 = crate::boundary::SCAN_POINTS as f64 * 1.25;

/// Refuses up front a request of `solves` eigen-solves of `links` links that would exceed
/// [`EIGEN_COST_BUDGET`]; `what` names it in the message.
pub fn check_cost(what: &str, links: usize, solves: f64) -> Result<()> {
    let n3 = (links as f64).powi(3);
    if solves * n3 > EIGEN_COST_BUDGET {
        let max = (EIGEN_COST_BUDGET / n3).floor();
        return Err(Error::input(
            what,
            format!("{solves:.0} eigen-solves for {links} links"),
            format!("too costly: at most {max:.0} for {links} links (reduce the grid or N)"),
        ));
    }
    Ok(())
}

/// Checks the cost of a map of `links` links on the given grid.
pub fn check_map_cost(links: usize, b: &Axis, k: &Axis) -> Result<()> {
    check_cells(b, k)?;
    if links > 3 {
        check_cost("grid size", links, (b.count * k.count) as f64)?;
    }
    Ok(())
}

/// Eigen-solves per column of a boundary computation by continuation (each end followed by a
/// few solves, a coarse scan every few columns), for cost estimates: the first column is a
/// full interval search.
pub const SOLVES_PER_CONTINUED_COLUMN: f64 = 40.0;

/// Checks the cost of boundary curves at `b_count` values of `b` (by continuation: one full
/// interval search, then [`SOLVES_PER_CONTINUED_COLUMN`] per column).
pub fn check_boundary_cost(links: usize, b_count: usize) -> Result<()> {
    let solves =
        SOLVES_PER_INTERVAL_SEARCH + b_count.saturating_sub(1) as f64 * SOLVES_PER_CONTINUED_COLUMN;
    check_cost("b count", links, solves)
}

/// Relative rounding allowance of the closed-form test: the power sums carry errors of about
/// `dim * eps` relative to their own size, amplified by the cancellations of Newton's
/// identities; 1e3 leaves a wide margin while still resolving growth rates of ~1e-6 |A'|.
pub const POLYNOMIAL_TOLERANCE_FACTOR: f64 = 1e3;

/// The closed-form stability test of one map column (one `b`) for N = 2 or 3.
#[derive(Debug, Clone)]
pub struct PolynomialColumn {
    /// `p2(k)` coefficients of `k^0..k^2`.
    p2: [f64; 3],
    /// `p4(k)` coefficients of `k^0..k^4`.
    p4: [f64; 5],
    /// `p6(k)` coefficients of `k^0..k^6` (N = 3 only).
    p6: [f64; 7],
    links: usize,
}

fn poly(c: &[f64], k: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &x| acc * k + x)
}

impl PolynomialColumn {
    /// The column of `links` (2 or 3) links of aspect ratio `b`; `None` for other `links`.
    pub fn new(links: usize, b: f64) -> Result<Option<Self>> {
        if !(2..=3).contains(&links) {
            return Ok(None);
        }
        let fam = StiffnessFamily::new(&Model::uniform(links, b, 0.0)?)?;
        let a0 = stability::reduce(&fam.jacobian_uniform(0.0));
        let a1 = stability::reduce(&fam.jacobian_uniform(1.0)) - &a0;
        let s = [&a0 * &a0, &a0 * &a1 + &a1 * &a0, &a1 * &a1];
        let tr = |m: &DMatrix<f64>| m.trace();
        let tr2 = |x: &DMatrix<f64>, y: &DMatrix<f64>| x.component_mul(&y.transpose()).sum();
        let mut p2 = [0.0; 3];
        let mut p4 = [0.0; 5];
        let mut p6 = [0.0; 7];
        for i in 0..3 {
            p2[i] = tr(&s[i]);
            for j in 0..3 {
                p4[i + j] += tr2(&s[i], &s[j]);
                if links == 3 {
                    let sij = &s[i] * &s[j];
                    for (l, sl) in s.iter().enumerate() {
                        p6[i + j + l] += tr2(&sij, sl);
                    }
                }
            }
        }
        Ok(Some(PolynomialColumn { p2, p4, p6, links }))
    }

    /// The verdict and growth rate at stiffness `k`.
    pub fn judge(&self, k: f64) -> (Verdict, f64) {
        let (p2, p4) = (poly(&self.p2, k), poly(&self.p4, k));
        let e2 = -0.5 * p2;
        let e4 = 0.25 * (0.5 * p2 * p2 - p4);
        let tol = POLYNOMIAL_TOLERANCE_FACTOR * f64::EPSILON;
        // Scales of the coefficients (magnitudes of the terms they were formed from).
        let s2 = 0.5 * p2.abs();
        let s4 = 0.25 * (0.5 * p2 * p2 + p4.abs());
        let roots: Vec<Complex<f64>> = if self.links == 2 {
            let disc = e2 * e2 - 4.0 * e4;
            let disc_scale = e2 * e2 + 4.0 * s4;
            let clean = |x: f64, scale: f64| if x.abs() <= tol * scale { 0.0 } else { x };
            let (e2c, e4c, disc) = (clean(e2, s2), clean(e4, s4), clean(disc, disc_scale));
            if disc >= 0.0 {
                let r = disc.sqrt();
                // Stable-sign formulas for the two real roots.
                let q = -0.5 * (e2c + if e2c >= 0.0 { r } else { -r });
                let (m1, m2) = if q != 0.0 {
                    (q, e4c / q)
                } else {
                    (0.5 * r, -0.5 * r)
                };
                vec![Complex::new(m1, 0.0), Complex::new(m2, 0.0)]
            } else {
                let im = 0.5 * (-disc).sqrt();
                vec![Complex::new(-0.5 * e2c, im), Complex::new(-0.5 * e2c, -im)]
            }
        } else {
            let p6 = poly(&self.p6, k);
            let e6 = -(e4 * p2 + e2 * p4 + p6) / 6.0;
            let s6 = (s4 * p2.abs() + s2 * p4.abs() + p6.abs()) / 6.0;
            // Clearly stable (all coefficients and the discriminant positive beyond rounding):
            // no roots needed. Everything else goes through the roots.
            let (b, c, d) = (e2, e4, e6);
            let terms = [
                18.0 * b * c * d,
                -4.0 * b * b * b * d,
                b * b * c * c,
                -4.0 * c * c * c,
                -27.0 * d * d,
            ];
            let disc: f64 = terms.iter().sum();
            let disc_scale: f64 = terms.iter().map(|t| t.abs()).sum();
            if b > tol * s2 && c > tol * s4 && d > tol * s6 && disc > tol * disc_scale {
                return (Verdict::Stable, 0.0);
            }
            cubic_roots(e2, e4, e6, [s4, s6], tol)
        };
        judge_mu(&roots, tol * (1.0 + s2))
    }
}

/// Roots of `mu^3 + e2 mu^2 + e4 mu + e6`: real ones by the closed form polished with Newton's
/// method, a complex pair by deflation. Complex pairs whose imaginary part is within rounding of
/// zero (judged through the discriminant) are returned as real.
fn cubic_roots(e2: f64, e4: f64, e6: f64, scales: [f64; 2], tol: f64) -> Vec<Complex<f64>> {
    let f = |x: f64| ((x + e2) * x + e4) * x + e6;
    let df = |x: f64| (3.0 * x + 2.0 * e2) * x + e4;
    let polish = |mut x: f64| {
        for _ in 0..3 {
            let d = df(x);
            if d == 0.0 {
                break;
            }
            x -= f(x) / d;
        }
        x
    };
    let real: Vec<f64> = roots::find_roots_cubic(1.0, e2, e4, e6)
        .as_ref()
        .iter()
        .map(|&x| polish(x))
        .collect();
    // The root of largest magnitude is the best conditioned for deflation.
    let r = real
        .iter()
        .copied()
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(0.0);
    // mu^2 + (e2 + r) mu + (e4 + r (e2 + r)) = 0 holds the other two.
    let b1 = e2 + r;
    let c1 = if r.abs() > 1.0 { -e6 / r } else { e4 + r * b1 };
    let disc = b1 * b1 - 4.0 * c1;
    let disc_scale = b1 * b1 + 4.0 * (scales[0] + scales[1] / r.abs().max(1.0));
    let mut out = vec![Complex::new(r, 0.0)];
    if disc >= -tol * disc_scale {
        let s = disc.max(0.0).sqrt();
        out.push(Complex::new(0.5 * (-b1 + s), 0.0));
        out.push(Complex::new(0.5 * (-b1 - s), 0.0));
    } else {
        let im = 0.5 * (-disc).sqrt();
        out.push(Complex::new(-0.5 * b1, im));
        out.push(Complex::new(-0.5 * b1, -im));
    }
    out
}

/// Verdict and growth rate from the roots `mu = lambda^2` of `q`: the growth rate is
/// `max Re sqrt(mu)`; a real positive `mu` is a divergence, a complex one a flutter.
fn judge_mu(mu: &[Complex<f64>], tol: f64) -> (Verdict, f64) {
    let mut growth = 0.0;
    let mut verdict = Verdict::Stable;
    for z in mu {
        // Re sqrt(mu) vanishes for real mu <= 0 (an imaginary pair).
        let g = z.sqrt().re.abs();
        let real = z.im == 0.0;
        if g > tol && g > growth {
            growth = g;
            verdict = if real {
                Verdict::Divergence
            } else {
                Verdict::Flutter
            };
        }
    }
    (verdict, growth)
}

/// Computes the stability map of `links` links with uniform stiffness.
pub fn stability_map(links: usize, b: &Axis, k: &Axis) -> Result<StabilityMap> {
    check_map_cost(links, b, k)?;
    let (nb, nk) = (b.count, k.count);
    let mut growth_rate = vec![0.0; nb * nk];
    let mut verdict = vec![Verdict::Stable; nb * nk];
    for ib in 0..nb {
        let bv = b.value(ib);
        let mut store = |ik: usize, (v, g): (Verdict, f64)| {
            growth_rate[ik * nb + ib] = g;
            verdict[ik * nb + ib] = v;
        };
        if let Some(col) = PolynomialColumn::new(links, bv)? {
            for ik in 0..nk {
                store(ik, col.judge(k.value(ik)));
            }
        } else {
            let line = KLine::new(links, bv)?;
            for ik in 0..nk {
                store(ik, line.judge(k.value(ik))?);
            }
        }
    }
    Ok(StabilityMap {
        b: b.values(),
        k: k.values(),
        growth_rate,
        verdict,
    })
}

/// The stable intervals at one `b` of a boundary computation.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryColumn {
    /// The aspect ratio.
    pub b: f64,
    /// Stable `k`-intervals `[lo, hi]` in `(0, k_max]`.
    pub intervals: Vec<[f64; 2]>,
}

/// Boundary curves: the stable intervals in `(0, k_max]` at every `b` of the axis, by
/// continuation in `b` ([`crate::boundary::continued_intervals`]): every end equals the
/// per-column search of [`KLine::stable_intervals`] to its root-finding accuracy.
pub fn boundary_curves(links: usize, b: &Axis, k_max: f64) -> Result<Vec<BoundaryColumn>> {
    crate::params::check_positive("k_max", k_max, limits::K_MAX_SEARCH)?;
    check_boundary_cost(links, b.count)?;
    let bs = b.values();
    let columns = crate::boundary::continued_intervals(links, &bs, k_max)?;
    Ok(bs
        .into_iter()
        .zip(columns)
        .map(|(b, intervals)| BoundaryColumn { b, intervals })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_values_and_validation() {
        let a = Axis::k(0.0, 1.0, 5).unwrap();
        assert_eq!(a.values(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert!(Axis::k(1.0, 0.0, 5).is_err());
        assert!(Axis::k(0.0, 1.0, 0).is_err());
        assert!(Axis::b(0.0, 1.0, 3).is_err());
        assert!(Axis::k(f64::NAN, 1.0, 3).is_err());
        assert_eq!(Axis::k(0.5, 0.5, 1).unwrap().values(), vec![0.5]);
    }

    #[test]
    fn map_cells_match_pointwise_verdicts() {
        let b = Axis::b(0.1, 0.5, 3).unwrap();
        let k = Axis::k(0.1, 0.9, 4).unwrap();
        let m = stability_map(2, &b, &k).unwrap();
        for (ik, &kv) in m.k.iter().enumerate() {
            for (ib, &bv) in m.b.iter().enumerate() {
                let s =
                    crate::stability::spectrum(&crate::Model::uniform(2, bv, kv).unwrap()).unwrap();
                assert_eq!(s.verdict, m.verdict[ik * 3 + ib]);
                assert!((s.growth_rate - m.growth_rate[ik * 3 + ib]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn closed_form_agrees_with_the_eigensolver_away_from_boundaries() {
        let mut compared = 0;
        for links in [2, 3] {
            for ib in 0..25 {
                let b = 0.03 + 0.06 * ib as f64;
                let col = PolynomialColumn::new(links, b).unwrap().unwrap();
                let line = KLine::new(links, b).unwrap();
                for ik in 0..60 {
                    let k = 0.01 + 0.05 * ik as f64;
                    let (v1, g1) = col.judge(k);
                    let (v2, g2) = line.judge(k).unwrap();
                    // Within 1e-4 of a boundary the two tests may legitimately disagree.
                    let near = [k * (1.0 - 1e-4), k * (1.0 + 1e-4)]
                        .iter()
                        .any(|&kk| line.judge(kk).unwrap().0 != v2);
                    if near {
                        continue;
                    }
                    assert_eq!(v1, v2, "N={links} b={b} k={k}: {g1} vs {g2}");
                    assert!(
                        (g1 - g2).abs() < 1e-8 * (1.0 + g2),
                        "N={links} b={b} k={k}: {g1} vs {g2}"
                    );
                    compared += 1;
                }
            }
        }
        assert!(compared > 2500, "{compared}");
    }

    #[test]
    fn refuses_huge_grids() {
        let b = Axis::b(0.1, 1.0, 4096).unwrap();
        let k = Axis::k(0.0, 1.0, 4096).unwrap();
        assert!(stability_map(2, &b, &k).is_err());
        // Within the cell limit but far too costly for 64 links.
        let b = Axis::b(0.1, 1.0, 1000).unwrap();
        let k = Axis::k(0.0, 1.0, 1000).unwrap();
        let e = stability_map(64, &b, &k).unwrap_err().to_string();
        assert!(e.contains("too costly"), "{e}");
        assert!(
            boundary_curves(64, &b, 10.0)
                .unwrap_err()
                .to_string()
                .contains("too costly")
        );
    }
}
