//! The range checks of a configuration's fields: each names the field and the reason in one
//! line (the `Error::BadInput` of bad input, exit status 2).

use super::{fmt_num, DERIVED_TOLERANCE};
use crate::error::{Error, Result};

pub(super) fn check(field: &str, v: f64, ok: bool, why: &str) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::bad(field, format!("{v} is not finite")));
    }
    if !ok {
        return Err(Error::bad(field, format!("{} {why}", fmt_num(v))));
    }
    Ok(())
}

pub(super) fn positive(field: &str, v: f64) -> Result<()> {
    check(field, v, v > 0.0, "must be positive")
}

pub(super) fn non_negative(field: &str, v: f64) -> Result<()> {
    check(field, v, v >= 0.0, "must not be negative")
}

pub(super) fn at_most(field: &str, v: f64, max: f64, what: &str) -> Result<()> {
    check(
        field,
        v,
        v <= max,
        &format!("is beyond the physical range ({what})"),
    )
}

/// Upper bound of a user override of a computed quantity, with its reason. The bounds are
/// generous (several decades above any actuator) and only keep the numerics finite.
pub(super) fn override_ceiling(field: &str) -> (f64, &'static str) {
    match field {
        "k_contact_screw" | "k_contact_nut" => (1e14, "1e14 N/m^1.5"),
        "k_torsion" => (1e9, "1e9 N m/rad"),
        "k_compression" => (1e13, "1e13 N/m"),
        "mass_nut" | "mass_screw_axial" => (1e4, "1e4 kg"),
        "mass_roller" => (1e3, "1e3 kg"),
        "area_screw" | "area_nut" | "area_roller" => (1e2, "100 m^2"),
        "inertia_screw" | "inertia_screw_eq" | "inertia_roller" => (1e3, "1e3 kg m^2"),
        _ => (1e12, "1e12"),
    }
}

pub(super) fn override_or(field: &str, given: Option<f64>, computed: f64) -> Result<f64> {
    match given {
        Some(v) => {
            positive(field, v)?;
            let (max, what) = override_ceiling(field);
            at_most(field, v, max, what)?;
            Ok(v)
        }
        None => Ok(computed),
    }
}

pub(super) fn agrees(field: &str, given: Option<f64>, derived: f64, rule: &str) -> Result<()> {
    if let Some(g) = given {
        let tol = DERIVED_TOLERANCE * derived.abs().max(1e-300);
        if !g.is_finite() || (g - derived).abs() > tol {
            return Err(Error::bad(
                field,
                format!(
                    "{g} disagrees with the value {derived} derived from the geometry ({rule}); \
                     leave {field} out, or change the keys the rule reads"
                ),
            ));
        }
    }
    Ok(())
}

pub(super) fn override_tooth(field: &str, given: Option<f64>, computed: f64) -> Result<f64> {
    match given {
        Some(v) => {
            non_negative(field, v)?;
            at_most(field, v, 1e-3, "1e-3 m/N")?;
            Ok(v)
        }
        None => Ok(computed),
    }
}

pub(super) fn override_nonneg(field: &str, given: Option<f64>, computed: f64) -> Result<f64> {
    match given {
        Some(v) => {
            non_negative(field, v)?;
            at_most(field, v, 1e9, "1e9 N s/m")?;
            Ok(v)
        }
        None => Ok(computed),
    }
}
