//! `overturn overturn-times`.

use crate::cli::args::EnsembleArgs;
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::OverturnTimes;
use std::path::PathBuf;

/// First crossings of the starts of a disc against each start's τ*.
///
/// Overturn times: starts uniform in a disc around the body's initial point, each integrated
/// (reduced model) to its first transition, against each start's predicted τ*.
///
/// Writes DIR/<body>_overturn_samples.csv (one row per start and ε) and
/// DIR/<body>_overturn_summary.csv (per ε: n, mean and spread of τ_measured − τ*); with
/// --shard, a shard file that `overturn merge` makes the tables from.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Body file (TOML).
    pub(crate) body: PathBuf,
    /// Values of ε (default: the body file's).
    #[arg(long, num_args = 1.., value_delimiter = ',')]
    pub(crate) eps: Vec<f64>,
    /// Number of starts.
    #[arg(long, default_value_t = 400)]
    pub(crate) samples: usize,
    /// The disc of starts and the threads.
    #[command(flatten)]
    pub(crate) ensemble: EnsembleArgs,
    /// Fixed step in t of the splitting used (default: 2e-2·C/|G|).
    #[arg(long)]
    pub(crate) dt: Option<f64>,
    /// Run one shard of the run: `I/N`, `slurm` or `k8s/N` as for `capture --shard`;
    /// computes starts ⌊I·n/N⌋ … ⌊(I+1)·n/N⌋ − 1 of every ε (crossed or not) into
    /// DIR/<body>_overturn.shard-I-of-N.csv; `overturn merge` makes the tables.
    #[arg(long)]
    pub(crate) shard: Option<String>,
    /// Output directory.
    #[arg(long, default_value = "results/overturn")]
    pub(crate) out: PathBuf,
}

impl Args {
    /// The library's run.
    pub(crate) fn run(&self) -> OverturnTimes {
        OverturnTimes {
            body: self.body.clone(),
            eps: self.eps.clone(),
            samples: self.samples,
            delta: self.ensemble.delta,
            seed: self.ensemble.seed,
            dt: self.dt,
            threads: self.ensemble.threads,
            shard: self.shard.clone(),
            out: self.out.clone(),
        }
    }
}

/// Runs, printing each ε's line, and the files.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    super::with_display(
        &crate::cli::progress::Display::overturn(quiet),
        quiet,
        |cx| a.run().execute(prov, cx),
    )
}
