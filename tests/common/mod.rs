//! Helpers shared by the integration tests.
#![allow(dead_code)]

use overturn::body::{load, Body};
use std::path::{Path, PathBuf};

/// The `bodies/` folder of the repository.
pub fn bodies_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies")
}

/// Every shipped body file, sorted; at least the five the README lists.
pub fn shipped_bodies() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(bodies_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 5, "expected the shipped bodies, found {v:?}");
    v
}

/// A shipped body by file name, loaded and validated.
pub fn shipped(name: &str) -> Body {
    load(&bodies_dir().join(name)).unwrap()
}
