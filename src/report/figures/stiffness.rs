//! Experiment 4: nonlinear dynamic stiffness against frequency with the harmonic-balance
//! branches, the hysteresis sweeps and the linearised overlay.

use super::sig4;
use super::*;
use crate::experiments::stiffness::StiffnessPoint;
use crate::hb::prs::{Frf, FrfPoint};

/// Dark grey of the legend entries that explain a marker rather than a clearance.
const KEY: RGBColor = RGBColor(60, 60, 60);

/// The line style of a solution's stability: solid where confirmed stable, dashed where
/// unstable, dotted where it was not computed (`None`), with its own key.
fn stability_style(stable: Option<bool>) -> Style {
    match stable {
        Some(true) => Style::Line,
        Some(false) => Style::Dashed,
        None => Style::Dotted,
    }
}

/// The runs of consecutive branch points with the same stability, each with the first point of
/// the next run so that the drawn pieces join.
fn stability_runs(points: &[FrfPoint]) -> Vec<(Option<bool>, &[FrfPoint])> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=points.len() {
        if i == points.len() || points[i].stable != points[start].stable {
            let end = (i + 1).min(points.len());
            out.push((points[start].stable, &points[start..end]));
            start = i;
        }
    }
    out
}

/// A solution drawn on its own (an isolated orbit, or one at a given frequency): a short
/// stroke, 3 % in f, at its stiffness, so that it shows with its stability's line style.
fn stroke((f, k): (f64, f64)) -> Vec<(f64, f64)> {
    vec![(f / 1.015, k), (f * 1.015, k)]
}

/// Where the solutions of `b` stop short: the end of a piece that a stretch without an orbit
/// of one period follows ([`Frf::gaps`] between it and the next piece), and the last point when
/// a gap lies beyond it or a continuation branch ended before its range did.
fn stop_marks(b: &Frf) -> Vec<&FrfPoint> {
    let pieces = b.pieces();
    let gap_within = |a: f64, c: f64| {
        let (lo, hi) = (a.min(c), a.max(c));
        b.gaps
            .iter()
            .any(|&(g0, g1)| g0 >= lo * (1.0 - 1e-9) && g1 <= hi * (1.0 + 1e-9))
    };
    let mut out: Vec<&FrfPoint> = pieces
        .windows(2)
        .filter_map(|w| match (w[0].last(), w[1].first()) {
            (Some(e), Some(nx)) if gap_within(e.f, nx.f) => Some(e),
            _ => None,
        })
        .collect();
    if let Some(last) = pieces.last().and_then(|p| p.last()) {
        let gap_beyond = b.gaps.iter().any(|&(g0, _)| g0 >= last.f * (1.0 - 1e-9));
        if gap_beyond || (b.continuation && !b.converged) {
            out.push(last);
        }
    }
    out
}

/// Largest k_elastic drawn, as a multiple of the largest total k of the figure.
const CLIP_FACTOR: f64 = 100.0;

/// Dynamic stiffness against frequency, both definitions, with the branches, the sweeps and
/// the linearised curves.
pub fn stiffness(study: &Study) -> Result<Figure> {
    if let Some(why) = &study.stiffness.not_available {
        return unavailable("dynamic_stiffness.svg", "Dynamic stiffness", why);
    }
    let s = &study.stiffness;
    let frf = &study.frf;
    let mut panels = Vec::new();
    for (elastic, title) in [
        (false, "k = F0 / |X1| from the total deformation x"),
        (true, "k_elastic = F0 / |X1,el| (gap traverse left out)"),
    ] {
        let kv = |k: f64, ke: f64| 1e-6 * if elastic { ke } else { k };
        let tp = |q: &StiffnessPoint| (q.f, kv(q.k, q.k_elastic));
        let hp = |q: &FrfPoint| (q.f, kv(q.k, q.k_elastic));
        let mut p = Panel::new(
            format!(
                "Dynamic stiffness, F0 = {} kN, {}: {title}",
                sig4(s.amplitude * 1e-3),
                if study.settings.stiffness_mean == 0.0 {
                    "zero mean".to_string()
                } else {
                    format!("mean {} kN", sig4(study.settings.stiffness_mean * 1e-3))
                }
            ),
            "frequency f (Hz)",
            "dynamic stiffness (N/µm)",
        )
        .with(Axis::LOG, Axis::LOG, Legend::LowerLeft);
        let mut flagged: Vec<(f64, f64)> = Vec::new();
        let mut stops: Vec<(f64, f64)> = Vec::new();
        let mut folds: Vec<(f64, f64)> = Vec::new();
        let mut unknown = false;
        for (i, c) in s.curves.iter().enumerate() {
            let color = PALETTE[i];
            p.series.push(Series::new(
                crate::report::design_label(c.clearance, c.preload),
                c.points.iter().map(tp).collect(),
                color,
                Style::Points,
            ));
            flagged.extend(c.points.iter().filter(|q| !q.converged).map(tp));
            let Some(fc) = frf
                .clearances
                .iter()
                .find(|x| x.clearance == c.clearance && x.preload == c.preload)
            else {
                continue;
            };
            for (pts, style) in [(&fc.up, Style::Triangles), (&fc.down, Style::DownTriangles)] {
                if let Ok(pts) = pts {
                    p.series
                        .push(Series::new("", pts.iter().map(tp).collect(), color, style));
                    flagged.extend(pts.iter().filter(|q| !q.converged).map(tp));
                }
            }
            if let Ok(b) = &fc.branch {
                // Not joined across a break: a restart of a shooting branch, or a frequency
                // without an orbit between orbits shot at given frequencies.
                let pieces = b.pieces();
                for piece in &pieces {
                    for (stable, run) in stability_runs(piece) {
                        let style = stability_style(stable);
                        unknown |= stable.is_none();
                        let line = match run {
                            [q] => stroke(hp(q)),
                            _ => run.iter().map(hp).collect(),
                        };
                        p.series.push(Series::new("", line, color, style));
                    }
                }
                // The solutions at given frequencies (on the branch, or of another family that
                // a time run settles on): short strokes in their stability's style.
                for q in &b.at {
                    let style = stability_style(q.stable);
                    unknown |= q.stable.is_none();
                    p.series.push(Series::new("", stroke(hp(q)), color, style));
                }
                folds.extend(b.folds.iter().map(|f| {
                    // The fold's k_elastic is not carried: the nearest branch point's stands in
                    // for the marker's height in the lower panel.
                    let near = b
                        .points
                        .iter()
                        .min_by(|x, y| (x.f - f.f).abs().total_cmp(&(y.f - f.f).abs()));
                    let y = match (elastic, near) {
                        (true, Some(q)) => kv(q.k, q.k_elastic),
                        _ => 1e-6 * f.k,
                    };
                    (f.f, y)
                }));
                stops.extend(stop_marks(b).into_iter().map(hp));
            }
        }
        for (j, l) in s.linear.iter().enumerate() {
            let pts: Vec<(f64, f64)> = l.f.iter().zip(&l.k).map(|(&f, &k)| (f, 1e-6 * k)).collect();
            p.series.push(Series::new(
                format!(
                    "linearised 1/|G|, mean load {} kN (any b)",
                    sig4(l.mean_load * 1e-3)
                ),
                pts,
                [GREY, PALETTE[6]][j % 2],
                Style::Dotted,
            ));
        }
        // Marker keys (no points of their own), then the marks.
        for (label, style) in [
            ("time runs from the equilibrium", Style::Points),
            ("sweep up (from the previous point)", Style::Triangles),
            ("sweep down", Style::DownTriangles),
            ("periodic solution (frf), stable", Style::Line),
            ("periodic solution (frf), unstable", Style::Dashed),
        ] {
            if (style == Style::Triangles || style == Style::DownTriangles) && !frf.sweeps_run
                || (style == Style::Line || style == Style::Dashed) && !frf.branches_run
            {
                continue;
            }
            p.series.push(Series::new(label, Vec::new(), KEY, style));
        }
        if unknown {
            p.series.push(Series::new(
                "periodic solution (frf), stability not computed",
                Vec::new(),
                KEY,
                Style::Dotted,
            ));
        }
        if !folds.is_empty() {
            p.series
                .push(Series::new("fold", folds, PALETTE[6], Style::Crosses));
        }
        if !stops.is_empty() {
            p.series.push(Series::new(
                "solutions end short (no orbit beyond, or stopped; see the page)",
                stops,
                PALETTE[6],
                Style::Squares,
            ));
        }
        if !flagged.is_empty() {
            p.series.push(Series::new(
                format!(
                    "cycle limit reached (14 ringing decays; {} cycles at {} Hz)",
                    s.max_cycles,
                    tick(study.settings.stiffness_freqs.1)
                ),
                flagged,
                RGBColor(200, 0, 0),
                Style::Rings,
            ));
        }
        // Failed runs: marked at the bottom of the plotted range at their frequency.
        let floor = s
            .curves
            .iter()
            .flat_map(|c| c.points.iter())
            .map(|q| kv(q.k, q.k_elastic))
            .filter(|v| v.is_finite() && *v > 0.0)
            .fold(f64::INFINITY, f64::min);
        let failed: Vec<(f64, f64)> = s
            .curves
            .iter()
            .flat_map(|c| c.failed.iter())
            .map(|(f, _)| (*f, floor))
            .collect();
        if !failed.is_empty() && floor.is_finite() {
            p.series.push(Series::new(
                "solver failed (see the page)",
                failed,
                RGBColor(120, 0, 120),
                Style::Rings,
            ));
        }
        if elastic {
            // Where the elastic deformation's first harmonic passes near zero (the carriage's
            // inertia cancelling the spring force above a mode, or an impact-dominated cycle),
            // k_elastic = F0 / |X1,el| is a numerical artefact of 1e15 N/um and more; points
            // above CLIP_FACTOR times the largest total k are left out and counted in the title.
            let k_max = s
                .curves
                .iter()
                .flat_map(|c| c.points.iter())
                .map(|q| q.k * 1e-6)
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            let cap = CLIP_FACTOR * k_max;
            let mut left_out = 0;
            for series in &mut p.series {
                let before = series.pts.len();
                series.pts.retain(|(_, y)| !(y.is_finite() && *y > cap));
                left_out += before - series.pts.len();
            }
            if left_out > 0 && cap > 0.0 {
                p.title += &format!(
                    " ({left_out} points above {}x the largest k left out: x_el near zero)",
                    sig4(CLIP_FACTOR)
                );
            }
        }
        panels.push(p.legend_where_empty());
    }
    // A zoom of the upper panel around the branches' folds (around where they stopped when
    // none has a fold), where the coexisting solutions and the unstable pieces are too small to
    // see at full scale; the linearised curves are left out of it.
    let branches: Vec<_> = frf
        .clearances
        .iter()
        .filter_map(|c| c.branch.as_ref().ok())
        .collect();
    let mut marks: Vec<f64> = branches
        .iter()
        .flat_map(|b| b.folds.iter().map(|f| f.f))
        .collect();
    if marks.is_empty() {
        marks = branches
            .iter()
            .filter(|b| !b.converged)
            .filter_map(|b| b.points.last().map(|q| q.f))
            .collect();
    }
    marks.retain(|f| f.is_finite() && *f > 0.0);
    if !marks.is_empty() {
        // From the study frequency below the lowest mark to the one above the highest, so that
        // the zoom shows where the branches come from and what the time runs do beyond them.
        let study_f: Vec<f64> = s
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|q| q.f))
            .collect();
        let (lo, hi) = zoom_range(&marks, &study_f);
        let mut z = Panel::new(
            format!(
                "Zoom of the upper panel, {} - {} Hz: folds, unstable (dashed) pieces and branch ends",
                tick(lo.round()),
                tick(hi.round())
            ),
            "frequency f (Hz)",
            "dynamic stiffness k (N/µm)",
        )
        .with(Axis::lin(lo, hi), Axis::LIN, Legend::LowerLeft);
        z.series = panels[0]
            .series
            .iter()
            .filter(|x| x.style != Style::Dotted)
            .map(|x| Series::new("", window(&x.pts, lo, hi), x.color, x.style.clone()))
            .filter(|x| !x.pts.is_empty())
            .collect();
        panels.push(z);
    }
    let rows = panels.len();
    Ok(Figure {
        file: "dynamic_stiffness.svg".into(),
        svg: grid(
            "dynamic_stiffness.svg",
            (1000, 650 * rows as u32),
            rows,
            1,
            &panels,
        )?,
    })
}

/// The zoom's frequency range (Hz) around `marks`: from the largest of `study_f` below the
/// lowest mark to the smallest above the highest (8 % beyond a mark where there is none), with
/// 2 % to spare on each side.
fn zoom_range(marks: &[f64], study_f: &[f64]) -> (f64, f64) {
    let m_lo = marks.iter().copied().fold(f64::INFINITY, f64::min);
    let m_hi = marks.iter().copied().fold(0.0, f64::max);
    let below = study_f
        .iter()
        .copied()
        .filter(|&f| f < m_lo * (1.0 - 1e-9))
        .fold(f64::NAN, f64::max);
    let above = study_f
        .iter()
        .copied()
        .filter(|&f| f > m_hi * (1.0 + 1e-9))
        .fold(f64::NAN, f64::min);
    let lo = if below.is_nan() { m_lo / 1.08 } else { below };
    let hi = if above.is_nan() { m_hi * 1.08 } else { above };
    (lo / 1.02, hi * 1.02)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zoom_spans_the_neighbouring_study_frequencies() {
        let study = [1000.0, 2000.0, 3000.0, 4000.0];
        let (lo, hi) = zoom_range(&[3000.0], &study);
        assert!((lo - 2000.0 / 1.02).abs() < 1e-9 && (hi - 4000.0 * 1.02).abs() < 1e-9);
        let (lo, hi) = zoom_range(&[2500.0, 4000.0], &study);
        assert!((lo - 2000.0 / 1.02).abs() < 1e-9 && (hi - 4000.0 * 1.08 * 1.02).abs() < 1e-6);
    }

    fn pt(f: f64, stable: bool) -> FrfPoint {
        FrfPoint {
            f,
            k: 1.0,
            k_elastic: 1.0,
            k_pp: 1.0,
            phase: 0.0,
            stable: Some(stable),
            max_multiplier: 0.5,
            perturbation_growth: None,
            harmonics: 4,
        }
    }

    #[test]
    fn stability_runs_join_and_cover_every_point() {
        let pts = [pt(1.0, true), pt(2.0, true), pt(3.0, false), pt(4.0, true)];
        let runs = stability_runs(&pts);
        let fs: Vec<(Option<bool>, Vec<f64>)> = runs
            .iter()
            .map(|(s, r)| (*s, r.iter().map(|q| q.f).collect()))
            .collect();
        assert_eq!(
            fs,
            vec![
                (Some(true), vec![1.0, 2.0, 3.0]),
                (Some(false), vec![3.0, 4.0]),
                (Some(true), vec![4.0])
            ]
        );
        assert!(stability_runs(&[]).is_empty());
    }

    fn frf(points: Vec<FrfPoint>, breaks: Vec<usize>, gaps: Vec<(f64, f64)>) -> Frf {
        Frf {
            points,
            at: Vec::new(),
            folds: Vec::new(),
            h_converged: true,
            h_change: 0.0,
            harmonics: 0,
            converged: gaps.is_empty(),
            reason: None,
            breaks,
            gaps,
            continuation: false,
        }
    }

    #[test]
    fn solutions_are_not_joined_across_a_break_and_stop_before_a_gap() {
        let f = |v: Vec<&FrfPoint>| -> Vec<f64> { v.iter().map(|q| q.f).collect() };
        let pts = vec![pt(1.0, true), pt(2.0, true), pt(4.0, false), pt(5.0, false)];
        // Orbits sought at 1 to 5: 3 has none, so the orbit at 4 does not continue the one at 2.
        let b = frf(pts.clone(), vec![2], vec![(3.0, 3.0)]);
        let pieces: Vec<Vec<f64>> = b
            .pieces()
            .iter()
            .map(|r| r.iter().map(|q| q.f).collect())
            .collect();
        assert_eq!(pieces, vec![vec![1.0, 2.0], vec![4.0, 5.0]]);
        assert_eq!(f(stop_marks(&b)), vec![2.0]);
        // A frequency above the last without an orbit: the last point is marked too.
        let b = frf(pts.clone(), vec![2], vec![(3.0, 3.0), (6.0, 6.0)]);
        assert_eq!(f(stop_marks(&b)), vec![2.0, 5.0]);
        // A restart without a gap breaks the line but marks nothing.
        let b = frf(pts.clone(), vec![2], Vec::new());
        assert_eq!(b.pieces().len(), 2);
        assert!(stop_marks(&b).is_empty());
        // A continuation branch that ended short of its range: its last point.
        let mut b = frf(pts, Vec::new(), Vec::new());
        b.continuation = true;
        b.converged = false;
        assert_eq!(b.pieces().len(), 1);
        assert_eq!(f(stop_marks(&b)), vec![5.0]);
        assert!(frf(Vec::new(), vec![0], Vec::new()).pieces().is_empty());
    }
}
