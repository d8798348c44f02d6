//! The Hertz contact ellipse and its peak pressure (issue 28 item 3), from the exact classical
//! solution of [`super::hertz`] (the ellipse ratio from the ellipticity equation, the complete
//! elliptic integrals by the arithmetic-geometric mean).
//!
//! With the curvature sum `Sum_rho = 1/R` (`1/R = 1/R_x + 1/R_y`, Hamrock's convention), the
//! ellipse ratio `kappa = a/b`, `E` the complete elliptic integral of the second kind of
//! parameter `1 - 1/kappa^2` and the effective modulus `E'` (twice Johnson's `E*`), a normal
//! load `Q` (N) gives the semi-axes (Hamrock, Fundamentals of Fluid Film Lubrication, 1994,
//! ch. 3)
//!
//! ```text
//! a = (6 kappa^2 E Q R / (pi E'))^(1/3)    (major, in the less curved plane)
//! b = (6 E Q R / (pi kappa E'))^(1/3)      (minor, in the more curved plane)
//! p_max = 3 Q / (2 pi a b)
//! ```
//!
//! Both semi-axes and the pressure grow as Q^(1/3). For a sphere of radius r on a plane
//! (`kappa = 1`, `E = pi/2`, `R = r/2`) this is Johnson's `a = (3 Q r / (4 E*))^(1/3)`.

use super::hertz::{
    complete_elliptic_integrals, effective_modulus_pa, solve_ellipticity, ContactGeometry,
    Curvatures, HertzError, Material,
};
use std::f64::consts::PI;

/// The contact ellipse of one point contact under a normal load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    /// Semi-major axis a (m), in the less curved principal plane.
    pub semi_major_m: f64,
    /// Semi-minor axis b (m), in the more curved principal plane.
    pub semi_minor_m: f64,
    /// Which of the curvatures' two planes (0 or 1, the index of [`Curvatures::body1`]) holds
    /// the minor axis.
    pub minor_plane: usize,
    /// Peak (central) pressure p_max = 3 Q / (2 pi a b) (Pa).
    pub p_max_pa: f64,
}

impl Ellipse {
    /// The same contact under the normal load `q_n` (N) instead of 1 N: the semi-axes and the
    /// pressure scale as Q^(1/3).
    pub fn at(&self, q_n: f64) -> Ellipse {
        let s = q_n.max(0.0).cbrt();
        Ellipse {
            semi_major_m: self.semi_major_m * s,
            semi_minor_m: self.semi_minor_m * s,
            minor_plane: self.minor_plane,
            p_max_pa: self.p_max_pa * s,
        }
    }
}

/// The contact ellipse of the curvatures `c` between materials `m1` and `m2` under a normal
/// load of 1 N ([`Ellipse::at`] for another load).
///
/// # Errors
///
/// As [`super::hertz::compliance_exact`]: non-finite input, an invalid material, a plane
/// without a positive curvature sum, or an ellipse ratio beyond [`super::hertz::KAPPA_MAX`].
pub fn unit_ellipse(c: &Curvatures, m1: &Material, m2: &Material) -> Result<Ellipse, HertzError> {
    let e_prime = effective_modulus_pa(m1, m2)?;
    let g = ContactGeometry::from_curvatures(c)?;
    let kappa = solve_ellipticity(g.curvature_difference())?;
    let (_, e_second) = complete_elliptic_integrals(1.0 - 1.0 / (kappa * kappa))?;
    let r = 1.0 / g.curvature_sum_per_m();
    let base = 6.0 * e_second * r / (PI * e_prime);
    let a = (base * kappa * kappa).cbrt();
    let b = (base / kappa).cbrt();
    let s1 = c.body1[0] + c.body2[0];
    let s2 = c.body1[1] + c.body2[1];
    Ok(Ellipse {
        semi_major_m: a,
        semi_minor_m: b,
        minor_plane: if s1 >= s2 { 0 } else { 1 },
        p_max_pa: 3.0 / (2.0 * PI * a * b),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sphere on a plane against Johnson's closed forms (Contact Mechanics, 1985, eq. 4.22-4.23):
    /// a = (3 Q r / (4 E*))^(1/3), p0 = (6 Q E*^2 / (pi^3 r^2))^(1/3).
    #[test]
    fn a_sphere_on_a_plane_is_johnsons_circle() {
        let m = Material::STEEL;
        let r = 4e-3;
        let c = Curvatures {
            body1: [1.0 / r, 1.0 / r],
            body2: [0.0, 0.0],
        };
        let q = 850.0;
        let e = unit_ellipse(&c, &m, &m).unwrap().at(q);
        let e_star = m.youngs_modulus_pa / (2.0 * (1.0 - m.poisson_ratio.powi(2)));
        let a = (3.0 * q * r / (4.0 * e_star)).cbrt();
        let p0 = (6.0 * q * e_star * e_star / (PI.powi(3) * r * r)).cbrt();
        // measured 1e-15 (the AGM's rounding); tolerance 1e-12
        assert!((e.semi_major_m / a - 1.0).abs() < 1e-12);
        assert!((e.semi_minor_m / a - 1.0).abs() < 1e-12);
        assert!((e.p_max_pa / p0 - 1.0).abs() < 1e-12);
    }

    /// The ellipse carries the load it was solved for: the Hertz pressure
    /// p_max sqrt(1 - x^2/a^2 - y^2/b^2) integrates to 2/3 pi a b p_max = Q, and its ratio
    /// a/b grows with the curvature difference.
    #[test]
    fn the_pressure_integrates_to_the_load_and_the_ellipse_elongates() {
        let m = Material::STEEL;
        let mut last = 0.0;
        for ry in [5e-3, 2e-2, 1e-1] {
            let c = Curvatures {
                body1: [1.0 / 4e-3, 1.0 / ry],
                body2: [0.0, 0.0],
            };
            let e = unit_ellipse(&c, &m, &m).unwrap().at(1200.0);
            let load = 2.0 / 3.0 * PI * e.semi_major_m * e.semi_minor_m * e.p_max_pa;
            assert!((load / 1200.0 - 1.0).abs() < 1e-12, "{load}");
            let ratio = e.semi_major_m / e.semi_minor_m;
            assert!(ratio > last, "{ratio} after {last}");
            assert_eq!(e.minor_plane, 0);
            last = ratio;
        }
    }
}
