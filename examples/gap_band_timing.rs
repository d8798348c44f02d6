//! Times the robust section's band points on a clearance design, where the load cycle crosses
//! the play and the points run in time (docs/performance.md, "The condensed tables' lookup"):
//! the default screw at b = 2 um (or the clearance given, m), its two-point band, the
//! error-free assembly and six component-model draws, each point from the static equilibrium
//! and from the error-free point's final state.
//!
//! With a config (TOML) as the second argument, its screw at its own design and band instead
//! (the clearance argument then replaces its clearance unless it is `own`).
//!
//!     cargo run --release --example gap_band_timing [-- 2e-6 [examples/configs/clearance_16mm.toml]]
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::experiments::stiffness as st;
use rollerscrew::model::Model;
use rollerscrew::optimise::Design;
use rollerscrew::params::Params;
use rollerscrew::robust::Setup;
use std::time::Instant;

fn main() {
    let arg = std::env::args().nth(1);
    let config = std::env::args().nth(2);
    let base = match &config {
        Some(path) => Params::resolve(
            rollerscrew::params::Inputs::from_toml(
                &std::fs::read_to_string(path).expect("a readable config"),
            )
            .expect("a valid config"),
        )
        .expect("valid parameters"),
        None => Params::default_set(),
    };
    let b: f64 = match arg.as_deref() {
        Some("own") => base.inputs.clearance,
        Some(a) => a.parse().expect("a clearance in m"),
        None => 2e-6,
    };
    let mut inp = base.inputs.clone();
    if config.is_none() {
        let mut lim = rollerscrew::optimise::limits_of(&base);
        lim.band_points = 2;
        inp.design_limits = Some(lim);
    }
    let p = Params::resolve(inp).expect("params");
    let setup = Setup::new(&p)
        .expect("setup")
        .with_design(Design {
            clearance: b,
            preload: 0.0,
        })
        .expect("design");
    let load = &setup.load;
    println!(
        "mean {} N, amplitude {} N, band {:?} Hz",
        load.mean, load.amplitude, load.freqs
    );
    let pp = &setup.params;
    let nominal = Model::with_errors(pp, &MachiningErrors::none(pp.rollers(), pp.threads()));
    let (s, opts) = rollerscrew::optimise::surrogate::time_setup(&nominal, load).expect("bounds");
    let t_all = Instant::now();
    let mut finals = Vec::new();
    for &f in &load.freqs {
        let (pt, y) = st::point_from(&nominal, f, &s, &opts, None).expect("point");
        println!(
            "error-free f {f:.1} Hz: k {:.6e} N/m, {} cycles",
            pt.k, pt.cycles
        );
        finals.push(y);
    }
    for j in 0..6u64 {
        let m = Model::with_errors(pp, &MachiningErrors::of(pp, pp.inputs.seed, j));
        for (i, &f) in load.freqs.iter().enumerate() {
            let (a, _) = st::point_from(&m, f, &s, &opts, None).expect("point");
            let (w, _) = st::point_from(&m, f, &s, &opts, Some(&finals[i])).expect("point");
            println!(
                "draw {j} f {f:.1} Hz: from rest k {:.6e} ({} cycles, {} steps), from the error-free state k {:.6e} ({} cycles, {} steps), difference {:.1e}",
                a.k, a.cycles, a.steps, w.k, w.cycles, w.steps, (w.k - a.k) / a.k
            );
        }
    }
    println!("{:.3} s wall", t_all.elapsed().as_secs_f64());
}
