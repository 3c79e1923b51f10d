//! Stable `k`-intervals for uniform stiffness at a given aspect ratio, each end located by
//! root-finding on the robust stability test of [`crate::stability`].
//!
//! # Method
//! 1. Scan `k_i = k_max i / n` for `i = 1..=n` ([`SCAN_POINTS`]), judging each point with
//!    [`KLine::judge`] on `A(k)` from one [`StiffnessFamily`] (one factorisation for the whole
//!    search) and the certified sign of `det A'` from one [`StaticStiffness`].
//! 2. Every change of verdict between neighbours brackets a boundary: divergence (a pair meets
//!    at 0) or flutter (two imaginary pairs collide, a Krein collision).
//!    * A divergence end is a zero of `det A'(k)`, and for uniform `k` those zeros are exactly
//!      the eigenvalues of a symmetric matrix ([`KLine::divergence_stiffnesses`], accurate to
//!      `eps |W|`, i.e. to ~1e-15 relative for the window's upper end): the zero in the bracket
//!      is the end once the verdict is seen to flip across it ([`CONFIRM_OFFSET`]).
//!    * Otherwise the bracket is bisected on the verdict down to [`COARSE_WIDTH`], and the
//!      end is the zero of a smooth test function found by a bracketing root-finder
//!      (Illinois): `det A'(k)` for a divergence, and for a flutter the Krein-collision test
//!      of the Hamiltonian form of the linearisation ([`KreinPencil::flutter_test`]: the
//!      extremum of the eigenvalue curve `eta(omega)` of the Hermitian `H + i omega J` that
//!      touches 0 at the collision), smooth in `k` and computed by Hermitian eigenvalues,
//!      which rounding does not move by `sqrt(eps)` at a collision as it moves `l1`, `l2`
//!      (its zero resolved to ~1e-11 relative at N = 64, measured, where that of the pair's
//!      `Re d^2` was ~1e-9). The root-finder returns the secant estimate from its final
//!      bracket.
//!
//!    Scan points, confirmations and dips where the certified sign of `det A'` is negative
//!    (`O(N)`, [`StaticStiffness::determinant_sign_uniform`]) are unstable without an
//!    eigen-solve: the dense test never calls such a matrix stable.
//!
//!    The verdict's uncertain band (below 1e-8 relative, `RELIABILITY.md`) is far inside the
//!    `COARSE_WIDTH` bracket, so it never moves an end.
//! 3. If the first scan point is stable the search continues towards `k = 0` by halving; an
//!    interval stable down to `2^-ZERO_WALK_HALVINGS` times the first scan point starts at 0.
//!
//! A window narrower than the scan spacing is found where the growth rate dips between
//! unstable scan points (a golden-section search of each interior local minimum of the growth
//! rate); windows narrower than ~1e-6 of the spacing, or without a dip at the scan points, can
//! still be missed: refine with a larger `n` via [`stable_intervals_with`]. An interval still
//! stable at `k_max` ends at `k_max`.

use crate::dynamics::Dynamics;
use crate::error::Result;
use crate::free_chain::FreeChain;
use crate::krein::KreinPencil;
use crate::linearize::{Linearization, StiffnessFamily};
use crate::params::{Model, check_positive, limits};
use crate::stability::{self, StaticStiffness, Verdict};

/// Default number of scan points on `(0, k_max]`.
pub const SCAN_POINTS: usize = 400;
/// Bisection stops when the bracket is narrower than this times `|k|`; the requested accuracy
/// is 1e-10, this leaves two orders of margin.
pub const RELATIVE_TOLERANCE: f64 = 1e-12;
/// Cap on bisection steps per boundary (enough for 1e-12 relative from any bracket in doubles).
pub const MAX_BISECTIONS: usize = 200;
/// From this many links on, the scan sweeps its points like a map column
/// ([`crate::map::ColumnSweep`], whose domain is N >= 4) rather than solving each densely.
pub const SWEEP_MIN_LINKS: usize = 4;
/// Halvings of the walk from a stable first scan point towards `k = 0`: an interval still
/// stable at `2^-60` (~1e-18) times the first scan point starts at 0. (The stiffness terms of
/// `A'(k)` are then ~1e-18 of their size at the first scan point, far below the rounding of
/// the other entries; walking further only repeats the verdict of `A'(0)`.)
pub const ZERO_WALK_HALVINGS: usize = 60;
/// The verdict bisection hands over to root-finding on a smooth test function once the
/// bracket is this narrow (relative). The verdict's own bias is ~1e-9 relative at worst, far
/// inside such a bracket, so the bracket holds the test function's zero.
pub const COARSE_WIDTH: f64 = 1e-6;
/// A divergence zero of `det A'` is taken as the end of an interval once the verdict is seen
/// to flip across it this far (relative) on either side. It must lie outside the verdict's
/// uncertain band about a divergence end (measured at b = 0.2: 1.0e-11 at N = 32, 3.2e-9 at
/// N = 64, `RELIABILITY.md`, and growing with N); 1e-7 is 30 times the latter.
pub const CONFIRM_OFFSET: f64 = 1e-7;
/// Relative slack of a bracket when looking for the eigenvalue of `W` inside it: far above
/// the eigenvalues' rounding (`eps |W|`, ~1e-15 relative) and far below any spacing of ends.
pub const BRACKET_SLACK: f64 = 1e-12;
/// Golden-section steps searching a dip of the growth rate for a hidden stable window (each
/// shrinks the bracket by 0.618: 30 steps resolve windows ~1e-6 of the scan spacing wide).
pub const WINDOW_SEARCH_ITERATIONS: usize = 30;
/// The root-finder on the smooth test functions stops when its bracket is this narrow
/// (relative).
pub const BRENT_RELATIVE_TOLERANCE: f64 = 1e-14;
/// Iteration cap of the root-finder on the smooth test functions.
pub const BRENT_MAX_ITERATIONS: usize = 100;

/// The zero of `f` in `[a, b]` where `f(a)` and `f(b)` differ in sign, by the Illinois
/// variant of regula falsi (superlinear, and the bracket always holds the zero), stopped at an
/// exact zero, when the bracket is [`BRENT_RELATIVE_TOLERANCE`] relative, or after
/// [`BRENT_MAX_ITERATIONS`] evaluations; returns the secant estimate of the zero from the final
/// bracket's values (never a bracket end: where rounding decides the sign, an end is biased to
/// one side of the zero, the secant through both is not). A secant point within the tolerance
/// of the last point evaluated steps the tolerance beyond it instead, so that the bracket
/// closes about the zero rather than from one side.
fn bracketed_zero(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, fa: f64, fb: f64) -> f64 {
    // (ta, tb): the true values at the ends; (wa, wb): the weights of the secant.
    let (mut ta, mut tb) = (fa, fb);
    let (mut wa, mut wb) = (fa, fb);
    // Which end the last evaluation replaced: 1 for `a`, -1 for `b`.
    let mut side = 0;
    for _ in 0..BRENT_MAX_ITERATIONS {
        let scale = a.abs().max(b.abs());
        if (b - a).abs() <= BRENT_RELATIVE_TOLERANCE * scale {
            break;
        }
        let mut c = (a * wb - b * wa) / (wb - wa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let step = 0.49 * BRENT_RELATIVE_TOLERANCE * scale;
        let last = match side {
            1 => Some((a, b)),
            -1 => Some((b, a)),
            _ => None,
        };
        if let Some((last, other)) = last
            && (c - last).abs() < step
        {
            c = last + step.copysign(other - last);
        }
        let fc = f(c);
        if fc == 0.0 || !fc.is_finite() {
            return c;
        }
        if fc * tb > 0.0 {
            (b, tb, wb) = (c, fc, fc);
            if side == -1 {
                wa *= 0.5;
            }
            side = -1;
        } else {
            (a, ta, wa) = (c, fc, fc);
            if side == 1 {
                wb *= 0.5;
            }
            side = 1;
        }
    }
    let c = (a * tb - b * ta) / (tb - ta);
    if c.is_finite() && c >= a.min(b) && c <= a.max(b) {
        c
    } else {
        0.5 * (a + b)
    }
}

/// Judges stability along `k` for one body geometry.
#[derive(Debug, Clone)]
pub struct KLine {
    statics: StaticStiffness,
    pencil: KreinPencil,
    /// The closed form of `k = 0` (decoupled added mass only).
    free: Option<FreeChain>,
}

impl KLine {
    /// The `k`-line of `links` links of aspect ratio `b` (validated).
    pub fn new(links: usize, b: f64) -> Result<Self> {
        Self::with_fluid(links, b, crate::params::Fluid::default())
    }

    /// The `k`-line of `links` links of aspect ratio `b` in the fluid model `fluid`.
    pub fn with_fluid(links: usize, b: f64, fluid: crate::params::Fluid) -> Result<Self> {
        let model = Model::uniform(links, b, 0.0)?.with_fluid(fluid)?;
        // One linearisation (zero stiffness) serves the k-affine family (held by the
        // Hamiltonian form, whose solves use it), the static stiffness and the Hamiltonian form.
        // `Dynamics::new`: the coupled added mass's cost guard is an error, never a panic.
        let lin = Linearization::at_equilibrium(&Dynamics::with_default_reference(&model)?);
        let free = FreeChain::applies(&model)
            .then(|| FreeChain::new(&model))
            .transpose()?;
        Ok(KLine {
            statics: StaticStiffness::from_linearization(&lin, &[]),
            pencil: KreinPencil::from_linearization(&lin)?,
            free,
        })
    }

    /// The full spectrum (2N + 1 eigenvalues, the structural zero included) at uniform `k`.
    /// At `k = 0` (decoupled added mass) from the free chain's closed form
    /// ([`stability::free_chain_spectrum`]), whose dense eigenvalues are rounding for long chains.
    pub fn spectrum(&self, k: f64) -> Result<stability::Spectrum> {
        if let Some(free) = self.free_at(k) {
            let mut s = stability::free_chain_spectrum(free, &self.reduced_jacobian(k));
            s.eigenvalues.push(nalgebra::Complex::new(0.0, 0.0));
            s.eigenvalues
                .sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
            return Ok(s);
        }
        stability::analyze_with(
            &self.family().jacobian_uniform(k),
            self.statics.determinant_sign_uniform(k),
        )
    }

    /// The verdict and growth rate at uniform stiffness `k`, with the sign of `det A'`
    /// certified by the static stiffness ([`StaticStiffness::determinant_sign_uniform`]).
    pub fn judge(&self, k: f64) -> Result<(Verdict, f64)> {
        let s = self.reduced_spectrum(k)?;
        Ok((s.verdict, s.growth_rate))
    }

    /// The spectrum of the reduced matrix `A'(k)` (no structural zero).
    fn reduced_spectrum(&self, k: f64) -> Result<stability::Spectrum> {
        if let Some(free) = self.free_at(k) {
            return Ok(stability::free_chain_spectrum(
                free,
                &self.reduced_jacobian(k),
            ));
        }
        let a = stability::reduce(&self.family().jacobian_uniform(k));
        stability::analyze_reduced_with(&a, self.statics.determinant_sign_uniform(k))
    }

    /// The free chain's closed form when `k = 0` and it applies.
    fn free_at(&self, k: f64) -> Option<&FreeChain> {
        self.free.as_ref().filter(|_| k == 0.0)
    }

    /// The reduced matrix `A'(k)` (the structural zero removed) at uniform stiffness `k`.
    pub fn reduced_jacobian(&self, k: f64) -> nalgebra::DMatrix<f64> {
        stability::reduce(&self.family().jacobian_uniform(k))
    }

    /// The certified sign of `det A'(k)` at uniform stiffness `k` (`1.0` or `-1.0`), `O(N)` from
    /// the eigenvalues of `W` ([`StaticStiffness::determinant_sign_uniform`]); `None` within the
    /// rounding band of a zero.
    pub fn determinant_sign(&self, k: f64) -> Option<f64> {
        self.statics.determinant_sign_uniform(k)
    }

    /// The Krein-collision test of the collision near the frequency `omega` at uniform `k`
    /// ([`KreinPencil::flutter_test`]): positive on the flutter side, NaN if the collision is
    /// not found. `omega` is updated to the collision frequency found.
    fn flutter_test(&self, k: f64, omega: &std::cell::Cell<f64>) -> f64 {
        match self.pencil.flutter_test(k, omega.get()) {
            Some(t) => {
                omega.set(t.frequency);
                t.value
            }
            None => f64::NAN,
        }
    }

    /// The Hamiltonian form of the linearisation of this geometry.
    pub fn pencil(&self) -> &KreinPencil {
        &self.pencil
    }

    /// The `k`-affine family `A(k)` of this geometry.
    pub fn family(&self) -> &StiffnessFamily {
        self.pencil.family()
    }

    /// The uniform stiffnesses where `det A'(k) = 0` (ascending): the only places a divergence
    /// boundary can lie ([`StaticStiffness::divergence_stiffnesses`]). Empty when `m1 ~ m2`.
    pub fn divergence_stiffnesses(&self) -> &[f64] {
        self.statics.divergence_stiffnesses()
    }

    /// Whether the verdict at `k` is stable. A certified negative `det A'` proves a real
    /// pair, and the dense test never calls such a matrix stable
    /// ([`stability::analyze_reduced_with`]), so that case needs no eigen-solve.
    fn stable(&self, k: f64) -> Result<bool> {
        if self.certainly_divergent(k) {
            return Ok(false);
        }
        Ok(self.judge(k)?.0.is_stable())
    }

    /// Whether the certified sign of `det A'(k)` is negative (`O(N)`, a real pair `> 0`).
    fn certainly_divergent(&self, k: f64) -> bool {
        self.statics.determinant_sign_uniform(k) == Some(-1.0)
    }

    /// Whether `det A'` is certified negative on all of `[lo, hi]`: negative at `lo` and no
    /// zero of it (an eigenvalue of `W`, [`KLine::divergence_stiffnesses`]) in the bracket
    /// widened by [`BRACKET_SLACK`]. No point of such a bracket is stable.
    fn divergent_throughout(&self, lo: f64, hi: f64) -> bool {
        let zeros = self.divergence_stiffnesses();
        !zeros.is_empty()
            && self.certainly_divergent(lo)
            && !zeros
                .iter()
                .any(|&z| z >= lo * (1.0 - BRACKET_SLACK) && z <= hi * (1.0 + BRACKET_SLACK))
    }

    /// Locates the boundary in `[lo, hi]` where `stable(lo) != stable(hi)`.
    ///
    /// A divergence boundary is a zero of `det A'(k)`, i.e. one of the
    /// [`KLine::divergence_stiffnesses`] (eigenvalues of a symmetric matrix, accurate to
    /// `eps |W|`): when exactly one lies in the bracket and the verdict flips across it (checked
    /// [`CONFIRM_OFFSET`] relative on either side), it is the end. Otherwise the verdict is
    /// bisected until the bracket is [`COARSE_WIDTH`] relative, and the end is the zero of a
    /// smooth test function found by a bracketing root-finder: a divergence zero in the bracket, or for a
    /// flutter the Krein-collision test ([`KreinPencil::flutter_test`]). Should
    /// neither apply (a degenerate collision), the verdict bisection continues to
    /// [`RELATIVE_TOLERANCE`].
    fn locate(&self, lo: f64, hi: f64, lo_stable: bool) -> Result<f64> {
        if let Some(k) = self.divergence_end(lo, hi, lo_stable)? {
            return Ok(k);
        }
        let mut bracket = (lo, hi);
        let mut budget = MAX_BISECTIONS;
        self.bisect(&mut bracket, lo_stable, COARSE_WIDTH, &mut budget)?;
        if let Some(k) = self.divergence_end(bracket.0, bracket.1, lo_stable)? {
            return Ok(k);
        }
        let unstable_end = if lo_stable { bracket.1 } else { bracket.0 };
        if let Some(k) = self.refine(bracket.0, bracket.1, unstable_end)? {
            return Ok(k);
        }
        self.bisect(&mut bracket, lo_stable, RELATIVE_TOLERANCE, &mut budget)?;
        Ok(0.5 * (bracket.0 + bracket.1))
    }

    /// The divergence zero in `[lo, hi]` if there is exactly one and the verdict flips across
    /// it the right way.
    fn divergence_end(&self, lo: f64, hi: f64, lo_stable: bool) -> Result<Option<f64>> {
        // A scan point can fall on the zero itself (with `k_max = 2 k_ref(N)` the window's
        // upper end `(1 - b^2) k_ref(N)` is a scan point whenever 200 (1 - b^2) is an
        // integer), where the verdict may go either way: the bracket is widened by
        // `BRACKET_SLACK` so that the eigenvalue of `W` rounded just outside it still counts.
        let (lo_w, hi_w) = (lo * (1.0 - BRACKET_SLACK), hi * (1.0 + BRACKET_SLACK));
        let inside: Vec<f64> = self
            .divergence_stiffnesses()
            .iter()
            .copied()
            .filter(|&k| k >= lo_w && k <= hi_w)
            .collect();
        let [k] = inside.as_slice() else {
            return Ok(None);
        };
        let d = CONFIRM_OFFSET * k.abs();
        let (below, above) = (self.stable(k - d)?, self.stable(k + d)?);
        Ok((below == lo_stable && above != lo_stable).then_some(*k))
    }
    /// Halves `bracket` on the verdict until it is narrower than `width` relative, spending at
    /// most `budget` halvings (shared between calls).
    fn bisect(
        &self,
        bracket: &mut (f64, f64),
        lo_stable: bool,
        width: f64,
        budget: &mut usize,
    ) -> Result<()> {
        while *budget > 0 {
            let (lo, hi) = *bracket;
            let mid = 0.5 * (lo + hi);
            if hi - lo <= width * mid.abs() || mid <= lo || mid >= hi {
                break;
            }
            if self.stable(mid)? == lo_stable {
                bracket.0 = mid;
            } else {
                bracket.1 = mid;
            }
            *budget -= 1;
        }
        Ok(())
    }

    /// Root-finding on the smooth test function of the instability seen at `unstable_end`:
    /// `det A'` for a divergence, the Krein-collision test for a flutter.
    fn refine(&self, lo: f64, hi: f64, unstable_end: f64) -> Result<Option<f64>> {
        let s = self.reduced_spectrum(unstable_end)?;
        // The fastest-growing eigenvalue (upper half plane for a complex one).
        let Some(worst) = s
            .eigenvalues
            .iter()
            .copied()
            .filter(|z| z.im >= 0.0)
            .max_by(|x, y| x.re.total_cmp(&y.re))
        else {
            return Ok(None);
        };
        let divergence = s.verdict == Verdict::Divergence;
        // The collision frequency, updated as the root-finder evaluates the Krein test (a good
        // start for the next evaluation's search of it).
        let omega = std::cell::Cell::new(worst.im);
        let g = |k: f64| -> f64 {
            if divergence {
                return self.reduced_jacobian(k).determinant();
            }
            self.flutter_test(k, &omega)
        };
        // The stable end of the bracket may sit on the zero itself (a scan point exactly at a
        // boundary, say), where the test function's sign is rounding: push it outwards, a
        // bracket width at a time, until it is not.
        let (mut lo, mut hi) = (lo, hi);
        let width = hi - lo;
        let stable_is_lo = unstable_end == hi;
        let g_unstable = g(unstable_end);
        for push in [0.0, 1.0, 2.0, 4.0, 8.0] {
            if stable_is_lo {
                lo = (unstable_end - width * (1.0 + push)).max(0.0);
            } else {
                hi = unstable_end + width * (1.0 + push);
            }
            let g_stable = g(if stable_is_lo { lo } else { hi });
            if !(g_stable.is_finite() && g_unstable.is_finite()) {
                return Ok(None);
            }
            if g_stable * g_unstable < 0.0 {
                let (a, fa, b, fb) = if stable_is_lo {
                    (lo, g_stable, hi, g_unstable)
                } else {
                    (lo, g_unstable, hi, g_stable)
                };
                let k = bracketed_zero(g, a, b, fa, fb);
                return Ok(k.is_finite().then_some(k));
            }
        }
        Ok(None)
    }

    /// Golden-section search of the growth rate on `[lo, hi]` for a stable point (growth 0);
    /// `None` if the minimum found is unstable.
    fn find_stable_point(&self, mut lo: f64, mut hi: f64) -> Result<Option<f64>> {
        let golden = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x1, mut x2) = (hi - golden * (hi - lo), lo + golden * (hi - lo));
        let (mut f1, mut f2) = (self.judge(x1)?, self.judge(x2)?);
        for _ in 0..WINDOW_SEARCH_ITERATIONS {
            for (x, f) in [(x1, f1), (x2, f2)] {
                if f.0.is_stable() {
                    return Ok(Some(x));
                }
            }
            if hi - lo <= RELATIVE_TOLERANCE * hi {
                break;
            }
            if f1.1 < f2.1 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - golden * (hi - lo);
                f1 = self.judge(x1)?;
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + golden * (hi - lo);
                f2 = self.judge(x2)?;
            }
        }
        Ok(None)
    }

    /// The dense test's verdict and growth rate at each of `ks` (ascending), `None` where the
    /// certified sign of `det A'` is negative: those points are unstable without an
    /// eigen-solve (the dense test never calls such a matrix stable), and their growth rate is
    /// computed only if needed ([`KLine::judge`]). The stretches between them are swept like a
    /// map column ([`crate::map::ColumnSweep`]: the dense test's verdict at every point, most
    /// of them inferred from dense anchors) for long chains ([`SWEEP_MIN_LINKS`]), and judged
    /// point by point for short ones.
    fn scan(&self, ks: &[f64]) -> Result<Vec<Option<(Verdict, f64)>>> {
        let n = ks.len();
        let divergent: Vec<bool> = ks.iter().map(|&k| self.certainly_divergent(k)).collect();
        let mut cells: Vec<Option<(Verdict, f64)>> = vec![None; n];
        let sweep = (self.family().links() >= SWEEP_MIN_LINKS)
            .then(|| crate::map::ColumnSweep::from_line(self.clone()));
        let mut i = 0;
        while i < n {
            if divergent[i] {
                i += 1;
                continue;
            }
            let end = (i..n).find(|&j| divergent[j]).unwrap_or(n);
            match &sweep {
                Some(sweep) => {
                    let mut out = vec![(Verdict::Stable, 0.0); end - i];
                    sweep.run(&ks[i..end], &mut out)?;
                    for (c, o) in cells[i..end].iter_mut().zip(out) {
                        *c = Some(o);
                    }
                }
                None => {
                    for j in i..end {
                        cells[j] = Some(self.judge(ks[j])?);
                    }
                }
            }
            i = end;
        }
        Ok(cells)
    }

    /// Stable intervals in `(0, k_max]` with `n` scan points.
    pub fn stable_intervals(&self, k_max: f64, n: usize) -> Result<Vec<[f64; 2]>> {
        let n = n.max(2);
        let ks: Vec<f64> = (1..=n).map(|i| k_max * i as f64 / n as f64).collect();
        // Every scan point's verdict and growth rate ([`KLine::scan`]); the growth rate of a
        // point where `det A'` is certified negative matters only to a dip search next to
        // one (computed then).
        let cells = self.scan(&ks)?;
        let mut points: Vec<(f64, bool)> = ks
            .iter()
            .zip(&cells)
            .map(|(&k, c)| (k, c.is_some_and(|c| c.0.is_stable())))
            .collect();
        let mut growth: Vec<Option<f64>> = cells.iter().map(|c| c.map(|c| c.1)).collect();
        let mut growth_at = |i: usize| -> Result<f64> {
            if let Some(g) = growth[i] {
                return Ok(g);
            }
            let g = self.judge(points[i].0)?.1;
            growth[i] = Some(g);
            Ok(g)
        };
        // A stable window narrower than the scan spacing hides between unstable points, where
        // the growth rate dips towards 0 (it vanishes like sqrt(distance) at both ends of a
        // window). Every interior local minimum of the growth rate among unstable points is
        // searched by golden section for a stable point, which then splits the bracket; a
        // bracket where `det A'` is certified negative throughout holds none and is skipped.
        let mut extra = Vec::new();
        for i in 1..n - 1 {
            let unstable = !points[i - 1].1 && !points[i].1 && !points[i + 1].1;
            if !unstable || self.divergent_throughout(points[i - 1].0, points[i + 1].0) {
                continue;
            }
            let gi = growth_at(i)?;
            if gi <= growth_at(i - 1)?
                && gi <= growth_at(i + 1)?
                && let Some(k) = self.find_stable_point(points[i - 1].0, points[i + 1].0)?
            {
                extra.push((k, true));
            }
        }
        points.extend(extra);
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ks: Vec<f64> = points.iter().map(|p| p.0).collect();
        let stable: Vec<bool> = points.iter().map(|p| p.1).collect();
        let walk = self.zero_walk(&ks, &stable)?;
        intervals_from_scan(
            &ks,
            &stable,
            k_max,
            |k| match walk.iter().find(|w| w.0 == k) {
                Some(w) => Ok(w.1),
                None => self.stable(k),
            },
            |lo, hi, lo_stable| self.locate(lo, hi, lo_stable),
        )
    }

    /// The verdicts of the walk of [`intervals_from_scan`] towards `k = 0` (the first scan point
    /// halved again and again, [`ZERO_WALK_HALVINGS`] times), computed ahead for long chains
    /// when the scan starts stable and so does its first halving: a column stable down to 0
    /// (most of them beyond `b = 1`) then costs one [`crate::map::ColumnSweep`] (beyond
    /// `b = 1` a few Cholesky factorisations of its energy certificate and no eigen-solve,
    /// below it a few dense anchors) rather than one eigen-solve a halving. Empty otherwise
    /// (the walk judges its points itself).
    fn zero_walk(&self, ks: &[f64], stable: &[bool]) -> Result<Vec<(f64, bool)>> {
        if self.family().links() < SWEEP_MIN_LINKS || stable.first() != Some(&true) {
            return Ok(Vec::new());
        }
        let first = 0.5 * ks[0];
        if !self.stable(first)? {
            return Ok(vec![(first, false)]);
        }
        // Ascending: `first * 2^-(ZERO_WALK_HALVINGS - 1)` up to `first`, each halving exact
        // (as the walk's own), stopping where it would leave the normal numbers as the walk
        // does.
        let mut ks: Vec<f64> = std::iter::successors(Some(first), |&k| Some(0.5 * k))
            .take(ZERO_WALK_HALVINGS)
            .take_while(|&k| k >= f64::MIN_POSITIVE)
            .collect();
        ks.reverse();
        let cells = self.scan(&ks)?;
        Ok(ks
            .into_iter()
            .zip(cells)
            .map(|(k, c)| (k, c.is_some_and(|c| c.0.is_stable())))
            .collect())
    }
}

/// The stable intervals on `(0, top]` from a verdict scan: `stable[i]` is the verdict at
/// `ks[i]` (ascending, the last at `top`). Each change of verdict between neighbouring points
/// is an end, placed by `locate(lo, hi, lo_stable)`; a scan that starts stable walks towards 0
/// by halving (`is_stable`) to where stability begins (0 if it never ends, within
/// [`ZERO_WALK_HALVINGS`] halvings). Shared by the chain ([`KLine::stable_intervals`]) and the
/// beam ([`crate::continuum::Beam::stable_intervals`]).
pub(crate) fn intervals_from_scan(
    ks: &[f64],
    stable: &[bool],
    top: f64,
    mut is_stable: impl FnMut(f64) -> Result<bool>,
    mut locate: impl FnMut(f64, f64, bool) -> Result<f64>,
) -> Result<Vec<[f64; 2]>> {
    let n = ks.len();
    let mut intervals = Vec::new();
    let mut start = None;
    if stable.first() == Some(&true) {
        let mut hi = ks[0];
        let mut lo = hi;
        let mut found = None;
        for _ in 0..ZERO_WALK_HALVINGS {
            lo *= 0.5;
            if lo < f64::MIN_POSITIVE || !is_stable(lo)? {
                found = (lo >= f64::MIN_POSITIVE).then_some(lo);
                break;
            }
            hi = lo;
        }
        start = Some(match found {
            Some(lo) => locate(lo, hi, false)?,
            None => 0.0,
        });
    }
    for i in 1..n {
        match (stable[i - 1], stable[i]) {
            (false, true) => start = Some(locate(ks[i - 1], ks[i], false)?),
            (true, false) => {
                let end = locate(ks[i - 1], ks[i], true)?;
                intervals.push([start.take().unwrap_or(0.0), end]);
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        intervals.push([s, top]);
    }
    Ok(intervals)
}

/// Columns between two coarse verdict scans of the continuation ([`continued_intervals`]).
pub const CONTINUATION_CHECK_EVERY: usize = 10;
/// Points of a coarse verdict scan on `(0, k_max]`.
pub const CONTINUATION_CHECK_POINTS: usize = 24;
/// A continued flutter end is confirmed by the verdict this far (relative) on either side,
/// outside the verdict's uncertain band (at most ~3e-9 up to N = 64, `RELIABILITY.md`).
pub const FLUTTER_CONFIRM_OFFSET: f64 = 1e-7;
/// An interval end this close (relative) to an eigenvalue of `W` is a divergence end: the
/// per-column search's verdict bisection ([`RELATIVE_TOLERANCE`]) is the loosest way it
/// reaches one.
const DIVERGENCE_MATCH: f64 = 1e-9;
/// The largest relative move of an end from its prediction that the continuation accepts;
/// beyond it the column gets a full search.
pub const CONTINUATION_MAX_STEP: f64 = 0.25;

/// How an interval end is followed from one column to the next.
#[derive(Debug, Clone, Copy, PartialEq)]
enum EndKind {
    /// `k = 0` or `k = k_max`: not a boundary.
    Fixed,
    /// A zero of `det A'`, one of [`KLine::divergence_stiffnesses`].
    Divergence,
    /// A Krein collision near `i omega`.
    Flutter { omega: f64 },
    /// Neither of the above could be recognised: the end is not followed, and the next column
    /// gets the full per-column search.
    Unknown,
}

/// An interval end as the continuation tracks it: its last three positions and its kind.
#[derive(Debug, Clone, Copy)]
struct TrackedEnd {
    k: f64,
    /// `(b, k)` of the column before.
    previous: Option<(f64, f64)>,
    /// `(b, k)` of the column before that.
    older: Option<(f64, f64)>,
    b: f64,
    kind: EndKind,
    /// How far the last prediction was from where the end was found (relative).
    error: Option<f64>,
}

impl TrackedEnd {
    /// Extrapolation in `b` from the last columns: quadratic through the last three, linear
    /// through the last two, or the last value if there is only one (a positive prediction
    /// from the highest order available).
    fn predict(&self, b: f64) -> f64 {
        let (b2, k2) = (self.b, self.k);
        if let (Some((b1, k1)), Some((b0, k0))) = (self.previous, self.older)
            && b0 != b1
            && b1 != b2
            && b0 != b2
        {
            let p = k2 * (b - b1) * (b - b0) / ((b2 - b1) * (b2 - b0))
                + k1 * (b - b2) * (b - b0) / ((b1 - b2) * (b1 - b0))
                + k0 * (b - b2) * (b - b1) / ((b0 - b2) * (b0 - b1));
            if p > 0.0 {
                return p;
            }
        }
        match self.previous {
            Some((b1, k1)) if b1 != b2 => {
                let p = k2 + (k2 - k1) * (b - b2) / (b2 - b1);
                if p > 0.0 { p } else { k2 }
            }
            _ => k2,
        }
    }
}

impl KLine {
    /// The kind of the interval end `k`; `lower` when it is the lower end (unstable below).
    fn end_kind(&self, k: f64, lower: bool, k_max: f64) -> Result<EndKind> {
        if k == 0.0 || k == k_max {
            return Ok(EndKind::Fixed);
        }
        // The per-column search takes a divergence end from the eigenvalues of `W`, or (in a
        // degenerate bracket) bisects the verdict to it: either way within
        // `DIVERGENCE_MATCH` of one of them.
        if self
            .divergence_stiffnesses()
            .iter()
            .any(|&d| (d - k).abs() <= DIVERGENCE_MATCH * k)
        {
            return Ok(EndKind::Divergence);
        }
        // The colliding pair, seen just on the unstable side.
        for offset in [1e-6, 1e-5, 1e-4] {
            let probe = if lower {
                k * (1.0 - offset)
            } else {
                k * (1.0 + offset)
            };
            let s = self.reduced_spectrum(probe)?;
            if s.verdict == Verdict::Flutter {
                let worst = s
                    .eigenvalues
                    .iter()
                    .copied()
                    .filter(|z| z.im > 0.0)
                    .max_by(|x, y| x.re.total_cmp(&y.re));
                if let Some(w) = worst {
                    return Ok(EndKind::Flutter { omega: w.im });
                }
            }
        }
        Ok(EndKind::Unknown)
    }

    /// Whether the verdict is stable just inside the end `k` and unstable just outside it.
    fn confirms(&self, k: f64, lower: bool, offset: f64) -> Result<bool> {
        let d = offset * k;
        let (inside, outside) = if lower {
            (k + d, k - d)
        } else {
            (k - d, k + d)
        };
        Ok(self.stable(inside)? && !self.stable(outside)?)
    }

    /// Follows one end from its prediction `pred`: `None` if it cannot be found near it.
    fn continue_end(
        &self,
        end: &TrackedEnd,
        pred: f64,
        lower: bool,
    ) -> Result<Option<(f64, EndKind)>> {
        let near = |k: f64| (k - pred).abs() <= CONTINUATION_MAX_STEP * pred;
        match end.kind {
            EndKind::Fixed => Ok(Some((end.k, EndKind::Fixed))),
            EndKind::Unknown => Ok(None),
            EndKind::Divergence => {
                let Some(k) = self
                    .divergence_stiffnesses()
                    .iter()
                    .copied()
                    .min_by(|x, y| (x - pred).abs().total_cmp(&(y - pred).abs()))
                else {
                    return Ok(None);
                };
                Ok((near(k) && self.confirms(k, lower, CONFIRM_OFFSET)?)
                    .then_some((k, EndKind::Divergence)))
            }
            EndKind::Flutter { omega } => {
                // The collision frequency at the last point evaluated, to follow it.
                let last = std::cell::Cell::new(omega);
                let g = |k: f64| self.flutter_test(k, &last);
                // The Krein test is positive on the flutter side (below a lower end, above
                // an upper one), so its sign at the prediction says on which side the end
                // lies: step from the prediction towards it, twice the last prediction's
                // error (or 1e-3 relative without one), widening by 4 until the sign changes.
                let gp = g(pred);
                if !gp.is_finite() {
                    return Ok(None);
                }
                if gp == 0.0 {
                    return self.confirmed_flutter(pred, lower, last.get());
                }
                let up = (gp > 0.0) == lower;
                let mut width = match end.error {
                    Some(e) => (2.0 * e).max(1e-7) * pred,
                    None => 1e-3 * pred,
                };
                let mut inner = (pred, gp);
                loop {
                    let x = if up {
                        pred + width
                    } else {
                        (pred - width).max(0.0)
                    };
                    let gx = g(x);
                    if !gx.is_finite() || gx == 0.0 {
                        return Ok(None);
                    }
                    if gx * inner.1 < 0.0 {
                        let (a, fa, b, fb) = if up {
                            (inner.0, inner.1, x, gx)
                        } else {
                            (x, gx, inner.0, inner.1)
                        };
                        let k = bracketed_zero(g, a, b, fa, fb);
                        if !(k.is_finite() && near(k)) {
                            return Ok(None);
                        }
                        return self.confirmed_flutter(k, lower, last.get());
                    }
                    if width >= CONTINUATION_MAX_STEP * pred || x == 0.0 {
                        return Ok(None);
                    }
                    inner = (x, gx);
                    width = (4.0 * width).min(CONTINUATION_MAX_STEP * pred);
                }
            }
        }
    }

    /// The flutter end `k` (pair frequency `omega`) once the verdict flips across it
    /// ([`FLUTTER_CONFIRM_OFFSET`]).
    fn confirmed_flutter(&self, k: f64, lower: bool, omega: f64) -> Result<Option<(f64, EndKind)>> {
        Ok(self
            .confirms(k, lower, FLUTTER_CONFIRM_OFFSET)?
            .then_some((k, EndKind::Flutter { omega })))
    }

    /// Whether a coarse verdict scan agrees with `intervals` (points within 1e-6 relative of
    /// an end are skipped).
    fn coarse_scan_agrees(&self, intervals: &[[f64; 2]], k_max: f64) -> Result<bool> {
        let ks: Vec<f64> = (1..=CONTINUATION_CHECK_POINTS)
            .map(|i| k_max * i as f64 / CONTINUATION_CHECK_POINTS as f64)
            .filter(|&k| {
                !intervals
                    .iter()
                    .flatten()
                    .any(|&e| (k - e).abs() <= 1e-6 * k.max(e))
            })
            .collect();
        // The dense test's verdicts ([`KLine::scan`]: swept like a map column for long chains).
        let cells = self.scan(&ks)?;
        Ok(ks.iter().zip(cells).all(|(&k, c)| {
            let expected = intervals.iter().any(|[lo, hi]| *lo <= k && k <= *hi);
            c.is_some_and(|c| c.0.is_stable()) == expected
        }))
    }

    fn track(&self, intervals: &[[f64; 2]], b: f64, k_max: f64) -> Result<Vec<[TrackedEnd; 2]>> {
        intervals
            .iter()
            .map(|&[lo, hi]| {
                let end = |k: f64, lower: bool| -> Result<TrackedEnd> {
                    Ok(TrackedEnd {
                        k,
                        previous: None,
                        older: None,
                        b,
                        kind: self.end_kind(k, lower, k_max)?,
                        error: None,
                    })
                };
                Ok([end(lo, true)?, end(hi, false)?])
            })
            .collect()
    }
}

/// A column of the continuation: its stable intervals and their tracked ends.
type Column = (Vec<[f64; 2]>, Vec<[TrackedEnd; 2]>);

/// One column of the continuation: the intervals and their tracked ends, or `None` if an end
/// could not be followed.
fn continue_column(line: &KLine, tracked: &[[TrackedEnd; 2]], b: f64) -> Result<Option<Column>> {
    let mut intervals = Vec::with_capacity(tracked.len());
    let mut next = Vec::with_capacity(tracked.len());
    for pair in tracked {
        let mut ends = [0.0; 2];
        let mut new_pair = *pair;
        for (slot, (end, lower)) in pair.iter().zip([true, false]).enumerate() {
            let pred = end.predict(b);
            let Some((k, kind)) = line.continue_end(end, pred, lower)? else {
                return Ok(None);
            };
            ends[slot] = k;
            new_pair[slot] = TrackedEnd {
                k,
                previous: Some((end.b, end.k)),
                older: end.previous,
                b,
                kind,
                error: (end.previous.is_some() && k > 0.0).then(|| (k - pred).abs() / k),
            };
        }
        if ends[0] >= ends[1] {
            return Ok(None);
        }
        intervals.push(ends);
        next.push(new_pair);
    }
    if intervals.windows(2).any(|w| w[0][1] >= w[1][0]) {
        return Ok(None);
    }
    Ok(Some((intervals, next)))
}

/// Stable intervals in `(0, k_max]` at every `b` of `bs` (in order), by continuation in `b`.
///
/// Neighbouring columns share their boundaries. Each end of the previous column is predicted
/// by extrapolation in `b` (quadratic through the last three columns) and corrected with the
/// same smooth test functions as the per-column search ([`KLine::stable_intervals`]): a
/// divergence end is the eigenvalue of `W` nearest the prediction
/// ([`KLine::divergence_stiffnesses`]), a flutter end the zero of the colliding pair's
/// Krein-collision test ([`KreinPencil::flutter_test`], the collision followed by its frequency),
/// bracketed from the prediction on the side its sign points to and found by the same
/// bracketing root-finder, and each is
/// confirmed by the verdict flipping across it. Where an end cannot be followed (it moves by
/// more than [`CONTINUATION_MAX_STEP`], changes kind, or meets another) the column gets the
/// full per-column search. Every [`CONTINUATION_CHECK_EVERY`] columns (and at the last) a
/// coarse verdict scan of [`CONTINUATION_CHECK_POINTS`] points checks that no window opened or
/// closed; if it disagrees, the first column since the last check whose continued intervals
/// differ from a fresh per-column search ([`SAME_END_TOLERANCE`]) is located by bisection
/// (a coarse scan at each probed column, and where it agrees a fresh search: at most about
/// `log2(CONTINUATION_CHECK_EVERY)` of them), and the continuation
/// starts again from that column's fresh search (columns searched meanwhile keep their fresh
/// intervals). The first column is always a full search. A window that opens and
/// closes again between two checks, or narrower than the coarse scan's spacing when it opens,
/// can be missed where the per-column search would find it. The ends agree with the
/// per-column search to the accuracy of their root-finding (measured: at most 1.3e-11
/// relative at N = 2..32 over 200 values of b; `tests/analysis/continuation.rs` checks 1e-9).
pub fn continued_intervals(links: usize, bs: &[f64], k_max: f64) -> Result<Vec<Vec<[f64; 2]>>> {
    continued_intervals_in(links, bs, k_max, crate::params::Fluid::default())
}

/// [`continued_intervals`] in the fluid model `fluid`.
pub fn continued_intervals_in(
    links: usize,
    bs: &[f64],
    k_max: f64,
    fluid: crate::params::Fluid,
) -> Result<Vec<Vec<[f64; 2]>>> {
    check_positive("k_max", k_max, limits::K_MAX_SEARCH)?;
    let mut out: Vec<Vec<[f64; 2]>> = Vec::with_capacity(bs.len());
    let mut tracked: Option<Vec<[TrackedEnd; 2]>> = None;
    // The last column whose intervals are known to be the per-column search's (searched, or
    // confirmed by a coarse scan).
    let mut verified = 0usize;
    // Per-column searches already made (while locating a change), reused when reached.
    let mut fresh: std::collections::HashMap<usize, Column> = std::collections::HashMap::new();
    // (`line`: the column's `KLine` if already built.)
    let mut full = |j: usize, line: Option<&KLine>| -> Result<Column> {
        if let Some(c) = fresh.get(&j) {
            return Ok(c.clone());
        }
        let built;
        let line = match line {
            Some(l) => l,
            None => {
                built = KLine::with_fluid(links, bs[j], fluid)?;
                &built
            }
        };
        let iv = line.stable_intervals(k_max, SCAN_POINTS)?;
        let t = line.track(&iv, bs[j], k_max)?;
        fresh.insert(j, (iv.clone(), t.clone()));
        Ok((iv, t))
    };
    // Columns searched afresh while locating a change: reached again, they are taken as they
    // are rather than continued.
    let mut searched = vec![false; bs.len()];
    let mut i = 0;
    while i < bs.len() {
        let b = bs[i];
        if searched[i] {
            let (iv, t) = full(i, None)?;
            out.push(iv);
            tracked = Some(t);
            verified = i;
            i += 1;
            continue;
        }
        let line = KLine::with_fluid(links, b, fluid)?;
        let continued = match &tracked {
            Some(t) if i > 0 => continue_column(&line, t, b)?,
            _ => None,
        };
        let Some((iv, t)) = continued else {
            let (iv, t) = full(i, Some(&line))?;
            out.push(iv);
            tracked = Some(t);
            verified = i;
            i += 1;
            continue;
        };
        if (i - verified >= CONTINUATION_CHECK_EVERY || i + 1 == bs.len())
            && !line.coarse_scan_agrees(&iv, k_max)?
        {
            // A window opened or closed since the last check. The continued columns agree
            // with the per-column search up to some column and not after it: find the first
            // that disagrees by bisection on fresh searches (the verified column agrees, this
            // one does not), then continue again from its fresh search.
            let (mut good, mut bad) = (verified, i);
            while bad - good > 1 {
                let mid = (good + bad) / 2;
                // A coarse scan that disagrees shows a column bad without a full search. (Should
                // the per-column search miss the same window, the column is called bad wrongly,
                // which only restarts the continuation from a fresh search earlier.)
                let mid_line = KLine::with_fluid(links, bs[mid], fluid)?;
                if !mid_line.coarse_scan_agrees(&out[mid], k_max)? {
                    bad = mid;
                    continue;
                }
                searched[mid] = true;
                if same_intervals(&full(mid, Some(&mid_line))?.0, &out[mid]) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
            // Column `i` gets a fresh search only if it is the first that disagrees;
            // otherwise the continuation reaches it again from `bad` (a later check there
            // can only move `verified` further on).
            let (iv, t) = full(bad, (bad == i).then_some(&line))?;
            out.truncate(bad);
            out.push(iv);
            tracked = Some(t);
            verified = bad;
            i = bad + 1;
            continue;
        }
        if i - verified >= CONTINUATION_CHECK_EVERY || i + 1 == bs.len() {
            verified = i;
        }
        out.push(iv);
        tracked = Some(t);
        i += 1;
    }
    Ok(out)
}

/// Two ends count as the same when they differ by at most this (relative): the continuation
/// and the per-column search locate each end to ~1e-11 relative (`tests/analysis/continuation.rs`
/// checks 1e-9), while a window that opened or closed changes the number of intervals or moves
/// an end by far more.
pub const SAME_END_TOLERANCE: f64 = 1e-8;

/// Whether two lists of intervals are the same up to [`SAME_END_TOLERANCE`].
fn same_intervals(x: &[[f64; 2]], y: &[[f64; 2]]) -> bool {
    x.len() == y.len()
        && x.iter()
            .flatten()
            .zip(y.iter().flatten())
            .all(|(p, q)| (p - q).abs() <= SAME_END_TOLERANCE * p.abs().max(q.abs()))
}

/// Stable intervals of uniform `k` in `(0, k_max]` for `links` links of aspect ratio `b`.
pub fn stable_intervals(links: usize, b: f64, k_max: f64) -> Result<Vec<[f64; 2]>> {
    stable_intervals_with(links, b, k_max, SCAN_POINTS)
}

/// As [`stable_intervals`] with `scan_points` scan points.
pub fn stable_intervals_with(
    links: usize,
    b: f64,
    k_max: f64,
    scan_points: usize,
) -> Result<Vec<[f64; 2]>> {
    check_positive("k_max", k_max, limits::K_MAX_SEARCH)?;
    crate::params::check_count("scan points", scan_points, 2, 1_000_000)?;
    KLine::new(links, b)?.stable_intervals(k_max, scan_points)
}

/// As [`stable_intervals`] in the fluid model `fluid`.
pub fn stable_intervals_in(
    links: usize,
    b: f64,
    k_max: f64,
    fluid: crate::params::Fluid,
) -> Result<Vec<[f64; 2]>> {
    check_positive("k_max", k_max, limits::K_MAX_SEARCH)?;
    KLine::with_fluid(links, b, fluid)?.stable_intervals(k_max, SCAN_POINTS)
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
        // The verdict has a dead band of growth rates below ~sqrt(tol_quad), i.e. ~1e-9
        // relative in k; 1e-7 is outside it.
        let line = KLine::new(3, 0.2).unwrap();
        let iv = line.stable_intervals(3.0, 300).unwrap();
        assert!(!iv.is_empty());
        for [lo, hi] in iv {
            for (edge, inside) in [(lo, 1.0), (hi, -1.0)] {
                if edge == 0.0 || edge == 3.0 {
                    continue;
                }
                let d = 1e-7 * edge;
                assert!(line.stable(edge + inside * d).unwrap(), "inside of {edge}");
                assert!(
                    !line.stable(edge - inside * d).unwrap(),
                    "outside of {edge}"
                );
            }
        }
    }

    #[test]
    fn divergence_ends_are_zeros_of_the_determinant_to_1e_11() {
        // The divergence ends of two and three links at b = 0.2 (k ~ 0.48 and ~ 0.96).
        for (links, k_max) in [(2, 2.0), (3, 3.0)] {
            let line = KLine::new(links, 0.2).unwrap();
            let iv = line.stable_intervals(k_max, 300).unwrap();
            let end = iv.last().unwrap()[1];
            let det = |k: f64| stability::reduce(&line.family().jacobian_uniform(k)).determinant();
            let (dm, dp) = (det(end * (1.0 - 1e-11)), det(end * (1.0 + 1e-11)));
            assert!(dm * dp < 0.0, "N={links}: det {dm} / {dp} around {end}");
        }
    }

    #[test]
    fn windows_narrower_than_the_scan_spacing_are_found() {
        // Near the tip of the two-link region (b = 0.83) the stable window is ~6e-6 wide,
        // a thousandth of the default scan spacing (0.005 for k_max = 2).
        let iv = stable_intervals(2, 0.83, 2.0).unwrap();
        assert_eq!(iv.len(), 1, "{iv:?}");
        let width = iv[0][1] - iv[0][0];
        assert!(width > 1e-6 && width < 1e-5, "{iv:?}");
        let fine = stable_intervals_with(2, 0.83, 2.0, 40_000).unwrap();
        assert!((fine[0][0] - iv[0][0]).abs() < 1e-12 && (fine[0][1] - iv[0][1]).abs() < 1e-11);
    }

    #[test]
    fn bad_k_max() {
        assert!(stable_intervals(2, 0.2, 0.0).is_err());
        assert!(stable_intervals(2, 0.2, f64::INFINITY).is_err());
    }
}
