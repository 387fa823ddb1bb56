//! The water as a range (docs/scenario.md, "Water as a range"): a single point is today's
//! design byte for byte, a range is met in every sampled water and names the one that binds,
//! and bad ranges exit 2 naming the key, the value and the unit.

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

fn default_scenario() -> String {
    fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/default.toml")).unwrap()
}

/// The default scenario with its `[water]` keys replaced (`k_per_m` dropped: `c / 2.7`).
fn with_water(c: &str, albedo: &str, phase: &str) -> String {
    default_scenario()
        .lines()
        .filter(|l| !l.starts_with("k_per_m"))
        .map(|l| {
            if l.starts_with("c_per_m") {
                format!("c_per_m = {c}")
            } else if l.starts_with("albedo") {
                format!("albedo = {albedo}")
            } else if l.starts_with("phase") {
                format!("phase = {phase}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

const FIXTURE_ARGS: &[&str] = &[
    "design",
    "-q",
    "--scattering",
    "duntley",
    "--no-field",
    "--phi-steps",
    "24",
    "--intensity-steps",
    "16",
];

fn fixture(name: &str) -> String {
    fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/design-before-ranges").join(name),
    )
    .unwrap()
}

/// Every field the design had before margins, edges and ranges equals the fixture's (written by
/// the program before them); the new warnings come after the old ones.
fn assert_todays(summary: &Value, before: &Value) {
    for (key, old) in before.as_object().unwrap() {
        match key.as_str() {
            "output_dir" | "files" | "scenario_origin" => {}
            "warnings" => {
                let new = summary["warnings"].as_array().unwrap();
                assert_eq!(&new[..old.as_array().unwrap().len()], old.as_array().unwrap().as_slice());
            }
            _ => assert_eq!(&summary[key], old, "{key}"),
        }
    }
}

#[test]
fn a_single_point_is_todays_design_byte_for_byte() {
    let dir = TempDir::new().unwrap();
    let before: Value = serde_json::from_str(&fixture("summary.json")).unwrap();
    let mut args = FIXTURE_ARGS.to_vec();
    args.extend(["-o", "point"]);
    let out = uwllf(dir.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(fs::read_to_string(dir.path().join("point/sweep.csv")).unwrap(), fixture("sweep.csv"));
    let summary: Value =
        serde_json::from_str(&fs::read_to_string(dir.path().join("point/summary.json")).unwrap()).unwrap();
    assert_todays(&summary, &before);
    assert_eq!(summary["water"]["samples"].as_array().unwrap().len(), 1);

    // The same water written as degenerate ranges and a one-item list is the same design.
    let text = with_water(
        "[1.3725490196078431, 1.3725490196078431]",
        "[0.8328767123287671, 0.8328767123287671]",
        "[\"turbid-harbor\"]",
    );
    fs::write(dir.path().join("degenerate.toml"), text).unwrap();
    let mut args = FIXTURE_ARGS.to_vec();
    args.extend(["degenerate.toml", "-o", "degenerate"]);
    let out = uwllf(dir.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(fs::read_to_string(dir.path().join("degenerate/sweep.csv")).unwrap(), fixture("sweep.csv"));
    let again: Value =
        serde_json::from_str(&fs::read_to_string(dir.path().join("degenerate/summary.json")).unwrap())
            .unwrap();
    assert_todays(&again, &before);
}

/// With c and the albedo as ranges, the chosen design meets both thresholds with their margins
/// in each of the 4 corners and the centre, the binding water has the least margin, and the
/// report shows the sampling and the waters.
#[test]
fn a_range_is_met_in_every_sampled_water() {
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("range.toml"),
        with_water("[1.2, 1.3]", "[0.8, 0.84]", "{ kind = \"petzold\", water = \"turbid-harbor\" }"),
    )
    .unwrap();
    let args = [
        "design",
        "range.toml",
        "-q",
        "--scattering",
        "duntley",
        "--no-field",
        "--phi-steps",
        "48",
        "--intensity-steps",
        "24",
        "--energy-margin",
        "1.5",
        "--format",
        "json",
        "-o",
        "r",
    ];
    let out = uwllf(dir.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j = json(&out);
    let samples = j["water"]["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 5);
    let cs: Vec<f64> = samples.iter().map(|s| s["c_per_m"].as_f64().unwrap()).collect();
    assert_eq!(cs, vec![1.25, 1.2, 1.2, 1.3, 1.3]);
    let slack =
        |s: &Value| (s["energy_margin"].as_f64().unwrap() / 1.5).min(s["contrast_margin"].as_f64().unwrap());
    for s in samples {
        assert!(s["energy_margin"].as_f64().unwrap() >= 1.5 * (1.0 - 1e-9), "{s}");
        assert!(s["contrast_margin"].as_f64().unwrap() >= 1.0, "{s}");
    }
    let binding = j["water"]["binding"].as_u64().unwrap() as usize;
    assert!(samples.iter().all(|s| slack(s) >= slack(&samples[binding])));
    assert_eq!(samples[binding]["binding"], true);
    // The summary's margins are the worst case.
    let least_e = samples.iter().map(|s| s["energy_margin"].as_f64().unwrap()).fold(f64::INFINITY, f64::min);
    assert_eq!(j["energy_margin"].as_f64().unwrap(), least_e);
    // Energy falls with c: the binding water is the most turbid for min-flux.
    assert_eq!(samples[binding]["c_per_m"], 1.3);
    let html = fs::read_to_string(dir.path().join("r/report.html")).unwrap();
    assert!(html.contains("The water as a range") && html.contains("5 waters: 2 of c and albedo"), "report");
    assert!(html.contains("binds"));
}

/// The centre of a range is a water of its own, and binds when its slack is the least: its
/// contrast is `uwllf model`'s in the centre's water, and the binding water is the one of least
/// contrast margin of all three, the centre included. (Until 2026-12-25 this test had the centre
/// bind over c = [2.0, 2.2] /m at 1.2 m, where the model's contrast read 1.196, 1.170, 1.198:
/// the pencil table's noise, gone with its four times quieter table; the model's contrast is
/// now monotonic in c there, docs/multiple-scattering.md §6.)
#[test]
fn the_centre_of_a_range_is_a_water_of_its_own() {
    let dir = TempDir::new().unwrap();
    let petzold = "{ kind = \"petzold\", water = \"turbid-harbor\" }";
    let text =
        with_water("[2.0, 2.2]", "0.8328767123287671", petzold).replace("range_m = 5.10", "range_m = 1.2");
    fs::write(dir.path().join("near.toml"), text).unwrap();
    let args = [
        "design",
        "near.toml",
        "-q",
        "--no-field",
        "--phi-steps",
        "3",
        "--intensity-steps",
        "3",
        "--phi-rad",
        "0.14",
        "--intensity-cd",
        "2.24e5",
        "--format",
        "json",
        "-o",
        "near",
    ];
    let j = json(&uwllf(dir.path(), &args));
    let samples = j["water"]["samples"].as_array().unwrap();
    let centre = samples.iter().find(|s| s["centre"] == true).expect("the centre is sampled");
    assert_eq!(centre["c_per_m"], 2.1, "{samples:?}");
    let centre_water =
        with_water("2.1", "0.8328767123287671", petzold).replace("range_m = 5.10", "range_m = 1.2");
    fs::write(dir.path().join("centre.toml"), centre_water).unwrap();
    let model = json(&uwllf(dir.path(), &["model", "centre.toml", "-q", "--format", "json"]));
    let (by_design, by_model) = (centre["contrast"].as_f64().unwrap(), model["contrast"].as_f64().unwrap());
    assert!((by_design / by_model - 1.0).abs() < 1e-9, "{by_design} vs {by_model}");
    // Contrast binds (energy is ×100 over): the least contrast margin of the three waters.
    let margin = |s: &serde_json::Value| s["contrast_margin"].as_f64().unwrap();
    let binding = &samples[j["water"]["binding"].as_u64().unwrap() as usize];
    assert!(samples.iter().all(|s| margin(s) >= margin(binding)), "{samples:?}");
    assert_eq!(j["contrast_margin"], binding["contrast_margin"]);
}

/// Bad ranges and lists: exit 2, naming the key, the value and the unit.
#[test]
fn bad_ranges_exit_2() {
    let dir = TempDir::new().unwrap();
    let petzold = "{ kind = \"petzold\", water = \"turbid-harbor\" }";
    for (text, needle) in [
        (with_water("[1.6, 1.1]", "0.8", petzold), "water.c_per_m: the range [1.6, 1.1] 1/m is reversed"),
        (with_water("1.3", "[0.9, 0.75]", petzold), "water.albedo: the range [0.9, 0.75] is reversed"),
        (with_water("[1.1, 1.6, 2]", "0.8", petzold), "a range [min, max] of exactly 2 values"),
        (
            with_water("[0.0001, 1.6]", "0.8", petzold),
            "water.c_per_m: must lie in [0.001, 100] 1/m, got 1e-4 1/m",
        ),
        (with_water("1.3", "[0.5, 1.2]", petzold), "water.albedo: must lie in [0, 1), got 1.2"),
        (with_water("1.3", "0.8", "[\"turbid-harbor\", \"muddy\"]"), "water.phase[1]: unknown"),
        (with_water("1.3", "0.8", "[]"), "at least one phase function"),
        (
            with_water("1.3", "0.8", petzold)
                .replace("units_per_array = 4", "units_per_array = 4\nwater_points = 1"),
            "design.water_points: must lie in 2 to 9, got 1",
        ),
    ] {
        fs::write(dir.path().join("bad.toml"), &text).unwrap();
        let out = uwllf(dir.path(), &["design", "bad.toml", "-q", "--scattering", "duntley", "--no-field"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{needle}: {stderr}");
        assert!(stderr.contains(needle), "{needle}: {stderr}");
        assert!(stderr.contains("bad.toml"), "{stderr}");
    }
}

/// The water as flags (`--c-per-m`, `--albedo`, `--phase`, `--water-points`) is the same
/// design as the same water written in the file: set in the file before it is resolved.
#[test]
fn a_range_given_by_flags_is_the_range_in_the_file() {
    let dir = TempDir::new().unwrap();
    // The file's k_per_m is dropped with a given c (k = c / 2.7), as `with_water` drops it.
    fs::write(
        dir.path().join("range.toml"),
        with_water("[1.2, 1.3]", "[0.8, 0.84]", "[\"turbid-harbor\", \"coastal\"]")
            .replace("units_per_array = 4", "units_per_array = 4\nwater_points = 3"),
    )
    .unwrap();
    let run = |extra: &[&str], out: &str| {
        let mut args = FIXTURE_ARGS.to_vec();
        args.extend(extra);
        args.extend(["--format", "json", "-o", out]);
        let o = uwllf(dir.path(), &args);
        assert_eq!(o.status.code(), Some(0), "{extra:?}: {}", String::from_utf8_lossy(&o.stderr));
        json(&o)
    };
    let file = run(&["range.toml"], "file");
    let flags = run(
        &[
            "--c-per-m",
            "1.2,1.3",
            "--albedo",
            "0.8,0.84",
            "--phase",
            "turbid-harbor,coastal",
            "--water-points",
            "3",
        ],
        "flags",
    );
    // 3 × 3 values of c and albedo for each of the two phase functions (the centre among them).
    assert_eq!(flags["water"]["samples"].as_array().unwrap().len(), 18);
    for key in [
        "water",
        "phi_a_rad",
        "i_a_cd",
        "feasible",
        "energy_margin",
        "contrast_margin",
        "detection_distance_m",
    ] {
        assert_eq!(flags[key], file[key], "{key}");
    }
    assert_eq!(
        fs::read_to_string(dir.path().join("flags/sweep.csv")).unwrap(),
        fs::read_to_string(dir.path().join("file/sweep.csv")).unwrap()
    );
    // The resolved scenario written beside the design holds the flags' water.
    let written = fs::read_to_string(dir.path().join("flags/scenario.toml")).unwrap();
    assert!(written.contains("c_per_m = [1.2, 1.3]") && written.contains("coastal"), "{written}");
}

/// Bad water flags: exit 2 with the key's own message, naming the flag; nothing written.
#[test]
fn bad_water_flags_exit_2_naming_the_flag() {
    let dir = TempDir::new().unwrap();
    for (extra, needle) in [
        (
            &["--c-per-m", "1.6,1.1"][..],
            "water.c_per_m (set by --c-per-m): the range [1.6, 1.1] 1/m is reversed",
        ),
        (&["--c-per-m", "-1"], "water.c_per_m (set by --c-per-m): must lie in [0.001, 100] 1/m, got -1 1/m"),
        (&["--c-per-m", "1.1,x"], "invalid value '1.1,x' for '--c-per-m <C|MIN,MAX>': `x` is not a number"),
        (&["--c-per-m", "1,2,3"], "expected a number or a range MIN,MAX, got `1,2,3`"),
        (&["--albedo", "0.5,1.2"], "water.albedo (set by --albedo): must lie in [0, 1), got 1.2"),
        (
            &["--phase", "turbid-harbor,muddy"],
            "water.phase[1] (set by --phase): unknown Petzold water 'muddy'",
        ),
        (
            &["--water-points", "12"],
            "design.water_points (set by --water-points): must lie in 2 to 9, got 12",
        ),
    ] {
        let mut args = FIXTURE_ARGS.to_vec();
        args.extend(extra);
        args.extend(["-o", "out"]);
        let out = uwllf(dir.path(), &args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(!dir.path().join("out").exists(), "{extra:?} wrote its output");
    }
}
