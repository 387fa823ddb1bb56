//! The command line (clap derive): every value states its unit and default.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use uwllf_workflow::geometry::{BoardPattern, GeometryOptions};
use uwllf_workflow::imaging::{ExposureMode, ImagingRequest};
use uwllf_workflow::transport::{EstimatorKind, TransportOptions};

use crate::output::Format;
use crate::scenario::file::Uncertain;

/// Design and check underwater camera-and-lighting rigs with the layered light field model
/// (Sun et al., IEEE Access 2018). Without a SCENARIO file, commands use the embedded default:
/// the paper's design case (Table 2, Eq. 8-9).
#[derive(Debug, Parser)]
#[command(name = "uwllf", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
    /// No progress bars (any command, before or after its name).
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// Say more on stderr: the command as run and the time it took (any command).
    #[arg(short, long, global = true, conflicts_with = "quiet")]
    pub verbose: bool,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Received illuminance, luminances and apparent contrast of the target at one range or
    /// point, or along a range of ranges (paper Eq. 1-7).
    Model(ModelArgs),
    /// Detection distance, what limits it, and the depth of field (docs/model.md §7).
    Detect(DetectArgs),
    /// The design method (docs/model.md §8): sweep divergence and intensity, choose the point, split it
    /// over lens light sources in arrays (Eq. 8-10); writes a report directory.
    Design(DesignArgs),
    /// E_Tsum and C over a grid of the x-z plane (Eq. 1-2 as a field, Figure 1); writes CSV
    /// and heat maps.
    Field(FieldArgs),
    /// Render what the camera sees: a 16-bit image, its label mask and the scene luminance
    /// (single-scattering renderer on the model, sensor model with noise).
    Render(RenderArgs),
    /// Monte Carlo photon transport in the same scene, the independent check on the model:
    /// the optical axis (`--axis`) or one pixel's line of sight (`--pixel`) with the
    /// quantities of Eq. 7 split by scattering order, or the whole luminance image.
    Montecarlo(MonteCarloArgs),
    /// The analytic model beside Monte Carlo transport along the range, for both spread
    /// options: where the approximations hold and where they fail; writes a report directory.
    Validate(ValidateArgs),
    /// The pool experiment (paper Section III, Table 3).
    #[command(subcommand)]
    Experiment(ExperimentCommand),
    /// Field of view from an image of a black-white striped board at a known distance
    /// (triangulation, docs/model.md §7).
    Fov(FovArgs),
    /// Show or check scenario files.
    #[command(subcommand)]
    Scenario(ScenarioCommand),
    /// Print a shell completion script to stdout, e.g. `uwllf completions bash >
    /// ~/.local/share/bash-completion/completions/uwllf`.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff) to stdout: `uwllf manpage > uwllf.1`, then `man ./uwllf.1`.
    Manpage,
}

/// Options every model command shares.
#[derive(Debug, Args)]
pub struct Common {
    /// Scenario file (TOML, schema_version = 1); the embedded default without one.
    pub scenario: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Where Duntley's spread light goes (docs/model.md §4); overrides the scenario's `model.spread`.
    #[arg(long, value_enum)]
    pub spread: Option<SpreadArg>,
    /// The scattering model (docs/multiple-scattering.md): `duntley` (the paper's) or
    /// `multiple` (the project's, checked by Monte Carlo); overrides `model.scattering`.
    #[arg(long, value_enum)]
    pub scattering: Option<ScatteringArg>,
    /// Write the result to this file (atomically) instead of stdout; an existing file only
    /// when uwllf wrote it (see --force).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub force: ForceArg,
}

/// `--force`, shared by every command that writes an output path.
#[derive(Debug, Clone, Copy, Args)]
pub struct ForceArg {
    /// Replace an existing output that uwllf did not write. Without it, `-o DIR` onto a
    /// directory that is neither empty nor an earlier run of the same command (its
    /// `.uwllf-run` marker) is refused, and so is `-o FILE` onto a file that is not uwllf's
    /// JSON (a top-level `uwllf_version`) or CSV (a `uwllf_version` column); exit 2.
    #[arg(long)]
    pub force: bool,
}

/// `--scattering`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScatteringArg {
    /// The paper's model: Duntley's beam-spread fits (docs/model.md §4–6).
    Duntley,
    /// The project's multiple-scattering model (docs/multiple-scattering.md).
    Multiple,
}

impl ScatteringArg {
    /// The model's enum.
    pub fn model(self) -> uwllf_model::Scattering {
        match self {
            ScatteringArg::Duntley => uwllf_model::Scattering::Duntley,
            ScatteringArg::Multiple => uwllf_model::Scattering::Multiple,
        }
    }
}

/// `--spread`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SpreadArg {
    /// In front of the source (the default of docs/model.md §4).
    Hemisphere,
    /// Inside the beam cone only.
    Cone,
}

/// `uwllf model`.
#[derive(Debug, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    pub common: Common,
    /// Target range on the camera axis \[m\]; default the scenario's target range.
    #[arg(long, value_name = "M", group = "place", value_parser = parse_positive_m, allow_negative_numbers = true)]
    pub range_m: Option<f64>,
    /// Target range on the camera axis [AL of c_ref].
    #[arg(long, value_name = "AL", group = "place", value_parser = parse_positive_al, allow_negative_numbers = true)]
    pub range_al: Option<f64>,
    /// A target patch facing the camera at this point \[m\], e.g. `0.3,0,4` (paper Eq. 2).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, group = "place", allow_hyphen_values = true)]
    pub point: Option<[f64; 3]>,
    /// Start of a curve over range \[m\] (with --to-m and --step-m).
    #[arg(
        long,
        value_name = "M",
        group = "place",
        requires_all = ["to_m", "step_m"],
        value_parser = parse_positive_m,
        allow_negative_numbers = true
    )]
    pub from_m: Option<f64>,
    /// End of the curve \[m\], included.
    #[arg(long, value_name = "M", requires = "from_m", value_parser = parse_positive_m, allow_negative_numbers = true)]
    pub to_m: Option<f64>,
    /// Step of the curve \[m\].
    #[arg(long, value_name = "M", requires = "from_m", value_parser = parse_positive_m, allow_negative_numbers = true)]
    pub step_m: Option<f64>,
    /// The pool, for the model's walls.
    #[command(flatten)]
    pub pool: PoolArgs,
}

/// `uwllf detect`.
#[derive(Debug, Args)]
pub struct DetectArgs {
    #[command(flatten)]
    pub common: Common,
    /// The pool, for the model's walls.
    #[command(flatten)]
    pub pool: PoolArgs,
}

/// The pool: alone on `model` and `detect`, in [`GeometryArgs`] wherever there is a board too.
#[derive(Debug, Clone, Args)]
pub struct PoolArgs {
    /// Put the camera in the paper's pool (8 m × 3.6 m × 2 m): walls and floor as Lambertian
    /// planes for the Monte Carlo and the renderer, and under `--scattering multiple` for the
    /// model (`model`, `detect`, `validate`, `experiment curves`): they send part of the
    /// lamps' light back into the water (docs/multiple-scattering.md §5).
    #[arg(long)]
    pub pool: bool,
    /// Reflectance of the pool's walls and floor.
    #[arg(long, value_name = "R", default_value_t = 0.3)]
    pub pool_reflectance: f64,
    /// Distance of the camera from the pool's near wall [m].
    #[arg(long, value_name = "M", default_value_t = 0.5)]
    pub camera_from_wall_m: f64,
}

impl PoolArgs {
    /// The pool asked for, checked as the Monte Carlo's (exit 2 on a bad value).
    pub fn pool(&self, scene: &uwllf_optics::Scene) -> anyhow::Result<Option<uwllf_optics::Pool>> {
        let geometry = GeometryOptions {
            pool: self.pool,
            pool_reflectance: self.pool_reflectance,
            camera_from_wall_m: self.camera_from_wall_m,
            ..GeometryOptions::default()
        };
        Ok(geometry.surfaces(scene)?.1)
    }
}

/// `--policy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PolicyArg {
    /// Least luminous flux I·Ω(φ) (least lamp power).
    MinFlux,
    /// Least intensity.
    MinIntensity,
    /// Largest detection distance within --budget-cd.
    MaxRange,
}

/// `uwllf design`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct DesignArgs {
    /// Scenario file; the embedded default (the paper's design case) without one.
    pub scenario: Option<PathBuf>,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Where Duntley's spread light goes (docs/model.md §4); overrides `model.spread`.
    #[arg(long, value_enum)]
    pub spread: Option<SpreadArg>,
    /// The scattering model (docs/multiple-scattering.md): `duntley` (the paper's) or
    /// `multiple` (the project's, checked by Monte Carlo); overrides `model.scattering`.
    #[arg(long, value_enum)]
    pub scattering: Option<ScatteringArg>,
    /// The report directory (written whole, then renamed into place).
    #[arg(short, long, value_name = "DIR", default_value = "uwllf-out/design")]
    pub output_dir: PathBuf,
    #[command(flatten)]
    pub force: ForceArg,
    /// Verify this divergence [rad] instead of sweeping (with --intensity-cd).
    #[arg(long, value_name = "RAD", requires = "intensity_cd")]
    pub phi_rad: Option<f64>,
    /// Verify this intensity [cd] (with --phi-rad).
    #[arg(long, value_name = "CD", requires = "phi_rad")]
    pub intensity_cd: Option<f64>,
    /// Selection policy; default the scenario's `design.policy` (min-flux).
    #[arg(long, value_enum)]
    pub policy: Option<PolicyArg>,
    /// Intensity budget of max-range [cd]; default the sweep's largest intensity.
    #[arg(long, value_name = "CD")]
    pub budget_cd: Option<f64>,
    /// Sweep: least divergence [rad] (default 0.02).
    #[arg(long, value_name = "RAD")]
    pub phi_min_rad: Option<f64>,
    /// Sweep: largest divergence [rad] (default 0.6).
    #[arg(long, value_name = "RAD")]
    pub phi_max_rad: Option<f64>,
    /// Sweep: number of divergences (default 256).
    #[arg(long, value_name = "N")]
    pub phi_steps: Option<usize>,
    /// Sweep: least intensity [cd] (default 1e3).
    #[arg(long, value_name = "CD")]
    pub intensity_min_cd: Option<f64>,
    /// Sweep: largest intensity [cd] (default 1e6).
    #[arg(long, value_name = "CD")]
    pub intensity_max_cd: Option<f64>,
    /// Sweep: number of intensities, log spaced (default 256).
    #[arg(long, value_name = "N")]
    pub intensity_steps: Option<usize>,
    /// Least beam width at the design point [m]; default the target's diagonal; 0 for none.
    #[arg(long, value_name = "M")]
    pub coverage_width_m: Option<f64>,
    /// The design must meet X times the energy threshold E_th at the design range (a factor,
    /// in (0, 1e6]); default the scenario's `design.energy_margin` (1: none).
    #[arg(long, value_name = "X")]
    pub energy_margin: Option<f64>,
    /// The design must meet Y times the contrast threshold C_th at the design range (a
    /// factor, in (0, 1e6]); default the scenario's `design.contrast_margin` (1: none).
    #[arg(long, value_name = "Y")]
    pub contrast_margin: Option<f64>,
    /// Lens light source unit: intensity [cd] (with --unit-divergence-rad).
    #[arg(long, value_name = "CD")]
    pub unit_intensity_cd: Option<f64>,
    /// Unit divergence [rad].
    #[arg(long, value_name = "RAD")]
    pub unit_divergence_rad: Option<f64>,
    /// Unit given by its lamp's luminous flux [lm] (with --lens-efficiency).
    #[arg(long, value_name = "LM", requires = "lens_efficiency")]
    pub lamp_flux_lm: Option<f64>,
    /// Lens efficiency of the unit, in (0, 1].
    #[arg(long, value_name = "ETA", requires = "lamp_flux_lm")]
    pub lens_efficiency: Option<f64>,
    /// Units per array.
    #[arg(long, value_name = "N")]
    pub units_per_array: Option<u32>,
    /// Leave the field maps out of the report (faster): the rig's layered field (the designed
    /// source in its rig, cf. paper Fig. 1) and the designed source's E_Tsum and |C| maps.
    #[arg(long)]
    pub no_field: bool,
    /// The water's beam attenuation c [1/m]: a value, or a range `MIN,MAX` the design must
    /// hold over; replaces the scenario's `c_per_m` or `visibility_m` and drops its `k_per_m`
    /// (then k = c / 2.7 in each sampled water). Checked as `[water] c_per_m` is.
    #[arg(long, value_name = "C|MIN,MAX", value_parser = parse_uncertain, allow_hyphen_values = true)]
    pub c_per_m: Option<Uncertain>,
    /// The water's single-scattering albedo b / c: a value, or a range `MIN,MAX`; replaces
    /// `[water] albedo` and is checked as it is.
    #[arg(long, value_name = "A|MIN,MAX", value_parser = parse_uncertain, allow_hyphen_values = true)]
    pub albedo: Option<Uncertain>,
    /// The water's phase function: one Petzold water (`clear`, `coastal`, `turbid-harbor`,
    /// `average-particle`) or a comma-separated list the design must hold for; replaces
    /// `[water] phase`.
    #[arg(long, value_name = "NAME[,NAME...]", value_delimiter = ',')]
    pub phase: Option<Vec<String>>,
    /// Values of each water quantity given as a range that the design samples (2 to 9);
    /// replaces `[design] water_points` (default 2: the ends).
    #[arg(long, value_name = "N")]
    pub water_points: Option<usize>,
    /// Check the chosen point and the light source Eq. 10 builds by Monte Carlo: E_Rsum, L_T,
    /// the background and C at the design range with standard errors beside the model's, and
    /// the detection distance with its interval (summary.json `verify`, the report's first
    /// section). Off by default: about a minute on two cores (README, BENCHMARKS.md).
    #[arg(long)]
    pub verify: bool,
    /// With --verify: paths [paths] of the run at the design range and of the background run
    /// (at least 2, at most 1e8); the four ranges that bracket the detection distance take a
    /// quarter each. Default 1e6.
    #[arg(long, value_name = "PATHS", requires = "verify")]
    pub samples: Option<u64>,
    /// With --verify: take the design range's run and the background's on from --samples, in
    /// rounds, until their relative standard errors [fraction] are at most this (the target's
    /// luminance, the background), or a run reaches --max-samples; the bracketing ranges keep
    /// their counts. 0.05 for 5 % at the design range (BENCHMARKS.md: about a minute on two cores).
    #[arg(long, value_name = "FRACTION", requires = "verify")]
    pub target_error: Option<f64>,
    /// With --target-error: the most paths [paths] a run may take (default 8 × --samples).
    #[arg(long, value_name = "PATHS", requires = "target_error")]
    pub max_samples: Option<u64>,
    /// Transport options of --verify.
    #[command(flatten, next_help_heading = "Monte Carlo check (with --verify)")]
    pub transport: TransportArgs,
}

/// `uwllf field`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct FieldArgs {
    /// Scenario file; the embedded default without one.
    pub scenario: Option<PathBuf>,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Where Duntley's spread light goes (docs/model.md §4); overrides `model.spread`.
    #[arg(long, value_enum)]
    pub spread: Option<SpreadArg>,
    /// The scattering model (docs/multiple-scattering.md): `duntley` (the paper's) or
    /// `multiple` (the project's, checked by Monte Carlo); overrides `model.scattering`.
    #[arg(long, value_enum)]
    pub scattering: Option<ScatteringArg>,
    /// The output directory (written whole, then renamed into place).
    #[arg(short, long, value_name = "DIR", default_value = "uwllf-out/field")]
    pub output_dir: PathBuf,
    #[command(flatten)]
    pub force: ForceArg,
    /// Span across the axis [m], `FROM,TO`.
    #[arg(long, value_name = "FROM,TO", value_parser = parse_pair, default_value = "-2.5,2.5", allow_hyphen_values = true)]
    pub x_m: (f64, f64),
    /// Span along the axis [m], `FROM,TO`; default 0.1 m to the detection scan's end.
    #[arg(long, value_name = "FROM,TO", value_parser = parse_pair)]
    pub z_m: Option<(f64, f64)>,
    /// Height of the plane [m] (the polar method needs 0).
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.0,
        allow_hyphen_values = true,
        conflicts_with = "y_planes"
    )]
    pub y_m: f64,
    /// A 3-D grid: planes at `N` heights from `FROM` to `TO` [m] (`-1,1,5`); the CSV holds them
    /// all, the maps show the plane nearest y = 0. Planes off y = 0 are computed exactly.
    #[arg(long, value_name = "FROM,TO,N", value_parser = parse_planes, allow_hyphen_values = true)]
    pub y_planes: Option<Planes>,
    /// Grid size, `COLUMNSxROWS`.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "512x512")]
    pub resolution: (usize, usize),
    /// Evaluate every point on its own line of sight instead of sharing rays, and every
    /// point's target light (slower; implies `--every-point`).
    #[arg(long)]
    pub exact: bool,
    /// Evaluate the target's light at every point instead of interpolating it between
    /// evaluated points where it does not bend (slower; docs/model.md §6).
    #[arg(long)]
    pub every_point: bool,
}

/// Options of the renderer and the sensor, shared by `render` and `experiment simulate`.
#[derive(Debug, Args)]
pub struct ImagingArgs {
    /// Image size, `WIDTHxHEIGHT` [px]; default the camera's.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub resolution: Option<(usize, usize)>,
    /// Samples per pixel along each side (n × n jittered-grid anti-aliasing).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub samples: u32,
    /// One path integral per sample instead of the interpolated grid (slower, exact).
    #[arg(long)]
    pub exact: bool,
    /// Sensor noise (shot and read noise from the seed), or the exact linear image.
    #[arg(long, value_enum, default_value_t = NoiseArg::On)]
    pub noise: NoiseArg,
    /// Seed of the sensor noise.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    /// Bits per sample of the image (8 or 16).
    #[arg(long, value_name = "BITS", default_value_t = 16)]
    pub bits: u8,
    /// Exposure: `auto` (99.9th percentile at 80 % of full well) or `fixed` (the camera's).
    #[arg(long, value_enum, default_value_t = ExposureArg::Auto)]
    pub exposure: ExposureArg,
    /// Apply the cos⁴ fall-off of the image-plane illuminance.
    #[arg(long)]
    pub cos4: bool,
    /// Sensor gain [DN per electron]; default: the full well maps to the largest DN.
    #[arg(long, value_name = "DN_PER_E")]
    pub gain: Option<f64>,
    /// Forward-scatter blur of the surface term: the damping B [rad/m] of the small-angle
    /// point-spread function (Jaffe–McGlamery; e.g. 0.01). Off by default.
    #[arg(long, value_name = "RAD_PER_M")]
    pub forward_scatter: Option<f64>,
    /// The board and the pool.
    #[command(flatten)]
    pub geometry: GeometryArgs,
    /// Width of the mask's background ring around the target [px].
    #[arg(long, value_name = "PX", default_value_t = 12)]
    pub ring_px: u32,
}

impl From<&ImagingArgs> for ImagingRequest {
    fn from(a: &ImagingArgs) -> Self {
        ImagingRequest {
            resolution: a.resolution,
            samples: a.samples,
            ring_px: a.ring_px,
            exact: a.exact,
            forward_scatter: a.forward_scatter,
            noise: a.noise == NoiseArg::On,
            bits: a.bits,
            cos4: a.cos4,
            gain: a.gain,
            exposure: match a.exposure {
                ExposureArg::Auto => ExposureMode::Auto,
                ExposureArg::Fixed => ExposureMode::Fixed,
            },
            geometry: GeometryOptions::from(&a.geometry),
        }
    }
}

/// The surfaces of the scene (the renderer's and the Monte Carlo engine's): the target board
/// and the pool.
#[derive(Debug, Clone, Args)]
pub struct GeometryArgs {
    /// Print on the board: plain, or the black-white strips of the paper's Figure 9.
    #[arg(long, value_enum, default_value_t = PatternArg::Plain)]
    pub pattern: PatternArg,
    /// Width of a strip [m].
    #[arg(long, value_name = "M", default_value_t = 0.1)]
    pub band_m: f64,
    /// Board width for the strip board [m]; default the scenario's target.
    #[arg(long, value_name = "M")]
    pub board_width_m: Option<f64>,
    /// Board height for the strip board [m]; default the scenario's target.
    #[arg(long, value_name = "M")]
    pub board_height_m: Option<f64>,
    /// Tilt of the board about the vertical [deg].
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_hyphen_values = true)]
    pub tilt_deg: f64,
    /// The pool.
    #[command(flatten)]
    pub pool: PoolArgs,
}

impl GeometryArgs {
    /// The flags as a run's option record (`.uwllf-run`, resume checks).
    pub fn options(&self) -> [(&'static str, String); 8] {
        GeometryOptions::from(self).options()
    }
}

impl From<&GeometryArgs> for GeometryOptions {
    fn from(g: &GeometryArgs) -> Self {
        GeometryOptions {
            pattern: match g.pattern {
                PatternArg::Plain => BoardPattern::Plain,
                PatternArg::Strips => BoardPattern::Strips,
            },
            band_m: g.band_m,
            board_width_m: g.board_width_m,
            board_height_m: g.board_height_m,
            tilt_deg: g.tilt_deg,
            pool: g.pool.pool,
            pool_reflectance: g.pool.pool_reflectance,
            camera_from_wall_m: g.pool.camera_from_wall_m,
        }
    }
}

/// Options of the Monte Carlo transport shared by `montecarlo` and `validate`.
#[derive(Debug, Args)]
pub struct TransportArgs {
    /// Most scattering events on a path (water and surfaces); 1: exact single scattering.
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub max_scatter: u32,
    /// Seed of the random streams (keyed by seed, pixel and sample).
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub seed: u64,
    /// Switch off equiangular distance sampling towards the lamps.
    #[arg(long)]
    pub no_equiangular: bool,
    /// Switch off free-flight distance sampling in the in-water estimate.
    #[arg(long)]
    pub no_free_flight: bool,
    /// Switch off lamp-directed scattering directions (and with them the glow-directed ones).
    #[arg(long)]
    pub no_lamp_directed: bool,
    /// Switch off phase-weighted equiangular distances (the lamp's forward glow on a stretch).
    #[arg(long)]
    pub no_phase_equiangular: bool,
    /// Switch off glow-directed scattering directions (drawn ∝ the glow about a lamp).
    #[arg(long)]
    pub no_glow_directed: bool,
    /// Switch off splitting at the board: a camera's ray that ends on the target board then
    /// goes on from the board only when its free flight reaches it (e^{−c R} of the paths),
    /// not from both the board and the water.
    #[arg(long)]
    pub no_board_splitting: bool,
    /// Switch off splitting in the glow: a path whose light has grown 1e4 times over the first
    /// it gathered (following a beam back to its lamp) then goes on as one path, not as several
    /// of a part of its weight each (BENCHMARKS.md, "Splitting in the glow").
    #[arg(long)]
    pub no_glow_splitting: bool,
    /// On a line of sight: backward path tracing (the default; the image is always traced
    /// backward) or combined (light tracing for the lamps' forward glow, backward tracing for
    /// the rest), the cross-check.
    #[arg(long, value_enum, default_value_t = EstimatorArg::Backward)]
    pub estimator: EstimatorArg,
    /// The combined estimator's split: light tracing takes the paths whose first scattering
    /// after a lamp turns the light by less than this [rad].
    #[arg(long, value_name = "RAD", default_value_t = 0.3)]
    pub glow_angle_rad: f64,
    /// The combined estimator's exception: paths whose last turn, on the camera's ray, is
    /// less than this stay with backward tracing [rad] (0: none).
    #[arg(long, value_name = "RAD", default_value_t = 0.3)]
    pub camera_angle_rad: f64,
}

impl From<&TransportArgs> for TransportOptions {
    fn from(t: &TransportArgs) -> Self {
        TransportOptions {
            max_scatter: t.max_scatter,
            seed: t.seed,
            no_equiangular: t.no_equiangular,
            no_free_flight: t.no_free_flight,
            no_lamp_directed: t.no_lamp_directed,
            no_phase_equiangular: t.no_phase_equiangular,
            no_glow_directed: t.no_glow_directed,
            no_board_splitting: t.no_board_splitting,
            no_glow_splitting: t.no_glow_splitting,
            estimator: match t.estimator {
                EstimatorArg::Backward => EstimatorKind::Backward,
                EstimatorArg::Combined => EstimatorKind::Combined,
            },
            glow_angle_rad: t.glow_angle_rad,
            camera_angle_rad: t.camera_angle_rad,
        }
    }
}

/// `--estimator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EstimatorArg {
    /// Backward path tracing from the camera.
    Backward,
    /// Light tracing for the forward glow of the lamps, backward tracing for the rest.
    Combined,
}

/// `uwllf montecarlo`.
#[derive(Debug, Args)]
pub struct MonteCarloArgs {
    /// Scenario file; the embedded default without one.
    pub scenario: Option<PathBuf>,
    /// The optical axis only: target, path and background luminance and the contrast.
    #[arg(long, conflicts_with = "pixel")]
    pub axis: bool,
    /// One pixel's line of sight, `X,Y` (from the top-left of the `--resolution` image).
    #[arg(long, value_name = "X,Y", value_parser = parse_pixel)]
    pub pixel: Option<(u32, u32)>,
    /// Target range on the axis [m]; default the scenario's.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub range_m: Option<f64>,
    /// Paths: on the line of sight in all (each of the two runs), or per pixel for the image;
    /// default 1000000 on a line of sight, 64 per pixel. At most 1e9 on a line of sight, and
    /// 1e9 paths for the whole image (pixels × samples): about an hour of tracing.
    #[arg(long, value_name = "S")]
    pub samples: Option<u64>,
    /// Image size, `WIDTHxHEIGHT` [px] (also the grid `--pixel` counts in).
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "320x240")]
    pub resolution: (usize, usize),
    /// Estimate only the target region's and its background ring's mean luminance, by paths
    /// through their pixels only (no image), and the contrast C from them; with no ring (the
    /// board fills the frame) the background is the target's pixels without the board.
    /// `--samples` then counts paths a region.
    #[arg(long, conflicts_with_all = ["axis", "pixel"])]
    pub regions_only: bool,
    /// Run each region in rounds until its mean's relative standard error is at most this, or
    /// it reaches --max-paths. With --regions-only the default is 0.05 (--samples fixes the
    /// paths instead); on an image, the frame's target and ring means are taken on after it
    /// by paths through their pixels only, the frame's own paths counted.
    #[arg(long, value_name = "FRACTION", conflicts_with_all = ["axis", "pixel"])]
    pub target_error: Option<f64>,
    /// The most paths a region may take on its way to --target-error [default: 20000000].
    #[arg(long, value_name = "N", conflicts_with_all = ["axis", "pixel"])]
    pub max_paths: Option<u64>,
    /// Transport options.
    #[command(flatten)]
    pub transport: TransportArgs,
    /// The board and the pool.
    #[command(flatten)]
    pub geometry: GeometryArgs,
    /// Output format of the line-of-sight result or the image's summary.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Line of sight: write the result to this file (atomically). Image: the output
    /// directory (luminance.npy, stderr.npy, regions.png, luminance.png, summary.json,
    /// scene.json), default `montecarlo-out`.
    #[arg(short, long, value_name = "PATH")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub force: ForceArg,
}

/// `uwllf validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Scenario file; the embedded default without one (not with --suite).
    pub scenario: Option<PathBuf>,
    /// Ranges to check, `FROM,TO,N` [m]; default 0.5 m to 1.2 × the design (target) range, 8 points.
    #[arg(long, value_name = "FROM,TO,N", value_parser = parse_ranges_m, allow_hyphen_values = true, conflicts_with = "ranges_al")]
    pub ranges_m: Option<Planes>,
    /// Ranges to check, `FROM,TO,N` in AL of the scenario's `c_ref`; with --suite, for every
    /// scenario instead of the suite file's.
    #[arg(long, value_name = "FROM,TO,N", value_parser = parse_ranges_al, allow_hyphen_values = true)]
    pub ranges_al: Option<Planes>,
    /// Paths per range and run (target and background); default 400 000, and 500 000 with
    /// --suite (about 3 % standard error on the default scenario's background at 5.1 m); at
    /// most 1e8 (about an hour of tracing per range).
    #[arg(long, value_name = "S")]
    pub samples: Option<u64>,
    /// Go on with each run, in rounds, until its relative standard errors are at most this
    /// fraction (the target's luminance at a range, and its apparent luminance under
    /// --estimator combined; the background), from
    /// --samples paths up to --max-samples; a range more than 1 AL past the first where Monte
    /// Carlo's target is undetectable by two standard errors keeps its first round. 0.03 is
    /// the accuracy goals' condition (docs/multiple-scattering.md §6).
    #[arg(long, value_name = "FRACTION")]
    pub target_error: Option<f64>,
    /// With --target-error: the most paths a run traces [default: 8 × --samples].
    #[arg(long, value_name = "N", requires = "target_error")]
    pub max_samples: Option<u64>,
    /// Run every scenario of the suite directory (--suite-dir) instead of one: suite.csv,
    /// suite.json, error maps, the detection distances and report.html.
    #[arg(long)]
    pub suite: bool,
    /// The suite: a directory of scenario files, listed (with per-scenario ranges in AL and
    /// `pool = true`) by its `suite.toml`, or every `*.toml` in it without one.
    #[arg(long, value_name = "DIR", default_value = "scenarios/validation", requires = "suite")]
    pub suite_dir: PathBuf,
    /// With --suite: only the scenario of this name (the file's stem); repeatable.
    #[arg(long, value_name = "NAME", requires = "suite")]
    pub only: Vec<String>,
    /// Transport options.
    #[command(flatten)]
    pub transport: TransportArgs,
    /// The board and the pool.
    #[command(flatten)]
    pub geometry: GeometryArgs,
    /// Output directory (validation.csv, validation.json, plots, report.html; with --suite
    /// suite.csv, suite.json, detection.csv, maps, report.html).
    #[arg(short, long, value_name = "DIR", default_value = "validate-out")]
    pub output: PathBuf,
    #[command(flatten)]
    pub force: ForceArg,
}

/// `--noise`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NoiseArg {
    /// Shot and read noise.
    On,
    /// The exact linear image.
    Off,
}

/// `--exposure`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExposureArg {
    /// Auto exposure.
    Auto,
    /// The camera's exposure time.
    Fixed,
}

/// `--pattern`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PatternArg {
    /// One reflectance.
    Plain,
    /// Vertical black-white strips.
    Strips,
}

/// `uwllf render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scenario file; the embedded default without one.
    pub scenario: Option<PathBuf>,
    /// Target range on the axis [m]; default the scenario's.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub range_m: Option<f64>,
    /// The image: 16-bit PNG, or TIFF when the name ends in .tif/.tiff.
    #[arg(short, long, value_name = "FILE", default_value = "uwllf-render.png")]
    pub output: PathBuf,
    /// Also write the label mask (PNG: 255 target, 128 background ring, 0 neither).
    #[arg(long, value_name = "FILE")]
    pub mask: Option<PathBuf>,
    /// Also write the scene luminance [cd/m²]: .npy (float64, rows × columns) or .exr.
    #[arg(long, value_name = "FILE")]
    pub radiance: Option<PathBuf>,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Where Duntley's spread light goes (docs/model.md §4).
    #[arg(long, value_enum)]
    pub spread: Option<SpreadArg>,
    /// The scattering model (docs/multiple-scattering.md): `duntley` (the paper's) or
    /// `multiple` (the project's, checked by Monte Carlo); overrides `model.scattering`.
    #[arg(long, value_enum)]
    pub scattering: Option<ScatteringArg>,
    /// Overwrite existing outputs that uwllf did not write (an image or mask without uwllf's
    /// Software mark, any existing `--radiance` file).
    #[command(flatten)]
    pub force: ForceArg,
    #[command(flatten)]
    pub imaging: ImagingArgs,
}

/// `uwllf experiment …`.
#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// Render a whole plan (default the paper's Table 3: 2360 images) with masks and manifest.csv.
    Simulate(SimulateArgs),
    /// Measure every image of a manifest: contrast.csv, summary.csv/json (DD, DOF per
    /// configuration, beside the model's prediction given a scenario), plots and report.html.
    Analyze(AnalyzeArgs),
    /// The closed loop: simulate a plan, analyse it, and compare each configuration's measured
    /// detection distance with the model's (within one distance step).
    Loop(LoopArgs),
    /// The plan's contrast and received-illuminance curves without images, by line-of-sight
    /// photon transport (with standard errors) or the analytic model: curves.csv, curves.json
    /// (DD, DOF and the negative-contrast zone per configuration); rerun to resume.
    Curves(CurvesArgs),
    /// A transport curves run set beside the paper's stated results (DD at 100 % and 1 %, its
    /// spread over divergence, the negative-contrast zone, full DOF, near-area contrast
    /// against intensity) and the analytic model's curves runs: findings.md, findings.json,
    /// plots and report.html, written into the run directory.
    Compare(CompareArgs),
}

/// `uwllf experiment compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The run directory of `uwllf experiment curves --engine montecarlo` to judge; the
    /// comparison is written into it (report.html, findings.md, findings.json, plots/).
    #[arg(value_name = "RUN_DIR")]
    pub run_dir: PathBuf,
    /// The run directory of `uwllf experiment curves --engine model` on the same scenario and
    /// plan, one for each scattering model to set beside the transport (repeat the flag:
    /// typically one `--scattering multiple` and one `--scattering duntley`).
    #[arg(long = "model-run", value_name = "DIR")]
    pub model_runs: Vec<PathBuf>,
    /// Output format of the findings on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// `--engine` of `experiment curves`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EngineArg {
    /// Monte Carlo photon transport (`curves`: on the axis, as `uwllf validate`; `simulate`:
    /// every pixel of the image, or its target and ring regions).
    Montecarlo,
    /// The analytic model (`--scattering duntley` or `multiple`).
    Model,
}

impl EngineArg {
    /// The engine the flag names.
    pub fn engine(self) -> uwllf_workflow::experiment::Engine {
        match self {
            EngineArg::Montecarlo => uwllf_workflow::experiment::Engine::MonteCarlo,
            EngineArg::Model => uwllf_workflow::experiment::Engine::Model,
        }
    }

    /// The name in outputs.
    pub fn name(self) -> &'static str {
        self.engine().name()
    }
}

/// `uwllf experiment curves`.
#[derive(Debug, Args)]
pub struct CurvesArgs {
    /// Scenario file; the embedded default without one.
    pub scenario: Option<PathBuf>,
    /// `paper` (Table 3) or a TOML file with `distances_m`, `intensity_fractions`, `divergences_deg` lists.
    #[arg(long, value_name = "PLAN", default_value = "paper")]
    pub plan: String,
    /// What makes the curves: `montecarlo` (photon transport on the axis, each value with its
    /// standard error) or `model` (the analytic model, exact).
    #[arg(long, value_enum, default_value_t = EngineArg::Montecarlo)]
    pub engine: EngineArg,
    /// With --engine model: where Duntley's spread light goes (docs/model.md §4).
    #[arg(long, value_enum)]
    pub spread: Option<SpreadArg>,
    /// With --engine model: the scattering model, `duntley` (the paper's) or `multiple`
    /// (docs/multiple-scattering.md); overrides `model.scattering`.
    #[arg(long, value_enum)]
    pub scattering: Option<ScatteringArg>,
    /// Monte Carlo: this many paths for every run (each distance's run with the board and each
    /// divergence's background run) instead of running each point to --target-se.
    #[arg(long, value_name = "S", conflicts_with_all = ["target_se", "target_se_abs"])]
    pub samples: Option<u64>,
    /// Monte Carlo: run every point until the standard error of C is at most this fraction
    /// of |C| (or --target-se-abs, whichever is larger) or its runs reach --max-paths.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.05)]
    pub target_se: f64,
    /// Monte Carlo: the absolute standard error of C that suffices where |C| is small (below
    /// --target-se-abs / --target-se: 0.2 with the defaults).
    #[arg(long, value_name = "SE", default_value_t = 0.01)]
    pub target_se_abs: f64,
    /// Monte Carlo: the most paths a run may take while it is extended towards --target-se;
    /// a point stopped here is marked `target_met = false`. At most 1e9.
    #[arg(long, value_name = "N", default_value_t = 20_000_000)]
    pub max_paths: u64,
    /// Transport options (Monte Carlo).
    #[command(flatten)]
    pub transport: TransportArgs,
    /// The board and the pool (Monte Carlo).
    #[command(flatten)]
    pub geometry: GeometryArgs,
    /// The run directory (curves.csv, curves.json); rerun to resume.
    #[arg(short, long, value_name = "DIR", default_value = "uwllf-out/curves")]
    pub output_dir: PathBuf,
    #[command(flatten)]
    pub force: ForceArg,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// How images are read and measured (`experiment analyze`).
#[derive(Debug, Args)]
pub struct MeasureArgs {
    /// Camera black level to subtract [DN], for every image. Without it each image takes the
    /// manifest's `black_level_dn` column, else (an image uwllf wrote) uwllf's sensor's (1024 DN
    /// at 16 bits, 4 DN at 8), else 0 DN with a warning. A black level at or above the image's
    /// largest value (255 DN at 8 bits) fails that row.
    #[arg(long, value_name = "DN")]
    pub black_level: Option<f64>,
    /// Undo this gamma before measuring (images stored gamma-encoded).
    #[arg(long, value_name = "GAMMA")]
    pub gamma: Option<f64>,
    /// The value measured: `luminance` (Rec. 709 for RGB) or a channel index (0, 1, 2).
    #[arg(long, value_name = "CHANNEL", default_value = "luminance")]
    pub channel: String,
    /// Background ring width for target-only masks [px].
    #[arg(long, value_name = "PX", default_value_t = 12)]
    pub ring_px: u32,
    /// Contrast threshold C_th; default the scenario's (0.1).
    #[arg(long, value_name = "C")]
    pub contrast_threshold: Option<f64>,
    /// Energy threshold E_th [lx] on the illuminance the target sends the camera, judged where
    /// the manifest has a `dn_per_lx` column (a calibrated camera); default the scenario's.
    #[arg(long, value_name = "LX")]
    pub energy_threshold_lx: Option<f64>,
    /// Reference attenuation for AL [1/m]; default the scenario's c_ref (1.43).
    #[arg(long, value_name = "PER_M")]
    pub c_ref_per_m: Option<f64>,
    /// Figure 7: the divergence [deg] (nearest measured) of contrast against distance per intensity.
    #[arg(long, value_name = "DEG", default_value_t = 11.4)]
    pub fig7_divergence_deg: f64,
    /// Figure 8: the intensity fraction (nearest measured) of contrast against distance per divergence.
    #[arg(long, value_name = "F", default_value_t = 1.0)]
    pub fig8_intensity: f64,
    /// The most pixels an image or mask may have, checked from its header before it is decoded.
    #[arg(long, value_name = "N", value_parser = parse_pixels, default_value = "67108864")]
    pub max_pixels: u64,
}

/// `uwllf experiment analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// The manifest (columns image, mask, distance_m, intensity_fraction, divergence_deg; others kept).
    pub manifest: PathBuf,
    /// The output directory; a rerun resumes from its contrast.csv.
    #[arg(short, long, value_name = "DIR", default_value = "uwllf-out/analysis")]
    pub output_dir: PathBuf,
    #[command(flatten)]
    pub force: ForceArg,
    /// The rig's scenario, for the model's prediction beside each measurement.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Predict with the embedded default scenario (the paper's rig) when no --scenario is given.
    #[arg(long, conflicts_with = "scenario")]
    pub default_scenario: bool,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    #[command(flatten)]
    pub measure: MeasureArgs,
}

/// `uwllf experiment loop`.
#[derive(Debug, Args)]
pub struct LoopArgs {
    #[command(flatten)]
    pub simulate: SimulateArgs,
}

/// `uwllf experiment simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario file; the embedded default without one.
    pub scenario: Option<PathBuf>,
    /// `paper` (Table 3) or a TOML file with `distances_m`, `intensity_fractions`, `divergences_deg` lists.
    #[arg(long, value_name = "PLAN", default_value = "paper")]
    pub plan: String,
    /// The run directory (images/, masks/, manifest.csv); rerun to resume.
    #[arg(short, long, value_name = "DIR", default_value = "uwllf-out/experiment")]
    pub output_dir: PathBuf,
    #[command(flatten)]
    pub force: ForceArg,
    /// Write TIFF images instead of PNG.
    #[arg(long)]
    pub tiff: bool,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Where Duntley's spread light goes (docs/model.md §4).
    #[arg(long, value_enum)]
    pub spread: Option<SpreadArg>,
    /// The scattering model (docs/multiple-scattering.md): `duntley` (the paper's) or
    /// `multiple` (the project's, checked by Monte Carlo); overrides `model.scattering`.
    #[arg(long, value_enum)]
    pub scattering: Option<ScatteringArg>,
    /// What makes each image's scene luminance: `model` (the renderer on the analytic model)
    /// or `montecarlo` (photon transport, with its standard-error image in transport/; the
    /// intensity fractions of one distance and divergence share one solution).
    #[arg(long, value_enum, default_value_t = EngineArg::Model)]
    pub engine: EngineArg,
    /// --engine montecarlo: paths a pixel of each transport solution (default 4; at most 1e9
    /// paths a solution); with --regions-only, paths a region instead of --target-error.
    #[arg(long, value_name = "N")]
    pub paths: Option<u64>,
    /// --engine montecarlo: most scattering events on a path (water and surfaces).
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub max_scatter: u32,
    /// --engine montecarlo: no images; the target's and the background ring's mean luminance
    /// of every image, by paths through those pixels only, with C and their standard errors,
    /// in regions.csv and regions.json (the background without the board where the board
    /// fills the frame).
    #[arg(long)]
    pub regions_only: bool,
    /// --regions-only: run each region until its mean's relative standard error is at most
    /// this, or it reaches --max-paths.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.05, conflicts_with = "paths")]
    pub target_error: f64,
    /// --regions-only: the most paths a region may take on its way to --target-error.
    #[arg(long, value_name = "N", default_value_t = 20_000_000)]
    pub max_paths: u64,
    #[command(flatten)]
    pub imaging: ImagingArgs,
}

/// `uwllf fov`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct FovArgs {
    /// The image of the striped board (8- or 16-bit PNG or TIFF, grey or RGB).
    pub image: PathBuf,
    /// Distance from the camera to the board [m].
    #[arg(long, value_name = "M")]
    pub distance_m: f64,
    /// Width of one black or white band [m].
    #[arg(long, value_name = "M", default_value_t = 0.1)]
    pub band_m: f64,
    /// The image row to profile (default the middle row); bands run up and down.
    #[arg(long, value_name = "N", conflicts_with = "column")]
    pub row: Option<u32>,
    /// Profile this column instead (bands run across).
    #[arg(long, value_name = "N")]
    pub column: Option<u32>,
    /// Camera black level to subtract [DN].
    #[arg(long, value_name = "DN", default_value_t = 0.0)]
    pub black_level: f64,
    /// The most pixels the image may have, checked from its header before it is decoded.
    #[arg(long, value_name = "N", value_parser = parse_pixels, default_value = "67108864")]
    pub max_pixels: u64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// `uwllf scenario …`.
#[derive(Debug, Subcommand)]
pub enum ScenarioCommand {
    /// Print the resolved scenario as TOML, every default filled in (a valid file to edit).
    Show {
        /// Scenario file; the embedded default without one.
        scenario: Option<PathBuf>,
    },
    /// Check a scenario file: exit 0 and a one-line summary if it is valid, 2 and the error
    /// (file, line, key, value, unit) if not.
    Check {
        /// Scenario file.
        file: PathBuf,
    },
}

fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected x,y,z in metres, got `{s}`"));
    }
    let mut p = [0.0f64; 3];
    for (v, part) in p.iter_mut().zip(&parts) {
        *v = part.parse().map_err(|_| format!("`{part}` is not a number of metres"))?;
        if !v.is_finite() {
            return Err(format!("`{part}` is not a finite number of metres"));
        }
    }
    Ok(p)
}

/// A positive, finite number of metres (a negative one is an error naming the flag and the
/// value, not an unknown option).
fn parse_positive_m(s: &str) -> Result<f64, String> {
    parse_positive(s, "metres")
}

/// A positive, finite number of attenuation lengths.
fn parse_positive_al(s: &str) -> Result<f64, String> {
    parse_positive(s, "AL")
}

fn parse_positive(s: &str, unit: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(_) => Err(format!("`{s}` is not a positive finite number of {unit}")),
        Err(_) => Err(format!("`{s}` is not a number of {unit}")),
    }
}

/// A water quantity as a flag: a number or a range `MIN,MAX` (docs/scenario.md, "Water as a
/// range"); the bounds are checked where the scenario's keys are.
fn parse_uncertain(s: &str) -> Result<Uncertain, String> {
    let number = |t: &str| t.trim().parse::<f64>().map_err(|_| format!("`{}` is not a number", t.trim()));
    match s.split(',').collect::<Vec<_>>().as_slice() {
        [v] => Ok(Uncertain::Value(number(v)?)),
        [lo, hi] => Ok(Uncertain::Range([number(lo)?, number(hi)?])),
        _ => Err(format!("expected a number or a range MIN,MAX, got `{s}`")),
    }
}

fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once(',').ok_or_else(|| format!("expected FROM,TO in metres, got `{s}`"))?;
    let p = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{t}` is not a finite number of metres"))
    };
    Ok((p(a)?, p(b)?))
}

fn parse_size(s: &str) -> Result<(usize, usize), String> {
    let (a, b) = s.split_once(['x', 'X']).ok_or_else(|| format!("expected COLUMNSxROWS, got `{s}`"))?;
    let p = |t: &str| t.trim().parse::<usize>().map_err(|_| format!("`{t}` is not a whole number of points"));
    Ok((p(a)?, p(b)?))
}

/// A pixel count: a whole number, written plainly or as `1e9`, at least 1.
fn parse_pixels(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let v: f64 = t.parse().map_err(|_| format!("`{s}` is not a number of pixels"))?;
    if !(v.is_finite() && v >= 1.0 && v.fract() == 0.0 && v <= 9.0e18) {
        return Err(format!("`{s}` is not a whole number of pixels from 1 up"));
    }
    Ok(t.parse::<u64>().unwrap_or(v as u64))
}

fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let (a, b) = s.split_once(',').ok_or_else(|| format!("expected X,Y, got `{s}`"))?;
    let p = |t: &str| t.trim().parse::<u32>().map_err(|_| format!("`{t}` is not a pixel index"));
    Ok((p(a)?, p(b)?))
}

/// The heights of a 3-D field grid's planes [m].
#[derive(Debug, Clone, PartialEq)]
pub struct Planes(pub Vec<f64>);

fn parse_planes(s: &str) -> Result<Planes, String> {
    parse_spaced(s, "planes", "metres")
}

fn parse_ranges_m(s: &str) -> Result<Planes, String> {
    parse_spaced(s, "ranges", "metres")
}

fn parse_ranges_al(s: &str) -> Result<Planes, String> {
    parse_spaced(s, "ranges", "AL")
}

/// `FROM,TO,N`: `N` evenly spaced values, of `what` (planes, ranges) in `unit`.
fn parse_spaced(s: &str, what: &str, unit: &str) -> Result<Planes, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [a, b, n] = parts[..] else { return Err(format!("expected FROM,TO,N, got `{s}`")) };
    let f = |t: &str| {
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{t}` is not a finite number of {unit}"))
    };
    let (a, b) = (f(a)?, f(b)?);
    let n: usize = n.parse().map_err(|_| format!("`{n}` is not a whole number of {what}"))?;
    if !(1..=256).contains(&n) {
        return Err(format!("the number of {what} must be 1 to 256, got {n}"));
    }
    let u = if unit == "metres" { "m" } else { unit };
    if n > 1 && b <= a {
        return Err(format!("{what}: {a} {u} to {b} {u} is not an increasing interval"));
    }
    Ok(Planes((0..n).map(|i| if n == 1 { a } else { a + (b - a) * i as f64 / (n - 1) as f64 }).collect()))
}
