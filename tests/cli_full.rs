//! `overturn full`: a short rapier run's table (its columns, the prescribed first row), the
//! abstract kind and bad flags refused with a message, and byte-identical tables across runs
//! (rapier is deterministic).

use std::path::Path;

mod common;
use common::{bin, CSV_G_DRIFT};

#[test]
fn full_runs_a_short_horizon_and_refuses_the_abstract_kind() {
    let out = tempfile::tempdir().unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies");
    let o = bin()
        .args(["full", "--t-end", "2", "--rows", "20", "-q"])
        .arg(dir.join("rotor_case1.toml"))
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.path().join("rotor_case1_full.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    assert_eq!(
        h.iter().collect::<Vec<_>>(),
        [
            "t",
            "tau",
            "g1",
            "g2",
            "g3",
            "g_norm",
            "e",
            "action",
            "domain",
            "lw1",
            "lw2",
            "lw3",
            "lw_drift",
            "kinetic",
            "track_position",
            "track_spin"
        ]
    );
    let rows: Vec<Vec<f64>> = rdr
        .records()
        .map(|r| r.unwrap().iter().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 21);
    // The first row is the prescribed initial state: G = the body's initial point, |G| = 1.
    assert!((rows[0][5] - 1.0).abs() < CSV_G_DRIFT);
    assert_eq!(rows.last().unwrap()[0], 2.0);
    let o = bin()
        .args(["full"])
        .arg(dir.join("abstract_linear.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("abstract body") && err.contains("abstract_linear.toml"),
        "{err}"
    );
}

#[test]
fn full_rejects_bad_flags() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/symmetric.toml");
    for (args, fragment) in [
        (vec!["--dt", "1e-300"], "rapier substeps"),
        (
            vec!["--t-end", "2000"],
            "--t-end 2000: exceeds its limit 1000",
        ),
        (
            vec!["--substeps", "0"],
            "--substeps 0: must lie in [1, 1024]",
        ),
        (vec!["--dt", "1"], "--dt 1: exceeds its limit "),
        (
            vec!["--substeps", "100000"],
            "--substeps 100000: must lie in [1, 1024]",
        ),
        (vec!["--t-end=-1"], "--t-end -1"),
        (vec!["--eps", "3"], "--eps 3"),
    ] {
        let o = bin().arg("full").arg(&path).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(fragment),
            "{args:?}: {fragment:?} not in {err}"
        );
    }
}

/// rapier runs are deterministic: two runs of the same body give byte-identical CSVs.
#[test]
fn full_csvs_are_identical_across_runs() {
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let run = || {
        let out = tempfile::tempdir().unwrap();
        let o = bin()
            .args(["full", "-q", "--t-end", "2", "--rows", "10"])
            .arg(&body)
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(out.path().join("rotor_case1_full.csv")).unwrap()
    };
    assert!(run() == run(), "rapier runs differ");
}

/// The largest tracking a link may show over two time units at the default step (the arm
/// measured 5e-8 in position and 1e-6 rad over 300 time units): a link on the wrong side of its
/// joint or turned the wrong way would be off by O(0.1).
const LINK_TRACK: f64 = 1e-4;

/// A body with links: the joints table beside the others, a row per link and sample with its
/// joint's kind, both errors small, and no joints table for a body without links.
#[test]
fn full_writes_the_links_joint_tracking() {
    let out = tempfile::tempdir().unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies");
    let o = bin()
        .args(["full", "--t-end", "2", "--rows", "4"])
        .arg(dir.join("arm.toml"))
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("link angles"), "{stdout}");
    let text = std::fs::read_to_string(out.path().join("arm_full_joints.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    assert_eq!(
        rdr.headers().unwrap().iter().collect::<Vec<_>>(),
        ["t", "tau", "link", "joint", "position_error", "angle_error"]
    );
    let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 2 * 5);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(&r[2], ["upper_arm", "forearm"][i % 2]);
        assert_eq!(&r[3], "revolute");
        for k in [4, 5] {
            let e: f64 = r[k].parse().unwrap();
            assert!((0.0..=LINK_TRACK).contains(&e), "{r:?}");
        }
    }
    assert!(out
        .path()
        .join("arm_full_joints.csv.provenance.toml")
        .exists());
    let o = bin()
        .args(["full", "--t-end", "1", "--rows", "2", "-q"])
        .arg(dir.join("symmetric.toml"))
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(!out.path().join("symmetric_full_joints.csv").exists());
}
