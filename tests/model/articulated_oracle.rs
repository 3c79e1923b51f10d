//! The O(N) articulated-body right-hand side (`Articulated::rhs`) against the dense
//! locked-mass-matrix oracle (`Dynamics::rhs`) on random states: N = 1..=64, any reference
//! link, per-joint k, b over its whole accepted range, gaps between the tips from 0 to 4, bent
//! and nearly straight chains.
//!
//! What can be compared, and why. Both solve the same linear system `M(theta) u_dot = F`.
//! The dense oracle factorises `M`, whose condition number reaches ~1e8 for long, nearly
//! straight chains (joint angles are poorly scaled coordinates of a long chain), so its own
//! result carries rounding noise of up to ~cond(M) eps ~ 1e-10: perturbing the state by one
//! ulp moves the dense result by that much and the articulated one by ~1e-15 (measured; see
//! `articulated_result_is_insensitive_to_rounding_of_the_state`). The tests therefore check:
//!
//! 1. the backward error: the articulated solution satisfies the oracle's equations
//!    `M u_dot = F` to rounding (as well as the oracle's own Cholesky solution does);
//! 2. the forward agreement: `|f - g| <= AGREEMENT |g| + cond(M) eps |g|`, i.e. 1e-12 relative
//!    wherever the dense oracle is itself accurate to that, and the textbook forward-error
//!    bound of the oracle's backward-stable Cholesky solve beyond;
//! 3. the articulated result is well conditioned (a few ulps in, a few ulps out).

use linkfish::articulated::Articulated;
use linkfish::dynamics::Dynamics;
use linkfish::{Hydro, Model, Stiffness};
use nalgebra::DVector;
use proptest::prelude::*;

/// Required forward agreement, relative to the largest component of the right-hand side.
const AGREEMENT: f64 = 1e-12;
/// Required backward error of the articulated solution in the dense equations,
/// `|M f - F|_inf / (|M|_max |f|_inf + |F|_inf)`. The oracle's own Cholesky solution
/// measures up to ~5e-16, the articulated one up to ~1.1e-15.
const BACKWARD: f64 = 1e-14;
/// Largest relative change of the articulated result when every state component is perturbed
/// by up to 4e-16 relative (measured: below 8e-15 at N = 64).
const SENSITIVITY: f64 = 1e-13;

fn model(links: usize, b: f64, ks: &[f64]) -> Model {
    Model::new(
        links,
        b,
        (links > 1).then(|| Stiffness::PerJoint(ks[..links - 1].to_vec())),
    )
    .unwrap()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `max_i |f_i - g_i| / max_i |g_i|`.
fn relative_difference(f: &[f64], g: &[f64]) -> f64 {
    let diff = f
        .iter()
        .zip(g)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    diff / max_abs(g).max(f64::MIN_POSITIVE)
}

fn b_strategy() -> impl Strategy<Value = f64> {
    // log-uniform over the accepted range [0.001, 100].
    (-3.0f64..2.0).prop_map(|e| 10f64.powf(e))
}

fn state(links: usize, xi: &[f64], rates: &[f64], angles: &[f64], bend: f64) -> Vec<f64> {
    let j = links - 1;
    let mut x = xi.to_vec();
    x.extend_from_slice(&rates[..j]);
    x.extend(angles[..j].iter().map(|a| a * bend));
    x
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn articulated_rhs_solves_the_dense_equations(
        links in 1usize..=64,
        b in b_strategy(),
        ks in prop::collection::vec(0.0f64..500.0, 63),
        r in 0usize..64,
        xi in prop::collection::vec(-2.0f64..2.0, 3),
        rates in prop::collection::vec(-2.0f64..2.0, 63),
        angles in prop::collection::vec(-1.0f64..1.0, 63),
        bend in prop::sample::select(vec![0.02, 0.3, 1.2]),
        gap in prop::sample::select(vec![0.0, 0.0, 0.05, 0.7, 4.0]),
    ) {
        let r = r % links;
        // Any gap between the tips (hinges a + gap / 2 from the centres), decoupled added mass.
        let m = model(links, b, &ks).with_hydro(Hydro::Decoupled, gap).unwrap();
        let dense = Dynamics::new(&m, r).unwrap();
        let fast = Articulated::new(&m, r).unwrap();
        let x = state(links, &xi, &rates, &angles, bend);
        let (mut f, mut g) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        let mut ws = fast.workspace();
        fast.rhs(&x, &mut f, &mut ws).unwrap();
        dense.rhs(&x, &mut g).unwrap();
        let nv = links + 2;
        // theta_dot is copied by both.
        prop_assert_eq!(&f[nv..], &g[nv..]);

        // 1. Backward error in the oracle's own equations.
        let (mm, ff) = dense.acceleration_system(&x);
        let fv = DVector::from_column_slice(&f[..nv]);
        let backward = (&mm * &fv - &ff).amax() / (mm.amax() * fv.amax() + ff.amax());
        prop_assert!(backward < BACKWARD, "N = {}, r = {}, b = {}: backward error {:e}", links, r, b, backward);

        // 2. Forward agreement, to 1e-12 where the oracle resolves it.
        let ev = mm.symmetric_eigenvalues();
        let cond = ev.max() / ev.min();
        let rel = relative_difference(&f, &g);
        prop_assert!(rel < AGREEMENT + cond * f64::EPSILON,
            "N = {}, r = {}, b = {}: relative difference {:e}, cond(M) {:e}", links, r, b, rel, cond);
        if cond * f64::EPSILON < 1e-13 {
            prop_assert!(rel < AGREEMENT, "N = {}: {:e} with cond(M) = {:e}", links, rel, cond);
        }

        // The energy and momentum the simulation records, against the dense ones.
        let (t, td) = (fast.kinetic_energy(&x, &mut ws), dense.kinetic_energy(&x));
        prop_assert!((t - td).abs() <= AGREEMENT * td.abs());
        let (p, pd) = (fast.linear_momentum(&x, &mut ws), dense.linear_momentum(&x));
        prop_assert!((p[0] - pd[0]).abs().max((p[1] - pd[1]).abs()) <= AGREEMENT * (2.0 * td * ff.len() as f64).sqrt().max(pd[0].hypot(pd[1])));
        prop_assert!((fast.potential_energy(&x) - dense.potential_energy(&x)).abs() <= 1e-15 * dense.potential_energy(&x));
    }

    #[test]
    fn articulated_result_is_insensitive_to_rounding_of_the_state(
        links in 2usize..=64,
        b in b_strategy(),
        ks in prop::collection::vec(0.0f64..500.0, 63),
        xi in prop::collection::vec(-2.0f64..2.0, 3),
        rates in prop::collection::vec(-2.0f64..2.0, 63),
        angles in prop::collection::vec(-1.0f64..1.0, 63),
        noise in prop::collection::vec(-4e-16f64..4e-16, 129),
        bend in prop::sample::select(vec![0.02, 1.2]),
    ) {
        let m = model(links, b, &ks);
        let fast = Articulated::with_default_reference(&m);
        let x = state(links, &xi, &rates, &angles, bend);
        let xp: Vec<f64> = x.iter().zip(&noise).map(|(v, e)| v * (1.0 + e)).collect();
        let (mut f, mut fp) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        let mut ws = fast.workspace();
        fast.rhs(&x, &mut f, &mut ws).unwrap();
        fast.rhs(&xp, &mut fp, &mut ws).unwrap();
        let rel = relative_difference(&fp, &f);
        prop_assert!(rel < SENSITIVITY, "N = {}, b = {}: {:e}", links, b, rel);
    }
}

#[test]
fn equilibrium_is_a_fixed_point_and_bad_states_are_errors() {
    for links in [1, 2, 3, 17, 64] {
        let m = Model::uniform(links, 0.2, 3.0).unwrap();
        let fast = Articulated::with_default_reference(&m);
        let mut x = vec![0.0; 2 * links + 1];
        assert_eq!(fast.chain().state_dim(), x.len());
        x[1] = 1.3;
        let mut f = vec![1.0; x.len()];
        fast.rhs(&x, &mut f, &mut fast.workspace()).unwrap();
        assert!(f.iter().all(|v| v.abs() < 1e-15), "{links}: {f:?}");
        x[0] = f64::NAN;
        assert!(fast.rhs(&x, &mut f, &mut fast.workspace()).is_err());
    }
}
