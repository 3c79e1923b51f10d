//! The results handed out, one serde type each: what `linkfish` prints as JSON and what the
//! wasm binding hands to JavaScript are the same value, serialised two ways.
//!
//! * The CLI (`serde_json`, native builds): the field names as written (`growth_rate`), bulk
//!   data as nested JSON arrays of its shape (a map's rows, `[re, im]` pairs, poses).
//! * JavaScript (`serde-wasm-bindgen`, `wasm32` builds): camelCase field names
//!   (`growthRate`), bulk data as one flat typed array in row-major order (`Float64Array`,
//!   `Uint8Array` of verdict codes, `Uint32Array`), absent values as `null`.
//!
//! Each result is built from the core's own result types by one constructor; nothing here
//! computes anything but layouts (and a map's summary, [`MapStats`]: counts and a maximum
//! over its cells).

use crate::map::{BoundaryColumn, StabilityMap, SweepStats};
use crate::params::{Fluid, Model};
use crate::simulate::{SimulationConfig, Trajectory};
use crate::stability::{Spectrum, Verdict};
use serde::{Serialize, Serializer};

/// One element type of bulk data: how it reads in JSON and which typed array holds it in
/// JavaScript.
pub trait Element: Serialize + Copy {
    /// The elements as one JavaScript typed array.
    #[cfg(target_arch = "wasm32")]
    fn typed_array(data: &[Self]) -> wasm_bindgen::JsValue;
}

impl Element for f64 {
    #[cfg(target_arch = "wasm32")]
    fn typed_array(data: &[Self]) -> wasm_bindgen::JsValue {
        js_sys::Float64Array::from(data).into()
    }
}

impl Element for u32 {
    #[cfg(target_arch = "wasm32")]
    fn typed_array(data: &[Self]) -> wasm_bindgen::JsValue {
        js_sys::Uint32Array::from(data).into()
    }
}

/// Verdicts: their names in JSON, their codes ([`Verdict::code`]) in a `Uint8Array`.
impl Element for Verdict {
    #[cfg(target_arch = "wasm32")]
    fn typed_array(data: &[Self]) -> wasm_bindgen::JsValue {
        let codes: Vec<u8> = data.iter().map(|v| v.code()).collect();
        js_sys::Uint8Array::from(codes.as_slice()).into()
    }
}

/// The colour of each verdict as `[r, g, b]`, by [`Verdict::code`]: sky blue (stable), orange
/// (divergence) and reddish purple (flutter) of Okabe and Ito's palette, safe for the common
/// colour-vision deficiencies. The figures of `linkfish figures` and the page (`defaults()`'s
/// `palette`) both draw with it.
pub const VERDICT_RGB: [[u8; 3]; 3] = [[86, 180, 233], [230, 159, 0], [204, 121, 167]];

/// The colours of the chains overlaid in the long-chains `(b, kappa)` plane, as `[r, g, b]`:
/// the `i`-th chain drawn (by increasing `N`) takes colour `i`, in `limit.svg`, in
/// `linkfish snapshot --view limit` and on the page (`defaults()`'s `chainPalette`). Okabe and
/// Ito's orange, bluish green, sky blue, blue, reddish purple and vermillion.
pub const CHAIN_RGB: [[u8; 3]; 6] = [
    [230, 159, 0],
    [0, 158, 115],
    [86, 180, 233],
    [0, 114, 178],
    [204, 121, 167],
    [213, 94, 0],
];

/// Bulk data with its shape, row-major: nested JSON arrays of that shape, or one flat typed
/// array in JavaScript.
#[derive(Debug, Clone, PartialEq)]
pub struct Array<T> {
    shape: Vec<usize>,
    data: Vec<T>,
}

impl<T: Element> Array<T> {
    /// `data` of the given shape (the product of `shape` must be `data.len()`).
    pub fn new(shape: &[usize], data: Vec<T>) -> Self {
        debug_assert_eq!(shape.iter().product::<usize>(), data.len());
        Array {
            shape: shape.to_vec(),
            data,
        }
    }

    /// A list.
    pub fn list(data: Vec<T>) -> Self {
        Array::new(&[data.len()], data)
    }

    /// Rows of `N`-element items (points, pairs, poses) as an `n x N` array.
    pub fn of_items<const N: usize>(items: &[[T; N]]) -> Self {
        Array::new(&[items.len(), N], items.iter().flatten().copied().collect())
    }

    /// The elements, row-major.
    pub fn data(&self) -> &[T] {
        &self.data
    }
}

/// One block of an [`Array`]: its shape and its elements.
#[cfg(not(target_arch = "wasm32"))]
struct Block<'a, T> {
    shape: &'a [usize],
    data: &'a [T],
}

#[cfg(not(target_arch = "wasm32"))]
impl<T: Element> Serialize for Block<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let (&len, inner) = self.shape.split_first().unwrap_or((&0, &[]));
        let mut seq = s.serialize_seq(Some(len))?;
        if inner.is_empty() {
            for x in self.data {
                seq.serialize_element(x)?;
            }
        } else {
            let size: usize = inner.iter().product();
            for i in 0..len {
                seq.serialize_element(&Block {
                    shape: inner,
                    data: &self.data[i * size..(i + 1) * size],
                })?;
            }
        }
        seq.end()
    }
}

impl<T: Element> Serialize for Array<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[cfg(target_arch = "wasm32")]
        {
            serde_wasm_bindgen::preserve::serialize(&T::typed_array(&self.data), s)
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            Block {
                shape: &self.shape,
                data: &self.data,
            }
            .serialize(s)
        }
    }
}

/// The spectrum of steady swimming (`linkfish eig`, `eigen()`), the paper's Sec. 3.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct SpectrumResult {
    /// Number of links.
    pub links: usize,
    /// Aspect ratio.
    pub b: f64,
    /// The stiffness of every joint.
    pub k: Array<f64>,
    /// The added-mass model.
    pub hydro: &'static str,
    /// The gap between neighbouring tips.
    pub gap: f64,
    /// The `2N + 1` eigenvalues as `[re, im]` pairs ([`Spectrum::eigenvalues`]).
    pub eigenvalues: Array<f64>,
    /// The growth rate `max Re(lambda)`.
    pub growth_rate: f64,
    /// The verdict.
    pub verdict: Verdict,
    /// The verdict's code ([`Verdict::code`]: its index in [`Verdict::ALL`]), as the map's
    /// cells hold it.
    pub verdict_code: u8,
    /// The index of the structural zero among the eigenvalues, `-1` if absent.
    pub zero_index: i64,
    /// A bound on the error of `growth_rate` ([`Spectrum::growth_error`]); `null` for a stable
    /// verdict. Where it is not small against the growth rate (the free chain's neighbours at
    /// small `k` in long chains), neither the rate nor the kind of the instability is known.
    pub growth_error: Option<f64>,
}

/// `-1` or the index of the structural zero of `s`.
fn zero_index(s: &Spectrum) -> i64 {
    s.structural_zero().map_or(-1, |i| i as i64)
}

/// The eigenvalues as an `n x 2` array of `[re, im]`.
fn eigenvalue_pairs(s: &Spectrum) -> Vec<[f64; 2]> {
    s.eigenvalues.iter().map(|z| [z.re, z.im]).collect()
}

impl SpectrumResult {
    /// The spectrum `s` of `model`.
    pub fn new(model: &Model, s: &Spectrum) -> Self {
        SpectrumResult {
            links: model.links(),
            b: model.b(),
            k: Array::list(model.stiffness().to_vec()),
            hydro: model.hydro().as_str(),
            gap: model.gap(),
            eigenvalues: Array::of_items(&eigenvalue_pairs(s)),
            growth_rate: s.growth_rate,
            verdict: s.verdict,
            verdict_code: s.verdict.code(),
            zero_index: zero_index(s),
            growth_error: s.growth_error,
        }
    }
}

/// The spectrum at every `k` of an axis (`eigenSweep()`, the paper's Fig. 2).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct SweepResult {
    /// The `k` values.
    pub k: Array<f64>,
    /// `count x per_point x 2`: the eigenvalues of each `k` as `[re, im]` pairs.
    pub eigenvalues: Array<f64>,
    /// The growth rate of each `k`.
    pub growth_rate: Array<f64>,
    /// The verdict of each `k`.
    pub verdict: Array<Verdict>,
    /// Eigenvalues per `k` (`2N + 1`).
    pub per_point: usize,
    /// The index of each `k`'s structural zero, `-1` if absent.
    pub zero_index: Array<f64>,
    /// `count x ranks`: the real parts of each `k`'s non-zero eigenvalues by rank ([`ranked`]),
    /// from the largest down (`NaN` past a point's own count, never in practice).
    pub ranked_re: Array<f64>,
    /// The imaginary parts by rank, as `ranked_re`.
    pub ranked_im: Array<f64>,
    /// The stable intervals `[lo0, hi0, lo1, hi1, ...]` of the interval search, when one was
    /// asked for and succeeded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub intervals: Option<Array<f64>>,
    /// Why the interval search failed, when it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub intervals_error: Option<String>,
}

impl SweepResult {
    /// The spectra at the values `k` (no interval search: see [`SweepResult::with_intervals`]).
    pub fn new(k: Vec<f64>, spectra: &[Spectrum]) -> Self {
        let per_point = spectra.first().map_or(0, |s| s.eigenvalues.len());
        let pairs: Vec<[f64; 2]> = spectra.iter().flat_map(eigenvalue_pairs).collect();
        let nonzero: Vec<_> = spectra.iter().map(Spectrum::nonzero_eigenvalues).collect();
        let ranks = nonzero.iter().map(Vec::len).max().unwrap_or(0);
        let by_rank = |part| {
            let rows = nonzero.iter().flat_map(|ev| {
                let mut row = ranked(ev, part);
                row.resize(ranks, f64::NAN);
                row
            });
            Array::new(&[spectra.len(), ranks], rows.collect())
        };
        SweepResult {
            ranked_re: by_rank(0),
            ranked_im: by_rank(1),
            k: Array::list(k),
            eigenvalues: Array::new(
                &[spectra.len(), per_point, 2],
                pairs.into_iter().flatten().collect(),
            ),
            growth_rate: Array::list(spectra.iter().map(|s| s.growth_rate).collect()),
            verdict: Array::list(spectra.iter().map(|s| s.verdict).collect()),
            per_point,
            zero_index: Array::list(spectra.iter().map(|s| zero_index(s) as f64).collect()),
            intervals: None,
            intervals_error: None,
        }
    }

    /// With the outcome of the interval search on the same line: its intervals, or its error.
    pub fn with_intervals(
        mut self,
        intervals: Option<crate::error::Result<Vec<[f64; 2]>>>,
    ) -> Self {
        match intervals {
            Some(Ok(iv)) => self.intervals = Some(Array::list(iv.into_iter().flatten().collect())),
            Some(Err(e)) => self.intervals_error = Some(e.to_string()),
            None => {}
        }
        self
    }
}

/// The stable intervals of uniform `k` (`linkfish intervals`; `stableIntervals()` hands out
/// `stable_intervals` alone, as one flat `Float64Array`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct IntervalsResult {
    /// Number of links.
    pub links: usize,
    /// Aspect ratio.
    pub b: f64,
    /// The upper end of the search.
    pub k_max: f64,
    /// The added-mass model.
    pub hydro: &'static str,
    /// The gap between neighbouring tips.
    pub gap: f64,
    /// The stable intervals as `[lo, hi]` pairs, in increasing `k`.
    pub stable_intervals: Array<f64>,
}

impl IntervalsResult {
    /// The intervals `iv` of `links` links of aspect ratio `b` in `fluid`, searched up to
    /// `k_max`.
    pub fn new(links: usize, b: f64, k_max: f64, fluid: Fluid, iv: &[[f64; 2]]) -> Self {
        IntervalsResult {
            links,
            b,
            k_max,
            hydro: fluid.hydro.as_str(),
            gap: fluid.gap,
            stable_intervals: Array::of_items(iv),
        }
    }
}

/// A stability map over a `(b, k)` grid (`linkfish map`, `stabilityMap()`), one row per `k`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct MapResult {
    /// Number of links.
    pub links: usize,
    /// The added-mass model.
    pub hydro: &'static str,
    /// The gap between neighbouring tips.
    pub gap: f64,
    /// The `b` values (columns).
    pub b: Array<f64>,
    /// The `k` values (rows).
    pub k: Array<f64>,
    /// Growth rates, `k.len() x b.len()`.
    pub growth_rate: Array<f64>,
    /// Verdicts, same layout.
    pub verdict: Array<Verdict>,
    /// The map's summary ([`MapResult::with_stats`]; the page's maps have it, the CLI's JSON
    /// leaves it out).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stats: Option<MapStats>,
}

impl MapResult {
    /// The map `m` of `links` links in the fluid `fluid`.
    pub fn new(links: usize, fluid: Fluid, m: StabilityMap) -> Self {
        let shape = [m.k.len(), m.b.len()];
        MapResult {
            links,
            hydro: fluid.hydro.as_str(),
            gap: fluid.gap,
            growth_rate: Array::new(&shape, m.growth_rate),
            verdict: Array::new(&shape, m.verdict),
            b: Array::list(m.b),
            k: Array::list(m.k),
            stats: None,
        }
    }

    /// The same result with its summary ([`MapStats::new`]), `sweep` saying how the cells were
    /// evaluated when that is known.
    pub fn with_stats(mut self, sweep: Option<SweepStats>) -> Self {
        self.stats = Some(MapStats::new(
            &self.verdict.data,
            &self.growth_rate.data,
            sweep,
        ));
        self
    }
}

/// A map's summary: what the page needs to draw a map and estimate the cost of a finer one
/// without a pass of its own over every cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct MapStats {
    /// Cells of each verdict, `[stable, divergence, flutter]` (indexed by [`Verdict::code`]).
    pub verdict_counts: [usize; 3],
    /// The largest growth rate of an unstable cell (0 when none is unstable): the top of the
    /// map's colour scale.
    pub max_growth: f64,
    /// How the cells were evaluated ([`SweepStats`]), when known (the paper's fluid model).
    pub sweep: Option<SweepCounts>,
}

impl MapStats {
    /// The summary of the cells `verdict` and their growth rates `growth` (same layout).
    pub fn new(verdict: &[Verdict], growth: &[f64], sweep: Option<SweepStats>) -> Self {
        let mut verdict_counts = [0; 3];
        let mut max_growth: f64 = 0.0;
        for (&v, &g) in verdict.iter().zip(growth) {
            verdict_counts[v.code() as usize] += 1;
            // A comparison rather than `f64::max`, which wasm compiles to a libm call per cell.
            if !v.is_stable() && g > max_growth {
                max_growth = g;
            }
        }
        MapStats {
            verdict_counts,
            max_growth,
            sweep: sweep.map(SweepCounts::from),
        }
    }
}

/// [`SweepStats`] as handed out: how many cells of a map were evaluated each way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct SweepCounts {
    /// Cells judged by a dense eigen-solve ([`SweepStats::dense`]).
    pub dense: usize,
    /// Cells found stable without an eigen-solve: between two stable anchors, or where the
    /// energy is certified definite ([`SweepStats::stable_between`]).
    pub stable_between: usize,
    /// Unstable cells whose growth rate was tracked from the anchors ([`SweepStats::tracked`]).
    pub tracked: usize,
    /// Cells of the closed form of N = 2, 3 ([`SweepStats::closed_form`]).
    pub closed_form: usize,
}

impl From<SweepStats> for SweepCounts {
    fn from(s: SweepStats) -> Self {
        SweepCounts {
            dense: s.dense,
            stable_between: s.stable_between,
            tracked: s.tracked,
            closed_form: s.closed_form,
        }
    }
}

/// Part `part` (0 real, 1 imaginary) of each of `eigenvalues` (`[re, im]`), sorted from the
/// largest down: the rule by which a sweep in `k` is drawn (the paper's Fig. 2, `linkfish
/// figures`, the page's eigenvalue view). Line `j` joins the `j`-th largest at every `k`; sorted
/// parts are continuous in `k` (order statistics of continuous functions), so each rank draws as
/// one line.
pub fn ranked(eigenvalues: &[[f64; 2]], part: usize) -> Vec<f64> {
    let mut values: Vec<f64> = eigenvalues.iter().map(|z| z[part]).collect();
    values.sort_by(|a, b| b.total_cmp(a));
    values
}

/// A number as the CSV files write it: rounded to 12 significant digits (far below every
/// quantity's accuracy but the grid coordinates'), then in the shortest form that reads back
/// the same; `NaN`, `inf` and `-inf` spelled out.
pub fn csv_number(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{}", if v == 0.0 { 0.0 } else { v });
    }
    let rounded: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    format!("{rounded}")
}

/// A stability map as CSV: `b,k,verdict,growth_rate`, one line per cell, `b` fastest (the
/// layout of [`StabilityMap`]: cell `ik * b.len() + ib`). The map files of `linkfish figures`,
/// `linkfish map --format csv` and the page's map export (the wasm `mapCsv`). An error if the
/// lengths do not fit.
pub fn map_csv(
    b: &[f64],
    k: &[f64],
    verdict: &[Verdict],
    growth_rate: &[f64],
) -> crate::Result<String> {
    let cells = b.len() * k.len();
    if verdict.len() != cells || growth_rate.len() != cells {
        return Err(crate::Error::input(
            "map",
            format!(
                "{} b x {} k values, {} verdicts, {} growth rates",
                b.len(),
                k.len(),
                verdict.len(),
                growth_rate.len()
            ),
            "needs one verdict and one growth rate per cell",
        ));
    }
    let mut out = String::from("b,k,verdict,growth_rate\n");
    let rows = k.iter().flat_map(|k| b.iter().map(move |b| (b, k)));
    for (i, (b, k)) in rows.enumerate() {
        let (v, g) = (verdict[i].as_str(), csv_number(growth_rate[i]));
        out.push_str(&format!("{},{},{v},{g}\n", csv_number(*b), csv_number(*k)));
    }
    Ok(out)
}

/// A run as CSV: `t,kinetic_energy,energy,theta_1,...`, one line per sample, from the series of
/// a [`TrajectoryResult`] of `links` links (`theta`: `samples x (links - 1)`). The page's
/// time-series export (the wasm `runCsv`). An error if the lengths do not fit.
pub fn run_csv(
    links: usize,
    t: &[f64],
    kinetic_energy: &[f64],
    energy: &[f64],
    theta: &[f64],
) -> crate::Result<String> {
    let joints = links.saturating_sub(1);
    let n = t.len();
    if kinetic_energy.len() != n || energy.len() != n || theta.len() != n * joints {
        return Err(crate::Error::input(
            "run",
            format!(
                "{n} times, {} kinetic energies, {} energies, {} joint angles for {links} links",
                kinetic_energy.len(),
                energy.len(),
                theta.len()
            ),
            "needs one value of each a sample and N - 1 joint angles a sample",
        ));
    }
    let mut out = String::from("t,kinetic_energy,energy");
    (1..=joints).for_each(|j| out.push_str(&format!(",theta_{j}")));
    for i in 0..n {
        let angles = &theta[i * joints..(i + 1) * joints];
        let row = [t[i], kinetic_energy[i], energy[i]]
            .into_iter()
            .chain(angles.iter().copied());
        out.push('\n');
        out.push_str(&row.map(csv_number).collect::<Vec<_>>().join(","));
    }
    out.push('\n');
    Ok(out)
}

/// The verdicts of bulk verdict codes ([`Verdict::code`]); an error naming the first unknown
/// code.
pub fn verdicts_of_codes(codes: &[u8]) -> crate::Result<Vec<Verdict>> {
    codes
        .iter()
        .map(|&c| {
            Verdict::ALL
                .get(usize::from(c))
                .copied()
                .ok_or_else(|| crate::Error::input("verdict code", c, "must be 0 (stable), 1 or 2"))
        })
        .collect()
}

/// Columns of stable intervals (`stabilityBoundaries()`, `kappaRegion()`,
/// `continuumBoundaries()`): column `i` has `counts[i]` intervals, stored in order as
/// `[lo, hi]` pairs in `intervals`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct ColumnsResult {
    /// The aspect ratio of each column.
    pub b: Array<f64>,
    /// The number of intervals of each column.
    pub counts: Array<u32>,
    /// Every column's intervals, in order, as `[lo, hi]` pairs.
    pub intervals: Array<f64>,
}

impl ColumnsResult {
    /// The boundary columns `cols`.
    pub fn new(cols: &[BoundaryColumn]) -> Self {
        let intervals: Vec<[f64; 2]> = cols.iter().flat_map(|c| c.intervals.clone()).collect();
        ColumnsResult {
            b: Array::list(cols.iter().map(|c| c.b).collect()),
            counts: Array::list(cols.iter().map(|c| c.intervals.len() as u32).collect()),
            intervals: Array::of_items(&intervals),
        }
    }
}

/// A nonlinear run (`linkfish simulate`, `simulate()`), with the landmarks the page draws.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct TrajectoryResult {
    /// Number of links.
    pub links: usize,
    /// Number of samples computed (fewer than requested if the run failed).
    pub samples: usize,
    /// Accepted integrator steps.
    pub steps: usize,
    /// The integrator.
    pub method: &'static str,
    /// Sample times.
    pub t: Array<f64>,
    /// Kinetic energy of bodies and fluid at each sample.
    pub kinetic_energy: Array<f64>,
    /// Total energy at each sample.
    pub energy: Array<f64>,
    /// Joint angles, `samples x (N - 1)`.
    pub theta: Array<f64>,
    /// Link poses, `samples x N x 3` (`x, y, heading`).
    pub poses: Array<f64>,
    /// The hinges, `samples x (N - 1) x 2` ([`crate::kinematics::Landmarks`]).
    pub hinges: Array<f64>,
    /// The front tip of the head link, `samples x 2`.
    pub head_tips: Array<f64>,
    /// The rear tip of the tail link, `samples x 2`.
    pub tail_tips: Array<f64>,
    /// The centroid of the link centres, `samples x 2`.
    pub centroids: Array<f64>,
    /// Each link's semi-axes `[a, b]` (along the link and across it), with the poses all a
    /// drawing of the body needs.
    pub semi_axes: [f64; 2],
    /// The samples of the snapshots ([`Trajectory::snapshot_indices`]).
    pub snapshot_indices: Array<u32>,
    /// `(max T - min T) / T(0)` ([`Trajectory::kinetic_energy_variation`]).
    pub kinetic_energy_variation: f64,
    /// Relative energy drift `max |E - E0| / |E0|`.
    pub energy_drift: f64,
    /// Relative drift of `|P|`.
    pub momentum_drift: f64,
    /// First time two non-neighbouring links overlap, if they do.
    pub self_intersection_time: Option<f64>,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
}

impl TrajectoryResult {
    /// The run `tr` of `config`.
    pub fn new(config: &SimulationConfig, tr: &Trajectory) -> Self {
        let links = config.model.links();
        let samples = tr.t.len();
        let landmarks: Vec<_> = tr
            .poses
            .iter()
            .map(|p| crate::kinematics::Landmarks::of(p, config.model.gap()))
            .collect();
        let points = |f: &dyn Fn(&crate::kinematics::Landmarks) -> [f64; 2]| {
            Array::of_items(&landmarks.iter().map(f).collect::<Vec<_>>())
        };
        TrajectoryResult {
            links,
            samples,
            steps: tr.steps,
            method: config.method.as_str(),
            t: Array::list(tr.t.clone()),
            kinetic_energy: Array::list(tr.kinetic_energy.clone()),
            energy: Array::list(tr.energy.clone()),
            theta: Array::new(
                &[samples, links - 1],
                tr.theta.iter().flatten().copied().collect(),
            ),
            poses: Array::new(
                &[samples, links, 3],
                tr.poses.iter().flatten().flatten().copied().collect(),
            ),
            hinges: Array::new(
                &[samples, links - 1, 2],
                landmarks
                    .iter()
                    .flat_map(|l| l.hinges.iter().flatten().copied())
                    .collect(),
            ),
            head_tips: points(&|l| l.head_tip),
            tail_tips: points(&|l| l.tail_tip),
            centroids: points(&|l| l.centroid),
            semi_axes: [crate::kinematics::SEMI_MAJOR, config.model.b()],
            snapshot_indices: Array::list(
                tr.snapshot_indices().iter().map(|&i| i as u32).collect(),
            ),
            kinetic_energy_variation: tr.kinetic_energy_variation(),
            energy_drift: tr.energy_drift,
            momentum_drift: tr.momentum_drift,
            self_intersection_time: tr.self_intersection_time,
            error: tr.error.as_ref().map(|e| e.to_string()),
        }
    }
}

/// The fluid added mass of a chain (`linkfish added-mass`, `addedMass()`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct AddedMassResult {
    /// Number of links.
    pub links: usize,
    /// Aspect ratio.
    pub b: f64,
    /// The gap between neighbouring tips.
    pub gap: f64,
    /// The added-mass model.
    pub hydro: &'static str,
    /// The joint angles.
    pub theta: Array<f64>,
    /// `3N x 3N`, body by body `(Omega, v_x, v_y)` in each body's frame at its centre, units
    /// `rho pi a^2`.
    pub added_mass: Array<f64>,
}

impl AddedMassResult {
    /// The added mass `m` of `model` at joint angles `theta`.
    pub fn new(model: &Model, theta: Vec<f64>, m: &nalgebra::DMatrix<f64>) -> Self {
        // nalgebra stores columns; the result is row-major.
        let rows: Vec<f64> = m.transpose().iter().copied().collect();
        AddedMassResult {
            links: model.links(),
            b: model.b(),
            gap: model.gap(),
            hydro: model.hydro().as_str(),
            theta: Array::list(theta),
            added_mass: Array::new(&[m.nrows(), m.ncols()], rows),
        }
    }
}

/// One chain of the ladder of [`LimitResult`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct LadderResult {
    /// Number of links N.
    pub links: usize,
    /// `k_ref(N)`.
    pub k_ref: f64,
    /// Stable intervals of `kappa = k / k_ref(N)` as `[lo, hi]` pairs.
    pub kappa_intervals: Array<f64>,
}

/// The stable region as `N -> infinity` at one `b` (`linkfish limit`, `continuumLimit()`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", serde(rename_all = "camelCase"))]
pub struct LimitResult {
    /// The aspect ratio.
    pub b: f64,
    /// The chains of the ladder.
    pub ladder: Vec<LadderResult>,
    /// The extrapolated stable `kappa`-intervals as `[lo, hi]` pairs.
    pub kappa_limit: Array<f64>,
    /// The error estimate of each end of `kappa_limit`.
    pub kappa_limit_error: Array<f64>,
    /// The continuum model's stable `kappa`-intervals.
    pub continuum_intervals: Array<f64>,
}

impl LimitResult {
    /// The core's [`crate::limit::Limit`].
    pub fn new(l: &crate::limit::Limit) -> Self {
        LimitResult {
            b: l.b,
            ladder: l
                .ladder
                .iter()
                .map(|r| LadderResult {
                    links: r.links,
                    k_ref: r.k_ref,
                    kappa_intervals: Array::of_items(&r.kappa_intervals),
                })
                .collect(),
            kappa_limit: Array::of_items(&l.kappa_limit),
            kappa_limit_error: Array::of_items(&l.kappa_limit_error),
            continuum_intervals: Array::of_items(&l.continuum_intervals),
        }
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn arrays_are_nested_by_their_shape_in_json() {
        let a = Array::new(&[2, 3], vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(
            serde_json::to_value(&a).unwrap(),
            json!([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
        );
        let cube = Array::new(&[2, 1, 2], vec![1u32, 2, 3, 4]);
        assert_eq!(
            serde_json::to_value(&cube).unwrap(),
            json!([[[1, 2]], [[3, 4]]])
        );
        let none = Array::new(&[0, 2], Vec::<f64>::new());
        assert_eq!(serde_json::to_value(&none).unwrap(), json!([]));
        let verdicts = Array::list(vec![Verdict::Stable, Verdict::Flutter]);
        assert_eq!(
            serde_json::to_value(&verdicts).unwrap(),
            json!(["stable", "flutter"])
        );
    }

    #[test]
    fn a_map_result_has_one_row_per_k() {
        let links = 2;
        let b = crate::map::Axis::b(0.1, 0.3, 3).unwrap();
        let k = crate::map::Axis::k(0.2, 0.6, 2).unwrap();
        let fluid = Fluid::default();
        let m = crate::map::stability_map_in(links, &b, &k, fluid).unwrap();
        let v = serde_json::to_value(MapResult::new(links, fluid, m.clone())).unwrap();
        assert_eq!(v["b"].as_array().unwrap().len(), 3);
        let rows = v["growth_rate"].as_array().unwrap();
        assert_eq!(rows.len(), 2);
        for (ik, row) in rows.iter().enumerate() {
            for (ib, g) in row.as_array().unwrap().iter().enumerate() {
                assert_eq!(g.as_f64().unwrap(), m.growth_rate[ik * 3 + ib]);
                assert_eq!(v["verdict"][ik][ib], m.verdict[ik * 3 + ib].as_str());
            }
        }
    }

    #[test]
    fn a_map_summary_counts_its_verdicts_and_how_its_cells_were_evaluated() {
        let links = 5;
        let b = crate::map::Axis::b(0.1, 1.4, 6).unwrap();
        let k = crate::map::Axis::k(0.0, 20.0, 40).unwrap();
        let (m, sweep) = crate::map::stability_map_with_stats(links, &b, &k).unwrap();
        let r = MapResult::new(links, Fluid::default(), m.clone()).with_stats(Some(sweep));
        let stats = r.stats.unwrap();
        let mut counts = [0; 3];
        for v in &m.verdict {
            counts[v.code() as usize] += 1;
        }
        assert_eq!(stats.verdict_counts, counts);
        assert!(counts[0] > 0 && counts[0] < m.verdict.len(), "{counts:?}");
        let fastest = m
            .verdict
            .iter()
            .zip(&m.growth_rate)
            .filter(|(v, _)| !v.is_stable())
            .map(|(_, &g)| g)
            .fold(0.0, f64::max);
        assert!(fastest > 0.0);
        assert_eq!(stats.max_growth, fastest);
        // Every cell is evaluated exactly one way.
        let s = stats.sweep.unwrap();
        assert_eq!(s.dense + s.stable_between + s.tracked + s.closed_form, 240);
        assert!(s.dense > 0 && s.dense < 240, "{s:?}");
        // The CLI's JSON has no summary.
        let v = serde_json::to_value(MapResult::new(links, Fluid::default(), m)).unwrap();
        assert!(v.get("stats").is_none());
    }

    #[test]
    fn a_map_as_csv_lists_its_cells_b_fastest() {
        for (code, v) in Verdict::ALL.iter().enumerate() {
            assert_eq!(usize::from(v.code()), code, "{v:?}");
        }
        let codes = [Verdict::Stable.code(), Verdict::Flutter.code()];
        let verdict = verdicts_of_codes(&codes).unwrap();
        assert_eq!(verdict, [Verdict::Stable, Verdict::Flutter]);
        let csv = map_csv(&[0.1, 0.2], &[1.0], &verdict, &[0.0, 0.25]).unwrap();
        assert_eq!(
            csv,
            "b,k,verdict,growth_rate\n0.1,1,stable,0\n0.2,1,flutter,0.25\n"
        );
        // Rounded to 12 significant digits, as every CSV file of linkfish.
        assert_eq!(csv_number(0.1 + 0.2), "0.3");
        assert_eq!(csv_number(f64::NAN), "NaN");
        assert!(map_csv(&[0.1], &[1.0], &[], &[]).is_err());
    }

    #[test]
    fn a_run_as_csv_lists_its_samples_with_their_joint_angles() {
        let csv = run_csv(
            3,
            &[0.0, 0.5],
            &[1.0, 0.9],
            &[2.0, 2.0],
            &[0.1, 0.2, 0.3, 0.1 + 0.2],
        );
        assert_eq!(
            csv.unwrap(),
            "t,kinetic_energy,energy,theta_1,theta_2\n0,1,2,0.1,0.2\n0.5,0.9,2,0.3,0.3\n"
        );
        assert_eq!(
            run_csv(1, &[0.0], &[1.0], &[2.0], &[]).unwrap(),
            "t,kinetic_energy,energy\n0,1,2\n"
        );
        assert!(run_csv(2, &[0.0, 1.0], &[1.0, 1.0], &[2.0, 2.0], &[0.1]).is_err());
        let e = verdicts_of_codes(&[0, 3]).unwrap_err().to_string();
        assert_eq!(e, "invalid verdict code = 3: must be 0 (stable), 1 or 2");
    }
}
