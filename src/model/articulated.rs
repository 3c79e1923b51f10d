//! O(N) equations of motion: the articulated-body algorithm over the chain.
//!
//! The same equations as [`crate::dynamics::Dynamics::rhs`] (which stays the public oracle and
//! the path of models whose added mass couples the links), solved without forming the dense
//! `(N + 2) x (N + 2)` locked mass matrix. It is Featherstone's articulated-body algorithm for a
//! floating base (R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008, Sec. 7.3 and
//! Table 9.6), in planar spatial vectors, with the reference link as the floating base and the
//! chain as a tree of two branches hanging from it.
//!
//! # Planar spatial vectors
//! A motion vector is `V = (omega, v_x, v_y)` (angular velocity, velocity of the frame's origin),
//! a force vector `f = (n, f_x, f_y)` (moment about the origin, force), both in one link's body
//! frame, whose origin is the ellipse's centre. The cross products are
//!
//! ```text
//! V x_m m = (0, -omega m_y + v_y m_omega, omega m_x - v_x m_omega),
//! V x_f f = (v_x f_y - v_y f_x, -omega f_y, omega f_x)          (= -(V x_m)^T f).
//! ```
//!
//! # Each link: a rigid body with the fluid's added mass
//! With decoupled added mass, link `i`'s kinetic energy of body plus fluid is
//! `1/2 V_i^T I V_i` with the generalised inertia `I = diag(J, m1, m2)` at its centre in its own
//! frame (paper Eqns. (2)-(6)); its Kirchhoff equations are the Newton-Euler equations
//! `I V_i_dot + V_i x_f (I V_i) = f_i` of a rigid body with that inertia (Lamb, *Hydrodynamics*,
//! Sec. 124), `f_i` the sum of the hinge forces on it. Because `V x_f` is built for any
//! inertia, not only a rigid body's, the algorithm applies unchanged: for one ellipse it is
//! `J Omega_dot = (m1 - m2) v_x v_y`, `m1 v_x_dot = m2 Omega v_y`, `m2 v_y_dot = -m1 v_x Omega`.
//!
//! # The tree
//! The reference link `r` is the root. Link `i > r` hangs from `i - 1` through joint `i - 1`,
//! link `i < r` from `i + 1` through joint `i`. With `sigma = +1` on the first branch and `-1`
//! on the second, the hinge sits at `(sigma a, 0)` in the parent's frame and at `(-sigma a, 0)`
//! in the child's (`a` here the arm `1 + gap / 2` of [`Chain::arm`]: the semi-major axis when the
//! tips touch), the child's frame is turned by `beta = sigma theta_j` from the parent's, and
//!
//! ```text
//! V_i = X_i V_p + S_i theta_dot_j,     S_i = (sigma, 0, a),
//! X_i = [ 1                0      0   ]
//!       [ sigma a s        c      s   ]      c = cos beta, s = sin beta,
//!       [ sigma a (1 + c) -s      c   ]
//! ```
//!
//! (`X_i` carries a motion vector from the parent's frame to the child's; a force goes back by
//! `X_i^T`). This is the kinematics of [`crate::kinematics`] written link by link.
//!
//! # The three sweeps (Featherstone's Table 7.1 with a floating base)
//! 1. Outward: `V_i`, the velocity-product acceleration `c_i = V_i x_m S_i theta_dot_j`, and
//!    `I^A_i = I`, `p^A_i = V_i x_f I V_i`.
//! 2. Inward (tips to root): `U_i = I^A_i S_i`, `D_i = S_i^T U_i`,
//!    `u_i = tau_j - S_i^T p^A_i` with the spring torque `tau_j = -k_j theta_j`; the parent
//!    receives `X_i^T (I^A_i - U_i U_i^T / D_i) X_i` and `X_i^T (p^A_i + I^a_i c_i + U_i u_i / D_i)`.
//! 3. The root's acceleration solves `I^A_r a_r = -p^A_r` (no external force: the SE(2) part is
//!    exact, the Euler-Poincare equations of the reference link in its own frame, since
//!    `d/dt V_r = a_r` in body coordinates); outward `a'_i = X_i a_p + c_i`,
//!    `theta_ddot_j = (u_i - U_i . a'_i) / D_i`, `a_i = a'_i + S_i theta_ddot_j`.
//!
//! `u_dot = (a_r, theta_ddot)`: exactly the reduced `u_dot` of the dense formulation, in
//! `O(N)` operations (a few hundred flops and one `sin_cos` per link). All storage lives in a
//! [`Workspace`] created once per run, so no evaluation allocates.

use crate::error::{Error, Result};
use crate::kinematics::Chain;
use crate::params::{Inertia, Model};

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

/// The equations of motion of a decoupled model by the articulated-body algorithm.
#[derive(Debug, Clone)]
pub struct Articulated {
    chain: Chain,
    inertia: Inertia,
    k: Vec<f64>,
}

/// Storage of one evaluation, reused from one to the next (one per running integrator).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// `(sin beta_i, cos beta_i)` of each link's turn from its parent (root: `(0, 1)`).
    rot: Vec<[f64; 2]>,
    /// `(sin phi_i, cos phi_i)` of each link's heading relative to the root.
    heading: Vec<[f64; 2]>,
    vel: Vec<V3>,
    bias: Vec<V3>,
    ia: Vec<M3>,
    pa: Vec<V3>,
    uvec: Vec<V3>,
    dinv: Vec<f64>,
    utau: Vec<f64>,
    acc: Vec<V3>,
}

impl Workspace {
    /// Storage for a chain of `links` links.
    pub fn new(links: usize) -> Self {
        Workspace {
            rot: vec![[0.0, 1.0]; links],
            heading: vec![[0.0, 1.0]; links],
            vel: vec![[0.0; 3]; links],
            bias: vec![[0.0; 3]; links],
            ia: vec![[[0.0; 3]; 3]; links],
            pa: vec![[0.0; 3]; links],
            uvec: vec![[0.0; 3]; links],
            dinv: vec![0.0; links],
            utau: vec![0.0; links],
            acc: vec![[0.0; 3]; links],
        }
    }
}

/// The parent of link `i` in the tree rooted at `r`, the joint between them and `sigma`.
#[inline]
fn parent(i: usize, r: usize) -> (usize, usize, f64) {
    if i > r {
        (i - 1, i - 1, 1.0)
    } else {
        (i + 1, i, -1.0)
    }
}

#[inline]
fn motion_cross(v: V3, m: V3) -> V3 {
    [0.0, -v[0] * m[2] + v[2] * m[0], v[0] * m[1] - v[1] * m[0]]
}

#[inline]
fn force_cross(v: V3, f: V3) -> V3 {
    [v[1] * f[2] - v[2] * f[1], -v[0] * f[2], v[0] * f[1]]
}

#[inline]
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn mat_vec(m: &M3, v: V3) -> V3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// `X_i` of the module documentation.
#[inline]
fn transform(sigma: f64, arm: f64, [s, c]: [f64; 2]) -> M3 {
    let sa = sigma * arm;
    [[1.0, 0.0, 0.0], [sa * s, c, s], [sa * (1.0 + c), -s, c]]
}

/// `X v`.
#[inline]
fn apply(x: &M3, v: V3) -> V3 {
    [v[0], dot(x[1], v), dot(x[2], v)]
}

/// `X^T f`.
#[inline]
fn apply_transpose(x: &M3, f: V3) -> V3 {
    [
        f[0] + x[1][0] * f[1] + x[2][0] * f[2],
        x[1][1] * f[1] + x[2][1] * f[2],
        x[1][2] * f[1] + x[2][2] * f[2],
    ]
}

/// `acc += X^T m X` for a symmetric `m`.
#[inline]
fn add_congruence(acc: &mut M3, x: &M3, m: &M3) {
    // mx = m X (columns of X are X e_c).
    let mut mx = [[0.0; 3]; 3];
    for (r, row) in m.iter().enumerate() {
        for c in 0..3 {
            mx[r][c] = row[0] * x[0][c] + row[1] * x[1][c] + row[2] * x[2][c];
        }
    }
    for r in 0..3 {
        for c in r..3 {
            let v = x[0][r] * mx[0][c] + x[1][r] * mx[1][c] + x[2][r] * mx[2][c];
            acc[r][c] += v;
            if c != r {
                acc[c][r] += v;
            }
        }
    }
}

/// Solves `m y = b` for a symmetric positive definite 3 x 3 `m` (Cholesky).
fn solve_spd(m: &M3, b: V3) -> Option<V3> {
    let l00 = m[0][0].sqrt();
    let l10 = m[1][0] / l00;
    let l20 = m[2][0] / l00;
    let l11 = (m[1][1] - l10 * l10).sqrt();
    let l21 = (m[2][1] - l20 * l10) / l11;
    let l22 = (m[2][2] - l20 * l20 - l21 * l21).sqrt();
    if !(l00 > 0.0 && l11 > 0.0 && l22 > 0.0) {
        return None;
    }
    let z0 = b[0] / l00;
    let z1 = (b[1] - l10 * z0) / l11;
    let z2 = (b[2] - l20 * z0 - l21 * z1) / l22;
    let y2 = z2 / l22;
    let y1 = (z1 - l21 * y2) / l11;
    let y0 = (z0 - l10 * y1 - l20 * y2) / l00;
    Some([y0, y1, y2])
}

impl Articulated {
    /// Equations of motion for `model`, with link `reference` as the floating base, with the
    /// model's gap (hinges `a + gap / 2` from the centres) and the decoupled added mass of its
    /// [`Model::inertia`] (a coupled model's added mass couples the links: use
    /// [`crate::dynamics::Dynamics`]).
    pub fn new(model: &Model, reference: usize) -> Result<Self> {
        Ok(Articulated {
            chain: Chain::new(model.links(), reference)?.with_gap(model.gap()),
            inertia: model.inertia(),
            k: model.stiffness().to_vec(),
        })
    }

    /// Equations of motion with the paper's reference link (`ceil(N/2)`, 1-based).
    pub fn with_default_reference(model: &Model) -> Self {
        Articulated::new(model, model.default_reference()).expect("default reference is a link")
    }

    /// The chain's topology.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Number of links.
    pub fn links(&self) -> usize {
        self.chain.links()
    }

    /// Length of the reduced velocity `u` (N + 2).
    pub fn velocity_dim(&self) -> usize {
        self.chain.velocity_dim()
    }

    /// Length of the state `x = (u, theta)` (2N + 1).
    pub fn state_dim(&self) -> usize {
        2 * self.links() + 1
    }

    /// A workspace sized for this chain.
    pub fn workspace(&self) -> Workspace {
        Workspace::new(self.links())
    }

    /// Links in outward order from the root (the root itself excluded): the first branch
    /// `r + 1 .. N`, then the second `r - 1 down to 0`.
    fn outward(&self) -> impl Iterator<Item = usize> + use<> {
        let (n, r) = (self.links(), self.chain.reference());
        (r + 1..n).chain((0..r).rev())
    }

    /// The outward sweep: rotations, headings and body velocities `V_i` of every link, from a
    /// state `x = (u, theta)`.
    fn velocities(&self, x: &[f64], ws: &mut Workspace) {
        let arm = self.chain.arm();
        let r = self.chain.reference();
        let nv = self.velocity_dim();
        let (u, theta) = x.split_at(nv);
        ws.rot[r] = [0.0, 1.0];
        ws.heading[r] = [0.0, 1.0];
        ws.vel[r] = [u[0], u[1], u[2]];
        for i in self.outward() {
            let (p, j, sigma) = parent(i, r);
            let (s, c) = (sigma * theta[j]).sin_cos();
            ws.rot[i] = [s, c];
            let [sp, cp] = ws.heading[p];
            ws.heading[i] = [sp * c + cp * s, cp * c - sp * s];
            let x_i = transform(sigma, arm, [s, c]);
            let qd = u[3 + j];
            let vp = apply(&x_i, ws.vel[p]);
            ws.vel[i] = [vp[0] + sigma * qd, vp[1], vp[2] + arm * qd];
        }
    }

    /// Kinetic energy `T = 1/2 sum_i V_i^T diag(J, m1, m2) V_i` of a state `x = (u, theta)`.
    pub fn kinetic_energy(&self, x: &[f64], ws: &mut Workspace) -> f64 {
        self.velocities(x, ws);
        let Inertia { m1, m2, j } = self.inertia;
        0.5 * ws
            .vel
            .iter()
            .map(|v| j * v[0] * v[0] + m1 * v[1] * v[1] + m2 * v[2] * v[2])
            .sum::<f64>()
    }

    /// Spring energy `V = 1/2 sum k_j theta_j^2`.
    pub fn potential_energy(&self, x: &[f64]) -> f64 {
        let theta = &x[self.velocity_dim()..];
        0.5 * self
            .k
            .iter()
            .zip(theta)
            .map(|(k, t)| k * t * t)
            .sum::<f64>()
    }

    /// Total linear momentum `P` of bodies plus fluid in the reference link's frame: the sum of
    /// each link's `(m1 u_i, m2 w_i)` turned by its relative heading `phi_i` (equal to
    /// `(dT/dv_x, dT/dv_y)`, the `P` of [`crate::dynamics::Dynamics::linear_momentum`]).
    pub fn linear_momentum(&self, x: &[f64], ws: &mut Workspace) -> [f64; 2] {
        self.velocities(x, ws);
        let Inertia { m1, m2, .. } = self.inertia;
        let mut p = [0.0, 0.0];
        for (v, &[s, c]) in ws.vel.iter().zip(&ws.heading) {
            let (px, py) = (m1 * v[1], m2 * v[2]);
            p[0] += c * px - s * py;
            p[1] += s * px + c * py;
        }
        p
    }

    /// The right-hand side `x_dot = f(x)` of the reduced equations of motion, the same function
    /// as [`crate::dynamics::Dynamics::rhs`], in `O(N)` operations and without allocating.
    ///
    /// Fails only if an articulated inertia is not positive definite (a non-finite state).
    pub fn rhs(&self, x: &[f64], x_dot: &mut [f64], ws: &mut Workspace) -> Result<()> {
        let arm = self.chain.arm();
        let singular = Error::Singular {
            what: "an articulated inertia",
        };
        let r = self.chain.reference();
        let nv = self.velocity_dim();
        let Inertia { m1, m2, j: jj } = self.inertia;
        let inertia: M3 = [[jj, 0.0, 0.0], [0.0, m1, 0.0], [0.0, 0.0, m2]];
        let iv = |v: V3| [jj * v[0], m1 * v[1], m2 * v[2]];
        // Sweep 1: velocities, then velocity-product accelerations and bias forces.
        self.velocities(x, ws);
        let (u, theta) = x.split_at(nv);
        for i in 0..self.links() {
            ws.ia[i] = inertia;
            ws.pa[i] = force_cross(ws.vel[i], iv(ws.vel[i]));
        }
        for i in self.outward() {
            let (_, jn, sigma) = parent(i, r);
            let qd = u[3 + jn];
            ws.bias[i] = motion_cross(ws.vel[i], [sigma * qd, 0.0, arm * qd]);
        }
        // Sweep 2: articulated inertias and bias forces, tips to root.
        let n = self.links();
        let sweep2 = |i: usize, ws: &mut Workspace| -> Result<()> {
            let (p, jn, sigma) = parent(i, r);
            let s_i: V3 = [sigma, 0.0, arm];
            let ia = ws.ia[i];
            let uv = mat_vec(&ia, s_i);
            let d = dot(s_i, uv);
            if d.is_nan() || d <= 0.0 {
                return Err(singular.clone());
            }
            let dinv = 1.0 / d;
            let utau = -self.k[jn] * theta[jn] - dot(s_i, ws.pa[i]);
            let mut iaa = ia;
            for (row, &ur) in iaa.iter_mut().zip(&uv) {
                for (e, &uc) in row.iter_mut().zip(&uv) {
                    *e -= ur * uc * dinv;
                }
            }
            let ic = mat_vec(&iaa, ws.bias[i]);
            let pa = [
                ws.pa[i][0] + ic[0] + uv[0] * utau * dinv,
                ws.pa[i][1] + ic[1] + uv[1] * utau * dinv,
                ws.pa[i][2] + ic[2] + uv[2] * utau * dinv,
            ];
            let x_i = transform(sigma, arm, ws.rot[i]);
            let mut acc = ws.ia[p];
            add_congruence(&mut acc, &x_i, &iaa);
            ws.ia[p] = acc;
            let f = apply_transpose(&x_i, pa);
            for (e, fv) in ws.pa[p].iter_mut().zip(f) {
                *e += fv;
            }
            ws.uvec[i] = uv;
            ws.dinv[i] = dinv;
            ws.utau[i] = utau;
            Ok(())
        };
        for i in (r + 1..n).rev() {
            sweep2(i, ws)?;
        }
        for i in 0..r {
            sweep2(i, ws)?;
        }
        // Sweep 3: the root's acceleration, then every joint's, outward.
        let pr = ws.pa[r];
        let ar = solve_spd(&ws.ia[r], [-pr[0], -pr[1], -pr[2]]).ok_or(singular.clone())?;
        ws.acc[r] = ar;
        x_dot[..3].copy_from_slice(&ar);
        for i in self.outward() {
            let (p, jn, sigma) = parent(i, r);
            let x_i = transform(sigma, arm, ws.rot[i]);
            let ap = apply(&x_i, ws.acc[p]);
            let a1 = [
                ap[0] + ws.bias[i][0],
                ap[1] + ws.bias[i][1],
                ap[2] + ws.bias[i][2],
            ];
            let qdd = (ws.utau[i] - dot(ws.uvec[i], a1)) * ws.dinv[i];
            ws.acc[i] = [a1[0] + sigma * qdd, a1[1], a1[2] + arm * qdd];
            x_dot[3 + jn] = qdd;
        }
        x_dot[nv..].copy_from_slice(&u[3..]);
        if x_dot[..nv].iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(singular)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Dynamics;

    #[test]
    fn single_ellipse_is_kirchhoff() {
        let model = Model::uniform(1, 0.3, 0.0).unwrap();
        let a = Articulated::with_default_reference(&model);
        let Inertia { m1, m2, j } = model.inertia();
        let x = [0.2, 1.1, -0.4];
        let mut f = [0.0; 3];
        a.rhs(&x, &mut f, &mut a.workspace()).unwrap();
        assert!((f[0] - (m1 - m2) * x[1] * x[2] / j).abs() < 1e-14);
        assert!((f[1] - m2 * x[0] * x[2] / m1).abs() < 1e-14);
        assert!((f[2] + m1 * x[1] * x[0] / m2).abs() < 1e-14);
    }

    #[test]
    fn agrees_with_the_dense_oracle_on_a_bent_chain() {
        let model = Model::new(
            5,
            0.25,
            Some(crate::Stiffness::PerJoint(vec![0.3, 1.2, 0.0, 4.0])),
        )
        .unwrap();
        let x = [0.3, 0.9, -0.2, 0.5, -0.7, 0.25, 1.1, 0.4, -0.3, 0.8, 2.0];
        for r in 0..5 {
            let dense = Dynamics::new(&model, r).unwrap();
            let fast = Articulated::new(&model, r).unwrap();
            let mut ws = fast.workspace();
            let (mut f1, mut f2) = ([0.0; 11], [0.0; 11]);
            dense.rhs(&x, &mut f1).unwrap();
            fast.rhs(&x, &mut f2, &mut ws).unwrap();
            for (a, b) in f1.iter().zip(&f2) {
                assert!((a - b).abs() < 1e-12, "r = {r}: {f1:?} vs {f2:?}");
            }
            let e = fast.kinetic_energy(&x, &mut ws);
            assert!((e - dense.kinetic_energy(&x)).abs() < 1e-13);
            let p = fast.linear_momentum(&x, &mut ws);
            let q = dense.linear_momentum(&x);
            assert!((p[0] - q[0]).abs() < 1e-13 && (p[1] - q[1]).abs() < 1e-13);
        }
    }
}
