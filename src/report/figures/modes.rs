//! Modal table as a chart: natural frequencies and damping ratios.

use super::sig4;
use super::*;

/// Damping ratio against natural frequency of every mode.
pub fn modes(study: &Study) -> Result<Figure> {
    let m = &study.modal;
    let mut p = Panel::new(
        format!(
            "Modes of the linearised model at mean load {} kN",
            sig4(m.mean_load * 1e-3)
        ),
        "natural frequency (Hz)",
        "damping ratio zeta",
    )
    .with(Axis::LOG, Axis::LOG, Legend::LowerRight);
    let rot: Vec<(f64, f64)> = m
        .modal
        .modes
        .iter()
        .zip(&m.rotational_share)
        .filter(|(_, &s)| s >= 0.5)
        .map(|(md, _)| (md.f, md.zeta))
        .collect();
    let ax: Vec<(f64, f64)> = m
        .modal
        .modes
        .iter()
        .zip(&m.rotational_share)
        .filter(|(_, &s)| s < 0.5)
        .map(|(md, _)| (md.f, md.zeta))
        .collect();
    p.series.push(Series::new(
        "mostly screw rotation (kinetic energy)",
        rot,
        PALETTE[1],
        Style::Triangles,
    ));
    p.series
        .push(Series::new("mostly axial", ax, PALETTE[0], Style::Points));
    if let Some(i) = m.first_axial {
        let md = &m.modal.modes[i];
        p.series.push(Series::new(
            format!("first axial mode {:.0} Hz", md.f),
            vec![(md.f, md.zeta)],
            RGBColor(200, 0, 0),
            Style::Rings,
        ));
    }
    Ok(Figure {
        file: "modes.svg".into(),
        svg: grid("modes.svg", (1000, 560), 1, 1, &[p])?,
    })
}
