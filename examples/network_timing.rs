//! Times the pieces of the model build on the thread network (issue 12): one roller's condensed
//! law and `Model::new`, each with every table node solved (the tables are otherwise solved as
//! the lookups reach them). `cargo run --release --example network_timing`.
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
        let law = condense::roller_law(&p, &e, 0).unwrap();
        law.screw.columns().unwrap();
        std::hint::black_box(law);
    }
    println!(
        "one roller law: {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
    let t = Instant::now();
    for _ in 0..reps {
        let m = Model::new(&p, 0);
        m.solve_whole_tables().unwrap();
        std::hint::black_box(m);
    }
    println!(
        "Model::new (5 rollers): {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}
