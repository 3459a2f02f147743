//! The rapier model at dt, dt/2, dt/4: the world angular momentum drift, and the observed
//! order and Richardson value of the energy, the action and G at the end.

use super::rapier_run::full_run;
use super::richardson::{extrapolate, observed_order, Orders};
use super::RapierRun;
use crate::body::Body;
use crate::output::{OutputError, Provenance};
use crate::rapier::RapierError;
use crate::tables::DtStudyRow;
use crate::Error;
use std::path::{Path, PathBuf};

/// Runs the rapier model at dt, dt/2, dt/4 (`run.full.dt`) over `run.t_end` (default K/ε) and reports, for the world angular
/// momentum drift, the kinetic energy, the action and G at t_end, the observed order and the
/// Richardson-extrapolated value.
pub fn dt_study(body: &Body, run: &RapierRun) -> Result<Vec<DtStudyRow>, Error> {
    dt_study_observed(body, run, &|_, _| {})
}

/// [`dt_study`] reporting the progress of its three runs together.
pub fn dt_study_observed(
    body: &Body,
    run: &RapierRun,
    progress: crate::full::StepProgress<'_>,
) -> Result<Vec<DtStudyRow>, Error> {
    let eps = run.eps_for(body);
    let t_end = run.t_end.unwrap_or(body.spec.experiment.horizon / eps);
    study(body, eps, run.full, t_end, progress)
}

/// The dt study at ε over [0, t_end].
fn study(
    body: &Body,
    eps: f64,
    opts: crate::rapier::RapierOptions,
    t_end: f64,
    progress: crate::full::StepProgress<'_>,
) -> Result<Vec<DtStudyRow>, Error> {
    let mut finals = Vec::with_capacity(3);
    // All three runs' steps announced up front, so that the progress is of the whole study.
    let total: usize = (0..3)
        .map(|k| crate::full::steps_per_sample(t_end, 1, opts.dt / f64::from(1u32 << k)))
        .sum();
    progress(0, total as u64);
    let steps_only = |k: u64, _: u64| progress(k, 0);
    for k in 0..3 {
        let o = crate::rapier::RapierOptions {
            dt: opts.dt / f64::from(1u32 << k),
            ..opts
        };
        let r = full_run(body, eps, o, Some(t_end), 1, &steps_only)?;
        // A run past its guards blew up or drifted: its end says nothing of the step's
        // convergence, so the study stops with that run's failure.
        if let Some(failure) = r.guard_failure(String::new()) {
            return Err(Error::FullGuard(failure));
        }
        let last = *r
            .run
            .rows
            .last()
            .ok_or(Error::Rapier(RapierError::NotFinite { t: t_end }))?;
        finals.push((r.run.max_lw_drift, last));
    }
    let converging = |q: &'static str, v: [f64; 3]| DtStudyRow {
        quantity: q.to_owned(),
        dt: opts.dt,
        t_end,
        at_dt: v[0],
        at_dt_2: v[1],
        at_dt_4: v[2],
        observed_order: observed_order(v),
        richardson: extrapolate(v, Orders::Observed),
    };
    let pick = |f: &dyn Fn(&crate::full::FullRow) -> f64| {
        [f(&finals[0].1), f(&finals[1].1), f(&finals[2].1)]
    };
    let d = [finals[0].0, finals[1].0, finals[2].0];
    Ok(vec![
        DtStudyRow {
            quantity: "max_world_L_drift".to_owned(),
            dt: opts.dt,
            t_end,
            at_dt: d[0],
            at_dt_2: d[1],
            at_dt_4: d[2],
            observed_order: (d[1] / d[2]).log2(),
            richardson: 0.0,
        },
        converging("kinetic_energy_at_t_end", pick(&|r| r.kinetic)),
        converging("action_at_t_end", pick(&|r| r.action)),
        converging("g1_at_t_end", pick(&|r| r.g1)),
        converging("g2_at_t_end", pick(&|r| r.g2)),
        converging("g3_at_t_end", pick(&|r| r.g3)),
    ])
}

/// Writes the rows of the dt study of `body` as `<body>_dt_study.csv` into `out`.
pub fn write_table(
    body: &str,
    rows: &[DtStudyRow],
    out: &Path,
    prov: &Provenance,
) -> Result<PathBuf, OutputError> {
    let p = out.join(format!("{body}_dt_study.csv"));
    prov.write_table(&p, rows)?;
    Ok(p)
}
