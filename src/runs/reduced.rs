//! `reduced`: one trajectory of the Liouville model from the body's initial point to τ = K.
//!
//! One run of the reduced (Liouville) model from the body's initial point to τ = K, against
//! the prediction.

use super::{checked_eps, load_body, wrote, Observer, RunError};
use crate::body::Body;
use crate::mass_geometry::MassModel;
use crate::output::{OutputError, Provenance};
use crate::reduced::{Composition, Integrator};
use crate::tables::ReducedSummary;
use crate::theory::adiabatic::{predict, Prediction};
use crate::Error;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// The integrator of a reduced run, as its user chooses it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReducedIntegrator {
    /// DOP853 at relative tolerance `rtol` (absolute: the same).
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
    },
    /// The Lie–Poisson splitting at step `dt` (none: 2e-2·C/|G| of the body).
    Fixed {
        /// The step.
        dt: Option<f64>,
        /// The composition.
        scheme: Composition,
    },
}

/// One reduced-model trajectory of a body file.
#[derive(Debug, Clone, PartialEq)]
pub struct Reduced {
    /// The body file.
    pub body: PathBuf,
    /// ε (none: the body file's).
    pub eps: Option<f64>,
    /// The integrator.
    pub integrator: ReducedIntegrator,
    /// Rows of the trajectory table over [0, K], in [1, [`crate::reduced::MAX_ROWS`]].
    pub rows: usize,
    /// The output folder.
    pub out: PathBuf,
}

/// The run and the files written.
#[derive(Debug)]
pub struct ReducedOutcome {
    /// The run.
    pub run: ReducedRun,
    /// The files written.
    pub files: Vec<PathBuf>,
}

impl Reduced {
    /// Integrates and writes the trajectory, its transitions and its summary; a long run
    /// shows its progress to `observer`.
    pub fn execute(
        &self,
        prov: &mut Provenance,
        observer: &dyn Observer,
    ) -> Result<ReducedOutcome, RunError> {
        crate::setting::count("rows", self.rows, 1, crate::reduced::MAX_ROWS)?;
        let b = load_body(&self.body, prov)?;
        let eps = checked_eps("eps", b.epsilon_or(self.eps))?;
        prov.resolve("epsilon", eps);
        let integ = match self.integrator {
            ReducedIntegrator::Dop853 { rtol } => Integrator::Dop853 { rtol, atol: rtol },
            ReducedIntegrator::Fixed { dt, scheme } => {
                let dt = match dt {
                    Some(dt) => dt,
                    None => crate::reduced::default_fixed_dt_of(&b)
                        .map_err(|e| RunError::at(&self.body, e))?,
                };
                prov.resolve("dt", dt);
                Integrator::Fixed { dt, scheme }
            }
        };
        let message = format!("{}: reduced model", b.name);
        let run = super::counting_steps(observer, "thousandths of [0, K]", &message, |p| {
            reduced_body_observed(&b, eps, integ, self.rows, p)
        })
        .map_err(|e| RunError::at(&self.body, e))?;
        let files = run.write_tables(&self.out, prov)?.to_vec();
        Ok(ReducedOutcome { run, files })
    }
}

impl std::fmt::Display for ReducedOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.run.summary)?;
        writeln!(f, "{}", wrote(&self.files))
    }
}

/// Default number of output samples of a reduced run over [0, K].
pub const REDUCED_DEFAULT_SAMPLES: usize = 2000;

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
) -> Result<ReducedRun, Error> {
    reduced_body_observed(body, eps, integrator, samples, &|_, _| {})
}

/// [`reduced_body`], a long DOP853 run reporting its progress to `progress`
/// ([`crate::reduced::run_observed`]).
pub fn reduced_body_observed(
    body: &Body,
    eps: f64,
    integrator: crate::reduced::Integrator,
    samples: usize,
    progress: crate::full::StepProgress<'_>,
) -> Result<ReducedRun, Error> {
    use crate::reduced::{run_observed, Integrator, Liouville, RunOptions};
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
    let r = run_observed(&liouville, &g0, &opts, progress)?;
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
