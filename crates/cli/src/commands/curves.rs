//! `uwllf experiment curves`: the arguments as a [`CurvesRequest`], the run
//! ([`uwllf_workflow::experiment::curves`]; docs/model.md §9 "Curves without images") and its
//! summary on stdout.

use std::process::ExitCode;

use serde::Serialize;
use uwllf_workflow::experiment::curves::{self, ConfigRow, Curves, CurvesRequest, Effort};
use uwllf_workflow::geometry::GeometryOptions;
use uwllf_workflow::transport::TransportOptions;

use crate::args::{CurvesArgs, EngineArg};
use crate::output::{self, Format, num, opt_num};
use crate::progress::Stages;
use crate::scenario::Loaded;

pub fn run(a: &CurvesArgs) -> anyhow::Result<ExitCode> {
    let (loaded, _) = super::load_with(a.scenario.as_deref(), a.spread, a.scattering)?;
    let plan = uwllf_workflow::experiment::plan(&a.plan)?;
    let effort = Effort::new(a.samples, a.target_se, a.target_se_abs, a.max_paths)?;
    let request = CurvesRequest {
        loaded: &loaded,
        plan_name: a.plan.clone(),
        plan,
        engine: a.engine.engine(),
        effort,
        transport: TransportOptions::from(&a.transport),
        geometry: GeometryOptions::from(&a.geometry),
        output_dir: a.output_dir.clone(),
        force: a.force.force,
    };
    let run = curves::curves(&request, &Stages)?;
    for (p, e) in &run.failed {
        eprintln!("error: divergence {}°: {e}", num(*p));
    }
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&run.summary)? + "\n",
        Format::Csv => output::csv_text(
            &run.configurations.iter().map(|c| ConfigCsv::of(c, a.engine)).collect::<Vec<_>>(),
        )?,
        Format::Table => table(a, &loaded, &run),
    };
    output::emit(&text, None)?;
    Ok(if run.failed.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(2) })
}

/// A configuration as a CSV row (`--format csv` on stdout).
#[derive(Serialize)]
struct ConfigCsv {
    uwllf_version: &'static str,
    engine: &'static str,
    intensity_fraction: f64,
    divergence_deg: f64,
    detection_distance_m: Option<f64>,
    detection_distance_low_m: Option<f64>,
    detection_distance_high_m: Option<f64>,
    beyond_last_distance: bool,
    dof_m: f64,
    dof_intervals_m: String,
    negative_contrast_until_m: Option<f64>,
}

impl ConfigCsv {
    fn of(c: &ConfigRow, engine: EngineArg) -> Self {
        ConfigCsv {
            uwllf_version: env!("CARGO_PKG_VERSION"),
            engine: engine.name(),
            intensity_fraction: c.intensity_fraction,
            divergence_deg: c.divergence_deg,
            detection_distance_m: c.detection_distance_m,
            detection_distance_low_m: c.detection_distance_low_m,
            detection_distance_high_m: c.detection_distance_high_m,
            beyond_last_distance: c.beyond_last_distance,
            dof_m: c.dof_m,
            dof_intervals_m: intervals(&c.dof_intervals_m),
            negative_contrast_until_m: c.negative_contrast_until_m,
        }
    }
}

fn intervals(v: &[[f64; 2]]) -> String {
    v.iter().map(|[a, b]| format!("{}-{}", num(*a), num(*b))).collect::<Vec<_>>().join(" ")
}

/// The summary for people: one line a configuration.
fn table(a: &CurvesArgs, loaded: &Loaded, results: &Curves) -> String {
    let wall = results.wall_s;
    let mc = a.engine == EngineArg::Montecarlo;
    let rows: Vec<Vec<String>> = results
        .configurations
        .iter()
        .map(|c| {
            let dd = match (c.detection_distance_m, c.beyond_last_distance) {
                (Some(d), true) => format!("≥ {}", num(d)),
                (d, _) => opt_num(d),
            };
            vec![
                num(100.0 * c.intensity_fraction),
                num(c.divergence_deg),
                dd,
                if mc {
                    format!(
                        "{} … {}",
                        opt_num(c.detection_distance_low_m),
                        opt_num(c.detection_distance_high_m)
                    )
                } else {
                    "-".into()
                },
                opt_num(c.detection_distance_al),
                num(c.dof_m),
                opt_num(c.negative_contrast_until_m),
            ]
        })
        .collect();
    let header = ["intensity_%", "divergence_deg", "dd_m", "dd_±2σ_m", "dd_al", "dof_m", "negative_until_m"];
    let mut text = output::column_table(&header, &rows);
    let mut lines = vec![
        ("scenario".to_string(), loaded.resolved.name.clone()),
        (
            "engine".into(),
            if mc {
                "montecarlo (line of sight on the axis)".into()
            } else {
                format!("model ({})", loaded.resolved.options.scattering.name())
            },
        ),
        ("points".into(), format!("{} in {wall:.1} s", results.points.len())),
    ];
    if mc {
        let unmet = results.points.iter().filter(|p| p.target_met == Some(false)).count();
        lines.push(("resumed solutions".into(), results.resumed.to_string()));
        if results.points.iter().any(|p| p.target_se.is_some()) {
            lines.push(("short of --target-se".into(), format!("{unmet} (stopped at --max-paths)")));
        }
    }
    lines.push(("failed divergences".into(), results.failed.len().to_string()));
    lines.push(("written".into(), a.output_dir.join(curves::CSV).display().to_string()));
    text.push_str(&output::key_value_table(&lines));
    text
}
