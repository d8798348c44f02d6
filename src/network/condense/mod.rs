//! Per-roller condensation of the thread network into interface laws for the dynamic model
//! (docs/model.md assumption A27).
//!
//! The threaded zone's body modes (segments of a few grams between stiffnesses of 1e10 N/m, tens
//! of kHz and up) lie far above the assembly modes, so the 21-state model treats the network as
//! quasi-static. For each roller position k the network of that roller alone (its own machining
//! errors, the screw and nut sections shared by N; a double nut's two rollers of position k as
//! one pair) is solved over a ladder of loads f; its two interface deflections
//! delta_SR(f) = mean roller node - screw support and delta_RN(f) = nut load node - mean roller
//! node, with their tangents from the network's Hessian, give the tabulated laws
//! F_SRk(z'_k) and F_RNk(z_k) (monotone cubic Hermite in delta). In series with the screw path
//! they reproduce the network's statics and static stiffness exactly at every tabulated load
//! when the rollers are alike (no machining errors: the rollers couple only through the shared
//! screw and nut, which carry N times one roller's load); with errors the per-roller
//! condensation leaves the coupling out, an error measured in tests/suite/network_dynamics.rs.

use super::solve;
use super::Network;
use crate::contact::errors::MachiningErrors;
use crate::contact::flank::{ForcePartials, ThreadSetForce};
use crate::error::Result;
use crate::params::Params;
use cubic::{monotone_integral, Cubic};
use ladder::{Ladder, LadderSpec, Row};
use std::sync::Arc;

mod cubic;
mod ladder;

/// One interface's tabulated law: nodes ascending in the deflection delta, solved as far as
/// the lookups go ([`ladder`]: the numbers are those of the whole table).
#[derive(Debug, Clone)]
pub struct InterfaceTable {
    /// The roller's node ladder, shared with its other interface's table.
    ladder: Arc<Ladder>,
    /// Which interface: 0 screw-roller, 1 roller-nut.
    side: usize,
    /// Flanks of the interface (n threads, one per flank direction) for the damping.
    pub flanks: f64,
    /// Damping of one flank in full contact (N s/m).
    pub c: f64,
    /// Elastic flank load at the end of the damping ramp (N).
    pub ramp_force: f64,
    /// The interval the latest lookup found, tried first by the next ([`SegmentHint`]).
    pub(crate) hint: SegmentHint,
    /// Each interval's cubic in powers of its parameter t ([`Cubic`]), made when a lookup
    /// first falls in it (both its nodes are solved by then).
    cubics: Box<[std::sync::OnceLock<Cubic>]>,
}

/// Every node of a table (each solved if it was not), column by column.
#[derive(Debug, Clone, PartialEq)]
pub struct TableColumns {
    /// Deflection at each node (m), ascending.
    pub delta: Vec<f64>,
    /// Net axial force (N).
    pub force: Vec<f64>,
    /// Tangent dF/d delta (N/m).
    pub tangent: Vec<f64>,
    /// Sum of the elastic loads of every loaded flank less the net force's magnitude (N): twice
    /// the load of the flanks opposing the net force, for the friction normal force
    /// |F| + excess (interpolated linearly, so that without a preload the sum is |F| exactly).
    pub elastic_excess: Vec<f64>,
    /// Largest flank penetration (m).
    pub penetration: Vec<f64>,
    /// Potential int F d delta from the zero-force point (J).
    pub potential: Vec<f64>,
    /// Index of the last node of the negative-force branch when a gap separates the branches
    /// (the force is zero between it and the next node).
    pub gap_after: Option<usize>,
}

/// The interval index of a table's latest lookup. Successive right-hand sides of an integration
/// look a table up at nearby deflections, mostly inside one interval, so the lookup tests this
/// interval before it searches. It only shortens the search: the interval a deflection falls in
/// is unique (the nodes ascend strictly), so the result is that of the search to the bit,
/// whatever the hint holds, and threads sharing a table (relaxed loads and stores, no ordering
/// needed) cannot change a number. Not part of the law: clones copy it.
#[derive(Debug, Default)]
pub(crate) struct SegmentHint(std::sync::atomic::AtomicUsize);

impl Clone for SegmentHint {
    fn clone(&self) -> Self {
        SegmentHint(std::sync::atomic::AtomicUsize::new(
            self.0.load(std::sync::atomic::Ordering::Relaxed),
        ))
    }
}

/// A deflection's place in a condensed table ([`InterfaceTable::segment`]), with the rows of
/// the nodes it lies between.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(not(test), allow(dead_code))]
enum Segment<'a> {
    /// Inside the flat interval of the clearance that starts at node j, at d (no force).
    Gap {
        j: usize,
        a: &'a Row,
        b: &'a Row,
        d: f64,
    },
    /// Inside the Hermite segment from node j, at t in [0, 1] of its length h (m) (t = (d -
    /// delta_j) / h by the cubic's 1 / h, which can round to 1 just below the next node),
    /// with the segment's cubic.
    Inside {
        j: usize,
        a: &'a Row,
        b: &'a Row,
        t: f64,
        h: f64,
        cubic: &'a Cubic,
    },
    /// Beyond an end node (its row `a`) by x (m): linear extrapolation.
    Beyond { a: &'a Row, x: f64 },
    /// A node the lookup needed could not be solved: every value is NaN.
    Failed,
}

impl Segment<'_> {
    /// The interval index j (delta_j <= d < delta_j+1), none beyond the table.
    #[cfg(test)]
    fn interval(&self) -> Option<usize> {
        match *self {
            Segment::Gap { j, .. } | Segment::Inside { j, .. } => Some(j),
            Segment::Beyond { .. } => None,
            Segment::Failed => panic!("a node failed"),
        }
    }

    /// Linear interpolation of the column `col` of the rows, held at the ends.
    #[inline(always)]
    fn lerp(&self, col: impl Fn(&Row) -> f64) -> f64 {
        match *self {
            Segment::Inside { a, b, t, .. } => col(a) + t * (col(b) - col(a)),
            Segment::Gap { a, b, d, .. } => {
                col(a) + (d - a.delta) / (b.delta - a.delta) * (col(b) - col(a))
            }
            Segment::Beyond { a, .. } => col(a),
            Segment::Failed => f64::NAN,
        }
    }

    /// Slope of [`Self::lerp`] (per m of deflection); 0 beyond the ends, where the column is
    /// held.
    #[inline(always)]
    fn slope(&self, col: impl Fn(&Row) -> f64) -> f64 {
        match *self {
            Segment::Inside { a, b, h, .. } => (col(b) - col(a)) / h,
            Segment::Gap { a, b, .. } => (col(b) - col(a)) / (b.delta - a.delta),
            Segment::Beyond { .. } => 0.0,
            Segment::Failed => f64::NAN,
        }
    }
}

impl InterfaceTable {
    /// The row of node `j` if it is solved.
    #[inline(always)]
    fn row(&self, j: usize) -> Option<&Row> {
        self.ladder.solved(j).map(|n| &n.rows[self.side])
    }

    /// The row of node `j` inside the solved extent.
    #[inline(always)]
    fn solved_row(&self, j: usize) -> &Row {
        self.row(j).expect("inside the solved extent")
    }

    /// The segment of interval `j` (nodes j and j + 1) at `d`.
    #[inline(always)]
    fn inside<'a>(&'a self, j: usize, a: &'a Row, b: &'a Row, d: f64) -> Segment<'a> {
        if self.ladder.gap_after() == Some(j) {
            Segment::Gap { j, a, b, d }
        } else {
            let cubic = self.cubics[j].get_or_init(|| Cubic::of(a, b));
            Segment::Inside {
                j,
                a,
                b,
                t: (d - a.delta) * cubic.inv_h,
                h: b.delta - a.delta,
                cubic,
            }
        }
    }

    /// Where deflection `d` (m) falls in the table: inside the clearance's flat interval,
    /// inside a Hermite segment, or beyond an end (linear extrapolation from that node). The
    /// interval of the latest lookup is tried first.
    #[inline(always)]
    fn segment(&self, d: f64) -> Segment<'_> {
        let hint = self.hint.0.load(std::sync::atomic::Ordering::Relaxed);
        if let (Some(a), Some(b)) = (self.row(hint), self.row(hint + 1)) {
            if a.delta <= d && d < b.delta {
                return self.inside(hint, a, b, d);
            }
        }
        self.search(d)
    }

    /// [`Self::segment`] where the hint misses: the solved extent is searched, and extended
    /// outward, node by node, while `d` lies beyond it and the ladder has nodes left.
    fn search(&self, d: f64) -> Segment<'_> {
        let lad = &self.ladder;
        let n = lad.len();
        if d.is_nan() {
            // NaN propagates from any node (the ends' columns held, the force NaN).
            return Segment::Beyond {
                a: self.solved_row(lad.zero()),
                x: d,
            };
        }
        loop {
            let (lo, hi) = lad.extent();
            let (a, b) = (self.solved_row(lo), self.solved_row(hi));
            if d < a.delta {
                if lo == 0 {
                    return Segment::Beyond { a, x: d - a.delta };
                }
                if lad.node(lo - 1).is_err() {
                    return Segment::Failed;
                }
            } else if d >= b.delta {
                if hi == n - 1 {
                    return Segment::Beyond {
                        a: b,
                        x: d - b.delta,
                    };
                }
                if lad.node(hi + 1).is_err() {
                    return Segment::Failed;
                }
            } else {
                // The last node <= d inside [lo, hi] (delta_lo <= d < delta_hi), by a
                // bisection of fixed length whose halving step compiles to a conditional
                // move: the same index as a branching binary search, without its mispredicted
                // branches.
                let (mut j, mut len) = (lo, hi - lo + 1);
                while len > 1 {
                    let half = len / 2;
                    j = if self.solved_row(j + half).delta <= d {
                        j + half
                    } else {
                        j
                    };
                    len -= half;
                }
                self.hint.0.store(j, std::sync::atomic::Ordering::Relaxed);
                return self.inside(j, self.solved_row(j), self.solved_row(j + 1), d);
            }
        }
    }

    /// Elastic force (N) and tangent (N/m) at deflection `d` (m).
    #[inline]
    pub fn elastic_force_and_stiffness(&self, d: f64) -> (f64, f64) {
        match self.hinted(d) {
            Some((t, cubic)) => cubic.eval(t),
            None => Self::elastic_in(self.segment(d)),
        }
    }

    /// The latest lookup's interval where `d` lies in it and it is a Hermite segment whose
    /// cubic is made: t there and the cubic. The lookup's fast path: the numbers of
    /// [`Self::segment`]'s `Inside` to the bit (the same t, the same operations), without
    /// reading the nodes' rows.
    #[inline(always)]
    fn hinted(&self, d: f64) -> Option<(f64, &Cubic)> {
        let hint = self.hint.0.load(std::sync::atomic::Ordering::Relaxed);
        let cubic = self.cubics.get(hint)?.get()?;
        (cubic.d0 <= d && d < cubic.d1).then_some(((d - cubic.d0) * cubic.inv_h, cubic))
    }

    /// [`Self::elastic_force_and_stiffness`] in a located segment.
    #[inline(always)]
    fn elastic_in(seg: Segment) -> (f64, f64) {
        match seg {
            Segment::Gap { .. } => (0.0, 0.0),
            Segment::Inside { t, cubic, .. } => cubic.eval(t),
            Segment::Beyond { a, x, .. } => (a.force + a.tangent * x, a.tangent),
            Segment::Failed => (f64::NAN, f64::NAN),
        }
    }

    /// Force with damping at deflection `d` (m) and rate `dd` (m/s): the front (+) and back (-)
    /// flank groups, F+- = (E +- F)/2, each damped by c n min(1, F+-/(n F_ramp)) and never
    /// pulling, as the per-flank law of `contact::flank`.
    #[inline]
    pub fn force(&self, d: f64, dd: f64) -> ThreadSetForce {
        self.force_partials::<false>(d, dd).0
    }

    /// [`Self::force`] with its partial derivatives in `d` and `dd` (the model's exact
    /// Jacobian); `PARTIALS` false leaves them zero.
    #[inline]
    pub fn force_partials<const PARTIALS: bool>(
        &self,
        d: f64,
        dd: f64,
    ) -> (ThreadSetForce, ForcePartials) {
        // Force, tangent, excess and the excess's slope (read only for the partials).
        let (f, kt, excess, excess_slope) = match self.hinted(d) {
            Some((t, cubic)) => {
                let (f, kt) = cubic.eval(t);
                (f, kt, cubic.ex0 + t * cubic.dex, cubic.dex_slope)
            }
            None => {
                let seg = self.segment(d);
                let (f, kt) = Self::elastic_in(seg);
                let slope = if PARTIALS {
                    seg.slope(|r| r.excess)
                } else {
                    0.0
                };
                (f, kt, seg.lerp(|r| r.excess), slope)
            }
        };
        let e = f.abs() + excess.max(0.0);
        let front = 0.5 * (e + f);
        let back = 0.5 * (e - f);
        let full = self.flanks * self.ramp_force;
        // min(1, x / full), without the division where x >= full (the quotient is then at
        // least 1, so the same value): past its first nanometre a group is fully damped.
        let share = |x: f64| if x >= full { 1.0 } else { (x / full).min(1.0) };
        let cf = self.c * self.flanks * share(front);
        let cb = self.c * self.flanks * share(back);
        let mut axial = 0.0;
        let mut p = ForcePartials::default();
        // d e / d d, d front / d d, d back / d d.
        let (de, dfront, dback) = if PARTIALS {
            let dex = if excess > 0.0 { excess_slope } else { 0.0 };
            let de = f.signum() * kt * f64::from(u8::from(f != 0.0)) + dex;
            (de, 0.5 * (de + kt), 0.5 * (de - kt))
        } else {
            (0.0, 0.0, 0.0)
        };
        if front > 0.0 && front + cf * dd > 0.0 {
            axial += front + cf * dd;
            if PARTIALS {
                let dcf = if front < full {
                    self.c * self.flanks / full * dfront
                } else {
                    0.0
                };
                p.axial_z += dfront + dcf * dd;
                p.axial_zdot += cf;
            }
        }
        if back > 0.0 && back - cb * dd > 0.0 {
            axial -= back - cb * dd;
            if PARTIALS {
                let dcb = if back < full {
                    self.c * self.flanks / full * dback
                } else {
                    0.0
                };
                p.axial_z -= dback - dcb * dd;
                p.axial_zdot += cb;
            }
        }
        p.elastic_z = de;
        (
            ThreadSetForce {
                axial,
                elastic_sum: e,
            },
            p,
        )
    }

    /// Stored energy (J) at deflection `d`.
    pub fn potential(&self, d: f64) -> f64 {
        match self.segment(d) {
            Segment::Gap { a, .. } => a.potential,
            Segment::Inside { a, b, t, h, .. } => {
                a.potential + monotone_integral(t, h, a.force, b.force, a.tangent, b.tangent)
            }
            Segment::Beyond { a, x, .. } => a.potential + a.force * x + 0.5 * a.tangent * x * x,
            Segment::Failed => f64::NAN,
        }
    }

    /// Largest flank penetration (m) at deflection `d`.
    pub fn max_penetration(&self, d: f64) -> f64 {
        self.segment(d).lerp(|r| r.penetration).max(0.0)
    }

    /// The deflections (m) of the gap's edges when a gap separates the branches: the kinks of
    /// the law.
    pub fn gap_edges(&self) -> Option<(f64, f64)> {
        let j = self.ladder.gap_after()?;
        Some((self.solved_row(j).delta, self.solved_row(j + 1).delta))
    }

    /// Whether deflection `d` sits where the law has a kink (the gap's edges) within `h` (m).
    pub fn near_kink(&self, d: f64, h: f64) -> bool {
        match self.gap_edges() {
            Some((a, b)) => (d - a).abs() < h || (d - b).abs() < h,
            None => false,
        }
    }

    /// Every node of the table, each solved if it was not (the whole table's columns).
    pub fn columns(&self) -> Result<TableColumns> {
        let lad = &self.ladder;
        let mut rows = Vec::with_capacity(lad.len());
        for j in 0..lad.len() {
            let node = lad.node(j).map_err(crate::error::Error::Statics)?;
            rows.push(node.rows[self.side]);
        }
        let col = |f: fn(&Row) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
        Ok(TableColumns {
            delta: col(|r| r.delta),
            force: col(|r| r.force),
            tangent: col(|r| r.tangent),
            elastic_excess: col(|r| r.excess),
            penetration: col(|r| r.penetration),
            potential: col(|r| r.potential),
            gap_after: lad.gap_after(),
        })
    }

    /// How many of the table's nodes are solved, and how many it has.
    pub fn solved_nodes(&self) -> (usize, usize) {
        let (lo, hi) = self.ladder.extent();
        (hi - lo + 1, self.ladder.len())
    }
}

/// The condensed laws of one roller position.
#[derive(Debug, Clone)]
pub struct RollerLaw {
    /// Screw-roller law F_SR(z').
    pub screw: InterfaceTable,
    /// Roller-nut law F_RN(z).
    pub nut: InterfaceTable,
}

/// Node loads of the table: per-roller loads from -f_max to f_max, dense near zero
/// (f_j = f_max (j/J)^3), with the zero load itself when no gap separates the branches.
fn ladder(f_max: f64, per_side: usize, with_zero: bool) -> Vec<f64> {
    let mut pos: Vec<f64> = (1..=per_side)
        .map(|j| f_max * (j as f64 / per_side as f64).powi(3))
        .collect();
    if !with_zero {
        // The branch ends: the network at a load far below any resolution of the model.
        pos[0] = pos[0].min(1e-9 * f_max);
    }
    let mut all: Vec<f64> = pos.iter().rev().map(|f| -f).collect();
    if with_zero {
        all.push(0.0);
    }
    all.extend(pos);
    all
}

/// A table node more than this many times the load of the node before it starts from
/// `solve::rigid_start` instead of that node's tangent.
const FAR_STEP: f64 = 8.0;

/// Table nodes per load sign.
pub const NODES_PER_SIDE: usize = 32;

/// The largest per-roller load the tables cover (N): eight times the paper's 16 kN scaled by
/// N n d_R^2 as the report's loads (A19), plus eight preloads; beyond it the laws continue
/// linearly with the last tangent.
pub fn table_range(p: &Params) -> f64 {
    let scale = crate::params::contact_capacity_scale(&p.inputs);
    (8.0 * 16000.0 * scale + 8.0 * p.inputs.preload) / p.rollers() as f64
}

/// Builds the condensed law of roller position `k` of `p` with machining errors `errors`.
pub fn roller_law(p: &Params, errors: &MachiningErrors, k: usize) -> Result<RollerLaw> {
    Ok(roller_law_with(p, errors, k, true, None, None)?.0)
}

/// Whether the network's potential is even, Pi(-u; -F) = Pi(u; F): no spacer (its
/// interference is a rest length) and no node offset, every contact's two flanks with one gap.
/// Then u(-F) = -u(F) and du/dF(-F) = du/dF(F), so the negative branch of a table is the
/// mirror of the positive one (docs/model.md A27).
fn is_even(net: &Network) -> bool {
    net.springs.iter().all(|s| s.rest == 0.0)
        && net.node_off.iter().all(|&o| o == 0.0)
        && net.contacts.iter().all(|c| c.shift == 0.0)
}

/// One roller position's node ladder, kept so that the same roller's table at another
/// clearance starts from its nodes ([`roller_laws_from`]).
#[derive(Debug, Clone)]
pub struct LadderSolutions(Arc<Ladder>);

/// How far each unknown of a clearance network moves when every flank's gap grows by one unit
/// at a positive load (a negative load moves them the other way): the rollers by one, the nut
/// by two, the screw not at all (each interface's approach grows by the growth of its gaps, so
/// every flank's penetration stays what it was). `None` when an unknown is shared by nodes of
/// two bodies.
fn clearance_pattern(net: &Network) -> Option<Vec<f64>> {
    let (n, nr) = (net.spec.threads, net.spec.rollers);
    let mut pat = vec![f64::NAN; net.nvar];
    let mut put = |nd: usize, w: f64| -> bool {
        let v = net.node_var[nd];
        if v == super::FIXED {
            return w == 0.0;
        }
        if pat[v].is_nan() || pat[v] == w {
            pat[v] = w;
            true
        } else {
            false
        }
    };
    for i in 0..n {
        if !put(super::node_screw(n, i), 0.0) || !put(super::node_nut(n, i), 2.0) {
            return None;
        }
        for k in 0..nr {
            if !put(super::node_roller(n, k, i), 1.0) {
                return None;
            }
        }
    }
    pat.iter().all(|w| w.is_finite()).then_some(pat)
}

/// [`roller_law`]; `mirror` takes the negative branch of an even network ([`is_even`]) as the
/// mirror of the positive one instead of solving it. With `warm`, the same roller position's
/// nodes at another clearance of otherwise the same assembly, each node's Newton iteration
/// starts from the solution of that node's load there moved by the growth of the gaps
/// ([`clearance_pattern`]): where no flank opposing the load touches in either network, that
/// is the solution of this network itself (up to rounding), so the node needs no Newton step
/// (elsewhere, near zero load where some flanks interfere, it is a close start). It is only a
/// start: every node is still solved to the same residual. The nodes are solved as the lookups
/// reach them ([`ladder`]), the zero-force point's now. Returns the law and its ladder.
pub(crate) fn roller_law_with(
    p: &Params,
    errors: &MachiningErrors,
    k: usize,
    mirror: bool,
    offsets: Option<(f64, f64)>,
    warm: Option<&LadderSolutions>,
) -> Result<(RollerLaw, LadderSolutions)> {
    let net = Network::from_params(p, errors, Some(k))?;
    let mirror = mirror && is_even(&net);
    let n = p.threads();
    // A gap separates the two branches when the roller can float at zero force: its flat
    // zero-force interval is not a node's to interpolate across (A27).
    let has_gap = p.inputs.preload <= 0.0 && net.may_float_at_zero_load();
    let loads = ladder(table_range(p), NODES_PER_SIDE, !has_gap);
    let clearance_m = (p.inputs.preload <= 0.0).then_some(p.inputs.clearance);
    let attach = attach_thread(p, n);
    // The deflections from the unloaded assembly (A58): a double nut's spacer deforms the
    // network at zero load, and the error-free network's zero-load deflection of each interface
    // is taken out of every roller's table (one offset for all rollers, so that the machining
    // errors' own offsets, which set the load sharing among rollers, stay).
    let offsets = if net.springs.iter().any(|s| s.rest != 0.0) {
        Some(match offsets {
            Some(o) => o,
            None => zero_load_offsets(p, k)?,
        })
    } else {
        None
    };
    let spec = LadderSpec {
        loads,
        gap: has_gap,
        mirror,
        clearance_m,
        offsets,
        roller_nodes: (0..n).map(|i| super::node_roller(n, 0, i)).collect(),
        load_node: super::node_nut(n, 0),
        screw_node: super::node_screw(n, attach),
    };
    let lad = Ladder::new(net, spec, warm.map(|w| &w.0)).map_err(crate::error::Error::Statics)?;
    let inp = &p.inputs;
    let ramp = |k: f64| k * inp.damping_ramp.powf(1.5);
    let table = |side: usize, c: f64, rf: f64| InterfaceTable {
        ladder: Arc::clone(&lad),
        side,
        flanks: n as f64,
        c,
        ramp_force: rf,
        hint: SegmentHint::default(),
        cubics: (1..lad.len()).map(|_| std::sync::OnceLock::new()).collect(),
    };
    let screw = table(0, p.c_screw, ramp(p.k_screw));
    let nut = table(1, p.c_nut, ramp(p.k_nut));
    Ok((RollerLaw { screw, nut }, LadderSolutions(lad)))
}

/// The thread (of `n`) where the screw's load leaves the threaded zone: the nut's load end
/// (`same_end`) or the other end.
fn attach_thread(p: &Params, n: usize) -> usize {
    match p.inputs.mounting {
        crate::params::Mounting::SameEnd => 0,
        crate::params::Mounting::OppositeEnds => n - 1,
    }
}

/// The zero-load deflections (screw-roller, roller-nut; m) of roller position `k`'s error-free
/// network: the mean roller node against the screw's attachment, and the nut's load node
/// against the mean roller node, the quantities the tables tabulate.
fn zero_load_offsets(p: &Params, k: usize) -> Result<(f64, f64)> {
    let none = MachiningErrors::none(p.rollers(), p.threads());
    let net = Network::from_params(p, &none, Some(k))?;
    let n = p.threads();
    let attach = attach_thread(p, n);
    let s = solve::solve(&net, 0.0, None)?;
    let rbar = (0..n)
        .map(|i| net.x(&s.u, super::node_roller(n, 0, i)))
        .sum::<f64>()
        / n as f64;
    Ok((
        rbar - net.x(&s.u, super::node_screw(n, attach)),
        net.x(&s.u, super::node_nut(n, 0)) - rbar,
    ))
}

/// The condensed laws of every roller of `p` with errors `errors` (one computation shared by all
/// rollers when the errors are zero).
pub fn roller_laws(p: &Params, errors: &MachiningErrors) -> Result<Vec<RollerLaw>> {
    Ok(roller_laws_from(p, errors, None)?.0)
}

/// [`roller_laws`] with each roller position's nodes started from `warm`, that position's
/// nodes at another design of the same assembly and errors (used where both are clearances,
/// [`roller_law_with`]), and the nodes' solutions for the next design (none when the errors
/// are zero: then one computation serves every roller).
pub fn roller_laws_from(
    p: &Params,
    errors: &MachiningErrors,
    warm: Option<&[LadderSolutions]>,
) -> Result<(Vec<RollerLaw>, Option<Vec<LadderSolutions>>)> {
    let nr = p.rollers();
    if errors.is_zero() {
        let one = roller_law(p, errors, 0)?;
        return Ok((vec![one; nr], None));
    }
    use rayon::prelude::*;
    // The error-free network's zero-load offsets (A58), the same for every roller position:
    // solved once here, not once per roller.
    let offsets = if p.inputs.preload > 0.0
        && p.inputs.preload_method == crate::params::PreloadMethod::DoubleNut
    {
        Some(zero_load_offsets(p, 0)?)
    } else {
        None
    };
    let warm = warm.filter(|w| w.len() == nr);
    let (laws, solved): (Vec<RollerLaw>, Vec<LadderSolutions>) = (0..nr)
        .into_par_iter()
        .map(|k| roller_law_with(p, errors, k, true, offsets, warm.map(|w| &w[k])))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .unzip();
    Ok((laws, Some(solved)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Inputs, LoadSharing, PreloadMethod};

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    /// The default assembly on the elastic thread network at `clearance` (m) or `preload` (N).
    fn elastic_at(clearance: f64, preload: f64) -> Params {
        Params::resolve(Inputs {
            clearance,
            preload,
            load_sharing: LoadSharing::Elastic,
            ..Inputs::default()
        })
        .unwrap()
    }

    /// Roller 0's laws of the default assembly on the elastic network with draw 1 of seed 3's
    /// errors, at a clearance of 20 um (its table has the gap) and at a 2 kN preload.
    fn clearance_and_preload_laws() -> Vec<RollerLaw> {
        [(2e-5, 0.0), (0.0, 2000.0)]
            .into_iter()
            .map(|(clearance, preload)| {
                let p = elastic_at(clearance, preload);
                roller_law(&p, &MachiningErrors::of(&p, 3, 1), 0).unwrap()
            })
            .collect()
    }

    /// Deflections (m) at, just beside, between (the middle and a tenth in) and beyond the
    /// table's nodes `delta`.
    fn probes(delta: &[f64]) -> Vec<f64> {
        let n = delta.len();
        let mut ds = vec![delta[0] - 1e-9, delta[n - 1] + 1e-9];
        for j in 0..n {
            ds.extend([delta[j], delta[j].next_up(), delta[j].next_down()]);
            if j + 1 < n {
                ds.push(0.5 * (delta[j] + delta[j + 1]));
                ds.push(delta[j] + 0.1 * (delta[j + 1] - delta[j]));
            }
        }
        ds
    }

    /// The lookup's fast path (the hint's interval and its cubic) gives the values of the
    /// search to the bit: on a clearance table (with its gap) and a preload's, every node solved,
    /// at deflections at, between and just beside the nodes and beyond the ends, the force,
    /// its partials and the elastic force and tangent with the hint on the interval found
    /// (the fast path, once its cubic is made) equal those with the hint on every other
    /// interval (the search).
    #[test]
    fn the_lookups_fast_path_is_the_search_to_the_bit() {
        for law in clearance_and_preload_laws() {
            for tab in [&law.screw, &law.nut] {
                let t = tab.columns().unwrap();
                let n = t.delta.len();
                let ds = probes(&t.delta);
                let set = |h: usize| tab.hint.0.store(h, std::sync::atomic::Ordering::Relaxed);
                let mut fast = 0;
                for &d in &ds {
                    for dd in [-3e-3, 0.0, 2e-2] {
                        // The search sets the hint to the interval found and makes its cubic.
                        set(usize::MAX);
                        let by_search = tab.force_partials::<true>(d, dd);
                        let el_search = {
                            set(usize::MAX);
                            tab.elastic_force_and_stiffness(d)
                        };
                        let found = tab.segment(d).interval();
                        if let Some(j) = found {
                            fast += usize::from(tab.hinted(d).is_some());
                            set(j);
                            assert_eq!(tab.force_partials::<true>(d, dd), by_search, "d {d:e}");
                            set(j);
                            assert_eq!(tab.elastic_force_and_stiffness(d), el_search, "d {d:e}");
                        }
                        for h in 0..n - 1 {
                            if Some(h) == found {
                                continue;
                            }
                            set(h);
                            assert_eq!(
                                tab.force_partials::<true>(d, dd),
                                by_search,
                                "d {d:e}, hint {h}"
                            );
                        }
                    }
                }
                assert!(fast > ds.len(), "the fast path was taken {fast} times");
            }
        }
    }

    /// The lookup's interval is the unique one whatever the hint holds: for deflections at,
    /// between, just beside and outside the nodes (and NaN; [`probes`]), with the hint set to
    /// every interval first, `interval` returns what a linear scan written here finds (the last
    /// node <= d, none outside [delta_0, delta_last)), on a clearance table (with its gap) and a
    /// preload's.
    #[test]
    fn the_lookup_finds_the_same_interval_whatever_its_hint() {
        for law in clearance_and_preload_laws() {
            for tab in [&law.screw, &law.nut] {
                let t = tab.columns().unwrap();
                let n = t.delta.len();
                let scan = |d: f64| -> Option<usize> {
                    if !(d >= t.delta[0] && d < t.delta[n - 1]) {
                        return None;
                    }
                    (0..n - 1).rev().find(|&j| t.delta[j] <= d)
                };
                let mut ds = probes(&t.delta);
                ds.push(f64::NAN);
                for h in 0..n - 1 {
                    for &d in &ds {
                        tab.hint.0.store(h, std::sync::atomic::Ordering::Relaxed);
                        assert_eq!(tab.segment(d).interval(), scan(d), "d {d:e}, hint {h}");
                    }
                }
            }
        }
    }

    /// A clearance grown by g moves every flank's gap by g, and with it, where no flank
    /// opposing the load touches, the network's solution at every node load rigidly: the
    /// rollers by g and the nut by 2 g along the load, so each table's deflection moves by g
    /// (by -g on the negative branch) and its force, tangent, penetration, excess and
    /// potential stay. Checked on tables solved from scratch at both clearances, for both
    /// error models (the paper's gaps, an even network whose negative branch is mirrored; the
    /// components' thread shifts, both branches solved); the start itself, the smaller
    /// clearance's node solutions moved by [`clearance_pattern`], is the wider network's
    /// solution; the tables started from the smaller clearance's nodes ([`roller_laws_from`])
    /// agree with those solved from scratch.
    #[test]
    fn a_wider_clearance_moves_the_tables_by_its_growth() {
        use crate::params::ErrorModel;
        for error_model in [ErrorModel::Paper, ErrorModel::Components] {
            let at = |clearance: f64| {
                Params::resolve(Inputs {
                    clearance,
                    error_model,
                    sd: 1e-6,
                    load_sharing: LoadSharing::Elastic,
                    ..Inputs::default()
                })
                .unwrap()
            };
            // Both with a gap at every flank (the move is exact), and from a clearance that
            // some threads' errors close (near zero load the smaller network's opposing flanks
            // touch, and its ladder has a zero node: the start is only close there).
            for (c1, c2, exact) in [(1.2e-5, 2.0e-5, true), (2e-7, 6e-6, false)] {
                let (p1, p2) = (at(c1), at(c2));
                let e = MachiningErrors::of(&p1, 5, 2);
                assert_eq!(e, MachiningErrors::of(&p2, 5, 2));
                let (small, nodes) = roller_laws_from(&p1, &e, None).unwrap();
                let (wide, wide_nodes) = roller_laws_from(&p2, &e, None).unwrap();
                // The start itself: each node of the smaller clearance moved by
                // `clearance_pattern` against the wider network's solution from scratch.
                let (nodes1, nodes2) = (nodes.as_ref().unwrap(), wide_nodes.as_ref().unwrap());
                let mut start: f64 = 0.0;
                for k in 0..p1.rollers() {
                    let net = Network::from_params(&p2, &e, Some(k)).unwrap();
                    let pat = clearance_pattern(&net).expect("one body per unknown");
                    let (a, b) = (&nodes1[k].0, &nodes2[k].0);
                    for (i, f) in b.loads.iter().enumerate() {
                        let Some(j) = a.loads.iter().position(|x| x == f) else {
                            continue;
                        };
                        let (sa, sb) = (a.solution(j).unwrap(), b.solution(i).unwrap());
                        for ((u1, u2), w) in sa.u.iter().zip(&sb.u).zip(&pat) {
                            let moved = u1 + w * (c2 - c1) * f.signum();
                            start = start.max((moved - u2).abs() / c2);
                        }
                    }
                }
                if exact {
                    // measured 3.5e-11 (paper), 3.1e-11 (components) of c; the nut moved by g
                    // instead of 2 g would be g / c = 0.4 off
                    assert!(
                        start < 3e-10,
                        "{error_model:?}: the moved start is off by {start:e}"
                    );
                }
                let (warm, _) = roller_laws_from(&p2, &e, nodes.as_deref()).unwrap();
                let g = c2 - c1;
                let (mut moved, mut same, mut started): (f64, f64, f64) = (0.0, 0.0, 0.0);
                let mut at_ends: f64 = 0.0;
                for k in 0..p1.rollers() {
                    let pairs = [
                        (&small[k].screw, &wide[k].screw, &warm[k].screw),
                        (&small[k].nut, &wide[k].nut, &warm[k].nut),
                    ];
                    for (a, b, w) in pairs {
                        let (a, b, w) = (
                            a.columns().unwrap(),
                            b.columns().unwrap(),
                            w.columns().unwrap(),
                        );
                        assert_eq!(w.force, b.force);
                        // Potentials against the table's largest: near the zero-force point
                        // they are small differences of large energies.
                        let scale = b.potential.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                        for j in 0..b.delta.len() {
                            let tangent = rel(w.tangent[j], b.tangent[j]);
                            if b.gap_after.is_some_and(|g| j == g || j == g + 1) {
                                // A branch end (1e-9 of the range, 2.6e-5 N): its approach of
                                // about 2e-10 m is fixed only to the solver's residual, and the
                                // Hertz tangent 1.5 K d^(1/2) moves by half its relative change.
                                at_ends = at_ends.max(tangent);
                                started = started.max((w.delta[j] - b.delta[j]).abs() / c2);
                                continue;
                            }
                            started = started
                                .max((w.delta[j] - b.delta[j]).abs() / c2)
                                .max(tangent)
                                .max((w.potential[j] - b.potential[j]).abs() / scale);
                        }
                        if !exact {
                            continue;
                        }
                        assert_eq!(a.force, b.force);
                        assert_eq!(a.gap_after, b.gap_after);
                        for j in 0..a.delta.len() {
                            let by = g * a.force[j].signum();
                            moved = moved.max((b.delta[j] - (a.delta[j] + by)).abs() / c2);
                            same = same
                                .max(rel(b.tangent[j], a.tangent[j]))
                                .max((b.penetration[j] - a.penetration[j]).abs() / c2)
                                .max(
                                    (b.elastic_excess[j] - a.elastic_excess[j]).abs()
                                        / b.force[j].abs(),
                                )
                                .max((b.potential[j] - a.potential[j]).abs() / scale);
                        }
                    }
                }
                // Measured (paper, components), exact: moved 3.0e-11, 2.9e-11; same 1.9e-9,
                // 2.3e-9; started 1.0e-9, 1.7e-9; not exact: started 1.4e-10, 9.8e-10. A node solved
                // from scratch stops within the network solver's residual (at the 6 N node
                // 1e-9 of its load), which the move alone does not add.
                let case = format!("{error_model:?}, {c1:e} -> {c2:e}");
                assert!(
                    moved < 3e-10,
                    "{case}: deflections off the move by {moved:e}"
                );
                assert!(same < 2e-8, "{case}: other columns changed by {same:e}");
                assert!(started < 1e-8, "{case}: warm tables off by {started:e}");
                // The branch ends' tangents, measured 8.3e-6 (components, not exact; 0 where
                // both starts are the same), tolerance 8.3e-5.
                assert!(
                    at_ends < 8.3e-5,
                    "{case}: branch ends' tangents off by {at_ends:e}"
                );
            }
        }
    }

    /// The mirrored negative branch equals the solved one (the network's potential is even in
    /// (u, F) without a spacer): every column of both interfaces' tables at every node,
    /// for a clearance and an interference preload with machining errors; a double nut (spacer
    /// interference, not even) is never mirrored.
    #[test]
    fn mirrored_branch_equals_the_solved_one() {
        for (clearance, preload) in [(2e-5, 0.0), (0.0, 2000.0)] {
            let p = elastic_at(clearance, preload);
            let e = MachiningErrors::draw(7, 0, 1e-6, p.rollers(), p.threads());
            for k in [0, 3] {
                let net = Network::from_params(&p, &e, Some(k)).unwrap();
                assert!(is_even(&net));
                let a = roller_law_with(&p, &e, k, true, None, None).unwrap().0;
                let b = roller_law_with(&p, &e, k, false, None, None).unwrap().0;
                for (ta, tb) in [(&a.screw, &b.screw), (&a.nut, &b.nut)] {
                    let (ta, tb) = (ta.columns().unwrap(), tb.columns().unwrap());
                    assert_eq!(ta.delta.len(), tb.delta.len());
                    let scale = tb.delta.iter().fold(0.0f64, |m, d| m.max(d.abs()));
                    let e_scale = tb.potential.iter().fold(0.0f64, |m, d| m.max(d.abs()));
                    for j in 0..ta.delta.len() {
                        assert_eq!(ta.force[j], tb.force[j]);
                        assert!((ta.delta[j] - tb.delta[j]).abs() <= 1e-12 * scale, "{j}");
                        assert!(rel(ta.tangent[j], tb.tangent[j]) < 1e-9, "{j}");
                        let ex = tb.elastic_excess[j].abs().max(1e-9 * tb.force[j].abs());
                        assert!((ta.elastic_excess[j] - tb.elastic_excess[j]).abs() <= 1e-9 * ex);
                        assert!((ta.penetration[j] - tb.penetration[j]).abs() <= 1e-12 * scale);
                        assert!((ta.potential[j] - tb.potential[j]).abs() <= 1e-12 * e_scale);
                    }
                }
            }
        }
        let p = Params::resolve(Inputs {
            clearance: 0.0,
            preload: 2000.0,
            preload_method: PreloadMethod::DoubleNut,
            ..Inputs::default()
        })
        .unwrap();
        let e = MachiningErrors::draw(7, 0, 0.0, p.rollers(), p.threads());
        let net = Network::from_params(&p, &e, Some(0)).unwrap();
        assert!(!is_even(&net));
    }

    /// Every value a lookup returns, for comparing two tables bit for bit.
    fn looked_up(t: &InterfaceTable, d: f64) -> [u64; 8] {
        let (f, dp) = t.force_partials::<true>(d, 3e-4);
        let (el, kt) = t.elastic_force_and_stiffness(d);
        [
            f.axial,
            f.elastic_sum,
            dp.axial_z,
            dp.axial_zdot,
            el,
            kt,
            t.potential(d),
            t.max_penetration(d),
        ]
        .map(f64::to_bits)
    }

    /// The nodes are solved as the lookups reach them, yet a table returns the numbers of the
    /// table solved whole, whatever the order of its lookups and whichever thread makes them:
    /// tables of the same roller looked up at deflections inside, between and beyond the nodes
    /// in a random order, from one thread and from two at once, against the same table with
    /// every node solved first, bit for bit; a table looked up only near its zero-force point
    /// solves few of its nodes. On a clearance with the components' thread shifts (both
    /// branches solved), the paper's gaps (the negative branch mirrored) and a double nut's
    /// spacer preload (the offsets taken out), at a 30 deg flank.
    #[test]
    fn lazily_solved_tables_hold_the_whole_tables_numbers() {
        use crate::params::ErrorModel;
        use rand::seq::SliceRandom;
        use rand::SeedableRng;
        let cases = [
            (
                2e-5,
                0.0,
                ErrorModel::Components,
                PreloadMethod::Interference,
            ),
            (2e-5, 0.0, ErrorModel::Paper, PreloadMethod::Interference),
            (0.0, 2000.0, ErrorModel::Paper, PreloadMethod::DoubleNut),
        ];
        for (clearance, preload, error_model, preload_method) in cases {
            let p = Params::resolve(Inputs {
                clearance,
                preload,
                preload_method,
                error_model,
                sd: 1e-6,
                contact_angle: 30f64.to_radians(),
                load_sharing: LoadSharing::Elastic,
                ..Inputs::default()
            })
            .unwrap();
            let e = MachiningErrors::of(&p, 11, 4);
            let whole = roller_laws(&p, &e).unwrap();
            let k = p.rollers() - 1;
            let mut ds = Vec::new();
            for t in [&whole[k].screw, &whole[k].nut] {
                let c = t.columns().unwrap();
                let n = c.delta.len();
                ds.extend([c.delta[0] - 1e-6, c.delta[n - 1] + 1e-6, f64::NAN]);
                for j in 0..n {
                    ds.push(c.delta[j]);
                    if j + 1 < n {
                        ds.push(c.delta[j] + 0.3 * (c.delta[j + 1] - c.delta[j]));
                    }
                }
            }
            let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(5);
            ds.shuffle(&mut rng);
            let want: Vec<[u64; 8]> = ds
                .iter()
                .flat_map(|&d| [looked_up(&whole[k].screw, d), looked_up(&whole[k].nut, d)])
                .collect();
            let case = format!("{clearance:e} m, {preload} N, {error_model:?}");
            // Near the zero-force point only: few nodes solved, the same numbers.
            let near = roller_laws(&p, &e).unwrap();
            let c = whole[k].screw.columns().unwrap();
            let z = c.force.partition_point(|&f| f < 0.0);
            for d in [
                c.delta[z - 1],
                0.5 * (c.delta[z - 1] + c.delta[z + 1]),
                c.delta[z + 1],
            ] {
                assert!(
                    looked_up(&near[k].screw, d) == looked_up(&whole[k].screw, d),
                    "{case}: near zero"
                );
            }
            let (solved, total) = near[k].screw.solved_nodes();
            assert!(solved < total / 4, "{case}: {solved} of {total} solved");
            // One thread, random order.
            let one = roller_laws(&p, &e).unwrap();
            let got: Vec<[u64; 8]> = ds
                .iter()
                .flat_map(|&d| [looked_up(&one[k].screw, d), looked_up(&one[k].nut, d)])
                .collect();
            assert!(got == want, "{case}: one thread");
            // Two threads at once, in opposite orders.
            let two = roller_laws(&p, &e).unwrap();
            let (fwd, back) = std::thread::scope(|s| {
                let a = s.spawn(|| {
                    ds.iter()
                        .map(|&d| (looked_up(&two[k].screw, d), looked_up(&two[k].nut, d)))
                        .collect::<Vec<_>>()
                });
                let b = s.spawn(|| {
                    ds.iter()
                        .rev()
                        .map(|&d| (looked_up(&two[k].nut, d), looked_up(&two[k].screw, d)))
                        .collect::<Vec<_>>()
                });
                (a.join().unwrap(), b.join().unwrap())
            });
            for (i, (a, b)) in fwd.iter().zip(back.iter().rev()).enumerate() {
                assert!(
                    a.0 == want[2 * i] && a.1 == want[2 * i + 1],
                    "{case}: thread 1"
                );
                assert!(
                    b.1 == want[2 * i] && b.0 == want[2 * i + 1],
                    "{case}: thread 2"
                );
            }
        }
    }
}
