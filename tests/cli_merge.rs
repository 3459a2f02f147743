//! `overturn merge` as a user meets it (the shard mechanics in depth are tests/shards.rs): a
//! folder of capture shards merged into the run's own `--out`, the same bytes as the run on one
//! machine, its sidecars the run's with the split recorded; shard files in any order into
//! another `--out`; an overturn-time run's statistics printed as the run prints them; an
//! incomplete, duplicated, foreign, missing or non-shard input refused naming it with nothing
//! written; `--help` lists the arguments.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{bin, bodies_dir, sidecar};

/// The capture run split into shards: 40 batched Sobol starts in 4 replicas.
const CAPTURE: [&str; 9] = [
    "--engine",
    "batch",
    "--samples",
    "40",
    "--replicas",
    "4",
    "--eps",
    "4e-3",
    "-q",
];

/// `overturn capture rotor_case1 CAPTURE… EXTRA… --out OUT`, asserted to succeed.
fn capture(extra: &[&str], out: &Path) {
    let o = bin()
        .arg("capture")
        .arg(bodies_dir().join("rotor_case1.toml"))
        .args(CAPTURE)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `overturn merge ARGS…`.
fn merge(args: &[&Path]) -> Output {
    bin().arg("merge").args(args).output().unwrap()
}

/// The CSV tables (not shards) in `dir`.
fn tables_in(dir: &Path) -> Vec<String> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<String> = rd
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv") && !n.contains(".shard-"))
        .collect();
    v.sort();
    v
}

#[test]
fn merge_writes_the_run_on_one_machine_into_its_out() {
    let tmp = tempfile::tempdir().unwrap();
    let (shards, one) = (tmp.path().join("shards"), tmp.path().join("one"));
    for i in 0..3 {
        capture(&["--shard", &format!("{i}/3")], &shards);
    }
    capture(&[], &one);
    assert!(tables_in(&shards).is_empty(), "a shard wrote the tables");

    // The folder given alone: the tables go to the --out of the shards' command line.
    let o = merge(&[&shards]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let names = ["rotor_case1_capture.csv", "rotor_case1_capture_samples.csv"];
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.ends_with(&format!(
            "wrote {} and {}\n",
            shards.join(names[1]).display(),
            shards.join(names[0]).display()
        )),
        "{stdout}"
    );
    assert_eq!(tables_in(&shards), names);
    for n in names {
        let (merged, single) = (shards.join(n), one.join(n));
        assert!(
            std::fs::read(&merged).unwrap() == std::fs::read(&single).unwrap(),
            "{n} differs from the run on one machine"
        );
        // The sidecar is the run's (the capture's command line, without the shard), with
        // the split recorded.
        let (m, s) = (sidecar(&merged), sidecar(&single));
        let line = m["command_line"].as_str().unwrap();
        assert!(
            line.starts_with("overturn capture ") && !line.contains("--shard"),
            "{n}: {line}"
        );
        assert_eq!(m["settings"]["command"].as_str(), Some("capture"), "{n}");
        assert_eq!(
            m["resolved"]["split"].as_str(),
            Some("merged from 3 shards"),
            "{n}"
        );
        for k in ["rows", "table_fnv1a64"] {
            assert_eq!(m[k], s[k], "{n}: {k}");
        }
    }
    // 40 samples, one summary row.
    let rows = |n: &str| {
        csv::Reader::from_path(shards.join(n))
            .unwrap()
            .records()
            .count()
    };
    assert_eq!((rows(names[0]), rows(names[1])), (1, 40));

    // The shard files themselves, in another order, into another --out: the same bytes.
    let mut files: Vec<PathBuf> = (0..3)
        .map(|i| shards.join(format!("rotor_case1_capture.shard-{i}-of-3.csv")))
        .collect();
    files.reverse();
    let elsewhere = tmp.path().join("elsewhere");
    let mut args: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let out_flag = Path::new("--out");
    args.extend([out_flag, &elsewhere]);
    let o = merge(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for n in names {
        assert!(
            std::fs::read(elsewhere.join(n)).unwrap() == std::fs::read(one.join(n)).unwrap(),
            "{n} (files in reverse order) differs"
        );
    }
}

/// An overturn-time run: the merge prints its statistics as the run on one machine does
/// (without the run's time) and writes the same two tables.
#[test]
fn merge_of_overturn_time_shards_prints_the_runs_statistics() {
    let tmp = tempfile::tempdir().unwrap();
    let (shards, one) = (tmp.path().join("shards"), tmp.path().join("one"));
    let run = |extra: &[&str], out: &Path| {
        let o = bin()
            .arg("overturn-times")
            .arg(bodies_dir().join("symmetric.toml"))
            .args(["--samples", "12", "--eps", "4e-3"])
            .args(extra)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    for i in 0..2 {
        run(&["-q", "--shard", &format!("{i}/2")], &shards);
    }
    let single = run(&[], &one);
    let o = merge(&[&shards]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let merged = String::from_utf8_lossy(&o.stdout);
    let (m, s) = (
        merged.lines().next().unwrap(),
        single.lines().next().unwrap(),
    );
    assert!(m.starts_with("ε = 4e-3: 12 of 12 crossed;"), "{m}");
    assert!(s.starts_with(&format!("{m}; ")), "merge: {m}\nrun: {s}");
    for n in [
        "symmetric_overturn_samples.csv",
        "symmetric_overturn_summary.csv",
    ] {
        assert!(
            std::fs::read(shards.join(n)).unwrap() == std::fs::read(one.join(n)).unwrap(),
            "{n} differs from the run on one machine"
        );
        assert_eq!(
            sidecar(&shards.join(n))["settings"]["command"].as_str(),
            Some("overturn-times")
        );
    }
}

#[test]
fn merge_refuses_bad_input_naming_it_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let shards = tmp.path().join("shards");
    for i in 0..2 {
        capture(&["--shard", &format!("{i}/2")], &shards);
    }
    let shard = |i: usize| shards.join(format!("rotor_case1_capture.shard-{i}-of-2.csv"));
    // A shard of another run (another seed), and a table that is no shard.
    let foreign = tmp.path().join("foreign");
    capture(&["--seed", "2", "--shard", "1/2"], &foreign);
    let single = tmp.path().join("single");
    capture(&[], &single);
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let missing = tmp.path().join("no/such/shard.csv");
    let out = tmp.path().join("out");
    let (s0, s1) = (shard(0), shard(1));
    let foreign_shard = foreign.join("rotor_case1_capture.shard-1-of-2.csv");
    let table = single.join("rotor_case1_capture.csv");
    let cases: Vec<(Vec<&Path>, Vec<String>)> = vec![
        (
            vec![&s0],
            vec![
                "1 of 2 shards are missing (shards 1)".into(),
                "sample indices 20..40".into(),
                "nothing was written".into(),
            ],
        ),
        (
            vec![&s0, &s0, &s1],
            vec![format!(
                "shard 0 is given twice: {} and {}",
                s0.display(),
                s0.display()
            )],
        ),
        (
            vec![&s0, &foreign_shard],
            vec![
                format!("{}: belongs to another run", foreign_shard.display()),
                "--seed: 1 in the run, 2 in this shard".into(),
            ],
        ),
        (
            vec![&table],
            vec![format!("{}: not a shard file", table.display())],
        ),
        (
            vec![&empty],
            vec![format!("no shard files in {}", empty.display())],
        ),
        (vec![&missing], vec![missing.display().to_string()]),
    ];
    for (paths, fragments) in cases {
        let mut args = paths.clone();
        let out_flag = Path::new("--out");
        args.extend([out_flag, &out]);
        let o = merge(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{paths:?}: {err}");
        assert!(!err.contains("panicked"), "{paths:?}: {err}");
        for f in fragments {
            assert!(err.contains(&f), "{paths:?}: {f:?} not in {err}");
        }
        assert!(tables_in(&out).is_empty(), "{paths:?}: tables written");
    }
    // No shard at all: the parser's usage error.
    let o = bin().arg("merge").output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("<SHARDS>"), "{err}");
}

#[test]
fn merge_help_names_its_arguments() {
    let o = bin().args(["merge", "--help"]).output().unwrap();
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for flag in [
        "<SHARDS>...",
        "--out <OUT>",
        "default: the --out of the shards",
    ] {
        assert!(help.contains(flag), "{flag} not in\n{help}");
    }
}
