//! Solver faults are reported with the simulated time, the offending state and a hint.

use rollerscrew::experiments::{default_options, stiffness};
use rollerscrew::model::drive::{Drive, Force, Speed};
use rollerscrew::model::{Driven, Model};
use rollerscrew::params::Params;
use rollerscrew::solver::{dopri5, Control, OdeSystem, SolverError};
use rollerscrew::statics;

/// y' = y^2 from y(0) = 1 blows up at t = 1.
struct BlowUp;
impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[0] * y[0];
    }
}

#[test]
fn finite_time_blow_up_is_reported_near_the_singularity() {
    let mut opts = rollerscrew::solver::Options {
        rtol: 1e-8,
        atol: vec![1e-10],
        h_init: None,
        h_min: 1e-14,
        h_max: 0.1,
        max_steps: 1_000_000,
    };
    let mut y = [1.0];
    let err =
        dopri5::integrate(&BlowUp, 0.0, &mut y, 2.0, &opts, |_| Control::Continue).unwrap_err();
    let t = match &err {
        SolverError::StepTooSmall { t, .. } | SolverError::NonFinite { t, .. } => *t,
        SolverError::MaxSteps { t, .. } => *t,
        SolverError::Interrupted { .. } => panic!("nothing asked the run to stop: {err}"),
    };
    assert!((t - 1.0).abs() < 1e-3, "stopped at {t}: {err}");
    assert!(err.to_string().contains("hint"));
    opts.max_steps = 50;
    let mut y = [1.0];
    let err =
        dopri5::integrate(&BlowUp, 0.0, &mut y, 2.0, &opts, |_| Control::Continue).unwrap_err();
    assert!(
        matches!(err, SolverError::MaxSteps { steps, .. } if steps <= 50),
        "{err}"
    );
}

#[test]
fn step_floor_on_the_stiff_model_names_time_and_state() {
    let p = Params::default_set();
    let model = Model::new(&p, 0);
    let eq = statics::solve(&model, 16_000.0, 0.0).unwrap();
    let mut opts = default_options(&model);
    opts.h_min = 1e-4; // far above the contact modes' stable step
    opts.h_init = Some(1e-4);
    let sys = Driven {
        model: &model,
        drive: Drive {
            speed: Speed::Held,
            force: Force {
                mean: 0.0,
                amplitude: 16_000.0,
                freq_hz: 100.0,
            },
        },
    };
    let mut y = eq.y.clone();
    let err = dopri5::integrate(&sys, 0.0, &mut y, 0.01, &opts, |_| Control::Continue).unwrap_err();
    match &err {
        SolverError::StepTooSmall { t, h, state } => {
            assert!(*t >= 0.0 && *t < 0.01 && *h < 1e-4);
            assert!(!state.is_empty() && !state.starts_with("y["), "{state}");
        }
        other => panic!("expected a step-floor fault, got {other}"),
    }
    let text = err.to_string();
    assert!(text.contains("t = ") && text.contains("hint"), "{text}");
}

#[test]
fn cycle_limit_is_reported_not_hidden() {
    let p = Params::default_set();
    let model = Model::new(&p, 0);
    let setup = stiffness::StiffnessSetup {
        max_cycles: 1,
        ..Default::default()
    };
    let pt = stiffness::point(&model, 1000.0, &setup, &default_options(&model)).unwrap();
    assert!(!pt.converged && pt.cycles == 1);
}

#[test]
fn a_failing_sweep_point_is_marked_with_its_frequency_and_reason() {
    let p = Params::default_set();
    let model = Model::new(&p, 0);
    let mut opts = default_options(&model);
    opts.max_steps = 3_000; // enough for one 1 kHz cycle, far too few for one 10 Hz cycle
    let setup = stiffness::StiffnessSetup {
        max_cycles: 3,
        ..Default::default()
    };
    let out = stiffness::sweep_marked(&model, &[10.0, 1000.0], &setup, &opts, None);
    match &out[0] {
        stiffness::PointOutcome::Failed { f, reason } => {
            assert_eq!(*f, 10.0);
            assert!(
                reason.contains("attempted steps") && reason.contains("t = "),
                "{reason}"
            );
        }
        other => panic!("10 Hz should fail on the step limit: {other:?}"),
    }
    assert!(matches!(&out[1], stiffness::PointOutcome::Done(q) if q.f == 1000.0));
    // The strict sweep used by the CLI reports the failure as an error (exit 2).
    assert!(stiffness::sweep(&model, &[10.0], &setup, &opts, None).is_err());
}
