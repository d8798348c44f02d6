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

/// The sums of a thread set's flanks while they are added up.
#[derive(Default)]
struct Acc {
    axial: f64,
    elastic: f64,
    d: ForcePartials,
}

impl Acc {
    fn finish(self) -> (ThreadSetForce, ForcePartials) {
        (
            ThreadSetForce {
                axial: self.axial,
                elastic_sum: self.elastic,
            },
            self.d,
        )
    }
}

/// One flank's law ([`FlankLaw::flank_terms`]): load (N, negative where the damping would
/// pull), its Hertz part (N), and d load / dz (N/m), d load / d zdot (N s/m), d Hertz / d(d)
/// (N/m).
#[derive(Default)]
struct FlankTerms {
    load: f64,
    elastic: f64,
    load_z: f64,
    load_zdot: f64,
    elastic_z: f64,
}

/// Two lanes of a thread set's flank sums ([`Lanes::pairs`]): axial load, elastic load and
/// the three partials, each lane its own sum.
struct Lanes<'a> {
    law: &'a FlankLaw,
    /// The flanks' rate (m/s) and 1 / ramp (1/m).
    v: f64,
    inv_ramp: f64,
    /// [axial, elastic, d axial / dz, d axial / d zdot, d elastic / dz], each per lane.
    sums: [[f64; 2]; 5],
}

impl<'a> Lanes<'a> {
    fn new(law: &'a FlankLaw, v: f64, inv_ramp: f64) -> Lanes<'a> {
        Lanes {
            law,
            v,
            inv_ramp,
            sums: [[0.0; 2]; 5],
        }
    }

    /// One flank at penetration `d` > 0 (m) into lane `l`: the law's terms, a pulling load
    /// and its slopes counted as zero.
    #[inline(always)]
    fn add<const PARTIALS: bool>(&mut self, l: usize, d: f64) {
        let t = self.law.flank_terms::<PARTIALS>(d, self.v, self.inv_ramp);
        let on = t.load > 0.0;
        self.sums[0][l] += if on { t.load } else { 0.0 };
        self.sums[1][l] += t.elastic;
        if PARTIALS {
            self.sums[2][l] += if on { t.load_z } else { 0.0 };
            self.sums[3][l] += if on { t.load_zdot } else { 0.0 };
            self.sums[4][l] += t.elastic_z;
        }
    }

    /// The flanks of thresholds `ts` (every one in contact: penetration x - t > 0) added two at
    /// a time: lane 0 sums the flanks of even index, lane 1 those of odd index (an odd last
    /// flank joins lane 0). The per-flank law of [`FlankLaw::flank_terms`]; its sums in that
    /// order on every machine (SSE2 on x86_64, whose lane operations round as the scalar ones
    /// do, [`Self::pairs_scalar`] elsewhere).
    #[inline(always)]
    fn pairs<const PARTIALS: bool>(&mut self, ts: &[f64], x: f64) {
        #[cfg(target_arch = "x86_64")]
        self.pairs_sse2::<PARTIALS>(ts, x);
        #[cfg(not(target_arch = "x86_64"))]
        self.pairs_scalar::<PARTIALS>(ts, x);
    }

    /// [`Self::pairs`] written lane by lane without intrinsics: the same operations in the
    /// same order, so the same values (unit test `the_flank_pairs_are_the_scalar_lanes`).
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    fn pairs_scalar<const PARTIALS: bool>(&mut self, ts: &[f64], x: f64) {
        for (i, &t) in ts.iter().enumerate() {
            self.add::<PARTIALS>(i % 2, x - t);
        }
    }

    /// [`Self::pairs`] by SSE2 (part of the x86_64 baseline).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn pairs_sse2<const PARTIALS: bool>(&mut self, ts: &[f64], x: f64) {
        use std::arch::x86_64::*;
        let law = self.law;
        let split = |a: __m128d| -> [f64; 2] {
            let mut l = [0.0f64; 2];
            // SAFETY: SSE2 is part of the x86_64 baseline; `l` has room for two doubles.
            unsafe { _mm_storeu_pd(l.as_mut_ptr(), a) };
            l
        };
        // SAFETY: SSE2 is part of the x86_64 baseline; every load reads ts[i], ts[i + 1] with
        // i + 2 <= ts.len().
        let sums = unsafe {
            let (xv, kv, vv, ir, one, zero) = (
                _mm_set1_pd(x),
                _mm_set1_pd(law.k),
                _mm_set1_pd(self.v),
                _mm_set1_pd(self.inv_ramp),
                _mm_set1_pd(1.0),
                _mm_setzero_pd(),
            );
            // c / ramp v, the damping's slope inside the ramp, as `flank_terms` forms it.
            let (kt15, cirv, cc) = (
                _mm_set1_pd(1.5 * law.k),
                _mm_set1_pd(law.c * self.inv_ramp * self.v),
                _mm_set1_pd(law.c),
            );
            let (mut ax, mut el, mut dz, mut dzd, mut elz) = (zero, zero, zero, zero, zero);
            let mut i = 0;
            while i + 2 <= ts.len() {
                let t = _mm_loadu_pd(ts.as_ptr().add(i));
                let d = _mm_sub_pd(xv, t);
                let sq = _mm_sqrt_pd(d);
                let e = _mm_mul_pd(_mm_mul_pd(kv, d), sq);
                let dr = _mm_mul_pd(d, ir);
                let r = _mm_min_pd(dr, one);
                let load = _mm_add_pd(e, _mm_mul_pd(_mm_mul_pd(cc, r), vv));
                let on = _mm_cmpgt_pd(load, zero);
                ax = _mm_add_pd(ax, _mm_and_pd(on, load));
                el = _mm_add_pd(el, e);
                if PARTIALS {
                    let kt = _mm_mul_pd(kt15, sq);
                    let dzi = _mm_add_pd(kt, _mm_and_pd(_mm_cmplt_pd(dr, one), cirv));
                    dz = _mm_add_pd(dz, _mm_and_pd(on, dzi));
                    dzd = _mm_add_pd(dzd, _mm_and_pd(on, _mm_mul_pd(cc, r)));
                    elz = _mm_add_pd(elz, kt);
                }
                i += 2;
            }
            [split(ax), split(el), split(dz), split(dzd), split(elz)]
        };
        // Into the lanes' sums (+0.0 on fresh lanes, and no SSE2 sum is -0.0, so on fresh lanes
        // these are the sums themselves).
        for (lane, sum) in self.sums.iter_mut().zip(sums) {
            lane[0] += sum[0];
            lane[1] += sum[1];
        }
        if ts.len() % 2 == 1 {
            self.add::<PARTIALS>(0, x - ts[ts.len() - 1]);
        }
    }

    /// The lanes added to `acc` for flanks of direction `dir`.
    #[inline(always)]
    fn finish<const PARTIALS: bool>(self, dir: f64, acc: &mut Acc) {
        let s = |k: usize| self.sums[k][0] + self.sums[k][1];
        acc.axial += dir * s(0);
        acc.elastic += s(1);
        if PARTIALS {
            acc.d.axial_z += s(2);
            acc.d.axial_zdot += s(3);
            acc.d.elastic_z += dir * s(4);
        }
    }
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
        // Both flanks of a thread share its gap: the split flanks with both lists the gaps.
        self.force_partials_split::<PARTIALS>(
            SplitFlanks {
                front: gaps_sorted,
                back: gaps_sorted,
            },
            z,
            zdot,
        )
    }

    /// The per-flank law at penetration `d` > 0 (m) and flank rate `v` (m/s): the load
    /// K d^(3/2) + c min(1, d / ramp) v (negative where the damping would pull), its Hertz
    /// part, and with `PARTIALS` their slopes (zero without).
    #[inline(always)]
    fn flank_terms<const PARTIALS: bool>(&self, d: f64, v: f64, inv_ramp: f64) -> FlankTerms {
        let s = d.sqrt();
        let elastic = self.k * d * s;
        let ramp = (d * inv_ramp).min(1.0);
        let load = elastic + self.c * ramp * v;
        let mut t = FlankTerms {
            load,
            elastic,
            ..FlankTerms::default()
        };
        if PARTIALS {
            let dramp = if d * inv_ramp < 1.0 { inv_ramp } else { 0.0 };
            t.elastic_z = 1.5 * self.k * s;
            t.load_z = t.elastic_z + self.c * dramp * v;
            t.load_zdot = self.c * ramp;
        }
        t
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

/// The threads of one roller on one interface whose two flanks have different gaps (a thread
/// shifted along the axis, `contact::errors`): `front` holds the thresholds t+ = e - s of the
/// flanks loaded by a positive displacement (penetration z - t+), `back` those of the other
/// flanks t- = e + s (penetration -z - t-), each ascending. With every shift zero both lists
/// are the gaps and every function here equals its symmetric counterpart of [`FlankLaw`] up to
/// the order of the sum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitFlanks<'a> {
    /// Front-flank thresholds t+ (m), ascending.
    pub front: &'a [f64],
    /// Back-flank thresholds t- (m), ascending.
    pub back: &'a [f64],
}

impl FlankLaw {
    /// [`Self::force_partials`] of threads with split flanks.
    #[inline]
    pub fn force_partials_split<const PARTIALS: bool>(
        &self,
        f: SplitFlanks,
        z: f64,
        zdot: f64,
    ) -> (ThreadSetForce, ForcePartials) {
        let inv_ramp = 1.0 / self.ramp_m;
        let mut acc = Acc::default();
        let nf = f.front.iter().take_while(|&&t| z - t > 0.0).count();
        let nb = f.back.iter().take_while(|&&t| -z - t > 0.0).count();
        // Each side's flanks in contact (penetration x - t, x = dir z), at the rate dir zdot.
        for (ts, x, dir) in [(&f.front[..nf], z, 1.0), (&f.back[..nb], -z, -1.0)] {
            let mut lanes = Lanes::new(self, dir * zdot, inv_ramp);
            lanes.pairs::<PARTIALS>(ts, x);
            lanes.finish::<PARTIALS>(dir, &mut acc);
        }
        acc.finish()
    }

    /// [`Self::elastic_force_and_stiffness`] of threads with split flanks (N, N/m).
    #[inline]
    pub fn elastic_split(&self, f: SplitFlanks, z: f64) -> (f64, f64) {
        let (mut force, mut kt) = (0.0, 0.0);
        for &t in f.front.iter().take_while(|&&t| z - t > 0.0) {
            let s = (z - t).sqrt();
            force += self.k * (z - t) * s;
            kt += 1.5 * self.k * s;
        }
        for &t in f.back.iter().take_while(|&&t| -z - t > 0.0) {
            let s = (-z - t).sqrt();
            force -= self.k * (-z - t) * s;
            kt += 1.5 * self.k * s;
        }
        (force, kt)
    }

    /// [`Self::potential`] of threads with split flanks (J).
    pub fn potential_split(&self, f: SplitFlanks, z: f64) -> f64 {
        let e = |d: f64| {
            let d = d.max(0.0);
            0.4 * self.k * d * d * d.sqrt()
        };
        f.front.iter().map(|&t| e(z - t)).sum::<f64>()
            + f.back.iter().map(|&t| e(-z - t)).sum::<f64>()
    }

    /// [`Self::flanks_in_contact`] of threads with split flanks.
    pub fn flanks_in_contact_split(f: SplitFlanks, z: f64) -> usize {
        f.front.iter().take_while(|&&t| z - t > 0.0).count()
            + f.back.iter().take_while(|&&t| -z - t > 0.0).count()
    }

    /// [`Self::max_penetration`] of threads with split flanks (m).
    pub fn max_penetration_split(f: SplitFlanks, z: f64) -> f64 {
        let front = f.front.first().map_or(0.0, |&t| z - t);
        let back = f.back.first().map_or(0.0, |&t| -z - t);
        front.max(back).max(0.0)
    }
}

/// The gaps of one roller's threads on one interface: one gap per thread for both flanks (the
/// paper's model and every model without shifted threads), or split flanks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ThreadGaps<'a> {
    /// One gap per thread, ascending (m).
    Symmetric(&'a [f64]),
    /// Front and back thresholds ([`SplitFlanks`]).
    Split(SplitFlanks<'a>),
}

impl ThreadGaps<'_> {
    /// The distance (m) from displacement `z` to the nearest kink of the law (a flank's contact
    /// edge or the end of its damping ramp `ramp_m`).
    pub fn kink_distance(&self, z: f64, ramp_m: f64) -> f64 {
        let near = |edges: &[f64], x: f64| {
            edges
                .iter()
                .flat_map(|&e| [e, e + ramp_m])
                .fold(f64::INFINITY, |d, edge| d.min((x - edge).abs()))
        };
        match self {
            ThreadGaps::Symmetric(g) => near(g, z).min(near(g, -z)),
            ThreadGaps::Split(f) => near(f.front, z).min(near(f.back, -z)),
        }
    }
}

impl FlankLaw {
    /// [`Self::force`] on either kind of gaps.
    #[inline]
    pub fn force_on(&self, g: ThreadGaps, z: f64, zdot: f64) -> ThreadSetForce {
        self.force_partials_on::<false>(g, z, zdot).0
    }

    /// [`Self::force_partials`] on either kind of gaps.
    #[inline]
    pub fn force_partials_on<const PARTIALS: bool>(
        &self,
        g: ThreadGaps,
        z: f64,
        zdot: f64,
    ) -> (ThreadSetForce, ForcePartials) {
        match g {
            ThreadGaps::Symmetric(gaps) => self.force_partials::<PARTIALS>(gaps, z, zdot),
            ThreadGaps::Split(f) => self.force_partials_split::<PARTIALS>(f, z, zdot),
        }
    }

    /// [`Self::elastic_force_and_stiffness`] on either kind of gaps (N, N/m).
    #[inline]
    pub fn elastic_on(&self, g: ThreadGaps, z: f64) -> (f64, f64) {
        match g {
            ThreadGaps::Symmetric(gaps) => self.elastic_force_and_stiffness(gaps, z),
            ThreadGaps::Split(f) => self.elastic_split(f, z),
        }
    }

    /// [`Self::potential`] on either kind of gaps (J).
    pub fn potential_on(&self, g: ThreadGaps, z: f64) -> f64 {
        match g {
            ThreadGaps::Symmetric(gaps) => self.potential(gaps, z),
            ThreadGaps::Split(f) => self.potential_split(f, z),
        }
    }

    /// [`Self::flanks_in_contact`] on either kind of gaps.
    pub fn flanks_in_contact_on(g: ThreadGaps, z: f64) -> usize {
        match g {
            ThreadGaps::Symmetric(gaps) => Self::flanks_in_contact(gaps, z),
            ThreadGaps::Split(f) => Self::flanks_in_contact_split(f, z),
        }
    }

    /// [`Self::max_penetration`] on either kind of gaps (m).
    pub fn max_penetration_on(g: ThreadGaps, z: f64) -> f64 {
        match g {
            ThreadGaps::Symmetric(gaps) => Self::max_penetration(gaps, z),
            ThreadGaps::Split(f) => Self::max_penetration_split(f, z),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One flank at penetration `d` > 0 (m) added to `acc` ([`FlankLaw::flank_terms`], a pulling
    /// load and its slopes left out): the flank-by-flank reference for the lanes. `dir` is
    /// d(d)/dz: +1 for a front flank, -1 for a back flank, so the flank's rate is `dir * zdot`
    /// and its axial force `dir` times its load.
    fn flank(law: &FlankLaw, d: f64, dir: f64, zdot: f64, inv_ramp: f64, acc: &mut Acc) {
        let t = law.flank_terms::<true>(d, dir * zdot, inv_ramp);
        if t.load > 0.0 {
            acc.axial += dir * t.load;
            acc.d.axial_z += t.load_z;
            acc.d.axial_zdot += t.load_zdot;
        }
        acc.elastic += t.elastic;
        acc.d.elastic_z += dir * t.elastic_z;
    }

    /// The split flanks' sums two at a time: the SSE2 lanes give the scalar lanes' values bit
    /// for bit (the same operations in the same order, so every machine gives the same
    /// numbers), and both give the flank-by-flank sum of [`flank`] to rounding (the
    /// sums in another order): 2 000 random thread sets of 1 to 40 flanks per side, loading and
    /// unloading rates up to 2 m/s (so that the damping unloads flanks), displacements inside
    /// the damping ramp and far past it. Measured 4.4e-16 of 40 times the largest term (the
    /// most terms a side sums); tolerance 4.4e-15.
    #[test]
    fn the_flank_pairs_are_the_scalar_lanes() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(11);
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            let side = |rng: &mut rand::rngs::ChaCha8Rng| {
                let n = rng.random_range(1..=40);
                let mut v: Vec<f64> = (0..n).map(|_| rng.random_range(-2e-6..4e-6)).collect();
                v.sort_by(f64::total_cmp);
                v
            };
            let (front, back) = (side(&mut rng), side(&mut rng));
            let z = rng.random_range(-5e-6..5e-6);
            let zdot = rng.random_range(-2.0..2.0);
            let ir = 1.0 / LAW.ramp_m;
            let mf = front.iter().take_while(|&&t| z - t > 0.0).count();
            let mb = back.iter().take_while(|&&t| -z - t > 0.0).count();
            let run = |scalar: bool| {
                let mut acc = Acc::default();
                for (ts, x, dir) in [(&front[..mf], z, 1.0), (&back[..mb], -z, -1.0)] {
                    let mut lanes = Lanes::new(&LAW, dir * zdot, ir);
                    if scalar {
                        lanes.pairs_scalar::<true>(ts, x);
                    } else {
                        lanes.pairs::<true>(ts, x);
                    }
                    lanes.finish::<true>(dir, &mut acc);
                }
                acc
            };
            let (a, b) = (run(false), run(true));
            assert_eq!(
                [
                    a.axial,
                    a.elastic,
                    a.d.axial_z,
                    a.d.axial_zdot,
                    a.d.elastic_z
                ],
                [
                    b.axial,
                    b.elastic,
                    b.d.axial_z,
                    b.d.axial_zdot,
                    b.d.elastic_z
                ]
            );
            let mut one = Acc::default();
            let mut scale = Acc::default();
            for (ts, x, dir) in [(&front[..mf], z, 1.0), (&back[..mb], -z, -1.0)] {
                for &t in ts {
                    flank(&LAW, x - t, dir, zdot, ir, &mut one);
                    let mut term = Acc::default();
                    flank(&LAW, x - t, dir, zdot, ir, &mut term);
                    scale.axial = scale.axial.max(term.axial.abs());
                    scale.elastic = scale.elastic.max(term.elastic.abs());
                    scale.d.axial_z = scale.d.axial_z.max(term.d.axial_z.abs());
                    scale.d.axial_zdot = scale.d.axial_zdot.max(term.d.axial_zdot.abs());
                    scale.d.elastic_z = scale.d.elastic_z.max(term.d.elastic_z.abs());
                }
            }
            for (x, y, s) in [
                (a.axial, one.axial, scale.axial),
                (a.elastic, one.elastic, scale.elastic),
                (a.d.axial_z, one.d.axial_z, scale.d.axial_z),
                (a.d.axial_zdot, one.d.axial_zdot, scale.d.axial_zdot),
                (a.d.elastic_z, one.d.elastic_z, scale.d.elastic_z),
            ] {
                if s > 0.0 {
                    worst = worst.max((x - y).abs() / (s * 40.0));
                }
            }
        }
        assert!(worst <= 4.4e-15, "{worst:e}");
    }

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

    /// The paper's symmetric law (both flanks of a thread at its gap, summed in the split
    /// flanks' lanes) against the law written out thread by thread here: front penetration
    /// z - e, back -z - e, each flank's load max(0, K d^(3/2) + c min(1, d / ramp) (+-zdot)),
    /// the Hertz parts summed whatever the damping, and the partials by hand. 2 000 random sets
    /// of 1 to 40 threads with interference (negative gaps) and clearance, rates up to 2 m/s.
    /// Measured 8.4e-16 of 40 times the largest term; tolerance 8.4e-15.
    #[test]
    fn the_symmetric_law_is_the_thread_by_thread_sum() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(12);
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            let n = rng.random_range(1..=40);
            let mut gaps: Vec<f64> = (0..n).map(|_| rng.random_range(-2e-6..4e-6)).collect();
            gaps.sort_by(f64::total_cmp);
            let z = rng.random_range(-5e-6..5e-6);
            let zdot = rng.random_range(-2.0..2.0);
            let (f, p) = LAW.force_partials::<true>(&gaps, z, zdot);
            let mut want = [0.0f64; 5];
            let mut scale = [0.0f64; 5];
            for &e in &gaps {
                for (d, dir) in [(z - e, 1.0), (-z - e, -1.0)] {
                    if d <= 0.0 {
                        continue;
                    }
                    let hertz = LAW.k * d.powf(1.5);
                    let ramp = (d / LAW.ramp_m).min(1.0);
                    let load = hertz + LAW.c * ramp * dir * zdot;
                    let hertz_z = 1.5 * LAW.k * d.sqrt();
                    let mut terms = [0.0, hertz, 0.0, 0.0, dir * hertz_z];
                    if load > 0.0 {
                        let ramp_z = if d < LAW.ramp_m {
                            1.0 / LAW.ramp_m
                        } else {
                            0.0
                        };
                        terms[0] = dir * load;
                        terms[2] = hertz_z + LAW.c * ramp_z * dir * zdot;
                        terms[3] = LAW.c * ramp;
                    }
                    for k in 0..5 {
                        want[k] += terms[k];
                        scale[k] = scale[k].max(terms[k].abs());
                    }
                }
            }
            let got = [f.axial, f.elastic_sum, p.axial_z, p.axial_zdot, p.elastic_z];
            for k in 0..5 {
                if scale[k] > 0.0 {
                    worst = worst.max((got[k] - want[k]).abs() / (40.0 * scale[k]));
                } else {
                    assert_eq!(got[k], 0.0);
                }
            }
        }
        assert!(worst <= 8.4e-15, "{worst:e}");
    }

    #[test]
    fn split_flanks_with_zero_shifts_equal_the_symmetric_law_and_a_shift_moves_one_flank() {
        let mut gaps = [2e-6, -1e-6, 3e-7, 5e-6];
        gaps.sort_by(f64::total_cmp);
        let same = SplitFlanks {
            front: &gaps,
            back: &gaps,
        };
        for (z, zd) in [(-4e-6, 0.3), (-1e-7, -0.2), (2.5e-6, 1.0), (7e-6, 0.0)] {
            // The symmetric force is now the split one with both lists the gaps, so these two
            // agree by construction; `the_symmetric_law_is_the_thread_by_thread_sum` checks the
            // force against the law written out. The elastic force, potential and counts below
            // are still separate code.
            let (a, pa) = LAW.force_partials::<true>(&gaps, z, zd);
            let (b, pb) = LAW.force_partials_split::<true>(same, z, zd);
            // Measured 0 to 2e-16 (the force 0: one code path), tolerance 1e-14.
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-14 * x.abs().max(y.abs()).max(1.0);
            assert!(close(a.axial, b.axial) && close(a.elastic_sum, b.elastic_sum));
            assert!(close(pa.axial_z, pb.axial_z) && close(pa.axial_zdot, pb.axial_zdot));
            let (f1, k1) = LAW.elastic_force_and_stiffness(&gaps, z);
            let (f2, k2) = LAW.elastic_split(same, z);
            assert!(close(f1, f2) && close(k1, k2));
            assert!(close(LAW.potential(&gaps, z), LAW.potential_split(same, z)));
            assert_eq!(
                FlankLaw::flanks_in_contact(&gaps, z),
                FlankLaw::flanks_in_contact_split(same, z)
            );
            assert_eq!(
                FlankLaw::max_penetration(&gaps, z),
                FlankLaw::max_penetration_split(same, z)
            );
        }
        // One thread of gap 2 um shifted by s = 0.5 um: the front flank closes at 1.5 um, the
        // back at 2.5 um; the force is the hand formula K d^(3/2) of the flank that touches.
        let (e, sh) = (2e-6, 0.5e-6);
        let f = SplitFlanks {
            front: &[e - sh],
            back: &[e + sh],
        };
        let d: f64 = 0.3e-6;
        let front = LAW.elastic_split(f, e - sh + d).0;
        assert!((front - 4e9 * d.powf(1.5)).abs() < 1e-12 * front);
        assert_eq!(
            LAW.elastic_split(f, -(e + sh) + 0.1e-6).0,
            0.0,
            "back still open"
        );
        let back = LAW.elastic_split(f, -(e + sh) - d).0;
        assert!((back + 4e9 * d.powf(1.5)).abs() < 1e-12 * front);
    }

    #[test]
    fn split_potential_is_the_integral_of_the_split_force() {
        // Shifted threads (thresholds e - s front, e + s back): the energy the rigid-body law
        // stores is the work of its force, so the model with shifts conserves energy.
        let (front, back) = ([-1.5e-6, 0.5e-6, 2e-6], [-0.5e-6, 1.5e-6, 3e-6]);
        let f = SplitFlanks {
            front: &front,
            back: &back,
        };
        let (a, b) = (-5e-6, 4.5e-6);
        let n = 20000;
        let h = (b - a) / n as f64;
        let work: f64 = (0..n)
            .map(|i| LAW.elastic_split(f, a + (i as f64 + 0.5) * h).0 * h)
            .sum();
        let du = LAW.potential_split(f, b) - LAW.potential_split(f, a);
        // midpoint rule over the kinks: measured 4.5e-10 relative, tolerance 4.5e-9
        assert!((work - du).abs() < 4.5e-9 * du.abs(), "{work} {du}");
    }
}
