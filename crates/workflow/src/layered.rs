//! The layered light field as a map (paper Section II-A, Figure 1; docs/model.md §2): the rig a
//! design belongs to, its five levels with their boundaries, each source's beam in its level's
//! colour, and at each point of the x–z plane the level whose sources light it most.
//!
//! A design sweeps one source, so a single-level scenario says nothing of the rest of the
//! rig. The design report therefore draws the designed source in context: among the
//! scenario's other levels when it has them, else in the RDLF place (the place of its own
//! level) of the standard multi-level rig, `scenarios/multi-level.toml`, in the design's water.

use rayon::prelude::*;
use uwllf_model::{Field, FieldGrid, Model, PerLevel};
use uwllf_optics::Level;
use uwllf_report::{Annotation, Gaps, Heatmap, Plot, Polyline, Rgb, palette_color};

use crate::error::{Error, Result};
use crate::figures::{Figure, PLANE_SIZE, render_figure_sized};
use uwllf_report::num;

/// The standard multi-level rig: LILF flood lamp, HCLF lens source, the paper's RDLF arrays,
/// PPLF pulsed source (paper Fig. 1-2).
const STANDARD_RIG: &str = include_str!("../../../scenarios/multi-level.toml");

/// The colour of points no source lights (`E_Tsum = 0`): dark, as the water there is.
pub const UNLIT: Rgb = (0x4A, 0x4A, 0x4A);

/// A rig to draw and what it is.
pub struct Rig<'a> {
    /// The rig's model (the design's water, camera, target and options): the design's own
    /// when its sources are the rig.
    pub model: std::borrow::Cow<'a, Model>,
    /// What the rig is, for a caption.
    pub what: String,
}

/// The rig the design's model `design` belongs to: its own sources when they serve more than
/// one level, else the standard multi-level rig with the design's sources in the place of
/// that rig's sources of their level.
pub fn in_context(design: &Model) -> Result<Rig<'_>> {
    let scene = design.scene();
    let level = scene.sources[0].level();
    if scene.sources.iter().any(|s| s.level() != level) {
        return Ok(Rig {
            model: std::borrow::Cow::Borrowed(design),
            what: "the scenario's light sources".into(),
        });
    }
    let standard =
        uwllf_scenario::parse(STANDARD_RIG, "scenarios/multi-level.toml", std::path::Path::new("."))
            .map_err(|e| Error::model("the standard multi-level rig (scenarios/multi-level.toml)", e))?;
    let mut rig = scene.clone();
    let others: Vec<_> =
        standard.resolved.scene.sources.iter().filter(|s| s.level() != level).cloned().collect();
    let kept: Vec<String> = others.iter().map(|s| format!("{} ({})", s.name(), s.level())).collect();
    rig.sources = others;
    rig.sources.extend(scene.sources.iter().cloned());
    let model = Model::new(rig, *design.options())
        .map_err(|e| Error::model("the standard rig around the designed source", e))?;
    let model = std::borrow::Cow::Owned(model);
    let what = format!(
        "the standard multi-level rig of scenarios/multi-level.toml ({}) with the designed source in the place of its {level} sources, in the design's water",
        kept.join(", ")
    );
    Ok(Rig { model, what })
}

/// What lights each point of a grid, per level ([`Model::light_at`]): the layered map's values.
pub struct LightMap {
    /// The grid, row-major in z as a [`Field`]'s.
    pub grid: FieldGrid,
    /// The illuminance per level at each point \[lx\]; `None` at a source.
    pub lights: Vec<Option<PerLevel>>,
}

impl LightMap {
    /// What lights the points of `grid` in `model`, in parallel.
    pub fn new(model: &Model, grid: FieldGrid) -> Self {
        let nx = grid.xs_m.len();
        let lights =
            (0..grid.len()).into_par_iter().map(|i| model.light_at(grid.point(i % nx, i / nx))).collect();
        LightMap { grid, lights }
    }

    /// Whether no source lights each point (at a source included).
    fn unlit(&self) -> Vec<bool> {
        self.lights.iter().map(|l| l.is_none_or(|l| l.total() <= 0.0)).collect()
    }
}

/// The layered map of `model` in the design report: 3 m either side of the axis, 0.1 m to the
/// end of the detection scan (at most 12 m), at 4 cm. Each point is one look-up per source
/// ([`Model::light_at`]), so the map costs little beside the design.
pub fn light_map(model: &Model) -> Result<LightMap> {
    let z1 = model.options().detection.max_range_m().min(12.0);
    let rows = ((z1 - 0.1) / 0.04).ceil().max(2.0) as usize + 1;
    Ok(LightMap::new(model, FieldGrid::new((-3.0, 3.0), (0.1, z1), 0.0, (151, rows))?))
}

/// A light tint of a level's palette colour, for the regions it lights (its beams are drawn
/// in the full colour).
fn tint(level: Level) -> Rgb {
    let (r, g, b) = palette_color(level.index());
    let mix = |c: u8| (f64::from(c) + (255.0 - f64::from(c)) * 0.6).round() as u8;
    (mix(r), mix(g), mix(b))
}

/// A heat map of `values` (laid out as `field.points`) over the x–z plane with the range `z`
/// across and `x` up, at equal scale: the camera looks to the right, as in the paper's Fig. 1.
pub fn plane_map(g: &FieldGrid, title: &str, color_label: &str, values: &[f64]) -> Heatmap {
    let (nx, nz) = (g.xs_m.len(), g.zs_m.len());
    // The field is row-major in z; the map is row-major in its y axis, here x.
    let transposed: Vec<f64> = (0..nx).flat_map(|ix| (0..nz).map(move |iz| values[iz * nx + ix])).collect();
    Heatmap {
        title: title.into(),
        x_label: "range z along the camera axis [m]".into(),
        y_label: "x [m]".into(),
        color_label: color_label.into(),
        xs: g.zs_m.clone(),
        ys: g.xs_m.clone(),
        values: transposed,
        equal_scale: true,
        ..Default::default()
    }
}

/// Where no source sends light (`unlit`, laid out as the grid's points), transposed as
/// [`plane_map`] lays out cells: the gap reason "unlit" for a map whose unlit points hold no
/// value.
pub fn unlit_gaps(g: &FieldGrid, unlit: &[bool]) -> Gaps {
    let (nx, nz) = (g.xs_m.len(), g.zs_m.len());
    Gaps {
        reasons: vec![("unlit (no source lights it)".into(), UNLIT)],
        of_cell: (0..nx)
            .flat_map(|ix| (0..nz).map(move |iz| (ix, iz)))
            .map(|(ix, iz)| unlit[iz * nx + ix].then_some(0))
            .collect(),
    }
}

/// Whether no source lights each point of `field` (`E_Tsum = 0`).
pub fn field_unlit(field: &Field) -> Vec<bool> {
    field.points.iter().map(|p| p.as_ref().is_some_and(|p| p.e_tsum_lx.total() <= 0.0)).collect()
}

/// The level boundaries as arcs of the x–z plane (in map coordinates, z then x), each labelled
/// on the map below the axis, and the level names in their bands above it.
fn boundaries(model: &Model, grid: &FieldGrid, out: &mut Vec<Polyline>, notes: &mut Vec<Annotation>) {
    let water = &model.scene().water;
    let levels = model.options().levels;
    let (x0, x1) = (grid.xs_m[0], *grid.xs_m.last().expect("grid"));
    let z1 = *grid.zs_m.last().expect("grid");
    // A label on the arc of radius `r`, at most 85 % of the way to the map's edge `edge` and
    // at most 70 % of `r` off the axis (clear of the beams that cross it).
    let on_arc = |r: f64, edge: f64| {
        let x = edge.signum() * (0.85 * edge.abs()).min(0.7 * r);
        ((r * r - x * x).sqrt(), x)
    };
    for (k, b) in levels.boundaries_al().iter().enumerate() {
        let r = water.range_m(*b);
        let points: Vec<(f64, f64)> = (0..=400)
            .map(|i| -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * f64::from(i) / 400.0)
            .map(|a| (r * a.cos(), r * a.sin()))
            .filter(|&(z, x)| x >= x0 && x <= x1 && z > 0.0)
            .collect();
        out.push(Polyline {
            points,
            label: if k == 0 { "level boundaries (AL of c_ref)".into() } else { String::new() },
            color: 6,
        });
        let (z, x) = on_arc(r, x0);
        if z < z1 {
            notes.push(Annotation { x: z, y: x, text: format!("{b} AL") });
        }
    }
    for l in Level::ALL {
        let (a, b) = levels.span_al(l);
        let (ra, rb) = (water.range_m(a), water.range_m(b).min(z1));
        if ra >= z1 {
            continue;
        }
        let (z, x) = on_arc(0.5 * (ra + rb), x1);
        notes.push(Annotation { x: z, y: x, text: l.name().into() });
    }
}

/// Each source's beam edges projected on the x–z plane (its aim turned by ±φ/2 about the y
/// axis), in map coordinates (z then x), in the palette colour of the source's level.
/// `label(source)`: whether the source's beam gets a legend entry.
pub fn beams(model: &Model, label: &dyn Fn(&uwllf_optics::LightSource) -> bool, out: &mut Vec<Polyline>) {
    for (s, beam) in model.scene().sources.iter().zip(model.beams()) {
        let p = beam.position_m;
        let a = beam.cone.axis.get();
        let half = 0.5 * beam.divergence_rad;
        // Rotate the aim in the x–z plane by ±φ/2.
        let heading = a.x.atan2(a.z);
        for sign in [-1.0, 1.0] {
            let h = heading + sign * half;
            let len = 30.0;
            out.push(Polyline {
                points: vec![(p.z, p.x), (p.z + len * h.cos(), p.x + len * h.sin())],
                label: if sign < 0.0 && label(s) {
                    format!("beam edges of {} ({})", s.name(), s.level())
                } else {
                    String::new()
                },
                color: beam.level.index(),
            });
        }
    }
}

/// The level boundaries and the beams over a [`plane_map`] of `model`'s field; `label` picks
/// the beams named in the legend.
pub fn overlays(
    model: &Model,
    grid: &FieldGrid,
    label: &dyn Fn(&uwllf_optics::LightSource) -> bool,
) -> (Vec<Polyline>, Vec<Annotation>) {
    let (mut lines, mut notes) = (Vec::new(), Vec::new());
    boundaries(model, grid, &mut lines, &mut notes);
    beams(model, label, &mut lines);
    (lines, notes)
}

/// The layered map: which level's sources light each point most, unlit points dark, the
/// boundaries labelled, the beams in their level's colour, at equal x/z scale.
pub fn figure(model: &Model, map: &LightMap, rig: &str) -> Result<Figure> {
    let levels: Vec<f64> = map
        .lights
        .iter()
        .map(|l| match l {
            Some(l) if l.total() > 0.0 => l.largest().index() as f64,
            _ => f64::NAN,
        })
        .collect();
    let field = map;
    let mut heat = plane_map(
        &field.grid,
        "The layered light field: which level's sources light each point most",
        "level",
        &levels,
    );
    heat.categorical = Some(Level::ALL.iter().map(|l| format!("{} sources light most", l.name())).collect());
    heat.category_colors = Level::ALL.iter().map(|&l| tint(l)).collect();
    heat.gaps = Some(unlit_gaps(&field.grid, &field.unlit()));
    // The beams take the colours of the levels' legend swatches; the caption says so.
    let (lines, notes) = overlays(model, &field.grid, &|_| false);
    heat.overlays = lines;
    heat.annotations = notes;
    let water = &model.scene().water;
    let bounds: Vec<String> = model
        .options()
        .levels
        .boundaries_al()
        .iter()
        .map(|&b| format!("{b} AL = {} m", num(water.range_m(b))))
        .collect();
    Ok(render_figure_sized(
        "layered-field",
        &format!(
            "The layered light field of {rig} (cf. paper Fig. 1): the x–z plane through the camera at equal scale, \
             the camera at the origin (left edge) looking along z. Each point is tinted by the level whose sources light it most (the illuminance on a patch \
             there facing the camera, unscattered and scattered); points no source lights are dark grey, not counted to any level. \
             Black arcs: the level boundaries at {} (ranges in AL of c_ref, 1 AL = {} m); lines: each source's beam \
             edges projected on the plane, in its level's colour. A {}×{} grid.",
            bounds.join(", "),
            num(water.range_m(1.0)),
            field.grid.xs_m.len(),
            field.grid.zs_m.len()
        ),
        Plot::Heat(heat),
        PLANE_SIZE,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default design's model under Duntley's cone spread, where no light leaves a cone.
    fn cone_model() -> Model {
        let loaded =
            uwllf_scenario::parse(uwllf_scenario::DEFAULT_SCENARIO, "default", std::path::Path::new("."))
                .unwrap();
        let mut options = loaded.resolved.options;
        options.scattering = uwllf_model::Scattering::Duntley;
        options.spread = uwllf_model::Spread::Cone;
        Model::new(loaded.resolved.scene, options).unwrap()
    }

    #[test]
    fn unlit_points_are_unlit_not_a_level() {
        let model = cone_model();
        let grid = FieldGrid::new((-3.0, 3.0), (0.5, 8.0), 0.0, (9, 7)).unwrap();
        let light = LightMap::new(&model, grid.clone());
        let unlit = light.unlit();
        assert!(unlit.iter().any(|&u| u) && unlit.iter().any(|&u| !u), "the cone lights part of the grid");
        // The points the map calls unlit are those the field sends no light from.
        let field = model
            .field(
                &grid,
                uwllf_model::FieldMethod::Polar { directions: 16, radii: 16 },
                uwllf_model::Fill::EveryPoint,
                &uwllf_model::Silent,
            )
            .unwrap();
        assert_eq!(field_unlit(&field), unlit);
        // The gaps are laid out as the map's cells: x up, z across.
        let gaps = unlit_gaps(&grid, &unlit);
        for ix in 0..9 {
            for iz in 0..7 {
                assert_eq!(gaps.of_cell[ix * 7 + iz].is_some(), unlit[iz * 9 + ix], "x {ix}, z {iz}");
            }
        }
        let map = plane_map(&grid, "", "", &vec![0.0; grid.len()]);
        assert_eq!((map.xs.len(), map.ys.len()), (7, 9));
    }

    #[test]
    fn a_single_level_design_is_drawn_in_the_standard_rig() {
        let model = cone_model();
        let rig = in_context(&model).unwrap();
        let levels: Vec<Level> = rig.model.scene().sources.iter().map(|s| s.level()).collect();
        assert_eq!(levels, [Level::Lilf, Level::Hclf, Level::Pplf, Level::Rdlf]);
        // The designed source, as designed, in the RDLF place.
        let designed = rig.model.scene().sources.last().unwrap();
        assert_eq!(designed.name(), model.scene().sources[0].name());
        assert!(rig.what.contains("multi-level"));
        // A rig of several levels is its own.
        assert!(matches!(in_context(&rig.model).unwrap().model, std::borrow::Cow::Borrowed(_)));
    }
}
