//! The paper's design case (Table 2, Eq. 8–9; docs/model.md §5), as library values: the one place the
//! tests, benchmarks and examples take it from. The embedded default scenario file describes
//! the same rig, and a CLI test checks that the two agree.

use crate::camera::{Camera, FieldOfView};
use crate::geometry::Vec3;
use crate::phase::{PetzoldWater, Phase, Tabulated};
use crate::scene::Scene;
use crate::source::{Aim, Level, LightSource};
use crate::target::Target;
use crate::water::Water;

/// The design range `r` [m] (Table 2).
pub const DESIGN_RANGE_M: f64 = 5.10;
/// Beam attenuation `c = OL / r = 7 / 5.10` [1/m] (Table 2).
pub const C_PER_M: f64 = 7.0 / 5.10;
/// Petzold's turbid harbor albedo, `b / c = 1.824 / 2.190` (docs/model.md §1).
pub const ALBEDO: f64 = 1.824 / 2.190;
/// The reference attenuation of the paper's AL, 532 nm [1/m] (Section III).
pub const C_REF_PER_M: f64 = 1.43;
/// The optic-axis distance `S0` [m] (Table 2).
pub const S0_M: f64 = 1.35;
/// `φ_A` [rad] (Eq. 8).
pub const PHI_A_RAD: f64 = 0.14;
/// `I_A` [cd] (Eq. 9).
pub const I_A_CD: f64 = 2.24e5;

/// The design water with albedo `albedo` (the paper's is [`ALBEDO`]; 0 gives water that does
/// not scatter, for Beer–Lambert checks): `c = 7 / 5.10`, `k = c / 2.7`, `c_ref = 1.43`,
/// Petzold's turbid harbor phase function.
pub fn water(albedo: f64) -> Water {
    let phase = Phase::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor));
    Water::with_default_k(C_PER_M, albedo, phase)
        .and_then(|w| w.with_reference_attenuation(C_REF_PER_M))
        .expect("the paper's water is valid")
}

/// The camera: `τ = 0.9`, `D/f = 1/1.4`, Outland UWC-325 sensitivity 0.001 lx, 40 ms exposure,
/// 640 × 480, 70° diagonal in water.
pub fn camera() -> Camera {
    Camera::new(0.9, 1.0 / 1.4, 0.001, 0.04, (640, 480), FieldOfView::DiagonalInWater(70f64.to_radians()))
        .expect("the paper's camera is valid")
}

/// The RDLF source `S0` off the axis, aimed at the design point, with divergence `φ` [rad] and
/// intensity `I` [cd] (the paper's: [`PHI_A_RAD`], [`I_A_CD`]).
pub fn source(divergence_rad: f64, intensity_cd: f64) -> LightSource {
    LightSource::new(
        "RDLF",
        Level::Rdlf,
        Vec3::new(S0_M, 0.0, 0.0),
        Aim::Point(Vec3::new(0.0, 0.0, DESIGN_RANGE_M)),
        divergence_rad,
        intensity_cd,
    )
    .expect("a valid divergence and intensity")
}

/// The board: `ρ = 0.6`, 0.54 m × 0.45 m, at the design range.
pub fn target() -> Target {
    Target::new(0.6, 0.54, 0.45, DESIGN_RANGE_M).expect("the paper's target is valid")
}

/// The whole design case with the given water and sources.
pub fn scene_with(water: Water, sources: Vec<LightSource>) -> Scene {
    Scene { water, camera: camera(), target: target(), sources, backdrop: None }
}

/// The paper's design case: Table 2 with the source of Eq. 8–9.
pub fn design_case() -> Scene {
    scene_with(water(ALBEDO), vec![source(PHI_A_RAD, I_A_CD)])
}
