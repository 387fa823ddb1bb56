//! A pool's walls under the multiple-scattering model (docs/multiple-scattering.md §5, "The
//! pool's walls") against values worked out independently, and their invariants.

mod common;

use common::{assert_rel, scene_with, source, water};
use uwllf_model::{Model, ModelOptions, Scattering};
use uwllf_optics::{Aim, Level, LightSource, Pool, Scene, Vec3, paper};

fn in_pool(scene: Scene, reflectance: Option<f64>) -> Model {
    let pool = reflectance.map(|r| Pool::paper(0.5, r));
    Model::new(scene, ModelOptions { scattering: Scattering::Multiple, pool, ..ModelOptions::default() })
        .unwrap()
}

fn design_case(albedo: f64) -> Scene {
    scene_with(water(albedo), vec![source(paper::PHI_A_RAD, paper::I_A_CD)])
}

#[test]
fn a_black_pool_is_open_water() {
    // Walls that reflect nothing add nothing; the line of sight then ends at the far wall,
    // 7.5 m away (e^{−c · 7.5} ≈ 3e-5 of the light lies beyond it).
    let open = in_pool(design_case(paper::ALBEDO), None);
    let black = in_pool(design_case(paper::ALBEDO), Some(0.0));
    let (a, b) = (open.evaluate_range(5.1).unwrap(), black.evaluate_range(5.1).unwrap());
    assert_rel(b.background_luminance.total(), a.background_luminance.total(), 1e-4, "background");
    assert_rel(b.path_luminance.total(), a.path_luminance.total(), 1e-4, "path");
    assert_rel(b.target_luminance.total(), a.target_luminance.total(), 1e-12, "L_T");
}

#[test]
fn the_walls_light_is_linear_in_their_reflectance() {
    let at = |r: f64| {
        let e = in_pool(design_case(paper::ALBEDO), Some(r)).evaluate_range(5.1).unwrap();
        [e.background_luminance.total(), e.path_luminance.total(), e.target_luminance.total()]
    };
    let (zero, half, whole) = (at(0.0), at(0.15), at(0.3));
    for k in 0..3 {
        let (added_half, added) = (half[k] - zero[k], whole[k] - zero[k]);
        assert!(added > 0.0, "quantity {k}: the walls add {added}");
        // Within the path integrals' tolerance (1e-6 under this model).
        assert_rel(added, 2.0 * added_half, 1e-6, "twice the reflectance, twice the walls' light");
    }
}

/// X-Val: in water that scatters almost nothing the walls' part of the background is the far
/// wall seen at the line of sight's end and the single scattering of the light the lamp's
/// unscattered cone puts on the walls, worked out here by brute force over the walls (5 cm
/// cells) and the line of sight, with no model code:
///
/// ```text
/// L_walls = (ρ/π) E(end) e^{−c z_max} + ∫ e^{−c s} ∫_walls (ρ/π) E(q) cos θ_w e^{−c r} / r² · b p(θ) dA ds,
/// E(q) = I e^{−c l} / l² · cos θ_in · [q inside the cone]
/// ```
///
/// A wide lamp (1.2 rad) 0.45 m from the side wall lights it and the floor broadly. The model's
/// patches are 0.4 m, read at their centres (measured: 1.035 of the reference).
#[test]
fn with_little_scattering_the_walls_light_is_their_single_scattering() {
    let albedo = 1e-6;
    let lamp = LightSource::new(
        "wide",
        Level::Rdlf,
        Vec3::new(1.35, 0.0, 0.0),
        Aim::Point(Vec3::new(0.0, 0.0, 5.1)),
        1.2,
        1.0e4,
    )
    .unwrap();
    let scene = scene_with(water(albedo), vec![lamp.clone()]);
    let reflectance = 0.3;
    let with = in_pool(scene.clone(), Some(reflectance)).axis_background().total();
    let without = in_pool(scene.clone(), Some(0.0)).axis_background().total();
    let modelled = with - without;

    let w = &scene.water;
    let c = w.c_per_m();
    let pool = Pool::paper(0.5, reflectance);
    let behind = -(4.0 / c).min(4.0);
    let (apex, axis, cos_half) = (lamp.position_m(), lamp.cone().axis.get(), lamp.cone().cos_half_angle);
    // The walls as (origin, side u, side v, normal).
    let walls = [
        (
            Vec3::new(pool.x_min, pool.y_min, behind),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(0.0, 0.0, pool.z_max - behind),
            Vec3::X,
        ),
        (
            Vec3::new(pool.x_max, pool.y_min, behind),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(0.0, 0.0, pool.z_max - behind),
            -Vec3::X,
        ),
        (
            Vec3::new(pool.x_min, pool.y_min, behind),
            Vec3::new(3.6, 0.0, 0.0),
            Vec3::new(0.0, 0.0, pool.z_max - behind),
            Vec3::Y,
        ),
        (
            Vec3::new(pool.x_min, pool.y_min, pool.z_max),
            Vec3::new(3.6, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            -Vec3::Z,
        ),
    ];
    let cell_m = 0.05;
    let mut cells = Vec::new();
    for (origin, u, v, n) in walls {
        let (nu, nv) = ((u.length() / cell_m).round(), (v.length() / cell_m).round());
        let area = u.length() * v.length() / (nu * nv);
        for i in 0..nu as usize {
            for j in 0..nv as usize {
                let q = origin + u * ((i as f64 + 0.5) / nu) + v * ((j as f64 + 0.5) / nv);
                let d = q - apex;
                let l = d.length();
                let inside = d.dot(axis) / l >= cos_half;
                let cos_in = (-d.dot(n) / l).max(0.0);
                if inside && cos_in > 0.0 {
                    let e = lamp.intensity_cd() * (-c * l).exp() / (l * l) * cos_in;
                    cells.push((q, n, area * reflectance / std::f64::consts::PI * e));
                }
            }
        }
    }
    let emission = |s: f64| -> f64 {
        let p = Vec3::new(0.0, 0.0, s);
        cells
            .iter()
            .map(|&(q, n, la)| {
                let d = p - q;
                let r = d.length();
                let cos_w = d.dot(n) / r;
                // Travel d / r, the way back to the camera −z.
                if cos_w > 0.0 {
                    la * cos_w * (-c * r).exp() / (r * r) * w.volume_scattering(-d.z / r)
                } else {
                    0.0
                }
            })
            .sum()
    };
    let steps = 150;
    let h = pool.z_max / steps as f64;
    let scattered: f64 =
        (0..steps).map(|k| (k as f64 + 0.5) * h).map(|s| (-c * s).exp() * emission(s) * h).sum();
    // And the far wall itself where the line of sight ends on it, inside the cone.
    let end = Vec3::new(0.0, 0.0, pool.z_max) - apex;
    let l = end.length();
    assert!(end.dot(axis) / l >= cos_half, "the line of sight ends in the lamp's spot");
    let seen = reflectance / std::f64::consts::PI * lamp.intensity_cd() * (-c * l).exp() / (l * l)
        * (end.z / l)
        * (-c * pool.z_max).exp();
    let reference = scattered + seen;
    // Measured 1.035: the patches read at their centres.
    assert_rel(modelled, reference, 0.06, "the walls' single scattering");
}
