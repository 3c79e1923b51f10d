//! The spectrum of the free chain (every joint stiffness zero) in closed form.
//!
//! # Why a closed form
//! At `k = 0` the dense eigen-solve of `A'` is not to be trusted for long chains: the
//! eigenvectors of the free chain are exponentially localised at one end of it and the left
//! eigenvectors at the other (see below), so the eigenvalue condition numbers grow like
//! `|rho|^N` (measured at b = 0.15: ~1e4 at N = 4, ~5e8 at N = 8, ~1e18 at N = 16). From
//! N ~ 12 on the computed eigenvalues of the fast cluster are rounding (a ring of complex values
//! about a real cluster, a growth rate up to 67 % too large at N = 64 and the wrong kind);
//! LAPACK does the same. The closed form below is exact, costs `O(N)`, and its only rounding is
//! that of the roots of `N / 2` quadratics.
//!
//! # Derivation (docs/model.md, section 4a)
//! Linearise about straight swimming at unit speed along the chain, link `i = 1..N` between
//! hinges `i - 1` and `i`, with `Y_i` the lateral displacement of hinge `i`, `l` the arm (centre
//! to hinge, `a + gap / 2`), link centre `y_i = (Y_{i-1} + Y_i) / 2`, heading
//! `phi_i = (Y_i - Y_{i-1}) / (2 l)`, and `g_i` the lateral force of hinge `i` on link `i`
//! (`g_0 = g_N = 0`: free ends). With `Delta = m2 - m1`, each link's Kirchhoff equations
//! (lateral momentum `m2 y_dot - Delta phi`, Munk moment `-Delta (y_dot - phi)`) read, for
//! modes `e^(lambda t)`,
//!
//! ```text
//! m2 lambda^2 y_i - Delta lambda phi_i              = g_i - g_(i-1),
//! J lambda^2 phi_i + Delta (lambda y_i - phi_i)     = l (g_i + g_(i-1)).
//! ```
//!
//! Eliminating the forces leaves a three-term recurrence over the hinges,
//!
//! ```text
//! (s - c) Y_(i+1) + 2 p Y_i + (s + c) Y_(i-1) = 0,     1 <= i <= N - 1,
//! p = (m2 l^2 + J) mu - Delta,   s = (m2 l^2 - J) mu + Delta,   c = 2 Delta l lambda,
//! ```
//!
//! (`mu = lambda^2`, the equations multiplied by `l^2`) with the free-end conditions
//! `(s - c) Y_1 + p Y_0 = 0` and `p Y_N + (s + c) Y_(N-1) = 0`. The coupling is not reciprocal
//! (`s - c != s + c`: the flow past the chain tells its head from its tail), so
//! `Y_i = rho^i X_i` with `rho^2 = (s + c) / (s - c)` turns it into the symmetric recurrence
//! `X_(i+1) + X_(i-1) = 2 cos(theta) X_i`, `cos theta = -p / sqrt(s^2 - c^2)`, whose free-end
//! solutions are `X_i = cos(i theta)` with `sin(N theta) = 0`: `theta_j = j pi / N`. Squaring,
//! every `j = 1..N-1` gives a root of
//!
//! ```text
//! Q_j(mu) = p(mu)^2 - cos^2(j pi / N) (s(mu)^2 - 4 Delta^2 l^2 mu),
//! ```
//!
//! `j` and `N - j` the two roots of the same quadratic; `j = N / 2` (N even) the single root
//! `mu = Delta / (m2 l^2 + J)`; and `theta = 0` (`X_i = 1`) the root
//! `mu_0 = Delta m1 / (m2 J)` of a single rigid ellipse (paper Sec. 3), for every N. These are
//! the `N` roots `mu` of `det(lambda I - A') = q(lambda^2)`; the spectrum of `A'` is
//! `+-sqrt(mu)`. The localisation `|rho|^i` of the eigenvectors (and `|rho|^-i` of the left
//! ones) is what makes the dense solve ill-conditioned.

use crate::error::{Error, Result};
use crate::params::{Hydro, Model};
use nalgebra::Complex;

/// The free chain: `N` identical links with free joints (`k = 0`) and the decoupled added
/// mass, whose linearisation at steady swimming has the closed-form spectrum of the module
/// docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeChain {
    links: usize,
    m1: f64,
    m2: f64,
    j: f64,
    arm: f64,
}

impl FreeChain {
    /// The free chain of the geometry of `model` (its stiffness is ignored). An error for the
    /// coupled added mass, to which the closed form does not apply.
    pub fn new(model: &Model) -> Result<Self> {
        if model.hydro() != Hydro::Decoupled {
            return Err(Error::input(
                "hydro",
                "coupled",
                "the free chain's closed form needs the decoupled added mass",
            ));
        }
        let i = model.inertia();
        Ok(FreeChain {
            links: model.links(),
            m1: i.m1,
            m2: i.m2,
            j: i.j,
            arm: 1.0 + 0.5 * model.gap(),
        })
    }

    /// Whether `model` is a free chain the closed form applies to: the decoupled added mass and
    /// every joint stiffness exactly zero (one link included).
    pub fn applies(model: &Model) -> bool {
        model.hydro() == Hydro::Decoupled && model.stiffness().iter().all(|&k| k == 0.0)
    }

    /// The number of links N.
    pub fn links(&self) -> usize {
        self.links
    }

    /// The `N` roots `mu = lambda^2` of `q` (`det(lambda I - A') = q(lambda^2)`): `mu_0 =
    /// Delta m1 / (m2 J)`, the two roots of `Q_j` for `1 <= j < N / 2`, and
    /// `Delta / (m2 l^2 + J)` for even N (module docs). Real roots are returned with a zero
    /// imaginary part; a quadratic with a negative discriminant gives a conjugate pair.
    pub fn squared_eigenvalues(&self) -> Vec<Complex<f64>> {
        let n = self.links;
        let (m1, m2, jj, l) = (self.m1, self.m2, self.j, self.arm);
        let delta = m2 - m1;
        let ml2 = m2 * l * l;
        let mut mu = Vec::with_capacity(n);
        mu.push(Complex::new(delta * m1 / (m2 * jj), 0.0));
        for j in 1..n {
            if 2 * j > n {
                break;
            }
            if 2 * j == n {
                mu.push(Complex::new(delta / (ml2 + jj), 0.0));
                break;
            }
            let (a, b, c) = self.quadratic(j);
            mu.extend(self.roots(a, b, c));
        }
        mu
    }

    /// The coefficients `(a, b, c)` of `Q_j(mu) = a mu^2 + b mu + c`, `1 <= j < N / 2`: with
    /// `p = (m2 l^2 + J) mu - Delta`, `s = (m2 l^2 - J) mu + Delta` (`ml2 = m2 l^2`),
    /// `a = (ml2 + J)^2 - cos^2 (ml2 - J)^2 = sin^2 (ml2 + J)^2 + 4 cos^2 ml2 J > 0`,
    /// `b = -2 Delta (ml2 + J) - cos^2 (2 Delta (ml2 - J) - 4 Delta^2 l^2)`,
    /// `c = Delta^2 sin^2` (`cos`, `sin` of `j pi / N`).
    fn quadratic(&self, j: usize) -> (f64, f64, f64) {
        let (m1, m2, jj, l) = (self.m1, self.m2, self.j, self.arm);
        let delta = m2 - m1;
        let ml2 = m2 * l * l;
        let angle = std::f64::consts::PI * j as f64 / self.links as f64;
        let (sin2, cos2) = (angle.sin().powi(2), angle.cos().powi(2));
        let a = sin2 * (ml2 + jj).powi(2) + 4.0 * cos2 * ml2 * jj;
        let b = -2.0 * delta * ((ml2 + jj) + cos2 * (ml2 - jj - 2.0 * delta * l * l));
        let c = delta * delta * sin2;
        (a, b, c)
    }

    /// The two roots of `a mu^2 + b mu + c` (`a > 0`): real ones without cancellation (the
    /// larger in magnitude from the formula, the other from the product `c / a`), else a
    /// conjugate pair.
    fn roots(&self, a: f64, b: f64, c: f64) -> [Complex<f64>; 2] {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let q = -0.5 * (b + disc.sqrt().copysign(b));
            if q == 0.0 {
                [Complex::new(0.0, 0.0); 2]
            } else {
                [Complex::new(q / a, 0.0), Complex::new(c / q, 0.0)]
            }
        } else {
            let (re, im) = (-b / (2.0 * a), (-disc).sqrt() / (2.0 * a));
            [Complex::new(re, im), Complex::new(re, -im)]
        }
    }

    /// The `2N` eigenvalues of `A'`, `+-sqrt(mu)` over [`FreeChain::squared_eigenvalues`]
    /// (for a complex `mu` its conjugate is also in the list, so the spectrum is symmetric under
    /// `lambda -> -lambda` and conjugation by construction), sorted by decreasing real part
    /// then decreasing imaginary part.
    pub fn eigenvalues(&self) -> Vec<Complex<f64>> {
        let mut ev: Vec<Complex<f64>> = self
            .squared_eigenvalues()
            .into_iter()
            .flat_map(|m| {
                let r = root(m);
                [r, -r]
            })
            .collect();
        ev.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        ev
    }

    /// The growth rate `max Re sqrt(mu)` (0 when every `mu` is real and `<= 0`) and whether the
    /// fastest mode is real (a divergence) rather than a complex quartet (flutter).
    pub fn growth(&self) -> (f64, bool) {
        let mut best = (0.0, false);
        for m in self.squared_eigenvalues() {
            let r = root(m);
            if r.re > best.0 || (r.re == best.0 && r.re > 0.0 && m.im == 0.0) {
                best = (r.re, m.im == 0.0);
            }
        }
        best
    }
}

impl FreeChain {
    /// A bound on the rounding error of [`FreeChain::growth`]'s rate: the roots of each
    /// quadratic `a mu^2 + b mu + c` are computed from coefficients accurate to a few `eps`,
    /// so `mu` errs by `~8 eps (|b| + sqrt(|b^2 - 4ac|) + |4ac|^(1/2)) / a` plus the rounding of
    /// the discriminant `delta = 8 eps (b^2 + 4 |ac|)` propagated through its square root
    /// (`delta / sqrt|b^2 - 4ac|`, at most `sqrt(delta)` at a double root), and
    /// `lambda = sqrt(mu)` by that over `2 |lambda|` (at most its square root near 0). The
    /// largest over the modes within that bound of the fastest.
    pub fn growth_error(&self) -> f64 {
        let eps = f64::EPSILON;
        let mut errors: Vec<(f64, f64)> = Vec::new();
        let (m1, m2, jj, l) = (self.m1, self.m2, self.j, self.arm);
        let delta = m2 - m1;
        let ml2 = m2 * l * l;
        let (mu0, mu_half) = (delta * m1 / (m2 * jj), delta / (ml2 + jj));
        let n = self.links;
        let simple = |mu: f64| 8.0 * eps * mu.abs();
        errors.push((root(Complex::new(mu0, 0.0)).re, simple(mu0)));
        for j in 1..n {
            if 2 * j > n {
                break;
            }
            if 2 * j == n {
                errors.push((root(Complex::new(mu_half, 0.0)).re, simple(mu_half)));
                break;
            }
            let (a, b, c) = self.quadratic(j);
            let disc = b * b - 4.0 * a * c;
            let rounding = 8.0 * eps * (b * b + 4.0 * (a * c).abs());
            let through_root = if disc.abs() > rounding {
                rounding / disc.abs().sqrt()
            } else {
                rounding.sqrt()
            };
            let d_mu = (8.0 * eps * (b.abs() + disc.abs().sqrt() + (4.0 * a * c).abs().sqrt())
                + through_root)
                / (2.0 * a);
            for m in self.roots(a, b, c) {
                errors.push((root(m).re, d_mu));
            }
        }
        let (growth, _) = self.growth();
        errors
            .into_iter()
            .map(|(re, d_mu)| {
                let d_lambda = if growth > 0.0 {
                    (d_mu / (2.0 * growth)).min(d_mu.sqrt())
                } else {
                    d_mu.sqrt()
                };
                (re, d_lambda)
            })
            .filter(|&(re, d)| re + d >= growth - d)
            .map(|(_, d)| d)
            .fold(0.0, f64::max)
    }
}

/// The square root of `m` with a non-negative real part, exactly imaginary for a real
/// `m <= 0` and exactly real for a real `m >= 0`.
fn root(m: Complex<f64>) -> Complex<f64> {
    if m.im == 0.0 {
        if m.re >= 0.0 {
            Complex::new(m.re.sqrt(), 0.0)
        } else {
            Complex::new(0.0, (-m.re).sqrt())
        }
    } else {
        m.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability;

    fn free(links: usize, b: f64) -> FreeChain {
        FreeChain::new(&Model::uniform(links, b, 0.0).unwrap()).unwrap()
    }

    #[test]
    fn one_link_is_the_rigid_ellipse() {
        for b in [0.05, 0.2, 0.5, 0.9] {
            let (g, real) = free(1, b).growth();
            let sigma = stability::rigid_ellipse_growth_rate(b);
            assert!(
                (g - sigma).abs() <= 1e-14 * sigma,
                "b = {b}: {g} vs {sigma}"
            );
            assert!(real);
        }
    }

    /// The largest distance from an eigenvalue of `exact` to the nearest of `dense`, relative
    /// to `1 + |lambda|`.
    fn worst_distance(exact: &[Complex<f64>], dense: &[Complex<f64>]) -> f64 {
        exact
            .iter()
            .map(|z| {
                let d = dense
                    .iter()
                    .map(|w| (w - z).norm())
                    .fold(f64::INFINITY, f64::min);
                d / (1.0 + z.norm())
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn closed_form_is_the_dense_spectrum_where_that_is_well_conditioned() {
        // Where the dense solve is well conditioned (short chains; slender links only for the
        // shortest, their condition numbers growing ~30-fold a link at b = 0.15) the closed form
        // and the dense eigenvalues of A' agree to 1e-10, both ways round (so neither has
        // a value the other lacks), with touching tips and with a gap.
        let cases = (1..=4usize)
            .flat_map(|n| [0.05, 0.15].map(|b| (n, b)))
            .chain((1..=8).flat_map(|n| [0.3, 0.6, 0.9, 1.3, 3.0].map(|b| (n, b))));
        for (links, b) in cases {
            for gap in [0.0, 0.3] {
                let model = Model::uniform(links, b, 0.0)
                    .unwrap()
                    .with_hydro(Hydro::Decoupled, gap)
                    .unwrap();
                let a = stability::reduce(&crate::linearize::jacobian(&model).unwrap());
                let dense = stability::eigenvalues(&a).unwrap();
                let exact = FreeChain::new(&model).unwrap().eigenvalues();
                assert_eq!(dense.len(), exact.len());
                let (e1, e2) = (
                    worst_distance(&exact, &dense),
                    worst_distance(&dense, &exact),
                );
                assert!(
                    e1.max(e2) <= 1e-10,
                    "N = {links}, b = {b}, gap = {gap}: {e1:e} {e2:e}"
                );
            }
        }
    }

    #[test]
    fn spectrum_is_symmetric_and_has_2n_values() {
        for links in 1..=64 {
            for b in [0.1, 0.37, 0.99, 1.6] {
                let ev = free(links, b).eigenvalues();
                assert_eq!(ev.len(), 2 * links);
                for z in &ev {
                    for w in [-z, -z.conj(), z.conj()] {
                        assert!(
                            ev.iter()
                                .any(|v| (v - w).norm() <= 1e-15 * (1.0 + z.norm())),
                            "N = {links}, b = {b}: {w} missing"
                        );
                    }
                }
            }
        }
    }

    /// Eigenvalues of the free chain computed independently at 40 to 140 significant digits (rounded here to doubles)
    /// (`bench/free_chain_hp.py`: the linearisation in hinge displacements, formed and solved
    /// in multiple precision), `(N, b, re, im)`, each with the largest eigenvalue condition
    /// number there (~1e18 at N = 16, ~1e37 at N = 32, ~1e75 at N = 64, beyond the reach of any double
    /// precision solve of `A'`).
    const HIGH_PRECISION: [(usize, f64, f64, f64); 14] = [
        (3, 0.05, 0.8803617433647194, 0.11598778784036128),
        (3, 0.05, 0.6035712958595991, 0.0),
        (9, 0.05, 0.913046481686454, 0.0385139692978425),
        (16, 0.15, 0.9639960207098908, 0.0),
        (16, 0.15, 0.9623283964332953, 0.0),
        (16, 0.15, 0.8890352708944221, 0.0),
        (16, 0.15, 0.22682493872731985, 0.0),
        (32, 0.15, 0.9635774371388182, 0.0),
        (32, 0.15, 0.9324270423213195, 0.0),
        (32, 0.15, 0.6198344581324596, 0.0),
        (32, 0.15, 0.3285789284743851, 0.0),
        (32, 0.15, 0.11596126789128301, 0.0),
        (64, 0.15, 0.9638912675208002, 0.0),
        (64, 0.15, 0.8049396045452847, 0.0),
    ];

    #[test]
    fn closed_form_is_the_high_precision_spectrum() {
        for (links, b, re, im) in HIGH_PRECISION {
            let want = Complex::new(re, im);
            let got = free(links, b).eigenvalues();
            let d = got
                .iter()
                .map(|z| (z - want).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 1e-14, "N = {links}, b = {b}: {want} missing ({d:e})");
        }
    }

    #[test]
    fn the_k_line_and_the_maps_judge_k_zero_by_the_closed_form() {
        // N = 16, b = 0.15: the dense solve of A'(0) says flutter at 1.005 (a ring of rounding
        // about a real cluster); the truth is a divergence at 0.96399602070989076 (the rigid
        // ellipse's rate, top of every free chain at this b), by the closed form and at 60
        // digits.
        let line = crate::boundary::KLine::new(16, 0.15).unwrap();
        let (v, g) = line.judge(0.0).unwrap();
        assert_eq!(v, stability::Verdict::Divergence);
        assert!((g - 0.9639960207098908).abs() <= 1e-15, "{g}");
        let s = line.spectrum(0.0).unwrap();
        assert_eq!(s.eigenvalues.len(), 33);
        assert_eq!(s.structural_zero().map(|_| ()), Some(()));
        // The maps' k = 0 row, long chains and b across 1, against the closed form cell by cell.
        for links in [4usize, 16, 64] {
            let b_axis = crate::map::Axis::b(0.1, 1.5, 5).unwrap();
            let k_axis = crate::map::Axis::k(0.0, 0.4, 2).unwrap();
            let m = crate::map::stability_map(links, &b_axis, &k_axis).unwrap();
            for (ib, &bv) in m.b.iter().enumerate() {
                let (g, real) = free(links, bv).growth();
                let want = if g == 0.0 {
                    stability::Verdict::Stable
                } else if real {
                    stability::Verdict::Divergence
                } else {
                    stability::Verdict::Flutter
                };
                assert_eq!(m.verdict[ib], want, "N = {links}, b = {bv}");
                assert_eq!(m.growth_rate[ib], g, "N = {links}, b = {bv}");
            }
        }
        // The model's spectrum (the CLI's `eig`, the page's `eigen`) too.
        let model = Model::uniform(32, 0.15, 0.0).unwrap();
        let s = stability::spectrum(&model).unwrap();
        assert_eq!(s.verdict, stability::Verdict::Divergence);
        assert!((s.growth_rate - 0.9639960207098908).abs() <= 1e-15);
        assert_eq!(s.eigenvalues.len(), 65);
    }

    #[test]
    fn the_closed_form_rounding_bound_is_tiny_and_covers_the_high_precision_values() {
        // At most 1.4e-13 here (N = 63, b = 0.05: the quartet of the j ~ N / 2 quadratic, whose
        // discriminant is small, is the most sensitive root); 1e-16 for real roots.
        for links in 1..=64 {
            for b in [0.05, 0.15, 0.5, 0.95] {
                let f = free(links, b);
                let (g, _) = f.growth();
                assert!(
                    f.growth_error() <= 1e-12 * g.max(1.0),
                    "N = {links}, b = {b}: {:e}",
                    f.growth_error()
                );
            }
        }
        for (links, b, re, _) in HIGH_PRECISION.iter().take(4) {
            let f = free(*links, *b);
            if (f.growth().0 - re).abs() < 1e-3 {
                // `re` is the 20-digit value rounded to a double: half an ulp more.
                assert!((f.growth().0 - re).abs() <= f.growth_error() + 0.5 * f64::EPSILON * re);
            }
        }
    }

    /// Growth rates at small `k > 0` (b = 0.15) computed independently at 60 to 90 digits
    /// (`bench/free_chain_hp.py`), `(N, k, growth)`, where the fastest mode's condition number is
    /// 5e17, 8e11, 2e5 and 30 (N = 16, k = 1e-3 .. 1) and 1e36, 6e23, 2e11, 75 (N = 32,
    /// k = 1e-3 .. 1); N = 64 at 90 (k = 0.1) and 40 digits (k = 0.3, 1; 30 digits agree at k = 1).
    const SMALL_K: [(usize, f64, f64); 11] = [
        (16, 0.001, 0.9199974690788897),
        (16, 0.01, 0.867304816641684),
        (16, 0.1, 0.6268851317361089),
        (16, 1.0, 0.07946290478618516),
        (32, 0.001, 0.9184821173019306),
        (32, 0.01, 0.8652792283428008),
        (32, 0.1, 0.615581013528232),
        (32, 1.0, 0.05131670833855977),
        (64, 0.1, 0.609594660744151),
        (64, 0.3, 0.055687298479751846),
        (64, 1.0, 0.031036562600408008),
    ];

    #[test]
    fn the_dense_growth_error_bound_covers_the_high_precision_growth_at_small_k() {
        // Near k = 0 the dense growth rate of a long chain is wrong (at N = 32, k = 0.01, 1.18
        // for 0.865) and its bound says so (here 1.7e2); where the dense rate is right the bound
        // is small. Either way the true rate lies within the bound.
        for (links, k, truth) in SMALL_K {
            let s = stability::spectrum(&Model::uniform(links, 0.15, k).unwrap()).unwrap();
            let bound = s.growth_error.unwrap();
            let error = (s.growth_rate - truth).abs();
            assert!(
                error <= bound,
                "N = {links}, k = {k}: error {error:e}, bound {bound:e}"
            );
            if error > 1e-3 * truth {
                assert!(bound > 0.1 * truth, "N = {links}, k = {k}: bound {bound:e}");
            }
            if (links == 16 && k >= 0.1) || k >= 1.0 {
                assert!(bound <= 1e-6, "N = {links}, k = {k}: bound {bound:e}");
            }
        }
    }
}
