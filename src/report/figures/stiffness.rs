//! Experiment 4: nonlinear dynamic stiffness against frequency with the linearised overlay.

use super::*;

/// Dynamic stiffness against frequency, both definitions, with the linearised curves.
pub fn stiffness(study: &Study) -> Result<Figure> {
    if let Some(why) = &study.stiffness.not_available {
        return unavailable("dynamic_stiffness.svg", "Dynamic stiffness", why);
    }
    let s = &study.stiffness;
    let mut panels = Vec::new();
    for (elastic, title) in [
        (false, "k = F0 / |X1| from the total deformation x"),
        (true, "k_elastic = F0 / |X1,el| (gap traverse left out)"),
    ] {
        let mut p = Panel::new(
            format!(
                "Dynamic stiffness, F0 = {} kN, zero mean: {title}",
                s.amplitude * 1e-3
            ),
            "frequency f (Hz)",
            "dynamic stiffness (N/µm)",
        )
        .with(Axis::LOG, Axis::LOG, Legend::LowerLeft);
        for (i, c) in s.curves.iter().enumerate() {
            let pts: Vec<(f64, f64)> = c
                .points
                .iter()
                .map(|q| (q.f, 1e-6 * if elastic { q.k_elastic } else { q.k }))
                .collect();
            p.series.push(Series::new(
                format!("nonlinear, b = {} mm", tick(c.clearance * 1e3)),
                pts,
                PALETTE[i],
                Style::LinePoints,
            ));
        }
        for (j, l) in s.linear.iter().enumerate() {
            let pts: Vec<(f64, f64)> = l.f.iter().zip(&l.k).map(|(&f, &k)| (f, 1e-6 * k)).collect();
            p.series.push(Series::new(
                format!(
                    "linearised 1/|G|, mean load {} kN (any b)",
                    l.mean_load * 1e-3
                ),
                pts,
                [GREY, PALETTE[6]][j % 2],
                Style::Dashed,
            ));
        }
        let flagged: Vec<(f64, f64)> = s
            .curves
            .iter()
            .flat_map(|c| c.points.iter().filter(|q| !q.converged))
            .map(|q| (q.f, 1e-6 * if elastic { q.k_elastic } else { q.k }))
            .collect();
        if !flagged.is_empty() {
            p.series.push(Series::new(
                format!(
                    "cycle limit reached (14 ringing decays; {} cycles at {} Hz)",
                    s.max_cycles,
                    tick(study.settings.stiffness_freqs.1)
                ),
                flagged,
                RGBColor(200, 0, 0),
                Style::Rings,
            ));
        }
        // Failed runs: marked at the bottom of the plotted range at their frequency.
        let floor = s
            .curves
            .iter()
            .flat_map(|c| c.points.iter())
            .map(|q| 1e-6 * if elastic { q.k_elastic } else { q.k })
            .filter(|v| v.is_finite() && *v > 0.0)
            .fold(f64::INFINITY, f64::min);
        let failed: Vec<(f64, f64)> = s
            .curves
            .iter()
            .flat_map(|c| c.failed.iter())
            .map(|(f, _)| (*f, floor))
            .collect();
        if !failed.is_empty() && floor.is_finite() {
            p.series.push(Series::new(
                "solver failed (see the page)",
                failed,
                RGBColor(120, 0, 120),
                Style::Rings,
            ));
        }
        panels.push(p);
    }
    Ok(Figure {
        file: "dynamic_stiffness.svg".into(),
        svg: grid("dynamic_stiffness.svg", (1000, 1100), 2, 1, &panels)?,
    })
}
