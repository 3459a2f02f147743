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

use std::path::{Path, PathBuf};

/// Creates the output folder `dir` and its parents; a path (or a parent) that is a file is
/// [`OutputError::NotAFolder`], naming it.
pub fn create_folder(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|error| {
        match dir.ancestors().find(|a| a.exists() && !a.is_dir()) {
            Some(file) => OutputError::NotAFolder {
                path: file.to_path_buf(),
            },
            None => OutputError::Io {
                path: dir.to_path_buf(),
                error,
            },
        }
    })
}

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
    /// A row of a run's file that is not the row written there (its digest differs): a file
    /// changed by hand or damaged.
    #[error("{}: line {line} (row {row}) is not the row written there (its digest differs: changed or damaged); restore the file, or start the run again", path.display())]
    AlteredRow {
        /// The file.
        path: PathBuf,
        /// Its line (1-based).
        line: u64,
        /// The row (1-based, after the header).
        row: u64,
    },
    /// A run's file whose rows cannot be checked: its digests are missing or short.
    #[error("{}: {why}: its rows cannot be checked; start the run again", path.display())]
    Unchecked {
        /// The file.
        path: PathBuf,
        /// What is missing.
        why: String,
    },
    /// An output folder whose path names a file that is not a folder.
    #[error("{}: the output path is a file, not a folder (give --out a folder)", path.display())]
    NotAFolder {
        /// The path (the output folder, or the part of it that is a file).
        path: PathBuf,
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
            OutputError::AlteredRow { .. } => "output.altered_row",
            OutputError::Unchecked { .. } => "output.unchecked",
            OutputError::NotAFolder { .. } => "output.not_a_folder",
        }
    }
}
