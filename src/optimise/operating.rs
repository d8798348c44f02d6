//! The operating point of a design review (issue 26, docs/model.md A56): the load cycle
//! F_m + F0 sin(2 pi f t), the screw speed and the stiffness band at which the report's studies
//! (static stiffness, modes, load sharing, thread network, life, tornado, optimiser, robust
//! design) and the `optimise` command run.
//!
//! Each value comes from the first of: the config's `[operating_point]`; the same key set in
//! its `[design_limits]` table (the optimiser's design load and band, as before issue 26); a
//! rule from the screw itself. The rule's load is the default review's 5 kN amplitude (a twelfth of the default
//! dynamic load rating) scaled by the screw's contact capacity N n d_R^2 like every paper load
//! (A19), zero mean (a reversing load); on the paper's own assembly it is exactly the
//! `[design_limits]` default. The band ends below the assembly's first mode at the peak load:
//! its upper end is the default 500 Hz or [`BAND_MODE_FRACTION`] of that mode, whichever is
//! lower, its lower end the default 50 Hz or a tenth of the upper end. A band the user gives
//! is kept; when it reaches the first mode the result carries a warning naming the mode.

use super::limits::DesignLimits;
use crate::error::Result;
use crate::model::Model;
use crate::params::Params;
use serde::Serialize;

/// Share of the first mode at which the default band ends: at f1/3 the single-mode dynamic
/// amplification 1/(1 - (f/f1)^2) is 1.125, so the band stiffness is within 12.5 % of the
/// quasi-static stiffness and measures the screw, not the carriage's inertia.
pub const BAND_MODE_FRACTION: f64 = 1.0 / 3.0;

/// Where a value of the operating point came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// The config's `[operating_point]` table.
    OperatingPoint,
    /// The config's `[design_limits]` table.
    DesignLimits,
    /// The rule of this module (no table gave it).
    Rule,
}

impl Source {
    /// The words the report uses.
    pub fn describe(self) -> &'static str {
        match self {
            Source::OperatingPoint => "[operating_point]",
            Source::DesignLimits => "[design_limits]",
            Source::Rule => "the rule of docs/model.md A56",
        }
    }
}

/// The resolved operating point (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OperatingPoint {
    /// Mean axial load F_m (N).
    pub mean_load: f64,
    /// Load amplitude F0 (N).
    pub load_amplitude: f64,
    /// Screw speed (rad/s).
    pub speed: f64,
    /// Lower end of the stiffness band (Hz).
    pub band_low: f64,
    /// Upper end of the stiffness band (Hz).
    pub band_high: f64,
    /// Lowest oscillatory mode of the held assembly at the peak load |F_m| + F0 (Hz); `None`
    /// when the linearisation could not be made (then the band is not checked against it).
    pub first_mode: Option<f64>,
    /// Where the load cycle came from.
    pub load_source: Source,
    /// Where the band came from.
    pub band_source: Source,
    /// Why the first mode is not known, when it is not.
    pub first_mode_reason: Option<String>,
    /// A band the user gave that reaches the first mode: one line naming the mode.
    pub warnings: Vec<String>,
}

impl OperatingPoint {
    /// Peak load |F_m| + F0 (N): the load of the static studies (stiffness, modes, sharing).
    pub fn peak_load(&self) -> f64 {
        self.mean_load.abs() + self.load_amplitude
    }

    /// The design limits of `p` with this operating point's load, speed and band.
    pub fn limits(&self, p: &Params) -> DesignLimits {
        DesignLimits {
            mean_load: self.mean_load,
            load_amplitude: self.load_amplitude,
            speed: self.speed,
            band_low: self.band_low,
            band_high: self.band_high,
            ..super::limits_of(p)
        }
    }

    /// `p` with its `[design_limits]` set to [`Self::limits`], so that the optimiser and the
    /// robust design read this operating point, and its `[operating_point]` to these values,
    /// so that resolving it again gives them back.
    pub fn apply(&self, p: &Params) -> Result<Params> {
        let mut inp = p.inputs.clone();
        inp.design_limits = Some(self.limits(p));
        inp.operating_point = Some(super::limits::OperatingInput {
            mean_load: Some(self.mean_load),
            load_amplitude: Some(self.load_amplitude),
            speed: Some(self.speed),
            band_low: Some(self.band_low),
            band_high: Some(self.band_high),
        });
        Params::resolve(inp)
    }
}

/// The default review's load amplitude on the screw of `p` (N): the `[design_limits]` default
/// scaled by the contact capacity (A19); exactly the default on the paper's assembly.
pub fn rule_amplitude(p: &Params) -> f64 {
    DesignLimits::default().load_amplitude * crate::params::contact_capacity_scale(&p.inputs)
}

/// The default band below a first mode `f1` (Hz): (low, high).
pub fn rule_band(f1: Option<f64>) -> (f64, f64) {
    let d = DesignLimits::default();
    let high = f1.map_or(d.band_high, |f| d.band_high.min(BAND_MODE_FRACTION * f));
    (d.band_low.min(high / 10.0), high)
}

/// The operating point of `p` (see the module documentation).
pub fn resolve(p: &Params) -> Result<OperatingPoint> {
    let inp = &p.inputs;
    let op = inp.operating_point.clone().unwrap_or_default();
    let dl = inp.design_limits.as_ref();
    let given = |k: &str| dl.is_some() && inp.design_limits_given.contains(k);
    // Load cycle, each value: [operating_point], else the key given in [design_limits], else
    // the rule (zero mean, the scaled default amplitude).
    let from_table = |k: &str, v: fn(&DesignLimits) -> f64| dl.filter(|_| given(k)).map(v);
    let dl_mean = from_table("mean_load", |d| d.mean_load);
    let dl_amp = from_table("load_amplitude", |d| d.load_amplitude);
    let load_source = if op.mean_load.is_some() || op.load_amplitude.is_some() {
        Source::OperatingPoint
    } else if dl_mean.is_some() || dl_amp.is_some() {
        Source::DesignLimits
    } else {
        Source::Rule
    };
    let mean_load = op.mean_load.or(dl_mean).unwrap_or(0.0);
    let load_amplitude = op
        .load_amplitude
        .or(dl_amp)
        .unwrap_or_else(|| rule_amplitude(p));
    let speed = op
        .speed
        .or(from_table("speed", |d| d.speed))
        .unwrap_or(DesignLimits::default().speed);
    let peak = mean_load.abs() + load_amplitude;
    let (first_mode, first_mode_reason) = match first_mode_at(p, peak) {
        Ok(f) => (Some(f), None),
        Err(e) => (None, Some(e.to_string())),
    };
    // Band: given in [operating_point], else given (not defaulted) in [design_limits], else
    // the rule below the first mode.
    let (band_low, band_high, band_source) = if op.band_low.is_some() || op.band_high.is_some() {
        let (lo, hi) = rule_band(first_mode);
        (
            op.band_low
                .unwrap_or(lo.min(op.band_high.unwrap_or(hi) / 10.0)),
            op.band_high.unwrap_or(hi),
            Source::OperatingPoint,
        )
    } else if given("band_low") || given("band_high") {
        let d = dl.expect("given implies the table");
        (d.band_low, d.band_high, Source::DesignLimits)
    } else {
        let (lo, hi) = rule_band(first_mode);
        (lo, hi, Source::Rule)
    };
    let mut warnings = Vec::new();
    if let Some(f1) = first_mode {
        if band_high >= f1 {
            warnings.push(format!(
                "the stiffness band {band_low:.4} - {band_high:.4} Hz ({}) reaches the first mode \
                 of the assembly at {f1:.1} Hz under {:.4} kN: the band stiffness there measures the \
                 moving masses (load_mass {} kg), not the screw; the default band would end at {:.1} Hz",
                band_source.describe(),
                peak * 1e-3,
                inp.load_mass,
                BAND_MODE_FRACTION * f1
            ));
        }
    }
    Ok(OperatingPoint {
        mean_load,
        load_amplitude,
        speed,
        band_low,
        band_high,
        first_mode,
        load_source,
        band_source,
        first_mode_reason,
        warnings,
    })
}

/// Lowest oscillatory mode of the held assembly of `p` under `peak_n` (N), in Hz.
pub fn first_mode_at(p: &Params, peak_n: f64) -> Result<f64> {
    let ts = crate::linear::timescales::held(&Model::new(p, 0), peak_n)?;
    let f = 1.0 / ts.lowest_period_s;
    if f.is_finite() && f > 0.0 {
        Ok(f)
    } else {
        Err(crate::error::Error::bad(
            "operating_point",
            format!("no oscillatory mode of the held assembly under {peak_n} N"),
        ))
    }
}
