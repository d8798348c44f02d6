//! Dormand-Prince 5(4) with FSAL, a PI step-size controller (Hairer, Norsett & Wanner, Solving
//! ODEs I, II.4) and cubic Hermite dense output through [`StepView`]. Allocation-free after set-up.

use super::{error_norm, initial_step, Control, OdeSystem, Options, SolverError, Stats, StepView};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;
const ALPHA: f64 = 0.2 - 0.75 * BETA;

/// Integrates `sys` from `t0` to `t_end`, updating `y` in place; `observe` sees every accepted
/// step and may stop the run early.
pub fn integrate<S: OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    opts: &Options,
    observe: impl FnMut(&StepView) -> Control,
) -> Result<Stats, SolverError> {
    integrate_resumable(sys, t0, y, t_end, opts, observe).map(|(stats, _)| stats)
}

/// Stage vectors of one step, allocated once.
struct Work {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
    yt: Vec<f64>,
    ynew: Vec<f64>,
}

impl Work {
    fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Work {
            k1: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            k5: z(),
            k6: z(),
            k7: z(),
            yt: z(),
            ynew: z(),
        }
    }

    /// One step of size `h` from (`t`, `y`) with k1 = f(t, y) already in place: fills k2..k7
    /// and the fifth-order solution `ynew` (six RHS evaluations; k7 = f(t + h, ynew), FSAL).
    fn step<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, h: f64, y: &[f64]) {
        let n = y.len();
        let Work {
            k1,
            k2,
            k3,
            k4,
            k5,
            k6,
            k7,
            yt,
            ynew,
        } = self;
        for i in 0..n {
            yt[i] = y[i] + h * A21 * k1[i];
        }
        sys.rhs(t + C2 * h, yt, k2);
        for i in 0..n {
            yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        sys.rhs(t + C3 * h, yt, k3);
        for i in 0..n {
            yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        sys.rhs(t + C4 * h, yt, k4);
        for i in 0..n {
            yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        sys.rhs(t + C5 * h, yt, k5);
        for i in 0..n {
            yt[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        sys.rhs(t + h, yt, k6);
        for i in 0..n {
            ynew[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
        }
        sys.rhs(t + h, ynew, k7);
    }
}

/// As [`integrate`], and also returns the step (s) the controller proposes after the last
/// accepted one, not shortened to land on `t_end`: passed back as `h_init`, the next call over
/// a following interval goes on with the same sub-step (co-simulation, `crate::fmu`).
pub fn integrate_resumable<S: OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    opts: &Options,
    mut observe: impl FnMut(&StepView) -> Control,
) -> Result<(Stats, f64), SolverError> {
    let n = y.len();
    let mut w = Work::new(n);
    let mut err = vec![0.0; n];
    let mut stats = Stats::default();
    let mut t = t0;
    sys.rhs(t, y, &mut w.k1);
    stats.rhs_evals += 1;
    let mut h = opts
        .h_init
        .unwrap_or_else(|| initial_step(y, &w.k1, opts, t_end - t0));
    let mut err_old: f64 = 1e-4;
    let mut rejected_last = false;
    while t < t_end {
        if crate::cancel::requested() {
            return Err(SolverError::Interrupted { t });
        }
        if stats.steps + stats.rejected >= opts.max_steps {
            return Err(SolverError::MaxSteps {
                t,
                t_end,
                steps: stats.steps + stats.rejected,
            });
        }
        let h_wanted = h.min(opts.h_max);
        h = h_wanted.min(t_end - t);
        let clipped = h < h_wanted;
        if h < opts.h_min && t_end - t > opts.h_min {
            let (_, worst) = error_norm(&err, y, &w.ynew, opts.rtol, &opts.atol);
            return Err(SolverError::StepTooSmall {
                t,
                h,
                state: sys.state_name(worst),
            });
        }
        let t_new = t + h;
        w.step(sys, t, h, y);
        stats.rhs_evals += 6;
        for (i, e) in err.iter_mut().enumerate() {
            *e = h
                * (E1 * w.k1[i]
                    + E3 * w.k3[i]
                    + E4 * w.k4[i]
                    + E5 * w.k5[i]
                    + E6 * w.k6[i]
                    + E7 * w.k7[i]);
        }
        let (en, _) = error_norm(&err, y, &w.ynew, opts.rtol, &opts.atol);
        if !en.is_finite() {
            let bad = w.ynew.iter().position(|v| !v.is_finite()).unwrap_or(0);
            if h <= opts.h_min {
                return Err(SolverError::NonFinite {
                    t,
                    state: sys.state_name(bad),
                });
            }
            h *= FAC_MIN;
            stats.rejected += 1;
            rejected_last = true;
            continue;
        }
        if en <= 1.0 {
            let en = en.max(1e-10);
            let mut fac = SAFETY * en.powf(-ALPHA) * err_old.powf(BETA);
            fac = fac.clamp(FAC_MIN, if rejected_last { 1.0 } else { FAC_MAX });
            err_old = en;
            stats.steps += 1;
            let ctl = observe(&StepView {
                t0: t,
                t1: t_new,
                y0: y,
                y1: &w.ynew,
                f0: &w.k1,
                f1: &w.k7,
            });
            y.copy_from_slice(&w.ynew);
            std::mem::swap(&mut w.k1, &mut w.k7);
            t = t_new;
            // A step shortened to land on t_end says nothing against the controller's proposal.
            h = if clipped {
                h_wanted.max(h * fac)
            } else {
                h * fac
            };
            rejected_last = false;
            if ctl == Control::Stop {
                break;
            }
        } else {
            let fac = (SAFETY * en.powf(-ALPHA)).max(FAC_MIN);
            h *= fac;
            stats.rejected += 1;
            rejected_last = true;
        }
    }
    Ok((stats, h))
}

/// Integrates `sys` over a given mesh of times `mesh` (t_0 < t_1 < ... , at least two), with
/// the fifth-order solution and no error control, updating `y` (the state at t_0) in place.
/// With the mesh fixed, the end state is a smooth function of the start state and of the
/// system's parameters wherever the right-hand side is, which the adaptive integrator's
/// accept/reject decisions are not: shooting's period map (`crate::hb::shooting`) uses it.
/// Returns the RHS evaluations made; a non-finite state is an error.
pub fn integrate_mesh<S: OdeSystem + ?Sized>(
    sys: &S,
    y: &mut [f64],
    mesh: &[f64],
) -> Result<usize, SolverError> {
    let n = y.len();
    let mut w = Work::new(n);
    let Some(&t0) = mesh.first() else {
        return Ok(0);
    };
    sys.rhs(t0, y, &mut w.k1);
    let mut evals = 1;
    for pair in mesh.windows(2) {
        let (t, h) = (pair[0], pair[1] - pair[0]);
        if crate::cancel::requested() {
            return Err(SolverError::Interrupted { t });
        }
        w.step(sys, t, h, y);
        evals += 6;
        if let Some(bad) = w.ynew.iter().position(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite {
                t,
                state: sys.state_name(bad),
            });
        }
        y.copy_from_slice(&w.ynew);
        std::mem::swap(&mut w.k1, &mut w.k7);
    }
    Ok(evals)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::testing::{
        adaptive, check_order, log_slope, smooth_problems, Integrator, Osc,
    };

    #[test]
    fn harmonic_oscillator_with_tight_tolerance() {
        let opts = adaptive(1e-10, 1e-12, 2, 100_000);
        let mut y = [1.0, 0.0];
        let t_end = 10.0;
        integrate(&Osc, 0.0, &mut y, t_end, &opts, |_| Control::Continue).unwrap();
        assert!((y[0] - t_end.cos()).abs() < 1e-8);
        assert!((y[1] + t_end.sin()).abs() < 1e-8);
    }

    /// On a uniform mesh the end error against the exact solution falls as h^5 (fitted slope
    /// within 0.3 of 5, h = 1/8 .. 1/64), on every smooth test problem.
    #[test]
    fn mesh_integration_is_fifth_order() {
        for (name, sys, exact, t_end) in smooth_problems() {
            let mut pts = Vec::new();
            for h in [1.0 / 8.0, 1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0] {
                let n = (t_end / h).round() as usize;
                let mesh: Vec<f64> = (0..=n).map(|k| k as f64 * t_end / n as f64).collect();
                let mut y = exact(0.0);
                integrate_mesh(&*sys, &mut y, &mesh).unwrap();
                let e = y
                    .iter()
                    .zip(exact(t_end))
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                pts.push((h.ln(), e.ln()));
            }
            let slope = log_slope(&pts);
            assert!((slope - 5.0).abs() < 0.3, "{name}: order {slope}");
        }
    }

    /// On the mesh of an adaptive run's accepted steps the mesh integration repeats that run:
    /// the same stages, so the same end state to rounding.
    #[test]
    fn mesh_integration_repeats_the_adaptive_run() {
        let opts = adaptive(1e-8, 1e-10, 2, 100_000);
        let mut y = [1.0, 0.0];
        let mut mesh = vec![0.0];
        integrate(&Osc, 0.0, &mut y, 7.0, &opts, |sv| {
            mesh.push(sv.t1);
            Control::Continue
        })
        .unwrap();
        let mut z = [1.0, 0.0];
        integrate_mesh(&Osc, &mut z, &mesh).unwrap();
        assert!(mesh.len() > 20);
        for (a, b) in y.iter().zip(&z) {
            assert!((a - b).abs() <= 1e-14, "{a} against {b}");
        }
    }

    /// Fixed steps h (every step accepted: huge rtol, h_init = h_max = h): the largest error
    /// over the step ends against the exact solution on [0, 2], for h = 1/8 .. 1/64, fits order 5.
    #[test]
    fn convergence_order_is_5_with_fixed_steps() {
        let integ: Box<Integrator> =
            Box::new(|sys, y, t_end, o, obs| integrate(sys, 0.0, y, t_end, o, obs).unwrap());
        let hs = [1.0 / 8.0, 1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0];
        check_order(&*integ, "dopri5", 5.0, &hs, smooth_problems());
    }
}
