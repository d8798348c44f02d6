//! `rollerscrew`: the bond-graph planetary roller screw (PRS) model and a frequency-domain
//! stiffness analyser.
//!
//! Data flows one way (docs/architecture.md): [`params`] -> physics ([`geometry`], [`contact`],
//! [`friction`]) -> [`model`] -> solvers ([`solver`], [`statics`]) -> analyses ([`experiments`],
//! [`linear`], [`optimise`], [`hb`]) -> the design-review campaign ([`review`]) -> [`report`] -> [`cli`];
//! [`fmu`] (the model as an FMI 2.0 co-simulation FMU) sits beside the report, after the analyses.
//! Physics never formats and plotting never computes physics.

pub mod cancel;
pub mod contact;
pub mod error;
pub mod geometry;
pub mod params;
pub mod units;

pub use error::{Error, Result};
pub mod cli;
pub mod experiments;
pub mod fmu;
pub mod friction;
pub mod hb;
pub mod linear;
pub mod model;
pub mod network;
pub mod optimise;
pub mod ratings;
pub mod report;
pub mod review;
pub mod robust;
pub mod solver;
pub mod statics;
