//! `report --frf-branches` (issue 13, item 5): across each clearance of the dynamic-stiffness
//! study the report traces the continuation branch of periodic orbits (shooting) instead of the
//! orbits at the study frequencies alone. Checked on the default's campaign and report writer
//! (`review::run` with `Settings::frf_branches`, then `report::write`, the path of
//! `report --frf-branches`) at the default's 0.02 mm clearance, the one with folds and coexisting
//! ranges, with the sections this test does not read left out (issue 25 item 8: the whole
//! branch report over three clearances took 170 s of the suite):
//! - every clearance gets a continuation branch that reaches the top of the range;
//! - the branch's pieces pass the converged time-domain points within 0.5 % in k (the issue's
//!   1 %) and 0.02 rad where two consecutive points of a piece bracket their frequency: two independent
//!   methods, the `stiffness` time run from the static equilibrium and the continuation's
//!   predictor and corrector on the one-period map;
//! - the solutions at the study frequencies, the nearest in k, agree with those time points
//!   within the same bounds (not independent where the nearest is the start rule's orbit, which
//!   Newton finds from a time run at that frequency: there it checks that the time point is
//!   periodic);
//! - the folds (sign changes of the tangent's frequency component) agree with where the
//!   polyline of points turns back: every coexisting range (derived from the points) ends
//!   within 2 % of a fold or at an end of a piece, and at least one branch has folds;
//! - some branch points are unstable, and the figure marks the folds.

use crate::common::csv::rows;
use std::collections::HashMap;
use std::path::PathBuf;

fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollerscrew-branches-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}

fn num(r: &HashMap<String, String>, k: &str) -> f64 {
    r[k].parse()
        .unwrap_or_else(|_| panic!("{k} = {:?} is not a number", r[k]))
}

/// k of two solutions closer than this share are one orbit (`hb::vibro::SAME_ORBIT_K`).
const SAME_ORBIT_K: f64 = 1e-4;
/// Tolerances against the converged time points. The interpolated pieces: measured 9.8e-4 in
/// k and 4.5e-3 rad, tolerances 5e-3 and 0.02 rad. The solutions
/// at the study frequencies: measured 1.2e-3 in k and 8.9e-3 rad, tolerances 5e-3 and 0.02 rad
/// (issue 13's acceptance: 1 %, 0.02 rad).
const TOL_K: f64 = 5e-3;
const TOL_PHASE: f64 = 0.02;

/// How many distinct orbits (k apart by more than [`SAME_ORBIT_K`]) of `cands` (k, phase) lie
/// within the tolerances of the time point (kt, pt).
fn within(cands: &[(f64, f64)], kt: f64, pt: f64) -> usize {
    let mut ks: Vec<f64> = Vec::new();
    for &(k, p) in cands {
        if (k / kt - 1.0).abs() <= TOL_K
            && (p - pt).abs() <= TOL_PHASE
            && !ks.iter().any(|&q| ((q - k) / k).abs() < SAME_ORBIT_K)
        {
            ks.push(k);
        }
    }
    ks.len()
}

#[test]
fn frf_branches_cover_the_study_and_agree_with_the_time_runs() {
    use rollerscrew::params::{Inputs, Params};
    use rollerscrew::review::{self, Settings};
    let root = scratch();
    let out = root.join("rep");
    let p = Params::resolve(Inputs::default()).expect("the default resolves");
    let defaults = Settings::for_params(&p);
    let settings = Settings {
        clearances: vec![0.02e-3],
        frf_branches: true,
        // 600-1500 Hz: the band of the superharmonic resonance near 925 Hz, where the branch
        // at 0.02 mm folds and has coexisting and unstable solutions (docs/hb.md), at the
        // report's density of study frequencies (30 over 10-5000 Hz is 0.21 in ln f; 10 here
        // is 0.10). The branch above, to 5 kHz, was two thirds of the test's time.
        stiffness_freqs: (600.0, 1500.0, 10),
        // Not read here: the friction speeds and slide-roll ratios beyond one, the linear and
        // error studies' sizes, the optimiser's verification and the robust section.
        friction_speeds: vec![62.8],
        slide_rolls: Vec::new(),
        linear_points: 10,
        bode_freqs: (10.0, 1e4, 20),
        error_draws: 20,
        optimiser_verify: false,
        robust_draws: 0,
        hysteresis_sweeps: false,
        ..defaults.clone()
    };
    // The amplitude is the report's own.
    assert_eq!(settings.amplitude, defaults.amplitude);
    let pb = indicatif::ProgressBar::hidden();
    let t0 = std::time::Instant::now();
    let study = review::run(&p, &settings, &pb).expect("campaign");
    let staging = rollerscrew::report::io::Staging::new(&out).expect("staging");
    rollerscrew::report::write(&study, staging, t0, &pb).expect("report written");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let frf = &s["frf"];
    assert_eq!(frf["shooting_branches"], true);
    let branch = rows(&std::fs::read_to_string(out.join("frf_branches.csv")).unwrap());
    let time = rows(&std::fs::read_to_string(out.join("dynamic_stiffness.csv")).unwrap());
    let clearances = frf["clearances"].as_array().expect("clearances");
    assert_eq!(clearances.len(), 1);
    let mut compared = 0;
    let mut with_folds = 0;
    let (mut worst_k, mut worst_phase) = (0.0f64, 0.0f64);
    let (mut on_branch, mut worst_branch, mut worst_branch_phase) = (0, 0.0f64, 0.0f64);
    let mut unstable_rows = 0;
    let mut ambiguous = 0;
    for c in clearances {
        let b = c["clearance"].as_f64().unwrap();
        let same = |r: &HashMap<String, String>| (num(r, "clearance_m") - b).abs() < 1e-12;
        assert_eq!(c["continuation"], true, "{c}");
        // The branch reaches the top of the range: its last point, or a stretch without an
        // orbit of one period that the restarts stepped over up to it.
        let top = frf["f_hi"].as_f64().unwrap();
        let last = c["f_last"].as_f64().unwrap();
        let last_gap = c["gaps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| g[1].as_f64().unwrap())
            .fold(0.0, f64::max);
        assert!(
            c["converged"] == true
                && (last >= top * (1.0 - 1e-9) || last_gap >= top * (1.0 - 1e-9)),
            "the branch reaches {top} Hz: {c}"
        );
        let pts: Vec<&HashMap<String, String>> = branch
            .iter()
            .filter(|r| same(r) && r["kind"] == "branch")
            .collect();
        let at: Vec<&HashMap<String, String>> = branch
            .iter()
            .filter(|r| same(r) && r["kind"] == "at")
            .collect();
        // The branch resolves the response between the study frequencies: more points than
        // study frequencies it spans.
        let f_first = c["f_first"].as_f64().unwrap();
        let spanned = time
            .iter()
            .filter(|r| same(r) && num(r, "f_hz") >= f_first * (1.0 - 1e-9))
            .count();
        assert!(
            pts.len() > 3 * spanned,
            "b = {b}: {} branch points for {spanned} study frequencies",
            pts.len()
        );
        // The branch itself against the converged time points: where two consecutive points of
        // one piece bracket a study frequency, the piece interpolated linearly in ln f (the
        // nearest in k where several pieces or passes bracket it) within TOL_K and TOL_PHASE. Independent of the time runs: the branch points come from the
        // continuation's predictor and corrector, not from a time run at that frequency.
        for t in time.iter().filter(|r| same(r) && r["converged"] == "true") {
            let f = num(t, "f_hz");
            let (kt, pt) = (num(t, "k_n_per_m"), num(t, "phase_rad"));
            let cands: Vec<(f64, f64)> = pts
                .windows(2)
                .filter(|w| w[0]["piece"] == w[1]["piece"])
                .filter_map(|w| {
                    let (fa, fb) = (num(w[0], "f_hz"), num(w[1], "f_hz"));
                    if !(fa.min(fb) <= f && f <= fa.max(fb)) || fa == fb {
                        return None;
                    }
                    let s = (f / fa).ln() / (fb / fa).ln();
                    let lerp = |k: &str| num(w[0], k) * (1.0 - s) + num(w[1], k) * s;
                    Some((lerp("k_n_per_m"), lerp("phase_rad")))
                })
                .collect();
            // The nearest is the only orbit within the tolerances: no other passes for it.
            let n_within = within(&cands, kt, pt);
            assert!(
                n_within <= 1,
                "b = {b}, {f} Hz: {n_within} pieces of the branch within the tolerances"
            );
            let best = cands
                .into_iter()
                .min_by(|a, b| (a.0 - kt).abs().total_cmp(&(b.0 - kt).abs()));
            let Some((kb, pb)) = best else { continue };
            assert!(
                (kb / kt - 1.0).abs() <= TOL_K && (pb - pt).abs() <= TOL_PHASE,
                "b = {b}, {f} Hz: the branch passes k {kb:.6e}, phase {pb:.4}; the time run {kt:.6e}, {pt:.4}"
            );
            on_branch += 1;
            worst_branch = worst_branch.max((kb / kt - 1.0).abs());
            worst_branch_phase = worst_branch_phase.max((pb - pt).abs());
        }
        // The solutions at the study frequencies (Newton from the bracketing branch points, and
        // the start rule's orbit where it is another) against the converged time points, the
        // nearest in k where several coexist. Where the nearest is the start rule's orbit, Newton
        // started from a time run at this frequency: the check is then that the time point is
        // the periodic response, not an independent one of the branch (that is the one above).
        for t in time.iter().filter(|r| same(r) && r["converged"] == "true") {
            let f = num(t, "f_hz");
            let here: Vec<(f64, f64)> = at
                .iter()
                .filter(|a| (num(a, "f_hz") - f).abs() <= 1e-9 * f)
                .map(|a| (num(a, "k_n_per_m"), num(a, "phase_rad")))
                .collect();
            let n_within = within(&here, num(t, "k_n_per_m"), num(t, "phase_rad"));
            if n_within > 1 {
                // Near a fold coexisting solutions approach one another: more than one lies
                // within the tolerances, so "the nearest" would be a choice, not a check. The
                // time point agrees with each of them; it is counted, not compared.
                ambiguous += 1;
                continue;
            }
            let near = at
                .iter()
                .filter(|a| (num(a, "f_hz") - f).abs() <= 1e-9 * f)
                .min_by(|x, y| {
                    let d = |a: &HashMap<String, String>| {
                        (num(a, "k_n_per_m") - num(t, "k_n_per_m")).abs()
                    };
                    d(x).total_cmp(&d(y))
                });
            let Some(a) = near else { continue };
            let dk = (num(a, "k_n_per_m") / num(t, "k_n_per_m") - 1.0).abs();
            let dp = (num(a, "phase_rad") - num(t, "phase_rad")).abs();
            assert!(
                dk <= TOL_K && dp <= TOL_PHASE,
                "b = {b}, {f} Hz: branch solution k {} phase {} against the time run's {} / {}",
                a["k_n_per_m"],
                a["phase_rad"],
                t["k_n_per_m"],
                t["phase_rad"]
            );
            compared += 1;
            worst_k = worst_k.max(dk);
            worst_phase = worst_phase.max(dp);
        }
        eprintln!(
            "b = {b}: {} branch points, {} solutions at study frequencies, {} folds, {} coexisting ranges",
            pts.len(),
            at.len(),
            c["folds"].as_array().map_or(0, Vec::len),
            c["coexisting"].as_array().map_or(0, Vec::len)
        );
        // The folds against the points: a coexisting range ends where the polyline of points
        // turns back or where a piece ends; at a turning point the fold, detected from the
        // tangents and refined between the points, lies within 2 % of it.
        let folds: Vec<f64> = c["folds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["f"].as_f64().unwrap())
            .collect();
        if !folds.is_empty() {
            with_folds += 1;
        }
        unstable_rows += pts.iter().filter(|r| r["stable"] == "false").count();
        // The ends of the pieces between restarts, where a family of solutions starts or stops,
        // and the branch's own ends.
        let mut ends: Vec<f64> = pts
            .first()
            .into_iter()
            .chain(pts.last())
            .map(|r| num(r, "f_hz"))
            .collect();
        for w in pts.windows(2) {
            if w[0]["piece"] != w[1]["piece"] {
                ends.push(num(w[0], "f_hz"));
                ends.push(num(w[1], "f_hz"));
            }
        }
        for r in c["coexisting"].as_array().unwrap() {
            for end in [r["f_lo"].as_f64().unwrap(), r["f_hi"].as_f64().unwrap()] {
                assert!(
                    folds
                        .iter()
                        .chain(&ends)
                        .any(|&f| (f / end - 1.0).abs() <= 0.02),
                    "b = {b}: coexisting range end {end} Hz neither near a fold ({folds:?}) nor a piece end"
                );
            }
        }
    }
    eprintln!("{ambiguous} time points with more than one solution within the tolerances");
    eprintln!(
        "{compared} converged time points compared with the solutions at their frequencies: worst {worst_k:.2e} in k, {worst_phase:.2e} rad; {on_branch} bracketed by a piece of the branch: worst {worst_branch:.2e} in k, {worst_branch_phase:.2e} rad"
    );
    assert!(
        // Measured: 10 converged time points bracketed (0.02 mm, 600-1500 Hz).
        on_branch >= 8,
        "only {on_branch} time points bracketed by a piece of a branch"
    );
    assert!(
        unstable_rows > 0,
        "no unstable branch point on any clearance"
    );
    assert!(
        // Measured: 10 converged time points compared (an eleventh has two solutions within
        // the tolerances, near a fold, and is counted apart).
        compared >= 8,
        "only {compared} time points compared with the branches' solutions"
    );
    assert!(with_folds >= 1, "no branch has a fold");
    // The folds are marked in the figure (the key is drawn only with marks).
    let svg = std::fs::read_to_string(out.join("dynamic_stiffness.svg")).unwrap();
    assert!(
        svg.lines().any(|l| l.trim() == "fold"),
        "the figure marks the folds"
    );
    let _ = std::fs::remove_dir_all(&root);
}
