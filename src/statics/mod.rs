//! Static equilibrium under an axial load (friction at rest carries nothing, bristles relaxed).
//!
//! The force balance splits exactly: the rollers in parallel carry sum F_k = F_a, so the screw
//! twist phi = (L/2pi) F_a / K1 and compression u_S = -F_a / K2 follow at once. The contacts share
//! one total contact displacement w = z'_k + z_k; for each roller a safeguarded Newton solves
//! F_S(z'_k) = F_N(w - z'_k), and an outer safeguarded Newton solves sum_k F_k(w) = F_a. Both
//! functions are monotone, so the brackets never fail.

use crate::error::{Error, Result};
use crate::model::drive::Sources;
use crate::model::{state, Model};

/// A static equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The state (momenta and bristles zero).
    pub y: Vec<f64>,
    /// Axial load F_a (N).
    pub load_n: f64,
    /// Motor angle theta_in (rad).
    pub theta_in: f64,
    /// Common contact displacement w = z'_k + z_k (m).
    pub w_m: f64,
    /// Axial force of each roller F_k (N).
    pub roller_forces: Vec<f64>,
    /// Tangent stiffness of the contacts, all rollers in parallel (N/m).
    pub contact_stiffness: f64,
    /// Axial deformation x = (L/2pi) theta_in - u_N (m).
    pub deformation_m: f64,
    /// Largest flank penetration over every thread of both interfaces (m).
    pub max_penetration_m: f64,
}

impl Equilibrium {
    /// Source values of this equilibrium (screw held, constant load).
    pub fn sources(&self) -> Sources {
        Sources {
            omega_in: 0.0,
            theta_in: self.theta_in,
            force: self.load_n,
        }
    }
}

/// Finds the root of a non-decreasing function `f` (value and derivative) by a safeguarded
/// Newton iteration from `x0`: each value bounds the root on one side, Newton's step is taken
/// where it falls inside the bracket so far (bisection where it does not), and toward a side not
/// yet bounded it goes by Newton's step, at most `scale` for the first such step and at most
/// twice the step before for each later one (so the steps double where `f` is flat). Every
/// point before such a step lies short of the root, so the points it evaluates stay within
/// max(`scale`, 3 |root - x0|) of `x0` (the elastic laws are tables solved as far as a lookup
/// reaches, network::condense); `None` when no sign change is found.
fn monotone_root(f: impl Fn(f64) -> (f64, f64), x0: f64, scale: f64, ftol: f64) -> Option<f64> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut reach = scale;
    let mut x = x0;
    for _ in 0..500 {
        let (v, d) = f(x);
        if v.abs() <= ftol {
            return Some(x);
        }
        if v > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let newton = if d > 0.0 { x - v / d } else { f64::NAN };
        x = if lo.is_finite() && hi.is_finite() {
            if hi - lo <= 4.0 * f64::EPSILON * x.abs().max(1e-300) {
                return Some(x);
            }
            if newton.is_finite() && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            }
        } else {
            // One side still open: toward it by Newton's step, at most `reach`.
            let dir = if v > 0.0 { -1.0 } else { 1.0 };
            let step = if newton.is_finite() {
                (newton - x).abs().min(reach)
            } else {
                reach
            };
            reach = 2.0 * step;
            let next = x + dir * step;
            if next == x {
                // Newton's step is below the resolution of x: x is the root to rounding.
                return Some(x);
            }
            if !next.is_finite() {
                return None;
            }
            next
        };
    }
    (lo.is_finite() && hi.is_finite()).then_some(x)
}

/// The middle of the zero set of a non-decreasing `f` (value and derivative): of the interval
/// where it is flat at zero, or its one root. The set's ends are the roots of f = -+`ftol`,
/// found by [`monotone_root`] from `x0` as it would find the root itself.
fn zero_set_middle(f: impl Fn(f64) -> (f64, f64), x0: f64, scale: f64, ftol: f64) -> Option<f64> {
    let end = |eta: f64| {
        monotone_root(
            |x| {
                let (v, d) = f(x);
                (v - eta, d)
            },
            x0,
            scale,
            0.5 * ftol,
        )
    };
    Some(0.5 * (end(-ftol)? + end(ftol)?))
}

/// Per-roller solve: z' with F_S(z') = F_N(w - z'); returns (z', F, dF/dw).
fn roller_split(model: &Model, k: usize, w: f64, ftol: f64) -> Option<(f64, f64, f64)> {
    let h = |zs: f64| {
        let (fs, ks) = model.screw_elastic(k, zs);
        let (fnut, kn) = model.nut_elastic(k, w - zs);
        (fs - fnut, ks + kn)
    };
    // The bracket grows from a hundredth of w around the even split: the elastic laws are
    // tables whose nodes are solved as far as a lookup reaches (network::condense), and a first
    // bracket as wide as w itself sent every split's lookups to 1.5 w on one interface and
    // -0.5 w on the other, solving a fifth of the robust draws' table nodes for nothing.
    let scale = 1e-12 + 1e-2 * w.abs();
    let zs = monotone_root(h, 0.5 * w, scale, ftol)?;
    let (fs, ks) = model.screw_elastic(k, zs);
    let (_, kn) = model.nut_elastic(k, w - zs);
    let kser = if ks + kn > 0.0 {
        ks * kn / (ks + kn)
    } else {
        0.0
    };
    // Both contacts in their gaps: centre the roller where its play holds the centre, else
    // the middle of its play (the interval where h is zero; a contact whose threads fight at
    // rest has a flat of its table's resolution there, and the roller stays at it).
    if fs == 0.0 && ks == 0.0 && kn == 0.0 {
        let mid = 0.5 * w;
        if model.screw_elastic(k, mid).0 == 0.0 && model.nut_elastic(k, w - mid).0 == 0.0 {
            return Some((mid, 0.0, 0.0));
        }
        return Some((zero_set_middle(h, zs, scale, ftol)?, 0.0, 0.0));
    }
    Some((zs, fs, kser))
}

/// Static equilibrium of `model` under axial load `load_n` (N) at motor angle `theta_in` (rad).
pub fn solve(model: &Model, load_n: f64, theta_in: f64) -> Result<Equilibrium> {
    if !load_n.is_finite() {
        return Err(Error::bad("load", "not finite"));
    }
    let lpr = model.lead_per_rad;
    let phi = lpr * load_n / model.rotation.k1;
    let u_s = -load_n / model.axial.k2;
    let ftol_total = 1e-12 * load_n.abs().max(1.0);
    let ftol_roller = ftol_total / (10.0 * model.rollers as f64);
    let nr = model.rollers;
    let total = |w: f64| -> (f64, f64) {
        let mut f = 0.0;
        let mut k = 0.0;
        for r in 0..nr {
            if let Some((_, fr, kr)) = roller_split(model, r, w, ftol_roller) {
                f += fr;
                k += kr;
            }
        }
        (f - load_n, k)
    };
    if let Some(e) = &model.condense_error {
        return Err(Error::Statics(e.clone()));
    }
    // No load, no interference: the equilibria are where the rollers' forces sum to zero.
    let unloaded = load_n == 0.0 && !model.preloaded();
    if unloaded {
        // At rest with every contact centred, where no roller touches there. Machining errors
        // can put a roller's play beside the centre (its threads' errors larger than half the
        // clearance): then the middle of the interval where the rollers' plays overlap, else
        // the one point where rollers pushing either way balance (below).
        let eq = assemble(model, load_n, theta_in, phi, u_s, 0.0, ftol_roller);
        if eq.roller_forces.iter().all(|&f| f == 0.0) {
            return Ok(eq);
        }
    }
    let scale = 1e-6 + model.clearance_m;
    let w = if unloaded {
        zero_set_middle(total, 0.0, scale, ftol_total)
    } else {
        monotone_root(total, 0.0, scale, ftol_total)
    }
    .ok_or_else(|| Error::Statics(format!("no contact displacement carries {load_n} N")))?;
    let eq = assemble(model, load_n, theta_in, phi, u_s, w, ftol_roller);
    let resid = (eq.roller_forces.iter().sum::<f64>() - load_n).abs();
    if resid > 1e-9 * load_n.abs().max(1.0) {
        return Err(Error::Statics(format!(
            "force residual {resid:.3e} N exceeds 1e-9 of the load {load_n} N"
        )));
    }
    Ok(eq)
}

fn assemble(
    model: &Model,
    load_n: f64,
    theta_in: f64,
    phi: f64,
    u_s: f64,
    w: f64,
    ftol: f64,
) -> Equilibrium {
    let lpr = model.lead_per_rad;
    let mut y = vec![0.0; model.dim()];
    y[state::PHI] = phi;
    y[state::U_S] = u_s;
    let u_n = u_s + lpr * (theta_in - phi) - w;
    y[state::U_N] = u_n;
    let mut forces = Vec::with_capacity(model.rollers);
    let mut kc = 0.0;
    let mut max_pen: f64 = 0.0;
    for k in 0..model.rollers {
        let (zs, f, kr) = roller_split(model, k, w, ftol).unwrap_or((0.5 * w, 0.0, 0.0));
        y[state::u_r(k)] = u_n + (w - zs);
        forces.push(f);
        kc += kr;
        max_pen = max_pen.max(model.max_penetration(k, zs, w - zs));
    }
    Equilibrium {
        deformation_m: lpr * theta_in - u_n,
        y,
        load_n,
        theta_in,
        w_m: w,
        roller_forces: forces,
        contact_stiffness: kc,
        max_penetration_m: max_pen,
    }
}

/// Static axial stiffness dF_a/dx at the equilibrium (N/m): the contacts, the screw compression
/// and the torsion through the lead in series, 1/k = 1/k_c + 1/K2 + (L/2pi)^2 / K1.
pub fn static_stiffness(model: &Model, eq: &Equilibrium) -> Result<f64> {
    if eq.contact_stiffness <= 0.0 {
        return Err(Error::NoStiffness(
            "no thread is in contact (clearance with no load and no preload): the static stiffness is zero".into(),
        ));
    }
    let lpr = model.lead_per_rad;
    Ok(1.0 / (1.0 / eq.contact_stiffness + 1.0 / model.axial.k2 + lpr * lpr / model.rotation.k1))
}

/// Steady sliding at constant screw speed `omega` (rad/s) under load `load_n` (N): the static
/// force balance plus the motion. Nut, rollers and screw thread translate at (L/2pi) omega, the
/// bristles sit at their steady deflection, and the torsion twist carries the friction torque
/// as well as the thread torque. Returns the state and the motor angle theta_in (rad) that keep
/// the contact displacements of the static equilibrium. The state drifts only along the rigid
/// motion, so the Jacobian there is the linearisation at the steady speed.
pub fn steady_sliding(model: &Model, load_n: f64, omega: f64) -> Result<(Vec<f64>, f64)> {
    let eq = solve(model, load_n, 0.0)?;
    let mut y = eq.y.clone();
    let lpr = model.lead_per_rad;
    let v = lpr * omega;
    y[state::P_S] = model.rotation.j_eq * omega;
    y[state::P_N] = model.axial.m_n * v;
    for k in 0..model.rollers {
        y[state::p_r(k)] = model.m_r * v;
    }
    let mut t_f = 0.0;
    if let Some(f) = model.friction.as_ref() {
        let src = eq.sources();
        let v_slide = f.sliding_per_rad * omega;
        let mu = f.lugre.stribeck(v_slide);
        let sgn = crate::friction::rolling::regularised_sign(omega, f.omega_sign);
        for k in 0..model.rollers {
            let [zs, _, zn, _] = model.contact_displacements(&eq.y, &src, k);
            let n_s = model.screw_contact(k, zs, 0.0).elastic_sum * model.normal_per_axial_screw;
            let n_n = model.nut_contact(k, zn, 0.0).elastic_sum * model.normal_per_axial_nut;
            let beta = f.lugre.steady_deflection(v_slide, n_s);
            y[state::beta(k)] = beta;
            t_f += f.roller(beta, v_slide, mu, sgn, n_s, n_n).torque;
        }
    }
    let phi0 = y[state::PHI];
    let phi = phi0 + t_f / model.rotation.k1;
    y[state::PHI] = phi;
    Ok((y, phi - phi0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;

    /// A contact across a play of +-b: zero inside, K (|x| - b)^(3/2) outside, with its slope.
    fn play(b: f64, k: f64) -> impl Fn(f64) -> (f64, f64) {
        move |x: f64| {
            let d = x.abs() - b;
            if d <= 0.0 {
                (0.0, 0.0)
            } else {
                (x.signum() * k * d * d.sqrt(), 1.5 * k * d.sqrt())
            }
        }
    }

    /// The root of K (x - b)^(3/2) = F across the play, from the play's centre and from either
    /// side (one start far beyond the play on the other side, whose Newton steps along the far
    /// branch end on the flat play), against the hand formula b + (F / K)^(2/3); every point
    /// evaluated lies within max(first reach, 3 |root - start|) of the start (the property the
    /// table lookups rely on). The root stops at 1e-12 of the load: measured 1.1e-13 relative, tolerance
    /// 1.1e-12.
    #[test]
    fn the_root_is_the_hand_formula_and_the_probes_stay_near_it() {
        let (b, k) = (2e-5, 4e9);
        for load in [1.0, 300.0, 3200.0, 16000.0, -800.0] {
            for (x0, scale) in [(0.0, 1e-6 + b), (3e-5, 1e-7), (-1e-5, 1e-9), (-1e-4, 1e-9)] {
                let far = RefCell::new(0.0f64);
                let f = |x: f64| {
                    let mut m = far.borrow_mut();
                    *m = m.max((x - x0).abs());
                    let (v, d) = play(b, k)(x);
                    (v - load, d)
                };
                let root = monotone_root(f, x0, scale, 1e-12 * load.abs()).unwrap();
                let want = load.signum() * (b + (load.abs() / k).powf(2.0 / 3.0));
                assert!(
                    (root - want).abs() <= 1.1e-12 * want.abs(),
                    "{root} vs {want}"
                );
                let bound = scale.max(3.0 * (want - x0).abs());
                assert!(*far.borrow() <= bound, "{} beyond {bound}", far.borrow());
            }
        }
    }

    /// A function that never changes sign has no root: `None`, not a point.
    #[test]
    fn no_sign_change_is_no_root() {
        assert_eq!(monotone_root(|_| (-1.0, 0.0), 0.0, 1e-6, 1e-9), None);
        assert_eq!(
            monotone_root(|x| (x.atan() + 2.0, 1.0 / (1.0 + x * x)), 0.0, 1.0, 1e-9),
            None
        );
    }
}
