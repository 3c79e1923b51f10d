//! The DOP853 step of [`crate::simulate`] on preallocated slices.
//!
//! Dormand and Prince's explicit Runge-Kutta method of order 8 with embedded 5th- and 3rd-order
//! error estimates (E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, Sec. II.10, code DOP853), with the coefficients of
//! `differential-equations`' `ButcherTableau::dop853` and the same arithmetic, step-size
//! control and failure tests as that crate's `ExplicitRungeKutta::dop853` step, so that both
//! produce the same steps bit for bit (`tests/analysis/simulation.rs`). Two differences, which
//! are why this driver exists:
//!
//! * no allocation: the crate's step clones its `Vec` state for every stage and every
//!   combination of stages (some 30 allocations per step, ~6 % of the N = 3 run in wasm);
//!   here every vector is allocated once per run;
//! * no dense output on every step: the crate computes DOP853's three extra stages of the
//!   7th-order interpolant after each accepted step (15 evaluations of the right-hand side
//!   per step instead of 12). A run needs the interpolant only on the one step where links
//!   first overlap, and [`crate::simulate`] redoes that step with the crate's solver.
//!
//! The crate's stiffness test (every 100th step) is not repeated: a run's steps are capped by
//! [`crate::simulate::SimulationConfig::max_steps`] and its step sizes by the underflow test.

use differential_equations::tableau::ButcherTableau;

/// Stages of DOP853 (the 12th is the first of the next step: FSAL).
const STAGES: usize = 12;
/// Its order, which sets the step-size exponent `1 / 8`.
const ORDER: f64 = 8.0;
/// Step-size control of `differential-equations`' defaults: safety factor and the bounds of
/// the factor by which one step may change the next.
const SAFETY: f64 = 0.9;
const MIN_SCALE: f64 = 0.2;
const MAX_SCALE: f64 = 10.0;
/// A step shorter than this fraction of the last accepted one is an underflow.
const UNDERFLOW: f64 = 1e-14;

/// `a.max(b)` (the other if one is NaN) without the call to `fmax` that `f64::max` compiles
/// to in WebAssembly, whose `f64.max` propagates NaN instead.
#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a < b || a.is_nan() { b } else { a }
}

/// `out += sum_j c_j k_j`, summed left to right for each component (`((out + c_0 k_0) +
/// c_1 k_1) + ...`, the order of adding one `c_j k_j` at a time), up to four `k_j` in one pass
/// over `out`.
fn accumulate(out: &mut [f64], c: &[f64], k: &[Vec<f64>]) {
    let mut j = 0;
    while j < c.len() {
        match c.len() - j {
            1 => {
                let a0 = c[j];
                for (s, x0) in out.iter_mut().zip(&k[j]) {
                    *s += a0 * x0;
                }
                j += 1;
            }
            2 | 3 => {
                let (a0, a1) = (c[j], c[j + 1]);
                for ((s, x0), x1) in out.iter_mut().zip(&k[j]).zip(&k[j + 1]) {
                    *s = *s + a0 * x0 + a1 * x1;
                }
                j += 2;
            }
            _ => {
                let (a0, a1, a2, a3) = (c[j], c[j + 1], c[j + 2], c[j + 3]);
                for ((((s, x0), x1), x2), x3) in out
                    .iter_mut()
                    .zip(&k[j])
                    .zip(&k[j + 1])
                    .zip(&k[j + 2])
                    .zip(&k[j + 3])
                {
                    *s = *s + a0 * x0 + a1 * x1 + a2 * x2 + a3 * x3;
                }
                j += 4;
            }
        }
    }
}

/// Why a step could not be attempted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepError {
    /// The step size fell below [`UNDERFLOW`] times the last accepted one.
    StepSize,
    /// The cap on attempted steps was reached.
    MaxSteps,
}

/// The integrator's state between steps: `(t, y)`, `f(t, y)`, the last accepted step and the
/// stages of the current one.
pub struct Dop853 {
    c: [f64; STAGES],
    a: [[f64; STAGES]; STAGES],
    b: [f64; STAGES],
    bh: [f64; STAGES],
    er: [f64; STAGES],
    rtol: f64,
    atol: f64,
    max_steps: usize,
    /// Attempted steps.
    attempts: usize,
    /// Whether the last attempt was rejected.
    rejected: bool,
    t: f64,
    h: f64,
    t_prev: f64,
    h_prev: f64,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    /// `k[0] = f(t, y)`, then the stages of the step being attempted.
    k: [Vec<f64>; STAGES],
    stage: Vec<f64>,
    yseg: Vec<f64>,
    y_new: Vec<f64>,
    err: Vec<f64>,
    dydt: Vec<f64>,
}

impl Dop853 {
    /// An integrator at `(t0, y0)` with `f0 = f(t0, y0)`, first step `h0` (the crate's initial
    /// step-size estimate), tolerances `rtol` and `atol` and at most `max_steps` attempts.
    pub fn new(
        t0: f64,
        y0: &[f64],
        f0: &[f64],
        h0: f64,
        rtol: f64,
        atol: f64,
        max_steps: usize,
    ) -> Self {
        let t = ButcherTableau::<f64, STAGES, 16>::dop853();
        let n = y0.len();
        let mut k: [Vec<f64>; STAGES] = std::array::from_fn(|_| vec![0.0; n]);
        k[0].copy_from_slice(f0);
        Dop853 {
            c: std::array::from_fn(|i| t.c[i]),
            a: std::array::from_fn(|i| std::array::from_fn(|j| t.a[i][j])),
            b: t.b,
            bh: t.bh.unwrap_or([0.0; STAGES]),
            er: t.er.unwrap_or([0.0; STAGES]),
            rtol,
            atol,
            max_steps,
            attempts: 0,
            rejected: false,
            t: t0,
            h: h0,
            t_prev: t0,
            h_prev: 0.0,
            y: y0.to_vec(),
            y_prev: y0.to_vec(),
            k,
            stage: vec![0.0; n],
            yseg: vec![0.0; n],
            y_new: vec![0.0; n],
            err: vec![0.0; n],
            dydt: vec![0.0; n],
        }
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Start of the last accepted step.
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// State at the start of the last accepted step.
    pub fn y_prev(&self) -> &[f64] {
        &self.y_prev
    }

    /// Size of the last accepted step (0 before the first).
    pub fn h_prev(&self) -> f64 {
        self.h_prev
    }

    /// Size of the next step.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Sets the size of the next step.
    pub fn set_h(&mut self, h: f64) {
        self.h = h;
    }

    /// Attempts one step with the right-hand side `f(t, y, dydt)`: `Ok(true)` if it was
    /// accepted (the state advanced), `Ok(false)` if its error estimate rejected it (the next
    /// attempt is shorter).
    ///
    /// Never inlined: in WebAssembly, V8 first runs every function in its baseline compiler
    /// and switches to optimised code only at the next call (no on-stack replacement), so the
    /// step loop, kept apart from the once-called `simulate`, is optimised during a run's
    /// first steps instead of after the run.
    #[inline(never)]
    pub fn step(&mut self, f: &mut impl FnMut(f64, &[f64], &mut [f64])) -> Result<bool, StepError> {
        if self.h.abs() < self.h_prev.abs() * UNDERFLOW {
            return Err(StepError::StepSize);
        }
        if self.attempts >= self.max_steps {
            return Err(StepError::MaxSteps);
        }
        self.attempts += 1;
        let h = self.h;
        let n = self.y.len();
        // Stages: y + h sum_j a_ij k_j, each coefficient times h first (as the crate does).
        for i in 1..STAGES {
            self.stage.copy_from_slice(&self.y);
            let alpha: [f64; STAGES] = std::array::from_fn(|j| self.a[i][j] * h);
            accumulate(&mut self.stage, &alpha[..i], &self.k[..i]);
            f(self.t + self.c[i] * h, &self.stage, &mut self.k[i]);
        }
        // The 8th-order solution y + h sum_i b_i k_i.
        self.yseg.fill(0.0);
        accumulate(&mut self.yseg, &self.b, &self.k);
        for ((yn, y), s) in self.y_new.iter_mut().zip(&self.y).zip(&self.yseg) {
            *yn = y + h * s;
        }
        // The 5th-order error estimate, then the 3rd-order one (yseg - sum bh_j k_j).
        self.err.fill(0.0);
        accumulate(&mut self.err, &self.er, &self.k);
        let err5 = self.error_norm(&self.err);
        self.err.copy_from_slice(&self.yseg);
        let minus_bh = self.bh.map(|v| -v);
        accumulate(&mut self.err, &minus_bh, &self.k);
        let err3 = self.error_norm(&self.err);
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let err = h.abs() * err5 * (1.0 / (deno * n as f64)).sqrt();
        // max then min, not clamp: a non-finite trial stage makes `err` NaN, and the step must
        // then shrink by MIN_SCALE (clamp would keep the NaN).
        #[allow(clippy::manual_clamp)]
        let mut scale = (SAFETY * err.powf(-1.0 / ORDER))
            .max(MIN_SCALE)
            .min(MAX_SCALE);
        let accepted = err <= 1.0;
        if accepted {
            let t_new = self.t + h;
            f(t_new, &self.y_new, &mut self.dydt);
            self.t_prev = self.t;
            self.h_prev = h;
            self.t = t_new;
            std::mem::swap(&mut self.y_prev, &mut self.y);
            std::mem::swap(&mut self.y, &mut self.y_new);
            std::mem::swap(&mut self.k[0], &mut self.dydt);
            if self.rejected {
                self.rejected = false;
                scale = scale.min(1.0);
            }
        } else {
            self.rejected = true;
        }
        self.h *= scale;
        Ok(accepted)
    }

    /// `sum_i (e_i / (atol + rtol max(|y_i|, |y_new_i|)))^2`.
    fn error_norm(&self, e: &[f64]) -> f64 {
        let mut sum = 0.0;
        for ((ei, y), yn) in e.iter().zip(&self.y).zip(&self.y_new) {
            let sk = self.atol + self.rtol * max(y.abs(), yn.abs());
            let q = ei / sk;
            sum += q * q;
        }
        sum
    }
}
