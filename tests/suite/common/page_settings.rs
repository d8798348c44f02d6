//! Report settings for tests that check what a report's page and files say, not its numbers:
//! every section runs, at the smallest sizes that still draw each figure.

use rollerscrew::params::Params;
use rollerscrew::review::Settings;

/// The campaign of `p` with small studies, no optimiser verification, no robust section, no
/// harmonic-balance branches and no hysteresis sweeps (the page then says they were not run).
pub fn page_settings(p: &Params) -> Settings {
    Settings {
        stiffness_freqs: (10.0, 1000.0, 3),
        linear_points: 10,
        bode_freqs: (10.0, 1e4, 20),
        error_draws: 20,
        optimiser_verify: false,
        robust_draws: 0,
        frf_max_points: 0,
        hysteresis_sweeps: false,
        ..Settings::for_params(p)
    }
}
