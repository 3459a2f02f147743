//! `overturn paper`.

use crate::cli::Failure;
use crate::cli::Progress;
use overturn::output::Provenance;
use std::path::PathBuf;

/// Regenerate every table and figure of results/ from the shipped bodies.
///
/// Regenerate every table and figure of results/ from the shipped bodies, and
/// results/README.md listing each file, what it shows and the command that made it.
///
/// --quick runs the same steps with small ensembles and short rapier runs, into
/// target/paper-quick (docs/results.md gives the sizes and times).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Small ensembles and short runs (a check of the pipeline, not results for a paper).
    #[arg(long)]
    pub(crate) quick: bool,
    /// Output directory (default: results, or target/paper-quick with --quick).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Directory of the shipped bodies.
    #[arg(long, default_value = "bodies")]
    pub(crate) bodies: PathBuf,
}

impl Args {
    /// The output folder: --out, or its default.
    pub(crate) fn out_dir(&self) -> PathBuf {
        self.out.clone().unwrap_or_else(|| {
            PathBuf::from(if self.quick {
                "target/paper-quick"
            } else {
                "results"
            })
        })
    }
}

/// Runs every step of the paper pipeline in this process, then writes `OUT/README.md`.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &Provenance) -> Result<(), Failure> {
    let out = a.out_dir();
    let n = overturn::studies::paper::steps(a.quick, &out, &a.bodies).len();
    let bar = Progress::new(n as u64, quiet, "steps", "paper").without_tenths();
    let clock = std::time::Instant::now();
    let steps = overturn::studies::paper::run(
        &out,
        &a.bodies,
        a.quick,
        &prov.command_line,
        &super::LINES,
        &bar,
    )?;
    bar.finish();
    if crate::cli::speaks(quiet) {
        outln!(
            "wrote {} steps' files and {} in {:.1} s",
            steps.len(),
            out.join("README.md").display(),
            clock.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
