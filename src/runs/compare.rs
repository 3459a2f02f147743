//! `compare`: rapier and the reduced model from the same state (with Richardson's
//! extrapolation), or the three-way comparison with MuJoCo.

use super::{counting_steps, wrote, Observer, RapierSettings, RunError};
use crate::body::Body;
use crate::experiment::engines::EngineSummary;
use crate::experiment::RapierRun;
use crate::output::Provenance;
use std::path::PathBuf;

/// rapier against the reduced model on a body file.
#[derive(Debug, Clone, PartialEq)]
pub struct Compare {
    /// The body file.
    pub body: PathBuf,
    /// The rapier settings.
    pub rapier: RapierSettings,
    /// Also rapier at dt/2 and dt/4, and the Richardson-extrapolated G.
    pub richardson: bool,
    /// The three-way comparison with these engines (`rapier`, `mujoco`).
    pub engines: Option<Vec<String>>,
    /// MuJoCo's RK4 step (three-way comparison).
    pub mujoco_dt: f64,
    /// The output folder.
    pub out: PathBuf,
}

/// What a comparison made.
#[derive(Debug)]
pub enum CompareOutcome {
    /// rapier against the reduced model: the verdict.
    Pair {
        /// The verdict line.
        verdict: String,
        /// The files written.
        files: Vec<PathBuf>,
    },
    /// The three-way comparison: a line per engine.
    Engines {
        /// The engines' lines.
        summary: Vec<EngineSummary>,
        /// The files written.
        files: Vec<PathBuf>,
    },
}

impl Compare {
    /// Runs the engines and writes the comparison's tables (and figure, three-way).
    pub fn execute(
        &self,
        prov: &mut Provenance,
        observer: &dyn Observer,
    ) -> Result<CompareOutcome, RunError> {
        let (b, run) = self.rapier.resolve(&self.body, prov)?;
        if let Some(engines) = &self.engines {
            crate::experiment::engines::check_engines(engines).map_err(|_| {
                super::bad(
                    "engines",
                    engines.join(","),
                    "the three-way comparison takes rapier,mujoco",
                )
            })?;
            return self
                .engines(&b, &run, prov, observer)
                .map_err(|e| RunError::at(&self.body, e));
        }
        let message = format!(
            "{} rapier{}",
            b.name,
            if self.richardson { " ×3" } else { "" }
        );
        let (rows, summary) = counting_steps(observer, "rapier steps", &message, |p| {
            crate::experiment::compare_body_observed(&b, &run, self.richardson, p)
        })
        .map_err(|e| RunError::at(&self.body, e))?;
        let files = crate::experiment::compare::write_tables(&rows, &summary, &self.out, prov)?;
        Ok(CompareOutcome::Pair {
            verdict: summary.verdict,
            files: files.to_vec(),
        })
    }

    /// The three-way comparison, its tables and figure.
    #[cfg(feature = "mujoco")]
    fn engines(
        &self,
        b: &Body,
        run: &RapierRun,
        prov: &mut Provenance,
        observer: &dyn Observer,
    ) -> Result<CompareOutcome, RunError> {
        super::record_mujoco(prov);
        let message = format!(
            "{} rapier{} and MuJoCo",
            b.name,
            if self.richardson { " ×3" } else { "" }
        );
        let (rows, summary) = counting_steps(observer, "rapier steps", &message, |p| {
            crate::experiment::engines::compare_engines(b, run, self.mujoco_dt, self.richardson, p)
        })?;
        let out = &self.out;
        let mut files =
            crate::experiment::engines::write_tables(&b.name, &rows, &summary, out, prov)?.to_vec();
        files.push(crate::report::draw::draw_engines(
            &b.name, &rows, &summary, out,
        )?);
        Ok(CompareOutcome::Engines { summary, files })
    }

    /// The three-way comparison in a build without MuJoCo: says how to get it.
    #[cfg(not(feature = "mujoco"))]
    fn engines(
        &self,
        _: &Body,
        _: &RapierRun,
        _: &mut Provenance,
        _: &dyn Observer,
    ) -> Result<CompareOutcome, RunError> {
        Err(super::full::mujoco_not_built("engines"))
    }
}

impl std::fmt::Display for CompareOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompareOutcome::Pair { verdict, files } => {
                writeln!(f, "{verdict}")?;
                writeln!(f, "{}", wrote(files))
            }
            CompareOutcome::Engines { summary, files } => {
                for s in summary {
                    writeln!(f, "{s}")?;
                }
                writeln!(f, "{}", wrote(files))
            }
        }
    }
}
