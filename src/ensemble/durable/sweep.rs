//! A capture run: one ensemble per point of an ε or spin sweep, written as tables with their
//! provenance. The samples stream to a durable file ([`crate::ensemble::durable::resume`]) so an interrupted run
//! continues with `resume`; with `paired`, the reduced model runs on the same starts too and
//! the sample-by-sample agreement is written.
//!
//! Files in the output directory: `<body>_capture.csv` (one summary row per point, and with
//! `paired` the reduced model's row before each), `<body>_capture_samples.csv` (every sample,
//! unless `keep_samples` is off), `<body>_capture_paired.csv` (with `paired`); while the run
//! lives, `<body>_capture.lock` ([`WriterLock`]: a second writer of the same run is refused).

use crate::body::Body;
use crate::ensemble::durable::resume::{RunIdentity, SamplesFile};
use crate::ensemble::{
    measure, measure_streaming, paired, Agreement, CaptureSample, CaptureSummary, Engine,
    EnsembleError, EnsembleOptions,
};
use crate::output::{Provenance, WriterLock};
use crate::reduced::{Integrator, FIXED_DEFAULT_SCHEME};
use std::path::{Path, PathBuf};

/// One point of a sweep: ε and the scale of the rotors' spin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// ε.
    pub eps: f64,
    /// Spin scale (1: the body as its file gives it).
    pub spin_scale: f64,
}

/// The reduced model's integrator, resolved for each point's body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReducedChoice {
    /// DOP853 at relative tolerance `rtol` (absolute: `rtol`·|G|).
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
    },
    /// The fixed-step splitting at `dt` (none: 2e-2·C/|G| of the point's body).
    Fixed {
        /// The step.
        dt: Option<f64>,
    },
}

/// How a capture run is made.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// The ensemble of every point (its `eps` and `reduced` are set per point).
    pub ensemble: EnsembleOptions,
    /// The reduced model's integrator.
    pub reduced: ReducedChoice,
    /// The points.
    pub points: Vec<Point>,
    /// Write every sample (and make the run durable and resumable); off: summaries only, with
    /// memory O(chunk) for a run computed here (a merge or an MPI run holds the rows of a
    /// point on rank 0: O(N)).
    pub keep_samples: bool,
    /// Continue the interrupted run in the output directory.
    pub resume: bool,
    /// Also run the reduced model on the same starts and write the agreement (rapier engine).
    pub paired: bool,
}

/// What a capture run reports while it goes; every method has a default that does nothing.
pub trait SweepObserver: Sync {
    /// A point starts: `n` samples, of which `done_before` were finished by an earlier run.
    fn point_started(&self, _point: Point, _n: usize, _done_before: usize) {}
    /// Samples finished so far at this point (called from worker threads).
    fn samples_done(&self, _done: usize) {}
    /// A point's ensemble is finished.
    fn point_finished(&self, _point: Point, _summary: &CaptureSummary) {}
    /// The reduced model on the same starts, and the agreement.
    fn paired(&self, _agreement: &Agreement, _reduced: &CaptureSummary) {}
    /// One ε of an overturn-time run is done (`samples` starts).
    fn overturn_finished(&self, _stats: &crate::ensemble::OverturnStats, _samples: usize) {}
    /// One ε of an itinerary run is done.
    fn itinerary_finished(
        &self,
        _eps: f64,
        _rows: &[crate::ensemble::per_start::itinerary::ItineraryRow],
        _offsets: &[crate::ensemble::per_start::itinerary::OffsetRow],
    ) {
    }
}

/// The files a capture run wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepFiles {
    /// The summary table.
    pub summary: PathBuf,
    /// The samples table (with `keep_samples`).
    pub samples: Option<PathBuf>,
    /// The agreement table (with `paired`).
    pub paired: Option<PathBuf>,
}

impl SweepOptions {
    /// The text that identifies the run for `resume`, the shards of one run and MPI ranks:
    /// every setting that changes its rows, by the names the run gives them
    /// ([`crate::ensemble::identity`]); an engine's settings only for that engine.
    pub(crate) fn identity(&self, body: &Body) -> String {
        use crate::ensemble::{Engine, Sampling};
        let e = &self.ensemble;
        let mut id = crate::ensemble::identity::Identity::new(body);
        id.set("samples", e.samples)
            .set("seed", e.seed)
            .set("delta", e.delta);
        match e.sampling {
            Sampling::Random => id.set("sampling", "random"),
            Sampling::Sobol { replicas } => id.set("sampling", "sobol").set("replicas", replicas),
        };
        id.set("engine", e.engine);
        let reduced = |id: &mut crate::ensemble::identity::Identity| match self.reduced {
            ReducedChoice::Dop853 { rtol } => {
                id.set("integrator", "dop853").set("rtol", rtol);
            }
            ReducedChoice::Fixed { dt } => {
                id.set("integrator", "fixed").set(
                    "reduced_dt",
                    dt.map_or("default".to_owned(), crate::ensemble::identity::exact),
                );
            }
        };
        match e.engine {
            Engine::Batch => {
                id.set(
                    "dt",
                    e.batch_dt
                        .map_or("default".to_owned(), crate::ensemble::identity::exact),
                );
            }
            Engine::Reduced => reduced(&mut id),
            Engine::Rapier => {
                reduced(&mut id);
                let f = &e.full;
                id.set("full_dt", crate::ensemble::identity::exact(f.dt))
                    .set("substeps", f.substeps)
                    .set(
                        "motor_stiffness",
                        crate::ensemble::identity::exact(f.motor_stiffness),
                    )
                    .set(
                        "motor_damping",
                        crate::ensemble::identity::exact(f.motor_damping),
                    )
                    .set(
                        "link_motor_stiffness",
                        crate::ensemble::identity::exact(f.link_motor_stiffness),
                    )
                    .set("rotor_gain", crate::ensemble::identity::exact(f.rotor_gain))
                    .set("gyro", crate::ensemble::identity::exact(f.gyro))
                    .set("joints", crate::ensemble::identity::exact(f.joints))
                    .set("stabilization", f.stabilization);
            }
            Engine::Mujoco => {
                reduced(&mut id);
                id.set("mujoco_dt", crate::ensemble::identity::exact(e.mujoco_dt));
            }
        }
        let list = |f: &dyn Fn(&Point) -> f64| {
            self.points
                .iter()
                .map(|p| crate::ensemble::identity::exact(f(p)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        id.set("eps", list(&|p| p.eps));
        id.set("spin_scale", list(&|p| p.spin_scale));
        id.text()
    }

    /// Every point with its body and its ensemble options, checked before any file is written.
    pub(crate) fn resolved_points(
        &self,
        body: &Body,
    ) -> Result<Vec<(Point, Body, EnsembleOptions)>, EnsembleError> {
        self.points
            .iter()
            .map(|&point| {
                let bk = if point.spin_scale == 1.0 {
                    body.clone()
                } else {
                    body.with_spin_scale(point.spin_scale)
                };
                let eo = self.at(point, &bk)?;
                // What would stop every sample, refused before any file is written.
                crate::ensemble::capture::preflight(&bk, &eo)?;
                Ok((point, bk, eo))
            })
            .collect()
    }

    /// Options that do not go together, and points given twice.
    pub(crate) fn check(&self) -> Result<(), EnsembleError> {
        if let Some(c) = conflict(
            self.resume,
            self.keep_samples,
            self.paired,
            self.ensemble.engine,
            false,
        ) {
            return Err(EnsembleError::Conflict(c));
        }
        self.ensemble.sampling.check(self.ensemble.samples)?;
        for (i, p) in self.points.iter().enumerate() {
            if self.points[..i].contains(p) {
                return Err(EnsembleError::Incompatible(
                    "a point (ε, spin scale) is given twice",
                ));
            }
        }
        Ok(())
    }

    /// The ensemble options of one point's body.
    fn at(&self, point: Point, body: &Body) -> Result<EnsembleOptions, EnsembleError> {
        let reduced = match self.reduced {
            ReducedChoice::Dop853 { rtol } => Integrator::Dop853 { rtol, atol: rtol },
            ReducedChoice::Fixed { dt } => Integrator::Fixed {
                dt: match dt {
                    Some(dt) => dt,
                    None => crate::reduced::default_fixed_dt_of(body)?,
                },
                scheme: FIXED_DEFAULT_SCHEME,
            },
        };
        Ok(EnsembleOptions {
            eps: Some(point.eps),
            reduced,
            ..self.ensemble
        })
    }
}

/// Runs every point of `opts` on `body` and writes the tables into `out` with provenance
/// `prov`. Samples computed before a failure stay in the partial file for `resume`.
pub fn run_sweep(
    body: &Body,
    opts: &SweepOptions,
    out: &Path,
    prov: &Provenance,
    observer: &dyn SweepObserver,
) -> Result<SweepFiles, EnsembleError> {
    write_sweep(body, opts, out, prov, observer, Source::Here)
}

/// The computation of a point's samples elsewhere (other processes): called with the point's
/// place in the sweep, its body and options and the index range still to do, it hands the
/// rows to the sink in index order.
pub type Remote<'a> = dyn FnMut(
        usize,
        &Body,
        &EnsembleOptions,
        std::ops::Range<u64>,
        &mut dyn FnMut(&[CaptureSample]),
    ) -> Result<(), EnsembleError>
    + 'a;

/// Where the samples of a capture run come from.
pub enum Source<'a> {
    /// Computed by this process.
    Here,
    /// All given, per point (the shards of a merged run): nothing is computed.
    Given(Vec<Vec<CaptureSample>>),
    /// Computed elsewhere (MPI ranks), streamed in index order.
    Elsewhere(&'a mut Remote<'a>),
}

/// Two settings of a capture run that do not go together, and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Conflict {
    /// The one.
    pub setting: &'static str,
    /// The other (`no_samples` for `keep_samples` off, `engine` for an engine that does not
    /// go with the first).
    pub other: &'static str,
    /// Why.
    pub why: &'static str,
}

impl std::fmt::Display for Conflict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} cannot go with {}: {}",
            self.setting, self.other, self.why
        )
    }
}

/// The rules of a capture run's settings, in the one place both the run (which names them as
/// the user set them) and the sweep (for callers of the library) check them: resume, paired,
/// the samples kept, the engine and a shard.
pub fn conflict(
    resume: bool,
    keep_samples: bool,
    paired: bool,
    engine: Engine,
    sharded: bool,
) -> Option<Conflict> {
    let c = |setting, other, why| {
        Some(Conflict {
            setting,
            other,
            why,
        })
    };
    if resume && !keep_samples {
        c(
            "resume",
            "no_samples",
            "a resumed run continues its samples file",
        )
    } else if resume && paired {
        c(
            "resume",
            "paired",
            "a resumed run continues its samples file",
        )
    } else if paired && !keep_samples {
        c("paired", "no_samples", "a paired run compares samples")
    } else if paired && !matches!(engine, Engine::Rapier | Engine::Mujoco) {
        c(
            "paired",
            "engine",
            "a paired run compares a full engine (rapier or mujoco) with the reduced model",
        )
    } else if sharded && paired {
        c(
            "shard",
            "paired",
            "run the rapier and the reduced ensembles as two runs",
        )
    } else if sharded && resume {
        c(
            "shard",
            "resume",
            "a shard continues its own partial file when started again",
        )
    } else {
        None
    }
}

/// The tables of a capture run, its samples from `source`: every source writes the same bytes.
pub fn write_sweep(
    body: &Body,
    opts: &SweepOptions,
    out: &Path,
    prov: &Provenance,
    observer: &dyn SweepObserver,
    mut source: Source<'_>,
) -> Result<SweepFiles, EnsembleError> {
    let samples_path = out.join(format!("{}_capture_samples.csv", body.name));
    let summary_path = out.join(format!("{}_capture.csv", body.name));
    let identity = RunIdentity::new(
        out.join(format!("{}_capture.run", body.name)),
        opts.identity(body),
    );
    opts.check()?;
    // Every point's body and options before any file is written: a set-up error leaves
    // nothing behind.
    let points = opts.resolved_points(body)?;
    // One writer for the run's whole life: a second process (another terminal, a requeued
    // job) is refused before it reads or writes anything.
    let _lock = WriterLock::acquire(
        &out.join(format!("{}_capture.lock", body.name)),
        &format!("capture {}", body.name),
    )?;
    let mut partial = SamplesFile::at(&samples_path);
    let earlier = earlier_samples(body, opts, &mut source, &identity, &mut partial)?;
    let mut tables = SweepTables::default();
    for (place, (point, bk, eo)) in points.into_iter().enumerate() {
        let before = samples_at(&earlier, point);
        observer.point_started(point, eo.samples, before.len());
        let run = PointRun {
            place,
            point,
            body: &bk,
            opts: &eo,
            before,
        };
        let progress = |done: usize| observer.samples_done(done);
        let (samples, summary) = match run.samples(opts, &mut source, &mut partial, &progress) {
            Ok(done) => done,
            Err(PointFailure::Keep(e)) => return Err(e),
            // Nothing computed yet: leave nothing behind.
            Err(PointFailure::Discard(e)) => {
                partial.discard();
                identity.remove();
                return Err(e);
            }
        };
        observer.point_finished(point, &summary);
        if opts.paired {
            tables.pair(&run, &samples, observer)?;
        }
        tables.rows_written += samples.len();
        tables.summaries.push(summary);
    }
    let paired = if opts.paired {
        let p = out.join(format!("{}_capture_paired.csv", body.name));
        prov.write_table(&p, &tables.paired)?;
        Some(p)
    } else {
        None
    };
    prov.write_table(&summary_path, &tables.summaries)?;
    let samples = if opts.keep_samples {
        // The samples file appears, complete, only after the summary.
        partial.finish(&samples_path)?;
        // The finished samples table is written whole, as a merge writes it: its digests were
        // for the resume only.
        let _ = std::fs::remove_file(crate::ensemble::durable::resume::digests_of(&samples_path));
        prov.write_sidecar::<CaptureSample>(&samples_path, tables.rows_written)?;
        identity.remove();
        Some(samples_path)
    } else {
        None
    };
    Ok(SweepFiles {
        summary: summary_path,
        samples,
        paired,
    })
}

/// The samples finished before this run: all those given (then also written to the durable
/// file), or with `resume` the whole rows of the interrupted run's file; none for a new run,
/// whose durable file is started here (with `keep_samples`).
fn earlier_samples(
    body: &Body,
    opts: &SweepOptions,
    source: &mut Source<'_>,
    identity: &RunIdentity,
    partial: &mut SamplesFile,
) -> Result<Vec<CaptureSample>, EnsembleError> {
    let mut earlier = Vec::new();
    if let Source::Given(given) = source {
        earlier = std::mem::take(given).into_iter().flatten().collect();
        if opts.keep_samples {
            identity.start(partial)?;
            partial.rewrite(&earlier)?;
        }
    } else if opts.keep_samples {
        if opts.resume {
            identity.check()?;
            let points: Vec<(f64, f64)> =
                opts.points.iter().map(|p| (p.eps, p.spin_scale)).collect();
            earlier = partial.read_complete(opts.ensemble.samples, &points)?;
            // Every kept row's start is its index's: a row of another run or an altered start
            // is refused, naming the file and the row.
            let e = &opts.ensemble;
            for (k, s) in earlier.iter().enumerate() {
                let (l0, big_l0) = crate::ensemble::starts::disc_start(
                    body, e.sampling, e.seed, e.delta, s.index,
                )?;
                if l0 != s.l0 || big_l0 != s.big_l0 {
                    return Err(EnsembleError::BadResume(format!(
                        "{}: row {} (after the header): sample {} starts at (l0, L0) = ({}, {}), where this run's sample {} starts at ({l0}, {big_l0})",
                        partial.path().display(),
                        k + 1,
                        s.index,
                        s.l0,
                        s.big_l0,
                        s.index
                    )));
                }
            }
        } else {
            identity.start(partial)?;
        }
    }
    Ok(earlier)
}

/// The samples of `earlier` at `point`.
fn samples_at(earlier: &[CaptureSample], point: Point) -> Vec<CaptureSample> {
    earlier
        .iter()
        .filter(|s| s.epsilon == point.eps && s.spin_scale == point.spin_scale)
        .cloned()
        .collect()
}

/// The tables of a capture run, gathered point by point.
#[derive(Default)]
struct SweepTables {
    /// The summary rows (with `paired`, the reduced model's row before each point's).
    summaries: Vec<CaptureSummary>,
    /// The agreement rows (with `paired`).
    paired: Vec<Agreement>,
    /// The samples kept for the samples table.
    rows_written: usize,
}

impl SweepTables {
    /// Runs the reduced model on the starts of `run` and adds its summary and its agreement
    /// with the point's `samples`.
    fn pair(
        &mut self,
        run: &PointRun<'_>,
        samples: &[CaptureSample],
        observer: &dyn SweepObserver,
    ) -> Result<(), EnsembleError> {
        let red_opts = EnsembleOptions {
            engine: Engine::Reduced,
            ..*run.opts
        };
        let (red, red_summary) =
            measure(run.body, &red_opts, &|_| {}).map_err(|e| run.at_point(e))?;
        let ag = paired(&run.body.name, &red, samples)?;
        observer.paired(&ag, &red_summary);
        self.paired.push(ag);
        self.summaries.push(red_summary);
        Ok(())
    }
}

/// How a point's samples failed: whether the durable file stays for `resume`.
enum PointFailure {
    /// The run stops with this error; what is on disk stays.
    Keep(EnsembleError),
    /// Nothing was computed yet: the durable file and the run's identity are removed.
    Discard(EnsembleError),
}

/// What streaming a point's samples gave: the summary (or why it failed), the first error
/// of appending to the durable file, and the samples kept (the earlier ones first).
struct Streamed {
    /// The summary folded from the samples, or the failure.
    result: Result<CaptureSummary, EnsembleError>,
    /// The first failure to append a chunk to the durable file.
    write_err: Option<EnsembleError>,
    /// Every sample of the point so far, in index order.
    kept: Vec<CaptureSample>,
}

/// One point of a capture run being computed.
struct PointRun<'a> {
    /// Its place in the sweep.
    place: usize,
    /// ε and the spin scale.
    point: Point,
    /// The body at this point's spin scale.
    body: &'a Body,
    /// The ensemble options at this point.
    opts: &'a EnsembleOptions,
    /// The samples finished by an earlier run.
    before: Vec<CaptureSample>,
}

impl PointRun<'_> {
    /// `e` as a failure at this point.
    fn at_point(&self, e: EnsembleError) -> EnsembleError {
        EnsembleError::AtPoint {
            eps: self.point.eps,
            spin_scale: self.point.spin_scale,
            cause: Box::new(e),
        }
    }

    /// The point's samples (none without `keep_samples`) and summary, from `source`; with
    /// `keep_samples` the new samples are appended to `partial` as they come.
    fn samples(
        &self,
        sweep: &SweepOptions,
        source: &mut Source<'_>,
        partial: &mut SamplesFile,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<(Vec<CaptureSample>, CaptureSummary), PointFailure> {
        let keep = sweep.keep_samples;
        let streamed = if let Source::Elsewhere(remote) = source {
            self.stream_remote(&mut **remote, keep, partial, progress)
        } else if keep {
            self.stream_here(partial, progress)
        } else {
            // Summaries only: the rows of a merge are folded as they are (`before` holds them
            // all); a run here computes them, memory O(chunk).
            let s = measure_streaming(self.body, self.opts, &self.before, progress, &mut |_| {})
                .map_err(|e| PointFailure::Keep(self.at_point(e)))?;
            return Ok((Vec::new(), s));
        };
        self.settle(streamed, keep, partial)
    }

    /// Rows from elsewhere, kept in order (and appended to the durable file with `keep`),
    /// then the summary folded from them as from rows of an earlier run.
    fn stream_remote(
        &self,
        remote: &mut Remote<'_>,
        keep: bool,
        partial: &mut SamplesFile,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Streamed {
        let mut write_err: Option<EnsembleError> = None;
        let mut kept = self.before.clone();
        let n = self.opts.samples as u64;
        let before = self.before.len() as u64;
        let result = remote(self.place, self.body, self.opts, before..n, &mut |chunk| {
            if keep && write_err.is_none() {
                if let Err(e) = partial.append(chunk) {
                    write_err = Some(e.into());
                }
            }
            kept.extend_from_slice(chunk);
            progress(kept.len());
        })
        .and_then(|()| measure_streaming(self.body, self.opts, &kept, &|_| {}, &mut |_| {}));
        Streamed {
            result,
            write_err,
            kept,
        }
    }

    /// The point's samples computed here, each chunk appended to the durable file.
    fn stream_here(
        &self,
        partial: &mut SamplesFile,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Streamed {
        let mut write_err: Option<EnsembleError> = None;
        let mut kept = self.before.clone();
        let result =
            measure_streaming(self.body, self.opts, &self.before, progress, &mut |chunk| {
                if write_err.is_none() {
                    if let Err(e) = partial.append(chunk) {
                        write_err = Some(e.into());
                    }
                }
                kept.extend_from_slice(chunk);
            });
        Streamed {
            result,
            write_err,
            kept,
        }
    }

    /// The samples (with `keep`) and summary of a finished stream, or how it failed: samples
    /// on disk are kept for `resume`; a failure before any was written leaves nothing behind.
    fn settle(
        &self,
        streamed: Streamed,
        keep: bool,
        partial: &SamplesFile,
    ) -> Result<(Vec<CaptureSample>, CaptureSummary), PointFailure> {
        match streamed.result {
            Ok(s) => {
                if let Some(e) = streamed.write_err {
                    return Err(PointFailure::Keep(e));
                }
                Ok((if keep { streamed.kept } else { Vec::new() }, s))
            }
            Err(e) if keep && partial.has_rows() => {
                Err(PointFailure::Keep(EnsembleError::Interrupted {
                    cause: Box::new(self.at_point(e)),
                    partial: partial.path().to_path_buf(),
                }))
            }
            Err(e) if keep => Err(PointFailure::Discard(self.at_point(e))),
            Err(e) => Err(PointFailure::Keep(self.at_point(e))),
        }
    }
}
