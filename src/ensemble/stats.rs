//! The statistics of an ensemble: fractions with their 95% Wilson intervals (plain Monte
//! Carlo), replicate means with Student-t intervals (randomised quasi-Monte Carlo), binomial
//! z-scores, and one streaming mean and spread (folded in sample order, so any chunking of the
//! samples gives the same bits).
//!
//! The t and χ² distributions are evaluated for integer degrees of freedom: t by its finite
//! closed forms (Abramowitz & Stegun 26.7.3–4), χ² by the series of the regularised incomplete
//! gamma function (6.5.29; the closed form 26.4.4 for even ν checks it in the tests); both are
//! inverted by bisection.
//!
//! ## References
//! - M. Abramowitz, I. A. Stegun, "Handbook of Mathematical Functions", Dover (1965),
//!   26.4, 26.7, 6.5.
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
    /// Upper end of the 95% Wilson interval.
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
    // At 0 and n the ends are exactly 0 and 1 (center ∓ half would leave a rounding residue).
    Fraction {
        count,
        n,
        p,
        lo: if count == 0 {
            0.0
        } else {
            (center - half).max(0.0)
        },
        hi: if count == n {
            1.0
        } else {
            (center + half).min(1.0)
        },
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

/// The standard error a fraction's interval stands for: √(p̂(1 − p̂)/n) for a binomial count.
pub fn binomial_se(p: f64, n: usize) -> f64 {
    (p * (1.0 - p) / n as f64).sqrt()
}

/// A fraction estimated by the mean of R independent replicas, with its 95% Student-t
/// interval on R − 1 degrees of freedom (clamped to [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Replicated {
    /// The replicate mean.
    pub p: f64,
    /// Its standard error, sd/√R.
    pub se: f64,
    /// Lower end of the 95% interval.
    pub lo: f64,
    /// Upper end of the 95% interval.
    pub hi: f64,
    /// R.
    pub replicas: usize,
}

/// The replicate mean of `fractions` (one per replica, at least two) and its 95% Student-t
/// interval.
pub fn replicated(fractions: &[f64]) -> Replicated {
    let mut m = MeanSpread::default();
    for &f in fractions {
        m.push(f);
    }
    let r = fractions.len();
    let (p, se) = (m.mean(), m.se());
    let half = if r >= 2 {
        student_t_quantile(0.975, (r - 1) as u32) * se
    } else {
        f64::NAN
    };
    Replicated {
        p,
        se,
        lo: (p - half).max(0.0),
        hi: (p + half).min(1.0),
        replicas: r,
    }
}

/// P(|T| < t) for Student's t on `df` ≥ 1 degrees of freedom (A&S 26.7.3 for odd, 26.7.4 for
/// even ν: finite sums in θ = atan(t/√ν)).
fn student_t_central(t: f64, df: u32) -> f64 {
    let theta = (t.abs() / f64::from(df).sqrt()).atan();
    let (s, c) = theta.sin_cos();
    let c2 = c * c;
    if df % 2 == 1 {
        // (2/π)[θ + sinθ (cosθ + (2/3)cos³θ + … + (2·4…(ν−3))/(1·3…(ν−2)) cos^(ν−2)θ)]
        let mut sum = 0.0;
        if df > 1 {
            let mut term = c;
            sum = term;
            let mut k = 1u32;
            while 2 * k < df - 1 {
                term *= c2 * f64::from(2 * k) / f64::from(2 * k + 1);
                sum += term;
                k += 1;
            }
        }
        std::f64::consts::FRAC_2_PI * (theta + s * sum)
    } else {
        // sinθ [1 + (1/2)cos²θ + (1·3)/(2·4)cos⁴θ + … + (1·3…(ν−3))/(2·4…(ν−2)) cos^(ν−2)θ]
        let mut term = 1.0;
        let mut sum = 1.0;
        let mut k = 1u32;
        while 2 * k < df {
            term *= c2 * f64::from(2 * k - 1) / f64::from(2 * k);
            sum += term;
            k += 1;
        }
        s * sum
    }
}

/// The distribution function of Student's t on `df` ≥ 1 degrees of freedom.
pub fn student_t_cdf(t: f64, df: u32) -> f64 {
    let a = student_t_central(t, df);
    if t >= 0.0 {
        0.5 * (1.0 + a)
    } else {
        0.5 * (1.0 - a)
    }
}

/// The `p`-quantile (0.5 ≤ p < 1) of Student's t on `df` ≥ 1 degrees of freedom, by bisection
/// to the last bit.
pub fn student_t_quantile(p: f64, df: u32) -> f64 {
    invert_increasing(|t| student_t_cdf(t, df), p, 0.0)
}

/// The distribution function of χ² on `df` ≥ 1 degrees of freedom: the regularised lower
/// incomplete gamma P(ν/2, x/2) by its series (A&S 6.5.29), with Γ of the half-integer exact.
pub fn chi_square_cdf(x: f64, df: u32) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let a = 0.5 * f64::from(df);
    let y = 0.5 * x;
    // Far in the upper tail P = 1 to double precision (and the series would overflow).
    if y > a + 40.0 * a.sqrt() + 40.0 {
        return 1.0;
    }
    // ln Γ(a + 1) for a = ν/2: Γ(1) = 1, Γ(3/2) = √π/2, and Γ(z + 1) = zΓ(z).
    let mut ln_gamma = if df.is_multiple_of(2) {
        0.0
    } else {
        (0.5 * std::f64::consts::PI.sqrt()).ln()
    };
    let mut z = if df.is_multiple_of(2) { 1.0 } else { 1.5 };
    while z < a + 1.0 - 0.25 {
        ln_gamma += z.ln();
        z += 1.0;
    }
    // P(a, y) = y^a e^(−y)/Γ(a + 1) · Σ_n y^n/((a + 1)…(a + n)).
    let (mut term, mut sum, mut n) = (1.0, 1.0, 1.0);
    while term > sum * f64::EPSILON * 0.25 {
        term *= y / (a + n);
        sum += term;
        n += 1.0;
    }
    (a * y.ln() - y - ln_gamma).exp() * sum
}

/// The `p`-quantile (0 < p < 1) of χ² on `df` ≥ 1 degrees of freedom, by bisection.
pub fn chi_square_quantile(p: f64, df: u32) -> f64 {
    invert_increasing(|x| chi_square_cdf(x, df), p, 0.0)
}

/// The x ≥ `lo` where the increasing `f` reaches `p`: the upper end found by doubling, then
/// bisection until the bracket cannot shrink.
fn invert_increasing(f: impl Fn(f64) -> f64, p: f64, lo: f64) -> f64 {
    let (mut a, mut b) = (lo, lo + 1.0);
    while f(b) < p && b < 1e300 {
        a = b;
        b *= 2.0;
    }
    loop {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            return m;
        }
        if f(m) < p {
            a = m;
        } else {
            b = m;
        }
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

/// A mean with its standard error and the 95% quantile to multiply it by: over the replicas'
/// means (Student-t, R − 1 degrees of freedom) for Sobol starts with at least two non-empty
/// replicas, over the values (normal) otherwise. `all` holds every value, `groups` the same
/// per replica.
pub fn replicate_mean(
    all: &MeanSpread,
    groups: &[MeanSpread],
    sampling: super::Sampling,
) -> (f64, f64, f64) {
    let means: Vec<f64> = groups
        .iter()
        .filter(|g| g.count() > 0)
        .map(MeanSpread::mean)
        .collect();
    if sampling != super::Sampling::Random && means.len() >= 2 {
        let mut m = MeanSpread::default();
        for x in &means {
            m.push(*x);
        }
        let q = student_t_quantile(0.975, (means.len() - 1) as u32);
        (m.mean(), m.se(), q)
    } else {
        (all.mean(), all.se(), super::Z95)
    }
}

/// McNemar's exact test of paired binary outcomes: `b` pairs changed one way, `c` the other
/// (the concordant pairs do not enter). Under the hypothesis that both models give each
/// outcome with the same probability, b | b + c ~ Binomial(b + c, ½); the two-sided p-value
/// is min(1, 2·P(X ≤ min(b, c))), summed exactly in logarithms (1 when b + c = 0).
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let k = b.min(c);
    // ln C(n, i) − n ln 2, by the recurrence C(n, i) = C(n, i − 1)·(n − i + 1)/i.
    let mut ln_term = -(n as f64) * std::f64::consts::LN_2;
    let mut tail = ln_term.exp();
    for i in 1..=k {
        ln_term += ((n - i + 1) as f64).ln() - (i as f64).ln();
        tail += ln_term.exp();
    }
    (2.0 * tail).min(1.0)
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

    /// McNemar's exact p-values against sums done by hand: b = 9, c = 1: 2·(1 + 10)/2¹⁰ =
    /// 0.021484375; b = c: 1; b = 0, c = 5: 2/32 = 0.0625; symmetric in b and c; and for
    /// b + c = 200, 80 against 120, twice the binomial tail: 0.0056852 (Python's exact integer
    /// sum, 5 digits kept).
    const MCNEMAR_TOL: f64 = 1e-12;

    #[test]
    fn mcnemar_matches_exact_binomial_sums() {
        assert!((mcnemar_exact(9, 1) - 0.021484375).abs() < MCNEMAR_TOL);
        assert!((mcnemar_exact(1, 9) - 0.021484375).abs() < MCNEMAR_TOL);
        assert!((mcnemar_exact(0, 5) - 0.0625).abs() < MCNEMAR_TOL);
        assert_eq!(mcnemar_exact(7, 7), 1.0);
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        assert!((mcnemar_exact(80, 120) - 0.0056852).abs() < 5e-7);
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

    /// Quantiles against the printed tables (A&S Tables 26.10 and 26.8, five or six digits):
    /// the tolerance is half the last printed digit.
    const TABLE_TOL: f64 = 5e-4;

    /// Quadrature of the densities by composite Simpson on 20 000 intervals: its error is
    /// ~1e-12 on these smooth densities, the tolerance keeps a margin for the tails cut off.
    const QUADRATURE_TOL: f64 = 1e-9;

    /// Simpson's rule for `f` on [a, b] with `n` (even) intervals.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let mut s = f(a) + f(b);
        for i in 1..n {
            s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    #[test]
    fn student_t_quantiles_match_the_tables() {
        for (df, t) in [
            (1, 12.706),
            (2, 4.303),
            (3, 3.182),
            (7, 2.365),
            (9, 2.262),
            (15, 2.131),
            (30, 2.042),
            (120, 1.980),
        ] {
            let q = student_t_quantile(0.975, df);
            assert!((q - t).abs() < TABLE_TOL, "ν = {df}: {q} against {t}");
        }
        // Large ν tends to the normal quantile.
        assert!((student_t_quantile(0.975, 100_000) - Z95).abs() < 1e-4);
    }

    #[test]
    fn student_t_cdf_matches_quadrature_of_its_density() {
        use std::f64::consts::PI;
        for df in [1u32, 2, 5, 8, 15] {
            let nu = f64::from(df);
            // Γ((ν+1)/2)/(√(νπ) Γ(ν/2)) by the same half-integer recursion as chi_square_cdf.
            let ln_gamma_half = |k: u32| -> f64 {
                // ln Γ(k/2)
                let (mut z, mut g) = if k.is_multiple_of(2) {
                    (1.0, 0.0)
                } else {
                    (0.5, PI.sqrt().ln())
                };
                while z < 0.5 * f64::from(k) - 0.25 {
                    g += z.ln();
                    z += 1.0;
                }
                g
            };
            let c = (ln_gamma_half(df + 1) - ln_gamma_half(df)).exp() / (nu * PI).sqrt();
            let density = |t: f64| c * (1.0 + t * t / nu).powf(-(nu + 1.0) / 2.0);
            for t in [0.3, 1.0, 2.5] {
                let q = 0.5 + simpson(density, 0.0, t, 20_000);
                let e = student_t_cdf(t, df);
                assert!(
                    (q - e).abs() < QUADRATURE_TOL,
                    "ν = {df}, t = {t}: {e} vs {q}"
                );
                assert!((student_t_cdf(-t, df) - (1.0 - e)).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn chi_square_matches_the_tables_and_the_even_closed_form() {
        for (df, p, x) in [
            (15, 0.975, 27.488),
            (15, 0.025, 6.262),
            (7, 0.975, 16.013),
            (7, 0.025, 1.690),
            (1, 0.95, 3.841),
            (30, 0.975, 46.979),
        ] {
            let q = chi_square_quantile(p, df);
            assert!(
                (q - x).abs() < TABLE_TOL,
                "ν = {df}, p = {p}: {q} against {x}"
            );
        }
        // Far in the upper tail: 1, not an overflow.
        assert_eq!(chi_square_cdf(5000.0, 3), 1.0);
        // ν even: 1 − e^(−x/2) Σ_{k<ν/2} (x/2)^k/k! (A&S 26.4.4), independent of the series.
        for df in [2u32, 4, 10, 16] {
            for x in [0.5, 3.0, 12.0, 40.0] {
                let (mut term, mut q) = (1.0, 1.0);
                for k in 1..df / 2 {
                    term *= 0.5 * x / f64::from(k);
                    q += term;
                }
                let closed = 1.0 - (-0.5 * x).exp() * q;
                let series = chi_square_cdf(x, df);
                assert!((series - closed).abs() < 1e-13, "ν = {df}, x = {x}");
            }
        }
    }

    #[test]
    fn replicate_interval_is_the_t_interval_of_the_replicas() {
        // Fractions 0.2, 0.3, 0.4, 0.5: mean 0.35, sd √(1/60), se sd/2, t(0.975, 3) = 3.182446.
        let r = replicated(&[0.2, 0.3, 0.4, 0.5]);
        let se = (1.0f64 / 60.0).sqrt() / 2.0;
        assert!((r.p - 0.35).abs() < 1e-15 && (r.se - se).abs() < 1e-15);
        assert!((r.hi - (0.35 + 3.182446 * se)).abs() < 1e-6, "{r:?}");
        assert!((r.lo - (0.35 - 3.182446 * se)).abs() < 1e-6, "{r:?}");
        // Clamped to [0, 1].
        assert_eq!(replicated(&[0.0, 0.01, 0.0]).lo, 0.0);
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
