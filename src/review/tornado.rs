//! Sensitivity study (tornado chart): each parameter the paper does not give, varied up and
//! down with everything derived from it recomputed.

use super::results::{Metrics, Tornado, TornadoRow};
use super::settings::Settings;
use super::studies::{modal_study, resolve, tick};
use crate::error::{Error, Result};
use crate::experiments::default_options;
use crate::experiments::stiffness::{self as st, StiffnessSetup};
use crate::model::Model;
use crate::params::Params;
use indicatif::ProgressBar;
use rayon::prelude::*;

/// Parameters the paper does not give, varied in the tornado chart.
/// `load_mass` (the carriage on the nut, which sets the first axial mode of a loaded actuator) is
/// varied too; a parameter whose value is zero is left out (a relative change keeps it zero) and
/// named in [`Tornado::not_varied`].
pub const TORNADO_PARAMETERS: [&str; 10] = [
    "mass_nut",
    "mass_roller",
    "mass_screw_axial",
    "inertia_screw_eq",
    "damping_ratio",
    "mu_r",
    "screw_length",
    "k_contact_screw",
    "k_contact_nut",
    "load_mass",
];

/// The base inputs with one parameter scaled by `factor`; derived overrides that depend on it
/// are cleared so that they are recomputed.
pub fn vary(p: &Params, parameter: &str, factor: f64) -> Result<Params> {
    // Start from the inputs as given, so that everything derived from the varied parameter
    // (inertias, dampers at the held damping ratio, stiffnesses) is recomputed and the user's
    // own overrides are kept.
    let mut i = p.given.clone();
    match parameter {
        "mass_nut" => i.mass_nut = Some(p.inputs.mass_nut.unwrap_or(f64::NAN) * factor),
        "mass_roller" => i.mass_roller = Some(p.m_roller * factor),
        "mass_screw_axial" => i.mass_screw_axial = Some(p.m_screw * factor),
        "inertia_screw_eq" => i.inertia_screw_eq = Some(p.j_eq * factor),
        "k_contact_screw" => i.k_contact_screw = Some(p.k_screw * factor),
        "k_contact_nut" => i.k_contact_nut = Some(p.k_nut * factor),
        "mu_r" => i.mu_r *= factor,
        "damping_ratio" => i.damping_ratio *= factor,
        "screw_length" => i.screw_length *= factor,
        "load_mass" => i.load_mass *= factor,
        other => {
            return Err(Error::bad(
                "report",
                format!("no tornado parameter `{other}`"),
            ))
        }
    }
    resolve(i)
}

/// Resolved value of a tornado parameter.
pub fn parameter_value(p: &Params, parameter: &str) -> f64 {
    let i = &p.inputs;
    match parameter {
        "mass_nut" => i.mass_nut.unwrap_or(f64::NAN),
        "mass_roller" => p.m_roller,
        "mass_screw_axial" => p.m_screw,
        "inertia_screw_eq" => p.j_eq,
        "k_contact_screw" => p.k_screw,
        "k_contact_nut" => p.k_nut,
        "mu_r" => i.mu_r,
        "damping_ratio" => i.damping_ratio,
        "screw_length" => i.screw_length,
        "load_mass" => i.load_mass,
        _ => f64::NAN,
    }
}

/// The tornado's three metrics of one parameter set: static stiffness and first axial mode at
/// the operating load, nonlinear dynamic stiffness at `tornado_hz` under the operating point's
/// load cycle.
pub fn metrics(p: &Params, s: &Settings) -> Result<Metrics> {
    let m = modal_study(p, s.operating_load)?;
    let model = Model::new(p, 0);
    // The operating point's load cycle (the paper's experiment-4 load in the paper's own
    // settings, which have none).
    let (amplitude_n, mean_n) = s
        .operating
        .as_ref()
        .map_or((s.amplitude, 0.0), |o| (o.load_amplitude, o.mean_load));
    let setup = StiffnessSetup {
        amplitude_n,
        mean_n,
        ..Default::default()
    };
    let setup = st::with_physics_bounds(&model, &setup)?;
    let pt = st::point(&model, s.tornado_hz, &setup, &default_options(&model))?;
    Ok(Metrics {
        static_stiffness: m.static_stiffness_equilibrium,
        first_axial_f: m.first_axial.map_or(f64::NAN, |i| m.modal.modes[i].f),
        k_dyn: pt.k,
    })
}

/// The tornado parameters of `p` that are varied and those left out (zero: a relative change
/// keeps them zero), each in [`TORNADO_PARAMETERS`] order.
pub fn varied_parameters(p: &Params) -> (Vec<&'static str>, Vec<&'static str>) {
    TORNADO_PARAMETERS
        .iter()
        .partition(|&&name| parameter_value(p, name) != 0.0)
}

pub(super) fn tornado(p: &Params, s: &Settings, pb: &ProgressBar) -> Result<Tornado> {
    let (varied, zero) = varied_parameters(p);
    let mut jobs: Vec<(Option<&'static str>, f64)> = vec![(None, 1.0)];
    for &name in varied.iter() {
        jobs.push((Some(name), 1.0 - s.tornado_factor));
        jobs.push((Some(name), 1.0 + s.tornado_factor));
    }
    let out: Vec<Metrics> = jobs
        .par_iter()
        .map(|&(name, factor)| {
            let q = match name {
                Some(n) => vary(p, n, factor)?,
                None => p.clone(),
            };
            let m = metrics(&q, s);
            tick(pb, "sensitivity");
            m
        })
        .collect::<Result<_>>()?;
    let rows = varied
        .iter()
        .enumerate()
        .map(|(i, &name)| TornadoRow {
            parameter: name,
            base_value: parameter_value(p, name),
            minus: out[1 + 2 * i],
            plus: out[2 + 2 * i],
        })
        .collect();
    Ok(Tornado {
        factor: s.tornado_factor,
        load: s.operating_load,
        f_hz: s.tornado_hz,
        base: out[0],
        rows,
        not_varied: zero
            .into_iter()
            .map(|name| {
                (
                    name,
                    "it is zero: a relative change keeps it zero".to_string(),
                )
            })
            .collect(),
        not_available: None,
    })
}
