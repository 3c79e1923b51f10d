//! Requests as they arrive from the command line, JavaScript or a URL, and their conversion to
//! validated core types. The CLI and the wasm API both go through here, so they accept exactly
//! the same inputs and report exactly the same messages.
//!
//! Numbers arrive as `f64` (JavaScript has no integers); counts are checked to be integral.

use crate::error::{Error, Result};
use crate::map::Axis;
use crate::params::{Model, Stiffness, check_count, fmt_value, limits};
use crate::simulate::{DEFAULT_RTOL, DEFAULT_SAMPLES, Method, SimulationConfig};
use serde::Deserialize;

/// A stiffness as given: one number (uniform) or one per joint.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum KValue {
    /// The same stiffness at every joint.
    Uniform(f64),
    /// One stiffness per joint.
    PerJoint(Vec<f64>),
}

impl From<KValue> for Stiffness {
    fn from(k: KValue) -> Self {
        match k {
            KValue::Uniform(k) => Stiffness::Uniform(k),
            KValue::PerJoint(ks) => Stiffness::PerJoint(ks),
        }
    }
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

/// Converts a number of links of one body (eigenvalues, intervals, simulations).
pub fn links_from(value: f64) -> Result<usize> {
    count_from("links", value, 1, limits::MAX_LINKS)
}

/// Converts a number of links of a map, a k-sweep, boundary curves or the page's state
/// (at most [`limits::MAX_LINKS_PAGE`]).
pub fn links_from_page(value: f64) -> Result<usize> {
    count_from("links", value, 1, limits::MAX_LINKS_PAGE)
}

/// `eigen({links, b, k})` / `linkfish eig`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct EigenRequest {
    /// Number of links.
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// Stiffness (absent for one link).
    #[serde(default)]
    pub k: Option<KValue>,
}

impl EigenRequest {
    /// The accepted field names, as JavaScript spells them.
    pub const FIELDS: &'static [&'static str] = &["links", "b", "k"];

    /// The validated model.
    pub fn model(&self) -> Result<Model> {
        Model::new(
            links_from(self.links)?,
            self.b,
            self.k.clone().map(Into::into),
        )
    }
}

/// `stableIntervals({links, b, kMax})` / `linkfish intervals`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct IntervalsRequest {
    /// Number of links.
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// Upper end of the search.
    pub k_max: f64,
}

impl IntervalsRequest {
    /// The accepted field names, as JavaScript spells them.
    pub const FIELDS: &'static [&'static str] = &["links", "b", "kMax"];

    /// Runs the search (its cost checked first, as one column of boundary curves).
    pub fn run(&self) -> Result<Vec<[f64; 2]>> {
        let links = links_from(self.links)?;
        crate::map::check_boundary_cost(links, 1)?;
        crate::boundary::stable_intervals(links, self.b, self.k_max)
    }
}

/// An axis as `[lo, hi, count]`.
pub type AxisSpec = [f64; 3];

fn axis(name: &str, spec: AxisSpec, min: f64, max: f64) -> Result<Axis> {
    let count = count_from(&format!("{name} count"), spec[2], 1, limits::GRID_AXIS_MAX)?;
    Axis::new(name, spec[0], spec[1], count, min, max)
}

/// `stabilityMap({links, b: [lo, hi, count], k: [lo, hi, count]})` / `linkfish map`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct MapRequest {
    /// Number of links.
    pub links: f64,
    /// The `b` axis.
    pub b: AxisSpec,
    /// The `k` axis.
    pub k: AxisSpec,
}

impl MapRequest {
    /// The accepted field names, as JavaScript spells them.
    pub const FIELDS: &'static [&'static str] = &["links", "b", "k"];

    /// The validated number of links and axes.
    pub fn parts(&self) -> Result<(usize, Axis, Axis)> {
        let links = links_from_page(self.links)?;
        if links < 2 {
            return Err(Error::input(
                "links",
                links,
                "a (b, k) map needs at least 2 links",
            ));
        }
        let b = axis("b", self.b, limits::B_MIN, limits::B_MAX)?;
        let k = axis("k", self.k, 0.0, limits::K_MAX)?;
        crate::map::check_map_cost(links, &b, &k)?;
        Ok((links, b, k))
    }
}

/// `eigenSweep({links, b, k: [lo, hi, count]})`: spectra along a line of uniform `k` (the
/// paper's Fig. 2).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct SweepRequest {
    /// Number of links (at least 2).
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// The `k` axis.
    pub k: AxisSpec,
}

impl SweepRequest {
    /// The accepted field names, as JavaScript spells them.
    pub const FIELDS: &'static [&'static str] = &["links", "b", "k"];

    /// The spectra at every `k` of the axis.
    pub fn run(&self) -> Result<(Axis, Vec<crate::stability::Spectrum>)> {
        let links = links_from_page(self.links)?;
        if links < 2 {
            return Err(Error::input(
                "links",
                links,
                "a sweep in k needs at least 2 links",
            ));
        }
        let k = axis("k", self.k, 0.0, limits::K_MAX)?;
        let line = crate::boundary::KLine::new(links, self.b)?;
        let spectra = (0..k.count)
            .map(|i| line.spectrum(k.value(i)))
            .collect::<Result<Vec<_>>>()?;
        Ok((k, spectra))
    }
}

/// `stabilityBoundaries({links, b: [lo, hi, count], kMax})`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct BoundariesRequest {
    /// Number of links.
    pub links: f64,
    /// The `b` axis.
    pub b: AxisSpec,
    /// Upper end of each interval search.
    pub k_max: f64,
}

impl BoundariesRequest {
    /// The accepted field names, as JavaScript spells them.
    pub const FIELDS: &'static [&'static str] = &["links", "b", "kMax"];

    /// The validated number of links and `b` axis.
    pub fn parts(&self) -> Result<(usize, Axis, f64)> {
        let links = links_from_page(self.links)?;
        if links < 2 {
            return Err(Error::input(
                "links",
                links,
                "boundaries in (b, k) need at least 2 links",
            ));
        }
        let b = axis("b", self.b, limits::B_MIN, limits::B_MAX)?;
        crate::params::check_positive("k_max", self.k_max, limits::K_MAX_SEARCH)?;
        crate::map::check_boundary_cost(links, b.count)?;
        Ok((links, b, self.k_max))
    }
}

/// `new Simulation({links, b, k, theta0, tEnd, samples, rtol, speed})` / `linkfish simulate`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct SimulationRequest {
    /// Number of links.
    pub links: f64,
    /// Aspect ratio.
    pub b: f64,
    /// Stiffness (absent for one link).
    #[serde(default)]
    pub k: Option<KValue>,
    /// Initial joint angles (default: all zero).
    #[serde(default)]
    pub theta0: Option<Vec<f64>>,
    /// Final time.
    pub t_end: f64,
    /// Number of samples (default [`DEFAULT_SAMPLES`]).
    #[serde(default)]
    pub samples: Option<f64>,
    /// Relative tolerance (default [`DEFAULT_RTOL`]).
    #[serde(default)]
    pub rtol: Option<f64>,
    /// Initial speed (default 1).
    #[serde(default)]
    pub speed: Option<f64>,
    /// Time integrator, `"dop853"` (the default) or `"gauss"` (see [`Method`]).
    #[serde(default)]
    pub method: Option<String>,
}

impl SimulationRequest {
    /// The accepted field names, as JavaScript spells them.
    pub const FIELDS: &'static [&'static str] = &[
        "links", "b", "k", "theta0", "tEnd", "samples", "rtol", "speed", "method",
    ];

    /// The validated configuration.
    pub fn config(&self) -> Result<SimulationConfig> {
        let model = Model::new(
            links_from(self.links)?,
            self.b,
            self.k.clone().map(Into::into),
        )?;
        let theta0 = self
            .theta0
            .clone()
            .unwrap_or_else(|| vec![0.0; model.joints()]);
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
            self.speed.unwrap_or(1.0),
            self.t_end,
            samples,
            self.rtol.unwrap_or(DEFAULT_RTOL),
        )?
        .with_method(method)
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
        let ok = MapRequest {
            links: 2.0,
            b: [0.1, 1.0, 10.0],
            k: [0.0, 1.0, 10.0],
        };
        assert!(ok.parts().is_ok());
        let bad = MapRequest {
            links: 2.0,
            b: [0.1, 1.0, 10.5],
            k: [0.0, 1.0, 10.0],
        };
        assert!(bad.parts().unwrap_err().to_string().contains("b count"));
        let huge = MapRequest {
            links: 2.0,
            b: [0.1, 1.0, 4096.0],
            k: [0.0, 1.0, 4096.0],
        };
        assert!(huge.parts().unwrap_err().to_string().contains("cells"));
    }
}
