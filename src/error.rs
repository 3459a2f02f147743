//! The crate's error: one variant per stage, each wrapping that stage's own error type.
//!
//! Every error that comes from input names where the input came from (file), which field,
//! and the value found there. [`Error::kind`] gives a stable identifier for scripts and tests.

use crate::body::BodyError;
use crate::mass_geometry::GeometryError;
use crate::output::OutputError;
use crate::rapier::RapierError;
use crate::reduced::ReducedError;
use crate::theory::TheoryError;

/// Any error of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Body file.
    #[error(transparent)]
    Body(#[from] BodyError),
    /// Mass geometry.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Theory.
    #[error(transparent)]
    Theory(#[from] TheoryError),
    /// Output.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A setting out of its range (a single run's).
    #[error(transparent)]
    Setting(#[from] crate::setting::SettingError),
    /// One of several parallel runs panicked.
    #[error("a run panicked")]
    RunPanicked,
    /// Ensembles.
    #[error(transparent)]
    Ensemble(#[from] crate::ensemble::EnsembleError),
    /// Tables and figures for papers.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// Full (rapier) model.
    #[error(transparent)]
    Rapier(#[from] RapierError),
    /// Reduced-model integration.
    #[error(transparent)]
    Reduced(#[from] ReducedError),
    /// MuJoCo: the MJCF export and the engine.
    #[error(transparent)]
    Mujoco(#[from] crate::mujoco::MujocoError),
    /// A full-dynamics run past one of its health guards (its tables written).
    #[error(transparent)]
    FullGuard(#[from] crate::full::GuardFailure),
}

impl Error {
    /// A stable identifier of the kind of error, for scripts and tests: `body.read`,
    /// `body.syntax` (TOML syntax, unknown or missing fields, wrong types),
    /// `body.invalid.<problem>` (with the field in the message), `geometry.<what>`,
    /// `theory.<what>`, `run.<what>`, `ensemble.<what>`, `full.<what>`, `reduced.<what>`, `output.<what>`; a setting out of its range `<stage>.setting`.
    /// An error that wraps a mass-geometry failure has the geometry's kind.
    pub fn kind(&self) -> String {
        match self {
            Error::Body(e) => e.kind(),
            Error::Geometry(e) => e.kind().to_owned(),
            Error::Theory(e) => e.kind().to_owned(),
            Error::Output(e) => e.kind().to_owned(),
            Error::Setting(_) => "run.setting".to_owned(),
            Error::RunPanicked => "run.panicked".to_owned(),
            Error::Ensemble(e) => e.kind().to_owned(),
            Error::Report(e) => e.kind(),
            Error::Rapier(e) => e.kind().to_owned(),
            Error::Mujoco(e) => e.kind().to_owned(),
            Error::Reduced(e) => e.kind().to_owned(),
            Error::FullGuard(e) => e.kind().to_owned(),
        }
    }

    /// The setting out of its range that this error is, at any depth of the stages (a run's
    /// rapier model, an ensemble's reduced model, …): what the caller set, to be named as the
    /// caller knows it (the command line, by its flag).
    pub fn setting(&self) -> Option<&crate::setting::SettingError> {
        use crate::ensemble::EnsembleError as En;
        match self {
            Error::Rapier(RapierError::Setting(e))
            | Error::Reduced(ReducedError::Setting(e))
            | Error::Mujoco(crate::mujoco::MujocoError::Setting(e))
            | Error::Setting(e)
            | Error::Ensemble(En::Setting(e))
            | Error::Ensemble(En::Rapier(RapierError::Setting(e)))
            | Error::Ensemble(En::Reduced(ReducedError::Setting(e))) => Some(e),
            _ => None,
        }
    }
}
