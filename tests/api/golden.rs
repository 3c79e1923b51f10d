//! Golden cases shared with the wasm tests (`tests/wasm_node.rs` reads the same file), so that
//! native and wasm builds are checked against the same numbers. The file is produced by this
//! crate itself, only by `cargo run --example bless` (`npm run bless`, after a deliberate change
//! of the numbers); no test writes it. It guards against regressions and against native/wasm
//! divergence, while the physics is checked independently by the other tests.

#[path = "../golden/cases.rs"]
mod cases;

use cases::{PATH, compute};
use serde_json::Value;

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
