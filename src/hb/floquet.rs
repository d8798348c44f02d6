//! Floquet stability of a periodic solution: the eigenvalues (multipliers) of the monodromy
//! matrix Phi(T), the solution of the variational equation Phi' = J(t) Phi over one period.
//!
//! Two ways, measured against each other in tests/suite/hb_oscillator.rs and tests/suite/hb_prs.rs:
//! - [`product`]: the exponential midpoint rule on the AFT grid, Phi = prod_j exp(J(tau_j) dt)
//!   with dt = T / N, from the sample Jacobians that the last Newton step computed anyway (so
//!   it costs N small matrix exponentials). Second order in dt where J is smooth, first order
//!   across a contact switch (docs/hb.md, A37).
//!   [`product_averaged`] takes the mean of consecutive sample Jacobians over fewer, longer
//!   intervals (the PRS uses 32 intervals, N / 32 samples each: 2 at N = 64).
//! - [`integrated`]: the variational equation integrated with the existing Dormand-Prince
//!   integrator by internal numerical differentiation (the solution and n perturbed copies in
//!   one system, so they share every step and the differences are consistent), the copies
//!   carried as scaled differences so that the error control covers them (A37).
//!
//! The zero modes (the pinned states, A35) have multipliers 1 or, for the bristles, just below;
//! the `neutral` count of them closest to 1 are listed apart so that rounding cannot mark a
//! point unstable (A37).

use super::{AtFrequency, Periodic};
use crate::solver::{dopri5, Control, OdeSystem, Options};
use faer::{c64, Mat};

/// Multipliers above 1 + this count as unstable.
pub const UNSTABLE_MARGIN: f64 = 1e-3;

/// Stability of one periodic solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Stability {
    /// Multipliers of the non-neutral modes, sorted by decreasing modulus.
    pub multipliers: Vec<c64>,
    /// Multipliers of the zero modes, listed apart.
    pub neutral: Vec<c64>,
    /// Largest |multiplier| of the non-neutral modes.
    pub max_multiplier: f64,
    /// Whether every non-neutral multiplier lies inside the unit circle (with
    /// [`UNSTABLE_MARGIN`]).
    pub stable: bool,
}

/// Splits the eigenvalues of a monodromy into the `neutral` ones closest to 1 and the rest.
pub fn classify(mut mults: Vec<c64>, neutral: usize) -> Stability {
    let one = c64::new(1.0, 0.0);
    mults.sort_by(|a, b| (a - one).norm().total_cmp(&(b - one).norm()));
    let rest = mults.split_off(neutral.min(mults.len()));
    let mut rest = rest;
    rest.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let max_multiplier = rest.first().map_or(0.0, |m| m.norm());
    Stability {
        stable: max_multiplier <= 1.0 + UNSTABLE_MARGIN,
        max_multiplier,
        multipliers: rest,
        neutral: mults,
    }
}

/// The stability mark of `s`: `None` where its largest multiplier is not finite (a monodromy
/// that is not finite or whose eigenvalues failed), so that nothing is claimed that was not
/// computed.
pub fn mark(s: &Stability) -> Option<bool> {
    s.max_multiplier.is_finite().then_some(s.stable)
}

/// Eigenvalues of a real square matrix (NaN-filled if the decomposition fails).
fn eigenvalues(phi: &Mat<f64>) -> Vec<c64> {
    phi.eigenvalues()
        .unwrap_or_else(|_| vec![c64::new(f64::NAN, f64::NAN); phi.nrows()])
}

/// exp(a) by scaling and squaring with the degree-12 Taylor polynomial, evaluated by
/// Paterson-Stockmeyer (B^2, B^3, B^4 and two Horner steps in B^4: five products instead of
/// twelve) on B = a / 2^s with |B|_1 <= 1, where the truncation error is below
/// e / 13! = 4.4e-10 (relative).
fn expm(a: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    let norm = (0..n)
        .map(|c| (0..n).map(|r| a[(r, c)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm > 1.0 {
        norm.log2().ceil() as i32
    } else {
        0
    };
    let b = a * faer::Scale(0.5f64.powi(s));
    let b2 = &b * &b;
    let b3 = &b2 * &b;
    let b4 = &b2 * &b2;
    // c_k = 1 / k!.
    let mut c = [1.0f64; 13];
    for k in 1..13 {
        c[k] = c[k - 1] / k as f64;
    }
    let eye = Mat::<f64>::identity(n, n);
    let block = |i: usize| -> Mat<f64> {
        &eye * faer::Scale(c[4 * i])
            + &b * faer::Scale(c[4 * i + 1])
            + &b2 * faer::Scale(c[4 * i + 2])
            + &b3 * faer::Scale(c[4 * i + 3])
    };
    let inner = block(2) + &b4 * faer::Scale(c[12]);
    let mid = block(1) + &b4 * &inner;
    let mut sum = block(0) + &b4 * &mid;
    for _ in 0..s {
        sum = &sum * &sum;
    }
    sum
}

/// Monodromy by the exponential midpoint rule from the sample Jacobians `samples`
/// (`[j * n * n + r * n + c]`, N of them at tau_j = 2 pi j / N) at `omega` (rad/s); the states
/// are scaled by `sys.scale` first (the multipliers do not change, the exponentials' rounding
/// does).
pub fn product_monodromy<S: Periodic + ?Sized>(sys: &S, samples: &[f64], omega: f64) -> Mat<f64> {
    let n = sys.dim();
    let ns = samples.len() / (n * n);
    let dt = std::f64::consts::TAU / (omega * ns as f64);
    let sc: Vec<f64> = (0..n).map(|i| sys.scale(i)).collect();
    let mut phi = Mat::<f64>::identity(n, n);
    for j in 0..ns {
        let jj = &samples[j * n * n..(j + 1) * n * n];
        let a = Mat::<f64>::from_fn(n, n, |r, c| jj[r * n + c] * sc[c] / sc[r] * dt);
        phi = expm(&a) * &phi;
    }
    phi
}

/// Stability from the exponential midpoint rule ([`product_monodromy`]).
pub fn product<S: Periodic + ?Sized>(sys: &S, samples: &[f64], omega: f64) -> Stability {
    classify(
        eigenvalues(&product_monodromy(sys, samples, omega)),
        sys.neutral(),
    )
}

/// Stability from the exponential midpoint rule over N / `group` intervals, each with the mean
/// of its `group` consecutive sample Jacobians (the trapezoid-like mean of J over the interval):
/// `group` times fewer matrix exponentials than [`product`]. On the preloaded branch of
/// `benches/hb.rs` (H = 4, N = 128, 25 points compared) groups of 4 change the largest
/// multiplier against [`product`] by at most 3e-4 except at one point near the resonance
/// (2637 Hz: 0.8130 against 0.8033, where the integrated reference gives 0.8137), and stay
/// within 0.016 of the integrated variational equation, as [`product`] does
/// (`examples/hb_diag.rs`, docs/hb.md).
pub fn product_averaged<S: Periodic + ?Sized>(
    sys: &S,
    samples: &[f64],
    omega: f64,
    group: usize,
) -> Stability {
    let nn = sys.dim() * sys.dim();
    let ns = samples.len() / nn;
    assert!(
        group > 0 && ns.is_multiple_of(group),
        "the group must divide the samples"
    );
    let inv = 1.0 / group as f64;
    let mean: Vec<f64> = (0..ns / group * nn)
        .map(|q| {
            let (i, e) = (q / nn, q % nn);
            (0..group)
                .map(|g| samples[(i * group + g) * nn + e])
                .sum::<f64>()
                * inv
        })
        .collect();
    product(sys, &mean, omega)
}

/// The solution and n perturbed copies, integrated together; each copy is carried as its
/// scaled difference from the solution, w_c = (y_c - y) / eps (eps_i = 1e-7 of state i's
/// scale, w_c = e_c at the start), so that the integrator's error control acts on the
/// differences, i.e. on the variational solution itself, and not only on the copies' states.
///
/// With an exact Jacobian ([`Periodic::exact_jacobian_pattern`]) the differences follow the
/// variational equation itself, w_c' = D^-1 J D w_c (D = diag eps), over the Jacobian's
/// pattern: one right-hand side and one Jacobian per stage instead of n + 1 right-hand sides
/// (issue 27 item 2).
struct Variational<'a, S: ?Sized> {
    base: AtFrequency<'a, S>,
    n: usize,
    eps: Vec<f64>,
    pattern: Option<Vec<(usize, usize)>>,
    /// The Jacobian's buffer, n x n, reused by every stage (no allocation in the RHS).
    jac: std::cell::RefCell<Vec<f64>>,
}

impl<S: Periodic + ?Sized> OdeSystem for Variational<'_, S> {
    fn dim(&self) -> usize {
        self.n * (self.n + 1)
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let (y0, w) = y.split_at(n);
        let (f0, dw) = dy.split_at_mut(n);
        if let Some(pattern) = &self.pattern {
            let mut jac = self.jac.borrow_mut();
            self.base
                .sys
                .rhs_and_jacobian(y0, self.base.omega * t, f0, &mut jac);
            // (D^-1 J D)_il = J_il eps_l / eps_i, over the pattern alone.
            for &(r, l) in pattern {
                jac[r * n + l] *= self.eps[l] / self.eps[r];
            }
            dw.fill(0.0);
            super::sparse_product(pattern, &jac, n, w, 1.0, dw);
            return;
        }
        self.base.rhs(t, y0, f0);
        let mut yp = vec![0.0; n];
        let mut fp = vec![0.0; n];
        for c in 0..n {
            for i in 0..n {
                yp[i] = y0[i] + self.eps[i] * w[c * n + i];
            }
            self.base.rhs(t, &yp, &mut fp);
            for i in 0..n {
                dw[c * n + i] = (fp[i] - f0[i]) / self.eps[i];
            }
        }
    }
}

/// Monodromy by integrating the solution from `y0` (its state at tau = 0) and n copies offset
/// by 1e-7 of each state's scale over one period at `omega` (rad/s), with `opts` (relative
/// tolerance and the model states' absolute tolerances; the copies are carried as scaled
/// differences with absolute tolerance [`VARIATIONAL_ATOL`], A37).
///
/// Carrying the copies as full states (as before) left their differences outside the error
/// control: where a step stage fell inside a contact's 1 nm damping ramp (A7) the copies saw
/// the ramp's slope c zdot / ramp over the whole stage instead of its integral c, an error
/// of that order in the monodromy that no tolerance on the states detects. On the preloaded
/// branch of `benches/hb.rs` that gave a multiplier of 3.03 at 2873.5 Hz between stable
/// neighbours (0.82 with the differences controlled; docs/hb.md).
pub fn integrated_monodromy<S: Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    opts: &Options,
) -> Result<Mat<f64>, crate::solver::SolverError> {
    let n = sys.dim();
    let eps: Vec<f64> = (0..n).map(|i| 1e-7 * sys.scale(i)).collect();
    let var = Variational {
        base: AtFrequency { sys, omega },
        n,
        eps,
        pattern: sys.exact_jacobian_pattern(),
        jac: std::cell::RefCell::new(vec![0.0; n * n]),
    };
    let mut y = vec![0.0; n * (n + 1)];
    y[..n].copy_from_slice(y0);
    for c in 0..n {
        y[n + c * n + c] = 1.0;
    }
    let mut o = opts.clone();
    o.atol = opts
        .atol
        .iter()
        .copied()
        .chain(std::iter::repeat_n(VARIATIONAL_ATOL, n * n))
        .collect();
    o.h_init = None;
    dopri5::integrate(&var, 0.0, &mut y, std::f64::consts::TAU / omega, &o, |_| {
        Control::Continue
    })?;
    // Phi_rc = d y_r(T) / d y_c(0) = w_c,r(T) eps_r / eps_c.
    Ok(Mat::<f64>::from_fn(n, n, |r, c| {
        y[n + c * n + r] * var.eps[r] / var.eps[c]
    }))
}

/// Absolute tolerance of the scaled differences of [`integrated_monodromy`] (their start is
/// 1): the multipliers to about this, relative to the unit perturbation.
pub const VARIATIONAL_ATOL: f64 = 1e-6;

/// Stability from the integrated variational equation ([`integrated_monodromy`]).
pub fn integrated<S: Periodic + ?Sized>(
    sys: &S,
    y0: &[f64],
    omega: f64,
    opts: &Options,
) -> Result<Stability, crate::solver::SolverError> {
    Ok(classify(
        eigenvalues(&integrated_monodromy(sys, y0, omega, opts)?),
        sys.neutral(),
    ))
}
