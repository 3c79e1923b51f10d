//! Requests as they arrive from the command line, JavaScript or a URL, and their conversion to
//! validated core types. The CLI and the wasm API both go through here, so they accept exactly
//! the same inputs and report exactly the same messages.
//!
//! Numbers arrive as `f64` (JavaScript has no integers); counts are checked to be integral.

use crate::error::{Error, Result, quoted};
use crate::map::Axis;
use crate::params::{Fluid, JointValues, Model, check_count, fmt_value, limits, values};
use crate::simulate::{DEFAULT_RTOL, DEFAULT_SAMPLES, Method, SimulationConfig};
use serde::Deserialize;

/// The one number parser of text inputs (command-line arguments, URL values): trims the text
/// and parses it; Rust's parser also accepts `inf` and `nan`, which are passed on for the range
/// checks to reject with the common message.
pub fn number(name: &str, text: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| Error::input(name, quoted(text), "must be a number"))
}

/// Per-joint values as text: `0.4` (one value for every joint) or `0.4,0.5,...` (one per
/// joint); the empty text is the empty list (one link, no joint). At most
/// [`limits::MAX_LINKS`] values are read.
pub fn joint_values(name: &str, text: &str) -> Result<JointValues> {
    if text.trim().is_empty() {
        return Ok(JointValues::PerJoint(Vec::new()));
    }
    let count = text.split(',').count();
    if count > limits::MAX_LINKS {
        return Err(Error::input(
            name,
            values(count),
            format!("at most {}", values(limits::MAX_LINKS)),
        ));
    }
    let v = text
        .split(',')
        .map(|p| number(name, p))
        .collect::<Result<Vec<f64>>>()?;
    Ok(match v.as_slice() {
        [one] => JointValues::Uniform(*one),
        _ => JointValues::PerJoint(v),
    })
}

/// Converts a count given as a number to an integer in `[lo, hi]`.
pub fn count_from(name: &str, value: f64, lo: usize, hi: usize) -> Result<usize> {
    if !(value.is_finite() && value.fract() == 0.0 && value >= lo as f64 && value <= hi as f64) {
        return Err(Error::input(
            name,
            fmt_value(value),
            format!("must be an integer in [{lo}, {hi}]"),
        ));
    }
    check_count(name, value as usize, lo, hi)
}

/// The validated body of a request (`eigen`, `Simulation`): `links` links of aspect ratio `b`
/// and stiffness `k` in `fluid`.
fn body(links: f64, b: f64, k: &Option<JointValues>, fluid: Fluid) -> Result<Model> {
    Model::new(links_from(links)?, b, k.clone())?.with_fluid(fluid)
}

/// Converts a number of links of one body (eigenvalues, intervals, simulations).
pub fn links_from(value: f64) -> Result<usize> {
    count_from("links", value, 1, limits::MAX_LINKS)
}

/// Converts a number of links of a map, a k-sweep, boundary curves or the page's state
/// (at most [`limits::MAX_LINKS_PAGE`]).
pub fn links_from_page(value: f64) -> Result<usize> {
    count_from("links", value, 1, limits::MAX_LINKS_PAGE)
}

/// Declares a request: a `Deserialize` struct whose keys are its fields in camelCase, unknown
/// keys refused by serde (no list of keys kept by hand); `Serialize` with the same keys, for
/// the requests the core builds itself (a page state's, [`crate::state::PageState`]). `+ fluid` adds the fields of every
/// request that takes a fluid model, `hydro` and `gap`, and [`fluid`](EigenRequest::fluid),
/// their validated [`Fluid`].
macro_rules! request {
    ($(#[$m:meta])* pub struct $name:ident { $($body:tt)* } + fluid) => {
        request! {
            $(#[$m])*
            pub struct $name {
                $($body)*
                /// Added-mass model, `decoupled` (default) or `coupled`.
                #[serde(default)]
                pub hydro: Option<String>,
                /// Gap between neighbouring tips (default 0).
                #[serde(default)]
                pub gap: Option<f64>,
            }
        }
        impl $name {
            /// The validated fluid model.
            pub fn fluid(&self) -> Result<Fluid> {
                Fluid::from_options(self.hydro.as_deref(), self.gap)
            }
        }
    };
    ($(#[$m:meta])* pub struct $name:ident { $($body:tt)* }) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
        #[serde(rename_all = "camelCase", deny_unknown_fields)]
        pub struct $name { $($body)* }
    };
}

/// [`links_from_page`] for what varies `k` (`what` needs a joint): at least 2 links.
fn links_with_joint(value: f64, what: &str) -> Result<usize> {
    joint_needed(links_from_page(value)?, what)
}

/// `links`, refused with `what` (needs a joint) below 2.
fn joint_needed(links: usize, what: &str) -> Result<usize> {
    if links < 2 {
        return Err(Error::input(
            "links",
            links,
            format!("{what} at least 2 links"),
        ));
    }
    Ok(links)
}

request! {
/// `eigen({links, b, k})` / `linkfish eig`.
pub struct EigenRequest {
    /// Number of links.
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// Stiffness (absent for one link).
    #[serde(default)]
    pub k: Option<JointValues>,
} + fluid
}

impl EigenRequest {
    /// The validated model.
    pub fn model(&self) -> Result<Model> {
        body(self.links, self.b, &self.k, self.fluid()?)
    }
}

request! {
/// `stableIntervals({links, b, kMax})` / `linkfish intervals`.
pub struct IntervalsRequest {
    /// Number of links.
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// Upper end of the search.
    pub k_max: f64,
} + fluid
}

impl IntervalsRequest {
    /// Runs the search (its cost checked first, as one column of boundary curves).
    pub fn run(&self) -> Result<Vec<[f64; 2]>> {
        let fluid = self.fluid()?;
        let links = links_from(self.links)?;
        check_interval_search(links, self.k_max)?;
        crate::boundary::KLine::with_fluid(links, self.b, fluid)?
            .stable_intervals(self.k_max, crate::boundary::SCAN_POINTS)
    }
}

/// What an interval search in `(0, k_max]` must pass before it runs: its cost (as one column of
/// boundary curves) and the range of `k_max`.
fn check_interval_search(links: usize, k_max: f64) -> Result<()> {
    crate::map::check_boundary_cost(links, 1)?;
    crate::params::check_positive("k_max", k_max, limits::K_MAX_SEARCH)?;
    Ok(())
}

/// An axis as `[lo, hi, count]`.
pub type AxisSpec = [f64; 3];

/// The axis `spec` of the input `name`: ends in `[min, max]`, at most
/// [`limits::GRID_AXIS_MAX`] values.
fn axis(name: &str, spec: AxisSpec, min: f64, max: f64) -> Result<Axis> {
    axis_up_to(name, spec, min, max, limits::GRID_AXIS_MAX)
}

/// [`axis`] with at most `max_count` values.
fn axis_up_to(name: &str, spec: AxisSpec, min: f64, max: f64, max_count: usize) -> Result<Axis> {
    let count = count_from(&format!("{name} count"), spec[2], 1, max_count)?;
    Axis::new(name, spec[0], spec[1], count, min, max)
}

request! {
/// `stabilityMap({links, b: [lo, hi, count], k: [lo, hi, count]})` / `linkfish map`.
pub struct MapRequest {
    /// Number of links.
    pub links: f64,
    /// The `b` axis.
    pub b: AxisSpec,
    /// The `k` axis.
    pub k: AxisSpec,
} + fluid
}

impl MapRequest {
    /// The validated number of links and axes: 2 to [`limits::MAX_LINKS`] links (the grids
    /// of long chains are bounded by their cost, [`crate::map::check_map_cost`]).
    pub fn parts(&self) -> Result<(usize, Axis, Axis)> {
        let links = joint_needed(links_from(self.links)?, "a (b, k) map needs")?;
        let b = axis("b", self.b, limits::B_MIN, limits::B_MAX)?;
        let k = axis("k", self.k, 0.0, limits::K_MAX)?;
        crate::map::check_map_cost(links, &b, &k)?;
        crate::map::check_fluid_cost("b count", links, self.fluid()?, b.values())?;
        Ok((links, b, k))
    }
}

request! {
/// `eigenSweep({links, b, k: [lo, hi, count], kMax})`: spectra along a line of uniform `k` (the
/// paper's Fig. 2) and, with `kMax`, the stable intervals of that line in `(0, kMax]` (what
/// `stableIntervals` finds), from the same model: one added-mass expansion for both.
pub struct SweepRequest {
    /// Number of links (at least 2).
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// The `k` axis.
    pub k: AxisSpec,
    /// Upper end of an interval search on the same line (none without it).
    #[serde(default)]
    pub k_max: Option<f64>,
} + fluid
}

/// What [`SweepRequest::run`] finds.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The `k` axis.
    pub k: Axis,
    /// The spectrum at every `k` of the axis.
    pub spectra: Vec<crate::stability::Spectrum>,
    /// The stable intervals in `(0, kMax]`, or why the search failed (the spectra stand
    /// without it); `None` without `kMax`.
    pub intervals: Option<Result<Vec<[f64; 2]>>>,
}

impl SweepRequest {
    /// The spectra at every `k` of the axis, and the interval search when `kMax` is given.
    pub fn run(&self) -> Result<Sweep> {
        let links = links_with_joint(self.links, "a sweep in k needs")?;
        let k = axis("k", self.k, 0.0, limits::K_MAX)?;
        let fluid = self.fluid()?;
        let line = crate::boundary::KLine::with_fluid(links, self.b, fluid)?;
        let spectra = (0..k.count)
            .map(|i| line.spectrum(k.value(i)))
            .collect::<Result<Vec<_>>>()?;
        let intervals = self.k_max.map(|k_max| {
            check_interval_search(links, k_max)?;
            line.stable_intervals(k_max, crate::boundary::SCAN_POINTS)
        });
        Ok(Sweep {
            k,
            spectra,
            intervals,
        })
    }
}

request! {
/// `stabilityBoundaries({links, b: [lo, hi, count], kMax})`.
pub struct BoundariesRequest {
    /// Number of links.
    pub links: f64,
    /// The `b` axis.
    pub b: AxisSpec,
    /// Upper end of each interval search.
    pub k_max: f64,
} + fluid
}

impl BoundariesRequest {
    /// The validated number of links and `b` axis.
    pub fn parts(&self) -> Result<(usize, Axis, f64)> {
        let links = links_with_joint(self.links, "boundaries in (b, k) need")?;
        let b = axis("b", self.b, limits::B_MIN, limits::B_MAX)?;
        crate::params::check_positive("k_max", self.k_max, limits::K_MAX_SEARCH)?;
        crate::map::check_boundary_cost(links, b.count)?;
        crate::map::check_fluid_cost("b count", links, self.fluid()?, b.values())?;
        Ok((links, b, self.k_max))
    }
}

request! {
/// `edgeInB({links, k, bStable, bUnstable, steps})`: where a stable region ends in `b` at a
/// fixed `k` ([`crate::map::edge_in_b`]).
pub struct EdgeRequest {
    /// Number of links.
    pub links: f64,
    /// The uniform stiffness.
    pub k: f64,
    /// A `b` where `(b, k)` is stable.
    pub b_stable: f64,
    /// A `b` where `(b, k)` is unstable.
    pub b_unstable: f64,
    /// Bisection steps ([`crate::map::EDGE_BISECTIONS`] if absent).
    #[serde(default)]
    pub steps: Option<f64>,
} + fluid
}

impl EdgeRequest {
    /// Locates the end.
    pub fn run(&self) -> Result<f64> {
        let links = links_with_joint(self.links, "an edge in b needs")?;
        let steps = match self.steps {
            Some(s) => count_from("steps", s, 1, crate::map::EDGE_BISECTIONS_MAX)?,
            None => crate::map::EDGE_BISECTIONS,
        };
        let fluid = self.fluid()?;
        crate::map::edge_in_b(links, self.k, self.b_stable, self.b_unstable, steps, fluid)
    }
}

request! {
/// `new Simulation({links, b, k, theta0, tEnd, samples, rtol, speed})` / `linkfish simulate`.
pub struct SimulationRequest {
    /// Number of links.
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// Stiffness (absent for one link).
    #[serde(default)]
    pub k: Option<JointValues>,
    /// Initial joint angles, one for every joint or one per joint (default: all zero).
    #[serde(default)]
    pub theta0: Option<JointValues>,
    /// Final time.
    pub t_end: f64,
    /// Number of samples (default [`DEFAULT_SAMPLES`]).
    #[serde(default)]
    pub samples: Option<f64>,
    /// Relative tolerance (default [`DEFAULT_RTOL`]).
    #[serde(default)]
    pub rtol: Option<f64>,
    /// Initial speed (default [`crate::paper::SPEED`], 1).
    #[serde(default)]
    pub speed: Option<f64>,
    /// Time integrator, `"dop853"` (the default) or `"gauss"` (see [`Method`]).
    #[serde(default)]
    pub method: Option<String>,
} + fluid
}

impl SimulationRequest {
    /// The validated configuration.
    pub fn config(&self) -> Result<SimulationConfig> {
        let model = body(self.links, self.b, &self.k, self.fluid()?)?;
        let theta0 = self
            .theta0
            .clone()
            .unwrap_or_else(|| vec![0.0; model.joints()].into());
        let samples = match self.samples {
            Some(s) => count_from("samples", s, 2, limits::SAMPLES_MAX)?,
            None => DEFAULT_SAMPLES,
        };
        let method = match &self.method {
            Some(m) => Method::parse(m)?,
            None => Method::default(),
        };
        SimulationConfig::new(
            model,
            theta0,
            self.speed.unwrap_or(crate::paper::SPEED),
            self.t_end,
            samples,
            self.rtol.unwrap_or(DEFAULT_RTOL),
        )?
        .with_method(method)
    }
}

request! {
/// `addedMass({links, b, theta, gap, hydro})` / `linkfish added-mass`: the 3N x 3N fluid added
/// mass at joint angles `theta`.
pub struct AddedMassRequest {
    /// Number of links.
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// Joint angles, one for every joint or one per joint (default: the straight chain).
    #[serde(default)]
    pub theta: Option<JointValues>,
} + fluid
}

impl AddedMassRequest {
    /// The validated model (no stiffness) and joint angles.
    pub fn parts(&self) -> Result<(Model, Vec<f64>)> {
        let fluid = self.fluid()?;
        let links = links_from(self.links)?;
        let model = Model::uniform(links, self.b, 0.0)?.with_fluid(fluid)?;
        let theta = self
            .theta
            .clone()
            .unwrap_or_else(|| vec![0.0; links - 1].into())
            .for_links("theta", links, -limits::THETA_MAX, limits::THETA_MAX)?;
        Ok((model, theta))
    }

    /// The 3N x 3N fluid added mass, body by body `(Omega, v_x, v_y)` in each body's frame at
    /// its centre, paper units.
    pub fn run(&self) -> Result<(Model, Vec<f64>, nalgebra::DMatrix<f64>)> {
        let (model, theta) = self.parts()?;
        let dynamics = crate::dynamics::Dynamics::with_default_reference(&model)?;
        let m = dynamics.fluid_added_mass(&theta)?;
        Ok((model, theta, m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_must_be_integral() {
        assert!(
            links_from(2.5)
                .unwrap_err()
                .to_string()
                .contains("integer in [1, 128]")
        );
        assert!(links_from(f64::NAN).is_err());
        assert!(links_from(129.0).is_err());
        assert_eq!(links_from(128.0).unwrap(), 128);
        assert!(links_from_page(65.0).is_err());
        assert_eq!(links_from_page(64.0).unwrap(), 64);
        assert_eq!(links_from(3.0).unwrap(), 3);
    }

    #[test]
    fn map_request_validation() {
        let map = |b_count, k_count| MapRequest {
            links: 2.0,
            b: [0.1, 1.0, b_count],
            k: [0.0, 1.0, k_count],
            hydro: None,
            gap: None,
        };
        assert!(map(10.0, 10.0).parts().is_ok());
        let bad = map(10.5, 10.0).parts().unwrap_err().to_string();
        assert!(bad.contains("b count"), "{bad}");
        let huge = map(4096.0, 4096.0).parts().unwrap_err().to_string();
        assert!(huge.contains("cells"), "{huge}");
    }
}

request! {
/// `continuumLimit({b, nMax})` / `linkfish limit`: the ladder of chains up to `nMax` links
/// ([`crate::limit::DEFAULT_N_MAX`] if absent), its extrapolation and the continuum model.
pub struct LimitRequest {
    /// Aspect ratio.
    pub b: f64,
    /// Largest N of the ladder.
    #[serde(default)]
    pub n_max: Option<f64>,
}
}

impl LimitRequest {
    /// The validated `(b, n_max)`.
    pub fn parts(&self) -> Result<(f64, usize)> {
        let b = crate::params::check_range("b", self.b, limits::B_MIN, limits::B_MAX)?;
        let n_max = match self.n_max {
            Some(n) => count_from("n_max", n, crate::limit::MIN_N_MAX, limits::MAX_LINKS)?,
            None => crate::limit::DEFAULT_N_MAX.min(limits::MAX_LINKS),
        };
        Ok((b, n_max))
    }

    /// Runs the ladder, the extrapolation and the continuum model.
    pub fn run(&self) -> Result<crate::limit::Limit> {
        let (b, n_max) = self.parts()?;
        crate::limit::continuum_limit(b, n_max)
    }
}

/// Most `b` columns of one `continuumBoundaries` request (each costs one beam interval search,
/// ~0.2 s in wasm).
pub const CONTINUUM_COLUMNS_MAX: usize = 512;

request! {
/// `continuumBoundaries({b: [lo, hi, count]})`: the limit beam's stable `kappa`-intervals at
/// every `b` of the axis (the continuum curve of the page's "long chains" view).
pub struct ContinuumBoundariesRequest {
    /// The `b` axis.
    pub b: AxisSpec,
}
}

impl ContinuumBoundariesRequest {
    /// Runs the beam's interval search at every `b`: its stable `kappa`-intervals per column.
    pub fn run(&self) -> Result<Vec<crate::map::BoundaryColumn>> {
        let b = axis_up_to(
            "b",
            self.b,
            limits::B_MIN,
            limits::B_MAX,
            CONTINUUM_COLUMNS_MAX,
        )?;
        b.values()
            .into_iter()
            .map(|b| {
                Ok(crate::map::BoundaryColumn {
                    b,
                    intervals: crate::continuum::limit_intervals(b)?,
                })
            })
            .collect()
    }
}

request! {
/// `kRef({links})`, `viewColumns({links})`: one chain of `links` links (2 or more).
pub struct ChainRequest {
    /// Number of links (2 or more).
    pub links: f64,
}
}

impl ChainRequest {
    /// The validated number of links.
    pub fn links(&self) -> Result<usize> {
        count_from("links", self.links, 2, limits::MAX_LINKS)
    }
}

request! {
/// `kappaRegion({links, b: [lo, hi, count]})`: the stable region of `links` links in the
/// `(b, kappa)` plane ([`crate::limit::kappa_region`]), the long-chains view's curve of one `N`.
pub struct KappaRegionRequest {
    /// Number of links.
    pub links: f64,
    /// The `b` axis.
    pub b: AxisSpec,
}
}

impl KappaRegionRequest {
    /// The stable `kappa`-intervals at every `b` of the axis.
    pub fn run(&self) -> Result<Vec<crate::map::BoundaryColumn>> {
        let links = links_with_joint(self.links, "the stable region in (b, kappa) needs")?;
        let b = axis("b", self.b, limits::B_MIN, limits::B_MAX)?;
        crate::map::check_boundary_cost(links, b.count)?;
        crate::limit::kappa_region(links, &b)
    }
}
