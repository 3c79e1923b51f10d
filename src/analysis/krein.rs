//! The Hamiltonian form of the linearisation and the Krein-collision test of flutter ends.
//!
//! # The Hamiltonian form
//! Steady swimming is a relative equilibrium of a Lie-Poisson system: the momenta
//! `mu = M(theta) u = (Pi, P_x, P_y, p_theta)` of the reference link's `se(2)*` and of the shape
//! evolve by Kirchhoff's equations, `z_dot = J(z) grad E(z)` with `z = (mu, theta)`, the
//! energy-Casimir function
//!
//! ```text
//! E = 1/2 mu^T M(theta)^-1 mu + 1/2 theta^T K theta - (U / P_xe) |P|^2 / 2
//! ```
//!
//! (critical at `z_e = (M0 u_e, 0)`, `P_xe = (M0 u_e)_x`) and the Poisson tensor
//! `J_{Pi,P_y} = P_x`, `J_{Pi,P_x} = -P_y`, `J_{theta,p} = I` (and their skew mirrors). At the
//! equilibrium `J`'s `P_x` row and column vanish (`|P|` is the Casimir, the structural zero),
//! so on `z' = (Pi, P_y, p_theta, theta)` the linearisation is `dz'_dot = J' H dz'` with `J'`
//! invertible and `H` the Hessian of `E`:
//!
//! ```text
//! H_mu,mu       = M0^-1 - (U / P_xe) (e_Px e_Px^T + e_Py e_Py^T)      (P_x row and column then dropped)
//! H_mu,theta    = -M0^-1 B                                            (B_j = M_{,j}(0) u_e)
//! H_theta,theta = B^T M0^-1 B - d^2T/dtheta^2 + K
//! ```
//!
//! all read from [`Linearization`] (`M0`, `B`, and `d^2T/dtheta^2 - K` from `D`). Scaling
//! `(Pi, P_y)` by `sqrt(P_xe)` makes `J'` canonical, `J = [[0, 1], [-1, 0]] + [[0, -I], [I, 0]]`.
//! `J H` is similar to `A'` (the reduced Jacobian of [`crate::stability`]; `dz = T dx` with
//! `T = [[M0, B], [0, I]]`), which `tests::hamiltonian_form_has_the_spectrum_of_a_reduced`
//! checks.
//!
//! # The Krein-collision test
//! `i omega` is an eigenvalue of `J H` exactly when the Hermitian matrix
//! `Q(omega) = H + i omega J` is singular, and `Q` is affine in `omega` (and, for uniform `k`,
//! in `k`: `dQ/dk` is the identity on the `theta` block). Each eigenvalue `eta(omega)` of `Q`
//! is a smooth curve in `omega` (curves of a one-parameter Hermitian family do not cross
//! generically); its zeros are the frequencies of the imaginary eigenvalues, and the sign of
//! its slope `eta' = v^H i J v` there is the eigenvalue's Krein signature. Two imaginary pairs
//! of opposite signature are two zeros of one curve about its extremum `eta* = eta(omega*)`,
//! `eta'(omega*) = 0`: they collide when `eta*` reaches 0 and leave the axis (flutter) once the
//! curve no longer reaches 0. So
//!
//! ```text
//! f(k) = eta*(k) sign(eta''(omega*))
//! ```
//!
//! is negative while both pairs are on the axis and positive once they form a complex
//! quartet, like `Re d^2` of the colliding pair, but far better conditioned: `eta*` is an
//! eigenvalue of a Hermitian matrix, accurate to `~eps |Q|` whatever the collision does to the
//! eigenvalues of `A'` (which rounding moves by `sqrt(eps |A'| gamma)`), and its slope in `k`
//! is `|v_theta|^2` (envelope theorem), of order one, where that of `Re d^2` is small. Its zero
//! is resolved to ~1e-14 relative at N = 64 where `Re d^2`'s was ~1e-9.
//!
//! `eta*` is found by Newton's method on `eta'(omega)`, with `eta'' = -2 r^H Q^+ r`,
//! `r = (i J - eta') v` (second-order perturbation theory, the eigenvalue `eta` itself
//! neglected against the others), each step one complex LU factorisation of `Q` and inverse
//! iteration for the eigenvalue nearest 0.

use crate::error::{Error, Result};
use crate::kinematics::{OMEGA, VX, VY, theta_dot};
use crate::linearize::Linearization;
use nalgebra::{Complex, DMatrix, DVector};

/// Newton steps on `eta'(omega)` before giving up on finding the extremum of the curve.
pub const NEWTON_ITERATIONS: usize = 12;
/// Inverse-iteration steps per factorisation of `Q` (each reduces the error of the
/// eigenvector by `|eta| / |eta_next|`, tiny near a collision).
pub const INVERSE_ITERATIONS: usize = 8;
/// Newton on `eta'(omega)` stops when the next step would change `eta` by less than this
/// fraction of its rounding `eps |Q|_F` (a step `delta` from `omega*` changes `eta` by
/// `eta'' delta^2 / 2`).
pub const FREQUENCY_TOLERANCE: f64 = 1e-4;

/// The Hamiltonian form `(H, J)` of the linearisation of one body geometry (see the module
/// docs), with `H` affine in a uniform stiffness added to the linearisation's own.
#[derive(Debug, Clone)]
pub struct KreinPencil {
    /// `H` in the scaled coordinates `(Pi, P_y, p_theta, theta)`.
    h0: DMatrix<f64>,
    /// The number of joints `N - 1`.
    joints: usize,
}

/// The Krein-collision test at one stiffness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlutterTest {
    /// `f = eta* sign(eta'')`: negative while the colliding pairs are on the axis, positive once
    /// they have left it (flutter).
    pub value: f64,
    /// `omega*`, where the curve has its extremum: the collision frequency (to follow the
    /// collision as parameters change).
    pub frequency: f64,
}

impl KreinPencil {
    /// The Hamiltonian form of the linearisation `lin` (its own stiffness included).
    pub fn from_linearization(lin: &Linearization) -> Result<Self> {
        let dim = lin.c.nrows();
        let links = (dim - 1) / 2;
        let joints = links - 1;
        let nu = links + 2;
        let singular = || Error::Singular {
            what: "the locked mass matrix M0",
        };
        let m0 = lin.c.view((0, 0), (nu, nu)).clone_owned();
        let m0inv = m0.cholesky().ok_or_else(singular)?.inverse();
        let b = &lin.coupling;
        let p_xe = lin.c[(VX, VX)];
        if p_xe.is_nan() || p_xe <= 0.0 {
            return Err(singular());
        }
        // The full Hessian of E on (mu, theta).
        let size = nu + joints;
        let mut e = DMatrix::zeros(size, size);
        e.view_mut((0, 0), (nu, nu)).copy_from(&m0inv);
        for r in [VX, VY] {
            e[(r, r)] -= 1.0 / p_xe;
        }
        let mb = -(&m0inv * b);
        e.view_mut((0, nu), (nu, joints)).copy_from(&mb);
        e.view_mut((nu, 0), (joints, nu)).copy_from(&mb.transpose());
        let btb = b.transpose() * &m0inv * b;
        for j in 0..joints {
            for l in 0..joints {
                // d^2T/dtheta_j dtheta_l - k_j delta_jl, symmetrised (one second derivative).
                let d = 0.5 * (lin.d[(theta_dot(j), nu + l)] + lin.d[(theta_dot(l), nu + j)]);
                e[(nu + j, nu + l)] = btb[(j, l)] - d;
            }
        }
        // Drop P_x; scale (Pi, P_y) by sqrt(P_xe): order (Pi, P_y, p_theta, theta).
        let keep: Vec<usize> = [OMEGA, VY]
            .into_iter()
            .chain((0..joints).map(theta_dot))
            .chain(nu..size)
            .collect();
        let s = p_xe.sqrt();
        let scale = |i: usize| if i == OMEGA || i == VY { s } else { 1.0 };
        let n = keep.len();
        let h0 = DMatrix::from_fn(n, n, |r, c| {
            let (i, j) = (keep[r], keep[c]);
            scale(i) * e[(i, j)] * scale(j)
        });
        Ok(KreinPencil { h0, joints })
    }

    /// The size `2N` of the Hamiltonian form.
    pub fn dim(&self) -> usize {
        self.h0.nrows()
    }

    /// `H` with the uniform stiffness `k` added to every joint.
    pub fn hessian_uniform(&self, k: f64) -> DMatrix<f64> {
        let mut h = self.h0.clone();
        let start = 2 + self.joints;
        for j in 0..self.joints {
            h[(start + j, start + j)] += k;
        }
        h
    }

    /// The canonical Poisson matrix `J` of the scaled coordinates.
    pub fn poisson(&self) -> DMatrix<f64> {
        let n = self.dim();
        let mut j = DMatrix::zeros(n, n);
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -1.0;
        let (p, t) = (2, 2 + self.joints);
        for i in 0..self.joints {
            j[(p + i, t + i)] = -1.0;
            j[(t + i, p + i)] = 1.0;
        }
        j
    }

    /// `J H` at uniform stiffness `k`: similar to the reduced Jacobian `A'`.
    pub fn hamiltonian_matrix_uniform(&self, k: f64) -> DMatrix<f64> {
        self.poisson() * self.hessian_uniform(k)
    }

    /// The Krein-collision test `f(k)` of the collision near the frequency `omega` at uniform
    /// stiffness `k` (module docs); `None` if the extremum of the curve nearest 0 is not found.
    ///
    /// `Q` is scaled to unit diagonal first (`Q -> D Q D`, `D = |diag H|^(-1/2)`, a congruence:
    /// it keeps where `Q` is singular, the inertia of `Q`, and so the sign and the zeros of `f`),
    /// which balances the eigenvector of a slow mode (otherwise all momentum) and makes `eta*`
    /// accurate to rounding relative to the terms it is the sum of.
    pub fn flutter_test(&self, k: f64, omega: f64) -> Option<FlutterTest> {
        let n = self.dim();
        let mut h = self.hessian_uniform(k);
        let largest = h.diagonal().amax();
        let d: Vec<f64> = (0..n)
            .map(|i| 1.0 / h[(i, i)].abs().max(f64::EPSILON * largest).sqrt())
            .collect();
        let mut j = self.poisson();
        for r in 0..n {
            for c in 0..n {
                h[(r, c)] *= d[r] * d[c];
                j[(r, c)] *= d[r] * d[c];
            }
        }
        // dQ/domega = i J (Hermitian).
        let g = j.map(|x| Complex::new(0.0, x));
        let dot = |x: &DVector<Complex<f64>>, y: &DVector<Complex<f64>>| x.dotc(y);
        let real = |x: f64| Complex::new(x, 0.0);
        // A start vector without the chain's symmetries, so that inverse iteration finds the
        // eigenvalue nearest 0 whatever its eigenvector.
        let mut v = DVector::from_fn(n, |r, _| {
            let x = r as f64 + 1.0;
            Complex::new((0.7 * x).cos() + 1.3, (1.9 * x).sin())
        });
        v /= real(v.norm());
        let mut w = omega;
        for _ in 0..NEWTON_ITERATIONS {
            let q = DMatrix::from_fn(n, n, |r, c| Complex::new(h[(r, c)], w * j[(r, c)]));
            let norm = q.norm();
            let mut lu = q.clone().lu();
            if !lu.is_invertible() {
                // Q exactly singular in floating point (on the collision itself): factorise a
                // shift by its rounding instead; eta and eta' are still Q's Rayleigh quotients.
                let shift = Complex::new(8.0 * f64::EPSILON * norm, 0.0);
                lu = (&q - DMatrix::from_diagonal_element(n, n, shift)).lu();
            }
            let mut eta = f64::NAN;
            for _ in 0..INVERSE_ITERATIONS {
                let x = lu.solve(&v)?;
                let len = x.norm();
                if !(len.is_finite() && len > 0.0) {
                    return None;
                }
                v = x / real(len);
                let qv = &q * &v;
                eta = dot(&v, &qv).re;
                if (qv - &v * real(eta)).norm() <= 4.0 * f64::EPSILON * norm {
                    break;
                }
            }
            let gv = &g * &v;
            let slope = dot(&v, &gv).re;
            // r = (G - eta') v is orthogonal to v; kept so in rounding, and so is Q^+ r.
            let mut r = gv - &v * real(slope);
            let along = dot(&v, &r);
            r -= &v * along;
            let mut x = lu.solve(&r)?;
            let along = dot(&v, &x);
            x -= &v * along;
            let curvature = -2.0 * dot(&r, &x).re;
            if !(curvature.is_finite() && curvature != 0.0 && eta.is_finite()) {
                return None;
            }
            let step = -slope / curvature;
            if 0.5 * curvature.abs() * step * step <= FREQUENCY_TOLERANCE * f64::EPSILON * norm {
                return Some(FlutterTest {
                    value: eta * curvature.signum(),
                    frequency: w,
                });
            }
            // A step of more than half the frequency has left the collision.
            if step.is_nan() || step.abs() > 0.5 * w.abs() {
                return None;
            }
            w += step;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Dynamics;
    use crate::params::Model;
    use crate::stability;

    fn sorted(mut ev: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        ev.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
        ev
    }

    #[test]
    fn hamiltonian_form_has_the_spectrum_of_a_reduced() {
        for (links, b, k) in [(2, 0.2, 0.4), (3, 0.2, 0.8), (5, 0.5, 2.0), (8, 0.3, 5.0)] {
            let model = Model::uniform(links, b, k).unwrap();
            let lin = Linearization::at_equilibrium(&Dynamics::with_default_reference(&model));
            let pencil = KreinPencil::from_linearization(&lin).unwrap();
            let a = stability::reduce(&lin.jacobian().unwrap());
            let x = sorted(stability::eigenvalues(&a).unwrap());
            let y =
                sorted(stability::eigenvalues(&pencil.hamiltonian_matrix_uniform(0.0)).unwrap());
            let scale = x.iter().map(|z| z.norm()).fold(0.0, f64::max);
            for (p, q) in x.iter().zip(&y) {
                assert!((p - q).norm() < 1e-9 * scale, "N={links}: {p} vs {q}");
            }
        }
    }

    /// Bisection of a sign change of `f` on `[lo, hi]` to 1e-15 relative.
    fn sign_change(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
        let f_lo = f(lo);
        assert!(f_lo * f(hi) < 0.0, "no sign change on [{lo}, {hi}]");
        while hi - lo > 1e-15 * hi {
            let mid = 0.5 * (lo + hi);
            if f(mid) * f_lo > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn krein_test_vanishes_where_the_pair_discriminant_does() {
        // Short chains, where Re d^2 of the colliding pair of A' (eigenvalues of C^-1 D, not
        // of J H) is accurate to ~1e-13: both zeros agree, and the test is positive on the
        // flutter side, negative on the stable side. Brackets about the lower (flutter) ends
        // at b = 0.2 (RELIABILITY.md).
        for (links, end) in [
            (2, 0.2570285029561),
            (3, 0.6113942531565),
            (8, 4.151412144872),
        ] {
            let line = crate::boundary::KLine::new(links, 0.2).unwrap();
            let below = line.spectrum(end * (1.0 - 1e-5)).unwrap();
            assert_eq!(below.verdict, stability::Verdict::Flutter, "N={links}");
            let omega = below
                .eigenvalues
                .iter()
                .filter(|z| z.im > 0.0)
                .max_by(|x, y| x.re.total_cmp(&y.re))
                .unwrap()
                .im;
            let krein = |k: f64| line.pencil().flutter_test(k, omega).unwrap().value;
            let pair = |k: f64| {
                let mut ev = stability::eigenvalues(&line.reduced_jacobian(k)).unwrap();
                let centre = Complex::new(0.0, omega);
                ev.sort_by(|x, y| (x - centre).norm().total_cmp(&(y - centre).norm()));
                let half = (ev[0] - ev[1]) * 0.5;
                (half * half).re
            };
            let (lo, hi) = (end * (1.0 - 1e-6), end * (1.0 + 1e-6));
            assert!(krein(lo) > 0.0 && krein(hi) < 0.0, "N={links}");
            let (a, b) = (sign_change(krein, lo, hi), sign_change(pair, lo, hi));
            assert!(
                (a - b).abs() < 1e-11 * b,
                "N={links}: Krein {a} vs pair {b}"
            );
        }
    }
}
