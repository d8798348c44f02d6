//! A stiffness point at its cycle limit on a response of several periods (docs/model.md A69):
//! issue 27's 16 mm screw (examples/configs/clearance_16mm.toml, 12 um play, 50 kg) held under
//! 5 kN at zero mean and 281.17 Hz, the fourth frequency of its design band, where the
//! deformation's first harmonic differs from cycle to cycle and repeats after several.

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

/// The point's k at its cycle limit is the response's, not its last cycle's. The point runs
/// plain cycles (no chord steps, no extrapolation, the 1e-3 tolerance) to a limit of 1 000 and
/// ends there; the test then runs 16 cycles after it one at a time from its final state and
/// finds by hand the smallest P <= 8 after which they repeat (each of the last P within 1e-3
/// of the larger |X1| of it and the one P earlier). The response must be a subharmonic one,
/// P > 1 with |X1| varying by more than a factor 2 over a period, and the reported k must be
/// F0 / |mean of the P cycles' X1| within 1.3e-5 (measured 1.3e-6 on a response of five
/// periods: the cycles run apart start their steps afresh). The last cycle alone is a factor
/// 1.6 to 2.4 off there (3.9e7 to 1.6e8 against 9.5e7 N/m). Which subharmonic response a run
/// settles on depends on its path (the band point's own run, with the physics bounds' limit
/// of 515 cycles and extrapolation, was still beating between two cycles, 7.3e7 and 2.0e8 N/m,
/// not repeating to 1e-3, after a change of the condensed tables' rounding; a response that
/// does not repeat reports its last cycle), so the test runs long enough to settle and takes
/// P from the response itself.
#[test]
fn a_point_at_its_cycle_limit_on_a_subharmonic_response_reports_the_response() {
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
    let setup = st::StiffnessSetup {
        max_cycles: 1000,
        chord: false,
        extrapolate: false,
        ..base
    };
    let (pt, mut y) = st::point_from(&model, f, &setup, &opts, None).expect("runs");
    assert!(!pt.converged, "{pt:?}");
    // Plain cycles one at a time from the final state.
    let one = st::StiffnessSetup {
        max_cycles: 1,
        ..setup
    };
    let mut cycles = Vec::new();
    for _ in 0..16 {
        let (c, yc) = st::point_from(&model, f, &one, &opts, Some(&y)).expect("runs");
        cycles.push(phasor(&c));
        y = yc;
    }
    let n = cycles.len();
    let repeats = |q: usize| {
        (n - q..n).all(|i| {
            let size = cycles[i].norm().max(cycles[i - q].norm());
            (cycles[i] - cycles[i - q]).norm() <= setup.tol * size
        })
    };
    let period = (1..=8).find(|&q| repeats(q));
    let ks: Vec<f64> = cycles
        .iter()
        .map(|x| AMPLITUDE_N / x.norm() / 1e6)
        .collect();
    let Some(q) = period else {
        panic!("the cycles after the point do not repeat within 8 (k in MN/m): {ks:.1?}");
    };
    let last = &cycles[n - q..];
    let ratio = last.iter().map(|x| x.norm()).fold(0.0, f64::max)
        / last.iter().map(|x| x.norm()).fold(f64::INFINITY, f64::min);
    let mean = last.iter().sum::<Complex64>() / q as f64;
    let expected = AMPLITUDE_N / mean.norm();
    let rel = ((pt.k - expected) / expected).abs();
    println!(
        "k {:.6e} after {} cycles, by hand {expected:.6e} over {q} periods (rel {rel:.1e}); cycles (MN/m) {ks:.1?}",
        pt.k, pt.cycles
    );
    assert!(q > 1, "not a subharmonic response: period {q}");
    assert!(ratio > 2.0, "|X1| varies by {ratio} over the period");
    assert!(rel < 1.3e-5, "{} against {expected}", pt.k);
}
