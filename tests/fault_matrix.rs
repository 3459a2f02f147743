//! The fault matrix: for each file a run reads back (an interrupted run's samples `.partial`, its
//! `.digests`, its `.run` and its lock; a complete shard) and each fault (truncated at a random
//! byte, one flipped byte in a row, two rows swapped, a row duplicated, a row of another run, an
//! empty file, a header only, the file missing), the command that reads it (`capture --resume`,
//! `merge`) either finishes with the serial run's bytes or refuses with a message naming the
//! file, and never writes a table that differs from the serial run's. The positions come from a
//! seed (`FAULT_SEED`); the table of outcomes is in docs/reliability.md.

mod common;

use common::bin;
use std::path::{Path, PathBuf};

/// Seed of the fault positions (bytes, rows).
const FAULT_SEED: u64 = 20261221;

/// A small deterministic generator for the positions (SplitMix64).
struct Positions(u64);

impl Positions {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) % n.max(1) as u64) as usize
    }
}

const TABLES: [&str; 2] = ["rotor_case1_capture.csv", "rotor_case1_capture_samples.csv"];

fn body() -> PathBuf {
    common::bodies_dir().join("rotor_case1.toml")
}

fn capture(out: &Path, seed: &str, extra: &[&str]) -> std::process::Command {
    let n = (4 * overturn::ensemble::CHUNK + 100).to_string();
    let mut c = bin();
    c.args([
        "capture", "-q", "--engine", "batch", "--eps", "1e-2", "--seed", seed,
    ])
    .args(["--samples", &n])
    .arg(body())
    .arg("--out")
    .arg(out)
    .args(extra);
    c
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// The data lines of a CSV text (not `#` comments, not the header): their indices.
fn data_lines(text: &str) -> Vec<usize> {
    let mut header = true;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#'))
        .filter(|_| !std::mem::take(&mut header))
        .map(|(i, _)| i)
        .collect()
}

/// The faults, each turning a file's bytes into other bytes (`None`: the file removed).
fn fault(name: &str, bytes: &[u8], other_row: &str, pos: &mut Positions) -> Option<Vec<u8>> {
    let text = String::from_utf8_lossy(bytes).into_owned();
    let lines: Vec<&str> = text.lines().collect();
    let rows = data_lines(&text);
    let join = |ls: &[String]| {
        ls.iter()
            .map(|l| format!("{l}\n"))
            .collect::<String>()
            .into_bytes()
    };
    let mut owned: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
    match name {
        "truncated" => Some(bytes[..pos.below(bytes.len())].to_vec()),
        "flipped byte" => {
            if rows.is_empty() {
                let mut b = bytes.to_vec();
                let i = pos.below(b.len());
                b[i] ^= 0x01;
                return Some(b);
            }
            let r = rows[pos.below(rows.len())];
            let mut l = owned[r].clone().into_bytes();
            let i = pos.below(l.len());
            // A digit for another digit, a letter for another: the row stays parseable.
            l[i] = match l[i] {
                b'0'..=b'8' => l[i] + 1,
                b'9' => b'0',
                c if c.is_ascii_alphabetic() => c ^ 0x01,
                _ => b'7',
            };
            owned[r] = String::from_utf8_lossy(&l).into_owned();
            Some(join(&owned))
        }
        "rows swapped" => {
            if rows.len() < 2 {
                return Some(bytes.to_vec());
            }
            let a = pos.below(rows.len() - 1);
            owned.swap(rows[a], rows[a + 1]);
            Some(join(&owned))
        }
        "row duplicated" => {
            if rows.is_empty() {
                return Some(bytes.to_vec());
            }
            let r = rows[pos.below(rows.len())];
            owned.insert(r, owned[r].clone());
            Some(join(&owned))
        }
        "row of another run" => {
            if rows.is_empty() {
                return Some(bytes.to_vec());
            }
            let r = rows[pos.below(rows.len())];
            owned[r] = other_row.to_owned();
            Some(join(&owned))
        }
        "empty" => Some(Vec::new()),
        "header only" => {
            let keep: Vec<String> = owned
                .iter()
                .take(rows.first().copied().unwrap_or(owned.len()))
                .cloned()
                .collect();
            Some(join(&keep))
        }
        "missing" => None,
        _ => unreachable!(),
    }
}

const FAULTS: [&str; 8] = [
    "truncated",
    "flipped byte",
    "rows swapped",
    "row duplicated",
    "row of another run",
    "empty",
    "header only",
    "missing",
];

/// Every table written equals the serial run's; the outcome "serial bytes" or "refused, named".
fn outcome(
    code: Option<i32>,
    err: &str,
    out: &Path,
    serial: &Path,
    names: &[&str],
    cell: &str,
) -> &'static str {
    for t in TABLES {
        let f = out.join(t);
        if f.exists() {
            assert!(
                std::fs::read(&f).unwrap() == std::fs::read(serial.join(t)).unwrap(),
                "{cell}: {t} differs from the serial run's"
            );
        }
    }
    match code {
        Some(0) => {
            for t in TABLES {
                assert!(out.join(t).exists(), "{cell}: exit 0 without {t}");
            }
            "serial bytes"
        }
        Some(1) => {
            assert!(
                names.iter().any(|n| err.contains(n)),
                "{cell}: refused without naming {names:?}: {err}"
            );
            "refused, named"
        }
        other => panic!("{cell}: exit {other:?}: {err}"),
    }
}

/// A capture run into `dir` killed once a chunk and its digests are on disk: its samples
/// `.partial` and `.digests` files.
fn interrupted_run(dir: &Path) -> (PathBuf, PathBuf) {
    let partial = dir.join("rotor_case1_capture_samples.csv.partial");
    let digests = overturn::ensemble::durable::resume::digests_of(&partial);
    let mut child = capture(dir, "4", &[]).spawn().unwrap();
    let start = std::time::Instant::now();
    loop {
        let n = |p: &Path| std::fs::read_to_string(p).map_or(0, |s| s.lines().count());
        if n(&digests) >= overturn::ensemble::CHUNK {
            break;
        }
        assert!(start.elapsed().as_secs() < 60, "no chunk in a minute");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(partial.exists(), "the run finished before it was killed");
    (partial, digests)
}

#[test]
fn every_fault_of_every_file_ends_in_the_serial_bytes_or_a_named_refusal() {
    let mut pos = Positions(FAULT_SEED);
    let serial = tempfile::tempdir().unwrap();
    assert!(capture(serial.path(), "4", &[]).status().unwrap().success());
    // A row of another run (another seed), for the "row of another run" fault.
    let other = tempfile::tempdir().unwrap();
    assert!(capture(other.path(), "5", &[]).status().unwrap().success());
    let other_text =
        std::fs::read_to_string(other.path().join("rotor_case1_capture_samples.csv")).unwrap();
    let other_row = other_text.lines().nth(7).unwrap().to_owned();

    // An interrupted run: killed once a chunk and its digests are on disk.
    let killed = tempfile::tempdir().unwrap();
    let (partial, digests) = interrupted_run(killed.path());

    let mut table: Vec<(String, &str, &str)> = Vec::new();
    let files = [
        ("samples .partial", partial.clone()),
        ("its .digests", digests.clone()),
        (".run", killed.path().join("rotor_case1_capture.run")),
        ("lock", killed.path().join("rotor_case1_capture.lock")),
    ];
    for (what, file) in &files {
        let name = file.file_name().unwrap().to_str().unwrap().to_owned();
        for f in FAULTS {
            let dir = tempfile::tempdir().unwrap();
            copy_dir(killed.path(), dir.path());
            let target = dir.path().join(&name);
            let bytes = std::fs::read(&target).unwrap_or_default();
            match fault(f, &bytes, &other_row, &mut pos) {
                Some(b) => std::fs::write(&target, b).unwrap(),
                None => {
                    let _ = std::fs::remove_file(&target);
                }
            }
            let o = capture(dir.path(), "4", &["--resume"]).output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            let cell = format!("{what} {f}");
            // Named: the file itself, or for its digests the samples file they check.
            let names = [
                name.as_str(),
                "rotor_case1_capture_samples.csv.partial",
                "rotor_case1_capture.run",
            ];
            let r = outcome(
                o.status.code(),
                &err,
                dir.path(),
                serial.path(),
                &names,
                &cell,
            );
            table.push((what.to_string(), f, r));
        }
    }

    // Complete shards and their merge.
    let shards = tempfile::tempdir().unwrap();
    for i in 0..3 {
        assert!(capture(shards.path(), "4", &["--shard", &format!("{i}/3")])
            .status()
            .unwrap()
            .success());
    }
    let shard = "rotor_case1_capture.shard-1-of-3.csv";
    for f in FAULTS {
        let dir = tempfile::tempdir().unwrap();
        copy_dir(shards.path(), dir.path());
        let target = dir.path().join(shard);
        let bytes = std::fs::read(&target).unwrap();
        match fault(f, &bytes, &other_row, &mut pos) {
            Some(b) => std::fs::write(&target, b).unwrap(),
            None => std::fs::remove_file(&target).unwrap(),
        }
        let out = tempfile::tempdir().unwrap();
        let o = bin()
            .arg("merge")
            .arg(dir.path())
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let cell = format!("shard {f}");
        // A missing shard is named by its index and sample range.
        let r = outcome(
            o.status.code(),
            &err,
            out.path(),
            serial.path(),
            &[shard, "(shards 1)"],
            &cell,
        );
        table.push(("shard file".to_owned(), f, r));
    }
    for (what, f, r) in &table {
        eprintln!("| {what} | {f} | {r} |");
    }
    // The rows a changed file holds are never taken: these must be refused.
    for (what, f, r) in &table {
        if what == "samples .partial"
            && [
                "flipped byte",
                "rows swapped",
                "row duplicated",
                "row of another run",
            ]
            .contains(f)
        {
            assert_eq!(*r, "refused, named", "{what} {f}");
        }
        if what == "shard file" && *f != "truncated" {
            assert_eq!(*r, "refused, named", "{what} {f}");
        }
    }
}
