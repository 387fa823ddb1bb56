//! Runs of one configuration with several seeds, summed up for the `strategies` and
//! `estimators` examples: in heavy-tailed geometry the spread between seeds is the honest
//! error, a run's own standard error can understate it.

use uwllf_montecarlo::{Estimate, RayEstimate};

/// One quantity over the runs.
pub struct OverSeeds {
    /// Mean of the runs' estimates.
    pub mean: f64,
    /// Standard deviation of the runs' estimates.
    pub spread: f64,
    /// Mean of the runs' own standard errors.
    pub stderr: f64,
    /// Largest single path's share of any run.
    pub largest: f64,
}

impl OverSeeds {
    /// The quantity `pick` of `runs` (at least two).
    pub fn of(runs: &[RayEstimate], pick: impl Fn(&RayEstimate) -> Estimate) -> Self {
        let n = runs.len() as f64;
        let mean = runs.iter().map(|r| pick(r).mean).sum::<f64>() / n;
        let spread = (runs.iter().map(|r| (pick(r).mean - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let stderr = runs.iter().map(|r| pick(r).stderr).sum::<f64>() / n;
        let largest = runs.iter().map(|r| r.largest_share).fold(0.0, f64::max);
        OverSeeds { mean, spread, stderr, largest }
    }
}
