//! Single runs assembled from the stages: the adiabatic prediction ([`predict`]), a
//! reduced-model run ([`reduced`]), a rapier run ([`full`]), rapier against the reduced model
//! ([`compare`]), the rapier dt study ([`mod@dt_study`]), and their Richardson extrapolation
//! ([`richardson`]).

pub mod compare;
pub mod dt_study;
pub mod full;
pub mod predict;
pub mod reduced;
pub mod richardson;

pub use compare::{compare_body, compare_body_observed, CompareRow, CompareSummary};
pub use dt_study::{dt_study, dt_study_observed, DtStudyRow};
pub use full::{full_body, full_body_observed, FullBodyRun, FullSummary};
pub use predict::{predict_body, PredictRun, PredictSummary, SLOW_TABLE_INTERVALS};
pub use reduced::{reduced_body, ReducedRun, ReducedSummary, REDUCED_DEFAULT_SAMPLES};

use crate::full::FullError;
use crate::geometry::GeometryError;
use crate::reduced::ReducedError;
use crate::theory::TheoryError;

/// Runs that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// Mass geometry.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Theory.
    #[error(transparent)]
    Theory(#[from] TheoryError),
    /// Reduced model.
    #[error(transparent)]
    Reduced(#[from] ReducedError),
    /// Rapier model.
    #[error(transparent)]
    Full(#[from] FullError),
    /// One of several parallel rapier runs panicked.
    #[error("a rapier run panicked")]
    RunPanicked,
}

impl ExperimentError {
    /// A stable identifier: the wrapped stage's kind, or `experiment.run_panicked`.
    pub fn kind(&self) -> &'static str {
        match self {
            ExperimentError::Geometry(e) => e.kind(),
            ExperimentError::Theory(e) => e.kind(),
            ExperimentError::Reduced(e) => e.kind(),
            ExperimentError::Full(e) => e.kind(),
            ExperimentError::RunPanicked => "experiment.run_panicked",
        }
    }
}
