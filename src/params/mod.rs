//! The parameter set: inputs (the embedded default of MODEL.md section 4, overridable by a TOML
//! config and by flags), validation, and the resolved set with every derived quantity.
//!
//! Data flows one way: [`Inputs`] (what the user may set) -> [`Params::resolve`] -> [`Params`]
//! (what the model uses). `params --json` prints [`Params::to_inputs`], which is a valid config
//! that resolves to the same set.

mod checks;
mod choices;
mod config;
pub mod errors;
mod serde_units;
pub mod units;
use checks::{
    agrees, at_most, check, non_negative, override_nonneg, override_or, override_tooth, positive,
};
use config::toml_error;
pub use config::KeySet;

pub use choices::{BristleScaling, LoadSharing, Mounting, PreloadMethod, ShaftFixity};
pub use errors::{ErrorComponentInputs, ErrorComponents, ErrorModel, ScrewAlignment};

use crate::contact::hertz;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Machining-error standard deviations (m) of the tolerance grades used by the paper.
pub const GRADES: [(&str, f64); 3] = [("IT5", 0.44e-6), ("IT6", 0.75e-6), ("IT7", 1.1e-6)];

/// Every tolerance grade a config or flag may name: the paper's three ([`GRADES`], its Table 3)
/// and IT8, IT9 extrapolated (MODEL.md section 4: ISO 286 widens each grade about 1.57 times at
/// 18-30 mm, 33 and 52 um, and the paper's S_d is about 0.052 of the ISO width).
pub const ALL_GRADES: [(&str, f64); 5] = [
    GRADES[0],
    GRADES[1],
    GRADES[2],
    ("IT8", 1.7e-6),
    ("IT9", 2.7e-6),
];

/// Parses a machining-error standard deviation: a grade name or a length.
pub fn parse_error_sd(field: &str, s: &str) -> Result<f64> {
    let t = s.trim();
    if let Some((_, v)) = ALL_GRADES.iter().find(|(g, _)| g.eq_ignore_ascii_case(t)) {
        return Ok(*v);
    }
    crate::units::parse_length(field, t)
}

/// Most rollers a screw may have (the validation's bound on `rollers`).
pub const MAX_ROLLERS: usize = 64;

/// Relative tolerance on d_N = d_S + 2 d_R.
pub const DIAMETER_TOLERANCE: f64 = 1e-4;
/// Relative tolerance on n_S = t + 2 (single-start roller).
pub const STARTS_TOLERANCE: f64 = 5e-3;
/// Relative tolerance for derived keys (`lead`, `helix_angle`, `t`) given in a config.
pub const DERIVED_TOLERANCE: f64 = 1e-9;

/// The paper's screw: N n d_R^2 (m^2) of its Table 1 (5 rollers, 20 threads, d_R = 6.5 mm).
pub const PAPER_CONTACT_CAPACITY_M2: f64 = 5.0 * 20.0 * 6.5e-3 * 6.5e-3;

/// The paper's rollers: N (its Table 1).
pub const PAPER_ROLLERS: f64 = 5.0;

/// Everything a user may set. Every field is optional in a config (missing ones take the
/// embedded default); unknown fields are an error. All values SI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Inputs {
    /// Screw pitch diameter d_S (m).
    #[serde(deserialize_with = "serde_units::length")]
    pub d_s: f64,
    /// Roller pitch diameter d_R (m).
    #[serde(deserialize_with = "serde_units::length")]
    pub d_r: f64,
    /// Nut pitch diameter d_N (m), must equal d_S + 2 d_R.
    #[serde(deserialize_with = "serde_units::length")]
    pub d_n: f64,
    /// Thread pitch p (m).
    #[serde(deserialize_with = "serde_units::length")]
    pub pitch: f64,
    /// Number of starts of screw and nut, n_S = n_N = t + 2.
    pub starts_screw: u32,
    /// Engaged threads per roller and interface, n.
    pub threads_per_roller: u32,
    /// Number of rollers N.
    pub rollers: u32,
    /// Contact angle alpha (rad), between the contact normal and the radial plane.
    pub contact_angle: f64,
    /// Lead L = n_S p (m); derived, accepted only when it agrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lead: Option<f64>,
    /// Screw helix angle lambda_S = atan(L / (pi d_S)) (rad); derived, accepted only when it agrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub helix_angle: Option<f64>,
    /// Nut helix angle lambda_N = atan(L / (pi d_N)) (rad); derived, accepted only when it agrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub helix_angle_nut: Option<f64>,
    /// Diameter ratio t = d_S / d_R; derived, accepted only when it agrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,

    /// Unilateral clearance per flank b (m).
    #[serde(deserialize_with = "serde_units::length")]
    pub clearance: f64,
    /// Internal preload force per interface P (N); P > 0 replaces the clearance.
    #[serde(deserialize_with = "serde_units::force")]
    pub preload: f64,
    /// Machining-error standard deviation S_d (m) (IT5 0.44 um, IT6 0.75 um, IT7 1.1 um).
    #[serde(deserialize_with = "serde_units::error_sd")]
    pub sd: f64,
    /// Seed of the ChaCha generator of the machining errors.
    pub seed: u64,
    /// Which machining errors the draws have: `components` (lead, per-roller and eccentricity
    /// errors on top of the per-thread thickness error `sd`, the default) or `paper` (the
    /// thickness error alone). docs/model.md A65.
    pub error_model: ErrorModel,
    /// Lead-accuracy class of ISO 3408-3 (1, 3, 5, 7 or 10) that sets the components' default
    /// magnitudes (`components` only).
    pub accuracy_class: u32,
    /// How the screw sits among the rollers: `floating` (it centres itself, the default) or
    /// `coaxial` (held by stiff supports), for the component model's per-roller errors.
    pub screw_alignment: ScrewAlignment,
    /// The components' standard deviations (`[error_components]`), each defaulting to its
    /// class's value; resolved in `params --json`, absent with `error_model = "paper"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_components: Option<ErrorComponentInputs>,
    /// Slide-roll ratio s at the screw-roller contact.
    pub slide_roll: f64,

    /// Free screw length l between thrust bearing and nut (m).
    #[serde(deserialize_with = "serde_units::length")]
    pub screw_length: f64,
    /// Young's modulus E of screw, rollers and nut (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio nu.
    pub poisson_ratio: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Nut outer diameter (m), the nut being a steel tube of bore d_N and length n p.
    #[serde(deserialize_with = "serde_units::length")]
    pub nut_outer_diameter: f64,
    /// Roller length including its gear rings (m).
    #[serde(deserialize_with = "serde_units::length")]
    pub roller_length: f64,
    /// Load mass carried by the nut (kg).
    pub load_mass: f64,
    /// Thrust-bearing axial stiffness in series with K2 (N/m); 0 means rigid.
    pub thrust_bearing_stiffness: f64,

    /// Axial Hertz stiffness of one screw-roller flank K_S (N/m^1.5); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_contact_screw: Option<f64>,
    /// Axial Hertz stiffness of one roller-nut flank K_N (N/m^1.5); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_contact_nut: Option<f64>,
    /// Torsional stiffness K1 (N m/rad); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_torsion: Option<f64>,
    /// Axial compression stiffness of the screw K2 (N/m), without thrust bearing; computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_compression: Option<f64>,
    /// Nut mass without load (kg); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_nut: Option<f64>,
    /// Mass of one roller (kg); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_roller: Option<f64>,
    /// Lumped axial mass of the screw m_S (kg); computed (a third of the free length) when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_screw_axial: Option<f64>,
    /// Polar inertia of the screw I1 (kg m^2); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia_screw: Option<f64>,
    /// Polar inertia of one roller about its own axis J_R (kg m^2); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia_roller: Option<f64>,
    /// Equivalent screw inertia with the rollers reflected J_eq (kg m^2); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia_screw_eq: Option<f64>,

    /// Damping ratio used for the default dampers (contact, torsion, compression).
    pub damping_ratio: f64,
    /// Damping of one screw-roller flank c (N s/m); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c_contact_screw: Option<f64>,
    /// Damping of one roller-nut flank c (N s/m); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c_contact_nut: Option<f64>,
    /// Torsional damping c1 (N m s/rad); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c_torsion: Option<f64>,
    /// Axial damping of the screw c2 (N s/m); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c_compression: Option<f64>,
    /// Penetration over which a flank's damping ramps in from zero (m).
    pub damping_ramp: f64,

    /// Whether friction (LuGre and rolling resistance) is active.
    pub friction: bool,
    /// Stribeck velocity v_s (m/s).
    pub lugre_vs: f64,
    /// Bristle stiffness k0 (N/m), on the paper's screw (see `bristle_scaling`).
    pub lugre_k0: f64,
    /// Bristle damping k1 (N s/m), on the paper's screw (see `bristle_scaling`).
    pub lugre_k1: f64,
    /// How k0 and k1 carry over to this screw: `capacity` (in proportion to the per-roller
    /// contact capacity n d_R^2, the default) or `fixed` (A50).
    pub bristle_scaling: BristleScaling,
    /// Viscous friction k2 (N s/m).
    pub lugre_k2: f64,
    /// Coulomb friction coefficient mu_c.
    pub mu_c: f64,
    /// Static friction coefficient mu_s.
    pub mu_s: f64,
    /// Rolling-resistance coefficient mu_r.
    pub mu_r: f64,
    /// Normal-force floor of the LuGre regularisation F_n -> sqrt(F_n^2 + floor^2) (N).
    pub normal_force_floor: f64,
    /// Screw speed of the tanh sign regularisation of rolling resistance omega_0 (rad/s).
    pub omega_sign: f64,

    /// How the load is shared over threads: `elastic` (the thread network of `src/network`:
    /// elastic screw, nut and roller bodies and tooth compliance, the default) or `uniform`
    /// (the paper's rigid bodies, every thread carrying the same load apart from its error).
    pub load_sharing: LoadSharing,
    /// Where the screw's load leaves the threaded zone: `same_end` (at the nut's load end,
    /// screw and nut strained in opposite senses as in a bolt and nut, the default) or
    /// `opposite_ends`.
    pub mounting: Mounting,
    /// How a preload is made: `interference` (oversize rollers, every thread loaded on both
    /// flanks, the default) or `double_nut` (two nut halves pushed apart by a spacer).
    pub preload_method: PreloadMethod,
    /// End fixity of the screw shaft for the buckling and whirling checks of `ratings`
    /// (`fixed_fixed`, `fixed_supported`, `supported_supported`, `fixed_free`; default
    /// `fixed_supported`: a fixed thrust-bearing pair at the drive end, a radial bearing at
    /// the other, the common machine-axis mounting).
    pub shaft_fixity: ShaftFixity,
    /// Unsupported shaft length between the end bearings for buckling and whirling (m);
    /// `screw_length` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsupported_length: Option<f64>,
    /// Load-carrying cross-section of the screw at its thread root (m^2); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub area_screw: Option<f64>,
    /// Load-carrying cross-section of the nut ring, thread root to `nut_outer_diameter` (m^2);
    /// computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub area_nut: Option<f64>,
    /// Load-carrying cross-section of a roller core at its thread root (m^2); computed when
    /// absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub area_roller: Option<f64>,
    /// Axial tooth compliance of one screw-roller thread contact, screw and roller teeth in
    /// series (m/N); computed from the tooth model of `contact::tooth` when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tooth_compliance_screw: Option<f64>,
    /// Axial tooth compliance of one roller-nut thread contact, roller and nut teeth in series
    /// (m/N); computed when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tooth_compliance_nut: Option<f64>,

    /// The optimiser's `[design_limits]` table (design load, band and limits); the defaults of
    /// [`crate::optimise::limits::DesignLimits`] when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design_limits: Option<crate::optimise::limits::DesignLimits>,

    /// The `[operating_point]` table (load cycle, speed, band of every study; issue 26). When
    /// absent, [`crate::optimise::operating::resolve`] chooses it (docs/model.md A56).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operating_point: Option<crate::optimise::limits::OperatingInput>,

    /// The annotation groups `inputs`, `derived` and `units` that `params --json` prints beside
    /// the keys: accepted so that its output reads back as a config (the round trip), never
    /// read, never written.
    #[serde(skip_serializing)]
    pub inputs: Option<toml::Value>,
    /// See [`Inputs::inputs`].
    #[serde(skip_serializing)]
    pub derived: Option<toml::Value>,
    /// See [`Inputs::inputs`].
    #[serde(skip_serializing)]
    pub units: Option<toml::Value>,

    /// The keys the config sets in `[design_limits]` (filled by [`Inputs::from_toml`]), so that
    /// the operating point tells a band the user gave from the table's defaults.
    #[serde(skip)]
    pub design_limits_given: KeySet,

    /// The top-level keys the config sets (filled by [`Inputs::from_toml`]; empty for inputs
    /// built in code), so that an error can say a value was defaulted.
    #[serde(skip)]
    pub config_keys: KeySet,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            d_s: 19.5e-3,
            d_r: 6.5e-3,
            d_n: 32.5e-3,
            pitch: 2e-3,
            starts_screw: 5,
            threads_per_roller: 20,
            rollers: 5,
            contact_angle: 45f64.to_radians(),
            lead: None,
            helix_angle: None,
            helix_angle_nut: None,
            t: None,
            clearance: 0.02e-3,
            preload: 0.0,
            sd: GRADES[0].1,
            seed: 1,
            error_model: ErrorModel::Components,
            accuracy_class: 5,
            screw_alignment: ScrewAlignment::Floating,
            error_components: None,
            slide_roll: 0.3,
            screw_length: 0.3,
            youngs_modulus: 210e9,
            poisson_ratio: 0.3,
            density: 7850.0,
            nut_outer_diameter: 48e-3,
            roller_length: 50e-3,
            load_mass: 0.0,
            thrust_bearing_stiffness: 0.0,
            k_contact_screw: None,
            k_contact_nut: None,
            k_torsion: None,
            k_compression: None,
            mass_nut: None,
            mass_roller: None,
            mass_screw_axial: None,
            inertia_screw: None,
            inertia_roller: None,
            inertia_screw_eq: None,
            damping_ratio: 0.05,
            c_contact_screw: None,
            c_contact_nut: None,
            c_torsion: None,
            c_compression: None,
            damping_ramp: 1e-9,
            friction: true,
            lugre_vs: 1e-3,
            lugre_k0: 1e5,
            bristle_scaling: BristleScaling::Capacity,
            lugre_k1: 1e5f64.sqrt(),
            lugre_k2: 0.4,
            mu_c: 0.3,
            mu_s: 0.5,
            mu_r: 0.002,
            normal_force_floor: 1.0,
            omega_sign: 1.0,
            load_sharing: LoadSharing::Elastic,
            mounting: Mounting::SameEnd,
            preload_method: PreloadMethod::Interference,
            shaft_fixity: ShaftFixity::FixedSupported,
            unsupported_length: None,
            area_screw: None,
            area_nut: None,
            area_roller: None,
            tooth_compliance_screw: None,
            tooth_compliance_nut: None,
            design_limits: None,
            operating_point: None,
            inputs: None,
            derived: None,
            units: None,
            design_limits_given: KeySet::default(),
            config_keys: KeySet::default(),
        }
    }
}

/// Run-time overrides from the command line (MODEL/CONTRACT flags).
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `--clearance` (m).
    pub clearance: Option<f64>,
    /// `--preload` (N).
    pub preload: Option<f64>,
    /// `--sd` (m).
    pub sd: Option<f64>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--slide-roll`.
    pub slide_roll: Option<f64>,
}

impl Inputs {
    /// Parses a TOML config; every field optional, unknown fields rejected.
    ///
    /// A config that sets a positive `preload` and no `clearance` preloads the embedded default
    /// (the default clearance is ignored, as a preload replaces it); a config that sets both
    /// non-zero is rejected by [`Params::resolve`].
    pub fn from_toml(text: &str) -> Result<Inputs> {
        let mut inp = toml::from_str::<Inputs>(text).map_err(|e| toml_error(text, &e))?;
        // `params --json`'s annotation groups are read past (the round trip) and not kept.
        (inp.inputs, inp.derived, inp.units) = (None, None, None);
        let table = toml::from_str::<toml::Table>(text).ok();
        inp.design_limits_given = table
            .as_ref()
            .and_then(|t| t.get("design_limits").and_then(|d| d.as_table()))
            .map(|d| KeySet(d.keys().cloned().collect()))
            .unwrap_or_default();
        inp.config_keys = table
            .map(|t| KeySet(t.keys().cloned().collect()))
            .unwrap_or_default();
        if inp.preload > 0.0 {
            let sets_clearance = toml::from_str::<toml::Table>(text)
                .map(|t| t.contains_key("clearance"))
                .unwrap_or(true);
            if !sets_clearance {
                inp.clearance = 0.0;
            }
        }
        Ok(inp)
    }

    /// Applies command-line overrides. A preload flag replaces the configured clearance;
    /// both flags together are bad input.
    pub fn apply(&mut self, o: &Overrides) -> Result<()> {
        for (flag, v) in [
            ("--clearance", o.clearance),
            ("--preload", o.preload),
            ("--sd", o.sd),
        ] {
            if let Some(v) = v {
                if v < 0.0 {
                    return Err(Error::bad(flag, format!("{v} must not be negative")));
                }
            }
        }
        if let (Some(b), Some(p)) = (o.clearance, o.preload) {
            if b > 0.0 && p > 0.0 {
                return Err(Error::bad(
                    "--preload",
                    "a preload replaces the clearance: give --clearance or --preload, not both",
                ));
            }
        }
        if self.clearance > 0.0 && self.preload > 0.0 {
            return Err(Error::bad(
                "preload",
                "the config sets both clearance and preload non-zero; a preload replaces the clearance",
            ));
        }
        if let Some(p) = o.preload {
            self.preload = p;
            if p > 0.0 {
                self.clearance = 0.0;
            }
        }
        if let Some(b) = o.clearance {
            self.clearance = b;
            if b > 0.0 {
                self.preload = 0.0;
            }
        }
        if let Some(v) = o.sd {
            self.sd = v;
        }
        if let Some(v) = o.seed {
            self.seed = v;
        }
        if let Some(v) = o.slide_roll {
            self.slide_roll = v;
        }
        Ok(())
    }
}

/// The resolved parameter set with every derived quantity (SI). Built only by [`Params::resolve`].
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// The inputs with every computed override filled in.
    pub inputs: Inputs,
    /// The inputs as given, before any computed quantity was filled in: the starting point for
    /// a variation of one parameter, so that everything derived from it is recomputed while the
    /// user's own overrides are kept.
    pub given: Inputs,
    /// t = d_S / d_R.
    pub t: f64,
    /// Lead L = n_S p (m).
    pub lead_m: f64,
    /// Screw helix angle (rad).
    pub helix_screw_rad: f64,
    /// Nut helix angle (rad).
    pub helix_nut_rad: f64,
    /// Shear modulus G (Pa).
    pub shear_modulus_pa: f64,
    /// K_S (N/m^1.5).
    pub k_screw: f64,
    /// K_N (N/m^1.5).
    pub k_nut: f64,
    /// K1 (N m/rad).
    pub k1: f64,
    /// K2 in series with the thrust bearing (N/m).
    pub k2_eff: f64,
    /// Nut plus load mass (kg).
    pub m_nut_total: f64,
    /// Roller mass (kg).
    pub m_roller: f64,
    /// Axial screw mass (kg).
    pub m_screw: f64,
    /// J_eq (kg m^2).
    pub j_eq: f64,
    /// Flank damping, screw side (N s/m).
    pub c_screw: f64,
    /// Flank damping, nut side (N s/m).
    pub c_nut: f64,
    /// c1 (N m s/rad).
    pub c1: f64,
    /// c2 (N s/m).
    pub c2: f64,
    /// Load-carrying section of the screw A_S (m^2).
    pub area_screw_m2: f64,
    /// Load-carrying section of the nut ring A_N (m^2).
    pub area_nut_m2: f64,
    /// Load-carrying section of one roller core A_R (m^2).
    pub area_roller_m2: f64,
    /// Tooth compliance of one screw-roller thread contact (m/N).
    pub tooth_screw: f64,
    /// Tooth compliance of one roller-nut thread contact (m/N).
    pub tooth_nut: f64,
    /// LuGre bristle stiffness on this screw (N/m): `lugre_k0` times [`bristle_scale`].
    pub lugre_k0_eff: f64,
    /// LuGre bristle damping on this screw (N s/m): `lugre_k1` times [`bristle_scale`].
    pub lugre_k1_eff: f64,
    /// The machining-error components' sds (all zero with `error_model = "paper"`).
    pub error_components: ErrorComponents,
}

/// The run settings every JSON object echoes (CONTRACT.md): clearance (m), preload (N),
/// machining-error sd (m), seed and slide-roll ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunEcho {
    /// Clearance b (m); 0 when preloaded.
    pub clearance: f64,
    /// Preload P (N).
    pub preload: f64,
    /// Machining-error standard deviation S_d (m).
    pub sd: f64,
    /// Seed of the machining errors.
    pub seed: u64,
    /// Slide-roll ratio s.
    pub slide_roll: f64,
}

impl RunEcho {
    /// The echo as JSON keys, to merge into a command's output object.
    pub fn to_map(&self) -> serde_json::Map<String, serde_json::Value> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => serde_json::Map::new(),
        }
    }
}

/// Hertz compliance and axial stiffness of one flank contact of body radius `r_body_m`.
fn axial_hertz_stiffness(
    inp: &Inputs,
    r_body_m: f64,
    concave: bool,
    helix_rad: f64,
) -> Result<f64> {
    let mat = hertz::Material {
        youngs_modulus_pa: inp.youngs_modulus,
        poisson_ratio: inp.poisson_ratio,
    };
    let curv =
        hertz::thread_contact_curvatures(r_body_m, concave, inp.d_r / 2.0, inp.contact_angle);
    let k = hertz::compliance_hamrock_brewe(&curv, &mat, &mat).map_err(|e| {
        Error::bad(
            if concave {
                "k_contact_nut"
            } else {
                "k_contact_screw"
            },
            e.to_string(),
        )
    })?;
    Ok(crate::contact::flank::axial_stiffness_from_compliance(
        k,
        inp.contact_angle,
        helix_rad,
    ))
}

/// A number for an error message: plain when moderate, exponent form when huge or tiny.
pub fn fmt_num(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// "set" or "not set (its default V is used)" for a key of the config, for error messages.
fn set_or_default(inp: &Inputs, key: &str, default: f64) -> String {
    if inp.config_keys.0.is_empty() || inp.config_keys.contains(key) {
        format!("{key} is set")
    } else {
        format!("{key} is not set, so its default {default} is used")
    }
}

/// Factor from the paper's screw to the screw of `inp` in thread-contact capacity: the ratio of
/// N n d_R^2 to the paper's (A19). Under a load F each of the N n thread contacts carries
/// F / (N n) and its Hertz pressure scales as (Q / R^2)^(1/3) with R proportional to d_R, so
/// loads in proportion to N n d_R^2 give every screw the contact pressure the paper's loads give
/// its own.
pub fn contact_capacity_scale(inp: &Inputs) -> f64 {
    f64::from(inp.rollers) * f64::from(inp.threads_per_roller) * inp.d_r * inp.d_r
        / PAPER_CONTACT_CAPACITY_M2
}

/// Whether `inp` is the paper's assembly (its Table 1 geometry, rollers, threads and contact
/// angle; the carriage mass may differ): the report then runs the paper's experiments at the paper's loads and
/// compares with the paper (issue 26).
pub fn is_paper_assembly(inp: &Inputs) -> bool {
    let d = Inputs::default();
    inp.d_s == d.d_s
        && inp.d_r == d.d_r
        && inp.d_n == d.d_n
        && inp.pitch == d.pitch
        && inp.starts_screw == d.starts_screw
        && inp.threads_per_roller == d.threads_per_roller
        && inp.rollers == d.rollers
        && inp.contact_angle == d.contact_angle
}

/// Factor on the LuGre bristle constants k0, k1 of `inp` (A50): the per-roller contact capacity
/// n d_R^2 over the paper's 20 x (6.5 mm)^2 for `bristle_scaling = "capacity"` (exactly 1 on the
/// paper's screw), 1 for `"fixed"`.
pub fn bristle_scale(inp: &Inputs) -> f64 {
    match inp.bristle_scaling {
        BristleScaling::Capacity => {
            contact_capacity_scale(inp) * PAPER_ROLLERS / f64::from(inp.rollers)
        }
        BristleScaling::Fixed => 1.0,
    }
}

impl Params {
    /// Validates the inputs and computes every derived quantity.
    pub fn resolve(mut inp: Inputs) -> Result<Params> {
        let given = inp.clone();
        if let Some(d) = &inp.design_limits {
            crate::optimise::limits::validate(d)?;
        }
        if let Some(o) = &inp.operating_point {
            crate::optimise::limits::validate_operating(o)?;
        }
        // Sizes.
        for (f, v) in [
            ("d_s", inp.d_s),
            ("d_r", inp.d_r),
            ("d_n", inp.d_n),
            ("pitch", inp.pitch),
            ("screw_length", inp.screw_length),
            ("youngs_modulus", inp.youngs_modulus),
            ("density", inp.density),
            ("nut_outer_diameter", inp.nut_outer_diameter),
            ("roller_length", inp.roller_length),
        ] {
            positive(f, v)?;
        }
        for (f, v, max, what) in [
            ("d_s", inp.d_s, 2.0, "2 m"),
            ("d_r", inp.d_r, 1.0, "1 m"),
            ("d_n", inp.d_n, 4.0, "4 m"),
            ("pitch", inp.pitch, 0.1, "0.1 m"),
            ("screw_length", inp.screw_length, 50.0, "50 m"),
            ("youngs_modulus", inp.youngs_modulus, 2e12, "2e12 Pa"),
            ("density", inp.density, 3e4, "3e4 kg/m^3"),
            ("clearance", inp.clearance, 1e-3, "1 mm"),
            ("preload", inp.preload, 1e7, "1e7 N"),
            ("sd", inp.sd, 1e-4, "0.1 mm"),
            ("load_mass", inp.load_mass, 1e6, "1e6 kg"),
        ] {
            at_most(f, v, max, what)?;
        }
        check(
            "poisson_ratio",
            inp.poisson_ratio,
            inp.poisson_ratio > -1.0 && inp.poisson_ratio < 0.5,
            "must lie in (-1, 0.5)",
        )?;
        check(
            "contact_angle",
            inp.contact_angle,
            inp.contact_angle > 0.0 && inp.contact_angle < PI / 2.0,
            "rad must lie strictly between 0 and pi/2",
        )?;
        non_negative("clearance", inp.clearance)?;
        non_negative("preload", inp.preload)?;
        if let Some(l) = inp.unsupported_length {
            positive("unsupported_length", l)?;
            at_most("unsupported_length", l, 50.0, "50 m")?;
        }
        non_negative("sd", inp.sd)?;
        non_negative("load_mass", inp.load_mass)?;
        non_negative("thrust_bearing_stiffness", inp.thrust_bearing_stiffness)?;
        check(
            "slide_roll",
            inp.slide_roll,
            (0.0..1.0).contains(&inp.slide_roll),
            "must lie in [0, 1)",
        )?;
        check(
            "damping_ratio",
            inp.damping_ratio,
            (0.0..=2.0).contains(&inp.damping_ratio),
            "must lie in [0, 2]",
        )?;
        positive("damping_ramp", inp.damping_ramp)?;
        at_most("damping_ramp", inp.damping_ramp, 1e-6, "1 um")?;
        for (f, v) in [
            ("lugre_vs", inp.lugre_vs),
            ("lugre_k0", inp.lugre_k0),
            ("normal_force_floor", inp.normal_force_floor),
            ("omega_sign", inp.omega_sign),
        ] {
            positive(f, v)?;
        }
        for (f, v) in [
            ("lugre_k1", inp.lugre_k1),
            ("lugre_k2", inp.lugre_k2),
            ("mu_c", inp.mu_c),
            ("mu_s", inp.mu_s),
            ("mu_r", inp.mu_r),
        ] {
            non_negative(f, v)?;
        }
        for (f, v) in [("mu_c", inp.mu_c), ("mu_s", inp.mu_s), ("mu_r", inp.mu_r)] {
            at_most(f, v, 2.0, "2")?;
        }
        for (f, v, max, what) in [
            ("lugre_vs", inp.lugre_vs, 10.0, "10 m/s"),
            ("lugre_k0", inp.lugre_k0, 1e12, "1e12 N/m"),
            ("lugre_k1", inp.lugre_k1, 1e9, "1e9 N s/m"),
            ("lugre_k2", inp.lugre_k2, 1e9, "1e9 N s/m"),
            ("normal_force_floor", inp.normal_force_floor, 1e3, "1e3 N"),
            ("omega_sign", inp.omega_sign, 1e3, "1e3 rad/s"),
            ("nut_outer_diameter", inp.nut_outer_diameter, 8.0, "8 m"),
            ("roller_length", inp.roller_length, 5.0, "5 m"),
            (
                "thrust_bearing_stiffness",
                inp.thrust_bearing_stiffness,
                1e13,
                "1e13 N/m",
            ),
        ] {
            at_most(f, v, max, what)?;
        }
        if inp.clearance > 0.0 && inp.preload > 0.0 {
            return Err(Error::bad(
                "preload",
                "clearance and preload both non-zero; a preload replaces the clearance",
            ));
        }
        // Counts.
        if inp.rollers == 0 || inp.rollers as usize > MAX_ROLLERS {
            return Err(Error::bad(
                "rollers",
                format!("{} must lie in 1..={MAX_ROLLERS}", inp.rollers),
            ));
        }
        if inp.threads_per_roller == 0 || inp.threads_per_roller > 500 {
            return Err(Error::bad(
                "threads_per_roller",
                format!("{} must lie in 1..=500", inp.threads_per_roller),
            ));
        }
        if inp.starts_screw == 0 || inp.starts_screw > 100 {
            return Err(Error::bad(
                "starts_screw",
                format!("{} must lie in 1..=100", inp.starts_screw),
            ));
        }
        // Geometry consistency.
        let d_n_expected = inp.d_s + 2.0 * inp.d_r;
        if (inp.d_n - d_n_expected).abs() > DIAMETER_TOLERANCE * d_n_expected {
            return Err(Error::bad(
                "d_n",
                format!(
                    "{} m disagrees with d_s + 2 d_r = {} m (tolerance {:.0e} relative; {}, {}, \
                     {}): set d_n = {} or change d_s, d_r",
                    inp.d_n,
                    d_n_expected,
                    DIAMETER_TOLERANCE,
                    set_or_default(&inp, "d_n", Inputs::default().d_n),
                    set_or_default(&inp, "d_s", Inputs::default().d_s),
                    set_or_default(&inp, "d_r", Inputs::default().d_r),
                    d_n_expected
                ),
            ));
        }
        let t = inp.d_s / inp.d_r;
        let n_s = inp.starts_screw as f64;
        if (n_s - (t + 2.0)).abs() > STARTS_TOLERANCE * (t + 2.0) {
            return Err(Error::bad(
                "starts_screw",
                format!(
                    "{} disagrees with t + 2 = {:.4} for a single-start roller (t = d_s / d_r, \
                     tolerance {:.1} %; {}): set starts_screw = {} or change d_s, d_r",
                    inp.starts_screw,
                    t + 2.0,
                    STARTS_TOLERANCE * 100.0,
                    set_or_default(
                        &inp,
                        "starts_screw",
                        f64::from(Inputs::default().starts_screw)
                    ),
                    (t + 2.0).round()
                ),
            ));
        }
        if inp.nut_outer_diameter <= inp.d_n {
            return Err(Error::bad(
                "nut_outer_diameter",
                format!(
                    "{} m must exceed d_n = {} m",
                    inp.nut_outer_diameter, inp.d_n
                ),
            ));
        }
        let lead = n_s * inp.pitch;
        let helix_s = (lead / (PI * inp.d_s)).atan();
        let helix_n = (lead / (PI * inp.d_n)).atan();
        agrees(
            "lead",
            inp.lead,
            lead,
            &format!(
                "lead = starts_screw x pitch = {} x {} m",
                inp.starts_screw, inp.pitch
            ),
        )?;
        agrees(
            "helix_angle",
            inp.helix_angle,
            helix_s,
            "helix_angle = atan(lead / (pi d_s))",
        )?;
        agrees(
            "helix_angle_nut",
            inp.helix_angle_nut,
            helix_n,
            "helix_angle_nut = atan(lead / (pi d_n))",
        )?;
        agrees("t", inp.t, t, "t = d_s / d_r")?;
        inp.lead = Some(lead);
        inp.helix_angle = Some(helix_s);
        inp.helix_angle_nut = Some(helix_n);
        inp.t = Some(t);

        // Elastic elements.
        let e = inp.youngs_modulus;
        let g = e / (2.0 * (1.0 + inp.poisson_ratio));
        let l = inp.screw_length;
        let k_screw = override_or(
            "k_contact_screw",
            inp.k_contact_screw,
            axial_hertz_stiffness(&inp, inp.d_s / 2.0, false, helix_s)?,
        )?;
        let k_nut = override_or(
            "k_contact_nut",
            inp.k_contact_nut,
            axial_hertz_stiffness(&inp, inp.d_n / 2.0, true, helix_n)?,
        )?;
        let k1 = override_or(
            "k_torsion",
            inp.k_torsion,
            PI * g * inp.d_s.powi(4) / (32.0 * l),
        )?;
        let k2 = override_or(
            "k_compression",
            inp.k_compression,
            PI * inp.d_s.powi(2) * e / (4.0 * l),
        )?;
        let k2_eff = if inp.thrust_bearing_stiffness > 0.0 {
            1.0 / (1.0 / k2 + 1.0 / inp.thrust_bearing_stiffness)
        } else {
            k2
        };

        // Masses and inertias.
        let rho = inp.density;
        let nut_length = inp.threads_per_roller as f64 * inp.pitch;
        let m_nut = override_or(
            "mass_nut",
            inp.mass_nut,
            rho * PI / 4.0 * (inp.nut_outer_diameter.powi(2) - inp.d_n.powi(2)) * nut_length,
        )?;
        let m_roller = override_or(
            "mass_roller",
            inp.mass_roller,
            rho * PI / 4.0 * inp.d_r.powi(2) * inp.roller_length,
        )?;
        let m_screw = override_or(
            "mass_screw_axial",
            inp.mass_screw_axial,
            rho * PI / 4.0 * inp.d_s.powi(2) * l / 3.0,
        )?;
        let i_screw = override_or(
            "inertia_screw",
            inp.inertia_screw,
            rho * PI * inp.d_s.powi(4) / 32.0 * l,
        )?;
        let j_roller = override_or(
            "inertia_roller",
            inp.inertia_roller,
            m_roller * inp.d_r.powi(2) / 8.0,
        )?;
        let kin = crate::geometry::Kinematics::new(t, lead);
        let r_c = (inp.d_s + inp.d_r) / 2.0;
        let nr = inp.rollers as f64;
        let j_eq = override_or(
            "inertia_screw_eq",
            inp.inertia_screw_eq,
            i_screw
                + nr * m_roller * r_c.powi(2) * kin.planet_ratio().powi(2)
                + nr * j_roller * kin.roller_abs_spin_ratio().powi(2),
        )?;

        // Damping.
        let z = inp.damping_ratio;
        let flank_c =
            |k: f64| 2.0 * z * (1.5 * k.powf(2.0 / 3.0) * 10f64.powf(1.0 / 3.0) * m_roller).sqrt();
        let c_screw = override_nonneg("c_contact_screw", inp.c_contact_screw, flank_c(k_screw))?;
        let c_nut = override_nonneg("c_contact_nut", inp.c_contact_nut, flank_c(k_nut))?;
        let c1 = override_nonneg("c_torsion", inp.c_torsion, 2.0 * z * (k1 * j_eq).sqrt())?;
        let c2 = override_nonneg(
            "c_compression",
            inp.c_compression,
            2.0 * z * (k2_eff * m_screw).sqrt(),
        )?;

        // Thread network: body sections and tooth compliance (contact::tooth, A21-A23).
        let depth = crate::contact::tooth::root_depth(inp.pitch, inp.contact_angle);
        let (a_s, a_n, a_r) = crate::contact::tooth::sections(
            inp.d_s,
            inp.d_r,
            inp.d_n,
            inp.nut_outer_diameter,
            depth,
        );
        let (c_ts, c_tn) = crate::contact::tooth::contact_compliances(
            crate::contact::tooth::Diameters {
                screw: inp.d_s,
                roller: inp.d_r,
                nut: inp.d_n,
            },
            inp.rollers as usize,
            inp.pitch,
            inp.contact_angle,
            e,
            inp.poisson_ratio,
        );
        let area_screw = override_or("area_screw", inp.area_screw, a_s)?;
        let area_nut = override_or("area_nut", inp.area_nut, a_n)?;
        let area_roller = override_or("area_roller", inp.area_roller, a_r)?;
        let tooth_screw =
            override_tooth("tooth_compliance_screw", inp.tooth_compliance_screw, c_ts)?;
        let tooth_nut = override_tooth("tooth_compliance_nut", inp.tooth_compliance_nut, c_tn)?;
        for (f, v) in [
            ("area_screw", area_screw),
            ("area_nut", area_nut),
            ("area_roller", area_roller),
        ] {
            check(
                f,
                v,
                v > 0.0,
                "m^2: the thread root leaves no load-carrying section (check the diameters and nut_outer_diameter)",
            )?;
        }
        inp.area_screw = Some(area_screw);
        inp.unsupported_length = Some(inp.unsupported_length.unwrap_or(inp.screw_length));
        let error_components = match inp.error_model {
            ErrorModel::Components => {
                let c = ErrorComponents::resolve(
                    inp.accuracy_class,
                    &inp.error_components.unwrap_or_default(),
                )?;
                inp.error_components = Some(c.as_inputs());
                c
            }
            ErrorModel::Paper => {
                // A config that sets both is a mistake; inputs switched to the paper's model in
                // code (resolved components carried over) just drop them.
                if inp.error_components.is_some() && inp.config_keys.contains("error_components") {
                    return Err(Error::bad(
                        "error_components",
                        "is set, but error_model = \"paper\" has no error components (set error_model = \"components\")",
                    ));
                }
                inp.error_components = None;
                ErrorComponents::default()
            }
        };
        inp.area_nut = Some(area_nut);
        inp.area_roller = Some(area_roller);
        inp.tooth_compliance_screw = Some(tooth_screw);
        inp.tooth_compliance_nut = Some(tooth_nut);

        inp.k_contact_screw = Some(k_screw);
        inp.k_contact_nut = Some(k_nut);
        inp.k_torsion = Some(k1);
        inp.k_compression = Some(k2);
        inp.mass_nut = Some(m_nut);
        inp.mass_roller = Some(m_roller);
        inp.mass_screw_axial = Some(m_screw);
        inp.inertia_screw = Some(i_screw);
        inp.inertia_roller = Some(j_roller);
        inp.inertia_screw_eq = Some(j_eq);
        inp.c_contact_screw = Some(c_screw);
        inp.c_contact_nut = Some(c_nut);
        inp.c_torsion = Some(c1);
        inp.c_compression = Some(c2);

        let bristle = bristle_scale(&inp);
        Ok(Params {
            error_components,
            t,
            lead_m: lead,
            helix_screw_rad: helix_s,
            helix_nut_rad: helix_n,
            shear_modulus_pa: g,
            k_screw,
            k_nut,
            k1,
            k2_eff,
            m_nut_total: m_nut + inp.load_mass,
            m_roller,
            m_screw,
            j_eq,
            c_screw,
            c_nut,
            c1,
            c2,
            area_screw_m2: area_screw,
            area_nut_m2: area_nut,
            area_roller_m2: area_roller,
            tooth_screw,
            tooth_nut,
            lugre_k0_eff: inp.lugre_k0 * bristle,
            lugre_k1_eff: inp.lugre_k1 * bristle,
            inputs: inp,
            given,
        })
    }

    /// The run settings every JSON object echoes. A resolved set never has both a clearance
    /// and a preload (resolve rejects it), so the clearance is already 0 when preloaded.
    pub fn echo(&self) -> RunEcho {
        let i = &self.inputs;
        RunEcho {
            clearance: i.clearance,
            preload: i.preload,
            sd: i.sd,
            seed: i.seed,
            slide_roll: i.slide_roll,
        }
    }

    /// The embedded default (the paper's Table 1 assembly).
    pub fn default_set() -> Params {
        Params::resolve(Inputs::default()).expect("the embedded default is valid")
    }

    /// The resolved set as a config (every computed quantity filled in).
    pub fn to_inputs(&self) -> &Inputs {
        &self.inputs
    }

    /// Kinematic ratios of this geometry.
    pub fn kinematics(&self) -> crate::geometry::Kinematics {
        crate::geometry::Kinematics::new(self.t, self.lead_m)
    }

    /// Number of rollers N.
    pub fn rollers(&self) -> usize {
        self.inputs.rollers as usize
    }

    /// Engaged threads per roller n.
    pub fn threads(&self) -> usize {
        self.inputs.threads_per_roller as usize
    }

    /// The gap offset common to every thread of an interface (m): the clearance b, or the
    /// interference e_0 = -(P / (N n K_j))^(2/3) when preloaded.
    pub fn base_gap_m(&self, k_interface: f64) -> f64 {
        let inp = &self.inputs;
        if inp.preload > 0.0 {
            -(inp.preload / (self.rollers() as f64 * self.threads() as f64 * k_interface))
                .powf(2.0 / 3.0)
        } else {
            inp.clearance
        }
    }
}

/// A given tooth compliance (m/N, zero allowed: rigid teeth) or the computed one.
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_resolves_and_round_trips() {
        let p = Params::default_set();
        let text = toml::to_string(p.to_inputs()).unwrap();
        let back = Params::resolve(Inputs::from_toml(&text).unwrap()).unwrap();
        assert_eq!(back.inputs, p.inputs);
        assert_eq!(
            Params::resolve(back.given.clone()).unwrap().inputs,
            p.inputs
        );
    }

    #[test]
    fn varying_a_given_input_recomputes_what_derives_from_it() {
        let p = Params::default_set();
        let mut g = p.given.clone();
        g.screw_length *= 2.0;
        let q = Params::resolve(g).unwrap();
        assert!((q.k1 / p.k1 - 0.5).abs() < 1e-12, "K1 ~ 1/l");
        // A user override survives the variation.
        let mut g = Inputs {
            k_torsion: Some(1234.0),
            ..Inputs::default()
        };
        g.screw_length *= 2.0;
        assert_eq!(Params::resolve(g).unwrap().k1, 1234.0);
    }

    #[test]
    fn unknown_field_is_named() {
        let e = Inputs::from_toml("bogus = 1").unwrap_err().to_string();
        assert!(e.starts_with("bogus"), "{e}");
    }

    #[test]
    fn unknown_field_in_a_table_is_qualified() {
        let e = Inputs::from_toml("[design_limits]\nbogus = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("design_limits.bogus"), "{e}");
    }

    #[test]
    fn inconsistent_diameters_rejected() {
        let inp = Inputs {
            d_n: 0.04,
            ..Inputs::default()
        };
        assert!(Params::resolve(inp)
            .unwrap_err()
            .to_string()
            .starts_with("d_n"));
    }
}
