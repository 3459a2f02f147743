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
    /// Rapier starts (and reduced ones paired with them).
    pub samples: usize,
    /// Starts of the large reduced run, the control variate (at least `samples`).
    pub large: usize,
    /// Sobol replicas of all three runs.
    pub replicas: u32,
}

/// Sobol replicas of the evidence ensembles: the degrees of freedom of the replicate
/// intervals (the measured gain of Sobol starts is about 1 at ε√n/δ ≈ 0.2, docs/capture.md).
pub const REPLICAS: u32 = 16;

/// Starts of the large reduced runs: the control variate's error, ±0.003 at p = 0.75, is
/// small beside the pairs' (they run in about a minute).
pub const LARGE: usize = 1 << 16;

/// The plan: the four capture bodies at ε = 1e-3 with 512 rapier starts, and Case I also at
/// 5e-4 with 256 (its samples cost four times as much at the same dt/ε). With the control
/// variate the rapier fraction's interval is about ±1.96·√(r/n), r the rate at which the
/// models disagree (3% in the dt study: ±0.015 at n = 512). `quick`: one short run, for tests.
pub fn plan(quick: bool) -> Vec<Entry> {
    let e = |body: &str, eps: &str, samples, large| Entry {
        body: body.to_owned(),
        eps: eps.to_owned(),
        samples,
        large,
        replicas: if quick { 4 } else { REPLICAS },
    };
    if quick {
        return vec![e("symmetric", "2e-2", 32, 256)];
    }
    vec![
        e("symmetric", "1e-3", 512, LARGE),
        e("rotor_case1", "1e-3", 512, LARGE),
        e("rotor_case2", "1e-3", 512, LARGE),
        e("rotor_case2_even", "1e-3", 512, LARGE),
        e("rotor_case1", "5e-4", 256, LARGE),
    ]
}

/// The three capture runs of an entry, in the order they run (the cheap ones first).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Run {
    /// The reduced model (batched engine) on the rapier starts, with its samples.
    Reduced,
    /// The reduced model on the large run's starts, summary only.
    Large,
    /// The rapier model.
    Rapier,
}

impl Run {
    /// All three, in order.
    pub const ALL: [Run; 3] = [Run::Reduced, Run::Large, Run::Rapier];

    /// Its folder under the pipeline's output.
    fn folder(self) -> &'static str {
        match self {
            Run::Reduced => "reduced",
            Run::Large => "reduced_large",
            Run::Rapier => "rapier",
        }
    }

    /// Whether it keeps its samples table.
    pub fn keeps_samples(self) -> bool {
        self != Run::Large
    }
}

/// The output folder of an entry's `run` in `out`.
pub fn run_dir(out: &Path, run: Run, entry: &Entry) -> PathBuf {
    out.join(run.folder()).join(format!("eps_{}", entry.eps))
}

/// The ε at which the pipeline's rapier step is given: an entry at ε runs at
/// `full_dt`·ε/[`DT_AT_EPS`], so that dt/ε is the same for all. The bias of rapier's capture
/// fractions (docs/full-model.md, the dt study) reads as the energy its first-order joint step
/// loses per loop of the separatrix (∝ dt) against the energy the geometry changes per loop
/// (∝ ε), a function of dt/ε.
pub const DT_AT_EPS: f64 = 1e-3;

/// The rapier step of `entry` for the step `full_dt` at ε = [`DT_AT_EPS`].
pub fn entry_dt(entry: &Entry, full_dt: f64) -> f64 {
    let eps: f64 = entry.eps.parse().unwrap_or(DT_AT_EPS);
    full_dt * eps / DT_AT_EPS
}

/// The capture command line of an entry's `run`.
pub fn capture_args(
    entry: &Entry,
    run: Run,
    out: &Path,
    bodies: &Path,
    full_dt: f64,
    threads: Option<usize>,
) -> Vec<String> {
    let samples = if run == Run::Large {
        entry.large
    } else {
        entry.samples
    };
    let mut a: Vec<String> = [
        "overturn",
        "capture",
        &bodies
            .join(format!("{}.toml", entry.body))
            .display()
            .to_string(),
        "--engine",
        if run == Run::Rapier { "full" } else { "batch" },
        "--eps",
        &entry.eps,
        "--samples",
        &samples.to_string(),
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
    match run {
        Run::Rapier => a.extend([
            "--full-dt".to_owned(),
            format!("{:e}", entry_dt(entry, full_dt)),
        ]),
        Run::Large => a.push("--no-samples".to_owned()),
        Run::Reduced => {}
    }
    if let Some(t) = threads {
        a.extend(["--threads".to_owned(), t.to_string()]);
    }
    a.extend([
        "--out".to_owned(),
        run_dir(out, run, entry).display().to_string(),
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

/// The state of the run `args` (a capture command line writing `body`'s tables into `dir`,
/// its samples table too if `samples_kept`).
pub fn state(args: &[String], dir: &Path, body: &str, samples_kept: bool) -> State {
    let summary = dir.join(format!("{body}_capture.csv"));
    let samples = dir.join(format!("{body}_capture_samples.csv"));
    let line = args.join(" ");
    let made_by_it = |table: &Path| {
        Sidecar::read(table).is_ok_and(|p| deciding(&p.command_line) == deciding(&line))
    };
    if summary.is_file() && (!samples_kept || samples.is_file()) && made_by_it(&summary) {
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
    let n = entries.len() * Run::ALL.len();
    let mut i = 0;
    for e in entries {
        for run in Run::ALL {
            let args = capture_args(e, run, out, bodies, full_dt, threads);
            let line = args.join(" ");
            let st = state(&args, &run_dir(out, run, e), &e.body, run.keeps_samples());
            observer.step(i, n, &line, st);
            i += 1;
            if st == State::Done {
                continue;
            }
            let mut line_run = args.clone();
            line_run.insert(2, "-q".to_owned());
            if st == State::Interrupted {
                line_run.push("--resume".to_owned());
            }
            execute(&line_run).map_err(|err| ReportError::Step {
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
                &run_dir(out, Run::Rapier, e),
                &run_dir(out, Run::Reduced, e),
                &run_dir(out, Run::Large, e),
            )
            .map_err(|err| ReportError::Table {
                path: run_dir(out, Run::Rapier, e),
                message: err.to_string(),
            })
        })
        .collect()
}

/// Writes `out/README.md`: the files of the pipeline and the command line of every run.
pub fn write_readme(
    entries: &[Entry],
    out: &Path,
    bodies: &Path,
    full_dt: f64,
    command: &str,
) -> Result<PathBuf, ReportError> {
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# {}\n\nWritten by `{command}` (this file too). `evidence.csv` (with its provenance sidecar) has one row per body and ε: the rapier fraction ending in D2 (plain, and with the reduced model as control variate), the reduced model's on the same starts and on the large run, the formula at the disc's centre and averaged over it, the paired agreement and McNemar's exact test, the overturn-time offsets in units of ε and the rapier accuracy figures; `evidence.png` (and `.svg`) draws the fractions. The columns and the method are in docs/commands.md (`overturn evidence`) and docs/full-model.md.\n\nEach row comes from three ordinary capture runs, remade alone by their command lines (from the repository root):\n\n| folder | run | command |\n|---|---|---|",
        out.display()
    );
    for e in entries {
        for run in Run::ALL {
            let what = match run {
                Run::Reduced => "reduced model (batched) on the rapier starts",
                Run::Large => "reduced model on the large run (summary only)",
                Run::Rapier => "rapier",
            };
            let dir = run_dir(out, run, e);
            let _ = writeln!(
                t,
                "| `{}` | {} {} ε = {} | `{}` |",
                dir.strip_prefix(out).unwrap_or(&dir).display(),
                e.body,
                what,
                e.eps,
                capture_args(e, run, out, bodies, full_dt, None).join(" ")
            );
        }
    }
    let path = out.join("README.md");
    crate::output::write_atomic(&path, t.as_bytes())?;
    Ok(path)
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
        assert_eq!(state(&args, d, "b", true), State::Fresh);
        std::fs::write(d.join("b_capture_samples.csv.partial"), "epsilon\n").unwrap();
        assert_eq!(state(&args, d, "b", true), State::Interrupted);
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
        assert_eq!(state(&args, d, "b", true), State::Done);
        // Tables of another run (another N) are not this run's.
        std::fs::write(
            d.join("b_capture.csv.provenance.toml"),
            sidecar("overturn capture b.toml --samples 6 --out D"),
        )
        .unwrap();
        assert_eq!(state(&args, d, "b", true), State::Fresh);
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
