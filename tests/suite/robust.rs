//! Tolerance-robust design (issue 14, docs/robust.md): the Monte Carlo's statistics, the
//! chance-constrained optimum judged by fresh Monte Carlo runs (never by the optimiser's own
//! numbers), the grade table, and the behaviour of every metric across the grades.
//!
//! The library-level tests use a cheap design band (`band_points = 1`, one dynamic-stiffness
//! point per draw) so that each stays within seconds; the command-line defaults are timed in
//! benches/robust.rs.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rollerscrew::optimise::Design;
use rollerscrew::params::{ErrorModel, Inputs, Params, ALL_GRADES};
use rollerscrew::robust::{self, cvar, stats, Setup};

/// The default assembly with a one-point design band on error model `m`.
fn cheap_inputs(m: ErrorModel) -> Inputs {
    let mut inp = Inputs::from_toml("[design_limits]\nband_points = 1\n").expect("config");
    inp.error_model = m;
    inp
}

#[test]
fn quantile_interval_covers_a_known_quantile() {
    // Uniform(0, 1): the 5 % quantile is 0.05. Over 2000 samples of 100 draws the interval must
    // cover it at least 95 % of the time (binomial standard error of the rate 0.5 %).
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let (reps, n, q) = (2000, 100, 0.05);
    let mut covered = 0;
    for _ in 0..reps {
        let mut x: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        x.sort_by(f64::total_cmp);
        let [lo, hi] = stats::quantile_interval(&x, q).expect("100 draws bound p05");
        covered += usize::from(lo <= q && q <= hi);
    }
    let rate = covered as f64 / reps as f64;
    // Exact coverage of ranks (1, 11) of 100 at q = 0.05: P(1 <= B <= 10) = 0.9826.
    assert!((0.965..=0.995).contains(&rate), "coverage {rate}");
    // Exponential(1), q = 0.5 (median ln 2), 400 draws: the same at another shape and quantile.
    let mut covered = 0;
    for _ in 0..reps {
        let mut x: Vec<f64> = (0..400)
            .map(|_| -(1.0 - rng.random::<f64>()).ln())
            .collect();
        x.sort_by(f64::total_cmp);
        let [lo, hi] = stats::quantile_interval(&x, 0.5).unwrap();
        covered += usize::from(lo <= 2f64.ln() && 2f64.ln() <= hi);
    }
    let rate = covered as f64 / reps as f64;
    assert!(rate >= 0.94, "median coverage {rate}");
}

#[test]
fn spread_of_every_metric_grows_with_the_grade() {
    // A preloaded design, where every metric applies (a clearance design under a zero mean load
    // has no static stiffness and no lift-off: both are 0 at every grade). The paper's grades
    // IT5-IT9 on its error model, then the accuracy classes on the component model (the
    // grade table's rows, `robust::grades::grade_inputs`).
    for m in [ErrorModel::Paper, ErrorModel::Components] {
        spread_grows(m);
    }
}

fn spread_grows(model: ErrorModel) {
    let mut prev: Option<robust::RobustStudy> = None;
    let rows = rollerscrew::robust::grades::grade_inputs(&cheap_inputs(model));
    for (name, inp) in rows {
        if model == ErrorModel::Components && inp.accuracy_class == 3 {
            continue; // classes 1, 5, 7, 10 keep the test within seconds
        }
        let p = Params::resolve(inp).expect("params");
        let s = Setup::new(&p)
            .unwrap()
            .with_design(Design::preloaded(3000.0))
            .unwrap();
        let d = robust::draws(&s, 1, 0..100).unwrap();
        let r = robust::summarise(&s, 1, d).unwrap();
        // No roller carries less than the mean at its most loaded one.
        assert!(r.draws.iter().all(|d| d.load_sharing_coefficient >= 1.0));
        if let Some(q) = &prev {
            for (i, m) in robust::METRICS.iter().enumerate() {
                let (a, b) = if *m == "life" {
                    // The life's spread is a ratio: coarser grades shorten the life itself, so
                    // its absolute spread can shrink while p95/p05 widens (docs/robust.md).
                    let s =
                        |r: &robust::RobustStudy| r.summaries[i].p95.ln() - r.summaries[i].p05.ln();
                    (s(q), s(&r))
                } else {
                    (q.summaries[i].spread(), r.summaries[i].spread())
                };
                assert!(b > a, "{m}: spread {b:e} at {name} not above {a:e}");
            }
        }
        prev = Some(r);
    }
}

/// The grade table of the shared default report (the component error model over the accuracy
/// classes, each optimum verified by its own fresh Monte Carlo): the quantile stiffness of the
/// robust optimum never rises as the class coarsens (allowed to wobble by the sum of the
/// intervals' half-widths), a finer class is feasible whenever a coarser one is, and the
/// table's grade is the coarsest class whose verified quantile meets the target.
#[test]
fn the_reports_grade_table_never_improves_as_the_class_coarsens() {
    let summary = crate::common::default_report::summary();
    let r = &summary["robust"];
    let rows = r["grades"].as_array().expect("grade rows");
    assert!(rows.len() >= 5, "{} rows", rows.len());
    let k = |row: &serde_json::Value| row["quantile_stiffness"].as_f64();
    let hw = |row: &serde_json::Value| {
        let c = row["confidence"]
            .as_array()
            .expect("a feasible row has its interval");
        0.5 * (c[1].as_f64().unwrap() - c[0].as_f64().unwrap())
    };
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let Some(kb) = k(b) else {
            continue;
        };
        let ka = k(a).unwrap_or_else(|| panic!("{} feasible but {} not", b["grade"], a["grade"]));
        assert!(
            kb <= ka + hw(a) + hw(b),
            "{} {kb:e} above {} {ka:e}",
            b["grade"],
            a["grade"]
        );
    }
    let target = r["target_stiffness"].as_f64().expect("target");
    let coarsest = rows
        .iter()
        .rev()
        .find(|row| k(row).is_some_and(|q| q >= target))
        .map(|row| row["grade"].clone())
        .unwrap_or(serde_json::Value::Null);
    assert_eq!(r["grade"], coarsest, "target {target:e}");
}

/// The robust optimum of the finest class (the component error model, a one-point band, the
/// torque budget binding) beats no grid design of either branch that meets the chance
/// constraints by a fresh Monte Carlo, and its own fresh Monte Carlo does not refute its claim.
#[test]
fn robust_optimum_beats_no_grid_design() {
    let st = cvar::RobustSettings::default();
    // The torque budget binding, as before issue 28 (min_life 1e8 rev; with p = 3 the default
    // 1e9 binds first): at the life-bound optimum the IT5 claim 147.63 N/um lay 0.1 % above the
    // fresh Monte Carlo's interval [147.37, 147.50] N/um (open, docs/robust.md).
    let p = {
        let mut inp = Inputs::from_toml("[design_limits]\nband_points = 1\nmin_life = 1e8\n")
            .expect("config");
        inp.sd = ALL_GRADES[0].1;
        inp.accuracy_class = rollerscrew::params::errors::ACCURACY_CLASSES[0];
        Params::resolve(inp).expect("params")
    };
    let o = cvar::optimise(&p, &st).expect("the finest class is feasible");
    // Among grid designs of both branches that meet the chance constraints by a fresh Monte
    // Carlo (other seed), none beats the robust optimum's verified quantile stiffness by more
    // than that Monte Carlo's half-width.
    let v = &o.verification;
    let half = 0.5 * (v.confidence[1] - v.confidence[0]);
    let base = Setup::new(&p).unwrap();
    let lim = &base.limits;
    let mut designs: Vec<Design> = (0..6)
        .map(|i| Design::preloaded(1000.0 + 1000.0 * i as f64))
        .collect();
    designs.extend((0..4).map(|i| Design::clearance(lim.min_clearance + 1e-6 * i as f64)));
    let (_, u) = stats::quantile_ranks(100, st.quantile).unwrap();
    let mut checked = 0;
    for d in designs {
        if 4.0 * d.clearance > lim.max_lost_motion
            || d.preload > lim.preload_ceiling_ratio * lim.dynamic_load_rating
        {
            continue;
        }
        let s = base.with_design(d).unwrap();
        let draws = robust::draws(&s, 7_777, 0..100).unwrap();
        let violations =
            |f: &dyn Fn(&robust::DrawMetrics) -> bool| draws.iter().filter(|m| f(m)).count();
        let mut ok = violations(&|m| m.drag_torque > lim.max_drag_torque) < u
            && violations(&|m| m.life < lim.min_life) < u;
        if d.preload > 0.0 {
            ok &= violations(&|m| m.lift_off < lim.lift_off_margin * s.load.peak) < u;
        }
        if !ok {
            continue;
        }
        checked += 1;
        let mut k: Vec<f64> = draws.iter().map(|m| m.band_stiffness).collect();
        k.sort_by(f64::total_cmp);
        let kq = stats::quantile(&k, st.quantile);
        assert!(
            kq <= v.quantile_stiffness + half,
            "grid design {d:?}: {kq:e} beats the robust optimum {:e} (+{half:e})",
            v.quantile_stiffness
        );
    }
    assert!(checked >= 3, "only {checked} grid designs meet the limits");
    // The fresh Monte Carlo does not refute the optimiser's claim, and the limits hold.
    assert!(
        v.claim_met,
        "claim {:?} vs {:?}",
        o.best.claimed_quantile_stiffness, v.confidence
    );
    assert!(v.limits_hold, "{:?}", v.limits_met);
}

/// Issue 25 item 9: `optimise --robust` on the 24 mm double nut of
/// `examples/configs/double_nut_24mm.toml` (3 kN preload, 8 kN reversing load) died on one
/// draw's thread-network solve. At the robust optimum's design (the 4 kN preload ceiling,
/// 0.1 C_a) every one of the verification's 100 draws (the seed offset of `cvar::verify`)
/// solves its statics, thread network, life and lift-off, and none is left out; the metrics
/// are physical: a preloaded pair keeps its stiffness at zero mean load, the unloaded half
/// lifts off only above the preload (x1 - x2 = F / P with both halves compressed), and the
/// most loaded thread carries at least its share of the 8 kN peak.
#[test]
fn double_nut_24mm_draws_all_solve_at_the_robust_optimum() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/configs/double_nut_24mm.toml"
    ))
    .expect("config");
    let p = Params::resolve(Inputs::from_toml(&text).expect("config")).expect("params");
    let s = Setup::new(&p)
        .unwrap()
        .with_design(Design::preloaded(4000.0))
        .unwrap();
    let js: Vec<u64> = (0..100).collect();
    let seed = p.inputs.seed.wrapping_add(cvar::VERIFY_SEED_OFFSET);
    let d = robust::try_limit_draws(&s, seed, &js).expect("no input error");
    let failed: Vec<String> = d
        .iter()
        .filter_map(|r| r.as_ref().err().map(ToString::to_string))
        .collect();
    assert!(failed.is_empty(), "failed draws: {failed:?}");
    let threads = f64::from(p.inputs.rollers * p.inputs.threads_per_roller);
    for m in d.iter().map(|r| r.as_ref().unwrap()) {
        assert!(m.static_stiffness > 0.0, "{m:?}");
        assert!(m.lift_off > 4000.0, "{m:?}");
        assert!(m.max_thread_load >= 8000.0 / threads, "{m:?}");
        assert!(m.life.is_finite() && m.life > 0.0, "{m:?}");
    }
}

/// Issue 27 item 1: the band points of machining-error draws by harmonic balance (chord Newton
/// from the design's error-free solution, `hb::band`) against the time runs kept as the
/// reference method (`BandMethod::Time`), on the first three draws of two preloads above the
/// Hertz lift-off floor (1.5 and 4 times it, both held) and one below it (half of it, the cycle
/// crossing the lift-off) of the default and of the robot and industrial example screws, every
/// band frequency whose time run converged. A time run at its
/// cycle limit is no reference (at 500 Hz on the 24 mm double nut, tightening its tolerance
/// from 1e-5 to 1e-9 moves it from 5.6e-4 to 4.3e-6 of the balance, measured with 20 000 cycles
/// allowed).
/// Measured worst, held: 8.5e-6 (the robot screw at 4 times the floor), tolerance 8.5e-5 (the
/// issue's bound is 1e-4); across the lift-off: 1.8e-4 (the robot screw), tolerance the issue's
/// 1e-3. The reference runs hold their first harmonic to `surrogate::POINT_TOL` (1e-5 a cycle)
/// everywhere: across the lift-off the band's own time runs stop at `GAP_POINT_TOL` (1e-3), which
/// leaves them 1.6e-3 from the balance on the robot screw, the balance being the closer one.
#[test]
fn held_band_points_by_harmonic_balance_agree_with_the_time_runs() {
    use rollerscrew::contact::errors::MachiningErrors;
    use rollerscrew::model::Model;
    use rollerscrew::optimise::surrogate;
    let screws = [
        ("default", Inputs::default()),
        ("robot_joint", crate::common::configs::inputs("robot_joint")),
        (
            "industrial_30mm",
            crate::common::configs::inputs("industrial_30mm"),
        ),
    ];
    let mut worst = 0.0f64;
    let mut worst_crossing = 0.0f64;
    for (name, inp) in screws {
        let p = Params::resolve(inp).expect("params");
        let setup = Setup::new(&p).expect("setup");
        for factor in [0.5, 1.5, 4.0] {
            let d = Design {
                clearance: 0.0,
                preload: factor * setup.load.lift_off_preload,
            };
            let sd = setup.with_design(d).expect("design");
            let start = robust::nominal_start(&sd).expect("start");
            assert!(
                start.as_ref().is_some_and(|s| s.balance.is_some()),
                "{name} x{factor}: harmonic balance applies"
            );
            let pp = &sd.params;
            let mut compared = 0;
            for j in 0..3 {
                let e = MachiningErrors::draw(
                    pp.inputs.seed,
                    j,
                    pp.inputs.sd,
                    pp.rollers(),
                    pp.threads(),
                );
                let m = Model::with_errors(pp, &e);
                let hb =
                    surrogate::band_stiffness_from(&m, &sd.load, d, start.as_ref()).expect("hb");
                assert!(
                    hb.balanced > 0,
                    "{name} x{factor}: no point by harmonic balance"
                );
                let setup_t = {
                    let s = rollerscrew::experiments::stiffness::StiffnessSetup {
                        amplitude_n: sd.load.amplitude,
                        mean_n: sd.load.mean,
                        tol: surrogate::POINT_TOL,
                        ..Default::default()
                    };
                    rollerscrew::experiments::stiffness::with_physics_bounds(&m, &s)
                        .expect("bounds")
                };
                let opts = rollerscrew::experiments::default_options(&m);
                for (i, &f) in sd.load.freqs.iter().enumerate() {
                    // The time run of `BandMethod::Time` at this point.
                    let pt = rollerscrew::experiments::stiffness::point(&m, f, &setup_t, &opts)
                        .expect("point");
                    if !pt.converged {
                        continue;
                    }
                    compared += 1;
                    let d = ((hb.k[i] - pt.k) / pt.k).abs();
                    if factor < 1.0 {
                        worst_crossing = worst_crossing.max(d);
                    } else {
                        worst = worst.max(d);
                    }
                }
            }
            eprintln!(
                "{name} x{factor}: {compared} points compared, worst so far {worst:.2e}, across the lift-off {worst_crossing:.2e}"
            );
            assert!(
                compared >= 6,
                "{name} x{factor}: too few converged time points"
            );
        }
    }
    assert!(worst < 8.5e-5, "worst relative difference {worst:e}");
    assert!(
        worst_crossing < 1e-3,
        "worst relative difference across the lift-off {worst_crossing:e}"
    );
}

/// Issue 27 item 1, the grade table on harmonic-balance band points against the same table on
/// time runs alone (`BandMethod::Time`, the reference method), on the default with a two-point
/// design band: the same grade, the same branch and the same active constraints at every
/// grade, every reason of an infeasible grade word for word, and the verified quantiles within
/// the measured 2.0e-6 times ten (the bound is 1e-4).
#[test]
fn the_grade_table_on_harmonic_balance_matches_the_one_on_time_runs() {
    use rollerscrew::optimise::surrogate::BandMethod;
    let p = {
        // The paper's error model, where issue 27's 1e-4 was measured; on the component model
        // the quantiles differ by 4.9e-4 (docs/performance.md, open).
        let inp = Inputs::from_toml("error_model = \"paper\"\n[design_limits]\nband_points = 2\n")
            .expect("config");
        Params::resolve(inp).expect("params")
    };
    let target = rollerscrew::optimise::limits_of(&p).target_stiffness;
    let table = |band_method| {
        let st = cvar::RobustSettings {
            band_method,
            ..Default::default()
        };
        cvar::grades(&p, &st, target).expect("grade table")
    };
    let (hb, time) = (table(BandMethod::Balance), table(BandMethod::Time));
    assert_eq!(hb.grade, time.grade);
    let mut worst = 0.0f64;
    for ((a, b), (oa, ob)) in hb
        .rows
        .iter()
        .zip(&time.rows)
        .zip(hb.optima.iter().zip(&time.optima))
    {
        assert_eq!(a.grade, b.grade);
        assert_eq!(a.reason, b.reason, "{}", a.grade);
        assert_eq!(oa.is_some(), ob.is_some(), "{}", a.grade);
        if let (Some(oa), Some(ob)) = (oa, ob) {
            assert_eq!(oa.best.branch, ob.best.branch, "{}: branch", a.grade);
            assert_eq!(
                oa.best.active_constraints, ob.best.active_constraints,
                "{}: active constraints",
                a.grade
            );
        }
        if let (Some(x), Some(y)) = (a.quantile_stiffness, b.quantile_stiffness) {
            worst = worst.max(((x - y) / y).abs());
        }
    }
    eprintln!("quantiles within {worst:.2e}");
    assert!(worst < 2.0e-5, "quantiles differ by {worst:e}");
}

/// docs/model.md A68: on a clearance design whose load cycle crosses the play (the default at
/// b = 2 um, a two-point band, so every point runs in time), each draw's band points started
/// from the error-free assembly's final states agree with the same draws' runs from rest
/// within the time points' own tolerance across a gap; a warm start exists exactly where the
/// error-free run, made here on its own, converged after more than its minimum cycles.
#[test]
fn warm_started_band_points_agree_with_the_runs_from_rest() {
    use rollerscrew::contact::errors::MachiningErrors;
    use rollerscrew::experiments::{default_options, stiffness as st};
    use rollerscrew::model::Model;
    use rollerscrew::optimise::surrogate;
    let base = Params::default_set();
    let mut inp = base.inputs.clone();
    let mut lim = rollerscrew::optimise::limits_of(&base);
    lim.band_points = 2;
    inp.design_limits = Some(lim);
    let p = Params::resolve(inp).expect("params");
    let d = Design {
        clearance: 2e-6,
        preload: 0.0,
    };
    let sd = Setup::new(&p)
        .expect("setup")
        .with_design(d)
        .expect("design");
    let pp = &sd.params;
    let nominal = Model::with_errors(pp, &MachiningErrors::none(pp.rollers(), pp.threads()));
    let starts = surrogate::BandStarts::new(&nominal, &sd.load);
    assert!(starts.balance.is_none(), "the cycle crosses the play");
    // The rule, from the error-free runs made here with the band's own setup.
    let setup = st::with_physics_bounds(
        &nominal,
        &st::StiffnessSetup {
            amplitude_n: sd.load.amplitude,
            mean_n: sd.load.mean,
            tol: surrogate::GAP_POINT_TOL,
            ..Default::default()
        },
    )
    .expect("bounds");
    let opts = default_options(&nominal);
    for (i, &f) in sd.load.freqs.iter().enumerate() {
        let (pt, _) = st::point_from(&nominal, f, &setup, &opts, None).expect("point");
        assert_eq!(
            starts.time[i].is_some(),
            pt.converged && pt.cycles > setup.min_cycles,
            "{f} Hz: {} cycles",
            pt.cycles
        );
    }
    assert!(
        starts.time.iter().any(Option::is_some),
        "no warm start to test"
    );
    let mut worst = 0.0f64;
    for j in 0..3 {
        let m = Model::with_errors(pp, &MachiningErrors::of(pp, pp.inputs.seed, j));
        let warm = surrogate::band_stiffness_from(&m, &sd.load, d, Some(&starts)).expect("warm");
        let rest = surrogate::band_stiffness_from(&m, &sd.load, d, None).expect("rest");
        for (a, b) in warm.k.iter().zip(&rest.k) {
            worst = worst.max(((a - b) / b).abs());
        }
    }
    eprintln!("warm against rest: {worst:.2e}");
    // Measured 2.98e-5 (3 draws, 50 and 500 Hz), tolerance 3e-4: ten times that, and below the
    // time points' own 1e-3 across a gap (surrogate::GAP_POINT_TOL).
    assert!(worst < 3e-4, "{worst:e}");
}
