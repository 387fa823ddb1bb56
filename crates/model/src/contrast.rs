//! Apparent contrast (paper Eq. 2 and 7, after Mertens; docs/model.md §6).
//!
//! ```text
//! C(r0) = (L_T + L(0, r0) − L(0, r2)) / L(0, r2) = (L_T − L(r0, r2)) / L(0, r2)      (7)
//! L_T   = E_Rsum / (π τ (D/f)² / 4)
//! ```
//!
//! `L_T` is the luminance equivalent of the illuminance received from the target, `L(0, r0)`
//! the path luminance in front of it and `L(0, r2)` the background: the whole line of sight
//! without the target (plus a lit backdrop's own luminance, when the scene has one). `C < 0`
//! close to the camera is physical: the target hides the bright beam crossing behind it.

use uwllf_optics::{Level, Vec3};

use crate::illuminance::ReceivedIlluminance;
use crate::per_level::PerLevel;
use crate::warning::Warning;

/// `C = (L_T + L_path − L_B) / L_B` (Eq. 7); `None` when the background `L_B` is zero and the
/// contrast is undefined.
///
/// ```
/// // A target of 3 cd/m² seen through 1 cd/m² of path luminance against a 2 cd/m² background:
/// // C = (3 + 1 − 2) / 2 = 1.
/// assert_eq!(uwllf_model::contrast::apparent_contrast(3.0, 1.0, 2.0), Some(1.0));
/// ```
pub fn apparent_contrast(
    target_luminance: f64,
    path_luminance: f64,
    background_luminance: f64,
) -> Option<f64> {
    (background_luminance > 0.0)
        .then(|| (target_luminance + path_luminance - background_luminance) / background_luminance)
}

/// Everything the model says about a target at one place.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The target point \[m\] (on the axis for a range).
    pub point_m: Vec3,
    /// Range from the camera \[m\].
    pub range_m: f64,
    /// Range in attenuation lengths of `c_ref`.
    pub range_al: f64,
    /// The level the range falls in (docs/model.md §2).
    pub layer: Level,
    /// `E_Rd`, `E_Rs` per level (Eq. 3–4).
    pub received: ReceivedIlluminance,
    /// `L_T` per level [cd/m²].
    pub target_luminance: PerLevel,
    /// `L(0, r0)` per level [cd/m²]: path luminance in front of the target.
    pub path_luminance: PerLevel,
    /// `L(0, r2)` (plus a backdrop's own luminance) per level [cd/m²]: the background.
    pub background_luminance: PerLevel,
    /// Apparent contrast `C` (Eq. 7); `None` when undefined (zero background).
    pub contrast: Option<f64>,
    /// `E_Rsum >= E_th`.
    pub energy_ok: bool,
    /// `|C| >= C_th` (an undefined contrast counts as met when the target sends light).
    pub contrast_ok: bool,
    /// Detectable: energy and `|C|` thresholds both met (docs/model.md §7).
    pub detectable: bool,
    /// Imaging: energy met and `C >= C_th` (a bright target).
    pub imaging: bool,
    /// Caveats of this result.
    pub warnings: Vec<Warning>,
}

impl Evaluation {
    /// `E_Rsum` over all sources \[lx\] (Eq. 1, 5).
    pub fn e_rsum_lx(&self) -> f64 {
        self.received.total_lx()
    }
}
