//! The design report's page (docs/model.md §8): the result, the light source in arrays
//! (Eq. 10), the water as a range, the per-level breakdown (Eq. 1–2), the detection scan
//! (docs/model.md §7), the Monte Carlo's check when it ran, and the figures.

use std::collections::BTreeMap;

use uwllf_design::SourceDesign;
use uwllf_model::record::{DetectionRecord, LevelRecord};
use uwllf_report::{NoteKind, Report, num, opt_num};

use super::verify::VerifyRecord;
use crate::figures::Figure;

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
    pub per_level: Option<&'a BTreeMap<&'static str, LevelRecord>>,
    /// The scenario's name.
    pub scenario_name: &'a str,
    /// With the water as a range: how it was sampled, and a row a sampled water.
    pub water: Option<(String, Vec<Vec<String>>)>,
    /// The Monte Carlo's check (`--verify`): the report leads with it.
    pub verify: Option<&'a VerifyRecord>,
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
        "The design method of Sun et al. (IEEE Access 2018, Section II-B, cf. paper Fig. 2; docs/model.md §8): model energy and \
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
                format!("{} m = {} AL", opt_num(d.detection_distance_m), opt_num(d.detection_distance_al)),
            ),
            ("limited by".into(), d.limited_by.into()),
            ("depth of field".into(), dof.join(", ")),
            ("full DOF".into(), d.full_dof.to_string()),
            ("energy-only limit".into(), format!("{} m", opt_num(d.energy_limit_m))),
            ("negative contrast until".into(), format!("{} m", opt_num(d.negative_contrast_until_m))),
        ]);
    }
    r.heading("Figures");
    for f in figures {
        r.figure(&f.svg, &f.caption);
    }
    r.paragraph("Files beside this page: summary.json, sweep.csv (every swept point), range.csv (the design against range), scenario.toml (the resolved scenario), plots/*.svg and *.png.");
    r.to_html()
}
