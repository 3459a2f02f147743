//! The durable samples file of a capture run (and of a shard of any sharded run): every finished chunk appended and synced to
//! `<samples>.partial`, the run's identity in `<body>_capture.run` beside it, and on resume the
//! whole rows read back (a row cut by the interruption is dropped).
//!
//! The samples file appears under its own name, complete, only when the run has finished.

use crate::ensemble::{CaptureSample, EnsembleError};
use crate::output::{write_atomic, OutputError};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The samples file of a durable run, appended chunk by chunk.
#[derive(Debug)]
pub struct SamplesFile {
    path: PathBuf,
    header: bool,
}

impl SamplesFile {
    /// The partial file of the samples table `samples`.
    fn partial_of(samples: &Path) -> PathBuf {
        let mut p = samples.as_os_str().to_owned();
        p.push(".partial");
        PathBuf::from(p)
    }

    /// The partial file of `samples`, not read or written yet.
    pub fn at(samples: &Path) -> Self {
        SamplesFile {
            path: Self::partial_of(samples),
            header: false,
        }
    }

    /// The partial file of `samples` that already holds what came before it (a shard's
    /// header, and rows if `has_rows`): appending goes on from there.
    pub fn continuing(samples: &Path, has_rows: bool) -> Self {
        SamplesFile {
            path: Self::partial_of(samples),
            header: has_rows,
        }
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether any row has been written (a header is written with the first rows).
    pub fn has_rows(&self) -> bool {
        self.header
    }

    /// Appends rows (with the header first if the file has none yet), flushed and synced.
    pub fn append<T: serde::Serialize>(&mut self, rows: &[T]) -> Result<(), OutputError> {
        let bytes = encode(&self.path, rows, !self.header)?;
        // The rows first, then their digests: a crash between leaves rows without digests,
        // which a resume treats as not written.
        append_synced(&self.path, &bytes)?;
        let digests = line_digests(&bytes, !self.header);
        append_synced(&digests_of(&self.path), digests.as_bytes())?;
        self.header = self.header || !rows.is_empty();
        Ok(())
    }

    /// Replaces the file by `rows` (atomically).
    pub fn rewrite(&mut self, rows: &[CaptureSample]) -> Result<(), OutputError> {
        let bytes = encode(&self.path, rows, true)?;
        write_with_digests(&self.path, &bytes)?;
        self.header = !rows.is_empty();
        Ok(())
    }

    /// The whole rows, in index order, of every point `(ε, spin scale)` of an ensemble of `n`
    /// samples per point (a row cut by the interruption is dropped, and later points had not
    /// started), with the file rewritten to hold exactly those.
    pub fn read_complete(
        &mut self,
        n: usize,
        points: &[(f64, f64)],
    ) -> Result<Vec<CaptureSample>, OutputError> {
        let rows: Vec<CaptureSample> = if self.path.exists() {
            read_checked_rows(&self.path, false)?
        } else {
            Vec::new()
        };
        let mut keep = Vec::new();
        for (eps, scale) in points {
            let mine: Vec<_> = rows
                .iter()
                .filter(|s| s.epsilon == *eps && s.spin_scale == *scale)
                .cloned()
                .collect();
            // Whole rows in index order: a row is written whole or cut (and dropped above).
            let whole = mine
                .iter()
                .enumerate()
                .take(n)
                .take_while(|(i, s)| s.index == *i as u64)
                .count();
            let done_here = whole == n;
            keep.extend(mine.into_iter().take(whole));
            if !done_here {
                break; // later points had not started
            }
        }
        self.rewrite(&keep)?;
        Ok(keep)
    }

    /// Moves the finished file into place as `samples`.
    /// Moves the finished file into place as `samples`, its digests beside it
    /// (`<samples>.digests`).
    pub fn finish(self, samples: &Path) -> Result<(), OutputError> {
        let io = |error| OutputError::Io {
            path: samples.to_path_buf(),
            error,
        };
        let digests = digests_of(&self.path);
        if digests.exists() {
            std::fs::rename(&digests, digests_of(samples)).map_err(io)?;
        }
        std::fs::rename(&self.path, samples).map_err(io)
    }

    /// Removes the file and its digests (a run that failed before computing anything).
    pub fn discard(self) {
        let _ = std::fs::remove_file(digests_of(&self.path));
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The digests of a run's data file: one line per row, FNV-1a 64 of the row's bytes (its line
/// without the newline) as 16 hex digits, in the order of the rows.
pub fn digests_of(path: &Path) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(".digests");
    PathBuf::from(p)
}

/// Appends `bytes` to `path`, flushed and synced.
fn append_synced(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |error| OutputError::Io {
        path: path.to_path_buf(),
        error,
    };
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    f.sync_data().map_err(io)
}

/// The data lines of `bytes` (whole lines; `#` comments skipped, and the first other line, the
/// CSV header, when `header`) with their 1-based line numbers and byte ranges.
fn data_lines(bytes: &[u8], header: bool) -> Vec<(u64, std::ops::Range<usize>)> {
    let mut out = Vec::new();
    let mut skip_header = header;
    let mut start = 0;
    let mut line = 0u64;
    while let Some(n) = bytes[start..].iter().position(|&b| b == b'\n') {
        line += 1;
        let end = start + n;
        let text = &bytes[start..end];
        if !text.starts_with(b"#") {
            if skip_header {
                skip_header = false;
            } else {
                out.push((line, start..end));
            }
        }
        start = end + 1;
    }
    out
}

/// The digest lines of the data lines of `bytes` (see [`data_lines`]). The rows are hashed in
/// parallel: a run appends its chunks between computing them, so this is time the other
/// threads wait (FNV-1a takes ~4 cycles a byte; a batched run of 10⁶ samples writes 169 MB).
fn line_digests(bytes: &[u8], header: bool) -> String {
    use rayon::prelude::*;
    use std::fmt::Write as _;
    let digests: Vec<u64> = data_lines(bytes, header)
        .into_par_iter()
        .map(|(_, r)| crate::digest::fnv1a64(&bytes[r]))
        .collect();
    let mut out = String::with_capacity(17 * digests.len());
    for d in digests {
        let _ = writeln!(out, "{d:016x}");
    }
    out
}

/// Writes `bytes` (`#` comments, a CSV header, rows) as `path` atomically, and its digests.
pub(crate) fn write_with_digests(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    crate::output::write_atomic(&digests_of(path), line_digests(bytes, true).as_bytes())?;
    crate::output::write_atomic(path, bytes)
}

/// The whole rows of a run's file that are the rows written there: each row's bytes against its
/// digest ([`digests_of`]). A row that differs is an error naming the file, its line and row; rows
/// past the last digest were not finished (a crash between a chunk and its digests) and are left
/// out, unless `complete` (a finished shard), where every row must have its digest.
pub(crate) fn read_checked_rows<T: serde::de::DeserializeOwned>(
    path: &Path,
    complete: bool,
) -> Result<Vec<T>, OutputError> {
    let bytes = std::fs::read(path).map_err(|error| OutputError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let lines = data_lines(&bytes, true);
    let digests: Vec<String> = match std::fs::read(digests_of(path)) {
        Ok(d) => {
            let whole = d.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            String::from_utf8_lossy(&d[..whole])
                .lines()
                .map(str::to_owned)
                .collect()
        }
        Err(_) if lines.is_empty() => Vec::new(),
        Err(_) => {
            return Err(OutputError::Unchecked {
                path: path.to_path_buf(),
                why: format!("its digests ({}) are missing", digests_of(path).display()),
            })
        }
    };
    // Without data lines: the header and comments, never a torn row after them.
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let mut end = lines.first().map_or(whole, |(_, r)| r.start);
    for (row, (line, r)) in lines.iter().enumerate() {
        match digests.get(row) {
            Some(d) if *d == format!("{:016x}", crate::digest::fnv1a64(&bytes[r.clone()])) => {
                end = r.end + 1;
            }
            Some(_) => {
                return Err(OutputError::AlteredRow {
                    path: path.to_path_buf(),
                    line: *line,
                    row: row as u64 + 1,
                })
            }
            None if complete => {
                return Err(OutputError::Unchecked {
                    path: path.to_path_buf(),
                    why: format!("row {} (line {line}) has no digest", row + 1),
                })
            }
            None => break,
        }
    }
    rows_of(&bytes[..end.min(bytes.len())])
}

/// The rows of CSV bytes (`#` comments allowed), up to the first that does not parse.
fn rows_of<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<Vec<T>, OutputError> {
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(bytes);
    let mut rows = Vec::new();
    for rec in r.deserialize::<T>() {
        match rec {
            Ok(s) => rows.push(s),
            Err(_) => break,
        }
    }
    Ok(rows)
}

/// The rows of a file appended row by row, up to the first that is not whole: the bytes after
/// the last newline are dropped first (a row cut by an interruption has lost its newline, and
/// a row cut inside its last field would otherwise still parse), then rows are read until one
/// does not parse. Lines starting with `#` are comments.
#[cfg(test)]
pub(crate) fn read_whole_rows<T: serde::de::DeserializeOwned>(
    path: &Path,
) -> Result<Vec<T>, OutputError> {
    let bytes = std::fs::read(path).map_err(|error| OutputError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    rows_of(&bytes[..whole])
}

/// CSV bytes of `rows`, with or without the header.
pub(crate) fn encode<T: serde::Serialize>(
    path: &Path,
    rows: &[T],
    header: bool,
) -> Result<Vec<u8>, OutputError> {
    let csv_err = |error| OutputError::Csv {
        path: path.to_path_buf(),
        error,
    };
    let mut w = csv::WriterBuilder::new()
        .has_headers(header)
        .from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(csv_err)?;
    }
    w.into_inner().map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        error: e.into_error(),
    })
}

/// What identifies a run, written beside its partial samples file: `--resume` continues only
/// the run it identifies.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunIdentity {
    path: PathBuf,
    text: String,
}

impl RunIdentity {
    /// The identity `text` of the run whose file is `path`.
    pub fn new(path: PathBuf, text: String) -> Self {
        RunIdentity { path, text }
    }

    /// Starts a new run: refuses when an interrupted one is there, else writes the identity
    /// and an empty samples file.
    pub fn start(&self, samples: &mut SamplesFile) -> Result<(), EnsembleError> {
        if samples.path().exists() {
            return Err(EnsembleError::RunInProgress {
                partial: samples.path().to_path_buf(),
            });
        }
        write_atomic(&self.path, self.text.as_bytes())?;
        samples.rewrite(&[])?;
        Ok(())
    }

    /// Checks that the interrupted run here is this one.
    pub fn check(&self) -> Result<(), EnsembleError> {
        let found = std::fs::read_to_string(&self.path).map_err(|_| {
            EnsembleError::BadResume(format!(
                "no interrupted run here ({} missing)",
                self.path.display()
            ))
        })?;
        if found == self.text {
            Ok(())
        } else {
            Err(EnsembleError::OtherRun {
                path: self.path.clone(),
                file: "interrupted run",
                differences: crate::ensemble::identity::differences(&self.text, &found),
            })
        }
    }

    /// Removes the identity file (the run is finished, or failed before computing anything).
    pub fn remove(&self) {
        let _ = std::fs::remove_file(&self.path);
    }
}
