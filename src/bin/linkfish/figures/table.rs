//! Table 1: the summary of stability for the rigid ellipse, two and three links.

use super::*;
use linkfish::paper::TABLE_B_POINTS;

pub(crate) fn table_1(out: &mut Output, regions: &[Region]) -> Result<(), Failure> {
    // Rigid ellipse first (N = 1: no joint, so k plays no part), then the two maps' bodies.
    let mut rows = vec![(1, 2.0)];
    rows.extend(regions.iter().map(|r| (r.links, r.k_max)));
    let bmin = linkfish::params::limits::B_MIN;
    let mut md = String::from(
        "# Table 1: summary of stability (recomputed by `linkfish figures`)\n\n\
         | Model | Steady swimming can be stable for b < 1 | Stable k at b = 0.2 | \
         Area of the stable region for b < 1 | Mean k over that region | \
         Stable at b = 1.2 |\n|---|---|---|---|---|---|\n",
    );
    let mut summary = Vec::new();
    for &(links, k_max) in &rows {
        let stats = paper::region_stats(links, k_max, TABLE_B_POINTS)?;
        let area = stats.area;
        let can = stats.can_be_stable;
        let at = boundary::stable_intervals(links, PAPER_B, k_max)?;
        let bluff = boundary::stable_intervals(links, 1.2, k_max)?;
        let joint = links > 1;
        let model = match links {
            1 => "Rigid ellipse (N = 1)".to_string(),
            2 => "Two links (N = 2)".to_string(),
            3 => "Three links (N = 3)".to_string(),
            n => format!("{n} links"),
        };
        let at_text = match (joint, at.is_empty()) {
            (true, _) => intervals_text(&at, 4),
            (false, true) => "none (unstable; no joint)".into(),
            (false, false) => "stable (no joint)".into(),
        };
        let bluff_text = match (joint, bluff.as_slice()) {
            (false, []) => "no".to_string(),
            (false, _) => "yes (no joint)".to_string(),
            (true, [[lo, hi]]) if *lo == 0.0 && *hi == k_max => {
                format!("yes, every k in (0, {k_max}]")
            }
            (true, _) => intervals_text(&bluff, 4),
        };
        let mean_k = stats
            .mean_k
            .map_or_else(|| "-".into(), |m| format!("{m:.3}"));
        let _ = writeln!(
            md,
            "| {model} | {} | {at_text} | {area:.4} | {mean_k} | {bluff_text} |",
            if can { "yes" } else { "no" },
        );
        summary.push(format!(
            "N = {links}: area {area:.4}, mean k {mean_k}, stable k at b = 0.2: {}",
            intervals_text(&at, 4)
        ));
    }
    let _ = write!(
        md,
        "\nStable intervals of uniform k in (0, k_max] (k_max = 2 for N = 1 and 2, 3 for \
         N = 3) come from `linkfish::boundary::stable_intervals` ({} scan points, ends located \
         by root-finding). The area is the trapezoidal integral of the total width of the stable \
         intervals over {TABLE_B_POINTS} equally spaced b from {bmin} to {}; the mean k is the \
         k-centroid of that region. Windows narrower than the scan spacing (the region's tip, \
         b near 0.8) are found by a search of the dips of the growth rate.\n",
        boundary::SCAN_POINTS,
        1.0 - bmin
    );
    out.write("table1.md", &md, summary.join("; "))
}
