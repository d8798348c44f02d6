//! Screw shaft checks from the mounting (issue 28 item 4): Euler buckling and the first
//! whirling (bending) critical speed of the shaft on its thread-root section, for the four
//! end fixities, and the d_0 n speed limit (docs/model.md A63).
//!
//! A uniform Euler-Bernoulli beam of length l, bending stiffness E I and mass per length
//! rho A: buckling load F_cr = (beta / l)^2 E I, whirling speed w_cr = (lambda / l)^2
//! sqrt(E I / (rho A)), with the first eigenvalues (Timoshenko & Gere, Theory of Elastic
//! Stability, 1961; Blevins, Formulas for Natural Frequency and Mode Shape, 1979, table 8-1):
//!
//! | fixity | beta | lambda |
//! | --- | --- | --- |
//! | fixed-fixed | 2 pi | 4.730041 |
//! | fixed-supported | 4.493409 (tan b = b) | 3.926602 (tan l = tanh l) |
//! | supported-supported | pi | pi |
//! | fixed-free | pi / 2 | 1.875104 |

use crate::params::{Params, ShaftFixity};
use std::f64::consts::PI;

/// The first buckling eigenvalue beta of `fixity` (F_cr = (beta / l)^2 E I).
pub fn buckling_eigenvalue(fixity: ShaftFixity) -> f64 {
    match fixity {
        ShaftFixity::FixedFixed => 2.0 * PI,
        ShaftFixity::FixedSupported => 4.493_409_457_909_064,
        ShaftFixity::SupportedSupported => PI,
        ShaftFixity::FixedFree => PI / 2.0,
    }
}

/// The first bending eigenvalue lambda of `fixity` (w = (lambda / l)^2 sqrt(E I / (rho A))).
pub fn whirling_eigenvalue(fixity: ShaftFixity) -> f64 {
    match fixity {
        ShaftFixity::FixedFixed => 4.730_040_744_862_704,
        ShaftFixity::FixedSupported => 3.926_602_312_047_919,
        ShaftFixity::SupportedSupported => PI,
        ShaftFixity::FixedFree => 1.875_104_068_711_961,
    }
}

/// The shaft of a screw as the checks see it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Shaft {
    /// Root diameter d_root = (4 A / pi)^(1/2) of the load-carrying section A (m).
    pub root_diameter_m: f64,
    /// Unsupported length l (m).
    pub length_m: f64,
    /// End fixity.
    pub fixity: ShaftFixity,
    /// Euler buckling load (N).
    pub buckling_load_n: f64,
    /// First whirling speed (rpm).
    pub critical_speed_rpm: f64,
    /// Speed of the d_0 n limit, `max_dn` / d_0 (rpm, d_0 = d_S in mm).
    pub dn_speed_rpm: f64,
}

/// The shaft checks of `p` with the d_0 n limit `max_dn` (mm rpm).
pub fn shaft(p: &Params, max_dn: f64) -> Shaft {
    let inp = &p.inputs;
    let a = p.area_screw_m2;
    let d = (4.0 * a / PI).sqrt();
    let i = PI * d.powi(4) / 64.0;
    let l = inp.unsupported_length.unwrap_or(inp.screw_length);
    let ei = inp.youngs_modulus * i;
    let beta = buckling_eigenvalue(inp.shaft_fixity);
    let lambda = whirling_eigenvalue(inp.shaft_fixity);
    let w = (lambda / l).powi(2) * (ei / (inp.density * a)).sqrt();
    Shaft {
        root_diameter_m: d,
        length_m: l,
        fixity: inp.shaft_fixity,
        buckling_load_n: (beta / l).powi(2) * ei,
        critical_speed_rpm: w * 60.0 / (2.0 * PI),
        dn_speed_rpm: max_dn / (inp.d_s * 1e3),
    }
}
