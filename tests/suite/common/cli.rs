//! The binary run as a user would, for tests that read its JSON.

use serde_json::Value;
use std::process::Command;

/// Runs `rollerscrew ARGS`, asserts exit 0 and a stdout without NaN, and parses the one JSON
/// object it prints.
pub fn json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_rollerscrew"))
        .args(args)
        .output()
        .expect("binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("UTF-8");
    assert!(!text.contains("NaN"), "{args:?} printed NaN: {text}");
    serde_json::from_str(&text).expect("one JSON object")
}
