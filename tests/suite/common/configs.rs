//! The example screws of `examples/configs/`, read as a new user would.

use rollerscrew::params::Inputs;
use std::path::Path;

/// The example configs (issue 11).
pub const CONFIGS: [&str; 5] = [
    "robot_joint",
    "paper_20kg",
    "industrial_30mm",
    "press",
    "it7_50um",
];

/// The inputs of example `name`.
pub fn inputs(name: &str) -> Inputs {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/configs")
        .join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).expect("example config");
    Inputs::from_toml(&text).expect("example parses")
}
