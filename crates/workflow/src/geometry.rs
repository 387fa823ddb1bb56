//! The surfaces of a scene that the scenario file leaves to the run: the target board (plain,
//! or the strips of the paper's Figure 9) and the paper's pool (docs/model.md §9), as plain
//! options shared by the renderer's and the Monte Carlo engine's commands.

use serde::{Deserialize, Serialize};
use uwllf_optics::{Board, Pattern, Pool, Scene, Vec3};

use crate::error::{Error, Result};

/// What is printed on the board.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoardPattern {
    /// One reflectance, the scenario's target's.
    #[default]
    Plain,
    /// The black-white strips of the paper's Figure 9.
    Strips,
}

/// The board and the pool; the defaults are the command line's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeometryOptions {
    /// Print on the board.
    pub pattern: BoardPattern,
    /// Width of a strip [m].
    pub band_m: f64,
    /// Board width [m]; `None`: the scenario's target.
    pub board_width_m: Option<f64>,
    /// Board height [m]; `None`: the scenario's target.
    pub board_height_m: Option<f64>,
    /// Tilt of the board about the vertical [deg].
    pub tilt_deg: f64,
    /// Put the camera in the paper's pool (8 m × 3.6 m × 2 m).
    pub pool: bool,
    /// Reflectance of the pool's walls and floor.
    pub pool_reflectance: f64,
    /// Distance of the camera from the pool's near wall [m].
    pub camera_from_wall_m: f64,
}

impl Default for GeometryOptions {
    fn default() -> Self {
        GeometryOptions {
            pattern: BoardPattern::Plain,
            band_m: 0.1,
            board_width_m: None,
            board_height_m: None,
            tilt_deg: 0.0,
            pool: false,
            pool_reflectance: 0.3,
            camera_from_wall_m: 0.5,
        }
    }
}

impl GeometryOptions {
    /// The options as a run's option record (`.uwllf-options.json`, resume checks).
    pub fn options(&self) -> [(&'static str, String); 8] {
        [
            ("--pattern", format!("{:?}", self.pattern).to_lowercase()),
            ("--band-m", self.band_m.to_string()),
            ("--board-width-m", format!("{:?}", self.board_width_m)),
            ("--board-height-m", format!("{:?}", self.board_height_m)),
            ("--tilt-deg", self.tilt_deg.to_string()),
            ("--pool", self.pool.to_string()),
            ("--pool-reflectance", self.pool_reflectance.to_string()),
            ("--camera-from-wall-m", self.camera_from_wall_m.to_string()),
        ]
    }

    /// The board at the scenario's target range and the pool, if asked for.
    pub fn surfaces(&self, scene: &Scene) -> Result<(Board, Option<Pool>)> {
        let bad = |m: String| Err(Error::InvalidOption(m));
        if !(self.band_m.is_finite() && self.band_m > 0.0) {
            return bad(format!("--band-m must be positive and finite, got {} m", self.band_m));
        }
        if !(self.tilt_deg.is_finite() && self.tilt_deg.abs() < 89.0) {
            return bad(format!("--tilt-deg must lie in (−89, 89) deg, got {} deg", self.tilt_deg));
        }
        let pool = paper_pool(
            (self.pool_reflectance, "--pool-reflectance"),
            (self.camera_from_wall_m, "--camera-from-wall-m"),
        )?;
        let t = &scene.target;
        let width = self.board_width_m.unwrap_or(t.width_m());
        let height = self.board_height_m.unwrap_or(t.height_m());
        for (flag, v) in [("--board-width-m", width), ("--board-height-m", height)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{flag} must be positive and finite, got {v} m"));
            }
        }
        let pattern = match self.pattern {
            BoardPattern::Plain => Pattern::Plain,
            BoardPattern::Strips => {
                Pattern::Strips { band_m: self.band_m, vertical: true, black_reflectance: 0.04 }
            }
        };
        let board = Board {
            centre_m: Vec3::new(0.0, 0.0, t.range_m()),
            width_m: width,
            height_m: height,
            tilt_rad: self.tilt_deg.to_radians(),
            reflectance: t.reflectance(),
            pattern,
        };
        Ok((board, self.pool.then_some(pool)))
    }
}

/// The paper's pool with the camera `camera_from_wall_m` \[m\] from its near wall and walls of
/// `reflectance`, each given with the name the caller knows it by (a flag, a keyword): an
/// [`Error::InvalidOption`] naming it, its value and its range when out of range.
pub fn paper_pool(
    (reflectance, r_name): (f64, &str),
    (camera_from_wall_m, w_name): (f64, &str),
) -> Result<Pool> {
    if !(reflectance.is_finite() && (0.0..=1.0).contains(&reflectance)) {
        return Err(Error::InvalidOption(format!("{r_name} must lie in [0, 1], got {reflectance}")));
    }
    let wall = camera_from_wall_m;
    if !(wall.is_finite() && wall > 0.0 && wall < 8.0) {
        return Err(Error::InvalidOption(format!(
            "{w_name} must lie in (0, 8) m (the pool is 8 m long), got {wall} m"
        )));
    }
    Ok(Pool::paper(wall, reflectance))
}
