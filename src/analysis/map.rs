//! Stability maps over a `(b, k)` grid (paper Figs. 3 and 5) and the boundary curves that
//! give them crisp edges.
//!
//! A map is computed column by column (one `b` each). For N = 2 and N = 3 the structure of the
//! spectrum gives a closed form ([`PolynomialColumn`], in [`crate::analysis::closed_form`]): a
//! cell costs a few dozen flops.
//!
//! Longer chains are swept by [`ColumnSweep`]: one
//! [`StiffnessFamily`](crate::linearize::StiffnessFamily) per column (`A(k)` is affine in `k`),
//! dense eigen-solves at anchor cells, and between two anchors whose spectra
//! match one to one the cells are inferred (stable, or the growth rate of the unstable
//! eigenvalues refined by inverse iteration), so that only a fraction of the cells needs an
//! eigen-solve while every verdict stays the dense test's. [`stability_map_dense`] is the
//! per-cell reference.
//!
//! Boundary curves are the ends of the stable intervals of [`crate::boundary`] as functions of
//! `b`, located by root-finding rather than read off the grid.

use crate::boundary::KLine;
use crate::error::{Error, Result};
use crate::params::Model;
use crate::params::{check_count, check_range, limits};
use crate::pencil::AffinePencil;
use crate::stability;
use crate::stability::Verdict;
use nalgebra::{Complex, DVector};

use crate::analysis::closed_form::closed_form_map;
pub use crate::analysis::closed_form::{
    CUBIC_NEWTON_MAX_ITERATIONS, POLYNOMIAL_TOLERANCE_FACTOR, PolynomialColumn,
};

/// An equally spaced axis `lo, ..., hi` with `count` points (`count = 1` means just `lo`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values.
    pub count: usize,
}

impl Axis {
    /// A validated axis named `name` whose values must lie in `[min, max]`.
    pub fn new(name: &str, lo: f64, hi: f64, count: usize, min: f64, max: f64) -> Result<Self> {
        check_range(&format!("{name} lower end"), lo, min, max)?;
        check_range(&format!("{name} upper end"), hi, min, max)?;
        check_count(&format!("{name} count"), count, 1, limits::GRID_AXIS_MAX)?;
        if (count > 1 && lo >= hi) || lo > hi {
            return Err(Error::input(
                format!("{name} range"),
                format!("{lo}:{hi}:{count}"),
                "needs lower end < upper end (or equal ends with count 1)",
            ));
        }
        Ok(Axis { lo, hi, count })
    }

    /// An axis of aspect ratios, within `[B_MIN, B_MAX]`.
    pub fn b(lo: f64, hi: f64, count: usize) -> Result<Self> {
        Axis::new("b", lo, hi, count, limits::B_MIN, limits::B_MAX)
    }

    /// An axis of stiffnesses, within `[0, K_MAX]`.
    pub fn k(lo: f64, hi: f64, count: usize) -> Result<Self> {
        Axis::new("k", lo, hi, count, 0.0, limits::K_MAX)
    }

    /// The centres of `count` equal cells over `range` (`lo + (i + 1/2) h`, `h = (hi - lo) /
    /// count`), as aspect ratios: the axis of a map drawn as cells, whose range ends (the
    /// circle `b = 1` on an even grid to 2, say) are cell edges, never centres.
    pub fn b_cells(range: [f64; 2], count: usize) -> Result<Self> {
        let [lo, hi] = cell_centres(range, count);
        Axis::b(lo, hi, count)
    }

    /// The centres of `count` equal cells over `range`, as stiffnesses (so `k = 0`, where
    /// every chain is marginal, is a cell edge): the map's rows and the eigenvalue sweep's `k`.
    pub fn k_cells(range: [f64; 2], count: usize) -> Result<Self> {
        let [lo, hi] = cell_centres(range, count);
        Axis::k(lo, hi, count)
    }

    /// The `i`-th value.
    pub fn value(&self, i: usize) -> f64 {
        if self.count == 1 {
            self.lo
        } else {
            self.lo + (self.hi - self.lo) * i as f64 / (self.count - 1) as f64
        }
    }

    /// All values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.count).map(|i| self.value(i)).collect()
    }
}

/// The first and last of the centres of `count` equal cells over `range`.
fn cell_centres(range: [f64; 2], count: usize) -> [f64; 2] {
    let h = (range[1] - range[0]) / count.max(1) as f64;
    [range[0] + 0.5 * h, range[1] - 0.5 * h]
}

/// A stability map: growth rate and verdict on a grid, one row per `k` value.
#[derive(Debug, Clone)]
pub struct StabilityMap {
    /// The `b` values (columns).
    pub b: Vec<f64>,
    /// The `k` values (rows).
    pub k: Vec<f64>,
    /// Growth rates, row-major: `growth_rate[ik * b.len() + ib]`.
    pub growth_rate: Vec<f64>,
    /// Verdicts, same layout.
    pub verdict: Vec<Verdict>,
}

/// Checks the total size of a grid against [`limits::GRID_CELLS_MAX`].
pub fn check_cells(b: &Axis, k: &Axis) -> Result<()> {
    let cells = b.count.saturating_mul(k.count);
    if cells > limits::GRID_CELLS_MAX {
        return Err(Error::input(
            "grid size",
            format!("{} x {} = {cells} cells", b.count, k.count),
            format!("at most {} cells", limits::GRID_CELLS_MAX),
        ));
    }
    Ok(())
}

/// Largest accepted cost of one request, in dense eigen-solves times [`dense_solve_cost`]:
/// about a minute of native computation (one thread, release build). One unit of
/// [`dense_solve_cost`] takes at most ~1e-8 s: one dense eigen-solve of a map cell
/// (`KLine::judge`, and `KLine::spectrum` as the sweep's anchors take it) measured at
/// N = 4, 8, 16, 32, 64, 128 in 6.3 us, 22 us, 94 us, 0.48 ms, 2.6-3.7 ms and 17.8-18.4 ms,
/// i.e. 0.67e-8 to 1.1e-8 s per unit (RELIABILITY.md section 3, `cargo run --release --example
/// cost_guard`). Maps of N <= 3 use the closed form and are bounded by
/// [`limits::GRID_CELLS_MAX`] alone.
pub const EIGEN_COST_BUDGET: f64 = 6e9;

/// The cost of one dense eigen-solve of `links` links in the units of [`EIGEN_COST_BUDGET`]:
/// `N^2 (N + 32)`. The Hessenberg reduction and QR iteration of the reduced `2N x 2N` matrix
/// cost `O(N^3)`; forming it and judging its spectrum add `O(N^2)` work that still weighs at
/// N = 64 (the measured time per `N^3` falls from 2.3e-8 s at N = 16 to 0.85e-8 s at N = 128,
/// per unit of `N^2 (N + 32)` it stays within 0.67e-8 to 1.1e-8 s from N = 4 to 128).
pub fn dense_solve_cost(links: usize) -> f64 {
    let n = links as f64;
    n * n * (n + 32.0)
}

/// Eigen-solves per interval search (scan points plus root-finding), for cost estimates: the
/// CPU time of one search is that of ~310 dense eigen-solves at N = 64 and ~250 at N = 128
/// (b = 0.2, `k_max = 2 k_ref(N)`, measured), so one per scan point leaves a margin.
pub const SOLVES_PER_INTERVAL_SEARCH: f64 = crate::boundary::SCAN_POINTS as f64;

/// Refuses up front a request of `solves` eigen-solves of `links` links that would exceed
/// [`EIGEN_COST_BUDGET`]; `what` names it in the message.
pub fn check_cost(what: &str, links: usize, solves: f64) -> Result<()> {
    let unit = dense_solve_cost(links);
    if solves * unit > EIGEN_COST_BUDGET {
        let max = (EIGEN_COST_BUDGET / unit).floor();
        return Err(Error::input(
            what,
            format!("{solves:.0} eigen-solves for {links} links"),
            format!("too costly: at most {max:.0} for {links} links (reduce the grid or N)"),
        ));
    }
    Ok(())
}

/// Dense eigen-solves that [`check_map_cost`] counts for each cell of a map of N >= 4 links:
/// its worst case, not its typical one.
///
/// [`ColumnSweep`] solves only a fraction of the cells densely on large grids (8-17 % at
/// N = 64; measured at 0.08-0.6 times the cost of every cell dense on 32 x 32 to 129 x 128
/// grids, N = 16 to 64), but its worst case is not below every cell dense: a column of one or
/// two rows is all anchors, a column whose every gap fails is bisected down to adjacent dense
/// cells, and a cell may first be refined in inferences and walks that fail (each refinement
/// one or two factorisations of the `N x N` quadratic pencil with up to eight solves, ~1/13
/// to 1/6 of a dense solve at N = 64; an inference refines up to [`MAX_TRACKED`] +
/// 2 [`MAX_VERIFIED_GAPS`] eigenvalues per cell, a walk up to [`MAX_TRACKED`] +
/// [`MAX_AXIS_TRACKED`], so a walked cell alone can cost more than a dense solve, and a gap
/// re-tried after each walk step re-refines its cells: no small constant bounds that a
/// priori). So the guard counts every cell as dense plus a margin, with the constants
/// measured: on grids chosen to defeat the sweep (1 to 33 rows, every cell unstable below the
/// stable windows or over the page's `k` range; N = 16, 32, 64) a map took at most 2.2 dense
/// solves (`KLine::judge`) per cell on one row (its column's setup included), 1.3 on five rows,
/// 1.1 on nine and 0.66 on 17; `MAP_SOLVES_PER_CELL` per cell and [`MAP_SOLVES_PER_COLUMN`]
/// per column exceed every one of those figures by 1.4 times or more. With other work on the
/// machine (load 7-8 on its 2 cores; the dense solve timed as the best of three, the maps
/// once) the same grids measured up to 2.7 on one row, 1.6 on five and 1.1 on nine at
/// N = 64, which the count still exceeds by 1.17 times or more.
pub const MAP_SOLVES_PER_CELL: f64 = 1.5;

/// Dense eigen-solves that [`check_map_cost`] counts for each column of a map of N >= 4
/// links: the column's linearisation (`KLine::new`, measured at 0.6-1.1 dense solves for
/// N = 4 to 128) and the certificates of its energy (a few Cholesky factorisations).
pub const MAP_SOLVES_PER_COLUMN: f64 = 2.0;

/// Checks the cost of a map of `links` links on the given grid: its cells against
/// [`limits::GRID_CELLS_MAX`] and, for N >= 4, the worst case of its sweep,
/// `cells * `[`MAP_SOLVES_PER_CELL`]` + columns * `[`MAP_SOLVES_PER_COLUMN`] dense
/// eigen-solves, against [`EIGEN_COST_BUDGET`] (at N = 64, 128 rows: 78 columns; the page
/// asks for one column per call).
pub fn check_map_cost(links: usize, b: &Axis, k: &Axis) -> Result<()> {
    check_cells(b, k)?;
    if links <= 3 {
        return Ok(());
    }
    let cells = b.count * k.count;
    let solves = cells as f64 * MAP_SOLVES_PER_CELL + b.count as f64 * MAP_SOLVES_PER_COLUMN;
    let unit = dense_solve_cost(links);
    if solves * unit > EIGEN_COST_BUDGET {
        let affordable = EIGEN_COST_BUDGET / unit;
        let per_column = k.count as f64 * MAP_SOLVES_PER_CELL + MAP_SOLVES_PER_COLUMN;
        let columns = (affordable / per_column).floor();
        let at_most = if columns >= 1.0 {
            format!("at most {columns:.0} columns of {} cells", k.count)
        } else {
            let rows = ((affordable - MAP_SOLVES_PER_COLUMN) / MAP_SOLVES_PER_CELL).floor();
            format!("at most {rows:.0} cells a column")
        };
        return Err(Error::input(
            "grid size",
            format!(
                "{} x {} = {cells} cells for {links} links",
                b.count, k.count
            ),
            format!("too costly: {at_most} for {links} links (reduce the grid or N)"),
        ));
    }
    Ok(())
}

/// Checks the cost of the fluid model of a request that linearises `links` links once at each
/// `b` of `b_values` (a map's or boundary curves' columns, the steps of a bisection in `b`):
/// for the coupled added mass, the sum of its expansions ([`crate::hydro::expansion_cost`])
/// against [`EIGEN_COST_BUDGET`]; `what` names the input in the message. Each expansion alone
/// is checked when the model is built ([`crate::hydro::check_cost`]); the decoupled model costs
/// nothing here.
pub fn check_fluid_cost(
    what: &str,
    links: usize,
    fluid: crate::params::Fluid,
    b_values: impl IntoIterator<Item = f64>,
) -> Result<()> {
    if fluid.hydro != crate::params::Hydro::Coupled {
        return Ok(());
    }
    // A `b` outside the coupled model's range is refused, with its own message, when the
    // model is built.
    let coupled = crate::hydro::B_MIN_COUPLED..=crate::hydro::B_MAX_COUPLED;
    let (mut count, mut cost) = (0usize, 0.0);
    for b in b_values.into_iter().filter(|b| coupled.contains(b)) {
        count += 1;
        cost += crate::hydro::expansion_cost(links, b, fluid.gap);
    }
    if cost > EIGEN_COST_BUDGET {
        return Err(Error::input(
            what,
            format!("{count} added-mass expansions for {links} links with hydro = coupled"),
            format!(
                "too costly: about {:.0} s of computation, at most about {:.0} s (reduce the \
                 count or N)",
                cost * 1e-8,
                EIGEN_COST_BUDGET * 1e-8
            ),
        ));
    }
    Ok(())
}

/// Eigen-solves per column of a boundary computation by continuation (each end followed by a
/// few solves, a coarse scan every few columns), for cost estimates: the first column is a
/// full interval search.
pub const SOLVES_PER_CONTINUED_COLUMN: f64 = 40.0;

/// Checks the cost of boundary curves at `b_count` values of `b` (by continuation: one full
/// interval search, then [`SOLVES_PER_CONTINUED_COLUMN`] per column).
pub fn check_boundary_cost(links: usize, b_count: usize) -> Result<()> {
    let solves =
        SOLVES_PER_INTERVAL_SEARCH + b_count.saturating_sub(1) as f64 * SOLVES_PER_CONTINUED_COLUMN;
    check_cost("b count", links, solves)
}

/// How the cells of a map were evaluated: by the dense per-cell test, or inferred between two
/// dense anchors by [`ColumnSweep`]. For tests and benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SweepStats {
    /// Cells judged by the dense eigen-solve ([`KLine::judge`] / [`KLine::spectrum`]).
    pub dense: usize,
    /// Cells found stable without an eigen-solve: between two stable anchors, or where the
    /// energy is certified definite ([`SweepStats::energy_definite`]).
    pub stable_between: usize,
    /// Unstable cells whose growth rate came from refining the unstable eigenvalues of the
    /// neighbouring anchors (one factorisation of the quadratic pencil per tracked eigenvalue).
    pub tracked: usize,
    /// Cells judged by the closed form of [`PolynomialColumn`] (N = 2, 3).
    pub closed_form: usize,
    /// Of the inferred cells, those where a gap between frequencies on the imaginary axis
    /// changed too much between the anchors and was verified at the cell (not counted again in
    /// the total).
    pub gaps_verified: usize,
    /// Of the inferred cells, those of gaps where a gap between frequencies on the axis changed
    /// by more than [`SPECTRAL_MATCH_FRACTION`] but not once scaled by `k^(-1/2)` (the slow
    /// modes of a soft chain, whose frequencies all grow like `k^(1/2)`; not counted again in
    /// the total).
    pub gaps_scaled: usize,
    /// Of the stable cells found without an eigen-solve, those at or beyond the first
    /// stiffness of their column where the Hessian of the energy-Casimir function is certified
    /// positive definite ([`crate::krein::KreinPencil::energy_definite`]; not counted again in
    /// the total).
    pub energy_definite: usize,
    /// Of the inferred cells, those inferred by the index walk (`ColumnSweep::walk`: the
    /// unstable eigenvalues found, and those on the axis of negative Krein signature, exhaust
    /// the Hamiltonian-Krein index bound; not counted again in the total).
    pub walked: usize,
    /// Of the walked cells, the anchors placed at events that were certified by one step of the
    /// index walk from the eigenvalues of the neighbouring column at the same `k` instead of a
    /// dense solve (`ColumnSweep::run_after`; not counted again in the total).
    pub seeded: usize,
    /// The dense cells by why they were solved ([`DenseReasons`]).
    pub dense_by_reason: DenseReasons,
}

/// The dense cells of a [`ColumnSweep`] by the reason they were solved: the regular anchors,
/// and the further cells placed in a gap between two anchors that could not be inferred, by
/// the first test of `ColumnSweep::infer` that refused the gap. For benchmarks and tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DenseReasons {
    /// Every [`FIRST_ANCHOR_SPACING`]-th cell of a column, and its last.
    pub anchors: usize,
    /// The cell at `k = 0` of a column that starts there.
    pub zero_row: usize,
    /// Both anchors unstable with a different number of unstable eigenvalues.
    pub count_unstable: usize,
    /// One anchor stable and the other unstable.
    pub count_stable_unstable: usize,
    /// The same number of unstable eigenvalues, but `det A'` of another (or no certified) sign
    /// at the anchors or at a cell between.
    pub det_sign: usize,
    /// The spectra do not match one to one (an eigenvalue moved too far, or too many gaps on the
    /// axis changed by more than [`SPECTRAL_MATCH_FRACTION`]).
    pub moved: usize,
    /// A verified gap between frequencies on the axis failed its test at a cell.
    pub verified_gap: usize,
    /// A tracked unstable eigenvalue did not converge in its neighbourhood, came near the axis,
    /// or a runner-up of the other kind was too close ([`KIND_MARGIN`]).
    pub tracked: usize,
    /// A gap longer than [`ANCHOR_SPACING`] that the walks did not cover.
    pub wide: usize,
    /// A gap with an end certified from the neighbouring column ([`SweepStats::seeded`]: no
    /// spectrum to match) that the walks did not cover.
    pub seeded_end: usize,
}

impl DenseReasons {
    fn add(&mut self, o: DenseReasons) {
        self.anchors += o.anchors;
        self.zero_row += o.zero_row;
        self.count_unstable += o.count_unstable;
        self.count_stable_unstable += o.count_stable_unstable;
        self.det_sign += o.det_sign;
        self.moved += o.moved;
        self.verified_gap += o.verified_gap;
        self.tracked += o.tracked;
        self.wide += o.wide;
        self.seeded_end += o.seeded_end;
    }

    fn count(&mut self, reason: Refusal, cells: usize) {
        *match reason {
            Refusal::CountUnstable => &mut self.count_unstable,
            Refusal::CountStableUnstable => &mut self.count_stable_unstable,
            Refusal::DetSign => &mut self.det_sign,
            Refusal::Moved => &mut self.moved,
            Refusal::VerifiedGap => &mut self.verified_gap,
            Refusal::Tracked => &mut self.tracked,
            Refusal::Wide => &mut self.wide,
            Refusal::Seeded => &mut self.seeded_end,
        } += cells;
    }
}

/// Why `ColumnSweep::infer` refused a gap (see [`DenseReasons`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Refusal {
    CountUnstable,
    CountStableUnstable,
    DetSign,
    Moved,
    VerifiedGap,
    Tracked,
    Wide,
    Seeded,
}

impl SweepStats {
    /// Adds the counts of `o` (the stats of a map computed in parts: columns, chunks).
    pub fn add(&mut self, o: SweepStats) {
        self.dense_by_reason.add(o.dense_by_reason);
        self.dense += o.dense;
        self.stable_between += o.stable_between;
        self.tracked += o.tracked;
        self.closed_form += o.closed_form;
        self.gaps_verified += o.gaps_verified;
        self.gaps_scaled += o.gaps_scaled;
        self.energy_definite += o.energy_definite;
        self.walked += o.walked;
        self.seeded += o.seeded;
    }
}

/// Computes the stability map of `links` links with uniform stiffness.
///
/// N = 2 and 3 use the closed form of [`PolynomialColumn`]; longer chains sweep each column
/// with [`ColumnSweep`], which gives every cell the verdict and growth rate of the dense test
/// ([`KLine::judge`]) while solving only a fraction of the cells densely.
pub fn stability_map(links: usize, b: &Axis, k: &Axis) -> Result<StabilityMap> {
    Ok(stability_map_with_stats(links, b, k)?.0)
}

/// [`stability_map`] and how its cells were evaluated.
pub fn stability_map_with_stats(
    links: usize,
    b: &Axis,
    k: &Axis,
) -> Result<(StabilityMap, SweepStats)> {
    if let Some(closed) = closed_form_map(links, b, k, crate::params::Fluid::default())? {
        return Ok(closed);
    }
    // Each column starts from the eigenvalues that certified the cells of the one before.
    let mut previous: Option<Vec<CellSeeds>> = None;
    map_by(links, b, k, |bv, ks, out, stats| {
        let (s, seeds) = ColumnSweep::new(links, bv)?.run_after(ks, out, previous.as_deref())?;
        stats.add(s);
        previous = Some(seeds);
        Ok(())
    })
}

/// [`stability_map`] in the fluid model `fluid`. The paper's model takes the fast paths above;
/// any other fluid model judges N = 2, 3 by the closed form of its own [`PolynomialColumn`] and
/// longer chains by the dense test in every cell.
pub fn stability_map_in(
    links: usize,
    b: &Axis,
    k: &Axis,
    fluid: crate::params::Fluid,
) -> Result<StabilityMap> {
    if fluid == crate::params::Fluid::default() {
        return stability_map(links, b, k);
    }
    if let Some((map, _)) = closed_form_map(links, b, k, fluid)? {
        return Ok(map);
    }
    Ok(map_by(links, b, k, |bv, ks, out, stats| {
        let line = KLine::with_fluid(links, bv, fluid)?;
        for (o, &kv) in out.iter_mut().zip(ks) {
            *o = line.judge(kv)?;
        }
        stats.dense += ks.len();
        Ok(())
    })?
    .0)
}

/// The reference map: every cell judged by the dense test ([`KLine::judge`]), whatever N.
/// Slow for long chains; kept as the oracle that [`stability_map`] is tested against.
pub fn stability_map_dense(links: usize, b: &Axis, k: &Axis) -> Result<StabilityMap> {
    Ok(map_by(links, b, k, |bv, ks, out, stats| {
        let line = KLine::new(links, bv)?;
        for (o, &kv) in out.iter_mut().zip(ks) {
            *o = line.judge(kv)?;
        }
        stats.dense += ks.len();
        Ok(())
    })?
    .0)
}

type ColumnFn<'a> =
    dyn FnMut(f64, &[f64], &mut [(Verdict, f64)], &mut SweepStats) -> Result<()> + 'a;

fn map_by(
    links: usize,
    b: &Axis,
    k: &Axis,
    mut column: impl FnMut(f64, &[f64], &mut [(Verdict, f64)], &mut SweepStats) -> Result<()>,
) -> Result<(StabilityMap, SweepStats)> {
    let column: &mut ColumnFn = &mut column;
    check_map_cost(links, b, k)?;
    let (nb, nk) = (b.count, k.count);
    let ks = k.values();
    let mut growth_rate = vec![0.0; nb * nk];
    let mut verdict = vec![Verdict::Stable; nb * nk];
    let mut cells = vec![(Verdict::Stable, 0.0); nk];
    let mut stats = SweepStats::default();
    for ib in 0..nb {
        column(b.value(ib), &ks, &mut cells, &mut stats)?;
        for (ik, &(v, g)) in cells.iter().enumerate() {
            growth_rate[ik * nb + ib] = g;
            verdict[ik * nb + ib] = v;
        }
    }
    Ok((
        StabilityMap {
            b: b.values(),
            k: ks,
            growth_rate,
            verdict,
        },
        stats,
    ))
}

/// The longest gap between two dense anchors of [`ColumnSweep`] that is inferred by matching
/// their spectra (step 2 of its docs; the blind spot of RELIABILITY.md section 7 grows with
/// it); longer gaps are only walked or cut. (32 rather than 16: with the gaps of moving slow
/// modes verified cell by cell, fewer anchors cost fewer dense cells on the benchmark's and the
/// page's grids, N = 16 to 64.)
pub const ANCHOR_SPACING: usize = 32;

/// The first dense anchors of [`ColumnSweep`] are every `FIRST_ANCHOR_SPACING`-th cell of a
/// column (and its last). A gap longer than [`ANCHOR_SPACING`] is never inferred by matching
/// the spectra of its ends (whose blind spot grows with the gap): it is walked
/// (`ColumnSweep::walk`, certified cell by cell, no blind spot), and what the walks leave is
/// cut (about a predicted change, or in the middle) down to gaps of at most [`ANCHOR_SPACING`]
/// cells before matching is tried.
pub const FIRST_ANCHOR_SPACING: usize = 4 * ANCHOR_SPACING;

/// An eigenvalue may move between two anchors by at most this fraction of its distance to
/// every other eigenvalue (at either anchor) for the gap to be inferred.
///
/// Eigenvalues on the imaginary axis can only leave it by colliding, with another one (a Krein
/// collision: flutter) or with their mirror image at 0 (divergence). When each moves by less
/// than a quarter of its distance to all the others, their paths between the anchors stay in
/// disjoint neighbourhoods unless they move back and forth within one gap; that is excluded
/// wherever the spectrum varies monotonically on the scale of the anchor spacing, and the
/// bisection makes the spacing finer wherever the spectrum moves by more.
pub const SPECTRAL_MATCH_FRACTION: f64 = 0.5;

/// At most this many unstable eigenvalues (in the closed upper half plane) are tracked through a
/// gap; columns with more are judged densely there.
pub const MAX_TRACKED: usize = 4;

/// A tracked unstable eigenvalue must have `Re lambda` (and a complex one `Im lambda`) above
/// this multiple of the dense test's linear tolerance ([`stability::LINEAR_TOLERANCE`]` * s`),
/// at both anchors and at every cell between, so that the dense test could not judge it
/// otherwise: near a boundary the gap is bisected down to dense cells.
pub const CLEAR_MARGIN: f64 = 1e3;

/// At most this many gaps between frequencies on the imaginary axis that change by more than
/// [`SPECTRAL_MATCH_FRACTION`] between two anchors are verified at every cell between (two
/// inverse iterations per gap and cell); a gap with more is bisected.
pub const MAX_VERIFIED_GAPS: usize = 4;

/// When two tracked eigenvalues of different kinds (real / complex) have growth rates within
/// this relative distance, the verdict's kind is left to the dense test.
pub const KIND_MARGIN: f64 = 1e-6;

/// Inverse-iteration steps allowed to refine one tracked eigenvalue at one cell (per
/// factorisation; see [`REFINE_PATIENCE`] for when fewer are taken).
pub const REFINE_ITERATIONS: usize = 8;

/// Inverse iteration gives up on a factorisation after this many steps in a row that fail to
/// halve its best residual, plus one. Near the slow modes of a long chain `A'` is far from
/// normal, and the residual of inverse iteration from a shift a cell's move away from the
/// eigenvalue can rise for a step before it falls steadily (measured at N = 64, b = 0.2, the
/// benchmark's 32 x 32 grid: `2e-7 s`, then `4e-7 s`, then down by ~10 a step to `2e-16 s`):
/// stopping at the first step that fails to halve it (0 here) lost such eigenvalues, and with
/// them the index walks of 28 of 204 dense cells of that grid (445 of 1,753 on its 128 x 128
/// version). Each step after the factorisation is a solve with it, `O(N^2)`; 2 rather than
/// waiting out every step keeps a refinement that cannot converge (the eigenvalue is gone: an
/// event) cheap, so N = 16 maps, whose dense solves cost little more than a refinement, are
/// no slower.
pub const REFINE_PATIENCE: usize = 2;

/// A refined eigenpair `(theta, x)` is accepted when `|A' x - theta x| <= REFINE_RESIDUAL * s`
/// (`|x| = 1`, `s` the anchors' balanced norm): the backward error of a dense solve is
/// `~dim * eps * s`, so this is as accurate as the dense growth rate for simple eigenvalues.
pub const REFINE_RESIDUAL: f64 = 1e-12;

/// Inverse iteration stops once `|A' x - theta x| <= REFINE_CONVERGED * s`: the backward error
/// of the dense solve the refined value stands for is itself `~dim * eps * s` (at least
/// `1.8e-15 s` for `dim >= 8`), so further steps could not bring the two closer. (Otherwise it
/// stops as [`REFINE_PATIENCE`] says and keeps the best iterate.)
pub const REFINE_CONVERGED: f64 = 1e-3 * REFINE_RESIDUAL;

/// Inverse iteration whose residual stalls above `POLISH_RESIDUAL * s` is restarted once with
/// its Rayleigh quotient as the shift: a tenth of [`REFINE_RESIDUAL`], so that an accepted
/// growth rate is not left at the acceptance limit, where it differs from the dense solve's by
/// about that much.
pub const POLISH_RESIDUAL: f64 = 0.1 * REFINE_RESIDUAL;

/// The restart of [`POLISH_RESIDUAL`] is skipped when the Rayleigh quotient of the best iterate
/// lies within this fraction of its residual of the shift: the restart's shift would then move
/// by less than the uncertainty the residual leaves, and it repeats the iteration that did not
/// converge (the iterate's residual rose from the first step on, or stalled: a shift amid
/// colliding eigenvalues, or an eigenvalue that left its track). On the benchmark's grids
/// (N = 8, 16, 32, 64) every such restart failed, 740, 945, 150 and 42 of them a map, and
/// skipping them leaves every cell as it was; only cells whose refinement fails get cheaper.
pub const POLISH_MOVE: f64 = 0.5;

/// The dense spectrum at one anchor, split as the gap inference needs it.
#[derive(Debug, Clone)]
struct Anchor {
    verdict: Verdict,
    growth: f64,
    scale: f64,
    /// Eigenvalues with `Re > 0`, `Im >= 0`: one per unstable quartet or real pair.
    unstable: Vec<Complex<f64>>,
    /// Every eigenvalue of `A'` (the structural zero removed).
    all: Vec<Complex<f64>>,
    /// The sign of `det A'`.
    det_sign: f64,
    /// For an anchor certified by a step of the index walk from the eigenvalues of the
    /// neighbouring column (step 5 of [`ColumnSweep`]'s docs), those it found (`all` is then
    /// empty: there is no spectrum to match); `None` for a dense one.
    seeds: Option<Vec<Seed>>,
}

/// The cells of one map column (one `b`, N >= 4) by dense anchors and inference between them.
///
/// 0. Where the Hessian `H(k)` of the energy-Casimir function is certified positive definite
///    ([`crate::krein::KreinPencil::energy_definite`]) the linearisation is stable (every
///    eigenvalue on the imaginary axis, semisimple), and so it is at every larger `k` (`H`
///    grows with `k` by a positive semidefinite term): the cells from the first such one on
///    are stable without an eigen-solve. That first cell is found by bisection over the
///    column (`O(log m)` Cholesky factorisations of size 2N, each about a thirtieth of a dense
///    solve); the column `b > 1` (`m1 > m2`) is definite at every `k` and needs no dense cell
///    at all, and below `b = 1` `H` has one or two negative eigenvalues at every `k` (one
///    failed factorisation a column). The cells before it are swept as follows.
/// 1. Every [`FIRST_ANCHOR_SPACING`]-th cell (and the last) is judged by the dense test and
///    keeps its whole spectrum; a column that starts at `k = 0` (free joints, a degenerate
///    spectrum that no gap can be inferred from) starts its anchors again at the next cell.
/// 2. A gap of at most [`ANCHOR_SPACING`] cells between two anchors is inferred when (a) both have the same number of unstable
///    eigenvalues, at most [`MAX_TRACKED`], each clearly unstable ([`CLEAR_MARGIN`]); (b) every
///    eigenvalue moves between the anchors by at most [`SPECTRAL_MATCH_FRACTION`] of its
///    distance to the others, so that eigenvalues are matched one to one, none can collide
///    and none can leave or reach the axis, except that at most [`MAX_VERIFIED_GAPS`] gaps
///    between neighbouring frequencies on the axis may change by more if their two
///    eigenvalues, refined at every cell between, are on the axis and apart there (see
///    `match_spectra`); (c) the certified sign of `det A'(k)`
///    ([`KLine::determinant_sign`], `O(N)` a cell from the eigenvalues of the symmetric `W`)
///    is the anchors' at every cell between (`det A' = prod(-mu)` over `mu = lambda^2`: a sign
///    change is a root `mu` crossing 0, a divergence appearing or vanishing); and (d)
///    each unstable eigenvalue, refined at every cell between by inverse iteration (shifted to
///    its values at the cells before, extrapolated: `Path`), converges ([`REFINE_RESIDUAL`])
///    within its neighbourhood about its value interpolated between the anchors, and stays
///    clearly off the axis. Then the cells between are
///    stable when there is no unstable eigenvalue, and otherwise take the growth rate and kind
///    of the fastest refined eigenvalue ([`KIND_MARGIN`]).
/// 3. A gap refused there is walked from each end (`ColumnSweep::walk`): the anchor's unstable
///    eigenvalues, and as many of its eigenvalues on the axis of negative Krein signature as
///    the rest of the index bound asks for, are followed cell by cell by inverse iteration,
///    and a cell is inferred when the distinct eigenvalues found there (clearly unstable, or on
///    the axis with a clearly negative Krein slope) exhaust a certified bound on the negative
///    index of the energy-Casimir Hessian (`ColumnSweep::index_bound`): by the
///    Hamiltonian-Krein index theorem there is then no other unstable eigenvalue (a cell with
///    none unstable is stable). Each walk
///    stops at the first cell it cannot infer (an event: a quartet leaving or rejoining the
///    axis, a divergence through 0); those cells become dense anchors, and the cells between
///    them are a gap of their own. A walk that inferred no cell is not tried again from the
///    same anchor in the same direction (the later gaps there start at the same cell, where it
///    stopped; only the scale of their other anchor differs): that only leaves such cells to
///    the dense anchors of step 4, and on the benchmark's N = 64 grid it saved 28 % of the
///    walks' factorisations (1256 of them to 901) without adding a dense cell.
/// 4. Any other gap gets further dense anchors: the two cells about the place where its
///    spectrum is predicted to change (`ColumnSweep::split`: a zero of `det A'`, or where the
///    growth rate extrapolates to 0); or, where an unstable eigenvalue moved by more than its
///    neighbourhood allows, the cell as far from the end nearer to its neighbour as the
///    neighbourhood there still reaches (`approach_cut`: divergence tails); or its middle
///    cell, down to adjacent cells. The placement changes only how many cells are solved
///    densely, never a verdict.
/// 5. In a map of several columns ([`stability_map`]), each column starts from what the one
///    before left at each cell: the eigenvalues that certified it (a walked cell's, or a
///    dense anchor's unstable ones and those its walk started from). An anchor placed at an
///    event (steps 3 and 4), and a regular anchor (step 1) whose neighbour was unstable, is
///    first tried by one step of the index walk from the neighbour's eigenvalues at the same
///    `k`, then at the cells on either side of it (`ColumnSweep::event_anchor`), with the cell's own balanced norm as the scale; it is
///    solved densely only if that fails. The walk's certificate does not depend on where its
///    shifts came from (distinct eigenvalues, each certainly of its kind, that exhaust this
///    column's index bound at that cell), and its step rule keeps them as far from their
///    onsets across columns as along one. Such an anchor has no spectrum to match (step 2),
///    so its gaps are walked or cut. Events move little from one column to the next, so on
///    coarse grids this replaces most dense cells at events; a regular anchor of a stable
///    cell stays dense (stable gaps are matched without refining anything).
///
/// The stable intervals of [`crate::boundary`] decide which cells are stable, but not the kind
/// of the others: `det A' < 0` proves an odd number of real pairs, not that one of them grows
/// fastest, and `det A' > 0` allows two. On a 24 x 64 grid of the page's ranges, 1.0-1.3 % of
/// the unstable cells of N = 4, 8 and 16 are a divergence with `det A' > 0` (two real pairs) or
/// a flutter with `det A' < 0` (a quartet outgrowing a real pair), so the kind comes from the
/// spectra here, and growth rates from the same tracked eigenvalues.
///
/// Every verdict is thus the dense test's: either computed by it, or implied by facts that
/// leave it no other outcome (the tests compare every cell of maps for several N with
/// [`stability_map_dense`]).
#[derive(Debug, Clone)]
pub struct ColumnSweep {
    line: KLine,
    /// The quadratic pencils of `A'(k)` ([`AffinePencil`]), formed at the first gap that needs
    /// them (a column with only stable gaps whose frequencies stay apart never does).
    family: std::cell::OnceCell<AffinePencil>,
    /// A stiffness above every zero of `det A'` at which `H` is certified to have at most one
    /// negative eigenvalue (`ColumnSweep::index_bound`), found at the first gap that needs it.
    index_top: std::cell::OnceCell<Option<f64>>,
}

impl ColumnSweep {
    /// The sweep of `links` links of aspect ratio `b` (validated).
    pub fn new(links: usize, b: f64) -> Result<Self> {
        Ok(Self::from_line(KLine::new(links, b)?))
    }

    /// The sweep of the `k`-line `line` (any fluid model).
    pub fn from_line(line: KLine) -> Self {
        ColumnSweep {
            line,
            family: std::cell::OnceCell::new(),
            index_top: std::cell::OnceCell::new(),
        }
    }

    /// An upper bound on the negative index `n(H(k))` of the energy-Casimir Hessian, hence on
    /// `k_r + 2 k_c` (the Hamiltonian-Krein index theorem, see `ColumnSweep::walk`): `1 +` the
    /// number of zeros `z_i` of `det A'` ([`KLine::divergence_stiffnesses`]) above `k`, or
    /// `None` (no zeros known, or the certificate at the top failed).
    ///
    /// `H(k) = H(k') - (k' - k) P` with `P >= 0`, so each eigenvalue of `H` is a non-decreasing
    /// (analytic) function of `k`; one that is negative at `k` and not at `k' > k` vanishes
    /// in between, at a zero of `det H(k)`, a polynomial in `k` whose roots are the `z_i`
    /// (`det H` and `det A'` differ by a factor that does not vanish). Hence `n(H(k)) <=
    /// n(H(k')) + #{z_i in (k, k']}` with multiplicity. At `k' = 2 max z_i + 1` the certificate
    /// of [`crate::krein::KreinPencil::negative_index_at_most_one`] gives `n(H(k')) <= 1`. The
    /// `z_i` are the eigenvalues of the symmetric `W`, correct to ~1e-12 relative (Weyl); those
    /// within [`INDEX_COUNT_SLACK`] below `k` are counted as above it, which can only raise the
    /// bound.
    fn index_bound(&self, k: f64) -> Option<usize> {
        let zeros = self.line.divergence_stiffnesses();
        self.index_top
            .get_or_init(|| {
                let top = 2.0 * zeros.last()?.abs() + 1.0;
                self.line
                    .pencil()
                    .negative_index_at_most_one(top)
                    .then_some(top)
            })
            .as_ref()?;
        let slack = INDEX_COUNT_SLACK * (1.0 + k.abs());
        Some(1 + zeros.iter().filter(|&&z| z > k - slack).count())
    }

    /// The cells `ks` (in the order given, away from the anchor `from` at `k_from`) that the
    /// index walk infers, up to the first it cannot: each unstable eigenvalue of `from`, and
    /// `k_i^-` of its eigenvalues on the axis of negative Krein signature (sought among its
    /// [`AXIS_CANDIDATES`] lowest frequencies, where the anchor's unstable ones leave `2 k_i^-`
    /// of the bound, at most [`MAX_AXIS_TRACKED`]), followed from cell to cell by inverse
    /// iteration (shifted as in `ColumnSweep::infer`), and a cell inferred when the eigenvalues
    /// found there are distinct and either clearly unstable ([`CLEAR_MARGIN`], of a certain
    /// kind) or on the axis (to the dense test's linear tolerance) with a Krein slope above
    /// [`KREIN_SLOPE_MARGIN`] (a negative signature: an eigenvalue off the axis has slope 0),
    /// and weigh as much as the index bound. A track that is lost at a cell (not refined, a step
    /// too long, not certainly of its kind) is dropped there, and the cell still counts when
    /// the others weigh as much as the bound there (a zero of `det A'` passed between the cells
    /// lowers it: a real pair through 0, a slow mode of negative signature turned real); a
    /// complex track that reaches the axis with a clearly negative signature (a quartet that
    /// rejoined it at a Krein collision) is followed on as one on the axis.
    ///
    /// The argument: `A'(k)` is similar to `J H(k)` with `J` invertible and skew
    /// ([`crate::krein`]), and where `det H != 0` the Hamiltonian-Krein index theorem (Pontryagin;
    /// MacKay 1986; Kapitula, Kevrekidis and Sandstede, Physica D 195, 2004) gives
    /// `k_r + 2 k_c + 2 k_i^- = n(H)`: `k_r` positive real eigenvalues, `k_c` eigenvalues with
    /// `Re, Im > 0`, `k_i^-` imaginary ones (`Im > 0`) of negative Krein signature. When the
    /// eigenvalues found weigh (1 a real one, 2 a complex one or one on the axis of negative
    /// signature) as much as the bound
    /// `ColumnSweep::index_bound` on `n(H)`, there is no other eigenvalue with `Re > 0` (nor,
    /// by the symmetry `lambda -> -lambda`, with `Re < 0` other than their mirrors): the rest
    /// of the spectrum lies on the axis, and the cell's growth rate and kind are those of the
    /// fastest found (unless one of the other kind is within [`KIND_MARGIN`]). No neighbourhood
    /// or matching is needed: any distinct unstable eigenvalues that exhaust the bound are the
    /// whole unstable spectrum, whichever ones inverse iteration converged to. The sign of
    /// `det A'` (`(-1)^(k_r)`), certified at every cell, must agree. `scale` is the larger
    /// balanced norm of the gap's two anchors, as in `ColumnSweep::infer`.
    fn walk(
        &self,
        from: &Anchor,
        k_from: f64,
        ks: &[f64],
        scale: f64,
        start: &mut Option<Vec<Seed>>,
    ) -> Result<Vec<Walked>> {
        let out = Vec::new();
        if ks.is_empty() || from.unstable.len() > MAX_TRACKED {
            return Ok(out);
        }
        let Some(bound) = self.index_bound(k_from) else {
            return Ok(out);
        };
        if from.det_sign != parity_sign(bound) {
            return Ok(out);
        }
        let weight = index_weight(&from.unstable);
        if weight > bound || !(bound - weight).is_multiple_of(2) {
            return Ok(out);
        }
        let clear = CLEAR_MARGIN * stability::LINEAR_TOLERANCE * scale;
        let family = self.family()?;
        let pencil = family.at(k_from);
        let mut tracks: Vec<WalkTrack> = from
            .unstable
            .iter()
            .map(|&z| {
                let kind = if z.im == 0.0 {
                    Track::Real
                } else {
                    Track::Complex
                };
                (Path::new(k_from, z), None, kind)
            })
            .collect();
        // The rest of the index at the anchor is `2 k_i^-`: as many eigenvalues on the axis of
        // negative Krein signature, sought among its lowest frequencies.
        let deficit = (bound - weight) / 2;
        if deficit > 0 {
            if deficit > MAX_AXIS_TRACKED {
                return Ok(out);
            }
            let mut axis: Vec<f64> = from
                .all
                .iter()
                .filter(|z| z.re == 0.0 && z.im > 0.0)
                .map(|z| z.im)
                .collect();
            axis.sort_by(f64::total_cmp);
            for &w in axis.iter().take(AXIS_CANDIDATES) {
                let z = Complex::new(0.0, w);
                let Some((theta, x)) = refine(&pencil, z, None, false, scale) else {
                    continue;
                };
                if (theta - z).norm() > clear || !self.negative_signature(&x) {
                    continue;
                }
                tracks.push((Path::new(k_from, theta), Some(x), Track::Axis));
                if tracks.len() - from.unstable.len() == deficit {
                    break;
                }
            }
            if tracks.len() - from.unstable.len() != deficit {
                return Ok(out);
            }
        }
        if tracks.is_empty() {
            return Ok(out);
        }
        *start = Some(seeds_of(&tracks));
        self.walk_tracks(tracks, ks, scale)
    }

    /// The cells `ks` (in the order given) that the index walk of `ColumnSweep::walk` infers
    /// from the eigenvalues `tracks` (each at its last value, where the walk starts), up to
    /// the first it cannot, each with the eigenvalues that certified it.
    fn walk_tracks(
        &self,
        mut tracks: Vec<WalkTrack>,
        ks: &[f64],
        scale: f64,
    ) -> Result<Vec<Walked>> {
        let mut out = Vec::new();
        let (Some(&k0), false) = (ks.first(), tracks.is_empty()) else {
            return Ok(out);
        };
        let clear = CLEAR_MARGIN * stability::LINEAR_TOLERANCE * scale;
        let tol_lin = stability::LINEAR_TOLERANCE * scale;
        let family = self.family()?;
        let mut pencil = family.at(k0);
        let mut found: Vec<(Complex<f64>, Track)> = Vec::with_capacity(tracks.len());
        for &k in ks {
            let (Some(bound), Some(sign)) = (self.index_bound(k), self.line.determinant_sign(k))
            else {
                break;
            };
            // `sign det A' = sign det H = (-1)^n(H)`: a bound of the other parity means a zero
            // of `det A'` was miscounted (its eigenvalue of `W` off by more than the slack).
            if sign != parity_sign(bound) {
                break;
            }
            family.set(k, &mut pencil);
            found.clear();
            // A track lost here (not refined, a step too long, not certainly of its kind, or
            // an eigenvalue found already) is dropped from the walk: the eigenvalues found
            // still count only if they weigh as much as the bound, and each of them is a
            // distinct part of `n(H) <= bound`, so no other is then unstable (a zero of
            // `det A'` passed between the cells lowers the bound by one: a real pair through
            // 0, or a slow mode of negative signature turned real).
            let mut lost = vec![false; tracks.len()];
            let weight_of = |kind: Track| if kind == Track::Real { 1 } else { 2 };
            // The most the tracks not lost yet can weigh (a lost one that leaves them short of
            // the bound ends the walk without refining the others).
            let mut reachable: usize = tracks.iter().map(|t| weight_of(t.2)).sum();
            for (c, (path, vector, kind)) in tracks.iter_mut().enumerate() {
                if reachable < bound {
                    break;
                }
                let last = path.points[2].1;
                let shift = path.shift(k, last);
                let real = *kind == Track::Real;
                let refined = refine(&pencil, shift, vector.take(), real, scale);
                let accepted = refined.and_then(|(theta, x)| {
                    let theta = if theta.im < 0.0 { theta.conj() } else { theta };
                    let on_axis = |z: Complex<f64>, x: &DVector<Complex<f64>>| {
                        z.re.abs() <= tol_lin && z.im > clear && self.negative_signature(x)
                    };
                    // A quartet that rejoins the axis at a Krein collision leaves one eigenvalue
                    // of negative signature there: the track follows it as one on the axis.
                    let now = if *kind == Track::Complex && on_axis(theta, &x) {
                        Track::Axis
                    } else {
                        *kind
                    };
                    // The step from the cell before stays within a fraction of the distance to
                    // the eigenvalue's own images (`-lambda`, its conjugate) at either cell:
                    // near its onset (a divergence leaving 0 like `(k - k*)^(1/2)`) an
                    // eigenvalue is too ill-conditioned for its growth rate to be the dense
                    // solve's.
                    let images = |z: Complex<f64>| match now {
                        Track::Real => 2.0 * z.re,
                        Track::Complex => 2.0 * z.re.min(z.im),
                        Track::Axis => 2.0 * z.im,
                    };
                    let step = (theta - last).norm();
                    let reach = SPECTRAL_MATCH_FRACTION * images(theta).min(images(last));
                    if step.is_nan() || step > reach {
                        return None;
                    }
                    let certain = match now {
                        Track::Real => theta.re > clear && theta.im == 0.0,
                        Track::Complex => theta.re > clear && theta.im > clear,
                        Track::Axis => on_axis(theta, &x),
                    };
                    let distinct = found.iter().all(|f| (f.0 - theta).norm() > clear);
                    (certain && distinct).then_some((theta, x, now))
                });
                match accepted {
                    Some((theta, x, now)) => {
                        path.push(k, theta);
                        *vector = Some(x);
                        *kind = now;
                        found.push((theta, now));
                    }
                    None => {
                        lost[c] = true;
                        reachable -= weight_of(*kind);
                    }
                }
            }
            if reachable < bound {
                break;
            }
            let mut c = 0;
            tracks.retain(|_| {
                c += 1;
                !lost[c - 1]
            });
            let weight: usize = found
                .iter()
                .map(|f| if f.1 == Track::Real { 1 } else { 2 })
                .sum();
            if weight != bound {
                break;
            }
            let real_pairs = found.iter().filter(|f| f.1 == Track::Real).count();
            if sign != parity_sign(real_pairs) {
                break;
            }
            let Some(best) = found
                .iter()
                .filter(|f| f.1 != Track::Axis)
                .max_by(|x, y| x.0.re.total_cmp(&y.0.re))
            else {
                out.push(((Verdict::Stable, 0.0), seeds_of(&tracks)));
                continue;
            };
            let (g, real) = (best.0.re, best.1 == Track::Real);
            if found.iter().any(|f| {
                f.1 != Track::Axis && (f.1 == Track::Real) != real && g - f.0.re <= KIND_MARGIN * g
            }) {
                break;
            }
            let v = if real {
                Verdict::Divergence
            } else {
                Verdict::Flutter
            };
            out.push(((v, g), seeds_of(&tracks)));
        }
        Ok(out)
    }

    /// Whether the eigenvector `x` of `A'` (of an eigenvalue near the axis) has a clearly
    /// negative Krein signature: its Krein slope
    /// ([`crate::krein::KreinPencil::krein_slope`]) above [`KREIN_SLOPE_MARGIN`].
    fn negative_signature(&self, x: &DVector<Complex<f64>>) -> bool {
        self.line.pencil().krein_slope(x) > KREIN_SLOPE_MARGIN
    }

    /// The pencils of the column: `A'(0)` and `A'(`[`crate::pencil::SLOPE_STIFFNESS`]`)` formed
    /// once, their solves in link coordinates where the fluid model allows
    /// ([`AffinePencil::of_family`]).
    fn family(&self) -> Result<&AffinePencil> {
        if let Some(f) = self.family.get() {
            return Ok(f);
        }
        let f = AffinePencil::of_family(self.line.family())?;
        Ok(self.family.get_or_init(|| f))
    }

    fn anchor(&self, k: f64) -> Result<Anchor> {
        let s = self.line.spectrum(k)?;
        let mut all = s.eigenvalues;
        // Drop the structural zero that `spectrum` appends (an exact 0).
        if let Some(i) = all.iter().position(|z| z.re == 0.0 && z.im == 0.0) {
            all.remove(i);
        }
        let unstable = all
            .iter()
            .copied()
            .filter(|z| z.re > 0.0 && z.im >= 0.0)
            .collect();
        Ok(Anchor {
            verdict: s.verdict,
            growth: s.growth_rate,
            scale: s.scale,
            unstable,
            all,
            det_sign: self.line.determinant_sign(k).unwrap_or(0.0),
            seeds: None,
        })
    }

    /// The anchor at `ks[c]` placed at an event (steps 3 and 4 of the type's docs): certified by
    /// one step of the index walk from the eigenvalues that certified the same cell of the
    /// neighbouring column (`previous`), or else one of the cells on either side of it, with
    /// the cell's own balanced norm as the scale, if one succeeds (step 5), else solved
    /// densely (`ColumnSweep::anchor`).
    fn event_anchor(&self, ks: &[f64], c: usize, previous: Option<&[CellSeeds]>) -> Result<Anchor> {
        let k = ks[c];
        // The neighbour's cell at the same `k` first, then those on either side of it (an
        // event moves in `k` from one column to the next).
        let candidates = previous
            .into_iter()
            .flat_map(|p| [Some(c), c.checked_sub(1), Some(c + 1)].map(|i| p.get(i?)?.as_ref()))
            .flatten();
        let mut scale = None;
        for (_, prev) in candidates {
            let scale = *scale.get_or_insert_with(|| self.cell_scale(k));
            let tracks = tracks_of(k, prev.clone());
            if let Some(((verdict, growth), found)) = self.walk_tracks(tracks, &[k], scale)?.pop() {
                return Ok(Anchor {
                    verdict,
                    growth,
                    scale,
                    unstable: found
                        .iter()
                        .filter(|f| f.1 != Track::Axis)
                        .map(|f| f.0)
                        .collect(),
                    all: Vec::new(),
                    det_sign: self.line.determinant_sign(k).unwrap_or(0.0),
                    seeds: Some(found),
                });
            }
        }
        self.anchor(k)
    }

    /// The index walk from the anchor `a` at `k` (`ColumnSweep::walk`), or from the eigenvalues
    /// that certified it when it was certified from the neighbouring column.
    fn walk_from(
        &self,
        a: &Anchor,
        k: f64,
        ks: &[f64],
        scale: f64,
        start: &mut Option<Vec<Seed>>,
    ) -> Result<Vec<Walked>> {
        match &a.seeds {
            Some(found) => self.walk_tracks(tracks_of(k, found.clone()), ks, scale),
            None => self.walk(a, k, ks, scale, start),
        }
    }

    /// Verdicts and growth rates of the cells `ks` (increasing) into `out`.
    pub fn run(&self, ks: &[f64], out: &mut [(Verdict, f64)]) -> Result<SweepStats> {
        Ok(self.run_after(ks, out, None)?.0)
    }

    /// [`ColumnSweep::run`], and what the column leaves the next one of the same map: at each
    /// cell, the eigenvalues that certified it. With `previous`, the seeds of the neighbouring
    /// column over the same `ks`, each cell is first tried by one step of the index walk
    /// (`ColumnSweep::walk`) from the neighbour's eigenvalues at the same `k` before it is
    /// solved densely at an event (step 5 of the type's docs).
    fn run_after(
        &self,
        ks: &[f64],
        out: &mut [(Verdict, f64)],
        previous: Option<&[CellSeeds]>,
    ) -> Result<(SweepStats, Vec<CellSeeds>)> {
        let from = self.definite_from(ks);
        let mut seeds = vec![None; ks.len()];
        let previous = previous.filter(|p| p.len() == ks.len()).map(|p| &p[..from]);
        let mut stats = self.sweep(&ks[..from], &mut out[..from], previous, &mut seeds[..from])?;
        out[from..].fill((Verdict::Stable, 0.0));
        stats.stable_between += ks.len() - from;
        stats.energy_definite += ks.len() - from;
        Ok((stats, seeds))
    }

    /// The balanced norm of `A'(k)` (the scale of the dense test's tolerances,
    /// [`stability::Spectrum::scale`]), without its eigen-solve.
    fn cell_scale(&self, k: f64) -> f64 {
        let mut a = self.line.reduced_jacobian(k);
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut a);
        a.norm().max(f64::MIN_POSITIVE)
    }

    /// The first index of `ks` (increasing) from which on the energy is certified definite
    /// (step 0 of the type's docs), `ks.len()` if none: the last cell is tried first (`H`
    /// growing with `k`, an earlier cell is definite only if the last one is, so a column whose
    /// last cell fails is left to the sweep at the cost of one factorisation), then the first,
    /// then bisection between a cell that failed and one that passed. The probes decide only
    /// where the certified stretch starts: every cell from the returned one on is stable
    /// whatever the other probes said, since the one returned passed and definiteness there
    /// implies it at every larger `k`; a cell before it that might have passed is swept.
    fn definite_from(&self, ks: &[f64]) -> usize {
        let m = ks.len();
        let form = self.line.pencil();
        if m == 0 || !form.energy_definite(ks[m - 1]) {
            return m;
        }
        if form.energy_definite(ks[0]) {
            return 0;
        }
        let (mut failed, mut passed) = (0, m - 1);
        while passed - failed > 1 {
            let mid = failed + (passed - failed) / 2;
            if form.energy_definite(ks[mid]) {
                passed = mid;
            } else {
                failed = mid;
            }
        }
        passed
    }

    /// Steps 1 to 5 of the type's docs on the cells `ks` (increasing), `previous` the seeds of
    /// the neighbouring column at the same cells (step 5), `seeds` this column's.
    fn sweep(
        &self,
        ks: &[f64],
        out: &mut [(Verdict, f64)],
        previous: Option<&[CellSeeds]>,
        seeds: &mut [CellSeeds],
    ) -> Result<SweepStats> {
        let mut stats = SweepStats::default();
        let m = ks.len();
        if m == 0 {
            return Ok(stats);
        }
        let mut anchors: Vec<Option<Anchor>> = vec![None; m];
        // At `k = 0` below `b = 1` the joints are free and the spectrum degenerate (zero
        // eigenvalues of every free joint): no gap starting there can be inferred, so the
        // anchors start again at the next cell. (Beyond `b = 1` the energy is definite from
        // `k = 0` on and the column never comes here.)
        let first = usize::from(ks[0] == 0.0 && m > 1);
        let mut idx: Vec<usize> = (0..first)
            .chain((first..m).step_by(FIRST_ANCHOR_SPACING))
            .collect();
        if *idx.last().unwrap() != m - 1 {
            idx.push(m - 1);
        }
        for &i in &idx {
            // A regular anchor whose neighbour in the previous column was unstable is tried
            // from its eigenvalues too: a gap from an unstable anchor refines its unstable
            // eigenvalues at every cell whether it is matched or walked.
            let unstable_before = previous
                .and_then(|p| p[i].as_ref())
                .is_some_and(|(_, s)| s.iter().any(|f| f.1 != Track::Axis));
            let a = if i >= first && unstable_before {
                self.event_anchor(ks, i, previous)?
            } else {
                self.anchor(ks[i])?
            };
            out[i] = (a.verdict, a.growth);
            if a.seeds.is_some() {
                count_walked(&mut stats, [&((a.verdict, a.growth), Vec::new())]);
                stats.seeded += 1;
            } else {
                stats.dense += 1;
                if i < first {
                    stats.dense_by_reason.zero_row += 1;
                } else {
                    stats.dense_by_reason.anchors += 1;
                }
            }
            anchors[i] = Some(a);
        }
        // The eigenvalues an index walk started from at each anchor (its seeds for the next
        // column, [`ColumnSweep::run_after`]).
        let mut starts: Vec<Option<Vec<Seed>>> = vec![None; m];
        // Anchors whose index walk inferred no cell, forward (`[0]`) or backward (`[1]`):
        // the walk is not tried from them in that direction again (see step 3 of the type's
        // docs).
        let mut stuck = vec![[false; 2]; m];
        // Gaps to infer, and whether a failure may place its anchors by prediction (not
        // within a gap that a prediction made: every other split halves).
        let mut stack: Vec<(usize, usize, bool)> =
            idx.windows(2).map(|w| (w[0], w[1], true)).collect();
        while let Some((i, j, predict)) = stack.pop() {
            if j - i <= 1 {
                continue;
            }
            let (a, b) = (anchors[i].as_ref().unwrap(), anchors[j].as_ref().unwrap());
            // Spectra are matched across at most `ANCHOR_SPACING` cells (the blind spot of
            // the matching); a longer gap is only walked, or cut.
            let inferred = if j - i > ANCHOR_SPACING {
                Err(Refusal::Wide)
            } else {
                self.infer(a, b, ks[i], ks[j], &ks[i + 1..j])?
            };
            let refused = match inferred {
                Err(reason) => reason,
                Ok((cells, verified, scaled)) => {
                    let tracked = !a.unstable.is_empty();
                    if verified {
                        stats.gaps_verified += j - i - 1;
                    }
                    if scaled {
                        stats.gaps_scaled += j - i - 1;
                    }
                    for (o, c) in out[i + 1..j].iter_mut().zip(cells) {
                        *o = c;
                    }
                    if tracked {
                        stats.tracked += j - i - 1;
                    } else {
                        stats.stable_between += j - i - 1;
                    }
                    continue;
                }
            };
            // The index walk from either end (`ColumnSweep::walk`): the cells it infers are
            // done, and the rest of the gap gets dense anchors at its ends.
            let scale = a.scale.max(b.scale);
            let forward = if stuck[i][0] {
                Vec::new()
            } else {
                self.walk_from(a, ks[i], &ks[i + 1..j], scale, &mut starts[i])?
            };
            stuck[i][0] = forward.is_empty();
            let p = i + 1 + forward.len();
            let backward = if p < j && !stuck[j][1] {
                let rest: Vec<f64> = ks[p..j].iter().rev().copied().collect();
                let cells = self.walk_from(b, ks[j], &rest, scale, &mut starts[j])?;
                stuck[j][1] = cells.is_empty();
                cells
            } else {
                Vec::new()
            };
            if !forward.is_empty() || !backward.is_empty() {
                let q = j - 1 - backward.len();
                count_walked(&mut stats, forward.iter().chain(&backward));
                let cells = (i + 1..p)
                    .zip(forward)
                    .chain((q + 1..j).rev().zip(backward));
                for (c, (cell, found)) in cells {
                    out[c] = cell;
                    seeds[c] = Some((scale, found));
                }
                // The cells left, between the first each walk could not infer.
                let lo = if p > i + 1 { p } else { i };
                let hi = if q + 1 < j { q } else { j };
                for c in [lo, hi] {
                    if anchors[c].is_none() && c <= q && c >= p {
                        let an = self.event_anchor(ks, c, previous)?;
                        out[c] = (an.verdict, an.growth);
                        count_anchor(&mut stats, &an, refused);
                        anchors[c] = Some(an);
                    }
                }
                if hi > lo + 1 {
                    stack.push((lo, hi, predict));
                }
                continue;
            }
            let predicted = if predict {
                self.split(&anchors, a, b, i, j, ks)?
            } else {
                None
            };
            // A gap whose unstable eigenvalue came too near its nearest neighbour (its mirror
            // image, its conjugate) is cut where the neighbourhood would still hold it; its
            // parts keep the gap's own `predict`.
            let approach = predicted
                .is_none()
                .then(|| approach_cut(a, b, i, j, ks))
                .flatten();
            let cuts = predicted
                .clone()
                .or_else(|| approach.map(|c| vec![c]))
                .unwrap_or_else(|| vec![(i + j) / 2]);
            let children_predict = if approach.is_some() {
                predict
            } else {
                predicted.is_none()
            };
            let mut from = i;
            for &c in cuts.iter().chain([&j]) {
                if c != j {
                    let an = self.event_anchor(ks, c, previous)?;
                    out[c] = (an.verdict, an.growth);
                    count_anchor(&mut stats, &an, refused);
                    anchors[c] = Some(an);
                }
                stack.push((from, c, children_predict));
                from = c;
            }
        }
        // The anchors' seeds: the eigenvalues a walk started from, else their unstable ones.
        for (c, a) in anchors.iter().enumerate() {
            if let (Some(a), None, true) = (a, &seeds[c], ks[c] > 0.0) {
                let found = a
                    .seeds
                    .clone()
                    .or_else(|| starts[c].take())
                    .unwrap_or_else(|| {
                        a.unstable
                            .iter()
                            .map(|&z| (z, Track::of_unstable(z), None))
                            .collect()
                    });
                seeds[c] = Some((a.scale, found));
            }
        }
        Ok(stats)
    }

    /// Where a gap `(i, j)` that could not be inferred gets its next dense anchors: the two
    /// cells about the predicted place where the number of unstable eigenvalues changes, if
    /// that can be predicted, else the middle cell. Only the placement of anchors depends on
    /// it (every cell is still judged densely or inferred between two dense anchors), so a
    /// poor prediction costs dense cells, never a verdict.
    ///
    /// The prediction: where `det A'` changes sign between the anchors at exactly one zero
    /// of it ([`KLine::divergence_stiffnesses`]), that zero; otherwise, between a stable and an
    /// unstable anchor, the zero of the straight line through the growth rates squared at the
    /// unstable one and the next anchor beyond it (near a divergence or a Krein collision at
    /// `k*` the growth rate squared grows like `k - k*`), when that anchor is unstable the same
    /// way. The two cells are dense anchors whose own gaps are bisected at their middle if
    /// they still cannot be inferred.
    fn split(
        &self,
        anchors: &[Option<Anchor>],
        a: &Anchor,
        b: &Anchor,
        i: usize,
        j: usize,
        ks: &[f64],
    ) -> Result<Option<Vec<usize>>> {
        let divergence = a.det_sign != b.det_sign && a.det_sign != 0.0 && b.det_sign != 0.0;
        if j - i < 4 || (a.unstable.len() == b.unstable.len() && !divergence) {
            return Ok(None);
        }
        let (ka, kb) = (ks[i], ks[j]);
        let predicted = if divergence {
            let zeros: Vec<f64> = self
                .line
                .divergence_stiffnesses()
                .iter()
                .copied()
                .filter(|&z| z > ka && z < kb)
                .collect();
            match zeros.as_slice() {
                [z] => Some(*z),
                _ => None,
            }
        } else {
            None
        };
        // Otherwise from the growth rates: between a stable and an unstable anchor, the
        // straight line through `g^2` at the unstable one and the next anchor beyond it.
        let predicted = predicted.or_else(|| {
            let (u, ku, beyond) = match (a.verdict.is_stable(), b.verdict.is_stable()) {
                (true, false) => (
                    b,
                    kb,
                    anchors[j + 1..]
                        .iter()
                        .zip(&ks[j + 1..])
                        .find(|x| x.0.is_some()),
                ),
                (false, true) => (
                    a,
                    ka,
                    anchors[..i]
                        .iter()
                        .zip(&ks[..i])
                        .rev()
                        .find(|x| x.0.is_some()),
                ),
                _ => return None,
            };
            let (far, kf) = beyond?;
            let far = far.as_ref()?;
            if far.verdict != u.verdict {
                return None;
            }
            let (g0, g1) = (u.growth * u.growth, far.growth * far.growth);
            let slope = (g1 - g0) / (kf - ku);
            let k = ku - g0 / slope;
            (slope.is_finite() && slope != 0.0 && k.is_finite()).then_some(k)
        });
        let Some(k) = predicted.filter(|&k| k > ka && k < kb) else {
            return Ok(None);
        };
        // The cells about `k`, strictly inside the gap.
        let c = ks[i + 1..j].partition_point(|&x| x < k) + i;
        let cuts: Vec<usize> = [c, c + 1].into_iter().filter(|&x| x > i && x < j).collect();
        Ok((!cuts.is_empty()).then_some(cuts))
    }

    /// The cells strictly between anchors `a` (at `ka`) and `b` (at `kb`), or `None` when the
    /// gap cannot be inferred (see the type's docs).
    fn infer(
        &self,
        a: &Anchor,
        b: &Anchor,
        ka: f64,
        kb: f64,
        between: &[f64],
    ) -> Result<std::result::Result<InferredGap, Refusal>> {
        let scale = a.scale.max(b.scale).max(f64::MIN_POSITIVE);
        let clear = CLEAR_MARGIN * stability::LINEAR_TOLERANCE * scale;
        let n_unstable = a.unstable.len();
        if n_unstable != b.unstable.len() {
            return Ok(Err(if a.verdict.is_stable() || b.verdict.is_stable() {
                Refusal::CountStableUnstable
            } else {
                Refusal::CountUnstable
            }));
        }
        if a.det_sign != b.det_sign || a.det_sign == 0.0 {
            return Ok(Err(Refusal::DetSign));
        }
        if a.seeds.is_some() || b.seeds.is_some() {
            return Ok(Err(Refusal::Seeded));
        }
        if a.all.len() != b.all.len() {
            return Ok(Err(Refusal::Moved));
        }
        // Match the spectra one to one: sorted by (Im, Re) after rounding-level Re on the axis
        // was set to 0 by the dense test, each eigenvalue of `a` must be the nearest of `b` and
        // move by at most a fraction of its distance to every other one.
        let Some((pairs, verified, scaled)) = match_spectra(&a.all, &b.all, [ka, kb]) else {
            return Ok(Err(Refusal::Moved));
        };
        // The certified sign of `det A'` at every cell first (`O(N)` each).
        if between
            .iter()
            .any(|&k| self.line.determinant_sign(k) != Some(a.det_sign))
        {
            return Ok(Err(Refusal::DetSign));
        }
        // Unstable eigenvalues: their partners at `b` and neighbourhood radii.
        let mut unstable = Vec::with_capacity(n_unstable);
        for &za in &a.unstable {
            let Some(&(_, zb, radius)) = pairs.iter().find(|p| p.0 == za) else {
                return Ok(Err(Refusal::Moved));
            };
            if zb.re <= 0.0 || (za.im == 0.0) != (zb.im == 0.0) {
                return Ok(Err(Refusal::Moved));
            }
            unstable.push((za, zb, radius));
        }
        if unstable.len() > MAX_TRACKED {
            return Ok(Err(Refusal::Tracked));
        }
        // Every unstable anchor eigenvalue clearly off the axis (and a complex one clearly
        // off the real line, so that its kind is certain).
        let clearly = |z: &Complex<f64>| z.re > clear && (z.im == 0.0 || z.im > clear);
        if !unstable
            .iter()
            .all(|(za, zb, _)| clearly(za) && clearly(zb))
        {
            return Ok(Err(Refusal::Tracked));
        }
        let tracks = unstable;
        let n_unstable = tracks.len();
        let mut cells = Vec::with_capacity(between.len());
        if tracks.is_empty() && verified.is_empty() {
            cells.resize(between.len(), (Verdict::Stable, 0.0));
            return Ok(Ok((cells, false, scaled)));
        }
        let mut vectors: Vec<Option<DVector<Complex<f64>>>> = vec![None; n_unstable];
        let mut gap_vectors: Vec<Option<DVector<Complex<f64>>>> = vec![None; 2 * verified.len()];
        // The converged eigenvalues so far, from the anchor at `ka`: the shifts of the next
        // cell ([`Path::shift`]).
        let mut paths: Vec<Path> = tracks.iter().map(|t| Path::new(ka, t.0)).collect();
        let mut gap_paths: Vec<Path> = verified
            .iter()
            .flat_map(|(wa, _)| [1, 2].map(|l| Path::new(ka, Complex::new(0.0, wa[l]))))
            .collect();
        let tol_lin = stability::LINEAR_TOLERANCE * scale;
        let family = self.family()?;
        let mut pencil = family.at(ka);
        for &k in between {
            family.set(k, &mut pencil);
            let t = (k - ka) / (kb - ka);
            // The two frequencies of each verified gap: refined (shifted to their values at
            // the cells before, extrapolated), they must be on the axis (to the dense test's
            // linear tolerance) and each the nearest to its interpolated value (within a
            // quarter of its interpolated gaps to both neighbours), so that the gap is open at
            // this cell.
            for (c, (wa, wb)) in verified.iter().enumerate() {
                let w: Vec<f64> = (0..4).map(|l| wa[l] + (wb[l] - wa[l]) * t).collect();
                for (slot, l) in [1usize, 2].into_iter().enumerate() {
                    let reach = 0.25 * (w[l] - w[l - 1]).min(w[l + 1] - w[l]);
                    let path = &mut gap_paths[2 * c + slot];
                    let shift = Complex::new(0.0, path.shift(k, Complex::new(0.0, w[l])).im);
                    let start = gap_vectors[2 * c + slot].take();
                    let Some((theta, x)) = refine(&pencil, shift, start, false, scale) else {
                        return Ok(Err(Refusal::VerifiedGap));
                    };
                    if !(theta.re.abs() <= tol_lin && (theta.im - w[l]).abs() <= reach) {
                        return Ok(Err(Refusal::VerifiedGap));
                    }
                    path.push(k, theta);
                    gap_vectors[2 * c + slot] = Some(x);
                }
            }
            if tracks.is_empty() {
                cells.push((Verdict::Stable, 0.0));
                continue;
            }
            let mut best: Option<(f64, bool)> = None;
            let mut rates: Vec<(f64, bool)> = Vec::with_capacity(n_unstable);
            for (c, &(za, zb, radius)) in tracks.iter().enumerate() {
                // The neighbourhood's centre (interpolated between the anchors) and the shift
                // (extrapolated from the converged values at the cells before).
                let predicted = za + (zb - za) * t;
                let real = za.im == 0.0;
                let shift = paths[c].shift(k, predicted);
                let Some((theta, x)) = refine(&pencil, shift, vectors[c].take(), real, scale)
                else {
                    return Ok(Err(Refusal::Tracked));
                };
                if (theta - predicted).norm() > radius || !clearly(&theta) {
                    return Ok(Err(Refusal::Tracked));
                }
                paths[c].push(k, theta);
                vectors[c] = Some(x);
                rates.push((theta.re, real));
                if best.is_none_or(|(g, _)| theta.re > g) {
                    best = Some((theta.re, real));
                }
            }
            let (g, real) = best.unwrap();
            // The kind must not hang on rounding: a close runner-up of the other kind defers.
            if rates
                .iter()
                .any(|&(r, kind)| kind != real && (g - r) <= KIND_MARGIN * g)
            {
                return Ok(Err(Refusal::Tracked));
            }
            let v = if real {
                Verdict::Divergence
            } else {
                Verdict::Flutter
            };
            cells.push((v, g));
        }
        Ok(Ok((cells, !verified.is_empty(), scaled)))
    }
}

/// An eigenvalue followed by `ColumnSweep::walk`: its converged values, its last eigenvector,
/// and its kind.
type WalkTrack = (Path, Option<DVector<Complex<f64>>>, Track);

/// An eigenvalue that certified a cell (a dense anchor's unstable one, or one an index walk
/// found there): its value, its kind and its eigenvector (none for an anchor's own). What a
/// column of a map leaves the next ([`ColumnSweep::run_after`]).
type Seed = (Complex<f64>, Track, Option<DVector<Complex<f64>>>);

/// A cell's seeds and the scale they were judged with, if any.
type CellSeeds = Option<(f64, Vec<Seed>)>;

/// A cell inferred by the index walk, and the eigenvalues that certified it.
type Walked = ((Verdict, f64), Vec<Seed>);

/// The seeds of the tracks `tracks` at their last values.
fn seeds_of(tracks: &[WalkTrack]) -> Vec<Seed> {
    tracks
        .iter()
        .map(|(path, x, kind)| (path.points[2].1, *kind, x.clone()))
        .collect()
}

/// Index-walk tracks starting at `k` from the seeds `seeds`.
fn tracks_of(k: f64, seeds: Vec<Seed>) -> Vec<WalkTrack> {
    seeds
        .into_iter()
        .map(|(z, kind, x)| (Path::new(k, z), x, kind))
        .collect()
}

/// Counts an anchor placed at an event: a dense cell (refused for `reason`), or one certified
/// from the neighbouring column.
fn count_anchor(stats: &mut SweepStats, an: &Anchor, reason: Refusal) {
    if an.seeds.is_some() {
        count_walked(stats, [&((an.verdict, an.growth), Vec::new())]);
        stats.seeded += 1;
    } else {
        stats.dense += 1;
        stats.dense_by_reason.count(reason, 1);
    }
}

/// Adds walked cells to the stable or tracked counts of `stats` (and to `walked`).
fn count_walked<'a>(stats: &mut SweepStats, cells: impl IntoIterator<Item = &'a Walked>) {
    for (cell, _) in cells {
        if cell.0.is_stable() {
            stats.stable_between += 1;
        } else {
            stats.tracked += 1;
        }
        stats.walked += 1;
    }
}

/// The kind of an eigenvalue followed by `ColumnSweep::walk`: an unstable real or complex one
/// (weight 1 or 2 in the index), or one on the axis of negative Krein signature (weight 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Track {
    Real,
    Complex,
    Axis,
}

impl Track {
    /// The kind of an unstable eigenvalue `z` (`Re > 0`, `Im >= 0`).
    fn of_unstable(z: Complex<f64>) -> Self {
        if z.im == 0.0 {
            Track::Real
        } else {
            Track::Complex
        }
    }
}

/// At most this many eigenvalues on the axis of negative Krein signature are followed by
/// `ColumnSweep::walk` (`k_i^-` of the anchor); an anchor with more is not walked from.
pub const MAX_AXIS_TRACKED: usize = 2;

/// The lowest frequencies on the axis of an anchor searched for those of negative Krein
/// signature (`ColumnSweep::walk`).
pub const AXIS_CANDIDATES: usize = 8;

/// An eigenvalue near the axis counts as on it with negative Krein signature when the Krein
/// slope of its eigenvector ([`crate::krein::KreinPencil::krein_slope`], in `[-1, 1]`) exceeds
/// this: off the axis the slope is 0, and near a Krein collision the colliding eigenvectors'
/// slopes tend to 0, so the margin keeps the walk away from collisions. (The slow modes'
/// slopes are ~1e-3 at N = 64.)
pub const KREIN_SLOPE_MARGIN: f64 = 1e-5;

/// The weight of unstable eigenvalues (`Re > 0`, `Im >= 0`) in the Hamiltonian-Krein index
/// (`ColumnSweep::walk`): 1 for a real one (`k_r`), 2 for a complex one (`2 k_c`).
fn index_weight(unstable: &[Complex<f64>]) -> usize {
    unstable
        .iter()
        .map(|z| if z.im == 0.0 { 1 } else { 2 })
        .sum()
}

/// `(-1)^n`: the sign of the determinant of a symmetric matrix with `n` negative eigenvalues.
/// `det A' = det(J H)` (similar matrices) and `det J = 1` (canonical), so the certified sign of
/// `det A'` is `(-1)^n(H)`, and `ColumnSweep::walk` requires it of the index bound too.
fn parity_sign(n: usize) -> f64 {
    if n.is_multiple_of(2) { 1.0 } else { -1.0 }
}

/// Relative slack of the count of zeros of `det A'` above a stiffness in
/// `ColumnSweep::index_bound`: far above the rounding of the eigenvalues of `W` (~1e-12
/// relative), so that a zero just above `k` is never missed.
pub const INDEX_COUNT_SLACK: f64 = 1e-6;

/// Keeps `approach_cut` inside the neighbourhood it aims for: the cut is placed where the
/// model predicts this fraction of the largest move that the neighbourhood allows.
pub const APPROACH_SAFETY: f64 = 0.8;

/// Where a gap `(i, j)` whose anchors have the same unstable eigenvalues in number, but one of
/// which moves between them by more than half its distance to its nearest neighbour (so that
/// `match_spectra` refuses it), gets its next dense anchor: near the end where that distance
/// `2 q` is smaller, at the last cell whose move the neighbourhood there still holds, when
/// that is nearer than the middle. `None` otherwise (the caller halves the gap).
///
/// Near the place where such an eigenvalue meets its neighbour (a divergence just past its
/// onset and its mirror image, both `~ sqrt(k - k*)`; a flutter eigenvalue near a collision
/// with its conjugate or its mirror), `q^2` is close to affine in `k`. With `q^2` interpolated
/// between the anchors and the move taken as the change of `q`, the move from the near end
/// (`q_a < q_b`, say) stays within the neighbourhood `q_a` while `q <= 2 q_a`, that is up to
/// the fraction `t = 3 q_a^2 / (q_b^2 - q_a^2)` of the gap (times [`APPROACH_SAFETY`]). A
/// divergence tail then costs dense cells at distances growing fourfold from its onset
/// rather than at every halving. Like [`ColumnSweep::split`] this only places dense cells:
/// every cell is still judged densely or inferred between two dense anchors.
fn approach_cut(a: &Anchor, b: &Anchor, i: usize, j: usize, ks: &[f64]) -> Option<usize> {
    if j - i < 4
        || a.unstable.is_empty()
        || a.unstable.len() != b.unstable.len()
        || a.det_sign != b.det_sign
    {
        return None;
    }
    let nearest = |s: &[Complex<f64>], z: Complex<f64>| {
        s.iter()
            .filter(|&&w| w != z)
            .map(|w| (w - z).norm())
            .fold(f64::INFINITY, f64::min)
    };
    // The first unstable eigenvalue whose move exceeds its neighbourhood: `t` from `a`'s end
    // (`from_a`) or from `b`'s.
    let (t, from_a) = a.unstable.iter().find_map(|&za| {
        let zb = b
            .unstable
            .iter()
            .copied()
            .min_by(|x, y| (x - za).norm().total_cmp(&(y - za).norm()))?;
        let (qa, qb) = (0.5 * nearest(&a.all, za), 0.5 * nearest(&b.all, zb));
        if !(qa.is_finite() && qb.is_finite()) || (zb - za).norm() <= qa.min(qb) {
            return None;
        }
        let (near, far) = (qa.min(qb), qa.max(qb));
        let t = APPROACH_SAFETY * 3.0 * near * near / (far * far - near * near);
        (t.is_finite() && t < 0.5).then_some((t, qa < qb))
    })?;
    let (ka, kb) = (ks[i], ks[j]);
    let inside = &ks[i + 1..j];
    let c = if from_a {
        // The last cell at most `t` of the gap from `a` (the first cell if none is).
        let k = ka + t * (kb - ka);
        i + inside.partition_point(|&x| x <= k).max(1)
    } else {
        let k = kb - t * (kb - ka);
        (i + 1 + inside.partition_point(|&x| x < k)).min(j - 1)
    };
    (c > i && c < j && c != (i + j) / 2).then_some(c)
}

/// The last three converged values `(k, lambda)` of an eigenvalue followed through a gap (the
/// anchor's first), for the shift of its inverse iteration at the next cell: a smooth
/// eigenvalue path is extrapolated to `O(h^3)` by the parabola through three cells `h` apart,
/// where the straight line between the anchors (`32 h` apart) misses it by `O((32 h)^2)`; a
/// shift that close lets inverse iteration converge in a step or two. Only the shift comes from
/// here: the neighbourhood an eigenvalue must stay in is still centred on the interpolation
/// between the anchors, so a poor extrapolation costs iterations, never a verdict.
#[derive(Debug, Clone, Copy)]
struct Path {
    points: [(f64, Complex<f64>); 3],
    len: usize,
}

impl Path {
    fn new(k: f64, z: Complex<f64>) -> Self {
        Path {
            points: [(k, z); 3],
            len: 1,
        }
    }

    fn push(&mut self, k: f64, z: Complex<f64>) {
        self.points.rotate_left(1);
        self.points[2] = (k, z);
        self.len = (self.len + 1).min(3);
    }

    /// The shift at `k`: `fallback` (the interpolation between the anchors) from the anchor
    /// alone, else the line through the last two values or the parabola through the last three
    /// (Lagrange form).
    fn shift(&self, k: f64, fallback: Complex<f64>) -> Complex<f64> {
        let [(k0, z0), (k1, z1), (k2, z2)] = self.points;
        let z = match self.len {
            1 => fallback,
            2 => z2 + (z2 - z1) * ((k - k2) / (k2 - k1)),
            _ => {
                let l0 = (k - k1) * (k - k2) / ((k0 - k1) * (k0 - k2));
                let l1 = (k - k0) * (k - k2) / ((k1 - k0) * (k1 - k2));
                let l2 = (k - k0) * (k - k1) / ((k2 - k0) * (k2 - k1));
                z0 * l0 + z1 * l1 + z2 * l2
            }
        };
        if z.re.is_finite() && z.im.is_finite() {
            z
        } else {
            fallback
        }
    }
}

/// The inferred cells of a gap, and whether a gap between frequencies on the axis was verified
/// cell by cell for them ([`SweepStats::gaps_verified`]), and whether a gap passed only once
/// scaled by `k^(-1/2)` ([`SweepStats::gaps_scaled`]).
type InferredGap = (Vec<(Verdict, f64)>, bool, bool);

/// An eigenvalue at one anchor, its partner at the next, and the radius it must stay within.
type MatchedPair = (Complex<f64>, Complex<f64>, f64);

/// A gap between neighbouring frequencies on the imaginary axis that changes by more than
/// [`SPECTRAL_MATCH_FRACTION`] between two anchors: `[below, lo, hi, above]` at each anchor
/// (`lo`, `hi` the frequencies bounding the gap, `below` and `above` their other neighbours,
/// the mirror image `-lo` or infinity at the ends).
type VerifiedGap = ([f64; 4], [f64; 4]);

/// Matches two spectra of the same size one to one for [`ColumnSweep`], or `None`.
///
/// * Eigenvalues on the imaginary axis (`Re = 0` exactly: the dense test sets the rounding-level
///   real parts of those it judged on the axis to 0), `lambda = i omega` with `omega > 0`, are
///   matched in sorted order. Two of them can only collide where their gap closes, so every gap
///   between neighbours must be positive at both anchors and change between them by at most
///   [`SPECTRAL_MATCH_FRACTION`] of its smaller value: the gaps then stay open unless one
///   shrinks and grows again within the gap (see the constant's docs). A gap that changes by
///   more (the slow modes near a divergence end move by large fractions of their spacing) is
///   returned, with its neighbours, as a [`VerifiedGap`] (at most [`MAX_VERIFIED_GAPS`]): the
///   caller refines its two eigenvalues at every cell between and requires them on the axis
///   and apart, so that the gap is open at every cell. The lowest frequency's distance `2
///   omega` to its mirror image needs neither: it closes only in a divergence, which changes
///   the certified sign of `det A'` that the caller checks at every cell.
///   A gap `g` may instead pass the same test as `g / k^(1/2)` at the anchors' stiffnesses
///   `ks` (both positive): it closes exactly where the scaled gap does, and on a soft chain
///   (small `k`) every frequency of the joint modes grows like `k^(1/2)`, so their gaps grow
///   by large fractions while their scaled gaps hardly move. The third value returned says
///   whether some gap passed only so.
/// * Every other eigenvalue `za` of `a` in the closed upper half plane off the axis is paired
///   with its nearest `zb` of `b`; the pairing must be one to one and each must move by at most
///   [`SPECTRAL_MATCH_FRACTION`] of its distance `d` to every other eigenvalue of either
///   spectrum; returns `(za, zb, radius)` with `radius = SPECTRAL_MATCH_FRACTION * d` for them.
fn match_spectra(
    a: &[Complex<f64>],
    b: &[Complex<f64>],
    ks: [f64; 2],
) -> Option<(Vec<MatchedPair>, Vec<VerifiedGap>, bool)> {
    let axis = |s: &[Complex<f64>]| -> Option<Vec<f64>> {
        if s.iter().any(|z| z.re == 0.0 && z.im == 0.0) {
            return None;
        }
        let mut w: Vec<f64> = s
            .iter()
            .filter(|z| z.re == 0.0 && z.im > 0.0)
            .map(|z| z.im)
            .collect();
        w.sort_by(f64::total_cmp);
        Some(w)
    };
    let (wa, wb) = (axis(a)?, axis(b)?);
    if wa.len() != wb.len() {
        return None;
    }
    let mut risky = Vec::new();
    let mut scaled = false;
    // The gaps divided by `k^(1/2)` at each anchor.
    let (ra, rb) = (ks[0].sqrt(), ks[1].sqrt());
    for j in 0..wa.len() {
        let gap = |w: &[f64]| if j == 0 { 2.0 * w[0] } else { w[j] - w[j - 1] };
        let (ga, gb) = (gap(&wa), gap(&wb));
        if !(ga > 0.0 && gb > 0.0) {
            return None;
        }
        // The lowest pair meets its mirror image only in a divergence, which changes the sign
        // of `det A'` at the first cell past it: the caller checks that sign at every cell.
        if j == 0 || (gb - ga).abs() <= SPECTRAL_MATCH_FRACTION * ga.min(gb) {
            continue;
        }
        let (sa, sb) = (ga / ra, gb / rb);
        if ra > 0.0 && rb > 0.0 && (sb - sa).abs() <= SPECTRAL_MATCH_FRACTION * sa.min(sb) {
            scaled = true;
            continue;
        }
        // A gap that changes more: its two eigenvalues are verified at every cell between.
        let around = |w: &[f64]| -> [f64; 4] {
            let below = if j >= 2 { w[j - 2] } else { -w[j - 1] };
            let above = w.get(j + 1).copied().unwrap_or(f64::INFINITY);
            [below, w[j - 1], w[j], above]
        };
        risky.push((around(&wa), around(&wb)));
        if risky.len() > MAX_VERIFIED_GAPS {
            return None;
        }
    }
    let off = |s: &[Complex<f64>]| -> Vec<Complex<f64>> {
        s.iter()
            .copied()
            .filter(|z| z.re != 0.0 && z.im >= 0.0)
            .collect()
    };
    let (oa, ob) = (off(a), off(b));
    if oa.len() != ob.len() {
        return None;
    }
    let mut used = vec![false; ob.len()];
    let mut out = Vec::with_capacity(oa.len());
    for &za in &oa {
        let (j, &zb) = ob
            .iter()
            .enumerate()
            .min_by(|x, y| (x.1 - za).norm().total_cmp(&(y.1 - za).norm()))?;
        if used[j] {
            return None;
        }
        used[j] = true;
        let dist = |s: &[Complex<f64>], z: Complex<f64>| {
            s.iter()
                .filter(|&&w| w != z)
                .map(|w| (w - z).norm())
                .fold(f64::INFINITY, f64::min)
        };
        let radius = SPECTRAL_MATCH_FRACTION * dist(a, za).min(dist(b, zb));
        // Within the radius (a NaN fails too).
        let within = (zb - za).norm() <= radius;
        if !within {
            return None;
        }
        out.push((za, zb, radius));
    }
    Some((out, risky, scaled))
}

/// Refines an eigenvalue of `A'` near `shift` by inverse iteration with that fixed shift (one
/// factorisation of the quadratic pencil of `A'`, [`QuadraticPencil`]: size N + 1 where
/// `A' - shift I` is 2N; real arithmetic for a real eigenvalue), from `start` or a fixed
/// generic vector; returns the Rayleigh quotient and the unit eigenvector once the residual
/// `|A' x - theta x|` is below [`REFINE_RESIDUAL`]` * scale`, or `None`.
fn refine(
    pencil: &crate::pencil::QuadraticPencil,
    shift: Complex<f64>,
    start: Option<DVector<Complex<f64>>>,
    real: bool,
    scale: f64,
) -> Option<(Complex<f64>, DVector<Complex<f64>>)> {
    let n = pencil.dim();
    let generic = || DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.0));
    if real {
        let mut x: DVector<f64> = start
            .map(|v| v.map(|z| z.re))
            .unwrap_or_else(|| generic().map(|z| z.re));
        let (theta, x) = inverse_iteration(pencil, shift.re, &mut x, scale)?;
        Some((Complex::new(theta, 0.0), x.map(|v| Complex::new(v, 0.0))))
    } else {
        let mut x = start.unwrap_or_else(generic);
        let (theta, x) = inverse_iteration(pencil, shift, &mut x, scale)?;
        Some((theta, x))
    }
}

fn inverse_iteration<T>(
    pencil: &crate::pencil::QuadraticPencil,
    shift: T,
    x: &mut DVector<T>,
    scale: f64,
) -> Option<(T, DVector<T>)>
where
    T: nalgebra::ComplexField<RealField = f64> + Copy,
{
    let norm = x.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    x.unscale_mut(norm);
    // Iterate until converged, `REFINE_ITERATIONS` steps, or `REFINE_PATIENCE + 1` steps in a
    // row that fail to halve the best residual (a residual that rises for a step is a
    // non-normal transient, not stagnation: see the constant), keeping the best iterate. If
    // that is above `POLISH_RESIDUAL * scale` (a shift far from the eigenvalue against its
    // neighbours), once more from the best iterate with its Rayleigh quotient as the shift,
    // unless that moves the shift by less than `POLISH_MOVE` times its residual.
    let mut best: Option<(f64, T, DVector<T>)> = None;
    let mut shift = shift;
    for round in 0..2 {
        let lu = pencil.factor(shift);
        let mut stalled = 0;
        for _ in 0..REFINE_ITERATIONS {
            let y = lu.solve(x)?;
            let norm = y.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return None;
            }
            *x = y.unscale(norm);
            let ax = pencil.apply(x);
            let theta = x.dotc(&ax);
            let residual = (ax - &*x * theta).norm();
            let improved = best.as_ref().is_none_or(|b| residual < 0.5 * b.0);
            if best.as_ref().is_none_or(|b| residual < b.0) {
                best = Some((residual, theta, x.clone()));
            }
            stalled = if improved { 0 } else { stalled + 1 };
            if stalled > REFINE_PATIENCE || residual <= REFINE_CONVERGED * scale {
                break;
            }
        }
        match &best {
            Some((residual, theta, v))
                if round == 0
                    && *residual > POLISH_RESIDUAL * scale
                    && (*theta - shift).modulus() > POLISH_MOVE * *residual =>
            {
                shift = *theta;
                *x = v.clone();
            }
            _ => break,
        }
    }
    best.filter(|b| b.0 <= REFINE_RESIDUAL * scale)
        .map(|(_, theta, x)| (theta, x))
}

/// Bisection steps of [`edge_in_b`] when a request names none: the end is then located to
/// `2^-30` of the bracket it started from.
pub const EDGE_BISECTIONS: usize = 30;

/// Most bisection steps [`edge_in_b`] accepts: after 60 halvings a bracket in `[B_MIN, B_MAX]`
/// is below the spacing of doubles near `b`, so further steps change nothing.
pub const EDGE_BISECTIONS_MAX: usize = 60;

/// Where a stable region ends in `b` at a fixed uniform stiffness `k`.
///
/// `(b_stable, k)` is a stable point and `(b_unstable, k)` an unstable one (the caller's
/// claim: a column inside the region and the first beyond its end, say; it is not re-checked).
/// Between them the verdict of the dense test ([`stability::spectrum`], the verdict of
/// `eigen`) is bisected `steps` times, each halving the bracket, and the middle of the final
/// bracket is returned: a `b` within `|b_unstable - b_stable| 2^-(steps + 1)` of a point where
/// the verdict changes. The map draws the stable region's edge to it instead of stopping at the
/// last column whose intervals were searched (a region that closes at `b = 1`, where `m1 = m2`,
/// is drawn to `b = 1` whatever the column spacing).
pub fn edge_in_b(
    links: usize,
    k: f64,
    b_stable: f64,
    b_unstable: f64,
    steps: usize,
    fluid: crate::params::Fluid,
) -> Result<f64> {
    check_range("k", k, 0.0, limits::K_MAX)?;
    check_range(
        "b of the stable point",
        b_stable,
        limits::B_MIN,
        limits::B_MAX,
    )?;
    check_range(
        "b of the unstable point",
        b_unstable,
        limits::B_MIN,
        limits::B_MAX,
    )?;
    check_count("bisection steps", steps, 1, EDGE_BISECTIONS_MAX)?;
    check_cost("bisection steps", links, steps as f64)?;
    // Each step builds the model at a new b; the coupled expansion costs most at an end.
    let worst_end = if fluid.hydro == crate::params::Hydro::Coupled
        && crate::hydro::expansion_cost(links, b_stable, fluid.gap)
            < crate::hydro::expansion_cost(links, b_unstable, fluid.gap)
    {
        b_unstable
    } else {
        b_stable
    };
    check_fluid_cost(
        "bisection steps",
        links,
        fluid,
        std::iter::repeat_n(worst_end, steps),
    )?;
    let stable = |b: f64| -> Result<bool> {
        let model = Model::uniform(links, b, k)?.with_fluid(fluid)?;
        Ok(stability::spectrum(&model)?.verdict.is_stable())
    };
    let (mut s, mut u) = (b_stable, b_unstable);
    for _ in 0..steps {
        let mid = 0.5 * (s + u);
        if mid == s || mid == u {
            break;
        }
        if stable(mid)? {
            s = mid;
        } else {
            u = mid;
        }
    }
    Ok(0.5 * (s + u))
}

/// The stable intervals at one `b` of a boundary computation.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryColumn {
    /// The aspect ratio.
    pub b: f64,
    /// Stable `k`-intervals `[lo, hi]` in `(0, k_max]`.
    pub intervals: Vec<[f64; 2]>,
}

/// Boundary curves: the stable intervals in `(0, k_max]` at every `b` of the axis, by
/// continuation in `b` ([`crate::boundary::continued_intervals`]): every end equals the
/// per-column search of [`KLine::stable_intervals`] to its root-finding accuracy.
pub fn boundary_curves(links: usize, b: &Axis, k_max: f64) -> Result<Vec<BoundaryColumn>> {
    boundary_curves_in(links, b, k_max, crate::params::Fluid::default())
}

/// [`boundary_curves`] in the fluid model `fluid`.
pub fn boundary_curves_in(
    links: usize,
    b: &Axis,
    k_max: f64,
    fluid: crate::params::Fluid,
) -> Result<Vec<BoundaryColumn>> {
    crate::params::check_positive("k_max", k_max, limits::K_MAX_SEARCH)?;
    check_boundary_cost(links, b.count)?;
    let bs = b.values();
    let columns = crate::boundary::continued_intervals_in(links, &bs, k_max, fluid)?;
    Ok(bs
        .into_iter()
        .zip(columns)
        .map(|(b, intervals)| BoundaryColumn { b, intervals })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_values_and_validation() {
        let a = Axis::k(0.0, 1.0, 5).unwrap();
        assert_eq!(a.values(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert!(Axis::k(1.0, 0.0, 5).is_err());
        assert!(Axis::k(0.0, 1.0, 0).is_err());
        assert!(Axis::b(0.0, 1.0, 3).is_err());
        assert!(Axis::k(f64::NAN, 1.0, 3).is_err());
        assert_eq!(Axis::k(0.5, 0.5, 1).unwrap().values(), vec![0.5]);
    }

    #[test]
    fn map_cells_match_pointwise_verdicts() {
        let b = Axis::b(0.1, 0.5, 3).unwrap();
        let k = Axis::k(0.1, 0.9, 4).unwrap();
        let m = stability_map(2, &b, &k).unwrap();
        for (ik, &kv) in m.k.iter().enumerate() {
            for (ib, &bv) in m.b.iter().enumerate() {
                let s =
                    crate::stability::spectrum(&crate::Model::uniform(2, bv, kv).unwrap()).unwrap();
                assert_eq!(s.verdict, m.verdict[ik * 3 + ib]);
                assert!((s.growth_rate - m.growth_rate[ik * 3 + ib]).abs() < 1e-9);
            }
        }
    }

    /// Every cell of the swept map equals the dense per-cell test, and the sweep did infer.
    fn sweep_equals_dense(links: usize, b: (f64, f64, usize), k: (f64, f64, usize)) -> SweepStats {
        let b = Axis::b(b.0, b.1, b.2).unwrap();
        let k = Axis::k(k.0, k.1, k.2).unwrap();
        let (fast, stats) = stability_map_with_stats(links, &b, &k).unwrap();
        let dense = stability_map_dense(links, &b, &k).unwrap();
        for i in 0..fast.verdict.len() {
            let (ib, ik) = (i % b.count, i / b.count);
            let (g1, g2) = (fast.growth_rate[i], dense.growth_rate[i]);
            let at = format!("N={links} b={} k={}", fast.b[ib], fast.k[ik]);
            assert_eq!(fast.verdict[i], dense.verdict[i], "{at}: {g1} vs {g2}");
            // Growth rates agree to the dense solve's own accuracy: its backward error is about
            // dim * eps * s (s the balanced norm of A'), 1e-12 s leaves a factor of ~20.
            let close = |scale: f64| (g1 - g2).abs() <= 1e-9 * g2.abs() + 1e-12 * scale;
            if !close(1.0) {
                let line = KLine::new(links, fast.b[ib]).unwrap();
                let scale = line.spectrum(fast.k[ik]).unwrap().scale;
                assert!(close(scale), "{at}: {g1} vs {g2}, scale {scale}");
            }
        }
        assert_eq!(
            stats.dense + stats.stable_between + stats.tracked,
            b.count * k.count
        );
        stats
    }

    #[test]
    fn swept_maps_equal_the_dense_map_on_every_cell() {
        // Grids that cross the stable window, its flutter and divergence sides and b = 1.
        for (links, b, k) in [
            (4, (0.05, 1.4, 12), (0.0, 6.0, 97)),
            (8, (0.05, 1.4, 10), (0.0, 10.0, 97)),
            (16, (0.05, 1.4, 4), (0.0, 40.0, 161)),
            (32, (0.1, 1.2, 3), (20.0, 140.0, 97)),
            // The page's default k range at N = 64 (state::default_k_range), window included.
            (64, (0.2, 0.9, 2), (0.0, 1700.0, 65)),
        ] {
            let stats = sweep_equals_dense(links, b, k);
            let cells = b.2 * k.2;
            // The sweep must actually have inferred a good share of the cells (these grids are
            // coarse in k, which makes inference harder than on a page's grid).
            assert!(
                (stats.stable_between + stats.tracked) * 3 > cells,
                "N={links}: {stats:?} of {cells} cells"
            );
            eprintln!("N={links}: {stats:?} of {cells}");
        }
    }

    #[test]
    fn cells_certified_from_the_neighbouring_column_equal_the_dense_map() {
        // Grids of several columns coarse in k, b about 0.05 apart (as on the benchmark's
        // N = 64 grid, 32 rows over [0, 480], and its like for N = 16 and 32): most anchors placed at events, and the
        // regular anchors of unstable cells, are certified by one step of the index walk from
        // the eigenvalues of the column before instead of a dense solve. Every cell must equal
        // the dense map, and the seeded cells must have saved dense solves.
        for (links, b, k) in [
            (16, (0.2, 0.5, 7), (0.0, 30.0, 48)),
            (32, (0.2, 0.45, 6), (0.0, 120.0, 40)),
            (64, (0.2, 0.45, 6), (0.0, 480.0, 32)),
        ] {
            let stats = sweep_equals_dense(links, b, k);
            eprintln!("N={links}: {stats:?}");
            assert!(stats.seeded * 4 > stats.dense, "N={links}: {stats:?}");
        }
    }

    #[test]
    fn columns_of_definite_energy_equal_the_dense_map_without_eigen_solves() {
        // Beyond b = 1 the energy-Casimir Hessian is definite at every k (k = 0 included):
        // whole columns are stable without a dense cell, from k = 0 as the benchmark's grids
        // and over cell centres as the page's, and they equal the dense map.
        for (links, rows) in [(4, 97), (8, 65), (16, 65), (32, 33), (64, 33)] {
            let top = 4.0 * crate::limit::k_ref(links);
            let h = top / rows as f64;
            for k in [(0.0, top, rows), (0.5 * h, top - 0.5 * h, rows)] {
                let stats = sweep_equals_dense(links, (1.01, 1.5, 3), k);
                assert_eq!(stats.dense, 0, "N={links}: {stats:?}");
                assert_eq!(stats.energy_definite, 3 * rows, "N={links}: {stats:?}");
            }
        }
        // Across b = 1: the columns below it are swept, those beyond it need no eigen-solve.
        let mut total = SweepStats::default();
        for (links, rows) in [(4, 97), (16, 65), (64, 33)] {
            let top = 2.0 * crate::limit::k_ref(links);
            let stats = sweep_equals_dense(links, (0.9, 1.1, 5), (0.0, top, rows));
            eprintln!("N={links}: {stats:?} of {}", 5 * rows);
            assert!(stats.energy_definite >= 2 * rows, "N={links}: {stats:?}");
            total.add(stats);
        }
        assert!(total.dense > 0 && total.tracked > 0, "{total:?}");
    }

    #[test]
    fn approach_cuts_are_near_the_end_where_the_neighbour_is_near() {
        // A divergence `lambda` with its mirror image `-lambda` and one frequency on the axis,
        // growing tenfold across a gap of 32 cells: `q = lambda`, cut at `t = 0.8 * 3 / 99`
        // of the gap from the small end, cell 1 of 32; the same gap reversed is cut at 31.
        let anchor = |l: f64| Anchor {
            verdict: Verdict::Divergence,
            growth: l,
            scale: 1.0,
            unstable: vec![Complex::new(l, 0.0)],
            all: vec![
                Complex::new(l, 0.0),
                Complex::new(-l, 0.0),
                Complex::new(0.0, 0.5),
                Complex::new(0.0, -0.5),
            ],
            det_sign: -1.0,
            seeds: None,
        };
        let ks: Vec<f64> = (0..=32).map(|i| i as f64).collect();
        let (small, large) = (anchor(1e-3), anchor(1e-2));
        assert_eq!(approach_cut(&small, &large, 0, 32, &ks), Some(1));
        assert_eq!(approach_cut(&large, &small, 0, 32, &ks), Some(31));
        // A slower approach (q doubling) is cut further in: t = 0.8 * 3 / 3 = 0.8 >= 1/2 is
        // no better than halving, so no cut.
        assert_eq!(approach_cut(&anchor(1e-3), &anchor(2e-3), 0, 32, &ks), None);
        // q growing fourfold: t = 0.8 * 3 / 15 = 0.16 of the gap, cell 5.
        assert_eq!(
            approach_cut(&anchor(1e-3), &anchor(4e-3), 0, 32, &ks),
            Some(5)
        );
        // Within the neighbourhood (no refusal to explain) or of another count: no cut.
        assert_eq!(
            approach_cut(&anchor(1e-3), &anchor(1.5e-3), 0, 32, &ks),
            None
        );
        let mut other = anchor(1e-2);
        other.unstable.clear();
        assert_eq!(approach_cut(&small, &other, 0, 32, &ks), None);
    }

    #[test]
    fn divergence_tails_equal_the_dense_map() {
        // Columns from inside the stable window across its divergence end (det A' = 0 at
        // (1 - b^2) k_ref roughly) deep into the divergence: the tail just past the onset,
        // where the real pair moves by more than its distance to its mirror image, is cut by
        // `approach_cut`.
        for (links, b, rows) in [
            (8, (0.2, 0.7, 4), 129),
            (16, (0.2, 0.6, 3), 129),
            (64, (0.2, 0.5, 2), 65),
        ] {
            let k_ref = crate::limit::k_ref(links);
            let stats = sweep_equals_dense(links, b, (0.6 * k_ref, 2.0 * k_ref, rows));
            eprintln!("N={links}: {stats:?} of {}", b.2 * rows);
            assert!(stats.tracked > stats.dense, "N={links}: {stats:?}");
        }
    }

    #[test]
    fn soft_chains_with_scaled_gaps_equal_the_dense_map() {
        // Columns from k = 0 (as the benchmark's grids start) at b inside the window, beyond it
        // and beyond b = 1 (stable at every k): near k = 0 the frequencies of the joint modes
        // grow like k^(1/2), and their gaps are matched once scaled by it.
        let mut total = SweepStats::default();
        for (links, rows) in [(4, 97), (8, 129), (16, 129), (32, 97), (64, 65)] {
            let top = 2.0 * crate::limit::k_ref(links);
            let stats = sweep_equals_dense(links, (0.3, 1.45, 3), (0.0, top, rows));
            eprintln!("N={links}: {stats:?} of {}", 3 * rows);
            total.add(stats);
        }
        // The index walk now infers most soft stretches (and the first anchors are 128 cells
        // apart, gaps longer than 32 cells never matched): the cells were inferred one way or
        // the other, and the scaled match itself is checked on its own below.
        assert!(total.gaps_scaled + total.walked > 0, "{total:?}");
    }

    #[test]
    fn gaps_that_grow_like_the_square_root_of_k_match_once_scaled() {
        // Frequencies on the axis c_j k^(1/2) at k = 1 and k = 4: every gap doubles (more than
        // SPECTRAL_MATCH_FRACTION allows), while the gaps divided by k^(1/2) do not move.
        let c = [0.3, 1.0, 1.8, 2.9];
        let at = |k: f64| -> Vec<Complex<f64>> {
            c.iter()
                .flat_map(|&cj| {
                    let w = cj * k.sqrt();
                    [Complex::new(0.0, w), Complex::new(0.0, -w)]
                })
                .collect()
        };
        let (pairs, verified, scaled) = match_spectra(&at(1.0), &at(4.0), [1.0, 4.0]).unwrap();
        assert!(scaled && verified.is_empty() && pairs.is_empty());
        // Without the scaling (k = 0 at one end) the same gaps are verified cell by cell.
        let (_, verified, scaled) = match_spectra(&at(1.0), &at(4.0), [0.0, 4.0]).unwrap();
        assert!(!scaled && verified.len() == 3, "{verified:?}");
    }

    #[test]
    fn swept_maps_on_page_sized_columns_equal_the_dense_map() {
        // Columns of 128 rows over [0, 4 k_ref(N)] (the page's default k range): cell centres
        // as the page lays them out, or from k = 0 as the benchmark's grids do, at b across
        // the window, its flutter and divergence sides and b = 1.
        let mut total = SweepStats::default();
        for (links, b, from_zero) in [
            (16, (0.05, 1.3, 5), false),
            (16, (0.15, 0.85, 3), true),
            (32, (0.1, 1.2, 3), true),
            (64, (0.2, 0.95, 2), false),
        ] {
            let rows = 128;
            let top = 4.0 * crate::limit::k_ref(links);
            let h = top / rows as f64;
            let k = if from_zero {
                (0.0, top, rows)
            } else {
                (0.5 * h, top - 0.5 * h, rows)
            };
            let stats = sweep_equals_dense(links, b, k);
            let cells = b.2 * rows;
            assert!(
                (stats.stable_between + stats.tracked) * 2 > cells,
                "N={links}: {stats:?} of {cells} cells"
            );
            eprintln!("N={links}: {stats:?} of {cells}");
            total.add(stats);
        }
        // Gaps whose frequencies on the axis moved too much were verified cell by cell.
        assert!(total.gaps_verified > 0, "{total:?}");
    }

    #[test]
    fn index_bounds_hold_the_inertia_and_the_unstable_spectrum() {
        // At every cell: n(H) (counted from the eigenvalues of H) <= the bound, and the dense
        // spectrum's k_r + 2 k_c has the bound's parity and is at most it (the index theorem
        // with k_i^- >= 0); the bound is n(H) itself on these columns.
        let mut cells = 0;
        for (links, top) in [(4, 2.0), (8, 10.0), (16, 40.0), (64, 480.0)] {
            for b in [0.05, 0.3, 0.6, 0.9] {
                let sweep = ColumnSweep::new(links, b).unwrap();
                for ik in 1..=24 {
                    let k = top * ik as f64 / 24.0;
                    let Some(bound) = sweep.index_bound(k) else {
                        panic!("N={links} b={b}: no bound");
                    };
                    let h = sweep.line.pencil().hessian_uniform(k);
                    let eig = nalgebra::SymmetricEigen::new(h);
                    let negative = eig.eigenvalues.iter().filter(|&&x| x < 0.0).count();
                    assert_eq!(negative, bound, "N={links} b={b} k={k}");
                    // sign det A' = (-1)^n(H).
                    let sign = sweep.line.determinant_sign(k).unwrap();
                    assert_eq!(sign, parity_sign(bound), "N={links} b={b} k={k}");
                    let s = sweep.line.spectrum(k).unwrap();
                    let unstable: Vec<Complex<f64>> = s
                        .eigenvalues
                        .iter()
                        .copied()
                        .filter(|z| z.re > 0.0 && z.im >= 0.0)
                        .collect();
                    let w = index_weight(&unstable);
                    assert!(
                        w <= bound && (bound - w).is_multiple_of(2),
                        "N={links} b={b} k={k}: weight {w}, bound {bound}"
                    );
                    cells += 1;
                }
            }
        }
        assert_eq!(cells, 4 * 4 * 24);
    }

    #[test]
    fn refinement_waits_out_a_rising_residual() {
        // N = 64, b = 0.2023 (a column of the benchmark's 32 x 32 grid), from one cell to the
        // next: an unstable eigenvalue at the first cell is the shift for the nearest at the
        // second, a move of a tenth of its distance to the others there. From that shift the
        // residual of inverse iteration rises for a step before it falls (`A'` is far from
        // normal near the slow modes); the refinement must still find the eigenvalue the dense
        // solve finds.
        let sweep = ColumnSweep::new(64, 0.01 + 1.49 * 4.0 / 31.0).unwrap();
        let (k0, k1) = (480.0 / 31.0, 960.0 / 31.0);
        let (a0, a1) = (sweep.anchor(k0).unwrap(), sweep.anchor(k1).unwrap());
        let pencil = sweep.family().unwrap().at(k1);
        let mut refined = 0;
        for &z0 in &a0.unstable {
            let mut near: Vec<Complex<f64>> = a1.all.clone();
            near.sort_by(|x, y| (x - z0).norm().total_cmp(&(y - z0).norm()));
            let (z1, other) = (near[0], near[1]);
            // Only a well-defined continuation: the nearest moved by well under its distance
            // to the rest.
            if (z1 - z0).norm() >= 0.25 * (other - z1).norm() {
                continue;
            }
            let (theta, _) = refine(&pencil, z0, None, z0.im == 0.0, a1.scale)
                .unwrap_or_else(|| panic!("{z0} -> {z1}: no convergence"));
            assert!((theta - z1).norm() <= 1e-12 * a1.scale, "{theta} vs {z1}");
            refined += 1;
        }
        assert!(refined >= 1, "{:?}", a0.unstable);
    }

    #[test]
    fn index_walks_equal_the_dense_map() {
        // Columns below b = 1 from k = 0 over the benchmark's ranges (32 or 64 rows: events a
        // few cells apart), where unstable stretches change their count of unstable
        // eigenvalues (quartets leaving and rejoining the axis, divergences through 0) and
        // the index walk infers most of them.
        let mut total = SweepStats::default();
        for (links, b, k) in [
            (4, (0.02, 0.98, 9), (0.0, 3.0, 64)),
            (8, (0.02, 0.98, 7), (0.0, 8.0, 64)),
            (16, (0.02, 0.98, 7), (0.0, 30.0, 64)),
            (32, (0.02, 0.98, 5), (0.0, 120.0, 48)),
            (64, (0.01, 0.97, 11), (0.0, 480.0, 32)),
        ] {
            let stats = sweep_equals_dense(links, b, k);
            eprintln!("N={links}: {stats:?} of {}", b.2 * k.2);
            assert!(stats.walked > 0, "N={links}: {stats:?}");
            total.add(stats);
        }
        assert!(total.walked * 4 > total.tracked, "{total:?}");
    }

    #[test]
    fn the_kind_of_an_instability_is_not_the_sign_of_det() {
        // Four links: two real pairs (growth 0.21 and 0.09), det A' > 0; and a quartet
        // (0.33 +- 0.28 i) outgrowing a real pair (0.20), det A' < 0.
        for (b, k, kind, sign, real_pairs) in [
            (0.22, 0.485, Verdict::Divergence, 1.0, 2),
            (0.345, 0.27, Verdict::Flutter, -1.0, 1),
        ] {
            let line = KLine::new(4, b).unwrap();
            assert_eq!(line.judge(k).unwrap().0, kind, "b = {b}, k = {k}");
            assert_eq!(line.determinant_sign(k), Some(sign), "b = {b}, k = {k}");
            let s = line.spectrum(k).unwrap();
            let real = s
                .eigenvalues
                .iter()
                .filter(|z| z.im == 0.0 && z.re > 1e-3)
                .count();
            assert_eq!(real, real_pairs, "b = {b}, k = {k}: {:?}", s.eigenvalues);
        }
    }

    #[test]
    fn edges_in_b_are_where_the_divergence_end_and_the_b_1_edge_lie() {
        let fluid = crate::params::Fluid::default();
        for links in [2, 3, 8] {
            // The window's upper end is the divergence stiffness (1 - b^2) k_ref(N): at a fixed
            // k it ends in b at sqrt(1 - k / k_ref(N)).
            let k_ref = crate::limit::k_ref(links);
            let k = 0.8 * k_ref;
            let e = edge_in_b(links, k, 0.2, 0.9, 40, fluid).unwrap();
            let expected = (1.0 - k / k_ref).sqrt();
            assert!((e - expected).abs() < 1e-9, "N={links}: {e} vs {expected}");
            // The interval search at that b (a different computation: W's eigenvalues and
            // root-finding in k) puts an end at k.
            let iv = crate::boundary::stable_intervals(links, e, 2.0 * k).unwrap();
            assert!(
                iv.iter().flatten().any(|&x| (x - k).abs() <= 1e-9 * k),
                "N={links}: {iv:?} at b = {e}, k = {k}"
            );
            // The region of b > 1 (stable at every k) closes at b = 1.
            let e = edge_in_b(links, 1.5 * k_ref, 1.2, 0.9, 40, fluid).unwrap();
            assert!((e - 1.0).abs() < 1e-9, "N={links}: b = 1 edge at {e}");
        }
        // Fewer steps, a coarser end: within 2^-(steps + 1) of the bracket.
        let e = edge_in_b(2, 0.4, 0.2, 0.9, 5, fluid).unwrap();
        assert!((e - 0.2f64.sqrt()).abs() <= 0.7 / 64.0, "{e}");
        for bad in [
            edge_in_b(2, 0.4, 0.2, 0.9, 0, fluid),
            edge_in_b(2, 0.4, 0.2, 0.9, EDGE_BISECTIONS_MAX + 1, fluid),
            edge_in_b(2, 0.4, f64::NAN, 0.9, 10, fluid),
            edge_in_b(2, -1.0, 0.2, 0.9, 10, fluid),
            edge_in_b(2, 0.4, 0.2, 1e9, 10, fluid),
        ] {
            assert!(bad.is_err());
        }
    }

    #[test]
    fn refuses_huge_grids() {
        let b = Axis::b(0.1, 1.0, 4096).unwrap();
        let k = Axis::k(0.0, 1.0, 4096).unwrap();
        assert!(stability_map(2, &b, &k).is_err());
        // Within the cell limit but far too costly for 64 links.
        let b = Axis::b(0.1, 1.0, 1000).unwrap();
        let k = Axis::k(0.0, 1.0, 1000).unwrap();
        let e = stability_map(64, &b, &k).unwrap_err().to_string();
        assert!(e.contains("too costly"), "{e}");
        assert!(
            boundary_curves(64, &b, 10.0)
                .unwrap_err()
                .to_string()
                .contains("too costly")
        );
    }

    /// The guard's limits as its constants give them: `N^2 (N + 32)` per dense solve, 1.5 of
    /// them a cell and 2 a column, 6e9 in all.
    #[test]
    fn the_map_guard_admits_the_worst_case_of_a_minute() {
        let accepted = |links: usize, nb: usize, nk: usize| {
            check_map_cost(
                links,
                &Axis::b(0.1, 1.0, nb).unwrap(),
                &Axis::k(0.0, 1.0, nk).unwrap(),
            )
        };
        // N = 64: 15,258 solves, 194 a column of 128 cells: 78 columns, not 79.
        assert!(accepted(64, 78, 128).is_ok());
        let e = accepted(64, 79, 128).unwrap_err().to_string();
        assert!(
            e.contains("at most 78 columns of 128 cells for 64 links"),
            "{e}"
        );
        // The page's 128 x 128 grid in one call is refused at N = 64 (its worst case, every
        // cell dense at ~3 ms, is about a minute); one column of it is far within.
        assert!(accepted(64, 128, 128).is_err());
        assert!(accepted(64, 1, 4096).is_ok());
        // N = 128: 2,288 solves: 11 columns of 128 cells, one column of at most 1,524 cells.
        assert!(accepted(128, 11, 128).is_ok());
        assert!(accepted(128, 12, 128).is_err());
        assert!(accepted(128, 1, 1524).is_ok());
        let e = accepted(128, 1, 1525).unwrap_err().to_string();
        assert!(
            e.contains("at most 1524 cells a column for 128 links"),
            "{e}"
        );
        // N <= 3 (closed form): the cell limit alone.
        assert!(accepted(3, 2048, 2048).is_ok());
        // N = 4: the cell limit binds first (6e9 / 576 solves).
        assert!(accepted(4, 2048, 2048).is_ok());
        // Interval searches (400 solves) pass at every N up to 128.
        assert!(check_boundary_cost(limits::MAX_LINKS, 1).is_ok());
    }

    /// The coupled model's expansions add up per column; the decoupled model adds nothing, and
    /// a `b` outside the coupled range is left to the model's own message.
    #[test]
    fn coupled_columns_are_counted_by_their_expansions() {
        use crate::params::{Fluid, Hydro};
        let coupled = Fluid {
            hydro: Hydro::Coupled,
            gap: 0.1,
        };
        let columns = |lo: f64, hi: f64, n: usize| Axis::b(lo, hi, n).unwrap().values();
        // N = 8 at b = 0.05 is ~16 s an expansion (measured 17 s): three columns pass, four
        // do not.
        let one = crate::hydro::expansion_cost(8, 0.05, 0.1);
        assert!((1.2e9..2.0e9).contains(&one), "{one}");
        assert!(check_fluid_cost("b count", 8, coupled, vec![0.05; 3]).is_ok());
        let e = check_fluid_cost("b count", 8, coupled, vec![0.05; 4])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("4 added-mass expansions for 8 links") && e.contains("too costly"),
            "{e}"
        );
        // The page's first coupled N = 3 map (278 columns over its b range from 0.1) passes.
        assert!(check_fluid_cost("b count", 3, coupled, columns(0.1, 2.0, 278)).is_ok());
        // The same N = 8 columns with the decoupled model, and b below the coupled range.
        assert!(check_fluid_cost("b count", 8, Fluid::default(), vec![0.05; 400]).is_ok());
        assert!(check_fluid_cost("b count", 8, coupled, vec![0.01; 400]).is_ok());
    }
}
