//! `uwllf fov` on the renderer's images of the striped board at a known field of view (issue:
//! fov; docs/model.md §7). The paper measured 67° diagonal from a strip at 2.4 m; here the truth is the
//! rendered camera's: the embedded default has a 70° diagonal in water, so at 640 × 480
//! `tan(h/2) = tan(35°) · 640/800`, h = 58.512°, v = 45.577° (X-Val: the pinhole camera of
//! `uwllf-render`, `tan(h/2) = tan(d/2) · W / √(W² + H²)`, docs/model.md §7).

use std::fs;
use std::path::Path;
use std::process::Output;

use assert_cmd::Command;
use serde_json::Value;
use tempfile::TempDir;

/// The issue's requirement on each angle [deg].
const ISSUE_TOL_DEG: f64 = 1.0;

/// What these images actually give: each edge is found to ±0.5 px (the renderer samples pixel
/// centres, so the edges fall on pixel boundaries), i.e. ±1 px over the ~570 px between the
/// first and the last edge, ±0.1° at 58°. This catches a regression long before the issue's 1°.
const TIGHT_TOL_DEG: f64 = 0.15;

fn uwllf(dir: &Path, args: &[&str]) -> Output {
    Command::cargo_bin("uwllf").unwrap().current_dir(dir).args(args).output().unwrap()
}

/// Renders the strip board (4 m × 0.6 m, wider than the view) at `range_m` into `out`, at
/// 640 × 480 unless `extra` names a resolution.
fn render_strips(dir: &Path, out: &str, range_m: &str, extra: &[&str]) {
    let mut args = vec![
        "render",
        "--scattering",
        "duntley",
        "--range-m",
        range_m,
        "--pattern",
        "strips",
        "--board-width-m",
        "4",
        "--board-height-m",
        "0.6",
        "-o",
        out,
        "-q",
    ];
    if !extra.contains(&"--resolution") {
        args.extend_from_slice(&["--resolution", "640x480"]);
    }
    args.extend_from_slice(extra);
    let o = uwllf(dir, &args);
    assert_eq!(o.status.code(), Some(0), "render: {}", String::from_utf8_lossy(&o.stderr));
}

fn fov_json(dir: &Path, image: &str, distance_m: &str) -> Value {
    let o = uwllf(dir, &["fov", image, "--distance-m", distance_m, "--band-m", "0.1", "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "fov: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The horizontal, vertical and diagonal angles of a 640 × 480 pinhole of this diagonal [deg].
fn truth(diagonal_deg: f64) -> [f64; 3] {
    let t = (0.5 * diagonal_deg).to_radians().tan();
    let deg = |x: f64| 2.0 * x.atan().to_degrees();
    [deg(t * 0.8), deg(t * 0.6), diagonal_deg]
}

/// Checks the three angles against the truth and returns the errors [deg].
fn check(j: &Value, truth: [f64; 3], what: &str) -> [f64; 3] {
    let got = [
        j["horizontal_fov_deg"].as_f64().unwrap(),
        j["vertical_fov_deg"].as_f64().unwrap(),
        j["diagonal_fov_deg"].as_f64().unwrap(),
    ];
    let err = [got[0] - truth[0], got[1] - truth[1], got[2] - truth[2]];
    eprintln!("{what}: measured {got:?}, true {truth:?}, errors {err:?} deg, {} bands", j["bands_used"]);
    for e in err {
        assert!(e.abs() < ISSUE_TOL_DEG, "{what}: {got:?} vs {truth:?}");
        assert!(e.abs() < TIGHT_TOL_DEG, "{what}: {got:?} vs {truth:?}");
    }
    err
}

#[test]
fn the_rendered_strip_board_gives_the_camera_fov() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    render_strips(d, "strips.png", "2.4", &["--noise", "off"]);
    let j = fov_json(d, "strips.png", "2.4");
    check(&j, truth(70.0), "2.4 m, noise off");
    assert_eq!(j["uwllf_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(j["image"], "strips.png");
    assert_eq!(j["distance_m"], 2.4);
    assert_eq!(j["band_m"], 0.1);
    assert_eq!(j["profile"], "row");
    assert_eq!(j["profile_index"], 240);
    // 2.69 m across at 2.4 m is 26.9 bands of 24 px; the edges within 0.75 band of the sides
    // are given up, and the partial bands there are never counted.
    let bands = j["bands_used"].as_u64().unwrap();
    assert!((24..=26).contains(&bands), "{bands}");
    let edges = j["edges_px"].as_array().unwrap();
    assert_eq!(edges.len() as u64, bands + 1);
    let band_px = j["band_px"].as_f64().unwrap();
    // 0.1 m is 640 / 26.89 = 23.80 px; the intervals between pixel-boundary edges are 23 or 24.
    assert!((band_px - 23.8).abs() < 0.5, "{band_px}");
    // The beam spot (around x = 490 px) holds the brightest white; the local threshold still
    // finds the dim bands at both sides.
    let first = edges[0].as_f64().unwrap();
    let last = edges[edges.len() - 1].as_f64().unwrap();
    assert!(first < 40.0 && last > 600.0, "{first} {last}");

    // Another row through the board gives the same.
    let o = uwllf(d, &["fov", "strips.png", "--distance-m", "2.4", "--row", "200", "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let k: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(k["profile_index"], 200);
    check(&k, truth(70.0), "2.4 m, row 200");

    // Row 215 crosses the beam spot's rim inside a white band, a step of the light as large as
    // the band's edge: the edges past it are uneven, left out with a warning, and the 20 even
    // bands before it give the answer.
    let o = uwllf(d, &["fov", "strips.png", "--distance-m", "2.4", "--row", "215", "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let k: Value = serde_json::from_slice(&o.stdout).unwrap();
    check(&k, truth(70.0), "2.4 m, row 215 (the spot's rim)");
    let warnings = k["warnings"].as_array().unwrap();
    assert!(warnings.len() == 1 && warnings[0].as_str().unwrap().contains("left out"), "{warnings:?}");
    assert!(!k["edges_left_out_px"].as_array().unwrap().is_empty());
    assert_eq!(j["warnings"].as_array().unwrap().len(), 0, "{}", j["warnings"]);
    let o = uwllf(d, &["fov", "strips.png", "--distance-m", "2.4", "--row", "215"]);
    assert!(
        String::from_utf8_lossy(&o.stderr).starts_with("warning: "),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );

    // The table and CSV say the same.
    let o = uwllf(d, &["fov", "strips.png", "--distance-m", "2.4"]);
    assert_eq!(o.status.code(), Some(0));
    let table = String::from_utf8(o.stdout).unwrap();
    for key in ["horizontal FOV", "vertical FOV", "diagonal FOV", "bands used", "threshold"] {
        assert!(table.contains(key), "{table}");
    }
    let o = uwllf(d, &["fov", "strips.png", "--distance-m", "2.4", "--format", "csv"]);
    assert_eq!(o.status.code(), Some(0));
    let csv = String::from_utf8(o.stdout).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| row[header.iter().position(|h| *h == name).unwrap()].parse::<f64>().unwrap();
    assert!((at("diagonal_fov_deg") - j["diagonal_fov_deg"].as_f64().unwrap()).abs() < 1e-9);
}

#[test]
fn anti_aliased_edges_fall_between_pixel_boundaries() {
    // 4 × 4 samples a pixel: the edge pixels are mixed, and the interpolation places each edge
    // to about 0.2 px, so the angles come out some five times closer than with one sample.
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    render_strips(d, "aa.png", "2.4", &["--noise", "off", "--samples", "4"]);
    let err = check(&fov_json(d, "aa.png", "2.4"), truth(70.0), "2.4 m, 4 × 4 samples");
    assert!(err.iter().all(|e| e.abs() < 0.04), "{err:?}");
}

#[test]
fn noise_and_eight_bits() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    render_strips(d, "noisy.png", "2.4", &[]);
    check(&fov_json(d, "noisy.png", "2.4"), truth(70.0), "2.4 m, noise on");
    render_strips(d, "b8.png", "2.4", &["--bits", "8", "--seed", "7"]);
    check(&fov_json(d, "b8.png", "2.4"), truth(70.0), "2.4 m, noise on, 8 bits");
}

#[test]
fn another_distance() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    // At 1.5 m the beam spot falls outside the view: the board is lit by scattered light only.
    render_strips(d, "near.png", "1.5", &["--noise", "off"]);
    let j = fov_json(d, "near.png", "1.5");
    check(&j, truth(70.0), "1.5 m, noise off");
    assert!((j["band_px"].as_f64().unwrap() - 38.08).abs() < 0.5, "{}", j["band_px"]);
}

#[test]
fn a_turned_board_is_flagged() {
    // Turned by 10°, the bands' intervals grow from 19 to 27 px across the view, each still within
    // 30 % of the median; the angle (71.6° diagonal) is off, and a warning says why.
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    render_strips(d, "turned.png", "2.4", &["--noise", "off", "--tilt-deg", "10"]);
    let j = fov_json(d, "turned.png", "2.4");
    let w = j["warnings"].as_array().unwrap();
    assert!(w.len() == 1 && w[0].as_str().unwrap().contains("not square to the camera"), "{w:?}");
}

#[test]
fn a_camera_with_another_fov() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let default =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/default.toml"))
            .unwrap();
    let narrow = default.replace("fov_diagonal_deg = 70.0", "fov_diagonal_deg = 50.0");
    assert_ne!(narrow, default, "the default scenario's FOV line moved");
    fs::write(d.join("narrow.toml"), narrow).unwrap();
    render_strips(d, "narrow.png", "2.4", &["narrow.toml", "--noise", "off"]);
    // 50° diagonal: 40.916° × 31.262°.
    check(&fov_json(d, "narrow.png", "2.4"), truth(50.0), "50° camera, 2.4 m");
}

fn assert_fails(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "wanted {needle:?} in: {err}");
    assert!(o.stdout.is_empty(), "{}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn bad_input_exits_2() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    assert_fails(&uwllf(d, &["fov", "missing.png", "--distance-m", "2.4"]), "missing.png");

    // A flat image.
    let flat = uwllf_imageio::Gray::from_vec(64, 48, vec![1000u16; 64 * 48]).unwrap();
    fs::write(d.join("flat.png"), uwllf_imageio::encode_png16(&flat).unwrap()).unwrap();
    assert_fails(&uwllf(d, &["fov", "flat.png", "--distance-m", "2.4"]), "band edges");

    // The plain board: no bands, only the board's sides and the beam spot.
    let o = uwllf(
        d,
        &[
            "render",
            "--range-m",
            "2.4",
            "--pattern",
            "plain",
            "--resolution",
            "320x240",
            "-o",
            "plain.png",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_fails(&uwllf(d, &["fov", "plain.png", "--distance-m", "2.4"]), "band edges");

    // The strip board profiled down a column, along its bands: only the board's top and bottom.
    render_strips(d, "small.png", "2.4", &["--resolution", "320x240", "--noise", "off"]);
    assert_fails(&uwllf(d, &["fov", "small.png", "--distance-m", "2.4", "--column", "100"]), "band edges");
    // The same image is fine along a row.
    assert_eq!(uwllf(d, &["fov", "small.png", "--distance-m", "2.4"]).status.code(), Some(0));

    for (flag, value, needle) in [
        ("--distance-m", "0", "--distance-m must be positive and finite, got 0 m"),
        ("--distance-m", "-2.4", "--distance-m must be positive and finite, got -2.4 m"),
        ("--distance-m", "nan", "--distance-m must be positive and finite, got NaN m"),
        ("--band-m", "0", "--band-m must be positive and finite, got 0 m"),
        ("--black-level", "-1", "--black-level must be non-negative and finite, got -1 DN"),
    ] {
        let mut args = vec!["fov", "small.png", "--distance-m", "2.4", flag, value];
        if flag == "--distance-m" {
            args.drain(2..4);
        }
        assert_fails(&uwllf(d, &args), needle);
    }
    assert_fails(
        &uwllf(d, &["fov", "small.png", "--distance-m", "2.4", "--row", "240"]),
        "row 240 is outside",
    );
    // --row and --column exclude each other (clap's usage error, exit 2).
    let o = uwllf(d, &["fov", "small.png", "--distance-m", "2.4", "--row", "1", "--column", "1"]);
    assert_eq!(o.status.code(), Some(2));
}
