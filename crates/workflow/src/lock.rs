//! The lock of a run directory: an advisory `flock` on `NAME.lock` beside it, held for the
//! run's lifetime. The kernel releases it when the process ends however it ends, so a lock
//! file left by a killed run stops no one, a reused process id cannot matter, and there is no
//! stale-lock takeover to race.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::os::unix::fs::MetadataExt as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, IoContext, Result};
use rustix::fs::{FlockOperation, flock};

/// A held lock on one run directory; dropping it removes the lock file and releases it.
#[derive(Debug)]
pub struct RunLock {
    /// The open lock file: the `flock` lasts as long as it is open.
    _held: File,
    path: PathBuf,
}

/// The directory `target` lies in (`.` for a bare name) and its file name.
pub fn parent_and_name(target: &Path) -> Result<(PathBuf, String)> {
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| Error::OutputDir(format!("the output directory {} needs a name", target.display())))?
        .to_string_lossy()
        .to_string();
    Ok((parent, name))
}

impl RunLock {
    /// Takes the lock of `target` (the file `NAME.lock` beside it, created with its parent
    /// directory if missing), or fails naming `target` when another run holds it.
    pub fn take(target: &Path) -> Result<Self> {
        let (parent, name) = parent_and_name(target)?;
        fs::create_dir_all(&parent).io(|| format!("creating {}", parent.display()))?;
        let path = parent.join(format!("{name}.lock"));
        // A holder removes the file before it lets go, so the file we locked may be gone or
        // replaced; then we lock whatever is there now. Each turn means another run finished.
        for _ in 0..1000 {
            let file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .io(|| format!("opening the lock {}", path.display()))?;
            match flock(&file, FlockOperation::NonBlockingLockExclusive) {
                Ok(()) => {}
                Err(e) if e == rustix::io::Errno::WOULDBLOCK => {
                    let pid = fs::read_to_string(&path).unwrap_or_default();
                    let who = match pid.trim() {
                        "" => String::new(),
                        p => format!(" (process {p})"),
                    };
                    return Err(Error::OutputDir(format!(
                        "another run{who} is writing {}; wait for it or choose another -o",
                        target.display()
                    )));
                }
                Err(e) => {
                    return Err(std::io::Error::from(e)).io(|| format!("locking {}", path.display()));
                }
            }
            let locked = file.metadata().io(|| format!("reading {}", path.display()))?;
            let current = fs::metadata(&path);
            if current.is_ok_and(|m| m.dev() == locked.dev() && m.ino() == locked.ino()) {
                // For people reading the lock: who holds it.
                let mut f = &file;
                let _ = file.set_len(0).and_then(|()| write!(f, "{}", std::process::id()));
                return Ok(RunLock { _held: file, path });
            }
        }
        Err(Error::OutputDir(format!("cannot take the lock {}", path.display())))
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // Removed while still held (the file closes after), so a run that opened this file
        // meanwhile sees it is gone and locks the new one.
        let _ = fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_refuses_naming_the_target_and_a_released_one_is_gone() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        let held = RunLock::take(&target).unwrap();
        let err = RunLock::take(&target).unwrap_err().to_string();
        assert!(err.contains("another run") && err.contains("out"), "{err}");
        assert!(err.contains(&std::process::id().to_string()), "{err}");
        drop(held);
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
        let _again = RunLock::take(&target).unwrap();
    }
}
