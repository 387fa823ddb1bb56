//! Scratch: backward, forward and combined in a benign scene.
use uwllf_montecarlo::light_tracing::combined;
use uwllf_montecarlo::{McScene, Strategies, TraceSettings};
use uwllf_optics::{Aim, Board, HenyeyGreenstein, Level, LightSource, Pattern, Phase, UnitVec3, Vec3, Water};

fn main() {
    let n: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let water = Water::with_default_k(0.8, 0.7, Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.6).unwrap()))
        .unwrap();
    let lamp = LightSource::new(
        "s",
        Level::Rdlf,
        Vec3::new(0.5, 0.0, 0.0),
        Aim::Point(Vec3::new(0.0, 0.0, 2.0)),
        1.0,
        100.0,
    )
    .unwrap();
    let board = Board {
        centre_m: Vec3::new(0.0, 0.0, 2.0),
        width_m: 1.0,
        height_m: 1.0,
        tilt_rad: 0.0,
        reflectance: 0.6,
        pattern: Pattern::Plain,
    };
    let with = McScene::new(water, &[lamp], 0.04, Some(board), None, None).unwrap();
    let open = with.without_board();
    let settings = TraceSettings::new(32, Strategies::default()).unwrap();
    for (name, scene) in [("background", &open), ("with target", &with)] {
        for split in [0.0, 0.3, f64::INFINITY] {
            let r = combined(scene, settings, UnitVec3::Z, n, n, split, 1, 0, |_, _, _| {});
            println!(
                "{name:12} split {split:4}: total {:.5e} ± {:.5e}, target {:.5e} ± {:.5e}, path {:.5e} ± {:.5e}, largest {:.2} %",
                r.total.mean,
                r.total.stderr,
                r.target.mean,
                r.target.stderr,
                r.path.mean,
                r.path.stderr,
                100.0 * r.largest_share
            );
        }
    }
}
