//! Means and standard errors of many independent path samples, and the random streams they
//! are drawn from (issue: Monte Carlo, "reproducible").
//!
//! A sample's stream is keyed by (seed, stream, sample): the stream names a pixel, the axis
//! or the background run. Samples are summed in fixed batches and the batches in order, so a
//! result is bit-identical on any number of threads.

use std::ops::ControlFlow;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::tracer::Tally;

/// An estimate and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// The mean.
    pub mean: f64,
    /// Its standard error.
    pub stderr: f64,
}

impl Estimate {
    /// The mean of `n` samples and its standard error, from their sum and sum of squares
    /// (the sample variance over `n − 1`; zero for an empty run).
    pub fn from_moments(sum: f64, sum_sq: f64, n: u64) -> Self {
        if n == 0 {
            return Estimate { mean: 0.0, stderr: 0.0 };
        }
        let n = n as f64;
        let mean = sum / n;
        let var = (sum_sq / n - mean * mean).max(0.0) / (n - 1.0).max(1.0);
        Estimate { mean, stderr: var.sqrt() }
    }

    /// The estimate of two independent runs of the same quantity taken together, `self` of
    /// `n` samples and `other` of `m`: the moments of each are rebuilt from its mean and
    /// error ([`Estimate::from_moments`] backwards) and summed, so the result is what one run
    /// of all `n + m` samples gives (up to rounding). A run extended in more streams stays one
    /// estimate.
    pub fn merged(self, n: u64, other: Estimate, m: u64) -> Estimate {
        let moments = |e: Estimate, n: u64| {
            let k = n as f64;
            let sum = e.mean * k;
            (sum, k * (e.stderr * e.stderr * (k - 1.0).max(1.0) + e.mean * e.mean))
        };
        let ((s1, q1), (s2, q2)) = (moments(self, n), moments(other, m));
        Estimate::from_moments(s1 + s2, q1 + q2, n + m)
    }

    /// The relative standard error (∞ for a zero mean with an error, 0 for an exact zero).
    pub fn relative_error(&self) -> f64 {
        if self.stderr == 0.0 { 0.0 } else { self.stderr / self.mean.abs() }
    }
}

/// SplitMix64's finaliser: a well-mixed 64-bit key from another.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream of sample `sample` of stream `stream` under `seed`.
pub fn sample_rng(seed: u64, stream: u64, sample: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(mix(mix(mix(seed) ^ stream) ^ sample))
}

/// The quantities a run of path samples sums: the four parts of a [`Tally`], then the
/// target, the path and the total.
pub const QUANTITIES: usize = 7;

/// Sums of path samples and of their squares.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sums {
    /// Samples summed.
    pub n: u64,
    /// Path vertices visited.
    pub vertices: u64,
    sum: [f64; QUANTITIES],
    sum_sq: [f64; QUANTITIES],
    largest: [f64; QUANTITIES],
}

impl Sums {
    /// Adds one path's tally.
    pub fn add(&mut self, t: &Tally) {
        let [a, b, c, d] = t.parts();
        let values = [a, b, c, d, a + b, c + d, a + b + c + d];
        for (k, v) in values.into_iter().enumerate() {
            self.sum[k] += v;
            self.sum_sq[k] += v * v;
            self.largest[k] = self.largest[k].max(v.abs());
        }
        self.n += 1;
        self.vertices += t.vertices;
    }

    /// Adds another run's sums.
    pub fn merge(&mut self, other: &Sums) {
        for k in 0..QUANTITIES {
            self.sum[k] += other.sum[k];
            self.sum_sq[k] += other.sum_sq[k];
            self.largest[k] = self.largest[k].max(other.largest[k]);
        }
        self.n += other.n;
        self.vertices += other.vertices;
    }

    /// The largest single sample of quantity `k` as a share of the sum: a heavy tail shows
    /// as a share that does not fall as `1/n` (then the standard error is itself uncertain).
    pub fn largest_share(&self, k: usize) -> f64 {
        if self.sum[k] == 0.0 { 0.0 } else { self.largest[k] / self.sum[k].abs() }
    }

    /// The estimate of quantity `k` (see [`QUANTITIES`]).
    pub fn estimate(&self, k: usize) -> Estimate {
        Estimate::from_moments(self.sum[k], self.sum_sq[k], self.n)
    }
}

/// Samples summed in one batch: the unit of parallel work and of the fixed summation order.
pub const BATCH: u64 = 256;

/// Sums `samples` samples of `path(rng, k)` for `k = 0 … samples − 1`, each with the stream
/// `sample_rng(seed, stream, k)`, on all cores. After each round of batches `report` gets the
/// sums so far (for a progress bar with the running error).
pub fn run_samples(
    samples: u64,
    seed: u64,
    stream: u64,
    path: impl Fn(&mut ChaCha8Rng, u64) -> Tally + Sync,
    mut report: impl FnMut(&Sums),
) -> Sums {
    let run = run_samples_until(samples, seed, stream, path, |s| {
        report(s);
        ControlFlow::Continue(())
    });
    never_cancelled(run)
}

/// The result of a run whose report always continues (the plain forms of the `*_until` runs).
pub(crate) fn never_cancelled<T>(run: Result<T, Cancelled>) -> T {
    match run {
        Ok(v) => v,
        Err(Cancelled) => unreachable!("a run that always continues is never cancelled"),
    }
}

/// The run was stopped before its last sample (Ctrl-C in the Python module): there is no
/// result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the Monte Carlo run was cancelled before it finished")]
pub struct Cancelled;

/// [`run_samples`] that `report` may stop after any round of batches by returning
/// [`ControlFlow::Break`]: then no sums, but [`Cancelled`] (the rest of the run is not traced).
pub fn run_samples_until(
    samples: u64,
    seed: u64,
    stream: u64,
    path: impl Fn(&mut ChaCha8Rng, u64) -> Tally + Sync,
    report: impl FnMut(&Sums) -> ControlFlow<()>,
) -> Result<Sums, Cancelled> {
    run_until(samples, seed, stream, path, report)
}

/// What a run sums of its path samples: [`Sums`] of [`Tally`]s, or more
/// ([`crate::ghost::GhostSums`]).
pub trait Accumulate: Default + Send {
    /// One path's sample.
    type Sample;
    /// Adds one path's sample.
    fn add(&mut self, sample: &Self::Sample);
    /// Adds another run's sums.
    fn merge(&mut self, other: &Self);
}

impl Accumulate for Sums {
    type Sample = Tally;

    fn add(&mut self, t: &Tally) {
        Sums::add(self, t);
    }

    fn merge(&mut self, other: &Self) {
        Sums::merge(self, other);
    }
}

/// [`run_samples_until`] for any [`Accumulate`]: `samples` samples of `path(rng, k)`, each with
/// the stream `sample_rng(seed, stream, k)`, in fixed batches summed in order on all cores.
pub fn run_until<A: Accumulate>(
    samples: u64,
    seed: u64,
    stream: u64,
    path: impl Fn(&mut ChaCha8Rng, u64) -> A::Sample + Sync,
    mut report: impl FnMut(&A) -> ControlFlow<()>,
) -> Result<A, Cancelled> {
    let batches = samples.div_ceil(BATCH);
    // Rounds of a few batches per thread keep the progress bar moving without costing order.
    let round = (4 * rayon::current_num_threads() as u64).max(1);
    let mut total = A::default();
    let mut first = 0;
    while first < batches {
        let last = (first + round).min(batches);
        let sums: Vec<A> = (first..last)
            .into_par_iter()
            .map(|b| {
                let mut s = A::default();
                for k in b * BATCH..((b + 1) * BATCH).min(samples) {
                    let mut rng = sample_rng(seed, stream, k);
                    s.add(&path(&mut rng, k));
                }
                s
            })
            .collect();
        for s in &sums {
            total.merge(s);
        }
        if report(&total).is_break() {
            return Err(Cancelled);
        }
        first = last;
    }
    Ok(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_give_the_mean_and_its_error() {
        let mut s = Sums::default();
        for x in [1.0, 2.0, 3.0, 4.0] {
            s.add(&Tally { path_single: x, ..Tally::default() });
        }
        let e = s.estimate(2);
        assert_eq!(e.mean, 2.5);
        // Sample variance 5/3, over n = 4.
        assert!((e.stderr - (5.0f64 / 3.0 / 4.0).sqrt()).abs() < 1e-12);
        assert_eq!(s.estimate(6), e);
        assert_eq!(s.estimate(0), Estimate { mean: 0.0, stderr: 0.0 });
    }

    #[test]
    fn merged_runs_are_one_run() {
        let values = [1.0, 4.0, 2.0, 8.0, 3.0, 0.5, 7.0];
        let run = |xs: &[f64]| {
            let mut s = Sums::default();
            for &x in xs {
                s.add(&Tally { path_single: x, ..Tally::default() });
            }
            s.estimate(2)
        };
        let whole = run(&values);
        let merged = run(&values[..3]).merged(3, run(&values[3..]), 4);
        assert!((merged.mean - whole.mean).abs() < 1e-12, "{merged:?} {whole:?}");
        assert!((merged.stderr - whole.stderr).abs() < 1e-12, "{merged:?} {whole:?}");
        // An empty run adds nothing.
        assert_eq!(whole.merged(7, Estimate { mean: 0.0, stderr: 0.0 }, 0), whole);
    }

    #[test]
    fn a_stopped_run_ends_after_its_round_without_sums() {
        let traced = std::sync::atomic::AtomicU64::new(0);
        let mut rounds = 0;
        let run = run_samples_until(
            1_000 * BATCH,
            1,
            0,
            |_, _| {
                traced.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                Tally::default()
            },
            |_| {
                rounds += 1;
                if rounds == 2 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
            },
        );
        assert_eq!(run, Err(Cancelled));
        assert_eq!(rounds, 2);
        // Two rounds of 4 batches a thread, not the 1000 batches asked for.
        let round = 4 * rayon::current_num_threads() as u64 * BATCH;
        assert_eq!(traced.into_inner(), (2 * round).min(1_000 * BATCH));
    }

    #[test]
    fn streams_differ_by_key() {
        use rand::Rng;
        let draw = |seed, stream, k| sample_rng(seed, stream, k).random::<u64>();
        assert_eq!(draw(1, 2, 3), draw(1, 2, 3));
        assert_ne!(draw(1, 2, 3), draw(1, 2, 4));
        assert_ne!(draw(1, 2, 3), draw(1, 3, 3));
        assert_ne!(draw(1, 2, 3), draw(2, 2, 3));
    }
}
