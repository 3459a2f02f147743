//! `overturn export-table`.

use crate::cli::Failure;
use overturn::output::Provenance;
use overturn::runs::ExportTable;
use std::path::PathBuf;

/// Write the reduced model's slow table and an ensemble's starts for other tools.
///
/// Write the reduced model's slow table (the nodes of A, B, C, f1, f2, f3 over τ ∈ [0, K])
/// and an ensemble's initial points, for running the same ensemble elsewhere (the Python
/// baselines of benches/baselines).
///
/// Writes DIR/<body>_table.csv (segment, τ, A, B, C, f1, f2, f3: within a segment the nodes
/// are uniform and the table is the 4-point Lagrange cubic through them) and
/// DIR/<body>_starts.csv (index, G1, G2, G3 of N starts of the capture disc).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Body file (TOML).
    pub(crate) body: PathBuf,
    /// Number of starts.
    #[arg(long, default_value_t = 10_000)]
    pub(crate) samples: usize,
    /// Seed of the starts.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Radius δ of the disc.
    #[arg(long, default_value_t = overturn::ensemble::DEFAULT_DELTA)]
    pub(crate) delta: f64,
    /// Output directory.
    #[arg(long, default_value = "target/baselines")]
    pub(crate) out: PathBuf,
}

/// Writes the two tables.
pub(crate) fn exec(a: &Args, quiet: bool, prov: &mut Provenance) -> Result<(), Failure> {
    let run = ExportTable {
        body: a.body.clone(),
        samples: a.samples,
        seed: a.seed,
        delta: a.delta,
        out: a.out.clone(),
    };
    let files = run.execute(prov)?;
    super::show(quiet, &format!("{}\n", overturn::runs::wrote(&files)));
    Ok(())
}
