//! `uwllf experiment simulate --engine montecarlo` end to end, at low effort: the intensity
//! fractions of one (distance, divergence) share one transport solution, `--regions-only`
//! writes the region means, a rerun resumes, and bad input exits 2.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;
use tempfile::TempDir;

mod common;
use common::{bad_input_exits_2_and_leaves_nothing, ok_json, uwllf};

/// A plan of a near distance (the board fills the 16 × 12 frame: no ring) and the design
/// range (a ring), two fractions and one divergence.
fn small_plan(dir: &Path) -> PathBuf {
    let plan = dir.join("plan.toml");
    fs::write(
        &plan,
        "distances_m = [0.3, 5.1]\nintensity_fractions = [0.25, 1.0]\ndivergences_deg = [11.4]\n",
    )
    .unwrap();
    plan
}

fn simulate(dir: &Path, out: &str, extra: &[&str]) -> Value {
    let plan = small_plan(dir);
    let mut args = vec![
        "experiment",
        "simulate",
        "--plan",
        plan.to_str().unwrap(),
        "--engine",
        "montecarlo",
        "--resolution",
        "16x12",
        "--max-scatter",
        "4",
        "-o",
        out,
        "--format",
        "json",
    ];
    args.extend_from_slice(extra);
    ok_json(&uwllf(dir, &args, None))
}

/// The manifest's rows as maps from column to value.
fn manifest(dir: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(dir.join("manifest.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    r.records()
        .map(|row| header.iter().zip(row.unwrap().iter()).map(|(k, v)| (k.into(), v.into())).collect())
        .collect()
}

/// Two fractions of one (distance, divergence) are one solution scaled: the same luminance
/// file, scales that are the fractions, the same scene contrast, and (noise off, fixed
/// exposure) DN above the black level in the ratio of the fractions to the rounding of a DN.
#[test]
fn intensity_fractions_share_one_solution() {
    let tmp = TempDir::new().unwrap();
    let v = simulate(tmp.path(), "run", &["--paths", "2", "--noise", "off", "--exposure", "fixed"]);
    assert_eq!(v["rendered"], 4);
    let rows = manifest(&tmp.path().join("run"));
    for d in ["0.3", "5.1"] {
        let at =
            |f: &str| rows.iter().find(|r| r["distance_m"] == d && r["intensity_fraction"] == f).unwrap();
        let (quarter, full) = (at("0.25"), at("1"));
        assert_eq!(quarter["luminance_npy"], full["luminance_npy"], "{d} m: one solution");
        assert_eq!(quarter["stderr_npy"], full["stderr_npy"]);
        assert_eq!(quarter["luminance_scale"], "0.25");
        assert_eq!(full["luminance_scale"], "1");
        assert_eq!(quarter["scene_contrast"], full["scene_contrast"], "{d} m: C does not depend on I");
        let lum = uwllf_imageio::read_npy_f64(&tmp.path().join("run").join(&full["luminance_npy"])).unwrap();
        assert!(lum.data.iter().all(|v| v.is_finite() && *v >= 0.0) && lum.data.iter().any(|v| *v > 0.0));
        let black: f64 = full["black_level_dn"].parse().unwrap();
        let dn = |r: &std::collections::HashMap<String, String>| {
            uwllf_imageio::read_image(&tmp.path().join("run").join(&r["image"])).unwrap().luminance()
        };
        let (a, b) = (dn(quarter), dn(full));
        let max = b.data.iter().copied().fold(0.0, f64::max);
        let mut compared = 0;
        for (qa, fb) in a.data.iter().zip(&b.data) {
            if *fb < 65535.0 {
                assert!(((qa - black) - 0.25 * (fb - black)).abs() <= 1.0, "{d} m: {qa} against {fb} DN");
                compared += (fb - black > 8.0) as usize;
            }
        }
        assert!(compared > 0, "{d} m: some pixel well above the black level (max {max} DN)");
    }
    // The near distance has no ring: its background frame comes from its own solution.
    let near = rows.iter().find(|r| r["distance_m"] == "0.3").unwrap();
    assert!(!near["background_image"].is_empty() && !near["background_luminance_npy"].is_empty());
}

/// A rerun skips every complete image and traces nothing again; `--regions-only` resumes
/// from its log and writes the same regions.csv.
#[test]
fn a_rerun_skips_what_is_done() {
    let tmp = TempDir::new().unwrap();
    simulate(tmp.path(), "run", &["--paths", "2"]);
    let lum = tmp.path().join("run/transport/lum_d5.10m_i1.000_p11.4deg.npy");
    let before = fs::metadata(&lum).unwrap().modified().unwrap();
    let again = simulate(tmp.path(), "run", &["--paths", "2"]);
    assert_eq!((again["rendered"].as_u64(), again["skipped"].as_u64()), (Some(0), Some(4)));
    assert_eq!(fs::metadata(&lum).unwrap().modified().unwrap(), before, "the solution is not traced again");

    let first = simulate(tmp.path(), "regions", &["--regions-only", "--paths", "512"]);
    assert_eq!((first["solutions_traced"].as_u64(), first["estimated"].as_u64()), (Some(2), Some(4)));
    let csv = fs::read_to_string(tmp.path().join("regions/regions.csv")).unwrap();
    let again = simulate(tmp.path(), "regions", &["--regions-only", "--paths", "512"]);
    assert_eq!((again["solutions_traced"].as_u64(), again["solutions_resumed"].as_u64()), (Some(0), Some(2)));
    assert_eq!(fs::read_to_string(tmp.path().join("regions/regions.csv")).unwrap(), csv);
    // Each row: the fraction's means, the shared contrast, a background from the ring or,
    // where the board fills the frame, from the frame without it.
    let mut r = csv::Reader::from_reader(csv.as_bytes());
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    let h = r.headers().unwrap().clone();
    let col = |row: &csv::StringRecord, k: &str| row[h.iter().position(|x| x == k).unwrap()].to_string();
    for row in &rows {
        let from = col(row, "background_from");
        assert_eq!(from, if col(row, "distance_m") == "0.3" { "no-board" } else { "ring" });
        let c: f64 = col(row, "contrast").parse().unwrap();
        assert!(c.is_finite());
    }
}

/// An image whose board covers no pixel (5.1 m on a 4 × 3 frame) fails its rows into
/// errors.csv and the run exits 2; the near rows are still estimated.
#[test]
fn a_region_that_cannot_be_estimated_fails_its_rows_only() {
    let tmp = TempDir::new().unwrap();
    let plan = small_plan(tmp.path());
    let args = [
        "experiment",
        "simulate",
        "--plan",
        plan.to_str().unwrap(),
        "--engine",
        "montecarlo",
        "--regions-only",
        "--resolution",
        "4x3",
        "--paths",
        "256",
        "--max-scatter",
        "4",
        "-o",
        "run",
    ];
    let out = uwllf(tmp.path(), &args, None);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let errors = fs::read_to_string(tmp.path().join("run/errors.csv")).unwrap();
    assert_eq!(errors.lines().count(), 3, "{errors}");
    assert!(errors.contains("5.1") && errors.contains("target region is empty"), "{errors}");
    let regions = fs::read_to_string(tmp.path().join("run/regions.csv")).unwrap();
    assert_eq!(regions.lines().count(), 3, "two near rows: {regions}");
}

/// Unknown engine, regions-only with the model, and a bad effort: exit 2 naming the flag.
#[test]
fn bad_engine_input_exits_2() {
    let tmp = TempDir::new().unwrap();
    let cases = vec![
        (vec!["experiment", "simulate", "--engine", "raytrace", "-o", "x"], "--engine"),
        (
            vec!["experiment", "simulate", "--regions-only", "-o", "x"],
            "--regions-only needs --engine montecarlo",
        ),
        (vec!["experiment", "simulate", "--engine", "montecarlo", "--paths", "1", "-o", "x"], "--paths"),
        (
            vec![
                "experiment",
                "simulate",
                "--engine",
                "montecarlo",
                "--regions-only",
                "--target-error",
                "0",
                "-o",
                "x",
            ],
            "--target-error",
        ),
        (vec!["montecarlo", "--regions-only", "--max-paths", "10"], "--max-paths"),
        (
            vec!["experiment", "simulate", "--engine", "montecarlo", "--forward-scatter", "0.01", "-o", "x"],
            "takes no --forward-scatter",
        ),
    ];
    bad_input_exits_2_and_leaves_nothing(tmp.path(), &cases);
}
