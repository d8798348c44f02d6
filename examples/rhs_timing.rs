//! The model's right-hand side and its right-hand side with the exact Jacobian, timed near
//! 16 kN on the elastic default (the condensed tables) and on the paper's rigid per-thread law
//! (uniform load sharing): split flanks (the component error model, the default), symmetric
//! flanks (the paper's error model) and a preload. Each figure is the minimum over 30
//! repetitions of 20 000 calls on 64 states around the static equilibrium
//! (docs/performance.md). The printed sums tell that two builds computed the same values.
//!
//! `cargo run --release --example rhs_timing [NAME-FILTER]`
use rollerscrew::model::drive::Sources;
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, LoadSharing, Params};
use std::time::Instant;

fn main() {
    for (name, inp) in [
        ("elastic default (condensed tables)", Inputs::default()),
        (
            "uniform clearance",
            Inputs {
                load_sharing: LoadSharing::Uniform,
                ..Inputs::default()
            },
        ),
        (
            "uniform clearance, paper errors (symmetric)",
            Inputs {
                load_sharing: LoadSharing::Uniform,
                error_model: rollerscrew::params::errors::ErrorModel::Paper,
                ..Inputs::default()
            },
        ),
        (
            "uniform preload",
            Inputs {
                load_sharing: LoadSharing::Uniform,
                clearance: 0.0,
                preload: 2000.0,
                ..Inputs::default()
            },
        ),
    ] {
        // An argument keeps the cases whose name contains it.
        if std::env::args().nth(1).is_some_and(|f| !name.contains(&f)) {
            continue;
        }
        let p = Params::resolve(inp).unwrap();
        let m = Model::new(&p, 0);
        let n = m.dim();
        let eq = rollerscrew::statics::solve(&m, 16_000.0, 0.0).unwrap();
        let src = Sources {
            omega_in: 0.0,
            theta_in: 0.0,
            force: 16_000.0,
        };
        let ys: Vec<Vec<f64>> = (0..64)
            .map(|j| {
                eq.y.iter()
                    .enumerate()
                    .map(|(i, v)| v * (1.0 + 1e-3 * (((i * 7 + j * 13) % 11) as f64 - 5.0)))
                    .collect()
            })
            .collect();
        let mut dy = vec![0.0; n];
        let mut jac = vec![0.0; n * n];
        let reps = 20_000;
        let (mut best_r, mut best_j) = (f64::INFINITY, f64::INFINITY);
        let mut sink = 0.0;
        for _ in 0..30 {
            let t = Instant::now();
            for r in 0..reps {
                m.derivatives(&ys[r % 64], &src, &mut dy);
                sink += dy[3];
            }
            best_r = best_r.min(t.elapsed().as_secs_f64() / reps as f64);
            let t = Instant::now();
            for r in 0..reps {
                m.derivatives_and_jacobian(&ys[r % 64], &src, &mut dy, &mut jac);
                sink += jac[5];
            }
            best_j = best_j.min(t.elapsed().as_secs_f64() / reps as f64);
        }
        println!(
            "{name}: rhs {:.0} ns, rhs+jac {:.0} ns ({sink:e})",
            best_r * 1e9,
            best_j * 1e9
        );
    }
}
