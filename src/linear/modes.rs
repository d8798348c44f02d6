//! Eigen-analysis of the linear model with faer: natural frequencies, damping ratios and a
//! readable description of which states dominate each mode.

use super::jacobian::Linearisation;
use crate::error::{Error, Result};
use crate::model::{state, Model};
use faer::c64;

/// One mode (a complex pair counted once, or a real eigenvalue).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Natural frequency |lambda| / 2pi (Hz).
    pub f: f64,
    /// Damping ratio -Re(lambda) / |lambda|.
    pub zeta: f64,
    /// Damped frequency Im(lambda) / 2pi (Hz), 0 for a real eigenvalue.
    pub f_damped: f64,
    /// Dominant parts and their share of the mode's kinetic energy (of its axial-equivalent
    /// displacement for modes without kinetic energy).
    pub dominant: Vec<(String, f64)>,
}

/// The modal table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Modal {
    /// Oscillatory and real non-zero modes, sorted by f.
    pub modes: Vec<Mode>,
    /// Eigenvalues judged zero (|lambda| below `zero_tol`): bristle invariants and the motor angle.
    pub zero_eigenvalues: Vec<[f64; 2]>,
    /// Every eigenvalue [re, im] (1/s).
    pub eigenvalues: Vec<[f64; 2]>,
}

/// Eigenvalues with |lambda| < ZERO_TOL_REL * max |lambda| count as zero.
pub const ZERO_TOL_REL: f64 = 1e-9;

/// Axial-equivalent weight of state `i` for mode descriptions: displacements in metres, angles
/// through the lead, momenta left out (they mirror the displacements).
fn weight(model: &Model, i: usize) -> Option<f64> {
    let n = model.dim();
    match i {
        _ if i == n => Some(model.lead_per_rad),
        state::PHI => Some(model.lead_per_rad),
        state::U_S | state::U_N => Some(1.0),
        _ if i >= state::FIXED && i < n => match (i - state::FIXED) % state::PER_ROLLER {
            0 => Some(1.0),
            2 => Some(1.0),
            _ => None,
        },
        _ => None,
    }
}

/// Inertia of momentum state `i` (kg or kg m^2), `None` for other states.
fn inertia(model: &Model, i: usize) -> Option<f64> {
    match i {
        state::P_S => Some(model.rotation.j_eq),
        state::P_AS => Some(model.axial.m_s),
        state::P_N => Some(model.axial.m_n),
        _ if i >= state::FIXED
            && i < model.dim()
            && (i - state::FIXED) % state::PER_ROLLER == 1 =>
        {
            Some(model.m_r)
        }
        _ => None,
    }
}

/// Group label of state `i` for mode descriptions.
fn group_name(model: &Model, i: usize) -> String {
    let n = model.dim();
    match i {
        _ if i == n => "motor angle".into(),
        state::PHI | state::P_S => "screw rotation".into(),
        state::U_S | state::P_AS => "screw axial".into(),
        state::U_N | state::P_N => "nut".into(),
        _ if i >= state::FIXED && (i - state::FIXED) % state::PER_ROLLER == 2 => {
            "bristles (beta)".into()
        }
        _ if i >= state::FIXED => "rollers".into(),
        _ => state::symbol(i),
    }
}

/// Eigen-analysis of `lin`.
pub fn analyse(model: &Model, lin: &Linearisation) -> Result<Modal> {
    let evd = lin
        .a
        .eigen()
        .map_err(|e| Error::Statics(format!("eigen-decomposition failed: {e:?}")))?;
    let s = evd.S();
    let u = evd.U();
    let lams: Vec<c64> = s.column_vector().iter().copied().collect();
    let max_abs = lams.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut modes = Vec::new();
    let mut zeros = Vec::new();
    for (j, l) in lams.iter().enumerate() {
        let r = l.norm();
        if r <= ZERO_TOL_REL * max_abs {
            zeros.push([l.re, l.im]);
            continue;
        }
        if l.im < 0.0 {
            continue; // the conjugate of a listed pair
        }
        // Shares of the mode's kinetic energy |p_i|^2 / m_i by inertia; modes without kinetic
        // energy (bristle relaxation) fall back to displacement shares.
        let mut groups: Vec<(String, f64)> = Vec::new();
        let mut add = |name: String, v: f64| match groups.iter_mut().find(|g| g.0 == name) {
            Some(g) => g.1 += v,
            None => groups.push((name, v)),
        };
        for i in 0..model.dim() {
            if let Some(m) = inertia(model, i) {
                add(group_name(model, i), u[(i, j)].norm_sqr() / m);
            }
        }
        let kinetic: f64 = groups.iter().map(|g| g.1).sum();
        if kinetic.is_nan() || kinetic <= 0.0 || l.im == 0.0 {
            groups.clear();
            for i in 0..lin.a.nrows() {
                if let Some(w) = weight(model, i) {
                    let name = group_name(model, i);
                    let v = (u[(i, j)] * w).norm();
                    match groups.iter_mut().find(|g| g.0 == name) {
                        Some(g) => g.1 += v,
                        None => groups.push((name, v)),
                    }
                }
            }
        }
        let total: f64 = groups.iter().map(|s| s.1).sum::<f64>().max(1e-300);
        groups.sort_by(|a, b| b.1.total_cmp(&a.1));
        let dominant = groups
            .into_iter()
            .take(3)
            .filter(|s| s.1 / total > 0.05)
            .map(|(name, v)| (name, v / total))
            .collect();
        modes.push(Mode {
            f: r / (2.0 * std::f64::consts::PI),
            zeta: -l.re / r,
            f_damped: l.im / (2.0 * std::f64::consts::PI),
            dominant,
        });
    }
    modes.sort_by(|a, b| a.f.total_cmp(&b.f));
    Ok(Modal {
        modes,
        zero_eigenvalues: zeros,
        eigenvalues: lams.iter().map(|l| [l.re, l.im]).collect(),
    })
}

/// Share of each mode's kinetic energy in the screw rotation, for the modes of `modal` (matched
/// by natural frequency to the eigenvalues of `lin`).
pub fn rotational_shares(model: &Model, lin: &Linearisation, modal: &Modal) -> Result<Vec<f64>> {
    let evd = lin
        .a
        .eigen()
        .map_err(|e| Error::Statics(format!("eigen-decomposition failed: {e:?}")))?;
    let lams: Vec<faer::c64> = evd.S().column_vector().iter().copied().collect();
    let u = evd.U();
    let mut momenta = vec![
        (state::P_S, model.rotation.j_eq),
        (state::P_AS, model.axial.m_s),
        (state::P_N, model.axial.m_n),
    ];
    for k in 0..model.rollers {
        momenta.push((state::p_r(k), model.m_r));
    }
    let share_of = |j: usize| {
        let ke: Vec<f64> = momenta
            .iter()
            .map(|&(i, m)| u[(i, j)].norm_sqr() / m)
            .collect();
        let total: f64 = ke.iter().sum();
        if total > 0.0 {
            ke[0] / total
        } else {
            0.0
        }
    };
    Ok(modal
        .modes
        .iter()
        .map(|md| {
            let w = 2.0 * std::f64::consts::PI * md.f;
            let j = (0..lams.len())
                .filter(|&j| lams[j].im >= 0.0)
                .min_by(|&a, &b| {
                    (lams[a].norm() - w)
                        .abs()
                        .total_cmp(&(lams[b].norm() - w).abs())
                });
            j.map_or(f64::NAN, share_of)
        })
        .collect())
}
