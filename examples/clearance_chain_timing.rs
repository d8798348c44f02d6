//! Times a draw's models at the clearance branch's three grid designs built one by one against
//! built as a chain, each clearance's table nodes started from the one before
//! (`Model::with_errors_from`, docs/performance.md). Alternates the two ways three times over
//! the same draws. `cargo run --release --example clearance_chain_timing [CONFIG]`.
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};
use std::time::Instant;

fn main() {
    let base = match std::env::args().nth(1) {
        Some(path) => {
            let text = std::fs::read_to_string(&path).expect("config readable");
            Inputs::from_toml(&text).expect("config parses")
        }
        None => Params::default_set().inputs.clone(),
    };
    let at = |c: f64| {
        let mut inp = base.clone();
        inp.preload = 0.0;
        inp.clearance = c;
        Params::resolve(inp).expect("design resolves")
    };
    // The default report's class-7 clearance grid spans about 2 to 10 um: three designs.
    let designs: Vec<Params> = [2e-6, 6e-6, 1e-5].into_iter().map(at).collect();
    let draws = 20u64;
    let seed = designs[0].inputs.seed;
    let (mut one_by_one, mut chained) = (0.0, 0.0);
    for _ in 0..3 {
        let t = Instant::now();
        for j in 0..draws {
            for p in &designs {
                let e = MachiningErrors::of(p, seed, j);
                let m = Model::with_errors(p, &e);
                m.solve_whole_tables().expect("tables solve");
                std::hint::black_box(m);
            }
        }
        one_by_one += t.elapsed().as_secs_f64();
        let t = Instant::now();
        for j in 0..draws {
            let mut warm = None;
            for p in &designs {
                let e = MachiningErrors::of(p, seed, j);
                let (m, nodes) = Model::with_errors_from(p, &e, warm.as_deref());
                m.solve_whole_tables().expect("tables solve");
                std::hint::black_box(m);
                if nodes.is_some() {
                    warm = nodes;
                }
            }
        }
        chained += t.elapsed().as_secs_f64();
    }
    let per = |s: f64| s * 1e3 / (3.0 * draws as f64);
    println!(
        "three clearances per draw: one by one {:.2} ms, chained {:.2} ms, ratio {:.3}",
        per(one_by_one),
        per(chained),
        chained / one_by_one
    );
}
