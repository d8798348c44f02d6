//! `report --compare A.toml B.toml`: one page, its CSVs and two figures with the designs of
//! [`crate::review::compare`] on common axes (issue 26 item 9). Formatting only: every number
//! comes from the comparison study.

use super::csv::{n, Table};
use super::figures::{draw_panel, render, sig4, Axis, Legend, Panel, Series, Style, PALETTE};
use super::html::{esc, figure, num, table, STYLE};
use super::io::Staging;
use crate::error::Result;
use crate::review::compare::{DesignComparison, DesignSummary};
use serde_json::{json, Value};
use std::fmt::Write;

fn design_words(d: &DesignSummary) -> String {
    let i = &d.params.inputs;
    let label = super::design_label(i.clearance, i.preload);
    if i.preload > 0.0 {
        format!("{label} ({})", i.preload_method.name())
    } else {
        label
    }
}

fn life_text(d: &DesignSummary) -> String {
    match &d.life_rev {
        Ok(l) => num(*l, 3),
        Err(why) => format!("not available ({})", esc(why)),
    }
}

/// The figures: the dynamic stiffness (linear curves, nonlinear band points) and the
/// load-deflection curves, every design on the same axes.
fn figures(c: &DesignComparison) -> Result<Vec<(String, String)>> {
    let mut k = Panel::new(
        "Dynamic stiffness: linearised at the peak load (lines), nonlinear under the load cycle (points)",
        "frequency (Hz)",
        "dynamic stiffness (N/µm)",
    )
    .with(Axis::LOG, Axis::LOG, Legend::LowerLeft);
    let mut x = Panel::new(
        "Load against displacement from the unloaded assembly (lift-off marked by a ring)",
        "displacement x (µm)",
        "axial load (kN)",
    );
    for (j, d) in c.designs.iter().enumerate() {
        let color = PALETTE[j % PALETTE.len()];
        if let Ok(lin) = &d.linear {
            k.series.push(Series::new(
                format!("{} linear", d.name),
                lin.iter().map(|&(f, v)| (f, v * 1e-6)).collect(),
                color,
                Style::Line,
            ));
        }
        k.series.push(Series::new(
            format!("{} nonlinear", d.name),
            d.band
                .iter()
                .filter_map(|(f, r)| r.as_ref().ok().map(|(v, _)| (*f, v * 1e-6)))
                .collect(),
            color,
            Style::Points,
        ));
        let pts: Vec<(f64, f64)> = d
            .load_deflection
            .iter()
            .filter_map(|(f, r)| r.as_ref().ok().map(|x| (x * 1e6, f * 1e-3)))
            .collect();
        x.series.push(Series::new(
            d.name.clone(),
            pts.clone(),
            color,
            Style::LinePoints,
        ));
        if let Some(lo) = d.lift_off_n {
            // The ring at the first curve point at or above the lift-off load.
            if let Some(&p) = pts.iter().find(|p| p.1 >= lo * 1e-3) {
                x.series.push(Series::new(
                    format!("{} lift-off {} kN", d.name, sig4(lo * 1e-3)),
                    vec![p],
                    color,
                    Style::Rings,
                ));
            }
        }
    }
    let k = k.legend_where_empty();
    let x = x.legend_where_empty();
    let mut out = Vec::new();
    for (file, p) in [
        ("compare_stiffness.svg", k),
        ("compare_load_deflection.svg", x),
    ] {
        let svg = render(file, (1000, 620), |root| draw_panel(root, &p))?;
        out.push((file.to_string(), svg));
    }
    Ok(out)
}

/// The CSVs: one summary row per design, the stiffness curves and the load-deflection curves.
fn csvs(c: &DesignComparison) -> Vec<(String, String)> {
    let mut s = Table::new(&[
        "design",
        "d_s_m",
        "rollers",
        "threads_per_roller",
        "lead_m",
        "clearance_m",
        "preload_n",
        "mean_load_n",
        "load_amplitude_n",
        "band_low_hz",
        "band_high_hz",
        "static_stiffness_n_per_m",
        "first_mode_hz",
        "lift_off_n",
        "dynamic_load_rating_n",
        "life_rev",
    ]);
    let mut k = Table::new(&["design", "kind", "f_hz", "k_n_per_m", "converged", "reason"]);
    let mut x = Table::new(&["design", "load_n", "displacement_m", "reason"]);
    for d in &c.designs {
        let (i, o) = (&d.params.inputs, &d.operating);
        s.row(&[
            d.name.clone(),
            n(i.d_s),
            i.rollers.to_string(),
            i.threads_per_roller.to_string(),
            n(d.params.lead_m),
            n(i.clearance),
            n(i.preload),
            n(o.mean_load),
            n(o.load_amplitude),
            n(o.band_low),
            n(o.band_high),
            n(d.static_stiffness),
            d.operating.first_mode.map_or(String::new(), n),
            d.lift_off_n.map_or(String::new(), n),
            n(d.dynamic_load_rating),
            d.life_rev.as_ref().map_or(String::new(), |l| n(*l)),
        ]);
        match &d.linear {
            Ok(lin) => {
                for &(f, v) in lin {
                    k.row(&[
                        d.name.clone(),
                        "linear".into(),
                        n(f),
                        n(v),
                        String::new(),
                        String::new(),
                    ]);
                }
            }
            Err(why) => k.row(&[
                d.name.clone(),
                "linear".into(),
                String::new(),
                String::new(),
                String::new(),
                why.clone(),
            ]),
        }
        for (f, r) in &d.band {
            let (v, conv, why) = match r {
                Ok((v, c)) => (n(*v), c.to_string(), String::new()),
                Err(why) => (String::new(), String::new(), why.clone()),
            };
            k.row(&[d.name.clone(), "nonlinear".into(), n(*f), v, conv, why]);
        }
        for (f, r) in &d.load_deflection {
            let (v, why) = match r {
                Ok(v) => (n(*v), String::new()),
                Err(why) => (String::new(), why.clone()),
            };
            x.row(&[d.name.clone(), n(*f), v, why]);
        }
    }
    vec![
        ("compare_summary.csv".into(), s.text),
        ("compare_stiffness.csv".into(), k.text),
        ("compare_load_deflection.csv".into(), x.text),
    ]
}

fn page(c: &DesignComparison, runtime_s: f64) -> String {
    let names: Vec<String> = c.designs.iter().map(|d| esc(&d.name)).collect();
    let mut o = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Planetary roller screws \
         compared</title><style>{STYLE}</style></head><body>\n<h1>Planetary roller screws compared: {}</h1>\n",
        names.join(" and ")
    );
    let _ = writeln!(
        o,
        "<p>Generated by <code>rollerscrew report --compare</code> in {runtime_s:.1} s (wall). Each design at its own \
         operating point (docs/model.md A56: its <code>[operating_point]</code>, else its <code>[design_limits]</code>, \
         else the rule), on common axes. The nonlinear points are time runs under each design's own load cycle at the \
         same {} frequencies over the union of the bands.</p>",
        c.band_f_hz.len()
    );
    let rows: Vec<Vec<String>> = c
        .designs
        .iter()
        .map(|d| {
            let (i, op) = (&d.params.inputs, &d.operating);
            let conv: Vec<f64> = d
                .band
                .iter()
                .filter_map(|(_, r)| r.as_ref().ok().filter(|x| x.1).map(|x| x.0))
                .collect();
            let band_k = if conv.is_empty() {
                "none converged".into()
            } else {
                format!(
                    "{} to {}",
                    num(conv.iter().copied().fold(f64::INFINITY, f64::min) * 1e-6, 4),
                    num(conv.iter().copied().fold(0.0, f64::max) * 1e-6, 4)
                )
            };
            vec![
                esc(&d.name),
                format!(
                    "d<sub>S</sub> {} mm, {} rollers x {} threads, lead {} mm",
                    sig4(i.d_s * 1e3),
                    i.rollers,
                    i.threads_per_roller,
                    sig4(d.params.lead_m * 1e3)
                ),
                design_words(d),
                format!(
                    "{} ± {} kN ({}), band {}-{} Hz ({})",
                    sig4(op.mean_load * 1e-3),
                    sig4(op.load_amplitude * 1e-3),
                    op.load_source.describe(),
                    sig4(op.band_low),
                    sig4(op.band_high),
                    op.band_source.describe()
                ),
                num(d.static_stiffness * 1e-6, 4),
                d.operating.first_mode.map_or("–".into(), |f| num(f, 4)),
                d.lift_off_n
                    .map_or("no preload".into(), |l| num(l * 1e-3, 4)),
                format!(
                    "{} ({})",
                    num(d.dynamic_load_rating * 1e-3, 4),
                    if i.design_limits_given.contains("dynamic_load_rating") {
                        "design limits"
                    } else {
                        "default"
                    }
                ),
                life_text(d),
                band_k,
            ]
        })
        .collect();
    o.push_str("<h2 id=\"summary\">Summary</h2>\n");
    table(
        &mut o,
        "compare-summary",
        &[
            "design",
            "geometry",
            "clearance or preload",
            "operating point",
            "static stiffness at the peak load (N/µm)",
            "first mode (Hz)",
            "lift-off (kN)",
            "C_a (kN)",
            "L10 life at the peak load (rev)",
            "nonlinear band stiffness, converged points (N/µm)",
        ],
        &rows,
    );
    figure(
        &mut o,
        "fig-compare-stiffness",
        "compare_stiffness.svg",
        "Dynamic stiffness of the designs",
        "Lines: 1/|G(j 2 pi f)| of x / F_a, linearised about the equilibrium at each design's peak load |F_m| + F0. \
         Points: the nonlinear model under each design's load cycle F_m + F0 sin(2 pi f t), screw held, k from the \
         first harmonic of x.",
        &["compare_stiffness.csv", "compare_summary.csv"],
    );
    figure(
        &mut o,
        "fig-compare-load-deflection",
        "compare_load_deflection.svg",
        "Load-deflection curves of the designs",
        "Static thread network (`loads`): x from the unloaded assembly (play and the preload's own deformation \
         taken out, A58), screw compression and torsion included, on the common load axis from 0 to the larger peak \
         load. A ring marks where a preload is lost.",
        &["compare_load_deflection.csv"],
    );
    o.push_str("</body></html>\n");
    o
}

/// Writes the comparison into `staging` and swaps it in; returns the command's JSON.
pub fn write(c: &DesignComparison, staging: Staging, runtime_s: f64) -> Result<Value> {
    for (name, svg) in figures(c)? {
        staging.write(&name, svg.as_bytes())?;
    }
    for (name, text) in csvs(c) {
        staging.write(&name, text.as_bytes())?;
    }
    staging.write("index.html", page(c, runtime_s).as_bytes())?;
    let designs: Vec<Value> = c
        .designs
        .iter()
        .map(|d| {
            json!({
                "name": d.name,
                "clearance": d.params.inputs.clearance,
                "preload": d.params.inputs.preload,
                "operating_point": d.operating,
                "static_stiffness": d.static_stiffness,
                "first_mode_hz": d.operating.first_mode,
                "lift_off_n": d.lift_off_n,
                "dynamic_load_rating": d.dynamic_load_rating,
                "life_rev": d.life_rev.as_ref().ok(),
                "life_reason": d.life_rev.as_ref().err(),
            })
        })
        .collect();
    let v = json!({"designs": designs, "runtime_s": runtime_s});
    staging.write(
        "summary.json",
        serde_json::to_string_pretty(&v)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    staging.commit()?;
    Ok(v)
}
