//! The coupled added mass of N rigid ellipses in unbounded ideal fluid, by a boundary integral
//! method of spectral accuracy.
//!
//! # The problem
//! The fluid is ideal, irrotational, without circulation and at rest at infinity. When body
//! `k` moves rigidly with body velocity `(Omega_k, v_x, v_y)` (in its own frame, about its
//! centre) and every other body is at rest, the velocity potential is `sum_m V_{k,m} phi_{k,m}`,
//! where each *mode potential* `phi_{k,m}` is harmonic outside the bodies, decays at infinity
//! and has the normal derivative `g_{k,m} = n . (mode velocity)` on body `k` and zero on every
//! other body (`n` the unit normal out of the body, into the fluid):
//!
//! ```text
//! g_{k,Omega} = r x n = r_x n_y - r_y n_x,   g_{k,vx} = n_x,   g_{k,vy} = n_y
//! ```
//!
//! (`r` the point relative to body `k`'s centre; everything in body `k`'s frame). The fluid's
//! kinetic energy is `T_f = 1/2 V^T M_f V` with the 3N x 3N *added-mass matrix*
//!
//! ```text
//! M_f[(i,m),(k,l)] = -rho sum over boundaries of phi_{k,l} g_{i,m} ds,
//! ```
//!
//! symmetric and positive definite (Lamb, *Hydrodynamics*, Sec. 121; the paper's Eqns. (3)-(5)
//! are its one-ellipse diagonal). In paper units `rho pi a^2 = 1`, so `rho = 1 / pi`.
//!
//! # The boundary integral equation (Green's representation)
//! With `Phi(x, y) = -ln|x - y| / (2 pi)`, Green's third identity in the fluid and the jump of the
//! double-layer potential give, for `x` on the boundary `Gamma` of all the bodies,
//!
//! ```text
//! 1/2 phi(x) - K phi(x) = -S g(x),     K phi(x) = int phi(y) dPhi(x,y)/dn_y ds_y,
//!                                       S g(x)   = int Phi(x,y) g(y) ds_y,
//! ```
//!
//! valid because every mode has zero net flux through each body (so `phi = O(1/|x|)`). The
//! operator `1/2 - K` is injective for exterior problems (its null space would be a double-layer
//! potential vanishing inside every body and hence everywhere: R. Kress, *Linear Integral
//! Equations*, 3rd ed., Springer 2014, Ch. 6), so the equation has exactly the mode potentials as
//! solutions.
//!
//! # Discretisation (Nystrom, spectral)
//! Each ellipse is parametrised in its own frame by `x(t) = (a cos t, b sin t)`, `t = w(s)`, with
//! the smooth periodic reparametrisation `w(s) = s - (beta / 2) sin 2s` that puts points
//! `(1 + beta) / (1 - beta)` times denser at the tips `t = 0, pi` (where neighbouring links are
//! closest) than at the sides. On `P = 2n` equally spaced `s_j = j pi / n`:
//!
//! * the double-layer kernel `L(s, sigma) = (y(s) - y(sigma)) . nu(sigma) / (2 pi |y(s) - y(sigma)|^2)`
//!   (`nu = (y_2', -y_1')` the outward normal times `|y'|`) is smooth, with the diagonal limit
//!   `-(y_1' y_2'' - y_2' y_1'') / (4 pi |y'|^2)`, and the periodic trapezoidal rule
//!   (weights `pi / n`) converges exponentially;
//! * the single-layer kernel is split as `ln(4 sin^2((s - sigma)/2)) M1 + M2` with smooth
//!   `M1 = -|y'(sigma)| / (4 pi)`, and the logarithmic part is integrated by Kress's product
//!   quadrature with the weights
//!   `R_j(s) = -(2 pi / n) sum_{m=1}^{n-1} cos(m (s - s_j)) / m - (pi / n^2) cos(n (s - s_j))`
//!   (Kress, Sec. 12.3), again exponentially convergent;
//! * between two different bodies both kernels are smooth and the trapezoidal rule applies
//!   directly; the tip clustering keeps it accurate when two tips are close.
//!
//! The self blocks do not depend on the configuration (a rigid body's own geometry is fixed)
//! and are built once. The dense system `(1/2 I - K) Phi = -S G` for all 3N modes at once is
//! solved by a blocked LU decomposition with partial pivoting (the `faer` crate); the kernels
//! between two bodies are evaluated once per pair of nodes for both blocks `(i, k)` and `(k, i)`.
//!
//! # Exact derivatives with respect to the configuration
//! [`CoupledAddedMass::added_mass`] is generic over the scalar: with dual or hyper-dual
//! numbers in the body placements, the assembly carries the derivatives of the matrix
//! `A = A0 + A1 eps1 + A2 eps2 + A12 eps1 eps2` and of the right-hand side, and the solution
//! follows from one LU of `A0`: `A0 x0 = f0`, `A0 x1 = f1 - A1 x0`, `A0 x2 = f2 - A2 x0`,
//! `A0 x12 = f12 - A1 x2 - A2 x1 - A12 x0`. These are the exact derivatives of the discrete
//! added mass, so the linearisation and the equations of motion of [`crate::dynamics`] get
//! exact first and second derivatives of `M_f(theta)` through the same hyper-dual arithmetic
//! as the decoupled model.

use crate::error::{Error, Result};
use crate::kinematics::{Chain, Headings, Scalar};
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{MatMut, MatRef};
use nalgebra::DMatrix;
use num_dual::{Dual64, HyperDual64};
use std::f64::consts::PI;
use std::sync::{Arc, Mutex};

/// Smallest aspect ratio the coupled model resolves to its accuracy target with at most
/// [`MAX_POINTS`] points per ellipse (the two long sides of a slender ellipse are `2 b` apart,
/// and the mesh must resolve that distance).
pub const B_MIN_COUPLED: f64 = 0.05;
/// Largest aspect ratio of the coupled model (its mesh rule was calibrated up to it).
pub const B_MAX_COUPLED: f64 = 2.0;
/// Most boundary points per ellipse of the automatic resolution ([`Resolution::auto`]).
pub const MAX_POINTS: usize = 768;
/// Most boundary points per ellipse of an explicit resolution ([`Resolution::new`]: refinement
/// studies, whose references need more points than the automatic resolution uses).
pub const MAX_POINTS_EXPLICIT: usize = 1152;

/// Most unknowns (`links x points`) of the automatic solver's dense boundary-integral system:
/// the expansion of [`CoupledAddedMass`] holds about `37 n^2` bytes at `n` unknowns (measured:
/// 544 MB at N = 8, b = 0.05, gap 0.1, n = 3840), so 4096 keep it near 620 MB, within what a
/// browser's WebAssembly memory grants.
pub const MAX_UNKNOWNS: usize = 4096;

/// Cost of the LU factorisation in [`expansion_cost`], per cubed unknown.
const LU_COST: f64 = 0.013;
/// Cost of the derivative solves in [`expansion_cost`], per `N^3 n^2`.
const DERIVATIVE_COST: f64 = 0.11;

/// The cost of one expansion of the coupled added mass of `links` links at the straight chain
/// (the added mass and its first and second derivatives in the joint angles, what every
/// linearisation of the coupled model starts from), at the automatic resolution, in the units
/// of [`crate::map::EIGEN_COST_BUDGET`] (~1e-8 s of native computation each):
///
/// ```text
/// cost = 0.013 n^3 + 0.11 N^3 n^2,   n = N * Resolution::auto(b, gap).points
/// ```
///
/// the LU factorisation of the `n x n` system and, for each of the `~N^2 / 2` pairs of joint
/// angles, the hyper-dual assembly and the solves for the `3N` rigid modes (`O(N n^2)` each).
/// Fitted to `linkfish eig --hydro coupled --gap 0.1` (release build, one thread, load 2-4):
/// N = 4, b = 0.2: 0.09 s; N = 8: 0.90 s; N = 12: 6.4 s; N = 16: 20 s; N = 4, b = 0.05: 0.93 s;
/// N = 8, b = 0.05: 17 s; N = 12, b = 0.05 and N = 16, b = 0.05: over 60 s; checked at N = 6,
/// b = 0.1 (predicted 0.88 s, measured 1.1 s) and N = 10, b = 0.2 (2.1 s, measured 2.9 s).
pub fn expansion_cost(links: usize, b: f64, gap: f64) -> f64 {
    let n = (links * Resolution::auto(b, gap).points) as f64;
    let links = links as f64;
    LU_COST * n.powi(3) + DERIVATIVE_COST * links.powi(3) * n * n
}

/// Refuses up front a coupled added mass of `links` links at `b` and `gap` whose dense system
/// would exceed [`MAX_UNKNOWNS`] or whose expansion ([`expansion_cost`]) alone would exceed
/// [`crate::map::EIGEN_COST_BUDGET`] (about a minute).
pub fn check_cost(links: usize, b: f64, gap: f64) -> Result<()> {
    let points = Resolution::auto(b, gap).points;
    let n = links * points;
    let at = || {
        format!(
            "{links} links at b = {} and gap {}",
            crate::params::fmt_value(b),
            crate::params::fmt_value(gap)
        )
    };
    if n > MAX_UNKNOWNS {
        return Err(Error::input(
            "links",
            at(),
            format!(
                "too large for the coupled added mass: {links} x {points} = {n} boundary \
                 unknowns, at most {MAX_UNKNOWNS} (use fewer links, a larger b or gap, or \
                 hydro = decoupled)"
            ),
        ));
    }
    let cost = expansion_cost(links, b, gap);
    if cost > crate::map::EIGEN_COST_BUDGET {
        return Err(Error::input(
            "links",
            at(),
            format!(
                "too costly for the coupled added mass: about {:.0} s of computation, at most \
                 about {:.0} s (use fewer links, a larger b or gap, or hydro = decoupled)",
                cost * 1e-8,
                crate::map::EIGEN_COST_BUDGET * 1e-8
            ),
        ));
    }
    Ok(())
}

/// The mesh of one ellipse: `points` nodes (even) and the tip-clustering parameter `beta` in
/// `[0, 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Nodes per ellipse (even, at least 8).
    pub points: usize,
    /// Tip clustering `beta` of `w(s) = s - (beta / 2) sin 2s` (0: none).
    pub beta: f64,
}

impl Resolution {
    /// A checked resolution.
    pub fn new(points: usize, beta: f64) -> Result<Self> {
        if points < 8 || !points.is_multiple_of(2) || points > MAX_POINTS_EXPLICIT {
            return Err(Error::input(
                "points",
                points,
                format!("must be an even integer in [8, {MAX_POINTS_EXPLICIT}]"),
            ));
        }
        if !(beta.is_finite() && (0.0..0.95).contains(&beta)) {
            return Err(Error::input(
                "beta",
                crate::params::fmt_value(beta),
                "must be a finite number in [0, 0.95)",
            ));
        }
        Ok(Resolution { points, beta })
    }

    /// The resolution that meets the accuracy target (about 1e-10 relative in every entry of
    /// the added mass of a straight chain) for aspect ratio `b` and gap `gap`, calibrated by the
    /// refinement study of `docs/hydrodynamics.md` (the `hydro` tests check it), capped at
    /// [`MAX_POINTS`] (see [`Resolution::required_points`] and [`min_gap`]).
    pub fn auto(b: f64, gap: f64) -> Self {
        Resolution {
            points: Self::required_points(b, gap).min(MAX_POINTS),
            beta: Self::clustering(b, gap),
        }
    }

    /// Tip clustering of the automatic resolution: moderate, stronger when tips are close or
    /// flat (thick links, `b > 1`).
    fn clustering(b: f64, gap: f64) -> f64 {
        if gap >= 0.1 && b <= 1.0 { 0.5 } else { 0.8 }
    }

    /// Points per ellipse the accuracy target needs at aspect ratio `b` and gap `gap`
    /// (a multiple of 16, at least 64; may exceed [`MAX_POINTS`]):
    ///
    /// * the sides: the two long sides of a slender ellipse are `2 min(b, 1/b)` apart and the
    ///   mesh spacing must resolve that, `24 / min(b, 1/b)`, sparser under stronger clustering;
    /// * the tips: near a tip the neighbour is `gap` away and the flow varies on the scale of
    ///   the gap over a stretch `~ sqrt(gap rho)` of the boundary (`rho = b^2` the tip's radius
    ///   of curvature): `40 sqrt(b / gap)`, and below gap 0.1 (or for `b > 1`, whose tips are
    ///   flat) at least `32 b gap^-0.63`, the
    ///   power fitted to the points that reach 1e-11 as the gap halves from 0.1 to 0.00625 for
    ///   b = 0.2 ... 2 (each halving needs ~1.55 times the points).
    pub fn required_points(b: f64, gap: f64) -> usize {
        let beta = Self::clustering(b, gap);
        let thin = b.min(1.0 / b);
        let side = 24.0 / thin * (1.0 + beta) / 1.5;
        Self::round(side.max(Self::tip(b, gap)))
    }

    /// The tip part of [`Resolution::required_points`]: what two tips `gap` apart need.
    fn tip(b: f64, gap: f64) -> f64 {
        let g = gap.max(1e-6);
        let mut tip = 40.0 * (b / g).sqrt();
        if gap < 0.1 || b > 1.0 {
            tip = tip.max(32.0 * b * g.powf(-TIP_POWER));
        }
        tip
    }

    /// At least 64, in multiples of 16.
    fn round(points: f64) -> usize {
        (points.max(64.0).ceil() as usize).div_ceil(16) * 16
    }
}

/// Largest shift of a mesh's clusters from the tips ([`Mesh::new`]), radians of `t`.
const SHIFT_MAX: f64 = 0.3;

/// Exponent of the tip rule of [`Resolution::required_points`] below gap 0.1.
const TIP_POWER: f64 = 0.63;

/// Smallest gap between neighbouring tips at which the coupled model meets its accuracy target
/// for aspect ratio `b` within [`MAX_POINTS`] points per ellipse, and never below
/// [`crate::params::limits::GAP_MIN_COUPLED`]: the tip rule of
/// [`Resolution::required_points`] solved for the gap, `max((b / 24)^(1 / 0.63), b / 368.64)`,
/// rounded up to three significant digits (so that the value printed in an error is accepted).
pub fn min_gap(b: f64) -> f64 {
    let cap = MAX_POINTS as f64;
    let g = (32.0 * b / cap)
        .powf(1.0 / TIP_POWER)
        .max(b * (40.0 / cap).powi(2));
    let g = if g > 0.0 {
        // Divided by an exact power of ten, so that 645 / 1e5 prints as 0.00645.
        let digits = 2 - g.log10().floor() as i32;
        let scale = 10f64.powi(digits.abs());
        if digits >= 0 {
            (g * scale * (1.0 + 1e-12)).ceil() / scale
        } else {
            (g / scale * (1.0 + 1e-12)).ceil() * scale
        }
    } else {
        0.0
    };
    g.max(crate::params::limits::GAP_MIN_COUPLED)
}

/// The largest aspect ratio, to two decimals, at which [`min_gap`] is still its floor
/// [`GAP_MIN_COUPLED`](crate::params::limits::GAP_MIN_COUPLED) (0.85): the tip rule of
/// [`min_gap`] solved for `b` at that gap, rounded down. The help texts quote it.
pub fn b_max_at_gap_floor() -> f64 {
    let cap = MAX_POINTS as f64;
    let floor = crate::params::limits::GAP_MIN_COUPLED;
    let b = (cap / 32.0 * floor.powf(TIP_POWER)).min(floor / (40.0 / cap).powi(2));
    (b * 100.0).floor() / 100.0
}

/// One ellipse's mesh in its own frame and its configuration-independent blocks.
#[derive(Debug)]
struct Mesh {
    points: usize,
    /// The resolution and the shifts of the two clusters (see [`Mesh::new`]).
    key: (Resolution, [f64; 2]),
    /// Node positions `y(s_j)`.
    x: Vec<[f64; 2]>,
    /// Outward normals times `|y'|`: `nu = (y_2', -y_1')`.
    nu: Vec<[f64; 2]>,
    /// `|y'(s_j)|`.
    speed: Vec<f64>,
    /// Neumann data of the three modes, `g_m(s_j)`.
    g: [Vec<f64>; 3],
    /// `(1/2) I - K` within one body.
    a_self: DMatrix<f64>,
    /// `-S G` within one body (P x 3).
    rhs_self: DMatrix<f64>,
}

impl Mesh {
    /// The mesh `t(s) = s - (beta/2) sin 2s + (delta_1 + delta_2)/2 + (delta_1 - delta_2)/2 cos s`
    /// with `shift = (delta_1, delta_2)`: its two clusters sit at `t = delta_1` (the tip facing
    /// the next link) and `t = pi + delta_2` (the one facing the previous link), so that a bent
    /// chain's mesh can follow the closest points (`|delta| <= 0.3` keeps `t' > 0`); zero shifts
    /// give the straight chain's mesh, odd in `s`.
    fn new(b: f64, res: Resolution, shift: [f64; 2]) -> Self {
        let p = res.points;
        let n = p / 2;
        let h = PI / n as f64;
        let beta = res.beta;
        let (mean, half) = (0.5 * (shift[0] + shift[1]), 0.5 * (shift[0] - shift[1]));
        let mut x = Vec::with_capacity(p);
        let mut d1 = Vec::with_capacity(p);
        let mut d2 = Vec::with_capacity(p);
        for j in 0..p {
            let s = j as f64 * h;
            let (s2, c2) = (2.0 * s).sin_cos();
            let (s1, c1) = s.sin_cos();
            let w = s - 0.5 * beta * s2 + mean + half * c1;
            let w1 = 1.0 - beta * c2 - half * s1;
            let w2 = 2.0 * beta * s2 - half * c1;
            let (sw, cw) = w.sin_cos();
            // x(t) = (cos t, b sin t), x' = (-sin t, b cos t), x'' = (-cos t, -b sin t).
            let xp = [-sw, b * cw];
            let xpp = [-cw, -b * sw];
            x.push([cw, b * sw]);
            d1.push([xp[0] * w1, xp[1] * w1]);
            d2.push([xpp[0] * w1 * w1 + xp[0] * w2, xpp[1] * w1 * w1 + xp[1] * w2]);
        }
        let speed: Vec<f64> = d1.iter().map(|d| d[0].hypot(d[1])).collect();
        let nu: Vec<[f64; 2]> = d1.iter().map(|d| [d[1], -d[0]]).collect();
        let g: [Vec<f64>; 3] = [
            (0..p)
                .map(|j| (x[j][0] * nu[j][1] - x[j][1] * nu[j][0]) / speed[j])
                .collect(),
            (0..p).map(|j| nu[j][0] / speed[j]).collect(),
            (0..p).map(|j| nu[j][1] / speed[j]).collect(),
        ];
        // Kress's weights R_{i-j} for the logarithmic part, by the offset (i - j) mod 2n.
        let kress: Vec<f64> = (0..p)
            .map(|d| {
                let t = d as f64 * h;
                let mut r = 0.0;
                for m in 1..n {
                    r += (m as f64 * t).cos() / m as f64;
                }
                -2.0 * h * r - PI / (n * n) as f64 * (n as f64 * t).cos()
            })
            .collect();
        let mut a_self = DMatrix::zeros(p, p);
        let mut s_self = DMatrix::zeros(p, p);
        for i in 0..p {
            for j in 0..p {
                let (l, m2) = if i == j {
                    let cross = d1[i][0] * d2[i][1] - d1[i][1] * d2[i][0];
                    let sp2 = speed[i] * speed[i];
                    (-cross / (4.0 * PI * sp2), -speed[i] * sp2.ln() / (4.0 * PI))
                } else {
                    let dx = [x[i][0] - x[j][0], x[i][1] - x[j][1]];
                    let r2 = dx[0] * dx[0] + dx[1] * dx[1];
                    let l = (dx[0] * nu[j][0] + dx[1] * nu[j][1]) / (2.0 * PI * r2);
                    let half = 0.5 * (i as f64 - j as f64) * h;
                    let sin2 = 4.0 * half.sin() * half.sin();
                    (l, -speed[j] * (r2 / sin2).ln() / (4.0 * PI))
                };
                let m1 = -speed[j] / (4.0 * PI);
                a_self[(i, j)] = if i == j { 0.5 } else { 0.0 } - h * l;
                s_self[(i, j)] = kress[(i + p - j) % p] * m1 + h * m2;
            }
        }
        let mut gmat = DMatrix::zeros(p, 3);
        for m in 0..3 {
            for j in 0..p {
                gmat[(j, m)] = g[m][j];
            }
        }
        let rhs_self = -(&s_self * &gmat);
        Mesh {
            points: p,
            key: (res, shift),
            x,
            nu,
            speed,
            g,
            a_self,
            rhs_self,
        }
    }
}

/// Scalars the boundary integral solver carries derivatives in: `f64`, `Dual64` and
/// `HyperDual64`, seen as `1`, `2` or `4` real parts indexed by a bit mask of their
/// infinitesimals (`0` the real part, `1` = eps1, `2` = eps2, `3` = eps1 eps2).
pub trait Parts: Scalar {
    /// Number of real parts: 1, 2 or 4.
    const PARTS: usize;
    /// The real part with bit mask `k`.
    fn part(&self, k: usize) -> f64;
    /// The number with the given parts (unused ones ignored).
    fn from_parts(p: &[f64]) -> Self;
}

impl Parts for f64 {
    const PARTS: usize = 1;
    fn part(&self, _k: usize) -> f64 {
        *self
    }
    fn from_parts(p: &[f64]) -> Self {
        p[0]
    }
}

impl Parts for Dual64 {
    const PARTS: usize = 2;
    fn part(&self, k: usize) -> f64 {
        if k == 0 { self.re } else { self.eps }
    }
    fn from_parts(p: &[f64]) -> Self {
        Dual64::new(p[0], p[1])
    }
}

impl Parts for HyperDual64 {
    const PARTS: usize = 4;
    fn part(&self, k: usize) -> f64 {
        match k {
            0 => self.re,
            1 => self.eps1,
            2 => self.eps2,
            _ => self.eps1eps2,
        }
    }
    fn from_parts(p: &[f64]) -> Self {
        HyperDual64::new(p[0], p[1], p[2], p[3])
    }
}

/// The factorisation of the system matrix `A0 = 1/2 I - K` at one configuration.
///
/// The straight chain (centres on the common `x` axis, equally spaced, headings zero) is mapped
/// onto itself by two commuting involutions, and `A0` commutes with the permutations of the
/// nodes that they induce ([`Symmetry`]): the reflection `y -> -y` (node `j` of each ellipse
/// onto node `P - j`: `t -> -t`, since `w(s)` is odd) and the chain's reversal, the turn by pi
/// about its middle (body `i` onto body `N - 1 - i`, node `j` onto node `P/2 - j`:
/// `t -> pi - t`, since `w(pi - s) = pi - w(s)`). Together they form the group
/// `G = {1, R, V, RV}` (Klein's four-group), whose four characters `chi` (`chi(R), chi(V)` each
/// `+-1`) split every vector into parts with `u(g x) = chi(g) u(x)`, and the system into four
/// independent systems on representatives of the orbits of the nodes (Fassler & Stiefel,
/// *Group Theoretical Methods and Their Applications*, Birkhauser 1992, Ch. 2):
///
/// ```text
/// E_chi[r, s] = (1 / |H_s|) sum_{g in G} chi(g) A0[r, g s],    f_chi(r) = (1 / 4) sum_g chi(g) f(g r),
/// ```
///
/// `H_s` the elements fixing `s` (an orbit whose stabiliser `chi` is not trivial on carries no
/// part of that `chi`). The four systems have about `N P / 4` unknowns each, so their LUs cost
/// a sixteenth of the full one each (the equations are exactly those of the full system, split).
///
/// Each LU is `faer`'s blocked LU with partial pivoting (`PartialPivLu`): its trailing updates
/// are matrix products, several times faster than an unblocked LU at the sizes here (3P = 384
/// unknowns for three links at b = 0.2, 1728 at b = 0.05).
#[derive(Debug)]
enum Factorization {
    Full(Lu),
    Symmetric {
        symmetry: Symmetry,
        /// [`Symmetry::orbits`].
        orbits: Vec<(usize, usize, usize)>,
        /// One system per character `chi` (indexed by its bits: bit 0 set if `chi(R) = -1`,
        /// bit 1 if `chi(V) = -1`).
        sectors: Vec<Sector>,
    },
}

/// The permutations of the nodes (`body * P + node`) of a straight chain of `bodies` ellipses
/// of `points` nodes each under the group `{1, R, V, RV}` of [`Factorization`] (or `{1, R}`
/// without the reversal, for centres not equally spaced): element `e` applies the reflection
/// `R` if bit 0 is set and the reversal `V` if bit 1 is.
#[derive(Debug, Clone, Copy)]
struct Symmetry {
    bodies: usize,
    points: usize,
    reversal: bool,
}

impl Symmetry {
    /// The group's elements (as bit masks), also the characters' indices.
    fn elements(self) -> std::ops::Range<usize> {
        0..if self.reversal { 4 } else { 2 }
    }

    /// The image of node `g` under element `e`.
    fn act(self, e: usize, g: usize) -> usize {
        let p = self.points;
        let (mut i, mut j) = (g / p, g % p);
        if e & 2 != 0 {
            i = self.bodies - 1 - i;
            j = (p / 2 + p - j) % p;
        }
        if e & 1 != 0 {
            j = (p - j) % p;
        }
        i * p + j
    }

    /// The character `chi_s(e) = (-1)^(popcount(s & e))`.
    fn chi(s: usize, e: usize) -> f64 {
        if (s & e).count_ones().is_multiple_of(2) {
            1.0
        } else {
            -1.0
        }
    }

    /// The nodes' orbits: for each node its representative (the smallest node of its orbit)
    /// and an element taking the representative onto it, and the size of its stabiliser.
    fn orbits(self) -> Vec<(usize, usize, usize)> {
        (0..self.bodies * self.points)
            .map(|g| {
                let rep = self.elements().map(|e| self.act(e, g)).min().unwrap_or(g);
                let elem = self
                    .elements()
                    .find(|&e| self.act(e, rep) == g)
                    .unwrap_or(0);
                let fixed = self.elements().filter(|&e| self.act(e, g) == g).count();
                (rep, elem, fixed)
            })
            .collect()
    }
}

/// One of the four systems of [`Factorization::Symmetric`].
#[derive(Debug)]
struct Sector {
    /// The representatives (nodes) whose orbits carry this character, in order.
    reps: Vec<usize>,
    /// Each node's position in `reps`, or `usize::MAX` if its orbit carries none.
    position: Vec<usize>,
    lu: Lu,
}

/// A dense LU with partial pivoting of a nonsingular square matrix.
#[derive(Debug)]
struct Lu(PartialPivLu<f64>);

impl Lu {
    /// Factorises `m`; `None` if a pivot is zero or not finite (singular or bad input).
    fn new(m: &DMatrix<f64>) -> Option<Self> {
        let lu =
            MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols()).partial_piv_lu();
        let u = lu.U();
        (0..u.nrows())
            .all(|i| {
                let d = u[(i, i)];
                d != 0.0 && d.is_finite()
            })
            .then_some(Lu(lu))
    }

    /// Solves `A X = rhs` in place.
    fn solve_mut(&self, rhs: &mut DMatrix<f64>) {
        let (r, c) = rhs.shape();
        self.0.solve_in_place(MatMut::from_column_major_slice_mut(
            rhs.as_mut_slice(),
            r,
            c,
        ));
    }
}

impl Factorization {
    /// Factorises `a0` (`bodies * points` square), split by `symmetry` if any.
    fn new(a0: &DMatrix<f64>, symmetry: Option<Symmetry>) -> Option<Self> {
        let Some(symmetry) = symmetry else {
            return Lu::new(a0).map(Factorization::Full);
        };
        let orbits = symmetry.orbits();
        let dim = symmetry.bodies * symmetry.points;
        let mut sectors = Vec::with_capacity(4);
        for s in symmetry.elements() {
            // An orbit carries chi_s iff chi_s is 1 on its stabiliser.
            let carries = |g: usize| {
                symmetry
                    .elements()
                    .all(|e| symmetry.act(e, g) != g || Symmetry::chi(s, e) > 0.0)
            };
            let reps: Vec<usize> = (0..dim)
                .filter(|&g| orbits[g].0 == g && carries(g))
                .collect();
            let mut position = vec![usize::MAX; dim];
            for (q, &r) in reps.iter().enumerate() {
                position[r] = q;
            }
            let mut e_mat = DMatrix::zeros(reps.len(), reps.len());
            // Column by column (the matrices are column-major).
            for (qs, &col) in reps.iter().enumerate() {
                let weight = 1.0 / orbits[col].2 as f64;
                for e in symmetry.elements() {
                    let image = symmetry.act(e, col);
                    let w = weight * Symmetry::chi(s, e);
                    for (qr, &row) in reps.iter().enumerate() {
                        e_mat[(qr, qs)] += w * a0[(row, image)];
                    }
                }
            }
            sectors.push(Sector {
                reps,
                position,
                lu: Lu::new(&e_mat)?,
            });
        }
        Some(Factorization::Symmetric {
            symmetry,
            orbits,
            sectors,
        })
    }

    /// Solves `A0 X = rhs` in place.
    fn solve_mut(&self, rhs: &mut DMatrix<f64>) {
        match self {
            Factorization::Full(lu) => lu.solve_mut(rhs),
            Factorization::Symmetric {
                symmetry,
                orbits,
                sectors,
            } => {
                let cols = rhs.ncols();
                let order = symmetry.elements().len() as f64;
                let parts: Vec<DMatrix<f64>> = sectors
                    .iter()
                    .enumerate()
                    .map(|(s, sector)| {
                        let mut f = DMatrix::zeros(sector.reps.len(), cols);
                        for c in 0..cols {
                            for (q, &r) in sector.reps.iter().enumerate() {
                                f[(q, c)] = symmetry
                                    .elements()
                                    .map(|e| Symmetry::chi(s, e) * rhs[(symmetry.act(e, r), c)])
                                    .sum::<f64>()
                                    / order;
                            }
                        }
                        sector.lu.solve_mut(&mut f);
                        f
                    })
                    .collect();
                for c in 0..cols {
                    for (g, &(rep, elem, _)) in orbits.iter().enumerate() {
                        let mut u = 0.0;
                        for (s, (sector, x)) in sectors.iter().zip(&parts).enumerate() {
                            let q = sector.position[rep];
                            if q != usize::MAX {
                                u += Symmetry::chi(s, elem) * x[(q, c)];
                            }
                        }
                        rhs[(g, c)] = u;
                    }
                }
            }
        }
    }
}

type Factor = Arc<Factorization>;

/// The coupled added mass of a chain of N ellipses of aspect ratio `b` whose neighbouring tips
/// are `gap` apart in the straight chain.
#[derive(Debug)]
pub struct CoupledAddedMass {
    links: usize,
    b: f64,
    gap: f64,
    resolution: Resolution,
    mesh: Arc<Mesh>,
    /// Whether a configuration whose links come closer than `gap` gets the finer mesh of
    /// [`Resolution::auto`] for its smallest separation (the automatic solver of
    /// [`CoupledAddedMass::new`]; an explicit resolution keeps its mesh everywhere).
    adaptive: bool,
    /// Whether bent configurations get meshes clustered at each link's closest points to its
    /// neighbours (the automatic solver where it needs more points than the straight chain's,
    /// or any solver after [`CoupledAddedMass::following_configuration`]).
    follow: bool,
    /// The meshes built recently for bent configurations (a few, most recent last).
    finer: Mutex<Vec<Arc<Mesh>>>,
    /// The last configuration's factorisation (keyed by the bodies' real placements): the
    /// equations of motion evaluate several derivatives at one configuration.
    cache: Mutex<Option<(Vec<f64>, Factor)>>,
    /// The second-order Taylor expansion at the straight chain, computed on first use.
    taylor: Mutex<Option<Arc<Taylor>>>,
    /// How many dense factorisations this solver has made (each a full solve).
    factorizations: std::sync::atomic::AtomicUsize,
    /// Whether symmetric configurations use the split factorisation ([`Factorization`]).
    reflection: bool,
    /// How many of the factorisations were split by the reflection.
    reflected: std::sync::atomic::AtomicUsize,
}

/// `M_f(theta) = M0 + sum_j M_j theta_j + 1/2 sum_jl M_jl theta_j theta_l` about the straight
/// chain, in the joint angles (the added mass in body frames depends only on the bodies'
/// relative placement, i.e. on `theta`, whichever link is the reference).
#[derive(Debug)]
struct Taylor {
    m0: Vec<f64>,
    /// `d[j]` = dM_f / dtheta_j.
    d: Vec<Vec<f64>>,
    /// `dd[j * (N - 1) + l]` = d^2 M_f / dtheta_j dtheta_l.
    dd: Vec<Vec<f64>>,
}

impl CoupledAddedMass {
    /// The solver for `links` ellipses of aspect ratio `b`, tips `gap` apart, at the resolution
    /// [`Resolution::auto`].
    ///
    /// Fails for a gap below [`min_gap`]`(b)` between separate links (the mesh would need more
    /// than [`MAX_POINTS`] points per ellipse), and for a system of more than [`MAX_UNKNOWNS`]
    /// unknowns or an expansion beyond the cost budget ([`check_cost`]).
    pub fn new(links: usize, b: f64, gap: f64) -> Result<Self> {
        if links > 1 && gap.is_finite() && b.is_finite() && gap < min_gap(b) {
            return Err(Error::input(
                "gap",
                crate::params::fmt_value(gap),
                format!(
                    "the coupled added mass at b = {} needs gap >= {} (a thinner gap needs more \
                     than {MAX_POINTS} boundary points per ellipse)",
                    crate::params::fmt_value(b),
                    crate::params::fmt_value(min_gap(b))
                ),
            ));
        }
        let mut solver = Self::with_resolution(links, b, gap, Resolution::auto(b, gap))?;
        check_cost(links, b, gap)?;
        solver.adaptive = true;
        Ok(solver)
    }

    /// The solver at a chosen resolution (refinement studies).
    pub fn with_resolution(links: usize, b: f64, gap: f64, resolution: Resolution) -> Result<Self> {
        crate::params::check_count("links", links, 1, crate::params::limits::MAX_LINKS)?;
        crate::params::check_range("b", b, B_MIN_COUPLED, B_MAX_COUPLED).map_err(|_| {
            Error::input(
                "b",
                crate::params::fmt_value(b),
                format!("the coupled added mass needs b in [{B_MIN_COUPLED}, {B_MAX_COUPLED}]"),
            )
        })?;
        crate::params::check_gap(gap)?;
        if links > 1 && gap < crate::params::limits::GAP_MIN_COUPLED {
            return Err(Error::input(
                "gap",
                crate::params::fmt_value(gap),
                format!(
                    "the coupled added mass needs gap >= {} between separate tips",
                    crate::params::limits::GAP_MIN_COUPLED
                ),
            ));
        }
        Ok(CoupledAddedMass {
            links,
            b,
            gap,
            resolution,
            mesh: Arc::new(Mesh::new(b, resolution, [0.0, 0.0])),
            adaptive: false,
            follow: false,
            finer: Mutex::new(Vec::new()),
            cache: Mutex::new(None),
            taylor: Mutex::new(None),
            factorizations: std::sync::atomic::AtomicUsize::new(0),
            reflection: true,
            reflected: std::sync::atomic::AtomicUsize::new(0),
        })
    }

    /// The same solver with meshes that follow the configuration at every bent state: each
    /// link's points clustered at its closest points to its neighbours, with the solver's number
    /// of points (refinement studies of bent chains; the automatic solver does so where it
    /// needs more points than the straight chain's).
    pub fn following_configuration(mut self) -> Self {
        self.follow = true;
        self
    }

    /// The same solver without the reflection splitting of symmetric configurations: every
    /// system is factorised whole (the slow reference the split solve is tested against).
    pub fn without_reflection(mut self) -> Self {
        self.reflection = false;
        self
    }

    /// Number of bodies.
    pub fn links(&self) -> usize {
        self.links
    }

    /// Aspect ratio.
    pub fn b(&self) -> f64 {
        self.b
    }

    /// Gap between neighbouring tips.
    pub fn gap(&self) -> f64 {
        self.gap
    }

    /// How many dense factorisations (direct solves at a new configuration) were made so far.
    pub fn factorizations(&self) -> usize {
        self.factorizations
            .load(std::sync::atomic::Ordering::Relaxed)
    }

    /// How many of [`CoupledAddedMass::factorizations`] were split by the symmetry of a
    /// straight chain (four quarter-size LUs instead of one, or two half-size ones where the
    /// centres are not equally spaced).
    pub fn reflected_factorizations(&self) -> usize {
        self.reflected.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// The mesh resolution of the straight chain (bent configurations whose links come closer
    /// than `gap` get a finer one: [`CoupledAddedMass::resolution_at`]).
    pub fn resolution(&self) -> Resolution {
        self.resolution
    }

    /// The smallest distance between any two links' boundaries for bodies at `placements`
    /// (`(x, y, cos alpha, sin alpha)` each), with the pair: 0 if two overlap or touch. Pairs
    /// whose centres are too far apart to come closer than `gap` are not searched, so a value
    /// above `gap` is only a lower bound (infinite if no pair was searched).
    pub fn separation(&self, placements: &[[f64; 4]]) -> (f64, usize, usize) {
        let pose = |q: &[f64; 4]| [q[0], q[1], q[3].atan2(q[2])];
        let mut best = (f64::INFINITY, 0, 0);
        for i in 0..placements.len() {
            for k in i + 1..placements.len() {
                // Only links that may come closer than `gap` matter (and cost a search).
                let (qi, qk) = (&placements[i], &placements[k]);
                let centres = (qi[0] - qk[0]).hypot(qi[1] - qk[1]);
                if centres - 2.0 * self.b.max(1.0) > self.gap {
                    continue;
                }
                let d = crate::contact::link_distance(self.b, pose(qi), pose(qk)).0;
                if d < best.0 {
                    best = (d, i, k);
                }
            }
        }
        best
    }

    /// The resolution a solve at `placements` uses: the straight chain's, or, where the links
    /// come closer than `gap` (a bent chain closes the gap between neighbouring tips to about
    /// `gap - (b^2 + gap/2) theta^2 / 4`), the automatic resolution of that smallest
    /// separation if it has more points. Fails where the links overlap, and (for the automatic
    /// solver) where they come closer than [`min_gap`]`(b)`: the accuracy target could not be
    /// met there.
    pub fn resolution_at(&self, placements: &[[f64; 4]]) -> Result<Resolution> {
        let (d, i, k) = self.separation(placements);
        if d <= 0.0 {
            return Err(Error::input(
                "theta",
                format!("links {} and {} overlapping", i + 1, k + 1),
                "the coupled added mass needs separate bodies",
            ));
        }
        // (The straight chain's separation is `gap` to rounding.)
        if !self.adaptive || d >= self.gap * (1.0 - 1e-9) {
            return Ok(self.resolution);
        }
        let floor = min_gap(self.b);
        if d < floor {
            return Err(Error::input(
                "theta",
                format!("links {} and {} {d:.2e} apart", i + 1, k + 1),
                format!(
                    "the coupled added mass at b = {} resolves links down to {} apart (closer \
                     links need more than {MAX_POINTS} boundary points per ellipse)",
                    crate::params::fmt_value(self.b),
                    crate::params::fmt_value(floor)
                ),
            ));
        }
        // Bending changes only how close the links come, not what their sides need: the
        // straight chain's mesh serves while it has the points the tips at `d` need.
        Ok(
            if Resolution::round(Resolution::tip(self.b, d)) > self.resolution.points {
                let finer = Resolution::auto(self.b, d);
                Resolution {
                    points: finer.points.max(self.resolution.points),
                    ..finer
                }
            } else {
                self.resolution
            },
        )
    }

    /// Each body's mesh for a solve at `placements`: the straight chain's, or at a bent state
    /// that needs more points ([`CoupledAddedMass::resolution_at`]) or for a solver that
    /// follows the configuration, meshes of that resolution clustered at each link's closest
    /// points to its neighbours (the shifts of [`Mesh::new`], from [`crate::contact::link_distance`]).
    fn meshes_at(&self, placements: &[[f64; 4]]) -> Result<Vec<Arc<Mesh>>> {
        let n = placements.len();
        let res = self.resolution_at(placements)?;
        let bent = (0..n).any(|i| placements[i][1] != 0.0 || placements[i][3] != 0.0);
        if !bent || !(self.follow || res != self.resolution) {
            return Ok(vec![self.mesh.clone(); n]);
        }
        let pose = |q: &[f64; 4]| [q[0], q[1], q[3].atan2(q[2])];
        let mut shift = vec![[0.0f64; 2]; n];
        for i in 0..n.saturating_sub(1) {
            let (_, t1, t2) = crate::contact::link_distance(
                self.b,
                pose(&placements[i]),
                pose(&placements[i + 1]),
            );
            let wrap = |t: f64| t - 2.0 * PI * (t / (2.0 * PI)).round();
            shift[i][0] = wrap(t1).clamp(-SHIFT_MAX, SHIFT_MAX);
            shift[i + 1][1] = wrap(t2 - PI).clamp(-SHIFT_MAX, SHIFT_MAX);
        }
        let mut cache = self.finer.lock().unwrap_or_else(|e| e.into_inner());
        Ok(shift
            .iter()
            .map(|&sh| {
                if let Some(m) = cache.iter().find(|m| m.key == (res, sh)) {
                    return m.clone();
                }
                let m = Arc::new(Mesh::new(self.b, res, sh));
                if cache.len() >= 8 {
                    cache.remove(0);
                }
                cache.push(m.clone());
                m
            })
            .collect())
    }

    /// The 3N x 3N fluid added mass (row-major) for the chain `chain` (whose arm must be
    /// `1 + gap / 2`) with relative headings `h`, rows and columns body by body as
    /// `(Omega, v_x, v_y)` in that body's frame at its centre, in paper units.
    ///
    /// Generic over [`Parts`]: dual numbers in `h` give its exact derivatives. Fails if two
    /// bodies overlap or touch (the fluid region is then not a domain the solver can mesh).
    pub fn added_mass<T: Parts>(&self, chain: &Chain, h: &Headings<T>) -> Result<Vec<T>> {
        let n = self.links;
        debug_assert_eq!(chain.links(), n);
        let straight = h.sin.iter().all(|s| s.re() == 0.0) && h.cos.iter().all(|c| c.re() == 1.0);
        if straight && (n > 1 || T::PARTS > 1) {
            // The straight chain (the linearisation asks for its value and its derivatives):
            // exact from the cached second-order expansion, whose value and first and second
            // derivatives are those of the discrete added mass (one hyper-dual solve serves
            // them all).
            let taylor = self.taylor()?;
            if T::PARTS == 1 {
                return Ok(taylor.m0.iter().map(|&v| T::from(v)).collect());
            }
            let joints = n - 1;
            // theta_j = phi_{j+1} - phi_j = asin(sin phi_{j+1} cos phi_j - cos phi_{j+1} sin phi_j).
            let theta: Vec<T> = (0..joints)
                .map(|j| (h.sin[j + 1] * h.cos[j] - h.cos[j + 1] * h.sin[j]).asin())
                .collect();
            let mut out: Vec<T> = taylor.m0.iter().map(|&v| T::from(v)).collect();
            for i in 0..joints {
                for (o, &d) in out.iter_mut().zip(&taylor.d[i]) {
                    *o += theta[i] * d;
                }
                for l in 0..joints {
                    let pp = theta[i] * theta[l] * 0.5;
                    for (o, &d) in out.iter_mut().zip(&taylor.dd[i * joints + l]) {
                        *o += pp * d;
                    }
                }
            }
            return Ok(out);
        }
        let centres = chain.relative_positions_from(h);
        let placements: Vec<[T; 4]> = (0..n)
            .map(|i| [centres[i][0], centres[i][1], h.cos[i], h.sin[i]])
            .collect();
        self.added_mass_at_placements(&placements)
    }

    /// The added mass for bodies placed at `(x, y, cos alpha, sin alpha)` each.
    pub fn added_mass_at_placements<T: Parts>(&self, placements: &[[T; 4]]) -> Result<Vec<T>> {
        self.solve(placements, true)
    }

    fn solve<T: Parts>(&self, placements: &[[T; 4]], symmetrise: bool) -> Result<Vec<T>> {
        let n = self.links;
        assert_eq!(placements.len(), n);
        let key: Vec<f64> = placements.iter().flatten().map(|v| v.re()).collect();
        let real: Vec<[f64; 4]> = key.chunks(4).map(|q| [q[0], q[1], q[2], q[3]]).collect();
        let meshes = self.meshes_at(&real)?;
        let p = meshes[0].points;
        let dim = n * p;
        let modes = 3 * n;
        let parts = T::PARTS;
        // Nodes and normals of every body in the common frame.
        let mut xs: Vec<[T; 2]> = Vec::with_capacity(dim);
        let mut nus: Vec<[T; 2]> = Vec::with_capacity(dim);
        for (q, mesh) in placements.iter().zip(&meshes) {
            let [cx, cy, c, s] = *q;
            for j in 0..p {
                let [x, y] = mesh.x[j];
                let [u, v] = mesh.nu[j];
                xs.push([cx + c * x - s * y, cy + s * x + c * y]);
                nus.push([c * u - s * v, s * u + c * v]);
            }
        }
        let h = 2.0 * PI / p as f64;
        let mut a: Vec<DMatrix<f64>> = (0..parts).map(|_| DMatrix::zeros(dim, dim)).collect();
        let mut f: Vec<DMatrix<f64>> = (0..parts).map(|_| DMatrix::zeros(dim, modes)).collect();
        for (i, mesh) in meshes.iter().enumerate() {
            a[0].view_mut((i * p, i * p), (p, p))
                .copy_from(&mesh.a_self);
            f[0].view_mut((i * p, 3 * i), (p, 3))
                .copy_from(&mesh.rhs_self);
        }
        let dl = -h / (2.0 * PI);
        let sl = -h / (4.0 * PI);
        // Each pair of bodies i < k once: the two blocks (i, k) and (k, i) share the distances
        // and their logarithms (`x_k - x_i = -(x_i - x_k)` exactly). Tiles of nodes keep the
        // writes of the transposed block in cache; every sum still runs in node order.
        const TILE: usize = 32;
        let mut sg_i = vec![[T::zero(); 3]; p];
        let mut sg_k = vec![[T::zero(); 3]; p];
        for i in 0..n {
            for k in i + 1..n {
                let (mi, mk) = (&meshes[i], &meshes[k]);
                sg_i.iter_mut().for_each(|v| *v = [T::zero(); 3]);
                sg_k.iter_mut().for_each(|v| *v = [T::zero(); 3]);
                for p0 in (0..p).step_by(TILE) {
                    for q0 in (0..p).step_by(TILE) {
                        for (pi, si) in sg_i.iter_mut().enumerate().skip(p0).take(TILE) {
                            let row = i * p + pi;
                            let (xi, nui) = (xs[row], nus[row]);
                            let wi = sl * mi.speed[pi];
                            for (qk, sk) in sg_k.iter_mut().enumerate().skip(q0).take(TILE) {
                                let col = k * p + qk;
                                let dx = xi[0] - xs[col][0];
                                let dy = xi[1] - xs[col][1];
                                let r2 = dx * dx + dy * dy;
                                let w = r2.recip() * dl;
                                // The double layer of body k seen from body i, and of i from k.
                                let kik = (dx * nus[col][0] + dy * nus[col][1]) * w;
                                let kki = (dx * nui[0] + dy * nui[1]) * -w;
                                for (c, m) in a.iter_mut().enumerate() {
                                    m[(row, col)] = kik.part(c);
                                    m[(col, row)] = kki.part(c);
                                }
                                // -S g: the single layer times the Neumann data of the other body.
                                let lr = r2.ln();
                                let (ks_ik, ks_ki) = (lr * (sl * mk.speed[qk]), lr * wi);
                                for m in 0..3 {
                                    si[m] -= ks_ik * mk.g[m][qk];
                                    sk[m] -= ks_ki * mi.g[m][pi];
                                }
                            }
                        }
                    }
                }
                for (body, other, sums) in [(i, k, &sg_i), (k, i, &sg_k)] {
                    for (q, sq) in sums.iter().enumerate() {
                        for (m, v) in sq.iter().enumerate() {
                            for (c, fm) in f.iter_mut().enumerate() {
                                fm[(body * p + q, 3 * other + m)] = v.part(c);
                            }
                        }
                    }
                }
            }
        }
        let same_meshes = meshes.iter().all(|m| Arc::ptr_eq(m, &meshes[0]));
        let lu = self.factor(&key, &a[0], p, same_meshes)?;
        // Solve part by part: x_k = A0^-1 (f_k - sum over nonempty submasks j of k of A_j x_{k-j}).
        // The parts j >= 1 of the matrix vanish in the diagonal blocks (a body's own geometry
        // does not move), so only the blocks between different bodies are multiplied.
        let mut x: Vec<DMatrix<f64>> = Vec::with_capacity(parts);
        for (k, fk) in f.iter_mut().enumerate() {
            let mut rhs = std::mem::replace(fk, DMatrix::zeros(0, 0));
            for j in (1..=k).filter(|&j| j & k == j) {
                for (i, q) in (0..n).flat_map(|i| (0..n).map(move |q| (i, q))) {
                    if i != q {
                        rhs.view_mut((i * p, 0), (p, modes)).gemm(
                            -1.0,
                            &a[j].view((i * p, q * p), (p, p)),
                            &x[k ^ j].view((q * p, 0), (p, modes)),
                            1.0,
                        );
                    }
                }
            }
            lu.solve_mut(&mut rhs);
            x.push(rhs);
        }
        // M[(i,m),(k,l)] = -(1/pi) sum_p (2 pi / P) |y'_p| g_m(p) phi_{k,l}(i, p).
        let scale = -2.0 / p as f64;
        let mut out = vec![T::zero(); modes * modes];
        let mut buf = [0.0; 4];
        for (i, mesh) in meshes.iter().enumerate() {
            for m in 0..3 {
                let r = 3 * i + m;
                for c in 0..modes {
                    for (kp, xk) in x.iter().enumerate() {
                        let mut s = 0.0;
                        for j in 0..p {
                            s += mesh.speed[j] * mesh.g[m][j] * xk[(i * p + j, c)];
                        }
                        buf[kp] = s * scale;
                    }
                    out[r * modes + c] = T::from_parts(&buf[..parts]);
                }
            }
        }
        // The discrete matrix is symmetric to the discretisation error; return its symmetric part.
        for r in 0..modes * usize::from(symmetrise) {
            for c in r + 1..modes {
                let s = (out[r * modes + c] + out[c * modes + r]) * 0.5;
                out[r * modes + c] = s;
                out[c * modes + r] = s;
            }
        }
        if !out.iter().all(|v| v.re().is_finite()) {
            return Err(Error::Singular {
                what: "the boundary integral system",
            });
        }
        Ok(out)
    }

    /// The added mass at joint angles `theta` (straight chain for zeros), as a matrix.
    pub fn added_mass_at(&self, theta: &[f64]) -> Result<DMatrix<f64>> {
        let chain = Chain::new(self.links, 0)?.with_gap(self.gap);
        let m = self.added_mass(&chain, &chain.headings(theta))?;
        Ok(DMatrix::from_row_slice(3 * self.links, 3 * self.links, &m))
    }

    /// The discrete added mass before symmetrisation, for bodies at `placements`: its
    /// asymmetry measures the discretisation error (the tests check it).
    pub fn raw_added_mass_at_placements(&self, placements: &[[f64; 4]]) -> Result<DMatrix<f64>> {
        let m = self.solve(placements, false)?;
        Ok(DMatrix::from_row_slice(3 * self.links, 3 * self.links, &m))
    }

    fn taylor(&self) -> Result<Arc<Taylor>> {
        let mut slot = self.taylor.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(t) = slot.as_ref() {
            return Ok(t.clone());
        }
        let n = self.links;
        let joints = n - 1;
        let chain = Chain::new(n, 0)?.with_gap(self.gap);
        let dim = 9 * n * n;
        let mut d = vec![vec![0.0; dim]; joints];
        let mut dd = vec![vec![0.0; dim]; joints * joints];
        // The value M0 is the real part of the first hyper-dual solve (the same arithmetic as
        // a real solve, bit for bit); one link has no joint and takes a real solve.
        let mut m0 = None;
        // One hyper-dual solve per pair of joints i <= l, except the pairs that the chain's
        // reversal maps onto a pair solved before ([`reversed`]): N = 3 needs 2 solves of 3.
        let mirror = |j: usize| joints - 1 - j;
        for i in 0..joints {
            for l in i..joints {
                let (mi, ml) = (mirror(l), mirror(i));
                if (mi, ml) < (i, l) {
                    // d^2 M / dtheta_i dtheta_l = R[d^2 M / dtheta_mi dtheta_ml] (the first
                    // derivatives come from the pairs (j, mirror(j)), which map onto themselves).
                    let r = reversed(n, &dd[mi * joints + ml]);
                    dd[i * joints + l].clone_from(&r);
                    dd[l * joints + i] = r;
                    continue;
                }
                let theta: Vec<HyperDual64> = (0..joints)
                    .map(|q| {
                        HyperDual64::new(
                            0.0,
                            if q == i { 1.0 } else { 0.0 },
                            if q == l { 1.0 } else { 0.0 },
                            0.0,
                        )
                    })
                    .collect();
                let h = chain.headings(&theta);
                let centres = chain.relative_positions_from(&h);
                let placements: Vec<[HyperDual64; 4]> = (0..n)
                    .map(|q| [centres[q][0], centres[q][1], h.cos[q], h.sin[q]])
                    .collect();
                let m = self.solve(&placements, true)?;
                m0.get_or_insert_with(|| m.iter().map(|v| v.re).collect::<Vec<f64>>());
                for e in 0..dim {
                    d[i][e] = m[e].eps1;
                    d[l][e] = m[e].eps2;
                    dd[i * joints + l][e] = m[e].eps1eps2;
                    dd[l * joints + i][e] = m[e].eps1eps2;
                }
            }
        }
        let m0 = match m0 {
            Some(m0) => m0,
            None => {
                let straight: Vec<[f64; 4]> = (0..n)
                    .map(|q| [2.0 * chain.arm() * q as f64, 0.0, 1.0, 0.0])
                    .collect();
                self.solve(&straight, true)?
            }
        };
        let t = Arc::new(Taylor { m0, d, dd });
        *slot = Some(t.clone());
        Ok(t)
    }

    fn factor(
        &self,
        key: &[f64],
        a0: &DMatrix<f64>,
        points: usize,
        same_meshes: bool,
    ) -> Result<Factor> {
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((k, lu)) = cache.as_ref()
            && k.as_slice() == key
        {
            return Ok(lu.clone());
        }
        self.factorizations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        // The straight chain: every centre on the x axis, every heading zero (exactly); the
        // reversal too if the centres are equally spaced (to rounding) and every body has the
        // same mesh.
        let n = self.links;
        let reflected = self.reflection
            && key
                .chunks(4)
                .all(|q| q[1] == 0.0 && q[2] == 1.0 && q[3] == 0.0);
        let symmetry = reflected.then(|| {
            let x = |i: usize| key[4 * i];
            let (ends, span) = (x(0) + x(n - 1), (x(n - 1) - x(0)).abs());
            Symmetry {
                bodies: n,
                points,
                reversal: same_meshes
                    && (0..n)
                        .all(|i| (x(i) + x(n - 1 - i) - ends).abs() <= 8.0 * f64::EPSILON * span),
            }
        });
        if reflected {
            self.reflected
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        let lu = Factorization::new(a0, symmetry)
            .map(Arc::new)
            .ok_or(Error::Singular {
                what: "the boundary integral system",
            })?;
        *cache = Some((key.to_vec(), lu.clone()));
        Ok(lu)
    }
}

/// The chain's reversal applied to a 3N x 3N matrix (row-major) of the added mass or of its
/// derivatives: `R[X][(i,m),(k,l)] = s_m s_l X[(N-1-i,m),(N-1-k,l)]` with `s = (1, -1, -1)`.
///
/// Turning the whole chain by pi about its middle maps body `i` onto body `N - 1 - i` with its
/// frame turned by pi (an ellipse is symmetric under that turn, so `(Omega, v_x, v_y)` become
/// `(Omega, -v_x, -v_y)`), and the joint angles `theta_j` onto `-theta_{N-2-j}`; the added mass
/// in body frames does not change under a rigid motion of all the bodies, so
/// `M_f(theta) = R[M_f(-theta_{N-2}, ..., -theta_0)]` (the discrete one too, to rounding: the
/// mesh `w(s)` maps onto itself under `t -> pi - t`). Hence at the straight chain
/// `d^2 M_f / dtheta_i dtheta_l = R[d^2 M_f / dtheta_{N-2-i} dtheta_{N-2-l}]`.
fn reversed(links: usize, x: &[f64]) -> Vec<f64> {
    let d = 3 * links;
    let sign = [1.0, -1.0, -1.0];
    let flip = |r: usize| 3 * (links - 1 - r / 3) + r % 3;
    (0..d * d)
        .map(|e| {
            let (r, c) = (e / d, e % d);
            sign[r % 3] * sign[c % 3] * x[flip(r) * d + flip(c)]
        })
        .collect()
}

/// The decoupled added mass of N ellipses (the paper's Eqns. (3)-(5)): block diagonal, each
/// block `diag(J^f, m1^f, m2^f) = diag((1 - b^2)^2 / 8, b^2, 1)` in paper units.
pub fn decoupled_added_mass(links: usize, b: f64) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(3 * links, 3 * links);
    let b2 = b * b;
    for i in 0..links {
        m[(3 * i, 3 * i)] = (1.0 - b2) * (1.0 - b2) / 8.0;
        m[(3 * i + 1, 3 * i + 1)] = b2;
        m[(3 * i + 2, 3 * i + 2)] = 1.0;
    }
    m
}

/// A tensor Chebyshev interpolant of the coupled added mass `M_f(theta)` over the box
/// `|theta_j| <= half_width` of the joint angles (N <= [`INTERPOLANT_MAX_LINKS`]), for the
/// equations of motion along a path: one evaluation costs microseconds instead of a dense
/// solve. Its value and its derivatives (dual numbers through the Chebyshev recurrence) are
/// those of one smooth function, so the equations of motion built on it are still exactly
/// conservative; its error against direct solves is measured at construction
/// ([`AddedMassInterpolant::measured_error`]).
#[derive(Debug)]
pub struct AddedMassInterpolant {
    joints: usize,
    half_width: f64,
    nodes: usize,
    /// `coef[e][multi-index]`, the multi-index flattened with joint 0 fastest.
    coef: Vec<Vec<f64>>,
    error: f64,
}

/// Most links the interpolant is built for (its cost grows as `nodes^(N-1)`).
pub const INTERPOLANT_MAX_LINKS: usize = 3;
/// The interpolated box and nodes for `solver`'s chain: half-width of `|theta_j|` (radians)
/// and Chebyshev nodes per joint. The box is `|theta_j| <= 1`, narrowed for thick links at small
/// gaps to the bend at which neighbouring links come within `3/4 gap` (or [`min_gap`]`(b)`, if
/// larger): bending closes the gap to about `gap - (b^2 + gap/2) theta^2 / 4`, and `M_f` is
/// singular where the links touch, at about twice that bend, which keeps the Chebyshev series
/// converging fast. Measured errors against direct solves (b = 0.1 ... 0.2, gaps 0.05 ... 0.1):
/// N = 2 on |theta| <= 1 with 24 nodes 1e-14; N = 3 on |theta_j| <= 1 with 16 x 16 nodes 3e-11
/// (`docs/hydrodynamics.md`).
pub fn interpolant_box(solver: &CoupledAddedMass) -> (f64, usize) {
    let nodes = if solver.links() <= 2 { 24 } else { 16 };
    let chain = match Chain::new(2, 0) {
        Ok(c) => c.with_gap(solver.gap()),
        Err(_) => return (1.0, nodes),
    };
    let limit = (0.75 * solver.gap()).max(min_gap(solver.b()));
    let separation = |theta: f64| {
        let h = chain.headings(&[theta]);
        let c = chain.relative_positions_from(&h);
        let q: Vec<[f64; 4]> = (0..2)
            .map(|i| [c[i][0], c[i][1], h.cos[i], h.sin[i]])
            .collect();
        solver.separation(&q).0
    };
    if separation(1.0) >= limit {
        return (1.0, nodes);
    }
    // The separation falls monotonically with the bend on [0, 1]: bisect for the limit.
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if separation(mid) >= limit {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo, nodes)
}

impl AddedMassInterpolant {
    /// Samples `solver` at the Chebyshev points of the box and measures the interpolation
    /// error at `2^(N-1) + 1` points between them.
    pub fn new(solver: &CoupledAddedMass, half_width: f64, nodes: usize) -> Result<Self> {
        let n = solver.links();
        let d = n - 1;
        if d == 0 || n > INTERPOLANT_MAX_LINKS {
            return Err(Error::input(
                "links",
                n,
                format!(
                    "the added-mass interpolant is built for 2 to {INTERPOLANT_MAX_LINKS} links"
                ),
            ));
        }
        let total = nodes.pow(d as u32);
        let entries = 9 * n * n;
        let x: Vec<f64> = (0..nodes)
            .map(|k| (PI * (k as f64 + 0.5) / nodes as f64).cos())
            .collect();
        // Values at the nodes, vals[e][flat].
        let mut vals = vec![vec![0.0; total]; entries];
        let mut idx = vec![0usize; d];
        for flat in 0..total {
            let mut r = flat;
            for i in idx.iter_mut() {
                *i = r % nodes;
                r /= nodes;
            }
            let theta: Vec<f64> = idx.iter().map(|&k| half_width * x[k]).collect();
            let m = solver.added_mass_at(&theta)?;
            for (e, v) in vals.iter_mut().enumerate() {
                v[flat] = m[(e / (3 * n), e % (3 * n))];
            }
        }
        // Discrete cosine transform along each axis in turn.
        let cosines: Vec<f64> = (0..nodes * nodes)
            .map(|jk| {
                let (j, k) = (jk / nodes, jk % nodes);
                (PI * j as f64 * (k as f64 + 0.5) / nodes as f64).cos()
            })
            .collect();
        let mut coef = vals;
        for axis in 0..d {
            let stride = nodes.pow(axis as u32);
            for c in coef.iter_mut() {
                let mut out = vec![0.0; total];
                for (flat, o) in out.iter_mut().enumerate() {
                    let j = (flat / stride) % nodes;
                    let base = flat - j * stride;
                    let mut s = 0.0;
                    for k in 0..nodes {
                        s += c[base + k * stride] * cosines[j * nodes + k];
                    }
                    *o = s * if j == 0 { 1.0 } else { 2.0 } / nodes as f64;
                }
                *c = out;
            }
        }
        let mut interp = AddedMassInterpolant {
            joints: d,
            half_width,
            nodes,
            coef,
            error: 0.0,
        };
        // Measured error: the centre of the box and the midpoints of its 2^d orthants.
        let mut err: f64 = 0.0;
        for corner in 0..=(1usize << d) {
            let theta: Vec<f64> = (0..d)
                .map(|j| {
                    if corner == 1 << d {
                        0.0
                    } else if corner >> j & 1 == 1 {
                        0.537 * half_width
                    } else {
                        -0.463 * half_width
                    }
                })
                .collect();
            let exact = solver.added_mass_at(&theta)?;
            let approx = interp.eval(&theta);
            for (e, a) in approx.iter().enumerate() {
                err = err.max((a - exact[(e / (3 * n), e % (3 * n))]).abs());
            }
        }
        interp.error = err / solver.added_mass_at(&vec![0.0; d])?.amax();
        Ok(interp)
    }

    /// The interpolant's largest error against direct solves at the test points, relative to
    /// the largest entry of the added mass.
    pub fn measured_error(&self) -> f64 {
        self.error
    }

    /// Half-width of the interpolated box of joint angles.
    pub fn half_width(&self) -> f64 {
        self.half_width
    }

    /// Whether the (real) joint angles lie in the interpolated box.
    pub fn contains(&self, theta: &[f64]) -> bool {
        theta.iter().all(|t| t.abs() <= self.half_width)
    }

    /// The interpolated 3N x 3N added mass (row-major) at joint angles `theta`, generic over the
    /// scalar so that dual numbers give its exact derivatives.
    pub fn eval<T: Parts>(&self, theta: &[T]) -> Vec<T> {
        let (d, nodes) = (self.joints, self.nodes);
        // Chebyshev polynomials T_j(x_i) of each scaled angle.
        let cheb: Vec<Vec<T>> = theta
            .iter()
            .map(|&t| {
                let x = t * (1.0 / self.half_width);
                let mut c = vec![T::one(); nodes];
                if nodes > 1 {
                    c[1] = x;
                }
                for j in 2..nodes {
                    c[j] = x * c[j - 1] * 2.0 - c[j - 2];
                }
                c
            })
            .collect();
        let total = nodes.pow(d as u32);
        let basis: Vec<T> = (0..total)
            .map(|flat| {
                let mut r = flat;
                let mut p = T::one();
                for c in &cheb {
                    p *= c[r % nodes];
                    r /= nodes;
                }
                p
            })
            .collect();
        self.coef
            .iter()
            .map(|c| {
                c.iter()
                    .zip(&basis)
                    .fold(T::zero(), |acc, (&ci, &bi)| acc + bi * ci)
            })
            .collect()
    }
}
