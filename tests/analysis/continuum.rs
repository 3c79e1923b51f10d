//! The continuum limit (`src/analysis/limit.rs`, `src/analysis/continuum.rs`): the closed form of `k_ref(N)`
//! and of every divergence point against determinant zeros found without eigenvalues; the
//! ladder's ends; the beam's own convergence under refinement; the beam against the
//! Richardson extrapolation of the chains; where the region closes.

use linkfish::boundary;
use linkfish::continuum::{Beam, BeamLength};
use linkfish::limit::{self, Body, divergence_points, k_ref};

/// Relative agreement the issue asks of the closed form.
const CLOSED_FORM_TOLERANCE: f64 = 1e-10;

#[test]
fn divergence_points_are_the_closed_form_for_every_n() {
    // Zeros of det A'(k) by LU sign changes on (0, 2 k_ref], each matched to
    // k_j = (1 - b^2) / (4 sin^2(j pi / 2N)); the largest is (1 - b^2) k_ref(N).
    for &n in &[2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64] {
        for b in [0.05, 0.2, 0.55] {
            let kr = k_ref(n);
            let zeros = limit::determinant_zeros(n, b, 1e-3 * kr, 2.0 * kr, 400).unwrap();
            let exact = divergence_points(n, b);
            assert!(!zeros.is_empty(), "N={n} b={b}");
            let top = zeros.iter().copied().fold(0.0, f64::max);
            let rel = (top / ((1.0 - b * b) * kr) - 1.0).abs();
            assert!(
                rel < CLOSED_FORM_TOLERANCE,
                "N={n} b={b}: {top} vs {} ({rel:e})",
                (1.0 - b * b) * kr
            );
            for z in &zeros {
                let near = exact
                    .iter()
                    .map(|e| (z / e - 1.0).abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    near < CLOSED_FORM_TOLERANCE,
                    "N={n} b={b}: zero {z} is no k_j ({near:e})"
                );
            }
        }
    }
}

#[test]
fn k_ref_is_the_b_to_0_limit_of_the_window_end() {
    // The window's upper end, from the interval search, is (1 - b^2) k_ref(N) to 1e-10
    // relative, so k_ref(N) is its limit b -> 0. With k_max = 2 k_ref(N) these ends fall on
    // scan points (200 (1 - b^2) is an integer), which the search must handle.
    for &n in &[2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64] {
        for b in [0.1, 0.2, 0.4] {
            let kr = k_ref(n);
            let iv = boundary::stable_intervals(n, b, 2.0 * kr).unwrap();
            let hi = iv.last().unwrap()[1];
            let rel = (hi / ((1.0 - b * b) * kr) - 1.0).abs();
            assert!(rel < CLOSED_FORM_TOLERANCE, "N={n} b={b}: {hi} ({rel:e})");
        }
    }
}

#[test]
fn beam_converges_under_refinement() {
    // Legendre modes 12, 16, 24, 32: each end settles spectrally; 24 and 32 agree to 1e-10,
    // and the upper end is the static buckling load 1 - b^2.
    for b in [0.1, 0.3, 0.6] {
        let ends: Vec<[f64; 2]> = [12, 16, 24, 32]
            .iter()
            .map(|&m| {
                let iv = Beam::new(b, BeamLength::Limit, m)
                    .unwrap()
                    .stable_intervals(2.0)
                    .unwrap();
                assert_eq!(iv.len(), 1, "b={b} modes={m}: {iv:?}");
                iv[0]
            })
            .collect();
        for e in 0..2 {
            let d_coarse = (ends[1][e] - ends[0][e]).abs();
            let d_fine = (ends[3][e] - ends[2][e]).abs();
            assert!(d_fine < 1e-10, "b={b} end {e}: {ends:?}");
            assert!(d_fine <= d_coarse.max(1e-12), "b={b} end {e}: {ends:?}");
        }
        assert!(
            (ends[3][1] - (1.0 - b * b)).abs() < 1e-10,
            "b={b}: {ends:?}"
        );
    }
}

#[test]
fn beam_agrees_with_the_extrapolated_ladder() {
    // The whole ladder, N = 2 ... 64, each end extrapolated in its measured order; the beam
    // must agree to 1e-3 and within the extrapolation's own error estimate.
    for b in [0.2, 0.45] {
        let l = limit::continuum_limit(b, 64).unwrap();
        assert_eq!(l.kappa_limit.len(), 1, "{l:?}");
        assert_eq!(l.continuum_intervals.len(), 1, "{l:?}");
        for e in 0..2 {
            let diff = (l.kappa_limit[0][e] - l.continuum_intervals[0][e]).abs();
            assert!(diff < 1e-3, "b={b} end {e}: {l:?}");
            assert!(
                diff <= l.kappa_limit_error[0][e] + 1e-9,
                "b={b} end {e}: {diff} vs {:?}",
                l.kappa_limit_error
            );
        }
        // The lower end rises monotonically with N (as measured), the upper is 1 - b^2.
        let lows: Vec<f64> = l.ladder.iter().map(|r| r.kappa_intervals[0][0]).collect();
        assert!(lows.windows(2).all(|w| w[1] > w[0]), "b={b}: {lows:?}");
        for r in &l.ladder {
            let hi = r.kappa_intervals[0][1];
            assert!(
                (hi - (1.0 - b * b)).abs() < 1e-9,
                "b={b} N={}: {hi}",
                r.links
            );
        }
        // Its measured order tends to 2.
        let last = l.extrapolations[0][0].steps.last().unwrap();
        let p = last.order.unwrap();
        assert!((1.8..2.6).contains(&p), "b={b}: order {p}");
    }
}

#[test]
fn the_region_closes_where_the_ladder_says() {
    // The paper's tips of the two- and three-link regions, and the beam's tip against the
    // Richardson extrapolation of the tips of N = 4, 8, 16.
    let tip = |body| limit::closing_b(body, 0.5, 0.95, 1e-9).unwrap();
    assert!((tip(Body::Chain(2)) - 0.834).abs() < 1e-3);
    assert!((tip(Body::Chain(3)) - 0.802).abs() < 1e-3);
    let chain: Vec<f64> = [4, 8, 16].iter().map(|&n| tip(Body::Chain(n))).collect();
    let e = limit::extrapolate(&[4, 8, 16], &chain).unwrap();
    let beam = tip(Body::Continuum);
    assert!((e.value - beam).abs() < 1e-4, "{e:?} vs {beam}");
}

#[test]
fn beam_of_a_chains_length_tends_to_the_limit() {
    // The beam as long as an N-link chain, with its rotary inertia, buckles at
    // kappa = (1 - b^2) N^2 / (pi^2 k_ref(N)) and its flutter end tends to the limit's.
    let b = 0.3;
    let limit_low = Beam::new(b, BeamLength::Limit, 24)
        .unwrap()
        .stable_intervals(2.0)
        .unwrap()[0][0];
    let mut last = f64::INFINITY;
    for n in [4, 16, 64] {
        let beam = Beam::new(b, BeamLength::Chain(n), 24).unwrap();
        let kd = (1.0 - b * b) * (n * n) as f64 / (std::f64::consts::PI.powi(2) * k_ref(n));
        assert!((beam.static_divergence() / kd - 1.0).abs() < 1e-14);
        let iv = beam.stable_intervals(2.0).unwrap();
        let gap = (iv[0][0] - limit_low).abs();
        assert!(gap < last, "N={n}: {iv:?} vs {limit_low}");
        last = gap;
    }
    assert!(last < 1e-3);
}
