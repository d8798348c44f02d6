//! System life over the thread contacts and the preload's lift-off, on the thread network
//! (docs/model.md assumptions A28, A29).
//!
//! Lundberg-Palmgren: a contact i under load Q_i lives L_i = (C_c / Q_i)^p 1e6 rev (p = 10/3 the
//! load-life exponent of the catalogue rating), and the M contacts in series (the screw fails
//! when any contact does, two-parameter Weibull with slope e) live
//! L = (sum_i L_i^(-e))^(-1/e). The per-contact rating C_c is derived from the catalogue rating
//! C_a for uniform sharing, so the load factor is not counted twice: under F = C_a every one of
//! the M = 2 N n contacts carries C_a / (N n) and the system lives 1e6 rev, which gives
//! C_c = C_a / (N n) M^(1/(p e)). Then L = 1e6 C_c^p (sum_i Q_i^(p e))^(-1/e), equal to the
//! catalogue (C_a / F)^p 1e6 for uniform sharing. A contact's load is its more loaded flank
//! (a preload loads both). Sources: G. Lundberg & A. Palmgren, "Dynamic capacity of rolling
//! bearings", Acta Polytechnica 1947; ISO 281 and ISO 3408-5 (ball screw ratings, the same
//! exponents); e = 10/9 for point contact (Harris & Kotzalas, Rolling Bearing Analysis).

use super::{solve, Network};
use crate::contact::errors::MachiningErrors;
use crate::error::Result;
use crate::params::Params;

/// Load-life exponent p of point contact.
pub const LIFE_EXPONENT: f64 = 10.0 / 3.0;
/// Weibull slope e of point contact.
pub const WEIBULL_SLOPE: f64 = 10.0 / 9.0;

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

/// Lundberg-Palmgren system life (rev) of contact loads `q` (N) for the catalogue dynamic
/// rating `c_a` (N) of `rollers` x `threads` threads (two contacts each).
pub fn system_life(q: &[f64], c_a: f64, rollers: usize, threads: usize) -> f64 {
    let (p, e) = (LIFE_EXPONENT, WEIBULL_SLOPE);
    let m = (2 * rollers * threads) as f64;
    let c_c = c_a / (rollers * threads) as f64 * m.powf(1.0 / (p * e));
    let sum: f64 = q.iter().map(|&qi| qi.max(0.0).powf(p * e)).sum();
    if sum <= 0.0 {
        return f64::INFINITY;
    }
    1e6 * c_c.powf(p) * sum.powf(-1.0 / e)
}

/// The network of `p` with the errors of stream 0.
fn network(p: &Params) -> Result<Network> {
    let inp = &p.inputs;
    let errors = MachiningErrors::draw(inp.seed, 0, inp.sd, p.rollers(), p.threads());
    Network::from_params(p, &errors, None)
}

/// System life (rev) of `p` under the axial load `load_n` (N) for the rating `c_a` (N).
pub fn life(p: &Params, load_n: f64, c_a: f64) -> Result<f64> {
    life_on(&network(p)?, load_n, c_a)
}

/// System life (rev) of the built network `net` (any machining errors) under the axial load
/// `load_n` (N) for the catalogue rating `c_a` (N).
pub fn life_on(net: &Network, load_n: f64, c_a: f64) -> Result<f64> {
    let sol = solve::solve(net, load_n, None)?;
    Ok(system_life(
        &contact_loads(&sol),
        c_a,
        net.spec.rollers,
        net.spec.threads,
    ))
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
