//! Stability maps over a `(b, k)` grid (paper Figs. 3 and 5) and the boundary curves that
//! give them crisp edges.
//!
//! A map is computed column by column: for each `b` one [`StiffnessFamily`] factorises the
//! `k`-independent part of the linearisation, and every `k` of the column costs one assembly and
//! one eigen-solve. Boundary curves are the ends of the stable intervals of
//! [`crate::boundary`] as functions of `b`, located by root-finding rather than read off the grid.

use crate::boundary::KLine;
use crate::error::{Error, Result};
use crate::params::{check_count, check_range, limits};
use crate::stability::Verdict;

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

/// Computes the stability map of `links` links with uniform stiffness.
pub fn stability_map(links: usize, b: &Axis, k: &Axis) -> Result<StabilityMap> {
    check_cells(b, k)?;
    let (nb, nk) = (b.count, k.count);
    let mut growth_rate = vec![0.0; nb * nk];
    let mut verdict = vec![Verdict::Stable; nb * nk];
    for ib in 0..nb {
        let line = KLine::new(links, b.value(ib))?;
        for ik in 0..nk {
            let (v, g) = line.judge(k.value(ik))?;
            growth_rate[ik * nb + ib] = g;
            verdict[ik * nb + ib] = v;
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

/// Boundary curves: the stable intervals in `(0, k_max]` at every `b` of the axis.
pub fn boundary_curves(links: usize, b: &Axis, k_max: f64) -> Result<Vec<BoundaryColumn>> {
    crate::params::check_positive("k_max", k_max, limits::K_MAX_SEARCH)?;
    (0..b.count)
        .map(|i| {
            let bv = b.value(i);
            Ok(BoundaryColumn {
                b: bv,
                intervals: KLine::new(links, bv)?
                    .stable_intervals(k_max, crate::boundary::SCAN_POINTS)?,
            })
        })
        .collect()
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
    fn refuses_huge_grids() {
        let b = Axis::b(0.1, 1.0, 4096).unwrap();
        let k = Axis::k(0.0, 1.0, 4096).unwrap();
        assert!(stability_map(2, &b, &k).is_err());
    }
}
