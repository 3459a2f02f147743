//! What made a table: a [`Provenance`] value (the command line, every setting, the values the
//! command worked out itself, the body files with their hashes), written next to each table as
//! `<file>.provenance.toml` ([`Sidecar`], serialised with serde and `toml`).
//!
//! No time stamp: the same run gives the same sidecar. The git commit is the only line that
//! depends on where the run was made.

use super::{write_atomic, OutputError, Row};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Ordered `key = value` pairs, written as a TOML table in their order.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Entries(pub Vec<(String, String)>);

impl Entries {
    /// Sets `key` to `value`, in place if the key is there, else at the end.
    pub fn set(&mut self, key: &str, value: impl std::fmt::Display) {
        let value = value.to_string();
        match self.0.iter_mut().find(|(k, _)| k == key) {
            Some(kv) => kv.1 = value,
            None => self.0.push((key.to_owned(), value)),
        }
    }
}

impl Serialize for Entries {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Entries {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Entries;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table of strings")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<Entries, A::Error> {
                let mut v = Vec::new();
                while let Some(kv) = a.next_entry::<String, String>()? {
                    v.push(kv);
                }
                Ok(Entries(v))
            }
        }
        d.deserialize_map(Visit)
    }
}

/// A body file a run read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct BodyRecord {
    /// The path as given.
    pub file: String,
    /// The body's name.
    pub name: String,
    /// FNV-1a 64 hash of the file's bytes, as 16 hex digits.
    pub fnv1a64: String,
}

/// What made the files of a run: the same for every table the run writes.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Provenance {
    /// The command line, as typed.
    pub command_line: String,
    /// Every argument of the command, given or default.
    pub settings: Entries,
    /// Values the command worked out itself (ε from the body file, default steps, the end time).
    pub resolved: Entries,
    /// The body files read.
    pub bodies: Vec<BodyRecord>,
}

impl Provenance {
    /// A provenance for `command_line` with its `settings`.
    pub fn new(command_line: String, settings: Entries) -> Self {
        Provenance {
            command_line,
            settings,
            ..Default::default()
        }
    }

    /// Records a value the command worked out itself.
    pub fn resolve(&mut self, key: &str, value: impl std::fmt::Display) {
        self.resolved.set(key, value);
    }

    /// Records a body file read by the run.
    pub fn record_body(&mut self, file: &Path, name: &str, hash: u64) {
        self.bodies.push(BodyRecord {
            file: file.display().to_string(),
            name: name.to_owned(),
            fnv1a64: format!("{hash:016x}"),
        });
    }

    /// Writes `rows` as the CSV table `path` and its sidecar.
    pub fn write_table<R: Row>(&self, path: &Path, rows: &[R]) -> Result<(), OutputError> {
        super::write_csv(path, rows)?;
        self.write_sidecar::<R>(path, rows.len())
    }

    /// Writes the sidecar of the table `path` (already written, with `rows` rows of `R`): the
    /// units are those of the columns in the file's header, in its order.
    pub fn write_sidecar<R: Row>(&self, path: &Path, rows: usize) -> Result<(), OutputError> {
        // The header of the table (none for a table without rows).
        let header: Vec<String> = csv::Reader::from_path(path)
            .ok()
            .and_then(|mut r| r.headers().ok().cloned())
            .map(|h| h.iter().map(str::to_owned).collect())
            .unwrap_or_default();
        let mut units = Entries::default();
        for col in &header {
            units.set(col, R::unit(col).unwrap_or("unknown"));
        }
        let sidecar = Sidecar {
            file: path
                .file_name()
                .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
            rows,
            crate_version: concat!("overturn ", env!("CARGO_PKG_VERSION")).to_owned(),
            git_commit: git_commit().to_owned(),
            command_line: self.command_line.clone(),
            settings: self.settings.clone(),
            resolved: self.resolved.clone(),
            units,
            bodies: self.bodies.clone(),
        };
        let side = Sidecar::path_of(path);
        let text = toml::to_string(&sidecar).map_err(|e| OutputError::Sidecar {
            path: side.clone(),
            message: e.to_string(),
        })?;
        write_atomic(&side, text.as_bytes())
    }
}

/// The sidecar of a table, `<file>.provenance.toml`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Sidecar {
    /// The table's file name.
    pub file: String,
    /// Its number of rows.
    pub rows: usize,
    /// The crate and its version.
    #[serde(rename = "crate")]
    pub crate_version: String,
    /// The git commit of the working directory (`-dirty` with local changes), or "unknown".
    pub git_commit: String,
    /// The command line.
    pub command_line: String,
    /// Every setting of the command.
    pub settings: Entries,
    /// The values the command worked out itself.
    pub resolved: Entries,
    /// The unit of every column.
    pub units: Entries,
    /// The body files read.
    #[serde(rename = "body", default)]
    pub bodies: Vec<BodyRecord>,
}

impl Sidecar {
    /// The sidecar's path for the table `table`.
    pub fn path_of(table: &Path) -> PathBuf {
        let mut side = table.as_os_str().to_owned();
        side.push(".provenance.toml");
        PathBuf::from(side)
    }

    /// Reads the sidecar of the table `table`.
    pub fn read(table: &Path) -> Result<Self, OutputError> {
        let path = Self::path_of(table);
        let text = std::fs::read_to_string(&path).map_err(|error| OutputError::Io {
            path: path.clone(),
            error,
        })?;
        toml::from_str(&text).map_err(|e| OutputError::Sidecar {
            path,
            message: e.to_string(),
        })
    }
}

/// The git commit of the working directory's repository (with `-dirty` for local changes), or
/// "unknown" where git or the repository is missing; asked once per process.
fn git_commit() -> &'static str {
    static COMMIT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    COMMIT.get_or_init(|| {
        let run = |args: &[&str]| {
            std::process::Command::new("git")
                .args(args)
                .output()
                .ok()
                .filter(|o| o.status.success())
                .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        };
        match run(&["rev-parse", "HEAD"]) {
            Some(c) if !c.is_empty() => {
                let dirty = run(&["status", "--porcelain", "--untracked-files=no"])
                    .is_some_and(|s| !s.is_empty());
                if dirty {
                    format!("{c}-dirty")
                } else {
                    c
                }
            }
            _ => "unknown".to_owned(),
        }
    })
}
