//! Reading the report's CSVs in tests: rows as maps from the header's names.

use std::collections::HashMap;

/// Rows of a CSV as maps from the header's names (no quoted fields: the report's numeric
/// tables).
pub fn rows(text: &str) -> Vec<HashMap<String, String>> {
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}
