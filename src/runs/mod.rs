//! Runs: every command of the tool as a typed value that the library checks and executes.
//!
//! A run holds what its user gives (the body file, sizes, steps, the output folder) with the
//! defaults already filled in; [`Run::execute`] checks every setting once, with one message,
//! does the work and returns an [`Outcome`] that prints itself (`Display`), so the command
//! line, the examples and the pipelines print the same. The studies (the paper, evidence and
//! convergence pipelines) make their steps as such values and execute them directly.
//!
//! A command is two files: its arguments and printing in the binary's `cli/commands/`, and
//! here its typed run with the work it does: [`predict`], [`reduced`], [`full`] (with the
//! [`dt_study`]), [`compare`] (with the three-way [`engines`] comparison and the
//! [`richardson`] extrapolation), and the ensemble commands, which call [`crate::ensemble`].
//!
//! The library never spells a command-line flag. Where a run must be written as a command
//! line (the provenance sidecars, the READMEs of the studies, the header of a shard that
//! `merge` reads back), it asks the [`CommandLine`] it is given: the binary's rendering, the
//! one place that knows the flags. Errors name the run's settings by their field names
//! ([`RunError::Setting`]), which the binary shows as its flags.

pub mod capture;
pub mod compare;
pub mod dt_study;
pub mod engines;
pub mod export;
pub mod figures;
pub mod full;
pub mod itinerary;
pub mod merge;
pub mod model;
pub mod overturn_times;
pub mod predict;
pub mod rapier_run;
pub mod reduced;
pub mod richardson;

pub use capture::{Capture, CaptureOutcome, Split, Sweep};
pub use compare::{Compare, CompareOutcome};
pub use export::{ExportInertia, ExportMjcf, ExportTable, MAX_TABLE_INTERVALS};
pub use figures::Figures;
pub use full::{Full, FullEngine, FullOutcome, RapierSettings};
pub use itinerary::Itinerary;
pub use merge::Merge;
pub use model::{ModelOutcome, ModelReport};
pub use overturn_times::OverturnTimes;
pub use predict::Predict;
pub use rapier_run::RapierRun;
pub use reduced::{Reduced, ReducedIntegrator};

use crate::body::Body;
use crate::ensemble::durable::sweep::SweepObserver;
use crate::output::Provenance;
use std::path::{Path, PathBuf};

/// A run the studies make: one of the commands whose tables a study reads.
#[derive(Debug, Clone, PartialEq)]
pub enum Run {
    /// The adiabatic prediction.
    Predict(Predict),
    /// One reduced-model trajectory.
    Reduced(Reduced),
    /// One full-dynamics trajectory, or rapier's dt study.
    Full(Full),
    /// rapier against the reduced model.
    Compare(Compare),
    /// A capture ensemble or sweep.
    Capture(Capture),
    /// Overturn times of an ensemble.
    OverturnTimes(OverturnTimes),
    /// The figures of a results folder.
    Figures(Figures),
}

impl Run {
    /// Checks and executes the run, writing its tables with the provenance `prov`.
    pub fn execute(&self, prov: &mut Provenance, cx: &Context<'_>) -> Result<Outcome, RunError> {
        Ok(match self {
            Run::Predict(r) => Outcome::Predict(r.execute(prov)?),
            Run::Reduced(r) => Outcome::Reduced(r.execute(prov, cx.observer)?),
            Run::Full(r) => Outcome::Full(r.execute(prov, cx.observer)?),
            Run::Compare(r) => Outcome::Compare(r.execute(prov, cx.observer)?),
            Run::Capture(r) => Outcome::Capture(r.execute(prov, cx)?),
            Run::OverturnTimes(r) => Outcome::OverturnTimes(r.execute(prov, cx)?),
            Run::Figures(r) => Outcome::Figures(r.execute()?),
        })
    }

    /// Whether `self` and `other` write the same tables: equal but for the settings that
    /// change no row (threads, resuming).
    pub fn same_tables(&self, other: &Run) -> bool {
        match (self, other) {
            (Run::Capture(a), Run::Capture(b)) => a.same_tables(b),
            (Run::OverturnTimes(a), Run::OverturnTimes(b)) => a.same_tables(b),
            _ => self == other,
        }
    }
}

/// What a run made: its tables and what it prints of them.
#[derive(Debug)]
pub enum Outcome {
    /// Of a [`Predict`].
    Predict(predict::PredictOutcome),
    /// Of a [`Reduced`].
    Reduced(reduced::ReducedOutcome),
    /// Of a [`Full`].
    Full(FullOutcome),
    /// Of a [`Compare`].
    Compare(CompareOutcome),
    /// Of a [`Capture`].
    Capture(CaptureOutcome),
    /// Of an [`OverturnTimes`].
    OverturnTimes(overturn_times::OverturnOutcome),
    /// Of a [`Figures`].
    Figures(figures::FiguresOutcome),
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Outcome::Predict(o) => o.fmt(f),
            Outcome::Reduced(o) => o.fmt(f),
            Outcome::Full(o) => o.fmt(f),
            Outcome::Compare(o) => o.fmt(f),
            Outcome::Capture(o) => o.fmt(f),
            Outcome::OverturnTimes(o) => o.fmt(f),
            Outcome::Figures(o) => o.fmt(f),
        }
    }
}

/// How runs are written as command lines: the binary's business, handed to the library where a
/// run must be recorded (provenance sidecars, shard headers, the READMEs of the studies).
pub trait CommandLine: Sync {
    /// The command line of `run`, the program's name first.
    fn render(&self, run: &Run) -> Vec<String>;
    /// A command line read back into its run (none: it is not the line of a [`Run`]).
    fn read(&self, line: &[String]) -> Option<Run>;
    /// The provenance of `run`: its command line and every setting with its value.
    fn provenance(&self, run: &Run) -> Provenance;
}

/// What a run needs beside its settings: how runs are written as command lines, and what to
/// show while it goes.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    /// The rendering of runs as command lines.
    pub lines: &'a dyn CommandLine,
    /// What to show while the run goes.
    pub observer: &'a dyn Observer,
}

/// What runs report while they go (the ensembles' reports are [`SweepObserver`]'s); every
/// method has a default that does nothing, and [`Silent`] uses them all.
pub trait Observer: SweepObserver {
    /// An engine's steps start being counted (`unit`: "rapier steps", "MuJoCo steps").
    fn steps_started(&self, _unit: &'static str, _message: &str) {}
    /// `k` more steps of `n` in all.
    fn steps(&self, _k: u64, _n: u64) {}
    /// The steps are done.
    fn steps_finished(&self) {}
}

/// An observer that shows nothing: the runs of a study.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl SweepObserver for Silent {}
impl Observer for Silent {}

/// `f` run with `observer` counting an engine's steps.
pub(crate) fn counting_steps<T>(
    observer: &dyn Observer,
    unit: &'static str,
    message: &str,
    f: impl FnOnce(crate::full::StepProgress<'_>) -> T,
) -> T {
    observer.steps_started(unit, message);
    let out = f(&|k, n| observer.steps(k, n));
    observer.steps_finished();
    out
}

/// A run's settings that cannot be used, named by the run's field (the binary shows them as
/// its flags).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A setting's value out of its range.
    #[error(transparent)]
    Setting(#[from] crate::setting::SettingError),
    /// A setting given without one it needs.
    #[error("{setting} needs {needs}{}", values.map_or(String::new(), |v| format!(" ({v})")))]
    Needs {
        /// The setting given.
        setting: &'static str,
        /// The setting it needs.
        needs: &'static str,
        /// The values of `needs` that would do.
        values: Option<&'static str>,
    },
    /// Two settings that do not go together.
    #[error("{setting} cannot go with {other}: {why}")]
    Excludes {
        /// The one.
        setting: &'static str,
        /// The other.
        other: &'static str,
        /// Why.
        why: &'static str,
    },
    /// A setting given where it does not apply: to the engine or integrator `to` chose.
    #[error("{setting} does not apply to {to} {value}: {why}")]
    NotApplicable {
        /// The setting given.
        setting: &'static str,
        /// The setting that makes it inapplicable (the engine, the integrator).
        to: &'static str,
        /// Its value.
        value: &'static str,
        /// What the setting is for.
        why: &'static str,
    },
    /// A setting whose value needs a cargo feature this build does not have.
    #[error("{setting}{}: this build has no {what}; build with the feature `{feature}` ({needs})", value.map_or(String::new(), |v| format!(" = {v}")))]
    NotBuilt {
        /// The setting.
        setting: &'static str,
        /// Its value (none: a switch).
        value: Option<&'static str>,
        /// What is missing.
        what: &'static str,
        /// The feature.
        feature: &'static str,
        /// What the feature needs on the machine.
        needs: &'static str,
    },
    /// A failure while running from the body file `path` (or reading it).
    #[error("{}: {source}", path.display())]
    At {
        /// The body file.
        path: PathBuf,
        /// The failure.
        source: Box<RunError>,
    },
    /// A stage of the library failed (the body file, the geometry, an engine, a table…).
    #[error(transparent)]
    Stage(#[from] crate::error::Error),
    /// The thread pool could not be made.
    #[error("thread pool: {0}")]
    Pool(String),
    /// MPI could not start as the run needs it.
    #[error("MPI: {0}")]
    Mpi(String),
    /// The run of a shard could not be set up again for its merge.
    #[error("{}: setting up its run again (run the merge where the shards ran: the body file was {body_file}): {source}", shard.display())]
    SetUpAgain {
        /// The shard file.
        shard: PathBuf,
        /// The body file its header names.
        body_file: String,
        /// The failure.
        source: Box<RunError>,
    },
    /// A shard file whose command line is not a run that can be merged.
    #[error("{}: its command line is not that of a {} run: {}", path.display(), crate::text::elide(format), crate::text::elide(line))]
    NotMergeable {
        /// The shard file.
        path: PathBuf,
        /// The format its header names.
        format: String,
        /// Its command line.
        line: String,
    },
}

impl RunError {
    /// A stable identifier of the kind of error: `run.<what>`.
    pub fn kind(&self) -> String {
        match self {
            RunError::Setting(_) => "run.setting".into(),
            RunError::Needs { .. } => "run.needs".into(),
            RunError::Excludes { .. } => "run.excludes".into(),
            RunError::NotApplicable { .. } => "run.not_applicable".into(),
            RunError::NotBuilt { .. } => "run.not_built".into(),
            RunError::At { source, .. } | RunError::SetUpAgain { source, .. } => source.kind(),
            RunError::Stage(e) => e.kind(),
            RunError::Pool(_) => "run.pool".into(),
            RunError::Mpi(_) => "run.mpi".into(),
            RunError::NotMergeable { .. } => "run.not_mergeable".into(),
        }
    }

    /// `e` as the failure of the run from the body file `path`.
    pub fn at(path: &Path, e: impl Into<RunError>) -> RunError {
        RunError::At {
            path: path.to_path_buf(),
            source: Box::new(e.into()),
        }
    }
}

/// The errors of the stages a run calls, as the run's error.
macro_rules! from_stage {
    ($($t:ty),*) => {
        $(impl From<$t> for RunError {
            fn from(e: $t) -> Self {
                RunError::Stage(e.into())
            }
        })*
    };
}
from_stage!(
    crate::body::BodyError,
    crate::mass_geometry::GeometryError,
    crate::theory::TheoryError,
    crate::output::OutputError,
    crate::ensemble::EnsembleError,
    crate::report::ReportError,
    crate::rapier::RapierError,
    crate::reduced::ReducedError,
    crate::mujoco::MujocoError
);

/// A setting's value out of range, as the run's error.
pub fn bad(setting: &'static str, value: impl std::fmt::Display, why: &str) -> RunError {
    RunError::Setting(crate::setting::SettingError::new(setting, value, why))
}

/// Two settings that do not go together, as the run's error.
pub(crate) fn excludes(setting: &'static str, other: &'static str, why: &'static str) -> RunError {
    RunError::Excludes {
        setting,
        other,
        why,
    }
}

/// Loads a body file and records it for the provenance sidecars.
pub fn load_body(path: &Path, prov: &mut Provenance) -> Result<Body, RunError> {
    let b = crate::body::load_with(path, &place_start)?;
    prov.record_body(path, &b.name, b.hash);
    if let Some(start) = &b.placed_start {
        prov.resolve(&format!("{}.initial_placed", b.name), start);
    }
    // The files the body file names (their bytes are in its hash).
    let folder = path.parent().unwrap_or_else(|| Path::new(""));
    if let Some(m) = &b.spec.model {
        prov.resolve(&format!("{}.model_file", b.name), m.file.display());
        prov.record_source(&folder.join(&m.file));
    }
    if let Some(t) = b.spec.abstract_body.as_ref().and_then(|a| a.table.as_ref()) {
        prov.resolve(&format!("{}.table_file", b.name), t.display());
        prov.record_source(&folder.join(t));
    }
    if !b.skipped.is_empty() {
        // Model elements that do not change the mass geometry, listed once in the sidecars.
        prov.resolve(&format!("{}.model_skipped", b.name), b.skipped.join(", "));
    }
    Ok(b)
}

/// A body file's `crossing_at` start, placed by the theory ([`crate::theory::start`]).
pub fn place_start(body: &Body, l: f64, tau: f64) -> Result<f64, String> {
    let model = crate::mass_geometry::MassModel::new(body).map_err(|e| e.to_string())?;
    crate::theory::start::crossing_start(&model, body.spec.experiment.g_norm, l, tau)
}

/// ε given as the setting `setting`: in (0, 1).
pub fn checked_eps(setting: &'static str, eps: f64) -> Result<f64, RunError> {
    Ok(crate::setting::epsilon(setting, eps)?)
}

/// A list of ε (empty: the body file's), each in (0, 1) and none twice.
pub(crate) fn eps_list(given: &[f64], body: &Body) -> Result<Vec<f64>, RunError> {
    if given.is_empty() {
        return Ok(vec![body.spec.experiment.epsilon]);
    }
    for (k, e) in given.iter().enumerate() {
        checked_eps("eps", *e)?;
        if given[..k].contains(e) {
            return Err(bad("eps", e, "given twice"));
        }
    }
    Ok(given.to_vec())
}

/// A list of ε as the provenance records it.
pub(crate) fn eps_text(eps: &[f64]) -> String {
    eps.iter()
        .map(|e| format!("{e:e}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Records the MuJoCo library a run used (`resolved.mujoco` of its sidecars: `4.2.0`), in a
/// build with the engine.
pub(crate) fn record_mujoco(prov: &mut Provenance) {
    if let Some(v) = crate::mujoco::version() {
        prov.resolve("mujoco", v);
    }
}

/// Most worker threads of one process: 4× the 256 hardware threads of the largest common
/// nodes (2 × 128-core CPUs), where more threads only add their stacks (2 MiB of address space
/// each: 2 GiB at the limit) and their scheduling. A fixed number, not a multiple of this
/// machine's cores, so that a command line checked on one machine is valid on every other
/// (a shard's header is set up again where it is merged).
pub const MAX_THREADS: usize = 1024;

/// Worker threads: none (all cores) or in [1, [`MAX_THREADS`]]. The one check of a thread
/// count: [`pool`] makes it where the threads are made; the MPI path, which makes its pools
/// per rank, makes it before it starts.
pub fn checked_threads(threads: Option<usize>) -> Result<Option<usize>, RunError> {
    match threads {
        Some(t) if !(1..=MAX_THREADS).contains(&t) => Err(bad(
            "threads",
            t,
            &format!("must lie in [1, {MAX_THREADS}] (more threads than that only cost memory)"),
        )),
        t => Ok(t),
    }
}

/// A count of starts in [`min`, [`crate::ensemble::MAX_SAMPLES`]].
pub(crate) fn checked_samples(samples: usize, min: usize) -> Result<usize, RunError> {
    Ok(crate::setting::count(
        "samples",
        samples,
        min,
        crate::ensemble::MAX_SAMPLES,
    )?)
}

/// A positive, finite value of the setting `setting`.
pub(crate) fn positive(setting: &'static str, value: f64) -> Result<f64, RunError> {
    Ok(crate::setting::positive(setting, value)?)
}

/// The ensemble options every ensemble run shares, checked: `samples` starts of the disc of
/// radius `delta` seeded by `seed`, filled as `starts` says, on `engine`, rapier at `full_dt`
/// and the batched RK4 at `dt` (none: its default).
#[allow(clippy::too_many_arguments)]
pub(crate) fn ensemble_options(
    samples: usize,
    delta: f64,
    seed: u64,
    engine: crate::ensemble::Engine,
    starts: capture::StartsChoice,
    full_dt: f64,
    dt: Option<f64>,
) -> Result<crate::ensemble::EnsembleOptions, RunError> {
    // The samples and δ are checked by the ensemble's setters, once.
    let full = crate::rapier::RapierOptions::default()
        .with_dt(full_dt)
        .map_err(|e| bad("full_dt", full_dt, &e.to_string()))?;
    let mut ensemble = crate::ensemble::EnsembleOptions::default()
        .with_samples(samples)?
        .with_delta(delta)?
        .with_seed(seed)
        .with_engine(engine)
        .with_sampling(starts.sampling(samples)?)
        .with_full(full);
    if let Some(dt) = dt {
        ensemble = ensemble
            .with_batch_dt(dt)
            .map_err(|e| bad("dt", dt, &e.to_string()))?;
    }
    Ok(ensemble)
}

/// Records as `batch_dt` the step the batched engine takes at each of `eps` on `body` (read
/// from `path`): `dt` when given, else its default at that ε ([`batch_dt_text`]). A default
/// that changes between versions changes the tables, so the sidecar says which step made them,
/// and a study does not take tables made at another step for its own (`studies::state`).
pub(crate) fn resolve_batch_dt(
    prov: &mut Provenance,
    body: &crate::body::Body,
    path: &Path,
    dt: Option<f64>,
    eps: &[f64],
) -> Result<(), RunError> {
    prov.resolve("batch_dt", batch_dt_text(body, path, dt, eps)?);
    Ok(())
}

/// The batched engine's step at each of `eps` on `body` (`dt` when given, else its default),
/// comma-separated as a sidecar records it.
pub(crate) fn batch_dt_text(
    body: &crate::body::Body,
    path: &Path,
    dt: Option<f64>,
    eps: &[f64],
) -> Result<String, RunError> {
    let rot = crate::reduced::rotation_time_of(body).map_err(|e| RunError::at(path, e))?;
    let steps: Vec<String> = eps
        .iter()
        .map(|&e| {
            let dt = dt.unwrap_or_else(|| crate::reduced::batch::default_dt_fraction(e) * rot);
            format!("{dt:e}")
        })
        .collect();
    Ok(steps.join(","))
}

/// The body file `path` made absolute, as a shard's header records it.
pub(crate) fn absolute(path: &Path) -> Result<PathBuf, RunError> {
    std::fs::canonicalize(path).map_err(|error| {
        RunError::from(crate::output::OutputError::Io {
            path: path.to_path_buf(),
            error,
        })
    })
}

/// One shard of a run (`capture` or `overturn-times` with `--shard`): `spec` parsed, the body
/// file made absolute and the whole run (`whole`, without its shard) written as the command
/// line the merge reads back, then the shard computed by `go` in `pool` into `out`; returns
/// the shard and its file. Failures name the body file.
pub(crate) fn one_shard(
    (spec, whole): (&str, &Run),
    (body, out): (&Path, &Path),
    pool: &rayon::ThreadPool,
    cx: &Context<'_>,
    go: impl FnOnce(
            crate::ensemble::distribute::shard::ShardCall<'_>,
        ) -> Result<PathBuf, crate::ensemble::EnsembleError>
        + Send,
) -> Result<(crate::ensemble::distribute::shard::Shard, PathBuf), RunError> {
    let shard = capture::parse_shard(spec)?;
    let body_file = absolute(body)?;
    let call = crate::ensemble::distribute::shard::ShardCall {
        shard,
        command: cx.lines.render(whole),
        body_file: &body_file,
        out,
        observer: cx.observer,
    };
    let file = pool
        .install(|| go(call))
        .map_err(|e| RunError::at(body, e))?;
    Ok((shard, file))
}

/// A thread pool of `threads` (all cores if none).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, RunError> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = checked_threads(threads)? {
        pool = pool.num_threads(t);
    }
    pool.build().map_err(|e| RunError::Pool(e.to_string()))
}

/// "wrote A", "wrote A and B", "wrote A, B and C".
pub fn wrote(files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    match names.split_last() {
        None => "wrote nothing".to_owned(),
        Some((last, [])) => format!("wrote {last}"),
        Some((last, rest)) => format!("wrote {} and {last}", rest.join(", ")),
    }
}
