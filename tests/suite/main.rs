//! The integration tests of rollerscrew, in one test binary (issue 25 item 8): one link instead
//! of 33, and one test harness whose threads take the next test as soon as one ends, so that a
//! long test of one area runs beside the short tests of the others instead of holding the
//! machine's second core idle until its own binary ends. Each module is one area (the file
//! names of the former binaries); `cargo test --release --test suite MODULE::` runs one area.
//!
//! The modules share `common` (the example configs, the default report produced once per build,
//! the page-only settings, the Python reference runner).

mod common;

mod bristle_scaling;
mod chord;
mod cli_bad_input;
mod compare_designs;
mod condensed_laws;
mod core_physics;
mod determinism;
mod docs_tables;
mod error_components;
mod example_screws;
mod experiments;
mod extrapolation;
mod fmu;
mod frf_clearance;
mod hb_cli;
mod hb_oscillator;
mod hb_prs;
mod layers;
mod linear;
mod network;
mod network_dynamics;
mod operating_point;
mod optimise;
mod oracles;
mod proptest_configs;
mod ratings;
mod realistic_screws;
mod reference_network;
mod regressions;
mod report;
mod report_branches;
mod report_degraded;
mod report_frf;
mod report_hardening;
mod results_say_what_happened;
mod robust;
mod shards;
mod slurm;
mod solver_faults;
mod subharmonic;

/// Produces the shared default report (`common::default_report`) at the start of the run: the
/// harness starts tests in the order of their names and this name sorts before every module's,
/// so the report (two threads, the longest single job of the suite) runs beside the short tests
/// of the first areas instead of starting late and ending last. Its check: the report is whole
/// (the summary lists figures, each of them is there).
#[test]
fn a_shared_default_report_is_produced_first() {
    let dir = common::default_report::path();
    let summary = common::default_report::summary();
    let figures = summary["figures"].as_array().expect("figures");
    assert!(!figures.is_empty());
    for f in figures {
        let name = f.as_str().expect("a file name");
        assert!(dir.join(name).is_file(), "{name} is missing");
    }
}
