//! The model of one scene: Eq. 1–7 evaluated on the camera axis, at any point, over a range
//! of ranges, and the detection scan of docs/model.md §7.

use std::sync::OnceLock;

use rayon::prelude::*;
use uwllf_optics::{Pool, Scene, UnitVec3, Vec3};

use crate::beam_spread::{Beam, Spread};
use crate::contrast::{Evaluation, apparent_contrast};
use crate::detection::{Detection, DetectionSettings, Limit, RANGE_TOLERANCE_M, Thresholds};
use crate::error::Error;
use crate::illuminance::ReceivedIlluminance;
use crate::layer::Levels;
use crate::multiple::green::Provenance;
use crate::multiple::{PencilField, TargetReturn, Walls};
use crate::path::LineOfSight;
use crate::per_level::PerLevel;
use crate::scattering::Scattering;
use crate::warning::Warning;

/// Farthest range the model evaluates \[m\]: 10 km is 200 AL of the clearest ocean water
/// (c ≈ 0.02 /m), far beyond any light; larger ranges are input errors, not numbers.
pub const MAX_RANGE_M: f64 = 1e4;

/// Relative accuracy of every path integral by default. Well below the 1e-6 docs/model.md §6 asks of a
/// result, because the Kronrod error estimate is what is controlled, not the error itself.
pub const DEFAULT_REL_TOL: f64 = 1e-9;

/// Distance \[m\] below which a target is "at" a source or a line of sight passes "through" one.
const AT_SOURCE_M: f64 = 1e-9;

/// How the model is evaluated: the choices the paper leaves open and the detection criteria.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelOptions {
    /// The scattering model (docs/multiple-scattering.md §1).
    pub scattering: Scattering,
    /// Where beam-spread light goes under Duntley's model (docs/model.md §4).
    pub spread: Spread,
    /// Level boundaries (docs/model.md §2).
    pub levels: Levels,
    /// Detection thresholds (docs/model.md §7).
    pub thresholds: Thresholds,
    /// The detection scan.
    pub detection: DetectionSettings,
    /// Relative accuracy of the path integrals.
    pub rel_tol: f64,
    /// Under Duntley's model, light on a surface by the cosine of its incidence (as the Monte
    /// Carlo's board and the multiple-scattering model take it); off by default, the paper's
    /// Eq. 3 (docs/model.md §5). The multiple-scattering model always uses the cosine.
    pub board_cosine: bool,
    /// The pool the camera is in, if any: under the multiple-scattering model its walls and
    /// floor send back part of the lamps' light (docs/multiple-scattering.md §5); Duntley's
    /// model takes open water.
    pub pool: Option<Pool>,
}

impl Default for ModelOptions {
    /// Hemisphere spread, the paper's levels and thresholds, a scan from 0.2 m to 15 AL of
    /// `c_ref = 1.43 /m` in 1 cm steps.
    fn default() -> Self {
        ModelOptions {
            scattering: Scattering::Duntley,
            spread: Spread::Hemisphere,
            levels: Levels::default(),
            thresholds: Thresholds::default(),
            detection: DetectionSettings::new(0.2, 15.0 / 1.43, 0.01).expect("valid defaults"),
            rel_tol: DEFAULT_REL_TOL,
            board_cosine: false,
            pool: None,
        }
    }
}

/// The analytic model of a scene.
#[derive(Debug, Clone)]
pub struct Model {
    scene: Scene,
    options: ModelOptions,
    beams: Vec<Beam>,
    /// `L(0, r2)` per level on the axis, computed once: every on-axis target shares it.
    axis_background: PerLevel,
    warnings: Vec<Warning>,
    /// The target's return under the multiple-scattering model (docs/multiple-scattering.md §4).
    target_return: Option<TargetReturn>,
    /// The pool's walls under the multiple-scattering model (docs/multiple-scattering.md §5).
    walls: Option<Walls>,
    /// The axis's path luminance accumulated on the first on-axis evaluation, under the
    /// multiple-scattering model (a sweep that only scans curves never needs it).
    axis_path: OnceLock<AxisPath>,
    /// How far along the axis [`AxisPath`] reaches \[m\]: the detection scan's end.
    axis_reach_m: f64,
}

/// Segments of [`AxisPath`] over the detection scan's reach.
const AXIS_SEGMENTS: usize = 256;

/// `L(0, s_k)` on the axis at `s_k = k · step_m`, so that `L(0, r)` is one short integral from
/// the node below `r`. The multiple-scattering model's integrand interpolates tables and needs
/// thousands of evaluations for `L(0, r)` at once; a segment needs a few dozen.
#[derive(Debug, Clone)]
struct AxisPath {
    step_m: f64,
    cumulative: Vec<PerLevel>,
    budget_reached: bool,
}

impl AxisPath {
    fn new(axis: &LineOfSight<'_>, reach_m: f64) -> Self {
        let step_m = reach_m / AXIS_SEGMENTS as f64;
        let pieces: Vec<PerLevel> = (0..AXIS_SEGMENTS)
            .into_par_iter()
            .map(|k| axis.luminance(k as f64 * step_m, (k + 1) as f64 * step_m))
            .collect();
        let mut cumulative = Vec::with_capacity(AXIS_SEGMENTS + 1);
        let mut acc = PerLevel::ZERO;
        cumulative.push(acc);
        for p in pieces {
            acc += p;
            cumulative.push(acc);
        }
        AxisPath { step_m, cumulative, budget_reached: axis.budget_reached() }
    }

    /// `L(0, r)`, and whether an integral behind it stopped at the quadrature's budget.
    fn luminance(&self, axis: &LineOfSight<'_>, range_m: f64) -> (PerLevel, bool) {
        let k = ((range_m / self.step_m) as usize).min(AXIS_SEGMENTS);
        let from = k as f64 * self.step_m;
        let path = self.cumulative[k] + axis.luminance(from, range_m);
        (path, self.budget_reached || axis.budget_reached())
    }
}

impl Model {
    /// Prepares `scene` for evaluation under `options`.
    pub fn new(scene: Scene, options: ModelOptions) -> Result<Self, Error> {
        if scene.sources.is_empty() {
            return Err(Error::NoSources);
        }
        crate::error::positive("rel_tol", options.rel_tol, "1")?;
        let exposure = scene.camera.exposure_s();
        // The multiple-scattering model has tables only where the water scatters.
        let multiple = options.scattering == Scattering::Multiple && scene.water.scatters();
        let (pencil, provenance) = match multiple {
            true => {
                let (p, provenance) = PencilField::for_water(&scene.water);
                (Some(p), Some(provenance))
            }
            false => (None, None),
        };
        let beams: Vec<Beam> = scene
            .sources
            .iter()
            .map(|s| {
                Beam::new(s, &scene.water, exposure, options.spread).with_scattering(
                    options.scattering,
                    pencil.as_ref(),
                    &scene.water,
                )
            })
            .collect();
        // The multiple-scattering model interpolates tables, so its integrands have kinks the
        // cuts do not know; 1e-6 is still far below the model's own accuracy.
        let mut options = options;
        if options.scattering == Scattering::Multiple {
            options.rel_tol = options.rel_tol.max(1e-6);
        }
        // Duntley's F(φ) only matters to Duntley's model.
        let duntley = options.scattering == Scattering::Duntley;
        let mut warnings: Vec<Warning> = scene
            .sources
            .iter()
            .zip(&beams)
            .filter(|(_, b)| duntley && b.spread_factor_clamped() && scene.water.scatters())
            .map(|(s, b)| Warning::SpreadFactorClamped {
                source: s.name().to_string(),
                divergence_rad: b.divergence_rad,
                spread_factor: b.spread_factor_unclamped,
            })
            .collect();
        if let Some(Provenance::Rebuilt { path, reason }) = provenance {
            warnings.push(Warning::ScatteringTableRebuilt { path: path.display().to_string(), reason });
        }
        let target_return =
            pencil.as_ref().map(|p| TargetReturn::new(&scene.water, &scene.target, p.clone()));
        let walls = match (&pencil, options.pool) {
            (Some(p), Some(pool)) => Some(Walls::new(pool, &beams, &scene.water, p)),
            _ => None,
        };
        let mut model = Model {
            scene,
            options,
            beams,
            axis_background: PerLevel::ZERO,
            warnings,
            target_return,
            walls,
            axis_path: OnceLock::new(),
            axis_reach_m: 0.0,
        };
        let axis = model.line_of_sight(UnitVec3::Z)?;
        let background = axis.background() + model.backdrop_luminance(UnitVec3::Z);
        let reach_m =
            model.options.detection.max_range_m().min(model.end_along(UnitVec3::Z).unwrap_or(f64::INFINITY));
        let reached = axis.budget_reached();
        model.axis_background = background;
        model.axis_reach_m = reach_m;
        if reached {
            model.warnings.push(Warning::IntegrationBudget { rel_tol: model.options.rel_tol });
        }
        Ok(model)
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The options.
    pub fn options(&self) -> &ModelOptions {
        &self.options
    }

    /// The prepared sources.
    pub fn beams(&self) -> &[Beam] {
        &self.beams
    }

    /// Caveats of the whole model (e.g. clamped beam-spread factors).
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// The background luminance `L(0, r2)` per level on the axis [cd/m²].
    pub fn axis_background(&self) -> PerLevel {
        self.axis_background
    }

    pub(crate) fn backdrop_range_along(&self, direction: UnitVec3) -> Option<f64> {
        let vz = direction.get().z;
        self.scene.backdrop.and_then(|b| (vz > 0.0).then(|| b.range_m() / vz))
    }

    /// Where a line of sight along `direction` ends \[m\]: at the backdrop, or where it leaves
    /// the pool's water under the multiple-scattering model; `None` in open water.
    pub(crate) fn end_along(&self, direction: UnitVec3) -> Option<f64> {
        let backdrop = self.backdrop_range_along(direction);
        match self.walls.as_ref().and_then(|w| w.exit(direction)) {
            Some((exit, _)) => Some(backdrop.map_or(exit, |b| b.min(exit))),
            None => backdrop,
        }
    }

    /// The line of sight along `direction`, refused when it passes through a source.
    pub(crate) fn line_of_sight(&self, direction: UnitVec3) -> Result<LineOfSight<'_>, Error> {
        let end = self.end_along(direction);
        let los = LineOfSight::new(&self.beams, &self.scene.water, direction, end, self.options.rel_tol);
        let los = match &self.walls {
            Some(walls) => {
                los.with_walls(walls.along(direction, end.unwrap_or(MAX_RANGE_M), &self.scene.water))
            }
            None => los,
        };
        let ray = uwllf_optics::Ray { origin: Vec3::ZERO, direction };
        for (source, beam) in self.scene.sources.iter().zip(&self.beams) {
            let clearance = ray.distance_to(beam.position_m);
            if clearance < AT_SOURCE_M {
                return Err(Error::LineOfSightThroughSource {
                    source_name: source.name().to_string(),
                    clearance_m: clearance,
                });
            }
        }
        Ok(los)
    }

    /// Each prepared source with `d = p − position` and `l = |d|`, an error for a point at a
    /// source (`range_m` is the target's range, for the message). Called for every evaluated
    /// point, so it allocates nothing.
    fn sources_to(&self, p: Vec3, range_m: f64) -> impl Iterator<Item = Result<(&Beam, Vec3, f64), Error>> {
        self.scene.sources.iter().zip(&self.beams).map(move |(source, beam)| {
            let d = p - beam.position_m;
            let l = d.length();
            if l < AT_SOURCE_M {
                return Err(Error::TargetAtSource {
                    source_name: source.name().to_string(),
                    range_m,
                    distance_m: l,
                });
            }
            Ok((beam, d, l))
        })
    }

    /// Refuses a point `p` at a source ([`Model::sources_to`]).
    fn clear_of_sources(&self, p: Vec3, range_m: f64) -> Result<(), Error> {
        self.sources_to(p, range_m).try_for_each(|s| s.map(drop))
    }

    /// `E_src` per level \[lx\] at `p`, refusing a point at a source; with
    /// [`ModelOptions::board_cosine`], on a face towards the camera by the cosine of each
    /// source's incidence.
    fn source_irradiance(&self, p: Vec3) -> Result<PerLevel, Error> {
        let mut e = PerLevel::ZERO;
        let view = p.normalize_or_zero();
        for source in self.sources_to(p, p.length()) {
            let (beam, d, l) = source?;
            let cosine = if self.options.board_cosine { (d.dot(view) / l).max(0.0) } else { 1.0 };
            e.add_to(beam.level, beam.irradiance_at(d, l) * cosine);
        }
        Ok(e)
    }

    /// The luminance [cd/m²] a Lambertian surface of reflectance `rho` at `p` sends to the
    /// camera, with what it receives: `E_Rsum / (π τ (D/f)² / 4)` (docs/model.md §6). Every source lights
    /// it through `E_src` with its own cone test (docs/model.md §4–5); the renderer shades surfaces so.
    pub fn surface_luminance(&self, p: Vec3, rho: f64) -> Result<(ReceivedIlluminance, PerLevel), Error> {
        if self.options.scattering == Scattering::Multiple {
            return self.surface_luminance_multiple(p, rho);
        }
        let e_src = self.source_irradiance(p)?;
        let received =
            ReceivedIlluminance::new(e_src, &self.scene.water, &self.scene.camera, rho, p.length());
        let luminance = received.sum_lx() * (1.0 / self.scene.camera.luminance_to_illuminance());
        Ok((received, luminance))
    }

    /// The illuminance \[lx\] per level on a small patch at `p` facing the camera, as the model
    /// lights a target there: `E_src` under Duntley's model (Eq. 3–5, by the cosine of the
    /// incidence only with [`ModelOptions::board_cosine`]); under the multiple-scattering model
    /// each unscattered cone by that cosine plus the lamps' scattered light there
    /// (docs/multiple-scattering.md §3), and in a pool its walls' light (§5). What lights the point, before any of it returns to
    /// the camera: the map of the levels (paper Fig. 1) needs no more. `None` at a source.
    pub fn light_at(&self, p: Vec3) -> Option<PerLevel> {
        match self.options.scattering {
            Scattering::Multiple => {
                self.clear_of_sources(p, p.length()).ok()?;
                Some(self.face_irradiance(p, -p.normalize_or_zero()))
            }
            Scattering::Duntley => self.source_irradiance(p).ok(),
        }
    }

    /// Under the multiple-scattering model, the irradiance per level at `q` on a face towards
    /// `facing` (a unit vector into the water it faces): the unscattered beams by the cosine of
    /// their incidence plus the lamps' scattered light, and a pool's walls' light; nothing from
    /// a source `q` is at.
    fn face_irradiance(&self, q: Vec3, facing: Vec3) -> PerLevel {
        // In a pool, its walls' light too (docs/multiple-scattering.md §5).
        let walls = self.walls.as_ref().map_or(PerLevel::ZERO, |w| w.irradiance(q, facing));
        lamps_on_face(&self.beams, q, facing) + walls
    }

    /// [`Model::surface_luminance`] under the multiple-scattering model: a target facing the
    /// camera at `p`, lit by each lamp's unscattered cone (by the cosine of its incidence) and
    /// its scattered light on the face (docs/multiple-scattering.md §3); the camera sees its
    /// centre through [`TargetReturn::luminance`], the forward-scattered light of the whole
    /// target included (§4), each lamp's light summed on its own.
    fn surface_luminance_multiple(
        &self,
        p: Vec3,
        rho: f64,
    ) -> Result<(ReceivedIlluminance, PerLevel), Error> {
        let r = p.length();
        let away = UnitVec3::new("point_m", p)?.get();
        let facing = -away;
        let water = &self.scene.water;
        let c = water.c_per_m();
        self.clear_of_sources(p, r)?;
        let camera = &self.scene.camera;
        let factor = rho * camera.tau() * camera.aperture_ratio() * camera.aperture_ratio() / 4.0;
        // The unscattered beams at the face's centre by the cosine of their incidence on a face
        // towards the camera (the return below adds the lamps' scattered light).
        let mut core = PerLevel::ZERO;
        for beam in &self.beams {
            core.add_to(beam.level, beam_face_irradiance(beam, p, facing, 0.0, false).0);
        }
        let direct = core * ((-c * r).exp() * factor);
        let total = match &self.target_return {
            Some(target) => {
                // The target's plane: e1 horizontal, e2 up for a target on the axis.
                let e1 = Vec3::Y.cross(away).try_normalize().unwrap_or(Vec3::X);
                let e2 = away.cross(e1);
                // A target in the plane y = 0 sees the same light above and below that plane
                // from a lamp in it (placed and aimed): e2 is ±y there.
                let mirrored = |k: usize| {
                    let b = &self.beams[k];
                    p.y == 0.0 && b.position_m.y == 0.0 && b.cone.axis.get().y == 0.0
                };
                // Irradiance, not luminance: ρ/π and the camera's factor are common to all points.
                let at = |k: usize, x: f64, y: f64, half_width_m: f64, scattered: bool| {
                    let beam = &self.beams[k];
                    let (direct, scattered) =
                        beam_face_irradiance(beam, p + e1 * x + e2 * y, facing, half_width_m, scattered);
                    let (mut d, mut s) = (PerLevel::ZERO, PerLevel::ZERO);
                    d.add_to(beam.level, direct);
                    s.add_to(beam.level, scattered);
                    (d, s)
                };
                let walls = self.walls.as_ref().map_or(PerLevel::ZERO, |w| w.irradiance(p, facing));
                (target.luminance(r, self.beams.len(), mirrored, at) + walls * target.evenly_lit_share(r))
                    * factor
            }
            None => direct,
        };
        let received = ReceivedIlluminance { direct_lx: direct, scattered_lx: total - direct };
        let luminance = received.sum_lx() * (1.0 / camera.luminance_to_illuminance());
        Ok((received, luminance))
    }

    /// A lit backdrop's own luminance along `direction` (0 without one, or where it is black),
    /// or the pool's wall's where the line of sight ends on one first (through the water's
    /// attenuation, without the return's blur).
    pub(crate) fn backdrop_luminance(&self, direction: UnitVec3) -> PerLevel {
        let backdrop = self.backdrop_range_along(direction);
        if let Some(walls) = &self.walls
            && let Some((exit, true)) = walls.exit(direction)
            && backdrop.is_none_or(|b| exit < b)
        {
            let q = direction.get() * exit;
            let c = self.scene.water.c_per_m();
            return walls.luminance_at(q, walls.normal_at(q), &self.beams) * (-c * exit).exp();
        }
        match (self.scene.backdrop, backdrop) {
            (Some(b), Some(s)) if b.reflectance() > 0.0 => self
                .surface_luminance(direction.get() * s, b.reflectance())
                .map(|(_, l)| l)
                .unwrap_or(PerLevel::ZERO),
            _ => PerLevel::ZERO,
        }
    }

    fn check_range(&self, range_m: f64, direction: UnitVec3) -> Result<(), Error> {
        crate::error::positive("range_m", range_m, "m")?;
        if range_m > MAX_RANGE_M {
            return Err(Error::TooFar { quantity: "range_m", value_m: range_m, max_m: MAX_RANGE_M });
        }
        if let Some(end) = self.backdrop_range_along(direction)
            && range_m >= end
        {
            return Err(Error::TargetBeyondBackdrop { range_m, backdrop_m: end });
        }
        Ok(())
    }

    /// Under the multiple-scattering model, the part of the path in front of a target at `point`
    /// that the target hides (docs/multiple-scattering.md §3); `None` under Duntley's model, or
    /// where the line of sight cannot be taken (through a source).
    pub(crate) fn target_shadow(&self, point: Vec3) -> Option<PerLevel> {
        let target = self.target_return.as_ref()?;
        let direction = UnitVec3::new("point_m", point).ok()?;
        Some(
            LineOfSight::bare(&self.beams, &self.scene.water, direction)
                .target_shadow(point.length(), target),
        )
    }

    /// Assembles an evaluation from the target point, its path luminance and the background.
    fn assemble(
        &self,
        point: Vec3,
        path_luminance: PerLevel,
        background_luminance: PerLevel,
    ) -> Result<Evaluation, Error> {
        let range_m = point.length();
        let (received, target_luminance) = self.surface_luminance(point, self.scene.target.reflectance())?;
        let path_luminance = match self.target_shadow(point) {
            Some(shadow) => path_luminance - shadow,
            None => path_luminance,
        };
        let range_al = self.scene.water.range_al(range_m);
        let contrast =
            apparent_contrast(target_luminance.total(), path_luminance.total(), background_luminance.total());
        let t = &self.options.thresholds;
        let energy_ok = received.total_lx() >= t.energy_lx();
        let mut warnings = Vec::new();
        let contrast_ok = match contrast {
            Some(c) => c.abs() >= t.contrast(),
            None => {
                warnings.push(Warning::ContrastUndefined { range_m });
                target_luminance.total() > 0.0
            }
        };
        Ok(Evaluation {
            point_m: point,
            range_m,
            range_al,
            layer: self.options.levels.classify(range_al),
            received,
            target_luminance,
            path_luminance,
            background_luminance,
            contrast,
            energy_ok,
            contrast_ok,
            detectable: energy_ok && contrast_ok,
            imaging: energy_ok && contrast.is_none_or(|c| c >= t.contrast()),
            warnings,
        })
    }

    /// The target on the camera axis at `range_m` \[m\] (Eq. 3–7).
    pub fn evaluate_range(&self, range_m: f64) -> Result<Evaluation, Error> {
        self.check_range(range_m, UnitVec3::Z)?;
        let axis = self.line_of_sight(UnitVec3::Z)?;
        let (path, reached) = match &self.target_return {
            Some(_) => self
                .axis_path
                .get_or_init(|| AxisPath::new(&axis, self.axis_reach_m))
                .luminance(&axis, range_m),
            None => (axis.luminance(0.0, range_m), false),
        };
        let e = self.assemble(Vec3::new(0.0, 0.0, range_m), path, self.axis_background)?;
        Ok(self.noting_budget(e, reached || axis.budget_reached()))
    }

    /// `e`, with a warning when an integral behind it stopped at the quadrature's budget.
    fn noting_budget(&self, mut e: Evaluation, reached: bool) -> Evaluation {
        if reached {
            e.warnings.push(Warning::IntegrationBudget { rel_tol: self.options.rel_tol });
        }
        e
    }

    /// A small target facing the camera at an arbitrary point `A(x, y, z)` \[m\], seen along the
    /// line of sight through it (Eq. 1–2 as a field, docs/model.md §6).
    pub fn evaluate_point(&self, point_m: Vec3) -> Result<Evaluation, Error> {
        let point_m = uwllf_optics::geometry::finite_point("point_m", point_m)?;
        if point_m.abs().max_element() > MAX_RANGE_M {
            return Err(Error::TooFar {
                quantity: "point_m",
                value_m: point_m.abs().max_element(),
                max_m: MAX_RANGE_M,
            });
        }
        let direction = UnitVec3::new("point_m", point_m)?;
        let range_m = point_m.length();
        self.check_range(range_m, direction)?;
        let los = self.line_of_sight(direction)?;
        let background = los.background() + self.backdrop_luminance(direction);
        let e = self.assemble(point_m, los.luminance(0.0, range_m), background)?;
        Ok(self.noting_budget(e, los.budget_reached()))
    }

    /// The target on the axis at each of `ranges_m` (ascending) \[m\]. The path luminance is
    /// accumulated piece by piece, the pieces integrated in parallel.
    pub fn curve(&self, ranges_m: &[f64]) -> Result<Vec<Evaluation>, Error> {
        for (i, &r) in ranges_m.iter().enumerate() {
            self.check_range(r, UnitVec3::Z)?;
            if i > 0 && r < ranges_m[i - 1] {
                return Err(Error::EmptyInterval {
                    quantity: "curve ranges",
                    from_m: ranges_m[i - 1],
                    to_m: r,
                });
            }
        }
        let (paths, reached) = self.cumulative_path(ranges_m)?;
        ranges_m
            .par_iter()
            .zip(paths.par_iter())
            .map(|(&r, &path)| {
                let e = self.assemble(Vec3::new(0.0, 0.0, r), path, self.axis_background)?;
                Ok(self.noting_budget(e, reached))
            })
            .collect()
    }

    /// `L(0, r_j)` on the axis for ascending `r_j`, and whether an integral stopped at the
    /// quadrature's budget.
    fn cumulative_path(&self, ranges_m: &[f64]) -> Result<(Vec<PerLevel>, bool), Error> {
        let axis = self.line_of_sight(UnitVec3::Z)?;
        let span = |j: usize| (if j == 0 { 0.0 } else { ranges_m[j - 1] }, ranges_m[j]);
        // Each piece's first rule at once, then each finished with the path in front of it: a
        // piece needs no more absolute accuracy than the tolerance of `L(0, r_j)`, not of
        // itself (the design sweep's pieces: 169 evaluations each instead of 262). A piece
        // with a cut in it is integrated whole at once.
        let first: Vec<Result<(PerLevel, f64), PerLevel>> = (0..ranges_m.len())
            .into_par_iter()
            .map(|j| {
                let (a, b) = span(j);
                axis.first_rule(a, b).ok_or_else(|| axis.luminance(a, b))
            })
            .collect();
        let in_front: Vec<f64> = first
            .iter()
            .scan(0.0, |sum, piece| {
                let before = *sum;
                *sum += piece.map_or_else(|whole| whole.total(), |(rule, _)| rule.total());
                Some(before)
            })
            .collect();
        let pieces: Vec<PerLevel> = (0..ranges_m.len())
            .into_par_iter()
            .map(|j| {
                let (a, b) = span(j);
                first[j].map_or_else(|whole| whole, |rule| axis.finish_after(in_front[j], a, b, rule))
            })
            .collect();
        let mut acc = PerLevel::ZERO;
        let paths = pieces
            .into_iter()
            .map(|p| {
                acc += p;
                acc
            })
            .collect();
        Ok((paths, axis.budget_reached()))
    }

    /// The detection scan of docs/model.md §7: detection distance, what limits it, and the depth of
    /// field.
    pub fn detect(&self) -> Result<Detection, Error> {
        let settings = self.options.detection;
        let limit = self.end_along(UnitVec3::Z).map_or(f64::INFINITY, |b| b * (1.0 - 1e-9));
        let ranges = settings.ranges(limit);
        let axis = self.line_of_sight(UnitVec3::Z)?;
        let (paths, scan_budget_reached) = self.cumulative_path(&ranges)?;
        let scan: Vec<Evaluation> = ranges
            .par_iter()
            .zip(paths.par_iter())
            .map(|(&r, &path)| self.assemble(Vec3::new(0.0, 0.0, r), path, self.axis_background))
            .collect::<Result<_, _>>()?;

        // Evaluates between scan points j and j + 1, reusing L(0, r_j).
        let between = |j: usize, r: f64| -> Result<Evaluation, Error> {
            let path = paths[j] + axis.luminance(ranges[j], r);
            self.assemble(Vec3::new(0.0, 0.0, r), path, self.axis_background)
        };
        // Where `pred` changes between scan points j and j + 1, to RANGE_TOLERANCE_M; returns
        // the last range where it holds as at j, and the evaluation just past it.
        let boundary = |j: usize, pred: &dyn Fn(&Evaluation) -> bool| -> Result<(f64, Evaluation), Error> {
            let (mut lo, mut hi) = (ranges[j], ranges[j + 1]);
            let at_lo = pred(&scan[j]);
            let mut past = scan[j + 1].clone();
            while hi - lo > RANGE_TOLERANCE_M {
                let mid = 0.5 * (lo + hi);
                let e = between(j, mid)?;
                if pred(&e) == at_lo {
                    lo = mid;
                } else {
                    hi = mid;
                    past = e;
                }
            }
            Ok((lo, past))
        };

        let last = scan.len() - 1;
        let detectable = |e: &Evaluation| e.detectable;
        let mut intervals = Vec::new();
        let mut limited_by = None;
        let mut j = 0;
        while j <= last {
            if !scan[j].detectable {
                j += 1;
                continue;
            }
            let start = if j == 0 { ranges[0] } else { boundary(j - 1, &detectable)?.0 };
            let mut k = j;
            while k < last && scan[k + 1].detectable {
                k += 1;
            }
            let end = if k == last {
                limited_by = Some(Limit::ScanLimit);
                ranges[last]
            } else {
                let (end, past) = boundary(k, &detectable)?;
                limited_by = Some(if past.energy_ok { Limit::Contrast } else { Limit::Energy });
                end
            };
            intervals.push((start, end));
            j = k + 1;
        }

        let mut warnings = self.warnings.clone();
        let dd = intervals.last().map(|&(_, end)| end);
        let limited_by = match limited_by {
            Some(l) => l,
            None => {
                warnings
                    .push(Warning::NeverDetectable { near_range_m: ranges[0], max_range_m: ranges[last] });
                if scan[0].energy_ok { Limit::Contrast } else { Limit::Energy }
            }
        };
        if limited_by == Limit::ScanLimit {
            warnings.push(Warning::DetectableAtScanLimit { max_range_m: ranges[last] });
        }

        let energy_ok = |e: &Evaluation| e.energy_ok;
        let energy_limit_m = match scan.iter().rposition(|e| e.energy_ok) {
            None => None,
            Some(i) if i == last => Some(ranges[last]),
            Some(i) => Some(boundary(i, &energy_ok)?.0),
        };
        let negative = |e: &Evaluation| e.contrast.is_some_and(|c| c < 0.0);
        let negative_contrast_until_m = if negative(&scan[0]) {
            match scan.iter().position(|e| !negative(e)) {
                None => Some(ranges[last]),
                Some(i) => Some(boundary(i - 1, &negative)?.0),
            }
        } else {
            None
        };
        if let Some(w) = scan.iter().flat_map(|e| e.warnings.iter()).next() {
            warnings.push(w.clone());
        }
        if scan_budget_reached || axis.budget_reached() {
            warnings.push(Warning::IntegrationBudget { rel_tol: self.options.rel_tol });
        }

        let full_dof = intervals.len() == 1 && intervals[0].0 == ranges[0];
        Ok(Detection {
            detection_distance_m: dd,
            detection_distance_al: dd.map(|d| self.scene.water.range_al(d)),
            limited_by,
            dof_intervals_m: intervals,
            full_dof,
            energy_limit_m,
            negative_contrast_until_m,
            near_range_m: ranges[0],
            max_range_m: ranges[last],
            warnings,
        })
    }
}

/// Every lamp's light per level \[lx\] at `q` on a face towards `facing` (a unit vector into the
/// water it faces): [`beam_face_irradiance`] at the point, unscattered and scattered, summed.
pub(crate) fn lamps_on_face(beams: &[Beam], q: Vec3, facing: Vec3) -> PerLevel {
    let mut all = PerLevel::ZERO;
    for beam in beams {
        let (direct, scattered) = beam_face_irradiance(beam, q, facing, 0.0, true);
        all.add_to(beam.level, direct + scattered);
    }
    all
}

/// One lamp's irradiance \[lx\] at `q` on a face towards `facing` (a unit vector into the water
/// it faces), (its unscattered cone by the cosine of its incidence, averaged over a patch
/// `half_width_m` \[m\] wide either way ([`Beam::unscattered_over`]; 0 for the point), its
/// scattered light there when `scattered` and the model has it); nothing from a lamp `q` is at.
#[inline]
pub(crate) fn beam_face_irradiance(
    beam: &Beam,
    q: Vec3,
    facing: Vec3,
    half_width_m: f64,
    scattered: bool,
) -> (f64, f64) {
    let d = q - beam.position_m;
    let l = d.length();
    if l < AT_SOURCE_M {
        return (0.0, 0.0);
    }
    let direct = beam.unscattered_over(d, l, half_width_m / l) * (-d.dot(facing) / l).max(0.0);
    let scattered = match &beam.multiple {
        Some(m) if scattered => beam.intensity_cd * m.planar_per_cd(d, l, facing),
        _ => 0.0,
    };
    (direct, scattered)
}
