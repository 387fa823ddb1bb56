//! One line of sight by Monte Carlo (issue: Monte Carlo, line-of-sight mode): the quantities
//! of the model's Eq. 7 (docs/model.md §6) along the optical axis or a pixel's ray.
//!
//! Two runs with independent streams: one with the target board in place, whose paths split
//! into the target luminance `L_T` (light that met the board) and the path luminance in front
//! of it `L(0, r0)`; one without the board, the background `L(0, r2)`. Then
//!
//! ```text
//! C = (L_T + L(0, r0) − L_b) / L_b,   σ_C² = (σ_a² + (L_a / L_b)² σ_b²) / L_b²
//! ```
//!
//! with `L_a = L_T + L(0, r0)` the apparent luminance of the target (first order in the
//! errors, the runs being independent). Under backward tracing the background's run also
//! notes what the board would block of it (`crate::ghost`), `D = L_b − L(0, r0)` on the same
//! paths, and then `L(0, r0) = L_b − D` and `C = (L_T − D) / L_b`, whose error no longer
//! carries the two runs' independent noise in `L(0, r0)` and `L_b`.

use std::ops::ControlFlow;

use uwllf_optics::{UnitVec3, Vec3};

use crate::estimate::Accumulate;
use crate::estimate::{
    Cancelled, Estimate, Sums, never_cancelled, run_samples, run_samples_until, run_until,
};
use crate::ghost::{Blocked, Ghost, GhostSums, MAX_GHOSTS, ghosts_of};
use crate::light_tracing::{Split, combined_until};
use crate::scene::McScene;
use crate::tracer::{TraceSettings, Tracer};

/// How a line of sight is estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Estimator {
    /// Backward path tracing alone (as the image is made).
    Backward,
    /// Light tracing for the paths whose first scattering after a lamp turns the light by less
    /// than `glow_angle_rad` (the lamp's forward glow), backward tracing for all others
    /// ([`combined`](crate::light_tracing::combined)); as many photons as paths.
    Combined(Split),
}

impl Estimator {
    /// The default: backward tracing. With the glow strategies of `crate::glow` it has the
    /// smallest spread between seeds in the paper's geometry, for the background and the
    /// target; light tracing's connections to the line of sight keep a heavy tail where a
    /// photon's track runs close along it (BENCHMARKS.md).
    pub const DEFAULT: Estimator = Estimator::Backward;

    /// The combined estimator as the cross-check: light tracing for the glow within 0.3 rad
    /// (17°, past Petzold's forward peak), except the paths whose last turn is under 0.3 rad
    /// too, which light tracing reaches only by tracks running along the line of sight.
    pub const CROSS_CHECK: Estimator =
        Estimator::Combined(Split { glow_angle_rad: 0.3, camera_angle_rad: 0.3 });

    /// Estimates the radiance arriving at the camera from `direction` in `scene`, `samples`
    /// paths (and photons) in stream `stream` of `seed`; `report(done, total, sums)` after
    /// each round.
    #[allow(clippy::too_many_arguments)]
    pub fn estimate(
        &self,
        scene: &McScene,
        settings: TraceSettings,
        direction: UnitVec3,
        samples: u64,
        seed: u64,
        stream: u64,
        mut report: impl FnMut(u64, u64, &Sums),
    ) -> RayEstimate {
        let run = self.estimate_until(scene, settings, direction, samples, seed, stream, |d, t, s| {
            report(d, t, s);
            ControlFlow::Continue(())
        });
        never_cancelled(run)
    }

    /// [`Estimator::estimate`] that `report` may stop after any round by returning
    /// [`ControlFlow::Break`]: then [`Cancelled`] and no estimate.
    #[allow(clippy::too_many_arguments)]
    pub fn estimate_until(
        &self,
        scene: &McScene,
        settings: TraceSettings,
        direction: UnitVec3,
        samples: u64,
        seed: u64,
        stream: u64,
        mut report: impl FnMut(u64, u64, &Sums) -> ControlFlow<()>,
    ) -> Result<RayEstimate, Cancelled> {
        match *self {
            Estimator::Backward => {
                let tracer = Tracer::new(scene, settings);
                let sums = run_samples_until(
                    samples,
                    seed,
                    stream,
                    |rng, _| tracer.radiance(Vec3::ZERO, direction, rng),
                    |s| report(s.n, samples, s),
                )?;
                Ok(RayEstimate::from_sums(&sums))
            }
            Estimator::Combined(split) => {
                combined_until(scene, settings, direction, samples, samples, split, seed, stream, report)
            }
        }
    }
}

/// The open water's run along `direction` in `scene` (which has no board) with the places of
/// `ghosts` boards noted (`crate::ghost`, at most [`crate::ghost::MAX_GHOSTS`]): the same paths
/// as [`Estimator::Backward`]'s run, and what each board would block of their light; `report`
/// as [`Estimator::estimate_until`]'s.
#[allow(clippy::too_many_arguments)]
pub fn open_run_until(
    scene: &McScene,
    settings: TraceSettings,
    direction: UnitVec3,
    ghosts: &[Ghost],
    samples: u64,
    seed: u64,
    stream: u64,
    mut report: impl FnMut(u64, u64, &Sums) -> ControlFlow<()>,
) -> Result<GhostSums, Cancelled> {
    let tracer = Tracer::new(scene, settings);
    run_until(
        samples,
        seed,
        stream,
        |rng, _| tracer.radiance_with_ghosts(Vec3::ZERO, direction, ghosts, rng),
        |s: &GhostSums| report(s.sums.n, samples, &s.sums),
    )
}

/// The background's run along a line of sight (the water without the board), with what the
/// board at each of the target's ranges would block of it (`crate::ghost`; under backward
/// tracing only). More than [`MAX_GHOSTS`] boards trace the same paths again for the next
/// ones, so every board is paired with the same background.
#[derive(Debug, Clone)]
pub struct BackgroundRun {
    /// The background's estimate.
    pub estimate: RayEstimate,
    /// The runs' sums, one per [`MAX_GHOSTS`] boards (empty without ghosts).
    runs: Vec<GhostSums>,
}

impl BackgroundRun {
    /// Runs `samples` paths of `estimator` along `direction` in `open` (no board) in `stream`,
    /// noting `ghosts` under backward tracing; `report(done, total, sums)` after each round
    /// (`done` counts every pass over the paths), and may stop the run.
    #[allow(clippy::too_many_arguments)]
    pub fn run_until(
        open: &McScene,
        settings: TraceSettings,
        estimator: Estimator,
        direction: UnitVec3,
        ghosts: &[Ghost],
        samples: u64,
        seed: u64,
        stream: u64,
        mut report: impl FnMut(u64, u64, &Sums) -> ControlFlow<()>,
    ) -> Result<Self, Cancelled> {
        let passes = Self::passes_for(estimator, ghosts.len());
        if ghosts.is_empty() || estimator != Estimator::Backward {
            let estimate =
                estimator.estimate_until(open, settings, direction, samples, seed, stream, report)?;
            return Ok(BackgroundRun { estimate, runs: Vec::new() });
        }
        let runs = ghosts
            .chunks(MAX_GHOSTS)
            .enumerate()
            .map(|(i, chunk)| {
                open_run_until(open, settings, direction, chunk, samples, seed, stream, |d, _, s| {
                    report(i as u64 * samples + d, passes * samples, s)
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(BackgroundRun { estimate: RayEstimate::from_sums(&runs[0].sums), runs })
    }

    /// How many times the run traced its paths (once a [`MAX_GHOSTS`] boards).
    pub fn passes(&self) -> u64 {
        (self.runs.len() as u64).max(1)
    }

    /// How many times a run of `estimator` noting `boards` ghosts traces its paths: once a
    /// [`MAX_GHOSTS`] boards under backward tracing, else once.
    pub fn passes_for(estimator: Estimator, boards: usize) -> u64 {
        match estimator {
            Estimator::Backward => boards.div_ceil(MAX_GHOSTS).max(1) as u64,
            Estimator::Combined(_) => 1,
        }
    }

    /// This run and `other`, a run of the same ghosts in another stream, as one.
    pub fn merged(mut self, other: &BackgroundRun) -> Self {
        if self.runs.len() == other.runs.len() && !self.runs.is_empty() {
            for (a, b) in self.runs.iter_mut().zip(&other.runs) {
                a.merge(b);
            }
            self.estimate = RayEstimate::from_sums(&self.runs[0].sums);
        } else {
            self.estimate = self.estimate.merged(&other.estimate);
            self.runs.clear();
        }
        self
    }

    /// What the board at ghost `k` blocks, paired with [`BackgroundRun::estimate`] (`None`
    /// where the run noted no ghosts).
    pub fn blocked(&self, k: usize) -> Option<Blocked> {
        self.runs.get(k / MAX_GHOSTS).map(|r| r.blocked(k % MAX_GHOSTS))
    }
}

/// Stream of the run with the target (the axis; a pixel uses its index). The combined
/// estimator also uses the next stream (`u64::MAX + 1` wraps to 0, pixel (0, 0)'s: axis and
/// pixel runs are never mixed).
pub const AXIS_STREAM: u64 = u64::MAX;
/// XORed into a stream to key the background run apart from the target's.
pub const BACKGROUND_STREAM: u64 = 0x6261_636B_6772_6F75;

/// The estimates of one run along a ray, split by what the light did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RayEstimate {
    /// The directly lit target through the water (Beer–Lambert).
    pub target_direct: Estimate,
    /// Light that met the target after or before scattering.
    pub target_scattered: Estimate,
    /// Single scattering in the water, no surface.
    pub path_single: Estimate,
    /// The rest of the path luminance.
    pub path_multiple: Estimate,
    /// All that met the target.
    pub target: Estimate,
    /// All path luminance.
    pub path: Estimate,
    /// Everything.
    pub total: Estimate,
    /// Path samples.
    pub samples: u64,
    /// Path vertices visited.
    pub vertices: u64,
    /// The largest single path's share of the total (see [`Sums::largest_share`]).
    pub largest_share: f64,
}

impl RayEstimate {
    /// The estimates of `sums`.
    pub fn from_sums(sums: &Sums) -> Self {
        RayEstimate {
            target_direct: sums.estimate(0),
            target_scattered: sums.estimate(1),
            path_single: sums.estimate(2),
            path_multiple: sums.estimate(3),
            target: sums.estimate(4),
            path: sums.estimate(5),
            total: sums.estimate(6),
            samples: sums.n,
            vertices: sums.vertices,
            largest_share: sums.largest_share(6),
        }
    }
}

impl RayEstimate {
    /// This run and an independent `other` along the same ray taken together, as one run of
    /// both runs' paths ([`Estimate::merged`]): how a run is extended, in a fresh stream, until
    /// its error is small enough.
    pub fn merged(&self, other: &RayEstimate) -> RayEstimate {
        let (n, m) = (self.samples, other.samples);
        let merge = |a: Estimate, b: Estimate| a.merged(n, b, m);
        let total = merge(self.total, other.total);
        // The largest path of either run against the sum of both.
        let largest = (self.largest_share * self.total.mean.abs() * n as f64)
            .max(other.largest_share * other.total.mean.abs() * m as f64);
        let sum = total.mean.abs() * (n + m) as f64;
        RayEstimate {
            target_direct: merge(self.target_direct, other.target_direct),
            target_scattered: merge(self.target_scattered, other.target_scattered),
            path_single: merge(self.path_single, other.path_single),
            path_multiple: merge(self.path_multiple, other.path_multiple),
            target: merge(self.target, other.target),
            path: merge(self.path, other.path),
            total,
            samples: n + m,
            vertices: self.vertices + other.vertices,
            largest_share: if sum == 0.0 { 0.0 } else { largest / sum },
        }
    }
}

/// Estimates the radiance arriving at the camera from `direction` with `samples` paths in
/// stream `stream` of `seed`; `report` sees the sums after each round.
pub fn estimate_ray(
    tracer: &Tracer,
    direction: UnitVec3,
    samples: u64,
    seed: u64,
    stream: u64,
    report: impl FnMut(&Sums),
) -> RayEstimate {
    let sums =
        run_samples(samples, seed, stream, |rng, _| tracer.radiance(Vec3::ZERO, direction, rng), report);
    RayEstimate::from_sums(&sums)
}

/// A line of sight with and without the target: the Monte Carlo side of Eq. 7.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LineOfSightEstimate {
    /// With the board.
    pub with_target: RayEstimate,
    /// Without it.
    pub background: RayEstimate,
    /// What the board blocks of the background, from the background's own paths (`None`
    /// where its run did not note it: the combined estimator, a run made without).
    pub blocked: Option<Blocked>,
}

impl LineOfSightEstimate {
    /// Runs both: with the board in `scene` and without it (the same scene less the board);
    /// `report(done, total, running relative error of the run's total)` after each round.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        scene: &McScene,
        settings: TraceSettings,
        estimator: Estimator,
        direction: UnitVec3,
        samples: u64,
        seed: u64,
        stream: u64,
        mut report: impl FnMut(u64, u64, f64),
    ) -> Self {
        let run = Self::run_until(scene, settings, estimator, direction, samples, seed, stream, |d, t, e| {
            report(d, t, e);
            ControlFlow::Continue(())
        });
        never_cancelled(run)
    }

    /// [`LineOfSightEstimate::run`] that `report` may stop after any round by returning
    /// [`ControlFlow::Break`]: then [`Cancelled`] and no estimate (the Python module's Ctrl-C).
    #[allow(clippy::too_many_arguments)]
    pub fn run_until(
        scene: &McScene,
        settings: TraceSettings,
        estimator: Estimator,
        direction: UnitVec3,
        samples: u64,
        seed: u64,
        stream: u64,
        mut report: impl FnMut(u64, u64, f64) -> ControlFlow<()>,
    ) -> Result<Self, Cancelled> {
        let with_target = estimator.estimate_until(
            scene,
            settings,
            direction,
            samples,
            seed,
            stream,
            |done, total, s| report(done, 2 * total, RayEstimate::from_sums(s).total.relative_error()),
        )?;
        let open = scene.without_board();
        let background_report = |done, total, s: &Sums| {
            report(total + done, 2 * total, RayEstimate::from_sums(s).total.relative_error())
        };
        let background = BackgroundRun::run_until(
            &open,
            settings,
            estimator,
            direction,
            &ghosts_of(std::slice::from_ref(scene)),
            samples,
            seed,
            stream ^ BACKGROUND_STREAM,
            background_report,
        )?;
        Ok(LineOfSightEstimate {
            with_target,
            background: background.estimate,
            blocked: background.blocked(0),
        })
    }

    /// `L_T` [cd/m²]: the light that met the target.
    pub fn target_luminance(&self) -> Estimate {
        self.with_target.target
    }

    /// `L(0, r0)` [cd/m²]: path luminance in front of the target (`L_b − D` where the
    /// background's run noted the blocked light `D`, else the target's run's).
    pub fn path_luminance(&self) -> Estimate {
        match self.blocked {
            Some(b) => b.path_luminance(self.background.total),
            None => self.with_target.path,
        }
    }

    /// The apparent luminance of the target `L_T + L(0, r0)` [cd/m²].
    pub fn apparent_luminance(&self) -> Estimate {
        match self.blocked {
            Some(_) => {
                let (t, p) = (self.target_luminance(), self.path_luminance());
                Estimate { mean: t.mean + p.mean, stderr: t.stderr.hypot(p.stderr) }
            }
            None => self.with_target.total,
        }
    }

    /// The background `L(0, r2)` [cd/m²] (with a backdrop's or wall's own light).
    pub fn background_luminance(&self) -> Estimate {
        self.background.total
    }

    /// The apparent contrast `C` with its first-order standard error; `None` without any
    /// background light.
    pub fn contrast(&self) -> Option<Estimate> {
        if let Some(blocked) = self.blocked {
            return blocked.contrast(self.target_luminance(), self.background_luminance());
        }
        let a = self.apparent_luminance();
        let b = self.background_luminance();
        if b.mean <= 0.0 {
            return None;
        }
        let ratio = a.mean / b.mean;
        let var = (a.stderr * a.stderr + ratio * ratio * b.stderr * b.stderr) / (b.mean * b.mean);
        Some(Estimate { mean: ratio - 1.0, stderr: var.sqrt() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracer::Tally;

    #[test]
    fn merged_estimates_are_the_estimate_of_the_merged_sums() {
        let tally = |k: u32| Tally {
            target_direct: f64::from(k % 3),
            target_scattered: 0.5 * f64::from(k % 5),
            path_single: f64::from(k * k % 7),
            path_multiple: 0.1 * f64::from(k),
            vertices: u64::from(k),
        };
        let (mut a, mut b) = (Sums::default(), Sums::default());
        (0..40).for_each(|k| a.add(&tally(k)));
        (40..100).for_each(|k| b.add(&tally(k)));
        let merged = RayEstimate::from_sums(&a).merged(&RayEstimate::from_sums(&b));
        let mut both = a;
        both.merge(&b);
        let whole = RayEstimate::from_sums(&both);
        assert_eq!((merged.samples, merged.vertices), (whole.samples, whole.vertices));
        for (x, y) in [(merged.total, whole.total), (merged.target, whole.target), (merged.path, whole.path)]
        {
            assert!((x.mean - y.mean).abs() < 1e-12 * y.mean.abs() && (x.stderr - y.stderr).abs() < 1e-12);
        }
        assert!((merged.largest_share - whole.largest_share).abs() < 1e-12);
    }
}
