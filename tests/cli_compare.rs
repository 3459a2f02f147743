//! `overturn compare`: rapier and the reduced model over a short horizon, both trajectories
//! written with their difference, and the verdict printed. (`--engines` is checked in
//! `tests/cli_mujoco.rs`.)

use std::path::Path;

mod common;
use common::bin;

#[test]
fn compare_writes_both_trajectories_and_a_verdict() {
    let out = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let o = bin()
        .args(["compare", "--t-end", "5", "--rows", "50"])
        .arg(&path)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Over 5 time units both models stay in D1 and agree closely.
    assert!(stdout.starts_with("SAME OUTCOME"), "{stdout}");
    let text = std::fs::read_to_string(out.path().join("rotor_case1_compare.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    let i = h.iter().position(|x| x == "diff").unwrap();
    let diffs: Vec<f64> = rdr
        .records()
        .map(|r| r.unwrap()[i].parse().unwrap())
        .collect();
    assert_eq!(diffs.len(), 51);
    // rapier's first-order error over 5 time units at dt = 1e-3: ~1e-5 (val_full); bound 1e-4.
    assert!(diffs.iter().all(|d| *d < 1e-4), "{diffs:?}");
}
