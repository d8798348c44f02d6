//! SVG figures made with plotters from the result structs of [`crate::review`]. Plotting only:
//! unit conversions for display, ranges, decimation of long traces for drawing; no physics.
//!
//! This file holds the plotting plumbing (series, axes, panels, rendering); each figure family
//! has a file of its own, listed once in [`all`].

mod bode;
mod bond_graph;
mod design_space;
mod errors;
mod friction;
mod load_sharing;
mod modes;
mod robust;
mod step;
mod stiffness;
mod thread_network;
mod tornado;

use crate::error::{Error, Result};
use crate::review::Study;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type DrawResult = std::result::Result<(), Box<dyn std::error::Error>>;

/// Series colours (colour-blind safe, Okabe-Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];
const GREY: RGBColor = RGBColor(110, 110, 110);
const FONT: &str = "sans-serif";

/// How a series is drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum Style {
    /// Solid line.
    Line,
    /// Thick solid line.
    Thick,
    /// Dashed line.
    Dashed,
    /// Filled circles.
    Points,
    /// Line with filled circles.
    LinePoints,
    /// Large hollow circles (flags, for example the cycle limit).
    Rings,
    /// Filled triangles (reference data such as the paper's).
    Triangles,
    /// Hollow triangles pointing down.
    DownTriangles,
    /// Crosses (x), for example folds.
    Crosses,
    /// Hollow squares, for example where a branch stopped.
    Squares,
    /// Dotted line.
    Dotted,
    /// A filled band: the points go along the lower edge, `upper` along the upper edge.
    Band(Vec<(f64, f64)>),
}

/// One series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text; empty for no legend entry.
    pub label: String,
    /// Points in display units.
    pub pts: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Style.
    pub style: Style,
}

impl Series {
    /// A series.
    pub fn new(
        label: impl Into<String>,
        pts: Vec<(f64, f64)>,
        color: RGBColor,
        style: Style,
    ) -> Self {
        Series {
            label: label.into(),
            pts,
            color,
            style,
        }
    }
}

/// One axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Logarithmic.
    pub log: bool,
    /// Fixed range, or automatic from the data.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// Linear, automatic range.
    pub const LIN: Axis = Axis {
        log: false,
        range: None,
    };
    /// Logarithmic, automatic range.
    pub const LOG: Axis = Axis {
        log: true,
        range: None,
    };

    /// Linear with a fixed range.
    pub fn lin(lo: f64, hi: f64) -> Axis {
        Axis {
            log: false,
            range: Some((lo, hi)),
        }
    }

    /// Logarithmic with a fixed range.
    pub fn log(lo: f64, hi: f64) -> Axis {
        Axis {
            log: true,
            range: Some((lo, hi)),
        }
    }
}

/// Legend placement.
pub type Legend = SeriesLabelPosition;

/// One chart.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// X axis.
    pub x: Axis,
    /// Y axis.
    pub y: Axis,
    /// Series.
    pub series: Vec<Series>,
    /// Legend position.
    pub legend: Legend,
}

impl Panel {
    /// A panel with automatic linear axes and the legend upper right.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x: Axis::LIN,
            y: Axis::LIN,
            series: Vec::new(),
            legend: Legend::UpperRight,
        }
    }

    /// The same panel with the given axes and legend position.
    pub fn with(mut self, x: Axis, y: Axis, legend: Legend) -> Self {
        self.x = x;
        self.y = y;
        self.legend = legend;
        self
    }

    /// The panel with its legend in the corner that holds the fewest data points (a quarter
    /// of the plotted range each way, on the axes' own scales), so that the legend hides as
    /// little as it can (issue 26: on a heavy carriage's screw the low-frequency points sat
    /// behind a fixed lower-left legend).
    pub fn legend_where_empty(mut self) -> Self {
        let scale = |v: f64, log: bool| if log { v.log10() } else { v };
        let pts: Vec<(f64, f64)> = self
            .all_points()
            .filter(|(x, y)| {
                x.is_finite()
                    && y.is_finite()
                    && (!self.x.log || *x > 0.0)
                    && (!self.y.log || *y > 0.0)
            })
            .map(|(x, y)| (scale(x, self.x.log), scale(y, self.y.log)))
            .collect();
        if pts.is_empty() {
            return self;
        }
        let range = |f: fn(&(f64, f64)) -> f64| {
            let lo = pts.iter().map(f).fold(f64::INFINITY, f64::min);
            let hi = pts.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
            (lo, (hi - lo).max(1e-12))
        };
        let ((x0, dx), (y0, dy)) = (range(|p| p.0), range(|p| p.1));
        let corners = [
            (Legend::UpperLeft, false, true),
            (Legend::UpperRight, true, true),
            (Legend::LowerLeft, false, false),
            (Legend::LowerRight, true, false),
        ];
        let count = |right: bool, upper: bool| {
            pts.iter()
                .filter(|(x, y)| {
                    let u = (x - x0) / dx;
                    let v = (y - y0) / dy;
                    (if right { u > 0.5 } else { u < 0.5 })
                        && (if upper { v > 0.5 } else { v < 0.5 })
                })
                .count()
        };
        if let Some((pos, _, _)) = corners
            .iter()
            .min_by_key(|(_, r, u)| count(*r, *u))
            .cloned()
        {
            self.legend = pos;
        }
        self
    }

    fn all_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.series.iter().flat_map(|s| {
            let band: &[(f64, f64)] = match &s.style {
                Style::Band(u) => u,
                _ => &[],
            };
            s.pts.iter().chain(band.iter()).copied()
        })
    }
}

/// Tick label of a value: plain for moderate magnitudes, otherwise scientific.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        return "0".into();
    }
    if (1e-3..1e6).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        return if s == "-0" { "0".into() } else { s };
    }
    let e = a.log10().floor() as i32;
    let m = v / 10f64.powi(e);
    if (m.abs() - 1.0).abs() < 1e-6 {
        format!("{}1e{e}", if v < 0.0 { "-" } else { "" })
    } else {
        format!("{m:.1}e{e}")
    }
}

/// Label count for an axis and whether only 1-2-5 mantissas are labelled: a log axis over fewer
/// than three decades asks plotters for every integer multiple and labels 1, 2 and 5 of each
/// decade; wider log axes label the decades.
fn log_labels(log: bool, r: (f64, f64)) -> (usize, bool) {
    if !log {
        return (8, false);
    }
    let decades = (r.1 / r.0).log10().abs();
    if decades < 3.0 {
        (10 * (decades.floor() as usize).max(1) + 1, true)
    } else {
        (8, false)
    }
}

fn is_125(v: f64) -> bool {
    if v <= 0.0 {
        return false;
    }
    let m = v / 10f64.powf(v.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|t| (m - t).abs() < 1e-6 * t)
}

fn data_range(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals {
        if v.is_finite() && (!log || v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let pad = ((b - a) * 0.05).max(0.08);
        // Start at or below a power of ten: plotters puts log ticks from there up.
        let decade = 10f64.powf(a.floor());
        (10f64.powf(a - pad).min(0.999 * decade), 10f64.powf(b + pad))
    } else {
        let span = hi - lo;
        let pad = if span > 0.0 {
            0.06 * span
        } else {
            0.05 * lo.abs().max(1e-12)
        };
        (lo - pad, hi + pad)
    }
}

fn range_of(axis: Axis, vals: impl Iterator<Item = f64>) -> (f64, f64) {
    axis.range.unwrap_or_else(|| data_range(vals, axis.log))
}

/// Min-max decimation of a trace for drawing: the x range (log x when `log`) is cut into
/// `max_points / 2` buckets and each keeps its lowest and highest point, so the envelope stays.
pub fn decimate(pts: &[(f64, f64)], max_points: usize, log: bool) -> Vec<(f64, f64)> {
    if pts.len() <= max_points || max_points < 4 {
        return pts.to_vec();
    }
    let key = |x: f64| if log { x.max(1e-300).ln() } else { x };
    let (k0, k1) = (key(pts[0].0), key(pts[pts.len() - 1].0));
    let buckets = max_points / 2;
    let span = (k1 - k0).max(1e-300);
    let bucket = |x: f64| (((key(x) - k0) / span * buckets as f64) as usize).min(buckets - 1);
    let mut out = Vec::with_capacity(max_points + 2);
    let mut i = 0;
    while i < pts.len() {
        let b = bucket(pts[i].0);
        let mut j = i;
        let (mut imin, mut imax) = (i, i);
        while j < pts.len() && bucket(pts[j].0) == b {
            if pts[j].1 < pts[imin].1 {
                imin = j;
            }
            if pts[j].1 > pts[imax].1 {
                imax = j;
            }
            j += 1;
        }
        let (a, c) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push(pts[a]);
        if c != a {
            out.push(pts[c]);
        }
        i = j.max(i + 1);
    }
    if out.last() != pts.last() {
        out.push(pts[pts.len() - 1]);
    }
    out
}

/// Phase unwrapped for display (jumps of more than pi removed).
pub fn unwrap(phase: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(phase.len());
    let mut offset = 0.0;
    for (i, &p) in phase.iter().enumerate() {
        if i > 0 {
            let d = p + offset - out[i - 1];
            if d > std::f64::consts::PI {
                offset -= 2.0 * std::f64::consts::PI;
            } else if d < -std::f64::consts::PI {
                offset += 2.0 * std::f64::consts::PI;
            }
        }
        out.push(p + offset);
    }
    out
}

/// Keeps the points with x in [lo, hi].
pub fn window(pts: &[(f64, f64)], lo: f64, hi: f64) -> Vec<(f64, f64)> {
    pts.iter()
        .copied()
        .filter(|p| p.0 >= lo && p.0 <= hi)
        .collect()
}

fn draw_series<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>,
    s: &Series,
    x_rng: (f64, f64),
    y_rng: (f64, f64),
) -> DrawResult
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let c = s.color;
    let inside = |p: &(f64, f64)| {
        p.0.is_finite()
            && p.1.is_finite()
            && p.0 >= x_rng.0.min(x_rng.1)
            && p.0 <= x_rng.0.max(x_rng.1)
            && p.1 >= y_rng.0.min(y_rng.1)
            && p.1 <= y_rng.0.max(y_rng.1)
    };
    let pts: Vec<(f64, f64)> = s.pts.iter().copied().filter(inside).collect();
    let label = s.label.clone();
    match &s.style {
        Style::Line | Style::Thick => {
            let w = if s.style == Style::Thick { 3 } else { 2 };
            let a = chart.draw_series(LineSeries::new(pts, c.stroke_width(w)))?;
            if !label.is_empty() {
                a.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(w))
                });
            }
        }
        Style::Dashed => {
            let a = chart.draw_series(DashedLineSeries::new(pts, 7, 5, c.stroke_width(2)))?;
            if !label.is_empty() {
                a.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (8, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(13, 0), (21, 0)], c.stroke_width(2))
                });
            }
        }
        Style::Points => {
            let a = chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
            if !label.is_empty() {
                a.label(label)
                    .legend(move |(x, y)| Circle::new((x + 11, y), 3, c.filled()));
            }
        }
        Style::LinePoints => {
            chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?;
            let a = chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
            if !label.is_empty() {
                a.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (22, 0)], c.stroke_width(2))
                        + Circle::new((11, 0), 3, c.filled())
                });
            }
        }
        Style::Rings => {
            let a = chart.draw_series(pts.iter().map(|&p| Circle::new(p, 7, c.stroke_width(2))))?;
            if !label.is_empty() {
                a.label(label)
                    .legend(move |(x, y)| Circle::new((x + 11, y), 6, c.stroke_width(2)));
            }
        }
        Style::Triangles => {
            let a =
                chart.draw_series(pts.iter().map(|&p| TriangleMarker::new(p, 7, c.filled())))?;
            if !label.is_empty() {
                a.label(label)
                    .legend(move |(x, y)| TriangleMarker::new((x + 11, y), 7, c.filled()));
            }
        }
        Style::DownTriangles => {
            let shape = move |p: (f64, f64)| {
                EmptyElement::at(p)
                    + PathElement::new(vec![(-6, -4), (6, -4), (0, 6), (-6, -4)], c.stroke_width(2))
            };
            let a = chart.draw_series(pts.iter().map(|&p| shape(p)))?;
            if !label.is_empty() {
                a.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x + 11, y))
                        + PathElement::new(
                            vec![(-6, -4), (6, -4), (0, 6), (-6, -4)],
                            c.stroke_width(2),
                        )
                });
            }
        }
        Style::Crosses => {
            let a = chart.draw_series(pts.iter().map(|&p| Cross::new(p, 6, c.stroke_width(3))))?;
            if !label.is_empty() {
                a.label(label)
                    .legend(move |(x, y)| Cross::new((x + 11, y), 6, c.stroke_width(3)));
            }
        }
        Style::Squares => {
            let sq = move |p: (f64, f64)| {
                EmptyElement::at(p) + Rectangle::new([(-6, -6), (6, 6)], c.stroke_width(2))
            };
            let a = chart.draw_series(pts.iter().map(|&p| sq(p)))?;
            if !label.is_empty() {
                a.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x + 11, y))
                        + Rectangle::new([(-6, -6), (6, 6)], c.stroke_width(2))
                });
            }
        }
        Style::Dotted => {
            let a = chart.draw_series(DashedLineSeries::new(pts, 2, 4, c.stroke_width(2)))?;
            if !label.is_empty() {
                a.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (2, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(6, 0), (8, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(12, 0), (14, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(18, 0), (20, 0)], c.stroke_width(2))
                });
            }
        }
        Style::Band(upper) => {
            let mut poly: Vec<(f64, f64)> = s.pts.clone();
            poly.extend(upper.iter().rev().copied());
            let a = chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.22).filled())))?;
            if !label.is_empty() {
                a.label(label).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 22, y + 6)], c.mix(0.3).filled())
                });
            }
        }
    }
    Ok(())
}

fn draw_with<XS, YS>(
    area: &Area,
    p: &Panel,
    xs: XS,
    ys: YS,
    xr: (f64, f64),
    yr: (f64, f64),
) -> DrawResult
where
    XS: AsRangedCoord<Value = f64>,
    YS: AsRangedCoord<Value = f64>,
    XS::CoordDescType: ValueFormatter<f64>,
    YS::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 20))
        .margin(12)
        .margin_right(24)
        .x_label_area_size(48)
        .y_label_area_size(84)
        .build_cartesian_2d(xs, ys)?;
    let (nx, x125) = log_labels(p.x.log, xr);
    let (ny, y125) = log_labels(p.y.log, yr);
    let fx = move |v: &f64| {
        if x125 && !is_125(*v) {
            String::new()
        } else {
            tick(*v)
        }
    };
    let fy = move |v: &f64| {
        if y125 && !is_125(*v) {
            String::new()
        } else {
            tick(*v)
        }
    };
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_labels(nx)
        .y_labels(ny)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .max_light_lines(if p.x.log || p.y.log { 0 } else { 4 })
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(218, 218, 218))
        .draw()?;
    for s in &p.series {
        draw_series(&mut chart, s, xr, yr)?;
    }
    if p.series.iter().any(|s| !s.label.is_empty()) {
        legend_box(
            chart
                .configure_series_labels()
                .position(p.legend.clone())
                .legend_area_size(28),
        )
        .draw()?;
    }
    Ok(())
}

/// The report's legend box: margin, font, translucent background and grey border.
pub fn legend_box<'s, 'a, 'b, DB, CT>(
    s: &'s mut plotters::chart::SeriesLabelStyle<'a, 'b, DB, CT>,
) -> &'s mut plotters::chart::SeriesLabelStyle<'a, 'b, DB, CT>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    s.margin(10)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.88))
        .border_style(GREY)
}

/// Draws `p` into `area`.
pub fn draw_panel(area: &Area, p: &Panel) -> DrawResult {
    let xr = range_of(p.x, p.all_points().map(|q| q.0));
    let yr = range_of(
        p.y,
        p.all_points()
            .filter(|q| q.0 >= xr.0 && q.0 <= xr.1)
            .map(|q| q.1),
    );
    match (p.x.log, p.y.log) {
        (false, false) => draw_with(area, p, xr.0..xr.1, yr.0..yr.1, xr, yr),
        (true, false) => draw_with(area, p, (xr.0..xr.1).log_scale(), yr.0..yr.1, xr, yr),
        (false, true) => draw_with(area, p, xr.0..xr.1, (yr.0..yr.1).log_scale(), xr, yr),
        (true, true) => draw_with(
            area,
            p,
            (xr.0..xr.1).log_scale(),
            (yr.0..yr.1).log_scale(),
            xr,
            yr,
        ),
    }
}

fn fig_err(name: &str, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: name.to_string(),
        reason: format!("drawing failed: {e}"),
    }
}

/// Renders an SVG of `size` with `draw`.
pub fn render(
    name: &str,
    size: (u32, u32),
    draw: impl FnOnce(&Area) -> DrawResult,
) -> Result<String> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fig_err(name, e))?;
        draw(&root).map_err(|e| fig_err(name, e))?;
        root.present().map_err(|e| fig_err(name, e))?;
    }
    Ok(buf)
}

/// Panels stacked on a grid of `rows` x `cols`.
pub fn grid(
    name: &str,
    size: (u32, u32),
    rows: usize,
    cols: usize,
    panels: &[Panel],
) -> Result<String> {
    render(name, size, |root| {
        let areas = root.split_evenly((rows, cols));
        for (a, p) in areas.iter().zip(panels) {
            draw_panel(a, p)?;
        }
        Ok(())
    })
}

fn ms(pts: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    pts.map(|(t, v)| (t * 1e3, v)).collect()
}

/// One figure: file name, SVG text, caption.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name (`*.svg`).
    pub file: String,
    /// SVG text.
    pub svg: String,
}

/// A value for a title or caption: four significant digits, trailing zeros dropped (issue 26:
/// no raw float such as 48.473372781065095 in a title).
pub fn sig4(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return tick(v);
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..6).contains(&e) {
        let dec = (3 - e).max(0) as usize;
        let s = format!("{v:.dec$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{:.3}e{e}", v / 10f64.powi(e))
    }
}

/// Three significant digits, plain for moderate magnitudes.
fn tick_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return tick(v);
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let dec = (2 - e).max(0) as usize;
        format!("{v:.dec$}")
    } else {
        format!("{:.2}e{e}", v / 10f64.powi(e))
    }
}

/// Approximate width (px) of `text` at plotters font `size` (the SVG backend writes
/// font-size = size / 1.24; sans-serif glyphs average about 0.55 em).
fn text_width(text: &str, size: u32) -> f64 {
    text.chars().count() as f64 * 0.55 * size as f64 / 1.24
}

/// Points of a polyline clipped to `y` in [lo, hi]: crossing points are interpolated, and the
/// polyline is cut into the runs that lie inside.
fn clip_y(pts: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: &(f64, f64)| p.1 >= lo && p.1 <= hi;
    let cross = |a: (f64, f64), b: (f64, f64)| {
        let y = if (a.1 < lo) != (b.1 < lo) { lo } else { hi };
        let t = (y - a.1) / (b.1 - a.1);
        (a.0 + t * (b.0 - a.0), y)
    };
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for (i, &p) in pts.iter().enumerate() {
        let prev = if i > 0 { Some(pts[i - 1]) } else { None };
        match (prev, inside(&p)) {
            (Some(q), true) if !inside(&q) => cur.push(cross(q, p)),
            (Some(q), false) if inside(&q) => {
                cur.push(cross(q, p));
                runs.push(std::mem::take(&mut cur));
            }
            _ => {}
        }
        if inside(&p) {
            cur.push(p);
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs.retain(|r| r.len() > 1);
    runs
}

/// Text helper for hand-drawn figures: centred text.
pub fn centred(size: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Center))
}

/// The figure `file` of an analysis that did not settle or converge: its title and the reason,
/// in place of the chart, so that the page keeps every figure it links.
pub fn unavailable(file: &str, title: &str, reason: &str) -> Result<Figure> {
    let svg = render(file, (1000, 300), |root| {
        root.draw(&Text::new(
            format!("{title}: not available"),
            (500, 110),
            centred(26),
        ))?;
        // Long reasons are broken into lines of about 110 characters.
        let mut lines = vec![String::new()];
        for word in reason.split_whitespace() {
            let last = lines.last_mut().expect("one line");
            if last.len() + word.len() > 110 {
                lines.push(word.to_string());
            } else {
                if !last.is_empty() {
                    last.push(' ');
                }
                last.push_str(word);
            }
        }
        for (i, l) in lines.iter().enumerate() {
            root.draw(&Text::new(
                l.clone(),
                (500, 160 + 24 * i as i32),
                centred(16),
            ))?;
        }
        Ok(())
    })?;
    Ok(Figure {
        file: file.into(),
        svg,
    })
}

/// Every figure of the report, in page order: one line per figure family.
pub fn all(study: &Study) -> Result<Vec<Figure>> {
    let mut v = Vec::new();
    v.extend(step::step(study)?);
    v.extend(friction::friction(study)?);
    v.push(stiffness::stiffness(study)?);
    v.push(bode::bode(study)?);
    v.push(modes::modes(study)?);
    v.push(errors::errors(study)?);
    v.push(load_sharing::load_sharing(study)?);
    v.push(thread_network::thread_loads(study)?);
    v.push(thread_network::network_stiffness(study)?);
    v.push(tornado::tornado(study)?);
    v.extend(design_space::design_space(study)?);
    v.push(robust::robust(study)?);
    v.push(bond_graph::figure(study)?);
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn titles_get_four_significant_digits() {
        // The raw float, and values of every magnitude a title shows.
        for (v, want) in [
            (48.473372781065095, "48.47"),
            (16.0, "16"),
            (1619.0505622922533, "1619"),
            (68.88032859073577, "68.88"),
            (0.44, "0.44"),
            (62.8, "62.8"),
            (-3.0, "-3"),
            (123456.7, "123457"),
        ] {
            assert_eq!(sig4(v), want, "{v}");
        }
    }

    #[test]
    fn an_unavailable_figure_states_its_reason() {
        let reason = "the friction force has not settled into its 5 % band by t = 0.5 s, \
                      after 4 response times of 3 mu_c F_nk / (k0 v_SR) and the ringing of the nut";
        let f = unavailable("friction_speed.svg", "Friction", reason).unwrap();
        assert_eq!(f.file, "friction_speed.svg");
        assert!(f.svg.contains("Friction: not available"));
        // Every word of the reason is on the figure, wrapped over lines.
        for w in reason.split_whitespace() {
            assert!(f.svg.contains(w), "{w}");
        }
        if let Ok(dir) = std::env::var("ROLLERSCREW_FIGURE_DIR") {
            std::fs::write(std::path::Path::new(&dir).join(&f.file), &f.svg).unwrap();
        }
    }

    #[test]
    fn clip_y_cuts_at_the_edges() {
        let pts = [(0.0, -1.0), (1.0, 1.0), (2.0, 3.0), (3.0, 1.0), (4.0, 0.5)];
        let runs = clip_y(&pts, 0.0, 2.0);
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0], vec![(0.5, 0.0), (1.0, 1.0), (1.5, 2.0)]);
        assert_eq!(runs[1], vec![(2.5, 2.0), (3.0, 1.0), (4.0, 0.5)]);
    }
}
