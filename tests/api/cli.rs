//! The command-line contract: each subcommand's JSON carries the documented fields, and every
//! class of bad input exits with status 2, one `error:` line on stderr and nothing on stdout.

use serde_json::Value;
use std::process::Command;

fn linkfish(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_linkfish"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

fn json(args: &[&str]) -> Value {
    let (code, out, err) = linkfish(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

/// A command line's words (split at spaces).
fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

/// Runs `args` and checks the refusal: exit status 2, nothing on stdout, one `error: ` line on
/// stderr that names `needle`. Returns that line.
fn refused(args: &[&str], needle: &str) -> String {
    let (code, out, err) = linkfish(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(out.is_empty(), "{args:?} printed on stdout: {out}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: {err}");
    assert!(lines[0].starts_with("error: "), "{args:?}: {err}");
    assert!(lines[0].contains(needle), "{args:?}: {err} lacks {needle}");
    lines[0].to_string()
}

#[test]
fn eig_contract() {
    let v = json(&["eig", "--links", "2", "--b", "0.2", "--k", "0.4"]);
    assert_eq!(v["links"], 2);
    assert_eq!(v["b"], 0.2);
    assert_eq!(v["k"], serde_json::json!([0.4]));
    assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 5);
    assert_eq!(v["verdict"], "stable");
    assert_eq!(v["verdict_code"], 0);
    assert_eq!(v["growth_rate"], 0.0);
    let v = json(&["eig", "--links", "3", "--b", "0.2", "--k", "0.4,1.2"]);
    assert_eq!(v["k"], serde_json::json!([0.4, 1.2]));
    let v = json(&["eig", "--links", "1", "--b", "0.2"]);
    assert_eq!(v["verdict"], "divergence");
    assert_eq!(v["verdict_code"], 1);
    assert_eq!(v["k"], serde_json::json!([]));
}

#[test]
fn intervals_map_simulate_contracts() {
    let v = json(&["intervals", "--links", "2", "--b", "0.2", "--k-max", "2"]);
    assert_eq!(v["k_max"], 2.0);
    let iv = v["stable_intervals"].as_array().unwrap();
    assert_eq!(iv.len(), 1);
    let v = json(&words("map --links 2 --b 0.1:0.3:3 --k 0.2:0.6:5"));
    assert_eq!(v["b"].as_array().unwrap().len(), 3);
    assert_eq!(v["k"].as_array().unwrap().len(), 5);
    assert_eq!(v["growth_rate"].as_array().unwrap().len(), 5);
    assert_eq!(v["verdict"][0].as_array().unwrap().len(), 3);
    assert_eq!(v["verdict"][2][1], "stable");
    let (code, csv, _) = linkfish(&words(
        "map --links 2 --b 0.1:0.3:3 --k 0.2:0.6:5 --format csv",
    ));
    assert_eq!(code, 0);
    assert_eq!(csv.lines().next().unwrap(), "b,k,verdict,growth_rate");
    assert_eq!(csv.lines().count(), 16);
    // The cell the JSON calls stable (row k = 0.4, column b = 0.2), b fastest.
    assert!(
        csv.lines()
            .nth(1 + 2 * 3 + 1)
            .unwrap()
            .starts_with("0.2,0.4,stable,")
    );
    assert!(csv.ends_with("\n") && !csv.ends_with("\n\n"));
    let v = json(&[
        "simulate",
        "--links",
        "3",
        "--b",
        "0.2",
        "--k",
        "0.8",
        "--theta0",
        "0.01,-0.02",
        "--t-end",
        "2",
        "--samples",
        "5",
    ]);
    for key in [
        "t",
        "kinetic_energy",
        "energy",
        "theta",
        "poses",
        "energy_drift",
        "self_intersection_time",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["t"].as_array().unwrap().len(), 5);
    assert_eq!(v["poses"][0].as_array().unwrap().len(), 3);
    assert_eq!(v["poses"][0][0].as_array().unwrap().len(), 3);
    assert_eq!(v["theta"][4].as_array().unwrap().len(), 2);
    assert_eq!(v["semi_axes"], serde_json::json!([1.0, 0.2]));
    assert!(v["self_intersection_time"].is_null());
}

#[test]
fn one_value_stands_for_every_joint_as_in_the_url_and_javascript() {
    // The scalar-or-per-joint forms of k and theta0, by the one rule of the core
    // (`JointValues::for_links`), exactly as the page's URL accepts them.
    let v = json(&words(
        "simulate --links 16 --b 0.2 --k 20 --theta0 0.001 --t-end 0.5 --samples 3",
    ));
    let theta = v["theta"].as_array().unwrap();
    assert_eq!(theta.len(), 3);
    let first: Vec<f64> = serde_json::from_value(theta[0].clone()).unwrap();
    assert_eq!(first, vec![0.001; 15]);
    let (state, errors) = linkfish::state::PageState::parse("n=16&b=0.2&k=20&theta0=0.001");
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(state.theta0, first);
    assert_eq!(state.k, vec![20.0; 15]);
    // The same wrong count gets the same message from the CLI and the URL.
    let err = refused(
        &words("simulate --links 4 --b 0.2 --k 1 --theta0 0.1,0.2 --t-end 1"),
        "theta0",
    );
    let (_, errors) = linkfish::state::PageState::parse("n=4&theta0=0.1,0.2");
    assert_eq!(err, format!("error: {}", errors[0].message));
    assert_eq!(
        errors[0].message,
        "invalid theta0 = 2 values: 4 links need one value or exactly 3 values"
    );
}

#[test]
fn help_texts_quote_the_core_tables() {
    // --gap: the coupled model's floor and the b up to which it holds (hydro::min_gap).
    let (_, out, _) = linkfish(&["eig", "--help"]);
    let floor = format!(
        "at least {} for b <= {}",
        linkfish::params::limits::GAP_MIN_COUPLED,
        linkfish::hydro::b_max_at_gap_floor()
    );
    assert!(out.contains(&floor), "{out}");
    // --hydro and --method: every model by its spelling and summary (Hydro::ALL, Method::ALL),
    // in order.
    use linkfish::{params::Hydro, simulate::Method};
    let (_, sim, _) = linkfish(&["simulate", "--help"]);
    let hydro = Hydro::ALL.map(|h| (h.as_str(), h.summary()));
    let method = Method::ALL.map(|m| (m.as_str(), m.summary()));
    for (help, option, models) in [(&out, "hydro", hydro), (&sim, "method", method)] {
        let names: Vec<&str> = models.iter().map(|m| m.0).collect();
        assert!(
            help.contains(&format!("--{option} <{}>", names.join("|"))),
            "{help}"
        );
        let mut at = 0;
        for (name, summary) in models {
            let model = format!("{name} ({summary}");
            at += help[at..]
                .find(&model)
                .unwrap_or_else(|| panic!("{model}: {help}"));
        }
    }
    // snapshot: every view an element shows and every key of its state.
    let (_, out, _) = linkfish(&["snapshot", "--help"]);
    assert!(out.contains(&linkfish::embed::views().join(", ")), "{out}");
    assert!(
        out.contains(&linkfish::embed::keys()[1..].join(", ")),
        "{out}"
    );
}

#[test]
fn every_subcommand_has_help() {
    for sub in ["eig", "intervals", "map", "simulate", "limit"] {
        let (code, out, _) = linkfish(&[sub, "--help"]);
        assert_eq!(code, 0);
        assert!(out.contains("Usage: linkfish"), "{sub}: {out}");
    }
    let (code, out, _) = linkfish(&["--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("simulate"));
}

#[test]
fn bad_input_exits_2_with_one_error_line_and_no_stdout() {
    // Command lines (split at spaces) and what the error line must name.
    let cases = [
        ("eig --links 2 --b 0.2 --k 0.4 --bogus", "--bogus"),
        ("eig --links 0 --b 0.2 --k 0.4", "links"),
        ("eig --links 129 --b 0.2 --k 0.4", "links"),
        ("eig --links two --b 0.2 --k 0.4", "links"),
        ("eig --links 2 --b 0 --k 0.4", "b"),
        ("eig --links 2 --b -0.2 --k 0.4", "b"),
        ("eig --links 2 --b 0.2 --k -1", "k"),
        ("eig --links 2 --b 0.2 --k nan", "NaN"),
        ("eig --links 2 --b 0.2 --k inf", "inf"),
        ("eig --links 3 --b 0.2 --k 0.4,0.5,0.6", "exactly 2 values"),
        ("eig --links 1 --b 0.2 --k 0.4", "no joint"),
        ("eig --links 2 --b 0.2", "k"),
        ("intervals --links 2 --b 0.2 --k-max 0", "k_max"),
        ("map --links 2 --b 0.1:0.3 --k 0:1:3", "LO:HI:COUNT"),
        ("map --links 2 --b 0.3:0.1:3 --k 0:1:3", "b range"),
        ("map --links 2 --b 0.1:0.3:2.5 --k 0:1:3", "b count"),
        ("map --links 2 --b 0.1:1:4096 --k 0:1:4096", "cells"),
        ("map --links 2 --b 0.1:1:3 --k 0:1:3 --format xml", "xml"),
        ("simulate --links 2 --b 0.2 --k 0.4 --t-end 0", "t_end"),
        (
            "simulate --links 2 --b 0.2 --k 0.4 --t-end 1 --samples 1000000000",
            "samples",
        ),
        (
            "simulate --links 2 --b 0.2 --k 0.4 --t-end 1 --theta0 0.1,0.2",
            "theta0",
        ),
        (
            "simulate --links 2 --b 0.2 --k 0.4 --t-end 1 --rtol 1",
            "rtol",
        ),
        (
            "simulate --links 128 --b 0.2 --k 400 --t-end 100000",
            "too costly",
        ),
        (
            "simulate --links 3 --b 0.2 --k 0.8 --t-end 1 --method euler",
            "method",
        ),
        // A coupled added mass too large to assemble (hydro::check_cost) is refused by every
        // command that builds one, before any work.
        (
            "eig --links 32 --b 0.15 --k 1 --hydro coupled --gap 0.1",
            "links",
        ),
        (
            "simulate --links 32 --b 0.15 --k 1 --hydro coupled --gap 0.1 --t-end 0.1",
            "links",
        ),
        (
            "added-mass --links 32 --b 0.15 --hydro coupled --gap 0.1",
            "links",
        ),
        ("map --links 129 --b 0.1:1:4 --k 0:1:4", "[1, 128]"),
        ("map --links 1 --b 0.1:1:4 --k 0:1:4", "at least 2 links"),
        // The worst case of a minute (`map::check_map_cost`): 78 columns of 128 cells at
        // N = 64 pass (not computed here), 79 do not; at N = 128 one column of 1,525 cells.
        (
            "map --links 64 --b 0.1:1:79 --k 0:1:128",
            "too costly: at most 78 columns of 128 cells for 64 links",
        ),
        (
            "map --links 128 --b 0.2:0.2:1 --k 0:1:1525",
            "at most 1524 cells a column for 128 links",
        ),
        ("", "subcommand"),
        ("fly", "fly"),
    ];
    for (line, needle) in cases {
        refused(&words(line), needle);
    }
}

/// `linkfish map` takes N up to `MAX_LINKS` (128) on grids the cost guard accepts: its cells,
/// swept (`map::ColumnSweep`), are those of the dense test in every cell.
#[test]
fn maps_of_128_links_equal_the_dense_map() {
    use linkfish::map::{Axis, stability_map_dense};
    // Across the stable window of b = 0.2 (about [1052, 1594]) and below it at b = 0.5.
    let v = json(&words("map --links 128 --b 0.2:0.5:2 --k 900:1700:5"));
    let b = Axis::b(0.2, 0.5, 2).unwrap();
    let k = Axis::k(900.0, 1700.0, 5).unwrap();
    let dense = stability_map_dense(128, &b, &k).unwrap();
    assert_eq!(v["links"], 128);
    let mut stable = 0;
    for ik in 0..k.count {
        for ib in 0..b.count {
            let (verdict, g) = (dense.verdict[ik * 2 + ib], dense.growth_rate[ik * 2 + ib]);
            assert_eq!(v["verdict"][ik][ib], verdict.as_str(), "b {ib}, k {ik}");
            let swept = v["growth_rate"][ik][ib].as_f64().unwrap();
            // The sweep's growth rates are the dense solve's to its accuracy: its backward
            // error is about dim * eps * s (s the balanced norm of A').
            let s = linkfish::boundary::KLine::new(128, b.value(ib))
                .and_then(|line| line.spectrum(k.value(ik)))
                .unwrap()
                .scale;
            assert!(
                (swept - g).abs() <= 1e-9 * g.abs() + 1e-12 * s,
                "{swept} vs {g}, {s}"
            );
            stable += usize::from(verdict.is_stable());
        }
    }
    // The grid crosses the window: both stable and unstable cells.
    assert!(stable > 0 && stable < 10, "{stable}");
}

#[test]
fn limit_contract() {
    // Exactly the documented fields; the N = 2 and 3 rows are `intervals` with
    // k_max = 2 k_ref(N), divided by k_ref(N).
    let v = json(&["limit", "--b", "0.2", "--n-max", "8"]);
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "b",
            "continuum_intervals",
            "kappa_limit",
            "kappa_limit_error",
            "ladder"
        ]
    );
    assert_eq!(v["b"], 0.2);
    let ladder = v["ladder"].as_array().unwrap();
    let links: Vec<u64> = ladder
        .iter()
        .map(|r| r["links"].as_u64().unwrap())
        .collect();
    assert_eq!(links, [2, 3, 4, 6, 8]);
    for row in &ladder[..2] {
        let n = row["links"].as_u64().unwrap();
        let k_ref = row["k_ref"].as_f64().unwrap();
        let iv = json(&[
            "intervals",
            "--links",
            &n.to_string(),
            "--b",
            "0.2",
            "--k-max",
            &(2.0 * k_ref).to_string(),
        ]);
        let expect: Vec<[f64; 2]> = iv["stable_intervals"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                [
                    p[0].as_f64().unwrap() / k_ref,
                    p[1].as_f64().unwrap() / k_ref,
                ]
            })
            .collect();
        let got: Vec<[f64; 2]> = serde_json::from_value(row["kappa_intervals"].clone()).unwrap();
        // Equal up to serde_json's float parsing, which is not always correctly rounded.
        assert_eq!(got.len(), expect.len(), "N = {n}");
        for (g, e) in got.iter().zip(&expect) {
            for i in 0..2 {
                assert!(
                    (g[i] - e[i]).abs() <= 4.0 * f64::EPSILON * e[i].abs(),
                    "N = {n}: {got:?} {expect:?}"
                );
            }
        }
    }
    let lim: Vec<[f64; 2]> = serde_json::from_value(v["kappa_limit"].clone()).unwrap();
    let err: Vec<[f64; 2]> = serde_json::from_value(v["kappa_limit_error"].clone()).unwrap();
    let cont: Vec<[f64; 2]> = serde_json::from_value(v["continuum_intervals"].clone()).unwrap();
    assert_eq!((lim.len(), err.len(), cont.len()), (1, 1, 1));
    assert!((cont[0][1] - 0.96).abs() < 1e-10, "{cont:?}");
    assert!((lim[0][0] - cont[0][0]).abs() < 5e-3, "{lim:?} {cont:?}");
    for (args, needle) in [
        (&["limit", "--b", "0.2", "--n-max", "7"][..], "n_max"),
        (&["limit", "--b", "0.2", "--n-max", "4096"][..], "n_max"),
        (&["limit", "--b", "0.2", "--n-max", "8.5"][..], "n_max"),
        (&["limit", "--b", "-1"][..], "b"),
        (&["limit", "--b", "nan"][..], "b"),
        (&["limit"][..], "required"),
    ] {
        refused(args, needle);
    }
}

/// `linkfish snapshot`: each view of a state as one SVG file, described by one JSON line; the
/// state is read as the page's URL is, with its messages.
#[test]
fn snapshot_contract() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let state = "n=3&b=0.2&k=0.8&theta0=0.01,-0.02&t=20&kmax=3";
    for view in [
        "map",
        "eigen",
        "animation",
        "energy",
        "snapshots",
        "limit",
        "verdict",
    ] {
        let file = dir.join(format!("{view}.svg"));
        let path = file.to_str().unwrap();
        let v = json(&["snapshot", "--view", view, "--state", state, "--out", path]);
        assert_eq!(v["view"], view);
        assert_eq!(v["file"], path);
        assert!(
            v["state"]
                .as_str()
                .unwrap()
                .starts_with("n=3&b=0.2&k=0.8&theta0=0.01,-0.02")
        );
        let svg = std::fs::read_to_string(&file).unwrap();
        assert_eq!(v["bytes"].as_u64().unwrap() as usize, svg.len());
        assert!(svg.trim_start().starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        if view == "verdict" {
            assert!(svg.contains("stable — N = 3, b = 0.2, k = 0.8"), "{svg}");
        }
        if view == "limit" {
            // k_ref(3) = 1 / (4 sin^2(pi / 6)) = 1, so kappa = k; the current N is marked.
            let summary = v["summary"].as_str().unwrap();
            assert!(summary.contains("kappa = 0.800000"), "{summary}");
            assert!(
                svg.contains("N = 3 (current)") && svg.contains("N = 16"),
                "{svg}"
            );
        }
        if view == "eigen" {
            // The three-link window at b = 0.2 (README: [0.611, 0.96]).
            let summary = v["summary"].as_str().unwrap();
            assert!(summary.contains("[0.6114, 0.9600]"), "{summary}");
        }
    }
    // The state's fluid model is the one computed: the verdict is `eig`'s in that fluid, and
    // the views that compute the decoupled model only refuse another.
    let coupled = "n=3&b=0.2&k=0.8&hydro=coupled&gap=0.1&bmin=0.1";
    let out = dir.join("coupled.svg");
    let v = json(&[
        "snapshot",
        "--view",
        "verdict",
        "--state",
        coupled,
        "--out",
        out.to_str().unwrap(),
    ]);
    let eig = json(&words(
        "eig --links 3 --b 0.2 --k 0.8 --hydro coupled --gap 0.1",
    ));
    let word = eig["verdict"].as_str().unwrap();
    assert!(
        v["summary"].as_str().unwrap().starts_with(word),
        "{v} vs {eig}"
    );
    for (args, needle) in [
        (
            vec!["--view", "map", "--state", coupled],
            "decoupled model only",
        ),
        (
            vec!["--state", "b=-1"],
            "invalid b = -1: must be a finite number in [0.001, 100]",
        ),
        (
            vec!["--view", "chart"],
            "invalid view = 'chart': must be one of map, eigen",
        ),
        (vec!["--state", "n=3&theta0=1,2,3"], "theta0"),
        (vec!["--view", "map", "--state", "n=1"], "at least 2 links"),
    ] {
        let out = dir.join("bad.svg");
        let mut all = vec!["snapshot", "--out", out.to_str().unwrap()];
        all.extend(args.iter());
        refused(&all, needle);
        assert!(!out.exists(), "{args:?}: nothing is written on bad input");
    }
}
