//! The coupled added mass (`linkfish::hydro`) against independent solutions: the closed forms of
//! one ellipse, the method of images for two circles, the dipole estimate at large gaps; its
//! symmetry, positivity and convergence; and the coupled model's exact Jacobian against central
//! differences of its nonlinear right-hand side.

use linkfish::dynamics::Dynamics;
use linkfish::hydro::{CoupledAddedMass, Resolution};
use linkfish::kinematics::Chain;
use linkfish::linearize::Linearization;
use linkfish::{Hydro, Model};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Accuracy target of the coupled added mass (relative to the largest entry).
const TARGET: f64 = 1e-10;

#[test]
fn one_ellipse_matches_the_closed_forms() {
    for b in [0.05, 0.1, 0.2, 0.5, 1.0, 1.5, 2.0] {
        let m = CoupledAddedMass::new(1, b, 0.0)
            .unwrap()
            .added_mass_at(&[])
            .unwrap();
        let b2 = b * b;
        // pi (a^2 - b^2)^2 / 8, pi b^2, pi a^2 in units of rho pi a^2.
        let exact = [(1.0 - b2) * (1.0 - b2) / 8.0, b2, 1.0];
        for i in 0..3 {
            assert!(
                (m[(i, i)] - exact[i]).abs() <= TARGET * exact[i].max(1e-3),
                "b = {b}: M[{i}][{i}] = {} vs {}",
                m[(i, i)],
                exact[i]
            );
            for j in 0..3 {
                if i != j {
                    assert!(
                        m[(i, j)].abs() < TARGET,
                        "b = {b}: M[{i}][{j}] = {}",
                        m[(i, j)]
                    );
                }
            }
        }
    }
}

/// A complex number, for the image series (kept local: the test shares no code with the solver).
#[derive(Clone, Copy, Debug)]
struct C(f64, f64);
impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn conj(self) -> C {
        C(self.0, -self.1)
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
}

/// The exact added mass of two unit circles centred at `(0, 0)` and `(d, 0)` by the method of
/// images (Milne-Thomson's circle theorem): a circle translating with complex velocity `V` alone
/// is the dipole `w = -V / (z - c)`; a dipole `mu` at `p` (relative to a circle's centre) outside
/// a fixed unit circle has the image `-conj(mu) / conj(p)^2` at `1 / conj(p)`. Reflecting every
/// generation of images in the other circle until they are below 1e-20 gives the potential
/// exactly; `-rho oint phi g ds` is then integrated by the trapezoidal rule on the circle (exact
/// to rounding for this analytic periodic integrand). Rotations of a circle move no fluid.
fn two_circles_by_images(d: f64) -> DMatrix<f64> {
    let c = [C(0.0, 0.0), C(d, 0.0)];
    let mut m = DMatrix::zeros(6, 6);
    for k in 0..2 {
        for (l, v) in [(1, C(1.0, 0.0)), (2, C(0.0, 1.0))] {
            let mut all = vec![(C(-v.0, -v.1), c[k], k)];
            let mut last = all.clone();
            while last.iter().map(|d| d.0.abs()).fold(0.0, f64::max) > 1e-20 {
                last = last
                    .iter()
                    .map(|&(mu, z, inside)| {
                        let other = 1 - inside;
                        let p = z.sub(c[other]);
                        let image = mu.conj().div(p.conj().mul(p.conj()));
                        (
                            C(-image.0, -image.1),
                            c[other].add(C(1.0, 0.0).div(p.conj())),
                            other,
                        )
                    })
                    .collect();
                all.extend(last.iter().copied());
            }
            let q = 2000;
            for i in 0..2 {
                for mm in 1..3 {
                    let mut s = 0.0;
                    for j in 0..q {
                        let t = 2.0 * PI * j as f64 / q as f64;
                        let n = C(t.cos(), t.sin());
                        let z = c[i].add(n);
                        let w = all
                            .iter()
                            .fold(C(0.0, 0.0), |acc, &(mu, zj, _)| acc.add(mu.div(z.sub(zj))));
                        let g = if mm == 1 { n.0 } else { n.1 };
                        s += w.0 * g * 2.0 * PI / q as f64;
                    }
                    // rho = 1 / pi in units of rho pi a^2.
                    m[(3 * i + mm, 3 * k + l)] = -s / PI;
                }
            }
        }
    }
    m
}

#[test]
fn two_circles_match_the_method_of_images() {
    for gap in [0.05, 0.1, 0.3, 1.0, 3.0] {
        let exact = two_circles_by_images(2.0 + gap);
        let m = CoupledAddedMass::new(2, 1.0, gap)
            .unwrap()
            .added_mass_at(&[0.0])
            .unwrap();
        let err = (&m - &exact).amax();
        assert!(err < TARGET, "gap = {gap}: max error {err:e}\n{m}\n{exact}");
        // The coupling is real: the cross term is far from zero at small gaps.
        assert!(exact[(1, 4)] < -0.1 || gap > 0.5);
    }
}

fn placements(chain: &Chain, theta: &[f64]) -> Vec<[f64; 4]> {
    chain
        .poses([0.0, 0.0, 0.0], theta)
        .iter()
        .map(|p| [p[0], p[1], p[2].cos(), p[2].sin()])
        .collect()
}

#[test]
fn symmetric_and_positive_definite() {
    for (n, b, gap, theta) in [
        (2, 0.2, 0.1, vec![0.7]),
        (3, 0.3, 0.1, vec![0.4, -0.3]),
        (4, 0.5, 0.2, vec![0.3, 0.5, -0.2]),
        (3, 0.7, 0.5, vec![0.2, 0.1]),
    ] {
        let solver = CoupledAddedMass::new(n, b, gap).unwrap();
        let chain = Chain::new(n, 0).unwrap().with_gap(gap);
        let raw = solver
            .raw_added_mass_at_placements(&placements(&chain, &theta))
            .unwrap();
        let asym = (&raw - raw.transpose()).amax() / raw.amax();
        assert!(asym < TARGET, "N = {n}, b = {b}: asymmetry {asym:e}");
        let m = solver.added_mass_at(&theta).unwrap();
        assert_eq!(m, m.transpose());
        // (Circles, b = 1, move no fluid by rotating: only semidefinite, hence b != 1 here.)
        let eig = m.clone().symmetric_eigen();
        let min = eig.eigenvalues.min();
        assert!(min > 0.0, "N = {n}, b = {b}: smallest eigenvalue {min}");
    }
}

#[test]
fn coupling_decays_as_the_dipole_estimate() {
    // Far apart, each ellipse is a dipole of strength mu = (M_f + rho A) V / (2 pi rho): in paper
    // units mu_x = (b^2 + b) / 2 along the chain and mu_y = (1 + b) / 2 across it. Two dipoles
    // a distance D apart along x interact with M_12 ~ 2 mu (I - 2 x x^T) mu / D^2: -2 mu_x^2 / D^2
    // along the chain, +2 mu_y^2 / D^2 across it.
    let b = 0.3;
    let (mux, muy) = ((b * b + b) / 2.0, (1.0 + b) / 2.0);
    let mut dev = Vec::new();
    for gap in [8.0, 18.0, 38.0] {
        let d: f64 = 2.0 + gap;
        let m = CoupledAddedMass::new(2, b, gap.min(10.0))
            .map(|_| ())
            .and_then(|_| {
                // Beyond GAP_MAX the chain cannot be built; place the bodies directly.
                CoupledAddedMass::new(2, b, 1.0)
            })
            .unwrap()
            .added_mass_at_placements(&[[0.0, 0.0, 1.0, 0.0], [d, 0.0, 1.0, 0.0]])
            .unwrap();
        let m = DMatrix::from_row_slice(6, 6, &m);
        let xx = m[(1, 4)] * d * d / (-2.0 * mux * mux);
        let yy = m[(2, 5)] * d * d / (2.0 * muy * muy);
        dev.push(((xx - 1.0).abs(), (yy - 1.0).abs()));
        // The self blocks tend to the single ellipse's.
        assert!((m[(2, 2)] - 1.0).abs() < 5.0 / (d * d * d), "{}", m[(2, 2)]);
    }
    // Relative deviation from the estimate falls like 1/D^2 (ratio ~ 4 for each doubling).
    for w in dev.windows(2) {
        let (rx, ry) = (w[0].0 / w[1].0, w[0].1 / w[1].1);
        assert!(
            (3.0..5.5).contains(&rx) && (3.0..5.5).contains(&ry),
            "{dev:?}"
        );
    }
    assert!(dev[2].0 < 0.01 && dev[2].1 < 0.01, "{dev:?}");
}

#[test]
fn converges_spectrally_under_refinement() {
    // Three slender links, bent, tips 0.05 apart: errors against a fine mesh fall by orders of
    // magnitude per refinement until rounding (the table in docs/hydrodynamics.md).
    let (b, gap, theta) = (0.2, 0.05, [0.3, -0.2]);
    let fine = CoupledAddedMass::with_resolution(3, b, gap, Resolution::new(320, 0.8).unwrap())
        .unwrap()
        .added_mass_at(&theta)
        .unwrap();
    let errs: Vec<f64> = [48, 96, 144]
        .iter()
        .map(|&p| {
            let m = CoupledAddedMass::with_resolution(3, b, gap, Resolution::new(p, 0.8).unwrap())
                .unwrap()
                .added_mass_at(&theta)
                .unwrap();
            (&m - &fine).amax() / fine.amax()
        })
        .collect();
    assert!(
        errs[0] > 1e3 * errs[1] && errs[1] > 1e2 * errs[2],
        "{errs:?}"
    );
    assert!(errs[2] < TARGET, "{errs:?}");
    // The automatic resolution meets the target here.
    let auto = CoupledAddedMass::new(3, b, gap)
        .unwrap()
        .added_mass_at(&theta)
        .unwrap();
    assert!((&auto - &fine).amax() / fine.amax() < TARGET);
}

#[test]
fn exact_derivatives_match_central_differences_of_the_added_mass() {
    // The Taylor expansion at the straight chain (hyper-dual solves) against central
    // differences of direct solves.
    let (n, b, gap) = (3, 0.25, 0.1);
    let model = Model::uniform(n, b, 0.5)
        .unwrap()
        .with_hydro(Hydro::Coupled, gap)
        .unwrap();
    let dynamics = Dynamics::new(&model, 1).unwrap();
    let chain = *dynamics.chain();
    let solver = dynamics.coupled_added_mass().unwrap();
    for j in 0..n - 1 {
        let mut th = vec![num_dual::Dual64::from(0.0); n - 1];
        th[j].eps = 1.0;
        let exact = solver.added_mass(&chain, &chain.headings(&th)).unwrap();
        let h = 1e-4;
        let mut tp = vec![0.0; n - 1];
        tp[j] = h;
        let mut tm = vec![0.0; n - 1];
        tm[j] = -h;
        let mp = solver.added_mass(&chain, &chain.headings(&tp)).unwrap();
        let mm = solver.added_mass(&chain, &chain.headings(&tm)).unwrap();
        for e in 0..exact.len() {
            let fd = (mp[e] - mm[e]) / (2.0 * h);
            assert!(
                (fd - exact[e].eps).abs() < 1e-7,
                "joint {j}, entry {e}: {} vs {fd}",
                exact[e].eps
            );
        }
    }
}

#[test]
fn coupled_jacobian_matches_central_differences_of_the_rhs() {
    for (n, r, b, gap) in [(2, 0, 0.2, 0.1), (3, 1, 0.3, 0.2), (3, 0, 0.5, 0.5)] {
        let model = Model::uniform(n, b, 0.7)
            .unwrap()
            .with_hydro(Hydro::Coupled, gap)
            .unwrap();
        let dynamics = Dynamics::new(&model, r).unwrap();
        let a = Linearization::at_equilibrium(&dynamics).jacobian().unwrap();
        let x0 = dynamics.equilibrium(1.0);
        let dim = x0.len();
        let h = 1e-5;
        for col in 0..dim {
            let (mut xp, mut xm) = (x0.clone(), x0.clone());
            xp[col] += h;
            xm[col] -= h;
            let (mut fp, mut fm) = (vec![0.0; dim], vec![0.0; dim]);
            dynamics.rhs(&xp, &mut fp).unwrap();
            dynamics.rhs(&xm, &mut fm).unwrap();
            for row in 0..dim {
                let fd = (fp[row] - fm[row]) / (2.0 * h);
                assert!(
                    (fd - a[(row, col)]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "N = {n}, r = {r}: A[{row}][{col}] = {} vs {fd}",
                    a[(row, col)]
                );
            }
        }
    }
}

#[test]
fn coupled_energy_and_mass_matrix_are_consistent() {
    // T = 1/2 u^T M u for the coupled model, M symmetric positive definite, and M -> the
    // decoupled one as the links move apart.
    let model = Model::uniform(3, 0.2, 0.5)
        .unwrap()
        .with_hydro(Hydro::Coupled, 0.3)
        .unwrap();
    let d = Dynamics::new(&model, 1).unwrap();
    let theta = [0.4, -0.3];
    let u = [0.2, 1.0, -0.3, 0.4, 0.1];
    let m = d.mass_matrix(&theta);
    assert!((&m - m.transpose()).amax() < 1e-14);
    assert!(m.clone().cholesky().is_some());
    let uv = nalgebra::DVector::from_column_slice(&u);
    let t = 0.5 * uv.dot(&(&m * &uv));
    assert!((t - d.kinetic_energy_generic(&theta, &u)).abs() < 1e-13);

    let far = |hydro| {
        Dynamics::new(
            &Model::uniform(2, 0.2, 0.5)
                .unwrap()
                .with_hydro(hydro, 10.0)
                .unwrap(),
            0,
        )
        .unwrap()
        .mass_matrix(&[0.3])
    };
    let (c, dc) = (far(Hydro::Coupled), far(Hydro::Decoupled));
    assert!((&c - &dc).amax() < 0.02 * dc.amax(), "{c}\n{dc}");
    assert!((&c - &dc).amax() > 1e-6);
}

#[test]
fn gap_moves_the_hinges_in_both_models() {
    for hydro in [Hydro::Decoupled, Hydro::Coupled] {
        let model = Model::uniform(3, 0.2, 0.5)
            .unwrap()
            .with_hydro(hydro, 0.3)
            .unwrap();
        let d = Dynamics::new(&model, 1).unwrap();
        let poses = d.chain().poses([0.0, 0.0, 0.0], &[0.0, 0.0]);
        assert_eq!(poses[0][0], -2.3);
        assert_eq!(poses[2][0], 2.3);
    }
}

#[test]
fn bad_hydro_and_gap_values_are_refused_with_one_line() {
    let base = Model::uniform(2, 0.2, 0.4).unwrap();
    for (hydro, gap, needle) in [
        (Hydro::Decoupled, -0.1, "invalid gap = -0.1"),
        (Hydro::Decoupled, f64::NAN, "invalid gap = NaN"),
        (Hydro::Decoupled, 11.0, "[0, 10]"),
        (Hydro::Coupled, 0.0, "needs gap in [0.005, 10] at b = 0.2"),
        (Hydro::Coupled, 0.004, "needs gap in [0.005, 10] at b = 0.2"),
    ] {
        let e = base.clone().with_hydro(hydro, gap).unwrap_err().to_string();
        assert!(e.contains(needle) && e.lines().count() == 1, "{e}");
    }
    let e = Model::uniform(2, 0.01, 0.4)
        .unwrap()
        .with_hydro(Hydro::Coupled, 0.1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("invalid b = 0.01") && e.contains("coupled"),
        "{e}"
    );
    // Thick links need a wider gap (the tip rule of the mesh), with the limit in the message.
    let thick = Model::uniform(2, 2.0, 0.4).unwrap();
    let e = thick
        .clone()
        .with_hydro(Hydro::Coupled, 0.01)
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs gap in [0.0194, 10] at b = 2"), "{e}");
    assert!(thick.with_hydro(Hydro::Coupled, 0.0194).is_ok());
    assert!(CoupledAddedMass::new(2, 2.0, 0.0193).is_err());
    assert!(CoupledAddedMass::new(2, 2.0, 0.0194).is_ok());
    assert!(Hydro::parse("Coupled").is_err());
    // Overlapping links cannot be solved for: an error, not a NaN.
    let s = CoupledAddedMass::new(2, 0.5, 0.1).unwrap();
    assert!(
        s.added_mass_at(&[3.0])
            .unwrap_err()
            .to_string()
            .contains("overlapping")
    );
}

#[test]
fn interpolated_added_mass_matches_direct_solves_and_conserves_energy() {
    use linkfish::simulate::{SimulationConfig, simulate};
    let model = Model::uniform(2, 0.2, 0.3)
        .unwrap()
        .with_hydro(Hydro::Coupled, 0.1)
        .unwrap();
    let direct = Dynamics::new(&model, 0).unwrap();
    let interp = Dynamics::new(&model, 0)
        .unwrap()
        .with_interpolated_added_mass()
        .unwrap();
    let err = interp.added_mass_interpolant().unwrap().measured_error();
    assert!(err < 1e-12, "measured interpolation error {err:e}");
    // The right-hand sides (which use the derivatives of M_f) agree inside the box.
    let x = [0.05, 0.9, -0.1, 0.3, 0.42];
    let (mut fd, mut fi) = ([0.0; 5], [0.0; 5]);
    direct.rhs(&x, &mut fd).unwrap();
    interp.rhs(&x, &mut fi).unwrap();
    for i in 0..5 {
        assert!((fd[i] - fi[i]).abs() < 1e-10, "{fd:?} vs {fi:?}");
    }
    // A coupled run (inside the coupled stable window) conserves energy.
    let config = SimulationConfig::new(model, vec![0.001], 1.0, 20.0, 201, 1e-12).unwrap();
    let run = simulate(&config);
    assert!(run.error.is_none(), "{:?}", run.error);
    assert!(run.energy_drift < 1e-11, "{}", run.energy_drift);
    let ke = &run.kinetic_energy;
    let spread =
        ke.iter().cloned().fold(f64::MIN, f64::max) - ke.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread < 1e-3 * ke[0], "{spread}");
}

#[test]
fn coupled_windows_move_from_the_decoupled_ones() {
    // N = 2, b = 0.2, gap 0.1: the decoupled window [0.2495, 0.48] becomes about [0.212, 0.379]
    // (docs/hydrodynamics.md); k = 0.4 (stable in the paper's model) is a divergence.
    use linkfish::boundary::stable_intervals_in;
    use linkfish::params::Fluid;
    let coupled = Fluid {
        hydro: Hydro::Coupled,
        gap: 0.1,
    };
    let dec = Fluid {
        hydro: Hydro::Decoupled,
        gap: 0.1,
    };
    let c = stable_intervals_in(2, 0.2, 3.0, coupled).unwrap();
    let d = stable_intervals_in(2, 0.2, 3.0, dec).unwrap();
    assert_eq!((c.len(), d.len()), (1, 1), "{c:?} {d:?}");
    assert!(
        (d[0][0] - 0.2495).abs() < 1e-3 && (d[0][1] - 0.48).abs() < 1e-6,
        "{d:?}"
    );
    assert!(
        (c[0][0] - 0.2124).abs() < 1e-3 && (c[0][1] - 0.3794).abs() < 1e-3,
        "{c:?}"
    );
    let m = Model::uniform(2, 0.2, 0.4)
        .unwrap()
        .with_fluid(coupled)
        .unwrap();
    assert!(
        !linkfish::stability::spectrum(&m)
            .unwrap()
            .verdict
            .is_stable()
    );
}

#[test]
fn reflection_split_solve_equals_the_whole_solve() {
    // The straight chain's system split by the reflection y -> -y (two LUs of half size)
    // against the whole system's LU: the added mass and its exact first and second
    // derivatives (the hyper-dual Taylor expansion the linearisation uses).
    use num_dual::HyperDual64;
    for (n, b, gap) in [
        (1, 0.3, 0.0),
        (2, 0.2, 0.1),
        (3, 0.1, 0.05),
        (3, 0.5, 0.3),
        (4, 1.0, 0.1),
    ] {
        let split = CoupledAddedMass::new(n, b, gap).unwrap();
        let whole = CoupledAddedMass::new(n, b, gap)
            .unwrap()
            .without_reflection();
        let chain = Chain::new(n, 0).unwrap().with_gap(gap);
        let (ms, mw) = (
            split.added_mass_at(&vec![0.0; n - 1]).unwrap(),
            whole.added_mass_at(&vec![0.0; n - 1]).unwrap(),
        );
        let scale = mw.amax();
        assert!(
            (&ms - &mw).amax() < 1e-13 * scale,
            "N = {n}, b = {b}: {ms}\n{mw}"
        );
        for i in 0..n.saturating_sub(1) {
            for l in i..n - 1 {
                let th: Vec<HyperDual64> = (0..n - 1)
                    .map(|q| HyperDual64::new(0.0, f64::from(q == i), f64::from(q == l), 0.0))
                    .collect();
                let hs = split.added_mass(&chain, &chain.headings(&th)).unwrap();
                let hw = whole.added_mass(&chain, &chain.headings(&th)).unwrap();
                for (s, w) in hs.iter().zip(&hw) {
                    for (a, c) in [(s.eps1, w.eps1), (s.eps2, w.eps2), (s.eps1eps2, w.eps1eps2)] {
                        assert!(
                            (a - c).abs() < 1e-12 * scale,
                            "N = {n}, b = {b}, joints {i} {l}: {a} vs {c}"
                        );
                    }
                }
            }
        }
        assert_eq!(split.reflected_factorizations(), 1);
        assert_eq!(whole.reflected_factorizations(), 0);
        // A bent chain is not symmetric: both take the whole system.
        if n > 1 {
            let theta: Vec<f64> = (0..n - 1).map(|j| 0.1 * (j as f64 + 1.0)).collect();
            let (bs, bw) = (
                split.added_mass_at(&theta).unwrap(),
                whole.added_mass_at(&theta).unwrap(),
            );
            assert_eq!(bs, bw);
            assert_eq!(split.reflected_factorizations(), 1);
        }
    }
}

#[test]
fn automatic_resolution_meets_the_target_down_to_the_smallest_gap() {
    // Straight chains (what the linearisation, maps and windows use) at small gaps, down to
    // hydro::min_gap(b): the automatic mesh against 1.5 times its points.
    use linkfish::hydro::min_gap;
    for (n, b, gap) in [
        (2, 0.1, 0.005),
        (2, 0.2, min_gap(0.2)),
        (3, 0.5, 0.0125),
        (2, 0.5, min_gap(0.5)),
        (2, 1.0, 0.025),
        (2, 1.0, min_gap(1.0)),
        (2, 2.0, 0.05),
        (2, 2.0, min_gap(2.0)),
        (2, 1.5, 0.1),
        (2, 2.0, 0.1),
        (3, 2.0, 0.3),
    ] {
        let solver = CoupledAddedMass::new(n, b, gap).unwrap();
        let res = solver.resolution();
        let fine_points = (res.points * 3 / 2).div_ceil(2) * 2;
        let fine = CoupledAddedMass::with_resolution(
            n,
            b,
            gap,
            Resolution::new(fine_points, res.beta).unwrap(),
        )
        .unwrap()
        .added_mass_at(&vec![0.0; n - 1])
        .unwrap();
        let auto = solver.added_mass_at(&vec![0.0; n - 1]).unwrap();
        let err = (&auto - &fine).amax() / fine.amax();
        assert!(
            err < TARGET,
            "N = {n}, b = {b}, gap = {gap}: P = {}: error {err:e}",
            res.points
        );
    }
    // Below min_gap(b) the automatic mesh would need more points than it may use: refused.
    for b in [0.2, 1.0, 2.0] {
        let g = min_gap(b);
        assert!(Resolution::required_points(b, g) <= linkfish::hydro::MAX_POINTS);
        if g > linkfish::params::limits::GAP_MIN_COUPLED {
            assert!(Resolution::required_points(b, 0.98 * g) > linkfish::hydro::MAX_POINTS);
        }
        assert!(CoupledAddedMass::new(2, b, 0.98 * g).is_err());
    }
}
