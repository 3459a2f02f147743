//! Bad command lines: every value flag of the commands that run in seconds, each given edge
//! values (zero, negative, not a number, infinite, huge, tiny, out of an integer's range, empty,
//! a word, a long string) over a cheap valid command line. Whatever the value, the binary
//! finishes within `CASE_SECONDS` with exit code 0, or refuses with exit code 1 (a setting) or 2
//! (a command line clap cannot read) and a message a person can read (`common::messages`):
//! never a panic (exit 101), an abort (a signal) or a hang.
//!
//! The default run tries `SHORT_CASES` of the cases, chosen by a seeded shuffle; the long run
//! tries every case: `cargo test --release --test fuzz_cli -- --ignored --nocapture` (the
//! shuffle's seed from `FUZZ_SEED`, default 0).

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A case is one command of a few seconds in the debug profile (the slowest, `compare` over
/// two time units of the shipped Case I body); 60 s means it hangs.
const CASE_SECONDS: f64 = 60.0;

/// Cases that ask for hours of work within the engines' step limits, so that running past
/// `CASE_SECONDS` is what was asked, not a hang: rapier at dt = 1e-9 over the two time units of
/// the valid command line is 2e9 steps, under its limit of 1e10 (`overturn::full::MAX_STEPS`).
const LONG_BY_REQUEST: &[(&str, &str, &str)] = &[("full", "dt", "1e-9"), ("compare", "dt", "1e-9")];

/// Cases in the default run: about a minute in the debug profile.
const SHORT_CASES: usize = 60;

/// Each command with a valid command line that runs in about a second.
const COMMANDS: &[(&str, &[&str])] = &[
    ("predict", &[]),
    ("reduced", &["--eps", "0.05", "--rows", "16"]),
    ("capture", &["--samples", "32", "--engine", "batch"]),
    ("itinerary", &["--samples", "32"]),
    ("overturn-times", &["--samples", "32"]),
    ("export-table", &["--samples", "8"]),
    ("full", &["--t-end", "2", "--rows", "8"]),
    ("compare", &["--t-end", "2", "--rows", "8"]),
];

/// The edge values every value flag is given.
fn edges() -> Vec<String> {
    [
        "0",
        "-1",
        "-0",
        "nan",
        "inf",
        "-inf",
        "1e308",
        "1e-300",
        "1e-9",
        "4294967296",
        "18446744073709551616",
        "",
        "x",
        "1/0",
        "0/0",
        "0.5",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(std::iter::once("9".repeat(5000)))
    .collect()
}

/// The value flags of `command`, read from its help (`--flag <VALUE>`), but `--out` (every case
/// writes into its own folder) and the flags that start other machinery (`--mpi-chunk`,
/// `--shard`: their own tests).
fn value_flags(command: &str) -> Vec<String> {
    let o = common::bin().args([command, "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    let mut flags: Vec<String> = help
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let l = l.strip_prefix("-q, ").unwrap_or(l);
            let rest = l.strip_prefix("--")?;
            let (name, value) = rest.split_once(' ')?;
            value.starts_with('<').then(|| name.to_owned())
        })
        .filter(|f| !["out", "mpi-chunk", "shard"].contains(&f.as_str()))
        .collect();
    flags.dedup();
    flags
}

/// One case: a command, a flag and its value.
struct Case {
    command: &'static str,
    base: &'static [&'static str],
    flag: String,
    value: String,
}

impl Case {
    fn label(&self) -> String {
        let v: String = self.value.chars().take(24).collect();
        format!("{} --{} {:?}", self.command, self.flag, v)
    }

    /// The command line: the valid one with this flag's own value (if it sets it) replaced.
    fn args(&self, out: &Path) -> Vec<String> {
        let mut args = vec![self.command.to_owned(), "-q".to_owned()];
        args.push(
            common::body_file("rotor_case1")
                .to_string_lossy()
                .into_owned(),
        );
        let mut base = self.base.iter();
        while let Some(a) = base.next() {
            let v = base.next().unwrap();
            if a.trim_start_matches('-') != self.flag {
                args.extend([a.to_string(), v.to_string()]);
            }
        }
        args.extend([format!("--{}", self.flag), self.value.clone()]);
        args.extend(["--out".to_owned(), out.to_string_lossy().into_owned()]);
        args
    }
}

fn cases() -> Vec<Case> {
    let edges = edges();
    let mut v = Vec::new();
    for (command, base) in COMMANDS {
        for flag in value_flags(command) {
            for value in &edges {
                v.push(Case {
                    command,
                    base,
                    flag: flag.clone(),
                    value: value.clone(),
                });
            }
        }
    }
    v
}

/// Runs `case`: `None` if it behaves, else what went wrong.
fn run(case: &Case) -> Option<String> {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_overturn"))
        .args(case.args(&dir.path().join("out")))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let clock = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if clock.elapsed().as_secs_f64() > CASE_SECONDS {
            let _ = child.kill();
            let _ = child.wait();
            let asked = LONG_BY_REQUEST
                .iter()
                .any(|(c, f, v)| *c == case.command && *f == case.flag && *v == case.value);
            return (!asked)
                .then(|| format!("{}: still running after {CASE_SECONDS} s", case.label()));
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let mut err = String::new();
    use std::io::Read;
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    match status.code() {
        Some(0) => None,
        Some(1 | 2) => {
            if err.trim().is_empty() {
                Some(format!("{}: refused without a message", case.label()))
            } else {
                common::messages::unreadable(&err).map(|why| format!("{}: {why}", case.label()))
            }
        }
        code => Some(format!(
            "{}: exit {code:?} (a panic or a signal): {}",
            case.label(),
            err.chars().take(400).collect::<String>()
        )),
    }
}

/// The cases in the order of a shuffle seeded by `seed`.
fn shuffled(seed: u64) -> Vec<Case> {
    let mut v = cases();
    v.sort_by_key(|c| {
        common::fnv1a64(format!("{seed} {} {} {}", c.command, c.flag, c.value).as_bytes())
    });
    v
}

fn check(cases: &[Case]) {
    let clock = Instant::now();
    let bad: Vec<String> = cases
        .iter()
        .filter_map(run)
        .inspect(|b| eprintln!("{b}"))
        .collect();
    eprintln!(
        "{} command lines in {:.0} s: {} misbehaved",
        cases.len(),
        clock.elapsed().as_secs_f64(),
        bad.len()
    );
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn bad_values_of_every_flag_are_refused_readably_or_run() {
    let all = shuffled(0);
    assert!(all.len() > 500, "the flags were not read from the help");
    check(&all[..SHORT_CASES]);
}

#[test]
#[ignore = "long: every flag of every quick command with every edge value"]
fn bad_values_of_every_flag_long() {
    let seed = std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    check(&shuffled(seed));
}
