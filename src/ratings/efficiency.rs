//! Efficiency forward (rotary to linear) and backward (back-driving) at an operating point
//! (issue 28 item 5), from the model's friction, beside the lead-angle formula
//! (docs/model.md A64).
//!
//! From the model: the steady running friction torque T_f(F, w) on the screw
//! (`optimise::surrogate::running_friction_torque`: the static load distribution, every body at
//! its kinematic speed, every bristle at its steady deflection) gives
//! `eta_f = F L / 2 pi / (F L / 2 pi + T_f(F, w))` and, with the screw turning backwards under
//! the same load, `eta_b = 1 - |T_f(F, -w)| / (F L / 2 pi)`: the screw back-drives where
//! eta_b > 0. The lead-angle formula of a screw with lead angle l and friction angle r',
//! `eta_f = tan l / tan(l + r')`, `eta_b = tan(l - r') / tan l`, is shown beside it with r'
//! the friction angle that gives the model's forward efficiency.

use crate::error::Result;
use crate::model::Model;
use crate::optimise::surrogate::running_friction_torque;

/// Efficiencies at one operating point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Efficiency {
    /// Axial load F (N).
    pub load_n: f64,
    /// Screw speed w (rad/s).
    pub speed_rad_s: f64,
    /// Forward efficiency from the model.
    pub forward: f64,
    /// Backward efficiency from the model (negative: the load cannot turn the screw).
    pub backward: f64,
    /// Lead angle l at the screw's pitch diameter (rad).
    pub lead_angle_rad: f64,
    /// Friction angle r' that gives the model's forward efficiency in the lead-angle formula
    /// (rad).
    pub friction_angle_rad: f64,
    /// tan(l - r') / tan l with that r'.
    pub lead_angle_backward: f64,
    /// Whether the load back-drives the screw (the model's eta_b > 0).
    pub back_drives: bool,
}

/// The lead-angle formula's forward efficiency tan l / tan(l + r').
pub fn lead_angle_forward(lead_angle_rad: f64, friction_angle_rad: f64) -> f64 {
    lead_angle_rad.tan() / (lead_angle_rad + friction_angle_rad).tan()
}

/// The lead-angle formula's backward efficiency tan(l - r') / tan l.
pub fn lead_angle_backward(lead_angle_rad: f64, friction_angle_rad: f64) -> f64 {
    (lead_angle_rad - friction_angle_rad).tan() / lead_angle_rad.tan()
}

/// The efficiencies of `model` under the axial load `load_n` (N, > 0) at the screw speed
/// `speed_rad_s` (rad/s, > 0); `lead_angle_rad` the lead angle at the screw's pitch diameter.
pub fn efficiency(
    model: &Model,
    load_n: f64,
    speed_rad_s: f64,
    lead_angle_rad: f64,
) -> Result<Efficiency> {
    let useful = load_n.abs() * model.lead_per_rad;
    let t_fwd = running_friction_torque(model, load_n, speed_rad_s)?.abs();
    let t_back = running_friction_torque(model, load_n, -speed_rad_s)?.abs();
    let forward = useful / (useful + t_fwd);
    let backward = 1.0 - t_back / useful;
    // tan(l + r') = tan l / eta_f.
    let friction_angle_rad = (lead_angle_rad.tan() / forward).atan() - lead_angle_rad;
    Ok(Efficiency {
        load_n,
        speed_rad_s,
        forward,
        backward,
        lead_angle_rad,
        friction_angle_rad,
        lead_angle_backward: lead_angle_backward(lead_angle_rad, friction_angle_rad),
        back_drives: backward > 0.0,
    })
}
