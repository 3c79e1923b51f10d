//! The linearised chain in link coordinates: a banded pencil whose shifted solves and
//! determinants are those of the reduced Jacobian `A'`, in `O(N)` per shift.
//!
//! # Why link coordinates
//! In the joint coordinates of [`crate::linearize`] the locked mass matrix `M0 = T^T D T` is
//! dense (`T` the cumulative kinematics of the chain), and so is the quadratic pencil of
//! [`crate::pencil::QuadraticPencil`]: one shifted solve costs an `(N + 1)`-square complex LU.
//! In maximal (link) coordinates every link carries its own velocity, the added mass is
//! decoupled link by link, the springs act between neighbours and so do the hinge
//! constraints: the same linear system is banded, and a banded LU with partial pivoting
//! factorises it in `O(N)`.
//!
//! # The linearised equations of one link
//! Link `i` (0-based, `N` links, joint `j` between links `j` and `j + 1`) has the body velocity
//! `(omega_i, u_i, w_i)` (angular, along and across its major axis) and the impulse
//! `(J omega_i, m1 u_i, m2 w_i)` of body plus decoupled added mass. Kirchhoff's equations in
//! its own frame, with the hinge force `F` and torque `tau` on it,
//!
//! ```text
//! m1 u_dot - m2 w omega = F_1,   m2 w_dot + m1 u omega = F_2,   J omega_dot = (m1 - m2) u w + tau,
//! ```
//!
//! linearised at steady swimming (`u = 1`, `w = omega = 0` for every link, straight chain; no
//! force acts there, so the hinge forces are first order and the rotation between the links'
//! frames changes them only at second order) give, with `Lambda_j` the lateral force that
//! link `j + 1` exerts on link `j` at their hinge (and `-Lambda_j` on link `j + 1`), at the
//! distance `a` (the arm, `a = 1 + gap / 2`) ahead of link `j`'s centre and behind link
//! `j + 1`'s, and the springs' torques `k_j theta_j` on link `j` and `-k_j theta_j` on link
//! `j + 1`:
//!
//! ```text
//! lateral_i:    m2 w_dot_i + m1 omega_i = Lambda_i - Lambda_(i-1)
//! rotation_i:   J omega_dot_i - (m1 - m2) w_i = a (Lambda_i + Lambda_(i-1))
//!                                               + k_i theta_i - k_(i-1) theta_(i-1)
//! ```
//!
//! (terms of a joint that does not exist, `i - 1 < 0` or `i > N - 2`, are absent). The
//! along-axis velocities decouple (`u_i = u_(i+1)`, `sum m1 u_dot_i = 0`): that is the structural
//! zero that [`crate::stability::reduce`] removes with `v_x`. With `y_i` the lateral position of
//! link `i`'s centre and `phi_i` its heading, `y_dot_i = phi_i + w_i` to first order, and the
//! hinge `y_j + a phi_j = y_(j+1) - a phi_(j+1)` differentiated is
//!
//! ```text
//! constraint_j: w_(j+1) - w_j - a (omega_j + omega_(j+1)) + theta_j = 0,  theta_j = phi_(j+1) - phi_j
//! angle_j:      theta_dot_j = omega_(j+1) - omega_j
//! ```
//!
//! (the linearisation of [`crate::kinematics`]' transfer `c_(i+1) = c_i + a Omega_i e_perp(phi_i)
//! + a Omega_(i+1) e_perp(phi_(i+1))` with `w_i = c_i . e_perp(phi_i)`). A single ellipse gives
//! `lambda^2 = m1 (m2 - m1) / (m2 J)`, the paper's growth rate.
//!
//! In matrix form, `V = (w_0, omega_0, w_1, omega_1, ..)` (`2N`), `theta` and `Lambda` (`N - 1`
//! each), `Mb = diag(m2, J, m2, J, ..)`:
//!
//! ```text
//! Mb V_dot + C V + K theta + G^T Lambda = 0,    G V + theta = 0,    theta_dot = S V,
//! ```
//!
//! `G` the constraint rows above, `C` the gyroscopic `m1` and `-(m1 - m2)` entries of each link,
//! `K` the springs, `S` the joint-rate rows (the hinge forces are `-G^T Lambda`: they do no work
//! on velocities that keep the hinges together).
//!
//! # The reduced coordinates and the shifted solve
//! The reduced state of [`crate::stability::reduce`] is `x = (Omega, v_y, s, theta)`: the
//! reference link `r`'s `(omega_r, w_r)`, the joint rates `s_j` and the joint angles. The link
//! velocities are a linear image of it, `V = Kin x`: `omega_r = Omega`,
//! `omega_(j+1) = omega_j + s_j` outwards from `r`, `w_r = v_y` and `w_(j+1) = w_j + a (omega_j +
//! omega_(j+1)) - theta_j` (the constraint). `(A' - lambda I) x = r` says that the
//! derivative of `x` along the flow is `x_dot = lambda x + r`; the link accelerations are
//! `Kin x_dot` (with `theta_dot = s` in place of `theta`), so `V_dot = lambda V + rho` with
//! `rho = Kin r`:
//!
//! ```text
//! rho_omega_r = r_Omega,   rho_omega_(j+1) = rho_omega_j + r_s_j,
//! rho_w_r     = r_vy,      rho_w_(j+1)     = rho_w_j + a (rho_omega_j + rho_omega_(j+1))
//!                                            - r_theta_j
//! ```
//!
//! (outwards from `r`, each step inverted towards link 0), and the angle rows `theta_dot_j =
//! lambda theta_j + r_theta_j = s_j`. So `y = (V, theta, Lambda)` solves the banded system
//!
//! ```text
//! B(lambda) y = f,   B(lambda) = [ lambda Mb + C   K         G^T ]      f = [ -Mb rho ]
//!                                [ G               I         0   ]          [ 0       ]
//!                                [ S               -lambda I 0   ]          [ r_theta ]
//! ```
//!
//! and `x = (omega_r, w_r, omega_(j+1) - omega_j, theta)`. (The angle rows make the joint rates
//! equal to `lambda theta_j + r_theta_j` too, but for a far shift `theta_j ~ -r_theta_j /
//! lambda` and that sum cancels: it loses `eps |lambda|` relative, 1e-9 at `|lambda| = 1e7`,
//! where the differences of the link rates stay at rounding.) Unknowns and equations are
//! interleaved link by link, `(w_i, omega_i, theta_i, Lambda_i)` and `(lateral_i, rotation_i,
//! constraint_i, angle_i)`: `B` has 3 sub- and 3 superdiagonals (size `4N - 2`), and its LU
//! with partial pivoting (LAPACK's `gbtf2`/`gbtrs`, `BandLu`) 3 sub- and 6 superdiagonals: at
//! most 18 complex multiply-adds a column, ~70 N in all, against `(N + 1)^3 / 3` for the dense
//! pencil. `B` depends on neither the reference link nor anything but `m1, m2, J, a, k`: only
//! `rho` does.
//!
//! # The determinant
//! The constraint rows give `theta = -G V`: the column operation `V -> V - theta G` (of
//! determinant one) and two row operations clear them, so `det B = det Q` with
//! `Q = [[lambda Mb + C - K G, G^T], [S + lambda G, 0]]`. With the constant KKT matrix
//! `Kkt = [[Mb, G^T], [G, 0]]` (invertible: `Mb > 0` and `G` has full rank), `Q = Kkt Y`,
//! `Y = [[lambda I + Y11, 0], [Y21, I]]`, where `Kkt (Y11; Y21) = (C - K G; S)`. That is the
//! accelerations' system of the constrained chain, `V_dot = -Y11 V` (from
//! `G V_dot = -theta_dot = -S V`), so `-Y11` is the Jacobian in link velocities, similar to
//! `A'`, and
//!
//! ```text
//! det(A' - lambda I) = det(lambda I - A') = det B(lambda) / det Kkt     (2N even).
//! ```
//!
//! Interleaving rows and columns by the same permutation leaves both determinants unchanged.
//! `det Kkt` (size `3N - 1`, interleaved `(w_i, omega_i, Lambda_i)`) is factorised once.

use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::params::Inertia;
use nalgebra::{ComplexField, DVector};

/// The linearised chain of decoupled links in link coordinates (module docs): shifted solves
/// `(A' - lambda I)^-1 r` and `det(A' - lambda I)` of the reduced Jacobian `A'` (reference link
/// `r`, the structural zero removed) by one banded factorisation of size `4N - 2`.
#[derive(Debug, Clone)]
pub struct LinkPencil {
    /// The number of links `N`.
    links: usize,
    /// The reference link `r` of the reduced coordinates.
    reference: usize,
    /// Mass along the major axis (body plus added), `m1`.
    m1: f64,
    /// Mass across it, `m2`.
    m2: f64,
    /// Moment of inertia, `J`.
    inertia: f64,
    /// Centre-to-hinge distance `a`.
    arm: f64,
    /// The joint stiffnesses `k_j`.
    stiffness: Vec<f64>,
    /// `det Kkt` (module docs) as a mantissa and a power of two.
    kkt_det: (f64, i32),
}

impl LinkPencil {
    /// The pencil of `links` links of inertia `inertia` (body plus decoupled added mass),
    /// hinges `arm` from each centre, joint stiffnesses `stiffness` (`links - 1` of them) and
    /// reduced coordinates on link `reference`. Refused for non-finite or non-positive
    /// masses or arm, a reference that is no link, or the wrong number of stiffnesses.
    pub fn new(
        links: usize,
        reference: usize,
        inertia: Inertia,
        arm: f64,
        stiffness: &[f64],
    ) -> Result<Self> {
        let Inertia { m1, m2, j } = inertia;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if links == 0
            || reference >= links
            || stiffness.len() != links - 1
            || !stiffness.iter().all(|k| k.is_finite())
            || ![m1, m2, j, arm].into_iter().all(positive)
        {
            return Err(Error::Singular {
                what: "the chain in link coordinates (its inertia, arm or stiffness)",
            });
        }
        let mut pencil = LinkPencil {
            links,
            reference,
            m1,
            m2,
            inertia: j,
            arm,
            stiffness: stiffness.to_vec(),
            kkt_det: (1.0, 0),
        };
        let kkt = pencil.kkt();
        if !kkt.is_invertible() {
            return Err(Error::Singular {
                what: "the constraint matrix of the chain in link coordinates",
            });
        }
        pencil.kkt_det = kkt.scaled_determinant();
        Ok(pencil)
    }

    /// The pencil of `dynamics` at its own stiffness and reference link, or `None` for the
    /// coupled added mass (whose links are not decoupled).
    pub fn of_dynamics(dynamics: &Dynamics) -> Option<Self> {
        if dynamics.coupled_added_mass().is_some() {
            return None;
        }
        let chain = dynamics.chain();
        Self::new(
            chain.links(),
            chain.reference(),
            dynamics.inertia(),
            chain.arm(),
            dynamics.stiffness(),
        )
        .ok()
    }

    /// The size `2N` of the reduced Jacobian `A'`.
    pub fn dim(&self) -> usize {
        2 * self.links
    }

    /// The joint stiffnesses `k_j`.
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }

    /// Sets joint `j`'s stiffness to `k(j)` for every joint (no check: `k` must be finite).
    pub(crate) fn set_stiffness(&mut self, k: impl Fn(usize) -> f64) {
        for (j, v) in self.stiffness.iter_mut().enumerate() {
            *v = k(j);
        }
    }

    /// `Kkt = [[Mb, G^T], [G, 0]]` interleaved link by link (module docs), factorised.
    fn kkt(&self) -> BandLu<f64> {
        let (n, a) = (self.links, self.arm);
        let mut lu = BandLu::zeros(3 * n - 1, 2, 2);
        for i in 0..n {
            let (w, om) = (3 * i, 3 * i + 1);
            lu.set(w, w, self.m2);
            lu.set(om, om, self.inertia);
            if i + 1 < n {
                let lam = 3 * i + 2;
                lu.set(w, lam, -1.0);
                lu.set(om, lam, -a);
                lu.set(lam, w, -1.0);
                lu.set(lam, om, -a);
                lu.set(lam, w + 3, 1.0);
                lu.set(lam, om + 3, -a);
            }
            if i > 0 {
                let lam = 3 * i - 1;
                lu.set(w, lam, 1.0);
                lu.set(om, lam, -a);
            }
        }
        lu.factor();
        lu
    }

    /// `B(lambda)` interleaved link by link (module docs), factorised.
    fn banded<T>(&self, lambda: T) -> BandLu<T>
    where
        T: ComplexField<RealField = f64> + Copy,
    {
        let (n, a) = (self.links, self.arm);
        let re = T::from_real;
        let mut lu = BandLu::zeros(4 * n - 2, 3, 3);
        for i in 0..n {
            let (w, om) = (4 * i, 4 * i + 1);
            // lateral_i and rotation_i.
            lu.set(w, w, lambda.scale(self.m2));
            lu.set(w, om, re(self.m1));
            lu.set(om, om, lambda.scale(self.inertia));
            lu.set(om, w, re(self.m2 - self.m1));
            if i + 1 < n {
                let (th, lam) = (4 * i + 2, 4 * i + 3);
                let k = self.stiffness[i];
                lu.set(w, lam, re(-1.0));
                lu.set(om, lam, re(-a));
                lu.set(om, th, re(-k));
                // constraint_i.
                lu.set(th, w, re(-1.0));
                lu.set(th, om, re(-a));
                lu.set(th, th, T::one());
                lu.set(th, w + 4, T::one());
                lu.set(th, om + 4, re(-a));
                // angle_i.
                lu.set(lam, om, re(-1.0));
                lu.set(lam, om + 4, T::one());
                lu.set(lam, th, -lambda);
            }
            if i > 0 {
                let (th, lam) = (4 * i - 2, 4 * i - 1);
                lu.set(w, lam, T::one());
                lu.set(om, lam, re(-a));
                lu.set(om, th, re(self.stiffness[i - 1]));
            }
        }
        lu.factor();
        lu
    }

    /// Factorises `B(lambda)` for solves with `A' - lambda I` and its determinant.
    pub fn factor<T>(&self, lambda: T) -> LinkFactor<'_, T>
    where
        T: ComplexField<RealField = f64> + Copy,
    {
        LinkFactor {
            pencil: self,
            lambda,
            lu: self.banded(lambda),
        }
    }

    /// `det(A' - lambda I) = det B(lambda) / det Kkt` (module docs).
    pub fn determinant<T>(&self, lambda: T) -> T
    where
        T: ComplexField<RealField = f64> + Copy,
    {
        self.factor(lambda).determinant()
    }
}

/// The factorisation of `B(lambda)` at one shift: solves `(A' - lambda I) x = r` and gives
/// `det(A' - lambda I)`.
#[derive(Debug, Clone)]
pub struct LinkFactor<'a, T>
where
    T: ComplexField<RealField = f64> + Copy,
{
    pencil: &'a LinkPencil,
    lambda: T,
    lu: BandLu<T>,
}

impl<T> LinkFactor<'_, T>
where
    T: ComplexField<RealField = f64> + Copy,
{
    /// The shift `lambda`.
    pub fn shift(&self) -> T {
        self.lambda
    }

    /// Whether `B(lambda)` (and so `A' - lambda I`) is invertible in floating point.
    pub fn is_invertible(&self) -> bool {
        self.lu.is_invertible()
    }

    /// `x = (A' - lambda I)^-1 r` (`r` and `x` of length `2N`, ordered `(Omega, v_y, s, theta)`):
    /// `rho = Kin r`, `B(lambda) y = f`, `x` from `y` (module docs); `None` if `B(lambda)` is
    /// singular.
    pub fn solve(&self, r: &DVector<T>) -> Option<DVector<T>> {
        let p = self.pencil;
        let (n, m, rf, a) = (p.links, p.links - 1, p.reference, p.arm);
        debug_assert_eq!(r.len(), 2 * n);
        let (r_s, r_th) = (&r.as_slice()[2..2 + m], &r.as_slice()[2 + m..]);
        // rho = Kin r into the lateral and rotation rows of f, outwards from the reference.
        let mut f = vec![T::zero(); 4 * n - 2];
        let (mut rho_om, mut rho_w) = (r[0], r[1]);
        let put = |f: &mut [T], i: usize, om: T, w: T| {
            f[4 * i] = -w.scale(p.m2);
            f[4 * i + 1] = -om.scale(p.inertia);
        };
        put(&mut f, rf, rho_om, rho_w);
        for i in rf + 1..n {
            let om = rho_om + r_s[i - 1];
            rho_w = rho_w + (rho_om + om).scale(a) - r_th[i - 1];
            rho_om = om;
            put(&mut f, i, rho_om, rho_w);
        }
        let (mut rho_om, mut rho_w) = (r[0], r[1]);
        for i in (0..rf).rev() {
            let om = rho_om - r_s[i];
            rho_w = rho_w - (rho_om + om).scale(a) + r_th[i];
            rho_om = om;
            put(&mut f, i, rho_om, rho_w);
        }
        for (j, &rt) in r_th.iter().enumerate() {
            f[4 * j + 3] = rt;
        }
        if !self.lu.solve_in_place(&mut f) {
            return None;
        }
        let mut x = DVector::from_element(2 * n, T::zero());
        x[0] = f[4 * rf + 1];
        x[1] = f[4 * rf];
        for j in 0..m {
            x[2 + m + j] = f[4 * j + 2];
            x[2 + j] = f[4 * j + 5] - f[4 * j + 1];
        }
        Some(x)
    }

    /// `det(A' - lambda I) = det B(lambda) / det Kkt` (module docs).
    pub fn determinant(&self) -> T {
        let (d, e) = self.lu.scaled_determinant();
        let (dk, ek) = self.pencil.kkt_det;
        let ratio = d.unscale(dk);
        // 2^(e - ek) in two halves, so that neither overflows before the product.
        let shift = e - ek;
        let half = shift / 2;
        ratio.scale(2f64.powi(half)).scale(2f64.powi(shift - half))
    }
}

/// The most subdiagonals a [`BandLu`] takes (the link coordinates need 3).
const MAX_SUBDIAGONALS: usize = 4;

/// Powers of two beyond which [`BandLu::scaled_determinant`] renormalises its running product.
const DET_RESCALE: i32 = 256;

/// The LU factorisation with partial pivoting of a square band matrix (`kl` sub- and `ku`
/// superdiagonals), LAPACK's `gbtf2` and `gbtrs` (no transpose): column-major band storage
/// with `kl` extra superdiagonals for the fill-in of the row exchanges, pivots by the largest
/// `|re| + |im|` (LAPACK's `izamax`), `L` applied with its interchanges step by step.

#[derive(Debug, Clone)]
struct BandLu<T> {
    /// The order.
    n: usize,
    /// Sub- and superdiagonals of the matrix.
    kl: usize,
    ku: usize,
    /// `A[i][j]` at `ab[j * ld + kl + ku + i - j]`, `ld = 2 kl + ku + 1`.
    ab: Vec<T>,
    /// Row `j` was exchanged with row `pivots[j] >= j` at step `j`.
    pivots: Vec<usize>,
}

impl<T> BandLu<T>
where
    T: ComplexField<RealField = f64> + Copy,
{
    /// The zero band matrix of order `n` with `kl <= `[`MAX_SUBDIAGONALS`] sub- and `ku`
    /// superdiagonals.
    fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        assert!(kl <= MAX_SUBDIAGONALS, "{kl} subdiagonals");
        BandLu {
            n,
            kl,
            ku,
            ab: vec![T::zero(); n * (2 * kl + ku + 1)],
            pivots: (0..n).collect(),
        }
    }

    /// The leading dimension of the band storage.
    fn ld(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    /// `A[i][j] = v` (`j - ku <= i <= j + kl`), before [`BandLu::factor`].
    fn set(&mut self, i: usize, j: usize, v: T) {
        debug_assert!(
            i <= j + self.kl && j <= i + self.ku,
            "({i}, {j}) outside the band"
        );
        let ld = self.ld();
        self.ab[j * ld + self.kl + self.ku + i - j] = v;
    }

    /// Factorises in place (`gbtf2`); a zero pivot leaves its column as it is.
    fn factor(&mut self) {
        let (n, kl, ku, ld) = (self.n, self.kl, self.ku, self.ld());
        let kv = kl + ku;
        let ab = &mut self.ab;
        // The last column that the row exchanges so far have filled in.
        let mut ju = 0;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let col = j * ld + kv;
            let mut p = 0;
            let mut largest = ab[col].norm1();
            for i in 1..=km {
                let v = ab[col + i].norm1();
                if v > largest {
                    largest = v;
                    p = i;
                }
            }
            self.pivots[j] = j + p;
            if ab[col + p].is_zero() {
                continue;
            }
            ju = ju.max((j + ku + p).min(n - 1));
            if p != 0 {
                for c in j..=ju {
                    let at = c * ld + kv + j - c;
                    ab.swap(at, at + p);
                }
            }
            if km == 0 {
                continue;
            }
            let inv = T::one() / ab[col];
            for v in &mut ab[col + 1..=col + km] {
                *v *= inv;
            }
            // The multipliers, copied so that the updates below borrow nothing else.
            let mut l = [T::zero(); MAX_SUBDIAGONALS];
            l[..km].copy_from_slice(&ab[col + 1..=col + km]);
            for c in j + 1..=ju {
                let at = c * ld + kv + j - c;
                let u = ab[at];
                if u.is_zero() {
                    continue;
                }
                for (v, &li) in ab[at + 1..=at + km].iter_mut().zip(&l[..km]) {
                    *v -= li * u;
                }
            }
        }
    }

    /// Whether no pivot is zero.
    fn is_invertible(&self) -> bool {
        let (ld, kv) = (self.ld(), self.kl + self.ku);
        (0..self.n).all(|j| !self.ab[j * ld + kv].is_zero())
    }

    /// `b <- A^-1 b` (`gbtrs`); `false`, with `b` overwritten, if a pivot is zero.
    fn solve_in_place(&self, b: &mut [T]) -> bool {
        let (n, kl, ld) = (self.n, self.kl, self.ld());
        let kv = kl + self.ku;
        let ab = &self.ab;
        for (j, &p) in self.pivots.iter().enumerate() {
            if p != j {
                b.swap(j, p);
            }
            let km = kl.min(n - 1 - j);
            let c = b[j];
            if km == 0 || c.is_zero() {
                continue;
            }
            let col = j * ld + kv;
            for (v, &l) in b[j + 1..=j + km].iter_mut().zip(&ab[col + 1..=col + km]) {
                *v -= l * c;
            }
        }
        for j in (0..n).rev() {
            let col = &ab[j * ld..j * ld + kv + 1];
            let d = col[kv];
            if d.is_zero() {
                return false;
            }
            let c = b[j] / d;
            b[j] = c;
            // Rows `j - kv ..= j - 1` of column `j` are at `col[kv - (j - i)]`.
            let lo = j.saturating_sub(kv);
            for (v, &u) in b[lo..j].iter_mut().zip(&col[kv - (j - lo)..kv]) {
                *v -= u * c;
            }
        }
        true
    }

    /// The determinant as `d 2^e`: the product of the pivots, negated after an odd number of
    /// row exchanges, renormalised by powers of two as it goes so that long chains neither
    /// overflow nor underflow.
    fn scaled_determinant(&self) -> (T, i32) {
        let (ld, kv) = (self.ld(), self.kl + self.ku);
        let (big, small) = (2f64.powi(DET_RESCALE), 2f64.powi(-DET_RESCALE));
        let mut d = T::one();
        let mut e = 0;
        for j in 0..self.n {
            d *= self.ab[j * ld + kv];
            if self.pivots[j] != j {
                d = -d;
            }
            let size = d.norm1();
            if size > big {
                d = d.scale(small);
                e += DET_RESCALE;
            } else if size < small && size > 0.0 {
                d = d.scale(big);
                e -= DET_RESCALE;
            }
        }
        (d, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linearize::Linearization;
    use crate::params::{Model, Stiffness};
    use crate::stability;
    use nalgebra::{Complex, DMatrix};

    /// A deterministic pseudo-random sequence in `[0, 1)` (no dependency for a test).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The dense reduced Jacobian, the reduced `C` and `D`, and the link pencil.
    fn all(
        links: usize,
        b: f64,
        k: &[f64],
        reference: usize,
    ) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, LinkPencil) {
        let stiffness = (links > 1).then(|| Stiffness::PerJoint(k.to_vec()));
        let model = Model::new(links, b, stiffness).unwrap();
        let dynamics = Dynamics::new(&model, reference).unwrap();
        let lin = Linearization::at_equilibrium(&dynamics);
        let a = lin.jacobian().unwrap();
        (
            stability::reduce(&a),
            stability::reduce(&lin.c),
            stability::reduce(&lin.d),
            LinkPencil::of_dynamics(&dynamics).unwrap(),
        )
    }

    #[test]
    fn band_lu_solves_and_determinants_are_the_dense_ones() {
        // Random band matrices (several widths, real and complex, row exchanges forced by
        // small diagonals) against nalgebra's dense LU.
        let mut state = 3u64;
        for (n, kl, ku) in [
            (1, 0, 0),
            (5, 1, 2),
            (9, 3, 3),
            (40, 3, 3),
            (33, 2, 5),
            (17, 4, 1),
        ] {
            let mut band = BandLu::<Complex<f64>>::zeros(n, kl, ku);
            let mut dense = DMatrix::from_element(n, n, Complex::new(0.0, 0.0));
            for j in 0..n {
                for i in j.saturating_sub(ku)..(j + kl + 1).min(n) {
                    let mut v = Complex::new(uniform(&mut state) - 0.5, uniform(&mut state) - 0.5);
                    if i == j && j % 3 == 0 {
                        v *= 1e-9;
                    }
                    band.set(i, j, v);
                    dense[(i, j)] = v;
                }
            }
            band.factor();
            let b = DVector::from_fn(n, |i, _| Complex::new(1.0 + i as f64, -0.5));
            let mut x = b.as_slice().to_vec();
            assert!(band.solve_in_place(&mut x));
            let lu = dense.clone().lu();
            let want = lu.solve(&b).unwrap();
            let err = (DVector::from_vec(x) - &want).norm() / want.norm();
            assert!(err <= 1e-12, "n={n} kl={kl} ku={ku}: solve {err:e}");
            let (d, e) = band.scaled_determinant();
            let got = d.scale(2f64.powi(e));
            let dw = lu.determinant();
            assert!(
                (got - dw).norm() <= 1e-12 * dw.norm(),
                "n={n}: det {got} vs {dw}"
            );
        }
        // A singular one: a zero column.
        let mut band = BandLu::<f64>::zeros(4, 1, 1);
        for i in 0..4 {
            band.set(i, i, 1.0);
        }
        band.set(2, 2, 0.0);
        band.set(1, 2, 0.0);
        band.set(3, 2, 0.0);
        band.factor();
        assert!(!band.is_invertible());
        assert!(!band.solve_in_place(&mut [1.0; 4]));
    }

    #[test]
    fn solves_and_determinants_are_those_of_the_dense_pencil() {
        // Random complex and real shifts on the scale of the spectrum, N = 1..128, b across
        // the range, per-joint k and reference links (ends and middle), against the dense
        // quadratic pencil of `A'` and against the dense LU of the un-inverted linearisation
        // `(D' - lambda C') x = C' r` (`C'`, `D'` without `v_x`: no `M0^-1` in it).
        //
        // Where `A' - lambda I` is well conditioned the solves agree to 1e-12. All three routes
        // are backward stable, so in general they agree to the condition number
        // `kappa = |A' - lambda I|_F |(A' - lambda I)^-1|_F` times their backward errors: here
        // up to `kappa ~ 2e6` at N = 64, where the dense pencil and the dense `(C', D')` LU
        // differ from each other as much as from the banded solve. The backward error of the
        // banded solve in the `(C', D')` form is the certificate: it stays ~1e-15 for every N.
        let mut state = 5u64;
        let (mut worst_backward, mut worst_forward, mut worst_det): (f64, f64, f64) =
            (0.0, 0.0, 0.0);
        let mut well_conditioned = 0;
        for links in (1..=12usize).chain([16, 23, 32, 47, 64, 128]) {
            for &b in &[0.01, 0.2, 0.55, 1.0, 1.3, 1.5] {
                let joints = links - 1;
                let base = 0.3 * (links * links) as f64;
                let k: Vec<f64> = (0..joints)
                    .map(|_| base * (0.2 + 1.6 * uniform(&mut state)))
                    .collect();
                let refs = [0, (links - 1) / 2, links - 1];
                let r = refs[(links + (10.0 * b) as usize) % 3];
                let (a, cm, dm, pencil) = all(links, b, &k, r);
                let n = a.nrows();
                assert_eq!(pencil.dim(), n);
                let dense_pencil = crate::pencil::QuadraticPencil::of_reduced(&a).unwrap();
                let spread = if links <= 64 {
                    stability::eigenvalues(&a)
                        .unwrap()
                        .iter()
                        .map(|z| z.norm())
                        .fold(1.0, f64::max)
                } else {
                    (k.iter().fold(0.0, |m: f64, &v| m.max(v)) / pencil.inertia).sqrt()
                };
                let complex = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
                for trial in 0..4 {
                    let lambda = Complex::new(
                        spread * (uniform(&mut state) - 0.5),
                        if trial == 3 {
                            0.0
                        } else {
                            spread * (uniform(&mut state) - 0.5)
                        },
                    );
                    let shifted = complex(&a) - DMatrix::from_diagonal_element(n, n, lambda);
                    let kappa = shifted.norm() * shifted.clone().try_inverse().unwrap().norm();
                    let rhs = DVector::from_fn(n, |_, _| {
                        Complex::new(uniform(&mut state) - 0.5, uniform(&mut state) - 0.5)
                    });
                    let dense = dense_pencil.factor(lambda);
                    let want = dense.solve(&rhs).unwrap();
                    let factor = pencil.factor(lambda);
                    assert!(factor.is_invertible());
                    assert_eq!(factor.shift(), lambda);
                    let got = factor.solve(&rhs).unwrap();
                    let err = (&got - &want).norm() / want.norm();
                    worst_forward = worst_forward.max(err / (kappa * f64::EPSILON));
                    if kappa * f64::EPSILON <= 1e-14 {
                        well_conditioned += 1;
                        assert!(err <= 1e-12, "N={links} b={b} r={r}: solve {err:e}");
                    }
                    assert!(
                        err <= 16.0 * kappa * f64::EPSILON,
                        "N={links} b={b} r={r} lambda={lambda}: solve {err:e}, kappa {kappa:e}"
                    );
                    // The backward error in the un-inverted form.
                    let (c, d) = (complex(&cm), complex(&dm));
                    let pencil_cd = &d - &c * lambda;
                    let backward = (&pencil_cd * &got - &c * &rhs).norm()
                        / (pencil_cd.norm() * got.norm() + c.norm() * rhs.norm());
                    worst_backward = worst_backward.max(backward);
                    assert!(
                        backward <= 2e-15,
                        "N={links} b={b} r={r} lambda={lambda}: backward error {backward:e}"
                    );
                    let oracle = pencil_cd.clone().lu().solve(&(&c * &rhs)).unwrap();
                    let err = (&got - &oracle).norm() / oracle.norm();
                    assert!(
                        err <= 16.0 * kappa * f64::EPSILON,
                        "N={links} b={b} r={r}: against (C, D) {err:e}, kappa {kappa:e}"
                    );
                    let (dw, dg) = (dense.determinant(), factor.determinant());
                    if dw.norm().is_finite() {
                        let err = (dg - dw).norm() / dw.norm();
                        worst_det = worst_det.max(err / (kappa * f64::EPSILON));
                        assert!(
                            dw.norm() > 0.0 && err <= 32.0 * kappa * f64::EPSILON,
                            "N={links} b={b} r={r} lambda={lambda}: det {dg} vs {dw} ({err:e})"
                        );
                    }
                    // Real arithmetic for a real shift.
                    if trial == 3 {
                        let real = pencil.factor(lambda.re);
                        let rr = rhs.map(|z| z.re);
                        let xr = real.solve(&rr).unwrap();
                        let want_r = dense_pencil.factor(lambda.re).solve(&rr).unwrap();
                        let err = (&xr - &want_r).norm() / want_r.norm();
                        assert!(
                            err <= 16.0 * kappa * f64::EPSILON,
                            "N={links}: real {err:e}"
                        );
                        // The same solve in complex arithmetic (a real right-hand side).
                        let as_complex = factor_real_rhs(&pencil, lambda.re, &rr);
                        let same = (&xr - as_complex).norm();
                        assert!(same <= 1e-13 * xr.norm(), "N={links}: real and complex");
                        let dr = real.determinant();
                        if dw.norm().is_finite() {
                            assert!(
                                (dr - dg.re).abs() <= 1e-12 * dg.norm(),
                                "N={links} b={b}: real det {dr} vs {dg}"
                            );
                        }
                    }
                }
            }
        }
        assert!(
            well_conditioned >= 40,
            "{well_conditioned} well-conditioned shifts"
        );
        eprintln!(
            "worst backward error {worst_backward:e}; forward error / (kappa eps) {worst_forward:e} \
             (solve), {worst_det:e} (det); {well_conditioned} shifts within 1e-12"
        );
    }

    #[test]
    fn far_shifts_and_stiff_joints_solve_to_rounding() {
        // Shifts far beyond the spectrum (as `QuadraticPencil::with_links` probes) and stiff
        // joints: the solve stays backward stable in the `(C', D')` form and agrees with the
        // dense LU of `A' - lambda I` (well conditioned there). The dense quadratic pencil does
        // not: it forms the joint rates as `lambda theta + r_theta`, which cancels (1e-9 off at
        // `|lambda| = 1e7`).
        for (links, k, lam) in [
            (8usize, 1e6, 1e7),
            (8, 1.0, 1e7),
            (8, 1e3, 1e4),
            (32, 1e6, 1e7),
        ] {
            for r in [0, links / 2, links - 1] {
                let (a, cm, dm, pencil) = all(links, 0.3, &vec![k; links - 1], r);
                let n = a.nrows();
                let lambda = Complex::new(0.0, lam);
                let rhs = DVector::from_fn(n, |i, _| {
                    Complex::new((0.7 * (i as f64 + 1.0)).cos() + 1.3, 0.2)
                });
                let got = pencil.factor(lambda).solve(&rhs).unwrap();
                let complex = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
                let shifted = complex(&a) - DMatrix::from_diagonal_element(n, n, lambda);
                let want = shifted.lu().solve(&rhs).unwrap();
                let err = (&got - &want).norm() / want.norm();
                let (c, d) = (complex(&cm), complex(&dm));
                let pencil_cd = &d - &c * lambda;
                let backward = (&pencil_cd * &got - &c * &rhs).norm()
                    / (pencil_cd.norm() * got.norm() + c.norm() * rhs.norm());
                assert!(
                    err <= 1e-11 && backward <= 2e-15,
                    "N={links} k={k} |lambda|={lam} r={r}: {err:e}, backward {backward:e}"
                );
            }
        }
    }

    /// The solve at the real shift `lambda` in complex arithmetic, real part.
    fn factor_real_rhs(pencil: &LinkPencil, lambda: f64, r: &DVector<f64>) -> DVector<f64> {
        let x = pencil
            .factor(Complex::new(lambda, 0.0))
            .solve(&r.map(|v| Complex::new(v, 0.0)))
            .unwrap();
        x.map(|z| z.re)
    }

    #[test]
    fn a_single_ellipse_has_the_papers_growth_rate() {
        // det(A' - lambda I) = lambda^2 - sigma^2, sigma^2 = m1 (m2 - m1) / (m2 J).
        for b in [0.1, 0.5, 0.9, 1.4] {
            let inertia = Inertia::of_ellipse(b);
            let p = LinkPencil::new(1, 0, inertia, 1.0, &[]).unwrap();
            let sigma2 = inertia.m1 * (inertia.m2 - inertia.m1) / (inertia.m2 * inertia.j);
            for lambda in [0.0, 0.7, -2.0] {
                let want = lambda * lambda - sigma2;
                let got = p.determinant(lambda);
                assert!(
                    (got - want).abs() <= 1e-14 * (1.0 + want.abs()),
                    "b={b}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn refuses_what_is_no_chain() {
        let i = Inertia::of_ellipse(0.3);
        assert!(LinkPencil::new(3, 1, i, 1.0, &[1.0, 2.0]).is_ok());
        assert!(LinkPencil::new(0, 0, i, 1.0, &[]).is_err());
        assert!(LinkPencil::new(3, 3, i, 1.0, &[1.0, 2.0]).is_err());
        assert!(LinkPencil::new(3, 1, i, 1.0, &[1.0]).is_err());
        assert!(LinkPencil::new(3, 1, i, 1.0, &[1.0, f64::NAN]).is_err());
        assert!(LinkPencil::new(3, 1, i, 0.0, &[1.0, 2.0]).is_err());
        let bad = Inertia { j: -1.0, ..i };
        assert!(LinkPencil::new(3, 1, bad, 1.0, &[1.0, 2.0]).is_err());
        // The coupled added mass is not decoupled link by link.
        let fluid = crate::params::Fluid {
            hydro: crate::params::Hydro::Coupled,
            gap: crate::params::coupled_min_gap(0.3).unwrap() + 0.05,
        };
        let model = Model::uniform(3, 0.3, 1.0)
            .unwrap()
            .with_fluid(fluid)
            .unwrap();
        assert!(
            LinkPencil::of_dynamics(&Dynamics::with_default_reference(&model).unwrap()).is_none()
        );
    }
}
