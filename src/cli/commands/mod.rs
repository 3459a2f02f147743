//! One file per subcommand: its arguments (clap) and an `exec` that makes the library's run,
//! executes it and prints what it made.

pub(crate) mod capture;
pub(crate) mod compare;
pub(crate) mod convergence;
pub(crate) mod evidence;
pub(crate) mod export;
pub(crate) mod export_table;
pub(crate) mod figures;
pub(crate) mod full;
pub(crate) mod itinerary;
pub(crate) mod merge;
pub(crate) mod overturn_times;
pub(crate) mod paper;
pub(crate) mod predict;
pub(crate) mod reduced;
pub(crate) mod sampling_study;

use super::progress::Display;
use super::render::Lines;
use super::Cli;
use overturn::output::Provenance;
use overturn::runs::Context;
use overturn::Error;

/// The subcommands.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum Command {
    Predict(predict::Args),
    Reduced(reduced::Args),
    Full(full::Args),
    Compare(compare::Args),
    Capture(capture::Args),
    Merge(merge::Args),
    SamplingStudy(sampling_study::Args),
    Export(export::Args),
    ExportTable(export_table::Args),
    Paper(paper::Args),
    Evidence(evidence::Args),
    Convergence(convergence::Args),
    Figures(figures::Args),
    Itinerary(itinerary::Args),
    OverturnTimes(overturn_times::Args),
}

/// Runs the parsed command line `cli` with the provenance `prov`.
pub(crate) fn exec(cli: &Cli, prov: &mut Provenance) -> Result<(), Error> {
    let quiet = cli.quiet;
    match &cli.command {
        Command::Predict(a) => predict::exec(a, quiet, prov),
        Command::Reduced(a) => reduced::exec(a, quiet, prov),
        Command::Full(a) => full::exec(a, quiet, prov),
        Command::Compare(a) => compare::exec(a, quiet, prov),
        Command::Capture(a) => capture::exec(a, quiet, prov),
        Command::Merge(a) => merge::exec(a, quiet),
        Command::SamplingStudy(a) => sampling_study::exec(a, quiet, prov),
        Command::Export(a) => export::exec(a, quiet, prov),
        Command::ExportTable(a) => export_table::exec(a, quiet, prov),
        Command::Paper(a) => paper::exec(a, quiet, prov),
        Command::Evidence(a) => evidence::exec(a, quiet, prov),
        Command::Convergence(a) => convergence::exec(a, quiet, prov),
        Command::Figures(a) => figures::exec(a, quiet),
        Command::Itinerary(a) => itinerary::exec(a, quiet, prov),
        Command::OverturnTimes(a) => overturn_times::exec(a, quiet, prov),
    }
}

/// Executes `f` with the context of this process (its rendering of runs, a display that is
/// silent with `quiet`) and prints what it made unless `quiet`.
pub(crate) fn with_context<T: std::fmt::Display>(
    quiet: bool,
    f: impl FnOnce(&Context<'_>) -> Result<T, Error>,
) -> Result<(), Error> {
    with_display(&Display::new(quiet), quiet, f)
}

/// [`with_context`] with the display `display`.
pub(crate) fn with_display<T: std::fmt::Display>(
    display: &Display,
    quiet: bool,
    f: impl FnOnce(&Context<'_>) -> Result<T, Error>,
) -> Result<(), Error> {
    let cx = Context {
        lines: &Lines,
        observer: display,
    };
    let outcome = f(&cx)?;
    show(quiet, &outcome);
    Ok(())
}

/// Prints `outcome` unless `quiet`.
pub(crate) fn show(quiet: bool, outcome: &impl std::fmt::Display) {
    if !quiet {
        print!("{outcome}");
    }
}
