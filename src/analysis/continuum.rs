//! The continuum limit of the chain: an inextensible Euler-Bernoulli beam with the chain's
//! distributed mass, added mass, rotary inertia and Munk moment, free at both ends, coasting
//! along its length, linearised about straight motion and discretised by a Legendre Galerkin
//! (Ritz) method. This is the independent model against which [`crate::limit`] checks the
//! extrapolation of the chain's stable windows to `N -> infinity`. The derivation is in
//! `docs/continuum.md`.
//!
//! # The beam
//! Per unit length (link length `2a = 2` in paper units) the chain carries the axial mass
//! `mu1 = m1 / 2`, the lateral mass `mu2 = m2 / 2`, the rotary inertia `j = J / 2`, the bending
//! stiffness `EI = 2a k = 2 k` (a hinge of stiffness `k` every `2a`: moment `k theta` with
//! `theta ~ 2a beta_s`), and the Munk moment `(mu2 - mu1) U^2 beta` per unit length on a
//! section at angle of attack `beta` (the per-link Munk moment `(m2 - m1) U^2 beta` of the
//! Kirchhoff equations). Linearising each link's Kirchhoff equations with hinge forces and
//! passing to the continuum gives, for the lateral displacement `y(s, t)`, `s in [0, L]`,
//!
//! ```text
//! mu2 y_tt - 2 c U y_st + c U^2 y_ss + EI y_ssss - j y_sstt = 0,   c = mu2 - mu1 = (1 - b^2)/2,
//! free ends:  EI y_ss = 0,   EI y_sss - j y_stt - c U (y_t - U y_s) = 0   (no moment, no shear).
//! ```
//!
//! With `sigma = s / L`, `tau = U t / L`, `y = L eta` it becomes
//! `mu2 eta_tt - 2 c eta_st + c eta_ss + K eta_ssss - j' eta_sstt = 0` with `K = EI / (U^2 L^2)`,
//! `j' = j / L^2`, the Euler-Lagrange equation of
//!
//! ```text
//! l = 1/2 mu1 eta_t^2 + 1/2 c (eta_t - eta_s)^2 + 1/2 j' eta_st^2 - 1/2 K eta_ss^2,
//! ```
//!
//! whose natural boundary conditions are exactly the free-end conditions above. A chain of `N`
//! links has `L = 2N`; its stiffness in units of the reference `k_ref(N) = 1/(4 sin^2(pi/2N))`
//! ([`crate::limit::k_ref`]) is `kappa = k / k_ref`, so `K = kappa k_ref(N) / (2 N^2)` and
//! `j' = J / (8 N^2)`. As `N -> infinity` at fixed `kappa`, `K -> kappa / (2 pi^2)` and
//! `j' -> 0`: rotary inertia (and any other `O(a^2/L^2)` detail of a link) drops out of the
//! limit, which depends on `b` only through `mu2` and `c` ([`BeamLength::Limit`]).
//! [`BeamLength::Chain`] keeps the finite length and rotary inertia of an `N`-link chain.
//!
//! # Discretisation
//! `eta = sum_n q_n(tau) phi_n(sigma)` with the orthonormal shifted Legendre polynomials
//! `phi_n = sqrt(2n + 1) P_n(2 sigma - 1)`, `n < modes`. With the exact derivative matrix
//! `phi_n' = sum_m D_mn phi_m` (`D_mn = 2 sqrt((2m+1)(2n+1))` for `m < n`, `n - m` odd) every
//! integral is exact matrix algebra: `M = mu2 I + j' D^T D`, `G = c (D^T - D)` (gyroscopic,
//! skew), `K_q = K (D^2)^T D^2 - c D^T D`, and `M q'' + G q' + K_q q = 0`: a conservative
//! gyroscopic system, so the spectrum is symmetric under `lambda -> -lambda` as the chain's is.
//! The free-end conditions are natural: nothing is imposed, and the method converges
//! spectrally (see the tests and `docs/continuum.md`).
//!
//! Two exact zero eigenvalues remain, a Jordan pair: the lateral translation `eta = 1` and the
//! rotation of body and path together, `eta = sigma + tau` (the chain's reduction by SE(2)
//! removes the same two). The first-order matrix is deflated exactly by an orthogonal
//! similarity onto the complement of that invariant subspace.
//!
//! Polynomial stiffness grows like `modes^8` while the modes that decide stability are `O(1)`;
//! to keep rounding small the first-order form is written in the coordinates
//! `(S V^T q, V^T q')`, `D^2 = U Sigma V^T` (an SVD), `S = diag(sqrt(K sigma_i^2 + mu2))`,
//! whose norm grows like `modes^4` only.

use crate::error::{Error, Result};
use crate::params::{Inertia, check_count, check_range, limits};
use crate::stability;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// Default number of Legendre modes: the stable interval is converged to ~1e-13 in `kappa` by
/// 24 modes (see the convergence test).
pub const DEFAULT_MODES: usize = 24;
/// Fewest Legendre modes accepted (the two rigid modes and enough bending modes).
pub const MIN_MODES: usize = 6;
/// Most Legendre modes accepted (beyond ~64 the `modes^4` growth of the norm costs accuracy).
pub const MAX_MODES: usize = 64;
/// Default upper end of the `kappa` search (the divergence end is `1 - b^2 <= 1`).
pub const KAPPA_MAX: f64 = 2.0;
/// Scan points on `(0, kappa_max]` of the beam's interval search.
pub const SCAN_POINTS: usize = 200;
/// A growth rate (units `U / L`) below `GROWTH_TOLERANCE + ROUNDING_FACTOR * dim * eps * s`
/// (`s` the balanced norm) counts as zero in the scan. It only decides brackets: every end is
/// then the zero of a smooth test function, so it carries no such band.
pub const GROWTH_TOLERANCE: f64 = 1e-6;
/// See [`GROWTH_TOLERANCE`].
pub const ROUNDING_FACTOR: f64 = 1e3;
/// Verdict bisection hands over to Brent's method at this relative bracket width.
pub const COARSE_WIDTH: f64 = 1e-7;
/// Brent's method stops when successive iterates agree to this relative accuracy.
pub const BRENT_RELATIVE_TOLERANCE: f64 = 1e-14;
/// Iteration cap of Brent's method.
pub const BRENT_MAX_ITERATIONS: usize = 100;
/// Relative offset of the two scan points placed around the static buckling load.
pub const SCAN_OFFSET: f64 = 1e-7;
/// Cap on bisection steps per boundary.
pub const MAX_BISECTIONS: usize = 200;

/// Which beam: the `N -> infinity` limit, or the beam as long as an `N`-link chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BeamLength {
    /// The limit `N -> infinity` at fixed `kappa`: `K = kappa / (2 pi^2)`, no rotary inertia.
    Limit,
    /// A beam of length `L = 2N` with the chain's rotary inertia `J / 2` per unit length and
    /// `EI = 2 k`, `k = kappa k_ref(N)`.
    Chain(usize),
}

/// The linearised, discretised beam for one aspect ratio `b`.
#[derive(Debug, Clone)]
pub struct Beam {
    length: BeamLength,
    mu2: f64,
    c: f64,
    /// Scaled rotary inertia `j' = j / L^2`.
    rotary: f64,
    /// `K = factor * kappa`.
    stiffness_factor: f64,
    /// Right singular vectors of `D^2` and its singular values.
    v: DMatrix<f64>,
    sv: DVector<f64>,
    /// `V^T G V / c`, `V^T D^T D V`, `V^T M V`.
    g_t: DMatrix<f64>,
    c_t: DMatrix<f64>,
    m_t: DMatrix<f64>,
    /// Coefficients of the Jordan pair: `e0` (translation) and `ell` (`sigma`).
    modes: usize,
}

/// The exact Legendre derivative matrix on `[0, 1]` for the orthonormal basis:
/// `phi_n' = sum_m D[m, n] phi_m`.
pub fn derivative_matrix(modes: usize) -> DMatrix<f64> {
    DMatrix::from_fn(modes, modes, |m, n| {
        if m < n && (n - m) % 2 == 1 {
            2.0 * (((2 * m + 1) * (2 * n + 1)) as f64).sqrt()
        } else {
            0.0
        }
    })
}

impl Beam {
    /// The beam of aspect ratio `b` (validated as for the chain) with `modes` Legendre modes.
    pub fn new(b: f64, length: BeamLength, modes: usize) -> Result<Self> {
        check_range("b", b, limits::B_MIN, limits::B_MAX)?;
        check_count("modes", modes, MIN_MODES, MAX_MODES)?;
        let inertia = Inertia::of_ellipse(b);
        let mu1 = inertia.m1 / 2.0;
        let mu2 = inertia.m2 / 2.0;
        let c = mu2 - mu1;
        let (rotary, stiffness_factor) = match length {
            BeamLength::Limit => (0.0, 1.0 / (2.0 * PI * PI)),
            BeamLength::Chain(n) => {
                check_count("links", n, 2, limits::MAX_LINKS)?;
                let nf = n as f64;
                (
                    inertia.j / (8.0 * nf * nf),
                    crate::limit::k_ref(n) / (2.0 * nf * nf),
                )
            }
        };
        let d = derivative_matrix(modes);
        let d2 = &d * &d;
        let svd = nalgebra::linalg::SVD::try_new(d2, false, true, f64::EPSILON, 100 * modes)
            .ok_or(Error::EigenNoConvergence {
                size: modes,
                max_iterations: 100 * modes,
            })?;
        let v = svd
            .v_t
            .as_ref()
            .ok_or(Error::Singular {
                what: "the SVD of the beam's curvature matrix",
            })?
            .transpose();
        let sv = svd.singular_values.clone();
        let dtd = d.transpose() * &d;
        let g = d.transpose() - &d;
        let g_t = v.transpose() * g * &v;
        let c_t = v.transpose() * &dtd * &v;
        let m = DMatrix::identity(modes, modes) * mu2 + &dtd * rotary;
        let m_t = v.transpose() * m * &v;
        Ok(Beam {
            length,
            mu2,
            c,
            rotary,
            stiffness_factor,
            v,
            sv,
            g_t,
            c_t,
            m_t,
            modes,
        })
    }

    /// The beam's length model.
    pub fn length(&self) -> BeamLength {
        self.length
    }

    /// Number of Legendre modes.
    pub fn modes(&self) -> usize {
        self.modes
    }

    /// Lateral mass per unit length `mu2`, the Munk coefficient `c = mu2 - mu1` and the scaled
    /// rotary inertia `j'`.
    pub fn coefficients(&self) -> (f64, f64, f64) {
        (self.mu2, self.c, self.rotary)
    }

    /// The scaled bending stiffness `K = EI / (U^2 L^2)` at `kappa`.
    pub fn bending_stiffness(&self, kappa: f64) -> f64 {
        self.stiffness_factor * kappa
    }

    /// The static buckling load of the beam, `kappa_d` with `K pi^2 = c` (the free beam's
    /// first buckling mode `beta = cos(pi sigma)` of `K beta'' + c beta = 0`, `beta' = 0` at the
    /// ends): `1 - b^2` for the limit beam; not positive for `b >= 1`.
    pub fn static_divergence(&self) -> f64 {
        self.c / (PI * PI * self.stiffness_factor)
    }

    /// The `(2 modes - 2)`-square first-order matrix at `kappa` (time in units `L / U`), with
    /// the Jordan pair of rigid zero modes deflated.
    pub fn matrix(&self, kappa: f64) -> Result<DMatrix<f64>> {
        let n = self.modes;
        let kb = self.bending_stiffness(kappa);
        let s: Vec<f64> = self
            .sv
            .iter()
            .map(|&x| (kb * x * x + self.mu2).sqrt())
            .collect();
        // Stiffness in V coordinates: K Sigma^2 - c C~.
        let mut kq = -&self.c_t * self.c;
        for i in 0..n {
            kq[(i, i)] += kb * self.sv[i] * self.sv[i];
        }
        let chol = self.m_t.clone().cholesky().ok_or(Error::Singular {
            what: "the beam's mass matrix",
        })?;
        let mut lower_left = chol.solve(&kq);
        for j in 0..n {
            for i in 0..n {
                lower_left[(i, j)] /= -s[j];
            }
        }
        let lower_right = -chol.solve(&(&self.g_t * self.c));
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = s[i];
        }
        a.view_mut((n, 0), (n, n)).copy_from(&lower_left);
        a.view_mut((n, n), (n, n)).copy_from(&lower_right);
        // The Jordan pair: (q, q') = (e0, 0) and (sigma, e0), sigma = phi0/2 + phi1/(2 sqrt 3).
        let mut e0 = DVector::zeros(n);
        e0[0] = 1.0;
        let mut ell = DVector::zeros(n);
        ell[0] = 0.5;
        ell[1] = 0.5 / 3f64.sqrt();
        let vt_e0 = self.v.transpose() * &e0;
        let vt_ell = self.v.transpose() * &ell;
        let mut basis = DMatrix::zeros(2 * n, 2);
        for i in 0..n {
            basis[(i, 0)] = s[i] * vt_e0[i];
            basis[(i, 1)] = s[i] * vt_ell[i];
            basis[(n + i, 1)] = vt_e0[i];
        }
        let qr = basis.qr();
        // Q^T A Q, Q the full orthogonal factor; its trailing block is the deflated matrix.
        let mut qta = a;
        qr.q_tr_mul(&mut qta);
        let mut qtaq = qta.transpose();
        qr.q_tr_mul(&mut qtaq);
        let qtaq = qtaq.transpose();
        Ok(qtaq.view((2, 2), (2 * n - 2, 2 * n - 2)).into_owned())
    }

    /// Eigenvalues at `kappa` (units `U / L`; multiply by `U / L = 1 / (2N)` for the chain's
    /// time unit `a / U`) and the balanced norm of the matrix they come from.
    pub fn eigenvalues(&self, kappa: f64) -> Result<(Vec<Complex<f64>>, f64)> {
        stability::eigenvalues_and_scale(&self.matrix(kappa)?)
    }

    /// Growth rate (largest real part, units `U / L`) at `kappa` and whether it counts as zero.
    pub fn judge(&self, kappa: f64) -> Result<(bool, f64)> {
        let (ev, scale) = self.eigenvalues(kappa)?;
        let growth = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        let tol = GROWTH_TOLERANCE + ROUNDING_FACTOR * ev.len() as f64 * f64::EPSILON * scale;
        Ok((growth <= tol, growth.max(0.0)))
    }

    fn stable(&self, kappa: f64) -> Result<bool> {
        Ok(self.judge(kappa)?.0)
    }

    /// `sign(det A) |det A|^(1/dim)`: continuous, and zero exactly where an eigenvalue is 0
    /// (a divergence). The root keeps it finite for large matrices.
    pub fn determinant_test(&self, kappa: f64) -> Result<f64> {
        Ok(stability::root_determinant(self.matrix(kappa)?))
    }

    /// Stable `kappa`-intervals in `(0, kappa_max]` ([`SCAN_POINTS`] scan points).
    ///
    /// Every change of verdict between scan points is bisected to [`COARSE_WIDTH`], then the
    /// end is the zero of a smooth test function found by Brent's method: the determinant
    /// ([`Beam::determinant_test`]) for a divergence, `Re d^2` of the colliding pair
    /// (`d = (l1 - l2)/2`) for a flutter. (The chain's flutter ends in [`crate::boundary`]
    /// use the Krein-collision test of its Hamiltonian form instead,
    /// [`crate::krein::KreinPencil::flutter_test`]; the beam has no such form built.)
    pub fn stable_intervals(&self, kappa_max: f64) -> Result<Vec<[f64; 2]>> {
        self.stable_intervals_with(kappa_max, SCAN_POINTS)
    }

    /// As [`Beam::stable_intervals`] with `n` scan points.
    pub fn stable_intervals_with(&self, kappa_max: f64, n: usize) -> Result<Vec<[f64; 2]>> {
        crate::params::check_positive("kappa_max", kappa_max, 100.0)?;
        check_count("scan points", n, 2, 1_000_000)?;
        let mut ks: Vec<f64> = (1..=n).map(|i| kappa_max * i as f64 / n as f64).collect();
        // Near the tip of the region the window [kappa_flutter, kappa_d] is far narrower than
        // the scan spacing; the static buckling load kappa_d is known in closed form, so it is
        // always bracketed by two scan points.
        let kd = self.static_divergence();
        if kd > 0.0 && kd * (1.0 + SCAN_OFFSET) < kappa_max {
            ks.extend([kd * (1.0 - SCAN_OFFSET), kd * (1.0 + SCAN_OFFSET)]);
            ks.sort_by(f64::total_cmp);
        }
        let n = ks.len();
        let mut stable = Vec::with_capacity(n);
        for &k in &ks {
            stable.push(self.stable(k)?);
        }
        crate::boundary::intervals_from_scan(
            &ks,
            &stable,
            kappa_max,
            |k| self.stable(k),
            |lo, hi, lo_stable| self.locate(lo, hi, lo_stable),
        )
    }

    fn locate(&self, lo: f64, hi: f64, lo_stable: bool) -> Result<f64> {
        let (mut lo, mut hi) = (lo, hi);
        for _ in 0..MAX_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if hi - lo <= COARSE_WIDTH * mid || mid <= lo || mid >= hi {
                break;
            }
            if self.stable(mid)? == lo_stable {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let unstable_end = if lo_stable { hi } else { lo };
        Ok(self
            .refine(lo, hi, unstable_end)?
            .unwrap_or(0.5 * (lo + hi)))
    }

    /// The smooth test function of the instability seen at `unstable`.
    pub fn test_function(&self, unstable: f64) -> Result<impl Fn(f64) -> f64 + '_> {
        let (ev, scale) = self.eigenvalues(unstable)?;
        let worst = ev
            .iter()
            .copied()
            .filter(|z| z.im >= 0.0)
            .max_by(|x, y| x.re.total_cmp(&y.re))
            .unwrap_or(Complex::new(0.0, 0.0));
        let divergence = worst.im.abs() <= stability::CLUSTER_RADIUS * scale.max(1.0);
        let centre = Complex::new(0.0, worst.im);
        Ok(move |k: f64| -> f64 {
            if divergence {
                return self.determinant_test(k).unwrap_or(f64::NAN);
            }
            let Ok((mut near, _)) = self.eigenvalues(k) else {
                return f64::NAN;
            };
            near.sort_by(|x, y| (x - centre).norm().total_cmp(&(y - centre).norm()));
            let half = (near[0] - near[1]) * 0.5;
            (half * half).re
        })
    }

    fn refine(&self, lo: f64, hi: f64, unstable_end: f64) -> Result<Option<f64>> {
        let g = self.test_function(unstable_end)?;
        let width = hi - lo;
        let stable_is_lo = unstable_end == hi;
        let g_unstable = g(unstable_end);
        for push in [0.0, 1.0, 2.0, 4.0, 8.0, 16.0] {
            let (a, b) = if stable_is_lo {
                ((unstable_end - width * (1.0 + push)).max(0.0), unstable_end)
            } else {
                (unstable_end, unstable_end + width * (1.0 + push))
            };
            let g_stable = g(if stable_is_lo { a } else { b });
            if !(g_stable.is_finite() && g_unstable.is_finite()) {
                return Ok(None);
            }
            if g_stable * g_unstable < 0.0 {
                return Ok(brent(&g, a, b));
            }
        }
        Ok(None)
    }
}

/// Brent's method on `[a, b]` (a sign change), returning the evaluated point of smallest `|g|`.
pub(crate) fn brent(g: &impl Fn(f64) -> f64, a: f64, b: f64) -> Option<f64> {
    struct Rel;
    impl roots::Convergency<f64> for Rel {
        fn is_root_found(&mut self, y: f64) -> bool {
            y == 0.0
        }
        fn is_converged(&mut self, x1: f64, x2: f64) -> bool {
            (x1 - x2).abs() <= BRENT_RELATIVE_TOLERANCE * x1.abs().max(x2.abs())
        }
        fn is_iteration_limit_reached(&mut self, iter: usize) -> bool {
            iter >= BRENT_MAX_ITERATIONS
        }
    }
    let best = std::cell::Cell::new((f64::INFINITY, f64::NAN));
    let tracked = |k: f64| {
        let v = g(k);
        if v.abs() < best.get().0 {
            best.set((v.abs(), k));
        }
        v
    };
    let found = roots::find_root_brent(a, b, tracked, &mut Rel).ok();
    let (_, k) = best.get();
    found.and(Some(k)).filter(|k| k.is_finite())
}

/// Stable `kappa`-intervals of the limit beam (`N -> infinity`) at aspect ratio `b`, with
/// [`DEFAULT_MODES`] modes, searched on `(0, `[`KAPPA_MAX`]`]`.
pub fn limit_intervals(b: f64) -> Result<Vec<[f64; 2]>> {
    Beam::new(b, BeamLength::Limit, DEFAULT_MODES)?.stable_intervals(KAPPA_MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_matrix_differentiates_legendre_polynomials() {
        // phi_2 = sqrt5 (6 s^2 - 6 s + 1): phi_2' = sqrt5 (12 s - 6) = 2 sqrt15 phi_1.
        let d = derivative_matrix(4);
        assert!((d[(1, 2)] - 2.0 * 15f64.sqrt()).abs() < 1e-14);
        assert_eq!(d[(0, 2)], 0.0);
        // phi_1 = sqrt3 (2 s - 1): phi_1' = 2 sqrt3 = 2 sqrt3 phi_0.
        assert!((d[(0, 1)] - 2.0 * 3f64.sqrt()).abs() < 1e-14);
    }

    #[test]
    fn deflation_removes_exactly_the_rigid_pair() {
        // The full first-order matrix has a double zero; the deflated one has none, and its
        // spectrum is symmetric under lambda -> -lambda.
        let beam = Beam::new(0.2, BeamLength::Limit, 16).unwrap();
        let (ev, _) = beam.eigenvalues(0.8).unwrap();
        assert_eq!(ev.len(), 30);
        let smallest = ev.iter().map(|z| z.norm()).fold(f64::INFINITY, f64::min);
        assert!(smallest > 0.1, "{smallest}");
        for z in &ev {
            let mirror = ev
                .iter()
                .map(|w| (w + z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(mirror < 1e-7 * (1.0 + z.norm()), "{z} has no -{z}");
        }
    }

    #[test]
    fn divergence_end_is_the_static_buckling_of_the_free_beam() {
        // Static problem: K beta'' + c beta = 0, beta' = 0 at the ends: K = c / pi^2, i.e.
        // kappa = 2 pi^2 c / pi^2 = 1 - b^2 for the limit beam.
        for b in [0.1, 0.3, 0.6] {
            let beam = Beam::new(b, BeamLength::Limit, 32).unwrap();
            let g = |k: f64| beam.determinant_test(k).unwrap();
            let exact = 1.0 - b * b;
            let (lo, hi) = (g(exact * (1.0 - 1e-9)), g(exact * (1.0 + 1e-9)));
            assert!(lo * hi < 0.0, "b = {b}: {lo} {hi}");
        }
    }
}
