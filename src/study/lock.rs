//! One writer per output directory: a lock file holding the writer's process id, taken
//! before a run touches the directory and removed when it ends. A second run into the same
//! directory is refused (it would compute every state again and interleave its checkpoint
//! lines with the first's); a lock whose holder is gone (killed) is taken over.

use crate::error::Error;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The lock file's name inside an output directory.
pub const LOCK_FILE: &str = ".tubewrap.lock";

/// The held lock of one output directory; dropping it releases the directory.
#[derive(Debug)]
pub struct OutLock {
    path: PathBuf,
}

impl OutLock {
    /// Take the lock of `out` (created if missing), or say who holds it.
    pub fn acquire(out: &Path) -> Result<Self, Error> {
        std::fs::create_dir_all(out)
            .map_err(|e| Error::io(format!("cannot create {}", out.display()), e))?;
        let path = out.join(LOCK_FILE);
        // Twice at most: once more after removing a dead holder's lock.
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    let _ = writeln!(f, "{}", std::process::id());
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => match holder(&path) {
                    Some(pid) if alive(pid) => return Err(busy(out, &path, pid)),
                    _ => {
                        let _ = std::fs::remove_file(&path);
                    }
                },
                Err(e) => return Err(Error::io(format!("cannot create {}", path.display()), e)),
            }
        }
        Err(Error::Unavailable(format!(
            "cannot take the lock {} (another run keeps creating it)",
            path.display()
        )))
    }
}

impl Drop for OutLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The process id written in a lock file (None while it is being written or if garbled).
fn holder(path: &Path) -> Option<u32> {
    std::fs::read_to_string(path).ok()?.trim().parse().ok()
}

/// Whether process `pid` runs: by /proc where there is one; elsewhere assumed (the user is
/// told which file to remove).
fn alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

fn busy(out: &Path, lock: &Path, pid: u32) -> Error {
    Error::Unavailable(format!(
        "another tubewrap (process {pid}) is writing to {}: wait for it to finish (this run \
         would then reuse its states), or remove {} if that process is not a tubewrap run",
        out.display(),
        lock.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_directory_is_refused_and_a_dead_holders_lock_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let held = OutLock::acquire(dir.path()).unwrap();
        let again = OutLock::acquire(dir.path()).unwrap_err().to_string();
        assert!(again.contains(&std::process::id().to_string()), "{again}");
        drop(held);
        assert!(!dir.path().join(LOCK_FILE).exists());
        // A lock left by a process that is gone (no process has id u32::MAX).
        std::fs::write(dir.path().join(LOCK_FILE), format!("{}\n", u32::MAX)).unwrap();
        let taken = OutLock::acquire(dir.path()).unwrap();
        drop(taken);
    }
}
