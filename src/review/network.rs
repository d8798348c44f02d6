//! The thread-network study of the report (issue 12): thread-load distributions, uniform against
//! elastic and for both mountings; static and dynamic stiffness side by side; lift-off and
//! system life of both preload methods.

use crate::error::Result;
use crate::linear::{operating, transfer, IN_FORCE, OUT_DEFORMATION};
use crate::model::Model;
use crate::network;
use crate::params::{LoadSharing, Mounting, Params, PreloadMethod};

/// One thread-load distribution along the nut.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ThreadProfile {
    /// `uniform` or `elastic`.
    pub sharing: String,
    /// `same_end` or `opposite_ends`.
    pub mounting: String,
    /// Axial load (N).
    pub load: f64,
    /// Thread positions from the load end (m).
    pub z: Vec<f64>,
    /// Roller-nut load of each thread summed over the rollers (N).
    pub nut: Vec<f64>,
    /// Screw-roller load of each thread summed over the rollers (N).
    pub screw: Vec<f64>,
    /// Most loaded roller-nut contact over the mean.
    pub load_factor_nut: f64,
    /// Most loaded screw-roller contact over the mean.
    pub load_factor_screw: f64,
}

/// A static-stiffness curve of one configuration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StiffnessCurve {
    /// Label (sharing, clearance or preload method).
    pub label: String,
    /// Loads (N).
    pub loads: Vec<f64>,
    /// Static stiffness dF/dx of the network with the screw path (N/m).
    pub k: Vec<f64>,
    /// Deflection x at each load from the unloaded assembly, the same series elements as `k`
    /// (m; `network::Loads::displacement`): the load-deflection curve, play and preload
    /// included.
    pub deflection: Vec<f64>,
    /// Lift-off load of the preload (N), none for a clearance.
    pub lift_off: Option<f64>,
}

/// Lift-off and life of one preload method.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MethodRow {
    /// `interference` or `double_nut`.
    pub method: String,
    /// Preload (N).
    pub preload: f64,
    /// Lift-off, uniform sharing (N).
    pub lift_off_uniform: f64,
    /// Lift-off, elastic sharing (N).
    pub lift_off_elastic: f64,
    /// Zero-load static stiffness, uniform (N/m).
    pub k0_uniform: f64,
    /// Zero-load static stiffness, elastic (N/m).
    pub k0_elastic: f64,
    /// System life at the operating load, uniform (rev).
    pub life_uniform: f64,
    /// System life at the operating load, elastic (rev).
    pub life_elastic: f64,
}

/// The thread-network study.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NetworkStudy {
    /// The distribution loads (N): the paper's 1, 5 and 16 kN scaled as the report's loads.
    pub loads: Vec<f64>,
    /// Distributions without machining errors: uniform and elastic (same end), elastic opposite
    /// ends, at each load.
    pub profiles: Vec<ThreadProfile>,
    /// Static stiffness against load.
    pub curves: Vec<StiffnessCurve>,
    /// Frequencies of the dynamic stiffness (Hz).
    pub freqs: Vec<f64>,
    /// Linearised dynamic stiffness 1/|G(j 2 pi f)| at the operating load, uniform (N/m).
    pub dynamic_uniform: Vec<f64>,
    /// The same, elastic (N/m).
    pub dynamic_elastic: Vec<f64>,
    /// Operating load of the dynamic stiffness and the life (N).
    pub operating_load: f64,
    /// Dynamic load rating used for the life (N).
    pub rating: f64,
    /// Both preload methods.
    pub methods: Vec<MethodRow>,
}

fn variant(p: &Params, f: impl FnOnce(&mut crate::params::Inputs)) -> Result<Params> {
    let mut i = p.inputs.clone();
    f(&mut i);
    Params::resolve(i)
}

fn preloaded(p: &Params, pre: f64, m: PreloadMethod, s: LoadSharing) -> Result<Params> {
    variant(p, |i| {
        i.clearance = 0.0;
        i.preload = pre;
        i.preload_method = m;
        i.load_sharing = s;
    })
}

/// Runs the study at the report's operating load `operating` (N).
pub fn study(p: &Params, operating: f64, rating: f64) -> Result<NetworkStudy> {
    let loads: Vec<f64> = [1.0, 5.0, 16.0]
        .iter()
        .map(|k| operating * k / 16.0)
        .collect();
    let n = p.threads();
    let mut profiles = Vec::new();
    for (sharing, mounting) in [
        (LoadSharing::Uniform, Mounting::SameEnd),
        (LoadSharing::Elastic, Mounting::SameEnd),
        (LoadSharing::Elastic, Mounting::OppositeEnds),
    ] {
        // Without machining errors: the distribution the bodies' elasticity alone makes.
        let q = variant(p, |i| {
            i.load_sharing = sharing;
            i.mounting = mounting;
            i.sd = 0.0;
            i.error_model = crate::params::ErrorModel::Paper;
        })?;
        for &f in &loads {
            let r = network::loads(&q, f)?;
            let sum = |sel: fn(&network::ThreadLoad) -> f64| -> Vec<f64> {
                (0..n)
                    .map(|i| r.threads.iter().filter(|t| t.thread == i).map(sel).sum())
                    .collect()
            };
            profiles.push(ThreadProfile {
                sharing: sharing.name().into(),
                mounting: mounting.name().into(),
                load: f,
                z: (0..n).map(|i| i as f64 * q.inputs.pitch).collect(),
                nut: sum(|t| t.nut_force),
                screw: sum(|t| t.screw_force),
                load_factor_nut: r.load_factor_nut,
                load_factor_screw: r.load_factor_screw,
            });
        }
    }
    // Static stiffness against load: clearance and both preload methods, uniform and elastic.
    let pre = if p.inputs.preload > 0.0 {
        p.inputs.preload
    } else {
        operating / 8.0
    };
    let curve_loads: Vec<f64> = (1..=16).map(|j| operating * j as f64 / 16.0).collect();
    let mut curves = Vec::new();
    let mut methods = Vec::new();
    let clearance = if p.inputs.clearance > 0.0 {
        p.inputs.clearance
    } else {
        20e-6
    };
    for s in [LoadSharing::Uniform, LoadSharing::Elastic] {
        let q = variant(p, |i| {
            i.preload = 0.0;
            i.clearance = clearance;
            i.load_sharing = s;
        })?;
        let (k, deflection) = load_curve(&q, &curve_loads)?;
        curves.push(StiffnessCurve {
            label: format!("{}, clearance {:.0} µm", s.name(), clearance * 1e6),
            loads: curve_loads.clone(),
            k,
            deflection,
            lift_off: None,
        });
    }
    for m in [PreloadMethod::Interference, PreloadMethod::DoubleNut] {
        let mut row = MethodRow {
            method: m.name().into(),
            preload: pre,
            lift_off_uniform: 0.0,
            lift_off_elastic: 0.0,
            k0_uniform: 0.0,
            k0_elastic: 0.0,
            life_uniform: 0.0,
            life_elastic: 0.0,
        };
        for s in [LoadSharing::Uniform, LoadSharing::Elastic] {
            let q = preloaded(p, pre, m, s)?;
            let lift = network::life::lift_off(&q)?.unwrap_or(f64::NAN);
            let k0 = network::loads(&q, 0.0)?.static_stiffness;
            let life = network::life::life(&q, operating, rating)?;
            let (k, deflection) = load_curve(&q, &curve_loads)?;
            curves.push(StiffnessCurve {
                label: format!("{}, {} {:.1} kN", s.name(), m.name(), pre * 1e-3),
                loads: curve_loads.clone(),
                k,
                deflection,
                lift_off: Some(lift),
            });
            if s == LoadSharing::Uniform {
                row.lift_off_uniform = lift;
                row.k0_uniform = k0;
                row.life_uniform = life;
            } else {
                row.lift_off_elastic = lift;
                row.k0_elastic = k0;
                row.life_elastic = life;
            }
        }
        methods.push(row);
    }
    // Dynamic stiffness of the linearised model at the operating load.
    let freqs = crate::experiments::stiffness::log_range(1.0, 1e5, 60);
    let dynamic = |s: LoadSharing| -> Result<Vec<f64>> {
        let q = variant(p, |i| i.load_sharing = s)?;
        let la = operating::analyse_model(&Model::new(&q, 0), operating, 0.0)?;
        Ok(freqs
            .iter()
            .map(|&f| {
                1.0 / transfer::frequency_response(&la.point.lin, OUT_DEFORMATION, IN_FORCE, f)
                    .norm()
            })
            .collect())
    };
    Ok(NetworkStudy {
        loads,
        profiles,
        curves,
        dynamic_uniform: dynamic(LoadSharing::Uniform)?,
        dynamic_elastic: dynamic(LoadSharing::Elastic)?,
        freqs,
        operating_load: operating,
        rating,
        methods,
    })
}

/// Static stiffness (N/m) and deflection from the unloaded assembly (m) of `q` at each load.
fn load_curve(q: &Params, loads: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let rows = loads
        .iter()
        .map(|&f| network::loads(q, f).map(|r| (r.static_stiffness, r.displacement)))
        .collect::<Result<Vec<_>>>()?;
    Ok(rows.into_iter().unzip())
}
