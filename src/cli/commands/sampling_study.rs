//! `overturn sampling-study`.

use crate::cli::args::EnsembleArgs;
use crate::cli::progress::StudyDisplay;
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::studies::sampling::StudyOptions;
use std::path::PathBuf;

/// The measured gain of Sobol starts over random ones (about 45 minutes).
///
/// The measured gain of Sobol starts: for each body and ε, the variance of the fraction
/// P₁,₂ over replicas of random and of scrambled-Sobol starts at n = 2^m points per replica
/// (batched reduced model), their ratio, and a log–log figure.
///
/// Writes DIR/sampling_study.csv (one row per body, ε and n; rewritten after each body and
/// ε, so --resume keeps the finished ones) and DIR/sampling_gain.png, .svg.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Body files (TOML).
    #[arg(required = true)]
    pub(crate) bodies: Vec<PathBuf>,
    /// The ε of the study.
    #[arg(long, num_args = 1.., value_delimiter = ',', default_values_t = [2e-3, 1e-3, 5e-4])]
    pub(crate) eps: Vec<f64>,
    /// Smallest m of n = 2^m points per replica.
    #[arg(long, default_value_t = 8)]
    pub(crate) min_log2: u32,
    /// Largest m (at most 16).
    #[arg(long, default_value_t = 16)]
    pub(crate) max_log2: u32,
    /// Sobol replicas.
    #[arg(long, default_value_t = overturn::ensemble::starts::DEFAULT_REPLICAS)]
    pub(crate) replicas: u32,
    /// Random replicas (the measured check of the binomial variance).
    #[arg(long, default_value_t = 8)]
    pub(crate) random_replicas: u32,
    /// The disc of starts and the threads.
    #[command(flatten)]
    pub(crate) ensemble: EnsembleArgs,
    /// Keep the (body, ε) cells already in DIR/sampling_study.csv with these settings.
    #[arg(long)]
    pub(crate) resume: bool,
    /// Output directory.
    #[arg(long, default_value = "results/sampling")]
    pub(crate) out: PathBuf,
}

/// Runs the study and prints the gain of every cell at n = 4096.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    let opts = StudyOptions {
        eps: a.eps.clone(),
        log2_n: (a.min_log2, a.max_log2),
        sobol_replicas: a.replicas,
        random_replicas: a.random_replicas,
        seed: a.ensemble.seed,
        delta: a.ensemble.delta,
        resume: a.resume,
    };
    let display = StudyDisplay::new(quiet);
    let result = overturn::studies::sampling::run(
        &a.bodies,
        &opts,
        a.ensemble.threads,
        &a.out,
        prov,
        &display,
    );
    display.finish();
    let (table, figure, rows) = result?;
    if crate::cli::speaks(quiet) {
        for r in rows.iter().filter(|r| r.n == 4096) {
            outln!("{r}");
        }
        outln!("wrote {} and {}", table.display(), figure.display());
    }
    Ok(())
}
