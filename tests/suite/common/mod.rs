//! Shared by the tests of the suite: the example configs, the shared default report, the
//! design limits, the page-only report settings, the Python reference runner and the Simpson
//! rule (one module each), and here, for the example-screw and realistic-range tests (issue 11),
//! the whole report of one screw on reduced settings and the physical invariants its results
//! must obey.

pub mod agreement;
pub mod cli;
pub mod configs;
pub mod csv;
pub mod default_report;
pub mod limits;
pub mod page_settings;
pub mod python;
pub mod quadrature;

use rollerscrew::experiments::{default_options, stiffness as st};
use rollerscrew::model::Model;
use rollerscrew::params::Params;
use rollerscrew::review::{self, Settings};
use rollerscrew::statics;
use std::f64::consts::PI;
use std::path::PathBuf;

/// The default assembly with a one-point design band (tests/fixtures/one_band_point.toml), for
/// robust runs whose check is that parts, shards and threads give the same bytes, not the
/// band's numbers: a draw then costs one dynamic-stiffness point instead of five.
pub const ONE_BAND_POINT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/one_band_point.toml"
);

/// The report's settings for the screw, with the reduced sizes of a test run.
pub fn reduced(p: &Params) -> Settings {
    Settings {
        stiffness_freqs: (10.0, 2000.0, 2),
        // One friction run at the screw's own slide-roll ratio (the slide-roll study would
        // repeat it) over two predicted response times instead of the report's four: the run
        // still spans the response. Friction's physics is checked in tests/suite/experiments.rs and
        // tests/suite/oracles.rs; here the report's path on each screw (issue 25 item 8: the friction
        // runs were 70 % of the small preloaded screws' time).
        friction_speeds: vec![62.8],
        slide_rolls: Vec::new(),
        friction_horizon: 2.0,
        linear_points: 20,
        bode_freqs: (10.0, 1e5, 50),
        error_draws: 40,
        // The optimiser's 25-neighbour nonlinear verification is benchmarked, not tested here.
        optimiser_verify: false,
        // The tolerance-robust grade table is tested in tests/suite/robust.rs.
        robust_draws: 0,
        // The harmonic-balance branches and the hysteresis sweeps are tested in
        // tests/suite/report_frf.rs and through the default report (tests/suite/report.rs).
        frf_max_points: 0,
        hysteresis_sweeps: false,
        ..Settings::for_params(p)
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollerscrew-example-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs the whole report of `p` on settings `s` and checks the invariants; `name` labels it.
pub fn check_screw(name: &str, p: &Params, s: &Settings) {
    let p = p.clone();
    let s = s.clone();
    let pb = indicatif::ProgressBar::hidden();
    let t0 = std::time::Instant::now();
    let study = review::run(&p, &s, &pb).unwrap_or_else(|e| panic!("{name}: campaign failed: {e}"));
    let out = scratch(name);
    let staging = rollerscrew::report::io::Staging::new(&out).expect("staging");
    let summary = rollerscrew::report::write(&study, staging, t0, &pb)
        .unwrap_or_else(|e| panic!("{name}: report failed: {e}"));
    // A whole report: the page, the summary and every figure it lists.
    assert!(out.join("index.html").is_file(), "{name}: index.html");
    for f in summary["figures"].as_array().expect("figures") {
        assert!(out.join(f.as_str().unwrap()).is_file(), "{name}: {f}");
    }
    let warnings = summary["warnings"].as_array().expect("warnings list");
    for w in warnings {
        assert!(
            w["analysis"].is_string() && w["reason"].is_string(),
            "{name}: {w}"
        );
        eprintln!("{name}: warning {}: {}", w["analysis"], w["reason"]);
    }
    eprintln!("{name}: report in {:.1} s", t0.elapsed().as_secs_f64());
    for (what, t) in &study.timings_s {
        eprintln!("{name}: timing {what} {t:.2} s");
    }

    let i = &p.inputs;
    let load = s.operating_load;
    // Equilibrium carries the load.
    let ls = &study.load_sharing;
    for case in [&ls.nominal, &ls.bad] {
        let sum: f64 = case.roller_forces.iter().sum();
        assert!(
            // measured 3.24e-13, tolerance 3.2e-12
            agreement::agrees((sum - load) / load, 3.2e-12),
            "{name}: roller forces {sum} N against the load {load} N"
        );
        // The most loaded roller over the mean, from the roller forces here.
        let max = case.roller_forces.iter().cloned().fold(f64::MIN, f64::max);
        let c = max / (sum / case.roller_forces.len() as f64);
        // the same quotient: tolerance 1e-14 (the round-off floor)
        assert!(
            (case.coefficient - c).abs() < 1e-14 * c,
            "{name}: coefficient"
        );
    }
    assert!(
        ls.bad.coefficient >= ls.nominal.coefficient,
        "{name}: worst draw"
    );
    // Kinematics from the paper's formulas: t = d_S/d_R, omega_e = omega t/(2(t+1)),
    // v = n_S p omega / (2 pi).
    let omega = 62.8;
    let t = i.d_s / i.d_r;
    let v = p.kinematics().velocities(omega);
    let v_hand = f64::from(i.starts_screw) * i.pitch * omega / (2.0 * PI);
    assert!(
        // measured 2.2e-16 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
        agreement::agrees(v.v_nut / v_hand - 1.0, 1e-14),
        "{name}: v_nut"
    );
    let we = omega * t / (2.0 * (t + 1.0));
    assert!(
        // measured 2.2e-16 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
        agreement::agrees(v.omega_e / we - 1.0, 1e-14),
        "{name}: omega_e"
    );
    if study.step.not_available.is_none() {
        assert!(
            // measured 2.79e-05, tolerance 2.7e-4
            agreement::agrees(study.step.full.steady_mean_velocity / v_hand - 1.0, 2.7e-4),
            "{name}: the step's steady velocity {} against {v_hand}",
            study.step.full.steady_mean_velocity
        );
    }
    // Static stiffness below every element of the series chain: the torsion spring seen
    // axially, K1 (2 pi / L)^2, and the screw compression with its bearing.
    let k_static = study.modal.static_stiffness_equilibrium;
    let lead = f64::from(i.starts_screw) * i.pitch;
    let k_torsion_axial = p.k1 * (2.0 * PI / lead).powi(2);
    assert!(k_static > 0.0, "{name}: static stiffness {k_static}");
    assert!(
        k_static < k_torsion_axial,
        "{name}: above the torsion element"
    );
    assert!(k_static < p.k2_eff, "{name}: above the compression element");
    // Without a preload one flank of each thread carries the load: each interface is at most
    // N n threads of tangent stiffness 1.5 K^(2/3) Q^(1/3) at the mean thread load Q = F/(N n)
    // (uneven sharing only lowers the sum, the tangent being concave in Q).
    if i.preload == 0.0 {
        let nn = f64::from(i.rollers) * f64::from(i.threads_per_roller);
        let q = load / nn;
        for (k, what) in [(p.k_screw, "screw"), (p.k_nut, "nut")] {
            let k_iface = nn * 1.5 * k.powf(2.0 / 3.0) * q.powf(1.0 / 3.0);
            assert!(
                k_static < k_iface,
                "{name}: above the {what} contacts {k_iface}"
            );
        }
    }
    // Small amplitude, low frequency: dynamic = static within 1 %. The frequency is a hundredth
    // of the first mode, at most 10 Hz.
    let f1 = study.modal.modal.modes.first().map_or(1000.0, |m| m.f);
    let f = (f1 / 100.0).min(10.0);
    let model = Model::new(&p, 0);
    let eq = statics::solve(&model, load, 0.0).expect("equilibrium");
    let k_eq = statics::static_stiffness(&model, &eq).expect("static stiffness");
    let setup = st::StiffnessSetup {
        amplitude_n: 0.01 * load,
        mean_n: load,
        ..Default::default()
    };
    let setup = st::with_physics_bounds(&model, &setup).expect("time scales");
    let pt = st::point(&model, f, &setup, &default_options(&model)).expect("point");
    assert!(
        // measured 0.000103, tolerance 1e-3
        agreement::agrees(pt.k / k_eq - 1.0, 1e-3),
        "{name}: dynamic {} against static {k_eq} at {f} Hz",
        pt.k
    );
    // Table 3 ratios never below 1.
    for c in &study.errors {
        assert!(
            c.study.ratio_min >= 1.0 - 1e-12,
            "{name}: {} {} N ratio {}",
            c.grade,
            c.study.load,
            c.study.ratio_min
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}
