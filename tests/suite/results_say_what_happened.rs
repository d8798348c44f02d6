//! Issue 26 items 5 and 6: displacements with a stated reference (measured from the unloaded
//! assembly, the same series elements as the static stiffness), lift-off named, no NaN, and a
//! linear model marked not available where no thread touches.
//!
//! Expected values come from limits written here: x(0) = 0; in the linear range the secant
//! F / x tends to the tangent static stiffness as F -> 0; a clearance at zero load has nothing
//! in contact, so its stiffness is 0 and there is no linear model.

use crate::common::agreement::agrees;
use crate::common::cli::json as cli;
use serde_json::Value;
use std::process::Command;

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k}: {}", v[k]))
}

fn double_nut() -> String {
    format!(
        "{}/examples/configs/double_nut_24mm.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The double nut's spacer deforms the assembly at zero load (D(0) = -46.9 um on the 24 mm
/// screw); the displacement reported is measured from there, so it is 0 unloaded, and it is
/// the integral of the reported tangent compliance 1/k over the load (the same series
/// elements): Simpson's rule on 0, F/2, F agrees, better at 400 N than at 4 kN.
#[test]
fn the_double_nut_deflection_is_measured_from_the_unloaded_assembly() {
    let cfg = double_nut();
    let at = |f: f64| {
        cli(&[
            "--config",
            &cfg,
            "loads",
            "--load",
            &f.to_string(),
            "--json",
        ])
    };
    let zero = at(0.0);
    assert_eq!(num(&zero, "deflection"), 0.0);
    assert!(num(&zero, "preload_deflection").abs() > 1e-6, "{zero}");
    let c0 = 1.0 / num(&zero, "static_stiffness");
    let mut errs = Vec::new();
    for f in [400.0, 4000.0] {
        let x = num(&at(f), "deflection");
        let half = 1.0 / num(&at(0.5 * f), "static_stiffness");
        let full = 1.0 / num(&at(f), "static_stiffness");
        let simpson = f / 6.0 * (c0 + 4.0 * half + full);
        errs.push(x / simpson - 1.0);
    }
    eprintln!("deflection against Simpson's integral of 1/k: {errs:?}");
    // measured 2.24e-5 at 4 kN and 9.0e-9 at 400 N, tolerance 2.2e-4
    assert!(agrees(errs[1], 2.2e-4), "{errs:?}");
    assert!(errs[0].abs() < errs[1].abs(), "{errs:?}");
}

/// Lift-off is named: `lifted_off` false below the bisected `lift_off_load`, true above it,
/// and the curve marks the same switch.
#[test]
fn loads_names_the_lift_off_and_its_load() {
    let cfg = double_nut();
    let r = cli(&["--config", &cfg, "loads", "--load", "8kN", "--json"]);
    let l = num(&r, "lift_off_load");
    assert!(l > 8000.0, "{l}");
    assert_eq!(r["lifted_off"], false);
    let above = format!("{}", 1.01 * l);
    let r = cli(&["--config", &cfg, "loads", "--load", &above, "--json"]);
    assert_eq!(r["lifted_off"], true);
    assert!(r["unloaded_threads"].as_u64().unwrap() > 0);
    let below = format!("{}", 0.99 * l);
    let c = cli(&[
        "--config",
        &cfg,
        "loads",
        "--load",
        "0",
        "--curve",
        &format!("{below}:{above}:2"),
        "--json",
    ]);
    let pts = c["curve"].as_array().unwrap();
    assert_eq!(pts[0]["lifted_off"], false);
    assert_eq!(pts[1]["lifted_off"], true);
    // The curve's deflection rises with the load.
    assert!(num(&pts[1], "deflection") > num(&pts[0], "deflection"));
}

/// The default clearance at zero load: nothing touches. `loads` gives stiffness 0 and no load
/// factor (null with a reason, never NaN); `linearise` says there is no linear model; `compare`
/// gives the nonlinear points with the linear ones null and not valid.
#[test]
fn a_clearance_at_zero_load_has_no_linear_model_and_no_nan() {
    let r = cli(&["loads", "--load", "0", "--json"]);
    assert_eq!(num(&r, "static_stiffness"), 0.0);
    assert!(r["static_stiffness_reason"].is_string());
    assert!(r["load_factor_screw"].is_null() && r["load_factor_reason"].is_string());
    assert_eq!(num(&r, "deflection"), 0.0);
    let l = cli(&["linearise", "--mean-load", "0", "--json"]);
    assert_eq!(l["linear_available"], false);
    assert!(l["linear_reason"].as_str().unwrap().contains("contact"));
    let c = cli(&[
        "compare",
        "--freqs",
        "20",
        "--amplitude",
        "16kN",
        "--mean-load",
        "0",
        "--json",
    ]);
    assert_eq!(c["linear_available"], false);
    let p = &c["points"][0];
    assert!(p["k_linear"].is_null() && p["difference"].is_null());
    assert_eq!(p["linear_valid"], false);
    // The gap traverse softens the nonlinear stiffness below the elastic one: it is a number.
    assert!(num(p, "k_nonlinear") > 0.0);
    // With a preload the linear model exists and holds at small amplitude: valid, difference
    // inside the validity band.
    let c = cli(&[
        "--preload",
        "2kN",
        "compare",
        "--freqs",
        "20",
        "--amplitude",
        "100",
        "--mean-load",
        "0",
        "--json",
    ]);
    let p = &c["points"][0];
    assert_eq!(c["linear_available"], true);
    assert_eq!(p["linear_valid"], true, "{p}");
    assert!(num(p, "difference").abs() <= num(&c, "linear_validity"));
}

fn refused(config: &str, args: &[&str]) -> String {
    let path = std::env::temp_dir().join(format!(
        "rollerscrew-fix-{}-{}.toml",
        std::process::id(),
        args.len() + config.len()
    ));
    std::fs::write(&path, config).unwrap();
    let mut all = vec!["--config", path.to_str().unwrap()];
    all.extend_from_slice(args);
    let out = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .args(&all)
        .output()
        .expect("binary runs");
    let _ = std::fs::remove_file(&path);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    err
}

/// Issue 26 item 7: a refused config names the rule and the key to change. The longest
/// feasible life is checked against the catalogue law L = (C_a / F_eq)^3 1e6 at the F_eq
/// the message prints.
#[test]
fn messages_say_the_fix() {
    let e = refused("lead = 0.005\n", &["params"]);
    assert!(e.contains("lead = starts_screw x pitch"), "{e}");
    let e = refused("d_s = 0.024\nd_r = 0.008\n", &["params"]);
    assert!(e.starts_with("rollerscrew: d_n:"), "{e}");
    assert!(
        e.contains("d_n is not set, so its default 0.0325 is used"),
        "{e}"
    );
    assert!(e.contains("set d_n = 0.04"), "{e}");
    let e = refused(
        "[design_limits]\nmin_life = 1e12\n",
        &["optimise", "--no-verify"],
    );
    assert!(
        e.contains("set [design_limits] min_life at or below"),
        "{e}"
    );
    let grab = |after: &str, until: char| -> f64 {
        let i = e.find(after).unwrap_or_else(|| panic!("{after}: {e}")) + after.len();
        e[i..].split(until).next().unwrap().trim().parse().unwrap()
    };
    let f_eq = grab("F_eq = ", 'N');
    let life = grab("allow is ", 'r');
    let hand = (60_000.0 / f_eq).powi(3) * 1e6;
    // measured 4.63e-4 (bisection to 1e-3 in ln L, F_eq printed to 0.1 N), tolerance 4.6e-3
    assert!(agrees(life / hand - 1.0, 4.6e-3), "{life} vs {hand}");
}

/// The report's load-deflection curve (`network_stiffness.csv` `deflection_m`, issue 26 item
/// 5): the deflection rises with the load, and on the clearance configurations, whose springs
/// harden (Hertz, x ~ F^(2/3)) after the play, the secant F / x stays below the tangent k.
#[test]
fn the_report_has_the_load_deflection_curve() {
    let path = crate::common::default_report::path().join("network_stiffness.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (cl, cf, ck, cx) = (
        col("configuration"),
        col("load_n"),
        col("static_stiffness_n_per_m"),
        col("deflection_m"),
    );
    let mut by: std::collections::BTreeMap<String, Vec<(f64, f64, f64)>> = Default::default();
    for l in lines {
        // The label is quoted and holds a comma: split after it.
        let (label, rest) = l.rsplit_once('"').unwrap();
        let cells: Vec<&str> = rest.trim_start_matches(',').split(',').collect();
        let at = |c: usize| cells[c - cl - 1].parse::<f64>().unwrap();
        by.entry(label.to_string())
            .or_default()
            .push((at(cf), at(ck), at(cx)));
    }
    assert!(by.len() >= 4, "{:?}", by.keys());
    for (label, rows) in &by {
        for w in rows.windows(2) {
            assert!(w[1].2 > w[0].2, "{label}: deflection falls {w:?}");
        }
        if label.contains("clearance") {
            for (f, k, x) in rows {
                assert!(
                    f / x < *k,
                    "{label} at {f} N: secant {} vs tangent {k}",
                    f / x
                );
            }
        }
    }
}

/// `params --json` keeps its keys and splits them into `inputs` and `derived` with a `units`
/// map (issue 26 item 7): every key in exactly one group with the same value; the geometric
/// derived keys equal their rules written here (L = n_S p, t = d_S / d_R, tan lambda =
/// L / (pi d)); a derived key the config sets becomes an input; every key has a unit, the
/// lengths metres. At 40 deg as well as the default 45 deg.
#[test]
fn params_json_separates_inputs_from_derived_with_units() {
    let dir = std::env::temp_dir().join(format!("rs-params-groups-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (angle, extra) in [
        (None, ""),
        (Some(40f64.to_radians()), "k_torsion = 3000.0\n"),
    ] {
        let cfg = dir.join("c.toml");
        let mut text = String::from(extra);
        if let Some(a) = angle {
            text += &format!("contact_angle = {a}\n");
        }
        std::fs::write(&cfg, &text).unwrap();
        let v = cli(&["--config", cfg.to_str().unwrap(), "params", "--json"]);
        let (inputs, derived, units) = (&v["inputs"], &v["derived"], &v["units"]);
        let top: Vec<&String> = v
            .as_object()
            .unwrap()
            .keys()
            .filter(|k| !["inputs", "derived", "units"].contains(&k.as_str()))
            .collect();
        assert!(top.len() >= 60, "{}", top.len());
        for k in &top {
            let (a, b) = (inputs.get(k.as_str()), derived.get(k.as_str()));
            assert!(a.is_some() != b.is_some(), "{k} in both or neither");
            assert_eq!(a.or(b).unwrap(), &v[k.as_str()], "{k}");
            assert!(units.get(k.as_str()).is_some(), "{k} has no unit");
        }
        for k in ["d_s", "d_r", "pitch", "clearance", "sd", "screw_length"] {
            assert!(inputs.get(k).is_some(), "{k}");
            assert_eq!(units[k], "m", "{k}");
        }
        let (l, d_s, d_r, d_n) = (
            num(derived, "lead"),
            num(inputs, "d_s"),
            num(inputs, "d_r"),
            num(inputs, "d_n"),
        );
        // The derived values by their rules: exact up to rounding.
        // measured 0 to 1 ulp, tolerance 1e-14 (the round-off floor)
        assert!(agrees(
            l / (num(inputs, "starts_screw") * num(inputs, "pitch")) - 1.0,
            1e-14
        ));
        assert!(agrees(num(derived, "t") / (d_s / d_r) - 1.0, 1e-14));
        let lam = (l / (std::f64::consts::PI * d_s)).atan();
        assert!(agrees(num(derived, "helix_angle") / lam - 1.0, 1e-14));
        let lam_n = (l / (std::f64::consts::PI * d_n)).atan();
        assert!(agrees(num(derived, "helix_angle_nut") / lam_n - 1.0, 1e-14));
        assert_eq!(units["helix_angle"], "rad");
        assert_eq!(units["k_contact_screw"], "N/m^1.5");
        if let Some(a) = angle {
            assert!(agrees(num(inputs, "contact_angle") / a - 1.0, 1e-14));
            // Set in the config: an input now, with the value given.
            assert_eq!(num(inputs, "k_torsion"), 3000.0);
            assert!(derived.get("k_torsion").is_none());
        } else {
            assert!(derived.get("k_torsion").is_some());
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
