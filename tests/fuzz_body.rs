//! Fuzzing the body-file parser and validator (proptest): arbitrary bytes, and valid bodies
//! mutated (numbers replaced by edge values, lines dropped or repeated, keys misspelt). Every
//! input must give a body or a typed error, through parsing, the mass geometry and the
//! prediction: never a panic, and never a hang (each case within `CASE_SECONDS`).
//!
//! The default run tries a few hundred cases; the long run is
//! `FUZZ_SECONDS=600 cargo test --release --test fuzz_body -- --ignored --nocapture`.
//! Failing cases are kept by proptest under `tests/fuzz_body.proptest-regressions`.

use overturn::body::parse;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, TestRunner};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

mod common;

/// Where failing cases are kept (and replayed first by every run).
const REGRESSIONS: &str = "tests/fuzz_body.proptest-regressions";

/// A case (parse, geometry over its 2048-interval grid, prediction with its 4096-point scan)
/// takes milliseconds; 10 s means it hangs.
const CASE_SECONDS: f64 = 10.0;

static PARSED: AtomicUsize = AtomicUsize::new(0);
static MODELLED: AtomicUsize = AtomicUsize::new(0);

fn exercise(text: &str) -> Result<(), TestCaseError> {
    let clock = Instant::now();
    if let Ok(body) = parse(text, Path::new("fuzz.toml")) {
        PARSED.fetch_add(1, Ordering::Relaxed);
        if let Ok(model) = overturn::mass_geometry::MassModel::new(&body) {
            MODELLED.fetch_add(1, Ordering::Relaxed);
            let g0 = body.initial_g();
            let _ = overturn::theory::adiabatic::predict(&model, &g0);
        }
    }
    let secs = clock.elapsed().as_secs_f64();
    prop_assert!(secs < CASE_SECONDS, "case took {secs} s");
    Ok(())
}

fn seeds() -> Vec<String> {
    common::shipped_bodies()
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

const EDGE: &[&str] = &[
    "0", "-0.0", "1", "-1", "1e308", "-1e308", "1e-308", "5e-324", "nan", "inf", "-inf", "1e100",
    "1e-100", "0.5", "3", "-3.5", "1e20", "\"x\"", "[]", "{}", "true",
];

/// A mutation of a valid body: the i-th number replaced by an edge value, a line dropped or
/// repeated, or a key misspelt.
fn mutated() -> impl Strategy<Value = String> {
    let bodies = seeds();
    (0..bodies.len(), any::<u32>(), 0..EDGE.len(), 0..4u8).prop_map(move |(b, pick, e, op)| {
        let text = &bodies[b];
        let lines: Vec<&str> = text.lines().collect();
        match op {
            0 => {
                // Replace the pick-th numeric literal.
                let mut out = String::new();
                let nums: Vec<(usize, usize)> = {
                    let bytes = text.as_bytes();
                    let mut v = Vec::new();
                    let mut i = 0;
                    while i < bytes.len() {
                        if bytes[i].is_ascii_digit()
                            && (i == 0
                                || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'))
                        {
                            let s = i;
                            while i < bytes.len()
                                && (bytes[i].is_ascii_digit() || b".eE+-".contains(&bytes[i]))
                            {
                                i += 1;
                            }
                            v.push((s, i));
                        } else {
                            i += 1;
                        }
                    }
                    v
                };
                if nums.is_empty() {
                    return text.clone();
                }
                let (s, t) = nums[pick as usize % nums.len()];
                out.push_str(&text[..s]);
                out.push_str(EDGE[e]);
                out.push_str(&text[t..]);
                out
            }
            1 => {
                let k = pick as usize % lines.len().max(1);
                lines
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != k)
                    .map(|(_, l)| *l)
                    .collect::<Vec<_>>()
                    .join("\n")
            }
            2 => {
                let k = pick as usize % lines.len().max(1);
                let mut v = lines.clone();
                v.insert(k, lines[k]);
                v.join("\n")
            }
            _ => {
                let k = pick as usize % lines.len().max(1);
                let mut v: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
                v[k] = v[k].replacen('=', "x =", 1);
                v.join("\n")
            }
        }
    })
}

fn strategy() -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..2048)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        "[a-z_\\[\\]={}., 0-9\"\\n-]{0,400}",
        mutated(),
    ]
}

#[test]
fn fuzz_body_parser_and_validator_short() {
    let mut runner = TestRunner::new(Config {
        cases: 300,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..Config::default()
    });
    runner.run(&strategy(), |t| exercise(&t)).unwrap();
    eprintln!(
        "300 cases: {} parsed, {} through the mass geometry",
        PARSED.load(Ordering::Relaxed),
        MODELLED.load(Ordering::Relaxed)
    );
}

#[test]
#[ignore = "long: FUZZ_SECONDS (default 600) of fuzzing"]
fn fuzz_body_parser_and_validator_long() {
    let seconds: f64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600.0);
    let clock = Instant::now();
    let mut cases = 0u64;
    let mut round = 0u64;
    while clock.elapsed().as_secs_f64() < seconds {
        let mut runner = TestRunner::new(Config {
            cases: 1000,
            rng_seed: proptest::test_runner::RngSeed::Fixed(round),
            failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
            ..Config::default()
        });
        runner.run(&strategy(), |t| exercise(&t)).unwrap();
        cases += 1000;
        round += 1;
    }
    eprintln!(
        "fuzzed {cases} cases in {:.0} s ({} parsed, {} through the mass geometry): no panic, no case over {CASE_SECONDS} s",
        clock.elapsed().as_secs_f64(),
        PARSED.load(Ordering::Relaxed),
        MODELLED.load(Ordering::Relaxed)
    );
}
