//! Nonlinear runs: overlap reporting, long runs, failure reporting.

use linkfish::Model;
use linkfish::contact::any_nonadjacent_overlap;
use linkfish::simulate::{DEFAULT_RTOL, SimulationConfig, simulate};

fn run(k: f64, theta0: Vec<f64>, t_end: f64, samples: usize) -> linkfish::simulate::Trajectory {
    let cfg = SimulationConfig::new(
        Model::uniform(3, 0.2, k).unwrap(),
        theta0,
        1.0,
        t_end,
        samples,
        DEFAULT_RTOL,
    )
    .unwrap();
    simulate(&cfg)
}

#[test]
fn first_overlap_time_is_where_links_start_to_overlap() {
    // A slack (k = 0) chain folded to 2 rad at both joints closes up on itself.
    let tr = run(0.0, vec![2.0, 2.0], 10.0, 101);
    assert!(tr.error.is_none());
    let t_hit = tr.self_intersection_time.expect("links 1 and 3 meet");
    assert!(t_hit > 0.5 && t_hit < 10.0, "{t_hit}");
    // The run goes on after the overlap.
    assert_eq!(tr.t.len(), 101);
    let pose_at = |t: f64| run(0.0, vec![2.0, 2.0], t, 2).poses.pop().unwrap();
    assert!(!any_nonadjacent_overlap(0.2, &pose_at(t_hit - 1e-6)));
    assert!(any_nonadjacent_overlap(0.2, &pose_at(t_hit + 1e-6)));
    // An overlapping initial shape is reported at t = 0.
    assert_eq!(
        run(0.0, vec![2.9, 2.9], 1.0, 2).self_intersection_time,
        Some(0.0)
    );
    // The paper's stable run never overlaps.
    assert_eq!(
        run(0.8, vec![0.01, -0.02], 100.0, 11).self_intersection_time,
        None
    );
}

#[test]
fn long_stable_run_keeps_its_energy_and_only_its_samples() {
    let tr = run(0.8, vec![0.01, -0.02], 10_000.0, 101);
    assert!(tr.error.is_none());
    assert_eq!(tr.t.len(), 101);
    assert_eq!(*tr.t.last().unwrap(), 10_000.0);
    assert!(tr.steps > 10_000, "{} steps", tr.steps);
    assert!(tr.energy_drift < 1e-9, "drift {}", tr.energy_drift);
    eprintln!(
        "t = 10000: {} steps, energy drift {:e}, |P| drift {:e}",
        tr.steps, tr.energy_drift, tr.momentum_drift
    );
}

#[test]
fn a_run_that_fails_keeps_its_samples_and_says_when() {
    let cfg = SimulationConfig::new(
        Model::uniform(3, 0.2, 0.4).unwrap(),
        vec![0.5, -0.5],
        1.0,
        50.0,
        501,
        DEFAULT_RTOL,
    )
    .unwrap()
    .with_max_steps(200);
    let tr = simulate(&cfg);
    let msg = tr
        .error
        .as_ref()
        .expect("the step cap is reached")
        .to_string();
    assert!(msg.starts_with("integration stopped at t = "), "{msg}");
    assert!(msg.contains("more than 200 steps"), "{msg}");
    let t_stop: f64 = msg["integration stopped at t = ".len()..]
        .split(':')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(t_stop > 0.0 && t_stop < 50.0, "{msg}");
    // The samples before the failure are all there, and none after it.
    assert!(tr.t.len() > 1 && tr.t.len() < 501);
    assert!(*tr.t.last().unwrap() <= t_stop);
    assert!(tr.t.len() == tr.kinetic_energy.len() && tr.t.len() == tr.poses.len());
    assert!(tr.kinetic_energy.iter().all(|v| v.is_finite()));
}

#[test]
fn articulated_and_dense_runs_agree() {
    use linkfish::simulate::Equations;
    // A bent, unevenly stiff chain of 8 links: the default (articulated-body) run and the
    // dense-mass-matrix run follow the same trajectory to the integrator's tolerance, with the
    // tips touching and with a gap between them (hinges a + gap / 2 from the centres).
    let model = Model::new(
        8,
        0.3,
        Some(linkfish::Stiffness::PerJoint(vec![
            0.5, 2.0, 1.0, 0.0, 3.0, 1.5, 0.8,
        ])),
    )
    .unwrap();
    let theta0 = vec![0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6];
    let mut last_poses: Option<Vec<Vec<[f64; 3]>>> = None;
    for gap in [0.0, 0.3] {
        let model = model
            .clone()
            .with_hydro(linkfish::Hydro::Decoupled, gap)
            .unwrap();
        let cfg = SimulationConfig::new(model, theta0.clone(), 1.0, 5.0, 11, 1e-12).unwrap();
        assert_eq!(cfg.equations, Equations::Articulated);
        let fast = simulate(&cfg);
        let dense = simulate(&cfg.clone().with_equations(Equations::Dense));
        assert!(fast.error.is_none() && dense.error.is_none());
        assert_eq!(fast.t.len(), dense.t.len());
        for (a, b) in fast
            .poses
            .iter()
            .flatten()
            .zip(dense.poses.iter().flatten())
        {
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() < 1e-8, "{a:?} vs {b:?}");
            }
        }
        for (a, b) in fast.kinetic_energy.iter().zip(&dense.kinetic_energy) {
            assert!((a - b).abs() < 1e-10 * b.abs(), "{a} vs {b}");
        }
        assert!(fast.energy_drift < 1e-10 && dense.energy_drift < 1e-10);
        // The gap changes the motion.
        if let Some(prev) = &last_poses {
            assert!((prev[10][7][0] - fast.poses[10][7][0]).abs() > 1e-3);
        }
        last_poses = Some(fast.poses);
    }
}

fn paper_run(method: linkfish::simulate::Method, t_end: f64) -> linkfish::simulate::Trajectory {
    let cfg = SimulationConfig::new(
        Model::uniform(3, 0.2, 0.8).unwrap(),
        vec![0.01, -0.02],
        1.0,
        t_end,
        101,
        DEFAULT_RTOL,
    )
    .unwrap()
    .with_method(method)
    .unwrap();
    simulate(&cfg)
}

#[test]
fn gauss_legendre_follows_dop853_and_keeps_its_energy() {
    use linkfish::simulate::Method;
    let (g, d) = (
        paper_run(Method::Gauss, 100.0),
        paper_run(Method::Dop853, 100.0),
    );
    assert!(g.error.is_none() && d.error.is_none());
    assert_eq!(g.t, d.t);
    for (a, b) in g.poses.iter().flatten().zip(d.poses.iter().flatten()) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 1e-9, "{a:?} vs {b:?}");
        }
    }
    for (a, b) in g.theta.iter().flatten().zip(d.theta.iter().flatten()) {
        assert!((a - b).abs() < 1e-10, "{a} vs {b}");
    }
    // Measured 4.6e-16 (DOP853: 7.4e-14).
    assert!(g.energy_drift < 1e-14, "{}", g.energy_drift);
    assert!(g.momentum_drift < 1e-14, "{}", g.momentum_drift);
}

#[test]
fn gauss_legendre_energy_error_does_not_grow_with_time() {
    use linkfish::simulate::Method;
    // DOP853's energy error grows about linearly (1.1e-11 at t = 10,000, RELIABILITY.md);
    // the symmetric method's stays at rounding level: measured 3.1e-16 at t = 10,000.
    let g = paper_run(Method::Gauss, 2000.0);
    assert!(g.error.is_none());
    assert!(g.energy_drift < 1e-14, "{}", g.energy_drift);
    let d = paper_run(Method::Dop853, 2000.0);
    assert!(
        d.energy_drift > 10.0 * g.energy_drift,
        "{} vs {}",
        d.energy_drift,
        g.energy_drift
    );
}

#[test]
fn gauss_legendre_reports_the_same_first_overlap() {
    use linkfish::simulate::Method;
    let cfg = SimulationConfig::new(
        Model::uniform(3, 0.2, 0.0).unwrap(),
        vec![2.0, 2.0],
        1.0,
        10.0,
        101,
        DEFAULT_RTOL,
    )
    .unwrap();
    let d = simulate(&cfg);
    let g = simulate(&cfg.with_method(Method::Gauss).unwrap());
    let (td, tg) = (
        d.self_intersection_time.unwrap(),
        g.self_intersection_time.unwrap(),
    );
    assert!((td - tg).abs() < 1e-6, "{td} vs {tg}");
}

#[test]
fn method_names_and_costs() {
    use linkfish::simulate::Method;
    assert_eq!(Method::parse("gauss").unwrap(), Method::Gauss);
    assert_eq!(Method::parse("dop853").unwrap(), Method::default());
    let e = Method::parse("rk4").unwrap_err().to_string();
    assert!(e.contains("method") && e.contains("dop853, gauss"), "{e}");
    // A run DOP853 may do can be too costly for Gauss-Legendre.
    let cfg = SimulationConfig::new(
        Model::uniform(64, 0.2, 330.0).unwrap(),
        vec![0.001; 63],
        1.0,
        2000.0,
        11,
        DEFAULT_RTOL,
    )
    .unwrap();
    let e = cfg.with_method(Method::Gauss).unwrap_err().to_string();
    assert!(e.contains("too costly") && e.contains("gauss"), "{e}");
    // 128 links are accepted; the N = 64 run of the benchmarks is far within the budget.
    assert!(
        SimulationConfig::new(
            Model::uniform(128, 0.2, 1300.0).unwrap(),
            vec![0.001; 127],
            1.0,
            50.0,
            11,
            DEFAULT_RTOL
        )
        .is_ok()
    );
}
