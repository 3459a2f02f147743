//! Runs across MPI ranks (feature `mpi`; needs `mpirun` from the MPI the binary was built
//! against): at R = 2 and 3 the tables are the bytes of the run on one machine, on the batched
//! and the rapier engines; a run whose rank is killed leaves its rows for `--resume`, which
//! finishes it to the same bytes.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_overturn")
}

fn body(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("bodies")
        .join(name)
}

/// `mpirun -n ranks overturn capture BODY ARGS --mpi --threads 1 --out OUT`.
fn mpirun(ranks: usize, body: &Path, args: &[&str], out: &Path) -> Command {
    let mut c = Command::new("mpirun");
    c.args([
        "--allow-run-as-root",
        "--oversubscribe",
        "-n",
        &ranks.to_string(),
    ])
    .arg(bin())
    .arg("capture")
    .arg(body)
    .args(["-q", "--mpi", "--threads", "1"])
    .args(args)
    .arg("--out")
    .arg(out);
    c
}

/// Waits until the durable file `partial` holds `rows` lines (two minutes at most).
fn wait_for_rows(partial: &Path, rows: usize) {
    let start = std::time::Instant::now();
    while std::fs::read_to_string(partial).map_or(0, |s| s.lines().count()) < rows {
        assert!(start.elapsed().as_secs() < 120, "no rows in 2 minutes");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

fn serial(body: &Path, args: &[&str], out: &Path) {
    let o = Command::new(bin())
        .arg("capture")
        .arg(body)
        .arg("-q")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn assert_same(name: &str, a: &Path, b: &Path, what: &str) {
    for t in ["_capture.csv", "_capture_samples.csv"] {
        let f = format!("{name}{t}");
        assert!(
            std::fs::read(a.join(&f)).unwrap() == std::fs::read(b.join(&f)).unwrap(),
            "{what}: {f} differs from the run on one machine"
        );
    }
}

#[test]
fn mpi_runs_at_2_and_3_ranks_are_the_run_on_one_machine() {
    let b = body("rotor_case1.toml");
    let args = [
        "--engine",
        "batch",
        "--samples",
        "5000",
        "--sweep",
        "eps",
        "--values",
        "4e-3,2e-3",
        "--seed",
        "7",
    ];
    let one = tempfile::tempdir().unwrap();
    serial(&b, &args, one.path());
    for ranks in [2, 3] {
        let dir = tempfile::tempdir().unwrap();
        // Small chunks, so every rank computes many.
        let mut a = args.to_vec();
        a.extend(["--mpi-chunk", "97"]);
        let o = mpirun(ranks, &b, &a, dir.path()).output().unwrap();
        assert!(
            o.status.success(),
            "R = {ranks}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_same(
            "rotor_case1",
            one.path(),
            dir.path(),
            &format!("R = {ranks}"),
        );
    }
    // rapier, at ε = 0.1 (runs of 10 time units), one sample per chunk.
    let s = body("symmetric.toml");
    let args = [
        "--engine",
        "full",
        "--samples",
        "6",
        "--eps",
        "0.1",
        "--seed",
        "2",
    ];
    let one = tempfile::tempdir().unwrap();
    serial(&s, &args, one.path());
    let dir = tempfile::tempdir().unwrap();
    let mut a = args.to_vec();
    a.extend(["--mpi-chunk", "1"]);
    let o = mpirun(3, &s, &a, dir.path()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same("symmetric", one.path(), dir.path(), "rapier, R = 3");
}

#[test]
fn an_mpi_run_killed_mid_way_resumes_to_the_same_tables() {
    let b = body("rotor_case1.toml");
    let args = [
        "--engine",
        "batch",
        "--samples",
        "40000",
        "--eps",
        "1e-3",
        "--seed",
        "3",
    ];
    let one = tempfile::tempdir().unwrap();
    serial(&b, &args, one.path());
    let dir = tempfile::tempdir().unwrap();
    let partial = dir.path().join("rotor_case1_capture_samples.csv.partial");
    let mut a = args.to_vec();
    a.extend(["--mpi-chunk", "500"]);
    let mut child = mpirun(2, &b, &a, dir.path()).spawn().unwrap();
    wait_for_rows(&partial, 2000);
    // The whole job goes down (mpirun kills its ranks with it).
    child.kill().unwrap();
    child.wait().unwrap();
    let _ = Command::new("pkill")
        .args(["-9", "-f", "capture.*--mpi-chunk 500"])
        .status();
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(!dir.path().join("rotor_case1_capture.csv").exists());
    let mut a = a.clone();
    a.push("--resume");
    let o = mpirun(2, &b, &a, dir.path()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same(
        "rotor_case1",
        one.path(),
        dir.path(),
        "killed and resumed, R = 2",
    );
}

/// The pid of the rank `rank` of a running job whose command line contains `tag`, by its
/// environment (Open MPI gives every rank `OMPI_COMM_WORLD_RANK`).
fn rank_pid(tag: &str, rank: usize) -> Option<u32> {
    let want = format!("OMPI_COMM_WORLD_RANK={rank}");
    std::fs::read_dir("/proc").ok()?.flatten().find_map(|e| {
        let pid: u32 = e.file_name().to_str()?.parse().ok()?;
        let cmd = std::fs::read(e.path().join("cmdline")).ok()?;
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        if !cmd.contains(tag) || cmd.starts_with("mpirun") {
            return None;
        }
        let env = std::fs::read(e.path().join("environ")).ok()?;
        env.split(|b| *b == 0)
            .any(|v| v == want.as_bytes())
            .then_some(pid)
    })
}

/// A rank killed with SIGKILL in the middle of a run (not the launcher: a worker, whose
/// partner waits for its chunks) ends the whole job within seconds, and `--resume` finishes it
/// to the bytes of the run on one machine.
#[test]
fn a_rank_killed_with_sigkill_ends_the_job_and_resume_finishes_it() {
    let b = body("rotor_case1.toml");
    let args = [
        "--engine",
        "batch",
        "--samples",
        "40000",
        "--eps",
        "1e-3",
        "--seed",
        "5",
    ];
    let one = tempfile::tempdir().unwrap();
    serial(&b, &args, one.path());
    let dir = tempfile::tempdir().unwrap();
    let partial = dir.path().join("rotor_case1_capture_samples.csv.partial");
    let mut a = args.to_vec();
    a.extend(["--mpi-chunk", "503"]);
    let mut child = mpirun(2, &b, &a, dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    wait_for_rows(&partial, 2000);
    let pid = rank_pid("--mpi-chunk 503", 1).expect("rank 1 of the job");
    assert!(Command::new("kill")
        .args(["-9", &pid.to_string()])
        .status()
        .unwrap()
        .success());
    // The job ends: no rank waits forever for the dead one.
    let killed = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if killed.elapsed().as_secs() > 60 {
            let _ = child.kill();
            let _ = Command::new("pkill")
                .args(["-9", "-f", "mpi-chunk 503"])
                .status();
            panic!("the job still runs 60 s after a rank was killed");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert!(
        !status.success(),
        "a job with a killed rank reported success"
    );
    eprintln!(
        "the job ended {:.1} s after the kill",
        killed.elapsed().as_secs_f64()
    );
    let _ = Command::new("pkill")
        .args(["-9", "-f", "mpi-chunk 503"])
        .status();
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(!dir.path().join("rotor_case1_capture.csv").exists());
    let mut a = a.clone();
    a.push("--resume");
    let o = mpirun(2, &b, &a, dir.path()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same(
        "rotor_case1",
        one.path(),
        dir.path(),
        "a rank killed, resumed, R = 2",
    );
}

#[test]
fn a_bad_chunk_is_refused_with_every_rank_stopped() {
    let b = body("rotor_case1.toml");
    let dir = tempfile::tempdir().unwrap();
    let o = mpirun(
        2,
        &b,
        &["--engine", "batch", "--samples", "100", "--mpi-chunk", "0"],
        dir.path(),
    )
    .output()
    .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--mpi-chunk 0: must be at least 1"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A rank that cannot set the run up (its body file missing on its node), or that would run
/// another body, ends the run at once with the rank named, and leaves no table and no lock
/// (only rows rank 0 may have computed meanwhile, for --resume): the ranks run in two
/// directories (mpirun's MPMD form with -wdir).
#[test]
fn a_rank_that_cannot_join_ends_the_run_naming_it() {
    let root = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        root.path().join("a"),
        root.path().join("b"),
        root.path().join("c"),
    );
    for d in [&a, &b, &c] {
        std::fs::create_dir_all(d).unwrap();
    }
    std::fs::copy(body("rotor_case1.toml"), a.join("body.toml")).unwrap();
    std::fs::copy(body("rotor_case2.toml"), c.join("body.toml")).unwrap();
    let out = root.path().join("out");
    for (other, expect) in [(&b, "cannot read"), (&c, "its run differs from rank 0's")] {
        let args = |dir: &Path| -> Vec<String> {
            [
                "-n",
                "1",
                "-wdir",
                &dir.display().to_string(),
                bin(),
                "capture",
                "body.toml",
                "--engine",
                "batch",
                "--samples",
                "500",
                "--eps",
                "4e-3",
                "--mpi",
                "-q",
                "--out",
                &out.display().to_string(),
            ]
            .iter()
            .map(|s| s.to_string())
            .collect()
        };
        let mut cmd = Command::new("mpirun");
        cmd.args(["--allow-run-as-root", "--oversubscribe"])
            .args(args(&a))
            .arg(":")
            .args(args(other));
        let o = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{expect}: the run succeeded");
        assert!(
            err.contains("rank 1: ") && err.contains(expect),
            "{expect}: {err}"
        );
        // Nothing that looks complete, and no lock left; rows rank 0 computed before the
        // error arrived may stay in the partial file (with their digests), for --resume.
        let left: Vec<String> = std::fs::read_dir(&out).map_or(Vec::new(), |d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        });
        assert!(
            left.iter().all(|f| f.ends_with(".partial")
                || f.ends_with(".partial.digests")
                || f.ends_with(".run")),
            "{expect}: {left:?} left in the output directory"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}
