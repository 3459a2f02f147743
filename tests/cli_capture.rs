//! `overturn capture`: bad arguments refused, the samples and summary tables with their
//! provenance sidecars, byte-identical tables with 1 and 2 threads and across runs, a killed
//! run resumed (`--resume`) to the tables of an uninterrupted one, and a second writer of a
//! running capture refused.

use std::path::Path;

mod common;
use common::bin;

#[test]
fn capture_rejects_bad_arguments() {
    let body = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("bodies")
            .join(name)
    };
    for (args, file, fragment) in [
        (
            vec!["--values", "1,2"],
            "rotor_case1.toml",
            "--values needs --sweep",
        ),
        (
            vec!["--sweep", "eps"],
            "rotor_case1.toml",
            "--sweep needs --values",
        ),
        (vec!["--threads", "0"], "rotor_case1.toml", "--threads 0"),
        (
            vec!["--threads", "4294967296"],
            "rotor_case1.toml",
            "--threads 4294967296: must lie in [1, 1024]",
        ),
        (
            vec!["--threads", "1025", "--shard", "1/3"],
            "rotor_case1.toml",
            "--threads 1025: must lie in [1, 1024]",
        ),
        (vec!["--samples", "0"], "rotor_case1.toml", "--samples 0"),
        (
            vec!["--sweep", "eps", "--values", "0.5,2"],
            "rotor_case1.toml",
            "--eps 2",
        ),
        (
            vec!["--sweep", "rho", "--values", "2"],
            "symmetric.toml",
            "has no rotor",
        ),
        (
            vec!["--delta", "0.5"],
            "rotor_case1.toml",
            "must lie inside the start domain",
        ),
    ] {
        let o = bin()
            .arg("capture")
            .arg(body(file))
            .args(&args)
            .arg("--out")
            .arg(tempfile::tempdir().unwrap().path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(fragment), "{args:?}: {err}");
    }
}

/// Settings that would stop every sample (checked once, before the first chunk): refused
/// with their reason, no file left behind, and no advice to resume.
#[test]
fn settings_that_would_fail_every_sample_are_refused_before_any_file() {
    for (body, args, fragment) in [
        (
            "rotor_case1",
            &["--engine", "reduced", "--rtol", "10"][..],
            "--rtol 10: must lie in",
        ),
        (
            "rotor_case1",
            &["--engine", "rapier", "--full-dt", "1e308"][..],
            "--full-dt 1e308: exceeds its limit",
        ),
        (
            "rotor_case1",
            &["--engine", "rapier", "--full-dt", "1e-12"][..],
            "--full-dt 1e-12: rapier would take 1e15 substeps",
        ),
        (
            "abstract_linear",
            &["--engine", "rapier"][..],
            "an abstract body",
        ),
        (
            "rotor_case1",
            &["--engine", "reduced", "--eps", "1e-9"][..],
            "DOP853 would take about",
        ),
        (
            "rotor_case1",
            &["--engine", "batch", "--dt", "1e-300"][..],
            "fixed steps exceed the limit 1e10",
        ),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("o");
        let o = bin()
            .arg("capture")
            .arg(common::body_file(body))
            .args(args)
            .args(["--samples", "8", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(fragment),
            "{args:?}: {fragment:?} not in {err}"
        );
        assert!(!err.contains("--resume"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: a refused run left files");
    }
}

#[test]
fn capture_writes_samples_and_the_summary_table() {
    let out = tempfile::tempdir().unwrap();
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let o = bin()
        .args(["capture", "-q", "--samples", "20", "--eps", "4e-3"])
        .arg(&body)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = std::fs::read_to_string(out.path().join("rotor_case1_capture.csv")).unwrap();
    let header = table.lines().next().unwrap();
    for col in [
        "epsilon",
        "rho_star",
        "theta_star",
        "two_rho_over_theta",
        "case",
        "k",
        "n",
        "p12_predicted",
        "p12_measured",
        "p12_lo",
        "p12_hi",
        "p13_predicted",
        "p13_measured",
        "p13_lo",
        "p13_hi",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "{col} missing in {header}"
        );
    }
    let samples =
        std::fs::read_to_string(out.path().join("rotor_case1_capture_samples.csv")).unwrap();
    assert_eq!(samples.lines().count(), 21);
    // Every table has its provenance sidecar.
    for f in ["rotor_case1_capture.csv", "rotor_case1_capture_samples.csv"] {
        let side =
            std::fs::read_to_string(out.path().join(format!("{f}.provenance.toml"))).unwrap();
        let v: toml::Table = side.parse().unwrap();
        for key in [
            "file",
            "rows",
            "crate",
            "git_commit",
            "command_line",
            "settings",
            "body",
        ] {
            assert!(v.contains_key(key), "{f}: {key} missing in {side}");
        }
        let body = &v["body"].as_array().unwrap()[0];
        assert_eq!(body["name"].as_str(), Some("rotor_case1"));
        assert_eq!(body["fnv1a64"].as_str().map(str::len), Some(16));
        assert_eq!(v["settings"]["seed"].as_str(), Some("1"));
        assert_eq!(v["settings"]["command"].as_str(), Some("capture"));
        let unit = if f.ends_with("_samples.csv") {
            ("l0", "rad")
        } else {
            ("p12_measured", "dimensionless (probability)")
        };
        assert_eq!(v["units"][unit.0].as_str(), Some(unit.1));
    }
}

/// Same body and seed: byte-identical CSVs with 1 and 2 threads and across repeated runs, for
/// the one-at-a-time and the batched engines.
#[test]
fn capture_csvs_are_identical_with_1_and_2_threads() {
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case2.toml");
    for engine in ["reduced", "batch"] {
        let run = |threads: &str| {
            let out = tempfile::tempdir().unwrap();
            let o = bin()
                .args([
                    "capture",
                    "-q",
                    "--samples",
                    "40",
                    "--eps",
                    "4e-3",
                    "--seed",
                    "9",
                ])
                .args(["--engine", engine, "--threads", threads])
                .arg(&body)
                .arg("--out")
                .arg(out.path())
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let read = |f: &str| std::fs::read(out.path().join(f)).unwrap();
            (
                read("rotor_case2_capture_samples.csv"),
                read("rotor_case2_capture.csv"),
            )
        };
        let (a, b, c) = (run("1"), run("2"), run("2"));
        assert!(a == b, "{engine}: 1 vs 2 threads differ");
        assert!(b == c, "{engine}: repeated runs differ");
    }
}

/// A killed ensemble loses at most the chunk in flight: `--resume` finishes it, and the final
/// tables are byte-identical to those of an uninterrupted run with the same seed (even with a
/// row cut in half at the end of the partial file).
#[test]
fn capture_killed_mid_run_resumes_to_the_same_tables() {
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let n = (4 * overturn::ensemble::CHUNK + 100).to_string();
    let args = |out: &Path| {
        let mut c = bin();
        c.args([
            "capture", "-q", "--engine", "batch", "--eps", "4e-3", "--seed", "4",
        ])
        .args(["--samples", &n])
        .arg(&body)
        .arg("--out")
        .arg(out);
        c
    };
    let whole = tempfile::tempdir().unwrap();
    assert!(args(whole.path()).status().unwrap().success());

    let cut = tempfile::tempdir().unwrap();
    let partial = cut.path().join("rotor_case1_capture_samples.csv.partial");
    let mut child = args(cut.path()).spawn().unwrap();
    // Kill once at least one chunk is on disk.
    let start = std::time::Instant::now();
    loop {
        // A chunk and its digests (written after it: a kill between them leaves rows that a
        // resume does not trust, and recomputes).
        let lines = std::fs::read_to_string(&partial).map_or(0, |s| s.lines().count());
        let digests = overturn::ensemble::durable::resume::digests_of(&partial);
        let checked = std::fs::read_to_string(&digests).map_or(0, |s| s.lines().count());
        if lines > overturn::ensemble::CHUNK && checked >= overturn::ensemble::CHUNK {
            break;
        }
        assert!(
            start.elapsed().as_secs() < 120,
            "no chunk written in 2 minutes"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !cut.path().join("rotor_case1_capture.csv").exists(),
        "a summary appeared for a killed run"
    );
    // The killed process's lock file stays, its lock does not.
    let lock = cut.path().join("rotor_case1_capture.lock");
    assert!(lock.exists(), "the lock file of the killed run");
    // A row cut by the kill.
    use std::io::Write;
    std::fs::OpenOptions::new()
        .append(true)
        .open(&partial)
        .unwrap()
        .write_all(b"0.004,1.0,batch,99")
        .unwrap();
    // Without --resume the tool refuses to overwrite the interrupted run.
    let o = args(cut.path()).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    // Resumed with another setting: refused, naming that setting by its flag and nothing else.
    let o = args(cut.path())
        .args(["--resume", "--delta", "0.03"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("rotor_case1_capture.run: belongs to another run: --delta: 0.03 in the run, 0.05 in this interrupted run")
            && !err.contains(';'),
        "{err}"
    );
    // A kept row changed (its start here; a flipped domain below): refused by its digest,
    // naming the file, the line and the row.
    let kept = std::fs::read_to_string(&partial).unwrap();
    let edited = common::with_field_changed(&kept, 5, 4, |l0| {
        format!("{:?}", l0.parse::<f64>().unwrap() + 1e-9)
    });
    std::fs::write(&partial, &edited).unwrap();
    let o = args(cut.path()).arg("--resume").output().unwrap();
    assert_eq!(o.status.code(), Some(1), "an edited row resumed");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "rotor_case1_capture_samples.csv.partial: line 6 (row 5) is not the row written there"
        ),
        "{err}"
    );
    // The case: one row's first domain changed from D2 to D3.
    let at = kept
        .lines()
        .position(|l| l.contains(",D2,"))
        .expect("a row into D2");
    let flipped: String = kept
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == at {
                l.replacen(",D2,", ",D3,", 1) + "\n"
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(&partial, &flipped).unwrap();
    let o = args(cut.path()).arg("--resume").output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!(
            "line {} (row {}) is not the row written there",
            at + 1,
            at
        )),
        "{err}"
    );
    std::fs::write(&partial, &kept).unwrap();
    let o = args(cut.path()).arg("--resume").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["rotor_case1_capture_samples.csv", "rotor_case1_capture.csv"] {
        let (a, b) = (
            std::fs::read(whole.path().join(f)).unwrap(),
            std::fs::read(cut.path().join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs after resuming");
    }
    assert!(!partial.exists() && !cut.path().join("rotor_case1_capture.run").exists());
    assert!(!lock.exists(), "the lock file outlives the finished run");
}

/// One writer per run: a second `capture --resume` started while the first runs is refused at
/// once, naming the holder; the first finishes with the tables of a clean run.
#[test]
fn a_second_writer_of_a_running_capture_is_refused() {
    let body = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/rotor_case1.toml");
    let n = (4 * overturn::ensemble::CHUNK).to_string();
    let args = |out: &Path| {
        let mut c = bin();
        c.args([
            "capture", "-q", "--engine", "batch", "--eps", "2e-3", "--seed", "6",
        ])
        .args(["--samples", &n])
        .arg(&body)
        .arg("--out")
        .arg(out);
        c
    };
    let clean = tempfile::tempdir().unwrap();
    assert!(args(clean.path()).status().unwrap().success());
    let dir = tempfile::tempdir().unwrap();
    let lock = dir.path().join("rotor_case1_capture.lock");
    let mut first = args(dir.path()).spawn().unwrap();
    let start = std::time::Instant::now();
    while std::fs::read_to_string(&lock).map_or(true, |s| s.is_empty()) {
        assert!(start.elapsed().as_secs() < 60, "no lock taken in a minute");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let second = args(dir.path()).arg("--resume").output().unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(
        err.contains("held by another run") && err.contains(&format!("pid {}", first.id())),
        "{err}"
    );
    assert!(first.wait().unwrap().success(), "the first writer failed");
    for f in ["rotor_case1_capture_samples.csv", "rotor_case1_capture.csv"] {
        let (a, b) = (
            std::fs::read(clean.path().join(f)).unwrap(),
            std::fs::read(dir.path().join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs from a clean run's");
    }
    assert!(!lock.exists());
}
