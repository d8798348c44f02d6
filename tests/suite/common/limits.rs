//! The optimiser's formulation restated from docs/optimiser.md, independently of
//! src/optimise: which preloads and clearances the limits admit. Shared by tests/suite/optimise.rs and
//! tests/suite/oracles.rs.

use rollerscrew::optimise::limits::DesignLimits;
use rollerscrew::optimise::surrogate::Surrogates;
use rollerscrew::params::Params;

/// The formulation restated from docs/optimiser.md: is preload `p` (N) admissible?
pub fn preload_admissible(p: f64, s: &Surrogates, lim: &DesignLimits, prm: &Params) -> bool {
    let nn = (prm.rollers() * prm.threads()) as f64;
    let k_max = prm.k_screw.max(prm.k_nut);
    let torque = s.drag.t0 + s.drag.tau_p * p;
    let p_life = lim.dynamic_load_rating * (1e6 / lim.min_life).cbrt();
    let f_eq = s.load.equivalent;
    let peak = lim.mean_load.abs() + lim.load_amplitude;
    p > 0.0
        && torque <= lim.max_drag_torque
        && torque * lim.speed <= lim.max_drag_power
        && p <= lim.preload_ceiling_ratio * lim.dynamic_load_rating
        && f_eq <= p_life
        && p * heavier_half(f_eq / p) <= p_life
        && p >= nn * k_max * (lim.error_quantile * prm.inputs.sd).powf(1.5)
        && p >= lim.lift_off_margin * peak / 2f64.powf(1.5)
}

/// The heavier half x1 (in units of the preload) of a preloaded pair of Hertz contacts under
/// r = F / P: x1^(2/3) + x2^(2/3) = 2 and x1 - x2 = r, by bisection on x1 here; r itself from
/// the lift-off r = 2^(3/2) on.
pub fn heavier_half(r: f64) -> f64 {
    let r = r.abs();
    if r >= 2f64.powf(1.5) {
        return r;
    }
    let (mut lo, mut hi) = (r.max(1.0), 2f64.powf(1.5));
    for _ in 0..200 {
        let x1 = 0.5 * (lo + hi);
        if x1.powf(2.0 / 3.0) + (x1 - r).max(0.0).powf(2.0 / 3.0) < 2.0 {
            lo = x1;
        } else {
            hi = x1;
        }
    }
    0.5 * (lo + hi)
}

/// The formulation restated: is clearance `b` (m) admissible?
pub fn clearance_admissible(b: f64, s: &Surrogates, lim: &DesignLimits, prm: &Params) -> bool {
    let p_life = lim.dynamic_load_rating * (1e6 / lim.min_life).cbrt();
    b >= 0.0
        && b >= lim.min_clearance
        && b >= lim.error_quantile * prm.inputs.sd
        && 4.0 * b <= lim.max_lost_motion
        && s.drag.t0 <= lim.max_drag_torque
        && s.drag.t0 * lim.speed <= lim.max_drag_power
        && s.load.equivalent <= p_life
}
