//! Single runs assembled from the stages: the adiabatic prediction ([`predict`]), a
//! reduced-model run ([`reduced`]), a rapier run ([`full`]), rapier against the reduced model
//! ([`compare`]), the rapier dt study ([`mod@dt_study`]), and their Richardson extrapolation
//! ([`richardson`]).

pub mod compare;
pub mod dt_study;
pub mod engines;
pub mod full;
pub mod predict;
pub mod reduced;
pub mod richardson;

pub use compare::{compare_body, compare_body_observed, CompareRow, CompareSummary};
pub use dt_study::{dt_study, dt_study_observed, DtStudyRow};
pub use full::{full_body, full_body_observed, FullBodyRun, FullSummary};
pub use predict::{predict_body, PredictRun, PredictSummary, SLOW_TABLE_INTERVALS};
pub use reduced::{reduced_body, ReducedRun, ReducedSummary, REDUCED_DEFAULT_SAMPLES};

use crate::body::Body;
use crate::rapier::RapierOptions;

use crate::geometry::GeometryError;
use crate::rapier::RapierError;
use crate::reduced::ReducedError;
use crate::theory::TheoryError;

/// Default number of rows of a rapier run's trajectory table.
pub const RAPIER_DEFAULT_ROWS: usize = 2000;

/// How a rapier run ([`full_body`], [`compare_body`], [`dt_study()`]) is made. [`Default`]: the
/// body file's ε, the whole horizon K/ε, [`RAPIER_DEFAULT_ROWS`] rows, the rapier model's
/// defaults; the `with_*` setters check their value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RapierRun {
    /// ε (none: the body file's).
    pub eps: Option<f64>,
    /// End time (none: K/ε).
    pub t_end: Option<f64>,
    /// Rows of the trajectory table.
    pub rows: usize,
    /// The rapier model's settings.
    pub full: RapierOptions,
}

impl Default for RapierRun {
    fn default() -> Self {
        RapierRun {
            eps: None,
            t_end: None,
            rows: RAPIER_DEFAULT_ROWS,
            full: RapierOptions::default(),
        }
    }
}

impl RapierRun {
    /// ε, in (0, 1).
    pub fn with_eps(mut self, eps: f64) -> Result<Self, ExperimentError> {
        if !crate::body::valid_epsilon(eps) {
            return Err(ExperimentError::BadOption {
                what: "eps",
                value: eps.to_string(),
            });
        }
        self.eps = Some(eps);
        Ok(self)
    }

    /// The end time (finite, positive).
    pub fn with_t_end(mut self, t_end: f64) -> Result<Self, ExperimentError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(ExperimentError::BadOption {
                what: "t_end",
                value: t_end.to_string(),
            });
        }
        self.t_end = Some(t_end);
        Ok(self)
    }

    /// Rows of the trajectory table, in [1, [`crate::reduced::MAX_ROWS`]].
    pub fn with_rows(mut self, rows: usize) -> Result<Self, ExperimentError> {
        if rows == 0 || rows > crate::reduced::MAX_ROWS {
            return Err(ExperimentError::BadOption {
                what: "rows",
                value: rows.to_string(),
            });
        }
        self.rows = rows;
        Ok(self)
    }

    /// The rapier model's settings (checked by [`RapierOptions`]'s own setters).
    pub fn with_full(mut self, full: RapierOptions) -> Self {
        self.full = full;
        self
    }

    /// ε for `body`: the one set, or the body file's.
    pub fn eps_for(&self, body: &Body) -> f64 {
        self.eps.unwrap_or(body.spec.experiment.epsilon)
    }
}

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
    Rapier(#[from] RapierError),
    /// MuJoCo model.
    #[error(transparent)]
    Mujoco(#[from] crate::mujoco::MujocoError),
    /// One of several parallel rapier runs panicked.
    #[error("a rapier run panicked")]
    RunPanicked,
    /// An option out of its range.
    #[error("{what} = {value}: out of range")]
    BadOption {
        /// The option.
        what: &'static str,
        /// The option's value, as given.
        value: String,
    },
}

impl ExperimentError {
    /// A stable identifier: the wrapped stage's kind, or `experiment.run_panicked`.
    pub fn kind(&self) -> &'static str {
        match self {
            ExperimentError::Geometry(e) => e.kind(),
            ExperimentError::Theory(e) => e.kind(),
            ExperimentError::Reduced(e) => e.kind(),
            ExperimentError::Rapier(e) => e.kind(),
            ExperimentError::Mujoco(e) => e.kind(),
            ExperimentError::RunPanicked => "experiment.run_panicked",
            ExperimentError::BadOption { .. } => "experiment.bad_option",
        }
    }
}
