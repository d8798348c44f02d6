//! Sizes and operating points of the design-review campaign's analyses.

use crate::params::{Params, GRADES};

/// Sizes and operating points of the report's analyses. Run lengths are not settings: every
/// time run takes its length from the configured physics ([`crate::experiments::duration`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Factor applied to the paper's loads for this screw ([`load_scale`]; 1 for the paper's).
    pub load_scale: f64,
    /// Step: final screw speed (rad/s).
    pub step_omega: f64,
    /// Step: axial load (N).
    pub step_load: f64,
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
    /// Friction runs last this many predicted response times.
    pub friction_horizon: f64,
    /// Dynamic stiffness: clearances (m), one per design studied.
    pub clearances: Vec<f64>,
    /// Dynamic stiffness: the internal preload (N) of each design of `clearances` (0 for a
    /// clearance design; a preload replaces the clearance).
    pub preloads: Vec<f64>,
    /// Dynamic stiffness: force amplitude F0 (N).
    pub amplitude: f64,
    /// Dynamic stiffness: frequency range (Hz) and number of log-spaced points.
    pub stiffness_freqs: (f64, f64, usize),
    /// Dynamic stiffness: frequency of the paper's third column (Hz), added to the sweep.
    pub k_at_hz: f64,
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
    /// Whether the optimiser verifies its optimum on the nonlinear model (25 neighbours).
    pub optimiser_verify: bool,
    /// Monte Carlo draws of the tolerance-robust section (docs/robust.md): each grade's robust
    /// optimum and its verification use this many; 0 leaves the section out. Default 100, the
    /// fewest a 5 % quantile claim accepts: the grade table is the report's costliest part
    /// (about 3 x 800 draws of about 45 ms).
    pub robust_draws: usize,
    /// Largest number of band frequencies of the robust section: the design band sampled at
    /// fewer points (log-spaced, its ends kept) when `[design_limits] band_points` is larger.
    /// Default 2 (the band's two ends): the band stiffness is nearly flat below the first mode
    /// and a draw costs in proportion to its points, so the report's robust section takes about
    /// 2/5 of the time of `optimise --robust` on the 5-point default band (docs/robust.md).
    pub robust_band_points: u32,
    /// Harmonic-balance branches of the dynamic-stiffness study (docs/hb.md): points at most
    /// per clearance ([`crate::hb::prs::FrfSetup::max_points`]); 0 leaves the branches out.
    /// Across a clearance each point's stability is an integrated monodromy (0.3 to 2 s of
    /// CPU), so this bounds the report's cost; a branch that reaches it stops there and says
    /// so (docs/performance.md).
    pub frf_max_points: usize,
    /// Largest step in ln f along those branches ([`crate::hb::prs::FrfSetup::max_dlog_f`]).
    pub frf_max_dlog_f: f64,
    /// Harmonic count of those branches; `None` chooses it by convergence, which on a short
    /// stretch of a clearance branch doubled H to 16 and 32 and cost minutes (docs/hb.md).
    pub frf_harmonics: Option<usize>,
    /// Whether the time-domain up and down sweeps (each point from the previous one's final
    /// state) run over the dynamic-stiffness frequencies beside the branches.
    pub hysteresis_sweeps: bool,
    /// Across a clearance the periodic orbits are shot only at the study frequencies at or
    /// above this share of the held screw's lowest ringing mode at the peak force
    /// ([`crate::linear::timescales::Timescales::lowest_period_s`]); below, the response is
    /// quasi-static and the time-domain points are the periodic response (A38). 0 shoots at
    /// every frequency.
    pub frf_quasi_static_share: f64,
    /// Across a clearance: whether the study traces the continuation branch of periodic orbits
    /// (shooting, [`crate::hb::vibro::branch`]: folds, coexisting solutions, stability) from the
    /// lowest shot frequency to the top of the study, with the orbits at the study frequencies
    /// as its `at` solutions, instead of those orbits alone. Off by default: a branch costs
    /// 45 to 100 s of this 2-core machine per clearance on the default, against about 4 s for the
    /// orbits at the study frequencies (docs/hb.md, "Report"); `report --frf-branches`.
    pub frf_branches: bool,
    /// The operating point of the design studies (static stiffness, modes, load sharing,
    /// thread network, tornado, optimiser, robust design; docs/model.md A56), `None` in the
    /// paper's own settings ([`Settings::default`]), where [`super::run`] resolves it.
    pub operating: Option<crate::optimise::operating::OperatingPoint>,
    /// Mean load of the dynamic-stiffness study (N): 0 (the paper's reversing load) on the
    /// paper's assembly, the operating point's F_m on any other.
    pub stiffness_mean: f64,
    /// Whether the report compares with the paper: only on the paper's assembly
    /// ([`crate::params::is_paper_assembly`]).
    pub paper_comparison: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            load_scale: 1.0,
            step_omega: 62.8,
            step_load: 16_000.0,
            step_ramp: 0.005,
            friction_load: 1600.0,
            friction_speeds: vec![12.5, 37.68, 62.8],
            slide_rolls: vec![0.1, 0.2, 0.3, 0.4, 0.5],
            friction_slide_omega: 62.8,
            friction_horizon: 4.0,
            clearances: vec![0.01e-3, 0.02e-3, 0.03e-3],
            preloads: vec![0.0; 3],
            amplitude: 16_000.0,
            stiffness_freqs: (10.0, 5000.0, 30),
            k_at_hz: 500.0,
            linear_means: vec![1600.0, 16_000.0],
            linear_points: 200,
            operating_load: 16_000.0,
            bode_freqs: (10.0, 1e5, 1000),
            error_loads: vec![1000.0, 5000.0, 10_000.0],
            error_draws: 200,
            tornado_factor: 0.2,
            tornado_hz: 100.0,
            optimiser_verify: true,
            robust_draws: 100,
            robust_band_points: 2,
            frf_max_points: FRF_MAX_POINTS,
            frf_max_dlog_f: FRF_MAX_DLOG_F,
            frf_harmonics: Some(4),
            hysteresis_sweeps: true,
            frf_quasi_static_share: FRF_QUASI_STATIC_SHARE,
            frf_branches: false,
            operating: None,
            stiffness_mean: 0.0,
            paper_comparison: true,
        }
    }
}

/// Default of [`Settings::frf_quasi_static_share`]: a tenth of the lowest ringing mode, so that
/// the superharmonic resonances up to the tenth order stay in the shot frequencies (the one
/// found on the default's branch at 0.02 mm, near 925 Hz, is of the third order of the 2.85 kHz
/// nut mode). Below it the orbit and the time run agree to 1.8e-4 in k (10 Hz, docs/hb.md),
/// while an orbit costs about 30 times a time-domain point there: the report's orbits at 10 to
/// 130 Hz were about half of its frequency-domain study on the default, and on the robot screw,
/// whose roller modes hold the explicit step at about 7 us, most of a 268 s study.
pub const FRF_QUASI_STATIC_SHARE: f64 = 0.1;

/// Default of [`Settings::frf_max_points`].
pub const FRF_MAX_POINTS: usize = 60;

/// Default of [`Settings::frf_max_dlog_f`]: about the spacing of the dynamic-stiffness
/// study's 30 log-spaced frequencies (0.21 over 10 Hz - 5 kHz).
pub const FRF_MAX_DLOG_F: f64 = 0.2;

/// Factor from the paper's loads to loads of the same severity on the screw of `p`
/// ([`crate::params::contact_capacity_scale`], A19).
pub fn load_scale(p: &Params) -> f64 {
    crate::params::contact_capacity_scale(&p.inputs)
}

impl Settings {
    /// The report's settings for the screw of `p` at its operating point
    /// ([`crate::optimise::operating::resolve`], docs/model.md A56).
    ///
    /// The design studies run at the operating point (static ones at its peak load). The
    /// paper's step, friction and machining-error experiments keep the paper's loads scaled by
    /// the contact capacity (A19; exactly the paper's on its assembly). The dynamic-stiffness
    /// study runs the paper's 16 kN on the paper's assembly, the operating point's load cycle
    /// on any other screw, where there is no paper comparison.
    ///
    /// The dynamic-stiffness study sweeps the configured design and its neighbours (A57): a
    /// preloaded screw at 1/2, 1 and 3/2 of its preload, a clearance at 1/2, 1 and 3/2 of it, a
    /// line-on-line screw (no clearance, no preload) at 0, 5 and 10 um; the paper's assembly
    /// without either keeps the paper's 10, 20 and 30 um. When the operating point cannot be resolved (the linear model
    /// fails), the contact-capacity scale of A19 sets the loads, as before issue 26.
    pub fn for_params(p: &Params) -> Settings {
        let d = Settings::default();
        let op = crate::optimise::operating::resolve(p).ok();
        let paper_assembly = crate::params::is_paper_assembly(&p.inputs);
        // The paper's experiments (step, friction, machining errors) at the paper's severity on
        // this screw (A19, A50); the dynamic-stiffness study and its linearised curves at the
        // operating point's load.
        let k = load_scale(p);
        let k_op = match (&op, paper_assembly) {
            (_, true) => 1.0,
            (Some(o), false) => o.peak_load() / d.amplitude,
            (None, false) => k,
        };
        let scale = |v: &[f64]| v.iter().map(|x| x * k).collect::<Vec<f64>>();
        let b = p.inputs.clearance;
        // Friction speeds: the paper's sliding speeds at the screw-roller contact (the LuGre and
        // Stribeck laws depend on v_SR, not on the screw speed), A50. The paper's own screw gets
        // its own speeds exactly (the ratios are x / x).
        let paper = Params::default_set();
        let lead_ratio = paper.lead_m / p.lead_m;
        // Without sliding (s = 0) no speed gives the paper's v_SR: the paper's speeds are kept.
        let slide_ratio = if p.inputs.slide_roll > 0.0 {
            paper.inputs.slide_roll / p.inputs.slide_roll
        } else {
            1.0
        };
        let pre = p.inputs.preload;
        let (clearances, preloads) = if pre > 0.0 {
            (vec![0.0; 3], vec![0.5 * pre, pre, 1.5 * pre])
        } else if b > 0.0 {
            (vec![0.5 * b, b, 1.5 * b], vec![0.0; 3])
        } else if paper_assembly {
            (d.clearances.clone(), d.preloads.clone())
        } else {
            (vec![0.0, 5e-6, 10e-6], vec![0.0; 3])
        };
        let (amplitude, stiffness_mean) = match (&op, paper_assembly) {
            (Some(o), false) => (o.load_amplitude, o.mean_load),
            _ => (d.amplitude * k, 0.0),
        };
        Settings {
            load_scale: k,
            friction_speeds: d
                .friction_speeds
                .iter()
                .map(|w| w * lead_ratio * slide_ratio)
                .collect(),
            friction_slide_omega: d.friction_slide_omega * lead_ratio,
            step_load: d.step_load * k,
            friction_load: d.friction_load * k,
            clearances,
            preloads,
            amplitude,
            stiffness_mean,
            linear_means: d.linear_means.iter().map(|x| x * k_op).collect(),
            operating_load: op.as_ref().map_or(d.operating_load * k, |o| o.peak_load()),
            error_loads: scale(&d.error_loads),
            // The tornado's dynamic-stiffness frequency inside the band.
            tornado_hz: op
                .as_ref()
                .map_or(d.tornado_hz, |o| d.tornado_hz.min(o.band_high)),
            operating: op,
            paper_comparison: paper_assembly,
            ..d
        }
    }

    /// The dynamic-stiffness study's designs, (clearance m, preload N).
    pub fn designs(&self) -> Vec<(f64, f64)> {
        self.clearances
            .iter()
            .copied()
            .zip(self.preloads.iter().copied())
            .collect()
    }

    /// Number of progress units [`super::run`] reports.
    pub fn work_units(&self, params: &Params) -> u64 {
        let sweep = self.stiffness_freqs.2 + 1;
        let friction = 2 * (self.friction_speeds.len() + self.slide_rolls.len());
        let varied = super::tornado::varied_parameters(params).0.len();
        let tornado = 1 + 2 * varied + 1;
        let frf = usize::from(self.frf_max_points > 0)
            + if self.hysteresis_sweeps { 2 * sweep } else { 0 };
        (3 + friction
            + self.clearances.len() * sweep
            + self.clearances.len() * frf
            + self.clearances.len() * self.linear_means.len()
            + 2
            + GRADES.len() * self.error_loads.len()
            + usize::from(params.inputs.error_model == crate::params::ErrorModel::Components)
                * crate::params::errors::ACCURACY_CLASSES.len()
                * self.error_loads.len()
            + 2
            + tornado) as u64
    }
}
