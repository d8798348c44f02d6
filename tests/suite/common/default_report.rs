//! The default report, produced once per build of the binary and shared by every test that only
//! reads it (issue 25 item 8: the suite ran the same default report seven times in three test binaries).
//!
//! The report is written by the binary under test
//! (`rollerscrew report --out DIR --quiet`, two rayon threads) into the target directory, under a
//! key of the binary's size and modification time, so a rebuilt binary gets a fresh report and an
//! unchanged one is reused across test runs. It is produced into a temporary
//! directory and renamed into place, so a concurrent or killed producer never leaves a half
//! report where a reader looks. Readers must not modify it: copy it first ([`copy_to`]).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_rollerscrew");

/// The rayon thread count the shared report is produced with (tests/suite/report_hardening.rs
/// compares a one-thread run against it).
pub const THREADS: usize = 2;

fn key() -> String {
    let m = std::fs::metadata(BIN).expect("the binary under test exists");
    let mtime = m
        .modified()
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_nanos());
    format!("{:x}-{:x}", m.len(), mtime)
}

/// The directory of the shared default report (produced on first use).
pub fn path() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        // target/release/rollerscrew -> target/release/test-fixtures/default-report-KEY
        let base = Path::new(BIN)
            .parent()
            .expect("the binary has a directory")
            .join("test-fixtures");
        let dir = base.join(format!("default-report-{}", key()));
        if dir.join("summary.json").is_file() {
            return dir;
        }
        std::fs::create_dir_all(&base).expect("fixture directory");
        // Reports of older builds are removed (each is a few MB).
        if let Ok(entries) = std::fs::read_dir(&base) {
            for e in entries.flatten() {
                let n = e.file_name().to_string_lossy().into_owned();
                if n.starts_with("default-report-") && e.path() != dir {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
        let staging = base.join(format!("staging-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&staging);
        // Computed (a fresh result cache), and stored in that cache for the test of the cache.
        let _ = std::fs::remove_dir_all(cache_dir());
        let o = Command::new(BIN)
            .arg("report")
            .arg("--out")
            .arg(&staging)
            .arg("--quiet")
            .env("RAYON_NUM_THREADS", THREADS.to_string())
            .env("ROLLERSCREW_CACHE_DIR", cache_dir())
            .output()
            .expect("the binary runs");
        assert!(
            o.status.success(),
            "the shared default report failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        // Another producer may have won the race: its report is the same bytes (deterministic).
        if std::fs::rename(&staging, &dir).is_err() {
            let _ = std::fs::remove_dir_all(&staging);
            assert!(dir.join("summary.json").is_file(), "no shared report");
        }
        dir
    })
}

/// The result cache the shared report was stored in when it was computed
/// (`ROLLERSCREW_CACHE_DIR`, src/report/cache.rs).
pub fn cache_dir() -> PathBuf {
    Path::new(BIN)
        .parent()
        .expect("the binary has a directory")
        .join("test-fixtures")
        .join("report-cache")
}

/// `summary.json` of the shared report.
pub fn summary() -> serde_json::Value {
    let text = std::fs::read_to_string(path().join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary.json parses")
}

/// Copies the shared report's files into `dest` (created), for a test that writes beside them.
pub fn copy_to(dest: &Path) {
    std::fs::create_dir_all(dest).expect("destination");
    for e in std::fs::read_dir(path()).expect("shared report") {
        let e = e.expect("entry");
        std::fs::copy(e.path(), dest.join(e.file_name())).expect("copy");
    }
}
