//! `overturn reduced`.

use crate::cli::args::{IntegratorKind, ReducedArgs, SchemeArg};
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::{Reduced, ReducedIntegrator};
use std::path::PathBuf;

/// Integrate the reduced (Liouville) model from the body's initial point to τ = K.
///
/// Writes DIR/<body>_reduced_<integrator>.csv (the trajectory: t, τ, G, |G|, H0, E, action,
/// domain, l, L), DIR/<body>_reduced_<integrator>_transitions.csv (every domain transition)
/// and DIR/<body>_reduced_<integrator>_summary.csv (start domain, I0, τ* predicted, first
/// crossing measured, final domain, conservation and cost figures).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Body file (TOML).
    pub(crate) body: PathBuf,
    /// ε (default: the body file's experiment.epsilon).
    #[arg(long)]
    pub(crate) eps: Option<f64>,
    /// The reduced model's integrator.
    #[command(flatten)]
    pub(crate) reduced: ReducedArgs,
    /// Fixed step in t (default: 2e-2·C/|G|).
    #[arg(long)]
    pub(crate) dt: Option<f64>,
    /// Composition of the fixed-step splitting.
    #[arg(long, value_enum, default_value_t = SchemeArg::from(overturn::reduced::FIXED_DEFAULT_SCHEME))]
    pub(crate) scheme: SchemeArg,
    /// Number of output rows of the trajectory over [0, K] (at least 1).
    #[arg(long, default_value_t = overturn::runs::reduced::REDUCED_DEFAULT_SAMPLES)]
    pub(crate) rows: usize,
    /// Output directory.
    #[arg(long, default_value = "results/reduced")]
    pub(crate) out: PathBuf,
}

impl Args {
    /// The library's run.
    pub(crate) fn run(&self) -> Reduced {
        Reduced {
            body: self.body.clone(),
            eps: self.eps,
            integrator: match self.reduced.integrator {
                IntegratorKind::Dop853 => ReducedIntegrator::Dop853 {
                    rtol: self.reduced.rtol,
                },
                IntegratorKind::Fixed => ReducedIntegrator::Fixed {
                    dt: self.dt,
                    scheme: self.scheme.into(),
                },
            },
            rows: self.rows,
            out: self.out.clone(),
        }
    }
}

/// Integrates and prints the summary.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    let run = a.run();
    super::with_context(quiet, |cx| run.execute(prov, cx.observer))
}
