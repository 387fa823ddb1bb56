//! What the end-to-end tests of `render` and `montecarlo` share: running the real binary,
//! reading its JSON, and the check that bad input exits 2 and leaves nothing behind.

use std::fs;
use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;

/// Runs `uwllf args` in `dir`, on `threads` rayon threads if given.
pub fn uwllf(dir: &Path, args: &[&str], threads: Option<&str>) -> std::process::Output {
    let mut c = Command::cargo_bin("uwllf").unwrap();
    c.current_dir(dir).args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().unwrap()
}

/// Stdout as JSON, after checking the run succeeded.
pub fn ok_json(out: &std::process::Output) -> Value {
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Each `(args, needle)` run in the empty `dir` exits 2 with `needle` in its message and no
/// panic, and nothing is left in `dir` afterwards.
pub fn bad_input_exits_2_and_leaves_nothing(dir: &Path, cases: &[(Vec<&str>, &str)]) {
    for (args, needle) in cases {
        let out = uwllf(dir, args, None);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"));
    }
    let left: Vec<_> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "nothing half-written: {left:?}");
}
