//! One writer per run: an exclusive OS advisory lock (`flock` on Unix) on a lock file beside
//! the files a run writes, held for the run's whole life, with the holder's host and PID
//! written in it.
//!
//! The lock belongs to the open file, not to the file's existence: a process that dies (killed,
//! out of memory, a node lost) releases it with its descriptors, so the lock file it leaves
//! behind does not block the next run or `--resume`. The holder removes the file when it
//! finishes; a process that opened the old file just before it was removed sees, after locking
//! it, that the path no longer names the file it locked, and tries again on the new one.

use super::OutputError;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Attempts at a lock whose file is replaced under us before giving up (each attempt only
/// races a holder that is finishing at that moment).
const ATTEMPTS: usize = 8;

/// An exclusive lock on a run's lock file, released (and the file removed) when dropped.
#[derive(Debug)]
pub struct WriterLock {
    file: File,
    path: PathBuf,
    /// The outermost folder the lock created (none: its folder was there): removed with the
    /// lock when empty, so that a run refused after taking its lock leaves nothing behind.
    created: Option<PathBuf>,
}

/// This host's name, for the lock file.
fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_owned())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown-host".to_owned())
}

/// Whether `file` is still the file at `path` (not removed and replaced since it was opened).
#[cfg(unix)]
fn still_at(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn still_at(_file: &File, path: &Path) -> bool {
    path.exists()
}

impl WriterLock {
    /// Takes the lock at `path` (created if missing), or fails at once with
    /// [`OutputError::Locked`] naming the holder written in it. `what` says what the lock
    /// guards, for the holder's line ("capture rotor_case1", …).
    pub fn acquire(path: &Path, what: &str) -> Result<Self, OutputError> {
        let io = |error| OutputError::Io {
            path: path.to_path_buf(),
            error,
        };
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
        let created = dir.and_then(|d| {
            d.ancestors()
                .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
                .last()
                .map(Path::to_path_buf)
        });
        if let Some(dir) = dir {
            super::create_folder(dir)?;
        }
        for _ in 0..ATTEMPTS {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(path)
                .map_err(io)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let mut holder = String::new();
                    let _ = file.read_to_string(&mut holder);
                    return Err(OutputError::Locked {
                        path: path.to_path_buf(),
                        holder: holder.trim().to_owned(),
                    });
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
            }
            if !still_at(&file, path) {
                continue; // removed by a holder that just finished: lock the new file
            }
            file.set_len(0).map_err(io)?;
            file.rewind().map_err(io)?;
            writeln!(file, "{what}: host {} pid {}", host(), std::process::id()).map_err(io)?;
            file.sync_data().map_err(io)?;
            return Ok(WriterLock {
                file,
                path: path.to_path_buf(),
                created,
            });
        }
        Err(OutputError::Locked {
            path: path.to_path_buf(),
            holder: "(the lock file kept being replaced)".to_owned(),
        })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for WriterLock {
    fn drop(&mut self) {
        // Remove first, then release: a process that opened the file meanwhile finds it
        // replaced once it gets the lock, and starts again.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
        // The folders the lock made, innermost first, while empty (a run's files keep them).
        if let Some(top) = &self.created {
            for dir in self.path.ancestors().skip(1) {
                if std::fs::remove_dir(dir).is_err() || dir == top.as_path() {
                    break;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_writer_is_refused_with_the_holder_named_and_the_lock_is_freed_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.lock");
        let first = WriterLock::acquire(&p, "capture test").unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(
            text.contains(&format!("pid {}", std::process::id())),
            "{text}"
        );
        match WriterLock::acquire(&p, "capture test") {
            Err(OutputError::Locked { holder, .. }) => {
                assert!(holder.starts_with("capture test: host "), "{holder}")
            }
            other => panic!("second lock: {other:?}"),
        }
        drop(first);
        assert!(!p.exists(), "the lock file stays after the run");
        let again = WriterLock::acquire(&p, "capture test").unwrap();
        assert_eq!(again.path(), p.as_path());
    }

    #[test]
    fn a_lock_file_left_without_a_holder_does_not_block() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.lock");
        std::fs::write(&p, "capture test: host gone pid 4242424\n").unwrap();
        let l = WriterLock::acquire(&p, "capture test").unwrap();
        let text = std::fs::read_to_string(l.path()).unwrap();
        assert!(!text.contains("4242424"), "{text}");
    }
}
