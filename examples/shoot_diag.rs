//! Diagnostic of a shooting orbit across the default clearance (16 kN zero mean): at F Hz
//! (env `F`, default 260) the orbit from a converged time run, its largest multipliers, and the
//! scaled distance from the orbit of a time run started on it after each of 60 periods
//! (an unstable orbit's distance grows, a stable one's stays at the integrator's level).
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
        ..Inputs::default()
    })
    .expect("params");
    let m = Model::new(&p, 0);
    let sys = HeldScrew::new(&m, &FrfSetup::default()).expect("held");
    let o = default_options(&m);
    let w = TAU * f;
    let y = shooting::settle(&sys, &sys.equilibrium, w, 40, &o).expect("settle");
    let orbit = match shooting::solve(&sys, w, &y, &o, &shooting::ShootSettings::default()) {
        Ok(o) => o,
        Err(e) => {
            println!("{f} Hz: {e}");
            // How periodic the time response is: the scaled change over one and two periods.
            let rf = shooting::reference(&sys, &y, w, &o).expect("ref");
            let scale: Vec<f64> = (0..sys.dim())
                .map(|i| rf.half_range[i].max(sys.scale(i)))
                .collect();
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
            return;
        }
    };
    let pt = orbit_point(&sys, &orbit, &o).expect("point");
    println!(
        "{f} Hz: k {:.4} N/um phase {:.4} stable {} max {:.4} ({} iterations)",
        pt.k * 1e-6,
        pt.phase,
        pt.stable,
        pt.max_multiplier,
        orbit.iterations
    );
    let rf = shooting::reference(&sys, &orbit.y0, w, &o).expect("ref");
    let scale: Vec<f64> = (0..sys.dim())
        .map(|i| rf.half_range[i].max(sys.scale(i)))
        .collect();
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
