//! The same seed gives the same JSON whatever the thread count (CONTRACT.md, common rules), and
//! the seed does reach the machining errors.

use std::process::Command;

/// Runs the binary with `threads` rayon threads; returns stdout, asserting success.
fn run(threads: &str, args: &[&str]) -> Vec<u8> {
    let out = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("run rollerscrew");
    assert!(
        out.status.success(),
        "rollerscrew {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!out.stdout.is_empty());
    // One JSON object.
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert!(v.is_object());
    out.stdout
}

const STIFFNESS: &[&str] = &[
    "stiffness",
    "--freqs",
    "50,200,800",
    "--amplitude",
    "16000",
    "--json",
];
const ERRORS: &[&str] = &["errors", "--load", "1000", "--samples", "50", "--json"];

#[test]
fn stiffness_json_is_identical_with_one_and_two_threads() {
    let a = run("1", STIFFNESS);
    let b = run("2", STIFFNESS);
    assert_eq!(
        String::from_utf8_lossy(&a),
        String::from_utf8_lossy(&b),
        "stiffness output depends on the thread count"
    );
}

#[test]
fn errors_json_is_identical_with_one_and_two_threads() {
    let a = run("1", ERRORS);
    let b = run("2", ERRORS);
    assert_eq!(
        String::from_utf8_lossy(&a),
        String::from_utf8_lossy(&b),
        "errors output depends on the thread count"
    );
}

#[test]
fn a_different_seed_gives_different_errors() {
    let mut seeded: Vec<&str> = ERRORS.to_vec();
    seeded.extend(["--seed", "2"]);
    let a = run("2", ERRORS);
    let b = run("2", &seeded);
    let va: serde_json::Value = serde_json::from_slice(&a).unwrap();
    let vb: serde_json::Value = serde_json::from_slice(&b).unwrap();
    assert_eq!(va["seed"], 1);
    assert_eq!(vb["seed"], 2);
    assert_ne!(
        va["ratio_mean"], vb["ratio_mean"],
        "the seed does not change the draws"
    );
    // Without errors the largest penetration does not depend on the seed.
    assert_eq!(va["delta_max"], vb["delta_max"]);
}
