//! Thread tooth compliance and the load-carrying sections of the threaded bodies (physics of
//! the thread network, docs/model.md assumptions A21 to A23).
//!
//! A tooth is a plane-strain cantilever of trapezoidal axial section (Yamamoto's model of a
//! threaded joint, adapted to the PRS profile): thickness t0 at the load line (the pitch
//! diameter, where the contact sits), growing linearly to t_r at the root, a height h from the
//! load line to the root. Under an axial load W per unit circumferential width its axial
//! deflection at the load line is the sum of
//! - bending:  12 W / E' int_0^h y^2 / t(y)^3 dy
//!   = 12 W / (E' t0^3 kappa^3) [ln U + 2/U - 1/(2 U^2) - 3/2],  U = t_r/t0, kappa = (U-1)/h;
//! - shear:    (6/5) W / G int_0^h dy / t(y) = (6/5) W h ln U / (G t0 (U - 1));
//! - root inclination: the root section, loaded by the moment W h, rotates on the elastic body
//!   by 12 M / (pi E' t_r^2) (Yamamoto's term), giving 12 W h^2 / (pi E' t_r^2) at the load line;
//! - root shear (Yamamoto's term):
//!   2 W / (pi E') [(p/t_r) ln((p + t_r/2)/(p - t_r/2)) + 1/2 ln(4 p^2/t_r^2 - 1)],
//!
//! with E' = E/(1 - nu^2) and G = E/(2(1 + nu)). The radial component of the flank load and the
//! nut's radial expansion are left out (A22). Sources: A. Yamamoto, The Theory and Computation
//! of Threads Connection, Yokendo, Tokyo, 1980 (the four terms and the root formulas); Kenny &
//! Patterson, "The distribution of load and stress in the threads of fasteners - a review",
//! J. Mech. Behav. Mater. 2 (1989) (the tooth as a tapered cantilever); Jones & Velinsky,
//! "Stiffness of the roller screw mechanism by the direct method", Mech. Based Des. Struct.
//! Mach. 42 (2014) (tooth and body compliances in series with Hertz for the PRS).

/// Axial section of one tooth and the circumferential width its contact load spreads over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tooth {
    /// Axial tooth thickness at the load line t0 (m).
    pub t_load: f64,
    /// Axial tooth thickness at the root t_r (m), at least t0 and at most the pitch.
    pub t_root: f64,
    /// Radial height from the load line to the root h (m).
    pub height: f64,
    /// Thread pitch p (m).
    pub pitch: f64,
    /// Circumferential width carrying one contact's load (m).
    pub width: f64,
}

/// The four terms of a tooth's axial compliance (m/N, per contact, i.e. divided by the width).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToothCompliance {
    /// Bending of the tapered cantilever.
    pub bending: f64,
    /// Shear of the tapered cantilever.
    pub shear: f64,
    /// Rotation of the root section on the body.
    pub root_inclination: f64,
    /// Shear of the body under the root.
    pub root_shear: f64,
}

impl ToothCompliance {
    /// The sum of the four terms (m/N).
    pub fn total(&self) -> f64 {
        self.bending + self.shear + self.root_inclination + self.root_shear
    }
}

/// The closed-form bending integral int_0^h y^2 / t(y)^3 dy for t(y) = t0 (1 + kappa y) (m^0).
pub fn bending_integral(t0: f64, t_root: f64, h: f64) -> f64 {
    let u = t_root / t0;
    let x = u - 1.0;
    if x.abs() < 0.1 {
        // The bracket cancels to O(x^3) for a nearly uniform tooth: its series
        // sum_k c_k x^k, c_k = (-1)^k ((3 - k)/2 - 1/k), k >= 3, divided by kappa^3 = (x/h)^3.
        let mut sum = 0.0;
        let mut xp = 1.0;
        for k in 3..80 {
            let kf = k as f64;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            sum += sign * ((3.0 - kf) / 2.0 - 1.0 / kf) * xp;
            xp *= x;
        }
        return sum * h.powi(3) / t0.powi(3);
    }
    let kappa = x / h;
    (u.ln() + 2.0 / u - 0.5 / (u * u) - 1.5) / (t0.powi(3) * kappa.powi(3))
}

/// The closed-form shear integral int_0^h dy / t(y) (m^0).
pub fn shear_integral(t0: f64, t_root: f64, h: f64) -> f64 {
    let u = t_root / t0;
    if (u - 1.0).abs() < 1e-9 {
        return h / t0;
    }
    h * u.ln() / (t0 * (u - 1.0))
}

/// Axial compliance of one tooth (m/N) of a material with Young's modulus `e` (Pa) and Poisson's
/// ratio `nu`.
pub fn compliance(tooth: &Tooth, e: f64, nu: f64) -> ToothCompliance {
    let e1 = e / (1.0 - nu * nu);
    let g = e / (2.0 * (1.0 + nu));
    let (t0, tr, h, p) = (tooth.t_load, tooth.t_root, tooth.height, tooth.pitch);
    let w = tooth.width;
    let ratio = p / tr;
    ToothCompliance {
        bending: 12.0 / e1 * bending_integral(t0, tr, h) / w,
        shear: 1.2 / g * shear_integral(t0, tr, h) / w,
        root_inclination: 12.0 * h * h / (std::f64::consts::PI * e1 * tr * tr) / w,
        root_shear: 2.0 / (std::f64::consts::PI * e1)
            * (ratio * ((p + tr / 2.0) / (p - tr / 2.0)).ln()
                + 0.5 * (4.0 * ratio * ratio - 1.0).ln())
            / w,
    }
}

/// Fraction of the pitch taken by the root of a tooth (t_r = `ROOT_FRACTION` p): below 1 so that
/// the root formulas stay finite (a fillet separates neighbouring teeth).
pub const ROOT_FRACTION: f64 = 0.9;

/// Depth of the thread from the pitch line to the root as a fraction of the pitch: with a flank
/// at 45 degrees to the radial plane and half the pitch as tooth thickness at the pitch line,
/// the root thickness 0.9 p is reached 0.2 p below the pitch line.
pub fn root_depth(pitch: f64, contact_angle: f64) -> f64 {
    // Thickness grows by 2 tan(beta) per unit depth, beta = pi/2 - alpha the flank's angle
    // from the radial direction: t(y) = p/2 + 2 y cot(alpha).
    (ROOT_FRACTION - 0.5) * pitch / (2.0 / contact_angle.tan())
}

/// The tooth of a PRS thread of pitch `pitch` (m) and contact angle `contact_angle` (rad)
/// whose contact load spreads over `width` (m).
pub fn prs_tooth(pitch: f64, contact_angle: f64, width: f64) -> Tooth {
    Tooth {
        t_load: 0.5 * pitch,
        t_root: ROOT_FRACTION * pitch,
        height: root_depth(pitch, contact_angle),
        pitch,
        width,
    }
}

/// Load-carrying sections (m^2) of screw, nut ring and roller core: (screw, nut, roller), from
/// the pitch diameters `d_s`, `d_r`, `d_n`, the nut's outer diameter `d_out` and the thread's
/// root depth `depth` (m): the screw and roller at their root diameters d - 2 depth, the nut
/// between its root diameter d_n + 2 depth and its outer diameter.
pub fn sections(d_s: f64, d_r: f64, d_n: f64, d_out: f64, depth: f64) -> (f64, f64, f64) {
    let q = std::f64::consts::PI / 4.0;
    let ds = (d_s - 2.0 * depth).max(0.0);
    let dr = (d_r - 2.0 * depth).max(0.0);
    let dn = d_n + 2.0 * depth;
    (
        q * ds * ds,
        q * (d_out * d_out - dn * dn).max(0.0),
        q * dr * dr,
    )
}

/// Diameters of the three threaded bodies (m): pitch diameters of screw, roller and nut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diameters {
    /// Screw d_S (m).
    pub screw: f64,
    /// Roller d_R (m).
    pub roller: f64,
    /// Nut d_N (m).
    pub nut: f64,
}

/// Tooth compliances of one thread contact (m/N), both teeth in series: (screw-roller,
/// roller-nut), for `rollers` rollers, pitch `pitch` (m), contact angle `contact_angle` (rad),
/// Young's modulus `e` (Pa) and Poisson's ratio `nu`. The load of one roller's contact spreads
/// over the circumference that roller has on the screw and the nut (pi d_s / N, pi d_n / N) and
/// over half the roller's own circumference (each roller tooth carries a screw and a nut
/// contact) (A22).
pub fn contact_compliances(
    d: Diameters,
    rollers: usize,
    pitch: f64,
    contact_angle: f64,
    e: f64,
    nu: f64,
) -> (f64, f64) {
    let pi = std::f64::consts::PI;
    let n = rollers as f64;
    let c = |w: f64| compliance(&prs_tooth(pitch, contact_angle, w), e, nu).total();
    let screw = c(pi * d.screw / n);
    let nut = c(pi * d.nut / n);
    let roller = c(pi * d.roller / 2.0);
    (screw + roller, roller + nut)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_tooth_limit_is_the_cantilever() {
        // t_root -> t0: bending integral h^3 / (3 t^3).
        let b = bending_integral(1e-3, 1e-3 * (1.0 + 1e-8), 0.5e-3);
        assert!((b - 0.125e-9 / (3.0 * 1e-9)).abs() < 1e-6 * b);
    }
}
