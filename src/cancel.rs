//! A process-wide request to stop the running analyses (the Python package's Ctrl-C, issue 30).
//!
//! The integrators ([`crate::solver::dopri5`]) look at the flag once per step and end with
//! [`crate::solver::SolverError::Interrupted`]; a report asked to stop writes nothing
//! ([`crate::report::io`]). Analyses never set it; the CLI never does either (its Ctrl-C ends
//! the process). The flag is shared by every thread of the process, so a request stops every
//! analysis running at the time.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every running analysis to stop at its next integrator step.
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// Withdraws the request (before a new run starts).
pub fn clear() {
    REQUESTED.store(false, Ordering::Relaxed);
}

/// Whether a stop was requested.
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}
