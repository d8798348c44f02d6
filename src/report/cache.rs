//! The result cache of the report (issue 27 item 5): a finished report is stored under a key
//! of its exact inputs (the parameters as given and resolved, the study settings) and of the
//! program itself (a hash of the running executable, so a rebuilt program never reads an old
//! result), and a second report on the same inputs is copied from there instead of computed.
//!
//! Where: `$ROLLERSCREW_CACHE_DIR`, else `$XDG_CACHE_HOME/rollerscrew`, else
//! `$HOME/.cache/rollerscrew`; `report --no-cache` bypasses it. A cached report is
//! byte-identical to a computed one apart from its run time (`runtime_s` in summary.json and
//! the page's "in X s (wall)"), which is this run's. The cache never fails a report: an entry
//! that cannot be read is recomputed, one that cannot be written is skipped with a warning.
//! The newest [`KEEP`] entries are kept.

use crate::params::Params;
use crate::review::Settings;
use std::path::{Path, PathBuf};

/// Entries kept (each a report of a few MB).
pub const KEEP: usize = 16;

/// The file of an entry holding the page's run-time text, so that a hit can put its own in.
const RUNTIME_FILE: &str = ".runtime";

/// FNV-1a, 64 bit, over `bytes`, continuing from `h`.
fn fnv(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The hash of the file holding the program's code (computed once per process).
fn program_hash() -> Option<u64> {
    // The file holding this code: the executable for the binary, the extension module in the
    // Python package (whose executable is the interpreter, the same for every build of the
    // module). Off Linux the executable: there the Python package's reports share the
    // interpreter's key with every build of the module of the same version (docs/python.md).
    static H: std::sync::OnceLock<Option<u64>> = std::sync::OnceLock::new();
    *H.get_or_init(|| {
        let bytes = if cfg!(target_os = "linux") {
            code_bytes()?
        } else {
            std::fs::read(std::env::current_exe().ok()?).ok()?
        };
        Some(fnv(FNV_OFFSET, &bytes))
    })
}

/// The bytes of the file mapped at this function's address (Linux): read through the mapping's
/// own entry under /proc/self/map_files, which is the file the running code was loaded from
/// even when a rebuild has since replaced it on disk, else (where that entry cannot be opened)
/// through the path /proc/self/maps names, unless the file was deleted or replaced since.
/// `None` off Linux.
fn code_bytes() -> Option<Vec<u8>> {
    let here = code_bytes as fn() -> Option<Vec<u8>> as usize;
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    let line = maps.lines().find(|line| {
        let range = line.split_whitespace().next().unwrap_or("");
        let Some((lo, hi)) = range.split_once('-') else {
            return false;
        };
        match (usize::from_str_radix(lo, 16), usize::from_str_radix(hi, 16)) {
            (Ok(lo), Ok(hi)) => lo <= here && here < hi,
            _ => false,
        }
    })?;
    let range = line.split_whitespace().next()?;
    if let Ok(b) = std::fs::read(format!("/proc/self/map_files/{range}")) {
        return Some(b);
    }
    // address perms offset dev inode path: the path is the rest of the line (it may hold
    // spaces); a replaced file is marked " (deleted)", and its new bytes are not this code's.
    let path = line.splitn(6, char::is_whitespace).nth(5)?.trim_start();
    if !path.starts_with('/') || path.ends_with(" (deleted)") {
        return None;
    }
    std::fs::read(path).ok()
}

/// The cache directory, `None` when no location is known.
pub fn dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("ROLLERSCREW_CACHE_DIR") {
        return Some(PathBuf::from(d));
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME") {
        return Some(PathBuf::from(d).join("rollerscrew"));
    }
    std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache").join("rollerscrew"))
}

/// The key of a report of `p` with `settings`: the program, the inputs as given (with the
/// keys the config set, which the page's messages read), the resolved set and the settings,
/// each written out exactly (`{:?}` prints every float so that it reads back the same).
/// Two independent 64-bit hashes, so that a collision needs both to collide.
pub fn key(p: &Params, settings: &Settings) -> Option<String> {
    let prog = program_hash()?;
    let text = format!(
        "{}\n{:?}\n{:?}\n{:?}",
        env!("CARGO_PKG_VERSION"),
        p.given,
        p.to_inputs(),
        settings
    );
    let a = fnv(fnv(FNV_OFFSET, &prog.to_le_bytes()), text.as_bytes());
    let b = fnv(
        fnv(FNV_OFFSET ^ 0x9e37_79b9_7f4a_7c15, text.as_bytes()),
        &prog.to_be_bytes(),
    );
    Some(format!("report-{a:016x}{b:016x}"))
}

/// A cached report: its files (name, bytes) and the page's run-time text.
pub type Entry = (Vec<(String, Vec<u8>)>, String);

/// The files of a cached report under `key`, with the page's run-time text, if an entry
/// is there whole.
pub fn load(key: &str) -> Option<Entry> {
    let entry = dir()?.join(key);
    let runtime = std::fs::read_to_string(entry.join(RUNTIME_FILE)).ok()?;
    let mut files = Vec::new();
    for e in std::fs::read_dir(&entry).ok()? {
        let e = e.ok()?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name == RUNTIME_FILE {
            continue;
        }
        files.push((name, std::fs::read(e.path()).ok()?));
    }
    files
        .iter()
        .any(|(n, _)| n == "summary.json")
        .then_some(())?;
    files.sort_by(|a, b| a.0.cmp(&b.0));
    // Mark it used, for the pruning.
    let _ = std::fs::File::open(entry.join(RUNTIME_FILE))
        .and_then(|f| f.set_modified(std::time::SystemTime::now()));
    Some((files, runtime))
}

/// Stores the report in `out` under `key` (a temporary directory renamed into place), with
/// `runtime_text`, the run time as the page prints it; then prunes to [`KEEP`] entries.
pub fn store(key: &str, out: &Path, runtime_text: &str) -> std::io::Result<()> {
    let base = dir().ok_or_else(|| std::io::Error::other("no cache directory"))?;
    std::fs::create_dir_all(&base)?;
    let entry = base.join(key);
    if entry.join(RUNTIME_FILE).is_file() {
        return Ok(());
    }
    let tmp = base.join(format!(".tmp-{key}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp)?;
    for e in std::fs::read_dir(out)? {
        let e = e?;
        if e.file_type()?.is_file() {
            std::fs::copy(e.path(), tmp.join(e.file_name()))?;
        }
    }
    std::fs::write(tmp.join(RUNTIME_FILE), runtime_text)?;
    if std::fs::rename(&tmp, &entry).is_err() {
        // Another run stored the same key first: its files are the same.
        let _ = std::fs::remove_dir_all(&tmp);
    }
    prune(&base);
    Ok(())
}

fn prune(base: &Path) {
    let Ok(rd) = std::fs::read_dir(base) else {
        return;
    };
    let mut entries: Vec<(std::time::SystemTime, PathBuf)> = rd
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("report-"))
        .filter_map(|e| {
            let t = std::fs::metadata(e.path().join(RUNTIME_FILE))
                .and_then(|m| m.modified())
                .ok()?;
            Some((t, e.path()))
        })
        .collect();
    entries.sort_by_key(|e| std::cmp::Reverse(e.0));
    for (_, p) in entries.into_iter().skip(KEEP) {
        let _ = std::fs::remove_dir_all(p);
    }
}

/// The page's run-time text of `runtime_s` (the format [`super::html::index`] prints).
pub fn runtime_text(runtime_s: f64) -> String {
    format!("in {runtime_s:.1} s (wall)")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Inputs;

    /// The key is a function of the inputs and settings: the same for equal ones, another for
    /// a changed seed, a changed clearance or a changed study setting.
    #[test]
    fn the_key_changes_with_every_input_and_setting() {
        let p = Params::default_set();
        let s = Settings::for_params(&p);
        let k = key(&p, &s).expect("the executable is readable");
        assert_eq!(key(&Params::default_set(), &s).unwrap(), k);
        let seed = Params::resolve(Inputs {
            seed: 2,
            ..Inputs::default()
        })
        .unwrap();
        assert_ne!(key(&seed, &s).unwrap(), k);
        let b = Params::resolve(Inputs {
            // one ulp above the default 2e-5
            clearance: 2.0000000000000005e-5,
            ..Inputs::default()
        })
        .unwrap();
        assert_ne!(key(&b, &s).unwrap(), k);
        let s2 = Settings {
            frf_branches: true,
            ..s.clone()
        };
        assert_ne!(key(&p, &s2).unwrap(), k);
    }

    #[test]
    fn the_runtime_text_is_the_pages() {
        assert_eq!(runtime_text(75.04), "in 75.0 s (wall)");
    }
}
