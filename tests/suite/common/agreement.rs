//! A comparison's measured disagreement against its tolerance (issue 25 item 4: each tolerance
//! at most ten times the agreement measured, written beside it).
//!
//! `agrees(measured, tol)` is `measured <= tol` for the assertion. With `ROLLERSCREW_AGREEMENT`
//! set to a file path, each call also appends `file:line measured tol` to that file, and
//! `scripts/agreement` runs the suite so and prints, per comparison, the worst disagreement
//! measured, its tolerance and their ratio (flagging ratios above 10).

use std::io::Write;

/// Whether `measured` (a relative or absolute disagreement, sign ignored) is within `tol`;
/// records the pair when `ROLLERSCREW_AGREEMENT` names a file. A NaN never agrees.
#[track_caller]
pub fn agrees(measured: f64, tol: f64) -> bool {
    let m = measured.abs();
    if let Some(path) = std::env::var_os("ROLLERSCREW_AGREEMENT") {
        let at = std::panic::Location::caller();
        let line = format!("{}:{} {m:e} {tol:e}\n", at.file(), at.line());
        if let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
        {
            // One write per line: appends of a short line do not interleave.
            let _ = f.write_all(line.as_bytes());
        }
    }
    m <= tol
}
