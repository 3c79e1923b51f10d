//! The paper's two-link linearisation, Eqn. (14), with its missing entry restored
//! (`C[1][4] = m2 a`, row 2 of the printed matrix; see `docs/paper.md`), is an independent oracle
//! for the general-N Jacobian: its eigenvalues must agree with ours to 1e-12 over a (b, k) grid.
//! Variables there: q = [v_x, v_y, Omega_1, theta, theta_dot] with v the joint velocity in link
//! 1's frame; the spectra agree although the variables differ.

use linkfish::params::Inertia;
use linkfish::{Model, stability};
use nalgebra::{Complex, DMatrix};

/// Eqn. (14) of the paper, `C dq_dot = D dq`, with the correction; `a = U = 1`.
fn paper_two_link(b: f64, k: f64, corrected: bool) -> (DMatrix<f64>, DMatrix<f64>) {
    let Inertia { m1, m2, j } = Inertia::of_ellipse(b);
    let (a, u) = (1.0, 1.0);
    let beta = (m1 - m2) * u;
    let jj = j + m2 * a * a;
    #[rustfmt::skip]
    let c = DMatrix::from_row_slice(5, 5, &[
        1.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 2.0 * m2, 0.0, 0.0, if corrected { m2 * a } else { 0.0 },
        0.0, 0.0, 2.0 * jj, 0.0, jj,
        0.0, -m2 * a, jj, 0.0, 0.0,
        0.0, 0.0, 0.0, 1.0, 0.0,
    ]);
    #[rustfmt::skip]
    let d = DMatrix::from_row_slice(5, 5, &[
        0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, -2.0 * m1 * u, 0.0, -beta,
        0.0, 2.0 * beta, 0.0, -beta * u, 0.0,
        0.0, beta, m2 * a * u, k, 0.0,
        0.0, 0.0, 0.0, 0.0, 1.0,
    ]);
    (c, d)
}

fn sorted(mut ev: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    ev
}

fn oracle_eigenvalues(b: f64, k: f64, corrected: bool) -> Vec<Complex<f64>> {
    let (c, d) = paper_two_link(b, k, corrected);
    let a = c.lu().solve(&d).unwrap();
    sorted(stability::eigenvalues(&a).unwrap())
}

/// Distance between two spectra, matching each eigenvalue to its nearest partner.
fn spectral_distance(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let one_way = |x: &[Complex<f64>], y: &[Complex<f64>]| {
        x.iter()
            .map(|p| {
                y.iter()
                    .map(|q| (p - q).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    };
    one_way(a, b).max(one_way(b, a))
}

#[test]
fn general_jacobian_matches_the_corrected_two_link_matrices() {
    let mut worst: f64 = 0.0;
    let mut cases = 0;
    for ib in 0..12 {
        let b = 0.05 + 0.13 * ib as f64;
        for ik in 0..12 {
            let k = 0.03 + 0.17 * ik as f64;
            let ours = linkfish::linearize::jacobian(&Model::uniform(2, b, k).unwrap()).unwrap();
            let ours = sorted(stability::eigenvalues(&ours).unwrap());
            let theirs = oracle_eigenvalues(b, k, true);
            // Away from collisions eigenvalues are well conditioned; skip the few grid points
            // within 1e-3 of a double eigenvalue, where both sides are only sqrt(eps) accurate.
            let min_gap = theirs
                .iter()
                .enumerate()
                .flat_map(|(i, p)| theirs[i + 1..].iter().map(move |q| (p - q).norm()))
                .fold(f64::INFINITY, f64::min);
            if min_gap < 1e-3 {
                continue;
            }
            let dist = spectral_distance(&ours, &theirs);
            worst = worst.max(dist);
            cases += 1;
            assert!(dist < 1e-12, "b = {b}, k = {k}: spectra differ by {dist}");
        }
    }
    assert!(cases > 100, "only {cases} grid points compared");
    eprintln!("two-link oracle: {cases} grid points, worst spectral distance {worst:e}");
}

#[test]
fn the_printed_matrices_contradict_the_paper_at_b_0_2() {
    // As printed (entry missing), Eqn. (14) predicts instability for every k at b = 0.2,
    // contradicting the paper's own Fig. 2; restored, it gives the stable window.
    let growth = |ev: &[Complex<f64>]| ev.iter().map(|z| z.re).fold(0.0, f64::max);
    let printed_unstable =
        (1..=40).all(|i| growth(&oracle_eigenvalues(0.2, 0.02 * i as f64, false)) > 1e-6);
    assert!(printed_unstable);
    assert!(growth(&oracle_eigenvalues(0.2, 0.4, true)) < 1e-9);
}
