//! The harmonic-balance branches of the dynamic-stiffness study (docs/hb.md, issue 13): for each
//! clearance of that study the `frf` branch ([`crate::hb::prs::study`]) over its frequency range
//! with its amplitude and zero mean, the time-domain up and down sweeps
//! ([`crate::experiments::stiffness::sweep_ordered`]) over its frequencies, and what the report
//! derives from them: the frequency ranges where the branch has coexisting solutions
//! ([`coexisting`]) and which cycle-limit points of the time runs the branch covers.

use super::results::{Coexisting, FrfClearance, FrfStudy, StiffnessCurve, StiffnessStudy};
use super::settings::Settings;
use super::studies::with_design;
use crate::experiments::default_options;
use crate::experiments::stiffness::{self as st, StiffnessPoint, StiffnessSetup, SweepDirection};
use crate::hb::prs::FrfSetup;
use crate::model::Model;
use crate::params::Params;
use indicatif::ProgressBar;
use rayon::prelude::*;

/// Largest step in ln f of the report's shooting branches ([`Settings::frf_branches`]): the
/// branch's steps are mostly bounded by the non-smooth points across the play (1 to 4 % in f,
/// docs/hb.md), and a 163 Hz - 5 kHz branch at 0.02 mm (the default's model, measured with
/// `examples/shoot_branch.rs`) took 33 s with 0.05 and 35 s with 0.2; 0.05 keeps a smooth
/// resonance of 3.5 % damping at about two points in its half-power band.
pub const SHOOT_MAX_DLOG_F: f64 = 0.05;

/// The study frequencies at which the periodic orbits across a clearance are shot: those at or
/// above [`Settings::frf_quasi_static_share`] of the held screw's lowest ringing mode under the
/// peak force (the study's amplitude, zero mean), with that frequency (Hz).
fn shot_frequencies(
    model: &Model,
    s: &Settings,
    freqs: &[f64],
) -> crate::error::Result<(Vec<f64>, f64)> {
    let ts = crate::linear::timescales::held(model, s.amplitude)?;
    let f_qs = s.frf_quasi_static_share / ts.lowest_period_s;
    let f_qs = if f_qs.is_finite() { f_qs } else { 0.0 };
    Ok((freqs.iter().copied().filter(|&f| f >= f_qs).collect(), f_qs))
}

/// The frequency ranges in which the branch through the frequencies `f` (Hz, in arclength
/// order) passes more than once: the ranges between folds where solutions coexist, each with the
/// number of solutions the branch has inside it (the most over the range). The branch is taken
/// as the polyline through its points: a frequency strictly between two breakpoints is covered
/// by every segment that spans it, so a branch that only rises covers each frequency once and
/// gives no range; one fold pair (an S) gives the range between the two folds with three.
pub fn coexisting(f: &[f64]) -> Vec<Coexisting> {
    coexisting_over(&[f])
}

/// [`coexisting`] over a branch in pieces (the polyline of each piece, none joined to the next:
/// [`crate::hb::prs::Frf::pieces`]).
pub fn coexisting_over(pieces: &[&[f64]]) -> Vec<Coexisting> {
    let segments: Vec<(f64, f64)> = pieces
        .iter()
        .flat_map(|f| f.windows(2))
        .filter(|w| w[0].is_finite() && w[1].is_finite() && w[0] != w[1])
        .map(|w| (w[0].min(w[1]), w[0].max(w[1])))
        .collect();
    let mut cuts: Vec<f64> = segments.iter().flat_map(|&(a, b)| [a, b]).collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut out: Vec<Coexisting> = Vec::new();
    for w in cuts.windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        let count = segments
            .iter()
            .filter(|&&(a, b)| a < mid && mid < b)
            .count();
        if count < 2 {
            continue;
        }
        match out.last_mut() {
            Some(r) if r.f_hi == w[0] => {
                r.f_hi = w[1];
                r.solutions = r.solutions.max(count);
            }
            _ => out.push(Coexisting {
                f_lo: w[0],
                f_hi: w[1],
                solutions: count,
            }),
        }
    }
    out
}

/// The entry of a part that these settings leave out.
fn not_run<T>(what: &str) -> std::result::Result<T, String> {
    Err(format!("not run in these settings ({what})"))
}

/// One sweep of `model` in direction `dir`, or why it stopped (the sweep is sequential: a
/// failed point ends it).
fn sweep(
    model: &Model,
    freqs: &[f64],
    setup: &StiffnessSetup,
    dir: SweepDirection,
    pb: &ProgressBar,
    ran: Option<&StiffnessCurve>,
) -> std::result::Result<Vec<StiffnessPoint>, String> {
    st::sweep_ordered_from(
        model,
        freqs,
        setup,
        &default_options(model),
        dir,
        Some(pb),
        &|f| ran.and_then(|c| run_from_rest(c, setup, f)),
    )
    .map_err(|e| e.to_string().replace('\n', " "))
}

/// The run of the stiffness curve `c` at frequency `f` (Hz) with its final state, where `c`
/// ran it with `setup`: a sweep's first run (from the static equilibrium of the same model)
/// would repeat it.
fn run_from_rest<'c>(
    c: &'c StiffnessCurve,
    setup: &StiffnessSetup,
    f: f64,
) -> Option<st::RunFromRest<'c>> {
    if c.setup != *setup {
        return None;
    }
    let p = c.points.iter().find(|q| q.f == f)?;
    let (_, y) = c.final_states.iter().find(|(g, _)| *g == f)?;
    Some((p, y.as_slice()))
}

/// The frequencies (Hz) at which the time runs of one clearance (the independent points and
/// both sweeps) reached the cycle limit, ascending, without repeats, each with whether the
/// branch covers it: a solution there (within 1e-9 relative), or two consecutive points of one
/// piece of the branch on either side of it (`pieces`: the frequencies of each piece).
fn cycle_limit_covered(time_points: &[&[StiffnessPoint]], pieces: &[&[f64]]) -> Vec<(f64, bool)> {
    let mut fs: Vec<f64> = time_points
        .iter()
        .flat_map(|pts| pts.iter().filter(|q| !q.converged).map(|q| q.f))
        .collect();
    fs.sort_by(f64::total_cmp);
    fs.dedup();
    let covered = |f: f64| {
        pieces.iter().any(|p| {
            p.iter().any(|&g| (g - f).abs() <= 1e-9 * f)
                || p.windows(2)
                    .any(|w| w[0].min(w[1]) < f && f < w[0].max(w[1]))
        })
    };
    fs.into_iter().map(|f| (f, covered(f))).collect()
}

/// The branches and sweeps of every clearance of the dynamic-stiffness study `stiffness`, at
/// its frequencies `freqs` (Hz): the clearances run side by side, each clearance's branch and
/// its two sweeps too.
pub fn study(
    p: &Params,
    s: &Settings,
    freqs: &[f64],
    stiffness: &StiffnessStudy,
    pb: &ProgressBar,
) -> FrfStudy {
    let f_lo = freqs.iter().copied().fold(f64::INFINITY, f64::min);
    let f_hi = freqs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let setup = FrfSetup {
        amplitude_n: s.amplitude,
        mean_n: s.stiffness_mean,
        f_lo,
        f_hi,
        harmonics: s.frf_harmonics,
        stability: true,
        max_dlog_f: s.frf_max_dlog_f,
        max_points: Some(s.frf_max_points),
        ..FrfSetup::default()
    };
    let mut study = FrfStudy {
        amplitude: s.amplitude,
        mean_load: 0.0,
        f_lo,
        f_hi,
        max_points: s.frf_max_points,
        max_dlog_f: s.frf_max_dlog_f,
        harmonics: s.frf_harmonics,
        clearances: Vec::new(),
        branches_run: s.frf_max_points > 0,
        sweeps_run: s.hysteresis_sweeps,
        shooting_branches: s.frf_branches,
    };
    if freqs.len() < 2 || f_lo.is_nan() || f_hi.is_nan() || f_lo >= f_hi {
        return study;
    }
    pb.set_message("harmonic balance and sweeps");
    study.clearances = s
        .designs()
        .into_par_iter()
        .map(|(b, pre)| {
            let q = match with_design(p, b, pre) {
                Ok(q) => q,
                Err(e) => {
                    let why = e.to_string();
                    return FrfClearance {
                        clearance: b,
                        preload: pre,
                        branch: Err(why.clone()),
                        coexisting: Vec::new(),
                        up: Err(why.clone()),
                        down: Err(why),
                        cycle_limit: Vec::new(),
                    };
                }
            };
            let model = Model::new(&q, 0);
            // The stiffness study's final states of this design, the orbits' starts.
            let curve = stiffness
                .curves
                .iter()
                .find(|c| c.clearance == b && c.preload == pre);
            let ran: &[(f64, Vec<f64>)] = curve.map_or(&[], |c| &c.final_states);
            let base = StiffnessSetup {
                amplitude_n: s.amplitude,
                mean_n: s.stiffness_mean,
                ..Default::default()
            };
            let sweeps = || {
                if !s.hysteresis_sweeps {
                    return (
                        not_run("hysteresis_sweeps = false"),
                        not_run("hysteresis_sweeps = false"),
                    );
                }
                match st::with_physics_bounds(&model, &base) {
                    Ok(su) => rayon::join(
                        || sweep(&model, freqs, &su, SweepDirection::Up, pb, curve),
                        || sweep(&model, freqs, &su, SweepDirection::Down, pb, curve),
                    ),
                    Err(e) => (Err(e.to_string()), Err(e.to_string())),
                }
            };
            let branch = || {
                if s.frf_max_points == 0 {
                    return not_run("frf_max_points = 0");
                }
                // Across a clearance a branch costs 45 to 100 s per clearance on the default
                // (shooting, docs/hb.md): by default the orbits at the study's own frequencies
                // instead, the branch with `frf_branches`.
                let r = crate::hb::prs::HeldScrew::new(&model, &setup).and_then(|h| {
                    if h.crosses_gap {
                        shot_frequencies(&model, s, freqs).map(|(shot, f_qs)| {
                            let lo = shot.iter().copied().fold(f64::INFINITY, f64::min);
                            // The continuation branch from the lowest shot frequency, with the
                            // orbits at the shot frequencies as its solutions `at`; where it
                            // finds no start there, the orbits alone, saying so.
                            let traced = (s.frf_branches && lo.is_finite()).then(|| {
                                crate::hb::vibro::branch(
                                    &h,
                                    &FrfSetup {
                                        f_lo: lo,
                                        at: shot.clone(),
                                        max_dlog_f: SHOOT_MAX_DLOG_F,
                                        max_points: None,
                                        ..setup.clone()
                                    },
                                )
                            });
                            let mut r = match traced {
                                Some(Ok(r)) => r,
                                Some(Err(e)) => {
                                    let mut r = crate::hb::vibro::at_frequencies_from(&h, &shot, ran);
                                    r.reason = Some(format!(
                                        "no branch ({e}); {}",
                                        r.reason.unwrap_or_default()
                                    ));
                                    r
                                }
                                None => crate::hb::vibro::at_frequencies_from(&h, &shot, ran),
                            };
                            if shot.len() < freqs.len() {
                                let qs = format!(
                                    "below {f_qs:.0} Hz ({} of the lowest ringing mode, quasi-static) the time-domain points only",
                                    s.frf_quasi_static_share
                                );
                                r.reason = Some(match r.reason {
                                    Some(why) => format!("{why}; {qs}"),
                                    None => qs,
                                });
                            }
                            r
                        })
                    } else {
                        crate::hb::prs::study(&q, &setup)
                    }
                });
                super::studies::tick(pb, "harmonic balance");
                r.map_err(|e| e.to_string())
            };
            let (branch, (up, down)) = rayon::join(branch, sweeps);
            // The frequencies of each piece of the branch, then each solution at a given
            // frequency as a piece of its own: a single point adds no segment to the coexisting
            // ranges and covers its own frequency.
            let piece_f: Vec<Vec<f64>> = branch
                .as_ref()
                .map(|r| {
                    r.pieces()
                        .iter()
                        .map(|p| p.iter().map(|q| q.f).collect())
                        .chain(r.at.iter().map(|q| vec![q.f]))
                        .collect()
                })
                .unwrap_or_default();
            let pieces: Vec<&[f64]> = piece_f.iter().map(Vec::as_slice).collect();
            let independent: &[StiffnessPoint] = stiffness
                .curves
                .iter()
                .find(|c| c.clearance == b && c.preload == pre)
                .map_or(&[], |c| &c.points);
            let empty: &[StiffnessPoint] = &[];
            let cycle_limit = cycle_limit_covered(
                &[
                    independent,
                    up.as_deref().unwrap_or(empty),
                    down.as_deref().unwrap_or(empty),
                ],
                &pieces,
            );
            FrfClearance {
                clearance: b,
                preload: pre,
                coexisting: coexisting_over(&pieces),
                branch,
                up,
                down,
                cycle_limit,
            }
        })
        .collect();
    study
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(f: f64, converged: bool) -> StiffnessPoint {
        StiffnessPoint {
            f,
            k: 1.0,
            k_elastic: 1.0,
            k_pp: 1.0,
            phase: 0.0,
            converged,
            cycles: 1,
            steps: 1,
        }
    }

    #[test]
    fn cycle_limit_points_are_covered_inside_the_branch_only() {
        let a = [point(10.0, true), point(100.0, false), point(1000.0, false)];
        let b = [point(100.0, false), point(20.0, false)];
        let c = cycle_limit_covered(&[&a, &b], &[&[10.0, 50.0, 30.0, 150.0]]);
        assert_eq!(c, vec![(20.0, true), (100.0, true), (1000.0, false)]);
        assert_eq!(
            cycle_limit_covered(&[&a], &[]),
            vec![(100.0, false), (1000.0, false)]
        );
        // A frequency between two pieces (a gap of the branch) is not covered; one at a
        // solution is.
        let c = cycle_limit_covered(&[&a], &[&[10.0, 50.0], &[150.0, 1000.0]]);
        assert_eq!(c, vec![(100.0, false), (1000.0, true)]);
    }
}
