//! Solves the static metrics of every robust draw of a config over a grid of designs and
//! prints the draws whose solve fails (issue 25 item 9: a long `optimise --robust` died on one
//! draw's thread-network solve).
//!
//!     cargo run --release --example robust_draw_probe -- examples/configs/double_nut_24mm.toml

use rollerscrew::optimise::Design;
use rollerscrew::params::{Inputs, Params};
use rollerscrew::robust::{self, Setup};

fn main() {
    let path = std::env::args().nth(1).expect("a config path");
    let text = std::fs::read_to_string(&path).expect("config");
    let p = Params::resolve(Inputs::from_toml(&text).expect("config")).expect("params");
    let setup = Setup::new(&p).expect("setup");
    let seed = p.inputs.seed;
    let mut designs: Vec<Design> = (0..16)
        .map(|k| Design {
            clearance: 0.0,
            preload: 200.0 * (60.0f64).powf(k as f64 / 15.0),
        })
        .collect();
    designs.extend((0..4).map(|k| Design {
        clearance: 1e-5 * k as f64,
        preload: 0.0,
    }));
    let js: Vec<u64> = (0..100).collect();
    let mut failed = 0;
    for d in designs {
        let sd = setup.with_design(d).expect("design");
        for s in [seed, seed.wrapping_add(robust::cvar::VERIFY_SEED_OFFSET)] {
            let draws = robust::try_limit_draws(&sd, s, &js).expect("no input error");
            for f in draws.iter().filter_map(|r| r.as_ref().err()) {
                failed += 1;
                println!("{f}");
            }
        }
    }
    println!("{failed} failed");
}
