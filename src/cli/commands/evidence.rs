//! `overturn evidence`.

use crate::cli::args::FullEngineArg;
use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::full::FullEngine;
use overturn::runs::CommandLine;
use overturn::studies::evidence::{self as ev, Sizes};
use overturn::studies::{shell_words, State};
use std::path::PathBuf;

/// A full engine's ensembles paired with the reduced model (hours; resumable).
///
/// A full engine's evidence for the capture statistics: for each body and ε of the plan
/// (the four capture bodies at ε = 1e-3, rotor_case1 also at 5e-4), a rapier (or MuJoCo) ensemble, the
/// reduced model (batched) on the same Sobol starts and on many more, then DIR/evidence.csv
/// (fractions against the formula, the full engine's fraction with the reduced model as
/// control variate, McNemar's paired test, agreement, overturn-time offsets, accuracy) and
/// DIR/evidence.png. Hours with rapier: started again it skips the finished runs and resumes an
/// interrupted one; `--commands` prints the capture lines to shard on a cluster (merge their
/// shards into the folders named by --out).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// One short ensemble (a check of the pipeline, not evidence).
    #[arg(long)]
    pub(crate) quick: bool,
    /// The full engine: rapier, or MuJoCo (a build with `--features mujoco`).
    #[arg(long, value_enum, default_value_t = FullEngineArg::Rapier)]
    pub(crate) full_engine: FullEngineArg,
    /// The full engine's step at ε = 1e-3; an entry at ε runs at this·ε/1e-3 (dt/ε fixed).
    /// Default: the engine's ensemble step (rapier 5e-4, MuJoCo's RK4 0.1).
    #[arg(long)]
    pub(crate) full_dt: Option<f64>,
    /// Worker threads per run (default: all cores); the results do not depend on it.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Print the capture command lines and their state, and run nothing.
    #[arg(long)]
    pub(crate) commands: bool,
    /// Run these instead of the plan: BODY@EPS (a body of --bodies and ε as written),
    /// comma-separated or repeated.
    #[arg(long = "entry", value_delimiter = ',', value_parser = body_at_eps)]
    pub(crate) entries: Vec<(String, String)>,
    /// Rapier starts of every entry (default: the plan's, or 512 for --entry).
    #[arg(long)]
    pub(crate) samples: Option<usize>,
    /// Starts of the large reduced run of every entry, the control variate (default: the
    /// plan's, 65536).
    #[arg(long)]
    pub(crate) large: Option<usize>,
    /// Sobol replicas of every entry (default: the plan's, 16).
    #[arg(long)]
    pub(crate) replicas: Option<u32>,
    /// Output directory (default: results/evidence, with MuJoCo results/evidence_mujoco).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Directory of the shipped bodies.
    #[arg(long, default_value = "bodies")]
    pub(crate) bodies: PathBuf,
}

/// `BODY@EPS`.
fn body_at_eps(spec: &str) -> Result<(String, String), String> {
    spec.split_once('@')
        .map(|(b, e)| (b.to_owned(), e.to_owned()))
        .ok_or_else(|| format!("{spec}: give BODY@EPS"))
}

impl Args {
    /// The output folder: --out, or its default for the engine.
    pub(crate) fn out_dir(&self) -> PathBuf {
        self.out.clone().unwrap_or_else(|| {
            PathBuf::from(match self.full_engine {
                FullEngineArg::Rapier => "results/evidence",
                FullEngineArg::Mujoco => "results/evidence_mujoco",
            })
        })
    }
}

/// Runs (or lists) the plan's capture runs, then writes and prints the evidence.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    let engine = match a.full_engine {
        FullEngineArg::Rapier => FullEngine::Rapier,
        FullEngineArg::Mujoco => FullEngine::Mujoco,
    };
    let full_dt = ev::checked_full_dt(engine, a.full_dt)?;
    let out = a.out_dir();
    overturn::runs::checked_threads(a.threads)?;
    let sizes = Sizes {
        samples: a.samples,
        large: a.large,
        replicas: a.replicas,
    };
    let evidence = ev::Evidence {
        entries: ev::entries(a.quick, &a.entries, &a.bodies, sizes)?,
        out: &out,
        bodies: &a.bodies,
        engine,
        full_dt,
        threads: a.threads,
    };
    if a.commands {
        for (run, st) in evidence.runs(&super::LINES) {
            let label = match st {
                State::Done => "done".to_owned(),
                State::Interrupted => "interrupted: continues with --resume".to_owned(),
                State::Fresh => "to run".to_owned(),
            };
            outln!("# {label}\n{}", shell_words(&super::LINES.render(&run)));
        }
        return Ok(());
    }
    let steps = crate::cli::progress::StepLines::new(quiet);
    let rows = evidence.run(&super::LINES, &steps)?;
    let table = overturn::studies::evidence::rows::write_table(&rows, &out, prov)?;
    let figure = overturn::studies::evidence::draw_evidence(&rows, &out)?;
    ev::write_readme(&evidence, &prov.command_line, &super::LINES)?;
    if crate::cli::speaks(quiet) {
        for r in &rows {
            outln!("{r}");
        }
        outln!("wrote {} and {}", table.display(), figure.display());
    }
    Ok(())
}
