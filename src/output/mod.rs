//! Output: CSV tables written atomically and read back typed, the provenance sidecar of every
//! table, and the unit of every column (declared by the row types).
//!
//! This module is below every stage that writes rows: the row types implement [`Row`] next to
//! their definitions, so a column's unit lives with its field.

mod lock;
mod provenance;
mod table;
pub mod units;

pub use lock::WriterLock;
pub use provenance::{BodyRecord, Entries, Provenance, Sidecar};
pub use table::{read_csv, write_atomic, write_csv};
pub use units::Row;

use std::path::PathBuf;

/// Writing outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// I/O on an output file.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// CSV encoding.
    #[error("{}: {error}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV error.
        error: csv::Error,
    },
    /// Another process is writing the same run.
    #[error("{} is held by another run ({holder}): one writer per run", path.display())]
    Locked {
        /// The lock file.
        path: PathBuf,
        /// Who holds it, as the holder wrote it.
        holder: String,
    },
    /// A provenance sidecar that cannot be written or read.
    #[error("{}: {message}", path.display())]
    Sidecar {
        /// The sidecar.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl OutputError {
    /// A stable identifier: `output.io`, `output.csv`, `output.locked` or `output.sidecar`.
    pub fn kind(&self) -> &'static str {
        match self {
            OutputError::Io { .. } => "output.io",
            OutputError::Csv { .. } => "output.csv",
            OutputError::Locked { .. } => "output.locked",
            OutputError::Sidecar { .. } => "output.sidecar",
        }
    }
}
