//! One function per command: run the analysis, return its JSON object and a human summary.

use crate::error::{Error, Result};
use crate::experiments::step;
use crate::params::Params;
use serde_json::{json, Map, Value};

/// A command's JSON object and human summary.
pub type Out = (Map<String, Value>, String);

pub fn object(v: Value) -> Map<String, Value> {
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

/// `params`: the resolved set (a valid config), and beside its keys the same values split into
/// `inputs` (given or defaulted) and `derived` (computed from the others: a key the config may
/// override, absent from it), with a `units` map of every key (issue 26 item 7).
pub fn params(p: &Params) -> Result<Out> {
    let bad = |e: serde_json::Error| Error::bad("params", e.to_string());
    let v = serde_json::to_value(p.to_inputs()).map_err(bad)?;
    let given = object(serde_json::to_value(&p.given).map_err(bad)?);
    let text = toml::to_string(p.to_inputs()).map_err(|e| Error::bad("params", e.to_string()))?;
    let mut m = object(v);
    let (mut inputs, mut derived, mut units) = (Map::new(), Map::new(), Map::new());
    for (k, val) in &m {
        if given.contains_key(k) {
            inputs.insert(k.clone(), val.clone());
        } else {
            derived.insert(k.clone(), val.clone());
        }
        match (val, crate::params::units::unit(k)) {
            (Value::Object(table), _) => {
                let t: Map<String, Value> = table
                    .keys()
                    .filter_map(|tk| {
                        crate::params::units::table_unit(tk).map(|u| (tk.clone(), json!(u)))
                    })
                    .collect();
                units.insert(k.clone(), Value::Object(t));
            }
            (_, Some(u)) => {
                units.insert(k.clone(), json!(u));
            }
            (_, None) => {}
        }
    }
    m.insert("inputs".into(), Value::Object(inputs));
    m.insert("derived".into(), Value::Object(derived));
    m.insert("units".into(), Value::Object(units));
    Ok((m, text))
}

/// `kinematics`.
pub fn kinematics(p: &Params, omega: f64) -> Result<Out> {
    let k = p.kinematics();
    let v = k.velocities(omega);
    let m = object(json!({
        "omega_s": omega,
        "t": k.t,
        "lead": k.lead_m,
        "omega_e": v.omega_e,
        "omega_r": v.omega_r,
        "omega_roller_abs": v.omega_roller_abs,
        "v_nut": v.v_nut,
    }));
    let s = format!(
        "omega_S {omega} rad/s: omega_e {:.4} rad/s, omega_R {:.4} rad/s, v {:.6} m/s",
        v.omega_e, v.omega_r, v.v_nut
    );
    Ok((m, s))
}

/// `step`.
pub fn step(p: &Params, omega: f64, load: f64, t_end: Option<f64>, ramp: f64) -> Result<Out> {
    let r = step::study(p, omega, load, t_end, ramp, 2001)?;
    let m = object(json!({
        "omega": omega,
        "load": load,
        "t_end": r.t_end,
        "ramp": ramp,
        "steady_mean_velocity": r.steady_mean_velocity,
        "kinematic_velocity": r.kinematic_velocity,
        "rigid_steady_velocity": r.rigid_steady_velocity,
        "rel_error": r.rel_error,
        "rise_time": r.rise_time,
        "rms_difference": r.rms_difference,
        "steps": r.stats.steps,
        "rhs_evals": r.stats.rhs_evals,
    }));
    let s = format!(
        "steady mean nut velocity {:.6} m/s, kinematic {:.6} m/s (rel. error {:.2e}), rise time {:.3e} s",
        r.steady_mean_velocity, r.kinematic_velocity, r.rel_error, r.rise_time
    );
    Ok((m, s))
}

/// `friction`.
pub fn friction(p: &Params, omega: f64, load: f64, t_end: Option<f64>) -> Result<Out> {
    let r = crate::experiments::friction::study(p, omega, load, t_end, 4.0)?;
    let m = object(json!({
        "omega": omega,
        "load": load,
        "t_end": r.t_end,
        "response_time": r.response_time,
        "steady_friction": r.steady_friction,
        "peak_friction": r.peak_friction,
        "predicted_response_time": r.predicted_response_time,
        "steps": r.stats.steps,
    }));
    let s = format!(
        "friction response time {:.4} s (prediction 3 mu_c F_n / (k0 v_SR) = {:.4} s), steady {:.2} N, peak {:.2} N",
        r.response_time, r.predicted_response_time, r.steady_friction, r.peak_friction
    );
    Ok((m, s))
}

/// The bar every command's [`progress`] returns while one is installed (the Python package's
/// progress callback reads its position, length and message from another thread; issue 30).
static OBSERVED: std::sync::Mutex<Option<indicatif::ProgressBar>> = std::sync::Mutex::new(None);

/// Installs `pb` (normally hidden) as the bar of every following command, or removes it
/// (`None`): a caller that runs commands through [`super::run_json`] follows their progress.
pub fn observe_progress(pb: Option<indicatif::ProgressBar>) {
    if let Ok(mut slot) = OBSERVED.lock() {
        *slot = pb;
    }
}

/// A progress bar on stderr when it is a terminal (hidden otherwise), or the installed bar
/// of [`observe_progress`].
pub fn progress(len: u64, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if let Some(pb) = OBSERVED.lock().ok().and_then(|s| s.clone()) {
        pb.reset();
        pb.set_length(len);
        return pb;
    }
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed}")
    {
        pb.set_style(style);
    }
    pb
}

/// `stiffness`.
pub fn stiffness(
    p: &Params,
    freqs: &[f64],
    amplitude: f64,
    mean: f64,
    max_cycles: Option<usize>,
    sweep: Option<crate::experiments::stiffness::SweepDirection>,
) -> Result<Out> {
    use crate::experiments::stiffness as st;
    let setup = st::StiffnessSetup {
        amplitude_n: amplitude,
        mean_n: mean,
        ..Default::default()
    };
    let pb = progress(freqs.len() as u64, false);
    pb.set_message("stiffness");
    let sw = st::study_swept(p, freqs, &setup, max_cycles, sweep, Some(&pb));
    pb.finish_and_clear();
    Ok(stiffness_out(amplitude, mean, &sw?))
}

/// The `stiffness` object and summary of a sweep (the unsharded run and `merge` alike).
pub fn stiffness_out(amplitude: f64, mean: f64, sw: &crate::experiments::stiffness::Sweep) -> Out {
    let pts = &sw.points;
    let m = object(json!({
        "amplitude": amplitude,
        "mean_load": mean,
        "points": pts,
        "peak_f": sw.peak.map(|p| p.0),
        "peak_k": sw.peak.map(|p| p.1),
        "max_k": sw.max_k,
        "unconverged": sw.unconverged,
    }));
    let mut s = String::from("f (Hz)      k (N/um)  k_el (N/um)  phase (rad)  cycles\n");
    for q in pts {
        s += &format!(
            "{:<10.1}  {:>8.2}  {:>11.2}  {:>11.4}  {}{}\n",
            q.f,
            q.k * 1e-6,
            q.k_elastic * 1e-6,
            q.phase,
            q.cycles,
            if q.converged { "" } else { " (cycle limit)" }
        );
    }
    (m, s)
}

/// `frf`: the harmonic-balance branch.
pub fn frf(p: &Params, setup: &crate::hb::prs::FrfSetup) -> Result<Out> {
    let r = crate::hb::prs::study(p, setup)?;
    let m = object(json!({
        "amplitude": setup.amplitude_n,
        "mean_load": setup.mean_n,
        "points": r.points,
        "at": r.at,
        "folds": r.folds,
        "h_converged": r.h_converged,
        "h_change": r.h_change,
        "harmonics": r.harmonics,
        "converged": r.converged,
        "reason": r.reason,
        "breaks": r.breaks,
        "gaps": r.gaps,
    }));
    let mut s = String::from("f (Hz)      k (N/um)  phase (rad)  stable  max |mu|\n");
    for q in &r.points {
        s += &format!(
            "{:<10.2}  {:>8.2}  {:>11.4}  {:>6}  {:.4}\n",
            q.f,
            q.k * 1e-6,
            q.phase,
            match q.stable {
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            },
            q.max_multiplier
        );
    }
    for f in &r.folds {
        s += &format!("fold at {:.2} Hz, k = {:.2} N/um\n", f.f, f.k * 1e-6);
    }
    s += &format!(
        "H = {} ({}), branch {}\n",
        r.harmonics,
        if r.h_converged {
            "converged"
        } else {
            "not converged"
        },
        match &r.reason {
            None => "complete".to_string(),
            Some(why) => format!("stopped: {why}"),
        }
    );
    Ok((m, s))
}

/// `errors`.
pub fn errors(p: &Params, load: f64, samples: usize) -> Result<Out> {
    if load == 0.0 {
        return Err(Error::bad(
            "--load",
            "0 N gives no flank penetration to compare",
        ));
    }
    let r = crate::experiments::errors::study(p, load, samples)?;
    Ok(errors_out(samples, &r))
}

/// The `errors` object and summary of a study (the unsharded run and `merge` alike).
pub fn errors_out(samples: usize, r: &crate::experiments::errors::ErrorStudy) -> Out {
    let m = object(json!({
        "load": r.load,
        "samples": samples,
        "ratio_mean": r.ratio_mean,
        "ratio_p05": r.ratio_p05,
        "ratio_p95": r.ratio_p95,
        "ratio_min": r.ratio_min,
        "delta_max": r.delta_max,
    }));
    let s = format!(
        "delta_emax / delta_max over {samples} draws: mean {:.4}, 5-95 % [{:.4}, {:.4}], delta_max {:.3e} m",
        r.ratio_mean, r.ratio_p05, r.ratio_p95, r.delta_max
    );
    (m, s)
}

/// `loads`: the thread network's load distribution at one load, and with `curve` the
/// load-deflection curve over `(lo, hi, n)` loads (N).
pub fn loads(p: &Params, load: f64, curve: Option<(f64, f64, usize)>) -> Result<Out> {
    let r = crate::network::loads(p, load)?;
    // The lift-off load once per command (a bisection over network solves), not per curve point.
    let lift_off_load = crate::network::life::lift_off(p)?;
    let inp = &p.inputs;
    let finite = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    let mut m = object(json!({
        "load": load,
        "threads": r.threads,
        "rollers": r.rollers,
        "load_sharing_coefficient": finite(r.load_sharing_coefficient),
        "load_factor_screw": finite(r.load_factor_screw),
        "load_factor_nut": finite(r.load_factor_nut),
        "static_stiffness": r.static_stiffness,
        "network_stiffness": r.network_stiffness,
        "deflection": r.displacement,
        "network_deflection": r.network_deflection,
        "preload_deflection": r.preload_deflection,
        "max_penetration": r.max_penetration,
        "unloaded_threads": r.unloaded_threads,
        "lifted_off": r.lifted_off,
        "lift_off_load": lift_off_load,
        "load_sharing": inp.load_sharing.name(),
        "mounting": inp.mounting.name(),
        "preload_method": inp.preload_method.name(),
    }));
    if let Some(why) = &r.stiffness_reason {
        m.insert("static_stiffness_reason".into(), json!(why));
    }
    if r.load_factor_screw.is_nan() {
        m.insert(
            "load_factor_reason".into(),
            json!("no thread carries load, so there is no mean to divide by"),
        );
    }
    if let Some((lo, hi, n)) = curve {
        let loads: Vec<f64> = (0..n)
            .map(|j| lo + (hi - lo) * j as f64 / (n.max(2) - 1) as f64)
            .collect();
        let points: Vec<Value> = loads
            .iter()
            .map(|&f| {
                crate::network::loads(p, f).map(|q| {
                    json!({
                        "load": f,
                        "deflection": q.displacement,
                        "static_stiffness": q.static_stiffness,
                        "lifted_off": q.lifted_off,
                        "unloaded_threads": q.unloaded_threads,
                    })
                })
            })
            .collect::<Result<_>>()?;
        m.insert("curve".into(), json!(points));
    }
    let factor = |v: f64| {
        if v.is_finite() {
            format!("{v:.4}")
        } else {
            "n/a (no thread loaded)".into()
        }
    };
    let idle = if r.unloaded_threads > 0 {
        format!(
            "; {} of {} thread pairs carry nothing",
            r.unloaded_threads,
            r.threads.len()
        )
    } else {
        String::new()
    };
    let lift = match (r.lifted_off, lift_off_load) {
        (Some(true), Some(l)) => format!(
            "; the preload is lost at this load (every opposing flank unloaded from {:.4} kN on)",
            l * 1e-3
        ),
        (Some(false), Some(l)) => format!(
            "; preload held (every opposing flank unloads at {:.4} kN)",
            l * 1e-3
        ),
        _ => String::new(),
    } + &idle;
    let s = format!(
        "{load} N ({}, {}, {}): load factor screw {}, nut {}; load sharing among the rollers {}; static stiffness {:.4e} N/m; deflection {:.4e} m from the unloaded assembly{lift}",
        inp.load_sharing.name(),
        inp.mounting.name(),
        inp.preload_method.name(),
        factor(r.load_factor_screw),
        factor(r.load_factor_nut),
        factor(r.load_sharing_coefficient),
        r.static_stiffness,
        r.displacement
    );
    Ok((m, s))
}

/// One warning line on stderr per state whose Jacobian stencil sat on a contact kink.
fn warn_kinks(kinks: &[String]) {
    for k in kinks {
        eprintln!("rollerscrew: warning: the Jacobian stencil of {k} sits on a contact kink");
    }
}

/// `linearise`.
pub fn linearise(p: &Params, mean: f64, omega: f64) -> Result<Out> {
    let a = match crate::linear::operating::analyse(p, mean, omega) {
        Ok(a) => a,
        // No thread touches at this mean load (a clearance at zero mean): there is no linear
        // model; the result says so instead of failing, and points to the nonlinear answer.
        Err(Error::NoStiffness(why)) => {
            let m = object(json!({
                "mean_load": mean,
                "omega": omega,
                "linear_available": false,
                "linear_reason": why,
                "modes": [],
                "zero_eigenvalues": [],
                "eigenvalues": [],
                "static_stiffness": 0.0,
                "static_stiffness_equilibrium": 0.0,
                "kinks": [],
            }));
            let s = format!(
                "linear model not available at {mean} N: {why}; the nonlinear response is \
                 `stiffness --freqs ... --amplitude F0` (or `compare`, which shows both)"
            );
            return Ok((m, s));
        }
        Err(e) => return Err(e),
    };
    warn_kinks(&a.point.lin.kinks);
    let modal = &a.modal;
    let m = object(json!({
        "mean_load": mean,
        "omega": omega,
        "modes": modal.modes,
        "zero_eigenvalues": modal.zero_eigenvalues,
        "eigenvalues": modal.eigenvalues,
        "static_stiffness": a.static_stiffness(),
        "static_stiffness_equilibrium": a.point.static_stiffness,
        "kinks": a.point.lin.kinks,
        "linear_available": true,
        "linear_reason": Value::Null,
    }));
    let mut s = format!(
        "static stiffness 1/G(0) = {:.4e} N/m (equilibrium solver {:.4e} N/m)\n  f (Hz)      zeta     dominant states\n",
        a.static_stiffness(),
        a.point.static_stiffness
    );
    for md in &modal.modes {
        let dom: Vec<String> = md
            .dominant
            .iter()
            .map(|(n, w)| format!("{n} {:.0}%", 100.0 * w))
            .collect();
        s += &format!("{:>9.1}  {:>8.4}   {}\n", md.f, md.zeta, dom.join(", "));
    }
    s += &format!(
        "  {} zero eigenvalues (bristle invariants, motor angle) listed apart",
        modal.zero_eigenvalues.len()
    );
    Ok((m, s))
}

/// `compare`.
pub fn compare(p: &Params, freqs: &[f64], amplitude: f64, mean: f64) -> Result<Out> {
    let pb = progress(freqs.len() as u64, false);
    pb.set_message("compare");
    let c = crate::experiments::compare::compare(p, freqs, amplitude, mean, Some(&pb));
    pb.finish_and_clear();
    let c = c?;
    warn_kinks(&c.kinks);
    let num = |v: Option<f64>, scale: f64, w: usize| match v {
        Some(v) => format!("{:>w$.3}", v * scale),
        None => format!("{:>w$}", "n/a"),
    };
    let mut s =
        String::from("f (Hz)      k_linear (N/um)  k_nonlinear (N/um)  difference  linear valid\n");
    for q in &c.points {
        s += &format!(
            "{:<10.1}  {}  {:>18.3}  {}  {}\n",
            q.f,
            num(q.k_linear, 1e-6, 15),
            q.k_nonlinear * 1e-6,
            match q.difference {
                Some(d) => format!("{:>+9.2} %", 100.0 * d),
                None => format!("{:>11}", "n/a"),
            },
            if q.linear_valid { "yes" } else { "no" }
        );
    }
    if let Some(why) = &c.linear_reason {
        s += &format!("linear model not available: {why}\n");
    }
    let m = object(json!({
        "amplitude": amplitude,
        "mean_load": mean,
        "points": c.points,
        "linear_available": c.linear_reason.is_none(),
        "linear_reason": c.linear_reason,
        "linear_validity": crate::experiments::compare::LINEAR_VALIDITY,
    }));
    Ok((m, s))
}

/// `optimise`: the stiffest clearance or preload under `[design_limits]`.
pub fn optimise(p: &Params, verify: bool) -> Result<Out> {
    let r = crate::optimise::methods::choose(p, verify)?;
    Ok((r.to_json(), r.summary()))
}

/// `report`: the design-review report (figures, tables, CSV, summary.json) written to `out`.
pub fn report(
    p: &Params,
    out: &std::path::Path,
    quiet: bool,
    frf_branches: bool,
    use_cache: bool,
) -> Result<Out> {
    let pb = progress(1, quiet);
    pb.set_message("report");
    let settings = crate::review::Settings {
        frf_branches,
        ..crate::review::Settings::for_params(p)
    };
    let r = crate::report::generate_cached(p, &settings, out, &pb, use_cache);
    pb.finish_and_clear();
    let (summary, hit) = r?;
    if hit {
        eprintln!(
            "rollerscrew: report from the result cache ({}; --no-cache recomputes)",
            crate::report::cache::dir().map_or(String::new(), |d| d.display().to_string())
        );
    }
    // One stderr line per analysis that did not settle; the report is written all the same.
    if let Some(list) = summary["warnings"].as_array() {
        for w in list {
            eprintln!(
                "rollerscrew: warning: {}: {}",
                w["analysis"].as_str().unwrap_or("?"),
                w["reason"].as_str().unwrap_or("?")
            );
        }
    }
    let s = format!(
        "report written to {} in {:.1} s",
        out.display(),
        summary["runtime_s"].as_f64().unwrap_or(f64::NAN)
    );
    Ok((object(summary), s))
}

/// `report --compare A B`: the designs side by side in `out` (issue 26 item 9).
pub fn report_compare(designs: &[(String, Params)], out: &std::path::Path) -> Result<Out> {
    let t0 = std::time::Instant::now();
    let staging = crate::report::io::Staging::new(out)?;
    let c = crate::review::compare::compare(designs)?;
    let v = crate::report::compare::write(&c, staging, t0.elapsed().as_secs_f64())?;
    let names: Vec<&str> = designs.iter().map(|(n, _)| n.as_str()).collect();
    let s = format!(
        "comparison of {} written to {} in {:.1} s",
        names.join(" and "),
        out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok((object(v), s))
}

/// `fmu`: writes the FMU and describes it.
pub fn fmu(p: &Params, out: &std::path::Path, library: Option<&std::path::Path>) -> Result<Out> {
    let e = crate::fmu::export(p, out, library)?;
    let text = format!(
        "wrote {} ({} bytes, FMI 2.0 co-simulation, {}): inputs {}; outputs {}",
        e.path,
        e.bytes,
        e.platform,
        e.inputs.join(", "),
        e.outputs.join(", ")
    );
    let v = serde_json::to_value(&e).map_err(|err| Error::bad("fmu", err.to_string()))?;
    Ok((object(v), text))
}

/// `ratings`: the contract's keys (SI apart from `life_hours` and `critical_speed_rpm`) and the
/// figures behind them, every flank's contact included.
pub fn ratings(p: &Params, duty: &crate::ratings::duty::Duty) -> Result<Out> {
    let r = crate::ratings::ratings(p, duty)?;
    let e = &r.efficiency;
    let mut m = object(crate::report::ratings::json(&r, true));
    m.insert(
        "duty".into(),
        json!(duty
            .steps
            .iter()
            .map(|s| json!({"load_n": s.load_n, "share": s.share, "speed_rpm": s.speed_rpm}))
            .collect::<Vec<_>>()),
    );
    let mut text = format!(
        "C_a {:.1} kN ({}), C_0a {:.1} kN ({}), C_a/C_0a {:.3}\n\
         equivalent load {:.3} kN: life {:.3e} rev, {:.0} h, {:.0} km at {:.0} % reliability \
         (catalogue formula {:.3e} rev)\n\
         peak contact pressure {:.3} GPa{}; s0 = {:.2}\n\
         buckling {:.1} kN (margin {:.2}), critical speed {:.0} rpm (speed margin {:.2})\n\
         efficiency forward {:.3}, backward {:.3} ({}back-drives)\n",
        r.dynamic_load_rating * 1e-3,
        if r.catalogue_dynamic_load_rating.is_some() {
            "catalogue"
        } else {
            "computed"
        },
        r.static_load_rating * 1e-3,
        if r.catalogue_static_load_rating.is_some() {
            "catalogue"
        } else {
            "computed"
        },
        r.rating_ratio,
        r.equivalent_load * 1e-3,
        r.life_rev,
        r.life_hours,
        r.life_km,
        r.reliability * 100.0,
        r.catalogue_life_rev,
        r.max_contact_pressure * 1e-9,
        r.max_contact
            .map_or(" (no flank loaded)".to_string(), |w| format!(
                " at the {} interface, roller {}, thread {}",
                w.interface, w.roller, w.thread
            )),
        r.static_safety,
        r.shaft.buckling_load_n * 1e-3,
        r.buckling_margin,
        r.shaft.critical_speed_rpm,
        r.speed_margin,
        e.forward,
        e.backward,
        if e.back_drives { "" } else { "does not " },
    );
    for c in &r.checks {
        text.push_str(&format!(
            "  {:<22} {:>12.4e}  limit {:>12.4e}  {}\n",
            c.name,
            c.value,
            c.limit,
            if c.pass { "pass" } else { "FAIL" }
        ));
    }
    Ok((m, text))
}
