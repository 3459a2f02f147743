//! `overturn export mjcf` and `overturn export inertia-table`.

use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::{ExportInertia, ExportMjcf, MAX_TABLE_INTERVALS};
use std::path::PathBuf;

/// Write the body for another tool: MJCF with its joint trajectories, or its inertia table.
///
/// Write the body for another tool: `export mjcf BODY` (MuJoCo XML and the prescribed joint
/// trajectories), `export inertia-table BODY` (its inertia history as a table).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// What to write.
    #[command(subcommand)]
    pub(crate) what: What,
}

/// What `overturn export` writes.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum What {
    /// The body as MuJoCo XML (MJCF): the base a free body with its mass properties, point
    /// masses on slide joints (one along a line path, three along the base axes for a curve),
    /// rotors on hinges, a motor on every part joint; no gravity, no contacts, RK4; the keyframe
    /// `start` is the body's initial G, world = principal frame at t = 0.
    ///
    /// Writes DIR/<body>.xml and DIR/<body>_trajectory.csv (t, τ, joint, kind, qpos index, q,
    /// dq/dt, d²q/dt²: the prescribed coordinates of every part joint at --rows times over
    /// [0, K/ε]). The method: docs/mujoco.md.
    Mjcf {
        /// Body file (TOML).
        body: PathBuf,
        /// ε (default: the body file's).
        #[arg(long)]
        eps: Option<f64>,
        /// RK4 step written into the file.
        #[arg(long, default_value_t = overturn::mujoco::mjcf::DEFAULT_TIMESTEP)]
        dt: f64,
        /// Times in the trajectory table, evenly spread over [0, K/ε].
        #[arg(long, default_value_t = 1001)]
        rows: usize,
        /// Output directory.
        #[arg(long, default_value = "results/mjcf")]
        out: PathBuf,
    },
    /// The body's inertia history I(τ), h(τ) as a table (the abstract kind's `table`): τ, the
    /// tensor about the centre of mass in base axes (diag(A, B, C) for an abstract body), h the
    /// internal angular momentum over ε; the profiles' breakpoints are knots written twice (a
    /// break). Writes DIR/<body>_inertia.csv and DIR/<body>_inertia.toml, a body file with the
    /// same experiment that reads the table back. The format: docs/body-files.md.
    InertiaTable {
        /// Body file (TOML).
        body: PathBuf,
        /// Intervals over [0, K], at most 2048 (rows closer than the geometry grid's interval
        /// K/2048 are refused on reading).
        #[arg(long, default_value_t = MAX_TABLE_INTERVALS)]
        intervals: usize,
        /// Output directory.
        #[arg(long, default_value = "results/inertia")]
        out: PathBuf,
    },
}

/// Writes the model and prints what it holds.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    match &a.what {
        What::Mjcf {
            body,
            eps,
            dt,
            rows,
            out,
        } => {
            let run = ExportMjcf {
                body: body.clone(),
                eps: *eps,
                dt: *dt,
                rows: *rows,
                out: out.clone(),
            };
            let outcome = run.execute(prov)?;
            super::show(quiet, &outcome);
        }
        What::InertiaTable {
            body,
            intervals,
            out,
        } => {
            let run = ExportInertia {
                body: body.clone(),
                intervals: *intervals,
                out: out.clone(),
            };
            let outcome = run.execute(prov)?;
            super::show(quiet, &outcome);
        }
    }
    Ok(())
}
