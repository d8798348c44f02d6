//! Issue 26: every study at the user's own operating point and band (docs/model.md A56), and
//! one optimum per config.
//!
//! The expected values are derived here: the first mode from `linearise` and from a hand
//! single-mass estimate sqrt(k / m) / 2 pi, the rule's load from the contact capacity N n d_R^2
//! written out, the band's ends from the first mode by the documented fraction.

use crate::common::agreement::agrees;
use crate::common::cli::json as cli;
use rollerscrew::optimise::operating::{self, Source};
use rollerscrew::params::{Inputs, Params};
use rollerscrew::review::Settings;
use std::f64::consts::PI;

fn example(name: &str) -> String {
    format!(
        "{}/examples/configs/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn params_of(text: &str) -> Params {
    Params::resolve(Inputs::from_toml(text).expect("config parses")).expect("config resolves")
}

/// The 24 mm double-nut screw (8 kN reversing load in its `[design_limits]`, 50 kg): the load
/// cycle is the table's, and the default band ends at a third of the first mode, which
/// `linearise` at the peak load gives independently and a single mass on the static stiffness
/// estimates by hand.
#[test]
fn the_double_nut_screw_runs_at_its_load_and_below_its_first_mode() {
    let cfg = example("double_nut_24mm");
    let p = params_of(&std::fs::read_to_string(&cfg).unwrap());
    let op = operating::resolve(&p).expect("operating point");
    assert_eq!(op.load_source, Source::DesignLimits);
    assert_eq!((op.mean_load, op.load_amplitude), (0.0, 8000.0));
    assert_eq!(op.band_source, Source::Rule);
    let lin = cli(&[
        "--config",
        &cfg,
        "linearise",
        "--mean-load",
        "8kN",
        "--json",
    ]);
    let f1 = lin["modes"][0]["f"].as_f64().unwrap();
    let k = lin["static_stiffness_equilibrium"].as_f64().unwrap();
    // Hand: the carriage, nut and rollers as one mass on the static stiffness.
    let i = &p.inputs;
    // m_nut_total is the nut plus the carriage.
    let m = p.m_nut_total + f64::from(i.rollers) * p.m_roller;
    assert!(m > i.load_mass);
    let f_hand = (k / m).sqrt() / (2.0 * PI);
    eprintln!(
        "first mode {f1:.2} Hz, hand {f_hand:.2} Hz, resolver {:?}",
        op.first_mode
    );
    // measured 3.9e-3 (the screw's own mass lowers the mode), tolerance 3.9e-2
    assert!(agrees(f1 / f_hand - 1.0, 3.9e-2), "{f1} vs {f_hand}");
    // measured 0 (the same linear model by two paths), tolerance 1e-14 (the round-off floor)
    assert!(agrees(op.first_mode.unwrap() / f1 - 1.0, 1e-14));
    // The band: [min(50, hi/10), min(500, f1/3)].
    let hi = (f1 / 3.0).min(500.0);
    assert!(
        agrees(op.band_high / hi - 1.0, 1e-14),
        "{} vs {hi}",
        op.band_high
    );
    assert!(agrees(op.band_low / (hi / 10.0).min(50.0) - 1.0, 1e-14));
    assert!(op.band_high < f1);
    assert!(op.warnings.is_empty(), "{:?}", op.warnings);
    // The report's static studies at the peak load, the dynamic-stiffness study at F0.
    let s = Settings::for_params(&p);
    assert_eq!(s.operating_load, 8000.0);
    assert_eq!((s.amplitude, s.stiffness_mean), (8000.0, 0.0));
    assert!(!s.paper_comparison);
    assert!(s.tornado_hz <= op.band_high);
}

/// A band the user gives is kept, and a warning names the mode it reaches.
#[test]
fn a_given_band_over_the_first_mode_is_kept_with_a_warning() {
    let text = std::fs::read_to_string(example("double_nut_24mm")).unwrap()
        + "band_low = 50.0\nband_high = 500.0\n";
    let op = operating::resolve(&params_of(&text)).unwrap();
    assert_eq!(op.band_source, Source::DesignLimits);
    assert_eq!((op.band_low, op.band_high), (50.0, 500.0));
    let f1 = op.first_mode.unwrap();
    assert!(f1 < 500.0);
    assert_eq!(op.warnings.len(), 1, "{:?}", op.warnings);
    assert!(
        op.warnings[0].contains(&format!("{f1:.1} Hz")),
        "{}",
        op.warnings[0]
    );
}

/// Without any table a screw other than the paper's takes the default review's 5 kN scaled by
/// its contact capacity N n d_R^2 against the paper's 5 x 20 x (6.5 mm)^2 (A19); the paper's own
/// assembly takes 5 kN exactly, and keeps the paper's 16 kN experiments beside it.
#[test]
fn the_rule_scales_the_default_load_by_the_contact_capacity() {
    // The 16 mm screw without its [operating_point] table, at another contact angle too.
    let base = "d_s = 0.016\nd_r = 0.004\nd_n = 0.024\npitch = 0.001\nstarts_screw = 6\n\
                threads_per_roller = 25\nrollers = 6\nclearance = 12e-6\nload_mass = 50.0\n";
    for angle in ["", "contact_angle = 0.6981317007977318\n"] {
        let p = params_of(&format!("{base}{angle}"));
        let op = operating::resolve(&p).unwrap();
        let capacity = 6.0 * 25.0 * 0.004f64.powi(2) / (5.0 * 20.0 * 0.0065f64.powi(2));
        assert_eq!(op.load_source, Source::Rule);
        assert!(agrees(op.load_amplitude / (5000.0 * capacity) - 1.0, 1e-14));
        assert_eq!(op.mean_load, 0.0);
        let s = Settings::for_params(&p);
        assert_eq!(s.operating_load, op.load_amplitude);
        // The paper's step experiment at the paper's severity: 16 kN times the capacity.
        assert!(agrees(s.step_load / (16_000.0 * capacity) - 1.0, 1e-14));
        assert_eq!(s.amplitude, op.load_amplitude);
    }
    let paper = Params::default_set();
    let op = operating::resolve(&paper).unwrap();
    assert_eq!(op.load_amplitude, 5000.0);
    assert_eq!((op.band_low, op.band_high), (50.0, 500.0));
    let s = Settings::for_params(&paper);
    assert_eq!((s.step_load, s.amplitude), (16_000.0, 16_000.0));
    assert_eq!(s.operating_load, 5000.0);
    assert!(s.paper_comparison);
}

/// `[operating_point]` wins over `[design_limits]` and reaches the optimiser: `optimise` reports
/// the operating point it ran at and its design limits carry it.
#[test]
fn the_operating_point_table_reaches_the_optimiser() {
    let cfg = example("clearance_16mm");
    let p = params_of(&std::fs::read_to_string(&cfg).unwrap());
    let op = operating::resolve(&p).unwrap();
    assert_eq!(op.load_source, Source::OperatingPoint);
    assert_eq!(op.load_amplitude, 4000.0);
    let lim = op.limits(&p);
    assert_eq!((lim.load_amplitude, lim.band_high), (4000.0, op.band_high));
    let again = operating::resolve(&op.apply(&p).unwrap()).unwrap();
    assert_eq!(
        (again.load_amplitude, again.band_low, again.band_high),
        (op.load_amplitude, op.band_low, op.band_high)
    );
    let j = cli(&["--config", &cfg, "optimise", "--no-verify", "--json"]);
    let jo = &j["operating_point"];
    assert_eq!(jo["load_amplitude"].as_f64(), Some(4000.0));
    assert_eq!(jo["band_high"].as_f64(), Some(op.band_high));
}

/// One optimum per config: `optimise` keeps the configured double nut (the interference
/// method is listed as the alternative), and its optimum is the one the report's optimiser
/// finds on the same parameters; on the 24 mm screw preload beats clearance in its own band.
#[test]
fn optimise_keeps_the_configured_preload_method() {
    let cfg = example("double_nut_24mm");
    let j = cli(&["--config", &cfg, "optimise", "--no-verify", "--json"]);
    assert_eq!(j["preload_method"], "double_nut");
    let methods = j["methods"].as_array().unwrap();
    let own: Vec<_> = methods.iter().filter(|m| m["configured"] == true).collect();
    assert_eq!(own.len(), 1);
    assert_eq!(own[0]["preload_method"], "double_nut");
    assert_eq!(own[0]["best"]["stiffness"], j["stiffness"]);
    assert_eq!(j["branch"], "preloaded");
    let k_pre = own[0]["best"]["stiffness"].as_f64().unwrap();
    let k_clr = own[0]["other"]["stiffness"].as_f64().unwrap();
    assert!(k_pre > k_clr, "preload {k_pre} vs clearance {k_clr}");
    // The report's optimiser: the library's on the parameters at the operating point.
    let p = params_of(&std::fs::read_to_string(&cfg).unwrap());
    let p = operating::resolve(&p).unwrap().apply(&p).unwrap();
    let o = rollerscrew::optimise::optimise(&p, false).unwrap();
    let k = o.best.solution.as_ref().unwrap().stiffness;
    // measured 0 (the same computation), tolerance 1e-14 (the round-off floor)
    assert!(agrees(k / j["stiffness"].as_f64().unwrap() - 1.0, 1e-14));
}

/// The tornado varies the carriage (`load_mass`, issue 26 item 8) and its responses follow the
/// physics: on the 24 mm double nut (held in contact by its preload, so close to linear) the
/// first mode of a mass on the axial stiffness moves like 1 / sqrt(m) with the moving mass, and
/// below the mode the dynamic stiffness F / x of a mass on a spring falls by the mass line
/// Delta m omega^2; the contact stiffnesses raise the static stiffness monotonically.
#[test]
fn the_tornado_varies_the_carriage_and_follows_the_mass_line() {
    use rollerscrew::review::{tornado_metrics, vary};
    let p = params_of(&std::fs::read_to_string(example("double_nut_24mm")).unwrap());
    let s = Settings::for_params(&p);
    let base = tornado_metrics(&p, &s).unwrap();
    let lo = tornado_metrics(&vary(&p, "load_mass", 0.8).unwrap(), &s).unwrap();
    let hi = tornado_metrics(&vary(&p, "load_mass", 1.2).unwrap(), &s).unwrap();
    // The static stiffness does not see a mass.
    // measured 0 (the same equilibrium), tolerance 1e-14 (the round-off floor)
    assert!(agrees(
        lo.static_stiffness / base.static_stiffness - 1.0,
        1e-14
    ));
    assert!(agrees(
        hi.static_stiffness / base.static_stiffness - 1.0,
        1e-14
    ));
    // First mode: the moving mass is the carriage, the nut and the rollers.
    let i = &p.inputs;
    let m0 = p.m_nut_total - i.load_mass + f64::from(i.rollers) * p.m_roller;
    let ratio_hand = ((m0 + 0.8 * i.load_mass) / (m0 + 1.2 * i.load_mass)).sqrt();
    let ratio = hi.first_axial_f / lo.first_axial_f;
    eprintln!("mode ratio {ratio:.5}, hand {ratio_hand:.5}");
    // measured 1.6e-3 (the screw's distributed mass takes part in the mode), tolerance 1.6e-2
    assert!(
        agrees(ratio / ratio_hand - 1.0, 1.6e-2),
        "{ratio} vs {ratio_hand}"
    );
    // Dynamic stiffness below the mode: the mass line -Delta m omega^2.
    let w = 2.0 * PI * s.tornado_hz;
    let dk_hand = -0.4 * i.load_mass * w * w;
    let dk = hi.k_dyn - lo.k_dyn;
    eprintln!("k_dyn change {dk:.4e} N/m, mass line {dk_hand:.4e} N/m");
    // measured 2.1e-2, tolerance 2.1e-1
    assert!(agrees(dk / dk_hand - 1.0, 2.1e-1), "{dk} vs {dk_hand}");
    // Stiffer contacts, a stiffer screw.
    for key in ["k_contact_screw", "k_contact_nut"] {
        let lo = tornado_metrics(&vary(&p, key, 0.8).unwrap(), &s).unwrap();
        let hi = tornado_metrics(&vary(&p, key, 1.2).unwrap(), &s).unwrap();
        eprintln!(
            "{key}: k_dyn {:.5e} {:.5e} {:.5e}",
            lo.k_dyn, base.k_dyn, hi.k_dyn
        );
        assert!(
            lo.static_stiffness < base.static_stiffness
                && base.static_stiffness < hi.static_stiffness
                && lo.k_dyn < base.k_dyn
                && base.k_dyn < hi.k_dyn,
            "{key}: {} {} {}",
            lo.static_stiffness,
            base.static_stiffness,
            hi.static_stiffness
        );
    }
}

/// The dynamic-stiffness study sweeps the configured design and its neighbours (issue 26 item
/// 2, A57): the double nut at 1/2, 1 and 3/2 of its 3 kN preload, the 16 mm screw at 1/2, 1
/// and 3/2 of its 12 um clearance; and on the double nut under its 8 kN reversing load the
/// stiffness rises with the preload (the smallest lifts off: a double nut of Hertz contacts
/// stays loaded up to 2^1.5 P, 4.24 kN at 1.5 kN).
#[test]
fn the_dynamic_stiffness_study_sweeps_the_design_and_its_neighbours() {
    use rollerscrew::review::tornado_metrics;
    let p = params_of(&std::fs::read_to_string(example("double_nut_24mm")).unwrap());
    let s = Settings::for_params(&p);
    assert_eq!(s.designs(), [(0.0, 1500.0), (0.0, 3000.0), (0.0, 4500.0)]);
    let q = params_of(&std::fs::read_to_string(example("clearance_16mm")).unwrap());
    let b = q.inputs.clearance;
    assert_eq!(b, 12e-6);
    assert_eq!(
        Settings::for_params(&q).designs(),
        [(0.5 * b, 0.0), (b, 0.0), (1.5 * b, 0.0)]
    );
    let m: Vec<_> = s
        .preloads
        .iter()
        .map(|&pre| {
            let mut i = p.inputs.clone();
            i.preload = pre;
            tornado_metrics(&Params::resolve(i).unwrap(), &s).unwrap()
        })
        .collect();
    for w in m.windows(2) {
        eprintln!(
            "static {:.4e} -> {:.4e}, k_dyn {:.4e} -> {:.4e}",
            w[0].static_stiffness, w[1].static_stiffness, w[0].k_dyn, w[1].k_dyn
        );
        assert!(w[0].static_stiffness < w[1].static_stiffness);
        assert!(w[0].k_dyn < w[1].k_dyn);
    }
}
