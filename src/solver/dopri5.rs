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
    let mut k1 = vec![0.0; n];
    let mut k2 = vec![0.0; n];
    let mut k3 = vec![0.0; n];
    let mut k4 = vec![0.0; n];
    let mut k5 = vec![0.0; n];
    let mut k6 = vec![0.0; n];
    let mut k7 = vec![0.0; n];
    let mut yt = vec![0.0; n];
    let mut ynew = vec![0.0; n];
    let mut err = vec![0.0; n];
    let mut stats = Stats::default();
    let mut t = t0;
    sys.rhs(t, y, &mut k1);
    stats.rhs_evals += 1;
    let mut h = opts
        .h_init
        .unwrap_or_else(|| initial_step(y, &k1, opts, t_end - t0));
    let mut err_old: f64 = 1e-4;
    let mut rejected_last = false;
    while t < t_end {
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
            let (_, worst) = error_norm(&err, y, &ynew, opts.rtol, &opts.atol);
            return Err(SolverError::StepTooSmall {
                t,
                h,
                state: sys.state_name(worst),
            });
        }
        for i in 0..n {
            yt[i] = y[i] + h * A21 * k1[i];
        }
        sys.rhs(t + C2 * h, &yt, &mut k2);
        for i in 0..n {
            yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        sys.rhs(t + C3 * h, &yt, &mut k3);
        for i in 0..n {
            yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        sys.rhs(t + C4 * h, &yt, &mut k4);
        for i in 0..n {
            yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        sys.rhs(t + C5 * h, &yt, &mut k5);
        for i in 0..n {
            yt[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        let t_new = t + h;
        sys.rhs(t_new, &yt, &mut k6);
        for i in 0..n {
            ynew[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
        }
        sys.rhs(t_new, &ynew, &mut k7);
        stats.rhs_evals += 6;
        for i in 0..n {
            err[i] =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        let (en, _) = error_norm(&err, y, &ynew, opts.rtol, &opts.atol);
        if !en.is_finite() {
            let bad = ynew.iter().position(|v| !v.is_finite()).unwrap_or(0);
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
                y1: &ynew,
                f0: &k1,
                f1: &k7,
            });
            y.copy_from_slice(&ynew);
            std::mem::swap(&mut k1, &mut k7);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::testing::{check_order, smooth_problems, Integrator, Osc};

    #[test]
    fn harmonic_oscillator_with_tight_tolerance() {
        let opts = Options {
            rtol: 1e-10,
            atol: vec![1e-12; 2],
            h_init: None,
            h_min: 1e-14,
            h_max: 1.0,
            max_steps: 100_000,
        };
        let mut y = [1.0, 0.0];
        let t_end = 10.0;
        integrate(&Osc, 0.0, &mut y, t_end, &opts, |_| Control::Continue).unwrap();
        assert!((y[0] - t_end.cos()).abs() < 1e-8);
        assert!((y[1] + t_end.sin()).abs() < 1e-8);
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
