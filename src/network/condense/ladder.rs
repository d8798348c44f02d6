//! The node ladder of one roller position's condensed tables, solved as far as the lookups go
//! (docs/model.md A27).
//!
//! A table node is the roller's network solved at one load of the ladder ([`super::ladder`]),
//! with its tangent du/df. The nodes are solved outward from the zero-force point, each from
//! the one before it (continuation along its tangent), so node j's solution depends only on the
//! nodes between it and the zero-force point, never on when or by which thread it is solved.
//! The ladder solves a node the first time a lookup reaches beyond the nodes solved so far:
//! the tables then hold exactly the numbers of the ladder solved whole, while a run that only
//! ever looks up loads near its operating point pays only for the nodes around it. In the
//! default report about half of the nodes are never reached.
//!
//! Each node is a [`OnceLock`]: the first thread to need it solves it, any other waits for that
//! solution, and the solved extent (the lowest and highest solved node, always contiguous
//! around the zero-force point) is published after the node itself, so a lookup that reads the
//! extent finds every node inside it solved.

use super::super::{solve, Network, FIXED};
use super::{monotone_integral, FAR_STEP};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// One interface's columns at one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Row {
    /// Deflection (m).
    pub delta: f64,
    /// Net axial force (N).
    pub force: f64,
    /// Tangent dF/d delta (N/m), 0 where the deflection does not grow with the load.
    pub tangent: f64,
    /// The elastic loads of every loaded flank less the net force's magnitude (N).
    pub excess: f64,
    /// Largest flank penetration (m).
    pub penetration: f64,
    /// Potential from the zero-force point (J).
    pub potential: f64,
}

/// One node's network solution.
#[derive(Debug)]
pub(crate) struct Solved {
    /// The unknowns at the node's load (m).
    pub u: Vec<f64>,
    /// Their derivative in the load du/df (m/N).
    du: Vec<f64>,
    /// The sums of the screw's and the nut's elastic flank loads (N).
    elastic: (f64, f64),
    /// The network's energy (J); read at the zero-load node only.
    energy: f64,
}

/// One node of the tables: the screw-roller and the roller-nut rows.
#[derive(Debug)]
pub(crate) struct Node {
    pub rows: [Row; 2],
}

/// The start the nodes take from the same roller's ladder at a smaller clearance.
#[derive(Debug)]
struct Warm {
    ladder: Arc<Ladder>,
    /// [`super::clearance_pattern`] of this ladder's network.
    pattern: Vec<f64>,
    /// This clearance less the other's (m).
    growth: f64,
}

/// The node ladder of one roller position, solved on demand.
#[derive(Debug)]
pub(crate) struct Ladder {
    net: Network,
    /// The node loads (N), ascending.
    pub loads: Vec<f64>,
    /// Index of the first non-negative load.
    mid: usize,
    /// Whether a gap separates the branches (no zero-load node).
    gap: bool,
    /// Whether the negative branch is the mirror of the positive one.
    mirror: bool,
    /// The clearance (m); `None` for a preloaded network.
    pub clearance_m: Option<f64>,
    warm: Option<Warm>,
    /// The error-free network's zero-load deflections taken out of the rows (a spacer's).
    offsets: Option<(f64, f64)>,
    roller_nodes: Vec<usize>,
    load_node: usize,
    screw_node: usize,
    /// Each node's network solution (a mirrored node's the mirror of its positive node's).
    sols: Box<[OnceLock<Result<Solved, String>>]>,
    /// Each node's rows, from its solution and its inward neighbour's rows.
    nodes: Box<[OnceLock<Result<Node, String>>]>,
    /// The solved extent: the lowest and the highest solved node.
    lo: AtomicUsize,
    hi: AtomicUsize,
}

/// What [`Ladder::new`] needs besides the network.
pub(crate) struct LadderSpec {
    pub loads: Vec<f64>,
    pub gap: bool,
    pub mirror: bool,
    pub clearance_m: Option<f64>,
    pub offsets: Option<(f64, f64)>,
    pub roller_nodes: Vec<usize>,
    pub load_node: usize,
    pub screw_node: usize,
}

impl Ladder {
    /// The ladder of `net` with the zero-force point's nodes solved (those every lookup
    /// passes; their failure fails the build, as any node's did when the ladder was solved
    /// whole). `warm`: the same roller's ladder at a smaller clearance of the same assembly,
    /// whose nodes start this one's where [`super::clearance_pattern`] moves them.
    pub(crate) fn new(
        net: Network,
        spec: LadderSpec,
        warm: Option<&Arc<Ladder>>,
    ) -> Result<Arc<Ladder>, String> {
        let mid = spec.loads.partition_point(|&f| f < 0.0);
        let warm = warm.and_then(|w| {
            let growth = spec.clearance_m? - w.clearance_m?;
            Some(Warm {
                ladder: Arc::clone(w),
                pattern: super::clearance_pattern(&net)?,
                growth,
            })
        });
        let n = spec.loads.len();
        let zero = zero_node(spec.gap, mid);
        let ladder = Arc::new(Ladder {
            net,
            loads: spec.loads,
            mid,
            gap: spec.gap,
            mirror: spec.mirror,
            clearance_m: spec.clearance_m,
            warm,
            offsets: spec.offsets,
            roller_nodes: spec.roller_nodes,
            load_node: spec.load_node,
            screw_node: spec.screw_node,
            sols: (0..n).map(|_| OnceLock::new()).collect(),
            nodes: (0..n).map(|_| OnceLock::new()).collect(),
            lo: AtomicUsize::new(zero),
            hi: AtomicUsize::new(zero),
        });
        ladder.node(zero)?;
        if spec.gap {
            ladder.node(mid)?;
        }
        Ok(ladder)
    }

    /// Number of nodes.
    pub(crate) fn len(&self) -> usize {
        self.loads.len()
    }

    /// The node at the zero-force point: the zero-load node, or the negative branch's end
    /// node when a gap separates the branches.
    pub(crate) fn zero(&self) -> usize {
        zero_node(self.gap, self.mid)
    }

    /// The last node of the negative branch when a gap separates the branches.
    pub(crate) fn gap_after(&self) -> Option<usize> {
        self.gap.then(|| self.mid - 1)
    }

    /// The solved extent (lowest, highest node).
    #[inline(always)]
    pub(crate) fn extent(&self) -> (usize, usize) {
        (
            self.lo.load(Ordering::Acquire),
            self.hi.load(Ordering::Acquire),
        )
    }

    /// Widens the solved extent to the solved node `j` (every node between it and the
    /// zero-force point is solved before it).
    fn widen(&self, j: usize) {
        if j > self.zero() {
            self.hi.fetch_max(j, Ordering::Release);
        } else {
            self.lo.fetch_min(j, Ordering::Release);
        }
    }

    /// Node `j` if it is solved.
    #[inline(always)]
    pub(crate) fn solved(&self, j: usize) -> Option<&Node> {
        match self.nodes.get(j)?.get() {
            Some(Ok(node)) => Some(node),
            _ => None,
        }
    }

    /// The neighbour of node `j` toward the zero-force point, whose row the node's potential
    /// and its monotonicity are taken against.
    fn inward(&self, j: usize) -> Option<usize> {
        let z = self.zero();
        match j.cmp(&z) {
            std::cmp::Ordering::Greater => Some(j - 1),
            std::cmp::Ordering::Less => Some(j + 1),
            std::cmp::Ordering::Equal => None,
        }
    }

    /// The node whose solution and tangent start node `j`'s Newton iteration: the one before it
    /// on its branch; none at a branch's first node and at the zero-load node.
    fn predecessor(&self, j: usize) -> Option<usize> {
        let first_up = if self.gap { self.mid } else { self.mid + 1 };
        if j > first_up {
            Some(j - 1)
        } else if j + 1 < self.mid {
            Some(j + 1)
        } else {
            None
        }
    }

    /// Node `j`'s rows, made with every node between it and the zero-force point first.
    pub(crate) fn node(&self, j: usize) -> Result<&Node, String> {
        if let Some(r) = self.nodes[j].get() {
            // Solved, perhaps by another thread that has not yet widened the extent: widen it
            // here, so that a lookup waiting on the extent never spins.
            if r.is_ok() {
                self.widen(j);
            }
            return r.as_ref().map_err(String::clone);
        }
        solve_chain(
            &self.nodes,
            j,
            |i| self.inward(i),
            |i| self.make_node(i),
            |i| self.widen(i),
        )
    }

    /// Node `j`'s network solution, solved with the nodes before it on its branch first.
    pub(crate) fn solution(&self, j: usize) -> Result<&Solved, String> {
        if let Some(r) = self.sols[j].get() {
            return r.as_ref().map_err(String::clone);
        }
        // A mirrored node needs its positive node, which `solve` reaches by its own chain.
        let before = |i: usize| {
            if self.mirror && i < self.mid {
                None
            } else {
                self.predecessor(i)
            }
        };
        solve_chain(&self.sols, j, before, |i| self.solve(i), |_| {})
    }

    /// Solves node `j`'s network (the node before it on its branch solved), as the ladder
    /// solved whole did.
    fn solve(&self, j: usize) -> Result<Solved, String> {
        let net = &self.net;
        let load = self.loads[j];
        if self.mirror && j < self.mid {
            // The ladder is symmetric: node j carries the opposite load of node len - 1 - j,
            // and an even network's solution there is the mirror (its tangent the same).
            let pos = self.solution(self.len() - 1 - j)?;
            return Ok(Solved {
                u: pos.u.iter().map(|x| -x).collect(),
                du: pos.du.clone(),
                elastic: pos.elastic,
                energy: pos.energy,
            });
        }
        let moved = match &self.warm {
            Some(w) => w.moved(load)?,
            None => None,
        };
        let start = match moved {
            Some(u) => u,
            // Along the previous node's tangent, unless the load grows by more than FAR_STEP
            // times from there (from a branch's end node at 1e-9 of the range to the next, 2.4e5
            // times): there the contacts that close on the way make the tangent useless, and the
            // rigid start (`solve::rigid_start`) is the better guess, as it is at a branch's
            // first node.
            None => match self.predecessor(j) {
                Some(p) => {
                    let prev = self.solution(p)?;
                    let f0 = self.loads[p];
                    if load.abs() <= FAR_STEP * f0.abs() {
                        prev.u
                            .iter()
                            .zip(&prev.du)
                            .map(|(u, d)| u + d * (load - f0))
                            .collect()
                    } else {
                        solve::rigid_start(net, load)
                    }
                }
                None => solve::rigid_start(net, load),
            },
        };
        let s = solve::solve(net, load, Some(&start)).map_err(bare)?;
        let du = solve::sensitivity(net, &s).map_err(bare)?;
        let elastic = (
            s.screw_elastic.iter().sum::<f64>(),
            s.nut_elastic.iter().sum::<f64>(),
        );
        Ok(Solved {
            u: s.u,
            du,
            elastic,
            energy: s.energy,
        })
    }

    /// Node `j`'s rows (its inward neighbour's rows made).
    fn make_node(&self, j: usize) -> Result<Node, String> {
        let inner = match self.inward(j) {
            Some(i) => Some(self.node(i)?),
            None => None,
        };
        let s = self.solution(j)?;
        Ok(Node {
            rows: self.rows(j, &s.u, &s.du, s.elastic, s.energy, inner)?,
        })
    }

    /// Both interfaces' rows of node `j` from its solution, the potential and the monotonicity
    /// taken against `inner`, its inward neighbour.
    fn rows(
        &self,
        j: usize,
        u: &[f64],
        du: &[f64],
        elastic: (f64, f64),
        energy: f64,
        inner: Option<&Node>,
    ) -> Result<[Row; 2], String> {
        let net = &self.net;
        let mean_of = |d: Option<&[f64]>| -> f64 {
            let s: f64 = self
                .roller_nodes
                .iter()
                .map(|&nd| match d {
                    None => net.x(u, nd),
                    Some(d) => {
                        let v = net.node_var[nd];
                        if v == FIXED {
                            0.0
                        } else {
                            d[v]
                        }
                    }
                })
                .sum();
            s / self.roller_nodes.len() as f64
        };
        let rbar = mean_of(None);
        let drbar = mean_of(Some(du));
        let x_load = net.x(u, self.load_node);
        let x_screw = net.x(u, self.screw_node);
        let vl = net.node_var[self.load_node];
        let dload = if vl == FIXED { 0.0 } else { du[vl] };
        let pen = |skip: usize| {
            net.contacts
                .iter()
                .skip(skip)
                .step_by(2)
                .map(|c| {
                    let a = net.x(u, c.p) - net.x(u, c.q);
                    let (dp, dm) = c.flanks(a);
                    dp.max(dm)
                })
                .fold(0.0f64, f64::max)
        };
        let mut delta = [rbar - x_screw, x_load - rbar];
        // The deflections from the unloaded assembly (A58): a double nut's spacer deforms the
        // network at zero load, and the error-free network's zero-load deflection of each
        // interface is taken out of every roller's table.
        if let Some((off_s, off_n)) = self.offsets {
            delta[0] -= off_s;
            delta[1] -= off_n;
        }
        let dd = [drbar, dload - drbar];
        let el = [elastic.0, elastic.1];
        let penetration = [pen(0), pen(1)];
        let force = self.loads[j];
        // The potential at the zero-force point: zero across a gap; a preload's stored energy
        // at the zero-load node, split between the interfaces by their flank energies (springs
        // halved), so that the model's energy counts it as the per-thread law does.
        let stored = if self.gap || j != self.mid {
            [0.0, 0.0]
        } else {
            let mut flank = [0.0, 0.0];
            for (i, c) in net.contacts.iter().enumerate() {
                let a = net.x(u, c.p) - net.x(u, c.q);
                let (dp, dm) = c.flanks(a);
                flank[i % 2] += c.law.energy(dp) + c.law.energy(dm);
            }
            let springs = energy - flank[0] - flank[1];
            [flank[0] + 0.5 * springs, flank[1] + 0.5 * springs]
        };
        let mut rows = [Row {
            delta: 0.0,
            force,
            tangent: 0.0,
            excess: 0.0,
            penetration: 0.0,
            potential: 0.0,
        }; 2];
        for side in 0..2 {
            let tangent = if dd[side] > 0.0 { 1.0 / dd[side] } else { 0.0 };
            let r = &mut rows[side];
            r.delta = delta[side];
            r.tangent = tangent;
            r.excess = (el[side] - force.abs()).max(0.0);
            r.penetration = penetration[side];
            r.potential = match inner {
                None => stored[side],
                Some(nb) => {
                    let b = &nb.rows[side];
                    if j > self.zero() {
                        if r.delta <= b.delta {
                            return Err(NOT_MONOTONE.into());
                        }
                        let add = if self.gap && j == self.mid {
                            0.0
                        } else {
                            monotone_integral(
                                1.0,
                                r.delta - b.delta,
                                b.force,
                                r.force,
                                b.tangent,
                                r.tangent,
                            )
                        };
                        b.potential + add
                    } else {
                        if b.delta <= r.delta {
                            return Err(NOT_MONOTONE.into());
                        }
                        b.potential
                            - monotone_integral(
                                1.0,
                                b.delta - r.delta,
                                r.force,
                                b.force,
                                r.tangent,
                                b.tangent,
                            )
                    }
                }
            };
        }
        Ok(rows)
    }
}

/// The zero-force point's node: the zero-load node `mid`, or the negative branch's end node
/// when a gap separates the branches.
fn zero_node(gap: bool, mid: usize) -> usize {
    if gap {
        mid - 1
    } else {
        mid
    }
}

/// Cell `j` of `cells`, made with the cells it depends on first: `next(i)` is the cell that
/// cell i is made from (none at a chain's start), `make(i)` makes cell i (the cells before it
/// made), `made(i)` is told of each cell made well. The chain is followed from `j` to the first
/// cell already made, then made outward in order, so every cell is made from the same cells
/// whichever lookup reaches it first.
fn solve_chain<T>(
    cells: &[OnceLock<Result<T, String>>],
    j: usize,
    next: impl Fn(usize) -> Option<usize>,
    make: impl Fn(usize) -> Result<T, String>,
    mut made: impl FnMut(usize),
) -> Result<&T, String> {
    let mut path = vec![j];
    let mut i = j;
    while let Some(p) = next(i) {
        if cells[p].get().is_some() {
            break;
        }
        path.push(p);
        i = p;
    }
    for &i in path.iter().rev() {
        if let Err(e) = cells[i].get_or_init(|| make(i)) {
            return Err(e.clone());
        }
        made(i);
    }
    cells[j]
        .get()
        .expect("made above")
        .as_ref()
        .map_err(String::clone)
}

const NOT_MONOTONE: &str = "thread network: a condensed interface law is not monotone";

/// A solver error's message without the statics prefix (`statics::solve` adds it once).
fn bare(e: crate::error::Error) -> String {
    match e {
        crate::error::Error::Statics(m) => m,
        e => e.to_string(),
    }
}

impl Warm {
    /// The start for the node of load `f` (N): the other ladder's node of the same load moved
    /// by the growth of the gaps times the pattern along the load; `None` where that ladder
    /// has no such node (or at zero load, which no move carries). The other ladder's node is
    /// solved if it was not, so the start does not depend on what the other ladder's own
    /// lookups reached.
    fn moved(&self, f: f64) -> Result<Option<Vec<f64>>, String> {
        let other = &self.ladder;
        let i = other.loads.partition_point(|&x| x < f);
        match other.loads.get(i) {
            Some(&x) if x == f && x != 0.0 => {
                let by = self.growth * x.signum();
                let node = other.solution(i)?;
                Ok(Some(
                    node.u
                        .iter()
                        .zip(&self.pattern)
                        .map(|(u, m)| u + m * by)
                        .collect(),
                ))
            }
            _ => Ok(None),
        }
    }
}
