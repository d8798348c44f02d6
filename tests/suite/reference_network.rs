//! Issue 25, item 2: the thread network against an independent implementation.
//!
//! `tests/reference/network.py` (NumPy/SciPy, written from docs/model.md, docs/hertz.md and
//! MODEL.md, importing nothing of the crate) resolves its own Hertz constants, tooth compliances,
//! sections, gaps and spacer from the raw inputs of each case (the config as given,
//! `Params::given`) and the machining-error draw (an input, handed over as data), solves the
//! network by its own Newton iteration and returns the thread loads, the network and static
//! stiffness, the deflection, the largest penetration, the Lundberg-Palmgren life and the lift-off.
//! This file runs the crate's library calls behind `loads` (`network::loads`, `network::life`)
//! on the same cases and asserts agreement. All cases run in one Python process.
//!
//! The interpreter: `ROLLERSCREW_PYTHON` (set by scripts/test), or the virtual environment
//! `fmpy-venv` under the target directory, installed by `scripts/install-fmpy` when missing
//! (it carries NumPy and SciPy beside FMPy). Without it the test fails, it never skips.

use crate::common::python;
use python::python;

use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::contact::hertz;
use rollerscrew::network;
use rollerscrew::params::{Inputs, Params};
use serde_json::{json, Value};
use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// One case: a config, its loads, its catalogue rating.
struct Case {
    name: &'static str,
    params: Params,
    loads: Vec<f64>,
    rating: f64,
}

fn config(text: &str) -> Params {
    Params::resolve(Inputs::from_toml(text).expect("config parses")).expect("config resolves")
}

fn deg(a: f64) -> String {
    format!("contact_angle = {}\n", a.to_radians())
}

/// The default geometry scaled to a 10 mm screw: every length times 10/19.5 (pitch 1 mm, so
/// t = 3 and 5 starts stay), clearance 10 um.
const SCREW_10MM: &str = "d_s = 0.010\nd_r = 0.0033333333333333335\nd_n = 0.016666666666666666\n\
pitch = 0.001\nstarts_screw = 5\nnut_outer_diameter = 0.0246\nroller_length = 0.0256\n\
screw_length = 0.15\nclearance = 10e-6\n";

fn cases() -> Vec<Case> {
    let pre = 2000.0;
    let p3 = [0.0, pre, 3.0 * pre];
    let press = std::fs::read_to_string(root().join("examples/configs/press.toml")).unwrap();
    let mut v = vec![
        Case {
            name: "default",
            params: config(""),
            loads: vec![0.0, 1600.0, 16000.0],
            rating: 60e3,
        },
        Case {
            name: "default, opposite_ends",
            params: config("mounting = \"opposite_ends\"\n"),
            loads: vec![1600.0, 16000.0],
            rating: 60e3,
        },
        Case {
            name: "interference 2 kN",
            params: config("preload = 2000.0\n"),
            loads: p3.to_vec(),
            rating: 60e3,
        },
        Case {
            name: "interference 2 kN, opposite_ends",
            params: config("preload = 2000.0\nmounting = \"opposite_ends\"\n"),
            loads: p3.to_vec(),
            rating: 60e3,
        },
        Case {
            name: "double nut 2 kN",
            params: config("preload = 2000.0\npreload_method = \"double_nut\"\n"),
            loads: p3.to_vec(),
            rating: 60e3,
        },
        Case {
            name: "clearance 20 um, IT7, seed 7",
            params: config("sd = \"IT7\"\nseed = 7\n"),
            loads: vec![1600.0, 16000.0],
            rating: 60e3,
        },
        Case {
            name: "10 mm screw",
            params: config(SCREW_10MM),
            loads: vec![400.0, 4000.0],
            rating: 15e3,
        },
        Case {
            name: "60 mm screw (press.toml)",
            params: config(&press),
            loads: vec![0.0, 15e3, 45e3],
            rating: 320e3,
        },
    ];
    for a in [35.0, 40.0, 50.0] {
        v.push(Case {
            name: Box::leak(format!("interference 2 kN, {a} deg").into_boxed_str()),
            params: config(&(deg(a) + "preload = 2000.0\n")),
            loads: vec![0.0, 3.0 * pre],
            rating: 60e3,
        });
        v.push(Case {
            name: Box::leak(format!("clearance 20 um, {a} deg").into_boxed_str()),
            params: config(&deg(a)),
            loads: vec![16000.0],
            rating: 60e3,
        });
    }
    v
}

fn errors(p: &Params) -> MachiningErrors {
    let i = &p.inputs;
    MachiningErrors::of(p, i.seed, 0)
}

/// Runs the reference on every case in one process.
fn reference(cases: &[Case]) -> Vec<Value> {
    let input: Vec<Value> = cases
        .iter()
        .map(|c| {
            let e = errors(&c.params);
            // The contacts' axial capacities scaled to the rating (A28, A61): the geometry's
            // Lundberg-Palmgren capacity is checked on its own (tests/suite/ratings.rs); the
            // reference combines its own flank loads with them.
            let r = network::life::ContactRatings::of(&c.params).unwrap();
            let scale = c.rating / r.computed_rating_n;
            json!({
                "name": c.name,
                "inputs": serde_json::to_value(&c.params.given).unwrap(),
                "errors": {
                    "screw": e.screw,
                    "nut": e.nut,
                    "screw_shift": e.screw_shift,
                    "nut_shift": e.nut_shift,
                },
                "loads": c.loads,
                "dynamic_load_rating": c.rating,
                "axial_capacity": {
                    "screw": scale * r.screw.contact_n * r.screw.axial_per_normal,
                    "nut": scale * r.nut.contact_n * r.nut.axial_per_normal,
                },
            })
        })
        .collect();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("reference_network_cases.json");
    std::fs::write(&path, serde_json::to_string(&input).unwrap()).unwrap();
    let out = Command::new(python())
        .arg(root().join("tests/reference/network.py"))
        .arg(&path)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "tests/reference/network.py failed (status {:?}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("one JSON list");
    v.as_array().expect("a list").clone()
}

fn num(v: &Value) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("expected a number, got {v}"))
}

/// Relative difference; 0 when both are exactly equal (a zero deflection at zero load).
fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs()
    }
}

/// Worst relative disagreement per quantity over every case.
#[derive(Default, Debug)]
struct Worst {
    constants: f64,
    hertz_exact: f64,
    thread_loads: f64,
    network_stiffness: f64,
    static_stiffness: f64,
    deflection: f64,
    penetration: f64,
    life: f64,
    lift_off: f64,
}

fn up(w: &mut f64, v: f64, what: &str) {
    assert!(v.is_finite(), "{what}: not finite");
    if v > *w {
        *w = v;
    }
}

// Worst relative disagreements measured over the 14 cases (this build), beside each bound.
// K_S, K_N, tooth compliances, sections, K1, K2: measured 1.7e-15, tolerance 2e-14.
const TOL_CONSTANTS: f64 = 2e-14;
// Exact Hertz k (SciPy ellipk/ellipe and brentq against the crate's AGM and Newton): measured
// 1.2e-15, tolerance 1.2e-14.
const TOL_HERTZ_EXACT: f64 = 1.2e-14;
// Thread loads, as a share of the case's largest thread load: measured 4.3e-10 on the component
// model (6.0e-11 on the paper's), tolerance 6e-10.
const TOL_THREAD_LOADS: f64 = 6e-10;
// Network stiffness: measured 8.0e-8 (4.8e-8 on the paper's model), tolerance 4.8e-7.
const TOL_NETWORK_STIFFNESS: f64 = 4.8e-7;
// Static stiffness (network, K2 and K1 in series): measured 4.3e-8, tolerance 1.3e-7.
const TOL_STATIC_STIFFNESS: f64 = 1.3e-7;
// Deflection of the load node: measured 1.9e-11 on the component error model (3.5e-13 on the
// paper's: the shifted threads' networks stop at a looser force residual), tolerance 1.9e-10.
const TOL_DEFLECTION: f64 = 1.9e-10;
// Largest flank penetration: measured 1.5e-10 (1.6e-12 on the paper's model), tolerance 1.5e-9.
const TOL_PENETRATION: f64 = 1.5e-9;
// Lundberg-Palmgren life: measured 5.8e-10 (5.6e-12 on the paper's model), tolerance 5.8e-9.
const TOL_LIFE: f64 = 5.8e-9;
// Lift-off: measured 2.7e-7; the crate bisects to 1e-6 P (up to 3.6e-7 of a lift-off near
// 2.8 P), so the bound stays at the brief's 1e-6 rather than 10 x the measured value.
const TOL_LIFT_OFF: f64 = 1e-6;

#[test]
fn thread_network_agrees_with_the_independent_reference() {
    let cases = cases();
    let refs = reference(&cases);
    assert_eq!(refs.len(), cases.len());
    let mut w = Worst::default();
    for (c, r) in cases.iter().zip(&refs) {
        let p = &c.params;
        let name = c.name;
        assert_eq!(r["name"], name);
        // Resolved constants: diagnostics for a disagreement below (the reference resolves its
        // own; none is handed over).
        let res = &r["resolved"];
        for (what, crate_v, key) in [
            ("K_S", p.k_screw, "K_screw"),
            ("K_N", p.k_nut, "K_nut"),
            ("c_tooth screw", p.tooth_screw, "tooth_screw"),
            ("c_tooth nut", p.tooth_nut, "tooth_nut"),
            ("A_S", p.area_screw_m2, "area_screw"),
            ("A_N", p.area_nut_m2, "area_nut"),
            ("A_R", p.area_roller_m2, "area_roller"),
            ("K1", p.k1, "k1"),
            ("K2", p.k2_eff, "k2_eff"),
        ] {
            let e = rel(crate_v, num(&res[key]));
            assert!(
                e <= TOL_CONSTANTS,
                "{name}: {what} crate {crate_v:e}, reference {}: {e:e}",
                res[key]
            );
            up(&mut w.constants, e, what);
        }
        // The exact Hertz compliance (scipy ellipk/ellipe) against the crate's AGM solver.
        let i = &p.inputs;
        let mat = hertz::Material {
            youngs_modulus_pa: i.youngs_modulus,
            poisson_ratio: i.poisson_ratio,
        };
        for (r_body, concave, key) in [
            (i.d_s / 2.0, false, "k_hertz_exact_screw"),
            (i.d_n / 2.0, true, "k_hertz_exact_nut"),
        ] {
            let curv =
                hertz::thread_contact_curvatures(r_body, concave, i.d_r / 2.0, i.contact_angle);
            let k = hertz::compliance_exact(&curv, &mat, &mat).unwrap();
            let e = rel(k, num(&res[key]));
            assert!(
                e <= TOL_HERTZ_EXACT,
                "{name}: {key} crate {k:e}, reference {}",
                res[key]
            );
            up(&mut w.hertz_exact, e, key);
        }

        let rows = r["loads"].as_array().unwrap();
        assert_eq!(rows.len(), c.loads.len());
        for (&f, row) in c.loads.iter().zip(rows) {
            let tag = format!("{name} at {f} N");
            let got = network::loads(p, f);
            let l = got.unwrap_or_else(|e| panic!("{tag}: {e}"));
            if let Some(why) = &l.stiffness_reason {
                // Only a clearance at zero load has no stiffness (the crate's 0 with the reason);
                // the reference must say so too (null, not a number).
                assert!(
                    row["network_stiffness"].is_null() && l.static_stiffness == 0.0,
                    "{tag}: the crate has no stiffness ({why}) where the reference has one"
                );
                continue;
            }
            let scale = l
                .threads
                .iter()
                .map(|t| t.screw_force.abs().max(t.nut_force.abs()))
                .fold(0.0f64, f64::max)
                .max(1e-3 * p.inputs.preload);
            let (rs, rn) = (
                row["screw_force"].as_array().unwrap(),
                row["nut_force"].as_array().unwrap(),
            );
            assert_eq!(rs.len(), l.threads.len());
            let n = p.threads();
            let mut worst = 0.0f64;
            for t in &l.threads {
                let j = t.roller * n + t.thread;
                worst = worst
                    .max((t.screw_force - num(&rs[j])).abs() / scale)
                    .max((t.nut_force - num(&rn[j])).abs() / scale);
            }
            assert!(
                worst <= TOL_THREAD_LOADS,
                "{tag}: thread loads differ by {worst:e} of the largest"
            );
            up(&mut w.thread_loads, worst, "thread loads");
            let e = rel(l.network_stiffness, num(&row["network_stiffness"]));
            assert!(
                e <= TOL_NETWORK_STIFFNESS,
                "{tag}: network stiffness crate {:e}, reference {}",
                l.network_stiffness,
                row["network_stiffness"]
            );
            up(&mut w.network_stiffness, e, "network stiffness");
            eprintln!("{tag}: thread loads {worst:.1e}, network stiffness {e:.1e}");
            let e = rel(l.static_stiffness, num(&row["static_stiffness"]));
            assert!(
                e <= TOL_STATIC_STIFFNESS,
                "{tag}: static stiffness crate {:e}, reference {}",
                l.static_stiffness,
                row["static_stiffness"]
            );
            up(&mut w.static_stiffness, e, "static stiffness");
            let e = rel(l.network_deflection, num(&row["deflection"]));
            assert!(
                e <= TOL_DEFLECTION,
                "{tag}: deflection crate {:e}, reference {}",
                l.network_deflection,
                row["deflection"]
            );
            up(&mut w.deflection, e, "deflection");
            let e = rel(l.max_penetration, num(&row["max_penetration"]));
            assert!(
                e <= TOL_PENETRATION,
                "{tag}: max penetration crate {:e}, reference {}",
                l.max_penetration,
                row["max_penetration"]
            );
            up(&mut w.penetration, e, "max penetration");
            let life = network::life::life(p, f, c.rating).unwrap();
            let e = rel(life, num(&row["life"]));
            assert!(
                e <= TOL_LIFE,
                "{tag}: life crate {life:e}, reference {}",
                row["life"]
            );
            up(&mut w.life, e, "life");
        }
        let lift = network::life::lift_off(p).unwrap();
        match lift {
            None => assert!(
                r["lift_off"].is_null(),
                "{name}: reference lift-off {}",
                r["lift_off"]
            ),
            Some(lo) => {
                let e = rel(lo, num(&r["lift_off"]));
                assert!(
                    e <= TOL_LIFT_OFF,
                    "{name}: lift-off crate {lo}, reference {}",
                    r["lift_off"]
                );
                up(&mut w.lift_off, e, "lift-off");
            }
        }
    }
    eprintln!("worst relative disagreement: {w:#?}");
}
