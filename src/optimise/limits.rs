//! The `[design_limits]` config table: the design load, the design band and every limit the
//! clearance and preload optimiser respects (docs/optimiser.md, section 2).
//!
//! All values SI. Every field is optional in a config (missing ones take the default below);
//! unknown fields are an error. The defaults describe one plausible design review of the
//! embedded default assembly (the paper's Table 1 screw); each carries its reason.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Which branch of the disjunction (clearance or preload) the optimiser may choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BranchChoice {
    /// Solve both branches and take the stiffer feasible one.
    #[default]
    Best,
    /// Only the preloaded branch (b = 0, P > 0).
    Preloaded,
    /// Only the clearance branch (P = 0, b >= 0).
    Clearance,
}

/// Design load, design band and limits of the optimiser (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignLimits {
    /// Mean axial design load F_m (N). Default 0: a reversing load, the case where clearance
    /// costs stiffness (the gap is crossed twice a cycle), as in the paper's experiment 4.
    pub mean_load: f64,
    /// Dynamic load amplitude F0 (N). Default 5 kN: the middle load of the paper's
    /// machining-error study (1, 5, 10 kN), a tenth of the default dynamic load rating.
    pub load_amplitude: f64,
    /// Lower end of the design frequency band (Hz). Default 50 Hz, the paper's sweep start.
    pub band_low: f64,
    /// Upper end of the design frequency band (Hz). Default 500 Hz, the paper's sweep end and
    /// well below the first linearised mode (torsion, about 1.6 kHz), so the band is quasi-static.
    pub band_high: f64,
    /// Frequencies sampled (log-spaced) over the band for the dynamic stiffness. Default 5.
    pub band_points: u32,
    /// Screw speed at which drag torque, drag power and efficiency are rated (rad/s).
    /// Default 62.8 rad/s (600 rpm), the paper's step speed.
    pub speed: f64,
    /// Drag-torque budget at no external load (N m). Default 2 N m: a quarter of the torque that
    /// carries the design amplitude (F0 L / 2pi = 8 N m with the default lead of 10 mm). The
    /// model's LuGre mu_c = 0.3 at the sliding contact makes preload drag large (about
    /// 4.6e-4 N m per N of preload), so this budget binds before the rating ceilings.
    pub max_drag_torque: f64,
    /// Drag-power (heat) limit at the rated speed (W). Default 150 W: a conservative figure for
    /// the heat a 48 mm nut in a machine frame sheds at a few kelvin of temperature rise; with
    /// the default speed it is 2.39 N m of drag, so it does not bind before the torque budget.
    pub max_drag_power: f64,
    /// Dynamic load rating C_a (N). Default 60 kN: the order of catalogue ratings of planetary
    /// roller screws of 20 mm nominal diameter, 5 rollers and 10 mm lead (roughly 40-80 kN).
    pub dynamic_load_rating: f64,
    /// Preload ceiling as a fraction of C_a. Default 0.1: the heaviest preload classes of
    /// preloaded screw drives stay near 10 % of the dynamic rating (heat, wear, life).
    pub preload_ceiling_ratio: f64,
    /// Minimum L10 life (revolutions). Default 1e9 rev: about 28 000 h at 600 rpm, the upper end
    /// of machine-tool practice (20 000-30 000 h).
    pub min_life: f64,
    /// Minimum clearance per flank b_min (m): lubricant film plus thermal growth. Default 2 um:
    /// an EHL film of about 0.5-1 um per flank plus about 1 um of differential thermal growth
    /// (steel, 11.5e-6 /K, a 5 K nut-to-screw difference over the 16 mm nut radius, on a 45 deg
    /// flank).
    pub min_clearance: f64,
    /// Largest admissible lost motion 4 b (m). Default 20 um: a positioning axis backlash
    /// specification of a few hundredths of a millimetre.
    pub max_lost_motion: f64,
    /// Quantile z_q of the machining-error spread that a clearance must keep free of
    /// interference (b >= z_q S_d) and a preload must keep loaded (d_0 >= z_q S_d).
    /// Default 3: a thread violates it with probability 0.13 %.
    pub error_quantile: f64,
    /// Multiplier of the Hertz lift-off preload F_peak / 2^(3/2) (F_peak = |F_m| + F0) below
    /// which the back flanks unload during the load cycle. Default 1 (every flank stays loaded,
    /// which is also where the preload surrogate is valid); 0 removes the limit.
    pub lift_off_margin: f64,
    /// Branch of the disjunction to solve. Default `best`: both, the stiffer feasible one wins.
    pub branch: BranchChoice,
    /// Target of the robust design review (N/m): the band stiffness that the 5 % quantile of
    /// the machined screws must reach; the report names the coarsest grade IT5-IT9 whose robust
    /// optimum meets it (`optimise --robust --target-stiffness` overrides it for one run,
    /// docs/robust.md). Default 150 N/um: 98 % of the default nominal optimum (153 N/um), so
    /// the spread of the machining errors may cost at most 2 % of the nominal stiffness.
    pub target_stiffness: f64,
    /// Catalogue static axial load rating C_0a (N); computed from the 4.2 GPa criterion when
    /// absent (`ratings`, A62).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_load_rating: Option<f64>,
    /// Reliability of the rated life, 0.90 to 0.99. Default 0.90 (L10).
    pub reliability: f64,
    /// Minimum static safety s0 = C_0a / F_max. Default 2: roller-screw catalogues ask 1 to 2
    /// for smooth running and 2 to 3 under shock; 2 keeps the peak pressure under the duty's
    /// largest load at (1/2)^(1/3) = 79 % of the static criterion.
    pub min_static_safety: f64,
    /// Largest peak Hertz pressure under the duty's largest load (Pa). Default 4.2 GPa, the
    /// static criterion (ISO 76) itself.
    pub max_contact_pressure: f64,
    /// Minimum ratio of the Euler buckling load to the duty's largest compressive load.
    /// Default 2: screw-drive catalogues rate the admissible axial load at half the Euler load.
    pub min_buckling_margin: f64,
    /// Minimum ratio of the admissible speed (the lower of the whirling speed and the d n
    /// limit) to the duty's largest speed. Default 1.25: catalogues admit 80 % of the critical
    /// speed.
    pub min_speed_margin: f64,
    /// Speed limit d_0 n of the screw (mm rpm, d_0 the screw diameter in mm, n in rpm).
    /// Default 150 000: the upper end of roller-screw catalogue limits (ball screws 50 000 to
    /// 150 000), a lubrication and roller-guidance bound the model does not compute.
    pub max_dn: f64,
}

impl Default for DesignLimits {
    fn default() -> Self {
        DesignLimits {
            mean_load: 0.0,
            load_amplitude: 5_000.0,
            band_low: 50.0,
            band_high: 500.0,
            band_points: 5,
            speed: 62.8,
            max_drag_torque: 2.0,
            max_drag_power: 150.0,
            dynamic_load_rating: 60_000.0,
            preload_ceiling_ratio: 0.1,
            min_life: 1e9,
            min_clearance: 2e-6,
            max_lost_motion: 20e-6,
            error_quantile: 3.0,
            lift_off_margin: 1.0,
            branch: BranchChoice::Best,
            target_stiffness: 150e6,
            static_load_rating: None,
            reliability: 0.9,
            min_static_safety: 2.0,
            max_contact_pressure: 4.2e9,
            min_buckling_margin: 2.0,
            min_speed_margin: 1.25,
            max_dn: 150_000.0,
        }
    }
}

fn field(name: &str) -> String {
    format!("design_limits.{name}")
}

fn finite(name: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::bad(field(name), format!("{v} is not finite")))
    }
}

fn within(name: &str, v: f64, lo: f64, hi: f64, lo_open: bool, unit: &str) -> Result<()> {
    finite(name, v)?;
    let low_ok = if lo_open { v > lo } else { v >= lo };
    if !low_ok || v > hi {
        let open = if lo_open { "(" } else { "[" };
        return Err(Error::bad(
            field(name),
            format!("{v} {unit} must lie in {open}{lo}, {hi}]"),
        ));
    }
    Ok(())
}

/// Checks every field of the table on its own (ranges, band order). Feasibility of the limits
/// together is the optimiser's business: it is decided by the conic solver.
pub fn validate(d: &DesignLimits) -> Result<()> {
    within("mean_load", d.mean_load, -1e7, 1e7, false, "N")?;
    within("load_amplitude", d.load_amplitude, 0.0, 1e7, true, "N")?;
    within("band_low", d.band_low, 0.0, 1e5, true, "Hz")?;
    within("band_high", d.band_high, 0.0, 1e5, true, "Hz")?;
    if d.band_high < d.band_low {
        return Err(Error::bad(
            field("band_high"),
            format!("{} Hz is below band_low = {} Hz", d.band_high, d.band_low),
        ));
    }
    if d.band_points == 0 || d.band_points > 50 {
        return Err(Error::bad(
            field("band_points"),
            format!("{} must lie in 1..=50", d.band_points),
        ));
    }
    if d.band_points > 1 && d.band_high == d.band_low {
        return Err(Error::bad(
            field("band_high"),
            "equals band_low: give band_points = 1 for a single frequency",
        ));
    }
    within("speed", d.speed, 0.0, 1e4, true, "rad/s")?;
    within("max_drag_torque", d.max_drag_torque, 0.0, 1e5, true, "N m")?;
    within("max_drag_power", d.max_drag_power, 0.0, 1e7, true, "W")?;
    within(
        "dynamic_load_rating",
        d.dynamic_load_rating,
        0.0,
        1e8,
        true,
        "N",
    )?;
    within(
        "preload_ceiling_ratio",
        d.preload_ceiling_ratio,
        0.0,
        1.0,
        true,
        "",
    )?;
    within("min_life", d.min_life, 0.0, 1e15, true, "rev")?;
    if let Some(c) = d.static_load_rating {
        within("static_load_rating", c, 0.0, 1e9, true, "N")?;
    }
    // The ratings' limits (issue 28): (key, value, low, high, low end open, unit).
    for (key, v, lo, hi, open, unit) in [
        ("reliability", d.reliability, 0.9, 0.99, false, "(share)"),
        (
            "min_static_safety",
            d.min_static_safety,
            0.0,
            100.0,
            false,
            "(ratio)",
        ),
        (
            "max_contact_pressure",
            d.max_contact_pressure,
            0.0,
            1e11,
            true,
            "Pa",
        ),
        (
            "min_buckling_margin",
            d.min_buckling_margin,
            0.0,
            100.0,
            false,
            "(ratio)",
        ),
        (
            "min_speed_margin",
            d.min_speed_margin,
            0.0,
            100.0,
            false,
            "(ratio)",
        ),
    ] {
        within(key, v, lo, hi, open, unit)?;
    }
    within("max_dn", d.max_dn, 0.0, 1e7, true, "mm rpm")?;
    within("min_clearance", d.min_clearance, 0.0, 1e-3, false, "m")?;
    within("max_lost_motion", d.max_lost_motion, 0.0, 4e-3, true, "m")?;
    within("error_quantile", d.error_quantile, 0.0, 10.0, false, "")?;
    within("lift_off_margin", d.lift_off_margin, 0.0, 10.0, false, "")?;
    within(
        "target_stiffness",
        d.target_stiffness,
        0.0,
        1e12,
        true,
        "N/m",
    )?;
    Ok(())
}

/// The `[operating_point]` config table (issue 26): the load cycle, speed and band at which every
/// study of the report and the optimiser runs. Every field optional; a missing one comes from
/// `[design_limits]` when the config has that table, else from the rule of
/// [`crate::optimise::operating`] (docs/model.md A56). All values SI.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OperatingInput {
    /// Mean axial load F_m (N).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_load: Option<f64>,
    /// Load amplitude F0 of the harmonic load cycle (N).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_amplitude: Option<f64>,
    /// Screw speed (rad/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// Lower end of the stiffness band (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band_low: Option<f64>,
    /// Upper end of the stiffness band (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band_high: Option<f64>,
}

/// Checks each given field of `[operating_point]` on its own, with the ranges of the same
/// fields of `[design_limits]`.
pub fn validate_operating(o: &OperatingInput) -> Result<()> {
    let f = |name: &str| format!("operating_point.{name}");
    let check = |name: &str, v: Option<f64>, lo: f64, hi: f64, lo_open: bool, unit: &str| {
        let Some(v) = v else { return Ok(()) };
        let low_ok = if lo_open { v > lo } else { v >= lo };
        if !v.is_finite() || !low_ok || v > hi {
            let open = if lo_open { "(" } else { "[" };
            return Err(Error::bad(
                f(name),
                format!("{v} {unit} must lie in {open}{lo}, {hi}]"),
            ));
        }
        Ok(())
    };
    check("mean_load", o.mean_load, -1e7, 1e7, false, "N")?;
    check("load_amplitude", o.load_amplitude, 0.0, 1e7, true, "N")?;
    check("speed", o.speed, 0.0, 1e4, true, "rad/s")?;
    check("band_low", o.band_low, 0.0, 1e5, true, "Hz")?;
    check("band_high", o.band_high, 0.0, 1e5, true, "Hz")?;
    if let (Some(lo), Some(hi)) = (o.band_low, o.band_high) {
        if hi <= lo {
            return Err(Error::bad(
                f("band_high"),
                format!("{hi} Hz is not above band_low = {lo} Hz"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips() {
        let d = DesignLimits::default();
        validate(&d).unwrap();
        let text = toml::to_string(&d).unwrap();
        assert_eq!(toml::from_str::<DesignLimits>(&text).unwrap(), d);
    }

    #[test]
    fn bad_fields_are_named() {
        let d = DesignLimits {
            band_high: 10.0,
            ..Default::default()
        };
        assert!(validate(&d)
            .unwrap_err()
            .to_string()
            .starts_with("design_limits.band_high"));
        let d = DesignLimits {
            preload_ceiling_ratio: 1.5,
            ..Default::default()
        };
        assert!(validate(&d)
            .unwrap_err()
            .to_string()
            .starts_with("design_limits.preload_ceiling_ratio"));
        assert!(toml::from_str::<DesignLimits>("bogus = 1").is_err());
    }
}
