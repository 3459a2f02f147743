//! Sample-by-sample agreement of two ensembles run on the same starts (same seed, δ and N),
//! e.g. the rapier and the reduced model.
//!
//! [`Pairs`] is the one definition of which pairs of samples are compared and how their
//! outcomes are counted ([`PairedOutcomes`]); the paired table ([`paired`]) and the evidence
//! table (`studies::evidence::rows::evidence_row`) both count with it.
//!
//! The agreement's interval is Wilson's whatever the sampling of the starts: disagreements are
//! rare events, which the strata of a Sobol net do not resolve, and the replicate interval of
//! fractions that are all 1 would have zero width.

use super::stats::{wilson, Fraction};
use super::{CaptureSample, EnsembleError};
use crate::rigid_body::Domain;

/// Two ensembles' samples on the same starts, pair by pair: the one definition of a compared
/// pair.
///
/// **A pair is compared only when both runs ended in a domain** (`final_domain` is some on both
/// sides). A run that failed (stopped by a guard: a failed step, a non-finite state, a drift
/// beyond its limit) has no outcome, so there is nothing to agree or disagree with: counting two
/// failures as agreeing would inflate the agreement (and counting a failure as "not in D2" would
/// bias the D2 fractions and the discordances), and the capture fractions already leave failed
/// samples out. The pairs left out (at least one run failed) are counted
/// ([`PairedOutcomes::left_out`]), not hidden.
///
/// Every count of [`PairedOutcomes`] is over the compared pairs, the same first transition too:
/// a start with no transition in either run (`first_into` none on both, both ended) is an
/// agreement, both runs stayed in the start domain.
///
/// Construction refuses ensembles that are not on the same starts
/// ([`EnsembleError::NotPaired`]: not as many samples, or a sample's index or start differs).
#[derive(Debug, Clone, Copy)]
pub struct Pairs<'s> {
    a: &'s [CaptureSample],
    b: &'s [CaptureSample],
}

/// A compared pair: both runs ended in a domain.
#[derive(Debug, Clone, Copy)]
pub struct Pair<'s> {
    /// The first ensemble's sample.
    pub a: &'s CaptureSample,
    /// The second ensemble's sample.
    pub b: &'s CaptureSample,
    /// The first's final domain.
    pub final_a: Domain,
    /// The second's final domain.
    pub final_b: Domain,
}

impl Pair<'_> {
    /// D = 1[a ends in D2] − 1[b ends in D2]: −1, 0 or 1.
    pub fn d(&self) -> i8 {
        i8::from(self.final_a == Domain::D2) - i8::from(self.final_b == Domain::D2)
    }
}

/// The counts of [`Pairs`]: all over the compared pairs (both runs ended in a domain).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PairedOutcomes {
    /// Pairs of samples (starts).
    pub starts: usize,
    /// Pairs compared: both runs ended in a domain.
    pub compared: usize,
    /// Pairs left out: at least one run failed (`starts − compared`).
    pub left_out: usize,
    /// Compared pairs with the same final domain.
    pub same_final: usize,
    /// Compared pairs whose first transition enters the same domain (or neither has one).
    pub same_first: usize,
    /// Compared pairs whose first sample ends in D2.
    pub d2_a: usize,
    /// Compared pairs whose second sample ends in D2.
    pub d2_b: usize,
    /// Compared pairs that end in D2 by the first run only (McNemar's b).
    pub only_a_d2: usize,
    /// Compared pairs that end in D2 by the second run only (McNemar's c).
    pub only_b_d2: usize,
}

impl PairedOutcomes {
    /// same_final/compared with its 95% Wilson interval (NaN in [0, 1] without a compared
    /// pair).
    pub fn same_final_fraction(&self) -> Fraction {
        wilson(self.same_final, self.compared)
    }
}

impl<'s> Pairs<'s> {
    /// The pairs of `a` and `b`, or [`EnsembleError::NotPaired`] when they are not on the same
    /// starts (same length, and sample by sample the same index, l₀ and L₀).
    pub fn new(a: &'s [CaptureSample], b: &'s [CaptureSample]) -> Result<Self, EnsembleError> {
        if a.len() != b.len()
            || a.iter()
                .zip(b)
                .any(|(x, y)| x.index != y.index || x.l0 != y.l0 || x.big_l0 != y.big_l0)
        {
            return Err(EnsembleError::NotPaired);
        }
        Ok(Pairs { a, b })
    }

    /// Every pair of samples, compared or not.
    pub fn all(&self) -> impl Iterator<Item = (&'s CaptureSample, &'s CaptureSample)> + 's {
        self.a.iter().zip(self.b)
    }

    /// The compared pairs: those where both runs ended in a domain.
    pub fn compared(&self) -> impl Iterator<Item = Pair<'s>> + 's {
        self.all().filter_map(|(a, b)| {
            Some(Pair {
                a,
                b,
                final_a: a.final_domain?,
                final_b: b.final_domain?,
            })
        })
    }

    /// The counts over the compared pairs.
    pub fn outcomes(&self) -> PairedOutcomes {
        let mut o = PairedOutcomes {
            starts: self.a.len(),
            ..PairedOutcomes::default()
        };
        for p in self.compared() {
            let (da, db) = (p.final_a == Domain::D2, p.final_b == Domain::D2);
            o.compared += 1;
            o.same_final += usize::from(p.final_a == p.final_b);
            o.same_first += usize::from(p.a.first_into == p.b.first_into);
            o.d2_a += usize::from(da);
            o.d2_b += usize::from(db);
            o.only_a_d2 += usize::from(da && !db);
            o.only_b_d2 += usize::from(db && !da);
        }
        o.left_out = o.starts - o.compared;
        o
    }
}

/// Sample-by-sample agreement of two ensembles on the same starts (same seed, δ, N): a row of
/// the paired table `<body>_capture_paired.csv`. Its counts and fractions are over the compared
/// pairs of [`Pairs`] (both runs ended in a domain).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Agreement {
    /// Body name.
    pub body: String,
    /// ε.
    pub epsilon: f64,
    /// Pairs compared: the starts where both runs ended in a domain (a pair with a failed run
    /// is left out, see [`Pairs`]).
    pub n: usize,
    /// Compared pairs with the same final domain.
    pub same_final: usize,
    /// Compared pairs whose first transition enters the same domain (or neither has one).
    pub same_first: usize,
    /// same_final/n with its 95% Wilson interval.
    pub same_final_fraction: f64,
    /// Lower end.
    pub same_final_lo: f64,
    /// Upper end.
    pub same_final_hi: f64,
    /// Fraction of the compared pairs whose first sample ends in D2.
    pub p12_first: f64,
    /// The same for the second sample.
    pub p12_second: f64,
    /// Mean |Δτ| of the first transitions where both have one (a failed run's first transition,
    /// made before it was stopped, is a measured crossing: these pairs need no final domain).
    pub mean_abs_dtau_first: f64,
    /// Pairs left out: at least one run failed (not a column of the table: the starts less
    /// `n`).
    #[serde(skip_serializing)]
    pub left_out: usize,
}

/// Compares two ensembles run on the same starts, sample by sample (the pairs of [`Pairs`]).
pub fn paired(
    body: &str,
    a: &[CaptureSample],
    b: &[CaptureSample],
) -> Result<Agreement, EnsembleError> {
    let pairs = Pairs::new(a, b)?;
    let o = pairs.outcomes();
    let dts: Vec<f64> = pairs
        .all()
        .filter_map(|(x, y)| Some((x.tau_first? - y.tau_first?).abs()))
        .collect();
    let w = o.same_final_fraction();
    let fraction = |count: usize| count as f64 / o.compared.max(1) as f64;
    Ok(Agreement {
        body: body.to_owned(),
        epsilon: a.first().map_or(f64::NAN, |x| x.epsilon),
        n: o.compared,
        left_out: o.left_out,
        same_final: o.same_final,
        same_first: o.same_first,
        same_final_fraction: w.p,
        same_final_lo: w.lo,
        same_final_hi: w.hi,
        p12_first: fraction(o.d2_a),
        p12_second: fraction(o.d2_b),
        mean_abs_dtau_first: dts.iter().sum::<f64>() / dts.len().max(1) as f64,
    })
}

/// The unit of every column of the agreement table.
mod columns {
    use super::Agreement;
    use crate::output::units::*;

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

/// The agreement as the command line prints it, beside `reduced`, the reduced model's summary
/// on the same starts (the first ensemble's).
impl Agreement {
    /// The line: same final domain and first transition over the compared pairs, both D2
    /// fractions, the mean |Δτ|, and the pairs left out.
    pub fn describe(&self, reduced: &crate::ensemble::CaptureSummary) -> String {
        format!(
            "paired with the reduced model: same final domain {}/{} ({:.4} [{:.4}, {:.4}]), same first transition {}/{}; D2 fraction reduced {:.4} [{:.4}, {:.4}], full {:.4}; mean |Δτ| of the first transitions {:.2e}{}",
            self.same_final,
            self.n,
            self.same_final_fraction,
            self.same_final_lo,
            self.same_final_hi,
            self.same_first,
            self.n,
            self.p12_first,
            reduced.p12_lo,
            reduced.p12_hi,
            self.p12_second,
            self.mean_abs_dtau_first,
            if self.left_out > 0 {
                format!("; {} pairs left out (a run ended in no domain)", self.left_out)
            } else {
                String::new()
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensemble::Engine;

    /// A sample of start `index` that first crosses into `d` at τ and ends there.
    fn sample(index: u64, d: Domain, tau: f64) -> CaptureSample {
        CaptureSample {
            epsilon: 1e-3,
            spin_scale: 1.0,
            engine: Engine::Reduced,
            index,
            l0: index as f64,
            big_l0: 0.1,
            tau_first: Some(tau),
            first_into: Some(d),
            transitions: 1,
            tau_last: Some(tau),
            final_domain: Some(d),
            failure: None,
            tau_star: None,
            two_rho_over_theta: None,
            p12_predicted: None,
            lw_drift: None,
            track_position: None,
            track_spin: None,
        }
    }

    /// The sample stopped by a guard (after its first transition): no final domain.
    fn failed(mut s: CaptureSample) -> CaptureSample {
        s.final_domain = None;
        s.failure = Some("world-L drift beyond the guard".into());
        s
    }

    #[test]
    fn agreement_counts_matching_outcomes_and_refuses_unpaired_ensembles() {
        let a = vec![
            sample(0, Domain::D2, 0.5),
            sample(1, Domain::D3, 0.5),
            sample(2, Domain::D2, 0.5),
        ];
        let mut b = a.clone();
        b[1] = sample(1, Domain::D2, 0.6);
        b[2].tau_first = Some(0.7);
        let ag = paired("x", &a, &b).unwrap();
        assert_eq!((ag.n, ag.same_final, ag.same_first), (3, 2, 2));
        assert!((ag.p12_first - 2.0 / 3.0).abs() < 1e-15 && (ag.p12_second - 1.0).abs() < 1e-15);
        assert!((ag.mean_abs_dtau_first - 0.1).abs() < 1e-12);
        b[0].l0 = 9.0;
        assert!(matches!(paired("x", &a, &b), Err(EnsembleError::NotPaired)));
        assert!(matches!(
            paired("x", &a, &b[..2]),
            Err(EnsembleError::NotPaired)
        ));
        assert!(matches!(Pairs::new(&a, &b), Err(EnsembleError::NotPaired)));
    }

    /// Two failed runs of a start are not an agreement: the pair is left out (counted), and
    /// neither the agreement nor the D2 fractions count it.
    #[test]
    fn pairs_where_both_runs_failed_are_left_out() {
        let a = vec![
            sample(0, Domain::D2, 0.5),
            failed(sample(1, Domain::D3, 0.5)),
            sample(2, Domain::D3, 0.5),
            failed(sample(3, Domain::D2, 0.5)),
        ];
        let mut b = a.clone();
        b[2] = sample(2, Domain::D2, 0.5);
        let o = Pairs::new(&a, &b).unwrap().outcomes();
        assert_eq!(
            o,
            PairedOutcomes {
                starts: 4,
                compared: 2,
                left_out: 2,
                same_final: 1,
                same_first: 1,
                d2_a: 1,
                d2_b: 2,
                only_a_d2: 0,
                only_b_d2: 1,
            }
        );
        let ag = paired("x", &a, &b).unwrap();
        assert_eq!(
            (ag.n, ag.left_out, ag.same_final, ag.same_first),
            (2, 2, 1, 1)
        );
        assert_eq!(ag.same_final_fraction, 0.5);
        let w = wilson(1, 2);
        assert_eq!((ag.same_final_lo, ag.same_final_hi), (w.lo, w.hi));
        assert_eq!((ag.p12_first, ag.p12_second), (0.5, 1.0));
        // Every pair failed: nothing compared, no agreement (NaN), not 1.
        let (fa, fb): (Vec<_>, Vec<_>) = a
            .iter()
            .map(|s| (failed(s.clone()), failed(s.clone())))
            .unzip();
        let ag = paired("x", &fa, &fb).unwrap();
        assert_eq!(
            (ag.n, ag.left_out, ag.same_final, ag.same_first),
            (0, 4, 0, 0)
        );
        assert!(ag.same_final_fraction.is_nan());
    }

    /// A pair where only one run ended in a domain is left out too: neither an agreement nor a
    /// discordance (a failure is not "elsewhere than D2").
    #[test]
    fn pairs_where_one_run_failed_are_left_out() {
        let a = vec![
            sample(0, Domain::D2, 0.5),
            failed(sample(1, Domain::D3, 0.5)),
            sample(2, Domain::D2, 0.5),
        ];
        let mut b = a.clone();
        b[1] = sample(1, Domain::D2, 0.5);
        b[2] = failed(sample(2, Domain::D2, 0.5));
        let pairs = Pairs::new(&a, &b).unwrap();
        let o = pairs.outcomes();
        assert_eq!((o.starts, o.compared, o.left_out), (3, 1, 2));
        assert_eq!((o.same_final, o.same_first), (1, 1));
        assert_eq!((o.only_a_d2, o.only_b_d2), (0, 0));
        let compared: Vec<u64> = pairs.compared().map(|p| p.a.index).collect();
        assert_eq!(compared, [0]);
        let ag = paired("x", &a, &b).unwrap();
        assert_eq!((ag.n, ag.left_out, ag.same_final_fraction), (1, 2, 1.0));
        assert_eq!((ag.p12_first, ag.p12_second), (1.0, 1.0));
    }

    /// Neither run crossed (no first transition) and both ended where they started: the same
    /// first transition (none) and the same final domain, an agreement.
    #[test]
    fn pairs_that_both_stayed_agree() {
        let stay = |index: u64| CaptureSample {
            tau_first: None,
            first_into: None,
            transitions: 0,
            tau_last: None,
            ..sample(index, Domain::D1, 0.0)
        };
        let a = vec![stay(0), stay(1), sample(2, Domain::D2, 0.5)];
        let mut b = a.clone();
        b[1] = sample(1, Domain::D3, 0.5);
        let o = Pairs::new(&a, &b).unwrap().outcomes();
        assert_eq!((o.compared, o.left_out), (3, 0));
        assert_eq!((o.same_final, o.same_first), (2, 2));
        assert_eq!((o.d2_a, o.d2_b, o.only_a_d2, o.only_b_d2), (1, 1, 0, 0));
        let ag = paired("x", &a, &b).unwrap();
        assert_eq!((ag.n, ag.same_final, ag.same_first), (3, 2, 2));
        // Only start 2 has a first transition in both runs.
        assert_eq!(ag.mean_abs_dtau_first, 0.0);
    }
}
