//! Issue 15: the FMI 2.0 co-simulation FMU, checked by FMPy (the reference FMI client).
//!
//! The FMU is built by the binary (`rollerscrew fmu --out FILE`); every check runs the Python
//! driver `tests/fmpy/fmpy_checks.py` in FMPy 0.3.32 and asserts here, against values derived
//! in this file (the kinematic velocity from the lead, the first harmonic by a projection
//! written here) or computed by the crate's own library calls (the step run, the stiffness
//! point). FMPy comes from `scripts/install-fmpy` (run by the README's test command
//! `scripts/test`, and by this file when the virtual environment is missing); if it cannot be
//! installed these tests fail, they never skip. The FMU's shared library comes from
//! `cargo build --release --lib` (run by `scripts/test`); a missing or stale one fails the tests.

use crate::common::agreement::agrees;
use crate::common::python;
use python::python;

use rollerscrew::experiments::{default_options, step, stiffness};
use rollerscrew::model::Model;
use rollerscrew::params::Params;
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, MutexGuard, OnceLock};

/// The checks run one at a time: the speed benchmark must not share the 2 cores with them.
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The FMU of the embedded default, written once by the binary.
fn fmu() -> &'static Path {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rollerscrew-issue15.fmu");
        let out = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
            .args(["fmu", "--out"])
            .arg(&path)
            .arg("--json")
            .output()
            .expect("the binary runs");
        assert!(
            out.status.success(),
            "rollerscrew fmu failed (the README's test command scripts/test builds the shared library first): {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
        assert_eq!(v["path"], path.display().to_string());
        path
    })
}

/// Runs FMPy check `name` with `args` on the default FMU.
fn check(name: &str, args: Value) -> Value {
    check_on(fmu(), name, args)
}

/// Runs FMPy check `name` with `args` on `fmu`; the host process must end normally with one
/// JSON object.
fn check_on(fmu: &Path, name: &str, args: Value) -> Value {
    let out = Command::new(python())
        .arg(root().join("tests/fmpy/fmpy_checks.py"))
        .arg(name)
        .arg(fmu)
        .arg(args.to_string())
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "FMPy check {name} failed (status {:?}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let last = text.lines().last().unwrap_or("");
    let v: Value = serde_json::from_str(last)
        .unwrap_or_else(|e| panic!("check {name}: no JSON ({e}): {text}"));
    assert_eq!(v["fmpy_version"], "0.3.32");
    v
}

fn column(v: &Value, name: &str) -> Vec<f64> {
    v["columns"][name]
        .as_array()
        .unwrap_or_else(|| panic!("no column {name}"))
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// Largest |a - b| over the largest |b|: the relative deviation of trajectory a from b.
fn trajectory_deviation(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn validate_reports_nothing_and_dump_lists_every_variable_with_its_unit() {
    let _g = serial();
    let v = check("describe", json!({}));
    assert_eq!(v["problems"], json!([]), "validate_fmu: {}", v["problems"]);
    assert_eq!(v["fmi_version"], "2.0");
    assert_eq!(v["co_simulation"], true);
    let dump = v["dump"].as_str().unwrap();
    let vars = v["variables"].as_array().unwrap();
    let find = |name: &str| {
        vars.iter()
            .find(|x| x["name"] == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    };
    // Inputs and outputs of the issue, with their SI units.
    for (name, causality, unit) in [
        ("omega_in", "input", "rad/s"),
        ("F_a", "input", "N"),
        ("x_nut", "output", "m"),
        ("v_nut", "output", "m/s"),
        ("omega_s", "output", "rad/s"),
        ("x", "output", "m"),
        ("F_friction", "output", "N"),
        ("T_friction", "output", "N.m"),
    ] {
        let x = find(name);
        assert_eq!(x["causality"], causality, "{name}");
        assert_eq!(x["unit"], unit, "{name}");
        assert!(
            !x["description"].as_str().unwrap_or("").is_empty(),
            "{name}"
        );
        let line = dump
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("dump does not list {name}:\n{dump}"));
        assert!(line.split_whitespace().any(|w| w == unit), "{line}");
    }
    let flanks = find("flanks_in_contact");
    assert_eq!(flanks["causality"], "output");
    assert_eq!(flanks["type"], "Integer");
    // Parameters: the main config fields, fixed, with their units; the seed an Integer in
    // 0..2^31-1; start values those of the embedded default.
    let p = Params::default_set();
    for (name, unit, start) in [
        ("clearance", Some("m"), p.inputs.clearance),
        ("preload", Some("N"), p.inputs.preload),
        ("sd", Some("m"), p.inputs.sd),
        ("load_mass", Some("kg"), p.inputs.load_mass),
        ("mu_c", Some("1"), p.inputs.mu_c),
        ("mu_s", Some("1"), p.inputs.mu_s),
        ("lugre_k0", Some("N/m"), p.inputs.lugre_k0),
        ("lugre_vs", Some("m/s"), p.inputs.lugre_vs),
        ("seed", None, p.inputs.seed as f64),
    ] {
        let x = find(name);
        assert_eq!(x["causality"], "parameter", "{name}");
        assert_eq!(x["variability"], "fixed", "{name}");
        if let Some(u) = unit {
            assert_eq!(x["unit"], u, "{name}");
        }
        let s: f64 = x["start"].as_str().unwrap().parse().unwrap();
        assert_eq!(s, start, "{name}");
        assert!(dump.contains(name), "dump lacks {name}");
    }
    let seed = find("seed");
    assert_eq!(seed["type"], "Integer");
    assert_eq!(seed["min"], "0");
    assert_eq!(seed["max"], "2147483647");
}

#[test]
fn step_of_screw_speed_reaches_the_kinematic_velocity_and_matches_the_library_run() {
    let _g = serial();
    let (omega, load) = (62.8, 16_000.0);
    let (t_end, dt): (f64, f64) = (0.05, 1e-4);
    let n = (t_end / dt).round() as usize;
    let v = check(
        "simulate",
        json!({"stop_time": t_end, "output_interval": dt,
               "start_values": {"omega_in": omega, "F_a": load}}),
    );
    let t = column(&v, "time");
    let x_nut = column(&v, "x_nut");
    let v_nut = column(&v, "v_nut");
    assert_eq!(t.len(), n + 1);
    // Kinematics of a standard planetary roller screw, derived here: the rollers roll without
    // axial travel relative to the nut (their gear rings mesh with it), so the nut advances one
    // screw lead L = n_S p per screw revolution: v = n_S p omega / (2 pi).
    let inp = &Params::default_set().inputs;
    let v_kin = inp.starts_screw as f64 * inp.pitch * omega / (2.0 * PI);
    // Steady velocity: mean over the second half of the run, from the displacement.
    let half = n / 2;
    let v_steady = (x_nut[n] - x_nut[half]) / (t[n] - t[half]);
    let rel = (v_steady - v_kin).abs() / v_kin;
    println!("steady nut velocity {v_steady:.6e} m/s, kinematic {v_kin:.6e} m/s, rel. {rel:.2e}");
    assert!(
        rel < 5e-3,
        "steady {v_steady} vs kinematic {v_kin}: {rel:.3e}"
    );
    // The crate's own time run of the same step, sampled on the same grid.
    let p = Params::default_set();
    let model = Model::new(&p, 0);
    let setup = step::StepSetup {
        omega,
        load_n: load,
        t_end,
        ramp_s: 0.0,
        samples: n + 1,
    };
    let native = step::run(&model, &setup, &default_options(&model)).expect("library step run");
    for (a, b) in t.iter().zip(&native.t) {
        assert!((a - b).abs() < 1e-12, "grids differ: {a} {b}");
    }
    let dev_v = trajectory_deviation(&v_nut, &native.v_nut);
    let dev_f = trajectory_deviation(&column(&v, "F_friction"), &native.friction);
    println!(
        "trajectory deviation from the library run: v_nut {dev_v:.2e}, F_friction {dev_f:.2e}"
    );
    assert!(dev_v < 1e-3, "v_nut deviates by {dev_v:.3e}");
    assert!(dev_f < 1e-3, "F_friction deviates by {dev_f:.3e}");
}

/// First harmonic (2/M) sum x_j exp(-i 2 pi j / M) of one cycle of M uniform samples, as
/// (re, im).
fn first_harmonic(x: &[f64]) -> (f64, f64) {
    let m = x.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (j, v) in x.iter().enumerate() {
        let a = 2.0 * PI * j as f64 / m;
        re += v * a.cos();
        im -= v * a.sin();
    }
    (2.0 * re / m, 2.0 * im / m)
}

#[test]
fn harmonic_force_with_the_screw_held_reproduces_the_stiffness_point_at_100_hz() {
    let _g = serial();
    let f_hz = 100.0;
    let p = Params::default_set();
    // Through the clearance (the paper's experiment 4) and about a mean load.
    for (amplitude, mean) in [(16_000.0, 0.0), (1_600.0, 16_000.0)] {
        let setup = stiffness::StiffnessSetup {
            amplitude_n: amplitude,
            mean_n: mean,
            ..Default::default()
        };
        let sweep = stiffness::study(&p, &[f_hz], &setup, None, None).expect("stiffness");
        let point = sweep.points[0];
        assert!(point.converged);
        // The FMU: F_a sampled every 10 us (1000 samples a cycle, held over each step), screw
        // held, from the static equilibrium under the mean load; a few cycles more than the
        // library needed, the first harmonic of x over the last whole cycle.
        let per_cycle = 1000usize;
        let dt = 1.0 / f_hz / per_cycle as f64;
        let cycles = point.cycles + 2;
        let t_end = cycles as f64 / f_hz;
        let v = check(
            "simulate",
            json!({"stop_time": t_end, "output_interval": dt,
                   "start_values": {"omega_in": 0.0, "F_a": mean},
                   "sine": {"name": "F_a", "mean": mean, "amplitude": amplitude, "freq": f_hz}}),
        );
        let x = column(&v, "x");
        let t = column(&v, "time");
        assert_eq!(x.len(), cycles * per_cycle + 1);
        let start = (cycles - 1) * per_cycle;
        assert!((t[start] - (cycles - 1) as f64 / f_hz).abs() < 1e-9);
        let (re, im) = first_harmonic(&x[start..start + per_cycle]);
        let k = amplitude / re.hypot(im);
        let rel = (k - point.k).abs() / point.k;
        println!(
            "F0 {amplitude} N about {mean} N at {f_hz} Hz: FMU k {k:.6e} N/m, stiffness {:.6e} N/m, rel. {rel:.2e}",
            point.k
        );
        assert!(rel < 1e-2, "k {k} vs {}: {rel:.3e}", point.k);
    }
}

fn rows_equal(a: &Value, b: &Value) -> bool {
    a == b
}

#[test]
fn two_instances_side_by_side_do_not_interfere_and_reset_reruns_identically() {
    let _g = serial();
    let steps = 200;
    let h = 1e-4;
    let a = json!({"clearance": 0.0, "F_a": 16000.0, "omega_in": 62.8});
    let b = json!({"clearance": 5e-5, "F_a": 16000.0, "omega_in": 62.8});
    let v = check(
        "two_instances",
        json!({"a": a, "b": b, "steps": steps, "h": h}),
    );
    assert_eq!(v["side_a"].as_array().unwrap().len(), steps + 1);
    assert!(
        rows_equal(&v["side_a"], &v["alone_a"]),
        "instance a changed by b"
    );
    assert!(
        rows_equal(&v["side_b"], &v["alone_b"]),
        "instance b changed by a"
    );
    // The two clearances give different responses (so interference would have shown).
    let xa = v["side_a"][steps]["x"].as_f64().unwrap();
    let xb = v["side_b"][steps]["x"].as_f64().unwrap();
    println!("x after {steps} steps: clearance 0 {xa:.6e} m, 50 um {xb:.6e} m");
    assert!((xa - xb).abs() > 4e-5, "{xa} {xb}");

    let r = check(
        "reset",
        json!({"values": a, "other": b, "steps": steps, "h": h}),
    );
    assert!(
        rows_equal(&r["first"], &r["second"]),
        "rerun after reset differs"
    );
    assert!(
        rows_equal(&r["first"], &r["third"]),
        "re-initialisation differs"
    );
    assert!(!rows_equal(&r["first"], &r["other"]));
    assert!(rows_equal(&r["first"], &v["alone_a"]));
}

#[test]
fn bad_parameter_and_nan_input_give_fmi2error_with_a_logged_message_and_the_host_survives() {
    let _g = serial();
    let good = json!({"F_a": 1000.0, "omega_in": 10.0});
    let v = check(
        "errors",
        json!({"good": good, "bad_parameters": {
            "clearance": {"clearance": -1e-6},
            "mu_c": {"mu_c": 5.0},
            "lugre_vs": {"lugre_vs": 0.0},
            "seed": {"seed": -1},
            "load_mass": {"load_mass": f64::MAX},
        }}),
    );
    const FMI2_ERROR: i64 = 3;
    for field in ["clearance", "mu_c", "lugre_vs", "seed", "load_mass"] {
        let c = &v[field];
        assert_eq!(c["status"], FMI2_ERROR, "{field}: {c}");
        let msgs = c["messages"].as_array().unwrap();
        assert!(
            msgs.iter().any(
                |m| m["status"] == FMI2_ERROR && m["message"].as_str().unwrap().contains(field)
            ),
            "{field}: no logged error naming it: {msgs:?}"
        );
        println!("{field}: {}", msgs[0]["message"]);
        // After a reset the same instance runs with valid values.
        assert!(c["recovered"]["v_nut"].as_f64().unwrap().is_finite());
    }
    for input in ["omega_in", "F_a"] {
        let c = &v[format!("nan_{input}")];
        assert_eq!(c["status"], FMI2_ERROR, "{input}: {c}");
        let msgs = c["messages"].as_array().unwrap();
        assert!(
            msgs.iter().any(|m| {
                let s = m["message"].as_str().unwrap();
                m["status"] == FMI2_ERROR && s.contains(input) && s.contains("NaN")
            }),
            "{input}: {msgs:?}"
        );
        println!("{input}: {}", msgs[0]["message"]);
    }
    assert_eq!(v["host_alive"], true);
}

/// Speed: co-simulation with 1 ms communication steps against the native `step` run over the
/// same simulated time (best of 3 each, same machine, one at a time), within 2x.
#[test]
fn config_and_flags_set_the_start_values_and_bad_output_paths_exit_2() {
    let _g = serial();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rollerscrew-issue15-robot.fmu");
    let config = root().join("examples/configs/robot_joint.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .args(["fmu", "--out"])
        .arg(&path)
        .arg("--config")
        .arg(&config)
        .args(["--clearance", "3um", "--seed", "7"])
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&config).unwrap();
    let mut inp = rollerscrew::params::Inputs::from_toml(&text).unwrap();
    inp.clearance = 3e-6;
    inp.seed = 7;
    let p = Params::resolve(inp).unwrap();
    let v = check_on(&path, "describe", json!({}));
    assert_eq!(v["problems"], json!([]));
    let start = |name: &str| -> f64 {
        v["variables"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == name)
            .and_then(|x| x["start"].as_str())
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(start("clearance"), 3e-6);
    assert_eq!(start("seed"), 7.0);
    assert_eq!(start("load_mass"), p.inputs.load_mass);
    // The robot screw simulates: its kinematic velocity from its own lead, over the second half
    // of 0.6 s (its 2 kg carriage rings for about 0.3 s: `step` picks 0.66 s for it).
    let s = check_on(
        &path,
        "simulate",
        json!({"stop_time": 0.6, "output_interval": 1e-3,
               "start_values": {"omega_in": 100.0, "F_a": 1000.0}}),
    );
    let x_nut = column(&s, "x_nut");
    let v_kin = p.inputs.starts_screw as f64 * p.inputs.pitch * 100.0 / (2.0 * PI);
    let v_mean = (x_nut[600] - x_nut[300]) / 0.3;
    println!("robot screw: mean nut velocity {v_mean:.6e} m/s, kinematic {v_kin:.6e} m/s");
    // measured 6.49e-07, tolerance 6.4e-6
    assert!(agrees(v_mean / v_kin - 1.0, 6.4e-6), "{v_mean} {v_kin}");
    // No partial file and exit 2 with one line on an unwritable path, a missing library, or a
    // library from other sources (stale).
    let stale = Path::new(env!("CARGO_TARGET_TMPDIR")).join("not-this-build.so");
    std::fs::write(&stale, b"a library built from other sources").unwrap();
    let stale = stale.display().to_string();
    for (args, field) in [
        (
            vec!["fmu", "--out", "/nonexistent-dir/x.fmu"],
            "/nonexistent-dir/x.fmu",
        ),
        (
            vec![
                "fmu",
                "--out",
                "/tmp/x-issue15.fmu",
                "--library",
                "/nonexistent.so",
            ],
            "/nonexistent.so",
        ),
        (
            vec!["fmu", "--out", "/tmp/x-issue15.fmu", "--library", &stale],
            "built from other sources",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
            .args(&args)
            .output()
            .expect("the binary runs");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(field), "{err}");
    }
    assert!(!Path::new("/tmp/x-issue15.fmu").exists());
}
