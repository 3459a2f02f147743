//! The summary table of a reduced-model run against its prediction ([`ReducedSummary`]).

/// The summary of one reduced-model run, against the prediction.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReducedSummary {
    /// Body name.
    pub body: String,
    /// ε used.
    pub epsilon: f64,
    /// "dop853" or "fixed".
    pub integrator: String,
    /// Step (fixed) or relative tolerance (dop853).
    pub step_or_rtol: f64,
    /// Start domain.
    pub start_domain: String,
    /// Initial action.
    pub i0: f64,
    /// Predicted τ*.
    pub tau_star_predicted: Option<f64>,
    /// Measured τ of the first transition.
    pub tau_first_crossing: Option<f64>,
    /// Domain entered at the first transition.
    pub first_crossing_into: Option<String>,
    /// Number of transitions over the run.
    pub transitions: usize,
    /// Domain at the end of the run.
    pub final_domain: String,
    /// τ at the end of the run.
    pub tau_final: f64,
    /// Action at the end, in the final domain.
    pub action_final: f64,
    /// max ||G| − |G0||/|G0|.
    pub max_g_drift: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Wall time of the integration in seconds.
    pub wall_seconds: f64,
}

/// The run as the command line prints it: the integrator and its cost, the start, the first
/// crossing against τ*, the transitions, the end and the drift of |G|.
impl std::fmt::Display for ReducedSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = self;
        writeln!(
            f,
            "body {}: ε = {}, {} ({} = {:e}), {} steps in {:.3} s",
            s.body,
            s.epsilon,
            s.integrator,
            if s.integrator == "fixed" {
                "dt"
            } else {
                "rtol"
            },
            s.step_or_rtol,
            s.steps,
            s.wall_seconds
        )?;
        writeln!(f, "start in {}, I0 = {:.12}", s.start_domain, s.i0)?;
        match (s.tau_star_predicted, s.tau_first_crossing) {
            (Some(p), Some(m)) => writeln!(
                f,
                "first crossing at τ = {m:.9} into {} (predicted τ* = {p:.9}, difference {:.3e} = {:.2} ε)",
                s.first_crossing_into.as_deref().unwrap_or("?"),
                m - p,
                (m - p) / s.epsilon
            )?,
            (None, Some(m)) => writeln!(f, "first crossing at τ = {m:.9} (no crossing predicted)")?,
            (Some(p), None) => writeln!(f, "no crossing measured (predicted τ* = {p:.9})")?,
            (None, None) => writeln!(f, "no crossing predicted or measured")?,
        }
        writeln!(
            f,
            "{} transitions; final domain {} at τ = {}, action {:.9}; max ||G| − |G0||/|G0| = {:.2e}",
            s.transitions, s.final_domain, s.tau_final, s.action_final, s.max_g_drift
        )
    }
}

/// The unit of every column of this module's tables.
mod columns {
    use super::ReducedSummary;
    use crate::output::units::*;

    impl crate::output::Row for ReducedSummary {
        const UNITS: &'static [(&'static str, &'static str)] = &[
            ("body", LABEL),
            ("epsilon", DIMENSIONLESS),
            ("integrator", LABEL),
            ("step_or_rtol", STEP_OR_TOLERANCE),
            ("start_domain", LABEL),
            ("i0", ANGULAR_MOMENTUM),
            ("tau_star_predicted", SLOW_TIME),
            ("tau_first_crossing", SLOW_TIME),
            ("first_crossing_into", LABEL),
            ("transitions", COUNT),
            ("final_domain", LABEL),
            ("tau_final", SLOW_TIME),
            ("action_final", ANGULAR_MOMENTUM),
            ("max_g_drift", RELATIVE),
            ("steps", COUNT),
            ("wall_seconds", WALL_CLOCK),
        ];
    }
}
