//! Extrapolation of a time-domain stiffness point across a gap toward its periodic state
//! (docs/model.md A51), checked against the second method it stands in for: the periodic orbit
//! found by shooting (Newton on the period map, `frf`), which does not wait for the transient.

use crate::common::agreement::agrees;
use rollerscrew::experiments::{default_options, stiffness as st};
use rollerscrew::hb::prs::{branch, FrfSetup};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};

fn robot() -> Params {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/configs/robot_joint.toml"
    );
    let text = std::fs::read_to_string(path).expect("config");
    Params::resolve(Inputs::from_toml(&text).expect("parses")).expect("resolves")
}

/// The robot screw (examples/configs/robot_joint.toml: 5 um play, 2 kg on a 1 kHz nut mode with
/// about 1 % damping) under a zero-mean force at 500 Hz: the plain run's transient lasts tens of
/// cycles and its bristles relax with a multiplier near 0.99 a period, so the plain run can pass
/// its settling window while the slow part of the transient still moves the phase. At 5 kN and
/// at the report's 5.45 kN the extrapolated point must land on the shooting orbit (k to 2e-4,
/// phase to 5e-4 rad; the plain points are off by 3.3e-4 and 5.2e-4 in k), and the two points
/// together must not take more cycles than the plain runs.
#[test]
fn an_extrapolated_point_across_the_play_is_the_shooting_orbit() {
    let p = robot();
    assert!(p.inputs.clearance > 0.0);
    let model = Model::new(&p, 0);
    let opts = default_options(&model);
    let f = 500.0;
    let (mut ext_cycles, mut plain_cycles) = (0, 0);
    for amp in [5000.0, 5453.0] {
        let base = st::StiffnessSetup {
            amplitude_n: amp,
            mean_n: 0.0,
            ..Default::default()
        };
        let setup = st::with_physics_bounds(&model, &base).expect("physics bounds");
        let ext = st::point(&model, f, &setup, &opts).expect("extrapolated point");
        let plain = st::point(
            &model,
            f,
            &st::StiffnessSetup {
                extrapolate: false,
                ..setup
            },
            &opts,
        )
        .expect("plain point");
        let frf = branch(
            &model,
            &FrfSetup {
                amplitude_n: amp,
                mean_n: 0.0,
                f_lo: 495.0,
                f_hi: 505.0,
                at: vec![f],
                ..FrfSetup::default()
            },
        )
        .expect("orbit");
        assert_eq!(frf.at.len(), 1, "one orbit at {f} Hz: {:?}", frf.at);
        let orbit = &frf.at[0];
        eprintln!(
            "{amp} N: orbit k {:.6e} phase {:.6} (max multiplier {:.4}); extrapolated k {:.6e} phase {:.6} in {} cycles; plain k {:.6e} phase {:.6} in {} cycles (converged {})",
            orbit.k,
            orbit.phase,
            orbit.max_multiplier,
            ext.k,
            ext.phase,
            ext.cycles,
            plain.k,
            plain.phase,
            plain.cycles,
            plain.converged
        );
        assert_eq!(orbit.stable, Some(true));
        assert!(ext.converged, "{ext:?}");
        assert!(
            // measured 0.000158, tolerance 0.0002
            agrees(ext.k / orbit.k - 1.0, 2e-4),
            "{amp} N: k {} against the orbit's {}",
            ext.k,
            orbit.k
        );
        assert!(
            // measured 0.000352, tolerance 0.0005
            agrees(ext.phase - orbit.phase, 5e-4),
            "{amp} N: phase {} against the orbit's {}",
            ext.phase,
            orbit.phase
        );
        ext_cycles += ext.cycles;
        plain_cycles += plain.cycles;
    }
    assert!(
        ext_cycles <= plain_cycles,
        "{ext_cycles} cycles extrapolated against {plain_cycles} plain"
    );
}
