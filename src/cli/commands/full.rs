//! `overturn full`.

use crate::cli::args::{FullArgs, FullEngineArg};
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::{Full, FullEngine};
use std::path::PathBuf;

/// Run the full rapier model (impulse joints with motors) from the body's initial point.
///
/// Writes DIR/<body>_full.csv (t, τ, G in principal axes, |G|, E, action, domain, world
/// angular momentum, its drift, kinetic energy, tracking errors), DIR/<body>_full_transitions.csv
/// and DIR/<body>_full_summary.csv.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The body file and the full engines' settings.
    #[command(flatten)]
    pub(crate) full: FullArgs,
    /// Instead of one run: runs at dt, dt/2, dt/4 and writes DIR/<body>_dt_study.csv with the
    /// observed orders and Richardson-extrapolated values (world L drift, kinetic energy,
    /// action and G at t_end).
    #[arg(long)]
    pub(crate) dt_study: bool,
    /// The engine: rapier, or MuJoCo (a build with `--features mujoco`; RK4 at --mujoco-dt,
    /// the part joints driven by feed-forward; writes DIR/<body>_mujoco*.csv instead).
    #[arg(long, value_enum, default_value_t = FullEngineArg::Rapier)]
    pub(crate) engine: FullEngineArg,
    /// Output directory.
    #[arg(long, default_value = "results/full")]
    pub(crate) out: PathBuf,
}

impl Args {
    /// The library's run.
    pub(crate) fn run(&self) -> Full {
        Full {
            body: self.full.body.clone(),
            rapier: self.full.settings(),
            dt_study: self.dt_study,
            engine: match self.engine {
                FullEngineArg::Rapier => FullEngine::Rapier,
                FullEngineArg::Mujoco => FullEngine::Mujoco,
            },
            mujoco_dt: self.full.mujoco_dt,
            out: self.out.clone(),
        }
    }
}

/// Runs and prints the summary.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    super::with_context(quiet, |cx| {
        a.run().execute(prov, cx.observer).inspect_err(|e| {
            // A run past a health guard: what it would have printed, then the error.
            if let Some(g) = overturn::runs::full::guard_failure(e) {
                super::show(quiet, &g.report);
            }
        })
    })
}
