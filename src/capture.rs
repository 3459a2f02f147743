//! Capture statistics: Monte Carlo ensembles against the paper's probabilities P₁,₂, P₁,₃.
//!
//! An ensemble follows the paper's definition (Sect. 4.3): N initial points uniform in a disc of
//! radius δ around the body's initial point M in the (l, L) plane, each integrated to τ = K; the
//! outcome of a sample is its domain at τ = K, and every transition on the way is counted. The
//! randomness of sample i is a pure function of (seed, i) ([`crate::rng`]) and the samples are
//! collected in index order, so the results are the same whatever the number of threads.
//!
//! The prediction is the one at M: Θ*, ρ* at M's predicted τ*, and P₁,₂, P₁,₃ of Case I or II
//! (eqs. (12)–(14)). The measured fractions carry 95% Wilson score intervals, and the z-score
//! (p̂ − P)/√(P(1 − P)/N) says how many binomial standard errors separate them.

use crate::body::Body;
use crate::error::Error;
use crate::experiment::{initial_g, ExperimentError};
use crate::geometry::MassModel;
use crate::rigid::{Deprit, Domain};
use crate::theory::adiabatic::predict;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Guard on the reduced models: a sample whose |G| drifts by more than this (relative) is
/// stopped. DOP853 at rtol 1e-12 drifts by ~1e-10 over 10⁴ time units and the batched RK4 by
/// ~1e-9 over 10³ (measured), so 1e-6 means the integration went wrong.
pub const REDUCED_NORM_DRIFT_MAX: f64 = crate::batch::NORM_DRIFT_MAX;

/// Guard on the rapier model: world angular momentum drift beyond this stops the sample
/// (measured 9e-5 over 1000 time units at the default dt).
pub const FULL_LW_DRIFT_MAX: f64 = 1e-3;

/// z of a two-sided 95% interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Default disc radius δ in the (l, L) plane (as for the overturn-time ensembles).
pub const DEFAULT_DELTA: f64 = 0.05;

/// Which model integrates the samples.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// The reduced Liouville model.
    Reduced,
    /// The rapier model.
    Full,
    /// The reduced model, many trajectories in lock step with classical RK4
    /// ([`crate::batch`]).
    Batch,
}

impl std::fmt::Display for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Engine::Reduced => "reduced",
            Engine::Full => "full",
            Engine::Batch => "batch",
        })
    }
}

/// How an ensemble is run.
#[derive(Debug, Clone, Copy)]
pub struct EnsembleOptions {
    /// Number of samples N.
    pub samples: usize,
    /// Seed of the disc draws.
    pub seed: u64,
    /// Disc radius δ.
    pub delta: f64,
    /// Which model.
    pub engine: Engine,
    /// Integrator of the reduced model.
    pub reduced: crate::reduced::Integrator,
    /// Settings of the rapier model.
    pub full: crate::full::FullOptions,
    /// Step of the batched RK4 (default: 2e-2·C/|G|).
    pub batch_dt: Option<f64>,
}

/// The values in order, or the error of the lowest index (rayon's `collect` into a `Result`
/// keeps whichever error a thread met first, so messages would vary between runs).
fn first_error_in_order<T>(results: Vec<Result<T, Error>>) -> Result<Vec<T>, Error> {
    results.into_iter().collect()
}

/// A start of the disc.
struct Start {
    index: u64,
    l0: f64,
    big_l0: f64,
    g0: nalgebra::Vector3<f64>,
    own: Option<crate::theory::adiabatic::Crossing>,
}

/// The outcome of one sample.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CaptureSample {
    /// ε.
    pub epsilon: f64,
    /// Rotor spin scale of the body.
    pub spin_scale: f64,
    /// Engine.
    pub engine: Engine,
    /// Sample index.
    pub index: u64,
    /// Initial l.
    pub l0: f64,
    /// Initial L.
    #[serde(rename = "L0")]
    pub big_l0: f64,
    /// τ of the first transition (none if the sample never left its start domain).
    pub tau_first: Option<f64>,
    /// Domain entered at the first transition.
    pub first_into: Option<Domain>,
    /// Number of transitions in [0, K].
    pub transitions: usize,
    /// Domain at τ = K (none when the sample failed).
    pub final_domain: Option<Domain>,
    /// Why the sample was stopped (a failed integration step, a non-finite state, or a
    /// conservation drift beyond its guard); such samples are left out of the fractions.
    pub failure: Option<String>,
    /// This start's own predicted τ* (none without a predicted crossing).
    pub tau_star: Option<f64>,
    /// This start's own 2ρ*/Θ*.
    pub two_rho_over_theta: Option<f64>,
    /// This start's own predicted P₁,₂.
    pub p12_predicted: Option<f64>,
}

/// A fraction with its 95% Wilson interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Fraction {
    /// Successes.
    pub count: usize,
    /// Trials.
    pub n: usize,
    /// count/n.
    pub p: f64,
    /// Lower end of the 95% Wilson interval.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// The 95% Wilson score interval of `count` successes in `n` trials (Wilson 1927): unlike the
/// normal approximation it stays inside [0, 1] and covers near 0 and 1.
pub fn wilson(count: usize, n: usize) -> Fraction {
    if n == 0 {
        return Fraction {
            count,
            n,
            p: f64::NAN,
            lo: 0.0,
            hi: 1.0,
        };
    }
    let (k, nf, z2) = (count as f64, n as f64, Z95 * Z95);
    let p = k / nf;
    let denom = 1.0 + z2 / nf;
    let center = (p + z2 / (2.0 * nf)) / denom;
    let half = Z95 * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / denom;
    Fraction {
        count,
        n,
        p,
        lo: (center - half).max(0.0),
        hi: (center + half).min(1.0),
    }
}

/// One row of the summary table: an ensemble against the prediction at M.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CaptureSummary {
    /// Body name.
    pub body: String,
    /// Engine.
    pub engine: Engine,
    /// ε.
    pub epsilon: f64,
    /// Rotor spin scale.
    pub spin_scale: f64,
    /// Disc radius.
    pub delta: f64,
    /// Seed.
    pub seed: u64,
    /// Samples counted (those that did not fail).
    pub n: usize,
    /// The integrator and its step or tolerance.
    pub integrator: String,
    /// Its step (fixed-step integrators; the rapier dt), empty for DOP853.
    pub step: Option<f64>,
    /// Predicted τ* at M.
    pub tau_star: f64,
    /// Θ* at M.
    pub theta_star: f64,
    /// ρ* at M.
    pub rho_star: f64,
    /// 2ρ*/Θ*.
    pub two_rho_over_theta: f64,
    /// "I" or "II".
    pub case: &'static str,
    /// k (0 in Case I).
    pub k: u32,
    /// Predicted P₁,₂.
    pub p12_predicted: f64,
    /// Measured fraction ending in D2.
    pub p12_measured: f64,
    /// 95% Wilson interval, lower end.
    pub p12_lo: f64,
    /// Upper end.
    pub p12_hi: f64,
    /// (p̂ − P)/√(P(1 − P)/N).
    pub p12_z: f64,
    /// The mean of every start's own predicted P₁,₂: the theory's value for the disc (ε → 0 at
    /// fixed δ), which differs from the value at M near the kinks x = 2k ± 1 of the sawtooth.
    pub p12_predicted_disc: f64,
    /// (p̂ − P̄)/√(P̄(1 − P̄)/N) against the disc's prediction.
    pub p12_z_disc: f64,
    /// Spread (sd) of 2ρ*/Θ* over the starts.
    pub two_rho_over_theta_sd: f64,
    /// Predicted P₁,₃.
    pub p13_predicted: f64,
    /// Measured fraction ending in D3.
    pub p13_measured: f64,
    /// Lower end.
    pub p13_lo: f64,
    /// Upper end.
    pub p13_hi: f64,
    /// z-score.
    pub p13_z: f64,
    /// Samples ending in neither D2 nor D3.
    pub n_other: usize,
    /// Samples stopped by a guard (left out of n and of the fractions).
    pub n_failed: usize,
    /// Samples with more than one transition.
    pub n_multiple: usize,
    /// Mean of the measured first-transition τ.
    pub tau_first_mean: f64,
    /// Its standard deviation.
    pub tau_first_sd: f64,
}

/// The binomial z-score of a measured fraction `p` of `n` against a probability `pred`
/// (0 when the prediction is 0 or 1 and the measurement agrees exactly).
pub fn z_score(p: f64, pred: f64, n: usize) -> f64 {
    let se = (pred * (1.0 - pred) / n as f64).sqrt();
    if se > 0.0 {
        (p - pred) / se
    } else if p == pred {
        0.0
    } else {
        f64::INFINITY.copysign(p - pred)
    }
}

/// Runs one ensemble on `body` at ε (spin scale `spin_scale` is only recorded; scale the body
/// with [`Body::with_spin_scale`]). `progress` is called with the number of samples done.
pub fn ensemble(
    body: &Body,
    eps: f64,
    spin_scale: f64,
    opts: &EnsembleOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<(Vec<CaptureSample>, CaptureSummary), Error> {
    let mut all = Vec::with_capacity(opts.samples);
    let summary = ensemble_streaming(body, eps, spin_scale, opts, &[], progress, &mut |chunk| {
        all.extend_from_slice(chunk)
    })?;
    Ok((all, summary))
}

/// Samples per chunk of a streamed ensemble: memory holds one chunk (~1 MB), whatever N.
pub const CHUNK: usize = 16 * crate::batch::BATCH;

/// As [`ensemble`], but the samples are handed to `sink` chunk by chunk (in index order) and
/// not kept: memory is O(chunk), not O(N). The summary is the same, bit for bit.
///
/// `done` are samples of this same ensemble computed before (an interrupted run): they must be
/// its first samples, in order, a whole number of chunks (or all N); they are folded into the
/// summary as they are and the run continues after them, so the result is that of an
/// uninterrupted run.
pub fn ensemble_streaming(
    body: &Body,
    eps: f64,
    spin_scale: f64,
    opts: &EnsembleOptions,
    done_before: &[CaptureSample],
    progress: &(dyn Fn(usize) + Sync),
    sink: &mut dyn FnMut(&[CaptureSample]),
) -> Result<CaptureSummary, Error> {
    let resumable = done_before.len() == opts.samples || done_before.len().is_multiple_of(CHUNK);
    let in_order = done_before.iter().enumerate().all(|(i, s)| {
        s.index == i as u64
            && s.epsilon == eps
            && s.spin_scale == spin_scale
            && s.engine == opts.engine
    });
    if !(resumable && in_order && done_before.len() <= opts.samples) {
        return Err(Error::Experiment(ExperimentError::BadResume(format!(
            "{} earlier samples of ε = {eps}, spin scale {spin_scale} are not the first whole chunks of {CHUNK} of this ensemble of {}",
            done_before.len(),
            opts.samples
        ))));
    }
    use crate::reduced::{run, Liouville, RunOptions};
    if opts.samples == 0 {
        return Err(Error::Experiment(ExperimentError::NoSamples));
    }
    let model = MassModel::new(body)?;
    let liouville = Liouville::new(&model, eps)?;
    let g_norm = body.spec.experiment.g_norm;
    let g_m = initial_g(body);
    let m = Deprit::from_components(&g_m);
    let pred = predict(&model, &g_m)?;
    let crossing = pred
        .crossing
        .ok_or(Error::Experiment(ExperimentError::NoPredictedCrossing))?;
    let capture = crossing
        .capture
        .ok_or(Error::Experiment(ExperimentError::NoCaptureFormula {
            start: pred.start,
        }))?;
    let t_end = model.horizon() / eps;
    let done = AtomicUsize::new(0);
    // A start: its (l, L), G and its own prediction (across a disc of radius δ, τ* and with it
    // Θ*, ρ* vary).
    let moments0 = model.sample(0.0)?.moments;
    let predictor = crate::theory::adiabatic::Predictor::new(&model, g_norm)?;
    let start_of = |index: u64| -> Result<Start, Error> {
        let (l0, big_l0) = crate::rng::in_disc(opts.seed, index, m.l, m.big_l, opts.delta);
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
        let start = crate::rigid::classify(&moments0, &g0).ok_or(Error::Experiment(
            ExperimentError::DiscOnSeparatrix { index },
        ))?;
        if start != pred.start {
            return Err(Error::Experiment(ExperimentError::DiscLeavesDomain {
                index,
                l: l0,
                big_l: big_l0,
                domain: start,
                start: pred.start,
            }));
        }
        Ok(Start {
            index,
            l0,
            big_l0,
            g0,
            own: predictor.predict(&g0)?.crossing,
        })
    };
    let sample_of = |st: &Start,
                     first: Option<(f64, Domain)>,
                     transitions: usize,
                     end: Result<Domain, String>| {
        let (final_domain, failure) = match end {
            Ok(d) => (Some(d), None),
            Err(why) => (None, Some(why)),
        };
        CaptureSample {
            epsilon: eps,
            spin_scale,
            engine: opts.engine,
            index: st.index,
            l0: st.l0,
            big_l0: st.big_l0,
            tau_first: first.map(|f| f.0),
            first_into: first.map(|f| f.1),
            transitions,
            final_domain,
            failure,
            tau_star: st.own.map(|c| c.tau_star),
            two_rho_over_theta: st.own.map(|c| 2.0 * c.rho / c.theta),
            p12_predicted: st.own.and_then(|c| c.capture).map(|c| c.into_d2),
        }
    };
    let one = |index: u64| -> Result<CaptureSample, Error> {
        let st = start_of(index)?;
        let result: Result<(Vec<crate::reduced::Transition>, Domain), String> = match opts.engine
        {
            Engine::Reduced | Engine::Batch => run(
                &liouville,
                &st.g0,
                &RunOptions {
                    t_end,
                    samples: None,
                    stop_at_first_crossing: false,
                    integrator: opts.reduced,
                },
            )
            .map_err(|e| e.to_string())
            .and_then(|r| {
                if r.max_g_drift.is_finite() && r.max_g_drift <= REDUCED_NORM_DRIFT_MAX {
                    Ok((r.transitions, r.end_domain))
                } else {
                    Err(format!(
                        "|G| drifted by {:.3e} (guard {REDUCED_NORM_DRIFT_MAX:e})",
                        r.max_g_drift
                    ))
                }
            }),
            Engine::Full => crate::full::FullModel::new(body, eps, &st.g0, opts.full)
                .and_then(|m| m.run(t_end, 1))
                .map_err(|e| e.to_string())
                .and_then(|f| {
                    if f.max_lw_drift <= FULL_LW_DRIFT_MAX {
                        Ok((f.transitions, f.end_domain))
                    } else {
                        Err(format!(
                            "world angular momentum drifted by {:.3e} (guard {FULL_LW_DRIFT_MAX:e})",
                            f.max_lw_drift
                        ))
                    }
                }),
        };
        let (transitions, end) = match result {
            Ok((tr, d)) => (tr, Ok(d)),
            Err(why) => (Vec::new(), Err(why)),
        };
        let first = transitions.first().map(|t| (t.tau, t.to));
        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
        Ok(sample_of(&st, first, transitions.len(), end))
    };
    let mut tally = Tally::default();
    let mut first_failure: Option<String> = None;
    for s in done_before {
        if first_failure.is_none() {
            first_failure = s.failure.clone();
        }
        tally.push(s);
    }
    progress(done_before.len());
    done.fetch_add(done_before.len(), Ordering::Relaxed);
    let n_total = opts.samples as u64;
    for c0 in (done_before.len() as u64..n_total).step_by(CHUNK) {
        let range = c0..(c0 + CHUNK as u64).min(n_total);
        let samples: Vec<CaptureSample> = if opts.engine == Engine::Batch {
            let starts: Vec<Start> =
                first_error_in_order(range.clone().into_par_iter().map(start_of).collect())?;
            let g0s: Vec<[f64; 3]> = starts.iter().map(|s| [s.g0.x, s.g0.y, s.g0.z]).collect();
            let dt = opts
                .batch_dt
                .unwrap_or_else(|| crate::reduced::default_fixed_dt(&liouville.table, g_norm));
            let outcomes: Vec<crate::batch::Outcome> = g0s
                .par_chunks(crate::batch::BATCH)
                .map(|c| {
                    let o = crate::batch::integrate(&liouville, c, t_end, dt);
                    progress(done.fetch_add(c.len(), Ordering::Relaxed) + c.len());
                    o
                })
                .collect::<Vec<_>>()
                .into_iter()
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .flatten()
                .collect();
            starts
                .iter()
                .zip(&outcomes)
                .map(|(st, o)| {
                    let end = match (o.failure, o.final_domain) {
                        (Some(why), _) => Err(why.to_string()),
                        (None, Some(d)) => Ok(d),
                        (None, None) => Err("ended exactly on a separatrix".to_owned()),
                    };
                    let first = o.first_t.zip(o.first_into).map(|(t, d)| (eps * t, d));
                    Ok(sample_of(st, first, o.transitions as usize, end))
                })
                .collect::<Result<_, Error>>()?
        } else {
            first_error_in_order(range.into_par_iter().map(one).collect())?
        };
        for s in &samples {
            if first_failure.is_none() {
                first_failure = s.failure.clone();
            }
            tally.push(s);
        }
        sink(&samples);
    }
    if tally.n == 0 {
        return Err(Error::Experiment(ExperimentError::AllSamplesFailed {
            n: tally.failed,
            first: first_failure.unwrap_or_default(),
        }));
    }
    let integrator = match opts.engine {
        Engine::Batch => {
            let dt = opts
                .batch_dt
                .unwrap_or_else(|| crate::reduced::default_fixed_dt(&liouville.table, g_norm));
            (format!("batched RK4, dt = {dt:e}"), Some(dt))
        }
        Engine::Full => (
            format!(
                "rapier, dt = {:e}, {} substep(s), gyro {:?}, joints {:?}",
                opts.full.dt, opts.full.substeps, opts.full.gyro, opts.full.joints
            ),
            Some(opts.full.dt),
        ),
        Engine::Reduced => match opts.reduced {
            crate::reduced::Integrator::Dop853 { rtol, atol } => (
                format!("DOP853, rtol = {rtol:e}, atol = {atol:e}·|G|"),
                None,
            ),
            crate::reduced::Integrator::Fixed { dt, scheme } => {
                (format!("splitting {scheme:?}, dt = {dt:e}"), Some(dt))
            }
        },
    };
    Ok(summarize(
        body, eps, spin_scale, opts, integrator, &tally, &crossing, &capture,
    ))
}

/// Welford's running mean and variance (folded in sample order, so any chunking gives the same
/// bits).
#[derive(Debug, Clone, Copy, Default)]
struct Running {
    n: usize,
    mean: f64,
    m2: f64,
}

impl Running {
    fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }
    fn mean(&self) -> f64 {
        if self.n > 0 {
            self.mean
        } else {
            f64::NAN
        }
    }
    fn sd(&self) -> f64 {
        if self.n > 1 {
            (self.m2 / (self.n - 1) as f64).sqrt()
        } else {
            f64::NAN
        }
    }
}

/// What the summary needs of the samples, folded one sample at a time.
#[derive(Debug, Clone, Copy, Default)]
struct Tally {
    n: usize,
    failed: usize,
    d2: usize,
    d3: usize,
    multiple: usize,
    tau_first: Running,
    own_p12: Running,
    own_x: Running,
}

impl Tally {
    fn push(&mut self, s: &CaptureSample) {
        if s.failure.is_some() || s.final_domain.is_none() {
            self.failed += 1;
            return;
        }
        self.n += 1;
        match s.final_domain {
            Some(Domain::D2) => self.d2 += 1,
            Some(Domain::D3) => self.d3 += 1,
            _ => {}
        }
        if s.transitions > 1 {
            self.multiple += 1;
        }
        if let Some(t) = s.tau_first {
            self.tau_first.push(t);
        }
        if let Some(p) = s.p12_predicted {
            self.own_p12.push(p);
        }
        if let Some(x) = s.two_rho_over_theta {
            self.own_x.push(x);
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn summarize(
    body: &Body,
    eps: f64,
    spin_scale: f64,
    opts: &EnsembleOptions,
    integrator: (String, Option<f64>),
    tally: &Tally,
    crossing: &crate::theory::adiabatic::Crossing,
    capture: &crate::theory::capture::Capture,
) -> CaptureSummary {
    let n = tally.n;
    let (f2, f3) = (wilson(tally.d2, n), wilson(tally.d3, n));
    let p_disc = tally.own_p12.mean();
    CaptureSummary {
        p12_predicted_disc: p_disc,
        p12_z_disc: z_score(f2.p, p_disc, n),
        two_rho_over_theta_sd: tally.own_x.sd(),
        body: body.name.clone(),
        engine: opts.engine,
        epsilon: eps,
        spin_scale,
        delta: opts.delta,
        seed: opts.seed,
        n,
        integrator: integrator.0,
        step: integrator.1,
        tau_star: crossing.tau_star,
        theta_star: crossing.theta,
        rho_star: crossing.rho,
        two_rho_over_theta: 2.0 * crossing.rho / crossing.theta,
        case: capture.case.label(),
        k: capture.case.k(),
        p12_predicted: capture.into_d2,
        p12_measured: f2.p,
        p12_lo: f2.lo,
        p12_hi: f2.hi,
        p12_z: z_score(f2.p, capture.into_d2, n),
        p13_predicted: capture.into_d3,
        p13_measured: f3.p,
        p13_lo: f3.lo,
        p13_hi: f3.hi,
        p13_z: z_score(f3.p, capture.into_d3, n),
        n_other: n - f2.count - f3.count,
        n_failed: tally.failed,
        n_multiple: tally.multiple,
        tau_first_mean: tally.tau_first.mean(),
        tau_first_sd: tally.tau_first.sd(),
    }
}

/// Sample-by-sample agreement of two ensembles on the same starts (same seed, δ, N).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Agreement {
    /// Body name.
    pub body: String,
    /// ε.
    pub epsilon: f64,
    /// Samples compared.
    pub n: usize,
    /// Samples with the same final domain.
    pub same_final: usize,
    /// Samples whose first transition enters the same domain.
    pub same_first: usize,
    /// same_final/n with its 95% Wilson interval.
    pub same_final_fraction: f64,
    /// Lower end.
    pub same_final_lo: f64,
    /// Upper end.
    pub same_final_hi: f64,
    /// Fraction ending in D2, first ensemble.
    pub p12_first: f64,
    /// Fraction ending in D2, second ensemble.
    pub p12_second: f64,
    /// Mean |Δτ| of the first transitions where both have one.
    pub mean_abs_dtau_first: f64,
}

/// Compares two ensembles run on the same starts, sample by sample.
pub fn agreement(body: &str, a: &[CaptureSample], b: &[CaptureSample]) -> Result<Agreement, Error> {
    if a.len() != b.len()
        || a.iter()
            .zip(b)
            .any(|(x, y)| x.index != y.index || x.l0 != y.l0 || x.big_l0 != y.big_l0)
    {
        return Err(Error::Experiment(ExperimentError::NotPaired));
    }
    let n = a.len();
    let same_final = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.final_domain == y.final_domain)
        .count();
    let same_first = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.first_into == y.first_into)
        .count();
    let d2 = |s: &[CaptureSample]| {
        s.iter()
            .filter(|x| x.final_domain == Some(Domain::D2))
            .count() as f64
            / n.max(1) as f64
    };
    let dts: Vec<f64> = a
        .iter()
        .zip(b)
        .filter_map(|(x, y)| Some((x.tau_first? - y.tau_first?).abs()))
        .collect();
    let w = wilson(same_final, n);
    Ok(Agreement {
        body: body.to_owned(),
        epsilon: a.first().map_or(f64::NAN, |x| x.epsilon),
        n,
        same_final,
        same_first,
        same_final_fraction: w.p,
        same_final_lo: w.lo,
        same_final_hi: w.hi,
        p12_first: d2(a),
        p12_second: d2(b),
        mean_abs_dtau_first: dts.iter().sum::<f64>() / dts.len().max(1) as f64,
    })
}

/// The unit of every column of this module's tables.
mod columns {
    use super::*;
    use crate::output::units::*;

    impl crate::output::Row for CaptureSample {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("epsilon", DIMENSIONLESS),
            ("spin_scale", DIMENSIONLESS),
            ("engine", LABEL),
            ("index", COUNT),
            ("l0", ANGLE),
            ("L0", ANGULAR_MOMENTUM),
            ("tau_first", SLOW_TIME),
            ("first_into", LABEL),
            ("transitions", COUNT),
            ("final_domain", LABEL),
            ("failure", LABEL),
            ("tau_star", SLOW_TIME),
            ("two_rho_over_theta", DIMENSIONLESS),
            ("p12_predicted", PROBABILITY),
        ];
    }

    impl crate::output::Row for CaptureSummary {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("engine", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("spin_scale", DIMENSIONLESS),
            ("delta", DISC_RADIUS),
            ("seed", SEED),
            ("n", COUNT),
            ("integrator", LABEL),
            ("step", STEP_OR_TOLERANCE),
            ("tau_star", SLOW_TIME),
            ("theta_star", THETA_RHO),
            ("rho_star", THETA_RHO),
            ("two_rho_over_theta", DIMENSIONLESS),
            ("case", LABEL),
            ("k", COUNT),
            ("p12_predicted", PROBABILITY),
            ("p12_measured", PROBABILITY),
            ("p12_lo", PROBABILITY),
            ("p12_hi", PROBABILITY),
            ("p12_z", STANDARD_ERRORS),
            ("p12_predicted_disc", PROBABILITY),
            ("p12_z_disc", STANDARD_ERRORS),
            ("two_rho_over_theta_sd", DIMENSIONLESS),
            ("p13_predicted", PROBABILITY),
            ("p13_measured", PROBABILITY),
            ("p13_lo", PROBABILITY),
            ("p13_hi", PROBABILITY),
            ("p13_z", STANDARD_ERRORS),
            ("n_other", COUNT),
            ("n_failed", COUNT),
            ("n_multiple", COUNT),
            ("tau_first_mean", SLOW_TIME),
            ("tau_first_sd", SLOW_TIME),
        ];
    }

    impl crate::output::Row for Agreement {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("n", COUNT),
            ("same_final", COUNT),
            ("same_first", COUNT),
            ("same_final_fraction", PROBABILITY),
            ("same_final_lo", PROBABILITY),
            ("same_final_hi", PROBABILITY),
            ("p12_first", PROBABILITY),
            ("p12_second", PROBABILITY),
            ("mean_abs_dtau_first", SLOW_TIME),
        ];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wilson's interval against its closed form evaluated separately (Python, z = 1.959964):
    /// 30 of 100 → [0.218949, 0.395849] (the textbook [0.219, 0.396]); 0 of 20 → [0, 0.161125];
    /// the tolerance is the digits kept.
    const WILSON_TOL: f64 = 5e-6;

    #[test]
    fn agreement_counts_matching_outcomes_and_refuses_unpaired_ensembles() {
        let sample = |index: u64, d: Domain, tau: f64| CaptureSample {
            epsilon: 1e-3,
            spin_scale: 1.0,
            engine: Engine::Reduced,
            index,
            l0: index as f64,
            big_l0: 0.1,
            tau_first: Some(tau),
            first_into: Some(d),
            transitions: 1,
            final_domain: Some(d),
            failure: None,
            tau_star: None,
            two_rho_over_theta: None,
            p12_predicted: None,
        };
        let a = vec![
            sample(0, Domain::D2, 0.5),
            sample(1, Domain::D3, 0.5),
            sample(2, Domain::D2, 0.5),
        ];
        let mut b = a.clone();
        b[1] = sample(1, Domain::D2, 0.6);
        b[2].tau_first = Some(0.7);
        let ag = agreement("x", &a, &b).unwrap();
        assert_eq!((ag.n, ag.same_final, ag.same_first), (3, 2, 2));
        assert!((ag.p12_first - 2.0 / 3.0).abs() < 1e-15 && (ag.p12_second - 1.0).abs() < 1e-15);
        assert!((ag.mean_abs_dtau_first - 0.1).abs() < 1e-12);
        b[0].l0 = 9.0;
        assert!(agreement("x", &a, &b).is_err());
        assert!(agreement("x", &a, &b[..2]).is_err());
    }

    #[test]
    fn wilson_interval_matches_hand_values() {
        let a = wilson(30, 100);
        assert!(
            (a.lo - 0.218949).abs() < WILSON_TOL && (a.hi - 0.395849).abs() < WILSON_TOL,
            "{a:?}"
        );
        let b = wilson(0, 20);
        assert!(b.lo == 0.0 && (b.hi - 0.161125).abs() < WILSON_TOL, "{b:?}");
    }
}
