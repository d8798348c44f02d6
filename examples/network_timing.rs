//! Times the pieces of the model build on the thread network (issue 12): one roller's condensed
//! law, all five, and `Model::new`. `cargo run --release --example network_timing`.
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::model::Model;
use rollerscrew::network::condense;
use rollerscrew::params::Params;
use std::time::Instant;

fn main() {
    let p = Params::default_set();
    let i = &p.inputs;
    let e = MachiningErrors::of(&p, i.seed, 0);
    let reps = 20;
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(condense::roller_law(&p, &e, 0).unwrap());
    }
    println!(
        "one roller law: {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(Model::new(&p, 0));
    }
    println!(
        "Model::new (5 rollers): {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}
