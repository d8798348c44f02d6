//! Band points of a held load cycle by harmonic balance (issue 27 item 1, docs/hb.md section
//! "Band points", docs/model.md A59).
//!
//! Where the load cycle never changes the set of loaded flanks
//! ([`crate::experiments::stiffness::linear_start_holds`]: every flank of a preload stays loaded,
//! or the load never reverses past a clearance), the periodic response is smooth and its Fourier
//! series converges fast, so harmonic balance gives the first-harmonic stiffness
//! k = F0 / |X1| of the time runs (`experiments::stiffness::point`) at a small fraction of their
//! cost: those runs are held to the explicit integrator's stability limit of the 36-42 kHz
//! roller modes for every cycle of their transient.
//!
//! A [`BandStart`] is solved once per design on a reference model (the error-free assembly, or
//! the model itself): at each band frequency a full Newton solution with the harmonic count
//! chosen by its own doubling test ([`BAND_H_TOL`]) and the LU factors of its Jacobian. Each
//! machining-error draw of that design then starts from that solution, its means moved by the
//! difference of the two static equilibria, and iterates with the reference Jacobian (chord
//! Newton, [`chord`]); a draw whose chord iteration stalls gets a full Newton from the same
//! start, and one where that fails too returns `None`, for the caller's time run.

use super::aft::{self, Grid};
use super::continuation::{self, Settings};
use super::prs::{FrfSetup, HeldScrew};
use crate::error::Result;
use crate::experiments::stiffness::{linear_start_holds, StiffnessSetup};
use crate::model::Model;
use faer::linalg::solvers::Solve;
use faer::Mat;
use std::f64::consts::TAU;

/// Largest relative change of k = F0 / |X1| when the harmonic count doubles that lets the band
/// points use the smaller count. Ten times below the 1e-4 agreement with the time runs that the
/// fidelity tests ask for.
pub const BAND_H_TOL: f64 = 1e-5;

/// Harmonic count the doubling test starts from.
pub const BAND_H_START: usize = 4;

/// Largest harmonic count tried: above it a point is left to the time run.
pub const BAND_H_MAX: usize = 16;

/// Newton tolerance on the scaled unknowns of a band point (continuation `Settings::tol`).
/// Held contacts switch nothing during the cycle, so the AFT residual has no floor from a
/// switching law (A36) and Newton reaches 1e-9 in a few iterations.
pub const BAND_TOL: f64 = 1e-9;

/// Chord iterations at most before a draw falls back to a full Newton.
pub const CHORD_MAX_ITER: usize = 30;

/// Samples per period of the output quantities of a band point (as `prs::OUTPUT_SAMPLES`).
const OUTPUT_SAMPLES: usize = 512;

/// The samples per period of harmonic count `h`, for the Jacobian and the residual alike: the
/// power of two at least 8 (2H + 1) and at least 64. A held cycle switches no contact law, so
/// the residual needs no oversampling (A36 is about a switch inside one sample interval).
pub fn samples_for(h: usize) -> usize {
    (8 * (2 * h + 1)).max(64).next_power_of_two()
}

/// The converged solution of one band frequency on the reference model.
#[derive(Debug)]
pub struct StartPoint {
    /// Frequency (Hz).
    pub f_hz: f64,
    /// The grid of the chosen harmonic count.
    pub grid: Grid,
    /// The output grid of the same harmonic count (its trig tables planned once for every draw).
    out: Grid,
    /// The Fourier coefficients of the solution (`aft` layout).
    pub y: Vec<f64>,
    /// The relative change of k when H doubled.
    pub h_change: f64,
    /// LU factors of the residual's Jacobian at the solution.
    lu: faer::linalg::solvers::PartialPivLu<f64>,
}

/// The harmonic-balance start of one design's band: the reference model's static equilibrium
/// and, per band frequency, its solution or `None` where harmonic balance did not converge in
/// H (those points run in time).
#[derive(Debug)]
pub struct BandStart {
    /// Static equilibrium of the reference model under the mean load.
    pub equilibrium: Vec<f64>,
    /// Per band frequency, in order.
    pub points: Vec<Option<StartPoint>>,
}

/// The frf setup of a band load (mean and amplitude; nothing else is read).
fn frf_setup(mean_n: f64, amplitude_n: f64) -> FrfSetup {
    FrfSetup {
        mean_n,
        amplitude_n,
        ..FrfSetup::default()
    }
}

/// Whether harmonic balance serves the band of `model` under F_m = `mean_n`, F0 =
/// `amplitude_n`: the load cycle keeps its set of loaded flanks, or it crosses the lift-off of
/// a preload without a clearance (the flanks unload and reload smoothly, no impact: the
/// harmonic count's own test decides, with [`CROSSING_H_TOL`]).
pub fn applies(model: &Model, mean_n: f64, amplitude_n: f64) -> bool {
    held_cycle(model, mean_n, amplitude_n) || crosses_lift_off(model, mean_n, amplitude_n)
}

/// Whether the cycle keeps its loaded flanks ([`linear_start_holds`]).
fn held_cycle(model: &Model, mean_n: f64, amplitude_n: f64) -> bool {
    let st = StiffnessSetup {
        mean_n,
        amplitude_n,
        ..StiffnessSetup::default()
    };
    linear_start_holds(model, &st)
}

/// Whether the cycle crosses the lift-off of a preload with no clearance.
fn crosses_lift_off(model: &Model, mean_n: f64, amplitude_n: f64) -> bool {
    let inp = &model.params.inputs;
    inp.clearance == 0.0 && inp.preload > 0.0 && !held_cycle(model, mean_n, amplitude_n)
}

/// The doubling test's tolerance across a lift-off: the flanks' unloading makes the Fourier
/// series converge algebraically, and the time runs there hold their first harmonic to 1e-3 a
/// cycle (`surrogate::GAP_POINT_TOL`); ten times tighter than that.
pub const CROSSING_H_TOL: f64 = 1e-4;

/// Newton tolerance of the band points across a lift-off: the frf's own (`prs::TOL`), since a
/// flank unloading between residual samples leaves the AFT residual a floor (A36).
pub const CROSSING_TOL: f64 = super::prs::TOL;

/// Newton settings of the band points of `sys`.
fn settings(sys: &HeldScrew) -> Settings {
    Settings {
        tol: tol_of(sys),
        max_iter: 25,
        ..Settings::default()
    }
}

/// [`BAND_TOL`], or [`CROSSING_TOL`] across a lift-off.
fn tol_of(sys: &HeldScrew) -> f64 {
    if crosses_lift_off(sys.model, sys.mean_n, sys.amplitude_n) {
        CROSSING_TOL
    } else {
        BAND_TOL
    }
}

/// k = F0 / |X1| of coefficients `y` on `grid`, x the deformation, by the frf's own outputs
/// (`prs::outputs`) on the output grid `out` of the same harmonic count.
fn k_of(sys: &HeldScrew, y: &[f64], grid: &Grid, out: &Grid) -> f64 {
    super::prs::outputs(sys, y, grid.harmonics, out).k
}

/// The output grid of harmonic count `h` ([`OUTPUT_SAMPLES`] phases).
fn output_grid(h: usize) -> Grid {
    Grid::new(h, OUTPUT_SAMPLES.max(4 * h + 1))
}

/// One band frequency on the reference system: Newton at H = 4, 8, ... until doubling H changes
/// k by at most [`BAND_H_TOL`]; `None` when no H up to [`BAND_H_MAX`] passes (or Newton fails).
/// Each count is solved by a chord iteration with the Jacobian of its start (the linear
/// response, or the smaller count's solution), a full Newton where that stalls; the kept count's
/// Jacobian is then factored once more at its solution for the draws.
fn start_point(sys: &HeldScrew, f_hz: f64) -> Option<StartPoint> {
    let crossing = crosses_lift_off(sys.model, sys.mean_n, sys.amplitude_n);
    let (h_tol, h_max) = if crossing {
        (CROSSING_H_TOL, 2 * BAND_H_MAX)
    } else {
        (BAND_H_TOL, BAND_H_MAX)
    };
    let n = sys.model.dim();
    let omega = TAU * f_hz;
    let set = settings(sys);
    let solve = |h: usize, guess: Option<&[f64]>| -> Option<(Grid, Vec<f64>, f64)> {
        let grid = Grid::new(h, samples_for(h));
        let y0 = match guess {
            Some(g) => grid.resize(g, n),
            None => super::prs::linear_response(sys, &grid, f_hz),
        };
        let lu0 = aft::linearise(sys, &grid, &y0, omega).j.partial_piv_lu();
        let y = chord(sys, &grid, &lu0, &y0, omega).or_else(|| {
            continuation::solve_fixed(sys, &grid, &y0, omega, &set)
                .ok()
                .map(|(y, _)| y)
        })?;
        let k = k_of(sys, &y, &grid, &output_grid(h));
        k.is_finite().then_some((grid, y, k))
    };
    let mut h = BAND_H_START;
    let mut cur = solve(h, None)?;
    while 2 * h <= h_max {
        let next = solve(2 * h, Some(&cur.1))?;
        let change = ((next.2 - cur.2) / next.2).abs();
        if change <= h_tol {
            let (grid, y, _) = cur;
            let lu = aft::linearise(sys, &grid, &y, omega).j.partial_piv_lu();
            return Some(StartPoint {
                f_hz,
                out: output_grid(grid.harmonics),
                grid,
                y,
                h_change: change,
                lu,
            });
        }
        h *= 2;
        cur = next;
    }
    None
}

impl BandStart {
    /// The start of the band `freqs` (Hz) of the reference `model` under F_m = `mean_n`, F0 =
    /// `amplitude_n`; `Ok(None)` where harmonic balance does not apply ([`applies`]). The
    /// frequencies are solved in parallel, in order.
    pub fn new(
        model: &Model,
        mean_n: f64,
        amplitude_n: f64,
        freqs: &[f64],
    ) -> Result<Option<BandStart>> {
        use rayon::prelude::*;
        if !applies(model, mean_n, amplitude_n) {
            return Ok(None);
        }
        let sys = HeldScrew::new(model, &frf_setup(mean_n, amplitude_n))?;
        let points = freqs.par_iter().map(|&f| start_point(&sys, f)).collect();
        Ok(Some(BandStart {
            equilibrium: sys.equilibrium.clone(),
            points,
        }))
    }

    /// k = F0 / |X1| (N/m) of `model` (a draw of the same design) at band frequency `i`, by chord
    /// Newton from the reference solution ([`chord`]); `None` where this start has no solution
    /// there or neither the chord iteration nor a full Newton converges (the caller runs the
    /// point in time). `sys` is the draw's held screw ([`held`]).
    pub fn k_at(&self, sys: &HeldScrew, i: usize) -> Option<f64> {
        let sp = self.points.get(i)?.as_ref()?;
        let n = sys.model.dim();
        let mut y0 = sp.y.clone();
        for (j, y) in y0[..n].iter_mut().enumerate() {
            *y += sys.equilibrium[j] - self.equilibrium[j];
        }
        let omega = TAU * sp.f_hz;
        let y = chord(sys, &sp.grid, &sp.lu, &y0, omega).or_else(|| {
            continuation::solve_fixed(sys, &sp.grid, &y0, omega, &settings(sys))
                .ok()
                .map(|(y, _)| y)
        })?;
        let k = k_of(sys, &y, &sp.grid, &sp.out);
        k.is_finite().then_some(k)
    }
}

/// The held screw of a draw's `model` under the band load (its static equilibrium solved).
pub fn held(model: &Model, mean_n: f64, amplitude_n: f64) -> Result<HeldScrew<'_>> {
    HeldScrew::new(model, &frf_setup(mean_n, amplitude_n))
}

/// Chord Newton with the fixed factors `lu`: y <- y - J0^-1 R(y) from `y0` until the scaled step
/// is below [`BAND_TOL`] ([`CROSSING_TOL`] across a lift-off) with a residual below 1e3 times it (the tests of
/// `continuation::solve_fixed`); `None` when it stops contracting (a step not below 0.9 times
/// the previous one after the third) or runs out of iterations.
pub fn chord(
    sys: &HeldScrew,
    grid: &Grid,
    lu: &faer::linalg::solvers::PartialPivLu<f64>,
    y0: &[f64],
    omega: f64,
) -> Option<Vec<f64>> {
    let n = sys.model.dim();
    let tol = tol_of(sys);
    let sc = continuation::state_scales(sys, y0);
    let mut y = y0.to_vec();
    let m = y.len();
    let mut prev = f64::INFINITY;
    for it in 1..=CHORD_MAX_ITER {
        let r = aft::residual(sys, grid, &y, omega);
        let rn = (0..m)
            .map(|q| (r[q] / (omega * sc[q % n])).abs())
            .fold(0.0, f64::max);
        let rhs = Mat::<f64>::from_fn(m, 1, |q, _| -r[q]);
        let dy = lu.solve(&rhs);
        let mut step = 0.0f64;
        for q in 0..m {
            y[q] += dy[(q, 0)];
            step = step.max((dy[(q, 0)] / sc[q % n]).abs());
        }
        if !step.is_finite() {
            return None;
        }
        if step < tol && rn < 1e3 * tol {
            return Some(y);
        }
        if it > 3 && step > 0.9 * prev {
            return None;
        }
        prev = step;
    }
    None
}
