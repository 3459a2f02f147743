//! Sample-by-sample agreement of two ensembles run on the same starts (same seed, δ and N),
//! e.g. the rapier and the reduced model.
//!
//! The agreement's interval is Wilson's whatever the sampling of the starts: disagreements are
//! rare events, which the strata of a Sobol net do not resolve, and the replicate interval of
//! fractions that are all 1 would have zero width.

use super::stats::wilson;
use super::{CaptureSample, EnsembleError};
use crate::rigid::Domain;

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
pub fn agreement(
    body: &str,
    a: &[CaptureSample],
    b: &[CaptureSample],
) -> Result<Agreement, EnsembleError> {
    if a.len() != b.len()
        || a.iter()
            .zip(b)
            .any(|(x, y)| x.index != y.index || x.l0 != y.l0 || x.big_l0 != y.big_l0)
    {
        return Err(EnsembleError::NotPaired);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensemble::Engine;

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
            tau_last: Some(tau),
            final_domain: Some(d),
            failure: None,
            tau_star: None,
            two_rho_over_theta: None,
            p12_predicted: None,
            lw_drift: None,
            track_position: None,
            track_spin: None,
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
}
