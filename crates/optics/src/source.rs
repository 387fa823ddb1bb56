//! Artificial light sources (docs/model.md §3).
//!
//! A source is a point at `position` emitting a cone of full divergence `φ` along its aim,
//! with on-axis intensity `I` and a top-hat profile (`I` inside the cone, 0 outside). It
//! serves one level of the layered light field. A pulsed source (the PPLF's) fires pulses of
//! peak intensity `I`; the camera integrates over its exposure, so the model sees the
//! exposure-averaged intensity `I_eff = I · (light-on time within one exposure) / t_exp`.
//! An array of identical co-located units is one source of the summed intensity.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, positive};
use crate::geometry::{Cone, UnitVec3, Vec3, finite_point};

/// The five levels of the layered light field (paper Section II-A, docs/model.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Level {
    /// Low-energy inhomogeneous light field, [0, 3.5) AL.
    Lilf,
    /// High-energy collimated light field, [3.5, 5.25) AL.
    Hclf,
    /// Remote diffuse light field, [5.25, 7) AL.
    Rdlf,
    /// Pulse power light field, [7, 10) AL.
    Pplf,
    /// Beyond light field, [10, ∞) AL.
    Blf,
}

impl Level {
    /// All levels, nearest first.
    pub const ALL: [Level; 5] = [Level::Lilf, Level::Hclf, Level::Rdlf, Level::Pplf, Level::Blf];

    /// The paper's abbreviation (`"RDLF"`).
    pub fn name(self) -> &'static str {
        match self {
            Level::Lilf => "LILF",
            Level::Hclf => "HCLF",
            Level::Rdlf => "RDLF",
            Level::Pplf => "PPLF",
            Level::Blf => "BLF",
        }
    }

    /// Position in [`Level::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Level {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Level::ALL
            .into_iter()
            .find(|l| l.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown level `{s}`, expected one of LILF, HCLF, RDLF, PPLF, BLF"))
    }
}

/// Where a source points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Aim {
    /// Along a direction (need not be normalised).
    Direction(Vec3),
    /// At a point \[m\] in the camera frame.
    Point(Vec3),
}

/// The timing of a pulsed source (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulse {
    width_s: f64,
    rate_hz: f64,
    synchronized: bool,
}

impl Pulse {
    /// Pulses of `width_s` seconds at `rate_hz`. `synchronized`: the first pulse starts with
    /// the exposure (the PPLF's pulse is timed to the camera's sampling); otherwise the phase
    /// is random and the expected on-time, the duty cycle, is used.
    pub fn new(width_s: f64, rate_hz: f64, synchronized: bool) -> Result<Self, Error> {
        let width_s = positive("pulse_width_s", width_s, "s")?;
        let rate_hz = positive("pulse_rate_hz", rate_hz, "Hz")?;
        if width_s * rate_hz > 1.0 {
            return Err(Error::PulseLongerThanPeriod { width_s, period_s: 1.0 / rate_hz, rate_hz });
        }
        Ok(Pulse { width_s, rate_hz, synchronized })
    }

    /// Pulse width \[s\].
    pub fn width_s(&self) -> f64 {
        self.width_s
    }

    /// Pulse rate \[Hz\].
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Whether the first pulse is timed to the start of the exposure.
    pub fn synchronized(&self) -> bool {
        self.synchronized
    }

    /// Light-on time \[s\] within one exposure of `exposure_s` seconds.
    ///
    /// Synchronized: pulses start at `0, 1/R, 2/R, …`; each full period in the exposure
    /// contributes the width, the last partial period at most its remainder.
    /// Unsynchronized: the expectation over a uniform phase, `R · w · t`.
    pub fn on_time_s(&self, exposure_s: f64) -> f64 {
        if self.synchronized {
            let period = 1.0 / self.rate_hz;
            let full = (exposure_s / period).floor();
            let rest = exposure_s - full * period;
            full * self.width_s + rest.min(self.width_s)
        } else {
            self.rate_hz * self.width_s * exposure_s
        }
    }
}

/// One light source (or a merged array of co-located identical units).
#[derive(Debug, Clone, PartialEq)]
pub struct LightSource {
    name: String,
    level: Level,
    position_m: Vec3,
    aim: Aim,
    aim_direction: UnitVec3,
    divergence_rad: f64,
    unit_intensity_cd: f64,
    units: u32,
    pulse: Option<Pulse>,
}

impl LightSource {
    /// A continuous source at `position_m` aimed by `aim`, of full divergence
    /// `divergence_rad` (φ, in (0, π)) and on-axis intensity `intensity_cd` \[cd\].
    pub fn new(
        name: impl Into<String>,
        level: Level,
        position_m: Vec3,
        aim: Aim,
        divergence_rad: f64,
        intensity_cd: f64,
    ) -> Result<Self, Error> {
        let position_m = finite_point("position_m", position_m)?;
        let aim_direction = match aim {
            Aim::Direction(d) => UnitVec3::new("aim_direction", d)?,
            Aim::Point(p) => {
                let p = finite_point("aim_point_m", p)?;
                UnitVec3::new("aim_point_m", p - position_m)?
            }
        };
        let divergence_rad = crate::error::open_angle_rad("divergence_rad", divergence_rad)?;
        Ok(LightSource {
            name: name.into(),
            level,
            position_m,
            aim,
            aim_direction,
            divergence_rad,
            unit_intensity_cd: positive("intensity_cd", intensity_cd, "cd")?,
            units: 1,
            pulse: None,
        })
    }

    /// The same source as an array of `units` co-located identical units, `intensity_cd`
    /// being each unit's (docs/model.md §3: co-located units merge into one source).
    pub fn with_units(mut self, units: u32) -> Result<Self, Error> {
        if units == 0 {
            return Err(Error::NotPositive { quantity: "units", value: 0.0, unit: "1" });
        }
        self.units = units;
        Ok(self)
    }

    /// The same source, pulsed; `intensity_cd` is then the peak intensity.
    pub fn with_pulse(mut self, pulse: Pulse) -> Self {
        self.pulse = Some(pulse);
        self
    }

    /// A name for reports.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The level this source serves.
    pub fn level(&self) -> Level {
        self.level
    }

    /// Position \[m\].
    pub fn position_m(&self) -> Vec3 {
        self.position_m
    }

    /// The aim as given.
    pub fn aim(&self) -> Aim {
        self.aim
    }

    /// Unit aim direction.
    pub fn aim_direction(&self) -> UnitVec3 {
        self.aim_direction
    }

    /// Full divergence `φ` \[rad\].
    pub fn divergence_rad(&self) -> f64 {
        self.divergence_rad
    }

    /// On-axis (peak, if pulsed) intensity of one unit \[cd\].
    pub fn unit_intensity_cd(&self) -> f64 {
        self.unit_intensity_cd
    }

    /// Number of co-located units.
    pub fn units(&self) -> u32 {
        self.units
    }

    /// Pulse timing, if pulsed.
    pub fn pulse(&self) -> Option<Pulse> {
        self.pulse
    }

    /// On-axis (peak) intensity of all units together \[cd\].
    pub fn intensity_cd(&self) -> f64 {
        self.unit_intensity_cd * f64::from(self.units)
    }

    /// The intensity the camera sees over an exposure of `exposure_s` seconds \[cd\]:
    /// `I_eff = I · on_time / t_exp` for a pulsed source, `I` otherwise (docs/model.md §3).
    pub fn exposure_averaged_intensity_cd(&self, exposure_s: f64) -> f64 {
        match self.pulse {
            Some(p) => self.intensity_cd() * p.on_time_s(exposure_s) / exposure_s,
            None => self.intensity_cd(),
        }
    }

    /// The beam cone.
    pub fn cone(&self) -> Cone {
        Cone::new(self.position_m, self.aim_direction, self.divergence_rad)
    }

    /// A copy with another intensity per unit (used by design sweeps).
    pub fn with_unit_intensity_cd(&self, intensity_cd: f64) -> Result<Self, Error> {
        let mut s = self.clone();
        s.unit_intensity_cd = positive("intensity_cd", intensity_cd, "cd")?;
        Ok(s)
    }

    /// A copy with another divergence (used by design sweeps).
    pub fn with_divergence_rad(&self, divergence_rad: f64) -> Result<Self, Error> {
        LightSource::new(
            self.name.clone(),
            self.level,
            self.position_m,
            self.aim,
            divergence_rad,
            self.unit_intensity_cd,
        )
        .map(|s| LightSource { units: self.units, pulse: self.pulse, ..s })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_source() -> LightSource {
        crate::paper::source(crate::paper::PHI_A_RAD, crate::paper::I_A_CD)
    }

    #[test]
    fn aim_point_gives_direction() {
        let s = paper_source();
        // (−1.35, 0, 5.10) / 5.27565 (by hand: √(1.8225 + 26.01) = 5.275651).
        let d = s.aim_direction().get();
        assert!((d.x + 1.35 / 5.275_651).abs() < 1e-6);
        assert!((d.z - 5.10 / 5.275_651).abs() < 1e-6);
    }

    #[test]
    fn array_of_units_sums_intensity() {
        // Paper Eq. (10): 8 units of 3.28e4 cd give 2.624e5 cd.
        let s = paper_source().with_unit_intensity_cd(3.28e4).unwrap().with_units(8).unwrap();
        assert!((s.intensity_cd() - 2.624e5).abs() < 1e-6);
    }

    #[test]
    fn pulsed_intensity_is_exposure_averaged() {
        // One 1 ms pulse per 40 ms exposure at 25 Hz, synchronized: I_eff = I · 1/40.
        let p = Pulse::new(1e-3, 25.0, true).unwrap();
        let s = paper_source().with_pulse(p);
        assert!((s.exposure_averaged_intensity_cd(0.04) - 2.24e5 / 40.0).abs() < 1e-6);
        // A 10 ms exposure still catches the whole synchronized pulse: I · 1/10.
        assert!((s.exposure_averaged_intensity_cd(0.01) - 2.24e4).abs() < 1e-6);
        // 0.5 ms exposure: the pulse fills it, I_eff = I.
        assert!((s.exposure_averaged_intensity_cd(5e-4) - 2.24e5).abs() < 1e-6);
        // 100 Hz, 2 ms pulses, 25 ms exposure: 2 full periods (4 ms) + min(2 ms, 5 ms) = 6 ms.
        let p = Pulse::new(2e-3, 100.0, true).unwrap();
        assert!((p.on_time_s(0.025) - 6e-3).abs() < 1e-15);
        // Unsynchronized: duty cycle 0.2 of the exposure.
        let p = Pulse::new(2e-3, 100.0, false).unwrap();
        assert!((p.on_time_s(0.025) - 5e-3).abs() < 1e-15);
    }

    #[test]
    fn bad_sources() {
        let at = Vec3::new(1.0, 0.0, 0.0);
        let e = LightSource::new("x", Level::Lilf, at, Aim::Point(at), 0.1, 1.0).unwrap_err();
        assert!(matches!(e, Error::ZeroDirection { quantity: "aim_point_m", .. }));
        for phi in [0.0, -0.1, std::f64::consts::PI, f64::NAN] {
            let e = LightSource::new("x", Level::Lilf, at, Aim::Direction(Vec3::Z), phi, 1.0);
            assert!(
                matches!(e, Err(Error::OutOfRange(crate::OutOfRange { quantity: "divergence_rad", .. }))),
                "{phi}"
            );
        }
        let e = LightSource::new("x", Level::Lilf, at, Aim::Direction(Vec3::Z), 0.1, -5.0);
        assert_eq!(e.unwrap_err().to_string(), "intensity_cd must be positive and finite, got -5 cd");
        assert!(Pulse::new(0.02, 100.0, true).is_err());
    }

    #[test]
    fn levels_parse() {
        assert_eq!("rdlf".parse::<Level>().unwrap(), Level::Rdlf);
        assert!("XYZ".parse::<Level>().is_err());
    }
}
