//! Build id of the sources, so that `rollerscrew fmu` packs only a shared library built from the
//! same sources as the running executable (cargo builds the cdylib with `cargo build`, not with
//! `cargo run` or `cargo test`, so a library left from an older build must be refused).

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=build.rs");
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into()));
    let mut list = vec![root.join("Cargo.toml")];
    files(&root.join("src"), &mut list);
    list.sort();
    // FNV-1a 64 over every path (relative) and its contents.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in &list {
        let rel = p
            .strip_prefix(&root)
            .unwrap_or(p)
            .to_string_lossy()
            .into_owned();
        for b in rel
            .bytes()
            .chain([0u8])
            .chain(std::fs::read(p).unwrap_or_default())
        {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    println!("cargo:rustc-env=ROLLERSCREW_BUILD_ID={h:016x}");
}
