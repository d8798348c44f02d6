//! Diagnostic for docs/hb.md (A36): the preloaded branch of tests/suite/hb_prs.rs (2 kN preload,
//! 16 kN zero mean, H = 4, from LO Hz to 5 kHz) at several residual sample counts N_r, with k
//! and phase of the solutions at the test's frequencies 150, 1000, 2830 and 4000 Hz (a missing
//! one: Newton did not converge there).
//!
//! `NRS=1024,2048,4096 TOL=1e-6 cargo run --release --example hb_samples -- [LO]` (LO = 100 Hz
//! by default; TOL = 1e-7 and NRS = 1024,2048,4096 when not given).
use rollerscrew::hb::prs::{branch, FrfSetup};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use std::time::Instant;

fn main() {
    let inp = Inputs {
        clearance: 0.0,
        preload: 2000.0,
        ..Inputs::default()
    };
    let m = Model::new(&Params::resolve(inp).expect("valid"), 0);
    let freqs = [150.0, 1000.0, 2830.0, 4000.0];
    let lo: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100.0);
    let tol: f64 = std::env::var("TOL")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1e-7);
    let nrs: Vec<usize> = std::env::var("NRS")
        .ok()
        .map(|s| s.split(',').map(|x| x.parse().unwrap()).collect())
        .unwrap_or(vec![1024, 2048, 4096]);
    for nr in nrs {
        let setup = FrfSetup {
            amplitude_n: 16_000.0,
            mean_n: 0.0,
            f_lo: lo,
            f_hi: 5000.0,
            harmonics: Some(4),
            stability: false,
            at: freqs.to_vec(),
            residual_samples: Some(nr),
            tol: Some(tol),
            ..FrfSetup::default()
        };
        let t = Instant::now();
        let r = branch(&m, &setup).expect("branch");
        print!(
            "N_r {nr:5}: {} points, {:.2} s, converged {}:",
            r.points.len(),
            t.elapsed().as_secs_f64(),
            r.converged
        );
        for p in &r.at {
            print!("  {:.0} Hz k {:.6} ph {:.6}", p.f, p.k * 1e-6, p.phase);
        }
        println!();
    }
}
