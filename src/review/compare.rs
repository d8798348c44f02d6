//! Two (or more) designs side by side (`report --compare A.toml B.toml`, issue 26 item 9):
//! each screw at its own operating point (A56), on common axes: the static stiffness and first
//! mode, the lift-off load and life, the load-deflection curve from the unloaded assembly, the
//! linearised dynamic stiffness and the nonlinear band stiffness at the same frequencies.

use crate::error::Result;
use crate::experiments::default_options;
use crate::experiments::stiffness::{self as st, StiffnessSetup};
use crate::linear::{operating as lin_op, transfer, IN_FORCE, OUT_DEFORMATION};
use crate::model::Model;
use crate::network::{self, life};
use crate::optimise::operating::{self, OperatingPoint};
use crate::params::Params;
use rayon::prelude::*;

/// Points of each load-deflection curve (0 to the larger peak load).
pub const LOAD_POINTS: usize = 21;
/// Points of each linearised stiffness curve.
pub const LINEAR_POINTS: usize = 120;
/// Nonlinear band frequencies (log-spaced over the union of the bands).
pub const BAND_POINTS: usize = 6;

/// A nonlinear band point: (k in N/m, converged), or why the run failed.
pub type BandPoint = std::result::Result<(f64, bool), String>;

/// One design of the comparison.
#[derive(Debug, Clone)]
pub struct DesignSummary {
    /// Name (the config file's stem).
    pub name: String,
    /// The resolved parameters.
    pub params: Params,
    /// Its operating point (A56), with the first mode at the peak load (`first_mode`).
    pub operating: OperatingPoint,
    /// Static stiffness dF/dx at the peak load of the operating point (N/m).
    pub static_stiffness: f64,
    /// External load at which a preload is lost (N), `None` without a preload.
    pub lift_off_n: Option<f64>,
    /// Dynamic load rating C_a of the design limits (N).
    pub dynamic_load_rating: f64,
    /// System L10 life at the peak load for C_a (rev), or why it is missing.
    pub life_rev: std::result::Result<f64, String>,
    /// Load-deflection curve (N, m from the unloaded assembly), on the common load axis.
    pub load_deflection: Vec<(f64, std::result::Result<f64, String>)>,
    /// Linearised dynamic stiffness 1/|G| at the peak load (Hz, N/m) on the common axis, or
    /// why there is none.
    pub linear: std::result::Result<Vec<(f64, f64)>, String>,
    /// Nonlinear dynamic stiffness under the operating load cycle at the common band
    /// frequencies (Hz, k in N/m, converged), a failed point with its reason.
    pub band: Vec<(f64, BandPoint)>,
}

/// The comparison: the designs and their common axes.
#[derive(Debug, Clone)]
pub struct DesignComparison {
    /// One per design, in the order given.
    pub designs: Vec<DesignSummary>,
    /// Common load axis (N).
    pub loads_n: Vec<f64>,
    /// Common frequency axis of the linear curves (Hz).
    pub linear_f_hz: Vec<f64>,
    /// Common band frequencies of the nonlinear points (Hz).
    pub band_f_hz: Vec<f64>,
}

/// Compares the designs `designs` (name, parameters), each at its operating point.
pub fn compare(designs: &[(String, Params)]) -> Result<DesignComparison> {
    let ops: Vec<OperatingPoint> = designs
        .iter()
        .map(|(_, p)| operating::resolve(p))
        .collect::<Result<_>>()?;
    let peak = ops.iter().map(|o| o.peak_load()).fold(0.0, f64::max);
    let loads_n: Vec<f64> = (0..LOAD_POINTS)
        .map(|j| peak * j as f64 / (LOAD_POINTS - 1) as f64)
        .collect();
    let band_lo = ops.iter().map(|o| o.band_low).fold(f64::INFINITY, f64::min);
    let band_hi = ops.iter().map(|o| o.band_high).fold(0.0, f64::max);
    let band_f_hz = st::log_range(band_lo, band_hi, BAND_POINTS);
    // The linear curves from a decade below the band to twice the highest first mode.
    let f_top = ops
        .iter()
        .filter_map(|o| o.first_mode)
        .fold(band_hi, f64::max);
    let linear_f_hz = st::log_range(band_lo / 10.0, 2.0 * f_top, LINEAR_POINTS);
    let out = designs
        .par_iter()
        .zip(ops.par_iter())
        .map(|((name, p), op)| design(name, p, op, &loads_n, &linear_f_hz, &band_f_hz))
        .collect::<Result<Vec<_>>>()?;
    Ok(DesignComparison {
        designs: out,
        loads_n,
        linear_f_hz,
        band_f_hz,
    })
}

fn design(
    name: &str,
    p: &Params,
    op: &OperatingPoint,
    loads_n: &[f64],
    linear_f_hz: &[f64],
    band_f_hz: &[f64],
) -> Result<DesignSummary> {
    let model = Model::new(p, 0);
    let peak = op.peak_load();
    let at_peak = lin_op::at(&model, peak, 0.0);
    // The configured model's (the report's design summary's), the network's where the
    // linear model has no equilibrium.
    let static_stiffness = match &at_peak {
        Ok(a) => a.static_stiffness,
        Err(_) => network::loads(p, peak)?.static_stiffness,
    };
    let linear = at_peak
        .as_ref()
        .map(|a| {
            linear_f_hz
                .iter()
                .map(|&f| {
                    let g = transfer::frequency_response(&a.lin, OUT_DEFORMATION, IN_FORCE, f);
                    (f, 1.0 / g.norm())
                })
                .collect()
        })
        .map_err(|e| e.to_string());
    let c_a = op.limits(p).dynamic_load_rating;
    let life_rev = life::life(p, peak, c_a).map_err(|e| e.to_string());
    let lift_off_n = life::lift_off(p)?;
    let load_deflection = loads_n
        .par_iter()
        .map(|&f| {
            (
                f,
                network::loads(p, f)
                    .map(|l| l.displacement)
                    .map_err(|e| e.to_string()),
            )
        })
        .collect();
    let setup = StiffnessSetup {
        amplitude_n: op.load_amplitude,
        mean_n: op.mean_load,
        ..Default::default()
    };
    let band = match st::with_physics_bounds(&model, &setup) {
        Ok(setup) => st::sweep_marked(&model, band_f_hz, &setup, &default_options(&model), None)
            .into_iter()
            .zip(band_f_hz)
            .map(|(o, &f)| match o {
                st::PointOutcome::Done(q) => (f, Ok((q.k, q.converged))),
                st::PointOutcome::Failed { reason, .. } => (f, Err(reason)),
            })
            .collect(),
        Err(e) => band_f_hz.iter().map(|&f| (f, Err(e.to_string()))).collect(),
    };
    Ok(DesignSummary {
        name: name.to_string(),
        params: p.clone(),
        operating: op.clone(),
        static_stiffness,
        lift_off_n,
        dynamic_load_rating: c_a,
        life_rev,
        load_deflection,
        linear,
        band,
    })
}
