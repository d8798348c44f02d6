//! The actuator as an FMI 2.0 co-simulation FMU (docs/fmu.md).
//!
//! - [`variables`] holds the one table of inputs (`omega_in` rad/s, `F_a` N), outputs (`x_nut`
//!   m, `v_nut` m/s, `omega_s` rad/s, `x` m, `F_friction` N, `T_friction` N m,
//!   `flanks_in_contact`) and fixed parameters (config fields);
//! - [`instance`] is one instance in safe Rust (state machine, own model, state and sub-step,
//!   `fmi2DoStep` on [`crate::solver::dopri5`] with its error control);
//! - [`ffi`] has the `extern "C"` FMI functions of the cdylib, which never unwind into the host;
//! - [`xml`] writes `modelDescription.xml`;
//! - [`export`] packs the FMU (the shared library, the XML, the embedded config).
//!
//! Layer: after the analyses (it uses their integrator options) and beside the report (it
//! writes one file atomically with `report::io`); only the CLI calls it.

pub mod ffi;
pub mod instance;
pub mod variables;
pub mod xml;

use crate::error::{Error, Result};
use crate::params::{Inputs, Params};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The FMU's model identifier: the name of its shared library inside `binaries/<platform>/`.
pub const MODEL_IDENTIFIER: &str = "rollerscrew";

/// Marks the sources this code was built from (a hash computed by `build.rs`); the shared
/// library carries it (`ffi::rollerscrew_build_id`), and [`export`] packs a library only when
/// its bytes hold the running executable's marker.
pub const BUILD_MARKER: &str = concat!("rollerscrew-build-id:", env!("ROLLERSCREW_BUILD_ID"));

/// Whether the library bytes `lib` were built from the same sources as this code.
pub fn same_build(lib: &[u8]) -> bool {
    let m = BUILD_MARKER.as_bytes();
    lib.windows(m.len()).any(|w| w == m)
}

/// The embedded config's file inside the FMU's `resources/` folder.
pub const CONFIG_FILE: &str = "config.toml";

/// The GUID of an FMU whose embedded config is `config_text`: a 128-bit FNV-1a hash of the
/// crate version and the config, written as a UUID. The shared library recomputes it from the
/// resources at instantiation, so a library and a description from different exports never
/// pair up.
pub fn guid(config_text: &str) -> String {
    let mut hashes = [0xcbf2_9ce4_8422_2325u64, 0x6c62_272e_07bb_0142u64];
    for (n, h) in hashes.iter_mut().enumerate() {
        for b in env!("CARGO_PKG_VERSION")
            .bytes()
            .chain([n as u8])
            .chain(config_text.bytes())
        {
            *h ^= u64::from(b);
            *h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    let hex = format!("{:016x}{:016x}", hashes[0], hashes[1]);
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// The embedded config text of an FMU for `params`: the inputs as given (before computed
/// quantities were filled in), so that a parameter set in the FMU recomputes what follows
/// from it, as a config would.
pub fn config_text(params: &Params) -> Result<String> {
    toml::to_string(&params.given).map_err(|e| Error::bad("config", e.to_string()))
}

/// Reads the embedded config of an FMU from its resources directory `dir`.
pub fn read_config(dir: &Path) -> std::result::Result<(String, Inputs), String> {
    let path = dir.join(CONFIG_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let inp = Inputs::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((text, inp))
}

/// The directory of a `file:` URI (as hosts pass `fmuResourceLocation`), percent-decoded.
pub fn uri_to_path(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    // file:///path, file://localhost/path, file:/path
    let path = if let Some(r) = rest.strip_prefix("//") {
        let slash = r.find('/')?;
        &r[slash..]
    } else {
        rest
    };
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(b) = u8::from_str_radix(std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?, 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    let s = String::from_utf8(out).ok()?;
    // Windows: file:///C:/dir gives /C:/dir.
    let s = if cfg!(windows) {
        s.trim_start_matches('/').to_string()
    } else {
        s
    };
    Some(PathBuf::from(s))
}

/// The FMI platform folder and shared-library file name of this build.
pub fn platform() -> (&'static str, String) {
    let folder = if cfg!(target_os = "windows") {
        if cfg!(target_pointer_width = "64") {
            "win64"
        } else {
            "win32"
        }
    } else if cfg!(target_os = "macos") {
        "darwin64"
    } else if cfg!(target_pointer_width = "64") {
        "linux64"
    } else {
        "linux32"
    };
    let file = format!(
        "{}{MODEL_IDENTIFIER}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    (folder, file)
}

/// Where the cdylib is: `library` when given, else beside the running executable (cargo puts
/// `librollerscrew.so` next to `target/release/rollerscrew`).
pub fn library_path(library: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = library {
        return Ok(p.to_path_buf());
    }
    let exe = std::env::current_exe().map_err(|e| Error::bad("--library", e.to_string()))?;
    let (_, file) = platform();
    let dir = exe.parent().unwrap_or(Path::new("."));
    // Integration tests run from target/<profile>/deps; the library is one level up.
    for d in [dir.to_path_buf(), dir.join("..")] {
        let p = d.join(&file);
        if p.is_file() {
            return Ok(p);
        }
    }
    Err(Error::bad(
        "--library",
        format!(
            "the FMU's shared library {file} is not beside {} (build with `cargo build --release`, or give --library PATH)",
            exe.display()
        ),
    ))
}

/// Summary of a written FMU.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Exported {
    /// The FMU file.
    pub path: String,
    /// Its GUID.
    pub guid: String,
    /// FMI platform folder of the packed library.
    pub platform: String,
    /// Size of the FMU (bytes).
    pub bytes: usize,
    /// Variable names by causality.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// Parameter names.
    pub parameters: Vec<String>,
}

/// The `fmu` command: writes an FMI 2.0 co-simulation FMU of the nonlinear model of `params`
/// to `out` (whole or not at all), packing the shared library found by [`library_path`].
pub fn export(params: &Params, out: &Path, library: Option<&Path>) -> Result<Exported> {
    if params.inputs.seed as f64 > variables::SEED_MAX {
        return Err(Error::bad(
            "seed",
            format!(
                "{} is beyond the FMI Integer range 0..=2147483647",
                params.inputs.seed
            ),
        ));
    }
    let lib_path = library_path(library)?;
    let lib = std::fs::read(&lib_path).map_err(|e| Error::Io {
        path: lib_path.display().to_string(),
        reason: e.to_string(),
    })?;
    if !same_build(&lib) {
        return Err(Error::bad(
            "--library",
            format!(
                "{} was built from other sources than this executable (cargo builds the cdylib with `cargo build`, not `cargo run`): run `cargo build --release` first",
                lib_path.display()
            ),
        ));
    }
    let config = config_text(params)?;
    // The embedded config must resolve to the same set (it is what the instance will use).
    Params::resolve(Inputs::from_toml(&config)?)?;
    let guid = guid(&config);
    let description = xml::model_description(&params.given, &guid);
    let (folder, _) = platform();
    let lib_name = format!(
        "binaries/{folder}/{MODEL_IDENTIFIER}{}",
        std::env::consts::DLL_SUFFIX
    );
    let bytes = zip_archive(&[
        ("modelDescription.xml", description.as_bytes()),
        (&lib_name, &lib),
        (&format!("resources/{CONFIG_FILE}"), config.as_bytes()),
    ])
    .map_err(|e| Error::Io {
        path: out.display().to_string(),
        reason: e,
    })?;
    crate::report::io::write_atomic(out, &bytes)?;
    let names = |c: variables::Causality| {
        variables::VARIABLES
            .iter()
            .filter(|v| v.causality == c)
            .map(|v| v.name.to_string())
            .collect()
    };
    Ok(Exported {
        path: out.display().to_string(),
        guid,
        platform: folder.to_string(),
        bytes: bytes.len(),
        inputs: names(variables::Causality::Input),
        outputs: names(variables::Causality::Output),
        parameters: names(variables::Causality::Parameter),
    })
}

/// A deflated zip archive of `files` (name, content) in memory.
fn zip_archive(files: &[(&str, &[u8])]) -> std::result::Result<Vec<u8>, String> {
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, content) in files {
        w.start_file(*name, opts).map_err(|e| e.to_string())?;
        w.write_all(content).map_err(|e| e.to_string())?;
    }
    let cursor = w.finish().map_err(|e| e.to_string())?;
    Ok(cursor.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_config_resolves_to_the_same_set() {
        let p = Params::default_set();
        let text = config_text(&p).unwrap();
        let q = Params::resolve(Inputs::from_toml(&text).unwrap()).unwrap();
        assert_eq!(p.inputs, q.inputs);
        assert_eq!(guid(&text), guid(&text));
        assert_ne!(guid(&text), guid(&format!("{text}\n")));
    }

    #[test]
    fn file_uris_become_paths() {
        assert_eq!(
            uri_to_path("file:///tmp/a%20b/resources"),
            Some(PathBuf::from("/tmp/a b/resources"))
        );
        assert_eq!(uri_to_path("file:/x/y"), Some(PathBuf::from("/x/y")));
        assert_eq!(uri_to_path("file://localhost/x"), Some(PathBuf::from("/x")));
        assert_eq!(uri_to_path("http://x/y"), None);
    }
}
