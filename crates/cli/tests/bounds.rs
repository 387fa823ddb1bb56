//! Every scenario number is bounded (issue 15, "every input bounded"): each hostile value a
//! user tried is refused by `scenario check` (and so by every command) with exit 2, within
//! seconds, with a message that names the key; abusive flags are refused the same way.

use std::path::Path;
use std::time::{Duration, Instant};

use assert_cmd::Command;
use tempfile::TempDir;

const DEFAULT: &str = include_str!("../../../scenarios/default.toml");

/// The default scenario with the line that starts with `prefix` replaced by `line` (which may
/// hold several lines).
fn with(prefix: &str, line: &str) -> String {
    let mut found = false;
    let out: Vec<String> = DEFAULT
        .lines()
        .map(|l| {
            if !found && l.starts_with(prefix) {
                found = true;
                line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(found, "no line starts with `{prefix}`");
    out.join("\n") + "\n"
}

/// Runs `uwllf args` in `dir` with a time limit (a hang fails the test instead of stalling it).
fn run_limited(dir: &Path, args: &[&str], limit_s: u64) -> (Option<i32>, String, Duration) {
    let start = Instant::now();
    let out = Command::cargo_bin("uwllf")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .timeout(Duration::from_secs(limit_s))
        .output()
        .unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned(), start.elapsed())
}

/// `(what, the default scenario with one line replaced, a fragment the message must hold)`.
fn scenario_cases() -> Vec<(&'static str, String, &'static str)> {
    let long_name = format!("name = \"{}\"", "x".repeat(20_000));
    vec![
        // The panic.
        ("scan step 5e-324", with("scan_step_m", "scan_step_m = 5e-324"), "detection.scan_step_m"),
        ("scan step too small", with("scan_step_m", "scan_step_m = 1e-6"), "detection.scan_step_m"),
        // The hangs.
        ("c 1e5", with("c_per_m", "c_per_m = 1e5"), "water.c_per_m"),
        ("c 1e6", with("c_per_m", "c_per_m = 1e6"), "water.c_per_m"),
        ("c 1e-311", with("c_per_m", "c_per_m = 1e-311"), "water.c_per_m"),
        ("c NaN", with("c_per_m", "c_per_m = nan"), "must be a finite number, got NaN"),
        ("visibility 1e-300", with("c_per_m", "visibility_m = 1e-300"), "water.visibility_m"),
        ("c_ref 1e9", with("c_ref_per_m", "c_ref_per_m = 1e9"), "water.c_ref_per_m"),
        ("k 1e308", with("k_per_m", "k_per_m = 1e308"), "water.k_per_m"),
        ("k > c", with("k_per_m", "k_per_m = 5.0"), "water.k_per_m"),
        ("k 0", with("k_per_m", "k_per_m = 0.0"), "water.k_per_m"),
        ("albedo 1", with("albedo", "albedo = 1.0"), "water.albedo"),
        ("rel_tol 1e-300", with("spread", "spread = \"hemisphere\"\nrel_tol = 1e-300"), "model.rel_tol"),
        ("intensity 1e308", with("intensity_cd", "intensity_cd = 1e308"), "sources[0].intensity_cd"),
        (
            "divergence 1e-12 rad",
            with("divergence_rad", "divergence_rad = 1e-12"),
            "sources[0].divergence_rad",
        ),
        ("divergence 1e-9 deg", with("divergence_rad", "divergence_deg = 1e-9"), "sources[0].divergence_deg"),
        ("name 20000 chars", with("name = \"RDLF", &long_name), "sources[0].name"),
        ("name with ESC", with("name = \"RDLF", "name = \"red\\u001b[31mlamp\""), "sources[0].name"),
        ("scenario name with BEL", with("name = \"paper", "name = \"a\\u0007b\""), "name"),
        // Arrays of the wrong length are refused, not cut down.
        (
            "position 6 values",
            with("position_m", "position_m = [1.35, 0.0, 0.0, 1, 2, 3]"),
            "sources[0].position_m",
        ),
        ("position 2 values", with("position_m", "position_m = [1.35, 0.0]"), "sources[0].position_m"),
        ("aim 4 values", with("aim_point_m", "aim_point_m = [0, 0, 5.1, 9]"), "sources[0].aim_point_m"),
        (
            "resolution 3 values",
            with("resolution_px", "resolution_px = [640, 480, 3]"),
            "camera.resolution_px",
        ),
        (
            "boundaries 5 values",
            with("[model]", "[levels]\nboundaries_al = [1, 2, 3, 4, 5]\n[model]"),
            "levels.boundaries_al",
        ),
        // Positions and ranges.
        ("position 1e6 m", with("position_m", "position_m = [1e6, 0.0, 0.0]"), "sources[0].position_m"),
        ("aim point 1e300 m", with("aim_point_m", "aim_point_m = [0, 0, 1e300]"), "sources[0].aim_point_m"),
        (
            "target 1e300 m",
            with("range_m = 5.10                 # the design range", "range_m = 1e300"),
            "target.range_m",
        ),
        ("target width 1e300", with("width_m", "width_m = 1e300"), "target.width_m"),
        ("near range 1e-300", with("near_range_m", "near_range_m = 1e-300"), "detection.near_range_m"),
        ("units 4e9", with("intensity_cd", "intensity_cd = 2.24e5\nunits = 4000000000"), "sources[0].units"),
        ("exposure 1e300", with("exposure_s", "exposure_s = 1e300"), "camera.exposure_s"),
        ("sensitivity 1e-300", with("sensitivity_lx", "sensitivity_lx = 1e-300"), "camera.sensitivity_lx"),
        ("aperture 1e300", with("aperture_ratio", "aperture_ratio = 1e300"), "camera.aperture_ratio"),
        (
            "resolution 1e9",
            with("resolution_px", "resolution_px = [1000000000, 480]"),
            "camera.resolution_px",
        ),
        ("energy threshold 1e300", with("energy_lx", "energy_lx = 1e300"), "thresholds.energy_lx"),
        (
            "design range 1e300",
            with("range_m = 5.10                 # the design point", "range_m = 1e300"),
            "design.range_m",
        ),
        (
            "design steps 1e9",
            with("policy", "policy = \"min-flux\"\nphi_steps = 1000000000"),
            "design.phi_steps",
        ),
        (
            "unit intensity 1e300",
            with("unit_intensity_cd", "unit_intensity_cd = 1e300"),
            "design.unit_intensity_cd",
        ),
        (
            "units per array 1e9",
            with("units_per_array", "units_per_array = 1000000000"),
            "design.units_per_array",
        ),
        (
            "HG g 0.99999999",
            with("phase", "phase = { kind = \"henyey-greenstein\", g = 0.99999999 }"),
            "water.phase.g",
        ),
        // TOML type errors name the key.
        ("albedo a string", with("albedo", "albedo = \"x\""), "water.albedo"),
        ("position a string", with("position_m", "position_m = [1.35, \"a\", 0.0]"), "sources[0].position_m"),
        ("negative pixels", with("resolution_px", "resolution_px = [640, -480]"), "camera.resolution_px"),
        ("duplicate key", with("albedo", "albedo = 0.5\nalbedo = 0.6"), "water.albedo"),
    ]
}

#[test]
fn hostile_scenario_values_exit_2_quickly_naming_the_key() {
    let dir = TempDir::new().unwrap();
    let mut failures = Vec::new();
    for (what, text, needle) in scenario_cases() {
        let path = dir.path().join("s.toml");
        std::fs::write(&path, &text).unwrap();
        let (code, stderr, took) = run_limited(dir.path(), &["scenario", "check", "s.toml"], 20);
        let short: String = stderr.chars().take(300).collect();
        if code != Some(2) || !stderr.contains(needle) || stderr.contains("panicked") || took.as_secs() > 10 {
            failures.push(format!("{what}: exit {code:?} in {took:.1?}, wanted `{needle}`: {short}"));
        }
        // Control characters never reach the terminal raw.
        if stderr.chars().any(|c| c.is_control() && c != '\n') {
            failures.push(format!("{what}: a raw control character in the message: {short:?}"));
        }
    }
    assert!(failures.is_empty(), "{} case(s) failed:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn the_bounds_leave_the_shipped_scenarios_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&root).unwrap().map(|e| e.unwrap().path()).collect();
    files.extend(std::fs::read_dir(root.join("validation")).unwrap().map(|e| e.unwrap().path()));
    for f in files.iter().filter(|f| f.extension().is_some_and(|e| e == "toml")) {
        let name = f.file_name().unwrap().to_string_lossy();
        if name == "suite.toml" || name.starts_with("plan") {
            continue;
        }
        let (code, stderr, _) = run_limited(&root, &["scenario", "check", f.to_str().unwrap()], 20);
        assert_eq!(code, Some(0), "{}: {stderr}", f.display());
    }
}

/// A source behind the camera, or aimed away from the target, is accepted with a warning.
#[test]
fn a_source_behind_the_camera_or_aimed_away_is_warned_about() {
    let dir = TempDir::new().unwrap();
    for (text, needle) in [
        (with("position_m", "position_m = [1.35, 0.0, -0.5]"), "behind the camera"),
        (with("aim_point_m", "aim_direction = [0.0, 0.0, -1.0]"), "away from the target"),
    ] {
        std::fs::write(dir.path().join("s.toml"), &text).unwrap();
        let (code, stderr, _) = run_limited(dir.path(), &["scenario", "check", "s.toml"], 20);
        assert_eq!(code, Some(0), "{stderr}");
        assert!(stderr.contains("warning") && stderr.contains(needle), "{stderr}");
        assert!(stderr.contains("sources[0]"), "{stderr}");
    }
}

#[test]
fn abusive_flags_exit_2_quickly() {
    let dir = TempDir::new().unwrap();
    // A phase table whose first lines are someone's secrets: the error names the file and
    // line, never their content.
    std::fs::write(dir.path().join("secret.txt"), "root:TOPSECRET:0\nbin:HUSH:1\n").unwrap();
    std::fs::write(dir.path().join("secret2.txt"), "angle,TOPSECRET\n1,HUSH\n").unwrap();
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (vec!["montecarlo", "--axis", "--range-m", "1e300"], "--range-m", ""),
        (vec!["montecarlo", "--axis", "--samples", "1000000000000"], "--samples", ""),
        (vec!["montecarlo", "--samples", "1000000000"], "--samples", ""),
        (vec!["validate", "--samples", "1000000000000", "-o", "v"], "--samples", ""),
        (vec!["model", "--point", "0,0,-1"], "--point", ""),
        (vec!["model", "--point", "1,0,-0.5"], "behind the camera", ""),
        (vec!["field", "--resolution", "1x5", "-o", "f"], "1 point is", "1 points"),
        (vec!["validate", "--ranges-m", "1,0,5", "-o", "v"], "--ranges-m", "planes"),
        (vec!["validate", "--ranges-m", "1,2,x", "-o", "v"], "ranges", "planes"),
    ];
    let mut failures = Vec::new();
    for (args, needle, absent) in &cases {
        let (code, stderr, took) = run_limited(dir.path(), args, 20);
        if code != Some(2) || !stderr.contains(needle) || (!absent.is_empty() && stderr.contains(absent)) {
            failures.push(format!("{args:?}: exit {code:?} in {took:.1?}, wanted `{needle}`: {stderr}"));
        }
    }
    for (file, column) in [("secret.txt", ""), ("secret2.txt", ""), ("secret2.txt", ", column = \"x\"")] {
        let text = with("phase", &format!("phase = {{ kind = \"table\", file = \"{file}\"{column} }}"));
        std::fs::write(dir.path().join("p.toml"), text).unwrap();
        let (code, stderr, _) = run_limited(dir.path(), &["scenario", "check", "p.toml"], 20);
        if code != Some(2)
            || stderr.contains("TOPSECRET")
            || stderr.contains("HUSH")
            || !stderr.contains(file)
        {
            failures.push(format!("phase table {file}{column}: exit {code:?}: {stderr}"));
        }
    }
    assert!(failures.is_empty(), "{} case(s) failed:\n{}", failures.len(), failures.join("\n"));
    assert!(!dir.path().join("v").exists() && !dir.path().join("f").exists());
}
