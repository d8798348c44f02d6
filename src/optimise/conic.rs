//! The conic program of each branch, solved with Clarabel (docs/optimiser.md, section 4).
//!
//! Each branch has one design variable x (the preload P in N, or the clearance b in m) and
//! linear limits `coef x <= rhs` in natural units ([`Constraint`]). The preloaded objective
//! c0 + sum a_i P^(-p_i) takes one epigraph variable per term, t_i >= (P / P_ref)^(-p_i), written
//! as the 3-d power cone t_i^alpha (P / P_ref)^(1 - alpha) >= 1 with alpha = 1 / (1 + p_i); the
//! clearance objective is linear. Clarabel's cones act on s = b - A x.
//!
//! Scaling: x' = x / x_ref, every linear row divided by |coef x_ref| (or by |rhs| when the row
//! has no variable), the objective divided by the compliance at x_ref. The dual z_r of a scaled
//! row converts back as d(compliance*) / d(rhs_r) = -z_r s_r C_ref.

use super::limits::DesignLimits;
use super::surrogate::{ClearanceSurrogate, PreloadSurrogate, Surrogates};
use super::{Branch, Design};
use crate::error::{Error, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, PowerConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use serde::Serialize;
use std::collections::BTreeMap;

/// A scaled row (units of x_ref) with less slack than this is active.
pub const ACTIVE_SLACK: f64 = 1e-6;

/// One linear limit `coef x <= rhs` in natural units (x in N or m). Relaxing the limit by one
/// unit of `unit` raises `rhs` by one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Constraint {
    /// Name reported in `active_constraints` and `duals`.
    pub name: &'static str,
    /// Coefficient of the design variable.
    pub coef: f64,
    /// Right-hand side.
    pub rhs: f64,
    /// Unit of `rhs` (the unit a dual is quoted per).
    pub unit: &'static str,
    /// What the row says, with numbers.
    pub meaning: String,
}

/// What a limit `coef x <= rhs` says about the branch variable x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase", tag = "kind", content = "value")]
pub enum Bound {
    /// x <= value (coef > 0): a ceiling.
    Upper(f64),
    /// x >= value (coef < 0): a floor.
    Lower(f64),
    /// The row does not depend on x (coef = 0): every design satisfies it, or none does.
    Fixed {
        /// Whether every design satisfies it (rhs >= 0).
        satisfied: bool,
    },
}

impl Constraint {
    /// The limit as a bound on the design variable (N or m).
    pub fn bound(&self) -> Bound {
        if self.coef > 0.0 {
            Bound::Upper(self.rhs / self.coef)
        } else if self.coef < 0.0 {
            Bound::Lower(self.rhs / self.coef)
        } else {
            Bound::Fixed {
                satisfied: self.rhs >= 0.0,
            }
        }
    }
}

/// The objective of a branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Objective {
    /// c0 + sum a_i P^(-p_i).
    Preloaded(PreloadSurrogate),
    /// c_e + g b.
    Clearance(ClearanceSurrogate),
}

/// One branch's program.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchProblem {
    /// Which branch.
    pub branch: Branch,
    /// Its limits.
    pub constraints: Vec<Constraint>,
    /// Scale of the design variable (N or m).
    pub x_ref: f64,
    /// Its objective (compliance, m/N).
    pub objective: Objective,
}

/// The optimum of one branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchSolution {
    /// Which branch.
    pub branch: Branch,
    /// The optimal design.
    pub design: Design,
    /// Surrogate compliance at the optimum (m/N).
    pub compliance: f64,
    /// Surrogate stiffness at the optimum (N/m).
    pub stiffness: f64,
    /// Names of the limits that hold with equality.
    pub active_constraints: Vec<String>,
    /// Stiffness gained per unit of each relaxed limit (N/m per unit of the limit), >= 0.
    pub duals: BTreeMap<String, f64>,
    /// The unit each dual is quoted in.
    pub dual_units: BTreeMap<String, String>,
    /// Clarabel's status.
    pub status: String,
    /// Interior-point iterations.
    pub iterations: u32,
}

impl BranchSolution {
    /// The optimal value of the branch variable: P (N) or b (m).
    pub fn variable(&self) -> f64 {
        match self.branch {
            Branch::Preloaded => self.design.preload,
            Branch::Clearance => self.design.clearance,
        }
    }
}

/// What solving a branch gave.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// An optimum.
    Optimal(BranchSolution),
    /// Clarabel's certificate of primal infeasibility, read as the conflicting limits.
    Infeasible {
        /// Names of the limits with weight in the certificate.
        conflict: Vec<String>,
        /// Their meanings with numbers.
        meanings: Vec<String>,
    },
}

fn um(x: f64) -> String {
    format!("{:.3} um", x * 1e6)
}

impl BranchProblem {
    /// The preloaded branch (b = 0, variable P >= 0).
    pub fn preloaded(s: &Surrogates, lim: &DesignLimits) -> BranchProblem {
        let d = &s.drag;
        let w = lim.speed;
        let p_life = life_load_ceiling(lim);
        let f_eq = s.load.equivalent;
        let p_err = s.preload_per_approach * (lim.error_quantile * s.sd).powf(1.5);
        let p_lift = lim.lift_off_margin * s.load.lift_off_preload;
        let ceiling = lim.preload_ceiling_ratio * lim.dynamic_load_rating;
        let constraints = vec![
            Constraint {
                name: "max_drag_torque",
                coef: d.tau_p,
                rhs: lim.max_drag_torque - d.t0,
                unit: "N m",
                meaning: format!(
                    "drag torque {:.4e} + {:.4e} P <= {} N m",
                    d.t0, d.tau_p, lim.max_drag_torque
                ),
            },
            Constraint {
                name: "max_drag_power",
                coef: w * d.tau_p,
                rhs: lim.max_drag_power - w * d.t0,
                unit: "W",
                meaning: format!("drag power at {w} rad/s <= {} W", lim.max_drag_power),
            },
            Constraint {
                name: "preload_ceiling",
                coef: 1.0,
                rhs: ceiling,
                unit: "N",
                meaning: format!("P <= {} C_a = {ceiling:.1} N", lim.preload_ceiling_ratio),
            },
            Constraint {
                name: "min_life",
                coef: 1.0,
                rhs: max_preload_for_life(p_life, f_eq),
                unit: "N",
                meaning: format!(
                    "the more loaded half P x1(F_eq/P) <= C_a (1e6/L_min)^(1/3) = {p_life:.1} N (F_eq = {f_eq:.1} N, the preloaded pair's Hertz law), i.e. P <= {:.1} N",
                    max_preload_for_life(p_life, f_eq)
                ),
            },
            life_load_constraint(p_life, f_eq),
            Constraint {
                name: "preload_error_floor",
                coef: -1.0,
                rhs: -p_err,
                unit: "N",
                meaning: format!(
                    "P >= N n K_max (z_q S_d)^(3/2) = {p_err:.1} N (every thread loaded under the error spread)"
                ),
            },
            Constraint {
                name: "lift_off_floor",
                coef: -1.0,
                rhs: -p_lift,
                unit: "N",
                meaning: format!(
                    "P >= {} F_peak / 2^(3/2) = {p_lift:.1} N (no flank unloads under the design load)",
                    lim.lift_off_margin
                ),
            },
        ];
        BranchProblem {
            branch: Branch::Preloaded,
            constraints,
            x_ref: s.load.peak,
            objective: Objective::Preloaded(s.preloaded.clone()),
        }
    }

    /// The clearance branch (P = 0, variable b >= 0).
    pub fn clearance(s: &Surrogates, lim: &DesignLimits) -> BranchProblem {
        let d = &s.drag;
        let w = lim.speed;
        let p_life = life_load_ceiling(lim);
        let f_eq = s.load.equivalent;
        let b_err = lim.error_quantile * s.sd;
        let constraints = vec![
            Constraint {
                name: "min_clearance",
                coef: -1.0,
                rhs: -lim.min_clearance,
                unit: "m",
                meaning: format!("b >= b_min = {}", um(lim.min_clearance)),
            },
            Constraint {
                name: "clearance_error_floor",
                coef: -1.0,
                rhs: -b_err,
                unit: "m",
                meaning: format!("b >= z_q S_d = {} (no thread in interference)", um(b_err)),
            },
            Constraint {
                name: "max_lost_motion",
                coef: 4.0,
                rhs: lim.max_lost_motion,
                unit: "m",
                meaning: format!(
                    "lost motion 4 b <= {}, i.e. b <= {}",
                    um(lim.max_lost_motion),
                    um(lim.max_lost_motion / 4.0)
                ),
            },
            Constraint {
                name: "max_drag_torque",
                coef: 0.0,
                rhs: lim.max_drag_torque - d.t0,
                unit: "N m",
                meaning: format!(
                    "drag torque {:.4e} N m <= {} N m",
                    d.t0, lim.max_drag_torque
                ),
            },
            Constraint {
                name: "max_drag_power",
                coef: 0.0,
                rhs: lim.max_drag_power - w * d.t0,
                unit: "W",
                meaning: format!("drag power {:.4e} W <= {} W", w * d.t0, lim.max_drag_power),
            },
            life_load_constraint(p_life, f_eq),
        ];
        BranchProblem {
            branch: Branch::Clearance,
            constraints,
            x_ref: s.load.hertz_approach,
            objective: Objective::Clearance(s.clearance.clone()),
        }
    }

    /// Surrogate compliance at design variable `x` (m/N).
    pub fn compliance(&self, x: f64) -> f64 {
        match &self.objective {
            Objective::Preloaded(s) => s.compliance(x),
            Objective::Clearance(s) => s.compliance(x),
        }
    }

    /// The design with variable `x`.
    pub fn design(&self, x: f64) -> Design {
        match self.branch {
            Branch::Preloaded => Design::preloaded(x),
            Branch::Clearance => Design::clearance(x),
        }
    }

    /// The branch variable of `design`: its preload (N) or its clearance (m).
    pub fn variable_of(&self, design: Design) -> f64 {
        match self.branch {
            Branch::Preloaded => design.preload,
            Branch::Clearance => design.clearance,
        }
    }

    /// Names of the limits that `x` violates by more than `rel` (relative to the row's size).
    pub fn violated(&self, x: f64, rel: f64) -> Vec<&'static str> {
        self.constraints
            .iter()
            .filter(|c| c.coef * x - c.rhs > rel * c.rhs.abs().max((c.coef * x).abs()).max(1e-300))
            .map(|c| c.name)
            .collect()
    }

    /// The interval of x the limits leave, `None` when empty (in natural units, no tolerance).
    pub fn feasible_interval(&self) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
        for c in &self.constraints {
            match c.bound() {
                Bound::Upper(x) => hi = hi.min(x),
                Bound::Lower(x) => lo = lo.max(x),
                Bound::Fixed { satisfied: false } => return None,
                Bound::Fixed { satisfied: true } => {}
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// Builds and solves the program with the limits `include`d (by index) in Clarabel.
    fn run(&self, include: &[bool]) -> Result<Raw> {
        let terms: Vec<(f64, f64)> = match &self.objective {
            Objective::Preloaded(s) => s
                .terms
                .iter()
                .map(|t| (t.coefficient, t.exponent))
                .collect(),
            Objective::Clearance(_) => Vec::new(),
        };
        let nt = terms.len();
        // Variables: [x', t_1..t_nt, u] (u = 1 fixed, the constant of the power cones).
        let nvar = if nt > 0 { nt + 2 } else { 1 };
        let iu = nt + 1;
        let c_ref = self.compliance(self.x_ref);
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let mut rhs: Vec<f64> = Vec::new();
        let mut which: Vec<(usize, f64)> = Vec::new(); // (constraint index, row scale)
        for (i, c) in self.constraints.iter().enumerate() {
            let a = c.coef * self.x_ref;
            if !include[i] || (a == 0.0 && c.rhs >= 0.0) {
                continue; // excluded, or always satisfied and never active
            }
            let s = if a != 0.0 {
                1.0 / a.abs()
            } else {
                1.0 / c.rhs.abs()
            };
            let mut r = vec![0.0; nvar];
            r[0] = a * s;
            rows.push(r);
            rhs.push(c.rhs * s);
            which.push((i, s));
        }
        let n_lin = rows.len();
        let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
        if n_lin > 0 {
            cones.push(NonnegativeConeT(n_lin));
        }
        let mut q = vec![0.0; nvar];
        match &self.objective {
            Objective::Clearance(s) => {
                q[0] = s.g * self.x_ref / c_ref;
                // x' >= 0 always (b and P are magnitudes); unnamed.
                rows.push(vec![-1.0]);
                rhs.push(0.0);
                cones.push(NonnegativeConeT(1));
            }
            Objective::Preloaded(_) => {
                let mut r = vec![0.0; nvar];
                r[iu] = 1.0;
                rows.push(r);
                rhs.push(1.0);
                cones.push(ZeroConeT(1));
                for (i, &(a, p)) in terms.iter().enumerate() {
                    q[1 + i] = a * self.x_ref.powf(-p) / c_ref;
                    for col in [1 + i, 0, iu] {
                        let mut r = vec![0.0; nvar];
                        r[col] = -1.0;
                        rows.push(r);
                        rhs.push(0.0);
                    }
                    cones.push(PowerConeT(1.0 / (1.0 + p)));
                }
            }
        }
        let a_mat = CscMatrix::from(&rows);
        let p_mat = CscMatrix::zeros((nvar, nvar));
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 200,
            tol_gap_abs: 1e-10,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-10,
            ..DefaultSettings::default()
        };
        let mut solver =
            DefaultSolver::new(&p_mat, &q, &a_mat, &rhs, &cones, settings).map_err(|e| {
                Error::bad(
                    "optimise",
                    format!("conic problem rejected by Clarabel: {e}"),
                )
            })?;
        solver.solve();
        let sol = &solver.solution;
        Ok(Raw {
            status: sol.status,
            x0: sol.x[0],
            z: sol.z[..n_lin].to_vec(),
            s: sol.s[..n_lin].to_vec(),
            iterations: sol.iterations,
            which,
            c_ref,
        })
    }

    /// Solves the branch with Clarabel. When Clarabel reports primal infeasibility, the
    /// conflicting limits are an irreducible infeasible subset found by a deletion filter: each
    /// limit, least weighted in Clarabel's certificate first, is dropped for good when the rest
    /// stays infeasible (Clarabel's status again), so what remains conflicts and every member
    /// is needed for the conflict.
    pub fn solve(&self) -> Result<Outcome> {
        let all = vec![true; self.constraints.len()];
        let raw = self.run(&all)?;
        match raw.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                Ok(Outcome::Optimal(self.solution(&raw)))
            }
            st if is_infeasible(st) => {
                // Rows that are always satisfied never enter a conflict.
                let mut keep = vec![false; self.constraints.len()];
                for &(i, _) in &raw.which {
                    keep[i] = true;
                }
                let mut order: Vec<(usize, f64)> = raw
                    .which
                    .iter()
                    .zip(&raw.z)
                    .map(|(&(i, _), &z)| (i, z))
                    .collect();
                order.sort_by(|a, b| a.1.total_cmp(&b.1));
                for (i, _) in order {
                    keep[i] = false;
                    if !is_infeasible(self.run(&keep)?.status) {
                        keep[i] = true;
                    }
                }
                let members: Vec<&Constraint> = self
                    .constraints
                    .iter()
                    .zip(&keep)
                    .filter(|(_, &k)| k)
                    .map(|(c, _)| c)
                    .collect();
                Ok(Outcome::Infeasible {
                    conflict: members.iter().map(|c| c.name.to_string()).collect(),
                    meanings: members.iter().map(|c| c.meaning.clone()).collect(),
                })
            }
            other => Err(Error::bad(
                "optimise",
                format!(
                    "the conic solver of the {} branch stopped with status {other:?}",
                    self.branch.name()
                ),
            )),
        }
    }

    fn solution(&self, raw: &Raw) -> BranchSolution {
        // Clamped into the admissible interval: an optimum on a limit lands on it exactly
        // instead of 1e-12 outside.
        let (lo, hi) = self.feasible_interval().unwrap_or((0.0, f64::INFINITY));
        let x = (raw.x0 * self.x_ref).clamp(lo, hi);
        let compliance = self.compliance(x);
        let mut duals = BTreeMap::new();
        let mut units = BTreeMap::new();
        for c in &self.constraints {
            duals.insert(c.name.to_string(), 0.0);
            units.insert(c.name.to_string(), format!("N/m per {}", c.unit));
        }
        let mut active = Vec::new();
        for (r, &(i, s)) in raw.which.iter().enumerate() {
            let c = &self.constraints[i];
            // Active: scaled slack below ACTIVE_SLACK. Only active limits keep their dual
            // (complementary slackness; the interior point leaves z ~ mu / s elsewhere).
            if raw.s[r] < ACTIVE_SLACK {
                active.push(c.name.to_string());
                // Stiffness gained per unit relaxation: dk = -dC / C^2, dC/drhs = -z s C_ref.
                duals.insert(
                    c.name.to_string(),
                    raw.z[r].max(0.0) * s * raw.c_ref / (compliance * compliance),
                );
            }
        }
        BranchSolution {
            branch: self.branch,
            design: self.design(x),
            compliance,
            stiffness: 1.0 / compliance,
            active_constraints: active,
            duals,
            dual_units: units,
            status: format!("{:?}", raw.status),
            iterations: raw.iterations,
        }
    }
}

/// What one Clarabel run left.
struct Raw {
    status: SolverStatus,
    x0: f64,
    z: Vec<f64>,
    s: Vec<f64>,
    iterations: u32,
    which: Vec<(usize, f64)>,
    c_ref: f64,
}

fn is_infeasible(s: SolverStatus) -> bool {
    matches!(
        s,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
    )
}

/// The largest equivalent load the life limit admits, C_a (1e6 / L_min)^(1/3) (N).
pub fn life_load_ceiling(lim: &DesignLimits) -> f64 {
    lim.dynamic_load_rating * (1e6 / lim.min_life).cbrt()
}

/// The largest preload P whose more loaded half carries at most `p_life` (N) under the
/// equivalent load `f_eq` (N): P x1(F_eq / P) = P_life by bisection (`contact::pair`; P x1 grows
/// with P, from F_eq at the lift-off preload F_eq / 2^(3/2) to P_life at P = P_life and beyond),
/// to 1e-12 of P_life. Where F_eq exceeds P_life no preload lives that long: the bound is then
/// the lift-off preload, and `min_life_load` names the conflict.
pub fn max_preload_for_life(p_life: f64, f_eq: f64) -> f64 {
    let lift = f_eq.abs() / 2f64.powf(1.5);
    if f_eq.abs() >= p_life {
        return lift;
    }
    let heavier = |p: f64| p * crate::contact::pair::preloaded_pair(f_eq / p).0;
    let (lo, _) = crate::contact::bracket_increasing_root(
        |p| heavier(p) - p_life,
        lift,
        p_life,
        1e-12 * p_life,
    );
    lo
}

/// The L10 life limit on the design load alone, which no design variable changes: the
/// equivalent load F_eq (N) must not exceed the life load C_a (1e6/L_min)^(1/3) = `p_life` (N).
/// Both branches carry it so that an infeasible load is named in either.
fn life_load_constraint(p_life: f64, f_eq: f64) -> Constraint {
    Constraint {
        name: "min_life_load",
        coef: 0.0,
        rhs: p_life - f_eq,
        unit: "N",
        meaning: format!("F_eq = {f_eq:.1} N <= C_a (1e6/L_min)^(1/3) = {p_life:.1} N"),
    }
}

#[cfg(test)]
mod life_bound_tests {
    use super::max_preload_for_life;

    /// Without load both halves carry P, so the bound is P_life itself; a load beyond P_life
    /// leaves only the lift-off preload F / 2^(3/2); in between the bound's heavier half sits
    /// at P_life by the Hertz law solved here by fixed-point iteration on x2 (the test's own).
    #[test]
    fn the_life_bound_is_the_preload_whose_heavier_half_carries_p_life() {
        assert!((max_preload_for_life(10_000.0, 0.0) / 10_000.0 - 1.0).abs() < 1e-11);
        assert_eq!(
            max_preload_for_life(1_000.0, 2_000.0),
            2_000.0 / 2f64.powf(1.5)
        );
        let (p_life, f) = (10_000.0, 6_000.0);
        let p = max_preload_for_life(p_life, f);
        // x2 = (2 - (x2 + r)^(2/3))^(3/2) by iteration from 0.5.
        let r = f / p;
        let mut x2: f64 = 0.5;
        for _ in 0..500 {
            x2 = 0.5 * x2 + 0.5 * (2.0 - (x2 + r).powf(2.0 / 3.0)).max(0.0).powf(1.5);
        }
        // measured 3e-13 (the bisection's 1e-12 of P_life); tolerance 3e-12
        assert!(
            (p * (x2 + r) / p_life - 1.0).abs() < 3e-12,
            "{}",
            p * (x2 + r)
        );
    }
}
