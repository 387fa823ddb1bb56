//! The plots and HTML of the design and field reports: data from the libraries turned into
//! `uwllf-report` plots (the paper's Figures 1, 4 and 6(b), computed).

use anyhow::Context;
use uwllf_design::{DesignProblem, FeasibleRegion, SourceDesign};
use uwllf_model::{Field, FieldGrid, FieldMethod, Model, Progress};
use uwllf_optics::Level;
use uwllf_report::{
    Band, Contour, Heatmap, LinePlot, Marker, NoteKind, Plot, Polyline, RefLine, Report, Series, SeriesKind,
    Style,
};

use crate::commands::design::{Outcome, PAPER_POINT};
use crate::output::num;
use crate::record::DetectionRecord;
use crate::scenario::resolve::DesignSettings;

/// Size of every plot [px].
pub const PLOT_SIZE: (u32, u32) = (900, 600);

/// A rendered figure.
pub struct Figure {
    /// File stem under `plots/`.
    pub name: String,
    /// Caption.
    pub caption: String,
    /// SVG text.
    pub svg: String,
    /// PNG bytes.
    pub png: Vec<u8>,
}

/// Renders `plot` as SVG and PNG at [`PLOT_SIZE`].
///
/// A plot with nothing to draw (no finite values: nothing detectable, nothing feasible) is not
/// an error: it is drawn as empty axes under its title, labelled "nothing to plot" with the
/// reason, and the caption says so.
pub fn render_figure(name: &str, caption: &str, plot: Plot) -> anyhow::Result<Figure> {
    let (w, h) = PLOT_SIZE;
    let drawn = plot.to_svg(w, h).and_then(|svg| Ok((svg, plot.to_png(w, h)?)));
    let (svg, png, caption) = match drawn {
        Ok((svg, png)) => (svg, png, caption.to_string()),
        Err(uwllf_report::Error::Empty(why)) => {
            let (title, x, y) = match &plot {
                Plot::Line(p) => (p.title.clone(), p.x_label.clone(), p.y_label.clone()),
                Plot::Heat(p) => (p.title.clone(), p.x_label.clone(), p.y_label.clone()),
            };
            let mut empty = empty_line(&format!("{title} (nothing to plot)"), &x, &y);
            empty.x_range = Some((0.0, 1.0));
            empty.y_range = Some((0.0, 1.0));
            empty.hlines.push(RefLine { value: 0.5, label: format!("nothing to plot: {why}") });
            let empty = Plot::Line(empty);
            (
                empty.to_svg(w, h).with_context(|| format!("drawing {name}"))?,
                empty.to_png(w, h).with_context(|| format!("drawing {name}"))?,
                format!("{caption} Nothing to plot: {why}."),
            )
        }
        Err(e) => return Err(e).with_context(|| format!("drawing {name}")),
    };
    Ok(Figure { name: name.into(), caption, svg, png })
}

/// The ranges of `m`'s detection scan, ending before a backdrop as [`Model::detect`] does.
pub(crate) fn scan_ranges(m: &Model) -> Vec<f64> {
    let limit = m.scene().backdrop.map_or(f64::INFINITY, |b| b.range_m() * (1.0 - 1e-9));
    m.options().detection.ranges(limit)
}

pub(crate) fn line(label: &str, xs: Vec<f64>, ys: Vec<f64>, color: usize, kind: SeriesKind) -> Series {
    Series { label: label.into(), xs, ys, errs: None, style: Style { color, kind } }
}

pub(crate) fn empty_line(title: &str, x: &str, y: &str) -> LinePlot {
    LinePlot {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        x_log: false,
        y_log: false,
        series: Vec::new(),
        markers: Vec::new(),
        bands: Vec::new(),
        hlines: Vec::new(),
        vlines: Vec::new(),
        x_range: None,
        y_range: None,
    }
}

/// The field of the design report and of `uwllf field` by default: 2.5 m either side of the
/// axis, 0.1 m to the end of the detection scan (at most 12 m), shared rays.
pub fn default_field(model: &Model, progress: &dyn Progress) -> anyhow::Result<Field> {
    let z1 = model.options().detection.max_range_m().min(12.0);
    let grid = FieldGrid::new((-2.5, 2.5), (0.1, z1), 0.0, (200, 240))?;
    Ok(model.field(&grid, FieldMethod::Polar { directions: 400, radii: 480 }, progress)?)
}

/// The level boundaries as arcs of the x–z plane, and each source's beam edges projected on it.
fn field_overlays(model: &Model, grid: &FieldGrid) -> Vec<Polyline> {
    let water = &model.scene().water;
    let (x0, x1) = (grid.xs_m[0], *grid.xs_m.last().expect("grid"));
    let mut out = Vec::new();
    for (k, b) in model.options().levels.boundaries_al().iter().enumerate() {
        let r = water.range_m(*b);
        let points: Vec<(f64, f64)> = (0..=200)
            .map(|i| -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * f64::from(i) / 200.0)
            .map(|a| (r * a.sin(), r * a.cos()))
            .filter(|&(x, z)| x >= x0 && x <= x1 && z > 0.0)
            .collect();
        let name = Level::ALL[k + 1].name();
        out.push(Polyline { points, label: format!("{name} from {b} AL"), color: 7 });
    }
    for (s, beam) in model.scene().sources.iter().zip(model.beams()) {
        let p = beam.position_m;
        let a = beam.cone.axis.get();
        let half = 0.5 * beam.divergence_rad;
        // Rotate the aim in the x–z plane by ±φ/2: the beam's edges where it crosses y = p.y.
        let heading = a.x.atan2(a.z);
        for sign in [-1.0, 1.0] {
            let h = heading + sign * half;
            let len = 30.0;
            out.push(Polyline {
                points: vec![(p.x, p.z), (p.x + len * h.sin(), p.z + len * h.cos())],
                label: if sign < 0.0 { format!("beam of {}", s.name()) } else { String::new() },
                color: 1 + beam.level.index(),
            });
        }
    }
    out
}

/// The field maps: `E_Tsum` (log), `C` and the dominant level, with level arcs and beams.
pub fn field_figures(model: &Model, field: &Field) -> anyhow::Result<Vec<Figure>> {
    let g = &field.grid;
    let overlays = field_overlays(model, g);
    let t = model.options().thresholds;
    let heat = |title: &str, label: &str, values: Vec<f64>, log: bool| Heatmap {
        title: title.into(),
        x_label: "x across the axis [m]".into(),
        y_label: "z along the axis [m]".into(),
        color_label: label.into(),
        xs: g.xs_m.clone(),
        ys: g.zs_m.clone(),
        values,
        x_log: false,
        y_log: false,
        log_color: log,
        color_range: None,
        contours: Vec::new(),
        markers: Vec::new(),
        overlays: overlays.clone(),
        categorical: None,
    };
    let energy: Vec<f64> = field.points.iter().map(|p| p.map_or(f64::NAN, |p| p.e_tsum_lx.total())).collect();
    let mut e =
        heat("E_Tsum: illuminance received from a patch at (x, 0, z) (Eq. 1)", "E_Tsum [lx]", energy, true);
    e.contours.push(Contour {
        level: t.energy_lx(),
        label: format!("E_th = {} lx", num(t.energy_lx())),
        color: 0,
    });
    let contrast: Vec<f64> =
        field.points.iter().map(|p| p.and_then(|p| p.contrast).map_or(f64::NAN, f64::abs)).collect();
    let mut c = heat("|C|: apparent contrast of a patch at (x, 0, z) (Eq. 2)", "|C|", contrast, true);
    c.contours.push(Contour {
        level: t.contrast(),
        label: format!("|C| = C_th = {}", num(t.contrast())),
        color: 0,
    });
    let levels: Vec<f64> =
        field.points.iter().map(|p| p.map_or(f64::NAN, |p| p.dominant_level().index() as f64)).collect();
    let mut l = heat("Which level's sources light each point most", "level", levels, false);
    l.categorical = Some(Level::ALL.iter().map(|l| l.name().to_string()).collect());
    let method = match field.method {
        FieldMethod::Exact => "every point on its own line of sight".to_string(),
        FieldMethod::Polar { directions, radii } => format!("{directions} shared rays × {radii} ranges"),
    };
    Ok(vec![
        render_figure(
            "field-energy",
            &format!(
                "E_Tsum over the x–z plane, log colour; arcs: level boundaries; lines: beam edges ({method})."
            ),
            Plot::Heat(e),
        )?,
        render_figure(
            "field-contrast",
            &format!("|C| over the x–z plane, log colour, with the C_th contour ({method})."),
            Plot::Heat(c),
        )?,
        render_figure(
            "field-level",
            "The level whose sources send the most light from each point.",
            Plot::Heat(l),
        )?,
    ])
}

/// The design report's figures.
pub fn design_figures(
    problem: &DesignProblem,
    region: &FeasibleRegion,
    outcome: Option<&Outcome>,
    paper: Option<&Outcome>,
    s: &DesignSettings,
    field: Option<&Field>,
    experiment_intensity_cd: f64,
) -> anyhow::Result<Vec<Figure>> {
    let water = &problem.scene().water;
    let t = region.thresholds;
    let phis: Vec<f64> = region.rows.iter().map(|r| r.phi_rad).collect();
    let n_i = region.intensities_cd.len();
    let mut markers = Vec::new();
    if let Some(o) = outcome {
        markers.push(Marker {
            x: o.phi_rad,
            y: o.intensity_cd,
            label: format!("chosen ({})", s.policy.name()),
            color: 1,
        });
    }
    markers.push(Marker { x: PAPER_POINT.0, y: PAPER_POINT.1, label: "paper (Eq. 8-9)".into(), color: 2 });
    let grid_heat = |title: &str, label: &str, values: Vec<f64>, log: bool| Heatmap {
        title: title.into(),
        x_label: "divergence φ [rad]".into(),
        y_label: "intensity I [cd]".into(),
        color_label: label.into(),
        xs: phis.clone(),
        ys: region.intensities_cd.clone(),
        values,
        x_log: false,
        y_log: true,
        log_color: log,
        color_range: None,
        contours: Vec::new(),
        markers: markers.clone(),
        overlays: Vec::new(),
        categorical: None,
    };
    // Heat maps are row-major in y (I) then x (φ); the region is φ-major.
    let transpose = |f: &dyn Fn(&uwllf_design::Cell) -> f64| -> Vec<f64> {
        (0..n_i)
            .flat_map(|j| (0..phis.len()).map(move |i| (i, j)))
            .map(|(i, j)| f(region.cell(i, j)))
            .collect()
    };
    let r_al = water.range_al(problem.design_range_m());
    let mut energy = grid_heat(
        &format!("Figure 4(a): E_Rsum(φ, I) at {} m = {} AL", num(problem.design_range_m()), num(r_al)),
        "E_Rsum [lx]",
        transpose(&|c| c.e_rsum_lx),
        true,
    );
    energy.contours.push(Contour {
        level: t.energy_lx(),
        label: format!("E_th = {} lx", num(t.energy_lx())),
        color: 0,
    });
    let dd = grid_heat(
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

    // Figure 4(b): C(φ) at the design range, at the chosen (or paper's) intensity.
    let i_ref = outcome.map_or(PAPER_POINT.1, |o| o.intensity_cd);
    let mut c_phi = empty_line(
        &format!(
            "Figure 4(b): C(φ) at {} m = {} AL, I = {} cd",
            num(problem.design_range_m()),
            num(r_al),
            num(i_ref)
        ),
        "divergence φ [rad]",
        "apparent contrast C (log)",
    );
    c_phi.y_log = true;
    let cs: Vec<f64> =
        (0..phis.len()).map(|i| region.design_response(i, i_ref).contrast().unwrap_or(f64::NAN)).collect();
    c_phi.series.push(line("C(φ)", phis.clone(), cs, 0, SeriesKind::Line));
    c_phi.hlines.push(RefLine { value: t.contrast(), label: format!("C_th = {}", num(t.contrast())) });
    if let Some(o) = outcome {
        c_phi.vlines.push(RefLine { value: o.phi_rad, label: format!("φ_A = {} rad", num(o.phi_rad)) });
    }
    if let Some(c) = s.coverage {
        let l = problem.source_to_design_point_m();
        let phi_min = 2.0 * (c.min_width_m / (2.0 * l)).atan();
        c_phi
            .vlines
            .push(RefLine { value: phi_min, label: format!("coverage needs φ >= {} rad", num(phi_min)) });
    }

    // Figure 6(b) shape: DD against divergence for the experiment's intensity fractions of the
    // light source as built (the experiment's 100 %).
    let i_exp = experiment_intensity_cd;
    let mut dd_phi = empty_line(
        &format!("DD against divergence (Figure 6(b)); 100 % = {} cd", num(i_exp)),
        "divergence φ [deg]",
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
            phis.iter().map(|p| p.to_degrees()).collect(),
            ys,
            k,
            SeriesKind::Line,
        ));
    }

    let mut figures = vec![
        render_figure(
            "fig4a-energy",
            "E_Rsum over (φ, I) at the design range with the energy threshold contour (paper Figure 4(a)).",
            Plot::Heat(energy),
        )?,
        render_figure(
            "fig4b-contrast",
            "Contrast against divergence at the design range with the contrast threshold (paper Figure 4(b)).",
            Plot::Line(c_phi),
        )?,
        render_figure(
            "feasible-region",
            "The feasible region coloured by detection distance; the policy's choice and the paper's point.",
            Plot::Heat(dd),
        )?,
        render_figure(
            "dd-vs-divergence",
            "Detection distance against divergence for 100, 31.5, 21.5, 5.9 and 1 % of the light source's intensity as built (the experiment's attenuators; the shape of the paper's Figure 6(b)).",
            Plot::Line(dd_phi),
        )?,
    ];
    if let Some(o) = outcome.or(paper) {
        figures.extend(range_figures(o)?);
    }
    if let Some(f) = field {
        let model = outcome.or(paper).map(|o| &o.model);
        if let Some(m) = model {
            figures.extend(field_figures(m, f)?);
        }
    }
    Ok(figures)
}

/// `E_Rsum` and `C` against range for one design, with thresholds, DD, DOF and level bands.
fn range_figures(o: &Outcome) -> anyhow::Result<Vec<Figure>> {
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
    e.series.push(line(
        "E_Rsum",
        ranges.clone(),
        curve.iter().map(|c| c.e_rsum_lx()).collect(),
        0,
        SeriesKind::Line,
    ));
    e.hlines.push(RefLine { value: t.energy_lx(), label: format!("E_th = {} lx", num(t.energy_lx())) });
    let mut c = empty_line("Apparent contrast against range (Eq. 7)", &x_label, "C");
    c.series.push(line(
        "C",
        ranges.clone(),
        curve.iter().map(|e| e.contrast.unwrap_or(f64::NAN)).collect(),
        0,
        SeriesKind::Line,
    ));
    c.hlines.push(RefLine { value: t.contrast(), label: format!("C_th = {}", num(t.contrast())) });
    c.hlines.push(RefLine { value: -t.contrast(), label: format!("−C_th = −{}", num(t.contrast())) });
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
    let cs: Vec<f64> = curve.iter().filter_map(|e| e.contrast).collect();
    let c_hi = cs.iter().copied().fold(t.contrast(), f64::max).min(20.0);
    let c_lo = cs.iter().copied().fold(-t.contrast(), f64::min).max(-2.0);
    c.y_range = Some((c_lo * 1.1, c_hi * 1.1));
    Ok(vec![
        render_figure(
            "range-energy",
            "E_Rsum against range for the design, with the energy threshold, DD and the level bands.",
            Plot::Line(e),
        )?,
        render_figure(
            "range-contrast",
            "Contrast against range for the design (clipped to [−2, 20]), with ±C_th, DD, the DOF intervals and the level bands.",
            Plot::Line(c),
        )?,
    ])
}

/// What the design report shows besides its figures.
pub struct DesignReport<'a> {
    /// The summary rows.
    pub rows: &'a [(String, String)],
    /// Why the design is infeasible (empty when it is feasible).
    pub infeasible: &'a [String],
    /// Caveats.
    pub warnings: &'a [String],
    /// The detection scan of the design.
    pub detection: Option<&'a DetectionRecord>,
    /// The light source in arrays (Eq. 10): as the scenario's `units_per_array` makes it, and
    /// the smallest build that meets the need.
    pub source: Option<(&'a SourceDesign, &'a SourceDesign)>,
    /// The design point's per-level breakdown at the design range.
    pub per_level: Option<&'a std::collections::BTreeMap<&'static str, crate::record::LevelRecord>>,
    /// The scenario's name.
    pub scenario_name: &'a str,
    /// With the water as a range: how it was sampled, and a row a sampled water.
    pub water: Option<(String, Vec<Vec<String>>)>,
    /// The Monte Carlo's check (`--verify`): the report leads with it.
    pub verify: Option<&'a crate::commands::verify::VerifyRecord>,
}

/// The design report's HTML.
pub fn design_report(d: &DesignReport, figures: &[Figure]) -> String {
    let DesignReport {
        rows,
        infeasible,
        warnings,
        detection,
        source,
        per_level,
        scenario_name,
        ref water,
        verify,
    } = *d;
    let mut r = Report::new(&format!("uwllf design — {scenario_name}"));
    r.paragraph(
        "The design method of Sun et al. (IEEE Access 2018, Section II-B, Figure 2; docs/model.md §8): model energy and \
         contrast, simplify to the divergence φ and intensity I at the design range, sweep them, choose a point, and \
         split it over lens light sources in arrays (Eq. 8-10).",
    );
    if let Some(v) = verify {
        v.report_section(&mut r);
    }
    if infeasible.is_empty() {
        r.note("The design meets the energy and contrast thresholds at the design range.", NoteKind::Info);
    } else {
        for why in infeasible {
            r.note(&format!("Infeasible — {why}"), NoteKind::Failure);
        }
    }
    for w in warnings {
        r.note(w, NoteKind::Warning);
    }
    r.heading("Result");
    r.key_values(rows);
    if let Some((given, smallest)) = source {
        r.heading("Light source (Eq. 10)");
        let row = |what: &str, d: &SourceDesign| {
            vec![
                what.to_string(),
                num(d.unit.intensity_cd),
                num(d.unit.divergence_rad),
                d.units_per_array.to_string(),
                d.units.to_string(),
                d.arrays.to_string(),
                num(d.total_intensity_cd),
                format!("×{}", num(d.excess_ratio())),
                d.divergence_ok.to_string(),
                d.intensity_ok.to_string(),
            ]
        };
        r.table(
            &[
                "build",
                "unit I' [cd]",
                "unit φ' [rad]",
                "units per array",
                "units N",
                "arrays",
                "I_n [cd]",
                "I_n / I_A",
                "φ' <= φ_A",
                "I_n >= I_A",
            ],
            &[
                row("as the scenario's units_per_array makes it", given),
                row("smallest that meets I_A", smallest),
            ],
        );
    }
    if let Some((sampling, body)) = water {
        r.heading("The water as a range");
        r.paragraph(&format!(
            "The design must meet the thresholds (with their margins) in every sampled water; the one with the \
             least margin binds. Sampling: {sampling}. The sweep's feasible region is the worst case over the waters; \
             its detection distances, the curves and the field map are the nominal water's (the centre)."
        ));
        r.table(
            &[
                "c [1/m]",
                "albedo",
                "phase",
                "",
                "E_Rsum [lx]",
                "C",
                "energy margin",
                "contrast margin",
                "DD [m]",
                "",
            ],
            body,
        );
    }
    if let Some(levels) = per_level {
        r.heading("Per level at the design range (Eq. 1-2)");
        let body: Vec<Vec<String>> = levels
            .iter()
            .map(|(name, l)| {
                vec![
                    name.to_string(),
                    num(l.e_rsum_lx),
                    num(l.target_luminance_cd_m2),
                    num(l.path_luminance_cd_m2),
                    num(l.background_luminance_cd_m2),
                ]
            })
            .collect();
        r.table(&["level", "E_Rsum [lx]", "L_T [cd/m²]", "L(0, r0) [cd/m²]", "L(0, r2) [cd/m²]"], &body);
    }
    if let Some(d) = detection {
        r.heading("Detection");
        let dof: Vec<String> =
            d.dof_intervals_m.iter().map(|[a, b]| format!("[{}, {}] m", num(*a), num(*b))).collect();
        r.key_values(&[
            (
                "detection distance".into(),
                format!(
                    "{} m = {} AL",
                    crate::output::opt_num(d.detection_distance_m),
                    crate::output::opt_num(d.detection_distance_al)
                ),
            ),
            ("limited by".into(), d.limited_by.into()),
            ("depth of field".into(), dof.join(", ")),
            ("full DOF".into(), d.full_dof.to_string()),
            ("energy-only limit".into(), format!("{} m", crate::output::opt_num(d.energy_limit_m))),
            (
                "negative contrast until".into(),
                format!("{} m", crate::output::opt_num(d.negative_contrast_until_m)),
            ),
        ]);
    }
    r.heading("Figures");
    for f in figures {
        r.figure(&f.svg, &f.caption);
    }
    r.paragraph("Files beside this page: summary.json, sweep.csv (every swept point), range.csv (the design against range), scenario.toml (the resolved scenario), plots/*.svg and *.png.");
    r.to_html()
}
