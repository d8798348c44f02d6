//! Bode diagram of x / F_a of the linear model.

use super::sig4;
use super::*;

/// Bode magnitude and phase of x / F_a.
pub fn bode(study: &Study) -> Result<Figure> {
    let b = &study.bode;
    let mut mag = Panel::new(
        format!(
            "Linearised x / F_a at mean load {} kN: magnitude",
            sig4(b.mean_load * 1e-3)
        ),
        "frequency f (Hz)",
        "|x / F_a| (m/N)",
    )
    .with(Axis::LOG, Axis::LOG, Legend::LowerLeft);
    mag.series.push(Series::new(
        "|G(j 2 pi f)|",
        b.f.iter()
            .copied()
            .zip(b.magnitude.iter().copied())
            .collect(),
        PALETTE[0],
        Style::Line,
    ));
    let f_lo = b.f.first().copied().unwrap_or(1.0);
    let f_hi = b.f.last().copied().unwrap_or(10.0);
    mag.series.push(Series::new(
        "static compliance G(0)",
        vec![(f_lo, b.static_gain), (f_hi, b.static_gain)],
        GREY,
        Style::Dashed,
    ));
    let modes: Vec<(f64, f64)> = study
        .modal
        .modal
        .modes
        .iter()
        .filter(|m| m.f >= f_lo && m.f <= f_hi && m.f_damped > 0.0)
        .map(|m| {
            let i = b.f.partition_point(|&f| f < m.f).min(b.f.len() - 1);
            (m.f, b.magnitude[i])
        })
        .collect();
    mag.series.push(Series::new(
        "natural frequencies",
        modes,
        PALETTE[1],
        Style::Rings,
    ));
    let mut ph = Panel::new("Phase", "frequency f (Hz)", "arg(x / F_a) (deg)").with(
        Axis::LOG,
        Axis::LIN,
        Legend::LowerLeft,
    );
    ph.series.push(Series::new(
        "arg G(j 2 pi f)",
        b.f.iter()
            .copied()
            .zip(unwrap(&b.phase).into_iter().map(f64::to_degrees))
            .collect(),
        PALETTE[0],
        Style::Line,
    ));
    Ok(Figure {
        file: "bode.svg".into(),
        svg: grid("bode.svg", (1000, 900), 2, 1, &[mag, ph])?,
    })
}
