//! The report: the figures for papers. [`draw`] draws them from the tables read back typed
//! (the pipelines that make the tables are the `studies`).
//!
//! [`figures`] holds one file per figure and [`contour`] the level curves they draw.

pub mod contour;
pub mod draw;
pub mod figures;

use std::path::PathBuf;

/// The bodies run by rapier in the paper's comparisons and dt studies (their figures).
pub const RAPIER_BODIES: [&str; 2] = ["symmetric", "rotor_case1"];
/// The body whose trajectory the portrait, sphere and action figures show.
pub const FIGURE_BODY: &str = "rotor_case1";

/// The shipped bodies with links, drawn at a few τ (`figures/body_<name>.png`).
pub const LINK_BODIES: [&str; 5] = ["panels", "arm", "wobble", "satellite_urdf", "arm_mjcf"];

/// The τ at which the link bodies are drawn.
pub const BODY_TAUS: [f64; 4] = [0.0, 0.4, 0.6, 1.0];

/// A report that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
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
    Geometry(#[from] crate::mass_geometry::GeometryError),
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
            ReportError::Table { .. } => "report.table".to_owned(),
            ReportError::BodyChanged { .. } => "report.body_changed".to_owned(),
            ReportError::Body(e) => e.kind(),
            ReportError::Geometry(e) => e.kind().to_owned(),
            ReportError::Output(e) => e.kind().to_owned(),
            ReportError::Figure(_) => "report.figure".to_owned(),
        }
    }
}
