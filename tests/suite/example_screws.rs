//! Issue 11: every example screw of `examples/configs/` gives a whole report (a reduced frequency
//! list here; the full one in `benches/report.rs`), and its results obey physical invariants
//! that are derived here, not read back from the code:
//! - the static equilibrium carries the load (sum of roller forces = load);
//! - the kinematics are the paper's exact formulas written from the inputs;
//! - the static stiffness lies below every single element of the series chain;
//! - at small amplitude (1 % of the mean load) and low frequency the dynamic stiffness equals the
//!   static one within 1 %;
//! - the machining-error penetration ratios (Table 3) are never below 1.

use crate::common;

use common::configs::CONFIGS;
use rollerscrew::params::Params;

fn params(name: &str) -> Params {
    Params::resolve(common::configs::inputs(name)).expect("example resolves")
}

fn check(name: &str) {
    let p = params(name);
    common::check_screw(name, &p, &common::reduced(&p));
}

#[test]
fn robot_joint_gives_a_whole_report_with_physical_results() {
    check(CONFIGS[0]);
}

#[test]
fn paper_assembly_with_a_20_kg_carriage_gives_a_whole_report() {
    check(CONFIGS[1]);
}

#[test]
fn industrial_30mm_screw_gives_a_whole_report() {
    check(CONFIGS[2]);
}

#[test]
fn preloaded_press_screw_gives_a_whole_report() {
    check(CONFIGS[3]);
}

#[test]
fn it7_screw_with_50um_clearance_gives_a_whole_report() {
    check(CONFIGS[4]);
}
