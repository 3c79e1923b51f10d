//! Window ends of long chains against values computed here independently of the project's
//! root-finding: the divergence end as a sign change of `det A'` computed by LU (no
//! eigenvalues, no static stiffness), the flutter end by extrapolating growth rates fitted
//! outside the verdict's uncertain band; and the determinant witness (a negative LU
//! determinant, certified by the smallest singular value, proves a real eigenvalue > 0) near
//! the ends of long chains.

use linkfish::boundary::KLine;
use linkfish::stability::{self, Verdict};
use linkfish::{Model, linearize};
use nalgebra::DMatrix;
use proptest::prelude::*;

/// `A'` built from scratch through the model's own Jacobian (not the stiffness family).
fn reduced(links: usize, b: f64, k: f64) -> DMatrix<f64> {
    stability::reduce(&linearize::jacobian(&Model::uniform(links, b, k).unwrap()).unwrap())
}

/// A zero of `det A'(k)` in `[lo, hi]` by bisection on the sign of the LU determinant.
fn det_root(links: usize, b: f64, mut lo: f64, mut hi: f64) -> Option<f64> {
    let sign = |k: f64| reduced(links, b, k).lu().determinant().signum();
    let s_lo = sign(lo);
    if s_lo == sign(hi) {
        return None;
    }
    while hi - lo > 1e-15 * hi {
        let mid = 0.5 * (lo + hi);
        if sign(mid) == s_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The stable window of `links` links at `b` (the interval holding the largest stable k).
fn window(links: usize, b: f64, k_max: f64) -> [f64; 2] {
    let iv = KLine::new(links, b)
        .unwrap()
        .stable_intervals(k_max, 120)
        .unwrap();
    *iv.last()
        .unwrap_or_else(|| panic!("N={links} b={b}: no stable interval"))
}

#[test]
fn divergence_ends_are_zeros_of_the_lu_determinant() {
    for (links, b) in [
        (16, 0.2),
        (16, 0.5),
        (24, 0.3),
        (32, 0.2),
        (32, 0.45),
        (48, 0.15),
        (64, 0.4),
    ] {
        let k_max = 0.25 * (links * links) as f64;
        let [_, end] = window(links, b, k_max);
        assert!(end < k_max, "N={links} b={b}: window reaches k_max");
        let root = det_root(links, b, end * 0.999, end * 1.001)
            .unwrap_or_else(|| panic!("N={links} b={b}: no sign change of det A' near {end}"));
        let err = (end - root).abs() / root;
        assert!(
            err < 1e-9,
            "N={links} b={b}: end {end} vs det root {root} ({err:e})"
        );
        // Just beyond it det A' < 0 (an odd number of real pairs) and the verdict says so.
        let line = KLine::new(links, b).unwrap();
        let beyond = root * (1.0 + 1e-7);
        assert!(
            reduced(links, b, beyond).lu().determinant() < 0.0,
            "N={links} b={b}"
        );
        assert_eq!(
            line.judge(beyond).unwrap().0,
            Verdict::Divergence,
            "N={links} b={b}"
        );
        assert_eq!(
            line.judge(root * (1.0 - 1e-7)).unwrap().0,
            Verdict::Stable,
            "N={links} b={b}"
        );
    }
}

#[test]
fn flutter_ends_agree_with_a_growth_rate_fit() {
    // Below the lower (flutter) end a complex quartet grows at g with g^2 smooth in k and
    // vanishing at the end: fit g^2 = c1 x + c2 x^2 + c3 x^3, x = k_f - k, through the growth
    // rates (largest real part of the raw eigenvalues, no verdict) at four points 1e-5..4e-5
    // relative below the end, and compare the k where it vanishes.
    for (links, b) in [(8, 0.3), (24, 0.2), (32, 0.2)] {
        let k_max = 0.25 * (links * links) as f64;
        let [lo, _] = window(links, b, k_max);
        let line = KLine::new(links, b).unwrap();
        let g2 = |k: f64| {
            let ev = stability::eigenvalues(&line.reduced_jacobian(k)).unwrap();
            let g = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
            g * g
        };
        let ks: Vec<f64> = (1..=4).map(|i| lo * (1.0 - 1e-5 * i as f64)).collect();
        let ys: Vec<f64> = ks.iter().map(|&k| g2(k)).collect();
        // Newton's divided differences of y(k), then the root of the cubic nearest lo.
        let p = |k: f64| -> f64 {
            let (x, y) = (&ks, &ys);
            let d1: Vec<f64> = (0..3)
                .map(|i| (y[i + 1] - y[i]) / (x[i + 1] - x[i]))
                .collect();
            let d2: Vec<f64> = (0..2)
                .map(|i| (d1[i + 1] - d1[i]) / (x[i + 2] - x[i]))
                .collect();
            let d3 = (d2[1] - d2[0]) / (x[3] - x[0]);
            y[0] + (k - x[0]) * (d1[0] + (k - x[1]) * (d2[0] + (k - x[2]) * d3))
        };
        let (mut a, mut c) = (ks[0], lo * (1.0 + 1e-5));
        assert!(
            p(a) > 0.0 && p(c) < 0.0,
            "N={links} b={b}: fit does not bracket its zero"
        );
        for _ in 0..200 {
            let m = 0.5 * (a + c);
            if p(m) > 0.0 { a = m } else { c = m }
        }
        let fit = 0.5 * (a + c);
        let err = (fit - lo).abs() / lo;
        assert!(
            err < 1e-9,
            "N={links} b={b}: flutter end {lo} vs fit {fit} ({err:e})"
        );
        assert_eq!(line.judge(lo * (1.0 - 1e-6)).unwrap().0, Verdict::Flutter);
        assert_eq!(line.judge(lo * (1.0 + 1e-6)).unwrap().0, Verdict::Stable);
    }
}

/// Window ends `(N, b, lower, upper)` computed outside the project with numpy (issue 11), as
/// printed; the lower ends are flutter ends, the upper ones divergence ends.
const NUMPY_ENDS: [(usize, f64, &str, &str); 5] = [
    (16, 0.3, "18.16814825522", "23.67976267926"),
    (32, 0.2, "65.81005437", "99.68281494"),
    (48, 0.25, "157.06835695", "218.9318984034"),
    (64, 0.1, "212.43282176", "410.9439624575"),
    (64, 0.2, "263.1155605037", ""),
];

/// How far apart two correct double-precision computations of a flutter end can be (relative):
/// the end moves with the rounding of the linearisation itself (`M0^-1`, and `B^T M0^-1 B`
/// less `d^2T/dtheta^2` in the Hamiltonian form), which the collision amplifies more with every
/// link. Measured as the spread of the project's own end over reference links (the same
/// model rounded differently, `flutter_ends_do_not_depend_on_the_reference_link_beyond_rounding`):
/// 1.0e-12 at N = 16 (links 4 and 7), 5e-11 at N = 32 (8 and 15), 1.4e-10 at N = 48 (12 and
/// 23), 7.7e-10 at N = 64 (16 and 31); the root-finding adds ~2e-13 at N = 16 (two scans of
/// the same column, 18.1681482552040 and 18.1681482552005).
fn flutter_resolution(links: usize) -> f64 {
    match links {
        ..=16 => 2e-12,
        17..=32 => 1e-10,
        33..=48 => 2e-10,
        _ => 1e-9,
    }
}

/// Half a unit in the last digit of `printed`.
fn half_unit(printed: &str) -> f64 {
    let decimals = printed.split('.').nth(1).map_or(0, str::len);
    0.5 * 10f64.powi(-(decimals as i32))
}

#[test]
fn window_ends_agree_with_values_computed_outside_the_project() {
    for (links, b, lower, upper) in NUMPY_ENDS {
        let k_max = if links == 64 {
            480.0
        } else {
            0.25 * (links * links) as f64
        };
        let [lo, hi] = window(links, b, k_max);
        // A divergence end is an eigenvalue of W, accurate to eps |W|: to the printed digits.
        if !upper.is_empty() {
            let want: f64 = upper.parse().unwrap();
            assert!(
                (hi - want).abs() <= half_unit(upper),
                "N={links} b={b}: upper end {hi} vs {upper}"
            );
        }
        // A flutter end to the printed digits or to what two computations can share.
        let want: f64 = lower.parse().unwrap();
        let tol = half_unit(lower).max(flutter_resolution(links) * want);
        assert!(
            (lo - want).abs() <= tol,
            "N={links} b={b}: lower end {lo} vs {lower} ({:e} relative)",
            (lo - want).abs() / want
        );
    }
    // Computed outside the project with mpmath (30 digits: eigenvalues of C^-1 D from the
    // project's own double C and D at N = 16, b = 0.3, and the zero of Re d^2 of the colliding
    // pair by the secant method), free of the double-precision eigen-solve and root-finding.
    let [lo, _] = window(16, 0.3, 64.0);
    let hp = 18.168_148_255_208_81;
    assert!((lo - hp).abs() <= 1e-12 * hp, "{lo} vs {hp}");
}

#[test]
fn flutter_ends_do_not_depend_on_the_reference_link_beyond_rounding() {
    // The lower end of N = 64 at b = 0.2 from the paper's reference link (31) and from link
    // 16: the same model, rounded differently. They agree to the resolution that the
    // comparison with outside values allows, and not much better (the spread is what sets it).
    let model = Model::uniform(64, 0.2, 0.0).unwrap();
    let end = |reference: usize| {
        let lin = linearize::Linearization::at_equilibrium(
            &linkfish::dynamics::Dynamics::new(&model, reference).unwrap(),
        );
        let pencil = linkfish::krein::KreinPencil::from_linearization(&lin).unwrap();
        let f = |k: f64| pencil.flutter_test(k, 0.01558272).unwrap().value;
        let (mut lo, mut hi) = (263.1155606 * (1.0 - 4e-9), 263.1155606 * (1.0 + 4e-9));
        let f_lo = f(lo);
        assert!(f_lo > 0.0 && f(hi) < 0.0, "reference {reference}");
        while hi - lo > 1e-14 * hi {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    };
    let (a, b) = (end(31), end(16));
    let spread = (a - b).abs() / a;
    assert!(spread < flutter_resolution(64), "{a} vs {b} ({spread:e})");
}

/// The smallest singular value of `a`.
fn sigma_min(a: &DMatrix<f64>) -> f64 {
    a.clone().svd(false, false).singular_values.min()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Near the divergence end of long chains (k within 1e-9..1e-3 relative of a zero of
    /// det A'), a negative LU determinant certified by the smallest singular value (far above
    /// the LU's backward error) proves a real eigenvalue > 0: never called stable.
    #[test]
    fn negative_determinant_near_long_chain_ends_is_never_stable(
        links in 12usize..=64, b in 0.05f64..0.9, e in -9.0f64..-3.0, side in prop::bool::ANY, which in 0usize..3,
    ) {
        let line = KLine::new(links, b).unwrap();
        let ks = line.divergence_stiffnesses();
        prop_assume!(!ks.is_empty());
        let kd = ks[ks.len() - 1 - which.min(ks.len() - 1)];
        prop_assume!(kd > 0.0);
        let k = kd * (1.0 + if side { 1.0 } else { -1.0 } * 10f64.powf(e));
        let a = reduced(links, b, k);
        let det = a.clone().lu().determinant();
        let certified = sigma_min(&a) > 1e3 * (a.nrows() as f64) * f64::EPSILON * a.norm();
        if det < 0.0 && certified {
            let (v, g) = line.judge(k).unwrap();
            prop_assert!(v != Verdict::Stable, "N={} b={} k={}: det {:e} yet stable", links, b, k, det);
            prop_assert!(g > 0.0);
        }
    }
}
