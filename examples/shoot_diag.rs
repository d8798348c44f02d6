//! Diagnostic of a shooting orbit across the default clearance (16 kN zero mean): at F Hz
//! (env `F`, default 260; clearance `B`, default 2e-5) the orbit from a time run settled
//! `SETTLE` periods (default 40) from the equilibrium, Newton to `TOL` (default 1e-6), its
//! largest multipliers, and the scaled distance from the orbit of a time run started on it after
//! each of 60 periods (an unstable orbit's distance grows, a stable one's stays at the
//! integrator's level). Where Newton fails: the run's change over one and two periods, and per
//! state its scale and its change over the last period. `UNIFORM=1` uses uniform load sharing
//! (the report's paper experiments).
use rollerscrew::experiments::default_options;
use rollerscrew::hb::{
    prs::{orbit_point, FrfSetup, HeldScrew},
    shooting, Periodic,
};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use std::f64::consts::TAU;

fn main() {
    let f: f64 = std::env::var("F").map_or(260.0, |v| v.parse().expect("F"));
    let b: f64 = std::env::var("B").map_or(2e-5, |v| v.parse().expect("B"));
    let p = Params::resolve(Inputs {
        clearance: b,
        load_sharing: if std::env::var("UNIFORM").is_ok() {
            rollerscrew::params::LoadSharing::Uniform
        } else {
            Inputs::default().load_sharing
        },
        ..Inputs::default()
    })
    .expect("params");
    let m = Model::new(&p, 0);
    let sys = HeldScrew::new(&m, &FrfSetup::default()).expect("held");
    let o = default_options(&m);
    let w = TAU * f;
    let np: usize = std::env::var("SETTLE").map_or(40, |v| v.parse().expect("SETTLE"));
    let y = shooting::settle(&sys, &sys.equilibrium, w, np, &o).expect("settle");
    let tol: f64 = std::env::var("TOL").map_or(1e-6, |v| v.parse().expect("TOL"));
    let orbit = match shooting::solve(
        &sys,
        w,
        &y,
        &o,
        &shooting::ShootSettings {
            tol,
            ..Default::default()
        },
    ) {
        Ok(o) => o,
        Err(e) => {
            println!("{f} Hz: {e}");
            // How periodic the time response is: the scaled change over one and two periods.
            let rf = shooting::reference(&sys, &y, w, &o).expect("ref");
            let scale = shooting::scales_of(&sys, &rf);
            let dist = |a: &[f64], b: &[f64]| {
                a.iter()
                    .zip(b)
                    .zip(&scale)
                    .map(|((a, b), s)| ((a - b) / s).abs())
                    .fold(0.0, f64::max)
            };
            let mut hist = vec![y.clone()];
            for _ in 0..60 {
                let next = shooting::settle(&sys, hist.last().unwrap(), w, 1, &o).expect("p");
                hist.push(next);
            }
            let mut line = String::new();
            for k in (2..=60).step_by(4) {
                line += &format!(
                    " {k}:{:.1e}/{:.1e}",
                    dist(&hist[k], &hist[k - 1]),
                    dist(&hist[k], &hist[k - 2])
                );
            }
            println!("change over one / two periods:{line}");
            let n = sys.dim();
            let last = &hist[60];
            let prev = &hist[59];
            for i in 0..n {
                println!(
                    "{:40} scale {:.3e} half {:.3e} typ {:.3e} change {:.2e}",
                    rollerscrew::model::state::name(i),
                    scale[i],
                    rf.half_range[i],
                    sys.scale(i),
                    ((last[i] - prev[i]) / scale[i]).abs()
                );
            }
            return;
        }
    };
    let pt = orbit_point(&sys, &orbit, &o).expect("point");
    println!(
        "{f} Hz: k {:.4} N/um phase {:.4} stable {} max {:.4} ({} iterations)",
        pt.k * 1e-6,
        pt.phase,
        pt.stable.map_or("null".into(), |s| s.to_string()),
        pt.max_multiplier,
        orbit.iterations
    );
    let rf = shooting::reference(&sys, &orbit.y0, w, &o).expect("ref");
    let scale = shooting::scales_of(&sys, &rf);
    let mut y = orbit.y0.clone();
    let mut line = String::new();
    for k in 1..=60 {
        y = shooting::settle(&sys, &y, w, 1, &o).expect("period");
        let d = y
            .iter()
            .zip(&orbit.y0)
            .zip(&scale)
            .map(|((a, b), s)| ((a - b) / s).abs())
            .fold(0.0, f64::max);
        if k % 5 == 0 {
            line += &format!(" {k}:{d:.2e}");
        }
    }
    println!("distance from the orbit after n periods:{line}");
}
