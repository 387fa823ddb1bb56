//! Scratch: light tracing against backward tracing on the default axis.
use std::time::Instant;
use uwllf_montecarlo::light_tracing::combined;
use uwllf_montecarlo::{McScene, Strategies, TraceSettings};
use uwllf_optics::{Board, Pattern, UnitVec3, Vec3, paper};

fn main() {
    let n: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let range: f64 = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(5.1);
    let case = paper::design_case();
    let board = Board {
        centre_m: Vec3::new(0.0, 0.0, range),
        width_m: 0.54,
        height_m: 0.45,
        tilt_rad: 0.0,
        reflectance: 0.6,
        pattern: Pattern::Plain,
    };
    let with = McScene::new(case.water.clone(), &case.sources, 0.04, Some(board), None, None).unwrap();
    let open = with.without_board();
    let settings = TraceSettings::new(64, Strategies::default()).unwrap();
    for (name, scene) in [("background", &open), ("with target", &with)] {
        for (split, seed) in [
            (0.0, 1),
            (0.0, 2),
            (0.0, 3),
            (0.3, 1),
            (0.3, 2),
            (0.3, 3),
            (f64::INFINITY, 1),
            (f64::INFINITY, 2),
            (f64::INFINITY, 3),
        ] {
            let t = Instant::now();
            let r = combined(scene, settings, UnitVec3::Z, n, n, split, seed, 0, |_, _, _| {});
            println!(
                "{name} split {split} seed {seed}: total {:.4e} ± {:.1} %, target {:.4e} ± {:.1} %, path {:.4e} ± {:.1}%, single {:.3e}, largest share {:.3} %, {:.2} s, {} vertices",
                r.total.mean,
                100.0 * r.total.relative_error(),
                r.target.mean,
                100.0 * r.target.relative_error(),
                r.path.mean,
                100.0 * r.path.relative_error(),
                r.path_single.mean,
                100.0 * r.largest_share,
                t.elapsed().as_secs_f64(),
                r.vertices
            );
        }
    }
}
