//! The statistics of an ensemble: fractions with their 95% Wilson intervals, binomial
//! z-scores, and one streaming mean and spread (folded in sample order, so any chunking of the
//! samples gives the same bits).
//!
//! ## References
//! - E. B. Wilson, "Probable inference, the law of succession, and statistical inference",
//!   J. Am. Stat. Assoc. 22 (1927) 209–212.
//! - B. P. Welford, "Note on a method for calculating corrected sums of squares and products",
//!   Technometrics 4 (1962) 419–420.

/// z of a two-sided 95% interval.
pub const Z95: f64 = 1.959_963_984_540_054;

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

/// Welford's running mean and variance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MeanSpread {
    n: usize,
    mean: f64,
    m2: f64,
}

impl MeanSpread {
    /// Folds in one value.
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Values folded in.
    pub fn count(&self) -> usize {
        self.n
    }

    /// The mean (NaN without values).
    pub fn mean(&self) -> f64 {
        if self.n > 0 {
            self.mean
        } else {
            f64::NAN
        }
    }

    /// The sample standard deviation (NaN with fewer than two values).
    pub fn sd(&self) -> f64 {
        if self.n > 1 {
            (self.m2 / (self.n - 1) as f64).sqrt()
        } else {
            f64::NAN
        }
    }

    /// The standard error of the mean, sd/√n.
    pub fn se(&self) -> f64 {
        self.sd() / (self.n as f64).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wilson's interval against its closed form evaluated separately (Python, z = 1.959964):
    /// 30 of 100 → [0.218949, 0.395849] (the textbook [0.219, 0.396]); 0 of 20 → [0, 0.161125];
    /// the tolerance is the digits kept.
    const WILSON_TOL: f64 = 5e-6;

    /// The running mean and spread against the two-pass formulas on values whose exact mean
    /// and variance are known: 1e8 + {0, 1, …, 9} has mean 1e8 + 4.5 and variance 55/6; the
    /// tolerance is a few ulps of 1e8 (a naive sum of squares would lose every digit here).
    const MEAN_SPREAD_TOL: f64 = 1e-7;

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

    #[test]
    fn mean_spread_is_exact_on_shifted_integers() {
        let mut m = MeanSpread::default();
        for k in 0..10 {
            m.push(1e8 + f64::from(k));
        }
        assert_eq!(m.count(), 10);
        assert!((m.mean() - (1e8 + 4.5)).abs() < MEAN_SPREAD_TOL);
        assert!((m.sd() - (55.0f64 / 6.0).sqrt()).abs() < MEAN_SPREAD_TOL);
        assert!((m.se() - (55.0f64 / 60.0).sqrt()).abs() < MEAN_SPREAD_TOL);
        assert!(MeanSpread::default().mean().is_nan());
    }
}
