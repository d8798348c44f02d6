//! The thread network: thread-resolved elastic load distribution over every thread of every
//! roller (physics layer; docs/model.md assumptions A21 to A27).
//!
//! Nodes are the axial displacements, positive along the external load, of the screw S_i, the
//! nut N_i and each roller R_k,i at thread i = 0..n-1 (thread 0 at the nut's load end). Body
//! segments between neighbouring threads are springs E A / p (the screw's carries every roller's
//! load). The contacts are screw-roller (k, i), approach R_k,i - S_i, and roller-nut (k, i),
//! approach N_i - R_k,i, each with two flanks beyond its gap e (clearance, interference and
//! machining error) and the law d = (Q/K)^(2/3) + c_tooth Q (Hertz and both teeth in series,
//! [`ContactLaw`]). The external load F acts on N_0; the screw is held at S_0 (`same_end`) or
//! at S_n-1 (`opposite_ends`), where the torsion and compression path of the model attaches.
//! A double nut splits the nut at m = n/2 into two halves joined by a spacer whose
//! interference makes the internal force P; the rollers of the two halves are separate bodies.
//!
//! The statics is the minimum of the total potential (every term convex), found by Newton's
//! method on the energy with a backtracking line search ([`solve`]). `uniform` load sharing is
//! the same network with rigid bodies (one displacement per body) and no tooth compliance.

pub mod condense;
pub mod life;
pub mod solve;

use crate::contact::errors::MachiningErrors;
use crate::error::{Error, Result};
use crate::params::{LoadSharing, Mounting, Params, PreloadMethod};

/// Law of one thread contact flank: Hertz K and the tooth compliance c in series beyond the
/// gap, penetration d = (Q/K)^(2/3) + c Q (m, N). Built with [`ContactLaw::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// Axial Hertz stiffness of one flank K (N/m^1.5).
    pub k: f64,
    /// Axial tooth compliance of the contact, both teeth (m/N).
    pub c: f64,
    /// K^(1/3) (N^(1/3)/m^(1/2)), kept so that a flank evaluation takes no cube root of K.
    k_cbrt: f64,
    /// K^(-2/3) = 1 / (K^(1/3))^2 (m/N^(2/3)), the Hertz term's coefficient, kept so that a
    /// flank evaluation takes no division for it.
    a: f64,
    /// c K (1/m^(1/2)), which picks the start of the load's iteration.
    ck: f64,
}

impl ContactLaw {
    /// The law of Hertz stiffness `k` (N/m^1.5, infinite for a linear spring) and tooth
    /// compliance `c` (m/N).
    pub fn new(k: f64, c: f64) -> ContactLaw {
        let k_cbrt = k.cbrt();
        ContactLaw {
            k,
            c,
            k_cbrt,
            a: 1.0 / (k_cbrt * k_cbrt),
            ck: c * k,
        }
    }

    /// Penetration (m) at flank load `q` (N, >= 0).
    pub fn approach(&self, q: f64) -> f64 {
        (q / self.k).powf(2.0 / 3.0) + self.c * q
    }

    /// Flank load Q (N) and tangent dQ/dd (N/m) at penetration `d` (m); zero when d <= 0.
    #[inline]
    pub fn load(&self, d: f64) -> (f64, f64) {
        let (q, t, _) = self.evaluate(d);
        (q, t)
    }

    /// Flank load Q (N), tangent dQ/dd (N/m) and stored energy (J) at penetration `d` (m), in
    /// one evaluation. The energy is int_0^d Q dd = Q d - (3/5) K^(-2/3) Q^(5/3) - c Q^2 / 2
    /// (the Legendre transform of the complementary energy).
    #[inline]
    pub fn evaluate(&self, d: f64) -> (f64, f64, f64) {
        if d <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let sd = d.sqrt();
        if self.c == 0.0 {
            let q = self.k * d * sd;
            return (q, 1.5 * self.k * sd, 0.4 * q * d);
        }
        // s = Q^(1/3) solves f(s) = c s^3 + a s^2 - d = 0, a = K^(-2/3): convex and increasing
        // in s > 0. Halley's iteration (cubic convergence) from the smaller of the two one-term
        // roots, which is at most 2^(1/3) above the root: once a step is below 1e-6 of s the
        // error left is of order 1e-18, below rounding.
        let (kc, a) = (self.k_cbrt, self.a);
        // The tooth term's root (d/c)^(1/3) is the smaller only when c K sqrt(d) > 1.
        let mut s = if self.ck * sd > 1.0 {
            (d / self.c).cbrt()
        } else {
            sd * kc
        };
        for _ in 0..40 {
            let f = (self.c * s + a) * s * s - d;
            let df = (3.0 * self.c * s + 2.0 * a) * s;
            let d2f = 6.0 * self.c * s + 2.0 * a;
            let step = 2.0 * f * df / (2.0 * df * df - f * d2f);
            s -= step;
            if step.abs() <= 1e-6 * s {
                break;
            }
        }
        let q = s * s * s;
        let energy = q * d - 0.6 * a * q * s * s - 0.5 * self.c * q * q;
        (q, 1.0 / (2.0 * a / (3.0 * s) + self.c), energy)
    }

    /// Stored energy of one flank at penetration `d` (J).
    pub fn energy(&self, d: f64) -> f64 {
        self.evaluate(d).2
    }
}

/// A linear spring between two nodes, energy k (x_b - x_a - rest)^2 / 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Spring {
    pub a: usize,
    pub b: usize,
    pub k: f64,
    /// Natural elongation (m); the spacer's interference, zero for body segments.
    pub rest: f64,
}

/// One thread contact, two flanks; approach x_p - x_q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Contact {
    pub p: usize,
    pub q: usize,
    pub law: ContactLaw,
    pub gap: f64,
    /// Axial thread shift (m) in the network's sense (added to the approach): the flank loaded
    /// by a positive approach has the gap `gap - shift`, the other `gap + shift`.
    pub shift: f64,
}

impl Contact {
    /// Penetrations (m) of the two flanks at approach `a` (m): (a + s - e, -(a + s) - e).
    #[inline]
    pub(crate) fn flanks(&self, a: f64) -> (f64, f64) {
        let z = a + self.shift;
        (z - self.gap, -z - self.gap)
    }
}

/// Which rails are rigid bodies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffnesses {
    /// Screw segment stiffness E A_S / p (N/m), infinite for a rigid screw.
    pub screw: f64,
    /// Nut segment stiffness E A_N / p (N/m).
    pub nut: f64,
    /// Roller segment stiffness E A_R / p (N/m); 0 removes the roller segments.
    pub roller: f64,
    /// Spacer stiffness of a double nut (N/m), infinite for a rigid spacer.
    pub spacer: f64,
}

/// Everything that defines a network.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// Threads per roller n.
    pub threads: usize,
    /// Rollers N.
    pub rollers: usize,
    /// Pitch p (m).
    pub pitch: f64,
    /// Rigid bodies (the uniform model) instead of the segment springs.
    pub rigid: bool,
    /// Segment stiffnesses (ignored when rigid).
    pub stiff: Stiffnesses,
    /// Screw support.
    pub mounting: Mounting,
    /// Double nut (split at n/2 with a spacer) instead of one nut body.
    pub double_nut: bool,
    /// Screw-roller contact law.
    pub law_screw: ContactLaw,
    /// Roller-nut contact law.
    pub law_nut: ContactLaw,
    /// Screw-roller gaps (m), `[k * n + i]`, i along the nut from the load end.
    pub gaps_screw: Vec<f64>,
    /// Roller-nut gaps (m), `[k * n + i]`.
    pub gaps_nut: Vec<f64>,
    /// Screw-roller thread shifts (m), `[k * n + i]`, added to the approach x_roller - x_screw
    /// (the model's z_SR, whose shift `MachiningErrors::screw_shift` this is); empty for none.
    pub shifts_screw: Vec<f64>,
    /// Roller-nut thread shifts (m), `[k * n + i]`, added to the approach x_nut - x_roller (the
    /// model's z_RN); empty for none.
    pub shifts_nut: Vec<f64>,
    /// Internal force of a double nut P (N); ignored otherwise.
    pub preload: f64,
}

/// Thread clearance per flank of a double nut (m): the spacer takes it up on the loaded flanks,
/// the unloaded flanks keep it (A25). The paper's clearance b; its value does not matter while it
/// exceeds the contacts' elastic swing.
pub const DOUBLE_NUT_CLEARANCE: f64 = 20e-6;

/// Sentinel of a node held at zero.
pub(crate) const FIXED: usize = usize::MAX;

/// A built network: node map, springs, contacts.
#[derive(Debug, Clone)]
pub struct Network {
    /// The definition.
    pub spec: Spec,
    pub(crate) nvar: usize,
    /// Half-bandwidth of the Hessian in the variable order.
    pub(crate) band: usize,
    pub(crate) node_var: Vec<usize>,
    pub(crate) node_off: Vec<f64>,
    /// Nodes of the second nut half (offset by the spacer when it is rigid).
    pub(crate) half_b_nut: Vec<usize>,
    pub(crate) springs: Vec<Spring>,
    pub(crate) contacts: Vec<Contact>,
    /// Index of the spacer spring (elastic spacer of a double nut).
    pub(crate) spacer: Option<usize>,
    /// Spacer interference (m) making the internal force P (double nut), else 0.
    pub spacer_interference: f64,
}

/// Node index of the screw at thread i.
pub fn node_screw(_n: usize, i: usize) -> usize {
    i
}
/// Node index of the nut at thread i.
pub fn node_nut(n: usize, i: usize) -> usize {
    n + i
}
/// Node index of roller k at thread i.
pub fn node_roller(n: usize, k: usize, i: usize) -> usize {
    2 * n + k * n + i
}

impl Spec {
    /// Split index of a double nut (first thread of the second half).
    pub fn split(&self) -> usize {
        self.threads / 2
    }

    /// Whether thread i belongs to the second nut half.
    pub fn in_half_b(&self, i: usize) -> bool {
        self.double_nut && i >= self.split()
    }
}

impl Network {
    /// Builds the network of `spec`; for a double nut the spacer interference is fitted so that
    /// the internal force at zero load is `spec.preload`.
    pub fn build(spec: Spec) -> Result<Network> {
        let (n, nr) = (spec.threads, spec.rollers);
        if spec.double_nut && n < 2 {
            return Err(Error::bad(
                "preload_method",
                "a double nut needs at least 2 threads per roller",
            ));
        }
        let nodes = 2 * n + nr * n;
        let mut node_var = vec![FIXED; nodes];
        let node_off = vec![0.0; nodes];
        let mut springs = Vec::new();
        let mut spacer = None;
        let attach = match spec.mounting {
            Mounting::SameEnd => 0,
            Mounting::OppositeEnds => n - 1,
        };
        let split = spec.split();
        let half_b_nut: Vec<usize> = if spec.double_nut {
            (split..n).map(|i| node_nut(n, i)).collect()
        } else {
            Vec::new()
        };
        let mut nvar = 0;
        if spec.rigid {
            // One variable per body: the nut (the rigid spacer offsets its second half), and
            // each roller (two bodies per roller position on a double nut).
            for i in 0..n {
                node_var[node_nut(n, i)] = 0;
            }
            nvar = 1;
            for k in 0..nr {
                let a = nvar;
                nvar += 1;
                let b = if spec.double_nut {
                    nvar += 1;
                    a + 1
                } else {
                    a
                };
                for i in 0..n {
                    node_var[node_roller(n, k, i)] = if spec.in_half_b(i) { b } else { a };
                }
            }
            // Dense ordering.
            let band = nvar.saturating_sub(1);
            let mut net = Network {
                nvar,
                band,
                node_var,
                node_off,
                half_b_nut,
                springs,
                contacts: Vec::new(),
                spacer: None,
                spacer_interference: 0.0,
                spec,
            };
            net.add_contacts();
            if net.spec.double_nut {
                net.fit_spacer()?;
            }
            return Ok(net);
        }
        // Elastic: thread-major order S_i, N_i, R_0,i .. R_N-1,i (half-bandwidth N + 2).
        for i in 0..n {
            if i != attach {
                node_var[node_screw(n, i)] = nvar;
                nvar += 1;
            }
            node_var[node_nut(n, i)] = nvar;
            nvar += 1;
            for k in 0..nr {
                node_var[node_roller(n, k, i)] = nvar;
                nvar += 1;
            }
        }
        let st = spec.stiff;
        for i in 0..n.saturating_sub(1) {
            springs.push(Spring {
                a: node_screw(n, i),
                b: node_screw(n, i + 1),
                k: st.screw,
                rest: 0.0,
            });
            let is_split = spec.double_nut && i + 1 == split;
            if is_split {
                spacer = Some(springs.len());
            }
            springs.push(Spring {
                a: node_nut(n, i),
                b: node_nut(n, i + 1),
                k: if is_split { st.spacer } else { st.nut },
                rest: 0.0,
            });
            if st.roller > 0.0 && !is_split {
                for k in 0..nr {
                    springs.push(Spring {
                        a: node_roller(n, k, i),
                        b: node_roller(n, k, i + 1),
                        k: st.roller,
                        rest: 0.0,
                    });
                }
            }
        }
        let mut net = Network {
            nvar,
            band: 0,
            node_var,
            node_off,
            half_b_nut,
            springs,
            contacts: Vec::new(),
            spacer,
            spacer_interference: 0.0,
            spec,
        };
        net.add_contacts();
        net.band = net.bandwidth();
        if net.spec.double_nut {
            net.fit_spacer()?;
        }
        Ok(net)
    }

    fn add_contacts(&mut self) {
        let (n, nr) = (self.spec.threads, self.spec.rollers);
        for k in 0..nr {
            for i in 0..n {
                self.contacts.push(Contact {
                    p: node_roller(n, k, i),
                    q: node_screw(n, i),
                    law: self.spec.law_screw,
                    gap: self.spec.gaps_screw[k * n + i],
                    shift: self
                        .spec
                        .shifts_screw
                        .get(k * n + i)
                        .copied()
                        .unwrap_or(0.0),
                });
                self.contacts.push(Contact {
                    p: node_nut(n, i),
                    q: node_roller(n, k, i),
                    law: self.spec.law_nut,
                    gap: self.spec.gaps_nut[k * n + i],
                    shift: self.spec.shifts_nut.get(k * n + i).copied().unwrap_or(0.0),
                });
            }
        }
    }

    fn bandwidth(&self) -> usize {
        let mut w = 0;
        let mut pair = |a: usize, b: usize| {
            let (va, vb) = (self.node_var[a], self.node_var[b]);
            if va != FIXED && vb != FIXED {
                w = w.max(va.abs_diff(vb));
            }
        };
        for s in &self.springs {
            pair(s.a, s.b);
        }
        for c in &self.contacts {
            pair(c.p, c.q);
        }
        w
    }

    /// Sets the spacer interference (m) of a double nut.
    pub fn set_spacer(&mut self, delta: f64) {
        self.spacer_interference = delta;
        match self.spacer {
            Some(s) => self.springs[s].rest = delta,
            None => {
                for &nd in &self.half_b_nut {
                    self.node_off[nd] = delta;
                }
            }
        }
    }

    /// Net axial force of the second nut half's roller-nut contacts (N) in a solution: the
    /// internal force of a double nut at zero load.
    pub fn half_b_force(&self, sol: &solve::Solution) -> f64 {
        let n = self.spec.threads;
        let split = self.spec.split();
        (0..self.spec.rollers)
            .map(|k| (split..n).map(|i| sol.nut_force[k * n + i]).sum::<f64>())
            .sum()
    }

    /// Fits the spacer interference so that the internal force at zero load is the preload.
    fn fit_spacer(&mut self) -> Result<()> {
        let p = self.spec.preload;
        if p <= 0.0 {
            self.set_spacer(0.0);
            return Ok(());
        }
        // Rigid estimate: each half's interface pair at the per-thread load of one half, both
        // halves' chains and the spacer.
        let nh = (self.spec.threads - self.spec.split()).max(1) as f64;
        let q = p / (self.spec.rollers as f64 * nh);
        let mean = |g: &[f64]| g.iter().sum::<f64>() / g.len().max(1) as f64;
        let gaps = mean(&self.spec.gaps_screw).max(0.0) + mean(&self.spec.gaps_nut).max(0.0);
        let est = 2.0 * (gaps + self.spec.law_screw.approach(q) + self.spec.law_nut.approach(q));
        let mut lo = 0.0;
        let mut hi = est;
        let mut start: Option<Vec<f64>> = None;
        let force_at = |net: &mut Network, d: f64, start: &mut Option<Vec<f64>>| {
            net.set_spacer(d);
            let sol = solve::solve(net, 0.0, start.as_deref())?;
            let f = net.half_b_force(&sol);
            *start = Some(sol.u.clone());
            Ok::<f64, Error>(f)
        };
        for _ in 0..60 {
            if force_at(self, hi, &mut start)? >= p {
                break;
            }
            lo = hi;
            hi *= 2.0;
        }
        // Safeguarded secant (regula falsi, Illinois) on the monotone internal force.
        let (mut flo, mut fhi) = (-p, force_at(self, hi, &mut start)? - p);
        if fhi < 0.0 {
            return Err(Error::Statics(
                "double nut: no spacer interference reaches the preload".into(),
            ));
        }
        let mut side = 0;
        let mut x = hi;
        for _ in 0..200 {
            x = if fhi != flo {
                hi - fhi * (hi - lo) / (fhi - flo)
            } else {
                0.5 * (lo + hi)
            };
            if !(x > lo && x < hi) {
                x = 0.5 * (lo + hi);
            }
            let fx = force_at(self, x, &mut start)? - p;
            if fx.abs() <= 1e-12 * p || (hi - lo) <= 1e-15 * hi {
                break;
            }
            if fx > 0.0 {
                hi = x;
                fhi = fx;
                if side == 1 {
                    flo *= 0.5;
                }
                side = 1;
            } else {
                lo = x;
                flo = fx;
                if side == -1 {
                    fhi *= 0.5;
                }
                side = -1;
            }
        }
        self.set_spacer(x);
        Ok(())
    }

    /// The network of a resolved parameter set with the machining errors `errors`; `rollers`
    /// restricts it to one roller position (its errors, the screw and nut sections shared by
    /// N) for the per-roller condensation, `None` builds all rollers.
    pub fn from_params(
        p: &Params,
        errors: &MachiningErrors,
        roller: Option<usize>,
    ) -> Result<Network> {
        let inp = &p.inputs;
        let (n, nr_all) = (p.threads(), p.rollers());
        let rigid = inp.load_sharing == LoadSharing::Uniform;
        let double_nut = inp.preload > 0.0 && inp.preload_method == PreloadMethod::DoubleNut;
        let (ct_s, ct_n) = if rigid {
            (0.0, 0.0)
        } else {
            (p.tooth_screw, p.tooth_nut)
        };
        let law_screw = ContactLaw::new(p.k_screw, ct_s);
        let law_nut = ContactLaw::new(p.k_nut, ct_n);
        let nrf = nr_all as f64;
        // Base gap: clearance, or the interference that gives each flank P/(N n) (with the
        // tooth compliance in series), or zero for the double nut (its spacer preloads).
        let base = |law: &ContactLaw| -> f64 {
            if inp.preload > 0.0 {
                if double_nut {
                    DOUBLE_NUT_CLEARANCE
                } else {
                    -law.approach(inp.preload / (nrf * n as f64))
                }
            } else {
                inp.clearance
            }
        };
        let (bs, bn) = (base(&law_screw), base(&law_nut));
        let ks: Vec<usize> = match roller {
            Some(k) => vec![k],
            None => (0..nr_all).collect(),
        };
        let mut gaps_screw = Vec::with_capacity(ks.len() * n);
        let mut gaps_nut = Vec::with_capacity(ks.len() * n);
        let (mut shifts_screw, mut shifts_nut) = (Vec::new(), Vec::new());
        for &k in &ks {
            for i in 0..n {
                gaps_screw.push(bs + errors.screw[k * n + i]);
                gaps_nut.push(bn + errors.nut[k * n + i]);
                if errors.has_shifts() {
                    // The network's approaches are the model's z_SR and z_RN (the condensed
                    // laws take one for the other, `condense`).
                    shifts_screw.push(errors.screw_shift[k * n + i]);
                    shifts_nut.push(errors.nut_shift[k * n + i]);
                }
            }
        }
        let share = if roller.is_some() { 1.0 / nrf } else { 1.0 };
        let e = inp.youngs_modulus;
        let seg = |a: f64| e * a / inp.pitch;
        Network::build(Spec {
            threads: n,
            rollers: ks.len(),
            pitch: inp.pitch,
            rigid,
            stiff: Stiffnesses {
                screw: seg(p.area_screw_m2) * share,
                nut: seg(p.area_nut_m2) * share,
                roller: seg(p.area_roller_m2),
                spacer: seg(p.area_nut_m2) * share,
            },
            mounting: inp.mounting,
            double_nut,
            law_screw,
            law_nut,
            gaps_screw,
            gaps_nut,
            shifts_screw,
            shifts_nut,
            preload: if double_nut { inp.preload * share } else { 0.0 },
        })
    }

    /// Position of node `nd` (m) at variables `u`.
    #[inline]
    pub(crate) fn x(&self, u: &[f64], nd: usize) -> f64 {
        let v = self.node_var[nd];
        self.node_off[nd] + if v == FIXED { 0.0 } else { u[v] }
    }

    /// Whether some roller body can float at zero load (docs/model.md A27): unless every
    /// roller body (the roller nodes that springs or a shared unknown join) is held on both of
    /// its interfaces. A body is held on an interface where its flanks' zero-penetration
    /// intervals of the approach, [-gap - shift, gap - shift] per contact, have no common
    /// interior point: some thread's errors exceed the play in one direction and another's in
    /// the other, so the body's threads fight at zero load. A body free on either interface
    /// floats in that play, and the network's force-deflection law is flat there. It may
    /// overstate the float where two bodies of one position fight through the nut; the table
    /// then has a flat as wide as the network's deflection between its two 1e-9-load ends.
    pub(crate) fn may_float_at_zero_load(&self) -> bool {
        // Bodies: nodes joined by a shared unknown (the fixed nodes one ground) or a spring,
        // by union-find over the nodes.
        let nodes = self.node_var.len();
        let mut parent: Vec<usize> = (0..nodes).collect();
        fn root(parent: &mut [usize], mut a: usize) -> usize {
            while parent[a] != a {
                parent[a] = parent[parent[a]];
                a = parent[a];
            }
            a
        }
        let join = |parent: &mut [usize], a: usize, b: usize| {
            let ra = root(parent, a);
            parent[ra] = root(parent, b);
        };
        // The first node of each unknown, the fixed ones last.
        let mut first = vec![usize::MAX; self.nvar + 1];
        for nd in 0..nodes {
            let v = self.node_var[nd].min(self.nvar);
            match first[v] {
                usize::MAX => first[v] = nd,
                f => join(&mut parent, f, nd),
            }
        }
        for s in &self.springs {
            join(&mut parent, s.a, s.b);
        }
        // Per body (its root node) and interface (0 screw side, 1 nut side): the largest lower
        // and the smallest upper end of its contacts' zero-penetration intervals (every roller
        // node has a contact on each interface).
        let (n, nr) = (self.spec.threads, self.spec.rollers);
        let is_roller = |nd: usize| (2 * n..2 * n + nr * n).contains(&nd);
        let mut bounds = vec![[(f64::NEG_INFINITY, f64::INFINITY); 2]; nodes];
        let mut roller_bodies = Vec::new();
        for c in &self.contacts {
            let (roller, side) = if is_roller(c.p) { (c.p, 0) } else { (c.q, 1) };
            let body = root(&mut parent, roller);
            roller_bodies.push(body);
            let b = &mut bounds[body][side];
            b.0 = b.0.max(-c.gap - c.shift);
            b.1 = b.1.min(c.gap - c.shift);
        }
        roller_bodies
            .iter()
            .any(|&b| bounds[b].iter().any(|&(lo, hi)| lo < hi))
    }

    /// Number of unknowns.
    pub fn unknowns(&self) -> usize {
        self.nvar
    }
}

/// The axial load of one thread contact pair in a [`Loads`] answer.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ThreadLoad {
    /// Roller index k (0-based).
    pub roller: usize,
    /// Thread index i (0-based, 0 at the nut's load end).
    pub thread: usize,
    /// Axial position from the nut's load end i p (m).
    pub z: f64,
    /// Net axial force of the screw-roller contact (N), positive along the external load.
    pub screw_force: f64,
    /// Net axial force of the roller-nut contact (N), positive along the external load.
    pub nut_force: f64,
}

/// One roller's total axial load (issue 29 item 2).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RollerLoad {
    /// Roller index k (0-based).
    pub roller: usize,
    /// Sum of its screw-roller contacts' net axial forces (N), positive along the load.
    pub screw_force: f64,
    /// Sum of its roller-nut contacts' net axial forces (N); equal to `screw_force` at
    /// equilibrium (nothing else holds a roller axially).
    pub nut_force: f64,
}

/// The per-roller totals of a solution with `threads` threads per roller.
pub fn roller_loads(sol: &solve::Solution, threads: usize) -> Vec<RollerLoad> {
    sol.screw_force
        .chunks(threads)
        .zip(sol.nut_force.chunks(threads))
        .enumerate()
        .map(|(k, (s, n))| RollerLoad {
            roller: k,
            screw_force: s.iter().sum(),
            nut_force: n.iter().sum(),
        })
        .collect()
}

/// The load-sharing coefficient among the rollers: the most loaded roller's |total| over the
/// mean (1 for equal sharing); NaN where no roller carries load.
pub fn load_sharing_coefficient(rollers: &[RollerLoad]) -> f64 {
    let totals: Vec<f64> = rollers.iter().map(|r| r.screw_force).collect();
    load_factor(&totals)
}

/// The thread-resolved loads at one external load.
#[derive(Debug, Clone, PartialEq)]
pub struct Loads {
    /// External axial load F_a (N).
    pub load: f64,
    /// Every thread contact pair.
    pub threads: Vec<ThreadLoad>,
    /// Every roller's total axial load.
    pub rollers: Vec<RollerLoad>,
    /// Most loaded roller over the mean roller load (NaN where nothing is loaded).
    pub load_sharing_coefficient: f64,
    /// Most loaded screw-roller contact over the mean (|Q| over mean |Q|).
    pub load_factor_screw: f64,
    /// Most loaded roller-nut contact over the mean.
    pub load_factor_nut: f64,
    /// Network stiffness dF/dD, D the nut's load-end displacement relative to the screw
    /// support (N/m).
    pub network_stiffness: f64,
    /// Static axial stiffness dF_a/dx with the torsion and compression path in series (N/m);
    /// 0 where no thread touches (then `stiffness_reason` says so).
    pub static_stiffness: f64,
    /// Why the stiffness is zero, when it is.
    pub stiffness_reason: Option<String>,
    /// Network deflection D (m): the nut's load-end displacement relative to the screw
    /// support, the preload's own deformation included.
    pub network_deflection: f64,
    /// The network deflection D(0) of the unloaded assembly (m): the preload's own deformation
    /// (0 without a preload or with a symmetric one).
    pub preload_deflection: f64,
    /// Axial displacement x of the nut measured from the unloaded assembly (m): D(F) - D(0)
    /// plus the screw's compression and torsion path F (1/K2 + (L/2pi)^2 / K1), the same series
    /// elements as `static_stiffness` (issue 26), so that x = F / k in the linear range.
    pub displacement: f64,
    /// Largest flank penetration over every thread (m).
    pub max_penetration: f64,
    /// Thread pairs that carry nothing at this load (both contacts at 0 N).
    pub unloaded_threads: usize,
    /// With a preload: whether every flank opposing the load has unloaded (the preload is
    /// lost at this load); `None` without a preload.
    pub lifted_off: Option<bool>,
}

/// Most loaded over mean |Q| of a set of contact forces.
pub fn load_factor(forces: &[f64]) -> f64 {
    let mean = forces.iter().map(|f| f.abs()).sum::<f64>() / forces.len().max(1) as f64;
    let max = forces.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    if mean > 0.0 {
        max / mean
    } else {
        f64::NAN
    }
}

/// Compliance (m/N) of the screw's path in series with the network: the compression K2 with
/// its bearing and the torsion K1 through the lead, 1/K2 + (L/2pi)^2 / K1.
pub fn screw_path_compliance(p: &Params) -> f64 {
    let lpr = p.lead_m / (2.0 * std::f64::consts::PI);
    1.0 / p.k2_eff + lpr * lpr / p.k1
}

/// Series static stiffness (N/m) of a network stiffness `k_net` with the model's compression
/// path K2 and torsion K1 through the lead: 1/k = 1/k_net + 1/K2 + (L/2pi)^2 / K1.
pub fn with_screw_path(p: &Params, k_net: f64) -> f64 {
    1.0 / (1.0 / k_net + screw_path_compliance(p))
}

/// The `loads` analysis: the full network of `p` (machining errors of stream 0) under the
/// external load `load_n` (N).
pub fn loads(p: &Params, load_n: f64) -> Result<Loads> {
    if !load_n.is_finite() {
        return Err(Error::bad("--load", "not finite"));
    }
    let inp = &p.inputs;
    let errors = MachiningErrors::of(p, inp.seed, 0);
    let net = Network::from_params(p, &errors, None)?;
    let sol = solve::solve(&net, load_n, None)?;
    // Inside a clearance with nothing touching the tangent stiffness is zero (the bodies
    // float in their gaps), a result, not a failure.
    let (k_net, stiffness_reason) = match solve::stiffness(&net, &sol) {
        Ok(k) => (k, None),
        Err(Error::NoStiffness(why)) => (0.0, Some(why)),
        Err(e) => return Err(e),
    };
    let unloaded = solve::solve(&net, 0.0, None)?;
    let n = p.threads();
    let mut threads = Vec::with_capacity(n * p.rollers());
    for k in 0..p.rollers() {
        for i in 0..n {
            threads.push(ThreadLoad {
                roller: k,
                thread: i,
                z: i as f64 * inp.pitch,
                screw_force: sol.screw_force[k * n + i],
                nut_force: sol.nut_force[k * n + i],
            });
        }
    }
    let rollers = roller_loads(&sol, n);
    Ok(Loads {
        load: load_n,
        threads,
        load_sharing_coefficient: load_sharing_coefficient(&rollers),
        rollers,
        load_factor_screw: load_factor(&sol.screw_force),
        load_factor_nut: load_factor(&sol.nut_force),
        network_stiffness: k_net,
        static_stiffness: if k_net > 0.0 {
            with_screw_path(p, k_net)
        } else {
            0.0
        },
        stiffness_reason,
        network_deflection: sol.deflection,
        preload_deflection: unloaded.deflection,
        displacement: sol.deflection - unloaded.deflection + load_n * screw_path_compliance(p),
        max_penetration: sol.max_penetration,
        unloaded_threads: sol
            .screw_force
            .iter()
            .zip(&sol.nut_force)
            .filter(|(s, t)| **s == 0.0 && **t == 0.0)
            .count(),
        lifted_off: (inp.preload > 0.0).then(|| life::preload_lost(&sol, inp.preload, load_n)),
    })
}
