//! Surrogates of the design objective and of the drag torque, with every coefficient taken from
//! the model itself (docs/optimiser.md, section 3).
//!
//! The design objective is the dynamic compliance 1 / k_band, k_band the mean of the nonlinear
//! model's dynamic stiffness k = F0 / |X1| ([`crate::experiments::stiffness::point`]) over the
//! design band. Its form per branch comes from the contact physics, its coefficients from
//! least-squares fits of that same quantity at a few designs:
//! - preloaded (b = 0): 1/k = c0 + a P^(-1/3) + a2 F_peak^2 P^(-7/3). The first two terms are the
//!   Hertz tangent compliance of a preloaded flank pair (per-thread stiffness 3 K d0^(1/2) with
//!   d0 = (P / (N n K))^(2/3)) in series with the screw; the third is the leading amplitude
//!   correction of the first-harmonic compliance, (F0 / P)^2 times the tangent term.
//! - clearance (P = 0): 1/k = c_e + g b, the gap traverse of the first harmonic (8 b / (pi F0) for
//!   a zero-mean force) in series with the elastic part under the load amplitude.
//!
//! The drag torque at no external load is T0 + tau_P P, both from the model's friction law
//! (LuGre steady force and rolling resistance) with the preload's normal force.

use super::limits::DesignLimits;
use super::Design;
use crate::error::{Error, Result};
use crate::experiments::{default_options, stiffness as st};
use crate::hb::band::BandStart;
use crate::model::drive::Sources;
use crate::model::{state, Model};
use crate::params::Params;
use crate::statics;
use serde::Serialize;

/// Convergence tolerance of the dynamic-stiffness points used by the optimiser: the relative
/// change of the first harmonic between cycles. 1e-5 makes the band compliance reproducible to
/// about 1e-7 (measured), so fits and finite differences are not polluted by cycle noise.
pub const POINT_TOL: f64 = 1e-5;

/// Convergence tolerance of the points whose load cycle crosses a gap or the lift-off (where
/// [`st::linear_start_holds`] fails): the vibro-impact response jitters from cycle to cycle by
/// more than [`POINT_TOL`], so such points would otherwise always run to their cycle bound; the
/// experiments' 1e-3 is used there.
pub const GAP_POINT_TOL: f64 = 1e-3;

/// Points of the 10/3-power mean that defines the life-equivalent load.
const LIFE_QUADRATURE: usize = 3600;

/// Derived quantities of the design load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignLoad {
    /// Mean load F_m (N).
    pub mean: f64,
    /// Amplitude F0 (N).
    pub amplitude: f64,
    /// Peak load |F_m| + F0 (N).
    pub peak: f64,
    /// Life-equivalent load (mean over a cycle of |F_m + F0 sin|^3)^(1/3) (N): the cube mean
    /// of the point-contact load-life exponent p = 3 (A61).
    pub equivalent: f64,
    /// Hertz lift-off preload F_peak / 2^(3/2) (N): with P below it the back flanks unload.
    pub lift_off_preload: f64,
    /// Hertz approach of the softer interface under the peak load, (F_peak / (N n K_min))^(2/3) (m):
    /// the length scale of the clearance fit.
    pub hertz_approach: f64,
    /// Design-band frequencies (Hz), log-spaced.
    pub freqs: Vec<f64>,
}

impl DesignLoad {
    /// The design load of `limits` on the assembly `p`.
    pub fn new(p: &Params, limits: &DesignLimits) -> DesignLoad {
        let (fm, f0) = (limits.mean_load, limits.load_amplitude);
        let peak = fm.abs() + f0;
        let m = LIFE_QUADRATURE;
        let mean_pow = (0..m)
            .map(|j| {
                let th = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / m as f64;
                (fm + f0 * th.sin()).abs().powi(3)
            })
            .sum::<f64>()
            / m as f64;
        let nn = (p.rollers() * p.threads()) as f64;
        DesignLoad {
            mean: fm,
            amplitude: f0,
            peak,
            equivalent: mean_pow.cbrt(),
            lift_off_preload: peak / 2f64.powf(1.5),
            hertz_approach: (peak / (nn * p.k_screw.min(p.k_nut))).powf(2.0 / 3.0),
            freqs: st::log_range(
                limits.band_low,
                limits.band_high,
                limits.band_points as usize,
            ),
        }
    }
}

/// The assembly `base` with the design's clearance and preload (everything else unchanged).
pub fn design_params(base: &Params, design: Design) -> Result<Params> {
    let mut inp = base.inputs.clone();
    inp.clearance = design.clearance;
    inp.preload = design.preload;
    Params::resolve(inp)
}

/// The nonlinear model's dynamic stiffness of one design over the design band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandStiffness {
    /// The design.
    #[serde(flatten)]
    pub design: Design,
    /// Mean of k over the band (N/m).
    pub k_mean: f64,
    /// k at each band frequency (N/m).
    pub k: Vec<f64>,
    /// Whether every point reached its periodic steady state.
    pub converged: bool,
    /// How many of the points harmonic balance solved (the others ran in time).
    #[serde(skip)]
    pub balanced: usize,
}

/// How the band points are solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BandMethod {
    /// Harmonic balance where the load cycle keeps its loaded flanks (`hb::band`), each point
    /// that it cannot solve by a time run; time runs elsewhere. The robust draws' method.
    Balance,
    /// Time runs to the periodic steady state at every point (`experiments::stiffness::point`),
    /// the reference method of the fidelity tests.
    Time,
}

/// Dynamic stiffness of `design` over the band of `load` (machining errors of stream 0).
pub fn band_stiffness(base: &Params, load: &DesignLoad, design: Design) -> Result<BandStiffness> {
    let p = design_params(base, design)?;
    band_stiffness_of(&Model::new(&p, 0), load, design)
}

/// Dynamic stiffness over the band of `load` of an already built `model` of `design` (any
/// machining errors): the one definition of the band stiffness, used by the optimiser and by
/// the tolerance Monte Carlo (`crate::robust`). A single model's band runs in time: its
/// harmonic-balance start (the harmonic count's doubling test with full Newton at each count)
/// costs more than the time runs' chord steps on one model (measured: the default report's
/// optimiser 5.1 s with it, 1.8 s without, docs/performance.md); harmonic balance pays where
/// many draws share one start ([`band_stiffness_from`]).
pub fn band_stiffness_of(
    model: &Model,
    load: &DesignLoad,
    design: Design,
) -> Result<BandStiffness> {
    band_stiffness_from(model, load, design, None)
}

/// The harmonic-balance start of the band of `load` on the reference `model`
/// (`hb::band::BandStart`): `None` where the load cycle changes its loaded flanks.
pub fn band_start(model: &Model, load: &DesignLoad) -> Result<Option<BandStart>> {
    BandStart::new(model, load.mean, load.amplitude, &load.freqs)
}

/// The starts of a design's band points on a reference model of the design (its error-free
/// assembly), shared by every draw: the harmonic-balance start where the load cycle keeps its
/// loaded flanks, and otherwise the reference's own time runs' final states where those runs
/// needed more than their minimum cycles (docs/model.md A68).
#[derive(Debug)]
pub struct BandStarts {
    /// The harmonic-balance start ([`band_start`]), `None` where the load cycle changes its
    /// loaded flanks.
    pub balance: Option<BandStart>,
    /// Per band frequency, the state (at forcing phase 0) from which a draw's time run starts
    /// instead of the static equilibrium ([`time_starts`]); empty with a balance start.
    pub time: Vec<Option<Vec<f64>>>,
}

impl BandStarts {
    /// The starts of the band of `load` on the reference `model`: [`band_start`], and
    /// [`time_starts`] where it has none.
    pub fn new(model: &Model, load: &DesignLoad) -> BandStarts {
        let balance = band_start(model, load).unwrap_or(None);
        let time = if balance.is_none() {
            time_starts(model, load)
        } else {
            Vec::new()
        };
        BandStarts { balance, time }
    }
}

/// Per band frequency of `load`, the final state of the reference `model`'s own time run (the
/// band's setup, from the static equilibrium) where that run converged after more than its
/// minimum cycles; `None` where it converged at once (a draw's run from the equilibrium then
/// converges as fast, and its numbers stay those of a run from rest), did not converge, or
/// failed. A draw's run started there carries only its own errors' share of the transient:
/// measured on issue 27's 16 mm screw (`cargo run --release --example gap_band_timing -- own
/// examples/configs/clearance_16mm.toml`), 29 -> 8, 68 -> 26 and 44 -> 24 cycles at 50, 88.9
/// and 158.1 Hz, k within 4.1e-5 of the runs from rest (the time points' own tolerance is 1e-3).
pub fn time_starts(model: &Model, load: &DesignLoad) -> Vec<Option<Vec<f64>>> {
    let Ok((setup, opts)) = time_setup(model, load) else {
        return vec![None; load.freqs.len()];
    };
    load.freqs
        .iter()
        .map(|&f| match st::point_from(model, f, &setup, &opts, None) {
            Ok((pt, y)) if pt.converged && pt.cycles > setup.min_cycles => Some(y),
            _ => None,
        })
        .collect()
}

/// [`band_stiffness_of`] with the points started from `start` (solved on a reference model of
/// the same design, for example its error-free assembly, [`BandStarts`]; `None` runs every
/// point in time from the static equilibrium).
pub fn band_stiffness_from(
    model: &Model,
    load: &DesignLoad,
    design: Design,
    start: Option<&BandStarts>,
) -> Result<BandStiffness> {
    let balance = start.and_then(|s| s.balance.as_ref());
    let held = match balance {
        Some(_) => Some(crate::hb::band::held(model, load.mean, load.amplitude)?),
        None => None,
    };
    let mut k = Vec::with_capacity(load.freqs.len());
    let mut balanced = 0;
    let mut time = None;
    let mut converged = true;
    for (i, &f) in load.freqs.iter().enumerate() {
        if let Some(kb) = balance.zip(held.as_ref()).and_then(|(s, h)| s.k_at(h, i)) {
            balanced += 1;
            k.push(kb);
            continue;
        }
        if time.is_none() {
            time = Some(time_setup(model, load)?);
        }
        let (setup, opts) = time.as_ref().expect("set");
        let warm = start.and_then(|s| s.time.get(i)).and_then(Option::as_deref);
        let (pt, _) = st::point_from(model, f, setup, opts, warm)?;
        converged &= pt.converged;
        k.push(pt.k);
    }
    Ok(BandStiffness {
        design,
        k_mean: k.iter().sum::<f64>() / k.len() as f64,
        k,
        converged,
        balanced,
    })
}

/// The time runs' setup and integrator options of `load`'s band points on `model` (its physics
/// bounds set): points whose cycle crosses a gap use [`GAP_POINT_TOL`], the others
/// [`POINT_TOL`].
pub fn time_setup(
    model: &Model,
    load: &DesignLoad,
) -> Result<(st::StiffnessSetup, crate::solver::Options)> {
    let setup = st::StiffnessSetup {
        amplitude_n: load.amplitude,
        mean_n: load.mean,
        tol: POINT_TOL,
        ..Default::default()
    };
    let setup = st::StiffnessSetup {
        tol: if st::linear_start_holds(model, &setup) {
            POINT_TOL
        } else {
            GAP_POINT_TOL
        },
        ..st::with_physics_bounds(model, &setup)?
    };
    Ok((setup, default_options(model)))
}

/// [`band_stiffness`] of many designs in parallel; the result keeps the input order.
pub fn band_stiffness_many(
    base: &Params,
    load: &DesignLoad,
    designs: &[Design],
) -> Result<Vec<BandStiffness>> {
    use rayon::prelude::*;
    designs
        .par_iter()
        .map(|&d| band_stiffness(base, load, d))
        .collect()
}

/// One term a P^(-exponent) of the preload surrogate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerTerm {
    /// Coefficient a (m/N times N^exponent).
    pub coefficient: f64,
    /// Exponent p of P^(-p).
    pub exponent: f64,
}

/// A fitted sample: design variable and the model's band compliance there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Preload (N) or clearance (m).
    pub x: f64,
    /// 1 / k_band (m/N).
    pub compliance: f64,
    /// Surrogate at x (m/N).
    pub fitted: f64,
}

/// Preloaded-branch surrogate 1/k = c0 + sum a_i P^(-p_i).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PreloadSurrogate {
    /// Constant part c0 (m/N): screw compression and torsion (plus the in-band inertia effect).
    pub c0: f64,
    /// The power terms, every coefficient positive.
    pub terms: Vec<PowerTerm>,
    /// The fit samples.
    pub samples: Vec<Sample>,
    /// Largest relative fit residual over the samples.
    pub max_fit_error: f64,
}

impl PreloadSurrogate {
    /// Surrogate compliance at preload `p` (N) (m/N).
    pub fn compliance(&self, p: f64) -> f64 {
        self.c0
            + self
                .terms
                .iter()
                .map(|t| t.coefficient * p.powf(-t.exponent))
                .sum::<f64>()
    }
}

/// Clearance-branch surrogate 1/k = c_e + g b.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClearanceSurrogate {
    /// Elastic compliance under the load amplitude (m/N).
    pub c_e: f64,
    /// Gap compliance per metre of clearance (1/N).
    pub g: f64,
    /// The zero-mean gap law 8 / (pi F0) (1/N), for comparison; the fitted g is used.
    pub g_gap_law: f64,
    /// Whether the load cycle crosses zero, so that clearance costs stiffness at all. When it
    /// does not (|F_m| >= F0) the fitted g is replaced by a tie-break favouring the least
    /// lost motion.
    pub gap_crossed: bool,
    /// The fit samples.
    pub samples: Vec<Sample>,
    /// Largest relative fit residual over the samples.
    pub max_fit_error: f64,
}

impl ClearanceSurrogate {
    /// Surrogate compliance at clearance `b` (m) (m/N).
    pub fn compliance(&self, b: f64) -> f64 {
        self.c_e + self.g * b
    }
}

/// Drag torque at no external load, T(P) = T0 + tau_P P, rated at one screw speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DragLaw {
    /// Drag torque with no preload and no load (N m): the LuGre force floor and viscous term.
    pub t0: f64,
    /// Drag torque per newton of preload (N m/N).
    pub tau_p: f64,
    /// Screw speed (rad/s).
    pub speed: f64,
}

impl DragLaw {
    /// The model's friction law at screw speed `omega` (rad/s). A preload P loads both flank
    /// sets of each interface with P, so the interface's normal force is 2 P / (sin alpha cos
    /// lambda_j); per roller a 1/N share. The LuGre steady force sqrt(F_n^2 + floor^2) mu(v) +
    /// k2 v lies below F_n mu + floor mu + k2 v, so T0 + tau_P P is an upper bound of the
    /// model's drag, exact at P = 0 and never more than N floor mu s L/2pi above it (7e-4 N m
    /// with the defaults, against a 2 N m budget).
    pub fn from_model(model: &Model, omega: f64) -> DragLaw {
        let Some(f) = model.friction.as_ref() else {
            return DragLaw {
                t0: 0.0,
                tau_p: 0.0,
                speed: omega,
            };
        };
        let nr = model.rollers as f64;
        let v = f.sliding_per_rad * omega;
        let mu = f.lugre.stribeck(v);
        let sgn = crate::friction::rolling::regularised_sign(omega, f.omega_sign);
        let t0 = nr * f.lugre.steady_force(v, 0.0) * f.sliding_per_rad;
        let tau_p = 2.0
            * model.normal_per_axial_screw
            * (mu * v.signum() * f.sliding_per_rad + f.mu_r * sgn * f.lever_screw)
            + 2.0 * model.normal_per_axial_nut * f.mu_r * sgn * f.lever_nut;
        DragLaw {
            t0,
            tau_p,
            speed: omega,
        }
    }

    /// Drag torque at preload `p` (N) (N m).
    pub fn torque(&self, p: f64) -> f64 {
        self.t0 + self.tau_p * p
    }
}

/// The model's friction torque on the screw (N m) in steady running at screw speed `omega`
/// (rad/s) under axial load `load_n` (N): the static load distribution, every body moving with
/// the kinematic velocities (no contact rates), every bristle at its steady deflection. The
/// bristle rate is affine in the bristle deflection, so two evaluations of the model's
/// right-hand side give the steady deflection exactly; a third gives the torque.
pub fn running_friction_torque(model: &Model, load_n: f64, omega: f64) -> Result<f64> {
    if model.friction.is_none() {
        return Ok(0.0);
    }
    let eq = statics::solve(model, load_n, 0.0)?;
    let mut y = eq.y.clone();
    let v = model.lead_per_rad * omega;
    y[state::P_S] = model.rotation.j_eq * omega;
    y[state::P_N] = model.axial.m_n * v;
    for k in 0..model.rollers {
        y[state::p_r(k)] = model.m_r * v;
        y[state::beta(k)] = 0.0;
    }
    let src = Sources {
        omega_in: omega,
        theta_in: eq.theta_in,
        force: load_n,
    };
    let n = model.dim();
    let (mut d0, mut d1) = (vec![0.0; n], vec![0.0; n]);
    model.derivatives(&y, &src, &mut d0);
    let h = 1e-4;
    let mut y1 = y.clone();
    for k in 0..model.rollers {
        y1[state::beta(k)] = h;
    }
    model.derivatives(&y1, &src, &mut d1);
    for k in 0..model.rollers {
        let i = state::beta(k);
        let slope = (d1[i] - d0[i]) / h;
        if slope == 0.0 || !slope.is_finite() {
            return Err(Error::bad(
                "optimise",
                "no sliding at the screw-roller contact: drag torque undefined",
            ));
        }
        y[i] = -d0[i] / slope;
    }
    Ok(model.derivatives(&y, &src, &mut d0).friction_torque)
}

/// Least squares min |A x - y| (columns scaled to unit norm first) by SVD.
fn least_squares(cols: &[Vec<f64>], y: &[f64]) -> Option<Vec<f64>> {
    let (m, n) = (y.len(), cols.len());
    let norms: Vec<f64> = cols
        .iter()
        .map(|c| c.iter().map(|v| v * v).sum::<f64>().sqrt())
        .collect();
    if norms.iter().any(|&s| s == 0.0 || !s.is_finite()) {
        return None;
    }
    let a = nalgebra::DMatrix::from_fn(m, n, |i, j| cols[j][i] / norms[j]);
    let b = nalgebra::DVector::from_column_slice(y);
    let x = a.svd(true, true).solve(&b, 1e-14).ok()?;
    Some((0..n).map(|j| x[j] / norms[j]).collect())
}

/// The fit samples: design variable, measured compliance and the surrogate `fitted` there.
fn samples(x: &[f64], compliance: &[f64], fitted: impl Fn(f64) -> f64) -> Vec<Sample> {
    x.iter()
        .zip(compliance)
        .map(|(&x, &c)| Sample {
            x,
            compliance: c,
            fitted: fitted(x),
        })
        .collect()
}

fn max_rel(samples: &[Sample]) -> f64 {
    samples
        .iter()
        .map(|s| (s.fitted / s.compliance - 1.0).abs())
        .fold(0.0, f64::max)
}

/// Why [`fit_preload`] fails: the reason of its `optimise` error.
pub const NO_PRELOAD_SURROGATE: &str =
    "the band compliance does not fall with preload as the Hertz law says: no preload surrogate";

/// Fits the preload surrogate to band compliances at preloads `p` (N): first with the amplitude
/// term, then, if a fitted power coefficient is not positive, with the Hertz term alone.
pub fn fit_preload(p: &[f64], compliance: &[f64], peak: f64) -> Result<PreloadSurrogate> {
    // Each term: exponent and the column scale (the amplitude term is a2 F_peak^2 P^(-7/3)).
    let forms: [&[(f64, f64)]; 2] = [
        &[(1.0 / 3.0, 1.0), (7.0 / 3.0, peak * peak)],
        &[(1.0 / 3.0, 1.0)],
    ];
    for form in forms {
        let mut cols = vec![vec![1.0; p.len()]];
        cols.extend(
            form.iter()
                .map(|&(e, k)| p.iter().map(|&x| k * x.powf(-e)).collect()),
        );
        let Some(c) = least_squares(&cols, compliance) else {
            continue;
        };
        if c[1..].iter().any(|&v| v <= 0.0) {
            continue;
        }
        let terms = form
            .iter()
            .zip(&c[1..])
            .map(|(&(e, k), &v)| PowerTerm {
                coefficient: v * k,
                exponent: e,
            })
            .collect();
        let mut s = PreloadSurrogate {
            c0: c[0],
            terms,
            samples: Vec::new(),
            max_fit_error: 0.0,
        };
        s.samples = samples(p, compliance, |x| s.compliance(x));
        s.max_fit_error = max_rel(&s.samples);
        return Ok(s);
    }
    Err(Error::bad("optimise", NO_PRELOAD_SURROGATE))
}

/// Fits the clearance surrogate to band compliances at clearances `b` (m).
pub fn fit_clearance(
    b: &[f64],
    compliance: &[f64],
    load: &DesignLoad,
) -> Result<ClearanceSurrogate> {
    let cols = vec![vec![1.0; b.len()], b.to_vec()];
    let c = least_squares(&cols, compliance)
        .ok_or_else(|| Error::bad("optimise", "clearance surrogate fit failed"))?;
    let gap_crossed = load.mean.abs() < load.amplitude;
    let mut s = ClearanceSurrogate {
        c_e: c[0],
        g: c[1],
        g_gap_law: 8.0 / (std::f64::consts::PI * load.amplitude),
        gap_crossed,
        samples: Vec::new(),
        max_fit_error: 0.0,
    };
    s.samples = samples(b, compliance, |x| s.compliance(x));
    s.max_fit_error = max_rel(&s.samples);
    if !gap_crossed || s.g <= 0.0 {
        // The clearance is never traversed: stiffness does not depend on it. A slope of 1e-6
        // of c_e per Hertz approach keeps the problem bounded and picks the least lost motion.
        s.g = 1e-6 * s.c_e / load.hertz_approach;
    }
    Ok(s)
}

/// Everything the conic problems need, fitted from the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Surrogates {
    /// The design load.
    pub load: DesignLoad,
    /// Preloaded-branch surrogate.
    pub preloaded: PreloadSurrogate,
    /// Clearance-branch surrogate.
    pub clearance: ClearanceSurrogate,
    /// Drag-torque law.
    pub drag: DragLaw,
    /// Screw compliance 1/K2 + (L/2pi)^2 / K1 of the model (m/N), to compare with c0.
    pub screw_compliance: f64,
    /// N n max(K_S, K_N) (N/m^1.5): a preload P keeps interference d0 = (P / this)^(2/3) at the
    /// stiffer interface.
    pub preload_per_approach: f64,
    /// The per-thread machining-error standard deviation S_d (m): the floors of the clearance
    /// and of the preload's interference (docs/model.md A67; the component model's per-roller
    /// errors are judged by the robust design's draws).
    pub sd: f64,
}

/// Fits every surrogate for `base` under `limits`. The sample designs depend on the design
/// load and the assembly only (never on the limits), so limits can be varied against fixed
/// coefficients: preloads P_lift 2^(j/2), j = 0..4, clearances delta 2^(j-2), j = 0..3, with
/// P_lift the lift-off preload and delta the Hertz approach under the peak load.
pub fn fit(base: &Params, limits: &DesignLimits) -> Result<Surrogates> {
    let load = DesignLoad::new(base, limits);
    let pre: Vec<f64> = (0..5)
        .map(|j| load.lift_off_preload * 2f64.powf(j as f64 / 2.0))
        .collect();
    let clr: Vec<f64> = (0..4)
        .map(|j| load.hertz_approach * 2f64.powi(j - 2))
        .collect();
    let designs: Vec<Design> = pre
        .iter()
        .map(|&p| Design::preloaded(p))
        .chain(clr.iter().map(|&b| Design::clearance(b)))
        .collect();
    let ks = band_stiffness_many(base, &load, &designs)?;
    let comp: Vec<f64> = ks.iter().map(|k| 1.0 / k.k_mean).collect();
    let preloaded = fit_preload(&pre, &comp[..pre.len()], load.peak)?;
    let clearance = fit_clearance(&clr, &comp[pre.len()..], &load)?;
    let model = Model::new(base, 0);
    let lpr = model.lead_per_rad;
    Ok(Surrogates {
        preloaded,
        clearance,
        drag: DragLaw::from_model(&model, limits.speed),
        screw_compliance: 1.0 / model.axial.k2 + lpr * lpr / model.rotation.k1,
        preload_per_approach: (base.rollers() * base.threads()) as f64
            * base.k_screw.max(base.k_nut),
        sd: base.inputs.sd,
        load,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preload_fit_recovers_exact_law() {
        let p: Vec<f64> = (0..5).map(|j| 1000.0 * 2f64.powf(j as f64 / 2.0)).collect();
        let c: Vec<f64> = p
            .iter()
            .map(|&x| 5e-9 + 2e-8 * x.powf(-1.0 / 3.0) + 3e-9 * 4e6 * x.powf(-7.0 / 3.0))
            .collect();
        let s = fit_preload(&p, &c, 2000.0).unwrap();
        assert!((s.c0 / 5e-9 - 1.0).abs() < 1e-8, "{s:?}");
        assert!((s.terms[0].coefficient / 2e-8 - 1.0).abs() < 1e-8);
        assert!((s.terms[1].coefficient / 1.2e-2 - 1.0).abs() < 1e-8);
        assert!(s.max_fit_error < 1e-10);
    }

    #[test]
    fn life_equivalent_load_of_a_sine() {
        let lim = DesignLimits {
            mean_load: 0.0,
            load_amplitude: 1000.0,
            ..Default::default()
        };
        let l = DesignLoad::new(&Params::default_set(), &lim);
        // mean |sin|^3 over a period = (1/pi) int_0^pi sin^3 = 4 / (3 pi).
        let expect = (4.0 / (3.0 * std::f64::consts::PI)).cbrt() * 1000.0;
        assert!(
            (l.equivalent / expect - 1.0).abs() < 1e-6,
            "{} {}",
            l.equivalent,
            expect
        );
    }
}
