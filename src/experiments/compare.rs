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

/// One frequency of the comparison.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ComparePoint {
    /// Frequency (Hz).
    pub f: f64,
    /// 1/|G(j w)| of x / F_a (N/m).
    pub k_linear: f64,
    /// F0 / |X1| of the nonlinear time run (N/m).
    pub k_nonlinear: f64,
    /// arg G(j w) (rad).
    pub phase_linear: f64,
    /// arg(X1 / F1) of the time run (rad).
    pub phase_nonlinear: f64,
    /// Whether the time run reached its periodic steady state.
    pub converged: bool,
}

/// The comparison and the states whose Jacobian stencil sat on a contact kink.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// One point per frequency, in the order given.
    pub points: Vec<ComparePoint>,
    /// Kinks of the linearisation.
    pub kinks: Vec<String>,
}

/// Compares at `freqs` (Hz) under `amplitude_n` (N) about `mean_n` (N).
pub fn compare(
    p: &Params,
    freqs: &[f64],
    amplitude_n: f64,
    mean_n: f64,
    pb: Option<&ProgressBar>,
) -> Result<Comparison> {
    let model = Model::new(p, 0);
    let op = operating::at(&model, mean_n, 0.0)?;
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
            let g = transfer::frequency_response(&op.lin, OUT_DEFORMATION, IN_FORCE, q.f);
            ComparePoint {
                f: q.f,
                k_linear: 1.0 / g.norm(),
                k_nonlinear: q.k,
                phase_linear: g.arg(),
                phase_nonlinear: q.phase,
                converged: q.converged,
            }
        })
        .collect();
    Ok(Comparison {
        points,
        kinks: op.lin.kinks,
    })
}
