//! Chord steps toward the periodic state of a stiffness point (docs/model.md A33): checked
//! against the second method they replace, the plain time run integrated for thousands of
//! cycles, and against the case they must not claim (an unstable periodic state).

use crate::common::agreement::agrees;
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::experiments::{default_options, stiffness as st};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};

fn point(p: &Params, f: f64, setup: &st::StiffnessSetup) -> st::StiffnessPoint {
    point_on(&Model::new(p, 0), f, setup)
}

fn point_on(model: &Model, f: f64, setup: &st::StiffnessSetup) -> st::StiffnessPoint {
    st::point(model, f, setup, &default_options(model)).expect("point runs")
}

/// The plain time run, `cycles` cycles with no convergence stop: its last cycle is the
/// reference periodic state once the free transient has decayed by exp(-cycles zeta w T).
fn long_run(model: &Model, f: f64, mean: f64, amp: f64, cycles: usize) -> st::StiffnessPoint {
    point_on(
        model,
        f,
        &st::StiffnessSetup {
            amplitude_n: amp,
            mean_n: mean,
            tol: 0.0,
            max_cycles: cycles,
            chord: false,
            ..Default::default()
        },
    )
}

/// Relative agreement in k and absolute agreement in phase (rad) asked of the chord point
/// against the long run, with the figures they were set from.
struct Agreement {
    k: f64,
    phase: f64,
}

/// The chord point at `f` (Hz) under `mean` + `amp` sin (N) converges within 100 cycles to
/// the 1600-cycle plain run's state, k and phase within `tol`.
fn assert_chord_matches_long_run(model: &Model, f: f64, mean: f64, amp: f64, tol: Agreement) {
    let reference = long_run(model, f, mean, amp, 1600);
    let chord = point_on(
        model,
        f,
        &st::StiffnessSetup {
            amplitude_n: amp,
            mean_n: mean,
            tol: 1e-5,
            ..Default::default()
        },
    );
    assert!(chord.converged, "{chord:?}");
    let rel = (chord.k / reference.k - 1.0).abs();
    assert!(
        agrees(rel, tol.k),
        "chord {} against long run {} ({rel:e})",
        chord.k,
        reference.k
    );
    assert!(
        agrees(chord.phase - reference.phase, tol.phase),
        "phase: chord {} against long run {}",
        chord.phase,
        reference.phase
    );
    assert!(chord.cycles < 100, "{} cycles", chord.cycles);
}

/// The default assembly preloaded at 2 kN (no clearance).
fn preloaded_default() -> Params {
    let mut inp = Params::default_set().inputs.clone();
    inp.clearance = 0.0;
    inp.preload = 2000.0;
    Params::resolve(inp).unwrap()
}

#[test]
fn chord_point_equals_the_long_time_run_on_a_lightly_damped_preload() {
    // Default assembly preloaded at 2 kN, 1 kN amplitude at 2 kHz, below the nut mode
    // (2.9 kHz, zeta about 0.7 %): the free transient keeps exp(-zeta w_n T) = 0.94 of itself
    // per cycle, so the plain run needs hundreds of cycles; 1600 cycles leave exp(-100).
    // Without machining errors the periodic state is unique: over amplitudes perturbed by
    // 0, +-1e-12, 3e-11, +-1e-9 and 1e-8 the long run's k repeated to 1e-10 and the chord
    // point was within 1.53e-6 in k and 3.0e-6 rad in phase of it.
    let p = preloaded_default();
    let none = MachiningErrors::none(p.rollers(), p.threads());
    let tol = Agreement {
        // measured 1.53e-6 and 3.0e-6 (worst of the seven amplitudes), tolerances 10 times
        k: 1.5e-5,
        phase: 3e-5,
    };
    assert_chord_matches_long_run(&Model::with_errors(&p, &none), 2000.0, 0.0, 1000.0, tol);
}

#[test]
fn chord_point_lies_within_the_long_run_s_wander_with_machining_errors() {
    // The same point with the machining errors of stream 0. Here the long run does not repeat
    // to 1e-5: its k after 800, 1200, 1600, 2400 and 3200 cycles spreads over 3.8e-5 and its
    // phase over 3.6e-5 rad, and a change of the amplitude by 1e-12 moves the 1600-cycle k by
    // 3.2e-5 (so does any change of the model at rounding level, such as a table solved from
    // another start). The chord point, over the seven amplitudes of the error-free test, was
    // within 6.7e-5 in k and 9.6e-5 rad in phase of the long run of the same amplitude.
    let p = preloaded_default();
    let tol = Agreement {
        // measured 6.7e-5 and 9.6e-5 (worst of the seven amplitudes), tolerances 3 and 3.1
        // times that: a chord point stopped before the slow transient decayed is off by
        // percents (A33: 7 % on the rigid-body model)
        k: 2e-4,
        phase: 3e-4,
    };
    assert_chord_matches_long_run(&Model::new(&p, 0), 2000.0, 0.0, 1000.0, tol);
}

#[test]
fn chord_point_equals_the_long_time_run_on_a_heavy_press_crossing_lift_off() {
    // The press example (400 kg ram, nut mode near 300 Hz with zeta below 1 %), its preload
    // of 15 kN crossed by the 0..150 kN pulsating press force (a lift-off kink, no gap), at
    // 281 Hz: the plain run settles only after thousands of cycles.
    let text = std::fs::read_to_string("examples/configs/press.toml").unwrap();
    // Over amplitudes perturbed by 0, +-1e-12, 3e-11 and -1e-9, with the static start's root
    // bracketed on both sides and toward the root only (ten runs), the long runs repeated:
    // their k after 800, 1600 and 3200 cycles spread over 7.4e-6. The chord point came out
    // two ways: stopped after 15 cycles it was within 5.6e-6 in k and 4.7e-6 rad of the long
    // run, stopped after 24 it was 7.1e-5 to 8.0e-5 above it in k and 3.3e-5 to 3.7e-5 rad
    // off (seven of the ten runs); which one a run takes changes with a start moved at 1e-12.
    let p = Params::resolve(Inputs::from_toml(&text).unwrap()).unwrap();
    let tol = Agreement {
        // measured 8.0e-5 and 3.7e-5 (the worst of the ten runs), tolerances 2.5 and 2.7
        // times that: a chord point stopped before the slow transient decayed is off by
        // percents (A33)
        k: 2e-4,
        phase: 1e-4,
    };
    assert_chord_matches_long_run(&Model::new(&p, 0), 281.0, 75_000.0, 75_000.0, tol);
}

#[test]
fn an_unstable_periodic_state_is_not_reported_as_converged() {
    // Press with a 10 um clearance under the same pulsating load at 158 Hz: the force touches
    // zero each cycle and the nut rattles in its play. Chord steps find a period-1 state near
    // the linear response, but it is unstable (on the rigid-body model a flip, the change
    // growing about 1.5-fold a cycle; on the elastic network a weaker growth), and the plain
    // run from rest never settles. The point must say so rather than report that state.
    let text = std::fs::read_to_string("examples/configs/press.toml").unwrap();
    let mut inp = Inputs::from_toml(&text).unwrap();
    inp.preload = 0.0;
    inp.clearance = 10e-6;
    let p = Params::resolve(inp).unwrap();
    let setup = st::StiffnessSetup {
        amplitude_n: 75_000.0,
        mean_n: 75_000.0,
        tol: 1e-5,
        max_cycles: 200,
        ..Default::default()
    };
    let chord = point(&p, 158.0, &setup);
    let plain = point(
        &p,
        158.0,
        &st::StiffnessSetup {
            chord: false,
            ..setup
        },
    );
    assert!(!plain.converged, "the plain run settled: {plain:?}");
    assert!(
        !chord.converged,
        "an unstable state was reported: {chord:?}"
    );
}

#[test]
fn a_load_cycle_across_a_gap_runs_without_chord_steps() {
    // A zero-mean force on the default clearance crosses the gap (vibro-impact, A33): the
    // point is the plain time run, step for step.
    let p = Params::default_set();
    let with = point(&p, 2500.0, &st::StiffnessSetup::default());
    let without = point(
        &p,
        2500.0,
        &st::StiffnessSetup {
            chord: false,
            ..Default::default()
        },
    );
    assert_eq!(with, without);
}
