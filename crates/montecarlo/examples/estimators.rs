//! The line-of-sight estimators side by side on the default scenario's axis at 5.10 m (or
//! RANGE): backward tracing alone (glow split 0), combined with light tracing for the glow
//! within 0.3 rad, and light tracing for every path that scatters first in the water
//! (split ∞), each with three seeds, for the background (no board) and with the board. The
//! spread between seeds shows how far a standard error can be trusted in heavy-tailed
//! geometry. `N` paths and `N` photons per run.
//!
//! `cargo run --release -p uwllf-montecarlo --example estimators [-- N [RANGE]]`

use std::time::Instant;

use uwllf_montecarlo::light_tracing::{Split, combined};
use uwllf_montecarlo::{McScene, Strategies, TraceSettings};
use uwllf_optics::{Board, Pattern, UnitVec3, Vec3, paper};

fn main() {
    let n: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let range: f64 = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(paper::DESIGN_RANGE_M);
    let case = paper::design_case();
    let board = Board {
        centre_m: Vec3::new(0.0, 0.0, range),
        width_m: case.target.width_m(),
        height_m: case.target.height_m(),
        tilt_rad: 0.0,
        reflectance: case.target.reflectance(),
        pattern: Pattern::Plain,
    };
    let exposure = case.camera.exposure_s();
    let with =
        McScene::new(case.water.clone(), &case.sources, exposure, Some(board), None, None).expect("scene");
    let open = with.without_board();
    let settings = TraceSettings::new(64, Strategies::default()).expect("settings");
    println!("{n} paths and {n} photons a run, max 64 events, default scenario, {range} m on the axis");
    for (name, scene) in [("background", &open), ("with target", &with)] {
        for (glow, cam) in [(0.3, 0.0), (0.3, 0.3), (0.3, 0.1), (f64::INFINITY, 0.3)] {
            for seed in [1, 2, 3] {
                let t = Instant::now();
                let split = Split { glow_angle_rad: glow, camera_angle_rad: cam };
                let r = combined(scene, settings, UnitVec3::Z, n, n, split, seed, 0, |_, _, _| {});
                println!(
                    "{name:11} glow {glow:>4} cam {cam} seed {seed}: total {:.4e} ± {:4.1} %, target {:.4e} ± {:4.1} %, \
                     largest path {:5.2} %, {:5.2} s",
                    r.total.mean,
                    100.0 * r.total.relative_error(),
                    r.target.mean,
                    100.0 * r.target.relative_error(),
                    100.0 * r.largest_share,
                    t.elapsed().as_secs_f64()
                );
            }
        }
    }
}
