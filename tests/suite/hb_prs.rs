//! Harmonic balance on the roller screw model (screw held), checked against independent
//! methods: the linear transfer function in the small-amplitude limit, and the time-domain
//! `stiffness` points.

use crate::common::agreement::agrees;
use rollerscrew::experiments::stiffness::{self, StiffnessSetup};
use rollerscrew::hb::prs::{branch, FrfSetup};
use rollerscrew::linear::{jacobian, transfer, IN_FORCE, OUT_DEFORMATION};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use rollerscrew::statics;

fn model(clearance: f64, preload: f64) -> Model {
    // The paper's per-thread errors: the methods' tests keep the model they were measured on
    // (the component model unloads a preload's flanks at rest, docs/model.md A67).
    let inp = Inputs {
        clearance,
        preload,
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    };
    Model::new(&Params::resolve(inp).expect("valid"), 0)
}

/// The largest relative difference between the H = 1 branch at amplitude `share` x `mean` and
/// 1 / |G(j w)| of the linearisation at the static equilibrium, over 10 Hz - 5 kHz: (worst,
/// its frequency), the same outside +-20 % of the resonance, and the resonance frequency.
fn linear_limit_error(m: &Model, mean: f64, share: f64) -> ((f64, f64), (f64, f64), f64) {
    let eq = statics::solve(m, mean, 0.0).expect("equilibrium");
    let lin = jacobian::linearise(m, &eq.y, 0.0, [mean, 0.0]);
    let setup = FrfSetup {
        amplitude_n: share * mean,
        mean_n: mean,
        f_lo: 10.0,
        f_hi: 5000.0,
        harmonics: Some(1),
        stability: false,
        // Far below the differences measured (nothing switches along these cycles, so the AFT
        // floor of A36 does not apply).
        tol: Some(1e-10),
        ..FrfSetup::default()
    };
    let r = branch(m, &setup).expect("branch");
    assert!(r.converged, "{:?}", r.reason);
    let k_min = r
        .points
        .iter()
        .map(|p| (p.k, p.f))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    let (mut worst, mut worst_out) = ((0.0f64, 0.0), (0.0f64, 0.0));
    for p in &r.points {
        let g = transfer::frequency_response(&lin, OUT_DEFORMATION, IN_FORCE, p.f);
        let k_lin = 1.0 / g.norm();
        let e = ((p.k - k_lin) / k_lin).abs();
        if e > worst.0 {
            worst = (e, p.f);
        }
        if (p.f / k_min.1 - 1.0).abs() > 0.2 && e > worst_out.0 {
            worst_out = (e, p.f);
        }
    }
    eprintln!(
        "mean {mean} N, F0 = {share:e} of it: {} points; worst relative difference {:.2e} at {:.1} Hz, outside +-20 % of the resonance {:.2e} at {:.1} Hz; stiffness minimum {:.3} N/um at {:.1} Hz",
        r.points.len(),
        worst.0,
        worst.1,
        worst_out.0,
        worst_out.1,
        k_min.0 * 1e-6,
        k_min.1
    );
    // The resonance (the stiffness minimum) lies inside the range, not at an end.
    assert!(k_min.1 > 1000.0 && k_min.1 < 4900.0, "{k_min:?}");
    (worst, worst_out, k_min.1)
}

/// The smallest load of a flank opposing the net force over every thread contact of the full
/// network of `p` (machining errors of stream 0, as `Model::new(p, 0)`) under axial load `f`
/// (N): (elastic sum - |net|) / 2, positive while every contact works push-pull.
fn least_reverse_flank_load(p: &Params, f: f64) -> f64 {
    use rollerscrew::contact::errors::MachiningErrors;
    use rollerscrew::network::{solve, Network};
    let i = &p.inputs;
    let e = MachiningErrors::of(p, i.seed, 0);
    let net = Network::from_params(p, &e, None).expect("network");
    let s = solve::solve(&net, f, None).expect("statics");
    let rev = |el: &[f64], net: &[f64]| {
        el.iter()
            .zip(net)
            .map(|(e, n)| 0.5 * (e - n.abs()))
            .fold(f64::INFINITY, f64::min)
    };
    rev(&s.screw_elastic, &s.screw_force).min(rev(&s.nut_elastic, &s.nut_force))
}

fn preloaded_params() -> Params {
    Params::resolve(Inputs {
        clearance: 0.0,
        preload: 2000.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    })
    .expect("valid")
}

/// Preloaded at P = 2 kN and operated inside the preload, at mean loads of 1 and 2 kN: every
/// thread contact of the full network (elastic, IT5 errors) keeps both flanks loaded up to
/// 1.25 times the mean load, checked here, far beyond the resonant contact-force amplitude of
/// F0 / (2 zeta) = 14 F0 = 1.4 % of the mean at the nut mode's 3.6 % damping. The contacts work push-pull. At
/// F0 = 0.1 % of the mean load, H = 1 harmonic balance equals 1 / |G(j w)| of the linearisation
/// at the static equilibrium to 1e-4 over 10 Hz - 5 kHz, resonance included (issue 13's linear
/// limit).
#[test]
fn linear_limit_equals_the_transfer_function() {
    let p = preloaded_params();
    let m = Model::new(&p, 0);
    for mean in [1000.0, 2000.0] {
        let rev = least_reverse_flank_load(&p, 1.25 * mean);
        assert!(
            rev > 0.0,
            "a flank lifts off below {} N: {rev}",
            1.25 * mean
        );
        let (worst, _, _) = linear_limit_error(&m, mean, 1e-3);
        // measured 6.22e-05, tolerance 0.0001
        assert!(agrees(worst.0, 1e-4), "mean {mean} N: {worst:?}");
    }
}

/// The same preload at 16 kN mean load, far beyond lift-off (checked: some flank carries no
/// load from 8 kN on): one flank of each loaded contact carries the load alone, a Hertz spring
/// with no push-pull partner, and the model is nonlinear at first order. The difference between
/// the balance and the transfer function then follows the describing function of a smooth
/// nonlinearity, proportional to F0^2: a tenth of the amplitude gives a hundredth of the
/// difference (within 10 %), away from the resonance and over the whole range.
#[test]
fn beyond_lift_off_the_difference_follows_the_amplitude_squared() {
    let p = preloaded_params();
    assert!(least_reverse_flank_load(&p, 8000.0) <= 0.0);
    let m = Model::new(&p, 0);
    let (w3, out3, _) = linear_limit_error(&m, 16000.0, 1e-3);
    let (w4, out4, _) = linear_limit_error(&m, 16000.0, 1e-4);
    let away = out3.0 / out4.0;
    assert!(
        // measured 0.0301, tolerance 0.1
        agrees(away / 100.0 - 1.0, 0.1),
        "F0^2 law away from resonance: {away}"
    );
    let worst = w3.0 / w4.0;
    assert!(
        // measured 0.0204, tolerance 0.1
        agrees(worst / 100.0 - 1.0, 0.1),
        "F0^2 law at the worst point: {worst}"
    );
}

/// Preloaded 2 kN under 16 kN zero mean (the load crosses the Hertz lift-off every cycle): the
/// branch with H = 4 (h_converged) against time-domain `stiffness` points at the same
/// frequencies, both sides of the 2.8 kHz resonance and on it.
#[test]
fn preloaded_branch_across_lift_off_agrees_with_time_runs() {
    let m = model(0.0, 2000.0);
    let freqs = [150.0, 1000.0, 2830.0, 4000.0];
    let setup = FrfSetup {
        amplitude_n: 16_000.0,
        mean_n: 0.0,
        f_lo: 100.0,
        f_hi: 5000.0,
        harmonics: Some(4),
        stability: false,
        at: freqs.to_vec(),
        ..FrfSetup::default()
    };
    let r = branch(&m, &setup).expect("branch");
    assert!(r.converged, "{:?}", r.reason);
    let st = stiffness::with_physics_bounds(&m, &StiffnessSetup::default()).expect("bounds");
    let opts = rollerscrew::experiments::default_options(&m);
    for f in freqs {
        let t = stiffness::point(&m, f, &st, &opts).expect("time point");
        assert!(t.converged);
        let h: Vec<_> = r.at.iter().filter(|p| (p.f - f).abs() < 1e-6 * f).collect();
        assert_eq!(h.len(), 1, "one solution at {f} Hz");
        let (dk, dph) = ((h[0].k - t.k) / t.k, h[0].phase - t.phase);
        eprintln!(
            "f = {f}: k HB {:.3} time {:.3} N/um ({:+.2e}), phase HB {:.4} time {:.4} ({dph:+.4})",
            h[0].k * 1e-6,
            t.k * 1e-6,
            dk,
            h[0].phase,
            t.phase
        );
        // measured 0.0112, tolerance 0.015
        assert!(agrees(dk, 0.015), "{f}: {dk}");
        // measured 0.00461, tolerance 0.02
        assert!(agrees(dph, 0.02), "{f}: {dph}");
    }
}

/// A stable PRS point stays on its periodic solution in a time run started on it (preloaded
/// 2 kN, 16 kN zero mean, 1 kHz, H = 4): the first harmonic of the deformation over the 200th
/// period matches the HB one within 0.5 %. No genuinely unstable PRS point was found
/// (docs/hb.md), so the unstable case is shown on the oscillator.
#[test]
fn stable_point_stays_in_a_time_run() {
    use rollerscrew::hb::{aft, floquet, AtFrequency, Periodic};
    use rollerscrew::solver::{dopri5, Control};
    let m = model(0.0, 2000.0);
    let setup = FrfSetup {
        amplitude_n: 16_000.0,
        ..FrfSetup::default()
    };
    let f = 1000.0;
    let w = std::f64::consts::TAU * f;
    let (sys, grid, y) = rollerscrew::hb::prs::solve_point(&m, &setup, f, 4).expect("solution");
    let n = sys.dim();
    let y0 = grid.synthesise(&y, n)[..n].to_vec();
    let mut opts = rollerscrew::experiments::default_options(&m);
    opts.h_max = opts.h_max.min(1.0 / f / 8.0);
    let st = floquet::integrated(&sys, &y0, w, &opts).expect("monodromy");
    eprintln!(
        "max multiplier {:.4}, neutral {:?}",
        st.max_multiplier,
        st.neutral.len()
    );
    assert!(st.stable);
    let x1_hb = aft::phasor(&y, n, rollerscrew::model::state::U_N).norm();
    let ode = AtFrequency {
        sys: &sys,
        omega: w,
    };
    let mut yt = y0.clone();
    let periods = 200;
    let t_last = (periods - 1) as f64 / f;
    let ms = 512;
    let mut x = vec![0.0; ms];
    let mut buf = vec![0.0; n];
    let mut next = 0;
    dopri5::integrate(&ode, 0.0, &mut yt, periods as f64 / f, &opts, |sv| {
        while next < ms {
            let t = t_last + next as f64 / f / ms as f64;
            if t > sv.t1 {
                break;
            }
            sv.interpolate_all(t, &mut buf);
            x[next] = buf[rollerscrew::model::state::U_N];
            next += 1;
        }
        Control::Continue
    })
    .expect("time run");
    let x1_time = stiffness::first_harmonic(&x).norm();
    let rel = (x1_time - x1_hb).abs() / x1_hb;
    eprintln!("|U_N1| HB {x1_hb:.6e} m, after 200 periods {x1_time:.6e} m ({rel:.2e})");
    // measured 2.29e-05, tolerance 2.2e-4
    assert!(agrees(rel, 2.2e-4));
}

/// No convergence at the start of the range is bad input naming `--freqs` (exit 2, one line,
/// through `Error::BadInput`), here forced by a tolerance that Newton cannot reach.
#[test]
fn no_convergence_at_the_start_names_the_range() {
    let m = model(0.0, 2000.0);
    let setup = FrfSetup {
        amplitude_n: 8.0,
        mean_n: 8000.0,
        f_lo: 100.0,
        f_hi: 200.0,
        harmonics: Some(1),
        stability: false,
        tol: Some(1e-300),
        ..FrfSetup::default()
    };
    match branch(&m, &setup) {
        Err(rollerscrew::Error::BadInput { field, reason }) => {
            assert_eq!(field, "--freqs");
            assert!(reason.contains("no harmonic-balance solution"), "{reason}");
            assert!(!reason.contains('\n'));
        }
        other => panic!("expected bad input, got {other:?}"),
    }
}

/// The preloaded branch of `benches/hb.rs` (2 kN preload, 16 kN zero mean, H = 4, 10 Hz -
/// 5 kHz) is stable at every point, and its largest multiplier changes smoothly from point to
/// point (by less than 0.05; it rises from about 0 to 0.89 over the range): the integrated
/// monodromy whose copies were outside the error control marked one point at the 2.87 kHz
/// resonance unstable (1.0105 in the bench, 3.03 at the same frequency in another trace)
/// between neighbours at 0.82. At that frequency the multiplier the branch uses (the product
/// of the sample exponentials, A37) agrees within 0.03 with the error-controlled integration
/// of the variational equation, an independent method (adaptive steps that resolve the
/// damping ramp).
#[test]
fn preloaded_branch_is_stable_without_isolated_marks() {
    use rollerscrew::hb::{floquet, prs, Periodic};
    let m = model(0.0, 2000.0);
    let f_res = 2873.5;
    let setup = FrfSetup {
        harmonics: Some(4),
        at: vec![f_res],
        ..FrfSetup::default()
    };
    let r = branch(&m, &setup).expect("branch");
    assert!(r.converged, "{:?}", r.reason);
    let worst = r
        .points
        .iter()
        .map(|p| p.max_multiplier)
        .fold(0.0f64, f64::max);
    let jump = r
        .points
        .windows(2)
        .map(|w| ((w[1].max_multiplier - w[0].max_multiplier).abs(), w[1].f))
        .fold((0.0f64, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    eprintln!(
        "{} points, largest multiplier {worst:.4}, largest change between neighbours {:.4} at {:.1} Hz",
        r.points.len(),
        jump.0,
        jump.1
    );
    assert!(r
        .points
        .iter()
        .all(|p| p.stable == Some(true) && p.max_multiplier.is_finite()));
    assert!(jump.0 < 0.05, "{jump:?}");
    assert_eq!(r.at.len(), 1);
    let (sys, grid, y) = prs::solve_point(&m, &setup, f_res, 4).expect("solution");
    let w = std::f64::consts::TAU * f_res;
    let product = prs::stability_of(&sys, &grid, &y, w);
    let y0 = grid.synthesise(&y, sys.dim())[..sys.dim()].to_vec();
    let mut opts = rollerscrew::experiments::default_options(&m);
    opts.h_max = opts.h_max.min(1.0 / f_res / 8.0);
    let integrated = floquet::integrated(&sys, &y0, w, &opts).expect("monodromy");
    eprintln!(
        "{f_res} Hz: branch {:.4}, product {:.4}, integrated {:.4}",
        r.at[0].max_multiplier, product.max_multiplier, integrated.max_multiplier
    );
    assert!(integrated.stable && product.stable && r.at[0].stable == Some(true));
    // measured 0.0149, tolerance 0.03
    assert!(agrees(
        product.max_multiplier - integrated.max_multiplier,
        0.03
    ));
    // measured 4.2e-09, tolerance 4.1e-8
    assert!(agrees(
        r.at[0].max_multiplier - product.max_multiplier,
        4.1e-8
    ));
}
