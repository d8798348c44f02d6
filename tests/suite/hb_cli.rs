//! Bad input of `frf` and `stiffness --sweep` (CONTRACT.md, "Common rules"), in the style of
//! tests/suite/cli_bad_input.rs: exit status 2, nothing on stdout, one stderr line naming the flag.
//! Plus a positive check that `stiffness --sweep` lists its points in sweep order.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rollerscrew");

fn bad(args: &[&str], flag: &str) {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .expect("run the binary");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?}: stdout not empty");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: {err}");
    assert!(
        lines[0].contains(flag),
        "{args:?}: `{}` lacks {flag}",
        lines[0]
    );
}

#[test]
fn harmonics_above_the_limit() {
    bad(
        &[
            "frf",
            "--freqs",
            "10:100",
            "--amplitude",
            "1kN",
            "--harmonics",
            "33",
            "--json",
        ],
        "--harmonics",
    );
}

#[test]
fn harmonics_zero() {
    bad(
        &[
            "frf",
            "--freqs",
            "10:100",
            "--amplitude",
            "1kN",
            "--harmonics",
            "0",
            "--json",
        ],
        "--harmonics",
    );
}

#[test]
fn range_the_wrong_way_round() {
    bad(
        &["frf", "--freqs", "100:10", "--amplitude", "1kN", "--json"],
        "--freqs",
    );
}

#[test]
fn grid_form_refused() {
    bad(
        &["frf", "--freqs", "10:100:5", "--amplitude", "1kN", "--json"],
        "--freqs",
    );
}

#[test]
fn list_refused() {
    bad(
        &["frf", "--freqs", "10,100", "--amplitude", "1kN", "--json"],
        "--freqs",
    );
}

#[test]
fn at_outside_the_range() {
    bad(
        &[
            "frf",
            "--freqs",
            "10:100",
            "--amplitude",
            "1kN",
            "--at",
            "500",
            "--json",
        ],
        "--at",
    );
}

#[test]
fn sweep_direction_unknown() {
    bad(
        &[
            "stiffness",
            "--freqs",
            "100",
            "--amplitude",
            "1kN",
            "--sweep",
            "sideways",
            "--json",
        ],
        "--sweep",
    );
}

#[test]
fn sweep_lists_points_in_sweep_order() {
    let out = Command::new(BIN)
        .args([
            "--preload",
            "2kN",
            "stiffness",
            "--freqs",
            "100,300,200",
            "--amplitude",
            "1kN",
            "--mean-load",
            "4kN",
            "--sweep",
            "down",
            "--json",
        ])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let fs: Vec<f64> = v["points"]
        .as_array()
        .expect("points")
        .iter()
        .map(|p| p["f"].as_f64().expect("f"))
        .collect();
    assert_eq!(fs, vec![300.0, 200.0, 100.0]);
}

/// The `frf` JSON of `args` (exit 0).
fn frf_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .expect("run the binary");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// The third wave's contract on `frf --json`: every point (and every `at` solution) lies in
/// [lo, hi] with finite f, k, k_elastic, k_pp and phase (non-null), or the result says
/// `converged: false` with a `reason`; `stable` is a bool or null, never anything else.
fn assert_honest(v: &serde_json::Value, lo: f64, hi: f64) {
    let converged = v["converged"].as_bool().expect("converged is a bool");
    let mut outside = Vec::new();
    for p in v["points"]
        .as_array()
        .expect("points")
        .iter()
        .chain(v["at"].as_array().expect("at"))
    {
        let fin = ["f", "k", "k_elastic", "k_pp", "phase"]
            .iter()
            .all(|key| p[key].as_f64().is_some_and(f64::is_finite));
        let f = p["f"].as_f64().unwrap_or(f64::NAN);
        if !fin || !(lo * (1.0 - 1e-9)..=hi * (1.0 + 1e-9)).contains(&f) {
            outside.push(p.clone());
        }
        assert!(p["stable"].is_boolean() || p["stable"].is_null(), "{p}");
    }
    if converged {
        assert!(
            outside.is_empty(),
            "converged with points outside: {outside:?}"
        );
    } else {
        assert!(
            v["reason"].as_str().is_some_and(|r| !r.is_empty()),
            "unconverged without a reason"
        );
    }
    // Whatever the verdict, the points themselves stay in the range: the branch is cut.
    assert!(outside.is_empty(), "points outside the range: {outside:?}");
}

/// `stable` is null where stability was not computed (`--no-stability`) and a bool where it
/// was, on a held screw's harmonic-balance branch (2 kN preload, 8 +- 1 kN).
#[test]
fn stable_is_null_where_not_computed() {
    let args = |extra: Option<&'static str>| {
        let mut a = vec![
            "--preload",
            "2kN",
            "frf",
            "--freqs",
            "100:200",
            "--amplitude",
            "1kN",
            "--mean-load",
            "8kN",
            "--harmonics",
            "2",
            "--json",
        ];
        a.extend(extra);
        a
    };
    let without = frf_json(&args(Some("--no-stability")));
    let with = frf_json(&args(None));
    for (v, computed) in [(&without, false), (&with, true)] {
        assert_honest(v, 100.0, 200.0);
        let pts = v["points"].as_array().expect("points");
        assert!(pts.len() > 3, "{v}");
        for p in pts {
            if computed {
                assert!(p["stable"].is_boolean(), "{p}");
                assert!(
                    p["max_multiplier"].as_f64().is_some_and(f64::is_finite),
                    "{p}"
                );
            } else {
                assert!(p["stable"].is_null(), "{p}");
                assert!(p["max_multiplier"].is_null(), "{p}");
            }
            assert!(p["perturbation_growth"].is_null(), "{p}");
        }
    }
}
