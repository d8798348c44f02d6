//! The per-flank thread contact law (MODEL.md section 2, region b and d of the bond graph).
//!
//! Each engaged thread i of a roller has a gap e_i (clearance plus machining error, or
//! interference plus error when preloaded) and two flanks. With the interface displacement z:
//! front flank penetration d+ = z - e_i, back flank d- = -z - e_i. A flank in contact carries
//! F+ = max(0, K d+^(3/2) + c_r dz/dt), F- = max(0, K d-^(3/2) - c_r dz/dt): damping acts only in
//! contact and a flank never pulls (the ElastoGap rule). The damping coefficient ramps in linearly
//! over the first `ramp_m` of penetration, c_r = c min(1, d / ramp), so that the force is
//! continuous when a flank closes (see docs/model.md, assumption A7).

/// Axial Hertz stiffness of one flank K = k^(-3/2) (sin alpha cos lambda)^(5/2) (N/m^1.5) from the
/// normal compliance coefficient k (m/N^(2/3)), contact angle alpha and helix angle lambda (rad).
pub fn axial_stiffness_from_compliance(k: f64, alpha_rad: f64, helix_rad: f64) -> f64 {
    k.powf(-1.5) * (alpha_rad.sin() * helix_rad.cos()).powf(2.5)
}

/// Constants of one interface (screw-roller or roller-nut).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlankLaw {
    /// Axial Hertz stiffness of one flank K (N/m^1.5).
    pub k: f64,
    /// Damping of one flank in full contact c (N s/m).
    pub c: f64,
    /// Penetration over which damping ramps in (m).
    pub ramp_m: f64,
}

/// Forces of all threads of one roller on one interface.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ThreadSetForce {
    /// Net axial force, front minus back flanks (N), positive pushing in +z.
    pub axial: f64,
    /// Sum of the elastic (Hertz) axial forces of every loaded flank, both directions (N);
    /// divide by sin(alpha) cos(lambda) for the normal force.
    pub elastic_sum: f64,
}

/// Partial derivatives of a [`ThreadSetForce`] in the interface displacement z and its rate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForcePartials {
    /// d axial / dz (N/m).
    pub axial_z: f64,
    /// d axial / d(dz/dt) (N s/m).
    pub axial_zdot: f64,
    /// d elastic_sum / dz (N/m).
    pub elastic_z: f64,
}

impl FlankLaw {
    /// Axial force of the threads whose gaps are `gaps_sorted` (ascending, m) at interface
    /// displacement `z` (m) and rate `zdot` (m/s).
    #[inline]
    pub fn force(&self, gaps_sorted: &[f64], z: f64, zdot: f64) -> ThreadSetForce {
        self.force_partials::<false>(gaps_sorted, z, zdot).0
    }

    /// [`Self::force`] with its partial derivatives (the model's exact Jacobian,
    /// `model::jacobian`); `PARTIALS` false leaves them zero and costs nothing more.
    #[inline]
    pub fn force_partials<const PARTIALS: bool>(
        &self,
        gaps_sorted: &[f64],
        z: f64,
        zdot: f64,
    ) -> (ThreadSetForce, ForcePartials) {
        let reach = z.abs();
        let inv_ramp = 1.0 / self.ramp_m;
        let mut axial = 0.0;
        let mut elastic = 0.0;
        let mut d = ForcePartials::default();
        for &e in gaps_sorted {
            if e >= reach {
                break; // sorted: no later thread is in contact on either flank
            }
            let dp = z - e;
            if dp > 0.0 {
                let s = dp.sqrt();
                let el = self.k * dp * s;
                let ramp = (dp * inv_ramp).min(1.0);
                let damp = self.c * ramp * zdot;
                if el + damp > 0.0 {
                    axial += el + damp;
                    if PARTIALS {
                        let dramp = if dp * inv_ramp < 1.0 { inv_ramp } else { 0.0 };
                        d.axial_z += 1.5 * self.k * s + self.c * dramp * zdot;
                        d.axial_zdot += self.c * ramp;
                    }
                }
                elastic += el;
                if PARTIALS {
                    d.elastic_z += 1.5 * self.k * s;
                }
            }
            let dm = -z - e;
            if dm > 0.0 {
                let s = dm.sqrt();
                let el = self.k * dm * s;
                let ramp = (dm * inv_ramp).min(1.0);
                let damp = self.c * ramp * zdot;
                if el - damp > 0.0 {
                    axial -= el - damp;
                    if PARTIALS {
                        // d(dm)/dz = -1.
                        let dramp = if dm * inv_ramp < 1.0 { inv_ramp } else { 0.0 };
                        d.axial_z += 1.5 * self.k * s - self.c * dramp * zdot;
                        d.axial_zdot += self.c * ramp;
                    }
                }
                elastic += el;
                if PARTIALS {
                    d.elastic_z -= 1.5 * self.k * s;
                }
            }
        }
        (
            ThreadSetForce {
                axial,
                elastic_sum: elastic,
            },
            d,
        )
    }

    /// Elastic force only (no damping) and its tangent stiffness dF/dz (N, N/m).
    #[inline]
    pub fn elastic_force_and_stiffness(&self, gaps_sorted: &[f64], z: f64) -> (f64, f64) {
        let reach = z.abs();
        let mut f = 0.0;
        let mut kt = 0.0;
        for &e in gaps_sorted {
            if e >= reach {
                break;
            }
            let dp = z - e;
            if dp > 0.0 {
                let s = dp.sqrt();
                f += self.k * dp * s;
                kt += 1.5 * self.k * s;
            }
            let dm = -z - e;
            if dm > 0.0 {
                let s = dm.sqrt();
                f -= self.k * dm * s;
                kt += 1.5 * self.k * s;
            }
        }
        (f, kt)
    }

    /// Stored Hertz energy of the threads (J): sum of (2/5) K d^(5/2) over loaded flanks.
    pub fn potential(&self, gaps_sorted: &[f64], z: f64) -> f64 {
        gaps_sorted
            .iter()
            .map(|&e| {
                let a = (z - e).max(0.0);
                let b = (-z - e).max(0.0);
                0.4 * self.k * (a * a * a.sqrt() + b * b * b.sqrt())
            })
            .sum()
    }

    /// Number of flanks (front and back of every thread) with a positive penetration at
    /// interface displacement `z` (m).
    pub fn flanks_in_contact(gaps_sorted: &[f64], z: f64) -> usize {
        let reach = z.abs();
        gaps_sorted
            .iter()
            .take_while(|&&e| e < reach)
            .map(|&e| usize::from(z - e > 0.0) + usize::from(-z - e > 0.0))
            .sum()
    }

    /// The largest flank penetration among the threads (m), 0 when none touches.
    pub fn max_penetration(gaps_sorted: &[f64], z: f64) -> f64 {
        gaps_sorted.first().map_or(0.0, |&e| (z.abs() - e).max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: FlankLaw = FlankLaw {
        k: 4e9,
        c: 50.0,
        ramp_m: 1e-9,
    };

    #[test]
    fn gap_carries_nothing_and_contact_is_hertz() {
        let gaps = [1e-5];
        assert_eq!(LAW.force(&gaps, 0.5e-5, 1.0).axial, 0.0);
        let d: f64 = 2e-6;
        let f = LAW.force(&gaps, 1e-5 + d, 0.0).axial;
        assert!((f - 4e9 * d.powf(1.5)).abs() < 1e-9 * f);
        let g = LAW.force(&gaps, -1e-5 - d, 0.0).axial;
        assert!((f + g).abs() < 1e-9 * f, "symmetric in z");
    }

    #[test]
    fn flanks_in_contact_counts_penetrating_flanks() {
        // Clearance 1 um: z = 2 um closes the front flanks of the two threads with gaps below 2 um.
        assert_eq!(FlankLaw::flanks_in_contact(&[1e-6, 1.5e-6, 3e-6], 2e-6), 2);
        assert_eq!(FlankLaw::flanks_in_contact(&[1e-6, 1.5e-6, 3e-6], 0.0), 0);
        // Interference (negative gaps) loads both flanks of each thread.
        assert_eq!(FlankLaw::flanks_in_contact(&[-1e-6, -1e-6], 0.0), 4);
    }

    #[test]
    fn flank_never_pulls() {
        let gaps = [0.0];
        // Separating fast: damping would pull, the flank carries zero instead.
        let f = LAW.force(&gaps, 1e-8, -1e3).axial;
        assert_eq!(f, 0.0);
    }

    #[test]
    fn interference_loads_both_flanks_with_zero_net_force() {
        let gaps = [-1e-6; 3];
        let r = LAW.force(&gaps, 0.0, 0.0);
        assert!(r.axial.abs() < 1e-9);
        assert!((r.elastic_sum - 6.0 * 4e9 * 1e-9).abs() < 1e-6);
    }

    #[test]
    fn tangent_stiffness_matches_finite_difference() {
        let mut gaps = [2e-6, -1e-6, 3e-7, 5e-6];
        gaps.sort_by(f64::total_cmp);
        for z in [-4e-6, -1e-7, 2.5e-6, 7e-6] {
            let h = 1e-12;
            let (_, kt) = LAW.elastic_force_and_stiffness(&gaps, z);
            let fd = (LAW.elastic_force_and_stiffness(&gaps, z + h).0
                - LAW.elastic_force_and_stiffness(&gaps, z - h).0)
                / (2.0 * h);
            assert!((kt - fd).abs() < 1e-5 * kt.abs().max(1.0), "{kt} {fd}");
        }
    }

    #[test]
    fn potential_is_integral_of_force() {
        let gaps = [-1e-6, 2e-6];
        let (a, b) = (-3e-6, 4e-6);
        let n = 20000;
        let h = (b - a) / n as f64;
        let mut work = 0.0;
        for i in 0..n {
            let z = a + (i as f64 + 0.5) * h;
            work += LAW.elastic_force_and_stiffness(&gaps, z).0 * h;
        }
        let du = LAW.potential(&gaps, b) - LAW.potential(&gaps, a);
        assert!((work - du).abs() < 1e-6 * du.abs(), "{work} {du}");
    }
}
