//! The line-of-sight estimators side by side on the default scenario's axis at 5.10 m (or
//! RANGE): backward tracing alone, and the combined estimator (light tracing for the lamps'
//! forward glow within 0.3 rad) with three camera-end splits, each with SEEDS seeds (default
//! 6), for the background (no board) and with the board. Per estimator it prints the mean of
//! the seeds' estimates, the spread between them (their standard deviation, relative: in
//! heavy-tailed geometry a run's own standard error understates it), the mean standard error,
//! the largest single path's share of a run, the seconds a run takes and the efficiency
//! `1 / (spread² t)`. `N` paths and `N` photons per run.
//!
//! `cargo run --release -p uwllf-montecarlo --example estimators [-- N [RANGE [SEEDS]]]`

use std::time::Instant;

#[path = "support/design_case.rs"]
mod design_case;
#[path = "support/over_seeds.rs"]
mod over_seeds;
use over_seeds::OverSeeds;

use uwllf_montecarlo::light_tracing::{Split, combined};
use uwllf_montecarlo::{RayEstimate, Strategies, TraceSettings};
use uwllf_optics::{UnitVec3, paper};

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let n: u64 = arg(1).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let range: f64 = arg(2).and_then(|s| s.parse().ok()).unwrap_or(paper::DESIGN_RANGE_M);
    let seeds: u64 = arg(3).and_then(|s| s.parse().ok()).unwrap_or(6);
    let with = design_case::with_board(range);
    let open = with.without_board();
    let settings = TraceSettings::new(64, Strategies::default()).expect("settings");
    println!(
        "{n} paths and {n} photons a run, {seeds} seeds, max 64 events, default scenario, {range} m on the axis"
    );
    let estimators = [
        ("backward alone", Split { glow_angle_rad: 0.0, camera_angle_rad: 0.0 }),
        ("combined glow 0.3, camera 0", Split { glow_angle_rad: 0.3, camera_angle_rad: 0.0 }),
        ("combined glow 0.3, camera 0.1", Split { glow_angle_rad: 0.3, camera_angle_rad: 0.1 }),
        ("combined glow 0.3, camera 0.3", Split { glow_angle_rad: 0.3, camera_angle_rad: 0.3 }),
    ];
    for (what, scene) in [("background", &open), ("with target", &with)] {
        for (name, split) in estimators {
            if std::env::var("ONLY_BACKWARD").is_ok() && split.glow_angle_rad > 0.0 {
                continue;
            }
            let start = Instant::now();
            let runs: Vec<_> = (1..=seeds)
                .map(|seed| {
                    // Backward alone runs twice as many paths, for the same number of samples.
                    let (paths, photons) = if split.glow_angle_rad == 0.0 { (2 * n, 0) } else { (n, n) };
                    combined(scene, settings, UnitVec3::Z, paths, photons, split, seed, 0, |_, _, _| {})
                })
                .collect();
            let t = start.elapsed().as_secs_f64() / seeds as f64;
            let pick = |r: &RayEstimate| if what == "background" { r.total } else { r.target };
            let OverSeeds { mean, spread, stderr, largest } = OverSeeds::of(&runs, pick);
            let values: Vec<String> = runs.iter().map(|r| format!("{:.3}", pick(r).mean)).collect();
            println!(
                "{what:11} {name:30} {mean:.4e} spread {:5.1} % stderr {:5.1} % largest {:5.1} % {t:5.2} s \
                 efficiency {:.3e}  [{}]",
                100.0 * spread / mean,
                100.0 * stderr / mean,
                100.0 * largest,
                1.0 / ((spread / mean).powi(2) * t),
                values.join(" ")
            );
        }
    }
}
