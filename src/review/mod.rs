//! The design-review campaign: the settings, the study of every analysis into plain result
//! structs ([`results`]), the parameter variations of the tornado chart ([`tornado`]) and the
//! comparison with the paper ([`paper`]). It runs the analyses of the library; nothing here draws,
//! formats or writes files ([`crate::report`] renders a finished [`Study`]).

pub mod paper;
pub mod results;
pub mod settings;
mod studies;
pub mod tornado;

pub use paper::*;
pub use results::*;
pub use settings::Settings;
pub use tornado::{parameter_value, vary, TORNADO_PARAMETERS};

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
    /// Bode of x / F_a.
    pub bode: BodeStudy,
    /// Modes.
    pub modal: ModalStudy,
    /// Experiment 5.
    pub errors: Vec<ErrorCell>,
    /// Load sharing.
    pub load_sharing: LoadSharing,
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
}

/// Runs every analysis of the report for `params`, ticking `pb` once per work unit.
pub fn run(params: &Params, settings: &Settings, pb: &ProgressBar) -> Result<Study> {
    let s = settings;
    let step = step_study(params, s, pb)?;
    let friction = friction_study(params, s, pb)?;
    let stiffness = stiffness_study(params, s, pb)?;
    let bode = bode_study(params, s)?;
    tick(pb, "Bode");
    let modal = modal_study(params, s.operating_load)?;
    tick(pb, "modes");
    let errors = error_study(params, s, pb)?;
    let load_sharing = load_sharing(params, s)?;
    tick(pb, "load sharing");
    let bond_graph = BondGraph::from_model(&Model::new(params, 0));
    tick(pb, "bond graph");
    let (tornado, optimum) = rayon::join(
        || tornado::tornado(params, s, pb),
        || {
            let r = crate::optimise::optimise(params, true).map_err(|e| e.to_string());
            tick(pb, "optimiser");
            r
        },
    );
    let tornado = tornado?;
    let mut study = Study {
        settings: s.clone(),
        params: params.clone(),
        step,
        friction,
        stiffness,
        bode,
        modal,
        errors,
        load_sharing,
        bond_graph,
        states: crate::model::state::dim(params.rollers()),
        tornado,
        comparisons: Vec::new(),
        design_space: optimum
            .as_ref()
            .ok()
            .map(|o| o.design_space(crate::optimise::space::CURVE_POINTS)),
        optimum,
    };
    study.comparisons = paper::comparisons(&study);
    Ok(study)
}
