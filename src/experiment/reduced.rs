//! One run of the reduced (Liouville) model from the body's initial point to τ = K, against
//! the prediction.

use super::ExperimentError;
use crate::body::Body;
use crate::geometry::MassModel;
use crate::output::{OutputError, Provenance};
use crate::theory::adiabatic::{predict, Prediction};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// Default number of output samples of a reduced run over [0, K].
pub const REDUCED_DEFAULT_SAMPLES: usize = 2000;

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

/// A reduced run with its prediction and summary.
#[derive(Debug, Clone)]
pub struct ReducedRun {
    /// The integration.
    pub run: crate::reduced::Run,
    /// The adiabatic prediction for the same start (at the body's geometry).
    pub prediction: Prediction,
    /// Summary row.
    pub summary: ReducedSummary,
}

/// Integrates the reduced model of `body` at ε from its initial point to τ = K.
pub fn reduced_body(
    body: &Body,
    eps: f64,
    integrator: crate::reduced::Integrator,
    samples: usize,
) -> Result<ReducedRun, ExperimentError> {
    use crate::reduced::{run, Integrator, Liouville, RunOptions};
    let model = MassModel::new(body)?;
    let g0 = body.initial_g();
    let prediction = predict(&model, &g0)?;
    let liouville = Liouville::new(&model, eps)?;
    let t_end = model.horizon() / eps;
    let opts = RunOptions {
        t_end,
        rows: (samples > 0).then_some(samples),
        stop_at_first_crossing: false,
        integrator,
    };
    let clock = std::time::Instant::now();
    let r = run(&liouville, &g0, &opts)?;
    let wall_seconds = clock.elapsed().as_secs_f64();
    let (name, step_or_rtol) = match integrator {
        Integrator::Dop853 { rtol, .. } => ("dop853", rtol),
        Integrator::Fixed { dt, .. } => ("fixed", dt),
    };
    let fr = liouville.frozen(eps * r.t_final);
    let first = r.first_crossing();
    let summary = ReducedSummary {
        body: body.name.clone(),
        epsilon: eps,
        integrator: name.to_owned(),
        step_or_rtol,
        start_domain: r.start.to_string(),
        i0: prediction.i0,
        tau_star_predicted: prediction.crossing.map(|c| c.tau_star),
        tau_first_crossing: first.map(|t| t.tau),
        first_crossing_into: first.map(|t| t.to.to_string()),
        transitions: r.transitions.len(),
        final_domain: r.end_domain.to_string(),
        tau_final: eps * r.t_final,
        action_final: crate::theory::action_at(&fr.moments, &Vector3::from(r.g_final)),
        max_g_drift: r.max_g_drift,
        steps: r.steps,
        wall_seconds,
    };
    Ok(ReducedRun {
        run: r,
        prediction,
        summary,
    })
}

impl ReducedRun {
    /// Writes `<body>_reduced_<integrator>.csv` (the trajectory), `…_transitions.csv` and
    /// `…_summary.csv` into `out`.
    pub fn write_tables(&self, out: &Path, prov: &Provenance) -> Result<[PathBuf; 3], OutputError> {
        let stem = format!("{}_reduced_{}", self.summary.body, self.summary.integrator);
        let traj = out.join(format!("{stem}.csv"));
        let trans = out.join(format!("{stem}_transitions.csv"));
        let summ = out.join(format!("{stem}_summary.csv"));
        prov.write_table(&traj, &self.run.rows)?;
        prov.write_table(&trans, &self.run.transitions)?;
        prov.write_table(&summ, std::slice::from_ref(&self.summary))?;
        Ok([traj, trans, summ])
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
