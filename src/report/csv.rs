//! The CSV behind every figure and table (SI units, named in the headers).

use super::ParamRow;
use crate::review::Study;

/// A CSV table under construction.
pub(crate) struct Table {
    pub(crate) text: String,
}

fn field(s: &str) -> String {
    if s.contains(',') || s.contains('"') || s.contains('\n') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Table {
    pub(crate) fn new(header: &[&str]) -> Table {
        let mut text = header.join(",");
        text.push('\n');
        Table { text }
    }

    pub(crate) fn row(&mut self, cells: &[String]) {
        let line: Vec<String> = cells.iter().map(|c| field(c)).collect();
        self.text.push_str(&line.join(","));
        self.text.push('\n');
    }
}

pub(crate) fn n(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), n)
}

fn step_csv(r: &crate::experiments::step::StepResult) -> String {
    let mut t = Table::new(&[
        "t_s",
        "v_nut_m_per_s",
        "v_rigid_m_per_s",
        "friction_force_n",
    ]);
    for i in 0..r.t.len() {
        t.row(&[n(r.t[i]), n(r.v_nut[i]), n(r.v_rigid[i]), n(r.friction[i])]);
    }
    t.text
}

fn friction_csv(runs: &[crate::review::FrictionRun], zoom: bool) -> String {
    let mut t = Table::new(&["omega_rad_per_s", "slide_roll", "t_s", "friction_force_n"]);
    for r in runs {
        let x = if zoom { &r.zoom } else { &r.run };
        for (tt, f) in x.t.iter().zip(&x.force) {
            t.row(&[n(r.omega), n(r.slide_roll), n(*tt), n(*f)]);
        }
    }
    t.text
}

/// The optimiser's design space: every plotted point (surrogate curve, the nonlinear model's fit
/// samples, verified neighbours and optima) and every limit as a bound on the branch variable.
fn design_space_csv(ds: &crate::optimise::space::DesignSpace) -> (String, String) {
    use crate::optimise::conic::Bound;
    let mut t = Table::new(&[
        "branch",
        "chosen",
        "series",
        "x",
        "x_unit",
        "k_surrogate_n_per_m",
        "k_nonlinear_n_per_m",
        "in_fit_range",
        "feasible",
    ]);
    let mut l = Table::new(&[
        "branch",
        "chosen",
        "limit",
        "bound",
        "value",
        "value_unit",
        "satisfied_everywhere",
        "active",
        "dual",
        "dual_unit",
        "meaning",
    ]);
    for b in &ds.branches {
        let row = |t: &mut Table,
                   series: &str,
                   x: f64,
                   ks: f64,
                   kn: Option<f64>,
                   fit: String,
                   feas: String| {
            t.row(&[
                b.branch.name().into(),
                b.chosen.to_string(),
                series.into(),
                n(x),
                b.unit.into(),
                n(ks),
                opt(kn),
                fit,
                feas,
            ]);
        };
        let inside = |x: f64| b.feasible.is_some_and(|(lo, hi)| x >= lo && x <= hi);
        let in_fit =
            |x: f64| x >= b.fit_range.0 * (1.0 - 1e-9) && x <= b.fit_range.1 * (1.0 + 1e-9);
        for c in &b.curve {
            row(
                &mut t,
                "surrogate",
                c.x,
                c.k_surrogate,
                None,
                c.fitted.to_string(),
                c.feasible.to_string(),
            );
        }
        for (series, pts) in [
            ("fit_sample", &b.fit_samples),
            ("verified_neighbour", &b.neighbours),
        ] {
            for p in pts.iter() {
                row(
                    &mut t,
                    series,
                    p.x,
                    p.k_surrogate,
                    Some(p.k_nonlinear),
                    in_fit(p.x).to_string(),
                    inside(p.x).to_string(),
                );
            }
        }
        if let Some(o) = &b.optimum {
            row(
                &mut t,
                "optimum",
                o.x,
                o.k_surrogate,
                o.k_nonlinear,
                in_fit(o.x).to_string(),
                inside(o.x).to_string(),
            );
        }
        for c in &b.limits {
            let (kind, value, satisfied) = match c.bound {
                Bound::Upper(x) => ("upper", Some(x), String::new()),
                Bound::Lower(x) => ("lower", Some(x), String::new()),
                Bound::Fixed { satisfied } => ("fixed", None, satisfied.to_string()),
            };
            l.row(&[
                b.branch.name().into(),
                b.chosen.to_string(),
                c.name.clone(),
                kind.into(),
                opt(value),
                if value.is_some() {
                    b.unit.into()
                } else {
                    String::new()
                },
                satisfied,
                c.active.to_string(),
                n(c.dual),
                c.dual_unit.clone(),
                c.meaning.clone(),
            ]);
        }
    }
    (t.text, l.text)
}

/// Every CSV file of the report: (file name, contents).
pub fn all(study: &Study, params: &[ParamRow]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let s = &study.step;
    out.push(("step_response.csv".into(), step_csv(&s.full)));
    out.push(("step_zoom.csv".into(), step_csv(&s.zoom)));
    out.push(("step_ramp.csv".into(), step_csv(&s.ramp)));

    let f = &study.friction;
    out.push(("friction_speed.csv".into(), friction_csv(&f.speeds, false)));
    out.push((
        "friction_speed_zoom.csv".into(),
        friction_csv(&f.speeds, true),
    ));
    out.push((
        "friction_slide_roll.csv".into(),
        friction_csv(&f.slide_rolls, false),
    ));
    out.push((
        "friction_slide_roll_zoom.csv".into(),
        friction_csv(&f.slide_rolls, true),
    ));
    let mut t = Table::new(&[
        "study",
        "omega_rad_per_s",
        "slide_roll",
        "load_n",
        "response_time_s",
        "predicted_response_time_s",
        "steady_friction_n",
        "peak_friction_n",
        "t_end_s",
    ]);
    for (name, runs) in [("speed", &f.speeds), ("slide_roll", &f.slide_rolls)] {
        for r in runs.iter() {
            t.row(&[
                name.into(),
                n(r.omega),
                n(r.slide_roll),
                n(f.load),
                n(r.run.response_time),
                n(r.run.predicted_response_time),
                n(r.run.steady_friction),
                n(r.run.peak_friction),
                n(r.run.t_end),
            ]);
        }
    }
    out.push(("friction_summary.csv".into(), t.text));

    let st = &study.stiffness;
    let mut t = Table::new(&[
        "clearance_m",
        "preload_n",
        "f_hz",
        "k_n_per_m",
        "k_elastic_n_per_m",
        "k_pp_n_per_m",
        "phase_rad",
        "converged",
        "cycles",
        "steps",
    ]);
    for c in &st.curves {
        for q in &c.points {
            t.row(&[
                n(c.clearance),
                n(c.preload),
                n(q.f),
                n(q.k),
                n(q.k_elastic),
                n(q.k_pp),
                n(q.phase),
                q.converged.to_string(),
                q.cycles.to_string(),
                q.steps.to_string(),
            ]);
        }
    }
    out.push(("dynamic_stiffness.csv".into(), t.text));
    let mut t = Table::new(&[
        "mean_load_n",
        "f_hz",
        "k_linear_n_per_m",
        "max_relative_spread_over_clearances",
    ]);
    for l in &st.linear {
        for (f, k) in l.f.iter().zip(&l.k) {
            t.row(&[n(l.mean_load), n(*f), n(*k), n(l.spread)]);
        }
    }
    out.push(("dynamic_stiffness_linear.csv".into(), t.text));
    let mut t = Table::new(&[
        "clearance_m",
        "preload_n",
        "peak_f_hz",
        "peak_k_n_per_m",
        "max_k_n_per_m",
        "max_k_f_hz",
        "k_at_f_hz",
        "k_at_n_per_m",
        "k_elastic_at_n_per_m",
    ]);
    for c in &st.curves {
        t.row(&[
            n(c.clearance),
            n(c.preload),
            opt(c.peak.map(|p| p.0)),
            opt(c.peak.map(|p| p.1)),
            n(c.max_k.0),
            n(c.max_k.1),
            n(c.k_at.f),
            n(c.k_at.k),
            n(c.k_at.k_elastic),
        ]);
    }
    out.push(("table2.csv".into(), t.text));

    let b = &study.bode;
    let mut t = Table::new(&["f_hz", "magnitude_m_per_n", "phase_rad"]);
    for i in 0..b.f.len() {
        t.row(&[n(b.f[i]), n(b.magnitude[i]), n(b.phase[i])]);
    }
    out.push(("bode.csv".into(), t.text));

    let m = &study.modal;
    let mut t = Table::new(&[
        "mode",
        "f_hz",
        "zeta",
        "f_damped_hz",
        "rotational_kinetic_energy_share",
        "dominant_states",
    ]);
    for (i, md) in m.modal.modes.iter().enumerate() {
        let dom: Vec<String> = md
            .dominant
            .iter()
            .map(|(s, w)| format!("{s} {:.0}%", 100.0 * w))
            .collect();
        t.row(&[
            (i + 1).to_string(),
            n(md.f),
            n(md.zeta),
            n(md.f_damped),
            n(m.rotational_share.get(i).copied().unwrap_or(f64::NAN)),
            dom.join("; "),
        ]);
    }
    out.push(("modes.csv".into(), t.text));
    let mut t = Table::new(&["re_per_s", "im_per_s", "zero"]);
    for e in &m.modal.eigenvalues {
        let zero = m.modal.zero_eigenvalues.iter().any(|z| z == e);
        t.row(&[n(e[0]), n(e[1]), zero.to_string()]);
    }
    out.push(("eigenvalues.csv".into(), t.text));

    let mut t = Table::new(&[
        "grade",
        "sd_m",
        "load_n",
        "draws",
        "ratio_mean",
        "ratio_p05",
        "ratio_p95",
        "ratio_min",
        "delta_max_m",
        "paper_ratio",
    ]);
    let mut d = Table::new(&["grade", "sd_m", "load_n", "draw", "ratio"]);
    for c in study.errors.iter().chain(&study.errors_classes) {
        let g = crate::params::GRADES.iter().position(|x| x.0 == c.grade);
        let paper = crate::review::PAPER_TABLE3
            .iter()
            .find(|(l, _)| (*l - c.study.load).abs() < 1e-9)
            .and_then(|(_, r)| g.map(|g| r[g]));
        t.row(&[
            c.grade.into(),
            n(c.study.sd),
            n(c.study.load),
            c.study.ratios.len().to_string(),
            n(c.study.ratio_mean),
            n(c.study.ratio_p05),
            n(c.study.ratio_p95),
            n(c.study.ratio_min),
            n(c.study.delta_max),
            opt(paper),
        ]);
        for (j, r) in c.study.ratios.iter().enumerate() {
            d.row(&[
                c.grade.into(),
                n(c.study.sd),
                n(c.study.load),
                j.to_string(),
                n(*r),
            ]);
        }
    }
    out.push(("machining_errors.csv".into(), t.text));
    out.push(("machining_errors_draws.csv".into(), d.text));

    let l = &study.load_sharing;
    let mut t = Table::new(&[
        "case",
        "stream",
        "roller",
        "interface",
        "thread",
        "load_n",
        "roller_force_n",
        "load_sharing_coefficient",
    ]);
    for (name, c) in [("error_free", &l.nominal), ("worst_draw", &l.bad)] {
        let stream = c.stream.map_or(String::new(), |j| j.to_string());
        for k in 0..c.roller_forces.len() {
            for (side, loads) in [("screw", &c.screw[k]), ("nut", &c.nut[k])] {
                for (i, f) in loads.iter().enumerate() {
                    t.row(&[
                        name.into(),
                        stream.clone(),
                        (k + 1).to_string(),
                        side.into(),
                        i.to_string(),
                        n(*f),
                        n(c.roller_forces[k]),
                        n(c.coefficient),
                    ]);
                }
            }
        }
    }
    out.push(("load_sharing.csv".into(), t.text));

    if let Ok(net) = &study.network {
        let mut t = Table::new(&[
            "load_sharing",
            "mounting",
            "load_n",
            "thread",
            "z_m",
            "nut_load_n",
            "screw_load_n",
        ]);
        for p in &net.profiles {
            for (i, z) in p.z.iter().enumerate() {
                t.row(&[
                    p.sharing.clone(),
                    p.mounting.clone(),
                    n(p.load),
                    i.to_string(),
                    n(*z),
                    n(p.nut[i]),
                    n(p.screw[i]),
                ]);
            }
        }
        out.push(("thread_loads.csv".into(), t.text));
        let mut t = Table::new(&[
            "configuration",
            "load_n",
            "static_stiffness_n_per_m",
            "lift_off_n",
            "deflection_m",
        ]);
        for c in &net.curves {
            for ((f, k), x) in c.loads.iter().zip(&c.k).zip(&c.deflection) {
                t.row(&[c.label.clone(), n(*f), n(*k), opt(c.lift_off), n(*x)]);
            }
        }
        out.push(("network_stiffness.csv".into(), t.text));
        let mut t = Table::new(&["f_hz", "k_uniform_n_per_m", "k_elastic_n_per_m"]);
        for (j, f) in net.freqs.iter().enumerate() {
            t.row(&[n(*f), n(net.dynamic_uniform[j]), n(net.dynamic_elastic[j])]);
        }
        out.push(("network_dynamic.csv".into(), t.text));
    }

    let g = &study.bond_graph;
    let mut t = Table::new(&["id", "kind", "name", "detail", "region", "roller"]);
    for e in &g.elements {
        t.row(&[
            e.id.to_string(),
            e.kind.symbol().into(),
            e.name.clone(),
            e.detail.clone(),
            e.region.letter().into(),
            e.roller.map_or(String::new(), |r| (r + 1).to_string()),
        ]);
    }
    out.push(("bond_graph_elements.csv".into(), t.text));
    let mut t = Table::new(&["from", "to", "kind", "from_name", "to_name"]);
    for b in &g.bonds {
        t.row(&[
            b.from.to_string(),
            b.to.to_string(),
            format!("{:?}", b.kind).to_lowercase(),
            format!(
                "{} {}",
                g.elements[b.from].kind.symbol(),
                g.elements[b.from].name
            ),
            format!(
                "{} {}",
                g.elements[b.to].kind.symbol(),
                g.elements[b.to].name
            ),
        ]);
    }
    out.push(("bond_graph_bonds.csv".into(), t.text));

    let tr = &study.tornado;
    let mut t = Table::new(&[
        "parameter",
        "base_value",
        "factor",
        "static_stiffness_n_per_m",
        "first_axial_f_hz",
        "k_dyn_n_per_m",
    ]);
    t.row(&[
        "base".into(),
        String::new(),
        "1".into(),
        n(tr.base.static_stiffness),
        n(tr.base.first_axial_f),
        n(tr.base.k_dyn),
    ]);
    for r in &tr.rows {
        for (fac, m) in [(1.0 - tr.factor, &r.minus), (1.0 + tr.factor, &r.plus)] {
            t.row(&[
                r.parameter.into(),
                n(r.base_value),
                n(fac),
                n(m.static_stiffness),
                n(m.first_axial_f),
                n(m.k_dyn),
            ]);
        }
    }
    out.push(("tornado.csv".into(), t.text));

    if let Some(ds) = &study.design_space {
        let (points, limits) = design_space_csv(ds);
        out.push(("design_space.csv".into(), points));
        out.push(("design_space_limits.csv".into(), limits));
    }

    let mut t = Table::new(&["key", "value", "unit", "description"]);
    for p in params {
        t.row(&[
            p.key.clone(),
            p.value.clone(),
            p.unit.into(),
            p.description.into(),
        ]);
    }
    out.push(("parameters.csv".into(), t.text));

    let mut t = Table::new(&crate::review::COMPARISON_COLUMNS);
    for c in &study.comparisons {
        t.row(&[
            c.experiment.clone(),
            c.quantity.clone(),
            c.unit.into(),
            n(c.paper),
            opt(c.ours),
            opt(c.difference()),
            c.explanation.clone(),
        ]);
    }
    out.push(("comparison.csv".into(), t.text));
    out.extend(super::robust::csv(study));
    out.extend(super::frf::csv(&study.frf));
    out
}
