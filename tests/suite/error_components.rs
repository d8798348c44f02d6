//! The component error model (issue 29, docs/model.md A65-A67) against hand solutions: a
//! roller's pitch-diameter error in the closed-form Hertz balance of rigid bodies, a linear
//! lead drift's thread loads, a flank shift that moves only the loaded flank, a roller's
//! thread position absorbed by its axial float, eccentricity's first-order roller shares, and
//! the paper's draw re-implemented here.

use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rollerscrew::contact::errors::{ComponentDraw, Layout, MachiningErrors};
use rollerscrew::model::Model;
use rollerscrew::network::{self, solve, Network};
use rollerscrew::params::{
    ErrorComponentInputs, ErrorModel, Inputs, LoadSharing, Params, ScrewAlignment,
};

/// A screw at contact angle `alpha_deg` with clearance `b` (m), screw and nut held coaxial,
/// every random error zero (the errors of a test are set by hand).
fn screw(alpha_deg: f64, sharing: LoadSharing, b: f64) -> Params {
    screw_with(alpha_deg, sharing, b, ScrewAlignment::Coaxial, 5)
}

fn screw_with(
    alpha_deg: f64,
    sharing: LoadSharing,
    b: f64,
    alignment: ScrewAlignment,
    rollers: u32,
) -> Params {
    Params::resolve(Inputs {
        contact_angle: alpha_deg.to_radians(),
        load_sharing: sharing,
        clearance: b,
        screw_alignment: alignment,
        rollers,
        sd: 0.0,
        error_model: ErrorModel::Components,
        error_components: Some(zero_components()),
        ..Inputs::default()
    })
    .unwrap()
}

/// Every component's sd zero.
fn zero_components() -> ErrorComponentInputs {
    let zero = Some(0.0);
    ErrorComponentInputs {
        lead_drift: zero,
        lead_periodic: zero,
        roller_diameter: zero,
        roller_thread_position: zero,
        screw_eccentricity: zero,
        nut_eccentricity: zero,
    }
}

/// The errors of one hand-made component draw.
fn errors_of(p: &Params, d: &ComponentDraw) -> MachiningErrors {
    let mut e = MachiningErrors::none(p.rollers(), p.threads());
    d.apply(&Layout::of(p), &mut e);
    e
}

fn draw(p: &Params) -> ComponentDraw {
    ComponentDraw {
        roller_diameter: vec![0.0; p.rollers()],
        roller_position: vec![0.0; p.rollers()],
        ..ComponentDraw::default()
    }
}

/// Each roller's share (N) on the rigid-body network.
fn roller_shares(p: &Params, e: &MachiningErrors, load: f64) -> Vec<f64> {
    let net = Network::from_params(p, e, None).unwrap();
    let sol = solve::solve(&net, load, None).unwrap();
    network::roller_loads(&sol, p.threads())
        .iter()
        .map(|r| r.screw_force)
        .collect()
}

/// Rigid bodies: roller k carries F_k = C (u - g_k)^(3/2), C = n (K_S^(-2/3) + K_N^(-2/3))^(-3/2),
/// the screw and nut flanks of its n threads in series, all rollers at one displacement u.
fn chain_constant(p: &Params) -> f64 {
    p.threads() as f64 * (p.k_screw.powf(-2.0 / 3.0) + p.k_nut.powf(-2.0 / 3.0)).powf(-1.5)
}

/// Solves sum_k C (u - g_k)^(3/2)_+ = F for u by bisection and returns every F_k.
fn hertz_balance(c: f64, gaps: &[f64], f: f64) -> Vec<f64> {
    let share = |u: f64| -> Vec<f64> {
        gaps.iter()
            .map(|&g| c * (u - g).max(0.0).powf(1.5))
            .collect()
    };
    let lo0 = gaps.iter().cloned().fold(f64::INFINITY, f64::min);
    let (mut lo, mut hi) = (lo0, lo0 + 1e-3);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if share(mid).iter().sum::<f64>() < f {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    share(0.5 * (lo + hi))
}

#[test]
fn a_smaller_roller_takes_the_share_of_the_closed_form_hertz_balance() {
    for alpha in [40.0, 30.0] {
        let b = 10e-6;
        let p = screw(alpha, LoadSharing::Uniform, b);
        let d = 1.5e-6; // roller 0's pitch diameter smaller by d
        let mut c = draw(&p);
        c.roller_diameter[0] = -d;
        let e = errors_of(&p, &c);
        let load: f64 = 6000.0;
        let got = roller_shares(&p, &e, load);
        // Hand rule: a roller smaller by d opens each of its meshes by (d / 2) cot(alpha).
        let cot = 1.0 / alpha.to_radians().tan();
        let mut gaps = vec![2.0 * b; p.rollers()];
        gaps[0] += d * cot;
        let want = hertz_balance(chain_constant(&p), &gaps, load);
        let worst = got
            .iter()
            .zip(&want)
            .fold(0.0f64, |m, (g, w)| m.max((g.abs() / w - 1.0).abs()));
        eprintln!("alpha {alpha}: worst relative share error {worst:.2e}");
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            // measured 2.0e-15 relative, tolerance 2e-14
            assert!(
                (g.abs() / w - 1.0).abs() < 2e-14,
                "alpha {alpha}: roller {k} {g} N against the hand balance {w} N"
            );
        }
        assert!(want[0] < want[1], "the smaller roller carries less");
    }
}

#[test]
fn a_linear_lead_drift_gives_thread_loads_of_its_shape() {
    let p = screw(40.0, LoadSharing::Uniform, 5e-6);
    let n = p.threads();
    let drift = 8e-6; // screw lead drift (m/m): +-0.15 um over the 38 mm between end threads
    let mut c = draw(&p);
    c.drift[0] = drift;
    let e = errors_of(&p, &c);
    let net = Network::from_params(&p, &e, None).unwrap();
    let mut signs = Vec::new();
    for load in [8000.0, -8000.0] {
        let sol = solve::solve(&net, load, None).unwrap();
        // Hand solution: every screw flank of a roller at one approach x, thread i's loaded
        // flank penetrated by x +- drift z_i, so (Q_i / K_S)^(2/3) is affine in z_i with slope
        // +-drift; the nut's flanks, without drift, carry the roller's load evenly.
        let ks = p.k_screw;
        let lin: Vec<f64> = sol.screw_force[..n]
            .iter()
            .map(|q| (q.abs() / ks).powf(2.0 / 3.0))
            .collect();
        let slope = (lin[n - 1] - lin[0]) / ((n - 1) as f64 * p.inputs.pitch);
        let off_line = lin.iter().enumerate().fold(0.0f64, |m, (i, l)| {
            m.max((l - lin[0] - slope * i as f64 * p.inputs.pitch).abs())
        });
        let even = load.abs() / (p.rollers() * n) as f64;
        let nut_dev = sol.nut_force[..n]
            .iter()
            .fold(0.0f64, |m, q| m.max((q.abs() / even - 1.0).abs()));
        eprintln!(
            "drift: slope error {:.2e}, off the line {off_line:.2e} m, nut {nut_dev:.2e}",
            (slope.abs() / drift - 1.0).abs()
        );
        // measured 2.7e-15 relative to the drift, tolerance 2.7e-14
        assert!(
            (slope.abs() / drift - 1.0).abs() < 2.7e-14,
            "slope {slope} against {drift}"
        );
        for (i, l) in lin.iter().enumerate() {
            let want = lin[0] + slope * i as f64 * p.inputs.pitch;
            // measured 3.1e-21 m, tolerance 3e-20 m
            assert!(
                (l - want).abs() < 3e-20,
                "thread {i}: {l} against the line {want}"
            );
        }
        for q in &sol.nut_force[..n] {
            // measured 1.3e-15 relative, tolerance 1.3e-14
            assert!(
                (q.abs() / even - 1.0).abs() < 1.3e-14,
                "nut thread {q} against {even}"
            );
        }
        signs.push(slope.signum());
    }
    assert_eq!(
        signs[0], -signs[1],
        "the reversed load loads the other flanks: slope reversed"
    );
}

#[test]
fn a_flank_shift_moves_only_the_loaded_flank() {
    // A thread shifted by s has its front gap b - s and its back gap b + s: under a load on the
    // front flanks the assembly is the symmetric one with gap b - s, under the reverse load the
    // one with b + s. On the rigid-body model's split flanks (statics) and on the network.
    for alpha in [40.0, 50.0] {
        let b = 8e-6;
        let s = 1.2e-6;
        let mut by_sharing = Vec::new();
        for sharing in [LoadSharing::Uniform, LoadSharing::Elastic] {
            let p = screw(alpha, sharing, b);
            let nt = p.rollers() * p.threads();
            let shifted = MachiningErrors {
                screw_shift: vec![s; nt],
                ..MachiningErrors::none(p.rollers(), p.threads())
            };
            let symmetric = |g: f64| MachiningErrors {
                screw: vec![g; nt],
                ..MachiningErrors::none(p.rollers(), p.threads())
            };
            let mut picked = Vec::new();
            for load in [5000.0, -5000.0] {
                let eq = |e: &MachiningErrors| {
                    rollerscrew::statics::solve(&Model::with_errors(&p, e), load, 0.0).unwrap()
                };
                let a = eq(&shifted);
                let rel = |x: f64, y: f64| (x / y - 1.0).abs();
                // measured against the matching one: k 0 to 4.7e-15, penetration 0 to 1.0e-14,
                // w 0 (the same solve, the law's sum in another order), tolerances 4.7e-14,
                // 1e-13, 1e-13; the other one's w differs by 7.7e-2 and more
                // The gap of the loaded flanks sets where the assembly sits (w, the common
                // contact displacement), the loads and stiffness at a load being the same.
                let same = |w: &rollerscrew::statics::Equilibrium| {
                    rel(a.contact_stiffness, w.contact_stiffness) < 4.7e-14
                        && rel(a.max_penetration_m, w.max_penetration_m) < 1e-13
                        && (a.w_m - w.w_m).abs() < 1e-13 * a.w_m.abs()
                };
                let (lo, hi) = (eq(&symmetric(-s)), eq(&symmetric(s)));
                for w in [&lo, &hi] {
                    eprintln!(
                        "{sharing:?} {alpha} {load}: k {:.2e} pen {:.2e} w {:.2e}",
                        rel(a.contact_stiffness, w.contact_stiffness),
                        rel(a.max_penetration_m, w.max_penetration_m),
                        (a.w_m - w.w_m).abs() / a.w_m.abs()
                    );
                }
                let (closer, farther) = (same(&lo), same(&hi));
                assert!(
                    closer != farther,
                    "{sharing:?} {alpha} deg {load} N: matches b - s {closer}, b + s {farther}"
                );
                picked.push(closer);
            }
            assert_ne!(
                picked[0], picked[1],
                "{sharing:?}: each load direction its own flank"
            );
            by_sharing.push(picked);
        }
        // The rigid-body law and the network's condensed laws load the same flank of a shifted
        // thread under the same load (one sign convention for the shifts in both).
        assert_eq!(by_sharing[0], by_sharing[1], "{alpha} deg");
    }
}

#[test]
fn a_rollers_thread_position_is_taken_up_by_its_axial_float() {
    // Roller k's thread displaced by s_k on the roller moves both of its meshes alike: the roller
    // sits s_k farther and every load is the same (the roller is axially free, region c).
    for alpha in [40.0, 45.0] {
        for sharing in [LoadSharing::Elastic, LoadSharing::Uniform] {
            let p = screw(alpha, sharing, 10e-6);
            let mut c = draw(&p);
            c.roller_diameter = vec![1e-6, -0.5e-6, 0.0, 2e-6, -1e-6]; // uneven sharing
            let base = errors_of(&p, &c);
            c.roller_position = vec![3e-6, -2e-6, 1e-6, 0.0, -4e-6];
            let moved = errors_of(&p, &c);
            assert!(moved.has_shifts());
            let (a, b) = (
                roller_shares(&p, &base, 6000.0),
                roller_shares(&p, &moved, 6000.0),
            );
            let dev = a
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (x, y)| m.max((x / y - 1.0).abs()));
            // measured 2.3e-15 to 1.6e-12 relative, tolerance 1.6e-11
            assert!(dev < 1.6e-11, "{sharing:?}: {a:?} against {b:?}");
            let st = |e: &MachiningErrors| {
                let m = Model::with_errors(&p, e);
                let eq = rollerscrew::statics::solve(&m, 6000.0, 0.0).unwrap();
                (eq.contact_stiffness, eq.roller_forces)
            };
            let ((ka, fa), (kb, fb)) = (st(&base), st(&moved));
            let dev2 = fa.iter().zip(&fb).fold((ka / kb - 1.0).abs(), |m, (x, y)| {
                m.max((x / y - 1.0).abs())
            });
            eprintln!("{sharing:?} {alpha}: network {dev:.2e}, model {dev2:.2e}");
            // measured 2.2e-16 to 3.4e-14, tolerance 3.4e-13
            assert!(dev2 < 3.4e-13, "{ka} {kb} {fa:?} {fb:?}");
        }
    }
}

#[test]
fn an_eccentric_screw_shares_the_load_as_e_cos_phase_to_first_order() {
    let alpha = 40.0f64;
    let b = 10e-6;
    let p = screw(alpha, LoadSharing::Uniform, b);
    let nr = p.rollers();
    let load = 6000.0;
    let phase: f64 = 0.7;
    let cot = 1.0 / alpha.to_radians().tan();
    // Per-roller stiffness of the rigid chain at the even share: dF_k/du = 1.5 C (u0 - 2b)^(1/2).
    let c = chain_constant(&p);
    let share = load / nr as f64;
    let k_r = 1.5 * c * (share / c).powf(1.0 / 3.0);
    let mut errs = Vec::new();
    for e in [0.04e-6, 0.02e-6] {
        let mut d = draw(&p);
        d.eccentricity[0] = [e * phase.cos(), e * phase.sin()];
        let got = roller_shares(&p, &errors_of(&p, &d), load);
        let mut worst: f64 = 0.0;
        for (k, g) in got.iter().enumerate() {
            let th = std::f64::consts::TAU * k as f64 / nr as f64;
            // The screw nearer roller k by e cos(theta_k - phase) closes its chain by that
            // times cot(alpha); sum_k cos(theta_k - phase) = 0 keeps u at first order.
            let want = share + k_r * e * (th - phase).cos() * cot;
            worst = worst.max((g.abs() - want).abs() / (k_r * e * cot));
        }
        eprintln!("eccentricity {e}: {worst:.3e}");
        errs.push(worst);
    }
    // measured 4.15e-4 and 2.07e-4 of the first-order amplitude (second order: halves with e,
    // ratio 2.003), tolerance 4e-3 and a ratio within 2 +- 0.1
    assert!(errs[0] < 4e-3, "{errs:?}");
    assert!(
        (errs[0] / errs[1] - 2.0).abs() < 0.1,
        "error not of second order: {errs:?}"
    );
}

#[test]
fn the_paper_model_is_the_per_thread_normal_draw_and_zero_components_change_nothing() {
    let inp = Inputs {
        contact_angle: 40f64.to_radians(),
        error_model: ErrorModel::Paper,
        sd: 0.75e-6,
        seed: 11,
        ..Inputs::default()
    };
    let p = Params::resolve(inp.clone()).unwrap();
    let n = p.rollers() * p.threads();
    // The paper's draw by hand: ChaCha8 of the seed on stream j, N(0, S_d) for every screw
    // thread, then every nut thread.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    rng.set_stream(3);
    let normal = Normal::new(0.0, 0.75e-6).unwrap();
    let hand: Vec<f64> = (0..2 * n).map(|_| normal.sample(&mut rng)).collect();
    let e = MachiningErrors::of(&p, 11, 3);
    assert_eq!(e.screw, hand[..n]);
    assert_eq!(e.nut, hand[n..]);
    assert!(!e.has_shifts());
    // The component model with every component zero: the same gaps, bit for bit, so its
    // network solves and models are the paper's.
    let q = Params::resolve(Inputs {
        error_model: ErrorModel::Components,
        error_components: Some(zero_components()),
        ..inp
    })
    .unwrap();
    let c = MachiningErrors::of(&q, 11, 3);
    assert_eq!(c.screw, e.screw);
    assert_eq!(c.nut, e.nut);
    assert!(!c.has_shifts());
    let (a, b) = (
        network::loads(&p, 5000.0).unwrap(),
        network::loads(&q, 5000.0).unwrap(),
    );
    assert_eq!(a.static_stiffness.to_bits(), b.static_stiffness.to_bits());
}

#[test]
fn the_load_sharing_spread_grows_with_the_accuracy_class() {
    // Over 12 draws per class of the default screw at 40 deg, the mean load-sharing coefficient
    // rises from class 1 to class 7 (every component's sd widens with the class).
    let mut last = 1.0;
    for class in [1, 5, 7] {
        let p = Params::resolve(Inputs {
            contact_angle: 40f64.to_radians(),
            accuracy_class: class,
            ..Inputs::default()
        })
        .unwrap();
        let mean = (0..12)
            .map(|j| {
                let e = MachiningErrors::of(&p, 1, j);
                let net = Network::from_params(&p, &e, None).unwrap();
                let sol = solve::solve(&net, 5000.0, None).unwrap();
                network::load_sharing_coefficient(&network::roller_loads(&sol, p.threads()))
            })
            .sum::<f64>()
            / 12.0;
        eprintln!("class {class}: mean coefficient {mean:.4}");
        assert!(mean > last, "class {class}: {mean} after {last}");
        last = mean;
    }
}

#[test]
fn a_floating_screw_centres_itself_and_three_rollers_share_alike() {
    // The floating screw's radial offset and tilt take out the first harmonic around the nut:
    // an eccentric screw and a once-per-turn lead error are a pure first harmonic, so the
    // rollers share alike; with three rollers any per-roller error is a mean plus a first
    // harmonic (a three-legged stool), so they share alike whatever their diameters.
    let even = |shares: &[f64], load: f64| {
        let m = load / shares.len() as f64;
        shares
            .iter()
            .fold(0.0f64, |w, f| w.max((f.abs() / m - 1.0).abs()))
    };
    for alpha in [40.0, 45.0] {
        let p = screw_with(
            alpha,
            LoadSharing::Uniform,
            10e-6,
            ScrewAlignment::Floating,
            5,
        );
        let mut d = draw(&p);
        d.eccentricity[0] = [1.5e-6, -0.8e-6];
        d.eccentricity[1] = [-0.4e-6, 0.9e-6];
        d.periodic[0] = [0.7e-6, 0.3e-6];
        let w = even(&roller_shares(&p, &errors_of(&p, &d), 6000.0), 6000.0);
        eprintln!("{alpha} deg, 5 rollers, eccentric and once-per-turn lead: {w:.2e}");
        // measured 3.3e-16 and 1.6e-15, tolerance 1.6e-14
        assert!(w < 1.6e-14, "{w}");
        let q = screw(alpha, LoadSharing::Uniform, 10e-6);
        let coaxial = even(&roller_shares(&q, &errors_of(&q, &d), 6000.0), 6000.0);
        assert!(
            coaxial > 0.1,
            "held coaxial the same errors share unevenly: {coaxial}"
        );
        let p3 = screw_with(
            alpha,
            LoadSharing::Uniform,
            10e-6,
            ScrewAlignment::Floating,
            3,
        );
        let mut d3 = draw(&p3);
        d3.roller_diameter = vec![2e-6, -1e-6, 0.5e-6];
        let w3 = even(&roller_shares(&p3, &errors_of(&p3, &d3), 6000.0), 6000.0);
        eprintln!("{alpha} deg, 3 rollers of three diameters: {w3:.2e}");
        // measured 8.4e-14 and 9.3e-14 (the network solver's balance), tolerance 9.3e-13
        assert!(w3 < 9.3e-13, "{w3}");
    }
}
