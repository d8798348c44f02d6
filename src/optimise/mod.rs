//! The clearance and preload optimiser (docs/optimiser.md).
//!
//! A design is either a clearance b (P = 0) or a preload P (b = 0): the choice is disjunctive,
//! so each branch is a convex program of its own ([`conic`]), solved with Clarabel on
//! surrogates fitted from the model ([`surrogate`]) under the `[design_limits]` table
//! ([`limits`]), and the stiffer feasible branch wins. The optimum is checked on the nonlinear
//! dynamic model at itself and at feasible neighbours ([`verify`]); [`space`] lays out each
//! branch's design space (surrogate, limits, nonlinear points) for the report.

pub mod conic;
pub mod limits;
pub mod methods;
pub mod operating;
pub mod space;
pub mod surrogate;
pub mod verify;

use crate::error::{Error, Result};
use crate::model::Model;
use crate::params::Params;
use conic::{BranchProblem, BranchSolution, Outcome};
use limits::{BranchChoice, DesignLimits};
use serde::Serialize;
use serde_json::{json, Map, Value};
use std::time::Instant;
use surrogate::Surrogates;

/// A design: clearance per flank b (m) or internal preload P (N), never both.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Design {
    /// Clearance per flank b (m).
    pub clearance: f64,
    /// Preload P (N).
    pub preload: f64,
}

impl Design {
    /// A preloaded design.
    pub fn preloaded(p: f64) -> Design {
        Design {
            clearance: 0.0,
            preload: p,
        }
    }

    /// A clearance design.
    pub fn clearance(b: f64) -> Design {
        Design {
            clearance: b,
            preload: 0.0,
        }
    }
}

/// The two branches of the disjunction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Branch {
    /// b = 0, P > 0.
    Preloaded,
    /// P = 0, b >= 0.
    Clearance,
}

impl Branch {
    /// The branch's name as printed.
    pub fn name(&self) -> &'static str {
        match self {
            Branch::Preloaded => "preloaded",
            Branch::Clearance => "clearance",
        }
    }
}

/// The design limits of a parameter set (the defaults when the config has no table).
pub fn limits_of(p: &Params) -> DesignLimits {
    p.inputs.design_limits.clone().unwrap_or_default()
}

/// Figures of merit of a design, computed on the model (machining errors of stream 0).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    /// Lost motion 4 b (m).
    pub lost_motion: f64,
    /// Drag torque at no load by the surrogate law T0 + tau_P P (N m).
    pub drag_torque: f64,
    /// Drag torque at no load by the full model with its machining errors (N m).
    pub drag_torque_model: f64,
    /// Drag power at the rated speed, from `drag_torque` (W).
    pub drag_power: f64,
    /// Forward efficiency at the life-equivalent thrust: F L/2pi / (F L/2pi + T_f(F)).
    pub efficiency: f64,
    /// L10 life (C_a / P_eq)^3 1e6 (rev), P_eq the more loaded half of the preloaded pair
    /// under F_eq (`contact::pair::preloaded_pair`; F_eq without a preload).
    pub l10_life: f64,
    /// Static tangent stiffness under the mean design load (N/m), none when no thread touches.
    pub static_stiffness: Option<f64>,
    /// Lundberg-Palmgren system life over every thread contact of the thread network at the
    /// life-equivalent load (rev), `network::life` (the catalogue law for uniform sharing).
    pub system_life: f64,
    /// Load at which the preload is lost, on the thread network with the configured preload
    /// method (N); none for a clearance.
    pub lift_off: Option<f64>,
}

/// Computes the figures of `design`.
pub fn figures(
    base: &Params,
    s: &Surrogates,
    lim: &DesignLimits,
    design: Design,
) -> Result<Figures> {
    let p = surrogate::design_params(base, design)?;
    let model = Model::new(&p, 0);
    let w = lim.speed;
    let f = s.load.equivalent;
    let t_drag = surrogate::running_friction_torque(&model, 0.0, w)?;
    let t_load = surrogate::running_friction_torque(&model, f, w)?;
    let useful = f * model.lead_per_rad;
    // The more loaded half of the preloaded pair (Hertz compatibility, `contact::pair`).
    let p_eq = if design.preload > 0.0 {
        design.preload * crate::contact::pair::preloaded_pair(f / design.preload).0
    } else {
        f
    };
    let eq = crate::statics::solve(&model, s.load.mean, 0.0)?;
    Ok(Figures {
        lost_motion: 4.0 * design.clearance,
        drag_torque: s.drag.torque(design.preload),
        drag_torque_model: t_drag,
        drag_power: s.drag.torque(design.preload) * w,
        efficiency: if useful > 0.0 {
            useful / (useful + t_load)
        } else {
            0.0
        },
        l10_life: (lim.dynamic_load_rating / p_eq).powi(3) * 1e6,
        static_stiffness: crate::statics::static_stiffness(&model, &eq).ok(),
        system_life: crate::network::life::life(&p, f, lim.dynamic_load_rating)?,
        lift_off: crate::network::life::lift_off(&p)?,
    })
}

/// One branch's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchReport {
    /// Which branch.
    pub branch: Branch,
    /// Whether it was solved (the `branch` limit may exclude it).
    pub solved: bool,
    /// Whether its limits leave a design.
    pub feasible: bool,
    /// Its optimum.
    pub solution: Option<BranchSolution>,
    /// Figures of its optimum.
    pub figures: Option<Figures>,
    /// Conflicting limits when infeasible.
    pub conflict: Vec<String>,
    /// Their meanings with numbers.
    pub conflict_meanings: Vec<String>,
    /// The program.
    pub problem: BranchProblem,
}

/// Wall-clock times of the stages (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Timings {
    /// Fitting the surrogates (nonlinear model at the sample designs).
    pub fit: f64,
    /// Both conic programs.
    pub solve: f64,
    /// Figures of the optima.
    pub figures: f64,
    /// Verification on the nonlinear model.
    pub verify: f64,
    /// Total.
    pub total: f64,
}

/// The optimiser's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Optimisation {
    /// The limits used.
    pub limits: DesignLimits,
    /// The fitted surrogates.
    pub surrogates: Surrogates,
    /// The chosen (stiffer feasible) branch.
    pub best: BranchReport,
    /// The other branch.
    pub other: BranchReport,
    /// Nonlinear verification of the optimum, when asked for.
    pub verification: Option<verify::Verification>,
    /// Stage times.
    pub timings: Timings,
}

fn report(problem: BranchProblem, solved: bool) -> Result<BranchReport> {
    let mut r = BranchReport {
        branch: problem.branch,
        solved,
        feasible: false,
        solution: None,
        figures: None,
        conflict: Vec::new(),
        conflict_meanings: Vec::new(),
        problem,
    };
    if solved {
        match r.problem.solve()? {
            Outcome::Optimal(s) => {
                r.feasible = true;
                r.solution = Some(s);
            }
            Outcome::Infeasible { conflict, meanings } => {
                r.conflict = conflict;
                r.conflict_meanings = meanings;
            }
        }
    }
    Ok(r)
}

/// Solves both branches on already fitted surrogates and picks the stiffer feasible one.
/// Errors name the conflicting limits of every solved branch when none is feasible.
pub fn solve_branches(s: &Surrogates, lim: &DesignLimits) -> Result<(BranchReport, BranchReport)> {
    let pre = report(
        BranchProblem::preloaded(s, lim),
        lim.branch != BranchChoice::Clearance,
    )?;
    let clr = report(
        BranchProblem::clearance(s, lim),
        lim.branch != BranchChoice::Preloaded,
    )?;
    let c = |r: &BranchReport| r.solution.as_ref().map_or(f64::INFINITY, |s| s.compliance);
    let (best, other) = if c(&pre) <= c(&clr) {
        (pre, clr)
    } else {
        (clr, pre)
    };
    if !best.feasible {
        let parts: Vec<String> = [&best, &other]
            .iter()
            .filter(|r| r.solved)
            .map(|r| {
                format!(
                    "{} branch: {} conflict ({})",
                    r.branch.name(),
                    r.conflict.join(" and "),
                    r.conflict_meanings.join("; ")
                )
            })
            .collect();
        let fix = if [&best, &other]
            .iter()
            .any(|r| r.conflict.iter().any(|c| c.starts_with("min_life")))
        {
            match longest_feasible_life(s, lim) {
                Some(l) => format!(
                    "; the longest L10 life the other limits allow is {l:.3e} rev: set \
                     [design_limits] min_life at or below it (or raise dynamic_load_rating)"
                ),
                None => "; no min_life down to 1e3 rev makes it feasible: the other limits \
                         conflict on their own"
                    .into(),
            }
        } else {
            String::new()
        };
        return Err(Error::bad(
            "design_limits",
            format!("no feasible design: {}{fix}", parts.join("; ")),
        ));
    }
    Ok((best, other))
}

/// The largest `min_life` (rev) at which either branch is feasible with the other limits of
/// `lim` unchanged: bisection in ln(min_life) between 1e3 rev and the configured value, to
/// 0.1 %; `None` when even 1e3 rev is infeasible.
fn longest_feasible_life(s: &Surrogates, lim: &DesignLimits) -> Option<f64> {
    let feasible = |life: f64| {
        let l = DesignLimits {
            min_life: life,
            ..lim.clone()
        };
        [
            (
                BranchProblem::preloaded(s, &l),
                l.branch != BranchChoice::Clearance,
            ),
            (
                BranchProblem::clearance(s, &l),
                l.branch != BranchChoice::Preloaded,
            ),
        ]
        .into_iter()
        .any(|(pb, on)| on && matches!(pb.solve(), Ok(Outcome::Optimal(_))))
    };
    let (mut lo, mut hi) = (1e3f64.ln(), lim.min_life.ln());
    if !feasible(lo.exp()) {
        return None;
    }
    while hi - lo > 1e-3 {
        let mid = 0.5 * (lo + hi);
        if feasible(mid.exp()) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo.exp())
}

/// Runs the optimiser on the assembly `base` with its `[design_limits]` (defaults when absent);
/// `verify` adds the nonlinear verification.
pub fn optimise(base: &Params, verify: bool) -> Result<Optimisation> {
    let t0 = Instant::now();
    let lim = limits_of(base);
    limits::validate(&lim)?;
    let s = surrogate::fit(base, &lim)?;
    let t_fit = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (mut best, mut other) = solve_branches(&s, &lim)?;
    let t_solve = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    for r in [&mut best, &mut other] {
        if let Some(sol) = &r.solution {
            r.figures = Some(figures(base, &s, &lim, sol.design)?);
        }
    }
    let t_fig = t2.elapsed().as_secs_f64();
    let t3 = Instant::now();
    let var = |r: &BranchReport| r.solution.as_ref().map(BranchSolution::variable);
    let verification = if verify {
        let x = var(&best).expect("the best branch is feasible");
        let o = var(&other).map(|ox| (&other.problem, ox));
        Some(verify::run(base, &s, &best.problem, x, o)?)
    } else {
        None
    };
    let t_ver = t3.elapsed().as_secs_f64();
    Ok(Optimisation {
        limits: lim,
        surrogates: s,
        best,
        other,
        verification,
        timings: Timings {
            fit: t_fit,
            solve: t_solve,
            figures: t_fig,
            verify: t_ver,
            total: t0.elapsed().as_secs_f64(),
        },
    })
}

fn branch_json(r: &BranchReport, checked: Option<&verify::Checked>) -> Value {
    let mut m = Map::new();
    m.insert("branch".into(), json!(r.branch));
    m.insert("solved".into(), json!(r.solved));
    m.insert("feasible".into(), json!(r.feasible));
    if let Some(s) = &r.solution {
        m.insert("clearance".into(), json!(s.design.clearance));
        m.insert("preload".into(), json!(s.design.preload));
        m.insert("stiffness".into(), json!(s.stiffness));
        m.insert("compliance".into(), json!(s.compliance));
        m.insert("active_constraints".into(), json!(s.active_constraints));
        m.insert("duals".into(), json!(s.duals));
        m.insert("dual_units".into(), json!(s.dual_units));
        m.insert("solver_status".into(), json!(s.status));
        m.insert("iterations".into(), json!(s.iterations));
    }
    if let Some(f) = &r.figures {
        if let Value::Object(fm) = json!(f) {
            m.extend(fm);
        }
    }
    m.insert(
        "verified_stiffness".into(),
        json!(checked.map(|c| c.k_nonlinear)),
    );
    m.insert(
        "surrogate_error".into(),
        json!(checked.map(|c| c.surrogate_error)),
    );
    if !r.conflict.is_empty() {
        m.insert("conflict".into(), json!(r.conflict));
        m.insert("conflict_meanings".into(), json!(r.conflict_meanings));
    }
    m.insert("constraints".into(), json!(r.problem.constraints));
    Value::Object(m)
}

impl Optimisation {
    /// The `optimise --json` object (CONTRACT.md keys first-class, details nested).
    pub fn to_json(&self) -> Map<String, Value> {
        let v = self.verification.as_ref();
        let Value::Object(mut m) = branch_json(&self.best, v.map(|v| &v.optimum)) else {
            unreachable!("branch_json builds an object")
        };
        m.remove("constraints");
        m.insert(
            "other_branch".into(),
            branch_json(&self.other, v.and_then(|v| v.other_branch.as_ref())),
        );
        m.insert("constraints".into(), json!(self.best.problem.constraints));
        m.insert("verification".into(), json!(v));
        m.insert("surrogates".into(), json!(self.surrogates));
        m.insert("design_limits".into(), json!(self.limits));
        m.insert("timings".into(), json!(self.timings));
        m
    }

    /// A short human summary.
    pub fn summary(&self) -> String {
        let mut out = String::new();
        for (tag, r) in [("optimum", &self.best), ("other", &self.other)] {
            match (&r.solution, &r.figures) {
                (Some(s), Some(f)) => {
                    out += &format!(
                        "{tag}: {} branch, b = {:.3} um, P = {:.1} N, stiffness {:.2} N/um (surrogate), active: {}\n  lost motion {:.2} um, drag {:.3} N m, efficiency {:.3}, L10 {:.3e} rev\n",
                        r.branch.name(),
                        s.design.clearance * 1e6,
                        s.design.preload,
                        s.stiffness * 1e-6,
                        if s.active_constraints.is_empty() { "none".to_string() } else { s.active_constraints.join(", ") },
                        f.lost_motion * 1e6,
                        f.drag_torque,
                        f.efficiency,
                        f.l10_life
                    );
                    for (k, d) in &s.duals {
                        if *d > 0.0 {
                            out += &format!("  dual {k}: {d:.4e} {}\n", s.dual_units[k]);
                        }
                    }
                }
                _ if !r.solved => {
                    out += &format!(
                        "{tag}: {} branch not solved (design_limits.branch)\n",
                        r.branch.name()
                    )
                }
                _ => {
                    out += &format!(
                        "{tag}: {} branch infeasible: {}\n",
                        r.branch.name(),
                        r.conflict.join(" and ")
                    )
                }
            }
        }
        if let Some(v) = &self.verification {
            out += &format!(
                "verified (nonlinear, band mean): {:.2} N/um; {} neighbours, best neighbour gain {:+.3} %, max surrogate error {:.3} %\n",
                v.optimum.k_nonlinear * 1e-6,
                v.neighbours.len(),
                100.0 * v.best_neighbour_gain,
                100.0 * v.max_surrogate_error
            );
        }
        out += &format!("time {:.2} s", self.timings.total);
        out
    }
}
