//! `merge`: the shards of a capture or overturn-time run made into the run's tables, the same
//! bytes as the run on one machine. The shards' header holds the run's command line, read back
//! into its run by the [`super::CommandLine`] given.

use super::capture::write_files;
use super::{wrote, Context, Run, RunError};
use crate::ensemble::distribute::shard::{ShardHeader, ShardKind};
use crate::ensemble::durable::sweep::SweepFiles;
use crate::ensemble::OverturnStats;
use std::path::PathBuf;

/// A merge of shard files.
#[derive(Debug, Clone, PartialEq)]
pub struct Merge {
    /// Shard files, or folders holding them.
    pub shards: Vec<PathBuf>,
    /// The output folder (none: the run's own).
    pub out: Option<PathBuf>,
}

/// What a merge wrote.
#[derive(Debug)]
pub enum MergeOutcome {
    /// A capture run's tables.
    Capture(SweepFiles),
    /// An overturn-time run's tables and statistics.
    OverturnTimes {
        /// The files.
        files: Vec<PathBuf>,
        /// Per ε.
        stats: Vec<OverturnStats>,
        /// Starts per ε.
        samples: usize,
    },
}

impl Merge {
    /// Reads the shards' run from their header, sets it up as the run did, and merges.
    pub fn execute(&self, cx: &Context<'_>) -> Result<MergeOutcome, RunError> {
        let files = crate::ensemble::distribute::shard::shard_files(&self.shards)?;
        let header = ShardHeader::read(&files[0])?;
        let not_mergeable = || RunError::NotMergeable {
            path: files[0].clone(),
            format: header.format.clone(),
            line: header.command.join(" "),
        };
        let run = cx.lines.read(&header.command).ok_or_else(not_mergeable)?;
        let mut prov = cx.lines.provenance(&run);
        let again = |e: RunError| RunError::SetUpAgain {
            shard: files[0].clone(),
            body_file: header.body_file.clone(),
            source: Box::new(e),
        };
        match (run, header.kind()) {
            (Run::OverturnTimes(r), Some(ShardKind::OverturnTimes)) => {
                let (b, opts) = r.plan(&mut prov).map_err(again)?;
                let out = self.out.clone().unwrap_or(r.out.clone());
                let (written, stats) = super::pool(r.threads)?.install(|| {
                    crate::ensemble::distribute::shard::merge_overturn(
                        &b, &opts, &files, &out, &prov,
                    )
                })?;
                Ok(MergeOutcome::OverturnTimes {
                    files: written.to_vec(),
                    stats,
                    samples: opts.samples,
                })
            }
            (Run::Capture(r), Some(ShardKind::Capture)) => {
                let plan = r.plan(&mut prov).map_err(again)?;
                let out = self.out.clone().unwrap_or(r.out.clone());
                let written = super::pool(r.threads)?.install(|| {
                    crate::ensemble::distribute::shard::merge(
                        &plan.body,
                        &plan.opts,
                        &files,
                        &out,
                        &prov,
                        cx.observer,
                    )
                })?;
                Ok(MergeOutcome::Capture(written))
            }
            _ => Err(not_mergeable()),
        }
    }
}

impl std::fmt::Display for MergeOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MergeOutcome::Capture(files) => write_files(f, files),
            MergeOutcome::OverturnTimes {
                files,
                stats,
                samples,
            } => {
                for st in stats {
                    writeln!(f, "{}", st.describe(*samples))?;
                }
                writeln!(f, "{}", wrote(files))
            }
        }
    }
}
