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
//! neglected against the others), each step one complex factorisation and inverse iteration
//! for the eigenvalue nearest 0.
//!
//! # Solves with `Q`
//! `J` is canonical, so `J^2 = -I` and `J Q(omega) = J H - i omega I`. In the full coordinates
//! `dz = T dx`, `T = [[M0, B], [0, I]]`, turns `A = C^-1 D` into `T A T^-1 = J H` (the
//! linearisation of a Lie-Poisson system at a critical point of its energy-Casimir function).
//! The straight chain is symmetric about its axis, so `v_x` is coupled to nothing at the
//! equilibrium: `M0`'s `v_x` row and column are zero off the diagonal and so is `B`'s `P_x` row,
//! `T` is block diagonal between `v_x` and the rest, and with `T' = [[M0', B'], [0, I]]` (those
//! removed) and `S = diag(sqrt(P_xe), sqrt(P_xe), 1, ..)` the scaling above,
//!
//! ```text
//! J H = R A' R^-1,   R = S^-1 T',   R^-1 = T'^-1 S,   T'^-1 = [[M0'^-1, -M0'^-1 B'], [0, I]],
//! Q(omega)^-1 y = R (A' - i omega I)^-1 R^-1 J y
//! ```
//!
//! (`tests::hamiltonian_form_is_the_reduced_jacobian_in_momenta` checks the similarity to
//! rounding). `A' - i omega I` is solved through its quadratic pencil
//! ([`crate::pencil::QuadraticPencil`]: one complex factorisation of size N + 1 where `Q` is
//! 2N, about 8 times fewer flops for long chains), `R` and `R^-1` cost `O(N^2)` with the
//! Cholesky factor of `M0'`. The Rayleigh quotients `eta`, `eta'` and the residuals are those of
//! `Q` itself, so the solve only has to be accurate enough for inverse iteration to converge.

use crate::error::{Error, Result};
use crate::kinematics::{OMEGA, VX, VY, theta_dot};
use crate::linearize::{Linearization, StiffnessFamily};
use crate::pencil::{QuadraticPencil, ShiftedFactor};
use crate::stability;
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

/// Margin of [`KreinPencil::energy_definite`], relative to the unit diagonal of the scaled
/// Hessian `D H D`: the Cholesky factorisation that certifies `H > 0` is run on
/// `D H D - (c + ENERGY_MARGIN) I`, `c` the rounding bound of the factorisation itself. It
/// covers the rounding of `H` (formed from `M0^-1`, `B` and `D`, and then scaled) and keeps the
/// certified cells away from the edge of definiteness, where the slowest mode's frequency
/// tends to 0 (near `b = 1`, say). At N = 64 the smallest eigenvalue of `D H D` is ~2e-9 of
/// its largest at `b = 1.01` and ~1e-7 at `b = 1.5`.
pub const ENERGY_MARGIN: f64 = 1e-10;

/// The Hamiltonian form `(H, J)` of the linearisation of one body geometry (see the module
/// docs), with `H` affine in a uniform stiffness added to the linearisation's own.
#[derive(Debug, Clone)]
pub struct KreinPencil {
    /// `H` in the scaled coordinates `(Pi, P_y, p_theta, theta)`.
    h0: DMatrix<f64>,
    /// The number of joints `N - 1`.
    joints: usize,
    /// `A(k)` of the same linearisation, for the solves with `Q` through the quadratic pencil
    /// of `A'` (module docs, "Solves with `Q`").
    family: StiffnessFamily,
    /// `M0'`: `M0` without the `v_x` row and column, and its Cholesky factor.
    mass: DMatrix<f64>,
    mass_factor: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    /// `B'`: `B` without its `P_x` row.
    coupling: DMatrix<f64>,
    /// `sqrt(P_xe)`, the scale of `(Pi, P_y)`.
    momentum_scale: f64,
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
        let chol = m0.clone().cholesky().ok_or_else(singular)?;
        let m0inv = chol.inverse();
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
        // The similarity R of "Solves with `Q`": M0 and B without v_x and P_x.
        let rows: Vec<usize> = (0..nu).filter(|&i| i != VX).collect();
        let mass = DMatrix::from_fn(nu - 1, nu - 1, |r, c| m0[(rows[r], rows[c])]);
        let mass_factor = mass.clone().cholesky().ok_or_else(singular)?;
        let coupling = DMatrix::from_fn(nu - 1, joints, |r, j| b[(rows[r], j)]);
        Ok(KreinPencil {
            h0,
            joints,
            family: StiffnessFamily::from_factor(lin, &chol, &m0inv)?,
            mass,
            mass_factor,
            coupling,
            momentum_scale: s,
        })
    }

    /// The `k`-affine family `A(k)` of the linearisation this form was built from (the same
    /// stiffness: `A(k)` and [`KreinPencil::hessian_uniform`]`(k)` describe one system).
    pub fn family(&self) -> &StiffnessFamily {
        &self.family
    }

    /// `R x = S^-1 T' x` (module docs): from the reduced velocity coordinates `(Omega, v_y,
    /// theta_dot, theta)` of `A'` to the scaled momenta `(Pi, P_y, p_theta, theta)` of `J H`.
    fn to_momenta(&self, x: &DVector<Complex<f64>>) -> DVector<Complex<f64>> {
        let nu = self.mass.nrows();
        let (u, theta) = (x.rows(0, nu), x.rows(nu, self.joints));
        let mut z = x.clone();
        let mut top = real_times(&self.mass, &u.clone_owned());
        top += real_times(&self.coupling, &theta.clone_owned());
        for i in 0..2 {
            top[i] /= self.momentum_scale;
        }
        z.rows_mut(0, nu).copy_from(&top);
        z
    }

    /// `R^-1 z = T'^-1 S z`: `u = M0'^-1 (mu - B' theta)`, `theta` unchanged.
    fn to_velocities(&self, z: &DVector<Complex<f64>>) -> DVector<Complex<f64>> {
        let nu = self.mass.nrows();
        let mut mu = z.rows(0, nu).clone_owned();
        for i in 0..2 {
            mu[i] *= self.momentum_scale;
        }
        mu -= real_times(&self.coupling, &z.rows(nu, self.joints).clone_owned());
        // The real factor applied to the real and imaginary parts at once.
        let parts = DMatrix::from_fn(nu, 2, |r, c| if c == 0 { mu[r].re } else { mu[r].im });
        let u = self.mass_factor.solve(&parts);
        let mut x = z.clone();
        for r in 0..nu {
            x[r] = Complex::new(u[(r, 0)], u[(r, 1)]);
        }
        x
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

    /// Whether `H(k)` ([`KreinPencil::hessian_uniform`]) is certified positive definite: then
    /// `E` has a strict minimum at the equilibrium (the energy-Casimir method), the
    /// eigenvalues of `J H` (those of `A'(k)`) are all on the imaginary axis and semisimple
    /// (`J H` is similar to the skew-symmetric `H^(1/2) J H^(1/2)`), and the linearisation is
    /// stable; and so it is for every larger uniform stiffness, since `H(k') = H(k) + (k' - k)
    /// P` with `P` the (positive semidefinite) projection on the `theta` block.
    ///
    /// The test: `H` is scaled to unit diagonal (`D H D`, `D = diag(H)^(-1/2)`, a congruence,
    /// so that its inertia is kept; a non-positive diagonal entry is a failure), and the
    /// Cholesky factorisation of `D H D - c I` must run to completion with positive pivots,
    /// `c = gamma_(n+1) / (1 - gamma_(n+1)) tr(D H D) + `[`ENERGY_MARGIN`] (`gamma_m = m u /
    /// (1 - m u)`, `u` the unit roundoff): by Rump's theorem ("Verification of positive
    /// definiteness", BIT 46, 2006) the success of the floating-point factorisation of `A - c
    /// I` with `c` at least that trace term proves `A` positive definite. `O(n^3 / 3)` flops
    /// (about a thirtieth of a dense eigen-solve of `A'`), less when it fails early.
    pub fn energy_definite(&self, k: f64) -> bool {
        certified_definite(self.hessian_uniform(k))
    }

    /// Whether `H(k)` is certified to have at most one negative eigenvalue: `H` without its
    /// `P_y` row and column passes the test of [`KreinPencil::energy_definite`], and by Cauchy's
    /// interlacing theorem a symmetric matrix has at most one more negative eigenvalue than a
    /// principal submatrix of order one less. (The momentum block of `H` is `M0'^-1` less a
    /// multiple of `e_Py e_Py^T`, and `M0'^-1` without `P_y` is positive definite, so for `k`
    /// large enough the test passes whenever `H` has one negative eigenvalue; like the energy
    /// test it then passes at every larger `k`.) With the Hamiltonian-Krein index theorem
    /// this bounds the unstable eigenvalues of `A'(k)` ([`crate::map::ColumnSweep`]).
    pub fn negative_index_at_most_one(&self, k: f64) -> bool {
        let h = self.hessian_uniform(k);
        certified_definite(h.remove_row(1).remove_column(1))
    }

    /// The Krein slope of an eigenvector `x` of `A'` (reduced velocity coordinates):
    /// `eta' = z^H i J z / |z|^2`, `z = R x` its image in the Hamiltonian form (module docs),
    /// a number in `[-1, 1]` (`i J` is Hermitian with eigenvalues `+-1`), `O(N^2)`.
    ///
    /// For an eigenvalue `i omega` on the axis (`omega > 0`) `J H z = i omega z` gives `z^H H z
    /// = -omega z^H i J z`: `eta' > 0` is a negative Krein signature (the slope of the
    /// eigenvalue curve of `Q(omega) = H + i omega J` through 0 of the module docs). An
    /// eigenvector of an eigenvalue `lambda` off the axis is `H`-isotropic (`lambda z^H J^-1 z =
    /// z^H H z` is real while `z^H J^-1 z` is imaginary), so `eta' = 0` there: a clearly positive
    /// `eta'` marks an eigenvalue on the axis of negative signature.
    pub fn krein_slope(&self, x: &DVector<Complex<f64>>) -> f64 {
        let z = self.to_momenta(x);
        // z^H i J z over the pairs (r, c) with J_rc = 1 = -J_cr: i (conj(z_r) z_c - conj(z_c)
        // z_r) = -2 Im(conj(z_r) z_c).
        let pair = |r: usize, c: usize| -2.0 * (z[r].conj() * z[c]).im;
        let (p, t) = (2, 2 + self.joints);
        let mut s = pair(0, 1);
        for i in 0..self.joints {
            s += pair(t + i, p + i);
        }
        s / z.norm_squared()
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

    /// `J x` without forming `J` (its structure: `(Pi, P_y)` a canonical pair, each `p_theta_j`
    /// conjugate to `theta_j`).
    fn apply_poisson(&self, x: &DVector<Complex<f64>>) -> DVector<Complex<f64>> {
        let (p, t) = (2, 2 + self.joints);
        let mut y = x.clone();
        y[0] = x[1];
        y[1] = -x[0];
        for i in 0..self.joints {
            y[p + i] = -x[t + i];
            y[t + i] = x[p + i];
        }
        y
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
        // Q~ = D Q D is solved through the quadratic pencil of A'(k) (module docs, "Solves
        // with `Q`"): one factorisation of size N + 1 a Newton step instead of one of size 2N.
        let pencil =
            QuadraticPencil::of_reduced(&stability::reduce(&self.family.jacobian_uniform(k)))
                .ok()?;
        let mut w = omega;
        for _ in 0..NEWTON_ITERATIONS {
            let q = DMatrix::from_fn(n, n, |r, c| Complex::new(h[(r, c)], w * j[(r, c)]));
            let norm = q.norm();
            let mut factor = pencil.factor(Complex::new(0.0, w));
            if !factor.is_invertible() {
                // A' - i omega I exactly singular in floating point (on the collision itself):
                // factorise at a frequency moved by its rounding instead; eta and eta' are
                // still Q's Rayleigh quotients.
                let moved = w + 8.0 * f64::EPSILON * w.abs().max(f64::MIN_POSITIVE);
                factor = pencil.factor(Complex::new(0.0, moved));
            }
            // Q~ x = y  <=>  x = D^-1 R (A' - i omega I)^-1 R^-1 J D^-1 y.
            let lu = QSolve {
                form: self,
                factor,
                d: &d,
                q: &q,
            };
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

/// Solves with the scaled `Q~ = D Q(omega) D` of [`KreinPencil::flutter_test`] through the
/// quadratic pencil of `A'` (module docs, "Solves with `Q`").
///
/// The route through `R` has a larger backward error for `Q~` than an LU factorisation of
/// `Q~` itself (`R` carries the condition of `M0'`, and the pencil's joint columns `|omega|^2`):
/// up to ~1e-11 relative at N = 64 where the LU's is ~1e-17. Inverse iteration with such a
/// solve stalls at an eigenvector of the perturbed matrix, `~1e-11 |Q~| / gap` from `Q~`'s, which
/// would leave `eta'` (first order in the eigenvector) too noisy for the Newton steps on it. So
/// every solve is refined once against `Q~` itself (`x += solve(y - Q~ x)`): the error components
/// off the eigenvector nearest 0 contract by that same factor per refinement, while the one
/// along it, however much it grows, only rescales the iterate.
struct QSolve<'a> {
    form: &'a KreinPencil,
    factor: ShiftedFactor<'a, Complex<f64>>,
    /// The diagonal of `D`.
    d: &'a [f64],
    /// `Q~` itself, for the refinement.
    q: &'a DMatrix<Complex<f64>>,
}

impl QSolve<'_> {
    /// `x = Q~^-1 y`, refined once; `None` if the factor is singular.
    fn solve(&self, y: &DVector<Complex<f64>>) -> Option<DVector<Complex<f64>>> {
        let x = self.solve_once(y)?;
        let residual = y - self.q * &x;
        Some(x + self.solve_once(&residual)?)
    }

    /// `x = D^-1 R (A' - i omega I)^-1 R^-1 J D^-1 y`, or `None` if the factor is singular.
    fn solve_once(&self, y: &DVector<Complex<f64>>) -> Option<DVector<Complex<f64>>> {
        let n = y.len();
        let scaled = DVector::from_fn(n, |i, _| y[i] / self.d[i]);
        let rhs = self.form.to_velocities(&self.form.apply_poisson(&scaled));
        let x = self.form.to_momenta(&self.factor.solve(&rhs)?);
        Some(DVector::from_fn(n, |i, _| x[i] / self.d[i]))
    }
}

/// `a x` for a real `a` and a complex `x` (no complex copy of `a`).
fn real_times(a: &DMatrix<f64>, x: &DVector<Complex<f64>>) -> DVector<Complex<f64>> {
    let mut y = DVector::from_element(a.nrows(), Complex::new(0.0, 0.0));
    for (c, &xc) in x.iter().enumerate() {
        for r in 0..a.nrows() {
            y[r] += xc * a[(r, c)];
        }
    }
    y
}

/// Whether the plain (right-looking, column by column) Cholesky factorisation of `a - shift I`
/// (formed first, in floating point) runs to completion with positive, finite pivots; `a`
/// (symmetric, only its lower triangle read) is overwritten by the factor.
/// The certificate of [`KreinPencil::energy_definite`] on the symmetric `h`: scaled to unit
/// diagonal, the Cholesky factorisation of `h` less Rump's bound and [`ENERGY_MARGIN`] completes.
fn certified_definite(mut h: DMatrix<f64>) -> bool {
    let n = h.nrows();
    let mut d = Vec::with_capacity(n);
    for i in 0..n {
        let x = h[(i, i)];
        if !(x.is_finite() && x > 0.0) {
            return false;
        }
        d.push(1.0 / x.sqrt());
    }
    for c in 0..n {
        for r in 0..n {
            h[(r, c)] *= d[r] * d[c];
        }
    }
    let u = 0.5 * f64::EPSILON;
    let gamma = (n + 1) as f64 * u / (1.0 - (n + 1) as f64 * u);
    let shift = gamma / (1.0 - gamma) * h.trace() + ENERGY_MARGIN;
    cholesky_succeeds(&mut h, shift)
}

fn cholesky_succeeds(a: &mut DMatrix<f64>, shift: f64) -> bool {
    let n = a.nrows();
    for i in 0..n {
        a[(i, i)] -= shift;
    }
    for j in 0..n {
        let pivot = a[(j, j)];
        if !(pivot.is_finite() && pivot > 0.0) {
            return false;
        }
        let l = pivot.sqrt();
        a[(j, j)] = l;
        for r in j + 1..n {
            a[(r, j)] /= l;
        }
        for c in j + 1..n {
            let lc = a[(c, j)];
            if lc == 0.0 {
                continue;
            }
            for r in c..n {
                a[(r, c)] -= a[(r, j)] * lc;
            }
        }
    }
    true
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
    fn energy_definite_is_the_inertia_of_the_scaled_hessian() {
        // Beyond b = 1 the energy-Casimir Hessian is definite (every k), below it has one or
        // two negative eigenvalues; the certificate must say so wherever the smallest
        // eigenvalue of D H D is clearly on one side, and a certified k must be stable for the
        // dense test there and at every larger k.
        let mut certified = 0;
        for links in [2, 3, 4, 8, 16] {
            let top = 4.0 * crate::limit::k_ref(links);
            for b in [0.2, 0.6, 0.95, 1.02, 1.2, 1.5] {
                let line = crate::boundary::KLine::new(links, b).unwrap();
                let form = line.pencil();
                for i in 0..12 {
                    let k = top * i as f64 / 11.0;
                    let mut h = form.hessian_uniform(k);
                    let n = h.nrows();
                    let d: Vec<f64> = (0..n).map(|i| 1.0 / h[(i, i)].abs().sqrt()).collect();
                    for r in 0..n {
                        for c in 0..n {
                            h[(r, c)] *= d[r] * d[c];
                        }
                    }
                    let e = nalgebra::SymmetricEigen::new(h).eigenvalues;
                    let definite = form.energy_definite(k);
                    let at = format!("N={links} b={b} k={k}: eigenvalues of D H D {e:?}");
                    if e.min() > 1e-8 * e.max() {
                        assert!(definite, "{at}");
                    }
                    if e.min() < 0.0 {
                        assert!(!definite, "{at}");
                    }
                    assert_eq!(definite, b > 1.0, "{at}");
                    if definite {
                        certified += 1;
                        for kk in [k, 1.3 * k, 3.0 * k] {
                            assert!(line.judge(kk).unwrap().0.is_stable(), "{at}, k' = {kk}");
                        }
                    }
                }
            }
        }
        assert!(certified > 100, "{certified}");
    }

    #[test]
    fn hamiltonian_form_has_the_spectrum_of_a_reduced() {
        for (links, b, k) in [(2, 0.2, 0.4), (3, 0.2, 0.8), (5, 0.5, 2.0), (8, 0.3, 5.0)] {
            let model = Model::uniform(links, b, k).unwrap();
            let lin =
                Linearization::at_equilibrium(&Dynamics::with_default_reference(&model).unwrap());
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

    #[test]
    fn hamiltonian_form_is_the_reduced_jacobian_in_momenta() {
        // J H R = R A' to rounding (the similarity of "Solves with Q"), and the decoupling of
        // v_x it rests on; N = 1..64, several b and k, reference links at the ends and in the
        // middle, and the coupled added mass. Then solves with Q(omega) through the pencil
        // agree with the dense LU of Q at random frequencies.
        let coupled = crate::params::Fluid {
            hydro: crate::params::Hydro::Coupled,
            gap: crate::params::coupled_min_gap(0.3).unwrap() + 0.05,
        };
        let mut cases = Vec::new();
        for links in (1..=9usize).chain([16, 33, 64]) {
            for (i, &b) in [0.2, 0.6, 1.4].iter().enumerate() {
                let r = [0, (links - 1) / 2, links - 1][(links + i) % 3];
                cases.push((links, b, r, crate::params::Fluid::default()));
            }
        }
        cases.push((5, 0.3, 2, coupled));
        cases.push((6, 0.3, 0, coupled));
        let mut worst_solve: f64 = 0.0;
        let mut worst_backward: f64 = 0.0;
        let mut worst_once: f64 = 0.0;
        for (links, b, r, fluid) in cases {
            let k = 0.4 * (links * links) as f64;
            let model = Model::uniform(links, b, k)
                .unwrap()
                .with_fluid(fluid)
                .unwrap();
            let lin = Linearization::at_equilibrium(&Dynamics::new(&model, r).unwrap());
            let nu = links + 2;
            let m0 = lin.c.view((0, 0), (nu, nu)).clone_owned();
            for c in (0..nu).filter(|&c| c != VX) {
                assert!(
                    m0[(VX, c)].abs() <= 1e-14 * m0.amax(),
                    "N={links} r={r}: M0[vx, {c}]"
                );
            }
            for j in 0..links - 1 {
                assert!(
                    lin.coupling[(VX, j)].abs() <= 1e-14 * lin.coupling.amax(),
                    "N={links} r={r}: B[Px, {j}]"
                );
            }
            let form = KreinPencil::from_linearization(&lin).unwrap();
            let n = form.dim();
            let a = stability::reduce(&form.family().jacobian_uniform(0.0));
            let jh = form.hamiltonian_matrix_uniform(0.0);
            let to_complex = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
            let rm = DMatrix::from_fn(n, n, |row, col| {
                let mut e = DVector::from_element(n, Complex::new(0.0, 0.0));
                e[col] = Complex::new(1.0, 0.0);
                form.to_momenta(&e)[row]
            });
            let gap = (&to_complex(&jh) * &rm - &rm * to_complex(&a)).norm();
            let scale = jh.norm() * rm.norm() + rm.norm() * a.norm();
            assert!(
                gap <= 1e-13 * scale,
                "N={links} b={b} r={r}: |J H R - R A'| {gap:e} of {scale:e}"
            );
            let spread = stability::eigenvalues(&a)
                .unwrap()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            let pencil = QuadraticPencil::of_reduced(&a).unwrap();
            let ones = vec![1.0; n];
            for t in [0.137, 0.61, 0.93] {
                let w = spread * t;
                let q = DMatrix::from_fn(n, n, |row, col| {
                    Complex::new(form.h0[(row, col)], w * form.poisson()[(row, col)])
                });
                let y = DVector::from_fn(n, |i, _| Complex::new((1.3 * i as f64).sin(), 0.5));
                let want = q.clone().lu().solve(&y).unwrap();
                let solver = QSolve {
                    form: &form,
                    factor: pencil.factor(Complex::new(0.0, w)),
                    d: &ones,
                    q: &q,
                };
                let once = solver.solve_once(&y).unwrap();
                let once_residual = (&q * &once - &y).norm() / (q.norm() * once.norm());
                let got = solver.solve(&y).unwrap();
                let err = (&got - &want).norm() / want.norm();
                worst_solve = worst_solve.max(err);
                // One refinement against Q brings the backward error of the pencil's route
                // (up to ~1e-11 at N = 64 unrefined, see `QSolve`) to that of Q's own LU.
                let residual = (&q * &got - &y).norm() / (q.norm() * got.norm());
                assert!(
                    residual <= 1e-15 && once_residual <= 1e-10,
                    "N={links} b={b} r={r} omega={w}: backward error {residual:e} \
                     ({once_residual:e} unrefined)"
                );
                assert!(err <= 1e-12, "N={links} b={b} r={r} omega={w}: {err:e}");
                worst_backward = worst_backward.max(residual);
                worst_once = worst_once.max(once_residual);
            }
        }
        eprintln!(
            "worst relative solve error {worst_solve:e}, backward error {worst_backward:e} \
             ({worst_once:e} unrefined)"
        );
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
