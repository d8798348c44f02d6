//! The paper's numerical experiments as analyses over the model.

pub mod compare;
pub mod duration;
pub mod errors;
pub mod friction;
pub mod step;
pub mod stiffness;

use crate::model::{state, Model};
use crate::solver::Options;

/// Integrator options for `model`: relative tolerance `rtol` and absolute tolerances scaled
/// from an axial displacement tolerance `tol_x_m` (m) and a velocity tolerance `tol_v` (m/s),
/// converted through the lead for the rotational states and the masses for momenta.
pub fn integrator_options(model: &Model, rtol: f64, tol_x_m: f64, tol_v: f64) -> Options {
    let n = model.dim();
    let mut atol = vec![tol_x_m; n];
    let lpr = model.lead_per_rad;
    atol[state::PHI] = tol_x_m / lpr;
    atol[state::P_S] = model.rotation.j_eq * tol_v / lpr;
    atol[state::P_AS] = model.axial.m_s * tol_v;
    atol[state::P_N] = model.axial.m_n * tol_v;
    for k in 0..model.rollers {
        atol[state::p_r(k)] = model.m_r * tol_v;
        atol[state::beta(k)] = 1e3 * tol_x_m;
    }
    Options {
        rtol,
        atol,
        h_init: None,
        h_min: 1e-13,
        h_max: 1e-4,
        max_steps: 20_000_000,
    }
}

/// Default integrator options of the analyses.
pub fn default_options(model: &Model) -> Options {
    integrator_options(model, 1e-6, 1e-10, 1e-6)
}
