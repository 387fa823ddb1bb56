//! The renderer's and sensor's settings of an image (docs/model.md §9 "Simulating it"),
//! checked against the scenario: what `uwllf render` and `uwllf experiment simulate` take
//! from their imaging options. A front fills an [`ImagingRequest`] with plain values;
//! [`imaging`] refuses one outside its range naming the option ([`Error::InvalidOption`]) and
//! returns the render settings, the board, the pool and the sensor.

use uwllf_optics::Scene;
use uwllf_render::sensor::{Exposure, Sensor};
use uwllf_render::{Board, ForwardScatter, PathMethod, Pool, RenderSettings};

use crate::error::{Error, Result};
use crate::geometry::GeometryOptions;

/// The fraction of the full well the 99.9th percentile is exposed to under auto exposure.
const AUTO_EXPOSURE_FRACTION: f64 = 0.8;

/// How the sensor's exposure time is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExposureMode {
    /// The 99.9th percentile at 80 % of full well.
    Auto,
    /// The camera's exposure time.
    Fixed,
}

/// The imaging options, as a front reads them (`--resolution`, `--samples`, ...).
#[derive(Debug, Clone)]
pub struct ImagingRequest {
    /// Image size (width, height) [px]; `None`: the camera's.
    pub resolution: Option<(usize, usize)>,
    /// Samples per pixel along each side (1 to 8).
    pub samples: u32,
    /// Width of the mask's background ring around the target [px].
    pub ring_px: u32,
    /// One path integral per sample instead of the interpolated grid.
    pub exact: bool,
    /// The forward-scatter damping B [rad/m]; `None`: no forward-scatter blur.
    pub forward_scatter: Option<f64>,
    /// Shot and read noise, or the exact linear image.
    pub noise: bool,
    /// Bits per sample (8 or 16).
    pub bits: u8,
    /// The cos⁴ fall-off of the image-plane illuminance.
    pub cos4: bool,
    /// Sensor gain [DN per electron]; `None`: the full well maps to the largest DN.
    pub gain: Option<f64>,
    /// How the exposure time is set.
    pub exposure: ExposureMode,
    /// The board and the pool.
    pub geometry: GeometryOptions,
}

impl ImagingRequest {
    /// The options as a run's option record, named as the command line names them
    /// (`--samples`, …), `settings` being what [`imaging`] made of them (the resolution as
    /// resolved): a resume with any of them changed would mix two experiments.
    pub fn record(&self, settings: &RenderSettings) -> Vec<(&'static str, String)> {
        let on_off = |on: bool| if on { "on" } else { "off" }.to_string();
        vec![
            ("--resolution", format!("{}x{}", settings.width, settings.height)),
            ("--samples", self.samples.to_string()),
            ("--exact", self.exact.to_string()),
            ("--noise", on_off(self.noise)),
            ("--bits", self.bits.to_string()),
            ("--exposure", format!("{:?}", self.exposure).to_lowercase()),
            ("--cos4", self.cos4.to_string()),
            ("--gain", self.gain.map_or("default".into(), |v| v.to_string())),
            ("--forward-scatter", self.forward_scatter.map_or("off".into(), |v| v.to_string())),
            ("--ring-px", self.ring_px.to_string()),
        ]
    }
}

/// Everything the renderer needs besides the model.
#[derive(Debug, Clone)]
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

/// `--resolution WxH` as an image size the project makes, or the message that says why not
/// (the check of [`uwllf_render::render::image_size`]).
pub fn resolution(w: usize, h: usize) -> std::result::Result<(u32, u32), String> {
    let side = |v: usize| i64::try_from(v).unwrap_or(i64::MAX);
    uwllf_render::render::image_size(side(w), side(h)).map_err(|why| format!("--resolution {w}x{h} px {why}"))
}

/// The settings of `request` against `scene`, each option checked in the order the command
/// line's messages have always come in (resolution, samples, bits, the surfaces, forward
/// scatter, the sensor).
pub fn imaging(request: &ImagingRequest, scene: &Scene) -> Result<Imaging> {
    let a = request;
    let bad = |m: String| Err(Error::InvalidOption(m));
    let (cw, ch) = scene.camera.resolution_px();
    let (w, h) = a.resolution.unwrap_or((cw as usize, ch as usize));
    if let Err(message) = resolution(w, h) {
        return bad(message);
    }
    if !(1..=8).contains(&a.samples) {
        return bad(format!("--samples must be 1 to 8 a side, got {}", a.samples));
    }
    if !(a.bits == 8 || a.bits == 16) {
        return bad(format!("--bits must be 8 or 16, got {}", a.bits));
    }
    let (board, pool) = a.geometry.surfaces(scene)?;
    let mut settings = RenderSettings::new(w as u32, h as u32);
    settings.samples_per_side = a.samples;
    settings.ring_px = a.ring_px;
    if a.exact {
        settings.path = PathMethod::Exact;
    }
    if let Some(b) = a.forward_scatter {
        if !(b.is_finite() && b > 0.0) {
            return bad(format!("--forward-scatter must be positive and finite, got {b} rad/m"));
        }
        settings.forward_scatter = Some(ForwardScatter { damping_rad_per_m: b });
    }
    let mut sensor = Sensor {
        bits: a.bits,
        noise: a.noise,
        cos4: a.cos4,
        gain_dn_per_e: a.gain,
        exposure: match a.exposure {
            ExposureMode::Auto => Exposure::Auto { fraction: AUTO_EXPOSURE_FRACTION },
            ExposureMode::Fixed => Exposure::Fixed,
        },
        ..Sensor::default()
    };
    sensor.black_level_dn = uwllf_render::sensor::default_black_level_dn(a.bits);
    let sensor = sensor.validated()?;
    Ok(Imaging { settings, board, pool, sensor })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request() -> ImagingRequest {
        ImagingRequest {
            resolution: Some((32, 24)),
            samples: 1,
            ring_px: 12,
            exact: false,
            forward_scatter: None,
            noise: true,
            bits: 16,
            cos4: false,
            gain: None,
            exposure: ExposureMode::Auto,
            geometry: GeometryOptions::default(),
        }
    }

    #[test]
    fn options_out_of_range_are_refused_naming_the_option() {
        let scene = uwllf_scenario::load(None).unwrap().resolved.scene;
        let made = imaging(&request(), &scene).unwrap();
        assert_eq!((made.settings.width, made.settings.height), (32, 24));
        let cases: [(ImagingRequest, &str); 4] = [
            (ImagingRequest { resolution: Some((0, 10)), ..request() }, "--resolution 0x10 px is outside"),
            (ImagingRequest { samples: 9, ..request() }, "--samples must be 1 to 8 a side, got 9"),
            (ImagingRequest { bits: 12, ..request() }, "--bits must be 8 or 16, got 12"),
            (
                ImagingRequest { forward_scatter: Some(f64::NAN), ..request() },
                "--forward-scatter must be positive and finite, got NaN rad/m",
            ),
        ];
        for (r, message) in cases {
            let e = imaging(&r, &scene).unwrap_err();
            assert!(matches!(e, Error::InvalidOption(_)), "{e:?}");
            assert!(e.to_string().starts_with(message), "{e}");
        }
    }
}
