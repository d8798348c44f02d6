//! Time scales of the configured physics, read off the linearisation at an operating point.
//! They set the run length of every time-domain analysis (step, friction, stiffness), so that a
//! heavy carriage, a small screw or a lightly damped mode gets the run its physics needs instead
//! of a constant that suits the default assembly only.
//!
//! An eigenvalue lambda of the linear model decays as exp(Re(lambda) t): its decay time is
//! tau = 1 / |Re(lambda)| = 1 / (zeta omega_n). Oscillatory modes (a complex pair) are the
//! mechanical ringing; real modes are relaxations (the LuGre bristles at steady sliding, whose
//! tau is the bristle time constant g / (k0 |v_SR|) behind the response-time law
//! 3 mu_c F_nk / (k0 v_SR)). Zero eigenvalues (invariants) never decay and are left out.

use super::modes::Modal;
use super::operating;
use crate::error::Result;
use crate::model::Model;

/// Longest decay time that counts as finite (s): a mode decaying slower than this is treated as
/// undamped, and runs stop at their work bound instead of waiting for it.
pub const MAX_DECAY_S: f64 = 10.0;

/// Modes with a damping ratio below this ring (oscillate visibly); the others relax.
pub const RINGING_ZETA: f64 = 0.9;

/// Time scales of one operating point (s).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Timescales {
    /// Slowest decay time 1 / (zeta omega_n) of the oscillatory modes (s), capped at
    /// [`MAX_DECAY_S`]: how long the mechanical ringing after a disturbance lasts.
    pub ringing_s: f64,
    /// Period of the lowest oscillatory mode (s).
    pub lowest_period_s: f64,
}

impl Timescales {
    /// The time scales of a modal table.
    pub fn of(modal: &Modal) -> Timescales {
        let two_pi = 2.0 * std::f64::consts::PI;
        // Near-degenerate relaxations (the N bristles) can come out of the eigen-solver as pairs
        // with a vanishing imaginary part; what rings is a mode clearly below critical damping.
        let rings = |m: &&super::modes::Mode| m.zeta < RINGING_ZETA;
        let oscillatory = modal.modes.iter().filter(rings);
        let decay = |m: &super::modes::Mode| {
            let rate = m.zeta * two_pi * m.f;
            if rate > 0.0 {
                (1.0 / rate).min(MAX_DECAY_S)
            } else {
                MAX_DECAY_S
            }
        };
        let ringing_s = oscillatory.clone().map(decay).fold(0.0, f64::max);
        let lowest_f = oscillatory.map(|m| m.f).fold(f64::INFINITY, f64::min);
        Timescales {
            ringing_s,
            lowest_period_s: if lowest_f.is_finite() {
                1.0 / lowest_f
            } else {
                f64::NAN
            },
        }
    }
}

/// Time scales with the screw held under `mean_n` (N): the set-up of the stiffness runs.
pub fn held(model: &Model, mean_n: f64) -> Result<Timescales> {
    Ok(Timescales::of(
        &operating::analyse_model(model, mean_n, 0.0)?.modal,
    ))
}

/// Time scales at steady sliding under `mean_n` (N) and screw speed `omega` (rad/s): the set-up
/// after a speed step (step and friction runs).
pub fn sliding(model: &Model, mean_n: f64, omega: f64) -> Result<Timescales> {
    Ok(Timescales::of(
        &operating::analyse_model(model, mean_n, omega)?.modal,
    ))
}
