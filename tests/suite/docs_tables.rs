//! The generated tables of docs/results.md against the committed
//! `reports/` (issue 11 item 7): fails when a page drifts from the report it is generated from.
//! Fix with `cargo run --release --example doc_tables` (after regenerating `reports/` if needed).

#[path = "../../examples/doc_tables/lib.rs"]
mod doc_tables;

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn docs_tables_match_the_committed_report() {
    let stale = doc_tables::check(&root().join("reports"), &root().join("docs"))
        .unwrap_or_else(|e| panic!("doc_tables: {e}"));
    assert!(
        stale.is_empty(),
        "{stale:?} differ from the tables reports/ gives; run `cargo run --release --example doc_tables`"
    );
}

#[test]
fn a_missing_marker_is_an_error() {
    let blocks = [("table2", "| x |\n".to_string())];
    let e = doc_tables::splice("page.md", "no markers here\n", &blocks).unwrap_err();
    assert!(e.contains("<!-- BEGIN GENERATED: table2 -->"), "{e}");
    let e = doc_tables::splice(
        "page.md",
        "<!-- BEGIN GENERATED: table2 -->\nold\n",
        &blocks,
    )
    .unwrap_err();
    assert!(e.contains("<!-- END GENERATED: table2 -->"), "{e}");
    let e = doc_tables::splice(
        "page.md",
        "<!-- BEGIN GENERATED: table2 -->\n<!-- END GENERATED: table2 -->\n\
         <!-- BEGIN GENERATED: other -->\n<!-- END GENERATED: other -->\n",
        &blocks,
    )
    .unwrap_err();
    assert!(e.contains("no generator for block `other`"), "{e}");
}

#[test]
fn splice_replaces_only_between_markers() {
    let text = "a\n<!-- BEGIN GENERATED: t -->\nold\n<!-- END GENERATED: t -->\nb\n";
    let out = doc_tables::splice("page.md", text, &[("t", "new\n".to_string())]).unwrap();
    assert_eq!(
        out,
        "a\n<!-- BEGIN GENERATED: t -->\nnew\n<!-- END GENERATED: t -->\nb\n"
    );
}

#[test]
fn a_missing_summary_key_is_an_error() {
    let dir = root().join("reports");
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["table2"]["0.02mm"]
        .as_object_mut()
        .unwrap()
        .remove("max_k");
    let r = doc_tables::Report::from_summary(&dir, v);
    let e = doc_tables::results_blocks(&r).unwrap_err();
    assert!(e.contains("table2.0.02mm.max_k"), "{e}");
}

/// Issue 25 item 1: no generated block reads a value that changes from run to run, so a fresh
/// `cargo run --release -- report` (which rewrites `reports/summary.json` with its own wall
/// time) leaves the generated pages valid. A summary whose `runtime_s` differs (or is absent)
/// gives the same blocks.
#[test]
fn generated_blocks_do_not_depend_on_the_wall_time() {
    let dir = root().join("reports");
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let blocks = |v: serde_json::Value| -> Vec<doc_tables::Block> {
        let r = doc_tables::Report::from_summary(&dir, v);
        doc_tables::PAGES
            .iter()
            .flat_map(|(page, build)| build(&r).unwrap_or_else(|e| panic!("{page}: {e}")))
            .collect()
    };
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut slow = v.clone();
    slow["runtime_s"] = serde_json::json!(12345.678);
    let mut none = v.clone();
    none.as_object_mut().unwrap().remove("runtime_s");
    let reference = blocks(v);
    assert_eq!(
        blocks(slow),
        reference,
        "a different wall time changes a generated block"
    );
    assert_eq!(
        blocks(none),
        reference,
        "the generated blocks read runtime_s"
    );
}
