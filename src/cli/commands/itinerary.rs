//! `overturn itinerary`.

use crate::cli::args::{EngineArg, EnsembleArgs, StartsArgs};
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::Itinerary;
use std::path::PathBuf;

/// Starts of any domain against their predicted itinerary (several crossings).
///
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
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Body file (TOML).
    pub(crate) body: PathBuf,
    /// Values of ε (default: the body file's).
    #[arg(long, num_args = 1.., value_delimiter = ',')]
    pub(crate) eps: Vec<f64>,
    /// Number of starts N per ε.
    #[arg(long, default_value_t = 4096)]
    pub(crate) samples: usize,
    /// The disc of starts and the threads.
    #[command(flatten)]
    pub(crate) ensemble: EnsembleArgs,
    /// Model: batch (the fast one), reduced (DOP853) or rapier (`full` is its old name).
    #[arg(long, value_enum, default_value_t = EngineArg::Batch)]
    pub(crate) engine: EngineArg,
    /// How the starts fill the disc.
    #[command(flatten)]
    pub(crate) starts: StartsArgs,
    /// Fixed step of RK4 with --engine batch (default: 0.2·C/|G|, times √(ε/1.25e-4) below
    /// ε = 1.25e-4).
    #[arg(long)]
    pub(crate) dt: Option<f64>,
    /// rapier time step (engine rapier).
    #[arg(long, default_value_t = overturn::rapier::ENSEMBLE_DT)]
    pub(crate) full_dt: f64,
    /// Write no samples table (it is 170 bytes per start and ε).
    #[arg(long)]
    pub(crate) no_samples: bool,
    /// Output directory.
    #[arg(long, default_value = "results/itinerary")]
    pub(crate) out: PathBuf,
}

/// Runs every ε, printing its rows, and the files.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    let run = Itinerary {
        body: a.body.clone(),
        eps: a.eps.clone(),
        samples: a.samples,
        seed: a.ensemble.seed,
        delta: a.ensemble.delta,
        engine: a.engine.into(),
        starts: a.starts.starts()?,
        dt: a.dt,
        full_dt: a.full_dt,
        threads: a.ensemble.threads,
        keep_samples: !a.no_samples,
        out: a.out.clone(),
    };
    super::with_display(
        &crate::cli::progress::Display::overturn(quiet),
        quiet,
        |cx| run.execute(prov, cx),
    )
}
