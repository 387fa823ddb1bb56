//! Scattering angles drawn from a phase function by its tabulated inverse CDF, logarithmic in
//! the angle so that a forward peak such as Petzold's is resolved (the photon traces of
//! docs/multiple-scattering.md §2).

use uwllf_optics::{Phase, PhaseFunction};

/// Angles of the inverse CDF.
const CDF_POINTS: usize = 4000;
/// Quantile buckets of the guide table: a draw searches only its bucket's stretch of the CDF.
const GUIDE_BUCKETS: usize = 1024;

/// Draws scattering angles below `max_rad` from a phase function, by its tabulated inverse
/// CDF (logarithmic in the angle, so a forward peak is resolved).
pub(crate) struct AngleSampler {
    angles_rad: Vec<f64>,
    cdf: Vec<f64>,
    /// `guide[b]`: the first index whose CDF reaches the quantile `b / GUIDE_BUCKETS` (a draw
    /// in bucket `b` lies between `guide[b]` and `guide[b + 1]`).
    guide: Vec<usize>,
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
        let total = cdf[cdf.len() - 1];
        let guide = (0..=GUIDE_BUCKETS)
            .map(|b| cdf.partition_point(|&c| c < b as f64 / GUIDE_BUCKETS as f64 * total))
            .collect();
        AngleSampler { angles_rad, cdf, guide }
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
        // The binary search over the whole CDF, within the draw's bucket only.
        let b = ((u * GUIDE_BUCKETS as f64) as usize).min(GUIDE_BUCKETS - 1);
        let (lo, hi) = (self.guide[b], self.guide[b + 1]);
        self.angle_within(lo + self.cdf[lo..hi].partition_point(|&c| c < target), target)
    }

    /// The angle \[rad\] where the CDF reaches `target`, from `i`, the first index whose CDF
    /// does: linear between the angles about it.
    fn angle_within(&self, i: usize, target: f64) -> f64 {
        let i = i.clamp(1, self.cdf.len() - 1);
        let (c0, c1) = (self.cdf[i - 1], self.cdf[i]);
        let t = if c1 > c0 { (target - c0) / (c1 - c0) } else { 0.0 };
        self.angles_rad[i - 1] + t * (self.angles_rad[i] - self.angles_rad[i - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::HenyeyGreenstein;

    #[test]
    fn a_draw_is_the_whole_cdfs_search_within_its_bucket() {
        // The guide table only narrows the search: every quantile, bucket edges included,
        // finds the angle that a search of the whole CDF finds.
        for phase in [
            Phase::Tabulated(uwllf_optics::Tabulated::petzold(uwllf_optics::PetzoldWater::TurbidHarbor)),
            Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.95).unwrap()),
        ] {
            let s = AngleSampler::new(&phase, std::f64::consts::PI);
            let whole = |u: f64| {
                let target = u * s.cdf[s.cdf.len() - 1];
                s.angle_within(s.cdf.partition_point(|&c| c < target), target)
            };
            let quantiles =
                (0..20_000).map(|i| i as f64 / 20_000.0).chain((1..GUIDE_BUCKETS).flat_map(|b| {
                    let u = b as f64 / GUIDE_BUCKETS as f64;
                    [u, u - 1e-12, u + 1e-12]
                }));
            for u in quantiles {
                assert_eq!(s.sample(u), whole(u), "{phase:?}, u = {u}");
            }
        }
    }

    #[test]
    fn the_share_below_an_angle_of_henyey_greenstein_matches_its_closed_form() {
        // X-Val: the HG CDF is ∫_0^θ p 2π sin = (1 − g²)/(2g) · [1/(1 − g) − 1/√(1 + g² − 2g cos θ)].
        let g: f64 = 0.9;
        let phase = Phase::HenyeyGreenstein(HenyeyGreenstein::new(g).unwrap());
        let cdf = |t: f64| {
            (1.0 - g * g) / (2.0 * g) * (1.0 / (1.0 - g) - 1.0 / (1.0 + g * g - 2.0 * g * t.cos()).sqrt())
        };
        let below_half = AngleSampler::new(&phase, 0.5);
        assert!(
            (below_half.share_below(0.5) / cdf(0.5) - 1.0).abs() < 1e-4,
            "{}",
            below_half.share_below(0.5)
        );
        let whole = AngleSampler::new(&phase, std::f64::consts::PI);
        for t in [0.01, 0.1, 0.5, 1.5, 3.0] {
            assert!(
                (whole.share_below(t) / cdf(t) - 1.0).abs() < 1e-3,
                "{t}: {} vs {}",
                whole.share_below(t),
                cdf(t)
            );
        }
        assert!((whole.share_below(std::f64::consts::PI) - 1.0).abs() < 1e-4);
    }
}
