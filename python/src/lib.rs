//! `rollerscrew._native`: the thin binding under the Python package `rollerscrew` (issue 30).
//!
//! It re-implements nothing: every analysis runs through `rollerscrew::cli::run_json`, the
//! code path of the binary's `--json` output, so a Python result is the CLI's JSON object
//! byte for byte. What is here is the plumbing the binary does not need:
//! - a run happens on its own thread ([`start`]); [`Job::wait`] waits for it with the GIL
//!   released, a slice at a time, so that the Python side can report progress and take Ctrl-C
//!   between slices ([`cancel`] asks the analyses to stop at their next integrator step);
//! - the progress of the run is the position, length and message of the bar the commands tick
//!   (`rollerscrew::cli::observe_progress`);
//! - configs: the overrides given as JSON laid over a TOML text ([`config_toml`]).
//!
//! Errors: bad input raises `ValueError` with the CLI's one line (the field and the reason), a
//! failed solver or analysis `rollerscrew.SolverError`, an output file that cannot be written
//! `OSError`, an interrupted run `KeyboardInterrupt`. No panic crosses the boundary: a panic
//! of the run's thread is caught and raised as `SolverError` naming it.

use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rollerscrew::cli::{FailureKind, RunFailure};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::sync::Mutex;
use std::time::Duration;

create_exception!(
    _native,
    SolverError,
    PyRuntimeError,
    "A solver or an analysis of rollerscrew failed; the message says where and why."
);

type Outcome = Result<String, RunFailure>;

/// A run of one command on its own thread.
#[pyclass(module = "rollerscrew._native")]
struct Job {
    rx: Mutex<Option<Receiver<Outcome>>>,
    done: Mutex<Option<Outcome>>,
    pb: indicatif::ProgressBar,
}

fn raise(f: &RunFailure) -> PyErr {
    match f.kind {
        FailureKind::BadInput => PyValueError::new_err(f.line.clone()),
        FailureKind::Solver => SolverError::new_err(f.line.clone()),
        FailureKind::Io => PyOSError::new_err(f.line.clone()),
        FailureKind::Interrupted => PyKeyboardInterrupt::new_err(f.line.clone()),
    }
}

#[pymethods]
impl Job {
    /// Waits up to `timeout_s` seconds (None: until the run ends) with the GIL released.
    /// Returns the command's JSON text when the run has ended, None while it runs; raises the
    /// run's error (ValueError, SolverError, OSError, KeyboardInterrupt).
    #[pyo3(signature = (timeout_s=None))]
    fn wait(&self, py: Python<'_>, timeout_s: Option<f64>) -> PyResult<Option<String>> {
        let ended = py.detach(|| -> bool {
            let mut done = self.done.lock().unwrap_or_else(|e| e.into_inner());
            if done.is_some() {
                return true;
            }
            let rx = self.rx.lock().unwrap_or_else(|e| e.into_inner());
            let Some(rx) = rx.as_ref() else {
                return true;
            };
            let got = match timeout_s {
                None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
                // A timeout too long for a Duration (inf, 1e20 s) waits without one.
                Some(t) => match Duration::try_from_secs_f64(t.max(0.0)) {
                    Ok(d) => rx.recv_timeout(d),
                    Err(_) => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
                },
            };
            match got {
                Ok(o) => {
                    *done = Some(o);
                    true
                }
                Err(RecvTimeoutError::Timeout) => false,
                Err(RecvTimeoutError::Disconnected) => {
                    *done = Some(Err(RunFailure {
                        kind: FailureKind::Solver,
                        line: "the run's thread ended without a result".into(),
                    }));
                    true
                }
            }
        });
        if !ended {
            return Ok(None);
        }
        let done = self.done.lock().unwrap_or_else(|e| e.into_inner());
        match done.as_ref() {
            Some(Ok(text)) => Ok(Some(text.clone())),
            Some(Err(f)) => Err(raise(f)),
            None => Err(SolverError::new_err("no result")),
        }
    }

    /// The run's progress: (work units done, units in all or None, the study running).
    fn progress(&self) -> (u64, Option<u64>, String) {
        (
            self.pb.position(),
            self.pb.length(),
            self.pb.message().to_string(),
        )
    }
}

/// The thread of the last run started, so that a new run starts only once it has ended.
static LAST: Mutex<Option<std::thread::JoinHandle<()>>> = Mutex::new(None);

/// Starts the command line `args` (the program name first) on its own thread, with the config
/// text `config` in place of a `--config` file. Runs are one at a time per process (the
/// progress bar and the stop request are the process's): a run still going when a new one
/// starts (its caller gave up on it) is asked to stop and waited for first, with the GIL
/// released, so that it can neither withdraw the new run's bar nor have its own stop request
/// withdrawn.
#[pyfunction]
#[pyo3(signature = (args, config=None))]
fn start(py: Python<'_>, args: Vec<String>, config: Option<String>) -> Job {
    let mut last = LAST.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(h) = last.take() {
        if !h.is_finished() {
            rollerscrew::cancel::request();
        }
        py.detach(|| {
            let _ = h.join();
        });
    }
    rollerscrew::cancel::clear();
    let pb = indicatif::ProgressBar::hidden();
    rollerscrew::cli::observe_progress(Some(pb.clone()));
    let (tx, rx) = channel();
    *last = Some(std::thread::spawn(move || {
        let out = std::panic::catch_unwind(|| rollerscrew::cli::run_json(&args, config.as_deref()))
            .unwrap_or_else(|p| {
                let what = p
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown".into());
                Err(RunFailure {
                    kind: FailureKind::Solver,
                    line: format!("internal error (a panic: {what})"),
                })
            });
        rollerscrew::cli::observe_progress(None);
        let _ = tx.send(out);
    }));
    Job {
        rx: Mutex::new(Some(rx)),
        done: Mutex::new(None),
        pb,
    }
}

/// Asks the running analyses to stop at their next integrator step (Ctrl-C).
#[pyfunction]
fn cancel() {
    rollerscrew::cancel::request();
}

/// The TOML text of `base` (a config's text, or None for the embedded default's empty config)
/// with the keys of `overrides_json` (a JSON object) laid over it: a table merges key by key,
/// any other value replaces the base's; a null removes the key. Raises ValueError naming a key
/// whose value TOML cannot hold.
#[pyfunction]
#[pyo3(signature = (base, overrides_json))]
fn config_toml(base: Option<String>, overrides_json: &str) -> PyResult<String> {
    let mut table: toml::Table = match base.as_deref() {
        Some(text) => text.parse().map_err(|e: toml::de::Error| {
            PyValueError::new_err(format!("config: {}", one_line(&e.to_string())))
        })?,
        None => toml::Table::new(),
    };
    let over: serde_json::Value = serde_json::from_str(overrides_json)
        .map_err(|e| PyValueError::new_err(format!("overrides: {e}")))?;
    let serde_json::Value::Object(over) = over else {
        return Err(PyValueError::new_err("overrides: not a mapping of keys"));
    };
    merge(&mut table, over, "")?;
    toml::to_string(&table).map_err(|e| PyValueError::new_err(format!("config: {e}")))
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn merge(
    table: &mut toml::Table,
    over: serde_json::Map<String, serde_json::Value>,
    prefix: &str,
) -> PyResult<()> {
    for (k, v) in over {
        let name = format!("{prefix}{k}");
        match v {
            serde_json::Value::Null => {
                table.remove(&k);
            }
            serde_json::Value::Object(inner) => match table.get_mut(&k) {
                Some(toml::Value::Table(t)) => merge(t, inner, &format!("{name}."))?,
                _ => {
                    // A table the base does not have (or a value a table replaces): made only
                    // when the overrides leave something in it.
                    let mut t = toml::Table::new();
                    merge(&mut t, inner, &format!("{name}."))?;
                    if !t.is_empty() {
                        table.insert(k, toml::Value::Table(t));
                    }
                }
            },
            v => {
                let tv = toml::Value::try_from(&v).map_err(|e| {
                    PyValueError::new_err(format!("{name}: {v} cannot be a config value ({e})"))
                })?;
                table.insert(k, tv);
            }
        }
    }
    Ok(())
}

/// The keys and values of a config's TOML text as a JSON object (the keys a screw gives).
#[pyfunction]
fn config_json(text: &str) -> PyResult<String> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        PyValueError::new_err(format!("config: {}", one_line(&e.to_string())))
    })?;
    serde_json::to_string(&table).map_err(|e| PyValueError::new_err(format!("config: {e}")))
}

/// The version of the rollerscrew crate this module was built from.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Job>()?;
    m.add_function(wrap_pyfunction!(start, m)?)?;
    m.add_function(wrap_pyfunction!(cancel, m)?)?;
    m.add_function(wrap_pyfunction!(config_toml, m)?)?;
    m.add_function(wrap_pyfunction!(config_json, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add("SolverError", m.py().get_type::<SolverError>())?;
    Ok(())
}
