//! Experiment 1: step response, its zoom and the ramp variant.

use super::sig4;
use super::*;

/// Step response and its zoom; the ramp variant.
pub fn step(study: &Study) -> Result<Vec<Figure>> {
    if let Some(why) = &study.step.not_available {
        return Ok(vec![
            unavailable("step_response.svg", "Step response", why)?,
            unavailable("step_ramp.svg", "Ramp response", why)?,
        ]);
    }
    let s = &study.step;
    let pair = |r: &crate::experiments::step::StepResult, title: &str, t_hi_ms: Option<f64>| {
        let mut p = Panel::new(title, "time t (ms)", "nut velocity (m/s)");
        let v: Vec<(f64, f64)> = ms(r.t.iter().copied().zip(r.v_nut.iter().copied()));
        let g: Vec<(f64, f64)> = ms(r.t.iter().copied().zip(r.v_rigid.iter().copied()));
        let (v, g) = match t_hi_ms {
            Some(h) => (window(&v, 0.0, h), window(&g, 0.0, h)),
            None => (v, g),
        };
        p.series.push(Series::new(
            "rigid reference L omega_in / 2pi",
            g,
            PALETTE[6],
            Style::Dashed,
        ));
        p.series
            .push(Series::new("bond-graph model", v, PALETTE[0], Style::Line));
        p.legend = Legend::LowerRight;
        p
    };
    let zoom_ms = tick_sig(study.step.zoom.t_end * 1e3);
    let step = grid(
        "step_response.svg",
        (1000, 860),
        2,
        1,
        &[
            pair(
                &s.full,
                &format!(
                    "Step of screw speed to {} rad/s under {} kN: whole run",
                    sig4(s.omega),
                    sig4(s.load * 1e-3)
                ),
                None,
            ),
            pair(&s.zoom, &format!("First {zoom_ms} ms"), None),
        ],
    )?;
    let ramp_ms = s.ramp_s * 1e3;
    let ramp = grid(
        "step_ramp.svg",
        (1000, 860),
        2,
        1,
        &[
            pair(
                &s.ramp,
                &format!(
                    "Ramp of screw speed over {ramp_ms} ms to {} rad/s under {} kN",
                    sig4(s.omega),
                    sig4(s.load * 1e-3)
                ),
                None,
            ),
            pair(
                &s.ramp,
                &format!("First {} ms of the ramp", 2.0 * ramp_ms),
                Some(2.0 * ramp_ms),
            ),
        ],
    )?;
    Ok(vec![
        Figure {
            file: "step_response.svg".into(),
            svg: step,
        },
        Figure {
            file: "step_ramp.svg".into(),
            svg: ramp,
        },
    ])
}
