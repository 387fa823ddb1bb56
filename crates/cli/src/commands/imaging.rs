//! The renderer's and sensor's settings from the command line and the scenario, shared by
//! `uwllf render` and `uwllf experiment simulate`.

use anyhow::ensure;
use uwllf_optics::Scene;
use uwllf_render::sensor::{Exposure, Sensor};
use uwllf_render::{Board, ForwardScatter, PathMethod, Pool, RenderSettings};
use uwllf_workflow::geometry::GeometryOptions;

use crate::args::{ExposureArg, ImagingArgs, NoiseArg};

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
    let (board, pool) = GeometryOptions::from(&a.geometry).surfaces(scene)?;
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
