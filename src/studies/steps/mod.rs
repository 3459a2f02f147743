//! The step the batched engine's capture statistics need (`overturn step-study`): for each body
//! and ε, the reference ensemble (the reduced model by DOP853 at rtol 1e-12, one trajectory at a
//! time) and the batched RK4 at every step of the plan, on the same starts, compared sample by
//! sample.
//!
//! A row is one (body, ε, step): the starts whose final domain and whose first transition are
//! the reference's (with the Wilson interval of the first), the fractions ending in D2 and D3 of
//! both and their change against the reference's standard error (the replicate standard error
//! of the Sobol starts), and the error of the first crossing's time in slow time. A step
//! *passes* a cell when at least [`AGREEMENT_MIN`] of the starts keep their final domain, no
//! sample fails, and neither fraction moves by more than [`CHANGE_MAX_SE`] of its standard error;
//! [`largest_passing`] is the largest step that passes every cell: the evidence for
//! [`crate::reduced::batch::DEFAULT_DT_FRACTION`].
//!
//! Steps are given in units of the body's fastest rotation time C/|G|
//! ([`crate::reduced::rotation_time`]), as the batched engine's default is, so one plan fits
//! every body. The table is rewritten after each cell; with `resume` the cells already in it
//! (same starts, settings and steps) are kept and not run again.

use super::{CellObserver, StudyError};
use crate::body::Body;
use crate::ensemble::agreement::Pairs;
use crate::ensemble::capture::measure_streaming;
use crate::ensemble::rows::CaptureSample;
use crate::ensemble::starts::Sampling;
use crate::ensemble::stats::wilson;
use crate::ensemble::{CaptureSummary, Engine, EnsembleError, EnsembleOptions};
use crate::output::Provenance;
use crate::report::figures::steps::{StepFigure, StepSeries};
use crate::setting::SettingError;
use std::path::{Path, PathBuf};

/// The fraction of starts that must keep the reference's final domain (the criterion:
/// one start in a thousand may change).
pub const AGREEMENT_MIN: f64 = 0.999;

/// The largest change of a fraction, in units of its standard error, that a step may cause (a
/// tenth: the step's bias is then invisible beside the sampling noise of the same run).
pub const CHANGE_MAX_SE: f64 = 0.1;

/// The settings of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct StepStudyOptions {
    /// The ε of the cells.
    pub eps: Vec<f64>,
    /// The steps, in units of C/|G|, ascending.
    pub steps: Vec<f64>,
    /// Starts per cell.
    pub samples: usize,
    /// Sobol replicas.
    pub replicas: u32,
    /// Seed of the starts.
    pub seed: u64,
    /// Disc radius δ.
    pub delta: f64,
    /// DOP853's relative tolerance for the reference.
    pub rtol: f64,
    /// Keep the cells already in the table.
    pub resume: bool,
}

impl Default for StepStudyOptions {
    /// ε = 4e-3 … 1.25e-4 (factors of 2), steps 0.02 (the old default) … 0.5 (the largest the
    /// engine accepts) of C/|G|, 4096 Sobol starts in 16 replicas, seed 1, δ = 0.05, rtol 1e-12.
    fn default() -> Self {
        StepStudyOptions {
            eps: vec![4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4],
            steps: vec![0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5],
            samples: 4096,
            replicas: crate::ensemble::starts::DEFAULT_REPLICAS,
            seed: 1,
            delta: crate::ensemble::DEFAULT_DELTA,
            rtol: crate::reduced::DOP853_DEFAULT_RTOL,
            resume: false,
        }
    }
}

impl StepStudyOptions {
    /// Values out of range.
    fn check(&self) -> Result<(), EnsembleError> {
        crate::setting::epsilons("eps", &self.eps)?;
        let max = crate::reduced::MAX_DT_FRACTION;
        if self.steps.is_empty()
            || !self
                .steps
                .iter()
                .all(|s| s.is_finite() && *s > 0.0 && *s <= max)
            || self.steps.windows(2).any(|w| w[0] >= w[1])
        {
            return Err(SettingError::new(
                "steps",
                crate::text::short_list(&self.steps),
                format!("need ascending values in (0, {}]", crate::text::short(max)),
            )
            .into());
        }
        crate::setting::positive("rtol", self.rtol)?;
        crate::setting::positive("delta", self.delta)?;
        Sampling::sobol(self.replicas)?.check(self.samples)
    }

    /// The ensemble of a cell (the engine and step are set by the caller).
    fn ensemble(&self, eps: f64) -> Result<EnsembleOptions, EnsembleError> {
        Ok(EnsembleOptions::default()
            .with_samples(self.samples)?
            .with_seed(self.seed)
            .with_delta(self.delta)?
            .with_eps(eps)?
            .with_dop853(self.rtol)?
            .with_sampling(Sampling::sobol(self.replicas)?))
    }
}

/// One row: a cell (body, ε) at one step.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepRow {
    /// Body name.
    pub body: String,
    /// "I" or "II".
    pub case: String,
    /// k (0 in Case I).
    pub k: u32,
    /// ε.
    pub epsilon: f64,
    /// The step in units of C/|G|.
    pub step_fraction: f64,
    /// The step.
    pub dt: f64,
    /// Starts.
    pub samples: usize,
    /// Seed.
    pub seed: u64,
    /// Disc radius.
    pub delta: f64,
    /// Sobol replicas.
    pub replicas: u32,
    /// The reference's DOP853 tolerance.
    pub rtol: f64,
    /// Starts where both runs ended in a domain.
    pub compared: usize,
    /// Starts left out: a run failed (a guard stopped it).
    pub left_out: usize,
    /// Compared starts with the reference's final domain.
    pub same_final: usize,
    /// same_final/compared.
    pub same_final_fraction: f64,
    /// Its 95% Wilson interval, lower end.
    pub same_final_lo: f64,
    /// Its 95% Wilson interval, upper end.
    pub same_final_hi: f64,
    /// Compared starts whose first transition enters the reference's domain (or neither has
    /// one).
    pub same_first: usize,
    /// The reference's fraction ending in D2.
    pub p12_reference: f64,
    /// The batched engine's.
    pub p12_batch: f64,
    /// The reference's standard error of it (over the replicas).
    pub p12_se: f64,
    /// The reference's fraction ending in D3.
    pub p13_reference: f64,
    /// The batched engine's.
    pub p13_batch: f64,
    /// The reference's standard error of it.
    pub p13_se: f64,
    /// The larger of |Δp12|/se and |Δp13|/se (0 for a fraction whose se is 0 and which did
    /// not move, infinite if it moved).
    pub change_over_se: f64,
    /// Mean |Δτ| of the first crossings, over the starts with the same first transition.
    pub mean_abs_dtau_first: f64,
    /// The largest |Δτ| of them.
    pub max_abs_dtau_first: f64,
    /// Whether the step passes this cell ([`AGREEMENT_MIN`], [`CHANGE_MAX_SE`], no failure).
    pub passes: bool,
}

/// Runs the study on `bodies` and writes `out/step_study.csv` after each cell; returns its
/// path and rows.
pub fn measure_steps(
    bodies: &[Body],
    opts: &StepStudyOptions,
    out: &Path,
    prov: &Provenance,
    observer: &dyn CellObserver,
) -> Result<(PathBuf, Vec<StepRow>), EnsembleError> {
    opts.check()?;
    let table = super::CellTable {
        name: "step_study",
        command: "step-study",
        resume: opts.resume,
        out,
    };
    table.fill(
        bodies,
        &opts.eps,
        prov,
        observer,
        |rows: &[StepRow], body, eps| {
            let mine: Vec<StepRow> = opts
                .steps
                .iter()
                .filter_map(|&s| {
                    rows.iter()
                        .find(|r| {
                            r.body == body.name
                                && r.epsilon == eps
                                && r.step_fraction == s
                                && same_settings(r, opts)
                        })
                        .cloned()
                })
                .collect();
            (mine.len() == opts.steps.len()).then_some(mine)
        },
        |body, eps, cell| run_cell(body, eps, opts, cell, observer),
    )
}

/// The study as the command line runs it: the body files loaded (and recorded in `prov`), the
/// cells on `threads` threads (none: all cores), the table and its figure; returns the table's
/// and the figure's paths and the rows.
pub fn run(
    bodies: &[PathBuf],
    opts: &StepStudyOptions,
    threads: Option<usize>,
    out: &Path,
    prov: &mut Provenance,
    observer: &dyn CellObserver,
) -> Result<(PathBuf, PathBuf, Vec<StepRow>), StudyError> {
    let (table, rows) = super::in_process(
        bodies,
        &opts.eps,
        false,
        threads,
        out,
        prov,
        |loaded, prov| measure_steps(loaded, opts, out, prov, observer),
    )?;
    let figure = draw_step_study(&rows, out)?;
    Ok((table, figure, rows))
}

/// The largest step of the plan that passes every cell of `rows` together with every smaller
/// step of the plan (a step that passes only above one that fails is not trusted); none when
/// the smallest fails.
pub fn largest_passing(rows: &[StepRow]) -> Option<f64> {
    let mut steps: Vec<f64> = rows.iter().map(|r| r.step_fraction).collect();
    steps.sort_by(f64::total_cmp);
    steps.dedup();
    let mut best = None;
    for s in steps {
        if rows
            .iter()
            .filter(|r| r.step_fraction == s)
            .all(|r| r.passes)
        {
            best = Some(s);
        } else {
            break;
        }
    }
    best
}

/// Whether a row was made with these settings.
fn same_settings(r: &StepRow, opts: &StepStudyOptions) -> bool {
    r.samples == opts.samples
        && r.seed == opts.seed
        && r.delta == opts.delta
        && r.replicas == opts.replicas
        && r.rtol == opts.rtol
}

/// One ensemble of a cell: its samples in order and its summary.
fn ensemble(
    body: &Body,
    opts: EnsembleOptions,
    label: &str,
    observer: &dyn CellObserver,
) -> Result<(Vec<CaptureSample>, CaptureSummary), EnsembleError> {
    observer.start(label, opts.samples);
    let mut samples = Vec::with_capacity(opts.samples);
    let summary = measure_streaming(body, &opts, &[], &|k| observer.progress(k), &mut |chunk| {
        samples.extend_from_slice(chunk)
    })?;
    Ok((samples, summary))
}

/// |Δp|/se, 0 when nothing moved, infinite when a fraction without spread moved.
fn change_over(delta: f64, se: f64) -> f64 {
    if delta == 0.0 {
        0.0
    } else if se > 0.0 {
        delta.abs() / se
    } else {
        f64::INFINITY
    }
}

/// The reference and every step of one cell, and its rows.
fn run_cell(
    body: &Body,
    eps: f64,
    opts: &StepStudyOptions,
    cell: &str,
    observer: &dyn CellObserver,
) -> Result<Vec<StepRow>, EnsembleError> {
    let base = opts.ensemble(eps)?;
    let (reference, ref_summary) = ensemble(
        body,
        base.with_engine(Engine::Reduced),
        &format!("{cell}, DOP853"),
        observer,
    )?;
    let rot = crate::reduced::rotation_time_of(body)?;
    let mut rows = Vec::with_capacity(opts.steps.len());
    for &s in &opts.steps {
        let dt = s * rot;
        let (batch, summary) = ensemble(
            body,
            base.with_engine(Engine::Batch).with_batch_dt(dt)?,
            &format!("{cell}, RK4 at {s}·C/|G|"),
            observer,
        )?;
        let pairs = Pairs::new(&reference, &batch)?;
        let o = pairs.outcomes();
        let dtaus: Vec<f64> = pairs
            .compared()
            .filter(|p| p.a.first_into == p.b.first_into)
            .filter_map(|p| Some((p.a.tau_first? - p.b.tau_first?).abs()))
            .collect();
        let w = wilson(o.same_final, o.compared);
        let change = change_over(
            summary.p12_measured - ref_summary.p12_measured,
            ref_summary.p12_se,
        )
        .max(change_over(
            summary.p13_measured - ref_summary.p13_measured,
            ref_summary.p13_se,
        ));
        rows.push(StepRow {
            body: body.name.clone(),
            case: ref_summary.case.clone(),
            k: ref_summary.k,
            epsilon: eps,
            step_fraction: s,
            dt,
            samples: opts.samples,
            seed: opts.seed,
            delta: opts.delta,
            replicas: opts.replicas,
            rtol: opts.rtol,
            compared: o.compared,
            left_out: o.left_out,
            same_final: o.same_final,
            same_final_fraction: w.p,
            same_final_lo: w.lo,
            same_final_hi: w.hi,
            same_first: o.same_first,
            p12_reference: ref_summary.p12_measured,
            p12_batch: summary.p12_measured,
            p12_se: ref_summary.p12_se,
            p13_reference: ref_summary.p13_measured,
            p13_batch: summary.p13_measured,
            p13_se: ref_summary.p13_se,
            change_over_se: change,
            mean_abs_dtau_first: if dtaus.is_empty() {
                0.0
            } else {
                dtaus.iter().sum::<f64>() / dtaus.len() as f64
            },
            max_abs_dtau_first: dtaus.iter().copied().fold(0.0, f64::max),
            passes: o.left_out == 0 && w.p >= AGREEMENT_MIN && change <= CHANGE_MAX_SE,
        });
    }
    Ok(rows)
}

/// The row as the command line prints it.
impl std::fmt::Display for StepRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = self;
        write!(
            f,
            "{} (Case {}{}), ε = {:e}, step {}·C/|G| = {:.4}: same final domain {}/{} ({:.4}), P₁,₂ {:.5} → {:.5} ({:.2} se), mean |Δτ| {:.1e}{}",
            r.body,
            r.case,
            if r.k > 0 { format!(", k = {}", r.k) } else { String::new() },
            r.epsilon,
            r.step_fraction,
            r.dt,
            r.same_final,
            r.compared,
            r.same_final_fraction,
            r.p12_reference,
            r.p12_batch,
            r.change_over_se,
            r.mean_abs_dtau_first,
            if r.passes { "" } else { "  FAILS" }
        )
    }
}

/// The unit of every column.
mod columns {
    use super::StepRow;
    use crate::output::units::*;

    impl crate::output::Row for StepRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("case", LABEL),
            ("k", COUNT),
            ("epsilon", DIMENSIONLESS),
            ("step_fraction", "dimensionless (units of C/|G|)"),
            ("dt", TIME),
            ("samples", COUNT),
            ("seed", SEED),
            ("delta", DISC_RADIUS),
            ("replicas", COUNT),
            ("rtol", DIMENSIONLESS),
            ("compared", COUNT),
            ("left_out", COUNT),
            ("same_final", COUNT),
            ("same_final_fraction", PROBABILITY),
            ("same_final_lo", PROBABILITY),
            ("same_final_hi", PROBABILITY),
            ("same_first", COUNT),
            ("p12_reference", PROBABILITY),
            ("p12_batch", PROBABILITY),
            ("p12_se", PROBABILITY),
            ("p13_reference", PROBABILITY),
            ("p13_batch", PROBABILITY),
            ("p13_se", PROBABILITY),
            ("change_over_se", STANDARD_ERRORS),
            ("mean_abs_dtau_first", SLOW_TIME),
            ("max_abs_dtau_first", SLOW_TIME),
            ("passes", LABEL),
        ];
    }
}

/// Draws the figure of `overturn step-study` from its rows into `out/step_study.png` (and
/// `.svg`): per ε, in the rows' order of first appearance, the worst body at every step; the
/// engine's default step as a vertical line, the largest step passing every cell
/// ([`largest_passing`]) in the title.
pub fn draw_step_study(
    rows: &[StepRow],
    out: &Path,
) -> Result<PathBuf, crate::report::ReportError> {
    let mut eps: Vec<f64> = Vec::new();
    for r in rows {
        if !eps.contains(&r.epsilon) {
            eps.push(r.epsilon);
        }
    }
    let series = eps
        .iter()
        .map(|&e| {
            let mut steps: Vec<f64> = rows
                .iter()
                .filter(|r| r.epsilon == e)
                .map(|r| r.step_fraction)
                .collect();
            steps.sort_by(f64::total_cmp);
            steps.dedup();
            let points = steps
                .iter()
                .map(|&s| {
                    let cell = rows
                        .iter()
                        .filter(|r| r.epsilon == e && r.step_fraction == s);
                    let (changed, dtau) = cell.fold((0.0f64, 0.0f64), |(c, d), r| {
                        (
                            c.max(1.0 - r.same_final_fraction),
                            d.max(r.mean_abs_dtau_first),
                        )
                    });
                    (s, changed, dtau)
                })
                .collect();
            StepSeries {
                label: format!("ε = {e:e}"),
                points,
            }
        })
        .collect();
    let n = rows.first().map_or(1, |r| r.samples.max(1));
    let bodies = {
        let mut b: Vec<&str> = rows.iter().map(|r| r.body.as_str()).collect();
        b.sort_unstable();
        b.dedup();
        b.len()
    };
    let fig = StepFigure {
        title: format!(
            "Batched RK4 against DOP853 (rtol {:e}) on the same {n} Sobol starts, {bodies} {}, worst body per ε and step; largest step passing every cell: {}",
            rows.first().map_or(1e-12, |r| r.rtol),
            if bodies == 1 { "body" } else { "bodies" },
            largest_passing(rows).map_or("none".to_owned(), |s| format!("{s}·C/|G|"))
        ),
        series,
        criterion: 1.0 - AGREEMENT_MIN,
        floor: 0.5 / n as f64,
        default_step: Some(crate::reduced::batch::DEFAULT_DT_FRACTION),
        size: (1400, 640),
    };
    crate::report::draw::render_into(&fig, out, "step_study")
}
