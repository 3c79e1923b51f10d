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
/// generation of images in the other circle until they are below 1e-22 gives the potential
/// exactly (near contact the strengths fall by about `1 - 2 sqrt(gap)` per generation, so a gap
/// of 1e-6 takes some 25000 generations). The contour integrals `oint phi (n_x + i n_y) ds` of
/// `-rho oint phi g ds` are then exact in closed form: `pi mu` for a dipole inside the circle
/// (only the `1/(z - c)` term of its Laurent series survives), and for one outside it
/// `pi grad phi(c) = -pi conj(mu / (c - p)^2)` (the mean value of the harmonic gradient over
/// the disc). Rotations of a circle move no fluid.
fn two_circles_by_images(d: f64) -> DMatrix<f64> {
    let c = [C(0.0, 0.0), C(d, 0.0)];
    let mut m = DMatrix::zeros(6, 6);
    for k in 0..2 {
        for (l, v) in [(1, C(1.0, 0.0)), (2, C(0.0, 1.0))] {
            // Sums over every image of the two contour integrals on each circle.
            let mut integral = [C(0.0, 0.0); 2];
            let (mut mu, mut z, mut inside) = (C(-v.0, -v.1), c[k], k);
            loop {
                for (i, acc) in integral.iter_mut().enumerate() {
                    let term = if i == inside {
                        mu
                    } else {
                        let r = c[i].sub(z);
                        let g = mu.div(r.mul(r)).conj();
                        C(-g.0, -g.1)
                    };
                    *acc = acc.add(C(PI * term.0, PI * term.1));
                }
                if mu.abs() < 1e-22 {
                    break;
                }
                let other = 1 - inside;
                let p = z.sub(c[other]);
                let image = mu.conj().div(p.conj().mul(p.conj()));
                mu = C(-image.0, -image.1);
                z = c[other].add(C(1.0, 0.0).div(p.conj()));
                inside = other;
            }
            for (i, s) in integral.iter().enumerate() {
                // rho = 1 / pi in units of rho pi a^2.
                m[(3 * i + 1, 3 * k + l)] = -s.0 / PI;
                m[(3 * i + 2, 3 * k + l)] = -s.1 / PI;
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
        let fds = crate::central_difference_jacobian(&dynamics, 1e-5);
        for (row, fd_row) in fds.iter().enumerate() {
            for (col, &fd) in fd_row.iter().enumerate() {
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
fn every_added_mass_model_parses_from_its_spelling_and_a_refusal_names_them_all() {
    for h in Hydro::ALL {
        assert_eq!(Hydro::parse(h.as_str()).unwrap(), h);
    }
    let e = Hydro::parse("exact").unwrap_err().to_string();
    assert!(e.contains("invalid hydro = 'exact'"), "{e}");
    assert!(e.contains("must be decoupled or coupled"), "{e}");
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
    let e = Model::uniform(2, 1.0, 0.4)
        .unwrap()
        .with_hydro(Hydro::Coupled, 0.006)
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs gap in [0.00645, 10] at b = 1:"), "{e}");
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
fn taylor_expansion_by_the_reversal_equals_direct_hyper_dual_solves() {
    // The straight chain's second derivatives that the Taylor expansion takes from the chain's
    // reversal (d^2 M / dtheta_i dtheta_l = R[d^2 M / dtheta_{N-2-i} dtheta_{N-2-l}]) against a
    // direct hyper-dual solve at those joints; and the symmetry itself at a bent state.
    use num_dual::HyperDual64;
    for (n, b, gap) in [(3, 0.2, 0.1), (4, 0.5, 0.3)] {
        let solver = CoupledAddedMass::new(n, b, gap).unwrap();
        let chain = Chain::new(n, 0).unwrap().with_gap(gap);
        let scale = solver.added_mass_at(&vec![0.0; n - 1]).unwrap().amax();
        for i in 0..n - 1 {
            for l in i..n - 1 {
                let th: Vec<HyperDual64> = (0..n - 1)
                    .map(|q| HyperDual64::new(0.0, f64::from(q == i), f64::from(q == l), 0.0))
                    .collect();
                let h = chain.headings(&th);
                let taylor = solver.added_mass(&chain, &h).unwrap();
                let centres = chain.relative_positions_from(&h);
                let q: Vec<[HyperDual64; 4]> = (0..n)
                    .map(|k| [centres[k][0], centres[k][1], h.cos[k], h.sin[k]])
                    .collect();
                let direct = solver.added_mass_at_placements(&q).unwrap();
                for (e, (t, d)) in taylor.iter().zip(&direct).enumerate() {
                    for (a, c) in [(t.eps1, d.eps1), (t.eps2, d.eps2), (t.eps1eps2, d.eps1eps2)] {
                        assert!(
                            (a - c).abs() < 1e-12 * scale,
                            "N = {n}, joints {i} {l}, entry {e}: {a} vs {c}"
                        );
                    }
                }
            }
        }
        // M_f(theta) = R[M_f(-theta reversed)], R flipping the bodies and (v_x, v_y).
        let theta: Vec<f64> = (0..n - 1).map(|j| 0.2 - 0.15 * j as f64).collect();
        let back: Vec<f64> = theta.iter().rev().map(|t| -t).collect();
        let (m, r) = (
            solver.added_mass_at(&theta).unwrap(),
            solver.added_mass_at(&back).unwrap(),
        );
        let sign = [1.0, -1.0, -1.0];
        let flip = |x: usize| 3 * (n - 1 - x / 3) + x % 3;
        for x in 0..3 * n {
            for y in 0..3 * n {
                let want = sign[x % 3] * sign[y % 3] * r[(flip(x), flip(y))];
                assert!(
                    (m[(x, y)] - want).abs() < 1e-13 * scale,
                    "N = {n}, ({x}, {y}): {} vs {want}",
                    m[(x, y)]
                );
            }
        }
    }
}

#[test]
fn symmetry_split_solve_equals_the_whole_solve() {
    // The straight chain's system split by the reflection y -> -y and the reversal (four LUs
    // of a quarter size) against the whole system's LU: the added mass and its exact first and
    // second derivatives (the hyper-dual Taylor expansion the linearisation uses).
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
    // Centres on the axis but not equally spaced: the reflection alone splits the system.
    let place = [
        [0.0, 0.0, 1.0, 0.0],
        [2.1, 0.0, 1.0, 0.0],
        [4.35, 0.0, 1.0, 0.0],
    ];
    let split = CoupledAddedMass::new(3, 0.3, 0.1).unwrap();
    let whole = CoupledAddedMass::new(3, 0.3, 0.1)
        .unwrap()
        .without_reflection();
    let ms = split.added_mass_at_placements(&place).unwrap();
    let mw = whole.added_mass_at_placements(&place).unwrap();
    let scale = mw.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (s, w) in ms.iter().zip(&mw) {
        assert!((s - w).abs() < 1e-13 * scale, "unequal spacing: {s} vs {w}");
    }
    assert_eq!(split.reflected_factorizations(), 1);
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

/// Two unit circles as a two-link chain (tips `gap` apart when straight, the hinge midway),
/// by the images: the added mass in each body's frame and its first and second derivatives in
/// the hinge angle at the straight chain. Bent by `theta`, the centres are
/// `D = 2 (1 + gap/2) cos(theta/2)` apart along the direction `theta/2` of body 1's frame, and
/// each body's frame is turned by `-theta/2` (body 1) and `+theta/2` (body 2) from that line, so
/// `M(theta) = B M_line(D) B^T` with `B = diag(R(theta/2), R(-theta/2))` on each body's
/// `(v_x, v_y)`. At theta = 0, `D' = 0` and `D'' = -(1 + gap/2) / 2`:
/// `M' = B' M + M B'^T` and `M'' = B'' M + 2 B' M B'^T + M B''^T + M_line'(D) D''`, with
/// `M_line'(D)` by central differences in `D` (steps `gap/20`, `gap/40`, `gap/80`, Richardson's
/// extrapolation twice: error O(step^6), 1e-11 relative here).
fn circle_chain_by_images(gap: f64) -> [DMatrix<f64>; 3] {
    let arm = 1.0 + gap / 2.0;
    let m = two_circles_by_images(2.0 * arm);
    let central = |h: f64| {
        (two_circles_by_images(2.0 * arm + h) - two_circles_by_images(2.0 * arm - h)) / (2.0 * h)
    };
    let once = |h: f64| (central(h / 2.0) * 4.0 - central(h)) / 3.0;
    let h = gap / 20.0;
    let dm = (once(h / 2.0) * 16.0 - once(h)) / 15.0;
    let (mut b1, mut b2) = (DMatrix::<f64>::zeros(6, 6), DMatrix::<f64>::zeros(6, 6));
    for (body, sign) in [(0, 1.0), (1, -1.0)] {
        let o = 3 * body + 1;
        b1[(o, o + 1)] = -0.5 * sign;
        b1[(o + 1, o)] = 0.5 * sign;
        b2[(o, o)] = -0.25;
        b2[(o + 1, o + 1)] = -0.25;
    }
    let m1 = &b1 * &m + &m * b1.transpose();
    let m2 = &b2 * &m + &b1 * &m * b1.transpose() * 2.0 + &m * b2.transpose() - dm * (arm / 2.0);
    [m, m1, m2]
}

#[test]
fn near_contact_second_derivatives_match_images_and_lubrication() {
    use linkfish::hydro::min_gap;
    use num_dual::HyperDual64;
    // The squeeze combination S = M[vx1, vx1] - 2 M[vx1, vx2] + M[vx2, vx2] (the tips closing at
    // unit speed, each at 1/2).
    let squeeze = |m: &DMatrix<f64>| m[(1, 1)] - 2.0 * m[(1, 4)] + m[(4, 4)];

    // 1. The Nystrom solver's exact (hyper-dual) second derivatives in the hinge angle against
    //    the images', down to the smallest gap it accepts at b = 1 (measured: 3e-10 at gap
    //    0.05, 1.2e-8 at 0.0125, 2.2e-7 at 0.00645 with 768 points).
    for (gap, tol) in [(0.05, 1e-9), (0.0125, 5e-8), (min_gap(1.0), 5e-7)] {
        let [_, _, images] = circle_chain_by_images(gap);
        let solver = CoupledAddedMass::new(2, 1.0, gap).unwrap();
        let chain = Chain::new(2, 0).unwrap().with_gap(gap);
        let th = [HyperDual64::new(0.0, 1.0, 1.0, 0.0)];
        let m = solver.added_mass(&chain, &chain.headings(&th)).unwrap();
        let nystrom = DMatrix::from_iterator(6, 6, m.iter().map(|v| v.eps1eps2)).transpose();
        let err = (&nystrom - &images).amax() / images.amax();
        assert!(
            err < tol,
            "gap = {gap}: d2M/dtheta2 error {err:e}\n{nystrom}\n{images}"
        );
    }

    // 2. Lubrication: in the gap of height h(x) = d + x^2 the squeezed fluid carries the flux
    //    U x, whose energy (rho/2) U^2 int x^2 / h dx has the singular part -(1/2) U^2 sqrt(d)
    //    (rho pi = 1): S = S_0 - 4 sqrt(d) + O(d). Bending by theta closes the gap to
    //    d = gap - (1 + gap/2) theta^2 / 4, so d2S/dtheta2 = 1 / sqrt(gap) to leading order:
    //    the second derivatives diverge like gap^-1/2, with that coefficient (measured:
    //    1 - 1.42 sqrt(gap)).
    let mut last = 0.0;
    for gap in [1e-3, 1e-4, 1e-5, 1e-6] {
        let [_, _, dd] = circle_chain_by_images(gap);
        let scaled = squeeze(&dd) * gap.sqrt();
        assert!(
            (scaled - 1.0).abs() < 1.5 * gap.sqrt() && scaled > last,
            "gap = {gap}: S'' sqrt(gap) = {scaled}"
        );
        last = scaled;
    }
    let (s5, s6) = (
        squeeze(&circle_chain_by_images(1e-5)[0]),
        squeeze(&circle_chain_by_images(1e-6)[0]),
    );
    let slope = (s6 - s5) / (4.0 * (1e-5f64.sqrt() - 1e-6f64.sqrt()));
    assert!(
        (slope - 1.0).abs() < 0.01,
        "S(gap) slope against 4 sqrt(gap): {slope}"
    );

    // 3. What the linearisation about steady swimming uses of the second derivatives is their
    //    contraction with the steady motion, the rigid translation of the bent pair along body
    //    1's axis: E(theta) = v^T M v, v = (0, 1, 0, 0, cos theta, -sin theta). No squeeze, and
    //    E'' = v^T M'' v + 4 v^T M' v' + 2 v'^T M v' + 2 v^T M v'' converges as the gap closes,
    //    like sqrt(gap): successive differences fall by sqrt(10) per decade of the gap.
    let e: Vec<f64> = [1e-3, 1e-4, 1e-5, 1e-6]
        .iter()
        .map(|&gap| {
            let [m, m1, m2] = circle_chain_by_images(gap);
            let (v, v1, v2) = (
                |i: usize| f64::from(i == 1 || i == 4),
                |i: usize| -f64::from(i == 5),
                |i: usize| -f64::from(i == 4),
            );
            let form = |a: &DMatrix<f64>, x: &dyn Fn(usize) -> f64, y: &dyn Fn(usize) -> f64| {
                (0..6)
                    .flat_map(|i| (0..6).map(move |j| (i, j)))
                    .map(|(i, j)| x(i) * a[(i, j)] * y(j))
                    .sum::<f64>()
            };
            form(&m2, &v, &v)
                + 4.0 * form(&m1, &v, &v1)
                + 2.0 * form(&m, &v1, &v1)
                + 2.0 * form(&m, &v, &v2)
        })
        .collect();
    for w in e.windows(3) {
        let ratio = (w[1] - w[0]) / (w[2] - w[1]);
        assert!(
            (ratio - 10f64.sqrt()).abs() < 0.1,
            "E'' = {e:?}: ratio {ratio}"
        );
    }
}

#[test]
fn bent_chains_get_a_mesh_that_follows_the_closest_points() {
    // Bending closes the gap between neighbouring tips to about gap - (b^2 + gap/2) theta^2 / 4
    // and moves the closest points off the tips: the automatic solver then clusters each
    // link's points at its closest points to its neighbours, with the points that separation
    // needs. Checked against a following mesh of 1.5 times the points (which agrees with 2 times
    // to 3e-15); the straight chain's mesh alone was off by up to 2e-5 in these cases (b = 1,
    // gap 0.05: 2.2e-5; b = 0.5, gap 0.0125: 8e-6; b = 2, gap 0.1, theta 0.2: 6e-6).
    for (n, b, gap, theta) in [
        (2, 0.5, 0.0125, vec![0.3]),
        (2, 0.5, 0.025, vec![-0.3]),
        (2, 1.0, 0.05, vec![0.3]),
        (2, 2.0, 0.1, vec![0.2]),
        (3, 0.5, 0.025, vec![0.3, -0.2]),
    ] {
        let solver = CoupledAddedMass::new(n, b, gap).unwrap();
        let chain = Chain::new(n, 0).unwrap().with_gap(gap);
        let res = solver.resolution_at(&placements(&chain, &theta)).unwrap();
        assert!(res.points > solver.resolution().points, "{res:?}");
        let fine = CoupledAddedMass::with_resolution(
            n,
            b,
            gap,
            Resolution::new(res.points * 3 / 2, res.beta).unwrap(),
        )
        .unwrap()
        .following_configuration()
        .added_mass_at(&theta)
        .unwrap();
        let m = solver.added_mass_at(&theta).unwrap();
        let err = (&m - &fine).amax() / fine.amax();
        assert!(err < TARGET, "N = {n}, b = {b}, gap = {gap}: error {err:e}");
        // The straight chain's mesh, for comparison: not accurate there.
        let straight = CoupledAddedMass::with_resolution(n, b, gap, solver.resolution())
            .unwrap()
            .added_mass_at(&theta)
            .unwrap();
        assert!((&straight - &fine).amax() / fine.amax() > 1e3 * err.max(1e-15));
    }
    // Closer than min_gap(b) the target cannot be met: refused with one line naming the limit.
    for (b, gap, theta, limit) in [(0.5, 0.00625, 0.3, "0.005"), (1.0, 0.025, 0.3, "0.00645")] {
        let e = CoupledAddedMass::new(2, b, gap)
            .unwrap()
            .added_mass_at(&[theta])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("links 1 and 2")
                && e.contains(&format!("resolves links down to {limit} apart"))
                && e.lines().count() == 1,
            "{e}"
        );
    }
}

#[test]
fn three_link_window_converges_like_the_square_root_of_the_gap() {
    // Once the gap is small against the tips' radius of curvature b^2 (here gap / b^2 <= 0.1),
    // the three-link upper edge follows k0 + A sqrt(gap) + B gap, the lubrication form of
    // docs/hydrodynamics.md (Section 7): to 1e-5 over gaps 0.025 ... 0.005, where a first-order
    // law (k0 + B gap + C gap^2) misses by 3e-4 and a logarithmic one (k0 + A ln gap + B gap)
    // by 1.4e-4. Its limit at touching tips is k0 = 0.974.
    use linkfish::boundary::stable_intervals_in;
    use linkfish::params::Fluid;
    let gaps = [0.025, 0.0125, 0.00625, 0.005];
    let upper: Vec<f64> = gaps
        .iter()
        .map(|&gap| {
            let w = stable_intervals_in(
                3,
                0.5,
                4.0,
                Fluid {
                    hydro: Hydro::Coupled,
                    gap,
                },
            )
            .unwrap();
            assert_eq!(w.len(), 1, "gap = {gap}: {w:?}");
            w[0][1]
        })
        .collect();
    let residual = |basis: &dyn Fn(f64) -> [f64; 3]| {
        let a = DMatrix::from_fn(4, 3, |i, j| basis(gaps[i])[j]);
        let y = nalgebra::DVector::from_column_slice(&upper);
        let c = (a.transpose() * &a)
            .lu()
            .solve(&(a.transpose() * &y))
            .unwrap();
        ((&a * &c - y).amax(), c[0])
    };
    let (root, k0) = residual(&|g| [1.0, g.sqrt(), g]);
    let (first, _) = residual(&|g| [1.0, g, g * g]);
    let (log, _) = residual(&|g| [1.0, g.ln(), g]);
    assert!(
        root < 3e-5 && first > 1e-4 && log > 1e-4,
        "{upper:?}: residuals sqrt {root:e}, first order {first:e}, log {log:e}"
    );
    assert!((k0 - 0.974).abs() < 1e-3, "k0 = {k0}");
}

/// Chains whose dense boundary-integral system or expansion would take minutes or gigabytes are
/// refused when the solver is built, before any assembly (they used to run for minutes and then
/// run out of memory), with a message that says why; the
/// sizes the page and the tests use are accepted.
#[test]
fn long_coupled_chains_are_refused_up_front() {
    // N = 64 at b = 0.2: 64 x 128 = 8192 unknowns (the dense system alone ~0.5 GB, its
    // expansion ~2.5 GB and hours); N = 16 at b = 0.05: 16 x 480 = 7680.
    for (links, b) in [(64, 0.2), (16, 0.05)] {
        let e = CoupledAddedMass::new(links, b, 0.1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("boundary unknowns, at most 4096"), "{e}");
    }
    // N = 24 at b = 0.2: 3072 unknowns, but ~2.4 minutes of expansion (N^3 n^2 solves).
    let e = CoupledAddedMass::new(24, 0.2, 0.1).unwrap_err().to_string();
    assert!(e.contains("too costly for the coupled added mass"), "{e}");
    // The model's own entry point reports the same.
    let e = Model::uniform(64, 0.2, 300.0)
        .unwrap()
        .with_hydro(Hydro::Coupled, 0.1)
        .and_then(|m| Dynamics::new(&m, 0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 4096"), "{e}");
    for (links, b) in [(2, 0.05), (3, 0.05), (8, 0.2), (16, 0.2)] {
        assert!(CoupledAddedMass::new(links, b, 0.1).is_ok(), "{links} {b}");
    }
}
