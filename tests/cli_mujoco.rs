//! The MuJoCo engine's command line in every build: without the `mujoco` feature,
//! `--engine mujoco` and `evidence --full-engine mujoco` say how to get it; `compare --engines`
//! takes rapier and mujoco only; with it, `evidence` and a paired `capture` run MuJoCo. (The
//! engine itself is checked in `tests/val_mujoco.rs`.)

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

/// `overturn evidence --quick --full-engine mujoco --out OUT` on the shipped bodies.
fn quick_mujoco_evidence(out: &std::path::Path) -> std::process::Output {
    bin()
        .args(["evidence", "--quick", "--full-engine", "mujoco", "--out"])
        .arg(out)
        .arg("--bodies")
        .arg(common::bodies_dir())
        .output()
        .unwrap()
}

/// Without the `mujoco` feature, `evidence --full-engine mujoco` says how to get it.
#[cfg(not(feature = "mujoco"))]
#[test]
fn evidence_with_mujoco_in_a_build_without_it_says_how_to_get_it() {
    let out = tempfile::tempdir().unwrap();
    let o = quick_mujoco_evidence(out.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("--full-engine mujoco"), "{err}");
    assert!(err.contains("--features mujoco"), "{err}");
}

/// A CSV file's rows as records, and the index of a column.
#[cfg(feature = "mujoco")]
fn table(path: &std::path::Path) -> (csv::StringRecord, Vec<csv::StringRecord>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().clone();
    (header, r.records().map(|x| x.unwrap()).collect())
}

#[cfg(feature = "mujoco")]
fn cell<'a>(t: &'a (csv::StringRecord, Vec<csv::StringRecord>), row: usize, name: &str) -> &'a str {
    let c =
        t.0.iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"));
    &t.1[row][c]
}

/// `evidence --quick --full-engine mujoco`: MuJoCo's ensemble in `mujoco/`, a row whose engine
/// is mujoco, MuJoCo at its ensemble step ending every one of the 32 starts where the batched
/// reduced model does, and the MuJoCo version in the capture run's provenance and summary.
#[cfg(feature = "mujoco")]
#[test]
fn evidence_takes_mujoco_as_its_full_engine() {
    let out = tempfile::tempdir().unwrap();
    let o = quick_mujoco_evidence(out.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ev = table(&out.path().join("evidence.csv"));
    assert_eq!(cell(&ev, 0, "engine"), "mujoco");
    assert_eq!(cell(&ev, 0, "pairs"), "32");
    assert_eq!(cell(&ev, 0, "same_final"), "32");
    assert_eq!(cell(&ev, 0, "full_failed"), "0");
    let run = out.path().join("mujoco/eps_2e-2/symmetric_capture.csv");
    let summary = table(&run);
    let version = overturn::mujoco::version().unwrap();
    assert!(
        cell(&summary, 0, "integrator").starts_with(&format!("MuJoCo {version} RK4, dt = 1e-1")),
        "{}",
        cell(&summary, 0, "integrator")
    );
    let side = std::fs::read_to_string(run.with_extension("csv.provenance.toml")).unwrap();
    assert!(side.contains(&format!("mujoco = \"{version}\"")), "{side}");
}

/// `capture --engine mujoco --paired`: the reduced model on the same starts and the agreement
/// table, every start ending where DOP853 ends it at MuJoCo's ensemble step.
#[cfg(feature = "mujoco")]
#[test]
fn a_paired_mujoco_capture_writes_the_agreement() {
    let out = tempfile::tempdir().unwrap();
    let o = bin()
        .args([
            "capture",
            "--engine",
            "mujoco",
            "--paired",
            "--eps",
            "2e-2",
            "--samples",
            "8",
        ])
        .arg(common::bodies_dir().join("rotor_case1.toml"))
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let paired = table(&out.path().join("rotor_case1_capture_paired.csv"));
    assert_eq!(cell(&paired, 0, "n"), "8");
    assert_eq!(cell(&paired, 0, "same_final"), "8");
}
