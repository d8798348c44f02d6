//! The grade table (which machining-error grade a stiffness target needs: the robust optimum
//! at each grade, docs/robust.md section 4) and the `optimise --robust` run that carries it, with
//! its JSON. Split from [`super::cvar`], whose chance-constrained optimiser each row runs.

use super::cvar::{optimise, optimise_with, RobustOptimum, RobustSettings};
use super::failed::FailedDraw;
use super::stats;
use crate::error::{Error, Result};
use crate::optimise::Branch;
use crate::params::{ErrorModel, Inputs, Params, PreloadMethod, ALL_GRADES};
use serde::Serialize;

/// One grade's row of the grade table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GradeRow {
    /// Grade name (IT5 ... IT9 of the paper's error model; "class 1" ... "class 10" of the
    /// component model).
    pub grade: String,
    /// Its per-thread thickness S_d (m).
    pub sd: f64,
    /// Its lead-accuracy class (the component model), none for the paper's model.
    pub accuracy_class: Option<u32>,
    /// The robust optimum's clearance (m), none when no design meets the limits.
    pub clearance: Option<f64>,
    /// The robust optimum's preload (N).
    pub preload: Option<f64>,
    /// The verified q-quantile band stiffness (N/m).
    pub quantile_stiffness: Option<f64>,
    /// Its 95 % interval (N/m).
    pub confidence: Option<[f64; 2]>,
    /// Why no design meets the limits, when none does.
    pub reason: Option<String>,
}

/// The grade table and the coarsest grade meeting a target.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GradeTable {
    /// The target q-quantile band stiffness (N/m).
    pub target: f64,
    /// Coarsest grade whose robust optimum meets it.
    pub grade: Option<String>,
    /// Every grade, finest first.
    pub rows: Vec<GradeRow>,
    /// The grades' optima (finest first; none where infeasible).
    #[serde(skip)]
    pub optima: Vec<Option<RobustOptimum>>,
    /// Frequencies at which the design band was sampled (`[design_limits] band_points` of the
    /// run).
    #[serde(skip)]
    pub band_points: u32,
}

/// The robust optimum at every grade IT5 ... IT9 of the assembly `base` and the coarsest grade
/// whose verified q-quantile stiffness reaches `target` (N/m). `None` for the grade when no
/// grade does (the caller names the best reachable value: [`GradeTable::best`]).
pub fn grades(base: &Params, st: &RobustSettings, target: f64) -> Result<GradeTable> {
    let mut rows = Vec::new();
    let mut optima = Vec::new();
    for (g, (name, inp)) in grade_inputs(&base.inputs).into_iter().enumerate() {
        let (sd, accuracy_class) = (inp.sd, class_of(&inp));
        let p = Params::resolve(inp)?;
        match optimise_with(&p, st, g == 0) {
            Ok(o) => {
                let d = o.best.design.expect("feasible");
                rows.push(GradeRow {
                    grade: name,
                    sd,
                    accuracy_class,
                    clearance: Some(d.clearance),
                    preload: Some(d.preload),
                    quantile_stiffness: Some(o.verification.quantile_stiffness),
                    confidence: Some(o.verification.confidence),
                    reason: None,
                });
                optima.push(Some(o));
            }
            Err(e @ Error::BadInput { .. }) if e.to_string().starts_with("design_limits") => {
                rows.push(GradeRow {
                    grade: name,
                    sd,
                    accuracy_class,
                    clearance: None,
                    preload: None,
                    quantile_stiffness: None,
                    confidence: None,
                    reason: Some(e.to_string()),
                });
                optima.push(None);
            }
            Err(e) => return Err(e),
        }
    }
    let grade = rows
        .iter()
        .rev()
        .find(|r| r.quantile_stiffness.is_some_and(|k| k >= target))
        .map(|r| r.grade.clone());
    Ok(GradeTable {
        target,
        grade,
        rows,
        optima,
        band_points: crate::optimise::limits_of(base).band_points,
    })
}

/// The grades a table runs, finest first, with their inputs: the paper's error model sweeps
/// the thickness S_d over IT5 ... IT9; the component model sweeps the lead-accuracy classes 1
/// ... 10 (each class's component magnitudes, the configured thickness `sd` kept).
pub fn grade_inputs(base: &Inputs) -> Vec<(String, Inputs)> {
    match base.error_model {
        ErrorModel::Paper => ALL_GRADES
            .iter()
            .map(|&(name, sd)| {
                let mut inp = base.clone();
                inp.sd = sd;
                (name.to_string(), inp)
            })
            .collect(),
        ErrorModel::Components => crate::params::errors::ACCURACY_CLASSES
            .iter()
            .map(|&c| {
                let mut inp = base.clone();
                inp.accuracy_class = c;
                inp.error_components = None;
                (format!("class {c}"), inp)
            })
            .collect(),
    }
}

/// The accuracy class of inputs of the component model.
fn class_of(inp: &Inputs) -> Option<u32> {
    (inp.error_model == ErrorModel::Components).then_some(inp.accuracy_class)
}

impl GradeTable {
    /// The best reachable q-quantile stiffness (N/m) and its grade.
    pub fn best(&self) -> Option<(f64, &str)> {
        self.rows
            .iter()
            .filter_map(|r| r.quantile_stiffness.map(|k| (k, r.grade.as_str())))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    }
}

/// What `optimise --robust` computes: the robust optimum at the configured grade and, with a
/// target, the grade table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustRun {
    /// The robust optimum at the assembly's own S_d.
    pub optimum: RobustOptimum,
    /// The grade table (with a target).
    pub grades: Option<GradeTable>,
    /// The preload method of `optimum`.
    pub preload_method: PreloadMethod,
    /// The error model of every draw.
    pub error_model: ErrorModel,
    /// Without a target: the robust optimum of each preload method (interference, double nut);
    /// the configured method's is `optimum` (one optimum per config, as `optimise` and the
    /// report), the other is an alternative. With a target the grade table runs the configured
    /// method only.
    pub methods: Vec<MethodRow>,
}

/// One preload method's robust optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodRow {
    /// The preload method.
    pub preload_method: PreloadMethod,
    /// The winning branch.
    pub branch: Branch,
    /// Its clearance (m).
    pub clearance: f64,
    /// Its preload (N).
    pub preload: f64,
    /// Verified q-quantile band stiffness (N/m).
    pub quantile_stiffness: f64,
    /// Its 95 % interval (N/m).
    pub confidence: [f64; 2],
}

impl MethodRow {
    fn of(m: PreloadMethod, o: &RobustOptimum) -> MethodRow {
        let d = o.best.design.unwrap_or(o.nominal);
        MethodRow {
            preload_method: m,
            branch: o.best.branch,
            clearance: d.clearance,
            preload: d.preload,
            quantile_stiffness: o.verification.quantile_stiffness,
            confidence: o.verification.confidence,
        }
    }
}

/// The `optimise --robust` entry point: the robust optimum of `base`, and with a `target`
/// q-quantile stiffness (N/m) the coarsest grade meeting it. A target that no grade meets is
/// bad input naming the best reachable value.
pub fn robust_design(base: &Params, st: &RobustSettings, target: Option<f64>) -> Result<RobustRun> {
    stats::check_claim(st.quantile, st.samples)?;
    let Some(k) = target else {
        // Each preload method (as `optimise::methods`); the configured one is the result, the
        // other its alternative.
        let mut runs = Vec::new();
        for m in [PreloadMethod::Interference, PreloadMethod::DoubleNut] {
            let mut inp = base.inputs.clone();
            inp.preload_method = m;
            runs.push((m, optimise(&Params::resolve(inp)?, st)?));
        }
        let pick = runs
            .iter()
            .position(|(m, _)| *m == base.inputs.preload_method)
            .unwrap_or(0);
        let methods = runs.iter().map(|(m, o)| MethodRow::of(*m, o)).collect();
        let (preload_method, optimum) = runs.swap_remove(pick);
        return Ok(RobustRun {
            optimum,
            grades: None,
            preload_method,
            error_model: base.inputs.error_model,
            methods,
        });
    };
    if !(k.is_finite() && k > 0.0) {
        return Err(Error::bad(
            "--target-stiffness",
            format!("{k} N/m must be a positive stiffness"),
        ));
    }
    let table = grades(base, st, k)?;
    if table.grade.is_none() {
        let best = table
            .best()
            .map(|(v, g)| format!("the best reachable is {v:.4e} N/m ({g})"))
            .unwrap_or_else(|| "no grade has a feasible design".into());
        return Err(Error::bad(
            "--target-stiffness",
            format!(
                "{k:.4e} N/m at the {} quantile is met by no grade {}: {best}",
                st.quantile,
                match base.inputs.error_model {
                    ErrorModel::Paper => "IT5-IT9",
                    ErrorModel::Components => "(accuracy class 1-10)",
                }
            ),
        ));
    }
    // The configured assembly's own row, when the table has it (a component model with its
    // magnitudes overridden has none: its optimum is run on its own).
    let own = grade_inputs(&base.inputs)
        .into_iter()
        .position(|(_, inp)| {
            let p = Params::resolve(inp);
            p.is_ok_and(|p| {
                p.inputs.sd == base.inputs.sd && p.error_components == base.error_components
            })
        })
        .and_then(|i| table.optima[i].clone());
    let optimum = match own {
        Some(o) => o,
        None => optimise(base, st)?,
    };
    Ok(RobustRun {
        optimum,
        grades: Some(table),
        preload_method: base.inputs.preload_method,
        error_model: base.inputs.error_model,
        methods: Vec::new(),
    })
}

impl RobustRun {
    /// The draws of the robust optimum's branches and of its verification that were left out of
    /// the statistics because a solve of theirs failed.
    pub fn failed_draws(&self) -> Vec<&FailedDraw> {
        let o = &self.optimum;
        o.best
            .failed_draws
            .iter()
            .chain(&o.other.failed_draws)
            .chain(&o.verification.failed_draws)
            .collect()
    }

    /// The `optimise --robust --json` object: `optimise`'s keys for the robust optimum, plus
    /// `quantile`, `quantile_stiffness`, `confidence`, and with a target `grade` and `grades`.
    pub fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
        use serde_json::json;
        let o = &self.optimum;
        let b = &o.best;
        let d = b.design.expect("a robust optimum has a design");
        let v = &o.verification;
        let mut m = serde_json::Map::new();
        m.insert("clearance".into(), json!(d.clearance));
        m.insert("preload".into(), json!(d.preload));
        m.insert("error_model".into(), json!(self.error_model));
        m.insert("branch".into(), json!(b.branch));
        m.insert("stiffness".into(), json!(b.claimed_quantile_stiffness));
        m.insert("active_constraints".into(), json!(b.active_constraints));
        m.insert("duals".into(), json!(b.duals));
        m.insert("verified_stiffness".into(), json!(v.quantile_stiffness));
        m.insert("quantile".into(), json!(o.settings.quantile));
        m.insert("samples".into(), json!(o.settings.samples));
        m.insert("quantile_stiffness".into(), json!(v.quantile_stiffness));
        m.insert(
            "claimed_quantile_stiffness".into(),
            json!(b.claimed_quantile_stiffness),
        );
        m.insert("confidence".into(), json!(v.confidence));
        m.insert("claim_met".into(), json!(v.claim_met));
        m.insert("limits_met".into(), json!(v.limits_met));
        m.insert("limits_hold".into(), json!(v.limits_hold));
        m.insert("cvar_compliance".into(), json!(b.cvar_compliance));
        m.insert(
            "nominal".into(),
            json!({
                "clearance": o.nominal.clearance,
                "preload": o.nominal.preload,
                "stiffness": o.nominal_stiffness,
                "quantile_stiffness": o.nominal_quantile_stiffness,
            }),
        );
        m.insert("other_branch".into(), json!(o.other));
        m.insert("robust_branch".into(), json!(b));
        m.insert(
            "verification".into(),
            json!({
                "seed": v.seed,
                "samples": v.samples,
                "quantile_stiffness": v.quantile_stiffness,
                "confidence": v.confidence,
                "claim_met": v.claim_met,
                "limits_met": v.limits_met,
                "limits_hold": v.limits_hold,
                "metrics": v.study.to_json(),
            }),
        );
        m.insert("preload_method".into(), json!(self.preload_method.name()));
        if !self.methods.is_empty() {
            m.insert("methods".into(), json!(self.methods));
        }
        if let Some(t) = &self.grades {
            m.insert("target_stiffness".into(), json!(t.target));
            m.insert("grade".into(), json!(t.grade));
            m.insert("grades".into(), json!(t.rows));
        }
        m.insert("failed_draws".into(), json!(self.failed_draws()));
        m.insert("seconds".into(), json!(o.seconds));
        m
    }

    /// A short human summary.
    pub fn summary(&self) -> String {
        let o = &self.optimum;
        let d = o.best.design.expect("a robust optimum has a design");
        let v = &o.verification;
        let mut s = format!(
            "robust optimum (q = {}, {} draws): {} branch, b = {:.3} um, P = {:.1} N\n  q-quantile band stiffness {:.2} N/um claimed, {:.2} N/um verified, 95 % interval [{:.2}, {:.2}] N/um\n  nominal optimum b = {:.3} um, P = {:.1} N: its q-quantile {:.2} N/um\n",
            o.settings.quantile,
            o.settings.samples,
            o.best.branch.name(),
            d.clearance * 1e6,
            d.preload,
            o.best.claimed_quantile_stiffness.unwrap_or(f64::NAN) * 1e-6,
            v.quantile_stiffness * 1e-6,
            v.confidence[0] * 1e-6,
            v.confidence[1] * 1e-6,
            o.nominal.clearance * 1e6,
            o.nominal.preload,
            o.nominal_quantile_stiffness.unwrap_or(f64::NAN) * 1e-6
        );
        for r in &self.methods {
            s += &format!(
                "  {}: {} branch, b = {:.3} um, P = {:.1} N, q-quantile {:.2} N/um\n",
                r.preload_method.name(),
                r.branch.name(),
                r.clearance * 1e6,
                r.preload,
                r.quantile_stiffness * 1e-6
            );
        }
        if let Some(t) = &self.grades {
            s += &format!("grades (target {:.2} N/um):\n", t.target * 1e-6);
            for r in &t.rows {
                s += &format!(
                    "  {}: b = {:.3} um, P = {:.1} N, q-quantile {:.2} N/um\n",
                    r.grade,
                    r.clearance.unwrap_or(f64::NAN) * 1e6,
                    r.preload.unwrap_or(f64::NAN),
                    r.quantile_stiffness.unwrap_or(f64::NAN) * 1e-6
                );
            }
            s += &format!(
                "coarsest grade meeting it: {}\n",
                t.grade.as_deref().unwrap_or("none")
            );
        }
        s += &format!("time {:.1} s", o.seconds);
        s
    }
}
