//! The WebAssembly binding: thin conversions between JavaScript values and the core, nothing
//! else. Every exported function takes one plain object, validates it through
//! [`crate::request`] (the same checks and messages as the CLI) and returns the result type of
//! [`crate::output`] that the CLI prints (plain objects with typed arrays), or throws a
//! JavaScript `Error` carrying the core's message. A panic hook reports any bug to the console;
//! no panic is expected to reach it.

use crate::error::Error;
use crate::output::{
    AddedMassResult, ColumnsResult, LimitResult, MapResult, SpectrumResult, SweepResult,
    TrajectoryResult,
};
use crate::request::{
    BoundariesRequest, ChainRequest, ContinuumBoundariesRequest, EdgeRequest, EigenRequest,
    IntervalsRequest, KappaRegionRequest, LimitRequest, MapRequest, SimulationRequest,
    SweepRequest,
};
use crate::simulate;
use crate::stability;
use js_sys::{Float64Array, Uint32Array};
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use wasm_bindgen::prelude::*;

/// Installs the panic hook (runs once when the module is instantiated).
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

fn js_error(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

/// The top level of a request object read as a map, so that the request's
/// `deny_unknown_fields` sees every key (serde-wasm-bindgen reads a struct by looking up its
/// known fields only, which would ignore a misspelt key); the values are read as
/// serde-wasm-bindgen reads them.
struct Request(serde_wasm_bindgen::Deserializer);

impl<'de> serde::Deserializer<'de> for Request {
    type Error = serde_wasm_bindgen::Error;

    fn deserialize_any<V: serde::de::Visitor<'de>>(self, v: V) -> Result<V::Value, Self::Error> {
        self.0.deserialize_any(v)
    }

    fn deserialize_struct<V: serde::de::Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, Self::Error> {
        self.0.deserialize_map(v)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

fn parse<T: DeserializeOwned>(what: &str, value: JsValue) -> Result<T, JsError> {
    let bad = |msg: String| JsError::new(&format!("invalid {what} arguments: {msg}"));
    if !value.is_object() || value.is_array() {
        return Err(bad("expected one plain object".into()));
    }
    T::deserialize(Request(serde_wasm_bindgen::Deserializer::from(value)))
        .map_err(|e| bad(e.to_string()))
}

/// A result as JavaScript sees it: plain objects, typed arrays, `null` for an absent value.
fn result(value: &impl serde::Serialize) -> Result<JsValue, JsError> {
    value
        .serialize(
            &serde_wasm_bindgen::Serializer::new()
                .serialize_missing_as_null(true)
                .serialize_maps_as_objects(true),
        )
        .map_err(|e| JsError::new(&e.to_string()))
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The table of accepted ranges (see `params::limits`), for inputs to show and enforce, and the
/// cost estimates of the boundary searches (`map::SOLVES_PER_INTERVAL_SEARCH`,
/// `map::SOLVES_PER_CONTINUED_COLUMN`) that the page budgets its maps with: one object, its
/// keys the camelCase names of the constants (`maxLinks`, `bMin`, ...).
#[wasm_bindgen]
pub fn limits() -> Result<JsValue, JsError> {
    use crate::params::limits as l;
    let table: [(&str, f64); 22] = [
        ("maxLinks", l::MAX_LINKS as f64),
        ("maxLinksPage", l::MAX_LINKS_PAGE as f64),
        ("bMin", l::B_MIN),
        ("bMax", l::B_MAX),
        ("kMax", l::K_MAX),
        ("kMaxSearch", l::K_MAX_SEARCH),
        ("thetaMax", l::THETA_MAX),
        ("speedMax", l::SPEED_MAX),
        ("tEndMax", l::T_END_MAX),
        ("samplesMax", l::SAMPLES_MAX as f64),
        ("rtolMin", l::RTOL_MIN),
        ("rtolMax", l::RTOL_MAX),
        ("gridAxisMax", l::GRID_AXIS_MAX as f64),
        ("gridCellsMax", l::GRID_CELLS_MAX as f64),
        ("gapMax", l::GAP_MAX),
        ("gapMinCoupled", l::GAP_MIN_COUPLED),
        ("bMinCoupled", crate::hydro::B_MIN_COUPLED),
        ("bMaxCoupled", crate::hydro::B_MAX_COUPLED),
        ("kappaMax", crate::limit::KAPPA_MAX),
        ("kappaAxisMax", crate::limit::KAPPA_AXIS_MAX),
        (
            "solvesPerIntervalSearch",
            crate::map::SOLVES_PER_INTERVAL_SEARCH,
        ),
        (
            "solvesPerContinuedColumn",
            crate::map::SOLVES_PER_CONTINUED_COLUMN,
        ),
    ];
    by_key(table)
}

/// `minGap(b)`: the smallest gap between neighbouring tips that `hydro: "coupled"` accepts at
/// aspect ratio `b` (the core's rule `params::coupled_min_gap`: 0.005 for `b <= 0.8`, 0.00645 at
/// b = 1, 0.0194 at b = 2; `limits().gapMinCoupled` is its floor over every `b`). An error with
/// the core's message for `b` outside the coupled model's range.
#[wasm_bindgen(js_name = minGap)]
pub fn min_gap(b: f64) -> Result<f64, JsError> {
    crate::params::coupled_min_gap(b).map_err(js_error)
}

/// `eigen({links, b, k})`: the spectrum of steady swimming.
///
/// Returns `{links, b, k: Float64Array, eigenvalues: Float64Array (re, im interleaved, 2N + 1
/// values), growthRate, verdict: "stable" | "divergence" | "flutter", verdictCode, zeroIndex}`
/// (`verdictCode`: 0, 1 or 2 as a map's cells, [`crate::stability::Verdict::code`];
/// `zeroIndex`: the index of the structural zero among the eigenvalues), and `growthError`, a
/// bound on the growth rate's error (`null` when stable; `stability::Spectrum::growth_error`).
#[wasm_bindgen]
pub fn eigen(args: JsValue) -> Result<JsValue, JsError> {
    let req: EigenRequest = parse("eigen", args)?;
    let model = req.model().map_err(js_error)?;
    let s = stability::spectrum(&model).map_err(js_error)?;
    result(&SpectrumResult::new(&model, &s))
}

/// `eigenSweep({links, b, k: [lo, hi, count], kMax})`: the spectrum at every `k` of the axis in
/// one call (the paper's Fig. 2) and, with `kMax`, the stable intervals in `(0, kMax]` of
/// `stableIntervals`, from the same model (one coupled added-mass expansion for both).
///
/// Returns `{k: Float64Array, eigenvalues: Float64Array, growthRate: Float64Array, verdict:
/// Uint8Array, perPoint, zeroIndex: Float64Array}`: `perPoint = 2N + 1` eigenvalues per `k`,
/// stored `(re, im)` interleaved, so point `i`'s eigenvalue `j` is at
/// `2 * (i * perPoint + j)`; `zeroIndex[i]` is the index `j` of point `i`'s structural zero.
/// With `kMax` also `intervals: Float64Array [lo0, hi0, ...]`, or `intervalsError` (the
/// search's message; the spectra stand without it).
#[wasm_bindgen(js_name = eigenSweep)]
pub fn eigen_sweep(args: JsValue) -> Result<JsValue, JsError> {
    let req: SweepRequest = parse("eigenSweep", args)?;
    let sweep = req.run().map_err(js_error)?;
    result(&SweepResult::new(sweep.k.values(), &sweep.spectra).with_intervals(sweep.intervals))
}

/// `stableIntervals({links, b, kMax})`: the stable intervals of uniform `k` in `(0, kMax]`, as a
/// `Float64Array` `[lo0, hi0, lo1, hi1, ...]`.
#[wasm_bindgen(js_name = stableIntervals)]
pub fn stable_intervals(args: JsValue) -> Result<Float64Array, JsError> {
    let req: IntervalsRequest = parse("stableIntervals", args)?;
    let iv = req.run().map_err(js_error)?;
    let flat: Vec<f64> = iv.iter().flatten().copied().collect();
    Ok(Float64Array::from(flat.as_slice()))
}

/// `stabilityMap({links, b: [lo, hi, count], k: [lo, hi, count]})`.
///
/// Returns `{b: Float64Array, k: Float64Array, growthRate: Float64Array, verdict: Uint8Array,
/// stats}`, row-major with one row per `k` value (`index = ik * b.length + ib`); verdict codes
/// are 0 stable, 1 divergence, 2 flutter. `stats` summarises the cells
/// ([`crate::output::MapStats`]): `{verdictCounts: [stable, divergence, flutter], maxGrowth,
/// sweep}`, `sweep` (`{dense, stableBetween, tracked, closedForm}`: how many cells were judged
/// by a dense eigen-solve, inferred stable, tracked, or by the closed form) in the paper's
/// fluid model, `null` in the others.
#[wasm_bindgen(js_name = stabilityMap)]
pub fn stability_map(args: JsValue) -> Result<JsValue, JsError> {
    let req: MapRequest = parse("stabilityMap", args)?;
    let (links, b, k) = req.parts().map_err(js_error)?;
    let fluid = req.fluid().map_err(js_error)?;
    let (m, sweep) = if fluid == crate::params::Fluid::default() {
        let (m, s) = crate::map::stability_map_with_stats(links, &b, &k).map_err(js_error)?;
        (m, Some(s))
    } else {
        let m = crate::map::stability_map_in(links, &b, &k, fluid).map_err(js_error)?;
        (m, None)
    };
    result(&MapResult::new(links, fluid, m).with_stats(sweep))
}

/// `mapCsv(b, k, verdict, growthRate)`: a stability map (the cell centres `b` and `k`, the
/// verdict codes and growth rates, row-major as `stabilityMap` returns them) as the CSV of
/// `linkfish figures`: `b,k,verdict,growth_rate`, one line per cell.
#[wasm_bindgen(js_name = mapCsv)]
pub fn map_csv(
    b: &[f64],
    k: &[f64],
    verdict: &[u8],
    growth_rate: &[f64],
) -> Result<String, JsError> {
    let verdict = crate::output::verdicts_of_codes(verdict).map_err(js_error)?;
    crate::output::map_csv(b, k, &verdict, growth_rate).map_err(js_error)
}

/// `runCsv(links, t, kineticEnergy, energy, theta)`: a run (the series of a `simulate` result of
/// `links` links) as CSV, `t,kinetic_energy,energy,theta_1,...`, one line per sample
/// ([`crate::output::run_csv`]: every number as the CSV files of linkfish write it).
#[wasm_bindgen(js_name = runCsv)]
pub fn run_csv(
    links: usize,
    t: &[f64],
    kinetic_energy: &[f64],
    energy: &[f64],
    theta: &[f64],
) -> Result<String, JsError> {
    crate::output::run_csv(links, t, kinetic_energy, energy, theta).map_err(js_error)
}

/// `stabilityBoundaries({links, b: [lo, hi, count], kMax})`: the stable intervals at every `b`.
///
/// Returns `{b: Float64Array, counts: Uint32Array, intervals: Float64Array}`: column `i` has
/// `counts[i]` intervals, stored in order as `[lo, hi]` pairs in `intervals`.
#[wasm_bindgen(js_name = stabilityBoundaries)]
pub fn stability_boundaries(args: JsValue) -> Result<JsValue, JsError> {
    let req: BoundariesRequest = parse("stabilityBoundaries", args)?;
    let (links, b, k_max) = req.parts().map_err(js_error)?;
    let fluid = req.fluid().map_err(js_error)?;
    let cols = crate::map::boundary_curves_in(links, &b, k_max, fluid).map_err(js_error)?;
    result(&ColumnsResult::new(&cols))
}

/// `boundaryTracks(b, counts, intervals)`: boundary columns in the layout of
/// `stabilityBoundaries` (column `i` at `b[i]` has `counts[i]` intervals, `[lo, hi]` pairs in
/// `intervals`) joined into the stable region's edges ([`crate::tracks::tracks`]):
/// `[{start, end, points: [{b, lo, hi}]}]`, one track per pair of edges.
#[wasm_bindgen(js_name = boundaryTracks)]
pub fn boundary_tracks(b: &[f64], counts: &[u32], intervals: &[f64]) -> Result<JsValue, JsError> {
    let total: usize = counts.iter().map(|&n| n as usize).sum();
    if counts.len() != b.len() || intervals.len() != 2 * total {
        return Err(JsError::new(&format!(
            "invalid boundaryTracks arguments: {} b values, {} counts and {} interval ends \
             (needs one count a column and two ends an interval)",
            b.len(),
            counts.len(),
            intervals.len()
        )));
    }
    let mut ends = intervals.chunks_exact(2).map(|p| [p[0], p[1]]);
    let columns: Vec<crate::map::BoundaryColumn> = b
        .iter()
        .zip(counts)
        .map(|(&b, &n)| crate::map::BoundaryColumn {
            b,
            intervals: ends.by_ref().take(n as usize).collect(),
        })
        .collect();
    result(&crate::tracks::tracks(&columns))
}

/// `edgeInB({links, k, bStable, bUnstable, steps, hydro, gap})`: the `b` where a stable region
/// ends at the fixed stiffness `k`, between a stable `bStable` and an unstable `bUnstable`,
/// located by `steps` (default 30) bisections on the verdict of `eigen`.
#[wasm_bindgen(js_name = edgeInB)]
pub fn edge_in_b(args: JsValue) -> Result<f64, JsError> {
    let req: EdgeRequest = parse("edgeInB", args)?;
    req.run().map_err(js_error)
}

/// `addedMass({links, b, theta, hydro, gap})`: the 3N x 3N fluid added mass at joint angles
/// `theta` (default straight), rows and columns body by body `(Omega, v_x, v_y)` in each body's
/// frame at its centre, paper units.
///
/// Returns `{links, b, gap, hydro, theta: Float64Array, addedMass: Float64Array}` (row-major).
#[wasm_bindgen(js_name = addedMass)]
pub fn added_mass(args: JsValue) -> Result<JsValue, JsError> {
    let req: crate::request::AddedMassRequest = parse("addedMass", args)?;
    let (model, theta, m) = req.run().map_err(js_error)?;
    result(&AddedMassResult::new(&model, theta, &m))
}

/// `continuumLimit({b, nMax})`: the stable region as `N -> infinity` at one `b` (what
/// `linkfish limit` prints; `nMax` defaults to 64).
///
/// Returns `{b, ladder: [{links, kRef, kappaIntervals: Float64Array}], kappaLimit,
/// kappaLimitError, continuumIntervals}`, the last three `Float64Array`s of `[lo, hi]` pairs
/// (`kappaLimitError` holds the error estimate of each end of `kappaLimit`).
#[wasm_bindgen(js_name = continuumLimit)]
pub fn continuum_limit(args: JsValue) -> Result<JsValue, JsError> {
    let req: LimitRequest = parse("continuumLimit", args)?;
    result(&LimitResult::new(&req.run().map_err(js_error)?))
}

/// `continuumBoundaries({b: [lo, hi, count]})`: the limit beam's stable `kappa`-intervals at
/// every `b` (at most 512 columns).
///
/// Returns `{b: Float64Array, counts: Uint32Array, intervals: Float64Array}` as
/// `stabilityBoundaries` does.
#[wasm_bindgen(js_name = continuumBoundaries)]
pub fn continuum_boundaries(args: JsValue) -> Result<JsValue, JsError> {
    let req: ContinuumBoundariesRequest = parse("continuumBoundaries", args)?;
    result(&ColumnsResult::new(&req.run().map_err(js_error)?))
}

/// `kRef({links})`: the reference stiffness `k_ref(N) = 1 / (4 sin^2(pi / 2N))`, so that
/// `kappa = k / k_ref(N)`.
#[wasm_bindgen(js_name = kRef)]
pub fn k_ref(args: JsValue) -> Result<f64, JsError> {
    let req: ChainRequest = parse("kRef", args)?;
    Ok(crate::limit::k_ref(req.links().map_err(js_error)?))
}

/// `viewLinks()`: the chains the long-chains view always draws ([`crate::limit::VIEW_LINKS`];
/// the current `N` is drawn too).
#[wasm_bindgen(js_name = viewLinks)]
pub fn view_links() -> Uint32Array {
    let links: Vec<u32> = crate::limit::VIEW_LINKS.iter().map(|&n| n as u32).collect();
    Uint32Array::from(links.as_slice())
}

/// `viewColumns({links})`: the `b` columns the long-chains view computes for `links` links
/// ([`crate::limit::view_columns`]).
#[wasm_bindgen(js_name = viewColumns)]
pub fn view_columns(args: JsValue) -> Result<u32, JsError> {
    let req: ChainRequest = parse("viewColumns", args)?;
    Ok(crate::limit::view_columns(req.links().map_err(js_error)?) as u32)
}

/// `kappaRegion({links, b: [lo, hi, count]})`: the stable `kappa`-intervals of `links` links at
/// every `b` ([`crate::limit::kappa_region`], `kappa = k / k_ref(N)` on `(0, KAPPA_MAX]`).
///
/// Returns `{b: Float64Array, counts: Uint32Array, intervals: Float64Array}` as
/// `stabilityBoundaries` does.
#[wasm_bindgen(js_name = kappaRegion)]
pub fn kappa_region(args: JsValue) -> Result<JsValue, JsError> {
    let req: KappaRegionRequest = parse("kappaRegion", args)?;
    result(&ColumnsResult::new(&req.run().map_err(js_error)?))
}

/// A parsed query as JavaScript sees it: `{state, errors}` (`parseState`) or `{state, view,
/// errors}` (`parseEmbed`), every rejected value listed and kept at its default.
#[derive(serde::Serialize)]
struct Parsed {
    state: crate::state::PageState,
    #[serde(skip_serializing_if = "Option::is_none")]
    view: Option<String>,
    errors: Vec<crate::state::FieldError>,
}

/// `parseState(query)`: the page state from a URL query string (see `state.rs` for the keys).
///
/// Returns `{state: {links, b, k, theta0, speed, tEnd, bRange, kRange, embed, views, hydro,
/// gap}, errors: [{field, message}]}`.
#[wasm_bindgen(js_name = parseState)]
pub fn parse_state(query: &str) -> Result<JsValue, JsError> {
    let (state, errors) = crate::state::PageState::parse(query);
    let view = None;
    result(&Parsed {
        state,
        view,
        errors,
    })
}

/// `parseEmbed(query)`: the attributes of one `<linkfish-view>` element, given as a query string
/// (`view=map&n=2&b=0.2&k=0.4`), parsed and validated exactly as the page's URL is
/// ([`crate::embed::EmbedState::parse`]).
///
/// Returns `{state: {...as parseState...}, view, errors: [{field, message}]}`.
#[wasm_bindgen(js_name = parseEmbed)]
pub fn parse_embed(query: &str) -> Result<JsValue, JsError> {
    let (crate::embed::EmbedState { state, view }, errors) = crate::embed::EmbedState::parse(query);
    let view = Some(view);
    result(&Parsed {
        state,
        view,
        errors,
    })
}

/// `embedKeys()`: the attributes a `<linkfish-view>` element takes ([`crate::embed::keys`]:
/// `view`, then the page's URL keys but `embed` and `views`), in order; the element's script
/// carries them from its build.
#[wasm_bindgen(js_name = embedKeys)]
pub fn embed_keys() -> js_sys::Array {
    strings(crate::embed::keys())
}

/// `embedViews()`: the views a `<linkfish-view>` element can show, in order.
#[wasm_bindgen(js_name = embedViews)]
pub fn embed_views() -> js_sys::Array {
    strings(crate::embed::views())
}

/// Names as a JavaScript array of strings.
fn strings(names: Vec<&str>) -> js_sys::Array {
    names.into_iter().map(JsValue::from_str).collect()
}

/// `presets()`: the page's one-click presets of the paper's Figs. 2 to 6
/// ([`crate::paper::presets`]), in order: `[{id, figure, label, query, expect, compare}]`, with
/// `query` the preset's page state as a URL query, `expect` the verdict the paper states and
/// `compare` the stiffnesses whose runs its figure draws together (Figs. 4a and 6a), if any.
#[wasm_bindgen]
pub fn presets() -> Result<JsValue, JsError> {
    #[derive(serde::Serialize)]
    struct Preset {
        id: String,
        figure: String,
        label: String,
        query: String,
        expect: &'static str,
        compare: Option<[f64; 3]>,
    }
    let list: Vec<Preset> = crate::paper::presets()
        .into_iter()
        .map(|p| Preset {
            query: crate::state::PageState::of_preset(&p).to_query(),
            expect: p.expect.as_str(),
            compare: p.compare,
            id: p.id,
            figure: p.figure,
            label: p.label,
        })
        .collect();
    result(&list)
}

/// `defaults()`: the page's default state (as `parseState` returns it), its URL keys
/// ([`crate::state::KEYS`]), the views it can show and those shown when the URL names none, and
/// the verdicts' names and colours by verdict code ([`crate::stability::Verdict::ALL`],
/// [`crate::output::VERDICT_RGB`]) and the long-chains view's chain colours
/// ([`crate::output::CHAIN_RGB`]), and the labels of the snapshots' times
/// ([`crate::simulate::snapshot_label`]: `0`, `T/3`, ...), and the added-mass models as
/// `[name, summary]` ([`crate::params::Hydro::ALL`]): `{state, keys, views, defaultViews,
/// verdicts, palette, chainPalette, snapshotLabels, hydros}`.
#[wasm_bindgen]
pub fn defaults() -> Result<JsValue, JsError> {
    use crate::state::{DEFAULT_VIEWS, KEYS, PageState, VIEWS};
    #[derive(serde::Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Defaults {
        state: PageState,
        keys: &'static [&'static str; 14],
        views: &'static [&'static str; 6],
        default_views: &'static [&'static str; 5],
        verdicts: &'static [crate::stability::Verdict; 3],
        palette: &'static [[u8; 3]; 3],
        chain_palette: &'static [[u8; 3]; 6],
        snapshot_labels: Vec<String>,
        hydros: [[&'static str; 2]; 2],
    }
    result(&Defaults {
        state: PageState::default(),
        keys: &KEYS,
        views: &VIEWS,
        default_views: &DEFAULT_VIEWS,
        verdicts: &crate::stability::Verdict::ALL,
        palette: &crate::output::VERDICT_RGB,
        chain_palette: &crate::output::CHAIN_RGB,
        snapshot_labels: (0..crate::simulate::SNAPSHOTS)
            .map(|j| crate::simulate::snapshot_label(j, None))
            .collect(),
        hydros: crate::params::Hydro::ALL.map(|h| [h.as_str(), h.summary()]),
    })
}

/// `kMark(state)`: the one `k` that the views of uniform `k` (the map, the eigenvalue sweep, the
/// long-chains view, the `k` slider) mark for a state ([`crate::state::PageState::k_mark`]: `k`,
/// or the mean of per-joint values); `undefined` for one link.
#[wasm_bindgen(js_name = kMark)]
pub fn k_mark(state: State) -> Result<Option<f64>, JsError> {
    Ok(page_state(state)?.k_mark())
}

/// `stateRequests(state)`: the requests the views of a state send, built by the core
/// ([`crate::state::PageState::eigen_request`] and its siblings): `{eigen, simulation, sweep}`,
/// the arguments of `eigen`, `Simulation` / `simulate` and `eigenSweep` (`sweep` is `null`
/// below 2 links, which have no `k` to sweep).
#[wasm_bindgen(js_name = stateRequests)]
pub fn state_requests(state: State) -> Result<JsValue, JsError> {
    let s = page_state(state)?;
    #[derive(serde::Serialize)]
    struct Requests {
        eigen: EigenRequest,
        simulation: SimulationRequest,
        sweep: Option<SweepRequest>,
    }
    let sweep = (s.links >= 2)
        .then(|| s.sweep_request())
        .transpose()
        .map_err(js_error)?;
    result(&Requests {
        eigen: s.eigen_request(),
        simulation: s.simulation_request(),
        sweep,
    })
}

/// `runSamples(state)`: the samples of a state's run as the page draws it
/// ([`crate::state::PageState::run_samples`]).
#[wasm_bindgen(js_name = runSamples)]
pub fn run_samples(state: State) -> Result<usize, JsError> {
    Ok(page_state(state)?.run_samples())
}

/// `sweepGrid(state)`: what the eigenvalue view of a state sweeps: `{k: [first, last, count],
/// kMax}`, the `k` axis of `eigenSweep` ([`crate::state::PageState::sweep_axis`]) and the
/// `kMax` of `stableIntervals` ([`crate::state::PageState::k_search`]).
#[wasm_bindgen(js_name = sweepGrid)]
pub fn sweep_grid(state: State) -> Result<JsValue, JsError> {
    let req = page_state(state)?.sweep_request().map_err(js_error)?;
    #[derive(serde::Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Grid {
        k: [f64; 3],
        k_max: Option<f64>,
    }
    result(&Grid {
        k: req.k,
        k_max: req.k_max,
    })
}

/// `snapshotTime(state, j, text)`: the time of snapshot `j` (from 0) typed as `text` in a run
/// of the state: `undefined` for the empty text (the core's snapshot); throws the core's
/// message for anything but a time of the run ([`crate::state::PageState::snapshot_time`]).
#[wasm_bindgen(js_name = snapshotTime)]
pub fn snapshot_time(state: State, j: usize, text: &str) -> Result<Option<f64>, JsError> {
    page_state(state)?.snapshot_time(j, text).map_err(js_error)
}

/// `mapPick(state, b, k, bStep, kStep)`: the URL keys a click at `(b, k)` on the map sets,
/// `{b, k}` (`{b}` for one link), rounded to the cells' steps
/// ([`crate::state::PageState::map_pick`]).
#[wasm_bindgen(js_name = mapPick)]
pub fn map_pick(
    state: State,
    b: f64,
    k: f64,
    b_step: f64,
    k_step: f64,
) -> Result<JsValue, JsError> {
    by_key(page_state(state)?.map_pick(b, k, b_step, k_step))
}

/// `limitPick(state, b, kappa)`: the URL keys a click at `(b, kappa)` on the long-chains view
/// sets, `{b, k}` with `k = kappa k_ref(N)` (`{b}` for one link)
/// ([`crate::state::PageState::limit_pick`]).
#[wasm_bindgen(js_name = limitPick)]
pub fn limit_pick(state: State, b: f64, kappa: f64) -> Result<JsValue, JsError> {
    by_key(page_state(state)?.limit_pick(b, kappa))
}

/// `roundToStep(x, step)`: `x` rounded for a control of resolution `step`, as picked points are
/// ([`crate::state::round_to_step`]; the page's sliders).
#[wasm_bindgen(js_name = roundToStep)]
pub fn round_to_step(x: f64, step: f64) -> f64 {
    crate::state::round_to_step(x, step)
}

/// `nearestSample(times, t)`: the sample of a run (its times `times`) nearest to time `t`
/// ([`crate::simulate::nearest_sample`], the rule of the core's snapshots).
#[wasm_bindgen(js_name = nearestSample)]
pub fn nearest_sample(times: &[f64], t: f64) -> usize {
    simulate::nearest_sample(times, t)
}

#[wasm_bindgen]
extern "C" {
    /// A state object as `parseState` returns it (`PageState` in `linkfish.d.ts`), checked by
    /// each function it is passed to.
    #[wasm_bindgen(typescript_type = "PageState")]
    pub type State;
}

/// A [`State`] read as the core's page state.
fn page_state(state: State) -> Result<crate::state::PageState, JsError> {
    serde_wasm_bindgen::from_value(state.into())
        .map_err(|e| JsError::new(&format!("invalid state: {e}")))
}

/// Values by name as one object (URL keys to change: `null` for a key reset to its default).
fn by_key<K: Ord + serde::Serialize, V: serde::Serialize>(
    pairs: impl IntoIterator<Item = (K, V)>,
) -> Result<JsValue, JsError> {
    result(&pairs.into_iter().collect::<BTreeMap<_, _>>())
}

/// `linksChanges(state, text, lastK)`: the URL keys that follow typing `text` as the number of
/// links ([`crate::state::PageState::links_changes`]): `{n, k, theta0}` and `kmax` while the
/// map shows the default `k` range.
#[wasm_bindgen(js_name = linksChanges)]
pub fn links_changes(state: State, text: &str, last_k: f64) -> Result<JsValue, JsError> {
    by_key(page_state(state)?.links_changes(text, last_k))
}

/// `hydroChanges(state, hydro)`: the URL keys that follow choosing the fluid model `hydro`
/// ([`crate::state::PageState::hydro_changes`]).
#[wasm_bindgen(js_name = hydroChanges)]
pub fn hydro_changes(state: State, hydro: &str) -> Result<JsValue, JsError> {
    let hydro = crate::params::Hydro::parse(hydro).map_err(js_error)?;
    by_key(page_state(state)?.hydro_changes(hydro))
}

/// `stateValues(state)`: the text of each URL key for a state, as its control shows it
/// ([`crate::state::PageState::values`]): `{n, b, k, theta0, speed, t, ...}`, `k` and `theta0`
/// one value when uniform and absent for one link.
#[wasm_bindgen(js_name = stateValues)]
pub fn state_values(state: State) -> Result<JsValue, JsError> {
    by_key(page_state(state)?.values())
}

/// `describeState(state)`: the state in one line, `N = 2, b = 0.2, k = 0.4` (or the per-joint
/// list, or `no joint`), as the page and `linkfish snapshot` name it
/// ([`crate::state::PageState::summary`]).
#[wasm_bindgen(js_name = describeState)]
pub fn describe_state(state: State) -> Result<String, JsError> {
    Ok(page_state(state)?.summary())
}

/// `stateToQuery(state)`: the query string (without `?`) for a state object as returned by
/// `parseState`; the state is validated by parsing the result again.
#[wasm_bindgen(js_name = stateToQuery)]
pub fn state_to_query(state: State) -> Result<String, JsError> {
    let query = page_state(state)?.to_query();
    let (_, errors) = crate::state::PageState::parse(&query);
    match errors.first() {
        Some(e) => Err(JsError::new(&e.message)),
        None => Ok(query),
    }
}

/// A completed nonlinear run: `new Simulation({links, b, k, theta0, tEnd, samples, rtol, speed})`,
/// its series read one by one (`simulate()` returns them all in one object).
///
/// Invalid arguments throw. An integration failure does not: the samples computed until then
/// are kept and `error()` says at what time and why.
#[wasm_bindgen]
pub struct Simulation {
    run: TrajectoryResult,
}

/// The run of a simulation request (the samples up to a failure included).
fn run_of(args: JsValue) -> Result<TrajectoryResult, JsError> {
    let req: SimulationRequest = parse("Simulation", args)?;
    let config = req.config().map_err(js_error)?;
    Ok(TrajectoryResult::new(&config, &simulate::simulate(&config)))
}

#[wasm_bindgen]
impl Simulation {
    /// Validates the arguments and runs the simulation.
    #[wasm_bindgen(constructor)]
    pub fn new(args: JsValue) -> Result<Simulation, JsError> {
        Ok(Simulation { run: run_of(args)? })
    }

    /// Number of links.
    pub fn links(&self) -> usize {
        self.run.links
    }

    /// Number of samples computed (fewer than requested if the run failed).
    pub fn samples(&self) -> usize {
        self.run.samples
    }

    /// Relative energy drift `max |E - E0| / |E0|`.
    #[wasm_bindgen(js_name = energyDrift)]
    pub fn energy_drift(&self) -> f64 {
        self.run.energy_drift
    }

    /// Relative drift of `|P|`.
    #[wasm_bindgen(js_name = momentumDrift)]
    pub fn momentum_drift(&self) -> f64 {
        self.run.momentum_drift
    }

    /// First time two non-neighbouring links overlap, or `undefined`.
    #[wasm_bindgen(js_name = selfIntersectionTime)]
    pub fn self_intersection_time(&self) -> Option<f64> {
        self.run.self_intersection_time
    }

    /// Why the run stopped early, or `undefined`.
    pub fn error(&self) -> Option<String> {
        self.run.error.clone()
    }

    /// Accepted integrator steps.
    pub fn steps(&self) -> usize {
        self.run.steps
    }
}

/// The series getters of [`Simulation`], each one field of its [`TrajectoryResult`] as a typed
/// array: `jsName => field: TypedArray;`.
macro_rules! series {
    ($($(#[$doc:meta])* $js:ident => $field:ident: $array:ident;)*) => {
        #[wasm_bindgen]
        impl Simulation {
            $(
                $(#[$doc])*
                #[wasm_bindgen(js_name = $js)]
                pub fn $field(&self) -> $array {
                    $array::from(self.run.$field.data())
                }
            )*
        }
    };
}

series! {
    /// Sample times.
    t => t: Float64Array;
    /// Kinetic energy of bodies and fluid at each sample.
    kineticEnergy => kinetic_energy: Float64Array;
    /// Total energy at each sample.
    energy => energy: Float64Array;
    /// Joint angles, `samples x (N - 1)`, row-major.
    theta => theta: Float64Array;
    /// Link poses, `samples x N x 3` (`x, y, heading`), row-major.
    poses => poses: Float64Array;
    /// The hinges of every sample, `samples x (N - 1) x 2` (`x, y`), row-major
    /// ([`crate::kinematics::Landmarks`]).
    hinges => hinges: Float64Array;
    /// The front tip of the head link at every sample, `samples x 2`.
    headTips => head_tips: Float64Array;
    /// The rear tip of the tail link at every sample, `samples x 2`.
    tailTips => tail_tips: Float64Array;
    /// The centroid of the link centres at every sample, `samples x 2`.
    centroids => centroids: Float64Array;
    /// The samples of the snapshots at `t = 0, T/3, 2T/3, T`
    /// ([`crate::simulate::Trajectory::snapshot_indices`]).
    snapshotIndices => snapshot_indices: Uint32Array;
}

/// All sample series of a run in one plain object, the one trajectory result of JavaScript
/// (the page's workers hand it on as it is; [`TrajectoryResult`], what `linkfish simulate`
/// prints): `{links, samples, steps, method, t, kineticEnergy, energy, theta, poses, hinges,
/// headTips, tailTips, centroids, snapshotIndices, kineticEnergyVariation, energyDrift,
/// momentumDrift, selfIntersectionTime, error}` (`null` for no overlap and no error).
#[wasm_bindgen]
pub fn simulate(args: JsValue) -> Result<JsValue, JsError> {
    result(&run_of(args)?)
}
