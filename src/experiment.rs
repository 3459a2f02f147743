//! Runs assembled from the stages: today the adiabatic prediction of `overturn predict`.

use crate::body::{Body, InitialPoint};
use crate::error::Error;
use crate::geometry::MassModel;
use crate::rigid::{Deprit, Domain};
use crate::theory::adiabatic::{predict, slow_table, Prediction, SlowRow};
use nalgebra::Vector3;

/// Rows of the slow-parameter table written by `predict` (τ ∈ [0, K] in this many intervals).
pub const SLOW_TABLE_INTERVALS: usize = 200;

/// The initial G at τ = 0 in principal axes, from the body's experiment section.
pub fn initial_g(body: &Body) -> Vector3<f64> {
    let ex = &body.spec.experiment;
    match ex.initial {
        InitialPoint::Deprit { l, big_l } => Deprit { l, big_l }.to_components(ex.g_norm),
        // Validated: a finite, non-zero direction.
        InitialPoint::Unit { unit } => {
            crate::body::unit_vector(&unit).unwrap_or_else(Vector3::z) * ex.g_norm
        }
    }
}

/// One-row summary of a prediction (empty fields where there is no crossing or no formula).
#[derive(Debug, Clone, serde::Serialize)]
pub struct PredictSummary {
    /// Body name.
    pub body: String,
    /// ε.
    pub epsilon: f64,
    /// |G|.
    pub g_norm: f64,
    /// Horizon K.
    pub horizon: f64,
    /// Initial l.
    pub l0: f64,
    /// Initial L.
    #[serde(rename = "L0")]
    pub big_l0: f64,
    /// Start domain.
    pub start_domain: String,
    /// Initial action I₀.
    pub i0: f64,
    /// S(0).
    pub s0: f64,
    /// τ*.
    pub tau_star: Option<f64>,
    /// Θ*.
    pub theta_star: Option<f64>,
    /// ρ*.
    pub rho_star: Option<f64>,
    /// 2ρ*/Θ*.
    pub two_rho_over_theta: Option<f64>,
    /// "I" or "II".
    pub case: Option<&'static str>,
    /// k (0 in Case I).
    pub k: Option<u32>,
    /// Probability of capture into D2.
    pub p_into_d2: Option<f64>,
    /// Probability of capture into D3.
    pub p_into_d3: Option<f64>,
}

/// A prediction with its tables.
#[derive(Debug, Clone)]
pub struct PredictRun {
    /// The prediction.
    pub prediction: Prediction,
    /// Its one-row summary.
    pub summary: PredictSummary,
    /// The slow parameters over [0, K].
    pub slow: Vec<SlowRow>,
}

/// Builds the mass geometry of `body`, predicts the crossing from its initial point and
/// tabulates the slow parameters.
pub fn predict_body(body: &Body) -> Result<PredictRun, Error> {
    let model = MassModel::new(body)?;
    let g0 = initial_g(body);
    let prediction = predict(&model, &g0)?;
    let slow = slow_table(&model, g0.norm(), SLOW_TABLE_INTERVALS)?;
    let d = Deprit::from_components(&g0);
    let c = prediction.crossing;
    let cap = c.and_then(|c| c.capture);
    let summary = PredictSummary {
        body: body.name.clone(),
        epsilon: body.spec.experiment.epsilon,
        g_norm: prediction.g_norm,
        horizon: prediction.horizon,
        l0: d.l,
        big_l0: d.big_l,
        start_domain: prediction.start.to_string(),
        i0: prediction.i0,
        s0: prediction.s0,
        tau_star: c.map(|c| c.tau_star),
        theta_star: c.map(|c| c.theta),
        rho_star: c.map(|c| c.rho),
        two_rho_over_theta: c.map(|c| 2.0 * c.rho / c.theta),
        case: cap.map(|p| p.case.label()),
        k: cap.map(|p| p.case.k()),
        p_into_d2: cap.map(|p| p.into_d2),
        p_into_d3: cap.map(|p| p.into_d3),
    };
    Ok(PredictRun {
        prediction,
        summary,
        slow,
    })
}

/// Default number of output samples of a reduced run over [0, K].
pub const REDUCED_DEFAULT_SAMPLES: usize = 2000;

/// The summary of one reduced-model run, against the prediction.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ReducedSummary {
    /// Body name.
    pub body: String,
    /// ε used.
    pub epsilon: f64,
    /// "dop853" or "fixed".
    pub integrator: &'static str,
    /// Step (fixed) or relative tolerance (dop853).
    pub step_or_rtol: f64,
    /// Start domain.
    pub start_domain: String,
    /// Initial action.
    pub i0: f64,
    /// Predicted τ*.
    pub tau_star_predicted: Option<f64>,
    /// Measured τ of the first transition.
    pub tau_first_crossing: Option<f64>,
    /// Domain entered at the first transition.
    pub first_crossing_into: Option<String>,
    /// Number of transitions over the run.
    pub transitions: usize,
    /// Domain at the end of the run.
    pub final_domain: String,
    /// τ at the end of the run.
    pub tau_final: f64,
    /// Action at the end, in the final domain.
    pub action_final: f64,
    /// max ||G| − |G0||/|G0|.
    pub max_g_drift: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Wall time of the integration in seconds.
    pub wall_seconds: f64,
}

/// A reduced run with its prediction and summary.
#[derive(Debug, Clone)]
pub struct ReducedRun {
    /// The integration.
    pub run: crate::reduced::Run,
    /// The adiabatic prediction for the same start (at the body's geometry).
    pub prediction: Prediction,
    /// Summary row.
    pub summary: ReducedSummary,
}

/// Integrates the reduced model of `body` at ε from its initial point to τ = K.
pub fn reduced_body(
    body: &Body,
    eps: f64,
    integrator: crate::reduced::Integrator,
    samples: usize,
) -> Result<ReducedRun, Error> {
    use crate::reduced::{run, Integrator, Liouville, RunOptions};
    let model = MassModel::new(body)?;
    let g0 = initial_g(body);
    let prediction = predict(&model, &g0)?;
    let liouville = Liouville::new(&model, eps)?;
    let t_end = model.horizon() / eps;
    let opts = RunOptions {
        t_end,
        samples: (samples > 0).then_some(samples),
        stop_at_first_crossing: false,
        integrator,
    };
    let clock = std::time::Instant::now();
    let r = run(&liouville, &g0, &opts)?;
    let wall_seconds = clock.elapsed().as_secs_f64();
    let (name, step_or_rtol) = match integrator {
        Integrator::Dop853 { rtol, .. } => ("dop853", rtol),
        Integrator::Fixed { dt, .. } => ("fixed", dt),
    };
    let fr = liouville.frozen(eps * r.t_final);
    let first = r.first_crossing();
    let summary = ReducedSummary {
        body: body.name.clone(),
        epsilon: eps,
        integrator: name,
        step_or_rtol,
        start_domain: r.start.to_string(),
        i0: prediction.i0,
        tau_star_predicted: prediction.crossing.map(|c| c.tau_star),
        tau_first_crossing: first.map(|t| t.tau),
        first_crossing_into: first.map(|t| t.to.to_string()),
        transitions: r.transitions.len(),
        final_domain: r.end_domain.to_string(),
        tau_final: eps * r.t_final,
        action_final: crate::theory::action_at(&fr.moments, &Vector3::from(r.g_final)),
        max_g_drift: r.max_g_drift,
        steps: r.steps,
        wall_seconds,
    };
    Ok(ReducedRun {
        run: r,
        prediction,
        summary,
    })
}

/// Ensembles that cannot be run as asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExperimentError {
    /// A start of the disc lies beyond the poles L = ±|G|.
    #[error("start {index} of the disc has |L| = {big_l} ≥ |G| = {g_norm}: the disc radius is too large")]
    DiscOutsideSphere {
        /// Sample index.
        index: u64,
        /// Its L.
        big_l: f64,
        /// |G|.
        g_norm: f64,
    },
    /// A start of the disc lies in another domain than its centre M.
    #[error("start {index} of the disc, (l, L) = ({l}, {big_l}), lies in {domain}, not in {start} with M: the disc must lie inside the start domain (reduce the radius)")]
    DiscLeavesDomain {
        /// Sample index.
        index: u64,
        /// Its l.
        l: f64,
        /// Its L.
        big_l: f64,
        /// Its domain.
        domain: Domain,
        /// The domain of M.
        start: Domain,
    },
    /// The centre of the disc has no predicted crossing in [0, K].
    #[error("the body's initial point has no predicted separatrix crossing in [0, K]: no capture statistics (move the initial point or lengthen the horizon)")]
    NoPredictedCrossing,
    /// The paper gives no capture probabilities for this start.
    #[error("the paper gives capture probabilities for starts in D1 or D4 with Θ* > 0; this start is in {start}")]
    NoCaptureFormula {
        /// The start domain.
        start: Domain,
    },
    /// A start of the disc lies on a separatrix.
    #[error("start {index} of the disc lies on a separatrix")]
    DiscOnSeparatrix {
        /// Sample index.
        index: u64,
    },
    /// Two ensembles compared sample by sample do not share their starts.
    #[error("the two ensembles do not have the same starts (same seed, disc and N needed)")]
    NotPaired,
    /// Every sample of an ensemble was stopped by a guard.
    #[error("all {n} samples failed; the first: {first}")]
    AllSamplesFailed {
        /// Samples.
        n: usize,
        /// The first reason.
        first: String,
    },
    /// The samples of an interrupted run do not fit the ensemble asked for.
    #[error("cannot resume: {0}")]
    BadResume(String),
    /// No samples asked.
    #[error("an ensemble needs at least one sample")]
    NoSamples,
    /// Fewer than two starts crossed: no statistics.
    #[error("only {crossed} of {n} starts crossed a separatrix in [0, K]: no statistics")]
    TooFewCrossings {
        /// Starts that crossed.
        crossed: usize,
        /// Starts run.
        n: usize,
    },
}

impl ExperimentError {
    /// A stable identifier, e.g. `experiment.disc_leaves_domain`.
    pub fn kind(&self) -> &'static str {
        match self {
            ExperimentError::DiscOutsideSphere { .. } => "experiment.disc_outside_sphere",
            ExperimentError::DiscLeavesDomain { .. } => "experiment.disc_leaves_domain",
            ExperimentError::NoPredictedCrossing => "experiment.no_predicted_crossing",
            ExperimentError::NoCaptureFormula { .. } => "experiment.no_capture_formula",
            ExperimentError::DiscOnSeparatrix { .. } => "experiment.disc_on_separatrix",
            ExperimentError::NotPaired => "experiment.not_paired",
            ExperimentError::AllSamplesFailed { .. } => "experiment.all_samples_failed",
            ExperimentError::BadResume(_) => "experiment.bad_resume",
            ExperimentError::NoSamples => "experiment.no_samples",
            ExperimentError::TooFewCrossings { .. } => "experiment.too_few_crossings",
        }
    }
}

/// One start of an overturn-time ensemble.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OverturnSample {
    /// ε of the run.
    pub epsilon: f64,
    /// Sample index.
    pub index: u64,
    /// Initial l.
    pub l0: f64,
    /// Initial L.
    #[serde(rename = "L0")]
    pub big_l0: f64,
    /// Predicted τ* for this start.
    pub tau_star: f64,
    /// Measured τ of the first transition.
    pub tau_measured: f64,
    /// Domain entered.
    pub into: Domain,
}

/// Summary of an overturn-time ensemble.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OverturnStats {
    /// ε.
    pub epsilon: f64,
    /// Samples that crossed (and had a predicted crossing).
    pub n: usize,
    /// Mean of τ_measured − τ*.
    pub mean_offset: f64,
    /// Standard deviation of τ_measured − τ*.
    pub sd_offset: f64,
    /// Standard error of the mean.
    pub se_offset: f64,
}

/// Integrates `n` starts uniform in the disc of radius `delta` around the body's initial point
/// (in the (l, L) plane, seeded by (seed, index)) until their first transition, and compares
/// the measured τ with each start's predicted τ*. Starts without a predicted or measured
/// crossing in [0, K] are left out (and counted by the caller from `n`).
pub fn overturn_times(
    body: &Body,
    eps: f64,
    n: usize,
    delta: f64,
    seed: u64,
    integrator: crate::reduced::Integrator,
) -> Result<(Vec<OverturnSample>, OverturnStats), Error> {
    use crate::reduced::{run, Liouville, RunOptions};
    let model = MassModel::new(body)?;
    let liouville = Liouville::new(&model, eps)?;
    let g_norm = body.spec.experiment.g_norm;
    let g_m = initial_g(body);
    let m = Deprit::from_components(&g_m);
    let start = predict(&model, &g_m)?.start;
    let opts = RunOptions {
        t_end: model.horizon() / eps,
        samples: None,
        stop_at_first_crossing: true,
        integrator,
    };
    let mut out = Vec::with_capacity(n);
    for index in 0..n as u64 {
        let (l0, big_l0) = crate::rng::in_disc(seed, index, m.l, m.big_l, delta);
        if big_l0.abs() >= g_norm {
            return Err(Error::Experiment(ExperimentError::DiscOutsideSphere {
                index,
                big_l: big_l0,
                g_norm,
            }));
        }
        let g0 = Deprit {
            l: l0,
            big_l: big_l0,
        }
        .to_components(g_norm);
        let pred = predict(&model, &g0)?;
        if pred.start != start {
            return Err(Error::Experiment(ExperimentError::DiscLeavesDomain {
                index,
                l: l0,
                big_l: big_l0,
                domain: pred.start,
                start,
            }));
        }
        let Some(c) = pred.crossing else {
            continue;
        };
        let r = run(&liouville, &g0, &opts)?;
        if let Some(tr) = r.first_crossing() {
            out.push(OverturnSample {
                epsilon: eps,
                index,
                l0,
                big_l0,
                tau_star: c.tau_star,
                tau_measured: tr.tau,
                into: tr.to,
            });
        }
    }
    if out.len() < 2 {
        return Err(Error::Experiment(ExperimentError::TooFewCrossings {
            crossed: out.len(),
            n,
        }));
    }
    let k = out.len() as f64;
    let mean = out.iter().map(|s| s.tau_measured - s.tau_star).sum::<f64>() / k;
    let var = out
        .iter()
        .map(|s| (s.tau_measured - s.tau_star - mean).powi(2))
        .sum::<f64>()
        / (k - 1.0);
    let stats = OverturnStats {
        epsilon: eps,
        n: out.len(),
        mean_offset: mean,
        sd_offset: var.sqrt(),
        se_offset: (var / k).sqrt(),
    };
    Ok((out, stats))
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
    /// Steps.
    pub steps: usize,
    /// Wall time in seconds.
    pub wall_seconds: f64,
    /// Of which inside rapier's step.
    pub rapier_seconds: f64,
}

/// A rapier run with its summary.
#[derive(Debug, Clone)]
pub struct FullBodyRun {
    /// The run.
    pub run: crate::full::FullRun,
    /// Its summary.
    pub summary: FullSummary,
}

/// Runs the rapier model of `body` at ε from its initial point for `t_end` (default K/ε).
pub fn full_body(
    body: &Body,
    eps: f64,
    opts: crate::full::FullOptions,
    t_end: Option<f64>,
    samples: usize,
) -> Result<FullBodyRun, Error> {
    full_body_observed(body, eps, opts, t_end, samples, &|_, _| {})
}

/// [`full_body`] reporting its progress (see [`crate::full::StepProgress`]).
pub fn full_body_observed(
    body: &Body,
    eps: f64,
    opts: crate::full::FullOptions,
    t_end: Option<f64>,
    samples: usize,
    progress: crate::full::StepProgress<'_>,
) -> Result<FullBodyRun, Error> {
    let model = MassModel::new(body)?;
    let g0 = initial_g(body);
    let prediction = predict(&model, &g0)?;
    let t_end = t_end.unwrap_or(model.horizon() / eps);
    let clock = std::time::Instant::now();
    let full = crate::full::FullModel::new(body, eps, &g0, opts)?;
    let run = full.run_observed(t_end, samples, progress)?;
    let first = run.transitions.first();
    let summary = FullSummary {
        body: body.name.clone(),
        epsilon: eps,
        dt: run.dt_used,
        substeps: opts.substeps,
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
        steps: run.steps,
        wall_seconds: clock.elapsed().as_secs_f64(),
        rapier_seconds: run.rapier_seconds,
    };
    Ok(FullBodyRun { run, summary })
}

/// One row of a full-vs-reduced comparison.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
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
#[derive(Debug, Clone, serde::Serialize)]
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
    eps: f64,
    opts: crate::full::FullOptions,
    t_end: Option<f64>,
    samples: usize,
    richardson: bool,
) -> Result<(Vec<CompareRow>, CompareSummary), Error> {
    compare_body_observed(body, eps, opts, t_end, samples, richardson, &|_, _| {})
}

/// [`compare_body`] reporting the progress of its rapier runs together.
pub fn compare_body_observed(
    body: &Body,
    eps: f64,
    opts: crate::full::FullOptions,
    t_end: Option<f64>,
    samples: usize,
    richardson: bool,
    progress: crate::full::StepProgress<'_>,
) -> Result<(Vec<CompareRow>, CompareSummary), Error> {
    use crate::reduced::{run, Integrator, Liouville, RunOptions};
    let model = MassModel::new(body)?;
    let t_end = t_end.unwrap_or(model.horizon() / eps);
    // The step actually used, so that the finer runs take exactly 2 and 4 times its steps.
    let every = crate::full::steps_per_sample(t_end, samples, opts.dt);
    let dt_used = t_end / (every * samples.max(1)) as f64;
    let levels: &[f64] = if richardson { &[1.0, 2.0, 4.0] } else { &[1.0] };
    let mut runs = std::thread::scope(|scope| {
        let handles: Vec<_> = levels
            .iter()
            .map(|k| {
                let o = crate::full::FullOptions {
                    dt: dt_used / k,
                    ..opts
                };
                scope
                    .spawn(move || full_body_observed(body, eps, o, Some(t_end), samples, progress))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or(Err(Error::Full(crate::full::FullError::Incompatible(
                        "a rapier run panicked",
                    ))))
            })
            .collect::<Result<Vec<_>, Error>>()
    })?;
    // Richardson for a first-order error G(h) = G* + a h + b h² + …: (8 G(h/4) − 6 G(h/2) + G(h))/3.
    let rich: Option<Vec<[f64; 3]>> = (runs.len() == 3).then(|| {
        (0..runs[0].run.rows.len())
            .map(|i| {
                let (a, b, c) = (
                    &runs[0].run.rows[i],
                    &runs[1].run.rows[i],
                    &runs[2].run.rows[i],
                );
                let r = |x: f64, y: f64, z: f64| (8.0 * z - 6.0 * y + x) / 3.0;
                [
                    r(a.g1, b.g1, c.g1),
                    r(a.g2, b.g2, c.g2),
                    r(a.g3, b.g3, c.g3),
                ]
            })
            .collect()
    });
    let full = runs.swap_remove(0);
    let liouville = Liouville::new(&model, eps)?;
    let red = run(
        &liouville,
        &initial_g(body),
        &RunOptions {
            t_end,
            samples: Some(samples),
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

/// One quantity of a dt study.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DtStudyRow {
    /// The quantity.
    pub quantity: &'static str,
    /// The base step dt (the columns are at dt, dt/2, dt/4).
    pub dt: f64,
    /// The runs' end time.
    pub t_end: f64,
    /// At dt.
    pub at_dt: f64,
    /// At dt/2.
    pub at_dt_2: f64,
    /// At dt/4.
    pub at_dt_4: f64,
    /// Observed order p = log₂((q₁ − q₂)/(q₂ − q₃)) for a converging value, or log₂(q₂/q₃)
    /// for a drift (which tends to 0).
    pub observed_order: f64,
    /// Richardson-extrapolated value q₃ + (q₃ − q₂)/(2ᵖ − 1) (0 for a drift, by definition).
    pub richardson: f64,
}

/// Runs the rapier model at dt, dt/2, dt/4 for `t_end` and reports, for the world angular
/// momentum drift, the kinetic energy, the action and G at t_end, the observed order and the
/// Richardson-extrapolated value.
pub fn dt_study(
    body: &Body,
    eps: f64,
    opts: crate::full::FullOptions,
    t_end: f64,
) -> Result<Vec<DtStudyRow>, Error> {
    dt_study_observed(body, eps, opts, t_end, &|_, _| {})
}

/// [`dt_study`] reporting the progress of its three runs together.
pub fn dt_study_observed(
    body: &Body,
    eps: f64,
    opts: crate::full::FullOptions,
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
        let o = crate::full::FullOptions {
            dt: opts.dt / f64::from(1u32 << k),
            ..opts
        };
        let r = full_body_observed(body, eps, o, Some(t_end), 1, &steps_only)?;
        let last = *r
            .run
            .rows
            .last()
            .ok_or(Error::Full(crate::full::FullError::NotFinite { t: t_end }))?;
        finals.push((r.run.max_lw_drift, last));
    }
    let converging = |q: &'static str, v: [f64; 3]| {
        let p = ((v[0] - v[1]) / (v[1] - v[2])).abs().log2();
        let rich = v[2] + (v[2] - v[1]) / (2f64.powf(p) - 1.0);
        DtStudyRow {
            quantity: q,
            dt: opts.dt,
            t_end,
            at_dt: v[0],
            at_dt_2: v[1],
            at_dt_4: v[2],
            observed_order: p,
            richardson: rich,
        }
    };
    let pick = |f: &dyn Fn(&crate::full::FullRow) -> f64| {
        [f(&finals[0].1), f(&finals[1].1), f(&finals[2].1)]
    };
    let d = [finals[0].0, finals[1].0, finals[2].0];
    Ok(vec![
        DtStudyRow {
            quantity: "max_world_L_drift",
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

/// The unit of every column of this module's tables.
mod columns {
    use super::*;
    use crate::output::units::*;

    impl crate::output::Row for PredictSummary {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("g_norm", ANGULAR_MOMENTUM),
            ("horizon", SLOW_TIME),
            ("l0", ANGLE),
            ("L0", ANGULAR_MOMENTUM),
            ("start_domain", LABEL),
            ("i0", ANGULAR_MOMENTUM),
            ("s0", ANGULAR_MOMENTUM),
            ("tau_star", SLOW_TIME),
            ("theta_star", THETA_RHO),
            ("rho_star", THETA_RHO),
            ("two_rho_over_theta", DIMENSIONLESS),
            ("case", LABEL),
            ("k", COUNT),
            ("p_into_d2", PROBABILITY),
            ("p_into_d3", PROBABILITY),
        ];
    }

    impl crate::output::Row for ReducedSummary {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("integrator", LABEL),
            ("step_or_rtol", STEP_OR_TOLERANCE),
            ("start_domain", LABEL),
            ("i0", ANGULAR_MOMENTUM),
            ("tau_star_predicted", SLOW_TIME),
            ("tau_first_crossing", SLOW_TIME),
            ("first_crossing_into", LABEL),
            ("transitions", COUNT),
            ("final_domain", LABEL),
            ("tau_final", SLOW_TIME),
            ("action_final", ANGULAR_MOMENTUM),
            ("max_g_drift", RELATIVE),
            ("steps", COUNT),
            ("wall_seconds", WALL_CLOCK),
        ];
    }

    impl crate::output::Row for OverturnSample {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("epsilon", DIMENSIONLESS),
            ("index", COUNT),
            ("l0", ANGLE),
            ("L0", ANGULAR_MOMENTUM),
            ("tau_star", SLOW_TIME),
            ("tau_measured", SLOW_TIME),
            ("into", LABEL),
        ];
    }

    impl crate::output::Row for OverturnStats {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("epsilon", DIMENSIONLESS),
            ("n", COUNT),
            ("mean_offset", SLOW_TIME),
            ("sd_offset", SLOW_TIME),
            ("se_offset", SLOW_TIME),
        ];
    }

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
            ("steps", COUNT),
            ("wall_seconds", WALL_CLOCK),
            ("rapier_seconds", WALL_CLOCK),
        ];
    }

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

    impl crate::output::Row for DtStudyRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("quantity", LABEL),
            ("dt", TIME),
            ("t_end", TIME),
            ("at_dt", OF_THE_QUANTITY),
            ("at_dt_2", OF_THE_QUANTITY),
            ("at_dt_4", OF_THE_QUANTITY),
            ("observed_order", DIMENSIONLESS),
            ("richardson", OF_THE_QUANTITY),
        ];
    }
}
