//! The planetary roller screw with its screw held under F_a = F_m + F0 sin(w t), balanced
//! harmonically over a frequency range: the `frf` command.
//!
//! The start is a converged solution at the range's lower end: Newton from the linear periodic
//! response where the linear model holds over the whole load cycle
//! ([`crate::experiments::stiffness::linear_start_holds`]), else from the last cycle of a time
//! run to periodic steady state. The harmonic count is chosen by measured convergence: the
//! branch is traced with H harmonics and a set of its points is solved again with 2H; H counts
//! as converged when no first-harmonic stiffness changes by more than [`H_TOL`], else H doubles
//! (up to [`super::MAX_HARMONICS`]).

use super::aft::{self, Grid};
use super::continuation::{self, Branch, Settings};
use super::floquet;
use super::{Periodic, Pin, MAX_HARMONICS};
use crate::error::{Error, Result};
use crate::experiments::stiffness::{
    crosses_gap, first_harmonic, linear_start_holds, StiffnessSetup,
};
use crate::model::drive::Sources;
use crate::model::{state, Model};
use crate::params::Params;
use crate::solver::{dopri5, Control};
use crate::statics;
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// Largest relative change of the first-harmonic stiffness k when H doubles that counts as a
/// converged harmonic count.
pub const H_TOL: f64 = 1e-3;

/// Harmonic count the adaptive choice starts from.
pub const H_START: usize = 4;

/// Samples per period of the residual by default where the nut and the rollers are held by
/// contact (A36): the contact damping switches on within 1 nm of penetration, far inside one
/// sample interval, so the residual's quadrature error is first order in 1/N_r. Chosen from the
/// measured convergence in N_r on the preloaded branch of `benches/hb.rs` (H = 4, with
/// [`TOL`]): k and phase at 150, 1000, 2830 and 4000 Hz within 4.5e-6 and 7e-6 rad of N_r = 4096
/// at tolerance 1e-7, the worst at the resonance (docs/hb.md).
pub const RESIDUAL_SAMPLES: usize = 1024;

/// Fewest samples per period of the Jacobian by default where the nut and the rollers are
/// held (A36): 64 for H <= 7 (the generic [`aft::default_samples`] gives 128). Measured on the
/// preloaded branch of `benches/hb.rs` (H = 4): the trace's model evaluations 1.86 M -> 1.38 M
/// and the stability product still within 0.016 of the integrated multipliers (docs/hb.md); the
/// Jacobian sets Newton's rate and the product, not the solution.
pub const JACOBIAN_SAMPLES_MIN: usize = 64;

/// Newton tolerance on the scaled unknowns by default where the nut and the rollers are held
/// (A36; measured with [`RESIDUAL_SAMPLES`], see there).
pub const TOL: f64 = 1e-6;

/// Samples per period of the output quantities (k_elastic, k_pp).
pub const OUTPUT_SAMPLES: usize = 512;

/// The held-screw PRS as a [`Periodic`] system.
#[derive(Debug, Clone)]
pub struct HeldScrew<'a> {
    /// The model.
    pub model: &'a Model,
    /// Mean force F_m (N).
    pub mean_n: f64,
    /// Force amplitude F0 (N).
    pub amplitude_n: f64,
    /// Static equilibrium under F_m (the pinned means, A35).
    pub equilibrium: Vec<f64>,
    /// Whether the load cycle crosses a clearance, so that the nut and the rollers float in
    /// their play ([`crate::experiments::stiffness::crosses_gap`]): then `frf` finds the
    /// periodic orbits by shooting ([`super::vibro`], A38), not by harmonic balance.
    pub crosses_gap: bool,
    /// The structural pattern of the model's Jacobian (`Model::jacobian_pattern`), found once.
    pattern: Vec<(usize, usize)>,
}

impl HeldScrew<'_> {
    /// Sources at phase `tau` (rad).
    fn sources(&self, tau: f64) -> Sources {
        Sources {
            omega_in: 0.0,
            theta_in: 0.0,
            force: self.mean_n + self.amplitude_n * tau.sin(),
        }
    }
}

impl Periodic for HeldScrew<'_> {
    fn dim(&self) -> usize {
        self.model.dim()
    }
    fn rhs(&self, y: &[f64], tau: f64, dy: &mut [f64]) {
        self.model.derivatives(y, &self.sources(tau), dy);
    }
    fn scale(&self, i: usize) -> f64 {
        crate::linear::jacobian::typical(self.model, i)
    }
    /// The model's exact Jacobian (`model::jacobian`, docs/model.md A60).
    fn jacobian(&self, y: &[f64], tau: f64, jac: &mut [f64]) {
        self.model.jacobian(y, &self.sources(tau), jac);
    }
    /// Each contact law once for both (`Model::derivatives_and_jacobian`).
    fn rhs_and_jacobian(&self, y: &[f64], tau: f64, dy: &mut [f64], jac: &mut [f64]) {
        self.model
            .derivatives_and_jacobian(y, &self.sources(tau), dy, jac);
    }
    fn exact_jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        Some(self.pattern.clone())
    }
    fn pinned(&self) -> Vec<Pin> {
        let eq = &self.equilibrium;
        let pin = |row: usize, st: usize| Pin {
            row,
            state: st,
            value: eq[st],
        };
        (0..self.model.rollers)
            .map(|k| pin(state::beta(k), state::beta(k)))
            .collect()
    }
}

/// Settings of an `frf` run.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfSetup {
    /// Force amplitude F0 (N).
    pub amplitude_n: f64,
    /// Mean force F_m (N).
    pub mean_n: f64,
    /// Lower end of the branch (Hz).
    pub f_lo: f64,
    /// Upper end of the branch (Hz).
    pub f_hi: f64,
    /// Fixed harmonic count H; `None` chooses it by convergence.
    pub harmonics: Option<usize>,
    /// Frequencies (Hz) at which every solution on the branch is also reported.
    pub at: Vec<f64>,
    /// Whether the Floquet multipliers of every point are computed.
    pub stability: bool,
    /// Samples per period N of the Jacobian; `None` for the default
    /// ([`JACOBIAN_SAMPLES_MIN`]).
    pub samples: Option<usize>,
    /// Samples per period of the residual (at least N, A36); `None` for [`RESIDUAL_SAMPLES`].
    pub residual_samples: Option<usize>,
    /// Largest step in ln f along the branch ([`Settings::max_dlog_f`]): 0.02 resolves a
    /// resonance of 3.5 % damping (half-power band 7 %) with about four points.
    pub max_dlog_f: f64,
    /// Newton tolerance on the scaled unknowns (continuation [`Settings::tol`]); `None` for
    /// [`TOL`]. The contact damping switches on within
    /// 1 nm of penetration, far inside one sample interval, so the AFT residual carries a floor
    /// that a much tighter tolerance cannot pass (A36).
    pub tol: Option<f64>,
    /// Points at most on the branch (continuation [`Settings::max_points`]); `None` for its
    /// default. A branch that reaches it stops there, `converged: false` with the reason; the
    /// report bounds its branches' cost with it.
    pub max_points: Option<usize>,
}

impl FrfSetup {
    /// The Jacobian's samples N with `harmonics` H: the given ones, else the power of two at
    /// least 4 (2H + 1) and at least [`JACOBIAN_SAMPLES_MIN`]; above 4H always.
    fn jacobian_samples_for(&self, harmonics: usize) -> usize {
        self.samples
            .unwrap_or_else(|| {
                (4 * (2 * harmonics + 1))
                    .max(JACOBIAN_SAMPLES_MIN)
                    .next_power_of_two()
            })
            .max(4 * harmonics + 1)
    }

    /// The residual's samples (at least `ns`).
    fn residual_samples_for(&self, ns: usize) -> usize {
        self.residual_samples.unwrap_or(RESIDUAL_SAMPLES).max(ns)
    }

    /// The Newton tolerance.
    fn tol_for(&self) -> f64 {
        self.tol.unwrap_or(TOL)
    }
}

impl Default for FrfSetup {
    fn default() -> Self {
        FrfSetup {
            amplitude_n: 16_000.0,
            mean_n: 0.0,
            f_lo: 10.0,
            f_hi: 5000.0,
            harmonics: None,
            at: Vec::new(),
            stability: true,
            samples: None,
            residual_samples: None,
            max_dlog_f: 0.02,
            tol: None,
            max_points: None,
        }
    }
}

/// One point of the branch, with the definitions of `stiffness`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FrfPoint {
    /// Frequency (Hz).
    pub f: f64,
    /// F0 / |X1| (N/m).
    pub k: f64,
    /// F0 / |X1_el| (N/m).
    pub k_elastic: f64,
    /// (F_max - F_min) / (x_max - x_min) over the period (N/m).
    pub k_pp: f64,
    /// arg(X1 / F1) (rad).
    pub phase: f64,
    /// Every non-neutral Floquet multiplier inside the unit circle; `None` (JSON null) where
    /// stability was not computed or could not be (then `max_multiplier` is NaN, null).
    pub stable: Option<bool>,
    /// Largest |multiplier| of the non-neutral modes (NaN, JSON null, where not computed).
    pub max_multiplier: f64,
    /// Across a clearance, where the error-controlled variational equation gives a multiplier
    /// above 1 and a time run from the orbit perturbed along its dominant direction is checked
    /// (A38): that run's distance factor per period, a finite-perturbation growth factor (below
    /// 1 where the run stays, and `stable` then follows the run). `None` elsewhere.
    pub perturbation_growth: Option<f64>,
    /// Harmonics H of the solution.
    pub harmonics: usize,
}

/// A fold (turning point) of the branch.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Fold {
    /// Frequency (Hz).
    pub f: f64,
    /// Stiffness there (N/m).
    pub k: f64,
}

/// The result of `frf`.
#[derive(Debug, Clone, PartialEq)]
pub struct Frf {
    /// Points in arclength order.
    pub points: Vec<FrfPoint>,
    /// Solutions at the `at` frequencies.
    pub at: Vec<FrfPoint>,
    /// Refined folds.
    pub folds: Vec<Fold>,
    /// Whether 2H changed no checked first-harmonic stiffness by more than [`H_TOL`].
    pub h_converged: bool,
    /// Largest relative change of k measured when H doubled.
    pub h_change: f64,
    /// Harmonics of the branch.
    pub harmonics: usize,
    /// Whether the branch reached the end of its range.
    pub converged: bool,
    /// Why it stopped early.
    pub reason: Option<String>,
    /// Indices i of `points` that do not continue `points[i - 1]`: a shooting branch restarted
    /// there past a point its corrector could not pass (a stretch without an orbit of one period
    /// may lie between), or an orbit solved at a given frequency follows one that had none.
    /// Drawings and derived ranges do not join across them. Empty for harmonic balance.
    pub breaks: Vec<usize>,
    /// Frequency ranges (Hz, low to high) where no orbit of one period was found: stepped over
    /// by a shooting branch's restarts, or a given frequency without one (a range of zero
    /// width). Empty for harmonic balance.
    pub gaps: Vec<(f64, f64)>,
    /// Whether `points` are a branch traced by continuation (harmonic balance or shooting);
    /// false for orbits solved at given frequencies alone, whose `converged` says whether every
    /// frequency has one.
    pub continuation: bool,
}

impl Frf {
    /// The pieces of `points` between the [`Frf::breaks`], in order; each is a continuous
    /// stretch of one solution family.
    pub fn pieces(&self) -> Vec<&[FrfPoint]> {
        let mut out = Vec::new();
        let mut start = 0;
        for &b in self.breaks.iter().chain([&self.points.len()]) {
            let b = b.min(self.points.len());
            if b > start {
                out.push(&self.points[start..b]);
                start = b;
            }
        }
        out
    }
}

/// The first-harmonic stiffness of a solution and the other outputs.
pub(crate) fn outputs(sys: &HeldScrew, y: &[f64], harmonics: usize, out: &Grid) -> FrfPoint {
    let n = sys.model.dim();
    let ys = out.synthesise(&out.resize(y, n), n);
    outputs_of_samples(sys, &ys, harmonics)
}

/// The outputs of a period given by its states `ys` (row j at tau_j = 2 pi j / N, N rows).
fn outputs_of_samples(sys: &HeldScrew, ys: &[f64], harmonics: usize) -> FrfPoint {
    let m = sys.model;
    let n = m.dim();
    let ns = ys.len() / n;
    let mut x = vec![0.0; ns];
    let mut x_el = vec![0.0; ns];
    for j in 0..ns {
        let src = sys.sources(TAU * j as f64 / ns as f64);
        x[j] = m.deformation(&ys[j * n..(j + 1) * n], &src);
        x_el[j] = m.elastic_deformation(&ys[j * n..(j + 1) * n], &src);
    }
    let x1 = first_harmonic(&x);
    let xe1 = first_harmonic(&x_el);
    let f1 = Complex64::new(0.0, -sys.amplitude_n);
    let (xmax, xmin) = x
        .iter()
        .fold((f64::MIN, f64::MAX), |(a, b), &v| (a.max(v), b.min(v)));
    FrfPoint {
        f: 0.0,
        k: sys.amplitude_n / x1.norm(),
        k_elastic: sys.amplitude_n / xe1.norm(),
        k_pp: 2.0 * sys.amplitude_n / (xmax - xmin),
        phase: (x1 / f1).arg(),
        stable: None,
        max_multiplier: f64::NAN,
        perturbation_growth: None,
        harmonics,
    }
}

/// A full point: outputs and, when asked, stability.
fn point(
    sys: &HeldScrew,
    grid: &Grid,
    out: &Grid,
    y: &[f64],
    omega: f64,
    stability: bool,
) -> FrfPoint {
    let mut p = outputs(sys, y, grid.harmonics, out);
    p.f = omega / TAU;
    if stability {
        let s = stability_of(sys, grid, y, omega);
        p.stable = floquet::mark(&s);
        p.max_multiplier = s.max_multiplier;
    }
    p
}

/// Intervals of the stability product ([`stability_of`]), each with the mean of its N / 32
/// sample Jacobians.
pub const PRODUCT_INTERVALS: usize = 32;

/// The Floquet stability of the harmonic-balance solution `y` at `omega` (rad/s), A37: the
/// exponential-midpoint product over 32 intervals, each with the mean of its N / 32 sample
/// Jacobians of the solution ([`floquet::product_averaged`], [`PRODUCT_INTERVALS`]), which
/// agrees with the integrated variational equation within 0.016 in the largest multiplier
/// along the preloaded branch of `benches/hb.rs` at a small fraction of its cost (docs/hb.md).
/// Harmonic balance runs only where the nut and the rollers are held by contact; across a
/// clearance, where the product misses the impacts' damping switch, `frf` shoots (A38).
pub fn stability_of(sys: &HeldScrew, grid: &Grid, y: &[f64], omega: f64) -> floquet::Stability {
    let samples = grid.sample_jacobians(sys, y);
    let group = if grid.samples.is_multiple_of(PRODUCT_INTERVALS) {
        grid.samples / PRODUCT_INTERVALS
    } else {
        1
    };
    floquet::product_averaged(sys, &samples, omega, group)
}

/// The linear periodic response about the equilibrium of `sys` at `f_hz` (Hz) as coefficients
/// of `grid`: the means at the equilibrium, the first harmonic F0 Im(X e^(i tau)) with X the
/// linearisation's state response to the force, the higher harmonics zero.
pub(crate) fn linear_response(sys: &HeldScrew, grid: &Grid, f_hz: f64) -> Vec<f64> {
    let model = sys.model;
    let n = model.dim();
    let mut y0 = vec![0.0; grid.rows() * n];
    y0[..n].copy_from_slice(&sys.equilibrium);
    let lin = crate::linear::jacobian::linearise(model, &sys.equilibrium, 0.0, [sys.mean_n, 0.0]);
    let x = crate::linear::transfer::state_response(&lin, crate::linear::IN_FORCE, f_hz);
    // F0 Im(X e^(i tau)) = F0 (Im X cos tau + Re X sin tau).
    for i in 0..n {
        y0[n + i] = sys.amplitude_n * x[i].im;
        y0[2 * n + i] = sys.amplitude_n * x[i].re;
    }
    y0
}

/// The start coefficients at `f_hz`: the linear periodic response where it holds, else the
/// last cycle of a time run from the static equilibrium (at most 60 cycles, stopping when the
/// first harmonic of u_N changes by less than 1e-6 between cycles).
fn start_guess(sys: &HeldScrew, grid: &Grid, f_hz: f64) -> Result<Vec<f64>> {
    let model = sys.model;
    let n = model.dim();
    let mut y0 = vec![0.0; grid.rows() * n];
    y0[..n].copy_from_slice(&sys.equilibrium);
    let setup = StiffnessSetup {
        amplitude_n: sys.amplitude_n,
        mean_n: sys.mean_n,
        ..StiffnessSetup::default()
    };
    if linear_start_holds(model, &setup) {
        return Ok(linear_response(sys, grid, f_hz));
    }
    let omega = TAU * f_hz;
    let ode = super::AtFrequency { sys, omega };
    let mut opts = crate::experiments::default_options(model);
    let period = 1.0 / f_hz;
    opts.h_max = opts.h_max.min(period / 8.0);
    let mut y = sys.equilibrium.clone();
    let ns = grid.samples;
    let mut samples = vec![0.0; ns * n];
    let mut prev = f64::NAN;
    for c in 0..60 {
        let t0 = c as f64 * period;
        let mut next = 0;
        dopri5::integrate(&ode, t0, &mut y, t0 + period, &opts, |sv| {
            while next < ns {
                let t = t0 + next as f64 * period / ns as f64;
                if t > sv.t1 {
                    break;
                }
                sv.interpolate_all(t, &mut samples[next * n..(next + 1) * n]);
                next += 1;
            }
            Control::Continue
        })?;
        let coef = grid.analyse(&samples, n);
        let amp = aft::phasor(&coef, n, state::U_N).norm();
        let done = (amp - prev).abs() <= 1e-6 * amp;
        prev = amp;
        y0 = coef;
        if done && c >= 2 {
            break;
        }
    }
    Ok(y0)
}

/// Largest relative change of k over up to six points of `branch` (away from folds) solved
/// again with twice its harmonics; `None` when none of them could be solved.
fn doubling_change(
    sys: &HeldScrew,
    branch: &Branch,
    grid: &Grid,
    samples: Option<usize>,
    set: &Settings,
) -> Option<f64> {
    let h2 = 2 * grid.harmonics;
    let g2 = Grid::new(
        h2,
        samples
            .unwrap_or_else(|| aft::default_samples(h2))
            .max(4 * h2 + 1),
    );
    let out = Grid::new(h2, OUTPUT_SAMPLES.max(4 * h2 + 1));
    let n = sys.dim();
    let pts: Vec<_> = branch
        .points
        .iter()
        .filter(|p| p.dlog_w.abs() > 0.1)
        .collect();
    if pts.is_empty() {
        return None;
    }
    let picks = 6.min(pts.len());
    // Independent solves: in parallel, combined in order.
    let changes: Vec<Option<f64>> = (0..picks)
        .into_par_iter()
        .map(|q| {
            let p = pts[q * (pts.len() - 1) / (picks - 1).max(1)];
            let k1 = outputs(sys, &p.y, grid.harmonics, &out).k;
            let y2 = g2.resize(&p.y, n);
            continuation::solve_fixed(sys, &g2, &y2, p.omega, set)
                .ok()
                .map(|(y, _)| {
                    let k2 = outputs(sys, &y, h2, &out).k;
                    ((k2 - k1) / k2).abs()
                })
        })
        .collect();
    changes
        .into_iter()
        .flatten()
        .fold(None, |w: Option<f64>, c| Some(w.map_or(c, |w| w.max(c))))
}

/// Checks the setup (bad input names its flag).
fn check(setup: &FrfSetup) -> Result<()> {
    if !(setup.f_lo > 0.0 && setup.f_lo < setup.f_hi) {
        return Err(Error::bad("--freqs", "the range LO:HI needs 0 < LO < HI"));
    }
    if let Some(h) = setup.harmonics {
        if h == 0 || h > MAX_HARMONICS {
            return Err(Error::bad(
                "--harmonics",
                format!("{h} is outside 1..={MAX_HARMONICS} (docs/hb.md)"),
            ));
        }
    }
    if !(setup.amplitude_n > 0.0 && setup.amplitude_n.is_finite()) {
        return Err(Error::bad("--amplitude", "must be positive"));
    }
    if let Some(f) = setup
        .at
        .iter()
        .find(|f| !(setup.f_lo..=setup.f_hi).contains(*f))
    {
        return Err(Error::bad(
            "--at",
            format!("{f} Hz lies outside the branch's range --freqs"),
        ));
    }
    Ok(())
}

impl<'a> HeldScrew<'a> {
    /// The held screw of `model` under the forcing of `setup`, about its static equilibrium at
    /// the mean load.
    pub fn new(model: &'a Model, setup: &FrfSetup) -> Result<HeldScrew<'a>> {
        let eq = statics::solve(model, setup.mean_n, 0.0)?;
        let st = StiffnessSetup {
            amplitude_n: setup.amplitude_n,
            mean_n: setup.mean_n,
            ..StiffnessSetup::default()
        };
        Ok(HeldScrew {
            model,
            mean_n: setup.mean_n,
            amplitude_n: setup.amplitude_n,
            equilibrium: eq.y,
            crosses_gap: crosses_gap(model, &st),
            pattern: model.jacobian_pattern(),
        })
    }
}

/// The branch on `model` for `setup`.
pub fn branch(model: &Model, setup: &FrfSetup) -> Result<Frf> {
    check(setup)?;
    let sys = HeldScrew::new(model, setup)?;
    if sys.crosses_gap {
        // A vibro-impact response: shooting, not harmonic balance (docs/hb.md, A38).
        return super::vibro::branch(&sys, setup);
    }
    let set = Settings {
        tol: setup.tol_for(),
        max_dlog_f: setup.max_dlog_f,
        // Newton converges linearly here (the Jacobian's 128 samples against the residual's
        // 1024 or 4096, A36), and the corrector keeps its Jacobian while it contracts (chord
        // iterations, `continuation::CHORD_RATE`): up to 8 iterations are normal.
        target_iter: 8,
        max_iter: 20,
        chord: true,
        max_points: setup.max_points.unwrap_or(Settings::default().max_points),
        ..Settings::default()
    };
    let mut h = setup.harmonics.unwrap_or(H_START);
    let (w_lo, w_hi) = (TAU * setup.f_lo, TAU * setup.f_hi);
    loop {
        let ns = setup.jacobian_samples_for(h);
        let grid = Grid::oversampled(h, ns, setup.residual_samples_for(ns));
        let out = Grid::new(h, OUTPUT_SAMPLES.max(4 * h + 1));
        let guess = start_guess(&sys, &grid, setup.f_lo).map_err(|e| {
            Error::bad(
                "--freqs",
                format!("no start at LO = {} Hz (time run: {e})", setup.f_lo),
            )
        })?;
        let (y0, _) = continuation::solve_fixed(&sys, &grid, &guess, w_lo, &set).map_err(|e| {
            Error::bad(
                "--freqs",
                format!(
                    "no harmonic-balance solution at LO = {} Hz: {e}",
                    setup.f_lo
                ),
            )
        })?;
        let br = continuation::trace(&sys, &grid, &y0, w_lo, w_lo, w_hi, &set);
        let change = if 2 * h <= MAX_HARMONICS {
            doubling_change(&sys, &br, &grid, setup.samples, &set)
        } else {
            None
        };
        let h_converged = change.is_some_and(|c| c <= H_TOL);
        if h_converged || setup.harmonics.is_some() || 2 * h > MAX_HARMONICS {
            let pts = |y: &[f64], w: f64| point(&sys, &grid, &out, y, w, setup.stability);
            // The points are independent: in parallel, in order (the result does not depend
            // on the thread count).
            let points = br.points.par_iter().map(|p| pts(&p.y, p.omega)).collect();
            let folds = br
                .folds
                .iter()
                .map(|p| Fold {
                    f: p.omega / TAU,
                    k: outputs(&sys, &p.y, h, &out).k,
                })
                .collect();
            let mut at = Vec::new();
            for &f in &setup.at {
                for y in continuation::solutions_at(&sys, &grid, &br, TAU * f, &set) {
                    at.push(pts(&y, TAU * f));
                }
            }
            return Ok(Frf {
                points,
                at,
                folds,
                h_converged,
                h_change: change.unwrap_or(f64::NAN),
                harmonics: h,
                converged: br.converged,
                reason: br.reason,
                breaks: Vec::new(),
                gaps: Vec::new(),
                continuation: true,
            });
        }
        h *= 2;
    }
}

/// One harmonic-balance solution at `f_hz` (Hz) with `harmonics` H, by Newton from the start
/// rule of the branch (for checks against time runs): the system, its grid and the
/// coefficients. Across a clearance there is none to give (`frf` shoots there, A38:
/// [`super::vibro::orbit_at`]), which is bad input.
pub fn solve_point<'a>(
    model: &'a Model,
    setup: &FrfSetup,
    f_hz: f64,
    harmonics: usize,
) -> Result<(HeldScrew<'a>, Grid, Vec<f64>)> {
    let sys = HeldScrew::new(model, setup)?;
    if sys.crosses_gap {
        return Err(Error::bad(
            "--freqs",
            "the load cycle crosses a clearance: no harmonic balance there (shooting, docs/hb.md)",
        ));
    }
    let ns = setup.jacobian_samples_for(harmonics);
    let grid = Grid::oversampled(harmonics, ns, setup.residual_samples_for(ns));
    let set = Settings {
        tol: setup.tol_for(),
        ..Settings::default()
    };
    let guess = start_guess(&sys, &grid, f_hz)?;
    let (y, _) = continuation::solve_fixed(&sys, &grid, &guess, TAU * f_hz, &set)
        .map_err(|e| Error::bad("--freqs", e))?;
    Ok((sys, grid, y))
}

/// The `frf` command on the model of `p` (error stream 0): every point in the range with
/// finite outputs, or `converged: false` with the reason ([`keep_to_range`]).
pub fn study(p: &Params, setup: &FrfSetup) -> Result<Frf> {
    check(setup)?;
    let mut r = branch(&Model::new(p, 0), setup)?;
    keep_to_range(&mut r, setup.f_lo, setup.f_hi);
    Ok(r)
}

/// Samples per period at which a shooting orbit's outputs are evaluated.
pub const ORBIT_SAMPLES: usize = OUTPUT_SAMPLES;

/// The outputs of a periodic orbit found by shooting ([`super::shooting`]): the period is
/// integrated once more from the orbit's start and sampled at [`ORBIT_SAMPLES`] phases.
/// `harmonics` is 0: the orbit is not truncated to a harmonic count. No stability: the
/// frozen mesh's monodromy is not trusted for it (`vibro`, A38), so `stable` is `None` until
/// the error-controlled variational equation has given it.
pub fn orbit_point(
    sys: &HeldScrew,
    orbit: &super::shooting::Orbit,
    opts: &crate::solver::Options,
) -> Result<FrfPoint> {
    let n = sys.model.dim();
    let omega = orbit.omega;
    let period = TAU / omega;
    let ode = super::AtFrequency { sys, omega };
    let ns = ORBIT_SAMPLES;
    let mut ys = vec![0.0; ns * n];
    let mut y = orbit.y0.clone();
    let mut next = 0;
    dopri5::integrate(&ode, 0.0, &mut y, period, opts, |sv| {
        while next < ns {
            let t = next as f64 * period / ns as f64;
            if t > sv.t1 {
                break;
            }
            sv.interpolate_all(t, &mut ys[next * n..(next + 1) * n]);
            next += 1;
        }
        Control::Continue
    })?;
    let mut p = outputs_of_samples(sys, &ys, 0);
    p.f = omega / TAU;
    Ok(p)
}

/// Keeps a result from claiming what it did not find (issue 25, CONTRACT third wave): the
/// branch is cut before its first point outside [`f_lo`, `f_hi`] (relative slack 1e-9) or with
/// a non-finite f, k, k_elastic, k_pp or phase, and then says `converged: false` with the
/// reason; the breaks, folds and gaps beyond the cut go with it. `at` solutions with a
/// non-finite output are dropped and the reason says how many.
pub fn keep_to_range(r: &mut Frf, f_lo: f64, f_hi: f64) {
    let slack = 1e-9;
    let bad = |p: &FrfPoint| {
        ![p.f, p.k, p.k_elastic, p.k_pp, p.phase]
            .iter()
            .all(|v| v.is_finite())
            || p.f < f_lo * (1.0 - slack)
            || p.f > f_hi * (1.0 + slack)
    };
    let mut notes: Vec<String> = Vec::new();
    if let Some(cut) = r.points.iter().position(bad) {
        let p = r.points[cut];
        let why =
            if p.f.is_finite() && !(f_lo * (1.0 - slack)..=f_hi * (1.0 + slack)).contains(&p.f) {
                format!(
                    "the branch left the range {f_lo}-{f_hi} Hz (to f = {:.4e} Hz)",
                    p.f
                )
            } else {
                "the next solution's outputs are not finite".to_string()
            };
        let at = r.points[..cut].last().map_or(f_lo, |q| q.f);
        notes.push(format!("the branch stops at {at:.2} Hz: {why}"));
        r.points.truncate(cut);
        r.breaks.retain(|&b| b < cut);
        let hi = r
            .points
            .iter()
            .map(|q| q.f)
            .fold(f64::NEG_INFINITY, f64::max);
        r.folds
            .retain(|fo| fo.f.is_finite() && fo.f <= hi && fo.k.is_finite());
        r.gaps.retain(|g| g.0 <= hi);
        r.converged = false;
    }
    let before = r.at.len();
    r.at.retain(|p| !bad(p));
    if r.at.len() < before {
        notes.push(format!(
            "{} solution(s) at the --at frequencies dropped: outputs not finite",
            before - r.at.len()
        ));
    }
    if !notes.is_empty() {
        let note = notes.join("; ");
        r.reason = Some(
            r.reason
                .take()
                .map_or(note.clone(), |old| format!("{old}; {note}")),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Inputs;

    /// The load cycle decides the method: 16 kN zero mean across 0.02 mm crosses the play, and
    /// harmonic balance refuses it (`frf` shoots there, A38); a 2 kN preload under 8 +- 1 kN
    /// stays in contact and gets a harmonic-balance solution.
    #[test]
    fn harmonic_balance_only_where_the_screw_stays_in_contact() {
        let model = |clearance: f64, preload: f64| {
            let inp = Inputs {
                clearance,
                preload,
                ..Inputs::default()
            };
            Model::new(&Params::resolve(inp).unwrap(), 0)
        };
        let clear = model(2e-5, 0.0);
        let across = FrfSetup::default();
        assert!(HeldScrew::new(&clear, &across).unwrap().crosses_gap);
        match solve_point(&clear, &across, 100.0, 4) {
            Err(Error::BadInput { field, .. }) => assert_eq!(field, "--freqs"),
            other => panic!("expected bad input, got {:?}", other.map(|_| ())),
        }
        let held_model = model(0.0, 2000.0);
        let held = FrfSetup {
            amplitude_n: 1000.0,
            mean_n: 8000.0,
            ..FrfSetup::default()
        };
        assert!(!HeldScrew::new(&held_model, &held).unwrap().crosses_gap);
        assert!(solve_point(&held_model, &held, 100.0, 4).is_ok());
    }
}
