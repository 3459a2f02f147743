//! One run of the full model from the body's initial point, as `full`, `compare`, the dt
//! study and the engines comparison make it: its settings ([`RapierRun`]), the run
//! ([`full_body`], or MuJoCo's with the feature) with its summary ([`FullBodyRun`]), and rapier
//! at dt, dt/2, dt/4 in parallel with their Richardson-extrapolated G.

use super::richardson::Orders;
use crate::body::Body;
use crate::mass_geometry::MassModel;
use crate::output::{OutputError, Provenance};
use crate::rapier::RapierOptions;
use crate::theory::adiabatic::predict;
use crate::Error;
use std::path::{Path, PathBuf};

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
    /// The stiffness of the links' motors (rapier, a body with links): the one asked, capped by
    /// the drive criterion ([`crate::rapier::link_stiffness`]).
    pub link_motor_stiffness: Option<f64>,
    /// max ||G| − |G(0)||/|G(0)| (guard [`crate::full::FULL_G_DRIFT_MAX`]).
    pub max_g_drift: f64,
    /// max |T − ½G·I⁻¹G|/(½G·I⁻¹G) (guard [`crate::full::FULL_KINETIC_EXCESS_MAX`]).
    pub max_kinetic_excess: f64,
    /// `ok`, or `failed`: the run went past a guard and its outcome is not a result.
    pub health: String,
    /// The first guard it went past (`world_l_drift`, `g_norm_drift`, `kinetic_excess`).
    pub failed_guard: Option<String>,
    /// That guard's quantity: its largest value over the run.
    pub failed_guard_max: Option<f64>,
    /// τ of the first observation past that guard.
    pub failed_guard_tau: Option<f64>,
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
pub fn full_body(body: &Body, run: &RapierRun) -> Result<FullBodyRun, Error> {
    full_body_observed(body, run, &|_, _| {})
}

/// [`full_body`] reporting its progress (see [`crate::full::StepProgress`]).
pub fn full_body_observed(
    body: &Body,
    run: &RapierRun,
    progress: crate::full::StepProgress<'_>,
) -> Result<FullBodyRun, Error> {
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
) -> Result<FullBodyRun, Error> {
    let model = MassModel::new(body)?;
    let g0 = body.initial_g();
    let prediction = predict(&model, &g0)?;
    let t_end = t_end.unwrap_or(model.horizon() / eps);
    let clock = std::time::Instant::now();
    let full = crate::rapier::RapierModel::new(body, eps, &g0, opts)?;
    let (substeps, k_link) = (full.substeps(), full.link_motor_stiffness());
    let run = full.run_observed(t_end, samples, progress)?;
    let mut summary = summarize(body, eps, substeps, t_end, &prediction, &run, clock);
    summary.link_motor_stiffness = (!body.spec.link.is_empty()).then_some(k_link);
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
) -> Result<FullBodyRun, Error> {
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
    let failed = run.health.violations().first().copied();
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
        link_motor_stiffness: None,
        max_g_drift: run.health.max_of(crate::full::Guard::GNorm),
        max_kinetic_excess: run.health.max_of(crate::full::Guard::Kinetic),
        health: if failed.is_some() { "failed" } else { "ok" }.to_owned(),
        failed_guard: failed.map(|v| v.guard.name().to_owned()),
        failed_guard_max: failed.map(|v| v.max),
        failed_guard_tau: failed.map(|v| v.tau),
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
            ("link_motor_stiffness", "1/T² (per unit inertia)"),
            ("max_g_drift", RELATIVE),
            ("max_kinetic_excess", RELATIVE),
            ("health", LABEL),
            ("failed_guard", LABEL),
            ("failed_guard_max", RELATIVE),
            ("failed_guard_tau", SLOW_TIME),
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
            writeln!(f)?;
        } else {
            write!(f, ", link angles {:.2e} rad", s.max_track_angle)?;
            match s.link_motor_stiffness {
                Some(k) => writeln!(f, " (link motors' stiffness {})", crate::text::short(k))?,
                None => writeln!(f)?,
            }
        }
        writeln!(f, "{}", self.run.health.line())
    }
}

impl FullBodyRun {
    /// The engine's name in messages: `rapier` or `MuJoCo`.
    pub fn engine(&self) -> &'static str {
        if self.stem == "mujoco" {
            "MuJoCo"
        } else {
            "rapier"
        }
    }

    /// The run's failure if it went past one of its guards, `report` what it printed.
    pub fn guard_failure(&self, report: String) -> Option<crate::full::GuardFailure> {
        self.run.health.failure(self.engine(), report)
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
    pub fn with_eps(mut self, eps: f64) -> Result<Self, Error> {
        self.eps = Some(crate::setting::epsilon("eps", eps)?);
        Ok(self)
    }

    /// The end time (finite, positive).
    pub fn with_t_end(mut self, t_end: f64) -> Result<Self, Error> {
        self.t_end = Some(crate::setting::positive("t_end", t_end)?);
        Ok(self)
    }

    /// Rows of the trajectory table, in [1, [`crate::reduced::MAX_ROWS`]].
    pub fn with_rows(mut self, rows: usize) -> Result<Self, Error> {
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

/// rapier at dt (shortened to a whole number of steps per sample) and, with `richardson`, at
/// dt/2 and dt/4 too, in parallel.
pub(crate) fn rapier_runs(
    body: &Body,
    eps: f64,
    opts: crate::rapier::RapierOptions,
    t_end: f64,
    samples: usize,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<Vec<FullBodyRun>, Error> {
    // The step and the end are checked before the step is shortened from them, so that a bad
    // one is named as given.
    crate::setting::positive("dt", opts.dt).map_err(crate::rapier::RapierError::from)?;
    crate::setting::positive("t_end", t_end).map_err(crate::rapier::RapierError::from)?;
    let t_max = body.spec.experiment.horizon / eps;
    if t_end > t_max * (1.0 + 1e-12) {
        return Err(
            crate::rapier::RapierError::from(crate::setting::SettingError::new(
                "t_end",
                crate::text::short(t_end),
                format!(
                    "exceeds its limit {} (the horizon K/ε)",
                    crate::text::short(t_max)
                ),
            ))
            .into(),
        );
    }
    // The step actually used, so that the finer runs take exactly 2 and 4 times its steps.
    let every = crate::full::steps_per_sample(t_end, samples, opts.dt);
    let dt_used = t_end / (every as f64 * samples.max(1) as f64);
    let levels: &[f64] = if richardson { &[1.0, 2.0, 4.0] } else { &[1.0] };
    std::thread::scope(|scope| {
        let handles: Vec<_> = levels
            .iter()
            .map(|k| {
                let o = crate::rapier::RapierOptions {
                    dt: dt_used / k,
                    ..opts
                };
                scope.spawn(move || full_run(body, eps, o, Some(t_end), samples, progress))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or(Err(Error::RunPanicked)))
            .collect::<Result<Vec<_>, Error>>()
    })
}

/// The Richardson-extrapolated G of three runs at dt, dt/2, dt/4 (none unless three), for a
/// first-order error G(h) = G* + a h + b h² + ….
pub(crate) fn richardson_g(runs: &[FullBodyRun]) -> Option<Vec<[f64; 3]>> {
    (runs.len() == 3).then(|| {
        (0..runs[0].run.rows.len())
            .map(|i| {
                let (a, b, c) = (
                    &runs[0].run.rows[i],
                    &runs[1].run.rows[i],
                    &runs[2].run.rows[i],
                );
                let r = |x: f64, y: f64, z: f64| {
                    super::richardson::extrapolate([x, y, z], Orders::FirstAndSecond)
                };
                [
                    r(a.g1, b.g1, c.g1),
                    r(a.g2, b.g2, c.g2),
                    r(a.g3, b.g3, c.g3),
                ]
            })
            .collect()
    })
}

/// The reference a full run is compared with: the reduced model by DOP853 at its default
/// tolerances from the body's initial G over [0, `t_end`], sampled at `samples` rows, every
/// crossing kept.
pub(crate) fn reduced_reference(
    body: &crate::body::Body,
    model: &crate::mass_geometry::MassModel,
    eps: f64,
    t_end: f64,
    samples: usize,
) -> Result<crate::reduced::Run, Error> {
    use crate::reduced::{Integrator, Liouville, RunOptions};
    Ok(crate::reduced::run(
        &Liouville::new(model, eps)?,
        &body.initial_g(),
        &RunOptions {
            t_end,
            rows: Some(samples),
            stop_at_first_crossing: false,
            integrator: Integrator::Dop853 {
                rtol: crate::reduced::DOP853_DEFAULT_RTOL,
                atol: crate::reduced::DOP853_DEFAULT_ATOL,
            },
        },
    )?)
}
