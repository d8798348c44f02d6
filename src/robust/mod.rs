//! Tolerance-robust design (docs/robust.md): Monte Carlo of the design metrics over machining-
//! error draws ([`study`]), the chance-constrained optimiser on Clarabel ([`cvar`]), the grade a
//! stiffness target needs ([`cvar::grades`]), and shardable runs ([`shard`]).
//!
//! Draw j of a run with seed s uses the machining errors of ChaCha8 seeded with s, stream j
//! (`contact::errors::MachiningErrors::draw`, MODEL.md section 4): a draw depends on (s, j) alone,
//! never on how the draws are split over shards or threads (docs/model.md A40).

pub mod cvar;
pub mod failed;
pub mod grades;
pub mod shard;
pub mod stats;

use crate::contact::errors::MachiningErrors;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::network::condense::LadderSolutions;
use crate::network::{self, Network};
use crate::optimise::limits::{self, DesignLimits};
use crate::optimise::surrogate::{self, BandMethod, BandStarts, DesignLoad};
use crate::optimise::{limits_of, Design};
use crate::params::Params;
pub use failed::{is_draw_failure, FailedDraw};
use serde::Serialize;
use serde_json::{json, Map, Value};
use stats::Summary;
use std::ops::Range;

/// The metrics of one draw, in the order of [`METRICS`].
pub const METRICS: [&str; 7] = [
    "static_stiffness",
    "band_stiffness",
    "max_thread_load",
    "life",
    "lift_off",
    "drag_torque",
    "load_sharing_coefficient",
];

/// The design metrics of one machining-error draw (docs/robust.md, section 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DrawMetrics {
    /// Static tangent stiffness dF/dx under the design mean load (N/m); 0 N/m when no thread
    /// touches there (a clearance design under a zero mean load).
    pub static_stiffness: f64,
    /// Band-mean dynamic stiffness of the nonlinear model over the design band (N/m), the
    /// optimiser's objective (`optimise::surrogate::band_stiffness_of`).
    pub band_stiffness: f64,
    /// Load of the most loaded thread contact (its more loaded flank) on the thread network
    /// under the design peak load |F_m| + F0 (N).
    pub max_thread_load: f64,
    /// Lundberg-Palmgren system life at the life-equivalent load (rev), `network::life`.
    pub life: f64,
    /// Lift-off load of the preload on the thread network (N); 0 N for a clearance design.
    pub lift_off: f64,
    /// Drag torque at no external load at the rated speed, full model (N m).
    pub drag_torque: f64,
    /// Load sharing among the rollers under the design peak load: the most loaded roller's
    /// total over the mean (`network::load_sharing_coefficient`, issue 29 item 2).
    pub load_sharing_coefficient: f64,
}

impl DrawMetrics {
    /// The metrics in the order of [`METRICS`].
    pub fn to_array(&self) -> [f64; 7] {
        [
            self.static_stiffness,
            self.band_stiffness,
            self.max_thread_load,
            self.life,
            self.lift_off,
            self.drag_torque,
            self.load_sharing_coefficient,
        ]
    }

    /// From the order of [`METRICS`].
    pub fn from_array(a: [f64; 7]) -> DrawMetrics {
        DrawMetrics {
            static_stiffness: a[0],
            band_stiffness: a[1],
            max_thread_load: a[2],
            life: a[3],
            lift_off: a[4],
            drag_torque: a[5],
            load_sharing_coefficient: a[6],
        }
    }
}

/// Everything a draw of one design needs: the design's parameters, the limits and the load.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The design's resolved parameters (its clearance or preload, sd and seed).
    pub params: Params,
    /// The `[design_limits]` table.
    pub limits: DesignLimits,
    /// The design load and band.
    pub load: DesignLoad,
    /// How the band points are solved ([`nominal_start`]).
    pub band_method: BandMethod,
}

impl Setup {
    /// The setup of the design that `p` describes.
    pub fn new(p: &Params) -> Result<Setup> {
        let lim = limits_of(p);
        limits::validate(&lim)?;
        Ok(Setup {
            load: DesignLoad::new(p, &lim),
            params: p.clone(),
            limits: lim,
            band_method: BandMethod::Balance,
        })
    }

    /// The same limits and load for another design (clearance or preload) of the same assembly.
    pub fn with_design(&self, design: Design) -> Result<Setup> {
        Ok(Setup {
            params: surrogate::design_params(&self.params, design)?,
            limits: self.limits.clone(),
            load: self.load.clone(),
            band_method: self.band_method,
        })
    }

    /// The design of the setup.
    pub fn design(&self) -> Design {
        Design {
            clearance: self.params.inputs.clearance,
            preload: self.params.inputs.preload,
        }
    }
}

/// The metrics of draw `j` (generator stream j) of `setup`, on errors of seed `seed`.
pub fn draw(setup: &Setup, seed: u64, j: u64) -> Result<DrawMetrics> {
    draw_from(setup, seed, j, nominal_start(setup)?.as_ref())
}

/// [`draw`] with the band's harmonic-balance start given ([`nominal_start`] of `setup`).
fn draw_from(setup: &Setup, seed: u64, j: u64, start: Option<&BandStarts>) -> Result<DrawMetrics> {
    let (errors, model) = model_of(setup, seed, j);
    Ok(DrawMetrics {
        band_stiffness: band_on(setup, &model, start)?,
        ..limits_on(setup, &errors, &model)?
    })
}

/// Draw `j`'s machining errors (stream `j` of seed `seed`) and the model of `setup`'s
/// parameters with them.
fn model_of(setup: &Setup, seed: u64, j: u64) -> (MachiningErrors, Model) {
    let (errors, model, _) = model_from(setup, seed, j, None);
    (errors, model)
}

/// [`model_of`] with its thread network's table nodes started from `warm`, the same draw's
/// nodes at another design of the same assembly (`Model::with_errors_from`), and its own nodes.
fn model_from(
    setup: &Setup,
    seed: u64,
    j: u64,
    warm: Option<&[LadderSolutions]>,
) -> (MachiningErrors, Model, Option<Vec<LadderSolutions>>) {
    let p = &setup.params;
    let errors = MachiningErrors::of(p, seed, j);
    let (model, nodes) = Model::with_errors_from(p, &errors, warm);
    (errors, model, nodes)
}

/// The band stiffness of a draw's model (N/m), `optimise::surrogate::band_stiffness_from` at the
/// design of `setup`: the draw's nonlinear periodic responses, nearly all of its cost. The
/// harmonic-balance points start from `start`, the design's error-free solution
/// ([`nominal_start`]); without one, every point runs in time.
fn band_on(setup: &Setup, model: &Model, start: Option<&BandStarts>) -> Result<f64> {
    Ok(surrogate::band_stiffness_from(model, &setup.load, setup.design(), start)?.k_mean)
}

/// The band starts of `setup`'s design on its error-free assembly ([`BandStarts`]): the
/// harmonic-balance start (`hb::band::BandStart`, docs/model.md A59), from which every draw of
/// the design starts its chord Newton; where the load cycle changes its loaded flanks, the
/// error-free assembly's own time runs' final states where they needed more than their minimum
/// cycles (A68), from which every draw's time run starts. `None` with [`BandMethod::Time`]
/// (every draw in time from its static equilibrium, the reference method). Where the error-free
/// assembly has no static equilibrium under the mean load the starts are empty: the draws run
/// in time from their own equilibria, and their own runs say where and why they fail.
pub fn nominal_start(setup: &Setup) -> Result<Option<BandStarts>> {
    if setup.band_method == BandMethod::Time {
        return Ok(None);
    }
    let p = &setup.params;
    let errors = MachiningErrors::none(p.rollers(), p.threads());
    let model = Model::with_errors(p, &errors);
    Ok(Some(BandStarts::new(&model, &setup.load)))
}

/// The metrics of a draw (its errors and model, [`model_of`]) that the limits need, the band
/// stiffness left `NaN`: a few static solves and algebraic evaluations. The chance constraints
/// depend on these alone, so they decide feasibility before any band run (`cvar`).
fn limits_on(setup: &Setup, errors: &MachiningErrors, model: &Model) -> Result<DrawMetrics> {
    let p = &setup.params;
    let (lim, load) = (&setup.limits, &setup.load);
    let static_stiffness = match crate::statics::solve(model, load.mean, 0.0)
        .and_then(|eq| crate::statics::static_stiffness(model, &eq))
    {
        Ok(k) => k,
        Err(Error::NoStiffness(_)) => 0.0,
        Err(e) => return Err(e),
    };
    let net = Network::from_params(p, errors, None)?;
    let peak = network::solve::solve(&net, load.peak, None)?;
    let max_thread_load = network::life::contact_loads(&peak)
        .into_iter()
        .fold(0.0, f64::max);
    let ratings = network::life::ContactRatings::of(p)?;
    let life = network::life::life_on(&net, &ratings, load.equivalent, lim.dynamic_load_rating)?;
    let lift_off = if p.inputs.preload > 0.0 {
        network::life::lift_off_on(&net, p.inputs.preload)?
    } else {
        0.0
    };
    let drag_torque = surrogate::running_friction_torque(model, 0.0, lim.speed)?;
    let load_sharing_coefficient =
        network::load_sharing_coefficient(&network::roller_loads(&peak, p.threads()));
    Ok(DrawMetrics {
        static_stiffness,
        band_stiffness: f64::NAN,
        max_thread_load,
        life,
        lift_off,
        drag_torque,
        load_sharing_coefficient,
    })
}

/// The metrics of the draws `draws` of `setup` with seed `seed`, in order (in parallel; the
/// result does not depend on the thread count).
pub fn draws(setup: &Setup, seed: u64, draws: Range<usize>) -> Result<Vec<DrawMetrics>> {
    let start = nominal_start(setup)?;
    par_draws(draws, |j| draw_from(setup, seed, j, start.as_ref()))
}

/// Draws `js` of `setup` by `f` in parallel, in order: each its value or, when its own solve
/// failed ([`is_draw_failure`]), the [`FailedDraw`]; any other error stops the run.
fn par_try<T: Send>(
    setup: &Setup,
    seed: u64,
    js: &[u64],
    f: impl Fn(u64) -> Result<T> + Sync + Send,
) -> Result<Vec<std::result::Result<T, FailedDraw>>> {
    use rayon::prelude::*;
    js.par_iter()
        .map(|&j| failed_or(setup, seed, j, f(j)))
        .collect()
}

/// Draw `j`'s result `r` at `setup`'s design, its own solve's failure ([`is_draw_failure`]) as
/// its [`FailedDraw`]; any other error stops the run.
fn failed_or<T>(
    setup: &Setup,
    seed: u64,
    j: u64,
    r: Result<T>,
) -> Result<std::result::Result<T, FailedDraw>> {
    match r {
        Ok(v) => Ok(Ok(v)),
        Err(e) if is_draw_failure(&e) => Ok(Err(FailedDraw {
            draw: j,
            seed,
            design: setup.design(),
            reason: e.to_string(),
        })),
        Err(e) => Err(e),
    }
}

/// The metrics of the draws `js` that the limits need (a few static solves each), the band
/// stiffness left `NaN`, in order and in parallel; a draw whose solve fails is returned as its
/// [`FailedDraw`].
pub fn try_limit_draws(
    setup: &Setup,
    seed: u64,
    js: &[u64],
) -> Result<Vec<std::result::Result<DrawMetrics, FailedDraw>>> {
    par_try(setup, seed, js, |j| {
        let (errors, model) = model_of(setup, seed, j);
        limits_on(setup, &errors, &model)
    })
}

/// A draw's limits' metrics with its model, or its failure.
pub type KeptDraw = std::result::Result<(DrawMetrics, Model), FailedDraw>;

/// [`try_limit_draws`] at each of `designs` (of one assembly: a branch's grid), with each draw's
/// model kept beside its metrics, indexed `[design][draw]`, so that the band runs of the same
/// draws build none again ([`try_band_on`]; issue 27 item 3: a third of the robust section's
/// model builds were repeats). Each draw's models are built one after the other, in the order
/// of `designs`, the thread network's table nodes of each started from those of the design
/// before (`network::condense::roller_laws_from`). Between two clearances that start is the
/// solution moved by the gaps' growth, so the ascending clearance grid's nodes mostly need no
/// Newton step; every node is still solved to the network's residual, so the models are those
/// built one by one up to that residual (a preloaded design's nodes take no such start, and
/// its models are those built one by one exactly). A draw is one task, so the result does not
/// depend on the thread count.
pub fn try_limit_draws_keeping_models(
    designs: &[Setup],
    seed: u64,
    js: &[u64],
) -> Result<Vec<Vec<KeptDraw>>> {
    use rayon::prelude::*;
    let per_draw: Vec<Vec<KeptDraw>> = js
        .par_iter()
        .map(|&j| -> Result<Vec<KeptDraw>> {
            let mut warm: Option<Vec<LadderSolutions>> = None;
            let mut out = Vec::with_capacity(designs.len());
            for sk in designs {
                let (errors, model, nodes) = model_from(sk, seed, j, warm.as_deref());
                if nodes.is_some() {
                    warm = nodes;
                }
                let limits = limits_on(sk, &errors, &model).map(|m| (m, model));
                out.push(failed_or(sk, seed, j, limits)?);
            }
            Ok(out)
        })
        .collect::<Result<Vec<_>>>()?;
    let mut by_design: Vec<Vec<KeptDraw>> = (0..designs.len())
        .map(|_| Vec::with_capacity(js.len()))
        .collect();
    for draw in per_draw {
        for (d, r) in draw.into_iter().enumerate() {
            by_design[d].push(r);
        }
    }
    Ok(by_design)
}

/// [`try_band_draws`] on the draws' models where `model_of_draw` has them (built by
/// [`try_limit_draws_keeping_models`] for the same setup and seed), built anew where not: the
/// same models (up to the network solver's residual where they were built in a clearance
/// chain).
pub fn try_band_on<'m>(
    setup: &Setup,
    seed: u64,
    js: &[u64],
    model_of_draw: impl Fn(u64) -> Option<&'m Model> + Sync + Send,
) -> Result<Vec<std::result::Result<f64, FailedDraw>>> {
    let start = nominal_start(setup)?;
    let start = start.as_ref();
    par_try(setup, seed, js, |j| match model_of_draw(j) {
        Some(m) => band_on(setup, m, start),
        None => band_on(setup, &model_of(setup, seed, j).1, start),
    })
}

/// [`draws`] of the draws `js` (any order of streams), a draw whose solve fails returned as its
/// [`FailedDraw`].
pub fn try_draws(
    setup: &Setup,
    seed: u64,
    js: &[u64],
) -> Result<Vec<std::result::Result<DrawMetrics, FailedDraw>>> {
    let start = nominal_start(setup)?;
    par_try(setup, seed, js, |j| {
        draw_from(setup, seed, j, start.as_ref())
    })
}

/// The band stiffness (N/m) of the draws `js` alone, in order and in parallel; a draw whose
/// solve fails is returned as its [`FailedDraw`]. The band's harmonic-balance points start from
/// `start`, the design's [`nominal_start`]
/// (solved once by the caller for every batch of the same design).
pub fn try_band_draws(
    setup: &Setup,
    seed: u64,
    js: &[u64],
    start: Option<&BandStarts>,
) -> Result<Vec<std::result::Result<f64, FailedDraw>>> {
    par_try(setup, seed, js, |j| {
        band_on(setup, &model_of(setup, seed, j).1, start)
    })
}

fn par_draws<T: Send>(
    draws: Range<usize>,
    f: impl Fn(u64) -> Result<T> + Sync + Send,
) -> Result<Vec<T>> {
    use rayon::prelude::*;
    (draws.start as u64..draws.end as u64)
        .into_par_iter()
        .map(f)
        .collect()
}

/// The Monte Carlo of one design over `samples` draws.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustStudy {
    /// The design.
    pub design: Design,
    /// Machining-error standard deviation S_d (m).
    pub sd: f64,
    /// The error model of the draws.
    pub error_model: crate::params::ErrorModel,
    /// Seed of the draws.
    pub seed: u64,
    /// Number of draws M.
    pub samples: usize,
    /// Summary per metric, in the order of [`METRICS`].
    pub summaries: Vec<Summary>,
    /// Every draw, in stream order.
    pub draws: Vec<DrawMetrics>,
}

/// Summarises `draws` (draw j at index j) of the design of `setup`.
pub fn summarise(setup: &Setup, seed: u64, draws: Vec<DrawMetrics>) -> Result<RobustStudy> {
    if draws.is_empty() {
        return Err(Error::bad("--samples", "no draws"));
    }
    let summaries = (0..METRICS.len())
        .map(|i| {
            let v: Vec<f64> = draws.iter().map(|d| d.to_array()[i]).collect();
            Summary::of(&v)
        })
        .collect();
    Ok(RobustStudy {
        design: setup.design(),
        sd: setup.params.inputs.sd,
        error_model: setup.params.inputs.error_model,
        seed,
        samples: draws.len(),
        summaries,
        draws,
    })
}

/// Checks a Monte Carlo size for the `robust` command: at least [`stats::MIN_CLAIM_SAMPLES`],
/// since its p05 and p95 are quantile claims.
pub fn check_samples(samples: usize) -> Result<()> {
    stats::check_claim(0.05, samples)
}

/// The Monte Carlo of the design of `p` over `samples` draws (the `robust` command).
pub fn study(p: &Params, samples: usize) -> Result<RobustStudy> {
    check_samples(samples)?;
    let setup = Setup::new(p)?;
    let d = draws(&setup, p.inputs.seed, 0..samples)?;
    summarise(&setup, p.inputs.seed, d)
}

/// The draws of one shard of the `robust` command, as a part.
pub fn study_part(p: &Params, samples: usize, shard: shard::Shard) -> Result<shard::Part> {
    check_samples(samples)?;
    shard.check_total(samples)?;
    let setup = Setup::new(p)?;
    let d = draws(&setup, p.inputs.seed, shard.range(samples))?;
    let items = d
        .iter()
        .map(|m| Value::Array(m.to_array().iter().map(|&x| shard::bits(x)).collect()))
        .collect();
    Ok(shard::Part::new(
        "robust",
        run_key(p, json!({ "samples": samples })),
        Value::Null,
        shard,
        samples,
        items,
    ))
}

/// The `run` key of a part: the resolved parameters and the command's arguments.
pub fn run_key(p: &Params, args: Value) -> Value {
    json!({
        "inputs": serde_json::to_value(p.to_inputs()).unwrap_or(Value::Null),
        "args": args,
    })
}

/// The parameter set a part's `run` key was made from.
pub fn params_of_run(run: &Value) -> Result<Params> {
    let inputs: crate::params::Inputs =
        serde_json::from_value(run["inputs"].clone()).map_err(|e| {
            Error::bad(
                "merge",
                format!("the parts' parameter set is unreadable: {e}"),
            )
        })?;
    Params::resolve(inputs)
}

/// The study recombined from the items of a merged `robust` run.
pub fn study_of_items(p: &Params, items: &[Value]) -> Result<RobustStudy> {
    let setup = Setup::new(p)?;
    let d = items
        .iter()
        .map(|v| {
            let a = v
                .as_array()
                .filter(|a| a.len() == METRICS.len())
                .ok_or_else(|| {
                    Error::bad(
                        "merge",
                        format!("a robust item is not {} metrics", METRICS.len()),
                    )
                })?;
            let mut m = [0.0; METRICS.len()];
            for (i, x) in a.iter().enumerate() {
                m[i] = shard::from_bits("merge", x)?;
            }
            Ok(DrawMetrics::from_array(m))
        })
        .collect::<Result<Vec<_>>>()?;
    summarise(&setup, p.inputs.seed, d)
}

impl RobustStudy {
    /// The `robust --json` object (CONTRACT.md keys first).
    pub fn to_json(&self) -> Map<String, Value> {
        let mut m = Map::new();
        for (name, s) in METRICS.iter().zip(&self.summaries) {
            m.insert((*name).into(), json!(s));
        }
        m.insert("samples".into(), json!(self.samples));
        m.insert("error_model".into(), json!(self.error_model));
        m.insert("design".into(), json!(self.design));
        m.insert("confidence_level".into(), json!(stats::CONFIDENCE));
        m
    }

    /// One CSV row per draw (draw index, then the metrics in SI units).
    pub fn csv(&self) -> String {
        let mut out = String::from("draw,");
        out += &METRICS.join(",");
        out.push('\n');
        for (j, d) in self.draws.iter().enumerate() {
            out += &j.to_string();
            for x in d.to_array() {
                out += &format!(",{x:e}");
            }
            out.push('\n');
        }
        out
    }

    /// The summary of metric `name` (one of [`METRICS`]).
    pub fn summary(&self, name: &str) -> Option<&Summary> {
        METRICS
            .iter()
            .position(|m| *m == name)
            .map(|i| &self.summaries[i])
    }

    /// A short human summary.
    pub fn text(&self) -> String {
        let mut s = format!(
            "{} draws, S_d {:.3} um, b {:.3} um, P {:.1} N\n",
            self.samples,
            self.sd * 1e6,
            self.design.clearance * 1e6,
            self.design.preload
        );
        for (name, m) in METRICS.iter().zip(&self.summaries) {
            s += &format!(
                "  {name:17} mean {:.4e}  p05 {:.4e}  p50 {:.4e}  p95 {:.4e}\n",
                m.mean, m.p05, m.p50, m.p95
            );
        }
        s.trim_end().to_string()
    }
}
