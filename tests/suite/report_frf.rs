//! Issue 13, item 5: the report's harmonic-balance part. The coexisting ranges the review derives
//! from a branch against hand-made branches with folds; summary.json `frf`, the CSV and the page
//! section of hand-made converged and stopped branches; and the review study on the library for
//! one clearance, once over a short range it reaches and once with a point bound it cannot
//! reach the end within.

use rollerscrew::experiments::stiffness::StiffnessPoint;
use rollerscrew::hb::prs::{Fold, Frf, FrfPoint};
use rollerscrew::params::{Inputs, Params};
use rollerscrew::review::frf::coexisting;
use rollerscrew::review::{self, Coexisting, FrfClearance, FrfStudy, Settings, StiffnessStudy};

fn range(f_lo: f64, f_hi: f64, solutions: usize) -> Coexisting {
    Coexisting {
        f_lo,
        f_hi,
        solutions,
    }
}

#[test]
fn coexisting_ranges_of_hand_made_branches() {
    // Rising only: every frequency once.
    assert!(coexisting(&[10.0, 20.0, 40.0, 80.0]).is_empty());
    // An S: up to 4, back to 2.5 (folds at 4 and 2.5), up to 5: three solutions on [2.5, 4].
    assert_eq!(
        coexisting(&[1.0, 2.0, 3.0, 4.0, 3.5, 3.0, 2.5, 3.0, 4.0, 5.0]),
        vec![range(2.5, 4.0, 3)]
    );
    // Two loops: folds at 3 and 2, then at 6 and 5.
    assert_eq!(
        coexisting(&[1.0, 3.0, 2.0, 4.0, 6.0, 5.0, 7.0]),
        vec![range(2.0, 3.0, 3), range(5.0, 6.0, 3)]
    );
    // A branch that turns at a fold and stops on the way back: two solutions between where it
    // stopped and the fold.
    assert_eq!(
        coexisting(&[1.0, 2.0, 3.0, 4.0, 3.2]),
        vec![range(3.2, 4.0, 2)]
    );
    // A repeated point is no segment of its own.
    assert!(coexisting(&[1.0, 2.0, 2.0, 3.0]).is_empty());
}

fn fp(f: f64, k: f64, stable: bool) -> FrfPoint {
    FrfPoint {
        f,
        k,
        k_elastic: 1.1 * k,
        k_pp: 0.9 * k,
        phase: -0.01,
        stable: Some(stable),
        max_multiplier: if stable { 0.5 } else { 1.5 },
        perturbation_growth: None,
        harmonics: 4,
    }
}

fn sp(f: f64, converged: bool) -> StiffnessPoint {
    StiffnessPoint {
        f,
        k: 1e8,
        k_elastic: 1.2e8,
        k_pp: 1e8,
        phase: -0.02,
        converged,
        cycles: 10,
        steps: 100,
    }
}

/// A study of two clearances: one branch that reached the end with an S (two folds), one that
/// stopped; the second clearance's down sweep failed.
fn hand_made() -> FrfStudy {
    let s_branch = [10.0, 100.0, 300.0, 250.0, 200.0, 400.0, 1000.0];
    let pts: Vec<FrfPoint> = s_branch
        .iter()
        .enumerate()
        .map(|(i, &f)| fp(f, 1e8 - 1e6 * i as f64, !(3..=4).contains(&i)))
        .collect();
    let converged = Frf {
        points: pts,
        at: Vec::new(),
        folds: vec![Fold { f: 301.0, k: 9.8e7 }, Fold { f: 199.0, k: 9.6e7 }],
        h_converged: true,
        h_change: 1e-4,
        harmonics: 4,
        converged: true,
        reason: None,
        breaks: Vec::new(),
        gaps: Vec::new(),
        continuation: true,
    };
    let stopped = Frf {
        points: vec![fp(10.0, 9e7, true), fp(20.0, 8.9e7, true)],
        at: Vec::new(),
        folds: Vec::new(),
        h_converged: false,
        h_change: 3e-3,
        harmonics: 4,
        converged: false,
        reason: Some("the corrector failed with the smallest step at f = 20.0000 Hz".into()),
        breaks: Vec::new(),
        gaps: Vec::new(),
        continuation: true,
    };
    FrfStudy {
        amplitude: 16e3,
        mean_load: 0.0,
        f_lo: 10.0,
        f_hi: 1000.0,
        max_points: 60,
        max_dlog_f: 0.2,
        harmonics: Some(4),
        branches_run: true,
        sweeps_run: true,
        shooting_branches: false,
        clearances: vec![
            FrfClearance {
                clearance: 1e-5,
                preload: 0.0,
                coexisting: coexisting(&s_branch),
                branch: Ok(converged),
                up: Ok(vec![sp(10.0, true), sp(1000.0, false)]),
                down: Ok(vec![sp(1000.0, false), sp(10.0, true)]),
                cycle_limit: vec![(1000.0, true)],
            },
            FrfClearance {
                clearance: 2e-5,
                preload: 0.0,
                coexisting: Vec::new(),
                branch: Ok(stopped),
                up: Ok(vec![sp(10.0, true), sp(1000.0, true)]),
                down: Err("the integrator failed at 1000 Hz (injected)".into()),
                cycle_limit: vec![(1000.0, false)],
            },
        ],
    }
}

#[test]
fn summary_csv_and_page_report_each_branch_as_it_came_back() {
    let st = hand_made();
    let v = rollerscrew::report::frf::summary(&st);
    let cs = v["clearances"].as_array().expect("clearances");
    assert_eq!(cs.len(), 2, "one entry per clearance");
    let (a, b) = (&cs[0], &cs[1]);
    assert_eq!(a["clearance"].as_f64(), Some(1e-5));
    assert_eq!(a["converged"].as_bool(), Some(true));
    assert!(a["reason"].is_null());
    assert_eq!(a["folds"].as_array().map(Vec::len), Some(2));
    assert_eq!(a["folds"][0]["f"].as_f64(), Some(301.0));
    assert_eq!(a["coexisting"][0]["f_lo"].as_f64(), Some(200.0));
    assert_eq!(a["coexisting"][0]["f_hi"].as_f64(), Some(300.0));
    assert_eq!(a["coexisting"][0]["solutions"].as_u64(), Some(3));
    assert_eq!(a["unstable_points"].as_u64(), Some(2));
    assert_eq!(a["points"].as_u64(), Some(7));
    assert_eq!(a["h_converged"].as_bool(), Some(true));
    assert_eq!(b["converged"].as_bool(), Some(false));
    assert!(b["reason"].as_str().unwrap().contains("smallest step"));
    assert_eq!(b["f_last"].as_f64(), Some(20.0));
    assert!(b["coexisting"].as_array().unwrap().is_empty());
    assert!(b["sweep_down"]["error"]
        .as_str()
        .unwrap()
        .contains("injected"));
    assert_eq!(b["sweep_up"]["points"].as_u64(), Some(2));
    assert_eq!(a["sweep_up"]["cycle_limit_points"].as_u64(), Some(1));
    assert_eq!(
        b["cycle_limit"][0]["covered_by_branch"].as_bool(),
        Some(false)
    );

    let files = rollerscrew::report::frf::csv(&st);
    let get = |name: &str| {
        files
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name}"))
            .1
            .clone()
    };
    // Header plus every branch point, every fold and range, every sweep point.
    assert_eq!(get("frf_branches.csv").lines().count(), 1 + 7 + 2);
    assert_eq!(get("frf_folds.csv").lines().count(), 1 + 2 + 1);
    assert_eq!(get("hysteresis_sweeps.csv").lines().count(), 1 + 4 + 2);
    let unstable_rows = get("frf_branches.csv")
        .lines()
        .filter(|l| l.contains(",false,"))
        .count();
    assert_eq!(unstable_rows, 2);

    let mut page = String::new();
    rollerscrew::report::frf::section(&mut page, &st);
    assert!(page.contains("<table id=\"frf\""));
    assert!(page.contains("reached the end of the range"));
    assert!(page.contains("<b>stopped</b> at 20"));
    assert!(page.contains("the corrector failed with the smallest step"));
    assert!(page.contains("(injected)"));
}

/// Across the default clearance the review solves the periodic orbits at the study's
/// frequencies by shooting (docs/hb.md), by default only from a tenth of the lowest ringing mode
/// on; with that share 0, on 10 and 11 Hz both are found and the solutions are
/// complete; with 5000 Hz, where the response above the nut resonance has no orbit of one
/// period (the time runs reach their cycle limit there), the solutions stop short and the
/// reason names the frequency.
#[test]
fn the_review_study_reports_found_and_missing_orbits() {
    let p = Params::resolve(Inputs::default()).expect("default");
    let pb = indicatif::ProgressBar::hidden();
    // By default the quasi-static frequencies (below a tenth of the lowest ringing mode of the
    // held screw at the 16 kN peak, the screw torsion mode near 1.6 kHz) are left to the
    // time-domain points, and the reason names that frequency.
    let held = rollerscrew::model::Model::new(
        &Params::resolve(Inputs {
            clearance: 2e-5,
            ..Inputs::default()
        })
        .expect("valid"),
        0,
    );
    let lowest_hz = 1.0
        / rollerscrew::linear::timescales::held(&held, 16_000.0)
            .expect("modes")
            .lowest_period_s;
    let f_qs = 0.1 * lowest_hz;
    assert!(f_qs > 11.0, "{f_qs}");
    let defaults = Settings {
        clearances: vec![2e-5],
        hysteresis_sweeps: false,
        ..Settings::for_params(&p)
    };
    let none = StiffnessStudy::not_available(&defaults, &p, "not run by this test".into());
    let quasi = review::frf::study(&p, &defaults, &[10.0, 11.0], &none, &pb);
    let qb = quasi.clearances[0].branch.as_ref().expect("solutions");
    assert!(qb.points.is_empty(), "{:?}", qb.points);
    assert!(
        qb.reason.as_deref().is_some_and(
            |r| r.contains(&format!("below {f_qs:.0} Hz")) && r.contains("quasi-static")
        ),
        "{:?}",
        qb.reason
    );
    let base = Settings {
        clearances: vec![2e-5],
        frf_quasi_static_share: 0.0,
        ..Settings::for_params(&p)
    };
    let short = review::frf::study(&p, &base, &[10.0, 11.0], &none, &pb);
    assert_eq!(short.clearances.len(), 1);
    let c = &short.clearances[0];
    let b = c.branch.as_ref().expect("solutions");
    assert!(b.converged, "10 and 11 Hz found: {:?}", b.reason);
    assert!(b.reason.as_deref().is_some_and(|r| r.contains("shooting")));
    let f: Vec<f64> = b.points.iter().map(|q| q.f).collect();
    assert_eq!(f.len(), 2);
    assert!(
        (f[0] - 10.0).abs() < 1e-9 && (f[1] - 11.0).abs() < 1e-9,
        "{f:?}"
    );
    assert!(b.points.iter().all(|q| q.k > 0.0 && q.stable == Some(true)));
    let up: Vec<f64> =
        c.up.as_ref()
            .expect("up sweep")
            .iter()
            .map(|q| q.f)
            .collect();
    let down: Vec<f64> = c
        .down
        .as_ref()
        .expect("down sweep")
        .iter()
        .map(|q| q.f)
        .collect();
    assert_eq!(up, [10.0, 11.0]);
    assert_eq!(down, [11.0, 10.0]);
    let no_sweeps = Settings {
        hysteresis_sweeps: false,
        ..base.clone()
    };
    let long = review::frf::study(&p, &no_sweeps, &[10.0, 5000.0], &none, &pb);
    let b = long.clearances[0].branch.as_ref().expect("solutions");
    assert!(!b.converged);
    assert_eq!(b.points.len(), 1);
    assert!(
        b.reason
            .as_deref()
            .is_some_and(|r| r.contains("at 5000 Hz")),
        "{:?}",
        b.reason
    );
    assert!(long.clearances[0].up.is_err() && !long.sweeps_run);
    let v = rollerscrew::report::frf::summary(&long);
    assert_eq!(v["clearances"][0]["converged"].as_bool(), Some(false));
    assert_eq!(v["clearances"][0]["reason"].as_str(), b.reason.as_deref());
}
