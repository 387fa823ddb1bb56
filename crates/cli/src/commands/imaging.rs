//! The renderer's and sensor's settings from the command line and the scenario, shared by
//! `uwllf render` and `uwllf experiment simulate`.

use anyhow::ensure;
use uwllf_optics::{Scene, Vec3};
use uwllf_render::sensor::{Exposure, Sensor};
use uwllf_render::{Board, ForwardScatter, PathMethod, Pattern, Pool, RenderSettings};

use crate::args::{ExposureArg, GeometryArgs, ImagingArgs, NoiseArg, PatternArg};

/// Most pixels a side.
const MAX_SIDE: usize = uwllf_render::render::MAX_SIDE_PX as usize;

/// Everything the renderer needs besides the model.
pub struct Imaging {
    /// Render settings.
    pub settings: RenderSettings,
    /// The board at the scenario's target range.
    pub board: Board,
    /// The pool, if asked for.
    pub pool: Option<Pool>,
    /// The sensor.
    pub sensor: Sensor,
}

/// Reads `a` against `scene`.
pub fn imaging(a: &ImagingArgs, scene: &Scene) -> anyhow::Result<Imaging> {
    let (cw, ch) = scene.camera.resolution_px();
    let (w, h) = a.resolution.unwrap_or((cw as usize, ch as usize));
    ensure!(
        (1..=MAX_SIDE).contains(&w) && (1..=MAX_SIDE).contains(&h),
        "--resolution {w}x{h} px is outside 1 … {MAX_SIDE} px a side"
    );
    ensure!((1..=8).contains(&a.samples), "--samples must be 1 to 8 a side, got {}", a.samples);
    ensure!(a.bits == 8 || a.bits == 16, "--bits must be 8 or 16, got {}", a.bits);
    let (board, pool) = surfaces(&a.geometry, scene)?;
    let mut settings = RenderSettings::new(w as u32, h as u32);
    settings.samples_per_side = a.samples;
    settings.ring_px = a.ring_px;
    if a.exact {
        settings.path = PathMethod::Exact;
    }
    if let Some(b) = a.forward_scatter {
        ensure!(b.is_finite() && b > 0.0, "--forward-scatter must be positive and finite, got {b} rad/m");
        settings.forward_scatter = Some(ForwardScatter { damping_rad_per_m: b });
    }
    let mut sensor = Sensor {
        bits: a.bits,
        noise: a.noise == NoiseArg::On,
        cos4: a.cos4,
        gain_dn_per_e: a.gain,
        exposure: match a.exposure {
            ExposureArg::Auto => Exposure::Auto { fraction: 0.8 },
            ExposureArg::Fixed => Exposure::Fixed,
        },
        ..Sensor::default()
    };
    sensor.black_level_dn = uwllf_render::sensor::default_black_level_dn(a.bits);
    let sensor = sensor.validated()?;
    Ok(Imaging { settings, board, pool, sensor })
}

/// The board at the scenario's target range and the pool, if asked for, from `g`.
pub fn surfaces(g: &GeometryArgs, scene: &Scene) -> anyhow::Result<(Board, Option<Pool>)> {
    ensure!(
        g.band_m.is_finite() && g.band_m > 0.0,
        "--band-m must be positive and finite, got {} m",
        g.band_m
    );
    ensure!(
        g.tilt_deg.is_finite() && g.tilt_deg.abs() < 89.0,
        "--tilt-deg must lie in (−89, 89) deg, got {} deg",
        g.tilt_deg
    );
    ensure!(
        g.pool_reflectance.is_finite() && (0.0..=1.0).contains(&g.pool_reflectance),
        "--pool-reflectance must lie in [0, 1], got {}",
        g.pool_reflectance
    );
    ensure!(
        g.camera_from_wall_m.is_finite() && g.camera_from_wall_m > 0.0 && g.camera_from_wall_m < 8.0,
        "--camera-from-wall-m must lie in (0, 8) m (the pool is 8 m long), got {} m",
        g.camera_from_wall_m
    );
    let t = &scene.target;
    let width = g.board_width_m.unwrap_or(t.width_m());
    let height = g.board_height_m.unwrap_or(t.height_m());
    for (flag, v) in [("--board-width-m", width), ("--board-height-m", height)] {
        ensure!(v.is_finite() && v > 0.0, "{flag} must be positive and finite, got {v} m");
    }
    let pattern = match g.pattern {
        PatternArg::Plain => Pattern::Plain,
        PatternArg::Strips => Pattern::Strips { band_m: g.band_m, vertical: true, black_reflectance: 0.04 },
    };
    let board = Board {
        centre_m: Vec3::new(0.0, 0.0, t.range_m()),
        width_m: width,
        height_m: height,
        tilt_rad: g.tilt_deg.to_radians(),
        reflectance: t.reflectance(),
        pattern,
    };
    let pool = g.pool.then(|| Pool::paper(g.camera_from_wall_m, g.pool_reflectance));
    Ok((board, pool))
}
