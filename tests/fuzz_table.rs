//! Fuzzing the inertia-table reader (proptest): the shipped table and a short one written here,
//! mutated (a number replaced by an edge value, a line dropped, repeated or swapped with
//! another, a cell dropped, a header renamed, bytes that are not UTF-8 put in) and arbitrary
//! text, read through a body file naming the table, then through the mass geometry and the
//! prediction. Every input must give a body or a typed error: never a panic, never a hang
//! (each case within `CASE_SECONDS`).
//!
//! The default run tries `SHORT_CASES` cases; the long run is
//! `FUZZ_SECONDS=600 cargo test --release --test fuzz_table -- --ignored --nocapture`.
//! Failing cases are kept by proptest under `tests/fuzz_table.proptest-regressions`.

mod common;

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestRunner};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Where failing cases are kept (and replayed first by every run).
const REGRESSIONS: &str = "tests/fuzz_table.proptest-regressions";

/// A case (reading at most a few thousand rows, the geometry over its 2048-interval grid, the
/// prediction's scan) takes milliseconds to a few tenths of a second; 10 s means it hangs.
const CASE_SECONDS: f64 = 10.0;

/// Cases in the default run: a few seconds in the debug profile.
const SHORT_CASES: u32 = 200;

static PARSED: AtomicUsize = AtomicUsize::new(0);
static MODELLED: AtomicUsize = AtomicUsize::new(0);

/// A short table of the planet's kind: five rows over [0, 1].
const SHORT_TABLE: &str = "\
# a short inertia history for the fuzzer
tau,ixx,iyy,izz,ixy,ixz,iyz,hx,hy,hz
0.0,0.3322,0.3311,0.33,0.0,0.0,0.0,0,0,0
0.25,0.3323,0.3311,0.3301,0.0001,0.0,0.0,0,0,0
0.5,0.3324,0.3312,0.3302,0.0002,0.0,0.0,0,0,0
0.75,0.3325,0.3313,0.3302,0.0002,0.0001,0.0,0,0,0
1.0,0.3326,0.3313,0.3303,0.0003,0.0001,0.0,0,0,0
";

/// The body file every table is read through (the shipped planet's, naming `t.csv`).
const BODY: &str = "\
name = \"fuzz\"

[abstract]
table = \"t.csv\"

[experiment]
epsilon = 1e-5
g_norm = 1.0
horizon = 1.0
initial = { unit = [0.8, 0.4, 0.45] }
";

fn seeds() -> Vec<String> {
    let planet = std::fs::read_to_string(common::bodies_dir().join("planet_load.csv")).unwrap();
    vec![planet, SHORT_TABLE.to_owned()]
}

const EDGE: &[&str] = &[
    "0", "-0.0", "1", "-1", "1e308", "-1e308", "5e-324", "nan", "inf", "-inf", "1e20", "", "x",
    "0.5", "2", "1e-16",
];

fn exercise(dir: &std::path::Path, table: &[u8]) -> Result<(), TestCaseError> {
    let clock = Instant::now();
    std::fs::write(dir.join("t.csv"), table).unwrap();
    let origin = dir.join("fuzz.toml");
    if let Ok(body) = overturn::body::parse(BODY, &origin) {
        PARSED.fetch_add(1, Ordering::Relaxed);
        if let Ok(model) = overturn::mass_geometry::MassModel::new(&body) {
            MODELLED.fetch_add(1, Ordering::Relaxed);
            let _ = overturn::theory::adiabatic::predict(&model, &body.initial_g());
        }
    }
    let secs = clock.elapsed().as_secs_f64();
    prop_assert!(secs < CASE_SECONDS, "case took {secs} s");
    Ok(())
}

/// The byte ranges of the numbers of `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut v = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || b",\n-".contains(&b[i - 1])) {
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

/// A mutation of a seed table: (seed, what, where, where else, edge value).
fn mutated() -> impl Strategy<Value = Vec<u8>> {
    let tables = seeds();
    (
        0..tables.len(),
        0..7u8,
        any::<u32>(),
        any::<u32>(),
        0..EDGE.len(),
    )
        .prop_map(move |(t, op, a, b, e)| {
            let text = &tables[t];
            let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
            let n = lines.len();
            let (i, j) = (a as usize % n, b as usize % n);
            match op {
                0 => {
                    let nums = numbers(text);
                    let (s, u) = nums[a as usize % nums.len()];
                    return format!("{}{}{}", &text[..s], EDGE[e], &text[u..]).into_bytes();
                }
                1 => {
                    lines.remove(i);
                }
                2 => lines.insert(i, lines[i].clone()),
                3 => lines.swap(i, j),
                4 => {
                    // A cell dropped.
                    let mut cells: Vec<&str> = lines[i].split(',').collect();
                    let k = b as usize % cells.len();
                    cells.remove(k);
                    lines[i] = cells.join(",");
                }
                5 => {
                    // The header's column renamed or repeated.
                    let at = lines.iter().position(|l| l.starts_with("tau")).unwrap_or(0);
                    lines[at] =
                        lines[at].replacen("iyy", ["iyy2", "ixx", "IYY", ""][b as usize % 4], 1);
                }
                _ => {
                    let mut bytes = text.clone().into_bytes();
                    let at = a as usize % bytes.len();
                    bytes.splice(at..at, [0xff, 0xfe]);
                    return bytes;
                }
            }
            (lines.join("\n") + "\n").into_bytes()
        })
}

fn strategy() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..1024),
        "[a-z#,.0-9e+\\n-]{0,400}".prop_map(String::into_bytes),
        mutated(),
        mutated(),
    ]
}

fn run(cases: u32, seed: u64) {
    let dir = tempfile::tempdir().unwrap();
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..Config::default()
    });
    runner
        .run(&strategy(), |t| exercise(dir.path(), &t))
        .unwrap();
}

#[test]
fn fuzz_inertia_table_reader_short() {
    run(SHORT_CASES, 0);
    let parsed = PARSED.load(Ordering::Relaxed);
    eprintln!(
        "{SHORT_CASES} cases: {parsed} read, {} through the mass geometry",
        MODELLED.load(Ordering::Relaxed)
    );
    // The mutations leave many tables readable: a fuzzer that reads none tests nothing.
    assert!(parsed > 0, "no mutated table was read");
}

#[test]
#[ignore = "long: FUZZ_SECONDS (default 600) of fuzzing"]
fn fuzz_inertia_table_reader_long() {
    let seconds: f64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600.0);
    let clock = Instant::now();
    let mut round = 0u64;
    while clock.elapsed().as_secs_f64() < seconds {
        run(1000, round + 1);
        round += 1;
    }
    eprintln!(
        "fuzzed {} cases in {:.0} s ({} read, {} through the mass geometry): no panic, no case over {CASE_SECONDS} s",
        1000 * round,
        clock.elapsed().as_secs_f64(),
        PARSED.load(Ordering::Relaxed),
        MODELLED.load(Ordering::Relaxed)
    );
}
