//! The design's record: `summary.json` and `uwllf design --format json`, and the Python
//! module's dict (one definition, keys with their units). Its numbers are the design method's
//! of docs/model.md §8: the point (Eq. 8–9), the light source in arrays (Eq. 10), the water as
//! a range (docs/scenario.md, "Water as a range") and the Monte Carlo's check.

use std::collections::BTreeMap;

use serde::Serialize;
use uwllf_model::record::LevelRecord;
use uwllf_report::{num, opt_num};
use uwllf_scenario::provenance::Provenance;

use super::outcome::Mode;
use super::verify::VerifyRecord;

/// The summary of a design.
#[derive(Debug, Serialize)]
pub struct Summary<'a> {
    /// The version and the scenario the design ran on.
    #[serde(flatten)]
    pub provenance: Provenance<'a>,
    /// Chosen by the policy or given and verified.
    pub mode: Mode,
    /// The selection policy's name.
    pub policy: &'static str,
    /// The point meets the thresholds in every water, covers, and the source builds it.
    pub feasible: bool,
    /// The point meets the thresholds (with their margins) in every water.
    pub point_feasible: bool,
    /// The light source of Eq. 10 meets `φ' <= φ_A` and `I_n >= I_A` (with a unit given).
    pub source_feasible: Option<bool>,
    /// The beam is at least the coverage width at the design point.
    pub coverage_ok: bool,
    /// The coverage constraint [m].
    pub coverage_width_m: Option<f64>,
    /// `φ_A` [rad].
    pub phi_a_rad: Option<f64>,
    /// `I_A` [cd].
    pub i_a_cd: Option<f64>,
    /// The flux of the cone `I_A Ω(φ_A)` [lm].
    pub flux_lm: Option<f64>,
    /// The beam's width at the design point [m].
    pub beam_width_m: Option<f64>,
    /// The design range [m].
    pub design_range_m: f64,
    /// The design range [AL].
    pub design_range_al: f64,
    /// `E_Rsum` at the design range, the least over the waters [lx].
    pub e_rsum_lx: Option<f64>,
    /// `C` at the design range, the least `|C|` over the waters.
    pub contrast: Option<f64>,
    /// `E_Rsum / E_th`, the least over the waters.
    pub energy_margin: Option<f64>,
    /// `|C| / C_th`, the least over the waters.
    pub contrast_margin: Option<f64>,
    /// The margin required on `E_th`.
    pub energy_margin_required: f64,
    /// The margin required on `C_th`.
    pub contrast_margin_required: f64,
    /// The detection distance in the water where the target is lost first [m].
    pub detection_distance_m: Option<f64>,
    /// The same [AL].
    pub detection_distance_al: Option<f64>,
    /// What limits it (`energy`, `contrast`, …).
    pub limited_by: Option<&'static str>,
    /// The depth-of-field intervals of the nominal water [m].
    pub dof_intervals_m: Vec<[f64; 2]>,
    /// Detectable over the whole scan.
    pub full_dof: Option<bool>,
    /// Units of the light source (Eq. 10).
    pub units: Option<u32>,
    /// Arrays they form.
    pub arrays: Option<u32>,
    /// Units per array.
    pub units_per_array: Option<u32>,
    /// The unit's intensity `I'` [cd].
    pub unit_intensity_cd: Option<f64>,
    /// The unit's divergence `φ'` [rad].
    pub unit_divergence_rad: Option<f64>,
    /// `I_n = N I'` [cd].
    pub i_n_cd: Option<f64>,
    /// `I_n / I_A`.
    pub i_n_over_i_a: Option<f64>,
    /// The detection distance of the source as built [m].
    pub built_source_detection_distance_m: Option<f64>,
    /// The smallest build that meets `I_A`.
    pub smallest_source: Option<SmallestSource>,
    /// Points of the sweep that meet both thresholds.
    pub feasible_points: Option<usize>,
    /// Points swept.
    pub sweep_points: Option<usize>,
    /// Why the design is infeasible, in numbers (empty when feasible).
    pub infeasible_because: Vec<String>,
    /// The design point's levels at the design range (Eq. 1–2).
    pub per_level: Option<BTreeMap<&'static str, LevelRecord>>,
    /// The paper's own point (Eq. 8–9) in this scenario.
    pub paper_point: PaperPoint,
    /// The report directory as given (empty when none was written).
    pub output_dir: String,
    /// The files of the report directory, relative to it.
    pub files: Vec<String>,
    /// Caveats: the model's, the edges, the Monte Carlo check's.
    pub warnings: Vec<String>,
    /// The warnings about the design's edges (also in `warnings`): on a sweep bound, next to
    /// a failing point, near Duntley's `F(φ) = 0`.
    pub edges: Vec<String>,
    /// The waters the design holds in, and the one that binds.
    pub water: WaterRecord,
    /// The Monte Carlo's check of the design (`--verify`); absent without it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verify: Option<VerifyRecord>,
}

/// The water range: how it was sampled, the design in each sampled water, the binding one.
#[derive(Debug, Serialize)]
pub struct WaterRecord {
    /// How the range was sampled, in words.
    pub sampling: String,
    /// Index into `samples` of the water with the least margin over the requirement.
    pub binding: Option<usize>,
    /// The sampled waters, the nominal (centre) first.
    pub samples: Vec<WaterSampleRecord>,
}

/// The design point in one sampled water.
#[derive(Debug, Serialize)]
pub struct WaterSampleRecord {
    /// `c` [1/m].
    pub c_per_m: f64,
    /// The single-scattering albedo.
    pub albedo: f64,
    /// The phase function's name.
    pub phase: String,
    /// The range's centre (the nominal water).
    pub centre: bool,
    /// `E_Rsum` at the design range [lx].
    pub e_rsum_lx: Option<f64>,
    /// `C` at the design range.
    pub contrast: Option<f64>,
    /// `E_Rsum / E_th`.
    pub energy_margin: Option<f64>,
    /// `|C| / C_th`.
    pub contrast_margin: Option<f64>,
    /// The detection distance [m].
    pub detection_distance_m: Option<f64>,
    /// This water binds.
    pub binding: bool,
}

/// The smallest build of the lens unit that meets `I_A` (Eq. 10 fitted to the need).
#[derive(Debug, Serialize, Clone, Copy)]
pub struct SmallestSource {
    /// Units `N`.
    pub units: u32,
    /// Arrays.
    pub arrays: u32,
    /// Units per array.
    pub units_per_array: u32,
    /// `I_n` [cd].
    pub i_n_cd: f64,
    /// `I_n / I_A`.
    pub i_n_over_i_a: f64,
    /// Its detection distance [m].
    pub detection_distance_m: Option<f64>,
}

/// The paper's point (Eq. 8–9) in the scenario.
#[derive(Debug, Serialize)]
pub struct PaperPoint {
    /// `φ` [rad].
    pub phi_rad: f64,
    /// `I` [cd].
    pub intensity_cd: f64,
    /// It meets the thresholds with their margins at the design range.
    pub feasible: bool,
    /// `C` at the design range.
    pub contrast: Option<f64>,
    /// `E_Rsum` at the design range [lx].
    pub e_rsum_lx: f64,
    /// Its detection distance [m].
    pub detection_distance_m: Option<f64>,
}

impl Summary<'_> {
    /// The summary as rows of (what, value) in words: the printed table's and the report's
    /// "Result".
    pub fn rows(&self) -> Vec<(String, String)> {
        let s = self;
        let mut rows = vec![
            ("scenario".to_string(), s.provenance.scenario_name.to_string()),
            ("mode".into(), format!("{:?}", s.mode).to_lowercase() + &format!(" (policy {})", s.policy)),
            ("design range".into(), format!("{} m = {} AL", num(s.design_range_m), num(s.design_range_al))),
            ("feasible".into(), s.feasible.to_string()),
        ];
        if let (Some(phi), Some(i)) = (s.phi_a_rad, s.i_a_cd) {
            rows.push(("φ_A".into(), format!("{} rad = {}°", num(phi), num(phi.to_degrees()))));
            rows.push(("I_A".into(), format!("{} cd (flux {} lm)", num(i), opt_num(s.flux_lm))));
            rows.push((
                "E_Rsum at design".into(),
                format!(
                    "{} lx (margin ×{}, required ×{})",
                    opt_num(s.e_rsum_lx),
                    opt_num(s.energy_margin),
                    num(s.energy_margin_required)
                ),
            ));
            rows.push((
                "C at design".into(),
                format!(
                    "{} (margin ×{}, required ×{})",
                    opt_num(s.contrast),
                    opt_num(s.contrast_margin),
                    num(s.contrast_margin_required)
                ),
            ));
            rows.push((
                "beam width at design".into(),
                format!(
                    "{} m (coverage {})",
                    opt_num(s.beam_width_m),
                    if s.coverage_ok { "met" } else { "not met" }
                ),
            ));
            rows.push((
                "detection distance".into(),
                format!(
                    "{} m = {} AL, limited by {}",
                    opt_num(s.detection_distance_m),
                    opt_num(s.detection_distance_al),
                    s.limited_by.unwrap_or("-")
                ),
            ));
            let dof: Vec<String> =
                s.dof_intervals_m.iter().map(|[a, b]| format!("[{}, {}] m", num(*a), num(*b))).collect();
            rows.push((
                "depth of field".into(),
                format!("{} (full: {})", dof.join(", "), s.full_dof.unwrap_or(false)),
            ));
        }
        if let (Some(n), Some(arrays), Some(i_n)) = (s.units, s.arrays, s.i_n_cd) {
            rows.push((
                "light source (Eq. 10)".into(),
                format!(
                    "{n} units of {} cd at {} rad in {arrays} arrays: I_n = {} cd = ×{} the need ({})",
                    opt_num(s.unit_intensity_cd),
                    opt_num(s.unit_divergence_rad),
                    num(i_n),
                    opt_num(s.i_n_over_i_a),
                    if s.source_feasible == Some(true) {
                        "φ' <= φ_A and I_n >= I_A"
                    } else {
                        "checks fail"
                    }
                ),
            ));
            rows.push((
                "built source DD".into(),
                format!("{} m", opt_num(s.built_source_detection_distance_m)),
            ));
            if let (Some(f), Some(unit_cd), Some(i_a)) = (s.smallest_source, s.unit_intensity_cd, s.i_a_cd) {
                let mut text = format!(
                    "{} unit{} in {} array{} of {}: I_n = {} cd = ×{} the need, DD {} m",
                    f.units,
                    if f.units == 1 { "" } else { "s" },
                    f.arrays,
                    if f.arrays == 1 { "" } else { "s" },
                    f.units_per_array,
                    num(f.i_n_cd),
                    num(f.i_n_over_i_a),
                    opt_num(f.detection_distance_m)
                );
                if f.units == 1 && f.i_n_over_i_a > 2.0 {
                    text += &format!(
                        "; one unit of {} cd alone is ×{} the need: a unit of {} cd would fit it",
                        num(unit_cd),
                        num(f.i_n_over_i_a),
                        num(i_a)
                    );
                }
                rows.push(("smallest source that fits".into(), text));
            }
        }
        if s.water.samples.len() > 1 {
            rows.push(("water".into(), s.water.sampling.clone()));
            if let Some(w) = s.water.binding.and_then(|k| s.water.samples.get(k)) {
                rows.push((
                    "binding water".into(),
                    format!(
                        "c = {} 1/m, albedo = {}, {}{}: margins ×{} (energy), ×{} (contrast)",
                        num(w.c_per_m),
                        num(w.albedo),
                        w.phase,
                        if w.centre { " (centre)" } else { "" },
                        opt_num(w.energy_margin),
                        opt_num(w.contrast_margin)
                    ),
                ));
            }
        }
        if let (Some(f), Some(n)) = (s.feasible_points, s.sweep_points) {
            rows.push(("sweep".into(), format!("{f} of {n} (φ, I) points meet both thresholds")));
        }
        rows.push((
            "paper's point".into(),
            format!(
                "φ = 0.14 rad, I = 2.24e5 cd: {} (C = {}, DD = {} m)",
                if s.paper_point.feasible { "feasible" } else { "infeasible" },
                opt_num(s.paper_point.contrast),
                opt_num(s.paper_point.detection_distance_m)
            ),
        ));
        for why in &s.infeasible_because {
            rows.push(("infeasible because".into(), why.clone()));
        }
        rows
    }
}

/// The report's table of the sampled waters: the sampling, the header and a row a water.
pub fn water_table(w: &WaterRecord) -> (String, Vec<Vec<String>>) {
    let rows = w
        .samples
        .iter()
        .map(|x| {
            vec![
                num(x.c_per_m),
                num(x.albedo),
                x.phase.clone(),
                if x.centre { "centre" } else { "corner" }.into(),
                opt_num(x.e_rsum_lx),
                opt_num(x.contrast),
                format!("×{}", opt_num(x.energy_margin)),
                format!("×{}", opt_num(x.contrast_margin)),
                opt_num(x.detection_distance_m),
                if x.binding { "binds" } else { "" }.into(),
            ]
        })
        .collect();
    (w.sampling.clone(), rows)
}
