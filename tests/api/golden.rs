//! Golden cases shared with the wasm tests (`tests/wasm_node.rs` reads the same file), so that
//! native and wasm builds are checked against the same numbers. The file is produced by this
//! crate itself, only by the explicit, ignored `bless` test
//! (`cargo test --test api -- --ignored golden::bless`, after a deliberate change of the numbers);
//! the check never writes it. It guards against regressions and against native/wasm
//! divergence, while the physics is checked independently by the other tests.

use linkfish::simulate::{SimulationConfig, simulate};
use linkfish::{Model, Stiffness, boundary, stability};
use serde_json::{Value, json};

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/golden.json");

fn eigen_cases() -> Vec<(usize, f64, Vec<f64>)> {
    vec![
        (1, 0.2, vec![]),
        (2, 0.2, vec![0.2]),
        (2, 0.2, vec![0.4]),
        (2, 0.2, vec![0.6]),
        (3, 0.2, vec![0.8, 0.8]),
        (4, 0.35, vec![0.5, 1.5, 0.9]),
        (5, 1.3, vec![0.1, 0.2, 0.3, 0.4]),
    ]
}

fn compute() -> Value {
    let eig: Vec<Value> = eigen_cases()
        .into_iter()
        .map(|(n, b, k)| {
            let model = Model::new(n, b, (n > 1).then(|| Stiffness::PerJoint(k.clone()))).unwrap();
            let s = stability::spectrum(&model).unwrap();
            json!({"links": n, "b": b, "k": k,
                   "eigenvalues": s.eigenvalues.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
                   "growth_rate": s.growth_rate, "verdict": s.verdict.as_str()})
        })
        .collect();
    let iv: Vec<Value> = [(2, 0.2, 2.0), (3, 0.2, 3.0), (3, 0.5, 5.0)]
        .into_iter()
        .map(|(n, b, k_max)| {
            json!({"links": n, "b": b, "k_max": k_max,
                   "stable_intervals": boundary::stable_intervals(n, b, k_max).unwrap()})
        })
        .collect();
    let model = Model::uniform(3, 0.2, 0.8).unwrap();
    let cfg = SimulationConfig::new(model, vec![0.01, -0.02], 1.0, 20.0, 11, 1e-12).unwrap();
    let tr = simulate(&cfg);
    let sim = json!({"links": 3, "b": 0.2, "k": 0.8, "theta0": [0.01, -0.02], "t_end": 20.0,
                     "samples": 11, "rtol": 1e-12, "kinetic_energy": tr.kinetic_energy,
                     "theta": tr.theta});
    json!({"eigen": eig, "intervals": iv, "simulation": sim})
}

fn compare(path: &str, got: &Value, want: &Value, tol: f64) {
    match (got, want) {
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
            assert!(
                approx::relative_eq!(g, w, epsilon = tol, max_relative = tol),
                "{path}: {g} vs golden {w}"
            );
        }
        (Value::Array(g), Value::Array(w)) => {
            assert_eq!(g.len(), w.len(), "{path}: length");
            for (i, (gi, wi)) in g.iter().zip(w).enumerate() {
                compare(&format!("{path}[{i}]"), gi, wi, tol);
            }
        }
        (Value::Object(g), Value::Object(w)) => {
            for (k, wv) in w {
                compare(&format!("{path}.{k}"), &g[k], wv, tol);
            }
        }
        _ => assert_eq!(got, want, "{path}"),
    }
}

/// Rewrites the golden file from this build: run only on purpose, never by `cargo test`.
#[test]
#[ignore = "rewrites tests/golden/golden.json; run on purpose with -- --ignored golden::bless"]
fn bless() {
    std::fs::write(PATH, serde_json::to_string_pretty(&compute()).unwrap()).unwrap();
}

#[test]
fn native_matches_golden_file() {
    let got = compute();
    let want: Value = serde_json::from_str(&std::fs::read_to_string(PATH).unwrap()).unwrap();
    // Eigenvalues and interval ends to 1e-10 relative; the simulation samples to 1e-9 (an
    // integrator run at rtol 1e-12 over 20 time units).
    compare("eigen", &got["eigen"], &want["eigen"], 1e-10);
    compare("intervals", &got["intervals"], &want["intervals"], 1e-10);
    compare("simulation", &got["simulation"], &want["simulation"], 1e-9);
}
