//! The measured gain of quasi-Monte Carlo starts: for each body and ε, the variance of the
//! fraction P₁,₂ over independent replicas of random and of scrambled-Sobol starts, at every
//! number of points n = 2^m per replica, side by side.
//!
//! One cell (body, ε) runs two ensembles with the batched reduced model: R_s Sobol replicas
//! and R_r random replicas of n_max points each (sample i belongs to replica i mod R as its
//! point i div R, [`crate::ensemble::starts`]). Because the first n points of a scrambled Sobol replica
//! are themselves a scrambled net for n = 2^m, and the first n random points an independent
//! sample, every smaller n is read off the same runs: the fractions of the replicas' first n
//! points.
//!
//! For each n the table gives the Sobol variance over its replicas with a 95% χ² interval
//! (R_s − 1 degrees of freedom; the replica fractions are independent), the random variance
//! measured over its replicas, the binomial variance p(1 − p)/n that plain Monte Carlo has
//! exactly, and their ratio: the factor by which Sobol starts cut the samples needed for the
//! same standard error.
//!
//! The table is rewritten after each cell; with `resume` the cells already in it (same seed,
//! disc, replicas and n range) are kept and not run again.

use super::{CellObserver, StudyError};
use crate::body::Body;
use crate::ensemble::capture::measure_streaming;
use crate::ensemble::rows::CaptureSample;
use crate::ensemble::starts::Sampling;
use crate::ensemble::stats::{chi_square_quantile, MeanSpread};
use crate::ensemble::{Engine, EnsembleError, EnsembleOptions};
use crate::output::Provenance;
use crate::report::figures::sampling::{GainSeries, SamplingGain};
use crate::rigid_body::Domain;
use crate::setting::SettingError;
use std::path::{Path, PathBuf};

/// The settings of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyOptions {
    /// The ε of the cells.
    pub eps: Vec<f64>,
    /// Smallest and largest m of n = 2^m points per replica.
    pub log2_n: (u32, u32),
    /// Sobol replicas R_s.
    pub sobol_replicas: u32,
    /// Random replicas R_r.
    pub random_replicas: u32,
    /// Seed of both samplings.
    pub seed: u64,
    /// Disc radius δ.
    pub delta: f64,
    /// Keep the cells already in the table.
    pub resume: bool,
}

impl Default for StudyOptions {
    /// The set-up: ε = 2e-3, 1e-3, 5e-4; n = 2⁸ … 2¹⁶; 16 Sobol and 8 random
    /// replicas; seed 1; δ = 0.05.
    fn default() -> Self {
        StudyOptions {
            eps: vec![2e-3, 1e-3, 5e-4],
            log2_n: (8, 16),
            sobol_replicas: crate::ensemble::starts::DEFAULT_REPLICAS,
            random_replicas: 8,
            seed: 1,
            delta: crate::ensemble::DEFAULT_DELTA,
            resume: false,
        }
    }
}

impl StudyOptions {
    /// Values out of range.
    fn check(&self) -> Result<(), EnsembleError> {
        let (lo, hi) = self.log2_n;
        if lo > hi || hi > 16 {
            return Err(
                SettingError::new("log2_n", format!("{lo}..{hi}"), "need lo ≤ hi ≤ 16").into(),
            );
        }
        crate::setting::epsilons("eps", &self.eps)?;
        Sampling::sobol(self.sobol_replicas)?;
        Sampling::sobol(self.random_replicas).map_err(|_| {
            EnsembleError::from(SettingError::new(
                "random_replicas",
                self.random_replicas,
                format!("must lie in [2, {}]", crate::ensemble::starts::MAX_REPLICAS),
            ))
        })?;
        crate::setting::positive("delta", self.delta)?;
        Ok(())
    }
}

/// One row: a cell (body, ε) at n points per replica.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StudyRow {
    /// Body name.
    pub body: String,
    /// "I" or "II".
    pub case: String,
    /// k (0 in Case I).
    pub k: u32,
    /// ε.
    pub epsilon: f64,
    /// Seed.
    pub seed: u64,
    /// Disc radius.
    pub delta: f64,
    /// Points per replica n.
    pub n: usize,
    /// n·ε (the gain grows once the points resolve the O(ε) stripes: √n·ε/δ ≳ 1).
    pub n_eps: f64,
    /// Sobol replicas R_s.
    pub sobol_replicas: u32,
    /// Random replicas R_r.
    pub random_replicas: u32,
    /// Mean of the Sobol replicas' fractions ending in D2.
    pub p12_sobol: f64,
    /// Mean of the random replicas' fractions.
    pub p12_random: f64,
    /// Variance of the fraction over the Sobol replicas.
    pub var_sobol: f64,
    /// Its 95% χ² interval, lower end.
    pub var_sobol_lo: f64,
    /// The 95% χ² interval of var_sobol, upper end.
    pub var_sobol_hi: f64,
    /// Variance of the fraction over the random replicas.
    pub var_random: f64,
    /// p(1 − p)/n at the pooled fraction of all replicas of both samplings: plain Monte
    /// Carlo's exact variance.
    pub var_binomial: f64,
    /// var_binomial/var_sobol: the variance reduction.
    pub gain: f64,
    /// Its 95% interval from the χ² interval of var_sobol, lower end.
    pub gain_lo: f64,
    /// The gain's 95% interval from the χ² interval of var_sobol, upper end.
    pub gain_hi: f64,
    /// var_random/var_sobol: the same measured against the random replicas (noisier).
    pub gain_measured: f64,
    /// Samples stopped by a guard in the cell (left out of the fractions).
    pub failed: usize,
}

/// Runs the study on `bodies` and writes `out/sampling_study.csv` after each cell; returns
/// its path and rows.
pub fn measure_gain(
    bodies: &[Body],
    opts: &StudyOptions,
    out: &Path,
    prov: &Provenance,
    observer: &dyn CellObserver,
) -> Result<(PathBuf, Vec<StudyRow>), EnsembleError> {
    opts.check()?;
    let table = super::CellTable {
        name: "sampling_study",
        command: "sampling-study",
        resume: opts.resume,
        out,
    };
    let wanted = (opts.log2_n.1 - opts.log2_n.0 + 1) as usize;
    table.fill(
        bodies,
        &opts.eps,
        prov,
        observer,
        |rows: &[StudyRow], body, eps| {
            let mine: Vec<StudyRow> = rows
                .iter()
                .filter(|r| r.body == body.name && r.epsilon == eps && same_settings(r, opts))
                .cloned()
                .collect();
            (mine.len() == wanted).then_some(mine)
        },
        |body, eps, _| run_cell(body, eps, opts, observer),
    )
}

/// The study as the command line runs it: the body files `bodies` loaded (and recorded in
/// `prov`), the cells on `threads` threads (none: all cores), the table, and the figure of the
/// gain; returns the table's and the figure's paths and the rows.
pub fn run(
    bodies: &[PathBuf],
    opts: &StudyOptions,
    threads: Option<usize>,
    out: &Path,
    prov: &mut Provenance,
    observer: &dyn CellObserver,
) -> Result<(PathBuf, PathBuf, Vec<StudyRow>), StudyError> {
    let (table, rows) = super::in_process(
        bodies,
        &opts.eps,
        true,
        threads,
        out,
        prov,
        |loaded, prov| {
            if opts.resume {
                same_steps_as_table(&out.join("sampling_study.csv"), prov)?;
            }
            measure_gain(loaded, opts, out, prov, observer)
        },
    )?;
    let figure = draw_sampling_gain(&rows, out)?;
    Ok((table, figure, rows))
}

/// Refuses to resume a table whose sidecar names another step of the batched engine (a
/// default changed since) than `prov`, which the rows would otherwise mix; a table without a
/// sidecar, or none at all, has nothing to compare.
fn same_steps_as_table(table: &Path, prov: &Provenance) -> Result<(), EnsembleError> {
    let Ok(old) = crate::output::Sidecar::read(table) else {
        return Ok(());
    };
    for (k, v) in prov
        .resolved
        .0
        .iter()
        .filter(|(k, _)| k.starts_with("batch_dt_"))
    {
        let was = old
            .resolved
            .0
            .iter()
            .find(|(k2, _)| k2 == k)
            .map(|(_, v)| v.as_str());
        if was != Some(v.as_str()) {
            return Err(EnsembleError::ResumeAtOtherStep {
                table: table.to_path_buf(),
                key: k.clone(),
                was: was.unwrap_or("(not recorded)").to_owned(),
                now: v.clone(),
            });
        }
    }
    Ok(())
}

/// The row as the command line prints it.
impl std::fmt::Display for StudyRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = self;
        write!(
            f,
            "{} (Case {}{}), ε = {:e}, n = {}: var random {:.3e} (binomial {:.3e}), sobol {:.3e}: gain {:.1} [{:.1}, {:.1}]",
            r.body,
            r.case,
            if r.k > 0 { format!(", k = {}", r.k) } else { String::new() },
            r.epsilon,
            r.n,
            r.var_random,
            r.var_binomial,
            r.var_sobol,
            r.gain,
            r.gain_lo,
            r.gain_hi
        )
    }
}

/// Whether a row was made with these settings.
fn same_settings(r: &StudyRow, opts: &StudyOptions) -> bool {
    r.seed == opts.seed
        && r.delta == opts.delta
        && r.sobol_replicas == opts.sobol_replicas
        && r.random_replicas == opts.random_replicas
        && r.n >= 1 << opts.log2_n.0
        && r.n <= 1 << opts.log2_n.1
}

/// The outcomes of one sampling: per sample, Some(ended in D2) or None when it failed.
fn outcomes(
    body: &Body,
    eps: f64,
    sampling: Sampling,
    samples: usize,
    opts: &StudyOptions,
    observer: &dyn CellObserver,
) -> Result<Vec<Option<bool>>, EnsembleError> {
    let ens = EnsembleOptions::default()
        .with_samples(samples)?
        .with_seed(opts.seed)
        .with_delta(opts.delta)?
        .with_eps(eps)?
        .with_engine(Engine::Batch)
        .with_sampling(sampling);
    observer.start(
        &format!("{}, ε = {eps:e}, {}", body.name, sampling.label()),
        samples,
    );
    let mut out = Vec::with_capacity(samples);
    measure_streaming(body, &ens, &[], &|k| observer.progress(k), &mut |chunk| {
        out.extend(chunk.iter().map(ended_in_d2))
    })?;
    Ok(out)
}

/// Some(whether the sample ended in D2), None when it failed.
fn ended_in_d2(s: &CaptureSample) -> Option<bool> {
    if s.failure.is_some() {
        None
    } else {
        s.final_domain.map(|d| d == Domain::D2)
    }
}

/// The fractions ending in D2 of each of `replicas` replicas over their first `n` points,
/// and the number of failed samples among them.
fn replica_fractions(outcomes: &[Option<bool>], replicas: usize, n: usize) -> (Vec<f64>, usize) {
    let mut counts = vec![(0usize, 0usize); replicas];
    let mut failed = 0;
    for (i, o) in outcomes[..n * replicas].iter().enumerate() {
        match o {
            Some(d2) => {
                let c = &mut counts[i % replicas];
                c.0 += 1;
                c.1 += usize::from(*d2);
            }
            None => failed += 1,
        }
    }
    (
        counts.iter().map(|&(m, d2)| d2 as f64 / m as f64).collect(),
        failed,
    )
}

/// The mean and variance of values.
fn mean_var(values: &[f64]) -> (f64, f64) {
    let mut m = MeanSpread::default();
    for &v in values {
        m.push(v);
    }
    (m.mean(), m.sd().powi(2))
}

/// Both samplings of one cell, and its rows.
fn run_cell(
    body: &Body,
    eps: f64,
    opts: &StudyOptions,
    observer: &dyn CellObserver,
) -> Result<Vec<StudyRow>, EnsembleError> {
    let n_max = 1usize << opts.log2_n.1;
    let (rs, rr) = (opts.sobol_replicas as usize, opts.random_replicas as usize);
    let sobol = outcomes(
        body,
        eps,
        Sampling::sobol(opts.sobol_replicas)?,
        rs * n_max,
        opts,
        observer,
    )?;
    let random = outcomes(body, eps, Sampling::Random, rr * n_max, opts, observer)?;
    // The case of the body at this ε (the prediction at M does not depend on ε).
    let model = crate::mass_geometry::MassModel::new(body)?;
    let capture = crate::theory::adiabatic::predict(&model, &body.initial_g())?
        .crossing
        .and_then(|c| c.capture)
        .ok_or(EnsembleError::NoPredictedCrossing)?;
    let dof = (rs - 1) as u32;
    let (chi_lo, chi_hi) = (
        chi_square_quantile(0.025, dof),
        chi_square_quantile(0.975, dof),
    );
    let mut rows = Vec::new();
    for m in opts.log2_n.0..=opts.log2_n.1 {
        let n = 1usize << m;
        let (fs, failed_s) = replica_fractions(&sobol, rs, n);
        let (fr, failed_r) = replica_fractions(&random, rr, n);
        let (p_s, var_s) = mean_var(&fs);
        let (p_r, var_r) = mean_var(&fr);
        let pooled = (p_s * rs as f64 + p_r * rr as f64) / (rs + rr) as f64;
        let var_b = pooled * (1.0 - pooled) / n as f64;
        let (var_lo, var_hi) = (
            f64::from(dof) * var_s / chi_hi,
            f64::from(dof) * var_s / chi_lo,
        );
        rows.push(StudyRow {
            body: body.name.clone(),
            case: capture.case.label().to_owned(),
            k: capture.case.k(),
            epsilon: eps,
            seed: opts.seed,
            delta: opts.delta,
            n,
            n_eps: n as f64 * eps,
            sobol_replicas: opts.sobol_replicas,
            random_replicas: opts.random_replicas,
            p12_sobol: p_s,
            p12_random: p_r,
            var_sobol: var_s,
            var_sobol_lo: var_lo,
            var_sobol_hi: var_hi,
            var_random: var_r,
            var_binomial: var_b,
            gain: var_b / var_s,
            gain_lo: var_b / var_hi,
            gain_hi: var_b / var_lo,
            gain_measured: var_r / var_s,
            failed: failed_s + failed_r,
        });
    }
    Ok(rows)
}

/// The unit of every column.
mod columns {
    use super::StudyRow;
    use crate::output::units::*;

    impl crate::output::Row for StudyRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("case", LABEL),
            ("k", COUNT),
            ("epsilon", DIMENSIONLESS),
            ("seed", SEED),
            ("delta", DISC_RADIUS),
            ("n", COUNT),
            ("n_eps", DIMENSIONLESS),
            ("sobol_replicas", COUNT),
            ("random_replicas", COUNT),
            ("p12_sobol", PROBABILITY),
            ("p12_random", PROBABILITY),
            ("var_sobol", DIMENSIONLESS),
            ("var_sobol_lo", DIMENSIONLESS),
            ("var_sobol_hi", DIMENSIONLESS),
            ("var_random", DIMENSIONLESS),
            ("var_binomial", DIMENSIONLESS),
            ("gain", DIMENSIONLESS),
            ("gain_lo", DIMENSIONLESS),
            ("gain_hi", DIMENSIONLESS),
            ("gain_measured", DIMENSIONLESS),
            ("failed", COUNT),
        ];
    }
}

/// Draws the figure of `overturn sampling-study` from its rows into `out/sampling_gain.png`
/// (and `.svg`), one series per (body, ε) in the rows' order; returns the PNG's path.
pub fn draw_sampling_gain(
    rows: &[StudyRow],
    out: &Path,
) -> Result<PathBuf, crate::report::ReportError> {
    let mut series: Vec<GainSeries> = Vec::new();
    for r in rows {
        let label = format!(
            "{} (Case {}{}), ε = {:e}",
            r.body,
            r.case,
            if r.k > 0 {
                format!(", k = {}", r.k)
            } else {
                String::new()
            },
            r.epsilon
        );
        if series.last().is_none_or(|s| s.label != label) {
            series.push(GainSeries {
                label,
                eps_over_delta: r.epsilon / r.delta,
                points: Vec::new(),
            });
        }
        if let Some(s) = series.last_mut() {
            s.points.push((
                r.n as f64,
                r.var_sobol,
                r.var_sobol_lo,
                r.var_sobol_hi,
                r.var_binomial,
                r.var_random,
            ));
        }
    }
    let (rs, rr) = rows
        .first()
        .map_or((0, 0), |r| (r.sobol_replicas, r.random_replicas));
    let fig = SamplingGain {
        title: format!(
            "Capture fraction P₁,₂: variance over {rs} scrambled-Sobol replicas (dots, 95% χ² bars) against random starts ({rr} replicas and the binomial p(1 − p)/n)"
        ),
        series,
        size: (1400, 640),
    };
    crate::report::draw::render_into(&fig, out, "sampling_gain")
}
