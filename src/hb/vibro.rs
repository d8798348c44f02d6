//! The `frf` branch across a clearance: the held PRS whose load cycle crosses its play is a
//! vibro-impact system, and its periodic responses are found by shooting
//! ([`super::shooting`]) instead of harmonic balance (docs/hb.md, "Across a clearance"; A38).
//!
//! The branch starts from a converged time run at the range's lower end (the `stiffness`
//! point's final state, one Newton correction), is traced by pseudo-arclength continuation with
//! restarts past non-smooth points, and every orbit gives the outputs of `stiffness` (k,
//! k_elastic, k_pp, phase) from one more period sampled at [`super::prs::ORBIT_SAMPLES`]
//! phases and its Floquet multipliers from its monodromy. `harmonics` is 0 on these points:
//! the orbit is integrated, not truncated to a harmonic count; `h_converged` reports instead
//! whether the orbit's k changes by less than [`super::prs::H_TOL`] when the integrator's
//! tolerances are divided by 10 ([`DISCRETISATION_TOL_FACTOR`]).

use super::floquet;
use super::prs::{keep_to_range, orbit_point, Fold, Frf, FrfPoint, FrfSetup, HeldScrew, H_TOL};
use super::shooting::{self, Orbit, ShootSettings, TraceSettings};
use crate::error::{Error, Result};
use crate::experiments::{
    default_options,
    stiffness::{self, StiffnessSetup},
};
use crate::solver::Options;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// Tolerances of the discretisation check are the branch's divided by this.
pub const DISCRETISATION_TOL_FACTOR: f64 = 10.0;

/// Corrector tolerance of the shooting branch: the cycle residual at most this share of every
/// state's half range. The map is smooth on its frozen mesh, so Newton reaches it in a few
/// iterations; the outputs change by far less than the time runs' own spread (docs/hb.md).
pub const SHOOT_TOL: f64 = 1e-6;

/// Orbits of one branch at most: at least ln(f_hi / f_lo) / max_dlog_f are needed (311 for
/// 10 Hz - 5 kHz at 0.02), and the non-smooth points add about as many again (docs/hb.md).
pub const MAX_POINTS: usize = 4000;

/// Integrator options of the shooting orbits: the time runs' (`experiments::default_options`).
fn options(sys: &HeldScrew) -> Options {
    default_options(sys.model)
}

/// The `stiffness` setup of the time runs from which orbits are shot: the forcing of `sys`
/// with the time-domain points' physics bounds (its `ringing_s` is set), computed once per
/// analysis.
fn time_setup(sys: &HeldScrew) -> std::result::Result<StiffnessSetup, String> {
    let setup = StiffnessSetup {
        amplitude_n: sys.amplitude_n,
        mean_n: sys.mean_n,
        ..StiffnessSetup::default()
    };
    stiffness::with_physics_bounds(sys.model, &setup).map_err(|e| e.to_string())
}

/// The final state (at tau = 0) of the `stiffness` time run at `f_hz` from `y0` (from the
/// static equilibrium when `None`) with `setup` ([`time_setup`]): the run length, cycle limit
/// and convergence rule of the time-domain points.
fn time_run(
    sys: &HeldScrew,
    f_hz: f64,
    y0: Option<&[f64]>,
    opts: &Options,
    setup: &StiffnessSetup,
) -> std::result::Result<Vec<f64>, String> {
    let mut o = opts.clone();
    o.h_max = o.h_max.min(1.0 / f_hz / 8.0);
    stiffness::point_from(sys.model, f_hz, setup, &o, y0)
        .map(|(_, y)| y)
        .map_err(|e| e.to_string())
}

/// The start orbit at `f_hz`: the converged `stiffness` time run's final state, corrected by
/// Newton's method on the period map.
fn start(
    sys: &HeldScrew,
    f_hz: f64,
    opts: &Options,
    setup: &StiffnessSetup,
) -> std::result::Result<Orbit, String> {
    shoot_after_time_run(sys, f_hz, None, opts, setup)
}

/// Periods a time run is continued when Newton from its end fails: its slow bristle modes
/// (multipliers up to about 0.9) may not have settled where its first harmonic has. Each
/// further attempt continues twice as long as the one before ([`SETTLE_ATTEMPTS`]).
pub const SETTLE_PERIODS: usize = 40;

/// Attempts after the first, each after continuing the run (40, 80, 160 and 320 periods:
/// 600 in all), where a period is shorter than the held screw's ringing decay time (above
/// about 640 Hz on the default): there the response across the play wanders near its orbits
/// (the bristle states by about 1 % of their range a period while the deformation repeats to
/// 1e-5), and Newton converges from some of its states and not from others. Measured at 4036
/// Hz across 0.02 mm from the equilibrium: Newton failed after 40, 80 and 640 periods and
/// converged after 160 and 320, each time to k = 200.26 N/um (A38). Below, one attempt after
/// 40 periods, as the periods there are long and the runs settle. The attempts stop early where
/// the settled run repeats after several periods or after none ([`settled_response`]).
pub const SETTLE_ATTEMPTS: usize = 4;

/// Periods p of the settled run's repetition test ([`settled_response`]): its states at the
/// ends of the last this many periods are compared with its final state.
pub const SETTLED_MAX_PERIODS: usize = 8;

/// A settled run whose final state repeats the one p periods earlier (2 <= p <=
/// [`SETTLED_MAX_PERIODS`]) to this share of every state's scale, and the one a period earlier
/// not, has settled on a response of p periods, and settling further does not reach an orbit of
/// one period. Measured on issue 27's 16 mm screw across its 12 um play
/// (examples/configs/clearance_16mm.toml): responses of 3 periods at 23.6 and 308 Hz and of 5
/// at 68.8 Hz repeat to 5e-5 to 7.7e-4 after every further attempt up to 600 periods, while
/// the run that did reach an orbit of one period later (the default's 3257 Hz across 0.02 mm,
/// converged after 120 periods) came closest to a repetition at 4.6e-2 (after 2 periods,
/// 40 periods in): the threshold lies between the two, 6.5 times above the first.
pub const SUBHARMONIC_TOL: f64 = 5e-3;

/// A run settled for at least [`APERIODIC_AFTER_PERIODS`] whose final state repeats none of the
/// last [`SETTLED_MAX_PERIODS`] period ends to this share of every state's scale is not
/// periodic (of up to that many periods), and settling further is given up: the share that
/// the shooting branch's restarts use for the same decision ([`shooting::APERIODIC`]).
pub const APERIODIC_TOL: f64 = shooting::APERIODIC;

/// Periods of settling after which [`APERIODIC_TOL`] applies: the first two attempts (40 + 80),
/// over which a slow bristle mode of multiplier 0.9 per period (the slowest that
/// [`SETTLE_PERIODS`] is for) decays by 0.9^120 = 3e-6. Measured: on the default every run that
/// reached an orbit of one period had reached it by then (3257 Hz, after 120), and at 4036 and
/// 5000 Hz every run still 0.12 to 0.62 of its scales from any repetition after 120 periods
/// was no nearer after 600; on the 16 mm screw likewise from 29 to 1116 Hz.
pub const APERIODIC_AFTER_PERIODS: usize = 120;

/// What a settling run's final state says about the response ([`settled_response`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Settled {
    /// It repeats the state `periods` periods before (not the one a period before) to
    /// `distance` of the scales: a response of that many periods.
    Subharmonic { periods: usize, distance: f64 },
    /// Settled at least [`APERIODIC_AFTER_PERIODS`] and `distance` (the nearest repetition, of
    /// the scales) above [`APERIODIC_TOL`]: not periodic.
    Aperiodic { distance: f64 },
    /// Neither: Newton is tried from it (and settling may go on).
    Open,
}

/// The response of a run settled for `settled` periods, from its final state `y`, the states at
/// the ends of the periods before it (`ends[j]`, j + 1 periods before) and the state scales
/// `scale` (all state units; an empty `scale` says nothing: [`Settled::Open`]).
pub fn settled_response(y: &[f64], ends: &[Vec<f64>], scale: &[f64], settled: usize) -> Settled {
    if scale.len() != y.len() || ends.is_empty() {
        return Settled::Open;
    }
    let d: Vec<f64> = ends
        .iter()
        .map(|e| {
            let r: Vec<f64> = y.iter().zip(e).map(|(a, b)| a - b).collect();
            shooting::residual_norm(&r, scale)
        })
        .collect();
    if d[0] > SUBHARMONIC_TOL {
        if let Some(p) = (1..d.len()).find(|&j| d[j] <= SUBHARMONIC_TOL) {
            return Settled::Subharmonic {
                periods: p + 1,
                distance: d[p],
            };
        }
    }
    let nearest = d.iter().copied().fold(f64::INFINITY, f64::min);
    if settled >= APERIODIC_AFTER_PERIODS && nearest > APERIODIC_TOL {
        return Settled::Aperiodic { distance: nearest };
    }
    Settled::Open
}

/// Newton on the period map from the end of the `stiffness` time run at `f_hz` from `y0`, and,
/// where it fails, again after the run is continued by [`SETTLE_PERIODS`] periods, then twice
/// as many, up to [`SETTLE_ATTEMPTS`] times above the ringing frequency (once below); where
/// Newton fails from a settled state that repeats after several periods or, after
/// [`APERIODIC_AFTER_PERIODS`], after none ([`settled_response`]), the settling stops there.
fn shoot_after_time_run(
    sys: &HeldScrew,
    f_hz: f64,
    y0: Option<&[f64]>,
    opts: &Options,
    setup: &StiffnessSetup,
) -> std::result::Result<Orbit, String> {
    shoot_after(
        sys,
        f_hz,
        time_run(sys, f_hz, y0, opts, setup)?,
        opts,
        setup,
    )
}

/// [`shoot_after_time_run`] from `y`, the final state of that time run (run here or by the
/// `stiffness` study with the same model, setup and options).
fn shoot_after(
    sys: &HeldScrew,
    f_hz: f64,
    mut y: Vec<f64>,
    opts: &Options,
    setup: &StiffnessSetup,
) -> std::result::Result<Orbit, String> {
    let set = ShootSettings {
        tol: SHOOT_TOL,
        ..ShootSettings::default()
    };
    let omega = TAU * f_hz;
    let attempts = if setup.ringing_s.is_some_and(|t| f_hz * t >= 1.0) {
        SETTLE_ATTEMPTS
    } else {
        1
    };
    let mut errors = Vec::new();
    let (mut periods, mut continued) = (SETTLE_PERIODS, 0);
    let mut ends: Vec<Vec<f64>> = Vec::new();
    for attempt in 0..=attempts {
        let scale = match shooting::solve_or_scales(sys, omega, &y, opts, &set) {
            Ok(o) => return Ok(o),
            Err(e) if attempt == 0 => {
                errors.push(e.message);
                e.scale
            }
            Err(e) => {
                errors.push(format!("after {continued} more periods: {}", e.message));
                e.scale
            }
        };
        // Newton has been tried from the settled state (near a response of several periods
        // it may still find an orbit of one, unstable: measured at 308 and 3257 Hz on the
        // default); settling further is given up where the run has settled on another one.
        match settled_response(&y, &ends, &scale, continued) {
            Settled::Subharmonic {
                periods: p,
                distance,
            } => {
                errors.push(format!(
                    "the run repeats after {p} periods (to {distance:.1e} of the scales), not after one: a response of {p} periods"
                ));
                break;
            }
            Settled::Aperiodic { distance } => {
                errors.push(format!(
                    "the run returns after none of 1 to {SETTLED_MAX_PERIODS} periods (nearest {distance:.1e} of the scales): not periodic"
                ));
                break;
            }
            Settled::Open => {}
        }
        if attempt == attempts {
            break;
        }
        (y, ends) = shooting::settle_with_ends(sys, &y, omega, periods, opts, SETTLED_MAX_PERIODS)
            .map_err(|e| e.to_string())?;
        continued += periods;
        periods *= 2;
    }
    Err(errors.join("; "))
}

/// Every orbit at `f_hz` on the branch `orbits`: Newton from the nearer end of each pair of
/// consecutive orbits that brackets it (after a few settled periods where Newton from the
/// orbit itself fails), then the start rule's orbit (a converged time run from the static
/// equilibrium, then Newton): the stable response a time run settles on may belong to a
/// family the branch does not pass there (measured on the report's branch at 0.03 mm,
/// 1382 Hz: the branch's one solution unstable, the time run's stable orbit 0.7 % stiffer;
/// docs/hb.md). A solution within [`SAME_ORBIT_K`] in k of one found already is the same.
fn orbits_at(
    sys: &HeldScrew,
    orbits: &[Orbit],
    f_hz: f64,
    opts: &Options,
    setup: &StiffnessSetup,
) -> Vec<Orbit> {
    let omega = TAU * f_hz;
    let set = ShootSettings {
        tol: SHOOT_TOL,
        ..ShootSettings::default()
    };
    let mut found: Vec<(Orbit, f64)> = Vec::new();
    for w in orbits.windows(2) {
        if (w[0].omega - omega) * (w[1].omega - omega) > 0.0 {
            continue;
        }
        let near = if (w[0].omega - omega).abs() <= (w[1].omega - omega).abs() {
            &w[0]
        } else {
            &w[1]
        };
        let o = shooting::solve(sys, omega, &near.y0, opts, &set)
            .or_else(|_| shoot_after_time_run(sys, f_hz, Some(&near.y0), opts, setup));
        if let Ok(o) = o {
            add_if_new(sys, &mut found, o, opts);
        }
    }
    // The start rule: on the branch or not (a gap, beyond where it stopped, another family).
    if let Ok(o) = shoot_after_time_run(sys, f_hz, None, opts, setup) {
        add_if_new(sys, &mut found, o, opts);
    }
    found.into_iter().map(|(o, _)| o).collect()
}

/// Appends `o` with its k to `found` unless an orbit there has its k within [`SAME_ORBIT_K`]
/// (or its outputs cannot be evaluated).
fn add_if_new(sys: &HeldScrew, found: &mut Vec<(Orbit, f64)>, o: Orbit, opts: &Options) {
    let Ok(p) = orbit_point(sys, &o, opts) else {
        return;
    };
    if !found
        .iter()
        .any(|(_, k)| ((k - p.k) / p.k).abs() < SAME_ORBIT_K)
    {
        found.push((o, p.k));
    }
}

/// Two orbits at one frequency found from different starts (so on meshes chosen from different
/// periods) whose k differ by less than this share are the same: each is converged to
/// [`SHOOT_TOL`] of the scales on its own mesh, which moves k by up to about 1e-5, while distinct
/// coexisting solutions differ by 1e-3 and more (0.7 % at 1382 Hz, 0.03 mm).
pub const SAME_ORBIT_K: f64 = 1e-4;

/// The relative change of k at the orbit `o` when the integrator's tolerances are divided by
/// [`DISCRETISATION_TOL_FACTOR`] (Newton from the orbit on the tighter mesh).
fn discretisation_change(sys: &HeldScrew, o: &Orbit, k: f64, opts: &Options) -> Option<f64> {
    let mut tight = opts.clone();
    tight.rtol /= DISCRETISATION_TOL_FACTOR;
    tight
        .atol
        .iter_mut()
        .for_each(|a| *a /= DISCRETISATION_TOL_FACTOR);
    let set = ShootSettings {
        tol: SHOOT_TOL / DISCRETISATION_TOL_FACTOR,
        ..ShootSettings::default()
    };
    let o2 = shooting::solve(sys, o.omega, &o.y0, &tight, &set).ok()?;
    let p = orbit_point(sys, &o2, &tight).ok()?;
    Some(((p.k - k) / k).abs())
}

/// Perturbation of the time run that checks an unstable mark: this share of every state's
/// scale (its half range over the period, at least its typical size) along the dominant
/// direction of the monodromy. Far above the level at which an adaptive run from a frozen-mesh
/// orbit repeats it (1e-4 to 3e-4 of the scales, docs/hb.md), small against the orbit.
pub const CHECK_PERTURBATION: f64 = 1e-3;

/// Periods of the checking run at least and at most; within these it runs until the linearised
/// growth mu^P would reach 100.
pub const CHECK_PERIODS: (usize, usize) = (20, 200);

/// The stability of every point of `points` (on `orbits`, in parallel), stable marks as well
/// as unstable ones, from the variational equation integrated under error control (A37,
/// [`confirmed_stability`]): the frozen mesh's monodromy, which the corrector needs anyway, can
/// put a contact's damping ramp into its differences on a stage that lands inside the ramp, in
/// either direction (measured: the same orbit at 1000 Hz, 0.03 mm, 1.27 on one mesh and 0.62 on
/// another, docs/hb.md), so it marks nothing. Where the variational equation gives a multiplier
/// above 1, a time run from the orbit perturbed along the monodromy's dominant direction must
/// leave it ([`run_leaves`]): across the play the variational equation through a contact's
/// damping switch is not the derivative of the map for a finite disturbance (a contact grazing
/// at the orbit), and the issue's own test of an unstable mark is that a time run started on it
/// diverges. Where the run stays, the point is stable by that run, `max_multiplier` stays the
/// variational one and the run's growth factor per period is `perturbation_growth` (A38).
/// Where the monodromy cannot be integrated (or a point has no outputs) `stable` stays `None`.
fn confirm_stability(sys: &HeldScrew, orbits: &[Orbit], points: &mut [FrfPoint], opts: &Options) {
    let marks: Vec<(Option<bool>, f64, Option<f64>)> = orbits
        .par_iter()
        .zip(points.par_iter())
        .map(|(o, p)| {
            if !p.k.is_finite() {
                return (None, f64::NAN, None);
            }
            let mut op = opts.clone();
            op.h_max = op.h_max.min(TAU / o.omega / 8.0);
            let Some((m, s)) = confirmed_stability(sys, &o.y0, o.omega, &op) else {
                return (None, f64::NAN, None);
            };
            if s.stable {
                return (Some(true), s.max_multiplier, None);
            }
            match run_leaves(sys, o, &m, s.max_multiplier, &op) {
                Some(RunCheck::Leaves) | None => (Some(false), s.max_multiplier, None),
                Some(RunCheck::Stays { growth }) => (Some(true), s.max_multiplier, Some(growth)),
            }
        })
        .collect();
    for (p, (stable, max, growth)) in points.iter_mut().zip(marks) {
        p.stable = stable;
        p.max_multiplier = max;
        p.perturbation_growth = growth;
    }
}

/// The monodromy of the periodic solution from `y0` at `omega` (rad/s) by the variational
/// equation integrated under error control ([`floquet::integrated_monodromy`], `opts` in time
/// units), and its stability (no neutral modes: across the play none of the multipliers belongs
/// to a zero mode, docs/hb.md); `None` where the integration fails or the monodromy or its
/// largest multiplier is not finite. Generic, so that it is checked against systems with a known
/// monodromy (tests/suite/hb_oscillator.rs).
pub fn confirmed_stability<S: super::Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    opts: &Options,
) -> Option<(faer::Mat<f64>, floquet::Stability)> {
    let m = floquet::integrated_monodromy(sys, y0, omega, opts).ok()?;
    let n = m.nrows();
    if !(0..n).all(|r| (0..n).all(|c| m[(r, c)].is_finite())) {
        return None;
    }
    let s = floquet::classify(m.eigenvalues().ok()?, 0);
    s.max_multiplier.is_finite().then_some((m, s))
}

/// What the checking run of an unstable mark did.
#[derive(Debug, Clone, Copy, PartialEq)]
enum RunCheck {
    /// Its distance from the orbit grew to the threshold (or the integrator could not follow it).
    Leaves,
    /// It stayed: `growth` is (d_P / d_0)^(1/P), its distance's factor per period.
    Stays { growth: f64 },
}

/// The run from `orbit` perturbed by [`CHECK_PERTURBATION`] along the dominant direction of
/// `monodromy` (power iteration on the scaled matrix; for a complex pair a vector of its plane),
/// over P periods, P the periods in which the linearised growth `max_multiplier`^P reaches 100
/// (within [`CHECK_PERIODS`]); it leaves when its largest scaled distance from the orbit at
/// phase 0 reaches min(10, max_multiplier^(P/2)) times the perturbation, or when its distance
/// after the P periods is not below the perturbation (so a staying run's growth is below 1). `None` where the
/// orbit's period cannot be integrated or the direction is not finite.
fn run_leaves(
    sys: &HeldScrew,
    orbit: &Orbit,
    monodromy: &faer::Mat<f64>,
    max_multiplier: f64,
    opts: &Options,
) -> Option<RunCheck> {
    let n = sys.model.dim();
    let rf = shooting::reference(sys, &orbit.y0, orbit.omega, opts).ok()?;
    let scale = shooting::scales_of(sys, &rf);
    let mut v = vec![1.0; n];
    for _ in 0..60 {
        let w: Vec<f64> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| monodromy[(i, j)] * scale[j] / scale[i] * v[j])
                    .sum::<f64>()
            })
            .collect();
        let norm = w.iter().fold(0.0, |a: f64, x| a.max(x.abs()));
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        v = w.iter().map(|x| x / norm).collect();
    }
    let (p_min, p_max) = CHECK_PERIODS;
    let periods = if max_multiplier > 1.0 {
        ((100f64).ln() / max_multiplier.ln())
            .ceil()
            .clamp(p_min as f64, p_max as f64) as usize
    } else {
        p_max
    };
    let threshold = CHECK_PERTURBATION * max_multiplier.powf(0.5 * periods as f64).min(10.0);
    let mut y: Vec<f64> = (0..n)
        .map(|i| orbit.y0[i] + CHECK_PERTURBATION * scale[i] * v[i])
        .collect();
    let mut d = CHECK_PERTURBATION;
    for _ in 0..periods {
        let Ok(next) = shooting::settle(sys, &y, orbit.omega, 1, opts) else {
            return Some(RunCheck::Leaves);
        };
        y = next;
        let diff: Vec<f64> = y.iter().zip(&orbit.y0).map(|(a, b)| a - b).collect();
        d = shooting::residual_norm(&diff, &scale);
        if d.is_nan() || d >= threshold {
            return Some(RunCheck::Leaves);
        }
    }
    // It stays where its distance ends below the perturbation it started from.
    if d >= CHECK_PERTURBATION {
        return Some(RunCheck::Leaves);
    }
    Some(RunCheck::Stays {
        growth: (d / CHECK_PERTURBATION).powf(1.0 / periods as f64),
    })
}

/// The orbit at `f_hz` (Hz) by the start rule (a converged `stiffness` time run from the static
/// equilibrium, then Newton on the period map) and its point, with an unstable mark confirmed
/// as on the branch: for checks against time runs.
pub fn orbit_at(sys: &HeldScrew, f_hz: f64) -> Result<(Orbit, FrfPoint)> {
    let opts = options(sys);
    let setup = time_setup(sys).map_err(|e| Error::bad("--at", e))?;
    let o = start(sys, f_hz, &opts, &setup).map_err(|e| Error::bad("--at", e))?;
    let mut p = [orbit_point(sys, &o, &opts)?];
    confirm_stability(sys, std::slice::from_ref(&o), &mut p, &opts);
    Ok((o, p[0]))
}

/// The outputs of the orbits (in parallel, in order) and, with `stability`, their confirmed
/// stability ([`confirm_stability`]); an orbit whose extra period fails to integrate gives NaN
/// outputs (JSON null, and the branch is cut there, `prs::keep_to_range`). Without `stability`
/// the points say nothing about it: `stable` null, NaN multiplier.
fn points_of(sys: &HeldScrew, orbits: &[Orbit], opts: &Options, stability: bool) -> Vec<FrfPoint> {
    let mut points: Vec<FrfPoint> = orbits
        .par_iter()
        .map(|o| {
            orbit_point(sys, o, opts).unwrap_or(FrfPoint {
                f: o.omega / TAU,
                k: f64::NAN,
                k_elastic: f64::NAN,
                k_pp: f64::NAN,
                phase: f64::NAN,
                stable: None,
                max_multiplier: f64::NAN,
                perturbation_growth: None,
                harmonics: 0,
            })
        })
        .collect();
    if stability {
        confirm_stability(sys, orbits, &mut points, opts);
    }
    points
}

/// The largest [`discretisation_change`] at the first and the last of `orbits` (`points` their
/// outputs); infinite where it could not be measured, 0 without orbits.
fn discretisation_check(
    sys: &HeldScrew,
    orbits: &[Orbit],
    points: &[FrfPoint],
    opts: &Options,
) -> f64 {
    let Some(last) = orbits.len().checked_sub(1) else {
        return 0.0;
    };
    [0, last]
        .par_iter()
        .map(|&i| {
            discretisation_change(sys, &orbits[i], points[i].k, opts).unwrap_or(f64::INFINITY)
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold(0.0, f64::max)
}

/// The orbits at the frequencies `freqs` (Hz) alone, each by the start rule (a converged time
/// run from the static equilibrium, then Newton), in parallel, with their confirmed stability:
/// no continuation, so no folds. Across a clearance a branch costs about a minute (docs/hb.md), so by default the
/// report's frequency-domain study takes these. `points` in frequency order; `converged` when
/// every frequency has an orbit, else `reason` names those without one (no orbit of one period,
/// as above the nut resonance where the time runs reach their cycle limit).
pub fn at_frequencies(sys: &HeldScrew, freqs: &[f64]) -> Frf {
    at_frequencies_from(sys, freqs, &[])
}

/// [`at_frequencies`] with the final states of `stiffness` time runs already made at some of
/// the frequencies (Hz, state at forcing phase 0) on the same model and forcing, from the
/// static equilibrium with the time-domain points' setup and options (`review`'s stiffness
/// study): there Newton starts from that state instead of repeating the run (issue 27 item 3;
/// the run is deterministic, so the orbits are the same).
pub fn at_frequencies_from(sys: &HeldScrew, freqs: &[f64], ran: &[(f64, Vec<f64>)]) -> Frf {
    let opts = options(sys);
    let setup = time_setup(sys);
    let found: Vec<Option<Orbit>> = freqs
        .par_iter()
        .map(|&f| {
            let setup = setup.as_ref().ok()?;
            match ran.iter().find(|(fr, _)| (fr - f).abs() <= 1e-9 * f) {
                Some((_, y)) => shoot_after(sys, f, y.clone(), &opts, setup).ok(),
                None => shoot_after_time_run(sys, f, None, &opts, setup).ok(),
            }
        })
        .collect();
    // In frequency order; an orbit after a frequency without one does not continue the one
    // before.
    let mut order: Vec<usize> = (0..freqs.len()).collect();
    order.sort_by(|&a, &b| freqs[a].total_cmp(&freqs[b]));
    let mut orbits: Vec<Orbit> = Vec::new();
    let mut breaks = Vec::new();
    let mut missing_f: Vec<f64> = Vec::new();
    let mut gap = false;
    for i in order {
        match &found[i] {
            Some(o) => {
                if gap && !orbits.is_empty() {
                    breaks.push(orbits.len());
                }
                gap = false;
                orbits.push(o.clone());
            }
            None => {
                gap = true;
                missing_f.push(freqs[i]);
            }
        }
    }
    let missing: Vec<String> = missing_f.iter().map(|f| format!("{f:.0}")).collect();
    let points = points_of(sys, &orbits, &opts, true);
    let h_change = discretisation_check(sys, &orbits, &points, &opts);
    let note = "periodic orbits by shooting at the given frequencies (no continuation: `rollerscrew frf` traces the branch)";
    Frf {
        points,
        at: Vec::new(),
        folds: Vec::new(),
        h_converged: h_change <= H_TOL,
        h_change,
        harmonics: 0,
        converged: missing.is_empty(),
        reason: Some(if missing.is_empty() {
            note.to_string()
        } else {
            format!(
                "{note}; no orbit of one period at {} Hz",
                missing.join(", ")
            )
        }),
        breaks,
        gaps: missing_f.iter().map(|&f| (f, f)).collect(),
        continuation: false,
    }
}

/// The `frf` branch of the held screw `sys` (whose load cycle crosses its play) for `setup`.
pub fn branch(sys: &HeldScrew, setup: &FrfSetup) -> Result<Frf> {
    let opts = options(sys);
    let runs = time_setup(sys).map_err(|e| Error::bad("--freqs", e))?;
    let start = start(sys, setup.f_lo, &opts, &runs).map_err(|e| {
        Error::bad(
            "--freqs",
            format!(
                "no periodic orbit at LO = {} Hz by shooting from a time run: {e}",
                setup.f_lo
            ),
        )
    })?;
    let set = TraceSettings {
        tol: SHOOT_TOL,
        max_dlog_f: setup.max_dlog_f,
        max_points: setup.max_points.unwrap_or(MAX_POINTS).min(MAX_POINTS),
        ..TraceSettings::default()
    };
    // Restarts past non-smooth points from a converged time run, as the time-domain sweep.
    let restart = |y: &[f64], w: f64| time_run(sys, w / TAU, Some(y), &opts, &runs);
    let t0 = std::time::Instant::now();
    let br = shooting::trace(sys, start, TAU * setup.f_hi, &opts, &set, &restart);
    let t_trace = t0.elapsed();
    let points = points_of(sys, &br.orbits, &opts, setup.stability);
    let folds = br
        .folds
        .iter()
        .map(|&i| Fold {
            f: points[i].f,
            k: points[i].k,
        })
        .collect();
    // Each listed frequency on its own, in parallel, in order.
    let at_orbits: Vec<Orbit> = setup
        .at
        .par_iter()
        .map(|&f| orbits_at(sys, &br.orbits, f, &opts, &runs))
        .collect::<Vec<_>>()
        .into_iter()
        .flatten()
        .collect();
    let at = points_of(sys, &at_orbits, &opts, setup.stability);
    let h_change = discretisation_check(sys, &br.orbits, &points, &opts);
    if std::env::var_os("ROLLERSCREW_TIMINGS").is_some() {
        eprintln!(
            "frf across a clearance: {} orbits, {} restarts, trace {:.1?} ({} maps with copies, {} single periods), total {:.1?}",
            br.orbits.len(),
            br.restarts.len(),
            t_trace,
            br.work.0,
            br.work.1,
            t0.elapsed()
        );
    }
    let mut reason = br.reason;
    if !br.gaps.is_empty() {
        let gaps: Vec<String> = br
            .gaps
            .iter()
            .map(|(a, b)| format!("{a:.1}-{b:.1} Hz"))
            .collect();
        let note = format!(
            "no orbit of one period between {} (restarts stepped over)",
            gaps.join(", ")
        );
        reason = Some(reason.map_or(note.clone(), |r| format!("{r}; {note}")));
    }
    let mut r = Frf {
        points,
        at,
        folds,
        h_converged: h_change <= H_TOL,
        h_change,
        harmonics: 0,
        converged: br.converged,
        reason,
        breaks: br.restarts.clone(),
        gaps: br.gaps.clone(),
        continuation: true,
    };
    keep_to_range(&mut r, setup.f_lo, setup.f_hi);
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::params::{Inputs, Params};

    /// The states of a sequence s_n at n = N - 1, ..., N - 8 as `ends` for the final state s_N.
    fn ends_of(s: impl Fn(i64) -> Vec<f64>, n: i64) -> (Vec<f64>, Vec<Vec<f64>>) {
        (s(n), (1..=8).map(|j| s(n - j)).collect())
    }

    /// The settled run's classification on sequences whose repetition is known by construction:
    /// a rotation by a third of a turn repeats after 3 periods, exactly or to a perturbation
    /// below the tolerance, and not where the perturbation exceeds it; a steady state repeats
    /// after one (Newton's case); a drift repeats after none, which counts only after the
    /// aperiodic rule's settling time; a missing scale says nothing.
    #[test]
    fn a_settled_run_is_told_subharmonic_aperiodic_or_open() {
        let scale = vec![1.0, 1.0];
        let third = |eps: f64| {
            move |n: i64| {
                let a = TAU * n as f64 / 3.0;
                // A drift of eps a period breaks a repetition after p periods by p eps.
                vec![a.cos() + eps * n as f64, a.sin()]
            }
        };
        let (y, ends) = ends_of(third(0.0), 40);
        match settled_response(&y, &ends, &scale, 40) {
            Settled::Subharmonic { periods, distance } => {
                assert_eq!(periods, 3);
                assert!(distance < 1e-12, "{distance}");
            }
            other => panic!("{other:?}"),
        }
        // 3 eps = 0.6 tol repeats; 3 eps = 1.5 tol does not (nor 6 eps), and the nearest
        // return (1.5 tol after 3 periods) is inside the aperiodic share: the run stays open.
        let (y, ends) = ends_of(third(0.2 * SUBHARMONIC_TOL), 40);
        assert!(matches!(
            settled_response(&y, &ends, &scale, 40),
            Settled::Subharmonic { periods: 3, .. }
        ));
        let (y, ends) = ends_of(third(0.5 * SUBHARMONIC_TOL), 120);
        assert_eq!(settled_response(&y, &ends, &scale, 120), Settled::Open);
        // A steady state (one period's change below the tolerance): Newton's case.
        let steady = |n: i64| vec![1.0 + 1e-4 * 0.5f64.powi(n as i32), 0.5];
        let (y, ends) = ends_of(steady, 40);
        assert_eq!(settled_response(&y, &ends, &scale, 40), Settled::Open);
        // A drift of 0.3 scales a period: nearest return 0.3 after one period.
        let drift = |n: i64| vec![0.3 * n as f64, 0.0];
        let (y, ends) = ends_of(drift, 120);
        match settled_response(&y, &ends, &scale, APERIODIC_AFTER_PERIODS) {
            Settled::Aperiodic { distance } => assert!((distance - 0.3).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        assert_eq!(
            settled_response(&y, &ends, &scale, APERIODIC_AFTER_PERIODS - 1),
            Settled::Open
        );
        assert_eq!(settled_response(&y, &ends, &[], 600), Settled::Open);
    }

    /// The run check of an unstable mark on the PRS across 0.02 mm: at 559.66 Hz (an orbit the
    /// variational equation marks unstable, 1.86) the perturbed run leaves; at 500 Hz (stable,
    /// about 0.6) the same check, told the orbit were unstable with 1.5, finds that the run
    /// stays and that its distance shrinks per period: a false mark would be caught.
    #[test]
    fn the_run_check_tells_a_leaving_orbit_from_a_staying_one() {
        let p = Params::resolve(Inputs {
            clearance: 2e-5,
            ..Inputs::default()
        })
        .expect("valid");
        let m = Model::new(&p, 0);
        let sys = HeldScrew::new(&m, &FrfSetup::default()).expect("held");
        let opts = options(&sys);
        for (f, unstable) in [(559.66, true), (500.0, false)] {
            let o = start(&sys, f, &opts, &time_setup(&sys).expect("setup")).expect("orbit");
            let mut op = opts.clone();
            op.h_max = op.h_max.min(1.0 / f / 8.0);
            let mono = floquet::integrated_monodromy(&sys, &o.y0, o.omega, &op).expect("monodromy");
            let s = floquet::classify(mono.eigenvalues().expect("eig"), 0);
            assert_eq!(!s.stable, unstable, "{f} Hz: {}", s.max_multiplier);
            let told = if unstable { s.max_multiplier } else { 1.5 };
            let check = run_leaves(&sys, &o, &mono, told, &op).expect("check");
            match (unstable, check) {
                (true, RunCheck::Leaves) => {}
                (false, RunCheck::Stays { growth }) => assert!(growth < 1.0, "{growth}"),
                other => panic!("{f} Hz: {other:?}"),
            }
        }
    }
}
