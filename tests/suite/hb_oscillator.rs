//! The harmonic-balance core on an independent system: a one-degree-of-freedom oscillator with
//! a symmetric clearance b between linear contact springs k_c, on a base spring k_0, forced by
//! F sin(w t):  m x'' + c x' + k_0 x + k_c dz(x) = F sin(w t), dz(x) = x - clamp(x, -b, b).
//!
//! Expected values come from outside the code under test:
//! - H = 1: the describing function of the dead zone (Gelb & Vander Velde 1968),
//!   N(X) = k_c [1 - (2/pi)(asin(d) + d sqrt(1 - d^2))], d = b / X, gives the amplitude X of
//!   x = X sin(w t - theta) as a root of X^2 [(k_0 + N(X) - m w^2)^2 + (c w)^2] = F^2, found
//!   here by bisection;
//! - more harmonics: long time runs of the same oscillator with the Dormand-Prince integrator,
//!   sweeping up and down in small frequency steps, each step starting from the previous one's
//!   final state (the jumps mark the folds).

use crate::common::agreement::agrees;
use rollerscrew::hb::aft::{self, Grid};
use rollerscrew::hb::continuation::{self, Settings};
use rollerscrew::hb::{floquet, AtFrequency, Periodic};
use rollerscrew::solver::{dopri5, Control, Options};
use std::f64::consts::{PI, TAU};

const M: f64 = 1.0;
const C: f64 = 0.05;
const K0: f64 = 1.0;
const KC: f64 = 4.0;
const B: f64 = 1.0;
const F: f64 = 0.3;

struct Oscillator;

impl Periodic for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, y: &[f64], tau: f64, dy: &mut [f64]) {
        let x = y[0];
        let dz = x - x.clamp(-B, B);
        dy[0] = y[1] / M;
        dy[1] = F * tau.sin() - C * y[1] / M - K0 * x - KC * dz;
    }
    fn scale(&self, _i: usize) -> f64 {
        1e-3
    }
}

/// The describing function of the dead zone (N/m).
fn describing(x: f64) -> f64 {
    if x <= B {
        return 0.0;
    }
    let d = B / x;
    KC * (1.0 - 2.0 / PI * (d.asin() + d * (1.0 - d * d).sqrt()))
}

/// g(X) = X^2 [(k_0 + N(X) - m w^2)^2 + (c w)^2] - F^2.
fn amplitude_equation(x: f64, w: f64) -> f64 {
    let ke = K0 + describing(x) - M * w * w;
    x * x * (ke * ke + C * C * w * w) - F * F
}

/// Every root X of the describing-function equation at w (rad/s), by scanning and bisection.
fn hand_amplitudes(w: f64) -> Vec<f64> {
    let xs: Vec<f64> = (0..=20_000).map(|i| 1e-3 * 1.0005f64.powi(i)).collect();
    let mut roots = Vec::new();
    for p in xs.windows(2) {
        let (mut a, mut b) = (p[0], p[1]);
        let (mut ga, gb) = (amplitude_equation(a, w), amplitude_equation(b, w));
        if ga * gb > 0.0 {
            continue;
        }
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            let gm = amplitude_equation(m, w);
            if gm * ga <= 0.0 {
                b = m;
            } else {
                a = m;
                ga = gm;
            }
        }
        roots.push(0.5 * (a + b));
    }
    roots
}

/// H = 1 coefficients [c0; a1; b1] of the states [x, p = m x'] for amplitude X: with the
/// forcing Im(F e^(i w t)), x = Im(Xc e^(i w t)), Xc = F / (k_0 + N(X) - m w^2 + i c w).
fn guess_h1(x: f64, w: f64) -> Vec<f64> {
    let ke = K0 + describing(x) - M * w * w;
    let den = ke * ke + C * C * w * w;
    let (re, im) = (F * ke / den, -F * C * w / den);
    vec![0.0, 0.0, im, M * w * re, re, -M * w * im]
}

fn amplitude_of(y: &[f64]) -> f64 {
    // x = a1 cos + b1 sin over states [x, p] (n = 2): a1 at index 2, b1 at index 4.
    (y[2] * y[2] + y[4] * y[4]).sqrt()
}

fn settings() -> Settings {
    Settings {
        tol: 1e-12,
        max_iter: 40,
        ..Settings::default()
    }
}

#[test]
fn h1_matches_the_describing_function_and_converges_in_n() {
    let sys = Oscillator;
    let mut checked = 0;
    for &w in &[0.6, 1.0, 1.4, 1.6, 1.75, 2.2, 3.0] {
        for x_hand in hand_amplitudes(w) {
            let mut errs = Vec::new();
            for &ns in &[64usize, 256, 1024, 4096, 16384] {
                let grid = Grid::new(1, ns);
                let (y, _) =
                    continuation::solve_fixed(&sys, &grid, &guess_h1(x_hand, w), w, &settings())
                        .expect("H = 1 converges from the hand solution");
                errs.push(((amplitude_of(&y) - x_hand) / x_hand).abs());
            }
            eprintln!("w = {w}: X = {x_hand:.6}, rel. error for N = 64 .. 16384: {errs:?}");
            // measured 2.13e-08, tolerance 2.1e-7
            assert!(agrees(errs[4], 2.1e-7), "w = {w}, X = {x_hand}: {errs:?}");
            // Second order in 1/N at the kinks: at least 10x per factor 4 once resolved.
            assert!(errs[3] < errs[1] / 10.0 || errs[3] < 1e-9, "{errs:?}");
            checked += 1;
        }
    }
    assert!(
        checked >= 9,
        "expected a bistable frequency among them, got {checked}"
    );
}

/// A long time run at w from `y` (state at t = 0 of a period); returns the first-harmonic
/// amplitude of x over the last period and the final state.
fn time_run(w: f64, y: &mut [f64], periods: usize) -> f64 {
    let sys = AtFrequency {
        sys: &Oscillator,
        omega: w,
    };
    let opts = Options {
        rtol: 1e-10,
        atol: vec![1e-12, 1e-12],
        h_init: None,
        h_min: 1e-12,
        h_max: TAU / w / 64.0,
        max_steps: 50_000_000,
    };
    let t_end = periods as f64 * TAU / w;
    let t_last = (periods - 1) as f64 * TAU / w;
    let ms = 512;
    let mut x = vec![0.0; ms];
    let mut next = 0;
    let mut buf = [0.0; 2];
    dopri5::integrate(&sys, 0.0, y, t_end, &opts, |sv| {
        while next < ms {
            let t = t_last + next as f64 * TAU / w / ms as f64;
            if t > sv.t1 {
                break;
            }
            sv.interpolate_all(t, &mut buf);
            x[next] = buf[0];
            next += 1;
        }
        Control::Continue
    })
    .expect("time run");
    let (mut a, mut b) = (0.0, 0.0);
    for (j, v) in x.iter().enumerate() {
        let t = TAU * j as f64 / ms as f64;
        a += v * t.cos() * 2.0 / ms as f64;
        b += v * t.sin() * 2.0 / ms as f64;
    }
    (a * a + b * b).sqrt()
}

/// The branch with H harmonics from w = 0.5 to 3 rad/s.
fn branch(h: usize) -> (Grid, continuation::Branch) {
    let sys = Oscillator;
    let grid = Grid::new(h, aft::default_samples(h).max(1024));
    let w0 = 0.5;
    let x0 = hand_amplitudes(w0)[0];
    let y0 = grid.resize(&guess_h1(x0, w0), 2);
    let (y0, _) = continuation::solve_fixed(&sys, &grid, &y0, w0, &settings()).expect("start");
    let set = Settings {
        max_dlog_f: 0.01,
        ..settings()
    };
    let br = continuation::trace(&sys, &grid, &y0, w0, w0, 3.0, &set);
    assert!(br.converged, "{:?}", br.reason);
    (grid, br)
}

#[test]
fn branch_matches_time_runs_and_its_folds_match_the_sweep_jumps() {
    let sys = Oscillator;
    let (grid, br) = branch(15);
    for f in &br.folds {
        eprintln!("fold at w = {:.5}, X = {:.4}", f.omega, amplitude_of(&f.y));
    }
    eprintln!("{} points", br.points.len());
    assert_eq!(br.folds.len(), 2, "a hardening curve has two folds");
    let (f_lo_fold, f_hi_fold) = (
        br.folds[0].omega.min(br.folds[1].omega),
        br.folds[0].omega.max(br.folds[1].omega),
    );
    eprintln!("folds at w = {f_lo_fold:.5} and {f_hi_fold:.5} rad/s");
    // Stable points against time runs started from the HB state at t = 0, 0.5 % on |X1|.
    let mut compared = 0;
    for p in br.points.iter().step_by(7) {
        let lin = aft::linearise(&sys, &grid, &p.y, p.omega);
        let st = floquet::product(&sys, &lin.samples, p.omega);
        // Stable points, away from the folds (within 0.5 % of one the margin of stability is
        // below the truncation error of the start state).
        let near_fold = br
            .folds
            .iter()
            .any(|f| (p.omega / f.omega - 1.0).abs() < 5e-3);
        if !st.stable || near_fold {
            continue;
        }
        let mut y = grid.synthesise(&p.y, 2)[..2].to_vec();
        let a_time = time_run(p.omega, &mut y, 300);
        let a_hb = amplitude_of(&p.y);
        assert!(
            // measured 1.16e-05, tolerance 1.1e-4
            agrees((a_hb - a_time) / a_time, 1.1e-4),
            "w = {}: HB {a_hb}, time {a_time}",
            p.omega
        );
        compared += 1;
    }
    assert!(compared >= 10, "{compared}");
    // Up and down sweeps in steps of 0.1 %, each point from the previous final state.
    let sweep = |ws: &[f64]| -> Vec<f64> {
        let mut y = vec![0.0, 0.0];
        ws.iter().map(|&w| time_run(w, &mut y, 150)).collect()
    };
    // Coarse steps of 0.5 % far from the fold a sweep runs into, 0.1 % within 3 % of it.
    let (lo, hi) = (0.9 * f_lo_fold, 1.1 * f_hi_fold);
    let steps = |from: f64, to: f64, fine_from: f64| -> Vec<f64> {
        let mut ws = vec![from];
        let up = to > from;
        loop {
            let w = *ws.last().expect("one");
            let fine = if up { w >= fine_from } else { w <= fine_from };
            let r = if fine { 1.001 } else { 1.005 };
            let next = if up { w * r } else { w / r };
            if (up && next > to) || (!up && next < to) {
                return ws;
            }
            ws.push(next);
        }
    };
    let jump = |ws: &[f64], a: &[f64]| -> f64 {
        let i = (1..a.len())
            .max_by(|&i, &j| (a[i] - a[i - 1]).abs().total_cmp(&(a[j] - a[j - 1]).abs()))
            .expect("points");
        0.5 * (ws[i] + ws[i - 1])
    };
    let up = steps(lo, hi, 0.97 * f_hi_fold);
    let a_up = sweep(&up);
    let w_up = jump(&up, &a_up);
    let down = steps(hi, lo, 1.03 * f_lo_fold);
    let a_down = sweep(&down);
    let w_down = jump(&down, &a_down);
    eprintln!("time-domain jumps: up sweep at {w_up:.5}, down sweep at {w_down:.5} rad/s");
    assert!(
        // measured 0.000608, tolerance 6e-3
        agrees((w_up - f_hi_fold) / f_hi_fold, 6e-3),
        "{w_up} vs {f_hi_fold}"
    );
    assert!(
        // measured 0.000317, tolerance 3.1e-3
        agrees((w_down - f_lo_fold) / f_lo_fold, 3.1e-3),
        "{w_down} vs {f_lo_fold}"
    );
}

#[test]
fn unstable_points_leave_the_branch_and_stable_ones_stay() {
    let sys = Oscillator;
    let (grid, br) = branch(15);
    let w_mid = 0.5 * (br.folds[0].omega + br.folds[1].omega);
    let sols = continuation::solutions_at(&sys, &grid, &br, w_mid, &settings());
    assert_eq!(
        sols.len(),
        3,
        "three coexisting solutions between the folds"
    );
    let mut seen = (0, 0);
    for y in &sols {
        let lin = aft::linearise(&sys, &grid, y, w_mid);
        let st = floquet::product(&sys, &lin.samples, w_mid);
        // The product rule agrees with the integrated variational equation.
        let y0 = grid.synthesise(y, 2)[..2].to_vec();
        let opts = Options {
            rtol: 1e-10,
            atol: vec![1e-12, 1e-12],
            h_init: None,
            h_min: 1e-14,
            h_max: 0.01,
            max_steps: 10_000_000,
        };
        let si = floquet::integrated(&sys, &y0, w_mid, &opts).expect("variational run");
        eprintln!(
            "X = {:.4}: max multiplier product {:.6}, integrated {:.6}",
            amplitude_of(y),
            st.max_multiplier,
            si.max_multiplier
        );
        // The product rule is first order across the contact switches: 1 % at N = 1024.
        // measured 0.00616, tolerance 0.01
        assert!(agrees(
            (st.max_multiplier - si.max_multiplier) / si.max_multiplier,
            1e-2
        ));
        assert_eq!(st.stable, si.stable);
        // A time run started on the solution, 200 periods.
        let mut yt = y0.clone();
        let a = time_run(w_mid, &mut yt, 200);
        let rel = ((a - amplitude_of(y)) / amplitude_of(y)).abs();
        if st.stable {
            // measured 1.38e-06, tolerance 1.3e-5
            assert!(agrees(rel, 1.3e-5), "a stable point left its branch: {rel}");
            seen.0 += 1;
        } else {
            assert!(rel > 0.05, "an unstable point stayed: {rel}");
            seen.1 += 1;
        }
    }
    assert_eq!(seen, (2, 1));
}

/// exp(A s) of the oscillator's linear piece with contact stiffness `k` (N/m) in the states
/// [x, p = m x']: A = [[0, 1/m], [-k, -c/m]], underdamped here, by the closed form
/// e^(tr s / 2) [cos(q s) I + sin(q s) / q (A - tr/2 I)], q = sqrt(det - tr^2 / 4).
fn piece_exp(k: f64, s: f64) -> [[f64; 2]; 2] {
    let a = [[0.0, 1.0 / M], [-k, -C / M]];
    let tr = a[0][0] + a[1][1];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let q2 = det - 0.25 * tr * tr;
    assert!(q2 > 0.0, "underdamped piece");
    let q = q2.sqrt();
    let (e, cs, sn) = ((0.5 * tr * s).exp(), (q * s).cos(), (q * s).sin() / q);
    let mut out = [[0.0; 2]; 2];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            let id = if r == c { 1.0 } else { 0.0 };
            *v = e * (cs * id + sn * (a[r][c] - 0.5 * tr * id));
        }
    }
    out
}

/// The Floquet multipliers' largest modulus of the dead-zone oscillator's periodic orbit from
/// `y0` at `w`, derived without the variational equation: the force is continuous across the
/// contact switches |x| = B, so the saltation matrices there are the identity (Leine and
/// Nijmeijer 2004: S = I + (f+ - f-) n^T / (n^T f-), f+ = f-), and the monodromy is the product
/// of the linear pieces' closed-form exponentials between the switching times, which are found
/// on the orbit's dense output by bisection. Also the number of switches in the period.
fn piecewise_linear_multiplier(y0: &[f64], w: f64, opts: &Options) -> (f64, usize) {
    let sys = Oscillator;
    let ode = AtFrequency {
        sys: &sys,
        omega: w,
    };
    let period = TAU / w;
    let mut switches = vec![0.0];
    let mut y = y0.to_vec();
    dopri5::integrate(&ode, 0.0, &mut y, period, opts, |sv| {
        let g = |t: f64| sv.interpolate(0, t).abs() - B;
        let (mut a, mut b) = (sv.t0, sv.t1);
        if g(a) * g(b) < 0.0 {
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                if g(a) * g(m) <= 0.0 {
                    b = m;
                } else {
                    a = m;
                }
            }
            switches.push(0.5 * (a + b));
        }
        Control::Continue
    })
    .expect("orbit period");
    switches.push(period);
    let mut phi = [[1.0, 0.0], [0.0, 1.0]];
    let mut yt = y0.to_vec();
    for s in switches.windows(2) {
        // The piece's contact state from its middle.
        let mid = 0.5 * (s[0] + s[1]);
        let mut ym = yt.clone();
        dopri5::integrate(&ode, s[0], &mut ym, mid, opts, |_| Control::Continue).expect("mid");
        let k = if ym[0].abs() > B { K0 + KC } else { K0 };
        dopri5::integrate(&ode, s[0], &mut yt, s[1], opts, |_| Control::Continue).expect("piece");
        let e = piece_exp(k, s[1] - s[0]);
        let mut next = [[0.0; 2]; 2];
        for r in 0..2 {
            for c in 0..2 {
                next[r][c] = e[r][0] * phi[0][c] + e[r][1] * phi[1][c];
            }
        }
        phi = next;
    }
    let tr = phi[0][0] + phi[1][1];
    let det = phi[0][0] * phi[1][1] - phi[0][1] * phi[1][0];
    let disc = 0.25 * tr * tr - det;
    let max = if disc < 0.0 {
        det.sqrt()
    } else {
        (0.5 * tr).abs() + disc.sqrt()
    };
    (max, switches.len() - 2)
}

/// The confirmation of stability marks that `frf` applies across a clearance to every orbit,
/// stable and unstable alike (`hb::vibro::confirmed_stability`, the error-controlled
/// variational equation), against the piecewise-linear oscillator's monodromy derived from its
/// switching times and closed-form piece exponentials: the three coexisting orbits between the
/// folds (two stable, one unstable; the small one inside the dead zone, linear) get the right
/// mark and the same largest multiplier.
#[test]
fn stability_marks_are_confirmed_against_the_piecewise_linear_monodromy() {
    use rollerscrew::hb::shooting::{self, ShootSettings};
    let sys = Oscillator;
    let w = 1.5;
    let roots = hand_amplitudes(w);
    assert_eq!(
        roots.len(),
        3,
        "three describing-function roots at w = {w}: {roots:?}"
    );
    let opts = Options {
        rtol: 1e-11,
        atol: vec![1e-13, 1e-13],
        h_init: None,
        h_min: 1e-14,
        h_max: 0.01,
        max_steps: 10_000_000,
    };
    let set = ShootSettings {
        tol: 1e-11,
        max_iterations: 40,
    };
    let mut marks = Vec::new();
    let mut worst = 0.0f64;
    let mut crossing = 0;
    for x in roots {
        let g = guess_h1(x, w);
        let start = [g[0] + g[2], g[1] + g[3]];
        let orbit = shooting::solve(&sys, w, &start, &opts, &set).expect("orbit");
        let (_, s) = rollerscrew::hb::vibro::confirmed_stability(&sys, &orbit.y0, w, &opts)
            .expect("variational monodromy");
        let (hand, switches) = piecewise_linear_multiplier(&orbit.y0, w, &opts);
        eprintln!(
            "X ~ {x:.4}: confirmed max multiplier {:.9} (stable {}), piecewise-linear {hand:.9} ({switches} switches)",
            s.max_multiplier, s.stable
        );
        crossing += usize::from(switches > 0);
        worst = worst.max((s.max_multiplier - hand).abs() / hand);
        assert_eq!(s.stable, hand <= 1.0 + floquet::UNSTABLE_MARGIN, "X ~ {x}");
        marks.push(s.stable);
    }
    marks.sort();
    assert_eq!(
        marks,
        vec![false, true, true],
        "two stable orbits and one unstable"
    );
    assert!(
        crossing >= 2,
        "the large orbits cross the dead zone's edges"
    );
    eprintln!("worst relative difference {worst:.2e}");
    // Measured 1.22e-4 (the unstable orbit, 1.95737 against 1.95761; the stable ones within
    // 1.5e-7 of exp(-c T / 2 m), their complex pair's exact modulus), tolerance 1e-3: the
    // variational copies carry an absolute tolerance of 1e-6 (`floquet::VARIATIONAL_ATOL`)
    // which the unstable orbit's growth amplifies.
    // measured 0.000122, tolerance 0.001
    assert!(agrees(worst, 1e-3), "{worst:.2e}");
}

/// A shooting branch stays inside its range (issue 25: a branch across the PRS's play ended at
/// 4.89e91 Hz and said it converged): on the oscillator from w = 1 to 1.3, every orbit's
/// frequency lies in [1, 1.3], the branch ends on an orbit at 1.3 itself, and that orbit is
/// periodic by an adaptive time run of one period (its cycle residual, independent of the
/// frozen mesh the branch used).
#[test]
fn a_shooting_branch_ends_inside_its_range() {
    use rollerscrew::hb::shooting::{self, ShootSettings, TraceSettings};
    let sys = Oscillator;
    let opts = shooting_options();
    let (lo, hi) = (1.0, 1.3);
    let x = *hand_amplitudes(lo).last().expect("a root at w = 1");
    let g = guess_h1(x, lo);
    let start = shooting::solve(
        &sys,
        lo,
        &[g[0] + g[2], g[1] + g[3]],
        &opts,
        &ShootSettings {
            tol: 1e-9,
            max_iterations: 40,
        },
    )
    .expect("start orbit");
    let set = TraceSettings {
        tol: 1e-9,
        max_dlog_f: 0.05,
        ..TraceSettings::default()
    };
    let restart =
        |y: &[f64], w: f64| shooting::settle(&sys, y, w, 50, &opts).map_err(|e| e.to_string());
    let br = shooting::trace(&sys, start, hi, &opts, &set, &restart);
    let ws: Vec<f64> = br.orbits.iter().map(|o| o.omega).collect();
    eprintln!(
        "{} orbits, last at w = {:?}, converged {}",
        ws.len(),
        ws.last(),
        br.converged
    );
    assert!(br.converged, "{:?}", br.reason);
    assert!(ws.len() > 3);
    assert!(ws.iter().all(|&w| (lo..=hi).contains(&w)), "{ws:?}");
    let last = br.orbits.last().expect("orbits");
    assert_eq!(last.omega, hi);
    let end = shooting::settle(&sys, &last.y0, hi, 1, &opts).expect("one period");
    let res = end
        .iter()
        .zip(&last.y0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let amp = last.y0.iter().map(|v| v.abs()).fold(0.0, f64::max);
    eprintln!(
        "cycle residual of the end orbit by an adaptive period: {:.2e} of {amp:.3}",
        res
    );
    // Measured 9.2e-8 of 1.695 (5.4e-8 relative), tolerance 5e-7 of the orbit's size.
    assert!(agrees(res / amp, 5e-7), "{res:e}");
}

/// Integrator options of the shooting tests: tight tolerances, steps up to 0.05 of the phase.
fn shooting_options() -> Options {
    Options {
        rtol: 1e-9,
        atol: vec![1e-11, 1e-11],
        h_init: None,
        h_min: 1e-14,
        h_max: 0.05,
        max_steps: 10_000_000,
    }
}

/// `shooting::settle_with_ends` (the settling runs' repetition test, `vibro::settled_response`):
/// its final state is `settle`'s to the bit (the same steps, the ends read from the dense
/// output), and its state j + 1 periods before the end agrees with a separate run of that many
/// periods fewer (whose last step lands on the period's end instead of interpolating across it).
#[test]
fn settled_period_ends_match_separate_runs() {
    use rollerscrew::hb::shooting;
    let sys = Oscillator;
    let opts = shooting_options();
    let (w, periods) = (1.1, 30);
    let y0 = [0.3, -0.2];
    let (end, ends) = shooting::settle_with_ends(&sys, &y0, w, periods, &opts, 8).expect("run");
    let alone = shooting::settle(&sys, &y0, w, periods, &opts).expect("run");
    assert_eq!(end, alone);
    assert_eq!(ends.len(), 8);
    let mut worst = 0.0f64;
    for (j, e) in ends.iter().enumerate() {
        let other = shooting::settle(&sys, &y0, w, periods - j - 1, &opts).expect("run");
        let d = e
            .iter()
            .zip(&other)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        worst = worst.max(d);
    }
    let amp = end.iter().map(|v| v.abs()).fold(0.0, f64::max);
    eprintln!("period ends against separate runs: {worst:.2e} of {amp:.3}");
    // Measured 8.25e-9 of 1.227 (6.7e-9 relative), tolerance 7e-8 of the orbit's size.
    assert!(worst / amp < 7e-8, "{worst:e}");
}
