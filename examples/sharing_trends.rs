//! The load-sharing coefficient among the rollers against each machining-error component's
//! size alone (docs/results.md, issue 29 item 5): the default screw on its thread network at
//! 5 kN, each component at 0.5, 1, 2 and 4 times its class-5 sd with every other error zero,
//! the mean and the largest coefficient over 40 draws, the screw floating and held coaxial.
//!
//! `cargo run --release --example sharing_trends`

use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::network::{self, solve, Network};
use rollerscrew::params::{
    ErrorComponentInputs, ErrorComponents, ErrorModel, Inputs, Params, ScrewAlignment,
};

const DRAWS: u64 = 40;
const LOAD_N: f64 = 5000.0;

fn coefficient(p: &Params) -> (f64, f64) {
    let mut sum = 0.0;
    let mut max: f64 = 0.0;
    for j in 0..DRAWS {
        let e = MachiningErrors::of(p, p.inputs.seed, j);
        let net = Network::from_params(p, &e, None).expect("network");
        let sol = solve::solve(&net, LOAD_N, None).expect("statics");
        let c = network::load_sharing_coefficient(&network::roller_loads(&sol, p.threads()));
        sum += c;
        max = max.max(c);
    }
    (sum / DRAWS as f64, max)
}

fn main() {
    let c5 = ErrorComponents::of_class(5).expect("class 5");
    let zero = ErrorComponentInputs {
        lead_drift: Some(0.0),
        lead_periodic: Some(0.0),
        roller_diameter: Some(0.0),
        roller_thread_position: Some(0.0),
        screw_eccentricity: Some(0.0),
        nut_eccentricity: Some(0.0),
    };
    type Set = fn(&mut ErrorComponentInputs, &mut f64, f64);
    let rows: [(&str, f64, &str, Set); 7] = [
        ("per-thread thickness S_d", 0.44e-6, "um", |_, sd, v| {
            *sd = v
        }),
        ("lead drift", c5.lead_drift, "um/m", |c, _, v| {
            c.lead_drift = Some(v)
        }),
        (
            "periodic lead (per part)",
            c5.lead_periodic,
            "um",
            |c, _, v| c.lead_periodic = Some(v),
        ),
        (
            "roller pitch diameter",
            c5.roller_diameter,
            "um",
            |c, _, v| c.roller_diameter = Some(v),
        ),
        (
            "roller thread position",
            c5.roller_thread_position,
            "um",
            |c, _, v| c.roller_thread_position = Some(v),
        ),
        (
            "screw eccentricity (per part)",
            c5.screw_eccentricity,
            "um",
            |c, _, v| c.screw_eccentricity = Some(v),
        ),
        (
            "nut eccentricity (per part)",
            c5.nut_eccentricity,
            "um",
            |c, _, v| c.nut_eccentricity = Some(v),
        ),
    ];
    println!(
        "| component (sd at class 5) | x 0.5 | x 1 | x 2 | x 4 | x 1, coaxial | x 4, coaxial |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for (name, base, unit, set) in rows {
        let mut cells = Vec::new();
        for (scale, align) in [
            (0.5, ScrewAlignment::Floating),
            (1.0, ScrewAlignment::Floating),
            (2.0, ScrewAlignment::Floating),
            (4.0, ScrewAlignment::Floating),
            (1.0, ScrewAlignment::Coaxial),
            (4.0, ScrewAlignment::Coaxial),
        ] {
            let mut comps = zero;
            let mut sd = 0.0;
            set(&mut comps, &mut sd, base * scale);
            let p = Params::resolve(Inputs {
                sd,
                error_model: ErrorModel::Components,
                error_components: Some(comps),
                screw_alignment: align,
                ..Inputs::default()
            })
            .expect("params");
            let (mean, max) = coefficient(&p);
            cells.push(format!("{mean:.3} ({max:.3})"));
        }
        let shown = base * 1e6; // um, or um per m for the drift
        println!("| {name} ({shown:.3} {unit}) | {} |", cells.join(" | "));
    }
}
