//! The thread network: load distributions along the nut, static and dynamic stiffness uniform
//! against elastic, lift-off of both preload methods.

use super::*;

/// Thread-load distributions: uniform against elastic (same end), and both mountings.
pub fn thread_loads(study: &Study) -> Result<Figure> {
    let net = match &study.network {
        Ok(n) => n,
        Err(r) => return unavailable("thread_loads.svg", "Thread-load distribution", r),
    };
    let mut left = Panel::new(
        "Thread loads along the nut, uniform (dashed) against elastic (solid), same end",
        "z from the nut's load end (mm)",
        "thread load / mean",
    );
    let mut right = Panel::new(
        "Elastic: screw support at the same end (solid) or the opposite end (dashed)",
        "z from the nut's load end (mm)",
        "thread load / mean",
    );
    left.legend = Legend::UpperRight;
    right.legend = Legend::UpperRight;
    for (j, &f) in net.loads.iter().enumerate() {
        let colour = PALETTE[j % PALETTE.len()];
        for pr in net.profiles.iter().filter(|p| p.load == f) {
            let n = pr.nut.len() as f64;
            let pts: Vec<(f64, f64)> =
                pr.z.iter()
                    .zip(&pr.nut)
                    .map(|(z, q)| (z * 1e3, q / (f / n)))
                    .collect();
            let label = format!(
                "{} kN {} {}: factor {:.2}",
                short_kn(f),
                pr.sharing,
                pr.mounting,
                pr.load_factor_nut
            );
            match (pr.sharing.as_str(), pr.mounting.as_str()) {
                ("uniform", _) => left
                    .series
                    .push(Series::new(label, pts, colour, Style::Dashed)),
                ("elastic", "same_end") => {
                    left.series.push(Series::new(
                        label.clone(),
                        pts.clone(),
                        colour,
                        Style::LinePoints,
                    ));
                    right
                        .series
                        .push(Series::new(label, pts, colour, Style::LinePoints));
                }
                _ => right
                    .series
                    .push(Series::new(label, pts, colour, Style::Dashed)),
            }
        }
    }
    Ok(Figure {
        file: "thread_loads.svg".into(),
        svg: grid("thread_loads.svg", (1400, 600), 1, 2, &[left, right])?,
    })
}

fn short_kn(f: f64) -> String {
    let v = f * 1e-3;
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

/// Static stiffness against load (lift-off marked) and the linearised dynamic stiffness,
/// uniform against elastic.
pub fn network_stiffness(study: &Study) -> Result<Figure> {
    let net = match &study.network {
        Ok(n) => n,
        Err(r) => return unavailable("network_stiffness.svg", "Network stiffness", r),
    };
    let mut left = Panel::new(
        "Static stiffness dF/dx on the thread network (rings: lift-off)",
        "axial load (kN)",
        "static stiffness (N/µm)",
    );
    left.legend = Legend::LowerRight;
    for (j, c) in net.curves.iter().enumerate() {
        let colour = PALETTE[j % PALETTE.len()];
        let style = if c.label.starts_with("uniform") {
            Style::Dashed
        } else {
            Style::Line
        };
        let pts: Vec<(f64, f64)> = c
            .loads
            .iter()
            .zip(&c.k)
            .map(|(f, k)| (f * 1e-3, k * 1e-6))
            .collect();
        left.series
            .push(Series::new(c.label.clone(), pts.clone(), colour, style));
        if let Some(l) = c.lift_off {
            // The stiffness at lift-off, interpolated on the curve.
            let x = l * 1e-3;
            let y = pts
                .windows(2)
                .find(|w| w[0].0 <= x && x <= w[1].0)
                .map(|w| w[0].1 + (w[1].1 - w[0].1) * (x - w[0].0) / (w[1].0 - w[0].0))
                .unwrap_or(f64::NAN);
            if y.is_finite() {
                left.series.push(Series::new(
                    String::new(),
                    vec![(x, y)],
                    colour,
                    Style::Rings,
                ));
            }
        }
    }
    let mut right = Panel::new(
        format!(
            "Linearised dynamic stiffness 1/|G(j 2 pi f)| at {} kN",
            short_kn(net.operating_load)
        ),
        "frequency (Hz)",
        "dynamic stiffness (N/µm)",
    )
    .with(Axis::LOG, Axis::LOG, Legend::LowerLeft);
    for (label, k, colour, style) in [
        (
            "uniform (paper's rigid bodies)",
            &net.dynamic_uniform,
            PALETTE[0],
            Style::Dashed,
        ),
        (
            "elastic (thread network)",
            &net.dynamic_elastic,
            PALETTE[1],
            Style::Line,
        ),
    ] {
        right.series.push(Series::new(
            label,
            net.freqs
                .iter()
                .zip(k)
                .map(|(f, k)| (*f, k * 1e-6))
                .collect(),
            colour,
            style,
        ));
    }
    Ok(Figure {
        file: "network_stiffness.svg".into(),
        svg: grid("network_stiffness.svg", (1400, 600), 1, 2, &[left, right])?,
    })
}
