//! `itinerary`: starts of the disc integrated over [0, K] for any start domain and any S(τ),
//! against the predicted itinerary; the tables are written again after each ε.

use super::capture::StartsChoice;
use super::{eps_list, eps_text, load_body, wrote, Context, RunError};
use crate::ensemble::durable::sweep::Point;
use crate::ensemble::{Engine, EnsembleOptions};
use crate::output::Provenance;
use std::path::PathBuf;

/// An itinerary run on a body file.
#[derive(Debug, Clone, PartialEq)]
pub struct Itinerary {
    /// The body file.
    pub body: PathBuf,
    /// The values of ε (empty: the body file's).
    pub eps: Vec<f64>,
    /// Starts per ε.
    pub samples: usize,
    /// Seed of the starts.
    pub seed: u64,
    /// Radius δ of the disc.
    pub delta: f64,
    /// The engine.
    pub engine: Engine,
    /// How the starts fill the disc.
    pub starts: StartsChoice,
    /// The batched RK4's step (none: [`crate::reduced::batch::default_dt`]).
    pub dt: Option<f64>,
    /// rapier's step.
    pub full_dt: f64,
    /// Worker threads (none: all cores).
    pub threads: Option<usize>,
    /// Write the samples table.
    pub keep_samples: bool,
    /// The output folder.
    pub out: PathBuf,
}

/// The files an itinerary run wrote.
#[derive(Debug)]
pub struct ItineraryOutcome {
    /// The files.
    pub files: Vec<PathBuf>,
}

impl Itinerary {
    /// Runs every ε, writing the tables after each.
    pub fn execute(
        &self,
        prov: &mut Provenance,
        cx: &Context<'_>,
    ) -> Result<ItineraryOutcome, RunError> {
        let b = load_body(&self.body, prov)?;
        let eps = eps_list(&self.eps, &b)?;
        let ensemble = super::ensemble_options(
            self.samples,
            self.delta,
            self.seed,
            self.engine,
            self.starts,
            self.full_dt,
            self.dt,
        )?;
        prov.resolve("epsilon", eps_text(&eps));
        if self.engine == crate::ensemble::Engine::Batch {
            super::resolve_batch_dt(prov, &b, &self.body, self.dt, &eps)?;
        }
        let pool = super::pool(self.threads)?;
        let _lock = crate::output::WriterLock::acquire(
            &self.out.join(format!("{}_itinerary.lock", b.name)),
            &format!("itinerary {}", b.name),
        )?;
        let (mut all, mut rows, mut offsets, mut files) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for e in &eps {
            let point = Point {
                eps: *e,
                spin_scale: 1.0,
            };
            cx.observer.point_started(point, self.samples, 0);
            let opts = EnsembleOptions {
                eps: Some(*e),
                ..ensemble
            };
            let run = pool
                .install(|| {
                    crate::ensemble::per_start::itinerary::itinerary_ensemble(&b, &opts, &|k| {
                        cx.observer.samples_done(k)
                    })
                })
                .map_err(|err| {
                    RunError::at(
                        &self.body,
                        crate::ensemble::EnsembleError::AtPoint {
                            eps: *e,
                            spin_scale: 1.0,
                            cause: Box::new(err),
                        },
                    )
                })?;
            cx.observer.itinerary_finished(*e, &run.rows, &run.offsets);
            if self.keep_samples {
                all.extend(run.samples);
            }
            rows.extend(run.rows);
            offsets.extend(run.offsets);
            files = crate::ensemble::per_start::itinerary::write_tables(
                &b.name,
                self.keep_samples.then_some(&all[..]),
                &rows,
                &offsets,
                &self.out,
                prov,
            )?;
        }
        Ok(ItineraryOutcome { files })
    }
}

impl std::fmt::Display for ItineraryOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}", wrote(&self.files))
    }
}
