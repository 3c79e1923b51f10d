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

/// `(sin x, cos x)` of a joint's turn. In WebAssembly, `libm::sincos`: one range check and
/// both of musl's kernels, the same values as the `sin` and `cos` that the standard library
/// takes from its own copy of musl's there, for one call instead of two; natively the
/// platform's [`f64::sin_cos`].
#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(target_arch = "wasm32")]
    {
        libm::sincos(x)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        x.sin_cos()
    }
}

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];
/// A symmetric 3 x 3 matrix by its upper triangle `(m00, m01, m02, m11, m12, m22)`.
type Sym = [f64; 6];

/// The equations of motion of a decoupled model by the articulated-body algorithm.
#[derive(Debug, Clone)]
pub struct Articulated {
    chain: Chain,
    inertia: Inertia,
    k: Vec<f64>,
}

/// What the sweeps of one evaluation keep of link `i` for the next sweep.
#[derive(Debug, Clone, Copy, Default)]
struct LinkTerms {
    /// `(sin beta_i, cos beta_i)` of its turn from its parent.
    rot: [f64; 2],
    /// The velocity-product acceleration `c_i` (sweep 1).
    bias: V3,
    /// The bias force `p^A_i`, first of the link alone (sweep 1), then articulated (sweep 2).
    pa: V3,
    /// `U_i = I^A_i S_i`, `1 / D_i` and `u_i` (sweep 2).
    u: V3,
    dinv: f64,
    utau: f64,
}

/// Storage of one evaluation, reused from one to the next (one per running integrator).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// `(sin beta_i, cos beta_i)` of each link's turn from its parent (root: `(0, 1)`).
    rot: Vec<[f64; 2]>,
    /// `(sin phi_i, cos phi_i)` of each link's heading relative to the root.
    heading: Vec<[f64; 2]>,
    vel: Vec<V3>,
    terms: Vec<LinkTerms>,
}

impl Workspace {
    /// Storage for a chain of `links` links.
    pub fn new(links: usize) -> Self {
        Workspace {
            rot: vec![[0.0, 1.0]; links],
            heading: vec![[0.0, 1.0]; links],
            vel: vec![[0.0; 3]; links],
            terms: vec![LinkTerms::default(); links],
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
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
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

/// `X^T m X` for a symmetric `m`, in closed form. With `X = [[1, 0], [t, R]]` (`t =
/// sigma a (s, 1 + c)`, `R` the rotation block), `m = [[m00, m0^T], [m0, M]]` and
/// `w = m0 + M t`:
///
/// ```text
/// X^T m X = [[m00 + t . (m0 + w), (R^T w)^T], [R^T w, R^T M R]],
/// ```
///
/// and `R^T M R` by the double angle (`C = c^2 - s^2`, `S = 2 s c`): with
/// `h = (M00 + M11) / 2`, `e = (M00 - M11) / 2`, `q = M01`, its entries are
/// `h + e C - q S`, `e S + q C`, `h - e C + q S`.
#[inline]
fn congruence(sigma: f64, arm: f64, [s, c]: [f64; 2], m: &Sym) -> Sym {
    let sa = sigma * arm;
    let (t0, t1) = (sa * s, sa * (1.0 + c));
    let [m00, m01, m02, m11, m12, m22] = *m;
    let w0 = m01 + m11 * t0 + m12 * t1;
    let w1 = m02 + m12 * t0 + m22 * t1;
    let (c2, s2) = (c * c - s * s, 2.0 * s * c);
    let (h, e) = (0.5 * (m11 + m22), 0.5 * (m11 - m22));
    let (ec, es, qc, qs) = (e * c2, e * s2, m12 * c2, m12 * s2);
    [
        m00 + t0 * (m01 + w0) + t1 * (m02 + w1),
        c * w0 - s * w1,
        s * w0 + c * w1,
        h + ec - qs,
        es + qc,
        h - ec + qs,
    ]
}

/// Solves `m y = b` for a symmetric positive definite 3 x 3 `m` (Cholesky).
fn solve_spd(m: &Sym, b: V3) -> Option<V3> {
    let [m00, m01, m02, m11, m12, m22] = *m;
    let l00 = m00.sqrt();
    let l10 = m01 / l00;
    let l20 = m02 / l00;
    let l11 = (m11 - l10 * l10).sqrt();
    let l21 = (m12 - l20 * l10) / l11;
    let l22 = (m22 - l20 * l20 - l21 * l21).sqrt();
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

    /// A workspace sized for this chain.
    pub fn workspace(&self) -> Workspace {
        Workspace::new(self.chain.links())
    }

    /// Links in outward order from the root (the root itself excluded): the first branch
    /// `r + 1 .. N`, then the second `r - 1 down to 0`.
    fn outward(&self) -> impl Iterator<Item = usize> + use<> {
        let (n, r) = (self.chain.links(), self.chain.reference());
        (r + 1..n).chain((0..r).rev())
    }

    /// The outward sweep: rotations, headings and body velocities `V_i` of every link, from a
    /// state `x = (u, theta)`.
    fn velocities(&self, x: &[f64], ws: &mut Workspace) {
        let arm = self.chain.arm();
        let r = self.chain.reference();
        let nv = self.chain.velocity_dim();
        let (u, theta) = x.split_at(nv);
        ws.rot[r] = [0.0, 1.0];
        ws.heading[r] = [0.0, 1.0];
        ws.vel[r] = [u[0], u[1], u[2]];
        for i in self.outward() {
            let (p, j, sigma) = parent(i, r);
            let (s, c) = sin_cos(sigma * theta[j]);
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
        let theta = &x[self.chain.velocity_dim()..];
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
    /// Each link has at most one child except the root, so the inward sweep carries the
    /// child's articulated inertia and bias force to its parent in registers rather than in
    /// per-link storage, and the articulated inertias are kept by their six distinct entries
    /// (`Sym`, updated by the closed-form congruence of `congruence`).
    ///
    /// Fails only if an articulated inertia is not positive definite (a non-finite state).
    pub fn rhs(&self, x: &[f64], x_dot: &mut [f64], ws: &mut Workspace) -> Result<()> {
        let singular = || Error::Singular {
            what: "an articulated inertia",
        };
        let arm = self.chain.arm();
        let (n, r) = (self.chain.links(), self.chain.reference());
        let nv = self.chain.velocity_dim();
        let (u, theta) = x.split_at(nv);
        let (qd, theta) = (&u[3..3 + n - 1], &theta[..n - 1]);
        let k = &self.k[..n - 1];
        let inertia = &self.inertia;
        let terms = &mut ws.terms[..n];
        // Sweep 1, outward along each branch: velocities (carried), c_i and p_i. Link i > r
        // hangs from joint i - 1 (sigma = 1), link i < r from joint i (sigma = -1).
        let root_v = [u[0], u[1], u[2]];
        terms[r].pa = alone(inertia, root_v);
        let mut v = root_v;
        for i in r + 1..n {
            v = outward_link(&mut terms[i], arm, inertia, 1.0, theta[i - 1], qd[i - 1], v);
        }
        let mut v = root_v;
        for i in (0..r).rev() {
            v = outward_link(&mut terms[i], arm, inertia, -1.0, theta[i], qd[i], v);
        }
        // Sweep 2, tips to root: I^A_i = I + (the child's share), and its share of the parent.
        let mut first = ([0.0; 6], [0.0; 3]);
        for i in (r + 1..n).rev() {
            first = inward_link(
                &mut terms[i],
                arm,
                inertia,
                1.0,
                k[i - 1] * theta[i - 1],
                first,
            )
            .ok_or_else(singular)?;
        }
        let mut second = ([0.0; 6], [0.0; 3]);
        for i in 0..r {
            second = inward_link(&mut terms[i], arm, inertia, -1.0, k[i] * theta[i], second)
                .ok_or_else(singular)?;
        }
        // Sweep 3: the root's acceleration, then every joint's, outward.
        let own = own_inertia(inertia);
        let ia_r: Sym = std::array::from_fn(|e| own[e] + first.0[e] + second.0[e]);
        let pr = terms[r].pa;
        let pr: V3 = std::array::from_fn(|e| pr[e] + first.1[e] + second.1[e]);
        let ar = solve_spd(&ia_r, [-pr[0], -pr[1], -pr[2]]).ok_or_else(singular)?;
        x_dot[..3].copy_from_slice(&ar);
        let (qdd, rest) = x_dot[3..].split_at_mut(n - 1);
        let mut a = ar;
        for i in r + 1..n {
            (a, qdd[i - 1]) = accelerate_link(&terms[i], arm, 1.0, a);
        }
        let mut a = ar;
        for i in (0..r).rev() {
            (a, qdd[i]) = accelerate_link(&terms[i], arm, -1.0, a);
        }
        rest.copy_from_slice(qd);
        if x_dot[..nv].iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(singular())
        }
    }
}

/// `diag(J, m1, m2)` as a [`Sym`].
#[inline(always)]
fn own_inertia(i: &Inertia) -> Sym {
    [i.j, 0.0, 0.0, i.m1, 0.0, i.m2]
}

/// The bias force of a link alone, `V x_f (I V)`.
#[inline(always)]
fn alone(i: &Inertia, v: V3) -> V3 {
    [
        (i.m2 - i.m1) * v[1] * v[2],
        -i.m2 * v[0] * v[2],
        i.m1 * v[0] * v[1],
    ]
}

/// Sweep 1 at one link: its turn `beta = sigma theta`, its velocity `V = X V_p + S theta_dot`
/// (returned), its velocity-product acceleration `c = V x_m S theta_dot` and its own bias
/// force, with `S = (sigma, 0, a)`.
#[inline(always)]
fn outward_link(
    t: &mut LinkTerms,
    arm: f64,
    inertia: &Inertia,
    sigma: f64,
    theta: f64,
    qd: f64,
    vp: V3,
) -> V3 {
    let (s, c) = sin_cos(sigma * theta);
    let sa = sigma * arm;
    let v = [
        vp[0] + sigma * qd,
        sa * s * vp[0] + c * vp[1] + s * vp[2],
        sa * (1.0 + c) * vp[0] - s * vp[1] + c * vp[2] + arm * qd,
    ];
    t.rot = [s, c];
    let (sq, aq) = (sigma * qd, arm * qd);
    t.bias = [0.0, -v[0] * aq + v[2] * sq, v[0] * 0.0 - v[1] * sq];
    t.pa = alone(inertia, v);
    v
}

/// Sweep 2 at one link, given its child's share `carry` of its articulated inertia and bias
/// force and its spring moment `k theta`: `U`, `1 / D` and `u` kept, and this link's share
/// `(X^T I^a X, X^T p^a)` of its parent returned; `None` if `D` is not positive.
#[inline(always)]
fn inward_link(
    t: &mut LinkTerms,
    arm: f64,
    inertia: &Inertia,
    sigma: f64,
    spring: f64,
    carry: (Sym, V3),
) -> Option<(Sym, V3)> {
    let (ci, fc) = carry;
    let own = own_inertia(inertia);
    let [a00, a01, a02, a11, a12, a22]: Sym = std::array::from_fn(|e| own[e] + ci[e]);
    let pa: V3 = std::array::from_fn(|e| t.pa[e] + fc[e]);
    // U = I^A S, S = (sigma, 0, a).
    let uv = [
        sigma * a00 + arm * a02,
        sigma * a01 + arm * a12,
        sigma * a02 + arm * a22,
    ];
    let d = sigma * uv[0] + arm * uv[2];
    if d.is_nan() || d <= 0.0 {
        return None;
    }
    let dinv = 1.0 / d;
    let utau = -spring - (sigma * pa[0] + arm * pa[2]);
    let (w0, w1, w2) = (uv[0] * dinv, uv[1] * dinv, uv[2] * dinv);
    let iaa: Sym = [
        a00 - uv[0] * w0,
        a01 - uv[0] * w1,
        a02 - uv[0] * w2,
        a11 - uv[1] * w1,
        a12 - uv[1] * w2,
        a22 - uv[2] * w2,
    ];
    // I^a c with c_0 = 0.
    let [_, c1, c2] = t.bias;
    let pa = [
        pa[0] + (iaa[1] * c1 + iaa[2] * c2) + w0 * utau,
        pa[1] + (iaa[3] * c1 + iaa[4] * c2) + w1 * utau,
        pa[2] + (iaa[4] * c1 + iaa[5] * c2) + w2 * utau,
    ];
    t.u = uv;
    t.dinv = dinv;
    t.utau = utau;
    let x_i = transform(sigma, arm, t.rot);
    Some((
        congruence(sigma, arm, t.rot, &iaa),
        apply_transpose(&x_i, pa),
    ))
}

/// Sweep 3 at one link: from the parent's acceleration, the joint's `theta_ddot` and the
/// link's acceleration `a = X a_p + c + S theta_ddot`.
#[inline(always)]
fn accelerate_link(t: &LinkTerms, arm: f64, sigma: f64, a_p: V3) -> (V3, f64) {
    let x_i = transform(sigma, arm, t.rot);
    let ap = apply(&x_i, a_p);
    let a1 = [ap[0] + t.bias[0], ap[1] + t.bias[1], ap[2] + t.bias[2]];
    let q = (t.utau - dot(t.u, a1)) * t.dinv;
    ([a1[0] + sigma * q, a1[1], a1[2] + arm * q], q)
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
