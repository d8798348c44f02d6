//! A real single-node Slurm (issue 14, docs/cluster.md): scripts/start-slurm starts munged,
//! slurmctld and slurmd; the job array of examples/slurm runs one shard per task; the merged
//! parts are byte-identical to the unsharded run; the daemons are stopped by their process ids.
//! scripts/test installs slurm-wlm and munge first (scripts/install-system). Under CI (`CI`
//! set) a missing or unstartable Slurm fails the test; elsewhere the test says so and passes.

use std::path::{Path, PathBuf};
use std::process::Command;

const SHARDS: usize = 3;
/// The robust run of the job array, on the default assembly with a one-point design band
/// (tests/fixtures/one_band_point.toml: the merge must give the unsharded run's bytes, which
/// does not need the band's five points).
const ARGS: &[&str] = &[
    "--config",
    crate::common::ONE_BAND_POINT,
    "robust",
    "--samples",
    "100",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "0" && v != "false")
}

fn have_slurm() -> bool {
    [
        "/usr/bin/sbatch",
        "/usr/sbin/slurmctld",
        "/usr/sbin/slurmd",
        "/usr/sbin/munged",
    ]
    .iter()
    .all(|p| Path::new(p).exists())
}

/// Stops the daemons when the test ends, pass or fail.
struct Cluster(PathBuf);

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(root().join("scripts/stop-slurm"))
            .arg(&self.0)
            .status();
    }
}

#[test]
fn job_array_on_a_real_slurm_merges_to_the_unsharded_run() {
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if !have_slurm() || !is_root {
        let why = format!(
            "Slurm test: slurm-wlm/munge installed: {}, root: {is_root} (scripts/install-system)",
            have_slurm()
        );
        assert!(!under_ci(), "{why}: under CI the Slurm test must run");
        eprintln!(
            "slurm test skipped: {why}; outside CI it does not run (under CI it fails instead)"
        );
        return;
    }
    let base = std::env::temp_dir().join(format!("rollerscrew-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let state = base.join("state");
    let out = base.join("parts");
    std::fs::create_dir_all(&out).unwrap();
    let start = Command::new("bash")
        .arg(root().join("scripts/start-slurm"))
        .arg(&state)
        .status()
        .expect("run scripts/start-slurm");
    let _cluster = Cluster(state.clone());
    assert!(
        start.success(),
        "scripts/start-slurm failed: see {}",
        state.display()
    );
    let conf = state.join("slurm.conf");
    let exe = env!("CARGO_BIN_EXE_rollerscrew");
    let array = format!("--array=0-{}", SHARDS - 1);
    let log = format!("--output={}/task-%a.out", out.display());
    let t0 = std::time::Instant::now();
    let sub = Command::new("timeout")
        .args(["600", "sbatch", "--wait", &array, &log])
        .arg(root().join("examples/slurm/robust.sbatch"))
        .arg(&out)
        .args(ARGS)
        .env("SLURM_CONF", &conf)
        .env("ROLLERSCREW", exe)
        .output()
        .expect("run sbatch");
    assert!(
        sub.status.success(),
        "sbatch --wait failed: {} {}",
        String::from_utf8_lossy(&sub.stdout),
        String::from_utf8_lossy(&sub.stderr)
    );
    eprintln!(
        "Slurm job array of {SHARDS} shards: {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    for i in 0..SHARDS {
        assert!(
            out.join(format!("part-{i}.json")).is_file(),
            "part {i} missing"
        );
    }
    let merged = Command::new("bash")
        .arg(root().join("examples/slurm/merge.sh"))
        .arg(&out)
        .env("ROLLERSCREW", exe)
        .output()
        .expect("run merge.sh");
    assert!(
        merged.status.success(),
        "merge: {}",
        String::from_utf8_lossy(&merged.stderr)
    );
    let whole = Command::new(exe)
        .args(ARGS)
        .arg("--json")
        .output()
        .expect("run rollerscrew");
    assert!(whole.status.success());
    assert_eq!(
        String::from_utf8_lossy(&merged.stdout),
        String::from_utf8_lossy(&whole.stdout),
        "merged parts differ from the unsharded run"
    );
    drop(_cluster);
    // The daemons are gone.
    let pids = std::fs::read_to_string(state.join("pids")).unwrap_or_default();
    assert!(pids.trim().is_empty(), "stop-slurm left {pids}");
    let _ = std::fs::remove_dir_all(&base);
}
