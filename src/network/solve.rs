//! Statics of the thread network: Newton's method on the total potential with a backtracking
//! (Armijo) line search and a Levenberg shift, on a banded L D L^T factorisation (Cholesky
//! without square roots).
//!
//! The potential Pi(u) = sum springs k e^2/2 + sum flanks U(d) - F x_load is convex (each term
//! is a convex function of a linear map of u), so a Newton step on its Hessian is a descent
//! direction, and Armijo backtracking gives global convergence to the minimiser; near it the
//! steps are full and convergence is quadratic wherever the Hessian is non-singular (every
//! body in contact). Flat directions (a body all of whose contacts sit inside their gaps) get
//! the Levenberg shift mu I: the step is then zero along them, so such a body stays where the
//! start put it, centred in its gaps (the documented rule, A26). Convergence is on the force
//! residual: every node's out-of-balance force below 1e-12 of the load scale.

use super::{Network, FIXED};
use crate::error::{Error, Result};

/// A solved network.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The unknowns (m).
    pub u: Vec<f64>,
    /// External load F (N).
    pub load: f64,
    /// Net screw-roller contact forces (N), `[k * n + i]`, positive along the load.
    pub screw_force: Vec<f64>,
    /// Net roller-nut contact forces (N), `[k * n + i]`.
    pub nut_force: Vec<f64>,
    /// Sum of both flanks' loads of each screw-roller contact (N).
    pub screw_elastic: Vec<f64>,
    /// Sum of both flanks' loads of each roller-nut contact (N).
    pub nut_elastic: Vec<f64>,
    /// Displacement of the load node N_0 relative to the screw support D (m).
    pub deflection: f64,
    /// Largest flank penetration (m).
    pub max_penetration: f64,
    /// Total potential at the solution (J).
    pub energy: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// The banded Hessian at the solution (kept for the sensitivity solve).
    pub(crate) hessian: Vec<f64>,
}

/// Energy, gradient and (optionally) the banded Hessian at `u` under load `f`.
pub(crate) fn assemble(
    net: &Network,
    u: &[f64],
    f: f64,
    grad: &mut [f64],
    hess: Option<&mut [f64]>,
) -> f64 {
    let w1 = net.band + 1;
    grad.iter_mut().for_each(|g| *g = 0.0);
    let mut hess = hess;
    if let Some(h) = hess.as_deref_mut() {
        h.iter_mut().for_each(|x| *x = 0.0);
    }
    let mut energy = 0.0;
    let add = |hess: &mut Option<&mut [f64]>, a: usize, b: usize, k: f64| {
        let (va, vb) = (net.node_var[a], net.node_var[b]);
        if let Some(h) = hess.as_deref_mut() {
            if va != FIXED {
                h[va * w1] += k;
            }
            if vb != FIXED {
                h[vb * w1] += k;
            }
            if va != FIXED && vb != FIXED && va != vb {
                let (i, j) = if va < vb { (va, vb) } else { (vb, va) };
                h[i * w1 + (j - i)] -= k;
            } else if va != FIXED && va == vb {
                // Both ends on one rigid body: the relative terms cancel.
                h[va * w1] -= 2.0 * k;
            }
        }
    };
    for s in &net.springs {
        let e = net.x(u, s.b) - net.x(u, s.a) - s.rest;
        energy += 0.5 * s.k * e * e;
        let (va, vb) = (net.node_var[s.a], net.node_var[s.b]);
        if vb != FIXED {
            grad[vb] += s.k * e;
        }
        if va != FIXED {
            grad[va] -= s.k * e;
        }
        add(&mut hess, s.a, s.b, s.k);
    }
    for c in &net.contacts {
        let a = net.x(u, c.p) - net.x(u, c.q);
        let (dp, dm) = c.flanks(a);
        let (qp, tp, ep) = c.law.evaluate(dp);
        let (qm, tm, em) = c.law.evaluate(dm);
        energy += ep + em;
        let net_q = qp - qm;
        let (vp, vq) = (net.node_var[c.p], net.node_var[c.q]);
        if vp != FIXED {
            grad[vp] += net_q;
        }
        if vq != FIXED {
            grad[vq] -= net_q;
        }
        add(&mut hess, c.p, c.q, tp + tm);
    }
    let ln = super::node_nut(net.spec.threads, 0);
    let vl = net.node_var[ln];
    energy -= f * net.x(u, ln);
    if vl != FIXED {
        grad[vl] -= f;
    }
    energy
}

/// A solve that reaches the iteration limit is accepted when its force residual is below this
/// share of the largest force an element carries (A54).
pub const STALLED_RELATIVE: f64 = 1e-7;

/// The largest force any element of `net` carries at `u` (N): a spring's k e or a flank's
/// load.
fn carried(net: &Network, u: &[f64]) -> f64 {
    let springs = net
        .springs
        .iter()
        .map(|s| (s.k * (net.x(u, s.b) - net.x(u, s.a) - s.rest)).abs())
        .fold(0.0f64, f64::max);
    net.contacts.iter().fold(springs, |m, c| {
        let a = net.x(u, c.p) - net.x(u, c.q);
        let (dp, dm) = c.flanks(a);
        let (qp, _, _) = c.law.evaluate(dp);
        let (qm, _, _) = c.law.evaluate(dm);
        m.max(qp.abs()).max(qm.abs())
    })
}

/// The force residual that round-off alone leaves (N): a node force sums stiffness times
/// displacement differences, each carrying an error of about eps (|x_a| + |x_b|), so the floor
/// is a few eps times the largest Hessian diagonal times the largest displacement.
fn noise_floor(net: &Network, u: &[f64], raw: &[f64]) -> f64 {
    let w1 = net.band + 1;
    let dmax = (0..net.nvar).map(|i| raw[i * w1]).fold(0.0f64, f64::max);
    let xmax = (0..net.node_var.len())
        .map(|nd| net.x(u, nd).abs())
        .fold(0.0f64, f64::max);
    16.0 * f64::EPSILON * dmax * xmax
}

/// In-place banded factorisation H = L D L^T of a symmetric positive definite matrix stored as
/// rows of the upper band (`w1` = half-bandwidth + 1 entries per row, entries beyond the last
/// column zero); false when not positive definite. Row i keeps 1 / d_i on its diagonal and
/// L^T's unit-diagonal row beside it. Right-looking: each finished row updates the rows below
/// it along contiguous slices; no square roots, one division per row.
///
/// The networks' bandwidths are small (one roller's network 4 entries per row, five rollers'
/// 8), so those widths run the same row step ([`ldlt_row`]) with the width a constant, which
/// the compiler unrolls ([`band_ldlt_fixed`]): the same operations in the same order, so the
/// same factor to the bit (tested against the generic loop).
pub(crate) fn band_ldlt(h: &mut [f64], m: usize, w1: usize) -> bool {
    match w1 {
        2 => band_ldlt_fixed::<2>(h, m),
        3 => band_ldlt_fixed::<3>(h, m),
        4 => band_ldlt_fixed::<4>(h, m),
        5 => band_ldlt_fixed::<5>(h, m),
        6 => band_ldlt_fixed::<6>(h, m),
        7 => band_ldlt_fixed::<7>(h, m),
        8 => band_ldlt_fixed::<8>(h, m),
        9 => band_ldlt_fixed::<9>(h, m),
        _ => band_ldlt_generic(h, m, w1),
    }
}

/// [`band_ldlt`] for any width.
fn band_ldlt_generic(h: &mut [f64], m: usize, w1: usize) -> bool {
    let h = &mut h[..m * w1];
    (0..m).all(|i| ldlt_row(h, i, w1, w1.min(m - i)))
}

/// Row `i` of the factor in place (its `width` entries of a band `w1` wide): the pivot
/// inverted, the trailing band below it updated, the row scaled by the inverse; false where the
/// pivot is not positive and finite. The one step of the generic and the fixed-width loops.
#[inline(always)]
fn ldlt_row(h: &mut [f64], i: usize, w1: usize, width: usize) -> bool {
    let (head, tail) = h.split_at_mut((i + 1) * w1);
    let row = &mut head[i * w1..i * w1 + width];
    let d = row[0];
    if d <= 0.0 || !d.is_finite() {
        return false;
    }
    let inv = 1.0 / d;
    row[0] = inv;
    // Row i + a of the trailing band loses h_ia h_ib / d_i at its column b - a.
    for a in 1..width {
        let ha = row[a];
        if ha != 0.0 {
            let la = ha * inv;
            let below = &mut tail[(a - 1) * w1..(a - 1) * w1 + (width - a)];
            for (t, &hb) in below.iter_mut().zip(&row[a..width]) {
                *t -= la * hb;
            }
        }
    }
    for x in &mut row[1..] {
        *x *= inv;
    }
    true
}

/// [`band_ldlt_generic`] with the width `W` a constant: the rows with a full band below them
/// by [`ldlt_row`] at the constant width (unrolled once inlined), the last `W - 1` rows at
/// their own widths.
fn band_ldlt_fixed<const W: usize>(h: &mut [f64], m: usize) -> bool {
    let h = &mut h[..m * W];
    let full = m.saturating_sub(W - 1);
    (0..full).all(|i| ldlt_row(h, i, W, W)) && (full..m).all(|i| ldlt_row(h, i, W, W.min(m - i)))
}

/// Solves L D L^T x = b in place with the factor of [`band_ldlt`] (the small widths with the
/// width a constant, as there).
pub(crate) fn band_solve(h: &[f64], m: usize, w1: usize, b: &mut [f64]) {
    match w1 {
        2 => band_solve_fixed::<2>(h, m, b),
        3 => band_solve_fixed::<3>(h, m, b),
        4 => band_solve_fixed::<4>(h, m, b),
        5 => band_solve_fixed::<5>(h, m, b),
        6 => band_solve_fixed::<6>(h, m, b),
        7 => band_solve_fixed::<7>(h, m, b),
        8 => band_solve_fixed::<8>(h, m, b),
        9 => band_solve_fixed::<9>(h, m, b),
        _ => band_solve_generic(h, m, w1, b),
    }
}

/// [`band_solve`] for any width.
fn band_solve_generic(h: &[f64], m: usize, w1: usize, b: &mut [f64]) {
    let b = &mut b[..m];
    // L y = b, column-oriented: y_i final, then pushed into the rows below.
    for i in 0..m {
        forward_row(h, b, i, w1, w1.min(m - i));
    }
    // D z = y, then L^T x = z.
    for i in (0..m).rev() {
        back_row(h, b, i, w1, w1.min(m - i));
    }
}

/// Row `i` of L y = b (its `width` entries of a band `w1` wide): y_i pushed into the rows below.
#[inline(always)]
fn forward_row(h: &[f64], b: &mut [f64], i: usize, w1: usize, width: usize) {
    let row = &h[i * w1..i * w1 + width];
    let yi = b[i];
    for (bj, &l) in b[i + 1..i + width].iter_mut().zip(&row[1..]) {
        *bj -= l * yi;
    }
}

/// Row `i` of D z = y and L^T x = z (its `width` entries of a band `w1` wide).
#[inline(always)]
fn back_row(h: &[f64], b: &mut [f64], i: usize, w1: usize, width: usize) {
    let row = &h[i * w1..i * w1 + width];
    let s: f64 = row[1..]
        .iter()
        .zip(&b[i + 1..i + width])
        .map(|(l, x)| l * x)
        .sum();
    b[i] = b[i] * row[0] - s;
}

/// [`band_solve_generic`] with the width `W` a constant: the rows with a full band below them at
/// the constant width (unrolled once inlined), the last `W - 1` rows at their own widths.
fn band_solve_fixed<const W: usize>(h: &[f64], m: usize, b: &mut [f64]) {
    let b = &mut b[..m];
    let h = &h[..m * W];
    let full = m.saturating_sub(W - 1);
    for i in 0..full {
        forward_row(h, b, i, W, W);
    }
    for i in full..m {
        forward_row(h, b, i, W, W.min(m - i));
    }
    for i in (full..m).rev() {
        back_row(h, b, i, W, W.min(m - i));
    }
    for i in (0..full).rev() {
        back_row(h, b, i, W, W);
    }
}

/// Factorises the Hessian at `u` with the smallest Levenberg shift that makes it positive
/// definite (starting at 1e-12 of its largest diagonal).
fn factor(net: &Network, h: &mut Vec<f64>, raw: &[f64]) -> Result<()> {
    let m = net.nvar;
    let w1 = net.band + 1;
    let dmax = (0..m).map(|i| raw[i * w1]).fold(0.0f64, f64::max).max(1.0);
    let mut mu = 1e-12 * dmax;
    for _ in 0..40 {
        h.clear();
        h.extend_from_slice(raw);
        for i in 0..m {
            h[i * w1] += mu;
        }
        if band_ldlt(h, m, w1) {
            return Ok(());
        }
        mu *= 100.0;
    }
    Err(Error::Statics(
        "thread network: the Hessian stays singular".into(),
    ))
}

/// The unknowns with the bodies rigid: every roller node at `a_sr` (m) from the screw's and
/// every nut node at `a_sr + a_rn`.
fn rigid_bodies(net: &Network, a_sr: f64, a_rn: f64) -> Vec<f64> {
    let (n, nr) = (net.spec.threads, net.spec.rollers);
    let mut u = vec![0.0; net.nvar];
    for i in 0..n {
        for k in 0..nr {
            let v = net.node_var[super::node_roller(n, k, i)];
            if v != FIXED {
                u[v] = a_sr;
            }
        }
        let v = net.node_var[super::node_nut(n, i)];
        if v != FIXED {
            u[v] = a_sr + a_rn;
        }
    }
    u
}

/// A start: every contact at the penetration of the mean thread load, bodies otherwise rigid.
fn start(net: &Network, f: f64) -> Vec<f64> {
    let (n, nr) = (net.spec.threads, net.spec.rollers);
    let q = f / (n * nr).max(1) as f64;
    let signed = |law: &super::ContactLaw, gap: f64| -> f64 {
        if q > 0.0 {
            gap.max(0.0) + law.approach(q)
        } else if q < 0.0 {
            -(gap.max(0.0) + law.approach(-q))
        } else {
            0.0
        }
    };
    let nominal = |g: &[f64]| g.iter().sum::<f64>() / g.len().max(1) as f64;
    let a_sr = signed(&net.spec.law_screw, nominal(&net.spec.gaps_screw));
    let a_rn = signed(&net.spec.law_nut, nominal(&net.spec.gaps_nut));
    rigid_bodies(net, a_sr, a_rn)
}

/// A start for the condensed tables' ladder (`condense`): the bodies rigid, each interface's
/// rollers at the one offset a at which its contacts carry the external load, sum over the contacts of Q(a + s - g) - Q(-a - s - g) = f
/// ([`rigid_offset`]): with machining errors at a small load only the threads with the
/// smallest gaps touch, where a start from the mean gap would press half of them in by the
/// errors' spread.
pub(crate) fn rigid_start(net: &Network, f: f64) -> Vec<f64> {
    let (mut screw, mut nut) = (Vec::new(), Vec::new());
    for (j, c) in net.contacts.iter().enumerate() {
        if j % 2 == 0 {
            screw.push(*c);
        } else {
            nut.push(*c);
        }
    }
    let a_sr = rigid_offset(&screw, f);
    let a_rn = rigid_offset(&nut, f);
    rigid_bodies(net, a_sr, a_rn)
}

/// The common approach a (m) at which the rigid `contacts` carry the load `f` (N): the root of
/// the increasing sum of their flank loads, by Newton's method safeguarded by bisection within
/// a bracket grown from the contact that closes first; 0 without contacts or load.
fn rigid_offset(contacts: &[super::Contact], f: f64) -> f64 {
    if contacts.is_empty() || f == 0.0 {
        return 0.0;
    }
    let carried = |a: f64| -> (f64, f64) {
        contacts.iter().fold((0.0, 0.0), |(q, t), c| {
            let (dp, dm) = c.flanks(a);
            let (qp, tp) = c.law.load(dp);
            let (qm, tm) = c.law.load(dm);
            (q + qp - qm, t + tp + tm)
        })
    };
    // One contact alone carrying |f| bounds the root: every other contact only adds load.
    let reach = contacts[0].law.approach(f.abs());
    let first = if f > 0.0 {
        contacts
            .iter()
            .map(|c| c.gap - c.shift)
            .fold(f64::INFINITY, f64::min)
    } else {
        contacts
            .iter()
            .map(|c| -(c.gap + c.shift))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (mut lo, mut hi) = if f > 0.0 {
        (first.min(0.0) - reach, first + reach)
    } else {
        (first - reach, first.max(0.0) + reach)
    };
    // Grow the bracket until it holds the root (interference can put it outside).
    for _ in 0..60 {
        if carried(lo).0 <= f {
            break;
        }
        lo -= 2.0 * reach.max(hi - lo);
    }
    for _ in 0..60 {
        if carried(hi).0 >= f {
            break;
        }
        hi += 2.0 * reach.max(hi - lo);
    }
    let mut a = if f > 0.0 { hi } else { lo };
    for _ in 0..100 {
        let (q, t) = carried(a);
        let r = q - f;
        if r.abs() <= 1e-9 * f.abs() {
            break;
        }
        if r > 0.0 {
            hi = a;
        } else {
            lo = a;
        }
        let newton = if t > 0.0 { a - r / t } else { f64::NAN };
        a = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= 1e-15 * hi.abs().max(lo.abs()) {
            break;
        }
    }
    a
}

/// The equilibrium of `net` under external load `f` (N), from `start` (a previous solution's
/// unknowns) or from the mean-load estimate.
pub fn solve(net: &Network, f: f64, start_u: Option<&[f64]>) -> Result<Solution> {
    if !f.is_finite() {
        return Err(Error::bad("load", "not finite"));
    }
    let m = net.nvar;
    let w1 = net.band + 1;
    let mut u = match start_u {
        Some(s) if s.len() == m => s.to_vec(),
        _ => start(net, f),
    };
    let scale = f.abs().max(net.spec.preload).max(1.0);
    let tol = 1e-12 * scale;
    let mut g = vec![0.0; m];
    let mut g2 = vec![0.0; m];
    let mut raw = vec![0.0; m * w1];
    let mut raw2 = vec![0.0; m * w1];
    let mut h = Vec::with_capacity(m * w1);
    let mut step = vec![0.0; m];
    let mut trial = vec![0.0; m];
    let mut iterations = 0;
    let mut stalled = 0;
    let mut energy = assemble(net, &u, f, &mut g, Some(&mut raw));
    for it in 0..300 {
        iterations = it;
        if crate::cancel::requested() {
            return Err(Error::Interrupted);
        }
        let res = g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        if res <= tol || (res <= 1e-9 * scale && res <= noise_floor(net, &u, &raw)) {
            break;
        }
        factor(net, &mut h, &raw)?;
        step.iter_mut().zip(&g).for_each(|(s, gi)| *s = -gi);
        band_solve(&h, m, w1, &mut step);
        let slope: f64 = step.iter().zip(&g).map(|(s, gi)| s * gi).sum();
        let mut alpha = 1.0;
        let mut accepted = false;
        let mut trial_energy = energy;
        for _ in 0..60 {
            trial
                .iter_mut()
                .zip(u.iter().zip(&step))
                .for_each(|(t, (ui, si))| *t = ui + alpha * si);
            // The full step is usually accepted: assemble its Hessian with it, so that the next
            // iteration needs no second assembly.
            let with_h = if alpha == 1.0 {
                Some(&mut raw2[..])
            } else {
                None
            };
            let e = assemble(net, &trial, f, &mut g2, with_h);
            trial_energy = e;
            let res2 = g2.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            // Armijo, or (near the minimum, where the energy no longer resolves the decrease)
            // a smaller force residual.
            if e <= energy + 1e-4 * alpha * slope
                || (e <= energy + 1e-12 * energy.abs().max(1e-300) && res2 < res)
            {
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            return Err(Error::Statics(format!(
                "thread network: the line search stalled at a force residual of {res:.3e} N"
            )));
        }
        std::mem::swap(&mut u, &mut trial);
        // Round-off floor: a full step that no longer moves any unknown beyond a few ulps.
        let umax = u.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let smax = step.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let floor = alpha == 1.0 && smax <= 64.0 * f64::EPSILON * umax;
        if alpha == 1.0 {
            energy = trial_energy;
            std::mem::swap(&mut g, &mut g2);
            std::mem::swap(&mut raw, &mut raw2);
        } else {
            energy = assemble(net, &u, f, &mut g, Some(&mut raw));
        }
        let res_new = g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        // Round-off floor reached (no unknown moves, or a full Newton step no longer lowers
        // the residual): accept what is within 1e-9 of the load scale, or within the floor
        // itself when the load is so small that round-off is larger (a tabulation's near-zero
        // loads on very stiff bodies).
        stalled = if res_new >= 0.5 * res { stalled + 1 } else { 0 };
        if (floor || (alpha == 1.0 && res_new >= res) || stalled >= 5)
            && res_new <= (1e-9 * scale).max(4.0 * noise_floor(net, &u, &raw))
        {
            break;
        }
        if it == 299 {
            // After the iteration limit the test is relative to the loads the network carries
            // (its largest element force, A54): a residual of 1e-7 of it moves no reported
            // figure, while the load scale alone (the external load, or the preload) can be
            // far below what the preloaded double nut's elements carry.
            let res = g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let carried = carried(net, &u).max(scale);
            if res > (STALLED_RELATIVE * carried).max(4.0 * noise_floor(net, &u, &raw)) {
                return Err(Error::Statics(format!(
                    "thread network: no convergence (force residual {res:.3e} N, {:.1e} of the largest element force {carried:.3e} N)",
                    res / carried
                )));
            }
        }
    }
    Ok(finish(net, u, f, energy, iterations, raw))
}

fn finish(
    net: &Network,
    u: Vec<f64>,
    f: f64,
    energy: f64,
    iterations: usize,
    hessian: Vec<f64>,
) -> Solution {
    let (n, nr) = (net.spec.threads, net.spec.rollers);
    let mut screw_force = vec![0.0; n * nr];
    let mut nut_force = vec![0.0; n * nr];
    let mut screw_elastic = vec![0.0; n * nr];
    let mut nut_elastic = vec![0.0; n * nr];
    let mut pen: f64 = 0.0;
    for (j, c) in net.contacts.iter().enumerate() {
        let a = net.x(&u, c.p) - net.x(&u, c.q);
        let (dp, dm) = c.flanks(a);
        let (qp, _) = c.law.load(dp);
        let (qm, _) = c.law.load(dm);
        pen = pen.max(dp).max(dm);
        // Contacts are pushed per roller and thread as (screw, nut) pairs.
        let idx = j / 2;
        if j % 2 == 0 {
            screw_force[idx] = qp - qm;
            screw_elastic[idx] = qp + qm;
        } else {
            nut_force[idx] = qp - qm;
            nut_elastic[idx] = qp + qm;
        }
    }
    let attach = match net.spec.mounting {
        crate::params::Mounting::SameEnd => 0,
        crate::params::Mounting::OppositeEnds => n - 1,
    };
    let deflection = net.x(&u, super::node_nut(n, 0)) - net.x(&u, super::node_screw(n, attach));
    Solution {
        u,
        load: f,
        screw_force,
        nut_force,
        screw_elastic,
        nut_elastic,
        deflection,
        max_penetration: pen.max(0.0),
        energy,
        iterations,
        hessian,
    }
}

/// Tangent network stiffness dF/dD at a solution (N/m), D the load node's displacement.
pub fn stiffness(net: &Network, sol: &Solution) -> Result<f64> {
    // No flank touching at all: only the Levenberg shift would hold the bodies.
    let touching = net.contacts.iter().any(|c| {
        let a = net.x(&sol.u, c.p) - net.x(&sol.u, c.q);
        let (dp, dm) = c.flanks(a);
        dp > 0.0 || dm > 0.0
    });
    if !touching {
        return Err(Error::NoStiffness(
            "no thread is in contact (clearance with no load and no preload): the static stiffness is zero".into(),
        ));
    }
    let d = sensitivity(net, sol)?;
    let ln = super::node_nut(net.spec.threads, 0);
    let v = net.node_var[ln];
    let dd = if v == FIXED { 0.0 } else { d[v] };
    if dd > 0.0 && dd.is_finite() {
        Ok(1.0 / dd)
    } else {
        Err(Error::NoStiffness(
            "no thread is in contact (clearance with no load and no preload): the static stiffness is zero".into(),
        ))
    }
}

/// du/dF at a solution: the Hessian solved against the load vector (m/N per unknown).
pub fn sensitivity(net: &Network, sol: &Solution) -> Result<Vec<f64>> {
    let m = net.nvar;
    let w1 = net.band + 1;
    let mut h = Vec::with_capacity(m * w1);
    if sol.hessian.len() == m * w1 {
        factor(net, &mut h, &sol.hessian)?;
    } else {
        let mut g = vec![0.0; m];
        let mut raw = vec![0.0; m * w1];
        assemble(net, &sol.u, sol.load, &mut g, Some(&mut raw));
        factor(net, &mut h, &raw)?;
    }
    let mut b = vec![0.0; m];
    let ln = super::node_nut(net.spec.threads, 0);
    let v = net.node_var[ln];
    if v != FIXED {
        b[v] = 1.0;
    }
    band_solve(&h, m, w1, &mut b);
    Ok(b)
}

/// Total potential (J) of `net` at unknowns `u` under load `f` (N).
pub fn energy(net: &Network, u: &[f64], f: f64) -> f64 {
    let mut g = vec![0.0; net.nvar];
    assemble(net, u, f, &mut g, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rigid offset carries the load: with equal gaps each of m contacts carries f / m, so
    /// a = g + approach(f / m) (the law's own inverse, written as the Hertz and tooth terms
    /// here); with spread gaps and shifts, either sign of the load and an interference, the
    /// flank loads at the offset sum to f within 1e-9 of it (the iteration's own stop), or of
    /// 1e-7 times the flank loads where the interference's flanks carry much more than f.
    #[test]
    fn the_rigid_offset_carries_the_load() {
        use super::super::{Contact, ContactLaw};
        let (k, c) = (1.2e10, 2e-10);
        let law = ContactLaw::new(k, c);
        let contact = |gap: f64, shift: f64| Contact {
            p: 0,
            q: 1,
            law,
            gap,
            shift,
        };
        let m = 8;
        let equal: Vec<Contact> = (0..m).map(|_| contact(3e-6, 0.0)).collect();
        for f in [1e-3, 50.0, 4000.0] {
            let q = f / m as f64;
            let hand = 3e-6 + (q / k).powf(2.0 / 3.0) + c * q;
            let a = rigid_offset(&equal, f);
            assert!(((a - hand) / hand).abs() < 1e-9, "{a:e} vs {hand:e}");
        }
        let spread: Vec<Contact> = (0..m)
            .map(|i| contact(-1e-6 + 0.4e-6 * i as f64, 0.2e-6 * (i % 3) as f64))
            .collect();
        for f in [1e-6, 3.0, 800.0, -5.0, -2500.0] {
            let a = rigid_offset(&spread, f);
            let (carried, total) = spread.iter().fold((0.0, 0.0), |(q, t), c| {
                let (dp, dm) = c.flanks(a);
                let (qp, qm) = (c.law.load(dp).0, c.law.load(dm).0);
                (q + qp - qm, t + qp + qm)
            });
            // Against f, or against the flank loads where the interference's opposing flanks
            // carry far more than f (their rounding then sets the floor).
            let scale = f.abs().max(1e-7 * total);
            assert!(
                (carried - f).abs() <= 1e-9 * scale,
                "f {f}: {carried} ({total})"
            );
        }
    }

    /// A symmetric positive definite band matrix of `m` rows and half-bandwidth `w1 - 1` (rows of
    /// the upper band), diagonally dominant, from a fixed sequence of pseudo-random entries.
    fn spd_band(m: usize, w1: usize, seed: u64) -> Vec<f64> {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut h = vec![0.0; m * w1];
        for i in 0..m {
            for a in 1..w1.min(m - i) {
                h[i * w1 + a] = next() * 1e9;
            }
        }
        for i in 0..m {
            // Dominance: the diagonal above the sum of its row's and column's off-diagonal moduli.
            let mut s = 0.0;
            for a in 1..w1 {
                if i + a < m {
                    s += h[i * w1 + a].abs();
                }
                if i >= a {
                    s += h[(i - a) * w1 + a].abs();
                }
            }
            h[i * w1] = s + 1e9 * (1.0 + next().abs());
        }
        h
    }

    #[test]
    fn fixed_width_factor_and_solve_equal_the_generic_ones_to_the_bit() {
        for w1 in 2..=9 {
            for m in [1, 2, w1 - 1, w1, w1 + 1, 59, 60] {
                if m == 0 {
                    continue;
                }
                let raw = spd_band(m, w1, (w1 * 100 + m) as u64);
                let (mut a, mut b) = (raw.clone(), raw.clone());
                assert!(band_ldlt(&mut a, m, w1));
                assert!(band_ldlt_generic(&mut b, m, w1));
                assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
                let rhs: Vec<f64> = (0..m).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
                let (mut x, mut y) = (rhs.clone(), rhs.clone());
                band_solve(&a, m, w1, &mut x);
                band_solve_generic(&b, m, w1, &mut y);
                assert!(x.iter().zip(&y).all(|(p, q)| p.to_bits() == q.to_bits()));
                // And the solve solves: H x = b to round-off (a second, independent check).
                let mut hx = vec![0.0; m];
                for i in 0..m {
                    hx[i] += raw[i * w1] * x[i];
                    for a in 1..w1.min(m - i) {
                        hx[i] += raw[i * w1 + a] * x[i + a];
                        hx[i + a] += raw[i * w1 + a] * x[i];
                    }
                }
                let scale = rhs.iter().fold(1.0f64, |s, v| s.max(v.abs()));
                for (p, q) in hx.iter().zip(&rhs) {
                    assert!((p - q).abs() <= 1e-9 * scale, "w1 {w1} m {m}: {p} vs {q}");
                }
            }
        }
    }

    #[test]
    fn a_matrix_that_is_not_positive_definite_is_refused_at_every_width() {
        for w1 in 2..=10 {
            let m = 12;
            let mut h = spd_band(m, w1, 7);
            h[5 * w1] = -1.0;
            assert!(!band_ldlt(&mut h, m, w1));
        }
    }
}
