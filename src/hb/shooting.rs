//! Shooting: a periodic solution as a fixed point of the one-period map, y0 = Phi(y0, w), found
//! by Newton's method with the monodromy dPhi/dy0 as its Jacobian, and traced in frequency by
//! pseudo-arclength continuation on (y0, ln w) (docs/hb.md, "Shooting"; docs/model.md A38).
//!
//! Harmonic balance represents the response by H harmonics; where the nut crosses its play and
//! strikes the flanks, the impacts ring at the nut and roller modes, harmonics 100 to 3000 of a
//! 10 Hz forcing, which no practical H resolves (docs/hb.md). Shooting integrates the full
//! model over one period instead, so it resolves the impacts as the time runs of `stiffness`
//! do, and it keeps what the balance gives beyond a time run: Newton converges to unstable
//! orbits too, the monodromy's eigenvalues are the Floquet multipliers of the orbit found, and
//! the branch passes folds.
//!
//! **The map on a frozen mesh.** Each period is integrated in the forcing phase tau = w t over
//! [0, 2 pi], dy/dtau = g(y, tau) / w. An adaptive integrator's accept and reject decisions make
//! its end state a discontinuous function of the start (jumps of the order of its tolerance),
//! which Newton and the continuation's step control cannot pass (measured: 1e-5 of the states'
//! half ranges at rtol 1e-6, docs/hb.md). So one adaptive run from the predicted orbit chooses
//! the mesh in tau ([`reference`]), and every evaluation of the map while that orbit is
//! corrected reuses it ([`crate::solver::dopri5::integrate_mesh`]): the map is then as smooth
//! as the model's right-hand side, Newton converges at its proper rate to the discrete orbit,
//! and its accuracy is that of the adaptive run that chose the mesh.
//!
//! The map's derivatives come from one integration of the solution with its variational
//! equation on the same mesh where the system's Jacobian is exact (the model's, docs/model.md
//! A60), else from n copies offset along each state and one copy at w (1 + eps), all on the
//! same mesh (internal numerical differentiation).

use super::Periodic;
use crate::solver::{dopri5, Control, OdeSystem, Options, SolverError};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::TAU;

/// Below this frequency component of the unit tangent the branch counts as near a fold, and
/// the step floor (`TraceSettings::min_dlog_f`) stops growing.
pub const FOLD_TANGENT: f64 = 0.1;

/// Singular values of the scaled I - M below this share of the largest count as zero in the
/// fixed-frequency Newton step (a zero mode leaves its state where the start put it).
pub const NEUTRAL_CUTOFF: f64 = 1e-9;

/// Relative offset of the frequency copy (the derivative of the map with respect to ln w).
const FREQ_EPS: f64 = 1e-7;

/// Relative offset of the state copies, of each state's scale.
const STATE_EPS: f64 = 1e-7;

/// The system in the forcing phase: dy/dtau = g(y, tau) / w.
struct InPhase<'a, S: ?Sized> {
    sys: &'a S,
    omega: f64,
}

impl<S: Periodic + ?Sized> OdeSystem for InPhase<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&self, tau: f64, y: &[f64], dy: &mut [f64]) {
        self.sys.rhs(y, tau, dy);
        dy.iter_mut().for_each(|d| *d /= self.omega);
    }
}

/// Largest step in the phase (rad): eight steps a period at least, as the time runs'
/// `h_max <= T / 8`.
const MAX_PHASE_STEP: f64 = TAU / 8.0;

/// `opts` (time units) converted to the phase at `omega` (rad/s).
fn in_phase(opts: &Options, omega: f64) -> Options {
    let mut o = opts.clone();
    o.h_init = None;
    o.h_max = (opts.h_max * omega).min(MAX_PHASE_STEP);
    o.h_min = opts.h_min * omega;
    o
}

/// One adaptive period from `y0` at `omega`: the mesh it chose and what it saw.
#[derive(Debug, Clone)]
pub struct Reference {
    /// Accepted step ends in tau, from 0 to 2 pi (rad).
    pub mesh: Vec<f64>,
    /// State at tau = 2 pi (state units).
    pub end: Vec<f64>,
    /// Half the range (max - min) / 2 of every state over the period, from the step ends.
    pub half_range: Vec<f64>,
}

/// One adaptive period of the solution alone from `y0` at `omega` (rad/s), with `opts` in time
/// units: the mesh for [`period_map`] and [`end_on_mesh`].
pub fn reference<S: Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    opts: &Options,
) -> Result<Reference, SolverError> {
    let ode = InPhase { sys, omega };
    let mut y = y0.to_vec();
    let (mut lo, mut hi) = (y0.to_vec(), y0.to_vec());
    let mut mesh = vec![0.0];
    dopri5::integrate(&ode, 0.0, &mut y, TAU, &in_phase(opts, omega), |sv| {
        mesh.push(sv.t1);
        for (i, v) in sv.y1.iter().enumerate() {
            lo[i] = lo[i].min(*v);
            hi[i] = hi[i].max(*v);
        }
        Control::Continue
    })?;
    let half_range = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (b - a)).collect();
    Ok(Reference {
        mesh,
        end: y,
        half_range,
    })
}

/// The state after one period from `y0` at `omega` on the phase mesh `mesh`.
pub fn end_on_mesh<S: Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    mesh: &[f64],
) -> Result<Vec<f64>, SolverError> {
    let mut y = y0.to_vec();
    dopri5::integrate_mesh(&InPhase { sys, omega }, &mut y, mesh)?;
    Ok(y)
}

/// The one-period map of a [`Periodic`] system and its derivatives.
#[derive(Debug, Clone)]
pub struct PeriodMap {
    /// Phi(y0, w): the state after one period (state units).
    pub end: Vec<f64>,
    /// Monodromy dPhi/dy0, row-major n x n.
    pub monodromy: Vec<f64>,
    /// dPhi/d ln w (state units).
    pub d_log_omega: Vec<f64>,
}

/// The map over one period at `omega` (rad/s) from `y0` (the state at tau = 0) on the phase
/// mesh `mesh`, with its derivatives: by the variational equation where the system's Jacobian
/// is exact ([`Periodic::exact_jacobian_pattern`], [`variational_period_map`]), else by
/// differences of perturbed copies ([`difference_period_map`]).
pub fn period_map<S: Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    mesh: &[f64],
) -> Result<PeriodMap, SolverError> {
    match sys.exact_jacobian_pattern() {
        Some(pattern) => variational_period_map(sys, &pattern, y0, omega, mesh),
        None => difference_period_map(sys, y0, omega, mesh),
    }
}

/// The solution with its sensitivities in the phase: y' = g / w, W' = J W / w (W = dy/dy0,
/// W(0) = I) and s' = (J s - g) / w (s = dy/d ln w, s(0) = 0), J over its `pattern`. The
/// state is y followed by the n x (n + 1) matrix [W s] stored by rows.
struct VariationalInPhase<'a, S: ?Sized> {
    sys: &'a S,
    omega: f64,
    pattern: &'a [(usize, usize)],
    /// The Jacobian's buffer, n x n, reused by every stage (no allocation in the RHS).
    jac: std::cell::RefCell<Vec<f64>>,
}

impl<S: Periodic + ?Sized> OdeSystem for VariationalInPhase<'_, S> {
    fn dim(&self) -> usize {
        let n = self.sys.dim();
        n * (n + 2)
    }
    fn rhs(&self, tau: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.sys.dim();
        let (y0, w) = y.split_at(n);
        let (g, dw) = dy.split_at_mut(n);
        let mut jac = self.jac.borrow_mut();
        self.sys.rhs_and_jacobian(y0, tau, g, &mut jac);
        let inv = 1.0 / self.omega;
        let cols = n + 1;
        dw.fill(0.0);
        super::sparse_product_rows(self.pattern, &jac, n, cols, w, inv, dw);
        for i in 0..n {
            dw[i * cols + n] -= g[i] * inv;
            g[i] *= inv;
        }
    }
}

/// [`period_map`] by the variational equation on the mesh (issue 27 item 2): the solution, its
/// n x n sensitivity to the start and its sensitivity to ln w in one integration. An explicit
/// Runge-Kutta step applied to the variational equation is the derivative of the same step
/// applied to the solution, so on a fixed mesh this is the exact derivative of the discrete
/// map that [`end_on_mesh`] evaluates (the differences approximate it to about 1e-7).
pub fn variational_period_map<S: Periodic + ?Sized>(
    sys: &S,
    pattern: &[(usize, usize)],
    y0: &[f64],
    omega: f64,
    mesh: &[f64],
) -> Result<PeriodMap, SolverError> {
    let n = sys.dim();
    let cols = n + 1;
    let mut y = vec![0.0; n * (n + 2)];
    y[..n].copy_from_slice(y0);
    for r in 0..n {
        y[n + r * cols + r] = 1.0;
    }
    let ode = VariationalInPhase {
        sys,
        omega,
        pattern,
        jac: std::cell::RefCell::new(vec![0.0; n * n]),
    };
    dopri5::integrate_mesh(&ode, &mut y, mesh)?;
    // [W s] is stored by rows: row r holds d y_r / d y0_c for c < n, then d y_r / d ln w.
    let ws = &y[n..];
    let monodromy = (0..n * n).map(|rc| ws[rc / n * cols + rc % n]).collect();
    Ok(PeriodMap {
        end: y[..n].to_vec(),
        monodromy,
        d_log_omega: (0..n).map(|r| ws[r * cols + n]).collect(),
    })
}

/// [`period_map`] by internal numerical differentiation: n copies offset along each state and
/// one at w (1 + eps), all on the same mesh (the method for systems without an exact
/// Jacobian, and the reference of the tests).
pub fn difference_period_map<S: Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    mesh: &[f64],
) -> Result<PeriodMap, SolverError> {
    use rayon::prelude::*;
    let n = sys.dim();
    let h: Vec<f64> = (0..n).map(|i| STATE_EPS * sys.scale(i)).collect();
    // On a fixed mesh the copies are independent integrations: in parallel, each the same
    // arithmetic whatever the thread count.
    let ends: Vec<Vec<f64>> = (0..n + 2)
        .into_par_iter()
        .map(|c| {
            let mut y = y0.to_vec();
            if (1..=n).contains(&c) {
                y[c - 1] += h[c - 1];
            }
            let w = if c == n + 1 {
                omega * (1.0 + FREQ_EPS)
            } else {
                omega
            };
            dopri5::integrate_mesh(&InPhase { sys, omega: w }, &mut y, mesh).map(|_| y)
        })
        .collect::<Result<_, _>>()?;
    let end = ends[0].clone();
    let monodromy = (0..n * n)
        .map(|rc| {
            let (r, c) = (rc / n, rc % n);
            (ends[c + 1][r] - end[r]) / h[c]
        })
        .collect();
    let d_log_omega = (0..n)
        .map(|r| (ends[n + 1][r] - end[r]) / FREQ_EPS)
        .collect();
    Ok(PeriodMap {
        end,
        monodromy,
        d_log_omega,
    })
}

/// Size of a cycle residual `r` (or of any state difference): the largest |r_i| / scale_i;
/// infinite where any entry is not finite (`f64::max` would drop a NaN, and a period whose
/// states all went NaN would count as converged: issue 25's branch point with f and k null).
pub fn residual_norm(r: &[f64], scale: &[f64]) -> f64 {
    r.iter()
        .zip(scale)
        .map(|(ri, s)| (ri / s).abs())
        .fold(0.0, |a, v| {
            if v.is_finite() {
                a.max(v)
            } else {
                f64::INFINITY
            }
        })
}

/// Scale of every state from a reference period: its half range, at least its typical
/// magnitude ([`Periodic::scale`]), so that residuals and arclength weigh the states by how
/// much they move.
pub fn scales_of<S: Periodic + ?Sized>(sys: &S, r: &Reference) -> Vec<f64> {
    r.half_range
        .iter()
        .enumerate()
        .map(|(i, v)| v.max(sys.scale(i)))
        .collect()
}

/// The Newton step d of (I - M) d = r, M the monodromy (row-major n x n), solved in the
/// scaled states (rows and columns by `scale`) by a singular value decomposition whose
/// singular values below [`NEUTRAL_CUTOFF`] of the largest count as zero.
fn newton_step(monodromy: &[f64], r: &[f64], scale: &[f64]) -> Option<Vec<f64>> {
    let n = scale.len();
    let a = DMatrix::from_fn(n, n, |i, j| {
        (f64::from(u8::from(i == j)) - monodromy[i * n + j]) * scale[j] / scale[i]
    });
    let b = DVector::from_iterator(n, r.iter().zip(scale).map(|(x, s)| x / s));
    let svd = a.svd(true, true);
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    if !(smax > 0.0 && smax.is_finite()) {
        return None;
    }
    let x = svd.solve(&b, NEUTRAL_CUTOFF * smax).ok()?;
    Some((0..n).map(|j| x[j] * scale[j]).collect())
}

/// A periodic orbit found by shooting.
#[derive(Debug, Clone)]
pub struct Orbit {
    /// State at tau = 0 (state units).
    pub y0: Vec<f64>,
    /// Forcing frequency w (rad/s).
    pub omega: f64,
    /// The map at `y0` on `mesh` (its monodromy gives the Floquet multipliers).
    pub map: PeriodMap,
    /// Iterations of the corrector (Newton or chord).
    pub iterations: usize,
    /// Cycle residual |Phi(y0) - y0| relative to the scales at the returned `y0`.
    pub residual: f64,
}

/// Settings of the shooting Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootSettings {
    /// Converged when the cycle residual is at most this share of every state's scale.
    pub tol: f64,
    /// Newton iterations at most.
    pub max_iterations: usize,
}

impl Default for ShootSettings {
    fn default() -> Self {
        ShootSettings {
            tol: 1e-8,
            max_iterations: 12,
        }
    }
}

/// Newton on y0 - Phi(y0) = 0 at `omega` from `y` on the fixed `mesh`.
fn newton_on_mesh<S: Periodic + ?Sized>(
    sys: &S,
    omega: f64,
    mut y: Vec<f64>,
    mesh: &[f64],
    scale: &[f64],
    set: &ShootSettings,
) -> Result<Orbit, String> {
    let mut best: Option<(f64, Vec<f64>, PeriodMap)> = None;
    for it in 0..=set.max_iterations {
        let map = period_map(sys, &y, omega, mesh).map_err(|e| e.to_string())?;
        let r: Vec<f64> = map.end.iter().zip(&y).map(|(e, s)| e - s).collect();
        let res = residual_norm(&r, scale);
        if res <= set.tol {
            return Ok(Orbit {
                y0: y,
                omega,
                map,
                iterations: it,
                residual: res,
            });
        }
        if best.as_ref().is_none_or(|b| res < b.0) {
            best = Some((res, y.clone(), map.clone()));
        }
        if it == set.max_iterations || !res.is_finite() {
            // Where the map is not smooth at the orbit (a contact grazing there) Newton
            // converges slowly: an iterate within STALL_FACTOR tolerances is accepted, as the
            // harmonic balance's stalled Newton (A36).
            let (b, yb, mb) = best.expect("one iterate");
            if b <= super::continuation::STALL_FACTOR * set.tol {
                return Ok(Orbit {
                    y0: yb,
                    omega,
                    map: mb,
                    iterations: it,
                    residual: b,
                });
            }
            return Err(format!(
                "no periodic orbit after {it} Newton iterations (cycle residual {res:.3e} of the scales, best {b:.3e}, worst state {})",
                crate::model::state::name(worst_state(&r, scale))
            ));
        }
        // (I - M) d = Phi(y) - y.
        let d = newton_step(&map.monodromy, &r, scale).ok_or("the monodromy is not finite")?;
        y.iter_mut().zip(&d).for_each(|(yi, di)| *yi += di);
    }
    unreachable!("the loop returns")
}

/// The periodic orbit at `omega` (rad/s) near `start` by Newton's method on y0 - Phi(y0) = 0,
/// on the mesh of an adaptive period from `start` (`opts`, time units). When Newton moved the
/// start by more than the first iterate, the mesh is chosen again from the orbit found and the
/// orbit corrected once more on it, so that the mesh is the orbit's own.
pub fn solve<S: Periodic + ?Sized>(
    sys: &S,
    omega: f64,
    start: &[f64],
    opts: &Options,
    set: &ShootSettings,
) -> Result<Orbit, String> {
    solve_or_scales(sys, omega, start, opts, set).map_err(|f| f.message)
}

/// Why [`solve_or_scales`] found no orbit, with the scales of its start.
#[derive(Debug, Clone, PartialEq)]
pub struct NoOrbit {
    /// What failed, and where.
    pub message: String,
    /// The scales of the adaptive period from the start ([`scales_of`], state units): what the
    /// caller measures the start's repetitions against (`vibro::settled_response`); empty where
    /// that period could not be integrated.
    pub scale: Vec<f64>,
}

/// [`solve`], with the scales of the start where it fails (the same operations: `solve` is
/// this without them).
pub fn solve_or_scales<S: Periodic + ?Sized>(
    sys: &S,
    omega: f64,
    start: &[f64],
    opts: &Options,
    set: &ShootSettings,
) -> Result<Orbit, NoOrbit> {
    let rf = reference(sys, start, omega, opts).map_err(|e| NoOrbit {
        message: e.to_string(),
        scale: Vec::new(),
    })?;
    let scale = scales_of(sys, &rf);
    let failed = |message: String| NoOrbit {
        message,
        scale: scale.clone(),
    };
    let o = newton_on_mesh(sys, omega, start.to_vec(), &rf.mesh, &scale, set).map_err(failed)?;
    if o.iterations <= 1 {
        return Ok(o);
    }
    let rf2 = reference(sys, &o.y0, omega, opts).map_err(|e| failed(e.to_string()))?;
    let scale2 = scales_of(sys, &rf2);
    let again = newton_on_mesh(sys, omega, o.y0, &rf2.mesh, &scale2, set).map_err(failed)?;
    Ok(Orbit {
        iterations: o.iterations + again.iterations,
        ..again
    })
}

/// A restart rule of [`trace`]: the state at tau = 0 from which a restart at w (rad/s) shoots,
/// from the state reached so far.
pub type Restart<'a> = dyn Fn(&[f64], f64) -> Result<Vec<f64>, String> + 'a;

/// A time run whose state comes back after a period (or, for `vibro::settled_response`, after
/// any of its last few periods) no nearer than this share of its scales is not periodic: no
/// orbit is shot for from it ([`TraceSettings::aperiodic`]'s default).
pub const APERIODIC: f64 = 0.05;

/// Settings of a shooting branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceSettings {
    /// Corrector convergence: the cycle residual at most this share of every state's scale.
    pub tol: f64,
    /// Largest step in ln w.
    pub max_dlog_f: f64,
    /// Smallest arclength step before the branch stops (scaled units).
    pub min_step: f64,
    /// Largest arclength step (scaled units).
    pub max_step: f64,
    /// Points at most.
    pub max_points: usize,
    /// Iterations of one corrector at most (each one period of the solution alone).
    pub max_chord: usize,
    /// Fresh Jacobians of one corrector at most.
    pub max_newton: usize,
    /// Halvings of the step before the branch restarts.
    pub max_halvings: usize,
    /// The step after a converged orbit is at least the arclength of this step in ln w.
    pub min_dlog_f: f64,
    /// Step in ln w of a restart past a point where the corrector fails at the smallest step.
    pub restart_dlog_f: f64,
    /// Periods settled from the last orbit before a restart shoots.
    pub restart_periods: usize,
    /// Widest gap in ln w that restarts may step over before the branch stops.
    pub max_gap_dlog_f: f64,
    /// A restart's time run whose state changes over one period by more than this share of
    /// the half ranges is not periodic, and no orbit is shot for from it.
    pub aperiodic: f64,
}

impl Default for TraceSettings {
    fn default() -> Self {
        TraceSettings {
            tol: 1e-8,
            max_dlog_f: 0.02,
            min_step: 1e-5,
            max_step: 2.0,
            max_points: 1000,
            max_chord: 16,
            max_newton: 4,
            max_halvings: 3,
            min_dlog_f: 0.002,
            restart_dlog_f: 0.01,
            restart_periods: 4,
            max_gap_dlog_f: 0.4,
            aperiodic: APERIODIC,
        }
    }
}

/// A branch of orbits traced by shooting.
#[derive(Debug, Clone)]
pub struct ShootBranch {
    /// Orbits in arclength order, each with its map evaluated at the orbit.
    pub orbits: Vec<Orbit>,
    /// Indices of the orbits nearest a fold (the frequency turns back there).
    pub folds: Vec<usize>,
    /// Indices of the orbits where the branch was restarted past a non-smooth point.
    pub restarts: Vec<usize>,
    /// Frequency intervals (Hz) where restarts found no orbit of one period.
    pub gaps: Vec<(f64, f64)>,
    /// Whether the branch reached `omega_hi`.
    pub converged: bool,
    /// Why it stopped early.
    pub reason: Option<String>,
    /// Map evaluations with copies (each about n + 2 periods) and single periods integrated.
    pub work: (usize, usize),
}

/// The bordered Jacobian of the continuation at an orbit, scaled: rows 0..n are
/// [M - I, dPhi/d ln w] with the states scaled by `scale`, row n is the tangent `t`.
fn bordered(map: &PeriodMap, scale: &[f64], t: &[f64]) -> DMatrix<f64> {
    let n = scale.len();
    DMatrix::from_fn(n + 1, n + 1, |r, c| {
        if r == n {
            t[c]
        } else if c == n {
            map.d_log_omega[r] / scale[r]
        } else {
            let id = if r == c { 1.0 } else { 0.0 };
            (map.monodromy[r * n + c] - id) * scale[c] / scale[r]
        }
    })
}

/// The unit tangent at an orbit, oriented along `prev` (scaled states, then ln w): the
/// solution of the bordered system with right-hand side (0, 1).
fn tangent(map: &PeriodMap, scale: &[f64], prev: &[f64]) -> Option<Vec<f64>> {
    let n = scale.len();
    let a = bordered(map, scale, prev);
    let mut b = DVector::zeros(n + 1);
    b[n] = 1.0;
    let x = a.lu().solve(&b)?;
    let norm = x.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return None;
    }
    let x = x / norm;
    let dot: f64 = x.iter().zip(prev).map(|(a, b)| a * b).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    Some(x.iter().map(|v| v * sign).collect())
}

/// The scaled point (y / scale, ln w) as unscaled state and frequency.
fn unscale(z: &[f64], scale: &[f64]) -> (Vec<f64>, f64) {
    let n = scale.len();
    ((0..n).map(|i| z[i] * scale[i]).collect(), z[n].exp())
}

/// The state after `periods` periods at `omega` (rad/s) from `y0` (adaptive, `opts` in time
/// units).
pub fn settle<S: Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    periods: usize,
    opts: &Options,
) -> Result<Vec<f64>, SolverError> {
    settle_with_ends(sys, y0, omega, periods, opts, 0).map(|(y, _)| y)
}

/// [`settle`], with the states at the ends of the last `k` periods before its end (dense
/// output of the same steps: the final state is `settle`'s to the bit); `ends[j]` is the state
/// j + 1 periods before the end (fewer where `periods` <= `k`).
pub fn settle_with_ends<S: Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    periods: usize,
    opts: &Options,
    k: usize,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), SolverError> {
    let mut y = y0.to_vec();
    let ode = InPhase { sys, omega };
    let targets: Vec<f64> = (1..=k.min(periods.saturating_sub(1)))
        .map(|j| TAU * (periods - j) as f64)
        .collect();
    let mut ends = vec![vec![0.0; y.len()]; targets.len()];
    dopri5::integrate(
        &ode,
        0.0,
        &mut y,
        TAU * periods as f64,
        &in_phase(opts, omega),
        |sv| {
            for (t, e) in targets.iter().zip(ends.iter_mut()) {
                if *t > sv.t0 && *t <= sv.t1 {
                    sv.interpolate_all(*t, e);
                }
            }
            Control::Continue
        },
    )?;
    Ok((y, ends))
}

/// One corrector on the fixed `mesh` from the predicted (scaled) point `zp`, on the hyperplane
/// through it normal to `t`: chord iterations on the factorised bordered Jacobian of the
/// previous orbit (`jac`), one period of the solution alone each; where they stop contracting
/// the Jacobian is evaluated afresh at the iterate (the map with copies) and the chord goes on
/// with it. The converged orbit carries its map with copies (its multipliers, the next tangent
/// and the next chord Jacobian). `work` counts (maps with copies, single periods).
#[allow(clippy::too_many_arguments)]
fn correct<S: Periodic + ?Sized>(
    sys: &S,
    jac: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    zp: &[f64],
    t: &[f64],
    mesh: &[f64],
    scale: &[f64],
    set: &TraceSettings,
    work: &mut (usize, usize),
) -> Result<Orbit, String> {
    let n = scale.len();
    let mut jac = jac;
    let mut z = zp.to_vec();
    let mut prev = f64::INFINITY;
    let mut fresh = false;
    let mut refreshes = 0;
    for _ in 0..set.max_chord {
        // The corrector moves on the hyperplane normal to the tangent; one that carries the
        // frequency farther than a whole step's bound from the predictor has left the branch
        // (issue 25: one ran to 4.9e91 Hz, where the map barely moves the state, and the
        // "orbit" there was accepted).
        if !(z[n] - zp[n]).abs().le(&set.max_dlog_f) || z.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "the corrector left the step's frequency band (ln f moved by {:.3e})",
                z[n] - zp[n]
            ));
        }
        let (y, w) = unscale(&z, scale);
        work.1 += 1;
        let end = end_on_mesh(sys, &y, w, mesh).map_err(|e| e.to_string())?;
        let r: Vec<f64> = end.iter().zip(&y).map(|(e, s)| e - s).collect();
        let res = residual_norm(&r, scale);
        if !res.is_finite() {
            return Err("the corrector left the mesh's stable region".into());
        }
        if res <= set.tol {
            work.0 += 1;
            let map = period_map(sys, &y, w, mesh).map_err(|e| e.to_string())?;
            return Ok(Orbit {
                y0: y,
                omega: w,
                map,
                iterations: refreshes,
                residual: res,
            });
        }
        if res > 0.5 * prev {
            if fresh || refreshes >= set.max_newton {
                return Err(format!(
                    "corrector not converged (cycle residual {res:.3e} of the scales, worst state {})",
                    crate::model::state::name(worst_state(&r, scale))
                ));
            }
            work.0 += 1;
            let map = period_map(sys, &y, w, mesh).map_err(|e| e.to_string())?;
            jac = bordered(&map, scale, t).lu();
            fresh = true;
            refreshes += 1;
        } else {
            fresh = false;
        }
        prev = res;
        let mut b = DVector::zeros(n + 1);
        for i in 0..n {
            b[i] = -r[i] / scale[i];
        }
        b[n] = -z
            .iter()
            .zip(zp)
            .zip(t)
            .map(|((a, b), ti)| (a - b) * ti)
            .sum::<f64>();
        let dz = jac.solve(&b).ok_or("singular bordered Jacobian")?;
        z.iter_mut().zip(dz.iter()).for_each(|(zi, d)| *zi += d);
    }
    Err(format!(
        "corrector not converged in {} iterations",
        set.max_chord
    ))
}

/// Index of the state with the largest scaled residual.
fn worst_state(r: &[f64], scale: &[f64]) -> usize {
    (0..r.len())
        .max_by(|&a, &b| (r[a] / scale[a]).abs().total_cmp(&(r[b] / scale[b]).abs()))
        .unwrap_or(0)
}

/// The branch from the converged orbit `start` toward `omega_hi` (rad/s, above the start's
/// frequency) by pseudo-arclength continuation on (y0 / scale, ln w): tangent predictor from the
/// bordered system, the mesh of an adaptive period from the predicted orbit (`opts`, time
/// units), the corrector on that mesh ([`correct`]); the map with copies at the corrected orbit
/// gives its Floquet multipliers, the next tangent and the next chord Jacobian. Step control
/// from the corrector's work; a fold is where ln w turns back.
///
/// `restart(y, w)` gives the state at tau = 0 from which a restart at `w` shoots, from the
/// state `y` reached so far: a time run at `w` started there (for example [`settle`] over
/// [`TraceSettings::restart_periods`], or a converged `stiffness` time run).
pub fn trace<S: Periodic + ?Sized>(
    sys: &S,
    start: Orbit,
    omega_hi: f64,
    opts: &Options,
    set: &TraceSettings,
    restart: &Restart,
) -> ShootBranch {
    let n = sys.dim();
    let mut work = (0, 0);
    let stop =
        |orbits: Vec<Orbit>, folds, restarts, gaps, reason: Option<String>, work| ShootBranch {
            converged: reason.is_none(),
            orbits,
            folds,
            restarts,
            gaps,
            reason,
            work,
        };
    // Each state scaled by its half range over the start orbit's period (at least its typical
    // magnitude), so that the arclength weighs the states by how much they move.
    let scale = match reference(sys, &start.y0, start.omega, opts) {
        Ok(r) => scales_of(sys, &r),
        Err(e) => {
            let reason = format!("shooting: the start orbit cannot be integrated: {e}");
            return stop(
                vec![start],
                Vec::new(),
                Vec::new(),
                Vec::new(),
                Some(reason),
                work,
            );
        }
    };
    let mut e_n = vec![0.0; n + 1];
    e_n[n] = 1.0;
    let Some(mut t) = tangent(&start.map, &scale, &e_n) else {
        let reason = "shooting: no tangent at the start (singular monodromy)".to_string();
        return stop(
            vec![start],
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Some(reason),
            work,
        );
    };
    let omega_lo = start.omega;
    let mut orbits = vec![start];
    let mut folds = Vec::new();
    let mut restarts = Vec::new();
    let mut gaps = Vec::new();
    let mut step = set.max_step.min(set.max_dlog_f / t[n].abs().max(1e-12)) * 0.25;
    while orbits.len() < set.max_points {
        let last = orbits.last().expect("start");
        if last.omega >= omega_hi {
            return stop(orbits, folds, restarts, gaps, None, work);
        }
        let z0: Vec<f64> = (0..n)
            .map(|i| last.y0[i] / scale[i])
            .chain([last.omega.ln()])
            .collect();
        let jac = bordered(&last.map, &scale, &t).lu();
        let mut h = step
            .min(set.max_step)
            .min(set.max_dlog_f / t[n].abs().max(1e-12));
        let mut halvings = 0;
        let found = loop {
            let zp: Vec<f64> = z0.iter().zip(&t).map(|(z, ti)| z + h * ti).collect();
            let (yp, wp) = unscale(&zp, &scale);
            work.1 += 1;
            let attempt = reference(sys, &yp, wp, opts)
                .map_err(|e| e.to_string())
                .and_then(|rf| {
                    correct(sys, jac.clone(), &zp, &t, &rf.mesh, &scale, set, &mut work)
                });
            match attempt {
                Ok(o) => break Ok((o, h)),
                Err(e) => {
                    h *= 0.5;
                    halvings += 1;
                    if h < set.min_step || halvings > set.max_halvings {
                        break Err(e);
                    }
                }
            }
        };
        let (orbit, h_used) = match found {
            Ok(c) => c,
            Err(e) => {
                // The map is not smooth here (a grazing contact or a change between sticking
                // and sliding), or the orbit lost its stability to another response. Restart
                // beyond it as a time run would: settle a few periods at a slightly higher
                // frequency from the last state, then shoot from there; where no orbit of one
                // period is found, step on (a gap of the branch) up to `max_gap_dlog_f`.
                let f = last.omega / TAU;
                let mut y = last.y0.clone();
                let mut omega = last.omega;
                let restarted = loop {
                    omega *= set.restart_dlog_f.exp();
                    if omega >= omega_hi {
                        // The range ends inside the gap.
                        gaps.push((f, omega_hi / TAU));
                        return stop(orbits, folds, restarts, gaps, None, work);
                    }
                    if (omega / last.omega).ln() > set.max_gap_dlog_f + 1e-12 {
                        break Err(format!(
                            "no orbit of one period found from {f:.2} to {:.2} Hz by restarts",
                            omega / TAU
                        ));
                    }
                    work.1 += set.restart_periods;
                    y = match restart(&y, omega) {
                        Ok(y) => y,
                        Err(e2) => break Err(format!("the restart's time run failed: {e2}")),
                    };
                    // A response that is not periodic to `aperiodic` (an irregular one above a
                    // resonance, for example) has no orbit of one period nearby to shoot for.
                    work.1 += 1;
                    let periodic = reference(sys, &y, omega, opts).is_ok_and(|rf| {
                        let r: Vec<f64> = rf.end.iter().zip(&y).map(|(e, s)| e - s).collect();
                        residual_norm(&r, &scales_of(sys, &rf)) <= set.aperiodic
                    });
                    if !periodic {
                        continue;
                    }
                    let shoot = ShootSettings {
                        tol: set.tol,
                        max_iterations: set.max_newton * 2,
                    };
                    if let Ok(o) = solve(sys, omega, &y, opts, &shoot) {
                        work.0 += o.iterations + 1;
                        break Ok(o);
                    }
                    work.0 += set.max_newton * 2;
                };
                match restarted {
                    Ok(o) => {
                        let Some(t_new) = tangent(&o.map, &scale, &e_n) else {
                            let reason = format!("shooting: no tangent at {:.2} Hz", o.omega / TAU);
                            return stop(orbits, folds, restarts, gaps, Some(reason), work);
                        };
                        if o.omega > last.omega * (1.5 * set.restart_dlog_f).exp() {
                            gaps.push((last.omega / TAU, o.omega / TAU));
                        }
                        t = t_new;
                        restarts.push(orbits.len());
                        step = set.max_step.min(set.max_dlog_f / t[n].abs().max(1e-12)) * 0.25;
                        orbits.push(o);
                        continue;
                    }
                    Err(e2) => {
                        let reason = format!(
                            "shooting: the branch stops at {f:.2} Hz: {e} at the smallest step; {e2}"
                        );
                        return stop(orbits, folds, restarts, gaps, Some(reason), work);
                    }
                }
            }
        };
        let Some(t_new) = tangent(&orbit.map, &scale, &t) else {
            let reason = format!("shooting: no tangent at {:.2} Hz", orbit.omega / TAU);
            return stop(orbits, folds, restarts, gaps, Some(reason), work);
        };
        // Every orbit inside the range (issue 25): one that turns back below its start ends the
        // branch, unconverged; one past its end is replaced by the orbit at the end itself.
        if orbit.omega < omega_lo * (1.0 - 1e-9) {
            let reason = format!(
                "shooting: the branch turns back below the start of the range at {:.2} Hz",
                last.omega / TAU
            );
            return stop(orbits, folds, restarts, gaps, Some(reason), work);
        }
        if orbit.omega > omega_hi {
            let near = if (orbit.omega - omega_hi).abs() < (last.omega - omega_hi).abs() {
                &orbit.y0
            } else {
                &last.y0
            };
            let shoot = ShootSettings {
                tol: set.tol,
                max_iterations: set.max_newton * 2,
            };
            work.0 += 1;
            return match solve(sys, omega_hi, near, opts, &shoot) {
                Ok(end) => {
                    orbits.push(end);
                    stop(orbits, folds, restarts, gaps, None, work)
                }
                Err(e) => {
                    let reason = format!(
                        "shooting: the branch passes the end of the range after {:.2} Hz, but Newton found no orbit at the end itself: {e}",
                        last.omega / TAU
                    );
                    stop(orbits, folds, restarts, gaps, Some(reason), work)
                }
            };
        }
        if t_new[n] * t[n] < 0.0 {
            folds.push(orbits.len());
        }
        t = t_new;
        // Fresh Jacobians the corrector needed: 0 means the previous orbit's one served.
        step = match orbit.iterations {
            0 => h_used * 1.6,
            1 => h_used,
            _ => h_used * 0.6,
        };
        // The branch across a play is piecewise smooth with many small pieces (each contact
        // that starts or stops grazing adds a kink): the step does not shrink below the
        // arclength of `min_dlog_f` in ln w (away from a fold, where the tangent turns into
        // the states), so that the branch steps over them, restarting where the corrector
        // cannot, instead of resolving every kink.
        let floor = set.min_dlog_f / t[n].abs().max(FOLD_TANGENT);
        step = step.max(floor.min(set.max_step));
        orbits.push(orbit);
    }
    let reason = format!(
        "shooting: {} points reached before the end of the range",
        set.max_points
    );
    stop(orbits, folds, restarts, gaps, Some(reason), work)
}
