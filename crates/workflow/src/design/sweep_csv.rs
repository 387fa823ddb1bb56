//! The sweep as a table: `sweep.csv`, one row a swept point `(φ, I)` with `E_Rsum`, `C`, the
//! verdicts and the detection distance (docs/model.md §8, step 3).

use serde::Serialize;
use uwllf_design::FeasibleRegion;

use crate::error::Result;

/// `sweep.csv` of `region`.
pub fn sweep_csv(region: &FeasibleRegion) -> Result<String> {
    #[derive(Serialize)]
    struct Row {
        phi_rad: f64,
        intensity_cd: f64,
        e_rsum_lx: f64,
        contrast: Option<f64>,
        energy_ok: bool,
        contrast_ok: bool,
        feasible: bool,
        beam_width_m: f64,
        detection_distance_m: Option<f64>,
        limited_by: &'static str,
    }
    let mut rows = Vec::with_capacity(region.cells.len());
    for (i, row) in region.rows.iter().enumerate() {
        for (j, &intensity) in region.intensities_cd.iter().enumerate() {
            let c = region.cell(i, j);
            rows.push(Row {
                phi_rad: row.phi_rad,
                intensity_cd: intensity,
                e_rsum_lx: c.e_rsum_lx,
                contrast: c.contrast,
                energy_ok: c.energy_ok,
                contrast_ok: c.contrast_ok,
                feasible: c.feasible(),
                beam_width_m: row.beam_width_m,
                detection_distance_m: c.detection_distance_m,
                limited_by: c.limited_by.map_or("", uwllf_model::Limit::name),
            });
        }
    }
    crate::table::csv_text(&rows)
}
