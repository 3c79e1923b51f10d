//! Nonlinear simulation of the reduced equations with the reference link's inertial pose
//! (paper Figs. 4 and 6).
//!
//! # Integrator
//! Dormand and Prince's explicit Runge-Kutta method of order 8 with embedded 5th- and 3rd-order
//! error estimates and 7th-order dense output (DOP853; E. Hairer, S. P. Norsett, G. Wanner,
//! *Solving Ordinary Differential Equations I*, 2nd ed., Springer 1993, Sec. II.10), with the
//! coefficients, initial step and dense output of the `differential-equations` crate and its
//! steps taken bit for bit by the allocation-free driver of `analysis/dop853.rs`
//! (which skips the dense output's three extra stages on every step but the one where links
//! first overlap), driven step by step here: steps are shortened to land exactly
//! on the sample times `t_i = t_end i / (S - 1)` (that crate's dense output measured ~1e-7
//! relative energy error between step ends where the steps themselves kept 1e-13, so it is used
//! only to locate overlaps), memory stays `O(S)` however long the run, and a failure returns
//! the samples computed so far. The mass matrix depends on the shape, so
//! the system is not separable and an explicit symplectic splitting does not apply; at the
//! default tolerance the energy error of the paper's runs is far below 1e-10 and every run
//! reports its measured drift.
//!
//! The accelerations come from the `O(N)` articulated-body algorithm
//! ([`crate::articulated`]) by default, or from the dense locked mass matrix
//! ([`crate::dynamics`], `O(N^3)`) when [`SimulationConfig::equations`] says so; the energy and
//! `|P|` recorded at each sample come from the same formulation.
//!
//! The integrated state is `(u, theta, x_r, y_r, alpha_r)`: the reduced state of
//! [`crate::dynamics`] plus the reference link's inertial pose, reconstructed by
//! `alpha_r_dot = Omega`, `(x_r, y_r)_dot = Q(alpha_r) (v_x, v_y)`.

use crate::analysis::dop853::{Dop853, StepError};
use crate::articulated::{Articulated, Workspace};
use crate::contact;
use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::kinematics::{OMEGA, VX, VY};
use crate::params::{JointValues, Model, check_count, check_positive, check_range, limits};
use differential_equations::methods::{DormandPrince, Ordinary};
use differential_equations::ode::{ODE, OrdinaryNumericalMethod};
use differential_equations::prelude::{ExplicitRungeKutta, Interpolation};
use differential_equations::status::Status;
use differential_equations::tableau::ButcherTableau;
use std::cell::{Cell, RefCell};

/// Default relative tolerance of the integrator (absolute tolerance is the same number: every
/// state component is of order one in paper units).
pub const DEFAULT_RTOL: f64 = 1e-12;
/// Default number of output samples.
pub const DEFAULT_SAMPLES: usize = 1001;
/// Cap on attempted integrator steps, so a pathological run ends with an error, not a hang.
pub const MAX_STEPS: usize = 20_000_000;
/// Largest accepted estimated cost of a run, [`SimulationConfig::cost`]: about a minute of
/// native computation (measured: N = 64, b = 0.2, k = 330 to t = 50 costs 2.9e5 and takes
/// 0.6 s with DOP853). Larger requests are refused up front.
pub const COST_BUDGET: f64 = 2e7;
/// How much more a unit of the cost estimate costs for the coupled model when it solves for
/// the added mass at every state (N > 3: a dense boundary-integral solve per evaluation, tens
/// of milliseconds, against microseconds), so that such runs of more than about a minute are
/// refused.
pub const COUPLED_COST_FACTOR: f64 = 1e5;
/// The same for N <= 3, where the added mass comes from its interpolant inside the
/// interpolated box (measured: the N = 3 run of Fig. 6 to t = 100, about 9 s with the
/// interpolant's construction, against a cost estimate of 2700).
pub const INTERPOLATED_COST_FACTOR: f64 = 1600.0;
/// Most direct solves of the coupled added mass in one run (about 30 s natively for N = 3), made
/// where the joint angles leave the interpolated box; beyond it the run stops with an error.
pub const MAX_DIRECT_SOLVES: usize = 1000;
/// Cost of a Gauss-Legendre step relative to a DOP853 step of the same run, in the estimate of
/// [`SimulationConfig::cost`] (measured at N = 64: about 8 times the work per unit time).
pub const GAUSS_COST_FACTOR: f64 = 8.0;

/// The fastest rate of a body's motion: `max(speed / a, 2 sqrt(k_max / J))`, the rigid
/// motion's or the fastest joint mode's (neighbouring links turning against each other,
/// `J phi_ddot = -4 k phi`; 88.9 against the linearisation's 88.7 at N = 64, b = 0.2, k = 330).
/// Both the integrators' step sizes and the cost estimate scale with it.
pub fn fastest_rate(model: &Model, speed: f64) -> f64 {
    let k_max = model.stiffness().iter().fold(0.0f64, |m, &k| m.max(k));
    (speed / crate::kinematics::SEMI_MAJOR).max(2.0 * (k_max / model.inertia().j).sqrt())
}
/// A step that ends within this relative distance of a sample time has reached it.
pub const SAMPLE_TIME_SLACK: f64 = 1e-12;
/// Time resolution of the reported first-overlap time (bisection on the dense output).
pub const OVERLAP_TIME_TOLERANCE: f64 = 1e-9;

/// What to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationConfig {
    /// The body.
    pub model: Model,
    /// Initial joint angles (length N - 1), radians.
    pub theta0: Vec<f64>,
    /// Initial speed of every link along the reference link's axis.
    pub speed: f64,
    /// Final time.
    pub t_end: f64,
    /// Number of equally spaced output samples from 0 to `t_end` inclusive.
    pub samples: usize,
    /// Relative (and absolute) tolerance.
    pub rtol: f64,
    /// Cap on attempted integrator steps ([`MAX_STEPS`] by default).
    pub max_steps: usize,
    /// How the accelerations are solved for ([`Equations::Articulated`] by default).
    pub equations: Equations,
    /// The time integrator ([`Method::Dop853`] by default).
    pub method: Method,
}

/// How a run solves the equations of motion for the accelerations. Both give the same
/// function (`tests/model/articulated_oracle.rs`); they differ in cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Equations {
    /// The articulated-body algorithm of [`crate::articulated`], `O(N)` per evaluation, for
    /// the decoupled added mass of the paper (the default).
    #[default]
    Articulated,
    /// The dense locked mass matrix of [`crate::dynamics`], `O(N^3)` per evaluation: the
    /// oracle, and the path for added mass that couples the links.
    Dense,
}

/// The time integrator of a run (`--method` on the command line, `method` in JavaScript).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Dormand-Prince 8(5,3), adaptive, explicit (the default): the cheapest for a given
    /// accuracy on every run measured (BENCHMARKS.md), stiff long chains included, since its
    /// steps there are limited by accuracy, not by stability. Its energy error grows about
    /// linearly with time.
    #[default]
    Dop853,
    /// Gauss-Legendre collocation, 3 stages, order 6, implicit, with a fixed step per sample
    /// interval ([`gauss_step`]). The method is symmetric and the equations are reversible
    /// (`u -> -u`, `t -> -t`), so its energy error stays bounded instead of drifting
    /// (Hairer, Lubich and Wanner, *Geometric Numerical Integration*, Ch. XI): the choice for
    /// very long runs.
    Gauss,
}

impl Method {
    /// Every integrator, the default first.
    pub const ALL: [Method; 2] = [Method::Dop853, Method::Gauss];

    /// The method's name, as the CLI and JavaScript spell it.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Dop853 => "dop853",
            Method::Gauss => "gauss",
        }
    }

    /// What the method is, in a few words, for a choice between them (the CLI's help).
    pub fn summary(self) -> &'static str {
        match self {
            Method::Dop853 => "adaptive explicit",
            Method::Gauss => {
                "Gauss-Legendre, order 6, fixed step: bounded energy error on very long runs"
            }
        }
    }

    /// Parses the name ([`Method::as_str`]) of one of [`Method::ALL`]; the refusal names them
    /// all.
    pub fn parse(text: &str) -> Result<Self> {
        Method::ALL
            .into_iter()
            .find(|m| m.as_str() == text)
            .ok_or_else(|| {
                let names = Method::ALL.map(Method::as_str).join(", ");
                Error::input(
                    "method",
                    format!("'{text}'"),
                    format!("must be one of {names}"),
                )
            })
    }
}

/// Fixed-point iterations allowed per Gauss-Legendre step before its step is halved.
pub const GAUSS_MAX_ITERATIONS: usize = 40;
/// Below this change of `h K_i`, relative to the largest state component (or 1), an iteration
/// that stops shrinking has converged to rounding level.
pub const GAUSS_STAGNATION: f64 = 1e-13;
/// The Gauss-Legendre step is `GAUSS_STEP_FACTOR rtol^(1/6) / omega` ([`gauss_step`]).
pub const GAUSS_STEP_FACTOR: f64 = 10.0;

/// The Gauss-Legendre step size for a run: `GAUSS_STEP_FACTOR rtol^(1/6) / omega` with
/// `omega` the [`fastest_rate`]: `h omega = 0.1` at the default `rtol = 1e-12`, where the
/// method's trajectory error on the paper's runs is below DOP853's at the same `rtol`
/// (BENCHMARKS.md).
pub fn gauss_step(config: &SimulationConfig) -> f64 {
    GAUSS_STEP_FACTOR * config.rtol.powf(1.0 / 6.0) / fastest_rate(&config.model, config.speed)
}

impl SimulationConfig {
    /// A validated configuration; see [`crate::params::limits`] for the ranges. `theta0` is one
    /// angle for every joint or one per joint ([`JointValues::for_links`]).
    pub fn new(
        model: Model,
        theta0: impl Into<JointValues>,
        speed: f64,
        t_end: f64,
        samples: usize,
        rtol: f64,
    ) -> Result<Self> {
        let theta0 = theta0.into().for_links(
            "theta0",
            model.links(),
            -limits::THETA_MAX,
            limits::THETA_MAX,
        )?;
        check_positive("speed", speed, limits::SPEED_MAX)?;
        check_positive("t_end", t_end, limits::T_END_MAX)?;
        check_count("samples", samples, 2, limits::SAMPLES_MAX)?;
        check_range("rtol", rtol, limits::RTOL_MIN, limits::RTOL_MAX)?;
        let config = SimulationConfig {
            model,
            theta0,
            speed,
            t_end,
            samples,
            rtol,
            max_steps: MAX_STEPS,
            equations: Equations::default(),
            method: Method::default(),
        };
        config.check_cost()?;
        Ok(config)
    }

    /// The estimated cost of the run: `t_end * fastest_rate * (N + 2)`, times
    /// [`GAUSS_COST_FACTOR`] for [`Method::Gauss`]. Steps per unit time scale with the fastest
    /// rate ([`fastest_rate`]), and each step costs `O(N)` (the articulated-body algorithm).
    pub fn cost(&self) -> f64 {
        let factor = match self.method {
            Method::Dop853 => 1.0,
            Method::Gauss => GAUSS_COST_FACTOR,
        };
        let hydro = match self.model.hydro() {
            crate::params::Hydro::Decoupled => 1.0,
            crate::params::Hydro::Coupled
                if self.model.links() <= crate::hydro::INTERPOLANT_MAX_LINKS =>
            {
                INTERPOLATED_COST_FACTOR
            }
            crate::params::Hydro::Coupled => COUPLED_COST_FACTOR,
        };
        let n = self.model.links() as f64 + 2.0;
        self.t_end * fastest_rate(&self.model, self.speed) * n * factor * hydro
    }

    fn check_cost(&self) -> Result<()> {
        // A coupled added mass too large to assemble is refused before its integration cost.
        if self.model.hydro() == crate::params::Hydro::Coupled {
            crate::hydro::check_cost(self.model.links(), self.model.b(), self.model.gap())?;
        }
        let cost = self.cost();
        if cost > COST_BUDGET {
            return Err(Error::input(
                "t_end",
                self.t_end,
                format!(
                    "too costly for {} links{} at speed {} with k up to {} and method {}: t_end must be at most {:.0}",
                    self.model.links(),
                    if self.model.hydro() == crate::params::Hydro::Coupled {
                        " with coupled added mass"
                    } else {
                        ""
                    },
                    self.speed,
                    self.model.stiffness().iter().fold(0.0f64, |m, &k| m.max(k)),
                    self.method.as_str(),
                    (self.t_end * COST_BUDGET / cost).floor()
                ),
            ));
        }
        Ok(())
    }

    /// The same configuration integrated by another [`Method`] (its cost checked again).
    pub fn with_method(mut self, method: Method) -> Result<Self> {
        self.method = method;
        self.check_cost()?;
        Ok(self)
    }

    /// The same configuration solved by other [`Equations`].
    pub fn with_equations(mut self, equations: Equations) -> Self {
        self.equations = equations;
        self
    }

    /// The same configuration with another cap on attempted steps (at least 1).
    pub fn with_max_steps(mut self, max_steps: usize) -> Self {
        self.max_steps = max_steps.max(1);
        self
    }
}

/// The sampled result of a run.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Sample times.
    pub t: Vec<f64>,
    /// Kinetic energy `T` of bodies and fluid at each sample.
    pub kinetic_energy: Vec<f64>,
    /// Total energy `T + V` at each sample.
    pub energy: Vec<f64>,
    /// Joint angles at each sample (N - 1 per sample).
    pub theta: Vec<Vec<f64>>,
    /// Inertial pose `(x, y, heading)` of every link at each sample.
    pub poses: Vec<Vec<[f64; 3]>>,
    /// `max |E(t) - E(0)| / |E(0)|` over the samples.
    pub energy_drift: f64,
    /// `max ||P(t)| - |P(0)|| / |P(0)|` over the samples.
    pub momentum_drift: f64,
    /// First time two non-neighbouring links overlap, if they do.
    pub self_intersection_time: Option<f64>,
    /// Accepted integrator steps.
    pub steps: usize,
    /// Why the run stopped early, if it did; the samples up to then are kept.
    pub error: Option<Error>,
}

/// How many snapshots of a run are drawn: the body at `t = j T / 3`, `j = 0, 1, 2, 3` (the
/// paper's Figs. 4b and 6b, the page's snapshots view, `linkfish snapshot --view snapshots`).
pub const SNAPSHOTS: usize = 4;

/// The label of snapshot `j`'s time `j T / 3`: `0`, `T/3`, `2T/3`, `T` (the page's), or with
/// the run's length `t_end` for `T`: `0`, `50/3`, `100/3`, `50` (the paper's figures).
pub fn snapshot_label(j: usize, t_end: Option<f64>) -> String {
    let last = SNAPSHOTS - 1;
    match (j, t_end) {
        (0, _) => "0".into(),
        (j, Some(t)) if j == last => format!("{t}"),
        (j, Some(t)) => format!("{}/{last}", j as f64 * t),
        (j, None) if j == last => "T".into(),
        (1, None) => format!("T/{last}"),
        (j, None) => format!("{j}T/{last}"),
    }
}

/// The number of equally spaced samples of a run to `t_end` with about `per_time` samples per
/// unit of time and at most `max` (at least 4): `3m + 1`, so that the snapshots at `T/3` and
/// `2T/3` are samples ([`Trajectory::snapshot_indices`]).
pub fn snapshot_samples(t_end: f64, per_time: f64, max: usize) -> usize {
    let m = ((per_time * t_end / 3.0).ceil() as usize).max(1);
    3 * m.min((max.max(4) - 1) / 3) + 1
}

/// The sample of `times` (increasing) nearest to `t`, the earlier of two equally near; 0 for
/// no samples.
pub fn nearest_sample(times: &[f64], t: f64) -> usize {
    // The first sample at or after `t`, or the one before it if nearer.
    match times.partition_point(|&s| s < t) {
        0 => 0,
        i if i == times.len() => i - 1,
        i if t - times[i - 1] <= times[i] - t => i - 1,
        i => i,
    }
}

impl Trajectory {
    /// The samples of the [`SNAPSHOTS`] snapshots: the one nearest to `t = j T / 3` for each
    /// `j`, `T` the last sample's time (a run that stopped early is shown up to where it got);
    /// all 0 for a run without samples. With `3m + 1` equally spaced samples these are
    /// exactly the samples `0, m, 2m, 3m`.
    pub fn snapshot_indices(&self) -> [usize; SNAPSHOTS] {
        let end = self.t.last().copied().unwrap_or(0.0);
        std::array::from_fn(|j| nearest_sample(&self.t, end * j as f64 / (SNAPSHOTS - 1) as f64))
    }

    /// The spread of the kinetic energy relative to its start, `(max T - min T) / T(0)` (0 for
    /// a run without samples): constant for an exactly conserved `T`, as at a stable point
    /// far from any resonance.
    pub fn kinetic_energy_variation(&self) -> f64 {
        let Some(&first) = self.kinetic_energy.first() else {
            return 0.0;
        };
        let (lo, hi) = self
            .kinetic_energy
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        (hi - lo) / first
    }
}

/// The equations of motion of a run with the storage of their evaluations.
struct Equ<'a> {
    dense: &'a Dynamics,
    fast: Option<&'a Articulated>,
    ws: RefCell<Workspace>,
}

impl Equ<'_> {
    fn rhs(&self, x: &[f64], x_dot: &mut [f64]) -> Result<()> {
        match self.fast {
            Some(a) => a.rhs(x, x_dot, &mut self.ws.borrow_mut()),
            None => self.dense.rhs(x, x_dot),
        }
    }

    fn kinetic_energy(&self, x: &[f64]) -> f64 {
        match self.fast {
            Some(a) => a.kinetic_energy(x, &mut self.ws.borrow_mut()),
            None => self.dense.kinetic_energy(x),
        }
    }

    fn linear_momentum(&self, x: &[f64]) -> [f64; 2] {
        match self.fast {
            Some(a) => a.linear_momentum(x, &mut self.ws.borrow_mut()),
            None => self.dense.linear_momentum(x),
        }
    }
}

struct System<'a> {
    equ: &'a Equ<'a>,
    failed: Cell<bool>,
    /// The last failure of the right-hand side, reported if the run stops because of it.
    why: std::cell::RefCell<Option<Error>>,
}

impl ODE<f64, Vec<f64>> for System<'_> {
    fn diff(&self, _t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        self.eval(y, dydt);
    }
}

impl System<'_> {
    /// `dydt = f(y)`; NaN, with `failed` set and the reason kept, if the equations fail.
    fn eval(&self, y: &[f64], dydt: &mut [f64]) {
        let m = self.equ.dense.state_dim();
        if let Err(e) = self.equ.rhs(&y[..m], &mut dydt[..m]) {
            *self.why.borrow_mut() = Some(e);
            self.failed.set(true);
            dydt.iter_mut().for_each(|v| *v = f64::NAN);
            return;
        }
        let (s, c) = y[m + 2].sin_cos();
        dydt[m] = c * y[VX] - s * y[VY];
        dydt[m + 1] = s * y[VX] + c * y[VY];
        dydt[m + 2] = y[OMEGA];
    }
}

/// Gauss-Legendre collocation with 3 stages (order 6), the implicit Runge-Kutta method of
/// Hairer, Lubich and Wanner, *Geometric Numerical Integration*, 2nd ed., Springer 2006,
/// Sec. II.1.3 (coefficients from `differential-equations`' `ButcherTableau::gauss_legendre_6`).
struct Gauss {
    c: [f64; 3],
    a: [[f64; 3]; 3],
    b: [f64; 3],
    /// Stage derivatives `K_i`.
    k: [Vec<f64>; 3],
    /// Scratch for a stage value `y + h sum_j a_ij K_j` and a new `K_i`.
    stage: Vec<f64>,
    knew: Vec<f64>,
    /// Fixed-point iterations of the last step.
    iterations: usize,
    /// Step size of the last accepted step (0 before the first), whose stage derivatives `k`
    /// still hold: the next step starts its iteration from their interpolating polynomial.
    h_prev: f64,
    /// Scratch for the extrapolated stage derivatives.
    guess: [Vec<f64>; 3],
    /// The rounding error of the last update of `y` (compensated summation).
    carry: Vec<f64>,
}

impl Gauss {
    fn new(dim: usize) -> Self {
        let t = ButcherTableau::<f64, 3>::gauss_legendre_6();
        Gauss {
            c: t.c,
            a: t.a,
            b: t.b,
            k: std::array::from_fn(|_| vec![0.0; dim]),
            stage: vec![0.0; dim],
            knew: vec![0.0; dim],
            iterations: 0,
            h_prev: 0.0,
            guess: std::array::from_fn(|_| vec![0.0; dim]),
            carry: vec![0.0; dim],
        }
    }

    /// Starting values of the stage derivatives for a step of size `h` following the last
    /// accepted one: the quadratic through the last step's `(c_j, K_j)` at the new stage times
    /// `1 + c_i h / h_prev` (in units of the last step), or `f(y)` for the first step.
    fn start(&mut self, h: f64, f0: &[f64]) {
        if self.h_prev <= 0.0 {
            for k in &mut self.k {
                k.copy_from_slice(f0);
            }
            return;
        }
        let c = self.c;
        let rho = h / self.h_prev;
        for i in 0..3 {
            let x = 1.0 + c[i] * rho;
            let l: [f64; 3] = std::array::from_fn(|j| {
                (0..3)
                    .filter(|&m| m != j)
                    .map(|m| (x - c[m]) / (c[j] - c[m]))
                    .product()
            });
            for (d, g) in self.guess[i].iter_mut().enumerate() {
                *g = l[0] * self.k[0][d] + l[1] * self.k[1][d] + l[2] * self.k[2][d];
            }
        }
        std::mem::swap(&mut self.k, &mut self.guess);
    }

    /// One step of size `h` from `(t, y)` with `f(y)` in `f0`, into `y`. The stage equations are
    /// solved by fixed-point iteration from `K_i = f(y)` until the update stops shrinking at
    /// rounding level; `false` if they do not converge (the step is too large) or a stage fails.
    fn step(&mut self, system: &System, t: f64, h: f64, y: &mut [f64], f0: &[f64]) -> bool {
        let dim = y.len();
        self.start(h, f0);
        let scale = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let mut last = f64::INFINITY;
        let mut converged = false;
        self.iterations = 0;
        while self.iterations < GAUSS_MAX_ITERATIONS {
            self.iterations += 1;
            let mut change = 0.0f64;
            for i in 0..3 {
                let [a0, a1, a2] = self.a[i];
                let [k0, k1, k2] = &self.k;
                for (d, z) in self.stage.iter_mut().enumerate() {
                    *z = y[d] + h * (a0 * k0[d] + a1 * k1[d] + a2 * k2[d]);
                }
                system.diff(t + self.c[i] * h, &self.stage, &mut self.knew);
                if system.failed.get() {
                    system.failed.set(false);
                    self.h_prev = 0.0;
                    return false;
                }
                for d in 0..dim {
                    change = change.max((h * (self.knew[d] - self.k[i][d])).abs());
                }
                std::mem::swap(&mut self.k[i], &mut self.knew);
            }
            if change == 0.0 || (change >= last && change <= GAUSS_STAGNATION * scale) {
                // Converged to rounding: the update vanished or stopped shrinking. Stopping any
                // earlier would leave an error that is not symmetric in time and accumulates
                // linearly over long runs (Hairer, Lubich and Wanner, Sec. VIII.6).
                converged = true;
                break;
            }
            if !change.is_finite() || (self.iterations > 3 && change > last) {
                self.h_prev = 0.0;
                return false;
            }
            last = change;
        }
        if !converged {
            self.h_prev = 0.0;
            return false;
        }
        self.h_prev = h;
        // y += h sum_i b_i K_i with compensated (Kahan) summation: the rounding of the update
        // is carried to the next step instead of accumulating (ibid., Sec. VIII.5).
        let [b0, b1, b2] = self.b;
        let [k0, k1, k2] = &self.k;
        for (d, (yd, carry)) in y.iter_mut().zip(self.carry.iter_mut()).enumerate() {
            let delta = h * (b0 * k0[d] + b1 * k1[d] + b2 * k2[d]) + *carry;
            let sum = *yd + delta;
            *carry = (*yd - sum) + delta;
            *yd = sum;
        }
        y.iter().all(|v| v.is_finite())
    }
}

/// Runs a simulation. Configuration errors were caught by [`SimulationConfig::new`]; an
/// integration failure ends the run early with [`Trajectory::error`] set and the samples up to
/// then kept.
pub fn simulate(config: &SimulationConfig) -> Trajectory {
    let dynamics = match Dynamics::with_default_reference(&config.model)
        .and_then(Dynamics::with_interpolated_added_mass)
    {
        Ok(d) => d,
        Err(e) => {
            return Trajectory {
                error: Some(Error::Integration {
                    t: 0.0,
                    reason: format!("the coupled added mass could not be prepared: {e}"),
                }),
                ..Trajectory::default()
            };
        }
    };
    let direct_solves_at_start = dynamics
        .coupled_added_mass()
        .map_or(0, |f| f.factorizations());
    let m = dynamics.state_dim();
    let chain = *dynamics.chain();
    let b = config.model.b();
    let mut y0 = dynamics.initial_state(config.speed, &config.theta0);
    y0.extend_from_slice(&[0.0, 0.0, 0.0]);
    let fast = Articulated::with_default_reference(&config.model);
    let equ = Equ {
        dense: &dynamics,
        // The articulated-body recursion takes any gap but only the decoupled added mass: the
        // coupled added mass takes the dense path.
        fast: (config.equations == Equations::Articulated
            && config.model.hydro() == crate::params::Hydro::Decoupled)
            .then_some(&fast),
        ws: RefCell::new(fast.workspace()),
    };
    let system = System {
        equ: &equ,
        failed: Cell::new(false),
        why: std::cell::RefCell::new(None),
    };
    let mut traj = Trajectory::default();
    let e0 = equ.kinetic_energy(&y0[..m]) + dynamics.potential_energy(&y0[..m]);
    let p0 = norm(equ.linear_momentum(&y0[..m]));
    let record = |traj: &mut Trajectory, t: f64, y: &[f64]| {
        let x = &y[..m];
        let ke = equ.kinetic_energy(x);
        let e = ke + dynamics.potential_energy(x);
        let theta = x[dynamics.velocity_dim()..].to_vec();
        traj.poses
            .push(chain.poses([y[m], y[m + 1], y[m + 2]], &theta));
        traj.t.push(t);
        traj.kinetic_energy.push(ke);
        traj.energy.push(e);
        traj.theta.push(theta);
        traj.energy_drift = traj
            .energy_drift
            .max((e - e0).abs() / e0.abs().max(f64::MIN_POSITIVE));
        let p = norm(equ.linear_momentum(x));
        traj.momentum_drift = traj
            .momentum_drift
            .max((p - p0).abs() / p0.max(f64::MIN_POSITIVE));
    };
    let scratch_poses = RefCell::new(Vec::with_capacity(config.model.links()));
    let overlaps = |y: &[f64]| {
        let theta = &y[dynamics.velocity_dim()..m];
        let mut poses = scratch_poses.borrow_mut();
        chain.poses_into([y[m], y[m + 1], y[m + 2]], theta, &mut poses);
        contact::any_nonadjacent_overlap(b, &poses)
    };
    record(&mut traj, 0.0, &y0);
    if overlaps(&y0) {
        traj.self_intersection_time = Some(0.0);
    }
    let check_overlap = config.model.links() >= 3;

    let t_end = config.t_end;
    let last = config.samples - 1;
    let sample_time = |i: usize| {
        if i == last {
            t_end
        } else {
            t_end * i as f64 / last as f64
        }
    };
    let fail = |traj: &mut Trajectory, t: f64, reason: String| {
        traj.error = Some(Error::Integration { t, reason });
    };
    if config.method == Method::Gauss {
        // Fixed steps, an equal number in each sample interval (so samples are step ends and
        // the steps of an interval are equal, as the symmetric method wants); an interval whose
        // stage iteration fails is redone with twice as many steps.
        let dim = y0.len();
        let mut gauss = Gauss::new(dim);
        let (mut y, mut f) = (y0.clone(), vec![0.0; dim]);
        let (mut y_prev, mut f_prev) = (y0.clone(), vec![0.0; dim]);
        let (mut y_start, mut f_start) = (y0.clone(), vec![0.0; dim]);
        let mut probe = vec![0.0; dim];
        let mut carry_start = vec![0.0; dim];
        system.diff(0.0, &y, &mut f);
        if system.failed.get() {
            fail(&mut traj, 0.0, "the state became non-finite".into());
            return traj;
        }
        let h_target = gauss_step(config);
        let mut attempted = 0usize;
        for next in 1..=last {
            let (t0, t1) = (sample_time(next - 1), sample_time(next));
            let mut substeps = ((t1 - t0) / h_target).ceil().max(1.0) as usize;
            y_start.copy_from_slice(&y);
            f_start.copy_from_slice(&f);
            carry_start.copy_from_slice(&gauss.carry);
            loop {
                let h = (t1 - t0) / substeps as f64;
                let mut hit = None;
                let mut ok = true;
                for step in 0..substeps {
                    attempted += 1;
                    if attempted > config.max_steps {
                        let t = t0 + step as f64 * h;
                        fail(
                            &mut traj,
                            t,
                            step_failure(StepError::MaxSteps, config.max_steps),
                        );
                        return traj;
                    }
                    let t = t0 + step as f64 * h;
                    y_prev.copy_from_slice(&y);
                    f_prev.copy_from_slice(&f);
                    if !gauss.step(&system, t, h, &mut y, &f_prev) {
                        ok = false;
                        break;
                    }
                    system.diff(t + h, &y, &mut f);
                    if system.failed.get() {
                        system.failed.set(false);
                        ok = false;
                        break;
                    }
                    if check_overlap
                        && hit.is_none()
                        && traj.self_intersection_time.is_none()
                        && overlaps(&y)
                    {
                        // Bisect on the cubic Hermite interpolant of the step.
                        let (mut lo, mut hi) = (t, t + h);
                        while hi - lo > OVERLAP_TIME_TOLERANCE {
                            let mid = 0.5 * (lo + hi);
                            hermite(&y_prev, &f_prev, &y, &f, h, (mid - t) / h, &mut probe);
                            if overlaps(&probe) {
                                hi = mid;
                            } else {
                                lo = mid;
                            }
                        }
                        hit = Some(hi);
                    }
                }
                if ok {
                    traj.steps += substeps;
                    if hit.is_some() {
                        traj.self_intersection_time = hit;
                    }
                    break;
                }
                y.copy_from_slice(&y_start);
                gauss.carry.copy_from_slice(&carry_start);
                gauss.h_prev = 0.0;
                f.copy_from_slice(&f_start);
                substeps *= 2;
                if (t1 - t0) / (substeps as f64) < 1e-12 * t1.abs().max(1.0) {
                    fail(
                        &mut traj,
                        t0,
                        "step size underflow (the Gauss-Legendre stage equations do not converge)"
                            .into(),
                    );
                    return traj;
                }
            }
            record(&mut traj, t1, &y);
        }
        return traj;
    }
    let mut next = 1;
    // The crate's solver gives the initial step size (its estimate from two evaluations).
    let mut start = crate_dop853(config, 0.0);
    if let Err(e) = start.init(&system, 0.0, t_end, &y0) {
        fail(&mut traj, 0.0, describe(&e, config.max_steps));
        return traj;
    }
    let mut f0 = vec![0.0; y0.len()];
    system.eval(&y0, &mut f0);
    if system.failed.get() {
        fail(&mut traj, 0.0, "the state became non-finite".into());
        return traj;
    }
    let mut solver = Dop853::new(
        0.0,
        &y0,
        &f0,
        start.h(),
        config.rtol,
        config.rtol,
        config.max_steps,
    );
    let mut rhs = |_t: f64, y: &[f64], dydt: &mut [f64]| system.eval(y, dydt);
    while next <= last {
        let t = solver.t();
        let target = sample_time(next);
        if target - t <= SAMPLE_TIME_SLACK * target.abs().max(1.0) {
            // The previous step landed on this sample (to rounding).
            record(&mut traj, target, solver.y());
            next += 1;
            continue;
        }
        // Steps land exactly on sample times, so every sample is a step end (the dense output
        // is used only to locate overlaps).
        if t + solver.h() > target {
            solver.set_h(target - t);
        }
        let accepted = match solver.step(&mut rhs) {
            Ok(accepted) => accepted,
            Err(e) => {
                let what = step_failure(e, config.max_steps);
                let reason = match system.why.take() {
                    Some(why) => format!("{what} ({why})"),
                    None => what,
                };
                fail(&mut traj, solver.t(), reason);
                return traj;
            }
        };
        if let Some(f) = dynamics.coupled_added_mass()
            && f.factorizations() - direct_solves_at_start > MAX_DIRECT_SOLVES
        {
            fail(
                &mut traj,
                solver.t(),
                format!(
                    "the coupled run needed more than {MAX_DIRECT_SOLVES} direct added-mass \
                     solves outside the interpolated range |theta| <= {:.3}",
                    dynamics
                        .added_mass_interpolant()
                        .map_or(0.0, |i| i.half_width())
                ),
            );
            return traj;
        }
        if !solver.y().iter().all(|v| v.is_finite()) {
            fail(&mut traj, solver.t(), "the state became non-finite".into());
            return traj;
        }
        // A non-finite trial stage only rejects that step.
        system.failed.set(false);
        if !accepted {
            continue;
        }
        traj.steps += 1;
        if check_overlap && traj.self_intersection_time.is_none() && overlaps(solver.y()) {
            // Redo this step with the crate's solver, the same step to rounding, for its
            // 7th-order dense output, and bisect on it for the first overlapping time in
            // (t0, t1].
            let (t0, t1) = (solver.t_prev(), solver.t());
            let mut dense = crate_dop853(config, solver.h_prev());
            let redone = dense
                .init(&system, t0, t_end, &solver.y_prev().to_vec())
                .is_ok()
                && dense.step(&system).is_ok()
                && !matches!(dense.status(), Status::RejectedStep);
            let (mut lo, mut hi) = (t0, t1);
            while redone && hi - lo > OVERLAP_TIME_TOLERANCE {
                let mid = 0.5 * (lo + hi);
                match dense.interpolate(mid) {
                    Ok(y) if overlaps(&y) => hi = mid,
                    Ok(_) => lo = mid,
                    Err(_) => break,
                }
            }
            system.failed.set(false);
            traj.self_intersection_time = Some(hi);
        }
    }
    traj
}

/// `differential-equations`' DOP853 solver at the run's tolerances, first step `h0` (0: its
/// own estimate).
fn crate_dop853(
    config: &SimulationConfig,
    h0: f64,
) -> ExplicitRungeKutta<Ordinary, DormandPrince, f64, Vec<f64>, 8, 12, 16> {
    ExplicitRungeKutta::dop853()
        .rtol(config.rtol)
        .atol(config.rtol)
        .h0(h0)
        .max_steps(config.max_steps)
}

/// The message of a step failure, whichever driver met it (the step driver of
/// `analysis/dop853.rs`, the Gauss-Legendre loop, or the crate's solver through [`describe`]).
fn step_failure(e: StepError, max_steps: usize) -> String {
    match e {
        StepError::StepSize => "step size underflow (the tolerance cannot be met)".into(),
        StepError::MaxSteps => format!("more than {max_steps} steps"),
    }
}

/// The message of a failure of `differential-equations`' solver.
fn describe(e: &differential_equations::error::Error<f64, Vec<f64>>, max_steps: usize) -> String {
    use differential_equations::error::Error as E;
    match e {
        E::StepSize { .. } => step_failure(StepError::StepSize, max_steps),
        E::MaxSteps { .. } => step_failure(StepError::MaxSteps, max_steps),
        E::Stiffness { .. } => "the problem became stiff".into(),
        E::BadInput { msg } => format!("bad integrator input: {msg}"),
        E::OutOfBounds { t_interp, .. } => {
            format!("dense output outside its step at t = {t_interp}")
        }
        _ => "integrator failure".into(),
    }
}

/// The cubic Hermite interpolant at `s in [0, 1]` of a step of size `h` from `(y0, f0)` to
/// `(y1, f1)`, into `out`.
fn hermite(y0: &[f64], f0: &[f64], y1: &[f64], f1: &[f64], h: f64, s: f64, out: &mut [f64]) {
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s);
    let (h01, h11) = (-2.0 * s3 + 3.0 * s2, s3 - s2);
    for (i, o) in out.iter_mut().enumerate() {
        *o = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    }
}

fn norm(p: [f64; 2]) -> f64 {
    p[0].hypot(p[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(links: usize, b: f64, k: f64, theta0: Vec<f64>, t_end: f64) -> Trajectory {
        let model = Model::uniform(links, b, k).unwrap();
        let cfg = SimulationConfig::new(model, theta0, 1.0, t_end, 201, DEFAULT_RTOL).unwrap();
        simulate(&cfg)
    }

    #[test]
    fn a_coupled_added_mass_too_large_to_assemble_is_refused_up_front() {
        let model = Model::uniform(32, 0.15, 1.0)
            .unwrap()
            .with_hydro(crate::params::Hydro::Coupled, 0.1)
            .unwrap();
        assert!(Dynamics::with_default_reference(&model).is_err());
        let err = SimulationConfig::new(model, 0.1, 1.0, 0.1, 11, DEFAULT_RTOL).unwrap_err();
        assert!(matches!(err, Error::Input { .. }), "{err}");
        assert!(err.to_string().contains("links"), "{err}");
        // The same chain with the decoupled added mass is accepted.
        let model = Model::uniform(32, 0.15, 1.0).unwrap();
        assert!(SimulationConfig::new(model, 0.1, 1.0, 0.1, 11, DEFAULT_RTOL).is_ok());
    }

    #[test]
    fn snapshots_are_the_samples_nearest_to_thirds_of_the_run() {
        let run = |t: Vec<f64>| Trajectory {
            kinetic_energy: t.iter().map(|x| 2.0 + x.sin()).collect(),
            t,
            ..Trajectory::default()
        };
        // 3m + 1 equally spaced samples: exactly 0, m, 2m, 3m.
        let even = run((0..=12).map(|i| i as f64 * 0.5).collect());
        assert_eq!(even.snapshot_indices(), [0, 4, 8, 12]);
        // Otherwise the nearest sample to each third, ties to the earlier one.
        let uneven = run(vec![0.0, 1.0, 2.5, 3.0, 6.0, 9.0]);
        assert_eq!(uneven.snapshot_indices(), [0, 3, 4, 5]);
        let ties = run(vec![0.0, 2.0, 4.0, 5.5, 6.5, 9.0]);
        assert_eq!(ties.snapshot_indices(), [0, 1, 3, 5]);
        assert_eq!(Trajectory::default().snapshot_indices(), [0; SNAPSHOTS]);
        // Any time: the nearest sample, the earlier one on a tie, the ends beyond the run.
        let t = [0.0, 1.0, 2.0, 4.0];
        let at = |x| nearest_sample(&t, x);
        assert_eq!(
            [
                at(-1.0),
                at(0.4),
                at(0.5),
                at(0.6),
                at(3.0),
                at(3.1),
                at(9.0)
            ],
            [0, 0, 0, 1, 2, 3, 3]
        );
        // The variation of T: (max - min) / T(0).
        let ke = run(vec![
            0.0,
            std::f64::consts::FRAC_PI_2,
            3.0 * std::f64::consts::FRAC_PI_2,
        ]);
        assert!((ke.kinetic_energy_variation() - 1.0).abs() < 1e-15);
        assert_eq!(Trajectory::default().kinetic_energy_variation(), 0.0);
        // 3m + 1 samples, about `per_time` a unit of time, within the cap.
        assert_eq!(snapshot_samples(50.0, 40.0, 10_000), 2002);
        assert_eq!(snapshot_samples(0.01, 40.0, 10_000), 4);
        assert_eq!(snapshot_samples(1000.0, 40.0, 10_000), 10_000);
        assert_eq!(snapshot_samples(1000.0, 40.0, 2), 4);
        let page: Vec<String> = (0..SNAPSHOTS).map(|j| snapshot_label(j, None)).collect();
        assert_eq!(page, ["0", "T/3", "2T/3", "T"]);
        let paper: Vec<String> = (0..SNAPSHOTS)
            .map(|j| snapshot_label(j, Some(50.0)))
            .collect();
        assert_eq!(paper, ["0", "50/3", "100/3", "50"]);
    }

    #[test]
    fn the_step_driver_takes_the_crates_dop853_steps_bit_for_bit() {
        // The paper's N = 3 run, bent further so that steps are rejected too: the driver of
        // `crate::analysis::dop853` and the crate's solver, stepped alike, agree exactly.
        let model = Model::uniform(3, 0.2, 0.8).unwrap();
        let cfg = SimulationConfig::new(model, vec![0.6, -0.9], 1.0, 100.0, 2, 1e-10).unwrap();
        let dynamics = Dynamics::with_default_reference(&cfg.model).unwrap();
        let fast = Articulated::with_default_reference(&cfg.model);
        let equ = Equ {
            dense: &dynamics,
            fast: Some(&fast),
            ws: RefCell::new(fast.workspace()),
        };
        let system = System {
            equ: &equ,
            failed: Cell::new(false),
            why: RefCell::new(None),
        };
        let mut y0 = dynamics.initial_state(cfg.speed, &cfg.theta0);
        y0.extend_from_slice(&[0.0, 0.0, 0.0]);
        let mut theirs = crate_dop853(&cfg, 0.0);
        theirs.init(&system, 0.0, cfg.t_end, &y0).unwrap();
        let mut f0 = vec![0.0; y0.len()];
        system.eval(&y0, &mut f0);
        let mut ours = Dop853::new(0.0, &y0, &f0, theirs.h(), cfg.rtol, cfg.rtol, 10_000);
        let mut rhs = |_t: f64, y: &[f64], dydt: &mut [f64]| system.eval(y, dydt);
        let mut rejected = 0;
        for _ in 0..300 {
            let accepted = ours.step(&mut rhs).unwrap();
            theirs.step(&system).unwrap();
            assert_eq!(accepted, !matches!(theirs.status(), Status::RejectedStep));
            rejected += usize::from(!accepted);
            assert_eq!(ours.t().to_bits(), theirs.t().to_bits());
            assert_eq!(ours.h().to_bits(), theirs.h().to_bits());
            assert!(
                ours.y()
                    .iter()
                    .zip(theirs.y())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
        }
        assert!(
            rejected > 0 && ours.t() > 1.0,
            "{rejected} rejected, t = {}",
            ours.t()
        );
    }

    #[test]
    fn samples_are_exact_and_complete() {
        let tr = run(2, 0.2, 0.4, vec![0.001], 5.0);
        assert!(tr.error.is_none());
        assert_eq!(tr.t.len(), 201);
        assert_eq!(tr.t[200], 5.0);
        assert!((tr.t[100] - 2.5).abs() < 1e-15);
        assert_eq!(tr.poses[0].len(), 2);
    }

    #[test]
    fn rigid_ellipse_translates_along_its_axis() {
        let tr = run(1, 0.3, 0.0, vec![], 3.0);
        let p = tr.poses.last().unwrap()[0];
        assert!(
            (p[0] - 3.0).abs() < 1e-10 && p[1].abs() < 1e-12 && p[2].abs() < 1e-12,
            "{p:?}"
        );
    }

    #[test]
    fn rejects_bad_configs() {
        let model = Model::uniform(3, 0.2, 0.8).unwrap();
        assert!(SimulationConfig::new(model.clone(), vec![0.1], 1.0, 1.0, 10, 1e-10).is_err());
        assert!(SimulationConfig::new(model.clone(), vec![0.1, 0.0], 1.0, 0.0, 10, 1e-10).is_err());
        assert!(SimulationConfig::new(model.clone(), vec![0.1, 0.0], 1.0, 1.0, 1, 1e-10).is_err());
        assert!(SimulationConfig::new(model.clone(), vec![0.1, 0.0], 1.0, 1.0, 10, 1e-2).is_err());
        assert!(SimulationConfig::new(model.clone(), vec![4.0, 0.0], 1.0, 1.0, 10, 1e-10).is_err());
        let big = Model::uniform(64, 0.2, 0.8).unwrap();
        assert!(SimulationConfig::new(big, vec![0.0; 63], 1.0, 1e5, 10, 1e-10).is_err());
    }
}
