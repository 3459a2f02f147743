//! The rapier and the reduced model from the same state, compared sample by sample (and,
//! with Richardson extrapolation over dt, dt/2, dt/4, without rapier's first-order error).

use super::full::full_run;
use super::richardson::Orders;
use super::{ExperimentError, RapierRun};
use crate::body::Body;
use crate::geometry::MassModel;
use crate::output::{OutputError, Provenance};
use std::path::{Path, PathBuf};

/// One row of a full-vs-reduced comparison.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompareRow {
    /// Time.
    pub t: f64,
    /// Slow time.
    pub tau: f64,
    /// rapier G1 (principal axes).
    pub full_g1: f64,
    /// rapier G2.
    pub full_g2: f64,
    /// rapier G3.
    pub full_g3: f64,
    /// reduced G1.
    pub reduced_g1: f64,
    /// reduced G2.
    pub reduced_g2: f64,
    /// reduced G3.
    pub reduced_g3: f64,
    /// |G_full − G_reduced|/|G|.
    pub diff: f64,
    /// rapier domain.
    pub full_domain: u8,
    /// reduced domain.
    pub reduced_domain: u8,
    /// Richardson-extrapolated rapier G1 from dt, dt/2, dt/4 (with `--richardson`).
    pub richardson_g1: Option<f64>,
    /// Richardson G2.
    pub richardson_g2: Option<f64>,
    /// Richardson G3.
    pub richardson_g3: Option<f64>,
    /// |G_richardson − G_reduced|/|G|.
    pub richardson_diff: Option<f64>,
}

/// Summary of a comparison.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompareSummary {
    /// Body name.
    pub body: String,
    /// ε.
    pub epsilon: f64,
    /// rapier dt.
    pub dt: f64,
    /// End time.
    pub t_end: f64,
    /// Predicted τ*.
    pub tau_star_predicted: Option<f64>,
    /// rapier: τ of the first transition.
    pub full_tau_first_crossing: Option<f64>,
    /// rapier: domain entered.
    pub full_first_into: Option<String>,
    /// reduced: τ of the first transition.
    pub reduced_tau_first_crossing: Option<f64>,
    /// reduced: domain entered.
    pub reduced_first_into: Option<String>,
    /// rapier final domain.
    pub full_final_domain: String,
    /// reduced final domain.
    pub reduced_final_domain: String,
    /// max |ΔG|/|G| over the samples before the earlier first crossing.
    pub max_diff_before_crossing: f64,
    /// max |ΔG|/|G| over all samples.
    pub max_diff: f64,
    /// rapier: max world angular momentum drift.
    pub full_max_lw_drift: f64,
    /// max |G_richardson − G_reduced|/|G| before the earlier first crossing (with
    /// `--richardson`).
    pub richardson_max_diff_before_crossing: Option<f64>,
    /// One-line verdict.
    pub verdict: String,
}

/// Runs the rapier and the reduced (DOP853 at rtol 1e-12) models from the same state for
/// `t_end` (default K/ε) and compares them sample by sample. With `richardson`, rapier also runs
/// at dt/2 and dt/4 (in parallel) and the extrapolated G is compared too; the crossings and
/// domains reported are those of the run at dt.
pub fn compare_body(
    body: &Body,
    run: &RapierRun,
    richardson: bool,
) -> Result<(Vec<CompareRow>, CompareSummary), ExperimentError> {
    compare_body_observed(body, run, richardson, &|_, _| {})
}

/// [`compare_body`] reporting the progress of its rapier runs together.
pub fn compare_body_observed(
    body: &Body,
    run: &RapierRun,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<(Vec<CompareRow>, CompareSummary), ExperimentError> {
    let eps = run.eps_for(body);
    compare(
        body, eps, run.full, run.t_end, run.rows, richardson, progress,
    )
}

/// The comparison at ε.
fn compare(
    body: &Body,
    eps: f64,
    opts: crate::rapier::RapierOptions,
    t_end: Option<f64>,
    samples: usize,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<(Vec<CompareRow>, CompareSummary), ExperimentError> {
    use crate::reduced::{run, Integrator, Liouville, RunOptions};
    let model = MassModel::new(body)?;
    let t_end = t_end.unwrap_or(model.horizon() / eps);
    let mut runs = rapier_runs(body, eps, opts, t_end, samples, richardson, progress)?;
    let rich = richardson_g(&runs);
    let full = runs.swap_remove(0);
    let liouville = Liouville::new(&model, eps)?;
    let red = run(
        &liouville,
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
    )?;
    let rows: Vec<CompareRow> = full
        .run
        .rows
        .iter()
        .zip(&red.rows)
        .enumerate()
        .map(|(i, (a, b))| {
            let d = ((a.g1 - b.g1).powi(2) + (a.g2 - b.g2).powi(2) + (a.g3 - b.g3).powi(2)).sqrt();
            let rg = rich.as_ref().map(|r| r[i]);
            CompareRow {
                richardson_g1: rg.map(|g| g[0]),
                richardson_g2: rg.map(|g| g[1]),
                richardson_g3: rg.map(|g| g[2]),
                richardson_diff: rg.map(|g| {
                    ((g[0] - b.g1).powi(2) + (g[1] - b.g2).powi(2) + (g[2] - b.g3).powi(2)).sqrt()
                        / b.g_norm
                }),
                t: b.t,
                tau: b.tau,
                full_g1: a.g1,
                full_g2: a.g2,
                full_g3: a.g3,
                reduced_g1: b.g1,
                reduced_g2: b.g2,
                reduced_g3: b.g3,
                diff: d / b.g_norm,
                full_domain: a.domain,
                reduced_domain: b.domain,
            }
        })
        .collect();
    let (ff, rf) = (full.run.transitions.first(), red.first_crossing());
    let t_cross = [ff.map(|x| x.t), rf.map(|x| x.t)]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
    let max_before = rows
        .iter()
        .filter(|r| r.t < t_cross)
        .map(|r| r.diff)
        .fold(0.0, f64::max);
    let max_diff = rows.iter().map(|r| r.diff).fold(0.0, f64::max);
    let rich_before = rich.as_ref().map(|_| {
        rows.iter()
            .filter(|r| r.t < t_cross)
            .filter_map(|r| r.richardson_diff)
            .fold(0.0, f64::max)
    });
    let same_first = ff.map(|x| x.to) == rf.map(|x| x.to);
    let same_final = full.run.end_domain == red.end_domain;
    let verdict = format!(
        "{}: first crossing {} ({} / {}), final domain {} ({} / {}), max |ΔG|/|G| before the crossing {:.2e}{}, world drift {:.2e}",
        if same_first && same_final { "SAME OUTCOME" } else { "DIFFERENT OUTCOME" },
        if same_first { "same" } else { "differs" },
        ff.map_or("none".to_owned(), |x| format!("τ = {:.6} → {}", x.tau, x.to)),
        rf.map_or("none".to_owned(), |x| format!("τ = {:.6} → {}", x.tau, x.to)),
        if same_final { "same" } else { "differs" },
        full.run.end_domain,
        red.end_domain,
        max_before,
        rich_before.map_or(String::new(), |r| format!(" (Richardson from dt, dt/2, dt/4: {r:.2e})")),
        full.summary.max_lw_drift
    );
    let summary = CompareSummary {
        body: body.name.clone(),
        epsilon: eps,
        dt: full.summary.dt,
        t_end,
        tau_star_predicted: full.summary.tau_star_predicted,
        full_tau_first_crossing: ff.map(|x| x.tau),
        full_first_into: ff.map(|x| x.to.to_string()),
        reduced_tau_first_crossing: rf.map(|x| x.tau),
        reduced_first_into: rf.map(|x| x.to.to_string()),
        full_final_domain: full.run.end_domain.to_string(),
        reduced_final_domain: red.end_domain.to_string(),
        max_diff_before_crossing: max_before,
        max_diff,
        full_max_lw_drift: full.summary.max_lw_drift,
        richardson_max_diff_before_crossing: rich_before,
        verdict,
    };
    Ok((rows, summary))
}

/// rapier at dt (shortened to a whole number of steps per sample) and, with `richardson`, at
/// dt/2 and dt/4 too, in parallel.
pub(super) fn rapier_runs(
    body: &Body,
    eps: f64,
    opts: crate::rapier::RapierOptions,
    t_end: f64,
    samples: usize,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<Vec<super::full::FullBodyRun>, ExperimentError> {
    // The step actually used, so that the finer runs take exactly 2 and 4 times its steps.
    let every = crate::full::steps_per_sample(t_end, samples, opts.dt);
    let dt_used = t_end / (every * samples.max(1)) as f64;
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
            .map(|h| h.join().unwrap_or(Err(ExperimentError::RunPanicked)))
            .collect::<Result<Vec<_>, ExperimentError>>()
    })
}

/// The Richardson-extrapolated G of three runs at dt, dt/2, dt/4 (none unless three), for a
/// first-order error G(h) = G* + a h + b h² + ….
pub(super) fn richardson_g(runs: &[super::full::FullBodyRun]) -> Option<Vec<[f64; 3]>> {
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

/// Writes `<body>_compare.csv` (the rows) and `<body>_compare_summary.csv` into `out`.
pub fn write_tables(
    rows: &[CompareRow],
    summary: &CompareSummary,
    out: &Path,
    prov: &Provenance,
) -> Result<[PathBuf; 2], OutputError> {
    let p1 = out.join(format!("{}_compare.csv", summary.body));
    let p2 = out.join(format!("{}_compare_summary.csv", summary.body));
    prov.write_table(&p1, rows)?;
    prov.write_table(&p2, std::slice::from_ref(summary))?;
    Ok([p1, p2])
}

/// The unit of every column of this module's tables.
mod columns {
    use super::{CompareRow, CompareSummary};
    use crate::output::units::*;

    impl crate::output::Row for CompareRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("t", TIME),
            ("tau", SLOW_TIME),
            ("full_g1", ANGULAR_MOMENTUM),
            ("full_g2", ANGULAR_MOMENTUM),
            ("full_g3", ANGULAR_MOMENTUM),
            ("reduced_g1", ANGULAR_MOMENTUM),
            ("reduced_g2", ANGULAR_MOMENTUM),
            ("reduced_g3", ANGULAR_MOMENTUM),
            ("diff", RELATIVE),
            ("full_domain", LABEL),
            ("reduced_domain", LABEL),
            ("richardson_g1", ANGULAR_MOMENTUM),
            ("richardson_g2", ANGULAR_MOMENTUM),
            ("richardson_g3", ANGULAR_MOMENTUM),
            ("richardson_diff", RELATIVE),
        ];
    }

    impl crate::output::Row for CompareSummary {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("dt", TIME),
            ("t_end", TIME),
            ("tau_star_predicted", SLOW_TIME),
            ("full_tau_first_crossing", SLOW_TIME),
            ("full_first_into", LABEL),
            ("reduced_tau_first_crossing", SLOW_TIME),
            ("reduced_first_into", LABEL),
            ("full_final_domain", LABEL),
            ("reduced_final_domain", LABEL),
            ("max_diff_before_crossing", RELATIVE),
            ("max_diff", RELATIVE),
            ("full_max_lw_drift", RELATIVE),
            ("richardson_max_diff_before_crossing", RELATIVE),
            ("verdict", LABEL),
        ];
    }
}
