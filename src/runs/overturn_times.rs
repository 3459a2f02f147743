//! `overturn-times`: first crossings of starts in a disc around the body's initial point
//! against each start's τ*, whole or as one shard.

use super::{
    checked_samples, eps_list, eps_text, load_body, positive, wrote, Context, Run, RunError,
};
use crate::body::Body;
use crate::ensemble::distribute::shard::Shard;
use crate::ensemble::per_start::overturn_times::OverturnOptions;
use crate::ensemble::OverturnStats;
use crate::output::Provenance;
use crate::reduced::Integrator;
use std::path::PathBuf;

/// An overturn-time run on a body file.
#[derive(Debug, Clone, PartialEq)]
pub struct OverturnTimes {
    /// The body file.
    pub body: PathBuf,
    /// The values of ε (empty: the body file's).
    pub eps: Vec<f64>,
    /// Starts per ε.
    pub samples: usize,
    /// Radius δ of the disc.
    pub delta: f64,
    /// Seed of the starts.
    pub seed: u64,
    /// The splitting's step (none: 2e-2·C/|G|).
    pub dt: Option<f64>,
    /// Worker threads (none: all cores).
    pub threads: Option<usize>,
    /// One shard of the run (`I/N`, `slurm`, `k8s/N`), or the whole run.
    pub shard: Option<String>,
    /// The output folder.
    pub out: PathBuf,
}

/// What an overturn-time run wrote.
#[derive(Debug)]
pub enum OverturnOutcome {
    /// The tables and the statistics of every ε.
    Tables {
        /// The files.
        files: Vec<PathBuf>,
        /// Per ε.
        stats: Vec<OverturnStats>,
        /// Starts per ε.
        samples: usize,
    },
    /// One shard's file.
    Shard {
        /// The file.
        file: PathBuf,
        /// The shard.
        shard: Shard,
        /// Starts per ε.
        samples: usize,
    },
}

impl OverturnTimes {
    /// Whether `self` and `other` write the same tables: equal but for threads and sharding.
    pub fn same_tables(&self, other: &OverturnTimes) -> bool {
        let norm = |r: &OverturnTimes| OverturnTimes {
            threads: None,
            shard: None,
            ..r.clone()
        };
        norm(self) == norm(other)
    }

    /// Checks every setting: the body and the ensemble's options.
    pub fn plan(&self, prov: &mut Provenance) -> Result<(Body, OverturnOptions), RunError> {
        let b = load_body(&self.body, prov)?;
        let eps = eps_list(&self.eps, &b)?;
        checked_samples(self.samples, 2)?;
        positive("delta", self.delta)?;
        let dt = match self.dt {
            Some(dt) => dt,
            None => {
                crate::reduced::default_fixed_dt_of(&b).map_err(|e| RunError::at(&self.body, e))?
            }
        };
        prov.resolve("epsilon", eps_text(&eps));
        prov.resolve("dt", dt);
        let opts = OverturnOptions {
            eps,
            samples: self.samples,
            delta: self.delta,
            seed: self.seed,
            integrator: Integrator::Fixed {
                dt,
                scheme: crate::reduced::FIXED_DEFAULT_SCHEME,
            },
        };
        Ok((b, opts))
    }

    /// Runs and writes the tables (or the shard).
    pub fn execute(
        &self,
        prov: &mut Provenance,
        cx: &Context<'_>,
    ) -> Result<OverturnOutcome, RunError> {
        let (b, opts) = self.plan(prov)?;
        let pool = super::pool(self.threads)?;
        let at = |e: crate::ensemble::EnsembleError| RunError::at(&self.body, e);
        if let Some(spec) = &self.shard {
            let whole = Run::OverturnTimes(OverturnTimes {
                shard: None,
                ..self.clone()
            });
            let (shard, file) =
                super::one_shard((spec, &whole), (&self.body, &self.out), &pool, cx, |c| {
                    crate::ensemble::distribute::shard::run_overturn_shard(&b, &opts, c)
                })?;
            return Ok(OverturnOutcome::Shard {
                file,
                shard,
                samples: opts.samples,
            });
        }
        let (files, stats) = pool
            .install(|| {
                crate::ensemble::per_start::overturn_times::run_overturn_times(
                    &b,
                    &opts,
                    &self.out,
                    prov,
                    cx.observer,
                )
            })
            .map_err(at)?;
        Ok(OverturnOutcome::Tables {
            files: files.to_vec(),
            stats,
            samples: opts.samples,
        })
    }
}

impl std::fmt::Display for OverturnOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OverturnOutcome::Tables { files, .. } => writeln!(f, "{}", wrote(files)),
            OverturnOutcome::Shard {
                file,
                shard,
                samples,
            } => writeln!(
                f,
                "wrote {} (shard {} of {}: starts {}..{} of every ε)",
                file.display(),
                shard.index,
                shard.count,
                shard.range(*samples).start,
                shard.range(*samples).end
            ),
        }
    }
}
