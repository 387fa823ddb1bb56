//! Step 2 of the method: the model simplified to the swept source's `φ` and `I` (docs/model.md §8).
//!
//! Every quantity of the model is a sum over sources of terms linear in each source's
//! intensity (Eq. 1, 3–6). So the swept source is modelled once per `φ` at 1 cd, the other
//! sources once in all, and any `I` is an affine combination: `E_Rsum(φ, I) = E_o + I e(φ)`,
//! likewise `L_T`, `L(0, r0)` and `L(0, r2)`. For a lone source `C(φ)` does not depend on `I`.

use uwllf_model::{Evaluation, Model, ModelOptions};
use uwllf_optics::{LightSource, Scene, Vec3};

use crate::error::{Error, positive};
use crate::margin::Margins;

/// The luminous quantities at one range that Eq. 7 combines, for 1 cd of the swept source or
/// for the fixed sources.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Response {
    /// `E_Rsum` [lx].
    pub e_rsum_lx: f64,
    /// `L_T` [cd/m²].
    pub target_luminance: f64,
    /// `L(0, r0)` [cd/m²].
    pub path_luminance: f64,
    /// `L(0, r2)` [cd/m²].
    pub background_luminance: f64,
}

impl Response {
    /// The response of an evaluation.
    pub fn from_evaluation(e: &Evaluation) -> Self {
        Response {
            e_rsum_lx: e.e_rsum_lx(),
            target_luminance: e.target_luminance.total(),
            path_luminance: e.path_luminance.total(),
            background_luminance: e.background_luminance.total(),
        }
    }

    /// `fixed + intensity · self`: the response with the swept source at `intensity_cd`.
    pub fn at(&self, intensity_cd: f64, fixed: &Response) -> Response {
        Response {
            e_rsum_lx: fixed.e_rsum_lx + intensity_cd * self.e_rsum_lx,
            target_luminance: fixed.target_luminance + intensity_cd * self.target_luminance,
            path_luminance: fixed.path_luminance + intensity_cd * self.path_luminance,
            background_luminance: fixed.background_luminance + intensity_cd * self.background_luminance,
        }
    }

    /// Eq. 7; `None` where the background is zero.
    pub fn contrast(&self) -> Option<f64> {
        uwllf_model::contrast::apparent_contrast(
            self.target_luminance,
            self.path_luminance,
            self.background_luminance,
        )
    }
}

/// The scene with one source to design, at a design range.
#[derive(Debug, Clone)]
pub struct DesignProblem {
    scene: Scene,
    options: ModelOptions,
    source_index: usize,
    design_range_m: f64,
    fixed: Option<Model>,
    margins: Margins,
    required: uwllf_model::Thresholds,
}

impl DesignProblem {
    /// Design source `source_index` of `scene` for a target at `design_range_m` [m] on the
    /// axis; the other sources stay as they are.
    pub fn new(
        scene: Scene,
        options: ModelOptions,
        source_index: usize,
        design_range_m: f64,
    ) -> Result<Self, Error> {
        if source_index >= scene.sources.len() {
            return Err(Error::NoSuchSource { index: source_index, count: scene.sources.len() });
        }
        let design_range_m = positive("design_range_m", design_range_m, "m")?;
        let mut fixed_scene = scene.clone();
        fixed_scene.sources.remove(source_index);
        let fixed =
            if fixed_scene.sources.is_empty() { None } else { Some(Model::new(fixed_scene, options)?) };
        let required = options.thresholds;
        let problem = DesignProblem {
            scene,
            options,
            source_index,
            design_range_m,
            fixed,
            margins: Margins::default(),
            required,
        };
        // Refuse a geometry the model cannot evaluate now, not in the middle of a sweep.
        problem.swept_model(problem.swept_source().divergence_rad())?.evaluate_range(design_range_m)?;
        Ok(problem)
    }

    /// The problem with the design required to meet `margins` times the thresholds.
    pub fn with_margins(self, margins: Margins) -> Result<Self, Error> {
        let required = margins.required(&self.options.thresholds)?;
        Ok(DesignProblem { margins, required, ..self })
    }

    /// The margins on the thresholds.
    pub fn margins(&self) -> Margins {
        self.margins
    }

    /// What the design must meet at the design range: `X · E_th` and `Y · C_th` (the model's
    /// own thresholds, which define the detection distance, times the [`Margins`]).
    pub fn required_thresholds(&self) -> uwllf_model::Thresholds {
        self.required
    }

    /// The scene as given.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The model options.
    pub fn options(&self) -> &ModelOptions {
        &self.options
    }

    /// The design range [m].
    pub fn design_range_m(&self) -> f64 {
        self.design_range_m
    }

    /// Index of the swept source.
    pub fn source_index(&self) -> usize {
        self.source_index
    }

    /// The swept source as given.
    pub fn swept_source(&self) -> &LightSource {
        &self.scene.sources[self.source_index]
    }

    /// Distance [m] from the swept source to the design point.
    pub fn source_to_design_point_m(&self) -> f64 {
        (Vec3::new(0.0, 0.0, self.design_range_m) - self.swept_source().position_m()).length()
    }

    /// The swept source with divergence `φ` and on-axis intensity `I` (one continuous unit:
    /// the design's `I` is the whole source's, docs/model.md §8).
    pub fn source_at(&self, phi_rad: f64, intensity_cd: f64) -> Result<LightSource, Error> {
        let s = self.swept_source();
        Ok(LightSource::new(s.name(), s.level(), s.position_m(), s.aim(), phi_rad, intensity_cd)?)
    }

    /// The whole scene with the swept source at (`φ`, `I`).
    pub fn scene_at(&self, phi_rad: f64, intensity_cd: f64) -> Result<Scene, Error> {
        let mut scene = self.scene.clone();
        scene.sources[self.source_index] = self.source_at(phi_rad, intensity_cd)?;
        Ok(scene)
    }

    /// The model of the swept source alone at 1 cd.
    pub fn swept_model(&self, phi_rad: f64) -> Result<Model, Error> {
        let mut scene = self.scene.clone();
        scene.sources = vec![self.source_at(phi_rad, 1.0)?];
        Ok(Model::new(scene, self.options)?)
    }

    /// The model of the whole scene with the swept source at (`φ`, `I`).
    pub fn model_at(&self, phi_rad: f64, intensity_cd: f64) -> Result<Model, Error> {
        Ok(Model::new(self.scene_at(phi_rad, intensity_cd)?, self.options)?)
    }

    /// The response of the fixed sources at each of `ranges_m` (zero without any).
    pub fn fixed_responses(&self, ranges_m: &[f64]) -> Result<Vec<Response>, Error> {
        match &self.fixed {
            None => Ok(vec![Response::default(); ranges_m.len()]),
            Some(m) => Ok(m.curve(ranges_m)?.iter().map(Response::from_evaluation).collect()),
        }
    }

    /// The response per cd of the swept source at divergence `φ`, at each of `ranges_m`.
    pub fn swept_responses(&self, phi_rad: f64, ranges_m: &[f64]) -> Result<Vec<Response>, Error> {
        Ok(self.swept_model(phi_rad)?.curve(ranges_m)?.iter().map(Response::from_evaluation).collect())
    }
}
