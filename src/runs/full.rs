//! `full`: one full-dynamics trajectory of a body (rapier, or MuJoCo with the feature), or
//! rapier's dt study; and the rapier settings that `full` and `compare` share.
//!
//! One run of the rapier model from the body's initial point, with its summary.

use super::ExperimentError;
use super::{checked_eps, counting_steps, load_body, wrote, Observer, RunError};
use crate::body::Body;
use crate::geometry::MassModel;
use crate::output::{OutputError, Provenance};
use crate::rapier::{Gyro, Joints, RapierOptions};
use crate::tables::DtStudyRow;
use crate::theory::adiabatic::predict;
use std::path::{Path, PathBuf};

/// The rapier model's settings of a single run, as its user gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RapierSettings {
    /// ε (none: the body file's).
    pub eps: Option<f64>,
    /// rapier's time step.
    pub dt: f64,
    /// rapier substeps per step.
    pub substeps: usize,
    /// The gyroscopic term (none: Strang with impulse joints, rapier's with multibody joints).
    pub gyro: Option<Gyro>,
    /// How the parts are joined to the base.
    pub joints: Joints,
    /// rapier's unbiased joint passes after the position update.
    pub stabilization: usize,
    /// Stiffness of the point masses' position motors (per unit mass).
    pub motor_stiffness: f64,
    /// Damping of the position motors (per unit mass or inertia).
    pub motor_damping: f64,
    /// Stiffness of the links' position motors (per unit inertia).
    pub link_motor_stiffness: f64,
    /// End time (none: K/ε).
    pub t_end: Option<f64>,
    /// Rows of the trajectory table.
    pub rows: usize,
}

impl Default for RapierSettings {
    fn default() -> Self {
        let o = RapierOptions::default();
        RapierSettings {
            eps: None,
            dt: crate::rapier::DEFAULT_DT,
            substeps: crate::rapier::DEFAULT_SUBSTEPS,
            gyro: None,
            joints: o.joints,
            stabilization: 0,
            motor_stiffness: o.motor_stiffness,
            motor_damping: o.motor_damping,
            link_motor_stiffness: o.link_motor_stiffness,
            t_end: None,
            rows: crate::runs::full::RAPIER_DEFAULT_ROWS,
        }
    }
}

impl RapierSettings {
    /// The body of `path`, and ε and the rapier options checked.
    pub(crate) fn resolve(
        &self,
        path: &Path,
        prov: &mut Provenance,
    ) -> Result<(Body, RapierRun), RunError> {
        let b = load_body(path, prov)?;
        let eps = checked_eps("eps", b.epsilon_or(self.eps))?;
        prov.resolve("epsilon", eps);
        prov.resolve(
            "t_end",
            self.t_end.unwrap_or(b.spec.experiment.horizon / eps),
        );
        if self.rows == 0 || self.rows > crate::reduced::MAX_ROWS {
            return Err(super::bad(
                "rows",
                self.rows,
                &format!("must lie in [1, {}]", crate::reduced::MAX_ROWS),
            ));
        }
        let opts = RapierOptions {
            dt: self.dt,
            substeps: self.substeps,
            gyro: self.gyro.unwrap_or(match self.joints {
                Joints::Impulse => Gyro::Strang,
                _ => Gyro::Rapier,
            }),
            joints: self.joints,
            motor_stiffness: self.motor_stiffness,
            stabilization: self.stabilization,
            motor_damping: self.motor_damping,
            link_motor_stiffness: self.link_motor_stiffness,
            ..RapierOptions::default()
        };
        prov.resolve("gyro", format!("{:?}", opts.gyro).to_lowercase());
        let run = RapierRun {
            eps: Some(eps),
            t_end: self.t_end,
            rows: self.rows,
            full: opts,
        };
        Ok((b, run))
    }
}

/// The engine of a single full-dynamics run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FullEngine {
    /// rapier.
    Rapier,
    /// MuJoCo (a build with the feature `mujoco`).
    Mujoco,
}

/// One full-dynamics run of a body file, or rapier's dt study.
#[derive(Debug, Clone, PartialEq)]
pub struct Full {
    /// The body file.
    pub body: PathBuf,
    /// The rapier settings (ε, end time and rows for MuJoCo too).
    pub rapier: RapierSettings,
    /// Instead of one run: rapier at dt, dt/2 and dt/4, and the observed orders.
    pub dt_study: bool,
    /// The engine.
    pub engine: FullEngine,
    /// MuJoCo's RK4 step.
    pub mujoco_dt: f64,
    /// The output folder.
    pub out: PathBuf,
}

/// What a full run made.
#[derive(Debug)]
pub enum FullOutcome {
    /// One run and its files.
    Run {
        /// The run.
        run: Box<FullBodyRun>,
        /// The files written.
        files: Vec<PathBuf>,
    },
    /// The dt study and its table.
    DtStudy {
        /// Body name.
        body: String,
        /// The step.
        dt: f64,
        /// The end time.
        t_end: f64,
        /// Its rows.
        rows: Vec<DtStudyRow>,
        /// The table.
        file: PathBuf,
    },
}

impl Full {
    /// Runs and writes the trajectory, its transitions and its summary (or the dt study's
    /// table).
    pub fn execute(
        &self,
        prov: &mut Provenance,
        observer: &dyn Observer,
    ) -> Result<FullOutcome, RunError> {
        if self.engine == FullEngine::Mujoco && self.dt_study {
            return Err(super::excludes(
                "dt_study",
                "engine",
                "the dt study is of rapier's first-order step",
            ));
        }
        let (b, run) = self.rapier.resolve(&self.body, prov)?;
        let at = |e: RunError| RunError::at(&self.body, e);
        let eps = run.eps_for(&b);
        if self.engine == FullEngine::Mujoco {
            super::record_mujoco(prov);
        }
        let r = match (self.engine, self.dt_study) {
            (FullEngine::Mujoco, _) => mujoco_run(
                &b,
                eps,
                self.mujoco_dt,
                self.rapier.t_end,
                self.rapier.rows,
                observer,
            )
            .map_err(at)?,
            (FullEngine::Rapier, true) => {
                let t = self.rapier.t_end.unwrap_or(b.spec.experiment.horizon / eps);
                let message = format!("{} dt study", b.name);
                let rows = counting_steps(observer, "rapier steps", &message, |p| {
                    run.with_t_end(t)
                        .and_then(|r| super::dt_study::dt_study_observed(&b, &r, p))
                })
                .map_err(|e| at(e.into()))?;
                let file = super::dt_study::write_table(&b.name, &rows, &self.out, prov)?;
                return Ok(FullOutcome::DtStudy {
                    body: b.name.clone(),
                    dt: self.rapier.dt,
                    t_end: t,
                    rows,
                    file,
                });
            }
            (FullEngine::Rapier, false) => counting_steps(
                observer,
                "rapier steps",
                &format!("{} rapier", b.name),
                |p| crate::runs::full::full_body_observed(&b, &run, p),
            )
            .map_err(|e| at(e.into()))?,
        };
        let files = r.write_tables(&self.out, prov)?;
        Ok(FullOutcome::Run {
            run: Box::new(r),
            files,
        })
    }
}

/// The MuJoCo run of the body (feature `mujoco`).
#[cfg(feature = "mujoco")]
fn mujoco_run(
    b: &Body,
    eps: f64,
    dt: f64,
    t_end: Option<f64>,
    rows: usize,
    observer: &dyn Observer,
) -> Result<FullBodyRun, RunError> {
    Ok(counting_steps(observer, "MuJoCo steps", &b.name, |p| {
        crate::runs::full::mujoco_body_observed(b, Some(eps), dt, t_end, rows, p)
    })?)
}

/// The MuJoCo run in a build without the feature: says how to get it.
#[cfg(not(feature = "mujoco"))]
fn mujoco_run(
    _: &Body,
    _: f64,
    _: f64,
    _: Option<f64>,
    _: usize,
    _: &dyn Observer,
) -> Result<FullBodyRun, RunError> {
    Err(mujoco_not_built("engine"))
}

/// The error of a setting that needs MuJoCo in a build without it.
pub(crate) fn mujoco_not_built(setting: &'static str) -> RunError {
    RunError::NotBuilt {
        setting,
        value: Some("mujoco"),
        what: "MuJoCo",
        feature: "mujoco",
        needs: "MuJoCo 4.x: its Python package mujoco-core, docs/mujoco.md",
    }
}

impl std::fmt::Display for FullOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FullOutcome::Run { run, files } => {
                write!(f, "{run}")?;
                writeln!(f, "{}", wrote(files))
            }
            FullOutcome::DtStudy {
                body,
                dt,
                t_end,
                rows,
                file,
            } => {
                writeln!(
                    f,
                    "dt study of {body} at dt = {dt}, {dt}/2, {dt}/4 over t ∈ [0, {t_end}]:"
                )?;
                for r in rows {
                    writeln!(f, "{r}")?;
                }
                writeln!(f, "wrote {}", file.display())
            }
        }
    }
}

/// The summary of one rapier run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FullSummary {
    /// Body name.
    pub body: String,
    /// ε.
    pub epsilon: f64,
    /// Time step.
    pub dt: f64,
    /// rapier substeps per step.
    pub substeps: usize,
    /// Final time.
    pub t_end: f64,
    /// Start domain.
    pub start_domain: String,
    /// Predicted τ*.
    pub tau_star_predicted: Option<f64>,
    /// Measured τ of the first transition.
    pub tau_first_crossing: Option<f64>,
    /// Domain entered at the first transition.
    pub first_crossing_into: Option<String>,
    /// Number of transitions.
    pub transitions: usize,
    /// Domain at the end.
    pub final_domain: String,
    /// max |L_world − L_world(0)|/|L_world(0)|.
    pub max_lw_drift: f64,
    /// Largest position tracking error of the point masses.
    pub max_track_position: f64,
    /// Largest relative spin-rate error of the rotors.
    pub max_track_spin: f64,
    /// Largest angle error of a link's rotation relative to its parent (0 without links).
    pub max_track_angle: f64,
    /// Steps.
    pub steps: usize,
    /// Wall time in seconds.
    pub wall_seconds: f64,
    /// Of which inside rapier's step.
    pub rapier_seconds: f64,
}

/// A full-model run (rapier, or MuJoCo with the feature) with its summary.
#[derive(Debug, Clone)]
pub struct FullBodyRun {
    /// The run.
    pub run: crate::full::FullRun,
    /// Its summary.
    pub summary: FullSummary,
    /// The engine's word in the file names: `full` (rapier) or `mujoco`.
    pub stem: &'static str,
}

/// Runs the rapier model of `body` from its initial point as `run` says (by default at the body
/// file's ε over the whole horizon K/ε).
pub fn full_body(body: &Body, run: &RapierRun) -> Result<FullBodyRun, ExperimentError> {
    full_body_observed(body, run, &|_, _| {})
}

/// [`full_body`] reporting its progress (see [`crate::full::StepProgress`]).
pub fn full_body_observed(
    body: &Body,
    run: &RapierRun,
    progress: crate::full::StepProgress<'_>,
) -> Result<FullBodyRun, ExperimentError> {
    let eps = run.eps_for(body);
    full_run(body, eps, run.full, run.t_end, run.rows, progress)
}

/// One rapier run at ε with `opts` for `t_end` (default K/ε), `samples` rows.
pub(super) fn full_run(
    body: &Body,
    eps: f64,
    opts: crate::rapier::RapierOptions,
    t_end: Option<f64>,
    samples: usize,
    progress: crate::full::StepProgress<'_>,
) -> Result<FullBodyRun, ExperimentError> {
    let model = MassModel::new(body)?;
    let g0 = body.initial_g();
    let prediction = predict(&model, &g0)?;
    let t_end = t_end.unwrap_or(model.horizon() / eps);
    let clock = std::time::Instant::now();
    let full = crate::rapier::RapierModel::new(body, eps, &g0, opts)?;
    let run = full.run_observed(t_end, samples, progress)?;
    let summary = summarize(body, eps, opts.substeps, t_end, &prediction, &run, clock);
    Ok(FullBodyRun {
        run,
        summary,
        stem: "full",
    })
}

/// The MuJoCo model of `body` (feature `mujoco`, [`crate::mujoco::run`]) from its initial point
/// at ε (default: the file's), RK4 at `dt`, to `t_end` (default K/ε), `samples` rows. Its
/// summary has the rapier run's columns: one substep, `rapier_seconds` the time inside MuJoCo.
#[cfg(feature = "mujoco")]
pub fn mujoco_body_observed(
    body: &Body,
    eps: Option<f64>,
    dt: f64,
    t_end: Option<f64>,
    samples: usize,
    progress: crate::full::StepProgress<'_>,
) -> Result<FullBodyRun, ExperimentError> {
    let eps = body.epsilon_or(eps);
    let model = MassModel::new(body)?;
    let g0 = body.initial_g();
    let prediction = predict(&model, &g0)?;
    let t_end = t_end.unwrap_or(model.horizon() / eps);
    let clock = std::time::Instant::now();
    let mut m = crate::mujoco::run::MujocoModel::new(body, eps, &g0, dt)?;
    let run = m.run(t_end, samples, progress)?;
    let summary = summarize(body, eps, 1, t_end, &prediction, &run, clock);
    Ok(FullBodyRun {
        run,
        summary,
        stem: "mujoco",
    })
}

/// The summary of a full-model run started at `clock`.
fn summarize(
    body: &Body,
    eps: f64,
    substeps: usize,
    t_end: f64,
    prediction: &crate::theory::adiabatic::Prediction,
    run: &crate::full::FullRun,
    clock: std::time::Instant,
) -> FullSummary {
    let first = run.transitions.first();
    FullSummary {
        body: body.name.clone(),
        epsilon: eps,
        dt: run.dt_used,
        substeps,
        t_end,
        start_domain: run.start.to_string(),
        tau_star_predicted: prediction.crossing.map(|c| c.tau_star),
        tau_first_crossing: first.map(|t| t.tau),
        first_crossing_into: first.map(|t| t.to.to_string()),
        transitions: run.transitions.len(),
        final_domain: run.end_domain.to_string(),
        max_lw_drift: run.max_lw_drift,
        max_track_position: run.max_track_position,
        max_track_spin: run.max_track_spin,
        max_track_angle: run.max_track_angle,
        steps: run.steps,
        wall_seconds: clock.elapsed().as_secs_f64(),
        rapier_seconds: run.rapier_seconds,
    }
}

impl FullBodyRun {
    /// Writes `<body>_<stem>.csv` (the trajectory), `<body>_<stem>_transitions.csv`,
    /// `<body>_<stem>_summary.csv` and, for a body with links, `<body>_<stem>_joints.csv` (every
    /// link joint's tracking at every sample time) into `out` (stem `full` for rapier, `mujoco`).
    pub fn write_tables(&self, out: &Path, prov: &Provenance) -> Result<Vec<PathBuf>, OutputError> {
        let (name, stem) = (&self.summary.body, self.stem);
        let p1 = out.join(format!("{name}_{stem}.csv"));
        let p2 = out.join(format!("{name}_{stem}_transitions.csv"));
        let p3 = out.join(format!("{name}_{stem}_summary.csv"));
        prov.write_table(&p1, &self.run.rows)?;
        prov.write_table(&p2, &self.run.transitions)?;
        prov.write_table(&p3, std::slice::from_ref(&self.summary))?;
        let mut files = vec![p1, p2, p3];
        if !self.run.joint_rows.is_empty() {
            let p4 = out.join(format!("{name}_{stem}_joints.csv"));
            prov.write_table(&p4, &self.run.joint_rows)?;
            files.push(p4);
        }
        Ok(files)
    }
}

/// The unit of every column of this module's tables.
mod columns {
    use super::FullSummary;
    use crate::output::units::*;

    impl crate::output::Row for FullSummary {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("dt", TIME),
            ("substeps", COUNT),
            ("t_end", TIME),
            ("start_domain", LABEL),
            ("tau_star_predicted", SLOW_TIME),
            ("tau_first_crossing", SLOW_TIME),
            ("first_crossing_into", LABEL),
            ("transitions", COUNT),
            ("final_domain", LABEL),
            ("max_lw_drift", RELATIVE),
            ("max_track_position", LENGTH),
            ("max_track_spin", RELATIVE),
            ("max_track_angle", ANGLE),
            ("steps", COUNT),
            ("wall_seconds", WALL_CLOCK),
            ("rapier_seconds", WALL_CLOCK),
        ];
    }
}

/// The run as the command line prints it: the engine and its cost, the crossing against τ*,
/// the end, the world-L drift and the tracking errors.
impl std::fmt::Display for FullBodyRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.summary;
        let (engine, named) = if self.stem == "mujoco" {
            let v = crate::mujoco::version().unwrap_or_default();
            ("MuJoCo", format!("MuJoCo {v} RK4"))
        } else {
            ("rapier", "rapier".to_owned())
        };
        writeln!(
            f,
            "body {}: ε = {}, {named} dt = {} ({} substeps), t ∈ [0, {}]: {} steps in {:.1} s ({:.1} s in {engine}'s step)",
            s.body, s.epsilon, s.dt, s.substeps, s.t_end, s.steps, s.wall_seconds, s.rapier_seconds
        )?;
        match (s.tau_star_predicted, s.tau_first_crossing) {
            (Some(p), Some(m)) => writeln!(
                f,
                "start in {}; first crossing at τ = {m:.6} into {} (predicted τ* = {p:.6})",
                s.start_domain,
                s.first_crossing_into.as_deref().unwrap_or("?")
            )?,
            _ => writeln!(f, "start in {}; no crossing in the run", s.start_domain)?,
        }
        write!(
            f,
            "final domain {}; max world L drift {:.2e}; tracking: position {:.2e}, spin rate {:.2e} (relative)",
            s.final_domain, s.max_lw_drift, s.max_track_position, s.max_track_spin
        )?;
        if self.run.joint_rows.is_empty() {
            writeln!(f)
        } else {
            writeln!(f, ", link angles {:.2e} rad", s.max_track_angle)
        }
    }
}

/// Default number of rows of a rapier run's trajectory table.
pub const RAPIER_DEFAULT_ROWS: usize = 2000;

/// How a rapier run ([`full_body`], [`super::compare::compare_body`], [`super::dt_study::dt_study()`]) is made. [`Default`]: the
/// body file's ε, the whole horizon K/ε, [`RAPIER_DEFAULT_ROWS`] rows, the rapier model's
/// defaults; the `with_*` setters check their value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RapierRun {
    /// ε (none: the body file's).
    pub eps: Option<f64>,
    /// End time (none: K/ε).
    pub t_end: Option<f64>,
    /// Rows of the trajectory table.
    pub rows: usize,
    /// The rapier model's settings.
    pub full: RapierOptions,
}

impl Default for RapierRun {
    fn default() -> Self {
        RapierRun {
            eps: None,
            t_end: None,
            rows: RAPIER_DEFAULT_ROWS,
            full: RapierOptions::default(),
        }
    }
}

impl RapierRun {
    /// ε, in (0, 1).
    pub fn with_eps(mut self, eps: f64) -> Result<Self, ExperimentError> {
        self.eps = Some(crate::setting::epsilon("eps", eps)?);
        Ok(self)
    }

    /// The end time (finite, positive).
    pub fn with_t_end(mut self, t_end: f64) -> Result<Self, ExperimentError> {
        self.t_end = Some(crate::setting::positive("t_end", t_end)?);
        Ok(self)
    }

    /// Rows of the trajectory table, in [1, [`crate::reduced::MAX_ROWS`]].
    pub fn with_rows(mut self, rows: usize) -> Result<Self, ExperimentError> {
        self.rows = crate::setting::count("rows", rows, 1, crate::reduced::MAX_ROWS)?;
        Ok(self)
    }

    /// The rapier model's settings (checked by [`RapierOptions`]'s own setters).
    pub fn with_full(mut self, full: RapierOptions) -> Self {
        self.full = full;
        self
    }

    /// ε for `body`: the one set, or the body file's.
    pub fn eps_for(&self, body: &Body) -> f64 {
        body.epsilon_or(self.eps)
    }
}
