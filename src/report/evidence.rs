//! The rapier evidence pipeline (`overturn evidence`): for every body and ε of the plan, a
//! rapier capture ensemble and a reduced one on the same starts (ordinary `capture` runs),
//! then `evidence.csv` and `evidence.png` from their tables ([`crate::ensemble::evidence`]).
//!
//! Hours of work: every capture run is durable, so the pipeline started again skips the runs
//! whose tables are there (made by the same command line, here or merged from shards on a
//! cluster: `--commands` prints the lines) and continues an interrupted one with `--resume`.

use super::ReportError;
use crate::ensemble::evidence::{evidence_row, EvidenceRow};
use crate::output::Sidecar;
use std::path::{Path, PathBuf};

/// One body and ε of the evidence.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Body name (a file of the bodies directory).
    pub body: String,
    /// ε, as written on the command line (the folders are named by it).
    pub eps: String,
    /// Starts.
    pub samples: usize,
    /// Sobol replicas.
    pub replicas: u32,
}

/// Sobol replicas of the evidence ensembles: at ε√n/δ ≈ 0.2 (n = N/R points per replica)
/// the measured gain of Sobol starts is about 1 (docs/capture.md), so the replicas are only
/// the interval's degrees of freedom: 32 make the Student-t quantile 2.04, 4% above the
/// normal one.
pub const REPLICAS: u32 = 32;

/// The plan: the four capture bodies at ε = 1e-3 and Case I also at 5e-4, each N such that
/// the 95% interval of P₁,₂ is at most ±0.02 at the formula's value (half-width
/// t₃₁·√(p(1 − p)/N): N = 2624 at p = 0.5, 2048 at p ≈ 0.75). `quick`: one short ensemble,
/// for tests.
pub fn plan(quick: bool) -> Vec<Entry> {
    let e = |body: &str, eps: &str, samples| Entry {
        body: body.to_owned(),
        eps: eps.to_owned(),
        samples,
        replicas: if quick { 4 } else { REPLICAS },
    };
    if quick {
        return vec![e("symmetric", "2e-2", 32)];
    }
    vec![
        e("symmetric", "1e-3", 2624),
        e("rotor_case1", "1e-3", 2048),
        e("rotor_case2", "1e-3", 2048),
        e("rotor_case2_even", "1e-3", 2048),
        e("rotor_case1", "5e-4", 2048),
    ]
}

/// The engines of each entry, in the order they run (the cheap one first).
pub const ENGINES: [&str; 2] = ["reduced", "full"];

/// The output folder of an entry's `engine` run in `out`.
pub fn run_dir(out: &Path, engine: &str, entry: &Entry) -> PathBuf {
    out.join(if engine == "full" {
        "rapier"
    } else {
        "reduced"
    })
    .join(format!("eps_{}", entry.eps))
}

/// The ε at which the pipeline's rapier step is given: an entry at ε runs at
/// `full_dt`·ε/[`DT_AT_EPS`], so that dt/ε is the same for all. The bias of rapier's capture
/// fractions comes from the energy its first-order joint step loses per loop of the
/// separatrix (∝ dt) against the energy the geometry changes per loop (∝ ε): it depends on dt/ε.
pub const DT_AT_EPS: f64 = 1e-3;

/// The rapier step of `entry` for the step `full_dt` at ε = [`DT_AT_EPS`].
pub fn entry_dt(entry: &Entry, full_dt: f64) -> f64 {
    let eps: f64 = entry.eps.parse().unwrap_or(DT_AT_EPS);
    full_dt * eps / DT_AT_EPS
}

/// The capture command line of an entry's `engine` run (`--full-dt` for rapier).
pub fn capture_args(
    entry: &Entry,
    engine: &str,
    out: &Path,
    bodies: &Path,
    full_dt: f64,
    threads: Option<usize>,
) -> Vec<String> {
    let mut a: Vec<String> = [
        "overturn",
        "capture",
        &bodies
            .join(format!("{}.toml", entry.body))
            .display()
            .to_string(),
        "--engine",
        engine,
        "--eps",
        &entry.eps,
        "--samples",
        &entry.samples.to_string(),
        "--sampling",
        "sobol",
        "--replicas",
        &entry.replicas.to_string(),
        "--seed",
        "1",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    if engine == "full" {
        a.extend([
            "--full-dt".to_owned(),
            format!("{:e}", entry_dt(entry, full_dt)),
        ]);
    }
    if let Some(t) = threads {
        a.extend(["--threads".to_owned(), t.to_string()]);
    }
    a.extend([
        "--out".to_owned(),
        run_dir(out, engine, entry).display().to_string(),
    ]);
    a
}

/// The words of a command line that decide its tables: without the program's name, `-q`,
/// `--resume` and `--threads T` (none of them changes a row).
fn deciding(line: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut words = line.split_whitespace().skip(1);
    while let Some(w) = words.next() {
        match w {
            "-q" | "--quiet" | "--resume" => {}
            "--threads" => {
                words.next();
            }
            _ if w.starts_with("--threads=") => {}
            _ => out.push(w),
        }
    }
    out
}

/// What a run's folder holds: its tables made by the same command, an interrupted run of it,
/// or nothing of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// The summary is there, from the same command line.
    Done,
    /// A partial samples file is there: the run continues with `--resume`.
    Interrupted,
    /// Start it.
    Fresh,
}

/// The state of the run `args` (a capture command line writing `body`'s tables into `dir`).
pub fn state(args: &[String], dir: &Path, body: &str) -> State {
    let summary = dir.join(format!("{body}_capture.csv"));
    let samples = dir.join(format!("{body}_capture_samples.csv"));
    let line = args.join(" ");
    let made_by_it = |table: &Path| {
        Sidecar::read(table).is_ok_and(|p| deciding(&p.command_line) == deciding(&line))
    };
    if summary.is_file() && samples.is_file() && made_by_it(&summary) {
        return State::Done;
    }
    let mut partial = samples.into_os_string();
    partial.push(".partial");
    if Path::new(&partial).is_file() {
        State::Interrupted
    } else {
        State::Fresh
    }
}

/// Follows the evidence pipeline.
pub trait EvidenceObserver {
    /// Run `i` of `n` starts (or is skipped when `state` is [`State::Done`]).
    fn step(&self, _i: usize, _n: usize, _line: &str, _state: State) {}
}

/// Every capture run of `entries` into `out` with the bodies of `bodies`, each line handed to
/// `execute` (with `-q`, and `--resume` for an interrupted run; finished runs are skipped),
/// then the evidence rows of every entry.
pub fn run<E: std::fmt::Display>(
    entries: &[Entry],
    out: &Path,
    bodies: &Path,
    full_dt: f64,
    threads: Option<usize>,
    execute: &mut dyn FnMut(&[String]) -> Result<(), E>,
    observer: &dyn EvidenceObserver,
) -> Result<Vec<EvidenceRow>, ReportError> {
    for e in entries {
        if !bodies.join(format!("{}.toml", e.body)).is_file() {
            return Err(ReportError::NoBodies {
                dir: bodies.to_path_buf(),
            });
        }
    }
    let n = entries.len() * ENGINES.len();
    let mut i = 0;
    for e in entries {
        for engine in ENGINES {
            let args = capture_args(e, engine, out, bodies, full_dt, threads);
            let line = args.join(" ");
            let st = state(&args, &run_dir(out, engine, e), &e.body);
            observer.step(i, n, &line, st);
            i += 1;
            if st == State::Done {
                continue;
            }
            let mut run = args.clone();
            run.insert(2, "-q".to_owned());
            if st == State::Interrupted {
                run.push("--resume".to_owned());
            }
            execute(&run).map_err(|err| ReportError::Step {
                index: i,
                line: line.clone(),
                message: format!("{err:#}"),
            })?;
        }
    }
    entries
        .iter()
        .map(|e| {
            evidence_row(
                &e.body,
                &run_dir(out, "full", e),
                &run_dir(out, "reduced", e),
            )
            .map_err(|err| ReportError::Table {
                path: run_dir(out, "full", e),
                message: err.to_string(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_is_done_only_with_its_tables_from_its_own_command() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let args: Vec<String> = [
            "overturn",
            "capture",
            "b.toml",
            "--samples",
            "5",
            "--out",
            "D",
        ]
        .iter()
        .map(|s| (*s).to_owned())
        .collect();
        assert_eq!(state(&args, d, "b"), State::Fresh);
        std::fs::write(d.join("b_capture_samples.csv.partial"), "epsilon\n").unwrap();
        assert_eq!(state(&args, d, "b"), State::Interrupted);
        std::fs::remove_file(d.join("b_capture_samples.csv.partial")).unwrap();
        let sidecar = |line: &str| {
            format!("file = \"x\"\nrows = 1\ncrate = \"c\"\ngit_commit = \"g\"\ncommand_line = \"{line}\"\n[settings]\n[resolved]\n[units]\n")
        };
        for t in ["b_capture.csv", "b_capture_samples.csv"] {
            std::fs::write(d.join(t), "epsilon\n").unwrap();
        }
        std::fs::write(
            d.join("b_capture.csv.provenance.toml"),
            sidecar("overturn capture -q b.toml --samples 5 --out D --threads 1"),
        )
        .unwrap();
        assert_eq!(state(&args, d, "b"), State::Done);
        // Tables of another run (another N) are not this run's.
        std::fs::write(
            d.join("b_capture.csv.provenance.toml"),
            sidecar("overturn capture b.toml --samples 6 --out D"),
        )
        .unwrap();
        assert_eq!(state(&args, d, "b"), State::Fresh);
    }

    #[test]
    fn commands_that_differ_only_in_quiet_resume_or_threads_are_the_same_run() {
        let a = "overturn capture b.toml --samples 5 --threads 2 --out D";
        assert_eq!(
            deciding(a),
            deciding("overturn capture -q b.toml --samples 5 --out D --resume")
        );
        assert_ne!(
            deciding(a),
            deciding("overturn capture b.toml --samples 6 --out D")
        );
    }
}
