//! The suite's output directory resumed: done configurations are kept, other options refused,
//! a bad scenario recorded while the others run (issue 14, "rerunning skips the configurations
//! already done").

use std::path::{Path, PathBuf};

use uwllf_workflow::suite::{self, Outcome, SuiteDir, SuiteOptions};

/// A suite directory of two scenarios of `scenarios/validation` and, with `broken`, one that
/// does not resolve.
fn suite_dir(root: &Path, broken: bool) -> PathBuf {
    let dir = root.join("suite");
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/validation");
    for f in ["coastal-c0.4.toml", "hg-0.8.toml"] {
        std::fs::copy(shipped.join(f), dir.join(f)).unwrap();
    }
    if broken {
        std::fs::write(dir.join("broken.toml"), "[water]\nc_per_m = -1\n").unwrap();
    }
    dir
}

fn options(dir: &Path) -> SuiteOptions {
    SuiteOptions { samples: 200, ranges_al: Some(vec![1.0, 3.0]), ..SuiteOptions::new(dir) }
}

/// Runs what is pending in `out` and assembles; returns the names run.
fn run(out: &Path, o: &SuiteOptions, force: bool) -> uwllf_workflow::Result<Vec<String>> {
    let all = suite::configurations(o)?;
    let dir = SuiteDir::open(out, o, force)?;
    let mut ran = Vec::new();
    for c in dir.pending(&all) {
        ran.push(c.name.clone());
        match suite::prepare(&c, o) {
            Ok(p) => {
                dir.run(&p, o, &|_, _| {})?;
            }
            Err(e) => {
                dir.record_failure(&c, &e.to_string())?;
            }
        }
    }
    dir.assemble(&all, o)?;
    Ok(ran)
}

#[test]
fn a_rerun_skips_done_configurations_and_keeps_their_files() {
    let root = tempfile::tempdir().unwrap();
    let o = options(&suite_dir(root.path(), false));
    let out = root.path().join("out");
    assert_eq!(run(&out, &o, false).unwrap(), ["coastal-c0.4", "hg-0.8"]);
    let record = out.join("runs/coastal-c0.4.json");
    let (text, modified) =
        (std::fs::read(&record).unwrap(), std::fs::metadata(&record).unwrap().modified().unwrap());
    let table = std::fs::read(out.join("suite.csv")).unwrap();
    assert!(run(&out, &o, false).unwrap().is_empty(), "nothing left to run");
    assert_eq!(std::fs::read(&record).unwrap(), text);
    assert_eq!(std::fs::metadata(&record).unwrap().modified().unwrap(), modified, "not rewritten");
    assert_eq!(std::fs::read(out.join("suite.csv")).unwrap(), table, "the same tables");

    // A configuration whose run file is gone runs again, alone, and the tables come out equal.
    std::fs::remove_file(out.join("runs/hg-0.8.json")).unwrap();
    assert_eq!(run(&out, &o, false).unwrap(), ["hg-0.8"]);
    assert_eq!(std::fs::read(out.join("suite.csv")).unwrap(), table);
}

#[test]
fn a_scenario_edited_since_its_run_runs_again() {
    let root = tempfile::tempdir().unwrap();
    let dir = suite_dir(root.path(), false);
    let o = options(&dir);
    let out = root.path().join("out");
    assert_eq!(run(&out, &o, false).unwrap(), ["coastal-c0.4", "hg-0.8"]);
    // A comment changes the file but not the scenario: still done.
    let file = dir.join("hg-0.8.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, format!("# a note\n{text}")).unwrap();
    assert!(run(&out, &o, false).unwrap().is_empty());
    // Another albedo is another scenario: its run is stale.
    let edited = text.replace("albedo = 0.7\n", "albedo = 0.75\n");
    assert_ne!(edited, text, "hg-0.8.toml sets the albedo");
    std::fs::write(&file, edited).unwrap();
    assert_eq!(run(&out, &o, false).unwrap(), ["hg-0.8"]);
}

#[test]
fn other_options_are_refused_unless_forced() {
    let root = tempfile::tempdir().unwrap();
    let o = options(&suite_dir(root.path(), false));
    let out = root.path().join("out");
    run(&out, &o, false).unwrap();
    let other = SuiteOptions { samples: 300, ..o.clone() };
    let e = run(&out, &other, false).unwrap_err().to_string();
    assert!(e.contains("--samples was 200 and is now 300") && e.contains("--force"), "{e}");
    // A worker of a distributed run checks the same before it writes.
    let c = &suite::configurations(&other).unwrap()[0];
    let e = suite::run_configuration(&out, c, &other, &|_, _| {}).unwrap_err().to_string();
    assert!(e.contains("--samples was 200"), "{e}");
    // --only is no option of the results: a subset resumes.
    let subset = SuiteOptions { only: vec!["hg-0.8".into()], ..o.clone() };
    assert!(run(&out, &subset, false).unwrap().is_empty());
    // Forced: everything runs again with the new options.
    assert_eq!(run(&out, &other, true).unwrap().len(), 2);
}

#[test]
fn a_bad_scenario_is_recorded_while_the_others_run() {
    let root = tempfile::tempdir().unwrap();
    let o = options(&suite_dir(root.path(), true));
    let out = root.path().join("out");
    assert_eq!(run(&out, &o, false).unwrap(), ["broken", "coastal-c0.4", "hg-0.8"]);
    let errors = std::fs::read_to_string(out.join("errors.csv")).unwrap();
    assert!(
        errors.lines().nth(1).is_some_and(|l| l.starts_with("broken,") && l.contains("albedo")),
        "{errors}"
    );
    let rows = std::fs::read_to_string(out.join("suite.csv")).unwrap();
    assert!(rows.contains("coastal-c0.4") && rows.contains("hg-0.8") && !rows.contains("broken"));
    // The failed one stays pending, the others are done.
    assert_eq!(run(&out, &o, false).unwrap(), ["broken"]);
    // In another process (a distributed task) a failure is an outcome, not an error.
    let c = suite::configurations(&o).unwrap().into_iter().find(|c| c.name == "broken").unwrap();
    assert!(matches!(suite::run_configuration(&out, &c, &o, &|_, _| {}).unwrap(), Outcome::Failed(_)));
}

#[test]
fn a_directory_uwllf_did_not_write_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let o = options(&suite_dir(root.path(), false));
    let out = root.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("thesis.tex"), "precious").unwrap();
    let e = run(&out, &o, false).unwrap_err().to_string();
    assert!(e.contains("did not write") && e.contains("--force"), "{e}");
    assert_eq!(std::fs::read_to_string(out.join("thesis.tex")).unwrap(), "precious");
}
