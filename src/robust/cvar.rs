//! The chance-constrained optimiser (docs/robust.md, section 3; docs/model.md A41-A43).
//!
//! Per branch (clearance b or preload P, as `optimise`), with M machining-error draws:
//! 1. The branch's deterministic limits of `optimise::conic` are kept, except those the draws
//!    now carry as chance constraints ([`CHANCE_REPLACES`]): the drag torque, the life and the
//!    lift-off. What is left (lost motion, minimum clearance, drag power of the law, preload
//!    ceiling, catalogue life load, the error floors) is an interval [lo, hi] of the variable.
//! 2. Every draw j is evaluated on the full model ([`super::draw`]) at [`GRID_POINTS`] designs
//!    spanning [lo, hi]. Per draw, the band compliance is fitted as c_j(x) = alpha_j + beta_j
//!    phi(x) with the branch's surrogate shape phi (b, or the nominal preload terms
//!    sum a_i P^(-p_i)) and beta_j >= 0, so c_j is convex; every limit as an affine
//!    h_j(x) <= 0 (normalised drag torque, log life, normalised lift-off).
//! 3. Rockafellar-Uryasev: CVaR at level 1 - q of the compliance, t + (1/(qM)) sum_j
//!    max(c_j(x) - t, 0), is minimised, and each limit is constrained by
//!    t_c + (1/(qM)) sum_j max(h_j(x) - t_c, 0) <= 0. CVaR bounds the value at risk from above,
//!    so the (1 - q)-quantile of the compliance (the q-quantile of the stiffness) is at least
//!    as good as claimed, and each limit holds on at least a fraction 1 - q of the draws
//!    (Nemirovski & Shapiro 2006, the CVaR approximation of a chance constraint). With the
//!    epigraph of the convex phi under-approximated by tangents, the program is a linear program
//!    and Clarabel solves it; no integer variable is needed.
//! 4. The optimum is verified by a fresh Monte Carlo with other seeds ([`VERIFY_SEED_OFFSET`]):
//!    the q-quantile of the band stiffness with its order-statistics interval, and the
//!    fraction of draws that meet each limit.

use super::failed::{enough_draws, note_failures, solved_everywhere, FailedDraw};
use super::{
    stats, try_band_draws, try_band_on, try_draws, try_limit_draws_keeping_models, RobustStudy,
    Setup,
};
use crate::error::{Error, Result};
use crate::optimise::conic::{BranchProblem, Constraint};
use crate::optimise::limits::BranchChoice;
use crate::optimise::surrogate::BandMethod;
use crate::optimise::surrogate::{self, Surrogates};
use crate::optimise::{self as opt, Branch, Design};
use crate::params::Params;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// Designs per branch at which every draw is evaluated on the full model.
pub const GRID_POINTS: usize = 3;
/// Tangents of the preload shape phi(P) in the linear program's epigraph.
pub const TANGENTS: usize = 24;
/// Offset added to the seed for the verifying Monte Carlo (its draws are then independent of
/// the optimisation's): the 64-bit golden-ratio constant.
pub const VERIFY_SEED_OFFSET: u64 = 0x9E37_79B9_7F4A_7C15;
/// Deterministic limits of `optimise` that the robust optimiser replaces by chance constraints.
pub const CHANCE_REPLACES: [&str; 3] = ["max_drag_torque", "min_life", "lift_off_floor"];
/// A scaled row with less slack than this is active.
const ACTIVE_SLACK: f64 = 1e-6;

/// Quantile and draw count of a robust run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RobustSettings {
    /// Quantile q of the band stiffness maximised (and the admitted violation probability of
    /// each limit), in (0, 0.5].
    pub quantile: f64,
    /// Draws M of the optimisation, and of the verification.
    pub samples: usize,
    /// How the draws' band points are solved: harmonic balance where held (the default), or
    /// time runs alone (the reference method of the fidelity tests). Not part of any output.
    #[serde(skip)]
    pub band_method: BandMethod,
}

impl Default for RobustSettings {
    fn default() -> Self {
        RobustSettings {
            quantile: 0.05,
            samples: stats::MIN_CLAIM_SAMPLES,
            band_method: BandMethod::Balance,
        }
    }
}

/// One chance constraint h_j(x) <= 0 of the draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Chance {
    /// Drag torque at no load <= `max_drag_torque`.
    DragTorque,
    /// System life >= `min_life`.
    Life,
    /// Lift-off load >= `lift_off_margin` F_peak (preloaded branch).
    LiftOff,
}

impl Chance {
    /// Name as reported.
    pub fn name(&self) -> &'static str {
        match self {
            Chance::DragTorque => "max_drag_torque",
            Chance::Life => "min_life",
            Chance::LiftOff => "lift_off",
        }
    }

    /// h(metrics) (dimensionless; <= 0 meets the limit).
    pub fn h(&self, s: &Setup, m: &super::DrawMetrics) -> f64 {
        let lim = &s.limits;
        match self {
            Chance::DragTorque => m.drag_torque / lim.max_drag_torque - 1.0,
            Chance::Life => (lim.min_life.ln() - m.life.ln()).clamp(-50.0, 50.0),
            Chance::LiftOff => {
                1.0 - m.lift_off / (lim.lift_off_margin * s.load.peak).max(f64::MIN_POSITIVE)
            }
        }
    }
}

fn chances(branch: Branch, s: &Setup) -> Vec<Chance> {
    let mut c = vec![Chance::DragTorque, Chance::Life];
    if branch == Branch::Preloaded && s.limits.lift_off_margin > 0.0 {
        c.push(Chance::LiftOff);
    }
    c
}

/// One branch of the robust program.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustBranch {
    /// Which branch.
    pub branch: Branch,
    /// Whether it was solved (`design_limits.branch` may exclude it).
    pub solved: bool,
    /// Whether a design meets every limit in the CVaR sense.
    pub feasible: bool,
    /// The interval [lo, hi] of the variable (N or m) the deterministic limits leave.
    pub interval: Option<[f64; 2]>,
    /// The grid designs' variable values (N or m).
    pub grid: Vec<f64>,
    /// The optimum.
    pub design: Option<Design>,
    /// CVaR at level 1 - q of the fitted band compliance at the optimum (m/N).
    pub cvar_compliance: Option<f64>,
    /// The q-quantile of the fitted band stiffness over the optimisation draws (N/m): the claim.
    pub claimed_quantile_stiffness: Option<f64>,
    /// Names of the rows that hold with equality (deterministic limits and CVaR limits).
    pub active_constraints: Vec<String>,
    /// Dual of each row of the scaled program (objective in units of the mean compliance per
    /// unit of the scaled row: a deterministic row per unit of x / x_ref, a CVaR row per unit
    /// of its normalised h).
    pub duals: BTreeMap<String, f64>,
    /// Clarabel's status.
    pub status: String,
    /// Largest relative residual of the per-draw compliance fits over the grid.
    pub max_fit_error: f64,
    /// Draws left out because a solve of theirs failed at one of the grid designs (each at the
    /// first design where it failed): the program ran on the others.
    pub failed_draws: Vec<FailedDraw>,
}

/// The fresh Monte Carlo of an optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verification {
    /// Seed of the fresh draws.
    pub seed: u64,
    /// Its draws.
    pub samples: usize,
    /// q-quantile of the band stiffness (type 7, N/m).
    pub quantile_stiffness: f64,
    /// Its 95 % interval by the order statistics (N/m).
    pub confidence: [f64; 2],
    /// Whether the claim lies at or below the interval's upper end (the fresh Monte Carlo
    /// does not refute it).
    pub claim_met: bool,
    /// Fraction of the fresh draws meeting each chance-constrained limit.
    pub limits_met: BTreeMap<String, f64>,
    /// Whether each limit's violations are within what a violation probability q allows at
    /// 95 % (binomial bound).
    pub limits_hold: bool,
    /// The fresh Monte Carlo's metric summaries.
    pub study: RobustStudy,
    /// Fresh draws left out because a solve of theirs failed (`samples` counts the others).
    pub failed_draws: Vec<FailedDraw>,
}

/// The robust optimum at one grade.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustOptimum {
    /// Settings.
    pub settings: RobustSettings,
    /// Machining-error standard deviation (m).
    pub sd: f64,
    /// The chosen branch (lower CVaR compliance).
    pub best: RobustBranch,
    /// The other branch.
    pub other: RobustBranch,
    /// The nominal optimiser's optimum (`optimise`, surrogate, errors of stream 0).
    pub nominal: Design,
    /// The nominal optimum's surrogate stiffness (N/m).
    pub nominal_stiffness: f64,
    /// The nominal optimum's q-quantile band stiffness by the same fresh draws (N/m); none when
    /// not asked for (the grade table runs it at the finest grade only).
    pub nominal_quantile_stiffness: Option<f64>,
    /// Fresh Monte Carlo at the robust optimum.
    pub verification: Verification,
    /// Wall-clock time (s).
    pub seconds: f64,
}

fn fit_affine(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    if sxx <= 0.0 {
        return (my, 0.0);
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

/// The branch's compliance shape phi(x) and its derivative.
fn shape(branch: Branch, s: &Surrogates, x: f64) -> (f64, f64) {
    match branch {
        Branch::Clearance => (x, 1.0),
        Branch::Preloaded => s.preloaded.terms.iter().fold((0.0, 0.0), |(f, d), t| {
            (
                f + t.coefficient * x.powf(-t.exponent),
                d - t.exponent * t.coefficient * x.powf(-t.exponent - 1.0),
            )
        }),
    }
}

fn kept(problem: &BranchProblem) -> Vec<&Constraint> {
    problem
        .constraints
        .iter()
        .filter(|c| !CHANCE_REPLACES.contains(&c.name))
        .collect()
}

fn interval(rows: &[&Constraint]) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for c in rows {
        match c.bound() {
            crate::optimise::conic::Bound::Upper(x) => hi = hi.min(x),
            crate::optimise::conic::Bound::Lower(x) => lo = lo.max(x),
            crate::optimise::conic::Bound::Fixed { satisfied: false } => return None,
            crate::optimise::conic::Bound::Fixed { satisfied: true } => {}
        }
    }
    (lo <= hi && hi.is_finite()).then_some((lo, hi))
}

fn unsolved(branch: Branch, solved: bool) -> RobustBranch {
    RobustBranch {
        branch,
        solved,
        feasible: false,
        interval: None,
        grid: Vec::new(),
        design: None,
        cvar_compliance: None,
        claimed_quantile_stiffness: None,
        active_constraints: Vec::new(),
        duals: BTreeMap::new(),
        status: if solved { "infeasible" } else { "not solved" }.into(),
        max_fit_error: 0.0,
        failed_draws: Vec::new(),
    }
}

fn design_of(branch: Branch, x: f64) -> Design {
    match branch {
        Branch::Clearance => Design::clearance(x),
        Branch::Preloaded => Design::preloaded(x),
    }
}

/// One row `sum coef z_i <= rhs` of the linear program: its sparse coefficients, its right-hand
/// side, and its name (empty for the auxiliary rows).
type Row = (Vec<(usize, f64)>, f64, String);

/// The limit side of a branch's CVaR program: its deterministic rows, the interval they
/// leave and the per-draw affine fits h_cj(x) = gam_cj + del_cj x of every chance constraint.
struct Limits<'a> {
    branch: Branch,
    rows: &'a [&'a Constraint],
    lo: f64,
    hi: f64,
    chances: &'a [Chance],
    gam: &'a [Vec<f64>],
    del: &'a [Vec<f64>],
}

/// How a CVaR program ended.
enum ProgramStatus {
    /// Solved: the design variable `x` (m or N, within [lo, hi]), each named limit row with its
    /// slack (scaled) and dual, and Clarabel's status name.
    Solved {
        x: f64,
        rows: Vec<(String, f64, f64)>,
        status: String,
    },
    /// No design meets the limits (Clarabel's status name).
    Infeasible(String),
}

/// The CVaR linear program of a branch (module docs, step 3) and how Clarabel ended on it.
///
/// Variables `[x', w, t, u_1..u_M, (t_c, v_c1..v_cM) per chance]`, x' = x / hi. With
/// `objective` the per-draw compliance fits `(alpha_j, beta_j)` give the epigraph rows of the
/// CVaR of the compliance, minimised; without it the program is the feasibility problem of
/// the limits alone (zero objective, no compliance rows), which is feasible exactly when the
/// full program is (w, t and the u_j are then unconstrained by the limits).
fn program(
    s: &Surrogates,
    l: &Limits,
    st: &RobustSettings,
    objective: Option<(&[f64], &[f64])>,
) -> Result<ProgramStatus> {
    let (branch, lo, hi) = (l.branch, l.lo, l.hi);
    let m = l.gam.first().map_or(st.samples, Vec::len);
    let x_ref = hi;
    let phi_ref = shape(branch, s, x_ref).0.abs().max(f64::MIN_POSITIVE);
    let (ix, iw, it, iu) = (0usize, 1usize, 2usize, 3usize);
    let ic = |c: usize| 3 + m + c * (m + 1);
    let nvar = 3 + m + l.chances.len() * (m + 1);
    let inv_qm = 1.0 / (st.quantile * m as f64);
    let mut q = vec![0.0; nvar];
    let mut lin: Vec<Row> = Vec::new();
    if let Some((alpha, beta)) = objective {
        let c_ref = alpha.iter().sum::<f64>() / m as f64;
        q[it] = 1.0;
        for j in 0..m {
            q[iu + j] = inv_qm;
        }
        for j in 0..m {
            lin.push((
                vec![(iw, beta[j] * phi_ref / c_ref), (it, -1.0), (iu + j, -1.0)],
                -alpha[j] / c_ref,
                String::new(),
            ));
            lin.push((vec![(iu + j, -1.0)], 0.0, String::new()));
        }
    }
    for r in l.rows {
        let a = r.coef * x_ref;
        if a == 0.0 {
            continue; // satisfied (interval() refused an unsatisfied fixed row)
        }
        lin.push((vec![(ix, a / a.abs())], r.rhs / a.abs(), r.name.to_string()));
    }
    lin.push((vec![(ix, -1.0)], 0.0, String::new()));
    if branch == Branch::Preloaded && objective.is_some() {
        for k in 0..TANGENTS {
            let pk = lo * (hi / lo).powf(k as f64 / (TANGENTS - 1) as f64);
            let (f, d) = shape(branch, s, pk);
            lin.push((
                vec![(ix, d * x_ref / phi_ref), (iw, -1.0)],
                (d * pk - f) / phi_ref,
                String::new(),
            ));
        }
    }
    for (ci, ch) in l.chances.iter().enumerate() {
        let tc = ic(ci);
        for j in 0..m {
            lin.push((
                vec![(ix, l.del[ci][j] * x_ref), (tc, -1.0), (tc + 1 + j, -1.0)],
                -l.gam[ci][j],
                String::new(),
            ));
            lin.push((vec![(tc + 1 + j, -1.0)], 0.0, String::new()));
        }
        let mut r = vec![(tc, 1.0)];
        r.extend((0..m).map(|j| (tc + 1 + j, inv_qm)));
        lin.push((r, 0.0, ch.name().to_string()));
    }
    let n_lin = lin.len();
    let mut dense: Vec<Vec<f64>> = Vec::with_capacity(n_lin + 1);
    let mut b_vec = Vec::with_capacity(n_lin + 1);
    for (r, rhs, _) in &lin {
        let mut row = vec![0.0; nvar];
        for &(i, v) in r {
            row[i] += v;
        }
        dense.push(row);
        b_vec.push(*rhs);
    }
    let mut cones: Vec<SupportedConeT<f64>> = vec![NonnegativeConeT(n_lin)];
    if branch == Branch::Clearance && objective.is_some() {
        let mut row = vec![0.0; nvar];
        row[iw] = 1.0;
        row[ix] = -phi_ref.recip() * x_ref; // w = b / phi_ref with phi(b) = b
        dense.push(row);
        b_vec.push(0.0);
        cones.push(ZeroConeT(1));
    }
    let a_mat = CscMatrix::from(&dense);
    let p_mat = CscMatrix::zeros((nvar, nvar));
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 200,
        tol_gap_abs: 1e-9,
        tol_gap_rel: 1e-9,
        tol_feas: 1e-9,
        ..DefaultSettings::default()
    };
    let mut solver =
        DefaultSolver::new(&p_mat, &q, &a_mat, &b_vec, &cones, settings).map_err(|e| {
            Error::bad(
                "optimise",
                format!("CVaR program rejected by Clarabel: {e}"),
            )
        })?;
    solver.solve();
    let sol = &solver.solution;
    let status = format!("{:?}", sol.status);
    let ended = match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => ProgramStatus::Solved {
            x: (sol.x[ix] * x_ref).clamp(lo, hi),
            rows: lin
                .iter()
                .enumerate()
                .filter(|(_, (_, _, name))| !name.is_empty())
                .map(|(r, (_, _, name))| (name.clone(), sol.s[r], sol.z[r]))
                .collect(),
            status,
        },
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            ProgramStatus::Infeasible(status)
        }
        other => {
            return Err(Error::bad(
                "optimise",
                format!(
                    "the CVaR program of the {} branch stopped with status {other:?}",
                    branch.name()
                ),
            ))
        }
    };
    Ok(ended)
}

/// Solves one branch's CVaR program on `m` draws of `setup` (seed of `setup`).
fn solve_branch(
    setup: &Setup,
    s: &Surrogates,
    problem: &BranchProblem,
    st: &RobustSettings,
) -> Result<RobustBranch> {
    let branch = problem.branch;
    let rows = kept(problem);
    let Some((mut lo, hi)) = interval(&rows) else {
        return Ok(unsolved(branch, true));
    };
    if branch == Branch::Preloaded {
        lo = lo.max(1e-3 * hi);
    }
    let grid: Vec<f64> = if hi - lo <= 1e-12 * hi.abs().max(1e-300) {
        vec![hi]
    } else {
        (0..GRID_POINTS)
            .map(|k| lo + (hi - lo) * k as f64 / (GRID_POINTS - 1) as f64)
            .collect()
    };
    let m = st.samples;
    let seed = setup.params.inputs.seed;
    let cs = chances(branch, setup);
    // Phase 1: the limits' metrics of every draw at every grid design (static solves), their
    // affine fits, and the program without its objective. The chance constraints involve
    // only these, so when they admit no design the band runs (nonlinear periodic responses,
    // nearly all of a draw's cost) are not needed to know it. A draw whose solve fails at any
    // grid design is left out at every design (its fits need all of them) and reported
    // (docs/robust.md, "Failed draws").
    let mut failed: Vec<FailedDraw> = Vec::new();
    let all: Vec<u64> = (0..m as u64).collect();
    let mut raw = Vec::with_capacity(grid.len());
    let mut designs = Vec::with_capacity(grid.len());
    // Each draw's model at each grid design, kept for the band runs of phase 2.
    let mut models: Vec<Vec<Option<crate::model::Model>>> = Vec::with_capacity(grid.len());
    for &x in &grid {
        designs.push(setup.with_design(design_of(branch, x))?);
    }
    // A draw's models at the grid's designs in order: the clearance grid ascends, so each
    // clearance's table nodes start from the one before, moved (`try_limit_draws_keeping_models`).
    for per_draw in try_limit_draws_keeping_models(&designs, seed, &all)? {
        let (metrics, built): (Vec<_>, Vec<_>) = per_draw
            .into_iter()
            .map(|r| match r {
                Ok((m, model)) => (Ok(m), Some(model)),
                Err(f) => (Err(f), None),
            })
            .unzip();
        raw.push(metrics);
        models.push(built);
    }
    note_failures(&raw, &mut failed);
    let keep = solved_everywhere(&raw);
    enough_draws(st, keep.len(), &failed)?;
    // The kept draws' metrics at each grid design (rows in the order of `grid`).
    let mut per_grid: Vec<Vec<super::DrawMetrics>> = raw
        .iter()
        .map(|d| {
            keep.iter()
                .map(|&j| *d[j].as_ref().expect("kept"))
                .collect()
        })
        .collect();
    let fits = |per_grid: &[Vec<super::DrawMetrics>]| {
        let mk = per_grid.first().map_or(0, Vec::len);
        let mut gam = vec![vec![0.0; mk]; cs.len()];
        let mut del = vec![vec![0.0; mk]; cs.len()];
        for j in 0..mk {
            for (ci, ch) in cs.iter().enumerate() {
                let h: Vec<f64> = per_grid
                    .iter()
                    .zip(&designs)
                    .map(|(d, sk)| ch.h(sk, &d[j]))
                    .collect();
                let (g, dd) = fit_affine(&grid, &h);
                gam[ci][j] = g;
                del[ci][j] = dd;
            }
        }
        (gam, del)
    };
    let (gam, del) = fits(&per_grid);
    let mut limits = Limits {
        branch,
        rows: &rows,
        lo,
        hi,
        chances: &cs,
        gam: &gam,
        del: &del,
    };
    let infeasible = |status: String, failed: &[FailedDraw]| {
        let mut r = unsolved(branch, true);
        r.interval = Some([lo, hi]);
        r.grid = grid.clone();
        r.status = status;
        r.failed_draws = failed.to_vec();
        r
    };
    if let ProgramStatus::Infeasible(status) = program(s, &limits, st, None)? {
        return Ok(infeasible(
            format!("{status} (the limits alone, before the band runs)"),
            &failed,
        ));
    }
    // Phase 2: the band stiffness of every kept draw at every grid design, and the full
    // program; a draw whose band run fails is left out too, and the limits are refitted on
    // the draws left (the same fits when none failed).
    let js: Vec<u64> = keep.iter().map(|&j| j as u64).collect();
    let mut bands = Vec::with_capacity(designs.len());
    for (sk, built) in designs.iter().zip(&models) {
        bands.push(try_band_on(sk, seed, &js, |j| {
            built.get(j as usize).and_then(Option::as_ref)
        })?);
    }
    drop(models);
    note_failures(&bands, &mut failed);
    let keep_band = solved_everywhere(&bands);
    enough_draws(st, keep_band.len(), &failed)?;
    per_grid = per_grid
        .iter()
        .zip(&bands)
        .map(|(d, b)| {
            keep_band
                .iter()
                .map(|&i| super::DrawMetrics {
                    band_stiffness: *b[i].as_ref().expect("kept"),
                    ..d[i]
                })
                .collect()
        })
        .collect();
    let m = keep_band.len();
    let (gam, del) = fits(&per_grid);
    limits.gam = &gam;
    limits.del = &del;
    let phis: Vec<f64> = grid.iter().map(|&x| shape(branch, s, x).0).collect();
    // Per-draw fits of the compliance.
    let mut alpha = vec![0.0; m];
    let mut beta = vec![0.0; m];
    let mut max_fit_error: f64 = 0.0;
    for j in 0..m {
        let c: Vec<f64> = per_grid.iter().map(|d| 1.0 / d[j].band_stiffness).collect();
        let (mut a, mut b) = fit_affine(&phis, &c);
        if b < 0.0 {
            b = 0.0;
            a = c.iter().sum::<f64>() / c.len() as f64;
        }
        for (k, &ck) in c.iter().enumerate() {
            max_fit_error = max_fit_error.max(((a + b * phis[k]) / ck - 1.0).abs());
        }
        alpha[j] = a;
        beta[j] = b;
    }
    let (x, named, status) = match program(s, &limits, st, Some((&alpha, &beta)))? {
        ProgramStatus::Infeasible(status) => return Ok(infeasible(status, &failed)),
        ProgramStatus::Solved { x, rows, status } => (x, rows, status),
    };
    let mut active = Vec::new();
    let mut duals = BTreeMap::new();
    for (name, slack, z) in named {
        if slack < ACTIVE_SLACK {
            active.push(name.clone());
            duals.insert(name, z.max(0.0));
        } else {
            duals.insert(name, 0.0);
        }
    }
    let phi_x = shape(branch, s, x).0;
    let mut k: Vec<f64> = (0..m).map(|j| 1.0 / (alpha[j] + beta[j] * phi_x)).collect();
    let mut c: Vec<f64> = k.iter().map(|v| 1.0 / v).collect();
    k.sort_by(f64::total_cmp);
    let cvar = stats::cvar_of(&mut c, st.quantile);
    Ok(RobustBranch {
        branch,
        solved: true,
        feasible: true,
        interval: Some([lo, hi]),
        grid,
        design: Some(design_of(branch, x)),
        cvar_compliance: Some(cvar),
        claimed_quantile_stiffness: Some(stats::quantile(&k, st.quantile)),
        active_constraints: active,
        duals,
        status,
        max_fit_error,
        failed_draws: failed,
    })
}

/// The fresh Monte Carlo of `design`: its q-quantile band stiffness with the interval, and
/// how often each limit holds. `claim` is the optimiser's claimed quantile (N/m).
pub fn verify(
    setup: &Setup,
    design: Design,
    st: &RobustSettings,
    claim: f64,
) -> Result<Verification> {
    let sd = setup.with_design(design)?;
    let seed = setup.params.inputs.seed.wrapping_add(VERIFY_SEED_OFFSET);
    let all: Vec<u64> = (0..st.samples as u64).collect();
    let tried = try_draws(&sd, seed, &all)?;
    let mut failed = Vec::new();
    note_failures(std::slice::from_ref(&tried), &mut failed);
    let d: Vec<super::DrawMetrics> = tried.into_iter().filter_map(|r| r.ok()).collect();
    enough_draws(st, d.len(), &failed)?;
    let samples = d.len();
    let mut k: Vec<f64> = d.iter().map(|m| m.band_stiffness).collect();
    k.sort_by(f64::total_cmp);
    let confidence = stats::quantile_interval(&k, st.quantile).ok_or_else(|| {
        Error::bad(
            "--samples",
            format!("{samples} draws cannot bound the quantile"),
        )
    })?;
    let branch = if design.preload > 0.0 {
        Branch::Preloaded
    } else {
        Branch::Clearance
    };
    let (_, u) = stats::quantile_ranks(samples, st.quantile).unwrap_or((1, samples));
    let mut limits_met = BTreeMap::new();
    let mut hold = true;
    for ch in chances(branch, setup) {
        let bad = d.iter().filter(|m| ch.h(&sd, m) > 0.0).count();
        limits_met.insert(ch.name().to_string(), 1.0 - bad as f64 / samples as f64);
        hold &= bad < u;
    }
    Ok(Verification {
        seed,
        samples,
        quantile_stiffness: stats::quantile(&k, st.quantile),
        confidence,
        claim_met: claim <= confidence[1],
        limits_met,
        limits_hold: hold,
        study: super::summarise(&sd, seed, d)?,
        failed_draws: failed,
    })
}

/// Relative margin of the branch bound: a branch whose best case (every draw at its stiffest
/// admissible design) has a CVaR compliance above the other branch's optimum by more than this
/// cannot win; the margin covers the per-draw fits' residuals (below 1e-4, A43).
pub const PRUNE_MARGIN: f64 = 1e-3;

/// Bound of a branch: its CVaR compliance with every draw at the stiffest end of its
/// deterministic interval (the smallest clearance, the largest preload), below which no design
/// of the branch can go, since every draw's compliance is monotone in the variable there (A43).
/// `None` when the interval is empty.
///
/// With `prune_above` (the compliance above which the branch is pruned), the draws run in two
/// batches (issue 27 item 3, the exact early stop): the first ceil(q M) draws, whose tail mean
/// [`tail_lower_bound`] bounds the CVaR of all M from below, and the rest only when that bound
/// does not already exceed `prune_above`. The prune decision is the one the full run gives;
/// the returned flag says whether the value is the full CVaR (`true`) or that lower bound.
fn best_case(
    setup: &Setup,
    problem: &BranchProblem,
    st: &RobustSettings,
    prune_above: Option<f64>,
) -> Result<Option<(f64, f64, bool)>> {
    let Some((lo, hi)) = interval(&kept(problem)) else {
        return Ok(None);
    };
    let x = match problem.branch {
        Branch::Clearance => lo,
        Branch::Preloaded => hi,
    };
    let sk = setup.with_design(design_of(problem.branch, x))?;
    let seed = setup.params.inputs.seed;
    // A draw whose band run fails is left out of the bound (the solved branch reports the
    // failures of its own draws).
    // One harmonic-balance start for both batches of the same design.
    let start = super::nominal_start(&sk)?;
    let compliances = |js: &[u64]| -> Result<Vec<f64>> {
        Ok(try_band_draws(&sk, seed, js, start.as_ref())?
            .iter()
            .filter_map(|r| r.as_ref().ok())
            .map(|k| 1.0 / k)
            .collect())
    };
    let m = st.samples as u64;
    let first = ((st.quantile * st.samples as f64).ceil() as u64).clamp(1, m);
    let mut c = compliances(&(0..first).collect::<Vec<u64>>())?;
    if let Some(limit) = prune_above {
        let bound = tail_lower_bound(&c, st.samples, st.quantile);
        if first < m && bound > limit {
            return Ok(Some((x, bound, false)));
        }
    }
    c.extend(compliances(&(first..m).collect::<Vec<u64>>())?);
    Ok(Some((x, stats::cvar_of(&mut c, st.quantile), true)))
}

/// A lower bound of the CVaR at quantile `q` of `m` samples from `part`, some of them: the
/// j-th largest of a subset is at most the j-th largest of the whole, and the tail mean of a
/// sorted sample falls as its weight q m grows, so [`stats::cvar_of`]'s weights at q m over
/// the subset's values (missing ones counted as 0; compliances are positive) never exceed the
/// CVaR of the whole, nor of the whole less any failed draws.
pub fn tail_lower_bound(part: &[f64], m: usize, q: f64) -> f64 {
    let mut c = part.to_vec();
    c.sort_by(|a, b| b.total_cmp(a));
    stats::tail_mean(&c, q * m as f64)
}

/// The robust optimum of the assembly `base` (its sd, seed and `[design_limits]`), with the
/// nominal optimum run through the verifying draws.
pub fn optimise(base: &Params, st: &RobustSettings) -> Result<RobustOptimum> {
    optimise_with(base, st, true)
}

/// [`optimise`]; `nominal_mc` runs the nominal optimum through the verifying draws too.
///
/// The branch of the nominal optimum is solved first; the other is solved only when its best
/// case ([`best_case`]) could beat it (branch and bound), else reported as pruned.
pub fn optimise_with(
    base: &Params,
    st: &RobustSettings,
    nominal_mc: bool,
) -> Result<RobustOptimum> {
    let t0 = Instant::now();
    stats::check_claim(st.quantile, st.samples)?;
    let setup = Setup {
        band_method: st.band_method,
        ..Setup::new(base)?
    };
    let lim = &setup.limits;
    let s = surrogate::fit(base, lim)?;
    let (nominal, _) = opt::solve_branches(&s, lim)?;
    let nominal_sol = nominal
        .solution
        .expect("the best nominal branch is feasible");
    let allowed = |b: Branch| match lim.branch {
        BranchChoice::Best => true,
        BranchChoice::Preloaded => b == Branch::Preloaded,
        BranchChoice::Clearance => b == Branch::Clearance,
    };
    let problem = |b: Branch| match b {
        Branch::Preloaded => BranchProblem::preloaded(&s, lim),
        Branch::Clearance => BranchProblem::clearance(&s, lim),
    };
    let first = if allowed(nominal.branch) {
        nominal.branch
    } else {
        match nominal.branch {
            Branch::Preloaded => Branch::Clearance,
            Branch::Clearance => Branch::Preloaded,
        }
    };
    let second = match first {
        Branch::Preloaded => Branch::Clearance,
        Branch::Clearance => Branch::Preloaded,
    };
    let a = solve_branch(&setup, &s, &problem(first), st)?;
    let b = if !allowed(second) {
        unsolved(second, false)
    } else {
        let bound = match a.cvar_compliance {
            Some(ca) => best_case(
                &setup,
                &problem(second),
                st,
                Some(ca * (1.0 + PRUNE_MARGIN)),
            )?
            .map(|(x, cb, full)| (x, cb, full, ca)),
            None => None,
        };
        match bound {
            Some((x, cb, full, ca)) if cb > ca * (1.0 + PRUNE_MARGIN) => {
                let mut r = unsolved(second, true);
                r.status = format!(
                    "pruned: its best case (x = {x:e}) has CVaR compliance {}{cb:.6e} m/N above the {} branch's optimum {ca:.6e} m/N",
                    if full { "" } else { "at least " },
                    first.name()
                );
                r
            }
            _ => solve_branch(&setup, &s, &problem(second), st)?,
        }
    };
    let (pre, clr) = match first {
        Branch::Preloaded => (a, b),
        Branch::Clearance => (b, a),
    };
    let c = |r: &RobustBranch| r.cvar_compliance.unwrap_or(f64::INFINITY);
    let (best, other) = if c(&pre) <= c(&clr) {
        (pre, clr)
    } else {
        (clr, pre)
    };
    let (Some(design), Some(claim)) = (best.design, best.claimed_quantile_stiffness) else {
        return Err(Error::bad(
            "design_limits",
            format!(
                "no design meets the chance constraints at S_d = {:.3} um with q = {}",
                base.inputs.sd * 1e6,
                st.quantile
            ),
        ));
    };
    let verification = verify(&setup, design, st, claim)?;
    let nominal_quantile_stiffness = if !nominal_mc {
        None
    } else if nominal_sol.design == design {
        Some(verification.quantile_stiffness)
    } else {
        Some(verify(&setup, nominal_sol.design, st, 0.0)?.quantile_stiffness)
    };
    Ok(RobustOptimum {
        settings: *st,
        sd: base.inputs.sd,
        best,
        other,
        nominal: nominal_sol.design,
        nominal_stiffness: nominal_sol.stiffness,
        nominal_quantile_stiffness,
        verification,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

pub use super::grades::{grades, robust_design, GradeRow, GradeTable, MethodRow, RobustRun};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimise::limits_of;

    /// The early stop's bound never exceeds the CVaR it bounds: any first part of 100 random
    /// compliances, against the CVaR of all of them and of all less some failed draws; and it
    /// is the CVaR itself when the part is the whole.
    #[test]
    fn the_tail_bound_of_a_part_is_below_the_cvar_of_the_whole() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Uniform};
        let mut g = rand::rngs::ChaCha8Rng::seed_from_u64(3);
        let u = Uniform::new(1.0, 2.0).unwrap();
        let cuts = Uniform::new(1usize, 100).unwrap();
        for q in [0.05, 0.1, 0.23] {
            for _ in 0..200 {
                let c: Vec<f64> = (0..100).map(|_| u.sample(&mut g)).collect();
                let whole = stats::cvar_of(&mut c.clone(), q);
                // measured 0 (the same sum), tolerance 1e-14 (the round-off floor)
                assert!((tail_lower_bound(&c, 100, q) / whole - 1.0).abs() < 1e-14);
                let cut = cuts.sample(&mut g);
                let b = tail_lower_bound(&c[..cut], 100, q);
                assert!(b <= whole, "{b} > {whole} (first {cut})");
                // Draws that fail after the part are left out of the whole.
                let mut less: Vec<f64> = c[..cut].to_vec();
                less.extend(c[cut..].iter().skip(3));
                assert!(b <= stats::cvar_of(&mut less, q) * (1.0 + 1e-14));
            }
        }
    }

    /// Feasibility of the limits alone against the full program, on hand-made fits of one
    /// chance constraint h_j(x) = gam_j + del_j x over 100 draws at q = 0.05 (CVaR over the
    /// worst 5 draws).
    #[test]
    fn the_limits_alone_decide_feasibility_as_the_full_program_does() {
        let p = Params::default_set();
        let lim = limits_of(&p);
        let s = surrogate::fit(&p, &lim).unwrap();
        let problem = BranchProblem::clearance(&s, &lim);
        let rows = kept(&problem);
        let (lo, hi) = interval(&rows).unwrap();
        let st = RobustSettings::default();
        let m = st.samples;
        let chances = [Chance::DragTorque];
        // (gam_j, del_j) per draw, and whether some x in [lo, hi] has CVaR_0.95(h) <= 0,
        // worked out by hand:
        type Case = (&'static str, Vec<(f64, f64)>, bool);
        let cases: Vec<Case> = vec![
            // Every draw meets the limit everywhere.
            ("all met", vec![(-0.1, 0.0); m], true),
            // 10 of 100 draws violate it by 1 everywhere: the worst 5 average 1 > 0.
            (
                "10 % violate",
                (0..m)
                    .map(|j| (if j < 10 { 1.0 } else { -0.1 }, 0.0))
                    .collect(),
                false,
            ),
            // 4 draws violate by 1, 96 meet by 0.1: worst 5 average (4 - 0.1) / 5 = 0.78 > 0.
            (
                "4 violate by 1",
                (0..m)
                    .map(|j| (if j < 4 { 1.0 } else { -0.1 }, 0.0))
                    .collect(),
                false,
            ),
            // 4 draws violate by 0.1, 96 meet by 1: worst 5 average (0.4 - 1) / 5 < 0.
            (
                "4 violate by 0.1",
                (0..m)
                    .map(|j| (if j < 4 { 0.1 } else { -1.0 }, 0.0))
                    .collect(),
                true,
            ),
            // h = 1 - 2 x / hi for every draw: met for x >= hi / 2, inside [lo, hi].
            ("met above hi/2", vec![(1.0, -2.0 / hi); m], true),
            // h = 1 - 0.5 x / hi: above 0.5 everywhere on [lo, hi].
            ("never met", vec![(1.0, -0.5 / hi); m], false),
        ];
        assert!(
            lo < 0.5 * hi,
            "the interval must reach below hi/2 for the cases"
        );
        for (name, fits, feasible) in cases {
            let gam = vec![fits.iter().map(|f| f.0).collect::<Vec<_>>()];
            let del = vec![fits.iter().map(|f| f.1).collect::<Vec<_>>()];
            let l = Limits {
                branch: Branch::Clearance,
                rows: &rows,
                lo,
                hi,
                chances: &chances,
                gam: &gam,
                del: &del,
            };
            let alpha = vec![1e-8; m];
            let beta: Vec<f64> = (0..m).map(|j| 1e-3 * (1.0 + 0.01 * j as f64)).collect();
            let alone = program(&s, &l, &st, None).unwrap();
            let full = program(&s, &l, &st, Some((&alpha, &beta))).unwrap();
            let ok = |r: &ProgramStatus| matches!(r, ProgramStatus::Solved { .. });
            assert_eq!(ok(&alone), feasible, "{name}: the limits alone");
            assert_eq!(ok(&full), feasible, "{name}: the full program");
            if let ProgramStatus::Solved { x, .. } = &full {
                // The full program minimises the compliance, rising with b: the smallest
                // admissible clearance, hi/2 where the limit binds.
                let b = *x;
                let expect = if name == "met above hi/2" {
                    0.5 * hi
                } else {
                    lo
                };
                assert!(
                    (b - expect).abs() < 1e-5 * hi,
                    "{name}: b = {b:e}, expected {expect:e}"
                );
            }
        }
    }
}
