//! Fuzzing the model readers (proptest): the MJCF and URDF test models and the shipped models,
//! mutated (a number replaced by an edge value, a line dropped, repeated or cut, an attribute
//! or tag renamed, an element's closing tag moved, arbitrary bytes), read through a body file
//! naming them, through `overturn model`'s description and the mass geometry. Every input must
//! give a body (or a description) or a typed error: never a panic, never a hang (each case
//! within `CASE_SECONDS`).
//!
//! The default run tries 200 cases; the long run is
//! `FUZZ_SECONDS=600 cargo test --release --test fuzz_models -- --ignored --nocapture`.
//! Failing cases are kept by proptest under `tests/fuzz_models.proptest-regressions`.

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, TestRunner};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Where failing cases are kept (and replayed first by every run).
const REGRESSIONS: &str = "tests/fuzz_models.proptest-regressions";

/// A case (reading a model of at most a few hundred elements, its mass geometry over the
/// 2048-interval grid) takes milliseconds; 10 s means it hangs.
const CASE_SECONDS: f64 = 10.0;

static READ: AtomicUsize = AtomicUsize::new(0);
static LOADED: AtomicUsize = AtomicUsize::new(0);

/// A model to mutate: its file name, text, the folder it reads includes and meshes from, and a
/// body file's schedule for it.
struct Seed {
    name: &'static str,
    text: String,
    folder: PathBuf,
    schedule: String,
}

fn seeds() -> Vec<Seed> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tests = root.join("tests/data/models");
    let bodies = root.join("bodies");
    let schedule = |toml: &Path| {
        let t = std::fs::read_to_string(toml).unwrap();
        let start = t.find("[model.schedule]").unwrap();
        let end = t[start..].find("[experiment]").unwrap() + start;
        t[start..end].to_owned()
    };
    [
        ("figure.xml", &tests, "figure.toml"),
        ("probe.xml", &tests, "probe.toml"),
        ("gripper.xml", &tests, "gripper.toml"),
        ("rover.urdf", &tests, "rover.toml"),
        ("models/arm.xml", &bodies, "arm_mjcf.toml"),
        ("models/satellite.urdf", &bodies, "satellite_urdf.toml"),
    ]
    .into_iter()
    .map(|(name, folder, toml)| Seed {
        name,
        text: std::fs::read_to_string(folder.join(name)).unwrap(),
        folder: folder.clone(),
        schedule: schedule(&folder.join(toml)),
    })
    .collect()
}

const EDGE: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "5e-324",
    "nan",
    "inf",
    "1e100",
    "0.5 0.5",
    "",
    "x",
    "1 2 3 4 5 6 7",
    "-1e-300",
];

/// A mutation of seed text: op 0 a number replaced, 1 a line dropped, 2 a line repeated, 3 the
/// text cut, 4 an attribute renamed, 5 a tag renamed, 6 a closing tag dropped.
fn mutate(text: &str, pick: u32, e: usize, op: u8) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let k = pick as usize % lines.len().max(1);
    let nth = |pattern: char| -> Option<usize> {
        let at: Vec<usize> = text.match_indices(pattern).map(|(i, _)| i).collect();
        (!at.is_empty()).then(|| at[pick as usize % at.len()])
    };
    match op {
        0 => {
            let bytes = text.as_bytes();
            let nums: Vec<(usize, usize)> = (0..bytes.len())
                .filter(|&i| {
                    bytes[i].is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_alphanumeric())
                })
                .map(|s| {
                    let mut t = s;
                    while t < bytes.len()
                        && (bytes[t].is_ascii_digit() || b".eE+-".contains(&bytes[t]))
                    {
                        t += 1;
                    }
                    (s, t)
                })
                .collect();
            match nums.get(pick as usize % nums.len().max(1)) {
                Some(&(s, t)) => format!("{}{}{}", &text[..s], EDGE[e], &text[t..]),
                None => text.to_owned(),
            }
        }
        1 => lines
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != k)
            .map(|(_, l)| *l)
            .collect::<Vec<_>>()
            .join("\n"),
        2 => {
            let mut v = lines.clone();
            v.insert(k, lines[k]);
            v.join("\n")
        }
        3 => text
            .chars()
            .take(pick as usize % text.chars().count().max(1))
            .collect(),
        4 => match nth('=') {
            Some(i) => format!("{}x{}", &text[..i], &text[i..]),
            None => text.to_owned(),
        },
        5 => match nth('<') {
            Some(i) if i + 1 < text.len() => format!("{}<q{}", &text[..i], &text[i + 1..]),
            _ => text.to_owned(),
        },
        _ => match text
            .match_indices("</")
            .nth(pick as usize % text.matches("</").count().max(1))
        {
            Some((i, _)) => {
                let end = text[i..].find('>').map_or(text.len(), |j| i + j + 1);
                format!("{}{}", &text[..i], &text[end..])
            }
            None => text.to_owned(),
        },
    }
}

fn exercise(seed: &Seed, text: &str, dir: &Path) -> Result<(), TestCaseError> {
    let clock = Instant::now();
    // The mutated model beside the seed's includes and meshes (the scratch copy of its folder).
    let ext = if seed.name.ends_with(".urdf") {
        "urdf"
    } else {
        "xml"
    };
    let model = seed.folder.join(format!("fuzz_case.{ext}"));
    std::fs::write(&model, text).unwrap();
    let report = overturn::runs::ModelReport {
        file: model.clone(),
        format: None,
        root: None,
        body_file: None,
    };
    if report.execute().is_ok() {
        READ.fetch_add(1, Ordering::Relaxed);
    }
    let body_text = format!(
        "[model]\nfile = {:?}\n\n{}\n[experiment]\nepsilon = 1e-3\ng_norm = 1.0\nhorizon = 1.0\ninitial = {{ l = 3.141592653589793, L = 0.2 }}\n",
        model.display().to_string(),
        seed.schedule
    );
    let body_path = dir.join("fuzz.toml");
    if let Ok(body) = overturn::body::parse(&body_text, &body_path) {
        if overturn::mass_geometry::MassModel::new(&body).is_ok() {
            LOADED.fetch_add(1, Ordering::Relaxed);
        }
    }
    let _ = std::fs::remove_file(&model);
    let secs = clock.elapsed().as_secs_f64();
    prop_assert!(secs < CASE_SECONDS, "case took {secs} s");
    Ok(())
}

/// (seed, how): `pick:e:op` names a mutation of the seed; anything else is the text itself
/// (arbitrary bytes).
fn strategy(n: usize) -> impl Strategy<Value = (usize, String)> {
    (
        0..n,
        any::<u32>(),
        0..EDGE.len(),
        0..8u8,
        proptest::collection::vec(any::<u8>(), 0..512),
    )
        .prop_map(|(s, pick, e, op, bytes)| {
            let how = if op == 7 {
                String::from_utf8_lossy(&bytes).into_owned()
            } else {
                format!("{pick}:{e}:{op}")
            };
            (s, how)
        })
}

/// `from` copied into `to` (files and folders).
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

fn run(cases: u32, seed: u64) {
    let dir = tempfile::tempdir().unwrap();
    // Each seed reads from a scratch copy of its folder: the cases write there, not into the
    // repository.
    let seeds: Vec<Seed> = seeds()
        .into_iter()
        .enumerate()
        .map(|(k, s)| {
            let copy = dir.path().join(format!("seed{k}"));
            copy_tree(&s.folder, &copy);
            Seed { folder: copy, ..s }
        })
        .collect();
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..Config::default()
    });
    runner
        .run(&strategy(seeds.len()), |(s, how)| {
            let seed = &seeds[s];
            let text = match how.split(':').collect::<Vec<_>>().as_slice() {
                [pick, e, op] if pick.parse::<u32>().is_ok() => mutate(
                    &seed.text,
                    pick.parse().unwrap_or(0),
                    e.parse().unwrap_or(0),
                    op.parse().unwrap_or(0),
                ),
                _ => how.clone(),
            };
            exercise(seed, &text, dir.path())
        })
        .unwrap();
}

#[test]
fn fuzz_model_readers_short() {
    run(200, 0);
    eprintln!(
        "200 cases: {} read, {} through the mass geometry",
        READ.load(Ordering::Relaxed),
        LOADED.load(Ordering::Relaxed)
    );
}

#[test]
#[ignore = "long: FUZZ_SECONDS (default 600) of fuzzing"]
fn fuzz_model_readers_long() {
    let seconds: f64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600.0);
    let clock = Instant::now();
    let mut round = 1u64;
    while clock.elapsed().as_secs_f64() < seconds {
        run(1000, round);
        round += 1;
    }
    eprintln!(
        "fuzzed {} cases in {:.0} s ({} read, {} through the mass geometry): no panic, no case over {CASE_SECONDS} s",
        (round - 1) * 1000,
        clock.elapsed().as_secs_f64(),
        READ.load(Ordering::Relaxed),
        LOADED.load(Ordering::Relaxed)
    );
}
