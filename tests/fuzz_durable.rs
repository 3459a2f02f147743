//! Fuzzing the readers of the durable files (proptest): a capture run's shard files before
//! `merge`, and an interrupted run's partial samples file, its digests and its `.run` identity
//! before `capture --resume`, each mutated (a byte changed, the file cut, lines dropped,
//! repeated or swapped, a number replaced by an edge value, bytes that are not UTF-8 put in).
//! Whatever the mutation, the binary either refuses with exit code 1 and a message, or succeeds
//! with exactly the tables of the run that was never touched: a damaged file is never taken for
//! a good one, and nothing panics (exit 101), aborts (a signal) or hangs (over `CASE_SECONDS`).
//!
//! The default run tries a few dozen cases of each; the long run is
//! `FUZZ_SECONDS=300 cargo test --release --test fuzz_durable -- --ignored --nocapture`.
//! Failing cases are kept by proptest under `tests/fuzz_durable.proptest-regressions`.

mod common;

use common::bin;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestRunner};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

/// Where failing cases are kept (and replayed first by every run).
const REGRESSIONS: &str = "tests/fuzz_durable.proptest-regressions";

/// A case (a merge of 512 rows, or a resume computing at most one chunk of the batched engine)
/// takes well under a second in the debug profile; 10 s means it hangs.
const CASE_SECONDS: f64 = 10.0;

/// Cases of each target in the default run: together about half a minute in the debug profile.
const SHORT_CASES: u32 = 40;

/// The capture run every case starts from: the batched engine, a fixed seed and ε, on the
/// shipped Case I body.
const RUN: [&str; 8] = [
    "--engine",
    "batch",
    "--eps",
    "4e-3",
    "--seed",
    "7",
    "--threads",
    "1",
];

/// Samples of the sharded run (two shards of 256).
const SHARD_SAMPLES: &str = "512";

static REFUSED: AtomicUsize = AtomicUsize::new(0);
static ACCEPTED: AtomicUsize = AtomicUsize::new(0);

fn body() -> PathBuf {
    common::body_file("rotor_case1")
}

fn capture(out: &Path, samples: &str, extra: &[&str]) -> std::process::Command {
    let mut c = bin();
    c.args(["capture", "-q"])
        .arg(body())
        .args(RUN)
        .args(["--samples", samples])
        .arg("--out")
        .arg(out)
        .args(extra);
    c
}

/// The tables a capture run writes.
const TABLES: [&str; 2] = ["rotor_case1_capture.csv", "rotor_case1_capture_samples.csv"];

fn tables(dir: &Path) -> Vec<Vec<u8>> {
    TABLES
        .iter()
        .map(|t| std::fs::read(dir.join(t)).unwrap_or_default())
        .collect()
}

/// A mutation of a file's bytes.
#[derive(Debug, Clone)]
enum Mutation {
    /// The byte at this fraction of the file set to this value.
    Byte(f64, u8),
    /// The file cut at this fraction of its length.
    Cut(f64),
    /// The line at this fraction dropped.
    DropLine(f64),
    /// The line at this fraction written twice.
    RepeatLine(f64),
    /// The lines at these fractions swapped.
    SwapLines(f64, f64),
    /// The number at this fraction of the numbers replaced by an edge value.
    Number(f64, usize),
    /// Bytes that are not UTF-8 put in at this fraction.
    NotUtf8(f64),
}

const EDGE: &[&str] = &[
    "0",
    "-0.0",
    "1",
    "-1",
    "1e308",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "18446744073709551616",
    "4294967296",
    "",
    "x",
    "0x10",
    "1.0.0",
    "\"",
    ",",
];

fn at(f: f64, len: usize) -> usize {
    ((f * len as f64) as usize).min(len.saturating_sub(1))
}

fn apply(m: &Mutation, bytes: &[u8]) -> Vec<u8> {
    let mut lines: Vec<&[u8]> = bytes.split_inclusive(|b| *b == b'\n').collect();
    match m {
        Mutation::Byte(f, v) => {
            let mut b = bytes.to_vec();
            if !b.is_empty() {
                let i = at(*f, b.len());
                b[i] = *v;
            }
            b
        }
        Mutation::Cut(f) => bytes[..at(*f, bytes.len() + 1)].to_vec(),
        Mutation::DropLine(f) => {
            if !lines.is_empty() {
                lines.remove(at(*f, lines.len()));
            }
            lines.concat()
        }
        Mutation::RepeatLine(f) => {
            if !lines.is_empty() {
                let i = at(*f, lines.len());
                lines.insert(i, lines[i]);
            }
            lines.concat()
        }
        Mutation::SwapLines(f, g) => {
            if !lines.is_empty() {
                let (i, j) = (at(*f, lines.len()), at(*g, lines.len()));
                lines.swap(i, j);
            }
            lines.concat()
        }
        Mutation::Number(f, e) => {
            let text = String::from_utf8_lossy(bytes);
            let numbers: Vec<(usize, usize)> = regex_free_numbers(&text);
            if numbers.is_empty() {
                return bytes.to_vec();
            }
            let (s, t) = numbers[at(*f, numbers.len())];
            format!("{}{}{}", &text[..s], EDGE[*e % EDGE.len()], &text[t..]).into_bytes()
        }
        Mutation::NotUtf8(f) => {
            let mut b = bytes.to_vec();
            let i = at(*f, b.len() + 1);
            b.splice(i..i, [0xff, 0xfe, 0xc3]);
            b
        }
    }
}

/// The byte ranges of the numbers in `text` (digits with their sign, point and exponent).
fn regex_free_numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut v = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b".eE+-".contains(&b[i])) {
                i += 1;
            }
            v.push((s, i));
        } else {
            i += 1;
        }
    }
    v
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let f = 0.0..1.0f64;
    prop_oneof![
        (f.clone(), any::<u8>()).prop_map(|(f, v)| Mutation::Byte(f, v)),
        f.clone().prop_map(Mutation::Cut),
        f.clone().prop_map(Mutation::DropLine),
        f.clone().prop_map(Mutation::RepeatLine),
        (f.clone(), f.clone()).prop_map(|(f, g)| Mutation::SwapLines(f, g)),
        (f.clone(), 0..EDGE.len()).prop_map(|(f, e)| Mutation::Number(f, e)),
        f.prop_map(Mutation::NotUtf8),
    ]
}

/// What a case's run must be: refused with exit code 1 and a message a person can read
/// (`common::messages`), or accepted with the untouched run's tables.
fn judge(
    o: &std::process::Output,
    out: &Path,
    reference: &[Vec<u8>],
    clock: Instant,
) -> Result<(), TestCaseError> {
    let secs = clock.elapsed().as_secs_f64();
    prop_assert!(secs < CASE_SECONDS, "case took {secs} s");
    let err = String::from_utf8_lossy(&o.stderr);
    match o.status.code() {
        Some(0) => {
            ACCEPTED.fetch_add(1, Ordering::Relaxed);
            prop_assert!(
                tables(out) == reference,
                "accepted, with tables other than the untouched run's"
            );
        }
        Some(1) => {
            REFUSED.fetch_add(1, Ordering::Relaxed);
            prop_assert!(!err.trim().is_empty(), "refused without a message");
            if let Some(why) = common::messages::unreadable(&err) {
                prop_assert!(false, "{why}");
            }
            prop_assert!(
                !out.join(TABLES[1]).exists() || tables(out) == reference,
                "refused, yet a samples table was written"
            );
        }
        code => prop_assert!(false, "exit {code:?} (a panic or a signal): {err}"),
    }
    Ok(())
}

/// The sharded run: its two shard files and the tables of the same run on one machine.
struct Shards {
    _dir: tempfile::TempDir,
    files: [PathBuf; 2],
    reference: Vec<Vec<u8>>,
}

fn shards() -> &'static Shards {
    static S: OnceLock<Shards> = OnceLock::new();
    S.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let whole = dir.path().join("whole");
        assert!(capture(&whole, SHARD_SAMPLES, &[])
            .status()
            .unwrap()
            .success());
        let parts = dir.path().join("parts");
        for s in ["0/2", "1/2"] {
            assert!(capture(&parts, SHARD_SAMPLES, &["--shard", s])
                .status()
                .unwrap()
                .success());
        }
        let files = [0, 1].map(|i| parts.join(format!("rotor_case1_capture.shard-{i}-of-2.csv")));
        Shards {
            reference: tables(&whole),
            files,
            _dir: dir,
        }
    })
}

fn merge_case(which: usize, m: &Mutation) -> Result<(), TestCaseError> {
    let s = shards();
    let case = tempfile::tempdir().unwrap();
    let mut given = Vec::new();
    for (i, f) in s.files.iter().enumerate() {
        let to = case.path().join(f.file_name().unwrap());
        let bytes = std::fs::read(f).unwrap();
        let bytes = if i == which { apply(m, &bytes) } else { bytes };
        std::fs::write(&to, bytes).unwrap();
        given.push(to);
    }
    let out = case.path().join("out");
    let clock = Instant::now();
    let o = bin()
        .args(["merge", "-q"])
        .args(&given)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    judge(&o, &out, &s.reference, clock)
}

/// An interrupted run: its folder as the kill left it (the partial samples file with its
/// digests, the `.run` identity) and the tables of the uninterrupted run.
struct Interrupted {
    dir: tempfile::TempDir,
    samples: String,
    reference: Vec<Vec<u8>>,
}

/// The files of the interrupted run a case may damage.
const DURABLE: [&str; 3] = [
    "rotor_case1_capture_samples.csv.partial",
    "rotor_case1_capture_samples.csv.partial.digests",
    "rotor_case1_capture.run",
];

fn interrupted() -> &'static Interrupted {
    static I: OnceLock<Interrupted> = OnceLock::new();
    I.get_or_init(|| {
        let samples = (overturn::ensemble::CHUNK + 64).to_string();
        let whole = tempfile::tempdir().unwrap();
        assert!(capture(whole.path(), &samples, &[])
            .status()
            .unwrap()
            .success());
        let dir = tempfile::tempdir().unwrap();
        let partial = dir.path().join(DURABLE[0]);
        let digests = overturn::ensemble::durable::resume::digests_of(&partial);
        assert_eq!(digests, dir.path().join(DURABLE[1]));
        let mut child = capture(dir.path(), &samples, &[]).spawn().unwrap();
        let start = Instant::now();
        // Killed once the first chunk and its digests are on disk (or the run finished).
        loop {
            let checked = std::fs::read_to_string(&digests).map_or(0, |s| s.lines().count());
            if checked >= overturn::ensemble::CHUNK || child.try_wait().unwrap().is_some() {
                break;
            }
            assert!(start.elapsed().as_secs() < 120, "no chunk in 2 minutes");
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        child.kill().unwrap();
        child.wait().unwrap();
        assert!(
            partial.exists() && dir.path().join(DURABLE[2]).exists(),
            "the run finished before it was killed: no partial file to damage"
        );
        Interrupted {
            reference: tables(whole.path()),
            samples,
            dir,
        }
    })
}

fn resume_case(which: usize, m: &Mutation) -> Result<(), TestCaseError> {
    let run = interrupted();
    let case = tempfile::tempdir().unwrap();
    for (i, name) in DURABLE.iter().enumerate() {
        let bytes = std::fs::read(run.dir.path().join(name)).unwrap();
        let bytes = if i == which { apply(m, &bytes) } else { bytes };
        std::fs::write(case.path().join(name), bytes).unwrap();
    }
    let clock = Instant::now();
    let o = capture(case.path(), &run.samples, &["--resume"])
        .output()
        .unwrap();
    judge(&o, case.path(), &run.reference, clock)
}

fn runner(cases: u32, seed: u64) -> TestRunner {
    TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..Config::default()
    })
}

/// One round of both targets: `cases` mutations of a shard file before a merge and as many of
/// an interrupted run's files before a resume.
fn round(cases: u32, seed: u64) {
    // The runs every case starts from, made before the fuzzing so that a failure there is not
    // kept as a failing case.
    shards();
    interrupted();
    runner(cases, seed)
        .run(&(0..2usize, mutation()), |(w, m)| merge_case(w, &m))
        .unwrap();
    runner(cases, seed)
        .run(&(0..DURABLE.len(), mutation()), |(w, m)| resume_case(w, &m))
        .unwrap();
}

#[test]
fn damaged_shards_and_partial_files_are_refused_or_give_the_untouched_tables() {
    round(SHORT_CASES, 0);
    let (refused, accepted) = (
        REFUSED.load(Ordering::Relaxed),
        ACCEPTED.load(Ordering::Relaxed),
    );
    eprintln!(
        "{} cases: {refused} refused, {accepted} accepted with the untouched tables",
        2 * SHORT_CASES
    );
    // Most mutations damage data the digests cover: a run of refusals shows the readers look.
    assert!(
        refused > 0,
        "no mutation was refused: the mutations do not reach the readers"
    );
}

#[test]
#[ignore = "long: FUZZ_SECONDS (default 300) of fuzzing"]
fn damaged_durable_files_long() {
    let seconds: f64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300.0);
    let clock = Instant::now();
    let mut seed = 1;
    while clock.elapsed().as_secs_f64() < seconds {
        round(100, seed);
        seed += 1;
    }
    eprintln!(
        "fuzzed {} cases in {:.0} s: {} refused, {} accepted with the untouched tables; no panic, no case over {CASE_SECONDS} s",
        200 * (seed - 1),
        clock.elapsed().as_secs_f64(),
        REFUSED.load(Ordering::Relaxed),
        ACCEPTED.load(Ordering::Relaxed)
    );
}
