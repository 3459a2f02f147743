//! The tables of `compare`: rapier against the reduced model sample by sample ([`CompareRow`])
//! and their summary ([`CompareSummary`]).

/// One row of a full-vs-reduced comparison.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompareRow {
    /// Time.
    pub t: f64,
    /// Slow time.
    pub tau: f64,
    /// rapier G1 (principal axes).
    pub full_g1: f64,
    /// rapier G2.
    pub full_g2: f64,
    /// rapier G3.
    pub full_g3: f64,
    /// reduced G1.
    pub reduced_g1: f64,
    /// reduced G2.
    pub reduced_g2: f64,
    /// reduced G3.
    pub reduced_g3: f64,
    /// |G_full − G_reduced|/|G|.
    pub diff: f64,
    /// rapier domain.
    pub full_domain: u8,
    /// reduced domain.
    pub reduced_domain: u8,
    /// Richardson-extrapolated rapier G1 from dt, dt/2, dt/4 (with `--richardson`).
    pub richardson_g1: Option<f64>,
    /// Richardson G2.
    pub richardson_g2: Option<f64>,
    /// Richardson G3.
    pub richardson_g3: Option<f64>,
    /// |G_richardson − G_reduced|/|G|.
    pub richardson_diff: Option<f64>,
}

/// Summary of a comparison.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompareSummary {
    /// Body name.
    pub body: String,
    /// ε.
    pub epsilon: f64,
    /// rapier dt.
    pub dt: f64,
    /// End time.
    pub t_end: f64,
    /// Predicted τ*.
    pub tau_star_predicted: Option<f64>,
    /// rapier: τ of the first transition.
    pub full_tau_first_crossing: Option<f64>,
    /// rapier: domain entered.
    pub full_first_into: Option<String>,
    /// reduced: τ of the first transition.
    pub reduced_tau_first_crossing: Option<f64>,
    /// reduced: domain entered.
    pub reduced_first_into: Option<String>,
    /// rapier final domain.
    pub full_final_domain: String,
    /// reduced final domain.
    pub reduced_final_domain: String,
    /// max |ΔG|/|G| over the samples before the earlier first crossing.
    pub max_diff_before_crossing: f64,
    /// max |ΔG|/|G| over all samples.
    pub max_diff: f64,
    /// rapier: max world angular momentum drift.
    pub full_max_lw_drift: f64,
    /// max |G_richardson − G_reduced|/|G| before the earlier first crossing (with
    /// `--richardson`).
    pub richardson_max_diff_before_crossing: Option<f64>,
    /// One-line verdict.
    pub verdict: String,
}

/// The unit of every column of this module's tables.
mod columns {
    use super::{CompareRow, CompareSummary};
    use crate::output::units::*;

    impl crate::output::Row for CompareRow {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("t", TIME),
            ("tau", SLOW_TIME),
            ("full_g1", ANGULAR_MOMENTUM),
            ("full_g2", ANGULAR_MOMENTUM),
            ("full_g3", ANGULAR_MOMENTUM),
            ("reduced_g1", ANGULAR_MOMENTUM),
            ("reduced_g2", ANGULAR_MOMENTUM),
            ("reduced_g3", ANGULAR_MOMENTUM),
            ("diff", RELATIVE),
            ("full_domain", LABEL),
            ("reduced_domain", LABEL),
            ("richardson_g1", ANGULAR_MOMENTUM),
            ("richardson_g2", ANGULAR_MOMENTUM),
            ("richardson_g3", ANGULAR_MOMENTUM),
            ("richardson_diff", RELATIVE),
        ];
    }

    impl crate::output::Row for CompareSummary {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("dt", TIME),
            ("t_end", TIME),
            ("tau_star_predicted", SLOW_TIME),
            ("full_tau_first_crossing", SLOW_TIME),
            ("full_first_into", LABEL),
            ("reduced_tau_first_crossing", SLOW_TIME),
            ("reduced_first_into", LABEL),
            ("full_final_domain", LABEL),
            ("reduced_final_domain", LABEL),
            ("max_diff_before_crossing", RELATIVE),
            ("max_diff", RELATIVE),
            ("full_max_lw_drift", RELATIVE),
            ("richardson_max_diff_before_crossing", RELATIVE),
            ("verdict", LABEL),
        ];
    }
}
