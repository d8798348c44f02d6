//! The assembled PRS model: state equations of bond-graph regions a to e (MODEL.md section 2).
//!
//! [`Model`] holds the constants and the per-thread gaps; [`Model::derivatives`] is the
//! right-hand side, allocation-free. States are the energy variables of [`state`].

pub mod bond_graph;
pub mod drive;
pub mod jacobian;
pub mod region_a;
pub mod region_b;
pub mod region_c;
pub mod region_d;
pub mod region_e;
pub mod rigid;
pub mod state;

use crate::contact::errors::MachiningErrors;
use crate::contact::flank::FlankLaw;
use crate::contact::flank::{SplitFlanks, ThreadGaps, ThreadSetForce};
use crate::friction::lugre::LuGre;
use crate::friction::rolling::regularised_sign;
use crate::network::condense::RollerLaw;
use crate::params::Params;
use drive::Sources;
use region_a::ScrewRotation;
use region_e::AxialPath;

/// Friction constants of the model, or none when friction is off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionConsts {
    /// LuGre constants.
    pub lugre: LuGre,
    /// Rolling resistance coefficient mu_r.
    pub mu_r: f64,
    /// omega_0 of the tanh sign (rad/s).
    pub omega_sign: f64,
    /// Sliding velocity per screw radian s L / 2pi (m/rad).
    pub sliding_per_rad: f64,
    /// Rolling lever at the screw-roller contact (m/rad).
    pub lever_screw: f64,
    /// Rolling lever at the roller-nut contact (m/rad).
    pub lever_nut: f64,
}

/// Friction of one roller at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollerFriction {
    /// Bristle rate d beta_k / dt (m/s).
    pub beta_rate: f64,
    /// Torque on the screw (N m): F_L s L/(2pi) plus both rolling resistances times their levers.
    pub torque: f64,
    /// Friction force of the paper's figures F_L + F_rr,SR + F_rr,RN (N).
    pub force: f64,
}

impl FrictionConsts {
    /// Friction of one roller with bristle `beta` (m), sliding speed `v_slide` (m/s), its
    /// Stribeck coefficient `mu`, regularised screw-speed sign `sgn`, and the elastic normal
    /// forces of its screw-side and nut-side flanks `n_screw`, `n_nut` (N).
    #[inline]
    pub fn roller(
        &self,
        beta: f64,
        v_slide: f64,
        mu: f64,
        sgn: f64,
        n_screw: f64,
        n_nut: f64,
    ) -> RollerFriction {
        let lg = self.lugre.evaluate(beta, v_slide, n_screw, mu);
        let rr_s = self.mu_r * n_screw * sgn;
        let rr_n = self.mu_r * n_nut * sgn;
        RollerFriction {
            beta_rate: lg.beta_rate,
            torque: lg.force * self.sliding_per_rad
                + rr_s * self.lever_screw
                + rr_n * self.lever_nut,
            force: lg.force + rr_s + rr_n,
        }
    }
}

/// The assembled model.
#[derive(Debug, Clone)]
pub struct Model {
    /// The parameters it was built from.
    pub params: Params,
    /// Number of rollers N.
    pub rollers: usize,
    /// Threads per roller n.
    pub threads: usize,
    /// L / 2pi (m/rad).
    pub lead_per_rad: f64,
    /// Region a constants.
    pub rotation: ScrewRotation,
    /// Region e constants.
    pub axial: AxialPath,
    /// Roller mass (kg).
    pub m_r: f64,
    /// Screw-roller flank law.
    pub screw_law: FlankLaw,
    /// Roller-nut flank law.
    pub nut_law: FlankLaw,
    /// Screw-roller gaps e_ki (m), ascending within each roller, `[k * n + i]`; private because
    /// the flank law's early exit relies on the order.
    gaps_screw: Vec<f64>,
    /// Roller-nut gaps (m), ascending within each roller (private, see `gaps_screw`).
    gaps_nut: Vec<f64>,
    /// The rigid-body law's split flanks where threads are shifted (the component error
    /// model's lead and thread-position errors); `None` when every thread's two flanks share
    /// its gap, and then the law is the paper's per-thread law exactly.
    shifted: Option<Shifted>,
    /// Clearance b used by the elastic deformation x_el (m); 0 when preloaded (a resolved
    /// parameter set never has both).
    pub clearance_m: f64,
    /// 1 / (sin alpha cos lambda_S): axial to normal force, screw side.
    pub normal_per_axial_screw: f64,
    /// 1 / (sin alpha cos lambda_N): axial to normal force, nut side.
    pub normal_per_axial_nut: f64,
    /// Friction, when on.
    pub friction: Option<FrictionConsts>,
    /// Condensed thread-network laws of each roller (elastic load sharing, or a double nut),
    /// replacing the per-thread rigid-body law; `None` for the paper's uniform model.
    pub condensed: Option<std::sync::Arc<Vec<RollerLaw>>>,
    /// Why the condensed laws could not be built (statics then fails with this reason).
    pub condense_error: Option<String>,
}

/// Split flank thresholds of every roller, `[k * n + j]`, each roller's ascending
/// (`contact::flank::SplitFlanks`), and every thread's (gap, shift) in thread order.
#[derive(Debug, Clone, PartialEq)]
struct Shifted {
    front_screw: Vec<f64>,
    back_screw: Vec<f64>,
    front_nut: Vec<f64>,
    back_nut: Vec<f64>,
    screw: Vec<(f64, f64)>,
    nut: Vec<(f64, f64)>,
}

impl Shifted {
    /// The thresholds t+ = e - s and t- = e + s of gaps `e` and shifts `s` (m), sorted within
    /// each roller of `nt` threads.
    fn new(nt: usize, screw: Vec<(f64, f64)>, nut: Vec<(f64, f64)>) -> Shifted {
        let sorted = |v: &[(f64, f64)], sign: f64| -> Vec<f64> {
            let mut t: Vec<f64> = v.iter().map(|&(e, sh)| e + sign * sh).collect();
            for chunk in t.chunks_mut(nt) {
                chunk.sort_by(f64::total_cmp);
            }
            t
        };
        Shifted {
            front_screw: sorted(&screw, -1.0),
            back_screw: sorted(&screw, 1.0),
            front_nut: sorted(&nut, -1.0),
            back_nut: sorted(&nut, 1.0),
            screw,
            nut,
        }
    }
}

/// Aggregates computed alongside the derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Aux {
    /// Sum of screw-roller axial forces sum F_SR (N).
    pub sum_screw: f64,
    /// Sum of roller-nut axial forces sum F_RN (N).
    pub sum_nut: f64,
    /// Friction force of the paper's figures: sum (F_L + F_rr,SR + F_rr,RN) (N).
    pub friction_force: f64,
    /// Friction torque on the screw T_f (N m).
    pub friction_torque: f64,
}

impl Model {
    /// Builds the model with the machining errors of stream `stream` (single runs use 0) of the
    /// configured error model.
    pub fn new(params: &Params, stream: u64) -> Model {
        let errors = MachiningErrors::of(params, params.inputs.seed, stream);
        Model::with_errors(params, &errors)
    }

    /// Builds the model with the given machining errors.
    pub fn with_errors(params: &Params, errors: &MachiningErrors) -> Model {
        Model::with_errors_from(params, errors, None).0
    }

    /// [`Model::with_errors`], its thread network's table nodes started from `warm`, the nodes
    /// of the same assembly and errors at another design (used where both are clearances)
    /// (`network::condense::roller_laws_from`), and its own nodes for the next clearance
    /// (`None` where the model has no network or its build failed).
    pub fn with_errors_from(
        params: &Params,
        errors: &MachiningErrors,
        warm: Option<&[crate::network::condense::LadderSolutions]>,
    ) -> (
        Model,
        Option<Vec<crate::network::condense::LadderSolutions>>,
    ) {
        let inp = &params.inputs;
        let (nr, nt) = (params.rollers(), params.threads());
        let base_s = params.base_gap_m(params.k_screw);
        let base_n = params.base_gap_m(params.k_nut);
        let sorted = |base: f64, err: &[f64]| {
            let mut g: Vec<f64> = err.iter().map(|s| base + s).collect();
            for chunk in g.chunks_mut(nt) {
                chunk.sort_by(f64::total_cmp);
            }
            g
        };
        let kin = params.kinematics();
        let friction = inp.friction.then(|| FrictionConsts {
            lugre: LuGre {
                k0: params.lugre_k0_eff,
                k1: params.lugre_k1_eff,
                k2: inp.lugre_k2,
                mu_c: inp.mu_c,
                mu_s: inp.mu_s,
                v_s: inp.lugre_vs,
                floor_n: inp.normal_force_floor,
            },
            mu_r: inp.mu_r,
            omega_sign: inp.omega_sign,
            sliding_per_rad: kin.sliding_per_rad(inp.slide_roll),
            lever_screw: kin.rolling_lever_screw(inp.d_s / 2.0, inp.slide_roll),
            lever_nut: kin.rolling_lever_nut(inp.d_n / 2.0, inp.slide_roll),
        });
        let sa = inp.contact_angle.sin();
        let needs_network = inp.load_sharing == crate::params::LoadSharing::Elastic
            || (inp.preload > 0.0 && inp.preload_method == crate::params::PreloadMethod::DoubleNut);
        let mut nodes = None;
        let (condensed, condense_error) = if needs_network {
            match crate::network::condense::roller_laws_from(params, errors, warm) {
                Ok((l, solved)) => {
                    nodes = solved;
                    (Some(std::sync::Arc::new(l)), None)
                }
                // The bare message: `statics::solve` raises it as `Error::Statics` again, whose
                // display adds the "static equilibrium: " prefix once (it was doubled).
                Err(crate::error::Error::Statics(m)) => (None, Some(m)),
                Err(e) => (None, Some(e.to_string())),
            }
        } else {
            (None, None)
        };
        let model = Model {
            condensed,
            condense_error,
            rollers: nr,
            threads: nt,
            lead_per_rad: kin.lead_per_rad(),
            rotation: ScrewRotation {
                k1: params.k1,
                c1: params.c1,
                j_eq: params.j_eq,
            },
            axial: AxialPath {
                k2: params.k2_eff,
                c2: params.c2,
                m_s: params.m_screw,
                m_n: params.m_nut_total,
            },
            m_r: params.m_roller,
            screw_law: FlankLaw {
                k: params.k_screw,
                c: params.c_screw,
                ramp_m: inp.damping_ramp,
            },
            nut_law: FlankLaw {
                k: params.k_nut,
                c: params.c_nut,
                ramp_m: inp.damping_ramp,
            },
            gaps_screw: sorted(base_s, &errors.screw),
            gaps_nut: sorted(base_n, &errors.nut),
            shifted: errors.has_shifts().then(|| {
                let pairs = |base: f64, e: &[f64], sh: &[f64]| -> Vec<(f64, f64)> {
                    e.iter().zip(sh).map(|(&e, &s)| (base + e, s)).collect()
                };
                Shifted::new(
                    nt,
                    pairs(base_s, &errors.screw, &errors.screw_shift),
                    pairs(base_n, &errors.nut, &errors.nut_shift),
                )
            }),
            clearance_m: inp.clearance,
            normal_per_axial_screw: 1.0 / (sa * params.helix_screw_rad.cos()),
            normal_per_axial_nut: 1.0 / (sa * params.helix_nut_rad.cos()),
            friction,
            params: params.clone(),
        };
        (model, nodes)
    }

    /// Number of states 6 + 3N.
    pub fn dim(&self) -> usize {
        state::dim(self.rollers)
    }

    /// Every screw-roller gap e_ki (m), ascending within each roller, `[k * n + i]`.
    pub fn gaps_screw(&self) -> &[f64] {
        &self.gaps_screw
    }

    /// Every roller-nut gap (m), ascending within each roller, `[k * n + i]`.
    pub fn gaps_nut(&self) -> &[f64] {
        &self.gaps_nut
    }

    /// Gaps of roller `k` on the screw side (ascending, m).
    #[inline]
    pub fn roller_gaps_screw(&self, k: usize) -> &[f64] {
        &self.gaps_screw[k * self.threads..(k + 1) * self.threads]
    }

    /// Gaps of roller `k` on the nut side (ascending, m).
    #[inline]
    pub fn roller_gaps_nut(&self, k: usize) -> &[f64] {
        &self.gaps_nut[k * self.threads..(k + 1) * self.threads]
    }

    /// The rigid-body law's gaps of roller `k` on the screw side: its sorted gaps, or its
    /// split flanks where threads are shifted.
    #[inline]
    pub fn threads_screw(&self, k: usize) -> ThreadGaps<'_> {
        let split = self
            .shifted
            .as_ref()
            .map(|s| (&s.front_screw, &s.back_screw));
        self.threads_of(k, &self.gaps_screw, split)
    }

    /// The rigid-body law's gaps of roller `k` on the nut side ([`Self::threads_screw`]).
    #[inline]
    pub fn threads_nut(&self, k: usize) -> ThreadGaps<'_> {
        let split = self.shifted.as_ref().map(|s| (&s.front_nut, &s.back_nut));
        self.threads_of(k, &self.gaps_nut, split)
    }

    /// Roller `k`'s slice of one interface's gaps, or of its split thresholds.
    #[inline]
    fn threads_of<'a>(
        &self,
        k: usize,
        gaps: &'a [f64],
        split: Option<(&'a Vec<f64>, &'a Vec<f64>)>,
    ) -> ThreadGaps<'a> {
        let r = k * self.threads..(k + 1) * self.threads;
        match split {
            None => ThreadGaps::Symmetric(&gaps[r]),
            Some((front, back)) => ThreadGaps::Split(SplitFlanks {
                front: &front[r.clone()],
                back: &back[r],
            }),
        }
    }

    /// Screw-roller force of roller `k` at displacement `z` (m) and rate `zd` (m/s).
    #[inline]
    pub fn screw_contact(&self, k: usize, z: f64, zd: f64) -> ThreadSetForce {
        match &self.condensed {
            Some(c) => c[k].screw.force(z, zd),
            None => self.screw_law.force_on(self.threads_screw(k), z, zd),
        }
    }

    /// Roller-nut force of roller `k` at displacement `z` (m) and rate `zd` (m/s).
    #[inline]
    pub fn nut_contact(&self, k: usize, z: f64, zd: f64) -> ThreadSetForce {
        match &self.condensed {
            Some(c) => c[k].nut.force(z, zd),
            None => self.nut_law.force_on(self.threads_nut(k), z, zd),
        }
    }

    /// Elastic screw-roller force (N) and tangent (N/m) of roller `k` at `z` (m).
    #[inline]
    pub fn screw_elastic(&self, k: usize, z: f64) -> (f64, f64) {
        match &self.condensed {
            Some(c) => c[k].screw.elastic_force_and_stiffness(z),
            None => self.screw_law.elastic_on(self.threads_screw(k), z),
        }
    }

    /// Elastic roller-nut force (N) and tangent (N/m) of roller `k` at `z` (m).
    #[inline]
    pub fn nut_elastic(&self, k: usize, z: f64) -> (f64, f64) {
        match &self.condensed {
            Some(c) => c[k].nut.elastic_force_and_stiffness(z),
            None => self.nut_law.elastic_on(self.threads_nut(k), z),
        }
    }

    /// Largest flank penetration (m) of roller `k` at contact displacements `zs`, `zn` (m).
    pub fn max_penetration(&self, k: usize, zs: f64, zn: f64) -> f64 {
        match &self.condensed {
            Some(c) => c[k]
                .screw
                .max_penetration(zs)
                .max(c[k].nut.max_penetration(zn)),
            None => FlankLaw::max_penetration_on(self.threads_screw(k), zs)
                .max(FlankLaw::max_penetration_on(self.threads_nut(k), zn)),
        }
    }

    /// Solves every node of the thread network's condensed tables (they are otherwise solved
    /// as the lookups reach them, `network::condense`): the cost of the whole tables, for
    /// timing. The first node that cannot be solved says why.
    pub fn solve_whole_tables(&self) -> crate::error::Result<()> {
        for law in self.condensed.iter().flat_map(|c| c.iter()) {
            law.screw.columns()?;
            law.nut.columns()?;
        }
        Ok(())
    }

    /// Whether the contacts carry an internal preload at zero load.
    pub fn preloaded(&self) -> bool {
        match &self.condensed {
            Some(_) => self.params.inputs.preload > 0.0,
            None => {
                // Both flanks of some thread touch at rest on each interface.
                match &self.shifted {
                    None => {
                        self.gaps_screw.iter().any(|&g| g < 0.0)
                            && self.gaps_nut.iter().any(|&g| g < 0.0)
                    }
                    Some(sh) => {
                        let both = |v: &[(f64, f64)]| v.iter().any(|&(e, s)| e - s.abs() < 0.0);
                        both(&sh.screw) && both(&sh.nut)
                    }
                }
            }
        }
    }

    /// Contact displacements (z'_k, dz'_k/dt, z_k, dz_k/dt) of roller `k` (m, m/s).
    #[inline]
    pub fn contact_displacements(&self, y: &[f64], src: &Sources, k: usize) -> [f64; 4] {
        let omega_s = self.rotation.omega(y[state::P_S]);
        let v_s = y[state::P_AS] / self.axial.m_s;
        let v_n = y[state::P_N] / self.axial.m_n;
        let theta_s = src.theta_in - y[state::PHI];
        let v_r = y[state::p_r(k)] / self.m_r;
        let (zs, zsd) = region_b::displacement(
            y[state::U_S],
            v_s,
            theta_s,
            omega_s,
            self.lead_per_rad,
            y[state::u_r(k)],
            v_r,
        );
        let (zn, znd) = region_d::displacement(y[state::u_r(k)], v_r, y[state::U_N], v_n);
        [zs, zsd, zn, znd]
    }

    /// The right-hand side dy/dt at state `y` under source values `src`; returns aggregates.
    #[inline]
    pub fn derivatives(&self, y: &[f64], src: &Sources, dy: &mut [f64]) -> Aux {
        self.derivatives_with(y, src, dy, |k, [zs, zsd, zn, znd]| {
            (self.screw_contact(k, zs, zsd), self.nut_contact(k, zn, znd))
        })
    }

    /// [`Model::derivatives`] with each roller's contact forces (screw-roller, roller-nut) from
    /// `contacts(k, [z'_k, dz'_k/dt, z_k, dz_k/dt])`: the one assembly of the right-hand side,
    /// whether the forces are evaluated here or were evaluated with their partials
    /// ([`Model::derivatives_and_jacobian`]).
    #[inline(always)]
    fn derivatives_with(
        &self,
        y: &[f64],
        src: &Sources,
        dy: &mut [f64],
        mut contacts: impl FnMut(usize, [f64; 4]) -> (ThreadSetForce, ThreadSetForce),
    ) -> Aux {
        let omega_s = self.rotation.omega(y[state::P_S]);
        let v_s = y[state::P_AS] / self.axial.m_s;
        let v_n = y[state::P_N] / self.axial.m_n;
        let theta_s = src.theta_in - y[state::PHI];
        let lpr = self.lead_per_rad;
        let fr = self.friction.as_ref().map(|f| {
            let v_slide = f.sliding_per_rad * omega_s;
            (
                f,
                v_slide,
                f.lugre.stribeck(v_slide),
                regularised_sign(omega_s, f.omega_sign),
            )
        });
        let mut aux = Aux::default();
        // Rollers in blocks of eight: first each roller's contacts, its elastic flank-load sums
        // (screw, nut) kept, then the block's friction, so that the rollers' bristle rates (a
        // square root and a division each) run back to back, independent of each other,
        // instead of each waiting behind its roller's contact laws. Every sum adds the same
        // terms in the same order as one pass over the rollers would; nothing is allocated.
        const BLOCK: usize = 8;
        for first in (0..self.rollers).step_by(BLOCK) {
            let block = first..(first + BLOCK).min(self.rollers);
            let mut elastic = [(0.0f64, 0.0f64); BLOCK];
            for k in block.clone() {
                let v_r = y[state::p_r(k)] / self.m_r;
                let u_r = y[state::u_r(k)];
                let (zs, zsd) =
                    region_b::displacement(y[state::U_S], v_s, theta_s, omega_s, lpr, u_r, v_r);
                let (zn, znd) = region_d::displacement(u_r, v_r, y[state::U_N], v_n);
                let (fs, fnut) = contacts(k, [zs, zsd, zn, znd]);
                dy[state::u_r(k)] = v_r;
                dy[state::p_r(k)] = region_c::momentum_rate(fs.axial, fnut.axial);
                aux.sum_screw += fs.axial;
                aux.sum_nut += fnut.axial;
                elastic[k - first] = (fs.elastic_sum, fnut.elastic_sum);
            }
            for k in block {
                let (e_s, e_n) = elastic[k - first];
                match fr {
                    Some((f, v_slide, mu, sgn)) => {
                        let n_s = e_s * self.normal_per_axial_screw;
                        let n_n = e_n * self.normal_per_axial_nut;
                        let rf = f.roller(y[state::beta(k)], v_slide, mu, sgn, n_s, n_n);
                        dy[state::beta(k)] = rf.beta_rate;
                        aux.friction_torque += rf.torque;
                        aux.friction_force += rf.force;
                    }
                    None => dy[state::beta(k)] = 0.0,
                }
            }
        }
        let (dphi, dps) = self.rotation.rates(
            y[state::PHI],
            omega_s,
            src.omega_in,
            lpr * aux.sum_screw,
            aux.friction_torque,
        );
        dy[state::PHI] = dphi;
        dy[state::P_S] = dps;
        dy[state::U_S] = v_s;
        dy[state::P_AS] = self.axial.screw_rate(y[state::U_S], v_s, aux.sum_screw);
        dy[state::U_N] = v_n;
        dy[state::P_N] = self.axial.nut_rate(aux.sum_nut, src.force);
        aux
    }

    /// Axial deformation x = (L/2pi) theta_in - u_N (m).
    pub fn deformation(&self, y: &[f64], src: &Sources) -> f64 {
        self.lead_per_rad * src.theta_in - y[state::U_N]
    }

    /// Elastic part of the axial deformation, leaving out the gap traverse (m):
    /// x_el = (L/2pi) phi - u_S + mean_k[(z'_k - clamp(z'_k, -b, b)) + (z_k - clamp(z_k, -b, b))].
    pub fn elastic_deformation(&self, y: &[f64], src: &Sources) -> f64 {
        let b = self.clearance_m;
        let mut acc = 0.0;
        for k in 0..self.rollers {
            let [zs, _, zn, _] = self.contact_displacements(y, src, k);
            acc += (zs - zs.clamp(-b, b)) + (zn - zn.clamp(-b, b));
        }
        self.lead_per_rad * y[state::PHI] - y[state::U_S] + acc / self.rollers as f64
    }

    /// Number of thread flanks in contact over every roller and both interfaces (screw-roller
    /// and roller-nut; each engaged thread has a front and a back flank): 0 to 4 N n.
    pub fn flanks_in_contact(&self, y: &[f64], src: &Sources) -> usize {
        (0..self.rollers)
            .map(|k| {
                let [zs, _, zn, _] = self.contact_displacements(y, src, k);
                FlankLaw::flanks_in_contact_on(self.threads_screw(k), zs)
                    + FlankLaw::flanks_in_contact_on(self.threads_nut(k), zn)
            })
            .sum()
    }

    /// Nut velocity (m/s).
    pub fn nut_velocity(&self, y: &[f64]) -> f64 {
        y[state::P_N] / self.axial.m_n
    }

    /// Total stored energy (J): kinetic of every inertia plus torsion, compression and Hertz
    /// potential. Bristle energy is not included (friction off in energy checks).
    pub fn energy(&self, y: &[f64], src: &Sources) -> f64 {
        let mut e = self.rotation.energy(y[state::PHI], y[state::P_S])
            + self
                .axial
                .energy(y[state::U_S], y[state::P_AS], y[state::P_N]);
        for k in 0..self.rollers {
            let [zs, _, zn, _] = self.contact_displacements(y, src, k);
            let p = y[state::p_r(k)];
            e += 0.5 * p * p / self.m_r;
            e += match &self.condensed {
                Some(c) => c[k].screw.potential(zs) + c[k].nut.potential(zn),
                None => {
                    self.screw_law.potential_on(self.threads_screw(k), zs)
                        + self.nut_law.potential_on(self.threads_nut(k), zn)
                }
            };
        }
        e
    }

    /// Per-thread elastic axial loads (N) of roller `k` on (screw, nut) at state `y`: the load
    /// sharing over threads, in the order of the sorted gaps (the rigid-body law; with condensed
    /// network laws each thread gets the roller's mean share, the thread-resolved loads being
    /// those of `network::loads`).
    pub fn thread_loads(&self, y: &[f64], src: &Sources, k: usize) -> (Vec<f64>, Vec<f64>) {
        let [zs, _, zn, _] = self.contact_displacements(y, src, k);
        if self.condensed.is_some() {
            let n = self.threads as f64;
            return (
                vec![self.screw_elastic(k, zs).0 / n; self.threads],
                vec![self.nut_elastic(k, zn).0 / n; self.threads],
            );
        }
        if let Some(sh) = &self.shifted {
            // Thread order; each thread's two flanks with their own thresholds.
            let r = k * self.threads..(k + 1) * self.threads;
            let one = |law: &FlankLaw, v: &[(f64, f64)], z: f64| -> Vec<f64> {
                v.iter()
                    .map(|&(e, s)| {
                        let f = SplitFlanks {
                            front: &[e - s],
                            back: &[e + s],
                        };
                        law.elastic_split(f, z).0
                    })
                    .collect()
            };
            return (
                one(&self.screw_law, &sh.screw[r.clone()], zs),
                one(&self.nut_law, &sh.nut[r], zn),
            );
        }
        let one = |law: &FlankLaw, gaps: &[f64], z: f64| -> Vec<f64> {
            gaps.iter()
                .map(|&e| law.elastic_force_and_stiffness(&[e], z).0)
                .collect()
        };
        (
            one(&self.screw_law, self.roller_gaps_screw(k), zs),
            one(&self.nut_law, self.roller_gaps_nut(k), zn),
        )
    }
}

/// A model under a drive: the ODE system the integrators solve.
#[derive(Debug, Clone, Copy)]
pub struct Driven<'a> {
    /// The model.
    pub model: &'a Model,
    /// The sources' time histories.
    pub drive: drive::Drive,
}

impl crate::solver::OdeSystem for Driven<'_> {
    fn dim(&self) -> usize {
        self.model.dim()
    }

    #[inline]
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.model.derivatives(y, &self.drive.at(t), dy);
    }

    fn state_name(&self, i: usize) -> String {
        state::name(i)
    }
}
