//! `reduced`: one trajectory of the Liouville model from the body's initial point to τ = K.

use super::{checked_eps, load_body, wrote, RunError};
use crate::experiment::{reduced_body, ReducedRun};
use crate::output::Provenance;
use crate::reduced::{Composition, Integrator};
use std::path::PathBuf;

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
    /// Rows of the trajectory table over [0, K] (0: none).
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
    /// Integrates and writes the trajectory, its transitions and its summary.
    pub fn execute(&self, prov: &mut Provenance) -> Result<ReducedOutcome, RunError> {
        let b = load_body(&self.body, prov)?;
        let eps = checked_eps("eps", self.eps.unwrap_or(b.spec.experiment.epsilon))?;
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
        let run =
            reduced_body(&b, eps, integ, self.rows).map_err(|e| RunError::at(&self.body, e))?;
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
