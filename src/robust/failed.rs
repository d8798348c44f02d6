//! Draws whose own solve failed (issue 25 item 9, docs/robust.md "Failed draws"): a robust
//! optimisation leaves them out of its statistics and names them, instead of dying on one
//! network solve after minutes of draws.

use super::cvar::RobustSettings;
use super::stats;
use crate::error::{Error, Result};
use crate::optimise::Design;
use serde::Serialize;

/// A draw left out of the statistics of a robust optimisation because its own solve failed
/// (issue 25 item 9, docs/robust.md "Failed draws"): which draw, at which design, and why (the
/// solver's message, with its residual).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailedDraw {
    /// Stream index j of the draw.
    pub draw: u64,
    /// Seed of the draws.
    pub seed: u64,
    /// The design whose solve failed.
    pub design: Design,
    /// The solver's message.
    pub reason: String,
}

impl std::fmt::Display for FailedDraw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "draw {} of seed {} at clearance {:.3} um, preload {:.1} N: {}",
            self.draw,
            self.seed,
            self.design.clearance * 1e6,
            self.design.preload,
            self.reason
        )
    }
}

/// Whether `e` is one draw's own solver failing (the draw can be left out of the statistics)
/// rather than an input that every draw shares.
pub fn is_draw_failure(e: &Error) -> bool {
    // A stop asked by the user ([`crate::cancel`]) is not the draw's failure: it ends the run.
    !matches!(
        e,
        Error::Solver(crate::solver::SolverError::Interrupted { .. })
    ) && matches!(e, Error::Solver(_) | Error::Statics(_))
}

/// Adds the failures among `rows` (one row of draw results per design) to `failed`, each draw
/// once (its first failure).
pub fn note_failures<T>(
    rows: &[Vec<std::result::Result<T, FailedDraw>>],
    failed: &mut Vec<FailedDraw>,
) {
    for f in rows.iter().flatten().filter_map(|r| r.as_ref().err()) {
        if !failed.iter().any(|g| g.draw == f.draw && g.seed == f.seed) {
            failed.push(f.clone());
        }
    }
}

/// The positions of the draws that solved in every row of `rows` (one row per design, the
/// same draws in the same order in each).
pub fn solved_everywhere<T>(rows: &[Vec<std::result::Result<T, FailedDraw>>]) -> Vec<usize> {
    let n = rows.first().map_or(0, Vec::len);
    (0..n)
        .filter(|&i| rows.iter().all(|r| r[i].is_ok()))
        .collect()
}

/// Whether the `kept` draws that solved still support the q-quantile claim
/// ([`stats::check_claim`]); if not, the error names the failed draws.
pub fn enough_draws(st: &RobustSettings, kept: usize, failed: &[FailedDraw]) -> Result<()> {
    if failed.is_empty() {
        return Ok(());
    }
    stats::check_claim(st.quantile, kept).map_err(|e| {
        let why = match e {
            Error::BadInput { reason, .. } => reason,
            other => other.to_string(),
        };
        let list: Vec<String> = failed.iter().map(ToString::to_string).collect();
        Error::bad(
            "--samples",
            format!(
                "{} of {} robust draws failed their solves ({}), and the {kept} left are too few: {why} (more --samples leave room for failed draws)",
                failed.len(),
                kept + failed.len(),
                list.join("; ")
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failed draw is counted once, named with its residual when the draws left cannot carry
    /// the quantile claim (99 of 100 at q = 0.05, which needs 100), and tolerated when they can
    /// (199 of 200).
    #[test]
    fn failed_draws_are_named_and_left_out_where_the_claim_allows() {
        let f = FailedDraw {
            draw: 37,
            seed: 1,
            design: Design::preloaded(3000.0),
            reason:
                "static equilibrium: thread network: no convergence (force residual 7.178e-5 N)"
                    .into(),
        };
        // Draw 37 fails at two designs of three (positions 1 of each row).
        let rows = vec![
            vec![Ok(1.0), Err(f.clone()), Ok(3.0)],
            vec![Ok(1.0), Err(f.clone()), Ok(3.0)],
            vec![Ok(1.0), Ok(2.0), Ok(3.0)],
        ];
        let mut failed = Vec::new();
        note_failures(&rows, &mut failed);
        assert_eq!(failed, vec![f.clone()]);
        assert_eq!(solved_everywhere(&rows), vec![0, 2]);
        let st = RobustSettings::default();
        assert_eq!((st.quantile, st.samples), (0.05, 100));
        let e = enough_draws(&st, 99, &failed).unwrap_err().to_string();
        assert!(
            e.starts_with("--samples: ")
                && e.contains("draw 37 of seed 1")
                && e.contains("7.178e-5")
                && e.contains("1 of 100"),
            "{e}"
        );
        let more = RobustSettings { samples: 200, ..st };
        assert!(enough_draws(&more, 199, &failed).is_ok());
        assert!(enough_draws(&st, 100, &[]).is_ok());
    }
}
