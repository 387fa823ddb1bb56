//! `uwllf detect`: detection distance, its limit and the depth of field (docs/model.md §7).

use std::process::ExitCode;

use anyhow::Context;

use crate::args::DetectArgs;
use crate::output::{self, Format, num, opt_num};
use crate::record::{DetectionRecord, WithProvenance};

pub fn run(a: &DetectArgs) -> anyhow::Result<ExitCode> {
    if let Some(o) = &a.common.output {
        output::check_overwrite(o, a.common.force.force)?;
    }
    let (loaded, model) = super::load_in_pool(&a.common, &a.pool)?;
    let d = model.detect().context("running the detection scan")?;
    let r = DetectionRecord::new(&d, &model);
    let text = match a.common.format {
        Format::Json => {
            let doc = WithProvenance {
                provenance: super::provenance(&loaded),
                record: &r,
                scenario: Some(&loaded.resolved.filled),
            };
            serde_json::to_string_pretty(&doc)? + "\n"
        }
        Format::Csv => {
            #[derive(serde::Serialize)]
            struct Row<'a> {
                detection_distance_m: Option<f64>,
                detection_distance_al: Option<f64>,
                limited_by: &'a str,
                dof_intervals_m: String,
                full_dof: bool,
                energy_limit_m: Option<f64>,
                negative_contrast_until_m: Option<f64>,
                warnings: String,
            }
            output::csv_text(&[Row {
                detection_distance_m: r.detection_distance_m,
                detection_distance_al: r.detection_distance_al,
                limited_by: r.limited_by,
                dof_intervals_m: intervals(&r.dof_intervals_m),
                full_dof: r.full_dof,
                energy_limit_m: r.energy_limit_m,
                negative_contrast_until_m: r.negative_contrast_until_m,
                warnings: r.warnings.join("; "),
            }])?
        }
        Format::Table => {
            super::print_warnings(&r.warnings);
            let dd = match (r.detection_distance_m, r.detection_distance_al) {
                (Some(m), Some(al)) => {
                    format!("{} m = {} AL (c_ref {} /m)", num(m), num(al), num(r.c_ref_per_m))
                }
                _ => "not detectable".into(),
            };
            output::key_value_table(&[
                ("scenario".into(), loaded.resolved.name.clone()),
                ("detection distance".into(), dd),
                ("limited by".into(), r.limited_by.into()),
                ("depth of field".into(), intervals(&r.dof_intervals_m)),
                ("full DOF".into(), r.full_dof.to_string()),
                ("energy limit".into(), format!("{} m", opt_num(r.energy_limit_m))),
                ("negative contrast until".into(), format!("{} m", opt_num(r.negative_contrast_until_m))),
                (
                    "thresholds".into(),
                    format!("E_th {} lx, C_th {}", num(r.energy_threshold_lx), num(r.contrast_threshold)),
                ),
                ("scan".into(), format!("{} m to {} m", num(r.near_range_m), num(r.max_range_m))),
            ])
        }
    };
    output::emit(&text, a.common.output.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

fn intervals(v: &[[f64; 2]]) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.iter().map(|[a, b]| format!("[{}, {}] m", num(*a), num(*b))).collect::<Vec<_>>().join(", ")
}
