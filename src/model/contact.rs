//! Overlap of two links. The model has no contact force: links may pass through each other, as
//! in the paper's tumbling unstable runs. Simulations report the first time two links that are
//! not neighbours overlap, and go on.
//!
//! # Test
//! Two congruent ellipses `E1`, `E2` (semi-axes `a = 1`, `b`) overlap iff some boundary point of
//! `E2` lies in the closed `E1` (one congruent ellipse can only contain another if they coincide,
//! in which case the boundaries touch). With `p(t)` the boundary of `E2` written in `E1`'s frame,
//! overlap iff `min_t F(t) <= 1`, `F(t) = p_x(t)^2 + (p_y(t)/b)^2`. The minimum is bracketed on
//! [`CONTACT_SAMPLES`] points and polished by golden-section search, so the test is accurate to
//! about 1e-9 in `F`. Centres further apart than `2 max(1, b)` never overlap; closer than
//! `2 min(1, b)` always do.

use crate::kinematics::SEMI_MAJOR;

/// Points sampled on the boundary before polishing the minimum.
pub const CONTACT_SAMPLES: usize = 64;
/// Golden-section iterations polishing each candidate minimum (interval shrinks by 0.618 each).
pub const GOLDEN_ITERATIONS: usize = 40;

/// Whether two links of aspect ratio `b` at poses `(x, y, heading)` overlap (touching counts).
pub fn links_overlap(b: f64, p1: [f64; 3], p2: [f64; 3]) -> bool {
    let a = SEMI_MAJOR;
    let (dx, dy) = (p2[0] - p1[0], p2[1] - p1[1]);
    let dist2 = dx * dx + dy * dy;
    let (big, small) = (a.max(b), a.min(b));
    if dist2 > 4.0 * big * big {
        return false;
    }
    if dist2 <= 4.0 * small * small {
        return true;
    }
    let (s1, c1) = p1[2].sin_cos();
    // E2's centre and axes in E1's frame.
    let cx = c1 * dx + s1 * dy;
    let cy = -s1 * dx + c1 * dy;
    let rel = p2[2] - p1[2];
    let (sr, cr) = rel.sin_cos();
    let f = |t: f64| {
        let (st, ct) = t.sin_cos();
        let (ex, ey) = (a * ct, b * st);
        let px = cx + cr * ex - sr * ey;
        let py = cy + sr * ex + cr * ey;
        px * px / (a * a) + py * py / (b * b)
    };
    let h = std::f64::consts::TAU / CONTACT_SAMPLES as f64;
    let vals: Vec<f64> = (0..CONTACT_SAMPLES).map(|i| f(i as f64 * h)).collect();
    if vals.iter().any(|&v| v <= 1.0) {
        return true;
    }
    // Polish every local minimum of the samples.
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    for i in 0..CONTACT_SAMPLES {
        let prev = vals[(i + CONTACT_SAMPLES - 1) % CONTACT_SAMPLES];
        let next = vals[(i + 1) % CONTACT_SAMPLES];
        if vals[i] > prev || vals[i] > next {
            continue;
        }
        let (mut lo, mut hi) = ((i as f64 - 1.0) * h, (i as f64 + 1.0) * h);
        let mut x1 = hi - golden * (hi - lo);
        let mut x2 = lo + golden * (hi - lo);
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..GOLDEN_ITERATIONS {
            if f1 < f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - golden * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + golden * (hi - lo);
                f2 = f(x2);
            }
        }
        if f1.min(f2) <= 1.0 {
            return true;
        }
    }
    false
}

/// The distance between the boundaries of two links of aspect ratio `b` at poses
/// `(x, y, heading)`, 0 if they overlap or touch ([`links_overlap`]), with the parameters
/// `(t_1, t_2)` of the closest points (`p_i(t) = c_i + R_i (a cos t, b sin t)`, each in its own
/// link's frame): the minimum of `|p_1(t_1) - p_2(t_2)|`, bracketed on [`DISTANCE_SAMPLES`]^2
/// pairs of points and polished from every local minimum of those samples by Newton's method on
/// `f = |p_1 - p_2|^2 / 2` (gradient `(r . p_1', -r . p_2')`, Hessian
/// `[[p_1'^2 + r . p_1'', -p_1' . p_2'], [., p_2'^2 - r . p_2'']]`, `r = p_1 - p_2`), accurate
/// to rounding.
pub fn link_distance(b: f64, p1: [f64; 3], p2: [f64; 3]) -> (f64, f64, f64) {
    if links_overlap(b, p1, p2) {
        return (0.0, 0.0, 0.0);
    }
    let a = SEMI_MAJOR;
    let frame = |p: [f64; 3]| {
        let (s, c) = p[2].sin_cos();
        move |t: f64| {
            let (st, ct) = t.sin_cos();
            let (u, v) = (a * ct, b * st);
            let (du, dv) = (-a * st, b * ct);
            (
                [p[0] + c * u - s * v, p[1] + s * u + c * v],
                [c * du - s * dv, s * du + c * dv],
                [-(c * u - s * v), -(s * u + c * v)],
            )
        }
    };
    let (c1, c2) = (frame(p1), frame(p2));
    let dot = |u: [f64; 2], v: [f64; 2]| u[0] * v[0] + u[1] * v[1];
    let half_sq = |u: [f64; 2], v: [f64; 2]| 0.5 * ((u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2));
    let n = DISTANCE_SAMPLES;
    let h = std::f64::consts::TAU / n as f64;
    let q1: Vec<[f64; 2]> = (0..n).map(|i| c1(i as f64 * h).0).collect();
    let q2: Vec<[f64; 2]> = (0..n).map(|i| c2(i as f64 * h).0).collect();
    let grid: Vec<f64> = (0..n * n)
        .map(|ij| half_sq(q1[ij / n], q2[ij % n]))
        .collect();
    let at = |i: usize, j: usize| grid[(i % n) * n + j % n];
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            let v = at(i, j);
            let local = (0..9).all(|k| k == 4 || v < at(i + n - 1 + k / 3, j + n - 1 + k % 3));
            if !local {
                continue;
            }
            let (mut t1, mut t2, mut fv) = (i as f64 * h, j as f64 * h, v);
            for _ in 0..30 {
                let (x1, d1, dd1) = c1(t1);
                let (x2, d2, dd2) = c2(t2);
                let r = [x1[0] - x2[0], x1[1] - x2[1]];
                let g = [dot(r, d1), -dot(r, d2)];
                let (h11, h12, h22) = (
                    dot(d1, d1) + dot(r, dd1),
                    -dot(d1, d2),
                    dot(d2, d2) - dot(r, dd2),
                );
                let det = h11 * h22 - h12 * h12;
                let mut step = if h11 > 0.0 && det > 0.0 {
                    [
                        -(h22 * g[0] - h12 * g[1]) / det,
                        -(h11 * g[1] - h12 * g[0]) / det,
                    ]
                } else {
                    let scale = 1.0 / (dot(d1, d1) + dot(d2, d2));
                    [-g[0] * scale, -g[1] * scale]
                };
                let mut moved = false;
                for _ in 0..20 {
                    let trial = half_sq(c1(t1 + step[0]).0, c2(t2 + step[1]).0);
                    if trial < fv {
                        (t1, t2, fv) = (t1 + step[0], t2 + step[1], trial);
                        moved = true;
                        break;
                    }
                    step = [0.5 * step[0], 0.5 * step[1]];
                }
                if !moved || step[0].abs().max(step[1].abs()) < 1e-13 {
                    break;
                }
            }
            if fv < best.0 {
                best = (fv, t1, t2);
            }
        }
    }
    let wrap = |t: f64| t - std::f64::consts::TAU * (t / std::f64::consts::TAU).round();
    ((2.0 * best.0).sqrt(), wrap(best.1), wrap(best.2))
}

/// Points per boundary of [`link_distance`]'s bracketing grid.
pub const DISTANCE_SAMPLES: usize = 32;

/// Margin of [`any_nonadjacent_overlap`]'s early reject, far above the rounding of the
/// centres' distances, so that a pair it skips is one [`links_overlap`] rejects too.
pub const REJECT_MARGIN: f64 = 1e-9;

/// Whether any two links that are not neighbours (`|i - j| >= 2`) overlap.
///
/// The same answer as [`links_overlap`] on every such pair, without testing most of them:
/// with `step` the longest distance between neighbouring centres, the centre of link `j + m`
/// is at least `d - m step` from that of link `i` if link `j`'s is `d` away (the triangle
/// inequality), so every `j + m` with `d - m step >= 2 max(a, b) + REJECT_MARGIN` is too far
/// to overlap and is skipped (`O(N log N)` pair tests for a nearly straight chain instead of
/// `O(N^2)`).
pub fn any_nonadjacent_overlap(b: f64, poses: &[[f64; 3]]) -> bool {
    let n = poses.len();
    let dist2 = |p: [f64; 3], q: [f64; 3]| (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
    let step = poses
        .windows(2)
        .map(|w| dist2(w[0], w[1]).sqrt())
        .fold(0.0, |m, d| if d > m { d } else { m });
    let inv_step = 1.0 / step;
    let big = SEMI_MAJOR.max(b);
    // links_overlap's own first reject, made here without the call (a NaN distance, which
    // it rejects too, skips the call as well).
    let far = 4.0 * big * big;
    let reach = 2.0 * big + REJECT_MARGIN;
    for i in 0..n {
        let mut j = i + 2;
        while j < n {
            let d2 = dist2(poses[i], poses[j]);
            if d2 <= far && links_overlap(b, poses[i], poses[j]) {
                return true;
            }
            let d = d2.sqrt();
            // (A float-to-integer cast saturates: an infinite quotient skips every link.)
            let skip = if d > reach {
                ((d - reach) * inv_step) as usize
            } else {
                0
            };
            j = j.saturating_add(skip).saturating_add(1);
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simple_cases() {
        let b = 0.2;
        // Side by side along the minor axis: touch at distance 2b.
        assert!(links_overlap(b, [0.0, 0.0, 0.0], [0.0, 0.39, 0.0]));
        assert!(!links_overlap(b, [0.0, 0.0, 0.0], [0.0, 0.41, 0.0]));
        // End to end: touch at distance 2a.
        assert!(links_overlap(b, [0.0, 0.0, 0.0], [1.99, 0.0, 0.0]));
        assert!(!links_overlap(b, [0.0, 0.0, 0.0], [2.01, 0.0, 0.0]));
        // A cross: the second ellipse rotated 90 degrees, centre 1.15 along x: its tip region
        // at x in [1.15 - 0.2, ...] lies inside the first, which reaches x = 1.
        assert!(links_overlap(
            b,
            [0.0, 0.0, 0.0],
            [1.15, 0.0, std::f64::consts::FRAC_PI_2]
        ));
        assert!(!links_overlap(
            b,
            [0.0, 0.0, 0.0],
            [1.25, 0.0, std::f64::consts::FRAC_PI_2]
        ));
    }

    #[test]
    fn distance_between_links() {
        let b = 0.2;
        // End to end, tips 0.01 apart; side by side, 0.1 apart; overlapping.
        let d = link_distance(b, [0.0, 0.0, 0.0], [2.01, 0.0, 0.0]).0;
        assert!((d - 0.01).abs() < 1e-13, "{d}");
        let d = link_distance(b, [0.0, 0.0, 0.0], [0.0, 0.5, 0.0]).0;
        assert!((d - 0.1).abs() < 1e-13, "{d}");
        assert_eq!(link_distance(b, [0.0, 0.0, 0.0], [1.9, 0.0, 0.0]).0, 0.0);
        // Two links of a chain bent at a hinge midway between tips `gap` apart: the tips'
        // osculating circles (radius b^2) give `2 (gap/2 + b^2) cos(theta/2) - 2 b^2` to
        // leading order, and the exact distance lies between it and the straight gap.
        for (b, gap, theta) in [(0.5f64, 0.05f64, 0.3f64), (1.0, 0.1, 0.3), (0.2, 0.01, 0.2)] {
            let arm = 1.0 + gap / 2.0;
            let p2 = [arm + arm * theta.cos(), arm * theta.sin(), theta];
            let (d, t1, t2) = link_distance(b, [0.0, 0.0, 0.0], p2);
            // The closest points: near the first link's tip t = 0 and the second's t = pi.
            assert!(t1.abs() < theta && (t2.abs() - std::f64::consts::PI).abs() < theta);
            let rho = b * b;
            let osc = 2.0 * (gap / 2.0 + rho) * (theta / 2.0).cos() - 2.0 * rho;
            assert!(
                d < gap && (d - osc).abs() < 0.2 * (gap - osc),
                "{b} {gap}: {d} vs {osc}"
            );
            if b == 1.0 {
                // Circles: exact.
                assert!((d - osc).abs() < 1e-13, "{d} vs {osc}");
            }
            assert!((d - link_distance(b, p2, [0.0, 0.0, 0.0]).0).abs() < 1e-13);
        }
    }

    #[test]
    fn the_early_reject_gives_the_all_pairs_answer() {
        // Chains bent and coiled by random joint angles, some overlapping, some not.
        let all_pairs = |b: f64, p: &[[f64; 3]]| {
            (0..p.len()).any(|i| (i + 2..p.len()).any(|j| links_overlap(b, p[i], p[j])))
        };
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut hits = [0, 0];
        for case in 0..400 {
            let links = 3 + case % 40;
            let b = [0.2, 0.6, 1.0, 1.7][case % 4];
            let gap = [0.0, 0.1, 1.0][case % 3];
            let bend = [0.05, 1.0, 2.5][(case / 3) % 3];
            let chain = crate::kinematics::Chain::new(links, links / 2)
                .unwrap()
                .with_gap(gap);
            let theta: Vec<f64> = (1..links).map(|_| bend * (2.0 * next() - 1.0)).collect();
            let poses = chain.poses([next(), next(), 6.0 * next()], &theta);
            let want = all_pairs(b, &poses);
            assert_eq!(any_nonadjacent_overlap(b, &poses), want, "case {case}");
            hits[usize::from(want)] += 1;
        }
        assert!(hits[0] > 50 && hits[1] > 50, "{hits:?}");
    }

    #[test]
    fn symmetric_in_its_arguments() {
        let b = 0.35;
        for i in 0..200 {
            let t = i as f64 * 0.1;
            let p1 = [0.1 * t.sin(), 0.0, 0.3 * t];
            let p2 = [1.2 * t.cos(), 0.9 * (0.7 * t).sin(), -0.2 * t];
            assert_eq!(
                links_overlap(b, p1, p2),
                links_overlap(b, p2, p1),
                "t = {t}"
            );
        }
    }
}
