//! Experiment 1 of the paper: a step (or ramp) of screw speed under a constant axial load; the
//! nut velocity against the rigid-body reference.

use crate::error::{Error, Result};
use crate::linear::timescales;
use crate::model::drive::{Drive, Force, Speed};
use crate::model::rigid::Rigid;
use crate::model::{Driven, Model};
use crate::params::Params;
use crate::solver::{dopri5, Control, Options, Stats};
use crate::statics;

/// Set-up of a step run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSetup {
    /// Final screw speed (rad/s).
    pub omega: f64,
    /// Axial load (N).
    pub load_n: f64,
    /// Simulated time (s).
    pub t_end: f64,
    /// Speed ramp duration (s); 0 for a step.
    pub ramp_s: f64,
    /// Output samples.
    pub samples: usize,
}

/// Result of a step run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepResult {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Elastic-model nut velocity (m/s).
    pub v_nut: Vec<f64>,
    /// Rigid-reference nut velocity (m/s).
    pub v_rigid: Vec<f64>,
    /// Friction force sum (F_L + F_rr) (N).
    pub friction: Vec<f64>,
    /// Mean nut velocity over the second half of the run (m/s).
    pub steady_mean_velocity: f64,
    /// Kinematic velocity n_S p omega / (2 pi) (m/s).
    pub kinematic_velocity: f64,
    /// Rigid reference steady velocity (m/s).
    pub rigid_steady_velocity: f64,
    /// |steady - kinematic| / kinematic.
    pub rel_error: f64,
    /// 10 % to 90 % rise time of the nut velocity (s).
    pub rise_time: f64,
    /// RMS of v_nut - v_rigid over the run (m/s).
    pub rms_difference: f64,
    /// Simulated time (s).
    pub t_end: f64,
    /// Integrator work.
    pub stats: Stats,
}

impl StepSetup {
    /// The drive of this set-up.
    pub fn drive(&self) -> Drive {
        Drive {
            speed: if self.ramp_s > 0.0 {
                Speed::Ramp {
                    omega: self.omega,
                    ramp_s: self.ramp_s,
                }
            } else {
                Speed::Step { omega: self.omega }
            },
            force: Force::constant(self.load_n),
        }
    }
}

/// Runs the step from static equilibrium under the load.
pub fn run(model: &Model, setup: &StepSetup, opts: &Options) -> Result<StepResult> {
    let eq = statics::solve(model, setup.load_n, 0.0)?;
    let drive = setup.drive();
    let sys = Driven { model, drive };
    let mut y = eq.y.clone();
    let n = setup.samples.max(2);
    let dt = setup.t_end / (n - 1) as f64;
    let mut t_s = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    let mut fr = Vec::with_capacity(n);
    let mut scratch = vec![0.0; model.dim()];
    let mut dy = vec![0.0; model.dim()];
    let mut next = 0usize;
    let mut sample =
        |t: f64, yv: &[f64], t_s: &mut Vec<f64>, v: &mut Vec<f64>, fr: &mut Vec<f64>| {
            t_s.push(t);
            v.push(model.nut_velocity(yv));
            fr.push(model.derivatives(yv, &drive.at(t), &mut dy).friction_force);
        };
    sample(0.0, &y, &mut t_s, &mut v, &mut fr);
    next += 1;
    // Mean velocity over the second half from the exact displacement difference.
    let t_half = 0.5 * setup.t_end;
    let mut u_half = None;
    let u_n_index = crate::model::state::U_N;
    let p_n_index = crate::model::state::P_N;
    let kinematic = model.lead_per_rad * setup.omega;
    // First crossings of 10 % and 90 % of the kinematic velocity, located on the dense output.
    let levels = [0.1 * kinematic, 0.9 * kinematic];
    let mut crossings = [f64::NAN; 2];
    let m_n = model.axial.m_n;
    let stats = dopri5::integrate(&sys, 0.0, &mut y, setup.t_end, opts, |s| {
        for (c, &level) in crossings.iter_mut().zip(&levels) {
            if c.is_nan() && (s.y1[p_n_index] / m_n - level) * level.signum() >= 0.0 {
                let (mut lo, mut hi) = (s.t0, s.t1);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if (s.interpolate(p_n_index, mid) / m_n - level) * level.signum() >= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                *c = hi;
            }
        }
        while next < n && (next as f64) * dt <= s.t1 + 1e-15 {
            let tt = (next as f64 * dt).min(s.t1);
            s.interpolate_all(tt, &mut scratch);
            sample(tt, &scratch, &mut t_s, &mut v, &mut fr);
            next += 1;
        }
        if u_half.is_none() && s.t1 >= t_half {
            u_half = Some(s.interpolate(u_n_index, t_half));
        }
        Control::Continue
    })?;
    let rigid = Rigid::new(&model.params);
    let v_rigid: Vec<f64> = t_s.iter().map(|&t| rigid.nut_velocity(&drive, t)).collect();
    let u_end = y[u_n_index];
    let steady = (u_end - u_half.unwrap_or(u_end)) / (setup.t_end - t_half);
    let rms = (v
        .iter()
        .zip(&v_rigid)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / v.len() as f64)
        .sqrt();
    let rise_time = crossings[1] - crossings[0];
    Ok(StepResult {
        rigid_steady_velocity: rigid.nut_velocity(&drive, setup.t_end),
        t: t_s,
        v_nut: v,
        v_rigid,
        friction: fr,
        steady_mean_velocity: steady,
        kinematic_velocity: kinematic,
        rel_error: (steady - kinematic).abs() / kinematic.abs(),
        rise_time,
        rms_difference: rms,
        t_end: setup.t_end,
        stats,
    })
}

/// The `step` command: a step (or ramp over `ramp_s`) of screw speed `omega` (rad/s) under
/// `load_n` (N) on the model of `p` (error stream 0), sampled at `samples` points, lasting
/// `t_end` (s) or, without it, as long as the ringing of the operating point needs
/// ([`super::duration::step_t_end`]). A zero speed gives no step and is bad input.
pub fn study(
    p: &Params,
    omega: f64,
    load_n: f64,
    t_end: Option<f64>,
    ramp_s: f64,
    samples: usize,
) -> Result<StepResult> {
    if omega == 0.0 {
        return Err(Error::bad("--omega", "0 gives no step"));
    }
    let model = Model::new(p, 0);
    let t_end = match t_end {
        Some(t) => t,
        None => super::duration::step_t_end(&timescales::sliding(&model, load_n, omega)?, ramp_s),
    };
    if ramp_s >= 0.5 * t_end {
        return Err(Error::bad("--ramp", "must be shorter than half of --t-end"));
    }
    let setup = StepSetup {
        omega,
        load_n,
        t_end,
        ramp_s,
        samples,
    };
    run(&model, &setup, &super::default_options(&model))
}
