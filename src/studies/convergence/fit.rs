//! The finite-ε law of the capture probability: how the measured fraction ending in D2
//! approaches the paper's P₁,₂ as ε → 0, per body and disc radius δ, with the departure's power
//! of ε fitted with an interval; the same for the mean overturn-time offset.
//!
//! The departure is measured against the disc's prediction P̄ (the mean of every start's own
//! P₁,₂: the ε → 0 limit at fixed δ) and against the value P at the disc's centre; the second
//! tends to P̄ − P ≠ 0 (a property of δ, not of ε), so only the first has a power law, and the
//! second is reported as measured with that limit beside it.
//!
//! A fit uses the resolved points (|d| ≥ [`RESOLVED_Z`] standard errors) of the same sign as
//! the smallest resolved ε, contiguous from it upwards while |d| does not fall (a departure that
//! changes sign, or shrinks again, at large ε is not yet in its asymptotic regime there): weighted least squares of ln|d| on ln ε, the
//! weights from se over the fitted |d| (iterated), the slope's standard error scaled by the
//! Birge ratio √(χ²/ν) when that exceeds 1 (ν = m − 2), and a normal 95% interval. The law
//! |d| = ε·(a + b·ln(1/ε)) (the ε·ln ε terms of separatrix crossing; b = 0 is a plain O(ε)
//! law) is fitted beside it, linear in a and b, with b's interval and its χ², so that the two
//! can be compared.
//!
//! Where the departure curves on its way to the asymptotic law (Case II k = 3: its local
//! exponents steepen from 0.8 to 1 between 5e-4 and 1e-4), a fit over every point of one sign
//! is not the asymptotic exponent; the same fit restricted to ε ≤ [`SMALL_EPS_MAX`] is given
//! beside it (`small_eps_*`), made by the same rules on those points alone.
//!
//! The selection biases the fit a little: the smallest-ε point enters only when it is measured
//! at least 3 se from 0, so an entering point is more likely measured high than low, which
//! flattens the slope. The bound at the first unresolved ε says how far below the law it may
//! lie.

use crate::ensemble::{CaptureSummary, Z95};

/// A departure is resolved when it lies this many standard errors from 0.
pub const RESOLVED_Z: f64 = 3.0;

/// The largest ε of the small-ε fit: the plan's four smallest ε (2.5e-4 … 3.125e-5), a factor 8
/// in ε, below the range where k = 3's departure still curves (its local exponent reaches 1 at
/// 2.5e-4 in the study's tables).
pub const SMALL_EPS_MAX: f64 = 2.5e-4;

/// Passes of the fit with weights from the previous pass's fitted values: the slope settles to
/// ~1e-10 after three on the test's data.
const REWEIGHT_PASSES: usize = 4;

/// One measured point: ε, the departure d and its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Departure {
    /// ε.
    pub eps: f64,
    /// The departure d of the measured value from the formula.
    pub d: f64,
    /// The standard error of d.
    pub se: f64,
}

impl Departure {
    /// Whether it is resolved.
    pub fn resolved(&self) -> bool {
        self.se > 0.0 && self.d.abs() >= RESOLVED_Z * self.se
    }
}

/// A power law |d| = c·ε^b fitted to the asymptotic points, and the ε·ln(1/ε) law beside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerFit {
    /// Points used.
    pub points: usize,
    /// Their largest ε.
    pub eps_max: f64,
    /// Their smallest ε.
    pub eps_min: f64,
    /// The sign of the departure on them.
    pub sign: f64,
    /// The exponent b.
    pub exponent: f64,
    /// Its standard error (NaN with two points: an exact fit).
    pub exponent_se: f64,
    /// 95% interval of b, lower end (NaN with two points).
    pub exponent_lo: f64,
    /// 95% interval of b, upper end (NaN with two points).
    pub exponent_hi: f64,
    /// The coefficient c.
    pub coefficient: f64,
    /// χ² per degree of freedom of the power law (NaN with two points).
    pub chi2_dof: f64,
    /// a of the law |d| = ε·(a + b·ln(1/ε)).
    pub log_law_a: f64,
    /// b of that law.
    pub log_law_b: f64,
    /// 95% interval of b, lower end (Birge-scaled as the exponent's; NaN with two points).
    pub log_law_b_lo: f64,
    /// 95% interval of b, upper end (Birge-scaled as the exponent's; NaN with two points).
    pub log_law_b_hi: f64,
    /// χ² per degree of freedom of that law (m − 2 of them; NaN with two points).
    pub log_law_chi2_dof: f64,
}

impl PowerFit {
    /// The ε at which the fitted power law gives |d| = `tol` (extrapolated); NaN unless the
    /// exponent is positive beyond its interval (with two points, positive).
    pub fn eps_at(&self, tol: f64) -> f64 {
        let positive = if self.points > 2 {
            self.exponent_lo > 0.0
        } else {
            self.exponent > 0.0
        };
        if positive {
            (tol / self.coefficient).powf(1.0 / self.exponent)
        } else {
            f64::NAN
        }
    }
}

/// The asymptotic points of `points` (any order): the resolved ones of the sign of the smallest
/// resolved ε, contiguous from it upwards, in increasing ε.
pub fn asymptotic(points: &[Departure]) -> Vec<Departure> {
    let mut p: Vec<Departure> = points
        .iter()
        .copied()
        .filter(|x| x.eps > 0.0 && x.d.is_finite() && x.se.is_finite())
        .collect();
    p.sort_by(|a, b| a.eps.total_cmp(&b.eps));
    // Unresolved points below the first resolved one are bounds, not part of the law.
    let Some(first) = p.iter().position(Departure::resolved) else {
        return Vec::new();
    };
    let sign = p[first].d.signum();
    let mut run: Vec<Departure> = Vec::new();
    for x in &p[first..] {
        // A power law with a positive exponent grows with ε: a magnitude that falls by more than
        // [`FALL_Z`] combined standard errors is past the asymptotic regime (rotor_case2_even's
        // 4e-3 below its 2e-3, for instance).
        let falls = run.last().is_some_and(|prev| {
            prev.d.abs() - x.d.abs() > FALL_Z * (prev.se.powi(2) + x.se.powi(2)).sqrt()
        });
        if !(x.resolved() && x.d.signum() == sign) || falls {
            break;
        }
        run.push(*x);
    }
    run
}

/// How many combined standard errors a departure's magnitude may fall, from one ε to the next
/// larger one, and still count as the same asymptotic run (2: a 95% two-sided allowance).
const FALL_Z: f64 = 2.0;

/// The fit of `points` (see the module), or `None` with fewer than two asymptotic points.
pub fn fit_power(points: &[Departure]) -> Option<PowerFit> {
    let p = asymptotic(points);
    let m = p.len();
    if m < 2 {
        return None;
    }
    // ln|d| = ln c + b ln ε, σ(ln|d|) = se/|d|, with |d| the fitted value rather than the
    // measured one (weights from the measured |d| favour the points measured high); a few
    // passes of the fit and its weights settle to rounding.
    let (mut b, mut ln_c) = (0.0, 0.0);
    let (mut sw, mut det) = (0.0, 0.0);
    for pass in 0..REWEIGHT_PASSES {
        let (mut w_sum, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for q in &p {
            let (x, y) = (q.eps.ln(), q.d.abs().ln());
            let size = if pass == 0 {
                q.d.abs()
            } else {
                (ln_c + b * x).exp()
            };
            let w = (size / q.se).powi(2);
            w_sum += w;
            sx += w * x;
            sy += w * y;
            sxx += w * x * x;
            sxy += w * x * y;
        }
        det = w_sum * sxx - sx * sx;
        b = (w_sum * sxy - sx * sy) / det;
        ln_c = (sy - b * sx) / w_sum;
        sw = w_sum;
    }
    // The slope's error from the weights, scaled by the Birge ratio √(χ²/ν) when the points
    // scatter more than their errors say (the convention of the Particle Data Group), with the
    // normal quantile: the errors are known, not estimated from the scatter.
    let (exponent_se, lo, hi, chi2_dof) = if m > 2 {
        let chi2: f64 = p
            .iter()
            .map(|q| {
                let fitted = ln_c + b * q.eps.ln();
                let r = q.d.abs().ln() - fitted;
                r * r * (fitted.exp() / q.se).powi(2)
            })
            .sum();
        let dof = (m - 2) as f64;
        let birge = (chi2 / dof).sqrt().max(1.0);
        let se = (sw / det).sqrt() * birge;
        (se, b - Z95 * se, b + Z95 * se, chi2 / dof)
    } else {
        (f64::NAN, f64::NAN, f64::NAN, f64::NAN)
    };
    // |d| = ε·(a + b·ln(1/ε)): weighted least squares of |d|/ε on ln(1/ε) (σ = se/ε); b = 0 is
    // a plain O(ε) law, a = 0 the pure ε·ln(1/ε) one.
    let (mut w_sum, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for q in &p {
        let (x, y, w) = (
            (1.0 / q.eps).ln(),
            q.d.abs() / q.eps,
            (q.eps / q.se).powi(2),
        );
        w_sum += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let log_det = w_sum * sxx - sx * sx;
    let lb = (w_sum * sxy - sx * sy) / log_det;
    let la = (sy - lb * sx) / w_sum;
    let (log_b_lo, log_b_hi, log_chi2_dof) = if m > 2 {
        let chi2: f64 = p
            .iter()
            .map(|q| {
                let fitted = q.eps * (la + lb * (1.0 / q.eps).ln());
                ((q.d.abs() - fitted) / q.se).powi(2)
            })
            .sum();
        let dof = (m - 2) as f64;
        let se = (w_sum / log_det).sqrt() * (chi2 / dof).sqrt().max(1.0);
        (lb - Z95 * se, lb + Z95 * se, chi2 / dof)
    } else {
        (f64::NAN, f64::NAN, f64::NAN)
    };
    Some(PowerFit {
        points: m,
        eps_max: p[m - 1].eps,
        eps_min: p[0].eps,
        sign: p[0].d.signum(),
        exponent: b,
        exponent_se,
        exponent_lo: lo,
        exponent_hi: hi,
        coefficient: ln_c.exp(),
        chi2_dof,
        log_law_a: la,
        log_law_b: lb,
        log_law_b_lo: log_b_lo,
        log_law_b_hi: log_b_hi,
        log_law_chi2_dof: log_chi2_dof,
    })
}

/// One point of the study: a capture ensemble's fraction against the formula.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ConvergenceRow {
    /// Body name.
    pub body: String,
    /// "I" or "II".
    pub case: String,
    /// k (0 in Case I).
    pub k: u32,
    /// Disc radius δ.
    pub delta: f64,
    /// ε.
    pub epsilon: f64,
    /// Starts counted.
    pub n: usize,
    /// The formula at the disc's centre M.
    pub p12_m: f64,
    /// The formula averaged over the disc.
    pub p12_disc: f64,
    /// The measured fraction ending in D2.
    pub p12_measured: f64,
    /// The standard error of the measured fraction.
    pub p12_se: f64,
    /// Measured − disc.
    pub departure_disc: f64,
    /// Measured − M.
    pub departure_m: f64,
    /// The limit of `departure_m` as ε → 0 at this δ: disc − M.
    pub departure_m_limit: f64,
    /// Mean overturn-time offset (first transition − own τ*), in units of ε.
    pub tau_offset_eps: f64,
    /// Its standard error, in units of ε.
    pub tau_offset_se_eps: f64,
}

impl ConvergenceRow {
    /// The row of a capture summary at disc radius `delta`.
    pub fn of(s: &CaptureSummary) -> Self {
        ConvergenceRow {
            body: s.body.clone(),
            case: s.case.clone(),
            k: s.k,
            delta: s.delta,
            epsilon: s.epsilon,
            n: s.n,
            p12_m: s.p12_predicted,
            p12_disc: s.p12_predicted_disc,
            p12_measured: s.p12_measured,
            p12_se: s.p12_se,
            departure_disc: s.p12_measured - s.p12_predicted_disc,
            departure_m: s.p12_measured - s.p12_predicted,
            departure_m_limit: s.p12_predicted_disc - s.p12_predicted,
            tau_offset_eps: s.tau_offset_mean / s.epsilon,
            tau_offset_se_eps: s.tau_offset_se / s.epsilon,
        }
    }
}

/// The fits of one body and δ: the capture departure against the disc, and the overturn-time
/// offset (in slow time: a law b = 1 is an offset proportional to ε).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FitRow {
    /// Body name.
    pub body: String,
    /// "I" or "II".
    pub case: String,
    /// k.
    pub k: u32,
    /// δ.
    pub delta: f64,
    /// `p12_disc` (the capture fraction against the disc's formula) or `tau_offset` (the mean
    /// overturn-time offset, τ − τ*).
    pub quantity: String,
    /// Points measured.
    pub measured: usize,
    /// Points in the fit (resolved, asymptotic); 0: fewer than two, no fit (see `bound`).
    pub fitted: usize,
    /// Their range of ε, smallest.
    pub eps_min: Option<f64>,
    /// Their range of ε, largest.
    pub eps_max: Option<f64>,
    /// The sign of the departure.
    pub sign: Option<f64>,
    /// The fitted power of ε.
    pub exponent: Option<f64>,
    /// The standard error of the fitted power.
    pub exponent_se: Option<f64>,
    /// Its 95% interval, lower end.
    pub exponent_lo: Option<f64>,
    /// The fitted power's 95% interval, upper end.
    pub exponent_hi: Option<f64>,
    /// The coefficient c of |d| = c·ε^b.
    pub coefficient: Option<f64>,
    /// χ²/ν of the power law.
    pub chi2_dof: Option<f64>,
    /// a of the law |d| = ε·(a + b·ln(1/ε)) fitted to the same points.
    pub log_law_a: Option<f64>,
    /// b of that law (0: a plain O(ε) law).
    pub log_law_b: Option<f64>,
    /// 95% interval of b, lower end.
    pub log_law_b_lo: Option<f64>,
    /// 95% interval of b, upper end.
    pub log_law_b_hi: Option<f64>,
    /// χ² per degree of freedom of that law.
    pub log_law_chi2_dof: Option<f64>,
    /// The ε below which the power law puts |d| under 0.01 (extrapolated beyond the points).
    pub eps_at_1e2: Option<f64>,
    /// The same for 0.001.
    pub eps_at_1e3: Option<f64>,
    /// At the smallest ε below the fit's whose departure is not resolved (below every point
    /// when there is no fit): |d| + 2·se there, a 2σ bound on |d|.
    pub bound: Option<f64>,
    /// The ε of that bound.
    pub bound_eps: Option<f64>,
    /// The same power-law fit over the points with ε ≤ [`SMALL_EPS_MAX`] only: points fitted
    /// (0: fewer than two resolved there, no fit).
    pub small_eps_fitted: usize,
    /// Its power of ε.
    pub small_eps_exponent: Option<f64>,
    /// Its 95% interval, lower end.
    pub small_eps_exponent_lo: Option<f64>,
    /// Its 95% interval, upper end.
    pub small_eps_exponent_hi: Option<f64>,
    /// Its χ²/ν.
    pub small_eps_chi2_dof: Option<f64>,
}

/// Relative slack when ε is compared with [`SMALL_EPS_MAX`]: ε is read back from decimal text
/// (2.5e-4 exactly as written, but a sum or product may be an ulp off).
const EPS_MATCH: f64 = 1e-9;

/// How a row gives one quantity's departure.
type DepartureOf = fn(&ConvergenceRow) -> Departure;

/// The fits of `rows` (one body and δ, any order).
pub fn fits(rows: &[ConvergenceRow]) -> Vec<FitRow> {
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    let quantities: [(&str, DepartureOf); 2] = [
        ("p12_disc", |r| Departure {
            eps: r.epsilon,
            d: r.departure_disc,
            se: r.p12_se,
        }),
        ("tau_offset", |r| Departure {
            eps: r.epsilon,
            d: r.tau_offset_eps * r.epsilon,
            se: r.tau_offset_se_eps * r.epsilon,
        }),
    ];
    quantities
        .iter()
        .map(|(name, of)| {
            let pts: Vec<Departure> = rows.iter().map(of).collect();
            let fit = fit_power(&pts);
            let small: Vec<Departure> = pts
                .iter()
                .copied()
                .filter(|p| p.eps <= SMALL_EPS_MAX * (1.0 + EPS_MATCH))
                .collect();
            let small = fit_power(&small);
            // The unresolved points below the fit: a bound at the smallest ε.
            let below = fit.map_or(f64::INFINITY, |f| f.eps_min);
            let unresolved = pts
                .iter()
                .filter(|p| !p.resolved() && p.eps < below && p.d.is_finite())
                .min_by(|a, b| a.eps.total_cmp(&b.eps));
            FitRow {
                body: first.body.clone(),
                case: first.case.clone(),
                k: first.k,
                delta: first.delta,
                quantity: (*name).to_owned(),
                measured: pts.len(),
                fitted: fit.map_or(0, |f| f.points),
                eps_min: fit.map(|f| f.eps_min),
                eps_max: fit.map(|f| f.eps_max),
                sign: fit.map(|f| f.sign),
                exponent: fit.map(|f| f.exponent),
                exponent_se: fit.map(|f| f.exponent_se),
                exponent_lo: fit.map(|f| f.exponent_lo),
                exponent_hi: fit.map(|f| f.exponent_hi),
                coefficient: fit.map(|f| f.coefficient),
                chi2_dof: fit.map(|f| f.chi2_dof),
                log_law_a: fit.map(|f| f.log_law_a),
                log_law_b: fit.map(|f| f.log_law_b),
                log_law_b_lo: fit.map(|f| f.log_law_b_lo),
                log_law_b_hi: fit.map(|f| f.log_law_b_hi),
                log_law_chi2_dof: fit.map(|f| f.log_law_chi2_dof),
                eps_at_1e2: fit.map(|f| f.eps_at(1e-2)).filter(|e| e.is_finite()),
                eps_at_1e3: fit.map(|f| f.eps_at(1e-3)).filter(|e| e.is_finite()),
                bound: unresolved.map(|p| p.d.abs() + 2.0 * p.se),
                bound_eps: unresolved.map(|p| p.eps),
                small_eps_fitted: small.map_or(0, |f| f.points),
                small_eps_exponent: small.map(|f| f.exponent),
                small_eps_exponent_lo: small.map(|f| f.exponent_lo).filter(|x| x.is_finite()),
                small_eps_exponent_hi: small.map(|f| f.exponent_hi).filter(|x| x.is_finite()),
                small_eps_chi2_dof: small.map(|f| f.chi2_dof).filter(|x| x.is_finite()),
            }
        })
        .collect()
}

/// The unit of every column of this module's tables.
mod columns {
    use super::{ConvergenceRow, FitRow};
    use crate::output::units::*;

    impl crate::output::Row for ConvergenceRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("case", LABEL),
            ("k", COUNT),
            ("delta", DISC_RADIUS),
            ("epsilon", DIMENSIONLESS),
            ("n", COUNT),
            ("p12_m", PROBABILITY),
            ("p12_disc", PROBABILITY),
            ("p12_measured", PROBABILITY),
            ("p12_se", PROBABILITY),
            ("departure_disc", PROBABILITY),
            ("departure_m", PROBABILITY),
            ("departure_m_limit", PROBABILITY),
            ("tau_offset_eps", SLOW_TIME_IN_EPS),
            ("tau_offset_se_eps", SLOW_TIME_IN_EPS),
        ];
    }

    impl crate::output::Row for FitRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("case", LABEL),
            ("k", COUNT),
            ("delta", DISC_RADIUS),
            ("quantity", LABEL),
            ("measured", COUNT),
            ("fitted", COUNT),
            ("eps_min", DIMENSIONLESS),
            ("eps_max", DIMENSIONLESS),
            ("sign", DIMENSIONLESS),
            ("exponent", DIMENSIONLESS),
            ("exponent_se", DIMENSIONLESS),
            ("exponent_lo", DIMENSIONLESS),
            ("exponent_hi", DIMENSIONLESS),
            (
                "coefficient",
                "as the quantity (probability, or slow time) per ε^exponent",
            ),
            ("chi2_dof", DIMENSIONLESS),
            ("log_law_a", "as the quantity per ε"),
            ("log_law_b", "as the quantity per ε·ln(1/ε)"),
            ("log_law_b_lo", "as the quantity per ε·ln(1/ε)"),
            ("log_law_b_hi", "as the quantity per ε·ln(1/ε)"),
            ("log_law_chi2_dof", DIMENSIONLESS),
            ("eps_at_1e2", DIMENSIONLESS),
            ("eps_at_1e3", DIMENSIONLESS),
            ("bound", "as the quantity"),
            ("bound_eps", DIMENSIONLESS),
            ("small_eps_fitted", COUNT),
            ("small_eps_exponent", DIMENSIONLESS),
            ("small_eps_exponent_lo", DIMENSIONLESS),
            ("small_eps_exponent_hi", DIMENSIONLESS),
            ("small_eps_chi2_dof", DIMENSIONLESS),
        ];
    }
}

/// The fit as the command line prints it.
impl std::fmt::Display for FitRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let opt = |x: Option<f64>| x.map_or("-".to_owned(), |v| format!("{v:.3}"));
        let s = self;
        write!(
            f,
            "{} (Case {}{}), δ = {}, {}: {} of {} points fitted, exponent {} [{}, {}], χ²/ν {}{}; ε·(a + b ln(1/ε)) law: b = {} [{}, {}], χ²/ν {}; |d| = 0.01 at ε = {}, 0.001 at {}{}",
            s.body,
            s.case,
            if s.k > 0 { format!(", k = {}", s.k) } else { String::new() },
            s.delta,
            s.quantity,
            s.fitted,
            s.measured,
            opt(s.exponent),
            opt(s.exponent_lo),
            opt(s.exponent_hi),
            opt(s.chi2_dof),
            if s.small_eps_fitted > 0 {
                format!(
                    " (over ε ≤ {SMALL_EPS_MAX:e}: {} points, {} [{}, {}], χ²/ν {})",
                    s.small_eps_fitted,
                    opt(s.small_eps_exponent),
                    opt(s.small_eps_exponent_lo),
                    opt(s.small_eps_exponent_hi),
                    opt(s.small_eps_chi2_dof)
                )
            } else {
                String::new()
            },
            opt(s.log_law_b),
            opt(s.log_law_b_lo),
            opt(s.log_law_b_hi),
            opt(s.log_law_chi2_dof),
            s.eps_at_1e2.map_or("-".to_owned(), |v| format!("{v:.2e}")),
            s.eps_at_1e3.map_or("-".to_owned(), |v| format!("{v:.2e}")),
            s.bound.map_or(String::new(), |b| format!(
                "; unresolved below: |d| < {b:.2e} at ε = {:e}",
                s.bound_eps.unwrap_or(f64::NAN)
            ))
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact data of a power law: the fit recovers it to rounding.
    #[test]
    fn an_exact_power_law_is_recovered() {
        let pts: Vec<Departure> = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4]
            .iter()
            .map(|&e: &f64| Departure {
                eps: e,
                d: -70.0 * e,
                se: 1e-5,
            })
            .collect();
        let f = fit_power(&pts).unwrap();
        assert_eq!(f.points, 5);
        assert!((f.exponent - 1.0).abs() < 1e-12, "{f:?}");
        assert!((f.coefficient - 70.0).abs() < 1e-9, "{f:?}");
        assert_eq!(f.sign, -1.0);
        assert!(f.chi2_dof < 1e-9, "{f:?}");
        assert!((f.eps_at(1e-2) - 1e-2 / 70.0).abs() < 1e-15);
    }

    /// Noisy data: the 95% interval of the exponent covers the true one about 95% of the time
    /// (counted over 400 seeded draws; the binomial sd of the coverage is 0.011, so the band
    /// 0.91–0.99 is 3.6 sd on either side; the Birge ratio's clamp at 1 widens the intervals a
    /// little, so the coverage sits slightly above 0.95).
    #[test]
    fn the_exponents_interval_covers_the_truth() {
        let mut covered = 0;
        let draws = 400;
        for seed in 0..draws {
            let pts: Vec<Departure> = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4]
                .iter()
                .enumerate()
                .map(|(i, &e): (usize, &f64)| {
                    let se = 0.1 * 3.0 * e.powf(1.5);
                    // A normal deviate from two seeded uniforms (Box–Muller).
                    let u1 = crate::ensemble::starts::uniform(seed, i as u64, 0).max(1e-300);
                    let u2 = crate::ensemble::starts::uniform(seed, i as u64, 1);
                    let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                    Departure {
                        eps: e,
                        d: 3.0 * e.powf(1.5) + z * se,
                        se,
                    }
                })
                .collect();
            let f = fit_power(&pts).unwrap();
            if f.exponent_lo <= 1.5 && 1.5 <= f.exponent_hi {
                covered += 1;
            }
        }
        let c = f64::from(covered) / f64::from(draws as u32);
        assert!(c > 0.91 && c < 0.99, "coverage {c}");
    }

    #[test]
    fn only_the_asymptotic_run_of_resolved_points_is_fitted() {
        let d = |eps, d, se| Departure { eps, d, se };
        // rotor_case2's shape: a sign change at the largest ε, an unresolved smallest one.
        let pts = [
            d(4e-3, -0.0096, 0.001),
            d(2e-3, 0.0389, 0.001),
            d(1e-3, 0.0146, 0.001),
            d(5e-4, 0.0068, 0.0014),
            d(2.5e-4, 0.0026, 0.002),
        ];
        let a = asymptotic(&pts);
        assert_eq!(
            a.iter().map(|p| p.eps).collect::<Vec<_>>(),
            [5e-4, 1e-3, 2e-3]
        );
        let rows: Vec<ConvergenceRow> = pts
            .iter()
            .map(|p| ConvergenceRow {
                body: "b".into(),
                case: "II".into(),
                k: 1,
                delta: 0.05,
                epsilon: p.eps,
                n: 1000,
                p12_m: 0.7,
                p12_disc: 0.7,
                p12_measured: 0.7 + p.d,
                p12_se: p.se,
                departure_disc: p.d,
                departure_m: p.d,
                departure_m_limit: 0.0,
                tau_offset_eps: f64::NAN,
                tau_offset_se_eps: f64::NAN,
            })
            .collect();
        let f = &fits(&rows)[0];
        assert_eq!(f.fitted, 3);
        // The unresolved 2.5e-4: |d| + 2 se = 0.0066 there.
        assert_eq!(f.bound_eps, Some(2.5e-4));
        assert!((f.bound.unwrap() - 0.0066).abs() < 1e-12);
        // No offsets: no fit and no bound.
        assert_eq!((fits(&rows)[1].fitted, fits(&rows)[1].bound), (0, None));
        assert!(fit_power(&pts[..1]).is_none());
    }

    /// A departure that is O(ε) only below 2.5e-4 and steeper above (the shape of k = 3's): the
    /// fit over every point mixes the two; the small-ε fit recovers the asymptotic power exactly.
    #[test]
    fn the_small_eps_fit_sees_only_the_asymptotic_points() {
        let rows: Vec<ConvergenceRow> =
            [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5, 3.125e-5]
                .iter()
                .map(|&e: &f64| {
                    let d = 70.0 * e * (e / SMALL_EPS_MAX).max(1.0).sqrt();
                    ConvergenceRow {
                        body: "b".into(),
                        case: "II".into(),
                        k: 3,
                        delta: 0.05,
                        epsilon: e,
                        n: 1000,
                        p12_m: 0.5,
                        p12_disc: 0.5,
                        p12_measured: 0.5 + d,
                        p12_se: 1e-7,
                        departure_disc: d,
                        departure_m: d,
                        departure_m_limit: 0.0,
                        tau_offset_eps: f64::NAN,
                        tau_offset_se_eps: f64::NAN,
                    }
                })
                .collect();
        let f = &fits(&rows)[0];
        assert_eq!((f.fitted, f.small_eps_fitted), (8, 4));
        assert!(f.exponent.unwrap() > 1.2, "{f:?}");
        let small = f.small_eps_exponent.unwrap();
        assert!((small - 1.0).abs() < 1e-9, "{f:?}");
        assert!(f.small_eps_chi2_dof.unwrap() < 1e-12, "{f:?}");
        assert!(f.to_string().contains("over ε ≤ 2.5e-4: 4 points"), "{f}");
    }

    #[test]
    fn an_exact_log_law_is_recovered() {
        // Δτ = ε·(53 − 9.5·ln(1/ε)), the shape of rotor_case2_k3's offsets (negative).
        let pts: Vec<Departure> = [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4]
            .iter()
            .map(|&e: &f64| Departure {
                eps: e,
                d: -e * (53.0 - 9.5 * (1.0 / e).ln()),
                se: 1e-9,
            })
            .collect();
        let f = fit_power(&pts).unwrap();
        let (a, b) = (f.log_law_a, f.log_law_b);
        // The sign changes near 4e-3 and |d| stops growing at 2e-3: the run is 2.5e-4 … 1e-3,
        // where |d| = ε·(9.5·ln(1/ε) − 53) exactly.
        assert_eq!(f.points, 3);
        assert!((a + 53.0).abs() < 1e-6 && (b - 9.5).abs() < 1e-6, "{a} {b}");
        assert!(f.log_law_chi2_dof < 1e-6);
    }

    #[test]
    fn a_departure_that_shrinks_again_at_large_eps_ends_the_run() {
        let d = |eps, d, se| Departure { eps, d, se };
        // rotor_case2_even's shape (δ = 0.05): |d| ∝ ε up to 2e-3, smaller again at 4e-3.
        let pts = [
            d(4e-3, -0.0996, 0.00014),
            d(2e-3, -0.128, 0.00014),
            d(1e-3, -0.0694, 0.00019),
            d(5e-4, -0.0356, 0.0003),
        ];
        let a = asymptotic(&pts);
        assert_eq!(
            a.iter().map(|p| p.eps).collect::<Vec<_>>(),
            [5e-4, 1e-3, 2e-3]
        );
        // Within its noise a magnitude may dip: the run goes on.
        let noisy = [d(1e-3, 0.0100, 0.001), d(2e-3, 0.0095, 0.001)];
        assert_eq!(asymptotic(&noisy).len(), 2);
    }
}
