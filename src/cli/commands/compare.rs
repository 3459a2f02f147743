//! `overturn compare`.

use crate::cli::args::FullArgs;
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::Compare;
use std::path::PathBuf;

/// Run rapier and the reduced model from the same state and compare them.
///
/// Run the rapier and the reduced model from the same state and compare them: writes
/// DIR/<body>_compare.csv (both G(t) in principal axes, their difference, both domains) and
/// DIR/<body>_compare_summary.csv (both crossings, both final domains, a verdict).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The body file and the full engines' settings.
    #[command(flatten)]
    pub(crate) full: FullArgs,
    /// Also run rapier at dt/2 and dt/4 (in parallel) and compare the Richardson-extrapolated
    /// G, (8 G(dt/4) − 6 G(dt/2) + G(dt))/3, which removes rapier's first-order error.
    #[arg(long)]
    pub(crate) richardson: bool,
    /// `rapier,mujoco`: the three-way comparison (a build with `--features mujoco`):
    /// rapier, MuJoCo (RK4 at --mujoco-dt) and the reduced model, against each other; writes
    /// DIR/<body>_engines.csv, DIR/<body>_engines_summary.csv (a line per engine: crossing,
    /// final domain, |ΔG| against the reduced model, drift, tracking, cost) and
    /// DIR/<body>_engines.png instead.
    #[arg(long, value_delimiter = ',')]
    pub(crate) engines: Option<Vec<String>>,
    /// Output directory.
    #[arg(long, default_value = "results/compare")]
    pub(crate) out: PathBuf,
}

impl Args {
    /// The library's run.
    pub(crate) fn run(&self) -> Compare {
        Compare {
            body: self.full.body.clone(),
            rapier: self.full.settings(),
            richardson: self.richardson,
            engines: self.engines.clone(),
            mujoco_dt: self.full.mujoco_dt,
            out: self.out.clone(),
        }
    }
}

/// Compares and prints the verdict (or a line per engine).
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
