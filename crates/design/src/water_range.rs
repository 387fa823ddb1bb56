//! The water as a range, not a point (docs/scenario.md, "Water as a range"; docs/model.md §1).
//!
//! The real water's `c` and albedo are known to perhaps ±20 %, and its phase function only by
//! kind. A design over a [`WaterRange`] must meet the thresholds in every sampled water (its
//! worst case). Sampling: `points_per_axis` evenly spaced values of each quantity given as a
//! range (2: its ends), every combination of them for every phase function listed (the
//! corners), plus the centre (`c` and albedo at their midpoints) for each phase function. The
//! centre of the first phase function is the nominal water, the one the report's curves use.

use uwllf_optics::water::DEFAULT_K_OVER_C;
use uwllf_optics::{Phase, Water};

use crate::error::Error;

/// Most values of one quantity the sampling takes.
pub const MAX_POINTS_PER_AXIS: usize = 9;

/// A closed interval `[min, max]` (a point when `min == max`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    min: f64,
    max: f64,
}

impl Interval {
    /// `[min, max]` of `quantity` in `unit`: both finite, `min <= max`.
    pub fn new(quantity: &'static str, min: f64, max: f64, unit: &'static str) -> Result<Self, Error> {
        if !(min.is_finite() && max.is_finite()) || min > max {
            return Err(Error::EmptyBounds { quantity, from: min, to: max, unit });
        }
        Ok(Interval { min, max })
    }

    /// The point `[v, v]`.
    pub fn point(v: f64) -> Self {
        Interval { min: v, max: v }
    }

    /// The least value.
    pub fn min(&self) -> f64 {
        self.min
    }

    /// The largest value.
    pub fn max(&self) -> f64 {
        self.max
    }

    /// The midpoint.
    pub fn centre(&self) -> f64 {
        if self.min == self.max { self.min } else { 0.5 * (self.min + self.max) }
    }

    /// Whether it is a single value.
    pub fn is_point(&self) -> bool {
        self.min == self.max
    }

    /// `n` evenly spaced values from `min` to `max` (the point alone for a point).
    fn values(&self, n: usize) -> Vec<f64> {
        if self.is_point() {
            return vec![self.min];
        }
        (0..n).map(|i| self.min + (self.max - self.min) * i as f64 / (n - 1) as f64).collect()
    }
}

/// The waters a design must hold in.
#[derive(Debug, Clone, PartialEq)]
pub struct WaterRange {
    /// Beam attenuation `c` [1/m].
    pub c_per_m: Interval,
    /// Single-scattering albedo `b / c`.
    pub albedo: Interval,
    /// Diffuse attenuation `k` [1/m] fixed over the range; `None`: `c / 2.7` in each water.
    pub k_per_m: Option<f64>,
    /// The reference attenuation for AL [1/m], one for all (ranges stay where they are).
    pub c_ref_per_m: f64,
    /// The phase functions, each with a name for reports; at least one.
    pub phases: Vec<(String, Phase)>,
    /// Values taken of each quantity given as a range, 2 to [`MAX_POINTS_PER_AXIS`].
    pub points_per_axis: usize,
}

/// One sampled water.
#[derive(Debug, Clone, PartialEq)]
pub struct WaterSample {
    /// `c` [1/m].
    pub c_per_m: f64,
    /// The albedo.
    pub albedo: f64,
    /// The phase function's name.
    pub phase: String,
    /// The centre of the range (for its phase function).
    pub centre: bool,
    /// The water.
    pub water: Water,
}

impl WaterSample {
    /// `c = 1.1 1/m, albedo = 0.75, turbid-harbor` (with `centre` where it is).
    pub fn label(&self) -> String {
        format!(
            "c = {} 1/m, albedo = {}, {}{}",
            self.c_per_m,
            self.albedo,
            self.phase,
            if self.centre { " (centre)" } else { "" }
        )
    }
}

impl WaterRange {
    /// Whether the range is one water.
    pub fn is_point(&self) -> bool {
        self.c_per_m.is_point() && self.albedo.is_point() && self.phases.len() == 1
    }

    /// The sampling, as a sentence for reports.
    pub fn sampling(&self) -> String {
        if self.is_point() {
            return "one water (no range given)".into();
        }
        let n = self.points_per_axis;
        format!(
            "{} waters: {} of c and albedo where each is a range ({}), every combination for each of {} phase \
             function(s), plus the centre (c and albedo at their midpoints) for each",
            self.samples_count(),
            n,
            if n == 2 {
                "its ends: the corners".to_string()
            } else {
                format!("{n} evenly spaced values from end to end")
            },
            self.phases.len()
        )
    }

    fn samples_count(&self) -> usize {
        self.grid().len()
    }

    /// The (c, albedo, phase index, centre) of each sample, the nominal first.
    fn grid(&self) -> Vec<(f64, f64, usize, bool)> {
        let n = self.points_per_axis;
        let (cc, ac) = (self.c_per_m.centre(), self.albedo.centre());
        let mut out = Vec::new();
        for p in 0..self.phases.len() {
            out.push((cc, ac, p, true));
            for &c in &self.c_per_m.values(n) {
                for &a in &self.albedo.values(n) {
                    if !(c == cc && a == ac) {
                        out.push((c, a, p, false));
                    }
                }
            }
        }
        out
    }

    /// The sampled waters, the nominal (the centre of the first phase function) first.
    pub fn samples(&self) -> Result<Vec<WaterSample>, Error> {
        if !(2..=MAX_POINTS_PER_AXIS).contains(&self.points_per_axis) {
            return Err(Error::SweepSize {
                quantity: "water points_per_axis",
                count: self.points_per_axis,
                max: MAX_POINTS_PER_AXIS,
            });
        }
        self.grid()
            .into_iter()
            .map(|(c, albedo, p, centre)| {
                let (name, phase) = &self.phases[p];
                let k = self.k_per_m.unwrap_or(c * DEFAULT_K_OVER_C);
                let water =
                    Water::new(c, k, albedo, phase.clone())?.with_reference_attenuation(self.c_ref_per_m)?;
                Ok(WaterSample { c_per_m: c, albedo, phase: name.clone(), centre, water })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::{HenyeyGreenstein, PetzoldWater, Tabulated};

    fn range(c: (f64, f64), a: (f64, f64), phases: usize, n: usize) -> WaterRange {
        let all = [
            ("turbid-harbor", Phase::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor))),
            ("hg 0.9", Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.9).unwrap())),
        ];
        WaterRange {
            c_per_m: Interval::new("c", c.0, c.1, "1/m").unwrap(),
            albedo: Interval::new("albedo", a.0, a.1, "1").unwrap(),
            k_per_m: None,
            c_ref_per_m: 1.43,
            phases: all[..phases].iter().map(|(n, p)| (n.to_string(), p.clone())).collect(),
            points_per_axis: n,
        }
    }

    #[test]
    fn corners_plus_centre() {
        // A point: the one water, with k = c / 2.7 as a scenario gives it.
        let s = range((1.3, 1.3), (0.8, 0.8), 1, 2).samples().unwrap();
        assert_eq!(s.len(), 1);
        assert!(s[0].centre && s[0].water.k_per_m() == 1.3 * DEFAULT_K_OVER_C);
        // c and albedo ranges: 4 corners and the centre, the centre first.
        let s = range((1.1, 1.6), (0.75, 0.9), 1, 2).samples().unwrap();
        let cs: Vec<(f64, f64)> = s.iter().map(|w| (w.c_per_m, w.albedo)).collect();
        assert_eq!(cs, vec![(1.35, 0.825), (1.1, 0.75), (1.1, 0.9), (1.6, 0.75), (1.6, 0.9)]);
        assert!(s.iter().all(|w| w.water.c_ref_per_m() == 1.43));
        // Two phase functions: each with its corners and centre.
        assert_eq!(range((1.1, 1.6), (0.75, 0.9), 2, 2).samples().unwrap().len(), 10);
        // Three points a range: the centre is on the grid, 9 in all.
        assert_eq!(range((1.1, 1.6), (0.75, 0.9), 1, 3).samples().unwrap().len(), 9);
        assert!(range((1.1, 1.6), (0.8, 0.8), 1, 1).samples().is_err());
        assert!(Interval::new("c_per_m", 1.6, 1.1, "1/m").is_err());
    }
}
