//! Draws the model's bond graph ([`crate::model::bond_graph::BondGraph`]) with plotters: regions
//! a to e left to right, per-roller elements in one row per roller, elements as labelled boxes,
//! power bonds as lines with half-arrows, switched junctions marked. The layout is computed from
//! the element list alone (kinds, regions, rollers, bonds), so the drawing follows the model.

use super::{centred, render, Figure, PALETTE};
use crate::error::Result;
use crate::model::bond_graph::{BondGraph, BondKind, Element, Kind, Region};
use crate::review::Study;
use plotters::prelude::*;
use std::collections::BTreeMap;

const COL_W: f64 = 136.0;
const BOX_W: f64 = 114.0;
const BOX_H: f64 = 38.0;
const SUB_H: f64 = 54.0;
const BAND: f64 = 3.0 * SUB_H;
const REGION_GAP: f64 = 24.0;
const MARGIN_L: f64 = 84.0;
const MARGIN_R: f64 = 30.0;
const HEADER: f64 = 96.0;
const LANE_STEP: f64 = 12.0;
const LEGEND_H: f64 = 120.0;

/// Position of an element (centre, px) in layout coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pos {
    x: f64,
    y: f64,
}

fn region_index(r: Region) -> usize {
    Region::ALL.iter().position(|&q| q == r).unwrap_or(0)
}

fn is_spine(k: Kind) -> bool {
    !k.is_one_port()
}

/// The layout: positions, column spans of the regions.
struct Layout {
    pos: Vec<Pos>,
    regions: Vec<(Region, f64, f64)>,
    rows: usize,
}

fn col_x(col: usize, region: Region) -> f64 {
    MARGIN_L + col as f64 * COL_W + region_index(region) as f64 * REGION_GAP + COL_W / 2.0
}

fn layout(g: &BondGraph) -> Layout {
    let n = g.elements.len();
    let rows = g.rollers.max(1);
    let centre = rows as f64 * BAND / 2.0;
    let row_y = |k: usize| k as f64 * BAND + BAND / 2.0;
    let mut pos: Vec<Option<Pos>> = vec![None; n];
    // One-ports and their hosts (the other end of their power bond).
    let mut attached: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for e in &g.elements {
        if e.kind.is_one_port() {
            if let Some(b) = g.bonds_of(e.id).find(|b| b.kind == BondKind::Power) {
                let host = if b.from == e.id { b.to } else { b.from };
                attached.entry(host).or_default().push(e.id);
            }
        }
    }
    let mut col = 0usize;
    let mut regions = Vec::new();
    for region in Region::ALL {
        let first_col = col;
        let spines: Vec<&Element> = g
            .elements
            .iter()
            .filter(|e| e.region == region && is_spine(e.kind))
            .collect();
        let mut i = 0;
        while i < spines.len() {
            if spines[i].roller.is_none() {
                pos[spines[i].id] = Some(Pos {
                    x: col_x(col, region),
                    y: centre,
                });
                col += 1;
                i += 1;
                continue;
            }
            // A run of per-roller spines.
            let start = i;
            while i < spines.len() && spines[i].roller.is_some() {
                i += 1;
            }
            let run = &spines[start..i];
            let mut per_roller: BTreeMap<usize, Vec<&Element>> = BTreeMap::new();
            for e in run {
                per_roller.entry(e.roller.unwrap_or(0)).or_default().push(e);
            }
            // Slots from the longest roller sequence: consecutive TFs stack in one column.
            let template = per_roller
                .values()
                .max_by_key(|v| v.len())
                .cloned()
                .unwrap_or_default();
            let mut slots: Vec<Vec<usize>> = Vec::new(); // indices into a roller's sequence
            let mut j = 0;
            while j < template.len() {
                if template[j].kind == Kind::TF {
                    let s = j;
                    while j < template.len() && template[j].kind == Kind::TF {
                        j += 1;
                    }
                    slots.push((s..j).collect());
                } else {
                    slots.push(vec![j]);
                    j += 1;
                }
            }
            for slot in &slots {
                let m = slot.len();
                let mut tf_has_ports = false;
                for (k, seq) in &per_roller {
                    for (r, &idx) in slot.iter().enumerate() {
                        if let Some(e) = seq.get(idx) {
                            let off = if m == 1 {
                                0.0
                            } else {
                                -1.0 + 2.0 * r as f64 / (m - 1) as f64
                            };
                            pos[e.id] = Some(Pos {
                                x: col_x(col, region),
                                y: row_y(*k) + off * SUB_H,
                            });
                            if e.kind == Kind::TF && attached.contains_key(&e.id) {
                                tf_has_ports = true;
                            }
                        }
                    }
                }
                col += 1;
                if tf_has_ports {
                    col += 1;
                }
            }
        }
        // One-ports around their hosts.
        for e in g
            .elements
            .iter()
            .filter(|e| e.region == region && is_spine(e.kind))
        {
            let Some(host) = pos[e.id] else { continue };
            let Some(ports) = attached.get(&e.id) else {
                continue;
            };
            for (j, &p) in ports.iter().enumerate() {
                let at = if e.kind == Kind::TF {
                    let off = if ports.len() == 1 {
                        0.0
                    } else {
                        -0.5 + j as f64 / (ports.len() - 1) as f64
                    };
                    Pos {
                        x: host.x + COL_W,
                        y: host.y + off * SUB_H,
                    }
                } else {
                    let offs: &[f64] = if e.roller.is_some() {
                        &[-1.0, 1.0, -0.5, 0.5]
                    } else {
                        &[-1.0, 1.0, -2.0, 2.0, -3.0, 3.0]
                    };
                    let o = offs.get(j).copied().unwrap_or(3.0 + j as f64);
                    Pos {
                        x: host.x,
                        y: host.y + o * SUB_H,
                    }
                };
                pos[p] = Some(at);
            }
        }
        if col > first_col {
            let x0 = col_x(first_col, region) - COL_W / 2.0;
            let x1 = col_x(col - 1, region) + COL_W / 2.0;
            regions.push((region, x0, x1));
        }
    }
    // Anything left (a one-port with no host): park it at the right end.
    let mut extra = 0.0;
    let pos = pos
        .into_iter()
        .map(|p| {
            p.unwrap_or_else(|| {
                extra += SUB_H;
                Pos {
                    x: col_x(col, Region::E),
                    y: extra,
                }
            })
        })
        .collect();
    Layout { pos, regions, rows }
}

#[derive(Debug, Clone, Copy)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

fn rect_of(p: Pos) -> Rect {
    Rect {
        x0: p.x - BOX_W / 2.0,
        y0: p.y - BOX_H / 2.0,
        x1: p.x + BOX_W / 2.0,
        y1: p.y + BOX_H / 2.0,
    }
}

/// Whether segment a-b passes through the interior of rectangle r (shrunk slightly).
fn hits(a: (f64, f64), b: (f64, f64), r: &Rect) -> bool {
    let (x0, y0, x1, y1) = (r.x0 + 2.0, r.y0 + 2.0, r.x1 - 2.0, r.y1 - 2.0);
    // Liang-Barsky clipping.
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    t0 < t1
}

fn path_hits(path: &[(f64, f64)], boxes: &[Rect], skip: [usize; 2]) -> bool {
    path.windows(2).any(|w| {
        boxes
            .iter()
            .enumerate()
            .any(|(i, r)| !skip.contains(&i) && hits(w[0], w[1], r))
    })
}

/// Where the segment from `a` towards the centre `c` of box `r` enters the box.
fn entry(a: (f64, f64), c: (f64, f64), r: &Rect) -> (f64, f64) {
    let (dx, dy) = (c.0 - a.0, c.1 - a.1);
    let mut t: f64 = 1.0;
    if dx.abs() > 1e-9 {
        let tx = if dx > 0.0 {
            (r.x0 - a.0) / dx
        } else {
            (r.x1 - a.0) / dx
        };
        if tx >= 0.0 {
            let y = a.1 + tx * dy;
            if y >= r.y0 - 1e-6 && y <= r.y1 + 1e-6 {
                t = t.min(tx);
            }
        }
    }
    if dy.abs() > 1e-9 {
        let ty = if dy > 0.0 {
            (r.y0 - a.1) / dy
        } else {
            (r.y1 - a.1) / dy
        };
        if ty >= 0.0 {
            let x = a.0 + ty * dx;
            if x >= r.x0 - 1e-6 && x <= r.x1 + 1e-6 {
                t = t.min(ty);
            }
        }
    }
    (a.0 + t * dx, a.1 + t * dy)
}

fn colour(k: Kind) -> RGBColor {
    match k {
        Kind::Sf | Kind::Se => PALETTE[2],
        Kind::I => PALETTE[0],
        Kind::C => PALETTE[4],
        Kind::R => PALETTE[3],
        Kind::MR => PALETTE[1],
        Kind::TF => RGBColor(110, 110, 110),
        Kind::Zero | Kind::One => BLACK,
        Kind::SwitchedOne => RGBColor(200, 0, 0),
    }
}

/// A routed bond: polyline in layout coordinates, `from`, `to`.
type Route = (Vec<(f64, f64)>, usize, usize);

/// The routed bonds.
fn route(g: &BondGraph, l: &Layout) -> Vec<Route> {
    let boxes: Vec<Rect> = l.pos.iter().map(|&p| rect_of(p)).collect();
    let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in &boxes {
        ymin = ymin.min(r.y0);
        ymax = ymax.max(r.y1);
    }
    let mut out = Vec::new();
    // Fans: a non-roller spine bonded to two or more per-roller elements in the neighbouring
    // column run along a vertical bar in the gap between the columns.
    let mut fan_count: BTreeMap<usize, usize> = BTreeMap::new();
    let is_fan_bond = |a: &Element, b: &Element| {
        region_index(a.region).abs_diff(region_index(b.region)) < 2
            && a.roller.is_none() != b.roller.is_none()
    };
    for b in g.bonds.iter().filter(|b| b.kind == BondKind::Power) {
        let (ea, eb) = (&g.elements[b.from], &g.elements[b.to]);
        if is_fan_bond(ea, eb) && is_spine(ea.kind) && is_spine(eb.kind) {
            let hub = if ea.roller.is_none() { b.from } else { b.to };
            *fan_count.entry(hub).or_default() += 1;
        }
    }
    // Long bonds (two or more regions apart) grouped by their hub (the non-roller end).
    let mut buses: BTreeMap<usize, Vec<(usize, usize)>> = BTreeMap::new();
    for b in g.bonds.iter().filter(|b| b.kind == BondKind::Power) {
        let (ea, eb) = (&g.elements[b.from], &g.elements[b.to]);
        let span = region_index(ea.region).abs_diff(region_index(eb.region));
        if span >= 2 {
            let hub = if ea.roller.is_none() { b.from } else { b.to };
            buses.entry(hub).or_default().push((b.from, b.to));
            continue;
        }
        let (a, c) = (l.pos[b.from], l.pos[b.to]);
        if is_fan_bond(ea, eb) && is_spine(ea.kind) && is_spine(eb.kind) {
            let hub = if ea.roller.is_none() { b.from } else { b.to };
            if fan_count.get(&hub).copied().unwrap_or(0) >= 2 && (a.x - c.x).abs() > 1.0 {
                let xm = 0.5 * (a.x + c.x);
                out.push((
                    vec![(a.x, a.y), (xm, a.y), (xm, c.y), (c.x, c.y)],
                    b.from,
                    b.to,
                ));
                continue;
            }
        }
        let straight = vec![(a.x, a.y), (c.x, c.y)];
        let skip = [b.from, b.to];
        let path = if !path_hits(&straight, &boxes, skip) {
            straight
        } else {
            let mut best = straight.clone();
            for d in [SUB_H / 2.0, -SUB_H / 2.0] {
                let p = vec![(a.x, a.y), (a.x, a.y + d), (c.x, a.y + d), (c.x, c.y)];
                if !path_hits(&p, &boxes, skip) {
                    best = p;
                    break;
                }
            }
            best
        };
        out.push((path, b.from, b.to));
    }
    let (mut top_lanes, mut bottom_lanes) = (0usize, 0usize);
    for (hub, bonds) in buses {
        // Targets to the left are reached from above (top lane), to the right from the side
        // (bottom lane).
        let h0 = l.pos[hub];
        let first = bonds
            .first()
            .map_or(hub, |&(f, t)| if f == hub { t } else { f });
        let top = l.pos[first].x < h0.x;
        let lane_y = if top {
            top_lanes += 1;
            ymin - 18.0 - LANE_STEP * (top_lanes - 1) as f64
        } else {
            bottom_lanes += 1;
            ymax + 18.0 + LANE_STEP * (bottom_lanes - 1) as f64
        };
        let h = l.pos[hub];
        for (from, to) in bonds {
            let other = if from == hub { to } else { from };
            let t = l.pos[other];
            let dir = if t.x > h.x { 1.0 } else { -1.0 };
            let exit_x = h.x + dir * COL_W / 2.0;
            let trunk_x = t.x - dir * COL_W / 2.0;
            let mut path = vec![
                (h.x, h.y),
                (exit_x, h.y),
                (exit_x, lane_y),
                (trunk_x, lane_y),
            ];
            if dir > 0.0 {
                // Enter the target from the side facing the hub.
                path.push((trunk_x, t.y));
                path.push((t.x, t.y));
            } else {
                // Enter from above or below, through the gap between sub-rows.
                let stub = if top {
                    t.y - SUB_H / 2.0
                } else {
                    t.y + SUB_H / 2.0
                };
                path.push((trunk_x, stub));
                path.push((t.x, stub));
                path.push((t.x, t.y));
            }
            if from != hub {
                path.reverse();
            }
            out.push((path, from, to));
        }
    }
    out
}

/// Greek letters for display.
fn pretty(s: &str) -> String {
    s.replace("omega", "ω")
        .replace("2pi", "2π")
        .replace(" - ", " − ")
}

/// SVG of the bond graph.
pub fn svg(g: &BondGraph) -> Result<String> {
    let l = layout(g);
    let routes = route(g, &l);
    let boxes: Vec<Rect> = l.pos.iter().map(|&p| rect_of(p)).collect();
    let (mut xmax, mut ymin, mut ymax) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for r in &boxes {
        xmax = xmax.max(r.x1);
        ymin = ymin.min(r.y0);
        ymax = ymax.max(r.y1);
    }
    for (p, _, _) in &routes {
        for q in p {
            ymin = ymin.min(q.1);
            ymax = ymax.max(q.1);
        }
    }
    let dy = HEADER - ymin + 10.0;
    let width = (xmax + MARGIN_R).ceil() as u32;
    let height = (ymax + dy + 20.0 + LEGEND_H).ceil() as u32;
    let tr = |p: (f64, f64)| ((p.0).round() as i32, (p.1 + dy).round() as i32);
    let svg = render("bond_graph.svg", (width, height), |root| {
        root.draw(&Text::new(
            format!(
                "Bond graph of the model, drawn from its element list: N = {} rollers, n = {} threads per roller and interface, {} elements, {} power bonds",
                g.rollers,
                g.threads,
                g.elements.len(),
                g.bonds.iter().filter(|b| b.kind == BondKind::Power).count()
            ),
            (MARGIN_L as i32, 14),
            ("sans-serif", 20).into_font(),
        ))?;
        // Region bands.
        for (i, (region, x0, x1)) in l.regions.iter().enumerate() {
            let shade = if i % 2 == 0 {
                RGBColor(244, 247, 252)
            } else {
                RGBColor(252, 248, 240)
            };
            root.draw(&Rectangle::new(
                [
                    (*x0 as i32 + 2, 48),
                    (*x1 as i32 - 2, (ymax + dy + 8.0) as i32),
                ],
                shade.filled(),
            ))?;
            root.draw(&Text::new(
                format!("({}) {}", region.letter(), region.title()),
                (((x0 + x1) / 2.0) as i32, 64),
                centred(13),
            ))?;
        }
        // Roller labels.
        for k in 0..l.rows.min(g.rollers) {
            let y = k as f64 * BAND + BAND / 2.0;
            root.draw(&Text::new(
                format!("roller {}", k + 1),
                (40, (y + dy).round() as i32),
                centred(13),
            ))?;
        }
        // Bonds, then boxes on top.
        for (path, _, to) in &routes {
            let pts: Vec<(i32, i32)> = path.iter().map(|&p| tr(p)).collect();
            root.draw(&PathElement::new(pts, BLACK.stroke_width(1)))?;
            // Half-arrow where the last segment enters the target.
            let n = path.len();
            let a = path[n - 2];
            let c = path[n - 1];
            let e = entry(a, c, &boxes[*to]);
            let (ux, uy) = {
                let (dx, dy) = (c.0 - a.0, c.1 - a.1);
                let len = (dx * dx + dy * dy).sqrt().max(1e-9);
                (dx / len, dy / len)
            };
            let back = (e.0 - 10.0 * ux, e.1 - 10.0 * uy);
            let barb = (back.0 - 6.0 * uy, back.1 + 6.0 * ux);
            root.draw(&PathElement::new(
                vec![tr(e), tr(barb)],
                BLACK.stroke_width(1),
            ))?;
        }
        for e in &g.elements {
            let p = l.pos[e.id];
            let r = rect_of(p);
            let c = colour(e.kind);
            let (a, b) = (tr((r.x0, r.y0)), tr((r.x1, r.y1)));
            root.draw(&Rectangle::new([a, b], WHITE.filled()))?;
            let w = if e.kind == Kind::SwitchedOne { 3 } else { 2 };
            root.draw(&Rectangle::new([a, b], c.stroke_width(w)))?;
            if e.kind == Kind::SwitchedOne {
                root.draw(&Rectangle::new(
                    [(a.0 + 4, a.1 + 4), (b.0 - 4, b.1 - 4)],
                    c.stroke_width(1),
                ))?;
            }
            let (cx, cy) = tr((p.x, p.y));
            root.draw(&Text::new(
                format!("{}: {}", e.kind.symbol(), pretty(&e.name)),
                (cx, cy - 8),
                centred(12).color(&c),
            ))?;
            root.draw(&Text::new(e.detail.clone(), (cx, cy + 9), centred(10)))?;
        }
        // Legend.
        let ly = (ymax + dy + 30.0) as i32;
        let items = [
            (Kind::Sf, "Sf / Se: sources (motor speed, axial load)"),
            (Kind::I, "I: inertia"),
            (Kind::C, "C: stiffness (x n: one per thread)"),
            (Kind::R, "R: damper"),
            (
                Kind::MR,
                "MR: friction, modulated by the contact's normal force",
            ),
            (Kind::TF, "TF: transformer (lead, sliding, rolling levers)"),
            (Kind::One, "0 / 1: junctions (common effort / flow)"),
            (
                Kind::SwitchedOne,
                "1s: switched junction, thread branches on in contact",
            ),
        ];
        for (i, (k, text)) in items.iter().enumerate() {
            let x = MARGIN_L as i32 + (i % 4) as i32 * 500;
            let y = ly + (i / 4) as i32 * 30;
            let c = colour(*k);
            root.draw(&Rectangle::new(
                [(x, y - 9), (x + 26, y + 9)],
                c.stroke_width(2),
            ))?;
            root.draw(&Text::new(
                text.to_string(),
                (x + 34, y - 7),
                ("sans-serif", 13).into_font(),
            ))?;
        }
        root.draw(&Text::new(
            "Half-arrows: positive power direction. Signal bonds (normal force to each MR) are in bond_graph_bonds.csv, not drawn. Long bonds run along the top and bottom lanes.",
            (MARGIN_L as i32, ly + 62),
            ("sans-serif", 13).into_font(),
        ))?;
        Ok(())
    })?;
    Ok(svg)
}

/// The bond-graph figure of the study's model.
pub fn figure(study: &Study) -> Result<Figure> {
    Ok(Figure {
        file: "bond_graph.svg".into(),
        svg: svg(&study.bond_graph)?,
    })
}
