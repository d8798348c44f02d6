//! The FMU's variables: one table, read by `modelDescription.xml` ([`super::xml`]) and by the
//! instance ([`super::instance`]), so the two can never disagree on a name, a value reference,
//! a unit or a range.

use crate::params::Inputs;

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `fmi2Real` (f64).
    Real,
    /// `fmi2Integer` (32-bit signed).
    Integer,
    /// `fmi2Boolean`.
    Boolean,
}

/// FMI causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialisation, fixed afterwards (`variability="fixed"`).
    Parameter,
    /// Set by the host before each `fmi2DoStep` (`variability="continuous"`), held over the step.
    Input,
    /// Computed by the FMU at each communication point.
    Output,
}

/// What an output reports (the instance computes it from the state).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// Nut axial displacement u_N (m).
    NutPosition,
    /// Nut velocity p_N / m_N (m/s).
    NutVelocity,
    /// Screw angular velocity omega_S (rad/s).
    ScrewSpeed,
    /// Axial deformation x = (L / 2 pi) theta_in - u_N (m).
    Deformation,
    /// Friction force sum over rollers of F_L + F_rr,SR + F_rr,RN (N).
    FrictionForce,
    /// Friction torque on the screw T_f (N m).
    FrictionTorque,
    /// Number of thread flanks in contact (count).
    FlanksInContact,
}

/// Where a variable's value lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A field of [`Inputs`] (a parameter).
    Config(Field),
    /// Screw speed input omega_in (rad/s).
    OmegaIn,
    /// Axial force input F_a (N).
    AxialForce,
    /// An output.
    Out(Output),
}

/// The config fields an FMU parameter sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// `clearance` (m).
    Clearance,
    /// `preload` (N).
    Preload,
    /// `sd` (m).
    Sd,
    /// `seed`.
    Seed,
    /// `slide_roll`.
    SlideRoll,
    /// `load_mass` (kg).
    LoadMass,
    /// `friction` (on/off).
    Friction,
    /// `lugre_vs` (m/s).
    LugreVs,
    /// `lugre_k0` (N/m).
    LugreK0,
    /// `lugre_k1` (N s/m).
    LugreK1,
    /// `lugre_k2` (N s/m).
    LugreK2,
    /// `mu_c`.
    MuC,
    /// `mu_s`.
    MuS,
    /// `mu_r`.
    MuR,
}

impl Field {
    /// The field's value in `inp`, as an f64 (a seed is exact up to 2^53, booleans 0 or 1).
    pub fn get(self, inp: &Inputs) -> f64 {
        match self {
            Field::Clearance => inp.clearance,
            Field::Preload => inp.preload,
            Field::Sd => inp.sd,
            Field::Seed => inp.seed as f64,
            Field::SlideRoll => inp.slide_roll,
            Field::LoadMass => inp.load_mass,
            Field::Friction => f64::from(u8::from(inp.friction)),
            Field::LugreVs => inp.lugre_vs,
            Field::LugreK0 => inp.lugre_k0,
            Field::LugreK1 => inp.lugre_k1,
            Field::LugreK2 => inp.lugre_k2,
            Field::MuC => inp.mu_c,
            Field::MuS => inp.mu_s,
            Field::MuR => inp.mu_r,
        }
    }

    /// Writes `v` into `inp` (a seed or boolean already checked to be integral).
    pub fn set(self, inp: &mut Inputs, v: f64) {
        match self {
            Field::Clearance => inp.clearance = v,
            Field::Preload => inp.preload = v,
            Field::Sd => inp.sd = v,
            Field::Seed => inp.seed = v as u64,
            Field::SlideRoll => inp.slide_roll = v,
            Field::LoadMass => inp.load_mass = v,
            Field::Friction => inp.friction = v != 0.0,
            Field::LugreVs => inp.lugre_vs = v,
            Field::LugreK0 => inp.lugre_k0 = v,
            Field::LugreK1 => inp.lugre_k1 = v,
            Field::LugreK2 => inp.lugre_k2 = v,
            Field::MuC => inp.mu_c = v,
            Field::MuS => inp.mu_s = v,
            Field::MuR => inp.mu_r = v,
        }
    }
}

/// One variable of the FMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// Name, as in `modelDescription.xml` (config fields keep their config names).
    pub name: &'static str,
    /// Value reference (unique over all types).
    pub vr: u32,
    /// Base type.
    pub kind: Kind,
    /// Causality.
    pub causality: Causality,
    /// Unit (one of [`UNITS`]), empty for a count or a flag.
    pub unit: &'static str,
    /// Description written into the XML.
    pub description: &'static str,
    /// Declared minimum (same unit), checked again by the parameter resolution.
    pub min: Option<f64>,
    /// Declared maximum (same unit).
    pub max: Option<f64>,
    /// Where the value lives.
    pub role: Role,
}

/// Largest seed an FMI Integer carries (2^31 - 1).
pub const SEED_MAX: f64 = 2_147_483_647.0;

// One row of the table: a constructor keeps the 23 rows on one line each.
#[allow(clippy::too_many_arguments)]
const fn var(
    name: &'static str,
    vr: u32,
    kind: Kind,
    causality: Causality,
    unit: &'static str,
    description: &'static str,
    range: (Option<f64>, Option<f64>),
    role: Role,
) -> Variable {
    Variable {
        name,
        vr,
        kind,
        causality,
        unit,
        description,
        min: range.0,
        max: range.1,
        role,
    }
}

use Causality::{Input as In, Output as Outp, Parameter as Par};
use Kind::{Boolean, Integer, Real};

/// Every variable, inputs first, then outputs, then parameters. The ranges mirror those of
/// `Params::resolve`, which checks them again (with the strict bounds, for example a positive
/// Stribeck velocity) when the instance initialises.
pub const VARIABLES: [Variable; 23] = [
    var("omega_in", 0, Real, In, "rad/s", "Motor (screw input) speed, flow source Sf of region a; held over each communication step", (Some(-1e4), Some(1e4)), Role::OmegaIn),
    var("F_a", 1, Real, In, "N", "Axial load on the nut, effort source Se of region e, positive opposing positive nut travel; held over each communication step", (Some(-1e7), Some(1e7)), Role::AxialForce),
    var("x_nut", 10, Real, Outp, "m", "Nut axial displacement u_N, 0 for the unloaded assembly at theta_in = 0 (the initial equilibrium under F_a has u_N = -x)", (None, None), Role::Out(Output::NutPosition)),
    var("v_nut", 11, Real, Outp, "m/s", "Nut axial velocity", (None, None), Role::Out(Output::NutVelocity)),
    var("omega_s", 12, Real, Outp, "rad/s", "Screw angular velocity (after the torsion spring K1)", (None, None), Role::Out(Output::ScrewSpeed)),
    var("x", 13, Real, Outp, "m", "Axial deformation x = (L/2pi) theta_in - u_N: kinematic nut travel minus actual (docs/model.md)", (None, None), Role::Out(Output::Deformation)),
    var("F_friction", 14, Real, Outp, "N", "Friction force, sum over rollers of LuGre sliding and rolling resistance at both contacts", (None, None), Role::Out(Output::FrictionForce)),
    var("T_friction", 15, Real, Outp, "N.m", "Friction torque on the screw", (None, None), Role::Out(Output::FrictionTorque)),
    var("flanks_in_contact", 16, Integer, Outp, "", "Thread flanks in contact over every roller, thread and both interfaces (0 to 4 N n)", (None, None), Role::Out(Output::FlanksInContact)),
    var("clearance", 100, Real, Par, "m", "Unilateral clearance per flank b; 0 when preloaded", (Some(0.0), Some(1e-3)), Role::Config(Field::Clearance)),
    var("preload", 101, Real, Par, "N", "Internal preload force per interface P; P > 0 replaces the clearance", (Some(0.0), Some(1e7)), Role::Config(Field::Preload)),
    var("sd", 102, Real, Par, "m", "Machining-error standard deviation S_d (IT5 0.44e-6, IT6 0.75e-6, IT7 1.1e-6)", (Some(0.0), Some(1e-4)), Role::Config(Field::Sd)),
    var("seed", 103, Integer, Par, "", "Seed of the machining-error generator", (Some(0.0), Some(SEED_MAX)), Role::Config(Field::Seed)),
    var("slide_roll", 104, Real, Par, "1", "Slide-roll ratio s at the screw-roller contact, in [0, 1)", (Some(0.0), Some(0.999999)), Role::Config(Field::SlideRoll)),
    var("load_mass", 105, Real, Par, "kg", "Load mass carried by the nut", (Some(0.0), Some(1e6)), Role::Config(Field::LoadMass)),
    var("friction", 106, Boolean, Par, "", "Friction (LuGre sliding and rolling resistance) on", (None, None), Role::Config(Field::Friction)),
    var("lugre_vs", 107, Real, Par, "m/s", "LuGre Stribeck velocity v_s (positive)", (Some(0.0), Some(10.0)), Role::Config(Field::LugreVs)),
    var("lugre_k0", 108, Real, Par, "N/m", "LuGre bristle stiffness k0 (positive)", (Some(0.0), Some(1e12)), Role::Config(Field::LugreK0)),
    var("lugre_k1", 109, Real, Par, "N.s/m", "LuGre bristle damping k1", (Some(0.0), Some(1e9)), Role::Config(Field::LugreK1)),
    var("lugre_k2", 110, Real, Par, "N.s/m", "LuGre viscous friction k2", (Some(0.0), Some(1e9)), Role::Config(Field::LugreK2)),
    var("mu_c", 111, Real, Par, "1", "Coulomb friction coefficient", (Some(0.0), Some(2.0)), Role::Config(Field::MuC)),
    var("mu_s", 112, Real, Par, "1", "Static friction coefficient", (Some(0.0), Some(2.0)), Role::Config(Field::MuS)),
    var("mu_r", 113, Real, Par, "1", "Rolling-resistance coefficient", (Some(0.0), Some(2.0)), Role::Config(Field::MuR)),
];

/// Units used by [`VARIABLES`], with their SI base-unit exponents (kg, m, s, rad) for the
/// XML's `UnitDefinitions`; "1" is dimensionless.
pub const UNITS: [(&str, [i32; 4]); 9] = [
    ("m", [0, 1, 0, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("rad/s", [0, 0, -1, 1]),
    ("N", [1, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("N/m", [1, 0, -2, 0]),
    ("N.s/m", [1, 0, -1, 0]),
    ("kg", [1, 0, 0, 0]),
    ("1", [0, 0, 0, 0]),
];

/// The variable with value reference `vr` and base type `kind`, with its index in
/// [`VARIABLES`].
pub fn lookup(vr: u32, kind: Kind) -> Option<(usize, &'static Variable)> {
    VARIABLES
        .iter()
        .enumerate()
        .find(|(_, v)| v.vr == vr && v.kind == kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_unique_and_units_defined() {
        for (i, a) in VARIABLES.iter().enumerate() {
            for b in &VARIABLES[i + 1..] {
                assert_ne!(a.vr, b.vr, "{} and {}", a.name, b.name);
                assert_ne!(a.name, b.name);
            }
            assert!(
                a.unit.is_empty() || UNITS.iter().any(|(u, _)| *u == a.unit),
                "{}",
                a.unit
            );
        }
    }

    #[test]
    fn every_parameter_round_trips_through_the_inputs() {
        let mut inp = Inputs::default();
        for v in &VARIABLES {
            if let Role::Config(f) = v.role {
                let x = if v.kind == Kind::Boolean { 0.0 } else { 7.0 };
                f.set(&mut inp, x);
                assert_eq!(f.get(&inp), x, "{}", v.name);
            }
        }
    }
}
