//! `overturn figures`.

use crate::cli::Failure;
use overturn::runs::Figures;
use std::path::PathBuf;

/// Draw the figures (PNG and SVG) from the tables of a results directory.
///
/// Draw the figures (PNG and SVG) from the tables of a results directory into DIR/figures:
/// the phase portrait at two τ, the trajectory on the sphere, the action against τ, the
/// capture sawtooth, rapier against the reduced model, and the drift against dt.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The results directory (as written by `overturn paper`).
    #[arg(long, default_value = "results")]
    pub(crate) results: PathBuf,
    /// Directory of the shipped bodies (for the moments of inertia at each τ).
    #[arg(long, default_value = "bodies")]
    pub(crate) bodies: PathBuf,
    /// The two ε of the spin sweeps shown in the sawtooth (DIR/capture/rho_<ε>).
    #[arg(long, value_delimiter = ',', default_value = "1e-3,5e-4")]
    pub(crate) rho_eps: Vec<String>,
}

impl Args {
    /// The library's run.
    pub(crate) fn run(&self) -> Figures {
        Figures {
            results: self.results.clone(),
            bodies: self.bodies.clone(),
            rho_eps: self.rho_eps.clone(),
        }
    }
}

/// Draws and prints the files.
pub(crate) fn exec(a: &Args, quiet: bool) -> Result<(), Failure> {
    let outcome = a.run().execute()?;
    super::show(quiet, &outcome);
    Ok(())
}
