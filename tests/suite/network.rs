//! The thread network (issue 12): limits, mechanics and the tooth model, each against a value
//! derived here independently of the code under test.
//!
//! Sources of the expected values: the discrete two-rail ladder of a bolt and nut (each thread
//! a spring between a screw rail and a nut rail) and its continuous shear-lag limit, the
//! distribution of H. Sopwith, "The distribution of load in screw threads", Proc. IMechE 159
//! (1948) 373-383, q(z) = F mu cosh(mu (L - z)) / sinh(mu L); the rigid double nut's Hertz
//! lift-off 2^(3/2) P and its zero-load stiffness 2^(2/3) times below the interference preload
//! (two Hertz contacts preloaded against each other, e.g. Harris & Kotzalas, Rolling Bearing
//! Analysis, 5th ed., ch. on preloading); the cantilever formulas of Timoshenko & Gere.

use crate::common::agreement::agrees;
use crate::common::quadrature;
use quadrature::simpson;

use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::contact::tooth;
use rollerscrew::model::Model;
use rollerscrew::network::{self, solve, ContactLaw, Network, Spec, Stiffnesses};
use rollerscrew::params::{Inputs, LoadSharing, Mounting, Params, PreloadMethod};
use rollerscrew::statics;

fn params(f: impl FnOnce(&mut Inputs)) -> Params {
    let mut i = Inputs::default();
    f(&mut i);
    Params::resolve(i).unwrap()
}

fn errors(p: &Params) -> MachiningErrors {
    let i = &p.inputs;
    MachiningErrors::of(p, i.seed, 0)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

// ---------------------------------------------------------------- limits

/// Rigid bodies and no tooth compliance (`uniform`) reproduce the rigid-body statics of
/// `statics::solve`, a different algorithm (nested monotone Newton on the contact
/// displacement), to 1e-9: every roller's force and the static stiffness.
#[test]
fn uniform_network_is_the_rigid_body_model() {
    for (clearance, preload, sd) in [
        (20e-6, 0.0, 0.44e-6),
        (20e-6, 0.0, 0.0),
        (0.0, 2000.0, 0.75e-6),
        (5e-6, 0.0, 1.1e-6),
    ] {
        let p = params(|i| {
            i.load_sharing = LoadSharing::Uniform;
            i.clearance = clearance;
            i.preload = preload;
            i.sd = sd;
        });
        let model = Model::new(&p, 0);
        let net = Network::from_params(&p, &errors(&p), None).unwrap();
        for load in [1000.0, 5000.0, 16000.0, -3000.0] {
            let eq = statics::solve(&model, load, 0.0).unwrap();
            let k_ref = statics::static_stiffness(&model, &eq).unwrap();
            let sol = solve::solve(&net, load, None).unwrap();
            let n = p.threads();
            for k in 0..p.rollers() {
                let fk: f64 = sol.screw_force[k * n..(k + 1) * n].iter().sum();
                assert!(
                    // measured 3.24e-14, tolerance 3.2e-13
                    agrees((fk - eq.roller_forces[k]) / load, 3.2e-13),
                    "roller {k} at {load} N: {fk} vs {}",
                    eq.roller_forces[k]
                );
            }
            let k_net = network::with_screw_path(&p, solve::stiffness(&net, &sol).unwrap());
            // measured 1.69e-12, tolerance 1.6e-11
            assert!(agrees(rel(k_net, k_ref), 1.6e-11), "{k_net} vs {k_ref}");
            // Both solvers stop at a force residual of 1e-12 of the load, which leaves the
            // penetration of order 1e-12 of itself: measured 5.24e-13 (5000 N, 20 um, IT5),
            // tolerance 5.2e-12.
            assert!(agrees(
                rel(sol.max_penetration, eq.max_penetration_m),
                5.2e-12
            ));
        }
    }
}

/// The elastic network tends to the rigid one as the bodies stiffen: with zero tooth compliance
/// the stiffness error falls like 1/A (a factor 10 per decade of area).
#[test]
fn elastic_network_tends_to_rigid_as_bodies_stiffen() {
    let rigid = params(|i| {
        i.load_sharing = LoadSharing::Uniform;
        i.sd = 0.0;
        i.error_model = rollerscrew::params::ErrorModel::Paper;
    });
    let net = Network::from_params(&rigid, &errors(&rigid), None).unwrap();
    let k_rigid = solve::stiffness(&net, &solve::solve(&net, 8000.0, None).unwrap()).unwrap();
    let mut errs = Vec::new();
    for scale in [1e1, 1e2, 1e3] {
        let p = params(|i| {
            i.sd = 0.0;
            i.error_model = rollerscrew::params::ErrorModel::Paper;
            i.area_screw = Some(rigid.area_screw_m2 * scale);
            i.area_nut = Some(rigid.area_nut_m2 * scale);
            i.area_roller = Some(rigid.area_roller_m2 * scale);
            i.tooth_compliance_screw = Some(0.0);
            i.tooth_compliance_nut = Some(0.0);
        });
        let net = Network::from_params(&p, &errors(&p), None).unwrap();
        let k = solve::stiffness(&net, &solve::solve(&net, 8000.0, None).unwrap()).unwrap();
        errs.push(rel(k, k_rigid));
    }
    // measured 0.000221, tolerance 0.001
    assert!(agrees(errs[2], 1e-3), "{errs:?}");
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            // measured 0.0471, tolerance 0.05
            agrees(ratio / 10.0 - 1.0, 0.05),
            "error ratio per decade {ratio} ({errs:?})"
        );
    }
}

/// A linear network: Hertz switched off (K infinite), contact compliances c_s and c_n, zero gaps.
fn linear_spec(
    n: usize,
    rollers: usize,
    ks: f64,
    kn: f64,
    kr: f64,
    c: (f64, f64),
    m: Mounting,
) -> Spec {
    Spec {
        threads: n,
        rollers,
        pitch: 2e-3,
        rigid: false,
        stiff: Stiffnesses {
            screw: ks,
            nut: kn,
            roller: kr,
            spacer: kn,
        },
        mounting: m,
        double_nut: false,
        law_screw: ContactLaw::new(f64::INFINITY, c.0),
        law_nut: ContactLaw::new(f64::INFINITY, c.1),
        gaps_screw: vec![0.0; n * rollers],
        gaps_nut: vec![0.0; n * rollers],
        shifts_screw: Vec::new(),
        shifts_nut: Vec::new(),
        preload: 0.0,
    }
}

/// The closed-form two-rail ladder. Thread loads Q_i (all rollers) obey
/// Q_{i+1} - (2 + beta) Q_i + Q_{i-1} = 0, beta = k_c (1/k_S + 1/k_N), k_c = N / (c_s + c_n), so
/// Q_i = A cosh(lambda i) + B sinh(lambda i), cosh lambda = 1 + beta/2. The two boundary rows:
/// same_end (screw and nut carry the remainder R_i = sum_{j>i} Q_j in opposite senses):
///   Q_1 - Q_0 = -beta (F - Q_0),  Q_{n-1} - Q_{n-2} = -beta Q_{n-1};
/// opposite_ends (both carry load in the same sense, the screw F - R_i):
///   Q_1 - Q_0 = k_c [-(F - Q_0)/k_N + Q_0/k_S],
///   Q_{n-1} - Q_{n-2} = k_c [-Q_{n-1}/k_N + (F - Q_{n-1})/k_S].
fn ladder(n: usize, f: f64, kc: f64, ks: f64, kn: f64, m: Mounting) -> Vec<f64> {
    let beta = kc * (1.0 / ks + 1.0 / kn);
    let lam = (1.0 + beta / 2.0).acosh();
    let c = |i: usize| (lam * i as f64).cosh();
    let s = |i: usize| (lam * i as f64).sinh();
    // Rows a A + b B = r.
    let (r1, r2) = match m {
        Mounting::SameEnd => (
            // (c1 - c0) A + (s1 - s0) B = -beta F + beta Q_0
            [
                c(1) - c(0) - beta * c(0),
                s(1) - s(0) - beta * s(0),
                -beta * f,
            ],
            [
                c(n - 1) - c(n - 2) + beta * c(n - 1),
                s(n - 1) - s(n - 2) + beta * s(n - 1),
                0.0,
            ],
        ),
        Mounting::OppositeEnds => {
            let (a, b) = (kc / kn, kc / ks);
            (
                [
                    c(1) - c(0) - (a + b) * c(0),
                    s(1) - s(0) - (a + b) * s(0),
                    -a * f,
                ],
                [
                    c(n - 1) - c(n - 2) + (a + b) * c(n - 1),
                    s(n - 1) - s(n - 2) + (a + b) * s(n - 1),
                    b * f,
                ],
            )
        }
    };
    let det = r1[0] * r2[1] - r1[1] * r2[0];
    let a = (r1[2] * r2[1] - r1[1] * r2[2]) / det;
    let b = (r1[0] * r2[2] - r1[2] * r2[0]) / det;
    (0..n).map(|i| a * c(i) + b * s(i)).collect()
}

/// Thread loads summed over rollers.
fn per_thread(sol: &solve::Solution, n: usize, rollers: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (0..rollers).map(|k| sol.nut_force[k * n + i]).sum())
        .collect()
}

#[test]
fn linear_two_rail_network_matches_the_closed_form_ladder() {
    let (n, nr) = (20, 5);
    let (ks, kn) = (2.9e10, 9.9e10);
    let c = (1.5e-9, 2.5e-9);
    let kc = nr as f64 / (c.0 + c.1);
    for m in [Mounting::SameEnd, Mounting::OppositeEnds] {
        let net = Network::build(linear_spec(n, nr, ks, kn, 0.0, c, m)).unwrap();
        let f = 16000.0;
        let sol = solve::solve(&net, f, None).unwrap();
        let q = per_thread(&sol, n, nr);
        let expect = ladder(n, f, kc, ks, kn, m);
        let total: f64 = expect.iter().sum();
        // measured 2.65e-14, tolerance 2.6e-13
        assert!(
            agrees(rel(total, f), 2.6e-13),
            "closed form balances: {total}"
        );
        for i in 0..n {
            assert!(
                // measured 1.3e-12, tolerance 1.2e-11
                agrees(rel(q[i], expect[i]), 1.2e-11),
                "{m:?} thread {i}: {} vs {}",
                q[i],
                expect[i]
            );
        }
        // Its compliance: the load point moves by sum over the nut segments and thread 0's
        // spring (same_end): D = Q_0 / k_c (screw held at thread 0).
        if m == Mounting::SameEnd {
            // measured 1.1e-15, tolerance 1e-14
            assert!(agrees(rel(sol.deflection, expect[0] / kc), 1e-14));
        }
    }
}

/// With the same linear law and many threads the distribution approaches the continuous
/// shear-lag solution q(z) = F mu cosh(mu (L - z)) / sinh(mu L) (Sopwith 1948), mu^2 = k_c'
/// (1/EA_S + 1/EA_N), k_c' = k_c / p, evaluated at the thread centres z_i = (i + 1/2) p.
#[test]
fn many_threads_approach_the_continuous_shear_lag_distribution() {
    let n = 400;
    let p = 2e-3 / 20.0; // the nut length of the default, 40 mm, cut into 400 threads
    let length = n as f64 * p;
    let (ea_s, ea_n) = (5.8e7, 2.0e8); // N
    let ks = ea_s / p;
    let kn = ea_n / p;
    let mu_l: f64 = 2.5; // a strongly non-uniform distribution
    let mu = mu_l / length;
    let kc_per_len = mu * mu / (1.0 / ea_s + 1.0 / ea_n);
    let kc = kc_per_len * p;
    let c = (0.5 / kc, 0.5 / kc); // one roller, two equal contacts in series
    let mut spec = linear_spec(n, 1, ks, kn, 0.0, c, Mounting::SameEnd);
    spec.pitch = p;
    let net = Network::build(spec).unwrap();
    let f = 10000.0;
    let sol = solve::solve(&net, f, None).unwrap();
    let q = per_thread(&sol, n, 1);
    let mut worst: f64 = 0.0;
    for (i, qi) in q.iter().enumerate() {
        let z = (i as f64 + 0.5) * p;
        let cont = f * mu * (mu * (length - z)).cosh() / (mu * length).sinh() * p;
        worst = worst.max(rel(*qi, cont));
    }
    assert!(
        // measured 4.12e-06, tolerance 4.1e-5
        agrees(worst, 4.1e-5),
        "largest deviation from the continuous solution {worst}"
    );
}

/// With three rails (roller segments present) and a linear law the ladder's load factor lies
/// between the rigid-roller and the no-roller-segment limits.
#[test]
fn roller_rail_stiffness_moves_the_ladder_between_its_limits() {
    let (n, nr) = (20, 5);
    let c = (1.5e-9, 2.5e-9);
    let lf = |kr: f64| {
        let net =
            Network::build(linear_spec(n, nr, 2.9e10, 9.9e10, kr, c, Mounting::SameEnd)).unwrap();
        let sol = solve::solve(&net, 16000.0, None).unwrap();
        network::load_factor(&sol.nut_force)
    };
    let (none, some, stiff) = (lf(0.0), lf(2.6e9), lf(1e16));
    assert!(none > 1.0 && stiff > 1.0);
    assert!(
        (some - none) * (some - stiff) < 0.0,
        "{some} not between {none} and {stiff}"
    );
}

// ---------------------------------------------------------------- mechanics

fn configs() -> Vec<Params> {
    vec![
        params(|_| {}),
        params(|i| i.mounting = Mounting::OppositeEnds),
        params(|i| {
            i.clearance = 0.0;
            i.preload = 2000.0;
        }),
        params(|i| {
            i.clearance = 0.0;
            i.preload = 2000.0;
            i.preload_method = PreloadMethod::DoubleNut;
            i.sd = 1.1e-6;
        }),
    ]
}

#[test]
fn forces_balance_to_1e9_of_the_load() {
    for p in configs() {
        let net = Network::from_params(&p, &errors(&p), None).unwrap();
        let n = p.threads();
        for load in [1000.0, 16000.0, -4000.0] {
            let sol = solve::solve(&net, load, None).unwrap();
            let screw: f64 = sol.screw_force.iter().sum();
            let nut: f64 = sol.nut_force.iter().sum();
            assert!(
                // measured 1.0e-11 on the component error model (2.1e-12 on the paper's),
                // tolerance 2e-11
                agrees((screw - load) / load, 2e-11),
                "screw {screw} vs {load}"
            );
            assert!(
                // measured 1.4e-11 (2.9e-12 on the paper's model), tolerance 2.9e-11
                agrees((nut - load) / load, 2.9e-11),
                "nut {nut} vs {load}"
            );
            if !net.spec.double_nut {
                for k in 0..p.rollers() {
                    let s: f64 = sol.screw_force[k * n..(k + 1) * n].iter().sum();
                    let t: f64 = sol.nut_force[k * n..(k + 1) * n].iter().sum();
                    // measured 9.6e-12 on the component error model (2.5e-13 on the paper's),
                    // tolerance 9.6e-11
                    assert!(agrees((s - t) / load, 9.6e-11), "roller {k} balance");
                }
            }
        }
    }
}

#[test]
fn the_potential_does_not_fall_under_small_admissible_perturbations() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(12);
    for p in configs() {
        let net = Network::from_params(&p, &errors(&p), None).unwrap();
        let sol = solve::solve(&net, 8000.0, None).unwrap();
        let e0 = solve::energy(&net, &sol.u, 8000.0);
        for _ in 0..200 {
            let h = 1e-8 * rng.random_range(0.1..1.0);
            let du: Vec<f64> = (0..sol.u.len())
                .map(|_| h * rng.random_range(-1.0..1.0))
                .collect();
            let u: Vec<f64> = sol.u.iter().zip(&du).map(|(a, b)| a + b).collect();
            let e = solve::energy(&net, &u, 8000.0);
            // Round-off of the energy sum: 1e-14 relative.
            assert!(e >= e0 - 1e-14 * e0.abs(), "{e} < {e0}");
        }
    }
}

#[test]
fn same_end_concentrates_load_at_the_first_thread_more_than_opposite_ends() {
    let first = |m: Mounting| {
        let p = params(|i| {
            i.mounting = m;
            i.sd = 0.0;
            i.error_model = rollerscrew::params::ErrorModel::Paper;
        });
        let r = network::loads(&p, 16000.0).unwrap();
        let q0: f64 = r
            .threads
            .iter()
            .filter(|t| t.thread == 0)
            .map(|t| t.nut_force)
            .sum();
        (q0, r.load_factor_nut, r.load_factor_screw)
    };
    let (a, b) = (first(Mounting::SameEnd), first(Mounting::OppositeEnds));
    assert!(a.0 > b.0, "first-thread load {} vs {}", a.0, b.0);
    assert!(a.1 > b.1 && a.2 > b.2, "{a:?} vs {b:?}");
}

#[test]
fn the_load_factor_grows_as_all_body_areas_shrink() {
    let base = Params::default_set();
    let mut last = 1.0;
    for scale in [4.0, 1.0, 0.5, 0.25] {
        let p = params(|i| {
            i.sd = 0.0;
            i.error_model = rollerscrew::params::ErrorModel::Paper;
            i.area_screw = Some(base.area_screw_m2 * scale);
            i.area_nut = Some(base.area_nut_m2 * scale);
            i.area_roller = Some(base.area_roller_m2 * scale);
        });
        let r = network::loads(&p, 16000.0).unwrap();
        assert!(
            r.load_factor_nut > last,
            "{scale}: {} <= {last}",
            r.load_factor_nut
        );
        last = r.load_factor_nut;
    }
}

/// Lift-off load of a double nut: the smallest load at which the first half's roller-nut
/// contacts carry nothing (bisection to 1e-6 of P).
fn lift_off(p: &Params) -> f64 {
    lift_off_of(
        &Network::from_params(p, &errors(p), None).unwrap(),
        p.inputs.preload,
    )
}

fn lift_off_of(net: &Network, pre: f64) -> f64 {
    let n = net.spec.threads;
    let split = net.spec.split();
    let half_a = |f: f64| -> f64 {
        let sol = solve::solve(net, f, None).unwrap();
        (0..net.spec.rollers)
            .map(|k| (0..split).map(|i| sol.nut_force[k * n + i]).sum::<f64>())
            .sum()
    };
    assert!(half_a(0.0) < -0.99 * pre, "half A carries -P at zero load");
    let (mut lo, mut hi) = (0.0, 6.0 * pre);
    while hi - lo > 1e-6 * pre {
        let mid = 0.5 * (lo + hi);
        if half_a(mid) < -1e-9 * pre {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[test]
fn rigid_double_nut_lifts_off_at_the_hertz_value_and_tooth_compliance_moves_it_toward_2p() {
    let pre = 2000.0;
    let dn = |f: &dyn Fn(&mut Inputs)| {
        params(|i| {
            i.clearance = 0.0;
            i.preload = pre;
            i.preload_method = PreloadMethod::DoubleNut;
            i.sd = 0.0;
            i.error_model = rollerscrew::params::ErrorModel::Paper;
            f(i);
        })
    };
    let rigid = lift_off(&dn(&|i| i.load_sharing = LoadSharing::Uniform));
    // measured 6.91e-07, tolerance 6.9e-6
    assert!(
        agrees(rel(rigid, 2f64.powf(1.5) * pre), 6.9e-6),
        "rigid {rigid}"
    );
    // Rigid bodies and teeth far more compliant than Hertz: the contacts are nearly linear
    // springs, whose preloaded pair lifts off at 2 P.
    let mut spec = Network::from_params(
        &dn(&|i| i.load_sharing = LoadSharing::Uniform),
        &MachiningErrors::draw(1, 0, 0.0, 5, 20),
        None,
    )
    .unwrap()
    .spec;
    spec.law_screw.c = 1e-5;
    spec.law_nut.c = 1e-5;
    spec.gaps_screw.iter_mut().for_each(|g| *g = 1e-3);
    spec.gaps_nut.iter_mut().for_each(|g| *g = 1e-3);
    let soft = lift_off_of(&Network::build(spec).unwrap(), pre);
    assert!(
        // measured 0.00231, tolerance 0.02
        agrees(rel(soft, 2.0 * pre), 0.02),
        "linear-spring limit {soft}"
    );
    // The default teeth: between the two.
    let elastic = lift_off(&dn(&|_| {}));
    assert!(elastic < rigid && elastic > 2.0 * pre * 0.98, "{elastic}");
}

#[test]
fn rigid_double_nut_is_2_to_the_2_3_less_stiff_than_interference_at_zero_load() {
    let k0 = |m: PreloadMethod| {
        let p = params(|i| {
            i.clearance = 0.0;
            i.preload = 2000.0;
            i.preload_method = m;
            i.sd = 0.0;
            i.error_model = rollerscrew::params::ErrorModel::Paper;
            i.load_sharing = LoadSharing::Uniform;
        });
        let net = Network::from_params(&p, &errors(&p), None).unwrap();
        solve::stiffness(&net, &solve::solve(&net, 0.0, None).unwrap()).unwrap()
    };
    let ratio = k0(PreloadMethod::Interference) / k0(PreloadMethod::DoubleNut);
    // measured 2.86e-12, tolerance 2.8e-11
    assert!(agrees(rel(ratio, 2f64.powf(2.0 / 3.0)), 2.8e-11), "{ratio}");
}

// ---------------------------------------------------------------- tooth compliance

#[test]
fn tooth_integrals_by_quadrature_match_the_closed_form() {
    for (t0, tr, h) in [
        (1e-3, 1.8e-3, 0.4e-3),
        (0.5e-3, 0.9e-3, 0.2e-3),
        (1e-3, 1.0001e-3, 0.3e-3),
    ] {
        let t = |y: f64| t0 + (tr - t0) * y / h;
        let bend = simpson(|y| y * y / t(y).powi(3), h, 2000);
        let shear = simpson(|y| 1.0 / t(y), h, 2000);
        assert!(
            // measured 5.43e-14, tolerance 5.4e-13
            agrees(rel(tooth::bending_integral(t0, tr, h), bend), 5.4e-13),
            "bending"
        );
        // measured 2.22e-15, tolerance 2.2e-14
        assert!(
            agrees(rel(tooth::shear_integral(t0, tr, h), shear), 2.2e-14),
            "shear"
        );
    }
}

/// Published closed forms for the uniform limit (t_r = t0): a plane-strain cantilever of
/// thickness t, height h, loaded at its tip by W per unit width bends by 4 W h^3 / (E' t^3) and
/// shears by (6/5) W h / (G t) (Timoshenko & Gere, Mechanics of Materials, cantilever with the
/// rectangular shear coefficient 6/5). The root terms follow Yamamoto (1980): for a root as wide
/// as the pitch the root-shear bracket is (3/2) ln 3.
#[test]
fn tooth_model_matches_the_cantilever_and_yamamoto_root_terms() {
    let (e, nu) = (210e9, 0.3);
    let e1 = e / (1.0 - nu * nu);
    let g = e / (2.0 * (1.0 + nu));
    let (t, h, w) = (1e-3, 0.4e-3, 1.0);
    let tooth = tooth::Tooth {
        t_load: t,
        t_root: t * (1.0 + 1e-9),
        height: h,
        pitch: 2e-3,
        width: w,
    };
    let c = tooth::compliance(&tooth, e, nu);
    // measured 2.25e-09, tolerance 2.2e-8
    assert!(agrees(
        rel(c.bending, 4.0 * h.powi(3) / (e1 * t.powi(3))),
        2.2e-8
    ));
    // measured 5e-10, tolerance 5e-9
    assert!(agrees(rel(c.shear, 1.2 * h / (g * t)), 5e-9));
    let wide = tooth::Tooth {
        t_root: 2e-3 * (1.0 - 1e-12),
        ..tooth
    };
    let c = tooth::compliance(&wide, e, nu);
    let expect = 2.0 / (std::f64::consts::PI * e1) * 1.5 * 3f64.ln();
    assert!(
        // measured 6.67e-13, tolerance 6.6e-12
        agrees(rel(c.root_shear, expect), 6.6e-12),
        "{} vs {expect}",
        c.root_shear
    );
    // measured 2e-12, tolerance 1.9e-11
    assert!(agrees(
        rel(
            c.root_inclination,
            12.0 * h * h / (std::f64::consts::PI * e1 * 4e-6)
        ),
        1.9e-11
    ));
}

/// A published value: Yamamoto's coefficients for the ISO 60-degree thread as printed by Liu, Jin,
/// Liu, Liu, Wang, Gao and Cui, "Load-carrying capacity of hole threads in TOBs bolted curved
/// T-stubs to circular steel tube connections", Engineering Structures 315 (2024) 118486, Eq. (7):
/// E delta / w of the root shear 1.246 (1 - nu^2) for the external (screw) thread and
/// 1.142 (1 - nu^2) for the internal (nut) thread, and of the tooth shear 0.84 (1 + nu) and
/// 1.164 (1 + nu), w the axial load per unit length of thread. The ISO basic profile gives the
/// tooth (as fractions of the pitch p): external t_r = 3p/4, internal t_r = 7p/8, both t0 = p/2
/// at the pitch line, heights sqrt(3)/8 p and 3 sqrt(3)/16 p from the pitch line to the root.
/// The printed values carry three (root shear, nut shear) and two (screw shear) decimals; they
/// are matched to 1e-3 relative (the closed form here gives 1.2454 for the published 1.246 and
/// 1.1632 for 1.164: Liu et al.'s last digit is up by one), the screw shear to half a unit of
/// its second decimal. Yamamoto's bending and root-inclination terms include the
/// radial component of the flank load (his lever arm is h - (t0/2) tan 30 deg), which
/// assumption A22 leaves out, so those two are not compared.
#[test]
fn iso_thread_root_shear_and_shear_match_the_published_yamamoto_coefficients() {
    let (e, nu) = (1.0, 0.3);
    let e1 = e / (1.0 - nu * nu);
    let g = e / (2.0 * (1.0 + nu));
    let p = 1.0;
    let s3 = 3f64.sqrt();
    // (t_root, height, published root shear, published shear, relative shear tolerance)
    for (tr, h, root_pub, shear_pub, shear_tol) in [
        (0.75 * p, s3 / 8.0 * p, 1.246, 0.84, 0.005 / 0.84),
        (0.875 * p, 3.0 * s3 / 16.0 * p, 1.142, 1.164, 1e-3),
    ] {
        let tooth = tooth::Tooth {
            t_load: 0.5 * p,
            t_root: tr,
            height: h,
            pitch: p,
            width: 1.0,
        };
        let c = tooth::compliance(&tooth, e, nu);
        let root = c.root_shear * e1;
        let shear = c.shear * g * 2.0;
        assert!(
            // measured 0.000609, tolerance 0.001
            agrees(rel(root, root_pub), 1e-3),
            "root shear {root} vs {root_pub}"
        );
        assert!(
            // measured 0.00327, tolerance 0.00595
            agrees(rel(shear, shear_pub), shear_tol),
            "shear {shear} vs {shear_pub}"
        );
    }
}

/// The tooth compliance of the default contact is of the size the literature reports for the
/// PRS (a few percent of the Hertz compliance at the mean load of 16 kN, Jones & Velinsky 2014
/// find the thread deflection a minor but not negligible share): between 1 % and 30 %.
#[test]
fn default_tooth_compliance_is_a_minor_share_of_hertz() {
    let p = Params::default_set();
    let q = 16000.0 / (p.rollers() * p.threads()) as f64;
    let hertz = 2.0 / 3.0 * (q / p.k_screw).powf(2.0 / 3.0) / q;
    let share = p.tooth_screw / hertz;
    assert!(share > 0.01 && share < 0.3, "{share}");
}

// ---------------------------------------------------------------- life and lift-off

/// Uniform sharing: the Lundberg-Palmgren system life over every flank is the catalogue life
/// (C_a / F)^3 1e6 rev (the per-contact capacities are scaled to the rating used); elastic
/// sharing loads the first threads more and shortens it.
#[test]
fn system_life_is_the_catalogue_life_for_uniform_sharing_and_shorter_when_elastic() {
    let c_a = 50_000.0;
    let f = 10_000.0;
    let uniform = params(|i| {
        i.load_sharing = LoadSharing::Uniform;
        i.sd = 0.0;
        i.error_model = rollerscrew::params::ErrorModel::Paper;
    });
    let l_u = network::life::life(&uniform, f, c_a).unwrap();
    let catalogue = (c_a / f).powi(3) * 1e6;
    // measured 4.4e-15, tolerance 4.4e-14
    assert!(agrees(rel(l_u, catalogue), 4.4e-14), "{l_u} vs {catalogue}");
    let elastic = params(|i| {
        i.sd = 0.0;
        i.error_model = rollerscrew::params::ErrorModel::Paper;
    });
    let l_e = network::life::life(&elastic, f, c_a).unwrap();
    assert!(l_e < l_u, "{l_e} vs {l_u}");
}

/// Preloaded life against a hand Lundberg-Palmgren sum over both flanks of every contact
/// (docs/model.md A24, A25, A28, A61), rigid bodies (`uniform`), no errors, P = 2 kN,
/// F = 3 kN (below the lift-off 2^1.5 P):
/// - interference: every thread's two flanks start at d0 = (q0 / K)^(2/3), q0 = P / (N n);
///   under F the interface moves by x d0 with (1 + x)^1.5 - (1 - x)^1.5 = F / P (the net of
///   N n threads), the same x at both interfaces (d0 scales out), so each of the N n contacts
///   of an interface has its front flank at q0 (1 + x)^1.5 and its back flank at
///   q0 (1 - x)^1.5, both stressed surfaces;
/// - double nut: each half has n/2 threads per roller and carries P at zero load, q0' = 2 P /
///   (N n) per contact; the halves carry q0' (1 +- x)^1.5 with the same x, N n / 2 contacts
///   of each interface at each.
///
/// L = 1e6 (sum_j (q_j / Q_j)^(3 e))^(-1/e), e = 10/9, Q_j the axial capacity of interface j's
/// contacts scaled to the rating used (C_a / computed C_a). x is found here by bisection.
#[test]
fn preloaded_life_is_the_hand_lundberg_palmgren_sum() {
    let (pre, f, c_a) = (2000.0, 3000.0, 50_000.0);
    let e = 10.0 / 9.0;
    let base = params(|i| {
        i.load_sharing = LoadSharing::Uniform;
        i.sd = 0.0;
        i.error_model = rollerscrew::params::ErrorModel::Paper;
    });
    let (nr, nt) = (base.rollers() as f64, base.threads() as f64);
    let r = network::life::ContactRatings::of(&base).unwrap();
    let scale = c_a / r.computed_rating_n;
    let caps = [
        scale * r.screw.contact_n * r.screw.axial_per_normal,
        scale * r.nut.contact_n * r.nut.axial_per_normal,
    ];
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let x: f64 = 0.5 * (lo + hi);
        if (1.0 + x).powf(1.5) - (1.0 - x).powf(1.5) < f / pre {
            lo = x;
        } else {
            hi = x;
        }
    }
    let x = 0.5 * (lo + hi);
    let life = |sum: f64| 1e6 * sum.powf(-1.0 / e);
    let flanks = |q_front: f64, q_back: f64, count: f64| -> f64 {
        caps.iter()
            .map(|c| count * ((q_front / c).powf(3.0 * e) + (q_back / c).powf(3.0 * e)))
            .sum()
    };
    let q0 = pre / (nr * nt);
    let interference = life(flanks(
        q0 * (1.0 + x).powf(1.5),
        q0 * (1.0 - x).powf(1.5),
        nr * nt,
    ));
    let q0d = 2.0 * pre / (nr * nt);
    let double_nut = life(flanks(
        q0d * (1.0 + x).powf(1.5),
        q0d * (1.0 - x).powf(1.5),
        nr * nt / 2.0,
    ));
    // Both below the unpreloaded catalogue life (C_a / F)^3 1e6: the preload costs life.
    let catalogue = (c_a / f).powi(3) * 1e6;
    assert!(interference < catalogue && double_nut < catalogue);
    for (method, hand, tol) in [
        // measured 5.2e-15, tolerance 5e-14
        (PreloadMethod::Interference, interference, 5e-14),
        // the spacer's interference is fitted to P by regula falsi: measured 1.7e-13,
        // tolerance 1.7e-12
        (PreloadMethod::DoubleNut, double_nut, 1.7e-12),
    ] {
        let p = params(|i| {
            i.load_sharing = LoadSharing::Uniform;
            i.sd = 0.0;
            i.error_model = rollerscrew::params::ErrorModel::Paper;
            i.clearance = 0.0;
            i.preload = pre;
            i.preload_method = method;
        });
        let l = network::life::life(&p, f, c_a).unwrap();
        eprintln!(
            "{method:?}: life {l:.6e} rev, hand {hand:.6e} (rel. {:.1e}), x = {x:.6}",
            rel(l, hand)
        );
        assert!(agrees(rel(l, hand), tol), "{method:?}: {l:e} vs {hand:e}");
    }
}

#[test]
fn interference_lift_off_is_the_hertz_value_with_rigid_bodies() {
    let p = params(|i| {
        i.load_sharing = LoadSharing::Uniform;
        i.sd = 0.0;
        i.error_model = rollerscrew::params::ErrorModel::Paper;
        i.clearance = 0.0;
        i.preload = 2000.0;
    });
    let l = network::life::lift_off(&p).unwrap().unwrap();
    // measured 2.7e-07, tolerance 2.6e-6
    assert!(agrees(rel(l, 2f64.powf(1.5) * 2000.0), 2.6e-6), "{l}");
}

/// A clearance with no load touches nothing: the stiffness is zero (with the reason), not the
/// Levenberg shift's, and no thread carries load.
#[test]
fn clearance_at_zero_load_has_no_stiffness() {
    let p = params(|_| {});
    let l = network::loads(&p, 0.0).expect("a result, not a failure");
    assert_eq!((l.static_stiffness, l.network_stiffness), (0.0, 0.0));
    assert!(l.stiffness_reason.is_some());
    assert_eq!(l.unloaded_threads, l.threads.len());
    assert!(l.load_factor_screw.is_nan(), "no mean load to divide by");
}

/// Load sharing among the rollers (issue 29 item 2, `loads` keys `rollers` and
/// `load_sharing_coefficient`): each roller is held axially by its contacts alone, so its screw
/// and nut totals are equal and the rollers' totals add up to the load; without errors on rigid
/// bodies every roller carries F / N (coefficient 1), and with the default errors on the
/// elastic network the coefficient is the most loaded roller's total over F / N, at least 1.
/// At 40 deg and 45 deg.
#[test]
fn roller_loads_balance_and_share_the_load() {
    for angle in [40f64, 45.0] {
        for (uniform, sd) in [(true, 0.0), (false, 1.5e-6)] {
            let p = params(|i| {
                i.contact_angle = angle.to_radians();
                i.sd = sd;
                // The paper's per-thread errors: without them the rigid rollers share alike.
                i.error_model = rollerscrew::params::ErrorModel::Paper;
                if uniform {
                    i.load_sharing = LoadSharing::Uniform;
                }
            });
            let f = 9_000.0;
            let r = network::loads(&p, f).unwrap();
            let nr = p.rollers() as f64;
            let total: f64 = r.rollers.iter().map(|x| x.screw_force).sum();
            // measured 8.6e-13 of F (45 deg, elastic); tolerance 8e-12
            assert!((total / f - 1.0).abs() < 8e-12, "{total}");
            for x in &r.rollers {
                // the Newton residual at the roller's nodes: measured 2.7e-13 of F, tolerance 2.7e-12
                assert!((x.screw_force - x.nut_force).abs() < 2.7e-12 * f, "{x:?}");
            }
            let max = r.rollers.iter().map(|x| x.screw_force).fold(0.0, f64::max);
            let hand = max / (total / nr);
            // the same quotient: tolerance 1e-14 (the round-off floor, docs/testing.md)
            assert!((r.load_sharing_coefficient - hand).abs() < 1e-14);
            if uniform {
                // measured 2.2e-16; tolerance 1e-14 (the round-off floor)
                assert!((r.load_sharing_coefficient - 1.0).abs() < 1e-14);
            } else {
                assert!(r.load_sharing_coefficient > 1.0);
            }
        }
    }
    // The command prints the same, a total per roller.
    let v = crate::common::cli::json(&["loads", "--load", "9000", "--json"]);
    let r = network::loads(&Params::default_set(), 9_000.0).unwrap();
    let rollers = v["rollers"].as_array().expect("rollers");
    assert_eq!(rollers.len(), r.rollers.len());
    for (a, b) in rollers.iter().zip(&r.rollers) {
        assert_eq!(a["roller"].as_u64(), Some(b.roller as u64));
        assert_eq!(a["screw_force"].as_f64(), Some(b.screw_force));
        assert_eq!(a["nut_force"].as_f64(), Some(b.nut_force));
    }
    assert_eq!(
        v["load_sharing_coefficient"].as_f64(),
        Some(r.load_sharing_coefficient)
    );
}
