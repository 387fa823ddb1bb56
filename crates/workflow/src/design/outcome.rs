//! A design point evaluated exactly by the model (docs/model.md §8, step 3): the received
//! illuminance and apparent contrast at the design range (Eq. 5, Eq. 7), the detection scan
//! (docs/model.md §7) and the beam's width, with the margins over the thresholds.

use serde::Serialize;
use uwllf_design::{DesignProblem, Margins};
use uwllf_model::{Detection, Evaluation, Model};

use crate::error::{Error, Result};

/// How the design point came about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Chosen from the sweep by the policy.
    Chosen,
    /// Given (`--phi-rad` and `--intensity-cd`) and verified.
    Verified,
}

/// A design point evaluated exactly by the model.
pub struct Outcome {
    /// `φ_A` [rad].
    pub phi_rad: f64,
    /// `I_A` [cd].
    pub intensity_cd: f64,
    /// The model with the swept source at the point.
    pub model: Model,
    /// At the design range.
    pub at_design: Evaluation,
    /// The detection scan.
    pub detection: Detection,
    /// Beam width at the design point [m]: `2 l tan(φ / 2)`, `l` the source's distance to it.
    pub beam_width_m: f64,
}

impl Outcome {
    /// The point `(phi_rad [rad], intensity_cd [cd])` of `problem`, evaluated.
    pub fn new(problem: &DesignProblem, phi_rad: f64, intensity_cd: f64) -> Result<Self> {
        let model = problem
            .model_at(phi_rad, intensity_cd)
            .map_err(|e| Error::model("building the model at the design point", e))?;
        let at_design = model.evaluate_range(problem.design_range_m())?;
        let detection = model.detect()?;
        let beam_width_m = 2.0 * problem.source_to_design_point_m() * (0.5 * phi_rad).tan();
        Ok(Outcome { phi_rad, intensity_cd, model, at_design, detection, beam_width_m })
    }

    /// `E_Rsum / E_th` at the design range.
    pub fn energy_margin(&self) -> f64 {
        self.at_design.e_rsum_lx() / self.model.options().thresholds.energy_lx()
    }

    /// `|C| / C_th` at the design range (`None` when C is undefined).
    pub fn contrast_margin(&self) -> Option<f64> {
        self.at_design.contrast.map(|c| c.abs() / self.model.options().thresholds.contrast())
    }

    /// Detectable at the design range with `margins` on both thresholds (within the rounding
    /// of the policy's least intensity; an undefined contrast is judged on energy alone, as
    /// the model does).
    pub fn meets(&self, margins: Margins) -> bool {
        const ROUNDING: f64 = 1.0 - 1e-9;
        self.at_design.detectable
            && self.energy_margin() >= margins.energy() * ROUNDING
            && self.contrast_margin().is_none_or(|m| m >= margins.contrast() * ROUNDING)
    }
}
