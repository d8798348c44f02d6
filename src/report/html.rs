//! index.html: one self-contained page (inline style, figures referenced by relative path).

use super::figures::sig4;
use super::ParamRow;
use crate::review::Study;
use std::fmt::Write;

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number with `sig` significant digits, plain for moderate magnitudes.
pub fn num(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..6).contains(&e) {
        let dec = (sig as i32 - 1 - e).max(0) as usize;
        format!("{v:.dec$}")
    } else {
        format!("{:.*}e{e}", sig.saturating_sub(1), v / 10f64.powi(e))
    }
}

pub(crate) fn figure(
    out: &mut String,
    id: &str,
    file: &str,
    title: &str,
    caption: &str,
    csvs: &[&str],
) {
    let links: Vec<String> = csvs
        .iter()
        .map(|c| format!("<a href=\"{c}\">{c}</a>"))
        .collect();
    let _ = writeln!(
        out,
        "<figure id=\"{id}\"><img src=\"{file}\" alt=\"{t}\"><figcaption><b>{t}.</b> {caption} \
         <span class=\"data\">Data: {}</span></figcaption></figure>",
        links.join(", "),
        t = esc(title),
    );
}

pub(crate) fn table(out: &mut String, id: &str, header: &[&str], rows: &[Vec<String>]) {
    let _ = write!(out, "<table id=\"{id}\"><thead><tr>");
    for h in header {
        let _ = write!(out, "<th>{}</th>", esc(h));
    }
    out.push_str("</tr></thead><tbody>\n");
    for r in rows {
        out.push_str("<tr>");
        for c in r {
            let _ = write!(out, "<td>{c}</td>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table>\n");
}

pub(crate) const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.7em}h2{margin-top:2em;border-bottom:1px solid #ccc}figure{margin:1.5em 0}\
img{width:100%;border:1px solid #ddd}figcaption{font-size:.92em;color:#333}.data{color:#666}\
table{border-collapse:collapse;margin:1em 0;font-size:.9em}th,td{border:1px solid #ccc;padding:3px 7px;text-align:left;vertical-align:top}\
th{background:#f0f3f8}td.n{text-align:right;font-variant-numeric:tabular-nums}.small{font-size:.85em;color:#555}\
nav a{margin-right:1em}";

pub(crate) fn n(v: f64, sig: usize) -> String {
    num(v, sig)
}

/// A number with at most `sig` significant digits, trailing zeros dropped.
fn short(v: f64, sig: usize) -> String {
    let s = num(v, sig);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The optimiser's design-space figure with its caption.
fn design_space_figure(
    o: &mut String,
    ds: &crate::optimise::space::DesignSpace,
    opt: &crate::optimise::Optimisation,
) {
    use crate::optimise::conic::Bound;
    let lim = &opt.limits;
    let sg = &opt.surrogates;
    let fixed: Vec<String> = ds
        .branches
        .iter()
        .flat_map(|b| {
            b.limits.iter().filter_map(move |l| match l.bound {
                Bound::Fixed { satisfied } => Some(format!(
                    "{} ({} branch, {})",
                    l.name,
                    b.branch.name(),
                    if satisfied { "satisfied" } else { "violated" }
                )),
                _ => None,
            })
        })
        .collect();
    let verification = opt.verification.as_ref().map_or(
        "The verification on the nonlinear model was not run.".to_string(),
        |v| {
            let gain = if v.best_neighbour_gain > 0.0 {
                format!(
                    "the best neighbour is {} % stiffer than the optimum on the nonlinear model",
                    n(100.0 * v.best_neighbour_gain, 2)
                )
            } else {
                format!(
                    "no neighbour is stiffer than the optimum on the nonlinear model (the best is {} %)",
                    n(100.0 * v.best_neighbour_gain, 2)
                )
            };
            format!(
                "Largest surrogate error over every verified design {} %; {gain}.",
                n(100.0 * v.max_surrogate_error, 2)
            )
        },
    );
    let design = |b: &crate::optimise::space::BranchSpace| {
        b.optimum.as_ref().map(|o| {
            let x = if b.unit == "m" {
                format!("b = {} µm", short(o.x * 1e6, 4))
            } else {
                format!("P = {} N", short(o.x, 5))
            };
            format!(
                "the {} branch at {x}, {} N/µm on the surrogate, active: {}",
                b.branch.name(),
                n(o.k_surrogate * 1e-6, 4),
                if o.active.is_empty() {
                    "none".to_string()
                } else {
                    o.active.join(", ")
                }
            )
        })
    };
    let chosen: Vec<String> = ds
        .branches
        .iter()
        .filter(|b| b.chosen)
        .filter_map(design)
        .collect();
    let other: Vec<String> = ds
        .branches
        .iter()
        .filter(|b| !b.chosen)
        .map(|b| {
            design(b).unwrap_or_else(|| {
                if b.solved {
                    format!(
                        "the {} branch is infeasible ({} conflict)",
                        b.branch.name(),
                        b.conflict.join(" and ")
                    )
                } else {
                    format!("the {} branch was not solved", b.branch.name())
                }
            })
        })
        .collect();
    let outcome = format!("Chosen: {}; beside it {}.", chosen.join(""), other.join(""));
    let pre = &sg.preloaded;
    let terms: Vec<String> = pre
        .terms
        .iter()
        .map(|t| format!("{} P^(-{})", n(t.coefficient, 4), short(t.exponent, 3)))
        .collect();
    figure(
        o,
        "fig-design-space",
        "design_space.svg",
        "The optimiser's design space with the limits and the optimum",
        &format!(
            "The two branches of the clearance / preload optimiser (<a href=\"../docs/optimiser.md\">docs/optimiser.md</a>) \
             under the config's <code>[design_limits]</code>: design load F_m = {} N, F0 = {} N, stiffness the mean of the \
             nonlinear model's k = F0 / |X1| over {} frequencies from {} to {} Hz. Blue: the surrogate each branch is \
             optimised on, fitted to the nonlinear model at the triangles (solid over their range, dashed where \
             extrapolated): 1/k = {} + {} m/N (P in N) and 1/k = {} + {} b m/N (b in m). Vertical lines: every limit \
             as a bound on the branch variable (ceilings orange, floors green, active ones solid), the region they \
             exclude shaded; the beside-chart list gives each bound and the dual of the active one (stiffness gained \
             per unit of relaxing it). Black dots: the {} feasible neighbours the optimiser verified on the nonlinear \
             model; red ring and dot: the optimum on the surrogate and on the nonlinear model. {} Both panels share \
             the stiffness axis, so the branches compare directly. {} {}",
            short(lim.mean_load, 6),
            short(lim.load_amplitude, 6),
            lim.band_points,
            short(lim.band_low, 4),
            short(lim.band_high, 4),
            n(pre.c0, 4),
            terms.join(" + "),
            n(sg.clearance.c_e, 4),
            n(sg.clearance.g, 4),
            ds.branches.iter().map(|b| b.neighbours.len()).sum::<usize>(),
            verification,
            outcome,
            if fixed.is_empty() {
                String::new()
            } else {
                format!(
                    "Limits that do not depend on the branch variable (no line): {}.",
                    fixed.join(", ")
                )
            }
        ),
        &["design_space.csv", "design_space_limits.csv"],
    );
}

/// "zero mean" or "mean F_m = x kN".
fn mean_words(mean_n: f64) -> String {
    if mean_n == 0.0 {
        "zero mean".into()
    } else {
        format!("mean {} kN", short(mean_n * 1e-3, 4))
    }
}

/// The operating point of the design studies and where each part of it came from (A56).
fn operating_point(o: &mut String, s: &Study) {
    let Some(op) = &s.operating else {
        o.push_str(
            "<li><b>Operating point</b>: not resolved (see the warnings); the [design_limits] \
             values were used.</li>\n",
        );
        return;
    };
    let mode = match (op.first_mode, &op.first_mode_reason) {
        (Some(f), _) => format!(
            "the first mode of the held assembly under the peak load is at {} Hz",
            short(f, 4)
        ),
        (None, Some(r)) => format!("the first mode is not known ({})", esc(r)),
        (None, None) => "the first mode is not known".into(),
    };
    let _ = writeln!(
        o,
        "<li><b>Operating point</b>: F<sub>0</sub> = {} kN, {}, peak {} kN (from {}); band {}-{} Hz \
         (from {}); speed {} rad/s; {mode}. Static stiffness, modes, load sharing, thread network, \
         life, tornado, optimiser and robust design run at it{}.</li>",
        short(op.load_amplitude * 1e-3, 4),
        mean_words(op.mean_load),
        short(op.peak_load() * 1e-3, 4),
        esc(op.load_source.describe()),
        short(op.band_low, 3),
        short(op.band_high, 3),
        esc(op.band_source.describe()),
        short(op.speed, 4),
        if s.settings.paper_comparison {
            "; the paper's experiments (step, friction, dynamic stiffness against clearance, \
             machining errors) keep the paper's loads for the comparison with the paper"
        } else {
            "; the dynamic-stiffness study runs its load cycle, and the step, friction and \
             machining-error experiments the paper's loads scaled by the contact capacity (A19; \
             not the paper's assembly: no paper comparison)"
        }
    );
}

/// The answer to the design question, before any detail: the operating point, static stiffness
/// at the operating load, dynamic stiffness over the sweep at the configured clearance, the
/// first modes, the optimum with its active limit, and every analysis that did not settle.
fn design_summary(o: &mut String, s: &Study) {
    let i = &s.params.inputs;
    o.push_str("<h2 id=\"design\">Design summary</h2>\n<ul>\n");
    super::ratings::html_block(o, &s.ratings);
    operating_point(o, s);
    let _ = writeln!(
        o,
        "<li><b>Static stiffness</b> at the operating load {} kN: {} N/µm (dF<sub>a</sub>/dx, torsion, \
         compression and both contact interfaces in series).</li>",
        short(s.modal.mean_load * 1e-3, 4),
        n(s.modal.static_stiffness_equilibrium * 1e-6, 4)
    );
    // The configured design: its preload, else its clearance (the nearest curve).
    let configured = s.stiffness.curves.iter().min_by(|a, b| {
        let d = |c: &crate::review::StiffnessCurve| {
            if i.preload > 0.0 {
                (c.preload - i.preload).abs() / i.preload
            } else {
                (c.clearance - i.clearance).abs() + c.preload
            }
        };
        d(a).total_cmp(&d(b))
    });
    match (&s.stiffness.not_available, configured) {
        (Some(why), _) => {
            let _ = writeln!(
                o,
                "<li><b>Dynamic stiffness</b>: not available ({}).</li>",
                esc(why)
            );
        }
        (None, Some(c)) => {
            let conv: Vec<_> = c.points.iter().filter(|q| q.converged).collect();
            let lo = conv.iter().min_by(|a, b| a.k.total_cmp(&b.k));
            let hi = conv.iter().max_by(|a, b| a.k.total_cmp(&b.k));
            if let (Some(lo), Some(hi)) = (lo, hi) {
                let _ = writeln!(
                    o,
                    "<li><b>Dynamic stiffness</b> under F<sub>0</sub> = {} kN, {}, {}: from {} N/µm \
                     at {} Hz to {} N/µm at {} Hz over the converged points of {}-{} Hz ({} of {} converged; \
                     <a href=\"#fig-stiffness\">figure</a>).</li>",
                    short(s.stiffness.amplitude * 1e-3, 4),
                    mean_words(s.settings.stiffness_mean),
                    super::design_label(c.clearance, c.preload),
                    n(lo.k * 1e-6, 4),
                    n(lo.f, 4),
                    n(hi.k * 1e-6, 4),
                    n(hi.f, 4),
                    short(s.settings.stiffness_freqs.0, 4),
                    short(s.settings.stiffness_freqs.1, 4),
                    conv.len(),
                    c.points.len()
                );
            }
        }
        (None, None) => {}
    }
    let modes: Vec<String> = s
        .modal
        .modal
        .modes
        .iter()
        .take(3)
        .map(|m| {
            let dom = m
                .dominant
                .first()
                .map_or(String::new(), |d| format!(", {}", esc(&d.0)));
            format!("{} Hz (zeta {}{dom})", n(m.f, 4), n(m.zeta, 2))
        })
        .collect();
    let _ = writeln!(
        o,
        "<li><b>First modes</b> at the operating load: {}.</li>",
        modes.join("; ")
    );
    match &s.optimum {
        Ok(opt) => {
            let j = opt.to_json();
            let f = |k: &str| j.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
            let active: Vec<&str> = j
                .get("active_constraints")
                .and_then(|v| v.as_array())
                .map(|a| a.iter().filter_map(|x| x.as_str()).collect())
                .unwrap_or_default();
            let design = if f("preload") > 0.0 {
                format!(
                    "preload {} N by the configured method {}",
                    n(f("preload"), 4),
                    s.params.inputs.preload_method.name()
                )
            } else {
                format!("clearance {} mm", n(f("clearance") * 1e3, 3))
            };
            let _ = writeln!(
                o,
                "<li><b>Optimum</b> under <code>[design_limits]</code>: {design}, {} N/µm on the nonlinear model; \
                 active limit: {}.</li>",
                n(f("verified_stiffness") * 1e-6, 4),
                if active.is_empty() { "none".to_string() } else { esc(&active.join(", ")) }
            );
        }
        Err(e) => {
            let _ = writeln!(
                o,
                "<li><b>Optimum</b>: no feasible design ({}).</li>",
                esc(e)
            );
        }
    }
    if s.warnings.is_empty() {
        o.push_str("<li><b>Warnings</b>: none; every analysis settled within its bound.</li>\n");
    } else {
        o.push_str("<li><b>Warnings</b>: these analyses did not settle or converge within their bounds:<ul>");
        for w in &s.warnings {
            let _ = write!(o, "<li>{}: {}</li>", esc(&w.analysis), esc(&w.reason));
        }
        o.push_str("</ul></li>\n");
    }
    o.push_str("</ul>\n");
}

/// The page.
pub fn index(s: &Study, params: &[ParamRow], runtime_s: f64) -> String {
    let p = &s.params;
    let i = &p.inputs;
    let mut o = String::new();
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Planetary roller screw: design-review report</title>\
         <style>{STYLE}</style></head><body>\n<h1>Planetary roller screw: design-review report</h1>\n"
    );
    let _ = writeln!(
        o,
        "<p>Bond-graph model of a planetary roller screw (N = {} rollers, n = {} threads per roller and interface, \
         d<sub>S</sub> = {} mm, lead {} mm) and its stiffness analysis, side by side with the paper it implements. \
         Generated by <code>cargo run --release -- report</code> in {:.1} s (wall). Run settings: clearance {} mm, \
         preload {} N, S<sub>d</sub> {} µm, seed {}, slide-roll ratio {}. Every figure is an SVG next to this page \
         with the CSV behind it. Model and assumptions: <a href=\"../docs/model.md\">docs/model.md</a>; the long \
         discussion of every result: <a href=\"../docs/results.md\">docs/results.md</a>.</p>",
        p.rollers(),
        p.threads(),
        short(i.d_s * 1e3, 3),
        short(p.lead_m * 1e3, 3),
        runtime_s,
        short(i.clearance * 1e3, 3),
        short(i.preload, 4),
        short(i.sd * 1e6, 3),
        i.seed,
        i.slide_roll
    );
    o.push_str(
        "<nav><a href=\"#design\">Design summary</a><a href=\"#figures\">Figures</a><a href=\"#modal\">Modes</a>\
         <a href=\"#tables\">Tables</a><a href=\"#paper\">Paper side by side</a><a href=\"#parameters\">Parameters</a>\
         <a href=\"#assumptions\">Assumptions</a></nav>\n",
    );

    // The design question first.
    design_summary(&mut o, s);

    // Figures.
    o.push_str("<h2 id=\"figures\">Figures</h2>\n");
    let st = &s.step;
    figure(
        &mut o,
        "fig-step",
        "step_response.svg",
        "Step response against the rigid reference",
        &format!(
            "Step of motor speed to {} rad/s at t = 0 under {} kN from the static equilibrium, no clearance and no \
             machining errors (the paper's validation set-up); the rigid reference is the ideal transmission \
             v = L omega_in / 2pi. Steady mean velocity {} m/s against {} m/s kinematic (relative difference {}); \
             10-90 % rise time {} s. The lower panel zooms on the first {} ms: the nut velocity rings{}.",
            st.omega,
            sig4(st.load * 1e-3),
            n(st.full.steady_mean_velocity, 6),
            n(st.full.kinematic_velocity, 6),
            n(st.full.rel_error, 2),
            n(st.full.rise_time, 3),
            n(st.zoom.t_end * 1e3, 3),
            s.modal
                .modal
                .modes
                .iter()
                .zip(&s.modal.rotational_share)
                .find(|(_, &r)| r >= 0.5)
                .map_or(String::new(), |(m, _)| format!(
                    " (the modal table's torsion mode, mostly screw rotation, is at {} Hz under {} kN)",
                    short(m.f, 4),
                    sig4(s.modal.mean_load * 1e-3)
                ))
        ),
        &["step_response.csv", "step_zoom.csv"],
    );
    figure(
        &mut o,
        "fig-ramp",
        "step_ramp.svg",
        "Ramp variant",
        &format!(
            "The same with the motor speed ramped over {} ms: the nut follows the reference closely (RMS difference \
             {} m/s against {} m/s for the step).",
            st.ramp_s * 1e3,
            n(st.ramp.rms_difference, 2),
            n(st.full.rms_difference, 2)
        ),
        &["step_ramp.csv"],
    );
    let f = &s.friction;
    let na = f
        .not_applicable
        .as_ref()
        .map(|why| format!(" Not run: {}; the figures are empty.", esc(why)))
        .unwrap_or_default();
    figure(
        &mut o,
        "fig-friction-speed",
        "friction_speed.svg",
        "Friction force after a speed step, three speeds",
        &format!(
            "Sum over the rollers of LuGre and rolling-resistance forces after a step of motor speed under {} N, \
             clearance {} mm, errors S_d = {} µm. Rings mark the response time (entering and staying in a 5 % band \
             around the steady value). Upper panel on a log time axis (its first {} ms from a finely sampled \
             run of the same step); lower panel: those first milliseconds on a linear axis.{na}",
            f.load,
            short(f.clearance * 1e3, 3),
            short(i.sd * 1e6, 3),
            n(f.zoom_s * 1e3, 3)
        ),
        &["friction_speed.csv", "friction_speed_zoom.csv", "friction_summary.csv"],
    );
    figure(
        &mut o,
        "fig-friction-slide",
        "friction_slide_roll.svg",
        "Friction force after a speed step, slide-roll ratios",
        &format!(
            "As above at {} rad/s for s = {}.{na}",
            (s.settings.friction_slide_omega * 1e3).round() / 1e3,
            s.settings
                .slide_rolls
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        &[
            "friction_slide_roll.csv",
            "friction_slide_roll_zoom.csv",
            "friction_summary.csv",
        ],
    );
    let sk = &s.stiffness;
    let lin_text: Vec<String> = sk
        .linear
        .iter()
        .map(|l| {
            format!(
                "{} kN (static stiffness {} N/µm; largest difference between the clearances {})",
                sig4(l.mean_load * 1e-3),
                n(l.static_stiffness * 1e-6, 4),
                n(l.spread, 2)
            )
        })
        .collect();
    let unconverged: usize = sk
        .curves
        .iter()
        .map(|c| c.points.iter().filter(|q| !q.converged).count())
        .sum();
    let failures: Vec<String> = sk
        .curves
        .iter()
        .flat_map(|c| {
            c.failed.iter().map(move |(f, why)| {
                format!(
                    "{} at {} Hz: {}",
                    super::design_label(c.clearance, c.preload),
                    n(*f, 4),
                    esc(why)
                )
            })
        })
        .collect();
    let failure_text = if failures.is_empty() {
        String::new()
    } else {
        format!(
            " {} point(s) failed (purple rings at the bottom of the plot): {}.",
            failures.len(),
            failures.join("; ")
        )
    };
    figure(
        &mut o,
        "fig-stiffness",
        "dynamic_stiffness.svg",
        "Dynamic stiffness against frequency",
        &format!(
            "{designs}: the configured design and its neighbours (docs/model.md A57). Screw held, F_a = {} sin(2 pi f t) N \
             ({mean}), S_d = {} µm, each frequency integrated from the static \
             equilibrium to a periodic steady state (first harmonic changing less than 0.1 % per cycle, within 14 ringing decays of \
             the held screw plus 12 cycles: at most {} cycles, at the top frequency). Upper panel: k from the total deformation x; lower: k_elastic, which leaves the gap traverse \
             out. Filled circles: these runs from the equilibrium; triangles up and down: the hysteresis sweeps (each \
             point from the previous one's final state); lines in the clearance's colour: the periodic solutions of `frf` \
             (harmonic balance where the screw stays in contact; across a clearance {}, docs/hb.md), solid where stable and dashed where unstable by their \
             Floquet multipliers; crosses: folds; a square: where the solutions stop short of the range, the reason in the \
             table below). The dotted curves are the linearised model 1/|G(j 2 pi f)|: a linearisation needs contact, which a \
             zero mean through the clearance does not give, so it is taken about the equilibrium under a mean load \
             of {}. Under a mean load every thread is in contact and the gap drops out, so the linear curve is the \
             same for every clearance. {} point(s) of these runs hit the cycle limit (red rings, which mark the \
             sweeps' cycle-limit points too): their values are last-cycle values, reported not hidden; the table below says which of them the \
             branch covers.{}",
            sk.amplitude,
            short(sk.sd * 1e6, 3),
            sk.max_cycles,
            if s.frf.shooting_branches {
                "the continuation branches of orbits found by shooting, each piece between restarts \
                 drawn on its own"
            } else {
                "the orbits found by shooting at these frequencies, each from a converged time run"
            },
            lin_text.join(" and "),
            unconverged,
            failure_text,
            designs = sk
                .curves
                .iter()
                .map(|c| super::design_label(c.clearance, c.preload))
                .collect::<Vec<_>>()
                .join(", "),
            mean = mean_words(s.settings.stiffness_mean),
        ),
        &[
            "dynamic_stiffness.csv",
            "dynamic_stiffness_linear.csv",
            "frf_branches.csv",
            "hysteresis_sweeps.csv",
            "table2.csv",
        ],
    );
    super::frf::section(&mut o, &s.frf);
    let b = &s.bode;
    figure(
        &mut o,
        "fig-bode",
        "bode.svg",
        "Bode diagram of x / F_a",
        &format!(
            "Linear model about the held-screw equilibrium under a mean load of {} kN (same clearance and errors as \
             the run settings), {} log-spaced frequencies. Static compliance G(0) = {} m/N (zero modes projected \
             out), i.e. {} N/µm. Rings: natural frequencies of the modal table.",
            sig4(b.mean_load * 1e-3),
            b.f.len(),
            n(b.static_gain, 4),
            n(1e-6 / b.static_gain, 4)
        ),
        &["bode.csv"],
    );
    let m = &s.modal;
    figure(
        &mut o,
        "fig-modes",
        "modes.svg",
        "Natural frequencies and damping ratios",
        &format!(
            "Eigenvalues of the linear model at {} kN; a mode counts as rotational when more than half of its kinetic \
             energy is in the screw rotation J_eq. {} zero eigenvalues (bristle invariants, motor angle) are listed \
             apart in eigenvalues.csv.",
            sig4(m.mean_load * 1e-3),
            m.modal.zero_eigenvalues.len()
        ),
        &["modes.csv", "eigenvalues.csv"],
    );
    figure(
        &mut o,
        "fig-errors",
        "machining_errors.svg",
        "Machining errors: delta_emax / delta_max against load",
        &format!(
            "Static equilibrium under the load, clearance {} mm; delta_emax is the largest flank penetration over every \
             thread of both interfaces with errors drawn from N(0, S_d) (draw j on stream j of seed {}), delta_max \
             the same without errors. Mean and 5-95 % band over {} draws per point; triangles: the paper's Table 3 \
             (these on the paper's model: uniform sharing, the per-thread draw). Dashed: the mean over the ISO 3408-3 \
             accuracy classes of the component error model on the configured load sharing (docs/model.md A65-A67), \
             where a lead drift can also relieve the elastic load concentration (ratios below 1).",
            short(i.clearance * 1e3, 3),
            i.seed,
            s.settings.error_draws
        ),
        &["machining_errors.csv", "machining_errors_draws.csv"],
    );
    if let (Some(ds), Ok(opt)) = (&s.design_space, &s.optimum) {
        design_space_figure(&mut o, ds, opt);
    }
    super::robust::section(&mut o, s);
    let l = &s.load_sharing;
    figure(
        &mut o,
        "fig-sharing",
        "load_sharing.svg",
        "Load sharing among the rollers and over the threads",
        &format!(
            "Thread network (src/network, configured load sharing {}) under {} kN at static equilibrium: each roller's \
             axial load without machining errors and for the worst of {} draws of the {} error model (the largest \
             load-sharing coefficient, most loaded roller over the mean: {} against {} without errors), then that \
             draw's net axial load of every thread along the nut (thread 1 at the load end), dashed the error-free \
             assembly's (every roller alike).",
            i.load_sharing.name(),
            short(l.load * 1e-3, 3),
            l.draws,
            super::error_tables::error_model_name(l.error_model),
            short(l.bad.coefficient, 4),
            short(l.nominal.coefficient, 4)
        ),
        &["load_sharing.csv"],
    );
    network_section(&mut o, s);
    let g = &s.bond_graph;
    figure(
        &mut o,
        "fig-bond-graph",
        "bond_graph.svg",
        "Bond graph of the model",
        &format!(
            "Drawn from the model's own element list (src/model/bond_graph.rs), {} elements and {} bonds for this \
             configuration; regions a to e of the paper left to right, one row per roller. Switched junctions (1s, \
             red double frame) carry the n thread branches of a contact, each switched on when its flank touches.",
            g.elements.len(),
            g.bonds.len()
        ),
        &["bond_graph_elements.csv", "bond_graph_bonds.csv"],
    );
    let t = &s.tornado;
    let (t_amp, t_mean) = s
        .settings
        .operating
        .as_ref()
        .map_or((s.settings.amplitude, 0.0), |o| {
            (o.load_amplitude, o.mean_load)
        });
    let mut t_notes = String::new();
    for (name, why) in &t.not_varied {
        let _ = write!(t_notes, " {name} is not varied: {why}.");
    }
    for r in &t.rows {
        let nm = r.non_monotone(&t.base);
        if !nm.is_empty() {
            let _ = write!(
                t_notes,
                " {}: the -{pct} % and +{pct} % changes move the {} the same way, so the metric has an \
                 extremum inside the range and the bar shows a curvature, not a slope.",
                r.parameter,
                nm.join(" and "),
                pct = 100.0 * t.factor
            );
        }
    }
    figure(
        &mut o,
        "fig-tornado",
        "tornado.svg",
        "Sensitivity to the parameters the paper does not give",
        &format!(
            "Each parameter changed by -{pct} % and +{pct} %, everything else held at its resolved value (dampers \
             keep their coefficients), except screw_length, which recomputes K1, K2, m_S, I1, J_eq, c1 and c2, and \
             damping_ratio, which recomputes every damper. Static stiffness and the first axial mode at {} kN; k at \
             {} Hz from the nonlinear model (F0 = {} kN, mean {} kN).{t_notes}",
            sig4(t.load * 1e-3),
            sig4(t.f_hz),
            sig4(t_amp * 1e-3),
            sig4(t_mean * 1e-3),
            pct = 100.0 * t.factor
        ),
        &["tornado.csv"],
    );

    // Modal table.
    o.push_str("<h2 id=\"modal\">Modal table</h2>\n");
    let _ = writeln!(
        o,
        "<p>Linearised about the held-screw equilibrium under {} kN. Static stiffness {} N/µm (1/G(0)) and {} \
         N/µm (equilibrium solver).{}</p>",
        sig4(m.mean_load * 1e-3),
        n(m.static_stiffness * 1e-6, 5),
        n(m.static_stiffness_equilibrium * 1e-6, 5),
        if m.kinks.is_empty() {
            String::new()
        } else {
            format!(" Jacobian stencils on a contact kink: {}.", esc(&m.kinks.join(", ")))
        }
    );
    let rows: Vec<Vec<String>> = m
        .modal
        .modes
        .iter()
        .enumerate()
        .map(|(k, md)| {
            let dom: Vec<String> = md
                .dominant
                .iter()
                .map(|(s, w)| format!("{s} {:.0} %", 100.0 * w))
                .collect();
            let share = m.rotational_share.get(k).copied().unwrap_or(f64::NAN);
            vec![
                format!(
                    "{}{}",
                    k + 1,
                    if m.first_axial == Some(k) {
                        " (first axial)"
                    } else {
                        ""
                    }
                ),
                n(md.f, 5),
                n(md.zeta, 3),
                n(md.f_damped, 5),
                format!("{:.0} %", 100.0 * share),
                esc(&dom.join(", ")),
            ]
        })
        .collect();
    table(
        &mut o,
        "modes",
        &[
            "mode",
            "natural frequency (Hz)",
            "damping ratio",
            "damped frequency (Hz)",
            "kinetic energy in screw rotation",
            "dominant states (axial-equivalent displacement share)",
        ],
        &rows,
    );

    // Result tables.
    o.push_str(
        "<h2 id=\"tables\">Result tables</h2>\n<h3>Dynamic stiffness (the paper's Table 2)</h3>\n",
    );
    let rows: Vec<Vec<String>> = sk
        .curves
        .iter()
        .map(|c| {
            vec![
                super::design_label(c.clearance, c.preload),
                c.peak
                    .map_or("none (maximum at an end)".into(), |p| n(p.0, 4)),
                format!("{} at {} Hz", n(c.max_k.0 * 1e-6, 4), n(c.max_k.1, 4)),
                n(c.k_at.k * 1e-6, 4),
                n(c.k_at.k_elastic * 1e-6, 4),
                c.points.iter().filter(|q| !q.converged).count().to_string(),
            ]
        })
        .collect();
    table(
        &mut o,
        "table2",
        &[
            "design",
            "peak f (Hz)",
            "largest k (N/µm)",
            &format!("k at {} Hz (N/µm)", s.settings.k_at_hz),
            &format!("k_elastic at {} Hz (N/µm)", s.settings.k_at_hz),
            "points at the cycle limit",
        ],
        &rows,
    );
    o.push_str("<h3>Machining errors (the paper's Table 3)</h3>\n");
    let rows: Vec<Vec<String>> = s
        .errors
        .iter()
        .map(|c| {
            let mut row = vec![c.grade.to_string(), short(c.study.sd * 1e6, 3)];
            row.extend(super::error_tables::ratio_cells(c));
            row
        })
        .collect();
    table(
        &mut o,
        "table3",
        &[
            "grade",
            "S_d (µm)",
            "load (N)",
            "mean ratio",
            "5-95 %",
            "delta_max (µm)",
        ],
        &rows,
    );
    super::error_tables::classes(&mut o, s);
    o.push_str("<h3>Friction response times</h3>\n");
    let rows: Vec<Vec<String>> = f
        .speeds
        .iter()
        .chain(f.slide_rolls.iter())
        .map(|r| {
            vec![
                format!("{}", r.omega),
                format!("{}", r.slide_roll),
                n(r.run.response_time, 4),
                n(r.run.predicted_response_time, 4),
                n(r.run.steady_friction, 5),
                n(r.run.peak_friction, 5),
            ]
        })
        .collect();
    table(
        &mut o,
        "friction",
        &[
            "omega_S (rad/s)",
            "s",
            "response time (s)",
            "3 mu_c F_n / (k0 v_SR) (s)",
            "steady friction (N)",
            "peak friction (N)",
        ],
        &rows,
    );
    o.push_str("<h3>Sensitivity</h3>\n");
    let pct = |a: f64, b: f64| format!("{:+.2} %", 100.0 * (a / b - 1.0));
    let rows: Vec<Vec<String>> = t
        .rows
        .iter()
        .map(|r| {
            vec![
                r.parameter.to_string(),
                n(r.base_value, 4),
                format!(
                    "{} / {}",
                    pct(r.minus.static_stiffness, t.base.static_stiffness),
                    pct(r.plus.static_stiffness, t.base.static_stiffness)
                ),
                format!(
                    "{} / {}",
                    pct(r.minus.first_axial_f, t.base.first_axial_f),
                    pct(r.plus.first_axial_f, t.base.first_axial_f)
                ),
                format!(
                    "{} / {}",
                    pct(r.minus.k_dyn, t.base.k_dyn),
                    pct(r.plus.k_dyn, t.base.k_dyn)
                ),
            ]
        })
        .collect();
    table(
        &mut o,
        "tornado",
        &[
            "parameter",
            "resolved value (SI)",
            &format!(
                "static stiffness (base {} N/µm)",
                n(t.base.static_stiffness * 1e-6, 4)
            ),
            &format!("first axial mode (base {} Hz)", n(t.base.first_axial_f, 4)),
            &format!(
                "k at {} Hz (base {} N/µm)",
                t.f_hz,
                n(t.base.k_dyn * 1e-6, 4)
            ),
        ],
        &rows,
    );

    o.push_str("<h3>Clearance / preload optimum</h3>\n");
    match &s.optimum {
        Ok(opt) => {
            let j = opt.to_json();
            let f = |k: &str| j.get(k).and_then(|v| v.as_f64());
            let list = |k: &str| {
                j.get(k)
                    .and_then(|v| v.as_array())
                    .map(|a| {
                        a.iter()
                            .filter_map(|x| x.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    })
                    .unwrap_or_default()
            };
            let rows = vec![vec![
                esc(j.get("branch").and_then(|v| v.as_str()).unwrap_or("")),
                f("clearance").map_or("–".into(), |v| n(v * 1e3, 3)),
                f("preload").map_or("–".into(), |v| n(v, 4)),
                f("stiffness").map_or("–".into(), |v| n(v * 1e-6, 4)),
                f("verified_stiffness").map_or("–".into(), |v| n(v * 1e-6, 4)),
                esc(&list("active_constraints")),
            ]];
            o.push_str(
                "<p>The optimiser (<a href=\"../docs/optimiser.md\">docs/optimiser.md</a>) under the config's \
                 <code>[design_limits]</code> (defaults when absent): the stiffer feasible branch. Its design \
                 space, limits and verification: <a href=\"#fig-design-space\">the design-space figure</a>.</p>\n",
            );
            table(
                &mut o,
                "optimum",
                &[
                    "branch",
                    "clearance b (mm)",
                    "preload P (N)",
                    "stiffness, surrogate (N/µm)",
                    "stiffness, nonlinear model (N/µm)",
                    "active limits",
                ],
                &rows,
            );
        }
        Err(e) => {
            let _ = writeln!(o, "<p>The optimiser found no design: {}</p>", esc(e));
        }
    }

    // Paper comparison.
    o.push_str("<h2 id=\"paper\">The paper's results side by side</h2>\n");
    o.push_str(
        "<p>The paper's numbers are claims, not truths. Differences are ours minus the paper's, in the unit of the row. \
         These rows, like the step, friction, dynamic-stiffness-against-clearance, machining-error and load-sharing \
         figures, run the paper's own model (<code>load_sharing = \"uniform\"</code>: rigid bodies, every thread \
         alike); the thread network's effect is in its own figures.</p>\n",
    );
    let rows: Vec<Vec<String>> = s
        .comparisons
        .iter()
        .map(|c| {
            let sig = if c.unit == "Hz" { 4 } else { 3 };
            vec![
                esc(&c.experiment),
                esc(&c.quantity),
                esc(c.unit),
                format!("{}", c.paper),
                c.ours.map_or("none".into(), |v| n(v, sig)),
                c.difference().map_or("–".into(), |v| n(v, sig)),
                esc(&c.explanation),
            ]
        })
        .collect();
    table(
        &mut o,
        "comparison",
        &crate::review::COMPARISON_COLUMNS,
        &rows,
    );

    // Parameters.
    o.push_str("<h2 id=\"parameters\">Parameters (resolved set)</h2>\n");
    o.push_str(
        "<p>Every value the model used, SI. The same set printed by <code>params --json</code> is a valid config.</p>\n",
    );
    let rows: Vec<Vec<String>> = params
        .iter()
        .map(|r| {
            vec![
                format!("<code>{}</code>", esc(&r.key)),
                esc(&r.value),
                esc(r.unit),
                esc(r.description),
            ]
        })
        .collect();
    table(
        &mut o,
        "parameter-table",
        &["key", "value", "unit", "description"],
        &rows,
    );

    // Assumptions.
    o.push_str("<h2 id=\"assumptions\">Assumptions</h2>\n<p>The full list with reasons is in \
        <a href=\"../docs/model.md\">docs/model.md</a>. The ones that shape these figures:</p>\n<ul>\n");
    for a in [
        "The paper gives no masses, inertias, screw length, materials, contact angle or damping: steel, a free screw \
         length of 0.3 m, the nut as a steel tube and 5 % damping are chosen (the sensitivity chart shows what they move).",
        "Hertz flank contact F = K d^1.5 per thread from elliptical Hertz theory; each flank's damping acts only in \
         contact and ramps in over the first nanometre of penetration; a flank never pulls (ElastoGap rule).",
        "Machining errors shift each thread's gap; threads have no axial position, so load sharing is by gap rank.",
        "LuGre friction at the screw-roller contact per roller, rolling resistance at both contacts; the sign of the \
         rolling resistance is regularised by tanh(omega_S / omega_0), which damps the torsion mode of a held screw.",
        "The rigid reference is the ideal kinematic transmission (every stiffness infinite), not the paper's Adams model.",
        "Dynamic stiffness is F0 over the first-harmonic amplitude of the periodic steady response; points that reach \
         the cycle limit are shown and flagged.",
    ] {
        let _ = writeln!(o, "<li>{}</li>", esc(a));
    }
    o.push_str("</ul>\n");
    let _ = write!(
        o,
        "<p class=\"small\">Summary numbers: <a href=\"summary.json\">summary.json</a>; the comparison table as CSV: \
         <a href=\"comparison.csv\">comparison.csv</a>; parameters: <a href=\"parameters.csv\">parameters.csv</a>.</p>\n\
         </body></html>\n"
    );
    o
}

/// The thread network's figures and tables (issue 12).
fn network_section(o: &mut String, s: &Study) {
    let i = &s.params.inputs;
    let net = match &s.network {
        Ok(n) => n,
        Err(e) => {
            let _ = writeln!(o, "<p>Thread network: not available ({}).</p>", esc(e));
            return;
        }
    };
    let lf = |sharing: &str, mounting: &str, f: f64| {
        net.profiles
            .iter()
            .find(|p| p.sharing == sharing && p.mounting == mounting && p.load == f)
            .map_or(f64::NAN, |p| p.load_factor_nut)
    };
    let last = *net.loads.last().unwrap_or(&f64::NAN);
    figure(
        o,
        "fig-thread-loads",
        "thread_loads.svg",
        "Thread-load distribution along the nut",
        &format!(
            "Roller-nut load of each thread, summed over the rollers, over the mean F/n, on the thread network \
             (src/network: elastic screw, nut and roller bodies between threads, Hertz and tooth compliance in \
             series at every contact, no machining errors: the bodies' elasticity alone) at {} kN. Uniform is the paper's rigid-body \
             model. At {} kN the most loaded contact carries {} times the mean elastic (same end), {} uniform \
             and {} with the screw supported at the opposite end. Configured: {}, {}.",
            net.loads
                .iter()
                .map(|f| short(f * 1e-3, 3))
                .collect::<Vec<_>>()
                .join(", "),
            short(last * 1e-3, 3),
            short(lf("elastic", "same_end", last), 3),
            short(lf("uniform", "same_end", last), 3),
            short(lf("elastic", "opposite_ends", last), 3),
            i.load_sharing.name(),
            i.mounting.name()
        ),
        &["thread_loads.csv"],
    );
    figure(
        o,
        "fig-network-stiffness",
        "network_stiffness.svg",
        "Static and dynamic stiffness, uniform against elastic",
        "Left: static stiffness dF/dx of the thread network with the torsion and compression path in series, for a \
         clearance and both preload methods; rings mark the lift-off load, where the last flank opposing the load \
         unloads (the rigid Hertz value is 2^(3/2) P). Right: 1/|G(j 2 pi f)| of the linearised 21-state model, \
         whose contact laws are the per-roller condensation of the network (docs/model.md A27).",
        &["network_stiffness.csv", "network_dynamic.csv"],
    );
    let rows: Vec<Vec<String>> = net
        .methods
        .iter()
        .map(|m| {
            vec![
                m.method.clone(),
                short(m.preload * 1e-3, 3),
                short(m.lift_off_uniform * 1e-3, 4),
                short(m.lift_off_elastic * 1e-3, 4),
                short(m.k0_uniform * 1e-6, 4),
                short(m.k0_elastic * 1e-6, 4),
                short(m.life_uniform, 3),
                short(m.life_elastic, 3),
            ]
        })
        .collect();
    let _ = writeln!(
        o,
        "<h3>Preload methods on the thread network</h3>\n<p>Lift-off, zero-load static stiffness and the \
         Lundberg-Palmgren system life over every thread contact at {} kN (per-contact rating derived from the \
         catalogue rating {} kN for uniform sharing, src/network/life.rs).</p>",
        short(net.operating_load * 1e-3, 3),
        short(net.rating * 1e-3, 3)
    );
    table(
        o,
        "tab-preload-methods",
        &[
            "method",
            "P (kN)",
            "lift-off uniform (kN)",
            "lift-off elastic (kN)",
            "k(0) uniform (N/µm)",
            "k(0) elastic (N/µm)",
            "life uniform (rev)",
            "life elastic (rev)",
        ],
        &rows,
    );
    if let Ok(opt) = &s.optimum {
        if let Some(f) = &opt.best.figures {
            let _ = writeln!(
                o,
                "<p>The optimum ({} branch, preload method {}): system life {} rev at the life-equivalent load, \
                 lift-off {}.</p>",
                opt.best.branch.name(),
                i.preload_method.name(),
                short(f.system_life, 3),
                f.lift_off
                    .map_or("none (clearance)".to_string(), |l| format!("{} kN", short(l * 1e-3, 4)))
            );
        }
    }
}
