//! System life over the thread contacts and the preload's lift-off, on the thread network
//! (docs/model.md assumptions A28, A29, A61).
//!
//! Lundberg-Palmgren: a flank surface j under the normal load Q_j lives
//! L_j = (Q_cj / Q_j)^p 10^6 rev (p = 3, point contact, `contact::capacity`), and the screw,
//! which fails when any surface does (two-parameter Weibull, slope e = 10/9), lives
//! L = (sum_j L_j^(-e))^(-1/e) = 10^6 (sum_j (Q_j / Q_cj)^(p e))^(-1/e). Every flank of every
//! contact counts on its own: under a preload both flanks are stressed surfaces that fail on
//! their own. The contact capacities Q_cj come from the geometry (`contact::capacity`); when the
//! rating used is a catalogue C_a, they are scaled by C_a over the computed rating, so that
//! uniform sharing gives the catalogue (C_a / F)^3 10^6 exactly and the elastic distribution
//! lowers the life by itself. Sources: G. Lundberg & A. Palmgren, "Dynamic capacity of rolling
//! bearings", Acta Polytechnica 1947; ISO 281 and ISO 3408-5 (the same exponents).

use super::{solve, Network};
use crate::contact::capacity::{self, InterfaceCapacity, LIFE_EXPONENT, WEIBULL_SLOPE};
use crate::contact::errors::MachiningErrors;
use crate::error::Result;
use crate::params::Params;

/// The contact ratings of a screw: both interfaces' capacities and the rating they give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRatings {
    /// The screw-roller interface.
    pub screw: InterfaceCapacity,
    /// The roller-nut interface.
    pub nut: InterfaceCapacity,
    /// The dynamic axial rating C_a computed from them (N).
    pub computed_rating_n: f64,
}

impl ContactRatings {
    /// The ratings of `p`'s geometry.
    pub fn of(p: &Params) -> Result<ContactRatings> {
        Ok(ContactRatings {
            screw: capacity::interface_capacity(p, false)?,
            nut: capacity::interface_capacity(p, true)?,
            computed_rating_n: capacity::dynamic_rating(p)?,
        })
    }
}

/// Axial flank loads (N) of every contact of a solution, both flanks:
/// `(screw-roller, roller-nut)`, each `[2 (k n + i)]` the front flank (along the load) and
/// `[2 (k n + i) + 1]` the back one.
pub fn flank_loads(sol: &solve::Solution) -> (Vec<f64>, Vec<f64>) {
    let both = |net: &[f64], el: &[f64]| -> Vec<f64> {
        net.iter()
            .zip(el)
            .flat_map(|(n, e)| [(0.5 * (e + n)).max(0.0), (0.5 * (e - n)).max(0.0)])
            .collect()
    };
    (
        both(&sol.screw_force, &sol.screw_elastic),
        both(&sol.nut_force, &sol.nut_elastic),
    )
}

/// Flank loads of every contact in a solution (N): its more loaded flank.
pub fn contact_loads(sol: &solve::Solution) -> Vec<f64> {
    let one = |net: &f64, el: &f64| 0.5 * (el + net.abs());
    sol.screw_force
        .iter()
        .zip(&sol.screw_elastic)
        .chain(sol.nut_force.iter().zip(&sol.nut_elastic))
        .map(|(n, e)| one(n, e))
        .collect()
}

/// Lundberg-Palmgren system life (rev) of a solution's flank loads for the contact ratings
/// `r` and the dynamic rating used `c_a` (N; the computed one or a catalogue's).
pub fn system_life(sol: &solve::Solution, r: &ContactRatings, c_a: f64) -> f64 {
    let scale = c_a / r.computed_rating_n;
    let x = LIFE_EXPONENT * WEIBULL_SLOPE;
    let (screw, nut) = flank_loads(sol);
    let sum_of = |loads: &[f64], c: &InterfaceCapacity| -> f64 {
        let q_c = scale * c.contact_n * c.axial_per_normal;
        loads.iter().map(|&f| (f / q_c).powf(x)).sum::<f64>()
    };
    let sum = sum_of(&screw, &r.screw) + sum_of(&nut, &r.nut);
    if sum <= 0.0 {
        return f64::INFINITY;
    }
    1e6 * sum.powf(-1.0 / WEIBULL_SLOPE)
}

/// The network of `p` with the errors of stream 0.
fn network(p: &Params) -> Result<Network> {
    let inp = &p.inputs;
    let errors = MachiningErrors::of(p, inp.seed, 0);
    Network::from_params(p, &errors, None)
}

/// System life (rev) of `p` under the axial load `load_n` (N) for the rating `c_a` (N).
pub fn life(p: &Params, load_n: f64, c_a: f64) -> Result<f64> {
    life_on(&network(p)?, &ContactRatings::of(p)?, load_n, c_a)
}

/// System life (rev) of the built network `net` (any machining errors) with the contact
/// ratings `r` under the axial load `load_n` (N) for the rating used `c_a` (N).
pub fn life_on(net: &Network, r: &ContactRatings, load_n: f64, c_a: f64) -> Result<f64> {
    let sol = solve::solve(net, load_n, None)?;
    Ok(system_life(&sol, r, c_a))
}

/// Reverse-flank load (N) of a solution: the sum over every contact of the flank load opposing
/// the external load; it is the preload's share still carried.
fn reverse_load(sol: &solve::Solution) -> f64 {
    sol.screw_force
        .iter()
        .zip(&sol.screw_elastic)
        .chain(sol.nut_force.iter().zip(&sol.nut_elastic))
        .map(|(n, e)| 0.5 * (e - n))
        .sum()
}

/// Whether the preload `pre` (N) is lost in `sol` under the axial load `load_n` (N): no flank
/// opposing the load carries more than 1e-9 of it (the criterion of [`lift_off_on`]; for a
/// negative load the opposing flanks are the front ones, (E + F) / 2).
pub fn preload_lost(sol: &solve::Solution, pre: f64, load_n: f64) -> bool {
    let opposing = if load_n >= 0.0 {
        reverse_load(sol)
    } else {
        sol.screw_force
            .iter()
            .zip(&sol.screw_elastic)
            .chain(sol.nut_force.iter().zip(&sol.nut_elastic))
            .map(|(n, e)| 0.5 * (e + n))
            .sum()
    };
    opposing <= 1e-9 * pre
}

/// Lift-off load (N) of a preload: the smallest positive axial load at which no flank opposing
/// the load carries anything any more (bisection to 1e-6 of P); `None` without a preload.
pub fn lift_off(p: &Params) -> Result<Option<f64>> {
    let pre = p.inputs.preload;
    if pre <= 0.0 {
        return Ok(None);
    }
    lift_off_on(&network(p)?, pre).map(Some)
}

/// Lift-off load (N) of the built network `net` (any machining errors) preloaded with `pre`
/// (N, > 0): as [`lift_off`].
pub fn lift_off_on(net: &Network, pre: f64) -> Result<f64> {
    let floor = 1e-9 * pre;
    let (mut lo, mut hi) = (0.0, 4.0 * pre);
    let mut start: Option<Vec<f64>> = None;
    for _ in 0..20 {
        let s = solve::solve(net, hi, None)?;
        if reverse_load(&s) <= floor {
            break;
        }
        lo = hi;
        hi *= 2.0;
    }
    while hi - lo > 1e-6 * pre {
        let mid = 0.5 * (lo + hi);
        let s = solve::solve(net, mid, start.as_deref())?;
        if reverse_load(&s) > floor {
            lo = mid;
            start = Some(s.u);
        } else {
            hi = mid;
        }
    }
    Ok(hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::errors::MachiningErrors;
    use crate::params::{Inputs, LoadSharing, PreloadMethod};

    /// The lift-off found is the lift-off to 1e-6 of the preload: the network solved here at it
    /// has lost the preload and 1e-6 P below it has not, and a bisection written here lands
    /// within 1e-6 P of it. Interference and double-nut preloads
    /// with machining errors, at 30 and 40 deg flanks.
    #[test]
    fn the_lift_off_is_bracketed_to_its_tolerance() {
        for (method, angle) in [
            (PreloadMethod::Interference, 30.0f64),
            (PreloadMethod::DoubleNut, 40.0),
        ] {
            let pre = 2000.0;
            let p = Params::resolve(Inputs {
                clearance: 0.0,
                preload: pre,
                preload_method: method,
                contact_angle: angle.to_radians(),
                load_sharing: LoadSharing::Elastic,
                ..Inputs::default()
            })
            .unwrap();
            let e = MachiningErrors::of(&p, 3, 2);
            let net = Network::from_params(&p, &e, None).unwrap();
            let lost = |f: f64| reverse_load(&solve::solve(&net, f, None).unwrap()) <= 1e-9 * pre;
            let lf = lift_off_on(&net, pre).unwrap();
            assert!(lost(lf), "{method:?}: not lost at {lf}");
            assert!(!lost(lf - 1e-6 * pre), "{method:?}: lost below {lf}");
            let (mut lo, mut hi) = (0.0, 4.0 * pre);
            while !lost(hi) {
                lo = hi;
                hi *= 2.0;
            }
            while hi - lo > 1e-6 * pre {
                let mid = 0.5 * (lo + hi);
                if lost(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            assert!(
                (hi - lf).abs() <= 1e-6 * pre,
                "{method:?}: {lf} against {hi}"
            );
        }
    }
}
