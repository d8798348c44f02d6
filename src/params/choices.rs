//! The configuration's choices among model variants: load sharing, mounting, preload method,
//! bristle scaling (each with its config spelling).

use serde::{Deserialize, Serialize};

/// How the axial load is shared over the engaged threads (`load_sharing`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LoadSharing {
    /// Elastic screw, nut and roller bodies with tooth compliance (the thread network).
    #[default]
    Elastic,
    /// Rigid bodies, no tooth compliance: the paper's model.
    Uniform,
}

/// Where the screw's load path leaves the threaded zone (`mounting`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mounting {
    /// The screw support at the nut's load end (thread 0): bolt-and-nut straining.
    #[default]
    SameEnd,
    /// The screw support at the far end of the nut (thread n - 1).
    OppositeEnds,
}

/// How the LuGre bristle constants k0, k1 carry over from the paper's screw to another one
/// (`bristle_scaling`, docs/model.md A50).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BristleScaling {
    /// k0 and k1 in proportion to the per-roller contact capacity n d_R^2 over the paper's
    /// 20 x (6.5 mm)^2, so that the presliding (steady bristle) deflection at the same relative
    /// load is the paper's on every screw (the default; exactly the given k0, k1 on the paper's
    /// geometry).
    #[default]
    Capacity,
    /// The given k0 and k1 on every screw (the paper's constants as they stand).
    Fixed,
}

impl BristleScaling {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            BristleScaling::Capacity => "capacity",
            BristleScaling::Fixed => "fixed",
        }
    }
}

/// End fixity of the screw shaft (`shaft_fixity`) for Euler buckling and the whirling speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShaftFixity {
    /// Both ends fixed (clamped against rotation of the section).
    FixedFixed,
    /// One end fixed, the other simply supported.
    #[default]
    FixedSupported,
    /// Both ends simply supported.
    SupportedSupported,
    /// One end fixed, the other free (a cantilever).
    FixedFree,
}

impl ShaftFixity {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            ShaftFixity::FixedFixed => "fixed_fixed",
            ShaftFixity::FixedSupported => "fixed_supported",
            ShaftFixity::SupportedSupported => "supported_supported",
            ShaftFixity::FixedFree => "fixed_free",
        }
    }
}

/// How a preload is produced (`preload_method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PreloadMethod {
    /// Uniform interference (oversize rollers): both flanks of every thread carry load.
    #[default]
    Interference,
    /// Two nut halves pushed apart by a spacer: each half loads one flank direction.
    DoubleNut,
}

impl LoadSharing {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            LoadSharing::Elastic => "elastic",
            LoadSharing::Uniform => "uniform",
        }
    }
}

impl Mounting {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            Mounting::SameEnd => "same_end",
            Mounting::OppositeEnds => "opposite_ends",
        }
    }
}

impl PreloadMethod {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            PreloadMethod::Interference => "interference",
            PreloadMethod::DoubleNut => "double_nut",
        }
    }
}
