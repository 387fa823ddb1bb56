//! Where the target's variance is: `N` backward paths (default 200 000) on the default
//! scenario's axis at RANGE (default 5.10 m) with the board in place, for each of SEEDS seeds
//! (default 3): the target's luminance `L_T` and its standard error, and how much of the run's
//! sum of squares (its variance) and of its sum the heaviest 1, 10, 100 and 1000 paths hold;
//! then the spread of the seeds' estimates (their standard deviation, relative) beside the mean
//! of their stated errors: where the two differ, the stated error is not to be trusted.
//!
//! `cargo run --release -p uwllf-montecarlo --example heavy_paths [-- N [RANGE [SEEDS [WHAT
//! [SPLIT]]]]]`: WHAT `target` (the default) or `background` (the total radiance with no
//! board); SPLIT `split` (the default) or `unsplit` (no splitting in the glow).

#[path = "support/design_case.rs"]
mod design_case;

use rayon::prelude::*;
use uwllf_montecarlo::estimate::sample_rng;
use uwllf_montecarlo::{Strategies, TraceSettings, Tracer};
use uwllf_optics::{UnitVec3, Vec3, paper};

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let n: u64 = arg(1).and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let range: f64 = arg(2).and_then(|s| s.parse().ok()).unwrap_or(paper::DESIGN_RANGE_M);
    let seeds: u64 = arg(3).and_then(|s| s.parse().ok()).unwrap_or(3);
    let background = arg(4).is_some_and(|w| w == "background");
    let glow_splitting = arg(5).is_none_or(|s| s != "unsplit");
    let scene = if background {
        design_case::with_board(range).without_board()
    } else {
        design_case::with_board(range)
    };
    let strategies = Strategies { glow_splitting, ..Strategies::default() };
    let tracer = Tracer::new(&scene, TraceSettings::new(64, strategies).expect("settings"));
    let what = if background { "the background (no board)" } else { "L_T, board" };
    println!(
        "{n} paths a seed, default scenario, {what} at {range} m on the axis, up to 64 events, glow splitting {glow_splitting}"
    );
    let mut estimates = Vec::new();
    let mut stated = Vec::new();
    for seed in 1..=seeds {
        let start = std::time::Instant::now();
        let mut values: Vec<f64> = (0..n)
            .into_par_iter()
            .map(|i| {
                let tally = tracer.radiance(Vec3::ZERO, UnitVec3::Z, &mut sample_rng(seed, 0, i));
                if background { tally.total() } else { tally.target() }
            })
            .collect();
        let t = start.elapsed().as_secs_f64();
        let sum: f64 = values.iter().sum();
        let mean = sum / n as f64;
        let squares: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
        let error = (squares / (n as f64 - 1.0) / n as f64).sqrt() / mean;
        estimates.push(mean);
        stated.push(error);
        values.sort_by(|a, b| b.total_cmp(a));
        let held = |k: usize| {
            let top = &values[..k.min(values.len())];
            (
                100.0 * top.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / squares,
                100.0 * top.iter().sum::<f64>() / sum,
            )
        };
        let parts: Vec<String> = [1, 10, 100, 1000]
            .iter()
            .map(|&k| format!("top {k}: {:.1} % / {:.1} %", held(k).0, held(k).1))
            .collect();
        println!(
            "seed {seed}: {mean:.4} ± {:.1} % cd/m², {t:.1} s; of the squares / the sum, {}",
            100.0 * error,
            parts.join(", ")
        );
    }
    if seeds > 1 {
        let k = estimates.len() as f64;
        let mean = estimates.iter().sum::<f64>() / k;
        let spread = (estimates.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt() / mean;
        println!(
            "over {seeds} seeds: {mean:.4} cd/m², spread {:.1} %, stated error {:.1} % on average",
            100.0 * spread,
            100.0 * stated.iter().sum::<f64>() / k
        );
    }
}
