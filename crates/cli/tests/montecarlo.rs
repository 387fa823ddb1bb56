//! `uwllf montecarlo` and `uwllf validate` end to end (issue: Monte Carlo).

use std::fs;

use serde_json::Value;
use tempfile::TempDir;

mod common;
use common::{ok_json, uwllf};

#[test]
fn the_axis_prints_every_quantity_with_its_error() {
    let dir = TempDir::new().unwrap();
    let args = [
        "montecarlo",
        "--axis",
        "--range-m",
        "5.1",
        "--max-scatter",
        "1",
        "--samples",
        "4000",
        "--seed",
        "3",
        "--format",
        "json",
    ];
    let v = ok_json(&uwllf(dir.path(), &args, Some("1")));
    for key in [
        "target_luminance_cd_m2",
        "path_luminance_cd_m2",
        "background_luminance_cd_m2",
        "contrast",
        "single_scatter_path_luminance_cd_m2",
    ] {
        let x = v[key].as_f64().unwrap_or_else(|| panic!("{key}: {v}"));
        let e = v[format!("{key}_stderr")].as_f64().unwrap();
        assert!(x.is_finite() && e.is_finite() && e >= 0.0, "{key}: {x} ± {e}");
    }
    // One event: the target's run's path luminance is all single scattering, the target all
    // direct; the path as the background less what the board blocks is the same light on the
    // background's paths.
    assert_eq!(v["target_run_path_luminance_cd_m2"], v["single_scatter_path_luminance_cd_m2"]);
    let f = |k: &str| v[k].as_f64().unwrap();
    let z = (f("path_luminance_cd_m2") - f("target_run_path_luminance_cd_m2"))
        / f("path_luminance_cd_m2_stderr").hypot(f("target_run_path_luminance_cd_m2_stderr"));
    assert!(z.abs() < 4.0, "z = {z}: {v}");
    assert!(
        f("blocked_luminance_cd_m2") > 0.0 && f("blocked_luminance_cd_m2") < f("background_luminance_cd_m2")
    );
    assert_eq!(v["target_luminance_cd_m2"], v["target_direct_luminance_cd_m2"]);
    // Bit-identical on two threads.
    let two = ok_json(&uwllf(dir.path(), &args, Some("2")));
    for key in
        ["target_luminance_cd_m2", "path_luminance_cd_m2", "background_luminance_cd_m2", "contrast_stderr"]
    {
        assert_eq!(v[key], two[key], "{key}");
    }
}

#[test]
fn the_image_mode_writes_luminance_error_regions_and_scene() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(
        dir.path(),
        &[
            "montecarlo",
            "--resolution",
            "16x12",
            "--samples",
            "4",
            "--max-scatter",
            "2",
            "-o",
            "mc",
            "--format",
            "json",
        ],
        None,
    );
    let v = ok_json(&out);
    assert_eq!(v["resolution_px"], serde_json::json!([16, 12]));
    for f in ["luminance.npy", "stderr.npy", "regions.png", "luminance.png", "summary.json", "scene.json"] {
        assert!(dir.path().join("mc").join(f).is_file(), "{f}");
    }
    let scene: Value = serde_json::from_slice(&fs::read(dir.path().join("mc/scene.json")).unwrap()).unwrap();
    assert_eq!(scene["lamps"][0]["intensity_cd"], 2.24e5);
    assert!((scene["lamps"][0]["half_angle_rad"].as_f64().unwrap() - 0.07).abs() < 1e-12);
    assert_eq!(scene["image"]["width_px"], 16);
    let lum = fs::read(dir.path().join("mc/luminance.npy")).unwrap();
    assert_eq!(&lum[..6], b"\x93NUMPY");
}

/// `--target-error` on an image takes the frame's two region means on, from the frame's own
/// paths through them, until each is at most the goal; the frame's means stay beside them.
#[test]
fn the_image_mode_takes_its_regions_on_to_a_target_error() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(
        dir.path(),
        &[
            "montecarlo",
            "--resolution",
            "32x24",
            "--samples",
            "2",
            "--max-scatter",
            "2",
            "--target-error",
            "0.04",
            "-o",
            "mc",
            "--format",
            "json",
        ],
        None,
    );
    let v = ok_json(&out);
    for name in ["target", "background_ring"] {
        let r = &v["regions"][name];
        let f = |k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{name}.{k}: {r}"));
        let frame_paths = 2 * r["pixels"].as_u64().unwrap();
        assert!(r["paths"].as_u64().unwrap() > frame_paths, "{name}: more paths than the frame's: {r}");
        assert!(f("frame_stderr") / f("frame_mean") > 0.04, "{name}: the frame alone misses the goal: {r}");
        assert!(f("stderr") / f("mean") <= 0.04, "{name}: {r}");
        let sigma = f("stderr").hypot(f("frame_stderr"));
        assert!((f("mean") - f("frame_mean")).abs() <= 3.0 * sigma, "{name}: {r}");
    }
    assert_eq!(v["regions_target_error"]["relative"], 0.04);
    let summary: Value =
        serde_json::from_slice(&fs::read(dir.path().join("mc/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["regions"], v["regions"]);
}

#[test]
fn bad_montecarlo_input_exits_2_and_leaves_nothing() {
    let dir = TempDir::new().unwrap();
    common::bad_input_exits_2_and_leaves_nothing(
        dir.path(),
        &[
            (vec!["montecarlo", "--axis", "--max-scatter", "0"], "max_scatter must lie in 1"),
            (vec!["montecarlo", "--axis", "--samples", "1"], "--samples must be at least 2"),
            (
                vec!["montecarlo", "--axis", "--range-m", "-1"],
                "--range-m must be positive and finite, got -1 m",
            ),
            (
                vec!["montecarlo", "--pixel", "99,1", "--resolution", "16x12"],
                "--pixel 99,1 is outside the 16x12 px image",
            ),
            (
                vec!["montecarlo", "--axis", "--no-equiangular", "--no-free-flight"],
                "at least one of equiangular and free-flight",
            ),
            (
                vec!["montecarlo", "--axis", "--pool", "--range-m", "7.9"],
                "the target board at (0, 0, 7.9) m is outside the pool",
            ),
            (vec!["montecarlo", "--resolution", "0x5"], "--resolution 0x5 px is outside"),
            (
                vec!["montecarlo", "--axis", "--glow-angle-rad", "4"],
                "--glow-angle-rad must lie in [0, π] rad, got 4 rad",
            ),
            (
                vec!["montecarlo", "--target-error", "0", "-o", "m"],
                "--target-error must be a relative standard error",
            ),
            (vec!["montecarlo", "--max-paths", "9000", "-o", "m"], "give --target-error too"),
            (
                vec!["montecarlo", "--regions-only", "--samples", "9000", "--target-error", "0.1"],
                "give one of them",
            ),
            (vec!["montecarlo", "--axis", "--target-error", "0.1"], "cannot be used with"),
            (vec!["validate", "--ranges-m", "1,0,3", "-o", "v"], "--ranges-m"),
            (vec!["validate", "--samples", "1", "-o", "v"], "--samples must be at least 2"),
        ],
    );
}

/// The multiple-scattering model's verdict on the default scenario at a reduced but unbiased
/// Monte Carlo effort (every scattering order): its background, 1.33 cd/m², is within 10 % of the
/// Monte Carlo's (1.35 ± 0.05 at 1e6 paths), so it never fails; Duntley's hemisphere reading
/// (3.95) always does (docs/multiple-scattering.md §6).
#[test]
fn validate_finds_the_multiple_scattering_background_and_duntley_s_apart() {
    let dir = TempDir::new().unwrap();
    let args = ["validate", "--ranges-m", "3,5.1,2", "--samples", "40000", "-o", "v", "-q"];
    let out = uwllf(dir.path(), &args, None);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&fs::read(dir.path().join("v/validation.json")).unwrap()).unwrap();
    let finding = |reading: &str| {
        v["findings"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["reading"] == reading && f["quantity"] == "background")
            .unwrap_or_else(|| panic!("no background finding for {reading}: {}", v["findings"]))
            .clone()
    };
    for row in v["rows"].as_array().unwrap() {
        let model = row["model"]["multiple"]["background_luminance_cd_m2"].as_f64().unwrap();
        assert!((model / 1.33 - 1.0).abs() < 0.02, "{row}");
    }
    let (m, h) = (finding("multiple"), finding("duntley-hemisphere"));
    assert!(m["fails_at_m"].as_array().unwrap().is_empty(), "{m}");
    assert_eq!(h["fails_at_m"].as_array().unwrap().len(), 2, "{h}");
}

#[test]
fn validate_writes_the_comparison() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(
        dir.path(),
        &["validate", "--ranges-m", "2,5.1,2", "--samples", "2000", "--max-scatter", "8", "-o", "v", "-q"],
        None,
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&fs::read(dir.path().join("v/validation.json")).unwrap()).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[1]["range_m"], 5.1);
    // The model side is the model's: C at 5.10 m with hemisphere spread (README, Issue 2).
    assert!(
        (rows[1]["model"]["duntley-hemisphere"]["contrast"].as_f64().unwrap() - 0.139579429).abs() < 1e-6
    );
    // 5 quantities × 3 readings (multiple, duntley-hemisphere, duntley-cone).
    assert!(v["findings"].as_array().unwrap().len() == 15);
    let csv = fs::read_to_string(dir.path().join("v/validation.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3);
    assert!(csv.starts_with("range_m,range_al,mc_e_rsum_lx,mc_e_rsum_lx_stderr"));
    for f in [
        "report.html",
        "plots/contrast.svg",
        "plots/contrast.png",
        "plots/luminance.svg",
        "plots/illuminance.png",
    ] {
        assert!(dir.path().join("v").join(f).is_file(), "{f}");
    }
    let html = fs::read_to_string(dir.path().join("v/report.html")).unwrap();
    uwllf_report::check_self_contained(&html).unwrap();
}

#[test]
fn both_estimators_run_and_say_which() {
    let dir = TempDir::new().unwrap();
    let base = ["montecarlo", "--axis", "--samples", "3000", "--max-scatter", "8", "--format", "json"];
    let backward = ok_json(&uwllf(dir.path(), &base, None));
    assert_eq!(backward["estimator"], "backward", "the default");
    let combined = ok_json(&uwllf(dir.path(), &[&base[..], &["--estimator", "combined"]].concat(), None));
    assert_eq!(combined["estimator"]["combined"]["glow_angle_rad"], 0.3);
    assert_eq!(combined["estimator"]["combined"]["camera_angle_rad"], 0.3);
    // Both see the same exact parts: the directly lit target and single scattering.
    for key in ["target_direct_luminance_cd_m2", "single_scatter_background_luminance_cd_m2"] {
        let (a, b) = (backward[key].as_f64().unwrap(), combined[key].as_f64().unwrap());
        assert!((a - b).abs() <= 1e-9 * a.abs().max(1e-30), "{key}: {a} vs {b}");
    }
}

/// The shipped validation suite (scenarios/validation).
fn suite_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/validation")
}

#[test]
fn the_suite_writes_a_row_per_point_with_verdicts() {
    let dir = TempDir::new().unwrap();
    let suite = suite_dir();
    let args = [
        "validate",
        "--suite",
        "--suite-dir",
        suite.to_str().unwrap(),
        "--only",
        "paper-turbid-harbor",
        "--ranges-al",
        "3,7.3,2",
        "--samples",
        "2000",
        "--max-scatter",
        "8",
        "-o",
        "s",
        "-q",
    ];
    let out = uwllf(dir.path(), &args, None);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let text = fs::read_to_string(dir.path().join("s/suite.csv")).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        [
            "scenario",
            "pool",
            "range_m",
            "range_al",
            "quantity",
            "reading",
            "model",
            "mc",
            "mc_stderr",
            "relative_error",
            "verdict",
            "mc_largest_path_share",
            "mc_paths"
        ]
    );
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    // 2 ranges × 5 quantities × 3 readings.
    assert_eq!(rows.len(), 30);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in &rows {
        assert!(["holds", "fails", "undecided"].contains(&&row[col("verdict")]), "{row:?}");
        assert_eq!(&row[col("scenario")], "paper-turbid-harbor");
    }
    // Duntley's hemisphere spread puts the background at 3.95 cd/m² against Monte Carlo's
    // 1.35: a known failure at every range.
    let bg: Vec<&csv::StringRecord> = rows
        .iter()
        .filter(|r| {
            &r[col("reading")] == "duntley-hemisphere" && &r[col("quantity")] == "background_luminance_cd_m2"
        })
        .collect();
    assert_eq!(bg.len(), 2);
    for row in bg {
        assert_eq!(&row[col("verdict")], "fails", "{row:?}");
        let model: f64 = row[col("model")].parse().unwrap();
        assert!((model - 3.95).abs() < 0.05, "{row:?}");
    }

    let v: Value = serde_json::from_slice(&fs::read(dir.path().join("s/suite.json")).unwrap()).unwrap();
    assert_eq!(v["scenarios"].as_array().unwrap().len(), 1);
    assert!(v["errors"].as_array().unwrap().is_empty());
    let dd = &v["scenarios"][0]["detection_distance"];
    assert!(dd["beyond_last_range"].is_boolean() && dd["models_m"]["duntley-cone"].is_number(), "{dd}");
    let detection = fs::read_to_string(dir.path().join("s/detection.csv")).unwrap();
    assert_eq!(detection.lines().count(), 2, "{detection}");
    for f in ["maps/duntley-hemisphere-contrast.svg", "maps/duntley-cone-background_luminance_cd_m2.png"] {
        assert!(dir.path().join("s").join(f).is_file(), "{f}");
    }
    let html = fs::read_to_string(dir.path().join("s/report.html")).unwrap();
    uwllf_report::check_self_contained(&html).unwrap();
}

#[test]
fn a_bad_scenario_in_the_suite_is_recorded_and_the_rest_goes_on() {
    let dir = TempDir::new().unwrap();
    let suite = dir.path().join("suite");
    fs::create_dir(&suite).unwrap();
    fs::copy(suite_dir().join("hg-0.8.toml"), suite.join("good.toml")).unwrap();
    fs::write(suite.join("bad.toml"), "schema_version = 1\n[water]\nc_per_m = -1\n").unwrap();
    fs::write(
        suite.join("suite.toml"),
        "ranges_al = [2.0]\n[[scenario]]\nfile = \"bad.toml\"\n[[scenario]]\nfile = \"good.toml\"\n\
         [[scenario]]\nfile = \"missing.toml\"\n",
    )
    .unwrap();
    let out = uwllf(
        dir.path(),
        &[
            "validate",
            "--suite",
            "--suite-dir",
            "suite",
            "--samples",
            "200",
            "--max-scatter",
            "2",
            "-o",
            "s",
            "-q",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let errors = fs::read_to_string(dir.path().join("s/errors.csv")).unwrap();
    assert_eq!(errors.lines().count(), 3, "{errors}");
    assert!(errors.contains("bad") && errors.contains("missing"), "{errors}");
    let rows = fs::read_to_string(dir.path().join("s/suite.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 15, "the good scenario's 15 points: {rows}");
    let html = fs::read_to_string(dir.path().join("s/report.html")).unwrap();
    assert!(html.contains("bad.toml") && html.contains("missing.toml"));
}

/// `validate --suite` on a directory that holds a suite run with the same options resumes it:
/// the scenarios already done are not run again and the tables come out the same; other
/// options are refused (exit 2) unless `--force`.
#[test]
fn the_suite_resumes_a_run_with_the_same_options() {
    let dir = TempDir::new().unwrap();
    let suite = suite_dir();
    let run = |samples: &str, force: bool| {
        let mut args = vec!["validate", "--suite", "--suite-dir", suite.to_str().unwrap()];
        args.extend(["--only", "hg-0.8", "--only", "offset-2", "--ranges-al", "1,3,2", "--max-scatter", "8"]);
        args.extend(["--samples", samples, "-o", "s", "-q"]);
        if force {
            args.push("--force");
        }
        uwllf(dir.path(), &args, None)
    };
    let first = run("500", false);
    assert_eq!(first.status.code(), Some(0), "{}", String::from_utf8_lossy(&first.stderr));
    let record = dir.path().join("s/runs/hg-0.8.json");
    let stamp = fs::metadata(&record).unwrap().modified().unwrap();
    let table = fs::read(dir.path().join("s/suite.csv")).unwrap();

    let again = run("500", false);
    assert_eq!(again.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&again.stdout);
    assert!(stdout.contains("2 of 2 configurations were already done"), "{stdout}");
    assert_eq!(fs::metadata(&record).unwrap().modified().unwrap(), stamp, "not run again");
    assert_eq!(fs::read(dir.path().join("s/suite.csv")).unwrap(), table);

    let other = run("600", false);
    assert_eq!(other.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&other.stderr);
    assert!(stderr.contains("--samples was 500 and is now 600") && stderr.contains("--force"), "{stderr}");
    assert_eq!(fs::read(dir.path().join("s/suite.csv")).unwrap(), table, "a refused run writes nothing");
    assert_eq!(run("600", true).status.code(), Some(0));
    assert_ne!(fs::metadata(&record).unwrap().modified().unwrap(), stamp, "forced: run again");
}
