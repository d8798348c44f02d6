//! Load sharing over rollers and threads at the operating point.

use super::sig4;
use super::*;

/// Per-thread loads of every roller at both interfaces.
pub fn load_sharing(study: &Study) -> Result<Figure> {
    let l = &study.load_sharing;
    let mut panels = Vec::new();
    for (side, loads) in [("screw-roller", &l.screw), ("roller-nut", &l.nut)] {
        let mut p = Panel::new(
            format!(
                "Thread loads, {side} contact, F_a = {} kN, S_d = {} µm",
                sig4(l.load * 1e-3),
                sig4(l.sd * 1e6)
            ),
            "thread, by rank of its gap (1 = smallest gap)",
            "elastic axial load (N)",
        );
        p.legend = Legend::UpperRight;
        for (k, th) in loads.iter().enumerate() {
            p.series.push(Series::new(
                format!("roller {}: {:.0} N", k + 1, l.roller_forces[k]),
                th.iter()
                    .enumerate()
                    .map(|(i, &f)| ((i + 1) as f64, f))
                    .collect(),
                PALETTE[k % PALETTE.len()],
                Style::LinePoints,
            ));
        }
        let n = loads.first().map_or(1, |t| t.len()) as f64;
        p.x = Axis::lin(0.5, n + 0.5);
        panels.push(p);
    }
    Ok(Figure {
        file: "load_sharing.svg".into(),
        svg: grid("load_sharing.svg", (1000, 900), 2, 1, &panels)?,
    })
}
