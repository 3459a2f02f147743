//! `overturn step-study`.

use crate::cli::args::EnsembleArgs;
use crate::cli::progress::StudyDisplay;
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::studies::steps::{largest_passing, StepStudyOptions};
use std::path::PathBuf;

/// The step the batched engine needs, against DOP853 start by start (about an hour).
///
/// The step the batched engine's capture statistics need: for each body and ε, DOP853 (the
/// reference) and the batched RK4 at every step of the list on the same Sobol starts, compared
/// start by start: the starts keeping their final domain and first transition, the change of
/// the fractions against their standard error, the error of the first crossing's time.
///
/// Writes DIR/step_study.csv (one row per body, ε and step; rewritten after each body and ε,
/// so --resume keeps the finished ones) and DIR/step_study.png, .svg; prints the largest step
/// that passes every cell (≥ 99.9% of the final domains kept, no fraction moved by more than a
/// tenth of its standard error, no sample failed).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Body files (TOML).
    #[arg(required = true)]
    pub(crate) bodies: Vec<PathBuf>,
    /// The ε of the study.
    #[arg(long, num_args = 1.., value_delimiter = ',', default_values_t = StepStudyOptions::default().eps)]
    pub(crate) eps: Vec<f64>,
    /// The steps of the batched RK4 in units of the fastest rotation time C/|G|, ascending
    /// (at most 0.5).
    #[arg(long, num_args = 1.., value_delimiter = ',', default_values_t = StepStudyOptions::default().steps)]
    pub(crate) steps: Vec<f64>,
    /// Starts per body and ε.
    #[arg(long, default_value_t = StepStudyOptions::default().samples)]
    pub(crate) samples: usize,
    /// Sobol replicas.
    #[arg(long, default_value_t = overturn::ensemble::starts::DEFAULT_REPLICAS)]
    pub(crate) replicas: u32,
    /// The disc of starts and the threads.
    #[command(flatten)]
    pub(crate) ensemble: EnsembleArgs,
    /// DOP853's relative tolerance for the reference.
    #[arg(long, default_value_t = overturn::reduced::DOP853_DEFAULT_RTOL)]
    pub(crate) rtol: f64,
    /// Keep the (body, ε) cells already in DIR/step_study.csv with these settings.
    #[arg(long)]
    pub(crate) resume: bool,
    /// Output directory.
    #[arg(long, default_value = "results/steps")]
    pub(crate) out: PathBuf,
}

/// Runs the study, prints every row and the largest step passing every cell.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    let opts = StepStudyOptions {
        eps: a.eps.clone(),
        steps: a.steps.clone(),
        samples: a.samples,
        replicas: a.replicas,
        seed: a.ensemble.seed,
        delta: a.ensemble.delta,
        rtol: a.rtol,
        resume: a.resume,
    };
    let display = StudyDisplay::new(quiet);
    let result =
        overturn::studies::steps::run(&a.bodies, &opts, a.ensemble.threads, &a.out, prov, &display);
    display.finish();
    let (table, figure, rows) = result?;
    if crate::cli::speaks(quiet) {
        for r in &rows {
            outln!("{r}");
        }
        match largest_passing(&rows) {
            Some(s) => outln!("largest step passing every cell: {s}·C/|G|"),
            None => outln!("no step of the list passes every cell"),
        }
        outln!("wrote {} and {}", table.display(), figure.display());
    }
    Ok(())
}
