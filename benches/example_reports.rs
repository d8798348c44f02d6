//! Whole design-review reports of the example screws (issue 11), full settings, against the
//! embedded default in the same run: `cargo bench --bench example_reports`. Each report is run
//! once (they take seconds to minutes, so criterion's repetitions would not fit a bench run) and
//! its wall time, its ratio to the default's and the time of each study are printed.
//! `-- NAME` runs only the configs whose name contains NAME.

use rollerscrew::params::{Inputs, Params};
use rollerscrew::review::{self, Settings};
use std::path::Path;
use std::time::Instant;

const CONFIGS: [&str; 5] = [
    "it7_50um",
    "paper_20kg",
    "industrial_30mm",
    "robot_joint",
    "press",
];

fn run(name: &str, p: &Params) -> f64 {
    let out = std::env::temp_dir().join(format!("rollerscrew-bench-{name}"));
    let pb = indicatif::ProgressBar::hidden();
    let t0 = Instant::now();
    let study = review::run(p, &Settings::for_params(p), &pb).expect("campaign");
    let staging = rollerscrew::report::io::Staging::new(&out).expect("staging");
    rollerscrew::report::write(&study, staging, t0, &pb).expect("report");
    let wall = t0.elapsed().as_secs_f64();
    let parts: Vec<String> = study
        .timings_s
        .iter()
        .map(|(n, t)| format!("{n} {t:.2}"))
        .collect();
    eprintln!(
        "{name}: {wall:.2} s ({}), {} warnings",
        parts.join(", "),
        study.warnings.len()
    );
    let _ = std::fs::remove_dir_all(&out);
    wall
}

fn main() {
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let base = run(
        "default",
        &Params::resolve(Inputs::default()).expect("default"),
    );
    for name in CONFIGS {
        if !filter.is_empty() && !filter.iter().any(|f| name.contains(f.as_str())) {
            continue;
        }
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/configs")
            .join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&path).expect("config");
        let p = Params::resolve(Inputs::from_toml(&text).expect("parses")).expect("resolves");
        let wall = run(name, &p);
        println!(
            "{name}: {wall:.1} s, {:.1} x the default's {base:.1} s",
            wall / base
        );
    }
}
