//! The paper's statements (Jing & Kanso, DETC2009-86911), reproduced by the general-N model.

use linkfish::map::{Axis, boundary_curves, stability_map};
use linkfish::paper::{self, FIG4, FIG6, RunSet};
use linkfish::simulate::{DEFAULT_RTOL, SimulationConfig, simulate};
use linkfish::stability::{Verdict, rigid_ellipse_growth_rate, spectrum};
use linkfish::{Model, boundary};

fn verdict(links: usize, b: f64, k: f64) -> Verdict {
    spectrum(&Model::uniform(links, b, k).unwrap())
        .unwrap()
        .verdict
}

#[test]
fn one_ellipse_is_unstable_for_every_b_below_1_and_stable_above() {
    for i in 1..100 {
        let b = i as f64 * 0.01;
        let s = spectrum(&Model::new(1, b, None).unwrap()).unwrap();
        assert_ne!(s.verdict, Verdict::Stable, "b = {b}");
        // sigma = U sqrt((m2 - m1) m1 / (m2 J)), the paper's closed form.
        let sigma = rigid_ellipse_growth_rate(b);
        assert!(
            (s.growth_rate - sigma).abs() <= 1e-12 * sigma,
            "b = {b}: {} vs {sigma}",
            s.growth_rate
        );
    }
    for i in 1..50 {
        let b = 1.0 + i as f64 * 0.1;
        assert_eq!(
            spectrum(&Model::new(1, b, None).unwrap()).unwrap().verdict,
            Verdict::Stable,
            "b = {b}"
        );
    }
}

#[test]
fn two_links_at_b_0_2_figure_2() {
    assert_eq!(verdict(2, 0.2, 0.2), Verdict::Flutter);
    assert_eq!(verdict(2, 0.2, 0.4), Verdict::Stable);
    assert_eq!(verdict(2, 0.2, 0.6), Verdict::Divergence);
}

#[test]
fn three_links_at_b_0_2_figure_5() {
    assert_ne!(verdict(3, 0.2, 0.4), Verdict::Stable);
    assert_eq!(verdict(3, 0.2, 0.8), Verdict::Stable);
    assert_ne!(verdict(3, 0.2, 1.2), Verdict::Stable);
}

/// The relative variation of the kinetic energy of each run of one of the paper's sets.
fn ke_variations(set: &RunSet) -> Vec<f64> {
    set.ks
        .iter()
        .map(|&k| ke_variation(set.links, k, set.theta0.to_vec(), set.t_end))
        .collect()
}

fn ke_variation(links: usize, k: f64, theta0: Vec<f64>, t_end: f64) -> f64 {
    let cfg = SimulationConfig::new(
        Model::uniform(links, paper::B, k).unwrap(),
        theta0,
        paper::SPEED,
        t_end,
        501,
        DEFAULT_RTOL,
    )
    .unwrap();
    let tr = simulate(&cfg);
    assert!(tr.error.is_none());
    assert!(tr.energy_drift < 1e-10, "energy drift {}", tr.energy_drift);
    let max = tr.kinetic_energy.iter().copied().fold(f64::MIN, f64::max);
    let min = tr.kinetic_energy.iter().copied().fold(f64::MAX, f64::min);
    (max - min) / tr.kinetic_energy[0]
}

#[test]
fn kinetic_energy_figure_4a() {
    // q0 = [1, 0, 0, 0.001, 0], t in [0, 50], k = 0.2, 0.4, 0.6.
    assert_eq!(
        (FIG4.links, FIG4.ks, FIG4.t_end),
        (2, [0.2, 0.4, 0.6], 50.0)
    );
    let v = ke_variations(&FIG4);
    assert!(v[1] < 1e-3, "stable run varies by {}", v[1]);
    assert!(v[0] > 0.1 && v[2] > 0.05, "unstable runs vary by {v:?}");
    assert!(v[0] > 50.0 * v[1] && v[2] > 50.0 * v[1], "{v:?}");
}

#[test]
fn kinetic_energy_figure_6a() {
    // q0 = [1, 0, 0, 0.01, 0, -0.02, 0], t in [0, 100], k = 0.4, 0.8, 1.2.
    assert_eq!(
        (FIG6.links, FIG6.ks, FIG6.t_end),
        (3, [0.4, 0.8, 1.2], 100.0)
    );
    assert_eq!(FIG6.theta0, [0.01, -0.02]);
    let v = ke_variations(&FIG6);
    assert!(v[1] < 0.03, "stable run varies by {}", v[1]);
    assert!(v[0] > 0.1 && v[2] > 0.08, "unstable runs vary by {v:?}");
    assert!(v[0] > 4.0 * v[1] && v[2] > 4.0 * v[1], "{v:?}");
}

/// Connected components (4-neighbour) of the stable cells of a map.
fn stable_components(links: usize, b: &Axis, k: &Axis) -> Vec<Vec<(usize, usize)>> {
    let m = stability_map(links, b, k).unwrap();
    let (nb, nk) = (b.count, k.count);
    let stable = |ib: usize, ik: usize| m.verdict[ik * nb + ib].is_stable();
    let mut seen = vec![false; nb * nk];
    let mut comps = Vec::new();
    for ik in 0..nk {
        for ib in 0..nb {
            if seen[ik * nb + ib] || !stable(ib, ik) {
                continue;
            }
            let mut stack = vec![(ib, ik)];
            let mut comp = Vec::new();
            seen[ik * nb + ib] = true;
            while let Some((x, y)) = stack.pop() {
                comp.push((x, y));
                let mut push = |x: usize, y: usize| {
                    if x < nb && y < nk && !seen[y * nb + x] && stable(x, y) {
                        seen[y * nb + x] = true;
                        stack.push((x, y));
                    }
                };
                push(x + 1, y);
                push(x, y + 1);
                if x > 0 {
                    push(x - 1, y);
                }
                if y > 0 {
                    push(x, y - 1);
                }
            }
            comps.push(comp);
        }
    }
    comps
}

#[test]
fn two_regions_of_stability_for_two_and_three_links() {
    // Grid cells avoid b = 1 exactly; k from 0.02 (k = 0 has extra zero eigenvalues).
    let b = Axis::b(0.02, 1.49, 50).unwrap();
    let k = Axis::k(0.02, 3.0, 60).unwrap();
    for links in [2, 3] {
        let comps = stable_components(links, &b, &k);
        let big: Vec<_> = comps.iter().filter(|c| c.len() >= 5).collect();
        assert_eq!(
            big.len(),
            2,
            "N = {links}: component sizes {:?}",
            comps.iter().map(Vec::len).collect::<Vec<_>>()
        );
        let slender = big
            .iter()
            .filter(|c| c.iter().all(|&(ib, _)| b.value(ib) < 1.0))
            .count();
        let bluff = big
            .iter()
            .filter(|c| c.iter().all(|&(ib, _)| b.value(ib) > 1.0))
            .count();
        assert_eq!((slender, bluff), (1, 1), "N = {links}");
    }
}

/// Area of the stable region for b < 1 and its mean k, by the trapezoidal rule over boundary
/// curves (interval ends located by root-finding).
fn slender_region(links: usize) -> (f64, f64) {
    let b = Axis::b(0.01, 0.99, 99).unwrap();
    let cols = boundary_curves(links, &b, 4.0).unwrap();
    let h = (b.hi - b.lo) / (b.count - 1) as f64;
    let widths: Vec<f64> = cols
        .iter()
        .map(|c| c.intervals.iter().map(|[lo, hi]| hi - lo).sum())
        .collect();
    let moments: Vec<f64> = cols
        .iter()
        .map(|c| {
            c.intervals
                .iter()
                .map(|[lo, hi]| 0.5 * (hi * hi - lo * lo))
                .sum()
        })
        .collect();
    let trap = |v: &[f64]| h * (v.iter().sum::<f64>() - 0.5 * (v[0] + v[v.len() - 1]));
    let area = trap(&widths);
    (area, trap(&moments) / area)
}

#[test]
fn three_link_region_for_b_below_1_is_larger_and_at_larger_k() {
    let (a2, k2) = slender_region(2);
    let (a3, k3) = slender_region(3);
    assert!(a2 > 0.0 && a3 > a2, "areas {a2} (N = 2), {a3} (N = 3)");
    assert!(k3 > k2, "mean k {k2} (N = 2), {k3} (N = 3)");
}

#[test]
fn stable_windows_at_b_0_2_contain_the_papers_stable_stiffness() {
    let iv2 = boundary::stable_intervals(2, 0.2, 2.0).unwrap();
    assert!(
        iv2.iter().any(|[lo, hi]| *lo < 0.4 && 0.4 < *hi)
            && !iv2.iter().any(|[lo, hi]| *lo < 0.6 && 0.6 < *hi)
    );
    let iv3 = boundary::stable_intervals(3, 0.2, 3.0).unwrap();
    assert!(iv3.iter().any(|[lo, hi]| *lo < 0.8 && 0.8 < *hi));
    assert!(
        !iv3.iter()
            .any(|[lo, hi]| (*lo < 0.4 && 0.4 < *hi) || (*lo < 1.2 && 1.2 < *hi))
    );
}

#[test]
fn divergence_edges_are_located_to_1e_12() {
    // The upper (divergence) edge of the slender stable window sits where the springs balance
    // the destabilising Munk moment of the straight chain: k = (m2 - m1)/2 for two links and
    // k = m2 - m1 for three (m2 - m1 = 1 - b^2), a closed form that the root-finding must hit.
    for i in 1..14 {
        let b = 0.05 * i as f64;
        let munk = 1.0 - b * b;
        for (links, k_max, edge) in [(2, 2.0, 0.5 * munk), (3, 3.0, munk)] {
            let iv = boundary::stable_intervals(links, b, k_max).unwrap();
            let top = iv.iter().map(|p| p[1]).fold(0.0, f64::max);
            assert!(
                (top - edge).abs() <= 1e-12 * edge,
                "N = {links}, b = {b}: {top} vs {edge}"
            );
        }
    }
}
