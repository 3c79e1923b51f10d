//! Invariants of the model, checked on random inputs (proptest): exact derivatives against
//! finite differences, conservation of energy and |P|, the symmetries of the spectrum, the
//! independence of the spectrum from the reference link, and mirror symmetry of simulations.

use linkfish::dynamics::Dynamics;
use linkfish::linearize::Linearization;
use linkfish::simulate::{SimulationConfig, simulate};
use linkfish::{Model, Stiffness, stability};
use nalgebra::Complex;
use proptest::prelude::*;

fn model(links: usize, b: f64, ks: &[f64]) -> Model {
    Model::new(
        links,
        b,
        (links > 1).then(|| Stiffness::PerJoint(ks[..links - 1].to_vec())),
    )
    .unwrap()
}

fn max_partner_distance(ev: &[Complex<f64>], map: impl Fn(Complex<f64>) -> Complex<f64>) -> f64 {
    ev.iter()
        .map(|&z| {
            ev.iter()
                .map(|&w| (w - map(z)).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn jacobian_agrees_with_finite_differences(
        links in 1usize..7, b in 0.05f64..2.0, ks in prop::collection::vec(0.0f64..3.0, 6), r in 0usize..7,
    ) {
        let r = r % links;
        let d = Dynamics::new(&model(links, b, &ks), r).unwrap();
        let a = Linearization::at_equilibrium(&d).jacobian().unwrap();
        let fds = crate::central_difference_jacobian(&d, 1e-5);
        for (row, fd_row) in fds.iter().enumerate() {
            for (col, &fd) in fd_row.iter().enumerate() {
                prop_assert!((fd - a[(row, col)]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "A[{},{}] = {} vs {}", row, col, a[(row, col)], fd);
            }
        }
    }

    #[test]
    fn mass_matrix_rate_agrees_with_finite_differences(
        links in 2usize..7, b in 0.05f64..2.0, th in prop::collection::vec(-1.5f64..1.5, 6),
        rates in prop::collection::vec(-1.0f64..1.0, 6),
    ) {
        // d/dt M(theta(t)) along theta_dot, the term M_dot u of the equations of motion.
        let d = Dynamics::with_default_reference(&model(links, b, &[0.5; 6])).unwrap();
        let j = links - 1;
        let h = 1e-6;
        let at = |s: f64| -> Vec<f64> { (0..j).map(|i| th[i] + s * rates[i]).collect() };
        let fd = (d.mass_matrix(&at(h)) - d.mass_matrix(&at(-h))) / (2.0 * h);
        let duals: Vec<num_dual::Dual64> = (0..j).map(|i| num_dual::Dual64::new(th[i], rates[i])).collect();
        let exact = d.mass_matrix_generic(&duals);
        let n = d.velocity_dim();
        for r in 0..n {
            for c in 0..n {
                prop_assert!((exact[r * n + c].eps - fd[(r, c)]).abs() < 1e-7 * (1.0 + fd[(r, c)].abs()));
            }
        }
    }

    #[test]
    fn spectrum_is_symmetric_and_independent_of_the_reference_link(
        links in 1usize..9, b in 0.05f64..2.0, ks in prop::collection::vec(0.01f64..3.0, 8),
    ) {
        let m = model(links, b, &ks);
        let spectra: Vec<Vec<Complex<f64>>> = (0..links)
            .map(|r| {
                let d = Dynamics::new(&m, r).unwrap();
                let a = Linearization::at_equilibrium(&d).jacobian().unwrap();
                stability::eigenvalues(&a).unwrap()
            })
            .collect();
        let scale = 1.0 + spectra[0].iter().map(|z| z.norm()).fold(0.0, f64::max);
        // Symmetric under conjugation (exactly, a real matrix) and under lambda -> -lambda (up
        // to the sqrt(eps) sensitivity of near-defective eigenvalues).
        prop_assert!(max_partner_distance(&spectra[0], |z| z.conj()) < 1e-12 * scale);
        prop_assert!(max_partner_distance(&spectra[0], |z| -z) < 1e-6 * scale);
        for s in &spectra[1..] {
            let d = s.iter().map(|&z| spectra[0].iter().map(|&w| (w - z).norm()).fold(f64::INFINITY, f64::min)).fold(0.0, f64::max);
            prop_assert!(d < 1e-6 * scale, "reference links disagree by {}", d);
        }
        // The verdict does not depend on the reference link either.
        let verdicts: Vec<_> = (0..links).map(|r| {
            let d = Dynamics::new(&m, r).unwrap();
            stability::analyze(&Linearization::at_equilibrium(&d).jacobian().unwrap()).unwrap().verdict
        }).collect();
        prop_assert!(verdicts.iter().all(|v| *v == verdicts[0]), "{:?}", verdicts);
    }

    #[test]
    fn energy_and_momentum_are_conserved(
        links in 1usize..5, b in 0.1f64..1.5, k in 0.1f64..2.0, th in prop::collection::vec(-0.5f64..0.5, 4),
    ) {
        let m = Model::uniform(links, b, k).unwrap();
        let cfg = SimulationConfig::new(m, th[..links - 1].to_vec(), 1.0, 10.0, 21, 1e-12).unwrap();
        let tr = simulate(&cfg);
        prop_assert!(tr.error.is_none());
        prop_assert!(tr.energy_drift < 1e-10, "energy drift {}", tr.energy_drift);
        prop_assert!(tr.momentum_drift < 1e-10, "momentum drift {}", tr.momentum_drift);
        prop_assert!(tr.kinetic_energy.iter().all(|v| v.is_finite() && *v > 0.0));
    }

    #[test]
    fn mirrored_initial_shape_gives_the_mirrored_motion(
        links in 2usize..5, b in 0.1f64..1.5, k in 0.1f64..2.0, th in prop::collection::vec(-0.5f64..0.5, 4),
    ) {
        let run = |sign: f64| {
            let m = Model::uniform(links, b, k).unwrap();
            let t0: Vec<f64> = th[..links - 1].iter().map(|t| sign * t).collect();
            simulate(&SimulationConfig::new(m, t0, 1.0, 8.0, 17, 1e-12).unwrap())
        };
        let (p, q) = (run(1.0), run(-1.0));
        for (a, c) in p.theta.iter().zip(&q.theta) {
            for (x, y) in a.iter().zip(c) {
                prop_assert!((x + y).abs() < 1e-8, "theta {} vs {}", x, y);
            }
        }
        for (a, c) in p.poses.iter().zip(&q.poses) {
            for (x, y) in a.iter().zip(c) {
                // Mirror in the x axis: (x, y, heading) -> (x, -y, -heading).
                prop_assert!((x[0] - y[0]).abs() < 1e-8 && (x[1] + y[1]).abs() < 1e-8 && (x[2] + y[2]).abs() < 1e-8);
            }
        }
        for (a, c) in p.kinetic_energy.iter().zip(&q.kinetic_energy) {
            prop_assert!((a - c).abs() < 1e-10);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// `det A' = prod lambda` and the spectrum is symmetric under `lambda -> -lambda`, so a
    /// negative determinant (with no eigenvalue near 0 to make its sign doubtful) proves a real
    /// eigenvalue > 0: the verdict must then be unstable. This caught long chains being called
    /// stable when a too-wide clustering radius merged a divergent pair with its neighbours.
    #[test]
    fn negative_determinant_is_never_called_stable(
        links in 2usize..25, b in 0.01f64..1.2, k in 0.01f64..40.0,
    ) {
        let m = Model::uniform(links, b, k).unwrap();
        let a = stability::reduce(&linkfish::linearize::jacobian(&m).unwrap());
        let ev = stability::eigenvalues(&a).unwrap();
        let smallest = ev.iter().map(|z| z.norm()).fold(f64::INFINITY, f64::min);
        let det = a.determinant();
        if det < 0.0 && smallest > 1e-6 * a.norm() {
            let s = stability::analyze_reduced(&a).unwrap();
            prop_assert!(s.verdict != stability::Verdict::Stable, "N={} b={} k={}: det {} yet stable", links, b, k, det);
        }
    }
}

#[test]
fn long_chains_with_a_divergent_pair_among_slow_modes_are_unstable() {
    // Regression: with a clustering radius of 1e-4 |A'|_F these were judged stable.
    for (links, b, k) in [(16, 0.01, 6.3), (32, 0.2, 20.0)] {
        let s = stability::spectrum(&Model::uniform(links, b, k).unwrap()).unwrap();
        assert_eq!(
            s.verdict,
            stability::Verdict::Divergence,
            "N={links} b={b} k={k}"
        );
        assert!(s.growth_rate > 0.02, "N={links}: {}", s.growth_rate);
    }
}

#[test]
fn hyper_dual_second_derivatives_match_the_closed_form() {
    // u_e^T M_{,jl}(0) u_e = 2 (m2 - m1) sum_i s_ij s_il, from M_vxvx = sum_i m1 cos^2 phi_i +
    // m2 sin^2 phi_i: an independent check of the shape-shape block of D.
    for (links, r) in [(2, 0), (3, 1), (5, 2), (6, 5)] {
        let m = Model::uniform(links, 0.3, 0.0).unwrap();
        let d = Dynamics::new(&m, r).unwrap();
        let lin = Linearization::at_equilibrium(&d);
        let i = m.inertia();
        let nu = d.velocity_dim();
        for j in 0..links - 1 {
            for l in 0..links - 1 {
                let s: f64 = (0..links)
                    .map(|n| {
                        d.chain().heading_sensitivity(n, j) * d.chain().heading_sensitivity(n, l)
                    })
                    .sum();
                let closed = (i.m2 - i.m1) * s; // = 1/2 u^T M_{,jl} u
                let got = lin.d[(3 + j, nu + l)];
                assert!(
                    (got - closed).abs() < 1e-13,
                    "N={links} r={r} ({j},{l}): {got} vs {closed}"
                );
            }
        }
    }
}

#[test]
fn requests_take_their_documented_fields_and_reject_any_other() {
    use linkfish::request::*;
    use serde_json::json;
    let eig: EigenRequest = serde_json::from_value(
        json!({"links": 2, "b": 0.2, "k": 0.4, "hydro": "decoupled", "gap": 0}),
    )
    .unwrap();
    assert!(eig.model().is_ok());
    let full = json!({"links": 3, "b": 0.2, "k": [0.8, 0.8], "theta0": [0.01, -0.02], "tEnd": 1.0,
                      "samples": 3, "rtol": 1e-10, "speed": 1.0, "method": "gauss", "hydro": "decoupled", "gap": 0.0});
    let sim: SimulationRequest = serde_json::from_value(full.clone()).unwrap();
    assert!(sim.config().is_ok());
    // One value stands for every joint, for theta0 as for k.
    let uniform: SimulationRequest = serde_json::from_value(
        json!({"links": 16, "b": 0.2, "k": 20, "theta0": 0.001, "tEnd": 1.0}),
    )
    .unwrap();
    assert_eq!(uniform.config().unwrap().theta0, vec![0.001; 15]);
    assert!(
        serde_json::from_value::<IntervalsRequest>(json!({"links": 2, "b": 0.2, "kMax": 1.0}))
            .is_ok()
    );
    // A misspelt key is an error, whatever the request.
    let mut misspelt = full;
    misspelt["tend"] = json!(1.0);
    let e = serde_json::from_value::<SimulationRequest>(misspelt)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `tend`"), "{e}");
    assert!(
        serde_json::from_value::<EigenRequest>(json!({"links": 2, "b": 0.2, "kk": 1.0})).is_err()
    );
    assert!(serde_json::from_value::<LimitRequest>(json!({"b": 0.2, "nmax": 8})).is_err());
    assert!(
        serde_json::from_value::<MapRequest>(
            json!({"links": 2, "b": [0.1, 1, 2], "k": [0, 1, 2], "gaps": 0})
        )
        .is_err()
    );
}
