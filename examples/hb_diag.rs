//! Diagnostic for docs/hb.md: the preloaded branch of `benches/hb.rs` (2 kN preload, 16 kN
//! zero mean, H = 4, 10 Hz - 5 kHz) traced with the continuation as `frf` does, its model
//! evaluations and corrector iterations counted, then the largest Floquet multiplier of every
//! k-th point (and of the points within 30 Hz of 2873.5 Hz) by the monodromies of
//! `hb::floquet`: integrated (copies under error control, the reference), the product of the
//! sample exponentials on the N Jacobian samples of the grid and on 512, and the product over
//! 32 and 16 intervals of averaged samples (`product_averaged`; 32 is what `frf` uses).
//!
//! `cargo run --release --example hb_diag -- [k]` (k = 15 by default, 0 for the trace only);
//! `NR`, `TOL` and `JS` override the residual samples, the Newton tolerance and the Jacobian
//! samples N.
use rollerscrew::hb::continuation::{self, Settings};
use rollerscrew::hb::prs::{solve_point, FrfSetup};
use rollerscrew::hb::{aft, floquet, Periodic};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use std::f64::consts::TAU;
use std::time::Instant;

/// A system that counts the evaluations of the one it wraps.
struct Counting<'a, S: ?Sized> {
    sys: &'a S,
    calls: std::sync::atomic::AtomicUsize,
}
impl<S: Periodic + ?Sized> Periodic for Counting<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&self, y: &[f64], tau: f64, dy: &mut [f64]) {
        self.calls
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.sys.rhs(y, tau, dy)
    }
    fn scale(&self, i: usize) -> f64 {
        self.sys.scale(i)
    }
    fn pinned(&self) -> Vec<rollerscrew::hb::Pin> {
        self.sys.pinned()
    }
    /// The wrapped system's own Jacobian (one-sided for the PRS: n + 1 evaluations counted).
    fn jacobian(&self, y: &[f64], tau: f64, jac: &mut [f64]) {
        self.calls
            .fetch_add(self.sys.dim() + 1, std::sync::atomic::Ordering::Relaxed);
        self.sys.jacobian(y, tau, jac)
    }
}

fn main() {
    let inp = Inputs {
        clearance: 0.0,
        preload: 2000.0,
        ..Inputs::default()
    };
    let m = Model::new(&Params::resolve(inp).expect("valid"), 0);
    let setup = FrfSetup {
        harmonics: Some(4),
        tol: std::env::var("TOL").ok().and_then(|s| s.parse().ok()),
        residual_samples: std::env::var("NR").ok().and_then(|s| s.parse().ok()),
        ..FrfSetup::default()
    };
    let t = Instant::now();
    let (sys, grid, y0) = solve_point(&m, &setup, 10.0, 4).expect("start");
    // `JS` overrides the Jacobian's samples N (the residual's stay).
    let grid = match std::env::var("JS").ok().and_then(|s| s.parse().ok()) {
        Some(js) => aft::Grid::oversampled(4, js, grid.residual_samples),
        None => grid,
    };
    println!(
        "start (time run and Newton at 10 Hz): {:.2} s",
        t.elapsed().as_secs_f64()
    );
    let set = Settings {
        tol: setup.tol.unwrap_or(rollerscrew::hb::prs::TOL),
        max_dlog_f: setup.max_dlog_f,
        target_iter: 8,
        max_iter: 20,
        chord: true,
        ..Settings::default()
    };
    let t = Instant::now();
    let cs = Counting {
        sys: &sys,
        calls: Default::default(),
    };
    let br = continuation::trace(&cs, &grid, &y0, TAU * 10.0, TAU * 10.0, TAU * 5000.0, &set);
    println!(
        "{} points in {:.2} s, {} rhs calls",
        br.points.len(),
        t.elapsed().as_secs_f64(),
        cs.calls.load(std::sync::atomic::Ordering::Relaxed)
    );
    let its: Vec<usize> = br.points.iter().map(|p| p.iterations).collect();
    println!(
        "iterations histogram: {:?}",
        (0..=20)
            .map(|k| its.iter().filter(|&&i| i == k).count())
            .collect::<Vec<_>>()
    );
    let n = sys.dim();
    let mut opts = rollerscrew::experiments::default_options(&m);
    let every: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(15);
    if every == 0 {
        return;
    }
    for (q, p) in br.points.iter().enumerate() {
        let f = p.omega / TAU;
        if q % every != 0 && (f - 2873.5).abs() > 30.0 {
            continue;
        }
        opts.h_max = 1e-4f64.min(1.0 / f / 8.0);
        let y0 = &grid.synthesise(&p.y, n)[..n];
        let t = Instant::now();
        let s = floquet::integrated(&sys, y0, p.omega, &opts).expect("mono");
        let t_int = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let lin = aft::linearise(&sys, &grid, &p.y, p.omega);
        let t_l = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let pr = floquet::product(&sys, &lin.samples, p.omega);
        let t_p = t.elapsed().as_secs_f64();
        let ns = lin.samples.len() / (n * n);
        let intervals = |k: usize| {
            floquet::product_averaged(&sys, &lin.samples, p.omega, (ns / k).max(1)).max_multiplier
        };
        let (i32, i16) = (intervals(32), intervals(16));
        let g512 = aft::Grid::new(4, 512);
        let pr512 = floquet::product(
            &sys,
            &aft::linearise(&sys, &g512, &p.y, p.omega).samples,
            p.omega,
        );
        println!(
            "f {f:9.3} it {:2}: integrated {:.4} ({:.3} s), product on the N = {ns} samples {:.4} ({:.4} s + lin {:.4} s), on 512 {:.4}, over 32 / 16 intervals: {i32:.4} {i16:.4}",
            p.iterations, s.max_multiplier, t_int, pr.max_multiplier, t_p, t_l, pr512.max_multiplier
        );
    }
}
