//! Integration tests of the `uwllf` binary: each runs the real program in a
//! temporary directory and checks its output and exit code.
//!
//! Reference values at the paper's design range (Table 2: r = 5.10 m, c = 7 / 5.10 /m,
//! S0 = 1.35 m, phi = 0.14 rad, I = 2.24e5 cd) come from the program's own output when these
//! tests were written, so they guard against regressions; the AL figure is the paper's
//! `range_al = 5.10 m × 1.43 /m = 7.293` (docs/model.md §1).
//!
//! Every run is checked for "panicked", and (except where the input itself is NaN and the
//! message echoes it) for "NaN" on stdout and stderr.

use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::Stdio;

use assert_cmd::Command;
use serde_json::Value;
use tempfile::TempDir;

/// The design range of the default scenario [m] (Table 2).
const DESIGN_RANGE_M: f64 = 5.10;
/// `E_Rsum` at the design range [lx]: the program's value, 0.19894763 lx.
const DESIGN_E_RSUM_LX: f64 = 0.1989476;
/// Apparent contrast at the design range: the program's value, 0.13957943.
const DESIGN_CONTRAST: f64 = 0.1395794;
/// The design range in AL of c_ref = 1.43 /m: 5.10 × 1.43 (docs/model.md §1).
const DESIGN_RANGE_AL: f64 = 7.293;

// --- helpers -------------------------------------------------------------------------------

/// The workspace's example scenarios.
fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// A file of `tests/fixtures`.
fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// The text of `scenarios/default.toml` (the embedded default).
fn default_toml() -> String {
    fs::read_to_string(scenarios_dir().join("default.toml")).expect("scenarios/default.toml is readable")
}

/// `text` with its one occurrence of `old` replaced by `new`.
fn edit(text: &str, old: &str, new: &str) -> String {
    assert_eq!(text.matches(old).count(), 1, "`{old}` should occur exactly once in the scenario");
    text.replacen(old, new, 1)
}

/// The 1-based line of the one line of `text` that contains `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    let lines: Vec<usize> =
        text.lines().enumerate().filter(|(_, l)| l.contains(needle)).map(|(i, _)| i + 1).collect();
    assert_eq!(lines.len(), 1, "`{needle}` should be on exactly one line");
    lines[0]
}

/// What one run of the program gave.
#[derive(Debug)]
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs `uwllf ARGS` in `dir`; checks only that it did not panic.
fn run_raw(dir: &Path, args: &[&str]) -> Run {
    let out = Command::cargo_bin("uwllf").expect("the uwllf binary").current_dir(dir).args(args).output();
    let out = out.expect("uwllf runs");
    let run = Run {
        code: out.status.code(),
        stdout: String::from_utf8(out.stdout).expect("stdout is UTF-8"),
        stderr: String::from_utf8(out.stderr).expect("stderr is UTF-8"),
    };
    for (name, text) in [("stdout", &run.stdout), ("stderr", &run.stderr)] {
        assert!(!text.contains("panicked"), "uwllf {args:?} panicked; {name}:\n{text}");
    }
    run
}

/// Runs `uwllf ARGS` in `dir`; checks that it neither panicked nor printed a NaN.
fn run(dir: &Path, args: &[&str]) -> Run {
    let run = run_raw(dir, args);
    for (name, text) in [("stdout", &run.stdout), ("stderr", &run.stderr)] {
        assert!(!text.contains("NaN"), "uwllf {args:?} printed NaN on {name}:\n{text}");
    }
    run
}

/// Runs `uwllf ARGS` in `dir` and requires exit 0.
fn run_ok(dir: &Path, args: &[&str]) -> Run {
    let r = run(dir, args);
    assert_eq!(r.code, Some(0), "uwllf {args:?} failed:\n{}", r.stderr);
    r
}

/// Requires exit 2 with nothing on stdout and every one of `expected` on stderr.
fn assert_bad(r: &Run, what: &str, expected: &[&str]) {
    assert_eq!(r.code, Some(2), "{what}: exit code; stderr:\n{}", r.stderr);
    assert!(r.stdout.is_empty(), "{what}: stdout should be empty, got:\n{}", r.stdout);
    for e in expected {
        assert!(r.stderr.contains(e), "{what}: stderr should contain `{e}`, got:\n{}", r.stderr);
    }
}

/// Writes the scenario `text` as `dir/name` and requires `scenario check`, `scenario show`,
/// `model` and `detect` on it to fail with exit 2, nothing on stdout, and a message naming
/// the file (with `:line:` when `line` is given) and each of `expected`. Returns the message.
fn expect_bad_scenario(dir: &Path, name: &str, text: &str, line: Option<usize>, expected: &[&str]) -> String {
    fs::write(dir.join(name), text).expect("writing the scenario");
    let place = match line {
        Some(l) => format!("{name}:{l}:"),
        None => name.to_string(),
    };
    let mut all = vec![place.as_str()];
    all.extend_from_slice(expected);
    let mut message = String::new();
    let runs = [
        vec!["scenario", "check", name],
        vec!["scenario", "show", name],
        vec!["model", name, "--format=json"],
        vec!["detect", name],
    ];
    for args in runs {
        let r = run(dir, &args);
        assert_bad(&r, &format!("uwllf {args:?} on {name}"), &all);
        message = r.stderr;
    }
    message
}

/// Requires `uwllf ARGS` (on the embedded default) to fail with exit 2, nothing on stdout,
/// and each of `expected` on stderr.
fn expect_bad_flags(args: &[&str], expected: &[&str]) {
    let dir = TempDir::new().unwrap();
    let r = run(dir.path(), args);
    assert_bad(&r, &format!("uwllf {args:?}"), expected);
}

/// Parses one JSON document.
fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not one JSON document ({e}):\n{text}"))
}

/// The number at `key` of a JSON object.
fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

/// `|actual - expected| <= rel_tol · |expected|`.
fn assert_rel(actual: f64, expected: f64, rel_tol: f64, what: &str) {
    let err = ((actual - expected) / expected).abs();
    assert!(err <= rel_tol, "{what}: {actual} vs {expected}, relative error {err:e} > {rel_tol:e}");
}

/// The names of the files in `dir`, sorted.
fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

/// Everything after the first line (the comment naming the origin) of `scenario show`.
fn show_body(text: &str) -> &str {
    assert!(text.starts_with("# "), "`scenario show` should start with a comment line:\n{text}");
    text.split_once('\n').map_or("", |(_, body)| body)
}

// --- 1. `uwllf model` at one range ---------------------------------------------------------

/// Req. 1: `uwllf model` without arguments evaluates the embedded default at its design
/// range and prints a table.
#[test]
fn model_without_arguments_prints_the_design_case() {
    let dir = TempDir::new().unwrap();
    let r = run_ok(dir.path(), &["model"]);
    assert!(r.stdout.contains("paper design case"), "{}", r.stdout);
    assert!(r.stdout.contains("5.1 m = 7.293 AL (PPLF)"), "{}", r.stdout);
    assert!(r.stdout.contains("contrast C"), "{}", r.stdout);
    assert!(r.stderr.is_empty(), "the default has no warnings, got:\n{}", r.stderr);
}

/// Req. 1: `--format json` gives one JSON object with unit-suffixed keys, the version and the
/// resolved scenario, and the design-range values.
#[test]
fn model_json_at_the_design_range() {
    let dir = TempDir::new().unwrap();
    let r = run_ok(dir.path(), &["model", "--scattering", "duntley", "--format", "json"]);
    let v = json(&r.stdout);
    assert!(v.is_object());
    for key in [
        "uwllf_version",
        "scenario",
        "range_m",
        "range_al",
        "layer",
        "e_rd_lx",
        "e_rs_lx",
        "e_rsum_lx",
        "target_luminance_cd_m2",
        "background_luminance_cd_m2",
        "contrast",
        "detectable",
        "warnings",
    ] {
        assert!(v.get(key).is_some(), "missing key `{key}` in {v}");
    }
    assert_eq!(v["uwllf_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["scenario"]["schema_version"], 1);
    assert_rel(v["scenario"]["target"]["range_m"].as_f64().unwrap(), DESIGN_RANGE_M, 1e-12, "scenario range");
    assert_rel(num(&v, "range_m"), DESIGN_RANGE_M, 1e-12, "range_m");
    assert_rel(num(&v, "range_al"), DESIGN_RANGE_AL, 1e-9, "range_al");
    assert_eq!(v["layer"], "PPLF");
    assert_rel(num(&v, "e_rsum_lx"), DESIGN_E_RSUM_LX, 1e-6, "e_rsum_lx");
    assert_rel(num(&v, "e_rd_lx") + num(&v, "e_rs_lx"), num(&v, "e_rsum_lx"), 1e-12, "Eq. 5");
    assert_rel(num(&v, "contrast"), DESIGN_CONTRAST, 1e-5, "contrast");
    assert_eq!(v["detectable"], true);
    assert_eq!(v["warnings"], Value::Array(vec![]));
}

/// Req. 1: `--range-al 7.293` is the design range 5.10 m (AL of c_ref = 1.43 /m).
#[test]
fn model_range_al_is_range_m_times_c_ref() {
    let dir = TempDir::new().unwrap();
    let al = json(
        &run_ok(dir.path(), &["model", "--scattering", "duntley", "--range-al", "7.293", "--format", "json"])
            .stdout,
    );
    let m = json(
        &run_ok(dir.path(), &["model", "--scattering", "duntley", "--range-m", "5.1", "--format", "json"])
            .stdout,
    );
    assert_rel(num(&al, "range_m"), DESIGN_RANGE_M, 1e-12, "range_m from --range-al");
    assert_rel(num(&al, "contrast"), num(&m, "contrast"), 1e-9, "contrast");
    assert_rel(num(&al, "e_rsum_lx"), num(&m, "e_rsum_lx"), 1e-9, "e_rsum_lx");
}

/// Req. 1: a point on the camera axis is the same evaluation as that range.
#[test]
fn model_point_on_the_axis_equals_the_range() {
    let dir = TempDir::new().unwrap();
    let p = json(
        &run_ok(dir.path(), &["model", "--scattering", "duntley", "--point", "0,0,5.1", "--format", "json"])
            .stdout,
    );
    let m = json(
        &run_ok(dir.path(), &["model", "--scattering", "duntley", "--range-m", "5.1", "--format", "json"])
            .stdout,
    );
    assert_rel(num(&p, "contrast"), num(&m, "contrast"), 1e-9, "contrast");
    assert_rel(num(&p, "e_rsum_lx"), num(&m, "e_rsum_lx"), 1e-9, "e_rsum_lx");
    assert_eq!(p["point_m"], serde_json::json!([0.0, 0.0, 5.1]));
}

/// Req. 1: an off-axis point (Eq. 2 as a field) is at range |A| and gives finite numbers.
#[test]
fn model_off_axis_point() {
    let dir = TempDir::new().unwrap();
    let v = json(&run_ok(dir.path(), &["model", "--point", "0.3,0,4", "--format", "json"]).stdout);
    assert_rel(num(&v, "range_m"), (0.3f64 * 0.3 + 16.0).sqrt(), 1e-12, "range of the point");
    for key in ["e_rsum_lx", "contrast", "background_luminance_cd_m2"] {
        assert!(num(&v, key).is_finite(), "{key}");
    }
}

/// Req. 1: `field` evaluates the target's light where it bends and interpolates between;
/// `--every-point` evaluates it everywhere, and the two maps agree (docs/model.md §6).
#[test]
fn field_interpolates_where_the_light_does_not_bend() {
    let dir = TempDir::new().unwrap();
    let contrasts = |out: &str| -> Vec<f64> {
        let mut reader = csv::Reader::from_path(dir.path().join(out).join("field.csv")).unwrap();
        let col = reader.headers().unwrap().iter().position(|h| h == "contrast").unwrap();
        reader.records().map(|r| r.unwrap()[col].parse().unwrap()).collect()
    };
    let mut evaluated = Vec::new();
    for (out, extra) in [("filled", None), ("every", Some("--every-point"))] {
        let mut args = vec!["field", "--resolution", "65x65", "--format", "json", "-q", "-o", out];
        args.extend(extra);
        let v = json(&run_ok(dir.path(), &args).stdout);
        evaluated.push(v["points_evaluated"].as_u64().unwrap());
    }
    assert!(evaluated[0] < evaluated[1], "{evaluated:?}");
    assert_eq!(evaluated[1], 65 * 65);
    for (a, b) in contrasts("every").iter().zip(contrasts("filled")) {
        assert!((a - b).abs() <= 1e-2 * a.abs().max(0.1), "C {a} against {b}");
    }
}

/// Req. 1: the single-evaluation CSV is a header and one row.
#[test]
fn model_csv_single_row() {
    let dir = TempDir::new().unwrap();
    let r = run_ok(dir.path(), &["model", "--scattering", "duntley", "--format", "csv"]);
    let mut reader = csv::Reader::from_reader(r.stdout.as_bytes());
    let header = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 1);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no `{name}`"));
    let contrast: f64 = rows[0][col("contrast")].parse().unwrap();
    assert_rel(contrast, DESIGN_CONTRAST, 1e-5, "csv contrast");
}

// --- 2. curves ------------------------------------------------------------------------------

/// Req. 2: a CSV curve from 0.2 m to 6 m by 0.1 m is a header and 59 rows, its 5.1 m row equal
/// to the single evaluation there.
#[test]
fn curve_csv_has_59_rows() {
    let dir = TempDir::new().unwrap();
    let args = [
        "model",
        "--scattering",
        "duntley",
        "--from-m",
        "0.2",
        "--to-m",
        "6",
        "--step-m",
        "0.1",
        "--format",
        "csv",
    ];
    let r = run_ok(dir.path(), &args);
    let mut reader = csv::Reader::from_reader(r.stdout.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no `{name}`"));
    let (range, contrast) = (col("range_m"), col("contrast"));
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 59, "(6 - 0.2) / 0.1 + 1 = 59 rows");
    let ranges: Vec<f64> = rows.iter().map(|row| row[range].parse().unwrap()).collect();
    assert_rel(ranges[0], 0.2, 1e-12, "first range");
    assert_rel(ranges[58], 6.0, 1e-12, "last range");
    let row = rows.iter().find(|row| (row[range].parse::<f64>().unwrap() - 5.1).abs() < 1e-9).expect("5.1 m");
    let single = json(
        &run_ok(dir.path(), &["model", "--scattering", "duntley", "--range-m", "5.1", "--format", "json"])
            .stdout,
    );
    assert_rel(row[contrast].parse().unwrap(), num(&single, "contrast"), 1e-9, "5.1 m contrast");
}

/// Req. 2: the JSON curve is 59 JSON lines, each one object with the provenance, and the 5.1 m
/// line equals the single evaluation.
#[test]
fn curve_json_lines() {
    let dir = TempDir::new().unwrap();
    let args = [
        "model",
        "--scattering",
        "duntley",
        "--from-m",
        "0.2",
        "--to-m",
        "6",
        "--step-m",
        "0.1",
        "--format",
        "json",
    ];
    let r = run_ok(dir.path(), &args);
    let lines: Vec<Value> = r.stdout.lines().map(json).collect();
    assert_eq!(lines.len(), 59);
    for v in &lines {
        assert!(v.is_object());
        assert_eq!(v["uwllf_version"], env!("CARGO_PKG_VERSION"));
        assert!(num(v, "contrast").is_finite());
    }
    let at = lines.iter().find(|v| (num(v, "range_m") - 5.1).abs() < 1e-9).expect("a 5.1 m line");
    let single = json(
        &run_ok(dir.path(), &["model", "--scattering", "duntley", "--range-m", "5.1", "--format", "json"])
            .stdout,
    );
    assert_rel(num(at, "contrast"), num(&single, "contrast"), 1e-9, "5.1 m contrast");
    assert_rel(num(at, "e_rsum_lx"), num(&single, "e_rsum_lx"), 1e-9, "5.1 m e_rsum_lx");
}

/// Req. 2: the table curve has a header and one line per range.
#[test]
fn curve_table() {
    let dir = TempDir::new().unwrap();
    let r = run_ok(dir.path(), &["model", "--from-m", "0.2", "--to-m", "6", "--step-m", "0.1"]);
    assert_eq!(r.stdout.lines().count(), 60);
    assert!(r.stdout.lines().next().unwrap().contains("range_m"));
}

// --- 3. detection ---------------------------------------------------------------------------

/// Req. 3: `detect` on the default: contrast-limited at 7–8 AL with a full depth of field.
#[test]
fn detect_default_json() {
    let dir = TempDir::new().unwrap();
    let v = json(&run_ok(dir.path(), &["detect", "--scattering", "duntley", "--format", "json"]).stdout);
    for key in [
        "uwllf_version",
        "scenario",
        "detection_distance_m",
        "detection_distance_al",
        "limited_by",
        "dof_intervals_m",
        "full_dof",
        "negative_contrast_until_m",
        "warnings",
    ] {
        assert!(v.get(key).is_some(), "missing key `{key}` in {v}");
    }
    let dd_al = num(&v, "detection_distance_al");
    assert!((7.0..8.0).contains(&dd_al), "DD {dd_al} AL should lie in [7, 8) (docs/model.md §4)");
    assert_rel(dd_al, num(&v, "detection_distance_m") * 1.43, 1e-9, "DD in AL of c_ref = 1.43 /m");
    assert_eq!(v["limited_by"], "contrast");
    assert_eq!(v["full_dof"], true);
    assert_eq!(v["negative_contrast_until_m"], Value::Null);
    let dof = v["dof_intervals_m"].as_array().unwrap();
    assert_eq!(dof.len(), 1, "{v}");
    assert_rel(dof[0][0].as_f64().unwrap(), 0.2, 1e-12, "DOF starts at the near range");
    assert_rel(dof[0][1].as_f64().unwrap(), num(&v, "detection_distance_m"), 1e-12, "DOF ends at DD");
    assert!(v["warnings"].is_array());
}

/// Req. 3: `--spread cone` keeps the spread light in the cone: energy-limited, a near
/// negative-contrast zone, no full depth of field (docs/model.md §4).
#[test]
fn detect_cone_spread() {
    let dir = TempDir::new().unwrap();
    let hemi = json(&run_ok(dir.path(), &["detect", "--scattering", "duntley", "--format", "json"]).stdout);
    let cone = json(
        &run_ok(dir.path(), &["detect", "--scattering", "duntley", "--spread", "cone", "--format", "json"])
            .stdout,
    );
    assert_eq!(cone["spread"], "cone");
    assert_eq!(cone["scenario"]["model"]["spread"], "cone");
    assert_eq!(cone["limited_by"], "energy");
    assert_eq!(cone["full_dof"], false);
    assert!(num(&cone, "negative_contrast_until_m") > 0.0, "{cone}");
    let (a, b) = (num(&hemi, "detection_distance_m"), num(&cone, "detection_distance_m"));
    assert!((a - b).abs() > 1e-3, "--spread cone should change DD ({a} m vs {b} m)");
}

/// Req. 3: the table and CSV forms of `detect` work too.
#[test]
fn detect_table_and_csv() {
    let dir = TempDir::new().unwrap();
    let t = run_ok(dir.path(), &["detect"]);
    assert!(t.stdout.contains("detection distance") && t.stdout.contains("contrast"), "{}", t.stdout);
    let c = run_ok(dir.path(), &["detect", "--format", "csv"]);
    assert_eq!(c.stdout.lines().count(), 2, "{}", c.stdout);
    assert!(c.stdout.starts_with("detection_distance_m,detection_distance_al,limited_by"), "{}", c.stdout);
}

/// Req. 1, 3: every example scenario runs `model` and `detect` in every format; the multi-level
/// rig's and the pool rig's clamped F(phi) (docs/model.md §4) is a warning on stderr for tables and
/// in the JSON data.
#[test]
fn every_example_runs_in_every_format() {
    let dir = TempDir::new().unwrap();
    for path in example_scenarios() {
        let p = path.to_str().unwrap();
        for cmd in ["model", "detect"] {
            for format in ["table", "json", "csv"] {
                let r = run_ok(dir.path(), &[cmd, p, "--format", format, "--scattering", "duntley"]);
                assert!(!r.stdout.is_empty());
                if format == "json" {
                    let v = json(&r.stdout);
                    assert_eq!(v["scenario_origin"], p);
                    let clamped = v["warnings"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .any(|w| w.as_str().unwrap().contains("clamped"));
                    // The multi-level rig's flood lamps and the paper's pool rig (0.135 rad, just
                    // under F's zero at 0.1354 rad) are clamped.
                    let expected = p.ends_with("multi-level.toml") || p.ends_with("paper-pool.toml");
                    assert_eq!(clamped, expected, "{cmd} {p}: {}", v["warnings"]);
                } else if format == "table" && p.ends_with("multi-level.toml") {
                    assert!(r.stderr.contains("warning:") && r.stderr.contains("clamped"), "{}", r.stderr);
                }
            }
            // The default, the multiple-scattering model, knows no Duntley factor to clamp.
            let v = json(&run_ok(dir.path(), &[cmd, p, "--format", "json"]).stdout);
            assert_eq!(v["scattering"], "multiple", "{cmd} {p}");
            assert_eq!(v["scenario"]["model"]["scattering"], "multiple", "{cmd} {p}");
            let clamped =
                v["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("clamped"));
            assert!(!clamped, "{cmd} {p}: {}", v["warnings"]);
        }
    }
}

/// `--scattering` and `[model] scattering`: the model each result names, a bad name refused with
/// the key, and `--spread` under `multiple` said to be ignored (docs/multiple-scattering.md §1).
#[test]
fn the_scattering_model_is_chosen_and_named() {
    let dir = TempDir::new().unwrap();
    for (args, expected) in
        [(&["model"][..], "multiple"), (&["model", "--scattering", "duntley"][..], "duntley")]
    {
        let mut a = args.to_vec();
        a.extend(["--format", "json"]);
        let v = json(&run_ok(dir.path(), &a).stdout);
        assert_eq!(v["scattering"], expected);
        assert!(v["contrast"].as_f64().unwrap().is_finite());
    }
    let r = run_ok(dir.path(), &["model", "--spread", "cone"]);
    assert!(r.stderr.contains("--spread applies to the duntley model only"), "{}", r.stderr);
    let bad = dir.path().join("bad.toml");
    let shown = String::from_utf8(run_ok(dir.path(), &["scenario", "show"]).stdout.into_bytes()).unwrap();
    assert!(shown.contains("scattering = \"multiple\""), "{shown}");
    std::fs::write(&bad, shown.replace("scattering = \"multiple\"", "scattering = \"many\"")).unwrap();
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_uwllf")).arg("model").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("model.scattering") && err.contains("many"), "{err}");
}

// --- 4. scenario show / check -----------------------------------------------------------------

/// The scenario files of `scenarios/` (`*.toml` but the `plan-*.toml` plans), sorted.
fn example_scenarios() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(scenarios_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        // plan-*.toml are plans of `experiment simulate --plan`, not scenarios.
        .filter(|p| !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("plan-")))
        .collect();
    v.sort();
    assert!(v.len() >= 3, "the examples of scenarios/: {v:?}");
    v
}

/// Req. 4: for every file in `scenarios/`, `scenario show` prints TOML that passes `scenario
/// check` and shows again as the same body (a round trip).
#[test]
fn scenario_show_round_trips_every_example() {
    let dir = TempDir::new().unwrap();
    for path in example_scenarios() {
        let p = path.to_str().unwrap();
        let first = run_ok(dir.path(), &["scenario", "show", p]).stdout;
        assert!(first.lines().next().unwrap().contains(p), "the first line names the origin:\n{first}");
        let parsed: toml::Table = toml::from_str(&first).unwrap_or_else(|e| panic!("{p}: not TOML: {e}"));
        assert_eq!(parsed["schema_version"].as_integer(), Some(1));
        fs::write(dir.path().join("shown.toml"), &first).unwrap();
        let check = run_ok(dir.path(), &["scenario", "check", "shown.toml"]);
        assert!(check.stdout.contains("valid"), "{}", check.stdout);
        let second = run_ok(dir.path(), &["scenario", "show", "shown.toml"]).stdout;
        assert_eq!(show_body(&first), show_body(&second), "{p}: show → check → show changed the body");
    }
}

/// Req. 4: the embedded default is `scenarios/default.toml`, and its `show` fills in every
/// default (levels, model options, units).
#[test]
fn scenario_show_embedded_default() {
    let dir = TempDir::new().unwrap();
    let embedded = run_ok(dir.path(), &["scenario", "show"]).stdout;
    assert!(embedded.starts_with("# embedded default scenario"), "{embedded}");
    let file = scenarios_dir().join("default.toml");
    let from_file = run_ok(dir.path(), &["scenario", "show", file.to_str().unwrap()]).stdout;
    assert_eq!(show_body(&embedded), show_body(&from_file));
    let t: toml::Table = toml::from_str(&embedded).unwrap();
    assert_eq!(t["levels"]["boundaries_al"].as_array().unwrap().len(), 4);
    assert_eq!(t["model"]["spread"].as_str(), Some("hemisphere"));
    assert!(t["model"]["rel_tol"].as_float().is_some());
    assert_eq!(t["sources"][0]["units"].as_integer(), Some(1));
}

/// `scenarios/paper-pool.toml` is the paper's pool rig (Sections II-C and III, Eq. 10,
/// Table 2): it loads, resolves to what the paper states, and the model runs on it.
#[test]
fn the_paper_pool_scenario_loads_and_resolves() {
    let dir = TempDir::new().unwrap();
    let file = scenarios_dir().join("paper-pool.toml");
    let p = file.to_str().unwrap();
    let check = run_ok(dir.path(), &["scenario", "check", p]).stdout;
    assert!(check.contains("valid") && check.contains("2 source(s)"), "{check}");
    let t: toml::Table = toml::from_str(&run_ok(dir.path(), &["scenario", "show", p]).stdout).unwrap();
    let sources = t["sources"].as_array().unwrap();
    let mut total_cd = 0.0;
    for (s, x) in sources.iter().zip([1.35, -1.35]) {
        // Eq. 10: each array 4 BLLS of 3.28e4 cd at 0.135 rad; S0 = 1.35 m (Table 2).
        assert_eq!(s["divergence_rad"].as_float(), Some(0.135));
        let units = s["units"].as_integer().unwrap() as f64;
        assert_eq!(units, 4.0);
        total_cd += units * s["intensity_cd"].as_float().unwrap();
        let pos: Vec<f64> =
            s["position_m"].as_array().unwrap().iter().map(|v| v.as_float().unwrap()).collect();
        assert_eq!(pos, [x, 0.0, 0.0]);
        // Table 2: l = 5.28 m from each array to the board at r = 5.10 m.
        let aim = s["aim_point_m"].as_array().unwrap()[2].as_float().unwrap();
        assert!((x.hypot(aim) - 5.28).abs() < 0.005, "l = {}", x.hypot(aim));
    }
    // Eq. 10: I_n = 8 × 3.28e4 cd = 2.62e5 cd.
    assert!((total_cd - 2.624e5).abs() < 1.0, "{total_cd}");
    let target = &t["target"];
    assert_eq!((target["width_m"].as_float(), target["height_m"].as_float()), (Some(0.54), Some(0.45)));
    let camera = &t["camera"];
    assert_eq!(camera["tau"].as_float(), Some(0.9));
    assert!((camera["aperture_ratio"].as_float().unwrap() - 1.0 / 1.4).abs() < 1e-12);
    assert_eq!(t["water"]["c_ref_per_m"].as_float(), Some(1.43));
    let model: serde_json::Value =
        serde_json::from_str(&run_ok(dir.path(), &["model", p, "--format", "json"]).stdout).unwrap();
    let c = model["contrast"].as_f64().unwrap();
    assert!(c.is_finite() && c > 0.1, "the design point is detectable: C = {c}");
}

/// Req. 4: `scenario check` prints a one-line summary and exits 0 for a valid file.
#[test]
fn scenario_check_valid_file() {
    let dir = TempDir::new().unwrap();
    let file = scenarios_dir().join("multi-level.toml");
    let r = run_ok(dir.path(), &["scenario", "check", file.to_str().unwrap()]);
    assert_eq!(r.stdout.lines().count(), 1, "{}", r.stdout);
    assert!(r.stdout.contains("valid") && r.stdout.contains("5 source(s)"), "{}", r.stdout);
}

// --- 5. bad scenarios -----------------------------------------------------------------------

/// Req. 5: a negative `c_per_m` names the file, the line, the key, the value and 1/m.
#[test]
fn bad_negative_attenuation() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "c_per_m = 1.3725490196078431", "c_per_m = -1");
    let line = line_of(&text, "c_per_m = -1");
    expect_bad_scenario(dir.path(), "neg-c.toml", &text, Some(line), &["water.c_per_m", "-1", "1/m"]);
}

/// Req. 5: a NaN coefficient (TOML allows `nan`) is refused, naming the key and the unit. The
/// message echoes the value the file gave, so here (only) "NaN" may appear on stderr.
#[test]
fn bad_nan_coefficient() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "k_per_m = 0.5083514887436456", "k_per_m = nan");
    let line = line_of(&text, "k_per_m = nan");
    fs::write(dir.path().join("nan-k.toml"), &text).unwrap();
    for args in [["scenario", "check", "nan-k.toml"], ["model", "nan-k.toml", "--format=json"]] {
        let r = run_raw(dir.path(), &args);
        let place = format!("nan-k.toml:{line}:");
        assert_bad(&r, "k_per_m = nan", &[&place, "water.k_per_m", "1/m"]);
        assert!(r.stderr.to_lowercase().contains("nan"), "the value is named:\n{}", r.stderr);
    }
}

/// Req. 5: a divergence of 0 rad is refused (phi must lie in (0, π)).
#[test]
fn bad_divergence_zero() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "divergence_rad = 0.14", "divergence_rad = 0");
    let line = line_of(&text, "divergence_rad = 0 ");
    expect_bad_scenario(dir.path(), "phi0.toml", &text, Some(line), &["sources[0].divergence_rad", "0 rad"]);
}

/// Req. 5: a divergence of 3.2 rad (≥ π) is refused.
#[test]
fn bad_divergence_beyond_pi() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "divergence_rad = 0.14", "divergence_rad = 3.2");
    let line = line_of(&text, "divergence_rad = 3.2");
    expect_bad_scenario(
        dir.path(),
        "phi-pi.toml",
        &text,
        Some(line),
        &["sources[0].divergence_rad", "3.2", "rad"],
    );
}

/// Req. 5: a divergence of 190 deg is refused, in degrees.
#[test]
fn bad_divergence_in_degrees() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "divergence_rad = 0.14", "divergence_deg = 190");
    let line = line_of(&text, "divergence_deg = 190");
    expect_bad_scenario(
        dir.path(),
        "phi190.toml",
        &text,
        Some(line),
        &["sources[0].divergence_deg", "190", "deg"],
    );
}

/// Req. 5: a source at the target (5.10 m on the axis) while aimed at the target: the aim
/// point is the source itself, and the message says so with the value and unit.
#[test]
fn bad_source_at_the_target_aimed_at_itself() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "position_m = [1.35, 0.0, 0.0]", "position_m = [0, 0, 5.10]");
    let line = line_of(&text, "aim_point_m = [0.0, 0.0, 5.10]");
    expect_bad_scenario(
        dir.path(),
        "at-target.toml",
        &text,
        Some(line),
        &["sources[0].aim_point_m", "(0, 0, 5.1) m", "position_m"],
    );
}

/// Req. 5: a source at the target, aimed along +z: the line of sight (which runs through the
/// target) passes through the source, named by key, line, value and unit.
#[test]
fn bad_source_at_the_target() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "position_m = [1.35, 0.0, 0.0]", "position_m = [0, 0, 5.10]");
    let text = edit(&text, "aim_point_m = [0.0, 0.0, 5.10]", "aim_direction = [0, 0, 1]");
    let line = line_of(&text, "position_m = [0, 0, 5.10]");
    expect_bad_scenario(
        dir.path(),
        "at-target-z.toml",
        &text,
        Some(line),
        &["sources[0].position_m", "(0, 0, 5.1) m", "line of sight", "RDLF lens array"],
    );
}

/// Req. 5: a source on the line of sight between the camera and the target.
#[test]
fn bad_source_on_the_line_of_sight() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "position_m = [1.35, 0.0, 0.0]", "position_m = [0, 0, 2]");
    let line = line_of(&text, "position_m = [0, 0, 2]");
    expect_bad_scenario(
        dir.path(),
        "on-los.toml",
        &text,
        Some(line),
        &["sources[0].position_m", "(0, 0, 2) m", "line of sight"],
    );
}

/// Req. 5: a source at the camera (the origin) is on the line of sight.
#[test]
fn bad_source_at_the_camera() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "position_m = [1.35, 0.0, 0.0]", "position_m = [0, 0, 0]");
    let line = line_of(&text, "position_m = [0, 0, 0]");
    expect_bad_scenario(
        dir.path(),
        "at-camera.toml",
        &text,
        Some(line),
        &["sources[0].position_m", "(0, 0, 0) m", "line of sight"],
    );
}

/// Req. 5 (what the program says): a lamp 1 m behind the camera, aimed at the target, is
/// *not* on the line of sight (the ray s >= 0 from the camera), so the scenario is valid and
/// gives finite numbers.
#[test]
fn source_behind_the_camera_is_valid() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "position_m = [1.35, 0.0, 0.0]", "position_m = [0, 0, -1]");
    fs::write(dir.path().join("behind.toml"), text).unwrap();
    run_ok(dir.path(), &["scenario", "check", "behind.toml"]);
    let v = json(&run_ok(dir.path(), &["model", "behind.toml", "--format", "json"]).stdout);
    assert!(num(&v, "contrast").is_finite() && num(&v, "e_rsum_lx") > 0.0, "{v}");
    run_ok(dir.path(), &["detect", "behind.toml", "--format", "json"]);
}

/// Req. 5: a reflectance of 1.5 is refused (it must lie in [0, 1]).
#[test]
fn bad_reflectance() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "reflectance = 0.6", "reflectance = 1.5");
    let line = line_of(&text, "reflectance = 1.5");
    expect_bad_scenario(dir.path(), "rho.toml", &text, Some(line), &["target.reflectance", "1.5", "[0, 1]"]);
}

/// Req. 5: an unknown key is refused, naming the key and its line.
#[test]
fn bad_unknown_key() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "[water]\n", "[water]\ncolour = 3\n");
    let line = line_of(&text, "colour = 3");
    expect_bad_scenario(dir.path(), "colour.toml", &text, Some(line), &["colour", "unknown field"]);
}

/// Writes `table` (a fixture, or nothing) as `dir/bad.tsv` and a default scenario using it as
/// its phase table; returns the scenario's text.
fn with_phase_table(dir: &Path, table: Option<&str>) -> String {
    if let Some(name) = table {
        fs::copy(fixture(name), dir.join("bad.tsv")).unwrap();
    }
    edit(
        &default_toml(),
        r#"phase = { kind = "petzold", water = "turbid-harbor" }"#,
        r#"phase = { kind = "table", file = "bad.tsv" }"#,
    )
}

/// Req. 5: a phase table whose angles do not increase: the scenario's key and line, the table
/// file, its line and the angles.
#[test]
fn bad_phase_table_not_increasing() {
    let dir = TempDir::new().unwrap();
    let text = with_phase_table(dir.path(), Some("phase-not-increasing.tsv"));
    let line = line_of(&text, "bad.tsv");
    expect_bad_scenario(
        dir.path(),
        "table.toml",
        &text,
        Some(line),
        &["water.phase.file", "bad.tsv", "line 5", "5 deg", "10 deg"],
    );
}

/// Req. 5: a phase table with a non-positive value: the table file, its line, the value and
/// 1/sr.
#[test]
fn bad_phase_table_non_positive() {
    let dir = TempDir::new().unwrap();
    let text = with_phase_table(dir.path(), Some("phase-non-positive.tsv"));
    let line = line_of(&text, "bad.tsv");
    expect_bad_scenario(
        dir.path(),
        "table.toml",
        &text,
        Some(line),
        &["water.phase.file", "bad.tsv", "line 5", "90 deg", "0 1/sr"],
    );
}

/// Req. 5: a phase table file that does not exist.
#[test]
fn bad_phase_table_missing() {
    let dir = TempDir::new().unwrap();
    let text = with_phase_table(dir.path(), None);
    let line = line_of(&text, "bad.tsv");
    expect_bad_scenario(
        dir.path(),
        "table.toml",
        &text,
        Some(line),
        &["water.phase.file", "bad.tsv", "cannot read"],
    );
}

/// Req. 5 (the valid counterpart): a good phase table is read relative to the scenario file,
/// not to the working directory.
#[test]
fn phase_table_is_relative_to_the_scenario() {
    let dir = TempDir::new().unwrap();
    let sub = dir.path().join("sub");
    fs::create_dir(&sub).unwrap();
    let text = with_phase_table(&sub, Some("phase-valid.tsv"));
    fs::write(sub.join("table.toml"), text).unwrap();
    run_ok(dir.path(), &["scenario", "check", "sub/table.toml"]);
    let v = json(&run_ok(dir.path(), &["model", "sub/table.toml", "--format", "json"]).stdout);
    assert_eq!(v["scenario"]["water"]["phase"]["kind"], "table");
    assert!(num(&v, "contrast").is_finite());
}

/// Req. 5: an unsupported `schema_version`.
#[test]
fn bad_schema_version() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "schema_version = 1", "schema_version = 2");
    let line = line_of(&text, "schema_version = 2");
    expect_bad_scenario(dir.path(), "schema2.toml", &text, Some(line), &["schema_version", "2"]);
}

/// Req. 5: `c_per_m` and `visibility_m` together are refused (one quantity, two units).
#[test]
fn bad_attenuation_and_visibility() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "[water]\n", "[water]\nvisibility_m = 2.85\n");
    let line = line_of(&text, "[water]");
    expect_bad_scenario(dir.path(), "both.toml", &text, Some(line), &["water", "c_per_m", "visibility_m"]);
}

/// Req. 5: invalid TOML syntax names the file and the line.
#[test]
fn bad_toml_syntax() {
    let dir = TempDir::new().unwrap();
    let text = edit(&default_toml(), "[water]\n", "[water\n");
    let line = line_of(&text, "[water");
    expect_bad_scenario(dir.path(), "syntax.toml", &text, Some(line), &[]);
}

/// Req. 5: a scenario path that does not exist.
#[test]
fn bad_missing_scenario_file() {
    let dir = TempDir::new().unwrap();
    for args in [
        vec!["scenario", "check", "no-such.toml"],
        vec!["scenario", "show", "no-such.toml"],
        vec!["model", "no-such.toml"],
        vec!["detect", "no-such.toml", "--format", "json"],
    ] {
        let r = run(dir.path(), &args);
        assert_bad(&r, &format!("uwllf {args:?}"), &["no-such.toml", "cannot read"]);
    }
}

// --- 5. bad flags ---------------------------------------------------------------------------

/// Req. 5: `--range-m -1` is an invalid value of `--range-m` (not an unknown option).
#[test]
fn bad_flag_negative_range() {
    expect_bad_flags(&["model", "--range-m", "-1"], &["--range-m", "-1", "metres"]);
    expect_bad_flags(&["model", "--range-m", "0"], &["--range-m", "`0`", "metres"]);
    expect_bad_flags(&["model", "--range-al", "-3"], &["--range-al", "-3", "AL"]);
}

/// Req. 5: `--range-m nan` (and inf) are refused, echoing what was typed.
#[test]
fn bad_flag_nan_range() {
    expect_bad_flags(&["model", "--range-m", "nan"], &["--range-m", "nan", "metres"]);
    expect_bad_flags(&["model", "--range-m", "inf"], &["--range-m", "inf", "metres"]);
    expect_bad_flags(&["model", "--range-m", "five"], &["--range-m", "five", "metres"]);
}

/// Req. 5: `--point` needs three finite coordinates.
#[test]
fn bad_flag_point() {
    expect_bad_flags(&["model", "--point", "1,2"], &["--point", "1,2", "metres"]);
    expect_bad_flags(&["model", "--point", "1,2,nan"], &["--point", "nan", "metres"]);
    expect_bad_flags(&["model", "--point", "0,0,0"], &["point_m", "(0, 0, 0)"]);
    // A point whose line of sight runs through the source (at 1.35, 0, 0).
    expect_bad_flags(&["model", "--point", "1.35,0,0"], &["line of sight", "RDLF lens array"]);
}

/// Req. 5: a curve must run forward with a positive step.
#[test]
fn bad_flag_curve() {
    expect_bad_flags(
        &["model", "--from-m", "1", "--to-m", "0.5", "--step-m", "0.1"],
        &["--to-m", "0.5", "m"],
    );
    expect_bad_flags(
        &["model", "--from-m", "1", "--to-m", "2", "--step-m", "0"],
        &["--step-m", "`0`", "metres"],
    );
    expect_bad_flags(&["model", "--from-m", "1", "--to-m", "2", "--step-m", "-0.1"], &["--step-m", "-0.1"]);
    expect_bad_flags(&["model", "--from-m", "0.2", "--to-m", "1e9", "--step-m", "1e-4"], &["points"]);
    expect_bad_flags(&["model", "--from-m", "1"], &["--to-m"]);
}

/// Req. 5: clap's own usage errors exit 2 too.
#[test]
fn bad_flag_usage() {
    expect_bad_flags(&["model", "--format", "xml"], &["--format", "xml"]);
    expect_bad_flags(&["model", "--range-m", "3", "--point", "0,0,3"], &["--point"]);
    expect_bad_flags(&["detect", "--spread", "sphere"], &["--spread", "sphere"]);
    expect_bad_flags(&["no-such-command"], &["no-such-command"]);
}

// --- 6. output files and pipes --------------------------------------------------------------

/// Req. 6: `--output FILE` writes exactly the bytes stdout would carry, prints nothing, and
/// leaves no temporary file beside it; it replaces an existing file.
#[test]
fn output_file_has_the_stdout_bytes() {
    let cases: [&[&str]; 5] = [
        &["model"],
        &["model", "--format", "json"],
        &["model", "--from-m", "0.2", "--to-m", "6", "--step-m", "0.1", "--format", "csv"],
        &["detect", "--format", "json"],
        &["detect", "--format", "csv"],
    ];
    for args in cases {
        let dir = TempDir::new().unwrap();
        let direct = run_ok(dir.path(), args);
        fs::write(dir.path().join("result.out"), "old contents").unwrap();
        let mut with = args.to_vec();
        // Someone's file: replaced only with --force (tests/safety.rs has the refusal).
        with.extend(["--output", "result.out", "--force"]);
        let r = run_ok(dir.path(), &with);
        assert!(r.stdout.is_empty(), "{with:?}: stdout should be empty, got:\n{}", r.stdout);
        let written = fs::read(dir.path().join("result.out")).unwrap();
        assert_eq!(written, direct.stdout.as_bytes(), "{with:?}: the file differs from stdout");
        assert_eq!(file_names(dir.path()), ["result.out"], "{with:?}: files left beside the output");
    }
}

/// Req. 6: `-o` into a directory that does not exist fails with exit 2 and creates nothing.
#[test]
fn output_into_a_missing_directory() {
    let dir = TempDir::new().unwrap();
    let r = run(dir.path(), &["model", "-o", "missing/result.json", "--format", "json"]);
    assert_bad(&r, "output into missing/", &["missing"]);
    assert!(file_names(dir.path()).is_empty());
}

/// Req. 6: a reader that closes the pipe early (`| head -1`) is not an error: exit 0, no panic.
#[test]
fn broken_pipe_exits_zero() {
    let dir = TempDir::new().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_uwllf"))
        .args(["model", "--from-m", "0.2", "--to-m", "10", "--step-m", "0.001"])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("uwllf starts");
    let mut first = String::new();
    {
        let mut reader = BufReader::new(child.stdout.take().unwrap());
        reader.read_line(&mut first).unwrap();
        // Dropping the reader closes the pipe with most of the ~1 MB table unread.
    }
    assert!(first.contains("range_m"), "the header comes first: {first}");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "a closed pipe should exit 0; stderr:\n{stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("error"), "stderr:\n{stderr}");
}

// --- 7. visibility --------------------------------------------------------------------------

/// Req. 7: a water given by its Secchi visibility resolves to c = 3.912 / visibility_m
/// (docs/model.md §1): `scenario show` says so, `check` reports it, and the model equals the same water
/// given by c.
#[test]
fn visibility_resolves_to_attenuation() {
    let dir = TempDir::new().unwrap();
    let c = 3.912 / 2.85;
    let vis = edit(&default_toml(), "c_per_m = 1.3725490196078431", "visibility_m = 2.85");
    fs::write(dir.path().join("vis.toml"), &vis).unwrap();
    let shown = run_ok(dir.path(), &["scenario", "show", "vis.toml"]).stdout;
    let line = shown.lines().find(|l| l.starts_with("visibility_m")).expect("visibility_m is kept");
    let (value, comment) = line.split_once('#').expect("a comment with the resolved c");
    assert_eq!(value.trim(), "visibility_m = 2.85");
    let resolved: f64 = comment
        .split_whitespace()
        .find_map(|w| w.parse().ok().filter(|x: &f64| *x != 3.912))
        .unwrap_or_else(|| panic!("no resolved c in `{line}`"));
    assert_rel(resolved, c, 1e-15, "c in `scenario show`");
    assert!(comment.contains("1/m"), "{line}");
    let t: toml::Table = toml::from_str(&shown).unwrap();
    assert!(t["water"].get("c_per_m").is_none(), "the shown file stays valid: c or visibility, not both");

    // Round trip, and `check` reports c.
    fs::write(dir.path().join("shown.toml"), &shown).unwrap();
    let check = run_ok(dir.path(), &["scenario", "check", "shown.toml"]);
    assert!(check.stdout.contains("c = 1.37263 /m"), "{}", check.stdout);
    let again = run_ok(dir.path(), &["scenario", "show", "shown.toml"]).stdout;
    assert_eq!(show_body(&shown), show_body(&again));

    // The model sees the same water as c_per_m = 3.912 / 2.85.
    let by_c = edit(&default_toml(), "c_per_m = 1.3725490196078431", &format!("c_per_m = {c:?}"));
    fs::write(dir.path().join("by-c.toml"), by_c).unwrap();
    let a = json(&run_ok(dir.path(), &["model", "vis.toml", "--format", "json"]).stdout);
    let b = json(&run_ok(dir.path(), &["model", "by-c.toml", "--format", "json"]).stdout);
    assert_eq!(num(&a, "contrast"), num(&b, "contrast"));
    assert_eq!(num(&a, "e_rsum_lx"), num(&b, "e_rsum_lx"));
}

#[test]
fn completions_and_manpage_are_generated() {
    let dir = TempDir::new().unwrap();
    for shell in ["bash", "zsh", "fish"] {
        let r = run_ok(dir.path(), &["completions", shell]);
        assert!(r.stdout.contains("uwllf"), "{shell} completions should name uwllf:\n{}", r.stdout);
        assert!(r.stdout.contains("experiment"), "{shell} completions should know the subcommands");
    }
    let bad = run(dir.path(), &["completions", "no-such-shell"]);
    assert_eq!(bad.code, Some(2), "an unknown shell is a usage error");
    let man = run_ok(dir.path(), &["manpage"]).stdout;
    assert!(man.contains(".TH"), "the manual page is roff with a .TH header:\n{man}");
    assert!(man.contains("design"), "the manual page lists the subcommands");
}

#[test]
fn the_example_plan_file_runs() {
    // docs/scenario.md, "Plan files": scenarios/plan-example.toml is 6 × 2 × 2 = 24 images.
    let dir = TempDir::new().unwrap();
    let plan = scenarios_dir().join("plan-example.toml");
    let plan = plan.to_str().expect("a UTF-8 path");
    let r = run_ok(
        dir.path(),
        &["experiment", "simulate", "--plan", plan, "-o", "run", "--resolution", "8x6", "-q"],
    );
    assert!(r.stdout.contains("24 images"), "{}", r.stdout);
    let manifest = fs::read_to_string(dir.path().join("run/manifest.csv")).unwrap();
    assert_eq!(manifest.lines().count(), 25, "a header and 24 rows:\n{manifest}");
}

#[test]
fn the_model_in_the_pool_adds_its_walls_light_and_names_the_pool() {
    let dir = TempDir::new().unwrap();
    let open = json(&run_ok(dir.path(), &["model", "--format", "json", "-q"]).stdout);
    let pool = json(&run_ok(dir.path(), &["model", "--format", "json", "-q", "--pool"]).stdout);
    assert!(open.get("pool").is_none(), "open water names no pool: {open}");
    assert_eq!(num(&pool["pool"], "reflectance"), 0.3);
    assert_eq!(num(&pool["pool"], "far_wall_m"), 7.5);
    // The walls send light back: more background, more light on the board.
    let more = |key: &str| num(&pool, key) / num(&open, key);
    assert!(more("background_luminance_cd_m2") > 1.02, "{}", more("background_luminance_cd_m2"));
    assert!(more("e_rsum_lx") > 1.0, "{}", more("e_rsum_lx"));
    let detect = run_ok(dir.path(), &["detect", "--format", "json", "-q", "--pool"]);
    assert!(num(&json(&detect.stdout), "detection_distance_m") < 7.5, "the scan ends at the far wall");
    expect_bad_flags(
        &["model", "--pool", "--pool-reflectance", "1.5"],
        &["--pool-reflectance", "[0, 1]", "1.5"],
    );
    expect_bad_flags(&["detect", "--pool", "--camera-from-wall-m", "9"], &["--camera-from-wall-m", "9 m"]);
}
