//! Tolerance-robust design (docs/robust.md): the distribution of the band stiffness over the
//! machined screws of IT5, IT6 and IT7 with the 5 % quantile marked, and the robust optimum's
//! quantile stiffness per grade beside the nominal optimum's.

use super::*;

/// CDF of the band stiffness at each grade's robust optimum, and the grade table.
pub fn robust(study: &Study) -> Result<Figure> {
    let file = "robust_design.svg";
    let table = match &study.robust {
        Ok(t) => t,
        Err(reason) => return unavailable(file, "Tolerance-robust design", reason),
    };
    let mut cdf = Panel::new(
        format!(
            "Band stiffness over the machined screws ({} fresh draws per grade, at each grade's robust optimum)",
            study.settings.robust_draws
        ),
        "band-mean dynamic stiffness (N/µm)",
        "fraction of screws below (CDF)",
    );
    cdf.legend = Legend::UpperLeft;
    let mut shown = 0;
    for (g, (row, opt)) in table.rows.iter().zip(&table.optima).enumerate() {
        let Some(o) = opt else { continue };
        if shown == 3 {
            break;
        }
        shown += 1;
        let v = &o.verification;
        let mut k: Vec<f64> = v.study.draws.iter().map(|d| d.band_stiffness).collect();
        k.sort_by(f64::total_cmp);
        let n = k.len() as f64;
        // Empirical CDF as a staircase.
        let mut pts = Vec::with_capacity(2 * k.len());
        for (i, x) in k.iter().enumerate() {
            pts.push((x * 1e-6, i as f64 / n));
            pts.push((x * 1e-6, (i + 1) as f64 / n));
        }
        let c = PALETTE[g];
        cdf.series.push(Series::new(
            format!(
                "{} (S_d {} µm): b = {} µm, P = {} N",
                row.grade,
                tick_sig(row.sd * 1e6),
                tick_sig(row.clearance.unwrap_or(0.0) * 1e6),
                tick_sig(row.preload.unwrap_or(0.0))
            ),
            pts,
            c,
            Style::Line,
        ));
        let q = o.settings.quantile;
        cdf.series.push(Series::new(
            format!(
                "{}: {} % quantile {:.2} N/µm (ring), 95 % interval (bar)",
                row.grade,
                100.0 * q,
                v.quantile_stiffness * 1e-6
            ),
            vec![(v.confidence[0] * 1e-6, q), (v.confidence[1] * 1e-6, q)],
            c,
            Style::Thick,
        ));
        cdf.series.push(Series::new(
            "",
            vec![(v.quantile_stiffness * 1e-6, q)],
            c,
            Style::Rings,
        ));
    }
    cdf.y = Axis::lin(0.0, 1.0);
    let none: Vec<&str> = table
        .rows
        .iter()
        .filter(|r| r.quantile_stiffness.is_none())
        .map(|r| r.grade.as_str())
        .collect();
    let classes = table.rows.iter().any(|r| r.accuracy_class.is_some());
    let mut grades = Panel::new(
        format!(
            "Robust optimum per grade (target {} N/µm at the 5 % quantile: {}){}",
            tick_sig(table.target * 1e-6),
            table.grade.as_deref().unwrap_or("no grade meets it"),
            if none.is_empty() {
                String::new()
            } else {
                format!("; no feasible design at {}", none.join(", "))
            }
        ),
        if classes {
            "ISO 3408-3 accuracy class (component error model)"
        } else {
            "grade (IT5 = 5 ... IT9 = 9)"
        },
        "5 % quantile of the band stiffness (N/µm)",
    );
    grades.legend = Legend::LowerLeft;
    // The row's abscissa: its accuracy class on the component model, IT number on the paper's.
    let it = |i: usize| {
        table.rows[i]
            .accuracy_class
            .map_or(5.0 + i as f64, f64::from)
    };
    let (x_lo, x_hi) = if classes { (0.5, 10.5) } else { (4.8, 9.2) };
    let feasible: Vec<(usize, &crate::robust::cvar::GradeRow)> = table
        .rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.quantile_stiffness.is_some())
        .collect();
    let lo: Vec<(f64, f64)> = feasible
        .iter()
        .map(|(i, r)| (it(*i), r.confidence.map_or(f64::NAN, |c| c[0]) * 1e-6))
        .collect();
    let hi: Vec<(f64, f64)> = feasible
        .iter()
        .map(|(i, r)| (it(*i), r.confidence.map_or(f64::NAN, |c| c[1]) * 1e-6))
        .collect();
    grades.series.push(Series::new(
        "95 % interval (fresh Monte Carlo)",
        lo,
        PALETTE[0],
        Style::Band(hi),
    ));
    grades.series.push(Series::new(
        "robust optimum (CVaR on Clarabel), verified",
        feasible
            .iter()
            .map(|(i, r)| (it(*i), r.quantile_stiffness.unwrap_or(f64::NAN) * 1e-6))
            .collect(),
        PALETTE[0],
        Style::LinePoints,
    ));
    let nominal: Vec<(f64, f64)> = table
        .optima
        .iter()
        .enumerate()
        .filter_map(|(i, o)| {
            let k = o.as_ref()?.nominal_quantile_stiffness?;
            Some((it(i), k * 1e-6))
        })
        .collect();
    grades.series.push(Series::new(
        "nominal optimum (optimise), same fresh draws",
        nominal,
        PALETTE[1],
        Style::Triangles,
    ));
    grades.series.push(Series::new(
        "target",
        vec![(x_lo, table.target * 1e-6), (x_hi, table.target * 1e-6)],
        PALETTE[3],
        Style::Dashed,
    ));
    grades.x = Axis::lin(x_lo, x_hi);
    Ok(Figure {
        file: file.into(),
        svg: grid(file, (1000, 1100), 2, 1, &[cdf, grades])?,
    })
}
