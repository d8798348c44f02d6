//! Co-simulation overhead of the FMU (issue 15): FMPy 0.3.32's `simulate_fmu` with 1 ms
//! communication steps against the native `step` run over the same simulated time (0.5 s of the
//! 62.8 rad/s step under 16 kN on the default), best of 3 each, one after the other, in one run:
//! `scripts/install-fmpy target/fmpy-venv && cargo build --release --lib && cargo bench --bench
//! fmu_overhead`. Prints both times and their ratio (target: below 2).

use rollerscrew::experiments::step;
use rollerscrew::params::Params;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let python = std::env::var_os("ROLLERSCREW_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| target.join("fmpy-venv/bin/python"));
    let p = Params::default_set();
    let fmu = std::env::temp_dir().join("rollerscrew-bench.fmu");
    rollerscrew::fmu::export(&p, &fmu, None)
        .expect("FMU export (build the shared library first: cargo build --release --lib)");
    let (omega, load, t_end) = (62.8, 16_000.0, 0.5);
    let mut native = f64::INFINITY;
    for _ in 0..3 {
        let t0 = Instant::now();
        step::study(&p, omega, load, Some(t_end), 0.0, 2001).expect("step");
        native = native.min(t0.elapsed().as_secs_f64());
    }
    let args = serde_json::json!({"stop_time": t_end, "output_interval": 1e-3, "repeats": 3,
        "start_values": {"omega_in": omega, "F_a": load}});
    let out = Command::new(&python)
        .arg(root.join("tests/fmpy/fmpy_checks.py"))
        .arg("bench")
        .arg(&fmu)
        .arg(args.to_string())
        .output()
        .expect("python with FMPy runs (scripts/install-fmpy target/fmpy-venv)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value =
        serde_json::from_str(text.lines().last().unwrap_or("")).expect("one JSON object");
    let fmu_s = v["seconds"].as_f64().expect("seconds");
    println!(
        "fmu_overhead: {t_end} s simulated: native step {native:.3} s, FMPy co-simulation (1 ms steps) {fmu_s:.3} s, ratio {:.2}",
        fmu_s / native
    );
    let _ = std::fs::remove_file(&fmu);
}
