//! The linear model's one-period map, used to jump a periodically forced time run to its
//! periodic steady state instead of waiting for the free ringing to decay (docs/model.md A33).
//!
//! Over one forcing period T the linear model x' = A x + B u(t) maps a start state x0 to
//! x(T) = Phi x0 + c with the monodromy Phi = exp(A T). Its periodic solution x* = Phi x* + c
//! follows from any start in one step, x* = x0 + (I - Phi)^-1 (x(T) - x0). For the nonlinear
//! model the same step with the linear Phi is a chord (Newton-Picard) iteration on the cycle
//! map: it removes the part of the transient that the linear model describes, and the
//! remainder contracts at the rate of the nonlinearity rather than at exp(-zeta w T) per cycle.
//!
//! In the eigenbasis A = V diag(lambda) V^-1 the step is V diag(g) V^-1 with
//! g = 1 / (1 - exp(lambda T)). The zero modes (bristle invariants and the motor angle of a held
//! screw, |lambda| below [`super::modes::ZERO_TOL_REL`] of the largest) have multiplier 1 and
//! no periodic correction: their g is 0, so the step leaves them where the time run put them.

use super::jacobian::Linearisation;
use super::modes::ZERO_TOL_REL;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// The periodic-steady-state step (I - Phi)^-1 of the linear model over one period, restricted
/// to the non-zero modes.
#[derive(Debug, Clone)]
pub struct CycleStep {
    /// Real n x n matrix of the step over the model's states (the motor angle, the
    /// linearisation's last state, dropped: a held screw never moves it).
    step: Mat<f64>,
    /// Largest |exp(lambda T)| over the non-zero modes: how much of the slowest free transient
    /// one period leaves.
    pub slowest_multiplier: f64,
}

impl CycleStep {
    /// The step of `lin` for the forcing period `period_s` (s).
    pub fn new(lin: &Linearisation, period_s: f64) -> Result<CycleStep> {
        let evd = lin
            .a
            .eigen()
            .map_err(|e| Error::Statics(format!("eigen-decomposition failed: {e:?}")))?;
        let lams: Vec<c64> = evd.S().column_vector().iter().copied().collect();
        let v = evd.U().to_owned();
        let n1 = lams.len();
        let max_abs = lams.iter().map(|l| l.norm()).fold(0.0, f64::max);
        // W = V^-1 by an LU solve of V W = I.
        let w = v.partial_piv_lu().solve(Mat::<c64>::identity(n1, n1));
        let g: Vec<c64> = lams
            .iter()
            .map(|l| {
                if l.norm() <= ZERO_TOL_REL * max_abs {
                    c64::new(0.0, 0.0)
                } else {
                    let mu = (l * period_s).exp();
                    c64::new(1.0, 0.0) / (c64::new(1.0, 0.0) - mu)
                }
            })
            .collect();
        let slowest_multiplier = lams
            .iter()
            .filter(|l| l.norm() > ZERO_TOL_REL * max_abs)
            .map(|l| (l.re * period_s).exp())
            .fold(0.0, f64::max);
        let n = n1 - 1;
        let step = Mat::<f64>::from_fn(n, n, |i, j| {
            (0..n1)
                .map(|k| v[(i, k)] * g[k] * w[(k, j)])
                .sum::<c64>()
                .re
        });
        if step
            .col_iter()
            .flat_map(|c| c.iter())
            .any(|x| !x.is_finite())
        {
            return Err(Error::Statics(
                "the one-period map of the linear model is singular".into(),
            ));
        }
        Ok(CycleStep {
            step,
            slowest_multiplier,
        })
    }

    /// The correction dx0 = (I - Phi)^-1 r of a cycle's start for the residual
    /// `r` = x(T) - x0 of that cycle (model states, state units).
    pub fn correction(&self, r: &[f64]) -> Vec<f64> {
        let n = self.step.nrows();
        (0..n)
            .map(|i| (0..n).map(|j| self.step[(i, j)] * r[j]).sum())
            .collect()
    }
}
