//! Cost of the report's harmonic-balance branches (docs/performance.md, issue 13): for each
//! clearance of the report's dynamic-stiffness study (the paper's model, uniform load sharing,
//! 16 kN zero mean, 10 Hz - 5 kHz) `hb::prs::study` with the points capped, timed, with the
//! number of points, the last frequency and why the branch stopped.
//!
//! `cargo run --release --example frf_report_cost -- [MAX_POINTS] [stability 0|1]`
//! (MAX_POINTS 0 for the continuation's default); `CLEARANCES=1e-5,2e-5` chooses clearances,
//! `H=4` fixes the harmonic count, `DLOGF=0.1` sets the largest step in ln f, `FLO=50` the
//! lower end (Hz).
use rollerscrew::hb::prs::{study, FrfSetup};
use rollerscrew::params::{Inputs, LoadSharing, Params};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cap: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    let stability = args.get(2).is_none_or(|s| s != "0");
    let bs: Vec<f64> = std::env::var("CLEARANCES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.parse().ok()).collect())
        .unwrap_or_else(|| vec![1e-5, 2e-5, 3e-5]);
    for b in bs {
        let inp = Inputs {
            clearance: b,
            preload: 0.0,
            load_sharing: LoadSharing::Uniform,
            ..Inputs::default()
        };
        let p = Params::resolve(inp).expect("valid");
        let setup = FrfSetup {
            stability,
            max_points: (cap > 0).then_some(cap),
            harmonics: std::env::var("H").ok().and_then(|s| s.parse().ok()),
            f_lo: std::env::var("FLO")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(FrfSetup::default().f_lo),
            max_dlog_f: std::env::var("DLOGF")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(FrfSetup::default().max_dlog_f),
            ..FrfSetup::default()
        };
        let t = Instant::now();
        match study(&p, &setup) {
            Ok(r) => println!(
                "b = {:.3} mm: {:.2} s, {} points to {:.1} Hz, H = {} (h_converged {}), {} folds, {} unstable, converged {}, reason {:?}",
                b * 1e3,
                t.elapsed().as_secs_f64(),
                r.points.len(),
                r.points.last().map_or(f64::NAN, |q| q.f),
                r.harmonics,
                r.h_converged,
                r.folds.len(),
                r.points.iter().filter(|q| !q.stable).count(),
                r.converged,
                r.reason
            ),
            Err(e) => println!(
                "b = {:.3} mm: {:.2} s, failed: {e}",
                b * 1e3,
                t.elapsed().as_secs_f64()
            ),
        }
    }
}
