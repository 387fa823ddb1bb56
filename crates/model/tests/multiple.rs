//! The multiple-scattering model (docs/multiple-scattering.md) against values worked out
//! independently, and its invariants.

mod common;

use common::{assert_rel, brute_force, scene_with, source, water};
use proptest::prelude::*;
use uwllf_model::{Model, ModelOptions, Scattering};
use uwllf_optics::{Scene, Vec3, paper};

fn multiple(scene: Scene) -> Model {
    Model::new(scene, ModelOptions { scattering: Scattering::Multiple, ..ModelOptions::default() }).unwrap()
}

fn design_case(albedo: f64) -> Scene {
    scene_with(water(albedo), vec![source(paper::PHI_A_RAD, paper::I_A_CD)])
}

/// The unscattered beam of the design case at `p` [lx] (inside its cone), and the cosine of its
/// incidence on a face towards the camera.
fn beam_at(scene: &Scene, p: Vec3) -> (f64, f64) {
    let s = &scene.sources[0];
    let d = p - s.position_m();
    let l = d.length();
    let inside = s.cone().contains(p);
    let e = if inside { s.intensity_cd() * (-scene.water.c_per_m() * l).exp() / (l * l) } else { 0.0 };
    (e, d.z / l)
}

#[test]
fn without_multiple_scattering_it_is_exact_single_scattering() {
    // X-Val: with albedo 1e-10 everything but single scattering is ~1e-8 of it (double
    // scattering is ~80 times single at albedo 0.83 here, and scales with the albedo). The reference is
    // Eq. 6 with the unscattered beam alone, by brute force (no cone geometry, no model code):
    // dL = e^{−c s} · I e^{−c l} / l² · [inside the cone] · b p(θ).
    let scene = design_case(1e-10);
    let m = multiple(scene.clone());
    let w = &scene.water;
    let integrand = |s: f64| {
        let p = Vec3::new(0.0, 0.0, s);
        let (e, _) = beam_at(&scene, p);
        let d = p - scene.sources[0].position_m();
        let cos_theta = -d.z / d.length();
        (-w.c_per_m() * s).exp() * e * w.volume_scattering(cos_theta)
    };
    let background = brute_force(integrand, 0.0, 40.0, 400_000);
    let at = m.evaluate_range(paper::DESIGN_RANGE_M).unwrap();
    assert_rel(at.background_luminance.total(), background, 1e-6, "background");
    let path = brute_force(integrand, 0.0, paper::DESIGN_RANGE_M, 400_000);
    assert_rel(at.path_luminance.total(), path, 1e-6, "path in front of the target");
    // The target: ρ/π · E cos ι · e^{−c r}.
    let p = Vec3::new(0.0, 0.0, paper::DESIGN_RANGE_M);
    let (e, cos) = beam_at(&scene, p);
    let rho = scene.target.reflectance();
    let lt = rho / std::f64::consts::PI * e * cos * (-w.c_per_m() * paper::DESIGN_RANGE_M).exp();
    assert_rel(at.target_luminance.total(), lt, 1e-6, "target luminance");
}

#[test]
fn without_scattering_it_is_beer_lambert() {
    let scene = design_case(0.0);
    let m = multiple(scene.clone());
    for r in [1.0, 5.1, 8.0] {
        let at = m.evaluate_range(r).unwrap();
        assert_eq!(at.path_luminance.total(), 0.0);
        assert_eq!(at.background_luminance.total(), 0.0);
        let p = Vec3::new(0.0, 0.0, r);
        let (e, cos) = beam_at(&scene, p);
        let lt =
            scene.target.reflectance() / std::f64::consts::PI * e * cos * (-scene.water.c_per_m() * r).exp();
        if lt == 0.0 {
            assert_eq!(at.target_luminance.total(), 0.0, "at {r} m");
        } else {
            assert_rel(at.target_luminance.total(), lt, 1e-12, "Beer–Lambert target");
        }
    }
}

#[test]
fn the_negative_contrast_near_the_camera_is_there() {
    // The paper measured C < 0 within about 0.8 AL (0.56 m); the project's Monte Carlo gives
    // C = −0.70 ± 0.02 at 0.5 m on this scene (README, validate).
    let m = multiple(design_case(common::ALBEDO));
    let c = m.evaluate_range(0.5).unwrap().contrast.unwrap();
    assert!(c < -0.5, "C(0.5 m) = {c}");
    let far = m.evaluate_range(3.0).unwrap().contrast.unwrap();
    assert!(far > 1.0, "C(3 m) = {far}");
}

#[test]
fn the_axis_table_gives_the_path_of_one_integral() {
    // evaluate_range takes L(0, r) from the axis's accumulated table; curve integrates from 0.
    let m = multiple(design_case(common::ALBEDO));
    for r in [0.21, 0.5, 1.37, 3.0, 5.1, 7.77, 10.0, 14.0] {
        let table = m.evaluate_range(r).unwrap().path_luminance.total();
        let direct = m.curve(&[r]).unwrap()[0].path_luminance.total();
        assert_rel(table, direct, 2e-6, &format!("L(0, {r} m)"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Every luminance is linear in the lamp's intensity, so the contrast does not depend on it.
    #[test]
    fn linear_in_intensity_and_contrast_independent_of_it(k in 1e-3f64..1e3, r in 0.3f64..9.0) {
        let base = multiple(design_case(common::ALBEDO));
        let scaled = multiple(scene_with(water(common::ALBEDO), vec![source(paper::PHI_A_RAD, paper::I_A_CD * k)]));
        let (a, b) = (base.evaluate_range(r).unwrap(), scaled.evaluate_range(r).unwrap());
        for (x, y, what) in [
            (a.target_luminance.total(), b.target_luminance.total(), "L_T"),
            (a.path_luminance.total(), b.path_luminance.total(), "path"),
            (a.background_luminance.total(), b.background_luminance.total(), "background"),
            (a.e_rsum_lx(), b.e_rsum_lx(), "E_Rsum"),
        ] {
            prop_assert!((y / (k * x) - 1.0).abs() < 1e-9, "{what} at {r} m: {x} · {k} vs {y}");
        }
        let (ca, cb) = (a.contrast.unwrap(), b.contrast.unwrap());
        prop_assert!((ca - cb).abs() <= 1e-9 * ca.abs().max(1e-3), "C at {r} m: {ca} vs {cb}");
    }
}

#[test]
fn duntley_can_take_the_board_as_the_monte_carlo_does() {
    // The paper's Eq. 3 lights the board with E_src whatever the incidence; with board_cosine it
    // takes the cosine, as the Monte Carlo and the multiple-scattering model do: the design
    // case's source at 1.35 m off the axis meets the board at 5.10 m at cos ι = 5.10 / l.
    let scene = design_case(common::ALBEDO);
    let paper = Model::new(scene.clone(), ModelOptions::default()).unwrap();
    let cosine =
        Model::new(scene.clone(), ModelOptions { board_cosine: true, ..ModelOptions::default() }).unwrap();
    let r = paper::DESIGN_RANGE_M;
    let (a, b) = (paper.evaluate_range(r).unwrap(), cosine.evaluate_range(r).unwrap());
    let l = (Vec3::new(0.0, 0.0, r) - scene.sources[0].position_m()).length();
    assert_rel(b.e_rsum_lx() / a.e_rsum_lx(), r / l, 1e-12, "E_Rsum by the cosine");
    assert_eq!(a.background_luminance.total(), b.background_luminance.total());
}
