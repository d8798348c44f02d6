//! A stiffness point at its cycle limit on a response of several periods (docs/model.md A69):
//! issue 27's 16 mm screw (examples/configs/clearance_16mm.toml, 12 um play, 50 kg) held under
//! 5 kN at zero mean and 281.17 Hz, the fourth frequency of its design band, where the
//! deformation's first harmonic alternates between two values from cycle to cycle.

use num_complex::Complex64;
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::experiments::{default_options, stiffness as st};
use rollerscrew::model::Model;
use rollerscrew::params::Params;

fn screw_16mm() -> Params {
    Params::resolve(crate::common::configs::inputs("clearance_16mm")).expect("resolves")
}

/// The first-harmonic phasor X1 of one point: F0 / k in size, arg(X1 / F1) = phase against
/// F1 = -i F0.
fn phasor(pt: &st::StiffnessPoint) -> Complex64 {
    Complex64::from_polar(AMPLITUDE_N / pt.k, pt.phase - std::f64::consts::FRAC_PI_2)
}

const AMPLITUDE_N: f64 = 5000.0;

/// The point's k at its cycle limit is the response's, not its last cycle's. The point runs as
/// a band point does (the physics bounds' cycle limit, extrapolation, the 1e-3 tolerance) and
/// ends at its cycle limit; the test then runs the two cycles after it one at a time from its
/// final state. The response repeating after two periods, those two cycles are the response's
/// two cycles: their |X1| differ by more than a factor 2, and the reported k must be
/// F0 / |(X1_a + X1_b) / 2| of them, the mean of the first harmonics over the response's
/// period, within the point's own tolerance 1e-3, to which its cycles were found to repeat
/// (measured 7.2e-4: the two cycles run apart start their steps afresh). The last cycle alone
/// is a factor 1.5 to 1.9 off (7.3e7 and 2.09e8 against 1.13e8 N/m).
#[test]
fn a_point_at_its_cycle_limit_on_a_two_period_response_reports_the_response() {
    let p = screw_16mm();
    let model = Model::with_errors(&p, &MachiningErrors::none(p.rollers(), p.threads()));
    let mut opts = default_options(&model);
    let f = 281.170_662_595_174_6;
    opts.h_max = opts.h_max.min(1.0 / f / 8.0);
    let base = st::StiffnessSetup {
        amplitude_n: AMPLITUDE_N,
        mean_n: 0.0,
        tol: 1e-3,
        ..Default::default()
    };
    let setup = st::with_physics_bounds(&model, &base).expect("bounds");
    let (pt, y) = st::point_from(&model, f, &setup, &opts, None).expect("runs");
    assert!(!pt.converged, "{pt:?}");
    // One plain cycle at a time from the final state.
    let one = st::StiffnessSetup {
        max_cycles: 1,
        ringing_s: None,
        ..setup
    };
    let (a, ya) = st::point_from(&model, f, &one, &opts, Some(&y)).expect("runs");
    let (b, _) = st::point_from(&model, f, &one, &opts, Some(&ya)).expect("runs");
    let (xa, xb) = (phasor(&a), phasor(&b));
    let ratio = xa.norm().max(xb.norm()) / xa.norm().min(xb.norm());
    let expected = AMPLITUDE_N / ((xa + xb) / 2.0).norm();
    let rel = ((pt.k - expected) / expected).abs();
    println!(
        "k {:.6e} after {} cycles, by hand {expected:.6e} (rel {rel:.1e}); one cycle {:.4e} and {:.4e}",
        pt.k,
        pt.cycles,
        a.k,
        b.k
    );
    assert!(ratio > 2.0, "not a two-period response: |X1| ratio {ratio}");
    assert!(rel < setup.tol, "{} against {expected}", pt.k);
}
