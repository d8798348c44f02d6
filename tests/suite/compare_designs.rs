//! Issue 26 item 9: `report --compare A.toml B.toml` puts two designs side by side on common
//! axes. The page's numbers are checked against the single-design commands, which compute
//! them by other paths (`linearise` for the static stiffness and first mode at the peak load,
//! `loads` for the load-deflection points), and the axes are checked to be common.

use crate::common::agreement::agrees;
use crate::common::cli::json as cli;
use crate::common::csv::rows;
use std::collections::HashMap;

fn example(name: &str) -> String {
    format!(
        "{}/examples/configs/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn two_designs_side_by_side_agree_with_their_own_commands_on_common_axes() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("compare-designs");
    let (a, b) = (example("double_nut_24mm"), example("clearance_16mm"));
    let v = cli(&[
        "report",
        "--compare",
        &a,
        &b,
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let designs = v["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 2);
    for name in [
        "index.html",
        "compare_stiffness.svg",
        "compare_load_deflection.svg",
        "compare_summary.csv",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for (d, cfg) in designs.iter().zip([&a, &b]) {
        let peak = d["operating_point"]["load_amplitude"].as_f64().unwrap()
            + d["operating_point"]["mean_load"].as_f64().unwrap().abs();
        let lin = cli(&[
            "--config",
            cfg,
            "linearise",
            "--mean-load",
            &peak.to_string(),
            "--json",
        ]);
        let k = d["static_stiffness"].as_f64().unwrap();
        let k_lin = lin["static_stiffness_equilibrium"].as_f64().unwrap();
        // measured 0 (the same equilibrium by another command), tolerance 1e-14 (round-off)
        assert!(agrees(k / k_lin - 1.0, 1e-14), "{k} vs {k_lin}");
        let f1 = d["first_mode_hz"].as_f64().unwrap();
        let f_lin = lin["modes"][0]["f"].as_f64().unwrap();
        assert!(agrees(f1 / f_lin - 1.0, 1e-14), "{f1} vs {f_lin}");
        // The band ends below the first mode (A56).
        assert!(d["operating_point"]["band_high"].as_f64().unwrap() < f1);
        assert!(html.contains(d["name"].as_str().unwrap()));
    }
    // Common axes: every design has the same load and frequency points.
    let ld = rows(&std::fs::read_to_string(out.join("compare_load_deflection.csv")).unwrap());
    let by = |name: &str, col: &str, t: &[HashMap<String, String>]| -> Vec<String> {
        t.iter()
            .filter(|r| r["design"] == name)
            .map(|r| r[col].clone())
            .collect()
    };
    let (na, nb) = ("double_nut_24mm", "clearance_16mm");
    assert_eq!(by(na, "load_n", &ld), by(nb, "load_n", &ld));
    let ks = rows(&std::fs::read_to_string(out.join("compare_stiffness.csv")).unwrap());
    assert_eq!(by(na, "f_hz", &ks), by(nb, "f_hz", &ks));
    // The load-deflection points are `loads`' deflections (the same network), and x(0) = 0.
    for r in ld.iter().filter(|r| r["design"] == na).step_by(5) {
        let f: f64 = r["load_n"].parse().unwrap();
        let x: f64 = r["displacement_m"].parse().unwrap();
        let l = cli(&["--config", &a, "loads", "--load", &f.to_string(), "--json"]);
        let x_loads = l["deflection"].as_f64().unwrap();
        if f == 0.0 {
            assert_eq!(x, 0.0);
        } else {
            // measured 0, tolerance 1e-14 (round-off)
            assert!(agrees(x / x_loads - 1.0, 1e-14), "{f}: {x} vs {x_loads}");
        }
    }
}

/// A bad design config exits 2 with one line naming `--compare`, the file and the field, and
/// writes nothing.
#[test]
fn a_bad_design_config_names_compare_the_file_and_the_field() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("compare-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "d_s = -1.0\n").unwrap();
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .args(["report", "--compare", &example("clearance_16mm")])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("--compare") && err.contains("bad.toml") && err.contains("d_s"),
        "{err}"
    );
    assert!(!out.exists());
}
