//! Step 3 of the method: sweep `φ` and `I`, and keep the feasible region (docs/model.md §8, the
//! paper's Figure 4).
//!
//! One model of the swept source per `φ` (at 1 cd, along the design range and the whole
//! detection scan) serves every `I` of that row: the model is affine in `I` (see
//! [`crate::problem`]). Each cell then gets the received illuminance and contrast at the
//! design range, whether both hold with the design's margins (`X · E_th`, `Y · C_th`,
//! [`crate::margin`]), and its detection distance (by the thresholds alone) — the largest scanned
//! range where both hold, the crossing interpolated linearly between scan points (the chosen
//! design is then re-detected exactly by the model). Each row scans a subset of the scenario's
//! scan (docs/model.md §8): every k-th range (at most [`MAP_SCAN_INTERVALS`] steps, 0.08 m for the
//! default 0.2–10.5 m instead of 0.01 m), and every range between two of those where the
//! response is not close to straight (a top-hat cone's edge, a bend), so that the linear
//! interpolation of the crossing holds, and every range about the energy's maximum: a fifth of
//! the work for the same map. The test
//! `the_map_scan_finds_the_fine_scans_detection_distances` measures what it moves.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use uwllf_model::{Limit, Thresholds};

use crate::Progress;
use crate::error::Error;
use crate::problem::{DesignProblem, Response};
use uwllf_model::Model;

/// Most points along either axis of a sweep.
pub const MAX_STEPS: usize = 4096;

/// Most steps of a row's detection scan between ranges where its response is straight: the
/// scenario's scan step, or its span over this many steps where that is coarser.
pub const MAP_SCAN_INTERVALS: usize = 128;

/// How far from straight [relative] a response may bend over one coarse step of the map's scan
/// before the step is scanned at the scenario's resolution. Measured on the test below: 0.05
/// scans 15 % of the points, the detection distances within 2.8 mm of the whole scan's; 2e-3
/// scans 60 % of them, within 1.6 mm.
const MAP_SCAN_BEND: f64 = 0.05;

/// Every how many of the scenario's `n` scan ranges a row's coarse scan takes one.
fn map_stride(n: usize) -> usize {
    (n - 1).div_ceil(MAP_SCAN_INTERVALS).max(1)
}

/// The indices, among `n` scan ranges, of a row's coarse scan: every `stride`-th and the last.
fn coarse_indices(n: usize, stride: usize) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

/// The coarse steps `t` (between `coarse[t]` and `coarse[t + 1]`) over which a quantity of
/// `responses` (at the coarse ranges) bends: its change over the step differs from its
/// neighbouring steps' by more than [`MAP_SCAN_BEND`] of its value, it changes sign, or (the
/// received illuminance) its slope turns between the step and a neighbour.
fn bent_steps(responses: &[Response]) -> Vec<bool> {
    let quantities = |r: &Response| {
        [
            r.e_rsum_lx,
            r.target_luminance,
            r.path_luminance,
            r.background_luminance,
            r.target_luminance - r.path_luminance,
        ]
    };
    let q: Vec<[f64; 5]> = responses.iter().map(quantities).collect();
    let steps = q.len().saturating_sub(1);
    (0..steps)
        .map(|t| {
            (0..5).any(|k| {
                let d = |t: usize| q[t + 1][k] - q[t][k];
                let here = d(t);
                let neighbours: Vec<f64> = [t.checked_sub(1), (t + 1 < steps).then_some(t + 1)]
                    .into_iter()
                    .flatten()
                    .map(d)
                    .collect();
                let expected = neighbours.iter().sum::<f64>() / neighbours.len().max(1) as f64;
                let scale = q[t][k].abs().max(q[t + 1][k].abs());
                // The energy's slope turning beside the step puts its maximum in it or its
                // neighbour, where `E_th` can be met over less than a coarse step (a narrow
                // beam's energy just reaching it).
                let turns = k == 0 && neighbours.iter().any(|&n| n * here < 0.0);
                q[t][k].signum() != q[t + 1][k].signum()
                    || turns
                    || (here - expected).abs() > MAP_SCAN_BEND * scale
            })
        })
        .collect()
}

/// The bounds and resolution of the sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepBounds {
    /// Smallest divergence [rad].
    pub phi_min_rad: f64,
    /// Largest divergence [rad].
    pub phi_max_rad: f64,
    /// Divergences, linearly spaced.
    pub phi_steps: usize,
    /// Smallest intensity [cd].
    pub intensity_min_cd: f64,
    /// Largest intensity [cd].
    pub intensity_max_cd: f64,
    /// Intensities, log spaced.
    pub intensity_steps: usize,
}

impl Default for SweepBounds {
    /// 0.02–0.6 rad and 1e3–1e6 cd, 256 × 256.
    fn default() -> Self {
        SweepBounds {
            phi_min_rad: 0.02,
            phi_max_rad: 0.6,
            phi_steps: 256,
            intensity_min_cd: 1e3,
            intensity_max_cd: 1e6,
            intensity_steps: 256,
        }
    }
}

impl SweepBounds {
    /// Checks the bounds: `0 < φ_min < φ_max < π`, `0 < I_min < I_max`, 2 to 4096 steps.
    pub fn validated(self) -> Result<Self, Error> {
        let b = self;
        let in_open = |v: f64| v.is_finite() && v > 0.0 && v < std::f64::consts::PI;
        if !(in_open(b.phi_min_rad) && in_open(b.phi_max_rad)) {
            return Err(Error::OutOfRange(uwllf_optics::OutOfRange {
                quantity: "phi bounds",
                value: if b.phi_min_rad > 0.0 { b.phi_max_rad } else { b.phi_min_rad },
                unit: "rad",
                range: "(0, π)",
            }));
        }
        if b.phi_max_rad <= b.phi_min_rad {
            return Err(Error::EmptyBounds {
                quantity: "phi",
                from: b.phi_min_rad,
                to: b.phi_max_rad,
                unit: "rad",
            });
        }
        crate::error::positive("intensity_min_cd", b.intensity_min_cd, "cd")?;
        crate::error::positive("intensity_max_cd", b.intensity_max_cd, "cd")?;
        if b.intensity_max_cd <= b.intensity_min_cd {
            return Err(Error::EmptyBounds {
                quantity: "intensity",
                from: b.intensity_min_cd,
                to: b.intensity_max_cd,
                unit: "cd",
            });
        }
        for (quantity, count) in [("phi_steps", b.phi_steps), ("intensity_steps", b.intensity_steps)] {
            if !(2..=MAX_STEPS).contains(&count) {
                return Err(Error::SweepSize { quantity, count, max: MAX_STEPS });
            }
        }
        Ok(b)
    }

    /// The divergences [rad], linearly spaced.
    pub fn phis_rad(&self) -> Vec<f64> {
        let n = self.phi_steps - 1;
        (0..=n)
            .map(|i| self.phi_min_rad + (self.phi_max_rad - self.phi_min_rad) * i as f64 / n as f64)
            .collect()
    }

    /// The intensities [cd], log spaced.
    pub fn intensities_cd(&self) -> Vec<f64> {
        let n = self.intensity_steps - 1;
        let (lo, hi) = (self.intensity_min_cd.ln(), self.intensity_max_cd.ln());
        (0..=n).map(|i| (lo + (hi - lo) * i as f64 / n as f64).exp()).collect()
    }
}

/// One divergence of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// `φ` [rad].
    pub phi_rad: f64,
    /// The swept source's response per cd at the design range.
    pub design_per_cd: Response,
    /// The beam's width at the design point, `2 l tan(φ/2)` [m].
    pub beam_width_m: f64,
}

/// One (`φ`, `I`) of the sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// `E_Rsum` at the design range [lx].
    pub e_rsum_lx: f64,
    /// `C` at the design range (`None` when undefined).
    pub contrast: Option<f64>,
    /// `E_Rsum >= X · E_th` at the design range (`X` the energy margin).
    pub energy_ok: bool,
    /// `|C| >= Y · C_th` at the design range (`Y` the contrast margin).
    pub contrast_ok: bool,
    /// Detection distance [m] (`None`: not detectable anywhere in the scan, or not scanned,
    /// [`Depth::DesignRange`]).
    pub detection_distance_m: Option<f64>,
    /// What ends it (`None`: not scanned).
    pub limited_by: Option<Limit>,
}

impl Cell {
    /// Both thresholds met at the design range.
    pub fn feasible(&self) -> bool {
        self.energy_ok && self.contrast_ok
    }
}

/// The sweep: its rows and the grid of cells, row-major (`φ` then `I`).
#[derive(Debug, Clone, PartialEq)]
pub struct FeasibleRegion {
    /// The bounds swept.
    pub bounds: SweepBounds,
    /// The intensities [cd].
    pub intensities_cd: Vec<f64>,
    /// One row a divergence.
    pub rows: Vec<Row>,
    /// `rows.len() × intensities_cd.len()` cells.
    pub cells: Vec<Cell>,
    /// The fixed sources' response at the design range.
    pub fixed_design: Response,
    /// The model's thresholds: they define the detection distance.
    pub thresholds: Thresholds,
    /// What a cell must meet at the design range: the thresholds times the margins.
    pub required: Thresholds,
    /// Per row, its detection scan (empty when not [`scanned`](Self::scanned)).
    pub scans: Vec<RowScan>,
}

/// One row's detection scan: a subset of the scenario's scan ranges (see the module's docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RowScan {
    /// The ranges [m], increasing.
    pub ranges_m: Vec<f64>,
    /// The swept source's response per cd at each.
    pub per_cd: Vec<Response>,
    /// The fixed sources' response at each.
    pub fixed: Vec<Response>,
}

impl FeasibleRegion {
    /// The cell at divergence index `i` and intensity index `j`.
    pub fn cell(&self, i: usize, j: usize) -> &Cell {
        &self.cells[i * self.intensities_cd.len() + j]
    }

    /// How many cells meet both thresholds.
    pub fn feasible_count(&self) -> usize {
        self.cells.iter().filter(|c| c.feasible()).count()
    }

    /// Whether the cells carry detection distances ([`Depth::Full`]).
    pub fn scanned(&self) -> bool {
        self.scans.first().is_some_and(|s| !s.ranges_m.is_empty())
    }

    /// The detection distance [m] (interpolated between scan points) and its limit with the
    /// swept source of row `i` at any intensity `I` [cd], not only the grid's; `None` for a
    /// region not [`scanned`](Self::scanned).
    pub fn detection_distance(&self, i: usize, intensity_cd: f64) -> Option<(Option<f64>, Limit)> {
        if !self.scanned() {
            return None;
        }
        let scan = &self.scans[i];
        Some(detection_distance(&scan.ranges_m, &scan.per_cd, &scan.fixed, intensity_cd, &self.thresholds))
    }

    /// The response at the design range with the swept source at `I` in row `i`.
    pub fn design_response(&self, i: usize, intensity_cd: f64) -> Response {
        self.rows[i].design_per_cd.at(intensity_cd, &self.fixed_design)
    }
}

/// The worst case of `regions` (one a water, all swept over the same bounds), cell by cell:
/// the least `E_Rsum`, the `C` of least `|C|`, feasible only where every water is, and the
/// least detection distance of the waters scanned. Rows and scans are the first region's (the
/// nominal water); one region is returned as it is.
pub fn worst_case(regions: &[FeasibleRegion]) -> FeasibleRegion {
    let mut out = regions[0].clone();
    for other in &regions[1..] {
        for (w, o) in out.cells.iter_mut().zip(&other.cells) {
            w.e_rsum_lx = w.e_rsum_lx.min(o.e_rsum_lx);
            w.contrast = match (w.contrast, o.contrast) {
                (Some(a), Some(b)) => Some(if b.abs() < a.abs() { b } else { a }),
                (a, b) => a.or(b),
            };
            w.energy_ok &= o.energy_ok;
            w.contrast_ok &= o.contrast_ok;
            if other.scanned()
                && (o.detection_distance_m < w.detection_distance_m || o.detection_distance_m.is_none())
            {
                w.detection_distance_m = o.detection_distance_m;
                w.limited_by = o.limited_by;
            }
        }
    }
    out
}

/// The margins `(E/E_th − 1, |C|/C_th − 1)` of `r` (the contrast's `+∞` where `C` is undefined
/// with a lit target, `−1` where nothing is lit): both at least 0 where `r` meets the thresholds.
fn margins(r: &Response, t: &Thresholds) -> (f64, f64) {
    let me = r.e_rsum_lx / t.energy_lx() - 1.0;
    let mc = match r.contrast() {
        Some(c) => c.abs() / t.contrast() - 1.0,
        None if r.target_luminance > 0.0 => f64::INFINITY,
        None => -1.0,
    };
    (me, mc)
}

/// The detection distance over scan `ranges` for the swept responses `per_cd` at `I` and the
/// fixed responses `fixed`: the farthest scan range where both margins hold, moved on to where
/// the first of them to fail reaches zero (each interpolated linearly to the next range), and
/// the threshold that fails there.
fn detection_distance(
    ranges: &[f64],
    per_cd: &[Response],
    fixed: &[Response],
    intensity_cd: f64,
    t: &Thresholds,
) -> (Option<f64>, Limit) {
    let at = |j: usize| margins(&per_cd[j].at(intensity_cd, &fixed[j]), t);
    let holds = |(me, mc): (f64, f64)| me >= 0.0 && mc >= 0.0;
    let last = ranges.len() - 1;
    let mut next = at(last);
    if holds(next) {
        return (Some(ranges[last]), Limit::ScanLimit);
    }
    // The share of the step from a margin `h` ≥ 0 to its zero, where it fails at the next range
    // (`n` < 0; an infinite `n` cannot fail).
    let crossing = |h: f64, n: f64| -> f64 {
        if n >= 0.0 {
            return f64::INFINITY;
        }
        let n = if n.is_finite() { n } else { -1.0 };
        let frac = h / (h - n);
        if frac.is_finite() { frac.clamp(0.0, 1.0) } else { 0.0 }
    };
    for j in (0..last).rev() {
        let here = at(j);
        if holds(here) {
            let energy = crossing(here.0, next.0);
            let contrast = crossing(here.1, next.1);
            let (frac, limit) =
                if contrast < energy { (contrast, Limit::Contrast) } else { (energy, Limit::Energy) };
            return (Some(ranges[j] + frac * (ranges[j + 1] - ranges[j])), limit);
        }
        next = here;
    }
    let limit = if at(0).0 >= 0.0 { Limit::Contrast } else { Limit::Energy };
    (None, limit)
}

/// How much of the model a sweep evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depth {
    /// The design range and the whole detection scan (each cell's detection distance).
    Full,
    /// The design range only: feasibility, not detection distances (a quarter of the time
    /// under the multiple-scattering model, for the extra waters of a range).
    DesignRange,
}

/// Sweeps `problem` over `bounds`, reporting each finished divergence to `progress`; when
/// `progress` is [cancelled](Progress::cancelled) the sweep stops before its next divergence
/// with `Error::Model(uwllf_model::Error::Cancelled)`.
pub fn sweep(
    problem: &DesignProblem,
    bounds: SweepBounds,
    progress: &dyn Progress,
) -> Result<FeasibleRegion, Error> {
    sweep_to(problem, bounds, Depth::Full, progress)
}

/// [`sweep`] to `depth`: without the scan the region has no scan ranges and its cells no
/// detection distance.
pub fn sweep_to(
    problem: &DesignProblem,
    bounds: SweepBounds,
    depth: Depth,
    progress: &dyn Progress,
) -> Result<FeasibleRegion, Error> {
    let limit = problem.scene().backdrop.map_or(f64::INFINITY, |b| b.range_m() * (1.0 - 1e-9));
    let (ranges, stride) = match depth {
        Depth::Full => {
            let ranges = problem.options().detection.ranges(limit);
            let stride = map_stride(ranges.len());
            (ranges, stride)
        }
        Depth::DesignRange => (Vec::new(), 1),
    };
    sweep_over(problem, bounds, &ranges, stride, progress)
}

/// [`sweep`] with each cell's detection distance from a subset of the scan `ranges` [m] (none
/// when empty): every `stride`-th, refined where the response bends (`stride` 1: all of them).
fn sweep_over(
    problem: &DesignProblem,
    bounds: SweepBounds,
    ranges: &[f64],
    stride: usize,
    progress: &dyn Progress,
) -> Result<FeasibleRegion, Error> {
    let bounds = bounds.validated()?;
    let phis = bounds.phis_rad();
    let intensities = bounds.intensities_cd();
    let t = problem.options().thresholds;
    let required = problem.required_thresholds();
    let scanned = !ranges.is_empty();
    let r_design = problem.design_range_m();
    let fixed = problem.fixed_responses(ranges)?;
    let plan = ScanPlan::new(ranges.len(), stride, &fixed);
    let fixed_design = problem.fixed_responses(&[r_design])?[0];
    let l = problem.source_to_design_point_m();
    let done = AtomicUsize::new(0);

    let rows: Vec<(Row, Vec<Cell>, RowScan)> = phis
        .par_iter()
        .map(|&phi| -> Result<(Row, Vec<Cell>, RowScan), Error> {
            if progress.cancelled() {
                return Err(uwllf_model::Error::Cancelled.into());
            }
            let model = problem.swept_model(phi)?;
            // One range by the curve: no axis table is built for a model that serves one row.
            let design_per_cd = crate::problem::Response::from_evaluation(&model.curve(&[r_design])?[0]);
            let scan = row_scan(&model, ranges, &fixed, &plan)?;
            let cells = intensities
                .iter()
                .map(|&i| {
                    let r = design_per_cd.at(i, &fixed_design);
                    let energy_ok = margins(&r, &required).0 >= 0.0;
                    let contrast = r.contrast();
                    let contrast_ok = match contrast {
                        Some(c) => c.abs() >= required.contrast(),
                        None => r.target_luminance > 0.0,
                    };
                    let (dd, limited_by) = if scanned {
                        let (dd, limit) =
                            detection_distance(&scan.ranges_m, &scan.per_cd, &scan.fixed, i, &t);
                        (dd, Some(limit))
                    } else {
                        (None, None)
                    };
                    Cell {
                        e_rsum_lx: r.e_rsum_lx,
                        contrast,
                        energy_ok,
                        contrast_ok,
                        detection_distance_m: dd,
                        limited_by,
                    }
                })
                .collect();
            progress.advance(done.fetch_add(1, Ordering::Relaxed) + 1, phis.len());
            Ok((Row { phi_rad: phi, design_per_cd, beam_width_m: 2.0 * l * (0.5 * phi).tan() }, cells, scan))
        })
        .collect::<Result<_, _>>()?;

    let mut out_rows = Vec::with_capacity(rows.len());
    let mut cells = Vec::with_capacity(rows.len() * intensities.len());
    let mut scans = Vec::with_capacity(rows.len());
    for (row, c, scan) in rows {
        out_rows.push(row);
        cells.extend(c);
        scans.push(scan);
    }
    Ok(FeasibleRegion {
        bounds,
        intensities_cd: intensities,
        rows: out_rows,
        cells,
        fixed_design,
        thresholds: t,
        required,
        scans,
    })
}

/// What every row's scan shares: the indices of the coarse scan among the scenario's ranges
/// (every `stride`-th and the last) and the coarse steps over which the fixed sources' light
/// bends (the same in every row).
struct ScanPlan {
    coarse: Vec<usize>,
    fixed_bent: Vec<bool>,
}

impl ScanPlan {
    /// The plan over `n` scan ranges with the fixed sources' responses `fixed` there.
    fn new(n: usize, stride: usize, fixed: &[Response]) -> Self {
        if n == 0 {
            return ScanPlan { coarse: Vec::new(), fixed_bent: Vec::new() };
        }
        let coarse = coarse_indices(n, stride);
        let coarse_fixed: Vec<Response> = coarse.iter().map(|&k| fixed[k]).collect();
        ScanPlan { fixed_bent: bent_steps(&coarse_fixed), coarse }
    }
}

/// The scan of one row's `model` (the swept source at 1 cd) over `ranges` [m] with the fixed
/// sources' responses `fixed` there: the `plan`'s coarse ranges, and all of them over the
/// coarse steps where the response bends ([`bent_steps`]).
fn row_scan(model: &Model, ranges: &[f64], fixed: &[Response], plan: &ScanPlan) -> Result<RowScan, Error> {
    if ranges.is_empty() {
        return Ok(RowScan::default());
    }
    let responses = |idx: &[usize]| -> Result<Vec<Response>, Error> {
        let at: Vec<f64> = idx.iter().map(|&k| ranges[k]).collect();
        Ok(model.curve(&at)?.iter().map(Response::from_evaluation).collect())
    };
    let coarse = &plan.coarse;
    let coarse_per_cd = responses(coarse)?;
    // The bends of the light the camera gets with the fixed sources at the row's lowest and
    // highest intensity alike: judged on the swept source alone and on the fixed ones alone.
    let bent: Vec<bool> =
        bent_steps(&coarse_per_cd).iter().zip(&plan.fixed_bent).map(|(a, b)| *a || *b).collect();
    let between: Vec<usize> =
        coarse.windows(2).zip(&bent).filter(|&(_, &b)| b).flat_map(|(w, _)| w[0] + 1..w[1]).collect();
    let between_per_cd = responses(&between)?;
    // Merge the two increasing index lists.
    let mut merged: Vec<(usize, Response)> =
        coarse.iter().copied().zip(coarse_per_cd).chain(between.into_iter().zip(between_per_cd)).collect();
    merged.sort_by_key(|&(k, _)| k);
    Ok(RowScan {
        ranges_m: merged.iter().map(|&(k, _)| ranges[k]).collect(),
        fixed: merged.iter().map(|&(k, _)| fixed[k]).collect(),
        per_cd: merged.into_iter().map(|(_, r)| r).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids() {
        let b =
            SweepBounds { phi_steps: 3, intensity_steps: 4, ..SweepBounds::default() }.validated().unwrap();
        assert_eq!(b.phis_rad(), vec![0.02, 0.31, 0.6]);
        let i = b.intensities_cd();
        // 1e3, 1e4, 1e5, 1e6: log spaced.
        for (got, want) in i.iter().zip([1e3, 1e4, 1e5, 1e6]) {
            assert!((got / want - 1.0).abs() < 1e-12);
        }
        assert!(
            SweepBounds { phi_min_rad: 0.5, phi_max_rad: 0.4, ..SweepBounds::default() }.validated().is_err()
        );
        assert!(SweepBounds { intensity_steps: 1, ..SweepBounds::default() }.validated().is_err());
    }

    #[test]
    fn a_cancelled_sweep_stops_early_without_a_result() {
        /// Asks to stop once `after` divergences are done, counting the divergences it saw.
        struct StopAfter(usize, std::sync::atomic::AtomicUsize);
        impl Progress for StopAfter {
            fn advance(&self, _done: usize, _total: usize) {
                self.1.fetch_add(1, Ordering::Relaxed);
            }
            fn cancelled(&self) -> bool {
                self.1.load(Ordering::Relaxed) >= self.0
            }
        }
        let problem =
            DesignProblem::new(uwllf_optics::paper::design_case(), Default::default(), 0, 5.10).unwrap();
        let bounds = SweepBounds { phi_steps: 200, intensity_steps: 4, ..SweepBounds::default() };
        let stop = StopAfter(2, Default::default());
        let err = sweep_to(&problem, bounds, Depth::DesignRange, &stop).unwrap_err();
        assert_eq!(err, Error::Model(uwllf_model::Error::Cancelled));
        // Each worker thread finishes at most the divergence it was on.
        let seen = stop.1.into_inner();
        assert!(seen <= 2 + rayon::current_num_threads(), "{seen} of 200 divergences");
    }

    #[test]
    fn the_map_scan_finds_the_fine_scans_detection_distances() {
        // The paper's design case under both models, 6 divergences across the default bounds ×
        // 24 intensities: each cell's detection distance from the map's scan against the
        // scenario's whole 0.01 m scan.
        for scattering in [uwllf_model::Scattering::Duntley, uwllf_model::Scattering::Multiple] {
            let options = uwllf_model::ModelOptions { scattering, ..Default::default() };
            let problem = DesignProblem::new(uwllf_optics::paper::design_case(), options, 0, 5.10).unwrap();
            let bounds = SweepBounds { phi_steps: 6, intensity_steps: 24, ..SweepBounds::default() };
            let ranges = problem.options().detection.ranges(f64::INFINITY);
            let stride = map_stride(ranges.len());
            assert_eq!(stride, 9);
            let fine = sweep_over(&problem, bounds, &ranges, 1, &crate::Silent).unwrap();
            let map = sweep_over(&problem, bounds, &ranges, stride, &crate::Silent).unwrap();
            let (mut worst, mut missed, mut limit_differs) = (0.0f64, 0, 0);
            for (f, m) in fine.cells.iter().zip(&map.cells) {
                limit_differs += usize::from(f.limited_by != m.limited_by);
                match (f.detection_distance_m, m.detection_distance_m) {
                    (Some(a), Some(b)) => worst = worst.max((a - b).abs()),
                    (None, None) => {}
                    _ => missed += 1,
                }
            }
            let points: usize = map.scans.iter().map(|s| s.ranges_m.len()).sum();
            // Measured: at most 2.2 mm (duntley) and 3.3 mm (multiple) apart, no cell detectable
            // in one and not the other, the same threshold ending each, on 1018 and 1508 of the
            // 6180 scan points: under a quarter of the fine scan's. Within one step of the fine
            // scan. (Before the energy's turning slope was scanned finely, 2026-12-25, fourteenth
            // session: 938 and 1420 points, and with the planar light's finer normals one cell
            // whose energy just reached `E_th` at its maximum, DD 4.23 m, was missed.)
            assert!(worst < 1e-2, "{scattering:?}: detection distances up to {worst} m off the fine scan's");
            assert_eq!((missed, limit_differs), (0, 0), "{scattering:?}");
            assert!(points * 4 < 6 * ranges.len(), "{scattering:?}: {points} points");
        }
    }

    #[test]
    fn interpolated_crossing() {
        // Energy only: E = I · e(r) with e falling linearly from 2 to 0 lx/cd over 0..2 m;
        // with I = 1 cd and E_th = 1 lx the crossing is at r = 1 m exactly.
        let t = Thresholds::new(1.0, 0.1).unwrap();
        let ranges = [0.0, 0.5, 1.5, 2.0];
        let per_cd: Vec<Response> = ranges
            .iter()
            .map(|&r| Response {
                e_rsum_lx: 2.0 - r,
                target_luminance: 10.0,
                path_luminance: 1.0,
                background_luminance: 1.0,
            })
            .collect();
        let fixed = vec![Response::default(); 4];
        let (dd, limit) = detection_distance(&ranges, &per_cd, &fixed, 1.0, &t);
        assert!((dd.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(limit, Limit::Energy);
    }
}
