//! The choice of the preload method: the optimiser run once per method (interference and
//! double nut, each with its clearance branch, which no preload method changes), the stiffest
//! feasible optimum chosen (issue 12).

use super::{optimise, Optimisation};
use crate::error::Result;
use crate::params::{Params, PreloadMethod};
use serde_json::{json, Map, Value};

/// The optimum of each preload method and the chosen one.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodChoice {
    /// The optimiser's result for each method, in the order interference, double nut.
    pub runs: Vec<(PreloadMethod, Optimisation)>,
    /// Index into `runs` of the chosen (stiffest) optimum.
    pub chosen: usize,
}

/// The predicted stiffness of an optimisation's best branch (N/m).
fn stiffness(o: &Optimisation) -> f64 {
    o.best
        .solution
        .as_ref()
        .map_or(f64::NEG_INFINITY, |s| s.stiffness)
}

/// Runs the optimiser for both preload methods on `base` and keeps the stiffer optimum (the
/// interference one on a tie: fewer parts).
pub fn choose(base: &Params, verify: bool) -> Result<MethodChoice> {
    let mut runs = Vec::new();
    for m in [PreloadMethod::Interference, PreloadMethod::DoubleNut] {
        let mut inp = base.inputs.clone();
        inp.preload_method = m;
        let p = Params::resolve(inp)?;
        runs.push((m, optimise(&p, verify)?));
    }
    let chosen = if stiffness(&runs[1].1) > stiffness(&runs[0].1) {
        1
    } else {
        0
    };
    Ok(MethodChoice { runs, chosen })
}

impl MethodChoice {
    /// The chosen optimisation.
    pub fn best(&self) -> &Optimisation {
        &self.runs[self.chosen].1
    }

    /// The `optimise` JSON of the chosen run, plus `preload_method` (the chosen method) and
    /// `methods`: for each method its preloaded and clearance optima.
    pub fn to_json(&self) -> Map<String, Value> {
        let mut m = self.best().to_json();
        m.insert(
            "preload_method".into(),
            json!(self.runs[self.chosen].0.name()),
        );
        let methods: Vec<Value> = self
            .runs
            .iter()
            .map(|(method, o)| {
                let one = |r: &super::BranchReport| {
                    json!({
                        "branch": r.branch,
                        "feasible": r.feasible,
                        "clearance": r.solution.as_ref().map(|s| s.design.clearance),
                        "preload": r.solution.as_ref().map(|s| s.design.preload),
                        "stiffness": r.solution.as_ref().map(|s| s.stiffness),
                        "system_life": r.figures.as_ref().map(|f| f.system_life),
                        "lift_off": r.figures.as_ref().and_then(|f| f.lift_off),
                    })
                };
                json!({
                    "preload_method": method.name(),
                    "best": one(&o.best),
                    "other": one(&o.other),
                })
            })
            .collect();
        m.insert("methods".into(), json!(methods));
        m
    }

    /// One-line summary of the choice.
    pub fn summary(&self) -> String {
        format!(
            "{} (preload method {})",
            self.best().summary(),
            self.runs[self.chosen].0.name()
        )
    }
}
