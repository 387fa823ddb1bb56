//! The plots shared by the workflows' reports: data from the libraries turned into
//! `uwllf-report` plots — the field maps of a scene over the x–z plane (the paper's Figure 1,
//! computed; docs/model.md §2), the detection scan's ranges, the signed contrast on a log axis.
//! The design report's own figures are [`crate::design::figures`].

use uwllf_model::{Field, FieldGrid, FieldMethod, Fill, Model, Progress};
use uwllf_report::{Contour, Plot, Series, SeriesKind, Style};

use crate::error::Result;
use uwllf_report::num;

pub use uwllf_report::{Figure, PLOT_SIZE, empty_line, render_figure, render_figure_sized};

/// Size of a map of the x–z plane [px]: taller than [`PLOT_SIZE`], for its legend below it
/// (the layered map's eight rows).
pub const PLANE_SIZE: (u32, u32) = (900, 700);

/// [`PLANE_SIZE`] for a map with a legend of three or four rows.
const PLANE_SIZE_SHORT_LEGEND: (u32, u32) = (900, 590);

/// The ranges of `m`'s detection scan, ending before a backdrop as [`Model::detect`] does.
pub fn scan_ranges(m: &Model) -> Vec<f64> {
    let limit = m.scene().backdrop.map_or(f64::INFINITY, |b| b.range_m() * (1.0 - 1e-9));
    m.options().detection.ranges(limit)
}

/// One series of a line plot.
pub fn line(label: &str, xs: Vec<f64>, ys: Vec<f64>, color: usize, kind: SeriesKind) -> Series {
    Series { label: label.into(), xs, ys, errs: None, style: Style { color, kind } }
}

/// The field of the design report and of `uwllf field` by default: 2.5 m either side of the
/// axis, 0.1 m to the end of the detection scan (at most 12 m), shared rays.
pub fn default_field(model: &Model, progress: &dyn Progress) -> Result<Field> {
    let z1 = model.options().detection.max_range_m().min(12.0);
    let grid = FieldGrid::new((-2.5, 2.5), (0.1, z1), 0.0, (200, 240))?;
    Ok(model.field(&grid, FieldMethod::Polar { directions: 400, radii: 480 }, Fill::DEFAULT, progress)?)
}

/// The field maps of `model`: `E_Tsum` (log) and `|C|` over the x–z plane at equal scale,
/// with the level boundaries and the beams ([`crate::layered`]'s layout).
/// `whose` names the sources in the captions.
pub fn field_maps(model: &Model, field: &Field, whose: &str) -> Result<Vec<Figure>> {
    let (lines, notes) = crate::layered::overlays(model, &field.grid, &|_| true);
    let t = model.options().thresholds;
    let unlit = crate::layered::field_unlit(field);
    let map = |title: &str, label: &str, values: Vec<f64>| {
        let mut m = crate::layered::plane_map(&field.grid, title, label, &values);
        m.log_color = true;
        m.overlays = lines.clone();
        m.annotations = notes.clone();
        m.gaps = Some(crate::layered::unlit_gaps(&field.grid, &unlit));
        m
    };
    let energy: Vec<f64> = field.points.iter().map(|p| p.map_or(f64::NAN, |p| p.e_tsum_lx.total())).collect();
    let mut e = map("E_Tsum: illuminance received from a patch at (x, 0, z) (Eq. 1)", "E_Tsum [lx]", energy);
    e.contours.push(Contour {
        level: t.energy_lx(),
        label: format!("E_th = {} lx", num(t.energy_lx())),
        color: 0,
    });
    let contrast: Vec<f64> =
        field.points.iter().map(|p| p.and_then(|p| p.contrast).map_or(f64::NAN, f64::abs)).collect();
    let mut c = map("|C|: apparent contrast of a patch at (x, 0, z) (Eq. 2)", "|C|", contrast);
    c.contours.push(Contour {
        level: t.contrast(),
        label: format!("|C| = C_th = {}", num(t.contrast())),
        color: 0,
    });
    let method = match field.method {
        FieldMethod::Exact => "every point on its own line of sight".to_string(),
        FieldMethod::Polar { directions, radii } => format!("{directions} shared rays × {radii} ranges"),
    };
    // The two maps render at once (most of a map's time is its PNG).
    let (energy, contrast) = rayon::join(
        || {
            render_figure_sized(
                "field-energy",
                &format!(
                    "E_Tsum of {whose} over the x–z plane at equal scale, log colour, with the E_th contour (cf. \
                     paper Fig. 1); black arcs: level boundaries; lines: beam edges projected on the plane, in their \
                     level's colour; dark grey: unlit ({method})."
                ),
                Plot::Heat(e),
                PLANE_SIZE_SHORT_LEGEND,
            )
        },
        || {
            render_figure_sized(
                "field-contrast",
                &format!(
                    "|C| of {whose} over the x–z plane at equal scale, log colour, with the C_th contour; dark grey: \
                     unlit ({method})."
                ),
                Plot::Heat(c),
                PLANE_SIZE_SHORT_LEGEND,
            )
        },
    );
    Ok(vec![energy?, contrast?])
}

/// The field maps and the layered map of `model`'s own sources (`uwllf field`).
pub fn field_figures(model: &Model, field: &Field) -> Result<Vec<Figure>> {
    let whose = "the scenario's light sources";
    let (layered, maps) = rayon::join(
        || crate::layered::figure(model, &crate::layered::LightMap::new(model, field.grid.clone()), whose),
        || field_maps(model, field, whose),
    );
    let mut figures = vec![layered?];
    figures.extend(maps?);
    Ok(figures)
}

/// `C` on a log axis of `|C|` with its sign shown: solid where `C > 0`, dashed where `C < 0`
/// (a crossing of the thresholds `±C_th` is then one line `|C| = C_th`).
/// A sign that never occurs has no series (and no legend entry).
pub fn signed_contrast(xs: &[f64], cs: &[f64], color: usize) -> Vec<Series> {
    let part = |keep: fn(f64) -> bool| -> Vec<f64> {
        cs.iter().map(|&c| if keep(c) { c.abs() } else { f64::NAN }).collect()
    };
    let (pos, neg) = (part(|c| c > 0.0), part(|c| c < 0.0));
    let mut out = Vec::new();
    if pos.iter().any(|c| c.is_finite()) {
        out.push(line("C > 0 (solid)", xs.to_vec(), pos, color, SeriesKind::Line));
    }
    if neg.iter().any(|c| c.is_finite()) {
        out.push(line("C < 0 (dashed: |C|)", xs.to_vec(), neg, color + 1, SeriesKind::Dashed));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sign_that_never_occurs_has_no_series() {
        let xs = [1.0, 2.0, 3.0];
        let both = signed_contrast(&xs, &[-0.5, 0.2, 0.3], 0);
        assert_eq!(both.len(), 2);
        assert!(both[0].ys[0].is_nan() && both[0].ys[1] == 0.2);
        assert!(both[1].ys[0] == 0.5 && both[1].ys[1].is_nan());
        assert_eq!(signed_contrast(&xs, &[0.1, 0.2, f64::NAN], 0).len(), 1);
    }
}
