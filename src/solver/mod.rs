//! Time integration. [`OdeSystem`] is what an integrator needs; [`dopri5`] is the adaptive,
//! error-controlled explicit Dormand-Prince 5(4) method used by every analysis (chosen by
//! measurement, docs/solver.md); [`rosenbrock`] is the linearly implicit candidate it was
//! measured against.

pub mod dopri5;
pub mod rosenbrock;
#[cfg(test)]
pub(crate) mod testing;

use thiserror::Error;

/// A first-order ODE system dy/dt = f(t, y).
pub trait OdeSystem {
    /// Number of states.
    fn dim(&self) -> usize;
    /// Writes f(t, y) into `dy`.
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]);
    /// Name of state `i` for error messages.
    fn state_name(&self, i: usize) -> String {
        format!("y[{i}]")
    }
}

/// Why an integration stopped early.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolverError {
    /// The step size fell below its floor.
    #[error("integrator: step size {h:.3e} s fell below its floor at t = {t:.6e} s (largest error in state {state}); hint: the model is too stiff for the tolerances, check stiffness and damping values")]
    StepTooSmall {
        /// Simulated time (s).
        t: f64,
        /// Attempted step (s).
        h: f64,
        /// Name of the state with the largest error.
        state: String,
    },
    /// A state became NaN or infinite.
    #[error("integrator: state {state} became non-finite at t = {t:.6e} s; hint: check for unphysical parameters (zero masses, negative stiffness)")]
    NonFinite {
        /// Simulated time (s).
        t: f64,
        /// Name of the offending state.
        state: String,
    },
    /// The step limit was reached.
    #[error("integrator: limit of {steps} attempted steps reached at t = {t:.6e} s of {t_end:.6e} s; hint: raise the limit or shorten the run")]
    MaxSteps {
        /// Simulated time (s).
        t: f64,
        /// Requested end time (s).
        t_end: f64,
        /// Steps attempted (accepted plus rejected).
        steps: usize,
    },
    /// The run was asked to stop ([`crate::cancel`]).
    #[error("interrupted at t = {t:.6e} s")]
    Interrupted {
        /// Simulated time (s).
        t: f64,
    },
}

/// Integrator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance per state (state units).
    pub atol: Vec<f64>,
    /// Initial step (s); chosen automatically when `None`.
    pub h_init: Option<f64>,
    /// Step floor (s).
    pub h_min: f64,
    /// Step ceiling (s).
    pub h_max: f64,
    /// Step limit.
    pub max_steps: usize,
}

/// Work counters of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Jacobian evaluations (implicit methods).
    pub jacobians: usize,
}

/// One accepted step, for observers: values and slopes at both ends, so that a cubic Hermite
/// interpolant gives dense output.
#[derive(Debug)]
pub struct StepView<'a> {
    /// Start time (s).
    pub t0: f64,
    /// End time (s).
    pub t1: f64,
    /// State at t0.
    pub y0: &'a [f64],
    /// State at t1.
    pub y1: &'a [f64],
    /// Slope at t0.
    pub f0: &'a [f64],
    /// Slope at t1.
    pub f1: &'a [f64],
}

impl StepView<'_> {
    /// Cubic Hermite interpolation of state `i` at time `t` in [t0, t1].
    #[inline]
    pub fn interpolate(&self, i: usize, t: f64) -> f64 {
        let h = self.t1 - self.t0;
        let s = (t - self.t0) / h;
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        h00 * self.y0[i] + h10 * h * self.f0[i] + h01 * self.y1[i] + h11 * h * self.f1[i]
    }

    /// Interpolates the whole state at time `t` into `out`.
    pub fn interpolate_all(&self, t: f64, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.interpolate(i, t);
        }
    }
}

/// What the observer tells the integrator after each step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop now (successfully).
    Stop,
}

/// Weighted RMS norm of `err` with weights 1 / (atol_i + rtol max(|y0_i|, |y1_i|)); returns the
/// norm and the index of the largest component.
#[inline]
pub(crate) fn error_norm(
    err: &[f64],
    y0: &[f64],
    y1: &[f64],
    rtol: f64,
    atol: &[f64],
) -> (f64, usize) {
    let mut acc = 0.0;
    let mut worst = (0.0, 0);
    for i in 0..err.len() {
        let sc = atol[i] + rtol * y0[i].abs().max(y1[i].abs());
        let q = err[i] / sc;
        let q2 = q * q;
        if q2 > worst.0 {
            worst = (q2, i);
        }
        acc += q2;
    }
    ((acc / err.len() as f64).sqrt(), worst.1)
}

/// Hairer's starting-step heuristic (Solving ODEs I, II.4): 1 % of the ratio of the weighted
/// norms of y and f, clamped to the span, the step ceiling and ten times the step floor.
pub(crate) fn initial_step(y: &[f64], f: &[f64], opts: &Options, span: f64) -> f64 {
    let n = y.len() as f64;
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for i in 0..y.len() {
        let sc = opts.atol[i] + opts.rtol * y[i].abs();
        d0 += (y[i] / sc).powi(2);
        d1 += (f[i] / sc).powi(2);
    }
    let (d0, d1) = ((d0 / n).sqrt(), (d1 / n).sqrt());
    let h = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h.min(span).min(opts.h_max).max(opts.h_min * 10.0)
}
