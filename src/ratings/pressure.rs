//! Peak Hertz pressure and contact ellipse on every flank of the thread network (issue 28
//! item 3), and the static rating C_0a from the peak-pressure criterion (A62).

use crate::contact::capacity::STATIC_PRESSURE_PA;
use crate::error::{Error, Result};
use crate::network::life::{flank_loads, ContactRatings};
use crate::network::{solve, Network};

/// The contact of one flank.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FlankPressure {
    /// `screw` (screw-roller) or `nut` (roller-nut).
    pub interface: &'static str,
    /// Roller index k (0-based).
    pub roller: usize,
    /// Thread index i (0-based, from the nut's load end).
    pub thread: usize,
    /// `front` (carrying the load's direction) or `back`.
    pub flank: &'static str,
    /// Normal load Q (N).
    pub normal_load_n: f64,
    /// Peak pressure p_max (Pa).
    pub p_max_pa: f64,
    /// Semi-major axis a (m).
    pub semi_major_m: f64,
    /// Semi-minor axis b (m).
    pub semi_minor_m: f64,
}

/// Every flank's contact in the network solution `sol` (`threads` per roller).
pub fn flank_pressures(
    sol: &solve::Solution,
    r: &ContactRatings,
    threads: usize,
) -> Vec<FlankPressure> {
    let (screw, nut) = flank_loads(sol);
    let mut out = Vec::with_capacity(screw.len() + nut.len());
    for (name, loads, c) in [("screw", &screw, &r.screw), ("nut", &nut, &r.nut)] {
        for (j, &f) in loads.iter().enumerate() {
            let q = f / c.axial_per_normal;
            let e = c.unit_ellipse.at(q);
            let contact = j / 2;
            out.push(FlankPressure {
                interface: name,
                roller: contact / threads,
                thread: contact % threads,
                flank: if j % 2 == 0 { "front" } else { "back" },
                normal_load_n: q,
                p_max_pa: e.p_max_pa,
                semi_major_m: e.semi_major_m,
                semi_minor_m: e.semi_minor_m,
            });
        }
    }
    out
}

/// The flank of the largest peak pressure (the first of equal ones).
pub fn most_loaded(p: &[FlankPressure]) -> Option<FlankPressure> {
    p.iter()
        .copied()
        .fold(None, |best: Option<FlankPressure>, x| match best {
            Some(b) if b.p_max_pa >= x.p_max_pa => Some(b),
            _ => Some(x),
        })
}

/// The static axial rating C_0a (N) of the network `net`: the axial load at which the peak
/// pressure of its most loaded flank reaches 4.2 GPa. Since p_max grows as the flank load's
/// cube root and the most loaded flank's share of the axial load changes slowly with it, the
/// fixed point F <- F (Q_crit / Q_max(F)) on the critical normal load Q_crit of each interface
/// converges in a few network solves; to 1e-12 of F.
pub fn static_rating(net: &Network, r: &ContactRatings) -> Result<f64> {
    let threads = net.spec.threads;
    let crit = |c: &crate::contact::capacity::InterfaceCapacity| {
        (STATIC_PRESSURE_PA / c.unit_ellipse.p_max_pa).powi(3)
    };
    let nn = (net.spec.rollers * threads) as f64;
    // Uniform sharing's estimate: the interface that reaches the criterion first.
    let mut f = (crit(&r.screw) * r.screw.axial_per_normal * nn)
        .min(crit(&r.nut) * r.nut.axial_per_normal * nn);
    let mut start: Option<Vec<f64>> = None;
    // The worst flank's pressure grows with the load: a bracket [lo, hi] of the root of
    // worst(F) = 1 safeguards the fixed point F <- F / worst^3 (exact while the worst flank's
    // share stays; where the share changes with the load, as when more rollers engage across
    // per-roller errors, the step can overshoot and a bisection of the bracket is taken).
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for _ in 0..60 {
        let sol = solve::solve(net, f, start.as_deref())?;
        let worst = flank_pressures(&sol, r, threads)
            .into_iter()
            .map(|x| x.p_max_pa / STATIC_PRESSURE_PA)
            .fold(0.0, f64::max);
        if !(worst.is_finite() && worst > 0.0) {
            return Err(Error::bad("static_load_rating", "no flank carries load"));
        }
        if worst < 1.0 {
            lo = lo.max(f);
        } else {
            hi = hi.min(f);
        }
        let next = f / worst.powi(3);
        if (next - f).abs() <= 1e-12 * f {
            return Ok(next);
        }
        if hi - lo <= 1e-12 * hi {
            return Ok(f);
        }
        f = if next > lo && next < hi {
            next
        } else if hi.is_finite() {
            0.5 * (lo + hi)
        } else {
            2.0 * f
        };
        start = Some(sol.u);
    }
    Err(Error::bad(
        "static_load_rating",
        "the peak-pressure criterion did not converge in 60 network solves",
    ))
}
