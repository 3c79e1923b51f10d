//! Boundaries by continuation in b agree with the per-column interval search: for N = 2, 3, 8,
//! 16 at all 200 values of b of the benchmark's axis, for N = 32 and 64 at every 10th / 25th
//! column of the same 200-value continuation (the per-column search costs seconds per column
//! there), every interval in the same number and every end within 1e-9 relative.
#![cfg(not(target_arch = "wasm32"))]

use linkfish::boundary::{continued_intervals, stable_intervals};
use linkfish::map::Axis;

fn compare(links: usize, k_max: f64, stride: usize) -> usize {
    let bs = Axis::b(0.01, 1.5, 200).unwrap().values();
    let continued = continued_intervals(links, &bs, k_max).unwrap();
    assert_eq!(continued.len(), bs.len());
    let mut ends = 0;
    for (i, b) in bs.iter().enumerate().skip(stride / 2).step_by(stride) {
        let reference = stable_intervals(links, *b, k_max).unwrap();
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
                err <= 1e-9,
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
        let ends = compare(links, k_max, 1);
        assert!(ends > 100, "N={links}: only {ends} ends compared");
    }
}

#[test]
fn long_chains_at_sampled_columns() {
    for (links, k_max, stride) in [(32, 120.0, 10), (64, 480.0, 25)] {
        let ends = compare(links, k_max, stride);
        assert!(ends >= 8, "N={links}: only {ends} ends compared");
    }
}
