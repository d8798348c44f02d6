//! Band points by harmonic balance against time runs on machining-error draws (issue 27 item 1):
//! for each design of a config's two branches, the first draws' band stiffness both ways, their
//! largest relative difference per point and the time each method took.
//!
//!     cargo run --release --example band_probe -- [CONFIG] [DRAWS]

use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::model::Model;
use rollerscrew::optimise::surrogate;
use rollerscrew::optimise::Design;
use rollerscrew::params::{Inputs, Params};
use rollerscrew::robust::{self, Setup};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let p = match args.next().filter(|a| a != "-") {
        Some(path) => {
            let text = std::fs::read_to_string(&path).expect("config");
            Params::resolve(Inputs::from_toml(&text).expect("config")).expect("params")
        }
        None => Params::default_set(),
    };
    let draws: u64 = args.next().map_or(10, |a| a.parse().expect("draws"));
    let setup = Setup::new(&p).expect("setup");
    let lift = setup.load.lift_off_preload;
    println!(
        "mean {} N, amplitude {} N, band {:?} Hz, lift-off preload {lift:.0} N",
        setup.load.mean, setup.load.amplitude, setup.load.freqs
    );
    let designs = [
        Design {
            clearance: 0.0,
            preload: 0.5 * lift,
        },
        Design {
            clearance: 0.0,
            preload: 1.5 * lift,
        },
        Design {
            clearance: 0.0,
            preload: 4.0 * lift,
        },
        Design {
            clearance: 0.0,
            preload: 0.0,
        },
        Design {
            clearance: 1e-5,
            preload: 0.0,
        },
        Design {
            clearance: 2e-5,
            preload: 0.0,
        },
    ];
    for d in designs {
        let sd = setup.with_design(d).expect("design");
        let t = Instant::now();
        let start = robust::nominal_start(&sd).expect("start");
        let t_start = t.elapsed().as_secs_f64();
        let hs: Vec<String> = start
            .as_ref()
            .and_then(|s| s.balance.as_ref())
            .map_or(vec![], |s| {
                s.points
                    .iter()
                    .map(|q| {
                        q.as_ref().map_or("-".into(), |q| {
                            format!("H{} {:.1e}", q.grid.harmonics, q.h_change)
                        })
                    })
                    .collect()
            });
        let (mut tb, mut tt, mut worst, mut bal) = (0.0, 0.0, 0.0f64, 0);
        for j in 0..draws {
            let pp = &sd.params;
            let e = MachiningErrors::of(pp, pp.inputs.seed, j);
            let m = Model::with_errors(pp, &e);
            let t = Instant::now();
            let b =
                surrogate::band_stiffness_from(&m, &sd.load, d, start.as_ref()).expect("balance");
            tb += t.elapsed().as_secs_f64();
            let t = Instant::now();
            let r = surrogate::band_stiffness_from(&m, &sd.load, d, None).expect("time");
            tt += t.elapsed().as_secs_f64();
            bal += b.balanced;
            for (x, y) in b.k.iter().zip(&r.k) {
                worst = worst.max(((x - y) / y).abs());
            }
        }
        println!(
            "b {:5.1} um P {:7.1} N: start {:.3} s [{}]; {} draws: balance {:.3} s ({} of {} points), time {:.3} s, worst rel diff {:.2e}",
            d.clearance * 1e6, d.preload, t_start, hs.join(", "), draws, tb, bal,
            draws as usize * sd.load.freqs.len(), tt, worst
        );
    }
}
