//! Whole-or-nothing output: every file is written to a temporary name in its own directory and
//! renamed into place; the report directory is built as `DIR.tmp-<pid>` and swapped in at the
//! end, so an interrupted or failed run leaves the previous report intact.

use crate::error::{Error, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, synced, then
/// renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(io_err(path, e));
    }
    Ok(())
}

/// A report directory under construction: files go to `DIR.tmp-<pid>` until [`Staging::commit`]
/// swaps it in for `DIR`. Dropping an uncommitted staging directory removes it.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

/// Cleans up after runs that were killed (their process no longer exists, checked through
/// /proc; where /proc is absent nothing is touched): a staging directory `NAME.tmp-<pid>` is
/// removed; a previous report `NAME.old-<pid>` caught mid-swap is put back as `NAME` when `NAME`
/// is missing, and removed otherwise.
fn remove_stale_staging(parent: &Path, name: &str) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let pid = [".tmp-", ".old-"].iter().find_map(|tag| {
            file.strip_prefix(name)
                .and_then(|rest| rest.strip_prefix(tag))
                .and_then(|pid| pid.parse::<u32>().ok())
        });
        if let Some(pid) = pid {
            if pid != std::process::id()
                && !Path::new(&format!("/proc/{pid}")).exists()
                && e.path().is_dir()
            {
                let target = parent.join(name);
                if file.contains(".old-") && !target.exists() {
                    let _ = fs::rename(e.path(), &target);
                } else {
                    let _ = fs::remove_dir_all(e.path());
                }
            }
        }
    }
}

impl Staging {
    /// Starts a staging directory next to `target`.
    pub fn new(target: &Path) -> Result<Staging> {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| {
                Error::bad(
                    "--out",
                    format!("{} has no directory name", target.display()),
                )
            })?;
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !parent.is_dir() {
            return Err(Error::bad(
                "--out",
                format!("the parent directory {} does not exist", parent.display()),
            ));
        }
        if target.exists() && !target.is_dir() {
            return Err(Error::bad(
                "--out",
                format!("{} exists and is not a directory", target.display()),
            ));
        }
        remove_stale_staging(parent, &name);
        let tmp = parent.join(format!("{name}.tmp-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp).map_err(|e| io_err(&tmp, e))?;
        }
        fs::create_dir(&tmp).map_err(|e| io_err(&tmp, e))?;
        Ok(Staging {
            target: target.to_path_buf(),
            tmp,
            committed: false,
        })
    }

    /// Path of the staging directory.
    pub fn dir(&self) -> &Path {
        &self.tmp
    }

    /// Writes one file (a plain name, no directories) into the staging directory.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        write_atomic(&self.tmp.join(name), bytes)
    }

    /// Swaps the staging directory in for the target: the old report is moved aside, the new
    /// one renamed into place, then the old one removed. On failure the old report is restored.
    pub fn commit(mut self) -> Result<()> {
        // A run asked to stop ([`crate::cancel`]) may have finished its studies on failed
        // integrations: it writes nothing.
        if crate::cancel::requested() {
            return Err(crate::error::Error::Interrupted);
        }
        let parent = self.tmp.parent().unwrap_or(Path::new(".")).to_path_buf();
        let name = self
            .target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let old = parent.join(format!("{name}.old-{}", std::process::id()));
        let had_old = self.target.exists();
        if had_old {
            if old.exists() {
                fs::remove_dir_all(&old).map_err(|e| io_err(&old, e))?;
            }
            fs::rename(&self.target, &old).map_err(|e| io_err(&self.target, e))?;
        }
        if let Err(e) = fs::rename(&self.tmp, &self.target) {
            if had_old {
                let _ = fs::rename(&old, &self.target);
            }
            return Err(io_err(&self.target, e));
        }
        self.committed = true;
        if had_old {
            fs::remove_dir_all(&old).map_err(|e| io_err(&old, e))?;
        }
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rollerscrew-io-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn commit_replaces_and_drop_keeps_previous() {
        let root = scratch("swap");
        let target = root.join("rep");
        fs::create_dir(&target).unwrap();
        fs::write(target.join("old.txt"), "old").unwrap();
        {
            let s = Staging::new(&target).unwrap();
            s.write("new.txt", b"new").unwrap();
            // dropped without commit: the previous report stays
        }
        assert!(target.join("old.txt").exists());
        assert!(!target.join("new.txt").exists());
        assert_eq!(
            fs::read_dir(&root).unwrap().count(),
            1,
            "staging directory removed"
        );
        let s = Staging::new(&target).unwrap();
        s.write("new.txt", b"new").unwrap();
        s.commit().unwrap();
        assert!(!target.join("old.txt").exists());
        assert_eq!(fs::read_to_string(target.join("new.txt")).unwrap(), "new");
        assert_eq!(fs::read_dir(&root).unwrap().count(), 1);
        fs::remove_dir_all(&root).unwrap();
    }
}
