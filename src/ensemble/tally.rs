//! Folding an ensemble's samples into its summary, one sample at a time in index order: the
//! domain changes of a sample (`Passes`), the counts and sums (`Tally`), the measured
//! fractions with their intervals (`Measured`); the summary row itself is made with the engines' set-up.

use super::rows::CaptureSample;
use super::starts::Sampling;
use super::stats::{binomial_se, replicated, wilson, z_score, MeanSpread};
use crate::rigid_body::Domain;

/// A sample's domain changes: the first (τ, domain entered), the last τ, how many.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Passes {
    pub(crate) first: Option<(f64, Domain)>,
    pub(crate) tau_last: Option<f64>,
    pub(crate) count: usize,
}

impl Passes {
    pub(crate) fn of(transitions: &[crate::reduced::Transition]) -> Self {
        Passes {
            first: transitions.first().map(|t| (t.tau, t.to)),
            tau_last: transitions.last().map(|t| t.tau),
            count: transitions.len(),
        }
    }
}

/// What the summary needs of the samples, folded one sample at a time.
#[derive(Debug, Clone)]
pub(crate) struct Tally {
    pub(crate) sampling: Sampling,
    pub(crate) n: usize,
    pub(crate) failed: usize,
    pub(crate) d2: usize,
    pub(crate) d3: usize,
    /// Per replica (one group for random sampling): samples counted, ending in D2, in D3.
    pub(crate) groups: Vec<[usize; 3]>,
    pub(crate) multiple: usize,
    pub(crate) first_failure: Option<String>,
    pub(crate) tau_first: MeanSpread,
    pub(crate) offset: MeanSpread,
    /// The offsets per replica (one group for random sampling).
    pub(crate) offset_groups: Vec<MeanSpread>,
    pub(crate) own_p12: MeanSpread,
    pub(crate) own_x: MeanSpread,
}

impl Tally {
    pub(crate) fn new(sampling: Sampling) -> Self {
        Tally {
            sampling,
            n: 0,
            failed: 0,
            d2: 0,
            d3: 0,
            groups: vec![[0; 3]; sampling.groups()],
            multiple: 0,
            first_failure: None,
            tau_first: MeanSpread::default(),
            offset: MeanSpread::default(),
            offset_groups: vec![MeanSpread::default(); sampling.groups()],
            own_p12: MeanSpread::default(),
            own_x: MeanSpread::default(),
        }
    }

    pub(crate) fn push(&mut self, s: &CaptureSample) {
        if self.first_failure.is_none() {
            self.first_failure = s.failure.clone();
        }
        if s.failure.is_some() || s.final_domain.is_none() {
            self.failed += 1;
            return;
        }
        self.n += 1;
        let group = &mut self.groups[self.sampling.group_of(s.index)];
        group[0] += 1;
        match s.final_domain {
            Some(Domain::D2) => {
                self.d2 += 1;
                group[1] += 1;
            }
            Some(Domain::D3) => {
                self.d3 += 1;
                group[2] += 1;
            }
            _ => {}
        }
        if s.transitions > 1 {
            self.multiple += 1;
        }
        if let Some(t) = s.tau_first {
            self.tau_first.push(t);
            if let Some(star) = s.tau_star {
                self.offset.push(t - star);
                self.offset_groups[self.sampling.group_of(s.index)].push(t - star);
            }
        }
        if let Some(p) = s.p12_predicted {
            self.own_p12.push(p);
        }
        if let Some(x) = s.two_rho_over_theta {
            self.own_x.push(x);
        }
    }
}

/// A measured fraction: its estimate, the standard error its z-scores use, and its 95%
/// interval.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Measured {
    pub(crate) p: f64,
    pub(crate) se: f64,
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    /// Whether `se` is the binomial one at the prediction (random sampling) or the replicas'.
    pub(crate) binomial: bool,
    pub(crate) n: usize,
}

impl Measured {
    /// `count` of `tally.n` with its Wilson interval (random sampling), or the replicate mean
    /// of the replicas' column `col` with its Student-t interval (Sobol). Replicas without a
    /// counted sample (N < R, or every sample failed) are left out; when fewer than two remain,
    /// or all give the same fraction (all 0 or all 1, typically: a zero-width interval), the
    /// pooled count's Wilson interval is used instead, which says how far a fraction never
    /// contradicted in n samples may lie.
    pub(crate) fn of(tally: &Tally, count: usize, col: usize) -> Self {
        let groups: Vec<(usize, usize)> = tally.groups.iter().map(|g| (g[0], g[col])).collect();
        Self::from_counts(tally.sampling, tally.n, count, &groups)
    }

    /// As [`Measured::of`], from `count` of `n` and the replicas' (samples, count).
    pub(crate) fn from_counts(
        sampling: Sampling,
        n: usize,
        count: usize,
        groups: &[(usize, usize)],
    ) -> Self {
        let pooled = || {
            let w = wilson(count, n);
            Measured {
                p: w.p,
                se: binomial_se(w.p, n),
                lo: w.lo,
                hi: w.hi,
                binomial: true,
                n,
            }
        };
        if sampling == Sampling::Random {
            return pooled();
        }
        let fractions: Vec<f64> = groups
            .iter()
            .filter(|g| g.0 > 0)
            .map(|g| g.1 as f64 / g.0 as f64)
            .collect();
        if fractions.len() < 2 {
            return pooled();
        }
        let r = replicated(&fractions);
        if r.se > 0.0 {
            Measured {
                p: r.p,
                se: r.se,
                lo: r.lo,
                hi: r.hi,
                binomial: false,
                n,
            }
        } else {
            pooled()
        }
    }

    /// The interval's name in the summary.
    pub(crate) fn interval(&self) -> &'static str {
        if self.binomial {
            "wilson"
        } else {
            "student-t"
        }
    }

    /// Standard errors between the measurement and `pred`: binomial ones at `pred` for random
    /// sampling, the replicate standard error for Sobol.
    pub(crate) fn z(&self, pred: f64) -> f64 {
        if self.binomial {
            z_score(self.p, pred, self.n)
        } else if self.se > 0.0 {
            (self.p - pred) / self.se
        } else if self.p == pred {
            0.0
        } else {
            f64::INFINITY.copysign(self.p - pred)
        }
    }
}
