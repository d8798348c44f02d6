//! Sensitivity (tornado) chart of the parameters the paper does not give.

use super::sig4;
use super::*;
use crate::review::TornadoRow;

/// Tornado chart of the three metrics.
pub fn tornado(study: &Study) -> Result<Figure> {
    if let Some(why) = &study.tornado.not_available {
        return unavailable("tornado.svg", "Sensitivity", why);
    }
    let t = &study.tornado;
    type Metric = (&'static str, fn(&crate::review::Metrics) -> f64, f64);
    let metrics: [Metric; 3] = [
        (
            "static stiffness",
            |m| m.static_stiffness,
            t.base.static_stiffness,
        ),
        (
            "first axial natural frequency",
            |m| m.first_axial_f,
            t.base.first_axial_f,
        ),
        ("dynamic stiffness k", |m| m.k_dyn, t.base.k_dyn),
    ];
    let titles = [
        format!(
            "Static stiffness at {} kN (base {:.1} N/µm)",
            sig4(t.load * 1e-3),
            t.base.static_stiffness * 1e-6
        ),
        format!(
            "First axial mode at {} kN (base {:.0} Hz)",
            sig4(t.load * 1e-3),
            t.base.first_axial_f
        ),
        format!(
            "Dynamic stiffness k at {} Hz (base {:.1} N/µm)",
            sig4(t.f_hz),
            t.base.k_dyn * 1e-6
        ),
    ];
    let pct = 100.0 * t.factor;
    let svg = render("tornado.svg", (1000, 1250), |root| {
        let areas = root.split_evenly((3, 1));
        for ((area, (_, get, base)), title) in areas.iter().zip(metrics.iter()).zip(titles.iter()) {
            let mut rows: Vec<(&TornadoRow, f64, f64)> = t
                .rows
                .iter()
                .map(|r| {
                    (
                        r,
                        100.0 * (get(&r.minus) / base - 1.0),
                        100.0 * (get(&r.plus) / base - 1.0),
                    )
                })
                .collect();
            rows.sort_by(|a, b| {
                let ma = a.1.abs().max(a.2.abs());
                let mb = b.1.abs().max(b.2.abs());
                ma.total_cmp(&mb)
            });
            let m = rows
                .iter()
                .flat_map(|r| [r.1.abs(), r.2.abs()])
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max)
                .max(0.5)
                * 1.15;
            let n = rows.len();
            let names: Vec<String> = rows.iter().map(|r| r.0.parameter.to_string()).collect();
            let mut chart = ChartBuilder::on(area)
                .caption(title, (FONT, 20))
                .margin(12)
                .margin_right(24)
                .x_label_area_size(48)
                .y_label_area_size(150)
                .build_cartesian_2d(-m..m, -0.5..(n as f64 - 0.5))?;
            let fy = |v: &f64| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                    names[i as usize].clone()
                } else {
                    String::new()
                }
            };
            let fx = |v: &f64| tick(*v);
            chart
                .configure_mesh()
                .x_desc(format!(
                    "change of the metric (%) for -{pct} % / +{pct} % of the parameter"
                ))
                .y_labels(n + 1)
                .y_label_formatter(&fy)
                .x_label_formatter(&fx)
                .disable_y_mesh()
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 16))
                .light_line_style(RGBColor(235, 235, 235))
                .bold_line_style(RGBColor(205, 205, 205))
                .draw()?;
            let h = 0.34;
            let minus = PALETTE[0];
            let plus = PALETTE[1];
            let lo: Vec<Rectangle<(f64, f64)>> = rows
                .iter()
                .enumerate()
                .filter(|(_, r)| r.1.is_finite())
                .map(|(i, r)| {
                    Rectangle::new([(0.0, i as f64), (r.1, i as f64 + h)], minus.filled())
                })
                .collect();
            let hi: Vec<Rectangle<(f64, f64)>> = rows
                .iter()
                .enumerate()
                .filter(|(_, r)| r.2.is_finite())
                .map(|(i, r)| Rectangle::new([(0.0, i as f64 - h), (r.2, i as f64)], plus.filled()))
                .collect();
            chart
                .draw_series(lo)?
                .label(format!("-{pct} %"))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 22, y + 6)], minus.filled())
                });
            chart
                .draw_series(hi)?
                .label(format!("+{pct} %"))
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 22, y + 6)], plus.filled()));
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, -0.5), (0.0, n as f64 - 0.5)],
                BLACK.stroke_width(1),
            )))?;
            legend_box(chart.configure_series_labels().position(Legend::LowerRight)).draw()?;
        }
        Ok(())
    })?;
    Ok(Figure {
        file: "tornado.svg".into(),
        svg,
    })
}
