//! The preload methods side by side: the optimiser run once per method (interference and
//! double nut, each with its clearance branch, which no preload method changes). The optimum is
//! the configured method's, the same as the report's (issue 26: one optimum per config); the
//! other method's optimum is shown beside it as an alternative, never chosen in its place.

use super::{optimise, Optimisation};
use crate::error::Result;
use crate::params::{Params, PreloadMethod};
use serde_json::{json, Map, Value};

/// The optimum of each preload method and the configured one.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodChoice {
    /// The optimiser's result for each method, in the order interference, double nut.
    pub runs: Vec<(PreloadMethod, Optimisation)>,
    /// Index into `runs` of the configured method's optimum (the result).
    pub chosen: usize,
    /// Index into `runs` of the stiffest feasible optimum (the interference one on a tie), for
    /// the alternative's label; equal to `chosen` when the configured method is the stiffer.
    pub stiffest: usize,
}

/// The predicted stiffness of an optimisation's best branch (N/m).
fn stiffness(o: &Optimisation) -> f64 {
    o.best
        .solution
        .as_ref()
        .map_or(f64::NEG_INFINITY, |s| s.stiffness)
}

/// Runs the optimiser for both preload methods on `base`; the result is the configured method's
/// optimum (`base.inputs.preload_method`), the other method's beside it.
pub fn choose(base: &Params, verify: bool) -> Result<MethodChoice> {
    let mut runs = Vec::new();
    for m in [PreloadMethod::Interference, PreloadMethod::DoubleNut] {
        let mut inp = base.inputs.clone();
        inp.preload_method = m;
        let p = Params::resolve(inp)?;
        runs.push((m, optimise(&p, verify)?));
    }
    let stiffest = if stiffness(&runs[1].1) > stiffness(&runs[0].1) {
        1
    } else {
        0
    };
    let chosen = runs
        .iter()
        .position(|(m, _)| *m == base.inputs.preload_method)
        .unwrap_or(0);
    Ok(MethodChoice {
        runs,
        chosen,
        stiffest,
    })
}

impl MethodChoice {
    /// The chosen optimisation.
    pub fn best(&self) -> &Optimisation {
        &self.runs[self.chosen].1
    }

    /// The `optimise` JSON of the configured method's run, plus `preload_method` (that method)
    /// and `methods`: for each method its preloaded and clearance optima, `configured` true for
    /// the result's and `alternative` true for the other.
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
                    "configured": *method == self.runs[self.chosen].0,
                    "alternative": *method != self.runs[self.chosen].0,
                    "best": one(&o.best),
                    "other": one(&o.other),
                })
            })
            .collect();
        m.insert("methods".into(), json!(methods));
        m
    }

    /// One-line summary: the configured method's optimum, and the alternative method's
    /// stiffness when it is the stiffer.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{} (preload method {}, as configured)",
            self.best().summary(),
            self.runs[self.chosen].0.name()
        );
        if self.stiffest != self.chosen {
            let (m, o) = &self.runs[self.stiffest];
            s += &format!(
                "; alternative: preload method {} would reach {:.1} N/um",
                m.name(),
                stiffness(o) * 1e-6
            );
        }
        s
    }
}
