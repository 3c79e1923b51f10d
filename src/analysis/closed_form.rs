//! The closed-form stability test of the maps of N = 2 and N = 3 links.
//!
//! The structure of the spectrum gives a closed form ([`PolynomialColumn`]):
//! `det(lambda I - A'(k)) = q(lambda^2; k)` with `q(mu) = mu^N + e2 mu^(N-1) + e4 mu^(N-2) +
//! ...`, whose coefficients follow from the even power sums `p_2m = tr(A'^2m)` by Newton's
//! identities (the odd ones vanish), and `A'^2 = S0 + k S1 + k^2 S2` makes every `p_2m` an
//! explicit polynomial in `k`, expanded once per column (one `b`). A cell then costs a few
//! dozen flops: it is stable iff the discriminant of `q` is >= 0 (all roots real) and all
//! coefficients are >= 0 (then all roots are <= 0), to rounding.
//! [`crate::map::stability_map`] uses it for every cell of N = 2 and 3.
use crate::error::Result;
use crate::linearize::StiffnessFamily;
use crate::map::{Axis, StabilityMap, SweepStats, check_map_cost};
use crate::params::Model;
use crate::stability;
use crate::stability::Verdict;
use nalgebra::{Complex, DMatrix};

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

/// `sum c_i k^i` by Estrin's scheme: pairs `c_2i + c_2i+1 k`, then pairs of those with `k^2`,
/// and so on (the same rounding-error bound as Horner's rule, `~ M eps sum |c_i k^i|`, but a
/// chain of `log2 M` multiply-adds instead of `M`: the cells of a map wait on it).
fn poly<const M: usize>(c: &[f64; M], k: f64) -> f64 {
    let mut a = *c;
    let (mut n, mut x) = (M, k);
    while n > 1 {
        let half = n / 2;
        for i in 0..half {
            a[i] = a[2 * i] + a[2 * i + 1] * x;
        }
        if n % 2 == 1 {
            a[half] = a[n - 1];
        }
        n = half + n % 2;
        x *= x;
    }
    a.first().copied().unwrap_or(0.0)
}

/// A small dense square matrix (the `2N x 2N` Jacobians of N = 2, 3), column-major, with
/// the few operations the power sums need. Plain loops: at these sizes the general product's
/// packing costs several times the arithmetic (it was ~15 % of an N = 3 map).
struct Square {
    n: usize,
    a: Vec<f64>,
}

impl Square {
    fn of(m: &DMatrix<f64>) -> Self {
        Square {
            n: m.nrows(),
            a: m.as_slice().to_vec(),
        }
    }

    fn mul(&self, y: &Square) -> Square {
        let n = self.n;
        let mut a = vec![0.0; n * n];
        for (j, col) in a.chunks_exact_mut(n).enumerate() {
            for l in 0..n {
                let ylj = y.a[l + n * j];
                for (c, &x) in col.iter_mut().zip(&self.a[n * l..n * (l + 1)]) {
                    *c += x * ylj;
                }
            }
        }
        Square { n, a }
    }

    fn add(mut self, y: &Square) -> Square {
        for (x, &v) in self.a.iter_mut().zip(&y.a) {
            *x += v;
        }
        self
    }

    fn trace(&self) -> f64 {
        (0..self.n).map(|i| self.a[i * (self.n + 1)]).sum()
    }

    /// `tr(x y) = sum x_ij y_ji`, column by column without forming `y^T`.
    fn trace_of_product(&self, y: &Square) -> f64 {
        let n = self.n;
        let mut acc = 0.0;
        for j in 0..n {
            for i in 0..n {
                acc += self.a[i + n * j] * y.a[j + n * i];
            }
        }
        acc
    }
}

impl PolynomialColumn {
    /// The column of `links` (2 or 3) links of aspect ratio `b`; `None` for other `links`.
    pub fn new(links: usize, b: f64) -> Result<Option<Self>> {
        Self::with_fluid(links, b, crate::params::Fluid::default())
    }

    /// The column of `links` (2 or 3) links of aspect ratio `b` in the fluid model `fluid`.
    pub fn with_fluid(links: usize, b: f64, fluid: crate::params::Fluid) -> Result<Option<Self>> {
        if !(2..=3).contains(&links) {
            return Ok(None);
        }
        let fam = StiffnessFamily::new(&Model::uniform(links, b, 0.0)?.with_fluid(fluid)?)?;
        let a0 = stability::reduce(&fam.jacobian_uniform(0.0));
        let a1 = stability::reduce(&fam.jacobian_uniform(1.0)) - &a0;
        let (a0, a1) = (Square::of(&a0), Square::of(&a1));
        let s = [a0.mul(&a0), a0.mul(&a1).add(&a1.mul(&a0)), a1.mul(&a1)];
        let mut p2 = [0.0; 3];
        let mut p4 = [0.0; 5];
        let mut p6 = [0.0; 7];
        for i in 0..3 {
            p2[i] = s[i].trace();
            for j in 0..3 {
                p4[i + j] += s[i].trace_of_product(&s[j]);
            }
        }
        if links == 3 {
            // tr(S_i S_j S_l) is invariant under cyclic permutation, and one of the rotations
            // (i, j, l), (j, l, i), (l, i, j) has its first two indices in order: the six
            // products S_a S_b with a <= b serve all 27 terms.
            let mut pairs: [[Option<Square>; 3]; 3] = Default::default();
            for a in 0..3 {
                for b in a..3 {
                    pairs[a][b] = Some(s[a].mul(&s[b]));
                }
            }
            for i in 0..3 {
                for j in 0..3 {
                    for l in 0..3 {
                        let (a, b, c) = if i <= j {
                            (i, j, l)
                        } else if j <= l {
                            (j, l, i)
                        } else {
                            (l, i, j)
                        };
                        if let Some(ab) = &pairs[a][b] {
                            p6[i + j + l] += ab.trace_of_product(&s[c]);
                        }
                    }
                }
            }
        }
        Ok(Some(PolynomialColumn { p2, p4, p6, links }))
    }

    /// The verdict and growth rate at stiffness `k`.
    ///
    /// `q(mu) = mu^N + e2 mu^(N-1) + e4 mu^(N-2) [+ e6]` with `e2 = -p2 / 2`,
    /// `e4 = (p2^2 / 2 - p4) / 4` and `e6 = -(e4 p2 + e2 p4 + p6) / 6` (Newton's identities);
    /// the growth rate is `max Re sqrt(mu)` over its roots `mu = lambda^2`, counted where it
    /// exceeds the rounding allowance `POLYNOMIAL_TOLERANCE_FACTOR * eps * (1 + |p2| / 2)`.
    pub fn judge(&self, k: f64) -> (Verdict, f64) {
        if self.links == 2 {
            return self.judge_two(k);
        }
        let (p2, p4, e2, e4, s2, s4) = self.coefficients(k);
        let tol = POLYNOMIAL_TOLERANCE_FACTOR * f64::EPSILON;
        let floor = tol * (1.0 + s2);
        let p6 = poly(&self.p6, k);
        // `/ 6` as a product: a division by a constant is not turned into one by the compiler
        // and cost ~4 % of a map (one rounding more, far inside `tol`).
        const SIXTH: f64 = 1.0 / 6.0;
        let e6 = -(e4 * p2 + e2 * p4 + p6) * SIXTH;
        let s6 = (s4 * p2.abs() + s2 * p4.abs() + p6.abs()) * SIXTH;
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
        if disc > tol * disc_scale {
            // Clearly stable (all coefficients and the discriminant positive beyond rounding):
            // no roots needed.
            if b > tol * s2 && c > tol * s4 && d > tol * s6 {
                return (Verdict::Stable, 0.0);
            }
            // Three distinct real roots beyond rounding: only the largest decides (a
            // divergence if it is positive), found by Newton's method from above. The same
            // test as judge_mu of that one root, without storing it.
            let g = re_sqrt(Complex::new(largest_real_root(e2, e4, e6), 0.0));
            return if g > floor {
                (Verdict::Divergence, g)
            } else {
                (Verdict::Stable, 0.0)
            };
        }
        // One real root beside a complex pair beyond rounding (a flutter, or a divergence
        // outgrowing a pair): that root by Cardano's formula with one cube root; near a
        // multiple root (the discriminant within rounding of 0) or should that fail, every
        // root by the general formulas.
        let single = if disc < -tol * disc_scale {
            single_real_root(e2, e4, e6)
        } else {
            None
        };
        judge_mu(cubic_roots(e2, e4, e6, single, [s4, s6], tol), floor)
    }

    /// N = 2: `q(mu) = mu^2 + e2 mu + e4`, its roots by the stable-sign formulas. The same
    /// operations as the roots and [`judge_mu`] of the general path, so the same bits, with
    /// what a case does not need left out: a stable cell (real roots, both `<= 0`: the
    /// discriminant, `e2` and `e4` all `>= 0` after rounding) takes no square root of a root,
    /// and a flutter one complex square root (its conjugate's has the same real part).
    fn judge_two(&self, k: f64) -> (Verdict, f64) {
        let (e2c, e4c, disc, floor) = self.two_link_cell(k);
        if disc >= 0.0 {
            if e2c >= 0.0 && e4c >= 0.0 {
                return (Verdict::Stable, 0.0);
            }
            let r = disc.sqrt();
            let q = -0.5 * (e2c + if e2c >= 0.0 { r } else { -r });
            let (m1, m2) = if q != 0.0 {
                (q, e4c / q)
            } else {
                (0.5 * r, -0.5 * r)
            };
            // Re sqrt(mu) of a real root: sqrt(mu) for mu > 0, else 0 (NaN never counts); the
            // larger counts, as in judge_mu (no f64::max: a libm call in wasm).
            let real_sqrt = |m: f64| re_sqrt(Complex::new(m, 0.0));
            let (g1, g2) = (real_sqrt(m1), real_sqrt(m2));
            let g = if g2 > g1 { g2 } else { g1 };
            if g > floor {
                (Verdict::Divergence, g)
            } else {
                (Verdict::Stable, 0.0)
            }
        } else {
            let im = 0.5 * (-disc).sqrt();
            let g = re_sqrt(Complex::new(-0.5 * e2c, im));
            if g > floor {
                (Verdict::Flutter, g)
            } else {
                (Verdict::Stable, 0.0)
            }
        }
    }

    /// `(p2, p4, e2, e4, s2, s4)` at stiffness `k`: the power sums, the first two coefficients
    /// of `q(mu)` by Newton's identities (`e2 = -p2 / 2`, `e4 = (p2^2 / 2 - p4) / 4`) and their
    /// scales (the magnitudes of the terms they were formed from).
    fn coefficients(&self, k: f64) -> (f64, f64, f64, f64, f64, f64) {
        let (p2, p4) = (poly(&self.p2, k), poly(&self.p4, k));
        let s4 = 0.25 * (0.5 * p2 * p2 + p4.abs());
        (
            p2,
            p4,
            -0.5 * p2,
            0.25 * (0.5 * p2 * p2 - p4),
            0.5 * p2.abs(),
            s4,
        )
    }

    /// N = 2 at stiffness `k`: `(e2, e4, e2^2 - 4 e4, floor)`, the coefficients of `q(mu) =
    /// mu^2 + e2 mu + e4` and its discriminant, each set to 0 where it is within the rounding
    /// allowance of the terms it was formed from, and the growth-rate floor `tol (1 + |p2| / 2)`
    /// below which a root counts as on the axis.
    fn two_link_cell(&self, k: f64) -> (f64, f64, f64, f64) {
        let (_, _, e2, e4, s2, s4) = self.coefficients(k);
        let tol = POLYNOMIAL_TOLERANCE_FACTOR * f64::EPSILON;
        let disc = e2 * e2 - 4.0 * e4;
        let disc_scale = e2 * e2 + 4.0 * s4;
        let clean = |x: f64, scale: f64| if x.abs() <= tol * scale { 0.0 } else { x };
        let floor = tol * (1.0 + s2);
        (clean(e2, s2), clean(e4, s4), clean(disc, disc_scale), floor)
    }
}

/// The largest root of `mu^3 + e2 mu^2 + e4 mu + e6` when all three roots are real, by
/// Newton's method from an upper bound: to the right of the largest root the cubic is
/// increasing and convex when every root is real, so the iterates decrease monotonically to it.
/// No trigonometry, no allocation.
///
/// The start is the first of these that passes the test of lying above every root (the cubic
/// positive, increasing and convex there):
/// * where `e4 > 0`, the root nearest 0 of the cubic without its cubic term,
///   `e2 mu^2 + e4 mu + e6`, i.e. `-2 e6 / (e4 + sqrt(e4^2 - 4 e2 e6))`. A map's divergence
///   cells have one small positive root `mu = lambda^2` beside two negative ones far larger
///   in size; at this point the cubic exceeds its quadratic part by `mu^3 > 0`, so it lies
///   just above the root (by a relative `~ mu^2 / e4`), and Newton's method needs two steps;
/// * Samuelson's bound: real roots with mean `m = -e2 / 3` and variance
///   `s^2 = (e2^2 - 2 e4) / 3 - m^2` all lie within `m +- sqrt(2) s`, so the largest is at
///   most `-e2 / 3 + (2 / 3) sqrt(e2^2 - 3 e4)`, raised by a margin far above its rounding;
/// * Fujiwara's bound `2 max(|e2|, |e4|^(1/2), (|e6| / 2)^(1/3))`.
///
/// The iteration stops when the iterates cease to decrease (or turn NaN), or when the step `h`
/// just taken leaves the new iterate within `M h^2 <= eps / 2` relative of the root, where
/// `M = f''(x) / (2 f'(x))` at the previous iterate `x` bounds the quadratic convergence
/// factor `f''(xi) / (2 f'(x))`, `xi` between the root and `x` (`f''` increases): one step
/// fewer than waiting for the iterates to stall. Short of that, where Chebyshev's step
/// `x - h (1 + M h)` (the same division) has its error `(2 M^2 - 1 / f') h^3` (a cubic's
/// `f''' / (6 f')` is `1 / f'`) within `eps / 4` relative, that is the root to rounding (on
/// either side of it) and ends the iteration: from the start above, most divergence cells
/// need that one step only.
fn largest_real_root(e2: f64, e4: f64, e6: f64) -> f64 {
    let f = |x: f64| ((x + e2) * x + e4) * x + e6;
    let df = |x: f64| (3.0 * x + 2.0 * e2) * x + e4;
    // Right of every root: `f > 0` where `f` is increasing and convex (convex: right of the
    // mean of the roots; increasing there: right of both critical points; so `f > 0` only
    // right of the largest root).
    let above = |x: f64| f(x) > 0.0 && df(x) > 0.0 && 3.0 * x + e2 > 0.0;
    let near_zero = -2.0 * e6 / (e4 + (e4 * e4 - 4.0 * e2 * e6).sqrt());
    let mut x = if e4 > 0.0 && above(near_zero) {
        near_zero
    } else {
        let spread = e2 * e2 - 3.0 * e4;
        let samuelson = -e2 / 3.0 + (2.0 / 3.0) * spread.max(0.0).sqrt();
        let margin = 1e-9 * (e2.abs() + e4.abs().sqrt()) + f64::MIN_POSITIVE;
        let start = samuelson + margin;
        if spread >= 0.0 && above(start) {
            start
        } else {
            // Fujiwara's bound; the cube root only where that term is the largest.
            let m = e2.abs().max(e4.abs().sqrt());
            let t = 0.5 * e6.abs();
            2.0 * if t > m * m * m { t.cbrt() } else { m }
        }
    };
    for _ in 0..CUBIC_NEWTON_MAX_ITERATIONS {
        let d = df(x);
        if d <= 0.0 {
            break;
        }
        let inv = 1.0 / d;
        let h = f(x) * inv;
        let next = x - h;
        if next.partial_cmp(&x) != Some(std::cmp::Ordering::Less) {
            break;
        }
        let m = (3.0 * x + e2) * inv;
        let bound = 0.5 * f64::EPSILON * next.abs();
        if m * h * h <= bound {
            return next;
        }
        if (2.0 * m * m - inv).abs() * h * h * h <= 0.5 * bound {
            return next - m * h * h;
        }
        x = next;
    }
    x
}

/// Cap on the Newton steps of the largest-root search of the N = 3 closed form. Far to the
/// right of every root each step removes about a third of the distance, so reaching the quadratic regime from Fujiwara's
/// bound takes about `log(bound / spread) / log 1.5` steps (a few tens at most for the ranges
/// of [`crate::params::limits`]) and full precision ~5 more; the cap is never reached in
/// practice, and an iterate stopped by it is still an upper bound of the root.
pub const CUBIC_NEWTON_MAX_ITERATIONS: usize = 100;

/// The real root of `mu^3 + e2 mu^2 + e4 mu + e6` when it has only one (discriminant < 0), or
/// `None` where rounding leaves the formula without one.
///
/// With `mu = t - e2 / 3` the cubic is `t^3 + p t + q` (`p = e4 - e2^2 / 3`,
/// `q = 2 (e2 / 3)^3 - e2 e4 / 3 + e6`) and, with `D = (q / 2)^2 + (p / 3)^3 > 0`, Cardano's
/// root is `t = u - p / (3 u)` with `u = cbrt(-q / 2 - sign(q) sqrt(D))` (the sign that adds
/// magnitudes: one cube root, no cancellation in `u`; [`cube_root`]), then polished by Newton's method on the
/// cubic itself: at most 3 steps, as the general path, stopping once the quadratic convergence
/// bound `|f''| h^2 / (2 |f'|)` of the step `h` just taken is within `eps / 2` relative.
fn single_real_root(e2: f64, e4: f64, e6: f64) -> Option<f64> {
    let f = |x: f64| ((x + e2) * x + e4) * x + e6;
    let df = |x: f64| (3.0 * x + 2.0 * e2) * x + e4;
    // Products by constants rather than divisions (which the compiler keeps): the start
    // needs no last bit, the polish below gives that.
    let s = e2 * (1.0 / 3.0);
    let p = e4 - 3.0 * s * s;
    let q = s * (2.0 * s * s - e4) + e6;
    let d = 0.25 * q * q + p * p * p * (1.0 / 27.0);
    // Also None for NaN.
    if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let u = cube_root(-0.5 * q - d.sqrt().copysign(q));
    if u == 0.0 || !u.is_finite() {
        return None;
    }
    let mut x = u - p / (3.0 * u) - s;
    for _ in 0..3 {
        let d = df(x);
        if d == 0.0 {
            break;
        }
        let h = f(x) / d;
        let curvature = (6.0 * x + 2.0 * e2).abs();
        x -= h;
        if curvature * h * h <= f64::EPSILON * x.abs() * d.abs() {
            break;
        }
    }
    x.is_finite().then_some(x)
}

/// The real cube root of `v`, for [`single_real_root`]: a first approximation from the bits of
/// `v` (dividing its exponent by 3, within 3.5 % relative), then two steps of Halley's method
/// `y <- y (y^3 + 2 v) / (2 y^3 + v)` (relative error `e -> (2 / 3) e^3`: 3e-5, then 2e-14,
/// which the polish of the cubic's root takes to rounding in one Newton step). No library
/// call: `f64::cbrt` in wasm is a correctly rounded implementation through software `fma`
/// and 128-bit products, ~8 % of an N = 3 map there; its last bits are not needed before the
/// polish. Zero, subnormal and non-finite `v` go to `f64::cbrt`.
fn cube_root(v: f64) -> f64 {
    let a = v.abs();
    if !(a.is_finite() && a >= f64::MIN_POSITIVE) {
        return v.cbrt();
    }
    // The exponent divided by 3 and the mantissa blended linearly (Kahan's constant).
    let mut y = f64::from_bits(a.to_bits() / 3 + 0x2A9F_7893_782D_A1CE);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * a) / (2.0 * y3 + a);
    }
    y.copysign(v)
}

/// Roots of `mu^3 + e2 mu^2 + e4 mu + e6`: the real root `single` where the caller found the
/// only one ([`single_real_root`]), else the real roots by the closed form polished with
/// Newton's method; a complex pair by deflation. Complex pairs whose imaginary part is within
/// rounding of zero (judged through the discriminant) are returned as real.
fn cubic_roots(
    e2: f64,
    e4: f64,
    e6: f64,
    single: Option<f64>,
    scales: [f64; 2],
    tol: f64,
) -> [Complex<f64>; 3] {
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
    // The root of largest magnitude is the best conditioned for deflation.
    let r = single.unwrap_or_else(|| {
        roots::find_roots_cubic(1.0, e2, e4, e6)
            .as_ref()
            .iter()
            .map(|&x| polish(x))
            .max_by(|a, b| a.abs().total_cmp(&b.abs()))
            .unwrap_or(0.0)
    });
    // mu^2 + (e2 + r) mu + (e4 + r (e2 + r)) = 0 holds the other two.
    let b1 = e2 + r;
    let c1 = if r.abs() > 1.0 { -e6 / r } else { e4 + r * b1 };
    let disc = b1 * b1 - 4.0 * c1;
    let disc_scale = b1 * b1 + 4.0 * (scales[0] + scales[1] / r.abs().max(1.0));
    let first = Complex::new(r, 0.0);
    if disc >= -tol * disc_scale {
        let s = disc.max(0.0).sqrt();
        [
            first,
            Complex::new(0.5 * (-b1 + s), 0.0),
            Complex::new(0.5 * (-b1 - s), 0.0),
        ]
    } else {
        let im = 0.5 * (-disc).sqrt();
        [
            first,
            Complex::new(-0.5 * b1, im),
            Complex::new(-0.5 * b1, -im),
        ]
    }
}

/// `Re sqrt(z)` of the principal square root (`>= 0`), without trigonometry: with `m = |z|`,
/// `(Re sqrt z)^2 = (m + Re z) / 2` and `2 Re sqrt(z) Im sqrt(z) = Im z`, so it is
/// `sqrt((m + Re z) / 2)` where `Re z >= 0` and `|Im z| / sqrt(2 (m - Re z))` where `Re z < 0`
/// (no cancellation in either: this is accurate to a few ulps relative also when `z` is close
/// to the negative real axis, at the onset of a flutter). 0 for real `z <= 0`, NaN never
/// counted by the callers (every comparison with it is false).
fn re_sqrt(z: Complex<f64>) -> f64 {
    if z.im == 0.0 {
        return if z.re > 0.0 { z.re.sqrt() } else { 0.0 };
    }
    let m2 = z.re * z.re + z.im * z.im;
    // `hypot` (a libm call) only where the squares leave the normal range.
    let m = if m2.is_finite() && m2 >= f64::MIN_POSITIVE {
        m2.sqrt()
    } else {
        z.re.hypot(z.im)
    };
    if z.re >= 0.0 {
        (0.5 * (m + z.re)).sqrt()
    } else {
        z.im.abs() / (2.0 * (m - z.re)).sqrt()
    }
}

/// Verdict and growth rate from the roots `mu = lambda^2` of `q`, complex ones in conjugate
/// pairs: the growth rate is `max Re sqrt(mu)`; a real positive `mu` is a divergence, a complex
/// one a flutter.
fn judge_mu<const M: usize>(mu: [Complex<f64>; M], tol: f64) -> (Verdict, f64) {
    let mut growth = 0.0;
    let mut verdict = Verdict::Stable;
    // By value: the roots stay in registers (a slice made them a store and a reload).
    for z in mu {
        // Complex roots come in conjugate pairs (those of `cubic_roots` and the N = 2 formulas
        // are built so), with the same Re sqrt: the one with Im mu > 0 stands for both.
        if z.im < 0.0 {
            continue;
        }
        // Re sqrt(mu) vanishes for real mu <= 0 (an imaginary pair).
        let g = re_sqrt(z);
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

/// The map of N = 2 or 3 links by the closed form of [`PolynomialColumn`] (`None` for other
/// N): one column object per `b`, then the cells row by row (`k` outer, `b` inner), so that
/// both arrays are written in their own order, front to back. Each cell is
/// [`PolynomialColumn::judge`], so the map is the same bit for bit in any order.
pub(crate) fn closed_form_map(
    links: usize,
    b: &Axis,
    k: &Axis,
    fluid: crate::params::Fluid,
) -> Result<Option<(StabilityMap, SweepStats)>> {
    if !(2..=3).contains(&links) {
        return Ok(None);
    }
    check_map_cost(links, b, k)?;
    let mut columns = Vec::with_capacity(b.count);
    for ib in 0..b.count {
        match PolynomialColumn::with_fluid(links, b.value(ib), fluid)? {
            Some(col) => columns.push(col),
            None => return Ok(None),
        }
    }
    let ks = k.values();
    let cells = b.count * k.count;
    let mut growth_rate = vec![0.0; cells];
    let mut verdict = vec![Verdict::Stable; cells];
    // Rows of `b.count` cells written in place (no capacity check per cell, as `push` has);
    // `max(1)`: a chunk size of 0 would panic, and with no columns there are no cells.
    let row = b.count.max(1);
    let rows = growth_rate
        .chunks_exact_mut(row)
        .zip(verdict.chunks_exact_mut(row));
    for ((gs, vs), &kv) in rows.zip(&ks) {
        for ((g, v), col) in gs.iter_mut().zip(vs.iter_mut()).zip(&columns) {
            (*v, *g) = col.judge(kv);
        }
    }
    let stats = SweepStats {
        closed_form: cells,
        ..SweepStats::default()
    };
    let map = StabilityMap {
        b: b.values(),
        k: ks,
        growth_rate,
        verdict,
    };
    Ok(Some((map, stats)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::KLine;
    use crate::map::{stability_map, stability_map_dense, stability_map_in};

    /// The N = 2 closed form as it was first written (both roots, each through its complex
    /// square root and `judge_mu`): the oracle of `judge_two`, which must give the same bits.
    fn judge_two_by_roots(col: &PolynomialColumn, k: f64) -> (Verdict, f64) {
        let (e2c, e4c, disc, floor) = col.two_link_cell(k);
        let roots = if disc >= 0.0 {
            let r = disc.sqrt();
            let q = -0.5 * (e2c + if e2c >= 0.0 { r } else { -r });
            let (m1, m2) = if q != 0.0 {
                (q, e4c / q)
            } else {
                (0.5 * r, -0.5 * r)
            };
            [Complex::new(m1, 0.0), Complex::new(m2, 0.0)]
        } else {
            let im = 0.5 * (-disc).sqrt();
            [Complex::new(-0.5 * e2c, im), Complex::new(-0.5 * e2c, -im)]
        };
        judge_mu(roots, floor)
    }

    #[test]
    fn two_links_closed_form_is_the_root_by_root_test_bit_for_bit() {
        let mut seen = [0usize; 3];
        // The benchmark's range and beyond it (a flutter region at low k, divergence beyond
        // the stable window), the edges of every region included.
        for ib in 0..300 {
            let b = 0.01 + (1.5 - 0.01) * ib as f64 / 299.0;
            let col = PolynomialColumn::new(2, b).unwrap().unwrap();
            for ik in 0..2000 {
                let k = 6.0 * ik as f64 / 1999.0;
                let (v, g) = col.judge(k);
                let (v0, g0) = judge_two_by_roots(&col, k);
                assert_eq!(v, v0, "b={b} k={k}");
                assert_eq!(g.to_bits(), g0.to_bits(), "b={b} k={k}: {g} vs {g0}");
                seen[v.code() as usize] += 1;
            }
        }
        // Every kind of cell was compared.
        assert!(seen.iter().all(|&n| n > 10_000), "{seen:?}");
    }

    #[test]
    fn closed_form_maps_are_their_columns_cell_by_cell() {
        for (links, fluid) in [
            (2, crate::params::Fluid::default()),
            (3, crate::params::Fluid::default()),
            (
                2,
                crate::params::Fluid {
                    hydro: crate::params::Hydro::Coupled,
                    gap: 0.1,
                },
            ),
        ] {
            let b = Axis::b(0.15, 1.4, 7).unwrap();
            let k = Axis::k(0.0, 3.0, 11).unwrap();
            let m = stability_map_in(links, &b, &k, fluid).unwrap();
            assert_eq!((m.b.len(), m.k.len()), (7, 11));
            for ib in 0..7 {
                let col = PolynomialColumn::with_fluid(links, m.b[ib], fluid)
                    .unwrap()
                    .unwrap();
                for ik in 0..11 {
                    let (v, g) = col.judge(m.k[ik]);
                    assert_eq!(m.verdict[ik * 7 + ib], v, "N={links} ib={ib} ik={ik}");
                    assert_eq!(m.growth_rate[ik * 7 + ib].to_bits(), g.to_bits());
                }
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

    /// The N = 3 map against the dense per-cell test on grids with every kind of cell: a coarse
    /// grid over the benchmark's range (stable, flutter and divergence cells), and `k` axes on
    /// either side of each end of the stable intervals, from 1e-7 to 1e-5 relative (two roots
    /// `mu` nearly double at a flutter end, a root `mu` near 0 at a divergence end). Every
    /// verdict equal, growth rates to the tolerance of the comparison away from boundaries.
    #[test]
    fn three_link_maps_equal_the_dense_map_on_every_kind_of_cell() {
        let mut seen = [0usize; 3];
        let mut slow = 0;
        let mut compare = |b: &Axis, k: &Axis| {
            let m = stability_map(3, b, k).unwrap();
            let d = stability_map_dense(3, b, k).unwrap();
            for (ik, &kv) in m.k.iter().enumerate() {
                for (ib, &bv) in m.b.iter().enumerate() {
                    let i = ik * b.count + ib;
                    let (v, g, g0) = (m.verdict[i], m.growth_rate[i], d.growth_rate[i]);
                    assert_eq!(v, d.verdict[i], "b={bv} k={kv}: {g} vs {g0}");
                    assert!(
                        (g - g0).abs() < 1e-8 * (1.0 + g0),
                        "b={bv} k={kv}: {g} vs {g0}"
                    );
                    seen[v.code() as usize] += 1;
                    if v != Verdict::Stable && g < 1e-2 {
                        slow += 1;
                    }
                }
            }
        };
        compare(
            &Axis::b(0.01, 1.5, 41).unwrap(),
            &Axis::k(0.0, 3.0, 41).unwrap(),
        );
        let mut ends = 0;
        for b in [0.05, 0.2, 0.45, 0.8] {
            for &end in crate::boundary::stable_intervals(3, b, 3.0)
                .unwrap()
                .iter()
                .flatten()
            {
                for (lo, hi) in [(1.0 - 1e-5, 1.0 - 1e-7), (1.0 + 1e-7, 1.0 + 1e-5)] {
                    compare(
                        &Axis::b(b, b, 1).unwrap(),
                        &Axis::k(end * lo, end * hi, 5).unwrap(),
                    );
                }
                ends += 1;
            }
        }
        assert!(ends >= 6, "{ends}");
        assert!(seen.iter().all(|&n| n > 50), "{seen:?}");
        assert!(slow >= 2 * ends, "{slow} slowly growing cells");
    }

    #[test]
    fn estrin_polynomials_are_their_sums() {
        let c = [0.3, -1.7, 2.9, 0.05, -4.0, 1.25, 0.6];
        for k in [-3.0f64, -0.5, 0.0, 1e-3, 0.7, 2.0, 25.0] {
            let sum = |m: usize| (0..m).map(|i| c[i] * k.powi(i as i32)).sum::<f64>();
            let size = |m: usize| (0..m).map(|i| (c[i] * k.powi(i as i32)).abs()).sum::<f64>();
            let check = |got: f64, m: usize| {
                assert!(
                    (got - sum(m)).abs() <= 8.0 * f64::EPSILON * size(m),
                    "M={m} k={k}"
                );
            };
            check(poly(&[c[0]], k), 1);
            check(poly(&[c[0], c[1], c[2]], k), 3);
            check(poly(&[c[0], c[1], c[2], c[3], c[4]], k), 5);
            check(poly(&c, k), 7);
        }
        assert_eq!(poly::<0>(&[], 2.0), 0.0);
    }

    #[test]
    fn cube_roots_to_the_bound_of_two_halley_steps() {
        // Halley's relative error goes e -> (2 / 3) e^3: from the first approximation's <= 3.5 %
        // to 3e-5, then 2e-14 (plus rounding).
        let mut checked = 0;
        for e in (-300..=300).step_by(7) {
            for m in [1.0, 1.37, 2.9, 7.77] {
                for v in [m * 10f64.powi(e), -m * 10f64.powi(e)] {
                    let (y, y0) = (cube_root(v), v.cbrt());
                    assert!((y - y0).abs() <= 2.1e-14 * y0.abs(), "{v}: {y} vs {y0}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 688);
        for v in [0.0, -0.0, 1e-310, -1e-320, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(cube_root(v).to_bits(), v.cbrt().to_bits(), "{v}");
        }
        assert!(cube_root(f64::NAN).is_nan());
    }

    #[test]
    fn single_real_root_of_cubics_with_known_roots() {
        // (mu - r)(mu^2 - 2 a mu + a^2 + w^2): one real root r beside a +- i w, the pair from
        // nearly double (w = 1e-7 (1 + |a|)) to far off the axis, on either side of r, scales six
        // orders apart.
        let mut checked = 0;
        for r in [-300.0f64, -2.0, -0.1, 1e-5, 0.7, 40.0] {
            for a in [-50.0f64, -1.0, -1e-3, 0.2, 3.0] {
                for w in [1e-7, 1e-3, 0.5, 20.0] {
                    let w = w * (1.0 + a.abs());
                    let m = a * a + w * w;
                    let e2 = -(r + 2.0 * a);
                    let e4 = m + 2.0 * a * r;
                    let e6 = -r * m;
                    let scale = r.abs() + a.abs() + w;
                    match single_real_root(e2, e4, e6) {
                        Some(x) => {
                            assert!(
                                (x - r).abs() <= 1e-12 * scale,
                                "r = {r}, a = {a}, w = {w}: {x}"
                            );
                            checked += 1;
                        }
                        // Only a pair double to rounding may leave the formula without a
                        // real root (judge sends those cells to the general path anyway).
                        None => assert!(w < 1e-6 * (1.0 + a.abs()), "r = {r}, a = {a}, w = {w}"),
                    }
                }
            }
        }
        assert!(checked >= 110, "{checked}");
        // Three real roots: no single one.
        assert_eq!(single_real_root(-6.0, 11.0, -6.0), None);
    }

    #[test]
    fn largest_real_root_of_cubics_with_known_roots() {
        // mu^3 + e2 mu^2 + e4 mu + e6 = (mu - r1)(mu - r2)(mu - r3), spreads from clustered
        // roots to ones six orders apart, of either sign.
        let mut checked = 0;
        for (i, r1) in [-3.0, -1.0, -1e-3, 0.0, 2e-4, 0.5].into_iter().enumerate() {
            for r2 in [-2.5, -0.7, 1e-6, 0.3] {
                for r3 in [-0.2, 0.1, 1.0, 250.0] {
                    let (r1, r2, r3) = (r1 * (1.0 + 0.01 * i as f64), r2, r3);
                    let e2 = -(r1 + r2 + r3);
                    let e4 = r1 * r2 + r1 * r3 + r2 * r3;
                    let e6 = -r1 * r2 * r3;
                    let top = r1.max(r2).max(r3);
                    let scale = r1.abs() + r2.abs() + r3.abs();
                    let x = largest_real_root(e2, e4, e6);
                    assert!(
                        (x - top).abs() <= 1e-12 * scale,
                        "roots {r1}, {r2}, {r3}: {x} vs {top}"
                    );
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 96);
    }
}
