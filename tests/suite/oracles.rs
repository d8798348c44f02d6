//! Issue 11, item 5: oracles that can fail.
//!
//! Every expected value below is derived in this file from the raw inputs (the paper's Table 1,
//! the materials of docs/model.md A5, A6 and A13) with its formula written out beside it, and
//! compared with what the crate computes. Nothing here is copied from the code's output and no
//! function of the crate that computes a constant is called to build an expectation: where the
//! crate is used (the equilibrium solver, the Jacobian, the integrator, the binary) it is the
//! thing under test, and the oracle is a second, independent method.

use crate::common::quadrature;
use quadrature::simpson;

use crate::common::default_report;
use crate::common::limits;

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rollerscrew::linear::{operating, IN_OMEGA};
use rollerscrew::model::drive::{Drive, Force, Sources, Speed};
use rollerscrew::model::{state, Driven, Model};
use rollerscrew::params::{Inputs, Params};
use rollerscrew::solver::{dopri5, Control};
use rollerscrew::statics;
use serde_json::Value;
use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::Command;

// ---------------------------------------------------------------------------------------------
// The paper's inputs and the chosen materials, written out (MODEL.md s.4, docs/model.md A2-A13)
// ---------------------------------------------------------------------------------------------

const D_S: f64 = 19.5e-3; // screw pitch diameter (paper Table 1)
const D_R: f64 = 6.5e-3; // roller pitch diameter
const D_N: f64 = 32.5e-3; // nut pitch diameter
const PITCH: f64 = 2e-3; // p
const N_S: f64 = 5.0; // starts of the screw
const THREADS: f64 = 20.0; // n, engaged threads per roller
const ROLLERS: f64 = 5.0; // N
const ALPHA_DEG: f64 = 45.0; // contact angle (A2)
/// The contact angles every angle-dependent oracle runs at: the default, and two others at
/// which sin != cos and tan != cot, so that a swap of the two in the crate cannot hide.
const ANGLES_DEG: [f64; 3] = [ALPHA_DEG, 35.0, 50.0];
const E_MOD: f64 = 210e9; // steel (A5)
const NU: f64 = 0.3;
const RHO: f64 = 7850.0;
const L_SCREW: f64 = 0.3; // free screw length (A6)
const D_NUT_OUT: f64 = 48e-3; // nut tube outer diameter (A13)
const L_ROLLER: f64 = 50e-3; // roller length (A13)
const ZETA: f64 = 0.05; // default damping ratio (A7, A8)

/// Lead L = n_S p (MODEL.md s.1).
fn lead() -> f64 {
    N_S * PITCH
}

/// L / (2 pi): axial travel per radian.
fn lpr() -> f64 {
    lead() / (2.0 * PI)
}

/// Helix angle at pitch diameter d: lambda = atan(L / (pi d)) (MODEL.md s.1).
fn helix(d: f64) -> f64 {
    (lead() / (PI * d)).atan()
}

/// Hamrock & Brewe (1983) compliance k (delta_n = k Q^(2/3)) of the thread contact between the
/// roller and a body of pitch radius `r_body` (convex screw or concave nut), restated from
/// docs/hertz.md s.2-s.4 (the variant the crate claims: q = pi/2 - 1, not the Hamrock-Dowson
/// 0.5968 fit):
///   roller flank: a sphere of radius r_R / cos(alpha): rho_11 = rho_12 = cos(alpha) / r_R;
///   screw/nut flank: straight axially, rho_21 = 0; circumferentially (Meusnier)
///     rho_22 = +-cos(alpha) / r_body (+ screw, - nut);
///   1/R_x, 1/R_y the plane sums, labelled so that R_y >= R_x;
///   Sum = 1/R_x + 1/R_y, alpha_r = R_y / R_x, E' = E / (1 - nu^2) (two equal bodies);
///   kappa = alpha_r^(2/pi), E_ell = 1 + q / alpha_r, K_ell = pi/2 + q ln(alpha_r);
///   k = K_ell [ 9 Sum / (2 E_ell (pi kappa E')^2) ]^(1/3).
fn hamrock_brewe_k(r_body: f64, concave: bool, alpha_deg: f64) -> f64 {
    let alpha = alpha_deg.to_radians();
    let r_r = D_R / 2.0;
    let roller = alpha.cos() / r_r;
    let body = if concave { -1.0 } else { 1.0 } * alpha.cos() / r_body;
    let plane_1 = roller; // rho_11 + rho_21
    let plane_2 = roller + body; // rho_12 + rho_22
    let (inv_rx, inv_ry) = (plane_1.max(plane_2), plane_1.min(plane_2));
    let sum = inv_rx + inv_ry;
    let alpha_r = inv_rx / inv_ry; // R_y / R_x
    let e_prime = E_MOD / (1.0 - NU * NU);
    let q = PI / 2.0 - 1.0;
    let kappa = alpha_r.powf(2.0 / PI);
    let e_ell = 1.0 + q / alpha_r;
    let k_ell = PI / 2.0 + q * alpha_r.ln();
    k_ell * (9.0 * sum / (2.0 * e_ell * (PI * kappa * e_prime).powi(2))).powf(1.0 / 3.0)
}

/// Axial Hertz constant of one flank: F_a = K delta_a^(3/2) with
/// K = k^(-3/2) (sin(alpha) cos(lambda))^(5/2) (MODEL.md s.2; docs/hertz.md s.6: the normal
/// approach is delta_a sin a cos l, and the axial share of the normal load is sin a cos l).
fn axial_k(k: f64, lambda: f64, alpha_deg: f64) -> f64 {
    let alpha = alpha_deg.to_radians();
    k.powf(-1.5) * (alpha.sin() * lambda.cos()).powf(2.5)
}

/// Every resolved constant of the default set, by hand.
struct Hand {
    k_s: f64,
    k_n: f64,
    g: f64,
    k1: f64,
    k2: f64,
    m_r: f64,
    m_n: f64,
    m_s: f64,
    i1: f64,
    j_r: f64,
    j_eq: f64,
    c_s: f64,
    c_n: f64,
    c1: f64,
    c2: f64,
    /// Tooth compliances of one screw-roller and one roller-nut contact (m/N).
    tooth_s: f64,
    tooth_n: f64,
    /// Load-carrying sections of screw, nut ring and roller core (m^2).
    area_s: f64,
    area_n: f64,
    area_r: f64,
}

/// Depth of the PRS tooth from the pitch line to its root (A21, A22): the flank's normal makes
/// the contact angle alpha with the radial plane, so in the axial section the flank runs at
/// alpha to the radial direction's normal: going one unit deeper widens each side of the
/// tooth by cot(alpha). The tooth is p/2 thick at the pitch line and 0.9 p at the root:
/// 0.4 p = 2 h cot(alpha).
fn tooth_depth(alpha_deg: f64) -> f64 {
    let a = alpha_deg.to_radians();
    let cot = a.cos() / a.sin();
    (0.9 - 0.5) * PITCH / (2.0 * cot)
}

/// Axial compliance (m/N) of one PRS tooth whose load spreads over the width `w` (m), restated
/// from the module documentation of `contact::tooth` (Yamamoto's four terms): the bending and
/// shear integrals of the tapered cantilever t(y) = p/2 + 2 y cot(alpha) are computed here by
/// quadrature, not by their closed forms.
fn tooth_compliance(alpha_deg: f64, w: f64) -> f64 {
    let a = alpha_deg.to_radians();
    let h = tooth_depth(alpha_deg);
    let (t0, tr) = (0.5 * PITCH, 0.9 * PITCH);
    let t = |y: f64| t0 + 2.0 * y * a.cos() / a.sin();
    let e1 = E_MOD / (1.0 - NU * NU);
    let g = E_MOD / (2.0 * (1.0 + NU));
    let bending = 12.0 / e1 * simpson(|y| y * y / t(y).powi(3), h, 4000);
    let shear = 1.2 / g * simpson(|y| 1.0 / t(y), h, 4000);
    let root_incl = 12.0 * h * h / (PI * e1 * tr * tr);
    let r = PITCH / tr;
    let root_shear = 2.0 / (PI * e1)
        * (r * ((PITCH + tr / 2.0) / (PITCH - tr / 2.0)).ln() + 0.5 * (4.0 * r * r - 1.0).ln());
    (bending + shear + root_incl + root_shear) / w
}

fn hand() -> Hand {
    hand_at(ALPHA_DEG)
}

fn hand_at(alpha_deg: f64) -> Hand {
    let k_s = axial_k(
        hamrock_brewe_k(D_S / 2.0, false, alpha_deg),
        helix(D_S),
        alpha_deg,
    );
    let k_n = axial_k(
        hamrock_brewe_k(D_N / 2.0, true, alpha_deg),
        helix(D_N),
        alpha_deg,
    );
    // Teeth (A22): a screw tooth's load spreads over pi d_S / N, a nut tooth's over pi d_N / N,
    // a roller tooth's over half the roller's circumference; the two teeth of a contact in
    // series. Sections: screw and roller at their root diameters d - 2 h, the nut ring between
    // its root diameter d_N + 2 h and its outer diameter.
    let roller_tooth = tooth_compliance(alpha_deg, PI * D_R / 2.0);
    let depth = tooth_depth(alpha_deg);
    // G = E / (2 (1 + nu)) (isotropic elasticity).
    let g = E_MOD / (2.0 * (1.0 + NU));
    // K1 = pi G d^4 / (32 l) (solid circular shaft in torsion), K2 = pi d^2 E / (4 l) (bar).
    let k1 = PI * g * D_S.powi(4) / (32.0 * L_SCREW);
    let k2 = PI * D_S.powi(2) * E_MOD / (4.0 * L_SCREW);
    // Roller: solid cylinder d_R x 50 mm; J_R = m_R d_R^2 / 8 (A13).
    let m_r = RHO * PI / 4.0 * D_R * D_R * L_ROLLER;
    let j_r = m_r * D_R * D_R / 8.0;
    // Nut: tube, bore d_N, outer 48 mm, length n p (A13).
    let m_n = RHO * PI / 4.0 * (D_NUT_OUT.powi(2) - D_N.powi(2)) * THREADS * PITCH;
    // Axial screw mass: a third of the free length's mass (Rayleigh, fixed-free rod; A6).
    let m_s = RHO * PI / 4.0 * D_S * D_S * L_SCREW / 3.0;
    // Screw polar inertia of the free length: rho (pi d^4 / 32) l.
    let i1 = RHO * PI * D_S.powi(4) / 32.0 * L_SCREW;
    // J_eq = I1 + N m_R r_c^2 (omega_e/omega_S)^2 + N J_R (t/2)^2, r_c = (d_S + d_R)/2,
    // omega_e/omega_S = t / (2 (t + 1)), t = d_S / d_R (MODEL.md s.1 and s.2 (a), A1).
    let t = D_S / D_R;
    let r_c = (D_S + D_R) / 2.0;
    let j_eq = i1
        + ROLLERS * m_r * r_c * r_c * (t / (2.0 * (t + 1.0))).powi(2)
        + ROLLERS * j_r * (t / 2.0).powi(2);
    // Flank damping: 5 % of critical for one thread linearised at 10 N with the roller mass:
    // c = 2 zeta sqrt(k_lin m_R), k_lin = dF/dd at F = 10 N = 1.5 K^(2/3) (10 N)^(1/3) (A7).
    let c_flank = |k: f64| 2.0 * ZETA * (1.5 * k.powf(2.0 / 3.0) * 10f64.cbrt() * m_r).sqrt();
    Hand {
        k_s,
        k_n,
        g,
        k1,
        k2,
        m_r,
        m_n,
        m_s,
        i1,
        j_r,
        j_eq,
        c_s: c_flank(k_s),
        c_n: c_flank(k_n),
        // c1, c2: 5 % of critical on (K1, J_eq) and (K2, m_S) (A8): c = 2 zeta sqrt(k m).
        c1: 2.0 * ZETA * (k1 * j_eq).sqrt(),
        c2: 2.0 * ZETA * (k2 * m_s).sqrt(),
        tooth_s: tooth_compliance(alpha_deg, PI * D_S / ROLLERS) + roller_tooth,
        tooth_n: tooth_compliance(alpha_deg, PI * D_N / ROLLERS) + roller_tooth,
        area_s: PI / 4.0 * (D_S - 2.0 * depth).powi(2),
        area_n: PI / 4.0 * (D_NUT_OUT.powi(2) - (D_N + 2.0 * depth).powi(2)),
        area_r: PI / 4.0 * (D_R - 2.0 * depth).powi(2),
    }
}

/// The default set at contact angle `alpha_deg`.
fn at_angle(alpha_deg: f64) -> Inputs {
    Inputs {
        contact_angle: alpha_deg.to_radians(),
        ..Inputs::default()
    }
}

/// Asserts |got / want - 1| <= rel and returns that relative error.
fn close(what: &str, got: f64, want: f64, rel: f64) -> f64 {
    let e = (got / want - 1.0).abs();
    eprintln!("{what}: rel. error {e:.2e} (tolerance {rel:.0e})");
    assert!(
        e <= rel,
        "{what}: got {got:.12e}, expected {want:.12e} (rel. error {e:.2e} > {rel:.0e})"
    );
    e
}

// ---------------------------------------------------------------------------------------------
// The binary
// ---------------------------------------------------------------------------------------------

fn scratch_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollerscrew-oracles-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn config(tag: &str, text: &str) -> PathBuf {
    let f = scratch_dir(tag).join("c.toml");
    std::fs::write(&f, text).unwrap();
    f
}

/// Runs the binary, asserts exit 0 and a single JSON object on stdout.
fn run_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: status {:?}, stderr {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: stdout is not one JSON object ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

fn num(v: &Value, key: &str) -> f64 {
    let x = v
        .get(key)
        .unwrap_or_else(|| panic!("missing key {key} in {v}"))
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number: {}", v[key]));
    assert!(x.is_finite(), "{key} = {x} is not finite");
    x
}

fn list<'a>(v: &'a Value, key: &str) -> &'a Vec<Value> {
    v.get(key)
        .unwrap_or_else(|| panic!("missing key {key}"))
        .as_array()
        .unwrap_or_else(|| panic!("{key} is not a list"))
}

/// The echo keys every JSON object carries (CONTRACT.md common rules), with the expected values.
fn check_echo(v: &Value, clearance: f64, preload: f64, sd: f64, seed: u64, slide_roll: f64) {
    for (key, want) in [
        ("clearance", clearance),
        ("preload", preload),
        ("sd", sd),
        ("slide_roll", slide_roll),
    ] {
        let got = num(v, key);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1e-12),
            "echo {key}: {got} vs {want}"
        );
    }
    assert_eq!(v["seed"].as_u64(), Some(seed), "echo seed");
}

const IT5: f64 = 0.44e-6;

// ---------------------------------------------------------------------------------------------
// 1. Resolved constants of the default set
// ---------------------------------------------------------------------------------------------

#[test]
fn resolved_constants_equal_the_hand_formulas() {
    // Published figures of the default set (docs/hertz.md s.7 k, docs/model.md A4 and A6),
    // sanity for the hand formulas themselves.
    let h = hand();
    // The figures are rounded to their printed digits: measured 1.7e-5, 3.5e-6, 1.1e-4,
    // 8.8e-5, 1.9e-3; tolerances 1e-4, 3.5e-5, 1e-3, 8e-4, 2e-3.
    close(
        "k_S figure",
        hamrock_brewe_k(D_S / 2.0, false, ALPHA_DEG),
        2.2254e-7,
        1e-4,
    );
    close(
        "k_N figure",
        hamrock_brewe_k(D_N / 2.0, true, ALPHA_DEG),
        2.0396e-7,
        3.5e-5,
    );
    close("K_S figure", h.k_s, 3.876e9, 1e-3);
    close("K_N figure", h.k_n, 4.510e9, 8e-4);
    close("m_S figure", h.m_s, 0.234, 2e-3);
    // The angle moves the Hertz constants, the teeth and the sections the way the hand formulas
    // say: the oracles below are not insensitive to it.
    let (h35, h50) = (hand_at(35.0), hand_at(50.0));
    assert!(h35.k_s < h.k_s && h.k_s < h50.k_s, "K_S rises with alpha");
    assert!(
        h35.area_s > h.area_s && h.area_s > h50.area_s,
        "deeper teeth"
    );

    let mut worst = [0.0f64; 3];
    for alpha in ANGLES_DEG {
        let h = hand_at(alpha);
        let p = if alpha == ALPHA_DEG {
            Params::default_set()
        } else {
            Params::resolve(at_angle(alpha)).unwrap()
        };
        let w = |what: &str| format!("{what} at {alpha} deg");
        // Formulas that the code evaluates in the same closed form: rounding only.
        // measured <= 1.1e-16 (most 0), tolerance 1e-15
        let exact = 1e-15;
        for (what, got, want) in [
            ("G", p.shear_modulus_pa, h.g),
            ("K1", p.k1, h.k1),
            ("K2", p.k2_eff, h.k2),
            ("m_R", p.m_roller, h.m_r),
            ("m_N", p.m_nut_total, h.m_n),
            ("m_S", p.m_screw, h.m_s),
            ("I1", p.inputs.inertia_screw.unwrap(), h.i1),
            ("J_R", p.inputs.inertia_roller.unwrap(), h.j_r),
            ("J_eq", p.j_eq, h.j_eq),
            ("c1", p.c1, h.c1),
            ("c2", p.c2, h.c2),
            ("A_S", p.area_screw_m2, h.area_s),
            ("A_N", p.area_nut_m2, h.area_n),
            ("A_R", p.area_roller_m2, h.area_r),
        ] {
            worst[0] = worst[0].max(close(&w(what), got, want, exact));
        }
        // Hamrock-Brewe re-implemented from its published closed form: the only difference is
        // the order of floating-point operations in powf/ln chains.
        // measured <= 1.6e-15, tolerance 4e-15
        let hb = 4e-15;
        for (what, got, want) in [
            ("K_S", p.k_screw, h.k_s),
            ("K_N", p.k_nut, h.k_n),
            ("c_S", p.c_screw, h.c_s),
            ("c_N", p.c_nut, h.c_n),
        ] {
            worst[1] = worst[1].max(close(&w(what), got, want, hb));
        }
        // Teeth: the integrals by Simpson (4000 intervals) against the crate's closed forms.
        // measured <= 4.4e-16, tolerance 4e-15
        let teeth = 4e-15;
        for (what, got, want) in [
            ("tooth S", p.tooth_screw, h.tooth_s),
            ("tooth N", p.tooth_nut, h.tooth_n),
        ] {
            worst[2] = worst[2].max(close(&w(what), got, want, teeth));
        }
        eprintln!(
            "{alpha} deg hand: K_S {:.6e} K_N {:.6e} c_S {:.4e} c_N {:.4e} tooth S {:.4e} N {:.4e} A_S {:.4e}",
            h.k_s, h.k_n, h.c_s, h.c_n, h.tooth_s, h.tooth_n, h.area_s
        );

        // The same through `params --json` (CONTRACT keys; printed with full precision).
        let cfg = config(
            &format!("params-{alpha}"),
            &format!("contact_angle = {:e}\n", alpha.to_radians()),
        );
        let v = run_json(&["params", "--config", cfg.to_str().unwrap(), "--json"]);
        for (key, want, tol) in [
            ("k_contact_screw", h.k_s, hb),
            ("k_contact_nut", h.k_n, hb),
            ("k_torsion", h.k1, exact),
            ("k_compression", h.k2, exact),
            ("mass_nut", h.m_n, exact),
            ("mass_roller", h.m_r, exact),
            ("inertia_screw_eq", h.j_eq, exact),
            ("lead", lead(), exact),
            ("helix_angle", helix(D_S), exact),
            ("d_s", D_S, 0.0),
            ("d_r", D_R, 0.0),
            ("d_n", D_N, 0.0),
            ("pitch", PITCH, 0.0),
            ("screw_length", L_SCREW, 0.0),
            ("contact_angle", alpha.to_radians(), exact),
        ] {
            close(&w(&format!("params --json {key}")), num(&v, key), want, tol);
        }
        for (key, want) in [
            ("starts_screw", 5),
            ("threads_per_roller", 20),
            ("rollers", 5),
        ] {
            assert_eq!(v[key].as_u64(), Some(want), "{key}");
        }
        // Paper baseline: b = 0.02 mm, no preload, IT5, seed 1, s = 0.3.
        check_echo(&v, 0.02e-3, 0.0, IT5, 1, 0.3);
    }
    eprintln!(
        "worst rel. errors: closed forms {:.1e}, Hertz {:.1e}, teeth {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

// ---------------------------------------------------------------------------------------------
// 2. The axial eigenproblem written out by hand
// ---------------------------------------------------------------------------------------------

/// Tangent axial stiffness of one thread (both flanks) under the net per-thread load f (N), with
/// gap e (clearance b > 0, or interference e0 < 0): flanks d+ = z - e, d- = -z - e, force
/// K (d+^1.5 - d-^1.5) on loaded flanks. z is solved by bisection (the force is monotone), then
/// dF/dz = 1.5 K (sqrt(d+) + sqrt(d-)) over the loaded flanks. With one flank loaded this is
/// 1.5 K^(2/3) f^(1/3) (MODEL.md s.2).
fn thread_tangent(k: f64, e: f64, f: f64) -> f64 {
    let force = |z: f64| {
        let (dp, dm) = ((z - e).max(0.0), (-z - e).max(0.0));
        k * (dp.powf(1.5) - dm.powf(1.5))
    };
    let (mut lo, mut hi) = (-1e-3, 1e-3);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if force(mid) < f {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let z = 0.5 * (lo + hi);
    let (dp, dm) = ((z - e).max(0.0), (-z - e).max(0.0));
    1.5 * k * (dp.sqrt() + dm.sqrt())
}

/// Undamped natural frequencies (Hz, ascending) of the held-screw chain in axial coordinates
/// q = [a = (L/2pi) theta_S (if torsion is elastic), u_S, u_R1..u_RN, u_N]:
///   M = diag(J_eq/(L/2pi)^2, m_S, m_R, ..., m_R, m_N);
///   springs K1/(L/2pi)^2 (a-ground), K2 (u_S-ground), per roller n k_s on (a + u_S - u_Rk)
///   (z'_k of MODEL.md s.2 (b)) and n k_n on (u_Rk - u_N) (z_k of s.2 (d)).
/// Solved as the symmetric problem M^(-1/2) K M^(-1/2) (nalgebra).
fn chain_frequencies(h: &Hand, k1: Option<f64>, ks_thread: f64, kn_thread: f64) -> Vec<f64> {
    let nr = ROLLERS as usize;
    let off = usize::from(k1.is_some());
    let dim = off + 2 + nr;
    let (i_s, i_n) = (off, off + 1 + nr);
    let mut m = vec![0.0; dim];
    let mut kk = DMatrix::<f64>::zeros(dim, dim);
    // A spring s on the relative coordinate c . q adds s c c^T to K.
    let mut spring = |terms: &[(usize, f64)], s: f64| {
        for &(i, ci) in terms {
            for &(j, cj) in terms {
                kk[(i, j)] += s * ci * cj;
            }
        }
    };
    if let Some(k1) = k1 {
        m[0] = h.j_eq / lpr().powi(2);
        spring(&[(0, 1.0)], k1 / lpr().powi(2));
    }
    m[i_s] = h.m_s;
    m[i_n] = h.m_n;
    spring(&[(i_s, 1.0)], h.k2);
    let (ks, kn) = (THREADS * ks_thread, THREADS * kn_thread);
    for r in 0..nr {
        let i_r = off + 1 + r;
        m[i_r] = h.m_r;
        // z'_k = a + u_S - u_Rk (MODEL.md s.2 (b), a = L theta_S / (2 pi)), z_k = u_Rk - u_N.
        if k1.is_some() {
            spring(&[(0, 1.0), (i_s, 1.0), (i_r, -1.0)], ks);
        } else {
            spring(&[(i_s, 1.0), (i_r, -1.0)], ks);
        }
        spring(&[(i_r, 1.0), (i_n, -1.0)], kn);
    }
    let dyn_m = DMatrix::from_fn(dim, dim, |i, j| kk[(i, j)] / (m[i] * m[j]).sqrt());
    let eig = SymmetricEigen::new(dyn_m);
    let mut f: Vec<f64> = eig
        .eigenvalues
        .iter()
        .map(|&w2| w2.sqrt() / (2.0 * PI))
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

/// Model frequencies (Hz) of the linearisation of `p` at `mean` with the screw held.
fn model_frequencies(p: &Params, mean: f64) -> (Vec<f64>, usize) {
    let la = operating::analyse(p, mean, 0.0).unwrap();
    for m in &la.modal.modes {
        assert!(m.zeta.abs() < 1e-6, "undamped set: zeta {}", m.zeta);
    }
    (
        la.modal.modes.iter().map(|m| m.f).collect(),
        la.modal.zero_eigenvalues.len(),
    )
}

/// The hand chains and the hand Hertz energy of these oracles are the paper's rigid-body model
/// (every thread alike), so they run `uniform` load sharing; the elastic network's own oracles
/// are in tests/suite/network.rs.
fn undamped_frictionless(alpha_deg: f64, edit: impl FnOnce(&mut Inputs)) -> Params {
    let mut i = Inputs {
        contact_angle: alpha_deg.to_radians(),
        load_sharing: rollerscrew::params::LoadSharing::Uniform,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        friction: false,
        damping_ratio: 0.0,
        ..Inputs::default()
    };
    edit(&mut i);
    Params::resolve(i).unwrap()
}

fn compare_modes(what: &str, model: &[f64], hand: &[f64], tol: f64) -> f64 {
    assert_eq!(
        model.len(),
        hand.len(),
        "{what}: mode count {model:?} vs {hand:?}"
    );
    let mut worst = 0.0f64;
    for (a, b) in model.iter().zip(hand) {
        let e = (a / b - 1.0).abs();
        worst = worst.max(e);
        assert!(
            e < tol,
            "{what}: model {a:.3} Hz vs hand {b:.3} Hz ({e:.2e})"
        );
    }
    eprintln!("{what}: modes {model:.1?} Hz, worst rel. error {worst:.2e}");
    worst
}

#[test]
fn modes_equal_the_hand_written_chain() {
    for alpha in ANGLES_DEG {
        modes_at(alpha);
    }
}

/// The modes of the hand chains at contact angle `alpha_deg` (the Hertz constants K_S, K_N of
/// the hand formulas at that angle).
fn modes_at(alpha_deg: f64) {
    let h = hand_at(alpha_deg);
    let nn = ROLLERS * THREADS;

    // (a) Preload 2 kN, mean load 3 kN: both flanks of every thread stay loaded (lift-off of the
    // back flank would need f > 2^1.5 P/(N n) = 56.6 N per thread, here f = 30 N).
    let (pre, mean) = (2000.0, 3000.0);
    let e0s = -(pre / (nn * h.k_s)).powf(2.0 / 3.0); // e_0 = -(P / (N n K_j))^(2/3) (A11)
    let e0n = -(pre / (nn * h.k_n)).powf(2.0 / 3.0);
    let (ks, kn) = (
        thread_tangent(h.k_s, e0s, mean / nn),
        thread_tangent(h.k_n, e0n, mean / nn),
    );
    // Elastic torsion: the exact 3 + N DOF chain.
    let p = undamped_frictionless(alpha_deg, |i| {
        i.clearance = 0.0;
        i.preload = pre;
    });
    let (f_model, zeros) = model_frequencies(&p, mean);
    // measured <= 8.4e-9 (35, 45, 50 deg: 1.8e-10, 8.4e-9, 4.5e-9), tolerance 8e-8
    compare_modes(
        &format!("preloaded, elastic torsion at {alpha_deg} deg"),
        &f_model,
        &chain_frequencies(&h, Some(h.k1), ks, kn),
        8e-8,
    );
    assert_eq!(zeros, ROLLERS as usize + 1, "bristles + motor angle");
    // Rigid torsion (K1 = 1e9 N m/rad, the largest the set accepts; 2.6e5 x K1): the 2 + N DOF axial chain; the torsion mode leaves
    // the band and the rest converge to the chain without the a coordinate.
    let k1_rigid = 1e9;
    let p = undamped_frictionless(alpha_deg, |i| {
        i.clearance = 0.0;
        i.preload = pre;
        i.k_torsion = Some(k1_rigid);
    });
    let (f_model, _) = model_frequencies(&p, mean);
    let axial = chain_frequencies(&h, None, ks, kn);
    // The rigid torsion mode is the highest; compare the axial ones.
    let (torsion, rest) = f_model.split_last().unwrap();
    assert!(
        *torsion > 10.0 * axial.last().unwrap(),
        "torsion {torsion} Hz"
    );
    // K1 = 1e9 is not infinite: measured <= 1.4e-6 (8.0e-7, 1.2e-6, 1.4e-6), tolerance 1e-5
    compare_modes(
        &format!("preloaded, rigid torsion at {alpha_deg} deg"),
        rest,
        &axial,
        1e-5,
    );
    let with_full = chain_frequencies(&h, Some(k1_rigid), ks, kn);
    close(
        &format!("rigid torsion mode at {alpha_deg} deg"),
        *torsion,
        *with_full.last().unwrap(),
        // measured <= 5.6e-16, tolerance 5e-15
        5e-15,
    );

    // (b) The paper's clearance b = 0.02 mm, no errors, mean load 16 kN: one flank per thread,
    // tangent 1.5 K^(2/3) f^(1/3) with f = F / (N n).
    let mean = 16_000.0;
    let f = mean / nn;
    let ks = 1.5 * h.k_s.powf(2.0 / 3.0) * f.cbrt();
    let kn = 1.5 * h.k_n.powf(2.0 / 3.0) * f.cbrt();
    close(
        &format!("bisection tangent at {alpha_deg} deg"),
        thread_tangent(h.k_s, 0.02e-3, f),
        ks,
        // measured 8.9e-16, tolerance 8e-15
        8e-15,
    );
    let p = undamped_frictionless(alpha_deg, |_| {});
    let (f_model, _) = model_frequencies(&p, mean);
    compare_modes(
        &format!("b = 0.02 mm, 16 kN, elastic torsion at {alpha_deg} deg"),
        &f_model,
        &chain_frequencies(&h, Some(h.k1), ks, kn),
        // measured <= 7.3e-9 (4.2e-11, 7.3e-9, 3.9e-9), tolerance 7e-8
        7e-8,
    );
    // Static stiffness dF/dx of the same set: torsion (through the lead), K2 and the two
    // interfaces (N n threads each) in series:
    // 1/k = (L/2pi)^2 / K1 + 1/K2 + 1/(N n k_s) + 1/(N n k_n).
    let k_series = 1.0 / (lpr().powi(2) / h.k1 + 1.0 / h.k2 + 1.0 / (nn * ks) + 1.0 / (nn * kn));
    let la = operating::analyse(&p, mean, 0.0).unwrap();
    close(
        &format!("equilibrium static stiffness at {alpha_deg} deg"),
        la.point.static_stiffness,
        k_series,
        // measured <= 3.2e-14, tolerance 3e-13
        3e-13,
    );
    // measured <= 2.7e-10, tolerance 2.5e-9
    close(
        &format!("1/G(0) at {alpha_deg} deg"),
        la.static_stiffness(),
        k_series,
        2.5e-9,
    );
    eprintln!(
        "static stiffness: hand {k_series:.6e}, solver {:.6e}, 1/G(0) {:.6e}",
        la.point.static_stiffness,
        la.static_stiffness()
    );
}

// ---------------------------------------------------------------------------------------------
// 3. Zero modes and energy
// ---------------------------------------------------------------------------------------------

#[test]
fn zero_modes_are_exactly_the_bristle_invariants_and_the_motor_angle() {
    // Held screw, friction on (docs/model.md A16): N bristle invariants beta_k - s L theta_S /
    // (2 pi) plus the motor angle theta_in: exactly N + 1 zero eigenvalues, for a preloaded and
    // a clearance set.
    let n = ROLLERS as usize;
    for (preload, mean) in [(2000.0, 8000.0), (0.0, 16_000.0)] {
        let p = Params::resolve(Inputs {
            clearance: if preload > 0.0 { 0.0 } else { 0.02e-3 },
            preload,
            ..Inputs::default()
        })
        .unwrap();
        let la = operating::analyse(&p, mean, 0.0).unwrap();
        let dim = state::dim(n) + 1; // + motor angle
        assert_eq!(la.modal.eigenvalues.len(), dim);
        assert_eq!(
            la.modal.zero_eigenvalues.len(),
            n + 1,
            "P = {preload}: zero eigenvalues {:?}",
            la.modal.zero_eigenvalues
        );
        // Modes (a complex pair counted once) plus zeros account for every eigenvalue.
        let counted: usize = la
            .modal
            .modes
            .iter()
            .map(|m| if m.f_damped > 0.0 { 2 } else { 1 })
            .sum();
        assert_eq!(counted + n + 1, dim, "P = {preload}");
    }
}

/// Elastic energy of the held-screw state y (theta_in = 0, sd = 0), by hand:
/// 1/2 K1 phi^2 + 1/2 K2 u_S^2 + sum over flanks in contact of (2/5) K d^(5/2) (the potential of
/// F = K d^(3/2)) + the kinetic energies p^2 / (2 m).
fn hand_energy(h: &Hand, y: &[f64], e_s: f64, e_n: f64) -> f64 {
    let flank = |k: f64, e: f64, z: f64| {
        let (dp, dm) = ((z - e).max(0.0), (-z - e).max(0.0));
        THREADS * 0.4 * k * (dp.powf(2.5) + dm.powf(2.5))
    };
    let a = -lpr() * y[state::PHI]; // theta_S = theta_in - phi, theta_in = 0
    let mut e = 0.5 * h.k1 * y[state::PHI].powi(2)
        + 0.5 * h.k2 * y[state::U_S].powi(2)
        + y[state::P_S].powi(2) / (2.0 * h.j_eq)
        + y[state::P_AS].powi(2) / (2.0 * h.m_s)
        + y[state::P_N].powi(2) / (2.0 * h.m_n);
    for k in 0..ROLLERS as usize {
        let u_r = y[state::u_r(k)];
        e += y[state::p_r(k)].powi(2) / (2.0 * h.m_r)
            + flank(h.k_s, e_s, y[state::U_S] + a - u_r)
            + flank(h.k_n, e_n, u_r - y[state::U_N]);
    }
    e
}

#[test]
fn energy_function_equals_the_hand_energy_at_other_angles() {
    // The model's energy against the hand energy (the Hertz potentials with K_S, K_N of the
    // hand formulas at the angle), at rest and displaced, preloaded 2 kN.
    let pre = 2000.0;
    let nn = ROLLERS * THREADS;
    for alpha in &ANGLES_DEG[1..] {
        let h = hand_at(*alpha);
        let p = undamped_frictionless(*alpha, |i| {
            i.clearance = 0.0;
            i.preload = pre;
        });
        let model = Model::new(&p, 0);
        let eq = statics::solve(&model, 0.0, 0.0).unwrap();
        let src = Drive {
            speed: Speed::Held,
            force: Force::constant(0.0),
        }
        .at(0.0);
        let (e_s, e_n) = (
            -(pre / (nn * h.k_s)).powf(2.0 / 3.0),
            -(pre / (nn * h.k_n)).powf(2.0 / 3.0),
        );
        let mut y = eq.y.clone();
        y[state::U_N] += 1e-6;
        y[state::PHI] += 5e-4;
        for k in 0..model.rollers {
            y[state::p_r(k)] += h.m_r * 0.01 * (k as f64 - 1.5);
        }
        for (what, s) in [("equilibrium", &eq.y), ("displaced", &y)] {
            close(
                &format!("energy at {what}, {alpha} deg"),
                model.energy(s, &src),
                hand_energy(&h, s, e_s, e_n),
                // measured <= 6.7e-16, tolerance 6e-15
                6e-15,
            );
        }
    }
}

#[test]
fn energy_drift_is_small_against_the_vibration_energy() {
    let h = hand();
    let pre = 2000.0;
    let p = undamped_frictionless(ALPHA_DEG, |i| {
        i.clearance = 0.0;
        i.preload = pre;
    });
    let model = Model::new(&p, 0);
    let eq = statics::solve(&model, 0.0, 0.0).unwrap();
    let drive = Drive {
        speed: Speed::Held,
        force: Force::constant(0.0),
    };
    let nn = ROLLERS * THREADS;
    let (e_s, e_n) = (
        -(pre / (nn * h.k_s)).powf(2.0 / 3.0),
        -(pre / (nn * h.k_n)).powf(2.0 / 3.0),
    );
    let src = drive.at(0.0);
    let mut y = eq.y.clone();
    y[state::U_N] += 1e-6;
    y[state::PHI] += 5e-4;
    for k in 0..model.rollers {
        y[state::p_r(k)] += h.m_r * 0.01 * (k as f64 - 1.5);
    }
    y[state::P_AS] += h.m_s * 0.005;
    // The model's energy function against the hand energy, at rest and displaced.
    for (what, s) in [("equilibrium", &eq.y), ("displaced", &y)] {
        close(
            &format!("energy at {what}"),
            model.energy(s, &src),
            hand_energy(&h, s, e_s, e_n),
            // measured <= 5.6e-16, tolerance 5e-15
            5e-15,
        );
    }
    let e_vib = hand_energy(&h, &y, e_s, e_n) - hand_energy(&h, &eq.y, e_s, e_n);
    let mut energies = vec![model.energy(&y, &src)];
    let sys = Driven {
        model: &model,
        drive,
    };
    let opts = rollerscrew::experiments::integrator_options(&model, 1e-11, 1e-15, 1e-11);
    dopri5::integrate(&sys, 0.0, &mut y, 0.05, &opts, |s| {
        energies.push(model.energy(s.y1, &drive.at(s.t1)));
        Control::Continue
    })
    .unwrap();
    let drift = energies
        .iter()
        .map(|e| (e - energies[0]).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "energy: total {:.4e} J, vibration {e_vib:.4e} J, max drift {drift:.3e} J = {:.2e} of the vibration energy over {} steps",
        energies[0],
        drift / e_vib,
        energies.len() - 1
    );
    assert!(e_vib > 0.0);
    // measured 1.06e-7, tolerance 1e-6
    assert!(
        drift / e_vib < 1e-6,
        "drift {:.2e} of the vibration energy",
        drift / e_vib
    );
}

// ---------------------------------------------------------------------------------------------
// 4. Step: friction offset in steady sliding and the rise time of the linear model
// ---------------------------------------------------------------------------------------------

/// Steady-sliding friction torque by hand (MODEL.md s.3), screw speed omega, load F shared by N
/// rollers with no clearance or errors (one flank set loaded, damping idle in steady state):
///   F_n,SR = (F/N) / (sin a cos l_S), F_n,RN = (F/N) / (sin a cos l_N) per roller;
///   v_SR = s L omega / (2 pi); LuGre steady: F_L = g(v) + k2 v,
///   g = sqrt(F_n^2 + floor^2) [mu_c + (mu_s - mu_c) exp(-(v/v_s)^2)];
///   T_f = N [F_L s L/(2pi) + mu_r F_n,SR r_S (1-s)(t+2)/(2(t+1)) + mu_r F_n,RN r_N (1-s) t/(2(t+1))]
///   (tanh(omega / 1 rad/s) = 1 at these speeds).
fn hand_friction_torque(load: f64, omega: f64, alpha_deg: f64) -> f64 {
    let (s, mu_c, mu_s, v_s, k2, mu_r, floor) = (0.3, 0.3, 0.5, 1e-3, 0.4, 0.002, 1.0);
    let a = alpha_deg.to_radians();
    let t = D_S / D_R;
    let fn_sr = load / ROLLERS / (a.sin() * helix(D_S).cos());
    let fn_rn = load / ROLLERS / (a.sin() * helix(D_N).cos());
    let v = s * lead() * omega / (2.0 * PI);
    let g = (fn_sr * fn_sr + floor * floor).sqrt()
        * (mu_c + (mu_s - mu_c) * (-(v / v_s).powi(2)).exp());
    let f_l = g + k2 * v;
    let sgn = (omega / 1.0).tanh();
    ROLLERS
        * (f_l * s * lpr()
            + mu_r * fn_sr * (D_S / 2.0) * (1.0 - s) * (t + 2.0) / (2.0 * (t + 1.0)) * sgn
            + mu_r * fn_rn * (D_N / 2.0) * (1.0 - s) * t / (2.0 * (t + 1.0)) * sgn)
}

#[test]
fn steady_sliding_twist_carries_load_and_friction_torque() {
    let (load, omega) = (16_000.0, 62.8);
    // (o) The crate's held and steady-sliding solvers at the other contact angles (the normal
    // force F / (N sin a cos l) sets the friction torque).
    for alpha in &ANGLES_DEG[1..] {
        let h = hand_at(*alpha);
        let t_f = hand_friction_torque(load, omega, *alpha);
        let p = Params::resolve(Inputs {
            clearance: 0.0,
            sd: 0.0,
            error_model: rollerscrew::params::ErrorModel::Paper,
            ..at_angle(*alpha)
        })
        .unwrap();
        let model = Model::new(&p, 0);
        let eq = statics::solve(&model, load, 0.0).unwrap();
        close(
            &format!("held twist at {alpha} deg"),
            eq.y[state::PHI],
            lpr() * load / h.k1,
            // measured 0, tolerance 1e-15 (rounding)
            1e-15,
        );
        let (y, _) = statics::steady_sliding(&model, load, omega).unwrap();
        close(
            &format!("sliding twist at {alpha} deg"),
            y[state::PHI],
            (lpr() * load + t_f) / h.k1,
            // measured <= 8.7e-13, tolerance 8e-12
            8e-12,
        );
    }
    let h = hand();
    let t_f = hand_friction_torque(load, omega, ALPHA_DEG);
    // In steady sliding the torsion spring carries the load torque L F / (2 pi) and T_f:
    // K1 phi = L F / (2 pi) + T_f; held, only L F / (2 pi).
    let phi_sliding = (lpr() * load + t_f) / h.k1;
    let phi_held = lpr() * load / h.k1;
    // The steady deformation therefore grows by (L / 2 pi) T_f / K1 when the screw turns.
    let dx = lpr() * t_f / h.k1;
    eprintln!("T_f {t_f:.5} N m, phi {phi_sliding:.6e} rad, offset {dx:.4e} m");

    // (i) The crate's steady-sliding solver.
    let p = Params::resolve(Inputs {
        clearance: 0.0,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    })
    .unwrap();
    let model = Model::new(&p, 0);
    let eq = statics::solve(&model, load, 0.0).unwrap();
    // measured 0, tolerance 1e-15 (rounding)
    close("held twist", eq.y[state::PHI], phi_held, 1e-15);
    let (y, _) = statics::steady_sliding(&model, load, omega).unwrap();
    // measured 6.5e-13, tolerance 6e-12
    close("sliding twist", y[state::PHI], phi_sliding, 6e-12);

    // (ii) A time run: step of omega under the load from the held equilibrium, with a stiffer
    // bristle (k0 = 1e7 N/m: relaxation g/(k0 v_SR) ~ 5 ms instead of 0.5 s; the steady LuGre
    // force g + k2 v does not depend on k0), until the friction has settled. The deformation
    // x = L theta_in / (2 pi) - u_N then sits dx above its held value.
    let p = Params::resolve(Inputs {
        clearance: 0.0,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        lugre_k0: 1e7,
        ..Inputs::default()
    })
    .unwrap();
    let model = Model::new(&p, 0);
    let eq = statics::solve(&model, load, 0.0).unwrap();
    let drive = Drive {
        speed: Speed::Step { omega },
        force: Force::constant(load),
    };
    let x_held = model.deformation(
        &eq.y,
        &Sources {
            omega_in: 0.0,
            theta_in: 0.0,
            force: load,
        },
    );
    let mut y = eq.y.clone();
    let t_end = 0.06;
    let sys = Driven {
        model: &model,
        drive,
    };
    let opts = rollerscrew::experiments::default_options(&model);
    let (mut sum, mut weight) = (0.0, 0.0);
    dopri5::integrate(&sys, 0.0, &mut y, t_end, &opts, |s| {
        if s.t1 > 0.75 * t_end {
            let x = model.deformation(s.y1, &drive.at(s.t1));
            sum += x * (s.t1 - s.t0);
            weight += s.t1 - s.t0;
        }
        Control::Continue
    })
    .unwrap();
    let x_sliding = sum / weight;
    let offset = x_sliding - x_held;
    eprintln!(
        "time run: offset {offset:.4e} m vs hand {dx:.4e} m ({:.2e})",
        offset / dx - 1.0
    );
    // measured 1.4e-5, tolerance 1e-4
    close("steady deformation offset", offset, dx, 1e-4);
}

#[test]
fn step_rise_time_matches_the_linear_model_integrated_here() {
    let h = hand();
    let (load, omega) = (16_000.0, 62.8);
    // Friction off: the model is then smooth about the held equilibrium (no tanh sign, no
    // bristle), and the 16 kN load keeps every thread on its loaded flank through the step
    // (the nut's inertia force m_N dv/dt is a few hundred N), so the linear model holds.
    let cfg = config("step", "friction = false\n");
    let cfg = cfg.to_str().unwrap();
    let v = run_json(&[
        "step",
        "--config",
        cfg,
        "--omega",
        "62.8",
        "--load",
        "16kN",
        "--clearance",
        "0",
        "--sd",
        "0",
        "--json",
    ]);
    for key in [
        "steady_mean_velocity",
        "kinematic_velocity",
        "rigid_steady_velocity",
        "rel_error",
        "rise_time",
    ] {
        num(&v, key);
    }
    check_echo(&v, 0.0, 0.0, 0.0, 1, 0.3);
    let kinematic = lpr() * omega; // v = n_S p omega / (2 pi)
    close(
        "kinematic_velocity",
        num(&v, "kinematic_velocity"),
        kinematic,
        // measured 0, tolerance 1e-15 (rounding)
        1e-15,
    );
    let rise_nl = num(&v, "rise_time");

    // Second method: the Jacobian of the model at the held equilibrium (the crate's
    // linearisation), integrated here by classical RK4 with a fixed step of 5 ns:
    // dx/dt = A x + B[:, omega_in] omega, x(0) = 0; v_nut = x[p_N] / m_N; the rise time is
    // t(0.9 v_kin) - t(0.1 v_kin), first crossings, linearly interpolated.
    let p = Params::resolve(Inputs {
        clearance: 0.0,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        friction: false,
        ..Inputs::default()
    })
    .unwrap();
    let la = operating::analyse(&p, load, 0.0).unwrap();
    let n = la.point.lin.a.nrows();
    let a = DMatrix::from_fn(n, n, |i, j| la.point.lin.a[(i, j)]);
    let b = DVector::from_fn(n, |i, _| la.point.lin.b[(i, IN_OMEGA)] * omega);
    let f = |x: &DVector<f64>| &a * x + &b;
    let dt = 5e-9;
    let mut x = DVector::zeros(n);
    let mut t = 0.0;
    let levels = [0.1 * kinematic, 0.9 * kinematic];
    let mut cross = [f64::NAN; 2];
    let vel = |x: &DVector<f64>| x[state::P_N] / h.m_n;
    while cross[1].is_nan() && t < 0.01 {
        let k1 = f(&x);
        let k2 = f(&(&x + &k1 * (0.5 * dt)));
        let k3 = f(&(&x + &k2 * (0.5 * dt)));
        let k4 = f(&(&x + &k3 * dt));
        let xn = &x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
        for (c, &l) in cross.iter_mut().zip(&levels) {
            if c.is_nan() && vel(&xn) >= l {
                let (v0, v1) = (vel(&x), vel(&xn));
                *c = t + dt * (l - v0) / (v1 - v0);
            }
        }
        x = xn;
        t += dt;
    }
    let rise_lin = cross[1] - cross[0];
    eprintln!(
        "rise time: nonlinear (binary) {rise_nl:.6e} s, linear (RK4 here) {rise_lin:.6e} s, rel. {:.2e}",
        rise_nl / rise_lin - 1.0
    );
    // measured 5.4e-5, tolerance 5e-4
    close("rise_time", rise_nl, rise_lin, 5e-4);
}

// ---------------------------------------------------------------------------------------------
// 5. Linear against nonlinear across the first resonance, through the binary
// ---------------------------------------------------------------------------------------------

/// `compare` through the binary at 0.5 to 1.05 times the first mode of x/F (preload 2 kN, mean
/// 8 kN, F0 = 1 % of the mean); returns the worst magnitude and phase differences.
fn compare_across_resonance(friction: bool, tol_k: f64, tol_phase: f64) -> (f64, f64) {
    let mean = 8000.0;
    let p = Params::resolve(Inputs {
        clearance: 0.0,
        preload: 2000.0,
        friction,
        ..Inputs::default()
    })
    .unwrap();
    let la = operating::analyse(&p, mean, 0.0).unwrap();
    let f1 = la.modal.modes[0].f;
    let freqs: Vec<f64> = [0.5, 0.8, 0.95, 1.0, 1.05]
        .iter()
        .map(|r| (r * f1).round())
        .collect();
    let list_arg = freqs
        .iter()
        .map(|f| format!("{f}"))
        .collect::<Vec<_>>()
        .join(",");
    let cfg = config(
        if friction { "cmp-on" } else { "cmp-off" },
        &format!("friction = {friction}\n"),
    );
    let v = run_json(&[
        "compare",
        "--config",
        cfg.to_str().unwrap(),
        "--freqs",
        &list_arg,
        "--amplitude",
        "80",
        "--mean-load",
        "8000",
        "--preload",
        "2000",
        "--json",
    ]);
    check_echo(&v, 0.0, 2000.0, IT5, 1, 0.3);
    let pts = list(&v, "points");
    assert_eq!(pts.len(), freqs.len());
    let (mut worst_k, mut worst_ph) = (0.0f64, 0.0f64);
    for (q, &f) in pts.iter().zip(&freqs) {
        assert!((num(q, "f") - f).abs() < 1e-9);
        let (kl, kn) = (num(q, "k_linear"), num(q, "k_nonlinear"));
        let (pl, pn) = (num(q, "phase_linear"), num(q, "phase_nonlinear"));
        assert_eq!(q["converged"].as_bool(), Some(true), "{f} Hz not converged");
        let ek = (kn / kl - 1.0).abs();
        let ep = (pn - pl).abs();
        worst_k = worst_k.max(ek);
        worst_ph = worst_ph.max(ep);
        eprintln!(
            "friction {friction}, {f:7.0} Hz: k lin {kl:.5e} nl {kn:.5e} ({ek:.2e}), phase lin {pl:.5} nl {pn:.5}"
        );
        assert!(
            ek < tol_k,
            "friction {friction}, {f} Hz: magnitude {ek:.2e}"
        );
        assert!(
            ep < tol_phase,
            "friction {friction}, {f} Hz: phase {ep:.2e} rad"
        );
    }
    eprintln!(
        "friction {friction}: first mode {f1:.1} Hz, worst |k| {worst_k:.2e}, worst phase {worst_ph:.2e} rad"
    );
    (worst_k, worst_ph)
}

#[test]
fn compare_agrees_across_the_first_resonance() {
    // Open finding (not asserted): further above the resonance the two disagree more than
    // these bounds, with friction off too: 1.2 % and 0.03 rad at 1.25 f1 (2022 Hz) and 11 % at
    // 2 f1 (3235 Hz, twice the torsion mode, so possibly a parametric response of the torsion
    // mode, or a time run whose cycle-to-cycle test passed before the ring-down ended).
    // Friction off: only the contact law is nonlinear. At F0/Fm = 0.01 its effect on the first
    // harmonic is second order (k ~ F^(1/3): relative change ~ (F0/Fm)^2 / 9 ~ 1e-5); what is
    // left is the time run's own accuracy: a point counts as converged when successive cycles
    // agree to 1e-3 (StiffnessSetup::tol), and at the resonance the torsion mode (zeta 0.05)
    // rings down slowly. measured 1.85e-4 in magnitude and 3.0e-4 rad in phase (worst over
    // the five frequencies), tolerances 1.8e-3 and 3e-3 rad.
    compare_across_resonance(false, 1.8e-3, 3e-3);
    // Default friction: the rolling-resistance direction tanh(omega_S / omega_0), omega_0 =
    // 1 rad/s (docs/model.md A10), is linear only while the torsional speed stays below
    // omega_0; near the torsion resonance the 80 N excitation drives it to about omega_0, the
    // sign saturates and the linear model's viscous slope misstates the damping (measured
    // 1.25e-2 and 2.8e-2 rad, tolerances 2e-2 and 4e-2 rad).
    compare_across_resonance(true, 0.02, 0.04);
}

// ---------------------------------------------------------------------------------------------
// 6. Every CONTRACT key through the binary
// ---------------------------------------------------------------------------------------------

#[test]
fn every_contract_key_of_every_command_with_its_type() {
    let d = scratch_dir("contract");
    // params
    let v = run_json(&["params", "--json"]);
    for k in [
        "d_s",
        "d_r",
        "d_n",
        "pitch",
        "lead",
        "contact_angle",
        "helix_angle",
        "clearance",
        "preload",
        "sd",
        "slide_roll",
        "screw_length",
        "k_contact_screw",
        "k_contact_nut",
        "k_torsion",
        "k_compression",
        "mass_nut",
        "mass_roller",
        "inertia_screw_eq",
    ] {
        num(&v, k);
    }
    for k in ["starts_screw", "threads_per_roller", "rollers", "seed"] {
        assert!(v[k].is_u64(), "params {k} is a count");
    }
    // Flags reach the echo of every command (values chosen away from the defaults).
    let flags = [
        "--clearance",
        "0.01mm",
        "--sd",
        "IT6",
        "--seed",
        "7",
        "--slide-roll",
        "0.2",
    ];
    let echo = |v: &Value| check_echo(v, 0.01e-3, 0.0, 0.75e-6, 7, 0.2);
    let with = |args: &[&str]| {
        let mut a: Vec<&str> = args.to_vec();
        a.extend_from_slice(&flags);
        a.push("--json");
        run_json(&a)
    };
    echo(&with(&["params"]));
    // kinematics: t, lead, omega_e, omega_r, v_nut against MODEL.md s.1 (measured <= 2.2e-16,
    // tolerance 2e-15).
    let v = with(&["kinematics", "--omega", "62.8"]);
    echo(&v);
    let t = D_S / D_R;
    close("t", num(&v, "t"), t, 2e-15);
    close("lead", num(&v, "lead"), lead(), 2e-15);
    close(
        "omega_e",
        num(&v, "omega_e"),
        62.8 * t / (2.0 * (t + 1.0)),
        2e-15,
    );
    close(
        "omega_r",
        num(&v, "omega_r"),
        62.8 * t * (t + 2.0) / (2.0 * (t + 1.0)),
        2e-15,
    );
    close(
        "v_nut",
        num(&v, "v_nut"),
        N_S * PITCH * 62.8 / (2.0 * PI),
        2e-15,
    );
    // step
    let v = with(&[
        "step", "--omega", "62.8", "--load", "1600", "--t-end", "0.01",
    ]);
    echo(&v);
    for k in [
        "steady_mean_velocity",
        "kinematic_velocity",
        "rigid_steady_velocity",
        "rel_error",
        "rise_time",
    ] {
        num(&v, k);
    }
    // friction
    let v = with(&["friction", "--omega", "62.8", "--load", "1600"]);
    echo(&v);
    for k in ["response_time", "steady_friction", "peak_friction"] {
        assert!(num(&v, k) > 0.0, "friction {k}");
    }
    // stiffness: points with {f, k, k_elastic, k_pp, phase, converged, cycles}, peak_f, max_k.
    let v = with(&["stiffness", "--freqs", "100,200,500", "--amplitude", "16kN"]);
    echo(&v);
    let pts = list(&v, "points");
    assert_eq!(pts.len(), 3);
    for q in pts {
        for k in ["f", "k", "k_elastic", "k_pp", "phase"] {
            num(q, k);
        }
        assert!(q["converged"].is_boolean());
        assert!(q["cycles"].is_u64());
    }
    assert!(v["peak_f"].is_null() || v["peak_f"].is_f64());
    num(&v, "max_k");
    // errors
    let v = with(&["errors", "--load", "1000", "--samples", "20"]);
    echo(&v);
    for k in ["ratio_mean", "ratio_p05", "ratio_p95", "delta_max"] {
        num(&v, k);
    }
    assert!(num(&v, "ratio_p05") <= num(&v, "ratio_p95"));
    // linearise: modes [{f, zeta}] sorted by f, static_stiffness, eigenvalues [[re, im]].
    let v = with(&["linearise", "--mean-load", "16kN"]);
    echo(&v);
    let modes = list(&v, "modes");
    assert!(!modes.is_empty());
    let fs: Vec<f64> = modes.iter().map(|m| num(m, "f")).collect();
    assert!(fs.windows(2).all(|w| w[0] <= w[1]), "modes sorted by f");
    for m in modes {
        num(m, "zeta");
    }
    assert!(num(&v, "static_stiffness") > 0.0);
    for e in list(&v, "eigenvalues") {
        let pair = e.as_array().expect("[re, im]");
        assert_eq!(pair.len(), 2);
        assert!(pair.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)));
    }
    // compare
    let v = with(&[
        "compare",
        "--freqs",
        "100",
        "--amplitude",
        "160",
        "--mean-load",
        "16kN",
    ]);
    echo(&v);
    for q in list(&v, "points") {
        for k in ["f", "k_linear", "k_nonlinear"] {
            num(q, k);
        }
    }
    // optimise: echo of the run, plus the design keys.
    let v = run_json(&["optimise", "--json"]);
    for k in ["clearance", "preload", "stiffness", "verified_stiffness"] {
        num(&v, k);
    }
    assert!(v["sd"].is_f64() && v["seed"].is_u64() && v["slide_roll"].is_f64());
    let active = list(&v, "active_constraints");
    assert!(active.iter().all(Value::is_string));
    let duals = v["duals"].as_object().expect("duals is an object");
    for (name, d) in duals {
        assert!(d.as_f64().is_some_and(f64::is_finite), "dual {name}");
    }
    // report: the files and the echo in summary.json.
    // The shared default report (common/default_report.rs: produced once per build).
    let out = default_report::path();
    assert!(out.join("index.html").is_file());
    let svgs = std::fs::read_dir(out)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg" || x == "csv")
        })
        .count();
    assert!(svgs > 2, "SVG and CSV files");
    let s: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    check_echo(&s, 0.02e-3, 0.0, IT5, 1, 0.3);
    let _ = std::fs::remove_dir_all(&d);
}

// ---------------------------------------------------------------------------------------------
// 7. Optimiser: a two-variable grid on the nonlinear model, and the dual by central differences
// ---------------------------------------------------------------------------------------------

use rollerscrew::optimise::limits::DesignLimits;
use rollerscrew::optimise::surrogate;
use rollerscrew::optimise::{optimise, solve_branches, Branch, Design};

#[test]
fn optimum_beats_a_two_variable_nonlinear_grid_and_its_dual_matches_central_differences() {
    let t0 = std::time::Instant::now();
    // min_life 1e8 rev, so that the torque budget binds (with p = 3 the default 1e9 binds first
    // on the default screw, docs/optimiser.md).
    let lim = DesignLimits {
        min_life: 1e8,
        ..DesignLimits::default()
    };
    let prm = Params::resolve(Inputs {
        design_limits: Some(lim.clone()),
        // The surrogates' model (docs/model.md A67; tests/suite/optimise.rs).
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    })
    .unwrap();
    let r = optimise(&prm, false).unwrap();
    let s = &r.surrogates;
    let sol = r.best.solution.as_ref().unwrap();
    assert_eq!(
        r.best.branch,
        Branch::Preloaded,
        "default optimum is preloaded"
    );
    assert_eq!(sol.active_constraints, vec!["max_drag_torque".to_string()]);
    let p_opt = sol.design.preload;
    let b_opt = r.other.solution.as_ref().unwrap().design.clearance;

    // The (b, P) grid: 9 x 9 points, b from 0 to 8 um, P from 0 to 1.2 P*. A design with both
    // b > 0 and P > 0 is not a design of this screw (a preload replaces the clearance): the
    // parameter resolution must reject it. The remaining points (the two axes) are judged by
    // the restated limits and the admissible ones evaluated on the nonlinear model.
    let bs: Vec<f64> = (0..9).map(|i| 1e-6 * i as f64).collect();
    let ps: Vec<f64> = (0..9).map(|i| 0.15 * i as f64 * p_opt).collect();
    let mut designs = Vec::new();
    let mut rejected = 0;
    for &b in &bs {
        for &pp in &ps {
            let both = Params::resolve(Inputs {
                clearance: b,
                preload: pp,
                design_limits: Some(lim.clone()),
                ..Inputs::default()
            });
            if b > 0.0 && pp > 0.0 {
                assert!(both.is_err(), "b = {b}, P = {pp} must be rejected");
                rejected += 1;
                continue;
            }
            let ok = if pp > 0.0 {
                limits::preload_admissible(pp, s, &lim, &prm)
            } else {
                limits::clearance_admissible(b, s, &lim, &prm)
            };
            if ok {
                designs.push(if pp > 0.0 {
                    Design::preloaded(pp)
                } else {
                    Design::clearance(b)
                });
            }
        }
    }
    assert_eq!(rejected, 64);
    assert!(designs.len() >= 4, "admissible grid designs {designs:?}");
    // Points just across the active limit (drag torque above its limit): stiffer.
    let across = [1.05, 1.15].map(|f| Design::preloaded(f * p_opt));
    for d in &across {
        assert!(
            !limits::preload_admissible(d.preload, s, &lim, &prm),
            "{d:?} is across the limit"
        );
    }
    // Central differences of the nonlinear model for the dual of max_drag_torque: the optimum
    // of the limit T +- h (same surrogates), evaluated on the nonlinear model.
    let h = 0.05 * lim.max_drag_torque;
    let moved: Vec<Design> = [h, -h]
        .iter()
        .map(|dh| {
            let l = DesignLimits {
                max_drag_torque: lim.max_drag_torque + dh,
                ..lim.clone()
            };
            let (a, b) = solve_branches(s, &l).unwrap();
            let best = if a.branch == Branch::Preloaded { a } else { b };
            best.solution.unwrap().design
        })
        .collect();
    let mut all = vec![Design::preloaded(p_opt)];
    all.extend(designs.iter().copied());
    all.extend(across);
    all.extend(moved.iter().copied());
    let ks = surrogate::band_stiffness_many(&prm, &s.load, &all).unwrap();
    assert!(ks.iter().all(|k| k.converged));
    let k_opt = ks[0].k_mean;
    let grid = &ks[1..1 + designs.len()];
    let (k_across, k_moved) = ks[1 + designs.len()..].split_at(2);
    for k in grid {
        eprintln!(
            "grid {:?}: {:.4e} ({:+.2} %)",
            k.design,
            k.k_mean,
            100.0 * (k.k_mean / k_opt - 1.0)
        );
        // 0.1 %: on the nonlinear model k rises monotonically with P and the clearance branch
        // is far softer, so an admissible design can only tie the optimum, never beat it
        // (measured: the nearest, 0.9 P*, is 0.45 % softer).
        assert!(
            k.k_mean <= 1.001 * k_opt,
            "{:?} beats the optimum",
            k.design
        );
    }
    for k in k_across {
        eprintln!("across {:?}: {:.4e}", k.design, k.k_mean);
        assert!(
            k.k_mean > k_opt,
            "{:?} across the limit is not stiffer",
            k.design
        );
    }
    let fd = (k_moved[0].k_mean - k_moved[1].k_mean) / (2.0 * h);
    let dual = sol.duals["max_drag_torque"];
    eprintln!(
        "optimum P* = {p_opt:.1} N (b* = {b_opt:.3e} m), k_nl {k_opt:.5e}; dual {dual:.5e} vs central difference {fd:.5e} ({:+.2} %); {:.1} s",
        100.0 * (fd / dual - 1.0),
        t0.elapsed().as_secs_f64()
    );
    // The surrogate's slope against the nonlinear model's: measured 1.8e-3, tolerance 1.5e-2.
    assert!(
        (fd / dual - 1.0).abs() < 0.015,
        "dual {dual:e} vs nonlinear {fd:e}"
    );
}
