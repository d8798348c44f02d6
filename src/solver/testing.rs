//! Test problems with known solutions and the fixed-step convergence-order measurement shared
//! by the integrators' tests.

use super::{Control, OdeSystem, Options, Stats, StepView};

/// y'' = -y as a first-order system; y = (cos t, -sin t).
pub struct Osc;
impl OdeSystem for Osc {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }
}

/// y' = -y + sin t, y(0) = 1; y = 1.5 e^-t + (sin t - cos t) / 2. Non-autonomous.
pub struct Forced;
impl OdeSystem for Forced {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -y[0] + t.sin();
    }
}

/// An observer passed to an integrator under test.
pub type Observer<'a> = &'a mut dyn FnMut(&StepView) -> Control;
/// An integrator under test: (system, state, end time, options, observer) -> work counters.
pub type Integrator = dyn Fn(&dyn OdeSystem, &mut [f64], f64, &Options, Observer) -> Stats;
/// A test problem: name, system, exact solution y(t) (y(0) is the initial value), end time.
pub type Problem = (&'static str, Box<dyn OdeSystem>, fn(f64) -> Vec<f64>, f64);

/// The smooth problems every method is checked on: [`Osc`] and [`Forced`] on [0, 2].
pub fn smooth_problems() -> Vec<Problem> {
    vec![
        (
            "oscillator",
            Box::new(Osc),
            |t| vec![t.cos(), -t.sin()],
            2.0,
        ),
        (
            "forced",
            Box::new(Forced),
            |t| vec![1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos())],
            2.0,
        ),
    ]
}

/// Error-controlled options for the test problems: `rtol`, `atol` on each of `n` states, steps
/// up to 1, at most `max_steps`.
pub fn adaptive(rtol: f64, atol: f64, n: usize, max_steps: usize) -> Options {
    Options {
        rtol,
        atol: vec![atol; n],
        h_init: None,
        h_min: 1e-14,
        h_max: 1.0,
        max_steps,
    }
}

/// Least-squares slope of the points (log h, log error): the observed order of convergence.
pub fn log_slope(pts: &[(f64, f64)]) -> f64 {
    let m = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / m, sy / m);
    let num: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let den: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    num / den
}

/// Options that force fixed steps `h`: a huge rtol accepts every step, h_init = h_max = h.
pub fn fixed_step(h: f64, n: usize) -> Options {
    Options {
        rtol: 1e10,
        atol: vec![1.0; n],
        h_init: Some(h),
        h_min: 0.0,
        h_max: h,
        max_steps: 10_000_000,
    }
}

/// Least-squares slope of log(error) against log(h) with fixed steps `hs`, the error being
/// the largest deviation from the exact solution over all step ends; and the errors. Asserts
/// that every step was accepted and that exactly t_end / h steps were taken.
pub fn observed_order(
    integ: &Integrator,
    (_, sys, exact, t_end): &Problem,
    hs: &[f64],
) -> (f64, Vec<f64>) {
    let mut pts = Vec::new();
    let mut errs = Vec::new();
    for &h in hs {
        let mut y = exact(0.0);
        let mut e: f64 = 0.0;
        let mut obs = |s: &StepView| {
            let ex = exact(s.t1);
            e =
                s.y1.iter()
                    .zip(&ex)
                    .map(|(a, b)| (a - b).abs())
                    .fold(e, f64::max);
            Control::Continue
        };
        let opts = fixed_step(h, y.len());
        let stats = integ(&**sys, &mut y, *t_end, &opts, &mut obs);
        assert_eq!(stats.rejected, 0);
        assert_eq!(
            stats.steps,
            (t_end / h).round() as usize,
            "fixed steps at h = {h}"
        );
        pts.push((h.ln(), e.ln()));
        errs.push(e);
    }
    (log_slope(&pts), errs)
}

/// Asserts that `integ` shows order `order` (within 0.3) on every problem of `problems`.
pub fn check_order(
    integ: &Integrator,
    label: &str,
    order: f64,
    hs: &[f64],
    problems: Vec<Problem>,
) {
    for prob in problems {
        let (p, errs) = observed_order(integ, &prob, hs);
        let errs: Vec<String> = errs.iter().map(|v| format!("{v:.3e}")).collect();
        eprintln!(
            "{label} on {}: observed order {p:.3}, errors {}",
            prob.0,
            errs.join(" ")
        );
        assert!(
            (p - order).abs() < 0.3,
            "{label} on {}: observed order {p:.3}, expected {order}",
            prob.0
        );
    }
}
