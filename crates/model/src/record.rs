//! What the model's results look like as records: flat, serialisable, every key carrying its
//! unit (`e_rsum_lx`, `detection_distance_m`). The CLI's JSON and CSV and the Python module's
//! dicts are these records (one definition, not three copies).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::{Detection, Evaluation, Model};

/// One level's share of an evaluation.
#[derive(Debug, Serialize)]
pub struct LevelRecord {
    /// `E_Rsum` of this level's sources \[lx\].
    pub e_rsum_lx: f64,
    /// `L_T` [cd/m²].
    pub target_luminance_cd_m2: f64,
    /// `L(0, r0)` [cd/m²].
    pub path_luminance_cd_m2: f64,
    /// `L(0, r2)` [cd/m²].
    pub background_luminance_cd_m2: f64,
}

/// One evaluation (`uwllf model`).
#[derive(Debug, Serialize)]
pub struct EvaluationRecord {
    /// Range \[m\].
    pub range_m: f64,
    /// Range [AL of c_ref].
    pub range_al: f64,
    /// The target point \[m\].
    pub point_m: [f64; 3],
    /// Level of the range.
    pub layer: &'static str,
    /// `E_Rd` \[lx\].
    pub e_rd_lx: f64,
    /// `E_Rs` \[lx\].
    pub e_rs_lx: f64,
    /// `E_Rsum` \[lx\].
    pub e_rsum_lx: f64,
    /// `L_T` [cd/m²].
    pub target_luminance_cd_m2: f64,
    /// `L(0, r0)` [cd/m²].
    pub path_luminance_cd_m2: f64,
    /// `L(0, r2)` [cd/m²].
    pub background_luminance_cd_m2: f64,
    /// `C`, null when undefined.
    pub contrast: Option<f64>,
    /// `E_Rsum >= E_th`.
    pub energy_ok: bool,
    /// `|C| >= C_th`.
    pub contrast_ok: bool,
    /// Both.
    pub detectable: bool,
    /// Energy and `C >= C_th`.
    pub imaging: bool,
    /// Per level, for the levels that have sources.
    pub per_level: BTreeMap<&'static str, LevelRecord>,
    /// Caveats.
    pub warnings: Vec<String>,
}

impl EvaluationRecord {
    /// The record of `e`, an evaluation of `model`; its warnings are the model's own caveats, then `e`'s.
    pub fn new(e: &Evaluation, model: &Model) -> Self {
        let mut per_level = BTreeMap::new();
        for level in model.beams().iter().map(|b| b.level) {
            per_level.entry(level.name()).or_insert_with(|| LevelRecord {
                e_rsum_lx: e.received.sum_lx()[level],
                target_luminance_cd_m2: e.target_luminance[level],
                path_luminance_cd_m2: e.path_luminance[level],
                background_luminance_cd_m2: e.background_luminance[level],
            });
        }
        let warnings = model.warnings().iter().chain(&e.warnings).map(ToString::to_string).collect();
        EvaluationRecord {
            range_m: e.range_m,
            range_al: e.range_al,
            point_m: e.point_m.to_array(),
            layer: e.layer.name(),
            e_rd_lx: e.received.direct_lx.total(),
            e_rs_lx: e.received.scattered_lx.total(),
            e_rsum_lx: e.e_rsum_lx(),
            target_luminance_cd_m2: e.target_luminance.total(),
            path_luminance_cd_m2: e.path_luminance.total(),
            background_luminance_cd_m2: e.background_luminance.total(),
            contrast: e.contrast,
            energy_ok: e.energy_ok,
            contrast_ok: e.contrast_ok,
            detectable: e.detectable,
            imaging: e.imaging,
            per_level,
            warnings,
        }
    }

    /// The flat row of a CSV file (no per-level map; warnings joined).
    pub fn csv_row(&self) -> EvaluationCsvRow {
        EvaluationCsvRow {
            range_m: self.range_m,
            range_al: self.range_al,
            x_m: self.point_m[0],
            y_m: self.point_m[1],
            z_m: self.point_m[2],
            layer: self.layer,
            e_rd_lx: self.e_rd_lx,
            e_rs_lx: self.e_rs_lx,
            e_rsum_lx: self.e_rsum_lx,
            target_luminance_cd_m2: self.target_luminance_cd_m2,
            path_luminance_cd_m2: self.path_luminance_cd_m2,
            background_luminance_cd_m2: self.background_luminance_cd_m2,
            contrast: self.contrast,
            energy_ok: self.energy_ok,
            contrast_ok: self.contrast_ok,
            detectable: self.detectable,
            imaging: self.imaging,
            warnings: self.warnings.join("; "),
        }
    }
}

/// A CSV row of an evaluation.
#[derive(Debug, Serialize)]
#[allow(missing_docs)]
pub struct EvaluationCsvRow {
    pub range_m: f64,
    pub range_al: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub layer: &'static str,
    pub e_rd_lx: f64,
    pub e_rs_lx: f64,
    pub e_rsum_lx: f64,
    pub target_luminance_cd_m2: f64,
    pub path_luminance_cd_m2: f64,
    pub background_luminance_cd_m2: f64,
    pub contrast: Option<f64>,
    pub energy_ok: bool,
    pub contrast_ok: bool,
    pub detectable: bool,
    pub imaging: bool,
    pub warnings: String,
}

/// The result of `uwllf detect`.
#[derive(Debug, Serialize)]
pub struct DetectionRecord {
    /// DD \[m\], null when never detectable.
    pub detection_distance_m: Option<f64>,
    /// DD [AL of c_ref].
    pub detection_distance_al: Option<f64>,
    /// `"energy"`, `"contrast"` or `"scan_limit"`.
    pub limited_by: &'static str,
    /// Detectable intervals \[m\].
    pub dof_intervals_m: Vec<[f64; 2]>,
    /// One interval from the near range.
    pub full_dof: bool,
    /// Largest range meeting the energy threshold \[m\].
    pub energy_limit_m: Option<f64>,
    /// End of the negative-contrast zone next to the camera \[m\].
    pub negative_contrast_until_m: Option<f64>,
    /// Scan start \[m\].
    pub near_range_m: f64,
    /// Scan end \[m\].
    pub max_range_m: f64,
    /// `E_th` \[lx\].
    pub energy_threshold_lx: f64,
    /// `C_th`.
    pub contrast_threshold: f64,
    /// `c_ref` of the AL figures [1/m].
    pub c_ref_per_m: f64,
    /// Caveats.
    pub warnings: Vec<String>,
}

impl DetectionRecord {
    /// The record of `d`.
    pub fn new(d: &Detection, model: &Model) -> Self {
        let t = model.options().thresholds;
        DetectionRecord {
            detection_distance_m: d.detection_distance_m,
            detection_distance_al: d.detection_distance_al,
            limited_by: d.limited_by.name(),
            dof_intervals_m: d.dof_intervals_m.iter().map(|&(a, b)| [a, b]).collect(),
            full_dof: d.full_dof,
            energy_limit_m: d.energy_limit_m,
            negative_contrast_until_m: d.negative_contrast_until_m,
            near_range_m: d.near_range_m,
            max_range_m: d.max_range_m,
            energy_threshold_lx: t.energy_lx(),
            contrast_threshold: t.contrast(),
            c_ref_per_m: model.scene().water.c_ref_per_m(),
            warnings: d.warnings.iter().map(ToString::to_string).collect(),
        }
    }
}
