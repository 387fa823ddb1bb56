//! An output directory written as a whole: files go into a hidden sibling directory that is
//! renamed into place when complete, so a reader never sees a half-written run; a lock
//! ([`RunLock`]) keeps two runs from writing the same directory at once.
//!
//! Every run directory carries a marker, [`MARKER`], naming the command that wrote it. An
//! existing directory is replaced only when it is empty or carries the marker of the same
//! command, or with `--force`; anything else at the path is refused, so uwllf never destroys
//! what it did not write.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, IoContext, Result};

use crate::lock::{RunLock, parent_and_name};

/// The marker file in every run directory: JSON `{"uwllf_version": …, "command": …}`.
pub const MARKER: &str = ".uwllf-run";

/// A run's output directory, being written.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    temp: PathBuf,
    command: String,
    force: bool,
    written: Vec<PathBuf>,
    // Last: released after `drop` has removed the temporary directory.
    _lock: RunLock,
}

impl Staging {
    /// Starts writing `target` for `command` (its name as typed, e.g. `design`): takes the
    /// lock (refusing a live run's), refuses a `target` that is not replaceable
    /// ([`check_replaceable`]), removes what killed runs of `target` left, and creates the
    /// temporary directory beside it with the marker.
    pub fn begin(target: &Path, command: &str, force: bool) -> Result<Self> {
        let lock = RunLock::take(target)?;
        check_replaceable(target, command, force)?;
        let (parent, name) = parent_and_name(target)?;
        remove_leftovers(&parent, &name)?;
        let temp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        fs::create_dir_all(&temp).io(|| format!("creating {}", temp.display()))?;
        let s = Staging {
            target: target.to_path_buf(),
            temp,
            command: command.to_string(),
            force,
            written: Vec::new(),
            _lock: lock,
        };
        write_marker(&s.temp, command)?;
        Ok(s)
    }

    /// Writes `bytes` as `name` (a relative path) inside the run.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.temp.join(name);
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir).io(|| format!("creating {}", dir.display()))?;
        }
        let mut f = fs::File::create(&path).io(|| format!("writing {}", path.display()))?;
        f.write_all(bytes).io(|| format!("writing {}", path.display()))?;
        self.written.push(PathBuf::from(name));
        Ok(())
    }

    /// The files written so far, relative to the run (the marker not among them).
    pub fn files(&self) -> &[PathBuf] {
        &self.written
    }

    /// Moves the finished run into place (replacing what [`check_replaceable`] allows, checked
    /// again now) and releases the lock.
    pub fn commit(self) -> Result<PathBuf> {
        check_replaceable(&self.target, &self.command, self.force)?;
        let old = self.temp.with_file_name(format!(
            "{}.old",
            self.temp.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default()
        ));
        let earlier = fs::symlink_metadata(&self.target).is_ok();
        if earlier {
            fs::rename(&self.target, &old)
                .io(|| format!("moving the earlier {} aside", self.target.display()))?;
        }
        fs::rename(&self.temp, &self.target)
            .io(|| format!("moving the run into {}", self.target.display()))?;
        if earlier {
            remove_any(&old)?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // An abandoned run leaves nothing that looks complete.
        if self.temp.exists() {
            let _ = fs::remove_dir_all(&self.temp);
        }
    }
}

/// Takes `target` for `command` writing in place (a resumable run such as `experiment
/// simulate`): the lock, then the same rule as [`Staging::begin`]; a directory replaced with
/// `--force` is removed, and the directory is created with its marker. Hold the lock while
/// writing.
pub fn claim_in_place(target: &Path, command: &str, force: bool) -> Result<RunLock> {
    let lock = RunLock::take(target)?;
    match check_replaceable(target, command, force)? {
        Existing::Foreign => remove_any(target)?,
        Existing::None | Existing::Empty | Existing::Own => {}
    }
    fs::create_dir_all(target).io(|| format!("creating {}", target.display()))?;
    write_marker(target, command)?;
    Ok(lock)
}

/// What lies at a run directory's path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Existing {
    /// Nothing.
    None,
    /// An empty directory.
    Empty,
    /// An earlier run of the same command (its marker).
    Own,
    /// Anything else, to be replaced only because of `--force`.
    Foreign,
}

/// Whether `command` may replace what is at `target`: nothing, an empty directory or a
/// directory with `command`'s marker, or anything at all with `force`. Refusals name `target`
/// and `--force`.
pub fn check_replaceable(target: &Path, command: &str, force: bool) -> Result<Existing> {
    let meta = match fs::symlink_metadata(target) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Existing::None),
        Err(e) => return Err(e).io(|| format!("reading {}", target.display())),
    };
    let what = if meta.is_dir() {
        let mut entries = fs::read_dir(target).io(|| format!("reading {}", target.display()))?;
        if entries.next().is_none() {
            return Ok(Existing::Empty);
        }
        match marker_command(target) {
            Some(c) if c == command => return Ok(Existing::Own),
            Some(c) => format!("a run directory of `uwllf {c}`"),
            None => "a directory uwllf did not write (it has no .uwllf-run marker)".to_string(),
        }
    } else {
        "not a directory".to_string()
    };
    if force {
        return Ok(Existing::Foreign);
    }
    Err(Error::OutputDir(format!(
        "{} exists and is {what}; refusing to replace it with the output of `uwllf {command}`: \
         choose another -o, or pass --force to replace it",
        target.display()
    )))
}

/// The command named by the marker of the directory `dir`, if it has a readable one.
pub fn marker_command(dir: &Path) -> Option<String> {
    let text = fs::read_to_string(dir.join(MARKER)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v.get("command")?.as_str().map(String::from)
}

fn write_marker(dir: &Path, command: &str) -> Result<()> {
    let text = serde_json::json!({ "uwllf_version": env!("CARGO_PKG_VERSION"), "command": command });
    let path = dir.join(MARKER);
    fs::write(&path, format!("{text}\n")).io(|| format!("writing {}", path.display()))
}

/// Removes a file, a link or a whole directory.
fn remove_any(path: &Path) -> Result<()> {
    let is_dir = fs::symlink_metadata(path).is_ok_and(|m| m.is_dir());
    if is_dir { fs::remove_dir_all(path) } else { fs::remove_file(path) }
        .io(|| format!("removing {}", path.display()))
}

/// Removes the `.NAME.partial-PID` directories (and their `.old` siblings) that killed runs of
/// `NAME` left in `parent`; called holding the lock, so no live run owns any of them.
fn remove_leftovers(parent: &Path, name: &str) -> Result<()> {
    let prefix = format!(".{name}.partial-");
    let entries = fs::read_dir(parent).io(|| format!("reading {}", parent.display()))?;
    for entry in entries.flatten() {
        if entry.file_name().to_string_lossy().starts_with(&prefix) {
            remove_any(&entry.path())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_appears_whole_and_replaces_the_last() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        let mut s = Staging::begin(&target, "test", false).unwrap();
        s.write("a.txt", b"one").unwrap();
        assert!(!target.exists(), "nothing visible before commit");
        s.commit().unwrap();
        assert_eq!(fs::read(target.join("a.txt")).unwrap(), b"one");
        let mut s = Staging::begin(&target, "test", false).unwrap();
        s.write("plots/b.txt", b"two").unwrap();
        s.commit().unwrap();
        assert!(!target.join("a.txt").exists() && target.join("plots/b.txt").exists());
        let left: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from("out")], "no lock or temp left: {left:?}");
    }

    #[test]
    fn a_live_lock_refuses_and_an_abandoned_run_vanishes() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        let s = Staging::begin(&target, "test", false).unwrap();
        let err = Staging::begin(&target, "test", false).unwrap_err().to_string();
        assert!(err.contains("another run"), "{err}");
        drop(s);
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
        // A stale lock of a dead process is taken over.
        fs::write(dir.path().join("out.lock"), "4000000000").unwrap();
        assert!(Staging::begin(&target, "test", false).is_ok());
    }

    /// The race: several runs start at once with a stale lock present; exactly one
    /// may hold it.
    #[test]
    fn a_stale_lock_is_taken_by_exactly_one_of_many() {
        for _ in 0..20 {
            let dir = tempfile::tempdir().unwrap();
            let target = dir.path().join("out");
            fs::write(dir.path().join("out.lock"), "4000000000").unwrap();
            let n = 8;
            let start = std::sync::Barrier::new(n);
            let done = std::sync::Barrier::new(n);
            let held = std::sync::atomic::AtomicUsize::new(0);
            std::thread::scope(|s| {
                for _ in 0..n {
                    s.spawn(|| {
                        start.wait();
                        let run = Staging::begin(&target, "test", false);
                        if run.is_ok() {
                            held.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                        }
                        // Everyone has tried before anyone lets go.
                        done.wait();
                        drop(run);
                    });
                }
            });
            assert_eq!(held.into_inner(), 1, "exactly one run holds the lock");
        }
    }

    /// A lock file naming a live process that holds no lock (a reused PID) does not refuse.
    #[test]
    fn a_lock_file_naming_a_live_process_without_the_lock_is_taken() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        fs::write(dir.path().join("out.lock"), std::process::id().to_string()).unwrap();
        Staging::begin(&target, "test", false).unwrap().commit().unwrap();
    }

    /// The next run that holds the lock removes what killed runs of the same target left.
    #[test]
    fn partials_of_killed_runs_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        for left in [".out.partial-4000000000", ".out.partial-4000000001.old"] {
            fs::create_dir_all(dir.path().join(left).join("plots")).unwrap();
            fs::write(dir.path().join(left).join("plots/a.svg"), "x").unwrap();
        }
        fs::create_dir(dir.path().join(".other.partial-4000000000")).unwrap();
        let mut s = Staging::begin(&target, "test", false).unwrap();
        s.write("a.txt", b"one").unwrap();
        s.commit().unwrap();
        let mut left: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        left.sort();
        assert_eq!(left, [".other.partial-4000000000", "out"], "{left:?}");
    }

    /// Only an empty directory, nothing, or the same command's run is replaced without force.
    #[test]
    fn what_is_not_the_commands_own_is_refused_without_force() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out");
        fs::create_dir(&target).unwrap();
        Staging::begin(&target, "design", false).unwrap().commit().unwrap();
        assert!(fs::read_to_string(target.join(MARKER)).unwrap().contains("\"design\""));
        assert_eq!(check_replaceable(&target, "design", false).unwrap(), Existing::Own);
        let err = Staging::begin(&target, "field", false).unwrap_err().to_string();
        assert!(err.contains("uwllf design") && err.contains("--force"), "{err}");
        fs::write(target.join(MARKER), "not json").unwrap();
        let err = check_replaceable(&target, "design", false).unwrap_err().to_string();
        assert!(err.contains("did not write") && err.contains(&target.display().to_string()), "{err}");
        let file = dir.path().join("file");
        fs::write(&file, "precious").unwrap();
        let err = Staging::begin(&file, "design", false).unwrap_err().to_string();
        assert!(err.contains("not a directory"), "{err}");
        assert_eq!(fs::read(&file).unwrap(), b"precious");
        Staging::begin(&file, "design", true).unwrap().commit().unwrap();
        assert!(file.join(MARKER).is_file());
        let left: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), 2, "{left:?}");
    }

    /// A resumable run keeps its own directory and replaces a foreign one only with force.
    #[test]
    fn in_place_runs_resume_their_own_and_replace_only_with_force() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("run");
        drop(claim_in_place(&target, "experiment simulate", false).unwrap());
        fs::write(target.join("image.png"), "x").unwrap();
        let held = claim_in_place(&target, "experiment simulate", false).unwrap();
        assert!(target.join("image.png").is_file(), "resumed, not cleared");
        let err = claim_in_place(&target, "experiment simulate", false).unwrap_err().to_string();
        assert!(err.contains("another run"), "{err}");
        drop(held);
        assert!(claim_in_place(&target, "experiment analyze", false).is_err());
        drop(claim_in_place(&target, "experiment analyze", true).unwrap());
        assert!(!target.join("image.png").exists());
    }
}
