//! The condensed interface laws of the elastic default (docs/model.md A27) where the machining
//! errors are as large as the clearance, and the static equilibrium at zero load there.
//!
//! Physics: every flank's load grows with its penetration and the network's bodies are linear
//! springs, so the force an interface carries never falls as its deflection grows (the
//! condensed law is the derivative of a convex potential). Found wrong on 2026-12-25: at a
//! 2 um clearance with IT5 errors, 127 of 200 tables of the default screw (20 draws, 5 rollers,
//! two interfaces) fell somewhere, their tangent down to -4.3e6 N/m, and a roller whose
//! threads touch at rest on one interface had its other interface's play interpolated by one
//! cubic (a force of the wrong sign over microns). And the zero-load equilibrium was the
//! centred assembly even where a roller's play lies beside the centre, with roller forces that
//! did not sum to zero.

use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};

/// The default screw at clearance `b` (m) and contact angle `deg` (IT5, the paper's per-thread
/// errors).
fn params(b: f64, deg: f64) -> Params {
    Params::resolve(Inputs {
        clearance: b,
        contact_angle: deg.to_radians(),
        ..Inputs::default()
    })
    .unwrap()
}

/// Issue 27's 24 mm screw (40 threads, 5 rollers) as a clearance design of `b` (m).
fn screw_24mm(b: f64) -> Params {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/configs/double_nut_24mm.toml"
    );
    let mut i = Inputs::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    i.preload = 0.0;
    i.clearance = b;
    Params::resolve(i).unwrap()
}

fn model(p: &Params, j: u64) -> Model {
    Model::with_errors(p, &MachiningErrors::of(p, p.inputs.seed, j))
}

/// Every condensed law of draws `draws` of `p`, sampled every 5 nm over +-3 clearances plus
/// 6 um: the force never falls and the tangent is never negative. Returns the number of
/// laws looked at.
fn assert_monotone(p: &Params, draws: std::ops::Range<u64>) -> usize {
    let reach = 3.0 * p.inputs.clearance + 6e-6;
    let steps = (2.0 * reach / 5e-9) as usize;
    let mut laws = 0;
    for j in draws {
        let m = model(p, j);
        for k in 0..m.rollers {
            for side in 0..2 {
                let law = |z: f64| {
                    if side == 0 {
                        m.screw_elastic(k, z)
                    } else {
                        m.nut_elastic(k, z)
                    }
                };
                let mut prev = f64::NEG_INFINITY;
                for i in 0..=steps {
                    let z = -reach + i as f64 * 5e-9;
                    let (f, kz) = law(z);
                    assert!(
                        f >= prev && kz >= 0.0,
                        "draw {j} roller {k} side {side}: at z = {z:e} m force {f:e} N after \
                         {prev:e} N, tangent {kz:e} N/m"
                    );
                    prev = f;
                }
                laws += 1;
            }
        }
    }
    laws
}

#[test]
fn condensed_laws_never_fall_where_errors_match_the_clearance() {
    let mut laws = 0;
    for (b, deg) in [(2e-6, 45.0), (5e-6, 30.0), (2e-6, 40.0)] {
        laws += assert_monotone(&params(b, deg), 0..8);
    }
    laws += assert_monotone(&screw_24mm(2e-6), 0..4);
    assert_eq!(laws, 3 * 8 * 10 + 4 * 10);
}

/// The same on preloaded designs, whose tables pass through zero load with a stiffness: an
/// interference preload at 30 deg and a double nut at 40 deg (2 kN, IT5).
#[test]
fn preloaded_condensed_laws_never_fall() {
    use rollerscrew::params::PreloadMethod;
    for (method, deg) in [
        (PreloadMethod::Interference, 30.0),
        (PreloadMethod::DoubleNut, 40.0),
    ] {
        let p = Params::resolve(Inputs {
            clearance: 0.0,
            preload: 2000.0,
            preload_method: method,
            contact_angle: f64::to_radians(deg),
            ..Inputs::default()
        })
        .unwrap();
        assert_eq!(assert_monotone(&p, 0..4), 4 * 10);
    }
}

/// At zero load on clearance designs whose rollers' plays do not all hold the centre: the
/// roller forces sum to zero, and the equilibrium is the centred assembly where the interval of
/// equilibria holds it, else that interval's middle. The interval's ends are bounded by the
/// equilibria under a load of -+1 mN (independent solves; 1 mN moves a roller about 6 nm beyond
/// the edge of its play). Where the interval is wider than 1 nm no roller carries a force and
/// the static stiffness is zero; where rollers carry forces, they push both ways.
#[test]
fn the_zero_load_equilibrium_balances_in_the_middle_of_the_play() {
    let mut seen = [0usize; 2];
    for (p, draws) in [
        (params(2e-6, 45.0), 0..20),
        (params(2e-6, 35.0), 0..20),
        (screw_24mm(1e-6), 0..20),
    ] {
        for j in draws {
            let m = model(&p, j);
            let eq = rollerscrew::statics::solve(&m, 0.0, 0.0).unwrap();
            let sum: f64 = eq.roller_forces.iter().sum();
            let biggest = eq.roller_forces.iter().fold(0.0f64, |a, f| a.max(f.abs()));
            // The solve's force tolerance is 1e-12 N; the sum measured within 4.1e-14 N, tolerance 4e-13 N.
            assert!(
                sum.abs() <= 4e-13,
                "draw {j}: roller forces sum to {sum:e} N"
            );
            let lo = rollerscrew::statics::solve(&m, -1e-3, 0.0).unwrap().w_m;
            let hi = rollerscrew::statics::solve(&m, 1e-3, 0.0).unwrap().w_m;
            assert!(lo <= hi, "draw {j}: {lo:e} > {hi:e}");
            let width = hi - lo;
            // The centred assembly where the play holds it, else the play's middle: measured
            // within 1.4e-9 m (the two 1 mN ends' approaches differ), tolerance 1.4e-8 m.
            let expect = if lo < 0.0 && 0.0 < hi {
                0.0
            } else {
                0.5 * (lo + hi)
            };
            assert!(
                (eq.w_m - expect).abs() <= 1.4e-8,
                "draw {j}: w {:e} m, the play [{lo:e}, {hi:e}] m",
                eq.w_m
            );
            let k = rollerscrew::statics::static_stiffness(&m, &eq).unwrap_or(0.0);
            assert!(
                k.is_finite() && k >= 0.0,
                "draw {j}: static stiffness {k:e} N/m"
            );
            // A play wider than the flanks' 1 nm damping ramp: the assembly floats in it.
            if width > 1e-9 {
                seen[0] += 1;
                assert_eq!(
                    biggest, 0.0,
                    "draw {j}: a roller carries a force in the play"
                );
                assert_eq!(k, 0.0, "draw {j}: static stiffness {k:e} N/m in the play");
            }
            if biggest > 1e-9 {
                seen[1] += 1;
                let push = eq.roller_forces.iter().any(|&f| f > 0.0);
                let pull = eq.roller_forces.iter().any(|&f| f < 0.0);
                assert!(push && pull && k > 0.0, "draw {j}: {:?}", eq.roller_forces);
            }
        }
    }
    // Both kinds occur: 24 mm draws 1, 7 and 19 at 1 um have their rollers pushing each other.
    assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
}

/// The friction's normal forces at zero load: each roller interface's sum of flank loads at
/// the condensed model's static equilibrium against the full network (every roller coupled,
/// a separate Newton solve on its potential) at zero load, where a roller's threads fight at
/// rest (errors beyond the play). The per-roller condensation leaves out the rollers'
/// coupling through the screw and nut (A27), so they agree to a few per cent, not to
/// rounding; a roller moved off its fighting threads' balance (the zero-load centring did that
/// for a moment on 2026-12-25: 435 N against the network's 211 N) is off by its whole load.
#[test]
fn zero_load_flank_loads_match_the_full_network() {
    let mut worst: f64 = 0.0;
    let mut fighting = 0;
    for (p, draws) in [(screw_24mm(2e-6), 0..10), (params(2e-6, 35.0), 0..10)] {
        let n = p.threads();
        for j in draws {
            let e = MachiningErrors::of(&p, p.inputs.seed, j);
            let m = Model::with_errors(&p, &e);
            let eq = rollerscrew::statics::solve(&m, 0.0, 0.0).unwrap();
            let src = eq.sources();
            let net = rollerscrew::network::Network::from_params(&p, &e, None).unwrap();
            let sol = rollerscrew::network::solve::solve(&net, 0.0, None).unwrap();
            let mut pairs = Vec::new();
            for k in 0..m.rollers {
                let [zs, _, zn, _] = m.contact_displacements(&eq.y, &src, k);
                let full_s: f64 = sol.screw_elastic[k * n..(k + 1) * n].iter().sum();
                let full_n: f64 = sol.nut_elastic[k * n..(k + 1) * n].iter().sum();
                pairs.push((m.screw_contact(k, zs, 0.0).elastic_sum, full_s));
                pairs.push((m.nut_contact(k, zn, 0.0).elastic_sum, full_n));
            }
            let scale = pairs.iter().fold(0.0f64, |a, &(_, b)| a.max(b));
            if scale > 1.0 {
                fighting += 1;
            }
            for (a, b) in pairs {
                worst = worst.max((a - b).abs() / scale.max(1.0));
            }
        }
    }
    assert!(
        fighting >= 10,
        "{fighting} draws with threads fighting at rest"
    );
    // Measured 2.1e-2 of the draw's largest sum (19 of 20 draws fighting), tolerance 0.2; the
    // roller moved off its balance was 1.06 off.
    assert!(worst < 0.2, "worst {worst:e}");
}
