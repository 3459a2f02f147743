//! Helpers shared by the integration tests.
#![allow(dead_code)]

use overturn::body::{load, Body};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `overturn` binary of this build, for the `cli_*` and regression tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overturn"))
}

/// The `bodies/` folder of the repository.
pub fn bodies_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies")
}

/// Every shipped body file, sorted; at least the five `docs/commands.md` lists (§ `overturn
/// predict`).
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

/// A body whose parts turn the principal axes relative to the base: a ball on a 3-D curve and
/// a rotor on an oblique axis, on a box base.
pub const TURNING: &str = r#"
[base]
shape = { kind = "cuboid", half_extents = [0.5, 0.8, 1.0] }
density = 1.0

[[point_mass]]
mass = 0.15
radius = 0.05
path = { kind = "curve", x = { kind = "linear", value = 0.2, rate = 0.3 }, y = { kind = "sine", mean = 0.3, amplitude = 0.2, period = 1.3 }, z = { kind = "smootherstep", from = -0.2, to = 0.4, start = 0.0, end = 1.0 } }

[[rotor]]
mass = 0.1
radius = 0.2
half_length = 0.02
axis = [0.3, 1.0, 0.2]
position = [-0.2, -0.3, 0.1]
spin = { kind = "linear", value = 0.0, rate = 20.0 }

[experiment]
epsilon = 5e-3
g_norm = 1.0
horizon = 1.0
initial = { l = 2.0, L = 0.6 }
"#;

/// |G| along a CSV trajectory: DOP853 at rtol 1e-12 and the splitting keep it to ~1e-11 over
/// the run (`docs/reduced-model.md`, § Cost and accuracy per trajectory); the bound allows 100×.
pub const CSV_G_DRIFT: f64 = 1e-9;

/// FNV-1a 64 of bytes (the hash the sidecars give for body files); kept apart from
/// `overturn::digest::fnv1a64`, so the sidecars' hashes are checked against a second implementation.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Every file under `dir`, recursively, appended to `out`.
pub fn files_under(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// `overturn predict -q` on the body file `body` (outputs under `out`) exits 1 and its standard
/// error contains `expected`: the binary's side of a bad-input case.
pub fn predict_refuses(body: &Path, out: &Path, expected: &str) {
    let run = bin()
        .args(["predict", "-q", "--out"])
        .arg(out)
        .arg(body)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{}: {err}", body.display());
    assert!(
        err.contains(expected),
        "{}: {err} lacks {expected:?}",
        body.display()
    );
}

/// `text` with field `col` (comma-separated) of line `line` (0-based) replaced by
/// `change(field)`, every line ending in a newline: an edited row of a run's file.
pub fn with_field_changed(
    text: &str,
    line: usize,
    col: usize,
    change: impl Fn(&str) -> String,
) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| {
            if i == line {
                let mut f: Vec<String> = l.split(',').map(str::to_owned).collect();
                f[col] = change(&f[col]);
                f.join(",") + "\n"
            } else {
                format!("{l}\n")
            }
        })
        .collect()
}
