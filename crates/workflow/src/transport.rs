//! The Monte Carlo engine's settings and scene from plain options: the strategies, the
//! line-of-sight estimator and the transport scene of a scenario (the independent check on
//! docs/model.md §4–6), shared by `uwllf montecarlo`, `uwllf validate` and the suite.

use serde::{Deserialize, Serialize};
use uwllf_montecarlo::light_tracing::Split;
use uwllf_montecarlo::line_of_sight::Estimator;
use uwllf_montecarlo::{McScene, Strategies, TraceSettings};
use uwllf_optics::{Board, Pool, Scene};

use crate::error::{Error, Result};

/// Most paths on a line of sight (each of the two runs), and so of one region's or one curve
/// point's run: a documented cap, about an hour of tracing.
pub const MAX_LINE_PATHS: u64 = 1_000_000_000;
/// Most paths for a whole image (pixels × paths a pixel): a documented cap, about an hour.
pub const MAX_IMAGE_PATHS: u64 = 1_000_000_000;

/// The line-of-sight estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EstimatorKind {
    /// Backward path tracing from the camera.
    #[default]
    Backward,
    /// Light tracing for the forward glow of the lamps, backward tracing for the rest.
    Combined,
}

impl EstimatorKind {
    /// The name on the command line and in records (`backward`, `combined`).
    pub fn name(self) -> &'static str {
        match self {
            EstimatorKind::Backward => "backward",
            EstimatorKind::Combined => "combined",
        }
    }
}

/// Options of the Monte Carlo transport (`uwllf montecarlo`, `uwllf validate`); the defaults
/// are the command line's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TransportOptions {
    /// Most scattering events on a path (water and surfaces); 1: exact single scattering.
    pub max_scatter: u32,
    /// Seed of the random streams (keyed by seed, pixel and sample).
    pub seed: u64,
    /// Switch off equiangular distance sampling towards the lamps.
    pub no_equiangular: bool,
    /// Switch off free-flight distance sampling in the in-water estimate.
    pub no_free_flight: bool,
    /// Switch off lamp-directed scattering directions (and with them the glow-directed ones).
    pub no_lamp_directed: bool,
    /// Switch off phase-weighted equiangular distances.
    pub no_phase_equiangular: bool,
    /// Switch off glow-directed scattering directions.
    pub no_glow_directed: bool,
    /// Switch off splitting at the board.
    pub no_board_splitting: bool,
    /// Switch off splitting in a lamp's glow.
    pub no_glow_splitting: bool,
    /// The estimator on a line of sight.
    pub estimator: EstimatorKind,
    /// The combined estimator's split angle [rad].
    pub glow_angle_rad: f64,
    /// The combined estimator's exception on the camera's ray [rad] (0: none).
    pub camera_angle_rad: f64,
}

impl Default for TransportOptions {
    fn default() -> Self {
        TransportOptions {
            max_scatter: 64,
            seed: 1,
            no_equiangular: false,
            no_free_flight: false,
            no_lamp_directed: false,
            no_phase_equiangular: false,
            no_glow_directed: false,
            no_board_splitting: false,
            no_glow_splitting: false,
            estimator: EstimatorKind::Backward,
            glow_angle_rad: 0.3,
            camera_angle_rad: 0.3,
        }
    }
}

impl TransportOptions {
    /// The trace settings.
    pub fn settings(&self) -> Result<TraceSettings> {
        let strategies = Strategies {
            equiangular: !self.no_equiangular,
            free_flight: !self.no_free_flight,
            lamp_directed: !self.no_lamp_directed,
            phase_equiangular: !self.no_phase_equiangular,
            glow_directed: !self.no_glow_directed && !self.no_lamp_directed,
            board_splitting: !self.no_board_splitting,
            glow_splitting: !self.no_glow_splitting,
        };
        TraceSettings::new(self.max_scatter, strategies)
            .map_err(|e| Error::model("--max-scatter / strategies", e))
    }

    /// The line-of-sight estimator; the angles must lie in [0, π] rad.
    pub fn estimator(&self) -> Result<Estimator> {
        for (flag, g) in
            [("--glow-angle-rad", self.glow_angle_rad), ("--camera-angle-rad", self.camera_angle_rad)]
        {
            if !(g.is_finite() && (0.0..=std::f64::consts::PI).contains(&g)) {
                return Err(Error::InvalidOption(format!("{flag} must lie in [0, π] rad, got {g} rad")));
            }
        }
        Ok(match self.estimator {
            EstimatorKind::Backward => Estimator::Backward,
            EstimatorKind::Combined => Estimator::Combined(Split {
                glow_angle_rad: self.glow_angle_rad,
                camera_angle_rad: self.camera_angle_rad,
            }),
        })
    }

    /// Paths one run of `n` traces: the combined estimator runs both halves.
    pub fn paths_per_run(&self, n: u64) -> u64 {
        if self.estimator == EstimatorKind::Combined { 2 * n } else { n }
    }

    /// The options as a run's option record (resume checks), flags as typed.
    pub fn options(&self) -> Vec<(&'static str, String)> {
        vec![
            ("--max-scatter", self.max_scatter.to_string()),
            ("--seed", self.seed.to_string()),
            ("--no-equiangular", self.no_equiangular.to_string()),
            ("--no-free-flight", self.no_free_flight.to_string()),
            ("--no-lamp-directed", self.no_lamp_directed.to_string()),
            ("--no-phase-equiangular", self.no_phase_equiangular.to_string()),
            ("--no-glow-directed", self.no_glow_directed.to_string()),
            ("--no-board-splitting", self.no_board_splitting.to_string()),
            ("--no-glow-splitting", self.no_glow_splitting.to_string()),
            ("--estimator", self.estimator.name().to_string()),
            ("--glow-angle-rad", self.glow_angle_rad.to_string()),
            ("--camera-angle-rad", self.camera_angle_rad.to_string()),
        ]
    }
}

/// The transport scene of `scene` with `board` (None: open water) and `pool`.
pub fn mc_scene(scene: &Scene, board: Option<Board>, pool: Option<Pool>) -> Result<McScene> {
    McScene::new(scene.water.clone(), &scene.sources, scene.camera.exposure_s(), board, pool, scene.backdrop)
        .map_err(|e| Error::model("the Monte Carlo scene", e))
}
