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

/// Whether any two links that are not neighbours (`|i - j| >= 2`) overlap.
pub fn any_nonadjacent_overlap(b: f64, poses: &[[f64; 3]]) -> bool {
    (0..poses.len()).any(|i| (i + 2..poses.len()).any(|j| links_overlap(b, poses[i], poses[j])))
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
