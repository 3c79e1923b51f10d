//! Stable intervals located by root-finding agree with a brute-force fine-grid scan wherever the
//! scan resolves them: every interval of the scan (two or more consecutive stable points) lies
//! within one located interval, its ends within one grid spacing of the located ends.

use linkfish::Model;
use linkfish::boundary::stable_intervals;
use linkfish::stability::spectrum;

fn scan(links: usize, b: f64, k_max: f64, n: usize) -> Vec<[f64; 2]> {
    let h = k_max / n as f64;
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    let mut last = 0.0;
    for i in 1..=n {
        let k = h * i as f64;
        let stable = spectrum(&Model::uniform(links, b, k).unwrap())
            .unwrap()
            .verdict
            .is_stable();
        match (stable, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                out.push([s, last]);
                start = None;
            }
            _ => {}
        }
        if stable {
            last = k;
        }
    }
    if let Some(s) = start {
        out.push([s, last]);
    }
    out
}

#[test]
fn located_intervals_agree_with_a_fine_scan() {
    let mut compared = 0;
    for (links, b, k_max) in [
        (2, 0.2, 2.0),
        (2, 0.6, 2.0),
        (3, 0.2, 3.0),
        (3, 0.45, 3.0),
        (4, 0.3, 4.0),
        (6, 0.25, 6.0),
        (2, 1.3, 2.0),
    ] {
        let n = 4000;
        let h = k_max / n as f64;
        let located = stable_intervals(links, b, k_max).unwrap();
        for [s_lo, s_hi] in scan(links, b, k_max, n) {
            if s_hi - s_lo < h {
                continue; // a single stable grid point: not resolved by the scan
            }
            let hit = located
                .iter()
                .find(|[lo, hi]| *lo <= s_lo + 1e-12 && s_hi <= *hi + 1e-12)
                .unwrap_or_else(|| {
                    panic!("N={links} b={b}: scan interval [{s_lo}, {s_hi}] not in {located:?}")
                });
            assert!(
                s_lo - hit[0] <= h + 1e-12,
                "N={links} b={b}: lower end {} vs scan {s_lo}",
                hit[0]
            );
            if hit[1] < k_max {
                assert!(
                    hit[1] - s_hi <= h + 1e-12,
                    "N={links} b={b}: upper end {} vs scan {s_hi}",
                    hit[1]
                );
            }
            compared += 1;
        }
        // Conversely every located interval wider than two grid spacings is seen by the scan.
        let scanned = scan(links, b, k_max, n);
        for [lo, hi] in &located {
            if hi - lo > 2.0 * h {
                assert!(
                    scanned.iter().any(|[s, e]| s < hi && e > lo),
                    "N={links} b={b}: [{lo}, {hi}] unseen"
                );
            }
        }
    }
    assert!(compared >= 6, "only {compared} intervals compared");
}
