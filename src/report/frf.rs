//! The report's harmonic-balance part (docs/hb.md, issue 13): the `frf` key of summary.json, the
//! CSV of the branches and of the hysteresis sweeps, and the page section that says what each
//! branch shows, where it stopped and why. It only reads the finished [`FrfStudy`] of the review.

use super::html::{esc, num, table};
use crate::review::{FrfClearance, FrfStudy};
use serde_json::{json, Value};
use std::fmt::Write as _;

fn finite(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// One clearance's entry of summary.json `frf`.
fn entry(c: &FrfClearance) -> Value {
    let sweep = |r: &Result<Vec<crate::experiments::stiffness::StiffnessPoint>, String>| match r {
        Ok(p) => json!({
            "points": p.len(),
            "cycle_limit_points": p.iter().filter(|q| !q.converged).count(),
            "error": Value::Null,
        }),
        Err(e) => json!({"points": 0, "cycle_limit_points": 0, "error": e}),
    };
    let cycle_limit: Vec<Value> = c
        .cycle_limit
        .iter()
        .map(|&(f, covered)| json!({"f": f, "covered_by_branch": covered}))
        .collect();
    let mut e = match &c.branch {
        Ok(b) => json!({
            "clearance": c.clearance,
            "preload": c.preload,
            "converged": b.converged,
            "reason": b.reason,
            "harmonics": b.harmonics,
            "h_converged": b.h_converged,
            "h_change": finite(b.h_change),
            "points": b.points.len(),
            "f_first": b.points.first().map(|p| p.f),
            "f_last": b.points.last().map(|p| p.f),
            "unstable_points": b.points.iter().filter(|p| p.stable == Some(false)).count(),
            "unknown_stability_points": b.points.iter().filter(|p| p.stable.is_none()).count(),
            "folds": b.folds.iter().map(|f| json!({"f": f.f, "k": f.k})).collect::<Vec<_>>(),
            "coexisting": c.coexisting,
            "continuation": b.continuation,
            "gaps": b.gaps.iter().map(|g| json!([g.0, g.1])).collect::<Vec<_>>(),
            "at": b.at.len(),
        }),
        Err(why) => json!({
            "clearance": c.clearance,
            "preload": c.preload,
            "converged": false,
            "reason": why,
            "harmonics": Value::Null,
            "h_converged": false,
            "h_change": Value::Null,
            "points": 0,
            "f_first": Value::Null,
            "f_last": Value::Null,
            "unstable_points": 0,
            "folds": [],
            "coexisting": [],
            "continuation": false,
            "gaps": [],
            "at": 0,
        }),
    };
    e["sweep_up"] = sweep(&c.up);
    e["sweep_down"] = sweep(&c.down);
    e["cycle_limit"] = Value::Array(cycle_limit);
    e
}

/// summary.json `frf`: the branches' settings and one entry per clearance of the dynamic
/// stiffness study, in its order.
pub fn summary(f: &FrfStudy) -> Value {
    json!({
        "amplitude": f.amplitude,
        "mean_load": f.mean_load,
        "f_lo": finite(f.f_lo),
        "f_hi": finite(f.f_hi),
        "max_points": f.max_points,
        "max_dlog_f": f.max_dlog_f,
        "harmonics": f.harmonics,
        "shooting_branches": f.shooting_branches,
        "clearances": f.clearances.iter().map(entry).collect::<Vec<_>>(),
    })
}

fn n(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

/// The CSV files: every branch point in arclength order (`frf_branches.csv`, kind `branch`, with
/// the index of its piece between breaks), then the solutions at the given frequencies (kind
/// `at`, no piece), the folds and
/// coexisting ranges (`frf_folds.csv`), and the sweeps' points in the order run
/// (`hysteresis_sweeps.csv`).
pub fn csv(f: &FrfStudy) -> Vec<(String, String)> {
    let mut b = String::from(
        "clearance_m,preload_n,index,f_hz,k_n_per_m,k_elastic_n_per_m,k_pp_n_per_m,phase_rad,stable,max_multiplier,harmonics,piece,kind\n",
    );
    let mut folds = String::from("clearance_m,preload_n,kind,f_hz,f_hi_hz,k_n_per_m,solutions\n");
    let mut sw = String::from(
        "clearance_m,preload_n,direction,order,f_hz,k_n_per_m,k_elastic_n_per_m,k_pp_n_per_m,phase_rad,converged,cycles\n",
    );
    for c in &f.clearances {
        if let Ok(r) = &c.branch {
            let pieces = r.pieces();
            let rows = pieces
                .iter()
                .enumerate()
                .flat_map(|(j, q)| q.iter().map(move |p| (p, j.to_string(), "branch")))
                .chain(r.at.iter().map(|p| (p, String::new(), "at")));
            for (i, (p, piece, kind)) in rows.enumerate() {
                let _ = writeln!(
                    b,
                    "{},{},{i},{},{},{},{},{},{},{},{},{piece},{kind}",
                    n(c.clearance),
                    n(c.preload),
                    n(p.f),
                    n(p.k),
                    n(p.k_elastic),
                    n(p.k_pp),
                    n(p.phase),
                    p.stable.map_or(String::new(), |s| s.to_string()),
                    n(p.max_multiplier),
                    p.harmonics
                );
            }
            for fo in &r.folds {
                let _ = writeln!(
                    folds,
                    "{},{},fold,{},,{},",
                    n(c.clearance),
                    n(c.preload),
                    n(fo.f),
                    n(fo.k)
                );
            }
        }
        for r in &c.coexisting {
            let _ = writeln!(
                folds,
                "{},{},coexisting,{},{},,{}",
                n(c.clearance),
                n(c.preload),
                n(r.f_lo),
                n(r.f_hi),
                r.solutions
            );
        }
        for (dir, pts) in [("up", &c.up), ("down", &c.down)] {
            for (i, q) in pts.iter().flatten().enumerate() {
                let _ = writeln!(
                    sw,
                    "{},{},{dir},{i},{},{},{},{},{},{},{}",
                    n(c.clearance),
                    n(c.preload),
                    n(q.f),
                    n(q.k),
                    n(q.k_elastic),
                    n(q.k_pp),
                    n(q.phase),
                    q.converged,
                    q.cycles
                );
            }
        }
    }
    vec![
        ("frf_branches.csv".into(), b),
        ("frf_folds.csv".into(), folds),
        ("hysteresis_sweeps.csv".into(), sw),
    ]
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

/// The range text of `r` (Hz).
fn range(lo: f64, hi: f64) -> String {
    format!("{} – {}", short(lo, 4), short(hi, 4))
}

/// The page section below the dynamic-stiffness figure: what the branches are, then a table of
/// each clearance's branch (where it ended and why, folds, coexisting ranges, stability) and
/// sweeps.
pub fn section(o: &mut String, f: &FrfStudy) {
    o.push_str("<h3 id=\"frf-solutions\">Periodic solutions and hysteresis sweeps</h3>\n");
    let h = f.harmonics.map_or("chosen by convergence".into(), |h| {
        format!("H = {h} (fixed)")
    });
    let across = if f.shooting_branches {
        "here traced as a continuation branch (pseudo-arclength on the start state and ln f, the \
         orbits at the study frequencies as its solutions there) from the lowest study frequency at or \
         above a tenth of the lowest ringing mode (below, the response is quasi-static and the time-domain \
         points are the periodic response); where the corrector cannot pass a grazing or stick-slip point \
         the branch restarts beyond it from a converged time run, and the line is not joined across a restart"
    } else {
        "here at the study's own frequencies from a tenth of the lowest ringing mode up \
         (below, the response is quasi-static and the time-domain points are the periodic response): a \
         continuation through the many grazing and stick-slip points of these branches costs 45 to 100 s per \
         clearance on the default and is drawn with <code>rollerscrew report --frf-branches</code> or traced by \
         <code>rollerscrew frf</code>"
    };
    let _ = writeln!(
        o,
        "<p>For each clearance of the dynamic-stiffness study the periodic response under the same F<sub>0</sub> = \
         {} kN and zero mean is found in the frequency domain (<code>frf</code>, docs/hb.md) from {} Hz to {} Hz. \
         Where the load cycle stays in contact it is a harmonic-balance branch (pseudo-arclength continuation, {h}, \
         at most {} points and {} in ln f per step). Across a clearance, as in this study, the nut strikes the \
         flanks twice a cycle and the impacts ring far beyond any practical harmonic count, so the periodic orbits \
         are found by shooting on the time-domain model (Newton on the one-period map, each orbit started from a \
         converged time run), {across}. \
         Every solution carries its Floquet stability. Where no orbit of one period exists (the irregular responses \
         above the nut resonance, where the time runs reach their cycle limit), none is drawn and the frequencies are \
         listed below; nothing is extended or joined beyond what was found. Coexisting ranges are the frequencies a \
         branch passes more than once (between folds). Beside them: time-domain sweeps over the study's frequencies \
         up and down, each point started from the previous point's final state, so that they stay on a solution \
         while it exists and jump where it ends.</p>",
        short(f.amplitude * 1e-3, 4),
        short(f.f_lo, 4),
        short(f.f_hi, 4),
        f.max_points,
        short(f.max_dlog_f, 3),
    );
    if !f.branches_run && !f.sweeps_run {
        o.push_str(
            "<p>Not run in these settings (frf_max_points = 0, hysteresis_sweeps = false).</p>\n",
        );
        return;
    }
    let rows: Vec<Vec<String>> = f
        .clearances
        .iter()
        .map(|c| {
            let (reach, status, h, folds, unstable) = match &c.branch {
                Ok(b) => {
                    let first = b.points.first().map_or(f64::NAN, |p| p.f);
                    let last = b.points.last().map_or(f64::NAN, |p| p.f);
                    let status = if b.converged {
                        // A shooting branch may reach the end by restarts past stretches
                        // without an orbit of one period, which its reason lists.
                        match &b.reason {
                            Some(why) => format!("reached the end of the range; {}", esc(why)),
                            None => "reached the end of the range".to_string(),
                        }
                    } else {
                        format!(
                            "<b>stopped</b> at {} Hz: {}",
                            short(last, 4),
                            esc(b.reason.as_deref().unwrap_or("no reason given"))
                        )
                    };
                    let folds: Vec<String> = b
                        .folds
                        .iter()
                        .map(|x| format!("{} Hz ({} N/µm)", short(x.f, 4), short(x.k * 1e-6, 4)))
                        .collect();
                    (
                        format!("{} points, {} Hz", b.points.len(), range(first, last)),
                        status,
                        format!(
                            "{}{}",
                            b.harmonics,
                            if b.h_converged {
                                format!(" (converged: k changes {} with 2H)", num(b.h_change, 2))
                            } else {
                                format!(
                                    " (<b>not converged</b>: k changes {} with 2H)",
                                    num(b.h_change, 2)
                                )
                            }
                        ),
                        if folds.is_empty() {
                            "none".into()
                        } else {
                            folds.join("; ")
                        },
                        b.points
                            .iter()
                            .filter(|p| p.stable == Some(false))
                            .count()
                            .to_string(),
                    )
                }
                Err(why) => (
                    "no branch".into(),
                    esc(why),
                    "–".into(),
                    "–".into(),
                    "–".into(),
                ),
            };
            let coexist = if c.coexisting.is_empty() {
                "none".into()
            } else {
                c.coexisting
                    .iter()
                    .map(|r| format!("{} Hz ({} solutions)", range(r.f_lo, r.f_hi), r.solutions))
                    .collect::<Vec<_>>()
                    .join("; ")
            };
            let sweep =
                |r: &Result<Vec<crate::experiments::stiffness::StiffnessPoint>, String>| match r {
                    Ok(p) => format!(
                        "{} points, {} at the cycle limit",
                        p.len(),
                        p.iter().filter(|q| !q.converged).count()
                    ),
                    Err(e) => esc(e),
                };
            let list = |covered: bool| {
                c.cycle_limit
                    .iter()
                    .filter(|x| x.1 == covered)
                    .map(|x| short(x.0, 4))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let covered = c.cycle_limit.iter().filter(|x| x.1).count();
            let limit = if c.cycle_limit.is_empty() {
                "none".into()
            } else {
                let mut t = format!("{covered} of {} covered by the branch", c.cycle_limit.len());
                if covered > 0 {
                    let _ = write!(t, "; covered: {} Hz", list(true));
                }
                if covered < c.cycle_limit.len() {
                    let _ = write!(t, "; not covered: {} Hz", list(false));
                }
                t
            };
            vec![
                super::design_label(c.clearance, c.preload),
                reach,
                status,
                h,
                unstable,
                folds,
                coexist,
                sweep(&c.up),
                sweep(&c.down),
                limit,
            ]
        })
        .collect();
    table(
        o,
        "frf",
        &[
            "design",
            "branch",
            "end",
            "harmonics H",
            "unstable points",
            "folds",
            "coexisting solutions",
            "sweep up",
            "sweep down",
            "cycle-limit frequencies of the time runs",
        ],
        &rows,
    );
    let _ = writeln!(
        o,
        "<p class=\"small\">Data: <a href=\"frf_branches.csv\">frf_branches.csv</a> (kind <code>branch</code>: \
         the points in arclength order with their piece between restarts; kind <code>at</code>: the solutions at the \
         study frequencies), <a href=\"frf_folds.csv\">frf_folds.csv</a>, <a href=\"hysteresis_sweeps.csv\">hysteresis_sweeps.csv</a>. \
         Across a clearance the shot orbits resolve the impacts as the time runs do; {}</p>",
        if f.shooting_branches {
            "the branches' pieces pass the converged time points within 0.1 % in k where a piece brackets \
             their frequency (tests/suite/report_branches.rs, docs/hb.md)."
        } else {
            "the orbits agree with the converged time points at their frequencies within 0.12 % in k and \
             0.009 rad (docs/hb.md)."
        }
    );
}
