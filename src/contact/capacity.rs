//! Load ratings from the geometry (issue 28 item 2): the Lundberg-Palmgren dynamic capacity of
//! every thread-contact surface, the screw's dynamic axial rating C_a from them, and the static
//! rating C_0a from the peak-pressure criterion (docs/model.md A61, A62).
//!
//! **Dynamic capacity (Lundberg & Palmgren 1947).** A surface of a point contact survives N
//! stress cycles with probability S where
//! `ln(1/S) = K tau_0^c N^e z_0^(1-h) a l`: tau_0 = T p_max the orthogonal shear amplitude at
//! depth z_0 = zeta b, a the ellipse's semi-axis across the rolling direction, b the one along
//! it, l the track length, c = 31/3, h = 7/3, e = 10/9. T and zeta depend on b/a through the
//! auxiliary t of `(t^2 - 1)(2t - 1) = (b/a)^2`: `T = (2t - 1)^(1/2) / (2t (t + 1))`,
//! `zeta = 1 / ((t + 1)(2t - 1)^(1/2))`. Since a, b and p_max grow as Q^(1/3), the load Q_c that
//! gives S = 0.9 at 10^6 revolutions (u stress cycles per revolution) solves
//! `Q_c^(10/3) = K' / G`, `G = (T p*)^c u^e a* l (zeta b*)^(1-h)` with the unit-load ellipse
//! (a*, b*, p*), and the life of the surface under Q is (Q_c/Q)^3 10^6 revolutions: the
//! load-life exponent of point contact is p = (c - h + 2)/(3 e) = 3 (ISO 281, ISO 3408-5).
//!
//! The material constant K' is calibrated once on Lundberg and Palmgren's own ball-bearing
//! formula (inner raceway, Harris & Kotzalas, Rolling Bearing Analysis, 5th ed., eq. 11.5):
//! `Q_c = 98.1 (2f/(2f - 1))^0.41 (1 - g)^1.39 / (1 + g)^(1/3) g^0.3 D^1.8 Z^(-1/3)` N (D in
//! mm, g = D / d_m, contact angle 0), at [`REFERENCE`], times ISO 281:2007's material factor
//! b_m = 1.3 for today's bearing steel; the tests check that the general form then reproduces
//! the ball formula at other conformities and diameter ratios.
//!
//! **Static capacity.** C_0a is the axial load at which the peak Hertz pressure of the most
//! loaded flank reaches [`STATIC_PRESSURE_PA`], 4.2 GPa for through-hardened bearing steel
//! (ISO 76 for ball contacts; the criterion corresponds to a permanent deformation of about
//! 1e-4 of the rolling element's diameter): a pressure is what the thread network and the
//! ellipse give on every flank, where the 1e-4 criterion would need an elastic-plastic model.

use crate::contact::ellipse::{unit_ellipse, Ellipse};
use crate::contact::hertz::{thread_contact_curvatures, Curvatures, HertzError, Material};
use crate::error::{Error, Result};
use crate::params::Params;
use std::f64::consts::PI;

/// Lundberg-Palmgren shear-stress exponent c.
pub const SHEAR_EXPONENT: f64 = 31.0 / 3.0;
/// Lundberg-Palmgren depth exponent h.
pub const DEPTH_EXPONENT: f64 = 7.0 / 3.0;
/// Weibull slope e of point contact.
pub const WEIBULL_SLOPE: f64 = 10.0 / 9.0;
/// Load-life exponent p = (c - h + 2) / (3 e) of point contact (ISO 281, ISO 3408-5).
pub const LIFE_EXPONENT: f64 = 3.0;
/// Static criterion: peak Hertz pressure of the most loaded flank (Pa).
pub const STATIC_PRESSURE_PA: f64 = 4.2e9;
/// Lundberg and Palmgren's raceway constant A = 98.1 N/mm^1.8 (Harris & Kotzalas' SI form of
/// the original 7450 lbf/in^1.8).
pub const LP_CONSTANT_N_MM: f64 = 98.1;
/// ISO 281:2007's material factor b_m = 1.3 of radial ball bearings: the capacity of today's
/// through-hardened bearing steel over the 1947 constant's.
pub const MATERIAL_FACTOR: f64 = 1.3;

/// The reference ball bearing of the calibration: ball diameter D (m), pitch diameter d_m
/// (m), balls Z, inner groove conformity f = r_i / D.
pub const REFERENCE: BallBearing = BallBearing {
    ball_m: 10e-3,
    pitch_m: 50e-3,
    balls: 10,
    conformity: 0.52,
};

/// A radial ball bearing's inner raceway contact (contact angle 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallBearing {
    /// Ball diameter D (m).
    pub ball_m: f64,
    /// Pitch diameter d_m (m).
    pub pitch_m: f64,
    /// Number of balls Z.
    pub balls: u32,
    /// Inner groove conformity f = r_i / D.
    pub conformity: f64,
}

impl BallBearing {
    /// Lundberg and Palmgren's closed-form inner-raceway capacity (N) with the material factor.
    pub fn lp_formula_n(&self) -> f64 {
        let g = self.ball_m / self.pitch_m;
        let f = self.conformity;
        MATERIAL_FACTOR
            * LP_CONSTANT_N_MM
            * (2.0 * f / (2.0 * f - 1.0)).powf(0.41)
            * (1.0 - g).powf(1.39)
            / (1.0 + g).cbrt()
            * g.powf(0.3)
            * (self.ball_m * 1e3).powf(1.8)
            * f64::from(self.balls).powf(-1.0 / 3.0)
    }

    /// The inner raceway as a [`Surface`]: ball and ring curvatures (plane 0 across the
    /// rolling direction, plane 1 along it), u = Z (1 + g) / 2 stress cycles per revolution of
    /// the inner ring, track length pi (d_m - D).
    pub fn inner_surface(&self) -> Surface {
        let d = self.ball_m;
        Surface {
            curvatures: Curvatures {
                body1: [2.0 / d, 2.0 / d],
                body2: [-1.0 / (self.conformity * d), 2.0 / (self.pitch_m - d)],
            },
            rolling_plane: 1,
            cycles_per_rev: f64::from(self.balls) * (1.0 + d / self.pitch_m) / 2.0,
            track_m: PI * (self.pitch_m - d),
        }
    }
}

/// One stressed surface of a contact, as Lundberg-Palmgren see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// The contact's principal curvatures.
    pub curvatures: Curvatures,
    /// The curvature plane (0 or 1) along which the surface rolls.
    pub rolling_plane: usize,
    /// Stress cycles u of a point of the surface per revolution (of the screw, or of the
    /// bearing's inner ring).
    pub cycles_per_rev: f64,
    /// Track length l (m).
    pub track_m: f64,
}

/// Lundberg-Palmgren's T and zeta for the ratio b/a of the semi-axis along the rolling
/// direction to the one across it.
pub fn shear_depth_functions(b_over_a: f64) -> (f64, f64) {
    // (t^2 - 1)(2t - 1) grows monotonically from 0 at t = 1: bisection.
    let target = b_over_a * b_over_a;
    let g = |t: f64| (t * t - 1.0) * (2.0 * t - 1.0) - target;
    let mut hi = 2.0;
    while g(hi) < 0.0 {
        hi *= 2.0;
    }
    let (lo, hi) = super::bracket_increasing_root(g, 1.0, hi, 1e-15 * hi);
    let t = 0.5 * (lo + hi);
    let s = (2.0 * t - 1.0).sqrt();
    (s / (2.0 * t * (t + 1.0)), 1.0 / ((t + 1.0) * s))
}

/// ln G of `surface` in `material` (G of the module text, SI units).
fn ln_group(surface: &Surface, material: &Material) -> std::result::Result<f64, HertzError> {
    let e: Ellipse = unit_ellipse(&surface.curvatures, material, material)?;
    // Along the rolling direction: the minor axis where the rolling plane is the more curved.
    let (b_roll, a_across) = if e.minor_plane == surface.rolling_plane {
        (e.semi_minor_m, e.semi_major_m)
    } else {
        (e.semi_major_m, e.semi_minor_m)
    };
    let (t, zeta) = shear_depth_functions(b_roll / a_across);
    Ok(SHEAR_EXPONENT * (t * e.p_max_pa).ln()
        + WEIBULL_SLOPE * surface.cycles_per_rev.ln()
        + a_across.ln()
        + surface.track_m.ln()
        + (1.0 - DEPTH_EXPONENT) * (zeta * b_roll).ln())
}

/// ln K' from the reference bearing.
fn ln_constant(material: &Material) -> std::result::Result<f64, HertzError> {
    let q = REFERENCE.lp_formula_n();
    Ok(10.0 / 3.0 * q.ln() + ln_group(&REFERENCE.inner_surface(), material)?)
}

/// The dynamic capacity Q_c (N, normal load) of `surface` in `material`: the load that 90 %
/// of such surfaces carry for 10^6 revolutions.
pub fn surface_capacity(
    surface: &Surface,
    material: &Material,
) -> std::result::Result<f64, HertzError> {
    Ok(((ln_constant(material)? - ln_group(surface, material)?) * 0.3).exp())
}

/// Capacities of one thread-contact interface: both surfaces (the body's flank and the
/// roller's) in series, as the contact fails where either does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InterfaceCapacity {
    /// The screw's (or nut's) flank surface Q_c (N, normal).
    pub body_n: f64,
    /// The roller's flank surface Q_c (N, normal).
    pub roller_n: f64,
    /// The contact's capacity (N, normal): (Q_body^(-3e) + Q_roller^(-3e))^(-1/(3e)).
    pub contact_n: f64,
    /// sin(alpha) cos(lambda): axial load of a flank per unit normal load.
    pub axial_per_normal: f64,
    /// The unit-load ellipse of the contact.
    pub unit_ellipse: Ellipse,
}

/// The screw-roller (`nut = false`) or roller-nut interface's capacities of `p`.
pub fn interface_capacity(p: &Params, nut: bool) -> Result<InterfaceCapacity> {
    let inp = &p.inputs;
    let mat = Material {
        youngs_modulus_pa: inp.youngs_modulus,
        poisson_ratio: inp.poisson_ratio,
    };
    let r_body = if nut { inp.d_n / 2.0 } else { inp.d_s / 2.0 };
    let helix = if nut {
        p.helix_nut_rad
    } else {
        p.helix_screw_rad
    };
    let curvatures = thread_contact_curvatures(r_body, nut, inp.d_r / 2.0, inp.contact_angle);
    let k = p.kinematics();
    let rollers = p.rollers() as f64;
    // Per screw revolution (nut held in rotation): the screw turns 1 - w_e/w_S relative to the
    // carrier, the carrier w_e/w_S relative to the nut, a roller w_R/w_S relative to the
    // carrier, and each roller passes a point of the screw or nut once per relative turn.
    let body_cycles = if nut {
        rollers * k.planet_ratio()
    } else {
        rollers * (1.0 - k.planet_ratio())
    };
    let roller_cycles = k.roller_rel_spin_ratio();
    let field = if nut { "d_n" } else { "d_s" };
    let bad = |e: HertzError| Error::bad(field, format!("contact capacity: {e}"));
    let body = Surface {
        curvatures,
        rolling_plane: 1,
        cycles_per_rev: body_cycles,
        track_m: PI * 2.0 * r_body / helix.cos(),
    };
    let roller = Surface {
        cycles_per_rev: roller_cycles,
        track_m: PI * inp.d_r,
        ..body
    };
    let body_n = surface_capacity(&body, &mat).map_err(bad)?;
    let roller_n = surface_capacity(&roller, &mat).map_err(bad)?;
    let x = 3.0 * WEIBULL_SLOPE;
    Ok(InterfaceCapacity {
        body_n,
        roller_n,
        contact_n: (body_n.powf(-x) + roller_n.powf(-x)).powf(-1.0 / x),
        axial_per_normal: inp.contact_angle.sin() * helix.cos(),
        unit_ellipse: unit_ellipse(&curvatures, &mat, &mat).map_err(bad)?,
    })
}

/// The screw's dynamic axial load rating C_a (N) from its contact capacities: the axial load
/// that, shared uniformly over the N n threads of both interfaces, gives a system life of
/// 10^6 revolutions. Each of the N n contacts of interface j then carries the normal load
/// F / (N n s_j) (s_j = sin alpha cos lambda_j), so the system sum of (Q / Q_c)^(3e) is
/// F^(3e) sum_j N n (N n s_j Q_cj)^(-3e), and C_a = (sum_j N n (N n s_j Q_cj)^(-3e))^(-1/(3e)).
pub fn dynamic_rating(p: &Params) -> Result<f64> {
    let nn = (p.rollers() * p.threads()) as f64;
    let x = 3.0 * WEIBULL_SLOPE;
    let mut sum = 0.0;
    for nut in [false, true] {
        let c = interface_capacity(p, nut)?;
        sum += nn * (nn * c.axial_per_normal * c.contact_n).powf(-x);
    }
    Ok(sum.powf(-1.0 / x))
}
