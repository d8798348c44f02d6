//! The machining-error model's keys (`error_model`, `accuracy_class`, `[error_components]`) and
//! the per-class magnitudes of its components (docs/model.md A65-A67).
//!
//! Every magnitude is a standard deviation: a tolerance band T of the standard or of the
//! catalogues is read as +-3 sigma of the process (capability index 1, the common assumption
//! of tolerance stacking), so sigma = (half band) / 3.

use super::checks::{at_most, non_negative};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Which machining errors an assembly's draws have (`error_model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ErrorModel {
    /// The components of a real screw (lead deviation, per-roller pitch diameter and thread
    /// position, eccentricity) on top of the paper's per-thread thickness error (the default).
    #[default]
    Components,
    /// The paper's model alone: every thread's gap gets an independent error of sd `sd`, both
    /// of its flanks alike (its Table 3 runs on it).
    Paper,
}

/// How the screw sits among the rollers (`screw_alignment`, docs/model.md A65).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ScrewAlignment {
    /// The screw centres itself among the rollers (a screw shaft is ~1e5 N/m stiff in bending
    /// at the nut against ~1e8 N/m of the contacts): its radial offset and its tilt take out
    /// the first harmonic around the nut of the rollers' radial gap changes and axial shifts
    /// (the default).
    #[default]
    Floating,
    /// Screw and nut held coaxial and parallel by stiff supports: every per-roller error acts
    /// in full (the assumption of the multi-roller models of Fu et al. 2022).
    Coaxial,
}

impl ScrewAlignment {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            ScrewAlignment::Floating => "floating",
            ScrewAlignment::Coaxial => "coaxial",
        }
    }
}

/// The lead-accuracy classes of ISO 3408-3 (`accuracy_class`).
pub const ACCURACY_CLASSES: [u32; 5] = [1, 3, 5, 7, 10];

/// Tolerances of one accuracy class (um): ISO 3408-3's travel variation within 300 mm
/// `v_300p` and within one revolution `v_2pip`, the radial run-out of the screw and of the nut
/// (total indicator reading, 16-32 mm diameters), the roller pitch-diameter and roller
/// thread-position bands (+-). Sources and the extrapolated entries in docs/model.md A66.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassTolerances {
    /// Accuracy class.
    pub class: u32,
    /// Travel variation within 300 mm v_300p (um, peak to peak).
    pub v300_um: f64,
    /// Travel variation within one revolution v_2pip (um, peak to peak).
    pub v2pi_um: f64,
    /// Radial run-out of screw and nut (um, total indicator reading = twice the eccentricity).
    pub runout_um: f64,
    /// Roller pitch-diameter band (um, +-).
    pub roller_diameter_um: f64,
    /// Roller thread-position band (um, +-).
    pub roller_position_um: f64,
}

/// The class table (docs/model.md A66).
pub const CLASS_TOLERANCES: [ClassTolerances; 5] = [
    ClassTolerances {
        class: 1,
        v300_um: 6.0,
        v2pi_um: 4.0,
        runout_um: 6.0,
        roller_diameter_um: 1.0,
        roller_position_um: 1.0,
    },
    ClassTolerances {
        class: 3,
        v300_um: 12.0,
        v2pi_um: 6.0,
        runout_um: 9.0,
        roller_diameter_um: 2.0,
        roller_position_um: 2.0,
    },
    ClassTolerances {
        class: 5,
        v300_um: 23.0,
        v2pi_um: 8.0,
        runout_um: 12.0,
        roller_diameter_um: 3.0,
        roller_position_um: 3.0,
    },
    ClassTolerances {
        class: 7,
        v300_um: 52.0,
        v2pi_um: 12.0,
        runout_um: 20.0,
        roller_diameter_um: 6.0,
        roller_position_um: 6.0,
    },
    ClassTolerances {
        class: 10,
        v300_um: 210.0,
        v2pi_um: 25.0,
        runout_um: 40.0,
        roller_diameter_um: 12.0,
        roller_position_um: 12.0,
    },
];

/// The machining-error components' standard deviations, each `None` in a config for its
/// class's value (`[error_components]`; resolved in `params --json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ErrorComponentInputs {
    /// Sd of the linear lead drift of screw and of nut, each its own draw (m per m of
    /// thread): sigma = v_300p / (3 x 300 mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lead_drift: Option<f64>,
    /// Sd of each quadrature part of the lead error periodic within one turn, screw and nut
    /// each (m): amplitude a = (a_c^2 + a_s^2)^(1/2), sigma = v_2pip / (2 x 3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lead_periodic: Option<f64>,
    /// Sd of each roller's pitch-diameter error (m): sigma = band / 3.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roller_diameter: Option<f64>,
    /// Sd of each roller's axial thread position (m): sigma = band / 3.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roller_thread_position: Option<f64>,
    /// Sd of each quadrature part of the screw's eccentricity (m): sigma = run-out / (2 x 3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub screw_eccentricity: Option<f64>,
    /// Sd of each quadrature part of the nut's eccentricity (m): sigma = run-out / (2 x 3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nut_eccentricity: Option<f64>,
}

/// The resolved components' standard deviations (SI; see [`ErrorComponentInputs`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorComponents {
    /// Lead drift sd (m/m).
    pub lead_drift: f64,
    /// Periodic lead error sd per quadrature part (m).
    pub lead_periodic: f64,
    /// Roller pitch-diameter sd (m).
    pub roller_diameter: f64,
    /// Roller thread-position sd (m).
    pub roller_thread_position: f64,
    /// Screw eccentricity sd per quadrature part (m).
    pub screw_eccentricity: f64,
    /// Nut eccentricity sd per quadrature part (m).
    pub nut_eccentricity: f64,
}

impl ErrorComponents {
    /// The components' sds of accuracy class `class` (one of [`ACCURACY_CLASSES`]).
    pub fn of_class(class: u32) -> Result<ErrorComponents> {
        let t = CLASS_TOLERANCES
            .iter()
            .find(|t| t.class == class)
            .ok_or_else(|| {
                Error::bad(
                    "accuracy_class",
                    format!(
                        "{class} is not a lead-accuracy class of ISO 3408-3 (1, 3, 5, 7 or 10)"
                    ),
                )
            })?;
        let um = 1e-6;
        Ok(ErrorComponents {
            lead_drift: t.v300_um * um / (3.0 * 0.3),
            lead_periodic: t.v2pi_um * um / 6.0,
            roller_diameter: t.roller_diameter_um * um / 3.0,
            roller_thread_position: t.roller_position_um * um / 3.0,
            screw_eccentricity: t.runout_um * um / 6.0,
            nut_eccentricity: t.runout_um * um / 6.0,
        })
    }

    /// The class's values with the given overrides, each checked (a length up to 1 mm, a
    /// drift up to 1e-2).
    pub fn resolve(class: u32, given: &ErrorComponentInputs) -> Result<ErrorComponents> {
        let c = Self::of_class(class)?;
        let pick = |field: &str, v: Option<f64>, default: f64, max: f64, what: &str| {
            let x = v.unwrap_or(default);
            let name = format!("error_components.{field}");
            non_negative(&name, x)?;
            at_most(&name, x, max, what)?;
            Ok::<f64, Error>(x)
        };
        let g = given;
        Ok(ErrorComponents {
            lead_drift: pick("lead_drift", g.lead_drift, c.lead_drift, 1e-2, "1e-2 m/m")?,
            lead_periodic: pick(
                "lead_periodic",
                g.lead_periodic,
                c.lead_periodic,
                1e-3,
                "1 mm",
            )?,
            roller_diameter: pick(
                "roller_diameter",
                g.roller_diameter,
                c.roller_diameter,
                1e-3,
                "1 mm",
            )?,
            roller_thread_position: pick(
                "roller_thread_position",
                g.roller_thread_position,
                c.roller_thread_position,
                1e-3,
                "1 mm",
            )?,
            screw_eccentricity: pick(
                "screw_eccentricity",
                g.screw_eccentricity,
                c.screw_eccentricity,
                1e-3,
                "1 mm",
            )?,
            nut_eccentricity: pick(
                "nut_eccentricity",
                g.nut_eccentricity,
                c.nut_eccentricity,
                1e-3,
                "1 mm",
            )?,
        })
    }

    /// The same as config inputs (every value given), for `params --json`.
    pub fn as_inputs(&self) -> ErrorComponentInputs {
        ErrorComponentInputs {
            lead_drift: Some(self.lead_drift),
            lead_periodic: Some(self.lead_periodic),
            roller_diameter: Some(self.roller_diameter),
            roller_thread_position: Some(self.roller_thread_position),
            screw_eccentricity: Some(self.screw_eccentricity),
            nut_eccentricity: Some(self.nut_eccentricity),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_widen_and_unknown_class_is_bad_input() {
        let mut last = ErrorComponents::default();
        for c in ACCURACY_CLASSES {
            let e = ErrorComponents::of_class(c).unwrap();
            assert!(
                e.lead_drift > last.lead_drift && e.screw_eccentricity > last.screw_eccentricity
            );
            last = e;
        }
        // Class 5: 23 um over 300 mm as 3 sigma.
        let c5 = ErrorComponents::of_class(5).unwrap();
        assert!((c5.lead_drift * 0.3 * 3.0 - 23e-6).abs() < 1e-18);
        let e = ErrorComponents::of_class(4).unwrap_err().to_string();
        assert!(e.contains("accuracy_class"), "{e}");
        let bad = ErrorComponentInputs {
            nut_eccentricity: Some(-1e-6),
            ..Default::default()
        };
        let e = ErrorComponents::resolve(5, &bad).unwrap_err().to_string();
        assert!(e.contains("error_components.nut_eccentricity"), "{e}");
    }
}
