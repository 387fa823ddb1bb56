//! The angular spread of forward-scattered light in the small-angle approximation
//! (docs/multiple-scattering.md §2).
//!
//! A ray that leaves a point (a lamp, or the camera looking out) and is scattered `n` times
//! by small angles `θ_j` at depths `z_j` of a path of length `l` arrives displaced by
//! `ρ = Σ θ_j (l − z_j)`; seen from the start it appears at the angle
//!
//! ```text
//! u = ρ / l = Σ_j θ_j s_j,   s_j = 1 − z_j / l uniform in [0, 1]
//! ```
//!
//! (2-D vectors, each with a uniform azimuth). The distribution of `|u|` after `n` events
//! depends on the phase function only; the number of events is Poisson with mean
//! `n̄ = b_f l`, `b_f` the scattering coefficient of the forward part of the phase function
//! (angles below [`FORWARD_CUT_RAD`]). The kernel holds the distribution of `|u|` for every
//! order up to [`MAX_ORDER`], sampled once per phase function with a fixed seed, so the model
//! stays deterministic; [`SpreadKernel::for_phase`] caches it for the process.

use std::sync::{Arc, Mutex, OnceLock};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use uwllf_optics::{Phase, PhaseFunction};

/// Scattering angle \[rad\] below which the small-angle approximation carries the light along
/// the beam; wider scattering leaves the beam (docs/multiple-scattering.md §2).
pub const FORWARD_CUT_RAD: f64 = 0.5;
/// Highest number of forward scattering events kept apart; the Poisson tail beyond it is
/// counted with the last order.
pub const MAX_ORDER: usize = 48;
/// Sampled paths of [`MAX_ORDER`] events (each order's samples: their partial sums), in chunks
/// of one random stream each (the same kernel on any number of threads).
const PATH_CHUNKS: usize = 32;
const PATHS_PER_CHUNK: usize = 512;
/// Bins of `|u|`, logarithmic over [`W_MIN_RAD`, `W_MAX_RAD`], after one bin `[0, W_MIN_RAD)`.
const W_BINS: usize = 160;
const W_MIN_RAD: f64 = 1e-5;
const W_MAX_RAD: f64 = 4.0;
/// Angles of the forward part's inverse CDF.
const CDF_POINTS: usize = 4000;
const SEED: u64 = 0x7577_6c6c_665f_6b72;

/// The small-angle spread of one phase function: the distribution of the apparent angle `|u|`
/// after `n` forward scattering events, `n = 1 ..= MAX_ORDER`.
#[derive(Debug, Clone)]
pub struct SpreadKernel {
    forward_fraction: f64,
    /// Upper edge of each bin \[rad\] (bin 0 is `[0, W_MIN_RAD)`).
    upper_rad: Vec<f64>,
    /// `mass[n − 1][k]`: share of `n`-fold scattered light in bin `k`.
    mass: Vec<Vec<f64>>,
    /// `cumulative[i][k]`: the share, unscattered included, within bin `k`'s upper edge at
    /// `n̄ = i · MEAN_STEP` (precomputed so a look-up allocates nothing).
    cumulative: Vec<Vec<f64>>,
}

/// Spacing of the precomputed means `n̄`, and their number: `n̄` from 0 to 64.
const MEAN_STEP: f64 = 0.125;
const MEANS: usize = 513;

impl SpreadKernel {
    /// The kernel of `phase`, built on first use and shared by the process after.
    pub fn for_phase(phase: &Phase) -> Arc<SpreadKernel> {
        type Cache = Mutex<Vec<(String, Arc<SpreadKernel>)>>;
        static CACHE: OnceLock<Cache> = OnceLock::new();
        let key = format!("{phase:?}");
        let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
        if let Some((_, k)) = cache.lock().expect("kernel cache").iter().find(|(k, _)| *k == key) {
            return k.clone();
        }
        let kernel = Arc::new(SpreadKernel::build(phase));
        cache.lock().expect("kernel cache").push((key, kernel.clone()));
        kernel
    }

    /// Samples the kernel of `phase` (a few tenths of a second).
    pub fn build(phase: &Phase) -> SpreadKernel {
        let sampler = AngleSampler::new(phase, FORWARD_CUT_RAD);
        let mut upper_rad = Vec::with_capacity(W_BINS + 1);
        upper_rad.push(W_MIN_RAD);
        let ratio = (W_MAX_RAD / W_MIN_RAD).powf(1.0 / W_BINS as f64);
        for k in 1..=W_BINS {
            let lo = W_MIN_RAD * ratio.powi(k as i32 - 1);
            upper_rad.push(lo * ratio);
        }
        let log_ratio = ratio.ln();
        let bin = |w: f64| -> usize {
            if w < W_MIN_RAD { 0 } else { (1 + ((w / W_MIN_RAD).ln() / log_ratio) as usize).min(W_BINS) }
        };
        // Each sampled path is extended one event at a time, so its n-th partial sum is a sample
        // of order n: every order from the same paths, at 1/24 of the draws of paths of their own.
        let counts = (0..PATH_CHUNKS)
            .into_par_iter()
            .map(|chunk| {
                let mut rng = ChaCha8Rng::seed_from_u64(SEED ^ chunk as u64);
                let mut counts = vec![vec![0u32; W_BINS + 1]; MAX_ORDER];
                for _ in 0..PATHS_PER_CHUNK {
                    let (mut x, mut y) = (0.0, 0.0);
                    for order in counts.iter_mut() {
                        let theta = sampler.sample(rng.random::<f64>());
                        let s: f64 = rng.random();
                        let (sin, cos) = (std::f64::consts::TAU * rng.random::<f64>()).sin_cos();
                        x += theta * s * cos;
                        y += theta * s * sin;
                        order[bin((x * x + y * y).sqrt())] += 1;
                    }
                }
                counts
            })
            .reduce(
                || vec![vec![0u32; W_BINS + 1]; MAX_ORDER],
                |mut a, b| {
                    a.iter_mut().flatten().zip(b.iter().flatten()).for_each(|(x, y)| *x += y);
                    a
                },
            );
        let paths = (PATH_CHUNKS * PATHS_PER_CHUNK) as f64;
        let mass: Vec<Vec<f64>> =
            counts.iter().map(|order| order.iter().map(|&c| f64::from(c) / paths).collect()).collect();
        let mut kernel = SpreadKernel {
            forward_fraction: sampler.forward_fraction,
            upper_rad,
            mass,
            cumulative: Vec::new(),
        };
        kernel.cumulative = (0..MEANS)
            .map(|i| {
                let mean = i as f64 * MEAN_STEP;
                let mut c = vec![0.0; kernel.bins()];
                kernel.mix(mean, &mut c);
                let mut acc = (-mean).exp();
                for m in c.iter_mut() {
                    acc += *m;
                    *m = acc;
                }
                c
            })
            .collect();
        kernel
    }

    /// The share `F_f` of scattering at angles below [`FORWARD_CUT_RAD`].
    pub fn forward_fraction(&self) -> f64 {
        self.forward_fraction
    }

    /// The mass of scattered light per bin for a mean of `n̄` events (`n ≥ 1` only: the
    /// unscattered share `e^{−n̄}` is not in it), written into `out`.
    pub fn mix(&self, mean_events: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|m| *m = 0.0);
        if mean_events <= 0.0 {
            return;
        }
        // Poisson weights by recurrence; the tail past MAX_ORDER goes to the last order.
        let mut w = (-mean_events).exp();
        let mut kept = w;
        for n in 1..=MAX_ORDER {
            w *= mean_events / n as f64;
            let weight = if n == MAX_ORDER { (1.0 - kept).max(0.0) } else { w };
            kept += w;
            for (o, m) in out.iter_mut().zip(&self.mass[n - 1]) {
                *o += weight * m;
            }
        }
    }

    /// Number of bins of [`SpreadKernel::mix`].
    pub fn bins(&self) -> usize {
        self.upper_rad.len()
    }

    /// The share of light, unscattered included, that appears within `radius_rad` of its
    /// start's direction after a path of `n̄` mean forward events.
    pub fn fraction_within(&self, mean_events: f64, radius_rad: f64) -> f64 {
        self.spread_at(mean_events).within(radius_rad)
    }

    /// The spread after `n̄` mean forward events, for many look-ups (interpolated linearly in
    /// `n̄` between precomputed means 0.125 apart; past 64, the last).
    pub fn spread_at(&self, mean_events: f64) -> Spread<'_> {
        let x = (mean_events.max(0.0) / MEAN_STEP).min((MEANS - 1) as f64);
        let i = (x as usize).min(MEANS - 2);
        Spread {
            unscattered: (-mean_events.max(0.0)).exp(),
            lo: &self.cumulative[i],
            hi: &self.cumulative[i + 1],
            f: x - i as f64,
            upper_rad: &self.upper_rad,
        }
    }
}

/// The distribution of the apparent angle after `n̄` mean forward events (see
/// [`SpreadKernel::spread_at`]).
#[derive(Debug, Clone)]
pub struct Spread<'a> {
    unscattered: f64,
    /// The share within each bin's upper edge, unscattered included, at the precomputed means
    /// below and above, and the fraction between them.
    lo: &'a [f64],
    hi: &'a [f64],
    f: f64,
    upper_rad: &'a [f64],
}

impl Spread<'_> {
    /// The unscattered share `e^{−n̄}`.
    pub fn unscattered(&self) -> f64 {
        self.unscattered
    }

    /// The share, unscattered included, within `radius_rad` (linear in the angle inside a bin).
    pub fn within(&self, radius_rad: f64) -> f64 {
        if radius_rad <= 0.0 {
            return self.unscattered;
        }
        let k = first_edge_above(self.upper_rad, radius_rad);
        let at = |cumulative: &[f64]| {
            if k >= cumulative.len() {
                return cumulative[cumulative.len() - 1];
            }
            let (lower, below) =
                if k == 0 { (0.0, self.unscattered) } else { (self.upper_rad[k - 1], cumulative[k - 1]) };
            let t = (radius_rad - lower) / (self.upper_rad[k] - lower);
            below + t * (cumulative[k] - below)
        };
        ((1.0 - self.f) * at(self.lo) + self.f * at(self.hi)).clamp(self.unscattered.min(1.0), 1.0)
    }
}

/// The index of the first of the kernel's bin edges `edges` above `radius_rad`: from the bins'
/// logarithmic spacing, then checked against the edges themselves (the same as a search).
#[inline]
fn first_edge_above(edges: &[f64], radius_rad: f64) -> usize {
    let n = edges.len();
    let mut k = if radius_rad < edges[0] {
        0
    } else {
        (1.0 + (radius_rad / W_MIN_RAD).ln() * (W_BINS as f64 / (W_MAX_RAD / W_MIN_RAD).ln())) as usize
    }
    .min(n);
    while k > 0 && edges[k - 1] > radius_rad {
        k -= 1;
    }
    while k < n && edges[k] <= radius_rad {
        k += 1;
    }
    k
}

/// Draws scattering angles below `max_rad` from a phase function, by its tabulated inverse
/// CDF (logarithmic in the angle, so a forward peak is resolved).
pub(crate) struct AngleSampler {
    angles_rad: Vec<f64>,
    cdf: Vec<f64>,
    /// The share of scattering below `max_rad`.
    pub(crate) forward_fraction: f64,
}

impl AngleSampler {
    /// The sampler of `phase` restricted to angles below `max_rad`.
    pub(crate) fn new(phase: &Phase, max_rad: f64) -> Self {
        let mut angles_rad = Vec::with_capacity(CDF_POINTS + 1);
        angles_rad.push(0.0);
        let (lo, hi) = (1e-7_f64, max_rad);
        for i in 0..CDF_POINTS {
            angles_rad.push(lo * (hi / lo).powf(i as f64 / (CDF_POINTS - 1) as f64));
        }
        let density = |t: f64| phase.value_at_angle(t) * std::f64::consts::TAU * t.sin();
        let mut cdf = Vec::with_capacity(angles_rad.len());
        cdf.push(0.0);
        let mut acc = 0.0;
        for w in angles_rad.windows(2) {
            // Trapezoid in the angle; the first cell [0, 1e-7] is negligible for any phase
            // function whose forward peak is integrable.
            acc += 0.5 * (density(w[0]) + density(w[1])) * (w[1] - w[0]);
            cdf.push(acc);
        }
        AngleSampler { angles_rad, forward_fraction: acc.min(1.0), cdf }
    }

    /// `∫_0^θ p 2π sin` \[dimensionless\] of the table, interpolated linearly in the angle
    /// (the share of scattering below `theta_rad`, for `theta_rad` up to the sampler's limit).
    pub(crate) fn share_below(&self, theta_rad: f64) -> f64 {
        let n = self.angles_rad.len();
        if theta_rad >= self.angles_rad[n - 1] {
            return self.cdf[n - 1];
        }
        let i = self.angles_rad.partition_point(|&a| a <= theta_rad).clamp(1, n - 1);
        let (a0, a1) = (self.angles_rad[i - 1], self.angles_rad[i]);
        let f = if a1 > a0 { (theta_rad - a0) / (a1 - a0) } else { 0.0 };
        self.cdf[i - 1] + f * (self.cdf[i] - self.cdf[i - 1])
    }

    /// The angle \[rad\] at the quantile `u` in [0, 1).
    pub(crate) fn sample(&self, u: f64) -> f64 {
        let target = u * self.cdf[self.cdf.len() - 1];
        let i = self.cdf.partition_point(|&c| c < target).clamp(1, self.cdf.len() - 1);
        let (c0, c1) = (self.cdf[i - 1], self.cdf[i]);
        let t = if c1 > c0 { (target - c0) / (c1 - c0) } else { 0.0 };
        self.angles_rad[i - 1] + t * (self.angles_rad[i] - self.angles_rad[i - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::{HenyeyGreenstein, PetzoldWater, Tabulated};

    #[test]
    fn the_edge_above_a_radius_is_the_search_s() {
        let kernel = SpreadKernel::for_phase(&Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.9).unwrap()));
        let edges = &kernel.upper_rad;
        let mut radii: Vec<f64> = (0..20_000).map(|i| 1e-7 * 1.001_f64.powi(i)).collect();
        radii.extend(edges.iter().copied());
        radii.extend([0.0, 5.0, 1e3]);
        for r in radii {
            assert_eq!(first_edge_above(edges, r), edges.partition_point(|&u| u <= r), "{r}");
        }
    }

    #[test]
    fn orders_are_distributions_and_spread_with_order() {
        let k = SpreadKernel::build(&Phase::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor)));
        let mut mixed = vec![0.0; k.bins()];
        for mean in [0.1, 1.0, 5.0, 20.0] {
            k.mix(mean, &mut mixed);
            let total: f64 = mixed.iter().sum::<f64>() + (-mean).exp();
            assert!((total - 1.0).abs() < 1e-9, "n̄ = {mean}: {total}");
        }
        // More events, wider spread: the share within 0.05 rad falls.
        let near: Vec<f64> = [1.0, 3.0, 10.0].iter().map(|&m| k.fraction_within(m, 0.05)).collect();
        assert!(near[0] > near[1] && near[1] > near[2], "{near:?}");
        assert!((k.fraction_within(3.0, 10.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn forward_fraction_of_henyey_greenstein_matches_its_closed_form() {
        // X-Val: the HG CDF is ∫_0^θ p 2π sin = (1 − g²)/(2g) · [1/(1 − g) − 1/√(1 + g² − 2g cos θ)].
        let g: f64 = 0.9;
        let k = SpreadKernel::build(&Phase::HenyeyGreenstein(HenyeyGreenstein::new(g).unwrap()));
        let c = FORWARD_CUT_RAD.cos();
        let exact = (1.0 - g * g) / (2.0 * g) * (1.0 / (1.0 - g) - 1.0 / (1.0 + g * g - 2.0 * g * c).sqrt());
        assert!((k.forward_fraction() / exact - 1.0).abs() < 1e-4, "{} vs {exact}", k.forward_fraction());
    }
}
