//! `uwllf experiment analyze` and `uwllf experiment loop` end to end (issue: image analysis).

use std::fs;
use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;
use tempfile::TempDir;

fn uwllf(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::cargo_bin("uwllf").unwrap().current_dir(dir).args(args).output().unwrap()
}

/// Simulates a small plan into `dir/run`.
fn simulate(dir: &Path) {
    fs::write(
        dir.join("plan.toml"),
        "distances_m = [0.5, 1.5, 3.0, 4.5, 5.0, 5.5, 6.0]\nintensity_fractions = [0.059, 1.0]\ndivergences_deg = [7.6, 29.9]\n",
    )
    .unwrap();
    let out = uwllf(
        dir,
        &["experiment", "simulate", "--plan", "plan.toml", "-o", "run", "--resolution", "96x72", "-q"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn analysis_of_a_simulated_run_with_the_model_beside_it() {
    let dir = TempDir::new().unwrap();
    simulate(dir.path());
    let out = uwllf(
        dir.path(),
        &[
            "experiment",
            "analyze",
            "run/manifest.csv",
            "-o",
            "an",
            "--default-scenario",
            "--format",
            "json",
            "-q",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["analysed"], 28);
    let configs = j["configurations"].as_array().unwrap();
    assert_eq!(configs.len(), 4);
    for c in configs {
        for key in [
            "intensity_fraction",
            "divergence_deg",
            "detection_distance_m",
            "detection_distance_al",
            "dof_intervals_m",
            "negative_contrast_until_m",
            "model_detection_distance_m",
        ] {
            assert!(c.get(key).is_some(), "missing {key}");
        }
    }
    let an = dir.path().join("an");
    let contrast = fs::read_to_string(an.join("contrast.csv")).unwrap();
    assert_eq!(contrast.lines().count(), 29);
    // Extra manifest columns pass through: seed, exposure_s, dn_per_lx, scene_contrast, black_level_dn, background_image.
    assert!(contrast.lines().next().unwrap().starts_with("image,mask,distance_m,intensity_fraction,divergence_deg,seed,exposure_s,dn_per_lx,scene_contrast,black_level_dn,background_image,target_mean"));
    for f in [
        "summary.csv",
        "summary.json",
        "report.html",
        "plots/fig6b-dd-vs-divergence.svg",
        "plots/fig7-contrast-vs-distance.png",
        "plots/fig8-contrast-vs-distance.svg",
    ] {
        assert!(an.join(f).is_file(), "missing {f}");
    }
    uwllf_report::check_self_contained(&fs::read_to_string(an.join("report.html")).unwrap()).unwrap();
    assert!(!an.join("errors.csv").exists());
}

#[test]
fn bad_rows_are_recorded_and_the_rest_goes_on() {
    let dir = TempDir::new().unwrap();
    simulate(dir.path());
    let run = dir.path().join("run");
    let manifest = fs::read_to_string(run.join("manifest.csv")).unwrap();
    let mut lines: Vec<String> = manifest.lines().map(String::from).collect();
    // Row 2: a missing image; row 3: a non-numeric distance; row 4: a mask of another size;
    // row 5: a mask with no target.
    lines[1] = lines[1].replacen("images/", "images/missing-", 1);
    let f: Vec<&str> = lines[2].split(',').collect();
    lines[2] = format!("{},{},far,{}", f[0], f[1], f[3..].join(","));
    let small = uwllf_imageio::Gray { width: 4, height: 4, data: vec![255u8; 16] };
    fs::write(run.join("masks/small.png"), uwllf_imageio::encode_png8(&small).unwrap()).unwrap();
    let f: Vec<String> = lines[3].split(',').map(String::from).collect();
    lines[3] = format!("{},masks/small.png,{}", f[0], f[2..].join(","));
    let empty = uwllf_imageio::Gray { width: 96, height: 72, data: vec![0u8; 96 * 72] };
    fs::write(run.join("masks/empty.png"), uwllf_imageio::encode_png8(&empty).unwrap()).unwrap();
    let f: Vec<String> = lines[4].split(',').map(String::from).collect();
    lines[4] = format!("{},masks/empty.png,{}", f[0], f[2..].join(","));
    fs::write(run.join("bad.csv"), lines.join("\n") + "\n").unwrap();
    let out = uwllf(dir.path(), &["experiment", "analyze", "run/bad.csv", "-o", "an", "-q"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("24 analysed, 4 failed"), "{stderr}");
    let errors = fs::read_to_string(dir.path().join("an/errors.csv")).unwrap();
    assert_eq!(errors.lines().count(), 5, "{errors}");
    assert!(errors.contains("missing-img") && errors.contains("distance_m = `far`"));
    assert!(errors.contains("the mask is 4 × 4 px but the image 96 × 72 px"));
    assert!(errors.contains("the target region of the mask is empty"));
    assert_eq!(fs::read_to_string(dir.path().join("an/contrast.csv")).unwrap().lines().count(), 25);
}

#[test]
fn an_interrupted_analysis_resumes_without_loss() {
    let dir = TempDir::new().unwrap();
    simulate(dir.path());
    let args = ["experiment", "analyze", "run/manifest.csv", "-o", "an", "-q"];
    assert_eq!(uwllf(dir.path(), &args).status.code(), Some(0));
    let path = dir.path().join("an/contrast.csv");
    let full = fs::read_to_string(&path).unwrap();
    // Keep the header and 5 rows, and half of the 6th, as an interrupted run would leave.
    let keep: Vec<&str> = full.lines().take(7).collect();
    let cut = format!("{}\n{}", keep[..6].join("\n"), &keep[6][..keep[6].len() / 2]);
    fs::write(&path, cut).unwrap();
    assert_eq!(uwllf(dir.path(), &args).status.code(), Some(0));
    let again = fs::read_to_string(&path).unwrap();
    let mut a: Vec<&str> = full.lines().collect();
    let mut b: Vec<&str> = again.lines().collect();
    a.sort();
    b.sort();
    assert_eq!(a, b, "the same rows, none lost, none twice");
    // Cut just inside the last field: the row is not taken as whole either.
    let keep: Vec<&str> = full.lines().take(4).collect();
    fs::write(&path, format!("{}\n{}", keep[..3].join("\n"), &keep[3][..keep[3].len() - 1])).unwrap();
    assert_eq!(uwllf(dir.path(), &args).status.code(), Some(0));
    let mut c: Vec<String> = fs::read_to_string(&path).unwrap().lines().map(String::from).collect();
    c.sort();
    assert_eq!(a, c.iter().map(String::as_str).collect::<Vec<_>>());
}

#[test]
fn closed_loop_measured_dd_agrees_with_the_model() {
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("plan.toml"),
        "distances_m = [3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5]\nintensity_fractions = [0.059, 1.0]\ndivergences_deg = [7.6, 29.9]\n",
    )
    .unwrap();
    let out = uwllf(
        dir.path(),
        &["experiment", "loop", "--plan", "plan.toml", "-o", "loop", "--resolution", "96x72", "-q"],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("4 of 4 configurations agree"), "{stdout}");
    // Every image's measured contrast lies within 3 standard errors of its own noise-free scene
    // contrast: the analysis is unbiased under the sensor's noise.
    for line in stdout.lines().skip(1).take(4) {
        let within = line.split_whitespace().nth(6).unwrap();
        let (a, b) = within.split_once('/').unwrap();
        assert_eq!(a, b, "{line}");
    }
}

#[test]
fn a_missing_manifest_exits_2() {
    let dir = TempDir::new().unwrap();
    let out = uwllf(dir.path(), &["experiment", "analyze", "nope.csv", "-o", "an"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.csv"));
}

#[test]
fn tiff_and_8_bit_images_are_analysed_alike() {
    // The same run as 16-bit TIFF and as 8-bit PNG: the contrasts agree with the 16-bit PNG's
    // to the precision of 8 bits.
    let dir = TempDir::new().unwrap();
    fs::write(
        dir.path().join("plan.toml"),
        "distances_m = [1.5, 3.0]\nintensity_fractions = [1.0]\ndivergences_deg = [29.9]\n",
    )
    .unwrap();
    let sim = |out: &str, extra: &[&str]| {
        let mut args = vec![
            "experiment",
            "simulate",
            "--plan",
            "plan.toml",
            "-o",
            out,
            "--resolution",
            "96x72",
            "--noise",
            "off",
            "-q",
        ];
        args.extend_from_slice(extra);
        assert_eq!(uwllf(dir.path(), &args).status.code(), Some(0));
    };
    sim("png16", &[]);
    sim("tif16", &["--tiff"]);
    sim("png8", &["--bits", "8"]);
    let contrasts = |run: &str| -> Vec<f64> {
        let out = uwllf(
            dir.path(),
            &["experiment", "analyze", &format!("{run}/manifest.csv"), "-o", &format!("{run}-an"), "-q"],
        );
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        let text = fs::read_to_string(dir.path().join(format!("{run}-an/contrast.csv"))).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "contrast").unwrap();
        text.lines().skip(1).map(|l| l.split(',').nth(col).unwrap().parse().unwrap()).collect()
    };
    // No --black-level: each manifest's black_level_dn column (1024 DN at 16 bits, 4 at 8).
    let (a, b, c) = (contrasts("png16"), contrasts("tif16"), contrasts("png8"));
    assert_eq!(a, b, "TIFF and PNG hold the same 16-bit samples");
    for (x, y) in a.iter().zip(&c) {
        assert!((x - y).abs() <= 0.02 * x.abs().max(0.5), "{x} vs {y}");
    }
}

/// An 8-bit grey PNG as a camera would write it: uwllf's encoding without its Software mark.
fn camera_png8(width: u32, height: u32, data: Vec<u8>) -> Vec<u8> {
    let png = uwllf_imageio::encode_png8(&uwllf_imageio::Gray { width, height, data }).unwrap();
    let (mut out, mut rest) = (png[..8].to_vec(), &png[8..]);
    while rest.len() >= 12 {
        let len = u32::from_be_bytes([rest[0], rest[1], rest[2], rest[3]]) as usize;
        let (chunk, tail) = rest.split_at(12 + len);
        if &chunk[4..8] != b"tEXt" {
            out.extend_from_slice(chunk);
        }
        rest = tail;
    }
    assert!(!uwllf_imageio::written_by_uwllf(&out));
    out
}

/// A camera's 8-bit images, target 200 DN and background 100 DN, with `columns` after the
/// manifest's required five and one line of values for each image (`cam-1.png`, …).
fn camera_run(dir: &Path, columns: &str, values: &[&str]) {
    let (w, h) = (20, 10);
    let mask: Vec<u8> = (0..w * h).map(|i| if (i % w) < 10 { 255 } else { 128 }).collect();
    let image: Vec<u8> = mask.iter().map(|&m| if m == 255 { 200 } else { 100 }).collect();
    fs::write(
        dir.join("mask.png"),
        uwllf_imageio::encode_png8(&uwllf_imageio::Gray { width: w, height: h, data: mask }).unwrap(),
    )
    .unwrap();
    let mut manifest = format!("image,mask,distance_m,intensity_fraction,divergence_deg{columns}\n");
    for (k, v) in values.iter().enumerate() {
        fs::write(dir.join(format!("cam-{}.png", k + 1)), camera_png8(w, h, image.clone())).unwrap();
        manifest.push_str(&format!("cam-{}.png,mask.png,{},1,7.6{v}\n", k + 1, k + 1));
    }
    fs::write(dir.join("manifest.csv"), manifest).unwrap();
}

/// The contrasts of contrast.csv's rows.
fn contrast_column(path: &Path, column: &str) -> Vec<String> {
    let text = fs::read_to_string(path).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == column).unwrap();
    text.lines().skip(1).map(|l| l.split(',').nth(col).unwrap().to_string()).collect()
}

#[test]
fn an_8_bit_camera_image_with_no_black_level_is_measured_at_0_dn_with_a_warning() {
    let dir = TempDir::new().unwrap();
    camera_run(dir.path(), "", &[""]);
    let out = uwllf(dir.path(), &["experiment", "analyze", "manifest.csv", "-o", "an", "-q"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("warning: 1 image not written by uwllf names no black level"), "{stderr}");
    assert!(stderr.contains("assumed 0 DN (the first: line 2, cam-1.png)"), "{stderr}");
    // (200 − 0) / (100 − 0) − 1 = 1.
    let c = dir.path().join("an/contrast.csv");
    assert_eq!(contrast_column(&c, "contrast"), ["1"]);
    assert_eq!(contrast_column(&c, "black_level_from"), ["assumed"]);
    assert!(fs::read_to_string(dir.path().join("an/report.html")).unwrap().contains("assumed 0 DN"));
}

#[test]
fn the_manifest_black_level_is_taken_and_one_beyond_the_bit_depth_fails_its_row() {
    let dir = TempDir::new().unwrap();
    camera_run(dir.path(), ",black_level_dn", &[",50", ",1024", ","]);
    let out = uwllf(dir.path(), &["experiment", "analyze", "manifest.csv", "-o", "an", "-q"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("2 analysed, 1 failed"), "{stderr}");
    let c = dir.path().join("an/contrast.csv");
    // (200 − 50) / (100 − 50) − 1 = 2 from the manifest; the empty cell assumes 0 DN.
    assert_eq!(contrast_column(&c, "contrast"), ["2", "1"]);
    assert_eq!(contrast_column(&c, "black_level_from"), ["black_level_dn", "assumed"]);
    assert!(stderr.contains("assumed 0 DN (the first: line 4, cam-3.png)"), "{stderr}");
    let errors = fs::read_to_string(dir.path().join("an/errors.csv")).unwrap();
    assert!(
        errors.contains("3,cam-2.png,\"cam-2.png: the black level 1024 DN is at or above 255 DN, the largest value of a 8-bit image")
            || errors.contains("3,cam-2.png,cam-2.png: the black level 1024 DN is at or above 255 DN"),
        "{errors}"
    );
    assert!(errors.contains("(the black level from black_level_dn)"), "{errors}");
    // --black-level is taken for every image over the manifest's column.
    let out = uwllf(
        dir.path(),
        &["experiment", "analyze", "manifest.csv", "-o", "an2", "-q", "--black-level", "20"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let c = contrast_column(&dir.path().join("an2/contrast.csv"), "contrast");
    assert_eq!(c.len(), 3);
    for v in c {
        assert!((v.parse::<f64>().unwrap() - 180.0 / 80.0 + 1.0).abs() < 1e-12, "{v}");
    }
}

#[test]
fn a_batch_in_which_every_row_failed_writes_errors_csv_and_exits_2() {
    let dir = TempDir::new().unwrap();
    camera_run(dir.path(), "", &["", ""]);
    for format in ["table", "json", "csv"] {
        let out_dir = format!("an-{format}");
        let out = uwllf(
            dir.path(),
            &[
                "experiment",
                "analyze",
                "manifest.csv",
                "-o",
                &out_dir,
                "-q",
                "--black-level",
                "1024",
                "--format",
                format,
            ],
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("0 analysed, 2 failed"), "{stderr}");
        assert!(!stderr.contains("nothing to plot"), "{stderr}");
        let errors = fs::read_to_string(dir.path().join(&out_dir).join("errors.csv")).unwrap();
        assert_eq!(errors.lines().count(), 3, "{errors}");
        assert!(
            errors.contains("the black level 1024 DN is at or above 255 DN")
                && errors.contains("(the black level from --black-level)"),
            "{errors}"
        );
        assert!(dir.path().join(&out_dir).join("report.html").is_file());
    }
}

/// Simulates a near-range plan into `dir/near`: at 0.2 and 0.3 m the board fills the frame
/// (no ring), at 1.5 m it does not.
fn simulate_near(dir: &Path) {
    fs::write(
        dir.join("near.toml"),
        "distances_m = [0.2, 0.3, 1.5]\nintensity_fractions = [1.0]\ndivergences_deg = [7.6]\n",
    )
    .unwrap();
    let out = uwllf(
        dir,
        &["experiment", "simulate", "--plan", "near.toml", "-o", "near", "--resolution", "40x30", "-q"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_board_that_fills_the_frame_is_measured_against_its_background_frame() {
    let dir = TempDir::new().unwrap();
    simulate_near(dir.path());
    let manifest = fs::read_to_string(dir.path().join("near/manifest.csv")).unwrap();
    let backgrounds = contrast_column(&dir.path().join("near/manifest.csv"), "background_image");
    assert!(backgrounds[0].starts_with("images/bg-0000_") && backgrounds[1].starts_with("images/bg-0001_"));
    assert_eq!(backgrounds[2], "", "a ring at 1.5 m: no background frame\n{manifest}");
    let out = uwllf(dir.path(), &["experiment", "analyze", "near/manifest.csv", "-o", "an", "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let c = dir.path().join("an/contrast.csv");
    let column =
        |name: &str| -> Vec<f64> { contrast_column(&c, name).iter().map(|v| v.parse().unwrap()).collect() };
    let (measured, stderr, truth) = (column("contrast"), column("contrast_stderr"), column("scene_contrast"));
    assert_eq!(contrast_column(&c, "background_from"), ["background_image", "background_image", "ring"]);
    // The truth is the scene's contrast computed the same way, on the noise-free luminance of
    // the image and of its background frame (the renderer's `contrast_against`, which is the
    // model's Eq. 7 on the axis to 1e-5: crates/render/tests/render.rs). The measurement
    // differs from it by the sensor's noise alone: within 3 of its standard errors (a 0.27 %
    // chance each of failing a correct analysis; the seeds are fixed, so it holds or fails
    // for good).
    for k in 0..3 {
        assert!(
            (measured[k] - truth[k]).abs() <= 3.0 * stderr[k],
            "row {k}: C = {} ± {} against the scene's {}",
            measured[k],
            stderr[k],
            truth[k]
        );
    }
    // The paper's near area: a dark board before bright water (Figure 5(d)).
    assert!(truth[0] < 0.0 && truth[1] < 0.0, "{truth:?}");
}

#[test]
fn a_missing_or_foreign_background_frame_fails_its_row_and_the_rest_goes_on() {
    let dir = TempDir::new().unwrap();
    simulate_near(dir.path());
    let near = dir.path().join("near");
    let text = fs::read_to_string(near.join("manifest.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // Line 2: a background image that is not there; line 3: one of another size.
    lines[1] = lines[1].replacen("images/bg-", "images/missing-bg-", 1);
    let small = uwllf_imageio::Gray { width: 8, height: 6, data: vec![2000u16; 48] };
    fs::write(near.join("images/small-bg.png"), uwllf_imageio::encode_png16(&small).unwrap()).unwrap();
    let bg = contrast_column(&near.join("manifest.csv"), "background_image")[1].clone();
    lines[2] = lines[2].replacen(&bg, "images/small-bg.png", 1);
    fs::write(near.join("bad.csv"), lines.join("\n") + "\n").unwrap();
    let out = uwllf(dir.path(), &["experiment", "analyze", "near/bad.csv", "-o", "an", "-q"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("1 analysed, 2 failed"), "{stderr}");
    let errors = fs::read_to_string(dir.path().join("an/errors.csv")).unwrap();
    let rows: Vec<&str> = errors.lines().collect();
    assert_eq!(rows.len(), 3, "{errors}");
    assert!(
        rows[1].starts_with("2,images/img-0000_")
            && rows[1].contains("its background image images/missing-bg-0000_"),
        "{errors}"
    );
    assert!(
        rows[2].starts_with("3,images/img-0001_")
            && rows[2].contains(
                "its background image images/small-bg.png is 8 × 6 px but the image and mask 40 × 30 px"
            ),
        "{errors}"
    );
}
