//! The exact linearisation at the relative equilibrium of steady swimming.
//!
//! # Derivation
//! At the equilibrium `x_e = (u_e, 0)`, `u_e = U e_vx` (paper Eqn. (12), `U = 1` in paper units),
//! perturb `x = x_e + dx`. With `M0 = M(0)`, the momenta perturb as
//! `d mu = M0 du + sum_j B_j dtheta_j`, `B_j = M_{,j}(0) u_e = d^2 T / dtheta_j du`. Since
//! `P_e = M0 u_e = (0, N m1 U, 0, 0, ..)` (the straight chain has no cross-coupling with `v_x`),
//! the Kirchhoff and Lagrange equations of [`crate::dynamics`] linearise to `C dx_dot = D dx`
//! (the general-N counterpart of paper Eqns. (14)-(15) and (17)-(18)) with
//!
//! ```text
//! C = [ M0  0 ]     rows of D (each also minus sum_l B_l dtheta_dot_l, the d/dt of B_l dtheta_l):
//!     [ 0   I ]     Omega:     P_xe dv_y - U dP_y,  dP_y = (M0 du)_y + sum_l B_l,y dtheta_l
//!                   v_x:       0                    (v_x decouples: the structural zero)
//!                   v_y:       -P_xe dOmega
//!                   p_theta_j: d^2T/dtheta_j du . du + sum_l d^2T/dtheta_j dtheta_l dtheta_l
//!                              - k_j dtheta_j
//!                   theta_j:   dtheta_dot_j
//! ```
//!
//! There are no finite differences: `B` comes from dual numbers (one pass over the chain per
//! joint), `d^2T/dtheta^2` in closed form for the decoupled added mass ([`shape_hessian`]) and
//! from hyper-dual numbers for the coupled one ([`shape_hessian_by_hyper_duals`], the closed
//! form's oracle in the tests), and `M0` from the momenta of unit velocities; `C^-1 D` needs
//! one Cholesky factorisation of `M0` ([`Linearization::jacobian`]). For the decoupled model
//! the linearisation is `O(N^2)` except that solve (`O(N^3)`, a few hundred thousand flops at
//! N = 64). For N = 2 this reproduces the paper's Eqn. (14) once its missing entry
//! `C[2][5] = m2 a` is restored (see `docs/paper.md`), which the tests check.
//!
//! `C` does not depend on `k`, and `D` is affine in `k`: `A(k) = C^-1 D(0) - sum_j k_j C^-1 e_{p_j} e_{theta_j}^T`.
//! [`StiffnessFamily`] keeps that split, so a whole column of a `(b, k)` map costs one
//! factorisation.

use crate::analysis::banded::LinkPencil;
use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::kinematics::{OMEGA, VX, VY, theta_dot};
use crate::params::Model;
use nalgebra::DMatrix;
use num_dual::{Dual64, HyperDual64};

/// The linearised equations `C dx_dot = D dx` at steady swimming with unit speed.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// The "mass" side `C` (size 2N + 1).
    pub c: DMatrix<f64>,
    /// The "force" side `D` (size 2N + 1).
    pub d: DMatrix<f64>,
    /// `B`, `(N + 2) x (N - 1)`: column `j` is `B_j = d^2 T / dtheta_j du = M_{,j}(0) u_e`, the
    /// change of the momenta with the shape at the equilibrium (it enters `D` only mixed with
    /// other terms, and the Hamiltonian form of [`crate::krein`] needs it on its own).
    pub coupling: DMatrix<f64>,
    /// The same linearisation in link coordinates ([`crate::analysis::banded`]), for the
    /// decoupled added mass (`None` for the coupled one).
    links: Option<LinkPencil>,
}

impl Linearization {
    /// Linearises the equations of motion of `dynamics` at unit speed along the reference axis.
    pub fn at_equilibrium(dynamics: &Dynamics) -> Self {
        let speed = 1.0;
        let nu = dynamics.velocity_dim();
        let joints = dynamics.links() - 1;
        let dim = nu + joints;
        let m0 = locked_mass_at_equilibrium(dynamics);
        let mut u_e = vec![0.0; nu];
        u_e[VX] = speed;
        let p_e: Vec<f64> = (0..nu).map(|r| m0[(r, VX)] * speed).collect();

        // b[j][c] = d^2 T / dtheta_j du_c = (M_{,j} u_e)_c: the derivative in theta_j of the
        // momenta M(theta) u_e (a dual number in theta_j; all N + 2 momenta in one forward and
        // one reverse pass over the chain, `Dynamics::momenta_at`).
        let mut dual_scratch = vec![[Dual64::from(0.0); 3]; dynamics.links()];
        let mut th_dual = vec![Dual64::from(0.0); joints];
        let u_dual: Vec<Dual64> = u_e.iter().map(|&v| Dual64::from(v)).collect();
        let b: Vec<Vec<f64>> = (0..joints)
            .map(|j| {
                th_dual[j].eps = 1.0;
                let headings = dynamics.chain().headings(&th_dual);
                th_dual[j].eps = 0.0;
                dynamics
                    .momenta_at(&headings, &u_dual, &mut dual_scratch)
                    .iter()
                    .map(|p| p.eps)
                    .collect()
            })
            .collect();
        let mut c = DMatrix::identity(dim, dim);
        c.view_mut((0, 0), (nu, nu)).copy_from(&m0);

        let mut d = DMatrix::zeros(dim, dim);
        let p_xe = p_e[VX];
        // Omega row: P_xe dv_y - U dP_y.
        d[(OMEGA, VY)] += p_xe;
        for col in 0..nu {
            d[(OMEGA, col)] -= speed * m0[(VY, col)];
        }
        for (l, bl) in b.iter().enumerate() {
            d[(OMEGA, nu + l)] -= speed * bl[VY];
        }
        // v_x row: Omega P_y linearises to P_ye dOmega = 0; kept for completeness.
        d[(VX, OMEGA)] += p_e[VY];
        // v_y row: -P_xe dOmega.
        d[(VY, OMEGA)] -= p_xe;
        // h[j][l] = d^2 T / dtheta_j dtheta_l.
        let h = shape_hessian(dynamics);
        // Shape rows.
        let k = dynamics.stiffness();
        for j in 0..joints {
            for col in 0..nu {
                d[(theta_dot(j), col)] = b[j][col];
            }
            for l in 0..joints {
                d[(theta_dot(j), nu + l)] = h[(j, l)];
            }
            d[(theta_dot(j), nu + j)] -= k[j];
            d[(nu + j, theta_dot(j))] = 1.0;
        }
        // d/dt (B_j dtheta_j) = B_j dtheta_dot_j moves to the right-hand side.
        for (j, bj) in b.iter().enumerate() {
            for (r, v) in bj.iter().enumerate() {
                d[(r, theta_dot(j))] -= v;
            }
        }
        let coupling = DMatrix::from_fn(nu, joints, |r, j| b[j][r]);
        Linearization {
            c,
            d,
            coupling,
            links: LinkPencil::of_dynamics(dynamics),
        }
    }

    /// The same linearisation in link coordinates, whose shifted solves are `O(N)`
    /// ([`crate::analysis::banded`]); `None` for the coupled added mass.
    pub fn links(&self) -> Option<&LinkPencil> {
        self.links.as_ref()
    }

    /// `A = C^-1 D`, the Jacobian of the reduced equations at the equilibrium (size 2N + 1).
    ///
    /// `C = diag(M0, I)`: only the first N + 2 rows of `D` need a solve, by one Cholesky
    /// factorisation of the symmetric positive definite `M0` (`(N + 2)^3 / 3` flops, and
    /// `2 (N + 2)^2` per column of `D`); the shape rows of `A` are those of `D`.
    pub fn jacobian(&self) -> Result<DMatrix<f64>> {
        let chol = self.mass_cholesky()?;
        Ok(self.solve_c(&chol, &self.d))
    }

    /// The Cholesky factor of `M0`, the velocity block of `C`.
    fn mass_cholesky(&self) -> Result<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
        let nu = self.coupling.nrows();
        let singular = || Error::Singular {
            what: "the linearised mass matrix C",
        };
        let chol = self
            .c
            .view((0, 0), (nu, nu))
            .clone_owned()
            .cholesky()
            .ok_or_else(singular)?;
        if chol.l_dirty().iter().all(|v| v.is_finite()) {
            Ok(chol)
        } else {
            Err(singular())
        }
    }

    /// `C^-1 rhs` from the factor `chol` of `M0` ([`Linearization::mass_cholesky`]).
    fn solve_c(
        &self,
        chol: &nalgebra::Cholesky<f64, nalgebra::Dyn>,
        rhs: &DMatrix<f64>,
    ) -> DMatrix<f64> {
        let nu = self.coupling.nrows();
        let mut out = rhs.clone();
        let top = chol.solve(&rhs.rows(0, nu).clone_owned());
        out.rows_mut(0, nu).copy_from(&top);
        out
    }
}

/// The locked mass matrix `M0 = M(0)` of the straight chain. For the decoupled model column
/// `c` is the momenta `M(0) e_c` of the unit reduced velocity `e_c`, one forward and one
/// reverse pass over the chain each ([`Dynamics::momenta_at`]): `O(N^2)` in all (the entries
/// are sums over links, `O(N)` each, of `G_i^T diag(J, m1, m2) G_i`, whose direct sum would
/// cost `O(N^3)`), symmetrised against rounding. For the coupled model the dense
/// [`Dynamics::mass_matrix`] (one added-mass solve).
fn locked_mass_at_equilibrium(dynamics: &Dynamics) -> DMatrix<f64> {
    let nu = dynamics.velocity_dim();
    let joints = dynamics.links() - 1;
    if dynamics.coupled_added_mass().is_some() {
        return dynamics.mass_matrix(&vec![0.0; joints]);
    }
    let headings = dynamics.chain().headings(&vec![0.0; joints]);
    let mut scratch = vec![[0.0; 3]; dynamics.links()];
    let mut unit = vec![0.0; nu];
    let mut m = DMatrix::zeros(nu, nu);
    for c in 0..nu {
        unit[c] = 1.0;
        let p = dynamics.momenta_at(&headings, &unit, &mut scratch);
        unit[c] = 0.0;
        m.column_mut(c).copy_from_slice(&p);
    }
    (&m + m.transpose()) * 0.5
}

/// `d^2 T / dtheta_j dtheta_l` at the equilibrium (`theta = 0`, `u = u_e = e_vx`), `(N - 1)^2`.
///
/// # Decoupled added mass: closed form, `O(N^2)`
/// With `u = e_vx` no link turns (`Omega_i = 0`), so every hinge transfer `a Omega_i e_perp`
/// vanishes and every centre moves with the reference link's `(1, 0)` in the reference frame,
/// whatever the shape: link `i`'s body velocity is `V_i = (0, cos phi_i, -sin phi_i)` and
///
/// ```text
/// T(theta, e_vx) = 1/2 sum_i (m1 cos^2 phi_i + m2 sin^2 phi_i),   phi_i = sum_j s_ij theta_j
/// ```
///
/// (`s_ij` of [`crate::kinematics::Chain::heading_sensitivity`]). Since
/// `d^2/dphi^2 [1/2 (m1 cos^2 phi + m2 sin^2 phi)] = (m2 - m1) cos 2 phi`,
///
/// ```text
/// d^2T/dtheta_j dtheta_l (0) = (m2 - m1) sum_i s_ij s_il = (m2 - m1) n_jl,
/// ```
///
/// `n_jl` the number of links beyond both joints on the same side of the reference link `r`:
/// `N - 1 - max(j, l)` when both joints lie after `r` (`j, l >= r`), `min(j, l) + 1` when both
/// lie before it, and 0 when they lie on opposite sides (0-based joints, joint `j` between
/// links `j` and `j + 1`). The arm (and so the gap) does not enter.
///
/// # Coupled added mass
/// The fluid's added mass depends on the shape through the boundary integral: the second
/// derivatives come from [`shape_hessian_by_hyper_duals`] (the oracle of the closed form in
/// the tests).
pub fn shape_hessian(dynamics: &Dynamics) -> DMatrix<f64> {
    if dynamics.coupled_added_mass().is_some() {
        return shape_hessian_by_hyper_duals(dynamics);
    }
    let links = dynamics.links();
    let joints = links - 1;
    let r = dynamics.chain().reference();
    let inertia = dynamics.inertia();
    let dm = inertia.m2 - inertia.m1;
    DMatrix::from_fn(joints, joints, |j, l| {
        let count = if j >= r && l >= r {
            links - 1 - j.max(l)
        } else if j < r && l < r {
            j.min(l) + 1
        } else {
            0
        };
        dm * count as f64
    })
}

/// `d^2 T / dtheta_j dtheta_l` at the equilibrium by hyper-dual numbers (`eps1` on `theta_j`,
/// `eps2` on `theta_l`): exact to rounding for any added mass, one evaluation of the kinetic
/// energy per pair (the matrix is symmetric), `O(N^3)` for the decoupled model.
pub fn shape_hessian_by_hyper_duals(dynamics: &Dynamics) -> DMatrix<f64> {
    let nu = dynamics.velocity_dim();
    let joints = dynamics.links() - 1;
    let zero = HyperDual64::from(0.0);
    let mut scratch = vec![[zero; 3]; dynamics.links()];
    let mut th = vec![zero; joints];
    let mut u = vec![zero; nu];
    u[VX] = HyperDual64::from(1.0);
    let mut h = DMatrix::zeros(joints, joints);
    for j in 0..joints {
        for l in j..joints {
            th[j].eps1 = 1.0;
            th[l].eps2 = 1.0;
            let headings = dynamics.chain().headings(&th);
            let v = dynamics
                .kinetic_energy_at(&headings, &u, &mut scratch)
                .eps1eps2;
            th[j].eps1 = 0.0;
            th[l].eps2 = 0.0;
            h[(j, l)] = v;
            h[(l, j)] = v;
        }
    }
    h
}

/// The Jacobian at the equilibrium of `model`, with the paper's reference link.
pub fn jacobian(model: &Model) -> Result<DMatrix<f64>> {
    Linearization::at_equilibrium(&Dynamics::with_default_reference(model)?).jacobian()
}

/// `A(k) = A0 - sum_j k_j C^-1 e_{p_theta_j} e_{theta_j}^T` for one body geometry `b`, valid for
/// every stiffness vector: the `k`-independent part is factorised once.
#[derive(Debug, Clone)]
pub struct StiffnessFamily {
    a0: DMatrix<f64>,
    /// Column `j` is `C^-1 e_{p_theta_j}`.
    cinv_p: DMatrix<f64>,
    velocity_dim: usize,
    /// The linearisation's link coordinates ([`Linearization::links`]), at its own stiffness.
    links: Option<LinkPencil>,
}

impl StiffnessFamily {
    /// Builds the family for the geometry of `model` (its own stiffness is ignored).
    pub fn new(model: &Model) -> Result<Self> {
        let zero_k = (model.links() > 1).then_some(crate::params::Stiffness::Uniform(0.0));
        let bare = model.with_stiffness(zero_k)?;
        let dynamics = Dynamics::with_default_reference(&bare)?;
        Self::from_linearization(&Linearization::at_equilibrium(&dynamics))
    }

    /// Builds the family from the linearisation `lin` of a chain with zero stiffness (so that
    /// one linearisation can serve other uses too, such as `stability::StaticStiffness`).
    pub fn from_linearization(lin: &Linearization) -> Result<Self> {
        let dim = lin.c.nrows();
        let links = (dim - 1) / 2;
        let joints = links - 1;
        let nu = links + 2;
        let chol = lin.mass_cholesky()?;
        let a0 = lin.solve_c(&chol, &lin.d);
        let mut rhs = DMatrix::zeros(dim, joints);
        for j in 0..joints {
            rhs[(theta_dot(j), j)] = 1.0;
        }
        let cinv_p = lin.solve_c(&chol, &rhs);
        Ok(StiffnessFamily {
            a0,
            cinv_p,
            velocity_dim: nu,
            links: lin.links.clone(),
        })
    }

    /// [`StiffnessFamily::from_linearization`] for a caller that has already factorised `M0`
    /// (`chol`, the Cholesky factor of the velocity block of `lin.c`) and inverted it
    /// (`m0_inverse = chol.inverse()`): the columns `C^-1 e_(p_theta_j)` are then columns of
    /// `M0^-1`, bit for bit the solves they stand for (nalgebra's inverse solves the identity
    /// column by column with the same factor), so only `A0` needs solves.
    pub(crate) fn from_factor(
        lin: &Linearization,
        chol: &nalgebra::Cholesky<f64, nalgebra::Dyn>,
        m0_inverse: &DMatrix<f64>,
    ) -> Result<Self> {
        let dim = lin.c.nrows();
        let links = (dim - 1) / 2;
        let joints = links - 1;
        let nu = links + 2;
        if !chol.l_dirty().iter().all(|v| v.is_finite()) {
            return Err(Error::Singular {
                what: "the linearised mass matrix C",
            });
        }
        let a0 = lin.solve_c(chol, &lin.d);
        let mut cinv_p = DMatrix::zeros(dim, joints);
        for j in 0..joints {
            cinv_p
                .view_mut((0, j), (nu, 1))
                .copy_from(&m0_inverse.column(theta_dot(j)));
        }
        Ok(StiffnessFamily {
            a0,
            cinv_p,
            velocity_dim: nu,
            links: lin.links.clone(),
        })
    }

    /// The Jacobian for joint stiffnesses `k` (length N - 1).
    pub fn jacobian(&self, k: &[f64]) -> DMatrix<f64> {
        let mut a = self.a0.clone();
        for (j, &kj) in k.iter().enumerate() {
            let col = self.velocity_dim + j;
            for r in 0..a.nrows() {
                a[(r, col)] -= kj * self.cinv_p[(r, j)];
            }
        }
        a
    }

    /// The chain in link coordinates at the stiffness of the linearisation the family was built
    /// from (`A(0)`; [`Linearization::links`]), `None` for the coupled added mass.
    pub fn link_pencil(&self) -> Option<&LinkPencil> {
        self.links.as_ref()
    }

    /// The number of links of the chain.
    pub fn links(&self) -> usize {
        self.velocity_dim - 2
    }

    /// The Jacobian for the same stiffness `k` at every joint.
    pub fn jacobian_uniform(&self, k: f64) -> DMatrix<f64> {
        let joints = self.cinv_p.ncols();
        self.jacobian(&vec![k; joints])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_central_differences_of_the_rhs() {
        for (links, r) in [(1, 0), (2, 0), (3, 1), (4, 3), (5, 2)] {
            let model = Model::uniform(links, 0.3, 0.7).unwrap();
            let dynamics = Dynamics::new(&model, r).unwrap();
            let a = Linearization::at_equilibrium(&dynamics).jacobian().unwrap();
            let x0 = dynamics.equilibrium(1.0);
            let n = x0.len();
            let h = 1e-6;
            for col in 0..n {
                let (mut xp, mut xm) = (x0.clone(), x0.clone());
                xp[col] += h;
                xm[col] -= h;
                let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
                dynamics.rhs(&xp, &mut fp).unwrap();
                dynamics.rhs(&xm, &mut fm).unwrap();
                for row in 0..n {
                    let fd = (fp[row] - fm[row]) / (2.0 * h);
                    assert!(
                        (fd - a[(row, col)]).abs() < 1e-7 * (1.0 + fd.abs()),
                        "N={links} r={r} A[{row},{col}] = {} vs {fd}",
                        a[(row, col)]
                    );
                }
            }
        }
    }

    #[test]
    fn second_derivatives_of_t_agree_with_hyper_dual_evaluations_one_by_one() {
        // B (from the momenta's derivative, one reverse pass per joint) agrees with the
        // hyper-dual d^2T/dtheta_j du_c of `kinetic_energy_generic` to rounding, and
        // d^2T/dtheta^2 by hyper-duals (headings shared across evaluations) bit for bit; decoupled and
        // coupled fluid, reference links 0, 2 and 5.
        for (fluid, reference) in [
            (crate::params::Fluid::default(), 2),
            (crate::params::Fluid::default(), 0),
            (crate::params::Fluid::default(), 5),
            (
                crate::params::Fluid {
                    hydro: crate::params::Hydro::Coupled,
                    gap: crate::params::coupled_min_gap(0.3).unwrap() + 0.05,
                },
                2,
            ),
        ] {
            let model = Model::uniform(6, 0.3, 0.0)
                .unwrap()
                .with_fluid(fluid)
                .unwrap();
            let dynamics = Dynamics::new(&model, reference).unwrap();
            let lin = Linearization::at_equilibrium(&dynamics);
            let (joints, nu) = (5, 8);
            let second = |dir1: (bool, usize), dir2: (bool, usize)| {
                let mut th = vec![HyperDual64::from(0.0); joints];
                let mut u = vec![HyperDual64::from(0.0); nu];
                u[VX] = HyperDual64::from(1.0);
                for (k, (is_theta, i)) in [dir1, dir2].into_iter().enumerate() {
                    let slot = if is_theta { &mut th[i] } else { &mut u[i] };
                    if k == 0 {
                        slot.eps1 = 1.0
                    } else {
                        slot.eps2 = 1.0
                    }
                }
                dynamics.kinetic_energy_generic(&th, &u).eps1eps2
            };
            let scale = lin.coupling.amax();
            let by_hyper_duals = shape_hessian_by_hyper_duals(&dynamics);
            for j in 0..joints {
                for c in 0..nu {
                    let want = second((true, j), (false, c));
                    let got = lin.coupling[(c, j)];
                    assert!(
                        (got - want).abs() <= 1e-13 * scale,
                        "B[{c},{j}] {got} vs {want}"
                    );
                }
                for l in 0..joints {
                    let (a, b) = (j.min(l), j.max(l));
                    assert_eq!(
                        by_hyper_duals[(j, l)].to_bits(),
                        second((true, a), (true, b)).to_bits(),
                        "{j} {l}"
                    );
                }
            }
        }
    }

    #[test]
    fn closed_form_shape_hessian_is_the_hyper_dual_one() {
        // The decoupled closed form against the hyper-dual oracle, N = 1..64, every reference
        // link of short chains and the ends and middle of long ones, two aspect ratios (the
        // hessian does not depend on k).
        for links in 1..=64usize {
            let refs: Vec<usize> = if links <= 6 {
                (0..links).collect()
            } else {
                vec![0, links / 3, (links - 1) / 2, links - 1]
            };
            for &b in &[0.2, 0.73] {
                let model = Model::uniform(links, b, 0.0).unwrap();
                for &r in &refs {
                    let dynamics = Dynamics::new(&model, r).unwrap();
                    let closed = shape_hessian(&dynamics);
                    let oracle = shape_hessian_by_hyper_duals(&dynamics);
                    let scale = oracle.amax();
                    let worst = (&closed - &oracle).amax();
                    assert!(
                        worst <= 1e-12 * scale,
                        "N={links} r={r} b={b}: {worst:e} of {scale:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn structured_linearisation_is_the_dense_one() {
        // M0 from momenta columns and D with the closed-form hessian against the dense mass
        // matrix and the hyper-dual hessian (the former path), N = 1..64, several reference
        // links, per-joint k; and A = C^-1 D by the Cholesky of M0 solves C A = D to rounding
        // (a backward error, since two factorisations of C differ in A by cond(M0) eps, which
        // the end reference links make ~1e4).
        for links in (1..=12usize).chain([16, 23, 32, 47, 64]) {
            let k: Vec<f64> = (0..links.saturating_sub(1))
                .map(|j| 0.05 * (links * links) as f64 * (1.0 + 0.7 * ((j * 7 % 5) as f64)))
                .collect();
            let stiffness = (links > 1).then(|| crate::Stiffness::PerJoint(k.clone()));
            let model = Model::new(links, 0.3, stiffness).unwrap();
            for r in [0, (links - 1) / 2, links - 1] {
                let dynamics = Dynamics::new(&model, r).unwrap();
                let lin = Linearization::at_equilibrium(&dynamics);
                let m_dense = dynamics.mass_matrix(&vec![0.0; links - 1]);
                let nu = links + 2;
                let m0 = lin.c.view((0, 0), (nu, nu)).clone_owned();
                assert!(
                    (&m0 - &m_dense).amax() <= 1e-12 * m_dense.amax(),
                    "N={links} r={r}: M0"
                );
                let h = shape_hessian_by_hyper_duals(&dynamics);
                for j in 0..links - 1 {
                    for l in 0..links - 1 {
                        let want = h[(j, l)] - if j == l { k[j] } else { 0.0 };
                        let got = lin.d[(theta_dot(j), nu + l)];
                        assert!(
                            (got - want).abs() <= 1e-12 * lin.d.amax(),
                            "N={links} r={r}: D[{j}, {l}] {got} vs {want}"
                        );
                    }
                }
                let a = lin.jacobian().unwrap();
                let residual = (&lin.c * &a - &lin.d).amax();
                let scale = lin.c.amax() * a.amax() * nu as f64;
                assert!(
                    residual <= 1e-14 * scale,
                    "N={links} r={r}: |C A - D| {residual:e} of {scale:e}"
                );
            }
        }
    }

    #[test]
    fn stiffness_family_from_a_factor_is_the_family_bit_for_bit() {
        for (links, b) in [(2usize, 0.3), (5, 0.7), (16, 0.2), (64, 1.3)] {
            let model = Model::uniform(links, b, 0.0).unwrap();
            let lin =
                Linearization::at_equilibrium(&Dynamics::with_default_reference(&model).unwrap());
            let want = StiffnessFamily::from_linearization(&lin).unwrap();
            let chol = lin.mass_cholesky().unwrap();
            let got = StiffnessFamily::from_factor(&lin, &chol, &chol.inverse()).unwrap();
            let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got.a0), bits(&want.a0), "N={links}");
            assert_eq!(bits(&got.cinv_p), bits(&want.cinv_p), "N={links}");
            assert_eq!(got.velocity_dim, want.velocity_dim);
        }
    }

    #[test]
    fn stiffness_family_reproduces_direct_linearisation() {
        let model = Model::new(
            4,
            0.4,
            Some(crate::Stiffness::PerJoint(vec![0.3, 1.2, 0.05])),
        )
        .unwrap();
        let direct = jacobian(&model).unwrap();
        let fam = StiffnessFamily::new(&model).unwrap();
        let via = fam.jacobian(model.stiffness());
        assert!((&direct - &via).amax() < 1e-12 * direct.amax());
    }
}
