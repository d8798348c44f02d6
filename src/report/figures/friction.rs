//! Experiments 2 and 3: friction force after a speed step, by speed and by slide-roll ratio.

use super::sig4;
use super::*;

/// Friction force against time for the speeds and for the slide-roll ratios.
pub fn friction(study: &Study) -> Result<Vec<Figure>> {
    let f = &study.friction;
    let zoom_ms = tick_sig(f.zoom_s * 1e3);
    let make = |runs: &[crate::review::FrictionRun],
                label: &dyn Fn(&crate::review::FrictionRun) -> String,
                what: &str,
                file: &str| {
        let mut whole = Panel::new(
            match &f.not_applicable {
                Some(why) => format!("Friction: not run, {why}"),
                None => format!(
                    "Friction force after a speed step ({what}), {} N",
                    sig4(f.load)
                ),
            },
            "time t (s), log scale",
            "friction force (N)",
        );
        whole.x = Axis::LOG;
        let mut zoom = Panel::new(
            format!("First {zoom_ms} ms"),
            "time t (ms)",
            "friction force (N)",
        );
        whole.legend = Legend::UpperLeft;
        zoom.legend = Legend::LowerRight;
        for (i, r) in runs.iter().enumerate() {
            let c = PALETTE[i % PALETTE.len()];
            // On the log time axis the start comes from the finely sampled run of the same
            // step, the rest from the long run.
            let t_join = r.zoom.t.last().copied().unwrap_or(0.0);
            let pts: Vec<(f64, f64)> = r
                .zoom
                .t
                .iter()
                .copied()
                .zip(r.zoom.force.iter().copied())
                .filter(|p| p.0 > 0.0 && p.0 < t_join)
                .chain(
                    r.run
                        .t
                        .iter()
                        .copied()
                        .zip(r.run.force.iter().copied())
                        .filter(|p| p.0 >= t_join),
                )
                .collect();
            whole.series.push(Series::new(
                format!("{} (response {:.3} s)", label(r), r.run.response_time),
                decimate(&pts, 2400, true),
                c,
                Style::Line,
            ));
            let z: Vec<(f64, f64)> = ms(r.zoom.t.iter().copied().zip(r.zoom.force.iter().copied()));
            zoom.series.push(Series::new(
                label(r),
                decimate(&z, 2400, false),
                c,
                Style::Line,
            ));
        }
        // Response times as markers on the steady value.
        let marks: Vec<(f64, f64)> = runs
            .iter()
            .map(|r| (r.run.response_time, r.run.steady_friction))
            .collect();
        whole.series.push(Series::new(
            "response time (5 % band)",
            marks,
            PALETTE[6],
            Style::Rings,
        ));
        grid(file, (1000, 900), 2, 1, &[whole, zoom]).map(|svg| Figure {
            file: file.into(),
            svg,
        })
    };
    Ok(vec![
        make(
            &f.speeds,
            &|r| format!("omega_S = {} rad/s", round3(r.omega)),
            &format!("s = {}", f.speeds.first().map_or(0.0, |r| r.slide_roll)),
            "friction_speed.svg",
        )?,
        make(
            &f.slide_rolls,
            &|r| format!("s = {}", r.slide_roll),
            &format!(
                "omega_S = {} rad/s",
                round3(study.settings.friction_slide_omega)
            ),
            "friction_slide_roll.svg",
        )?,
    ])
}

/// A speed (rad/s) to three decimals for a label: 12.5 stays "12.5", a scaled 125.6000000001
/// reads "125.6".
fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}
