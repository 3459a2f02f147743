//! Itinerary ensembles: the starts of the disc integrated over [0, K] by a reduced engine
//! (batched RK4 or DOP853) or the rapier model, for any start domain and any S(τ), their final
//! domains, domain changes and crossing times against the itinerary the theory predicts
//! (docs/crossings.md, (C9), (C14), (C15)): at M and averaged over the starts' own itineraries.
//!
//! Where the paper's capture run ([`crate::ensemble::capture`]) covers one crossing out of D1 or D4, this
//! covers every start: a start in D2 or D3 that must leave, several crossings when S(τ) is not
//! monotone. The samples are the capture run's rows ([`CaptureSample`], the same code), so a
//! sample is a pure function of (seed, index) and the tables do not depend on the threads.
//!
//! ## References
//! - docs/crossings.md, (C9) (the next domains of any crossing), (C14) (domain changes),
//!   (C15) (the itinerary tree).

use crate::body::Body;
use crate::ensemble::capture::{Measured, Setup};
use crate::ensemble::rows::CaptureSample;
use crate::ensemble::stats::{replicate_mean, MeanSpread};
use crate::ensemble::{Engine, EnsembleError, EnsembleOptions};
use crate::mass_geometry::MassModel;
use crate::output::{OutputError, Provenance};
use crate::theory::itinerary::{itinerary_with, Itinerary};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

/// One predicted and measured probability of an itinerary ensemble.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ItineraryRow {
    /// Body name.
    pub body: String,
    /// Engine.
    pub engine: Engine,
    /// ε.
    pub epsilon: f64,
    /// Disc radius.
    pub delta: f64,
    /// Seed.
    pub seed: u64,
    /// `random` or `sobol`.
    pub sampling: String,
    /// Sobol replicas (empty for random sampling).
    pub replicas: Option<u32>,
    /// `wilson` (a binomial count) or `student-t` (over the replicas).
    pub interval: String,
    /// Samples counted (those that did not fail).
    pub n: usize,
    /// Samples stopped by a guard.
    pub n_failed: usize,
    /// What is counted: `final` (the domain at τ = K), `transitions` (domain changes in
    /// [0, K]), `first` (the domain entered at the first change) and `path` (first, then final
    /// domain); the last two only with several roots at M, every crossing of Case I (where the
    /// first domain entered is the capturing one).
    pub quantity: String,
    /// The value counted: a domain, a number of changes, or `D2>D4` for a path.
    pub outcome: String,
    /// The itinerary's probability at M.
    pub predicted: f64,
    /// The mean of every counted start's own itinerary probability: the theory for the disc.
    pub predicted_disc: f64,
    /// The measured fraction (random: count/n; sobol: the replicate mean).
    pub measured: f64,
    /// The standard error of the measured fraction.
    pub se: f64,
    /// Its 95% interval, lower end.
    pub lo: f64,
    /// The measured fraction's 95% interval, upper end.
    pub hi: f64,
    /// Standard errors from `predicted`.
    pub z: f64,
    /// Standard errors from `predicted_disc`.
    pub z_disc: f64,
}

/// The measured crossing times of an itinerary ensemble against each start's own roots.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OffsetRow {
    /// Body name.
    pub body: String,
    /// Engine.
    pub engine: Engine,
    /// ε.
    pub epsilon: f64,
    /// Disc radius.
    pub delta: f64,
    /// `first` (the first change against the first root) or `last` (the last change against
    /// the last root: with several roots of Case I, the last crossing).
    pub crossing: String,
    /// The root's τ at M.
    pub tau_predicted: f64,
    /// Starts counted (with a change and a root).
    pub n: usize,
    /// Mean of (τ measured − the start's own root)/ε.
    pub mean_offset: f64,
    /// Its standard error (over the replicas for Sobol starts).
    pub se: f64,
    /// 95% interval of the mean, lower end.
    pub lo: f64,
    /// 95% interval of the mean, upper end.
    pub hi: f64,
    /// Standard deviation of the offsets over the starts.
    pub sd: f64,
}

/// An itinerary ensemble: its samples and tables, and the itinerary at M.
#[derive(Debug, Clone)]
pub struct ItineraryRun {
    /// Every sample, in index order.
    pub samples: Vec<CaptureSample>,
    /// The probabilities, predicted and measured.
    pub rows: Vec<ItineraryRow>,
    /// The crossing times.
    pub offsets: Vec<OffsetRow>,
    /// The itinerary predicted at M.
    pub at_m: Itinerary,
}

/// The counts of one outcome, pooled and per replica, and its predicted probability summed
/// over the counted starts.
#[derive(Debug, Clone, Default)]
struct Count {
    total: usize,
    groups: Vec<usize>,
    predicted_sum: f64,
}

/// The (quantity, outcome) keys of a measured sample.
fn measured_keys(s: &CaptureSample, with_paths: bool) -> Vec<(String, String)> {
    let mut keys = Vec::with_capacity(4);
    if let Some(d) = s.final_domain {
        keys.push(("final".to_owned(), d.to_string()));
        keys.push(("transitions".to_owned(), s.transitions.to_string()));
        if with_paths {
            let first = s.first_into.map_or("none".to_owned(), |d| d.to_string());
            keys.push(("first".to_owned(), first.clone()));
            keys.push(("path".to_owned(), format!("{first}>{d}")));
        }
    }
    keys
}

/// The predicted probability of every (quantity, outcome) of an itinerary.
fn predicted(it: &Itinerary, with_paths: bool) -> BTreeMap<(String, String), f64> {
    let mut p: BTreeMap<(String, String), f64> = BTreeMap::new();
    for b in &it.branches {
        let fin = b.final_domain(it.start);
        let mut add =
            |q: &str, o: String| *p.entry((q.to_owned(), o)).or_default() += b.probability;
        add("final", fin.to_string());
        add("transitions", b.transitions.to_string());
        if with_paths {
            let first = b
                .domains
                .first()
                .map_or("none".to_owned(), |d| d.to_string());
            add("first", first.clone());
            add("path", format!("{first}>{fin}"));
        }
    }
    p
}

/// Whether every crossing of `it` is of Case I (one domain change each).
fn all_case_i(it: &Itinerary) -> bool {
    it.all_case_i()
}

/// The itinerary ensemble of `opts` on `body`: its samples (index order) and its tables. The
/// paper's probabilities are not needed, only a predicted crossing at M. `progress` gets the
/// number of samples done.
pub fn itinerary_ensemble(
    body: &Body,
    opts: &EnsembleOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<ItineraryRun, EnsembleError> {
    let eps = opts.checked(body)?;
    let model = MassModel::new(body)?;
    let setup = Setup::new(body, &model, eps, opts)?;
    setup.check_engine(opts)?;
    let mut samples = Vec::with_capacity(opts.samples);
    setup.compute(
        opts,
        0..opts.samples as u64,
        &AtomicUsize::new(0),
        progress,
        &mut |chunk| samples.extend_from_slice(chunk),
    )?;
    let at_m = crate::theory::itinerary::predict(&model, &body.initial_g())?;
    // Every counted start's own itinerary, in index order.
    let own: Vec<Option<Itinerary>> = samples
        .par_iter()
        .map(|s| -> Result<Option<Itinerary>, EnsembleError> {
            if s.final_domain.is_none() {
                return Ok(None);
            }
            let g0 = setup.starts.start(s.index)?.g0;
            Ok(Some(itinerary_with(&setup.predictor, &g0)?))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<_, _>>()?;
    let (rows, offsets) = fold(&setup, opts, &at_m, &samples, &own)?;
    Ok(ItineraryRun {
        samples,
        rows,
        offsets,
        at_m,
    })
}

/// The crossing-time offsets (τ measured − the start's own root)/ε of one crossing, pooled
/// and per replica.
type Offsets = (MeanSpread, Vec<MeanSpread>);

/// What the samples of an itinerary ensemble add up to, summed in index order.
struct Tally {
    /// The counts of every (quantity, outcome), measured and predicted.
    counts: BTreeMap<(String, String), Count>,
    /// Samples counted.
    n: usize,
    /// Samples stopped by a guard.
    failed: usize,
    /// Samples counted per replica.
    group_n: Vec<usize>,
    /// The offsets of the first change from the first root.
    first: Offsets,
    /// The offsets of the last change from the last root (with several of each).
    last: Offsets,
}

impl Tally {
    /// Nothing counted yet, with a zero count of every outcome the itinerary at M predicts.
    fn new(groups: usize, at_m: &Itinerary, with_paths: bool) -> Self {
        let mut counts = BTreeMap::new();
        for key in predicted(at_m, with_paths).into_keys() {
            counts.insert(key, Self::blank(groups));
        }
        Self {
            counts,
            n: 0,
            failed: 0,
            group_n: vec![0usize; groups],
            first: (MeanSpread::default(), vec![MeanSpread::default(); groups]),
            last: (MeanSpread::default(), vec![MeanSpread::default(); groups]),
        }
    }

    /// A zero count over `groups` replicas.
    fn blank(groups: usize) -> Count {
        Count {
            groups: vec![0; groups],
            ..Count::default()
        }
    }

    /// Counts the sample `s` of replica `g`, whose start's own itinerary is `it`: its
    /// outcomes, the outcomes its itinerary predicts, and its crossing times at ε.
    fn add(&mut self, s: &CaptureSample, it: &Itinerary, g: usize, eps: f64, with_paths: bool) {
        let groups = self.group_n.len();
        self.n += 1;
        self.group_n[g] += 1;
        for key in measured_keys(s, with_paths) {
            let c = self
                .counts
                .entry(key)
                .or_insert_with(|| Self::blank(groups));
            c.total += 1;
            c.groups[g] += 1;
        }
        for (key, p) in predicted(it, with_paths) {
            self.counts
                .entry(key)
                .or_insert_with(|| Self::blank(groups))
                .predicted_sum += p;
        }
        if let (Some(t), Some(r)) = (s.tau_first, it.roots.first()) {
            let x = (t - r.tau) / eps;
            self.first.0.push(x);
            self.first.1[g].push(x);
        }
        if let (Some(t), Some(r)) = (s.tau_last, it.roots.last()) {
            // The last change is the last crossing only when there were several.
            if it.roots.len() >= 2 && s.transitions >= 2 {
                let x = (t - r.tau) / eps;
                self.last.0.push(x);
                self.last.1[g].push(x);
            }
        }
    }
}

/// The tables of the samples (index order) and their starts' own itineraries (none for a
/// failed sample), summed in index order.
fn fold(
    setup: &Setup,
    opts: &EnsembleOptions,
    at_m: &Itinerary,
    samples: &[CaptureSample],
    own: &[Option<Itinerary>],
) -> Result<(Vec<ItineraryRow>, Vec<OffsetRow>), EnsembleError> {
    let sampling = opts.sampling;
    // First domains and paths say more than the final domain only with several crossings.
    let with_paths = at_m.roots.len() >= 2 && all_case_i(at_m);
    let mut tally = Tally::new(sampling.groups(), at_m, with_paths);
    for (s, it) in samples.iter().zip(own) {
        let Some(it) = it else {
            tally.failed += 1;
            continue;
        };
        tally.add(s, it, sampling.group_of(s.index), setup.eps, with_paths);
    }
    if tally.n == 0 {
        return Err(EnsembleError::AllSamplesFailed {
            n: tally.failed,
            first: samples
                .iter()
                .find_map(|s| s.failure.clone())
                .unwrap_or_default(),
        });
    }
    let offsets = offset_rows(setup, opts, at_m, &tally.first, &tally.last);
    let rows = probability_rows(setup, opts, &predicted(at_m, with_paths), tally);
    Ok((rows, offsets))
}

/// One row per counted (quantity, outcome) of `tally`: measured, predicted at M (`at_m_p`)
/// and predicted over the disc.
fn probability_rows(
    setup: &Setup,
    opts: &EnsembleOptions,
    at_m_p: &BTreeMap<(String, String), f64>,
    tally: Tally,
) -> Vec<ItineraryRow> {
    let sampling = opts.sampling;
    let (n, failed) = (tally.n, tally.failed);
    let group_n = &tally.group_n;
    tally
        .counts
        .into_iter()
        .map(|((quantity, outcome), c)| {
            let per: Vec<(usize, usize)> = group_n.iter().copied().zip(c.groups).collect();
            let m = Measured::from_counts(sampling, n, c.total, &per);
            let p = at_m_p
                .get(&(quantity.clone(), outcome.clone()))
                .copied()
                .unwrap_or(0.0);
            let p_disc = c.predicted_sum / n as f64;
            ItineraryRow {
                body: setup.body.name.clone(),
                engine: opts.engine,
                epsilon: setup.eps,
                delta: opts.delta,
                seed: opts.seed,
                sampling: sampling.label().to_owned(),
                replicas: sampling.replicas(),
                interval: m.interval().to_owned(),
                n,
                n_failed: failed,
                quantity,
                outcome,
                predicted: p,
                predicted_disc: p_disc,
                measured: m.p,
                se: m.se,
                lo: m.lo,
                hi: m.hi,
                z: m.z(p),
                z_disc: m.z(p_disc),
            }
        })
        .collect()
}

/// The offset rows: the first crossing against the first root at M, and with several roots
/// the last against the last; none for a crossing no start made.
fn offset_rows(
    setup: &Setup,
    opts: &EnsembleOptions,
    at_m: &Itinerary,
    first: &Offsets,
    last: &Offsets,
) -> Vec<OffsetRow> {
    let mut offsets = Vec::new();
    let mut offset_row = |name: &str, tau: f64, (all, groups): &Offsets| {
        if all.count() == 0 {
            return;
        }
        let (mean, se, q) = replicate_mean(all, groups, opts.sampling);
        offsets.push(OffsetRow {
            body: setup.body.name.clone(),
            engine: opts.engine,
            epsilon: setup.eps,
            delta: opts.delta,
            crossing: name.to_owned(),
            tau_predicted: tau,
            n: all.count(),
            mean_offset: mean,
            se,
            lo: mean - q * se,
            hi: mean + q * se,
            sd: all.sd(),
        });
    };
    if let Some(r) = at_m.roots.first() {
        offset_row("first", r.tau, first);
    }
    if at_m.roots.len() >= 2 {
        if let Some(r) = at_m.roots.last() {
            offset_row("last", r.tau, last);
        }
    }
    offsets
}

/// The row of (quantity, outcome) in `rows`, if it has one.
pub fn find<'a>(
    rows: &'a [ItineraryRow],
    quantity: &str,
    outcome: &str,
) -> Option<&'a ItineraryRow> {
    rows.iter()
        .find(|r| r.quantity == quantity && r.outcome == outcome)
}

/// Writes `<body>_itinerary.csv`, `<body>_itinerary_offsets.csv` and, given samples,
/// `<body>_itinerary_samples.csv` into `out`; returns the paths written.
pub fn write_tables(
    body: &str,
    samples: Option<&[CaptureSample]>,
    rows: &[ItineraryRow],
    offsets: &[OffsetRow],
    out: &Path,
    prov: &Provenance,
) -> Result<Vec<PathBuf>, OutputError> {
    let p1 = out.join(format!("{body}_itinerary.csv"));
    let p2 = out.join(format!("{body}_itinerary_offsets.csv"));
    prov.write_table(&p1, rows)?;
    prov.write_table(&p2, offsets)?;
    let mut files = vec![p1, p2];
    if let Some(samples) = samples {
        let p3 = out.join(format!("{body}_itinerary_samples.csv"));
        prov.write_table(&p3, samples)?;
        files.push(p3);
    }
    Ok(files)
}

/// The unit of every column of this module's tables.
mod columns {
    use super::{ItineraryRow, OffsetRow};
    use crate::output::units::*;

    impl crate::output::Row for ItineraryRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("engine", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("delta", DISC_RADIUS),
            ("seed", SEED),
            ("sampling", LABEL),
            ("replicas", COUNT),
            ("interval", LABEL),
            ("n", COUNT),
            ("n_failed", COUNT),
            ("quantity", LABEL),
            ("outcome", LABEL),
            ("predicted", PROBABILITY),
            ("predicted_disc", PROBABILITY),
            ("measured", PROBABILITY),
            ("se", PROBABILITY),
            ("lo", PROBABILITY),
            ("hi", PROBABILITY),
            ("z", STANDARD_ERRORS),
            ("z_disc", STANDARD_ERRORS),
        ];
    }

    impl crate::output::Row for OffsetRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("engine", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("delta", DISC_RADIUS),
            ("crossing", LABEL),
            ("tau_predicted", SLOW_TIME),
            ("n", COUNT),
            ("mean_offset", SLOW_TIME_IN_EPS),
            ("se", SLOW_TIME_IN_EPS),
            ("lo", SLOW_TIME_IN_EPS),
            ("hi", SLOW_TIME_IN_EPS),
            ("sd", SLOW_TIME_IN_EPS),
        ];
    }
}

/// The row as the command line prints it.
impl std::fmt::Display for ItineraryRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = self;
        write!(
            f,
            "  {:<11} {:<6} measured {:.4} [{:.4}, {:.4}]   predicted at M {:.4} (z {:+.2}), over the disc {:.4} (z {:+.2})",
            r.quantity, r.outcome, r.measured, r.lo, r.hi, r.predicted, r.z, r.predicted_disc, r.z_disc
        )
    }
}

/// The row as the command line prints it.
impl std::fmt::Display for OffsetRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let o = self;
        write!(
            f,
            "  {} crossing: τ at M {:.6}; mean offset {:+.3} ε ± {:.3} ε (se), sd {:.2} ε, {} starts",
            o.crossing, o.tau_predicted, o.mean_offset, o.se, o.sd, o.n
        )
    }
}
