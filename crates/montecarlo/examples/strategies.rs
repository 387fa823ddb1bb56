//! What each sampling strategy buys: the background luminance on the axis of the paper's
//! design case (Table 2, SPEC §5) at 5.10 m, and the target luminance there, with each
//! strategy switched off in turn, and the combined estimator (light tracing for the lamps'
//! forward glow). Prints, per configuration, the estimate, its relative
//! standard error, the wall time and the efficiency `1 / (σ² t)` relative to all strategies.
//!
//! `cargo run --release -p uwllf-montecarlo --example strategies [-- SAMPLES]`

use std::time::Instant;

use uwllf_montecarlo::light_tracing::{Split, combined};
use uwllf_montecarlo::line_of_sight::{AXIS_STREAM, estimate_ray};
use uwllf_montecarlo::{McScene, Strategies, TraceSettings, Tracer};
use uwllf_optics::{Board, Pattern, UnitVec3, Vec3, paper};

fn main() {
    let samples: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let case = paper::design_case();
    let target = case.target;
    let board = Board {
        centre_m: Vec3::new(0.0, 0.0, paper::DESIGN_RANGE_M),
        width_m: target.width_m(),
        height_m: target.height_m(),
        tilt_rad: 0.0,
        reflectance: target.reflectance(),
        pattern: Pattern::Plain,
    };
    let exposure = case.camera.exposure_s();
    let with_board =
        McScene::new(case.water.clone(), &case.sources, exposure, Some(board), None, None).expect("scene");
    let open = with_board.without_board();
    let all = Strategies::default();
    let configs: [(&str, Strategies, Option<f64>); 6] = [
        ("all strategies", all, None),
        ("combined: + light tracing, glow 0.3 rad", all, Some(0.3)),
        ("no lamp-directed scattering", Strategies { lamp_directed: false, ..all }, None),
        ("no free-flight NEE (equiangular only)", Strategies { free_flight: false, ..all }, None),
        ("no equiangular (free flight only)", Strategies { equiangular: false, ..all }, None),
        (
            "free flight only, no lamp-directed",
            Strategies { equiangular: false, free_flight: true, lamp_directed: false },
            None,
        ),
    ];
    println!("{samples} paths each, max 64 events, paper design case at 5.10 m on the axis");
    let mut reference = [0.0; 2];
    for (i, (name, strategies, combine)) in configs.iter().enumerate() {
        let settings = TraceSettings::new(64, *strategies).expect("settings");
        for (j, (what, scene)) in [("background", &open), ("target", &with_board)].into_iter().enumerate() {
            let tracer = Tracer::new(scene, settings);
            let start = Instant::now();
            let r = match combine {
                None => estimate_ray(&tracer, UnitVec3::Z, samples, 1, AXIS_STREAM, |_| {}),
                Some(glow) => combined(
                    scene,
                    settings,
                    UnitVec3::Z,
                    samples,
                    samples,
                    Split::glow(*glow),
                    1,
                    AXIS_STREAM,
                    |_, _, _| {},
                ),
            };
            let t = start.elapsed().as_secs_f64();
            let e = if j == 0 { r.total } else { r.target };
            let efficiency = 1.0 / (e.stderr * e.stderr * t);
            if i == 0 {
                reference[j] = efficiency;
            }
            println!(
                "{name:40} {what:10} {:.5e} ± {:.2} %  {t:6.2} s  {:.2e} vertices/s  efficiency × {:.3}",
                e.mean,
                100.0 * e.relative_error(),
                r.vertices as f64 / t,
                efficiency / reference[j]
            );
        }
    }
}
