//! Files as every uwllf crate writes and reads them: [`write_atomic`], the one
//! atomic write (a temporary file beside the target, flushed, renamed over it, with the mode
//! an ordinary `File::create` gives), and [`read_regular_file`], a whole-file read bounded in
//! size that refuses devices, FIFOs and directories.
//!
//! The crate knows no physics and no file formats, so the image codecs (uwllf-imageio), the
//! report (uwllf-report) and the model's pencil-table cache (uwllf-model, docs/multiple-scattering.md)
//! all write through it without depending on one another. Errors are one [`FileError`] naming
//! the file, what was being done and the operating system's reason; each crate wraps it in its
//! own error type.
#![deny(missing_docs)]

use std::fmt;
use std::fs;
use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};

/// The largest text input (manifest, plan, phase table) read by default: 256 MiB.
pub const MAX_TEXT_BYTES: u64 = 256 << 20;

/// A file could not be read or written: `path: doing: reason`, e.g.
/// `out.png: cannot write: Permission denied (os error 13)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileError {
    /// The file that was being read or written.
    pub path: PathBuf,
    /// What was being done, e.g. `cannot write` or `cannot read`.
    pub doing: &'static str,
    /// Why it failed: the operating system's message, or what is wrong with the file.
    pub reason: String,
}

impl FileError {
    fn new(path: &Path, doing: &'static str, reason: impl fmt::Display) -> Self {
        FileError { path: path.to_path_buf(), doing, reason: reason.to_string() }
    }

    /// What was being done and why it failed, without the path: `cannot write: …`.
    pub fn message(&self) -> String {
        format!("{}: {}", self.doing, self.reason)
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}: {}", self.path.display(), self.doing, self.reason)
    }
}

impl std::error::Error for FileError {}

/// Writes `bytes` to `path` atomically: into a temporary file in the same directory
/// (`.NAME.XXXXXX.tmp`), flushed to disk (`fsync`), then renamed over `path`, so an
/// interrupted run leaves either the old file or the new one, never a half-written file that
/// looks complete. Creates no directories.
///
/// The new file gets the permissions an ordinary `File::create` would give it (0666 less the
/// umask on Unix, so 0644 under the usual umask 022), not the owner-only mode of a temporary
/// file. After the rename the directory is synced too where the platform allows, so that the
/// rename itself survives a power cut (best effort: some file systems refuse to sync a
/// directory).
///
/// Errors: a [`FileError`] naming `path` (a missing directory, no permission, a path without a
/// file name); the temporary file is removed on every failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let name =
        path.file_name().ok_or_else(|| FileError::new(path, "cannot write", "the path has no file name"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder
        .tempfile_in(dir)
        .map_err(|e| FileError::new(path, "cannot create a temporary file beside it", e))?;
    tmp.write_all(bytes).map_err(|e| FileError::new(path, "cannot write", e))?;
    tmp.as_file().sync_all().map_err(|e| FileError::new(path, "cannot flush to disk", e))?;
    // On failure `persist` hands the temporary file back; dropping it deletes it.
    tmp.persist(path)
        .map_err(|e| FileError::new(path, "cannot rename the temporary file onto it", e.error))?;
    #[cfg(unix)]
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Reads the whole file at `path` if it is a regular file of at most `max_bytes` bytes.
///
/// A device (`/dev/zero`), a FIFO, a socket or a directory is refused before it is opened (and
/// again from the open file, so a path swapped in between is caught too), so a read can neither
/// block forever nor run until memory is exhausted; a bigger file is refused unread. Errors are
/// a [`FileError`] naming the file (`cannot read: …`).
pub fn read_regular_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>, FileError> {
    let fail = |reason: String| FileError::new(path, "cannot read", reason);
    let not_regular = |m: &fs::Metadata| fail(format!("not a regular file (a {})", file_kind(m)));
    let meta = fs::metadata(path).map_err(|e| fail(e.to_string()))?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    let file = fs::File::open(path).map_err(|e| fail(e.to_string()))?;
    let meta = file.metadata().map_err(|e| fail(e.to_string()))?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    if meta.len() > max_bytes {
        return Err(fail(format!("the file holds {} bytes, more than the limit of {max_bytes}", meta.len())));
    }
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    file.take(max_bytes.saturating_add(1)).read_to_end(&mut bytes).map_err(|e| fail(e.to_string()))?;
    if bytes.len() as u64 > max_bytes {
        return Err(fail(format!("the file grew past the limit of {max_bytes} bytes")));
    }
    Ok(bytes)
}

/// What kind of non-regular file `m` describes, for the error message.
fn file_kind(m: &fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        if t.is_fifo() {
            return "FIFO";
        }
        if t.is_char_device() {
            return "character device";
        }
        if t.is_block_device() {
            return "block device";
        }
        if t.is_socket() {
            return "socket";
        }
    }
    if m.is_dir() { "directory" } else { "special file" }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names_in(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn write_atomic_replaces_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.png");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        assert_eq!(names_in(dir.path()), ["out.png"]);
    }

    /// The ordinary permissions (0666 less the umask), not a temporary file's 0600.
    #[cfg(unix)]
    #[test]
    fn write_atomic_gives_ordinary_permissions() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let ordinary = dir.path().join("ordinary");
        fs::File::create(&ordinary).unwrap();
        let path = dir.path().join("atomic");
        write_atomic(&path, b"x").unwrap();
        let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&path), mode(&ordinary));
    }

    #[test]
    fn write_atomic_failure_names_the_path_and_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing-dir").join("out.png");
        let e = write_atomic(&path, b"x").unwrap_err();
        assert_eq!(e.path, path);
        assert!(e.to_string().starts_with(&format!("{}: ", path.display())), "{e}");
        // A directory in the way: the rename fails and the temporary file goes.
        let blocker = dir.path().join("blocker");
        fs::create_dir(&blocker).unwrap();
        fs::write(blocker.join("inside"), b"keep").unwrap();
        let e = write_atomic(&blocker, b"x").unwrap_err();
        assert_eq!(e.path, blocker);
        assert_eq!(names_in(dir.path()), ["blocker"]);
        assert!(write_atomic(Path::new("/"), b"x").is_err());
    }

    #[test]
    fn a_file_past_the_byte_limit_is_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.bin");
        fs::write(&path, vec![7u8; 5000]).unwrap();
        let e = read_regular_file(&path, 4096).unwrap_err().to_string();
        assert!(e.contains("5000 bytes") && e.contains("4096"), "{e}");
        assert_eq!(read_regular_file(&path, 5000).unwrap().len(), 5000);
    }

    #[cfg(unix)]
    #[test]
    fn a_device_or_directory_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        for path in [Path::new("/dev/zero"), dir.path()] {
            let e = read_regular_file(path, 1 << 20).unwrap_err().to_string();
            assert!(e.contains("cannot read: not a regular file"), "{e}");
        }
    }
}
