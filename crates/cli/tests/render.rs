//! `uwllf render` and `uwllf experiment simulate` end to end (issue: renderer).

use std::fs;

use tempfile::TempDir;

mod common;
use common::{ok_json, uwllf};

/// PNG width and height from the IHDR chunk, and the bit depth.
fn png_header(bytes: &[u8]) -> (u32, u32, u8) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20), bytes[24])
}

#[test]
fn render_writes_image_mask_and_radiance() {
    let dir = TempDir::new().unwrap();
    let j = ok_json(&uwllf(
        dir.path(),
        &[
            "render",
            "--scattering",
            "duntley",
            "--range-m",
            "3",
            "-o",
            "img.png",
            "--mask",
            "mask.png",
            "--radiance",
            "lum.npy",
            "--format",
            "json",
            "--noise",
            "off",
        ],
        None,
    ));
    let img = fs::read(dir.path().join("img.png")).unwrap();
    assert_eq!(png_header(&img), (640, 480, 16));
    assert_eq!(png_header(&fs::read(dir.path().join("mask.png")).unwrap()), (640, 480, 8));
    let npy = fs::read(dir.path().join("lum.npy")).unwrap();
    assert!(npy.starts_with(b"\x93NUMPY") && String::from_utf8_lossy(&npy[..128]).contains("(480, 640)"));
    // The image's contrast over its mask is near the model's on-axis contrast at 3 m (2.968):
    // the board's off-axis pixels see a little less.
    let measured = j["measured_contrast"].as_f64().unwrap();
    let model = j["model_contrast"].as_f64().unwrap();
    assert!((measured / model - 1.0).abs() < 0.05, "{measured} vs {model}");
    // Noise off: the DN image is the linear image of the luminance, so the two agree closely.
    let lum = j["luminance_contrast"].as_f64().unwrap();
    assert!((measured / lum - 1.0).abs() < 1e-3, "{measured} vs {lum}");
}

#[test]
fn render_is_deterministic_and_the_seed_matters() {
    let dir = TempDir::new().unwrap();
    let args = |out: &'static str, seed: &'static str| {
        vec!["render", "--resolution", "160x120", "-o", out, "--seed", seed, "-q"]
    };
    uwllf(dir.path(), &args("a.png", "3"), Some("1"));
    uwllf(dir.path(), &args("b.png", "3"), Some("2"));
    uwllf(dir.path(), &args("c.png", "4"), Some("2"));
    let read = |n: &str| fs::read(dir.path().join(n)).unwrap();
    assert_eq!(read("a.png"), read("b.png"), "same seed, 1 vs 2 threads");
    assert_ne!(read("a.png"), read("c.png"));
}

#[test]
fn render_tiff_and_exr() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(
        dir.path(),
        &["render", "--resolution", "64x48", "-o", "a.tif", "--radiance", "a.exr", "-q"],
        None,
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let tif = fs::read(dir.path().join("a.tif")).unwrap();
    assert!(tif.starts_with(b"II*\0") || tif.starts_with(b"MM\0*"));
    assert!(fs::read(dir.path().join("a.exr")).unwrap().starts_with(&[0x76, 0x2f, 0x31, 0x01]));
}

#[test]
fn bad_render_input_exits_2_and_leaves_nothing() {
    let dir = TempDir::new().unwrap();
    common::bad_input_exits_2_and_leaves_nothing(
        dir.path(),
        &[
            (vec!["render", "--resolution", "0x10"], "--resolution 0x10 px is outside 1 … 8192 px a side"),
            (vec!["render", "--resolution", "9000x10"], "--resolution 9000x10 px is outside"),
            (vec!["render", "--range-m", "7.9", "--pool"], "beyond the pool's far wall"),
            (vec!["render", "--range-m", "-2"], "--range-m must be positive and finite, got -2 m"),
            (vec!["render", "--bits", "12"], "--bits must be 8 or 16, got 12"),
            (vec!["render", "-o", "missing/dir/x.png", "--resolution", "32x24"], "missing/dir/x.png"),
            (vec!["render", "-o", "x.bmp", "--resolution", "32x24"], "bmp"),
        ],
    );
}

#[test]
fn experiment_is_resumable_and_deterministic() {
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("plan.toml"),
        "distances_m = [0.5, 2.0, 4.0]\nintensity_fractions = [0.059, 1.0]\ndivergences_deg = [7.6, 22.6]\n",
    )
    .unwrap();
    let run = |out: &str, threads: &str| {
        ok_json(&uwllf(
            dir.path(),
            &[
                "experiment",
                "simulate",
                "--plan",
                "plan.toml",
                "-o",
                out,
                "--resolution",
                "96x72",
                "--format",
                "json",
                "-q",
            ],
            Some(threads),
        ))
    };
    let first = run("a", "2");
    assert_eq!(first["images"], 12);
    assert_eq!(first["rendered"], 12);
    let manifest = fs::read_to_string(dir.path().join("a/manifest.csv")).unwrap();
    let mut lines = manifest.lines();
    assert_eq!(
        lines.next().unwrap(),
        "image,mask,distance_m,intensity_fraction,divergence_deg,seed,exposure_s,dn_per_lx,scene_contrast,black_level_dn,background_image"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 12);
    for r in &rows {
        assert!(dir.path().join("a").join(r[0]).is_file() && dir.path().join("a").join(r[1]).is_file());
    }
    // An interrupted run: two images lost; the rerun renders exactly those and nothing else.
    fs::remove_file(dir.path().join("a").join(rows[3][0])).unwrap();
    fs::remove_file(dir.path().join("a").join(rows[9][0])).unwrap();
    let again = run("a", "2");
    assert_eq!((again["rendered"].as_u64(), again["skipped"].as_u64()), (Some(2), Some(10)));
    // The same plan and seed give the same bytes on one thread.
    run("b", "1");
    for r in &rows {
        let a = fs::read(dir.path().join("a").join(r[0])).unwrap();
        let b = fs::read(dir.path().join("b").join(r[0])).unwrap();
        assert_eq!(a, b, "{}", r[0]);
    }
    assert_eq!(manifest, fs::read_to_string(dir.path().join("b/manifest.csv")).unwrap());
}

#[test]
fn bad_plan_exits_2() {
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("plan.toml"),
        "distances_m = [1.0]\nintensity_fractions = [1.5]\ndivergences_deg = [7.6]\n",
    )
    .unwrap();
    let out = uwllf(dir.path(), &["experiment", "simulate", "--plan", "plan.toml", "-o", "x"], None);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr.contains("intensity_fraction must lie in (0, 1], got 1.5"), "{stderr}");
}
