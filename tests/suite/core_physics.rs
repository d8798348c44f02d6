//! Acceptance tests of issue 2 on the physics core: step validation against the kinematic and
//! rigid references, convergence to the rigid reference as every stiffness grows, energy
//! conservation of the undamped free vibration, static equilibrium and series stiffness,
//! machining-error draws, and the paper's kinematic formulas.
//!
//! Every check compares the model with an analytic limit, a conservation law, a convergence
//! trend or a second, independent computation; no expected value is copied from the code.

use crate::common::agreement::agrees;
use rollerscrew::contact::errors::MachiningErrors;
use rollerscrew::experiments::{default_options, integrator_options, step};
use rollerscrew::model::drive::{Drive, Force, Speed};
use rollerscrew::model::{state, Driven, Model};
use rollerscrew::params::{Inputs, Params, GRADES};
use rollerscrew::solver::{dopri5, Control};
use rollerscrew::statics;
use std::f64::consts::PI;

const OMEGA: f64 = 62.8;
const LOAD: f64 = 16_000.0;
const IT5: f64 = 0.44e-6;
const IT7: f64 = 1.1e-6;

fn resolve(inp: Inputs) -> Params {
    Params::resolve(inp).expect("test parameter set must resolve")
}

/// The paper's validation set: no clearance, no machining errors.
fn no_play_inputs() -> Inputs {
    Inputs {
        clearance: 0.0,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Step validation
// ---------------------------------------------------------------------------------------------

#[test]
fn step_mean_velocity_matches_kinematics_and_rigid_reference() {
    let p = resolve(no_play_inputs());
    let model = Model::new(&p, 0);
    let setup = step::StepSetup {
        omega: OMEGA,
        load_n: LOAD,
        t_end: 0.05,
        ramp_s: 0.0,
        samples: 2001,
    };
    let r = step::run(&model, &setup, &default_options(&model)).expect("step run");
    // Paper's formula, from the inputs (not from the model): v = n_S p omega / (2 pi).
    let inp = &p.inputs;
    let v_kin = inp.starts_screw as f64 * inp.pitch * OMEGA / (2.0 * PI);
    let rel_kin = (r.steady_mean_velocity - v_kin).abs() / v_kin;
    let rel_rigid =
        (r.steady_mean_velocity - r.rigid_steady_velocity).abs() / r.rigid_steady_velocity;
    eprintln!(
        "step: steady {:.9} m/s, kinematic {:.9} m/s, rigid {:.9} m/s, rel {:.3e} / {:.3e}, steps {}",
        r.steady_mean_velocity, v_kin, r.rigid_steady_velocity, rel_kin, rel_rigid, r.stats.steps
    );
    assert!(
        // measured 2.73e-05, tolerance 2.7e-4
        agrees(rel_kin, 2.7e-4),
        "steady mean velocity off the kinematic n_S p omega/2pi by {rel_kin:.3e}"
    );
    assert!(
        // measured 2.73e-05, tolerance 2.7e-4
        agrees(rel_rigid, 2.7e-4),
        "steady mean velocity off the rigid reference by {rel_rigid:.3e}"
    );
    assert!(
        // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
        agrees((r.kinematic_velocity - v_kin) / v_kin, 1e-14),
        "StepResult::kinematic_velocity {} differs from n_S p omega/2pi {}",
        r.kinematic_velocity,
        v_kin
    );
    // The nut actually moved: the steady velocity is measured, not the initial state.
    let last = *r.v_nut.last().unwrap();
    assert!(
        (last - v_kin).abs() < 0.2 * v_kin,
        "nut velocity at the end {last} is not near {v_kin}"
    );
}

// ---------------------------------------------------------------------------------------------
// 2. Convergence to the rigid reference
// ---------------------------------------------------------------------------------------------

fn stiffened(base: &Params, factor: f64) -> Params {
    // Start again from the raw inputs so that every damper re-derives from the new stiffness.
    let mut inp = no_play_inputs();
    inp.k_torsion = Some(base.k1 * factor);
    inp.k_compression = Some(base.inputs.k_compression.unwrap() * factor);
    inp.k_contact_screw = Some(base.k_screw * factor);
    inp.k_contact_nut = Some(base.k_nut * factor);
    resolve(inp)
}

#[test]
fn ramp_response_converges_to_rigid_reference_as_stiffness_grows() {
    let base = resolve(no_play_inputs());
    let setup = step::StepSetup {
        omega: OMEGA,
        load_n: LOAD,
        t_end: 0.03,
        ramp_s: 0.005,
        samples: 3001,
    };
    let mut rms = Vec::new();
    for factor in [1.0, 10.0, 100.0] {
        let p = stiffened(&base, factor);
        assert!(
            p.c1 > base.c1 * factor.sqrt() * 0.999,
            "torsion damping did not re-derive"
        );
        let model = Model::new(&p, 0);
        let t0 = std::time::Instant::now();
        let r = step::run(&model, &setup, &default_options(&model)).expect("ramp run");
        eprintln!(
            "stiffness x{factor}: rms(v_elastic - v_rigid) = {:.4e} m/s ({} steps, {:.2} s)",
            r.rms_difference,
            r.stats.steps,
            t0.elapsed().as_secs_f64()
        );
        rms.push(r.rms_difference);
    }
    for w in rms.windows(2) {
        assert!(
            w[1] < 0.5 * w[0],
            "RMS difference elastic vs rigid fell only by {:.3} (need >= 2) when every stiffness grew x10: {rms:?}",
            w[0] / w[1]
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Energy
// ---------------------------------------------------------------------------------------------

/// Free vibration from a displaced preloaded equilibrium with the sources held; returns the
/// energy at every accepted step (first entry: initial state) and the equilibrium energy.
fn free_vibration(damping_ratio: f64, sd: f64, t_end: f64) -> (Vec<f64>, f64) {
    free_vibration_tol(damping_ratio, sd, t_end, 1e-11)
}

fn free_vibration_tol(damping_ratio: f64, sd: f64, t_end: f64, rtol: f64) -> (Vec<f64>, f64) {
    let p = resolve(Inputs {
        clearance: 0.0,
        preload: 2000.0,
        sd,
        error_model: rollerscrew::params::ErrorModel::Paper,
        friction: false,
        damping_ratio,
        ..Inputs::default()
    });
    let model = Model::new(&p, 0);
    let eq = statics::solve(&model, 0.0, 0.0).expect("zero-load preloaded equilibrium");
    let drive = Drive {
        speed: Speed::Held,
        force: Force::constant(0.0),
    };
    let e_eq = model.energy(&eq.y, &drive.at(0.0));
    let mut y = eq.y.clone();
    y[state::U_N] += 2e-6;
    y[state::PHI] += 1e-4;
    for k in 0..model.rollers {
        y[state::p_r(k)] += model.m_r * 0.01 * (k as f64 - 1.5);
    }
    y[state::P_AS] += model.axial.m_s * 0.005;
    let sys = Driven {
        model: &model,
        drive,
    };
    let mut energies = vec![model.energy(&y, &drive.at(0.0))];
    let opts = integrator_options(&model, rtol, 1e-4 * rtol, rtol);
    dopri5::integrate(&sys, 0.0, &mut y, t_end, &opts, |s| {
        energies.push(model.energy(s.y1, &drive.at(s.t1)));
        Control::Continue
    })
    .expect("free vibration integrates");
    (energies, e_eq)
}

fn max_drift(e: &[f64]) -> f64 {
    e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max)
}

fn check_energy_conservation(sd: f64) {
    let t0 = std::time::Instant::now();
    let (e, e_eq) = free_vibration(0.0, sd, 0.1);
    let e0 = e[0];
    let drift = max_drift(&e);
    eprintln!(
        "energy (sd {sd:.2e}): E0 {e0:.6e} J (equilibrium {e_eq:.6e} J, vibration {:.3e} J), max |E-E0|/E0 {:.3e}, \
         relative to vibration energy {:.3e}, {} steps, {:.2} s",
        e0 - e_eq,
        drift / e0,
        drift / (e0 - e_eq),
        e.len() - 1,
        t0.elapsed().as_secs_f64()
    );
    assert!(
        e0 - e_eq > 1e-3 * e0,
        "the displacement put too little energy into the vibration to test anything"
    );
    assert!(
        // measured 3.09e-07, tolerance 1e-06
        agrees(drift / e0, 1e-6),
        "energy drifted by {:.3e} of E(0) over 0.1 s",
        drift / e0
    );
}

#[test]
fn undamped_frictionless_free_vibration_conserves_energy() {
    check_energy_conservation(0.0);
}

#[test]
fn undamped_free_vibration_with_machining_errors_conserves_energy() {
    // IT5 errors: threads open and close at different displacements (sorted-gap early exit).
    check_energy_conservation(IT5);
}

#[test]
fn energy_drift_is_integration_error_that_shrinks_with_tolerance() {
    // If force and potential were inconsistent, the drift would not vanish with the tolerance.
    let (loose, _) = free_vibration_tol(0.0, 0.0, 0.1, 1e-8);
    let (tight, _) = free_vibration_tol(0.0, 0.0, 0.1, 1e-10);
    let (dl, dt) = (max_drift(&loose), max_drift(&tight));
    eprintln!(
        "energy drift: rtol 1e-8 {:.3e} J, rtol 1e-10 {:.3e} J (ratio {:.1})",
        dl,
        dt,
        dl / dt
    );
    assert!(
        dl / dt > 10.0,
        "energy drift did not shrink with the tolerance: {dl:.3e} J -> {dt:.3e} J"
    );
}

#[test]
fn damped_free_vibration_energy_never_increases() {
    let (e, e_eq) = free_vibration(0.05, IT5, 0.02);
    let e0 = e[0];
    // Integration error of a step (tolerance 1e-11) is far below this slack; an energy source
    // of even 1e-10 E0 per step would trip it.
    let slack = 1e-11 * e0;
    let mut worst_rise: f64 = 0.0;
    for (i, w) in e.windows(2).enumerate() {
        worst_rise = worst_rise.max(w[1] - w[0]);
        assert!(
            w[1] <= w[0] + slack,
            "energy rose by {:.3e} J (E0 {e0:.3e} J) at accepted step {} with damping on",
            w[1] - w[0],
            i + 1
        );
    }
    let left = (e.last().unwrap() - e_eq) / (e0 - e_eq);
    eprintln!(
        "damped: vibration energy left after 0.02 s {left:.3e}, largest rise {worst_rise:.3e} J, {} steps",
        e.len() - 1
    );
    // Every mode lies above 1 kHz and every element is damped at 5 % of critical, so even a
    // modal damping ratio as low as 2 % leaves at most exp(-2 zeta omega t) of the vibration
    // energy after t = 0.02 s.
    let bound = (-2.0 * 0.02 * 2.0 * std::f64::consts::PI * 1000.0 * 0.02f64).exp();
    assert!(
        left < bound,
        "damping dissipated too little: {left:.3e} of the vibration energy left (bound {bound:.3e})"
    );
}

// ---------------------------------------------------------------------------------------------
// 4. Static equilibrium and series stiffness
// ---------------------------------------------------------------------------------------------

#[test]
fn static_equilibrium_balances_every_momentum() {
    let cases = [
        (
            "clearance + IT5",
            Inputs {
                friction: false,
                ..Inputs::default()
            },
        ),
        (
            "preload 2000 N + IT5",
            Inputs {
                friction: false,
                clearance: 0.0,
                preload: 2000.0,
                ..Inputs::default()
            },
        ),
    ];
    for (name, inp) in cases {
        let p = resolve(inp);
        let model = Model::new(&p, 0);
        for load in [1e3, 5e3, 1.6e4] {
            let eq = statics::solve(&model, load, 0.0).expect("equilibrium");
            let mut dy = vec![0.0; model.dim()];
            model.derivatives(&eq.y, &eq.sources(), &mut dy);
            let tol = 1.7e-13 * load;
            // Torque residual in axial-force units through the lead.
            let torque_as_force = dy[state::P_S] / model.lead_per_rad;
            let mut worst: f64 = 0.0;
            for (label, r) in [
                ("p_S (torque / lead)", torque_as_force),
                ("p_aS", dy[state::P_AS]),
                ("p_N", dy[state::P_N]),
            ]
            .into_iter()
            .chain((0..model.rollers).map(|k| ("p_R", dy[state::p_r(k)])))
            {
                worst = worst.max(r.abs());
                assert!(
                    // measured 1.74e-14, tolerance 1.7e-13
                    agrees(r / load, 1.7e-13),
                    "{name}, {load} N: residual of {label} is {r:.3e} N (limit {tol:.1e})"
                );
            }
            // Velocities are zero at rest.
            for i in [state::PHI, state::U_S, state::U_N] {
                assert_eq!(dy[i], 0.0, "{name}: state {i} moves at equilibrium");
            }
            // The rollers do carry the load (the equilibrium is not trivially zero).
            let carried: f64 = eq.roller_forces.iter().sum();
            assert!(
                // measured 1.55e-14, tolerance 1.5e-13
                agrees((carried - load) / load, 1.5e-13),
                "{name}: rollers carry {carried} N of {load} N"
            );
            eprintln!("{name}, {load} N: largest momentum rate {worst:.3e} N");
        }
    }
}

#[test]
fn preloaded_static_stiffness_is_series_combination() {
    let preload = 2000.0;
    let p = resolve(Inputs {
        clearance: 0.0,
        preload,
        sd: 0.0,
        error_model: rollerscrew::params::ErrorModel::Paper,
        friction: false,
        // The hand series below is the paper's rigid-body model (every thread alike).
        load_sharing: rollerscrew::params::LoadSharing::Uniform,
        ..Inputs::default()
    });
    let model = Model::new(&p, 0);
    // Finite difference of the equilibrium deformation.
    let df = 20.0;
    let x = |f: f64| {
        statics::solve(&model, f, 0.0)
            .expect("equilibrium")
            .deformation_m
    };
    let k_fd = 2.0 * df / (x(df) - x(-df));
    // By hand: each flank preloaded to d0 = (P / (N n K))^(2/3); a thread has two flanks of
    // tangent 1.5 K d0^(1/2); n threads in parallel per interface, the two interfaces in
    // series per roller, N rollers in parallel; then torsion through the lead and compression.
    let inp = &p.inputs;
    let (nr, nt) = (inp.rollers as f64, inp.threads_per_roller as f64);
    let interface = |kj: f64| {
        let d0 = (preload / (nr * nt * kj)).powf(2.0 / 3.0);
        nt * 2.0 * 1.5 * kj * d0.sqrt()
    };
    let (ks, kn) = (
        interface(inp.k_contact_screw.unwrap()),
        interface(inp.k_contact_nut.unwrap()),
    );
    let k_c = nr * ks * kn / (ks + kn);
    let lead_per_rad = inp.starts_screw as f64 * inp.pitch / (2.0 * PI);
    let k1 = inp.k_torsion.unwrap();
    let k2 = inp.k_compression.unwrap();
    let k_hand = 1.0 / (1.0 / k_c + 1.0 / k2 + lead_per_rad * lead_per_rad / k1);
    let err = (k_fd - k_hand).abs() / k_hand;
    let eq0 = statics::solve(&model, 0.0, 0.0).expect("zero-load equilibrium");
    let k_lib = statics::static_stiffness(&model, &eq0).expect("stiffness");
    let err_lib = (k_lib - k_fd).abs() / k_fd;
    eprintln!(
        "series stiffness: finite difference {k_fd:.6e} N/m, by hand {k_hand:.6e} N/m (rel {err:.3e}), \
         static_stiffness {k_lib:.6e} N/m (rel {err_lib:.3e}); contact {k_c:.4e}, K2 {k2:.4e}, torsion {:.4e}",
        k1 / (lead_per_rad * lead_per_rad)
    );
    assert!(
        // measured 6.86e-08, tolerance 6.8e-7
        agrees(err, 6.8e-7),
        "finite-difference stiffness {k_fd:.6e} differs from the hand series {k_hand:.6e} by {err:.3e}"
    );
    // measured 6.86e-08, tolerance 6.8e-7
    assert!(agrees(err_lib, 6.8e-7), "statics::static_stiffness {k_lib:.6e} differs from the finite difference {k_fd:.6e} by {err_lib:.3e}");
}

// ---------------------------------------------------------------------------------------------
// 5. Machining errors
// ---------------------------------------------------------------------------------------------

#[test]
fn same_seed_gives_identical_gaps_other_seed_other_gaps() {
    let p = resolve(Inputs::default());
    let a = Model::new(&p, 0);
    let b = Model::new(&p, 0);
    assert_eq!(
        a.gaps_screw(),
        b.gaps_screw(),
        "same seed, different screw gaps"
    );
    assert_eq!(a.gaps_nut(), b.gaps_nut(), "same seed, different nut gaps");
    let other = Model::new(
        &resolve(Inputs {
            seed: 2,
            ..Inputs::default()
        }),
        0,
    );
    assert_ne!(
        a.gaps_screw(),
        other.gaps_screw(),
        "another seed gave the same gaps"
    );
    let stream1 = Model::new(&p, 1);
    assert_ne!(
        a.gaps_screw(),
        stream1.gaps_screw(),
        "another stream gave the same gaps"
    );
}

#[test]
fn drawn_errors_follow_the_documented_order() {
    // MODEL.md section 4: ChaCha seeded with `seed`, stream 0 for single runs, order
    // [interface: screw, nut][roller][thread]; gaps = clearance + error, sorted per roller
    // (the paper's error model; the component model's draws: tests/suite/error_components.rs).
    use rand::rngs::ChaCha8Rng;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let p = resolve(Inputs {
        error_model: rollerscrew::params::ErrorModel::Paper,
        ..Inputs::default()
    });
    let (nr, nt) = (p.rollers(), p.threads());
    let mut rng = ChaCha8Rng::seed_from_u64(p.inputs.seed);
    rng.set_stream(0);
    let normal = Normal::new(0.0, p.inputs.sd).unwrap();
    let draws: Vec<f64> = (0..2 * nr * nt).map(|_| normal.sample(&mut rng)).collect();
    let model = Model::new(&p, 0);
    let b = p.inputs.clearance;
    for (iface, gaps) in [(0, model.gaps_screw()), (1, model.gaps_nut())] {
        for k in 0..nr {
            let mut expect: Vec<f64> = draws[(iface * nr + k) * nt..(iface * nr + k + 1) * nt]
                .iter()
                .map(|e| b + e)
                .collect();
            expect.sort_by(f64::total_cmp);
            let got = &gaps[k * nt..(k + 1) * nt];
            for (g, e) in got.iter().zip(&expect) {
                assert!(
                    // measured 0 (the gaps are the draws plus b, sorted), tolerance 1e-14 (the round-off floor)
                    agrees((g - e) / e, 1e-14),
                    "interface {iface}, roller {k}: gap {g} expected {e}"
                );
            }
        }
    }
}

#[test]
fn sample_sd_of_1000_errors_matches_grade() {
    for (grade, sd) in [("IT5", IT5), ("IT7", IT7)] {
        assert!(
            GRADES
                .iter()
                .any(|(g, v)| *g == grade && (*v - sd).abs() < 1e-15),
            "{grade} S_d"
        );
        // 50 rollers x 20 threads = 1000 threads per interface, through the model's gaps.
        let p = resolve(Inputs {
            rollers: 50,
            sd,
            error_model: rollerscrew::params::ErrorModel::Paper,
            ..Inputs::default()
        });
        let model = Model::new(&p, 0);
        let b = p.inputs.clearance;
        for (iface, gaps) in [("screw", model.gaps_screw()), ("nut", model.gaps_nut())] {
            let e: Vec<f64> = gaps.iter().map(|g| g - b).collect();
            assert_eq!(e.len(), 1000);
            let n = e.len() as f64;
            let mean = e.iter().sum::<f64>() / n;
            let s = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            eprintln!(
                "{grade} {iface}: sample sd {:.4e} m ({:+.2} %), mean {mean:.2e} m",
                s,
                100.0 * (s / sd - 1.0)
            );
            assert!(
                // measured 0.0105, tolerance 0.05
                agrees(s / sd - 1.0, 0.05),
                "{grade} {iface}: sample sd {s:.4e} vs S_d {sd:.4e}"
            );
            assert!(
                mean.abs() < 4.0 * sd / n.sqrt(),
                "{grade} {iface}: mean {mean:.3e} is biased"
            );
        }
        // The library's own draw agrees with the model's gaps.
        let d = MachiningErrors::draw(p.inputs.seed, 0, sd, 50, 20);
        let mut s0 = d.screw[..20].to_vec();
        s0.sort_by(f64::total_cmp);
        assert!(s0
            .iter()
            .zip(model.roller_gaps_screw(0))
            // measured 0, tolerance 1e-14
            .all(|(e, g)| agrees((b + e - g) / g, 1e-14)));
    }
}

// ---------------------------------------------------------------------------------------------
// 6. Kinematics command
// ---------------------------------------------------------------------------------------------

#[test]
fn kinematics_json_equals_the_papers_formulas() {
    for (omega, config) in [
        (62.8, None),
        (-12.5, None),
        (37.68, Some((30e-3, 7.5e-3, 6u32))),
    ] {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_rollerscrew"));
        let (d_s, d_r, n_s) = config.unwrap_or((19.5e-3, 6.5e-3, 5));
        let pitch = 2e-3;
        let path;
        if config.is_some() {
            path =
                std::env::temp_dir().join(format!("rollerscrew-kin-{}.toml", std::process::id()));
            std::fs::write(
                &path,
                // At a contact angle of 50 deg: the kinematics do not depend on it.
                format!(
                    "d_s = {d_s:e}\nd_r = {d_r:e}\nd_n = {:e}\nstarts_screw = {n_s}\ncontact_angle = {:e}\n",
                    d_s + 2.0 * d_r,
                    50f64.to_radians()
                ),
            )
            .unwrap();
            cmd.arg("--config").arg(&path);
        }
        let out = cmd
            .args(["kinematics", &format!("--omega={omega}"), "--json"])
            .output()
            .expect("run binary");
        assert!(
            out.status.success(),
            "kinematics failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
        let get = |k: &str| {
            v[k].as_f64()
                .unwrap_or_else(|| panic!("key {k} missing in {v}"))
        };
        let t = d_s / d_r;
        let lead = n_s as f64 * pitch;
        let expect = [
            ("t", t),
            ("lead", lead),
            ("omega_e", omega * t / (2.0 * (t + 1.0))),
            ("omega_r", omega * t * (t + 2.0) / (2.0 * (t + 1.0))),
            ("v_nut", n_s as f64 * pitch * omega / (2.0 * PI)),
        ];
        for (k, e) in expect {
            let g = get(k);
            assert!(
                // measured 1.6e-16 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
                agrees((g - e) / e, 1e-14),
                "omega {omega}: {k} = {g}, paper's formula gives {e}"
            );
        }
        if let Some(abs) = v.get("omega_roller_abs").and_then(|x| x.as_f64()) {
            assert!(
                // measured 0 (round-off), tolerance 1e-14 (the round-off floor, docs/testing.md)
                agrees((abs + omega * t / 2.0) / (omega * t), 1e-14),
                "absolute roller spin {abs}"
            );
        }
        for k in ["clearance", "preload", "sd", "seed", "slide_roll"] {
            assert!(v.get(k).is_some(), "echo key {k} missing");
        }
    }
}
