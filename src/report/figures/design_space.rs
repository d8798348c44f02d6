//! The optimiser's design space: surrogate stiffness per branch, limits, samples and optima.

use super::*;

/// Display scale and unit of a branch variable (N stay N, metres become µm).
fn variable_display(unit: &str) -> (f64, &'static str) {
    if unit == "m" {
        (1e6, "µm")
    } else {
        (1.0, "N")
    }
}

/// A value of a branch variable in display units, with its unit.
fn variable_text(x: f64, unit: &str) -> String {
    let (scale, u) = variable_display(unit);
    if unit == "m" {
        format!("{:.2} {u}", x * scale)
    } else {
        format!("{:.0} {u}", x * scale)
    }
}

/// A dual (N/m per unit of the limit) in N/µm per display unit of the limit.
fn dual_text(dual: f64, dual_unit: &str) -> String {
    let unit = dual_unit.trim_start_matches("N/m per ");
    let (v, u) = if unit == "m" {
        (dual * 1e-12, "µm")
    } else {
        (dual * 1e-6, unit)
    };
    format!("+{} N/µm per {u} relaxed", tick_sig(v))
}

/// A rectangle in pixels.
#[derive(Debug, Clone, Copy)]
struct Boxed {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Boxed {
    fn contains(&self, p: (f64, f64), pad: f64) -> bool {
        p.0 >= self.x0 - pad && p.0 <= self.x1 + pad && p.1 >= self.y0 - pad && p.1 <= self.y1 + pad
    }

    fn overlaps(&self, o: &Boxed) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

const CURVE: RGBColor = PALETTE[0];
const CEILING: RGBColor = PALETTE[1];
const FLOOR: RGBColor = PALETTE[2];
const SAMPLE: RGBColor = PALETTE[3];
const OPTIMUM: RGBColor = RGBColor(200, 0, 0);
/// Opacity of the infeasible-region shading.
const SHADE: f64 = 0.22;

/// One entry of a hand-drawn legend.
enum Glyph {
    Line(RGBColor, u32),
    Dashed(RGBColor, u32),
    Dot(RGBColor, i32),
    Ring(RGBColor, i32),
    Triangle(RGBColor),
    Box(RGBColor, f64),
    /// No glyph, text indented as the entries' text (a continuation line).
    Blank,
    /// No glyph, text from the left edge (a heading).
    None,
}

/// Draws `entries` (glyph, text) down the side area from its top; returns the next y.
fn side_legend(
    area: &Area,
    entries: &[(Glyph, String)],
    y0: i32,
) -> std::result::Result<i32, Box<dyn std::error::Error>> {
    let style = TextStyle::from((FONT, 14).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let mut y = y0;
    for (g, text) in entries {
        let (gx, tx) = (10, if matches!(g, Glyph::None) { 10 } else { 44 });
        match *g {
            Glyph::Line(c, w) => area.draw(&PathElement::new(
                vec![(gx, y), (gx + 26, y)],
                c.stroke_width(w),
            ))?,
            Glyph::Dashed(c, w) => {
                for k in 0..3 {
                    let a = gx + 10 * k;
                    area.draw(&PathElement::new(
                        vec![(a, y), (a + 6, y)],
                        c.stroke_width(w),
                    ))?;
                }
            }
            Glyph::Dot(c, r) => area.draw(&Circle::new((gx + 13, y), r, c.filled()))?,
            Glyph::Ring(c, r) => area.draw(&Circle::new((gx + 13, y), r, c.stroke_width(2)))?,
            Glyph::Triangle(c) => area.draw(&TriangleMarker::new((gx + 13, y), 6, c.filled()))?,
            Glyph::Box(c, alpha) => area.draw(&Rectangle::new(
                [(gx, y - 7), (gx + 26, y + 7)],
                c.mix(alpha).filled(),
            ))?,
            Glyph::Blank | Glyph::None => {}
        }
        area.draw(&Text::new(text.clone(), (tx, y), style.clone()))?;
        y += 21;
    }
    Ok(y)
}

/// The optimiser's design space: per branch, the surrogate stiffness along the branch variable,
/// the nonlinear model at the fit samples, the verified neighbours and the optimum, every limit
/// as a vertical line (ceilings and floors, the active one solid) with the infeasible region
/// shaded, and the optimum labelled with its active limits. `None` when the optimiser found no
/// design.
pub fn design_space(study: &Study) -> Result<Option<Figure>> {
    let Some(space) = &study.design_space else {
        return Ok(None);
    };
    let load = study.optimum.as_ref().ok().map(|o| &o.limits);
    let kd = |k: f64| k * 1e-6;
    // One stiffness range for both panels, so that the branches compare at a glance: every
    // nonlinear point, the optima and the surrogate where it is fitted or feasible.
    let ys: Vec<f64> = space
        .branches
        .iter()
        .flat_map(|b| {
            b.curve
                .iter()
                .filter(|c| c.fitted || c.feasible)
                .map(|c| c.k_surrogate)
                .chain(
                    b.fit_samples
                        .iter()
                        .flat_map(|p| [p.k_nonlinear, p.k_surrogate]),
                )
                .chain(b.neighbours.iter().map(|p| p.k_nonlinear))
                .chain(
                    b.optimum
                        .iter()
                        .flat_map(|o| o.k_nonlinear.into_iter().chain([o.k_surrogate])),
                )
                .collect::<Vec<_>>()
        })
        .map(kd)
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let span = hi - lo;
    let yr = ((lo - 0.10 * span).max(0.0), hi + 0.16 * span);
    let svg =
        render("design_space.svg", (1300, 1180), |root| {
            let rows = root.split_evenly((2, 1));
            for (area, b) in rows.iter().zip(&space.branches) {
                let (scale, unit) = variable_display(b.unit);
                let xr = (b.range.0 * scale, b.range.1 * scale);
                let (plot, side) = area.split_horizontally(900);
                let status = if b.chosen {
                    "the chosen design".to_string()
                } else if !b.solved {
                    "not solved (design_limits.branch)".to_string()
                } else if b.optimum.is_none() {
                    format!("infeasible: {} conflict", b.conflict.join(" and "))
                } else {
                    "the other branch".to_string()
                };
                let title = match b.branch {
                    crate::optimise::Branch::Preloaded => {
                        format!("Preloaded branch (b = 0), {status}")
                    }
                    crate::optimise::Branch::Clearance => {
                        format!("Clearance branch (P = 0), {status}")
                    }
                };
                let x_desc = match b.branch {
                    crate::optimise::Branch::Preloaded => format!("preload P ({unit})"),
                    crate::optimise::Branch::Clearance => {
                        format!("clearance per flank b ({unit})")
                    }
                };
                let y_desc = match load {
                    Some(l) => format!(
                        "band-mean k, {}-{} Hz (N/µm)",
                        tick(l.band_low),
                        tick(l.band_high)
                    ),
                    None => "band-mean dynamic stiffness (N/µm)".to_string(),
                };
                let mut chart = ChartBuilder::on(&plot)
                    .caption(&title, (FONT, 20))
                    .margin(12)
                    .margin_right(20)
                    .x_label_area_size(48)
                    .y_label_area_size(84)
                    .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
                let fmt = |v: &f64| tick(*v);
                chart
                    .configure_mesh()
                    .x_desc(x_desc)
                    .y_desc(y_desc)
                    .x_label_formatter(&fmt)
                    .y_label_formatter(&fmt)
                    .x_labels(10)
                    .y_labels(8)
                    .label_style((FONT, 14))
                    .axis_desc_style((FONT, 16))
                    .max_light_lines(1)
                    .light_line_style(RGBColor(238, 238, 238))
                    .bold_line_style(RGBColor(218, 218, 218))
                    .draw()?;
                // Infeasible region: everything outside the interval the limits leave.
                let mut shade: Vec<(f64, f64)> = Vec::new();
                match b.feasible {
                    Some((a, c)) => {
                        if a * scale > xr.0 {
                            shade.push((xr.0, a * scale));
                        }
                        if c * scale < xr.1 {
                            shade.push((c * scale, xr.1));
                        }
                    }
                    None => shade.push(xr),
                }
                chart.draw_series(shade.iter().map(|&(a, c)| {
                    Rectangle::new([(a, yr.0), (c, yr.1)], GREY.mix(SHADE).filled())
                }))?;
                // The surrogate, solid where fitted, dashed where extrapolated.
                let curve: Vec<(f64, f64)> = b
                    .curve
                    .iter()
                    .map(|c| (c.x * scale, kd(c.k_surrogate)))
                    .collect();
                let mut run: Vec<(f64, f64)> = Vec::new();
                let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
                for (i, c) in b.curve.iter().enumerate() {
                    if i > 0 && c.fitted != b.curve[i - 1].fitted {
                        let last = run.last().copied();
                        runs.push((b.curve[i - 1].fitted, std::mem::take(&mut run)));
                        run.extend(last);
                    }
                    run.push(curve[i]);
                }
                if let Some(c) = b.curve.last() {
                    runs.push((c.fitted, run));
                }
                for (fitted, pts) in &runs {
                    for seg in clip_y(pts, yr.0, yr.1) {
                        if *fitted {
                            chart.draw_series(LineSeries::new(seg, CURVE.stroke_width(2)))?;
                        } else {
                            chart.draw_series(DashedLineSeries::new(
                                seg,
                                7,
                                5,
                                CURVE.stroke_width(2),
                            ))?;
                        }
                    }
                }
                // Limits: vertical lines, ceilings and floors in their colours, the active one solid.
                let (px0, py0) = chart.plotting_area().get_pixel_range();
                let coord = chart.as_coord_spec().clone();
                let px = |p: (f64, f64)| {
                    let (a, b) = coord.translate(&p);
                    (a as f64, b as f64)
                };
                let mut lines: Vec<(f64, String, RGBColor)> = Vec::new();
                for l in &b.limits {
                    let Some(v) = l.value() else { continue };
                    let x = v * scale;
                    if x < xr.0 || x > xr.1 {
                        continue;
                    }
                    let upper = matches!(l.bound, crate::optimise::conic::Bound::Upper(_));
                    let c = if upper { CEILING } else { FLOOR };
                    let line = vec![(x, yr.0), (x, yr.1)];
                    if l.active {
                        chart.draw_series(LineSeries::new(line, c.stroke_width(3)))?;
                    } else {
                        chart.draw_series(DashedLineSeries::new(line, 6, 5, c.stroke_width(2)))?;
                    }
                    let rel = if upper { "≤" } else { "≥" };
                    let text = format!(
                        "{}: {} {rel} {}",
                        l.name,
                        b.variable,
                        variable_text(v, b.unit)
                    );
                    lines.push((x, text, c));
                }
                // Everything a label must not cover: the curve (densified), the markers and the
                // limit lines (weighted less: text may cross a line, not a curve or a point).
                let mut obstacles: Vec<((f64, f64), f64)> = Vec::new();
                let clipped: Vec<(f64, f64)> = clip_y(&curve, yr.0, yr.1)
                    .into_iter()
                    .flat_map(|seg| {
                        let p: Vec<(f64, f64)> = seg.iter().map(|&q| px(q)).collect();
                        let mut out = Vec::new();
                        for w in p.windows(2) {
                            let d = ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt();
                            let k = (d / 3.0).ceil().max(1.0) as usize;
                            for j in 0..k {
                                let t = j as f64 / k as f64;
                                out.push((
                                    w[0].0 + t * (w[1].0 - w[0].0),
                                    w[0].1 + t * (w[1].1 - w[0].1),
                                ));
                            }
                        }
                        out.extend(p.last().copied());
                        out
                    })
                    .collect();
                obstacles.extend(clipped.iter().map(|&p| (p, 1.0)));
                for p in b.fit_samples.iter().chain(&b.neighbours) {
                    obstacles.push((px((p.x * scale, kd(p.k_nonlinear))), 3.0));
                }
                if let Some(o) = &b.optimum {
                    let c = px((o.x * scale, kd(o.k_surrogate)));
                    for j in 0..16 {
                        let a = j as f64 * std::f64::consts::PI / 8.0;
                        obstacles.push(((c.0 + 11.0 * a.cos(), c.1 + 11.0 * a.sin()), 3.0));
                    }
                    if let Some(k) = o.k_nonlinear {
                        obstacles.push((px((o.x * scale, kd(k))), 3.0));
                    }
                }
                let line_px: Vec<f64> = lines.iter().map(|l| px((l.0, yr.0)).0).collect();
                let (top, bottom) = (py0.start as f64, py0.end as f64);
                let (left_edge, right_edge) = (px0.start as f64, px0.end as f64);
                let cost = |r: &Boxed, boxes: &[Boxed]| -> f64 {
                    let mut c: f64 = obstacles
                        .iter()
                        .filter(|(p, _)| r.contains(*p, 2.0))
                        .map(|(_, w)| w)
                        .sum();
                    c += line_px
                        .iter()
                        .filter(|&&x| x > r.x0 - 1.0 && x < r.x1 + 1.0)
                        .count() as f64
                        * 0.5;
                    c += boxes.iter().filter(|o| o.overlaps(r)).count() as f64 * 1000.0;
                    if r.x0 < left_edge || r.x1 > right_edge || r.y0 < top || r.y1 > bottom {
                        c += 500.0;
                    }
                    c
                };
                let mut boxes: Vec<Boxed> = Vec::new();
                // The optimum's label first (it matters most): the first free place around the
                // optimum, nearest first.
                let osize = 15u32;
                let opt_label = b.optimum.as_ref().map(|o| {
                    let at = (o.x * scale, kd(o.k_surrogate));
                    let line1 = format!(
                        "optimum {} = {}, k = {:.1} N/µm{}",
                        b.variable,
                        variable_text(o.x, b.unit),
                        kd(o.k_surrogate),
                        o.k_nonlinear
                            .map_or(String::new(), |k| format!(" (nonlinear {:.1})", kd(k)))
                    );
                    let line2 = format!(
                        "active: {}",
                        if o.active.is_empty() {
                            "none".to_string()
                        } else {
                            o.active.join(", ")
                        }
                    );
                    let w = text_width(&line1, osize).max(text_width(&line2, osize));
                    let h = 2.0 * 1.25 * osize as f64 / 1.24;
                    let c = px(at);
                    let mut best: Option<(f64, Boxed, bool, bool)> = None;
                    let offsets = [
                        -16.0 - h,
                        16.0,
                        -60.0 - h,
                        60.0,
                        -110.0 - h,
                        110.0,
                        -170.0 - h,
                        170.0,
                    ];
                    for (n, dy) in offsets.into_iter().enumerate() {
                        for left in [false, true] {
                            let x0 = if left { c.0 - 16.0 - w } else { c.0 + 16.0 };
                            let r = Boxed {
                                x0,
                                x1: x0 + w,
                                y0: c.1 + dy,
                                y1: c.1 + dy + h,
                            };
                            let k = cost(&r, &[]) + 0.01 * n as f64;
                            if best.as_ref().is_none_or(|b| k < b.0) {
                                best = Some((k, r, left, dy < 0.0));
                            }
                        }
                    }
                    let (_, r, left, above) = best.expect("candidates");
                    (r, left, above, line1, line2, c, h)
                });
                if let Some(l) = &opt_label {
                    boxes.push(l.0);
                }
                // Names along the lines (reading upwards), right of the line or, when that would
                // touch another label, left of it; at whichever end of the line leaves the label
                // clear of the curve, the points and the other labels.
                let size = 13u32;
                let thick = 1.2 * size as f64 / 1.24;
                let mut placed: Vec<(Boxed, bool, String, RGBColor)> = Vec::new();
                for (i, (_, text, c)) in lines.iter().enumerate() {
                    let x = line_px[i];
                    let w = text_width(text, size);
                    let mut best: Option<(f64, Boxed, bool)> = None;
                    for right in [true, false] {
                        let (x0, x1) = if right {
                            (x + 3.0, x + 3.0 + thick)
                        } else {
                            (x - 3.0 - thick, x - 3.0)
                        };
                        for at_bottom in [true, false] {
                            let r = if at_bottom {
                                Boxed {
                                    x0,
                                    x1,
                                    y0: bottom - 8.0 - w,
                                    y1: bottom - 8.0,
                                }
                            } else {
                                Boxed {
                                    x0,
                                    x1,
                                    y0: top + 8.0,
                                    y1: top + 8.0 + w,
                                }
                            };
                            let k = cost(&r, &boxes) + if right { 0.0 } else { 0.1 };
                            if best.as_ref().is_none_or(|b| k < b.0) {
                                best = Some((k, r, at_bottom));
                            }
                        }
                    }
                    let (_, r, at_bottom) = best.expect("four candidates");
                    boxes.push(r);
                    placed.push((r, at_bottom, text.clone(), *c));
                }
                for (r, at_bottom, text, c) in &placed {
                    let (h, y) = if *at_bottom {
                        (HPos::Left, r.y1)
                    } else {
                        (HPos::Right, r.y0)
                    };
                    let style = TextStyle::from((FONT, size).into_font())
                        .transform(FontTransform::Rotate270)
                        .color(c)
                        .pos(Pos::new(h, VPos::Top));
                    root.draw(&Text::new(text.clone(), (r.x0 as i32, y as i32), style))?;
                }
                // The nonlinear model: fit samples, verified neighbours, the optimum.
                chart.draw_series(b.fit_samples.iter().map(|p| {
                    TriangleMarker::new((p.x * scale, kd(p.k_nonlinear)), 7, SAMPLE.filled())
                }))?;
                chart.draw_series(b.neighbours.iter().map(|p| {
                    Circle::new((p.x * scale, kd(p.k_nonlinear)), 3, PALETTE[6].filled())
                }))?;
                if let Some(o) = &b.optimum {
                    let at = (o.x * scale, kd(o.k_surrogate));
                    chart.draw_series(std::iter::once(Circle::new(
                        at,
                        10,
                        OPTIMUM.stroke_width(3),
                    )))?;
                    if let Some(k) = o.k_nonlinear {
                        chart.draw_series(std::iter::once(Circle::new(
                            (at.0, kd(k)),
                            4,
                            OPTIMUM.filled(),
                        )))?;
                    }
                }
                if let Some((r, left, above, line1, line2, c, h)) = opt_label {
                    let style = TextStyle::from((FONT, osize).into_font())
                        .color(&OPTIMUM)
                        .pos(Pos::new(
                            if left { HPos::Right } else { HPos::Left },
                            VPos::Top,
                        ));
                    let tx = if left { r.x1 } else { r.x0 };
                    // A light backing keeps the text legible where it has to cross a limit line.
                    root.draw(&Rectangle::new(
                        [
                            ((r.x0 - 3.0) as i32, (r.y0 - 2.0) as i32),
                            ((r.x1 + 3.0) as i32, (r.y1 + 2.0) as i32),
                        ],
                        WHITE.mix(0.85).filled(),
                    ))?;
                    root.draw(&Rectangle::new(
                        [
                            ((r.x0 - 3.0) as i32, (r.y0 - 2.0) as i32),
                            ((r.x1 + 3.0) as i32, (r.y1 + 2.0) as i32),
                        ],
                        OPTIMUM.mix(0.5).stroke_width(1),
                    ))?;
                    root.draw(&Text::new(line1, (tx as i32, r.y0 as i32), style.clone()))?;
                    root.draw(&Text::new(
                        line2,
                        (tx as i32, (r.y0 + 0.5 * h) as i32),
                        style,
                    ))?;
                    // Leader from the ring to the text's near corner.
                    let corner = (tx, if above { r.y1 } else { r.y0 });
                    let (dx, dy) = (corner.0 - c.0, corner.1 - c.1);
                    let d = (dx * dx + dy * dy).sqrt().max(1.0);
                    root.draw(&PathElement::new(
                        vec![
                            ((c.0 + 11.0 * dx / d) as i32, (c.1 + 11.0 * dy / d) as i32),
                            (corner.0 as i32, corner.1 as i32),
                        ],
                        OPTIMUM.stroke_width(1),
                    ))?;
                }
                // The legend and the limits beside the chart.
                let v = b.variable;
                let mut entries: Vec<(Glyph, String)> = vec![
                    (Glyph::Line(CURVE, 2), "surrogate (fitted range)".into()),
                    (Glyph::Dashed(CURVE, 2), "surrogate, extrapolated".into()),
                    (
                        Glyph::Triangle(SAMPLE),
                        format!("nonlinear model: {} fit samples", b.fit_samples.len()),
                    ),
                ];
                if !b.neighbours.is_empty() {
                    entries.push((
                        Glyph::Dot(PALETTE[6], 3),
                        format!(
                            "nonlinear model: {} verified neighbours",
                            b.neighbours.len()
                        ),
                    ));
                }
                if let Some(o) = &b.optimum {
                    entries.push((Glyph::Ring(OPTIMUM, 8), "optimum, surrogate".into()));
                    if o.k_nonlinear.is_some() {
                        entries.push((Glyph::Dot(OPTIMUM, 4), "optimum, nonlinear model".into()));
                    }
                }
                entries.push((
                    Glyph::Box(GREY, SHADE),
                    "infeasible (outside the limits)".into(),
                ));
                entries.push((
                    Glyph::Dashed(CEILING, 2),
                    format!("ceiling on {v} (upper bound)"),
                ));
                entries.push((
                    Glyph::Dashed(FLOOR, 2),
                    format!("floor on {v} (lower bound)"),
                ));
                entries.push((Glyph::Line(GREY, 3), "solid: an active limit".into()));
                entries.push((Glyph::None, String::new()));
                entries.push((Glyph::None, "Limits of the branch:".into()));
                for l in &b.limits {
                    let (g, what) = match l.bound {
                        crate::optimise::conic::Bound::Upper(x) => (
                            Glyph::Dashed(CEILING, 2),
                            format!("{v} ≤ {}", variable_text(x, b.unit)),
                        ),
                        crate::optimise::conic::Bound::Lower(x) => (
                            Glyph::Dashed(FLOOR, 2),
                            format!("{v} ≥ {}", variable_text(x, b.unit)),
                        ),
                        crate::optimise::conic::Bound::Fixed { satisfied } => (
                            Glyph::Blank,
                            format!(
                                "independent of {v}, {}",
                                if satisfied { "satisfied" } else { "violated" }
                            ),
                        ),
                    };
                    let g = match (g, l.active) {
                        (Glyph::Dashed(c, _), true) => Glyph::Line(c, 3),
                        (g, _) => g,
                    };
                    entries.push((g, format!("{}: {what}", l.name)));
                    if l.active && l.dual > 0.0 {
                        entries.push((
                            Glyph::Blank,
                            format!("active, {}", dual_text(l.dual, &l.dual_unit)),
                        ));
                    }
                }
                side_legend(&side, &entries, 52)?;
            }
            Ok(())
        })?;
    Ok(Some(Figure {
        file: "design_space.svg".into(),
        svg,
    }))
}
