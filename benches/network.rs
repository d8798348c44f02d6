//! Benchmarks of issue 12 (figures in docs/performance.md):
//! - the static thread network of the default assembly (5 rollers x 20 threads, IT5 errors,
//!   clearance) at 16 kN, target < 1 ms;
//! - building the model's condensed per-roller laws (`Model::new`, elastic, every table node
//!   solved: they are otherwise solved as the lookups reach them);
//! - one RHS evaluation, elastic against uniform, target < 1 us;
//! - one 100 Hz dynamic-stiffness point (b = 0.02 mm, IT5, F0 = 16 kN, model built inside),
//!   elastic against uniform, target within 1.5x of the uniform 7.6 ms.
//!
//! Run with `cargo bench --bench network`.

use criterion::{criterion_group, criterion_main, Criterion};
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::experiments::{default_options, stiffness};
use rollerscrew::model::Model;
use rollerscrew::network::{solve, Network};
use rollerscrew::params::{Inputs, LoadSharing, Params};
use rollerscrew::statics;
use std::hint::black_box;
use std::time::Duration;

fn params(sharing: LoadSharing) -> Params {
    Params::resolve(Inputs {
        load_sharing: sharing,
        ..Inputs::default()
    })
    .expect("default parameters")
}

fn network(c: &mut Criterion) {
    let p = params(LoadSharing::Elastic);
    let i = &p.inputs;
    let e = MachiningErrors::of(&p, i.seed, 0);
    let net = Network::from_params(&p, &e, None).unwrap();
    let mut g = c.benchmark_group("network");
    g.bench_function("solve_default_16kN", |b| {
        b.iter(|| solve::solve(black_box(&net), 16_000.0, None).unwrap())
    });
    g.bench_function("loads_default_16kN", |b| {
        b.iter(|| rollerscrew::network::loads(black_box(&p), 16_000.0).unwrap())
    });
    g.bench_function("model_new_elastic", |b| {
        b.iter(|| {
            let m = Model::new(black_box(&p), 0);
            m.solve_whole_tables().unwrap();
            m
        })
    });
    g.finish();
}

fn rhs(c: &mut Criterion) {
    let mut g = c.benchmark_group("rhs_sharing");
    for (name, s) in [
        ("uniform", LoadSharing::Uniform),
        ("elastic", LoadSharing::Elastic),
    ] {
        let m = Model::new(&params(s), 0);
        let eq = statics::solve(&m, 16_000.0, 0.0).unwrap();
        let src = eq.sources();
        let mut dy = vec![0.0; m.dim()];
        g.bench_function(format!("{name}/static_16kN"), |b| {
            b.iter(|| m.derivatives(black_box(&eq.y), black_box(&src), black_box(&mut dy)))
        });
    }
    g.finish();
}

fn point(c: &mut Criterion) {
    let mut g = c.benchmark_group("stiffness_point_100hz");
    for (name, s) in [
        ("uniform", LoadSharing::Uniform),
        ("elastic", LoadSharing::Elastic),
    ] {
        let p = params(s);
        g.bench_function(name, |b| {
            b.iter(|| {
                let model = Model::new(&p, 0);
                let setup = stiffness::StiffnessSetup {
                    amplitude_n: 16_000.0,
                    ..Default::default()
                };
                stiffness::point(&model, 100.0, &setup, &default_options(&model)).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = network, rhs, point
}
criterion_main!(benches);
