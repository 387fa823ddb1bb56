//! Atomic file output: a run that stops part-way leaves either the old file or the new one,
//! never a truncated file that looks complete. The write itself is
//! [`uwllf_fsio::write_atomic`], the one every uwllf crate uses; this file only names the
//! failure in this crate's [`Error`].

use std::path::Path;

use crate::Error;

/// Writes `bytes` to `path` atomically ([`uwllf_fsio::write_atomic`]): into a temporary file in
/// the same directory, flushed to disk, then renamed over `path`, with the ordinary permissions
/// (0666 less the umask). On failure the temporary file is removed and `path` is left as it
/// was; the error is [`Error::Io`] naming `path` and the operating system's reason.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    uwllf_fsio::write_atomic(path, bytes).map_err(|e| Error::Io { path: e.path, message: e.reason })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    #[test]
    fn failure_names_the_path_and_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing-dir").join("out.txt");
        let e = write_atomic(&path, b"x").unwrap_err();
        assert!(matches!(&e, Error::Io { path: p, .. } if p == &path), "{e}");
        assert!(write_atomic(Path::new("/"), b"x").is_err());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
