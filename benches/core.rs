//! Benchmarks of issue 2: one right-hand-side evaluation of the default model (5 rollers x
//! 20 threads x 2 interfaces, default clearance and IT5 errors) at a loaded static equilibrium,
//! with and without friction, and the step run of the paper's validation (0.05 s).
//!
//! Run with `cargo bench --bench core`; figures go to docs/performance.md.

use criterion::{criterion_group, criterion_main, Criterion};
use rollerscrew::experiments::{default_options, step};
use rollerscrew::model::drive::Sources;
use rollerscrew::model::{state, Model};
use rollerscrew::params::{Inputs, Params};
use rollerscrew::statics;
use std::hint::black_box;
use std::time::Duration;

const LOAD: f64 = 16_000.0;
const OMEGA: f64 = 62.8;

fn model(friction: bool) -> Model {
    let p = Params::resolve(Inputs {
        friction,
        ..Inputs::default()
    })
    .expect("default parameters");
    Model::new(&p, 0)
}

/// The loaded equilibrium, moving as a rigid body at the step's screw speed so that the
/// friction path sees a sliding contact (the state a step run spends its time in).
fn running_state(m: &Model) -> (Vec<f64>, Sources) {
    let eq = statics::solve(m, LOAD, 0.0).expect("equilibrium");
    let mut y = eq.y.clone();
    let v = m.lead_per_rad * OMEGA;
    y[state::P_S] = m.rotation.j_eq * OMEGA;
    y[state::P_N] = m.axial.m_n * v;
    for k in 0..m.rollers {
        y[state::p_r(k)] = m.m_r * v;
    }
    let src = Sources {
        omega_in: OMEGA,
        ..eq.sources()
    };
    (y, src)
}

fn rhs(c: &mut Criterion) {
    let mut g = c.benchmark_group("rhs");
    for (name, friction) in [("friction_off", false), ("friction_on", true)] {
        let m = model(friction);
        let eq = statics::solve(&m, LOAD, 0.0).expect("equilibrium");
        let src = eq.sources();
        let mut dy = vec![0.0; m.dim()];
        g.bench_function(format!("{name}/static_16kN"), |b| {
            b.iter(|| m.derivatives(black_box(&eq.y), black_box(&src), black_box(&mut dy)))
        });
        let (y, src) = running_state(&m);
        g.bench_function(format!("{name}/running_16kN"), |b| {
            b.iter(|| m.derivatives(black_box(&y), black_box(&src), black_box(&mut dy)))
        });
    }
    g.finish();
}

fn step_run(c: &mut Criterion) {
    let setup = step::StepSetup {
        omega: OMEGA,
        load_n: LOAD,
        t_end: 0.05,
        ramp_s: 0.0,
        samples: 2001,
    };
    let mut g = c.benchmark_group("step");
    // About 25 ms a run: 20 samples need more than the group default.
    g.measurement_time(Duration::from_secs(8));
    for (name, inputs) in [
        (
            "validation_no_play",
            Inputs {
                clearance: 0.0,
                sd: 0.0,
                error_model: rollerscrew::params::ErrorModel::Paper,
                ..Inputs::default()
            },
        ),
        ("default_clearance_it5", Inputs::default()),
    ] {
        let m = Model::new(&Params::resolve(inputs).expect("parameters"), 0);
        let opts = default_options(&m);
        g.bench_function(name, |b| {
            b.iter(|| step::run(black_box(&m), black_box(&setup), &opts).expect("step run"))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = rhs, step_run
}
criterion_main!(benches);
