//! `overturn convergence`.

use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::{CommandLine, Run};
use overturn::studies::convergence as cv;
use overturn::studies::{shell_words, State, StudyError};
use std::path::PathBuf;

/// The finite-ε law of the capture probability (hours; resumable).
///
/// The finite-ε law of the capture probability: for Case I and Case II with k = 1, 2, 3,
/// two disc radii and ε from 4e-3 down to 3.125e-5, a capture run each (batched engine,
/// Sobol starts, summary only), then DIR/convergence.csv (the departures from the formula),
/// DIR/convergence_fit.csv (their power of ε with 95% intervals, and of the overturn-time
/// offset) and DIR/convergence.png. Hours: the tables are written again after every run,
/// and started again it skips the finished runs; `--commands` prints the capture lines to
/// shard on a cluster.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Three short runs (a check of the pipeline, not the law).
    #[arg(long)]
    pub(crate) quick: bool,
    /// Worker threads per run (default: all cores); the results do not depend on it.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Print the capture command lines and their state, and run nothing.
    #[arg(long)]
    pub(crate) commands: bool,
    /// Write the tables and the figure from the runs finished so far, and run nothing.
    #[arg(long)]
    pub(crate) tables_only: bool,
    /// Output directory.
    #[arg(long, default_value = "results/convergence")]
    pub(crate) out: PathBuf,
    /// Directory of the shipped bodies.
    #[arg(long, default_value = "bodies")]
    pub(crate) bodies: PathBuf,
}

/// Runs (or lists) the plan's capture runs, writing the tables after each; prints the fits.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    overturn::runs::checked_threads(a.threads)?;
    let plan = cv::plan(a.quick);
    let (out, bodies) = (&a.out, &a.bodies);
    if a.commands {
        for p in &plan {
            let run = Run::Capture(cv::capture(p, out, bodies, a.threads));
            let label = match cv::point_state(p, out, bodies, &super::LINES) {
                State::Done => "done",
                State::Interrupted | State::Fresh => "to run",
            };
            outln!("# {label}\n{}", shell_words(&super::LINES.render(&run)));
        }
        return Ok(());
    }
    let write = |t: &cv::Tables| -> Result<(), StudyError> {
        cv::write(t, &plan, out, bodies, prov, &super::LINES).map(|_| ())
    };
    let t = if a.tables_only {
        let t = cv::tables(&plan, out, bodies, &super::LINES)?;
        write(&t)?;
        t
    } else {
        let steps = crate::cli::progress::StepLines::new(quiet);
        cv::run(
            &plan,
            out,
            bodies,
            a.threads,
            &super::LINES,
            &mut |t| write(t),
            &steps,
        )?
    };
    if crate::cli::speaks(quiet) {
        for f in &t.fits {
            outln!("{f}");
        }
        outln!(
            "wrote {} rows to {}",
            t.rows.len(),
            out.join("convergence.csv").display()
        );
    }
    Ok(())
}
