//! Parameters of the articulated body and their accepted ranges.
//!
//! # Units
//! Everything in the core is non-dimensional, in the units of Jing & Kanso (2009), Eqn. (13):
//! lengths are scaled by the semi-major axis `a`, masses by `rho pi a^2` (the displaced fluid
//! mass of a unit disc of radius `a`, per unit depth) and times by `a / U`. Hence `a = 1`,
//! `U = 1`, the aspect ratio is `b = b_dim / a` and the torsional stiffness is
//! `k = k_dim / (rho pi a^2 U^2)`; see [`Model::from_dimensional`].
//!
//! # Masses (paper Eqns. (2), (5), (6))
//! Each ellipse has body mass `m^B = rho pi a b`, moment of inertia `J^B = m^B (a^2 + b^2) / 4`,
//! and, in the hydrodynamically decoupled approximation, added masses `m1^f = rho pi b^2`
//! (motion along the major axis), `m2^f = rho pi a^2` (across it) and
//! `J^f = rho pi (a^2 - b^2)^2 / 8`. In paper units this gives
//!
//! ```text
//! m1 = b + b^2,   m2 = b + 1,   J = b (1 + b^2) / 4 + (1 - b^2)^2 / 8.
//! ```

use crate::error::{Error, Result};

/// The table of accepted ranges, enforced by every constructor in the core and therefore,
/// identically, by the CLI, the wasm API and the page.
///
/// | input | accepted |
/// |---|---|
/// | `links` (N) | integer, 1 ..= [`MAX_LINKS`](limits::MAX_LINKS) (eigenvalues, intervals, simulations; maps from 2, on grids within the cost guard `map::check_map_cost`) |
/// | `links` (N) of k-sweeps, boundary curves and the page's URL state | integer, 1 ..= [`MAX_LINKS_PAGE`](limits::MAX_LINKS_PAGE) (sweeps from 2) |
/// | `b` | finite, [`B_MIN`](limits::B_MIN) ..= [`B_MAX`](limits::B_MAX) |
/// | `k` (each joint) | finite, 0 ..= [`K_MAX`](limits::K_MAX); N - 1 values or one uniform value |
/// | `k_max` (interval search) | finite, > 0 and <= [`K_MAX_SEARCH`](limits::K_MAX_SEARCH) |
/// | `theta0` (each joint) | finite, \|theta\| <= [`THETA_MAX`](limits::THETA_MAX) (pi) |
/// | `speed` | finite, > 0 and <= [`SPEED_MAX`](limits::SPEED_MAX) |
/// | `t_end` | finite, > 0 and <= [`T_END_MAX`](limits::T_END_MAX) |
/// | `samples` | integer, 2 ..= [`SAMPLES_MAX`](limits::SAMPLES_MAX) |
/// | `rtol` | finite, [`RTOL_MIN`](limits::RTOL_MIN) ..= [`RTOL_MAX`](limits::RTOL_MAX) |
/// | grid count per axis | integer, 1 ..= [`GRID_AXIS_MAX`](limits::GRID_AXIS_MAX) |
/// | grid cells in all | <= [`GRID_CELLS_MAX`](limits::GRID_CELLS_MAX) |
pub mod limits {
    /// Largest number of links of one body: eigenvalues, stable intervals and simulations (the
    /// CLI and the JavaScript API), and of maps, whose grids the cost guard
    /// (`map::check_map_cost`) bounds by their worst case. Simulations cost `O(N)` per step
    /// (the articulated-body algorithm); an eigen-solve at N = 128 takes ~18 ms, an interval
    /// search tens of seconds, and a map at N = 128 at most one column of 1,524 cells or 11
    /// columns of 128 per call (RELIABILITY.md).
    pub const MAX_LINKS: usize = 128;
    /// Largest number of links of the k-sweeps and boundary curves and of the explorer page's
    /// state (its URL and its controls), whose views compute maps, sweeps and boundaries.
    pub const MAX_LINKS_PAGE: usize = 64;
    /// Smallest aspect ratio b/a. Below it the along-axis mass `b + b^2` is so small that the
    /// locked mass matrix loses about as many digits as the stability test can afford.
    pub const B_MIN: f64 = 1e-3;
    /// Largest aspect ratio b/a (b > 1 is a bluff body moving along its minor axis).
    pub const B_MAX: f64 = 100.0;
    /// Largest joint stiffness, in units of `rho pi a^2 U^2`.
    pub const K_MAX: f64 = 1e6;
    /// Largest upper end of a stable-interval search.
    pub const K_MAX_SEARCH: f64 = 1e4;
    /// Largest initial joint angle magnitude (radians).
    pub const THETA_MAX: f64 = std::f64::consts::PI;
    /// Largest initial swimming speed, in units of `U`.
    pub const SPEED_MAX: f64 = 100.0;
    /// Longest simulation, in units of `a / U`.
    pub const T_END_MAX: f64 = 1e5;
    /// Most output samples of one simulation.
    pub const SAMPLES_MAX: usize = 200_000;
    /// Tightest relative tolerance of the integrator (below it round-off dominates).
    pub const RTOL_MIN: f64 = 1e-14;
    /// Loosest relative tolerance of the integrator.
    pub const RTOL_MAX: f64 = 1e-3;
    /// Most grid points along one axis of a stability map.
    pub const GRID_AXIS_MAX: usize = 4096;
    /// Most cells of one stability map (a 2048 x 2048 grid).
    pub const GRID_CELLS_MAX: usize = 4_194_304;
    /// Largest gap between neighbouring tips, in units of `a`.
    pub const GAP_MAX: f64 = 10.0;
    /// Smallest gap the coupled added mass accepts at any `b` (below it the fluid between two
    /// tips is too thin for the boundary mesh; `gap = 0` with `hydro = coupled` is defined as
    /// the limit gap -> 0, see `docs/hydrodynamics.md`). Thick links need more:
    /// [`crate::hydro::min_gap`] (0.005 up to b = 0.8, 0.00645 at b = 1, 0.0194 at b = 2).
    pub const GAP_MIN_COUPLED: f64 = 0.005;
}

/// The smallest gap between neighbouring tips that `hydro = coupled` accepts at aspect ratio
/// `b`, [`crate::hydro::min_gap`]`(b)` (0.005 for `b <= 0.8`, 0.00645 at b = 1, 0.0194 at
/// b = 2), after checking that `b` is in the coupled model's range: the one rule behind
/// [`Model::with_hydro`] and the wasm `minGap(b)`, so that every front end refuses the same gaps.
pub fn coupled_min_gap(b: f64) -> Result<f64> {
    use crate::hydro::{B_MAX_COUPLED, B_MIN_COUPLED};
    if !(B_MIN_COUPLED..=B_MAX_COUPLED).contains(&b) {
        return Err(Error::input(
            "b",
            fmt_value(b),
            format!("hydro = coupled needs b in [{B_MIN_COUPLED}, {B_MAX_COUPLED}]"),
        ));
    }
    Ok(crate::hydro::min_gap(b))
}

/// Checks that `value` is finite and in `[lo, hi]`; the error names the input.
pub fn check_range(name: &str, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(Error::input(
            name,
            fmt_value(value),
            format!("must be a finite number in [{lo}, {hi}]"),
        ))
    }
}

/// Checks that `value` is finite and in `(0, hi]`.
pub fn check_positive(name: &str, value: f64, hi: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 && value <= hi {
        Ok(value)
    } else {
        Err(Error::input(
            name,
            fmt_value(value),
            format!("must be a finite number in (0, {hi}]"),
        ))
    }
}

/// Checks that an integer count is in `[lo, hi]`.
pub fn check_count(name: &str, value: usize, lo: usize, hi: usize) -> Result<usize> {
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(Error::input(
            name,
            value,
            format!("must be an integer in [{lo}, {hi}]"),
        ))
    }
}

/// Formats a value for an error message (NaN and infinities spelled out).
pub fn fmt_value(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v}")
    }
}

/// "1 value", "2 values", ...
pub fn values(n: usize) -> String {
    if n == 1 {
        "1 value".into()
    } else {
        format!("{n} values")
    }
}

/// Total mass plus added mass of one link, in paper units (Eqn. (6)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass for motion along the link's major axis, `m^B + m1^f = b + b^2`.
    pub m1: f64,
    /// Mass for motion across the link's major axis, `m^B + m2^f = b + 1`.
    pub m2: f64,
    /// Moment of inertia about the link's centre, `J^B + J^f = b(1+b^2)/4 + (1-b^2)^2/8`.
    pub j: f64,
}

impl Inertia {
    /// The body's own mass and inertia without any added mass: `m^B = b`, `J^B = b (1 + b^2) / 4`
    /// (the coupled model adds the fluid's separately, [`crate::hydro`]).
    pub fn of_body(b: f64) -> Self {
        Inertia {
            m1: b,
            m2: b,
            j: b * (1.0 + b * b) / 4.0,
        }
    }

    /// The inertia of an ellipse of aspect ratio `b` (semi-axes 1 and `b`) in paper units.
    pub fn of_ellipse(b: f64) -> Self {
        let b2 = b * b;
        Inertia {
            m1: b + b2,
            m2: b + 1.0,
            j: b * (1.0 + b2) / 4.0 + (1.0 - b2) * (1.0 - b2) / 8.0,
        }
    }
}

/// How the fluid's added mass couples the links.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify_next::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum Hydro {
    /// Each ellipse carries the added mass of an ellipse alone (the paper's assumption,
    /// Eqns. (3)-(5)).
    #[default]
    Decoupled,
    /// The exact added mass of the N ellipses together in potential flow
    /// ([`crate::hydro`]).
    Coupled,
}

impl Hydro {
    /// Every added-mass model, the paper's first (the page's choice of them).
    pub const ALL: [Hydro; 2] = [Hydro::Decoupled, Hydro::Coupled];

    /// What the model is, in a few words, for a choice between them.
    pub fn summary(self) -> &'static str {
        match self {
            Hydro::Decoupled => "the paper's",
            Hydro::Coupled => "exact potential flow",
        }
    }

    /// The option's spelling on the command line, in JavaScript and in URLs.
    pub fn as_str(self) -> &'static str {
        match self {
            Hydro::Decoupled => "decoupled",
            Hydro::Coupled => "coupled",
        }
    }

    /// Parses the spelling ([`Hydro::as_str`]) of one of [`Hydro::ALL`]; anything else is
    /// quoted in the one message every adapter (CLI, wasm, URL) shows, which names them all.
    pub fn parse(text: &str) -> Result<Self> {
        Hydro::ALL
            .into_iter()
            .find(|h| h.as_str() == text)
            .ok_or_else(|| {
                let names: Vec<&str> = Hydro::ALL.iter().map(|h| h.as_str()).collect();
                Error::input(
                    "hydro",
                    crate::error::quoted(text),
                    format!("must be {}", names.join(" or ")),
                )
            })
    }
}

/// The fluid model and the geometry it needs: the added-mass model and the gap between
/// neighbouring tips. `Fluid::default()` is the paper's (decoupled, touching tips).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fluid {
    /// The added-mass model.
    pub hydro: Hydro,
    /// Gap between neighbouring tips in the straight chain.
    pub gap: f64,
}

impl Fluid {
    /// A fluid model from optional user inputs (defaults: decoupled, gap 0); validated when a
    /// model is built with it ([`Model::with_fluid`]).
    pub fn from_options(hydro: Option<&str>, gap: Option<f64>) -> Result<Self> {
        let hydro = match hydro {
            Some(h) => Hydro::parse(h)?,
            None => Hydro::Decoupled,
        };
        let gap = check_gap(gap.unwrap_or(0.0))?;
        Ok(Fluid { hydro, gap })
    }
}

/// Checks a gap between neighbouring tips: finite, in `[0, GAP_MAX]`.
pub fn check_gap(gap: f64) -> Result<f64> {
    check_range("gap", gap, 0.0, limits::GAP_MAX)
}

/// Values given per joint (the stiffness `k`, the joint angles `theta0` or `theta`): one value
/// for every joint, or one per joint. The CLI, JavaScript (a number or an array) and the URL
/// (`0.4` or `0.4,0.5`) all give this form, and [`JointValues::for_links`] holds the one rule
/// they are all checked by.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum JointValues {
    /// The same value at every joint.
    Uniform(f64),
    /// `x_1, ..., x_{N-1}`, joint `i` joining links `i` and `i + 1`.
    PerJoint(Vec<f64>),
}

/// Joint stiffness as given by a user: one value for every joint, or one per joint.
pub type Stiffness = JointValues;

impl From<Vec<f64>> for JointValues {
    fn from(values: Vec<f64>) -> Self {
        JointValues::PerJoint(values)
    }
}

impl From<f64> for JointValues {
    fn from(value: f64) -> Self {
        JointValues::Uniform(value)
    }
}

/// What a per-joint input must hold for `links` links (the one message of the rule).
pub fn joint_rule(links: usize) -> String {
    match links.saturating_sub(1) {
        0 => format!("{links} link has no joint, so no value"),
        1 => format!("{links} links have one joint: one value"),
        joints => format!("{links} links need one value or exactly {}", values(joints)),
    }
}

impl JointValues {
    /// The shortest form of per-joint values: [`JointValues::Uniform`] when there is at least
    /// one value and every value equals the first, else the list. The one "all values equal"
    /// rule of the page's URL, its controls and the CLI's pictures.
    pub fn of(values: &[f64]) -> Self {
        match values {
            [first, rest @ ..] if rest.iter().all(|x| x == first) => JointValues::Uniform(*first),
            _ => JointValues::PerJoint(values.to_vec()),
        }
    }

    /// The one value that a view of uniform `k` (a map, a sweep) marks for these values: the
    /// uniform value, or the mean `(x_1 + ... + x_{N-1}) / (N - 1)` of a list; `None` for no
    /// value (one link).
    pub fn mean(&self) -> Option<f64> {
        match self {
            JointValues::Uniform(x) => Some(*x),
            JointValues::PerJoint(v) if v.is_empty() => None,
            JointValues::PerJoint(v) => Some(v.iter().sum::<f64>() / v.len() as f64),
        }
    }

    /// The `links - 1` values, each checked to be finite and in `[lo, hi]`: a uniform value
    /// stands for every joint, a list must have one value per joint (one link takes none). The
    /// error names the input as `name` (one value) or `name[i]` (joint `i` of a list).
    pub fn for_links(self, name: &str, links: usize, lo: f64, hi: f64) -> Result<Vec<f64>> {
        let joints = links.saturating_sub(1);
        let (given, list) = match self {
            JointValues::Uniform(v) if joints > 0 => {
                check_range(name, v, lo, hi)?;
                return Ok(vec![v; joints]);
            }
            JointValues::Uniform(_) => (1, None),
            JointValues::PerJoint(v) => (v.len(), Some(v)),
        };
        match list {
            Some(v) if given == joints => {
                for (i, &x) in v.iter().enumerate() {
                    if joints == 1 {
                        check_range(name, x, lo, hi)?;
                    } else {
                        check_range(&format!("{name}[{}]", i + 1), x, lo, hi)?;
                    }
                }
                Ok(v)
            }
            _ => Err(Error::input(name, values(given), joint_rule(links))),
        }
    }
}

/// A validated articulated body: N identical ellipses of aspect ratio `b` and the joint
/// stiffnesses, in paper units (`a = 1`, `rho pi a^2 = 1`).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    links: usize,
    b: f64,
    k: Vec<f64>,
    inertia: Inertia,
    gap: f64,
    hydro: Hydro,
}

impl Model {
    /// Builds a model, checking every input against [`limits`].
    ///
    /// For `links = 1` the stiffness must be `None` (there is no joint). For `links >= 2` it
    /// must be given, by the rule of [`JointValues::for_links`]: a uniform value or exactly
    /// `links - 1` values, each in `[0, K_MAX]`.
    pub fn new(links: usize, b: f64, k: Option<Stiffness>) -> Result<Self> {
        check_count("links", links, 1, limits::MAX_LINKS)?;
        check_range("b", b, limits::B_MIN, limits::B_MAX)?;
        let k = match k {
            Some(k) => k.for_links("k", links, 0.0, limits::K_MAX)?,
            None if links == 1 => Vec::new(),
            None => return Err(Error::input("k", "(missing)", joint_rule(links))),
        };
        Ok(Model {
            links,
            b,
            k,
            inertia: Inertia::of_ellipse(b),
            gap: 0.0,
            hydro: Hydro::Decoupled,
        })
    }

    /// The same body with neighbouring tips `gap` apart in the straight chain (hinges midway
    /// between them, centres `2 + gap` apart) and the added mass `hydro`.
    ///
    /// `gap` must be finite and in `[0, GAP_MAX]`. The coupled model needs separate tips,
    /// `gap >= crate::hydro::min_gap(b)` (touching tips pinch the fluid region; the touching chain is
    /// the limit gap -> 0, studied in `docs/hydrodynamics.md`), and
    /// `b` in `[B_MIN_COUPLED, B_MAX_COUPLED]` of [`crate::hydro`].
    pub fn with_hydro(mut self, hydro: Hydro, gap: f64) -> Result<Self> {
        self.gap = check_gap(gap)?;
        self.hydro = hydro;
        if hydro == Hydro::Coupled {
            let min_gap = coupled_min_gap(self.b)?;
            if self.links > 1 && gap.partial_cmp(&min_gap) == Some(std::cmp::Ordering::Less) {
                return Err(Error::input(
                    "gap",
                    fmt_value(gap),
                    format!(
                        "hydro = coupled needs gap in [{}, {}] at b = {}: touching tips pinch the \
                         fluid, and the touching chain is the limit gap -> 0 (docs/hydrodynamics.md)",
                        fmt_value(min_gap),
                        limits::GAP_MAX,
                        fmt_value(self.b)
                    ),
                ));
            }
        }
        Ok(self)
    }

    /// [`Model::with_hydro`] with both parts of `fluid`.
    pub fn with_fluid(self, fluid: Fluid) -> Result<Self> {
        self.with_hydro(fluid.hydro, fluid.gap)
    }

    /// The fluid model and gap.
    pub fn fluid(&self) -> Fluid {
        Fluid {
            hydro: self.hydro,
            gap: self.gap,
        }
    }

    /// Gap between neighbouring tips in the straight chain.
    pub fn gap(&self) -> f64 {
        self.gap
    }

    /// The added-mass model.
    pub fn hydro(&self) -> Hydro {
        self.hydro
    }

    /// Builds a model with the same stiffness `k` at every joint (ignored for one link).
    pub fn uniform(links: usize, b: f64, k: f64) -> Result<Self> {
        Model::new(links, b, (links > 1).then_some(Stiffness::Uniform(k)))
    }

    /// Converts dimensional inputs to paper units and builds the model.
    ///
    /// `a`, `b` are the semi-axes (m), `rho` the fluid density (kg/m^3), `k` the torsional
    /// stiffness per unit depth (N m / (rad m) = N/rad), `speed` the swimming speed U (m/s).
    /// Then `b~ = b / a` and `k~ = k / (rho pi a^2 U^2)` (Eqn. (13)); times scale with `a / U`.
    pub fn from_dimensional(
        links: usize,
        a: f64,
        b: f64,
        rho: f64,
        k: f64,
        speed: f64,
    ) -> Result<Self> {
        check_positive("a", a, f64::MAX)?;
        check_positive("b", b, f64::MAX)?;
        check_positive("rho", rho, f64::MAX)?;
        check_positive("speed", speed, f64::MAX)?;
        check_range("k", k, 0.0, f64::MAX)?;
        let k_scale = rho * std::f64::consts::PI * a * a * speed * speed;
        Model::uniform(links, b / a, k / k_scale)
    }

    /// Number of links N.
    pub fn links(&self) -> usize {
        self.links
    }

    /// Number of joints N - 1.
    pub fn joints(&self) -> usize {
        self.links - 1
    }

    /// Aspect ratio b (semi-minor axis in units of the semi-major axis).
    pub fn b(&self) -> f64 {
        self.b
    }

    /// Joint stiffnesses `k_1, ..., k_{N-1}` (empty for one link).
    pub fn stiffness(&self) -> &[f64] {
        &self.k
    }

    /// Masses and moment of inertia of one link.
    pub fn inertia(&self) -> Inertia {
        self.inertia
    }

    /// The link whose body frame serves as reference by default: link `ceil(N/2)` in the
    /// paper's 1-based numbering, i.e. index `(N - 1) / 2` here (link 1 for N = 2, link 2
    /// for N = 3), as in the paper's initial conditions.
    pub fn default_reference(&self) -> usize {
        (self.links - 1) / 2
    }

    /// The same body with other stiffnesses (validated).
    pub fn with_stiffness(&self, k: Option<Stiffness>) -> Result<Self> {
        Model::new(self.links, self.b, k)?.with_hydro(self.hydro, self.gap)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_matches_paper_units() {
        let i = Inertia::of_ellipse(0.2);
        assert!((i.m1 - 0.24).abs() < 1e-15);
        assert!((i.m2 - 1.2).abs() < 1e-15);
        assert!((i.j - (0.2 * 1.04 / 4.0 + 0.96 * 0.96 / 8.0)).abs() < 1e-15);
        // A circle has no rotational added mass and equal translational masses.
        let c = Inertia::of_ellipse(1.0);
        assert_eq!(c.m1, c.m2);
        assert!((c.j - 0.5).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_inputs_with_named_messages() {
        let e = Model::uniform(0, 0.2, 0.4).unwrap_err().to_string();
        assert!(e.contains("links") && e.contains("[1, 128]"), "{e}");
        let e = Model::uniform(2, -1.0, 0.4).unwrap_err().to_string();
        assert!(e.contains("b = -1"), "{e}");
        let e = Model::uniform(2, 0.2, f64::NAN).unwrap_err().to_string();
        assert!(e.contains("NaN"), "{e}");
        let e = Model::new(3, 0.2, Some(Stiffness::PerJoint(vec![1.0])))
            .unwrap_err()
            .to_string();
        assert!(e.contains("exactly 2 values"), "{e}");
        assert!(Model::new(1, 0.2, Some(Stiffness::Uniform(1.0))).is_err());
        assert!(Model::new(2, 0.2, None).is_err());
        assert!(Model::new(1, 0.2, None).is_ok());
    }

    #[test]
    fn joint_values_are_uniform_only_when_all_equal() {
        assert_eq!(JointValues::of(&[0.4, 0.4]), JointValues::Uniform(0.4));
        assert_eq!(JointValues::of(&[0.4]), JointValues::Uniform(0.4));
        assert_eq!(
            JointValues::of(&[0.4, 0.5]),
            JointValues::PerJoint(vec![0.4, 0.5])
        );
        assert_eq!(JointValues::of(&[]), JointValues::PerJoint(vec![]));
        assert_eq!(JointValues::of(&[0.25, 0.5, 0.75]).mean(), Some(0.5));
        assert_eq!(JointValues::Uniform(0.3).mean(), Some(0.3));
        assert_eq!(JointValues::of(&[]).mean(), None);
    }

    #[test]
    fn the_gap_floor_holds_up_to_the_b_quoted_for_it() {
        let b = crate::hydro::b_max_at_gap_floor();
        assert_eq!(crate::hydro::min_gap(b), limits::GAP_MIN_COUPLED);
        assert!(crate::hydro::min_gap(b + 0.01) > limits::GAP_MIN_COUPLED);
    }

    #[test]
    fn dimensional_conversion() {
        // a = 2 m, b = 0.4 m, rho = 1000, U = 0.5: k~ = k / (1000 pi 4 0.25).
        let m = Model::from_dimensional(2, 2.0, 0.4, 1000.0, 1000.0 * std::f64::consts::PI, 0.5)
            .unwrap();
        assert!((m.b() - 0.2).abs() < 1e-15);
        assert!((m.stiffness()[0] - 1.0).abs() < 1e-12);
    }
}
