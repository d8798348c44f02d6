//! Reading a TOML config: which keys it sets (for messages and the operating point) and its
//! errors as one line naming the field.

use crate::error::Error;

/// Keys a config sets: bookkeeping for error messages and the operating point, not an input.
/// Any two compare equal, so that a round trip through TOML compares the inputs only.
#[derive(Debug, Clone, Default)]
pub struct KeySet(pub Vec<String>);

impl PartialEq for KeySet {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl KeySet {
    /// Whether `key` is among the keys.
    pub fn contains(&self, key: &str) -> bool {
        self.0.iter().any(|k| k == key)
    }
}

/// Turns a TOML error into one line naming the field.
pub(super) fn toml_error(text: &str, e: &toml::de::Error) -> Error {
    let msg = e.message().lines().next().unwrap_or("").to_string();
    let pos = e.span().map(|sp| floor_char_boundary(text, sp.start));
    // The `[table]` header above the error, if any, prefixes the field name.
    let table = pos.and_then(|p| {
        text[..p]
            .lines()
            .rev()
            .map(str::trim)
            .find(|l| l.starts_with('['))
            .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string())
    });
    let qualify = |name: &str| match &table {
        Some(t) if !t.is_empty() && name != "config" => format!("{t}.{name}"),
        _ => name.to_string(),
    };
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        let name = rest.split('`').next().unwrap_or("?");
        return Error::bad(qualify(name), "unknown field");
    }
    let field = pos
        .and_then(|p| {
            let line_start = text[..p].rfind('\n').map(|i| i + 1).unwrap_or(0);
            let line = text[line_start..].lines().next()?;
            let key = line.split('=').next()?.trim();
            (!key.is_empty() && line.contains('=')).then(|| key.to_string())
        })
        .unwrap_or_else(|| "config".to_string());
    let msg = msg
        .split(", expected one of")
        .next()
        .unwrap_or("")
        .to_string();
    Error::bad(
        qualify(&field),
        if msg.is_empty() {
            "malformed TOML".into()
        } else {
            msg
        },
    )
}

/// The largest char boundary of `text` at or below byte `i`.
fn floor_char_boundary(text: &str, i: usize) -> usize {
    let mut i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}
