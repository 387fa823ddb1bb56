//! `uwllf design` and `uwllf field` end to end: the paper's case exactly (Eq. 10), the report
//! self-contained, an infeasible design as a result (exit 1), bad input (exit 2), and output
//! directories that appear whole.

use std::fs;
use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;
use tempfile::TempDir;

fn uwllf(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::cargo_bin("uwllf").unwrap().current_dir(dir).args(args).output().unwrap()
}

fn json(out: &std::process::Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!("{e}: {} {}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
    })
}

/// The paper's point verified and split over its BLLS units, 4 to an array (Eq. 8–10).
const PAPER_ARGS: &[&str] = &[
    "design",
    "--scattering",
    "duntley",
    "--phi-rad",
    "0.14",
    "--intensity-cd",
    "2.24e5",
    "--unit-intensity-cd",
    "3.28e4",
    "--unit-divergence-rad",
    "0.135",
    "--units-per-array",
    "4",
    "--no-field",
    "--format",
    "json",
];

/// The check: the paper's point verified and split over its BLLS units (Eq. 8–10).
#[test]
fn paper_case_comes_out_exactly() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(dir.path(), PAPER_ARGS);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j = json(&out);
    // Paper Eq. (10): ⌈2.24e5 / 3.28e4⌉ = 7 → 2 arrays of 4 = 8 units, I_n = 2.624e5 cd.
    assert_eq!(j["units"], 8);
    assert_eq!(j["arrays"], 2);
    assert!((j["i_n_cd"].as_f64().unwrap() - 2.624e5).abs() < 1e-6);
    assert_eq!(j["feasible"], true);
    assert_eq!(j["phi_a_rad"], 0.14);
    assert_eq!(j["i_a_cd"], 2.24e5);
    for key in [
        "detection_distance_m",
        "detection_distance_al",
        "limited_by",
        "energy_margin",
        "contrast_margin",
        "warnings",
    ] {
        assert!(j.get(key).is_some(), "missing {key}");
    }
    // The same numbers as `uwllf detect` on the default (the paper's point is the default rig).
    assert!((j["detection_distance_al"].as_f64().unwrap() - 7.5595).abs() < 1e-3);
    assert_eq!(j["limited_by"], "contrast");
    // Margins: E_Rsum / E_th = 0.19895 / 0.005, |C| / C_th = 0.139579 / 0.1.
    assert!((j["energy_margin"].as_f64().unwrap() - 39.7895).abs() < 1e-3);
    assert!((j["contrast_margin"].as_f64().unwrap() - 1.39579).abs() < 1e-4);
    // How far the build exceeds the need: 2.624e5 / 2.24e5 = 1.171 43; 7 units are the least,
    // and 2 equal arrays of at most 4 hold them as 2 × 4 again.
    assert!((j["i_n_over_i_a"].as_f64().unwrap() - 2.624e5 / 2.24e5).abs() < 1e-12);
    let fit = &j["smallest_source"];
    assert_eq!(
        (fit["units"].as_u64(), fit["arrays"].as_u64(), fit["units_per_array"].as_u64()),
        (Some(8), Some(2), Some(4))
    );
    assert_eq!(fit["detection_distance_m"], j["built_source_detection_distance_m"]);

    // 1.6e5 cd needs ⌈4.88⌉ = 5 units: arrays of 4 give 8 (×1.64), the fit 2 arrays of 3 = 6
    // units, I_n = 1.968e5 cd (×1.23), detected no farther than the larger build.
    let args: Vec<&str> = PAPER_ARGS.iter().map(|a| if *a == "2.24e5" { "1.6e5" } else { a }).collect();
    let j = json(&uwllf(dir.path(), &args));
    assert!((j["i_n_over_i_a"].as_f64().unwrap() - 8.0 * 3.28e4 / 1.6e5).abs() < 1e-12);
    let fit = &j["smallest_source"];
    assert_eq!(
        (fit["units"].as_u64(), fit["arrays"].as_u64(), fit["units_per_array"].as_u64()),
        (Some(6), Some(2), Some(3))
    );
    assert!((fit["i_n_over_i_a"].as_f64().unwrap() - 1.23).abs() < 1e-12);
    assert!(
        fit["detection_distance_m"].as_f64().unwrap()
            <= j["built_source_detection_distance_m"].as_f64().unwrap()
    );
}

/// `uwllf design` with no arguments: the whole method on the embedded default, a report whose
/// HTML is well-formed and self-contained, and every promised file.
#[test]
fn default_design_writes_a_self_contained_report() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(dir.path(), &["design", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j = json(&out);
    assert_eq!(j["mode"], "chosen");
    assert_eq!(j["policy"], "min-flux");
    // min-flux meets the energy threshold exactly at the design range, so DD is the range.
    assert!((j["energy_margin"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!(j["contrast_margin"].as_f64().unwrap() >= 1.0);
    assert_eq!(j["paper_point"]["feasible"], true);
    let run = dir.path().join("uwllf-out/design");
    for f in [
        "report.html",
        "summary.json",
        "sweep.csv",
        "range.csv",
        "scenario.toml",
        "plots/fig4a-energy.svg",
        "plots/fig4a-energy.png",
        "plots/fig4b-contrast.svg",
        "plots/feasible-region.png",
        "plots/range-energy.svg",
        "plots/range-contrast.png",
        "plots/dd-vs-divergence.svg",
        "plots/field-energy.png",
        "plots/field-contrast.svg",
        "plots/layered-field.png",
        "plots/layered-field.svg",
    ] {
        assert!(run.join(f).is_file(), "missing {f}");
    }
    let html = fs::read_to_string(run.join("report.html")).unwrap();
    uwllf_report::check_self_contained(&html).unwrap();
    // The report numbers its own figures and points to the paper's in the captions.
    assert!(
        html.contains("<strong>Figure 1.</strong>")
            && html.contains("cf. paper Fig. 4(a)")
            && html.contains("<svg")
    );
    assert!(!html.contains("Figure 4(a)"), "the paper's numbering in a title would clash with the report's");
    // The sweep: a header and 256 × 256 rows.
    let sweep = fs::read_to_string(run.join("sweep.csv")).unwrap();
    assert_eq!(sweep.lines().count(), 1 + 256 * 256);
    // The resolved scenario is valid.
    let check = uwllf(dir.path(), &["scenario", "check", run.join("scenario.toml").to_str().unwrap()]);
    assert_eq!(check.status.code(), Some(0), "{}", String::from_utf8_lossy(&check.stderr));
    // Nothing but the run is left beside it (no lock, no partial directory).
    let names: Vec<_> =
        fs::read_dir(dir.path().join("uwllf-out")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("design")]);
}

/// Infeasible bounds are a result: exit 1 and a report that says which threshold failed and by
/// how much.
#[test]
fn infeasible_bounds_exit_1_with_the_reason() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(
        dir.path(),
        &[
            "design",
            "--intensity-max-cd",
            "2e3",
            "--phi-max-rad",
            "0.1",
            "--no-field",
            "-o",
            "run",
            "--format",
            "json",
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let j = json(&out);
    assert_eq!(j["feasible"], false);
    let why = j["infeasible_because"][0].as_str().unwrap();
    assert!(why.starts_with("energy:") && why.contains("% below E_th = 0.005 lx"), "{why}");
    let html = fs::read_to_string(dir.path().join("run/report.html")).unwrap();
    assert!(html.contains("Infeasible") && html.contains("below E_th"));
    uwllf_report::check_self_contained(&html).unwrap();
}

/// A verified point that fails says so and by how much (contrast here: a wide beam).
#[test]
fn verified_point_reports_its_margins() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(
        dir.path(),
        &["design", "--phi-rad", "0.3", "--intensity-cd", "1e5", "--no-field", "--format", "json"],
    );
    let j = json(&out);
    let c = j["contrast_margin"].as_f64().unwrap();
    assert_eq!(out.status.code(), Some(if c >= 1.0 { 0 } else { 1 }));
    assert_eq!(j["mode"], "verified");
    assert!((j["energy_margin"].as_f64().unwrap() - j["e_rsum_lx"].as_f64().unwrap() / 0.005).abs() < 1e-9);
}

/// Bad flags and values: exit 2, a message naming the flag, the value and the unit.
#[test]
fn bad_design_input_exits_2() {
    let dir = TempDir::new().unwrap();
    for (args, needle) in [
        (
            vec!["design", "--phi-rad", "4", "--intensity-cd", "1e5"],
            "--phi-rad must lie in (0, π), got 4 rad",
        ),
        (
            vec!["design", "--phi-rad", "0.1", "--intensity-cd", "-5"],
            "--intensity-cd must be positive and finite, got -5 cd",
        ),
        (
            vec!["design", "--phi-min-rad", "0.5", "--phi-max-rad", "0.2"],
            "phi: 0.5 rad to 0.2 rad is not an increasing interval",
        ),
        (
            vec!["design", "--intensity-steps", "1"],
            "intensity_steps must have between 2 and 4096 points, got 1",
        ),
        (vec!["design", "--budget-cd", "1e5"], "--budget-cd applies to --policy max-range only"),
        (
            vec!["design", "--coverage-width-m", "-1"],
            "--coverage-width-m must be non-negative and finite, got -1 m",
        ),
        (vec!["design", "--units-per-array", "0"], "--units-per-array must be at least 1, got 0"),
        (
            vec!["design", "--energy-margin", "0"],
            "--energy-margin must be a factor in (0, 1e6] on E_th, got 0 × E_th",
        ),
        (
            vec!["design", "--energy-margin=-2"],
            "--energy-margin must be a factor in (0, 1e6] on E_th, got -2 × E_th",
        ),
        (
            vec!["design", "--contrast-margin", "NaN"],
            "--contrast-margin must be a factor in (0, 1e6] on C_th, got NaN × C_th",
        ),
        (
            vec!["design", "--contrast-margin", "inf"],
            "--contrast-margin must be a factor in (0, 1e6] on C_th, got inf × C_th",
        ),
        (vec!["field", "--resolution", "1x512"], "field columns: 1 point is fewer"),
        (vec!["field", "--z-m", "5,1"], "field z: 5 m to 1 m is not an increasing interval"),
    ] {
        let out = uwllf(dir.path(), &args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty());
    }
    // Nothing was left behind by the refused runs.
    assert!(
        !dir.path().join("uwllf-out").exists()
            || fs::read_dir(dir.path().join("uwllf-out")).unwrap().count() == 0
    );
}

/// A scenario's `[design]` section is read and checked like every other.
#[test]
fn design_section_errors_name_the_key() {
    let dir = TempDir::new().unwrap();
    let text = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/default.toml"))
        .unwrap();
    let bad = text.replace("policy = \"min-flux\"", "policy = \"cheapest\"");
    fs::write(dir.path().join("bad.toml"), bad).unwrap();
    let out = uwllf(dir.path(), &["design", "bad.toml"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr.contains("bad.toml:") && stderr.contains("design.policy") && stderr.contains("cheapest"),
        "{stderr}"
    );
}

/// Margins: the choice meets `X · E_th` and `Y · C_th`, and the summary says what it achieved
/// against what was required; a scenario's `[design]` gives the same as the flags, and a bad
/// margin there names its key.
#[test]
fn margins_are_met_and_reported() {
    let dir = TempDir::new().unwrap();
    let small = ["--scattering", "duntley", "--no-field", "--phi-steps", "32", "--intensity-steps", "32"];
    let run = |extra: &[&str], out: &str| {
        let mut args = vec!["design", "-q", "--format", "json", "-o", out];
        args.extend(small);
        args.extend(extra);
        let o = uwllf(dir.path(), &args);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        json(&o)
    };
    let j = run(&["--energy-margin", "2", "--contrast-margin", "1.005"], "flags");
    // min-flux sits on the energy requirement: E_Rsum = 2 × 0.005 lx.
    assert!((j["energy_margin"].as_f64().unwrap() - 2.0).abs() < 1e-9, "{}", j["energy_margin"]);
    assert!((j["e_rsum_lx"].as_f64().unwrap() - 0.01).abs() < 1e-11);
    assert!(j["contrast_margin"].as_f64().unwrap() >= 1.005);
    assert_eq!(
        (j["energy_margin_required"].as_f64(), j["contrast_margin_required"].as_f64()),
        (Some(2.0), Some(1.005))
    );
    let summary = fs::read_to_string(dir.path().join("flags/summary.json")).unwrap();
    assert!(summary.contains("\"energy_margin_required\": 2.0"));
    let html = fs::read_to_string(dir.path().join("flags/report.html")).unwrap();
    assert!(html.contains("required ×2"), "the report prints the margins");

    let text = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/default.toml"))
        .unwrap()
        .replace("units_per_array = 4", "units_per_array = 4\nenergy_margin = 2\ncontrast_margin = 1.005");
    fs::write(dir.path().join("m.toml"), &text).unwrap();
    let from_file = run(&["m.toml"], "file");
    for key in ["phi_a_rad", "i_a_cd", "energy_margin", "contrast_margin", "energy_margin_required"] {
        assert_eq!(from_file[key], j[key], "{key}");
    }
    fs::write(dir.path().join("bad.toml"), text.replace("energy_margin = 2", "energy_margin = -0.5"))
        .unwrap();
    let out = uwllf(dir.path(), &["design", "bad.toml"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr.contains("bad.toml:")
            && stderr.contains("design.energy_margin: must be a factor in (0, 1e6] on E_th, got -0.5 × E_th"),
        "{stderr}"
    );
}

/// The design's edges: a choice on a sweep bound, one step from a failing point, and (under
/// Duntley's model) a divergence near `F(φ) = 0` are warned about in the JSON, the table and
/// the report.
#[test]
fn edges_of_the_design_are_warned_about() {
    let dir = TempDir::new().unwrap();
    let run_with = |model: &str, steps: [&str; 2], extra: &[&str], out: &str| {
        let mut args = vec!["design", "-q", "--scattering", model, "--no-field", "-o", out];
        args.extend(["--phi-steps", steps[0], "--intensity-steps", steps[1]]);
        args.extend(extra);
        uwllf(dir.path(), &args)
    };
    let run = |extra: &[&str], out: &str| run_with("duntley", ["48", "32"], extra, out);
    let o = run(&["--format", "json"], "plain");
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j = json(&o);
    let edges: Vec<&str> = j["edges"].as_array().unwrap().iter().map(|e| e.as_str().unwrap()).collect();
    // min-flux sits on E_th exactly: one intensity step lower fails energy.
    assert!(
        edges.iter().any(|e| e.starts_with("one step lower in I") && e.contains("fails energy")),
        "{edges:?}"
    );
    // The paper's lens unit, 0.135 rad, is 0.3 % from F(φ) = 0 at 0.1354 rad.
    assert!(
        edges.iter().any(|e| e.contains("the unit's φ' = 0.1350 rad is within 5 % of 0.1354 rad")),
        "{edges:?}"
    );
    for e in &edges {
        assert!(j["warnings"].as_array().unwrap().iter().any(|w| w == e), "{e} is a warning too");
    }
    let html = fs::read_to_string(dir.path().join("plain/report.html")).unwrap();
    assert!(html.contains("crosses 0 (docs/model.md §4)"));
    // Not under the multiple-scattering model, which has no F(φ).
    let o = run_with("multiple", ["6", "4"], &["--format", "json"], "multiple");
    assert!(!json(&o)["edges"].to_string().contains("crosses 0"));

    // A floor above the need: I_A is the sweep's least intensity (a table row here).
    let o = run(&["--intensity-min-cd", "5e3"], "floor");
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.lines().any(|l| l.starts_with("caution")
            && l.contains("I_A = 5000 cd lies on the sweep's bound intensity_min_cd")),
        "{table}"
    );
    // A ceiling below the contrast-limited widest beam: φ_A is the sweep's largest divergence.
    let o = run(&["--phi-max-rad", "0.16", "--format", "json"], "ceiling");
    let j = json(&o);
    assert!(
        j["edges"].to_string().contains("φ_A = 0.16 rad lies on the sweep's bound phi_max_rad"),
        "{}",
        j["edges"]
    );
}

/// `uwllf field`: the CSV has one row a point with each point's level and per-level energy,
/// and the maps are drawn.
#[test]
fn field_map_of_the_multi_level_rig() {
    let dir = TempDir::new().unwrap();
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multi-level.toml");
    let out = uwllf(
        dir.path(),
        &["field", scenario.to_str().unwrap(), "--resolution", "40x30", "--format", "json", "-o", "f"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j = json(&out);
    assert_eq!(j["points"], 1200);
    let csv = fs::read_to_string(dir.path().join("f/field.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("x_m,y_m,z_m,range_m,range_al,layer,dominant_level,e_tsum_lx,e_lilf_lx"));
    assert_eq!(lines.count(), 1200);
    // Each level serves its own range: the LILF lamp dominates near the camera, the PPLF
    // source somewhere beyond 7 AL.
    let rows: Vec<Vec<String>> =
        csv.lines().skip(1).map(|l| l.split(',').map(String::from).collect()).collect();
    assert!(rows.iter().any(|r| r[6] == "LILF" && r[4].parse::<f64>().unwrap() < 3.5));
    assert!(rows.iter().any(|r| r[6] == "PPLF" && r[4].parse::<f64>().unwrap() > 7.0));
    for f in ["plots/field-energy.svg", "plots/field-contrast.png", "plots/layered-field.svg", "report.html"]
    {
        assert!(dir.path().join("f").join(f).is_file(), "missing {f}");
    }
    uwllf_report::check_self_contained(&fs::read_to_string(dir.path().join("f/report.html")).unwrap())
        .unwrap();
}

/// `--y-planes` makes a 3-D grid: every plane in the CSV.
#[test]
fn field_on_a_3d_grid() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(
        dir.path(),
        &["field", "--y-planes=-0.5,0.5,3", "--resolution", "12x10", "-o", "g", "--format", "json"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(json(&out)["points"], 360);
    let csv = fs::read_to_string(dir.path().join("g/field.csv")).unwrap();
    for y in ["-0.5", "0", "0.5"] {
        assert_eq!(csv.lines().skip(1).filter(|l| l.split(',').nth(1) == Some(y)).count(), 120, "plane {y}");
    }
}

/// The texts of an SVG's `<text>` elements.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t[t.find('>')? + 1..t.find("</text>")?].trim().to_string()))
        .collect()
}

/// The report leads with the layered field of the rig (paper Fig. 1): the single-level default
/// drawn in the standard multi-level rig, its five levels named on the map, its boundaries
/// labelled; and the sweep map says why each failing cell fails.
#[test]
fn the_report_draws_the_layered_field_and_names_why_cells_fail() {
    let dir = TempDir::new().unwrap();
    // A contrast margin above what the cheapest designs reach: cells fail energy, contrast or both.
    let args = [
        "design",
        "-q",
        "--phi-steps",
        "24",
        "--intensity-steps",
        "16",
        "--contrast-margin",
        "13",
        "-o",
        "d",
    ];
    let out = uwllf(dir.path(), &args);
    assert!(matches!(out.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&out.stderr));
    let run = dir.path().join("d");
    let layered = fs::read_to_string(run.join("plots/layered-field.svg")).unwrap();
    let texts = svg_texts(&layered);
    for level in ["LILF", "HCLF", "RDLF", "PPLF", "BLF"] {
        assert!(texts.iter().any(|t| t == level), "the level {level} is not named on the map: {texts:?}");
    }
    for boundary in ["3.5 AL", "5.25 AL", "7 AL", "10 AL"] {
        assert!(texts.iter().any(|t| t == boundary), "the boundary {boundary} is not labelled: {texts:?}");
    }
    let html = fs::read_to_string(run.join("report.html")).unwrap();
    let first = html.find("<figure").unwrap();
    assert!(html[first..].starts_with("<figure id=\"figure-1\""));
    let caption = &html[html[first..].find("<figcaption>").unwrap() + first..];
    assert!(
        caption.contains("cf. paper Fig. 1") && caption.contains("multi-level rig"),
        "{}",
        &caption[..400]
    );

    let sweep = fs::read_to_string(run.join("plots/feasible-region.svg")).unwrap();
    let texts = svg_texts(&sweep);
    for cause in ["fails energy", "fails contrast", "fails both"] {
        assert!(texts.iter().any(|t| t == cause), "the sweep map's legend lacks {cause}: {texts:?}");
    }
    assert!(!texts.iter().any(|t| t == "no data"), "an infeasible cell is drawn as no data");
}
