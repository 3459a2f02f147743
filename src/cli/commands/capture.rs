//! `overturn capture`.

use crate::cli::args::{
    EngineArg, EnsembleArgs, IntegratorKind, ReducedArgs, StartsArgs, SweepKind,
};
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::capture::ReducedKind;
use overturn::runs::{Capture, RunError, Split, Sweep};
use std::path::PathBuf;

/// Capture statistics of an ensemble: the fractions ending in D2 and D3 against P₁,₂, P₁,₃.
///
/// Capture statistics: N starts uniform in a disc around the body's initial point, each
/// integrated to τ = K; the fractions ending in D2 and D3 (95% intervals: Wilson for random
/// starts, Student-t over the replicas for --sampling sobol) against
/// the predicted P₁,₂ and P₁,₃ at the disc's centre.
///
/// Writes DIR/<body>_capture_samples.csv (one row per start and sweep point) and
/// DIR/<body>_capture.csv (per point: ε, spin scale, ρ*, Θ*, 2ρ*/Θ*, case, k, N, predicted
/// and measured fractions, intervals, z-scores, overturn-time mean and spread).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Body file (TOML).
    pub(crate) body: PathBuf,
    /// Number of starts N.
    #[arg(long, default_value_t = overturn::ensemble::DEFAULT_SAMPLES)]
    pub(crate) samples: usize,
    /// The disc of starts and the threads.
    #[command(flatten)]
    pub(crate) ensemble: EnsembleArgs,
    /// Model: reduced (Liouville, one trajectory at a time), batch (the reduced model,
    /// many trajectories in lock step with RK4: the fast one), rapier (`full` is its old name)
    /// or mujoco (a build with `--features mujoco`).
    #[arg(long, value_enum, default_value_t = EngineArg::Reduced)]
    pub(crate) engine: EngineArg,
    /// How the starts fill the disc.
    #[command(flatten)]
    pub(crate) starts: StartsArgs,
    /// ε (default: the body file's); with --sweep eps, the list of ε.
    #[arg(long)]
    pub(crate) eps: Option<f64>,
    /// Sweep: eps (over --values as ε) or rho (over --values as scales of the rotor spin).
    #[arg(long, value_enum)]
    pub(crate) sweep: Option<SweepKind>,
    /// Values of the sweep.
    #[arg(long, num_args = 1.., value_delimiter = ',')]
    pub(crate) values: Vec<f64>,
    /// The reduced model's integrator.
    #[command(flatten)]
    pub(crate) reduced: ReducedArgs,
    /// Fixed step of the splitting (default: 2e-2·C/|G|), or of RK4 with --engine batch
    /// (default: 0.2·C/|G|, times √(ε/1.25e-4) below ε = 1.25e-4).
    #[arg(long)]
    pub(crate) dt: Option<f64>,
    /// rapier time step (engine rapier): the ensemble step, measured to be enough for the
    /// capture statistics at ε = 1e-3 (docs/full-model.md); scale it with ε below.
    #[arg(long, default_value_t = overturn::rapier::ENSEMBLE_DT)]
    pub(crate) full_dt: f64,
    /// MuJoCo's RK4 step (engine mujoco; default: the ensemble step 0.1, docs/mujoco.md).
    #[arg(long)]
    pub(crate) mujoco_dt: Option<f64>,
    /// Keep no per-sample rows (memory O(chunk) instead of O(N); no samples CSV; such a run
    /// cannot be resumed).
    #[arg(long)]
    pub(crate) no_samples: bool,
    /// Continue an interrupted run from DIR/<body>_capture_samples.csv.partial (the same
    /// arguments are required); the result is that of an uninterrupted run.
    #[arg(long)]
    pub(crate) resume: bool,
    /// With --engine rapier or mujoco: also run the reduced model on the same starts and write their
    /// sample-by-sample agreement to DIR/<body>_capture_paired.csv.
    #[arg(long)]
    pub(crate) paired: bool,
    /// Run one shard of the run: `I/N` (shard I of N, from 0), `slurm` (from
    /// SLURM_ARRAY_TASK_ID, _MIN and _COUNT) or `k8s/N` (from JOB_COMPLETION_INDEX). It
    /// computes samples ⌊I·n/N⌋ … ⌊(I+1)·n/N⌋ − 1 of every point into
    /// DIR/<body>_capture.shard-I-of-N.csv; `overturn merge` makes the tables.
    #[arg(long)]
    pub(crate) shard: Option<String>,
    /// Run across MPI ranks (`mpirun -n R overturn capture … --mpi`; needs a build with
    /// `--features mpi`): rank 0 hands out chunks of samples and writes the tables, the
    /// same bytes for every R. --threads is per rank.
    #[arg(long)]
    pub(crate) mpi: bool,
    /// With --mpi: samples per chunk handed to a rank (default: about 16 chunks per rank
    /// and point, at most 4096).
    #[arg(long)]
    pub(crate) mpi_chunk: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "results/capture")]
    pub(crate) out: PathBuf,
}

impl Args {
    /// The library's run: the flags that only make sense together are checked here.
    pub(crate) fn run(&self) -> Result<Capture, Failure> {
        let needs = |setting, needs, values| {
            Failure::from(RunError::Needs {
                setting,
                needs,
                values,
            })
        };
        let sweep = match self.sweep {
            None if !self.values.is_empty() => {
                return Err(needs("values", "sweep", Some("eps or rho")))
            }
            None => None,
            Some(SweepKind::Eps) => Some(Sweep::Eps(self.values.clone())),
            Some(SweepKind::Rho) => Some(Sweep::Rho(self.values.clone())),
        };
        let split = match (&self.shard, self.mpi, self.mpi_chunk) {
            (Some(_), true, _) => {
                return Err(Failure::from(RunError::Excludes {
                    setting: "mpi",
                    other: "shard",
                    why: "they split a run in two ways: give one",
                }))
            }
            (_, false, Some(_)) => return Err(needs("mpi_chunk", "mpi", None)),
            (Some(s), false, None) => Split::Shard(s.clone()),
            (None, true, chunk) => Split::Mpi(chunk),
            (None, false, None) => Split::Whole,
        };
        Ok(Capture {
            body: self.body.clone(),
            samples: self.samples,
            seed: self.ensemble.seed,
            delta: self.ensemble.delta,
            engine: self.engine.into(),
            starts: self.starts.starts()?,
            eps: self.eps,
            sweep,
            integrator: match self.reduced.integrator {
                IntegratorKind::Dop853 => ReducedKind::Dop853,
                IntegratorKind::Fixed => ReducedKind::Fixed,
            },
            rtol: self.reduced.rtol,
            dt: self.dt,
            full_dt: self.full_dt,
            mujoco_dt: self.mujoco_dt,
            threads: self.ensemble.threads,
            keep_samples: !self.no_samples,
            resume: self.resume,
            paired: self.paired,
            split,
            out: self.out.clone(),
        })
    }
}

/// Runs the capture and prints each point's line and the files.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    let run = a.run()?;
    super::with_context(quiet, |cx| run.execute(prov, cx))
}
