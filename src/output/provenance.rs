//! What made a table: a [`Provenance`] value (the command line, every setting, the values the
//! command worked out itself, the body files with their hashes), written next to each table as
//! `<file>.provenance.toml` ([`Sidecar`], serialised with serde and `toml`).
//!
//! No time stamp: the same run gives the same sidecar. The sidecar names the commit of the
//! crate's source and the source paths that differed from it when the table was written (the
//! code, `Cargo.toml`, `Cargo.lock`, and the body, model and table files the run read), not
//! whether the working tree differed (a run writing into the repository makes it differ
//! itself). It also holds the FNV-1a digest of its table: a table rewritten with the same
//! bytes by the same settings keeps the sidecar it had when that one came from unchanged
//! source (the older record is as true of the same bytes), so rerunning a committed result
//! leaves the tracked files as they were.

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
    /// Other files the run read that made its tables (a body's model or inertia table).
    pub sources: Vec<PathBuf>,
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

    /// Records another file the run read (a body's model or table).
    pub fn record_source(&mut self, file: &Path) {
        self.sources.push(file.to_path_buf());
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
        let digest = std::fs::read(path)
            .map(|b| format!("{:016x}", crate::digest::fnv1a64(&b)))
            .unwrap_or_default();
        let read: Vec<PathBuf> = self
            .bodies
            .iter()
            .map(|b| PathBuf::from(&b.file))
            .chain(self.sources.iter().cloned())
            .collect();
        let (commit, changes) = source_state(&read);
        let sidecar = Sidecar {
            file: path
                .file_name()
                .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
            rows,
            crate_version: concat!("overturn ", env!("CARGO_PKG_VERSION")).to_owned(),
            git_commit: commit,
            source_changes: changes,
            table_fnv1a64: digest,
            command_line: self.command_line.clone(),
            settings: self.settings.clone(),
            resolved: self.resolved.clone(),
            units,
            bodies: self.bodies.clone(),
        };
        let side = Sidecar::path_of(path);
        // The same bytes by the same settings, recorded from unchanged source: that record
        // stays (it is as true of these bytes, and the tracked files do not change).
        if let Ok(old) = Sidecar::read(path) {
            if old.source_changes.is_empty()
                && !old.git_commit.is_empty()
                && old.git_commit != "unknown"
                && old.same_result(&sidecar)
            {
                return Ok(());
            }
        }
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
    /// The git commit of the crate's source, or "unknown" (no repository, no git).
    pub git_commit: String,
    /// The source paths (code, `Cargo.toml`, `Cargo.lock`, the files the run read) that differed
    /// from that commit when the table was written; empty when none did.
    #[serde(default)]
    pub source_changes: Vec<String>,
    /// FNV-1a 64 of the table's bytes, as 16 hex digits.
    #[serde(default)]
    pub table_fnv1a64: String,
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
    /// The same table (bytes, rows) by the same settings, values, units and bodies: everything
    /// but where and by which build it was made.
    pub fn same_result(&self, other: &Sidecar) -> bool {
        // A sidecar read back has its tables' keys in TOML's sorted order: compared as sets.
        let set = |e: &Entries| {
            let mut v = e.0.clone();
            v.sort();
            v
        };
        !self.table_fnv1a64.is_empty()
            && (&self.file, self.rows, &self.table_fnv1a64, &self.bodies)
                == (&other.file, other.rows, &other.table_fnv1a64, &other.bodies)
            && set(&self.settings) == set(&other.settings)
            && set(&self.resolved) == set(&other.resolved)
            && set(&self.units) == set(&other.units)
    }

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

/// The paths of the crate's own source, relative to its root: what a change of would make
/// another program.
const SOURCE_PATHS: [&str; 4] = ["src", "Cargo.toml", "Cargo.lock", "build.rs"];

/// The commit of the crate's source (the repository at the crate's root, where it was built)
/// and the source paths that differ from it: the code ([`SOURCE_PATHS`]) and those of `read`
/// inside the repository (files outside it are not versioned here and are named by their hash
/// in the sidecar). "unknown" and nothing where git or the repository is missing. The commit is
/// asked once per process, the changes once per set of files read.
fn source_state(read: &[PathBuf]) -> (String, Vec<String>) {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static COMMIT: OnceLock<Option<(PathBuf, String)>> = OnceLock::new();
    static CHANGES: OnceLock<Mutex<HashMap<Vec<PathBuf>, Vec<String>>>> = OnceLock::new();
    let git = |dir: &Path, args: &[&str]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(dir)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let Some((root, commit)) = COMMIT
        .get_or_init(|| {
            let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
            let root = git(crate_dir, &["rev-parse", "--show-toplevel"])?;
            let commit = git(crate_dir, &["rev-parse", "HEAD"])?;
            Some((PathBuf::from(root.trim()), commit.trim().to_owned()))
        })
        .clone()
    else {
        return ("unknown".to_owned(), Vec::new());
    };
    let cache = CHANGES.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(c) = cache.lock().ok().and_then(|m| m.get(read).cloned()) {
        return (commit, c);
    }
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths: Vec<PathBuf> = SOURCE_PATHS.iter().map(|p| crate_dir.join(p)).collect();
    for f in read {
        if let Ok(abs) = f.canonicalize() {
            if abs.starts_with(&root) {
                paths.push(abs);
            }
        }
    }
    let mut args: Vec<String> = vec![
        "status".into(),
        "--porcelain".into(),
        "--untracked-files=all".into(),
        "--".into(),
    ];
    args.extend(
        paths
            .iter()
            .filter(|p| p.exists())
            .map(|p| p.display().to_string()),
    );
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let changes: Vec<String> = match git(&root, &refs) {
        Some(out) => out
            .lines()
            .filter(|l| l.len() > 3)
            .map(|l| l[3..].trim().to_owned())
            .collect(),
        // git could not tell: say so rather than claim a clean source.
        None => vec!["(git status failed)".to_owned()],
    };
    if let Ok(mut m) = cache.lock() {
        m.insert(read.to_vec(), changes.clone());
    }
    (commit, changes)
}
