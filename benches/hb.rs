//! Harmonic-balance branch against the time-domain `stiffness` sweep over the same
//! frequencies, timed side by side in one run (issue 13; docs/performance.md).
//!
//! `cargo bench --bench hb` (one timing each: a branch takes seconds, not microseconds).
//! Case: preloaded 2 kN, 16 kN amplitude, zero mean (the load crosses the Hertz lift-off),
//! 10 Hz - 5 kHz, H = 4; `HB_BENCH_CLEARANCE=2e-5` runs the 0.02 mm clearance instead.

use rollerscrew::experiments::{default_options, stiffness};
use rollerscrew::hb::prs::{branch, FrfSetup};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use std::time::Instant;

fn main() {
    let clearance: f64 = std::env::var("HB_BENCH_CLEARANCE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0);
    let inp = Inputs {
        clearance,
        preload: if clearance > 0.0 { 0.0 } else { 2000.0 },
        ..Inputs::default()
    };
    let m = Model::new(&Params::resolve(inp).expect("valid"), 0);
    let base = FrfSetup {
        harmonics: Some(4),
        ..FrfSetup::default()
    };
    let t = Instant::now();
    let r = branch(
        &m,
        &FrfSetup {
            stability: false,
            ..base.clone()
        },
    )
    .expect("branch");
    let t_branch = t.elapsed().as_secs_f64();
    println!(
        "hb branch without stability: {} points, {:.2} s (reached the end: {})",
        r.points.len(),
        t_branch,
        r.converged
    );
    let freqs: Vec<f64> = r.points.iter().map(|p| p.f).collect();
    let t = Instant::now();
    let rs = branch(&m, &base).expect("branch");
    let t_stab = t.elapsed().as_secs_f64();
    println!(
        "hb branch with stability: {} points, {:.2} s ({} unstable)",
        rs.points.len(),
        t_stab,
        rs.points.iter().filter(|p| p.stable == Some(false)).count()
    );
    let setup =
        stiffness::with_physics_bounds(&m, &stiffness::StiffnessSetup::default()).expect("bounds");
    let t = Instant::now();
    let pts = stiffness::sweep(&m, &freqs, &setup, &default_options(&m), None).expect("sweep");
    let t_time = t.elapsed().as_secs_f64();
    println!(
        "time-domain stiffness sweep over the same {} frequencies (rayon, this machine's cores): {:.2} s ({} converged)",
        freqs.len(),
        t_time,
        pts.iter().filter(|p| p.converged).count()
    );
}
