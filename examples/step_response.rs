//! Step of screw speed under load on the default assembly without clearance or errors (the
//! paper's validation set-up); prints the steady velocity against the kinematic one.

use rollerscrew::experiments::{default_options, step};
use rollerscrew::model::Model;
use rollerscrew::params::{Inputs, Params};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = Params::resolve(Inputs {
        clearance: 0.0,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    })?;
    let model = Model::new(&params, 0);
    let setup = step::StepSetup {
        omega: 62.8,
        load_n: 16_000.0,
        t_end: 0.05,
        ramp_s: 0.0,
        samples: 500,
    };
    let t0 = std::time::Instant::now();
    let r = step::run(&model, &setup, &default_options(&model))?;
    println!(
        "steady {:.6} m/s, kinematic {:.6} m/s, rel error {:.2e}, rise {:.3e} s, {:?}, {:.3} s",
        r.steady_mean_velocity,
        r.kinematic_velocity,
        r.rel_error,
        r.rise_time,
        r.stats,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
