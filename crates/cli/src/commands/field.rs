//! `uwllf field`: `E_Tsum` and `C` over the x–z plane (Eq. 1–2 as a field, Figure 1).

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::Context;
use rayon::prelude::*;
use uwllf_model::{FieldGrid, FieldMethod, FieldPoint, Fill};
use uwllf_optics::{Level, Vec3};

use crate::args::FieldArgs;
use crate::output::{self, Format, num};
use crate::progress::Bar;
use crate::staging::Staging;

pub fn run(a: &FieldArgs) -> anyhow::Result<ExitCode> {
    let (loaded, model) = super::load_with(a.scenario.as_deref(), a.spread, a.scattering)?;
    let z = a.z_m.unwrap_or((0.1, model.options().detection.max_range_m().min(12.0)));
    let planes = a.y_planes.clone().map_or_else(|| vec![a.y_m], |p| p.0);
    let grids: Vec<FieldGrid> = planes
        .iter()
        .map(|&y| FieldGrid::new(a.x_m, z, y, a.resolution))
        .collect::<Result<_, _>>()
        .context("the field grid (--x-m, --z-m, --y-m, --y-planes, --resolution)")?;
    let method = if a.exact { FieldMethod::Exact } else { FieldMethod::polar_for(a.resolution) };
    let fill = if a.exact || a.every_point { Fill::EveryPoint } else { Fill::DEFAULT };
    let mut staging = Staging::begin(&a.output_dir, "field", a.force.force)?;
    let start = std::time::Instant::now();
    let mut fields = Vec::with_capacity(grids.len());
    for (k, grid) in grids.iter().enumerate() {
        let bar = Bar::new(&format!("plane {}/{}", k + 1, grids.len()), crate::progress::quiet());
        fields.push(model.field(grid, method, fill, &bar)?);
        bar.finish();
    }
    let seconds = start.elapsed().as_secs_f64();

    let mut csv = String::from("x_m,y_m,z_m,range_m,range_al,layer,dominant_level,e_tsum_lx");
    for l in Level::ALL {
        write!(csv, ",e_{}_lx", l.name().to_lowercase())?;
    }
    csv.push_str(",target_luminance_cd_m2,path_luminance_cd_m2,background_luminance_cd_m2,contrast\n");
    let nx = grids[0].xs_m.len();
    let missing = fields.iter().map(|f| f.points.iter().filter(|p| p.is_none()).count()).sum::<usize>();
    let evaluated = fields.iter().map(|f| f.evaluated).sum::<usize>();
    let points = grids.iter().map(FieldGrid::len).sum::<usize>();
    // Rows formatted in parallel, in blocks (the formatting of 16 numbers a point is most of
    // the writing's time); the blocks keep the grid's order.
    let range_al = |r: f64| model.scene().water.range_al(r);
    for field in &fields {
        let grid = &field.grid;
        let blocks: Vec<String> = field
            .points
            .par_chunks(CSV_BLOCK)
            .enumerate()
            .map(|(b, block)| {
                let mut out = String::with_capacity(block.len() * 220);
                for (i, p) in block.iter().enumerate() {
                    let idx = b * CSV_BLOCK + i;
                    field_row(&mut out, grid.point(idx % nx, idx / nx), range_al, p.as_ref());
                }
                out
            })
            .collect();
        blocks.iter().for_each(|b| csv.push_str(b));
    }
    staging.write("field.csv", csv.as_bytes())?;
    // The maps: the plane nearest y = 0.
    let field =
        fields.iter().min_by(|a, b| a.grid.y_m.abs().total_cmp(&b.grid.y_m.abs())).expect("one plane");
    let grid = &field.grid;
    let figures = crate::figures::field_figures(&model, field)?;
    let mut report = uwllf_report::Report::new(&format!("uwllf field — {}", loaded.resolved.name));
    report.paragraph(
        "The layered light field as a field (paper Eq. 1-2, cf. paper Fig. 1): at each point of the x-z plane a small \
         Lambertian patch faces the camera; E_Tsum is the illuminance it sends to the camera, C its apparent contrast \
         along the line of sight through it.",
    );
    for f in &figures {
        staging.write(&format!("plots/{}.svg", f.name), f.svg.as_bytes())?;
        staging.write(&format!("plots/{}.png", f.name), &f.png)?;
        report.figure(&f.svg, &f.caption);
    }
    staging.write("report.html", report.to_html().as_bytes())?;
    let dir = staging.commit()?;

    let method_text = match field.method {
        FieldMethod::Exact => "exact".to_string(),
        FieldMethod::Polar { directions, radii } if planes.len() > 1 => {
            format!("polar at y = 0 ({directions} rays × {radii} ranges), exact elsewhere")
        }
        FieldMethod::Polar { directions, radii } => format!("polar ({directions} rays × {radii} ranges)"),
    };
    let summary = serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "scenario_name": loaded.resolved.name,
        "points": points,
        "planes_y_m": planes,
        "columns": nx,
        "rows": grid.zs_m.len(),
        "x_m": [grid.xs_m[0], grid.xs_m[nx - 1]],
        "z_m": [grid.zs_m[0], grid.zs_m[grid.zs_m.len() - 1]],
        "y_m": grid.y_m,
        "method": method_text,
        "points_without_value": missing,
        "points_evaluated": evaluated,
        "compute_seconds": seconds,
        "output_dir": dir.display().to_string(),
        "warnings": model.warnings().iter().map(ToString::to_string).collect::<Vec<_>>(),
    });
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&summary)? + "\n",
        Format::Csv => output::json_csv(&serde_json::to_value(&summary)?)?,
        Format::Table => {
            super::print_warnings(&model.warnings().iter().map(ToString::to_string).collect::<Vec<_>>());
            output::key_value_table(&[
                ("scenario".into(), loaded.resolved.name.clone()),
                (
                    "grid".into(),
                    format!(
                        "{nx} × {} points, x {} to {} m, z {} to {} m, y = {} m",
                        grid.zs_m.len(),
                        num(a.x_m.0),
                        num(a.x_m.1),
                        num(z.0),
                        num(z.1),
                        planes.iter().map(|&y| num(y)).collect::<Vec<_>>().join(", ")
                    ),
                ),
                ("method".into(), method_text),
                ("computed in".into(), format!("{seconds:.3} s")),
                ("points without a value".into(), missing.to_string()),
                (
                    "points evaluated".into(),
                    if evaluated == points {
                        format!("{evaluated} (all)")
                    } else {
                        format!("{evaluated} (the others interpolated where the light does not bend)")
                    },
                ),
                ("written".into(), format!("{}/field.csv, plots/, report.html", dir.display())),
            ])
        }
    };
    output::emit(&text, None)?;
    Ok(ExitCode::SUCCESS)
}

/// Points a block of `field.csv` rows formatted together.
const CSV_BLOCK: usize = 4096;

/// One row of `field.csv`: the point, its range, and the field there (empty where none).
fn field_row(out: &mut String, at: Vec3, range_al: impl Fn(f64) -> f64, p: Option<&FieldPoint>) {
    let range = at.length();
    // Writing to a String cannot fail.
    let _ = write!(out, "{},{},{},{},{}", at.x, at.y, at.z, range, range_al(range));
    match p {
        None => out.push_str(",,,,,,,,,,,,\n"),
        Some(p) => {
            let _ = write!(out, ",{},{},{}", p.layer.name(), p.dominant_level().name(), p.e_tsum_lx.total());
            for (_, v) in p.e_tsum_lx.iter() {
                let _ = write!(out, ",{v}");
            }
            let _ = write!(out, ",{},{},{},", p.target_luminance, p.path_luminance, p.background_luminance);
            if let Some(c) = p.contrast {
                let _ = write!(out, "{c}");
            }
            out.push('\n');
        }
    }
}
