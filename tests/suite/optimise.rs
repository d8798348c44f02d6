//! Acceptance tests of issue 5: the clearance and preload optimiser (docs/optimiser.md).
//!
//! Every expectation is derived here from the physics or from the formulation restated in the
//! test (feasibility, Hertz scaling, finite differences), never copied from the code's output.

use crate::common::agreement::agrees;
use crate::common::limits;

use rollerscrew::model::Model;
use rollerscrew::optimise::conic::{life_load_ceiling, max_preload_for_life, BranchProblem};
use rollerscrew::optimise::limits::DesignLimits;
use rollerscrew::optimise::surrogate::{self, DragLaw, Surrogates};
use rollerscrew::optimise::{optimise, solve_branches, Branch, BranchReport, Design};
use rollerscrew::params::{Inputs, Params, GRADES};
use std::process::Command;
use std::time::Instant;

/// The default screw on the paper's error model: the surrogates' fits are checked against the
/// model they describe (per-roller errors raise an interference preload's drag and spread,
/// which the robust design's draws judge, docs/model.md A67).
fn params(edit: impl FnOnce(&mut Inputs), lim: DesignLimits) -> Params {
    let mut i = Inputs {
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    };
    edit(&mut i);
    i.design_limits = Some(lim);
    Params::resolve(i).expect("valid parameters")
}

fn default_params() -> Params {
    params(|_| {}, DesignLimits::default())
}

/// The optimal stiffness (surrogate) of the chosen branch.
fn k_best(best: &BranchReport) -> f64 {
    best.solution.as_ref().expect("feasible").stiffness
}

fn solution(r: &BranchReport) -> &rollerscrew::optimise::conic::BranchSolution {
    r.solution.as_ref().expect("feasible branch")
}

fn branch<'a>(a: &'a BranchReport, b: &'a BranchReport, which: Branch) -> &'a BranchReport {
    if a.branch == which {
        a
    } else {
        b
    }
}

#[test]
fn no_design_of_a_dense_grid_beats_the_optimum_on_the_surrogate() {
    let prm = default_params();
    let lim = DesignLimits::default();
    let r = optimise(&prm, false).unwrap();
    let s = &r.surrogates;
    let c_best = solution(&r.best).compliance;
    let pre = branch(&r.best, &r.other, Branch::Preloaded);
    let clr = branch(&r.best, &r.other, Branch::Clearance);
    let (p_opt, b_opt) = (solution(pre).design.preload, solution(clr).design.clearance);
    // Each branch has one variable (the disjunction removes the (b, P) plane), so the 25 x 25
    // grid is 625 designs along each branch, reaching well beyond the admissible interval.
    let n = 25 * 25;
    let mut counted = [0usize; 2];
    for j in 0..n {
        let p = 20_000.0 * (j as f64 + 0.5) / n as f64;
        if limits::preload_admissible(p, s, &lim, &prm) {
            counted[0] += 1;
            let c = s.preloaded.compliance(p);
            assert!(
                c >= solution(pre).compliance * (1.0 - 1e-9),
                "P = {p} beats P* = {p_opt}"
            );
            assert!(
                c >= c_best * (1.0 - 1e-9),
                "P = {p} beats the chosen optimum"
            );
        }
        let b = 20e-6 * (j as f64 + 0.5) / n as f64;
        if limits::clearance_admissible(b, s, &lim, &prm) {
            counted[1] += 1;
            let c = s.clearance.compliance(b);
            assert!(
                c >= solution(clr).compliance * (1.0 - 1e-9),
                "b = {b} beats b* = {b_opt}"
            );
            assert!(
                c >= c_best * (1.0 - 1e-9),
                "b = {b} beats the chosen optimum"
            );
        }
    }
    assert!(
        counted[0] > 50 && counted[1] > 50,
        "too few admissible grid designs: {counted:?}"
    );
    // The optimum itself is admissible under the restated formulation (to solver accuracy).
    assert!(limits::preload_admissible(
        p_opt * (1.0 - 1e-7),
        s,
        &lim,
        &prm
    ));
    assert!(limits::clearance_admissible(
        b_opt * (1.0 + 1e-7),
        s,
        &lim,
        &prm
    ));
    // The disjunction: the chosen branch is the stiffer one.
    assert!(c_best <= solution(&r.other).compliance);
}

#[test]
fn no_neighbour_beats_the_optimum_on_the_nonlinear_model_by_more_than_2_percent() {
    let prm = default_params();
    let lim = DesignLimits::default();
    let r = optimise(&prm, true).unwrap();
    let v = r.verification.as_ref().unwrap();
    let s = &r.surrogates;
    let opt = solution(&r.best).design;
    // The optimiser's own neighbours: at least 25, all admissible.
    assert!(v.neighbours.len() >= 25);
    for c in &v.neighbours {
        let ok = match r.best.branch {
            Branch::Preloaded => limits::preload_admissible(c.design.preload, s, &lim, &prm),
            Branch::Clearance => limits::clearance_admissible(c.design.clearance, s, &lim, &prm),
        };
        assert!(ok, "inadmissible neighbour {:?}", c.design);
    }
    // An independent 5 x 5 = 25 design neighbourhood (along the branch variable: the branch has
    // one), evaluated here on the nonlinear model.
    let x_opt = match r.best.branch {
        Branch::Preloaded => opt.preload,
        Branch::Clearance => opt.clearance,
    };
    let mut designs = Vec::new();
    for j in 1..=50 {
        for sign in [-1.0, 1.0] {
            let x = x_opt * (1.0 + sign * 0.008 * j as f64);
            let (d, ok) = match r.best.branch {
                Branch::Preloaded => (
                    Design::preloaded(x),
                    limits::preload_admissible(x, s, &lim, &prm),
                ),
                Branch::Clearance => (
                    Design::clearance(x),
                    limits::clearance_admissible(x, s, &lim, &prm),
                ),
            };
            if ok && designs.len() < 25 {
                designs.push(d);
            }
        }
    }
    assert_eq!(designs.len(), 25);
    designs.push(opt);
    let ks = surrogate::band_stiffness_many(&prm, &s.load, &designs).unwrap();
    let k_opt = ks.last().unwrap().k_mean;
    assert!(
        // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
        agrees(k_opt / v.optimum.k_nonlinear - 1.0, 1e-14),
        "verified_stiffness is the band mean at the optimum"
    );
    for k in &ks[..25] {
        assert!(k.converged);
        assert!(
            k.k_mean <= 1.02 * k_opt,
            "{:?}: {} vs {}",
            k.design,
            k.k_mean,
            k_opt
        );
    }
    // And the other branch's optimum is softer on the nonlinear model too.
    let o = v.other_branch.as_ref().unwrap();
    assert!(o.k_nonlinear < v.optimum.k_nonlinear);
    assert!(
        // measured 0.000233, tolerance 2.3e-3
        agrees(v.max_surrogate_error, 2.3e-3),
        "surrogate error {}",
        v.max_surrogate_error
    );
}

/// (K_S^(-2/3) + K_N^(-2/3)) after / before a change of K_S and K_N: the Hertz contact
/// compliance of both interfaces in series scales so (tangent of a preloaded pair, 1 / (3 (N n
/// K)^(2/3) P^(1/3)), and the secant of an unpreloaded one, both go as K^(-2/3)).
fn hertz_ratio(ks: f64, kn: f64, ks2: f64, kn2: f64) -> f64 {
    let c = |a: f64, b: f64| a.powf(-2.0 / 3.0) + b.powf(-2.0 / 3.0);
    c(ks2, kn2) / c(ks, kn)
}

/// The torque budget is made the binding limit (min_life 1e8 rev: with p = 3 the default 1e9
/// binds first on the default screw, docs/optimiser.md), so that P* depends on tau_P alone.
fn torque_bound() -> DesignLimits {
    DesignLimits {
        min_life: 1e8,
        ..DesignLimits::default()
    }
}

#[test]
fn stiffer_contacts_move_the_optimum_as_the_formulation_predicts() {
    let base = params(|_| {}, torque_bound());
    let r0 = optimise(&base, false).unwrap();
    let s0 = &r0.surrogates;
    let pre0 = solution(branch(&r0.best, &r0.other, Branch::Preloaded));
    let clr0 = solution(branch(&r0.best, &r0.other, Branch::Clearance));
    // Hertz tangent coefficient of the preloaded pair, no errors: a = (1/3) sum (N n K_j)^(-2/3).
    let nn = (base.rollers() * base.threads()) as f64;
    let a_hertz = ((nn * base.k_screw).powf(-2.0 / 3.0) + (nn * base.k_nut).powf(-2.0 / 3.0)) / 3.0;
    let a0 = s0.preloaded.terms[0].coefficient;
    assert!(
        // measured 0.0246, tolerance 0.03
        agrees(a0 / a_hertz - 1.0, 0.03),
        "fitted a {a0} vs Hertz {a_hertz}"
    );
    for (ks, kn) in [
        (1.2 * base.k_screw, base.k_nut),
        (base.k_screw, 1.2 * base.k_nut),
    ] {
        let prm = params(
            |i| {
                i.k_contact_screw = Some(ks);
                i.k_contact_nut = Some(kn);
            },
            torque_bound(),
        );
        let r = optimise(&prm, false).unwrap();
        let s = &r.surrogates;
        let pre = solution(branch(&r.best, &r.other, Branch::Preloaded));
        let clr = solution(branch(&r.best, &r.other, Branch::Clearance));
        // The torque budget binds and tau_P (normal force of the preload) does not depend on K:
        // P* stays; b* = b_min stays.
        assert_eq!(pre.active_constraints, vec!["max_drag_torque"]);
        // measured 2.87e-10, tolerance 2.8e-9
        assert!(agrees(
            pre.design.preload / pre0.design.preload - 1.0,
            2.8e-9
        ));
        // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
        assert!(agrees(
            clr.design.clearance / clr0.design.clearance - 1.0,
            1e-14
        ));
        // The error floor N n K_max (z_q S_d)^(3/2) scales with the stiffer interface.
        let floor = |p: &BranchProblem| {
            p.constraints
                .iter()
                .find(|c| c.name == "preload_error_floor")
                .unwrap()
                .rhs
        };
        let pb0 = &branch(&r0.best, &r0.other, Branch::Preloaded).problem;
        let pb = &branch(&r.best, &r.other, Branch::Preloaded).problem;
        let expect = ks.max(kn) / base.k_screw.max(base.k_nut);
        // measured 2.2e-16 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
        assert!(agrees(floor(pb) / floor(pb0) - expect, 1e-14));
        // The contact part of the optimal compliance falls by the Hertz ratio; the screw part c0
        // and the gap slope g do not move.
        let rho = hertz_ratio(base.k_screw, base.k_nut, ks, kn);
        let contact0 = pre0.compliance - s0.preloaded.c0;
        let predicted = s0.preloaded.c0 + rho * contact0;
        let change = pre.compliance - pre0.compliance;
        let predicted_change = predicted - pre0.compliance;
        assert!(
            change < 0.0,
            "stiffer contacts must make the optimum stiffer"
        );
        assert!(
            // measured 0.0192, tolerance 0.1
            agrees(change / predicted_change - 1.0, 0.1),
            "preloaded: change {change:e}, predicted {predicted_change:e}"
        );
        // measured 0.000987, tolerance 0.005
        assert!(agrees(s.preloaded.c0 / s0.preloaded.c0 - 1.0, 0.005));
        // measured 0.00201, tolerance 0.01
        assert!(agrees(s.clearance.g / s0.clearance.g - 1.0, 0.01));
        let elastic0 = s0.clearance.c_e - s0.preloaded.c0;
        let predicted_ce = s0.preloaded.c0 + rho * elastic0;
        assert!(
            // measured 0.0171, tolerance 0.1
            agrees(
                (s.clearance.c_e - s0.clearance.c_e) / (predicted_ce - s0.clearance.c_e) - 1.0,
                0.1
            ),
            "clearance: c_e {} -> {}, predicted {}",
            s0.clearance.c_e,
            s.clearance.c_e,
            predicted_ce
        );
        assert!(k_best(&r.best) > k_best(&r0.best));
    }
}

/// Solves the default surrogates under `lim` (the fit depends on the design load and the
/// assembly only, not on the limits varied here).
fn optimal(s: &Surrogates, lim: &DesignLimits, which: Branch) -> (f64, Vec<String>, f64) {
    let (a, b) = solve_branches(s, lim).unwrap();
    let r = branch(&a, &b, which);
    let sol = solution(r);
    let name = sol.active_constraints.first().cloned().unwrap_or_default();
    let dual = sol.duals.get(&name).copied().unwrap_or(0.0);
    (sol.stiffness, sol.active_constraints.clone(), dual)
}

#[test]
fn duals_match_finite_differences_of_the_active_limit() {
    let prm = default_params();
    let d = DesignLimits::default();
    let s = surrogate::fit(&prm, &d).unwrap();
    let p_life = |l: &DesignLimits| life_load_ceiling(l);
    // (limits, branch, expected active limit, tighten: (limits, change of the limit's rhs < 0))
    type Tighten = fn(&DesignLimits, f64) -> DesignLimits;
    let torque: Tighten = |l, h| DesignLimits {
        max_drag_torque: l.max_drag_torque * (1.0 - h),
        ..l.clone()
    };
    let power: Tighten = |l, h| DesignLimits {
        max_drag_power: l.max_drag_power * (1.0 - h),
        ..l.clone()
    };
    let life: Tighten = |l, h| DesignLimits {
        min_life: l.min_life * (1.0 + h),
        ..l.clone()
    };
    let ceiling: Tighten = |l, h| DesignLimits {
        preload_ceiling_ratio: l.preload_ceiling_ratio * (1.0 - h),
        ..l.clone()
    };
    let b_min: Tighten = |l, h| DesignLimits {
        min_clearance: l.min_clearance * (1.0 + h),
        ..l.clone()
    };
    let quantile: Tighten = |l, h| DesignLimits {
        error_quantile: l.error_quantile * (1.0 + h),
        ..l.clone()
    };
    let loose = DesignLimits {
        max_drag_torque: 10.0,
        max_drag_power: 1e4,
        ..d.clone()
    };
    // The drag limits bind with min_life 1e8 (the default 1e9 binds first with p = 3).
    let drag = DesignLimits {
        min_life: 1e8,
        ..d.clone()
    };
    let cases: Vec<(DesignLimits, Branch, &str, Tighten)> = vec![
        (drag.clone(), Branch::Preloaded, "max_drag_torque", torque),
        (
            DesignLimits {
                max_drag_torque: 10.0,
                ..drag.clone()
            },
            Branch::Preloaded,
            "max_drag_power",
            power,
        ),
        (loose.clone(), Branch::Preloaded, "min_life", life),
        (
            DesignLimits {
                min_life: 1e8,
                ..loose.clone()
            },
            Branch::Preloaded,
            "preload_ceiling",
            ceiling,
        ),
        (d.clone(), Branch::Clearance, "min_clearance", b_min),
        (
            DesignLimits {
                error_quantile: 6.0,
                ..d.clone()
            },
            Branch::Clearance,
            "clearance_error_floor",
            quantile,
        ),
    ];
    let h = 0.02;
    for (lim, which, name, tighten) in cases {
        let (k, active, dual) = optimal(&s, &lim, which);
        assert_eq!(
            active,
            vec![name.to_string()],
            "expected {name} alone active"
        );
        assert!(dual > 0.0);
        let (tight, loose_) = (tighten(&lim, h), tighten(&lim, -h));
        // The change of the limit's right-hand side, in the unit the dual is quoted per.
        let rhs = |l: &DesignLimits| -> f64 {
            match name {
                "max_drag_torque" => l.max_drag_torque,
                "max_drag_power" => l.max_drag_power,
                "min_life" => max_preload_for_life(p_life(l), s.load.equivalent),
                "preload_ceiling" => l.preload_ceiling_ratio * l.dynamic_load_rating,
                "min_clearance" => -l.min_clearance,
                "clearance_error_floor" => -l.error_quantile * prm.inputs.sd,
                _ => unreachable!(),
            }
        };
        let (kt, _, _) = optimal(&s, &tight, which);
        let (kl, _, _) = optimal(&s, &loose_, which);
        assert!(
            kt < k && kl > k,
            "{name}: tightening must soften, relaxing stiffen"
        );
        let fd_tight = (k - kt) / (rhs(&lim) - rhs(&tight));
        let fd_loose = (kl - k) / (rhs(&loose_) - rhs(&lim));
        for fd in [fd_tight, fd_loose] {
            assert!(
                // measured 0.0143, tolerance 0.1
                agrees(fd / dual - 1.0, 0.1),
                "{name}: finite difference {fd:e} vs dual {dual:e}"
            );
        }
    }
    // End to end: the full optimiser (which refits) gives the same torque sensitivity.
    let run = |t: f64| {
        let r = optimise(
            &params(
                |_| {},
                DesignLimits {
                    max_drag_torque: t,
                    ..drag.clone()
                },
            ),
            false,
        )
        .unwrap();
        (k_best(&r.best), solution(&r.best).duals["max_drag_torque"])
    };
    let (k, dual) = run(2.0);
    let (kt, _) = run(1.96);
    // measured 0.0143, tolerance 0.1
    assert!(agrees((k - kt) / 0.04 / dual - 1.0, 0.1));
}

fn binary(args: &[&str]) -> (i32, String, String, f64) {
    let t = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        t.elapsed().as_secs_f64(),
    )
}

fn config(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rollerscrew-optimise-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn infeasible_limits_exit_2_naming_the_conflicting_limits() {
    let cases: [(&str, &str, &[&str], &[&str]); 3] = [
        (
            "preload-torque.toml",
            "[design_limits]\nbranch = \"preloaded\"\nmax_drag_torque = 0.5\n",
            &["max_drag_torque", "lift_off_floor"],
            &["preload_ceiling", "min_life", "preload_error_floor"],
        ),
        (
            "both.toml",
            "sd = 1.1e-6\n[design_limits]\npreload_ceiling_ratio = 0.02\nlift_off_margin = 0\nmin_clearance = 10e-6\n",
            &["preload_ceiling", "preload_error_floor", "min_clearance", "max_lost_motion"],
            &["max_drag_torque", "lift_off_floor", "clearance_error_floor"],
        ),
        (
            "life.toml",
            "[design_limits]\nmin_life = 1e12\n",
            &["min_life_load"],
            &["max_drag_torque", "min_clearance"],
        ),
    ];
    for (file, text, named, not_named) in cases {
        let cfg = config(file, text);
        let (code, stdout, stderr, _) = binary(&[
            "--config",
            cfg.to_str().unwrap(),
            "optimise",
            "--no-verify",
            "--json",
        ]);
        assert_eq!(code, 2, "{file}: {stderr}");
        assert!(stdout.is_empty(), "{file}: no partial output");
        assert_eq!(
            stderr.trim().lines().count(),
            1,
            "{file}: one line: {stderr}"
        );
        assert!(stderr.contains("design_limits"), "{stderr}");
        for n in named {
            assert!(stderr.contains(n), "{file}: {n} not named in {stderr}");
        }
        for n in not_named {
            assert!(
                !stderr.contains(&format!("{n} ")) && !stderr.contains(&format!("{n},")),
                "{file}: {n} named in {stderr}"
            );
        }
    }
    // One infeasible branch is not an error: the other is the design, the conflict reported.
    let cfg = config("one.toml", "[design_limits]\nmax_drag_torque = 0.5\n");
    let (code, stdout, stderr, _) = binary(&[
        "--config",
        cfg.to_str().unwrap(),
        "optimise",
        "--no-verify",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["branch"], "clearance");
    assert_eq!(v["other_branch"]["feasible"], false);
    let conflict: Vec<&str> = v["other_branch"]["conflict"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(conflict, ["max_drag_torque", "lift_off_floor"]);
}

#[test]
fn a_coarser_grade_gives_a_design_at_least_as_conservative() {
    let run = |sd: f64| optimise(&params(|i| i.sd = sd, DesignLimits::default()), false).unwrap();
    let (r5, r7) = (run(GRADES[0].1), run(GRADES[2].1));
    for which in [Branch::Preloaded, Branch::Clearance] {
        let a = solution(branch(&r5.best, &r5.other, which)).design;
        let b = solution(branch(&r7.best, &r7.other, which)).design;
        // 1e-7: the interior point's accuracy on a limit both grades share.
        assert!(
            b.preload >= a.preload * (1.0 - 1e-7),
            "{which:?}: {a:?} -> {b:?}"
        );
        assert!(
            b.clearance >= a.clearance * (1.0 - 1e-7),
            "{which:?}: {a:?} -> {b:?}"
        );
    }
    // IT7's error spread (3 x 1.1 um) exceeds b_min = 2 um: the clearance must grow to it,
    // while IT5's (1.32 um) does not reach b_min.
    let b5 = solution(branch(&r5.best, &r5.other, Branch::Clearance))
        .design
        .clearance;
    let b7 = solution(branch(&r7.best, &r7.other, Branch::Clearance))
        .design
        .clearance;
    // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
    assert!(agrees(b5 / 2e-6 - 1.0, 1e-14), "IT5: {b5}");
    // measured 2.18e-12, tolerance 2.1e-11
    assert!(agrees(b7 / (3.0 * 1.1e-6) - 1.0, 2.1e-11), "IT7: {b7}");
    // The chosen designs: same branch here, and IT7's no less conservative.
    assert_eq!(r5.best.branch, r7.best.branch);
    let (d5, d7) = (solution(&r5.best).design, solution(&r7.best).design);
    assert!(d7.preload >= d5.preload * (1.0 - 1e-7) && d7.clearance >= d5.clearance * (1.0 - 1e-7));
}

#[test]
fn optimise_json_with_verification_has_the_contract_keys() {
    // Its time is benchmarked (benches/), not bounded here: no wall-clock assertion in tests.
    // On the paper's error model, where the surrogates' agreement was measured (on the default
    // component model the verification's stream-0 draw sits 0.65 % below the surrogate: its
    // per-roller errors, which the robust design judges; docs/model.md A67).
    let cfg = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("optimise-paper.toml");
    std::fs::write(&cfg, "error_model = \"paper\"\n").expect("config");
    let cfg = cfg.to_str().expect("utf-8 path");
    let (code, stdout, stderr, secs) = binary(&["--config", cfg, "optimise", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    eprintln!("optimise --json (with verification): {secs:.2} s");
    let v: serde_json::Value =
        serde_json::from_str(stdout.trim()).expect("stdout is one JSON object");
    for k in [
        "clearance",
        "preload",
        "stiffness",
        "active_constraints",
        "duals",
        "verified_stiffness",
        "sd",
        "seed",
        "slide_roll",
        "branch",
        "lost_motion",
        "drag_torque",
        "efficiency",
        "l10_life",
        "other_branch",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!(v["verified_stiffness"].as_f64().unwrap() > 0.0);
    let k = v["stiffness"].as_f64().unwrap();
    let kv = v["verified_stiffness"].as_f64().unwrap();
    assert!(
        // measured 0.000224, tolerance 2.2e-3
        agrees(k / kv - 1.0, 2.2e-3),
        "surrogate {k} vs verified {kv}"
    );
    // Exactly one of clearance and preload is non-zero.
    let (b, p) = (
        v["clearance"].as_f64().unwrap(),
        v["preload"].as_f64().unwrap(),
    );
    assert!((b == 0.0) != (p == 0.0));
    for a in v["active_constraints"].as_array().unwrap() {
        assert!(v["duals"][a.as_str().unwrap()].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn drag_law_from_the_constants_matches_the_model() {
    // An error-free assembly, so the preload's normal force is exactly 2 P per interface.
    let prm = params(|i| i.sd = 0.0, DesignLimits::default());
    let omega = 62.8;
    let law = DragLaw::from_model(&Model::new(&prm, 0), omega);
    let i = &prm.inputs;
    let spr = i.slide_roll * prm.lead_m / (2.0 * std::f64::consts::PI);
    // The LuGre normal-force floor sqrt(F_n^2 + floor^2) is all the law may overestimate by.
    let floor_torque = prm.rollers() as f64 * i.normal_force_floor * i.mu_c * spr;
    for p in [500.0, 4000.0] {
        let dp = surrogate::design_params(&prm, Design::preloaded(p)).unwrap();
        let t = surrogate::running_friction_torque(&Model::new(&dp, 0), 0.0, omega).unwrap();
        let gap = law.torque(p) - t;
        assert!(
            gap >= -1e-12 && gap <= floor_torque * (1.0 + 1e-6),
            "P = {p}: model {t}, law {}",
            law.torque(p)
        );
    }
    // By hand: mu_c s L/2pi on the screw side dominates.
    let n_s = 1.0 / (i.contact_angle.sin() * prm.helix_screw_rad.cos());
    // measured 0.119, tolerance 0.15
    assert!(agrees(law.tau_p / (2.0 * n_s * i.mu_c * spr) - 1.0, 0.15));
    // A clearance design with no load touches nothing: only the floor-regularised drag.
    let t = surrogate::running_friction_torque(&Model::new(&prm, 0), 0.0, omega).unwrap();
    // measured 6.48e-14, tolerance 6.4e-13
    assert!(agrees(t / law.t0 - 1.0, 6.4e-13));
}

#[test]
fn surrogates_agree_with_the_contact_physics() {
    // The hand values below are the paper's rigid-body model (uniform load sharing); on the
    // elastic network c0 also holds the bodies' load-independent compliance.
    let prm = Params::resolve(Inputs {
        load_sharing: rollerscrew::params::LoadSharing::Uniform,
        ..default_params().given.clone()
    })
    .unwrap();
    let s = surrogate::fit(&prm, &DesignLimits::default()).unwrap();
    // c0 is the screw compression and torsion (plus under 2 % of in-band inertia).
    let lpr = prm.lead_m / (2.0 * std::f64::consts::PI);
    let screw = 1.0 / prm.k2_eff + lpr * lpr / prm.k1;
    assert!(
        // measured 0.0136, tolerance 0.02
        agrees(s.preloaded.c0 / screw - 1.0, 0.02),
        "c0 {} vs screw {screw}",
        s.preloaded.c0
    );
    // The gap slope is the first harmonic of the 4 b traverse: 8 / (pi F0).
    let f0 = DesignLimits::default().load_amplitude;
    assert!(
        // measured 0.00764, tolerance 0.02
        agrees(s.clearance.g * std::f64::consts::PI * f0 / 8.0 - 1.0, 0.02),
        "g {}",
        s.clearance.g
    );
    // measured 0.000599, tolerance 0.005
    assert!(agrees(s.preloaded.max_fit_error, 5e-3) && agrees(s.clearance.max_fit_error, 5e-3));
    // The fit samples do not depend on the limits (so duals and finite differences compare).
    let other = surrogate::fit(
        &prm,
        &DesignLimits {
            max_drag_torque: 0.7,
            min_clearance: 9e-6,
            ..DesignLimits::default()
        },
    )
    .unwrap();
    assert_eq!(other, s);
}

#[test]
fn design_limits_round_trip_through_params_and_bad_fields_are_named() {
    let cfg = config(
        "limits.toml",
        "[design_limits]\nload_amplitude = 8000\nbranch = \"clearance\"\n",
    );
    let (code, stdout, stderr, _) =
        binary(&["--config", cfg.to_str().unwrap(), "params", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let first: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(first["design_limits"]["load_amplitude"], 8000.0);
    let back = config("limits-back.toml", &toml::to_string(&first).unwrap());
    let (code, again, stderr, _) =
        binary(&["--config", back.to_str().unwrap(), "params", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    // Without the annotation groups (fed back, every key is given, so none is derived).
    let strip = |mut v: serde_json::Value| {
        for g in ["inputs", "derived"] {
            v.as_object_mut().unwrap().remove(g);
        }
        v
    };
    assert_eq!(
        strip(serde_json::from_str::<serde_json::Value>(&again).unwrap()),
        strip(first)
    );
    for (text, field) in [
        ("[design_limits]\nband_low = -1\n", "design_limits.band_low"),
        (
            "[design_limits]\nmax_lost_motion = 0\n",
            "design_limits.max_lost_motion",
        ),
        ("[design_limits]\nbranch = \"both\"\n", "branch"),
    ] {
        let cfg = config("bad.toml", text);
        let (code, _, stderr, _) =
            binary(&["--config", cfg.to_str().unwrap(), "optimise", "--json"]);
        assert_eq!(code, 2);
        assert!(stderr.contains(field), "{text}: {stderr}");
    }
    // The default has no table and prints none.
    let (_, stdout, _, _) = binary(&["params", "--json"]);
    assert!(!stdout.contains("design_limits"));
}
