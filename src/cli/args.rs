//! The command line: clap's description of every subcommand and its options, and the enums
//! of the command line mapped onto the library's.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Free rotation of a body with slowly moving parts, against the Bao–Neishtadt theory.
#[derive(Debug, Parser)]
#[command(name = "overturn", version, about)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
    /// Print nothing but errors.
    #[arg(long, short, global = true)]
    pub(crate) quiet: bool,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Adiabatic prediction for the body's initial point: I0, τ*, Θ*, ρ*, case, k, P₁,₂, P₁,₃.
    ///
    /// Writes DIR/<body>_predict.csv (one summary row) and DIR/<body>_slow.csv (A, B, C, S, S̃,
    /// Θ, ρ, f over τ ∈ [0, K]).
    Predict {
        /// Body file (TOML), e.g. bodies/symmetric.toml.
        body: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "results/predict")]
        out: PathBuf,
    },
    /// Integrate the reduced (Liouville) model from the body's initial point to τ = K.
    ///
    /// Writes DIR/<body>_reduced_<integrator>.csv (the trajectory: t, τ, G, |G|, H0, E, action,
    /// domain, l, L), DIR/<body>_reduced_<integrator>_transitions.csv (every domain transition)
    /// and DIR/<body>_reduced_<integrator>_summary.csv (start domain, I0, τ* predicted, first
    /// crossing measured, final domain, conservation and cost figures).
    Reduced {
        /// Body file (TOML).
        body: PathBuf,
        /// ε (default: the body file's experiment.epsilon).
        #[arg(long)]
        eps: Option<f64>,
        /// Integrator: dop853 (adaptive reference) or fixed (Lie–Poisson splitting).
        #[arg(long, value_enum, default_value_t = IntegratorKind::Dop853)]
        integrator: IntegratorKind,
        /// DOP853 relative tolerance (absolute tolerance: the same times |G|).
        #[arg(long, default_value_t = overturn::reduced::DOP853_DEFAULT_RTOL)]
        rtol: f64,
        /// Fixed step in t (default: 2e-2·C/|G|).
        #[arg(long)]
        dt: Option<f64>,
        /// Composition of the fixed-step splitting.
        #[arg(long, value_enum, default_value_t = SchemeArg::from(overturn::reduced::FIXED_DEFAULT_SCHEME))]
        scheme: SchemeArg,
        /// Number of output rows of the trajectory over [0, K] (0: none).
        #[arg(long, default_value_t = overturn::experiment::REDUCED_DEFAULT_SAMPLES)]
        rows: usize,
        /// Output directory.
        #[arg(long, default_value = "results/reduced")]
        out: PathBuf,
    },
    /// Run the full rapier model (impulse joints with motors) from the body's initial point.
    ///
    /// Writes DIR/<body>_full.csv (t, τ, G in principal axes, |G|, E, action, domain, world
    /// angular momentum, its drift, kinetic energy, tracking errors), DIR/<body>_full_transitions.csv
    /// and DIR/<body>_full_summary.csv.
    Full {
        /// Body file (TOML; not the abstract kind).
        body: PathBuf,
        #[command(flatten)]
        rapier: RapierArgs,
        /// Instead of one run: runs at dt, dt/2, dt/4 and writes DIR/<body>_dt_study.csv with the
        /// observed orders and Richardson-extrapolated values (world L drift, kinetic energy,
        /// action and G at t_end).
        #[arg(long)]
        dt_study: bool,
        /// The engine: rapier, or MuJoCo (a build with `--features mujoco`; RK4 at --mujoco-dt,
        /// the part joints driven by feed-forward; writes DIR/<body>_mujoco*.csv instead).
        #[arg(long, value_enum, default_value_t = FullEngine::Rapier)]
        engine: FullEngine,
        /// MuJoCo's RK4 step (with --engine mujoco).
        #[arg(long, default_value_t = overturn::mujoco::mjcf::DEFAULT_TIMESTEP)]
        mujoco_dt: f64,
        /// Output directory.
        #[arg(long, default_value = "results/full")]
        out: PathBuf,
    },
    /// Run the rapier and the reduced model from the same state and compare them: writes
    /// DIR/<body>_compare.csv (both G(t) in principal axes, their difference, both domains) and
    /// DIR/<body>_compare_summary.csv (both crossings, both final domains, a verdict).
    Compare {
        /// Body file (TOML; not the abstract kind).
        body: PathBuf,
        #[command(flatten)]
        rapier: RapierArgs,
        /// Also run rapier at dt/2 and dt/4 (in parallel) and compare the Richardson-extrapolated
        /// G, (8 G(dt/4) − 6 G(dt/2) + G(dt))/3, which removes rapier's first-order error.
        #[arg(long)]
        richardson: bool,
        /// `rapier,mujoco`: the three-way comparison (a build with `--features mujoco`):
        /// rapier, MuJoCo (RK4 at --mujoco-dt) and the reduced model, against each other; writes
        /// DIR/<body>_engines.csv, DIR/<body>_engines_summary.csv (a line per engine: crossing,
        /// final domain, |ΔG| against the reduced model, drift, tracking, cost) and
        /// DIR/<body>_engines.png instead.
        #[arg(long, value_delimiter = ',')]
        engines: Option<Vec<String>>,
        /// MuJoCo's RK4 step (with --engines).
        #[arg(long, default_value_t = overturn::mujoco::mjcf::DEFAULT_TIMESTEP)]
        mujoco_dt: f64,
        /// Output directory.
        #[arg(long, default_value = "results/compare")]
        out: PathBuf,
    },
    /// Capture statistics: N starts uniform in a disc around the body's initial point, each
    /// integrated to τ = K; the fractions ending in D2 and D3 (95% intervals: Wilson for random
    /// starts, Student-t over the replicas for --sampling sobol) against
    /// the predicted P₁,₂ and P₁,₃ at the disc's centre.
    ///
    /// Writes DIR/<body>_capture_samples.csv (one row per start and sweep point) and
    /// DIR/<body>_capture.csv (per point: ε, spin scale, ρ*, Θ*, 2ρ*/Θ*, case, k, N, predicted
    /// and measured fractions, intervals, z-scores, overturn-time mean and spread).
    Capture {
        /// Body file (TOML).
        body: PathBuf,
        /// Number of starts N.
        #[arg(long, default_value_t = 1000)]
        samples: usize,
        /// Seed (start i uses (seed, i), whatever the thread count).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Radius δ of the disc in the (l, L) plane.
        #[arg(long, default_value_t = overturn::ensemble::DEFAULT_DELTA)]
        delta: f64,
        /// Model: reduced (Liouville, one trajectory at a time), batch (the reduced model,
        /// many trajectories in lock step with RK4: the fast one) or full (rapier).
        #[arg(long, value_enum, default_value_t = EngineArg::Reduced)]
        engine: EngineArg,
        /// How the starts fill the disc: sobol (R scrambled Sobol replicas, replicate mean with
        /// a Student-t interval) or random (plain Monte Carlo, Wilson intervals).
        #[arg(long, value_enum, default_value_t = SamplingArg::Sobol)]
        sampling: SamplingArg,
        /// With --sampling sobol: the number of replicas R, 2 … 4096 (default 16, or more when
        /// N > 16·65536: a replica holds at most 65536 points).
        #[arg(long)]
        replicas: Option<u32>,
        /// ε (default: the body file's); with --sweep eps, the list of ε.
        #[arg(long)]
        eps: Option<f64>,
        /// Sweep: eps (over --values as ε) or rho (over --values as scales of the rotor spin).
        #[arg(long, value_enum)]
        sweep: Option<SweepKind>,
        /// Values of the sweep.
        #[arg(long, num_args = 1.., value_delimiter = ',')]
        values: Vec<f64>,
        /// Reduced model: dop853 or fixed (Lie–Poisson splitting).
        #[arg(long, value_enum, default_value_t = IntegratorKind::Dop853)]
        integrator: IntegratorKind,
        /// DOP853 relative tolerance.
        #[arg(long, default_value_t = overturn::reduced::DOP853_DEFAULT_RTOL)]
        rtol: f64,
        /// Fixed step of the splitting, or of RK4 with --engine batch (default: 2e-2·C/|G|).
        #[arg(long)]
        dt: Option<f64>,
        /// rapier time step (engine full): the ensemble step, measured to be enough for the
        /// capture statistics at ε = 1e-3 (docs/full-model.md); scale it with ε below.
        #[arg(long, default_value_t = overturn::full::ENSEMBLE_DT)]
        full_dt: f64,
        /// MuJoCo's RK4 step (engine mujoco; default 1e-3).
        #[arg(long)]
        mujoco_dt: Option<f64>,
        /// Worker threads (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Keep no per-sample rows (memory O(chunk) instead of O(N); no samples CSV; such a run
        /// cannot be resumed).
        #[arg(long)]
        no_samples: bool,
        /// Continue an interrupted run from DIR/<body>_capture_samples.csv.partial (the same
        /// arguments are required); the result is that of an uninterrupted run.
        #[arg(long)]
        resume: bool,
        /// With --engine full: also run the reduced model on the same starts and write their
        /// sample-by-sample agreement to DIR/<body>_capture_paired.csv.
        #[arg(long)]
        paired: bool,
        /// Run one shard of the run: `I/N` (shard I of N, from 0), `slurm` (from
        /// SLURM_ARRAY_TASK_ID, _MIN and _COUNT) or `k8s/N` (from JOB_COMPLETION_INDEX). It
        /// computes samples ⌊I·n/N⌋ … ⌊(I+1)·n/N⌋ − 1 of every point into
        /// DIR/<body>_capture.shard-I-of-N.csv; `overturn merge` makes the tables.
        #[arg(long)]
        shard: Option<String>,
        /// Run across MPI ranks (`mpirun -n R overturn capture … --mpi`; needs a build with
        /// `--features mpi`): rank 0 hands out chunks of samples and writes the tables, the
        /// same bytes for every R. --threads is per rank.
        #[arg(long)]
        mpi: bool,
        /// With --mpi: samples per chunk handed to a rank (default: about 16 chunks per rank
        /// and point, at most 4096).
        #[arg(long)]
        mpi_chunk: Option<usize>,
        /// Output directory.
        #[arg(long, default_value = "results/capture")]
        out: PathBuf,
    },
    /// Merge the shards of a capture run (`capture … --shard I/N`) or of an overturn-time run
    /// (`overturn-times … --shard I/N`) into its tables, the same bytes as the run on one
    /// machine: refuses shards of another run, duplicates and an incomplete set (naming the
    /// missing sample ranges).
    ///
    /// Writes the files the run writes, into --out (default: the run's own --out).
    Merge {
        /// Shard files, or directories holding them.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output directory (default: the --out of the shards' command line).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The measured gain of Sobol starts: for each body and ε, the variance of the fraction
    /// P₁,₂ over replicas of random and of scrambled-Sobol starts at n = 2^m points per replica
    /// (batched reduced model), their ratio, and a log–log figure.
    ///
    /// Writes DIR/sampling_study.csv (one row per body, ε and n; rewritten after each body and
    /// ε, so --resume keeps the finished ones) and DIR/sampling_gain.png, .svg.
    SamplingStudy {
        /// Body files (TOML).
        #[arg(required = true)]
        bodies: Vec<PathBuf>,
        /// The ε of the study.
        #[arg(long, num_args = 1.., value_delimiter = ',', default_values_t = [2e-3, 1e-3, 5e-4])]
        eps: Vec<f64>,
        /// Smallest m of n = 2^m points per replica.
        #[arg(long, default_value_t = 8)]
        min_log2: u32,
        /// Largest m (at most 16).
        #[arg(long, default_value_t = 16)]
        max_log2: u32,
        /// Sobol replicas.
        #[arg(long, default_value_t = overturn::ensemble::starts::DEFAULT_REPLICAS)]
        replicas: u32,
        /// Random replicas (the measured check of the binomial variance).
        #[arg(long, default_value_t = 8)]
        random_replicas: u32,
        /// Seed of both samplings.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Radius δ of the disc.
        #[arg(long, default_value_t = overturn::ensemble::DEFAULT_DELTA)]
        delta: f64,
        /// Worker threads (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Keep the (body, ε) cells already in DIR/sampling_study.csv with these settings.
        #[arg(long)]
        resume: bool,
        /// Output directory.
        #[arg(long, default_value = "results/sampling")]
        out: PathBuf,
    },
    /// Write the body for another tool: `export mjcf BODY` (MuJoCo XML and the prescribed joint
    /// trajectories).
    Export {
        /// What to write.
        #[command(subcommand)]
        what: ExportWhat,
    },
    /// Write the reduced model's slow table (the nodes of A, B, C, f1, f2, f3 over τ ∈ [0, K])
    /// and an ensemble's initial points, for running the same ensemble elsewhere (the Python
    /// baselines of benches/baselines).
    ///
    /// Writes DIR/<body>_table.csv (segment, τ, A, B, C, f1, f2, f3: within a segment the nodes
    /// are uniform and the table is the 4-point Lagrange cubic through them) and
    /// DIR/<body>_starts.csv (index, G1, G2, G3 of N starts of the capture disc).
    ExportTable {
        /// Body file (TOML).
        body: PathBuf,
        /// Number of starts.
        #[arg(long, default_value_t = 10_000)]
        samples: usize,
        /// Seed of the starts.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Radius δ of the disc.
        #[arg(long, default_value_t = overturn::ensemble::DEFAULT_DELTA)]
        delta: f64,
        /// Output directory.
        #[arg(long, default_value = "target/baselines")]
        out: PathBuf,
    },
    /// Regenerate every table and figure of results/ from the shipped bodies, and
    /// results/README.md listing each file, what it shows and the command that made it.
    ///
    /// --quick runs the same steps with small ensembles and short rapier runs, into
    /// target/paper-quick (docs/results.md gives the sizes and times).
    Paper {
        /// Small ensembles and short runs (a check of the pipeline, not results for a paper).
        #[arg(long)]
        quick: bool,
        /// Output directory (default: results, or target/paper-quick with --quick).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Directory of the shipped bodies.
        #[arg(long, default_value = "bodies")]
        bodies: PathBuf,
    },
    /// The rapier model's evidence for the capture statistics: for each body and ε of the plan
    /// (the four capture bodies at ε = 1e-3, rotor_case1 also at 5e-4), a rapier ensemble, the
    /// reduced model (batched) on the same Sobol starts and on many more, then DIR/evidence.csv
    /// (fractions against the formula, the rapier fraction with the reduced model as control
    /// variate, McNemar's paired test, agreement, overturn-time offsets, accuracy) and
    /// DIR/evidence.png. Hours: started again it skips the finished runs and resumes an
    /// interrupted one; `--commands` prints the capture lines to shard on a cluster (merge their
    /// shards into the folders named by --out).
    Evidence {
        /// One short ensemble (a check of the pipeline, not evidence).
        #[arg(long)]
        quick: bool,
        /// The rapier step at ε = 1e-3; an entry at ε runs at this·ε/1e-3 (dt/ε fixed).
        #[arg(long, default_value_t = overturn::full::ENSEMBLE_DT)]
        full_dt: f64,
        /// Worker threads per run (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Print the capture command lines and their state, and run nothing.
        #[arg(long)]
        commands: bool,
        /// Run these instead of the plan: BODY@EPS (a body of --bodies and ε as written),
        /// comma-separated or repeated.
        #[arg(long = "entry", value_delimiter = ',')]
        entries: Vec<String>,
        /// Rapier starts of every entry (default: the plan's, or 512 for --entry).
        #[arg(long)]
        samples: Option<usize>,
        /// Starts of the large reduced run of every entry, the control variate (default: the
        /// plan's, 65536).
        #[arg(long)]
        large: Option<usize>,
        /// Sobol replicas of every entry (default: the plan's, 16).
        #[arg(long)]
        replicas: Option<u32>,
        /// Output directory.
        #[arg(long, default_value = "results/evidence")]
        out: PathBuf,
        /// Directory of the shipped bodies.
        #[arg(long, default_value = "bodies")]
        bodies: PathBuf,
    },
    /// The finite-ε law of the capture probability: for Case I and Case II with k = 1, 2, 3,
    /// two disc radii and ε from 4e-3 down to 1.25e-4, a capture run each (batched engine,
    /// Sobol starts, summary only), then DIR/convergence.csv (the departures from the formula),
    /// DIR/convergence_fit.csv (their power of ε with 95% intervals, and of the overturn-time
    /// offset) and DIR/convergence.png. Hours: the tables are written again after every run,
    /// and started again it skips the finished runs; `--commands` prints the capture lines to
    /// shard on a cluster.
    Convergence {
        /// Three short runs (a check of the pipeline, not the law).
        #[arg(long)]
        quick: bool,
        /// Worker threads per run (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Print the capture command lines and their state, and run nothing.
        #[arg(long)]
        commands: bool,
        /// Write the tables and the figure from the runs finished so far, and run nothing.
        #[arg(long)]
        tables_only: bool,
        /// Output directory.
        #[arg(long, default_value = "results/convergence")]
        out: PathBuf,
        /// Directory of the shipped bodies.
        #[arg(long, default_value = "bodies")]
        bodies: PathBuf,
    },
    /// Draw the figures (PNG and SVG) from the tables of a results directory into DIR/figures:
    /// the phase portrait at two τ, the trajectory on the sphere, the action against τ, the
    /// capture sawtooth, rapier against the reduced model, and the drift against dt.
    Figures {
        /// The results directory (as written by `overturn paper`).
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Directory of the shipped bodies (for the moments of inertia at each τ).
        #[arg(long, default_value = "bodies")]
        bodies: PathBuf,
        /// The two ε of the spin sweeps shown in the sawtooth (DIR/capture/rho_<ε>).
        #[arg(long, value_delimiter = ',', default_value = "1e-3,5e-4")]
        rho_eps: Vec<String>,
    },
    /// Itineraries: starts of the disc integrated over [0, K] for any start domain and any
    /// S(τ) (a start in D2 or D3 that must leave, several crossings), their final domains,
    /// domain changes and crossing times against the predicted itinerary (docs/crossings.md),
    /// at M and averaged over the starts' own itineraries.
    ///
    /// Writes DIR/<body>_itinerary.csv (per ε, quantity and outcome: predicted, measured, 95%
    /// interval, z), DIR/<body>_itinerary_offsets.csv (per ε: the crossing times against each
    /// start's roots, in units of ε) and DIR/<body>_itinerary_samples.csv (every sample, the
    /// capture run's columns). The tables are written again after each ε, so an interrupted
    /// run keeps the finished ones; an ε is minutes on the batched engine.
    Itinerary {
        /// Body file (TOML).
        body: PathBuf,
        /// Values of ε (default: the body file's).
        #[arg(long, num_args = 1.., value_delimiter = ',')]
        eps: Vec<f64>,
        /// Number of starts N per ε.
        #[arg(long, default_value_t = 4096)]
        samples: usize,
        /// Seed (start i uses (seed, i), whatever the thread count).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Radius δ of the disc in the (l, L) plane.
        #[arg(long, default_value_t = overturn::ensemble::DEFAULT_DELTA)]
        delta: f64,
        /// Model: batch (the fast one), reduced (DOP853) or full (rapier).
        #[arg(long, value_enum, default_value_t = EngineArg::Batch)]
        engine: EngineArg,
        /// How the starts fill the disc (as for capture).
        #[arg(long, value_enum, default_value_t = SamplingArg::Sobol)]
        sampling: SamplingArg,
        /// With --sampling sobol: the number of replicas R (default 16).
        #[arg(long)]
        replicas: Option<u32>,
        /// Fixed step of RK4 with --engine batch (default: 2e-2·C/|G|).
        #[arg(long)]
        dt: Option<f64>,
        /// rapier time step (engine full).
        #[arg(long, default_value_t = overturn::full::ENSEMBLE_DT)]
        full_dt: f64,
        /// Worker threads (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Write no samples table (it is 170 bytes per start and ε).
        #[arg(long)]
        no_samples: bool,
        /// Output directory.
        #[arg(long, default_value = "results/itinerary")]
        out: PathBuf,
    },
    /// Overturn times: starts uniform in a disc around the body's initial point, each integrated
    /// (reduced model) to its first transition, against each start's predicted τ*.
    ///
    /// Writes DIR/<body>_overturn_samples.csv (one row per start and ε) and
    /// DIR/<body>_overturn_summary.csv (per ε: n, mean and spread of τ_measured − τ*); with
    /// --shard, a shard file that `overturn merge` makes the tables from.
    OverturnTimes {
        /// Body file (TOML).
        body: PathBuf,
        /// Values of ε (default: the body file's).
        #[arg(long, num_args = 1.., value_delimiter = ',')]
        eps: Vec<f64>,
        /// Number of starts.
        #[arg(long, default_value_t = 400)]
        samples: usize,
        /// Radius δ of the disc in the (l, L) plane.
        #[arg(long, default_value_t = overturn::ensemble::DEFAULT_DELTA)]
        delta: f64,
        /// Seed of the starts (sample i uses (seed, i), whatever the order of the runs).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Fixed step in t of the splitting used (default: 2e-2·C/|G|).
        #[arg(long)]
        dt: Option<f64>,
        /// Worker threads (default: all cores); the results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Run one shard of the run: `I/N`, `slurm` or `k8s/N` as for `capture --shard`;
        /// computes starts ⌊I·n/N⌋ … ⌊(I+1)·n/N⌋ − 1 of every ε (crossed or not) into
        /// DIR/<body>_overturn.shard-I-of-N.csv; `overturn merge` makes the tables.
        #[arg(long)]
        shard: Option<String>,
        /// Output directory.
        #[arg(long, default_value = "results/overturn")]
        out: PathBuf,
    },
}

/// Options shared by the commands that run the rapier model.
#[derive(Debug, clap::Args)]
pub(crate) struct RapierArgs {
    /// ε (default: the body file's).
    #[arg(long)]
    pub(crate) eps: Option<f64>,
    /// rapier time step.
    #[arg(long, default_value_t = overturn::full::DEFAULT_DT)]
    pub(crate) dt: f64,
    /// rapier substeps per step.
    #[arg(long, default_value_t = overturn::full::DEFAULT_SUBSTEPS)]
    pub(crate) substeps: usize,
    /// Gyroscopic term: rapier's own (first order) or a symmetric splitting around each step
    /// (default: strang with impulse joints; multibody joints need rapier's).
    #[arg(long, value_enum)]
    pub(crate) gyro: Option<GyroArg>,
    /// How the parts are joined to the base.
    #[arg(long, value_enum, default_value_t = JointsArg::from(overturn::full::FullOptions::default().joints))]
    pub(crate) joints: JointsArg,
    /// rapier's unbiased joint passes after the position update (0 keeps the world angular
    /// momentum best, 1 follows G better).
    #[arg(long, default_value_t = 0)]
    pub(crate) stabilization: usize,
    /// Stiffness of the point masses' position motors (per unit mass).
    #[arg(long, default_value_t = overturn::full::FullOptions::default().motor_stiffness)]
    pub(crate) motor_stiffness: f64,
    /// Damping of the point masses' position motors (per unit mass).
    #[arg(long, default_value_t = overturn::full::FullOptions::default().motor_damping)]
    pub(crate) motor_damping: f64,
    /// End time (default: K/ε, the whole horizon).
    #[arg(long)]
    pub(crate) t_end: Option<f64>,
    /// Number of output rows of the trajectory.
    #[arg(long, default_value_t = 2000)]
    pub(crate) rows: usize,
}

/// The engine of `full`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum FullEngine {
    /// The rapier model.
    Rapier,
    /// The MuJoCo model (feature `mujoco`).
    Mujoco,
}

/// What a sweep of `capture` varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum SweepKind {
    /// ε, over --values.
    Eps,
    /// The rotors' spin scale, over --values.
    Rho,
}

/// The reduced model's integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum IntegratorKind {
    /// DOP853, adaptive.
    Dop853,
    /// The fixed-step Lie–Poisson splitting.
    Fixed,
}

/// Which model integrates the samples ([`overturn::ensemble::Engine`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum EngineArg {
    /// The reduced Liouville model, one trajectory at a time.
    Reduced,
    /// The rapier model.
    Full,
    /// The reduced model, many trajectories in lock step with RK4 (the fast one).
    Batch,
    /// The MuJoCo model (a build with `--features mujoco`).
    Mujoco,
}

impl From<EngineArg> for overturn::ensemble::Engine {
    fn from(e: EngineArg) -> Self {
        match e {
            EngineArg::Reduced => Self::Reduced,
            EngineArg::Full => Self::Full,
            EngineArg::Batch => Self::Batch,
            EngineArg::Mujoco => Self::Mujoco,
        }
    }
}

/// How the starts fill the disc ([`overturn::ensemble::Sampling`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum SamplingArg {
    /// Plain Monte Carlo: independent uniform starts.
    Random,
    /// Randomised quasi-Monte Carlo: scrambled Sobol replicas.
    Sobol,
}

impl SamplingArg {
    /// The library's sampling of `samples` starts, with `replicas` (given only with sobol;
    /// default [`overturn::ensemble::Sampling::default_for`]).
    pub(crate) fn sampling(
        self,
        replicas: Option<u32>,
        samples: usize,
    ) -> anyhow::Result<overturn::ensemble::Sampling> {
        match (self, replicas) {
            (SamplingArg::Random, None) => Ok(overturn::ensemble::Sampling::Random),
            (SamplingArg::Random, Some(_)) => {
                anyhow::bail!("--replicas counts Sobol replicas: it needs --sampling sobol")
            }
            (SamplingArg::Sobol, None) => Ok(overturn::ensemble::Sampling::default_for(samples)),
            (SamplingArg::Sobol, Some(r)) => overturn::ensemble::Sampling::sobol(r)
                .map_err(|e| anyhow::anyhow!("--replicas: {e}")),
        }
    }
}

/// How the parts are joined to the base ([`overturn::full::Joints`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum JointsArg {
    /// Impulse joints with motors.
    Impulse,
    /// One multibody driven by joint motors.
    MultibodyMotor,
    /// One multibody with kinematic links and the reaction returned by hand.
    MultibodyKinematic,
}

impl From<JointsArg> for overturn::full::Joints {
    fn from(j: JointsArg) -> Self {
        match j {
            JointsArg::Impulse => Self::Impulse,
            JointsArg::MultibodyMotor => Self::MultibodyMotor,
            JointsArg::MultibodyKinematic => Self::MultibodyKinematic,
        }
    }
}

impl From<overturn::full::Joints> for JointsArg {
    fn from(j: overturn::full::Joints) -> Self {
        match j {
            overturn::full::Joints::Impulse => Self::Impulse,
            overturn::full::Joints::MultibodyMotor => Self::MultibodyMotor,
            overturn::full::Joints::MultibodyKinematic => Self::MultibodyKinematic,
        }
    }
}

/// The gyroscopic term ([`overturn::full::Gyro`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum GyroArg {
    /// rapier's own (first order).
    Rapier,
    /// A symmetric splitting around each rapier step.
    Strang,
}

impl From<GyroArg> for overturn::full::Gyro {
    fn from(g: GyroArg) -> Self {
        match g {
            GyroArg::Rapier => Self::Rapier,
            GyroArg::Strang => Self::Strang,
        }
    }
}

/// The composition of the fixed-step splitting ([`overturn::reduced::Composition`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum SchemeArg {
    /// The Strang step (order 2).
    Strang,
    /// Yoshida's triple jump (order 4).
    Yoshida4,
    /// Suzuki's fractal composition (order 4).
    Suzuki4,
}

impl From<SchemeArg> for overturn::reduced::Composition {
    fn from(s: SchemeArg) -> Self {
        match s {
            SchemeArg::Strang => Self::Strang,
            SchemeArg::Yoshida4 => Self::Yoshida4,
            SchemeArg::Suzuki4 => Self::Suzuki4,
        }
    }
}

impl From<overturn::reduced::Composition> for SchemeArg {
    fn from(s: overturn::reduced::Composition) -> Self {
        match s {
            overturn::reduced::Composition::Strang => Self::Strang,
            overturn::reduced::Composition::Yoshida4 => Self::Yoshida4,
            overturn::reduced::Composition::Suzuki4 => Self::Suzuki4,
        }
    }
}

/// What `overturn export` writes.
#[derive(Debug, Subcommand)]
pub enum ExportWhat {
    /// The body as MuJoCo XML (MJCF): the base a free body with its mass properties, point
    /// masses on slide joints (one along a line path, three along the base axes for a curve),
    /// rotors on hinges, a motor on every part joint; no gravity, no contacts, RK4; the keyframe
    /// `start` is the body's initial G, world = principal frame at t = 0.
    ///
    /// Writes DIR/<body>.xml and DIR/<body>_trajectory.csv (t, τ, joint, kind, qpos index, q,
    /// dq/dt, d²q/dt²: the prescribed coordinates of every part joint at --rows times over
    /// [0, K/ε]). The method: docs/mujoco.md.
    Mjcf {
        /// Body file (TOML).
        body: PathBuf,
        /// ε (default: the body file's).
        #[arg(long)]
        eps: Option<f64>,
        /// RK4 step written into the file.
        #[arg(long, default_value_t = overturn::mujoco::mjcf::DEFAULT_TIMESTEP)]
        dt: f64,
        /// Times in the trajectory table, evenly spread over [0, K/ε].
        #[arg(long, default_value_t = 1001)]
        rows: usize,
        /// Output directory.
        #[arg(long, default_value = "results/mjcf")]
        out: PathBuf,
    },
}
