//! Assumption A50 (issue 11): the LuGre bristle constants scale with the per-roller contact
//! capacity n d_R^2 over the paper's, and the report's friction runs use the paper's sliding
//! speeds. Expected values are written from the inputs here, never read back from the code:
//! - the paper's screw keeps its constants and speeds bit for bit (the scale is x / x);
//! - on every example screw k0 = 1e5 N/m x n d_R^2 / (20 x (6.5 mm)^2);
//! - the steady bristle (presliding) deflection mu F_nk / k0 at the report's friction load is the
//!   paper's at its 1.6 kN, up to the screw's own contact and helix angles (F_nk = F / (N sin a
//!   cos l));
//! - the sliding speed v_SR = s L omega / (2 pi) of the report's friction runs is the paper's;
//! - `bristle_scaling = "fixed"` keeps the given constants.

use crate::common::agreement::agrees;
use crate::common::configs;

use configs::{inputs, CONFIGS};
use rollerscrew::model::Model;
use rollerscrew::params::{BristleScaling, Inputs, Params};
use rollerscrew::review::Settings;
use std::f64::consts::PI;

/// Lead L = n_S p (m) of a screw's inputs.
fn lead(i: &Inputs) -> f64 {
    f64::from(i.starts_screw) * i.pitch
}

#[test]
fn the_papers_screw_keeps_its_bristle_constants_and_friction_speeds_exactly() {
    let p = Params::default_set();
    let f = Model::new(&p, 0).friction.expect("friction on").lugre;
    assert_eq!(f.k0.to_bits(), p.inputs.lugre_k0.to_bits());
    assert_eq!(f.k1.to_bits(), p.inputs.lugre_k1.to_bits());
    let s = Settings::for_params(&p);
    let d = Settings::default();
    assert_eq!(s.friction_speeds, d.friction_speeds);
    assert_eq!(s.friction_slide_omega, d.friction_slide_omega);
}

#[test]
fn every_example_gets_the_papers_presliding_deflection_and_sliding_speed() {
    let paper = Params::default_set().inputs;
    let paper_settings = Settings::default();
    // Paper: F_nk = 1600 N / (5 sin a cos l), deflection mu_c F_nk / 1e5 N/m.
    let helix = |i: &Inputs| (lead(i) / (PI * i.d_s)).atan();
    let normal =
        |i: &Inputs, f: f64| f / (f64::from(i.rollers) * i.contact_angle.sin() * helix(i).cos());
    let z_paper = paper.mu_c * normal(&paper, paper_settings.friction_load) / 1e5;
    let v_paper = paper.slide_roll * lead(&paper) * paper_settings.friction_speeds[0] / (2.0 * PI);
    for name in CONFIGS {
        let i = inputs(name);
        let p = Params::resolve(i.clone()).expect("resolves");
        let k0_hand =
            1e5 * f64::from(i.threads_per_roller) * i.d_r * i.d_r / (20.0 * 6.5e-3 * 6.5e-3);
        let lugre = Model::new(&p, 0).friction.expect("friction on").lugre;
        assert!(
            // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
            agrees(lugre.k0 / k0_hand - 1.0, 1e-14),
            "{name}: k0 {} against {k0_hand}",
            lugre.k0
        );
        let s = Settings::for_params(&p);
        let z = i.mu_c * normal(&i, s.friction_load) / lugre.k0;
        // The same deflection up to the angle factor sin a cos l of each screw.
        let angles = (paper.contact_angle.sin() * helix(&paper).cos())
            / (i.contact_angle.sin() * helix(&i).cos());
        assert!(
            // measured 2.2e-16 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
            agrees(z / (z_paper * angles) - 1.0, 1e-14),
            "{name}: presliding {z} m against the paper's {z_paper} m x {angles}"
        );
        assert!((angles - 1.0).abs() < 0.03, "{name}: angle factor {angles}");
        let v = i.slide_roll * lead(&i) * s.friction_speeds[0] / (2.0 * PI);
        assert!(
            // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
            agrees(v / v_paper - 1.0, 1e-14),
            "{name}: v_SR {v} against {v_paper}"
        );
        // The slide-roll study at the paper's lead speed: same v_SR at the same s.
        let v_slide = lead(&i) * s.friction_slide_omega;
        let v_slide_paper = lead(&paper) * paper_settings.friction_slide_omega;
        assert!(
            // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
            agrees(v_slide / v_slide_paper - 1.0, 1e-14),
            "{name}: slide-roll speed"
        );
    }
}

#[test]
fn fixed_scaling_keeps_the_given_constants_on_any_screw() {
    let mut i = inputs("press");
    i.bristle_scaling = BristleScaling::Fixed;
    let p = Params::resolve(i.clone()).expect("resolves");
    let lugre = Model::new(&p, 0).friction.expect("friction on").lugre;
    assert_eq!(lugre.k0, i.lugre_k0);
    assert_eq!(lugre.k1, i.lugre_k1);
}

/// The Stribeck curve of the model's LuGre law against the paper's, written here from the
/// config's coefficients: steady sliding at v_R gives F = F_n' (mu_c + (mu_s - mu_c)
/// exp(-(v_R / v_s)^2)) + k2 v_R, F_n' = sqrt(F_n^2 + F_floor^2), at v_R = v_s / 2, v_s and
/// 2 v_s (where an exponent 1 instead of 2 is 13 %, 0 % and 10 % off in the Stribeck term), and
/// the static and Coulomb limits at v_R -> 0 and v_R >> v_s. Measured: 0 at the three speeds
/// and the Coulomb limit, 8.9e-16 at the static limit; tolerances 1e-15 (a few ulp) and 9e-15.
#[test]
fn the_stribeck_curve_is_the_papers_gaussian() {
    let p = Params::default_set();
    let i = &p.inputs;
    let f = Model::new(&p, 0).friction.expect("friction on").lugre;
    let f_n = 1000.0;
    let fn_reg = (f_n * f_n + f.floor_n * f.floor_n).sqrt();
    for share in [0.5, 1.0, 2.0] {
        let v = share * i.lugre_vs;
        let hand = fn_reg * (i.mu_c + (i.mu_s - i.mu_c) * (-(share * share)).exp()) + f.k2 * v;
        let got = f.steady_force(v, f_n);
        eprintln!("v = {share} v_s: relative {:.1e}", (got / hand - 1.0).abs());
        assert!(
            // measured 0, tolerance 1e-15
            agrees(got / hand - 1.0, 1e-15),
            "v = {share} v_s: {got} N against {hand} N"
        );
    }
    let slow = f.steady_force(1e-9 * i.lugre_vs, f_n);
    eprintln!(
        "static limit: relative {:.1e}",
        (slow / (fn_reg * i.mu_s) - 1.0).abs()
    );
    assert!(
        // measured 8.88e-16, tolerance 9e-15
        agrees(slow / (fn_reg * i.mu_s) - 1.0, 9e-15),
        "static limit {slow}"
    );
    let fast_v = 30.0 * i.lugre_vs;
    let fast = f.steady_force(fast_v, f_n) - f.k2 * fast_v;
    eprintln!(
        "Coulomb limit: relative {:.1e}",
        (fast / (fn_reg * i.mu_c) - 1.0).abs()
    );
    assert!(
        // measured 0, tolerance 1e-15
        agrees(fast / (fn_reg * i.mu_c) - 1.0, 1e-15),
        "Coulomb limit {fast}"
    );
}
