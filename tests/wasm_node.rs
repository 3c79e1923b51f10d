//! The wasm API in Node (`wasm-pack test --node -- --test wasm_node`): real wasm, real
//! JavaScript values. It is not configured for a browser, so Node runs it. Checks the golden cases of
//! `tests/golden/golden.json` (the same file the native tests check, so native and wasm agree)
//! and the error path of every entry point.
#![cfg(target_arch = "wasm32")]

use js_sys::{Float64Array, JSON, Reflect, Uint8Array, Uint32Array};
use linkfish::wasm;
use serde_json::Value;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

const GOLDEN: &str = include_str!("golden/golden.json");

fn golden() -> Value {
    serde_json::from_str(GOLDEN).expect("golden file parses")
}

fn js(text: &str) -> JsValue {
    JSON::parse(text).expect("test JSON parses")
}

fn get(obj: &JsValue, key: &str) -> JsValue {
    Reflect::get(obj, &JsValue::from_str(key)).expect("property exists")
}

fn f64s(v: &JsValue) -> Vec<f64> {
    v.clone()
        .dyn_into::<Float64Array>()
        .expect("a Float64Array")
        .to_vec()
}

fn message(e: wasm_bindgen::JsError) -> String {
    let v = JsValue::from(e);
    get(&v, "message")
        .as_string()
        .expect("an Error with a message")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// `got` and `want` of the same length, every element `close` to tolerance `tol`.
fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (x, y) in got.iter().zip(want) {
        assert!(close(*x, *y, tol), "{what}: {x} vs {y}");
    }
}

/// The numbers of a golden value (a number or nested arrays of them), row-major.
fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(numbers).collect(),
        n => vec![n.as_f64().expect("a number")],
    }
}

fn u8s(v: &JsValue) -> Vec<u8> {
    v.clone()
        .dyn_into::<Uint8Array>()
        .expect("a Uint8Array")
        .to_vec()
}

#[wasm_bindgen_test]
fn eigen_matches_golden_cases() {
    let g = golden();
    let cases = g["eigen"].as_array().unwrap();
    assert!(cases.len() >= 5);
    for case in cases {
        let links = case["links"].as_u64().unwrap();
        let b = case["b"].as_f64().unwrap();
        let k = &case["k"];
        let args = if links == 1 {
            format!(r#"{{"links": {links}, "b": {b}}}"#)
        } else {
            format!(r#"{{"links": {links}, "b": {b}, "k": {k}}}"#)
        };
        let out = wasm::eigen(js(&args)).map_err(message).unwrap();
        assert_eq!(
            get(&out, "verdict").as_string().unwrap(),
            case["verdict"].as_str().unwrap()
        );
        let growth = get(&out, "growthRate").as_f64().unwrap();
        assert!(
            close(growth, case["growth_rate"].as_f64().unwrap(), 1e-10),
            "{args}: {growth}"
        );
        let ev = f64s(&get(&out, "eigenvalues"));
        assert_eq!(ev.len(), 2 * (2 * links as usize + 1));
        assert_close(&ev, &numbers(&case["eigenvalues"]), 1e-10, &args);
    }
}

#[wasm_bindgen_test]
fn stable_intervals_match_golden_cases() {
    let g = golden();
    for case in g["intervals"].as_array().unwrap() {
        let args = format!(
            r#"{{"links": {}, "b": {}, "kMax": {}}}"#,
            case["links"], case["b"], case["k_max"]
        );
        let got = f64s(
            &wasm::stable_intervals(js(&args))
                .map_err(message)
                .unwrap()
                .into(),
        );
        let want = numbers(&case["stable_intervals"]);
        assert!(!want.is_empty());
        assert_close(&got, &want, 1e-10, &args);
    }
}

#[wasm_bindgen_test]
fn stability_map_agrees_with_pointwise_eigen() {
    let out = wasm::stability_map(js(
        r#"{"links": 2, "b": [0.2, 0.2, 1], "k": [0.2, 0.6, 3]}"#,
    ))
    .map_err(message)
    .unwrap();
    let verdict = u8s(&get(&out, "verdict"));
    // k = 0.2 flutter (2), 0.4 stable (0), 0.6 divergence (1): the paper's Fig. 2.
    assert_eq!(verdict, vec![2, 0, 1]);
    // eigen's verdict code is the cell's (the page reads one-link maps from it).
    for (k, code) in [0.2, 0.4, 0.6].into_iter().zip(&verdict) {
        let one = wasm::eigen(js(&format!(r#"{{"links": 2, "b": 0.2, "k": {k}}}"#))).unwrap();
        assert_eq!(
            get(&one, "verdictCode").as_f64(),
            Some(f64::from(*code)),
            "k = {k}"
        );
    }
    let growth = f64s(&get(&out, "growthRate"));
    assert_eq!(growth.len(), 3);
    assert!(
        growth[0] > 0.4 && growth[1] == 0.0 && growth[2] > 0.1,
        "{growth:?}"
    );
    // The summary the page draws with: one cell of each verdict, the fastest growth, and how
    // the cells were evaluated (N = 2: the closed form).
    let stats = get(&out, "stats");
    let counts = js_sys::Array::from(&get(&stats, "verdictCounts"));
    let counts: Vec<f64> = counts.iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(counts, vec![1.0, 1.0, 1.0]);
    assert_eq!(
        get(&stats, "maxGrowth").as_f64().unwrap(),
        growth[0].max(growth[2])
    );
    let sweep = get(&stats, "sweep");
    assert_eq!(get(&sweep, "closedForm").as_f64().unwrap(), 3.0);
    assert_eq!(get(&sweep, "dense").as_f64().unwrap(), 0.0);
}

#[wasm_bindgen_test]
fn simulation_matches_golden_run() {
    let g = golden();
    let s = &g["simulation"];
    let args = format!(
        r#"{{"links": 3, "b": {}, "k": {}, "theta0": {}, "tEnd": {}, "samples": {}, "rtol": {}}}"#,
        s["b"], s["k"], s["theta0"], s["t_end"], s["samples"], s["rtol"]
    );
    let sim = wasm::Simulation::new(js(&args)).map_err(message).unwrap();
    assert!(sim.error().is_none());
    let ke = sim.kinetic_energy().to_vec();
    let want = numbers(&s["kinetic_energy"]);
    assert_close(&ke, &want, 1e-9, "kinetic energy");
    assert_eq!(sim.poses().length() as usize, want.len() * 3 * 3);
    assert_eq!(sim.theta().length() as usize, want.len() * 2);
    assert!(sim.energy_drift() < 1e-10, "drift {}", sim.energy_drift());
}

#[wasm_bindgen_test]
fn simulation_method_is_selectable() {
    // The golden run again with the Gauss-Legendre integrator: the same kinetic energy.
    let g = golden();
    let s = &g["simulation"];
    let args = format!(
        r#"{{"links": 3, "b": {}, "k": {}, "theta0": {}, "tEnd": {}, "samples": {}, "method": "gauss"}}"#,
        s["b"], s["k"], s["theta0"], s["t_end"], s["samples"]
    );
    let sim = wasm::Simulation::new(js(&args)).map_err(message).unwrap();
    assert!(sim.error().is_none());
    let ke = sim.kinetic_energy().to_vec();
    for (x, y) in ke.iter().zip(s["kinetic_energy"].as_array().unwrap()) {
        assert!(close(*x, y.as_f64().unwrap(), 1e-9), "{x} vs {y}");
    }
    assert!(sim.energy_drift() < 1e-13, "drift {}", sim.energy_drift());
    let e = wasm::Simulation::new(js(
        r#"{"links": 2, "b": 0.2, "k": 0.4, "tEnd": 1, "method": "rk4"}"#,
    ))
    .map(|_| ())
    .map_err(message)
    .unwrap_err();
    assert!(e.contains("method") && e.contains("dop853, gauss"), "{e}");
    // One body and a map may have 128 links; the page stops at 64.
    let limits = wasm::limits().map_err(message).unwrap();
    assert_eq!(get(&limits, "maxLinks").as_f64(), Some(128.0));
    assert_eq!(get(&limits, "maxLinksPage").as_f64(), Some(64.0));
    assert_eq!(
        get(&limits, "kappaMax").as_f64(),
        Some(linkfish::limit::KAPPA_MAX)
    );
    assert_eq!(
        get(&limits, "kappaAxisMax").as_f64(),
        Some(linkfish::limit::KAPPA_AXIS_MAX)
    );
    let ev = wasm::eigen(js(r#"{"links": 100, "b": 0.2, "k": 700}"#))
        .map_err(message)
        .unwrap();
    assert_eq!(f64s(&get(&ev, "eigenvalues")).len(), 2 * 201);
    // Maps take 128 links on grids within their cost guard; sweeps and the page stop at 64.
    let e = wasm::stability_map(js(r#"{"links": 129, "b": [0.1, 1, 2], "k": [0, 1, 2]}"#))
        .map(|_| ())
        .map_err(message)
        .unwrap_err();
    assert!(e.contains("[1, 128]"), "{e}");
    let m = wasm::stability_map(js(
        r#"{"links": 65, "b": [0.2, 0.2, 1], "k": [100, 300, 2]}"#,
    ))
    .map_err(message)
    .unwrap();
    assert_eq!(f64s(&get(&m, "growthRate")).len(), 2);
    let e = wasm::stability_map(js(r#"{"links": 64, "b": [0.1, 1, 79], "k": [0, 1, 128]}"#))
        .map(|_| ())
        .map_err(message)
        .unwrap_err();
    assert!(e.contains("at most 78 columns of 128 cells"), "{e}");
    let e = wasm::eigen_sweep(js(r#"{"links": 65, "b": 0.2, "k": [0, 1, 2]}"#))
        .map(|_| ())
        .map_err(message)
        .unwrap_err();
    assert!(e.contains("[1, 64]"), "{e}");
}

#[wasm_bindgen_test]
fn bad_input_becomes_errors_with_the_core_messages() {
    let cases = [
        (r#"{"links": 2, "b": -1, "k": 0.4}"#, "invalid b = -1"),
        (
            r#"{"links": 2.5, "b": 0.2, "k": 0.4}"#,
            "invalid links = 2.5",
        ),
        (r#"{"links": 3, "b": 0.2, "k": [0.4]}"#, "exactly 2 values"),
        (r#"{"links": 1, "b": 0.2, "k": 0.4}"#, "no joint"),
        (r#"{"links": 2, "b": 0.2, "kk": 0.4}"#, "unknown field"),
        (
            r#"{"links": 2, "b": "0.2", "k": 0.4}"#,
            "invalid eigen arguments",
        ),
    ];
    for (args, expected) in cases {
        let msg = message(wasm::eigen(js(args)).expect_err(args));
        assert!(msg.contains(expected), "{args}: {msg}");
    }
    let msg = message(
        wasm::stable_intervals(js(r#"{"links": 2, "b": 0.2, "kMax": 0}"#))
            .err()
            .unwrap(),
    );
    assert!(msg.contains("k_max"), "{msg}");
    let msg = message(
        wasm::stability_map(js(
            r#"{"links": 2, "b": [0.1, 1, 4096], "k": [0, 1, 4096]}"#,
        ))
        .err()
        .unwrap(),
    );
    assert!(msg.contains("cells"), "{msg}");
    let msg = message(
        wasm::Simulation::new(js(r#"{"links": 2, "b": 0.2, "k": 0.4, "tEnd": -1}"#))
            .err()
            .unwrap(),
    );
    assert!(msg.contains("t_end"), "{msg}");
    for (args, expected) in [
        (
            r#"{"links": 2, "k": 0.4, "bStable": 0.2, "bUnstable": 0.9, "steps": 0}"#,
            "invalid steps = 0",
        ),
        (
            r#"{"links": 2, "k": 0.4, "bStable": 0.2, "bUnstable": 9e9}"#,
            "b of the unstable point",
        ),
        (
            r#"{"links": 1, "k": 0.4, "bStable": 0.2, "bUnstable": 0.9}"#,
            "at least 2 links",
        ),
        (r#"{"links": 2, "k": 0.4, "bStable": 0.2}"#, "bUnstable"),
    ] {
        let msg = message(wasm::edge_in_b(js(args)).expect_err(args));
        assert!(msg.contains(expected), "{args}: {msg}");
    }
}

#[wasm_bindgen_test]
fn the_end_of_a_stable_region_in_b_comes_from_the_core() {
    // Three links at k = 0.8: the window's upper end (1 - b^2) k_ref(3), k_ref(3) = 1, passes
    // k = 0.8 at b = sqrt(0.2); the default 30 steps from [0.2, 0.9] locate it to 7e-10.
    let b = wasm::edge_in_b(js(
        r#"{"links": 3, "k": 0.8, "bStable": 0.2, "bUnstable": 0.9}"#,
    ))
    .unwrap();
    assert!((b - 0.2f64.sqrt()).abs() < 1e-9, "{b}");
    // The same through eigen: stable just inside, unstable just outside.
    let verdict = |b: f64| {
        let r = wasm::eigen(js(&format!(r#"{{"links": 3, "b": {b}, "k": 0.8}}"#))).unwrap();
        get(&r, "verdict").as_string().unwrap()
    };
    assert_eq!(verdict(b - 1e-8), "stable");
    assert_ne!(verdict(b + 1e-8), "stable");
}

#[wasm_bindgen_test]
fn url_state_parses_and_round_trips() {
    let out =
        wasm::parse_state("?n=3&b=0.25&k=0.8&theta0=0.01,-0.02&t=100&embed&b=%3Cimg%20src=x%3E")
            .unwrap();
    let state: wasm::State = get(&out, "state").unchecked_into();
    assert_eq!(get(&state, "links").as_f64(), Some(3.0));
    // A page state has no view of its own (an element's has, parseEmbed).
    assert!(get(&out, "view").is_undefined());
    // The hostile second `b` is rejected and the first, valid one stays.
    assert_eq!(get(&state, "b").as_f64(), Some(0.25));
    let errors: js_sys::Array = get(&out, "errors").dyn_into().unwrap();
    assert_eq!(errors.length(), 1);
    assert_eq!(get(&errors.get(0), "field").as_string().unwrap(), "b");
    let query = wasm::state_to_query(state).map_err(message).unwrap();
    let again = wasm::parse_state(&query).unwrap();
    assert_eq!(js_sys::Array::from(&get(&again, "errors")).length(), 0);
    assert_eq!(get(&get(&again, "state"), "tEnd").as_f64(), Some(100.0));
    assert_eq!(get(&get(&again, "state"), "embed").as_bool(), Some(true));
}

#[wasm_bindgen_test]
fn eigen_sweep_is_pointwise_eigen() {
    let out = wasm::eigen_sweep(js(r#"{"links": 2, "b": 0.2, "k": [0.2, 0.6, 3]}"#))
        .map_err(message)
        .unwrap();
    assert_eq!(get(&out, "perPoint").as_f64(), Some(5.0));
    let ev = f64s(&get(&out, "eigenvalues"));
    assert_eq!(ev.len(), 3 * 5 * 2);
    // The four non-zero eigenvalues of each point by rank, from the largest part down.
    for key in ["rankedRe", "rankedIm"] {
        let ranked = f64s(&get(&out, key));
        assert_eq!(ranked.len(), 3 * 4, "{key}");
        assert!(
            ranked.chunks(4).all(|r| r.windows(2).all(|w| w[0] >= w[1])),
            "{key}"
        );
    }
    let verdict = u8s(&get(&out, "verdict"));
    assert_eq!(verdict, vec![2, 0, 1]);
    let single = wasm::eigen(js(r#"{"links": 2, "b": 0.2, "k": 0.4}"#))
        .map_err(message)
        .unwrap();
    let one = f64s(&get(&single, "eigenvalues"));
    assert_close(&ev[10..20], &one, 1e-12, "k = 0.4");
    let msg = message(
        wasm::eigen_sweep(js(r#"{"links": 1, "b": 0.2, "k": [0, 1, 3]}"#))
            .err()
            .unwrap(),
    );
    assert!(msg.contains("at least 2 links"), "{msg}");
}

#[wasm_bindgen_test]
fn eigen_sweep_with_k_max_finds_the_intervals_of_stable_intervals() {
    // One model for the spectra and the interval search (the page's eigenvalue view): the
    // intervals must be those of stableIntervals, for either fluid model.
    for fluid in ["", r#", "hydro": "coupled", "gap": 0.1"#] {
        let sweep = wasm::eigen_sweep(js(&format!(
            r#"{{"links": 2, "b": 0.2, "k": [0.2, 0.6, 3], "kMax": 2{fluid}}}"#
        )))
        .map_err(message)
        .unwrap();
        let alone = wasm::stable_intervals(js(&format!(
            r#"{{"links": 2, "b": 0.2, "kMax": 2{fluid}}}"#
        )))
        .map_err(message)
        .unwrap()
        .to_vec();
        assert_eq!(alone.len(), 2, "one stable interval at b = 0.2{fluid}");
        assert_eq!(f64s(&get(&sweep, "intervals")), alone, "{fluid}");
        assert!(get(&sweep, "intervalsError").is_undefined());
    }
    // Without kMax no search; a kMax out of range is the search's error, the spectra stand.
    let plain = wasm::eigen_sweep(js(r#"{"links": 2, "b": 0.2, "k": [0.2, 0.6, 3]}"#)).unwrap();
    assert!(get(&plain, "intervals").is_undefined());
    let bad = wasm::eigen_sweep(js(
        r#"{"links": 2, "b": 0.2, "k": [0.2, 0.6, 3], "kMax": 0}"#,
    ))
    .map_err(message)
    .unwrap();
    assert_eq!(f64s(&get(&bad, "growthRate")).len(), 3);
    assert!(get(&bad, "intervals").is_undefined());
    let e = get(&bad, "intervalsError").as_string().unwrap();
    let alone = message(
        wasm::stable_intervals(js(r#"{"links": 2, "b": 0.2, "kMax": 0}"#))
            .err()
            .unwrap(),
    );
    assert_eq!(e, alone);
}

#[wasm_bindgen_test]
fn continuum_limit_matches_the_core() {
    let out = wasm::continuum_limit(js(r#"{"b": 0.2, "nMax": 8}"#))
        .map_err(message)
        .unwrap();
    let native = linkfish::limit::continuum_limit(0.2, 8).unwrap();
    assert_eq!(get(&out, "b").as_f64(), Some(0.2));
    let ladder: js_sys::Array = get(&out, "ladder").dyn_into().unwrap();
    assert_eq!(ladder.length() as usize, native.ladder.len());
    for (i, row) in native.ladder.iter().enumerate() {
        let r = ladder.get(i as u32);
        assert_eq!(get(&r, "links").as_f64(), Some(row.links as f64));
        assert_eq!(get(&r, "kRef").as_f64(), Some(row.k_ref));
        let flat: Vec<f64> = row.kappa_intervals.iter().flatten().copied().collect();
        assert_eq!(f64s(&get(&r, "kappaIntervals")), flat);
    }
    let flat = |iv: &[[f64; 2]]| -> Vec<f64> { iv.iter().flatten().copied().collect() };
    assert_eq!(f64s(&get(&out, "kappaLimit")), flat(&native.kappa_limit));
    assert_eq!(
        f64s(&get(&out, "kappaLimitError")),
        flat(&native.kappa_limit_error)
    );
    let cont = f64s(&get(&out, "continuumIntervals"));
    assert_eq!(cont, flat(&native.continuum_intervals));
    assert!(close(cont[1], 0.96, 1e-10), "{cont:?}");
    let kr = wasm::k_ref(js(r#"{"links": 3}"#)).map_err(message).unwrap();
    assert!(close(kr, 1.0, 1e-15));
    let cb = wasm::continuum_boundaries(js(r#"{"b": [0.2, 0.4, 2]}"#))
        .map_err(message)
        .unwrap();
    assert_eq!(f64s(&get(&cb, "b")), vec![0.2, 0.4]);
    let iv = f64s(&get(&cb, "intervals"));
    assert_eq!(iv.len(), 4);
    assert!(
        close(iv[1], 0.96, 1e-10) && close(iv[3], 0.84, 1e-10),
        "{iv:?}"
    );
    for (args, needle) in [
        (r#"{"b": 0.2, "nMax": 7}"#, "n_max"),
        (r#"{"b": -1}"#, "b"),
        (r#"{"b": 0.2, "nmax": 8}"#, "unknown field"),
    ] {
        let e = message(wasm::continuum_limit(js(args)).unwrap_err());
        assert!(e.contains(needle), "{args}: {e}");
    }
    let e = message(wasm::k_ref(js(r#"{"links": 1}"#)).unwrap_err());
    assert!(e.contains("links"), "{e}");
    let e = message(wasm::continuum_boundaries(js(r#"{"b": [0.2, 0.4, 100000]}"#)).unwrap_err());
    assert!(e.contains("b count"), "{e}");
}

#[wasm_bindgen_test]
fn embed_attributes_parse_like_the_url() {
    let out = wasm::parse_embed("view=snapshots&n=3&b=0.2&k=0.8&theta0=0.01").unwrap();
    assert_eq!(get(&out, "view").as_string().unwrap(), "snapshots");
    let state = get(&out, "state");
    assert_eq!(get(&state, "links").as_f64(), Some(3.0));
    // One theta0 for every joint, as for k.
    let theta: js_sys::Array = get(&state, "theta0").dyn_into().unwrap();
    assert_eq!(theta.length(), 2);
    assert_eq!(js_sys::Array::from(&get(&out, "errors")).length(), 0);

    let bad = wasm::parse_embed("view=chart&b=-1").unwrap();
    let errors = js_sys::Array::from(&get(&bad, "errors"));
    assert_eq!(errors.length(), 2);
    assert_eq!(get(&errors.get(0), "field").as_string().unwrap(), "view");
    let page = wasm::parse_state("b=-1").unwrap();
    let page_errors = js_sys::Array::from(&get(&page, "errors"));
    assert_eq!(
        get(&errors.get(1), "message").as_string(),
        get(&page_errors.get(0), "message").as_string(),
        "an attribute and the URL get the same message"
    );
    let views: Vec<String> = wasm::embed_views()
        .iter()
        .map(|v| v.as_string().unwrap())
        .collect();
    assert!(views.contains(&"map".to_string()) && views.contains(&"verdict".to_string()));
    let keys: Vec<String> = wasm::embed_keys()
        .iter()
        .map(|v| v.as_string().unwrap())
        .collect();
    assert_eq!(keys, linkfish::embed::keys());
    assert!(keys[0] == "view" && !keys.iter().any(|k| k == "embed" || k == "views"));
}

#[wasm_bindgen_test]
fn coupled_hydrodynamics_through_wasm() {
    // The added mass: 3N x 3N, symmetric, the one-ellipse closed forms on the diagonal blocks
    // when far apart, and the native values (tests/model/hydro.rs) at the paper's point.
    let out = wasm::added_mass(js(
        r#"{"links": 2, "b": 0.2, "theta": [0.3], "hydro": "coupled", "gap": 0.1}"#,
    ))
    .map_err(message)
    .unwrap();
    let m = f64s(&get(&out, "addedMass"));
    assert_eq!(m.len(), 36);
    for r in 0..6 {
        for c in 0..6 {
            assert_eq!(m[r * 6 + c], m[c * 6 + r]);
        }
    }
    assert_eq!(get(&out, "hydro").as_string().unwrap(), "coupled");
    let dec = wasm::added_mass(js(r#"{"links": 2, "b": 0.2}"#))
        .map_err(message)
        .unwrap();
    let d = f64s(&get(&dec, "addedMass"));
    assert!(close(d[7], 0.04, 1e-15) && close(d[14], 1.0, 1e-15));
    // The verdict moves: k = 0.43 is stable decoupled, a divergence coupled (gap 0.1).
    let verdict = |args: &str| {
        wasm::eigen(js(args))
            .map_err(message)
            .map(|o| get(&o, "verdict").as_string().unwrap())
    };
    assert_eq!(
        verdict(r#"{"links": 2, "b": 0.2, "k": 0.43}"#).unwrap(),
        "stable"
    );
    assert_eq!(
        verdict(r#"{"links": 2, "b": 0.2, "k": 0.43, "hydro": "coupled", "gap": 0.1}"#).unwrap(),
        "divergence"
    );
    let e = verdict(r#"{"links": 2, "b": 0.2, "k": 0.43, "hydro": "coupled"}"#).unwrap_err();
    assert!(e.contains("invalid gap = 0"), "{e}");
    let e = verdict(r#"{"links": 2, "b": 0.2, "k": 0.43, "hydro": "exact"}"#).unwrap_err();
    assert!(e.contains("invalid hydro = 'exact'"), "{e}");
    // The smallest coupled gap depends on b; minGap(b) exports the rule the requests enforce,
    // and the refusal names the same number.
    assert_eq!(wasm::min_gap(0.2).map_err(message).unwrap(), 0.005);
    let thick = wasm::min_gap(2.0).map_err(message).unwrap();
    assert_eq!(thick, 0.0194);
    let e =
        verdict(r#"{"links": 2, "b": 2, "k": 0.4, "hydro": "coupled", "gap": 0.019}"#).unwrap_err();
    assert!(
        e.contains(&format!("needs gap in [{thick}, 10] at b = 2")),
        "{e}"
    );
    assert!(
        verdict(r#"{"links": 2, "b": 2, "k": 0.4, "hydro": "coupled", "gap": 0.0194}"#).is_ok()
    );
    let e = wasm::min_gap(0.01).map_err(message).unwrap_err();
    assert!(
        e.contains("invalid b = 0.01") && e.contains("coupled"),
        "{e}"
    );
    assert!(wasm::min_gap(f64::NAN).is_err());
}

#[wasm_bindgen_test]
fn one_value_stands_for_every_joint_and_misspelt_keys_are_errors() {
    // theta0 as one number for 15 joints, as the CLI and the URL take it.
    let sim = wasm::Simulation::new(js(
        r#"{"links": 16, "b": 0.2, "k": 20, "theta0": 0.001, "tEnd": 0.5, "samples": 3}"#,
    ))
    .map_err(message)
    .unwrap();
    let theta = f64s(&sim.theta().into());
    assert_eq!(theta.len(), 3 * 15);
    assert!(theta[..15].iter().all(|&t| t == 0.001), "{theta:?}");
    // A misspelt key is refused by the request's own field list (serde), for every request.
    for (call, args) in [
        (
            "Simulation",
            r#"{"links": 2, "b": 0.2, "k": 0.4, "tend": 1}"#,
        ),
        (
            "stabilityMap",
            r#"{"links": 2, "b": [0.1, 1, 2], "k": [0, 1, 2], "gaps": 0}"#,
        ),
        ("addedMass", r#"{"links": 2, "b": 0.2, "theta0": 0.1}"#),
    ] {
        let e = match call {
            "Simulation" => wasm::Simulation::new(js(args)).map(|_| ()),
            "stabilityMap" => wasm::stability_map(js(args)).map(|_| ()),
            _ => wasm::added_mass(js(args)).map(|_| ()),
        };
        let msg = message(e.expect_err(args));
        assert!(msg.contains("unknown field"), "{call}: {msg}");
    }
}

#[wasm_bindgen_test]
fn presets_and_defaults_come_from_the_core() {
    let presets = wasm::presets().map_err(message).unwrap();
    let list: js_sys::Array = presets.dyn_into().unwrap();
    assert_eq!(list.length(), 9);
    let fig6 = list.get(7);
    assert_eq!(get(&fig6, "id").as_string().unwrap(), "fig6-k0.8");
    assert_eq!(get(&fig6, "expect").as_string().unwrap(), "stable");
    let query = get(&fig6, "query").as_string().unwrap();
    let parsed = wasm::parse_state(&query).map_err(message).unwrap();
    let state = get(&parsed, "state");
    assert_eq!(get(&state, "links").as_f64(), Some(3.0));
    assert_eq!(get(&state, "tEnd").as_f64(), Some(100.0));
    let defaults = wasm::defaults().map_err(message).unwrap();
    let state = get(&defaults, "state");
    assert_eq!(get(&state, "links").as_f64(), Some(2.0));
    assert_eq!(get(&state, "b").as_f64(), Some(0.2));
    let views: js_sys::Array = get(&defaults, "views").dyn_into().unwrap();
    assert_eq!(views.length(), 6);
    let keys: Vec<String> = js_sys::Array::from(&get(&defaults, "keys"))
        .iter()
        .filter_map(|v| v.as_string())
        .collect();
    assert_eq!(keys, linkfish::state::KEYS);
    // The verdicts' colours, by code: the figures' (sky blue, orange, reddish purple).
    let flutter = js_sys::Array::from(&js_sys::Array::from(&get(&defaults, "palette")).get(2));
    let rgb: Vec<f64> = flutter.iter().filter_map(|v| v.as_f64()).collect();
    assert_eq!(rgb, [204.0, 121.0, 167.0]);
    let verdicts: Vec<String> = js_sys::Array::from(&get(&defaults, "verdicts"))
        .iter()
        .filter_map(|v| v.as_string())
        .collect();
    assert_eq!(verdicts, ["stable", "divergence", "flutter"]);
    let hydros = JSON::stringify(&get(&defaults, "hydros")).unwrap();
    assert_eq!(
        String::from(hydros),
        r#"[["decoupled","the paper's"],["coupled","exact potential flow"]]"#
    );
    let chains = js_sys::Array::from(&get(&defaults, "chainPalette"));
    assert_eq!(chains.length() as usize, linkfish::output::CHAIN_RGB.len());
    let labels: Vec<String> = js_sys::Array::from(&get(&defaults, "snapshotLabels"))
        .iter()
        .filter_map(|v| v.as_string())
        .collect();
    assert_eq!(labels, ["0", "T/3", "2T/3", "T"]);
    // The rules of the page's controls: a new N keeps kappa, the coupled fluid gets a gap.
    let default_state = get(&defaults, "state");
    let state = || -> wasm::State { default_state.clone().unchecked_into() };
    let c = wasm::links_changes(state(), "3", 0.4)
        .map_err(message)
        .unwrap();
    assert_eq!(get(&c, "k").as_string().as_deref(), Some("0.8"));
    assert_eq!(get(&c, "kmax").as_string().as_deref(), Some("3"));
    let c = wasm::links_changes(state(), "x", 0.4)
        .map_err(message)
        .unwrap();
    assert!(get(&c, "k").is_null());
    let c = wasm::hydro_changes(state(), "coupled")
        .map_err(message)
        .unwrap();
    assert_eq!(get(&c, "gap").as_string().as_deref(), Some("0.1"));
    let e = message(wasm::hydro_changes(state(), "exact").unwrap_err());
    assert!(e.contains("hydro"), "{e}");
    // The k that the views of uniform k mark: the mean of per-joint values, none for one link.
    let per_joint = get(&wasm::parse_state("n=3&k=0.2,0.6").unwrap(), "state").unchecked_into();
    assert_eq!(wasm::k_mark(per_joint).map_err(message).unwrap(), Some(0.4));
    let one = get(&wasm::parse_state("n=1").unwrap(), "state").unchecked_into();
    assert_eq!(wasm::k_mark(one).map_err(message).unwrap(), None);
    // Each URL key's text as the controls show it, uniform joint values as one value.
    let three = get(
        &wasm::parse_state("n=3&k=0.8,0.8&theta0=0.01,-0.02").unwrap(),
        "state",
    )
    .unchecked_into();
    let values = wasm::state_values(three).map_err(message).unwrap();
    assert_eq!(get(&values, "k").as_string().as_deref(), Some("0.8"));
    assert_eq!(
        get(&values, "theta0").as_string().as_deref(),
        Some("0.01,-0.02")
    );
    assert_eq!(
        get(&values, "hydro").as_string().as_deref(),
        Some("decoupled")
    );
    // The state in one line, per-joint k as a list.
    let per_joint = get(&wasm::parse_state("n=3&k=0.2,0.6").unwrap(), "state").unchecked_into();
    assert_eq!(
        wasm::describe_state(per_joint).map_err(message).unwrap(),
        "N = 3, b = 0.2, k = [0.2, 0.6]"
    );
    // The eigenvalue view's sweep (cell centres of k in [0, 2]) and a typed snapshot time.
    let grid = wasm::sweep_grid(state()).map_err(message).unwrap();
    let k: Vec<f64> = js_sys::Array::from(&get(&grid, "k"))
        .iter()
        .filter_map(|v| v.as_f64())
        .collect();
    let count = linkfish::state::SWEEP_POINTS as f64;
    assert!(
        close(k[0], 1.0 / count, 1e-15) && close(k[1], 2.0 - 1.0 / count, 1e-14) && k[2] == count,
        "{k:?}"
    );
    assert_eq!(get(&grid, "kMax").as_f64(), Some(2.0));
    assert_eq!(
        wasm::snapshot_time(state(), 0, "")
            .map_err(message)
            .unwrap(),
        None
    );
    assert_eq!(
        wasm::snapshot_time(state(), 0, "7")
            .map_err(message)
            .unwrap(),
        Some(7.0)
    );
    let e = message(wasm::snapshot_time(state(), 1, "51").unwrap_err());
    assert!(
        e.contains("snapshot 2") && e.contains("from 0 to 50"),
        "{e}"
    );
    assert_eq!(wasm::nearest_sample(&[0.0, 1.0, 2.0], 1.6), 2);
    // A run's series as the core's CSV; series that do not fit are an error.
    let csv = wasm::run_csv(2, &[0.0, 1.0], &[0.5, 0.25], &[1.0, 1.0], &[0.001, -0.002]);
    assert_eq!(
        csv.map_err(message).unwrap(),
        "t,kinetic_energy,energy,theta_1\n0,0.5,1,0.001\n1,0.25,1,-0.002\n"
    );
    let e = message(wasm::run_csv(3, &[0.0], &[0.5], &[1.0], &[0.1]).unwrap_err());
    assert!(e.contains("joint angles"), "{e}");
}

#[wasm_bindgen_test]
fn the_long_chains_view_and_the_run_object_come_from_the_core() {
    // The chains and columns of the view are the core's.
    let links: Vec<u32> = wasm::view_links().to_vec();
    let core: Vec<u32> = linkfish::limit::VIEW_LINKS
        .iter()
        .map(|&n| n as u32)
        .collect();
    assert_eq!(links, core);
    for n in [2, 16, 17, 32, 64] {
        let cols = wasm::view_columns(js(&format!(r#"{{"links": {n}}}"#)))
            .map_err(message)
            .unwrap();
        assert_eq!(cols as usize, linkfish::limit::view_columns(n));
    }
    let e = message(wasm::view_columns(js(r#"{"links": 1}"#)).unwrap_err());
    assert!(e.contains("links"), "{e}");
    // A chain's region in kappa, as the core computes it.
    let out = wasm::kappa_region(js(r#"{"links": 3, "b": [0.2, 0.4, 2]}"#))
        .map_err(message)
        .unwrap();
    let axis = linkfish::map::Axis::b(0.2, 0.4, 2).unwrap();
    let native = linkfish::limit::kappa_region(3, &axis).unwrap();
    let flat: Vec<f64> = native
        .iter()
        .flat_map(|c| c.intervals.iter().flatten().copied())
        .collect();
    assert!(!flat.is_empty());
    assert_eq!(f64s(&get(&out, "intervals")), flat);
    let counts: Vec<u32> = get(&out, "counts")
        .dyn_into::<Uint32Array>()
        .unwrap()
        .to_vec();
    assert_eq!(
        counts,
        native
            .iter()
            .map(|c| c.intervals.len() as u32)
            .collect::<Vec<_>>()
    );
    let e = message(wasm::kappa_region(js(r#"{"links": 1, "b": [0.2, 0.4, 2]}"#)).unwrap_err());
    assert!(e.contains("links"), "{e}");
    // The run object: every series, the snapshots at 0, T/3, 2T/3, T, null for no overlap.
    let run = wasm::simulate(js(
        r#"{"links": 3, "b": 0.2, "k": 0.8, "theta0": [0.01, -0.02], "tEnd": 3, "samples": 10}"#,
    ))
    .map_err(message)
    .unwrap();
    assert_eq!(get(&run, "samples").as_f64(), Some(10.0));
    assert_eq!(f64s(&get(&run, "poses")).len(), 10 * 3 * 3);
    assert_eq!(f64s(&get(&run, "hinges")).len(), 10 * 2 * 2);
    assert_eq!(f64s(&get(&run, "centroids")).len(), 10 * 2);
    let semi_axes: Vec<f64> = js_sys::Array::from(&get(&run, "semiAxes"))
        .iter()
        .filter_map(|v| v.as_f64())
        .collect();
    assert_eq!(semi_axes, vec![1.0, 0.2]);
    let snaps: Vec<u32> = get(&run, "snapshotIndices")
        .dyn_into::<Uint32Array>()
        .unwrap()
        .to_vec();
    assert_eq!(snaps, vec![0, 3, 6, 9]);
    assert!(get(&run, "selfIntersectionTime").is_null());
    assert!(get(&run, "error").is_null());
    let variation = get(&run, "kineticEnergyVariation").as_f64().unwrap();
    let ke = f64s(&get(&run, "kineticEnergy"));
    let (lo, hi) = ke
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(close(variation, (hi - lo) / ke[0], 1e-15), "{variation}");
}

#[wasm_bindgen_test]
fn boundary_tracks_join_the_columns_of_stability_boundaries() {
    // Two links over b in [0.1, 0.3]: one stable window in k at every b, so one track.
    let cols = wasm::stability_boundaries(js(r#"{"links": 2, "b": [0.1, 0.3, 5], "kMax": 2}"#))
        .map_err(message)
        .unwrap();
    let b = f64s(&get(&cols, "b"));
    let counts = get(&cols, "counts")
        .dyn_into::<Uint32Array>()
        .unwrap()
        .to_vec();
    let ends = f64s(&get(&cols, "intervals"));
    assert_eq!(counts, vec![1; 5]);
    let tracks = js_sys::Array::from(
        &wasm::boundary_tracks(&b, &counts, &ends)
            .map_err(message)
            .unwrap(),
    );
    assert_eq!(tracks.length(), 1);
    let track = tracks.get(0);
    assert_eq!(get(&track, "start").as_f64(), Some(0.0));
    assert_eq!(get(&track, "end").as_f64(), Some(4.0));
    let points = js_sys::Array::from(&get(&track, "points"));
    assert_eq!(get(&points.get(2), "lo").as_f64(), Some(ends[4]));
    let e = wasm::boundary_tracks(&b, &counts, &ends[1..])
        .map(|_| ())
        .map_err(message)
        .unwrap_err();
    assert!(e.starts_with("invalid boundaryTracks arguments"), "{e}");
}
