//! Fuzz harnesses that run on the stable toolchain (no coverage guidance there): the CLI
//! argument parser, the argument conversion of the wasm API (its request layer, fed arbitrary
//! JSON) and the URL page-state parser. Each replays its committed corpus
//! (`tests/fuzz_corpus/<target>/*.txt`, one input per line) and then random and mutated inputs.
//!
//! `npm test` runs a brief pass; `LINKFISH_FUZZ_CASES=100000 cargo test --release --test api fuzz::`
//! (or `npm run fuzz`) runs longer. The property in every case: no panic, no hang, every
//! rejection is one clear line, and every acceptance yields finite numbers.

use linkfish::request::{EigenRequest, IntervalsRequest, MapRequest, SimulationRequest};
use linkfish::state::PageState;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use serde_json::Value;
use std::process::Command;

fn cases(default: u32) -> u32 {
    std::env::var("LINKFISH_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn corpus(target: &str) -> Vec<String> {
    let path = format!(
        "{}/tests/fuzz_corpus/{target}/seeds.txt",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let lines: Vec<String> = text
        .lines()
        .filter(|l| !l.is_empty())
        .map(String::from)
        .collect();
    assert!(lines.len() >= 5, "{path} holds too few seeds");
    lines
}

/// Mutations of a seed: truncation, a character replaced, a token duplicated or dropped.
fn mutated(seeds: Vec<String>) -> impl Strategy<Value = String> {
    let alphabet = prop::sample::select(vec![
        "0", "-1", "1e309", "nan", "inf", ",", ":", "=", "&", "%", "%3C", "--", " ", "\u{0}", "é",
        "1.5", "64", "65", "[", "]", "{", "}", "\"", "null", "\n", "\r",
    ]);
    (prop::sample::select(seeds), 0usize..200, alphabet, 0u8..4).prop_map(
        |(seed, at, token, op)| {
            let mut chars: Vec<char> = seed.chars().collect();
            let at = if chars.is_empty() {
                0
            } else {
                at % (chars.len() + 1)
            };
            match op {
                0 => chars.truncate(at),
                1 => {
                    let tail: Vec<char> = chars.split_off(at);
                    chars.extend(token.chars());
                    chars.extend(tail.into_iter().skip(1));
                }
                2 => {
                    let tail: Vec<char> = chars.split_off(at);
                    chars.extend(token.chars());
                    chars.extend(tail);
                }
                _ => {
                    let tail: Vec<char> = chars.split_off(at);
                    chars.extend(tail.iter().skip(3));
                }
            }
            chars.into_iter().collect()
        },
    )
}

fn run_cli(line: &str) -> (i32, String, String) {
    // A process argument cannot hold a NUL byte (the OS refuses it), so none is passed.
    let line = line.replace('\0', "");
    let args: Vec<&str> = line.split(' ').filter(|a| !a.is_empty()).collect();
    let out = Command::new(env!("CARGO_BIN_EXE_linkfish"))
        .args(&args)
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn check_cli(line: &str) -> Result<(), TestCaseError> {
    let (code, out, err) = run_cli(line);
    // 0: success with JSON/CSV on stdout; 2: bad input, one error line and no stdout;
    // 1: a run that failed after starting. Anything else (101 = panic) is a bug.
    match code {
        0 => prop_assert!(!out.is_empty() && !out.contains("NaN"), "{line}: {out}"),
        2 => {
            prop_assert!(out.is_empty(), "{line}: stdout {out}");
            prop_assert_eq!(err.lines().count(), 1, "{}: {}", line, err);
            prop_assert!(err.starts_with("error: "), "{line}: {err}");
        }
        1 => prop_assert!(err.starts_with("error: "), "{line}: {err}"),
        _ => prop_assert!(false, "{line}: exit {code}, stderr {err}"),
    }
    Ok(())
}

#[test]
fn fuzz_cli_arguments() {
    let seeds = corpus("cli");
    for s in &seeds {
        check_cli(s).unwrap();
    }
    let mut runner = TestRunner::new(Config {
        cases: cases(64),
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&mutated(seeds), |line| check_cli(&line))
        .unwrap();
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// How far one request text got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reached {
    /// Not JSON: refused by every request type's parser.
    NotJson,
    /// JSON, but of no request's shape (a missing, unknown or mistyped key).
    NotARequest,
    /// A request's shape: on to the core's validation (and the run, when cheap).
    Validation,
}

/// Feeds one text to every request type through its deserializer (the one the wasm binding
/// reads a JavaScript object with): a text that is not JSON, or not that request, must be
/// refused with one clear line, never a panic. JSON text then goes on to [`check_value`].
fn check_request(text: &str) -> Result<Reached, TestCaseError> {
    let refused = [
        serde_json::from_str::<EigenRequest>(text).err(),
        serde_json::from_str::<IntervalsRequest>(text).err(),
        serde_json::from_str::<MapRequest>(text).err(),
        serde_json::from_str::<SimulationRequest>(text).err(),
    ];
    for e in refused.iter().flatten() {
        let message = e.to_string();
        prop_assert!(
            !message.is_empty() && message.lines().count() == 1,
            "{text}: {message}"
        );
    }
    match serde_json::from_str::<Value>(text) {
        Err(_) => {
            prop_assert!(refused.iter().all(Option::is_some), "{text}: accepted");
            Ok(Reached::NotJson)
        }
        Ok(value) => Ok(if check_value(&value)? {
            Reached::Validation
        } else {
            Reached::NotARequest
        }),
    }
}

/// Feeds one JSON value to every request type and runs the accepted ones when they are cheap.
/// Returns whether any request type accepted its shape (so that the caller can check how many
/// cases went past the parser).
fn check_value(value: &Value) -> Result<bool, TestCaseError> {
    let text = value.to_string();
    let mut parsed = false;
    if let Ok(r) = serde_json::from_value::<EigenRequest>(value.clone()) {
        parsed = true;
        match r.model() {
            Ok(m) if m.links() <= 8 => {
                let s = linkfish::stability::spectrum(&m);
                prop_assert!(s.is_ok(), "{text}: {:?}", s.err());
                let s = s.unwrap();
                prop_assert!(
                    s.growth_rate.is_finite()
                        && s.eigenvalues
                            .iter()
                            .all(|z| z.re.is_finite() && z.im.is_finite())
                );
            }
            Ok(_) => {}
            Err(e) => prop_assert_eq!(e.to_string().lines().count(), 1),
        }
    }
    let intervals = serde_json::from_value::<IntervalsRequest>(value.clone());
    parsed |= intervals.is_ok();
    if let Ok(r) = intervals
        && r.links <= 4.0
        && r.k_max <= 10.0
    {
        match r.run() {
            Ok(iv) => prop_assert!(
                iv.iter()
                    .all(|[lo, hi]| lo.is_finite() && hi.is_finite() && lo <= hi)
            ),
            Err(e) => prop_assert_eq!(e.to_string().lines().count(), 1),
        }
    }
    let map = serde_json::from_value::<MapRequest>(value.clone());
    parsed |= map.is_ok();
    if let Ok(r) = map
        && let Ok((links, b, k)) = r.parts()
        && links <= 4
        && b.count * k.count <= 64
    {
        let m = linkfish::map::stability_map(links, &b, &k);
        prop_assert!(m.is_ok(), "{text}: {:?}", m.err());
        prop_assert!(finite(&m.unwrap().growth_rate));
    }
    let simulation = serde_json::from_value::<SimulationRequest>(value.clone());
    parsed |= simulation.is_ok();
    if let Ok(r) = simulation
        && let Ok(cfg) = r.config()
        && cfg.model.links() <= 4
        && cfg.t_end <= 2.0
        && cfg.samples <= 50
    {
        let tr = linkfish::simulate::simulate(&cfg);
        prop_assert!(finite(&tr.kinetic_energy));
    }
    Ok(parsed)
}

/// Mutations of a request at the value level: one key set to a hostile value (an edge of a
/// range, a wrong type, a list of the wrong length, an unknown key) or removed, so that most
/// cases parse and reach the core's validation and computation.
fn mutated_requests(seeds: Vec<Value>) -> impl Strategy<Value = Value> {
    let keys = prop::sample::select(vec![
        "links", "b", "k", "kMax", "theta0", "tEnd", "samples", "rtol", "speed", "hydro", "gap",
        "method", "kk",
    ]);
    // Edges of ranges, wrong types, lists of the wrong length or order.
    let hostile: Vec<Value> = serde_json::from_str(
        r#"[0, -1, 1, 2.5, 4, 65, 129, 1e-3, 1e300, -1e-300, 1e6, 1e7, null, "0.2", "exact",
            "gauss", [], [0.4], [0.01, -0.02], [0.1, 0.3, 3], [0.1, 0.3, 2.5], [0.3, 0.1, 3],
            [0, 1e6, 4096], [4.0, -4.0, 0.5], {"a": 1}, true]"#,
    )
    .unwrap();
    let hostile = prop::sample::select(hostile);
    (
        prop::sample::select(seeds),
        any::<usize>(),
        keys,
        hostile,
        0u8..4,
    )
        .prop_map(|(mut seed, at, key, value, op)| {
            let obj = seed.as_object_mut().expect("object seeds");
            let own = obj.keys().nth(at % obj.len().max(1)).cloned();
            match (op, own) {
                // Most often a value of one of the seed's own keys is replaced, keeping its shape.
                (0 | 1, Some(own)) => {
                    obj.insert(own, value);
                }
                (2, Some(own)) => {
                    obj.remove(&own);
                }
                _ => {
                    obj.insert(key.to_string(), value);
                }
            }
            seed
        })
}

#[test]
fn fuzz_wasm_argument_conversion() {
    let seeds = corpus("request");
    for s in &seeds {
        check_request(s).unwrap();
    }
    // Text mutants: each stops somewhere, counted. Most break the JSON (about 77% here), and
    // those must be refused by the parser with one line; about 4% keep a request's shape and go
    // on to the core's validation (the value-level mutants below reach it far more often). Both
    // shares are asserted, with room for the randomness of the cases (at 1%, 5 of 512, more than
    // three standard deviations below the 4% measured).
    let tally = std::cell::RefCell::new(Vec::new());
    let mut runner = TestRunner::new(Config {
        cases: cases(512),
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&mutated(seeds.clone()), |text| {
            tally.borrow_mut().push(check_request(&text)?);
            Ok(())
        })
        .unwrap();
    let tally = tally.into_inner();
    let count = |r: Reached| tally.iter().filter(|&&x| x == r).count();
    let (not_json, not_request, validated) = (
        count(Reached::NotJson),
        count(Reached::NotARequest),
        count(Reached::Validation),
    );
    println!(
        "text mutants: {not_json} not JSON, {not_request} not a request, {validated} validated \
         (of {})",
        tally.len()
    );
    assert!(
        not_json * 2 >= tally.len() && validated * 100 >= tally.len(),
        "text mutants: {not_json} not JSON, {validated} validated of {}",
        tally.len()
    );
    // Value-level mutants of the seeds that are requests: at least a quarter must still parse
    // (about 38% do), so that the checks past the parser run.
    let objects: Vec<Value> = seeds
        .iter()
        .filter_map(|s| serde_json::from_str::<Value>(s).ok())
        .filter(|v| v.is_object() && check_value(v).unwrap())
        .collect();
    assert!(objects.len() >= 5, "too few seeds are valid requests");
    let runs = std::cell::Cell::new(0u32);
    let accepted = std::cell::Cell::new(0u32);
    let mut runner = TestRunner::new(Config {
        cases: cases(512),
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&mutated_requests(objects), |value| {
            runs.set(runs.get() + 1);
            accepted.set(accepted.get() + u32::from(check_value(&value)?));
            Ok(())
        })
        .unwrap();
    assert!(
        accepted.get() * 4 >= runs.get(),
        "only {} of {} value-level mutants parsed as a request",
        accepted.get(),
        runs.get()
    );
}

fn check_url(query: &str) -> Result<(), TestCaseError> {
    let (state, errors) = PageState::parse(query);
    prop_assert!(state.b.is_finite() && state.speed.is_finite() && state.t_end.is_finite());
    prop_assert_eq!(state.k.len(), state.links - 1);
    prop_assert_eq!(state.theta0.len(), state.links - 1);
    for e in &errors {
        prop_assert!(
            !e.field.is_empty() && e.message.lines().count() == 1,
            "{:?}",
            e
        );
        prop_assert!(e.message.chars().count() < 400, "{:?}", e);
    }
    // Whatever was accepted round-trips.
    let (again, errs) = PageState::parse(&state.to_query());
    prop_assert!(errs.is_empty(), "{:?}", errs);
    prop_assert_eq!(again, state);
    Ok(())
}

#[test]
fn fuzz_url_state() {
    let seeds = corpus("url");
    for s in &seeds {
        check_url(s).unwrap();
    }
    let mut runner = TestRunner::new(Config {
        cases: cases(2048),
        failure_persistence: None,
        ..Config::default()
    });
    runner.run(&mutated(seeds), |q| check_url(&q)).unwrap();
    let mut runner = TestRunner::new(Config {
        cases: cases(512),
        failure_persistence: None,
        ..Config::default()
    });
    runner.run(&"\\PC{0,300}", |q| check_url(&q)).unwrap();
}
