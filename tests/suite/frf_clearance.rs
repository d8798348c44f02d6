//! `frf` across a clearance (16 kN zero mean, the nut crossing its play twice a cycle), where
//! it traces periodic orbits by shooting (docs/hb.md), checked against independent time runs:
//! the `stiffness` points from the static equilibrium, and adaptive runs started on an orbit.

use num_complex::Complex64;
use rollerscrew::experiments::{
    default_options,
    stiffness::{self, StiffnessSetup},
};
use rollerscrew::hb::prs::{branch, FrfSetup, HeldScrew};
use rollerscrew::hb::{shooting, vibro, AtFrequency, Periodic};
use rollerscrew::model::drive::Sources;
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use rollerscrew::solver::{dopri5, Control};
use std::f64::consts::TAU;

fn model(clearance: f64) -> Model {
    let inp = Inputs {
        clearance,
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    };
    Model::new(&Params::resolve(inp).expect("valid"), 0)
}

/// The run from `y` at `f_hz` (16 kN zero mean) over `periods` + 1 periods: how far its
/// deformation x(t) is from repeating (the largest |x(t + T) - x(t)| over 64 phases a period,
/// as a share of x's half range: small for a settled periodic response), and the stiffness
/// F0 / |X1| and phase arg(X1 / F1) of its last period, X1 and F1 the first Fourier
/// coefficients of x and of the force on the 64 phases (the definitions of `stiffness`).
fn settled_run(sys: &HeldScrew, y: &[f64], f_hz: f64, periods: usize) -> (f64, f64, f64) {
    const SAMPLES: usize = 64;
    let opts = default_options(sys.model);
    let w = TAU * f_hz;
    let period = 1.0 / f_hz;
    let n = sys.dim();
    let ode = AtFrequency { sys, omega: w };
    let mut state = y.to_vec();
    let total = SAMPLES * (periods + 1);
    let mut x = vec![0.0; total];
    let mut next = 0;
    let mut buf = vec![0.0; n];
    dopri5::integrate(
        &ode,
        0.0,
        &mut state,
        period * (periods + 1) as f64,
        &opts,
        |sv| {
            while next < total {
                let t = next as f64 * period / SAMPLES as f64;
                if t > sv.t1 {
                    break;
                }
                sv.interpolate_all(t, &mut buf);
                let src = Sources {
                    omega_in: 0.0,
                    theta_in: 0.0,
                    force: 16_000.0 * (w * t).sin(),
                };
                x[next] = sys.model.deformation(&buf, &src);
                next += 1;
            }
            Control::Continue
        },
    )
    .expect("run");
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let half = 0.5 * (hi - lo);
    let aperiodic = (SAMPLES..next)
        .map(|j| (x[j] - x[j - SAMPLES]).abs() / half)
        .fold(0.0, f64::max);
    let (mut x1, mut f1) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
    for j in 0..SAMPLES {
        let tau = TAU * j as f64 / SAMPLES as f64;
        let e = Complex64::from_polar(2.0 / SAMPLES as f64, -tau);
        x1 += e * x[total - SAMPLES + j];
        f1 += e * 16_000.0 * tau.sin();
    }
    (aperiodic, 16_000.0 / x1.norm(), (x1 / f1).arg())
}

/// Where the time-domain `stiffness` point converges, `frf` agrees with it within 0.2 % in k and
/// 6e-3 rad in phase (issue 13's acceptance: 1 %, 0.02 rad), for b = 0.01, 0.02, 0.03 mm from 10 Hz to 5 kHz
/// (the report's upper frequencies included). Up to 2 kHz every point must converge. As a
/// second, independent reference the `stiffness` run is continued 40 periods from its end; where
/// its deformation then repeats from one period to the next within 5e-3 of its half range, its
/// last period's k and phase (measured here, by the definitions of `stiffness`) must agree with
/// `frf` too (0.13 %, 0.02 rad). Where the `stiffness` point reaches its cycle limit (a response that wanders above
/// the first axial mode, A39) there is nothing to agree with, and the line says so. Each `frf`
/// runs from the frequency to 1 % above it with the frequency in `at`; of its solutions there
/// the one nearest the time point in k is compared.
#[test]
fn clearance_frf_agrees_with_time_runs_at_10_um() {
    agrees_with_time_runs(1e-5);
}

#[test]
fn clearance_frf_agrees_with_time_runs_at_20_um() {
    agrees_with_time_runs(2e-5);
}

#[test]
fn clearance_frf_agrees_with_time_runs_at_30_um() {
    agrees_with_time_runs(3e-5);
}

/// The comparison of the three tests above at clearance `b` (m): one test per clearance, so
/// that the suite runs them side by side on the machine's cores (issue 25 item 8).
fn agrees_with_time_runs(b: f64) {
    // Against the time point: measured 2.15e-4 in k and 6.9e-4 rad (worst of the ten
    // comparisons, 2026-12-23), tolerances 2e-3 and 6e-3 rad; against the continued run:
    // measured 1.3e-4 in k and 4.7e-3 rad (10 Hz at 0.01 mm), tolerances 1.3e-3 and 0.02 rad
    // (issue 13's acceptance: 1 %, 0.02 rad).
    const TOL_K: f64 = 2e-3;
    const TOL_PHASE: f64 = 6e-3;
    const TOL_K_RUN: f64 = 1.3e-3;
    const TOL_PHASE_RUN: f64 = 0.02;
    let mut worst = [0.0f64; 4];
    let mut ok = true;
    let mut compared = 0;
    let low;
    {
        let m = model(b);
        let st = stiffness::with_physics_bounds(&m, &StiffnessSetup::default()).expect("bounds");
        let opts = default_options(&m);
        // The ten frequencies from 10 Hz to 5 kHz, every third one at each clearance (0.01 mm
        // from the first, 0.02 mm from the second, 0.03 mm from the third): each frequency is
        // compared at one clearance, a third of the cost of all ten at all three (issue 25
        // item 8).
        const FREQS: [f64; 10] = [
            10.0, 100.0, 300.0, 1000.0, 1519.911, 2000.0, 2628.852, 3257.123, 4036.2, 5000.0,
        ];
        let first = ((b / 1e-5).round() as usize).clamp(1, 3) - 1;
        let freqs: Vec<f64> = FREQS.iter().copied().skip(first).step_by(3).collect();
        low = freqs.iter().filter(|&&f| f <= 2000.0).count();
        for f in freqs {
            let mut o = opts.clone();
            o.h_max = o.h_max.min(1.0 / f / 8.0);
            let (t, y) = stiffness::point_from(&m, f, &st, &o, None).expect("time point");
            if f <= 2000.0 {
                assert!(
                    t.converged,
                    "b = {b:e}, f = {f}: the time run did not converge"
                );
            }
            if !t.converged {
                eprintln!(
                    "b = {b:e}, f = {f}: the stiffness point reached its cycle limit ({} cycles, k {:.3} N/um): nothing to compare",
                    t.cycles,
                    t.k * 1e-6
                );
                continue;
            }
            let setup = FrfSetup {
                amplitude_n: 16_000.0,
                mean_n: 0.0,
                f_lo: f,
                f_hi: f * 1.01,
                at: vec![f],
                max_dlog_f: 0.01,
                ..FrfSetup::default()
            };
            let sys = HeldScrew::new(&m, &setup).expect("held");
            assert!(sys.crosses_gap, "16 kN zero mean crosses the play");
            let later = shooting::settle(&sys, &y, TAU * f, 40, &opts).expect("run on");
            let (aperiodic, k, phase) = settled_run(&sys, &later, f, 2);
            let at = branch(&m, &setup).map(|r| r.at).unwrap_or_default();
            let best = at
                .iter()
                .min_by(|a, b| (a.k - t.k).abs().total_cmp(&(b.k - t.k).abs()));
            let line = best.map_or("no frf orbit".to_string(), |p| {
                format!(
                    "k frf {:.3} N/um, phase frf {:.4}, stable {:?} ({:.3})",
                    p.k * 1e-6,
                    p.phase,
                    p.stable,
                    p.max_multiplier
                )
            });
            eprintln!(
                "b = {b:e}, f = {f}: stiffness point k {:.3} N/um, phase {:.4} ({} cycles); continued run {:.3}, {:.4} (repeats to {aperiodic:.1e}); {line}",
                t.k * 1e-6,
                t.phase,
                t.cycles,
                k * 1e-6,
                phase,
            );
            let near = |p: &&rollerscrew::hb::prs::FrfPoint,
                        kr: f64,
                        pr: f64,
                        (tol_k, tol_phase): (f64, f64)| {
                ((p.k - kr) / kr).abs() < tol_k && (p.phase - pr).abs() < tol_phase
            };
            let agrees =
                |kr: f64, pr: f64, tol: (f64, f64)| best.is_some_and(|p| near(&p, kr, pr, tol));
            // The nearest is the only orbit within the tolerance: no other could pass for it.
            let within = at
                .iter()
                .filter(|p| near(p, t.k, t.phase, (TOL_K, TOL_PHASE)))
                .count();
            assert!(
                within <= 1,
                "b = {b:e}, f = {f}: {within} orbits within the tolerance of the time point"
            );
            if let Some(p) = best {
                worst[0] = worst[0].max(((p.k - t.k) / t.k).abs());
                worst[1] = worst[1].max((p.phase - t.phase).abs());
                if aperiodic <= 5e-3 {
                    worst[2] = worst[2].max(((p.k - k) / k).abs());
                    worst[3] = worst[3].max((p.phase - phase).abs());
                }
            }
            ok &= agrees(t.k, t.phase, (TOL_K, TOL_PHASE))
                && (aperiodic > 5e-3 || agrees(k, phase, (TOL_K_RUN, TOL_PHASE_RUN)));
            compared += 1;
        }
    }
    eprintln!(
        "b = {b:e}: worst: time point {:.2e} in k, {:.2e} rad; continued run {:.2e} in k, {:.2e} rad",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(ok, "see the lines above");
    // Up to 2 kHz every point must converge.
    assert!(
        compared >= low,
        "b = {b:e}: only {compared} points converged"
    );
}

/// Stability against time runs (issue 13, item 3) on the PRS across the play (0.02 mm): the
/// orbit at 560 Hz is marked unstable (multiplier above 1 after confirmation by the
/// error-controlled variational equation), and an adaptive time run started on it leaves it:
/// its distance from the orbit grows by more than 20 times from the 5th to the 30th period; the
/// orbit at 500 Hz is marked stable and the run started on it stays within 3 times its 5-period
/// distance (the fixed-mesh orbit and the adaptive run differ at the integrator's level).
#[test]
fn clearance_orbit_stability_matches_time_runs() {
    let m = model(2e-5);
    let setup = FrfSetup::default();
    let sys = HeldScrew::new(&m, &setup).expect("held");
    let opts = default_options(&m);
    for (f, unstable) in [(559.66, true), (500.0, false)] {
        let (orbit, p) = vibro::orbit_at(&sys, f).expect("orbit");
        let w = TAU * f;
        let rf = shooting::reference(&sys, &orbit.y0, w, &opts).expect("period");
        let scale: Vec<f64> = (0..sys.dim())
            .map(|i| rf.half_range[i].max(sys.scale(i)))
            .collect();
        let mut y = orbit.y0.clone();
        let mut d = Vec::new();
        for _ in 0..30 {
            y = shooting::settle(&sys, &y, w, 1, &opts).expect("period");
            d.push(
                y.iter()
                    .zip(&orbit.y0)
                    .zip(&scale)
                    .map(|((a, b), s)| ((a - b) / s).abs())
                    .fold(0.0, f64::max),
            );
        }
        let early = d[4];
        let late = d[9..].iter().copied().fold(0.0, f64::max);
        eprintln!(
            "{f} Hz: stable {:?} (max multiplier {:.3}), distance after 5 periods {early:.2e}, largest from the 10th {late:.2e}",
            p.stable, p.max_multiplier
        );
        assert_eq!(p.stable, Some(!unstable), "{f} Hz stability mark");
        if unstable {
            assert!(late > 20.0 * early, "{f} Hz: the run stays on the orbit");
        } else {
            assert!(
                late < 3.0 * early.max(1e-4),
                "{f} Hz: the run leaves the orbit"
            );
        }
    }
}

/// Without stability (`FrfSetup::stability = false`, the bench's first run) a branch across the
/// play gives the same orbits and outputs, and its points carry no multipliers: `stable` is
/// `None` (JSON null: not computed), the multiplier NaN (null). With it every point has a mark.
#[test]
fn a_branch_without_stability_has_the_same_orbits_and_no_multipliers() {
    let m = model(2e-5);
    let setup = FrfSetup {
        f_lo: 2000.0,
        f_hi: 2040.0,
        max_dlog_f: 0.01,
        ..FrfSetup::default()
    };
    let with = branch(&m, &setup).expect("branch");
    let without = branch(
        &m,
        &FrfSetup {
            stability: false,
            ..setup.clone()
        },
    )
    .expect("branch");
    assert_eq!(with.points.len(), without.points.len());
    // With stability a point has a mark and its multiplier, or (where the error-controlled
    // variational equation could not be integrated) neither: never one without the other.
    let marked = with.points.iter().filter(|p| p.stable.is_some()).count();
    eprintln!(
        "{} points, {marked} with a stability mark",
        with.points.len()
    );
    assert!(marked > 0);
    assert!(with
        .points
        .iter()
        .all(|p| p.stable.is_some() == p.max_multiplier.is_finite()));
    for (a, b) in with.points.iter().zip(&without.points) {
        assert_eq!((a.f, a.k, a.phase), (b.f, b.k, b.phase));
        assert!(b.stable.is_none() && b.max_multiplier.is_nan(), "{b:?}");
    }
}

/// The held screw seen without its exact Jacobian: the difference methods' view (the
/// reference of issue 27 item 2's variational monodromies).
struct WithoutExactJacobian<'a>(&'a HeldScrew<'a>);

impl Periodic for WithoutExactJacobian<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, y: &[f64], tau: f64, dy: &mut [f64]) {
        self.0.rhs(y, tau, dy);
    }
    fn scale(&self, i: usize) -> f64 {
        self.0.scale(i)
    }
    fn pinned(&self) -> Vec<rollerscrew::hb::Pin> {
        self.0.pinned()
    }
}

/// The variational monodromy (exact Jacobian, one integration on the frozen mesh) against the
/// monodromy from n + 2 perturbed copies on the same mesh, and the error-controlled
/// variational monodromy of the Floquet check against its difference form, on orbits across
/// a 20 um clearance (45 deg, 500 Hz) and a 10 um clearance at 40 deg (300 Hz). Mesh maps entry
/// by entry in the scaled states (d y_r / d y_c times scale_c / scale_r) relative to the largest
/// entry: measured 3.7e-5 and 2.3e-5, tolerance 3.7e-4 (the copies' 1e-7 offsets straddle the
/// contact laws' kinks at a few mesh points: the exact Jacobian matches central differences
/// to 1e-9 away from them, `model::jacobian` tests); d/d ln w 5.4e-5 and 3.3e-4, tolerance
/// 3.3e-3. The largest Floquet multiplier of the error-controlled monodromies: measured within
/// 1.3e-6 and 3.2e-4, tolerance the 1e-3, with the same stability mark.
#[test]
fn variational_monodromies_match_the_difference_ones() {
    let m40 = {
        let inp = Inputs {
            clearance: 1e-5,
            contact_angle: 40f64.to_radians(),
            error_model: rollerscrew::params::ErrorModel::Paper,
            ..Inputs::default()
        };
        Model::new(&Params::resolve(inp).expect("valid"), 0)
    };
    let m45 = model(2e-5);
    let setup = FrfSetup::default();
    for (m, f) in [(&m45, 500.0), (&m40, 300.0)] {
        let sys = HeldScrew::new(m, &setup).expect("held");
        let reference = WithoutExactJacobian(&sys);
        let opts = default_options(m);
        let (orbit, _) = vibro::orbit_at(&sys, f).expect("orbit");
        let w = TAU * f;
        let rf = shooting::reference(&sys, &orbit.y0, w, &opts).expect("period");
        let n = sys.dim();
        let scale: Vec<f64> = (0..n).map(|i| rf.half_range[i].max(sys.scale(i))).collect();
        let exact = shooting::period_map(&sys, &orbit.y0, w, &rf.mesh).expect("variational");
        let diff = shooting::period_map(&reference, &orbit.y0, w, &rf.mesh).expect("differences");
        let scaled = |mm: &[f64], r: usize, c: usize| mm[r * n + c] * scale[c] / scale[r];
        let big = (0..n * n)
            .map(|rc| scaled(&diff.monodromy, rc / n, rc % n).abs())
            .fold(0.0, f64::max);
        let worst = (0..n * n)
            .map(|rc| {
                let (r, c) = (rc / n, rc % n);
                (scaled(&exact.monodromy, r, c) - scaled(&diff.monodromy, r, c)).abs() / big
            })
            .fold(0.0, f64::max);
        let end = (0..n)
            .map(|i| (exact.end[i] - diff.end[i]).abs() / scale[i])
            .fold(0.0, f64::max);
        let dw_big = (0..n)
            .map(|i| (diff.d_log_omega[i] / scale[i]).abs())
            .fold(0.0, f64::max);
        let dw = (0..n)
            .map(|i| ((exact.d_log_omega[i] - diff.d_log_omega[i]) / scale[i]).abs() / dw_big)
            .fold(0.0, f64::max);
        let mi = rollerscrew::hb::floquet::integrated_monodromy(&sys, &orbit.y0, w, &opts)
            .expect("exact");
        let md = rollerscrew::hb::floquet::integrated_monodromy(&reference, &orbit.y0, w, &opts)
            .expect("differences");
        let ibig = (0..n * n)
            .map(|rc| (md[(rc / n, rc % n)] * scale[rc % n] / scale[rc / n]).abs())
            .fold(0.0, f64::max);
        let iworst = (0..n * n)
            .map(|rc| {
                let (r, c) = (rc / n, rc % n);
                ((mi[(r, c)] - md[(r, c)]) * scale[c] / scale[r]).abs() / ibig
            })
            .fold(0.0, f64::max);
        let si = rollerscrew::hb::floquet::integrated(&sys, &orbit.y0, w, &opts).expect("exact");
        let sd =
            rollerscrew::hb::floquet::integrated(&reference, &orbit.y0, w, &opts).expect("diff");
        eprintln!(
            "{f} Hz: mesh map {worst:.2e} (end {end:.1e}, d/d ln w {dw:.2e}), integrated {iworst:.2e}; max multiplier {} vs {}",
            si.max_multiplier, sd.max_multiplier
        );
        assert!(
            (si.max_multiplier - sd.max_multiplier).abs() < 1e-3,
            "{f} Hz: multipliers {} and {}",
            si.max_multiplier,
            sd.max_multiplier
        );
        assert_eq!(si.max_multiplier < 1.0, sd.max_multiplier < 1.0);
        assert!(end < 1e-12, "{f} Hz: the solution itself moved by {end:e}");
        assert!(worst < 3.7e-4, "{f} Hz: mesh monodromy {worst:e}");
        assert!(dw < 3.3e-3, "{f} Hz: d/d ln w {dw:e}");
    }
}
