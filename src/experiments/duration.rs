//! Run lengths and work bounds of the time-domain analyses, from the configured physics
//! ([`crate::linear::timescales`]): no analysis integrates for a constant that only suits the
//! default assembly. Each rule names the time scale it follows and why.

use crate::linear::timescales::Timescales;

/// A step run lasts twice the ramp plus this many ringing decay times of the steady-sliding
/// operating point: exp(-10) of the initial ringing is left over the second half, where the
/// steady mean velocity is taken.
pub const STEP_DECAYS: f64 = 20.0;

/// The zoom of a step run shows this many periods of the lowest oscillatory mode: the rise
/// and the first swings.
pub const STEP_ZOOM_PERIODS: f64 = 3.0;

/// A friction run must also outlast the mechanical ringing: it entering a 5 % band takes
/// ln(20) = 3 decay times.
pub const BAND_DECAYS: f64 = 3.0;

/// The zoom of a friction run covers this many ringing decay times (the start-up transient),
/// at most the whole run.
pub const FRICTION_ZOOM_DECAYS: f64 = 25.0;

/// A stiffness point may integrate this many ringing decay times of the held-screw operating
/// point before it is reported at its cycle limit: the first harmonic settles to 1e-3 after
/// ln(1e3) = 6.9 decay times; twice that is the bound.
pub const STIFFNESS_DECAYS: f64 = 14.0;

/// Cycles a stiffness point always has beyond its decay bound (the convergence test compares
/// whole cycles).
pub const STIFFNESS_SPARE_CYCLES: usize = 10;

/// Cycles over which the first harmonic of a stiffness point whose load cycle crosses a gap
/// must stay within its tolerance before the point counts as steady: one ringing decay time
/// `ringing_s` (s) at `f_hz` (Hz), at least one cycle-to-cycle change. Two consecutive cycles
/// alone pass at the turning points of a beating transient (the ringing of the nut mode
/// against the forcing near resonance) and where the response wanders without settling (the
/// vibro-impact response above the first axial mode): measured at 3257 Hz across the
/// default 0.02 mm play, two cycles agreeing to 1e-3 stopped at k = 72.3 N/um while the run
/// went on between 71.8 and 75.7 N/um for 4000 cycles (docs/model.md A39).
pub fn settle_window(f_hz: f64, ringing_s: f64) -> usize {
    let w = (f_hz * ringing_s).ceil();
    if w.is_finite() && w >= 1.0 {
        w as usize
    } else {
        1
    }
}

/// Simulated time of a step run (s): twice `ramp_s` (so the ramp ends in the first half) plus
/// [`STEP_DECAYS`] ringing decay times.
pub fn step_t_end(ts: &Timescales, ramp_s: f64) -> f64 {
    2.0 * ramp_s + STEP_DECAYS * ts.ringing_s
}

/// Zoom window of a step run (s).
pub fn step_zoom(ts: &Timescales, t_end: f64) -> f64 {
    (STEP_ZOOM_PERIODS * ts.lowest_period_s).min(t_end)
}

/// Simulated time of a friction run (s): `horizon` times the longer of the bristle response
/// time `predicted_s` (3 mu_c F_nk / (k0 v_SR)) and the ringing's entry into the band.
pub fn friction_t_end(ts: &Timescales, predicted_s: f64, horizon: f64) -> f64 {
    horizon.max(3.0) * predicted_s.max(BAND_DECAYS * ts.ringing_s)
}

/// Zoom window of a friction run (s).
pub fn friction_zoom(ts: &Timescales, t_end: f64) -> f64 {
    (FRICTION_ZOOM_DECAYS * ts.ringing_s).min(t_end)
}

/// Cycle limit of a stiffness point at `f_hz` whose ringing decays in `ringing_s` (s).
pub fn stiffness_cycles(f_hz: f64, ringing_s: f64, min_cycles: usize) -> usize {
    let decay = (STIFFNESS_DECAYS * f_hz * ringing_s).ceil();
    min_cycles + STIFFNESS_SPARE_CYCLES + if decay.is_finite() { decay as usize } else { 0 }
}
