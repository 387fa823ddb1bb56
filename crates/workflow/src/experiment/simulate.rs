//! The experiment's simulation (`uwllf experiment simulate`; docs/model.md §9 "Simulating it"): a plan (the
//! paper's Table 3, or a plan file) rendered into a resumable run directory — images, masks and
//! manifest.csv — by the renderer on the analytic model, or by photon transport
//! ([`super::transport::McTransport`], docs/model.md §9 "By photon transport"), or by
//! transport's target and background regions only ([`super::transport::regions_only`],
//! "Regions only"). [`simulate`] returns what it did; the fronts format it.

use std::path::PathBuf;
use std::time::Instant;

use uwllf_montecarlo::TraceSettings;
use uwllf_montecarlo::region::RegionEffort;
use uwllf_render::RenderSettings;
use uwllf_render::experiment::{Experiment, Plan, RunSummary};
use uwllf_scenario::Loaded;

use super::transport::{McTransport, RegionsRun, regions_only};
use crate::error::Result;
use crate::imaging::ImagingRequest;
use crate::lock::RunLock;
use crate::observer::{Advance, Observer};
use crate::resume::Resume;

/// The command's name, in the run directory's marker and options.
pub const COMMAND: &str = "experiment simulate";

/// What makes each image's scene luminance.
#[derive(Debug, Clone, Copy)]
pub enum Luminance {
    /// The renderer on the analytic model.
    Model,
    /// Photon transport through every pixel, `paths` a pixel
    /// ([`super::transport::DEFAULT_PATHS_PER_PIXEL`] without).
    MonteCarlo {
        /// The transport's settings.
        trace: TraceSettings,
        /// Paths a pixel.
        paths: Option<u64>,
    },
    /// No images: photon transport through the target's and the background ring's pixels.
    Regions {
        /// The transport's settings.
        trace: TraceSettings,
        /// Paths a region, or a target error.
        effort: RegionEffort,
    },
}

/// What to simulate, and where.
pub struct SimulateRequest {
    /// The plan ([`super::plan`]).
    pub plan: Plan,
    /// The rig, the renderer's and the sensor's settings.
    pub experiment: Experiment,
    /// The seed of the sensor's noise and of the transport's streams.
    pub seed: u64,
    /// What makes the luminance.
    pub luminance: Luminance,
    /// The options that shape the images, as the front names them (its flags): with the
    /// engine's, which [`simulate`] adds, the run's option record; a resume with any of them
    /// changed would mix two experiments.
    pub shaping: Vec<(&'static str, String)>,
    /// The run directory (images/, masks/, manifest.csv); a rerun resumes.
    pub output_dir: PathBuf,
    /// Replace a directory that is not an earlier run's, or one with other options.
    pub force: bool,
}

/// The options that shape a simulation's images, as [`SimulateRequest`]'s `shaping` records them:
/// the scenario (by fingerprint), the plan, the seed, the imaging options, the image format and
/// the surfaces, each named as the command line names it.
pub fn shaping(
    loaded: &Loaded,
    plan: &Plan,
    seed: u64,
    imaging: &ImagingRequest,
    settings: &RenderSettings,
    tiff: bool,
) -> Vec<(&'static str, String)> {
    let mut record = vec![
        ("scenario", super::scenario_record(loaded)),
        ("--plan", super::plan_record(plan)),
        ("--seed", seed.to_string()),
    ];
    record.extend(imaging.record(settings));
    record.push(("--tiff", tiff.to_string()));
    record.extend(imaging.geometry.options());
    record
}

/// What a simulation made.
#[derive(Debug)]
pub enum Made {
    /// Images (the renderer's or the transport's).
    Images(RunSummary),
    /// Regions only.
    Regions(RegionsRun),
}

/// What a simulation did.
#[derive(Debug)]
pub struct Simulation {
    /// The plan run.
    pub plan: Plan,
    /// What it made.
    pub made: Made,
    /// Paths a pixel of the transport's images (`None` without).
    pub paths_per_pixel: Option<u64>,
    /// Its wall time [s].
    pub seconds: f64,
    /// The run directory, held until the caller is done with it.
    pub lock: RunLock,
}

impl Simulation {
    /// Every image (or region) succeeded.
    pub fn ok(&self) -> bool {
        match &self.made {
            Made::Images(s) => s.failed.is_empty(),
            Made::Regions(r) => r.failed.is_empty(),
        }
    }
}

/// Runs the simulation `request` asks for, telling `observer` its progress (stage `images`,
/// or `regions`). An image that fails is recorded ([`RunSummary::failed`], errors.csv) and the
/// run goes on.
pub fn simulate(request: SimulateRequest, observer: &dyn Observer) -> Result<Simulation> {
    let SimulateRequest { plan, experiment, seed, luminance, mut shaping, output_dir, force } = request;
    let (w, h) = (experiment.settings.width, experiment.settings.height);
    let stage =
        observer.stage(if matches!(luminance, Luminance::Regions { .. }) { "regions" } else { "images" });
    let transport = match luminance {
        Luminance::MonteCarlo { trace, paths } => Some(McTransport::new(trace, paths, seed, w, h, &*stage)?),
        _ => None,
    };
    let lock = crate::staging::claim_in_place(&output_dir, COMMAND, force)?;
    match luminance {
        Luminance::Model => {}
        Luminance::MonteCarlo { trace, .. } | Luminance::Regions { trace, .. } => {
            shaping.push(("--engine", super::Engine::MonteCarlo.name().into()));
            shaping.push(("--max-scatter", trace.max_scatter.to_string()));
            shaping.push(("--regions-only", matches!(luminance, Luminance::Regions { .. }).to_string()));
            match (&transport, luminance) {
                (Some(t), _) => shaping.push(("--paths", t.paths_per_pixel.to_string())),
                (None, Luminance::Regions { effort, .. }) => {
                    shaping.extend(crate::regions::effort_options(&effort, "--paths"))
                }
                _ => {}
            }
        }
    }
    let resume = crate::resume::check_and_record(&output_dir, COMMAND, &shaping, force)?;
    if resume == Resume::StartOver {
        uwllf_render::experiment::clear_outputs(&output_dir)?;
    }
    let start = Instant::now();
    let made = match luminance {
        Luminance::Regions { trace, effort } => Made::Regions(regions_only(
            &experiment,
            &plan,
            seed,
            trace,
            effort,
            &output_dir,
            resume == Resume::Same,
            &*stage,
        )?),
        _ => Made::Images(experiment.run_with(
            &plan,
            seed,
            &output_dir,
            &Advance(&*stage),
            transport.as_ref().map(|t| t as &dyn uwllf_render::experiment::Transport),
        )?),
    };
    let paths_per_pixel = transport.as_ref().map(|t| t.paths_per_pixel);
    drop(stage);
    Ok(Simulation { plan, made, paths_per_pixel, seconds: start.elapsed().as_secs_f64(), lock })
}
