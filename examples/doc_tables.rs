//! Regenerates the numeric tables of `docs/results.md` from a report
//! directory (`summary.json` and the CSVs beside it).
//!
//! ```text
//! cargo run --release --example doc_tables                   # from reports/
//! cargo run --release --example doc_tables -- my-report      # from another report directory
//! cargo run --release --example doc_tables -- --check        # exit 1 if the pages would change
//! ```
//!
//! Only the text between `<!-- BEGIN GENERATED: name -->` and `<!-- END GENERATED: name -->` is
//! rewritten, atomically (temporary file and rename). A missing marker, summary key or CSV column
//! exits with status 2 and one line naming it; nothing is written then.

#[path = "doc_tables/lib.rs"]
mod doc_tables;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn main() -> ExitCode {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut check = false;
    let mut dir: Option<PathBuf> = None;
    for a in std::env::args().skip(1) {
        match a.as_str() {
            "--check" => check = true,
            "-h" | "--help" => {
                println!("usage: doc_tables [--check] [REPORT_DIR (default reports/)]");
                return ExitCode::SUCCESS;
            }
            _ if a.starts_with('-') => {
                eprintln!("doc_tables: unknown flag `{a}`");
                return ExitCode::from(2);
            }
            _ if dir.is_some() => {
                eprintln!("doc_tables: more than one report directory given");
                return ExitCode::from(2);
            }
            _ => dir = Some(PathBuf::from(a)),
        }
    }
    let dir = dir.unwrap_or_else(|| root.join("reports"));
    let docs = root.join("docs");
    if check {
        match doc_tables::check(&dir, &docs) {
            Ok(stale) if stale.is_empty() => ExitCode::SUCCESS,
            Ok(stale) => {
                for p in stale {
                    eprintln!(
                        "doc_tables: {} differs from what {} gives; run `cargo run --release --example doc_tables`",
                        p.display(),
                        dir.display()
                    );
                }
                ExitCode::from(1)
            }
            Err(e) => {
                eprintln!("doc_tables: {e}");
                ExitCode::from(2)
            }
        }
    } else {
        match doc_tables::update(&dir, &docs) {
            Ok(written) => {
                if written.is_empty() {
                    eprintln!("doc_tables: up to date");
                }
                for p in written {
                    eprintln!("doc_tables: wrote {}", p.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("doc_tables: {e}");
                ExitCode::from(2)
            }
        }
    }
}
