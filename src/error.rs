//! Typed errors of the library. Every error names where it happened and why, in one line.

use thiserror::Error;

/// Errors raised by parameter resolution, the solvers and the analyses.
#[derive(Debug, Error)]
pub enum Error {
    /// A user-supplied value (config field or flag) is unusable.
    #[error("{field}: {reason}")]
    BadInput {
        /// The config field or flag that is wrong, as the user wrote it.
        field: String,
        /// Why it is wrong.
        reason: String,
    },
    /// A numerical solver failed.
    #[error("{0}")]
    Solver(#[from] crate::solver::SolverError),
    /// The static equilibrium solver failed.
    #[error("static equilibrium: {0}")]
    Statics(String),
    /// The operating point has no stiffness (for example clearance with no load and no preload).
    #[error("operating point: {0}")]
    NoStiffness(String),
    /// Writing an output file failed.
    #[error("output {path}: {reason}")]
    Io {
        /// The file that could not be written.
        path: String,
        /// The system's reason.
        reason: String,
    },
    /// The run was asked to stop ([`crate::cancel`]) before it finished.
    #[error("interrupted before the run finished")]
    Interrupted,
}

impl Error {
    /// A bad-input error for `field` with `reason`.
    pub fn bad(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::BadInput {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

impl Error {
    /// Whether the run ended because it was asked to stop ([`crate::cancel`]), directly or in
    /// an integrator.
    pub fn is_interrupted(&self) -> bool {
        matches!(
            self,
            Error::Interrupted | Error::Solver(crate::solver::SolverError::Interrupted { .. })
        )
    }
}

/// Result with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
