//! The binary's handling of bad input (CONTRACT.md, "Common rules"): every case exits with
//! status 2, prints exactly one line on stderr naming the field or flag, and nothing on stdout.
//! Plus positive checks of the config round trip and the unit suffixes.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

const BIN: &str = env!("CARGO_BIN_EXE_rollerscrew");

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A config file in the temp directory, removed on drop.
struct TempConfig(PathBuf);

impl TempConfig {
    fn new(text: &str) -> TempConfig {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("rollerscrew-cli-{}-{n}.toml", std::process::id()));
        std::fs::write(&path, text).expect("write temp config");
        TempConfig(path)
    }
}

impl Drop for TempConfig {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn run(args: &[&str], config: Option<&str>) -> Output {
    let cfg = config.map(TempConfig::new);
    let mut cmd = Command::new(BIN);
    if let Some(c) = &cfg {
        cmd.arg("--config").arg(&c.0);
    }
    cmd.args(args).output().expect("run the binary")
}

/// Words of a message: identifiers and flags, split at everything else.
fn tokens(line: &str) -> Vec<&str> {
    line.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '-'))
        .filter(|t| !t.is_empty())
        .collect()
}

/// One bad-input case: `args` (a config text is written to a temp file and passed with
/// `--config`), expecting status 2, nothing on stdout and one stderr line that contains one
/// of `names` as a word and, when given, one of `reasons` (case-insensitive substrings).
/// `note` explains a known failure.
struct Case<'a> {
    args: &'a [&'a str],
    config: Option<&'a str>,
    names: &'a [&'a str],
    reasons: &'a [&'a str],
    note: &'a str,
}

impl Case<'_> {
    fn check(&self) {
        let out = run(self.args, self.config);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let stdout = String::from_utf8_lossy(&out.stdout);
        let what = format!(
            "args {:?}, config {:?}: status {:?}, stderr {:?}, stdout {:?}{}",
            self.args,
            self.config,
            out.status.code(),
            stderr,
            stdout,
            if self.note.is_empty() {
                String::new()
            } else {
                format!("\n  NOTE: {}", self.note)
            }
        );
        assert_eq!(out.status.code(), Some(2), "expected exit status 2; {what}");
        assert!(stdout.is_empty(), "expected nothing on stdout; {what}");
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(
            lines.len(),
            1,
            "expected exactly one line on stderr; {what}"
        );
        let line = lines[0];
        let words = tokens(line);
        assert!(
            self.names.iter().any(|n| words.contains(n)),
            "the error line does not name any of {:?}; {what}",
            self.names
        );
        if !self.reasons.is_empty() {
            let low = line.to_lowercase();
            assert!(
                self.reasons.iter().any(|r| low.contains(&r.to_lowercase())),
                "the error line gives none of the reasons {:?}; {what}",
                self.reasons
            );
        }
    }
}

fn case(args: &[&str], config: Option<&str>, names: &[&str]) {
    Case {
        args,
        config,
        names,
        reasons: &[],
        note: "",
    }
    .check();
}

const PARAMS: &[&str] = &["params", "--json"];

macro_rules! config_cases {
    ($($name:ident: $text:expr => $names:expr $(, reasons $reasons:expr)?;)*) => {
        $(
            #[test]
            fn $name() {
                #[allow(unused_mut, unused_assignments)]
                let mut reasons: &[&str] = &[];
                $(reasons = $reasons;)?
                Case { args: PARAMS, config: Some($text), names: $names, reasons, note: "" }.check();
            }
        )*
    };
}

macro_rules! flag_cases {
    ($($name:ident: $args:expr => $names:expr $(, note $note:expr)?;)*) => {
        $(
            #[test]
            fn $name() {
                #[allow(unused_mut, unused_assignments)]
                let mut note = "";
                $(note = $note;)?
                Case { args: $args, config: None, names: $names, reasons: &[], note }.check();
            }
        )*
    };
}

config_cases! {
    unknown_config_field: "bogus = 1\n" => &["bogus"];
    error_model_unknown: "error_model = \"iso\"\n" => &["error_model"];
    accuracy_class_not_a_class: "accuracy_class = 4\n" => &["accuracy_class"];
    error_component_negative: "[error_components]\nnut_eccentricity = -1e-6\n" => &["nut_eccentricity"], reasons &["negative"];
    error_component_unknown: "[error_components]\npitch_error = 1e-6\n" => &["pitch_error"];
    error_components_on_the_paper_model: "error_model = \"paper\"\n[error_components]\nlead_drift = 1e-5\n" => &["error_components"];
    screw_alignment_unknown: "screw_alignment = \"loose\"\n" => &["screw_alignment"];
    malformed_toml_value: "d_s = \n" => &["d_s", "config"];
    malformed_toml_structure: "[[[\n" => &["config"];
    duplicate_key: "d_s = 0.0195\nd_s = 0.0195\n" => &["d_s"];
    wrong_type_count: "rollers = \"five\"\n" => &["rollers"];
    wrong_type_bool: "friction = 3\n" => &["friction"];
    wrong_type_length_text: "d_s = \"abc\"\n" => &["d_s"];
    negative_count: "rollers = -1\n" => &["rollers"];
    contact_angle_zero: "contact_angle = 0.0\n" => &["contact_angle"];
    contact_angle_ninety_degrees: "contact_angle = 1.5707963267948966\n" => &["contact_angle"];
    contact_angle_negative: "contact_angle = -0.5\n" => &["contact_angle"];
    contact_angle_nan: "contact_angle = nan\n" => &["contact_angle"];
    clearance_negative: "clearance = -1e-6\n" => &["clearance"], reasons &["negative"];
    clearance_absurd: "clearance = 1.0\n" => &["clearance"];
    preload_negative_no_clearance: "clearance = 0.0\npreload = -5.0\n" => &["preload"], reasons &["negative"];
    sd_negative: "sd = -1e-7\n" => &["sd"], reasons &["negative"];
    sd_unknown_grade: "sd = \"IT10\"\n" => &["sd"];
    slide_roll_one: "slide_roll = 1.0\n" => &["slide_roll"];
    slide_roll_above_one: "slide_roll = 1.5\n" => &["slide_roll"];
    rollers_zero: "rollers = 0\n" => &["rollers"];
    threads_per_roller_zero: "threads_per_roller = 0\n" => &["threads_per_roller"];
    nut_diameter_inconsistent: "d_n = 0.04\n" => &["d_n"];
    starts_inconsistent: "starts_screw = 4\n" => &["starts_screw"];
    lead_disagrees: "lead = 0.012\n" => &["lead"];
    helix_angle_disagrees: "helix_angle = 0.2\n" => &["helix_angle"];
    t_disagrees: "t = 2.5\n" => &["t"];
    clearance_and_preload_in_config: "clearance = 2e-5\npreload = 1000.0\n" => &["preload", "clearance"];
}

#[test]
fn preload_negative() {
    // With the default clearance, a negative preload must be reported as negative, not as
    // "both clearance and preload non-zero".
    Case {
        args: PARAMS,
        config: Some("preload = -5.0\n"),
        names: &["preload"],
        reasons: &["negative"],
        note: "",
    }
    .check();
}

/// Every user override of a computed quantity: NaN, infinity, zero or negative (where it must be
/// positive) and an absurd 1e300.
#[test]
fn non_physical_overrides() {
    for field in [
        "k_contact_screw",
        "k_contact_nut",
        "k_torsion",
        "k_compression",
        "mass_nut",
        "mass_roller",
        "mass_screw_axial",
        "inertia_screw",
        "inertia_roller",
        "inertia_screw_eq",
        "c_contact_screw",
        "c_contact_nut",
        "c_torsion",
        "c_compression",
        "lugre_vs",
        "lugre_k0",
        "lugre_k1",
        "lugre_k2",
        "normal_force_floor",
        "omega_sign",
        "nut_outer_diameter",
        "roller_length",
        "thrust_bearing_stiffness",
        "load_mass",
        "damping_ratio",
        "damping_ramp",
        "mu_c",
        "mu_s",
        "mu_r",
    ] {
        for v in ["nan", "inf", "-1.0", "1e300"] {
            case(PARAMS, Some(&format!("{field} = {v}\n")), &[field]);
        }
    }
}

/// NaN, infinity, zero, negative and an absurd value for each positive size or material constant.
#[test]
fn non_physical_sizes_and_materials() {
    for (field, absurd) in [
        ("d_s", "10.0"),
        ("d_r", "5.0"),
        ("pitch", "1.0"),
        ("screw_length", "1e3"),
        ("youngs_modulus", "1e15"),
        ("density", "1e6"),
    ] {
        for v in ["nan", "inf", "-inf", "0.0", "-1.0", absurd] {
            case(PARAMS, Some(&format!("{field} = {v}\n")), &[field]);
        }
    }
}

flag_cases! {
    clearance_unknown_unit: &["--clearance", "2in", "params", "--json"] => &["--clearance"];
    clearance_flag_negative: &["--clearance=-1e-6", "params", "--json"] => &["--clearance", "clearance"];
    clearance_flag_negative_space_form: &["--clearance", "-1e-6", "params", "--json"] => &["--clearance"];
    preload_flag_negative: &["--preload=-5", "params", "--json"] => &["--preload", "preload"];
    sd_flag_negative: &["--sd=-1e-7", "params", "--json"] => &["--sd", "sd"];
    slide_roll_flag_one: &["--slide-roll", "1", "params", "--json"] => &["--slide-roll", "slide_roll"];
    preload_and_clearance_flags: &["--preload", "1000", "--clearance", "1e-5", "params", "--json"]
        => &["--preload", "--clearance"];
    seed_negative: &["--seed", "-1", "params", "--json"] => &["--seed"];
    seed_negative_equals_form: &["--seed=-1", "params", "--json"] => &["--seed"];
    seed_not_a_number: &["--seed", "abc", "params", "--json"] => &["--seed"];
    unknown_flag: &["--bogus", "params", "--json"] => &["--bogus"];
    unknown_flag_after_command: &["params", "--bogus", "--json"] => &["--bogus"];
    unknown_command: &["bogus"] => &["bogus"];
    missing_config_file: &["--config", "/nonexistent/rollerscrew.toml", "params", "--json"] => &["--config"];
    omega_not_a_number: &["kinematics", "--omega", "abc", "--json"] => &["--omega"];
    step_t_end_zero: &["step", "--omega", "62.8", "--load", "16000", "--t-end", "0", "--json"] => &["--t-end"];
    step_load_unknown_unit: &["step", "--omega", "62.8", "--load", "16MN", "--json"] => &["--load"];
    freqs_empty: &["stiffness", "--freqs", ",", "--amplitude", "100", "--json"] => &["--freqs"];
    freqs_zero: &["stiffness", "--freqs", "0,100", "--amplitude", "100", "--json"] => &["--freqs"];
    freqs_negative: &["stiffness", "--freqs", "-5", "--amplitude", "100", "--json"] => &["--freqs"];
    freqs_bad_log_range: &["stiffness", "--freqs", "100:10:5", "--amplitude", "100", "--json"] => &["--freqs"];
    amplitude_zero: &["stiffness", "--freqs", "100", "--amplitude", "0", "--json"] => &["--amplitude"];
    mean_load_not_a_number: &["stiffness", "--freqs", "100", "--amplitude", "10", "--mean-load", "abc", "--json"]
        => &["--mean-load"];
    samples_zero: &["errors", "--load", "1000", "--samples", "0", "--json"] => &["--samples"];
    friction_no_sliding: &["friction", "--omega", "0", "--load", "1600", "--json"] => &["--omega"];
    compare_amplitude_negative: &["compare", "--freqs", "100", "--amplitude", "-1", "--mean-load", "1000", "--json"]
        => &["--amplitude"];
    errors_load_zero: &["errors", "--load", "0", "--json"] => &["--load"];
    load_absurd: &["step", "--omega", "62.8", "--load", "1e12", "--json"] => &["--load"];
    omega_absurd: &["kinematics", "--omega", "1e308", "--json"] => &["--omega"];
    freqs_absurd: &["stiffness", "--freqs", "1e6", "--amplitude", "100", "--json"] => &["--freqs"];
    t_end_absurd: &["step", "--omega", "62.8", "--load", "100", "--t-end", "1e6", "--json"] => &["--t-end"];
    slide_roll_zero_friction: &["--slide-roll", "0", "friction", "--omega", "62.8", "--load", "1600", "--json"]
        => &["slide_roll"];
    ramp_longer_than_run: &["step", "--omega", "62.8", "--load", "100", "--t-end", "0.01", "--ramp", "0.01", "--json"]
        => &["--ramp"];
}

// ---------------------------------------------------------------------------------------------
// Positive checks
// ---------------------------------------------------------------------------------------------

fn json_of(args: &[&str], config: Option<&str>) -> Value {
    let out = run(args, config);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: stdout is not one JSON object ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Same keys, numbers equal within `rel`, everything else identical.
fn assert_same(a: &Value, b: &Value, rel: f64, what: &str) {
    let (ma, mb) = (a.as_object().unwrap(), b.as_object().unwrap());
    let mut ka: Vec<_> = ma.keys().collect();
    let mut kb: Vec<_> = mb.keys().collect();
    ka.sort();
    kb.sort();
    assert_eq!(ka, kb, "{what}: different keys");
    for (k, va) in ma {
        let vb = &mb[k];
        if va.is_object() && vb.is_object() {
            assert_same(va, vb, rel, &format!("{what}: {k}"));
            continue;
        }
        match (va.as_f64(), vb.as_f64()) {
            (Some(x), Some(y)) => assert!(
                (x - y).abs() <= rel * x.abs().max(y.abs()),
                "{what}: {k} = {x} vs {y}"
            ),
            _ => assert_eq!(va, vb, "{what}: {k}"),
        }
    }
}

#[test]
fn params_json_round_trips_as_config() {
    for flags in [
        &[][..],
        &["--preload", "1.5kN", "--sd", "IT7", "--seed", "9"][..],
    ] {
        let args: Vec<&str> = flags.iter().copied().chain(["params", "--json"]).collect();
        let mut first = json_of(&args, None);
        let toml_text = toml::to_string(&first).expect("the params JSON converts to TOML");
        let mut second = json_of(PARAMS, Some(&toml_text));
        // The annotation groups say what the config gave: fed back, the resolved set gives
        // every key, so nothing is derived the second time; the units are the same.
        let derived = second.as_object_mut().unwrap().remove("derived").unwrap();
        assert_eq!(derived, serde_json::json!({}));
        for g in ["inputs", "derived"] {
            first.as_object_mut().unwrap().remove(g);
            second.as_object_mut().unwrap().remove(g);
        }
        assert_eq!(
            first, second,
            "params --json fed back as a config (flags {flags:?}) changed the resolved set"
        );
    }
}

#[test]
fn clearance_suffix_equals_si() {
    let mm = json_of(&["--clearance", "0.02mm", "params", "--json"], None);
    let si = json_of(&["--clearance", "2e-5", "params", "--json"], None);
    let um = json_of(&["--clearance", "20um", "params", "--json"], None);
    assert_same(&mm, &si, 1e-12, "--clearance 0.02mm vs 2e-5");
    assert_same(&um, &si, 1e-12, "--clearance 20um vs 2e-5");
    let c = si["clearance"].as_f64().unwrap();
    assert!((c - 2e-5).abs() < 1e-18, "clearance {c}");
    // The suffix really was applied: a different clearance gives a different echo.
    let other = json_of(&["--clearance", "0.03mm", "params", "--json"], None);
    assert!((other["clearance"].as_f64().unwrap() - 3e-5).abs() < 1e-18);
}

#[test]
fn preload_flag_sets_clearance_zero_in_the_echo() {
    for cmd in [&["params", "--json"][..], &["kinematics", "--json"][..]] {
        let args: Vec<&str> = ["--preload", "1kN"]
            .into_iter()
            .chain(cmd.iter().copied())
            .collect();
        let v = json_of(&args, None);
        assert_eq!(
            v["clearance"].as_f64(),
            Some(0.0),
            "{cmd:?}: clearance echo {}",
            v["clearance"]
        );
        assert_eq!(
            v["preload"].as_f64(),
            Some(1000.0),
            "{cmd:?}: preload echo {}",
            v["preload"]
        );
        for k in ["sd", "seed", "slide_roll"] {
            assert!(v.get(k).is_some(), "{cmd:?}: echo key {k} missing");
        }
    }
}
