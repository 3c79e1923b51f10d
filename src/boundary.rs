//! Stable `k`-intervals for uniform stiffness at a given aspect ratio, each end located by
//! root-finding on the robust stability test of [`crate::stability`].
//!
//! # Method
//! 1. Scan `k_i = k_max i / n` for `i = 1..=n` ([`SCAN_POINTS`]), judging each point with
//!    [`stability::analyze_reduced`] on `A(k)` from one [`StiffnessFamily`] (one factorisation
//!    for the whole search).
//! 2. Every change of verdict between neighbours brackets a boundary: divergence (a pair meets
//!    at 0) or flutter (two imaginary pairs collide, a Krein collision). The bracket is bisected
//!    until its width is below [`RELATIVE_TOLERANCE`] times `k` (at most [`MAX_BISECTIONS`]
//!    halvings). Because the verdict judges colliding pairs by their smooth symmetric functions,
//!    it is exact up to `O(eps)` in `k` even where the eigenvalues themselves are only
//!    `O(sqrt(eps))` accurate, so the bisection converges to the true boundary.
//! 3. If the first scan point is stable the search continues towards `k = 0` by halving; an
//!    interval stable down to `k_max * 2^-MAX_BISECTIONS` starts at 0.
//!
//! Intervals narrower than the scan spacing can be missed; refine with a larger `n` via
//! [`stable_intervals_with`]. An interval still stable at `k_max` ends at `k_max`.

use crate::error::Result;
use crate::linearize::StiffnessFamily;
use crate::params::{Model, check_positive, limits};
use crate::stability::{self, Verdict};

/// Default number of scan points on `(0, k_max]`.
pub const SCAN_POINTS: usize = 400;
/// Bisection stops when the bracket is narrower than this times `|k|`; the requested accuracy
/// is 1e-10, this leaves two orders of margin.
pub const RELATIVE_TOLERANCE: f64 = 1e-12;
/// Cap on bisection steps per boundary (enough for 1e-12 relative from any bracket in doubles).
pub const MAX_BISECTIONS: usize = 200;

/// Judges stability along `k` for one body geometry.
#[derive(Debug, Clone)]
pub struct KLine {
    family: StiffnessFamily,
}

impl KLine {
    /// The `k`-line of `links` links of aspect ratio `b` (validated).
    pub fn new(links: usize, b: f64) -> Result<Self> {
        let model = Model::uniform(links, b, 0.0)?;
        Ok(KLine {
            family: StiffnessFamily::new(&model)?,
        })
    }

    /// The verdict and growth rate at uniform stiffness `k`.
    pub fn judge(&self, k: f64) -> Result<(Verdict, f64)> {
        let a = stability::reduce(&self.family.jacobian_uniform(k));
        let s = stability::analyze_reduced(&a)?;
        Ok((s.verdict, s.growth_rate))
    }

    fn stable(&self, k: f64) -> Result<bool> {
        Ok(self.judge(k)?.0.is_stable())
    }

    /// Bisects `[lo, hi]` where `stable(lo) != stable(hi)`; returns the boundary.
    fn bisect(&self, mut lo: f64, mut hi: f64, lo_stable: bool) -> Result<f64> {
        for _ in 0..MAX_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if hi - lo <= RELATIVE_TOLERANCE * mid.abs() || mid <= lo || mid >= hi {
                break;
            }
            if self.stable(mid)? == lo_stable {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(0.5 * (lo + hi))
    }

    /// Stable intervals in `(0, k_max]` with `n` scan points.
    pub fn stable_intervals(&self, k_max: f64, n: usize) -> Result<Vec<[f64; 2]>> {
        let n = n.max(2);
        let ks: Vec<f64> = (1..=n).map(|i| k_max * i as f64 / n as f64).collect();
        let stable: Vec<bool> = ks.iter().map(|&k| self.stable(k)).collect::<Result<_>>()?;
        let mut intervals = Vec::new();
        let mut start = None;
        if stable[0] {
            // Walk towards 0 to find where stability begins.
            let mut hi = ks[0];
            let mut lo = hi;
            let mut found = None;
            for _ in 0..MAX_BISECTIONS {
                lo *= 0.5;
                if lo < f64::MIN_POSITIVE || !self.stable(lo)? {
                    found = (lo >= f64::MIN_POSITIVE).then_some(lo);
                    break;
                }
                hi = lo;
            }
            start = Some(match found {
                Some(lo) => self.bisect(lo, hi, false)?,
                None => 0.0,
            });
        }
        for i in 1..n {
            match (stable[i - 1], stable[i]) {
                (false, true) => start = Some(self.bisect(ks[i - 1], ks[i], false)?),
                (true, false) => {
                    let end = self.bisect(ks[i - 1], ks[i], true)?;
                    intervals.push([start.take().unwrap_or(0.0), end]);
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            intervals.push([s, k_max]);
        }
        Ok(intervals)
    }
}

/// Stable intervals of uniform `k` in `(0, k_max]` for `links` links of aspect ratio `b`.
pub fn stable_intervals(links: usize, b: f64, k_max: f64) -> Result<Vec<[f64; 2]>> {
    stable_intervals_with(links, b, k_max, SCAN_POINTS)
}

/// As [`stable_intervals`] with `scan_points` scan points.
pub fn stable_intervals_with(links: usize, b: f64, k_max: f64, scan_points: usize) -> Result<Vec<[f64; 2]>> {
    check_positive("k_max", k_max, limits::K_MAX_SEARCH)?;
    crate::params::check_count("scan points", scan_points, 2, 1_000_000)?;
    KLine::new(links, b)?.stable_intervals(k_max, scan_points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_links_at_b_0_2_has_one_interval_around_0_4() {
        let iv = stable_intervals(2, 0.2, 2.0).unwrap();
        assert_eq!(iv.len(), 1, "{iv:?}");
        assert!(iv[0][0] < 0.4 && 0.4 < iv[0][1], "{iv:?}");
        assert!(iv[0][0] > 0.2 && iv[0][1] < 0.6, "{iv:?}");
    }

    #[test]
    fn ends_are_where_the_verdict_flips() {
        let line = KLine::new(3, 0.2).unwrap();
        for [lo, hi] in line.stable_intervals(3.0, 300).unwrap() {
            for (edge, inside) in [(lo, 1.0), (hi, -1.0)] {
                if edge == 0.0 || edge == 3.0 {
                    continue;
                }
                let d = 1e-9 * edge;
                assert!(line.stable(edge + inside * d).unwrap(), "inside of {edge}");
                assert!(!line.stable(edge - inside * d).unwrap(), "outside of {edge}");
            }
        }
    }

    #[test]
    fn bad_k_max() {
        assert!(stable_intervals(2, 0.2, 0.0).is_err());
        assert!(stable_intervals(2, 0.2, f64::INFINITY).is_err());
    }
}
