//! The explorer page's state as it travels in a URL query string, parsed and validated here so
//! that the page, the CLI and the wasm API share one table of accepted ranges
//! ([`crate::params::limits`]) and so that nothing from a URL reaches the page unchecked.
//!
//! Query keys (all optional; absent keys keep their defaults):
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `n` | number of links | 2 |
//! | `b` | aspect ratio | 0.2 |
//! | `k` | stiffness: one value, or N - 1 comma-separated values | 0.4 |
//! | `theta0` | initial joint angles (radians): one value for every joint, or N - 1 comma-separated values | 0.001 each |
//! | `speed` | initial speed | 1 |
//! | `t` | simulation length | 50 |
//! | `bmin`, `bmax` | map's b range | 0.01, 1.5 |
//! | `kmin`, `kmax` | map's k range | 0 and [`default_k_range`]`(n)`: 2 for N <= 2, 3 for N = 3, `4 k_ref(N)` beyond |
//! | `embed` | compact layout for embedding (`embed`, `embed=1`) | off |
//! | `views` | comma-separated subset of `map,eigen,animation,energy,snapshots,limit` | all but `limit` |
//! | `hydro` | added mass: `decoupled` or `coupled` | decoupled |
//! | `gap` | gap between neighbouring tips | 0 |
//!
//! Parsing never fails as a whole: each bad value yields a [`FieldError`] naming the key, the
//! value and the accepted range, and that key keeps its default, so the page can show every
//! error next to its control and go on with the last good state.

use crate::error::{Error, quoted};
use crate::paper;
use crate::params::{
    Hydro, JointValues, Model, check_gap, check_positive, check_range, fmt_value, limits,
};
use crate::request::{self, links_from_page};

/// Per-joint values as a state writes them: the one value when uniform, else each value, joined
/// by `sep`.
fn joint_text(values: &[f64], sep: &str) -> String {
    match JointValues::of(values) {
        JointValues::Uniform(x) => format!("{x}"),
        JointValues::PerJoint(xs) => xs.iter().map(f64::to_string).collect::<Vec<_>>().join(sep),
    }
}

/// Longest query string accepted; longer ones are rejected whole.
pub const MAX_QUERY_LENGTH: usize = 4096;

/// The query keys, in the order of the table above.
pub const KEYS: [&str; 14] = [
    "n", "b", "k", "theta0", "speed", "t", "bmin", "bmax", "kmin", "kmax", "embed", "views",
    "hydro", "gap",
];

/// The views the page can show.
pub const VIEWS: [&str; 6] = ["map", "eigen", "animation", "energy", "snapshots", "limit"];

/// The views shown when the URL names none: all but `limit` (the long-chains view computes
/// chains up to 32 links and the continuum model, seconds of work, so it is asked for by name
/// or by its checkbox).
pub const DEFAULT_VIEWS: [&str; 5] = ["map", "eigen", "animation", "energy", "snapshots"];

/// The map's default `k` range for `links` links: [`paper::MAP_K_RANGE`] (`[0, 2]`) up to two
/// links and `[0, 3]` ([`paper::MAP_K_MAX_THREE`]) for three (the paper's Figs. 3 and 5), and
/// `[0, 4 k_ref(N)]` beyond, rounded up to two
/// significant digits, with `k_ref(N) = 1 / (4 sin^2(pi / 2N))` ([`crate::limit::k_ref`], the
/// stable window's upper end as `b -> 0`). In `kappa = k / k_ref(N)` the window then sits where
/// it sits for two links (`[0, 2] = [0, 4 k_ref(2)]`), so the map follows it as N grows
/// (N = 16: `[0, 110]`; N = 64: `[0, 1700]`, the window near `k ~ 260..400` at `b = 0.2`).
pub fn default_k_range(links: usize) -> [f64; 2] {
    match links {
        0..=2 => paper::MAP_K_RANGE,
        3 => [paper::MAP_K_RANGE[0], paper::MAP_K_MAX_THREE],
        n => {
            let k = 4.0 * crate::limit::k_ref(n);
            let unit = 10f64.powf(k.log10().floor() - 1.0);
            [
                paper::MAP_K_RANGE[0],
                ((k / unit).ceil() * unit).min(limits::K_MAX),
            ]
        }
    }
}

/// The explorer's state: the `state` that `parseState` and `parseEmbed` return, declared for
/// TypeScript from this type (`PageState` in `linkfish.d.ts`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify_next::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct PageState {
    /// Number of links.
    pub links: usize,
    /// Aspect ratio.
    pub b: f64,
    /// Joint stiffnesses (N - 1 values).
    pub k: Vec<f64>,
    /// Initial joint angles (N - 1 values).
    pub theta0: Vec<f64>,
    /// Initial speed.
    pub speed: f64,
    /// Simulation length.
    pub t_end: f64,
    /// The map's b range.
    pub b_range: [f64; 2],
    /// The map's k range.
    pub k_range: [f64; 2],
    /// Compact layout for embedding.
    pub embed: bool,
    /// The views shown, in [`VIEWS`] order.
    pub views: Vec<String>,
    /// The added-mass model.
    #[serde(default)]
    pub hydro: Hydro,
    /// Gap between neighbouring tips.
    #[serde(default)]
    pub gap: f64,
}

/// Samples per unit of simulated time in the runs the page draws.
pub const RUN_SAMPLES_PER_TIME: f64 = 40.0;
/// Most link poses (samples x links) of one run the page draws, for its memory.
pub const RUN_POSES_MAX: usize = 1_000_000;

/// Values of uniform `k` in the eigenvalue view's sweep (the page's and `linkfish snapshot
/// --view eigen`'s).
pub const SWEEP_POINTS: usize = 240;

/// The gap the page sets when the coupled model is chosen with touching tips (it needs one).
pub const COUPLED_GAP: f64 = 0.1;
/// The smallest `b` of the map's range the page sets when the coupled model is chosen (the
/// coupled columns get slow below it).
pub const COUPLED_VIEW_B_MIN: f64 = 0.1;

/// URL keys to change (`Some` value) or to reset to their defaults (`None`).
pub type Changes = Vec<(&'static str, Option<String>)>;

/// The default stiffness at every joint: the stable run of the paper's Fig. 4.
pub const DEFAULT_K: f64 = paper::FIG4.ks[1];
/// The default initial angle at every joint: the paper's Fig. 4.
pub const DEFAULT_THETA0: f64 = paper::FIG4.theta0[0];

impl Default for PageState {
    /// The stable run of the paper's Fig. 4 over the map of its Fig. 3 ([`crate::paper`]).
    fn default() -> Self {
        PageState {
            links: paper::FIG4.links,
            b: paper::B,
            k: vec![DEFAULT_K],
            theta0: vec![DEFAULT_THETA0],
            speed: paper::SPEED,
            t_end: paper::FIG4.t_end,
            b_range: paper::MAP_B_RANGE,
            k_range: paper::MAP_K_RANGE,
            embed: false,
            views: DEFAULT_VIEWS.iter().map(|s| s.to_string()).collect(),
            hydro: Hydro::Decoupled,
            gap: 0.0,
        }
    }
}

/// One rejected query value.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FieldError {
    /// The query key.
    pub field: String,
    /// Why it was rejected (names the value and the accepted range).
    pub message: String,
}

fn field_error(field: &str, e: Error) -> FieldError {
    FieldError {
        field: field.to_string(),
        message: e.to_string(),
    }
}

/// Per-joint values from the query (`k`, `theta0`), by the core's rule for `links` links.
fn per_joint(field: &str, text: &str, links: usize, lo: f64, hi: f64) -> Result<Vec<f64>, Error> {
    request::joint_values(field, text).and_then(|v| v.for_links(field, links, lo, hi))
}

impl PageState {
    /// Parses a query string (with or without a leading `?` or `#`), starting from the
    /// defaults. Returns the state with every valid value applied, and the errors.
    pub fn parse(query: &str) -> (PageState, Vec<FieldError>) {
        let mut state = PageState::default();
        let mut errors = Vec::new();
        if query.len() > MAX_QUERY_LENGTH {
            errors.push(field_error(
                "query",
                Error::input(
                    "query",
                    format!("{} characters", query.len()),
                    format!("at most {MAX_QUERY_LENGTH} characters"),
                ),
            ));
            return (state, errors);
        }
        let query = query.trim_start_matches(['?', '#']);
        let mut k_text: Option<String> = None;
        let mut theta_text: Option<String> = None;
        let mut ranges = (state.b_range, state.k_range);
        let mut kmax_given = false;
        // `%XX` escapes and `+` decoded (invalid escapes kept literally); the values are only
        // ever parsed as numbers or compared with fixed words, never displayed as markup.
        for (key, value) in form_urlencoded::parse(query.as_bytes()) {
            let (key, value) = (key.into_owned(), value.into_owned());
            let number = |name: &str| request::number(name, &value);
            let result: Result<(), Error> = (|| {
                match key.as_str() {
                    "n" => state.links = links_from_page(number("n")?)?,
                    "b" => state.b = check_range("b", number("b")?, limits::B_MIN, limits::B_MAX)?,
                    "k" => k_text = Some(value.clone()),
                    "theta0" => theta_text = Some(value.clone()),
                    "speed" => {
                        state.speed = check_positive("speed", number("speed")?, limits::SPEED_MAX)?
                    }
                    "t" => state.t_end = check_positive("t", number("t")?, limits::T_END_MAX)?,
                    "bmin" | "bmax" => {
                        let v = check_range(&key, number(&key)?, limits::B_MIN, limits::B_MAX)?;
                        ranges.0[usize::from(key == "bmax")] = v;
                    }
                    "kmin" | "kmax" => {
                        kmax_given |= key == "kmax";
                        let v = check_range(&key, number(&key)?, 0.0, limits::K_MAX)?;
                        ranges.1[usize::from(key == "kmax")] = v;
                    }
                    "hydro" => state.hydro = Hydro::parse(&value)?,
                    "gap" => state.gap = check_gap(number("gap")?)?,
                    "embed" => {
                        state.embed = match value.as_str() {
                            "" | "1" | "true" => true,
                            "0" | "false" => false,
                            _ => {
                                let rule = "must be empty, 1, true, 0 or false";
                                return Err(Error::input("embed", quoted(&value), rule));
                            }
                        }
                    }
                    "views" => {
                        let named: Vec<&str> = value.split(',').filter(|v| !v.is_empty()).collect();
                        if let Some(v) = named.iter().find(|v| !VIEWS.contains(v)) {
                            let rule = format!("must be among {}", VIEWS.join(", "));
                            return Err(Error::input("views", quoted(v), rule));
                        }
                        if named.is_empty() {
                            return Err(Error::input("views", "''", "must name at least one view"));
                        }
                        state.views = VIEWS
                            .iter()
                            .filter(|v| named.contains(v))
                            .map(|v| v.to_string())
                            .collect();
                    }
                    _ => {
                        let rule = format!("is not one of {}", KEYS.join(", "));
                        return Err(Error::input("query key", quoted(&key), rule));
                    }
                }
                Ok(())
            })();
            if let Err(e) = result {
                let known = KEYS.contains(&key.as_str());
                errors.push(field_error(if known { &key } else { "query" }, e));
            }
        }
        let joints = state.links - 1;
        state.k = vec![DEFAULT_K; joints];
        state.theta0 = vec![DEFAULT_THETA0; joints];
        let joint_inputs = [
            ("k", k_text, &mut state.k, [0.0, limits::K_MAX]),
            (
                "theta0",
                theta_text,
                &mut state.theta0,
                [-limits::THETA_MAX, limits::THETA_MAX],
            ),
        ];
        for (field, text, values, [lo, hi]) in joint_inputs {
            match text.map(|t| per_joint(field, &t, state.links, lo, hi)) {
                Some(Ok(v)) => *values = v,
                Some(Err(e)) => errors.push(field_error(field, e)),
                None => {}
            }
        }
        if !kmax_given {
            // The default upper end follows the window as N grows.
            ranges.1[1] = default_k_range(state.links)[1];
        }
        let default_k = [state.k_range[0], default_k_range(state.links)[1]];
        for (name, range, default) in [
            ("b range", &mut ranges.0, state.b_range),
            ("k range", &mut ranges.1, default_k),
        ] {
            if range[0] >= range[1] {
                errors.push(FieldError {
                    field: if name == "b range" {
                        "bmin".into()
                    } else {
                        "kmin".into()
                    },
                    message: Error::input(
                        name,
                        format!("{}:{}", fmt_value(range[0]), fmt_value(range[1])),
                        "needs min < max",
                    )
                    .to_string(),
                });
                *range = default;
            }
        }
        state.b_range = ranges.0;
        state.k_range = ranges.1;
        if state.hydro == Hydro::Coupled {
            // The coupled model's own ranges (b and gap), for the point and the map's b range.
            let bad = [state.b, state.b_range[0], state.b_range[1]]
                .into_iter()
                .find_map(|b| state.model_at(b).err());
            if let Some(e) = bad {
                errors.push(field_error("hydro", e));
                state.hydro = Hydro::Decoupled;
            }
        }
        (state, errors)
    }

    /// The state of one of the paper's presets: its body, run and map `k` range, every other
    /// key at its default.
    pub fn of_preset(p: &paper::Preset) -> PageState {
        PageState {
            links: p.links,
            k: vec![p.k; p.links - 1],
            theta0: p.theta0.to_vec(),
            t_end: p.t_end,
            k_range: [paper::MAP_K_RANGE[0], p.k_max],
            ..PageState::default()
        }
    }

    /// The state's body in its fluid, validated by the core (what the state's run and verdict
    /// are of).
    pub fn model(&self) -> Result<Model, Error> {
        self.model_at(self.b)
    }

    /// [`PageState::model`] at another aspect ratio `b` (the ends of the map's range).
    pub fn model_at(&self, b: f64) -> Result<Model, Error> {
        let k = (self.links > 1).then(|| self.k.clone().into());
        Model::new(self.links, b, k)?.with_hydro(self.hydro, self.gap)
    }

    /// The one value of `k` that the views of uniform `k` (the map, the sweep) mark for this
    /// state: `k`, or the mean of per-joint values ([`JointValues::mean`]); `None` for one link.
    pub fn k_mark(&self) -> Option<f64> {
        JointValues::of(&self.k).mean()
    }

    /// The samples of the state's run as the page draws it: about [`RUN_SAMPLES_PER_TIME`] per
    /// unit of time, the snapshots among them ([`crate::simulate::snapshot_samples`]), within
    /// [`limits::SAMPLES_MAX`] and [`RUN_POSES_MAX`] poses.
    pub fn run_samples(&self) -> usize {
        let max = limits::SAMPLES_MAX.min(RUN_POSES_MAX / self.links.max(1));
        crate::simulate::snapshot_samples(self.t_end, RUN_SAMPLES_PER_TIME, max)
    }

    /// The upper end of the stable-interval searches of the state's views: the map's `k`
    /// range, within [`limits::K_MAX_SEARCH`].
    pub fn k_search(&self) -> f64 {
        self.k_range[1].min(limits::K_MAX_SEARCH)
    }

    /// The `k` values of the eigenvalue view's sweep: the centres of [`SWEEP_POINTS`] equal
    /// cells over the map's `k` range ([`crate::map::Axis::k_cells`]).
    pub fn sweep_axis(&self) -> Result<crate::map::Axis, Error> {
        crate::map::Axis::k_cells(self.k_range, SWEEP_POINTS)
    }

    /// The fluid fields of the state's requests: none for the paper's model (decoupled, touching
    /// tips), and none for one link (a rigid ellipse alone has no neighbour: no coupling, no gap).
    fn fluid_fields(&self) -> (Option<String>, Option<f64>) {
        if self.links < 2 {
            return (None, None);
        }
        let hydro = (self.hydro != Hydro::Decoupled).then(|| self.hydro.as_str().to_string());
        (hydro, (self.gap != 0.0).then_some(self.gap))
    }

    /// Per-joint values of the state (`k`, `theta0`) as its requests give them: one value if
    /// uniform, else the list; none for one link.
    fn joint_field(&self, values: &[f64]) -> Option<JointValues> {
        (self.links > 1).then(|| JointValues::of(values))
    }

    /// The verdict's request (the wasm `eigen`): the state's body in its fluid.
    pub fn eigen_request(&self) -> request::EigenRequest {
        let (hydro, gap) = self.fluid_fields();
        request::EigenRequest {
            links: self.links as f64,
            b: self.b,
            k: self.joint_field(&self.k),
            hydro,
            gap,
        }
    }

    /// The run's request (the wasm `Simulation` and `simulate`): the state's body, initial
    /// shape, speed and length, with the samples the page draws ([`PageState::run_samples`]).
    pub fn simulation_request(&self) -> request::SimulationRequest {
        let (hydro, gap) = self.fluid_fields();
        request::SimulationRequest {
            links: self.links as f64,
            b: self.b,
            k: self.joint_field(&self.k),
            theta0: self.joint_field(&self.theta0),
            t_end: self.t_end,
            samples: Some(self.run_samples() as f64),
            rtol: None,
            speed: Some(self.speed),
            method: None,
            hydro,
            gap,
        }
    }

    /// The eigenvalue view's request (the wasm `eigenSweep`, `linkfish snapshot --view eigen`):
    /// the state's chain and fluid along [`PageState::sweep_axis`], with the interval search up
    /// to [`PageState::k_search`].
    pub fn sweep_request(&self) -> Result<request::SweepRequest, Error> {
        let k = self.sweep_axis()?;
        let (hydro, gap) = self.fluid_fields();
        Ok(request::SweepRequest {
            links: self.links as f64,
            b: self.b,
            k: [k.lo, k.hi, k.count as f64],
            k_max: Some(self.k_search()),
            hydro,
            gap,
        })
    }

    /// A snapshot time typed as `text` in a run of this state: `None` for the empty text (the
    /// core's snapshot, [`crate::simulate::Trajectory::snapshot_indices`]), else a time in
    /// `[0, t_end]`; `j` counts the snapshots from 0 (the message names `snapshot j + 1`).
    pub fn snapshot_time(&self, j: usize, text: &str) -> Result<Option<f64>, Error> {
        if text.trim().is_empty() {
            return Ok(None);
        }
        let t = request::number("snapshot", text)
            .ok()
            .filter(|t| (0.0..=self.t_end).contains(t));
        t.map(Some).ok_or_else(|| {
            Error::input(
                format!("snapshot {}", j + 1),
                quoted(text),
                format!(
                    "must be a time from 0 to {} (empty for the default)",
                    fmt_value(self.t_end)
                ),
            )
        })
    }

    /// What follows a new number of links, typed as `text`: `n` itself, and for 2 or more links
    /// (up to [`limits::MAX_LINKS_PAGE`]) the stiffness (uniform: the current `k`, or the mean
    /// of per-joint values, or `last_k` coming from one link) and uniform `theta0` carried over.
    /// While the map shows the default `k` range of the current `N` ([`default_k_range`]) the
    /// range follows the stable window to the new `N` and a uniform `k` keeps its
    /// `kappa = k / k_ref(N)` (to four digits: `k = 0.4` at `N = 2` is `0.8` at `N = 3`). Any
    /// other text resets `k` and `theta0` (the core then names what is wrong with it).
    pub fn links_changes(&self, text: &str, last_k: f64) -> Changes {
        let mut out: Changes = vec![("n", Some(text.to_string())), ("k", None), ("theta0", None)];
        let n = match request::number("n", text) {
            Ok(n) if n.fract() == 0.0 && (2.0..=limits::MAX_LINKS_PAGE as f64).contains(&n) => {
                n as usize
            }
            _ => return out,
        };
        let given = JointValues::of(&self.k);
        let mut k = given.mean().unwrap_or(last_k);
        if self.links >= 2 && self.k_range == default_k_range(self.links) {
            out.push(("kmax", Some(format!("{}", default_k_range(n)[1]))));
            if let JointValues::Uniform(_) = given {
                let scaled = k * crate::limit::k_ref(n) / crate::limit::k_ref(self.links);
                k = format!("{scaled:.3e}").parse().unwrap_or(scaled);
            }
        }
        out[1].1 = Some(format!("{k}"));
        if let JointValues::Uniform(theta0) = JointValues::of(&self.theta0) {
            out[2].1 = Some(vec![format!("{theta0}"); n - 1].join(","));
        }
        out
    }

    /// What a click at `(b, k)` on the map picks: `b` and, for chains with joints, a uniform
    /// `k >= 0`, each rounded to the resolution of the map's cells (`b_step`, `k_step`:
    /// [`round_to_step`]). One link has no joint: `b` alone.
    pub fn map_pick(&self, b: f64, k: f64, b_step: f64, k_step: f64) -> Changes {
        let mut out: Changes = vec![("b", Some(format!("{}", round_to_step(b, b_step))))];
        if self.links >= 2 {
            out.push(("k", Some(format!("{}", round_to_step(k.max(0.0), k_step)))));
        }
        out
    }

    /// What a click at `(b, kappa)` on the long-chains view picks: `b` and the uniform
    /// `k = kappa k_ref(N)` of the current `N` ([`crate::limit::k_ref`]), rounded to
    /// [`LIMIT_PICK_STEPS`] as [`PageState::map_pick`] rounds.
    pub fn limit_pick(&self, b: f64, kappa: f64) -> Changes {
        let k = if self.links >= 2 {
            kappa * crate::limit::k_ref(self.links)
        } else {
            f64::NAN
        };
        let [b_step, k_step] = LIMIT_PICK_STEPS;
        self.map_pick(b, k, b_step, k_step)
    }

    /// What follows choosing the fluid model `hydro`: for the coupled model, a gap of
    /// [`COUPLED_GAP`] if the tips touch (it needs [`limits::GAP_MIN_COUPLED`]), and `b` and the
    /// map's `b` range moved into its range, from [`COUPLED_VIEW_B_MIN`] up.
    pub fn hydro_changes(&self, hydro: Hydro) -> Changes {
        use crate::hydro::{B_MAX_COUPLED, B_MIN_COUPLED};
        let mut out: Changes = vec![("hydro", Some(hydro.as_str().to_string()))];
        if hydro == Hydro::Coupled {
            let mut set = |key, value: f64| out.push((key, Some(format!("{value}"))));
            if self.gap < limits::GAP_MIN_COUPLED {
                set("gap", COUPLED_GAP);
            }
            let lo = B_MIN_COUPLED.max(COUPLED_VIEW_B_MIN);
            if self.b_range[0] < lo {
                set("bmin", lo);
            }
            if self.b_range[1] > B_MAX_COUPLED {
                set("bmax", B_MAX_COUPLED);
            }
            if self.b < B_MIN_COUPLED {
                set("b", lo);
            } else if self.b > B_MAX_COUPLED {
                set("b", B_MAX_COUPLED);
            }
        }
        out
    }

    /// The text of each URL key for this state, in the order of its URL, as [`PageState::parse`] reads
    /// it back and the page's controls show it: `k` and `theta0` one value when uniform, else
    /// the list (neither for one link); `views` comma-separated; `embed` only when on.
    pub fn values(&self) -> Vec<(&'static str, String)> {
        let joints = |v: &[f64]| joint_text(v, ",");
        let mut out = vec![("n", self.links.to_string()), ("b", format!("{}", self.b))];
        if self.links > 1 {
            out.extend([("k", joints(&self.k)), ("theta0", joints(&self.theta0))]);
        }
        let [bmin, bmax] = self.b_range.map(|x| format!("{x}"));
        let [kmin, kmax] = self.k_range.map(|x| format!("{x}"));
        out.extend([
            ("speed", format!("{}", self.speed)),
            ("t", format!("{}", self.t_end)),
            ("bmin", bmin),
            ("bmax", bmax),
            ("kmin", kmin),
            ("kmax", kmax),
        ]);
        out.extend([
            ("views", self.views.join(",")),
            ("hydro", self.hydro.as_str().to_string()),
            ("gap", format!("{}", self.gap)),
        ]);
        if self.embed {
            out.push(("embed", String::new()));
        }
        out
    }

    /// The state in one line, as the page's verdict line and status lines, its PNG titles and
    /// `linkfish snapshot`'s pictures name it: `N = 2, b = 0.2, k = 0.4`, with the per-joint
    /// list `k = [0.25, 0.75]`, or `no joint` for one link (the values as [`PageState::values`]
    /// writes them).
    pub fn summary(&self) -> String {
        let k = match JointValues::of(&self.k) {
            JointValues::PerJoint(ks) if ks.is_empty() => "no joint".to_string(),
            JointValues::Uniform(k) => format!("k = {k}"),
            JointValues::PerJoint(ks) => format!("k = [{}]", joint_text(&ks, ", ")),
        };
        format!("N = {}, b = {}, {k}", self.links, self.b)
    }

    /// The query string that [`PageState::parse`] turns back into this state (without `?`):
    /// [`PageState::values`] but the keys at their defaults (the views, the fluid).
    pub fn to_query(&self) -> String {
        let written = |key: &str| match key {
            "views" => self.views.iter().map(String::as_str).ne(DEFAULT_VIEWS),
            "hydro" => self.hydro != Hydro::Decoupled,
            "gap" => self.gap != 0.0,
            _ => true,
        };
        let pairs = self.values().into_iter().filter(|(key, _)| written(key));
        let texts: Vec<String> = pairs
            .map(|(key, v)| {
                if v.is_empty() {
                    key.to_string()
                } else {
                    format!("{key}={v}")
                }
            })
            .collect();
        texts.join("&")
    }
}

/// The resolution (`b`, `k`) of a point picked on the long-chains view, whose axes are not
/// cells ([`PageState::limit_pick`]).
pub const LIMIT_PICK_STEPS: [f64; 2] = [1e-4, 1e-5];

/// `x` rounded for a control of resolution `step`: to `ceil(-log10 step) + 1` decimals (one
/// digit finer than the step, at most 12), so that a value picked on a plot or a slider reads
/// short and still lands in the cell or step it was picked in; `x` itself for a step that is
/// not positive (or a value that is not finite).
pub fn round_to_step(x: f64, step: f64) -> f64 {
    if !(step > 0.0 && x.is_finite()) {
        return x;
    }
    let decimals = ((-step.log10()).ceil() + 1.0).clamp(0.0, 12.0) as usize;
    format!("{x:.decimals$}").parse().unwrap_or(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The change of `key` in `c`: `None` if absent, `Some(None)` for a reset to the default.
    fn change<'a>(c: &'a Changes, key: &str) -> Option<Option<&'a str>> {
        c.iter().find(|(k, _)| *k == key).map(|(_, v)| v.as_deref())
    }

    #[test]
    fn picked_points_are_rounded_one_digit_finer_than_their_step() {
        assert_eq!(round_to_step(0.123456789, 1e-4), 0.12346);
        assert_eq!(round_to_step(0.123456789, 0.003), 0.1235);
        assert_eq!(round_to_step(2.5, 0.0), 2.5);
        assert_eq!(round_to_step(1234.5678, 20.0), 1235.0);
        // The long-chains view: kappa in units of k_ref(N), k rounded to 1e-5 (6 decimals).
        let s = PageState {
            links: 5,
            ..PageState::default()
        };
        let kappa = 0.2;
        let c = s.limit_pick(0.2345678, kappa);
        assert_eq!(change(&c, "b").flatten(), Some("0.23457"));
        let k: f64 = change(&c, "k").flatten().unwrap().parse().unwrap();
        let exact = kappa * crate::limit::k_ref(s.links);
        assert!((k - exact).abs() <= 5e-7 && k != exact, "{k} vs {exact}");
        // The map: cell steps, k never below 0; one link picks b alone.
        let c = s.map_pick(0.5, -0.01, 0.01, 0.01);
        assert_eq!(
            (change(&c, "b").flatten(), change(&c, "k").flatten()),
            (Some("0.5"), Some("0"))
        );
        let one = PageState {
            links: 1,
            ..PageState::default()
        };
        assert_eq!(
            one.limit_pick(1.2, 0.5),
            vec![("b", Some("1.2".to_string()))]
        );
    }

    #[test]
    fn a_new_n_carries_k_over_in_kappa_and_the_window_range() {
        let s = PageState::default();
        let c = s.links_changes("3", 0.4);
        assert_eq!(change(&c, "n"), Some(Some("3")));
        assert_eq!(change(&c, "k"), Some(Some("0.8")));
        assert_eq!(change(&c, "kmax"), Some(Some("3")));
        assert_eq!(change(&c, "theta0"), Some(Some("0.001,0.001")));
        let c = s.links_changes("64", 0.4);
        assert_eq!(change(&c, "k"), Some(Some("332.1")));
        // Text that is no number of links resets k and theta0 for the core to report.
        let c = s.links_changes("x", 0.4);
        assert_eq!(change(&c, "k"), Some(None));
        assert_eq!(change(&c, "kmax"), None);
        // A range of the user's own is kept, and k with it.
        let own = PageState {
            k_range: [0.0, 5.0],
            ..PageState::default()
        };
        let c = own.links_changes("3", 0.4);
        assert_eq!(change(&c, "kmax"), None);
        assert_eq!(change(&c, "k"), Some(Some("0.4")));
        // Per-joint values carry over as their mean, unscaled; per-joint angles reset.
        let per_joint = PageState {
            links: 3,
            k: vec![0.25, 0.75],
            theta0: vec![0.01, -0.02],
            k_range: default_k_range(3),
            ..PageState::default()
        };
        assert_eq!(per_joint.k_mark(), Some(0.5));
        let c = per_joint.links_changes("4", 9.0);
        assert_eq!(change(&c, "k"), Some(Some("0.5")));
        assert_eq!(change(&c, "theta0"), Some(None));
        // One link has no k: the last one comes back.
        let one = PageState {
            links: 1,
            k: vec![],
            theta0: vec![],
            ..PageState::default()
        };
        assert_eq!(one.k_mark(), None);
        assert_eq!(change(&one.links_changes("2", 0.7), "k"), Some(Some("0.7")));
    }

    #[test]
    fn the_eigen_sweep_is_the_cell_centres_of_the_k_range() {
        let s = PageState {
            k_range: [0.0, 2.4],
            ..PageState::default()
        };
        let k = s.sweep_axis().unwrap();
        assert_eq!(k.count, SWEEP_POINTS);
        let h = 2.4 / SWEEP_POINTS as f64;
        assert!((k.lo - 0.5 * h).abs() < 1e-15 && (k.hi - (2.4 - 0.5 * h)).abs() < 1e-14);
        assert_eq!(s.k_search(), 2.4);
        let far = PageState {
            k_range: [0.0, 2.0 * limits::K_MAX_SEARCH],
            ..PageState::default()
        };
        assert_eq!(far.k_search(), limits::K_MAX_SEARCH);
    }

    #[test]
    fn the_requests_of_a_state_are_of_its_model() {
        let (s, e) =
            PageState::parse("n=3&b=0.3&k=0.5,0.9&theta0=0.01&hydro=coupled&gap=0.1&bmin=0.1");
        assert!(e.is_empty(), "{e:?}");
        // The verdict's request builds the state's own model.
        assert_eq!(s.eigen_request().model(), s.model());
        let run = s.simulation_request().config().unwrap();
        assert_eq!(run.model, s.model().unwrap());
        assert_eq!(run.theta0, vec![0.01, 0.01]);
        assert_eq!(
            (run.speed, run.t_end, run.samples),
            (s.speed, s.t_end, s.run_samples())
        );
        let sweep = s.sweep_request().unwrap();
        assert_eq!(sweep.fluid().unwrap(), s.model().unwrap().fluid());
        assert_eq!(sweep.k_max, Some(s.k_search()));
        // The paper's model sends no fluid fields, one link no k (as JavaScript sent them).
        let one = PageState::parse("n=1").0.eigen_request();
        assert_eq!((one.k, one.hydro, one.gap), (None, None, None));
        let k = PageState::parse("n=4&k=0.5").0.eigen_request().k;
        assert_eq!(k, Some(JointValues::Uniform(0.5)));
    }

    #[test]
    fn snapshot_times_are_times_of_the_run_or_empty() {
        let s = PageState::default();
        assert_eq!(s.snapshot_time(0, "  "), Ok(None));
        assert_eq!(s.snapshot_time(1, "12.5"), Ok(Some(12.5)));
        assert_eq!(s.snapshot_time(3, "50"), Ok(Some(50.0)));
        for bad in ["-1", "50.001", "NaN", "inf", "x"] {
            let e = s.snapshot_time(2, bad).unwrap_err().to_string();
            assert!(
                e.starts_with("invalid snapshot 3 = ") && e.contains("from 0 to 50"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn choosing_the_coupled_fluid_moves_the_state_into_its_range() {
        let s = PageState {
            b: 0.01,
            ..PageState::default()
        };
        let c = s.hydro_changes(Hydro::Coupled);
        assert_eq!(change(&c, "hydro").flatten(), Some("coupled"));
        assert_eq!(change(&c, "gap").flatten(), Some("0.1"));
        assert_eq!(change(&c, "bmin").flatten(), Some("0.1"));
        assert_eq!(change(&c, "b").flatten(), Some("0.1"));
        // The result is a state the coupled model accepts.
        let mut pairs: Vec<(String, String)> = s
            .to_query()
            .split('&')
            .map(|p| {
                let (k, v) = p.split_once('=').unwrap_or((p, ""));
                (k.to_string(), v.to_string())
            })
            .collect();
        for (k, v) in &c {
            pairs.retain(|(key, _)| key != k);
            pairs.extend(v.clone().map(|v| (k.to_string(), v)));
        }
        let q: Vec<String> = pairs.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let (next, errors) = PageState::parse(&q.join("&"));
        assert!(errors.is_empty(), "{errors:?}");
        assert_eq!(next.hydro, Hydro::Coupled);
        assert_eq!(s.hydro_changes(Hydro::Decoupled).len(), 1);
    }

    #[test]
    fn presets_are_states_of_the_paper() {
        let presets = paper::presets();
        let fig6 = presets.iter().find(|p| p.id == "fig6-k0.8").unwrap();
        let query = PageState::of_preset(fig6).to_query();
        assert_eq!(
            query,
            "n=3&b=0.2&k=0.8&theta0=0.01,-0.02&speed=1&t=100&bmin=0.01&bmax=1.5&kmin=0&kmax=3"
        );
        for p in &presets {
            let (state, errors) = PageState::parse(&PageState::of_preset(p).to_query());
            assert!(errors.is_empty(), "{}: {errors:?}", p.id);
            assert_eq!(state, PageState::of_preset(p), "{}", p.id);
        }
    }

    #[test]
    fn round_trip() {
        let (s, e) = PageState::parse(
            "?n=3&b=0.25&k=0.8,1.1&theta0=0.01,-0.02&t=100&views=map,energy&embed",
        );
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(s.links, 3);
        assert_eq!(s.k, vec![0.8, 1.1]);
        assert!(s.embed);
        assert_eq!(s.views, vec!["map", "energy"]);
        let (again, e) = PageState::parse(&s.to_query());
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(again, s);
        // Every key's text reads back; uniform joint values as one value, the fluid always.
        let (s, e) =
            PageState::parse("n=4&k=0.5,0.5,0.5&theta0=0.01&hydro=coupled&gap=0.1&bmin=0.05");
        assert!(e.is_empty(), "{e:?}");
        let values = s.values();
        let text = |key| {
            values
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v.as_str())
        };
        assert_eq!((text("k"), text("theta0")), (Some("0.5"), Some("0.01")));
        assert_eq!(
            (text("hydro"), text("gap"), text("embed")),
            (Some("coupled"), Some("0.1"), None)
        );
        let q: Vec<String> = values.iter().map(|(k, v)| format!("{k}={v}")).collect();
        assert_eq!(PageState::parse(&q.join("&")), (s.clone(), vec![]));
        assert!(
            s.to_query().contains("&k=0.5&theta0=0.01&"),
            "{}",
            s.to_query()
        );
        let (one, _) = PageState::parse("n=1");
        assert!(
            one.values()
                .iter()
                .all(|(k, _)| *k != "k" && *k != "theta0")
        );
    }

    #[test]
    fn the_summary_names_uniform_and_per_joint_k_and_one_link() {
        let summary = |q| PageState::parse(q).0.summary();
        assert_eq!(summary("n=4&k=0.5,0.5,0.5"), "N = 4, b = 0.2, k = 0.5");
        assert_eq!(
            summary("n=3&b=0.3&k=0.25,0.75"),
            "N = 3, b = 0.3, k = [0.25, 0.75]"
        );
        assert_eq!(summary("n=1&b=2"), "N = 1, b = 2, no joint");
    }

    #[test]
    fn bad_values_are_reported_and_keep_defaults() {
        let (s, e) = PageState::parse(
            "n=2&b=%3Cscript%3Ealert(1)%3C/script%3E&k=1e999&t=NaN&views=map,evil&zzz=1",
        );
        assert_eq!(s.b, 0.2);
        assert_eq!(s.k, vec![0.4]);
        assert_eq!(s.t_end, 50.0);
        let fields: Vec<&str> = e.iter().map(|f| f.field.as_str()).collect();
        assert_eq!(fields, vec!["b", "t", "views", "query", "k"], "{e:?}");
        assert!(
            e[0].message.contains("<script>"),
            "the message quotes the value as text"
        );
        let (_, e) = PageState::parse(&"n=2&".repeat(2000));
        assert_eq!(e[0].field, "query");
    }

    #[test]
    fn escapes_are_decoded_and_malformed_ones_kept_as_text() {
        let (s, e) = PageState::parse("n=3&b=0%2E3&k=0.4%2C0.5&speed=+2");
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(
            (s.links, s.b, s.k.clone(), s.speed),
            (3, 0.3, vec![0.4, 0.5], 2.0)
        );
        let (s, e) = PageState::parse("n=2&b=0.3%zz&t=%");
        assert_eq!((s.b, s.t_end), (0.2, 50.0));
        let messages: Vec<&str> = e.iter().map(|f| f.message.as_str()).collect();
        assert_eq!(messages.len(), 2, "{e:?}");
        assert!(messages[0].contains("'0.3%zz'"), "{}", messages[0]);
        assert!(messages[1].contains("'%'"), "{}", messages[1]);
    }

    #[test]
    fn hydro_and_gap_round_trip_and_are_checked() {
        let (s, e) = PageState::parse("n=3&b=0.2&hydro=coupled&gap=0.1&bmin=0.1");
        assert!(e.is_empty(), "{e:?}");
        assert_eq!((s.hydro, s.gap), (Hydro::Coupled, 0.1));
        let (again, e) = PageState::parse(&s.to_query());
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(again, s);
        // The coupled model needs a gap and b >= 0.05 over the map: reported, not applied.
        let (s, e) = PageState::parse("hydro=coupled");
        assert_eq!(s.hydro, Hydro::Decoupled);
        assert_eq!(e[0].field, "hydro");
        assert!(e[0].message.contains("gap"), "{e:?}");
        let (s, e) = PageState::parse("hydro=coupled&gap=0.2");
        assert_eq!(s.hydro, Hydro::Decoupled);
        assert!(e[0].message.contains("invalid b = 0.01"), "{e:?}");
        let (_, e) = PageState::parse("hydro=exact&gap=-1");
        let fields: Vec<&str> = e.iter().map(|f| f.field.as_str()).collect();
        assert_eq!(fields, vec!["hydro", "gap"], "{e:?}");
    }

    #[test]
    fn the_limit_view_is_named_not_default() {
        let (s, e) = PageState::parse("");
        assert!(e.is_empty());
        assert_eq!(s.views, DEFAULT_VIEWS);
        assert!(!s.to_query().contains("views"));
        let (s, e) = PageState::parse("n=16&views=limit&embed");
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(s.views, vec!["limit"]);
        assert!(s.to_query().contains("views=limit"));
        let (s, _) = PageState::parse(&format!("views={}", VIEWS.join(",")));
        assert_eq!(s.views, VIEWS);
        assert_eq!(PageState::parse(&s.to_query()).0, s);
    }

    #[test]
    fn the_default_k_range_follows_the_window() {
        assert_eq!(default_k_range(2), [0.0, 2.0]);
        assert_eq!(default_k_range(3), [0.0, 3.0]);
        assert_eq!(default_k_range(16), [0.0, 110.0]);
        assert_eq!(default_k_range(64), [0.0, 1700.0]);
        for n in 4..=limits::MAX_LINKS_PAGE {
            let [_, hi] = default_k_range(n);
            let k = 4.0 * crate::limit::k_ref(n);
            assert!(hi >= k && hi <= 1.1 * k, "N={n}: {hi} vs {k}");
        }
        let (s, e) = PageState::parse("n=64&b=0.2&k=330");
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(s.k_range, [0.0, 1700.0]);
        // A range in the URL wins, and survives the round trip.
        let (s, e) = PageState::parse("n=64&kmin=200&kmax=500");
        assert!(e.is_empty(), "{e:?}");
        assert_eq!(s.k_range, [200.0, 500.0]);
        assert_eq!(PageState::parse(&s.to_query()).0, s);
        assert_eq!(PageState::parse("n=2").0.k_range, [0.0, 2.0]);
    }

    #[test]
    fn uniform_k_expands_to_every_joint() {
        let (s, e) = PageState::parse("n=4&k=0.5");
        assert!(e.is_empty());
        assert_eq!(s.k, vec![0.5; 3]);
        assert_eq!(s.theta0.len(), 3);
    }
}
