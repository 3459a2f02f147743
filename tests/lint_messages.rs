//! The messages a person reads, checked at their source: no `#[error]` format and no format
//! string outside the tests shows a value through Rust's `Debug` (`{x:?}`), which prints
//! `Some(…)`, `None`, `{ … }`, escaped strings and every digit of a float. A `Debug` format
//! that writes an exact value into a file (an identity, a provenance field, a model written for
//! MuJoCo) rather than a message carries the comment `exact:` on its line or at most `MARK_REACH` lines above it.
//! The messages themselves are checked by `common::messages::unreadable` in the fuzz and fault
//! tests.

mod common;

use common::messages::{unreadable, LINE_MAX};
use std::path::{Path, PathBuf};

/// The marker of a `Debug` format that writes an exact value, not a message.
const EXACT: &str = "exact:";

/// How many lines above a `Debug` format its `exact:` comment may stand.
const MARK_REACH: usize = 3;

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The lines of `text` outside its unit tests (a `#[cfg(test)]` module runs to the end of the
/// file in this crate's layout) and outside comments, numbered from 1.
fn code_lines(text: &str) -> Vec<(usize, &str)> {
    let lines: Vec<&str> = text.lines().collect();
    let end = lines
        .windows(2)
        .position(|w| w[0].trim() == "#[cfg(test)]" && w[1].trim_start().starts_with("mod "))
        .unwrap_or(lines.len());
    lines[..end]
        .iter()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .map(|(i, l)| (i + 1, *l))
        .collect()
}

/// Whether `line` formats a value through `Debug`.
fn debug_format(line: &str) -> bool {
    line.contains(":?}") || line.contains(":#?}")
}

/// Internal invariants (`assert!`, `debug_assert!`, `unreachable!`, `panic!`, `expect`) state
/// what cannot happen; they are not messages about input.
fn invariant(line: &str) -> bool {
    ["assert", "unreachable!", "panic!", ".expect("]
        .iter()
        .any(|m| line.contains(m))
}

#[test]
fn no_message_is_formatted_through_debug() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&root, &mut files);
    let mut found = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let all: Vec<&str> = text.lines().collect();
        for (n, line) in code_lines(&text) {
            // The marker on the line or on one of the `MARK_REACH` lines before it (a format
            // string rustfmt puts a line or two below its comment).
            let marked = all[n.saturating_sub(1 + MARK_REACH)..n]
                .iter()
                .any(|l| l.contains(EXACT));
            if debug_format(line) && !marked && !invariant(line) {
                found.push(format!(
                    "{}:{n}: {}",
                    f.strip_prefix(&root).unwrap().display(),
                    line.trim()
                ));
            }
        }
    }
    assert!(
        found.is_empty(),
        "{} Debug formats in messages (write the value for a person, with overturn::text, or mark an exact value with `{EXACT}`):\n{}",
        found.len(),
        found.join("\n")
    );
}

#[test]
fn the_message_check_finds_what_it_looks_for() {
    assert_eq!(unreadable("mass -1 must be positive"), None);
    assert_eq!(unreadable("dt = 1e308: must be finite"), None);
    assert_eq!(unreadable("at /tmp/.tmp123456789/x.toml line 3"), None);
    assert!(unreadable("mass Some(-1.0) is negative").is_some());
    assert!(unreadable("from the extension None").is_some());
    assert!(unreadable("Options { dt: 1 }").is_some());
    assert!(unreadable("|G| = 0.9999999999999999").is_some());
    assert!(unreadable("x = 1.2345678e-9").is_some());
    assert_eq!(unreadable("x = 1.234568e-9"), None);
    assert!(unreadable(&"y".repeat(LINE_MAX + 1)).is_some());
}
