//! The MuJoCo engine's command line in every build: without the `mujoco` feature,
//! `--engine mujoco` says how to get it; `compare --engines` takes rapier and mujoco only.
//! (The engine itself is checked in `tests/val_mujoco.rs`.)

mod common;
use common::bin;

/// Without the `mujoco` feature, `--engine mujoco` says how to get it.
#[cfg(not(feature = "mujoco"))]
#[test]
fn full_with_mujoco_in_a_build_without_it_says_how_to_get_it() {
    let o = bin()
        .args(["full", "--engine", "mujoco"])
        .arg(common::bodies_dir().join("symmetric.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("--features mujoco"), "{err}");
}

#[test]
fn compare_engines_takes_rapier_and_mujoco_only() {
    let o = bin()
        .args(["compare", "--engines", "rapier,bullet"])
        .arg(common::bodies_dir().join("symmetric.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("--engines rapier,bullet"), "{err}");
}
