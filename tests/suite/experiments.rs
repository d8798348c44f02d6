//! Acceptance tests of issue 3: the paper's experiments checked against physics (analytic
//! limits, monotonic trends, two independent methods), never against copied outputs.

use crate::common::agreement::agrees;
use rollerscrew::experiments::{default_options, errors, friction, stiffness};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params, GRADES};
use rollerscrew::statics;
use std::f64::consts::PI;

/// The default set with `edit` applied.
fn params(edit: impl FnOnce(&mut Inputs)) -> Params {
    let mut i = Inputs::default();
    edit(&mut i);
    Params::resolve(i).expect("valid parameters")
}

/// Clearance-only set: clearance `b` (m), machining-error sd `sd` (m), no preload.
fn clearance_set(b: f64, sd: f64) -> Params {
    params(|i| {
        i.clearance = b;
        i.preload = 0.0;
        i.sd = sd;
    })
}

/// Preloaded set: preload `p` (N), no clearance, machining-error sd `sd` (m).
fn preload_set(p: f64, sd: f64) -> Params {
    params(|i| {
        i.clearance = 0.0;
        i.preload = p;
        i.sd = sd;
    })
}

fn setup(amplitude: f64, mean: f64) -> stiffness::StiffnessSetup {
    stiffness::StiffnessSetup {
        amplitude_n: amplitude,
        mean_n: mean,
        ..Default::default()
    }
}

fn point(p: &Params, f: f64, s: &stiffness::StiffnessSetup) -> stiffness::StiffnessPoint {
    let model = Model::new(p, 0);
    let q = stiffness::point(&model, f, s, &default_options(&model)).expect("stiffness point");
    assert!(
        q.converged,
        "no periodic steady state at {f} Hz after {} cycles",
        q.cycles
    );
    assert!(q.k.is_finite() && q.k > 0.0 && q.k_pp.is_finite() && q.k_pp > 0.0);
    q
}

const IT5: f64 = 0.44e-6;
const F0: f64 = 16_000.0;
const CLEARANCES: [f64; 3] = [0.01e-3, 0.02e-3, 0.03e-3];

/// Below half the first natural frequency, more clearance gives a softer screw: strictly for
/// the first-harmonic stiffness k and for the peak-to-peak stiffness k_pp.
#[test]
fn stiffness_falls_with_clearance_below_half_the_first_mode() {
    let freqs = [20.0, 100.0, 300.0, 600.0];
    // Guard: the test frequencies lie below half of the lowest undamped frequency estimates,
    // the torsion sqrt(K1 / J_eq) and the nut on the static stiffness at the peak force.
    for &b in &CLEARANCES {
        let p = clearance_set(b, IT5);
        let model = Model::new(&p, 0);
        let eq = statics::solve(&model, F0, 0.0).unwrap();
        let k_static = statics::static_stiffness(&model, &eq).unwrap();
        let f_nut = (k_static / p.m_nut_total).sqrt() / (2.0 * PI);
        let f_torsion = (p.k1 / p.j_eq).sqrt() / (2.0 * PI);
        let f_first = f_nut.min(f_torsion);
        assert!(
            freqs.iter().all(|&f| f < 0.5 * f_first),
            "test frequencies must stay below half the first mode ({f_first:.0} Hz)"
        );
    }
    let s = setup(F0, 0.0);
    for &f in &freqs {
        let pts: Vec<_> = CLEARANCES
            .iter()
            .map(|&b| point(&clearance_set(b, IT5), f, &s))
            .collect();
        for w in pts.windows(2) {
            assert!(
                w[1].k < w[0].k,
                "k at {f} Hz does not fall with clearance: {:.4e} -> {:.4e} N/m",
                w[0].k,
                w[1].k
            );
            assert!(
                w[1].k_pp < w[0].k_pp,
                "k_pp at {f} Hz does not fall with clearance: {:.4e} -> {:.4e} N/m",
                w[0].k_pp,
                w[1].k_pp
            );
        }
    }
}

/// Preload, no clearance, no errors, a mean load and an amplitude of 1 % of it: the dynamic
/// stiffness at 5 and 10 Hz is the static tangent stiffness of the equilibrium solver.
#[test]
fn low_frequency_dynamic_stiffness_is_the_static_stiffness() {
    let (preload, mean) = (2000.0, 1000.0);
    let p = preload_set(preload, 0.0);
    let model = Model::new(&p, 0);
    let eq = statics::solve(&model, mean, 0.0).unwrap();
    let k_static = statics::static_stiffness(&model, &eq).unwrap();
    let s = setup(0.01 * mean, mean);
    for f in [5.0, 10.0] {
        let q = point(&p, f, &s);
        let rel = q.k / k_static - 1.0;
        eprintln!(
            "{f} Hz: k {:.6e}, static {k_static:.6e} N/m ({:+.4} %)",
            q.k,
            100.0 * rel
        );
        assert!(
            // measured 1.14e-05, tolerance 1.1e-4
            agrees(rel, 1.1e-4),
            "k at {f} Hz = {:.5e} N/m, static {:.5e} N/m ({:+.3} %)",
            q.k,
            k_static,
            100.0 * rel
        );
    }
}

/// Independent check of the harmonic projection: in a linear case (large preload, small
/// amplitude, low frequency) the first-harmonic stiffness and the peak-to-peak stiffness,
/// computed by different methods from the same samples, agree; the response lags slightly.
#[test]
fn projection_agrees_with_peak_to_peak_in_a_linear_case() {
    let p = preload_set(20_000.0, 0.0);
    let q = point(&p, 10.0, &setup(100.0, 0.0));
    let rel = q.k_pp / q.k - 1.0;
    // measured 3.93e-06, tolerance 3.9e-5
    assert!(
        agrees(rel, 3.9e-5),
        "k_pp {:.5e} vs k {:.5e} N/m",
        q.k_pp,
        q.k
    );
    assert!(q.phase > -0.1 && q.phase <= 0.0, "phase {} rad", q.phase);
}

/// Second independent check: at low frequency the deformation is the elastic part plus the
/// gap traverse, a square wave of +-2b in phase with the force, whose first harmonic is
/// 8b/pi. Hence 1/k = 1/k_elastic + 8b/(pi F0), and k stays below the gap cap pi F0/(8b).
#[test]
fn gap_traverse_adds_a_square_wave_compliance() {
    let s = setup(F0, 0.0);
    for &b in &CLEARANCES {
        for f in [20.0, 100.0] {
            let q = point(&clearance_set(b, IT5), f, &s);
            let expected = 1.0 / q.k_elastic + 8.0 * b / (PI * F0);
            let rel = (1.0 / q.k) / expected - 1.0;
            eprintln!(
                "b {b:e} m, {f} Hz: 1/k vs 1/k_el + 8b/(pi F0): {:+.4} %",
                100.0 * rel
            );
            assert!(
                // measured 0.00165, tolerance 1.6e-2
                agrees(rel, 1.6e-2),
                "b {b:e} m, {f} Hz: 1/k = {:.4e}, 1/k_el + 8b/(pi F0) = {expected:.4e} m/N",
                1.0 / q.k
            );
            assert!(q.k < PI * F0 / (8.0 * b));
            assert!(q.k < q.k_elastic);
        }
    }
}

/// delta_emax / delta_max >= 1 for every draw (a theorem of the paper's rigid-body model, run
/// here with `uniform` load sharing: the load is shared by threads that all move together, so
/// errors can only concentrate it; on the elastic network a thread's error can relieve the
/// most loaded first thread, so the ratio may fall below 1); the mean falls with load and grows
/// with S_d.
#[test]
fn machining_error_ratio_is_at_least_one_falls_with_load_grows_with_sd() {
    let loads = [1e3, 5e3, 1e4];
    let samples = 200;
    let mut means = [[0.0; 3]; 3];
    for (g, &(name, sd)) in GRADES.iter().enumerate() {
        let p = params(|i| {
            i.sd = sd;
            i.load_sharing = rollerscrew::params::LoadSharing::Uniform;
        });
        for (l, &load) in loads.iter().enumerate() {
            let r = errors::study(&p, load, samples).unwrap();
            assert_eq!(r.ratios.len(), samples);
            for (j, &x) in r.ratios.iter().enumerate() {
                assert!(x >= 1.0, "{name} {load} N draw {j}: ratio {x} < 1");
            }
            assert!(r.ratio_min >= 1.0);
            assert!(r.ratio_p05 <= r.ratio_mean && r.ratio_mean <= r.ratio_p95);
            means[g][l] = r.ratio_mean;
        }
    }
    for g in 0..3 {
        for l in 1..3 {
            assert!(
                means[g][l] < means[g][l - 1],
                "{}: mean ratio does not fall with load: {:?}",
                GRADES[g].0,
                means[g]
            );
        }
    }
    for l in 0..3 {
        for g in 1..3 {
            assert!(
                means[g][l] > means[g - 1][l],
                "{} N: mean ratio does not grow with S_d: {:?}",
                loads[l],
                [means[0][l], means[1][l], means[2][l]]
            );
        }
    }
}

/// Continuity: as S_d -> 0 the ratio tends to 1 (the paper's model, as above).
#[test]
fn machining_error_ratio_tends_to_one_without_errors() {
    let p = params(|i| {
        i.sd = 1e-10;
        i.error_model = rollerscrew::params::ErrorModel::Paper;
        i.load_sharing = rollerscrew::params::LoadSharing::Uniform;
    });
    let r = errors::study(&p, 1000.0, 50).unwrap();
    assert!(
        // measured 0.000136, tolerance 0.001
        r.ratio_min >= 1.0 && agrees(r.ratio_mean - 1.0, 1e-3),
        "mean {}",
        r.ratio_mean
    );
}

/// One friction run of the paper's set-up (1600 N, b = 0.02 mm) at speed `omega`, slide-roll `s`.
/// Returns the result, the prediction 3 mu_c F_nk / (k0 v_SR), the refined first-order
/// prediction and the analytic steady friction.
fn friction_run(omega: f64, s: f64) -> (friction::FrictionResult, f64, f64, f64) {
    let p = params(|i| {
        i.clearance = 0.02e-3;
        i.slide_roll = s;
        // The paper's set-up and error model: the prediction takes F / N per roller.
        i.error_model = rollerscrew::params::ErrorModel::Paper;
    });
    let load = 1600.0;
    let model = Model::new(&p, 0);
    let r = friction::run(
        &model,
        omega,
        load,
        friction::Length::Physics { horizon: 4.0 },
        &default_options(&model),
    )
    .unwrap();
    // Independent prediction from the inputs: F_nk = F / (N sin alpha cos lambda_S),
    // v_SR = s L omega / 2pi, response ~ 3 mu_c F_nk / (k0 v_SR).
    let i = &p.inputs;
    let lead = i.starts_screw as f64 * i.pitch;
    let lambda_s = (lead / (PI * i.d_s)).atan();
    let lambda_n = (lead / (PI * i.d_n)).atan();
    let sa = i.contact_angle.sin();
    let n = i.rollers as f64;
    let fn_k = load / (n * sa * lambda_s.cos());
    let v_sr = s * lead * omega / (2.0 * PI);
    let predicted = 3.0 * i.mu_c * fn_k / (i.lugre_k0 * v_sr);
    // Steady friction: Coulomb on every roller plus viscous plus rolling at both contacts.
    let fn_nut_total = load / (sa * lambda_n.cos());
    let rolling = i.mu_r * (n * fn_k + fn_nut_total) * (omega / i.omega_sign).tanh();
    let steady = n * (i.mu_c * fn_k + i.lugre_k2 * v_sr) + rolling;
    // Refined: after the step beta = (g/k0)(1 - e^(-t/tau)), dbeta/dt = v e^(-t/tau), so
    // F - F_ss = N (g - k1 v) e^(-t/tau), tau = g / (k0 v), g = mu_c F_nk; the total enters
    // the 5 % band of F_ss at tau ln(N (g - k1 v) / (0.05 F_ss)).
    let g = i.mu_c * fn_k;
    let tau = g / (i.lugre_k0 * v_sr);
    let refined = tau * (n * (g - i.lugre_k1 * v_sr) / (0.05 * steady)).ln();
    (r, predicted, refined, steady)
}

fn check_friction(omega: f64, s: f64) -> f64 {
    let (r, predicted, refined, steady) = friction_run(omega, s);
    assert!(
        // measured 2.38e-06, tolerance 2.3e-5
        agrees(r.predicted_response_time / predicted - 1.0, 2.3e-5),
        "library prediction {} vs {} s",
        r.predicted_response_time,
        predicted
    );
    let rel = r.response_time / predicted - 1.0;
    let rel_refined = r.response_time / refined - 1.0;
    eprintln!(
        "omega {omega}, s {s}: response {:.4} s, 3 tau {predicted:.4} s ({:+.2} %), refined {refined:.4} s ({:+.2} %)",
        r.response_time,
        100.0 * rel,
        100.0 * rel_refined
    );
    assert!(
        // measured 0.0442, tolerance 0.2
        agrees(rel, 0.2),
        "omega {omega}, s {s}: response {:.4} s vs 3 mu_c F_n/(k0 v_SR) = {predicted:.4} s",
        r.response_time
    );
    assert!(
        // measured 0.00248, tolerance 0.02
        agrees(rel_refined, 0.02),
        "omega {omega}, s {s}: response {:.4} s vs first-order LuGre prediction {refined:.4} s",
        r.response_time
    );
    let rel_ss = r.steady_friction / steady - 1.0;
    assert!(
        // measured 1.04e-05, tolerance 1e-4
        agrees(rel_ss, 1e-4),
        "omega {omega}, s {s}: steady {:.2} N vs Coulomb + rolling {steady:.2} N",
        r.steady_friction
    );
    r.response_time
}

/// The friction response time follows the bristle time constant: ~3 mu_c F_nk / (k0 v_SR),
/// falling with speed and with slide-roll ratio; the steady friction is the Coulomb value.
#[test]
fn friction_response_time_follows_the_bristle_time_constant() {
    let speeds = [12.5, 37.68, 62.8];
    let by_speed: Vec<f64> = speeds.iter().map(|&w| check_friction(w, 0.3)).collect();
    for w in by_speed.windows(2) {
        assert!(
            w[1] < w[0],
            "response time does not fall with speed: {by_speed:?}"
        );
    }
    let ratios = [0.1, 0.2, 0.3, 0.4, 0.5];
    let by_s: Vec<f64> = ratios.iter().map(|&s| check_friction(62.8, s)).collect();
    for w in by_s.windows(2) {
        assert!(
            w[1] < w[0],
            "response time does not fall with slide-roll ratio: {by_s:?}"
        );
    }
}
