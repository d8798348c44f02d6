//! Transfer functions H(j w) = C (j w I - A)^-1 B + D, each frequency one complex LU solve
//! (no explicit inverse), and the static gain with the zero (bristle and motor-angle) modes
//! projected out.

use super::jacobian::Linearisation;
use super::modes::ZERO_TOL_REL;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// H_{out,in}(j 2 pi f) at frequency `f_hz` (Hz).
pub fn frequency_response(lin: &Linearisation, out: usize, input: usize, f_hz: f64) -> c64 {
    let x = state_response(lin, input, f_hz);
    let mut h = c64::new(lin.d[(out, input)], 0.0);
    for (i, xi) in x.iter().enumerate() {
        h += xi * lin.c[(out, i)];
    }
    h
}

/// The complex amplitude X = (j w I - A)^-1 B_in of every linear state (theta_in last) under a
/// unit harmonic input `input` at `f_hz` (Hz): the periodic response to u = Im(e^(j w t)) is
/// Im(X e^(j w t)).
pub fn state_response(lin: &Linearisation, input: usize, f_hz: f64) -> Vec<c64> {
    let n = lin.a.nrows();
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let m = Mat::<c64>::from_fn(n, n, |i, j| {
        let a = -lin.a[(i, j)];
        if i == j {
            c64::new(a, w)
        } else {
            c64::new(a, 0.0)
        }
    });
    let rhs = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(lin.b[(i, input)], 0.0));
    let x = m.partial_piv_lu().solve(&rhs);
    (0..n).map(|i| x[(i, 0)]).collect()
}

/// Bode data of one channel on a frequency grid: (f, |H|, arg H).
pub fn bode(lin: &Linearisation, out: usize, input: usize, freqs: &[f64]) -> Vec<(f64, f64, f64)> {
    freqs
        .iter()
        .map(|&f| {
            let h = frequency_response(lin, out, input, f);
            (f, h.norm(), h.arg())
        })
        .collect()
}

/// Static gain G(0) of one channel with the zero modes projected out:
/// G(0) = D + sum over non-zero modes of (C v_i)(w_i^T B) / (-lambda_i), with V the right
/// eigenvectors and W^T = V^-1 (obtained by an LU solve of V Z = B).
pub fn static_gain(lin: &Linearisation, out: usize, input: usize) -> Result<f64> {
    let evd = lin
        .a
        .eigen()
        .map_err(|e| Error::Statics(format!("eigen-decomposition failed: {e:?}")))?;
    let lams: Vec<c64> = evd.S().column_vector().iter().copied().collect();
    let v = evd.U().to_owned();
    let n = lams.len();
    let rhs = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(lin.b[(i, input)], 0.0));
    let z = v.partial_piv_lu().solve(&rhs); // modal input coefficients
    let max_abs = lams.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut g = c64::new(lin.d[(out, input)], 0.0);
    for (j, l) in lams.iter().enumerate() {
        if l.norm() <= ZERO_TOL_REL * max_abs {
            continue;
        }
        let mut cv = c64::new(0.0, 0.0);
        for i in 0..n {
            cv += v[(i, j)] * lin.c[(out, i)];
        }
        g += cv * z[(j, 0)] / (-l);
    }
    Ok(g.re)
}
