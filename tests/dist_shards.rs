//! A run split into shards and merged: the same bytes as the run on one machine for any
//! number of shards and any order of the files, on the batched and the rapier engines and for
//! overturn times; missing, duplicated, foreign and corrupt shards refused with nothing written;
//! a shard started again continues its partial file; the shard taken from the scheduler's
//! variables.

mod common;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_overturn"))
}

fn body(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("bodies")
        .join(name)
}

/// `overturn capture BODY ARGS… --out OUT [EXTRA…]`, asserted to succeed.
fn capture(body: &Path, args: &[&str], out: &Path, extra: &[&str]) {
    let o = bin()
        .arg("capture")
        .arg(body)
        .args(["-q"])
        .args(args)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "capture {args:?} {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `overturn merge PATHS… --out OUT`: (exit code, stderr).
fn merge(paths: &[PathBuf], out: &Path) -> (Option<i32>, String) {
    let o = bin()
        .arg("merge")
        .arg("-q")
        .args(paths)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

const TABLES: [&str; 2] = ["_capture.csv", "_capture_samples.csv"];

fn assert_same_tables(name: &str, a: &Path, b: &Path, what: &str) {
    for t in TABLES {
        let f = format!("{name}{t}");
        let (x, y) = (
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
        );
        assert!(x == y, "{what}: {f} differs from the run on one machine");
    }
}

/// The shard files of `count` shards in `dir`, in a scrambled order.
fn shard_files(dir: &Path, name: &str, count: usize) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = (0..count)
        .map(|i| dir.join(format!("{name}_capture.shard-{i}-of-{count}.csv")))
        .collect();
    v.reverse();
    if v.len() > 2 {
        v.swap(0, 1);
    }
    v
}

#[test]
fn merged_shards_are_the_run_on_one_machine() {
    let b = body("rotor_case1.toml");
    // Two points, Sobol starts, N not a multiple of the chunk, the batch or the shard count.
    let args = [
        "--engine",
        "batch",
        "--samples",
        "4500",
        "--sweep",
        "eps",
        "--values",
        "4e-3,2e-3",
        "--sampling",
        "sobol",
        "--seed",
        "3",
    ];
    let serial = tempfile::tempdir().unwrap();
    capture(&b, &args, serial.path(), &[]);
    for count in [1usize, 2, 3, 7] {
        let dir = tempfile::tempdir().unwrap();
        // Shards in reverse order of their index.
        for i in (0..count).rev() {
            capture(&b, &args, dir.path(), &["--shard", &format!("{i}/{count}")]);
        }
        let out = tempfile::tempdir().unwrap();
        let (code, err) = merge(&shard_files(dir.path(), "rotor_case1", count), out.path());
        assert_eq!(code, Some(0), "{count} shards: {err}");
        assert_same_tables(
            "rotor_case1",
            serial.path(),
            out.path(),
            &format!("{count} shards"),
        );
        // The provenance differs in the output directory of the command line and in the
        // record of the split only.
        let side = |d: &Path| {
            std::fs::read_to_string(d.join("rotor_case1_capture.csv.provenance.toml"))
                .unwrap()
                .lines()
                .filter(|l| !l.starts_with("command_line") && !l.starts_with("out ="))
                .map(str::to_owned)
                .collect::<Vec<_>>()
        };
        let (a, m) = (side(serial.path()), side(out.path()));
        let extra: Vec<&String> = m.iter().filter(|l| !a.contains(l)).collect();
        assert_eq!(extra, [&format!("split = \"merged from {count} shards\"")]);
        assert!(a.iter().all(|l| m.contains(l)), "{a:?}\n{m:?}");
    }
}

#[test]
fn merged_rapier_shards_are_the_run_on_one_machine() {
    let b = body("symmetric.toml");
    // rapier at ε = 0.1: runs of 10 time units.
    let args = [
        "--engine",
        "full",
        "--samples",
        "5",
        "--eps",
        "0.1",
        "--seed",
        "2",
    ];
    let serial = tempfile::tempdir().unwrap();
    capture(&b, &args, serial.path(), &[]);
    let dir = tempfile::tempdir().unwrap();
    for i in [2, 0, 1] {
        capture(&b, &args, dir.path(), &["--shard", &format!("{i}/3")]);
    }
    let (code, err) = merge(&[dir.path().to_path_buf()], dir.path());
    assert_eq!(code, Some(0), "{err}");
    assert_same_tables("symmetric", serial.path(), dir.path(), "rapier, 3 shards");
}

#[test]
fn incomplete_duplicated_foreign_and_corrupt_shards_are_refused() {
    let b = body("rotor_case1.toml");
    let args = ["--engine", "batch", "--samples", "1000", "--eps", "4e-3"];
    let dir = tempfile::tempdir().unwrap();
    for i in [0, 2, 3] {
        capture(&b, &args, dir.path(), &["--shard", &format!("{i}/5")]);
    }
    let out = tempfile::tempdir().unwrap();
    let nothing_written = |out: &Path| {
        assert!(
            std::fs::read_dir(out).unwrap().next().is_none(),
            "files written"
        );
    };
    // Missing 1 and 4: their ranges named.
    let (code, err) = merge(&[dir.path().to_path_buf()], out.path());
    assert_eq!(code, Some(1));
    assert!(
        err.contains("2 of 5 shards are missing") && err.contains("200..400, 800..1000"),
        "{err}"
    );
    nothing_written(out.path());
    capture(&b, &args, dir.path(), &["--shard", "1/5"]);
    capture(&b, &args, dir.path(), &["--shard", "4/5"]);
    // The same shard twice.
    let copy = dir.path().join("copy_capture.shard-2-of-5.csv");
    std::fs::copy(
        dir.path().join("rotor_case1_capture.shard-2-of-5.csv"),
        &copy,
    )
    .unwrap();
    let (code, err) = merge(&[dir.path().to_path_buf()], out.path());
    assert_eq!(code, Some(1));
    assert!(err.contains("shard 2 is given twice"), "{err}");
    nothing_written(out.path());
    std::fs::remove_file(&copy).unwrap();
    // A shard of another run (another seed).
    let other = tempfile::tempdir().unwrap();
    capture(&b, &args, other.path(), &["--shard", "3/5", "--seed", "9"]);
    let mut files = shard_files(dir.path(), "rotor_case1", 5);
    files.retain(|f| !f.ends_with("rotor_case1_capture.shard-3-of-5.csv"));
    files.push(other.path().join("rotor_case1_capture.shard-3-of-5.csv"));
    let (code, err) = merge(&files, out.path());
    assert_eq!(code, Some(1));
    // Only the setting that differs, by its flag (no dump of the run's options).
    assert!(
        err.contains("belongs to another run: --seed: ") && err.contains(", 9 in this shard"),
        "{err}"
    );
    assert!(!err.contains("Options") && !err.contains(';'), "{err}");
    nothing_written(out.path());
    // A changed row (an edited start; a flipped domain is refused the same way): refused by its
    // digest, naming the file, the line and the row.
    let f = dir.path().join("rotor_case1_capture.shard-1-of-5.csv");
    let good = std::fs::read_to_string(&f).unwrap();
    let data: Vec<usize> = good
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#') && !l.starts_with("epsilon"))
        .map(|(i, _)| i)
        .collect();
    let target = data[10];
    let altered = common::with_field_changed(&good, target, 4, |l0| {
        format!("{:?}", l0.parse::<f64>().unwrap() + 1e-9)
    });
    std::fs::write(&f, altered).unwrap();
    let (code, err) = merge(&[dir.path().to_path_buf()], out.path());
    assert_eq!(code, Some(1));
    assert!(
        err.contains("rotor_case1_capture.shard-1-of-5.csv")
            && err.contains(&format!(
                "line {} (row 11) is not the row written there",
                target + 1
            )),
        "{err}"
    );
    nothing_written(out.path());
    std::fs::write(&f, &good).unwrap();
    // A shard that lost rows.
    let text = std::fs::read_to_string(&f).unwrap();
    let cut: String = text
        .lines()
        .take(text.lines().count() - 7)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&f, cut).unwrap();
    let (code, err) = merge(&[dir.path().to_path_buf()], out.path());
    assert_eq!(code, Some(1));
    assert!(
        err.contains("holds 193 rows") && err.contains("must hold 200"),
        "{err}"
    );
    nothing_written(out.path());
    // Not a shard at all.
    std::fs::write(&f, "epsilon,index\n0.004,1\n").unwrap();
    let (code, err) = merge(std::slice::from_ref(&f), out.path());
    assert_eq!(code, Some(1));
    assert!(err.contains("not a shard file"), "{err}");
}

#[test]
fn a_shard_started_again_continues_its_partial_file() {
    let b = body("rotor_case1.toml");
    let args = ["--engine", "batch", "--samples", "9000", "--eps", "4e-3"];
    let dir = tempfile::tempdir().unwrap();
    capture(&b, &args, dir.path(), &["--shard", "1/2"]);
    let f = dir.path().join("rotor_case1_capture.shard-1-of-2.csv");
    let whole = std::fs::read(&f).unwrap();
    // As if killed: the file still partial, its last rows gone and one cut in half.
    let text = String::from_utf8(whole.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut cut: String = lines[..lines.len() - 3000]
        .iter()
        .map(|l| format!("{l}\n"))
        .collect();
    cut.push_str(&lines[lines.len() - 3000][..20]);
    std::fs::remove_file(&f).unwrap();
    // Its digests go with it (a killed shard's partial file has them for every whole row).
    std::fs::rename(
        overturn::ensemble::durable::resume::digests_of(&f),
        overturn::ensemble::durable::resume::digests_of(
            &dir.path()
                .join("rotor_case1_capture.shard-1-of-2.csv.partial"),
        ),
    )
    .unwrap();
    std::fs::write(
        dir.path()
            .join("rotor_case1_capture.shard-1-of-2.csv.partial"),
        cut,
    )
    .unwrap();
    capture(&b, &args, dir.path(), &["--shard", "1/2"]);
    assert!(
        std::fs::read(&f).unwrap() == whole,
        "the continued shard differs"
    );
    // Started once more when complete, spelt differently (--threads): left as it is.
    capture(&b, &args, dir.path(), &["--shard", "1/2", "--threads", "1"]);
    assert!(std::fs::read(&f).unwrap() == whole);
    // A partial file of another run is not continued.
    std::fs::rename(
        &f,
        dir.path()
            .join("rotor_case1_capture.shard-1-of-2.csv.partial"),
    )
    .unwrap();
    let o = bin()
        .arg("capture")
        .arg(&b)
        .args(args)
        .args(["--seed", "5", "--shard", "1/2", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("belongs to another run: --seed: 5 in the run, "),
        "{err}"
    );
}

/// A complete shard cut short (a copy stopped half way, a full disk) is found out when the
/// shard is started again, by the merge's check of its rows, and finished from its last whole
/// row to the bytes of a shard never cut; a complete shard with a row changed is refused,
/// naming it.
#[test]
fn a_complete_shard_cut_short_is_repaired_when_started_again() {
    let b = body("rotor_case1.toml");
    let args = ["--engine", "batch", "--samples", "9000", "--eps", "4e-3"];
    let dir = tempfile::tempdir().unwrap();
    capture(&b, &args, dir.path(), &["--shard", "1/3"]);
    let f = dir.path().join("rotor_case1_capture.shard-1-of-3.csv");
    let whole = std::fs::read(&f).unwrap();
    std::fs::write(&f, &whole[..whole.len() * 2 / 3 + 7]).unwrap();
    capture(&b, &args, dir.path(), &["--shard", "1/3"]);
    assert!(
        std::fs::read(&f).unwrap() == whole,
        "the repaired shard differs"
    );
    assert!(!dir
        .path()
        .join("rotor_case1_capture.shard-1-of-3.csv.partial")
        .exists());
    // One row's first domain changed: refused, naming the file and the row.
    let text = String::from_utf8(whole.clone()).unwrap();
    let at = text.rfind(",D2,").expect("a row ending in D2");
    let mut changed = text.clone();
    changed.replace_range(at..at + 4, ",D3,");
    std::fs::write(&f, changed).unwrap();
    let o = bin()
        .arg("capture")
        .arg(&b)
        .args(args)
        .args(["--shard", "1/3", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("rotor_case1_capture.shard-1-of-3.csv: line ")
            && err.contains("digest differs"),
        "{err}"
    );
}

#[test]
fn shards_come_from_the_schedulers_variables() {
    let b = body("rotor_case1.toml");
    let args = ["--engine", "batch", "--samples", "600", "--eps", "4e-3"];
    let by_hand = tempfile::tempdir().unwrap();
    let from_env = tempfile::tempdir().unwrap();
    for i in 0..3 {
        capture(&b, &args, by_hand.path(), &["--shard", &format!("{i}/3")]);
        // A Slurm array 1-3.
        let o = bin()
            .arg("capture")
            .arg(&b)
            .arg("-q")
            .args(args)
            .args(["--shard", "slurm", "--out"])
            .arg(from_env.path())
            .env("SLURM_ARRAY_TASK_ID", (i + 1).to_string())
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // The same shard: the same rows and header but for the output directory.
        let f = format!("rotor_case1_capture.shard-{i}-of-3.csv");
        let lines = |d: &Path| -> Vec<String> {
            std::fs::read_to_string(d.join(&f))
                .unwrap()
                .replace(&d.display().to_string(), "DIR")
                .lines()
                .map(str::to_owned)
                .collect()
        };
        assert_eq!(lines(by_hand.path()), lines(from_env.path()), "{f}");
    }
    // A Kubernetes Indexed Job.
    let k8s = tempfile::tempdir().unwrap();
    let o = bin()
        .arg("capture")
        .arg(&b)
        .arg("-q")
        .args(args)
        .args(["--shard", "k8s/3", "--out"])
        .arg(k8s.path())
        .env("JOB_COMPLETION_INDEX", "2")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(k8s
        .path()
        .join("rotor_case1_capture.shard-2-of-3.csv")
        .exists());
    // Without the variables: an error naming the one missing.
    let o = bin()
        .arg("capture")
        .arg(&b)
        .args(args)
        .args(["--shard", "slurm", "--out"])
        .arg(k8s.path())
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("SLURM_ARRAY_TASK_ID is not set"));
}

/// Shards of a summaries-only run keep their rows, and the merge folds those rows (it computes
/// nothing): the same summary as the run on one machine; a row changed in a shard (a final
/// domain D2 → D3) is refused by its digest.
#[test]
fn a_summaries_only_merge_folds_the_shards_rows() {
    let b = body("rotor_case1.toml");
    let args = [
        "--engine",
        "batch",
        "--samples",
        "3000",
        "--eps",
        "4e-3",
        "--no-samples",
    ];
    let serial = tempfile::tempdir().unwrap();
    capture(&b, &args, serial.path(), &[]);
    let dir = tempfile::tempdir().unwrap();
    for i in 0..2 {
        capture(&b, &args, dir.path(), &["--shard", &format!("{i}/2")]);
    }
    let out = tempfile::tempdir().unwrap();
    let (code, err) = merge(&[dir.path().to_path_buf()], out.path());
    assert_eq!(code, Some(0), "{err}");
    let summary = |d: &Path| std::fs::read(d.join("rotor_case1_capture.csv")).unwrap();
    assert!(summary(serial.path()) == summary(out.path()));
    assert!(!out.path().join("rotor_case1_capture_samples.csv").exists());
    // One row's final domain turned from D2 into D3.
    let f = dir.path().join("rotor_case1_capture.shard-1-of-2.csv");
    let text = std::fs::read_to_string(&f).unwrap();
    let col = text
        .lines()
        .find(|l| !l.starts_with('#'))
        .and_then(|h| h.split(',').position(|c| c == "final_domain"))
        .unwrap();
    let mut done = false;
    let changed: String = text
        .lines()
        .map(|l| {
            let mut cols: Vec<&str> = l.split(',').collect();
            if !done && !l.starts_with('#') && cols.len() > col && cols[col] == "D2" {
                cols[col] = "D3";
                done = true;
            }
            format!("{}\n", cols.join(","))
        })
        .collect();
    assert!(done);
    std::fs::write(&f, changed).unwrap();
    // The merge refuses it, naming the file and the row (it used to fold the changed row into
    // the summary), and writes nothing.
    let out2 = tempfile::tempdir().unwrap();
    let (code, err) = merge(&[dir.path().to_path_buf()], out2.path());
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("rotor_case1_capture.shard-1-of-2.csv: line ")
            && err.contains("is not the row written there"),
        "{err}"
    );
    assert!(std::fs::read_dir(out2.path()).unwrap().next().is_none());
}

/// `overturn overturn-times BODY ARGS… --out OUT [EXTRA…]`, asserted to succeed.
fn overturn_times(body: &Path, args: &[&str], out: &Path, extra: &[&str]) {
    let o = bin()
        .arg("overturn-times")
        .arg(body)
        .arg("-q")
        .args(args)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "overturn-times {args:?} {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Overturn-time runs shard and merge as capture runs do: 1, 2 and 3 shards merged in a
/// scrambled order give the tables of the run on one machine byte for byte (the offsets'
/// mean and spread are summed in index order after the merge), a shard started again continues
/// its partial file, and a capture shard among them is refused.
#[test]
fn merged_overturn_time_shards_are_the_run_on_one_machine() {
    let b = body("rotor_case1.toml");
    // Two ε, N not a multiple of the parallel chunk or of the shard count.
    let args = ["--eps", "4e-3,2e-3", "--samples", "301", "--seed", "4"];
    let serial = tempfile::tempdir().unwrap();
    overturn_times(&b, &args, serial.path(), &["--threads", "1"]);
    let tables = ["_overturn_samples.csv", "_overturn_summary.csv"];
    let files = |dir: &Path, count: usize| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = (0..count)
            .map(|i| dir.join(format!("rotor_case1_overturn.shard-{i}-of-{count}.csv")))
            .collect();
        v.reverse();
        v
    };
    for count in [1usize, 2, 3] {
        let dir = tempfile::tempdir().unwrap();
        for i in (0..count).rev() {
            overturn_times(&b, &args, dir.path(), &["--shard", &format!("{i}/{count}")]);
        }
        let out = tempfile::tempdir().unwrap();
        let (code, err) = merge(&files(dir.path(), count), out.path());
        assert_eq!(code, Some(0), "{count} shards: {err}");
        for t in tables {
            let f = format!("rotor_case1{t}");
            assert!(
                std::fs::read(serial.path().join(&f)).unwrap()
                    == std::fs::read(out.path().join(&f)).unwrap(),
                "{count} shards: {f} differs from the run on one machine"
            );
        }
        let side = |d: &Path| -> Vec<String> {
            std::fs::read_to_string(d.join("rotor_case1_overturn_summary.csv.provenance.toml"))
                .unwrap()
                .lines()
                .filter(|l| {
                    !l.starts_with("command_line")
                        && !l.starts_with("out =")
                        && !l.starts_with("threads =")
                })
                .map(str::to_owned)
                .collect()
        };
        let (a, m) = (side(serial.path()), side(out.path()));
        let extra: Vec<&String> = m.iter().filter(|l| !a.contains(l)).collect();
        assert_eq!(extra, [&format!("split = \"merged from {count} shards\"")]);
        assert!(a.iter().all(|l| m.contains(l)), "{a:?}\n{m:?}");
        if count == 3 {
            // Shard 1 as if killed: partial, its last rows gone and one cut in half.
            let f = dir.path().join("rotor_case1_overturn.shard-1-of-3.csv");
            let whole = std::fs::read_to_string(&f).unwrap();
            let lines: Vec<&str> = whole.lines().collect();
            let mut cut: String = lines[..lines.len() - 150]
                .iter()
                .map(|l| format!("{l}\n"))
                .collect();
            cut.push_str(&lines[lines.len() - 150][..15]);
            std::fs::remove_file(&f).unwrap();
            std::fs::rename(
                overturn::ensemble::durable::resume::digests_of(&f),
                overturn::ensemble::durable::resume::digests_of(
                    &dir.path()
                        .join("rotor_case1_overturn.shard-1-of-3.csv.partial"),
                ),
            )
            .unwrap();
            std::fs::write(
                dir.path()
                    .join("rotor_case1_overturn.shard-1-of-3.csv.partial"),
                cut,
            )
            .unwrap();
            overturn_times(&b, &args, dir.path(), &["--shard", "1/3"]);
            assert!(
                std::fs::read_to_string(&f).unwrap() == whole,
                "the continued shard differs"
            );
            // A capture shard among them: refused, nothing written.
            let cap = ["--engine", "batch", "--samples", "301", "--eps", "4e-3"];
            capture(&b, &cap, dir.path(), &["--shard", "0/3"]);
            let out = tempfile::tempdir().unwrap();
            let mut mixed = files(dir.path(), 3);
            mixed.push(dir.path().join("rotor_case1_capture.shard-0-of-3.csv"));
            let (code, err) = merge(&mixed, out.path());
            assert_eq!(code, Some(1));
            assert!(err.contains("shard of another command"), "{err}");
            assert!(std::fs::read_dir(out.path()).unwrap().next().is_none());
        }
    }
}
