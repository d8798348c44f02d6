//! The one-way layers of docs/architecture.md, checked on the sources:
//! - `src/report/` renders a finished study: it names nothing of the simulating and solving
//!   modules but their plain data types (a path whose last segment is a type, not a function);
//! - `src/cli/` only translates: flags -> parameters -> one library call -> serialisation, with
//!   no numerics of its own beyond unit parsing;
//! - `src/fmu/` uses nothing of the review, the CLI, or the report but its atomic writer;
//! - no source file is longer than 1200 lines.

use std::path::{Path, PathBuf};

fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("source directory") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    assert!(!out.is_empty(), "no sources under {}", dir.display());
    out
}

fn src(sub: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src").join(sub)
}

/// The code of a file without its comments (line comments and doc comments).
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("readable source");
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every path below `crate::<module>` in `code`, with `use` groups expanded one level: for
/// `use crate::m::{a, b::C}` it yields `crate::m::a` and `crate::m::b::C`.
fn crate_paths(code: &str, module: &str) -> Vec<String> {
    let head = format!("crate::{module}");
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(&head) {
        let tail = &rest[i..];
        let ident_end = tail
            .char_indices()
            .find(|&(_, c)| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .map_or(tail.len(), |(j, _)| j);
        let path = tail[..ident_end].trim_end_matches(':').to_string();
        // The module name must end there (crate::linear, not crate::linearise).
        let next = path[head.len()..].chars().next();
        if next.is_none() || next == Some(':') {
            if tail[ident_end..].starts_with('{') {
                let close = tail.find('}').unwrap_or(tail.len());
                for item in tail[ident_end + 1..close].split(',') {
                    let item = item.trim();
                    if !item.is_empty() {
                        out.push(format!("{}::{}", path.trim_end_matches("::"), item));
                    }
                }
            } else {
                out.push(path);
            }
        }
        rest = &rest[i + head.len()..];
    }
    out
}

/// A path naming a type (its last segment starts with an upper-case letter, an `as` rename
/// of a type included), not a function, a constant or a whole module.
fn names_a_type(path: &str) -> bool {
    let last = path
        .split(" as ")
        .next()
        .unwrap_or(path)
        .rsplit("::")
        .next()
        .unwrap_or("");
    last.chars().next().is_some_and(|c| c.is_ascii_uppercase())
        && !last
            .chars()
            .all(|c| c.is_ascii_uppercase() || c == '_' || c.is_ascii_digit())
}

#[test]
fn report_uses_only_data_types_of_the_analyses() {
    let mut bad = Vec::new();
    for f in sources(&src("report")) {
        let c = code(&f);
        for module in [
            "statics",
            "linear",
            "solver",
            "experiments",
            "optimise",
            "model",
            "robust",
            "hb",
        ] {
            for path in crate_paths(&c, module) {
                if !names_a_type(&path) {
                    bad.push(format!("{}: {path}", f.display()));
                }
            }
        }
        for call in ["rayon", "par_iter", "Model::new"] {
            if c.contains(call) {
                bad.push(format!("{}: {call}", f.display()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "report/ reaches into the analyses: {bad:#?}"
    );
}

#[test]
fn the_checker_catches_what_it_should() {
    // The checks above must be able to fail: a function path, a module path and a constant
    // are refused; a type path is accepted.
    let c = "use crate::linear::{transfer, Linearisation};\nlet x = crate::statics::solve(m);\nuse crate::optimise::conic::Bound;\nlet g = crate::params::GRADES;";
    let lin = crate_paths(c, "linear");
    assert_eq!(
        lin,
        vec!["crate::linear::transfer", "crate::linear::Linearisation"]
    );
    assert!(!names_a_type(&lin[0]));
    assert!(names_a_type(&lin[1]));
    assert!(!names_a_type(&crate_paths(c, "statics")[0]));
    assert!(names_a_type(&crate_paths(c, "optimise")[0]));
    assert!(!names_a_type("crate::review::PAPER_TABLE3"));
    assert!(crate_paths("crate::linearise(x)", "linear").is_empty());
    assert!(!cli_numerics("let y = x.sqrt();").is_empty());
    assert!(cli_numerics("let v = parse_force(\"--load\", s)?;").is_empty());
}

/// Tokens of numerics or of the model's internals, as found in `code`.
fn cli_numerics(code: &str) -> Vec<&'static str> {
    const FORBIDDEN: [&str; 27] = [
        "crate::model",
        "crate::statics",
        "crate::solver",
        "crate::contact",
        "crate::friction",
        "crate::geometry",
        "crate::linear::jacobian",
        "crate::linear::transfer",
        "crate::linear::modes",
        "Model::new",
        "default_options",
        "::point(",
        "::sweep(",
        "::run(",
        ".sqrt(",
        ".powf(",
        ".powi(",
        ".exp(",
        ".ln(",
        ".norm(",
        ".arg(",
        ".sin(",
        ".cos(",
        ".fold(",
        "f64::max",
        "f64::min",
        "consts::PI",
    ];
    FORBIDDEN.into_iter().filter(|t| code.contains(t)).collect()
}

#[test]
fn cli_only_translates() {
    let mut bad = Vec::new();
    for f in sources(&src("cli")) {
        for t in cli_numerics(&code(&f)) {
            bad.push(format!("{}: {t}", f.display()));
        }
    }
    assert!(bad.is_empty(), "src/cli computes: {bad:#?}");
}

/// `src/fmu/` is a branch after the analyses: it never reaches into the review, the CLI, or
/// the report beyond the atomic writer `report::io`.
fn fmu_violations(code: &str) -> Vec<String> {
    let mut bad: Vec<String> = ["review", "cli"]
        .into_iter()
        .flat_map(|m| crate_paths(code, m))
        .collect();
    bad.extend(
        crate_paths(code, "report")
            .into_iter()
            .filter(|p| !p.starts_with("crate::report::io")),
    );
    bad
}

#[test]
fn fmu_stays_a_branch_after_the_analyses() {
    assert!(!fmu_violations("use crate::review::Study;").is_empty());
    assert!(!fmu_violations("crate::report::figures::all(s)").is_empty());
    assert!(fmu_violations("crate::report::io::write_atomic(p, b)").is_empty());
    let mut bad = Vec::new();
    for f in sources(&src("fmu")) {
        for p in fmu_violations(&code(&f)) {
            bad.push(format!("{}: {p}", f.display()));
        }
    }
    assert!(bad.is_empty(), "src/fmu reaches beyond its layer: {bad:#?}");
}

#[test]
fn no_source_file_over_1200_lines() {
    let long: Vec<String> = sources(&src(""))
        .into_iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(&f).ok()?.lines().count();
            (n > 1200).then(|| format!("{}: {n} lines", f.display()))
        })
        .collect();
    assert!(long.is_empty(), "split by subject: {long:?}");
}
