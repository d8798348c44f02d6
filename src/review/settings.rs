//! Sizes and operating points of the design-review campaign's analyses.

use super::tornado::TORNADO_PARAMETERS;
use crate::params::{Params, GRADES};

/// Sizes and operating points of the report's analyses.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Step: final screw speed (rad/s).
    pub step_omega: f64,
    /// Step: axial load (N).
    pub step_load: f64,
    /// Step: simulated time (s).
    pub step_t_end: f64,
    /// Step: zoom window (s).
    pub step_zoom: f64,
    /// Ramp variant: ramp duration (s).
    pub step_ramp: f64,
    /// Friction: axial load (N).
    pub friction_load: f64,
    /// Friction: screw speeds (rad/s).
    pub friction_speeds: Vec<f64>,
    /// Friction: slide-roll ratios at `friction_slide_omega`.
    pub slide_rolls: Vec<f64>,
    /// Friction: speed of the slide-roll study (rad/s).
    pub friction_slide_omega: f64,
    /// Friction: window of the start-up zoom (s).
    pub friction_zoom: f64,
    /// Friction runs last this many predicted response times.
    pub friction_horizon: f64,
    /// Dynamic stiffness: clearances (m).
    pub clearances: Vec<f64>,
    /// Dynamic stiffness: force amplitude F0 (N).
    pub amplitude: f64,
    /// Dynamic stiffness: frequency range (Hz) and number of log-spaced points.
    pub stiffness_freqs: (f64, f64, usize),
    /// Dynamic stiffness: frequency of the paper's third column (Hz), added to the sweep.
    pub k_at_hz: f64,
    /// Dynamic stiffness: cycle limit per point.
    pub max_cycles: usize,
    /// Mean loads of the linearised stiffness curves (N).
    pub linear_means: Vec<f64>,
    /// Points of the linearised stiffness curves.
    pub linear_points: usize,
    /// Mean load of the operating point for Bode, modes, load sharing and the tornado (N).
    pub operating_load: f64,
    /// Bode: frequency range (Hz) and number of log-spaced points.
    pub bode_freqs: (f64, f64, usize),
    /// Machining errors: loads (N).
    pub error_loads: Vec<f64>,
    /// Machining errors: Monte Carlo draws per cell.
    pub error_draws: usize,
    /// Tornado: relative change of each parameter.
    pub tornado_factor: f64,
    /// Tornado: frequency of the dynamic-stiffness metric (Hz).
    pub tornado_hz: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            step_omega: 62.8,
            step_load: 16_000.0,
            step_t_end: 0.05,
            step_zoom: 0.002,
            step_ramp: 0.005,
            friction_load: 1600.0,
            friction_speeds: vec![12.5, 37.68, 62.8],
            slide_rolls: vec![0.1, 0.2, 0.3, 0.4, 0.5],
            friction_slide_omega: 62.8,
            friction_zoom: 0.05,
            friction_horizon: 4.0,
            clearances: vec![0.01e-3, 0.02e-3, 0.03e-3],
            amplitude: 16_000.0,
            stiffness_freqs: (10.0, 5000.0, 30),
            k_at_hz: 500.0,
            max_cycles: 400,
            linear_means: vec![1600.0, 16_000.0],
            linear_points: 200,
            operating_load: 16_000.0,
            bode_freqs: (10.0, 1e5, 1000),
            error_loads: vec![1000.0, 5000.0, 10_000.0],
            error_draws: 200,
            tornado_factor: 0.2,
            tornado_hz: 100.0,
        }
    }
}

impl Settings {
    /// Number of progress units [`run`] reports.
    pub fn work_units(&self, params: &Params) -> u64 {
        let sweep = self.stiffness_freqs.2 + 1;
        let friction = 2 * (self.friction_speeds.len() + self.slide_rolls.len());
        let tornado = 1 + 2 * TORNADO_PARAMETERS.len() + 1;
        let _ = params;
        (3 + friction
            + self.clearances.len() * sweep
            + self.clearances.len() * self.linear_means.len()
            + 2
            + GRADES.len() * self.error_loads.len()
            + 2
            + tornado) as u64
    }
}
