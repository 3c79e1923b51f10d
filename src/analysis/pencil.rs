//! Shifted solves and determinants of the linearisation through its second-order structure.
//!
//! # The structure
//! The linearised equations `C dx_dot = D dx` of [`crate::linearize`] are the first-order form
//! of a second-order system: with `x = (u, theta)`, `u = (w, s)`, `w` the rigid velocities
//! (`(Omega, v_x, v_y)`, or `(Omega, v_y)` once the structural zero is removed) and
//! `s = theta_dot`, the last `m = N - 1` rows of `D` are `dtheta_dot = s` exactly, and `C` is the
//! identity there. So the Jacobian (full or reduced, [`crate::stability::reduce`]) is
//!
//! ```text
//! A = [ F_w  F_s  G ]   (n_u = n_w + m rows: M0^-1 times the momentum rows of D)
//!     [ 0    I_m  0 ]   (m rows: theta_dot = s, exact zeros and ones)
//! ```
//!
//! of size `n = n_u + m` (`2N` reduced, `2N + 1` full), `F = [F_w, F_s] = M0^-1 D11`,
//! `G = M0^-1 D12`. Removing `v_x` (its row and column) keeps that form: it removes one of the
//! `w` and none of the selection rows.
//!
//! # The reduction
//! `(A - lambda I) x = r` with `x = (w, s, theta)`, `r = (r_u, r_theta)` reads
//!
//! ```text
//! F_w w + F_s s + G theta - lambda (w, s) = r_u,        s - lambda theta = r_theta.
//! ```
//!
//! The second gives `s = lambda theta + r_theta` exactly (no division: `lambda = 0` is allowed);
//! substituted into the first, `z = (w, theta)` (size `n_u`) solves
//!
//! ```text
//! P(lambda) z = r_u - F_s r_theta + lambda E^T r_theta,
//! P(lambda) = [ F_w - lambda E_w^T,   G + lambda F_s - lambda^2 E^T ]
//! ```
//!
//! where `E_w^T` (`n_u x n_w`) and `E^T` (`n_u x m`) are the columns of the identity of the `w`
//! and `s` rows. `P` is the quadratic pencil of the second-order system (`M0^-1` times
//! `lambda^2 M0 - lambda D11 - D12` in the joint columns, `-(lambda M0 - D11)` in the rigid ones,
//! whose equations are first order): one `n_u x n_u` factorisation replaces that of the
//! `n x n` matrix `A - lambda I`, `(n / n_u)^3 ~ 8` times fewer flops for long chains.
//!
//! # The determinant
//! With `L` the unit block-triangular change of variables `s = lambda theta + s'` (so
//! `det L = 1`) and `Pi` the permutation of the columns `(w, s', theta) -> (w, theta, s')`,
//! `(A - lambda I) L Pi = [[P(lambda), F_s - lambda E^T], [0, I_m]]`: in the selection rows
//! the `theta` column becomes `-lambda I + lambda I = 0`. Moving `m` columns past `m` others has
//! the sign `(-1)^(m^2) = (-1)^m`, so
//!
//! ```text
//! det(A - lambda I) = (-1)^m det P(lambda).
//! ```
//!
//! (`det M0` does not enter: `F` and `G` already carry `M0^-1`.)
//!
//! # In link coordinates
//! `P(lambda)` is dense because `M0` is. For the decoupled added mass the same linearisation in
//! link coordinates is banded ([`crate::analysis::banded`]): a pencil given it
//! ([`QuadraticPencil::with_links`], [`AffinePencil::of_family`] from
//! [`LINK_COORDINATES_MIN_LINKS`] links on, where it pays) takes its shifted solves and
//! determinants from that banded factorisation, `O(N)` instead of `(N + 1)^3 / 3`, with the
//! same API; `A x` stays the product with the dense top rows.

use crate::analysis::banded::{LinkFactor, LinkPencil};
use crate::error::{Error, Result};
use crate::linearize::StiffnessFamily;
use nalgebra::{ComplexField, DMatrix, DVector};

/// The quadratic pencil `P(lambda)` of a Jacobian with the second-order structure of the
/// module docs: shifted solves and determinants of `A - lambda I` for any real or complex
/// `lambda` by one factorisation of size `n_u = n - m` instead of `n`.
#[derive(Debug, Clone)]
pub struct QuadraticPencil {
    /// The first `n_u` rows of `A`: `[F_w, F_s, G]`.
    top: DMatrix<f64>,
    /// The number `n_w` of rigid velocities (first-order unknowns).
    rigid: usize,
    /// The number `m` of joints.
    joints: usize,
    /// The same pencil in link coordinates ([`QuadraticPencil::with_links`]): then the shifted
    /// solves and determinants are its banded ones.
    links: Option<LinkPencil>,
}

/// How closely [`QuadraticPencil::with_links`] requires the link pencil's solve at its probe
/// shift to solve the dense system: the residual relative to `(|A'|_F + |lambda|) |x|`. The
/// probe is well conditioned (`|lambda| > |A'|_F + 1`), so a model that differs from `A'` by
/// a relative `delta` leaves a residual ~`delta`, while rounding leaves 5e-13 at N = 64 (the
/// dense `A'` carries `cond(M0) eps`, the banded solve is backward stable to ~1e-16).
pub const LINK_AGREEMENT: f64 = 1e-10;

/// The shortest chain whose map pencils ([`AffinePencil::of_family`]) solve in link
/// coordinates. The banded factorisation (size `4N - 2`) costs ~70 N complex multiply-adds
/// against `(N + 1)^3 / 3` for the dense pencil, but a banded solve (~9 (4N - 2)) is no cheaper
/// than a dense one (`2 (N + 1)^2`) until N ~ 16, the inverse iterations of the maps take one
/// or two solves per factorisation, and the banded set-up (assembly, right-hand side in link
/// coordinates) has its own cost. Whole maps over the benchmark's ranges (b 0.01..1.5,
/// k 0..k_hi), instructions by callgrind, dense pencil -> link coordinates: N = 16 (64 x 64,
/// k_hi 30) 1.03 G -> 1.21 G; N = 32 (32 x 32, k_hi 120) 1.518 G -> 1.496 G; N = 64 (32 x 32,
/// k_hi 480) 8.11 G -> 7.30 G. Shorter chains keep the dense pencil; N = 32, within 2 %, too.
pub const LINK_COORDINATES_MIN_LINKS: usize = 40;

impl QuadraticPencil {
    /// The pencil of `a`, a Jacobian of `joints` joints whose last `joints` rows are exactly
    /// `theta_dot_j = s_j` (a one in the column of `s_j`, `n_u - joints + j`, zeros elsewhere).
    /// Any other matrix is refused: the reduction is exact only for that structure.
    pub fn new(a: &DMatrix<f64>, joints: usize) -> Result<Self> {
        let n = a.nrows();
        let unfit = || Error::Singular {
            what: "the second-order structure of the Jacobian (its joint-angle rows)",
        };
        if a.ncols() != n || n < 2 * joints || n - joints < joints {
            return Err(unfit());
        }
        let nu = n - joints;
        let rigid = nu - joints;
        for j in 0..joints {
            let row = nu + j;
            for c in 0..n {
                let want = if c == rigid + j { 1.0 } else { 0.0 };
                if a[(row, c)] != want {
                    return Err(unfit());
                }
            }
        }
        if !a.iter().all(|v| v.is_finite()) {
            return Err(unfit());
        }
        Ok(QuadraticPencil {
            top: a.rows(0, nu).clone_owned(),
            rigid,
            joints,
            links: None,
        })
    }

    /// This pencil (of a reduced Jacobian `A'`) with its shifted solves and determinants taken
    /// from `links`, the same linearisation in link coordinates. Refused unless `links` has
    /// the size of `A'` and its solve at a probe shift `lambda = i (|A'|_F + 1)` (beyond the
    /// spectrum, so well conditioned) solves the dense `(A' - lambda I) x = r` to
    /// [`LINK_AGREEMENT`]: a pencil of another chain, stiffness or reference link is refused.
    pub fn with_links(mut self, links: LinkPencil) -> Result<Self> {
        let unfit = || Error::Singular {
            what: "the link coordinates of the Jacobian (another chain)",
        };
        if self.rigid != 2 || links.dim() != self.dim() {
            return Err(unfit());
        }
        let n = self.dim();
        let lambda = nalgebra::Complex::new(0.0, self.top.norm() + 1.0);
        let r = DVector::from_fn(n, |i, _| {
            let t = i as f64 + 1.0;
            nalgebra::Complex::new((0.7 * t).cos() + 1.3, (1.9 * t).sin())
        });
        let x = links.factor(lambda).solve(&r).ok_or_else(unfit)?;
        let residual = (self.apply(&x) - &x * lambda - &r).norm();
        let size = (self.top.norm() + lambda.im) * x.norm();
        if residual.is_nan() || residual > LINK_AGREEMENT * size {
            return Err(unfit());
        }
        self.links = Some(links);
        Ok(self)
    }

    /// Whether the shifted solves are those of the link coordinates (`O(N)`).
    pub fn in_link_coordinates(&self) -> bool {
        self.links.is_some()
    }

    /// The pencil of a reduced Jacobian `A'` ([`crate::stability::reduce`], size `2N`:
    /// `(Omega, v_y)`, the `N - 1` joint rates and the `N - 1` joint angles).
    pub fn of_reduced(a: &DMatrix<f64>) -> Result<Self> {
        let joints = a.nrows().saturating_sub(2) / 2;
        Self::new(a, joints)
    }

    /// The size `n` of `A`.
    pub fn dim(&self) -> usize {
        self.top.nrows() + self.joints
    }

    /// `P(lambda)` (module docs), `n_u x n_u`.
    pub fn matrix<T>(&self, lambda: T) -> DMatrix<T>
    where
        T: ComplexField<RealField = f64> + Copy,
    {
        let (nu, nw, m) = (self.top.nrows(), self.rigid, self.joints);
        let lambda2 = lambda * lambda;
        let mut p = DMatrix::from_element(nu, nu, T::zero());
        for c in 0..nw {
            for r in 0..nu {
                p[(r, c)] = T::from_real(self.top[(r, c)]);
            }
            p[(c, c)] -= lambda;
        }
        for j in 0..m {
            let (fs, g) = (nw + j, nu + j);
            for r in 0..nu {
                p[(r, nw + j)] = lambda.scale(self.top[(r, fs)]) + T::from_real(self.top[(r, g)]);
            }
            p[(nw + j, nw + j)] -= lambda2;
        }
        p
    }

    /// Factorises `P(lambda)` for solves and the determinant of `A - lambda I`.
    pub fn factor<T>(&self, lambda: T) -> ShiftedFactor<'_, T>
    where
        T: ComplexField<RealField = f64> + Copy,
    {
        let lu = match &self.links {
            Some(links) => Factor::Links(links.factor(lambda)),
            None => Factor::Dense(PivotedLu::new(self.matrix(lambda))),
        };
        ShiftedFactor {
            pencil: self,
            lambda,
            lu,
        }
    }

    /// `det(A - lambda I) = (-1)^m det P(lambda)` (module docs).
    pub fn determinant<T>(&self, lambda: T) -> T
    where
        T: ComplexField<RealField = f64> + Copy,
    {
        self.factor(lambda).determinant()
    }

    /// `A x` for a real or complex `x` (the real `A` applied without forming a complex copy).
    pub fn apply<T>(&self, x: &DVector<T>) -> DVector<T>
    where
        T: ComplexField<RealField = f64> + Copy,
    {
        let (nu, nw, m) = (self.top.nrows(), self.rigid, self.joints);
        let mut y = DVector::from_element(nu + m, T::zero());
        // Column by column on contiguous slices (no index checks in the inner loop); the same
        // sums in the same order as entry by entry.
        let top = self.top.as_slice();
        for (&xc, col) in x.iter().zip(top.chunks_exact(nu)) {
            for (yr, &a) in y.as_mut_slice()[..nu].iter_mut().zip(col) {
                *yr += xc.scale(a);
            }
        }
        for j in 0..m {
            y[nu + j] = x[nw + j];
        }
        y
    }
}

/// The quadratic pencils of a Jacobian family affine in the joint stiffness,
/// `A(k) = A(0) + k A_1`, where `k` enters only the joint-angle columns `G` of the top rows
/// ([`crate::linearize::StiffnessFamily`]: `A(k) = A0 - sum_j k_j C^-1 e_(p_theta_j)
/// e_(theta_j)^T`). The top rows are formed once; [`AffinePencil::set`] writes those of
/// `P` at another `k` into an existing pencil (`n_u x m` multiply-adds, no allocation and no
/// structure check), so a map column gets its pencil at every cell without forming the
/// Jacobian there.
#[derive(Debug, Clone)]
pub struct AffinePencil {
    /// The pencil at `k = 0`.
    base: QuadraticPencil,
    /// `d top / dk` in the joint-angle columns (`n_u x m`).
    slope: DMatrix<f64>,
}

/// The stiffness of the second point [`AffinePencil::from_jacobians`] is given: a power of two,
/// so that the slope `(A(K) - A(0)) / K` is formed with one rounding relative to `K |A_1|`
/// (the entries of `A(0)` are absorbed as `K |A_1| >> |A(0)|`), that is to the relative
/// accuracy of `A_1` itself, and `A(0) + k slope` equals `A(k)` to its own rounding.
pub const SLOPE_STIFFNESS: f64 = 1_048_576.0;

impl AffinePencil {
    /// The family through `a0 = A(0)` and `ak = A(`[`SLOPE_STIFFNESS`]`)` (both with the
    /// structure of [`QuadraticPencil::new`], `joints` joints); refused unless the two differ
    /// only in the joint-angle columns of their top rows.
    pub fn from_jacobians(a0: &DMatrix<f64>, ak: &DMatrix<f64>, joints: usize) -> Result<Self> {
        let base = QuadraticPencil::new(a0, joints)?;
        let other = QuadraticPencil::new(ak, joints)?;
        let nu = base.top.nrows();
        if other.top.shape() != base.top.shape() {
            return Err(Error::Singular {
                what: "the stiffness family of the Jacobian (its shape)",
            });
        }
        // Outside the joint-angle columns the two must agree exactly.
        if (0..nu).any(|c| other.top.column(c) != base.top.column(c)) {
            return Err(Error::Singular {
                what: "the stiffness family of the Jacobian (k outside the joint-angle columns)",
            });
        }
        let slope = DMatrix::from_fn(nu, joints, |r, j| {
            (other.top[(r, nu + j)] - base.top[(r, nu + j)]) / SLOPE_STIFFNESS
        });
        Ok(AffinePencil { base, slope })
    }

    /// The family of reduced Jacobians `A'(0)`, `A'(`[`SLOPE_STIFFNESS`]`)` (size `2N`, as
    /// [`QuadraticPencil::of_reduced`]).
    pub fn of_reduced(a0: &DMatrix<f64>, ak: &DMatrix<f64>) -> Result<Self> {
        let joints = a0.nrows().saturating_sub(2) / 2;
        Self::from_jacobians(a0, ak, joints)
    }

    /// The family of reduced Jacobians of `family` (uniform `k` added to every joint, as
    /// [`StiffnessFamily::jacobian_uniform`]), with its solves in link coordinates where the
    /// family has them ([`StiffnessFamily::link_pencil`], the decoupled added mass) and they
    /// pay, from [`LINK_COORDINATES_MIN_LINKS`] links on.
    pub fn of_family(family: &StiffnessFamily) -> Result<Self> {
        let at = |k: f64| crate::stability::reduce(&family.jacobian_uniform(k));
        let pencils = Self::of_reduced(&at(0.0), &at(SLOPE_STIFFNESS))?;
        match family.link_pencil() {
            Some(links) if family.links() >= LINK_COORDINATES_MIN_LINKS => {
                pencils.with_links(links.clone())
            }
            _ => Ok(pencils),
        }
    }

    /// This family with its solves in link coordinates: `links` is the chain at the
    /// stiffness of `A'(0)`, and at `k` every joint's stiffness is raised by `k`
    /// ([`AffinePencil::set`]). Checked at `k = 0` and at `k = `[`SLOPE_STIFFNESS`] as
    /// [`QuadraticPencil::with_links`] checks one pencil.
    pub fn with_links(mut self, links: LinkPencil) -> Result<Self> {
        let mut stiff = links.clone();
        stiff.set_stiffness(|j| links.stiffness()[j] + SLOPE_STIFFNESS);
        let mut probe = self.base.clone();
        self.set(SLOPE_STIFFNESS, &mut probe);
        probe.with_links(stiff)?;
        self.base = self.base.with_links(links)?;
        Ok(self)
    }

    /// The pencil at `k`.
    pub fn at(&self, k: f64) -> QuadraticPencil {
        let mut p = self.base.clone();
        self.set(k, &mut p);
        p
    }

    /// Overwrites the joint-angle columns of `pencil` (one of this family's, from
    /// [`AffinePencil::at`]) with those at `k`: `top(k) = top(0) + k slope`, and the link
    /// coordinates' stiffnesses with `k_j(0) + k`.
    pub fn set(&self, k: f64, pencil: &mut QuadraticPencil) {
        if let (Some(base), Some(links)) = (&self.base.links, &mut pencil.links) {
            links.set_stiffness(|j| base.stiffness()[j] + k);
        }
        let nu = self.base.top.nrows();
        debug_assert_eq!(pencil.top.shape(), self.base.top.shape());
        for j in 0..self.slope.ncols() {
            let (base, slope) = (self.base.top.column(nu + j), self.slope.column(j));
            let mut out = pencil.top.column_mut(nu + j);
            for r in 0..nu {
                out[r] = base[r] + k * slope[r];
            }
        }
    }
}

/// The LU factorisation with partial pivoting of a square matrix, bit for bit nalgebra's
/// [`nalgebra::LU`] (the same pivots, chosen by the largest `|re| + |im|` in the column, the
/// same multipliers `a_ij * (1 / a_jj)` and the same rank-one updates in the same order, so
/// the same factors, solves and determinant), with the update of the trailing columns done
/// four at a time: each multiplier is loaded once for four columns, which makes the
/// factorisation of the `(N + 1) x (N + 1)` complex pencils of the map sweep's inverse
/// iterations about 1.5 times faster in WebAssembly at N = 64 (and faster at N = 16).
#[derive(Debug, Clone)]
struct PivotedLu<T> {
    /// `L` (unit diagonal, below) and `U` (on and above the diagonal), column-major.
    lu: DMatrix<T>,
    /// Row `i` was swapped with row `swaps[i] >= i` at step `i` (LAPACK's `ipiv`).
    swaps: Vec<usize>,
    /// Whether an odd number of the swaps exchanged two different rows.
    odd: bool,
}

impl<T> PivotedLu<T>
where
    T: ComplexField<RealField = f64> + Copy,
{
    /// Factorises `a` (square) in place.
    fn new(mut a: DMatrix<T>) -> Self {
        let n = a.nrows();
        debug_assert_eq!(a.ncols(), n);
        let mut swaps = vec![0; n];
        let mut odd = false;
        let data = a.as_mut_slice();
        for p in 0..n {
            let col = p * n;
            // nalgebra's `icamax`: the first entry of largest `|re| + |im|`.
            let mut piv = p;
            let mut largest = data[col + p].norm1();
            for i in p + 1..n {
                let v = data[col + i].norm1();
                if v > largest {
                    largest = v;
                    piv = i;
                }
            }
            swaps[p] = p;
            let diag = data[col + piv];
            if diag.is_zero() {
                continue;
            }
            if piv != p {
                swaps[p] = piv;
                odd = !odd;
                for j in 0..n {
                    data.swap(j * n + p, j * n + piv);
                }
            }
            let inv = T::one() / diag;
            for v in &mut data[col + p + 1..col + n] {
                *v *= inv;
            }
            // `a_ik -= l_i u_k` for the columns `k > p`, four at a time.
            let (left, rest) = data.split_at_mut(col + n);
            let l = &left[col + p + 1..];
            let rows = p + 1..n;
            let mut blocks = rest.chunks_exact_mut(4 * n);
            for block in &mut blocks {
                let (c0, block) = block.split_at_mut(n);
                let (c1, block) = block.split_at_mut(n);
                let (c2, c3) = block.split_at_mut(n);
                let (u0, u1, u2, u3) = (c0[p], c1[p], c2[p], c3[p]);
                let (c0, c1) = (&mut c0[rows.clone()], &mut c1[rows.clone()]);
                let (c2, c3) = (&mut c2[rows.clone()], &mut c3[rows.clone()]);
                for (i, &li) in l.iter().enumerate() {
                    c0[i] -= li * u0;
                    c1[i] -= li * u1;
                    c2[i] -= li * u2;
                    c3[i] -= li * u3;
                }
            }
            for c in blocks.into_remainder().chunks_exact_mut(n) {
                let u = c[p];
                for (v, &li) in c[rows.clone()].iter_mut().zip(l) {
                    *v -= li * u;
                }
            }
        }
        PivotedLu { lu: a, swaps, odd }
    }

    /// Whether no pivot is zero.
    fn is_invertible(&self) -> bool {
        (0..self.lu.nrows()).all(|i| !self.lu[(i, i)].is_zero())
    }

    /// `b <- A^-1 b` as nalgebra's `LU::solve_mut` (the swaps, then `L`, then `U`); `false`,
    /// with `b` overwritten, if a pivot is zero.
    fn solve_in_place(&self, b: &mut DVector<T>) -> bool {
        let n = self.lu.nrows();
        let lu = self.lu.as_slice();
        for (i, &s) in self.swaps.iter().enumerate() {
            b.swap_rows(i, s);
        }
        let b = b.as_mut_slice();
        for j in 0..n.saturating_sub(1) {
            let c = b[j] / T::one();
            for (v, &l) in b[j + 1..].iter_mut().zip(&lu[j * n + j + 1..(j + 1) * n]) {
                *v -= l * c;
            }
        }
        for j in (0..n).rev() {
            let d = lu[j * n + j];
            if d.is_zero() {
                return false;
            }
            let c = b[j] / d;
            b[j] = c;
            for (v, &u) in b[..j].iter_mut().zip(&lu[j * n..j * n + j]) {
                *v -= u * c;
            }
        }
        true
    }

    /// The product of the pivots, negated after an odd number of row exchanges.
    fn determinant(&self) -> T {
        let mut d = T::one();
        for i in 0..self.lu.nrows() {
            d *= self.lu[(i, i)];
        }
        d * if self.odd { -T::one() } else { T::one() }
    }
}

/// The factorisation of `P(lambda)` at one shift: solves `(A - lambda I) x = r` and gives
/// `det(A - lambda I)`.
#[derive(Debug, Clone)]
pub struct ShiftedFactor<'a, T>
where
    T: ComplexField<RealField = f64> + Copy,
{
    pencil: &'a QuadraticPencil,
    lambda: T,
    lu: Factor<'a, T>,
}

/// The factorisation behind a [`ShiftedFactor`]: the dense `P(lambda)`, or the banded one of
/// the link coordinates.
#[derive(Debug, Clone)]
enum Factor<'a, T>
where
    T: ComplexField<RealField = f64> + Copy,
{
    Dense(PivotedLu<T>),
    Links(LinkFactor<'a, T>),
}

impl<T> ShiftedFactor<'_, T>
where
    T: ComplexField<RealField = f64> + Copy,
{
    /// The shift `lambda`.
    pub fn shift(&self) -> T {
        self.lambda
    }

    /// Whether `P(lambda)` (or the banded matrix of the link coordinates; so `A - lambda I`)
    /// is invertible in floating point.
    pub fn is_invertible(&self) -> bool {
        match &self.lu {
            Factor::Dense(lu) => lu.is_invertible(),
            Factor::Links(f) => f.is_invertible(),
        }
    }

    /// `x = (A - lambda I)^-1 r`: `z = P(lambda)^-1 (r_u - F_s r_theta + lambda E^T r_theta)`,
    /// then `s = lambda theta + r_theta` (module docs); `None` if `P(lambda)` is singular.
    pub fn solve(&self, r: &DVector<T>) -> Option<DVector<T>> {
        let lu = match &self.lu {
            Factor::Dense(lu) => lu,
            Factor::Links(f) => return f.solve(r),
        };
        let p = self.pencil;
        let (nu, nw, m) = (p.top.nrows(), p.rigid, p.joints);
        let lambda = self.lambda;
        let mut rhs = r.rows(0, nu).clone_owned();
        let top = p.top.as_slice();
        for j in 0..m {
            let rt = r[nu + j];
            let col = &top[(nw + j) * nu..(nw + j + 1) * nu];
            for (v, &a) in rhs.as_mut_slice().iter_mut().zip(col) {
                *v -= rt.scale(a);
            }
            rhs[nw + j] += lambda * rt;
        }
        let mut z = rhs;
        if !lu.solve_in_place(&mut z) {
            return None;
        }
        let mut x = DVector::from_element(nu + m, T::zero());
        for c in 0..nw {
            x[c] = z[c];
        }
        for j in 0..m {
            let theta = z[nw + j];
            x[nu + j] = theta;
            x[nw + j] = lambda * theta + r[nu + j];
        }
        Some(x)
    }

    /// `det(A - lambda I) = (-1)^m det P(lambda)` (or `det B(lambda) / det Kkt` in link
    /// coordinates, [`crate::analysis::banded`]).
    pub fn determinant(&self) -> T {
        let d = match &self.lu {
            Factor::Dense(lu) => lu.determinant(),
            Factor::Links(f) => return f.determinant(),
        };
        if self.pencil.joints % 2 == 1 { -d } else { d }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Dynamics;
    use crate::linearize::Linearization;
    use crate::params::{Model, Stiffness};
    use crate::stability;
    use nalgebra::Complex;
    use nalgebra::DMatrix;

    /// A deterministic pseudo-random sequence in `[0, 1)` (no dependency for a test).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    fn reduced(links: usize, b: f64, k: &[f64], reference: usize) -> DMatrix<f64> {
        let stiffness = (links > 1).then(|| Stiffness::PerJoint(k.to_vec()));
        let model = Model::new(links, b, stiffness).unwrap();
        let dynamics = Dynamics::new(&model, reference).unwrap();
        let a = Linearization::at_equilibrium(&dynamics).jacobian().unwrap();
        stability::reduce(&a)
    }

    /// `PivotedLu` against nalgebra's `LU` on `a`: the same factors, solve and determinant,
    /// bit for bit.
    fn same_as_nalgebra<T>(a: &DMatrix<T>, b: &DVector<T>)
    where
        T: ComplexField<RealField = f64> + Copy,
    {
        let n = a.nrows();
        let ours = PivotedLu::new(a.clone());
        let theirs = a.clone().lu();
        let (l, u) = (theirs.l(), theirs.u());
        for c in 0..n {
            for r in 0..n {
                let want = if r > c { l[(r, c)] } else { u[(r, c)] };
                let got = ours.lu[(r, c)];
                assert!(
                    got.real().to_bits() == want.real().to_bits()
                        && got.imaginary().to_bits() == want.imaginary().to_bits(),
                    "n={n} ({r}, {c}): {got} vs {want}"
                );
            }
        }
        assert_eq!(ours.is_invertible(), theirs.is_invertible(), "n={n}");
        let (dg, dw) = (ours.determinant(), theirs.determinant());
        assert_eq!(dg.real().to_bits(), dw.real().to_bits(), "n={n}: det");
        assert_eq!(
            dg.imaginary().to_bits(),
            dw.imaginary().to_bits(),
            "n={n}: det"
        );
        let mut x = b.clone();
        let solved = ours.solve_in_place(&mut x);
        match theirs.solve(b) {
            Some(want) => {
                assert!(solved, "n={n}");
                for (g, w) in x.iter().zip(want.iter()) {
                    assert_eq!(g.real().to_bits(), w.real().to_bits(), "n={n}: solve");
                    assert_eq!(g.imaginary().to_bits(), w.imaginary().to_bits(), "n={n}");
                }
            }
            None => assert!(!solved, "n={n}: a singular solve"),
        }
    }

    #[test]
    fn pivoted_lu_is_nalgebras_bit_for_bit() {
        // Random real and complex matrices of every size to 70 (both remainders of the
        // four-column blocks), matrices that need a row exchange at every step, singular ones
        // (a zero column, a zero pivot after elimination) and the map's pencils.
        let mut state = 11u64;
        for n in (1..=70usize).chain([96, 129]) {
            let c = DMatrix::from_fn(n, n, |_, _| {
                Complex::new(uniform(&mut state) - 0.5, uniform(&mut state) - 0.5)
            });
            let bc = DVector::from_fn(n, |_, _| Complex::new(uniform(&mut state), 0.5));
            same_as_nalgebra(&c, &bc);
            let r = c.map(|z| z.re);
            same_as_nalgebra(&r, &bc.map(|z| z.re));
            // Small entries on the diagonal: a row exchange at every step.
            let mut swapped = r.clone();
            for i in 0..n {
                swapped[(i, i)] *= 1e-9;
            }
            same_as_nalgebra(&swapped, &bc.map(|z| z.im));
            if n >= 3 {
                let mut singular = c.clone();
                singular.column_mut(n / 2).fill(Complex::new(0.0, 0.0));
                same_as_nalgebra(&singular, &bc);
                let mut repeated = r.clone();
                let first = repeated.column(0).clone_owned();
                repeated.column_mut(n - 1).copy_from(&(first * 2.0));
                same_as_nalgebra(&repeated, &bc.map(|z| z.re));
            }
        }
        for links in [4usize, 16, 64] {
            let a = reduced(
                links,
                0.3,
                &vec![0.5 * (links * links) as f64; links - 1],
                1,
            );
            let pencil = QuadraticPencil::of_reduced(&a).unwrap();
            let n = pencil.top.nrows();
            let b = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.0));
            for lambda in [Complex::new(0.0, 0.37), Complex::new(0.02, 1.9)] {
                same_as_nalgebra(&pencil.matrix(lambda), &b);
            }
            same_as_nalgebra(&pencil.matrix(0.01), &b.map(|z| z.re));
        }
    }

    #[test]
    fn refuses_a_matrix_without_the_structure() {
        let a = reduced(4, 0.3, &[1.0, 2.0, 3.0], 1);
        assert!(QuadraticPencil::of_reduced(&a).is_ok());
        let mut bad = a.clone();
        bad[(7, 0)] = 1e-300;
        assert!(QuadraticPencil::of_reduced(&bad).is_err());
        let mut bad = a.clone();
        bad[(0, 0)] = f64::NAN;
        assert!(QuadraticPencil::of_reduced(&bad).is_err());
        assert!(QuadraticPencil::new(&DMatrix::zeros(3, 4), 1).is_err());
    }

    #[test]
    fn solves_and_determinants_are_those_of_the_dense_shifted_matrix() {
        // Random complex and real shifts on the scale of the spectrum, N = 1..64, several b,
        // per-joint k and reference links (ends and middle); the full Jacobian (structural
        // zero kept) as well as the reduced one.
        let mut state = 7u64;
        let mut worst_solve: f64 = 0.0;
        let mut worst_det: f64 = 0.0;
        for links in (1..=12usize).chain([16, 23, 32, 47, 64]) {
            for &b in &[0.2, 0.55, 1.3] {
                let joints = links - 1;
                let base = 0.3 * (links * links) as f64;
                let k: Vec<f64> = (0..joints)
                    .map(|_| base * (0.2 + 1.6 * uniform(&mut state)))
                    .collect();
                let refs = [0, (links - 1) / 2, links - 1];
                let r = refs[(links + (10.0 * b) as usize) % 3];
                let a = reduced(links, b, &k, r);
                let n = a.nrows();
                let pencil = QuadraticPencil::of_reduced(&a).unwrap();
                assert_eq!(pencil.dim(), n);
                let spread = stability::eigenvalues(&a)
                    .unwrap()
                    .iter()
                    .map(|z| z.norm())
                    .fold(0.0, f64::max);
                for trial in 0..4 {
                    let lambda = Complex::new(
                        spread * (uniform(&mut state) - 0.5),
                        if trial == 3 {
                            0.0
                        } else {
                            spread * (uniform(&mut state) - 0.5)
                        },
                    );
                    let dense = a.map(|v| Complex::new(v, 0.0))
                        - DMatrix::from_diagonal_element(n, n, lambda);
                    let rhs = DVector::from_fn(n, |_, _| {
                        Complex::new(uniform(&mut state) - 0.5, uniform(&mut state) - 0.5)
                    });
                    let lu = dense.clone().lu();
                    let want = lu.solve(&rhs).unwrap();
                    let factor = pencil.factor(lambda);
                    let got = factor.solve(&rhs).unwrap();
                    let err = (&got - &want).norm() / want.norm();
                    worst_solve = worst_solve.max(err);
                    assert!(
                        err <= 1e-12,
                        "N={links} b={b} r={r} lambda={lambda}: solve {err:e}"
                    );
                    // The pencil's solution solves the dense system to rounding.
                    let residual = (&dense * &got - &rhs).norm();
                    assert!(
                        residual <= 1e-13 * dense.norm() * got.norm(),
                        "N={links} b={b}: residual {residual:e}"
                    );
                    let (dw, dg) = (lu.determinant(), factor.determinant());
                    let err = (dg - dw).norm() / dw.norm();
                    worst_det = worst_det.max(err);
                    assert!(
                        dw.norm().is_finite() && dw.norm() > 0.0 && err <= 1e-12,
                        "N={links} b={b} r={r} lambda={lambda}: det {dg} vs {dw} ({err:e})"
                    );
                    // Real arithmetic for a real shift.
                    if trial == 3 {
                        let real = pencil.factor(lambda.re);
                        let rr = rhs.map(|z| z.re);
                        let xr = real.solve(&rr).unwrap();
                        let want_r = (&a - DMatrix::from_diagonal_element(n, n, lambda.re))
                            .lu()
                            .solve(&rr)
                            .unwrap();
                        let err = (&xr - &want_r).norm() / want_r.norm();
                        assert!(err <= 1e-12, "N={links} b={b}: real solve {err:e}");
                        let dr = real.determinant();
                        assert!(
                            (dr - dw.re).abs() <= 1e-12 * dw.norm(),
                            "N={links} b={b}: real det {dr} vs {dw}"
                        );
                    }
                }
                // A x by the pencil's rows is the dense product.
                let x = DVector::from_fn(n, |i, _| Complex::new(i as f64, 1.0 - i as f64));
                let dense = a.map(|v| Complex::new(v, 0.0)) * &x;
                assert!((pencil.apply(&x) - dense).norm() <= 1e-14 * a.norm() * x.norm());
            }
        }
        eprintln!("worst relative solve error {worst_solve:e}, det {worst_det:e}");
    }

    #[test]
    fn affine_pencils_are_those_of_the_jacobian_at_each_stiffness() {
        // N = 2..64, several b and reference links, per-joint k in the family's span (one k
        // for every joint, as the maps use it), from k = 0 to far beyond the stable window.
        for links in [2usize, 4, 9, 16, 33, 64] {
            for (i, &b) in [0.2, 0.7, 1.3].iter().enumerate() {
                let joints = links - 1;
                let r = [0, (links - 1) / 2, links - 1][(links + i) % 3];
                let model = Model::new(links, b, Some(Stiffness::PerJoint(vec![0.0; joints])));
                let lin =
                    Linearization::at_equilibrium(&Dynamics::new(&model.unwrap(), r).unwrap());
                let fam = crate::linearize::StiffnessFamily::from_linearization(&lin).unwrap();
                let at = |k: f64| stability::reduce(&fam.jacobian(&vec![k; joints]));
                let family = AffinePencil::of_reduced(&at(0.0), &at(SLOPE_STIFFNESS)).unwrap();
                let mut reused = family.at(0.0);
                for k in [0.0, 1e-3, 0.37, 1.0, 7.5, 0.3 * (links * links) as f64, 5e3] {
                    let want = QuadraticPencil::of_reduced(&at(k)).unwrap();
                    family.set(k, &mut reused);
                    let got = family.at(k);
                    assert_eq!(got.top, reused.top);
                    assert_eq!((got.rigid, got.joints), (want.rigid, want.joints));
                    // Equal to the rounding of the entries (of size |A(0)| + k |A_1|).
                    let err = (&got.top - &want.top).amax();
                    let size = want.top.amax() + k * family.slope.amax();
                    assert!(
                        err <= 8.0 * f64::EPSILON * size,
                        "N={links} b={b} k={k}: {err:e} of {size:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn affine_pencils_refuse_jacobians_outside_the_family() {
        let a0 = reduced(4, 0.3, &[0.0; 3], 1);
        let ak = reduced(4, 0.3, &[1e5; 3], 1);
        assert!(AffinePencil::of_reduced(&a0, &ak).is_ok());
        // Another geometry differs in the velocity columns too.
        let other = reduced(4, 0.5, &[1e5; 3], 1);
        assert!(AffinePencil::of_reduced(&a0, &other).is_err());
        // Another size, or a matrix without the structure.
        assert!(AffinePencil::of_reduced(&a0, &reduced(5, 0.3, &[0.0; 4], 1)).is_err());
        let mut bad = ak.clone();
        bad[(7, 0)] = 1e-300;
        assert!(AffinePencil::of_reduced(&a0, &bad).is_err());
    }

    #[test]
    fn pencils_in_link_coordinates_solve_as_the_dense_ones() {
        // `AffinePencil::of_family` (link coordinates) against the same family without them,
        // N = 1..64, across b and the stiffnesses of the maps, the default reference link:
        // the solves agree to the condition of `A' - lambda I` (see `crate::analysis::banded`),
        // and to 1e-12 where it is well conditioned.
        let mut state = 13u64;
        let (mut checked, mut dets) = (0, 0);
        for links in [1usize, 2, 3, 5, 8, 16, 33, 64] {
            for &b in &[0.05, 0.3, 0.9, 1.4] {
                let model = Model::uniform(links, b, 0.0).unwrap();
                let lin = Linearization::at_equilibrium(
                    &Dynamics::with_default_reference(&model).unwrap(),
                );
                let fam = crate::linearize::StiffnessFamily::from_linearization(&lin).unwrap();
                let chosen = AffinePencil::of_family(&fam).unwrap();
                let wanted = links >= LINK_COORDINATES_MIN_LINKS;
                assert_eq!(chosen.at(0.0).in_link_coordinates(), wanted, "N={links}");
                let at = |k: f64| stability::reduce(&fam.jacobian_uniform(k));
                let dense = AffinePencil::of_reduced(&at(0.0), &at(SLOPE_STIFFNESS)).unwrap();
                assert!(!dense.at(0.0).in_link_coordinates());
                let banded = if wanted {
                    chosen
                } else {
                    dense
                        .clone()
                        .with_links(fam.link_pencil().unwrap().clone())
                        .unwrap()
                };
                assert!(banded.at(0.0).in_link_coordinates());
                let mut reused = banded.at(0.0);
                for k in [0.0, 0.37, 0.3 * (links * links) as f64, 5e3] {
                    banded.set(k, &mut reused);
                    let want = dense.at(k);
                    let n = want.dim();
                    let a = at(k);
                    let spread = a.norm() / (n as f64).sqrt();
                    for _ in 0..2 {
                        let lambda = Complex::new(
                            spread * (uniform(&mut state) - 0.5),
                            spread * (uniform(&mut state) - 0.5),
                        );
                        let rhs = DVector::from_fn(n, |_, _| {
                            Complex::new(uniform(&mut state) - 0.5, uniform(&mut state) - 0.5)
                        });
                        // The solve against the dense LU of the linearisation itself,
                        // `(D' - lambda C') x = C' r` (`C'`, `D'` without `v_x`; no `M0^-1`:
                        // the dense `A'` carries `cond(M0) eps` of its own, and the dense
                        // pencil forms the joint rates as `lambda theta + r_theta`, which
                        // cancels for the larger shifts here); the determinant against the
                        // dense pencil's.
                        let (fg, fw) = (reused.factor(lambda), want.factor(lambda));
                        let got = fg.solve(&rhs).unwrap();
                        let c = stability::reduce(&lin.c).map(|v| Complex::new(v, 0.0));
                        let mut d = stability::reduce(&lin.d);
                        for j in 0..links - 1 {
                            d[(2 + j, links + 1 + j)] -= k;
                        }
                        let cd = d.map(|v| Complex::new(v, 0.0)) - &c * lambda;
                        let backward = (&cd * &got - &c * &rhs).norm()
                            / (cd.norm() * got.norm() + c.norm() * rhs.norm());
                        assert!(backward <= 2e-15, "N={links} b={b} k={k}: {backward:e}");
                        // Two solves backward stable for `D' - lambda C'` agree to its
                        // condition (larger than that of `A' - lambda I` by up to `cond(M0)`).
                        let kappa_cd = cd.norm() * cd.clone().try_inverse().unwrap().norm();
                        let cd_lu = cd.lu();
                        let cd_det = cd_lu.determinant();
                        let x = cd_lu.solve(&(&c * &rhs)).unwrap();
                        let err = (&got - &x).norm() / x.norm();
                        let bound = (16.0 * kappa_cd * f64::EPSILON).max(1e-12);
                        assert!(err <= bound, "N={links} b={b} k={k}: {err:e} of {bound:e}");
                        // det(A' - lambda I) = det(D' - lambda C') / det C'.
                        let (dg, dw) = (fg.determinant(), fw.determinant());
                        // (Compared where it does not overflow.)
                        let oracle = cd_det / c.determinant();
                        if oracle.norm().is_finite() && cd_det.norm().is_finite() {
                            let err = (dg - oracle).norm() / oracle.norm();
                            let bound = (32.0 * kappa_cd * f64::EPSILON).max(1e-12);
                            assert!(err <= bound, "N={links} b={b} k={k}: det {dg} vs {oracle}");
                            let err = (dw - oracle).norm() / oracle.norm();
                            assert!(err <= bound, "N={links} b={b} k={k}: dense det {dw}");
                            dets += 1;
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 8 * 4 * 4 * 2);
        assert!(dets >= 200, "{dets} determinants compared");
    }

    #[test]
    fn link_coordinates_of_another_chain_are_refused() {
        let links = 6;
        let (b, k) = (0.3, vec![2.0, 3.0, 1.5, 4.0, 2.5]);
        let model = Model::new(links, b, Some(Stiffness::PerJoint(k.clone()))).unwrap();
        let dynamics = Dynamics::new(&model, 2).unwrap();
        let a = stability::reduce(&Linearization::at_equilibrium(&dynamics).jacobian().unwrap());
        let pencil = QuadraticPencil::of_reduced(&a).unwrap();
        let inertia = dynamics.inertia();
        let chain = |links: usize, r: usize, inertia, k: &[f64]| {
            LinkPencil::new(links, r, inertia, 1.0, k).unwrap()
        };
        assert!(pencil.clone().with_links(chain(6, 2, inertia, &k)).is_ok());
        // Another reference link, stiffness (one joint by 1e-6), inertia or size.
        let mut softer = k.clone();
        softer[3] *= 1.0 - 1e-6;
        let other = crate::params::Inertia::of_ellipse(0.31);
        for wrong in [
            chain(6, 3, inertia, &k),
            chain(6, 2, inertia, &softer),
            chain(6, 2, other, &k),
            chain(5, 2, inertia, &k[..4]),
        ] {
            assert!(pencil.clone().with_links(wrong).is_err());
        }
        // The full Jacobian (three rigid velocities) has no link form here.
        let full = Linearization::at_equilibrium(&dynamics).jacobian().unwrap();
        let full = QuadraticPencil::new(&full, links - 1).unwrap();
        assert!(full.with_links(chain(6, 2, inertia, &k)).is_err());
        // A family checks its slope too: links at another stiffness are refused.
        let bare = Model::uniform(links, b, 0.0).unwrap();
        let lin = Linearization::at_equilibrium(&Dynamics::with_default_reference(&bare).unwrap());
        let fam = crate::linearize::StiffnessFamily::from_linearization(&lin).unwrap();
        let at = |k: f64| stability::reduce(&fam.jacobian_uniform(k));
        let family = AffinePencil::of_reduced(&at(0.0), &at(SLOPE_STIFFNESS)).unwrap();
        let r = bare.default_reference();
        assert!(
            family
                .clone()
                .with_links(chain(6, r, inertia, &[0.0; 5]))
                .is_ok()
        );
        assert!(family.with_links(chain(6, r, inertia, &[1e-3; 5])).is_err());
    }

    #[test]
    fn the_full_jacobian_with_its_structural_zero() {
        // Three rigid velocities (v_x kept): det(A - lambda I) has the factor -lambda of the
        // structural zero, and lambda = 0 itself factorises to a singular P.
        for links in [1, 2, 5, 17] {
            let model = Model::uniform(links, 0.3, 0.7 * (links * links) as f64).unwrap();
            let dynamics = Dynamics::with_default_reference(&model).unwrap();
            let a = Linearization::at_equilibrium(&dynamics).jacobian().unwrap();
            let n = a.nrows();
            let pencil = QuadraticPencil::new(&a, links - 1).unwrap();
            let lambda = Complex::new(0.31, -0.77);
            let dense = (a.map(|v| Complex::new(v, 0.0))
                - DMatrix::from_diagonal_element(n, n, lambda))
            .determinant();
            let got = pencil.determinant(lambda);
            assert!(
                (got - dense).norm() <= 1e-12 * dense.norm(),
                "N={links}: {got} vs {dense}"
            );
            assert!(!pencil.factor(0.0).is_invertible(), "N={links}");
        }
    }
}
