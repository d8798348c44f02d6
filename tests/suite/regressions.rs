//! Regression tests of faults found in review: unsorted frequency lists, preloaded friction,
//! config-only preload, headline numbers from converged points only, a closed stdout pipe.

use crate::common::agreement::agrees;
use crate::common::page_settings;
use page_settings::page_settings;

use rollerscrew::experiments::{default_options, friction, stiffness};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use serde_json::Value;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_rollerscrew");

fn json(args: &[&str]) -> Value {
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{:?}: {}",
        args,
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn peak_does_not_depend_on_the_order_of_the_frequency_list() {
    let a = json(&[
        "stiffness",
        "--freqs",
        "1000,1300,1600,1800,2000",
        "--amplitude",
        "16000",
        "--json",
    ]);
    let b = json(&[
        "stiffness",
        "--freqs",
        "1800,1000,2000,1600,1300",
        "--amplitude",
        "16000",
        "--json",
    ]);
    assert_eq!(a["peak_f"], b["peak_f"]);
    assert_eq!(a["max_k"], b["max_k"]);
    assert!(
        a["peak_f"].is_f64(),
        "an interior maximum exists near the torsion mode: {a}"
    );
}

#[test]
fn headline_maximum_ignores_points_at_the_cycle_limit() {
    let v = json(&[
        "stiffness",
        "--freqs",
        "100,300,5000",
        "--amplitude",
        "16000",
        "--max-cycles",
        "3",
        "--json",
    ]);
    let pts = v["points"].as_array().unwrap();
    let best_converged = pts
        .iter()
        .filter(|p| p["converged"].as_bool().unwrap())
        .map(|p| p["k"].as_f64().unwrap())
        .fold(f64::NAN, f64::max);
    assert!(
        pts.iter().any(|p| !p["converged"].as_bool().unwrap()),
        "5 kHz stops at 3 cycles"
    );
    assert_eq!(v["max_k"].as_f64().unwrap(), best_converged);
}

#[test]
fn preloaded_friction_settles_with_the_preload_normal_force() {
    // With a preload the LuGre normal force is the preload's flank load plus the load share,
    // so the response time grows with the preload (3 mu_c F_nk / (k0 v_SR)).
    let run = |preload: f64| {
        let p = Params::resolve(Inputs {
            clearance: 0.0,
            preload,
            sd: 0.0,
            error_model: rollerscrew::params::ErrorModel::Paper,
            ..Inputs::default()
        })
        .unwrap();
        let m = Model::new(&p, 0);
        friction::run(
            &m,
            62.8,
            1600.0,
            friction::Length::Physics { horizon: 4.0 },
            &default_options(&m),
        )
        .unwrap()
    };
    let (a, b) = (run(1000.0), run(5000.0));
    for r in [&a, &b] {
        assert!(
            // measured 0.0227, tolerance 0.2
            agrees(r.response_time / r.predicted_response_time - 1.0, 0.2),
            "{r:?}"
        );
    }
    assert!(
        b.response_time > 2.0 * a.response_time,
        "{} vs {}",
        b.response_time,
        a.response_time
    );
    assert!(b.steady_friction > 2.0 * a.steady_friction);
}

#[test]
fn a_config_with_only_a_preload_ignores_the_default_clearance() {
    let inp = Inputs::from_toml("preload = 500\n").unwrap();
    assert_eq!(inp.clearance, 0.0);
    assert!(Params::resolve(inp).is_ok());
    assert!(
        Params::resolve(Inputs::from_toml("preload = 500\nclearance = 1e-5\n").unwrap()).is_err()
    );
}

#[test]
fn refined_peak_of_an_unsorted_list_equals_that_of_the_sorted_one() {
    let p = Params::default_set();
    let m = Model::new(&p, 0);
    let setup = stiffness::StiffnessSetup::default();
    let freqs = [1300.0, 1750.0, 2000.0];
    let mut pts = stiffness::sweep(&m, &freqs, &setup, &default_options(&m), None).unwrap();
    let sorted = stiffness::refined_peak(&pts);
    pts.swap(0, 2);
    assert_eq!(stiffness::refined_peak(&pts), sorted);
}

#[test]
fn a_closed_stdout_pipe_is_not_a_crash() {
    let mut child = Command::new(BIN)
        .args(["params"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away at once, like `| head -0`
    let out = child.wait_with_output().unwrap();
    assert_ne!(
        out.status.code(),
        Some(101),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs `report --quiet` with config text `config` in a fresh scratch directory named after
/// `tag`; returns the scratch directory, the report directory and the process output.
fn report_with_config(
    tag: &str,
    config: &str,
) -> (std::path::PathBuf, std::path::PathBuf, std::process::Output) {
    let dir = std::env::temp_dir().join(format!("rollerscrew-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, config).unwrap();
    let out = dir.join("rep");
    let o = Command::new(BIN)
        .arg("--config")
        .arg(&cfg)
        .args(["report", "--quiet", "--no-cache", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    (dir, out, o)
}

#[test]
fn a_report_without_friction_runs_and_says_so() {
    // The config path (`friction = false` in TOML) into the campaign and the page, on reduced
    // settings: the check is on what the page says, not on the numbers (issue 25 item 8).
    let inputs = Inputs::from_toml("friction = false\n").expect("config parses");
    let p = Params::resolve(inputs).expect("resolves");
    let s = page_settings(&p);
    let pb = indicatif::ProgressBar::hidden();
    let t0 = std::time::Instant::now();
    let study = rollerscrew::review::run(&p, &s, &pb).expect("campaign");
    let out = std::env::temp_dir().join(format!("rollerscrew-nofriction-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let staging = rollerscrew::report::io::Staging::new(&out).expect("staging");
    rollerscrew::report::write(&study, staging, t0, &pb).expect("report written");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("Not run: friction is switched off"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_report_with_bad_input_writes_nothing() {
    let (dir, _, o) = report_with_config("badreport", "d_n = 0.04\n");
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 1, "only the config remains: {left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 11: the extrapolated grades IT8 and IT9 are accepted, with the S_d of MODEL.md
/// section 4 (ISO 286 widths 33 and 52 um at 18-30 mm times the paper's ratio of about 0.052).
#[test]
fn grades_it8_and_it9_resolve_to_the_extrapolated_sd() {
    for (grade, iso_um) in [("IT8", 33.0), ("IT9", 52.0)] {
        let sd = rollerscrew::params::parse_error_sd("sd", grade).expect("known grade");
        let expected = 0.052 * iso_um * 1e-6;
        assert!(
            // measured 0.00932, tolerance 0.02
            agrees(sd / expected - 1.0, 0.02),
            "{grade}: {sd} against {expected}"
        );
    }
    assert!(rollerscrew::params::parse_error_sd("sd", "IT10").is_err());
}
