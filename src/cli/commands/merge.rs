//! `overturn merge`.

use crate::cli::Failure;
use overturn::runs::Merge;
use std::path::PathBuf;

/// Merge the shards of a capture or overturn-time run into its tables.
///
/// Merge the shards of a capture run (`capture … --shard I/N`) or of an overturn-time run
/// (`overturn-times … --shard I/N`) into its tables, the same bytes as the run on one
/// machine: refuses shards of another run, duplicates and an incomplete set (naming the
/// missing sample ranges).
///
/// Writes the files the run writes, into --out (default: the run's own --out).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Shard files, or directories holding them.
    #[arg(required = true)]
    pub(crate) shards: Vec<PathBuf>,
    /// Output directory (default: the --out of the shards' command line).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
}

/// Merges and prints the files (and an overturn-time run's statistics).
pub(crate) fn exec(a: &Args, quiet: bool) -> Result<(), Failure> {
    let merge = Merge {
        shards: a.shards.clone(),
        out: a.out.clone(),
    };
    super::with_context(quiet, |cx| merge.execute(cx))
}
