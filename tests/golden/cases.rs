//! The golden cases shared by the native and wasm tests (`tests/api/golden.rs` compares this
//! build with `tests/golden/golden.json`, `tests/wasm_node.rs` the wasm build) and written into
//! that file only by `cargo run --example bless` (`npm run bless`). Included by path, so the
//! test and the example compute the same cases.

use linkfish::simulate::{SimulationConfig, simulate};
use linkfish::{Model, Stiffness, boundary, stability};
use serde_json::{Value, json};

/// The golden file.
pub const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/golden.json");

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

/// Every golden case computed by this build.
pub fn compute() -> Value {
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
