//! Ensembles: many starts of the same body integrated by one engine, with their statistics
//! against the theory, durable and resumable on disk.
//!
//! An ensemble follows the paper's definition (Sect. 4.3): N initial points uniform in a disc
//! of radius δ around the body's initial point M in the (l, L) plane ([`starts`]), each
//! integrated to τ = K by the reduced, the batched or the rapier model ([`capture`]); the outcome
//! of a sample is its domain at τ = K. The summary ([`CaptureSummary`]) sets the fractions
//! ending in D2 and D3, with 95% intervals (Wilson for random starts, Student-t over the
//! replicas for Sobol starts) and z-scores ([`stats`]), against the
//! probabilities P₁,₂, P₁,₃ predicted at M (eqs. (12)–(14)) and averaged over the disc.
//! [`durable::sweep`] runs one ensemble per point of an ε or spin sweep and writes their tables, with
//! the durable samples file of [`durable::resume`]; [`mod@agreement`] compares two ensembles on the same
//! starts; [`per_start::overturn_times`] measures the overturn times against each start's τ*; [`per_start::itinerary`]
//! runs any start (any crossing direction, several crossings) against its predicted itinerary.
//!
//! Sample i is a pure function of (seed, i) (and of the replica i mod R for Sobol starts) and
//! the samples are collected in index order, so the results do not depend on the number of
//! threads. The sampling study (`studies::sampling`) measures what Sobol starts gain over random ones.
//!
//! ## References
//! - J. Bao, A. Neishtadt, "Separatrix crossing in rotation of a body with changing geometry of
//!   masses", Sect. 4.3.
//! - V. I. Arnold, "Small denominators and problems of stability of motion in classical and
//!   celestial mechanics", Russ. Math. Surveys 18 (1963) (the measure definition of the
//!   probability).

pub mod agreement;
pub mod capture;
pub mod distribute;
pub mod durable;
pub mod identity;
pub mod per_start;
pub mod rows;
pub mod starts;
pub mod stats;
pub mod tally;

pub use agreement::{paired, Agreement, PairedOutcomes, Pairs};
pub use capture::{measure, measure_range, measure_streaming, Ranges, CHUNK};
pub use per_start::overturn_times::{overturn_times, OverturnSample, OverturnStats};
pub use rows::{CaptureSample, CaptureSummary};
pub use starts::{DiscStarts, Sampling, Start};
pub use stats::{replicated, wilson, z_score, Fraction, MeanSpread, Replicated, Z95};

use crate::mass_geometry::GeometryError;
use crate::output::OutputError;
use crate::rapier::{RapierError, RapierOptions};
use crate::reduced::{Integrator, ReducedError, DOP853_DEFAULT_ATOL, DOP853_DEFAULT_RTOL};
use crate::rigid_body::Domain;
use crate::theory::TheoryError;

/// Guard on the reduced models: a sample whose |G| drifts by more than this (relative) is
/// stopped. DOP853 at rtol 1e-12 drifts by ~1e-10 over 10⁴ time units and the batched RK4 by
/// ~1e-9 over 10³ (measured), so 1e-6 means the integration went wrong.
pub const REDUCED_NORM_DRIFT_MAX: f64 = crate::reduced::batch::NORM_DRIFT_MAX;

/// Guard on the full models: world angular momentum drift beyond this stops the sample, the
/// guard every full run checks itself against ([`crate::full::FULL_LW_DRIFT_MAX`], with the
/// |G| and kinetic-energy guards beside it).
pub const FULL_LW_DRIFT_MAX: f64 = crate::full::FULL_LW_DRIFT_MAX;

/// Default disc radius δ in the (l, L) plane.
pub const DEFAULT_DELTA: f64 = 0.05;

/// Default number of samples N.
pub const DEFAULT_SAMPLES: usize = 1000;

/// Largest ensemble accepted (a guard against a typo; 10⁷ DOP853 trajectories take about 3
/// hours on 2 cores).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Which model integrates the samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// The reduced Liouville model, one trajectory at a time.
    Reduced,
    /// The rapier model (written `full` in tables and on older command lines).
    #[serde(rename = "full")]
    Rapier,
    /// The reduced model, many trajectories in lock step with classical RK4
    /// ([`crate::reduced::batch`]).
    Batch,
    /// The MuJoCo model (`crate::mujoco::run`; a build with the feature `mujoco`).
    Mujoco,
}

impl std::fmt::Display for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Engine::Reduced => "reduced",
            Engine::Rapier => "full",
            Engine::Batch => "batch",
            Engine::Mujoco => "mujoco",
        })
    }
}

/// How an ensemble is run: [`Default`] gives the paper's set-up (N = 1000, seed 1, δ = 0.05,
/// the reduced model with DOP853 at rtol = atol = 1e-12, the body file's ε) on Sobol starts in
/// 16 replicas (for the same standard error they need fewer samples than random ones: see
/// the sampling study (`studies::sampling`)); the `with_*` setters check their value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnsembleOptions {
    /// Number of samples N.
    pub samples: usize,
    /// Seed of the disc draws.
    pub seed: u64,
    /// Disc radius δ.
    pub delta: f64,
    /// ε (none: the body file's).
    pub eps: Option<f64>,
    /// Which model.
    pub engine: Engine,
    /// Integrator of the reduced model.
    pub reduced: Integrator,
    /// Settings of the rapier model (default: [`RapierOptions::default`] at the ensemble step
    /// [`crate::rapier::ENSEMBLE_DT`]).
    pub full: RapierOptions,
    /// Step of the batched RK4 (none: [`crate::reduced::batch::default_dt`], 0.2·C/|G|, less
    /// below ε = 1.25e-4).
    pub batch_dt: Option<f64>,
    /// MuJoCo's RK4 step (engine mujoco).
    pub mujoco_dt: f64,
    /// How the starts fill the disc.
    pub sampling: Sampling,
}

impl Default for EnsembleOptions {
    fn default() -> Self {
        EnsembleOptions {
            samples: DEFAULT_SAMPLES,
            seed: 1,
            delta: DEFAULT_DELTA,
            eps: None,
            engine: Engine::Reduced,
            reduced: Integrator::Dop853 {
                rtol: DOP853_DEFAULT_RTOL,
                atol: DOP853_DEFAULT_ATOL,
            },
            full: RapierOptions {
                dt: crate::rapier::ENSEMBLE_DT,
                ..RapierOptions::default()
            },
            batch_dt: None,
            mujoco_dt: crate::mujoco::mjcf::ENSEMBLE_DT,
            sampling: Sampling::default_for(DEFAULT_SAMPLES),
        }
    }
}

impl EnsembleOptions {
    /// The settings checked once for a run of `body`, whoever set them (the setters or the
    /// fields): N in [1, [`MAX_SAMPLES`]], the sampling for N, ε (the one set, or the body
    /// file's) in (0, 1). Returns ε.
    pub fn checked(&self, body: &crate::body::Body) -> Result<f64, EnsembleError> {
        crate::setting::count("samples", self.samples, 1, MAX_SAMPLES)?;
        self.sampling.check(self.samples)?;
        Ok(crate::setting::epsilon("eps", body.epsilon_or(self.eps))?)
    }

    /// N samples, in [1, [`MAX_SAMPLES`]].
    pub fn with_samples(mut self, n: usize) -> Result<Self, EnsembleError> {
        self.samples = crate::setting::count("samples", n, 1, MAX_SAMPLES)?;
        Ok(self)
    }

    /// The seed of the disc draws.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The disc radius δ (finite, positive; the disc must lie in the start domain, which the
    /// run checks start by start).
    pub fn with_delta(mut self, delta: f64) -> Result<Self, EnsembleError> {
        self.delta = crate::setting::positive("delta", delta)?;
        Ok(self)
    }

    /// ε, in (0, 1).
    pub fn with_eps(mut self, eps: f64) -> Result<Self, EnsembleError> {
        self.eps = Some(crate::setting::epsilon("eps", eps)?);
        Ok(self)
    }

    /// The engine.
    pub fn with_engine(mut self, engine: Engine) -> Self {
        self.engine = engine;
        self
    }

    /// DOP853 for the reduced model at relative tolerance `rtol` (absolute: `rtol`·|G|).
    pub fn with_dop853(mut self, rtol: f64) -> Result<Self, EnsembleError> {
        let rtol = crate::setting::positive("rtol", rtol)?;
        self.reduced = Integrator::Dop853 { rtol, atol: rtol };
        Ok(self)
    }

    /// Any integrator of the reduced model (its values are checked by the run).
    pub fn with_reduced(mut self, integrator: Integrator) -> Self {
        self.reduced = integrator;
        self
    }

    /// The rapier model's settings (checked by [`RapierOptions`]'s own setters).
    pub fn with_full(mut self, full: RapierOptions) -> Self {
        self.full = full;
        self
    }

    /// MuJoCo's RK4 step (engine mujoco).
    pub fn with_mujoco_dt(mut self, dt: f64) -> Result<Self, EnsembleError> {
        self.mujoco_dt = crate::setting::positive("mujoco_dt", dt)?;
        Ok(self)
    }

    /// How the starts fill the disc (N is checked against it by the run).
    pub fn with_sampling(mut self, sampling: Sampling) -> Self {
        self.sampling = sampling;
        self
    }

    /// The step of the batched RK4 (finite, positive).
    pub fn with_batch_dt(mut self, dt: f64) -> Result<Self, EnsembleError> {
        self.batch_dt = Some(crate::setting::positive("batch_dt", dt)?);
        Ok(self)
    }
}

/// Ensembles that cannot be run as asked.
#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    /// A setting out of its range.
    #[error(transparent)]
    Setting(#[from] crate::setting::SettingError),
    /// A start of the disc lies beyond the poles L = ±|G|.
    #[error(
        "start {index} of the disc has |L| = {} ≥ |G| = {}: the disc radius is too large",
        crate::text::short(big_l.abs()),
        crate::text::short(*g_norm)
    )]
    DiscOutsideSphere {
        /// Sample index.
        index: u64,
        /// Its L.
        big_l: f64,
        /// |G|.
        g_norm: f64,
    },
    /// A start of the disc lies in another domain than its centre M.
    #[error("start {index} of the disc, (l, L) = ({}, {}), lies in {domain}, not in {start} with M: the disc must lie inside the start domain (reduce the radius)", crate::text::short(*l), crate::text::short(*big_l))]
    DiscLeavesDomain {
        /// Sample index.
        index: u64,
        /// Its l.
        l: f64,
        /// Its L.
        big_l: f64,
        /// Its domain.
        domain: Domain,
        /// The domain of M.
        start: Domain,
    },
    /// A start of the disc lies on a separatrix.
    #[error("start {index} of the disc lies on a separatrix")]
    DiscOnSeparatrix {
        /// Sample index.
        index: u64,
    },
    /// The engine is not in this build.
    #[error("the {0} engine is not in this build: build with the cargo feature `{0}`")]
    EngineNotBuilt(&'static str),
    /// The centre of the disc has no predicted crossing in [0, K].
    #[error("the body's initial point has no predicted separatrix crossing in [0, K]: no capture statistics (move the initial point or lengthen the horizon)")]
    NoPredictedCrossing,
    /// The paper gives no capture probabilities for this start.
    #[error("the paper gives capture probabilities for starts in D1 or D4 with Θ* > 0; this start is in {start}")]
    NoCaptureFormula {
        /// The start domain.
        start: Domain,
    },
    /// Two ensembles compared sample by sample do not share their starts.
    #[error("the two ensembles do not have the same starts (same seed, disc and N needed)")]
    NotPaired,
    /// Every sample of an ensemble was stopped by a guard.
    #[error("all {n} samples failed; the first: {first}")]
    AllSamplesFailed {
        /// Samples.
        n: usize,
        /// The first reason.
        first: String,
    },
    /// The samples of an interrupted run do not fit the ensemble asked for.
    #[error("cannot resume: {0}")]
    BadResume(String),
    /// Fewer than two starts crossed: no statistics.
    #[error("only {crossed} of {n} starts crossed a separatrix in [0, K]: no statistics")]
    TooFewCrossings {
        /// Starts that crossed.
        crossed: usize,
        /// Starts run.
        n: usize,
    },
    /// A table resumed by a run at another step of the batched engine than the one that made
    /// its rows (a default that changed between versions).
    #[error("{}: its rows were made at {key} = {was}, this run takes {now}: start it again rather than resume it", table.display())]
    ResumeAtOtherStep {
        /// The table.
        table: std::path::PathBuf,
        /// The sidecar's key.
        key: String,
        /// The step(s) the sidecar names.
        was: String,
        /// This run's.
        now: String,
    },
    /// A run that failed after some of its samples were written: they stay for `resume`.
    #[error("{cause}; the finished chunks are in {}", partial.display())]
    Interrupted {
        /// Why the run stopped.
        cause: Box<EnsembleError>,
        /// The partial samples file.
        partial: std::path::PathBuf,
    },
    /// A failure at one point of a sweep.
    #[error("ε = {}, spin scale {}: {cause}", crate::text::short(*eps), crate::text::short(*spin_scale))]
    AtPoint {
        /// ε of the point.
        eps: f64,
        /// Its spin scale.
        spin_scale: f64,
        /// The failure.
        cause: Box<EnsembleError>,
    },
    /// An interrupted run is in the output directory.
    #[error("{} holds an interrupted run", partial.display())]
    RunInProgress {
        /// Its partial samples file.
        partial: std::path::PathBuf,
    },
    /// Options that do not go together.
    #[error("{0}")]
    Incompatible(&'static str),
    /// Two settings of a capture run that do not go together.
    #[error("{0}")]
    Conflict(durable::sweep::Conflict),
    /// An MPI rank failed (its message names it).
    #[error("{0}")]
    RankFailed(String),
    /// A shard specification that cannot be used.
    #[error("{0}")]
    BadShard(String),
    /// A shard file that cannot be read or does not hold its rows.
    #[error("{}: {why}", path.display())]
    CorruptShard {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        why: String,
    },
    /// A file (a shard, an interrupted run) of another run: the settings that differ.
    #[error("{}: belongs to another run: {}", path.display(), identity::describe(differences, file, |s| s.to_owned()))]
    OtherRun {
        /// The file.
        path: std::path::PathBuf,
        /// What it is: `shard`, `interrupted run`.
        file: &'static str,
        /// The settings that differ.
        differences: Vec<identity::Difference>,
    },
    /// A shard file of another run.
    #[error("{}: {why}", path.display())]
    ForeignShard {
        /// The file.
        path: std::path::PathBuf,
        /// How it differs.
        why: String,
    },
    /// The same shard twice.
    #[error("shard {index} is given twice: {} and {}", first.display(), second.display())]
    DuplicateShard {
        /// I.
        index: usize,
        /// One file.
        first: std::path::PathBuf,
        /// The other.
        second: std::path::PathBuf,
    },
    /// Shards missing from a merge.
    #[error("{} of {count} shards are missing (shards {}): sample indices {ranges} of every point; nothing was written", missing.len(), crate::text::elide(&missing.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")))]
    MissingShards {
        /// N.
        count: usize,
        /// The missing I.
        missing: Vec<usize>,
        /// Their index ranges.
        ranges: String,
    },
    /// N does not fit the Sobol replicas.
    #[error("{0}")]
    SamplingMismatch(String),
    /// Mass geometry.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Theory.
    #[error(transparent)]
    Theory(#[from] TheoryError),
    /// Reduced model.
    #[error(transparent)]
    Reduced(#[from] ReducedError),
    /// Rapier model.
    #[error(transparent)]
    Rapier(#[from] RapierError),
    /// Files of the run.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl EnsembleError {
    /// A stable identifier, e.g. `ensemble.disc_leaves_domain`; a wrapped error keeps its own.
    pub fn kind(&self) -> &'static str {
        match self {
            EnsembleError::DiscOutsideSphere { .. } => "ensemble.disc_outside_sphere",
            EnsembleError::DiscLeavesDomain { .. } => "ensemble.disc_leaves_domain",
            EnsembleError::DiscOnSeparatrix { .. } => "ensemble.disc_on_separatrix",
            EnsembleError::NoPredictedCrossing => "ensemble.no_predicted_crossing",
            EnsembleError::EngineNotBuilt(_) => "ensemble.engine_not_built",
            EnsembleError::NoCaptureFormula { .. } => "ensemble.no_capture_formula",
            EnsembleError::NotPaired => "ensemble.not_paired",
            EnsembleError::AllSamplesFailed { .. } => "ensemble.all_samples_failed",
            EnsembleError::BadResume(_) => "ensemble.bad_resume",
            EnsembleError::TooFewCrossings { .. } => "ensemble.too_few_crossings",
            EnsembleError::Setting(_) => "ensemble.setting",
            EnsembleError::ResumeAtOtherStep { .. } => "ensemble.resume_at_other_step",
            EnsembleError::Interrupted { cause, .. } | EnsembleError::AtPoint { cause, .. } => {
                cause.kind()
            }
            EnsembleError::RunInProgress { .. } => "ensemble.run_in_progress",
            EnsembleError::Incompatible(_) | EnsembleError::Conflict(_) => "ensemble.incompatible",
            EnsembleError::SamplingMismatch(_) => "ensemble.sampling_mismatch",
            EnsembleError::RankFailed(_) => "ensemble.rank_failed",
            EnsembleError::BadShard(_) => "ensemble.bad_shard",
            EnsembleError::CorruptShard { .. } => "ensemble.corrupt_shard",
            EnsembleError::ForeignShard { .. } => "ensemble.foreign_shard",
            EnsembleError::OtherRun { .. } => "ensemble.other_run",
            EnsembleError::DuplicateShard { .. } => "ensemble.duplicate_shard",
            EnsembleError::MissingShards { .. } => "ensemble.missing_shards",
            EnsembleError::Geometry(e) => e.kind(),
            EnsembleError::Theory(e) => e.kind(),
            EnsembleError::Reduced(e) => e.kind(),
            EnsembleError::Rapier(e) => e.kind(),
            EnsembleError::Output(e) => e.kind(),
        }
    }
}
