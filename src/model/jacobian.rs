//! The exact Jacobian d(dy/dt)/dy of the assembled model (issue 27 item 2, docs/model.md A60).
//!
//! Hand-written derivatives of [`Model::derivatives`], term by term: the kinematics of regions b
//! and d (each roller's contact displacements z'_k, z_k and their rates are linear in the
//! states), the flank laws' partials in z and dz/dt (`FlankLaw::force_partials` for the
//! per-thread Hertz law with its damping ramp, `InterfaceTable::force_partials` for the
//! condensed network tables), the LuGre bristle rate's partials (`LuGre::rate_partials`), the
//! Stribeck slope, the regularised sign and the rolling resistance, and the linear laws of
//! regions a, c and e. Where a law has a kink (a flank closing, the damping ramp's end, the
//! never-pulling clamp, |v| at v = 0) the derivative is the one of the side the state lies on.
//!
//! The Jacobian is sparse: each roller couples to itself, the screw and the nut (at most about
//! 20 entries per roller), so the products with it in the variational equations
//! (`hb::floquet`, `hb::shooting`) run over [`Model::jacobian_pattern`] alone.

use super::drive::Sources;
use super::{state, Model};
use crate::contact::flank::{ForcePartials, ThreadSetForce};
use crate::friction::rolling::regularised_sign;
use crate::params::MAX_ROLLERS;

/// A linear function of the states as (state, coefficient) pairs.
type Grad<const N: usize> = [(usize, f64); N];

impl Model {
    /// Screw-roller force of roller `k` at `z`, `zd` with its partials.
    #[inline]
    fn screw_contact_partials(&self, k: usize, z: f64, zd: f64) -> (ThreadSetForce, ForcePartials) {
        match &self.condensed {
            Some(c) => c[k].screw.force_partials::<true>(z, zd),
            None => self
                .screw_law
                .force_partials_on::<true>(self.threads_screw(k), z, zd),
        }
    }

    /// Roller-nut force of roller `k` at `z`, `zd` with its partials.
    #[inline]
    fn nut_contact_partials(&self, k: usize, z: f64, zd: f64) -> (ThreadSetForce, ForcePartials) {
        match &self.condensed {
            Some(c) => c[k].nut.force_partials::<true>(z, zd),
            None => self
                .nut_law
                .force_partials_on::<true>(self.threads_nut(k), z, zd),
        }
    }

    /// Roller `k`'s two contacts with their partials at its contact displacements and rates
    /// `[z'_k, dz'_k/dt, z_k, dz_k/dt]`: (screw-roller force, partials, roller-nut force,
    /// partials).
    #[inline]
    fn contacts_with_partials(
        &self,
        k: usize,
        [zs, zsd, zn, znd]: [f64; 4],
    ) -> (ThreadSetForce, ForcePartials, ThreadSetForce, ForcePartials) {
        let (fs, ds) = self.screw_contact_partials(k, zs, zsd);
        let (fnut, dn) = self.nut_contact_partials(k, zn, znd);
        (fs, ds, fnut, dn)
    }

    /// The exact Jacobian d(dy/dt)/dy at state `y` under sources `src`, row-major n x n into
    /// `jac` (row = derivative, column = state; units of the states' rates per unit of each
    /// state).
    pub fn jacobian(&self, y: &[f64], src: &Sources, jac: &mut [f64]) {
        let n = self.dim();
        jac[..n * n].fill(0.0);
        self.jacobian_terms(y, src, |r, c, v| jac[r * n + c] += v);
    }

    /// [`Model::derivatives`] into `dy` and [`Model::jacobian`] into `jac` at once: each
    /// contact law is evaluated once, with its partials, for both (the variational equations
    /// of shooting and of the Floquet multipliers need both at every stage). Bit for bit the
    /// two calls' values: a law's force does not depend on whether its partials are summed.
    pub fn derivatives_and_jacobian(
        &self,
        y: &[f64],
        src: &Sources,
        dy: &mut [f64],
        jac: &mut [f64],
    ) -> super::Aux {
        let n = self.dim();
        jac[..n * n].fill(0.0);
        let mut forces = [(ThreadSetForce::default(), ThreadSetForce::default()); MAX_ROLLERS];
        self.jacobian_terms_with(
            y,
            src,
            |r, c, v| jac[r * n + c] += v,
            |k, z| {
                let c = self.contacts_with_partials(k, z);
                forces[k] = (c.0, c.2);
                c
            },
        );
        self.derivatives_with(y, src, dy, |k, _| forces[k])
    }

    /// The structurally non-zero entries (row, column) of [`Model::jacobian`], each once, in
    /// row-major order: the same for every state of the model.
    pub fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let n = self.dim();
        let mut hit = vec![false; n * n];
        let y = vec![0.0; n];
        let src = Sources {
            omega_in: 0.0,
            theta_in: 0.0,
            force: 0.0,
        };
        self.jacobian_terms(&y, &src, |r, c, _| hit[r * n + c] = true);
        (0..n * n)
            .filter(|&i| hit[i])
            .map(|i| (i / n, i % n))
            .collect()
    }

    /// Every term of the Jacobian as `add(row, column, value)` (a cell may receive several).
    /// The terms written do not depend on the state, only their values: a law's partial that
    /// is zero at this state is still added (as 0), so that [`Model::jacobian_pattern`] sees it.
    fn jacobian_terms(&self, y: &[f64], src: &Sources, add: impl FnMut(usize, usize, f64)) {
        self.jacobian_terms_with(y, src, add, |k, z| self.contacts_with_partials(k, z))
    }

    /// [`Model::jacobian_terms`] with each roller's contact forces and partials from
    /// `contacts(k, [z'_k, dz'_k/dt, z_k, dz_k/dt])`.
    #[inline(always)]
    fn jacobian_terms_with(
        &self,
        y: &[f64],
        src: &Sources,
        mut add: impl FnMut(usize, usize, f64),
        mut contacts: impl FnMut(
            usize,
            [f64; 4],
        )
            -> (ThreadSetForce, ForcePartials, ThreadSetForce, ForcePartials),
    ) {
        use state::{PHI, P_AS, P_N, P_S, U_N, U_S};
        let (js, ms, mn, mr) = (self.rotation.j_eq, self.axial.m_s, self.axial.m_n, self.m_r);
        let omega_s = self.rotation.omega(y[P_S]);
        let v_s = y[P_AS] / ms;
        let v_n = y[P_N] / mn;
        let theta_s = src.theta_in - y[PHI];
        let lpr = self.lead_per_rad;
        let fr = self.friction.as_ref().map(|f| {
            let v_slide = f.sliding_per_rad * omega_s;
            let w = omega_s / f.omega_sign;
            let t = w.tanh();
            (
                f,
                v_slide,
                f.lugre.stribeck(v_slide),
                f.lugre.stribeck_slope(v_slide),
                regularised_sign(omega_s, f.omega_sign),
                // d sgn / d p_S.
                (1.0 - t * t) / f.omega_sign / js,
            )
        });
        for k in 0..self.rollers {
            let (ur, pr, bk) = (state::u_r(k), state::p_r(k), state::beta(k));
            let v_r = y[pr] / mr;
            let u_r = y[ur];
            let (zs, zsd) =
                super::region_b::displacement(y[U_S], v_s, theta_s, omega_s, lpr, u_r, v_r);
            let (zn, znd) = super::region_d::displacement(u_r, v_r, y[U_N], v_n);
            // Gradients of the contact displacements and rates in the states.
            let g_zs: Grad<3> = [(U_S, 1.0), (PHI, -lpr), (ur, -1.0)];
            let g_zsd: Grad<3> = [(P_AS, 1.0 / ms), (P_S, lpr / js), (pr, -1.0 / mr)];
            let g_zn: Grad<2> = [(ur, 1.0), (U_N, -1.0)];
            let g_znd: Grad<2> = [(pr, 1.0 / mr), (P_N, -1.0 / mn)];
            let (fs, ds, fnut, dn) = contacts(k, [zs, zsd, zn, znd]);
            // A linear combination `coef` of a contact's axial force gradient into `row`.
            let axial_into = |row: usize, coef: f64, add: &mut dyn FnMut(usize, usize, f64)| {
                for &(c, g) in &g_zs {
                    add(row, c, coef * ds.axial_z * g);
                }
                for &(c, g) in &g_zsd {
                    add(row, c, coef * ds.axial_zdot * g);
                }
            };
            // du_R/dt = p_R / m_R.
            add(ur, pr, 1.0 / mr);
            // dp_R/dt = F_SR - F_RN.
            axial_into(pr, 1.0, &mut add);
            for &(c, g) in &g_zn {
                add(pr, c, -dn.axial_z * g);
            }
            for &(c, g) in &g_znd {
                add(pr, c, -dn.axial_zdot * g);
            }
            // The screw's axial momentum takes -sum F_SR, its angular momentum -L/2pi sum F_SR.
            axial_into(P_AS, -1.0, &mut add);
            axial_into(P_S, -lpr, &mut add);
            // The nut's momentum takes +sum F_RN.
            for &(c, g) in &g_zn {
                add(P_N, c, dn.axial_z * g);
            }
            for &(c, g) in &g_znd {
                add(P_N, c, dn.axial_zdot * g);
            }
            if let Some((f, v_slide, mu, dmu, sgn, dsgn)) = fr {
                let (nps, npn) = (self.normal_per_axial_screw, self.normal_per_axial_nut);
                let n_s = fs.elastic_sum * nps;
                let n_n = fnut.elastic_sum * npn;
                let beta = y[bk];
                let [r_beta, r_v, r_n, r_mu] = f.lugre.rate_partials(beta, v_slide, n_s, mu);
                let lg = &f.lugre;
                // Sliding speed per p_S.
                let dv = f.sliding_per_rad / js;
                // The bristle rate: beta, v (through p_S, with mu(v)), n_s (through z').
                add(bk, bk, r_beta);
                add(bk, P_S, (r_v + r_mu * dmu) * dv);
                for &(c, g) in &g_zs {
                    add(bk, c, r_n * ds.elastic_z * nps * g);
                }
                // Friction torque on the screw: F_L s L/2pi + mu_r N sgn (levers).
                // dF_L = k0 d beta + k1 d rate + k2 d v.
                let spr = f.sliding_per_rad;
                add(P_S, bk, -spr * (lg.k0 + lg.k1 * r_beta));
                let dfl_dps = lg.k1 * (r_v + r_mu * dmu) * dv + lg.k2 * dv;
                let rr = f.mu_r * (n_s * f.lever_screw + n_n * f.lever_nut);
                add(P_S, P_S, -(spr * dfl_dps + rr * dsgn));
                for &(c, g) in &g_zs {
                    let dns = ds.elastic_z * nps * g;
                    add(
                        P_S,
                        c,
                        -(spr * lg.k1 * r_n * dns + f.mu_r * sgn * f.lever_screw * dns),
                    );
                }
                for &(c, g) in &g_zn {
                    let dnn = dn.elastic_z * npn * g;
                    add(P_S, c, -(f.mu_r * sgn * f.lever_nut * dnn));
                }
            }
        }
        // Region a: dphi/dt = omega_in - omega_S, dp_S/dt = K1 phi + C1 (omega_in - omega_S) - ...
        add(PHI, P_S, -1.0 / js);
        add(P_S, PHI, self.rotation.k1);
        add(P_S, P_S, -self.rotation.c1 / js);
        // Region e: du_S/dt = v_S, dp_aS/dt = -K2 u_S - C2 v_S - sum F_SR; du_N/dt = v_N.
        add(U_S, P_AS, 1.0 / ms);
        add(P_AS, U_S, -self.axial.k2);
        add(P_AS, P_AS, -self.axial.c2 / ms);
        add(U_N, P_N, 1.0 / mn);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Inputs, Params};
    use rand::{RngExt, SeedableRng};

    /// The Jacobian against central differences of `derivatives` at states drawn around the
    /// static equilibrium (contacts loaded, rates of a vibrating screw), entry by entry relative
    /// to the column's scale. Measured worst 1.9e-8 on the default, 5.8e-10 on a 40 deg rigid-law and
    /// 6.8e-10 on a 50 deg preloaded screw (friction on); tolerance 1.9e-7, ten times the worst
    /// (the issue asks 1e-6). At every state, `derivatives_and_jacobian` must give the
    /// separate calls' values bit for bit.
    fn check(p: &Params, force: f64) {
        let model = Model::new(p, 0);
        let n = model.dim();
        let eq = crate::statics::solve(&model, force, 0.0).expect("equilibrium");
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(11);
        let src = Sources {
            omega_in: 0.0,
            theta_in: 0.0,
            force,
        };
        let mut worst = 0.0f64;
        for sample in 0..20 {
            let mut y: Vec<f64> = (0..n)
                .map(|i| {
                    let s = crate::linear::jacobian::typical(&model, i);
                    eq.y[i] + s * rng.random_range(-0.3..0.3)
                })
                .collect();
            // Every other state slides on the Stribeck bend (|v| of 0.3 to 1.5 v_s), where
            // random screw speeds rarely fall.
            if let (Some(f), true) = (&model.friction, sample % 2 == 1) {
                let v = f.lugre.v_s
                    * rng.random_range(0.3..1.5)
                    * if sample % 4 == 1 { 1.0 } else { -1.0 };
                y[state::P_S] = v / f.sliding_per_rad * model.rotation.j_eq;
            }
            let mut jac = vec![0.0; n * n];
            model.jacobian(&y, &src, &mut jac);
            let (mut dy_both, mut jac_both) = (vec![0.0; n], vec![f64::NAN; n * n]);
            model.derivatives_and_jacobian(&y, &src, &mut dy_both, &mut jac_both);
            let mut dy = vec![0.0; n];
            model.derivatives(&y, &src, &mut dy);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&dy_both), bits(&dy), "fused rates at sample {sample}");
            assert_eq!(
                bits(&jac_both),
                bits(&jac),
                "fused Jacobian at sample {sample}"
            );
            let pattern = model.jacobian_pattern();
            for c in 0..n {
                let h = 1e-6 * crate::linear::jacobian::typical(&model, c).max(y[c].abs());
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[c] += h;
                ym[c] -= h;
                let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
                model.derivatives(&yp, &src, &mut fp);
                model.derivatives(&ym, &src, &mut fm);
                for r in 0..n {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    let scale = (0..n)
                        .map(|cc| {
                            jac[r * n + cc].abs() * crate::linear::jacobian::typical(&model, cc)
                        })
                        .fold(0.0, f64::max)
                        .max(1e-300);
                    let err = (fd - jac[r * n + c]).abs()
                        * crate::linear::jacobian::typical(&model, c)
                        / scale;
                    worst = worst.max(err);
                    if jac[r * n + c] != 0.0 {
                        assert!(
                            pattern.contains(&(r, c)),
                            "entry ({r}, {c}) outside the pattern"
                        );
                    }
                }
            }
        }
        assert!(worst < 1.9e-7, "worst relative Jacobian error {worst:e}");
    }

    #[test]
    fn the_exact_jacobian_matches_central_differences_on_the_paper_model() {
        check(&Params::default_set(), 8_000.0);
    }

    #[test]
    fn the_exact_jacobian_matches_central_differences_on_the_rigid_law_at_40_degrees() {
        let inp = Inputs {
            contact_angle: 40f64.to_radians(),
            load_sharing: crate::params::LoadSharing::Uniform,
            ..Inputs::default()
        };
        check(&Params::resolve(inp).expect("params"), 5_000.0);
    }

    #[test]
    fn the_exact_jacobian_matches_central_differences_on_a_preloaded_network_at_50_degrees() {
        let inp = Inputs {
            contact_angle: 50f64.to_radians(),
            clearance: 0.0,
            preload: 2_000.0,
            ..Inputs::default()
        };
        check(&Params::resolve(inp).expect("params"), 3_000.0);
    }

    /// A LuGre law with a Stribeck bend at 1 mm/s and a 1 N normal-force floor.
    const STRIBECK_LUGRE: crate::friction::lugre::LuGre = crate::friction::lugre::LuGre {
        k0: 1e5,
        k1: 316.0,
        k2: 0.4,
        mu_c: 0.1,
        mu_s: 0.15,
        v_s: 1e-3,
        floor_n: 1.0,
    };

    /// (beta, v, F_n): on the bend, near the floor and beyond the bend.
    const LUGRE_CASES: [(f64, f64, f64); 3] = [
        (2e-6, 1e-3, 500.0),
        (-1e-6, -0.7e-3, 2.0),
        (5e-7, 3e-3, 50.0),
    ];

    /// Gaps of a flank-law test (one preloaded thread), and displacements inside the 1 nm ramp,
    /// beyond it and on the back flanks, with both directions of motion.
    const RAMP_GAPS: [f64; 3] = [-2e-9, 1e-8, 3e-8];
    const RAMP_Z: [f64; 6] = [1.05e-8, 3.04e-8, -1.03e-8, 5e-8, -4e-8, 1e-10];
    const RAMP_ZDOT: [f64; 2] = [2e-3, -2e-3];

    /// Central difference of `f` at `x` with step `h`.
    fn diff(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    /// The flank law's partials inside the 1 nm damping ramp and beyond it, on both flanks and
    /// both directions of motion, against central differences (random states rarely land in
    /// the ramp). Measured worst 6.2e-10 relative; tolerance 6.2e-9.
    #[test]
    fn flank_partials_hold_inside_the_damping_ramp() {
        let law = crate::contact::flank::FlankLaw {
            k: 1.2e10,
            c: 300.0,
            ramp_m: 1e-9,
        };
        let gaps = RAMP_GAPS;
        let mut worst = 0.0f64;
        for z in RAMP_Z {
            for zd in RAMP_ZDOT {
                let (_, d) = law.force_partials::<true>(&gaps, z, zd);
                let fz = diff(|x| law.force(&gaps, x, zd).axial, z, 1e-13);
                let fzd = diff(|v| law.force(&gaps, z, v).axial, zd, 1e-7);
                let ez = diff(|x| law.force(&gaps, x, zd).elastic_sum, z, 1e-13);
                for (a, b) in [(d.axial_z, fz), (d.axial_zdot, fzd), (d.elastic_z, ez)] {
                    worst = worst.max((a - b).abs() / b.abs().max(1.0));
                }
            }
        }
        assert!(worst < 6.2e-9, "worst {worst:e}");
    }

    /// The bristle rate's partials where the Stribeck curve bends (v near v_s) and at low
    /// normal force (near the floor), against central differences. Measured worst 1.6e-7
    /// relative (the differences' own error); tolerance 1.6e-6.
    #[test]
    fn lugre_partials_hold_on_the_stribeck_bend() {
        let lg = STRIBECK_LUGRE;
        let mut worst = 0.0f64;
        for (beta, v, fnn) in LUGRE_CASES {
            let mu = lg.stribeck(v);
            let p = lg.rate_partials(beta, v, fnn, mu);
            let rate = |b: f64, v: f64, f: f64, m: f64| lg.evaluate(b, v, f, m).beta_rate;
            let fd = [
                diff(|x| rate(x, v, fnn, mu), beta, 1e-12),
                diff(|x| rate(beta, x, fnn, mu), v, 1e-9),
                diff(|x| rate(beta, v, x, mu), fnn, 1e-4),
                diff(|x| rate(beta, v, fnn, x), mu, 1e-7),
            ];
            for (a, b) in p.iter().zip(fd) {
                worst = worst.max((a - b).abs() / b.abs().max(1e-3));
            }
            let slope = diff(|x| lg.stribeck(x), v, 1e-9);
            worst = worst.max((lg.stribeck_slope(v) - slope).abs() / slope.abs().max(1e-3));
        }
        assert!(worst < 1.6e-6, "worst {worst:e}");
    }

    /// The per-flank law of `contact::flank` as the module doc states it, written here again over
    /// dual numbers: F+ = max(0, K d+^(3/2) + c min(1, d+/ramp) dz/dt) on d+ = z - e,
    /// F- = max(0, K d-^(3/2) - c min(1, d-/ramp) dz/dt) on d- = -z - e, axial F+ - F-.
    fn flank_law_dual(
        law: &crate::contact::flank::FlankLaw,
        gaps: &[f64],
        z: num_dual::Dual64,
        zd: num_dual::Dual64,
    ) -> (num_dual::Dual64, num_dual::Dual64) {
        use num_dual::{Dual64, DualNum};
        let zero = Dual64::from_re(0.0);
        let (mut axial, mut elastic) = (zero, zero);
        for &e in gaps {
            for sign in [1.0, -1.0] {
                let d = z * sign - e;
                if d.re <= 0.0 {
                    continue;
                }
                let el = d.powf(1.5) * law.k;
                let ramp = if d.re < law.ramp_m {
                    d / law.ramp_m
                } else {
                    Dual64::from_re(1.0)
                };
                let push = el + ramp * zd * (law.c * sign);
                if push.re > 0.0 {
                    axial += push * sign;
                }
                elastic += el;
            }
        }
        (axial, elastic)
    }

    /// The flank law's hand-written partials against forward-mode dual numbers (num-dual) of
    /// the law written in the test, at 45 and 40 deg stiffnesses, inside and beyond the damping
    /// ramp, on both flanks: exact to rounding. Measured worst 2.6e-16 relative; tolerance 2.6e-15.
    #[test]
    fn flank_partials_equal_dual_numbers() {
        use num_dual::Dual64;
        let mut worst = 0.0f64;
        for k in [1.2e10, 0.9e10] {
            let law = crate::contact::flank::FlankLaw {
                k,
                c: 300.0,
                ramp_m: 1e-9,
            };
            let gaps = RAMP_GAPS;
            for z in RAMP_Z {
                for zd in RAMP_ZDOT {
                    let (_, d) = law.force_partials::<true>(&gaps, z, zd);
                    let dz = flank_law_dual(
                        &law,
                        &gaps,
                        Dual64::from_re(z).derivative(),
                        Dual64::from_re(zd),
                    );
                    let dzd = flank_law_dual(
                        &law,
                        &gaps,
                        Dual64::from_re(z),
                        Dual64::from_re(zd).derivative(),
                    );
                    for (a, b) in [
                        (d.axial_z, dz.0.eps),
                        (d.elastic_z, dz.1.eps),
                        (d.axial_zdot, dzd.0.eps),
                    ] {
                        worst = worst.max((a - b).abs() / b.abs().max(1.0));
                    }
                }
            }
        }
        assert!(worst < 2.6e-15, "worst {worst:e}");
    }

    /// The bristle rate of the LuGre law, rate = v - k0 |v| beta / (sqrt(F_n^2 + F_floor^2) mu(v))
    /// with mu(v) = mu_c + (mu_s - mu_c) exp(-(v/v_s)^2) (docs/model.md), over dual numbers in each
    /// of beta, v and F_n against `rate_partials` with the Stribeck slope: exact to rounding.
    /// Measured worst 2.2e-16 relative; tolerance 2.2e-15.
    #[test]
    fn lugre_partials_equal_dual_numbers() {
        use num_dual::{Dual64, DualNum};
        let lg = STRIBECK_LUGRE;
        let rate = |b: Dual64, v: Dual64, f: Dual64| {
            let q = v / lg.v_s;
            let mu = (-(q * q)).exp() * (lg.mu_s - lg.mu_c) + lg.mu_c;
            let g = (f * f + lg.floor_n * lg.floor_n).sqrt() * mu;
            let abs = if v.re < 0.0 { -v } else { v };
            v - abs * b * lg.k0 / g
        };
        let mut worst = 0.0f64;
        for (beta, v, fnn) in LUGRE_CASES {
            let mu = lg.stribeck(v);
            let [r_beta, r_v, r_n, r_mu] = lg.rate_partials(beta, v, fnn, mu);
            let x = Dual64::from_re;
            let d_beta = rate(x(beta).derivative(), x(v), x(fnn)).eps;
            let d_v = rate(x(beta), x(v).derivative(), x(fnn)).eps;
            let d_n = rate(x(beta), x(v), x(fnn).derivative()).eps;
            for (a, b) in [
                (r_beta, d_beta),
                (r_v + r_mu * lg.stribeck_slope(v), d_v),
                (r_n, d_n),
            ] {
                worst = worst.max((a - b).abs() / b.abs().max(1e-3));
            }
        }
        assert!(worst < 2.2e-15, "worst {worst:e}");
    }
}
