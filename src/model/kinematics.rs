//! Chain kinematics: headings, centre positions and body velocities of every link, and the
//! reconstruction of inertial poses (paper Sec. 2.1, Eqn. (1)).
//!
//! # Conventions
//! Links are numbered `0 ..= N-1` here (the paper counts from 1). Link `i`'s body frame has its
//! origin at the centre of the ellipse and its first axis `b1^i` along the major semi-axis
//! `a = 1`. Link `i`'s `+a` tip is hinged to link `i+1`'s `-a` tip, so the chain runs along `+b1`
//! from link 0 to link N-1, and joint `j` (between links `j` and `j+1`) has the angle
//! `theta_j = alpha_{j+1} - alpha_j`.
//!
//! One link `r`, the *reference link*, carries the rigid motion: its heading `alpha_r`, its
//! centre `x_r`, and its body velocity `xi = (Omega, v_x, v_y)` (angular velocity, and centre
//! velocity in its own frame). The reduced velocity is
//! `u = (Omega, v_x, v_y, theta_dot_1, ..., theta_dot_{N-1})` with the index constants below.
//!
//! Relative heading of link `i`: `phi_i = alpha_i - alpha_r`, so `phi_{i+1} = phi_i + theta_i`.
//! Relative centre position in the reference frame: `d_r = 0`,
//! `d_{i+1} = d_i + a e(phi_i) + a e(phi_{i+1})` with `e(phi) = (cos phi, sin phi)`.
//! Centre velocity `c_i` in the reference frame follows by the rigid-body transfer through each
//! hinge: `c_{i+1} = c_i + a Omega_i e_perp(phi_i) + a Omega_{i+1} e_perp(phi_{i+1})`, with
//! `Omega_i = Omega + phi_dot_i` and `e_perp(phi) = (-sin phi, cos phi)`. Link `i`'s body
//! velocity is `V_i = (Omega_i, c_i . e(phi_i), c_i . e_perp(phi_i))`, linear in `u`:
//! `V_i = G_i(theta) u`.
//!
//! Every function is generic over the scalar ([`Scalar`]) so that forward-mode dual numbers
//! give exact derivatives with respect to `theta` and `u`.

use crate::error::{Error, Result};
use num_dual::{Dual64, DualNum};

/// Scalars the kinematics can be evaluated with: `f64` and `num_dual`'s dual numbers.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// The semi-major axis in paper units (the unit of length).
pub const SEMI_MAJOR: f64 = 1.0;

/// Index of `Omega` (reference link angular velocity) in the reduced velocity `u`.
pub const OMEGA: usize = 0;
/// Index of `v_x` (reference centre velocity along the reference link's major axis).
pub const VX: usize = 1;
/// Index of `v_y` (reference centre velocity across the reference link).
pub const VY: usize = 2;
/// Index of `theta_dot_j` (0-based joint `j`) in `u`.
pub const fn theta_dot(j: usize) -> usize {
    3 + j
}

/// Sines and cosines of the relative headings `phi_i` of every link.
#[derive(Debug, Clone, PartialEq)]
pub struct Headings<T> {
    /// `sin phi_i`.
    pub sin: Vec<T>,
    /// `cos phi_i`.
    pub cos: Vec<T>,
}

/// The topology of a chain of N links with a chosen reference link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    links: usize,
    reference: usize,
    /// Distance from a link's centre to each of its hinges: `a + gap / 2`.
    arm: f64,
}

impl Chain {
    /// A chain of `links >= 1` links whose rigid motion is carried by link `reference`.
    pub fn new(links: usize, reference: usize) -> Result<Self> {
        if links == 0 {
            return Err(Error::input("links", links, "must be at least 1"));
        }
        if reference >= links {
            return Err(Error::input(
                "reference link",
                reference,
                format!("must be a link index in [0, {}]", links - 1),
            ));
        }
        Ok(Chain {
            links,
            reference,
            arm: SEMI_MAJOR,
        })
    }

    /// The same chain with its hinges `gap / 2` beyond each tip: neighbouring tips are `gap`
    /// apart in the straight chain and link centres `2 a + gap` apart (`gap >= 0`, checked by
    /// [`crate::Model::with_hydro`]).
    pub fn with_gap(mut self, gap: f64) -> Self {
        self.arm = SEMI_MAJOR + 0.5 * gap;
        self
    }

    /// Distance from a link's centre to each of its hinges, `a + gap / 2`.
    pub fn arm(&self) -> f64 {
        self.arm
    }

    /// Number of links N.
    pub fn links(&self) -> usize {
        self.links
    }

    /// Index of the reference link.
    pub fn reference(&self) -> usize {
        self.reference
    }

    /// Length of the reduced velocity `u`: N + 2.
    pub fn velocity_dim(&self) -> usize {
        self.links + 2
    }

    /// Length of the state `x = (u, theta)`: the reduced velocity and the N - 1 joint angles,
    /// `(N + 2) + (N - 1) = 2N + 1`.
    pub fn state_dim(&self) -> usize {
        self.velocity_dim() + self.links - 1
    }

    /// `s_ij = d phi_i / d theta_j`: +1 if joint `j` lies between the reference link and a link
    /// `i` after it, -1 if between a link `i` before it and the reference, else 0.
    pub fn heading_sensitivity(&self, i: usize, j: usize) -> f64 {
        let r = self.reference;
        if i > r && (r..i).contains(&j) {
            1.0
        } else if i < r && (i..r).contains(&j) {
            -1.0
        } else {
            0.0
        }
    }

    /// Relative headings `phi_i = alpha_i - alpha_r` from the joint angles.
    pub fn relative_headings<T: Scalar>(&self, theta: &[T]) -> Vec<T> {
        debug_assert_eq!(theta.len(), self.links - 1);
        let r = self.reference;
        let mut phi = vec![T::zero(); self.links];
        for i in r + 1..self.links {
            phi[i] = phi[i - 1] + theta[i - 1];
        }
        for i in (0..r).rev() {
            phi[i] = phi[i + 1] - theta[i];
        }
        phi
    }

    /// Centre positions `d_i` of every link relative to the reference centre, in the
    /// reference frame.
    pub fn relative_positions<T: Scalar>(&self, phi: &[T]) -> Vec<[T; 2]> {
        let r = self.reference;
        let a = self.arm;
        let mut d = vec![[T::zero(); 2]; self.links];
        let e = |p: T| {
            let (s, c) = p.sin_cos();
            [c * a, s * a]
        };
        for i in r + 1..self.links {
            let (e0, e1) = (e(phi[i - 1]), e(phi[i]));
            d[i] = [d[i - 1][0] + e0[0] + e1[0], d[i - 1][1] + e0[1] + e1[1]];
        }
        for i in (0..r).rev() {
            let (e0, e1) = (e(phi[i + 1]), e(phi[i]));
            d[i] = [d[i + 1][0] - e0[0] - e1[0], d[i + 1][1] - e0[1] - e1[1]];
        }
        d
    }

    /// Centre positions `d_i` relative to the reference centre, in the reference frame, from
    /// the headings' sines and cosines: `d_{i+1} = d_i + arm (e(phi_i) + e(phi_{i+1}))`.
    pub fn relative_positions_from<T: Scalar>(&self, h: &Headings<T>) -> Vec<[T; 2]> {
        let r = self.reference;
        let a = self.arm;
        let mut d = vec![[T::zero(); 2]; self.links];
        for i in r + 1..self.links {
            d[i] = [
                d[i - 1][0] + (h.cos[i - 1] + h.cos[i]) * a,
                d[i - 1][1] + (h.sin[i - 1] + h.sin[i]) * a,
            ];
        }
        for i in (0..r).rev() {
            d[i] = [
                d[i + 1][0] - (h.cos[i + 1] + h.cos[i]) * a,
                d[i + 1][1] - (h.sin[i + 1] + h.sin[i]) * a,
            ];
        }
        d
    }

    /// Sines and cosines of the relative headings `phi_i` for joint angles `theta`: the only
    /// transcendental functions the kinematics needs, computed once per configuration.
    pub fn headings<T: Scalar>(&self, theta: &[T]) -> Headings<T> {
        let (sin, cos) = self
            .relative_headings(theta)
            .iter()
            .map(|p| p.sin_cos())
            .unzip();
        Headings { sin, cos }
    }

    /// The headings of `h` as dual numbers carrying their derivative along the joint-angle
    /// direction `dtheta`: `sin(phi + eps dphi) = sin phi + eps dphi cos phi`, exactly.
    pub fn headings_along(&self, h: &Headings<f64>, dtheta: &[f64]) -> Headings<Dual64> {
        let dphi = self.relative_headings(dtheta);
        let sin = h
            .sin
            .iter()
            .zip(&h.cos)
            .zip(&dphi)
            .map(|((&s, &c), &d)| Dual64::new(s, c * d))
            .collect();
        let cos = h
            .sin
            .iter()
            .zip(&h.cos)
            .zip(&dphi)
            .map(|((&s, &c), &d)| Dual64::new(c, -s * d))
            .collect();
        Headings { sin, cos }
    }

    /// Body velocities `V_i = (Omega_i, u_i, w_i)` of every link (angular velocity, and centre
    /// velocity along and across the link's own major axis) for joint angles `theta` and
    /// reduced velocity `u`.
    pub fn link_velocities<T: Scalar>(&self, theta: &[T], u: &[T]) -> Vec<[T; 3]> {
        let mut out = vec![[T::zero(); 3]; self.links];
        self.link_velocities_into(&self.headings(theta), u, &mut out);
        out
    }

    /// [`Chain::link_velocities`] for precomputed headings, into `out` (length N), without
    /// allocating: the hot path of the equations of motion.
    pub fn link_velocities_into<T: Scalar>(&self, h: &Headings<T>, u: &[T], out: &mut [[T; 3]]) {
        let n = self.links;
        let r = self.reference;
        debug_assert_eq!(u.len(), n + 2);
        debug_assert_eq!(out.len(), n);
        let a = self.arm;
        // Angular velocities Omega_i = Omega + phi_dot_i.
        out[r][0] = u[OMEGA];
        for i in r + 1..n {
            out[i][0] = out[i - 1][0] + u[theta_dot(i - 1)];
        }
        for i in (0..r).rev() {
            out[i][0] = out[i + 1][0] - u[theta_dot(i)];
        }
        // Rigid transfer through a hinge: a Omega_i e_perp(phi_i).
        let tip = |out: &[[T; 3]], i: usize| [-h.sin[i] * out[i][0] * a, h.cos[i] * out[i][0] * a];
        out[r][1] = u[VX];
        out[r][2] = u[VY];
        for i in r + 1..n {
            let (t0, t1) = (tip(out, i - 1), tip(out, i));
            out[i][1] = out[i - 1][1] + t0[0] + t1[0];
            out[i][2] = out[i - 1][2] + t0[1] + t1[1];
        }
        for i in (0..r).rev() {
            let (t0, t1) = (tip(out, i + 1), tip(out, i));
            out[i][1] = out[i + 1][1] - t0[0] - t1[0];
            out[i][2] = out[i + 1][2] - t0[1] - t1[1];
        }
        // Centre velocities into each link's own frame.
        for (v, (&s, &c)) in out.iter_mut().zip(h.sin.iter().zip(&h.cos)) {
            let (cx, cy) = (v[1], v[2]);
            v[1] = cx * c + cy * s;
            v[2] = cy * c - cx * s;
        }
    }

    /// The transpose of [`Chain::link_velocities_into`]: `u_bar = sum_i G_i^T v_bar_i`, with
    /// `V_i = G_i u` the link velocities that function computes (`v_bar` and the result in the
    /// same layouts as its `out` and `u`). With `v_bar_i = dT/dV_i` this is the gradient of a
    /// function of the link velocities with respect to `u` in one pass (reverse mode), e.g.
    /// the momenta `M u` from `diag(J, m1, m2) V_i`. `u_bar` has length N + 2.
    pub fn link_velocities_transpose<T: Scalar>(
        &self,
        h: &Headings<T>,
        v_bar: &[[T; 3]],
        u_bar: &mut [T],
    ) {
        let n = self.links;
        let r = self.reference;
        let a = self.arm;
        debug_assert_eq!(v_bar.len(), n);
        debug_assert_eq!(u_bar.len(), n + 2);
        // Adjoints of (Omega_i, c_x,i, c_y,i), c_i the centre velocity in the reference frame.
        let mut w: Vec<T> = v_bar.iter().map(|v| v[0]).collect();
        let mut c: Vec<[T; 2]> = v_bar
            .iter()
            .zip(h.sin.iter().zip(&h.cos))
            .map(|(v, (&s, &co))| [v[1] * co - v[2] * s, v[1] * s + v[2] * co])
            .collect();
        // c_i = c_(i-1) + tip(i-1) + tip(i) outwards of r, tip(i) = a Omega_i (-sin, cos).
        let tip_bar = |c: [T; 2], i: usize| (c[1] * h.cos[i] - c[0] * h.sin[i]) * a;
        for i in (r + 1..n).rev() {
            let ci = c[i];
            c[i - 1][0] += ci[0];
            c[i - 1][1] += ci[1];
            w[i - 1] += tip_bar(ci, i - 1);
            w[i] += tip_bar(ci, i);
        }
        for i in 0..r {
            let ci = c[i];
            c[i + 1][0] += ci[0];
            c[i + 1][1] += ci[1];
            w[i + 1] -= tip_bar(ci, i + 1);
            w[i] -= tip_bar(ci, i);
        }
        for x in u_bar.iter_mut() {
            *x = T::zero();
        }
        u_bar[VX] = c[r][0];
        u_bar[VY] = c[r][1];
        // Omega_i = Omega_(i-1) + theta_dot_(i-1) outwards of r (minus towards link 0).
        for i in (r + 1..n).rev() {
            let wi = w[i];
            w[i - 1] += wi;
            u_bar[theta_dot(i - 1)] += wi;
        }
        for i in 0..r {
            let wi = w[i];
            w[i + 1] += wi;
            u_bar[theta_dot(i)] -= wi;
        }
        u_bar[OMEGA] = w[r];
    }

    /// Inertial poses `(x, y, heading)` of every link, given the reference link's inertial pose
    /// `(x_r, y_r, alpha_r)` and the joint angles.
    pub fn poses(&self, reference_pose: [f64; 3], theta: &[f64]) -> Vec<[f64; 3]> {
        let mut out = Vec::with_capacity(self.links);
        self.poses_into(reference_pose, theta, &mut out);
        out
    }

    /// [`Chain::poses`] into `out` (resized to N): the relative headings `phi_i` and centres
    /// `d_i` of [`Chain::relative_headings`] and [`Chain::relative_positions`], the same numbers
    /// in one pass per branch, one `sin_cos` a link, no allocation once `out` holds N poses.
    pub fn poses_into(&self, reference_pose: [f64; 3], theta: &[f64], out: &mut Vec<[f64; 3]>) {
        debug_assert_eq!(theta.len(), self.links - 1);
        let [xr, yr, ar] = reference_pose;
        let (r, a) = (self.reference, self.arm);
        let (s, c) = ar.sin_cos();
        let place =
            |d: [f64; 2], p: f64| [xr + c * d[0] - s * d[1], yr + s * d[0] + c * d[1], ar + p];
        let e = |p: f64| {
            let (s, c) = p.sin_cos();
            [c * a, s * a]
        };
        out.clear();
        out.resize(self.links, [0.0; 3]);
        out[r] = place([0.0, 0.0], 0.0);
        let (mut phi, mut d, mut e0) = (0.0, [0.0, 0.0], e(0.0));
        for i in r + 1..self.links {
            phi += theta[i - 1];
            let e1 = e(phi);
            d = [d[0] + e0[0] + e1[0], d[1] + e0[1] + e1[1]];
            out[i] = place(d, phi);
            e0 = e1;
        }
        let (mut phi, mut d, mut e0) = (0.0, [0.0, 0.0], e(0.0));
        for i in (0..r).rev() {
            phi -= theta[i];
            let e1 = e(phi);
            d = [d[0] - e0[0] - e1[0], d[1] - e0[1] - e1[1]];
            out[i] = place(d, phi);
            e0 = e1;
        }
    }
}

/// What a drawing of the chain marks at one sample, from the link poses and the gap between
/// neighbouring tips: the hinges, `a + gap / 2` ahead of the centre of link `j` along its
/// heading (the same point as `a + gap / 2` behind the centre of link `j + 1`; for `gap > 0`
/// not the midpoint of the two tips once the chain bends), the front tip of the head link (link
/// N), the rear tip of the tail link (link 1), tips [`SEMI_MAJOR`] from the centre, and the
/// centroid of the link centres.
#[derive(Debug, Clone, PartialEq)]
pub struct Landmarks {
    /// The N - 1 hinges, `[x, y]`.
    pub hinges: Vec<[f64; 2]>,
    /// The front tip of the head link.
    pub head_tip: [f64; 2],
    /// The rear tip of the tail link.
    pub tail_tip: [f64; 2],
    /// The mean of the link centres.
    pub centroid: [f64; 2],
}

impl Landmarks {
    /// The landmarks of the chain with link poses `(x, y, heading)` (at least one link) and
    /// `gap` between neighbouring tips.
    pub fn of(poses: &[[f64; 3]], gap: f64) -> Self {
        let along = |p: &[f64; 3], reach: f64| {
            let (s, c) = p[2].sin_cos();
            [p[0] + reach * c, p[1] + reach * s]
        };
        let n = poses.len() as f64;
        Landmarks {
            hinges: poses[..poses.len() - 1]
                .iter()
                .map(|p| along(p, SEMI_MAJOR + 0.5 * gap))
                .collect(),
            head_tip: along(&poses[poses.len() - 1], SEMI_MAJOR),
            tail_tip: along(&poses[0], -SEMI_MAJOR),
            centroid: [
                poses.iter().map(|p| p[0]).sum::<f64>() / n,
                poses.iter().map(|p| p[1]).sum::<f64>() / n,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landmarks_are_the_hinges_and_tips_of_the_poses() {
        // A straight chain with gap 0.2 along x: centres 2.2 apart, hinges midway, tips at the
        // ends; bent, every hinge is where both neighbours' arms end.
        let chain = Chain::new(3, 1).unwrap().with_gap(0.2);
        let l = Landmarks::of(&chain.poses([0.0, 0.0, 0.0], &[0.0, 0.0]), 0.2);
        assert_eq!(l.hinges.len(), 2);
        assert!((l.hinges[0][0] + 1.1).abs() < 1e-12 && (l.hinges[1][0] - 1.1).abs() < 1e-12);
        assert!((l.tail_tip[0] + 3.2).abs() < 1e-12 && (l.head_tip[0] - 3.2).abs() < 1e-12);
        assert!(l.centroid[0].abs() < 1e-12 && l.centroid[1].abs() < 1e-12);
        let poses = chain.poses([0.3, -0.2, 0.4], &[0.5, -0.7]);
        for (j, h) in Landmarks::of(&poses, 0.2).hinges.iter().enumerate() {
            let (p, q) = (poses[j], poses[j + 1]);
            let arm = chain.arm();
            // Both neighbours' arms end at the hinge.
            let front = [p[0] + arm * p[2].cos(), p[1] + arm * p[2].sin()];
            let rear = [q[0] - arm * q[2].cos(), q[1] - arm * q[2].sin()];
            assert!((h[0] - front[0]).hypot(h[1] - front[1]) < 1e-12);
            assert!((h[0] - rear[0]).hypot(h[1] - rear[1]) < 1e-12);
        }
    }

    #[test]
    fn straight_chain_translating_moves_every_link_alike() {
        let chain = Chain::new(4, 1).unwrap();
        // u = (Omega, v_x, v_y) of the reference link and 3 joint rates; x = (u, theta).
        assert_eq!((chain.velocity_dim(), chain.state_dim()), (6, 9));
        let theta = [0.0; 3];
        let u = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        for v in chain.link_velocities(&theta, &u) {
            assert_eq!(v, [0.0, 1.0, 0.0]);
        }
        let poses = chain.poses([0.0, 0.0, 0.0], &theta);
        let xs: Vec<f64> = poses.iter().map(|p| p[0]).collect();
        assert_eq!(xs, vec![-2.0, 0.0, 2.0, 4.0]);
    }

    #[test]
    fn poses_are_the_relative_headings_and_positions_placed() {
        // The one-pass poses equal, bit for bit, phi and d of the two general functions
        // turned and moved by the reference pose.
        for (links, r) in [(1, 0), (2, 0), (5, 2), (8, 0), (8, 7), (9, 4)] {
            let chain = Chain::new(links, r).unwrap().with_gap(0.3);
            let theta: Vec<f64> = (1..links).map(|j| 0.7 * (j as f64 * 1.3).sin()).collect();
            let (xr, yr, ar) = (0.4, -1.2, 2.1f64);
            let phi = chain.relative_headings(&theta);
            let d = chain.relative_positions(&phi);
            let (s, c) = ar.sin_cos();
            let mut out = vec![[9.0; 3]; 2];
            chain.poses_into([xr, yr, ar], &theta, &mut out);
            assert_eq!(out, chain.poses([xr, yr, ar], &theta));
            for i in 0..links {
                let want = [
                    xr + c * d[i][0] - s * d[i][1],
                    yr + s * d[i][0] + c * d[i][1],
                    ar + phi[i],
                ];
                assert_eq!(
                    out[i].map(f64::to_bits),
                    want.map(f64::to_bits),
                    "{links} {r} {i}"
                );
            }
        }
    }

    #[test]
    fn hinges_stay_joined() {
        // Whatever the angles, link i's +a tip coincides with link i+1's -a tip.
        let chain = Chain::new(5, 2).unwrap();
        let theta = [0.3, -1.1, 0.7, 2.0];
        let poses = chain.poses([0.5, -0.2, 0.9], &theta);
        for w in poses.windows(2) {
            let tip = [w[0][0] + w[0][2].cos(), w[0][1] + w[0][2].sin()];
            let tail = [w[1][0] - w[1][2].cos(), w[1][1] - w[1][2].sin()];
            assert!((tip[0] - tail[0]).abs() < 1e-14 && (tip[1] - tail[1]).abs() < 1e-14);
        }
    }

    #[test]
    fn velocities_are_time_derivatives_of_poses() {
        // Central differences of the poses along a motion reproduce the body velocities.
        let chain = Chain::new(4, 1).unwrap();
        let theta = [0.4, -0.3, 0.8];
        let u = [0.3, 0.9, -0.2, 0.5, -0.7, 0.25];
        let h = 1e-6;
        let pose_at = |t: f64| {
            // Reference pose moving with (Omega, v) from (0, 0, 0) to first order is enough
            // for a central difference at t = 0.
            let ar = u[0] * t;
            let (s, c) = ar.sin_cos();
            let xr = [c * u[1] * t - s * u[2] * t, s * u[1] * t + c * u[2] * t];
            let th: Vec<f64> = theta.iter().zip(&u[3..]).map(|(a, b)| a + b * t).collect();
            chain.poses([xr[0], xr[1], ar], &th)
        };
        let (p1, p0) = (pose_at(h), pose_at(-h));
        let v = chain.link_velocities(&theta, &u);
        let p = chain.poses([0.0, 0.0, 0.0], &theta);
        for i in 0..4 {
            let vel = [
                (p1[i][0] - p0[i][0]) / (2.0 * h),
                (p1[i][1] - p0[i][1]) / (2.0 * h),
            ];
            let om = (p1[i][2] - p0[i][2]) / (2.0 * h);
            let (s, c) = p[i][2].sin_cos();
            let body = [c * vel[0] + s * vel[1], -s * vel[0] + c * vel[1]];
            assert!((om - v[i][0]).abs() < 1e-7, "omega {i}");
            assert!((body[0] - v[i][1]).abs() < 1e-7, "u {i}");
            assert!((body[1] - v[i][2]).abs() < 1e-7, "w {i}");
        }
    }

    #[test]
    fn rejects_bad_reference() {
        assert!(Chain::new(3, 3).is_err());
        assert!(Chain::new(0, 0).is_err());
    }
}
