//! `capture`: the capture statistics of starts in a disc around the body's initial point, at
//! one point or over an ε or spin sweep; whole, as one shard of a cluster run, or across MPI
//! ranks.

use super::{checked_eps, excludes, load_body, positive, Context, Run, RunError};
use crate::body::Body;
use crate::ensemble::distribute::shard::Shard;
use crate::ensemble::durable::sweep::{run_sweep, Point, ReducedChoice, SweepFiles, SweepOptions};
use crate::ensemble::{Engine, Sampling};
use crate::output::Provenance;
use std::path::PathBuf;

/// A sweep of a capture run.
#[derive(Debug, Clone, PartialEq)]
pub enum Sweep {
    /// Over these values of ε.
    Eps(Vec<f64>),
    /// Over these scales of the rotors' spin (at the run's ε).
    Rho(Vec<f64>),
}

/// How a run is split over machines.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Split {
    /// Whole, here.
    Whole,
    /// One shard: `I/N`, `slurm` or `k8s/N` ([`Shard::parse`]).
    Shard(String),
    /// Across the ranks of an MPI run, in chunks of this many samples (none: the default).
    Mpi(Option<usize>),
}

/// The reduced model's integrator in a capture run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReducedKind {
    /// DOP853 (adaptive), at the run's `rtol`.
    Dop853,
    /// The Lie–Poisson splitting at the run's `dt`.
    Fixed,
}

/// How the starts fill the disc, as the user asks for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StartsChoice {
    /// Independent uniform starts.
    Random,
    /// Scrambled Sobol replicas (none: the default count for the run's size).
    Sobol(Option<u32>),
}

/// A capture run on a body file.
#[derive(Debug, Clone, PartialEq)]
pub struct Capture {
    /// The body file.
    pub body: PathBuf,
    /// Starts N per point.
    pub samples: usize,
    /// Seed of the starts.
    pub seed: u64,
    /// Radius δ of the disc.
    pub delta: f64,
    /// The engine.
    pub engine: Engine,
    /// How the starts fill the disc.
    pub starts: StartsChoice,
    /// ε (none: the body file's).
    pub eps: Option<f64>,
    /// The sweep (none: one point).
    pub sweep: Option<Sweep>,
    /// The reduced model's integrator.
    pub integrator: ReducedKind,
    /// DOP853's relative tolerance.
    pub rtol: f64,
    /// The fixed step of the splitting or of the batched RK4 (none: their defaults,
    /// [`crate::reduced::default_fixed_dt`] and [`crate::reduced::batch::default_dt`]).
    pub dt: Option<f64>,
    /// rapier's step.
    pub full_dt: f64,
    /// MuJoCo's RK4 step (none: the default).
    pub mujoco_dt: Option<f64>,
    /// Worker threads (none: all cores).
    pub threads: Option<usize>,
    /// Write every sample (off: summaries only).
    pub keep_samples: bool,
    /// Continue the interrupted run in `out`.
    pub resume: bool,
    /// Also the reduced model on the same starts, and the agreement (rapier engine).
    pub paired: bool,
    /// How the run is split.
    pub split: Split,
    /// The output folder.
    pub out: PathBuf,
}

impl Default for Capture {
    fn default() -> Self {
        Capture {
            body: PathBuf::new(),
            samples: crate::ensemble::DEFAULT_SAMPLES,
            seed: 1,
            delta: crate::ensemble::DEFAULT_DELTA,
            engine: Engine::Reduced,
            starts: StartsChoice::Sobol(None),
            eps: None,
            sweep: None,
            integrator: ReducedKind::Dop853,
            rtol: crate::reduced::DOP853_DEFAULT_RTOL,
            dt: None,
            full_dt: crate::rapier::ENSEMBLE_DT,
            mujoco_dt: None,
            threads: None,
            keep_samples: true,
            resume: false,
            paired: false,
            split: Split::Whole,
            out: PathBuf::from("results/capture"),
        }
    }
}

/// A capture run checked: the body, its options and the output folder.
#[derive(Debug, Clone)]
pub struct CapturePlan {
    /// The body.
    pub body: Body,
    /// The options of the sweep.
    pub opts: SweepOptions,
}

/// What a capture run wrote.
#[derive(Debug)]
pub enum CaptureOutcome {
    /// The tables of the run.
    Tables(SweepFiles),
    /// One shard's file.
    Shard {
        /// The file.
        file: PathBuf,
        /// The shard.
        shard: Shard,
        /// Samples per point.
        samples: usize,
    },
    /// Nothing here: a rank of an MPI run other than 0.
    Rank,
}

impl StartsChoice {
    /// The library's sampling of `samples` starts.
    pub fn sampling(self, samples: usize) -> Result<Sampling, RunError> {
        match self {
            StartsChoice::Random => Ok(Sampling::Random),
            StartsChoice::Sobol(None) => Ok(Sampling::default_for(samples)),
            StartsChoice::Sobol(Some(r)) => {
                Sampling::sobol(r).map_err(|e| super::bad("replicas", r, &e.to_string()))
            }
        }
    }
}

impl Capture {
    /// Whether `self` and `other` write the same tables: equal but for threads, resuming, how
    /// the run is split and the output folder (tables written elsewhere and moved are the
    /// tables of the folder they are read in).
    pub fn same_tables(&self, other: &Capture) -> bool {
        let norm = |c: &Capture| Capture {
            threads: None,
            resume: false,
            split: Split::Whole,
            out: PathBuf::new(),
            ..c.clone()
        };
        norm(self) == norm(other)
    }

    /// Checks every setting and resolves the points (the ensemble of each with its ε).
    pub fn plan(&self, prov: &mut Provenance) -> Result<CapturePlan, RunError> {
        let b = load_body(&self.body, prov)?;
        if self.engine == Engine::Mujoco && !cfg!(feature = "mujoco") {
            return Err(super::full::mujoco_not_built("engine"));
        }
        self.check_combinations()?;
        let mut ensemble = super::ensemble_options(
            self.samples,
            self.delta,
            self.seed,
            self.engine,
            self.starts,
            self.full_dt,
            self.dt,
        )?;
        if let Some(dt) = self.mujoco_dt {
            ensemble = ensemble
                .with_mujoco_dt(dt)
                .map_err(|e| super::bad("mujoco_dt", dt, &e.to_string()))?;
        }
        positive("rtol", self.rtol)?;
        let points = self.points(&b)?;
        let eps_used: Vec<String> = points.iter().map(|p| format!("{:e}", p.eps)).collect();
        let scales: Vec<String> = points.iter().map(|p| format!("{}", p.spin_scale)).collect();
        prov.resolve("epsilon", eps_used.join(","));
        prov.resolve("spin_scale", scales.join(","));
        if self.engine == Engine::Batch {
            let eps: Vec<f64> = points.iter().map(|p| p.eps).collect();
            super::resolve_batch_dt(prov, &b, &self.body, self.dt, &eps)?;
        }
        if self.engine == Engine::Mujoco {
            super::record_mujoco(prov);
        }
        let reduced = match self.integrator {
            ReducedKind::Dop853 => ReducedChoice::Dop853 { rtol: self.rtol },
            ReducedKind::Fixed => ReducedChoice::Fixed { dt: self.dt },
        };
        let opts = SweepOptions {
            ensemble,
            reduced,
            points,
            keep_samples: self.keep_samples,
            resume: self.resume,
            paired: self.paired,
        };
        Ok(CapturePlan { body: b, opts })
    }

    /// The settings that do not go together.
    fn check_combinations(&self) -> Result<(), RunError> {
        let sharded = matches!(self.split, Split::Shard(_));
        match crate::ensemble::durable::sweep::conflict(
            self.resume,
            self.keep_samples,
            self.paired,
            self.engine,
            sharded,
        ) {
            Some(c) if c.other == "engine" => Err(super::bad(c.other, self.engine, c.why)),
            Some(c) => Err(excludes(c.setting, c.other, c.why)),
            None => Ok(()),
        }
    }

    /// The points of the run.
    fn points(&self, b: &Body) -> Result<Vec<Point>, RunError> {
        let eps0 = checked_eps("eps", b.epsilon_or(self.eps))?;
        let at = |eps, spin_scale| Point { eps, spin_scale };
        Ok(match &self.sweep {
            None => vec![at(eps0, 1.0)],
            Some(Sweep::Eps(v)) | Some(Sweep::Rho(v)) if v.is_empty() => {
                return Err(RunError::Needs {
                    setting: "sweep",
                    needs: "values",
                    values: None,
                })
            }
            Some(Sweep::Eps(values)) => values
                .iter()
                .map(|e| checked_eps("eps", *e).map(|e| at(e, 1.0)))
                .collect::<Result<_, _>>()?,
            Some(Sweep::Rho(values)) => {
                if b.spec.rotor.is_empty() && b.spec.abstract_body.is_none() {
                    return Err(RunError::at(
                        &self.body,
                        super::bad(
                            "sweep",
                            "rho",
                            "it scales the rotors' spin, and the body has no rotor",
                        ),
                    ));
                }
                for k in values {
                    if !k.is_finite() {
                        return Err(super::bad("values", k, "spin scales must be finite"));
                    }
                }
                values.iter().map(|k| at(eps0, *k)).collect()
            }
        })
    }

    /// Runs the capture and writes its tables (or its shard).
    pub fn execute(
        &self,
        prov: &mut Provenance,
        cx: &Context<'_>,
    ) -> Result<CaptureOutcome, RunError> {
        if let Split::Mpi(chunk) = self.split {
            return self.execute_mpi(prov, cx, chunk);
        }
        let plan = self.plan(prov)?;
        let at = |e: crate::ensemble::EnsembleError| RunError::at(&self.body, e);
        let pool = super::pool(self.threads)?;
        if let Split::Shard(spec) = &self.split {
            let whole = Run::Capture(Capture {
                split: Split::Whole,
                resume: false,
                ..self.clone()
            });
            let (shard, file) =
                super::one_shard((spec, &whole), (&self.body, &self.out), &pool, cx, |c| {
                    crate::ensemble::distribute::shard::run_shard(&plan.body, &plan.opts, c)
                })?;
            return Ok(CaptureOutcome::Shard {
                file,
                shard,
                samples: plan.opts.ensemble.samples,
            });
        }
        let files = pool
            .install(|| run_sweep(&plan.body, &plan.opts, &self.out, prov, cx.observer))
            .map_err(at)?;
        Ok(CaptureOutcome::Tables(files))
    }

    /// `capture` across MPI ranks: every rank sets the run up; rank 0 writes the tables.
    #[cfg(feature = "mpi")]
    fn execute_mpi(
        &self,
        prov: &mut Provenance,
        cx: &Context<'_>,
        chunk: Option<usize>,
    ) -> Result<CaptureOutcome, RunError> {
        use crate::ensemble::distribute::mpi::{default_chunk, give_up, run_sweep_mpi};
        use mpi::topology::Communicator;
        let mpi_error = |m: String| RunError::Mpi(m);
        // Only the main thread calls MPI (rank 0 computes on a thread of its own, and every
        // rank on rayon's): the standard's level for that is FUNNELED.
        let (universe, level) = mpi::initialize_with_threading(mpi::Threading::Funneled)
            .ok_or_else(|| mpi_error("MPI is already initialised".into()))?;
        if level < mpi::Threading::Funneled {
            return Err(mpi_error(
                "this MPI gives a thread level below Funneled, which overturn needs".to_owned(),
            ));
        }
        let world = universe.world();
        let size = world.size() as usize;
        // A binary built against one MPI and launched by another's mpirun sees "rank 0 of 1".
        for var in ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"] {
            if let Some(n) = std::env::var(var)
                .ok()
                .and_then(|v| v.parse::<usize>().ok())
            {
                if n != size {
                    return Err(mpi_error(format!("{var} = {n} but MPI sees {size} rank(s): the launcher is not the MPI this overturn was built against")));
                }
            }
        }
        let plan = match super::checked_threads(self.threads).and_then(|_| self.plan(prov)) {
            Ok(p) => p,
            Err(e) => {
                give_up(&world, &e.to_string());
                return Err(e);
            }
        };
        let chunk = chunk.unwrap_or_else(|| default_chunk(plan.opts.ensemble.samples, size));
        prov.resolve(
            "split",
            format!("MPI, {size} ranks, chunks of {chunk} samples"),
        );
        let silent = super::Silent;
        let observer: &dyn crate::ensemble::durable::sweep::SweepObserver = if world.rank() == 0 {
            cx.observer
        } else {
            &silent
        };
        let files = run_sweep_mpi(
            &world,
            &plan.body,
            &plan.opts,
            &self.out,
            prov,
            observer,
            chunk,
            self.threads,
        )
        .map_err(|e| RunError::at(&self.body, e))?;
        Ok(files.map_or(CaptureOutcome::Rank, CaptureOutcome::Tables))
    }

    /// `capture` across MPI ranks in a build without MPI: says how to get it.
    #[cfg(not(feature = "mpi"))]
    fn execute_mpi(
        &self,
        _: &mut Provenance,
        _: &Context<'_>,
        _: Option<usize>,
    ) -> Result<CaptureOutcome, RunError> {
        Err(RunError::NotBuilt {
            setting: "mpi",
            value: None,
            what: "MPI",
            feature: "mpi",
            needs: "Open MPI or MPICH and libclang",
        })
    }
}

impl std::fmt::Display for CaptureOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CaptureOutcome::Tables(files) => write_files(f, files),
            CaptureOutcome::Shard {
                file,
                shard,
                samples,
            } => writeln!(
                f,
                "wrote {} (shard {} of {}: samples {}..{} of every point)",
                file.display(),
                shard.index,
                shard.count,
                shard.range(*samples).start,
                shard.range(*samples).end
            ),
            CaptureOutcome::Rank => Ok(()),
        }
    }
}

/// "wrote …" for the files of a capture run.
pub(crate) fn write_files(f: &mut std::fmt::Formatter<'_>, files: &SweepFiles) -> std::fmt::Result {
    if let Some(p) = &files.paired {
        writeln!(f, "wrote {}", p.display())?;
    }
    match &files.samples {
        Some(p) => writeln!(f, "wrote {} and {}", p.display(), files.summary.display()),
        None => writeln!(f, "wrote {}", files.summary.display()),
    }
}

/// The shard a job names ([`Shard::parse`], from this process's environment).
pub(crate) fn parse_shard(spec: &str) -> Result<Shard, RunError> {
    Shard::parse(spec, &|v| std::env::var(v).ok()).map_err(|e| match e {
        crate::ensemble::EnsembleError::BadShard(why) => super::bad("shard", spec, &why),
        e => e.into(),
    })
}
