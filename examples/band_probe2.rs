//! Diagnostic: one band point by harmonic balance and by time runs of tightening tolerance.
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::experiments::{default_options, stiffness as st};
use rollerscrew::model::Model;
use rollerscrew::optimise::surrogate;
use rollerscrew::optimise::Design;
use rollerscrew::params::{Inputs, Params};
use rollerscrew::robust::{self, Setup};

fn main() {
    let mut a = std::env::args().skip(1);
    let path = a.next().unwrap();
    let pre: f64 = a.next().unwrap().parse().unwrap();
    let fi: usize = a.next().unwrap().parse().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let p = Params::resolve(Inputs::from_toml(&text).unwrap()).unwrap();
    let setup = Setup::new(&p).unwrap();
    let d = Design {
        clearance: 0.0,
        preload: pre,
    };
    let sd = setup.with_design(d).unwrap();
    let start = robust::nominal_start(&sd).unwrap().unwrap();
    let pp = &sd.params;
    let e = MachiningErrors::draw(pp.inputs.seed, 0, pp.inputs.sd, pp.rollers(), pp.threads());
    let m = Model::with_errors(pp, &e);
    let b = surrogate::band_stiffness_from(&m, &sd.load, d, Some(&start)).unwrap();
    let f = sd.load.freqs[fi];
    {
        use rollerscrew::hb::{aft::Grid, continuation};
        let e0 = MachiningErrors::draw(pp.inputs.seed, 0, 0.0, pp.rollers(), pp.threads());
        let m0 = Model::with_errors(pp, &e0);
        let sys = rollerscrew::hb::band::held(&m0, sd.load.mean, sd.load.amplitude).unwrap();
        for h in [4usize, 8, 16] {
            let grid = Grid::new(h, rollerscrew::hb::band::samples_for(h));
            let n = m0.dim();
            let mut y0 = vec![0.0; grid.rows() * n];
            y0[..n].copy_from_slice(&sys.equilibrium);
            let lin = rollerscrew::linear::jacobian::linearise(
                &m0,
                &sys.equilibrium,
                0.0,
                [sys.mean_n, 0.0],
            );
            let x = rollerscrew::linear::transfer::state_response(
                &lin,
                rollerscrew::linear::IN_FORCE,
                f,
            );
            for i in 0..n {
                y0[n + i] = sys.amplitude_n * x[i].im;
                y0[2 * n + i] = sys.amplitude_n * x[i].re;
            }
            let set = continuation::Settings {
                tol: 1e-9,
                max_iter: 25,
                ..Default::default()
            };
            match continuation::solve_fixed(&sys, &grid, &y0, std::f64::consts::TAU * f, &set) {
                Ok((_, it)) => println!("H {h}: converged in {it}"),
                Err(e) => println!("H {h}: {e}"),
            }
            let set = continuation::Settings {
                tol: 1e-6,
                max_iter: 25,
                ..Default::default()
            };
            match continuation::solve_fixed(&sys, &grid, &y0, std::f64::consts::TAU * f, &set) {
                Ok((_, it)) => println!("H {h} tol 1e-6: converged in {it}"),
                Err(e) => println!("H {h} tol 1e-6: {e}"),
            }
        }
    }
    println!(
        "f {f} Hz: balance k {:.9e} ({} balanced)",
        b.k[fi], b.balanced
    );
    for tol in [1e-5, 1e-7, 1e-9] {
        let s0 = st::StiffnessSetup {
            amplitude_n: sd.load.amplitude,
            mean_n: sd.load.mean,
            tol,
            min_cycles: 2,
            ..Default::default()
        };
        let s1 = st::StiffnessSetup {
            max_cycles: 20000,
            ..s0
        };
        let pt = st::point(&m, f, &s1, &default_options(&m)).unwrap();
        println!(
            "time tol {tol:e}: k {:.9e} converged {} cycles {} rel {:.2e}",
            pt.k,
            pt.converged,
            pt.cycles,
            (pt.k - b.k[fi]) / b.k[fi]
        );
    }
}

#[allow(dead_code)]
fn unused() {}
