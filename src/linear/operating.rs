//! The operating point of a linearisation: the static equilibrium under a mean axial load, with
//! the screw held or turning at steady sliding, and the linear model around it.

use super::jacobian::{self, Linearisation};
use super::modes::{self, Modal};
use super::{transfer, IN_FORCE, OUT_DEFORMATION};
use crate::error::Result;
use crate::model::Model;
use crate::params::Params;
use crate::statics::{self, Equilibrium};

/// Equilibrium, linear model and static stiffness at one operating point.
#[derive(Debug, Clone)]
pub struct OperatingPoint {
    /// Static equilibrium under the mean load with the screw held.
    pub equilibrium: Equilibrium,
    /// Linear model (at steady sliding when the speed is not zero).
    pub lin: Linearisation,
    /// Static stiffness dF_a/dx of the equilibrium solver (N/m).
    pub static_stiffness: f64,
}

/// The operating point under `mean_n` (N): screw held (`omega` = 0) or at steady sliding
/// (`omega` in rad/s).
pub fn at(model: &Model, mean_n: f64, omega: f64) -> Result<OperatingPoint> {
    let equilibrium = statics::solve(model, mean_n, 0.0)?;
    let static_stiffness = statics::static_stiffness(model, &equilibrium)?;
    let lin = if omega != 0.0 {
        let (y, theta_in) = statics::steady_sliding(model, mean_n, omega)?;
        jacobian::linearise(model, &y, theta_in, [mean_n, omega])
    } else {
        jacobian::linearise(model, &equilibrium.y, 0.0, [mean_n, 0.0])
    };
    Ok(OperatingPoint {
        equilibrium,
        lin,
        static_stiffness,
    })
}

/// Modal analysis and static stiffness at an operating point (the `linearise` command).
#[derive(Debug, Clone)]
pub struct LinearAnalysis {
    /// The operating point.
    pub point: OperatingPoint,
    /// Modes, zero eigenvalues and all eigenvalues.
    pub modal: Modal,
    /// Static compliance G(0) of x / F_a with the zero modes projected out (m/N).
    pub static_gain: f64,
}

impl LinearAnalysis {
    /// Static stiffness 1/G(0) of the linear model (N/m).
    pub fn static_stiffness(&self) -> f64 {
        1.0 / self.static_gain
    }
}

/// Linearises the model of `p` (error stream 0) at `mean_n` (N) and `omega` (rad/s) and
/// analyses its modes.
pub fn analyse(p: &Params, mean_n: f64, omega: f64) -> Result<LinearAnalysis> {
    analyse_model(&Model::new(p, 0), mean_n, omega)
}

/// [`analyse`] on a model already built.
pub fn analyse_model(model: &Model, mean_n: f64, omega: f64) -> Result<LinearAnalysis> {
    let point = at(model, mean_n, omega)?;
    let modal = modes::analyse(model, &point.lin)?;
    let static_gain = transfer::static_gain(&point.lin, OUT_DEFORMATION, IN_FORCE)?;
    Ok(LinearAnalysis {
        point,
        modal,
        static_gain,
    })
}
