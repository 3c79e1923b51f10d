//! Boundaries by continuation in b agree with the per-column interval search
//! ([`stable_intervals`]), every interval in the same number and every end within 1e-9
//! relative: for N = 2, 3, 8, 16 at all 200 values of b of the benchmark's axis, for N = 32 at
//! every 10th column of the same 200-value continuation, and for N = 64 at eight columns of the
//! continuation over the axis's first 40 values (b = 0.01 ... 0.30: two windows that merge near
//! b = 0.04, where a frozen end was once found). The per-column search costs seconds per
//! column at N = 64, so the full 200-column comparison at N = 32 and 64 is in `npm run bench`.

use linkfish::boundary::{continued_intervals, stable_intervals};
use linkfish::map::Axis;

/// Required agreement of every end (the 1e-9).
const AGREEMENT: f64 = 1e-9;

/// Compares the continuation over the first `columns` values of the 200-value axis with the
/// per-column search at `sampled` of them; returns the number of ends compared.
fn compare(links: usize, k_max: f64, columns: usize, sampled: &[usize]) -> usize {
    let bs: Vec<f64> = Axis::b(0.01, 1.5, 200).unwrap().values()[..columns].to_vec();
    let continued = continued_intervals(links, &bs, k_max).unwrap();
    assert_eq!(continued.len(), bs.len());
    let mut ends = 0;
    for &i in sampled {
        let b = bs[i];
        let reference = stable_intervals(links, b, k_max).unwrap();
        let got = &continued[i];
        assert_eq!(
            got.len(),
            reference.len(),
            "N={links} b={b}: continued {got:?} vs per-column {reference:?}"
        );
        for (x, y) in got.iter().flatten().zip(reference.iter().flatten()) {
            if *y == 0.0 {
                assert_eq!(*x, 0.0, "N={links} b={b}");
                continue;
            }
            let err = (x - y).abs() / y;
            assert!(
                err <= AGREEMENT,
                "N={links} b={b}: end {x} vs per-column {y} ({err:e})"
            );
            ends += 1;
        }
    }
    ends
}

#[test]
fn short_chains_at_every_column() {
    for (links, k_max) in [(2, 3.0), (3, 3.0), (8, 10.0), (16, 30.0)] {
        let all: Vec<usize> = (0..200).collect();
        let ends = compare(links, k_max, 200, &all);
        assert!(ends > 100, "N={links}: only {ends} ends compared");
    }
}

#[test]
fn thirty_two_links_at_every_tenth_column() {
    let sampled: Vec<usize> = (5..200).step_by(10).collect();
    let ends = compare(32, 120.0, 200, &sampled);
    assert!(ends >= 20, "only {ends} ends compared");
}

#[test]
fn sixty_four_links_where_two_windows_merge() {
    let ends = compare(64, 480.0, 40, &[1, 3, 5, 8, 12, 20, 30, 39]);
    assert!(ends >= 16, "only {ends} ends compared");
}
