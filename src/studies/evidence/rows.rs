//! A full engine's evidence for the capture statistics (rapier or MuJoCo, the `engine`
//! column): a full-dynamics ensemble and a reduced one on the same starts, each against the
//! formula, against each other sample by sample (McNemar's exact test on the outcome "ends in
//! D2"), and the overturn times of both. The columns name the full engine's figures `full`.
//!
//! A full sample costs 10³–10⁴ times a reduced one, and the two agree on most starts. So the
//! full fraction is also estimated with the reduced model as a control variate (two-phase
//! sampling): P̂ = P̂_reduced(n_large) + mean(D) over the n paired starts, where
//! D = 1[full ends in D2] − 1[reduced ends in D2] is zero on most starts. Its variance is
//! se²_large + Var(D)/n, Var(D) ≤ q the discordance rate (the covariance of the two terms, at most √(Var X·Var D)/n_large, is
//! left out: below 1e-6 of it here), and Var(D) is about the discordance rate, a tenth of
//! p(1 − p): the same interval as plain Monte Carlo for a tenth of the full samples. The
//! starts of the paired runs are the first n of the large run (a start is a function of its
//! index, seed and replicas alone).
//!
//! The ensembles are ordinary `capture` runs (resumable, shardable); [`evidence_row`] reads
//! their tables back, so a table made on a cluster and merged is used as it is.

use crate::ensemble::agreement::Pairs;
use crate::ensemble::stats::{mcnemar_exact, replicated, student_t_quantile, MeanSpread};
use crate::ensemble::{CaptureSample, CaptureSummary, EnsembleError};
use crate::output::{read_csv, OutputError, Provenance};
use crate::setting::SettingError;
use std::path::{Path, PathBuf};

/// One body and ε: the full engine's ensemble against the reduced one on the same starts and
/// both against the formula. Tables written before the MuJoCo engine named the full columns
/// `rapier` (`p12_rapier`, …): they read as these, with the engine rapier.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvidenceRow {
    /// Body name.
    pub body: String,
    /// ε.
    pub epsilon: f64,
    /// The full engine: `rapier` or `mujoco`.
    #[serde(default = "rapier")]
    pub engine: String,
    /// The paper's case at the disc's centre.
    pub case: String,
    /// k of Case II (0 in Case I).
    pub k: u32,
    /// The full engine's step.
    pub full_dt: f64,
    /// Starts (both ensembles).
    pub n: usize,
    /// How the starts were drawn, and the interval of the fractions.
    pub interval: String,
    /// P₁,₂ of the formula at the disc's centre.
    pub p12_theory: f64,
    /// P₁,₂ of the formula averaged over the starts.
    pub p12_theory_disc: f64,
    /// Fraction of the full engine's samples ending in D2.
    #[serde(alias = "p12_rapier")]
    pub p12_full: f64,
    /// Its 95% interval, lower end.
    #[serde(alias = "p12_rapier_lo")]
    pub p12_full_lo: f64,
    /// Upper end.
    #[serde(alias = "p12_rapier_hi")]
    pub p12_full_hi: f64,
    /// (full − formula at the centre)/se.
    #[serde(alias = "z_rapier")]
    pub z_full: f64,
    /// (full − formula averaged over the disc)/se.
    #[serde(alias = "z_rapier_disc")]
    pub z_full_disc: f64,
    /// Fraction of the reduced samples ending in D2.
    pub p12_reduced: f64,
    /// Its 95% interval, lower end.
    pub p12_reduced_lo: f64,
    /// Upper end.
    pub p12_reduced_hi: f64,
    /// (reduced − formula at the centre)/se.
    pub z_reduced: f64,
    /// Starts of the large reduced run.
    pub n_large: usize,
    /// Its fraction ending in D2.
    pub p12_reduced_large: f64,
    /// Its 95% interval, lower end.
    pub p12_reduced_large_lo: f64,
    /// Upper end.
    pub p12_reduced_large_hi: f64,
    /// The mean of D = 1[full in D2] − 1[reduced in D2] over the pairs (the replicate mean).
    pub d_mean: f64,
    /// Its standard error: over the replicas, and at least √(q̃/pairs) with q̃ the discordance
    /// rate with two pseudo-discordances added (a few discordances can give zero variance).
    pub d_se: f64,
    /// The full fraction by the control variate: p12_reduced_large + d_mean.
    #[serde(alias = "p12_rapier_cv")]
    pub p12_full_cv: f64,
    /// Its 95% interval (Student-t on the replicas), lower end.
    #[serde(alias = "p12_rapier_cv_lo")]
    pub p12_full_cv_lo: f64,
    /// Upper end.
    #[serde(alias = "p12_rapier_cv_hi")]
    pub p12_full_cv_hi: f64,
    /// (p12_full_cv − formula at the centre)/se.
    #[serde(alias = "z_rapier_cv")]
    pub z_full_cv: f64,
    /// (p12_full_cv − formula averaged over the disc)/se.
    #[serde(alias = "z_rapier_cv_disc")]
    pub z_full_cv_disc: f64,
    /// Pairs compared: the starts where both runs ended in a domain. Those with a failed run
    /// (n + full_failed − pairs of them) are left out of the paired columns, which count
    /// as the paired table does ([`Pairs`]).
    pub pairs: usize,
    /// Compared pairs with the same final domain.
    pub same_final: usize,
    /// same_final/pairs.
    pub agreement: f64,
    /// Its 95% Wilson interval, lower end.
    pub agreement_lo: f64,
    /// Upper end.
    pub agreement_hi: f64,
    /// Compared pairs that end in D2 by the full engine and elsewhere by the reduced model.
    #[serde(alias = "only_rapier_d2")]
    pub only_full_d2: usize,
    /// Compared pairs that end in D2 by the reduced model and elsewhere by the full engine.
    pub only_reduced_d2: usize,
    /// McNemar's exact two-sided p-value on those two counts.
    pub mcnemar_p: f64,
    /// Mean of (τ_first − τ*)/ε over the full samples with both (τ* the start's own).
    #[serde(alias = "offset_rapier")]
    pub offset_full: f64,
    /// Its standard error.
    #[serde(alias = "offset_rapier_se")]
    pub offset_full_se: f64,
    /// The spread (standard deviation) of (τ_first − τ*)/ε.
    #[serde(alias = "offset_rapier_sd")]
    pub offset_full_sd: f64,
    /// The same for the reduced samples: mean.
    pub offset_reduced: f64,
    /// Standard error.
    pub offset_reduced_se: f64,
    /// Spread.
    pub offset_reduced_sd: f64,
    /// Mean of the paired difference (τ_first,full − τ_first,reduced)/ε.
    pub dtau: f64,
    /// Its standard error.
    pub dtau_se: f64,
    /// Largest world angular-momentum drift of a full sample.
    pub lw_drift_max: f64,
    /// Largest position tracking error of a full sample.
    pub track_position_max: f64,
    /// Largest relative spin-rate tracking error of a full sample.
    pub track_spin_max: f64,
    /// Full samples stopped by a guard.
    #[serde(alias = "rapier_failed")]
    pub full_failed: usize,
}

/// The engine of tables written before the column: rapier, the only full engine then.
fn rapier() -> String {
    "rapier".to_owned()
}

/// The one summary row of a capture run of one point in `dir`.
fn summary(dir: &Path, body: &str) -> Result<(PathBuf, CaptureSummary), EnsembleError> {
    let path = dir.join(format!("{body}_capture.csv"));
    let mut rows: Vec<CaptureSummary> = read_csv(&path)?;
    if rows.len() != 1 {
        return Err(EnsembleError::from(SettingError::new(
            "evidence summary",
            format!(
                "{}: {} rows, where a run of one ε has one",
                path.display(),
                rows.len()
            ),
            "out of range",
        )));
    }
    Ok((path, rows.remove(0)))
}

/// The evidence of `body` from the capture runs in `full_dir` (rapier or MuJoCo), `reduced_dir`
/// (a reduced engine) on the same starts, and `large_dir` (the same reduced engine on more
/// starts, whose first ones are those: the control variate's).
pub fn evidence_row(
    body: &str,
    full_dir: &Path,
    reduced_dir: &Path,
    large_dir: &Path,
) -> Result<EvidenceRow, EnsembleError> {
    let (_, full) = summary(full_dir, body)?;
    let (_, red) = summary(reduced_dir, body)?;
    let (_, large) = summary(large_dir, body)?;
    if large.engine != red.engine
        || large.seed != red.seed
        || large.epsilon != red.epsilon
        || large.replicas != red.replicas
        || large.n < red.n
    {
        return Err(EnsembleError::NotPaired);
    }
    let samples = |dir: &Path| -> Result<Vec<CaptureSample>, OutputError> {
        read_csv(&dir.join(format!("{body}_capture_samples.csv")))
    };
    let (a, b) = (samples(full_dir)?, samples(reduced_dir)?);
    let pairs = Pairs::new(&a, &b)?;
    if full.epsilon != red.epsilon || full.seed != red.seed {
        return Err(EnsembleError::NotPaired);
    }
    let eps = full.epsilon;
    // Which pairs are compared and what they count: the paired table's definition.
    let outcomes = pairs.outcomes();
    let (pairs_compared, only_full, only_reduced) =
        (outcomes.compared, outcomes.only_a_d2, outcomes.only_b_d2);
    let o = Offsets::of(&pairs, eps);
    let w = outcomes.same_final_fraction();
    let (d_mean, d_se, df) = paired_difference(&pairs, full.replicas, &outcomes);
    let cv = large.p12_measured + d_mean;
    let cv_se = (large.p12_se.powi(2) + d_se.powi(2)).sqrt();
    let t = student_t_quantile(0.975, df);
    Ok(EvidenceRow {
        body: body.to_owned(),
        epsilon: eps,
        engine: match full.engine {
            crate::ensemble::Engine::Rapier => "rapier".to_owned(),
            e => e.to_string(),
        },
        case: full.case.clone(),
        k: full.k,
        full_dt: full.step.unwrap_or(f64::NAN),
        n: full.n,
        interval: full.interval.clone(),
        p12_theory: full.p12_predicted,
        p12_theory_disc: full.p12_predicted_disc,
        p12_full: full.p12_measured,
        p12_full_lo: full.p12_lo,
        p12_full_hi: full.p12_hi,
        z_full: full.p12_z,
        z_full_disc: full.p12_z_disc,
        p12_reduced: red.p12_measured,
        p12_reduced_lo: red.p12_lo,
        p12_reduced_hi: red.p12_hi,
        z_reduced: red.p12_z,
        n_large: large.n,
        p12_reduced_large: large.p12_measured,
        p12_reduced_large_lo: large.p12_lo,
        p12_reduced_large_hi: large.p12_hi,
        d_mean,
        d_se,
        p12_full_cv: cv,
        p12_full_cv_lo: cv - t * cv_se,
        p12_full_cv_hi: cv + t * cv_se,
        z_full_cv: (cv - full.p12_predicted) / cv_se,
        z_full_cv_disc: (cv - large.p12_predicted_disc) / cv_se,
        pairs: pairs_compared,
        same_final: outcomes.same_final,
        agreement: w.p,
        agreement_lo: w.lo,
        agreement_hi: w.hi,
        only_full_d2: only_full,
        only_reduced_d2: only_reduced,
        mcnemar_p: mcnemar_exact(only_full, only_reduced),
        offset_full: o.off_a.mean(),
        offset_full_se: o.off_a.se(),
        offset_full_sd: o.off_a.sd(),
        offset_reduced: o.off_b.mean(),
        offset_reduced_se: o.off_b.se(),
        offset_reduced_sd: o.off_b.sd(),
        dtau: o.dtau.mean(),
        dtau_se: o.dtau.se(),
        lw_drift_max: o.lw,
        track_position_max: o.tp,
        track_spin_max: o.ts,
        full_failed: full.n_failed,
    })
}

/// The overturn-time offsets (in units of ε) of both runs, their first-transition
/// differences, and the full run's largest drift and tracking errors, over every pair.
struct Offsets {
    off_a: MeanSpread,
    off_b: MeanSpread,
    dtau: MeanSpread,
    lw: f64,
    tp: f64,
    ts: f64,
}

impl Offsets {
    /// Of the pairs `pairs` at ε = `eps`.
    fn of(pairs: &Pairs<'_>, eps: f64) -> Self {
        let (mut off_a, mut off_b, mut dtau) = (
            MeanSpread::default(),
            MeanSpread::default(),
            MeanSpread::default(),
        );
        let (mut lw, mut tp, mut ts) = (0.0f64, 0.0f64, 0.0f64);
        for (x, y) in pairs.all() {
            lw = lw.max(x.lw_drift.unwrap_or(0.0));
            tp = tp.max(x.track_position.unwrap_or(0.0));
            ts = ts.max(x.track_spin.unwrap_or(0.0));
            let offset = |s: &CaptureSample| Some((s.tau_first? - s.tau_star?) / eps);
            if let Some(o) = offset(x) {
                off_a.push(o);
            }
            if let Some(o) = offset(y) {
                off_b.push(o);
            }
            if let (Some(tx), Some(ty)) = (x.tau_first, y.tau_first) {
                dtau.push((tx - ty) / eps);
            }
        }
        Offsets {
            off_a,
            off_b,
            dtau,
            lw,
            tp,
            ts,
        }
    }
}

/// The mean of D = 1[full in D2] − 1[reduced in D2] over the compared pairs, its standard
/// error and degrees of freedom: the replicate mean over the `replicas` of the starts (sample i
/// is in replica i mod R; i.i.d. pairs for random starts), the error at least √(q̃/pairs).
fn paired_difference(
    pairs: &Pairs<'_>,
    replicas: Option<u32>,
    outcomes: &crate::ensemble::PairedOutcomes,
) -> (f64, f64, u32) {
    let (pairs_compared, only_full, only_reduced) =
        (outcomes.compared, outcomes.only_a_d2, outcomes.only_b_d2);
    let groups = replicas.unwrap_or(1).max(1) as usize;
    let (d_mean, d_se, df) = if groups > 1 {
        // Per replica: (sum of D, pairs).
        let mut d_groups = vec![(0i64, 0usize); groups];
        for p in pairs.compared() {
            let g = &mut d_groups[(p.a.index % groups as u64) as usize];
            g.0 += i64::from(p.d());
            g.1 += 1;
        }
        let means: Vec<f64> = d_groups
            .iter()
            .filter(|g| g.1 > 0)
            .map(|g| g.0 as f64 / g.1 as f64)
            .collect();
        let r = replicated(&means);
        (r.p, r.se, (means.len().max(2) - 1) as u32)
    } else {
        let mut m = MeanSpread::default();
        for p in pairs.compared() {
            m.push(f64::from(p.d()));
        }
        (m.mean(), m.se(), (pairs_compared.max(2) - 1) as u32)
    };
    // A replicate variance from a few discordances can be zero: the standard error of D is at
    // least √(q̃/pairs), Var(D) ≤ q (the discordance rate) with q̃ = (b + c + 2)/(pairs + 4)
    // (two pseudo-discordances, as in the Agresti–Coull interval).
    let q = (only_full + only_reduced + 2) as f64 / (pairs_compared + 4) as f64;
    (
        d_mean,
        d_se.max((q / pairs_compared.max(1) as f64).sqrt()),
        df,
    )
}

/// Writes `out/evidence.csv`.
pub fn write_table(
    rows: &[EvidenceRow],
    out: &Path,
    prov: &Provenance,
) -> Result<PathBuf, OutputError> {
    let path = out.join("evidence.csv");
    prov.write_table(&path, rows)?;
    Ok(path)
}

/// The unit of every column.
mod columns {
    use super::EvidenceRow;
    use crate::output::units::*;

    impl crate::output::Row for EvidenceRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("engine", LABEL),
            ("case", LABEL),
            ("k", COUNT),
            ("full_dt", TIME),
            ("n", COUNT),
            ("interval", LABEL),
            ("p12_theory", PROBABILITY),
            ("p12_theory_disc", PROBABILITY),
            ("p12_full", PROBABILITY),
            ("p12_full_lo", PROBABILITY),
            ("p12_full_hi", PROBABILITY),
            ("z_full", STANDARD_ERRORS),
            ("z_full_disc", STANDARD_ERRORS),
            ("p12_reduced", PROBABILITY),
            ("p12_reduced_lo", PROBABILITY),
            ("p12_reduced_hi", PROBABILITY),
            ("z_reduced", STANDARD_ERRORS),
            ("n_large", COUNT),
            ("p12_reduced_large", PROBABILITY),
            ("p12_reduced_large_lo", PROBABILITY),
            ("p12_reduced_large_hi", PROBABILITY),
            ("d_mean", DIMENSIONLESS),
            ("d_se", DIMENSIONLESS),
            ("p12_full_cv", PROBABILITY),
            ("p12_full_cv_lo", PROBABILITY),
            ("p12_full_cv_hi", PROBABILITY),
            ("z_full_cv", STANDARD_ERRORS),
            ("z_full_cv_disc", STANDARD_ERRORS),
            ("pairs", COUNT),
            ("same_final", COUNT),
            ("agreement", PROBABILITY),
            ("agreement_lo", PROBABILITY),
            ("agreement_hi", PROBABILITY),
            ("only_full_d2", COUNT),
            ("only_reduced_d2", COUNT),
            ("mcnemar_p", PROBABILITY),
            ("offset_full", SLOW_TIME_IN_EPS),
            ("offset_full_se", SLOW_TIME_IN_EPS),
            ("offset_full_sd", SLOW_TIME_IN_EPS),
            ("offset_reduced", SLOW_TIME_IN_EPS),
            ("offset_reduced_se", SLOW_TIME_IN_EPS),
            ("offset_reduced_sd", SLOW_TIME_IN_EPS),
            ("dtau", SLOW_TIME_IN_EPS),
            ("dtau_se", SLOW_TIME_IN_EPS),
            ("lw_drift_max", RELATIVE),
            ("track_position_max", LENGTH),
            ("track_spin_max", RELATIVE),
            ("full_failed", COUNT),
        ];
    }
}

/// The row as the command line prints it.
impl std::fmt::Display for EvidenceRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = self;
        write!(
            f,
            "{} (Case {}{}), ε = {:e}, N = {}: {} {:.4} [{:.4}, {:.4}] (control variate {:.4} [{:.4}, {:.4}]), reduced {:.4} [{:.4}, {:.4}] (N = {}), formula {:.4} (disc {:.4}); same final domain {}/{}, McNemar p = {:.3} ({} vs {}); τ offset {} {:+.2} ± {:.2} ε, reduced {:+.2} ± {:.2} ε",
            r.body,
            r.case,
            if r.k > 0 { format!(", k = {}", r.k) } else { String::new() },
            r.epsilon,
            r.n,
            r.engine,
            r.p12_full,
            r.p12_full_lo,
            r.p12_full_hi,
            r.p12_full_cv,
            r.p12_full_cv_lo,
            r.p12_full_cv_hi,
            r.p12_reduced_large,
            r.p12_reduced_large_lo,
            r.p12_reduced_large_hi,
            r.n_large,
            r.p12_theory,
            r.p12_theory_disc,
            r.same_final,
            r.pairs,
            r.mcnemar_p,
            r.only_full_d2,
            r.only_reduced_d2,
            r.engine,
            r.offset_full,
            r.offset_full_se,
            r.offset_reduced,
            r.offset_reduced_se
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensemble::agreement::paired;
    use crate::ensemble::{measure, Engine, EnsembleOptions, Sampling};
    use crate::output::write_csv;
    use crate::rigid_body::Domain;

    /// The evidence row's paired columns and the paired table's agreement are the same numbers
    /// for the same samples, failed runs included: 16 batched starts of the symmetric body as
    /// the reduced run, the same with the engine set to rapier as the rapier run, and in them
    /// a start where both runs failed, one where only rapier failed, one where only the
    /// reduced model failed and one that rapier ends elsewhere.
    #[test]
    fn the_evidence_and_the_paired_table_count_the_same_pairs() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("bodies/symmetric.toml");
        let body = crate::body::load(&path).unwrap();
        let opts = EnsembleOptions::default()
            .with_samples(16)
            .unwrap()
            .with_eps(2e-2)
            .unwrap()
            .with_engine(Engine::Batch)
            .with_sampling(Sampling::sobol(4).unwrap());
        let (mut reduced, summary) = measure(&body, &opts, &|_| {}).unwrap();
        assert!(reduced.iter().all(|s| s.final_domain.is_some()));
        let mut rapier = reduced.clone();
        for s in &mut rapier {
            s.engine = Engine::Rapier;
        }
        let fail = |s: &mut CaptureSample| {
            s.final_domain = None;
            s.failure = Some("world-L drift beyond the guard".into());
        };
        fail(&mut rapier[0]);
        fail(&mut reduced[0]);
        fail(&mut rapier[1]);
        fail(&mut reduced[2]);
        rapier[3].final_domain = Some(match rapier[3].final_domain {
            Some(Domain::D2) => Domain::D3,
            _ => Domain::D2,
        });
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, summary: &CaptureSummary, samples: &[CaptureSample]| {
            let d = dir.path().join(name);
            std::fs::create_dir(&d).unwrap();
            write_csv(
                &d.join("symmetric_capture.csv"),
                std::slice::from_ref(summary),
            )
            .unwrap();
            write_csv(&d.join("symmetric_capture_samples.csv"), samples).unwrap();
            d
        };
        let rapier_summary = CaptureSummary {
            engine: Engine::Rapier,
            n: 14,
            n_failed: 2,
            ..summary.clone()
        };
        let rapier_dir = write("rapier", &rapier_summary, &rapier);
        let reduced_dir = write("reduced", &summary, &reduced);
        let large_dir = write("large", &summary, &reduced);
        let ev = evidence_row("symmetric", &rapier_dir, &reduced_dir, &large_dir).unwrap();
        let ag = paired("symmetric", &rapier, &reduced).unwrap();
        assert_eq!((ev.pairs, ag.n, ag.left_out), (13, 13, 3));
        assert_eq!(ev.n + ev.full_failed - ev.pairs, ag.left_out);
        assert_eq!((ev.same_final, ag.same_final), (12, 12));
        assert_eq!(
            (ev.agreement, ev.agreement_lo, ev.agreement_hi),
            (ag.same_final_fraction, ag.same_final_lo, ag.same_final_hi)
        );
        let o = Pairs::new(&rapier, &reduced).unwrap().outcomes();
        assert_eq!(
            (ev.only_full_d2, ev.only_reduced_d2),
            (o.only_a_d2, o.only_b_d2)
        );
        assert_eq!(o.only_a_d2 + o.only_b_d2, 1);
        assert_eq!(ev.mcnemar_p, mcnemar_exact(o.only_a_d2, o.only_b_d2));
        // The paired table's D2 fractions are over the same pairs: their difference is the
        // discordance balance.
        let balance = (o.only_a_d2 as f64 - o.only_b_d2 as f64) / ag.n as f64;
        assert!((ag.p12_first - ag.p12_second - balance).abs() < 1e-15);
        reads_as_a_table_of_before_the_engine_column(&ev);
    }

    /// `row` written as a table of before the MuJoCo engine (the full columns named `rapier`,
    /// no `engine` column) reads back as itself with the engine rapier.
    fn reads_as_a_table_of_before_the_engine_column(row: &EvidenceRow) {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(row).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header = r.headers().unwrap().clone();
        let record = r.records().next().unwrap().unwrap();
        let engine = header.iter().position(|h| h == "engine").unwrap();
        let old_name = |h: &str| h.replace("full", "rapier").replace("rapier_dt", "full_dt");
        let mut old = csv::Writer::from_writer(Vec::new());
        let keep = |rec: &csv::StringRecord| -> Vec<String> {
            rec.iter()
                .enumerate()
                .filter(|(i, _)| *i != engine)
                .map(|(_, v)| v.to_owned())
                .collect()
        };
        let names: Vec<String> = keep(&header).iter().map(|h| old_name(h)).collect();
        assert!(names.iter().any(|h| h == "p12_rapier_cv") && names.iter().any(|h| h == "full_dt"));
        old.write_record(&names).unwrap();
        old.write_record(keep(&record)).unwrap();
        let old_text = old.into_inner().unwrap();
        let back: EvidenceRow = csv::Reader::from_reader(old_text.as_slice())
            .deserialize()
            .next()
            .unwrap()
            .unwrap();
        assert_eq!(back.engine, "rapier");
        let with_engine = EvidenceRow {
            engine: row.engine.clone(),
            ..back
        };
        // NaN columns (none here: every figure of the pairs is defined) would not compare equal.
        assert_eq!(&with_engine, row);
    }
}
