//! Load sharing among the rollers and over the threads at the operating point: the error-free
//! assembly beside the worst of the error model's draws.

use super::sig4;
use super::*;

/// Roller loads of the nominal and the bad draw, then the bad draw's thread loads along the nut.
pub fn load_sharing(study: &Study) -> Result<Figure> {
    let l = &study.load_sharing;
    let (nom, bad) = (&l.nominal, &l.bad);
    let nr = nom.roller_forces.len();
    let stream = bad.stream.map_or("-".into(), |j| j.to_string());
    let mut p = Panel::new(
        format!(
            "Roller loads at F_a = {} kN; load-sharing coefficient {} without errors, {} at the worst of {} draws",
            sig4(l.load * 1e-3),
            sig4(nom.coefficient),
            sig4(bad.coefficient),
            l.draws
        ),
        "roller",
        "axial load of the roller (N)",
    );
    // Headroom above the data for the legend.
    let top = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    p.x = Axis::lin(0.5, nr as f64 + 0.5);
    p.y = Axis::lin(
        0.0,
        1.5 * top(&bad.roller_forces).max(top(&nom.roller_forces)),
    );
    let by_roller = |f: &[f64]| -> Vec<(f64, f64)> {
        f.iter()
            .enumerate()
            .map(|(k, &v)| ((k + 1) as f64, v.abs()))
            .collect()
    };
    p.series.push(Series::new(
        "without machining errors".to_string(),
        by_roller(&nom.roller_forces),
        PALETTE[0],
        Style::LinePoints,
    ));
    p.series.push(Series::new(
        format!("worst draw (stream {stream})"),
        by_roller(&bad.roller_forces),
        PALETTE[1],
        Style::LinePoints,
    ));
    let mean = l.load.abs() / nr as f64;
    p.series.push(Series::new(
        "mean F_a / N".to_string(),
        vec![(0.5, mean), (nr as f64 + 0.5, mean)],
        PALETTE[2],
        Style::Dashed,
    ));
    let mut panels = vec![p.legend_where_empty()];
    for (side, nominal, worst) in [
        ("screw-roller", &nom.screw, &bad.screw),
        ("roller-nut", &nom.nut, &bad.nut),
    ] {
        let n = worst.first().map_or(1, Vec::len);
        let mut q = Panel::new(
            format!("Thread loads of the worst draw along the nut, {side} contacts"),
            "thread (1 at the nut's load end)",
            "net axial load of the thread (N)",
        );
        q.x = Axis::lin(0.5, n as f64 + 0.5);
        let peak = worst
            .iter()
            .chain(nominal)
            .map(|t| top(t))
            .fold(0.0, f64::max);
        q.y = Axis::lin(0.0, 1.6 * peak);
        let along = |t: &[f64]| -> Vec<(f64, f64)> {
            t.iter()
                .enumerate()
                .map(|(i, &f)| ((i + 1) as f64, f.abs()))
                .collect()
        };
        for (k, t) in worst.iter().enumerate() {
            q.series.push(Series::new(
                format!("roller {}: {} N", k + 1, sig4(bad.roller_forces[k].abs())),
                along(t),
                PALETTE[k % PALETTE.len()],
                Style::LinePoints,
            ));
        }
        if let Some(t) = nominal.first() {
            q.series.push(Series::new(
                "without errors (every roller)".to_string(),
                along(t),
                BLACK,
                Style::Dashed,
            ));
        }
        panels.push(q.legend_where_empty());
    }
    Ok(Figure {
        file: "load_sharing.svg".into(),
        svg: grid("load_sharing.svg", (1000, 1250), 3, 1, &panels)?,
    })
}
