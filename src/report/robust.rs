//! The report's tolerance-robust section (docs/robust.md): the HTML section with its figure and
//! grade table, the CSV files, and the `robust` key of summary.json. It only reads the finished
//! grade table of the review.

use crate::review::Study;
use crate::robust::cvar::GradeTable;
use serde_json::{json, Value};
use std::fmt::Write as _;

fn um(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{:.3}", v * 1e6))
}

fn num(x: Option<f64>, scale: f64, dec: usize) -> String {
    x.map_or("-".into(), |v| format!("{:.dec$}", v * scale))
}

/// The HTML section (figure, robust beside nominal, grade table).
pub fn section(o: &mut String, s: &Study) {
    o.push_str("<h2 id=\"robust\">Tolerance-robust design</h2>\n");
    let t = match &s.robust {
        Ok(t) => t,
        Err(reason) => {
            let _ = writeln!(o, "<p>Not available: {}</p>", super::html::esc(reason));
            super::html::figure(
                o,
                "fig-robust",
                "robust_design.svg",
                "Tolerance-robust design",
                &format!("Not available: {}", super::html::esc(reason)),
                &[],
            );
            return;
        }
    };
    let m = s.settings.robust_draws;
    let _ = writeln!(
        o,
        "<p>The 5 % quantile of the band stiffness over the machined screws, maximised over the clearance or \
         the preload with every limit (drag torque, system life, lift-off, lost motion) holding on at least 95 % \
         of them: CVaR (Rockafellar-Uryasev) linear program on Clarabel over {m} draws per grade, verified by a \
         fresh Monte Carlo of {m} draws with another seed (docs/robust.md). To keep its run time the report uses {m} \
         draws, the fewest a 5 % quantile claim accepts, and samples the design band at {} frequencies{}; \
         <code>optimise --robust --samples M</code> uses the configured band and may take more draws. \
         Error model: <b>{}</b>{}. \
         Target: <code>[design_limits] target_stiffness</code> = {} N/µm; coarsest grade meeting it: <b>{}</b>.</p>",
        t.band_points,
        if t.band_points > s.settings.robust_band_points {
            " (the configured band: its two ends alone could not be fitted by the preload surrogate, a mode lies inside the band)"
        } else {
            " (its ends)"
        },
        super::error_tables::error_model_name(s.params.inputs.error_model),
        match s.params.inputs.error_model {
            crate::params::ErrorModel::Components => format!(
                ", the grades its ISO 3408-3 accuracy classes (screw {}, docs/model.md A65-A67)",
                s.params.inputs.screw_alignment.name()
            ),
            crate::params::ErrorModel::Paper => ", the grades IT5-IT9 of its S_d".into(),
        },
        t.target * 1e-6,
        t.grade.as_deref().unwrap_or("none")
    );
    super::html::figure(
        o,
        "fig-robust",
        "robust_design.svg",
        "Tolerance-robust design",
        "Top: the fraction of screws whose band-mean dynamic stiffness lies below a value, at each grade's robust \
         optimum (fresh draws); the ring marks the 5 % quantile, the thick bar its 95 % order-statistics interval. \
         Bottom: the verified 5 % quantile of each grade's robust optimum with its interval, the nominal optimum's \
         5 % quantile on the same draws, and the target. A grade without a point has no feasible design.",
        &["robust_grades.csv", "robust_draws.csv"],
    );
    if let Some(Some(opt)) = t.optima.first() {
        let d = opt.best.design.unwrap_or(opt.nominal);
        let v = &opt.verification;
        let _ = writeln!(
            o,
            "<p>At {} (S_d = {} µm): robust optimum {} branch, b = {} µm, P = {:.1} N, 5 % quantile {:.2} N/µm \
             (95 % interval {:.2} to {:.2}; claimed {:.2}), limits met by {}; nominal optimum b = {} µm, \
             P = {:.1} N: 5 % quantile {:.2} N/µm on the same draws (surrogate stiffness {:.2} N/µm).</p>",
            t.rows[0].grade,
            t.rows[0].sd * 1e6,
            opt.best.branch.name(),
            um(Some(d.clearance)),
            d.preload,
            v.quantile_stiffness * 1e-6,
            v.confidence[0] * 1e-6,
            v.confidence[1] * 1e-6,
            opt.best.claimed_quantile_stiffness.unwrap_or(f64::NAN) * 1e-6,
            v.limits_met
                .iter()
                .map(|(k, f)| format!("{k} {:.0} %", 100.0 * f))
                .collect::<Vec<_>>()
                .join(", "),
            um(Some(opt.nominal.clearance)),
            opt.nominal.preload,
            opt.nominal_quantile_stiffness.unwrap_or(f64::NAN) * 1e-6,
            opt.nominal_stiffness * 1e-6
        );
    }
    let rows: Vec<Vec<String>> = t
        .rows
        .iter()
        .map(|r| {
            vec![
                r.grade.clone(),
                format!("{:.2}", r.sd * 1e6),
                um(r.clearance),
                num(r.preload, 1.0, 1),
                num(r.quantile_stiffness, 1e-6, 2),
                r.confidence.map_or("-".into(), |c| {
                    format!("{:.2} to {:.2}", c[0] * 1e-6, c[1] * 1e-6)
                }),
                super::html::esc(r.reason.as_deref().unwrap_or("")),
            ]
        })
        .collect();
    super::html::table(
        o,
        "robust-grades",
        &[
            "grade",
            "S_d (µm)",
            "clearance (µm)",
            "preload (N)",
            "5 % quantile (N/µm)",
            "95 % interval (N/µm)",
            "why no design",
        ],
        &rows,
    );
}

/// `robust_grades.csv` and `robust_draws.csv` (every fresh draw's band stiffness per grade).
pub fn csv(s: &Study) -> Vec<(String, String)> {
    let Ok(t) = &s.robust else {
        return Vec::new();
    };
    let mut g = String::from(
        "grade,sd_m,clearance_m,preload_n,quantile_stiffness_n_per_m,confidence_lo,confidence_hi,reason\n",
    );
    let f = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
    for r in &t.rows {
        let _ = writeln!(
            g,
            "{},{:e},{},{},{},{},{},\"{}\"",
            r.grade,
            r.sd,
            f(r.clearance),
            f(r.preload),
            f(r.quantile_stiffness),
            f(r.confidence.map(|c| c[0])),
            f(r.confidence.map(|c| c[1])),
            r.reason.as_deref().unwrap_or("").replace('"', "'")
        );
    }
    let mut d = String::from("grade,draw,band_stiffness_n_per_m\n");
    for (r, o) in t.rows.iter().zip(&t.optima) {
        if let Some(o) = o {
            for (j, m) in o.verification.study.draws.iter().enumerate() {
                let _ = writeln!(d, "{},{j},{:e}", r.grade, m.band_stiffness);
            }
        }
    }
    vec![
        ("robust_grades.csv".into(), g),
        ("robust_draws.csv".into(), d),
    ]
}

/// The `robust` key of summary.json: the quantile stiffness, the optimum and the grade meeting
/// the default target; null when not available.
pub fn summary(t: &GradeTable) -> Value {
    let first = t.optima.first().and_then(|o| o.as_ref());
    json!({
        "quantile": first.map(|o| o.settings.quantile),
        "samples": first.map(|o| o.settings.samples),
        "band_points": t.band_points,
        "target_stiffness": t.target,
        "grade": t.grade,
        "quantile_stiffness": first.map(|o| o.verification.quantile_stiffness),
        "confidence": first.map(|o| o.verification.confidence),
        "optimum": first.map(|o| json!({
            "branch": o.best.branch,
            "clearance": o.best.design.map(|d| d.clearance),
            "preload": o.best.design.map(|d| d.preload),
            "quantile_stiffness": o.verification.quantile_stiffness,
            "claimed_quantile_stiffness": o.best.claimed_quantile_stiffness,
            "limits_met": o.verification.limits_met,
        })),
        "nominal": first.map(|o| json!({
            "clearance": o.nominal.clearance,
            "preload": o.nominal.preload,
            "quantile_stiffness": o.nominal_quantile_stiffness,
        })),
        "grades": t.rows,
    })
}
