//! `uwllf model`: Eq. 1–7 at one range, at a point, or along a curve.

use std::process::ExitCode;

use anyhow::Context;
use uwllf_optics::Vec3;

use crate::args::ModelArgs;
use crate::output::{self, Format, num};
use crate::record::{EvaluationRecord, WithProvenance};

/// Most points a curve may have.
const MAX_CURVE_POINTS: f64 = 1e6;

pub fn run(a: &ModelArgs) -> anyhow::Result<ExitCode> {
    if let Some(o) = &a.common.output {
        output::check_overwrite(o, a.common.force.force)?;
    }
    let (loaded, model) = super::load_in_pool(&a.common, &a.pool)?;
    let water = &loaded.resolved.scene.water;
    let text = if let Some(from) = a.from_m {
        let (to, step) = (a.to_m.expect("clap requires --to-m"), a.step_m.expect("clap requires --step-m"));
        let ranges = curve_ranges(from, to, step)?;
        let evals = model.curve(&ranges).context("evaluating the curve")?;
        let records: Vec<EvaluationRecord> = evals.iter().map(|e| EvaluationRecord::new(e, &model)).collect();
        curve_text(&records, &loaded, a.common.format)?
    } else {
        let e = if let Some(p) = a.point {
            let [x, y, z] = p;
            anyhow::ensure!(
                z >= 0.0,
                "--point {x},{y},{z}: the point is behind the camera (z < 0 m); the camera looks \
                 along +z, so give z >= 0"
            );
            model.evaluate_point(Vec3::from_array(p))
        } else {
            let r = match (a.range_m, a.range_al) {
                (Some(m), _) => m,
                (None, Some(al)) => {
                    anyhow::ensure!(
                        al.is_finite() && al > 0.0,
                        "--range-al must be positive and finite, got {al} AL"
                    );
                    water.range_m(al)
                }
                (None, None) => loaded.resolved.scene.target.range_m(),
            };
            model.evaluate_range(r)
        }
        .context("evaluating the model")?;
        let record = EvaluationRecord::new(&e, &model);
        single_text(&record, &loaded, a.common.format)?
    };
    output::emit(&text, a.common.output.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// `from, from + step, …, to` (to included when it falls on the grid, to 1e-9 of a step).
fn curve_ranges(from: f64, to: f64, step: f64) -> anyhow::Result<Vec<f64>> {
    anyhow::ensure!(from.is_finite() && from > 0.0, "--from-m must be positive and finite, got {from} m");
    anyhow::ensure!(
        to.is_finite() && to >= from,
        "--to-m must be finite and at least --from-m ({from} m), got {to} m"
    );
    anyhow::ensure!(step.is_finite() && step > 0.0, "--step-m must be positive and finite, got {step} m");
    let n = ((to - from) / step + 1e-9).floor() + 1.0;
    anyhow::ensure!(
        n <= MAX_CURVE_POINTS,
        "--from-m {from} --to-m {to} --step-m {step} gives {n} points, more than {MAX_CURVE_POINTS}"
    );
    Ok((0..n as usize).map(|i| from + i as f64 * step).collect())
}

fn single_text(
    r: &EvaluationRecord,
    loaded: &crate::scenario::Loaded,
    format: Format,
) -> anyhow::Result<String> {
    Ok(match format {
        Format::Json => {
            let doc = WithProvenance {
                provenance: super::provenance(loaded),
                record: r,
                scenario: Some(&loaded.resolved.filled),
            };
            serde_json::to_string_pretty(&doc)? + "\n"
        }
        Format::Csv => output::csv_text(&[r.csv_row()])?,
        Format::Table => {
            super::print_warnings(&r.warnings);
            let mut rows = vec![
                ("scenario".to_string(), loaded.resolved.name.clone()),
                ("range".into(), format!("{} m = {} AL ({})", num(r.range_m), num(r.range_al), r.layer)),
                (
                    "point".into(),
                    format!("({}, {}, {}) m", num(r.point_m[0]), num(r.point_m[1]), num(r.point_m[2])),
                ),
                ("E_Rd (direct)".into(), format!("{} lx", num(r.e_rd_lx))),
                ("E_Rs (scattered)".into(), format!("{} lx", num(r.e_rs_lx))),
                ("E_Rsum".into(), format!("{} lx", num(r.e_rsum_lx))),
                ("target luminance L_T".into(), format!("{} cd/m²", num(r.target_luminance_cd_m2))),
                ("path luminance L(0,r0)".into(), format!("{} cd/m²", num(r.path_luminance_cd_m2))),
                ("background L(0,r2)".into(), format!("{} cd/m²", num(r.background_luminance_cd_m2))),
                ("contrast C".into(), r.contrast.map_or("undefined".into(), num)),
                (
                    "detectable".into(),
                    format!("{} (energy {}, contrast {})", r.detectable, ok(r.energy_ok), ok(r.contrast_ok)),
                ),
                ("imaging".into(), r.imaging.to_string()),
            ];
            for (level, l) in &r.per_level {
                rows.push((
                    format!("  {level}"),
                    format!(
                        "E_Rsum {} lx, L_T {} cd/m², L_path {} cd/m², L_B {} cd/m²",
                        num(l.e_rsum_lx),
                        num(l.target_luminance_cd_m2),
                        num(l.path_luminance_cd_m2),
                        num(l.background_luminance_cd_m2)
                    ),
                ));
            }
            output::key_value_table(&rows)
        }
    })
}

fn ok(b: bool) -> &'static str {
    if b { "met" } else { "not met" }
}

fn curve_text(
    records: &[EvaluationRecord],
    loaded: &crate::scenario::Loaded,
    format: Format,
) -> anyhow::Result<String> {
    Ok(match format {
        Format::Json => {
            let mut s = String::new();
            for r in records {
                let line =
                    WithProvenance { provenance: super::provenance(loaded), record: r, scenario: None };
                s += &serde_json::to_string(&line)?;
                s.push('\n');
            }
            s
        }
        Format::Csv => output::csv_text(&records.iter().map(EvaluationRecord::csv_row).collect::<Vec<_>>())?,
        Format::Table => {
            if let Some(first) = records.first() {
                super::print_warnings(&first.warnings);
            }
            let header = [
                "range_m",
                "range_al",
                "layer",
                "e_rsum_lx",
                "L_T_cd_m2",
                "L_path_cd_m2",
                "L_B_cd_m2",
                "contrast",
                "detectable",
            ];
            let rows: Vec<Vec<String>> = records
                .iter()
                .map(|r| {
                    vec![
                        num(r.range_m),
                        num(r.range_al),
                        r.layer.to_string(),
                        num(r.e_rsum_lx),
                        num(r.target_luminance_cd_m2),
                        num(r.path_luminance_cd_m2),
                        num(r.background_luminance_cd_m2),
                        r.contrast.map_or("-".into(), num),
                        r.detectable.to_string(),
                    ]
                })
                .collect();
            output::column_table(&header, &rows)
        }
    })
}
