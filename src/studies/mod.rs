//! Studies: the pipelines that make many runs and read their tables back. Each study keeps its
//! plan, its rows and its README in one place:
//! - [`paper`]: every table and figure of `results/` from the shipped bodies;
//! - [`evidence`]: the rapier model's evidence for the capture statistics (paired rapier and
//!   reduced ensembles, the control variate, McNemar's test);
//! - [`convergence`]: the finite-ε law of the capture probability;
//! - [`sampling`]: the measured gain of Sobol starts over random ones;
//! - [`steps`]: the batched engine's step against DOP853, start by start.
//!
//! The steps of the paper, evidence and convergence studies are typed runs
//! ([`crate::runs::Run`]) executed directly; a study started again skips the runs whose tables
//! are there, made by the same run (read back from their provenance sidecars by the
//! [`crate::runs::CommandLine`] given). The sampling and step studies are measured cell by cell
//! on the ensemble engine instead (`CellTable`): a cell needs what no command's run gives (the
//! fraction of every replica of both samplings; two engines start by start on the same starts),
//! and a cell is resumed from the study's own table.

pub mod convergence;
pub mod evidence;
pub mod paper;
pub mod sampling;
pub mod steps;

use crate::ensemble::EnsembleError;
use crate::output::Sidecar;

/// The frame of an in-process study (sampling, steps) as the command line runs it: `threads`
/// and every ε checked, the body files loaded (and recorded in `prov`), `out` made, and
/// `measure` run on the loaded bodies in a pool of `threads` threads (none: all cores).
pub(crate) fn in_process<T>(
    bodies: &[PathBuf],
    eps: &[f64],
    default_batch_step: bool,
    threads: Option<usize>,
    out: &Path,
    prov: &mut crate::output::Provenance,
    measure: impl FnOnce(
            &[crate::body::Body],
            &crate::output::Provenance,
        ) -> Result<T, crate::ensemble::EnsembleError>
        + Send,
) -> Result<T, StudyError>
where
    T: Send,
{
    // The threads checked where they are made, before any file.
    let pool = crate::runs::pool(threads)?;
    for e in eps {
        crate::runs::checked_eps("eps", *e)?;
    }
    let loaded = bodies
        .iter()
        .map(|p| crate::runs::load_body(p, prov))
        .collect::<Result<Vec<crate::body::Body>, _>>()?;
    if default_batch_step {
        // The batched engine's step at every ε, per body (`batch_dt_<body>`), as a capture's
        // sidecar records it: a default that changes between versions changes the rows.
        for (b, path) in loaded.iter().zip(bodies) {
            let steps = crate::runs::batch_dt_text(b, path, None, eps)?;
            prov.resolve(&format!("batch_dt_{}", b.name), steps);
        }
    }
    std::fs::create_dir_all(out).map_err(|error| crate::output::OutputError::Io {
        path: out.to_path_buf(),
        error,
    })?;
    let prov: &crate::output::Provenance = prov;
    Ok(pool
        .install(|| measure(&loaded, prov))
        .map_err(crate::runs::RunError::from)?)
}

/// Reports the cells of an in-process study (sampling, steps) as they run.
pub trait CellObserver: Sync {
    /// A cell's ensemble starts (`cell` names it, e.g. "rotor_case1, ε = 1e-3, sobol"):
    /// `samples` to run.
    fn start(&self, cell: &str, samples: usize);
    /// `done` samples of it are finished.
    fn progress(&self, done: usize);
    /// A cell was kept from the table (resume).
    fn kept(&self, cell: &str);
}
use crate::runs::{CommandLine, Run};
use std::path::{Path, PathBuf};

/// A study that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The bodies directory holds no shipped bodies.
    #[error("{}: no shipped bodies here", dir.display())]
    NoBodies {
        /// The directory.
        dir: PathBuf,
    },
    /// A step's run failed.
    #[error("step {index}: {line}: {source}")]
    Step {
        /// The step, from 1.
        index: usize,
        /// Its command line.
        line: String,
        /// The run's error.
        source: Box<crate::runs::RunError>,
    },
    /// A step did not write one of its files.
    #[error("step {index}: {line} did not write {file}")]
    StepDidNotWrite {
        /// The step, from 1.
        index: usize,
        /// Its command line.
        line: String,
        /// The missing file.
        file: String,
    },
    /// A file of an earlier run that cannot be removed.
    #[error("removing {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// A setting of the study, or a stage it calls.
    #[error(transparent)]
    Run(#[from] crate::runs::RunError),
    /// Writing a table, a figure or a README.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// Drawing a figure.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// A table of a finished run that cannot be read.
    #[error("{}: {message}", path.display())]
    Table {
        /// The table.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl StudyError {
    /// A stable identifier, e.g. `study.step`; a failed step keeps its run's.
    pub fn kind(&self) -> String {
        match self {
            StudyError::NoBodies { .. } => "study.no_bodies".to_owned(),
            StudyError::Step { source, .. } => source.kind(),
            StudyError::StepDidNotWrite { .. } => "study.step_did_not_write".to_owned(),
            StudyError::Io { .. } => "study.io".to_owned(),
            StudyError::Table { .. } => "study.table".to_owned(),
            StudyError::Output(e) => e.kind().to_owned(),
            StudyError::Run(e) => e.kind(),
            StudyError::Report(e) => e.kind(),
        }
    }
}

/// What a run's folder holds: its tables made by the same run, an interrupted run of it, or
/// nothing of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// The summary is there, made by the same run.
    Done,
    /// A partial samples file is there: the run continues, resuming it.
    Interrupted,
    /// Start it.
    Fresh,
}

/// The state of the capture run `run` writing `body`'s tables into `dir` (its samples table
/// too if `samples_kept`): done when its summary's sidecar records a run that writes the same
/// tables ([`Run::same_tables`]), read back by `lines`, and, for a MuJoCo run, the MuJoCo
/// version of this build.
pub fn state(
    run: &Run,
    lines: &dyn CommandLine,
    dir: &Path,
    body: &str,
    samples_kept: bool,
) -> State {
    let summary = dir.join(format!("{body}_capture.csv"));
    let samples = dir.join(format!("{body}_capture_samples.csv"));
    // The batched engine's step this build takes for the run, as its plan resolves it: a table
    // whose sidecar names another (a default changed since) is not this run's. Planned only
    // when a table is there to compare.
    let same_step = |p: &Sidecar| {
        let Run::Capture(c) = run else {
            return true;
        };
        let mut prov = crate::output::Provenance::new(String::new(), Default::default());
        if c.plan(&mut prov).is_err() {
            return true;
        }
        prov.resolved
            .0
            .iter()
            .filter(|(k, _)| k == "batch_dt")
            .all(|(k, v)| p.resolved.0.iter().any(|(k2, v2)| k2 == k && v2 == v))
    };
    let made_by_it = |table: &Path| {
        Sidecar::read(table).is_ok_and(|p| {
            if !same_step(&p) {
                return false;
            }
            let words: Vec<String> = p
                .command_line
                .split_whitespace()
                .map(str::to_owned)
                .collect();
            // Tables of another MuJoCo than this build's are not this run's.
            let same_mujoco = p
                .resolved
                .0
                .iter()
                .find(|(k, _)| k == "mujoco")
                .is_none_or(|(_, v)| crate::mujoco::version().as_deref() == Some(v.as_str()));
            same_mujoco && lines.read(&words).is_some_and(|r| r.same_tables(run))
        })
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

/// Follows a study's runs.
pub trait StepObserver {
    /// Run `i` of `n` starts (or is skipped when `state` is [`State::Done`]).
    fn step(&self, _i: usize, _n: usize, _line: &str, _state: State) {}
}

/// Executes the runs of a study in order with the provenance `lines` gives each: a finished
/// run is skipped, an interrupted one resumed; `after` is called after each run executed.
pub(crate) fn execute_all(
    runs: &[(Run, State)],
    lines: &dyn CommandLine,
    observer: &dyn StepObserver,
    after: &mut dyn FnMut() -> Result<(), StudyError>,
) -> Result<(), StudyError> {
    let cx = crate::runs::Context {
        lines,
        observer: &crate::runs::Silent,
    };
    for (i, (run, st)) in runs.iter().enumerate() {
        let line = shell_words(&lines.render(run));
        observer.step(i, runs.len(), &line, *st);
        if *st == State::Done {
            continue;
        }
        let run = match run {
            Run::Capture(c) => Run::Capture(crate::runs::Capture {
                resume: *st == State::Interrupted,
                ..c.clone()
            }),
            other => other.clone(),
        };
        let mut prov = lines.provenance(&run);
        run.execute(&mut prov, &cx)
            .map_err(|err| StudyError::Step {
                index: i + 1,
                line,
                source: Box::new(err),
            })?;
        after()?;
    }
    Ok(())
}

/// Checks that `bodies` holds the body files `names`.
pub(crate) fn check_bodies<'a>(
    bodies: &Path,
    names: impl IntoIterator<Item = &'a str>,
) -> Result<(), StudyError> {
    for b in names {
        if !bodies.join(format!("{b}.toml")).is_file() {
            return Err(StudyError::NoBodies {
                dir: bodies.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// A command line as a shell takes it, each word quoted if it holds a space: for the READMEs
/// and the lines shown.
pub fn shell_words(line: &[String]) -> String {
    line.iter()
        .map(|a| {
            if a.contains(' ') {
                format!("'{a}'")
            } else {
                a.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The table of a study over cells (each body at each ε), `out/<name>.csv`, written again
/// after every cell under the study's lock, so that `resume` keeps the finished cells.
pub(crate) struct CellTable<'a> {
    /// The table's stem, e.g. `sampling_study`.
    pub(crate) name: &'static str,
    /// The command that holds its lock, e.g. `sampling-study`.
    pub(crate) command: &'static str,
    /// Keep the cells of the table already on disk whose rows are whole.
    pub(crate) resume: bool,
    /// The output folder.
    pub(crate) out: &'a Path,
}

impl CellTable<'_> {
    /// Every cell of `bodies` × `eps` in order: its rows in the table on disk when `kept` finds
    /// them whole there (told to `observer`), else those `cell` computes (given the cell's
    /// label); returns the table's path and its rows.
    pub(crate) fn fill<R>(
        &self,
        bodies: &[crate::body::Body],
        eps: &[f64],
        prov: &crate::output::Provenance,
        observer: &dyn CellObserver,
        kept: impl Fn(&[R], &crate::body::Body, f64) -> Option<Vec<R>>,
        mut cell: impl FnMut(&crate::body::Body, f64, &str) -> Result<Vec<R>, EnsembleError>,
    ) -> Result<(PathBuf, Vec<R>), EnsembleError>
    where
        R: crate::output::Row + serde::de::DeserializeOwned,
    {
        let _lock = crate::output::WriterLock::acquire(
            &self.out.join(format!("{}.lock", self.name)),
            self.command,
        )?;
        let path = self.out.join(format!("{}.csv", self.name));
        let rows: Vec<R> = if self.resume && path.exists() {
            crate::output::read_csv(&path)?
        } else {
            Vec::new()
        };
        let mut done: Vec<R> = Vec::new();
        for body in bodies {
            for &e in eps {
                let label = format!("{}, ε = {e:e}", body.name);
                if let Some(mine) = kept(&rows, body, e) {
                    observer.kept(&label);
                    done.extend(mine);
                    continue;
                }
                let computed = cell(body, e, &label).map_err(|cause| EnsembleError::AtPoint {
                    eps: e,
                    spin_scale: body.spin_scale,
                    cause: Box::new(cause),
                })?;
                done.extend(computed);
                prov.write_table(&path, &done)?;
            }
        }
        Ok((path, done))
    }
}
