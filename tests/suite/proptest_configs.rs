//! Property tests over random valid configs and over raw config text (issue 7).

use proptest::prelude::*;
use rollerscrew::experiments::{default_options, step};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};

fn valid_inputs() -> impl Strategy<Value = Inputs> {
    (
        3.0e-3..10.0e-3f64, // d_r
        3u32..=5,           // t (integer: n_S = t + 2)
        1.0e-3..3.0e-3f64,  // pitch
        3u32..=8,           // rollers
        5u32..=30,          // threads
        (0.0..50e-6f64, 0.0..1.1e-6f64, 0.05..0.5f64, 0u64..1000),
        (0.1..1.0f64, 0.0..0.2f64, any::<bool>()),
        // preload (None: clearance design), contact angle (deg), mu_c, load mass (kg)
        (
            prop::option::of(100.0..5000.0f64),
            30.0..60.0f64,
            0.1..0.5f64,
            0.0..2.5f64,
        ),
    )
        .prop_map(
            |(
                d_r,
                t,
                pitch,
                rollers,
                threads,
                (b, sd, s, seed),
                (len, damp, friction),
                (pre, alpha, mu_c, load_mass),
            )| {
                let d_s = t as f64 * d_r;
                Inputs {
                    d_s,
                    d_r,
                    d_n: d_s + 2.0 * d_r,
                    pitch,
                    starts_screw: t + 2,
                    rollers,
                    threads_per_roller: threads,
                    clearance: if pre.is_some() { 0.0 } else { b },
                    preload: pre.unwrap_or(0.0),
                    sd,
                    slide_roll: s,
                    seed,
                    screw_length: len,
                    damping_ratio: damp,
                    friction,
                    contact_angle: alpha.to_radians(),
                    mu_c,
                    mu_s: mu_c + 0.2,
                    load_mass,
                    nut_outer_diameter: 1.5 * (d_s + 2.0 * d_r),
                    ..Inputs::default()
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    #[test]
    fn random_valid_configs_build_and_run(inp in valid_inputs(), load in 100.0..20_000.0f64) {
        let p = Params::resolve(inp).expect("valid by construction");
        let model = Model::new(&p, 0);
        let setup = step::StepSetup { omega: 30.0, load_n: load, t_end: 1e-3, ramp_s: 0.0, samples: 50 };
        // Inside this physically sensible range every run must succeed with finite outputs.
        let r = step::run(&model, &setup, &default_options(&model));
        prop_assert!(r.is_ok(), "run failed: {}", r.unwrap_err());
        let r = r.unwrap();
        prop_assert!(r.v_nut.iter().all(|v| v.is_finite()));
        prop_assert!(r.steady_mean_velocity.is_finite());
        prop_assert!(r.friction.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn config_parser_never_panics_on_arbitrary_text(text in "\\PC{0,200}") {
        let _ = Inputs::from_toml(&text).map(Params::resolve);
    }

    #[test]
    fn config_parser_never_panics_on_key_value_noise(
        key in prop::sample::select(vec!["d_s", "d_r", "d_n", "pitch", "clearance", "preload", "sd", "seed",
            "rollers", "threads_per_roller", "starts_screw", "contact_angle", "slide_roll", "lead", "t",
            "k_contact_screw", "mass_nut", "damping_ratio", "friction", "bogus"]),
        value in prop::sample::select(vec!["0", "-1", "1e308", "nan", "inf", "\"0.02mm\"", "\"IT7\"", "\"x\"",
            "true", "[1, 2]", "{a = 1}", "18446744073709551615", "-9223372036854775808", "1e-300", "\"\""]),
    ) {
        let text = format!("{key} = {value}\n");
        if let Err(e) = Inputs::from_toml(&text).and_then(Params::resolve) {
            let line = e.to_string();
            prop_assert!(!line.contains('\n'), "{line}");
        }
    }
}

/// Fuzzing of the config parser over raw bytes. CI runs 512 cases; a long run is
/// `ROLLERSCREW_FUZZ_CASES=3000000 cargo test --release --test suite proptest_configs::fuzz_` (see
/// docs/performance.md for the recorded 10-minute run).
#[test]
fn fuzz_config_parser_over_raw_bytes() {
    let cases = std::env::var("ROLLERSCREW_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(512u32);
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    // Bytes biased towards TOML syntax and the config's own keys, so the parser gets past the
    // first token often.
    let token = prop::sample::select(vec![
        "d_s",
        "clearance",
        "preload",
        "sd",
        "rollers",
        "=",
        " ",
        "\n",
        "\"",
        "[",
        "]",
        "{",
        "}",
        ",",
        ".",
        "0",
        "1",
        "-",
        "e",
        "9",
        "mm",
        "um",
        "kN",
        "IT5",
        "nan",
        "inf",
        "true",
        "#",
        "'",
        "\\",
        "design_limits",
    ]);
    let strategy = prop::collection::vec(
        prop_oneof![token.prop_map(|t| t.as_bytes().to_vec()), any::<Vec<u8>>()],
        0..40,
    );
    runner
        .run(&strategy, |chunks| {
            let bytes: Vec<u8> = chunks.concat();
            let text = String::from_utf8_lossy(&bytes);
            if let Err(e) = Inputs::from_toml(&text).and_then(Params::resolve) {
                prop_assert!(!e.to_string().contains('\n'));
            }
            Ok(())
        })
        .unwrap();
}
