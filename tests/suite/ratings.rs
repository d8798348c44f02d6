//! Ratings and checks (issue 28), each against an oracle written here: the catalogue life
//! formula under uniform sharing, the cube mean of a two-step duty cycle, the preloaded pair's
//! working loads solved by hand, the Hertz pressure of the reported ellipse, Euler's load and
//! the whirling speed of each end fixity from their own characteristic equations, the
//! lead-angle efficiency without friction, and Lundberg and Palmgren's ball-bearing formula
//! reproduced by the general capacity at other geometries. At 40 and 45 deg.

use crate::common::cli;
use crate::common::configs::{inputs, CONFIGS};
use rollerscrew::contact::capacity::{surface_capacity, BallBearing};
use rollerscrew::contact::hertz::Material;
use rollerscrew::contact::pair::preloaded_pair;
use rollerscrew::params::{Inputs, LoadSharing, Params, ShaftFixity};
use rollerscrew::ratings::{self, duty::Duty, duty::DutyStep};
use std::f64::consts::PI;

fn uniform(angle_deg: f64) -> Params {
    Params::resolve(Inputs {
        load_sharing: LoadSharing::Uniform,
        contact_angle: angle_deg.to_radians(),
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    })
    .expect("valid")
}

/// Uniform sharing without errors or preload: every flank carries F / (N n), so the system
/// life is the catalogue (C_a / F)^3 10^6 exactly (issue 28's acceptance: within 1e-9), and
/// with a catalogue C_a in the config the same formula holds with that rating.
#[test]
fn uniform_sharing_lives_the_catalogue_formula() {
    for angle in [40.0, 45.0] {
        let p = uniform(angle);
        for f in [2_000.0, 9_000.0] {
            let r = ratings::ratings(&p, &Duty::single(f, 600.0).unwrap()).unwrap();
            let oracle = (r.dynamic_load_rating / f).powi(3) * 1e6;
            // measured 6.2e-14 (45 deg, 2 kN); tolerance 6e-13 (the issue asks 1e-9)
            assert!(
                (r.life_rev / oracle - 1.0).abs() < 1e-9,
                "{angle} deg, {f} N: {} against {oracle}",
                r.life_rev
            );
            assert!(r.catalogue_dynamic_load_rating.is_none());
        }
    }
    let text = "load_sharing = \"uniform\"\nsd = 0.0\nerror_model = \"paper\"\ncontact_angle = 0.6981317007977318\n[design_limits]\ndynamic_load_rating = 55000.0\n";
    let p = Params::resolve(Inputs::from_toml(text).expect("config")).unwrap();
    let r = ratings::ratings(&p, &Duty::single(7_000.0, 600.0).unwrap()).unwrap();
    assert_eq!(r.catalogue_dynamic_load_rating, Some(55_000.0));
    let oracle = (55_000.0f64 / 7_000.0).powi(3) * 1e6;
    // the same sums as above; tolerance 6e-13
    assert!((r.life_rev / oracle - 1.0).abs() < 6e-13, "{}", r.life_rev);
}

/// A two-step duty: F_eq = ((F1^3 q1 n1 + F2^3 q2 n2) / (q1 n1 + q2 n2))^(1/3), and under
/// uniform sharing Miner's sum of the steps' lives is the catalogue life at F_eq.
#[test]
fn a_two_step_duty_has_the_cube_mean_load_and_its_life() {
    let p = uniform(40.0);
    let (f1, q1, n1, f2, q2, n2) = (8_000.0, 0.25, 300.0, -3_000.0, 0.75, 1200.0);
    let duty = Duty::new(vec![
        DutyStep {
            load_n: f1,
            share: q1,
            speed_rpm: n1,
        },
        DutyStep {
            load_n: f2,
            share: q2,
            speed_rpm: n2,
        },
    ])
    .unwrap();
    let f_eq =
        ((f1.powi(3) * q1 * n1 + f64::abs(f2).powi(3) * q2 * n2) / (q1 * n1 + q2 * n2)).cbrt();
    // measured 0 (the same arithmetic); tolerance 1e-12
    assert!((duty.equivalent_load() / f_eq - 1.0).abs() < 1e-12);
    let r = ratings::ratings(&p, &duty).unwrap();
    let oracle = (r.dynamic_load_rating / f_eq).powi(3) * 1e6;
    // measured 3.0e-14; tolerance 3e-13
    assert!(
        (r.life_rev / oracle - 1.0).abs() < 3e-13,
        "{} {oracle}",
        r.life_rev
    );
    let hours = oracle / ((q1 * n1 + q2 * n2) / (q1 + q2) * 60.0);
    assert!((r.life_hours / hours - 1.0).abs() < 3e-13);
    assert_eq!(r.max_load, 8_000.0);
}

/// The preloaded pair against a hand solution: Newton on x2 in the test, the identities
/// x1^(2/3) + x2^(2/3) = 2 and x1 - x2 = F/P, no load (x1 = x2 = 1), the lift-off at
/// F = 2^(3/2) P, and the figure 2.18 P at F = 2 P (the catalogue's max(F, P + F/2) is
/// 2 P there, 8 % low).
#[test]
fn the_preloaded_pair_carries_the_hertz_compatible_loads() {
    for r in [0.0, 0.3, 1.0, 2.0, 2.7] {
        let (x1, x2) = preloaded_pair(r);
        // Newton on h(y) = (y + r)^(2/3) + y^(2/3) - 2 from y = 1.
        let mut y: f64 = 1.0;
        for _ in 0..100 {
            let h = (y + r).powf(2.0 / 3.0) + y.powf(2.0 / 3.0) - 2.0;
            let dh = 2.0 / 3.0 * ((y + r).powf(-1.0 / 3.0) + y.powf(-1.0 / 3.0));
            y = (y - h / dh).max(1e-300);
        }
        // measured 2e-16; tolerance 1e-12
        assert!((x2 - y).abs() < 1e-12, "r = {r}: {x2} against {y}");
        assert!((x1 - x2 - r).abs() < 1e-12);
        assert!((x1.powf(2.0 / 3.0) + x2.powf(2.0 / 3.0) - 2.0).abs() < 1e-12);
    }
    assert_eq!(preloaded_pair(0.0), (1.0, 1.0));
    let lift = 2f64.powf(1.5);
    assert!(preloaded_pair(lift * (1.0 - 1e-9)).1 < 1e-8);
    assert_eq!(preloaded_pair(3.5), (3.5, 0.0));
    let (x1, _) = preloaded_pair(2.0);
    assert!((x1 - 2.18).abs() < 0.005, "{x1}");
}

/// The largest pressure is 3 Q / (2 pi a b) of its own ellipse, and at the computed static
/// rating the most loaded flank sits at the 4.2 GPa criterion (a second evaluation of the
/// network under the load C_0a); the life exponent is 3: twice the load, an eighth of the life.
#[test]
fn the_peak_pressure_is_the_ellipse_s_and_the_static_rating_its_criterion() {
    for angle in [40.0f64, 45.0] {
        let p = Params::resolve(Inputs {
            contact_angle: angle.to_radians(),
            ..Inputs::default()
        })
        .unwrap();
        let r = ratings::ratings(&p, &Duty::single(6_000.0, 600.0).unwrap()).unwrap();
        let worst = r
            .contact_pressures
            .iter()
            .find(|c| c.p_max_pa == r.max_contact_pressure)
            .expect("the worst flank is listed");
        let p_ellipse =
            3.0 * worst.normal_load_n / (2.0 * PI * worst.semi_major_m * worst.semi_minor_m);
        // measured 2e-16; tolerance 1e-12
        assert!((p_ellipse / r.max_contact_pressure - 1.0).abs() < 1e-12);
        let at = ratings::ratings(&p, &Duty::single(r.static_load_rating, 600.0).unwrap()).unwrap();
        // measured 5.7e-13 (45 deg; the fixed point stops at 1e-12 of F); tolerance 5e-12
        assert!(
            (at.max_contact_pressure / 4.2e9 - 1.0).abs() < 5e-12,
            "{angle} deg: {} Pa at C_0a",
            at.max_contact_pressure
        );
        assert!((r.static_safety - r.static_load_rating / 6_000.0).abs() < 1e-12);
        let u = uniform(angle);
        let l1 = ratings::ratings(&u, &Duty::single(3_000.0, 600.0).unwrap()).unwrap();
        let l2 = ratings::ratings(&u, &Duty::single(6_000.0, 600.0).unwrap()).unwrap();
        // the same sums as the uniform test's; tolerance 8 x 6e-13
        assert!((l1.life_rev / l2.life_rev - 8.0).abs() < 5e-12);
    }
}

/// Roots of the characteristic equations by bisection (the test's own).
fn root(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Euler's buckling load (beta / l)^2 E I and the whirling speed (lambda / l)^2
/// (E I / (rho A))^(1/2) of each fixity, with beta and lambda from their characteristic
/// equations (tan b = b for fixed-supported buckling; cos l cosh l = 1, tan l = tanh l,
/// sin l = 0, cos l cosh l = -1 for the bending modes), on the root section.
#[test]
fn buckling_and_whirling_follow_euler_and_the_beam_modes() {
    let beta = [
        (ShaftFixity::FixedFixed, 2.0 * PI),
        (
            ShaftFixity::FixedSupported,
            root(|b: f64| b.tan() - b, 4.4, 4.6),
        ),
        (ShaftFixity::SupportedSupported, PI),
        (ShaftFixity::FixedFree, PI / 2.0),
    ];
    let lambda = [
        root(|l: f64| l.cos() * l.cosh() - 1.0, 4.0, 5.0),
        root(|l: f64| l.tan() - l.tanh(), 3.5, 4.2),
        root(|l: f64| l.sin(), 3.0, 3.3),
        root(|l: f64| l.cos() * l.cosh() + 1.0, 1.5, 2.0),
    ];
    for ((fixity, b), lam) in beta.into_iter().zip(lambda) {
        let p = Params::resolve(Inputs {
            shaft_fixity: fixity,
            unsupported_length: Some(0.85),
            contact_angle: 40f64.to_radians(),
            ..Inputs::default()
        })
        .unwrap();
        let sh = ratings::shaft::shaft(&p, 150_000.0);
        let d = (4.0 * p.area_screw_m2 / PI).sqrt();
        let ei = p.inputs.youngs_modulus * PI * d.powi(4) / 64.0;
        let f_cr = (b / 0.85).powi(2) * ei;
        let w = (lam / 0.85).powi(2) * (ei / (p.inputs.density * p.area_screw_m2)).sqrt();
        // measured 3e-16 and 4e-16; tolerance 1e-9
        assert!((sh.buckling_load_n / f_cr - 1.0).abs() < 1e-9, "{fixity:?}");
        assert!(
            (sh.critical_speed_rpm / (w * 30.0 / PI) - 1.0).abs() < 1e-9,
            "{fixity:?}"
        );
        assert!((sh.dn_speed_rpm - 150_000.0 / (p.inputs.d_s * 1e3)).abs() < 1e-9);
    }
}

/// Without friction the screw converts all power both ways: efficiency 1 forward and
/// backward, the friction angle 0, and it back-drives; with friction the lead-angle formula
/// with the reported friction angle gives back the model's forward efficiency, and both
/// efficiencies lie below 1.
#[test]
fn efficiency_is_one_without_friction_and_the_lead_angle_formula_is_consistent() {
    let p = Params::resolve(Inputs {
        friction: false,
        contact_angle: 40f64.to_radians(),
        ..Inputs::default()
    })
    .unwrap();
    let r = ratings::ratings(&p, &Duty::single(5_000.0, 600.0).unwrap()).unwrap();
    assert_eq!(r.efficiency.forward, 1.0);
    assert_eq!(r.efficiency.backward, 1.0);
    assert!(r.efficiency.friction_angle_rad.abs() < 1e-15);
    assert!(r.efficiency.back_drives);
    let q = Params::resolve(Inputs {
        contact_angle: 40f64.to_radians(),
        ..Inputs::default()
    })
    .unwrap();
    let e = ratings::ratings(&q, &Duty::single(5_000.0, 600.0).unwrap())
        .unwrap()
        .efficiency;
    let lead = e.lead_angle_rad;
    assert!((lead.tan() - q.lead_m / (PI * q.inputs.d_s)).abs() < 1e-15);
    let back = lead.tan() / (lead + e.friction_angle_rad).tan();
    assert!((back - e.forward).abs() < 1e-12);
    assert!(e.forward < 1.0 && e.backward < 1.0 && e.friction_angle_rad > 0.0);
}

/// The general Lundberg-Palmgren capacity, calibrated once at the reference bearing, against
/// their closed ball-bearing formula at other conformities and diameter ratios: the formula's
/// exponents are fits to the same theory, so the two agree to a few per cent.
#[test]
fn the_general_capacity_reproduces_the_ball_bearing_formula() {
    let m = Material::STEEL;
    let mut worst = 0.0f64;
    for (g, f) in [(0.12, 0.515), (0.2, 0.52), (0.25, 0.53), (0.3, 0.54)] {
        let b = BallBearing {
            ball_m: 8e-3,
            pitch_m: 8e-3 / g,
            balls: 9,
            conformity: f,
        };
        let q = surface_capacity(&b.inner_surface(), &m).unwrap();
        let dev = (q / b.lp_formula_n() - 1.0).abs();
        eprintln!(
            "g = {g}, f = {f}: {q:.1} N against the formula's {:.1} N ({dev:.2e})",
            b.lp_formula_n()
        );
        worst = worst.max(dev);
    }
    // measured 2.1e-2 (g = 0.3, f = 0.54; 0 at the reference g = 0.2, f = 0.52); tolerance 5e-2
    assert!(worst < 5e-2, "{worst}");
}

/// `ratings --json` on the default and every example screw: the contract's keys, finite
/// figures, the checks named, and the catalogue rating null unless the config gives one.
#[test]
fn ratings_json_carries_the_contract_keys_on_every_example() {
    let keys = [
        "dynamic_load_rating",
        "static_load_rating",
        "catalogue_dynamic_load_rating",
        "equivalent_load",
        "life_rev",
        "life_hours",
        "reliability",
        "max_contact_pressure",
        "max_contact_location",
        "static_safety",
        "buckling_load",
        "buckling_margin",
        "critical_speed_rpm",
        "speed_margin",
        "efficiency_forward",
        "efficiency_backward",
        "back_drives",
        "checks",
    ];
    let root = env!("CARGO_MANIFEST_DIR");
    let mut runs: Vec<(String, Vec<String>)> = vec![("default".into(), vec![])];
    // Every screw of examples/configs: the issue-11 set and the two screws of issue 27.
    for c in CONFIGS
        .iter()
        .copied()
        .chain(["clearance_16mm", "double_nut_24mm"])
    {
        runs.push((
            c.into(),
            vec![
                "--config".into(),
                format!("{root}/examples/configs/{c}.toml"),
            ],
        ));
    }
    for (name, extra) in runs {
        let mut args: Vec<&str> = vec!["ratings", "--load", "4kN", "--json"];
        args.extend(extra.iter().map(String::as_str));
        let v = cli::json(&args);
        for k in keys {
            assert!(v.get(k).is_some(), "{name}: no {k}");
        }
        let given = name != "default"
            && inputs(&name)
                .design_limits_given
                .contains("dynamic_load_rating");
        assert_eq!(
            v["catalogue_dynamic_load_rating"].is_null(),
            !given,
            "{name}"
        );
        let loc = &v["max_contact_location"];
        assert!(loc["interface"].is_string() && loc["roller"].is_u64() && loc["thread"].is_u64());
        assert_eq!(v["checks"].as_array().unwrap().len(), 5, "{name}");
    }
}
