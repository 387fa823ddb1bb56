//! The field of Eq. 1–2 over a grid: the polar method against the exact one, and the exact
//! one against single evaluations.

mod common;

use common::*;
use uwllf_model::{FieldGrid, FieldMethod, Fill, Silent};
use uwllf_optics::Vec3;

#[test]
fn exact_field_is_evaluate_point() {
    let m = paper_model();
    let grid = FieldGrid::new((-1.0, 1.0), (0.5, 6.0), 0.0, (5, 7)).unwrap();
    let f = m.field(&grid, FieldMethod::Exact, Fill::EveryPoint, &Silent).unwrap();
    let p = f.points[3 * 5 + 1].unwrap();
    let e = m.evaluate_point(Vec3::new(grid.xs_m[1], 0.0, grid.zs_m[3])).unwrap();
    assert_eq!(p.contrast, e.contrast);
    assert_eq!(p.e_tsum_lx, e.received.sum_lx());
}

#[test]
fn polar_field_follows_the_exact_one() {
    let m = paper_model();
    let grid = FieldGrid::new((-2.0, 2.0), (0.2, 8.0), 0.0, (33, 41)).unwrap();
    let exact = m.field(&grid, FieldMethod::Exact, Fill::EveryPoint, &Silent).unwrap();
    let polar = m
        .field(&grid, FieldMethod::Polar { directions: 512, radii: 512 }, Fill::EveryPoint, &Silent)
        .unwrap();
    assert_eq!(polar.method, FieldMethod::Polar { directions: 512, radii: 512 });
    let mut worst_path: f64 = 0.0;
    let mut worst_contrast: f64 = 0.0;
    for (a, b) in exact.points.iter().zip(&polar.points) {
        let (a, b) = (a.unwrap(), b.unwrap());
        // E_Tsum is exact in both.
        assert!((a.e_tsum_lx.total() - b.e_tsum_lx.total()).abs() <= 1e-12 * a.e_tsum_lx.total().max(1e-300));
        worst_path = worst_path.max((a.path_luminance - b.path_luminance).abs() / a.background_luminance);
        let (ca, cb) = (a.contrast.unwrap(), b.contrast.unwrap());
        worst_contrast = worst_contrast.max((ca - cb).abs() / ca.abs().max(0.1));
    }
    // Measured 1.6e-3 for both (release, 512 × 512 rays): path luminance within 2e-3 of the
    // background, contrast within 3e-3 (of |C|, or of
    // the threshold 0.1 where |C| is small).
    eprintln!("worst path error {worst_path:.2e} of L_B, worst contrast error {worst_contrast:.2e}");
    assert!(worst_path < 2e-3, "{worst_path}");
    assert!(worst_contrast < 3e-3, "{worst_contrast}");
}

/// A [`uwllf_model::Progress`] that asks to stop after `after` steps, counting the steps it saw.
struct StopAfter {
    after: usize,
    seen: std::sync::atomic::AtomicUsize,
}

impl uwllf_model::Progress for StopAfter {
    fn advance(&self, _done: usize, _total: usize) {
        self.seen.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }

    fn cancelled(&self) -> bool {
        self.seen.load(std::sync::atomic::Ordering::Relaxed) >= self.after
    }
}

#[test]
fn a_cancelled_field_stops_early_without_a_result() {
    let m = paper_model();
    let grid = FieldGrid::new((-2.0, 2.0), (0.2, 8.0), 0.0, (9, 400)).unwrap();
    for method in [FieldMethod::Exact, FieldMethod::Polar { directions: 400, radii: 64 }] {
        let stop = StopAfter { after: 2, seen: Default::default() };
        assert_eq!(
            m.field(&grid, method, Fill::DEFAULT, &stop).unwrap_err(),
            uwllf_model::Error::Cancelled,
            "{method:?}"
        );
        // Each worker thread finishes at most the step it was on.
        let seen = stop.seen.into_inner();
        assert!(seen < 2 + rayon::current_num_threads() + 1, "{method:?}: {seen} of 400 steps");
    }
}

/// The design case under the multiple-scattering model, with a backdrop at `backdrop_m`.
fn multiple_design_case(backdrop_m: Option<f64>) -> uwllf_model::Model {
    let mut scene = scene_with(
        water(uwllf_optics::paper::ALBEDO),
        vec![source(uwllf_optics::paper::PHI_A_RAD, uwllf_optics::paper::I_A_CD)],
    );
    scene.backdrop = backdrop_m.map(|r| uwllf_optics::Backdrop::new(r, 0.2).unwrap());
    let options =
        uwllf_model::ModelOptions { scattering: uwllf_model::Scattering::Multiple, ..Default::default() };
    uwllf_model::Model::new(scene, options).unwrap()
}

#[test]
fn the_adaptive_fill_follows_every_point() {
    // The multiple-scattering model of the design case: its light bends near the camera and
    // along the cone's edges, and the fill must evaluate there.
    let m = multiple_design_case(None);
    let grid = FieldGrid::new((-2.5, 2.5), (0.1, 10.0), 0.0, (129, 129)).unwrap();
    let method = FieldMethod::polar_for((129, 129));
    let every = m.field(&grid, method, Fill::EveryPoint, &Silent).unwrap();
    let filled = m.field(&grid, method, Fill::DEFAULT, &Silent).unwrap();
    let (mut worst_target, mut worst_contrast): (f64, f64) = (0.0, 0.0);
    for (a, b) in every.points.iter().zip(&filled.points) {
        let (a, b) = (a.unwrap(), b.unwrap());
        worst_target = worst_target.max((b.target_luminance / a.target_luminance - 1.0).abs());
        let (ca, cb) = (a.contrast.unwrap(), b.contrast.unwrap());
        worst_contrast = worst_contrast.max((ca - cb).abs() / ca.abs().max(0.1));
    }
    // Measured 5.4e-3 and 1.8e-3 (lattice points within 3e-3 of the interpolation; a point
    // between them may be further off).
    eprintln!("worst L_T {worst_target:.2e}, worst C {worst_contrast:.2e} of max(|C|, 0.1)");
    assert!(worst_target < 1e-2, "{worst_target}");
    assert!(worst_contrast < 5e-3, "{worst_contrast}");
    // And the fill interpolated somewhere.
    assert_ne!(every.points, filled.points);
}

#[test]
fn the_adaptive_fill_leaves_a_backdrops_far_side_without_values() {
    let m = multiple_design_case(Some(6.0));
    let grid = FieldGrid::new((-2.5, 2.5), (0.1, 10.0), 0.0, (257, 257)).unwrap();
    let method = FieldMethod::polar_for((257, 257));
    let every = m.field(&grid, method, Fill::EveryPoint, &Silent).unwrap();
    let filled = m.field(&grid, method, Fill::DEFAULT, &Silent).unwrap();
    let valued = |f: &uwllf_model::Field| f.points.iter().map(Option::is_some).collect::<Vec<_>>();
    assert_eq!(valued(&every), valued(&filled));
    assert!(valued(&every).iter().any(|v| !v), "the far side has no value");
    assert!(filled.evaluated < every.evaluated, "{} of {}", filled.evaluated, every.evaluated);
}
