//! The evidence pipeline (`overturn evidence`): for every body and ε of the plan, a capture
//! ensemble of a full engine (rapier, or MuJoCo) and a reduced one on the same starts
//! (ordinary `capture` runs), then `evidence.csv` and `evidence.png` from their tables
//! ([`rows`]).
//!
//! Hours of work: every capture run is durable, so the pipeline started again skips the runs
//! whose tables are there (made by the same run, here or merged from shards on a cluster: the
//! command lines can be printed to shard them) and continues an interrupted one, resuming it.

pub mod rows;

use super::{check_bodies, execute_all, shell_words, state, State, StepObserver, StudyError};
use crate::ensemble::Engine;
use crate::report::figures::evidence::{EvidenceEntry, EvidenceFigure, Interval};
use crate::runs::capture::StartsChoice;
use crate::runs::full::FullEngine;
use crate::runs::{Capture, CommandLine, Run};
use rows::{evidence_row, EvidenceRow};
use std::path::{Path, PathBuf};

/// One body and ε of the evidence.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Body name (a file of the bodies directory).
    pub body: String,
    /// ε, as written on the command line (the folders are named by it).
    pub eps: String,
    /// Full-engine starts (and reduced ones paired with them).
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

/// Sizes that replace the plan's in every entry (none: the plan's).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sizes {
    /// Rapier starts (and reduced ones paired with them).
    pub samples: Option<usize>,
    /// Starts of the large reduced run.
    pub large: Option<usize>,
    /// Sobol replicas.
    pub replicas: Option<u32>,
}

/// The entries to run: the plan ([`plan`]), or the `(body, ε)` given (512 rapier starts each),
/// with `sizes` applied; checked (ε in (0, 1), a body file of `bodies`, the large run holding
/// the paired starts).
pub fn entries(
    quick: bool,
    given: &[(String, String)],
    bodies: &Path,
    sizes: Sizes,
) -> Result<Vec<Entry>, StudyError> {
    let mut plan = if given.is_empty() {
        plan(quick)
    } else {
        given
            .iter()
            .map(|(body, eps)| {
                let spec = format!("{body}@{eps}");
                let e: f64 = eps
                    .parse()
                    .map_err(|_| crate::runs::bad("entries", &spec, "its ε is not a number"))?;
                if !crate::setting::valid_epsilon(e) {
                    return Err(StudyError::from(crate::runs::bad(
                        "entries",
                        &spec,
                        "ε must lie in (0, 1)",
                    )));
                }
                let file = bodies.join(format!("{body}.toml"));
                if !file.is_file() {
                    return Err(StudyError::from(crate::runs::bad(
                        "entries",
                        &spec,
                        &format!("no body file {}", file.display()),
                    )));
                }
                Ok(Entry {
                    body: body.clone(),
                    eps: eps.clone(),
                    samples: 512,
                    large: LARGE,
                    replicas: REPLICAS,
                })
            })
            .collect::<Result<Vec<_>, _>>()?
    };
    for e in &mut plan {
        e.samples = sizes.samples.unwrap_or(e.samples);
        e.large = sizes.large.unwrap_or(e.large);
        e.replicas = sizes.replicas.unwrap_or(e.replicas);
        if e.large < e.samples {
            return Err(StudyError::from(crate::runs::bad(
                "large",
                e.large,
                &format!(
                    "{}@{}: the large reduced run must hold the {} paired starts",
                    e.body, e.eps, e.samples
                ),
            )));
        }
    }
    Ok(plan)
}

/// The three capture runs of an entry, in the order they run (the cheap ones first).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntryRun {
    /// The reduced model (batched engine) on the full engine's starts, with its samples.
    Reduced,
    /// The reduced model on the large run's starts, summary only.
    Large,
    /// The full engine.
    Full(FullEngine),
}

impl EntryRun {
    /// All three with the full engine `engine`, in order.
    pub fn all(engine: FullEngine) -> [EntryRun; 3] {
        [EntryRun::Reduced, EntryRun::Large, EntryRun::Full(engine)]
    }

    /// Its folder under the pipeline's output (the full engine's is its name).
    fn folder(self) -> &'static str {
        match self {
            EntryRun::Reduced => "reduced",
            EntryRun::Large => "reduced_large",
            EntryRun::Full(FullEngine::Rapier) => "rapier",
            EntryRun::Full(FullEngine::Mujoco) => "mujoco",
        }
    }

    /// Whether it keeps its samples table.
    pub fn keeps_samples(self) -> bool {
        self != EntryRun::Large
    }
}

/// The output folder of an entry's `run` in `out`.
pub fn run_dir(out: &Path, run: EntryRun, entry: &Entry) -> PathBuf {
    out.join(run.folder()).join(format!("eps_{}", entry.eps))
}

/// The ε at which the pipeline's full-engine step is given: an entry at ε runs at
/// `full_dt`·ε/[`DT_AT_EPS`], so that dt/ε is the same for all. The bias of rapier's capture
/// fractions (docs/full-model.md, the dt study) reads as the energy its first-order joint step
/// loses per loop of the separatrix (∝ dt) against the energy the geometry changes per loop
/// (∝ ε), a function of dt/ε. MuJoCo's RK4 is fourth order and its step is bounded by the
/// rotation, not by ε: its step shrinks with ε below [`DT_AT_EPS`] (on the safe side) and
/// stays at `full_dt` above.
pub const DT_AT_EPS: f64 = 1e-3;

/// The full engine's step at ε = [`DT_AT_EPS`]: `given`, or the engine's ensemble step
/// (rapier's [`crate::rapier::ENSEMBLE_DT`], MuJoCo's [`crate::mujoco::mjcf::ENSEMBLE_DT`]);
/// checked as the engine checks it, and MuJoCo refused in a build without it.
pub fn checked_full_dt(engine: FullEngine, given: Option<f64>) -> Result<f64, StudyError> {
    match engine {
        FullEngine::Rapier => {
            let dt = given.unwrap_or(crate::rapier::ENSEMBLE_DT);
            crate::rapier::RapierOptions::default()
                .with_dt(dt)
                .map_err(|e| crate::runs::bad("full_dt", dt, &e.to_string()))?;
            Ok(dt)
        }
        FullEngine::Mujoco => {
            if crate::mujoco::version().is_none() {
                return Err(crate::runs::full::mujoco_not_built("full_engine").into());
            }
            let dt = given.unwrap_or(crate::mujoco::mjcf::ENSEMBLE_DT);
            Ok(crate::runs::positive("full_dt", dt)?)
        }
    }
}

/// The step of `engine` at `entry`'s ε for the step `full_dt` at ε = [`DT_AT_EPS`].
pub fn entry_dt(entry: &Entry, engine: FullEngine, full_dt: f64) -> f64 {
    let eps: f64 = entry.eps.parse().unwrap_or(DT_AT_EPS);
    match engine {
        FullEngine::Rapier => full_dt * eps / DT_AT_EPS,
        FullEngine::Mujoco => full_dt * (eps / DT_AT_EPS).min(1.0),
    }
}

/// The capture run of an entry's `run` (with `threads` threads).
pub fn capture(
    entry: &Entry,
    run: EntryRun,
    out: &Path,
    bodies: &Path,
    full_dt: f64,
    threads: Option<usize>,
) -> Capture {
    Capture {
        body: bodies.join(format!("{}.toml", entry.body)),
        engine: match run {
            EntryRun::Full(FullEngine::Rapier) => Engine::Rapier,
            EntryRun::Full(FullEngine::Mujoco) => Engine::Mujoco,
            EntryRun::Reduced | EntryRun::Large => Engine::Batch,
        },
        eps: Some(entry.eps.parse().unwrap_or(f64::NAN)),
        samples: if run == EntryRun::Large {
            entry.large
        } else {
            entry.samples
        },
        starts: StartsChoice::Sobol(Some(entry.replicas)),
        seed: 1,
        full_dt: if run == EntryRun::Full(FullEngine::Rapier) {
            entry_dt(entry, FullEngine::Rapier, full_dt)
        } else {
            crate::rapier::ENSEMBLE_DT
        },
        mujoco_dt: (run == EntryRun::Full(FullEngine::Mujoco))
            .then(|| entry_dt(entry, FullEngine::Mujoco, full_dt)),
        keep_samples: run.keeps_samples(),
        threads,
        out: run_dir(out, run, entry),
        ..Capture::default()
    }
}

/// The evidence to make: the entries, the output and bodies folders, the full engine and its
/// step at ε = [`DT_AT_EPS`], and the threads of every run.
#[derive(Debug, Clone, PartialEq)]
pub struct Evidence<'a> {
    /// The entries.
    pub entries: Vec<Entry>,
    /// The output folder.
    pub out: &'a Path,
    /// The bodies folder.
    pub bodies: &'a Path,
    /// The full engine.
    pub engine: FullEngine,
    /// Its step at ε = [`DT_AT_EPS`].
    pub full_dt: f64,
    /// Worker threads of every run (none: all cores).
    pub threads: Option<usize>,
}

impl Evidence<'_> {
    /// Every run with its state, in the order they run.
    pub fn runs(&self, lines: &dyn CommandLine) -> Vec<(Run, State)> {
        runs(
            &self.entries,
            self.out,
            self.bodies,
            self.engine,
            self.full_dt,
            self.threads,
            lines,
        )
    }

    /// Executes the runs not yet done, then the evidence rows ([`Evidence::run`]).
    pub fn run(
        &self,
        lines: &dyn CommandLine,
        observer: &dyn StepObserver,
    ) -> Result<Vec<EvidenceRow>, StudyError> {
        check_bodies(self.bodies, self.entries.iter().map(|e| e.body.as_str()))?;
        execute_all(&self.runs(lines), lines, observer, &mut || Ok(()))?;
        self.entries
            .iter()
            .map(|e| {
                evidence_row(
                    &e.body,
                    &run_dir(self.out, EntryRun::Full(self.engine), e),
                    &run_dir(self.out, EntryRun::Reduced, e),
                    &run_dir(self.out, EntryRun::Large, e),
                )
                .map_err(|err| StudyError::Table {
                    path: run_dir(self.out, EntryRun::Full(self.engine), e),
                    message: err.to_string(),
                })
            })
            .collect()
    }
}

/// Every run of the plan with its state, in the order they run.
fn runs(
    entries: &[Entry],
    out: &Path,
    bodies: &Path,
    engine: FullEngine,
    full_dt: f64,
    threads: Option<usize>,
    lines: &dyn CommandLine,
) -> Vec<(Run, State)> {
    let mut v = Vec::new();
    for e in entries {
        for r in EntryRun::all(engine) {
            let c = Run::Capture(capture(e, r, out, bodies, full_dt, threads));
            let st = state(&c, lines, &run_dir(out, r, e), &e.body, r.keeps_samples());
            v.push((c, st));
        }
    }
    v
}

/// Writes `out/README.md`: the files of the pipeline and the command line of every run.
pub fn write_readme(
    ev: &Evidence<'_>,
    command: &str,
    lines: &dyn CommandLine,
) -> Result<PathBuf, StudyError> {
    let (entries, out, bodies, full_dt) = (&ev.entries, ev.out, ev.bodies, ev.full_dt);
    let engine = match ev.engine {
        FullEngine::Rapier => "rapier",
        FullEngine::Mujoco => "MuJoCo",
    };
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# {}\n\nWritten by `{command}` (this file too). `evidence.csv` (with its provenance sidecar) has one row per body and ε: the {engine} fraction ending in D2 (plain, and with the reduced model as control variate), the reduced model's on the same starts and on the large run, the formula at the disc's centre and averaged over it, the paired agreement and McNemar's exact test, the overturn-time offsets in units of ε and the {engine} accuracy figures (its columns are named `full`); `evidence.png` (and `.svg`) draws the fractions. The columns and the method are in docs/commands.md (`overturn evidence`) and docs/full-model.md.\n\nEach row comes from three ordinary capture runs, remade alone by their command lines (from the repository root):\n\n| folder | run | command |\n|---|---|---|",
        out.display()
    );
    for e in entries {
        for run in EntryRun::all(ev.engine) {
            let what = match run {
                EntryRun::Reduced => format!("reduced model (batched) on the {engine} starts"),
                EntryRun::Large => "reduced model on the large run (summary only)".to_owned(),
                EntryRun::Full(_) => engine.to_owned(),
            };
            let dir = run_dir(out, run, e);
            let line = lines.render(&Run::Capture(capture(e, run, out, bodies, full_dt, None)));
            let _ = writeln!(
                t,
                "| `{}` | {} {} ε = {} | `{}` |",
                dir.strip_prefix(out).unwrap_or(&dir).display(),
                e.body,
                what,
                e.eps,
                shell_words(&line)
            );
        }
    }
    let path = out.join("README.md");
    crate::output::write_atomic(&path, t.as_bytes())?;
    Ok(path)
}

/// Draws `out/evidence.png` (and `.svg`) from the rows of the evidence table.
pub fn draw_evidence(
    rows: &[crate::studies::evidence::rows::EvidenceRow],
    out: &Path,
) -> Result<PathBuf, crate::report::ReportError> {
    let entries = rows
        .iter()
        .map(|r| EvidenceEntry {
            label: format!(
                "{} (Case {}{}) ε = {:e}, dt = {:e}",
                r.body,
                r.case,
                if r.k > 0 {
                    format!(", k={}", r.k)
                } else {
                    String::new()
                },
                r.epsilon,
                r.full_dt
            ),
            theory: r.p12_theory,
            theory_disc: r.p12_theory_disc,
            full: Interval {
                p: r.p12_full,
                lo: r.p12_full_lo,
                hi: r.p12_full_hi,
            },
            full_cv: Interval {
                p: r.p12_full_cv,
                lo: r.p12_full_cv_lo,
                hi: r.p12_full_cv_hi,
            },
            reduced: Interval {
                p: r.p12_reduced_large,
                lo: r.p12_reduced_large_lo,
                hi: r.p12_reduced_large_hi,
            },
        })
        .collect();
    let engine = match rows.first().map(|r| r.engine.as_str()) {
        Some(e) if rows.iter().all(|r| r.engine == e) => {
            if e == "mujoco" {
                "MuJoCo".to_owned()
            } else {
                e.to_owned()
            }
        }
        _ => "full engines".to_owned(),
    };
    let fig = EvidenceFigure {
        title: format!(
            "Capture into D2: the {engine} model (dt its step), the reduced model and the formula"
        ),
        engine,
        entries,
        size: (1400, 640),
    };
    crate::report::draw::render_into(&fig, out, "evidence")
}
