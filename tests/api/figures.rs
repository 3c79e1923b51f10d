//! `linkfish figures`: every file is written, and the data beside each figure shows what the
//! paper (Jing & Kanso, DETC2009-86911) says about it. The figures are generated once, by the
//! binary, into a fresh temporary directory that the last test to finish removes.

use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Every file the command must write.
const FILES: [&str; 21] = [
    "fig2.svg",
    "fig2.csv",
    "fig3.svg",
    "fig3.csv",
    "fig3_boundaries.csv",
    "fig4a.svg",
    "fig4a.csv",
    "fig4b.svg",
    "fig4b.csv",
    "fig5.svg",
    "fig5.csv",
    "fig5_boundaries.csv",
    "fig6a.svg",
    "fig6a.csv",
    "fig6b.svg",
    "fig6b.csv",
    "table1.md",
    "limit.svg",
    "limit.csv",
    "limit_ladder.csv",
    "table2.md",
];

/// Tests in this file that read the generated directory (the last one removes it).
const READERS: usize = 8;
static FINISHED: AtomicUsize = AtomicUsize::new(0);

struct Generated {
    dir: PathBuf,
    stdout: String,
}

fn generated() -> &'static Generated {
    static GENERATED: OnceLock<Generated> = OnceLock::new();
    GENERATED.get_or_init(|| {
        // Kept past the static's life; the last reader removes it.
        let dir = tempfile::Builder::new()
            .prefix("linkfish-figures-")
            .tempdir()
            .expect("a temporary directory")
            .keep();
        let out = Command::new(env!("CARGO_BIN_EXE_linkfish"))
            .args(["figures", "--out"])
            .arg(&dir)
            .output()
            .expect("runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "linkfish figures failed: {stderr}");
        assert!(stderr.is_empty(), "unexpected stderr: {stderr}");
        Generated {
            dir,
            stdout: String::from_utf8(out.stdout).expect("utf-8"),
        }
    })
}

/// Counts a finished reader; the last one removes the directory (also when a test failed).
struct Reader;

impl Drop for Reader {
    fn drop(&mut self) {
        if FINISHED.fetch_add(1, Ordering::SeqCst) + 1 == READERS
            && let Some(g) = GENERATED_DIR.get()
        {
            let _ = std::fs::remove_dir_all(g);
        }
    }
}

static GENERATED_DIR: OnceLock<PathBuf> = OnceLock::new();

/// The generated directory, for one reader test.
fn dir() -> (Reader, &'static Path) {
    let reader = Reader;
    let g = generated();
    let _ = GENERATED_DIR.set(g.dir.clone());
    (reader, &g.dir)
}

/// A CSV file: header names and rows of fields.
struct Csv {
    columns: HashMap<String, usize>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(dir: &Path, name: &str) -> Csv {
        let text =
            std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut lines = text.lines();
        let header = lines.next().unwrap_or_else(|| panic!("{name} is empty"));
        let columns: HashMap<String, usize> = header
            .split(',')
            .enumerate()
            .map(|(i, c)| (c.to_string(), i))
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), columns.len(), "{name} row {}: {r:?}", i + 2);
        }
        assert!(!rows.is_empty(), "{name} has no rows");
        Csv { columns, rows }
    }

    fn col(&self, name: &str) -> usize {
        *self
            .columns
            .get(name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.columns.keys()))
    }

    fn num(&self, row: usize, name: &str) -> f64 {
        let s = &self.rows[row][self.col(name)];
        s.parse()
            .unwrap_or_else(|_| panic!("{name} = '{s}' is not a number"))
    }

    fn text(&self, row: usize, name: &str) -> &str {
        &self.rows[row][self.col(name)]
    }
}

#[test]
fn every_file_is_written_and_listed() {
    let (_r, dir) = dir();
    for name in FILES {
        let path = dir.join(name);
        let len = std::fs::metadata(&path)
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .len();
        assert!(len > 0, "{name} is empty");
        let text = std::fs::read_to_string(&path).unwrap();
        if name.ends_with(".svg") {
            assert!(
                text.trim_start().starts_with("<svg") && text.trim_end().ends_with("</svg>"),
                "{name} is not an SVG document"
            );
            assert!(text.contains("<text"), "{name} has no text (labels)");
        }
    }
    // Each figure's data sits beside it under the same base name.
    for name in FILES.iter().filter(|n| n.ends_with(".svg")) {
        let csv = name.replace(".svg", ".csv");
        assert!(FILES.contains(&csv.as_str()), "{name} has no {csv}");
    }
    let listed: Value = serde_json::from_str(&generated().stdout).expect("stdout is JSON");
    let listed = listed.as_array().expect("a JSON list");
    let names: Vec<&str> = listed.iter().map(|f| f["file"].as_str().unwrap()).collect();
    assert_eq!(names, FILES, "listed files");
    for f in listed {
        let name = f["file"].as_str().unwrap();
        let len = std::fs::metadata(dir.join(name)).unwrap().len();
        assert_eq!(f["bytes"].as_u64(), Some(len), "{name}: bytes");
        assert!(
            !f["summary"].as_str().unwrap().is_empty(),
            "{name}: summary"
        );
    }
}

#[test]
fn figure_2_has_a_stable_window_around_k_0_4_only() {
    let (_r, dir) = dir();
    let csv = Csv::read(dir, "fig2.csv");
    let n = csv.rows.len();
    assert!(n >= 200, "only {n} k values");
    let res = ["re1", "re2", "re3", "re4"];
    let k: Vec<f64> = (0..n).map(|i| csv.num(i, "k")).collect();
    assert!(
        k[0] <= 0.02 && k[n - 1] >= 0.99,
        "k from {} to {}",
        k[0],
        k[n - 1]
    );
    let max_re: Vec<f64> = (0..n)
        .map(|i| res.iter().map(|c| csv.num(i, c)).fold(f64::MIN, f64::max))
        .collect();
    let at = |kv: f64| {
        (0..n)
            .min_by(|&a, &b| (k[a] - kv).abs().total_cmp(&(k[b] - kv).abs()))
            .unwrap()
    };
    // The window of zero real parts containing k = 0.4.
    let i4 = at(0.4);
    assert_eq!(max_re[i4], 0.0, "Re at k = {}", k[i4]);
    let (mut lo, mut hi) = (i4, i4);
    while lo > 0 && max_re[lo - 1] == 0.0 {
        lo -= 1;
    }
    while hi + 1 < n && max_re[hi + 1] == 0.0 {
        hi += 1;
    }
    assert!(
        k[lo] > 0.2 && k[hi] < 0.6 && hi - lo >= 10,
        "window of zero real parts: k in [{}, {}]",
        k[lo],
        k[hi]
    );
    for (i, v) in max_re.iter().enumerate() {
        assert_eq!(
            *v == 0.0,
            csv.text(i, "verdict") == "stable",
            "k = {}: verdict {} but max Re {v}",
            k[i],
            csv.text(i, "verdict")
        );
    }
    for kv in [0.2, 0.6] {
        let i = at(kv);
        assert!(max_re[i] > 1e-3, "k = {}: max Re {}", k[i], max_re[i]);
    }
    // The spectrum is symmetric: real parts sum to zero.
    for (i, kv) in k.iter().enumerate() {
        let sum: f64 = res.iter().map(|c| csv.num(i, c)).sum();
        assert!(sum.abs() < 1e-9, "k = {kv}: real parts sum to {sum}");
    }
}

/// Stable cells of a map CSV on its grid: (b values, k values, stable[ik][ib]).
fn stable_grid(csv: &Csv) -> (Vec<f64>, Vec<f64>, Vec<Vec<bool>>) {
    let mut bs: Vec<f64> = (0..csv.rows.len()).map(|i| csv.num(i, "b")).collect();
    let mut ks: Vec<f64> = (0..csv.rows.len()).map(|i| csv.num(i, "k")).collect();
    for v in [&mut bs, &mut ks] {
        v.sort_by(f64::total_cmp);
        v.dedup();
    }
    assert_eq!(bs.len() * ks.len(), csv.rows.len(), "not a full grid");
    let mut stable = vec![vec![false; bs.len()]; ks.len()];
    for i in 0..csv.rows.len() {
        let ib = bs
            .binary_search_by(|x| x.total_cmp(&csv.num(i, "b")))
            .unwrap();
        let ik = ks
            .binary_search_by(|x| x.total_cmp(&csv.num(i, "k")))
            .unwrap();
        let v = csv.text(i, "verdict");
        assert!(
            ["stable", "divergence", "flutter"].contains(&v),
            "verdict {v}"
        );
        let g = csv.num(i, "growth_rate");
        assert_eq!(
            v == "stable",
            g == 0.0,
            "b, k = {}, {}: {v} with growth {g}",
            bs[ib],
            ks[ik]
        );
        stable[ik][ib] = v == "stable";
    }
    (bs, ks, stable)
}

/// 4-connected components of stable cells, as lists of (ib, ik).
fn components(stable: &[Vec<bool>]) -> Vec<Vec<(usize, usize)>> {
    let (nk, nb) = (stable.len(), stable[0].len());
    let mut seen = vec![vec![false; nb]; nk];
    let mut comps = Vec::new();
    for ik in 0..nk {
        for ib in 0..nb {
            if seen[ik][ib] || !stable[ik][ib] {
                continue;
            }
            seen[ik][ib] = true;
            let mut stack = vec![(ib, ik)];
            let mut comp = Vec::new();
            while let Some((x, y)) = stack.pop() {
                comp.push((x, y));
                let next = [
                    (x + 1, y),
                    (x, y + 1),
                    (x.wrapping_sub(1), y),
                    (x, y.wrapping_sub(1)),
                ];
                for (nx, ny) in next {
                    if nx < nb && ny < nk && !seen[ny][nx] && stable[ny][nx] {
                        seen[ny][nx] = true;
                        stack.push((nx, ny));
                    }
                }
            }
            comps.push(comp);
        }
    }
    comps
}

#[test]
fn maps_are_stable_at_the_papers_stiffness_with_two_separate_regions() {
    let (_r, dir) = dir();
    for (name, k_stable, k_max) in [("fig3.csv", 0.4, 2.0), ("fig5.csv", 0.8, 3.0)] {
        let csv = Csv::read(dir, name);
        let (bs, ks, stable) = stable_grid(&csv);
        assert!(bs[0] < 0.05 && bs[bs.len() - 1] > 1.4, "{name}: b range");
        assert!(
            ks[0] < 0.05 && ks[ks.len() - 1] > 0.9 * k_max,
            "{name}: k range"
        );
        let nearest = |v: &[f64], x: f64| {
            (0..v.len())
                .min_by(|&a, &b| (v[a] - x).abs().total_cmp(&(v[b] - x).abs()))
                .unwrap()
        };
        let (ib, ik) = (nearest(&bs, 0.2), nearest(&ks, k_stable));
        assert!(
            stable[ik][ib],
            "{name}: cell ({}, {}) is not stable",
            bs[ib], ks[ik]
        );
        let comps = components(&stable);
        let big: Vec<_> = comps.iter().filter(|c| c.len() >= 5).collect();
        let sizes: Vec<usize> = comps.iter().map(Vec::len).collect();
        assert_eq!(big.len(), 2, "{name}: stable components {sizes:?}");
        let slender = big
            .iter()
            .filter(|c| c.iter().all(|&(ib, _)| bs[ib] < 1.0))
            .count();
        let bluff = big
            .iter()
            .filter(|c| c.iter().all(|&(ib, _)| bs[ib] > 1.0))
            .count();
        assert_eq!((slender, bluff), (1, 1), "{name}: regions {sizes:?}");
        // Both kinds of instability appear.
        for v in ["divergence", "flutter"] {
            assert!(
                (0..csv.rows.len()).any(|i| csv.text(i, "verdict") == v),
                "{name}: no {v} cell"
            );
        }
    }
}

/// Area and mean k of the stable region for b < 1 from a boundary CSV (midpoint sums over its
/// equally spaced b values), and the interval nearest b = 0.2.
fn slender_region(dir: &Path, name: &str) -> (f64, f64, [f64; 2]) {
    let csv = Csv::read(dir, name);
    let mut bs: Vec<f64> = (0..csv.rows.len()).map(|i| csv.num(i, "b")).collect();
    bs.dedup();
    let db = bs
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    assert!(db > 0.0 && db < 0.02, "{name}: b spacing {db}");
    let (mut area, mut moment) = (0.0, 0.0);
    let mut near = (f64::INFINITY, [0.0, 0.0]);
    for i in 0..csv.rows.len() {
        let (b, lo, hi) = (csv.num(i, "b"), csv.num(i, "lo"), csv.num(i, "hi"));
        assert!(lo < hi, "{name}: b = {b}: [{lo}, {hi}]");
        if b < 1.0 {
            area += (hi - lo) * db;
            moment += 0.5 * (hi * hi - lo * lo) * db;
        }
        if (b - 0.2).abs() < near.0 {
            near = ((b - 0.2).abs(), [lo, hi]);
        }
    }
    (area, moment / area, near.1)
}

/// The areas in Table 1, rows in order.
fn table_areas(dir: &Path) -> Vec<(String, String, f64)> {
    let text = std::fs::read_to_string(dir.join("table1.md")).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with('|')).collect();
    assert!(lines.len() >= 5, "table1.md: {text}");
    let header: Vec<&str> = lines[0].split('|').map(str::trim).collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.starts_with(name))
            .unwrap_or_else(|| panic!("no column '{name}' in {header:?}"))
    };
    let (can, area) = (col("Steady swimming can be stable"), col("Area"));
    lines[2..]
        .iter()
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            (
                cells[1].to_string(),
                cells[can].to_string(),
                cells[area]
                    .parse()
                    .unwrap_or_else(|_| panic!("area in {l}")),
            )
        })
        .collect()
}

#[test]
fn three_link_region_for_b_below_1_is_larger_and_at_larger_k() {
    let (_r, dir) = dir();
    let (a2, k2, iv2) = slender_region(dir, "fig3_boundaries.csv");
    let (a3, k3, iv3) = slender_region(dir, "fig5_boundaries.csv");
    assert!(
        a2 > 0.05 && a3 > 1.2 * a2,
        "areas {a2} (N = 2), {a3} (N = 3)"
    );
    assert!(k3 > 1.5 * k2, "mean k {k2} (N = 2), {k3} (N = 3)");
    assert!(
        iv2[0] < 0.4 && 0.4 < iv2[1] && iv2[1] < 0.6,
        "N = 2 at b = 0.2: {iv2:?}"
    );
    assert!(
        iv3[0] < 0.8 && 0.8 < iv3[1] && iv3[1] < 1.2,
        "N = 3 at b = 0.2: {iv3:?}"
    );
    assert!(iv3[0] > iv2[0] && iv3[1] > iv2[1], "{iv2:?} vs {iv3:?}");

    let rows = table_areas(dir);
    assert_eq!(rows.len(), 3, "{rows:?}");
    assert!(
        rows[0].0.contains("Rigid") && rows[0].1 == "no" && rows[0].2 == 0.0,
        "{rows:?}"
    );
    assert!(rows[1].0.contains("Two") && rows[1].1 == "yes", "{rows:?}");
    assert!(
        rows[2].0.contains("Three") && rows[2].1 == "yes",
        "{rows:?}"
    );
    assert!(rows[2].2 > 1.2 * rows[1].2, "table areas {rows:?}");
    // The table and the boundary curves agree (different b grids, same intervals).
    for (table, curves) in [(rows[1].2, a2), (rows[2].2, a3)] {
        assert!(
            (table - curves).abs() < 0.03 * table,
            "table area {table} vs boundary CSV {curves}"
        );
    }
}

/// `(max - min) / first` of each `ke_k*` column of a kinetic-energy CSV, by k.
fn ke_variation(dir: &Path, name: &str) -> Vec<(f64, f64)> {
    let csv = Csv::read(dir, name);
    let mut cols: Vec<(f64, usize)> = csv
        .columns
        .iter()
        .filter_map(|(c, &i)| c.strip_prefix("ke_k").map(|k| (k.parse().unwrap(), i)))
        .collect();
    cols.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(cols.len(), 3, "{name}: columns {:?}", csv.columns.keys());
    cols.iter()
        .map(|&(k, i)| {
            let v: Vec<f64> = csv.rows.iter().map(|r| r[i].parse().unwrap()).collect();
            let (lo, hi) = v
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            (k, (hi - lo) / v[0])
        })
        .collect()
}

#[test]
fn kinetic_energy_varies_little_only_at_the_stable_stiffness() {
    let (_r, dir) = dir();
    // (file, last time, stable bound, unstable bound)
    for (name, t_end, small, large) in [
        ("fig4a.csv", 50.0, 1e-3, 0.05),
        ("fig6a.csv", 100.0, 0.03, 0.05),
    ] {
        let csv = Csv::read(dir, name);
        let last = csv.num(csv.rows.len() - 1, "t");
        assert_eq!((csv.num(0, "t"), last), (0.0, t_end), "{name}: time span");
        let v = ke_variation(dir, name);
        let (low, mid, high) = (v[0].1, v[1].1, v[2].1);
        assert!(
            mid < small,
            "{name}: the stable run k = {} varies by {mid}",
            v[1].0
        );
        assert!(
            low > large && high > large,
            "{name}: the unstable runs vary by {low} (k = {}) and {high} (k = {})",
            v[0].0,
            v[2].0
        );
        assert!(low > 4.0 * mid && high > 4.0 * mid, "{name}: {v:?}");
    }
}

#[test]
fn snapshots_show_the_body_at_four_times() {
    let (_r, dir) = dir();
    for (name, links, t_end, stable_k) in
        [("fig4b.csv", 2, 50.0, 0.4), ("fig6b.csv", 3, 100.0, 0.8)]
    {
        let csv = Csv::read(dir, name);
        assert_eq!(csv.rows.len(), 3 * 4 * links, "{name}: rows");
        let mut times: Vec<f64> = (0..csv.rows.len()).map(|i| csv.num(i, "t")).collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        let expected = [0.0, t_end / 3.0, 2.0 * t_end / 3.0, t_end];
        assert_eq!(times.len(), 4, "{name}: times {times:?}");
        for (t, e) in times.iter().zip(expected) {
            assert!((t - e).abs() < 1e-9, "{name}: times {times:?}");
        }
        // Rows come per (k, t) in link order: neighbouring centres are 2a = 2 apart (hinged
        // tip to tail), and the stable run stays nearly straight.
        assert_eq!(
            (0..csv.rows.len())
                .filter(|&i| csv.num(i, "k") == stable_k)
                .count(),
            4 * links,
            "{name}: rows of the stable run k = {stable_k}"
        );
        for chunk in (0..csv.rows.len()).collect::<Vec<_>>().chunks(links) {
            let p: Vec<[f64; 3]> = chunk
                .iter()
                .map(|&i| [csv.num(i, "x"), csv.num(i, "y"), csv.num(i, "heading")])
                .collect();
            let k = csv.num(chunk[0], "k");
            for w in p.windows(2) {
                let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                assert!(d <= 2.0 + 1e-9 && d > 1.0, "{name}: centres {d} apart");
                if k == stable_k {
                    let bend = (w[1][2] - w[0][2]).abs();
                    assert!(bend < 0.1, "{name}: stable run bent by {bend}");
                }
            }
        }
        let svg = std::fs::read_to_string(dir.join(name.replace(".csv", ".svg"))).unwrap();
        let outlines = svg.matches("<polygon").count();
        assert!(
            outlines >= 3 * 4 * links,
            "{name}: {outlines} link outlines drawn"
        );
    }
}

#[test]
fn an_unusable_output_directory_is_refused() {
    let (_r, dir) = dir();
    // A regular file where the directory should be.
    let file = dir.join("table1.md");
    let out = Command::new(env!("CARGO_BIN_EXE_linkfish"))
        .args(["figures", "--out"])
        .arg(file.join("sub"))
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: out:"), "{err}");
}

#[test]
fn limit_figures_show_the_region_and_its_limit() {
    // The beam's upper end is the static buckling load 1 - b^2 at every b; at b near 0.2 the
    // chains' lower ends rise with N towards the beam's (N <= 32 in the figure).
    // (At the smallest b the beam also has a narrow second window below the third buckling
    // load, (1 - b^2)/9: the upper end of its last interval is the first load.)
    let (_r, dir) = dir();
    let csv = Csv::read(dir, "limit.csv");
    let mut beam_top: Vec<(f64, f64)> = Vec::new();
    let mut near: Vec<(usize, f64)> = Vec::new();
    let mut beam_low = f64::NAN;
    for row in 0..csv.rows.len() {
        let b = csv.num(row, "b");
        let links = csv.text(row, "links");
        if links == "inf" {
            let hi = csv.num(row, "kappa_hi");
            match beam_top.last_mut() {
                Some(last) if last.0 == b => last.1 = last.1.max(hi),
                _ => beam_top.push((b, hi)),
            }
            if (b - 0.2).abs() < 0.006 {
                beam_low = csv.num(row, "kappa_lo");
            }
        } else if (b - 0.2).abs() < 1e-9 {
            near.push((links.parse().unwrap(), csv.num(row, "kappa_lo")));
        }
    }
    assert!(beam_top.len() > 50, "{}", beam_top.len());
    for (b, hi) in &beam_top {
        assert!((hi - (1.0 - b * b)).abs() < 1e-9, "b = {b}: {hi}");
    }
    near.sort_by_key(|p| p.0);
    assert_eq!(
        near.iter().map(|p| p.0).collect::<Vec<_>>(),
        [2, 3, 4, 8, 16, 32]
    );
    assert!(near.windows(2).all(|w| w[1].1 > w[0].1), "{near:?}");
    assert!(
        (near.last().unwrap().1 - beam_low).abs() < 2e-3,
        "{near:?} vs {beam_low}"
    );
    let table = std::fs::read_to_string(dir.join("table2.md")).unwrap();
    for needle in [
        "## b = 0.2",
        "Where the region closes",
        "beam model",
        "| 64 |",
    ] {
        assert!(table.contains(needle), "table2.md lacks {needle}");
    }
}
