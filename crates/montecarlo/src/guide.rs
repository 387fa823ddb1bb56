//! A guide to a sorted table (Chen & Asau's guide table, 1974): the few entries a value can
//! fall among, so that a look-up searches those instead of the whole table. The inverse CDFs
//! of the phase function and of the glow ([`crate::inverse_cdf`]) are looked up at every
//! vertex of every path, and a binary search over their 5 800 nodes, spread over three arrays
//! and a dozen cache lines, was a quarter of the tracer's time (BENCHMARKS.md, "Speed").
//!
//! A guide gives exactly the count a binary search over the whole table gives, whatever the
//! rounding: each value is put in a bin by a map that never decreases, so every entry of a
//! lower bin is at most the value and every entry of a higher bin above it, and only the
//! entries of the value's own bin are searched.

/// How values are put in bins: a map that never decreases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Binning {
    /// `⌊x · bins⌋` on [0, 1], for a CDF's values; below 0 (and NaN) the first bin, from 1 the
    /// last.
    Unit {
        /// Bins in [0, 1].
        bins: usize,
    },
    /// A positive `f64`'s bits from those of `lo` up, [`BINS_PER_OCTAVE`] bins an octave: about
    /// logarithmic, for the angles of a forward peak; at most `lo` (and NaN) the first bin.
    Octaves {
        /// The smallest value of its own bin.
        lo: f64,
    },
}

/// Bins an octave of [`Binning::Octaves`]: the top 8 bits of the mantissa.
pub(crate) const BINS_PER_OCTAVE: u64 = 256;

/// The mantissa bits below the ones [`Binning::Octaves`] keeps.
const OCTAVE_SHIFT: u32 = 52 - BINS_PER_OCTAVE.trailing_zeros();

/// The index of a sorted table by bins.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Guide {
    binning: Binning,
    /// `bounds[j]`: the entries in bins below `j`; one more than the bins.
    bounds: Vec<u32>,
}

impl Guide {
    /// The guide to the table whose entries are `keys` (non-decreasing, no NaN, fewer than
    /// 2³² entries) by `binning`; for [`Binning::Octaves`] its bins reach the last entry.
    pub(crate) fn new(keys: &[f64], binning: Binning) -> Self {
        debug_assert!(keys.windows(2).all(|w| w[0] <= w[1]), "a guide needs a sorted table");
        let bins = match binning {
            Binning::Unit { bins } => bins.max(1),
            Binning::Octaves { lo } => {
                let hi = keys.last().copied().unwrap_or(lo).max(lo);
                usize::try_from((hi.to_bits() - lo.to_bits()) >> OCTAVE_SHIFT).map_or(1, |b| b + 1)
            }
        };
        let mut guide = Guide { binning, bounds: Vec::with_capacity(bins + 1) };
        // `bounds[j]` counts the entries whose bin is below j.
        let mut entry = 0;
        for j in 0..=bins {
            while entry < keys.len() && guide.bin(keys[entry], bins) < j {
                entry += 1;
            }
            guide.bounds.push(entry as u32);
        }
        guide
    }

    fn bin(&self, x: f64, bins: usize) -> usize {
        match self.binning {
            Binning::Unit { .. } => {
                if x > 0.0 {
                    ((x * bins as f64) as usize).min(bins - 1)
                } else {
                    0
                }
            }
            Binning::Octaves { lo } => {
                if x > lo {
                    usize::try_from((x.to_bits() - lo.to_bits()) >> OCTAVE_SHIFT)
                        .map_or(bins - 1, |b| b.min(bins - 1))
                } else {
                    0
                }
            }
        }
    }

    /// The entries at most `x` of the table the guide was made for, whose entry `i` is
    /// `key(i)`: `keys.partition_point(|&e| e <= x)`, searching one bin's entries.
    #[inline]
    pub(crate) fn count_at_most(&self, x: f64, key: impl Fn(usize) -> f64) -> usize {
        let j = self.bin(x, self.bounds.len() - 1);
        let (mut lo, mut hi) = (self.bounds[j] as usize, self.bounds[j + 1] as usize);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if key(mid) <= x {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(sorted: &[f64], guide: &Guide, probes: impl Iterator<Item = f64>) {
        for x in probes {
            assert_eq!(
                guide.count_at_most(x, |i| sorted[i]),
                sorted.partition_point(|&e| e <= x),
                "at {x:e}"
            );
        }
    }

    fn probes(sorted: &[f64]) -> impl Iterator<Item = f64> + '_ {
        let specials =
            [f64::NAN, f64::NEG_INFINITY, -1.0, -0.0, 0.0, 1.0, 2.0, f64::INFINITY, f64::MIN_POSITIVE];
        specials
            .into_iter()
            .chain(sorted.iter().flat_map(|&e| [e, e.next_down(), e.next_up(), 0.5 * e, 1.5 * e]))
    }

    #[test]
    fn a_guided_count_is_the_binary_search_s_on_a_cdf() {
        // A peaked CDF: most entries crowd near 0 and 1, with repeated values (empty cells).
        let mut cdf: Vec<f64> = (0..=400).map(|j| (j as f64 / 400.0).powi(6)).collect();
        cdf.extend([1.0 - 1e-12, 1.0 - 1e-12, 1.0, 1.0]);
        cdf.sort_by(f64::total_cmp);
        for bins in [1, 7, 256, 4096] {
            let guide = Guide::new(&cdf, Binning::Unit { bins });
            check(&cdf, &guide, probes(&cdf));
            check(&cdf, &guide, (0..=10_000).map(|j| j as f64 / 10_000.0));
        }
    }

    #[test]
    fn a_guided_count_is_the_binary_search_s_on_a_log_grid() {
        let mut nodes = vec![0.0];
        nodes.extend((0..=2200).map(|j| 1e-12 * 10f64.powf(j as f64 / 200.0)));
        nodes.extend((1..=4000).map(|j| 0.1 + (std::f64::consts::PI - 0.1) * j as f64 / 4000.0));
        nodes.sort_by(f64::total_cmp);
        nodes.dedup();
        let guide = Guide::new(&nodes, Binning::Octaves { lo: nodes[1] });
        check(&nodes, &guide, probes(&nodes));
        // No bin holds more than a few dozen nodes: the search stays short.
        let most = guide.bounds.windows(2).map(|w| w[1] - w[0]).max().unwrap();
        assert!(most <= 32, "{most} nodes in one bin");
    }
}
