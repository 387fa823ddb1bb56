//! The design report's figures (docs/model.md §8): the sweep over divergence and intensity
//! (the paper's Figure 4(a) and (b), computed), the feasible region, the detection distance
//! against divergence (the shape of Figure 6(b)), and the design against range (Eq. 5, Eq. 7).

use uwllf_design::{DesignProblem, FeasibleRegion};
use uwllf_model::{Field, Model};
use uwllf_optics::Level;
use uwllf_report::{Band, Contour, Gaps, Heatmap, Marker, Plot, RefLine, Rgb, SeriesKind, num};
use uwllf_scenario::resolve::DesignSettings;

use super::{Outcome, PAPER_POINT};
use crate::error::Result;
use crate::figures::{Figure, empty_line, field_maps, line, render_figure, scan_ranges, signed_contrast};

/// The causes of an infeasible sweep cell, as the sweep maps colour them.
const INFEASIBLE: [(&str, Rgb); 3] = [
    ("fails energy", (0xC4, 0xC4, 0xC4)),
    ("fails contrast", (0xEE, 0xB8, 0xB0)),
    ("fails both", (0x80, 0x80, 0x80)),
];

/// The index into [`INFEASIBLE`] of why `c` fails, `None` when it is feasible.
fn infeasible_cause(c: &uwllf_design::Cell) -> Option<usize> {
    match (c.energy_ok, c.contrast_ok) {
        (true, true) => None,
        (false, true) => Some(0),
        (true, false) => Some(1),
        (false, false) => Some(2),
    }
}

/// An angle for the plots' axes, which all read in degrees [deg] from one in radians.
fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// The design report's figures.
pub fn design_figures(
    problem: &DesignProblem,
    region: &FeasibleRegion,
    outcome: Option<&Outcome>,
    paper: Option<&Outcome>,
    s: &DesignSettings,
    field: Option<&DesignField>,
    experiment_intensity_cd: f64,
) -> Result<Vec<Figure>> {
    let water = &problem.scene().water;
    let t = region.thresholds;
    let phis: Vec<f64> = region.rows.iter().map(|r| r.phi_rad).collect();
    let phis_deg: Vec<f64> = phis.iter().map(|&p| deg(p)).collect();
    let n_i = region.intensities_cd.len();
    let phi_axis = "divergence φ [deg]";
    let mut markers = Vec::new();
    // Every plot reads φ in degrees; the captions give the points in radians as well.
    let mut points = Vec::new();
    if let Some(o) = outcome {
        markers.push(Marker {
            x: deg(o.phi_rad),
            y: o.intensity_cd,
            label: format!("chosen ({})", s.policy.name()),
            color: 1,
        });
        points.push(format!(
            "the choice φ_A = {} rad = {}°, I_A = {} cd",
            num(o.phi_rad),
            num(deg(o.phi_rad)),
            num(o.intensity_cd)
        ));
    }
    markers.push(Marker {
        x: deg(PAPER_POINT.0),
        y: PAPER_POINT.1,
        label: "paper (Eq. 8-9)".into(),
        color: 2,
    });
    points.push(format!(
        "the paper's φ = {} rad = {}°, I = {} cd (Eq. 8-9)",
        num(PAPER_POINT.0),
        num(deg(PAPER_POINT.0)),
        num(PAPER_POINT.1)
    ));
    let points = format!("Stars: {}.", points.join("; "));
    let sweep_text = format!(
        "The sweep: φ from {} to {} rad ({}° to {}°), {} steps; I from {} to {} cd, {} steps (log).",
        num(s.bounds.phi_min_rad),
        num(s.bounds.phi_max_rad),
        num(deg(s.bounds.phi_min_rad)),
        num(deg(s.bounds.phi_max_rad)),
        s.bounds.phi_steps,
        num(s.bounds.intensity_min_cd),
        num(s.bounds.intensity_max_cd),
        s.bounds.intensity_steps
    );
    let grid_heat = |title: &str, label: &str, values: Vec<f64>, log: bool| Heatmap {
        title: title.into(),
        x_label: phi_axis.into(),
        y_label: "intensity I [cd]".into(),
        color_label: label.into(),
        xs: phis_deg.clone(),
        ys: region.intensities_cd.clone(),
        values,
        y_log: true,
        log_color: log,
        markers: markers.clone(),
        ..Default::default()
    };
    // Heat maps are row-major in y (I) then x (φ); the region is φ-major.
    let transpose = |f: &dyn Fn(&uwllf_design::Cell) -> f64| -> Vec<f64> {
        (0..n_i)
            .flat_map(|j| (0..phis.len()).map(move |i| (i, j)))
            .map(|(i, j)| f(region.cell(i, j)))
            .collect()
    };
    let r_al = water.range_al(problem.design_range_m());
    let at = format!("{} m = {} AL", num(problem.design_range_m()), num(r_al));
    let mut energy = grid_heat(
        &format!("E_Rsum(φ, I) at the design range {at}"),
        "E_Rsum [lx]",
        transpose(&|c| c.e_rsum_lx),
        true,
    );
    let x_e = if s.margins.energy() == 1.0 {
        "E_th".to_string()
    } else {
        format!("{}·E_th", num(s.margins.energy()))
    };
    energy.contours.push(Contour {
        level: s.margins.energy() * t.energy_lx(),
        label: format!("{x_e} = {} lx", num(s.margins.energy() * t.energy_lx())),
        color: 0,
    });
    let mut dd = grid_heat(
        "Feasible region, coloured by detection distance",
        "DD [AL]",
        transpose(&|c| {
            if c.feasible() {
                c.detection_distance_m.map_or(f64::NAN, |d| water.range_al(d))
            } else {
                f64::NAN
            }
        }),
        false,
    );
    let causes = transpose(&|c| infeasible_cause(c).map_or(f64::NAN, |k| k as f64));
    dd.gaps = Some(Gaps {
        reasons: INFEASIBLE.iter().map(|&(l, c)| (l.to_string(), c)).collect(),
        of_cell: causes.iter().map(|&k| (!k.is_nan()).then_some(k as usize)).collect(),
    });

    // C(φ) at the design range, at the chosen (or paper's) intensity.
    let i_ref = outcome.map_or(PAPER_POINT.1, |o| o.intensity_cd);
    let mut c_phi = empty_line(
        &format!("C(φ) at the design range {at}, I = {} cd", num(i_ref)),
        phi_axis,
        "apparent contrast |C| (log; sign by line style)",
    );
    c_phi.y_log = true;
    let cs: Vec<f64> =
        (0..phis.len()).map(|i| region.design_response(i, i_ref).contrast().unwrap_or(f64::NAN)).collect();
    c_phi.series.extend(signed_contrast(&phis_deg, &cs, 0));
    let y_th = s.margins.contrast() * t.contrast();
    c_phi.hlines.push(RefLine { value: t.contrast(), label: format!("C_th = {}", num(t.contrast())) });
    if s.margins.contrast() != 1.0 {
        c_phi.hlines.push(RefLine { value: y_th, label: format!("Y·C_th = {}", num(y_th)) });
    }
    if let Some(o) = outcome {
        c_phi.vlines.push(RefLine {
            value: deg(o.phi_rad),
            label: format!("φ_A = {}° = {} rad", num(deg(o.phi_rad)), num(o.phi_rad)),
        });
    }
    if let Some(c) = s.coverage {
        let l = problem.source_to_design_point_m();
        let phi_min = 2.0 * (c.min_width_m / (2.0 * l)).atan();
        c_phi.vlines.push(RefLine {
            value: deg(phi_min),
            label: format!("coverage needs φ >= {}° = {} rad", num(deg(phi_min)), num(phi_min)),
        });
    }

    // The shape of the paper's Figure 6(b): DD against divergence for the experiment's
    // intensity fractions of the light source as built (the experiment's 100 %).
    let i_exp = experiment_intensity_cd;
    let mut dd_phi = empty_line(
        &format!("DD against divergence; 100 % = {} cd", num(i_exp)),
        phi_axis,
        "detection distance [AL]",
    );
    for (k, frac) in [1.0, 0.315, 0.215, 0.059, 0.01].into_iter().enumerate() {
        let ys: Vec<f64> = (0..phis.len())
            .map(|i| {
                region
                    .detection_distance(i, frac * i_exp)
                    .and_then(|(d, _)| d)
                    .map_or(f64::NAN, |d| water.range_al(d))
            })
            .collect();
        dd_phi.series.push(line(
            &format!("{} %", num(100.0 * frac)),
            phis_deg.clone(),
            ys,
            k,
            SeriesKind::Line,
        ));
    }

    let mut figures = Vec::new();
    // The rig in its layered field leads the figures (the paper's central picture).
    if let Some(f) = field {
        figures.push(f.layered.clone());
    }
    figures.extend([
        render_figure(
            "fig4a-energy",
            &format!(
                "E_Rsum over (φ, I) at the design range {at}, log colour, with the energy requirement's contour \
                 (cf. paper Fig. 4(a)). {points} {sweep_text}"
            ),
            Plot::Heat(energy),
        )?,
        render_figure(
            "fig4b-contrast",
            &format!(
                "Apparent contrast against divergence at the design range {at} and I = {} cd, on a log axis of |C| \
                 (solid where C > 0, dashed where C < 0) with the contrast threshold (cf. paper Fig. 4(b)). φ in \
                 degrees (1° = 0.01745 rad).",
                num(i_ref)
            ),
            Plot::Line(c_phi),
        )?,
        render_figure(
            "feasible-region",
            &format!(
                "The feasible region coloured by detection distance; the cells that fail at the design range are \
                 coloured by the requirement they fail: energy (E_Rsum < X·E_th), contrast (|C| < Y·C_th) or both, \
                 with the margins X = {} and Y = {}. \
                 {points} {sweep_text}",
                num(s.margins.energy()),
                num(s.margins.contrast())
            ),
            Plot::Heat(dd),
        )?,
        render_figure(
            "dd-vs-divergence",
            "Detection distance against divergence for 100, 31.5, 21.5, 5.9 and 1 % of the light source's intensity \
             as built (the experiment's attenuators; cf. paper Fig. 6(b)). φ in degrees (1° = 0.01745 rad).",
            Plot::Line(dd_phi),
        )?,
    ]);
    if let Some(o) = outcome.or(paper) {
        figures.extend(range_figures(o)?);
    }
    if let Some(f) = field {
        let model = outcome.or(paper).map(|o| &o.model);
        if let Some(m) = model {
            figures.extend(field_maps(m, &f.design, "the designed source alone")?);
        }
    }
    Ok(figures)
}

/// The fields of the design report: the rig's layered map (drawn), and the design's field.
pub struct DesignField {
    /// The layered map of the rig the design belongs to ([`crate::layered`]).
    pub layered: Figure,
    /// The designed source's own field, for the `E_Tsum` and `|C|` maps.
    pub design: Field,
}

/// Where the target's centre, moving out along the axis, crosses the edge of a beam's
/// top-hat cone between two scan points: `(range [m], relative step of E_Rsum, entering)`.
fn cone_edges(m: &Model, ranges: &[f64], e: &[f64]) -> Vec<(f64, f64, bool)> {
    let mut out = Vec::new();
    for beam in m.beams() {
        let inside = |r: f64| beam.cone.contains(uwllf_optics::Vec3::new(0.0, 0.0, r));
        for k in 1..ranges.len() {
            let (a, b) = (inside(ranges[k - 1]), inside(ranges[k]));
            // The relative step from the side with more light: −1 when all light is inside.
            let (inner, outer) = if b { (e[k], e[k - 1]) } else { (e[k - 1], e[k]) };
            if a != b && inner > 0.0 && outer.is_finite() {
                out.push((0.5 * (ranges[k - 1] + ranges[k]), outer / inner - 1.0, b));
            }
        }
    }
    out
}

/// `E_Rsum` and `C` against range for one design, with thresholds, DD, DOF and level bands.
fn range_figures(o: &Outcome) -> Result<Vec<Figure>> {
    let m = &o.model;
    let water = &m.scene().water;
    let t = m.options().thresholds;
    let ranges = scan_ranges(m);
    let curve = m.curve(&ranges)?;
    let bands: Vec<Band> = Level::ALL
        .iter()
        .map(|&l| {
            let (a, b) = m.options().levels.span_al(l);
            Band {
                from: water.range_m(a),
                to: water.range_m(b.min(1e6)),
                label: format!("{} [{a}, {}) AL", l.name(), if b.is_finite() { num(b) } else { "∞".into() }),
                color: 3 + l.index(),
            }
        })
        .collect();
    let x_label = format!("range [m]  (1 AL = {} m)", num(water.range_m(1.0)));
    let mut e = empty_line("E_Rsum against range (Eq. 5)", &x_label, "E_Rsum [lx]");
    e.y_log = true;
    let e_rsum: Vec<f64> = curve.iter().map(|c| c.e_rsum_lx()).collect();
    e.series.push(line("E_Rsum", ranges.clone(), e_rsum.clone(), 0, SeriesKind::Line));
    e.hlines.push(RefLine { value: t.energy_lx(), label: format!("E_th = {} lx", num(t.energy_lx())) });
    let mut c = empty_line(
        "Apparent contrast against range (Eq. 7)",
        &x_label,
        "apparent contrast |C| (log; sign by line style)",
    );
    c.y_log = true;
    let cs: Vec<f64> = curve.iter().map(|e| e.contrast.unwrap_or(f64::NAN)).collect();
    c.series.extend(signed_contrast(&ranges, &cs, 0));
    c.hlines.push(RefLine { value: t.contrast(), label: format!("|C| = C_th = {}", num(t.contrast())) });
    for (k, &(a, b)) in o.detection.dof_intervals_m.iter().enumerate() {
        let label = if k == 0 { "detectable (DOF)" } else { "" };
        c.series.push(line(
            label,
            vec![a, b],
            vec![t.contrast(), t.contrast()],
            2,
            SeriesKind::LineAndPoints,
        ));
    }
    if let Some(dd) = o.detection.detection_distance_m {
        let label = format!(
            "DD = {} m = {} AL ({})",
            num(dd),
            num(water.range_al(dd)),
            o.detection.limited_by.name()
        );
        e.vlines.push(RefLine { value: dd, label: label.clone() });
        c.vlines.push(RefLine { value: dd, label });
    }
    let x_max = ranges.last().copied().unwrap_or(10.0);
    for p in [&mut e, &mut c] {
        p.bands = bands.iter().filter(|b| b.from < x_max).cloned().collect();
        p.x_range = Some((0.0, x_max));
    }
    // |C| from a hundredth of the threshold up: the crossings of C_th stay in view, a passage
    // through C = 0 shows as a dip to the floor.
    let c_hi = cs.iter().map(|c| c.abs()).filter(|c| c.is_finite()).fold(t.contrast(), f64::max);
    c.y_range = Some((t.contrast() / 100.0, c_hi * 1.5));
    let edges = cone_edges(m, &ranges, &e_rsum);
    let steps = if edges.is_empty() {
        "The target's centre stays on one side of every beam's edge over the scan.".to_string()
    } else {
        let each: Vec<String> = edges
            .iter()
            .map(|&(r, outside, entering)| {
                format!(
                    "at {} m, where the target's centre {} the cone, E_Rsum is {} % {} just outside than just inside",
                    num((r * 100.0).round() / 100.0),
                    if entering { "enters" } else { "leaves" },
                    (100.0 * outside.abs()).round(),
                    if outside <= 0.0 { "lower" } else { "higher" },
                )
            })
            .collect();
        let dark = edges.iter().any(|&(_, outside, _)| outside <= -1.0 + 1e-12);
        format!(
            "The steps in E_Rsum are the edges of the top-hat beam ({}): the model's source is uniform inside its cone \
             and dark outside (docs/model.md §3), so the direct light on the target's centre switches on or off at \
             once{}. A real lamp's beam falls off over a few degrees and rounds the step.",
            each.join("; "),
            if dark {
                "; the cone spread keeps the scattered light inside the cone too, so beyond the edge E_Rsum is 0 and \
                 the curve (log axis) ends"
            } else {
                ", while the scattered light, which the beam-spread function spreads beyond the cone, changes smoothly"
            }
        )
    };
    Ok(vec![
        render_figure(
            "range-energy",
            &format!(
                "E_Rsum against range for the design, with the energy threshold, DD and the level bands. {steps}"
            ),
            Plot::Line(e),
        )?,
        render_figure(
            "range-contrast",
            "Apparent contrast against range for the design on a log axis of |C| (solid where C > 0, dashed where C < 0, \
             down to C_th / 100), so that both crossings of the threshold read: the near one where the backscatter's \
             negative contrast gives way, the far one where the target fades (the model's counterpart of the measured \
             curves, cf. paper Fig. 7-8). With C_th, DD, the DOF intervals and the level bands.",
            Plot::Line(c),
        )?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default design's source sits 1.35 m off the axis aimed at 5.10 m with φ = 0.14 rad:
    /// its cone meets the axis where the ray from the source is tilted `atan(1.35 / 5.1) ± φ/2`
    /// from the axis's normal, which is where the steps of `E_Rsum` must be found.
    #[test]
    fn the_cone_edges_lie_where_the_geometry_puts_them() {
        let loaded =
            uwllf_scenario::parse(uwllf_scenario::DEFAULT_SCENARIO, "default", std::path::Path::new("."))
                .unwrap();
        let m = loaded.resolved.model().unwrap();
        let ranges: Vec<f64> = (300..800).map(|i| f64::from(i) * 0.01).collect();
        let e: Vec<f64> = m.curve(&ranges).unwrap().iter().map(|c| c.e_rsum_lx()).collect();
        let edges = cone_edges(&m, &ranges, &e);
        let tilt = (1.35f64 / 5.1).atan();
        let (near, far) = (1.35 / (tilt + 0.07).tan(), 1.35 / (tilt - 0.07).tan());
        assert_eq!(edges.len(), 2, "{edges:?}");
        assert!(edges[0].2 && (edges[0].0 - near).abs() < 0.01, "{edges:?}, near edge {near} m");
        assert!(!edges[1].2 && (edges[1].0 - far).abs() < 0.01, "{edges:?}, far edge {far} m");
    }
}
