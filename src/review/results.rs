//! Plain result structs of the campaign's studies: numbers only, nothing formatted.

use super::settings::Settings;
use crate::experiments::errors::ErrorStudy;
use crate::experiments::friction::FrictionResult;
use crate::experiments::step::StepResult;
use crate::experiments::stiffness::StiffnessPoint;
use crate::linear::modes::Modal;
use crate::params::Params;

/// Experiment 1: step and ramp of screw speed.
#[derive(Debug, Clone)]
pub struct StepStudy {
    /// Final speed (rad/s).
    pub omega: f64,
    /// Load (N).
    pub load: f64,
    /// Ramp duration of the ramp variant (s).
    pub ramp_s: f64,
    /// Whole run.
    pub full: StepResult,
    /// The first `zoom` seconds, finely sampled.
    pub zoom: StepResult,
    /// Ramp variant.
    pub ramp: StepResult,
    /// Parameters of the runs (no clearance, no errors).
    pub clearance: f64,
    /// Machining-error sd of the runs (m).
    pub sd: f64,
    /// Why the runs are missing (they did not settle within their bound), if they are.
    pub not_available: Option<String>,
}

impl StepStudy {
    /// The study of a step that could not be completed, for `reason`.
    pub fn not_available(s: &Settings, reason: String) -> StepStudy {
        StepStudy {
            omega: s.step_omega,
            load: s.step_load,
            ramp_s: s.step_ramp,
            full: StepResult::default(),
            zoom: StepResult::default(),
            ramp: StepResult::default(),
            clearance: 0.0,
            sd: 0.0,
            not_available: Some(reason),
        }
    }
}

impl FrictionStudy {
    /// The study of friction runs that could not be completed, for `reason`.
    pub fn not_available(s: &Settings, p: &Params, reason: String) -> FrictionStudy {
        FrictionStudy {
            load: s.friction_load,
            clearance: p.inputs.clearance,
            speeds: Vec::new(),
            slide_rolls: Vec::new(),
            zoom_s: 0.0,
            not_applicable: Some(format!("not completed: {reason}")),
        }
    }
}

impl StiffnessStudy {
    /// The study of a stiffness sweep that could not be completed, for `reason`.
    pub fn not_available(s: &Settings, p: &Params, reason: String) -> StiffnessStudy {
        StiffnessStudy {
            amplitude: s.amplitude,
            sd: p.inputs.sd,
            max_cycles: 0,
            curves: Vec::new(),
            linear: Vec::new(),
            not_available: Some(reason),
        }
    }
}

impl Tornado {
    /// The sensitivity study that could not be completed, for `reason`.
    pub fn not_available(s: &Settings, reason: String) -> Tornado {
        let nan = Metrics {
            static_stiffness: f64::NAN,
            first_axial_f: f64::NAN,
            k_dyn: f64::NAN,
        };
        Tornado {
            factor: s.tornado_factor,
            load: s.operating_load,
            f_hz: s.tornado_hz,
            base: nan,
            rows: Vec::new(),
            not_varied: Vec::new(),
            not_available: Some(reason),
        }
    }
}

/// One friction run and its finely sampled start.
#[derive(Debug, Clone)]
pub struct FrictionRun {
    /// Screw speed (rad/s).
    pub omega: f64,
    /// Slide-roll ratio.
    pub slide_roll: f64,
    /// The run over `horizon` predicted response times.
    pub run: FrictionResult,
    /// The first `friction_zoom` seconds.
    pub zoom: FrictionResult,
}

/// Experiments 2 and 3.
#[derive(Debug, Clone)]
pub struct FrictionStudy {
    /// Load (N).
    pub load: f64,
    /// Clearance of the runs (m).
    pub clearance: f64,
    /// Speed study.
    pub speeds: Vec<FrictionRun>,
    /// Slide-roll study.
    pub slide_rolls: Vec<FrictionRun>,
    /// Longest start-up zoom window of the runs (s), 0 without runs.
    pub zoom_s: f64,
    /// Why the studies are empty (friction switched off in the config), if they are.
    pub not_applicable: Option<String>,
}

/// Nonlinear dynamic stiffness of one clearance.
#[derive(Debug, Clone)]
pub struct StiffnessCurve {
    /// Clearance b (m).
    pub clearance: f64,
    /// Internal preload (N; 0 for a clearance design).
    pub preload: f64,
    /// Sweep points, ascending f.
    pub points: Vec<StiffnessPoint>,
    /// Refined maximum (f, k), `None` when it sits at an end of the sweep.
    pub peak: Option<(f64, f64)>,
    /// Largest k of the sweep (N/m) and its frequency (Hz).
    pub max_k: (f64, f64),
    /// The point at `k_at_hz`.
    pub k_at: StiffnessPoint,
    /// Frequencies (Hz) whose run failed, with the solver's message; marked in the figure and
    /// the page, never dropped silently or invented.
    pub failed: Vec<(f64, String)>,
    /// Each converged or cycle-limit run's final state (at forcing phase 0) by frequency
    /// (Hz): the starts of the frequency-domain study's orbits at the same frequencies, which
    /// would otherwise repeat these runs (issue 27 item 3). Not part of any output.
    pub final_states: Vec<(f64, Vec<f64>)>,
    /// The setup of every run of the curve (its physics bounds set): a hysteresis sweep of the
    /// same setup starts from the run of its first frequency (`review::frf`). Not part of any
    /// output.
    pub setup: crate::experiments::stiffness::StiffnessSetup,
}

/// Linearised dynamic stiffness 1/|G(j w)| of x / F_a.
#[derive(Debug, Clone)]
pub struct LinearCurve {
    /// Mean load of the linearisation (N).
    pub mean_load: f64,
    /// Frequencies (Hz).
    pub f: Vec<f64>,
    /// 1/|G| (N/m) for the first clearance.
    pub k: Vec<f64>,
    /// Largest relative difference of 1/|G| between the clearances.
    pub spread: f64,
    /// Static stiffness at that load (N/m).
    pub static_stiffness: f64,
    /// States whose Jacobian stencil sat on a contact kink.
    pub kinks: Vec<String>,
}

/// Experiment 4 with its linearised overlay.
#[derive(Debug, Clone)]
pub struct StiffnessStudy {
    /// F0 (N).
    pub amplitude: f64,
    /// Machining-error sd (m).
    pub sd: f64,
    /// Cycle limit.
    pub max_cycles: usize,
    /// One curve per clearance.
    pub curves: Vec<StiffnessCurve>,
    /// Linearised curves, one per mean load.
    pub linear: Vec<LinearCurve>,
    /// Why the sweep is missing, if it is.
    pub not_available: Option<String>,
}

/// Bode data of x / F_a.
#[derive(Debug, Clone)]
pub struct BodeStudy {
    /// Mean load (N).
    pub mean_load: f64,
    /// Frequencies (Hz).
    pub f: Vec<f64>,
    /// |x / F_a| (m/N).
    pub magnitude: Vec<f64>,
    /// arg(x / F_a) (rad).
    pub phase: Vec<f64>,
    /// Static compliance G(0) (m/N).
    pub static_gain: f64,
}

/// Modal analysis at the operating point.
#[derive(Debug, Clone)]
pub struct ModalStudy {
    /// Mean load (N).
    pub mean_load: f64,
    /// Modes, zero eigenvalues, all eigenvalues.
    pub modal: Modal,
    /// Share of each mode's kinetic energy in the screw rotation J_eq (same order as the modes).
    pub rotational_share: Vec<f64>,
    /// Index of the first axial mode (rotational share below one half).
    pub first_axial: Option<usize>,
    /// Static stiffness 1/G(0) (N/m).
    pub static_stiffness: f64,
    /// Static stiffness of the equilibrium solver (N/m).
    pub static_stiffness_equilibrium: f64,
    /// Jacobian kinks.
    pub kinks: Vec<String>,
}

/// One cell of the machining-error study.
#[derive(Debug, Clone)]
pub struct ErrorCell {
    /// Tolerance grade.
    pub grade: &'static str,
    /// The study (sd, load, ratios).
    pub study: ErrorStudy,
}

/// Load sharing at the operating point.
#[derive(Debug, Clone)]
pub struct LoadSharing {
    /// Load (N).
    pub load: f64,
    /// Per-thread machining-error sd (m).
    pub sd: f64,
    /// The error model of the draws.
    pub error_model: crate::params::ErrorModel,
    /// Draws searched for the bad one (streams 0 to this - 1).
    pub draws: usize,
    /// The assembly without machining errors.
    pub nominal: SharingCase,
    /// The draw whose load-sharing coefficient is the largest of the draws searched.
    pub bad: SharingCase,
}

/// The thread-resolved loads of one assembly on the thread network.
#[derive(Debug, Clone)]
pub struct SharingCase {
    /// The draw's stream, none for the error-free assembly.
    pub stream: Option<u64>,
    /// Most loaded roller over the mean.
    pub coefficient: f64,
    /// Axial force of each roller (N).
    pub roller_forces: Vec<f64>,
    /// Per roller, per thread (0 at the nut's load end) net axial load at the screw-roller
    /// contact (N).
    pub screw: Vec<Vec<f64>>,
    /// Same at the roller-nut contact (N).
    pub nut: Vec<Vec<f64>>,
}

/// Metrics of the tornado chart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Static stiffness at the operating load (N/m).
    pub static_stiffness: f64,
    /// First axial natural frequency at the operating load (Hz).
    pub first_axial_f: f64,
    /// Nonlinear dynamic stiffness at `tornado_hz` (N/m).
    pub k_dyn: f64,
}

/// One parameter of the tornado chart.
#[derive(Debug, Clone)]
pub struct TornadoRow {
    /// Parameter (config key).
    pub parameter: &'static str,
    /// Its resolved value (SI).
    pub base_value: f64,
    /// Metrics at (1 - factor) times the value.
    pub minus: Metrics,
    /// Metrics at (1 + factor) times the value.
    pub plus: Metrics,
}

impl TornadoRow {
    /// The metrics (`static stiffness`, `first axial mode`, `dynamic stiffness`) that both the
    /// -factor and the +factor change move the same way from `base`, each by more than 1e-4
    /// relative: the metric has an extremum inside the range, so the bar's two ends do not
    /// bracket a slope.
    pub fn non_monotone(&self, base: &Metrics) -> Vec<&'static str> {
        let of = |m: &Metrics| [m.static_stiffness, m.first_axial_f, m.k_dyn];
        let names = ["static stiffness", "first axial mode", "dynamic stiffness"];
        let (b, lo, hi) = (of(base), of(&self.minus), of(&self.plus));
        (0..3)
            .filter(|&j| {
                let (dl, dh) = (lo[j] / b[j] - 1.0, hi[j] / b[j] - 1.0);
                dl.abs() > 1e-4 && dh.abs() > 1e-4 && dl.signum() == dh.signum()
            })
            .map(|j| names[j])
            .collect()
    }
}

/// Sensitivity study.
#[derive(Debug, Clone)]
pub struct Tornado {
    /// Relative change.
    pub factor: f64,
    /// Operating load (N).
    pub load: f64,
    /// Frequency of `k_dyn` (Hz).
    pub f_hz: f64,
    /// Baseline metrics.
    pub base: Metrics,
    /// One row per parameter varied.
    pub rows: Vec<TornadoRow>,
    /// Parameters of [`TORNADO_PARAMETERS`](super::TORNADO_PARAMETERS) left out, with why.
    pub not_varied: Vec<(&'static str, String)>,
    /// Why the study is missing, if it is.
    pub not_available: Option<String>,
}

/// A frequency range in which the harmonic-balance branch has coexisting solutions.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Coexisting {
    /// Lower end (Hz).
    pub f_lo: f64,
    /// Upper end (Hz).
    pub f_hi: f64,
    /// Solutions the branch has inside the range (the most over it).
    pub solutions: usize,
}

/// The harmonic-balance branch of one clearance and the time-domain sweeps beside it.
#[derive(Debug, Clone)]
pub struct FrfClearance {
    /// Clearance b (m).
    pub clearance: f64,
    /// Internal preload (N; 0 for a clearance design).
    pub preload: f64,
    /// The branch (what was found, with `converged` and the reason when it stopped early), or
    /// why there is none (no start at the lower end, or not run).
    pub branch: std::result::Result<crate::hb::prs::Frf, String>,
    /// Ranges of coexisting solutions of the branch, ascending (empty without a branch).
    pub coexisting: Vec<Coexisting>,
    /// Time-domain sweep up in frequency, each point from the previous one's final state, in
    /// the order run; or why it stopped.
    pub up: std::result::Result<Vec<StiffnessPoint>, String>,
    /// The same sweep down in frequency.
    pub down: std::result::Result<Vec<StiffnessPoint>, String>,
    /// Frequencies (Hz) at which a time run of this clearance (independent points or either
    /// sweep) reached the cycle limit, each with whether the branch spans that frequency.
    pub cycle_limit: Vec<(f64, bool)>,
}

/// The harmonic-balance branches of the dynamic-stiffness study with the hysteresis sweeps.
#[derive(Debug, Clone)]
pub struct FrfStudy {
    /// F0 (N).
    pub amplitude: f64,
    /// Mean load (N).
    pub mean_load: f64,
    /// Lower end of the branches (Hz).
    pub f_lo: f64,
    /// Upper end of the branches (Hz).
    pub f_hi: f64,
    /// Points at most per branch.
    pub max_points: usize,
    /// Largest step in ln f along a branch.
    pub max_dlog_f: f64,
    /// Fixed harmonic count, `None` when chosen by convergence.
    pub harmonics: Option<usize>,
    /// Whether the branches were run (`frf_max_points` > 0).
    pub branches_run: bool,
    /// Whether the sweeps were run.
    pub sweeps_run: bool,
    /// Whether across a clearance the continuation branches were traced
    /// ([`super::Settings::frf_branches`]) rather than the orbits at the study frequencies alone.
    pub shooting_branches: bool,
    /// One entry per clearance of the dynamic-stiffness study, in its order.
    pub clearances: Vec<FrfClearance>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_whose_two_changes_both_lower_a_metric_is_non_monotone() {
        let m = |k, f, d| Metrics {
            static_stiffness: k,
            first_axial_f: f,
            k_dyn: d,
        };
        let base = m(1.0, 100.0, 1.0);
        let row = TornadoRow {
            parameter: "k_contact_screw",
            base_value: 1.0,
            // static rises both ways, the mode is monotone, k_dyn is unchanged
            minus: m(1.01, 99.0, 1.0),
            plus: m(1.02, 101.0, 1.0 + 1e-6),
        };
        assert_eq!(row.non_monotone(&base), vec!["static stiffness"]);
    }
}
