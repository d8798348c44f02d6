//! Issue 4 acceptance: Jacobian, modes, static gain and linear-vs-nonlinear agreement.

use crate::common::agreement::agrees;
use faer::Mat;
use rollerscrew::experiments::{default_options, stiffness};
use rollerscrew::linear::{jacobian, modes, transfer, IN_FORCE, OUT_DEFORMATION};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use rollerscrew::statics;
use std::f64::consts::PI;

/// Linear 2-DOF chain: ground -k1- m1 -k2- m2, states [x1, x2, v1, v2].
#[test]
fn jacobian_and_eigenvalues_of_a_two_dof_chain() {
    let (m1, m2, k1, k2) = (2.0, 0.5, 3.0e4, 1.0e4);
    let f = |x: &[f64], dx: &mut [f64]| {
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = (-k1 * x[0] - k2 * (x[0] - x[1])) / m1;
        dx[3] = (-k2 * (x[1] - x[0])) / m2;
    };
    let x0 = [1e-3, -2e-3, 0.1, 0.3];
    let j = jacobian::finite_difference(f, &x0, &[1e-3, 1e-3, 1e-1, 1e-1]);
    let a = [
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-(k1 + k2) / m1, k2 / m1, 0.0, 0.0],
        [k2 / m2, -k2 / m2, 0.0, 0.0],
    ];
    let amax = 2e4;
    for (r, row) in a.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            assert!(
                // measured 3.51e-11, tolerance 3.5e-10
                agrees((j[(r, c)] - v) / v.abs().max(1e-6 * amax), 3.5e-10),
                "A[{r}][{c}]"
            );
        }
    }
    // Analytic: omega^2 roots of m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0.
    let (aa, bb, cc) = (m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2);
    let disc = (bb * bb - 4.0 * aa * cc).sqrt();
    let mut w: Vec<f64> = vec![
        ((-bb - disc) / (2.0 * aa)).sqrt(),
        ((-bb + disc) / (2.0 * aa)).sqrt(),
    ];
    w.sort_by(f64::total_cmp);
    let ev = j.eigenvalues().unwrap();
    let mut im: Vec<f64> = ev.iter().filter(|l| l.im > 0.0).map(|l| l.im).collect();
    im.sort_by(f64::total_cmp);
    assert_eq!(im.len(), 2);
    for (a, b) in im.iter().zip(&w) {
        // measured 1.8e-11 (2026-12-24), tolerance 1.8e-10
        assert!(agrees((a - b) / b, 1.8e-10), "{a} vs {b}");
    }
    // measured 7.74e-15, tolerance 7.7e-14
    assert!(ev.iter().all(|l| agrees(l.re / w[1], 7.7e-14)));
}

fn preloaded(friction: bool, damping: f64) -> Params {
    Params::resolve(Inputs {
        clearance: 0.0,
        preload: 2000.0,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        friction,
        damping_ratio: damping,
        ..Inputs::default()
    })
    .unwrap()
}

/// Mass and stiffness matrices of the held-screw assembly written out by hand, in axial
/// coordinates q = [a = (L/2pi) theta_S, u_S, u_R (all rollers together), u_N] with the rollers
/// lumped by symmetry (no errors).
fn hand_matrices(p: &Params) -> (Mat<f64>, Mat<f64>) {
    let lpr = p.lead_m / (2.0 * PI);
    let (nr, nt) = (p.rollers() as f64, p.threads() as f64);
    let flank = |k: f64| {
        let d0 = (p.inputs.preload / (nr * nt * k)).powf(2.0 / 3.0);
        2.0 * 1.5 * k * d0.sqrt() * nt * nr // both flanks, every thread, all rollers
    };
    let (ks, kn) = (flank(p.k_screw), flank(p.k_nut));
    let kt = p.k1 / (lpr * lpr);
    let k2 = p.k2_eff;
    let m = Mat::<f64>::from_fn(4, 4, |i, j| {
        if i != j {
            return 0.0;
        }
        [
            p.j_eq / (lpr * lpr),
            p.m_screw,
            nr * p.m_roller,
            p.m_nut_total,
        ][i]
    });
    // Springs: kt (a-ground), k2 (u_S-ground), ks on (a + u_S - u_R), kn on (u_R - u_N).
    let k = Mat::<f64>::from_fn(4, 4, |i, j| {
        let t = [
            [kt + ks, ks, -ks, 0.0],
            [ks, k2 + ks, -ks, 0.0],
            [-ks, -ks, ks + kn, -kn],
            [0.0, 0.0, -kn, kn],
        ];
        t[i][j]
    });
    (m, k)
}

/// Eigen-analysis of the preloaded, undamped, frictionless assembly against the hand-written
/// Dunkerley (lower) and Rayleigh-quotient (upper) bounds of its lowest mode.
fn bounds_check(p: &Params) -> (f64, f64, f64) {
    let model = Model::new(p, 0);
    let eq = statics::solve(&model, 0.0, 0.0).unwrap();
    let lin = jacobian::linearise(&model, &eq.y, 0.0, [0.0, 0.0]);
    let modal = modes::analyse(&model, &lin).unwrap();
    let f1 = modal.modes[0].f;
    // measured 1.4e-17 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
    assert!(agrees(modal.modes[0].zeta, 1e-14), "undamped");
    let (m, k) = hand_matrices(p);
    let flex = {
        use faer::linalg::solvers::DenseSolveCore;
        k.partial_piv_lu().inverse()
    };
    // Dunkerley: 1/w1^2 <= sum_i m_ii f_ii.
    let dunk: f64 = (0..4).map(|i| m[(i, i)] * flex[(i, i)]).sum();
    let f_lower = 1.0 / dunk.sqrt() / (2.0 * PI);
    // Rayleigh quotient on the static deflection shape under the inertia loads M 1.
    let ones = Mat::<f64>::from_fn(4, 1, |_, _| 1.0);
    let v = &flex * (&m * &ones);
    let num = (v.transpose() * &k * &v)[(0, 0)];
    let den = (v.transpose() * &m * &v)[(0, 0)];
    let f_upper = (num / den).sqrt() / (2.0 * PI);
    println!("Dunkerley {f_lower:.1} Hz <= eigen {f1:.1} Hz <= Rayleigh {f_upper:.1} Hz");
    assert!(
        f_lower <= f1 * (1.0 + 1e-6) && f1 <= f_upper * (1.0 + 1e-6),
        "{f_lower} {f1} {f_upper}"
    );
    (f_lower, f1, f_upper)
}

#[test]
fn lowest_mode_between_dunkerley_and_rayleigh_bounds() {
    // Default assembly: the lowest mode is the torsion mode (J_eq through the lead acts as a
    // 14 kg axial mass), with the nut mode only 1.8x above it, so Dunkerley's sum of 1/w_i^2 is
    // about 15 % low: the bounds bracket the eigenvalue but are not within 10 % of each other.
    let (lo, _, hi) = bounds_check(&preloaded(false, 0.0));
    assert!(hi / lo < 1.2, "bounds {lo} {hi}");
    // The axial chain alone (torsion made rigid, K1 x 1e4): the lowest mode is the nut axial
    // mode, well separated from the screw and roller modes, and the bounds close to within 10 %.
    let mut inp = preloaded(false, 0.0).inputs;
    inp.k_torsion = inp.k_torsion.map(|k| k * 1e4);
    inp.c_torsion = Some(0.0);
    let (lo, f1, hi) = bounds_check(&Params::resolve(inp).unwrap());
    assert!(hi / lo < 1.10, "axial bounds {lo} {hi}");
    assert!(f1 > 2000.0 && f1 < 4000.0, "nut axial mode {f1}");
}

#[test]
fn static_gain_with_zero_modes_projected_equals_equilibrium_stiffness() {
    for (friction, mean) in [(true, 1600.0), (true, 16_000.0), (false, 5000.0)] {
        let p = preloaded(friction, 0.05);
        let model = Model::new(&p, 0);
        let eq = statics::solve(&model, mean, 0.0).unwrap();
        let k_eq = statics::static_stiffness(&model, &eq).unwrap();
        let lin = jacobian::linearise(&model, &eq.y, 0.0, [mean, 0.0]);
        let g0 = transfer::static_gain(&lin, OUT_DEFORMATION, IN_FORCE).unwrap();
        // measured 3.0e-6 (friction, 1.6 and 16 kN) and 1.8e-10 (no friction), tolerance 3e-5
        assert!(
            // measured 2.96e-06, tolerance 2.9e-5
            agrees(1.0 / g0 / k_eq - 1.0, 2.9e-5),
            "{} vs {k_eq}",
            1.0 / g0
        );
        if friction {
            let modal = modes::analyse(&model, &lin).unwrap();
            assert!(
                modal.zero_eigenvalues.len() >= model.rollers,
                "bristle zero modes"
            );
        }
    }
}

#[test]
fn linear_and_nonlinear_agree_for_small_amplitude() {
    let p = preloaded(true, 0.05);
    let model = Model::new(&p, 0);
    let mean = 8000.0;
    let eq = statics::solve(&model, mean, 0.0).unwrap();
    let lin = jacobian::linearise(&model, &eq.y, 0.0, [mean, 0.0]);
    let setup = stiffness::StiffnessSetup {
        amplitude_n: 0.01 * mean,
        mean_n: mean,
        ..Default::default()
    };
    let freqs = stiffness::log_range(10.0, 1000.0, 7);
    let pts = stiffness::sweep(&model, &freqs, &setup, &default_options(&model), None).unwrap();
    for q in &pts {
        let k_lin = 1.0 / transfer::frequency_response(&lin, OUT_DEFORMATION, IN_FORCE, q.f).norm();
        // measured 8.6e-7 to 1.26e-3 (worst at 1 kHz), tolerance 1.2e-2
        assert!(
            agrees(q.k / k_lin - 1.0, 1.2e-2),
            "{} Hz: {} vs {}",
            q.f,
            q.k,
            k_lin
        );
    }
}

#[test]
fn steady_sliding_is_an_equilibrium_up_to_rigid_drift() {
    use rollerscrew::model::{drive::Sources, state};
    let p = Params::default_set();
    let model = Model::new(&p, 0);
    let (load, omega) = (16_000.0, 62.8);
    let (y, theta_in) = statics::steady_sliding(&model, load, omega).unwrap();
    let mut dy = vec![0.0; model.dim()];
    let src = Sources {
        omega_in: omega,
        theta_in,
        force: load,
    };
    model.derivatives(&y, &src, &mut dy);
    for (i, &rate) in dy.iter().enumerate() {
        let is_momentum = i == state::P_S
            || i == state::P_AS
            || i == state::P_N
            || (i >= state::FIXED && (i - state::FIXED) % state::PER_ROLLER == 1);
        if is_momentum {
            // measured 2.16e-15, tolerance 2.1e-14
            assert!(
                agrees(rate / load, 2.1e-14),
                "{} rate {rate}",
                state::name(i)
            );
        }
        if i >= state::FIXED && (i - state::FIXED) % state::PER_ROLLER == 2 {
            // measured 3.5e-18 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
            assert!(agrees(rate, 1e-14), "bristle rate {rate}");
        }
    }
    // Drift: nut and rollers at the kinematic velocity.
    // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
    assert!(agrees(dy[state::U_N] - model.lead_per_rad * omega, 1e-14));
}
