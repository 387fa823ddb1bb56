//! What each sampling strategy buys: the background luminance on the axis of the paper's
//! design case (Table 2, docs/model.md §5) at 5.10 m, and the target luminance there, with each
//! strategy switched off in turn, and the combined estimator (light tracing for the lamps'
//! forward glow). Each configuration runs with four seeds: it prints the mean of the four, the
//! spread between them (their standard deviation, relative; in heavy-tailed geometry a run's
//! own standard error understates it), the mean standard error, the largest path's share, the
//! wall time of one run and the efficiency `1 / (σ² t)` from the spread, relative to all
//! strategies.
//!
//! `cargo run --release -p uwllf-montecarlo --example strategies [-- SAMPLES [ONLY]]`: with
//! ONLY, the configurations whose name holds it, after all strategies (the reference).

use std::time::Instant;

#[path = "support/design_case.rs"]
mod design_case;
#[path = "support/over_seeds.rs"]
mod over_seeds;
use over_seeds::OverSeeds;

use uwllf_montecarlo::light_tracing::{Split, combined};
use uwllf_montecarlo::line_of_sight::{AXIS_STREAM, estimate_ray};
use uwllf_montecarlo::{Strategies, TraceSettings, Tracer};
use uwllf_optics::{UnitVec3, paper};

/// The seeds of the four runs of each configuration.
const SEEDS: [u64; 4] = [1, 2, 3, 4];

fn main() {
    let samples: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let with_board = design_case::with_board(paper::DESIGN_RANGE_M);
    let open = with_board.without_board();
    let all = Strategies::default();
    let configs: [(&str, Strategies, Option<f64>); 11] = [
        ("all strategies", all, None),
        ("combined: + light tracing, glow 0.3 rad", all, Some(0.3)),
        ("no phase-weighted equiangular", Strategies { phase_equiangular: false, ..all }, None),
        ("no glow-directed directions", Strategies { glow_directed: false, ..all }, None),
        ("neither glow strategy", Strategies { phase_equiangular: false, glow_directed: false, ..all }, None),
        (
            "no lamp-directed scattering",
            Strategies { lamp_directed: false, glow_directed: false, ..all },
            None,
        ),
        ("no free-flight NEE", Strategies { free_flight: false, ..all }, None),
        ("no equiangular", Strategies { equiangular: false, ..all }, None),
        ("no splitting at the board", Strategies { board_splitting: false, ..all }, None),
        ("no splitting in the glow", Strategies { glow_splitting: false, ..all }, None),
        (
            "free flight only",
            Strategies {
                equiangular: false,
                free_flight: true,
                lamp_directed: false,
                phase_equiangular: false,
                glow_directed: false,
                board_splitting: false,
                glow_splitting: false,
            },
            None,
        ),
    ];
    let only = std::env::args().nth(2);
    println!("{samples} paths each, max 64 events, paper design case at 5.10 m on the axis");
    let mut reference = [0.0; 2];
    for (i, (name, strategies, combine)) in configs.iter().enumerate() {
        if i > 0 && only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        let settings = TraceSettings::new(64, *strategies).expect("settings");
        for (j, (what, scene)) in [("background", &open), ("target", &with_board)].into_iter().enumerate() {
            let tracer = Tracer::new(scene, settings);
            let start = Instant::now();
            let runs: Vec<_> = SEEDS
                .iter()
                .map(|&seed| match combine {
                    None => estimate_ray(&tracer, UnitVec3::Z, samples, seed, AXIS_STREAM, |_| {}),
                    Some(glow) => combined(
                        scene,
                        settings,
                        UnitVec3::Z,
                        samples,
                        samples,
                        Split::glow(*glow),
                        seed,
                        AXIS_STREAM,
                        |_, _, _| {},
                    ),
                })
                .collect();
            let t = start.elapsed().as_secs_f64() / SEEDS.len() as f64;
            let pick = |r: &uwllf_montecarlo::RayEstimate| if j == 0 { r.total } else { r.target };
            let OverSeeds { mean, spread, stderr, largest } = OverSeeds::of(&runs, pick);
            let vertices = runs.iter().map(|r| r.vertices).sum::<u64>() as f64 / runs.len() as f64;
            let efficiency = 1.0 / (spread * spread * t);
            if i == 0 {
                reference[j] = efficiency;
            }
            println!(
                "{name:40} {what:10} {mean:.4e}  spread {:5.1} %  stderr {:5.1} %  largest {:5.1} %  \
                 {t:5.2} s  {:.2e} vertices/s  efficiency × {:.3}",
                100.0 * spread / mean,
                100.0 * stderr / mean,
                100.0 * largest,
                vertices / t,
                efficiency / reference[j]
            );
        }
    }
}
