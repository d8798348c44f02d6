//! Experiment 4 of the paper: dynamic stiffness under harmonic axial forcing with the screw
//! held. Each frequency is integrated cycle by cycle to periodic steady state (first-harmonic
//! amplitude changing less than `tol` between consecutive cycles); the first harmonic comes from
//! a projection over the last whole cycle sampled uniformly through the dense output. Where the
//! load cycle crosses no clearance and the free transient decays slowly, chord steps with the
//! linear one-period map ([`crate::linear::monodromy`]) move the run to its periodic state
//! between pairs of cycles, and a verification rejects an unstable one (docs/model.md A33).

use crate::error::Result;
use crate::model::drive::{Drive, Force, Speed};
use crate::model::{Driven, Model};
use crate::params::Params;
use crate::solver::{dopri5, Control, Options, Stats};
use crate::statics;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Settings of a sweep point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessSetup {
    /// Force amplitude F0 (N).
    pub amplitude_n: f64,
    /// Mean force (N).
    pub mean_n: f64,
    /// Relative change of the first-harmonic amplitude that counts as steady: between two
    /// cycles, or across a gap its spread over the last W cycle-to-cycle changes, W one ringing
    /// decay time in cycles (`duration::settle_window`, docs/model.md A39).
    pub tol: f64,
    /// Cycles integrated at least before convergence is tested.
    pub min_cycles: usize,
    /// Cycle limit; reached limits are reported, not hidden. Used as given when
    /// `ringing_s` is `None`.
    pub max_cycles: usize,
    /// Ringing decay time of the held-screw operating point (s); when given, each point's cycle
    /// limit follows from it ([`super::duration::stiffness_cycles`]) instead of `max_cycles`.
    pub ringing_s: Option<f64>,
    /// Samples per cycle for the projection.
    pub samples_per_cycle: usize,
    /// Whether chord steps with the linear one-period map ([`crate::linear::monodromy`]) jump
    /// the run toward its periodic state between pairs of cycles (docs/model.md A33); off,
    /// the free transient decays at its own rate.
    pub chord: bool,
    /// Whether a point across a gap, where its transient outlasts
    /// [`EXTRAPOLATION_MIN_WINDOW`] cycles, is moved toward its periodic state by minimal
    /// polynomial extrapolation of its cycle-start states (docs/model.md A51); off, the
    /// transient decays at its own rate.
    pub extrapolate: bool,
}

impl Default for StiffnessSetup {
    fn default() -> Self {
        StiffnessSetup {
            amplitude_n: 16_000.0,
            mean_n: 0.0,
            tol: 1e-3,
            min_cycles: 2,
            max_cycles: 400,
            ringing_s: None,
            samples_per_cycle: 256,
            chord: true,
            extrapolate: true,
        }
    }
}

/// One frequency point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StiffnessPoint {
    /// Frequency (Hz).
    pub f: f64,
    /// F0 / |X1| (N/m), X1 the first harmonic of the deformation x over the last cycle (at a
    /// cycle limit on a response of P periods, over its last P cycles: docs/model.md A69).
    pub k: f64,
    /// F0 / |X1_el| (N/m) from the elastic deformation (no gap traverse).
    pub k_elastic: f64,
    /// Peak-to-peak stiffness (F_max - F_min) / (x_max - x_min) over the last cycle, or the
    /// last P cycles as `k` (N/m).
    pub k_pp: f64,
    /// arg(X1 / F1) (rad), negative for a lag.
    pub phase: f64,
    /// Whether the periodic steady state was reached within the cycle limit.
    pub converged: bool,
    /// Cycles integrated.
    pub cycles: usize,
    /// Accepted integrator steps.
    pub steps: usize,
}

/// A sweep point that either ran or failed; a failed point keeps its frequency and the
/// solver's message so a report can mark it instead of dropping or inventing it.
#[derive(Debug, Clone, PartialEq)]
pub enum PointOutcome {
    /// The point ran (converged or at the cycle limit).
    Done(StiffnessPoint),
    /// The solver failed at frequency `f` (Hz) with `reason`.
    Failed {
        /// Frequency (Hz).
        f: f64,
        /// The solver's one-line message (time, state, hint).
        reason: String,
    },
}

/// First-harmonic phasor (2/M) sum x_j exp(-i w t_j) of `x` sampled uniformly over one cycle.
pub fn first_harmonic(x: &[f64]) -> Complex64 {
    let m = x.len() as f64;
    x.iter()
        .enumerate()
        .map(|(j, &v)| Complex64::from_polar(v, -2.0 * PI * j as f64 / m))
        .sum::<Complex64>()
        * (2.0 / m)
}

/// Longest repetition period (cycles) that [`repetition_period`] looks for.
pub const MAX_REPETITION_PERIODS: usize = 8;

/// The smallest P in 1 ..= [`MAX_REPETITION_PERIODS`] with which the latest 2P of the
/// per-cycle first harmonics `x1` repeat: |x1[i] - x1[i - P]| <= `tol` times the largest |x1|
/// among them for each of the latest P cycles; `None` where none does (or too few cycles ran).
/// A response of P periods (a subharmonic one, docs/model.md A69) has a first harmonic that
/// differs from cycle to cycle but repeats after P of them.
pub fn repetition_period(x1: &[Complex64], tol: f64) -> Option<usize> {
    let n = x1.len();
    (1..=MAX_REPETITION_PERIODS)
        .take_while(|&p| 2 * p <= n)
        .find(|&p| {
            let last = &x1[n - 2 * p..];
            let size = last.iter().map(|v| v.norm()).fold(0.0, f64::max);
            (0..p).all(|i| (last[p + i] - last[i]).norm() <= tol * size)
        })
}

/// One plain cycle of a time run (or several, [`CycleRecord::over`]): the first harmonics of
/// the deformation and of its elastic part, and the deformation's extremes (m).
#[derive(Debug, Clone, Copy)]
struct CycleRecord {
    x1: Complex64,
    xe1: Complex64,
    max: f64,
    min: f64,
}

/// The plain cycles of a time run since its state last jumped (a chord step, an extrapolation,
/// or a fallback from one), for the convergence test, and where among them the repetition test
/// at a cycle limit starts (after the verification's nudge, which moves the state too).
#[derive(Debug, Default)]
struct RunCycles {
    records: Vec<CycleRecord>,
    repeat_from: usize,
}

impl RunCycles {
    /// A cycle of the same run.
    fn push(&mut self, r: CycleRecord) {
        self.records.push(r);
    }

    /// The run starts again from the cycle `r` (its state was moved, or moved back).
    fn restart(&mut self, r: CycleRecord) {
        self.records.clear();
        self.records.push(r);
        self.repeat_from = 0;
    }

    /// The state was nudged: the cycles before it stay for the convergence test but not for
    /// the repetition test.
    fn nudged(&mut self) {
        self.repeat_from = self.records.len();
    }

    /// The spread (max - min) of the first-harmonic amplitudes of the latest `window` + 1
    /// cycles (m), NaN until there are that many.
    fn spread(&self, window: usize) -> f64 {
        let n = self.records.len();
        if n <= window {
            return f64::NAN;
        }
        let (lo, hi) = self.records[n - window - 1..]
            .iter()
            .map(|r| r.x1.norm())
            .fold((f64::MAX, f64::MIN), |(lo, hi), a| (lo.min(a), hi.max(a)));
        hi - lo
    }

    /// The last P cycles as one where the cycles since the nudge repeat after P > 1 of them
    /// ([`repetition_period`] within `tol`).
    fn repeating(&self, tol: f64) -> Option<CycleRecord> {
        let since = &self.records[self.repeat_from..];
        let x1s: Vec<Complex64> = since.iter().map(|r| r.x1).collect();
        let p = repetition_period(&x1s, tol).filter(|&p| p > 1)?;
        Some(CycleRecord::over(&since[since.len() - p..]))
    }
}

impl CycleRecord {
    /// The consecutive cycles `window` as one: the first harmonics at the forcing frequency
    /// over all of them (the mean of theirs, each cycle projected at the same forcing phase)
    /// and their extremes.
    fn over(window: &[CycleRecord]) -> CycleRecord {
        let n = window.len() as f64;
        CycleRecord {
            x1: window.iter().map(|r| r.x1).sum::<Complex64>() / n,
            xe1: window.iter().map(|r| r.xe1).sum::<Complex64>() / n,
            max: window.iter().map(|r| r.max).fold(f64::MIN, f64::max),
            min: window.iter().map(|r| r.min).fold(f64::MAX, f64::min),
        }
    }
}

/// Chord steps are taken only where the slowest free transient keeps more than this share of
/// itself over one period: below it the time run converges about as fast on its own.
pub const CHORD_MIN_MULTIPLIER: f64 = 0.5;

/// Cycles run without chord steps after a chord run has converged, to confirm that the periodic
/// state it found holds on its own (a stable one), before the point counts as converged.
pub const VERIFY_CYCLES: usize = 6;

/// Growth of the mean cycle residual from the first to the second half of the verification
/// cycles that marks the periodic state found by chord steps as unstable: a multiplier above
/// about 1.05 (1.05^3 = 1.16). A stable state's nudge decays or, for a lightly damped mode,
/// stays (multiplier at most 1); the nudge is far above the integrator's noise. A 2-fold bound
/// let a weakly unstable state of the press with 10 um play (elastic network, 158 Hz) pass.
pub const VERIFY_GROWTH: f64 = 1.15;

/// Relative nudge of the state off the periodic state found by chord steps, (y - y_eq) times
/// this, at the start of its verification: far above the integrator's noise, far below the
/// amplitude (the reported cycle is the one before the nudge).
pub const VERIFY_NUDGE: f64 = 1e-3;

/// RMS of (a - b) weighted per state by `w` (1 / atol): the size of a cycle residual in units of
/// the integrator's tolerances.
fn weighted_rms(a: &[f64], b: &[f64], w: &[f64]) -> f64 {
    let s: f64 = a
        .iter()
        .zip(b)
        .zip(w)
        .map(|((x, y), wi)| ((x - y) * wi).powi(2))
        .sum();
    (s / a.len() as f64).sqrt()
}

/// Coefficients k of the minimal polynomial extrapolation across a gap (A51): from k + 2
/// consecutive cycle-start states (k + 1 cycles), the k + 1 weights that cancel the k slowest
/// components of the transient. 4 removes the nut mode's pair and two more (the bristles'
/// slow relaxation, multipliers up to 0.99 a period on the robot screw). Measured on the robot
/// screw's 0.5 - 2 kHz points: with 2 or fewer the 1 kHz point stayed at its cycle limit, with 3
/// or fewer the 500 Hz one stopped where the plain run does, and 8 was ill conditioned
/// (docs/performance.md).
pub const EXTRAPOLATION_DIFFERENCES: usize = 4;
/// Extrapolations tried per point at most (kept or not); after them the plain run settles on
/// its own. One that does not bring the run closer to a periodic state (the cycle residual
/// two cycles after it is not smaller than before it) is undone, and the next is tried
/// k + 1 cycles later from the run's own state, where the transient is closer to linear.
pub const MAX_EXTRAPOLATIONS: usize = 6;
/// Cycle residual (weighted RMS of y(T) - y(0) in units of the integrator's absolute
/// tolerances) below which a point is no longer extrapolated: the run is then periodic to
/// about ten times the integrator's own accuracy, and the settling window decides the rest.
pub const EXTRAPOLATION_STOP_RESIDUAL: f64 = 10.0;
/// Largest multiplier of the transient, estimated by the extrapolation's own polynomial (its
/// roots), toward whose fixed point a run is still extrapolated. An unstable orbit is a fixed
/// point of the period map too, and the extrapolation would find it: across 0.01 mm at
/// 4036 Hz (the default, uniform sharing, 16 kN) it put the run on the orbit whose multiplier
/// is 1.36, and the verification of A33 passed it. The margin above 1 admits the estimates of
/// the slow bristle multipliers (0.99 a period on the robot screw) from a nonlinear run.
pub const EXTRAPOLATION_MAX_MULTIPLIER: f64 = 1.02;
/// Settling windows (`duration::settle_window`, in cycles) from which a point across a gap is
/// extrapolated: below, the transient decays within a couple of cycles on its own.
pub const EXTRAPOLATION_MIN_WINDOW: usize = 3;

/// The cycle-start states of a point's run since its state last jumped, the latest
/// [`EXTRAPOLATION_DIFFERENCES`] + 2 of them: what [`mpe`] works on. Nothing is kept when the
/// point is not extrapolated (`on` false); the buffers are reused once full.
struct CycleStarts {
    on: bool,
    states: Vec<Vec<f64>>,
}

impl CycleStarts {
    const LEN: usize = EXTRAPOLATION_DIFFERENCES + 2;

    fn new(on: bool, y: &[f64]) -> CycleStarts {
        let mut c = CycleStarts {
            on,
            states: Vec::with_capacity(if on { Self::LEN } else { 0 }),
        };
        c.restart(y);
        c
    }

    /// Starts again from `y` (after a jump or a fallback).
    fn restart(&mut self, y: &[f64]) {
        self.states.clear();
        self.push(y);
    }

    /// The state `y` at the start of the next cycle; the oldest drops out once full.
    fn push(&mut self, y: &[f64]) {
        if !self.on {
            return;
        }
        if self.states.len() == Self::LEN {
            let mut oldest = self.states.remove(0);
            oldest.copy_from_slice(y);
            self.states.push(oldest);
        } else {
            self.states.push(y.to_vec());
        }
    }

    /// Whether there are enough states to extrapolate from.
    fn full(&self) -> bool {
        self.on && self.states.len() == Self::LEN
    }
}

/// Minimal polynomial extrapolation (Cabay and Jackson 1976; for periodic steady states
/// Skelboe 1980) of the cycle-start states `x` = x_0 .. x_{k+1} toward the fixed point of the
/// period map: with the differences u_j = x_{j+1} - x_j weighted by `w` (1 / atol), the c
/// minimising |sum_{j<k} c_j u_j + u_k| give g = (c, 1) / sum (c, 1), and the estimate is
/// sum_j g_j x_{j+1}. Exact for an affine map whose transient has at most k components.
/// `None` when the polynomial sum_j g_j z^j has a root of modulus at or above
/// [`EXTRAPOLATION_MAX_MULTIPLIER`] (the run is not contracting toward that fixed point), when
/// the weights degenerate (sum near 0) or the estimate is not finite.
fn mpe(x: &[Vec<f64>], w: &[f64]) -> Option<Vec<f64>> {
    let k = x.len().checked_sub(2)?;
    let n = w.len();
    let u: Vec<Vec<f64>> = x
        .windows(2)
        .map(|p| {
            p[1].iter()
                .zip(&p[0])
                .zip(w)
                .map(|((a, b), wi)| (a - b) * wi)
                .collect()
        })
        .collect();
    let a = nalgebra::DMatrix::from_fn(n, k, |i, j| u[j][i]);
    let b = nalgebra::DVector::from_fn(n, |i, _| -u[k][i]);
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    let c = svd.solve(&b, 1e-10 * smax).ok()?;
    // The roots of sum_j g_j z^j estimate the transient's multipliers: extrapolate only toward
    // a state the run is contracting to (an unstable orbit is a fixed point too).
    if k > 0 {
        let companion = nalgebra::DMatrix::from_fn(k, k, |i, j| {
            if i == 0 {
                -c[k - 1 - j]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let largest = companion
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        if largest.is_nan() || largest >= EXTRAPOLATION_MAX_MULTIPLIER {
            return None;
        }
    }
    let mut g: Vec<f64> = c.iter().copied().chain([1.0]).collect();
    let sum: f64 = g.iter().sum();
    if !sum.is_finite() || sum.abs() < 1e-8 {
        return None;
    }
    g.iter_mut().for_each(|v| *v /= sum);
    let mut out = vec![0.0; n];
    for (gj, xj) in g.iter().zip(&x[1..]) {
        for (o, v) in out.iter_mut().zip(xj) {
            *o += gj * v;
        }
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// Changes below this share of the convergence tolerance count as noise in the verification's
/// growth test.
pub const VERIFY_FLOOR: f64 = 1e-3;

/// Whether the load cycle traverses a clearance: a force that reverses (|F_m| < F0) on an
/// assembly with play. The nut then flies across the gap and impacts every half cycle, a
/// vibro-impact response that the linear one-period map does not describe and that may have
/// several coexisting periodic states; chord steps are not used there (A33).
pub fn crosses_gap(model: &Model, setup: &StiffnessSetup) -> bool {
    model.params.inputs.clearance > 0.0 && setup.mean_n.abs() < setup.amplitude_n
}

/// Whether the linear model about the mean force holds over the whole load cycle, so that a
/// point may start on its linear periodic response instead of at rest: the set of loaded flanks
/// does not change over the cycle. That is the case when the force |F_m| +- F0 stays below the
/// Hertz lift-off 2^(3/2) P of an interference preload P (every flank loaded), or above it
/// (only the flanks on the load side; for a clearance, P = 0, a load that never reverses).
/// Elsewhere (a load crossing lift-off or a gap) the run starts at rest.
pub fn linear_start_holds(model: &Model, setup: &StiffnessSetup) -> bool {
    let (mean, amp) = (setup.mean_n.abs(), setup.amplitude_n);
    let lift_off = 2f64.powf(1.5) * model.params.inputs.preload;
    // The loaded set of flanks stays the same if the force never crosses the lift-off (0 for a
    // clearance): entirely below it (both flanks of a preload loaded), or entirely above it.
    (lift_off > 0.0 && mean + amp < lift_off) || mean - amp > lift_off
}

/// Runs one frequency point `f_hz` (Hz) from the static equilibrium under the mean force, or
/// from the linear periodic response about it where that holds ([`linear_start_holds`]).
pub fn point(
    model: &Model,
    f_hz: f64,
    setup: &StiffnessSetup,
    opts: &Options,
) -> Result<StiffnessPoint> {
    point_from(model, f_hz, setup, opts, None).map(|(p, _)| p)
}

/// As [`point`], started from `start` (a state at forcing phase 0, for example the final state
/// of the previous point of a sweep) when given; also returns the run's final state (at a
/// whole number of periods, so at phase 0 again).
pub fn point_from(
    model: &Model,
    f_hz: f64,
    setup: &StiffnessSetup,
    opts: &Options,
    start: Option<&[f64]>,
) -> Result<(StiffnessPoint, Vec<f64>)> {
    let eq = statics::solve(model, setup.mean_n, 0.0)?;
    let drive = Drive {
        speed: Speed::Held,
        force: Force {
            mean: setup.mean_n,
            amplitude: setup.amplitude_n,
            freq_hz: f_hz,
        },
    };
    let sys = Driven { model, drive };
    let period = 1.0 / f_hz;
    let m = setup.samples_per_cycle;
    let mut y = start.map_or_else(|| eq.y.clone(), <[f64]>::to_vec);
    let linear_start = start.is_none() && linear_start_holds(model, setup);
    let chord_allowed = setup.chord && !crosses_gap(model, setup);
    // The linearisation is needed only by the linear start and the chord steps; a point
    // across a gap uses neither.
    let lin = (linear_start || chord_allowed)
        .then(|| crate::linear::jacobian::linearise(model, &eq.y, 0.0, [setup.mean_n, 0.0]));
    if let (true, Some(lin)) = (linear_start, &lin) {
        // Start on the linear periodic response, y = y_eq + F0 Im(X) at t = 0, so that only
        // the nonlinear remainder of the transient has to decay (see `linear_start_holds`).
        let x = crate::linear::transfer::state_response(lin, crate::linear::IN_FORCE, f_hz);
        for (yi, xi) in y.iter_mut().zip(&x) {
            *yi += setup.amplitude_n * xi.im;
        }
    }
    // Chord steps toward the periodic state (A33): on while they shrink the cycle residual.
    let mut chord = match (&lin, chord_allowed) {
        (Some(lin), true) => crate::linear::monodromy::CycleStep::new(lin, period)
            .ok()
            .filter(|c| c.slowest_multiplier > CHORD_MIN_MULTIPLIER),
        _ => None,
    };
    // Verification after a chord run: the cycle that passed and the cycle residuals since the
    // nudge.
    struct Verify {
        last: CycleRecord,
        residuals: Vec<f64>,
    }
    let mut verify: Option<Verify> = None;
    let weights: Vec<f64> = opts.atol.iter().map(|a| 1.0 / a).collect();
    // The state before the latest chord step, its cycle residual and its cycle.
    struct Trial {
        fallback: Vec<f64>,
        residual: f64,
        record: CycleRecord,
    }
    let mut trial: Option<Trial> = None;
    let mut y_start = y.clone();
    let mut jumped = false;
    let mut chord_used = false;
    let mut x = vec![0.0; m];
    let mut x_el = vec![0.0; m];
    let mut scratch = vec![0.0; model.dim()];
    let mut stats = Stats::default();
    // The time run's own cycles since its state last jumped: the convergence test looks at
    // the latest `window` changes of their first-harmonic amplitudes.
    let mut run = RunCycles::default();
    // Without chord steps (a load cycle across a gap) the transient decays at its own rate
    // and may beat or wander: the first harmonic must hold over one ringing decay time
    // (`duration::settle_window`). With them, the chord step removes the linear transient
    // and the verification below guards the rest, so two cycles suffice.
    let window = match (setup.ringing_s, chord_allowed) {
        (Some(t), false) => super::duration::settle_window(f_hz, t),
        _ => 1,
    };
    // Across a gap, where the transient outlasts a few cycles, extrapolation toward the
    // periodic state instead of chord steps (A51).
    let mut starts = CycleStarts::new(
        setup.extrapolate && !chord_allowed && window >= EXTRAPOLATION_MIN_WINDOW,
        &y,
    );
    let mut extrapolations = 0usize;
    let mut last = None;
    let mut converged = false;
    let mut cycles = 0;
    let mut opts = opts.clone();
    opts.h_max = opts.h_max.min(period / 8.0);
    let mut h_next = None;
    let max_cycles = match setup.ringing_s {
        Some(t) => super::duration::stiffness_cycles(f_hz, t, setup.min_cycles),
        None => setup.max_cycles,
    };
    while cycles < max_cycles {
        let t0 = cycles as f64 * period;
        let mut next = 0usize;
        opts.h_init = h_next;
        let mut h_last = None;
        let s = dopri5::integrate(&sys, t0, &mut y, t0 + period, &opts, |sv| {
            while next < m {
                let tt = t0 + next as f64 * period / m as f64;
                if tt > sv.t1 {
                    break;
                }
                sv.interpolate_all(tt, &mut scratch);
                let src = drive.at(tt);
                x[next] = model.deformation(&scratch, &src);
                x_el[next] = model.elastic_deformation(&scratch, &src);
                next += 1;
            }
            h_last = Some(sv.t1 - sv.t0);
            Control::Continue
        });
        let s = match (s, trial.take()) {
            (Ok(s), t) => {
                trial = t;
                s
            }
            (Err(_), Some(t)) => {
                // The chord step led somewhere the integrator cannot follow: drop it and
                // resume the time run from its own state.
                y.copy_from_slice(&t.fallback);
                y_start.copy_from_slice(&y);
                run.restart(t.record);
                chord = None;
                starts.restart(&y);
                jumped = false;
                h_next = None;
                cycles += 1;
                continue;
            }
            (Err(e), None) => return Err(e.into()),
        };
        h_next = h_last;
        starts.push(&y);
        stats.steps += s.steps;
        stats.rejected += s.rejected;
        stats.rhs_evals += s.rhs_evals;
        cycles += 1;
        let x1 = first_harmonic(&x);
        let amp = x1.norm();
        let xe1 = first_harmonic(&x_el);
        let (max, min) = x
            .iter()
            .fold((f64::MIN, f64::MAX), |(a, b), &v| (a.max(v), b.min(v)));
        let record = CycleRecord { x1, xe1, max, min };
        last = Some(record);
        // The latest `window` + 1 cycles of the time run itself (no chord step between them)
        // must agree: a chord step only ever changes where the next run of cycles starts.
        run.push(record);
        let change = run.spread(window);
        if jumped {
            jumped = false;
            run.restart(record);
            y_start.copy_from_slice(&y);
            continue;
        }
        let res = weighted_rms(&y, &y_start, &weights);
        if let Some(trial) = trial.take() {
            if res >= trial.residual {
                // The step did not bring the run closer to a periodic state (the linear map no
                // longer describes what is left, or it left the basin of the run's own state):
                // resume from where the time run itself had got to, without chord steps.
                y.copy_from_slice(&trial.fallback);
                run.restart(trial.record);
                chord = None;
                starts.restart(&y);
                y_start.copy_from_slice(&y);
                continue;
            }
            // Kept: from here on the run's state owes something to a chord step.
            chord_used = true;
        }
        if let Some(v) = verify.as_mut() {
            // A periodic state reached by chord steps must also hold without them. The state
            // was nudged off it when the verification began; stable, the nudge decays (or, for
            // a lightly damped mode, stays); unstable (a flip or fold of a vibro-impact
            // branch), the cycle residual grows again.
            v.residuals.push(res);
            if v.residuals.len() >= VERIFY_CYCLES {
                let h = VERIFY_CYCLES / 2;
                let early = v.residuals[..h].iter().sum::<f64>() / h as f64;
                let late = v.residuals[VERIFY_CYCLES - h..].iter().sum::<f64>() / h as f64;
                if late > VERIFY_GROWTH * early {
                    verify = None;
                } else {
                    // Report the cycle that passed, before the nudge.
                    let v = verify.take().expect("verification under way");
                    last = Some(v.last);
                    converged = true;
                    break;
                }
            }
        } else if cycles >= setup.min_cycles && change <= setup.tol * amp {
            if chord_used {
                for (yi, ye) in y.iter_mut().zip(&eq.y) {
                    *yi += VERIFY_NUDGE * (*yi - ye);
                }
                verify = Some(Verify {
                    last: last.expect("a cycle ran"),
                    residuals: Vec::with_capacity(VERIFY_CYCLES),
                });
                chord = None;
                y_start.copy_from_slice(&y);
                run.nudged();
                continue;
            } else {
                converged = true;
                break;
            }
        }
        if let Some(step) = &chord {
            let r: Vec<f64> = y.iter().zip(&y_start).map(|(a, b)| a - b).collect();
            trial = Some(Trial {
                fallback: y.clone(),
                residual: res,
                record,
            });
            let d = step.correction(&r);
            for ((yi, y0), di) in y.iter_mut().zip(&y_start).zip(&d) {
                *yi = y0 + di;
            }
            jumped = true;
        } else if starts.full()
            && verify.is_none()
            && extrapolations < MAX_EXTRAPOLATIONS
            && res > EXTRAPOLATION_STOP_RESIDUAL
        {
            if let Some(target) = mpe(&starts.states, &weights) {
                trial = Some(Trial {
                    fallback: y.clone(),
                    residual: res,
                    record,
                });
                y.copy_from_slice(&target);
                jumped = true;
                extrapolations += 1;
            }
            starts.restart(&y);
        }
        y_start.copy_from_slice(&y);
    }
    let mut out = last.expect("at least one cycle");
    if !converged {
        // At the cycle limit on a response of P > 1 periods the last cycle is one of P
        // different ones: the first harmonic at the forcing frequency over the whole response
        // is the mean of its P cycles' (A69), the extremes those of the P cycles.
        if let Some(r) = run.repeating(setup.tol) {
            out = r;
        }
    }
    let CycleRecord {
        x1,
        xe1,
        max: xmax,
        min: xmin,
    } = out;
    // F1 of F0 sin(w t) under the same projection is -i F0.
    let f1 = Complex64::new(0.0, -setup.amplitude_n);
    Ok((
        StiffnessPoint {
            f: f_hz,
            k: setup.amplitude_n / x1.norm(),
            k_elastic: setup.amplitude_n / xe1.norm(),
            k_pp: 2.0 * setup.amplitude_n / (xmax - xmin),
            phase: (x1 / f1).arg(),
            converged,
            cycles,
            steps: stats.steps,
        },
        y,
    ))
}

/// Order of a hysteresis sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepDirection {
    /// Ascending frequencies.
    Up,
    /// Descending frequencies.
    Down,
}

/// A sweep in frequency order (`dir`), each point started from the previous point's final
/// state, so that the run stays on the periodic solution it is on while that one exists and
/// jumps where it ends (a fold): the hysteresis of coexisting solutions. Sequential by nature.
pub fn sweep_ordered(
    model: &Model,
    freqs: &[f64],
    setup: &StiffnessSetup,
    opts: &Options,
    dir: SweepDirection,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Vec<StiffnessPoint>> {
    sweep_ordered_from(model, freqs, setup, opts, dir, progress, &|_| None)
}

/// A point run from the static equilibrium with its final state (at forcing phase 0): what
/// [`point_from`] returns without a start.
pub type RunFromRest<'a> = (&'a StiffnessPoint, &'a [f64]);

/// [`sweep_ordered`] whose first point (the lowest frequency up, the highest down) is
/// `from_rest(f)` at that frequency f where it gives one: a run from the static equilibrium of
/// the same model, setup and options (the independent point of a stiffness study at f). A
/// sweep starts there from rest too, so its own run would repeat it bit for bit (issue 27 item
/// 3). A run whose frequency is not f is not used.
pub fn sweep_ordered_from<'r>(
    model: &Model,
    freqs: &[f64],
    setup: &StiffnessSetup,
    opts: &Options,
    dir: SweepDirection,
    progress: Option<&indicatif::ProgressBar>,
    from_rest: &dyn Fn(f64) -> Option<RunFromRest<'r>>,
) -> Result<Vec<StiffnessPoint>> {
    let mut fs = freqs.to_vec();
    fs.sort_by(f64::total_cmp);
    if dir == SweepDirection::Down {
        fs.reverse();
    }
    let mut state: Option<Vec<f64>> = None;
    let mut out = Vec::with_capacity(fs.len());
    for f in fs {
        let first = state.is_none().then(|| from_rest(f)).flatten();
        let (p, y) = match first {
            Some((p, y)) if p.f == f => (*p, y.to_vec()),
            _ => point_from(model, f, setup, opts, state.as_deref())?,
        };
        state = Some(y);
        out.push(p);
        if let Some(pb) = progress {
            pb.inc(1);
        }
    }
    Ok(out)
}

/// A sweep over frequencies, evaluated in parallel; the result keeps the input order.
pub fn sweep(
    model: &Model,
    freqs: &[f64],
    setup: &StiffnessSetup,
    opts: &Options,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Vec<StiffnessPoint>> {
    use rayon::prelude::*;
    freqs
        .par_iter()
        .map(|&f| {
            let r = point(model, f, setup, opts);
            if let Some(pb) = progress {
                pb.inc(1);
            }
            r
        })
        .collect()
}

/// A sweep that never stops at a failing point: each frequency's outcome, in input order.
pub fn sweep_marked(
    model: &Model,
    freqs: &[f64],
    setup: &StiffnessSetup,
    opts: &Options,
    progress: Option<&indicatif::ProgressBar>,
) -> Vec<PointOutcome> {
    sweep_marked_with_states(model, freqs, setup, opts, progress)
        .into_iter()
        .map(|(o, _)| o)
        .collect()
}

/// [`sweep_marked`] with each run's final state (at forcing phase 0; `None` where it failed):
/// the states from which `hb::vibro` shoots its orbits at the same frequencies, so that the
/// frequency-domain study does not repeat these runs (issue 27 item 3).
pub fn sweep_marked_with_states(
    model: &Model,
    freqs: &[f64],
    setup: &StiffnessSetup,
    opts: &Options,
    progress: Option<&indicatif::ProgressBar>,
) -> Vec<(PointOutcome, Option<Vec<f64>>)> {
    use rayon::prelude::*;
    freqs
        .par_iter()
        .map(|&f| {
            let r = match point_from(model, f, setup, opts, None) {
                Ok((p, y)) => (PointOutcome::Done(p), Some(y)),
                Err(e) => (
                    PointOutcome::Failed {
                        f,
                        reason: e.to_string(),
                    },
                    None,
                ),
            };
            if let Some(pb) = progress {
                pb.inc(1);
            }
            r
        })
        .collect()
}

/// Frequency of the stiffness maximum refined by a parabola through the three points around
/// it in log f (points sorted by frequency first, duplicates dropped); `None` when the maximum
/// sits at an end of the list.
pub fn refined_peak(points: &[StiffnessPoint]) -> Option<(f64, f64)> {
    let mut pts: Vec<&StiffnessPoint> = points.iter().filter(|p| p.k.is_finite()).collect();
    pts.sort_by(|a, b| a.f.total_cmp(&b.f));
    pts.dedup_by(|a, b| a.f == b.f);
    let (i, _) = pts
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.k.total_cmp(&b.1.k))?;
    if i == 0 || i + 1 >= pts.len() {
        return None;
    }
    let (x0, x1, x2) = (pts[i - 1].f.ln(), pts[i].f.ln(), pts[i + 1].f.ln());
    let (y0, y1, y2) = (pts[i - 1].k, pts[i].k, pts[i + 1].k);
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let a = (d12 - d01) / (x2 - x0);
    if a >= 0.0 {
        return Some((pts[i].f, y1));
    }
    let b = d01 - a * (x0 + x1);
    let xv = (-b / (2.0 * a)).clamp(x0, x2);
    let c = y1 - a * x1 * x1 - b * x1;
    Some((xv.exp(), a * xv * xv + b * xv + c))
}

/// `n` frequencies spaced logarithmically from `f_lo` to `f_hi` (Hz).
pub fn log_range(f_lo: f64, f_hi: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![f_hi];
    }
    (0..n)
        .map(|i| match i {
            0 => f_lo,
            _ if i == n - 1 => f_hi,
            _ => (f_lo.ln() + (f_hi / f_lo).ln() * i as f64 / (n - 1) as f64).exp(),
        })
        .collect()
}

/// A sweep with its headline numbers, taken over the converged points only: a cycle-limit
/// point is a last-cycle value of a motion without periodic steady state.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Every point, in the order of the frequencies given.
    pub points: Vec<StiffnessPoint>,
    /// Refined maximum (f in Hz, k in N/m) of the converged points; `None` at an end.
    pub peak: Option<(f64, f64)>,
    /// Largest k of the converged points (N/m); NaN when none converged.
    pub max_k: f64,
    /// Number of points that hit the cycle limit.
    pub unconverged: usize,
}

/// Ringing decay time (s) of the held screw under the peak force |F_m| + F0 of `setup`, where
/// every contact that the cycle loads is engaged: the time scale of a point's transient.
pub fn held_ringing(model: &Model, setup: &StiffnessSetup) -> Result<f64> {
    let peak = setup.mean_n.abs() + setup.amplitude_n;
    Ok(crate::linear::timescales::held(model, peak)?.ringing_s)
}

/// `setup` with its cycle limits from the physics ([`held_ringing`]) unless it already has them.
pub fn with_physics_bounds(model: &Model, setup: &StiffnessSetup) -> Result<StiffnessSetup> {
    Ok(StiffnessSetup {
        ringing_s: Some(match setup.ringing_s {
            Some(t) => t,
            None => held_ringing(model, setup)?,
        }),
        ..*setup
    })
}

/// The `stiffness` command: a sweep at `freqs` (Hz) on the model of `p` (error stream 0) with the
/// default integrator options; `fixed_cycles` replaces the physics-based cycle limit.
pub fn study(
    p: &Params,
    freqs: &[f64],
    setup: &StiffnessSetup,
    fixed_cycles: Option<usize>,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Sweep> {
    study_swept(p, freqs, setup, fixed_cycles, None, progress)
}

/// As [`study`]; with `sweep` the points run in that order, each from the previous one's final
/// state ([`sweep_ordered`]), and are listed in that order.
pub fn study_swept(
    p: &Params,
    freqs: &[f64],
    setup: &StiffnessSetup,
    fixed_cycles: Option<usize>,
    sweep_dir: Option<SweepDirection>,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Sweep> {
    Ok(summarise(study_points(
        p,
        freqs,
        setup,
        fixed_cycles,
        sweep_dir,
        progress,
    )?))
}

/// The points of [`study_swept`] alone. Without `sweep_dir` every point is independent of the
/// others (same model, same setup) and they come in the order of `freqs`, so a shard of the
/// frequency list computes exactly the points of the whole run ([`crate::robust::shard`]); a
/// swept run is sequential (each point starts from the previous one) and cannot be sharded.
pub fn study_points(
    p: &Params,
    freqs: &[f64],
    setup: &StiffnessSetup,
    fixed_cycles: Option<usize>,
    sweep_dir: Option<SweepDirection>,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Vec<StiffnessPoint>> {
    let model = Model::new(p, 0);
    let setup = &match fixed_cycles {
        Some(n) => StiffnessSetup {
            max_cycles: n,
            ringing_s: None,
            ..*setup
        },
        None => with_physics_bounds(&model, setup)?,
    };
    let opts = super::default_options(&model);
    match sweep_dir {
        None => sweep(&model, freqs, setup, &opts, progress),
        Some(d) => sweep_ordered(&model, freqs, setup, &opts, d, progress),
    }
}

/// The headline numbers of a sweep's `points` (peak and maximum over the converged points).
pub fn summarise(points: Vec<StiffnessPoint>) -> Sweep {
    let converged: Vec<StiffnessPoint> = points.iter().filter(|q| q.converged).copied().collect();
    Sweep {
        peak: refined_peak(&converged),
        max_k: converged.iter().map(|p| p.k).fold(f64::NAN, f64::max),
        unconverged: points.len() - converged.len(),
        points,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sequences whose repetition is known by construction: a constant one repeats after one
    /// cycle, an alternating one after two (and so, first, not after one), three phasors in
    /// turn after three; a change above the tolerance in the last cycle breaks the repetition,
    /// one below it does not; too few cycles say nothing.
    #[test]
    fn repetition_period_finds_the_smallest_period_of_the_last_cycles() {
        let c = |re: f64, im: f64| Complex64::new(re, im);
        let a = [c(1.0, 0.5), c(0.3, -0.2), c(-0.4, 0.9)];
        let seq = |p: usize, n: usize| (0..n).map(|i| a[i % p]).collect::<Vec<_>>();
        assert_eq!(repetition_period(&seq(1, 10), 1e-3), Some(1));
        assert_eq!(repetition_period(&seq(2, 10), 1e-3), Some(2));
        assert_eq!(repetition_period(&seq(3, 10), 1e-3), Some(3));
        assert_eq!(repetition_period(&seq(3, 5), 1e-3), None);
        // |a0| = 1.118 is the largest phasor: 2e-3 of it breaks the repetition at 1e-3, and
        // 5e-4 of it does not.
        let size = a[0].norm();
        let mut s = seq(2, 10);
        s[9] += 2e-3 * size;
        // Every period compares the last cycle with an unchanged one.
        assert_eq!(repetition_period(&s, 1e-3), None);
        let mut s = seq(2, 10);
        s[9] += 5e-4 * size;
        assert_eq!(repetition_period(&s, 1e-3), Some(2));
    }

    /// MPE on the iterates of an affine map x -> A x + b whose transient has k components
    /// (A of rank k: two rotating-decaying pairs in 5 states) recovers the fixed point
    /// (I - A)^-1 b, solved here by hand, to rounding; with fewer coefficients it does not.
    #[test]
    fn extrapolation_finds_the_fixed_point_of_an_affine_map() {
        // A = P diag(R(0.95, 0.3), R(0.9, 1.1), 0) P^-1 with R(r, t) a rotation by t scaled
        // by r, P unit lower triangular with 0.5 below the diagonal.
        use nalgebra::{Matrix5, Vector5};
        let mut d = Matrix5::<f64>::zeros();
        for (o, rho, t) in [(0usize, 0.95f64, 0.3f64), (2, 0.9, 1.1)] {
            d[(o, o)] = rho * t.cos();
            d[(o, o + 1)] = -rho * t.sin();
            d[(o + 1, o)] = rho * t.sin();
            d[(o + 1, o + 1)] = rho * t.cos();
        }
        let p = Matrix5::<f64>::from_fn(|i, j| match i.cmp(&j) {
            std::cmp::Ordering::Equal => 1.0,
            std::cmp::Ordering::Greater => 0.5,
            std::cmp::Ordering::Less => 0.0,
        });
        let a = p * d * p.try_inverse().expect("P is invertible");
        let b = Vector5::new(1.0, -2.0, 0.5, 3.0, -1.0);
        // The fixed point x* = A x* + b, by LU of I - A: the reference.
        let fixed = (Matrix5::identity() - a)
            .lu()
            .solve(&b)
            .expect("I - A is regular");
        let step = |x: &Vec<f64>| -> Vec<f64> {
            let v = a * Vector5::from_column_slice(x) + b;
            v.iter().copied().collect()
        };
        // From x_0 = b (one step from 0), so that the transient has no part along A's zero
        // mode: its minimal polynomial then has degree 4.
        let mut xs = vec![b.iter().copied().collect::<Vec<f64>>()];
        for _ in 0..EXTRAPOLATION_DIFFERENCES + 1 {
            let next = step(xs.last().unwrap());
            xs.push(next);
        }
        let w = vec![1.0; 5];
        let est = mpe(&xs, &w).expect("extrapolates");
        let err = est
            .iter()
            .zip(&fixed)
            .map(|(e, f)| (e - f).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-9, "MPE with k = 4 off by {err:e}");
        // Two coefficients cancel one pair only: far from the fixed point.
        let short = mpe(&xs[..4], &w).expect("extrapolates");
        let err2 = short
            .iter()
            .zip(&fixed)
            .map(|(e, f)| (e - f).abs())
            .fold(0.0, f64::max);
        assert!(err2 > 1e-3, "k = 2 should not cancel both pairs: {err2:e}");
        // A growing transient (the first pair scaled to 1.3 a step): its fixed point is
        // unstable, and the extrapolation refuses to jump there.
        let grow = a * 1.3 / 0.95;
        let mut ys = vec![b.iter().copied().collect::<Vec<f64>>()];
        for _ in 0..EXTRAPOLATION_DIFFERENCES + 1 {
            let v = grow * Vector5::from_column_slice(ys.last().unwrap()) + b;
            ys.push(v.iter().copied().collect());
        }
        assert!(
            mpe(&ys, &w).is_none(),
            "extrapolated toward an unstable fixed point"
        );
    }

    /// A sweep given the independent run of its first frequency from rest repeats the sweep
    /// that runs it, bit for bit, both ways (the review's hysteresis sweeps reuse the
    /// stiffness study's runs so), and takes that run (a copy marked k = -1 comes back as its
    /// first point); a run of another frequency is not taken (marked, it does not come back). The default
    /// assembly across its clearance, the report's setup.
    #[test]
    fn a_sweep_started_from_its_first_independent_run_is_the_sweep() {
        let p = crate::params::Params::default_set();
        let model = Model::new(&p, 0);
        let base = StiffnessSetup::default();
        let setup = with_physics_bounds(&model, &base).unwrap();
        let opts = crate::experiments::default_options(&model);
        let freqs = [300.0, 420.0];
        for (dir, first_f, other_f) in [
            (SweepDirection::Up, 300.0, 420.0),
            (SweepDirection::Down, 420.0, 300.0),
        ] {
            let plain = sweep_ordered(&model, &freqs, &setup, &opts, dir, None).unwrap();
            let from = |first: RunFromRest| {
                sweep_ordered_from(&model, &freqs, &setup, &opts, dir, None, &|_| Some(first))
                    .unwrap()
            };
            let (p0, y0) = point_from(&model, first_f, &setup, &opts, None).unwrap();
            assert_eq!(plain, from((&p0, &y0)), "{dir:?}");
            // The given run is the one taken: a marked copy comes back as the first point.
            let marked = StiffnessPoint { k: -1.0, ..p0 };
            let taken = from((&marked, &y0));
            assert_eq!(taken[0], marked, "{dir:?}");
            assert_eq!(taken[1..], plain[1..], "{dir:?}");
            // Another frequency's run is not the sweep's first: a sweep from it would start
            // off its own rest state.
            let (p1, y1) = point_from(&model, other_f, &setup, &opts, None).unwrap();
            let marked = StiffnessPoint { k: -1.0, ..p1 };
            let ignored = from((&marked, &y1));
            assert_eq!(plain, ignored, "{dir:?}");
        }
    }

    #[test]
    fn projection_recovers_amplitude_and_phase() {
        let m = 256;
        let (a, ph) = (3.0, -0.7);
        let x: Vec<f64> = (0..m)
            .map(|j| {
                a * (2.0 * PI * j as f64 / m as f64 + ph).sin()
                    + 0.5 * (6.0 * PI * j as f64 / m as f64).cos()
                    + 1.0
            })
            .collect();
        let x1 = first_harmonic(&x);
        let f1 = Complex64::new(0.0, -1.0);
        assert!((x1.norm() - a).abs() < 1e-12);
        assert!(((x1 / f1).arg() - ph).abs() < 1e-12);
    }
}
