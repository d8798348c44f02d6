//! Acceptance tests of the `report` command (issue 6): the default report written through the
//! binary (the shared one of `common/default_report.rs`, produced once per build), every
//! summary.json key, every figure and data file that index.html references, the whole-directory
//! swap, and a 3-roller config changing the bond-graph drawing.

use crate::common::default_report;
use crate::common::page_settings;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollerscrew-report-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}

fn report(out: &Path, config: Option<&Path>) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rollerscrew"));
    if let Some(c) = config {
        cmd.arg("--config").arg(c);
    }
    // --no-cache: each test computes what it checks (src/report/cache.rs).
    cmd.arg("report")
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .arg("--no-cache");
    cmd.output().expect("the binary runs")
}

/// Values of `attr="..."` in `html`.
fn attributes(html: &str, attr: &str) -> Vec<String> {
    let pat = format!("{attr}=\"");
    html.match_indices(&pat)
        .map(|(i, _)| {
            let rest = &html[i + pat.len()..];
            rest[..rest.find('"').unwrap_or(0)].to_string()
        })
        .collect()
}

fn number(v: &Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {v}"))
}

#[test]
fn default_report_has_every_key_figure_and_data_file() {
    let out = default_report::path();
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let rel = number(&s["step_rel_error"], "step_rel_error");
    assert!((0.0..0.05).contains(&rel), "step_rel_error {rel}");
    // Issue 14: the robust design's quantile stiffness, optimum and grade at the default target.
    let r = &s["robust"];
    let kq = number(&r["quantile_stiffness"], "robust.quantile_stiffness");
    let ci = r["confidence"].as_array().expect("robust.confidence");
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    assert!(
        lo <= kq && kq <= hi,
        "robust quantile {kq} outside [{lo}, {hi}]"
    );
    assert!(r["optimum"]["preload"].is_number() && r["optimum"]["clearance"].is_number());
    assert_eq!(
        r["grades"].as_array().map(Vec::len),
        Some(5),
        "classes 1 ... 10 (IT5 ... IT9 on the paper's model)"
    );
    let target = number(&r["target_stiffness"], "robust.target_stiffness");
    assert!(target > 0.0);
    // The named grade is the coarsest whose quantile meets the target; none means no row does.
    let rows = r["grades"].as_array().expect("grades");
    let meets = |row: &serde_json::Value| {
        row["quantile_stiffness"]
            .as_f64()
            .is_some_and(|k| k >= target)
    };
    match r["grade"].as_str() {
        Some(g) => {
            let i = rows
                .iter()
                .position(|row| row["grade"] == g)
                .expect("the grade's row");
            assert!(meets(&rows[i]) && !rows[i + 1..].iter().any(meets), "{r}");
        }
        None => assert!(
            !rows.iter().any(meets),
            "a row meets the target but none is named: {r}"
        ),
    }
    for (key, n) in [("friction_speed", 3), ("friction_slide_roll", 5)] {
        let m = s[key]
            .as_object()
            .unwrap_or_else(|| panic!("{key} is not an object"));
        assert_eq!(m.len(), n, "{key}");
        for (k, v) in m {
            let t = number(v, &format!("{key}.{k}"));
            assert!(t > 0.0 && t < 10.0, "{key}.{k} = {t}");
        }
    }
    // Response times fall with speed and with the slide-roll ratio.
    let fs = &s["friction_speed"];
    assert!(
        number(&fs["12.5"], "") > number(&fs["37.68"], "")
            && number(&fs["37.68"], "") > number(&fs["62.8"], "")
    );
    let t2 = s["table2"].as_object().expect("table2 object");
    assert_eq!(t2.len(), 3);
    for (b, v) in t2 {
        assert!(
            v["peak_f"].is_null() || v["peak_f"].as_f64().is_some(),
            "table2.{b}.peak_f"
        );
        let max_k = number(&v["max_k"], "max_k");
        let k500 = number(&v["k_500"], "k_500");
        assert!(k500 > 0.0 && max_k >= k500, "table2.{b}: {max_k} {k500}");
    }
    // Issue 13: one harmonic-balance entry per clearance of the dynamic-stiffness study, each
    // saying whether its branch reached the end and, when not, why.
    let frf = s["frf"]["clearances"].as_array().expect("frf.clearances");
    assert_eq!(frf.len(), t2.len(), "one frf entry per clearance");
    let html_text = std::fs::read_to_string(out.join("index.html")).unwrap();
    let branch_rows = std::fs::read_to_string(out.join("frf_branches.csv"))
        .expect("frf_branches.csv")
        .lines()
        .filter(|l| !l.ends_with(",at"))
        .count();
    let mut points = 0;
    for (c, (b, v)) in frf.iter().zip(t2) {
        assert_eq!(
            number(&c["clearance"], "frf.clearance"),
            number(&v["clearance"], "table2.clearance"),
            "frf entry {b} in table2's order"
        );
        let n = c["points"].as_u64().expect("frf.points");
        assert!(n >= 1, "{b}: a branch: {c}");
        points += n as usize;
        let converged = c["converged"].as_bool().expect("frf.converged");
        let last = number(&c["f_last"], "frf.f_last");
        if converged {
            assert!(c["reason"].is_null(), "{b}: {c}");
            assert!((last - 5000.0).abs() < 1e-6, "{b}: reached the end: {c}");
        } else {
            let why = c["reason"].as_str().expect("a reason when stopped");
            assert!(
                !why.is_empty() && html_text.contains(why),
                "{b}: reason on the page"
            );
            // Stopped short, or (orbits shot at the study frequencies) a frequency in between
            // without an orbit, named in the reason.
            assert!(
                last < 5000.0 || why.contains("no orbit of one period at"),
                "{b}: {c}"
            );
        }
        for f in c["folds"].as_array().expect("frf.folds") {
            assert!(number(&f["f"], "fold.f") > 0.0 && number(&f["k"], "fold.k") > 0.0);
        }
        for r in c["coexisting"].as_array().expect("frf.coexisting") {
            assert!(
                number(&r["f_lo"], "f_lo") < number(&r["f_hi"], "f_hi"),
                "{r}"
            );
            assert!(r["solutions"].as_u64().unwrap() >= 2, "{r}");
        }
        for dir in ["sweep_up", "sweep_down"] {
            assert_eq!(c[dir]["points"].as_u64(), Some(31), "{b}.{dir}: {c}");
        }
    }
    assert_eq!(
        branch_rows,
        1 + points,
        "every branch point in frf_branches.csv"
    );
    assert!(html_text.contains("<table id=\"frf\""), "the frf table");
    let t3 = s["table3"].as_object().expect("table3 object");
    for grade in ["IT5", "IT6", "IT7"] {
        let g = t3[grade]
            .as_object()
            .unwrap_or_else(|| panic!("table3.{grade}"));
        for load in ["1000", "5000", "10000"] {
            let c = &g[load];
            let (m, lo, hi) = (
                number(&c["ratio_mean"], "ratio_mean"),
                number(&c["ratio_p05"], "ratio_p05"),
                number(&c["ratio_p95"], "ratio_p95"),
            );
            assert!(
                1.0 <= lo && lo <= m && m <= hi,
                "table3.{grade}.{load}: {lo} {m} {hi}"
            );
        }
    }
    let modes = s["modes"].as_array().expect("modes list");
    assert_eq!(modes.len(), 5);
    let mut last = 0.0;
    for md in modes {
        let f = number(&md["f"], "f");
        let z = number(&md["zeta"], "zeta");
        assert!(f >= last && z > 0.0, "{md}");
        last = f;
    }
    assert!(s.get("optimum").is_some(), "optimum key present");
    let rt = number(&s["runtime_s"], "runtime_s");
    // A wall time: recorded, never bounded in a test (benches/ and docs/performance.md).
    assert!(rt.is_finite() && rt > 0.0, "runtime {rt} s");
    for k in ["clearance", "preload", "sd", "seed", "slide_roll"] {
        assert!(
            s[k].as_f64().is_some() || s[k].as_u64().is_some(),
            "echo key {k}"
        );
    }

    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let imgs = attributes(&html, "src");
    assert!(imgs.len() >= 10, "figures referenced: {imgs:?}");
    for f in &imgs {
        assert!(
            f.ends_with(".svg") && !f.contains('/'),
            "relative SVG path: {f}"
        );
        let text = std::fs::read_to_string(out.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(
            text.len() > 1000 && text.contains("<svg") && text.contains("<text"),
            "{f} is empty"
        );
    }
    for f in [
        "bond_graph.svg",
        "dynamic_stiffness.svg",
        "tornado.svg",
        "bode.svg",
        "machining_errors.svg",
    ] {
        assert!(imgs.iter().any(|i| i == f), "{f} in index.html");
    }
    for h in attributes(&html, "href")
        .iter()
        .filter(|h| !h.starts_with('#') && !h.starts_with("../"))
    {
        let meta = std::fs::metadata(out.join(h)).unwrap_or_else(|_| panic!("{h} missing"));
        assert!(meta.len() > 0, "{h} is empty");
    }
    for table in ["comparison", "modes", "table2", "table3", "parameter-table"] {
        assert!(
            html.contains(&format!("<table id=\"{table}\"")),
            "table {table}"
        );
    }
    // Every HTML id once (issue 26 item 8: a heading and a table shared "frf" and "parameters").
    let mut ids: Vec<&str> = html
        .split("id=\"")
        .skip(1)
        .filter_map(|t| t.split('"').next())
        .collect();
    let n = ids.len();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), n, "duplicate HTML ids on the page");
}

#[test]
fn three_rollers_change_the_bond_graph_and_bad_output_leaves_nothing() {
    let root = scratch("rollers");
    let five = default_report::path();
    let three = root.join("three");
    // Only the roller count changes: the geometry (diameters, starts) stays consistent. The
    // 3-roller report runs in process on the page settings (issue 25 item 8: the drawing and
    // the tables are checked here, not the numbers, which the default report's tests check).
    let p = rollerscrew::params::Params::resolve(rollerscrew::params::Inputs {
        rollers: 3,
        ..Default::default()
    })
    .expect("3 rollers resolve");
    // A previous report with a stale file: the run replaces the directory whole.
    std::fs::create_dir(&three).unwrap();
    std::fs::write(three.join("stale.txt"), "old").unwrap();
    rollerscrew::report::generate(
        &p,
        &page_settings::page_settings(&p),
        &three,
        &indicatif::ProgressBar::hidden(),
    )
    .expect("3-roller report");
    assert!(
        !three.join("stale.txt").exists(),
        "the old report is replaced whole"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "three")
        .collect();
    assert!(
        leftovers.is_empty(),
        "no staging directory left: {leftovers:?}"
    );
    let a = std::fs::read_to_string(five.join("bond_graph.svg")).unwrap();
    let b = std::fs::read_to_string(three.join("bond_graph.svg")).unwrap();
    assert_ne!(a, b);
    assert!(a.contains("N = 5 rollers") && b.contains("N = 3 rollers"));
    let switched = |s: &str| s.matches("1s: d").count();
    assert_eq!(switched(&a), 10, "2 switched junctions per roller");
    assert_eq!(switched(&b), 6);
    // Roller row labels: plotters writes each text on its own line.
    let rollers = |s: &str| {
        (1..=8)
            .filter(|k| {
                s.lines().any(|l| {
                    l.trim().trim_start_matches('>').trim_end_matches('<') == format!("roller {k}")
                })
            })
            .count()
    };
    assert_eq!(rollers(&a), 5);
    assert_eq!(rollers(&b), 3);
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(three.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["table3"].as_object().map(|m| m.len()), Some(3));

    // An output directory whose parent does not exist: bad input, nothing written.
    let bad = root.join("missing").join("rep");
    let o = report(&bad, None);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains("--out"), "{err}");
    assert!(!root.join("missing").exists());
    let _ = std::fs::remove_dir_all(&root);
}
