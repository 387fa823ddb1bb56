//! `uwllf experiment curves` end to end: the transport curves against the line-of-sight
//! Monte Carlo of `uwllf montecarlo --axis` at the same points, the intensity fractions of
//! one (distance, divergence) sharing one transport solution, resuming, and bad input.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;
use tempfile::TempDir;

mod common;
use common::{bad_input_exits_2_and_leaves_nothing, ok_json, uwllf};

fn paper_pool() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-pool.toml")
}

/// A plan of two distances, two fractions and one divergence in `dir`.
fn small_plan(dir: &Path) -> PathBuf {
    let plan = dir.join("plan.toml");
    fs::write(
        &plan,
        "distances_m = [0.6, 1.5]\nintensity_fractions = [0.25, 1.0]\ndivergences_deg = [11.4]\n",
    )
    .unwrap();
    plan
}

fn curves(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    let (scenario, plan) = (paper_pool(), small_plan(dir));
    let mut args = vec![
        "experiment",
        "curves",
        scenario.to_str().unwrap(),
        "--plan",
        plan.to_str().unwrap(),
        "-o",
        out,
        "--format",
        "json",
    ];
    args.extend_from_slice(extra);
    uwllf(dir, &args, None)
}

fn points(dir: &Path) -> Vec<Value> {
    let v: Value = serde_json::from_str(&fs::read_to_string(dir.join("curves.json")).unwrap()).unwrap();
    v["points"].as_array().unwrap().clone()
}

fn point(points: &[Value], distance: f64, fraction: f64) -> &Value {
    points
        .iter()
        .find(|p| p["distance_m"] == distance && p["intensity_fraction"] == fraction)
        .unwrap_or_else(|| panic!("no point at {distance} m, {fraction}"))
}

/// `(mean, stderr)` of `key` in `v`.
fn estimate(v: &Value, key: &str) -> (f64, f64) {
    (v[key].as_f64().unwrap(), v[format!("{key}_stderr")].as_f64().unwrap())
}

#[test]
fn transport_curves_agree_with_the_line_of_sight_monte_carlo() {
    let dir = TempDir::new().unwrap();
    ok_json(&curves(dir.path(), "run", &["--samples", "20000", "--seed", "5"]));
    let pts = points(&dir.path().join("run"));
    // The same configuration as a scenario of its own: both arrays at the fraction of their
    // intensity and at the divergence, traced on the axis in independent streams.
    let text = fs::read_to_string(paper_pool()).unwrap();
    for fraction in [0.25, 1.0] {
        let configured: String = text
            .lines()
            .map(|l| {
                if l.starts_with("divergence_rad = ") {
                    format!("divergence_rad = {}", 11.4f64.to_radians())
                } else if l.starts_with("intensity_cd = ") {
                    format!("intensity_cd = {}", 3.28e4 * fraction)
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let scenario = dir.path().join(format!("configured-{fraction}.toml"));
        fs::write(&scenario, configured).unwrap();
        for distance in [0.6, 1.5] {
            let args = [
                "montecarlo",
                scenario.to_str().unwrap(),
                "--axis",
                "--range-m",
                &distance.to_string(),
                "--samples",
                "20000",
                "--seed",
                "11",
                "--format",
                "json",
            ];
            let los = ok_json(&uwllf(dir.path(), &args, None));
            let p = point(&pts, distance, fraction);
            for key in ["contrast", "target_luminance_cd_m2", "background_luminance_cd_m2"] {
                let ((a, sa), (b, sb)) = (estimate(p, key), estimate(&los, key));
                let sigma = (sa * sa + sb * sb).sqrt();
                assert!(
                    (a - b).abs() <= 3.0 * sigma,
                    "{key} at {distance} m, {fraction}: curves {a} ± {sa}, line of sight {b} ± {sb}"
                );
            }
        }
    }
}

#[test]
fn the_fractions_of_one_distance_and_divergence_share_one_solution() {
    let dir = TempDir::new().unwrap();
    let first = ok_json(&curves(dir.path(), "run", &["--samples", "4000"]));
    assert_eq!(first["complete"], true);
    let pts = points(&dir.path().join("run"));
    assert_eq!(pts.len(), 4);
    for distance in [0.6, 1.5] {
        let (quarter, full) = (point(&pts, distance, 0.25), point(&pts, distance, 1.0));
        let ratio = |key: &str| quarter[key].as_f64().unwrap() / full[key].as_f64().unwrap();
        for key in ["e_rsum_lx", "e_rsum_lx_stderr", "target_luminance_cd_m2", "background_luminance_cd_m2"] {
            assert!((ratio(key) - 0.25).abs() < 1e-12, "{key} at {distance} m: {}", ratio(key));
        }
        assert_eq!(quarter["contrast"], full["contrast"]);
        assert_eq!(quarter["paths_target"], full["paths_target"]);
    }
    let solutions: Value =
        serde_json::from_str(&fs::read_to_string(dir.path().join("run/curves.json")).unwrap()).unwrap();
    assert_eq!(solutions["solutions"].as_array().unwrap().len(), 1, "one transport solution");

    // Deterministic: a fresh run gives the same curves; a rerun resumes without tracing.
    ok_json(&curves(dir.path(), "again", &["--samples", "4000"]));
    let csv = |d: &str| fs::read_to_string(dir.path().join(d).join("curves.csv")).unwrap();
    assert_eq!(csv("run"), csv("again"));
    let resumed = ok_json(&curves(dir.path(), "run", &["--samples", "4000"]));
    assert_eq!(resumed["resumed_solutions"], 1);
    assert_eq!(first["resumed_solutions"], 0);
    assert_eq!(csv("run"), csv("again"));
    // Other options on the same directory are refused.
    let out = curves(dir.path(), "run", &["--samples", "5000"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--samples was 4000 and is now 5000"));
}

#[test]
fn the_model_engine_writes_the_same_files_without_errors() {
    let dir = TempDir::new().unwrap();
    let v = ok_json(&curves(dir.path(), "model", &["--engine", "model", "--scattering", "duntley"]));
    assert_eq!(v["engine"], "model");
    let configurations = v["configurations"].as_array().unwrap();
    assert_eq!(configurations.len(), 2);
    // The board, 0.6–1.5 m out, stands out of the water all along: detectable throughout.
    for c in configurations {
        assert_eq!(c["dof_intervals_m"], serde_json::json!([[0.6, 1.5]]), "{v}");
        assert!(c["detection_distance_low_m"].is_null(), "no interval without errors: {v}");
    }
    let pts = points(&dir.path().join("model"));
    assert!(pts.iter().all(|p| p["contrast_stderr"].is_null() && p["contrast"].is_f64()));
    let header = fs::read_to_string(dir.path().join("model/curves.csv")).unwrap();
    assert!(header.starts_with("uwllf_version,engine,distance_m"));
}

#[test]
fn bad_plans_engines_and_efforts_exit_2_naming_them() {
    let dir = TempDir::new().unwrap();
    let cases = vec![
        (vec!["experiment", "curves", "--plan", "table9", "-o", "x"], "unknown plan `table9`"),
        (
            vec!["experiment", "curves", "--engine", "mitsuba", "-o", "x"],
            "invalid value 'mitsuba' for '--engine",
        ),
        (vec!["experiment", "curves", "--target-se", "0", "-o", "x"], "--target-se"),
        (vec!["experiment", "curves", "--samples", "1", "-o", "x"], "--samples must be at least 2"),
        (vec!["experiment", "curves", "--max-paths", "10", "-o", "x"], "--max-paths"),
    ];
    bad_input_exits_2_and_leaves_nothing(dir.path(), &cases);
}
