//! Issue 11: the report's studies over the realistic range of roller screws. 64 screws are drawn
//! jointly so that each is plausible (d_S 8-80 mm, pitch, roller length and roller count in
//! proportion to the diameter and within what the geometry admits, 3-14 rollers, 6-50 threads,
//! 0-500 kg moving mass, a clearance of 0-50 um or a preload, IT5-IT9, slide-roll 0.05-0.6), and
//! each must give a whole report whose results obey the invariants of `common::check_screw`.
//!
//! The draws come from a ChaCha generator with a fixed seed (a failing screw is named by its
//! index and printed whole), and run on a short frequency list without the optimiser's
//! nonlinear verification. To keep the suite inside its 10-minute budget it runs every sixteenth
//! screw of the list; `ROLLERSCREW_SCREWS=all` runs the 64 (docs/testing.md).

use crate::common;

use rand::{RngExt, SeedableRng};
use rollerscrew::params::{Inputs, Params, ALL_GRADES};
use std::f64::consts::PI;

const SCREWS: usize = 64;

/// The suite's selection: every STRIDE-th screw of the list (4 of the 64; issue 25 item 8: the
/// eight of every eighth screw were 255 CPU-s, screw 8 alone 108 s).
const STRIDE: usize = 16;

/// One plausible screw from `rng`.
fn draw(rng: &mut rand::rngs::ChaCha8Rng) -> Inputs {
    // Diameter log-uniform over 8-80 mm; a single-start roller with t = d_S / d_R of 3 to 5 and
    // n_S = t + 2 starts.
    let d_s = (8e-3f64.ln() + rng.random::<f64>() * (80e-3f64 / 8e-3).ln()).exp();
    let t = rng.random_range(3..=5u32);
    let d_r = d_s / f64::from(t);
    // Pitch about 3-8 % of the diameter, within 0.5-6 mm.
    let pitch = (d_s * rng.random_range(0.03..0.08)).clamp(0.5e-3, 6e-3);
    // Rollers: as many as fit around the orbit r_c = (d_S + d_R)/2 with a roller outside
    // diameter d_R + 1.2 p and 15 % of cage between them, at least 3, at most 14.
    let r_c = 0.5 * (d_s + d_r);
    let outside = d_r + 1.2 * pitch;
    let fit = (PI / (outside * 1.15 / (2.0 * r_c)).min(1.0).asin()).floor() as u32;
    let rollers = rng.random_range(3..=fit.clamp(3, 14));
    // Engaged length 0.6-1.5 diameters: 6-50 threads.
    let threads = ((d_s * rng.random_range(0.6..1.5)) / pitch)
        .round()
        .clamp(6.0, 50.0) as u32;
    let mut i = Inputs {
        d_s,
        d_r,
        d_n: d_s + 2.0 * d_r,
        pitch,
        starts_screw: t + 2,
        threads_per_roller: threads,
        rollers,
        screw_length: d_s * rng.random_range(8.0..25.0),
        nut_outer_diameter: (d_s + 2.0 * d_r) * rng.random_range(1.3..1.8),
        roller_length: f64::from(threads) * pitch + 4.0 * pitch,
        load_mass: 500.0 * rng.random::<f64>() * (d_s / 80e-3).powi(2),
        sd: ALL_GRADES[rng.random_range(0..ALL_GRADES.len())].1,
        slide_roll: rng.random_range(0.05..0.6),
        seed: rng.random_range(0..1000u64),
        ..Inputs::default()
    };
    if rng.random::<bool>() {
        i.clearance = rng.random_range(0.0..50e-6);
        i.preload = 0.0;
    } else {
        i.clearance = 0.0;
        // A preload of 2-10 % of the load that gives the paper's contact pressure on this screw.
        let capacity = f64::from(rollers) * f64::from(threads) * d_r * d_r
            / rollerscrew::params::PAPER_CONTACT_CAPACITY_M2
            * 60_000.0;
        i.preload = capacity * rng.random_range(0.02..0.1);
    }
    i
}

#[test]
fn the_report_holds_over_the_realistic_range() {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(11);
    let screws: Vec<Inputs> = (0..SCREWS).map(|_| draw(&mut rng)).collect();
    // The suite runs every STRIDE-th screw of the fixed draw list (the draws themselves do not
    // change, so screw j is the same screw in every selection); ROLLERSCREW_SCREWS=all runs all
    // 64 (by hand, about 15 CPU-minutes), ROLLERSCREW_SCREWS=a..b a part of the list (to look at
    // one screw). Issue 25 item 8: the whole list was 450 s of a 20-minute suite.
    let picked: Vec<usize> = match std::env::var("ROLLERSCREW_SCREWS").ok().as_deref() {
        Some("all") => (0..SCREWS).collect(),
        Some(r) => {
            let (a, b) = r
                .split_once("..")
                .and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)))
                .unwrap_or_else(|| panic!("ROLLERSCREW_SCREWS={r}: expected `all` or `a..b`"));
            (a..b.min(SCREWS)).collect()
        }
        None => (0..SCREWS).step_by(STRIDE).collect(),
    };
    use rayon::prelude::*;
    picked.par_iter().for_each(|&j| {
        let inp = &screws[j];
        let t0 = std::time::Instant::now();
        let p = Params::resolve(inp.clone())
            .unwrap_or_else(|e| panic!("screw {j} does not resolve: {e}\n{inp:?}"));
        let s = rollerscrew::review::Settings {
            stiffness_freqs: (10.0, 1000.0, 2),
            ..common::reduced(&p)
        };
        eprintln!(
            "screw {j}: d_S {:.1} mm, p {:.2} mm, N {}, n {}, m {:.0} kg, b {:.1} um, P {:.0} N, sd {:.2} um",
            inp.d_s * 1e3,
            inp.pitch * 1e3,
            inp.rollers,
            inp.threads_per_roller,
            inp.load_mass,
            inp.clearance * 1e6,
            inp.preload,
            inp.sd * 1e6
        );
        common::check_screw(&format!("screw {j}"), &p, &s);
        eprintln!("screw {j}: done in {:.1} s", t0.elapsed().as_secs_f64());
    });
}
