//! The duty cycle of a life rating (issue 28 item 1): steps of (axial load, share of time,
//! speed), their cube-mean equivalent load, and the working loads of a preloaded pair.

use crate::error::{Error, Result};
use serde::Deserialize;

/// Phases of [`Duty::design_cycle`]: every 5 deg. The trapezoid rule on the periodic cube of
/// the load converges as the fourth power of the step (|F|^3 is twice differentiable at a
/// zero crossing): 72 phases put the cube mean within about 1e-5 of the exact one.
pub const CYCLE_PHASES: usize = 72;

/// One step of a duty cycle.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DutyStep {
    /// Axial load F_i (N; the sign says its direction).
    pub load_n: f64,
    /// Share of the cycle's time q_i (any positive weights; normalised).
    pub share: f64,
    /// Screw speed n_i (rpm, magnitude).
    pub speed_rpm: f64,
}

/// A duty cycle: at least one step, shares positive, at least one step turning.
#[derive(Debug, Clone, PartialEq)]
pub struct Duty {
    /// The steps in the given order.
    pub steps: Vec<DutyStep>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DutyFile {
    step: Vec<DutyStep>,
}

impl Duty {
    /// One load at one speed.
    pub fn single(load_n: f64, speed_rpm: f64) -> Result<Duty> {
        Duty::new(vec![DutyStep {
            load_n,
            share: 1.0,
            speed_rpm,
        }])
    }

    /// The steps `steps`, checked: finite loads, positive shares, speeds not negative and not
    /// all zero.
    pub fn new(steps: Vec<DutyStep>) -> Result<Duty> {
        if steps.is_empty() {
            return Err(Error::bad("duty.step", "the duty cycle has no step"));
        }
        for (i, s) in steps.iter().enumerate() {
            let f = |k: &str| format!("duty.step[{i}].{k}");
            if !s.load_n.is_finite() || s.load_n.abs() > 1e8 {
                return Err(Error::bad(
                    f("load_n"),
                    format!("{} N is not a load", s.load_n),
                ));
            }
            if !(s.share.is_finite() && s.share > 0.0) {
                return Err(Error::bad(
                    f("share"),
                    format!("{} must be positive", s.share),
                ));
            }
            if !(s.speed_rpm.is_finite() && (0.0..=1e6).contains(&s.speed_rpm)) {
                return Err(Error::bad(
                    f("speed_rpm"),
                    format!("{} rpm must lie in [0, 1e6]", s.speed_rpm),
                ));
            }
        }
        if steps.iter().all(|s| s.speed_rpm == 0.0) {
            return Err(Error::bad(
                "duty.step",
                "no step turns the screw (every speed_rpm is 0), so no revolution is rated",
            ));
        }
        Ok(Duty { steps })
    }

    /// The design load cycle F_m + F0 sin(theta) of `lim` at its speed, sampled at
    /// [`CYCLE_PHASES`] equally spaced phases from theta = 0 (so that the peak and the trough
    /// are steps), each an equal share of the time.
    pub fn design_cycle(lim: &crate::optimise::limits::DesignLimits) -> Result<Duty> {
        let rpm = lim.speed.abs() * 60.0 / std::f64::consts::TAU;
        Duty::new(
            (0..CYCLE_PHASES)
                .map(|j| {
                    let th = std::f64::consts::TAU * j as f64 / CYCLE_PHASES as f64;
                    DutyStep {
                        load_n: lim.mean_load + lim.load_amplitude * th.sin(),
                        share: 1.0,
                        speed_rpm: rpm,
                    }
                })
                .collect(),
        )
    }

    /// A duty cycle from TOML: `[[step]]` tables of `load_n`, `share`, `speed_rpm`.
    pub fn from_toml(text: &str) -> Result<Duty> {
        let f: DutyFile = toml::from_str(text).map_err(|e| {
            Error::bad(
                "--duty",
                e.message().lines().next().unwrap_or("").to_string(),
            )
        })?;
        Duty::new(f.step)
    }

    /// Each step's share of the revolutions q_i n_i / sum q n.
    pub fn revolution_weights(&self) -> Vec<f64> {
        let total: f64 = self.steps.iter().map(|s| s.share * s.speed_rpm).sum();
        self.steps
            .iter()
            .map(|s| s.share * s.speed_rpm / total)
            .collect()
    }

    /// The equivalent load of the cycle (N): (sum_i w_i |F_i|^3)^(1/3) with w_i the shares of
    /// the revolutions (ISO 3408-5's cube mean for p = 3).
    pub fn equivalent_load(&self) -> f64 {
        self.steps
            .iter()
            .zip(self.revolution_weights())
            .map(|(s, w)| w * s.load_n.abs().powi(3))
            .sum::<f64>()
            .cbrt()
    }

    /// The time-weighted mean speed (rpm).
    pub fn mean_speed_rpm(&self) -> f64 {
        let t: f64 = self.steps.iter().map(|s| s.share).sum();
        self.steps
            .iter()
            .map(|s| s.share * s.speed_rpm)
            .sum::<f64>()
            / t
    }

    /// The largest |F_i| (N).
    pub fn max_load(&self) -> f64 {
        self.steps
            .iter()
            .map(|s| s.load_n.abs())
            .fold(0.0, f64::max)
    }

    /// The largest speed (rpm).
    pub fn max_speed_rpm(&self) -> f64 {
        self.steps.iter().map(|s| s.speed_rpm).fold(0.0, f64::max)
    }
}
