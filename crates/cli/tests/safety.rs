//! Data safety end to end (issue: robustness): an output path never destroys what uwllf did
//! not write, colliding outputs are refused before anything is written, and run directories
//! are locked so that two runs cannot mix their files.

mod common;

use std::fs;
use std::os::unix::fs::PermissionsExt as _;
use std::path::Path;

use common::uwllf;
use tempfile::TempDir;

/// The quick forms of the commands that write a run directory, `-o` last.
const RUN_COMMANDS: &[&[&str]] = &[
    &["design", "-q", "--no-field", "--phi-steps", "8", "--intensity-steps", "8", "-o"],
    &["field", "-q", "--resolution", "16x16", "-o"],
    &["validate", "-q", "--samples", "1000", "--ranges-m", "1,2,2", "-o"],
    &["montecarlo", "-q", "--resolution", "8x6", "--samples", "2", "-o"],
];

fn run(dir: &Path, command: &[&str], target: &str, extra: &[&str]) -> std::process::Output {
    let args: Vec<&str> = command.iter().copied().chain([target]).chain(extra.iter().copied()).collect();
    uwllf(dir, &args, None)
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// The hostile user: `-o` onto a directory of their own is refused and the directory
/// kept; `--force` replaces it; the command's own earlier output is replaced without it.
#[test]
fn a_directory_uwllf_did_not_write_is_refused_and_kept() {
    for command in RUN_COMMANDS {
        let dir = TempDir::new().unwrap();
        fs::create_dir(dir.path().join("victim")).unwrap();
        fs::write(dir.path().join("victim/thesis.txt"), "precious").unwrap();
        let out = run(dir.path(), command, "victim", &[]);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{command:?}: {e}");
        assert!(e.contains("victim") && e.contains("--force"), "{command:?}: {e}");
        assert_eq!(fs::read_to_string(dir.path().join("victim/thesis.txt")).unwrap(), "precious");
        assert_eq!(names(dir.path()), ["victim"], "{command:?}: nothing else left");

        let out = run(dir.path(), command, "victim", &["--force"]);
        assert_eq!(out.status.code(), Some(0), "{command:?}: {}", stderr(&out));
        assert!(!dir.path().join("victim/thesis.txt").exists());
        let marker = fs::read_to_string(dir.path().join("victim/.uwllf-run")).unwrap();
        assert!(marker.contains(command[0]), "{marker}");

        // A rerun replaces the command's own output without --force.
        let out = run(dir.path(), command, "victim", &[]);
        assert_eq!(out.status.code(), Some(0), "{command:?}: {}", stderr(&out));
        assert_eq!(names(dir.path()), ["victim"], "{command:?}: no lock or temporary left");
    }
}

/// Another command's run directory is not this command's to replace; an empty directory is.
#[test]
fn another_commands_run_is_refused_and_an_empty_directory_used() {
    let dir = TempDir::new().unwrap();
    let (field, design) = (RUN_COMMANDS[1], RUN_COMMANDS[0]);
    assert_eq!(run(dir.path(), field, "out", &[]).status.code(), Some(0));
    let out = run(dir.path(), design, "out", &[]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(dir.path().join("out/field.csv").is_file(), "the field run is kept");
    fs::create_dir(dir.path().join("empty")).unwrap();
    let out = run(dir.path(), design, "empty", &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(dir.path().join("empty/summary.json").is_file());
}

/// `design -o` onto an existing file refuses and leaves the file where it was.
#[test]
fn a_file_in_the_way_of_a_run_directory_is_kept() {
    let dir = TempDir::new().unwrap();
    fs::write(dir.path().join("notes.txt"), "precious").unwrap();
    let out = run(dir.path(), RUN_COMMANDS[0], "notes.txt", &[]);
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(e.contains("notes.txt") && e.contains("--force"), "{e}");
    assert_eq!(names(dir.path()), ["notes.txt"]);
    assert_eq!(fs::read_to_string(dir.path().join("notes.txt")).unwrap(), "precious");
}

/// A lock file naming a live process that holds no lock (a reused PID) does not refuse, and
/// the partial directories of killed runs are cleared.
#[test]
fn a_reused_pid_and_killed_runs_leave_no_obstacle() {
    let dir = TempDir::new().unwrap();
    fs::write(dir.path().join("out.lock"), "1").unwrap();
    fs::create_dir_all(dir.path().join(".out.partial-4000000000/plots")).unwrap();
    let out = run(dir.path(), RUN_COMMANDS[1], "out", &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(names(dir.path()), ["out"]);
}

/// `render -o X --mask X` (or any two of its outputs on one file) is refused before anything
/// is written.
#[test]
fn colliding_render_outputs_are_refused() {
    let render = |extra: &[&'static str]| -> Vec<&'static str> {
        ["render", "-q", "--resolution", "32x24"].into_iter().chain(extra.iter().copied()).collect()
    };
    let dir = TempDir::new().unwrap();
    common::bad_input_exits_2_and_leaves_nothing(
        dir.path(),
        &[
            (render(&["-o", "a.png", "--mask", "a.png"]), "same file"),
            (render(&["-o", "a.png", "--mask", "./a.png"]), "same file"),
            (render(&["-o", "a.png", "--mask", "m.npy", "--radiance", "m.npy"]), "same file"),
        ],
    );
    fs::create_dir(dir.path().join("sub")).unwrap();
    let out = uwllf(dir.path(), &render(&["-o", "a.tif", "--radiance", "sub/../a.tif"]), None);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(names(dir.path()), ["sub"], "nothing written");
}

/// `render` onto someone else's image, mask or radiance file is refused and the file kept;
/// its own images (their uwllf Software mark) are replaced on a rerun; `--force` replaces
/// anything.
#[test]
fn render_keeps_images_it_did_not_write() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let render = |extra: &[&str]| {
        let mut a = vec!["render", "-q", "--scattering", "duntley", "--resolution", "32x24"];
        a.extend_from_slice(extra);
        uwllf(d, &a, None)
    };
    for (name, args) in [
        ("photo.png", vec!["-o", "photo.png"]),
        ("photo.tif", vec!["-o", "photo.tif"]),
        ("mask.png", vec!["-o", "own.png", "--mask", "mask.png"]),
        ("lum.npy", vec!["-o", "own.png", "--radiance", "lum.npy"]),
    ] {
        fs::write(d.join(name), b"precious").unwrap();
        let out = render(&args);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("not written by uwllf") && stderr(&out).contains("--force"),
            "{}",
            stderr(&out)
        );
        assert_eq!(fs::read(d.join(name)).unwrap(), b"precious", "{name} kept");
    }
    // Its own outputs, again and again.
    for _ in 0..2 {
        for args in [&["-o", "own.png", "--mask", "own-mask.png"][..], &["-o", "own.tif"][..]] {
            let out = render(args);
            assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        }
    }
    let out = render(&["-o", "photo.png", "--force"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_ne!(fs::read(d.join("photo.png")).unwrap(), b"precious");
}

/// `-o FILE`: a file uwllf did not write is refused without `--force`; uwllf's own JSON is
/// replaced.
#[test]
fn output_files_overwrite_only_their_own() {
    let dir = TempDir::new().unwrap();
    for command in [&["model"][..], &["detect"], &["montecarlo", "--axis", "--samples", "200"]] {
        fs::write(dir.path().join("notes.txt"), "precious").unwrap();
        let with = |extra: &[&str]| {
            let args: Vec<&str> = command.iter().chain(extra).copied().collect();
            uwllf(dir.path(), &args, None)
        };
        let out = with(&["-o", "notes.txt"]);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{command:?}: {e}");
        assert!(e.contains("notes.txt") && e.contains("--force"), "{command:?}: {e}");
        assert_eq!(fs::read_to_string(dir.path().join("notes.txt")).unwrap(), "precious");
        assert_eq!(with(&["-o", "notes.txt", "--force"]).status.code(), Some(0), "{command:?}");
        assert_ne!(fs::read_to_string(dir.path().join("notes.txt")).unwrap(), "precious");
        // uwllf's own JSON is its to replace.
        for _ in 0..2 {
            let out = with(&["--format", "json", "-o", "r.json"]);
            assert_eq!(out.status.code(), Some(0), "{command:?}: {}", stderr(&out));
            assert!(out.stdout.is_empty());
        }
        // What makes it recognisable: its version field, on stdout as in the file.
        let out = with(&["--format", "json"]);
        assert_eq!(common::ok_json(&out)["uwllf_version"], env!("CARGO_PKG_VERSION"));
    }
}

/// What `-o FILE` writes gets ordinary permissions (0644 under umask 022), not 0600.
#[test]
fn output_files_get_ordinary_permissions() {
    let dir = TempDir::new().unwrap();
    let out = std::process::Command::new("sh")
        .current_dir(dir.path())
        .arg("-c")
        .arg(format!("umask 022 && exec {} model -o mode.txt", env!("CARGO_BIN_EXE_uwllf")))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let mode = fs::metadata(dir.path().join("mode.txt")).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o644, "{mode:o}");
}

fn plan(dir: &Path) {
    fs::write(
        dir.join("plan.toml"),
        "distances_m = [0.5, 1.5, 3.0]\nintensity_fractions = [0.059, 1.0]\ndivergences_deg = [7.6, 29.9]\n",
    )
    .unwrap();
}

const SIMULATE: &[&str] =
    &["experiment", "simulate", "--plan", "plan.toml", "--resolution", "48x36", "-q", "-o"];
const ANALYZE: &[&str] = &["experiment", "analyze", "run/manifest.csv", "-q", "-o"];

/// Holds `path` as another run would (an advisory lock on the lock file).
fn hold(path: &Path) -> fs::File {
    let f = fs::OpenOptions::new().read(true).write(true).create(true).truncate(false).open(path).unwrap();
    rustix::fs::flock(&f, rustix::fs::FlockOperation::NonBlockingLockExclusive).unwrap();
    f
}

/// `experiment simulate` and `analyze` write in place: a run in progress (holding the lock)
/// keeps a second one out, and a directory they did not write is refused.
#[test]
fn experiment_runs_are_locked_and_keep_foreign_directories() {
    let dir = TempDir::new().unwrap();
    plan(dir.path());
    assert_eq!(run(dir.path(), SIMULATE, "run", &[]).status.code(), Some(0));
    // A second simulate or analyze while one holds the directory.
    for (command, target) in [(SIMULATE, "run"), (ANALYZE, "an")] {
        let lock = hold(&dir.path().join(format!("{target}.lock")));
        let out = run(dir.path(), command, target, &[]);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{command:?}: {e}");
        assert!(e.contains("another run"), "{command:?}: {e}");
        drop(lock);
        let out = run(dir.path(), command, target, &[]);
        assert_eq!(out.status.code(), Some(0), "{command:?}: {}", stderr(&out));
        // The rerun resumes: its own directory.
        let out = run(dir.path(), command, target, &[]);
        assert_eq!(out.status.code(), Some(0), "{command:?}: {}", stderr(&out));
    }
    for command in [SIMULATE, ANALYZE] {
        fs::create_dir_all(dir.path().join("victim")).unwrap();
        fs::write(dir.path().join("victim/thesis.txt"), "precious").unwrap();
        let out = run(dir.path(), command, "victim", &[]);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{command:?}: {e}");
        assert!(e.contains("victim") && e.contains("--force"), "{command:?}: {e}");
        assert_eq!(names(&dir.path().join("victim")), ["thesis.txt"]);
        let out = run(dir.path(), command, "victim", &["--force"]);
        assert_eq!(out.status.code(), Some(0), "{command:?}: {}", stderr(&out));
        assert!(!dir.path().join("victim/thesis.txt").exists());
        fs::remove_dir_all(dir.path().join("victim")).unwrap();
    }
    // Simulate's run is not analyze's to replace, even with --force when it holds the manifest.
    let out = run(dir.path(), ANALYZE, "run", &["--force"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(dir.path().join("run/manifest.csv").is_file());
}
