//! `uwllf design --verify` (README, "The Monte Carlo's check"): the Monte Carlo values of a
//! reduced effort agree with a longer, independent run within 3 standard errors, the record
//! holds both designs, `--target-error` takes the design range's run on to it and leaves the
//! bracketing ranges at their counts, and bad `--samples` or `--target-error` exit 2 naming
//! the flag, the value and the unit.

use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;
use tempfile::TempDir;

/// A small sweep without the field map: the check, not the design, is under test.
const SMALL: &[&str] = &["design", "-q", "--no-field", "--phi-steps", "8", "--intensity-steps", "8"];

fn uwllf(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::cargo_bin("uwllf").unwrap().current_dir(dir).args(args).output().unwrap()
}

fn verify(dir: &Path, out: &str, samples: &str, seed: &str) -> Value {
    let mut args = SMALL.to_vec();
    args.extend(["--verify", "--samples", samples, "--seed", seed, "--format", "json", "-o", out]);
    let o = uwllf(dir, &args);
    assert!(o.status.code() == Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    let on_disk: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(out).join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["verify"], on_disk["verify"]);
    let html = std::fs::read_to_string(dir.join(out).join("report.html")).unwrap();
    // The report leads with the check: its section is the first.
    assert!(
        html.contains(r#"<h2 id="section-1">The Monte Carlo&#39;s check of the design</h2>"#),
        "the report does not lead with the check"
    );
    summary["verify"].clone()
}

#[test]
fn a_reduced_effort_agrees_with_a_longer_run_within_three_standard_errors() {
    let dir = TempDir::new().unwrap();
    // Independent streams (seeds 1 and 2), four times the paths.
    let short = verify(dir.path(), "short", "25000", "1");
    let long = verify(dir.path(), "long", "100000", "2");
    assert_eq!(short["samples_per_run"], 25000);
    assert_eq!(short["bracket_samples_per_run"], 6250);
    assert_eq!(long["samples_per_run"], 100000);
    let designs = |v: &Value| v["designs"].as_array().unwrap().clone();
    let (a, b) = (designs(&short), designs(&long));
    let names: Vec<&str> = a.iter().map(|d| d["design"].as_str().unwrap()).collect();
    assert_eq!(names, ["chosen point", "built source (Eq. 10)"]);
    let mut compared = 0;
    for (da, db) in a.iter().zip(&b) {
        assert_eq!(da["phi_rad"], db["phi_rad"]);
        assert_eq!(da["ranges_m"].as_array().unwrap().len(), 5);
        assert_eq!(da["ranges_m"][2], da["design_range_m"]);
        for (qa, qb) in
            da["at_design_range"].as_array().unwrap().iter().zip(db["at_design_range"].as_array().unwrap())
        {
            let what = format!("{} {}", da["design"], qa["quantity"]);
            assert_eq!(qa["model"], qb["model"], "{what}: the model does not depend on the paths");
            let (Some(ma), Some(mb)) = (qa["monte_carlo"].as_object(), qb["monte_carlo"].as_object()) else {
                continue;
            };
            let (xa, sa) = (ma["mean"].as_f64().unwrap(), ma["stderr"].as_f64().unwrap());
            let (xb, sb) = (mb["mean"].as_f64().unwrap(), mb["stderr"].as_f64().unwrap());
            assert!(sa > 0.0 && sb > 0.0, "{what}: no standard error");
            let z = (xa - xb).abs() / (sa * sa + sb * sb).sqrt();
            assert!(z <= 3.0, "{what}: {xa} ± {sa} against {xb} ± {sb} (z = {z:.2})");
            compared += 1;
        }
        for d in [da, db] {
            assert!(["meets", "fails", "undecided"].contains(&d["thresholds"].as_str().unwrap()));
            assert!(d["detection_distance"]["model_m"].as_f64().is_some());
        }
    }
    // E_Rsum, L_T, L(0, r0), background and C for both designs.
    assert_eq!(compared, 10);
}

#[test]
fn a_target_error_takes_the_design_range_on_to_it() {
    let dir = TempDir::new().unwrap();
    let mut args = SMALL.to_vec();
    args.extend(["--verify", "--samples", "4000", "--target-error", "0.15", "--max-samples", "200000"]);
    args.extend(["--format", "json", "-o", "out"]);
    let o = uwllf(dir.path(), &args);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v = &serde_json::from_slice::<Value>(&o.stdout).unwrap()["verify"];
    assert_eq!(v["target_error"], 0.15);
    assert_eq!(v["max_samples_per_run"], 200000);
    for d in v["designs"].as_array().unwrap() {
        let at = d["monte_carlo_at_ranges"].as_array().unwrap();
        let paths: Vec<u64> = at.iter().map(|r| r["samples"].as_u64().unwrap()).collect();
        // The bracketing ranges keep their quarter of --samples; the design range went on.
        for (k, &n) in paths.iter().enumerate() {
            if k != 2 {
                assert_eq!(n, 1000, "{}: range {k} took {n} paths", d["design"]);
            }
        }
        let lt = d["at_design_range"].as_array().unwrap().iter().find(|q| q["quantity"] == "L_T").unwrap();
        let error = lt["relative_stderr"].as_f64().unwrap();
        assert!(
            error <= 0.15 || paths[2] == 200000,
            "{}: L_T ± {error} with {} paths, neither at the target nor at the cap",
            d["design"],
            paths[2]
        );
        assert!(paths[2] > 4000, "{}: the design range did not go on ({} paths)", d["design"], paths[2]);
    }
    let report = std::fs::read_to_string(dir.path().join("out").join("report.html")).unwrap();
    assert!(
        report.contains("relative standard error of 15 %"),
        "the report does not say what the runs were taken to"
    );
}

#[test]
fn bad_samples_exit_2_naming_the_flag_value_and_unit() {
    let dir = TempDir::new().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--verify", "--samples", "0"], "--samples must be at least 2 paths per range and run"),
        (&["--verify", "--samples", "1"], "got 1 paths"),
        (&["--verify", "--samples", "200000000"], "got 200000000 paths"),
        (&["--verify", "--samples", "-5"], "--samples <PATHS>"),
        (&["--verify", "--samples", "many"], "--samples <PATHS>"),
        // --samples sets the check's paths: without the check it is an error, not ignored.
        (&["--samples", "1000"], "--verify"),
        (&["--verify", "--target-error", "0"], "--target-error must be a fraction between 0 and 1"),
        (&["--verify", "--target-error", "1.5"], "got 1.5"),
        (
            &["--verify", "--target-error", "0.05", "--max-samples", "1"],
            "--max-samples must be at least 2 paths",
        ),
        (&["--target-error", "0.05"], "--verify"),
        (&["--verify", "--max-samples", "1000"], "--target-error"),
    ];
    for (extra, expected) in cases {
        let mut args = SMALL.to_vec();
        args.extend(*extra);
        args.extend(["-o", "out"]);
        let o = uwllf(dir.path(), &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(expected), "{extra:?}: {err}");
        assert!(!dir.path().join("out").exists(), "{extra:?} wrote its output");
    }
}
