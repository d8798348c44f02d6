//! Linearised against nonlinear dynamic stiffness on the same frequencies (the `compare`
//! command): 1/|G(j w)| of the screw-held linear model at the mean load beside the time-domain
//! first-harmonic stiffness under F_m + F0 sin(w t).

use super::default_options;
use super::stiffness::{self as st, StiffnessSetup};
use crate::error::Result;
use crate::linear::{operating, transfer, IN_FORCE, OUT_DEFORMATION};
use crate::model::Model;
use crate::params::Params;
use indicatif::ProgressBar;

/// Largest relative difference of k and phase difference (rad) at which the linearisation is
/// called valid at a frequency (`linear_valid`): 5 %, about the spread a design review reads
/// off a stiffness curve.
pub const LINEAR_VALIDITY: f64 = 0.05;

/// One frequency of the comparison.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ComparePoint {
    /// Frequency (Hz).
    pub f: f64,
    /// 1/|G(j w)| of x / F_a (N/m); `None` where there is no linear model (no thread touches at
    /// the mean load).
    pub k_linear: Option<f64>,
    /// F0 / |X1| of the nonlinear time run (N/m).
    pub k_nonlinear: f64,
    /// arg G(j w) (rad), `None` with `k_linear`.
    pub phase_linear: Option<f64>,
    /// arg(X1 / F1) of the time run (rad).
    pub phase_nonlinear: f64,
    /// Whether the time run reached its periodic steady state.
    pub converged: bool,
    /// k_nonlinear / k_linear - 1, `None` without a linear model.
    pub difference: Option<f64>,
    /// Whether the linearisation holds here: |difference| and the phase difference within
    /// [`LINEAR_VALIDITY`]; false without a linear model.
    pub linear_valid: bool,
}

/// The comparison and the states whose Jacobian stencil sat on a contact kink.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// One point per frequency, in the order given.
    pub points: Vec<ComparePoint>,
    /// Kinks of the linearisation.
    pub kinks: Vec<String>,
    /// Why there is no linear model, when there is none.
    pub linear_reason: Option<String>,
}

/// Compares the linearised and the nonlinear dynamic stiffness of `p` (error stream 0) at
/// `freqs` (Hz) under `amplitude_n` about `mean_n` (N). Where the mean load leaves every thread
/// out of contact (a clearance at zero mean) there is no linear model: the nonlinear points
/// are given with the linear ones `None` and the reason.
pub fn compare(
    p: &Params,
    freqs: &[f64],
    amplitude_n: f64,
    mean_n: f64,
    pb: Option<&ProgressBar>,
) -> Result<Comparison> {
    let model = Model::new(p, 0);
    let (op, linear_reason) = match operating::at(&model, mean_n, 0.0) {
        Ok(op) => (Some(op), None),
        Err(crate::error::Error::NoStiffness(why)) => (None, Some(why)),
        Err(e) => return Err(e),
    };
    let setup = StiffnessSetup {
        amplitude_n,
        mean_n,
        ..Default::default()
    };
    let setup = st::with_physics_bounds(&model, &setup)?;
    let nl = st::sweep(&model, freqs, &setup, &default_options(&model), pb)?;
    let points = nl
        .iter()
        .map(|q| {
            let g = op
                .as_ref()
                .map(|op| transfer::frequency_response(&op.lin, OUT_DEFORMATION, IN_FORCE, q.f));
            let k_linear = g.map(|g| 1.0 / g.norm());
            let phase_linear = g.map(|g| g.arg());
            let difference = k_linear.map(|k| q.k / k - 1.0);
            let linear_valid = match (difference, phase_linear) {
                (Some(d), Some(ph)) => {
                    d.abs() <= LINEAR_VALIDITY && (q.phase - ph).abs() <= LINEAR_VALIDITY
                }
                _ => false,
            };
            ComparePoint {
                f: q.f,
                k_linear,
                k_nonlinear: q.k,
                phase_linear,
                phase_nonlinear: q.phase,
                converged: q.converged,
                difference,
                linear_valid,
            }
        })
        .collect();
    Ok(Comparison {
        points,
        kinks: op.map(|o| o.lin.kinks).unwrap_or_default(),
        linear_reason,
    })
}
