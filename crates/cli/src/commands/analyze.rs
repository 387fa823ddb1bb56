//! `uwllf experiment analyze`: the arguments as an [`AnalyzeRequest`], the analysis
//! ([`uwllf_workflow::experiment::analyze`]; docs/model.md §9) and its summary on stdout.

use std::path::Path;
use std::process::ExitCode;

use uwllf_workflow::experiment::analyze::{self, Analysis, AnalyzeOptions, AnalyzeRequest};

use crate::args::{AnalyzeArgs, MeasureArgs};
use crate::output::{self, Format, num, opt_num};
use crate::progress::Stages;
use crate::scenario::Loaded;

impl From<&MeasureArgs> for AnalyzeOptions {
    fn from(m: &MeasureArgs) -> Self {
        AnalyzeOptions {
            black_level_dn: m.black_level,
            gamma: m.gamma,
            channel: m.channel.clone(),
            ring_px: m.ring_px,
            contrast_threshold: m.contrast_threshold,
            energy_threshold_lx: m.energy_threshold_lx,
            c_ref_per_m: m.c_ref_per_m,
            fig7_divergence_deg: m.fig7_divergence_deg,
            fig8_intensity: m.fig8_intensity,
            max_pixels: m.max_pixels,
        }
    }
}

pub fn run(a: &AnalyzeArgs) -> anyhow::Result<ExitCode> {
    let loaded = match (&a.scenario, a.default_scenario) {
        (Some(p), _) => Some(crate::scenario::load(Some(p))?),
        (None, true) => Some(crate::scenario::load(None)?),
        (None, false) => None,
    };
    let (done, code) =
        analyze(&a.manifest, &a.output_dir, loaded.as_ref(), (&a.measure).into(), a.force.force)?;
    let text = text(&done, &a.manifest, &a.output_dir, a.format)?;
    print_failed(&done, &a.output_dir);
    output::emit(&text, None)?;
    Ok(code)
}

/// Analyses `manifest_path` into `dir` ([`analyze::analyze`]), printing the warning on assumed
/// black levels to stderr; the exit code is 2 when a row failed.
pub fn analyze(
    manifest_path: &Path,
    dir: &Path,
    loaded: Option<&Loaded>,
    options: AnalyzeOptions,
    force: bool,
) -> anyhow::Result<(Analysis, ExitCode)> {
    let request = AnalyzeRequest {
        manifest: manifest_path.to_path_buf(),
        output_dir: dir.to_path_buf(),
        loaded,
        options,
        force,
    };
    let done = analyze::analyze(&request, &Stages)?;
    if let Some(w) = &done.black_level_warning {
        eprintln!("warning: {w}");
    }
    let code = if done.failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(2) };
    Ok((done, code))
}

/// The line on stdout's table and stderr: how many were analysed and failed.
fn summary_line(done: &Analysis) -> String {
    format!(
        "{} analysed, {} failed{}",
        done.measured.len(),
        done.failures.len(),
        if done.nothing_detectable { "; nothing detectable" } else { "" }
    )
}

/// Says on stderr that rows failed, and where errors.csv lists them.
pub fn print_failed(done: &Analysis, dir: &Path) {
    if !done.failures.is_empty() {
        eprintln!("{} (see {})", summary_line(done), dir.join("errors.csv").display());
    }
}

/// The summary for stdout in `format`.
fn text(done: &Analysis, manifest_path: &Path, dir: &Path, format: Format) -> anyhow::Result<String> {
    let Analysis { summaries, measured, failures, black_level_warning, seconds, .. } = done;
    let seconds = *seconds;
    let line = summary_line(done);
    Ok(match format {
        Format::Csv => {
            // One row a configuration, the run's facts repeated on each.
            let rows: Vec<serde_json::Value> = summaries
                .iter()
                .map(|c| {
                    let mut v = serde_json::json!({
                        "uwllf_version": env!("CARGO_PKG_VERSION"),
                        "manifest": manifest_path.display().to_string(),
                        "analysed": measured.len(),
                        "failed": failures.len(),
                        "output_dir": dir.display().to_string(),
                    });
                    if let (Some(o), Ok(serde_json::Value::Object(c))) =
                        (v.as_object_mut(), serde_json::to_value(c))
                    {
                        o.extend(c);
                    }
                    v
                })
                .collect();
            let mut text = String::new();
            for (k, row) in rows.iter().enumerate() {
                let csv = output::json_csv(row)?;
                text.push_str(if k == 0 { &csv } else { csv.split_once('\n').map_or("", |(_, rest)| rest) });
            }
            if rows.is_empty() {
                text = output::json_csv(&serde_json::json!({
                    "uwllf_version": env!("CARGO_PKG_VERSION"),
                    "manifest": manifest_path.display().to_string(),
                    "analysed": measured.len(),
                    "failed": failures.len(),
                    "output_dir": dir.display().to_string(),
                }))?;
            }
            text
        }
        Format::Json => {
            serde_json::to_string_pretty(&serde_json::json!({
                "uwllf_version": env!("CARGO_PKG_VERSION"),
                "manifest": manifest_path.display().to_string(),
                "analysed": measured.len(),
                "failed": failures.len(),
                "seconds": seconds,
                "output_dir": dir.display().to_string(),
                "warnings": black_level_warning.iter().collect::<Vec<_>>(),
                "configurations": summaries,
            }))? + "\n"
        }
        Format::Table => {
            let rows: Vec<Vec<String>> = summaries
                .iter()
                .map(|s| {
                    vec![
                        num(100.0 * s.intensity_fraction),
                        num(s.divergence_deg),
                        opt_num(s.detection_distance_al),
                        opt_num(s.model_detection_distance_al),
                        opt_num(s.negative_contrast_until_m),
                    ]
                })
                .collect();
            output::column_table(
                &["intensity_%", "divergence_deg", "dd_al", "model_dd_al", "c_negative_until_m"],
                &rows,
            ) + &format!("{line} in {seconds:.1} s; report: {}\n", dir.join("report.html").display())
        }
    })
}
