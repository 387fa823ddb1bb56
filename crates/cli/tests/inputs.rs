//! Hostile inputs (issue 15): oversized and odd image files, devices and FIFOs, huge plans,
//! resumes that must not be fooled, rows out of range, formula cells, `--format csv`
//! everywhere and global `-q`/`-v`. Every test runs the real binary on small inputs.

#[allow(dead_code)]
mod common;

use std::fs;
use std::path::Path;
use std::time::Duration;

use assert_cmd::Command;
use common::uwllf;

/// Runs `uwllf args` in `dir`, killed after `secs` seconds (a hang fails the test).
fn uwllf_within(dir: &Path, args: &[&str], secs: u64) -> std::process::Output {
    let mut c = Command::cargo_bin("uwllf").unwrap();
    c.current_dir(dir).args(args).timeout(Duration::from_secs(secs));
    c.output().unwrap()
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A grey 8-bit PNG whose header declares `width × height` with a tiny body.
fn huge_png(width: u32, height: u32) -> Vec<u8> {
    let chunk = |out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]| {
        out.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend(data);
        out.extend(&body);
        out.extend(crc32fast::hash(&body).to_be_bytes());
    };
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend(width.to_be_bytes());
    ihdr.extend(height.to_be_bytes());
    ihdr.extend([8, 0, 0, 0, 0]);
    chunk(&mut out, b"IHDR", &ihdr);
    chunk(&mut out, b"IDAT", &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01]);
    chunk(&mut out, b"IEND", &[]);
    out
}

fn mkfifo(path: &Path) {
    let ok = std::process::Command::new("mkfifo").arg(path).status().unwrap();
    assert!(ok.success());
}

const PLAN: &str = "distances_m = [1.0, 2.0]\nintensity_fractions = [1.0]\ndivergences_deg = [7.6]\n";

/// A two-image simulated run in `dir/run` (40 × 30 px), with extra arguments.
fn simulate(dir: &Path, extra: &[&str]) -> std::process::Output {
    fs::write(dir.join("plan.toml"), PLAN).unwrap();
    let mut args =
        vec!["experiment", "simulate", "--plan", "plan.toml", "-q", "-o", "run", "--format", "json"];
    // The paper's model: these tests are about the files, and their numbers were set with it.
    args.extend(["--scattering", "duntley"]);
    if !extra.contains(&"--resolution") {
        args.extend(["--resolution", "40x30"]);
    }
    args.extend(extra);
    uwllf(dir, &args, None)
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|_| panic!("not JSON: {}{}", stdout(out), stderr(out)))
}

#[test]
fn fov_refuses_a_huge_image_from_its_header() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("huge.png"), huge_png(30_000, 30_000)).unwrap();
    let out = uwllf_within(dir.path(), &["fov", "huge.png", "--distance-m", "1"], 30);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let e = stderr(&out);
    assert!(e.contains("30000×30000") && e.contains("--max-pixels"), "{e}");
    // Raised, the header passes and the body is what is wrong.
    let out = uwllf_within(dir.path(), &["fov", "huge.png", "--distance-m", "1", "--max-pixels", "1e9"], 30);
    assert_eq!(out.status.code(), Some(2));
    assert!(!stderr(&out).contains("--max-pixels"), "{}", stderr(&out));
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_refused_not_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mkfifo(&d.join("fifo.png"));
    for image in ["fifo.png", "/dev/zero"] {
        let out = uwllf_within(d, &["fov", image, "--distance-m", "1"], 20);
        assert_eq!(out.status.code(), Some(2), "{image}: {}", stderr(&out));
        assert!(stderr(&out).contains("not a regular file"), "{image}: {}", stderr(&out));
    }
    // A manifest naming them: each row fails on its own, and nothing hangs.
    fs::write(
        d.join("m.csv"),
        "image,mask,distance_m,intensity_fraction,divergence_deg\n\
         /dev/zero,fifo.png,1,1,7.6\nfifo.png,/dev/zero,2,1,7.6\n",
    )
    .unwrap();
    let out = uwllf_within(d, &["experiment", "analyze", "m.csv", "-o", "an", "-q"], 30);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let errors = fs::read_to_string(d.join("an/errors.csv")).unwrap();
    assert_eq!(errors.matches("not a regular file").count(), 2, "{errors}");
    // The manifest itself, and a plan, as a FIFO.
    mkfifo(&d.join("fifo.csv"));
    let out = uwllf_within(d, &["experiment", "analyze", "fifo.csv", "-o", "an2", "-q"], 20);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("not a regular file"), "{}", stderr(&out));
    let out = uwllf_within(d, &["experiment", "simulate", "--plan", "fifo.csv", "-o", "run", "-q"], 20);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("not a regular file"), "{}", stderr(&out));
}

#[test]
fn a_plan_of_huge_lists_is_refused_before_anything_is_allocated() {
    let dir = tempfile::tempdir().unwrap();
    let list = |n: usize, v: &str| vec![v; n].join(", ");
    let plan = format!(
        "distances_m = [{}]\nintensity_fractions = [{}]\ndivergences_deg = [{}]\n",
        list(3000, "1.0"),
        list(3000, "0.5"),
        list(3000, "7.6")
    );
    fs::write(dir.path().join("plan.toml"), plan).unwrap();
    let out =
        uwllf_within(dir.path(), &["experiment", "simulate", "--plan", "plan.toml", "-o", "run", "-q"], 30);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("27000000000"), "{}", stderr(&out));
    assert!(!dir.path().join("run").exists());
}

#[test]
fn simulate_resume_refuses_changed_options_and_starts_over_with_force() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(json(&simulate(d, &[]))["rendered"], 2);
    for (extra, flag, old, new) in [
        (vec!["--seed", "2"], "--seed", "was 1", "now 2"),
        (vec!["--samples", "2"], "--samples", "was 1", "now 2"),
        (vec!["--bits", "8"], "--bits", "was 16", "now 8"),
        (vec!["--resolution", "20x10"], "--resolution", "was 40x30", "now 20x10"),
    ] {
        let out = simulate(d, &extra);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", stderr(&out));
        let e = stderr(&out);
        assert!(e.contains(flag) && e.contains(old) && e.contains(new) && e.contains("--force"), "{e}");
    }
    let v = json(&simulate(d, &["--seed", "2", "--force"]));
    assert_eq!((v["rendered"].as_u64(), v["skipped"].as_u64()), (Some(2), Some(0)), "{v}");
    // The new options are now the run's: resuming with them skips everything.
    let v = json(&simulate(d, &["--seed", "2"]));
    assert_eq!(v["skipped"], 2, "{v}");
}

#[test]
fn simulate_resume_redoes_an_image_it_did_not_finish() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(json(&simulate(d, &[]))["rendered"], 2);
    let image = d.join("run/images/img-0000_d1.00m_i1.000_p07.6deg.png");
    let bytes = fs::read(&image).unwrap();
    fs::write(&image, &bytes[..100]).unwrap();
    let v = json(&simulate(d, &[]));
    assert_eq!((v["rendered"].as_u64(), v["skipped"].as_u64()), (Some(1), Some(1)), "{v}");
    assert_eq!(fs::read(&image).unwrap(), bytes, "the same image again");
}

#[test]
fn analyze_resume_refuses_a_changed_black_level() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(simulate(d, &[]).status.code(), Some(0));
    let analyze = |extra: &[&str]| {
        let mut args = vec!["experiment", "analyze", "run/manifest.csv", "-o", "an", "-q"];
        args.extend(extra);
        uwllf(d, &args, None)
    };
    let first = analyze(&[]);
    assert_ne!(first.status.code(), Some(2), "{}", stderr(&first));
    let out = analyze(&["--black-level", "10"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let e = stderr(&out);
    assert!(e.contains("--black-level was unset (each image's own) and is now 10"), "{e}");
    let out = analyze(&["--black-level", "10", "--force"]);
    assert_ne!(out.status.code(), Some(2), "{}", stderr(&out));
    let contrast = fs::read_to_string(d.join("an/contrast.csv")).unwrap();
    assert_eq!(contrast.lines().count(), 3, "{contrast}");
}

#[test]
fn analyze_refuses_a_repeated_path_and_rows_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(simulate(d, &[]).status.code(), Some(0));
    let manifest = fs::read_to_string(d.join("run/manifest.csv")).unwrap();
    let mut lines: Vec<&str> = manifest.lines().collect();
    let first = lines[1].to_string();
    lines.push(&first);
    let bad = [
        first.replacen(",1,1,7.6,", ",1,-1,7.6,", 1),
        first.replacen(",1,1,7.6,", ",1,5,7.6,", 1),
        first.replacen(",1,1,7.6,", ",1,1,400,", 1),
    ];
    let text = lines.join("\n") + "\n" + &bad.join("\n") + "\n";
    fs::write(d.join("run/manifest.csv"), text).unwrap();
    for _ in 0..2 {
        let out = uwllf(d, &["experiment", "analyze", "run/manifest.csv", "-o", "an", "-q"], None);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        let errors = fs::read_to_string(d.join("an/errors.csv")).unwrap();
        assert!(errors.contains("repeats the image of line 2"), "{errors}");
        assert!(errors.contains("intensity_fraction = -1"), "{errors}");
        assert!(errors.contains("intensity_fraction = 5"), "{errors}");
        assert!(errors.contains("divergence_deg = 400"), "{errors}");
        let contrast = fs::read_to_string(d.join("an/contrast.csv")).unwrap();
        assert_eq!(contrast.lines().count(), 3, "one row an image, also on resume: {contrast}");
    }
}

#[test]
fn csv_cells_that_look_like_formulas_are_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(simulate(d, &[]).status.code(), Some(0));
    let manifest = fs::read_to_string(d.join("run/manifest.csv")).unwrap();
    let mut out = String::new();
    for (i, line) in manifest.lines().enumerate() {
        out.push_str(line);
        out.push_str(if i == 0 {
            ",note"
        } else if i == 1 {
            ",=1+2"
        } else {
            ",@SUM(A1)"
        });
        out.push('\n');
    }
    fs::write(d.join("run/manifest.csv"), out).unwrap();
    let run = uwllf(d, &["experiment", "analyze", "run/manifest.csv", "-o", "an", "-q"], None);
    assert_ne!(run.status.code(), Some(2), "{}", stderr(&run));
    let contrast = fs::read_to_string(d.join("an/contrast.csv")).unwrap();
    assert!(contrast.contains(",'=1+2,") && contrast.contains(",'@SUM(A1),"), "{contrast}");
    assert!(!contrast.contains(",=1+2,"), "{contrast}");
    // Negative numbers stay numbers.
    assert!(contrast.contains(",-1,"), "{contrast}");

    // An image path in errors.csv.
    let text = fs::read_to_string(d.join("run/manifest.csv")).unwrap();
    let row = text.lines().nth(1).unwrap().replacen("images/", "=cmd|' /C calc'!A0", 1);
    fs::write(d.join("run/manifest.csv"), format!("{text}{row}\n")).unwrap();
    let run = uwllf(d, &["experiment", "analyze", "run/manifest.csv", "-o", "an", "-q"], None);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    let errors = fs::read_to_string(d.join("an/errors.csv")).unwrap();
    assert!(errors.contains(",'=cmd|") && !errors.contains(",=cmd"), "{errors}");
}

#[test]
fn every_command_honours_format_csv() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("plan.toml"), PLAN).unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["render", "-o", "r.png", "--resolution", "16x12", "-q"],
        vec!["field", "-o", "f", "--resolution", "4x4", "-q"],
        vec!["montecarlo", "--resolution", "4x3", "--samples", "2", "-o", "mc", "-q"],
        vec!["experiment", "simulate", "--plan", "plan.toml", "--resolution", "40x30", "-o", "run", "-q"],
        vec!["experiment", "analyze", "run/manifest.csv", "-o", "an", "-q"],
        vec!["experiment", "loop", "--plan", "plan.toml", "--resolution", "40x30", "-o", "loop", "-q"],
    ];
    for mut args in cases {
        args.extend(["--format", "csv"]);
        let out = uwllf(d, &args, None);
        assert!(matches!(out.status.code(), Some(0 | 1)), "{args:?}: {}", stderr(&out));
        let text = stdout(&out);
        assert!(!text.trim_start().starts_with('{'), "{args:?} printed JSON: {text}");
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header = r.headers().unwrap().clone();
        assert!(header.iter().any(|h| h == "uwllf_version"), "{args:?}: {text}");
        let rows: Vec<_> = r.records().map(Result::unwrap).collect();
        assert!(!rows.is_empty() && rows.iter().all(|row| row.len() == header.len()), "{args:?}: {text}");
    }
}

#[test]
fn quiet_and_verbose_are_global() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["-q", "detect"],
        vec!["detect", "-q"],
        vec!["-v", "detect"],
        vec!["detect", "--verbose"],
        vec!["--quiet", "scenario", "show"],
        vec!["experiment", "simulate", "--help", "-q"],
    ] {
        let out = uwllf(dir.path(), &args, None);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", stderr(&out));
    }
    let out = uwllf(dir.path(), &["-q", "-v", "detect"], None);
    assert_eq!(out.status.code(), Some(2), "-q and -v together are a contradiction");
}

fn default_scenario(d: &Path, from: &str, to: &str, extra: &str) -> String {
    let show = uwllf(d, &["scenario", "show"], None);
    let text = stdout(&show);
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1) + extra
}

#[test]
fn design_clips_its_scan_at_a_backdrop_like_detect() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("s.toml"), default_scenario(d, "", "", "\n[backdrop]\nrange_m = 8\n")).unwrap();
    let detect = uwllf(d, &["detect", "s.toml"], None);
    assert_eq!(detect.status.code(), Some(0), "{}", stderr(&detect));
    let args = ["design", "s.toml", "-q", "--no-field", "--phi-steps", "8", "--intensity-steps", "8"];
    let out = uwllf(d, &args, None);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn nothing_feasible_is_exit_1_with_a_report_not_a_plotting_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = default_scenario(d, "energy_lx = 0.005", "energy_lx = 1000000.0", "");
    fs::write(d.join("e.toml"), s).unwrap();
    let args = ["design", "e.toml", "-q", "--no-field", "--phi-steps", "8", "--intensity-steps", "8"];
    let out = uwllf(d, &args, None);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stdout(&out).contains("infeasible because"), "{}", stdout(&out));
    let report = fs::read_to_string(d.join("uwllf-out/design/report.html")).unwrap();
    assert!(report.contains("nothing to plot"), "the report says which plot is empty");
}

#[test]
fn nothing_detectable_is_a_report_not_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(simulate(d, &[]).status.code(), Some(0));
    let out = uwllf(d, &["experiment", "analyze", "run/manifest.csv", "-o", "an", "-q"], None);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).contains("nothing detectable"), "{}", stdout(&out));
    let report = fs::read_to_string(d.join("an/report.html")).unwrap();
    assert!(report.contains("nothing detectable"), "{report}");
    assert!(d.join("an/plots/fig7-contrast-vs-distance.svg").is_file());
}
