//! The design-review campaign: the settings, the study of every analysis into plain result
//! structs ([`results`]), the parameter variations of the tornado chart ([`tornado`]) and the
//! comparison with the paper ([`paper`]). It runs the analyses of the library; nothing here draws,
//! formats or writes files ([`crate::report`] renders a finished [`Study`]).

pub mod compare;
pub mod frf;
pub mod network;
pub mod paper;
pub mod results;
pub mod settings;
mod studies;
pub mod tornado;

pub use paper::*;
pub use results::*;
pub use settings::Settings;
pub use tornado::{metrics as tornado_metrics, parameter_value, vary, TORNADO_PARAMETERS};

use crate::error::Result;
use crate::model::bond_graph::BondGraph;
use crate::model::Model;
use crate::params::Params;
use indicatif::ProgressBar;
use studies::*;

/// Everything the report shows.
#[derive(Debug, Clone)]
pub struct Study {
    /// Settings used.
    pub settings: Settings,
    /// The base parameter set.
    pub params: Params,
    /// Experiment 1.
    pub step: StepStudy,
    /// Experiments 2 and 3.
    pub friction: FrictionStudy,
    /// Experiment 4.
    pub stiffness: StiffnessStudy,
    /// The harmonic-balance branches and the hysteresis sweeps of experiment 4's clearances.
    pub frf: FrfStudy,
    /// Bode of x / F_a.
    pub bode: BodeStudy,
    /// Modes.
    pub modal: ModalStudy,
    /// Experiment 5.
    pub errors: Vec<ErrorCell>,
    /// The same ratio over the accuracy classes on the component model (empty on the paper's
    /// model).
    pub errors_classes: Vec<ErrorCell>,
    /// Load sharing.
    pub load_sharing: LoadSharing,
    /// The thread network: distributions, uniform against elastic stiffness, preload methods
    /// (its error message when it failed).
    pub network: std::result::Result<network::NetworkStudy, String>,
    /// Ratings and checks under the design load cycle (`ratings`; its error message when it
    /// failed).
    pub ratings: std::result::Result<crate::ratings::Ratings, String>,
    /// The model's bond graph.
    pub bond_graph: BondGraph,
    /// Length of the model's state vector (6 + 3N).
    pub states: usize,
    /// Sensitivity study.
    pub tornado: Tornado,
    /// The paper side by side.
    pub comparisons: Vec<Comparison>,
    /// The clearance / preload optimiser under the config's `[design_limits]` (its error
    /// message when it finds no design).
    pub optimum: std::result::Result<crate::optimise::Optimisation, String>,
    /// The optimiser's design space of both branches (surrogate, limits, nonlinear points),
    /// `None` when the optimiser found no design.
    pub design_space: Option<crate::optimise::space::DesignSpace>,
    /// The tolerance-robust grade table at the `[design_limits]` target (docs/robust.md); the
    /// reason when it is not available (or not run: `robust_draws` = 0).
    pub robust: std::result::Result<crate::robust::cvar::GradeTable, String>,
    /// The analyses that did not settle or converge within their bounds, with the reason; the
    /// report is written all the same.
    pub warnings: Vec<Warning>,
    /// Wall time of each study (s), for performance work; not part of the report's bytes.
    pub timings_s: Vec<(String, f64)>,
    /// The operating point of the design studies (A56); `None` when it could not be resolved
    /// (then a warning says why).
    pub operating: Option<crate::optimise::operating::OperatingPoint>,
}

/// One analysis of the campaign that did not settle or converge within its bound.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Warning {
    /// The analysis (step, friction, stiffness, tornado, optimiser).
    pub analysis: String,
    /// Why, in one line.
    pub reason: String,
}

/// The study of `r`, or (when it failed) the study `empty` makes from the reason, which is
/// also added to `warnings` under `analysis`.
fn or_empty<T>(
    r: Result<T>,
    analysis: &str,
    warnings: &mut Vec<Warning>,
    empty: impl FnOnce(String) -> T,
) -> T {
    r.unwrap_or_else(|e| {
        let reason = e.to_string().replace('\n', " ");
        warnings.push(Warning {
            analysis: analysis.into(),
            reason: reason.clone(),
        });
        empty(reason)
    })
}

/// A warning naming `analysis` where `r` is its error message.
fn warn_on_err<T>(warnings: &mut Vec<Warning>, analysis: &str, r: &std::result::Result<T, String>) {
    if let Err(reason) = r {
        warnings.push(Warning {
            analysis: analysis.into(),
            reason: reason.clone(),
        });
    }
}

/// Runs every analysis of the report for `params`, ticking `pb` once per work unit.
pub fn run(params: &Params, settings: &Settings, pb: &ProgressBar) -> Result<Study> {
    let s = settings;
    let mut warnings = Vec::new();
    let mut timings_s = Vec::new();
    let mut clock = std::time::Instant::now();
    let mut lap = |name: &str| {
        timings_s.push((name.to_string(), clock.elapsed().as_secs_f64()));
        clock = std::time::Instant::now();
    };
    // The operating point (A56): the settings' own, else resolved here. Its load, speed and
    // band replace those of [design_limits] for the optimiser and the robust design.
    let operating = match &s.operating {
        Some(o) => Ok(o.clone()),
        None => crate::optimise::operating::resolve(params),
    };
    let applied;
    let params = match &operating {
        Ok(o) => {
            warnings.extend(o.warnings.iter().map(|r| Warning {
                analysis: "operating point".into(),
                reason: r.clone(),
            }));
            applied = o.apply(params)?;
            &applied
        }
        Err(e) => {
            warnings.push(Warning {
                analysis: "operating point".into(),
                reason: format!("not resolved ({e}); the [design_limits] values are used"),
            });
            params
        }
    };
    let operating = operating.ok();
    let w = &mut warnings;
    // The paper's experiments (step, friction, dynamic stiffness against clearance, machining
    // errors, rigid-body load sharing) run the paper's model, uniform load sharing, so that the
    // side-by-side tables compare like with like; the rest runs the configured load sharing.
    let paper_params = {
        let mut i = params.inputs.clone();
        i.load_sharing = crate::params::LoadSharing::Uniform;
        // ... and the paper's error model (its per-thread draw, A67).
        i.error_model = crate::params::ErrorModel::Paper;
        i.error_components = None;
        Params::resolve(i)?
    };
    let configured = params;
    let params = &paper_params;
    let step = or_empty(step_study(params, s, pb), "step", w, |r| {
        StepStudy::not_available(s, r)
    });
    lap("step");
    let friction = or_empty(friction_study(params, s, pb), "friction", w, |r| {
        FrictionStudy::not_available(s, params, r)
    });
    lap("friction");
    let stiffness = or_empty(stiffness_study(params, s, pb), "stiffness", w, |r| {
        StiffnessStudy::not_available(s, params, r)
    });
    lap("stiffness");
    let frf = frf::study(params, s, &stiffness_frequencies(s), &stiffness, pb);
    lap("harmonic balance and sweeps");
    let bode = bode_study(configured, s)?;
    tick(pb, "Bode");
    let modal = modal_study(configured, s.operating_load)?;
    tick(pb, "modes");
    let errors = error_study(params, s, pb)?;
    let params = configured;
    let errors_classes = error_study_classes(params, s, pb)?;
    let load_sharing = load_sharing(params, s)?;
    tick(pb, "load sharing");
    let net = network::study(
        params,
        s.operating_load,
        crate::optimise::limits_of(params).dynamic_load_rating,
    )
    .map_err(|e| e.to_string());
    warn_on_err(&mut warnings, "thread network", &net);
    lap("thread network");
    // Ratings and checks (issue 28) under the design load cycle at the design speed.
    let ratings = crate::ratings::duty::Duty::design_cycle(&crate::optimise::limits_of(params))
        .and_then(|d| crate::ratings::ratings(params, &d))
        .map_err(|e| e.to_string());
    warn_on_err(&mut warnings, "ratings", &ratings);
    lap("ratings");
    let bond_graph = BondGraph::from_model(&Model::new(params, 0));
    tick(pb, "bond graph");
    lap("statics, linear and errors");
    let ((tornado, t_tornado), (optimum, t_optimum)) = rayon::join(
        || {
            let t = std::time::Instant::now();
            (tornado::tornado(params, s, pb), t.elapsed().as_secs_f64())
        },
        || {
            let t = std::time::Instant::now();
            let r =
                crate::optimise::optimise(params, s.optimiser_verify).map_err(|e| e.to_string());
            tick(pb, "optimiser");
            (r, t.elapsed().as_secs_f64())
        },
    );
    lap("tornado and optimiser (in parallel)");
    timings_s.push(("tornado".into(), t_tornado));
    timings_s.push(("optimiser".into(), t_optimum));
    let tornado = or_empty(tornado, "tornado", &mut warnings, |r| {
        Tornado::not_available(s, r)
    });
    warn_on_err(&mut warnings, "optimiser", &optimum);
    let t = std::time::Instant::now();
    let robust = robust_study(params, s);
    if let Err(reason) = &robust {
        if s.robust_draws > 0 {
            warnings.push(Warning {
                analysis: "robust design".into(),
                reason: reason.clone(),
            });
        }
    }
    timings_s.push(("robust design".into(), t.elapsed().as_secs_f64()));
    let mut study = Study {
        settings: s.clone(),
        params: params.clone(),
        step,
        friction,
        stiffness,
        frf,
        bode,
        modal,
        errors,
        errors_classes,
        load_sharing,
        network: net,
        ratings,
        bond_graph,
        states: crate::model::state::dim(params.rollers()),
        tornado,
        comparisons: Vec::new(),
        design_space: optimum
            .as_ref()
            .ok()
            .map(|o| o.design_space(crate::optimise::space::CURVE_POINTS)),
        optimum,
        robust,
        warnings,
        timings_s,
        operating,
    };
    // The paper side by side only on the paper's assembly (its loads and clearances).
    if s.paper_comparison {
        study.comparisons = paper::comparisons(&study);
    }
    Ok(study)
}

/// The grade table of the robust design at the `[design_limits]` target, with
/// `settings.robust_draws` draws at the 5 % quantile (not run when that is 0).
fn robust_study(
    params: &Params,
    s: &Settings,
) -> std::result::Result<crate::robust::cvar::GradeTable, String> {
    if s.robust_draws == 0 {
        return Err("not run in these settings (robust_draws = 0)".into());
    }
    let st = crate::robust::cvar::RobustSettings {
        quantile: 0.05,
        samples: s.robust_draws,
        ..Default::default()
    };
    let full = crate::optimise::limits_of(params);
    let run = |band_points: u32| {
        let mut lim = full.clone();
        lim.band_points = band_points;
        let mut inp = params.inputs.clone();
        inp.design_limits = Some(lim);
        let p = Params::resolve(inp)?;
        crate::robust::cvar::grades(&p, &st, full.target_stiffness)
    };
    let reduced = full.band_points.min(s.robust_band_points.max(1));
    match run(reduced) {
        Ok(t) => Ok(t),
        // A mode inside the band can make its ends alone a poor sample of the band (the band
        // compliance at the upper end then need not fall with preload, and the surrogate fit
        // fails): the configured band.
        Err(crate::error::Error::BadInput { field, reason })
            if field == "optimise"
                && reason == crate::optimise::surrogate::NO_PRELOAD_SURROGATE
                && reduced < full.band_points =>
        {
            run(full.band_points).map_err(|e| e.to_string())
        }
        Err(e) => Err(e.to_string()),
    }
}
