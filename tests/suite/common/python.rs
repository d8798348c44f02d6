//! The Python interpreter of the tests that use Python (tests/suite/fmu.rs: FMPy;
//! tests/suite/reference_network.rs: NumPy and SciPy).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The cargo target directory (parent of CARGO_TARGET_TMPDIR).
pub fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("target dir")
        .to_path_buf()
}

/// `ROLLERSCREW_PYTHON` (set by scripts/test), or the virtual environment under the target
/// directory, installed by scripts/install-fmpy (FMPy, NumPy, SciPy) when missing; without it
/// the calling test fails, never skips.
pub fn python() -> &'static Path {
    static PY: OnceLock<PathBuf> = OnceLock::new();
    PY.get_or_init(|| {
        if let Some(p) = std::env::var_os("ROLLERSCREW_PYTHON") {
            return PathBuf::from(p);
        }
        let venv = target_dir().join("fmpy-venv");
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/install-fmpy");
        let out = Command::new("bash")
            .arg(script)
            .arg(&venv)
            .output()
            .expect("bash runs scripts/install-fmpy");
        assert!(
            out.status.success(),
            "FMPy, NumPy and SciPy could not be installed (scripts/install-fmpy {}): {}{}",
            venv.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        venv.join("bin/python")
    })
}
