//! `uwllf experiment simulate` and `uwllf experiment loop`: the arguments as a
//! [`SimulateRequest`], the run ([`uwllf_workflow::experiment::simulate`],
//! [`uwllf_workflow::experiment::closed_loop`]; docs/model.md §9) and its summary on stdout.

use std::process::ExitCode;

use anyhow::Context;
use uwllf_render::experiment::{Experiment, Plan};
use uwllf_workflow::experiment::closed_loop::{self, LoopRow};
use uwllf_workflow::experiment::simulate::{self, Luminance, Made, SimulateRequest};
use uwllf_workflow::experiment::transport::REGIONS_CSV;
use uwllf_workflow::imaging::ImagingRequest;

use crate::args::{EngineArg, ExperimentCommand, SimulateArgs};
use crate::output::{self, Format};
use crate::progress::Stages;

pub fn run(c: &ExperimentCommand) -> anyhow::Result<ExitCode> {
    match c {
        ExperimentCommand::Simulate(a) => simulate(a),
        ExperimentCommand::Analyze(a) => super::analyze::run(a),
        ExperimentCommand::Loop(a) => closed_loop(&a.simulate),
        ExperimentCommand::Curves(a) => super::curves::run(a),
        ExperimentCommand::Compare(a) => super::compare::run(a),
    }
}

/// What a simulation did.
struct Simulation {
    /// The summary as table rows.
    rows: Vec<(String, String)>,
    /// The summary as JSON.
    json: serde_json::Value,
    /// The plan run.
    plan: Plan,
    /// Every image succeeded.
    ok: bool,
    /// The run directory, held until the caller is done with it.
    _lock: uwllf_workflow::lock::RunLock,
}

/// Runs the simulation of `a`.
fn run_simulation(a: &SimulateArgs) -> anyhow::Result<Simulation> {
    let (loaded, _) = super::load_with(a.scenario.as_deref(), a.spread, a.scattering)?;
    let plan = uwllf_workflow::experiment::plan(&a.plan)?;
    let scene = loaded.resolved.scene.clone();
    let request = ImagingRequest::from(&a.imaging);
    let imaging = uwllf_workflow::imaging::imaging(&request, &scene)?;
    let experiment = Experiment {
        scene,
        options: loaded.resolved.options,
        source_index: loaded.resolved.design.source_index,
        board: imaging.board,
        pool: imaging.pool,
        settings: imaging.settings,
        sensor: imaging.sensor,
        image_ext: if a.tiff { "tif" } else { "png" },
    };
    let montecarlo = a.engine == EngineArg::Montecarlo;
    anyhow::ensure!(
        montecarlo || !a.regions_only,
        "--regions-only needs --engine montecarlo (the model's regions are exact: use `uwllf experiment curves --engine model`)"
    );
    anyhow::ensure!(montecarlo || a.paths.is_none(), "--paths needs --engine montecarlo");
    // The renderer's own approximations and sampling, which photon transport has no use for.
    for (set, flag) in [
        (
            a.imaging.forward_scatter.is_some(),
            "--forward-scatter (photon transport traces forward scattering itself)",
        ),
        (a.imaging.exact, "--exact (the renderer's path integrals)"),
        (
            a.imaging.samples != 1,
            "--samples (the renderer's anti-aliasing; transport paths go through jittered points of each pixel, --paths a pixel)",
        ),
    ] {
        anyhow::ensure!(!(montecarlo && set), "--engine montecarlo takes no {flag}");
    }
    let trace = uwllf_montecarlo::TraceSettings::new(a.max_scatter, uwllf_montecarlo::Strategies::default())
        .context("--max-scatter")?;
    let luminance = match (montecarlo, a.regions_only) {
        (false, _) => Luminance::Model,
        (true, false) => Luminance::MonteCarlo { trace, paths: a.paths },
        (true, true) => Luminance::Regions {
            trace,
            effort: uwllf_workflow::regions::effort("--paths", a.paths, a.target_error, a.max_paths)?,
        },
    };
    let shaping = simulate::shaping(&loaded, &plan, a.imaging.seed, &request, &experiment.settings, a.tiff);
    let run = simulate::simulate(
        SimulateRequest {
            plan,
            experiment,
            seed: a.imaging.seed,
            luminance,
            shaping,
            output_dir: a.output_dir.clone(),
            force: a.force.force,
        },
        &Stages,
    )?;
    let seconds = run.seconds;
    let ok = run.ok();
    let (rows, json) = match &run.made {
        Made::Images(summary) => {
            let total = summary.rendered + summary.skipped + summary.failed.len();
            let json = serde_json::json!({
                "uwllf_version": env!("CARGO_PKG_VERSION"),
                "scenario_name": loaded.resolved.name,
                "plan": a.plan,
                "images": total,
                "rendered": summary.rendered,
                "skipped": summary.skipped,
                "failed": summary.failed.len(),
                "seconds": seconds,
                "output_dir": a.output_dir.display().to_string(),
                "manifest": a.output_dir.join("manifest.csv").display().to_string(),
                "seed": a.imaging.seed,
            });
            let rows = vec![
                ("scenario".into(), loaded.resolved.name.clone()),
                ("plan".into(), format!("{} ({total} images)", a.plan)),
                ("rendered".into(), format!("{} in {seconds:.1} s", summary.rendered)),
                ("skipped (complete)".into(), summary.skipped.to_string()),
                ("failed".into(), summary.failed.len().to_string()),
                ("manifest".into(), a.output_dir.join("manifest.csv").display().to_string()),
            ];
            print_failed(&summary.failed);
            (rows, json)
        }
        Made::Regions(r) => {
            print_failed(&r.failed);
            let csv = a.output_dir.join(REGIONS_CSV);
            let json = serde_json::json!({
                "uwllf_version": env!("CARGO_PKG_VERSION"),
                "scenario_name": loaded.resolved.name,
                "plan": a.plan,
                "engine": "montecarlo",
                "regions_only": true,
                "images": r.rows.len() + r.failed.len(),
                "estimated": r.rows.len(),
                "solutions_traced": r.solved,
                "solutions_resumed": r.resumed,
                "failed": r.failed.len(),
                "seconds": seconds,
                "output_dir": a.output_dir.display().to_string(),
                "regions_csv": csv.display().to_string(),
                "seed": a.imaging.seed,
            });
            let rows = vec![
                ("scenario".into(), loaded.resolved.name.clone()),
                (
                    "plan".into(),
                    format!("{} ({} images, regions only)", a.plan, r.rows.len() + r.failed.len()),
                ),
                ("solutions".into(), format!("{} traced in {seconds:.1} s, {} resumed", r.solved, r.resumed)),
                ("failed".into(), r.failed.len().to_string()),
                ("regions".into(), csv.display().to_string()),
            ];
            (rows, json)
        }
    };
    Ok(Simulation { rows, json, plan: run.plan, ok, _lock: run.lock })
}

/// Prints the items that failed, one line each, to stderr.
fn print_failed(failed: &[(uwllf_render::experiment::Item, String)]) {
    for (item, e) in failed {
        eprintln!(
            "error: image {} ({} m, {}, {}°): {e}",
            item.index, item.distance_m, item.intensity_fraction, item.divergence_deg
        );
    }
}

fn simulate(a: &SimulateArgs) -> anyhow::Result<ExitCode> {
    let Simulation { rows, json, ok, .. } = run_simulation(a)?;
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&json)? + "\n",
        Format::Csv => output::json_csv(&json)?,
        Format::Table => output::key_value_table(&rows),
    };
    output::emit(&text, None)?;
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(2) })
}

/// Simulate, analyse with the same scenario, and hold each configuration's measured detection
/// distance against the model's ([`closed_loop::judge`]).
fn closed_loop(a: &SimulateArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(!a.regions_only, "--regions-only makes no images for the loop to analyse");
    let Simulation { plan, ok, _lock, .. } = run_simulation(a)?;
    if !ok {
        return Ok(ExitCode::from(2));
    }
    let loaded = crate::scenario::load(a.scenario.as_deref())?;
    let dir = a.output_dir.join("analysis");
    // The manifest's black_level_dn column: the sensor's.
    let measure = uwllf_workflow::experiment::analyze::AnalyzeOptions {
        ring_px: a.imaging.ring_px,
        ..Default::default()
    };
    let (done, code) = super::analyze::analyze(
        &a.output_dir.join("manifest.csv"),
        &dir,
        Some(&loaded),
        measure,
        a.force.force,
    )?;
    super::analyze::print_failed(&done, &dir);
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }
    let verdict = closed_loop::judge(&plan, &loaded, &done)?;
    let (all, step, threshold, n, reasons) = (
        verdict.agree,
        verdict.step_m,
        verdict.noise_threshold_sigma,
        verdict.images_judged,
        &verdict.reasons,
    );
    let rows: Vec<Vec<String>> = verdict.rows.iter().map(row_cells).collect();
    for r in reasons {
        eprintln!("closed loop fails: {r}");
    }
    const COLUMNS: [&str; 8] = [
        "intensity_%",
        "divergence_deg",
        "measured_dd_m",
        "model_dd_m",
        "model_at_plan_dd_m",
        "median_contrast_deviation_%",
        "images_within_3_stderr",
        "dd_within_step",
    ];
    let records = || -> Vec<serde_json::Map<String, serde_json::Value>> {
        rows.iter()
            .map(|r| {
                let mut o = serde_json::Map::new();
                o.insert("uwllf_version".into(), env!("CARGO_PKG_VERSION").into());
                for (k, v) in COLUMNS.iter().zip(r) {
                    o.insert(k.to_string(), v.clone().into());
                }
                o.insert("agree".into(), all.into());
                o
            })
            .collect()
    };
    let text = match a.format {
        Format::Csv => {
            let header: Vec<&str> = ["uwllf_version"].into_iter().chain(COLUMNS).chain(["agree"]).collect();
            let mut text = output::csv_record(&header);
            for r in records() {
                let cells: Vec<String> = header
                    .iter()
                    .map(|k| match &r[*k] {
                        serde_json::Value::String(s) => s.clone(),
                        v => v.to_string(),
                    })
                    .collect();
                text.push_str(&output::csv_record(&cells));
            }
            text
        }
        Format::Json => {
            serde_json::to_string_pretty(&serde_json::json!({
                "uwllf_version": env!("CARGO_PKG_VERSION"),
                "agree": all,
                "step_m": step,
                "noise_threshold_sigma": threshold,
                "images_judged": n,
                "reasons": reasons,
                "configurations": records(),
                "report": dir.join("report.html").display().to_string(),
            }))? + "\n"
        }
        Format::Table => table_text(&COLUMNS, &rows, step, &dir, threshold, n, reasons),
    };
    output::emit(&text, None)?;
    Ok(if all { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// A configuration's verdict as the table's cells.
fn row_cells(r: &LoopRow) -> Vec<String> {
    use crate::output::{num, opt_num};
    vec![
        num(100.0 * r.intensity_fraction),
        num(r.divergence_deg),
        opt_num(r.measured_dd_m),
        opt_num(r.model_dd_m),
        opt_num(r.model_at_plan_dd_m),
        opt_num(r.median_contrast_deviation.map(|m| 100.0 * m)),
        format!("{}/{}", r.images_within_3_stderr, r.images_judged),
        if r.dd_within_step { "yes".into() } else { "NO".into() },
    ]
}

/// The closed loop's table and its explanation.
fn table_text(
    columns: &[&str],
    rows: &[Vec<String>],
    step: f64,
    dir: &std::path::Path,
    threshold: f64,
    n: usize,
    reasons: &[String],
) -> String {
    crate::output::column_table(columns, rows)
        + &format!(
            "closed loop: {} of {} configurations agree within one distance step ({} m); report {}\n\
         images_within_3_stderr: measured contrast against each image's noise-free scene contrast\n\
         (the loop fails only when an image lies beyond {}σ, the Bonferroni threshold for {} images);\n\
         median_contrast_deviation_%: the board's average against the model's on-axis point target\n\
         (a beam narrower than the board lights only part of it)\n",
            rows.iter().filter(|r| r[7] == "yes").count(),
            rows.len(),
            crate::output::num(step),
            dir.join("report.html").display(),
            crate::output::num(threshold),
            n
        )
        + &reasons.iter().map(|r| format!("fails: {r}\n")).collect::<String>()
}
