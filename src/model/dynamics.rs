//! Equations of motion of the N-link body in ideal fluid with decoupled added mass.
//!
//! # Derivation (see `docs/model.md` for the full write-up)
//! The kinetic energy of bodies plus fluid is (paper Eqn. (6))
//! `T = 1/2 sum_i (J Omega_i^2 + m1 u_i^2 + m2 w_i^2)` with `V_i = (Omega_i, u_i, w_i) = G_i(theta) u`
//! the body velocity of link `i` ([`crate::kinematics`]). Hence `T = 1/2 u^T M(theta) u` with the
//! *locked mass matrix* `M(theta) = sum_i G_i^T diag(J, m1, m2) G_i`, of size N + 2. The
//! potential energy of the springs is `V = 1/2 sum_j k_j theta_j^2`. The reduced Lagrangian
//! `l(xi, theta, theta_dot) = T - V` is invariant under SE(2), so with the momenta
//! `mu = M u = (Pi, P_x, P_y, p_theta)`:
//!
//! * Euler-Poincare (Kirchhoff) for the rigid motion, in the reference link's frame:
//!   `Pi_dot = P_x v_y - P_y v_x`, `P_x_dot = Omega P_y`, `P_y_dot = -Omega P_x`
//!   (the paper's Eqns. (9) and (16), written once for any N and any reference link);
//! * Lagrange for the shape: `d/dt p_theta_j = dT/dtheta_j - k_j theta_j`.
//!
//! Writing `d/dt (M u) = M u_dot + M_dot u` gives the explicit first-order system
//! `M(theta) u_dot = F(u, theta) - M_dot u`, `theta_dot = u[3..]`: 2N + 1 equations
//! (5 for N = 2, 7 for N = 3). `M_dot u` and `dT/dtheta_j` are computed exactly with forward
//! dual numbers. Conserved: the energy `T + V` and `|P|`, the Casimir of SE(2)*.
//!
//! State layout: `x = (u, theta) = (Omega, v_x, v_y, theta_dot_1.., theta_1..)`.

use crate::error::{Error, Result};
use crate::hydro::{AddedMassInterpolant, CoupledAddedMass, Parts};
use crate::kinematics::{Chain, Headings, OMEGA, VX, VY};
use crate::params::{Hydro, Inertia, Model};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;
use std::sync::Arc;

/// The equations of motion of one [`Model`] with a chosen reference link.
#[derive(Debug, Clone)]
pub struct Dynamics {
    chain: Chain,
    inertia: Inertia,
    k: Vec<f64>,
    /// The coupled fluid added mass (`hydro = coupled`); then `inertia` is the bodies' own.
    fluid: Option<Arc<CoupledAddedMass>>,
    /// Its interpolant over a box of joint angles, when built for a simulation.
    interpolant: Option<Arc<AddedMassInterpolant>>,
    b: f64,
}

impl Dynamics {
    /// Equations of motion for `model`, with link `reference` carrying the rigid motion.
    pub fn new(model: &Model, reference: usize) -> Result<Self> {
        let chain = Chain::new(model.links(), reference)?.with_gap(model.gap());
        let (inertia, fluid) = match model.hydro() {
            Hydro::Decoupled => (model.inertia(), None),
            Hydro::Coupled => (
                Inertia::of_body(model.b()),
                Some(Arc::new(CoupledAddedMass::new(
                    model.links(),
                    model.b(),
                    model.gap(),
                )?)),
            ),
        };
        Ok(Dynamics {
            chain,
            inertia,
            k: model.stiffness().to_vec(),
            fluid,
            interpolant: None,
            b: model.b(),
        })
    }

    /// The same equations with the coupled added mass taken from its Chebyshev interpolant
    /// ([`AddedMassInterpolant`], built here) wherever the joint angles lie in the
    /// interpolated box, and from direct solves outside it. Unchanged for the decoupled model
    /// and for more than [`crate::hydro::INTERPOLANT_MAX_LINKS`] links.
    pub fn with_interpolated_added_mass(mut self) -> Result<Self> {
        if let Some(f) = &self.fluid
            && self.links() >= 2
            && self.links() <= crate::hydro::INTERPOLANT_MAX_LINKS
        {
            let (half_width, nodes) = crate::hydro::interpolant_box(f);
            self.interpolant = Some(Arc::new(AddedMassInterpolant::new(f, half_width, nodes)?));
        }
        Ok(self)
    }

    /// The interpolant in use, if any.
    pub fn added_mass_interpolant(&self) -> Option<&AddedMassInterpolant> {
        self.interpolant.as_deref()
    }

    /// The coupled fluid added mass for headings `h`: interpolated inside the box, solved
    /// outside it. The joint angles are recovered from the headings,
    /// `theta_j = atan2(sin(phi_{j+1} - phi_j), cos(phi_{j+1} - phi_j))`.
    fn coupled_mass<T: Parts>(&self, fluid: &CoupledAddedMass, h: &Headings<T>) -> Result<Vec<T>> {
        if let Some(interp) = &self.interpolant {
            let theta: Vec<T> = (0..self.links() - 1)
                .map(|j| {
                    let s = h.sin[j + 1] * h.cos[j] - h.cos[j + 1] * h.sin[j];
                    let c = h.cos[j + 1] * h.cos[j] + h.sin[j + 1] * h.sin[j];
                    s.atan2(c)
                })
                .collect();
            let re: Vec<f64> = theta.iter().map(|t| t.re()).collect();
            if interp.contains(&re) {
                return Ok(interp.eval(&theta));
            }
        }
        fluid.added_mass(&self.chain, h)
    }

    /// The coupled added-mass solver, if the model is coupled.
    pub fn coupled_added_mass(&self) -> Option<&CoupledAddedMass> {
        self.fluid.as_deref()
    }

    /// The 3N x 3N fluid added mass at joint angles `theta`, body by body
    /// `(Omega, v_x, v_y)` in each body's frame at its centre (paper units): block diagonal
    /// for the decoupled model, the boundary-integral solution for the coupled one.
    pub fn fluid_added_mass(&self, theta: &[f64]) -> Result<DMatrix<f64>> {
        let n = self.links();
        match &self.fluid {
            None => Ok(crate::hydro::decoupled_added_mass(n, self.b)),
            Some(f) => {
                let m = f.added_mass(&self.chain, &self.chain.headings(theta))?;
                Ok(DMatrix::from_row_slice(3 * n, 3 * n, &m))
            }
        }
    }

    /// Equations of motion with the paper's reference link (`ceil(N/2)`, 1-based). Fails as
    /// [`Dynamics::new`] does: a coupled added mass beyond its cost guard
    /// ([`crate::hydro::check_cost`]) is an input error, never a panic.
    pub fn with_default_reference(model: &Model) -> Result<Self> {
        Dynamics::new(model, model.default_reference())
    }

    /// The chain's topology.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Link inertia.
    pub fn inertia(&self) -> Inertia {
        self.inertia
    }

    /// Joint stiffnesses.
    pub fn stiffness(&self) -> &[f64] {
        &self.k
    }

    /// Number of links.
    pub fn links(&self) -> usize {
        self.chain.links()
    }

    /// Length of the reduced velocity `u` ([`Chain::velocity_dim`]).
    pub fn velocity_dim(&self) -> usize {
        self.chain.velocity_dim()
    }

    /// Length of the state `x = (u, theta)` ([`Chain::state_dim`]).
    pub fn state_dim(&self) -> usize {
        self.chain.state_dim()
    }

    /// Kinetic energy `T(theta, u)` of bodies plus fluid, for any scalar type.
    ///
    /// For the coupled model a configuration the added mass cannot be computed for (two links
    /// overlapping) gives NaN; [`Dynamics::rhs`] reports it as an error.
    pub fn kinetic_energy_generic<T: Parts>(&self, theta: &[T], u: &[T]) -> T {
        let mut v = vec![[T::zero(); 3]; self.links()];
        self.kinetic_energy_with(&self.chain.headings(theta), u, &mut v)
            .unwrap_or_else(|_| T::from(f64::NAN))
    }

    /// [`Dynamics::kinetic_energy_generic`] for precomputed headings `h` (from
    /// [`Chain::headings`]), using `scratch` (length N) for the link velocities: many
    /// evaluations at the same shape (derivatives in `u` only) share one set of sines and
    /// cosines and no allocation. NaN where the coupled added mass cannot be computed.
    pub fn kinetic_energy_at<T: Parts>(
        &self,
        h: &Headings<T>,
        u: &[T],
        scratch: &mut [[T; 3]],
    ) -> T {
        self.kinetic_energy_with(h, u, scratch)
            .unwrap_or_else(|_| T::from(f64::NAN))
    }

    /// The momenta `p = M(theta) u = dT/du` for precomputed headings `h`, in one forward and
    /// one reverse pass over the chain ([`Chain::link_velocities_transpose`]), using `scratch`
    /// (length N) for the link velocities; for the coupled model the fluid's `M_f V` is added
    /// to the bodies' `diag(J, m1, m2) V_i`. NaN where the coupled added mass cannot be
    /// computed.
    pub fn momenta_at<T: Parts>(&self, h: &Headings<T>, u: &[T], scratch: &mut [[T; 3]]) -> Vec<T> {
        let Inertia { m1, m2, j } = self.inertia;
        self.chain.link_velocities_into(h, u, scratch);
        let mut dt: Vec<[T; 3]> = scratch
            .iter()
            .map(|v| [v[0] * j, v[1] * m1, v[2] * m2])
            .collect();
        if let Some(fluid) = &self.fluid {
            let Ok(mf) = self.coupled_mass(fluid, h) else {
                return vec![T::from(f64::NAN); u.len()];
            };
            let dim = 3 * self.links();
            for r in 0..dim {
                let mut s = T::zero();
                for c in 0..dim {
                    s += mf[r * dim + c] * scratch[c / 3][c % 3];
                }
                dt[r / 3][r % 3] += s;
            }
        }
        let mut p = vec![T::zero(); u.len()];
        self.chain.link_velocities_transpose(h, &dt, &mut p);
        p
    }

    /// Kinetic energy for precomputed headings, using `scratch` (length N) for the velocities:
    /// the bodies' `1/2 sum_i V_i^T diag(J, m1, m2) V_i` plus, for the coupled model, the
    /// fluid's `1/2 V^T M_f V`.
    fn kinetic_energy_with<T: Parts>(
        &self,
        h: &Headings<T>,
        u: &[T],
        scratch: &mut [[T; 3]],
    ) -> Result<T> {
        let Inertia { m1, m2, j } = self.inertia;
        self.chain.link_velocities_into(h, u, scratch);
        let body = scratch
            .iter()
            .map(|v| (v[0] * v[0] * j + v[1] * v[1] * m1 + v[2] * v[2] * m2) * 0.5)
            .fold(T::zero(), |acc, t| acc + t);
        let Some(fluid) = &self.fluid else {
            return Ok(body);
        };
        let mf = self.coupled_mass(fluid, h)?;
        let dim = 3 * self.links();
        let mut t = T::zero();
        for r in 0..dim {
            let vr = scratch[r / 3][r % 3];
            let mut s = T::zero();
            for c in 0..dim {
                s += mf[r * dim + c] * scratch[c / 3][c % 3];
            }
            t += vr * s;
        }
        Ok(body + t * 0.5)
    }

    /// The locked mass matrix `M(theta)`, row-major, for any scalar type.
    ///
    /// For the coupled model an overlapping configuration gives NaN entries.
    pub fn mass_matrix_generic<T: Parts>(&self, theta: &[T]) -> Vec<T> {
        let n = self.velocity_dim();
        self.mass_matrix_with(&self.chain.headings(theta))
            .unwrap_or_else(|_| vec![T::from(f64::NAN); n * n])
    }

    /// The locked mass matrix for precomputed headings: `M = sum_i G_i^T diag(J, m1, m2) G_i`,
    /// with column `c` of every `G_i` the link velocities for the unit reduced velocity `e_c`;
    /// for the coupled model plus `G^T M_f G` (`G` the 3N x (N+2) stack of the `G_i`).
    fn mass_matrix_with<T: Parts>(&self, h: &Headings<T>) -> Result<Vec<T>> {
        let n = self.velocity_dim();
        let links = self.links();
        let Inertia { m1, m2, j } = self.inertia;
        // g[c * links + i] = G_i e_c.
        let mut g = vec![[T::zero(); 3]; n * links];
        let mut unit = vec![T::zero(); n];
        for c in 0..n {
            unit[c] = T::one();
            self.chain
                .link_velocities_into(h, &unit, &mut g[c * links..(c + 1) * links]);
            unit[c] = T::zero();
        }
        let mut m = vec![T::zero(); n * n];
        for a in 0..n {
            for b in a..n {
                let mut s = T::zero();
                for (ga, gb) in g[a * links..(a + 1) * links]
                    .iter()
                    .zip(&g[b * links..(b + 1) * links])
                {
                    s += ga[0] * gb[0] * j + ga[1] * gb[1] * m1 + ga[2] * gb[2] * m2;
                }
                m[a * n + b] = s;
                m[b * n + a] = s;
            }
        }
        if let Some(fluid) = &self.fluid {
            let mf = self.coupled_mass(fluid, h)?;
            let dim = 3 * links;
            // (M_f G)[r][c] then G^T (M_f G).
            let gv = |c: usize, r: usize| g[c * links + r / 3][r % 3];
            let mut mg = vec![T::zero(); dim * n];
            for r in 0..dim {
                for c in 0..n {
                    let mut s = T::zero();
                    for q in 0..dim {
                        s += mf[r * dim + q] * gv(c, q);
                    }
                    mg[r * n + c] = s;
                }
            }
            for a in 0..n {
                for b in a..n {
                    let mut s = T::zero();
                    for r in 0..dim {
                        s += gv(a, r) * mg[r * n + b];
                    }
                    m[a * n + b] += s;
                    if b != a {
                        m[b * n + a] += s;
                    }
                }
            }
        }
        Ok(m)
    }

    /// The locked mass matrix `M(theta)` (symmetric positive definite).
    pub fn mass_matrix(&self, theta: &[f64]) -> DMatrix<f64> {
        let n = self.velocity_dim();
        DMatrix::from_row_slice(n, n, &self.mass_matrix_generic(theta))
    }

    fn split<'a>(&self, x: &'a [f64]) -> (&'a [f64], &'a [f64]) {
        x.split_at(self.velocity_dim())
    }

    /// Kinetic energy `T = 1/2 u^T M u` of a state `x = (u, theta)`.
    pub fn kinetic_energy(&self, x: &[f64]) -> f64 {
        let (u, theta) = self.split(x);
        self.kinetic_energy_generic(theta, u)
    }

    /// Spring energy `V = 1/2 sum k_j theta_j^2`.
    pub fn potential_energy(&self, x: &[f64]) -> f64 {
        let (_, theta) = self.split(x);
        0.5 * self
            .k
            .iter()
            .zip(theta)
            .map(|(k, t)| k * t * t)
            .sum::<f64>()
    }

    /// Total energy `T + V`, conserved by the motion.
    pub fn energy(&self, x: &[f64]) -> f64 {
        self.kinetic_energy(x) + self.potential_energy(x)
    }

    /// Generalised momenta `mu = M(theta) u = (Pi, P_x, P_y, p_theta_1, ...)`.
    pub fn momenta(&self, x: &[f64]) -> DVector<f64> {
        let (u, theta) = self.split(x);
        self.mass_matrix(theta) * DVector::from_column_slice(u)
    }

    /// Total linear momentum `P` of bodies plus fluid in the reference frame; `|P|` is
    /// conserved, and `Q(alpha_r) P` is the (constant) inertial momentum.
    pub fn linear_momentum(&self, x: &[f64]) -> [f64; 2] {
        let mu = self.momenta(x);
        [mu[VX], mu[VY]]
    }

    /// The linear system of the accelerations at a state `x = (u, theta)`: the locked mass
    /// matrix `M(theta)` and the generalised forces `F(u, theta) - M_dot u` with
    /// `M(theta) u_dot = F - M_dot u` (see the module documentation). [`Dynamics::rhs`] solves
    /// it; tests use it to measure how well another solution satisfies the same equations.
    ///
    /// For the coupled model a state whose added mass cannot be computed (overlapping links)
    /// gives NaN entries; [`Dynamics::rhs`] reports it as an error.
    pub fn acceleration_system(&self, x: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let n = self.velocity_dim();
        self.try_acceleration_system(x).unwrap_or_else(|_| {
            (
                DMatrix::from_element(n, n, f64::NAN),
                DVector::from_element(n, f64::NAN),
            )
        })
    }

    fn try_acceleration_system(&self, x: &[f64]) -> Result<(DMatrix<f64>, DVector<f64>)> {
        let n = self.velocity_dim();
        let joints = self.links() - 1;
        let (u, theta) = self.split(x);
        let theta_dot = &u[3..];
        // The headings' sines and cosines once; every derivative below is exact arithmetic on
        // them. M(theta + eps theta_dot) = M + eps M_dot: one dual evaluation gives both.
        let h = self.chain.headings(theta);
        let md = self.mass_matrix_with(&self.chain.headings_along(&h, theta_dot))?;
        let m = DMatrix::from_iterator(n, n, md.iter().map(|d| d.re));
        let m_dot = DMatrix::from_iterator(n, n, md.iter().map(|d| d.eps));
        let uv = DVector::from_column_slice(u);
        let mu = &m * &uv;
        let mut rhs = -(&m_dot * &uv);
        let (pi_x, pi_y) = (mu[VX], mu[VY]);
        rhs[OMEGA] += pi_x * u[VY] - pi_y * u[VX];
        rhs[VX] += u[OMEGA] * pi_y;
        rhs[VY] -= u[OMEGA] * pi_x;
        // dT/dtheta_j by a dual number along e_j.
        let u_dual: Vec<Dual64> = u.iter().map(|&v| Dual64::from(v)).collect();
        let mut velocities = vec![[Dual64::from(0.0); 3]; self.links()];
        let mut e_j = vec![0.0; joints];
        for jn in 0..joints {
            e_j[jn] = 1.0;
            let hj = self.chain.headings_along(&h, &e_j);
            e_j[jn] = 0.0;
            let dt = self.kinetic_energy_with(&hj, &u_dual, &mut velocities)?.eps;
            rhs[3 + jn] += dt - self.k[jn] * theta[jn];
        }
        Ok((m, rhs))
    }

    /// The right-hand side `x_dot = f(x)` of the reduced equations of motion, by a Cholesky
    /// solve of the dense system of [`Dynamics::acceleration_system`]: `O(N^3)`, and the path
    /// of any added mass that couples the links. For the decoupled model the simulations use
    /// the `O(N)` [`crate::articulated::Articulated::rhs`], which is tested against this one.
    ///
    /// Fails only if the mass matrix cannot be factorised (a non-finite state).
    pub fn rhs(&self, x: &[f64], x_dot: &mut [f64]) -> Result<()> {
        let n = self.velocity_dim();
        let joints = self.links() - 1;
        let (m, rhs) = self.try_acceleration_system(x)?;
        let chol = m.cholesky().ok_or(Error::Singular {
            what: "the locked mass matrix",
        })?;
        let u_dot = chol.solve(&rhs);
        if !u_dot.iter().all(|v| v.is_finite()) {
            return Err(Error::Singular {
                what: "the locked mass matrix",
            });
        }
        x_dot[..n].copy_from_slice(u_dot.as_slice());
        x_dot[n..n + joints].copy_from_slice(&x[3..n]);
        Ok(())
    }

    /// The state of steady swimming: speed `speed` along the reference link's axis, straight,
    /// no rotation (the relative equilibrium of paper Eqn. (12)).
    pub fn equilibrium(&self, speed: f64) -> Vec<f64> {
        let mut x = vec![0.0; self.state_dim()];
        x[VX] = speed;
        x
    }

    /// The paper's initial state: every link translating with `speed` along the reference
    /// link's axis, no rotation, joint rates zero, joint angles `theta0`.
    pub fn initial_state(&self, speed: f64, theta0: &[f64]) -> Vec<f64> {
        let mut x = self.equilibrium(speed);
        x[self.velocity_dim()..].copy_from_slice(theta0);
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dyn_for(links: usize, b: f64, k: f64, r: usize) -> Dynamics {
        Dynamics::new(&Model::uniform(links, b, k).unwrap(), r).unwrap()
    }

    #[test]
    fn single_ellipse_is_kirchhoff() {
        // J Omega_dot = (m1 - m2) v_x v_y, m1 v_x_dot = m2 Omega v_y, m2 v_y_dot = -m1 v_x Omega.
        let d = dyn_for(1, 0.3, 0.0, 0);
        let Inertia { m1, m2, j } = d.inertia();
        let x = [0.2, 1.1, -0.4];
        let mut f = [0.0; 3];
        d.rhs(&x, &mut f).unwrap();
        assert!((f[0] - (m1 - m2) * x[1] * x[2] / j).abs() < 1e-14);
        assert!((f[1] - m2 * x[0] * x[2] / m1).abs() < 1e-14);
        assert!((f[2] + m1 * x[1] * x[0] / m2).abs() < 1e-14);
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite_and_gives_kinetic_energy() {
        let d = dyn_for(4, 0.25, 0.5, 1);
        let theta = [0.3, -0.5, 1.2];
        let u = [0.2, 1.0, -0.3, 0.4, 0.1, -0.6];
        let m = d.mass_matrix(&theta);
        assert!((&m - m.transpose()).amax() < 1e-15);
        assert!(m.clone().cholesky().is_some());
        let uv = DVector::from_column_slice(&u);
        let t = 0.5 * uv.dot(&(&m * &uv));
        assert!((t - d.kinetic_energy_generic(&theta, &u)).abs() < 1e-14);
    }

    #[test]
    fn equilibrium_is_a_fixed_point() {
        for links in 1..=5 {
            let d = dyn_for(links, 0.2, 0.4, (links - 1) / 2);
            let x = d.equilibrium(1.0);
            let mut f = vec![1.0; x.len()];
            d.rhs(&x, &mut f).unwrap();
            assert!(f.iter().all(|v| v.abs() < 1e-15), "{links}: {f:?}");
        }
    }
}
