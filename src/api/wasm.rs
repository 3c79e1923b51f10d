//! The WebAssembly binding: thin conversions between JavaScript values and the core, nothing
//! else. Every exported function takes one plain object, validates it through
//! [`crate::request`] (the same checks and messages as the CLI) and returns plain objects with
//! typed arrays, or throws a JavaScript `Error` carrying the core's message. A panic hook
//! reports any bug to the console; no panic is expected to reach it.

use crate::error::Error;
use crate::request::{
    BoundariesRequest, ContinuumBoundariesRequest, EigenRequest, IntervalsRequest, KRefRequest,
    LimitRequest, MapRequest, SimulationRequest, SweepRequest,
};
use crate::simulate::{self, Trajectory};
use crate::stability;
use js_sys::{Float64Array, Object, Reflect, Uint8Array, Uint32Array};
use serde::de::DeserializeOwned;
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

/// A serde value as a JavaScript value (plain objects and arrays).
fn to_js(value: &impl serde::Serialize) -> Result<JsValue, JsError> {
    serde_wasm_bindgen::to_value(value).map_err(|e| JsError::new(&e.to_string()))
}

/// Columns of stable intervals as `{b: Float64Array, counts: Uint32Array, intervals:
/// Float64Array}`: column `i` has `counts[i]` `[lo, hi]` pairs, stored in order in `intervals`.
fn columns_object<'a>(columns: impl Iterator<Item = (f64, &'a [[f64; 2]])> + Clone) -> Object {
    let bs: Vec<f64> = columns.clone().map(|c| c.0).collect();
    let counts: Vec<u32> = columns.clone().map(|c| c.1.len() as u32).collect();
    let flat: Vec<f64> = columns
        .flat_map(|c| c.1.iter().flatten().copied())
        .collect();
    let o = Object::new();
    set(&o, "b", Float64Array::from(bs.as_slice()));
    set(&o, "counts", Uint32Array::from(counts.as_slice()));
    set(&o, "intervals", Float64Array::from(flat.as_slice()));
    o
}

fn set(obj: &Object, key: &str, value: impl Into<JsValue>) {
    // Setting a property on a fresh plain object cannot fail.
    let _ = Reflect::set(obj, &JsValue::from_str(key), &value.into());
}

/// The index of the structural zero in a spectrum's eigenvalues (-1 if absent).
fn zero_index(s: &stability::Spectrum) -> f64 {
    s.structural_zero().map_or(-1.0, |i| i as f64)
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The table of accepted ranges (see `params::limits`), for inputs to show and enforce.
#[wasm_bindgen]
pub fn limits() -> Object {
    use crate::params::limits as l;
    let o = Object::new();
    set(&o, "maxLinks", l::MAX_LINKS as f64);
    set(&o, "maxLinksPage", l::MAX_LINKS_PAGE as f64);
    set(&o, "bMin", l::B_MIN);
    set(&o, "bMax", l::B_MAX);
    set(&o, "kMax", l::K_MAX);
    set(&o, "kMaxSearch", l::K_MAX_SEARCH);
    set(&o, "thetaMax", l::THETA_MAX);
    set(&o, "speedMax", l::SPEED_MAX);
    set(&o, "tEndMax", l::T_END_MAX);
    set(&o, "samplesMax", l::SAMPLES_MAX as f64);
    set(&o, "rtolMin", l::RTOL_MIN);
    set(&o, "rtolMax", l::RTOL_MAX);
    set(&o, "gridAxisMax", l::GRID_AXIS_MAX as f64);
    set(&o, "gridCellsMax", l::GRID_CELLS_MAX as f64);
    set(&o, "gapMax", l::GAP_MAX);
    set(&o, "gapMinCoupled", l::GAP_MIN_COUPLED);
    set(&o, "bMinCoupled", crate::hydro::B_MIN_COUPLED);
    set(&o, "bMaxCoupled", crate::hydro::B_MAX_COUPLED);
    o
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
/// values), growthRate, verdict: "stable" | "divergence" | "flutter", zeroIndex}` (`zeroIndex`:
/// the index of the structural zero among the eigenvalues).
#[wasm_bindgen]
pub fn eigen(args: JsValue) -> Result<Object, JsError> {
    let req: EigenRequest = parse("eigen", args)?;
    let model = req.model().map_err(js_error)?;
    let s = stability::spectrum(&model).map_err(js_error)?;
    let ev: Vec<f64> = s.eigenvalues.iter().flat_map(|z| [z.re, z.im]).collect();
    let o = Object::new();
    set(&o, "links", model.links() as f64);
    set(&o, "b", model.b());
    set(&o, "k", Float64Array::from(model.stiffness()));
    set(&o, "hydro", model.hydro().as_str());
    set(&o, "gap", model.gap());
    set(&o, "eigenvalues", Float64Array::from(ev.as_slice()));
    set(&o, "growthRate", s.growth_rate);
    set(&o, "verdict", s.verdict.as_str());
    set(&o, "zeroIndex", zero_index(&s));
    Ok(o)
}

/// `eigenSweep({links, b, k: [lo, hi, count]})`: the spectrum at every `k` of the axis in one
/// call (the paper's Fig. 2).
///
/// Returns `{k: Float64Array, eigenvalues: Float64Array, growthRate: Float64Array, verdict:
/// Uint8Array, perPoint, zeroIndex: Float64Array}`: `perPoint = 2N + 1` eigenvalues per `k`,
/// stored `(re, im)` interleaved, so point `i`'s eigenvalue `j` is at
/// `2 * (i * perPoint + j)`; `zeroIndex[i]` is the index `j` of point `i`'s structural zero.
#[wasm_bindgen(js_name = eigenSweep)]
pub fn eigen_sweep(args: JsValue) -> Result<Object, JsError> {
    let req: SweepRequest = parse("eigenSweep", args)?;
    let (k, spectra) = req.run().map_err(js_error)?;
    let per_point = spectra.first().map_or(0, |s| s.eigenvalues.len());
    let ev: Vec<f64> = spectra
        .iter()
        .flat_map(|s| s.eigenvalues.iter().flat_map(|z| [z.re, z.im]))
        .collect();
    let growth: Vec<f64> = spectra.iter().map(|s| s.growth_rate).collect();
    let codes: Vec<u8> = spectra.iter().map(|s| s.verdict.code()).collect();
    let zeros: Vec<f64> = spectra.iter().map(zero_index).collect();
    let o = Object::new();
    set(&o, "k", Float64Array::from(k.values().as_slice()));
    set(&o, "eigenvalues", Float64Array::from(ev.as_slice()));
    set(&o, "growthRate", Float64Array::from(growth.as_slice()));
    set(&o, "verdict", Uint8Array::from(codes.as_slice()));
    set(&o, "perPoint", per_point as f64);
    set(&o, "zeroIndex", Float64Array::from(zeros.as_slice()));
    Ok(o)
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
/// Returns `{b: Float64Array, k: Float64Array, growthRate: Float64Array, verdict: Uint8Array}`,
/// row-major with one row per `k` value (`index = ik * b.length + ib`); verdict codes are
/// 0 stable, 1 divergence, 2 flutter.
#[wasm_bindgen(js_name = stabilityMap)]
pub fn stability_map(args: JsValue) -> Result<Object, JsError> {
    let req: MapRequest = parse("stabilityMap", args)?;
    let (links, b, k) = req.parts().map_err(js_error)?;
    let fluid = req.fluid().map_err(js_error)?;
    let m = crate::map::stability_map_in(links, &b, &k, fluid).map_err(js_error)?;
    let codes: Vec<u8> = m.verdict.iter().map(|v| v.code()).collect();
    let o = Object::new();
    set(&o, "b", Float64Array::from(m.b.as_slice()));
    set(&o, "k", Float64Array::from(m.k.as_slice()));
    set(
        &o,
        "growthRate",
        Float64Array::from(m.growth_rate.as_slice()),
    );
    set(&o, "verdict", Uint8Array::from(codes.as_slice()));
    Ok(o)
}

/// `stabilityBoundaries({links, b: [lo, hi, count], kMax})`: the stable intervals at every `b`.
///
/// Returns `{b: Float64Array, counts: Uint32Array, intervals: Float64Array}`: column `i` has
/// `counts[i]` intervals, stored in order as `[lo, hi]` pairs in `intervals`.
#[wasm_bindgen(js_name = stabilityBoundaries)]
pub fn stability_boundaries(args: JsValue) -> Result<Object, JsError> {
    let req: BoundariesRequest = parse("stabilityBoundaries", args)?;
    let (links, b, k_max) = req.parts().map_err(js_error)?;
    let fluid = req.fluid().map_err(js_error)?;
    let cols = crate::map::boundary_curves_in(links, &b, k_max, fluid).map_err(js_error)?;
    Ok(columns_object(
        cols.iter().map(|c| (c.b, c.intervals.as_slice())),
    ))
}

/// `addedMass({links, b, theta, hydro, gap})`: the 3N x 3N fluid added mass at joint angles
/// `theta` (default straight), rows and columns body by body `(Omega, v_x, v_y)` in each body's
/// frame at its centre, paper units.
///
/// Returns `{links, b, gap, hydro, theta: Float64Array, addedMass: Float64Array}` (row-major).
#[wasm_bindgen(js_name = addedMass)]
pub fn added_mass(args: JsValue) -> Result<Object, JsError> {
    let req: crate::request::AddedMassRequest = parse("addedMass", args)?;
    let (model, theta, m) = req.run().map_err(js_error)?;
    let rows: Vec<f64> = m.transpose().iter().copied().collect();
    let o = Object::new();
    set(&o, "links", model.links() as f64);
    set(&o, "b", model.b());
    set(&o, "gap", model.gap());
    set(&o, "hydro", model.hydro().as_str());
    set(&o, "theta", Float64Array::from(theta.as_slice()));
    set(&o, "addedMass", Float64Array::from(rows.as_slice()));
    Ok(o)
}

/// `continuumLimit({b, nMax})`: the stable region as `N -> infinity` at one `b` (what
/// `linkfish limit` prints; `nMax` defaults to 64).
///
/// Returns `{b, ladder: [{links, kRef, kappaIntervals: Float64Array}], kappaLimit,
/// kappaLimitError, continuumIntervals}`, the last three `Float64Array`s of `[lo, hi]` pairs
/// (`kappaLimitError` holds the error estimate of each end of `kappaLimit`).
#[wasm_bindgen(js_name = continuumLimit)]
pub fn continuum_limit(args: JsValue) -> Result<Object, JsError> {
    let req: LimitRequest = parse("continuumLimit", args)?;
    let l = req.run().map_err(js_error)?;
    let flat = |iv: &[[f64; 2]]| {
        let v: Vec<f64> = iv.iter().flatten().copied().collect();
        Float64Array::from(v.as_slice())
    };
    let ladder = js_sys::Array::new();
    for row in &l.ladder {
        let r = Object::new();
        set(&r, "links", row.links as f64);
        set(&r, "kRef", row.k_ref);
        set(&r, "kappaIntervals", flat(&row.kappa_intervals));
        ladder.push(&r);
    }
    let o = Object::new();
    set(&o, "b", l.b);
    set(&o, "ladder", ladder);
    set(&o, "kappaLimit", flat(&l.kappa_limit));
    set(&o, "kappaLimitError", flat(&l.kappa_limit_error));
    set(&o, "continuumIntervals", flat(&l.continuum_intervals));
    Ok(o)
}

/// `continuumBoundaries({b: [lo, hi, count]})`: the limit beam's stable `kappa`-intervals at
/// every `b` (at most 512 columns).
///
/// Returns `{b: Float64Array, counts: Uint32Array, intervals: Float64Array}` as
/// `stabilityBoundaries` does.
#[wasm_bindgen(js_name = continuumBoundaries)]
pub fn continuum_boundaries(args: JsValue) -> Result<Object, JsError> {
    let req: ContinuumBoundariesRequest = parse("continuumBoundaries", args)?;
    let cols = req.run().map_err(js_error)?;
    Ok(columns_object(cols.iter().map(|c| (c.0, c.1.as_slice()))))
}

/// `kRef({links})`: the reference stiffness `k_ref(N) = 1 / (4 sin^2(pi / 2N))`, so that
/// `kappa = k / k_ref(N)`.
#[wasm_bindgen(js_name = kRef)]
pub fn k_ref(args: JsValue) -> Result<f64, JsError> {
    let req: KRefRequest = parse("kRef", args)?;
    req.run().map_err(js_error)
}

/// `parseState(query)`: the page state from a URL query string (see `state.rs` for the keys).
///
/// Returns `{state: {links, b, k, theta0, speed, tEnd, bRange, kRange, embed, views},
/// errors: [{field, message}]}`; every rejected value keeps its default and is listed.
#[wasm_bindgen(js_name = parseState)]
pub fn parse_state(query: &str) -> Result<JsValue, JsError> {
    let (state, errors) = crate::state::PageState::parse(query);
    let o = Object::new();
    set(&o, "state", to_js(&state)?);
    set(&o, "errors", to_js(&errors)?);
    Ok(o.into())
}

/// `parseEmbed(query)`: the attributes of one `<linkfish-view>` element, given as a query string
/// (`view=map&n=2&b=0.2&k=0.4`), parsed and validated exactly as the page's URL is
/// ([`crate::embed::EmbedState::parse`]).
///
/// Returns `{state: {...as parseState...}, view, errors: [{field, message}]}`.
#[wasm_bindgen(js_name = parseEmbed)]
pub fn parse_embed(query: &str) -> Result<JsValue, JsError> {
    let (embed, errors) = crate::embed::EmbedState::parse(query);
    let o = Object::new();
    set(&o, "state", to_js(&embed.state)?);
    set(&o, "view", embed.view);
    set(&o, "errors", to_js(&errors)?);
    Ok(o.into())
}

/// `embedViews()`: the views a `<linkfish-view>` element can show, in order.
#[wasm_bindgen(js_name = embedViews)]
pub fn embed_views() -> js_sys::Array {
    crate::embed::views()
        .into_iter()
        .map(JsValue::from_str)
        .collect()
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
    to_js(&list)
}

/// `defaults()`: the page's default state (as `parseState` returns it), the views it can show
/// and those shown when the URL names none: `{state, views, defaultViews}`.
#[wasm_bindgen]
pub fn defaults() -> Result<JsValue, JsError> {
    use crate::state::{DEFAULT_VIEWS, PageState, VIEWS};
    let o = Object::new();
    set(&o, "state", to_js(&PageState::default())?);
    set(
        &o,
        "views",
        VIEWS
            .iter()
            .copied()
            .map(JsValue::from_str)
            .collect::<js_sys::Array>(),
    );
    set(
        &o,
        "defaultViews",
        DEFAULT_VIEWS
            .iter()
            .copied()
            .map(JsValue::from_str)
            .collect::<js_sys::Array>(),
    );
    Ok(o.into())
}

/// `stateToQuery(state)`: the query string (without `?`) for a state object as returned by
/// `parseState`; the state is validated by parsing the result again.
#[wasm_bindgen(js_name = stateToQuery)]
pub fn state_to_query(state: JsValue) -> Result<String, JsError> {
    let state: crate::state::PageState = serde_wasm_bindgen::from_value(state)
        .map_err(|e| JsError::new(&format!("invalid state: {e}")))?;
    let query = state.to_query();
    let (_, errors) = crate::state::PageState::parse(&query);
    match errors.first() {
        Some(e) => Err(JsError::new(&e.message)),
        None => Ok(query),
    }
}

/// A completed nonlinear run: `new Simulation({links, b, k, theta0, tEnd, samples, rtol, speed})`.
///
/// Invalid arguments throw. An integration failure does not: the samples computed until then
/// are kept and `error()` says at what time and why.
#[wasm_bindgen]
pub struct Simulation {
    links: usize,
    gap: f64,
    trajectory: Trajectory,
}

#[wasm_bindgen]
impl Simulation {
    /// Validates the arguments and runs the simulation.
    #[wasm_bindgen(constructor)]
    pub fn new(args: JsValue) -> Result<Simulation, JsError> {
        let req: SimulationRequest = parse("Simulation", args)?;
        let config = req.config().map_err(js_error)?;
        let links = config.model.links();
        Ok(Simulation {
            links,
            gap: config.model.gap(),
            trajectory: simulate::simulate(&config),
        })
    }

    /// Number of links.
    pub fn links(&self) -> usize {
        self.links
    }

    /// Number of samples computed (fewer than requested if the run failed).
    pub fn samples(&self) -> usize {
        self.trajectory.t.len()
    }

    /// Sample times.
    pub fn t(&self) -> Float64Array {
        Float64Array::from(self.trajectory.t.as_slice())
    }

    /// Kinetic energy of bodies and fluid at each sample.
    #[wasm_bindgen(js_name = kineticEnergy)]
    pub fn kinetic_energy(&self) -> Float64Array {
        Float64Array::from(self.trajectory.kinetic_energy.as_slice())
    }

    /// Total energy at each sample.
    pub fn energy(&self) -> Float64Array {
        Float64Array::from(self.trajectory.energy.as_slice())
    }

    /// Joint angles, `samples x (N - 1)`, row-major.
    pub fn theta(&self) -> Float64Array {
        let flat: Vec<f64> = self.trajectory.theta.iter().flatten().copied().collect();
        Float64Array::from(flat.as_slice())
    }

    /// Link poses, `samples x N x 3` (`x, y, heading`), row-major.
    pub fn poses(&self) -> Float64Array {
        let flat: Vec<f64> = self
            .trajectory
            .poses
            .iter()
            .flatten()
            .flatten()
            .copied()
            .collect();
        Float64Array::from(flat.as_slice())
    }

    /// The hinges of every sample, `samples x (N - 1) x 2` (`x, y`), row-major
    /// ([`crate::kinematics::Landmarks`]).
    pub fn hinges(&self) -> Float64Array {
        self.landmarks(|l| l.hinges.iter().flatten().copied().collect())
    }

    /// The front tip of the head link at every sample, `samples x 2`.
    #[wasm_bindgen(js_name = headTips)]
    pub fn head_tips(&self) -> Float64Array {
        self.landmarks(|l| l.head_tip.to_vec())
    }

    /// The rear tip of the tail link at every sample, `samples x 2`.
    #[wasm_bindgen(js_name = tailTips)]
    pub fn tail_tips(&self) -> Float64Array {
        self.landmarks(|l| l.tail_tip.to_vec())
    }

    /// The centroid of the link centres at every sample, `samples x 2`.
    pub fn centroids(&self) -> Float64Array {
        self.landmarks(|l| l.centroid.to_vec())
    }

    /// Relative energy drift `max |E - E0| / |E0|`.
    #[wasm_bindgen(js_name = energyDrift)]
    pub fn energy_drift(&self) -> f64 {
        self.trajectory.energy_drift
    }

    /// Relative drift of `|P|`.
    #[wasm_bindgen(js_name = momentumDrift)]
    pub fn momentum_drift(&self) -> f64 {
        self.trajectory.momentum_drift
    }

    /// First time two non-neighbouring links overlap, or `undefined`.
    #[wasm_bindgen(js_name = selfIntersectionTime)]
    pub fn self_intersection_time(&self) -> Option<f64> {
        self.trajectory.self_intersection_time
    }

    /// Why the run stopped early, or `undefined`.
    pub fn error(&self) -> Option<String> {
        self.trajectory.error.as_ref().map(|e| e.to_string())
    }

    /// Accepted integrator steps.
    pub fn steps(&self) -> usize {
        self.trajectory.steps
    }
}

impl Simulation {
    fn landmarks(&self, part: impl Fn(&crate::kinematics::Landmarks) -> Vec<f64>) -> Float64Array {
        let flat: Vec<f64> = self
            .trajectory
            .poses
            .iter()
            .flat_map(|p| part(&crate::kinematics::Landmarks::of(p, self.gap)))
            .collect();
        Float64Array::from(flat.as_slice())
    }
}

/// All sample series of a run in one plain object, the one trajectory result of JavaScript
/// (the page's workers hand it on as it is): `{links, samples, steps, t, kineticEnergy, energy,
/// theta, poses, hinges, headTips, tailTips, centroids, energyDrift, momentumDrift,
/// selfIntersectionTime, error}` (`null` for no overlap and no error).
#[wasm_bindgen]
pub fn simulate(args: JsValue) -> Result<Object, JsError> {
    let sim = Simulation::new(args)?;
    let o = Object::new();
    set(&o, "links", sim.links as f64);
    set(&o, "samples", sim.samples() as f64);
    set(&o, "steps", sim.steps() as f64);
    set(&o, "t", sim.t());
    set(&o, "kineticEnergy", sim.kinetic_energy());
    set(&o, "energy", sim.energy());
    set(&o, "theta", sim.theta());
    set(&o, "poses", sim.poses());
    set(&o, "hinges", sim.hinges());
    set(&o, "headTips", sim.head_tips());
    set(&o, "tailTips", sim.tail_tips());
    set(&o, "centroids", sim.centroids());
    set(&o, "energyDrift", sim.energy_drift());
    set(&o, "momentumDrift", sim.momentum_drift());
    set(
        &o,
        "selfIntersectionTime",
        sim.self_intersection_time()
            .map(JsValue::from)
            .unwrap_or(JsValue::NULL),
    );
    set(
        &o,
        "error",
        sim.error().map(JsValue::from).unwrap_or(JsValue::NULL),
    );
    Ok(o)
}
