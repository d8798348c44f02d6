//! Experiment 5: machining-error penetration ratios with their 5-95 % bands beside Table 3.

use super::*;

/// delta_emax / delta_max against load with Monte Carlo bands and the paper's Table 3.
pub fn errors(study: &Study) -> Result<Figure> {
    let mut p = Panel::new(
        format!(
            "Machining errors: largest flank penetration with / without errors ({} draws)",
            study.settings.error_draws
        ),
        "axial load F_a (N)",
        "delta_emax / delta_max",
    );
    p.x = Axis::LOG;
    p.legend = Legend::UpperRight;
    let grades: Vec<&str> = crate::params::GRADES.iter().map(|g| g.0).collect();
    for (g, grade) in grades.iter().enumerate() {
        let cells: Vec<&crate::review::ErrorCell> =
            study.errors.iter().filter(|c| c.grade == *grade).collect();
        if cells.is_empty() {
            continue;
        }
        let c = PALETTE[g];
        let lo: Vec<(f64, f64)> = cells
            .iter()
            .map(|x| (x.study.load, x.study.ratio_p05))
            .collect();
        let hi: Vec<(f64, f64)> = cells
            .iter()
            .map(|x| (x.study.load, x.study.ratio_p95))
            .collect();
        p.series.push(Series::new(
            format!("{grade}: 5-95 % band"),
            lo,
            c,
            Style::Band(hi),
        ));
        p.series.push(Series::new(
            format!("{grade} (S_d {} µm): mean", cells[0].study.sd * 1e6),
            cells
                .iter()
                .map(|x| (x.study.load, x.study.ratio_mean))
                .collect(),
            c,
            Style::LinePoints,
        ));
        let paper: Vec<(f64, f64)> = crate::review::PAPER_TABLE3
            .iter()
            .map(|(l, r)| (*l, r[g]))
            .collect();
        p.series.push(Series::new(
            format!("{grade}: paper's Table 3"),
            paper,
            c,
            Style::Triangles,
        ));
    }
    // The same ratio over the accuracy classes on the component model: means, dashed.
    let mut classes: Vec<&str> = Vec::new();
    for c in &study.errors_classes {
        if !classes.contains(&c.grade) {
            classes.push(c.grade);
        }
    }
    for (g, class) in classes.iter().enumerate() {
        let cells: Vec<&crate::review::ErrorCell> = study
            .errors_classes
            .iter()
            .filter(|c| c.grade == *class)
            .collect();
        p.series.push(Series::new(
            format!("component model, {class}: mean"),
            cells
                .iter()
                .map(|x| (x.study.load, x.study.ratio_mean))
                .collect(),
            PALETTE[(3 + g) % PALETTE.len()],
            Style::Dashed,
        ));
    }
    Ok(Figure {
        file: "machining_errors.svg".into(),
        svg: grid("machining_errors.svg", (1000, 640), 1, 1, &[p])?,
    })
}
