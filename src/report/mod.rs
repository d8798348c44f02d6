//! The design-review report (`report [--out DIR]`): one self-contained `index.html`, an SVG per
//! figure, the CSV behind every figure and `summary.json`.
//!
//! Data flows one way: [`crate::review`] runs the analyses on the library and returns a
//! [`Study`] of plain result structs; [`figures`], [`html`] and [`csv`] only format it; [`io`]
//! writes the directory whole or not at all. Nothing here simulates or solves.

pub mod cache;
pub mod compare;
pub mod csv;
pub mod error_tables;
pub mod figures;
pub mod frf;
pub mod html;
pub mod io;
pub mod ratings;
pub mod robust;

use crate::error::{Error, Result};
use crate::params::Params;
use crate::review::{self, FrictionRun, Settings, Study};
use indicatif::ProgressBar;
use serde_json::{json, Map, Value};
use std::path::Path;
use std::time::Instant;

/// One line of the parameter table.
#[derive(Debug, Clone)]
pub struct ParamRow {
    /// Config key (or the name of a derived quantity).
    pub key: String,
    /// Value as printed.
    pub value: String,
    /// SI unit.
    pub unit: &'static str,
    /// What it is, and where it comes from.
    pub description: &'static str,
}

/// Config keys with unit and description, in the order of the parameter table.
const PARAMETERS: [(&str, &str, &str); 56] = [
    ("d_s", "m", "screw pitch diameter (paper, Table 1)"),
    ("d_r", "m", "roller pitch diameter (paper)"),
    ("d_n", "m", "nut pitch diameter (paper)"),
    ("pitch", "m", "thread pitch (paper)"),
    (
        "starts_screw",
        "-",
        "starts of screw and nut n_S = n_N (paper)",
    ),
    (
        "threads_per_roller",
        "-",
        "engaged threads per roller and interface n (paper)",
    ),
    ("rollers", "-", "number of rollers N (paper)"),
    (
        "contact_angle",
        "rad",
        "contact angle alpha (not in the paper)",
    ),
    ("lead", "m", "lead L = n_S p (derived)"),
    ("helix_angle", "rad", "screw helix angle (derived)"),
    ("helix_angle_nut", "rad", "nut helix angle (derived)"),
    ("t", "-", "diameter ratio d_S / d_R (derived)"),
    ("clearance", "m", "unilateral clearance per flank b"),
    (
        "preload",
        "N",
        "internal preload per interface (replaces the clearance)",
    ),
    ("sd", "m", "machining-error standard deviation S_d"),
    ("seed", "-", "seed of the machining-error generator"),
    ("slide_roll", "-", "slide-roll ratio s"),
    (
        "screw_length",
        "m",
        "free screw length l (not in the paper)",
    ),
    ("youngs_modulus", "Pa", "Young's modulus (steel)"),
    ("poisson_ratio", "-", "Poisson's ratio (steel)"),
    ("density", "kg/m^3", "density (steel)"),
    (
        "nut_outer_diameter",
        "m",
        "nut outer diameter (not in the paper)",
    ),
    ("roller_length", "m", "roller length (not in the paper)"),
    ("load_mass", "kg", "load mass carried by the nut"),
    (
        "thrust_bearing_stiffness",
        "N/m",
        "thrust-bearing stiffness in series with K2 (0: rigid)",
    ),
    (
        "k_contact_screw",
        "N/m^1.5",
        "axial Hertz stiffness of one screw-roller flank K_S",
    ),
    (
        "k_contact_nut",
        "N/m^1.5",
        "axial Hertz stiffness of one roller-nut flank K_N",
    ),
    ("k_torsion", "N m/rad", "torsional stiffness K1"),
    ("k_compression", "N/m", "axial compression stiffness K2"),
    ("mass_nut", "kg", "nut mass"),
    ("mass_roller", "kg", "roller mass m_R"),
    ("mass_screw_axial", "kg", "lumped axial screw mass m_S"),
    ("inertia_screw", "kg m^2", "screw polar inertia I1"),
    ("inertia_roller", "kg m^2", "roller polar inertia J_R"),
    (
        "inertia_screw_eq",
        "kg m^2",
        "equivalent screw inertia J_eq (rollers reflected)",
    ),
    ("damping_ratio", "-", "damping ratio of the default dampers"),
    (
        "c_contact_screw",
        "N s/m",
        "damping of one screw-roller flank",
    ),
    ("c_contact_nut", "N s/m", "damping of one roller-nut flank"),
    ("c_torsion", "N m s/rad", "torsional damping c1"),
    ("c_compression", "N s/m", "axial screw damping c2"),
    (
        "damping_ramp",
        "m",
        "penetration over which flank damping ramps in",
    ),
    ("friction", "-", "friction on"),
    ("lugre_vs", "m/s", "Stribeck velocity v_s (paper)"),
    ("lugre_k0", "N/m", "bristle stiffness k0 (paper)"),
    ("lugre_k1", "N s/m", "bristle damping k1 (paper)"),
    ("lugre_k2", "N s/m", "viscous friction k2 (paper)"),
    ("mu_c", "-", "Coulomb friction coefficient (paper)"),
    ("mu_s", "-", "static friction coefficient (paper)"),
    ("mu_r", "-", "rolling-resistance coefficient"),
    (
        "normal_force_floor",
        "N",
        "normal-force floor of the LuGre regularisation",
    ),
    (
        "omega_sign",
        "rad/s",
        "speed of the tanh sign regularisation of rolling resistance",
    ),
    (
        "k2_eff",
        "N/m",
        "K2 in series with the thrust bearing (derived)",
    ),
    ("m_nut_total", "kg", "nut plus load mass m_N (derived)"),
    ("shear_modulus", "Pa", "shear modulus G (derived)"),
    (
        "rollers_times_threads",
        "-",
        "threads per interface N n (derived)",
    ),
    ("states", "-", "state-vector length 6 + 3N (derived)"),
];

fn value_text(v: &Value) -> String {
    match v {
        Value::Number(x) => x.to_string(),
        Value::Bool(b) => b.to_string(),
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        other => other.to_string(),
    }
}

/// The resolved parameter set as table rows (every config key, then derived quantities).
pub fn parameter_rows(p: &Params, states: usize) -> Vec<ParamRow> {
    let inputs = serde_json::to_value(p.to_inputs()).unwrap_or(Value::Null);
    let derived: Map<String, Value> = [
        ("k2_eff", json!(p.k2_eff)),
        ("m_nut_total", json!(p.m_nut_total)),
        ("shear_modulus", json!(p.shear_modulus_pa)),
        ("rollers_times_threads", json!(p.rollers() * p.threads())),
        ("states", json!(states)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let mut rows: Vec<ParamRow> = PARAMETERS
        .iter()
        .filter_map(|&(key, unit, description)| {
            let v = inputs.get(key).or_else(|| derived.get(key))?;
            Some(ParamRow {
                key: key.to_string(),
                value: value_text(v),
                unit,
                description,
            })
        })
        .collect();
    // Keys added to the inputs later still appear, without a description.
    if let Value::Object(m) = &inputs {
        for (k, v) in m {
            if !PARAMETERS.iter().any(|p| p.0 == k) {
                rows.push(ParamRow {
                    key: k.clone(),
                    value: value_text(v),
                    unit: "",
                    description: "",
                });
            }
        }
    }
    rows
}

/// Key of a number in summary.json: shortest decimal form.
/// The name of a dynamic-stiffness design in figures and tables: `b = 0.01 mm` for a
/// clearance, `preload 1.5 kN` for a preloaded screw (a preload replaces the clearance).
pub(crate) fn design_label(clearance_m: f64, preload_n: f64) -> String {
    if preload_n > 0.0 {
        format!("preload {} kN", figures::sig4(preload_n * 1e-3))
    } else {
        format!("b = {} mm", figures::sig4(clearance_m * 1e3))
    }
}

fn key(v: f64) -> String {
    let s = format!("{:.6}", v);
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn finite(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// summary.json: the headline numbers.
pub fn summary(s: &Study, figures: &[String], runtime_s: f64) -> Value {
    let mut m = s.params.echo().to_map();
    m.insert("step_rel_error".into(), finite(s.step.full.rel_error));
    m.insert("step_rise_time".into(), finite(s.step.full.rise_time));
    let fr = |runs: &[FrictionRun], k: fn(&FrictionRun) -> f64| -> Value {
        Value::Object(
            runs.iter()
                .map(|r| (key(k(r)), finite(r.run.response_time)))
                .collect(),
        )
    };
    m.insert("friction_speed".into(), fr(&s.friction.speeds, |r| r.omega));
    m.insert(
        "friction_slide_roll".into(),
        fr(&s.friction.slide_rolls, |r| r.slide_roll),
    );
    let t2: Map<String, Value> = s
        .stiffness
        .curves
        .iter()
        .map(|c| {
            (
                if c.preload > 0.0 {
                    format!("preload_{}kN", key(c.preload * 1e-3))
                } else {
                    format!("{}mm", key(c.clearance * 1e3))
                },
                json!({
                    "clearance": c.clearance,
                    "preload": c.preload,
                    "peak_f": c.peak.map(|p| p.0),
                    "max_k": c.max_k.0,
                    "max_k_f": c.max_k.1,
                    "k_500": c.k_at.k,
                    "k_elastic_500": c.k_at.k_elastic,
                    "unconverged_points": c.points.iter().filter(|q| !q.converged).count(),
                }),
            )
        })
        .collect();
    m.insert("table2".into(), Value::Object(t2));
    m.insert("frf".into(), frf::summary(&s.frf));
    let mut t3 = Map::new();
    for c in &s.errors {
        let g = t3.entry(c.grade.to_string()).or_insert_with(|| json!({}));
        if let Value::Object(g) = g {
            g.insert(
                key(c.study.load),
                json!({
                    "sd": c.study.sd,
                    "ratio_mean": c.study.ratio_mean,
                    "ratio_p05": c.study.ratio_p05,
                    "ratio_p95": c.study.ratio_p95,
                    "delta_max": c.study.delta_max,
                }),
            );
        }
    }
    m.insert("table3".into(), Value::Object(t3));
    let modes: Vec<Value> = s
        .modal
        .modal
        .modes
        .iter()
        .take(5)
        .map(|md| json!({"f": md.f, "zeta": md.zeta}))
        .collect();
    m.insert("modes".into(), Value::Array(modes));
    m.insert(
        "first_axial_mode".into(),
        s.modal
            .first_axial
            .map(|i| {
                let md = &s.modal.modal.modes[i];
                json!({"f": md.f, "zeta": md.zeta})
            })
            .unwrap_or(Value::Null),
    );
    m.insert(
        "static_stiffness".into(),
        finite(s.modal.static_stiffness_equilibrium),
    );
    m.insert("operating_load".into(), json!(s.modal.mean_load));
    m.insert(
        "operating_point".into(),
        s.operating.as_ref().map_or(Value::Null, |o| json!(o)),
    );
    m.insert(
        "optimum".into(),
        match &s.optimum {
            Ok(o) => {
                let j = o.to_json();
                let pick: Map<String, Value> = [
                    "branch",
                    "clearance",
                    "preload",
                    "stiffness",
                    "active_constraints",
                    "duals",
                    "verified_stiffness",
                ]
                .iter()
                .map(|k| (k.to_string(), j.get(*k).cloned().unwrap_or(Value::Null)))
                .collect();
                Value::Object(pick)
            }
            Err(_) => Value::Null,
        },
    );
    if let Err(e) = &s.optimum {
        m.insert("optimum_error".into(), json!(e));
    }
    m.insert(
        "robust".into(),
        s.robust.as_ref().map_or(Value::Null, robust::summary),
    );
    if let Err(e) = &s.robust {
        m.insert("robust_error".into(), json!(e));
    }
    if let Ok(net) = &s.network {
        let lf = |sharing: &str, mounting: &str| {
            net.profiles
                .iter()
                .rfind(|p| p.sharing == sharing && p.mounting == mounting)
                .map(|p| json!({"load": p.load, "load_factor_nut": p.load_factor_nut, "load_factor_screw": p.load_factor_screw}))
        };
        m.insert(
            "thread_network".into(),
            json!({
                "load_sharing": s.params.inputs.load_sharing.name(),
                "mounting": s.params.inputs.mounting.name(),
                "uniform": lf("uniform", "same_end"),
                "elastic_same_end": lf("elastic", "same_end"),
                "elastic_opposite_ends": lf("elastic", "opposite_ends"),
                "preload_methods": net.methods,
            }),
        );
    }
    m.insert(
        "ratings".into(),
        s.ratings
            .as_ref()
            .map_or(Value::Null, |r| ratings::json(r, false)),
    );
    if let Err(e) = &s.ratings {
        m.insert("ratings_error".into(), json!(e));
    }
    m.insert("warnings".into(), json!(s.warnings));
    m.insert("figures".into(), json!(figures));
    m.insert("runtime_s".into(), json!(runtime_s));
    Value::Object(m)
}

/// Extra progress units for writing the outputs.
const OUTPUT_UNITS: u64 = 3;

/// The report command: checks `out`, runs the design-review campaign of [`crate::review`] for
/// `params` with `settings` (normally [`Settings::for_params`]), and renders it into `out`
/// (built aside and swapped in at the end); returns the summary. `pb` shows progress (hidden
/// when quiet or not a terminal).
pub fn generate(
    params: &Params,
    settings: &Settings,
    out: &Path,
    pb: &ProgressBar,
) -> Result<Value> {
    let t0 = Instant::now();
    let staging = io::Staging::new(out)?;
    pb.set_length(settings.work_units(params) + OUTPUT_UNITS);
    pb.set_position(0);
    let st = review::run(params, settings, pb)?;
    if std::env::var_os("ROLLERSCREW_TIMINGS").is_some() {
        for (name, t) in &st.timings_s {
            eprintln!("rollerscrew: timing: {name} {t:.2} s");
        }
    }
    write(&st, staging, t0, pb)
}

/// [`generate`] through the result cache ([`cache`]): with `use_cache`, a report of the same
/// inputs and program is copied from the cache (its run time replaced by this run's) instead of
/// computed, and a computed one is stored there. Returns the summary and whether it was a hit.
pub fn generate_cached(
    params: &Params,
    settings: &Settings,
    out: &Path,
    pb: &ProgressBar,
    use_cache: bool,
) -> Result<(Value, bool)> {
    let t0 = Instant::now();
    let key = if use_cache {
        cache::key(params, settings)
    } else {
        None
    };
    if let Some((files, old_runtime)) = key.as_deref().and_then(cache::load) {
        let staging = io::Staging::new(out)?;
        let runtime = t0.elapsed().as_secs_f64();
        let mut sum = Value::Null;
        for (name, bytes) in files {
            match name.as_str() {
                "index.html" => {
                    let text = String::from_utf8_lossy(&bytes).replacen(
                        &old_runtime,
                        &cache::runtime_text(runtime),
                        1,
                    );
                    staging.write(&name, text.as_bytes())?;
                }
                "summary.json" => {
                    sum = serde_json::from_slice(&bytes)
                        .map_err(|e| Error::bad("report cache", e.to_string()))?;
                    sum["runtime_s"] = Value::from(runtime);
                    let text = serde_json::to_string_pretty(&sum)
                        .map_err(|e| Error::bad("report", e.to_string()))?;
                    staging.write(&name, format!("{text}\n").as_bytes())?;
                }
                _ => staging.write(&name, &bytes)?,
            }
        }
        staging.commit()?;
        return Ok((sum, true));
    }
    let sum = generate(params, settings, out, pb)?;
    if let Some(k) = key {
        let rt = cache::runtime_text(sum["runtime_s"].as_f64().unwrap_or(f64::NAN));
        if let Err(e) = cache::store(&k, out, &rt) {
            eprintln!("rollerscrew: warning: report cache: not stored ({e})");
        }
    }
    Ok((sum, false))
}

/// Renders a finished study into `staging` and swaps it in: figures, CSV, index.html and
/// summary.json. `t0` is when the run started (for the runtime it reports).
pub fn write(st: &Study, staging: io::Staging, t0: Instant, pb: &ProgressBar) -> Result<Value> {
    let params = &st.params;
    pb.set_message("figures");
    let figs = figures::all(st)?;
    pb.inc(1);
    pb.set_message("writing");
    for f in &figs {
        staging.write(&f.file, f.svg.as_bytes())?;
    }
    let rows = parameter_rows(params, st.states);
    for (name, text) in csv::all(st, &rows) {
        staging.write(&name, text.as_bytes())?;
    }
    pb.inc(1);
    let runtime = t0.elapsed().as_secs_f64();
    let html = html::index(st, &rows, runtime);
    let names: Vec<String> = figs.iter().map(|f| f.file.clone()).collect();
    for n in &names {
        if !html.contains(&format!("src=\"{n}\"")) {
            return Err(Error::bad(
                "report",
                format!("figure {n} is not referenced by index.html"),
            ));
        }
    }
    staging.write("index.html", html.as_bytes())?;
    let sum = summary(st, &names, runtime);
    let text =
        serde_json::to_string_pretty(&sum).map_err(|e| Error::bad("report", e.to_string()))?;
    staging.write("summary.json", format!("{text}\n").as_bytes())?;
    staging.commit()?;
    pb.inc(1);
    Ok(sum)
}
