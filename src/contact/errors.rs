//! Machining errors of every thread (MODEL.md section 4; docs/model.md A65-A67).
//!
//! Two error models (`params::ErrorModel`):
//! - `paper`: each thread flank pair's gap gets an error sigma ~ Normal(0, S_d), both flanks
//!   alike (a thread-thickness error). Order: interface (screw, then nut), roller, thread.
//! - `components`: the same thickness draw first (so that with every component zero the gaps
//!   are the paper's bit for bit), then, from the same generator, the components of a real
//!   screw: the lead drift and the periodic lead error of screw and nut, each roller's
//!   pitch-diameter error and axial thread position, the screw's and nut's eccentricity.
//!
//! A radial error (pitch diameter, eccentricity) moves a flank along the radius by dr, which
//! changes both flanks' axial gaps alike by dr cot(alpha) (alpha between the contact normal and
//! the radial plane). An axial error (lead, thread position) moves a thread along the axis by
//! s: one flank closer, the other farther. A thread with gap e and shift s in the model's
//! convention (the interface approach z of regions b and d) has its front flank penetration
//! z + s - e and its back flank -(z + s) - e.
//!
//! The draws come from a ChaCha8 generator seeded with `seed`; Monte Carlo draw j uses stream
//! j, single runs stream 0.

use crate::params::{ErrorComponents, ErrorModel, Params, ScrewAlignment};
use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal, StandardNormal};

/// The machining errors of one assembly (m), indexed `[roller * threads + thread]`, thread 0 at
/// the nut's load end.
#[derive(Debug, Clone, PartialEq)]
pub struct MachiningErrors {
    /// Screw-roller interface gap errors (m), both flanks alike.
    pub screw: Vec<f64>,
    /// Roller-nut interface gap errors (m), both flanks alike.
    pub nut: Vec<f64>,
    /// Screw-roller thread shifts (m) in the model's convention (the approach z_SR = u_S +
    /// L theta / 2pi - u_R): the front flank's gap is e - s, the back flank's e + s.
    pub screw_shift: Vec<f64>,
    /// Roller-nut thread shifts (m), the approach z_RN = u_R - u_N.
    pub nut_shift: Vec<f64>,
}

/// Where the threads sit: what the components need of the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Rollers N (roller k at the angle 2 pi k / N around the screw).
    pub rollers: usize,
    /// Engaged threads per roller n (thread i at i p from the nut's load end).
    pub threads: usize,
    /// Pitch p (m).
    pub pitch_m: f64,
    /// Contact angle alpha (rad).
    pub contact_angle_rad: f64,
    /// How the screw sits among the rollers.
    pub alignment: ScrewAlignment,
}

impl Layout {
    /// The layout of a resolved parameter set.
    pub fn of(p: &Params) -> Layout {
        Layout {
            rollers: p.rollers(),
            threads: p.threads(),
            pitch_m: p.inputs.pitch,
            contact_angle_rad: p.inputs.contact_angle,
            alignment: p.inputs.screw_alignment,
        }
    }
}

/// One draw of the components' random variables (m, or m/m for the drifts).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ComponentDraw {
    /// Lead drift of the screw and of the nut (m/m), each a flank displacement along the axis
    /// proportional to the thread's distance from the nut's middle.
    pub drift: [f64; 2],
    /// Periodic lead error of the screw and of the nut: (cos, sin) parts (m); at the angle
    /// theta of a roller the thread is displaced a_c cos theta + a_s sin theta.
    pub periodic: [[f64; 2]; 2],
    /// Each roller's pitch-diameter error (m), positive larger.
    pub roller_diameter: Vec<f64>,
    /// Each roller's axial thread position (m), positive along +u_R.
    pub roller_position: Vec<f64>,
    /// Eccentricity of the screw and of the nut: (cos, sin) parts (m).
    pub eccentricity: [[f64; 2]; 2],
}

impl ComponentDraw {
    /// Draws every component from `rng` with the sds `c` (standard normals scaled, so that a zero
    /// sd gives exactly zero and the sequence of the generator does not depend on the sds).
    pub fn sample(rng: &mut ChaCha8Rng, c: &ErrorComponents, rollers: usize) -> ComponentDraw {
        let mut z = |sd: f64| -> f64 {
            let x: f64 = StandardNormal.sample(rng);
            sd * x
        };
        let drift = [z(c.lead_drift), z(c.lead_drift)];
        let periodic = [
            [z(c.lead_periodic), z(c.lead_periodic)],
            [z(c.lead_periodic), z(c.lead_periodic)],
        ];
        let roller_diameter = (0..rollers).map(|_| z(c.roller_diameter)).collect();
        let roller_position = (0..rollers).map(|_| z(c.roller_thread_position)).collect();
        let eccentricity = [
            [z(c.screw_eccentricity), z(c.screw_eccentricity)],
            [z(c.nut_eccentricity), z(c.nut_eccentricity)],
        ];
        ComponentDraw {
            drift,
            periodic,
            roller_diameter,
            roller_position,
            eccentricity,
        }
    }

    /// Adds this draw's gap changes and shifts to `e` (docs/model.md A65).
    pub fn apply(&self, lay: &Layout, e: &mut MachiningErrors) {
        let (nr, n) = (lay.rollers, lay.threads);
        let cot = 1.0 / lay.contact_angle_rad.tan();
        let mid = 0.5 * (n as f64 - 1.0) * lay.pitch_m;
        let angle = |k: usize| std::f64::consts::TAU * k as f64 / nr as f64;
        let at = |v: [f64; 2], k: usize| v[0] * angle(k).cos() + v[1] * angle(k).sin();
        // Per roller: radial gap changes of each mesh (both flanks) and the axial shifts that do
        // not vary along the nut. Radial: a larger roller closes both meshes; the screw's
        // eccentricity toward the roller closes the screw mesh, the nut's toward it opens the
        // nut mesh. Axial: the roller's thread at +s is the roller displaced by s (z_SR - s,
        // z_RN + s); the screw's flank at +d adds d to z_SR, the nut's subtracts it from z_RN.
        let mut gap_s: Vec<f64> = (0..nr)
            .map(|k| -(0.5 * self.roller_diameter[k] + at(self.eccentricity[0], k)) * cot)
            .collect();
        let gap_n: Vec<f64> = (0..nr)
            .map(|k| (-0.5 * self.roller_diameter[k] + at(self.eccentricity[1], k)) * cot)
            .collect();
        let mut shift_s: Vec<f64> = (0..nr)
            .map(|k| at(self.periodic[0], k) - self.roller_position[k])
            .collect();
        let shift_n: Vec<f64> = (0..nr)
            .map(|k| self.roller_position[k] - at(self.periodic[1], k))
            .collect();
        if lay.alignment == ScrewAlignment::Floating {
            // The screw's radial offset and tilt: each roller's chain (screw mesh plus nut mesh)
            // loses the first harmonic of its radial closure and of its axial one, taken on the
            // screw side.
            let sum = |a: &[f64], b: &[f64]| -> Vec<f64> {
                a.iter().zip(b).map(|(x, y)| x + y).collect()
            };
            let h = first_harmonic(&sum(&gap_s, &gap_n));
            let v = first_harmonic(&sum(&shift_s, &shift_n));
            for k in 0..nr {
                gap_s[k] -= h[k];
                shift_s[k] -= v[k];
            }
        }
        for k in 0..nr {
            for i in 0..n {
                let zi = i as f64 * lay.pitch_m - mid;
                let j = k * n + i;
                e.screw[j] += gap_s[k];
                e.nut[j] += gap_n[k];
                e.screw_shift[j] += self.drift[0] * zi + shift_s[k];
                e.nut_shift[j] += shift_n[k] - self.drift[1] * zi;
            }
        }
    }
}

/// The least-squares first circumferential harmonic a cos(theta_k) + b sin(theta_k) of values
/// `v` at the roller angles theta_k = 2 pi k / N (zero for fewer than two rollers; the cosine
/// alone for two, whose sines vanish).
pub fn first_harmonic(v: &[f64]) -> Vec<f64> {
    let nr = v.len();
    if nr < 2 {
        return vec![0.0; nr];
    }
    let th = |k: usize| std::f64::consts::TAU * k as f64 / nr as f64;
    let fit = |f: &dyn Fn(f64) -> f64| -> f64 {
        let den: f64 = (0..nr).map(|k| f(th(k)).powi(2)).sum();
        if den < 1e-9 {
            return 0.0;
        }
        (0..nr).map(|k| v[k] * f(th(k))).sum::<f64>() / den
    };
    // Evenly spaced angles make cos and sin orthogonal: the two fits are independent.
    let (a, b) = (fit(&f64::cos), fit(&f64::sin));
    (0..nr).map(|k| a * th(k).cos() + b * th(k).sin()).collect()
}

impl MachiningErrors {
    /// No errors at all.
    pub fn none(rollers: usize, threads: usize) -> Self {
        let n = rollers * threads;
        MachiningErrors {
            screw: vec![0.0; n],
            nut: vec![0.0; n],
            screw_shift: vec![0.0; n],
            nut_shift: vec![0.0; n],
        }
    }

    /// The paper's model: draws errors with standard deviation `sd_m` (m) for `rollers` x
    /// `threads`, from `seed` and `stream`. With `sd_m` = 0 all errors are zero (the generator
    /// is not used).
    pub fn draw(seed: u64, stream: u64, sd_m: f64, rollers: usize, threads: usize) -> Self {
        if sd_m == 0.0 {
            return Self::none(rollers, threads);
        }
        let mut rng = Self::rng(seed, stream);
        Self::thickness(&mut rng, sd_m, rollers, threads)
    }

    /// The component model: the paper's thickness draw of sd `sd_m`, then the components of
    /// sds `c` from the same generator.
    pub fn draw_components(
        seed: u64,
        stream: u64,
        sd_m: f64,
        c: &ErrorComponents,
        lay: &Layout,
    ) -> Self {
        let mut rng = Self::rng(seed, stream);
        let mut e = if sd_m == 0.0 {
            Self::none(lay.rollers, lay.threads)
        } else {
            Self::thickness(&mut rng, sd_m, lay.rollers, lay.threads)
        };
        ComponentDraw::sample(&mut rng, c, lay.rollers).apply(lay, &mut e);
        e
    }

    /// Draw `stream` of seed `seed` of the error model of `p` (its `sd` and components).
    pub fn of(p: &Params, seed: u64, stream: u64) -> Self {
        let sd = p.inputs.sd;
        match p.inputs.error_model {
            ErrorModel::Paper => Self::draw(seed, stream, sd, p.rollers(), p.threads()),
            ErrorModel::Components => {
                Self::draw_components(seed, stream, sd, &p.error_components, &Layout::of(p))
            }
        }
    }

    /// Whether any thread is shifted (then its two flanks' gaps differ).
    pub fn has_shifts(&self) -> bool {
        self.screw_shift
            .iter()
            .chain(&self.nut_shift)
            .any(|&s| s != 0.0)
    }

    /// Whether every gap error and shift is zero.
    pub fn is_zero(&self) -> bool {
        self.screw.iter().chain(&self.nut).all(|&e| e == 0.0) && !self.has_shifts()
    }

    fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        rng
    }

    fn thickness(rng: &mut ChaCha8Rng, sd_m: f64, rollers: usize, threads: usize) -> Self {
        let n = rollers * threads;
        let normal = Normal::new(0.0, sd_m).expect("sd is finite and non-negative");
        let screw: Vec<f64> = (0..n).map(|_| normal.sample(rng)).collect();
        let nut: Vec<f64> = (0..n).map(|_| normal.sample(rng)).collect();
        MachiningErrors {
            screw,
            nut,
            screw_shift: vec![0.0; n],
            nut_shift: vec![0.0; n],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_draws_other_stream_other_draws() {
        let a = MachiningErrors::draw(7, 0, 1e-6, 5, 20);
        let b = MachiningErrors::draw(7, 0, 1e-6, 5, 20);
        let c = MachiningErrors::draw(7, 1, 1e-6, 5, 20);
        assert_eq!(a, b);
        assert_ne!(a.screw, c.screw);
    }

    #[test]
    fn sample_sd_matches_grade_within_5_percent() {
        let sd = 0.44e-6;
        let e = MachiningErrors::draw(1, 0, sd, 50, 20); // 1000 threads per interface
        for v in [&e.screw, &e.nut] {
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
            assert!((var.sqrt() / sd - 1.0).abs() < 0.05, "{}", var.sqrt() / sd);
        }
    }
}
