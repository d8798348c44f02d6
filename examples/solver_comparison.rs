//! The explicit Dopri5 against the linearly implicit Rosenbrock candidates (Rodas4 and the
//! W-method ROS34PW2) on the default assembly, at a few tolerances each. The error is the
//! largest deviation of the axial deformation x = (L/2pi) theta_in - u_N from a Dopri5
//! reference at rtol 1e-10, sampled through the dense output at 1001 uniform times, relative to
//! max |x_ref|. Prints a markdown table (docs/solver.md), then the work on problem (b) for a
//! few widths of the flank damping ramp.
//!
//! `cargo run --release --example solver_comparison`

use rollerscrew::experiments::{integrator_options, step};
use rollerscrew::model::drive::{Drive, Force, Speed};
use rollerscrew::model::{Driven, Model};
use rollerscrew::params::{Inputs, Params};
use rollerscrew::solver::rosenbrock::{self, Method};
use rollerscrew::solver::{dopri5, Control, Options, SolverError, Stats, StepView};
use rollerscrew::statics;
use std::time::Instant;

/// An integrator under test.
#[derive(Debug, Clone, Copy)]
enum Candidate {
    Dopri5,
    Ros(Method),
}

impl Candidate {
    fn name(self) -> &'static str {
        match self {
            Candidate::Dopri5 => "Dopri5",
            Candidate::Ros(m) => m.name(),
        }
    }
}

/// One problem: a driven model, its initial state and the sample times.
struct Problem<'a> {
    name: &'static str,
    sys: Driven<'a>,
    y0: Vec<f64>,
    t_end: f64,
    times: Vec<f64>,
}

/// Integrator options at relative tolerance `rtol`, the absolute ones scaled with it from the
/// analyses' default (rtol 1e-6, 1e-10 m, 1e-6 m/s).
fn options(model: &Model, rtol: f64) -> Options {
    integrator_options(model, rtol, 1e-4 * rtol, rtol)
}

/// Runs `cand` on `prob`; returns the work, the deformation at the sample times and the wall
/// time (s).
fn solve(
    cand: Candidate,
    prob: &Problem,
    opts: &Options,
) -> Result<(Stats, Vec<f64>, f64), SolverError> {
    let model = prob.sys.model;
    let drive = prob.sys.drive;
    let mut y = prob.y0.clone();
    let mut xs = Vec::with_capacity(prob.times.len());
    xs.push(model.deformation(&y, &drive.at(prob.times[0])));
    let mut scratch = vec![0.0; y.len()];
    let mut next = 1usize;
    let mut obs = |s: &StepView| {
        while next < prob.times.len() && prob.times[next] <= s.t1 {
            let t = prob.times[next];
            s.interpolate_all(t, &mut scratch);
            xs.push(model.deformation(&scratch, &drive.at(t)));
            next += 1;
        }
        Control::Continue
    };
    let start = Instant::now();
    let stats = match cand {
        Candidate::Dopri5 => dopri5::integrate(&prob.sys, 0.0, &mut y, prob.t_end, opts, &mut obs)?,
        Candidate::Ros(m) => {
            rosenbrock::integrate_with(m, &prob.sys, 0.0, &mut y, prob.t_end, opts, &mut obs)?
        }
    };
    let wall = start.elapsed().as_secs_f64();
    // The last sample sits at t_end; guard against rounding in the final step.
    while xs.len() < prob.times.len() {
        xs.push(model.deformation(&y, &drive.at(prob.t_end)));
    }
    Ok((stats, xs, wall))
}

/// Work on problem (b) at the damping ramp `ramp_m` (m) of the flank law: the candidates at
/// rtol `rtol`, with the accepted steps that end within 0.25 ms of a zero crossing of the force
/// (t = k 5 ms, where the 200 thread dampers switch) and the smallest accepted step.
fn switching_work(ramp_m: f64, rtol: f64) -> Result<(), Box<dyn std::error::Error>> {
    let params = Params::resolve(Inputs {
        damping_ramp: ramp_m,
        ..Inputs::default()
    })?;
    let model = Model::new(&params, 0);
    let y0 = statics::solve(&model, 0.0, 0.0)?.y;
    let sys = Driven {
        model: &model,
        drive: Drive {
            speed: Speed::Held,
            force: Force {
                mean: 0.0,
                amplitude: 16_000.0,
                freq_hz: 100.0,
            },
        },
    };
    let opts = options(&model, rtol);
    for cand in [
        Candidate::Dopri5,
        Candidate::Ros(Method::Rodas4),
        Candidate::Ros(Method::Ros34pw2),
    ] {
        let mut y = y0.clone();
        let (mut near, mut h_min) = (0usize, f64::INFINITY);
        let obs = |s: &StepView| {
            let crossing = (s.t1 / 5e-3).round() * 5e-3;
            if (s.t1 - crossing).abs() < 0.25e-3 {
                near += 1;
            }
            h_min = h_min.min(s.t1 - s.t0);
            Control::Continue
        };
        let st = match cand {
            Candidate::Dopri5 => dopri5::integrate(&sys, 0.0, &mut y, 0.02, &opts, obs)?,
            Candidate::Ros(m) => {
                rosenbrock::integrate_with(m, &sys, 0.0, &mut y, 0.02, &opts, obs)?
            }
        };
        println!(
            "| {ramp_m:.0e} | {} | {rtol:.0e} | {} | {} | {} | {} | {near} | {h_min:.1e} |",
            cand.name(),
            st.steps,
            st.rejected,
            st.rhs_evals,
            st.jacobians
        );
    }
    Ok(())
}

/// Linearised modes of `sys` at state `y` (t = 0): (frequency in Hz, damping ratio) of the
/// oscillatory eigenvalues of a central-difference Jacobian, and the largest |lambda| (1/s).
/// Natural frequencies (Hz) and damping ratios, and the largest |lambda| (1/s).
type ModeList = (Vec<(f64, f64)>, f64);

fn modes(sys: &Driven, y: &[f64]) -> Result<ModeList, Box<dyn std::error::Error>> {
    use rollerscrew::solver::OdeSystem;
    let n = y.len();
    let mut jac = faer::Mat::<f64>::zeros(n, n);
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for c in 0..n {
        let d = 1e-7 * y[c].abs().max(1e-9);
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[c] += d;
        ym[c] -= d;
        sys.rhs(0.0, &yp, &mut fp);
        sys.rhs(0.0, &ym, &mut fm);
        for r in 0..n {
            jac[(r, c)] = (fp[r] - fm[r]) / (2.0 * d);
        }
    }
    let ev = jac
        .eigenvalues()
        .map_err(|e| format!("eigenvalues: {e:?}"))?;
    let mut osc: Vec<(f64, f64)> = ev
        .iter()
        .filter(|z| z.im > 1.0)
        .map(|z| (z.im / (2.0 * std::f64::consts::PI), -z.re / z.norm()))
        .collect();
    osc.sort_by(|a, b| a.0.total_cmp(&b.0));
    let fastest = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
    Ok((osc, fastest))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t_end = 0.02;
    let samples = 1001;
    let times: Vec<f64> = (0..samples)
        .map(|i| t_end * i as f64 / (samples - 1) as f64)
        .collect();

    // (a) The step run of experiments::step: no clearance, no errors.
    let p_step = Params::resolve(Inputs {
        clearance: 0.0,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    })?;
    let m_step = Model::new(&p_step, 0);
    let setup = step::StepSetup {
        omega: 62.8,
        load_n: 16_000.0,
        t_end,
        ramp_s: 0.0,
        samples,
    };
    let eq_step = statics::solve(&m_step, setup.load_n, 0.0)?;
    // (b) Held screw under a 100 Hz zero-mean force, default clearance and IT5 errors.
    let p_def = Params::default_set();
    let m_def = Model::new(&p_def, 0);
    let eq_held = statics::solve(&m_def, 0.0, 0.0)?;
    let problems = [
        Problem {
            name: "step 62.8 rad/s, 16 kN, b = 0",
            sys: Driven {
                model: &m_step,
                drive: setup.drive(),
            },
            y0: eq_step.y.clone(),
            t_end,
            times: times.clone(),
        },
        Problem {
            name: "held, 16 kN sin 100 Hz, b = 0.02 mm, IT5",
            sys: Driven {
                model: &m_def,
                drive: Drive {
                    speed: Speed::Held,
                    force: Force {
                        mean: 0.0,
                        amplitude: 16_000.0,
                        freq_hz: 100.0,
                    },
                },
            },
            y0: eq_held.y.clone(),
            t_end,
            times: times.clone(),
        },
    ];
    let candidates = [
        (Candidate::Dopri5, vec![1e-4, 1e-6, 1e-8]),
        (Candidate::Ros(Method::Rodas4), vec![1e-3, 1e-5, 1e-7]),
        (Candidate::Ros(Method::Ros34pw2), vec![1e-3, 1e-5, 1e-7]),
    ];
    let repeats = 3;

    // What limits an explicit step: the linearised modes at the loaded equilibrium.
    let held_loaded = Driven {
        model: &m_def,
        drive: Drive {
            speed: Speed::Held,
            force: Force::constant(16_000.0),
        },
    };
    let (osc, fastest) = modes(&held_loaded, &statics::solve(&m_def, 16_000.0, 0.0)?.y)?;
    let list: Vec<String> = osc
        .iter()
        .map(|(f, z)| format!("{f:.0} Hz (zeta {z:.3})"))
        .collect();
    println!(
        "Modes of the default assembly held under 16 kN: {}",
        list.join(", ")
    );
    println!("Largest |lambda| {fastest:.3e} 1/s: Dopri5 is stable up to h of about 3.3 / |lambda| = {:.2e} s", 3.3 / fastest);
    println!();
    println!("| problem | method | rtol | steps | rejected | RHS calls | Jacobians | wall (ms) | rel. error of x |");
    println!("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |");
    for prob in &problems {
        let model = prob.sys.model;
        let (rs, x_ref, rw) = solve(Candidate::Dopri5, prob, &options(model, 1e-10))?;
        let x_scale = x_ref.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let rel_err = |xs: &[f64]| {
            xs.iter()
                .zip(&x_ref)
                .fold(0.0f64, |a, (x, r)| a.max((x - r).abs()))
                / x_scale
        };
        println!(
            "| {} | Dopri5 (reference) | 1e-10 | {} | {} | {} | {} | {:.1} | - |",
            prob.name,
            rs.steps,
            rs.rejected,
            rs.rhs_evals,
            rs.jacobians,
            1e3 * rw
        );
        // How far the reference is from a tighter one bounds its own error.
        let (cs, x_chk, cw) = solve(Candidate::Dopri5, prob, &options(model, 1e-11))?;
        println!(
            "| {} | Dopri5 (reference check) | 1e-11 | {} | {} | {} | {} | {:.1} | {:.2e} |",
            prob.name,
            cs.steps,
            cs.rejected,
            cs.rhs_evals,
            cs.jacobians,
            1e3 * cw,
            rel_err(&x_chk)
        );
        for (cand, tols) in &candidates {
            for &rtol in tols {
                let opts = options(model, rtol);
                let mut walls = Vec::with_capacity(repeats);
                let mut outcome = None;
                for _ in 0..repeats {
                    match solve(*cand, prob, &opts) {
                        Ok((st, xs, w)) => {
                            walls.push(w);
                            outcome = Some(Ok((st, xs)));
                        }
                        Err(e) => {
                            outcome = Some(Err(e));
                            break;
                        }
                    }
                }
                match outcome {
                    Some(Ok((st, xs))) => {
                        let err = rel_err(&xs);
                        println!(
                            "| {} | {} | {:.0e} | {} | {} | {} | {} | {:.1} | {:.2e} |",
                            prob.name,
                            cand.name(),
                            rtol,
                            st.steps,
                            st.rejected,
                            st.rhs_evals,
                            st.jacobians,
                            1e3 * median(walls),
                            err
                        );
                    }
                    Some(Err(e)) => println!(
                        "| {} | {} | {:.0e} | failed: {e} | | | | | |",
                        prob.name,
                        cand.name(),
                        rtol
                    ),
                    None => unreachable!("at least one repeat runs"),
                }
            }
        }
    }
    println!();
    println!("Problem (b) against the damping ramp of the flank law (src/contact/flank.rs):");
    println!();
    println!("| damping ramp (m) | method | rtol | steps | rejected | RHS calls | Jacobians | steps within 0.25 ms of F = 0 | smallest step (s) |");
    println!("| ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |");
    for ramp in [1e-9, 1e-7, 1e-6] {
        switching_work(ramp, 1e-5)?;
    }
    Ok(())
}
