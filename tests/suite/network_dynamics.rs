//! The dynamic model on the thread network (issue 12, dynamics): the linearisation's static
//! gain 1/G(0), its low-frequency response and a time-domain low-frequency stiffness point of
//! the nonlinear model all equal the thread network's static stiffness (`network::loads`, a
//! separate computation on the full network: Newton on its potential and the Hessian solve)
//! within 0.2 % from 1 to 16 kN, uniform and elastic, for a clearance and both preload methods.
//! With machining errors the per-roller condensation leaves out the coupling of the rollers
//! through the shared screw and nut; its error against the full network is measured here.

use rollerscrew::experiments::{default_options, stiffness};
use rollerscrew::linear::{operating, transfer, IN_FORCE, OUT_DEFORMATION};
use rollerscrew::model::Model;
use rollerscrew::network;
use rollerscrew::params::{Inputs, LoadSharing, Params, PreloadMethod};

fn params(sharing: LoadSharing, case: &str, sd: f64) -> Params {
    params_on(sharing, case, sd, rollerscrew::params::ErrorModel::Paper)
}

/// The case on error model `m` (the paper's per-thread draw of sd `sd`, or the components of
/// the default class 5 beside it).
fn params_on(
    sharing: LoadSharing,
    case: &str,
    sd: f64,
    m: rollerscrew::params::ErrorModel,
) -> Params {
    let mut i = Inputs {
        load_sharing: sharing,
        sd,
        error_model: m,
        ..Inputs::default()
    };
    match case {
        "clearance" => i.clearance = 20e-6,
        "interference" => {
            i.clearance = 0.0;
            i.preload = 2000.0;
        }
        "double_nut" => {
            i.clearance = 0.0;
            i.preload = 2000.0;
            i.preload_method = PreloadMethod::DoubleNut;
        }
        _ => unreachable!(),
    }
    Params::resolve(i).unwrap()
}

const LOADS: [f64; 5] = [1000.0, 2000.0, 4000.0, 8000.0, 16000.0];
const CASES: [&str; 3] = ["clearance", "interference", "double_nut"];
/// 1/G(0) and 1/|G(1 Hz)| against the network: measured 2.3e-4 (most below 1e-5; the largest
/// next to a lift-off), tolerance 2e-3.
const TOL_LIN: f64 = 2e-3;
/// The 20 Hz time-domain point against the network: measured 9.5e-5, tolerance 9e-4.
const TOL_TIME: f64 = 9e-4;
/// IT5, condensed against the full network: measured 2.0e-4, tolerance 1.9e-3.
const TOL_IT5: f64 = 1.9e-3;
/// Class 5 components, condensed against the full network, per case: measured 4.6e-4
/// (clearance), 1.2e-2 (interference, 1 kN) and 3.7e-2 (double nut, 16 kN): the per-roller
/// condensation leaves out how unequal roller loads strain the shared screw and nut sections
/// (docs/model.md A27); tolerances 4.6e-3, 1.2e-1, 3.7e-1.
const TOL_COMPONENTS: [(&str, f64); 3] = [
    ("clearance", 4.6e-3),
    ("interference", 1.2e-1),
    ("double_nut", 3.7e-1),
];

#[test]
fn linearisation_static_gain_and_low_frequency_response_equal_the_network_stiffness() {
    let mut worst: f64 = 0.0;
    for sharing in [LoadSharing::Uniform, LoadSharing::Elastic] {
        for case in CASES {
            let p = params(sharing, case, 0.0);
            let model = Model::new(&p, 0);
            for f in LOADS {
                let k_net = network::loads(&p, f).unwrap().static_stiffness;
                let la = operating::analyse_model(&model, f, 0.0).unwrap();
                let k_g0 = la.static_stiffness();
                let g1 =
                    transfer::frequency_response(&la.point.lin, OUT_DEFORMATION, IN_FORCE, 1.0);
                let k_1hz = 1.0 / g1.norm();
                let e0 = (k_g0 / k_net - 1.0).abs();
                let e1 = (k_1hz / k_net - 1.0).abs();
                eprintln!(
                    "{sharing:?} {case} {f} N: network {k_net:.6e}, 1/G(0) {k_g0:.6e} ({e0:.2e}), 1/|G(1 Hz)| {k_1hz:.6e} ({e1:.2e})"
                );
                assert!(
                    e0 < TOL_LIN && e1 < TOL_LIN,
                    "{sharing:?} {case} {f} N: {e0:.3e} {e1:.3e}"
                );
                worst = worst.max(e0).max(e1);
            }
        }
    }
    eprintln!("largest relative difference {worst:.3e}");
}

#[test]
fn low_frequency_time_domain_stiffness_equals_the_network_stiffness() {
    let mut worst: f64 = 0.0;
    for sharing in [LoadSharing::Uniform, LoadSharing::Elastic] {
        for case in CASES {
            let p = params(sharing, case, 0.0);
            let model = Model::new(&p, 0);
            let opts = default_options(&model);
            for f in [1000.0, 16000.0] {
                let k_net = network::loads(&p, f).unwrap().static_stiffness;
                let setup = stiffness::StiffnessSetup {
                    amplitude_n: 0.01 * f,
                    mean_n: f,
                    tol: 1e-5,
                    min_cycles: 2,
                    max_cycles: 40,
                    ..Default::default()
                };
                let pt = stiffness::point(&model, 20.0, &setup, &opts).unwrap();
                let e = (pt.k / k_net - 1.0).abs();
                eprintln!("{sharing:?} {case} {f} N, 20 Hz: k {:.6e} vs network {k_net:.6e} ({e:.2e}), {} cycles", pt.k, pt.cycles);
                assert!(e < TOL_TIME, "{sharing:?} {case} {f} N: {e:.3e}");
                worst = worst.max(e);
            }
        }
    }
    eprintln!("largest relative difference {worst:.3e}");
}

#[test]
fn condensation_error_on_the_component_model_is_small() {
    // The per-roller condensation couples the rollers only through the shared screw and nut
    // sections (docs/model.md A27): per-roller errors (class 5) make the rollers' laws differ.
    let mut worst: f64 = 0.0;
    for (case, tol) in TOL_COMPONENTS {
        let p = params_on(
            LoadSharing::Elastic,
            case,
            0.44e-6,
            rollerscrew::params::ErrorModel::Components,
        );
        let model = Model::new(&p, 0);
        for f in LOADS {
            let k_net = network::loads(&p, f).unwrap().static_stiffness;
            let la = operating::analyse_model(&model, f, 0.0).unwrap();
            let e = (la.static_stiffness() / k_net - 1.0).abs();
            eprintln!("class 5 {case} {f} N: condensed vs full network {e:.2e}");
            assert!(e < tol, "{case} {f} N: {e:.3e}");
            worst = worst.max(e);
        }
    }
    eprintln!("largest relative difference {worst:.3e}");
}

/// With IT5 errors the condensed model against the full network: the static stiffness within
/// 0.19 %, measured and printed (the coupling through the shared screw and nut is what differs).
#[test]
fn condensation_error_with_machining_errors_is_small() {
    let mut worst: f64 = 0.0;
    for case in CASES {
        let p = params(LoadSharing::Elastic, case, 0.44e-6);
        let model = Model::new(&p, 0);
        for f in LOADS {
            let k_net = network::loads(&p, f).unwrap().static_stiffness;
            let la = operating::analyse_model(&model, f, 0.0).unwrap();
            let e = (la.static_stiffness() / k_net - 1.0).abs();
            eprintln!(
                "IT5 {case} {f} N: condensed 1/G(0) {:.6e} vs full network {k_net:.6e}: {e:.2e}",
                la.static_stiffness()
            );
            assert!(e < TOL_IT5, "{case} {f} N: {e:.3e}");
            worst = worst.max(e);
        }
    }
    eprintln!("largest relative difference {worst:.3e}");
}
