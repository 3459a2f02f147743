//! The report: the tables and figures for papers. [`paper`] is the pipeline that makes all of
//! `results/` as typed steps; [`draw`] draws the figures from the tables read back typed.
//!
//! [`figures`] holds one file per figure and [`contour`] the level curves they draw.

pub mod contour;
pub mod convergence;
pub mod draw;
pub mod evidence;
pub mod figures;
pub mod paper;

use std::path::PathBuf;

/// A report that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The bodies directory holds no shipped bodies.
    #[error("{}: no shipped bodies here (run from the repository root, or give --bodies)", dir.display())]
    NoBodies {
        /// The directory.
        dir: PathBuf,
    },
    /// A step's command failed.
    #[error("step {index}: {line}: {message}")]
    Step {
        /// The step, from 1.
        index: usize,
        /// The step's command line.
        line: String,
        /// The command's error.
        message: String,
    },
    /// A step did not write one of its files.
    #[error("step {index}: {line} did not write {file}")]
    StepDidNotWrite {
        /// The step, from 1.
        index: usize,
        /// The step's command line.
        line: String,
        /// The missing file.
        file: String,
    },
    /// A file of an earlier run that cannot be removed.
    #[error("removing {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// A table that is missing, unreadable or lacks what a figure needs.
    #[error("{}: {message}", path.display())]
    Table {
        /// The table.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A table made from another version of the body file.
    #[error("{}: made from a body with hash {found} but {body} has hash {want}: regenerate the table or give the body it was made from", table.display())]
    BodyChanged {
        /// The table.
        table: PathBuf,
        /// The hashes in its sidecar.
        found: String,
        /// The body.
        body: String,
        /// The body file's hash now.
        want: String,
    },
    /// The body file.
    #[error(transparent)]
    Body(#[from] crate::body::BodyError),
    /// The body's mass geometry failed.
    #[error(transparent)]
    Geometry(#[from] crate::geometry::GeometryError),
    /// Writing a file or reading a sidecar.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// Drawing a figure.
    #[error(transparent)]
    Figure(#[from] figures::FigureError),
}

impl ReportError {
    /// A stable identifier, e.g. `report.body_changed`; a wrapped error keeps its own.
    pub fn kind(&self) -> String {
        match self {
            ReportError::NoBodies { .. } => "report.no_bodies".to_owned(),
            ReportError::Step { .. } => "report.step".to_owned(),
            ReportError::StepDidNotWrite { .. } => "report.step_did_not_write".to_owned(),
            ReportError::Io { .. } => "report.io".to_owned(),
            ReportError::Table { .. } => "report.table".to_owned(),
            ReportError::BodyChanged { .. } => "report.body_changed".to_owned(),
            ReportError::Body(e) => e.kind(),
            ReportError::Geometry(e) => e.kind().to_owned(),
            ReportError::Output(e) => e.kind().to_owned(),
            ReportError::Figure(_) => "report.figure".to_owned(),
        }
    }
}
