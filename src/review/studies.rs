//! The studies of each analysis, run on the library into the result structs of
//! [`super::results`].

use super::results::*;
use super::settings::Settings;
use crate::error::{Error, Result};
use crate::experiments::errors as err_study;
use crate::experiments::friction;
use crate::experiments::step::{self, StepResult, StepSetup};
use crate::experiments::stiffness::{self as st, StiffnessPoint, StiffnessSetup};
use crate::experiments::{default_options, duration};
use crate::linear::modes::rotational_shares;
use crate::linear::{operating, transfer, IN_FORCE, OUT_DEFORMATION};
use crate::model::Model;
use crate::params::{Inputs, Params, GRADES};
use indicatif::ProgressBar;
use rayon::prelude::*;

pub(super) fn resolve(inp: Inputs) -> Result<Params> {
    Params::resolve(inp)
}

/// The inputs of `p` with clearance `b` (m) and internal preload `preload` (N; a preload
/// replaces the clearance), the configured preload method kept.
pub(super) fn with_design(p: &Params, b: f64, preload: f64) -> Result<Params> {
    let mut i = p.inputs.clone();
    i.preload = preload;
    i.clearance = if preload > 0.0 { 0.0 } else { b };
    resolve(i)
}

pub(super) fn modal_study(p: &Params, load: f64) -> Result<ModalStudy> {
    let model = Model::new(p, 0);
    let a = operating::analyse_model(&model, load, 0.0)?;
    let shares = rotational_shares(&model, &a.point.lin, &a.modal)?;
    let first_axial = shares.iter().position(|&s| s < 0.5);
    Ok(ModalStudy {
        mean_load: load,
        static_stiffness: a.static_stiffness(),
        static_stiffness_equilibrium: a.point.static_stiffness,
        kinks: a.point.lin.kinks,
        modal: a.modal,
        rotational_share: shares,
        first_axial,
    })
}

pub(super) fn tick(pb: &ProgressBar, msg: &'static str) {
    pb.set_message(msg);
    pb.inc(1);
}

pub(super) fn step_study(p: &Params, s: &Settings, pb: &ProgressBar) -> Result<StepStudy> {
    let mut i = p.inputs.clone();
    i.clearance = 0.0;
    i.sd = 0.0;
    i.error_model = crate::params::ErrorModel::Paper;
    let q = resolve(i)?;
    let model = Model::new(&q, 0);
    let opts = default_options(&model);
    let ts = crate::linear::timescales::sliding(&model, s.step_load, s.step_omega)?;
    let t_end = duration::step_t_end(&ts, 0.0);
    let setup = StepSetup {
        omega: s.step_omega,
        load_n: s.step_load,
        t_end,
        ramp_s: 0.0,
        samples: 2001,
    };
    let runs: Vec<Result<StepResult>> = [
        setup,
        StepSetup {
            t_end: duration::step_zoom(&ts, t_end),
            samples: 1001,
            ..setup
        },
        StepSetup {
            ramp_s: s.step_ramp,
            t_end: duration::step_t_end(&ts, s.step_ramp),
            ..setup
        },
    ]
    .par_iter()
    .map(|su| {
        let r = step::run(&model, su, &opts);
        tick(pb, "step response");
        r
    })
    .collect();
    let mut it = runs.into_iter();
    let (full, zoom, ramp) = (
        it.next().unwrap()?,
        it.next().unwrap()?,
        it.next().unwrap()?,
    );
    Ok(StepStudy {
        omega: s.step_omega,
        load: s.step_load,
        ramp_s: s.step_ramp,
        full,
        zoom,
        ramp,
        clearance: 0.0,
        sd: 0.0,
        not_available: None,
    })
}

pub(super) fn friction_study(p: &Params, s: &Settings, pb: &ProgressBar) -> Result<FrictionStudy> {
    if !p.inputs.friction {
        for _ in 0..2 * (s.friction_speeds.len() + s.slide_rolls.len()) {
            tick(pb, "friction");
        }
        return Ok(FrictionStudy {
            load: s.friction_load,
            clearance: p.inputs.clearance,
            speeds: Vec::new(),
            slide_rolls: Vec::new(),
            zoom_s: 0.0,
            not_applicable: Some(
                "friction is switched off in the config (friction = false)".into(),
            ),
        });
    }
    let mut jobs: Vec<(f64, f64)> = s
        .friction_speeds
        .iter()
        .map(|&w| (w, p.inputs.slide_roll))
        .collect();
    jobs.extend(s.slide_rolls.iter().map(|&sr| (s.friction_slide_omega, sr)));
    // A run that both studies ask for (the slide-roll study at the configured ratio is a speed
    // run when its speed is one of them) is integrated once.
    let mut unique: Vec<(f64, f64)> = Vec::with_capacity(jobs.len());
    for &j in &jobs {
        if !unique.contains(&j) {
            unique.push(j);
        } else {
            tick(pb, "friction");
            tick(pb, "friction");
        }
    }
    let done: Vec<FrictionRun> = unique
        .par_iter()
        .map(|&(omega, sr)| {
            let mut i = p.inputs.clone();
            i.slide_roll = sr;
            let q = resolve(i)?;
            let model = Model::new(&q, 0);
            let opts = default_options(&model);
            let (run, zoom) =
                friction::run_with_zoom(&model, omega, s.friction_load, s.friction_horizon, &opts)?;
            tick(pb, "friction");
            tick(pb, "friction");
            Ok(FrictionRun {
                omega,
                slide_roll: sr,
                run,
                zoom,
            })
        })
        .collect::<Result<_>>()?;
    let runs: Vec<FrictionRun> = jobs
        .iter()
        .map(|j| {
            done[unique
                .iter()
                .position(|u| u == j)
                .expect("every job solved")]
            .clone()
        })
        .collect();
    let (speeds, slides) = runs.split_at(s.friction_speeds.len());
    Ok(FrictionStudy {
        load: s.friction_load,
        clearance: p.inputs.clearance,
        speeds: speeds.to_vec(),
        slide_rolls: slides.to_vec(),
        zoom_s: runs.iter().map(|r| r.zoom.t_end).fold(0.0, f64::max),
        not_applicable: None,
    })
}

/// The frequencies (Hz) of the dynamic-stiffness study: the log-spaced range with the paper's
/// third column added, ascending.
pub(super) fn stiffness_frequencies(s: &Settings) -> Vec<f64> {
    let (lo, hi, n) = s.stiffness_freqs;
    let mut freqs = st::log_range(lo, hi, n);
    if !freqs.iter().any(|f| (f - s.k_at_hz).abs() < 1e-9) {
        freqs.push(s.k_at_hz);
        freqs.sort_by(f64::total_cmp);
    }
    freqs
}

pub(super) fn stiffness_study(
    p: &Params,
    s: &Settings,
    pb: &ProgressBar,
) -> Result<StiffnessStudy> {
    let (lo, hi, _) = s.stiffness_freqs;
    let freqs = stiffness_frequencies(s);
    let base = StiffnessSetup {
        amplitude_n: s.amplitude,
        mean_n: s.stiffness_mean,
        ..Default::default()
    };
    pb.set_message("dynamic stiffness");
    let mut curves = Vec::new();
    let mut max_cycles = 0;
    for (b, pre) in s.designs() {
        let q = with_design(p, b, pre)?;
        let model = Model::new(&q, 0);
        let setup = st::with_physics_bounds(&model, &base)?;
        max_cycles = max_cycles.max(duration::stiffness_cycles(
            hi,
            setup.ringing_s.unwrap_or(0.0),
            setup.min_cycles,
        ));
        let outcomes = st::sweep_marked_with_states(
            &model,
            &freqs,
            &setup,
            &default_options(&model),
            Some(pb),
        );
        let mut pts = Vec::new();
        let mut failed = Vec::new();
        let mut final_states = Vec::new();
        for (o, y) in outcomes {
            match o {
                st::PointOutcome::Done(q) => {
                    if let Some(y) = y {
                        final_states.push((q.f, y));
                    }
                    pts.push(q)
                }
                st::PointOutcome::Failed { f, reason } => failed.push((f, reason)),
            }
        }
        // Headline numbers from converged points (a cycle-limit point is a last-cycle value of
        // a motion without periodic steady state); all points when none converged.
        let converged: Vec<StiffnessPoint> = pts.iter().filter(|q| q.converged).copied().collect();
        let basis = if converged.is_empty() {
            &pts
        } else {
            &converged
        };
        let (max, f_max) = basis
            .iter()
            .max_by(|a, b| a.k.total_cmp(&b.k))
            .map(|q| (q.k, q.f))
            .ok_or_else(|| Error::bad("report", "every stiffness point failed"))?;
        let k_at = pts
            .iter()
            .find(|q| (q.f - s.k_at_hz).abs() < 1e-9)
            .copied()
            .unwrap_or(StiffnessPoint {
                f: s.k_at_hz,
                k: f64::NAN,
                k_elastic: f64::NAN,
                k_pp: f64::NAN,
                phase: f64::NAN,
                converged: false,
                cycles: 0,
                steps: 0,
            });
        curves.push(StiffnessCurve {
            clearance: b,
            preload: pre,
            peak: st::refined_peak(basis),
            max_k: (max, f_max),
            k_at,
            failed,
            points: pts,
            final_states,
            setup,
        });
    }
    // Linearised curves: the clearance-free operating points under each mean load.
    let lf = st::log_range(lo, hi, s.linear_points);
    let mut linear = Vec::new();
    for &mean in &s.linear_means {
        let per_b: Vec<(Vec<f64>, f64, Vec<String>)> = s
            .designs()
            .into_iter()
            .map(|(b, pre)| {
                let q = with_design(p, b, pre)?;
                let model = Model::new(&q, 0);
                let op = operating::at(&model, mean, 0.0)?;
                let (lin, k) = (op.lin, op.static_stiffness);
                let ks = lf
                    .iter()
                    .map(|&f| {
                        1.0 / transfer::frequency_response(&lin, OUT_DEFORMATION, IN_FORCE, f)
                            .norm()
                    })
                    .collect();
                tick(pb, "linearised stiffness");
                Ok((ks, k, lin.kinks))
            })
            .collect::<Result<_>>()?;
        let first = &per_b[0].0;
        let spread = per_b
            .iter()
            .flat_map(|(ks, _, _)| ks.iter().zip(first).map(|(a, b)| (a / b - 1.0).abs()))
            .fold(0.0, f64::max);
        let mut kinks: Vec<String> = per_b.iter().flat_map(|x| x.2.clone()).collect();
        kinks.dedup();
        linear.push(LinearCurve {
            mean_load: mean,
            f: lf.clone(),
            k: first.clone(),
            spread,
            static_stiffness: per_b[0].1,
            kinks,
        });
    }
    Ok(StiffnessStudy {
        amplitude: s.amplitude,
        sd: p.inputs.sd,
        max_cycles,
        curves,
        linear,
        not_available: None,
    })
}

pub(super) fn bode_study(p: &Params, s: &Settings) -> Result<BodeStudy> {
    let model = Model::new(p, 0);
    let lin = operating::at(&model, s.operating_load, 0.0)?.lin;
    let (lo, hi, n) = s.bode_freqs;
    let f = st::log_range(lo, hi, n);
    let b = transfer::bode(&lin, OUT_DEFORMATION, IN_FORCE, &f);
    Ok(BodeStudy {
        mean_load: s.operating_load,
        magnitude: b.iter().map(|x| x.1).collect(),
        phase: b.iter().map(|x| x.2).collect(),
        f,
        static_gain: transfer::static_gain(&lin, OUT_DEFORMATION, IN_FORCE)?,
    })
}

pub(super) fn error_study(p: &Params, s: &Settings, pb: &ProgressBar) -> Result<Vec<ErrorCell>> {
    let mut cells = Vec::new();
    for &(grade, sd) in GRADES.iter() {
        // The paper's Table 3: its grades on its error model (the thickness draw alone).
        let mut i = p.inputs.clone();
        i.sd = sd;
        i.error_model = crate::params::ErrorModel::Paper;
        i.error_components = None;
        let q = resolve(i)?;
        for &load in &s.error_loads {
            let study = err_study::study(&q, load, s.error_draws)?;
            tick(pb, "machining errors");
            cells.push(ErrorCell { grade, study });
        }
    }
    Ok(cells)
}

/// Names of the accuracy classes' rows.
const CLASS_NAMES: [&str; 5] = ["class 1", "class 3", "class 5", "class 7", "class 10"];

/// delta_emax / delta_max over the accuracy classes on the component model (each class's
/// magnitudes, the configured S_d and load sharing; none on the paper's model).
pub(super) fn error_study_classes(
    p: &Params,
    s: &Settings,
    pb: &ProgressBar,
) -> Result<Vec<ErrorCell>> {
    let mut cells = Vec::new();
    if p.inputs.error_model != crate::params::ErrorModel::Components {
        return Ok(cells);
    }
    for (&class, &grade) in crate::params::errors::ACCURACY_CLASSES
        .iter()
        .zip(&CLASS_NAMES)
    {
        let mut i = p.inputs.clone();
        i.accuracy_class = class;
        i.error_components = None;
        let q = resolve(i)?;
        for &load in &s.error_loads {
            let study = err_study::study(&q, load, s.error_draws)?;
            tick(pb, "machining errors, accuracy classes");
            cells.push(ErrorCell { grade, study });
        }
    }
    Ok(cells)
}

pub(super) fn load_sharing(p: &Params, s: &Settings) -> Result<LoadSharing> {
    use crate::contact::errors::MachiningErrors;
    use crate::network::{self, solve, Network};
    let (n, load) = (p.threads(), s.operating_load);
    let case = |errors: &MachiningErrors, stream: Option<u64>| -> Result<SharingCase> {
        let net = Network::from_params(p, errors, None)?;
        let sol = solve::solve(&net, load, None)?;
        let rollers = network::roller_loads(&sol, n);
        Ok(SharingCase {
            stream,
            coefficient: network::load_sharing_coefficient(&rollers),
            roller_forces: rollers.iter().map(|r| r.screw_force).collect(),
            screw: sol.screw_force.chunks(n).map(<[f64]>::to_vec).collect(),
            nut: sol.nut_force.chunks(n).map(<[f64]>::to_vec).collect(),
        })
    };
    let nominal = case(&MachiningErrors::none(p.rollers(), n), None)?;
    let draws = s.error_draws.max(1);
    let mut bad: Option<SharingCase> = None;
    for j in 0..draws as u64 {
        let c = case(&MachiningErrors::of(p, p.inputs.seed, j), Some(j))?;
        if bad.as_ref().is_none_or(|b| c.coefficient > b.coefficient) {
            bad = Some(c);
        }
    }
    Ok(LoadSharing {
        load,
        sd: p.inputs.sd,
        error_model: p.inputs.error_model,
        draws,
        nominal,
        bad: bad.expect("at least one draw"),
    })
}
