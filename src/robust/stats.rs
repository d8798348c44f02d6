//! Sample statistics of the Monte Carlo (docs/robust.md, section 2).
//!
//! - Quantiles: the linear interpolation between order statistics of Hyndman & Fan's type 7
//!   (the default of R and NumPy), `experiments::errors::quantile`: with the sample sorted
//!   x_(1) <= ... <= x_(M), Q(q) = x_(i) + f (x_(i+1) - x_(i)) at i + f = 1 + q (M - 1).
//! - Confidence interval of a quantile, distribution-free, by the order statistics: for a
//!   continuous distribution the number of draws below the true q-quantile xi_q is
//!   Binomial(M, q), so P(x_(l) <= xi_q <= x_(u)) >= 1 - P(B <= l - 1) - P(B >= u). The
//!   interval takes the largest l with P(B <= l - 1) <= alpha/2 and the smallest u with
//!   P(B >= u) <= alpha/2 (alpha = 5 %), so it covers xi_q with probability at least 95 %.
//!   With too few draws no such l (or u) exists and the quantile cannot be bounded on that side.

use crate::error::{Error, Result};
use serde::Serialize;

pub use crate::experiments::errors::quantile;

/// Confidence level of the quantile intervals.
pub const CONFIDENCE: f64 = 0.95;

/// Fewest draws a quantile claim accepts (docs/robust.md): below it the 5 % quantile cannot be
/// bounded from both sides at 95 % confidence with room to spare.
pub const MIN_CLAIM_SAMPLES: usize = 100;

/// P(B <= k) for B ~ Binomial(n, q), summed in log space (no underflow for large n).
pub fn binomial_cdf(k: usize, n: usize, q: f64) -> f64 {
    if k >= n {
        return 1.0;
    }
    if q <= 0.0 {
        return 1.0;
    }
    if q >= 1.0 {
        return 0.0;
    }
    let (lq, l1q) = (q.ln(), (1.0 - q).ln());
    let mut ln_pmf = n as f64 * l1q;
    let mut cdf = ln_pmf.exp();
    for i in 0..k {
        ln_pmf += ((n - i) as f64).ln() - ((i + 1) as f64).ln() + lq - l1q;
        cdf += ln_pmf.exp();
    }
    cdf.min(1.0)
}

/// Ranks (1-based) `(l, u)` of the order statistics that bound the `q`-quantile of `n` draws
/// with confidence [`CONFIDENCE`]; `None` when `n` draws cannot bound it on both sides.
pub fn quantile_ranks(n: usize, q: f64) -> Option<(usize, usize)> {
    if n == 0 || !(q > 0.0 && q < 1.0) {
        return None;
    }
    let a = 0.5 * (1.0 - CONFIDENCE);
    let (lq, l1q) = (q.ln(), (1.0 - q).ln());
    // c = P(B <= r - 1), grown one term per rank (log-space pmf: no underflow).
    let mut ln_pmf = n as f64 * l1q;
    let mut c = ln_pmf.exp();
    let (mut l, mut u) = (None, None);
    for r in 1..=n {
        if c <= a {
            l = Some(r);
        }
        if c >= 1.0 - a {
            u = Some(r);
            break;
        }
        let i = r - 1;
        ln_pmf += ((n - i) as f64).ln() - ((i + 1) as f64).ln() + lq - l1q;
        c += ln_pmf.exp();
    }
    Some((l?, u?))
}

/// The [`CONFIDENCE`] interval `[lo, hi]` of the `q`-quantile of the `sorted` draws.
pub fn quantile_interval(sorted: &[f64], q: f64) -> Option<[f64; 2]> {
    let (l, u) = quantile_ranks(sorted.len(), q)?;
    Some([sorted[l - 1], sorted[u - 1]])
}

/// Fewest draws whose 95 % interval of the `q`-quantile has both ends.
pub fn min_samples_for(q: f64) -> usize {
    // P(B = 0) = (1 - q)^n <= alpha/2 bounds the lower end; the upper end comes earlier.
    let a = 0.5 * (1.0 - CONFIDENCE);
    let mut n = (a.ln() / (1.0 - q).ln()).ceil().max(1.0) as usize;
    while quantile_ranks(n, q).is_none() {
        n += 1;
    }
    n
}

/// Checks a quantile claim: `q` in (0, 0.5] and at least [`MIN_CLAIM_SAMPLES`] draws (and as
/// many as bound the quantile from both sides).
pub fn check_claim(q: f64, samples: usize) -> Result<()> {
    if !(q > 0.0 && q <= 0.5) {
        return Err(Error::bad(
            "--quantile",
            format!("{q} must lie in (0, 0.5] (the lower tail of the stiffness)"),
        ));
    }
    let need = min_samples_for(q).max(MIN_CLAIM_SAMPLES);
    if samples < need {
        return Err(Error::bad(
            "--samples",
            format!(
                "{samples} draws cannot bound the {q} quantile from both sides at {} % confidence: give at least {need}",
                100.0 * CONFIDENCE
            ),
        ));
    }
    Ok(())
}

/// Summary of one metric over the draws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Mean.
    pub mean: f64,
    /// 5 % quantile (type 7).
    pub p05: f64,
    /// Median (type 7).
    pub p50: f64,
    /// 95 % quantile (type 7).
    pub p95: f64,
    /// 95 % interval of the 5 % quantile (order statistics), `None` with too few draws.
    pub p05_confidence: Option<[f64; 2]>,
    /// 95 % interval of the 95 % quantile, `None` with too few draws.
    pub p95_confidence: Option<[f64; 2]>,
}

impl Summary {
    /// Summary of `values` (not empty).
    pub fn of(values: &[f64]) -> Summary {
        let mut s = values.to_vec();
        s.sort_by(f64::total_cmp);
        Summary {
            mean: values.iter().sum::<f64>() / values.len() as f64,
            p05: quantile(&s, 0.05),
            p50: quantile(&s, 0.5),
            p95: quantile(&s, 0.95),
            p05_confidence: quantile_interval(&s, 0.05),
            p95_confidence: quantile_interval(&s, 0.95),
        }
    }

    /// The spread p95 - p05.
    pub fn spread(&self) -> f64 {
        self.p95 - self.p05
    }
}

/// CVaR at level 1 - q of the samples `c` (any unit; the robust design passes compliances in m/N, sorted here in place), Rockafellar-Uryasev: min over t of
/// t + (1/(qM)) sum_j max(c_j - t, 0), the mean of the worst q M draws. With c sorted
/// descending that minimum is (1/(qM)) sum_j w_j c_j, w_j = min(1, max(0, qM - j)) (j from 0):
/// the worst floor(qM) draws in full and the next one with the fractional weight
/// qM - floor(qM). (Evaluating the sum at the interpolated type-7 quantile instead of the
/// minimising order statistic overstates it when qM is not an integer.)
pub fn cvar_of(c: &mut [f64], q: f64) -> f64 {
    c.sort_by(|a, b| b.total_cmp(a));
    tail_mean(c, q * c.len() as f64)
}

/// The tail mean (1/w) sum_j min(1, max(0, w - j)) c_j of `sorted_desc` (sorted descending)
/// at the weight `w` (q M for [`cvar_of`]); values beyond the slice count as 0.
pub fn tail_mean(sorted_desc: &[f64], w: f64) -> f64 {
    let sum: f64 = sorted_desc
        .iter()
        .enumerate()
        .map(|(j, v)| (w - j as f64).clamp(0.0, 1.0) * v)
        .sum();
    sum / w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// CVaR of hand-worked samples (docs/robust.md s.3: the mean of the worst q fraction,
    /// Rockafellar-Uryasev's min over t).
    #[test]
    fn cvar_of_hand_worked_samples() {
        // 10 samples, shuffled; sorted they are 1, 2, ..., 9, 20.
        let c = [7.0, 2.0, 20.0, 4.0, 9.0, 1.0, 6.0, 3.0, 8.0, 5.0];
        // q = 0.2: qM = 2, the mean of the worst two, (20 + 9) / 2 = 14.5.
        // measured 0 (exact in binary), tolerance 1e-15 relative
        let got = cvar_of(&mut c.clone(), 0.2);
        assert!((got - 14.5).abs() <= 1e-15 * 14.5, "{got}");
        // q = 0.25: qM = 2.5, the worst two in full and half of the third:
        // (20 + 9 + 0.5 * 8) / 2.5 = 33 / 2.5 = 13.2.
        let got = cvar_of(&mut c.clone(), 0.25);
        assert!((got - 13.2).abs() <= 1e-15 * 13.2, "{got}");
        // q = 0.05: qM = 0.5 < 1, only the worst draw: 0.5 * 20 / 0.5 = 20.
        let got = cvar_of(&mut c.clone(), 0.05);
        assert!((got - 20.0).abs() <= 1e-15 * 20.0, "{got}");
        // q = 1: the mean, 65 / 10 = 6.5.
        let got = cvar_of(&mut c.clone(), 1.0);
        assert!((got - 6.5).abs() <= 1e-15 * 6.5, "{got}");
        // The same by a second method: Rockafellar-Uryasev's objective minimised over t on
        // the samples (the minimum of a convex piecewise-linear function sits on a breakpoint).
        for q in [0.2, 0.25, 0.05, 0.3, 0.45, 1.0] {
            let m = c.len() as f64;
            let ru = c
                .iter()
                .map(|&t| t + c.iter().map(|&v| (v - t).max(0.0)).sum::<f64>() / (q * m))
                .fold(f64::INFINITY, f64::min);
            let got = cvar_of(&mut c.clone(), q);
            // measured <= 1.3e-16 relative, tolerance 1e-15
            assert!((got - ru).abs() <= 1e-15 * ru, "q {q}: {got} vs {ru}");
        }
    }

    #[test]
    fn binomial_cdf_matches_direct_sum() {
        let (n, q) = (20usize, 0.3f64);
        let mut c = 0.0;
        for k in 0..=n {
            let mut binom = 1.0;
            for i in 0..k {
                binom *= (n - i) as f64 / (i + 1) as f64;
            }
            c += binom * q.powi(k as i32) * (1.0 - q).powi((n - k) as i32);
            assert!((binomial_cdf(k, n, q) - c).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn ranks_of_100_draws_at_5_percent() {
        // P(B <= 0) = 0.0059 <= 0.025 < P(B <= 1) = 0.037: l = 1; u: P(B <= 9) = 0.9718 < 0.975
        // <= P(B <= 10) = 0.9885: u = 11.
        assert_eq!(quantile_ranks(100, 0.05), Some((1, 11)));
        assert_eq!(quantile_ranks(50, 0.05), None);
        assert_eq!(min_samples_for(0.05), 72);
    }
}
