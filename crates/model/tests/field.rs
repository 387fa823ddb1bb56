//! The field of Eq. 1–2 over a grid: the polar method against the exact one, and the exact
//! one against single evaluations.

mod common;

use common::*;
use uwllf_model::{FieldGrid, FieldMethod, Silent};
use uwllf_optics::Vec3;

#[test]
fn exact_field_is_evaluate_point() {
    let m = paper_model();
    let grid = FieldGrid::new((-1.0, 1.0), (0.5, 6.0), 0.0, (5, 7)).unwrap();
    let f = m.field(&grid, FieldMethod::Exact, &Silent).unwrap();
    let p = f.points[3 * 5 + 1].unwrap();
    let e = m.evaluate_point(Vec3::new(grid.xs_m[1], 0.0, grid.zs_m[3])).unwrap();
    assert_eq!(p.contrast, e.contrast);
    assert_eq!(p.e_tsum_lx, e.received.sum_lx());
}

#[test]
fn polar_field_follows_the_exact_one() {
    let m = paper_model();
    let grid = FieldGrid::new((-2.0, 2.0), (0.2, 8.0), 0.0, (33, 41)).unwrap();
    let exact = m.field(&grid, FieldMethod::Exact, &Silent).unwrap();
    let polar = m.field(&grid, FieldMethod::Polar { directions: 512, radii: 512 }, &Silent).unwrap();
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
        assert_eq!(m.field(&grid, method, &stop).unwrap_err(), uwllf_model::Error::Cancelled, "{method:?}");
        // Each worker thread finishes at most the step it was on.
        let seen = stop.seen.into_inner();
        assert!(seen < 2 + rayon::current_num_threads() + 1, "{method:?}: {seen} of 400 steps");
    }
}
