//! The robust design's band points that run in time (a load cycle across the play) against
//! shooting from a few settled periods (Newton on the variational period map, `hb::shooting`):
//! for each of the first `draws` component-model draws of the config's own design and band, the
//! time run (as `surrogate::band_stiffness_from` runs it, from the error-free assembly's final
//! state where that has one) and `settle` periods then Newton, each timed, with k and the
//! relative difference; where the time run ends at its cycle limit, how close its settled state
//! comes back after 1 to 8 periods after 100, 400 and 1000 periods (docs/performance.md,
//! "Band points at their cycle limit").
//!
//!     cargo run --release --example band_shoot_probe -- examples/configs/clearance_16mm.toml [settle] [draws]
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::experiments::stiffness as st;
use rollerscrew::hb::prs::{orbit_point, FrfSetup, HeldScrew};
use rollerscrew::hb::shooting::{self, ShootSettings};
use rollerscrew::model::Model;
use rollerscrew::params::Params;
use rollerscrew::robust::Setup;
use std::f64::consts::TAU;
use std::time::Instant;

fn main() {
    let config = std::env::args().nth(1).expect("a config");
    let settle: usize = std::env::args()
        .nth(2)
        .map_or(4, |s| s.parse().expect("periods"));
    let draws: u64 = std::env::args()
        .nth(3)
        .map_or(3, |s| s.parse().expect("draws"));
    let base = Params::resolve(
        rollerscrew::params::Inputs::from_toml(&std::fs::read_to_string(config).expect("config"))
            .expect("valid config"),
    )
    .expect("params");
    let setup = Setup::new(&base).expect("setup");
    let load = &setup.load;
    let pp = &setup.params;
    println!(
        "mean {} N, amplitude {} N, band {:?} Hz",
        load.mean, load.amplitude, load.freqs
    );
    let nominal = Model::with_errors(pp, &MachiningErrors::none(pp.rollers(), pp.threads()));
    println!("dim {}", nominal.dim());
    let (s, opts) = rollerscrew::optimise::surrogate::time_setup(&nominal, load).expect("bounds");
    let warm = rollerscrew::optimise::surrogate::time_starts(&nominal, load);
    let set = ShootSettings {
        tol: rollerscrew::hb::vibro::SHOOT_TOL,
        ..ShootSettings::default()
    };
    let (mut tt, mut ts) = (0.0, 0.0);
    for j in 0..draws {
        let m = Model::with_errors(pp, &MachiningErrors::of(pp, pp.inputs.seed, j));
        let frf = FrfSetup {
            amplitude_n: load.amplitude,
            mean_n: load.mean,
            ..FrfSetup::default()
        };
        let sys = HeldScrew::new(&m, &frf).expect("held");
        for (i, &f) in load.freqs.iter().enumerate() {
            let mut o = opts.clone();
            o.h_max = o.h_max.min(1.0 / f / 8.0);
            let w = warm[i].as_deref();
            let t0 = Instant::now();
            let (a, _) = st::point_from(&m, f, &s, &o, w).expect("point");
            let dt_time = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let y0 = w.map_or_else(|| sys.equilibrium.clone(), <[f64]>::to_vec);
            let omega = TAU * f;
            let y = shooting::settle(&sys, &y0, omega, settle, &o).expect("settle");
            let r = shooting::solve(&sys, omega, &y, &o, &set);
            let (ks, its) = match &r {
                Ok(orb) => (
                    orbit_point(&sys, orb, &o).map_or(f64::NAN, |p| p.k),
                    orb.iterations,
                ),
                Err(e) => {
                    println!("   shoot failed: {e}");
                    (f64::NAN, 0)
                }
            };
            let dt_shoot = t1.elapsed().as_secs_f64();
            if !a.converged {
                for per in [100, 400, 1000] {
                    repeats(&sys, &y0, f, per, &o);
                }
            }
            tt += dt_time;
            ts += dt_shoot;
            println!(
                "draw {j} f {f:.1}: time k {:.6e} conv {} cycles {} ({dt_time:.3} s) | shoot k {ks:.6e} its {its} ({dt_shoot:.3} s) diff {:.1e}",
                a.k,
                a.converged,
                a.cycles,
                (ks - a.k) / a.k
            );
        }
    }
    println!("time {tt:.2} s, shoot {ts:.2} s");
}

/// Repetition of the settled run at `f` after `periods`: the distances (in the scales of a
/// period from its end) of its state at the end from its states 1 to 8 periods before.
fn repeats(sys: &HeldScrew, y0: &[f64], f: f64, periods: usize, o: &rollerscrew::solver::Options) {
    let omega = TAU * f;
    let (y, ends) = shooting::settle_with_ends(sys, y0, omega, periods, o, 8).expect("settle");
    let rf = shooting::reference(sys, &y, omega, o).expect("ref");
    let scale = shooting::scales_of(sys, &rf);
    let d: Vec<String> = ends
        .iter()
        .map(|e| {
            let r: Vec<f64> = y.iter().zip(e).map(|(a, b)| a - b).collect();
            format!("{:.1e}", shooting::residual_norm(&r, &scale))
        })
        .collect();
    println!("   f {f:.1} after {periods}: distances {}", d.join(" "));
}
