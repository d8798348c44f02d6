//! LuGre friction with normal-force modulation (the paper's MR element).
//!
//! d beta / dt = v_r - k0 |v_r| beta / g(v_r), g = F_n' [mu_c + (mu_s - mu_c) exp(-(v_r / v_s)^2)],
//! F_L = k0 beta + k1 dbeta/dt + k2 v_r. The normal force is regularised as
//! F_n' = sqrt(F_n^2 + F_floor^2) so that g stays positive out of contact (docs/model.md, A9).

/// LuGre constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGre {
    /// Bristle stiffness k0 (N/m).
    pub k0: f64,
    /// Bristle damping k1 (N s/m).
    pub k1: f64,
    /// Viscous coefficient k2 (N s/m).
    pub k2: f64,
    /// Coulomb coefficient mu_c.
    pub mu_c: f64,
    /// Static coefficient mu_s.
    pub mu_s: f64,
    /// Stribeck velocity v_s (m/s).
    pub v_s: f64,
    /// Normal-force floor F_floor (N).
    pub floor_n: f64,
}

/// Bristle rate and friction force of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreState {
    /// d beta / dt (m/s).
    pub beta_rate: f64,
    /// Friction force F_L (N), acting against the sliding velocity.
    pub force: f64,
}

impl LuGre {
    /// Stribeck coefficient mu_c + (mu_s - mu_c) exp(-(v_r / v_s)^2) at sliding speed `v_r` (m/s).
    #[inline]
    pub fn stribeck(&self, v_r: f64) -> f64 {
        let q = v_r / self.v_s;
        self.mu_c + (self.mu_s - self.mu_c) * (-q * q).exp()
    }

    /// The Stribeck-modulated friction level g = F_n' mu (N) with the regularised normal force
    /// F_n' = sqrt(F_n^2 + F_floor^2), for normal force `f_n` (N) and coefficient `mu`.
    #[inline]
    pub fn g(&self, f_n: f64, mu: f64) -> f64 {
        (f_n * f_n + self.floor_n * self.floor_n).sqrt() * mu
    }

    /// Steady bristle deflection g / k0 sgn(v_r) at constant sliding speed `v_r` (m/s) and
    /// normal force `f_n` (N) (m); 0 without sliding.
    pub fn steady_deflection(&self, v_r: f64, f_n: f64) -> f64 {
        if v_r == 0.0 {
            0.0
        } else {
            self.g(f_n, self.stribeck(v_r)) / self.k0 * v_r.signum()
        }
    }

    /// d mu / d v_r of [`LuGre::stribeck`] (s/m).
    #[inline]
    pub fn stribeck_slope(&self, v_r: f64) -> f64 {
        let q = v_r / self.v_s;
        -2.0 * q / self.v_s * (self.mu_s - self.mu_c) * (-q * q).exp()
    }

    /// Partial derivatives of [`LuGre::evaluate`]'s bristle rate in (beta, v_r, f_n, mu), with
    /// d|v_r|/dv_r taken as 0 at v_r = 0 (the one-sided slopes there are +-1): for the model's
    /// exact Jacobian. The force's follow as k0 d beta + k1 d(rate) + k2 d v_r.
    #[inline]
    pub fn rate_partials(&self, beta: f64, v_r: f64, f_n: f64, mu: f64) -> [f64; 4] {
        let root = (f_n * f_n + self.floor_n * self.floor_n).sqrt();
        let g = root * mu;
        let a = v_r.abs();
        let sgn = if v_r > 0.0 {
            1.0
        } else if v_r < 0.0 {
            -1.0
        } else {
            0.0
        };
        // rate = v - k0 |v| beta / g.
        let q = self.k0 * a * beta / (g * g);
        [
            -self.k0 * a / g,
            1.0 - self.k0 * sgn * beta / g,
            q * f_n / root * mu,
            q * root,
        ]
    }

    /// Bristle dynamics for deflection `beta` (m), sliding speed `v_r` (m/s), normal force
    /// `f_n` (N) and the precomputed Stribeck coefficient `mu` (see [`LuGre::stribeck`]).
    #[inline]
    pub fn evaluate(&self, beta: f64, v_r: f64, f_n: f64, mu: f64) -> LuGreState {
        let g = self.g(f_n, mu);
        let beta_rate = v_r - self.k0 * v_r.abs() * beta / g;
        LuGreState {
            beta_rate,
            force: self.k0 * beta + self.k1 * beta_rate + self.k2 * v_r,
        }
    }

    /// Steady sliding friction force at constant `v_r` and normal force `f_n` (N).
    pub fn steady_force(&self, v_r: f64, f_n: f64) -> f64 {
        self.g(f_n, self.stribeck(v_r)) * v_r.signum() + self.k2 * v_r
    }

    /// Time constant of the bristle at sliding speed `v_r` (s): g / (k0 |v_r|).
    pub fn time_constant(&self, v_r: f64, f_n: f64) -> f64 {
        (f_n * f_n + self.floor_n * self.floor_n).sqrt() * self.stribeck(v_r)
            / (self.k0 * v_r.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: LuGre = LuGre {
        k0: 1e5,
        k1: 316.227766,
        k2: 0.4,
        mu_c: 0.3,
        mu_s: 0.5,
        v_s: 1e-3,
        floor_n: 1.0,
    };

    #[test]
    fn steady_state_is_coulomb_plus_viscous() {
        let (v, fnn) = (0.03, 500.0);
        let mu = L.stribeck(v);
        let g = (fnn * fnn + 1.0f64).sqrt() * mu;
        let beta_ss = g / L.k0;
        let s = L.evaluate(beta_ss, v, fnn, mu);
        assert!(s.beta_rate.abs() < 1e-12);
        assert!((s.force - L.steady_force(v, fnn)).abs() < 1e-9);
        assert!((L.stribeck(0.0) - 0.5).abs() < 1e-15 && (L.stribeck(1.0) - 0.3).abs() < 1e-12);
    }
}
