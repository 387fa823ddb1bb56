//! The scenario file format, `schema_version = 1` (TOML; keys carry their units).
//!
//! Every section mirrors a library type of `uwllf-optics` or `uwllf-model`; optional keys have
//! the defaults [`crate::resolve`] fills in, and a quantity that can be given in two units
//! (`divergence_deg` or `divergence_rad`) takes exactly one of them. Unknown keys are errors.

use serde::{Deserialize, Serialize};

/// Fixed-length arrays read exactly: serde's `[T; N]` takes the first `N` values of a longer
/// TOML array and drops the rest, so `position_m = [1, 2, 3, 4, 5, 6]` would pass as
/// `[1, 2, 3]`. These read the whole array and refuse any other length.
mod exact {
    use serde::de::{Deserialize, Deserializer, Error};

    fn array<T, const N: usize, E: Error>(v: Vec<T>) -> Result<[T; N], E> {
        let n = v.len();
        v.try_into().map_err(|_| E::invalid_length(n, &format!("exactly {N} values").as_str()))
    }

    pub fn de<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(
        d: D,
    ) -> Result<[T; N], D::Error> {
        array(Vec::<T>::deserialize(d)?)
    }

    pub fn opt<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(
        d: D,
    ) -> Result<Option<[T; N]>, D::Error> {
        Option::<Vec<T>>::deserialize(d)?.map(array).transpose()
    }
}

/// A number, or a range `[min, max]` that a design must hold over (docs/scenario.md, "Water
/// as a range"); other commands use its centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Uncertain {
    /// One value.
    Value(f64),
    /// `[min, max]`.
    Range([f64; 2]),
}

impl Uncertain {
    /// `(min, max)`; a value is both.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Uncertain::Value(v) => (v, v),
            Uncertain::Range([a, b]) => (a, b),
        }
    }
}

impl<'de> Deserialize<'de> for Uncertain {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Uncertain;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a range [min, max]")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Uncertain, E> {
                Ok(Uncertain::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Uncertain, E> {
                Ok(Uncertain::Value(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Uncertain, E> {
                Ok(Uncertain::Value(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Uncertain, A::Error> {
                let v = Vec::<f64>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))?;
                let n = v.len();
                <[f64; 2]>::try_from(v).map(Uncertain::Range).map_err(|_| {
                    serde::de::Error::invalid_length(n, &"a range [min, max] of exactly 2 values")
                })
            }
        }
        d.deserialize_any(V)
    }
}

/// `phase`: one phase function, or a list a design must hold for (each a Petzold water's name
/// or a table as for one).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PhaseSpec {
    /// One phase function.
    One(PhaseSection),
    /// Several.
    List(Vec<PhaseItem>),
}

/// One phase function of a list.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PhaseItem {
    /// A Petzold water by name (`"coastal"`).
    Name(String),
    /// A table as for a single phase function.
    Table(PhaseSection),
}

impl<'de> Deserialize<'de> for PhaseSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PhaseSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a phase table `{ kind = ... }` or a list of them or of Petzold water names")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<PhaseSpec, A::Error> {
                PhaseSection::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(PhaseSpec::One)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<PhaseSpec, A::Error> {
                let v = Vec::<PhaseItem>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))?;
                if v.is_empty() {
                    return Err(serde::de::Error::invalid_length(0, &"at least one phase function"));
                }
                Ok(PhaseSpec::List(v))
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for PhaseItem {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PhaseItem;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a Petzold water's name or a phase table `{ kind = ... }`")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<PhaseItem, E> {
                Ok(PhaseItem::Name(v.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<PhaseItem, A::Error> {
                PhaseSection::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(PhaseItem::Table)
            }
        }
        d.deserialize_any(V)
    }
}

/// The schema this program reads and writes.
pub const SCHEMA_VERSION: u32 = 1;

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Must be 1.
    pub schema_version: u32,
    /// A short name for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The water.
    pub water: WaterSection,
    /// The camera.
    pub camera: CameraSection,
    /// The target board.
    pub target: TargetSection,
    /// Detection thresholds.
    #[serde(default)]
    pub thresholds: ThresholdsSection,
    /// The detection scan.
    #[serde(default)]
    pub detection: DetectionSection,
    /// Level boundaries.
    #[serde(default)]
    pub levels: LevelsSection,
    /// Model choices.
    #[serde(default)]
    pub model: ModelSection,
    /// The design method's settings (docs/model.md §8).
    #[serde(default)]
    pub design: DesignSection,
    /// A wall ending the line of sight.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backdrop: Option<BackdropSection>,
    /// The light sources (`[[sources]]`).
    pub sources: Vec<SourceSection>,
}

/// `[water]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterSection {
    /// Beam attenuation `c` [1/m] (or `visibility_m`), or a range `[min, max]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_per_m: Option<Uncertain>,
    /// Secchi visibility \[m\]: `c = 3.912 / visibility_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub visibility_m: Option<f64>,
    /// Diffuse attenuation `k` [1/m]; default `c / 2.7`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_per_m: Option<f64>,
    /// Single-scattering albedo `b / c`, or a range `[min, max]`.
    pub albedo: Uncertain,
    /// Reference attenuation for AL [1/m]; default `c`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_ref_per_m: Option<f64>,
    /// The phase function, or a list of them.
    pub phase: PhaseSpec,
}

/// `[water.phase]`, by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PhaseSection {
    /// One of Petzold's shipped tables.
    Petzold {
        /// `clear`, `coastal`, `turbid-harbor` or `average-particle`.
        water: String,
    },
    /// A table from a file: angle \[deg\] and p [1/sr] columns.
    Table {
        /// Path, relative to the scenario file.
        file: String,
        /// Column name; default the second column.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        column: Option<String>,
    },
    /// Henyey–Greenstein of asymmetry `g`.
    HenyeyGreenstein {
        /// Mean cosine, in (−1, 1).
        g: f64,
    },
    /// Fournier–Forand of real refractive index `n` and Junge slope `junge_slope`.
    FournierForand {
        /// Relative refractive index of the particles.
        n: f64,
        /// Junge slope `μ` of the size distribution.
        junge_slope: f64,
    },
}

/// `[camera]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Lens transmittance `τ`.
    pub tau: f64,
    /// Aperture ratio `D/f` (or `f_number`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aperture_ratio: Option<f64>,
    /// f-number `f/D`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_number: Option<f64>,
    /// Sensitivity `E_min` \[lx\].
    pub sensitivity_lx: f64,
    /// Exposure time \[s\]; default 0.04 s (25 frames a second).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exposure_s: Option<f64>,
    /// `[width, height]` \[px\].
    #[serde(deserialize_with = "exact::de")]
    pub resolution_px: [u32; 2],
    /// Diagonal field of view \[deg\] (or the sensor and lens).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fov_diagonal_deg: Option<f64>,
    /// Where `fov_diagonal_deg` holds: `"water"` (behind the flat port, default) or `"air"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fov_medium: Option<String>,
    /// Sensor diagonal \[mm\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_diagonal_mm: Option<f64>,
    /// Focal length \[mm\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub focal_length_mm: Option<f64>,
}

/// `[target]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSection {
    /// Reflectance `ρ`.
    pub reflectance: f64,
    /// Width \[m\].
    pub width_m: f64,
    /// Height \[m\].
    pub height_m: f64,
    /// Range \[m\] on the axis (or `range_al`): the design range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_m: Option<f64>,
    /// Range in AL of `c_ref`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_al: Option<f64>,
}

/// `[thresholds]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdsSection {
    /// `E_th` \[lx\]; default 5 × the camera's sensitivity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_lx: Option<f64>,
    /// `C_th`; default 5 × 0.02 = 0.1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contrast: Option<f64>,
}

/// `[detection]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionSection {
    /// Nearest range \[m\]; default 0.2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub near_range_m: Option<f64>,
    /// Farthest range \[m\] (or `max_range_al`; default 15 AL).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_range_m: Option<f64>,
    /// Farthest range [AL of c_ref].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_range_al: Option<f64>,
    /// Scan step \[m\]; default 0.01.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan_step_m: Option<f64>,
}

/// `[levels]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelsSection {
    /// Upper bounds of LILF, HCLF, RDLF, PPLF \[AL\]; default `[3.5, 5.25, 7, 10]`.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::opt")]
    pub boundaries_al: Option<[f64; 4]>,
}

/// `[model]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// `"duntley"` (default) or `"multiple"` (docs/multiple-scattering.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scattering: Option<String>,
    /// `"hemisphere"` (default) or `"cone"` (docs/model.md §4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spread: Option<String>,
    /// Relative accuracy of the path integrals; default 1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rel_tol: Option<f64>,
    /// Under `duntley`, light on the board by the cosine of its incidence; default false (the
    /// paper's Eq. 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub board_cosine: Option<bool>,
}

/// `[backdrop]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackdropSection {
    /// Range of the wall \[m\] (or `range_al`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_m: Option<f64>,
    /// Range in AL of `c_ref`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_al: Option<f64>,
    /// Reflectance; default 0 (black).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflectance: Option<f64>,
}

/// `[[sources]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceSection {
    /// A name for reports; default `source N`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `LILF`, `HCLF`, `RDLF`, `PPLF` (or `BLF`).
    pub level: String,
    /// `[x, y, z]` \[m\].
    #[serde(deserialize_with = "exact::de")]
    pub position_m: [f64; 3],
    /// `[x, y, z]` \[m\] the beam is aimed at (or `aim_direction`; default the target).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::opt")]
    pub aim_point_m: Option<[f64; 3]>,
    /// `[x, y, z]` direction of the beam.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "exact::opt")]
    pub aim_direction: Option<[f64; 3]>,
    /// Full divergence `φ` \[deg\] (or `divergence_rad`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence_deg: Option<f64>,
    /// Full divergence `φ` \[rad\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence_rad: Option<f64>,
    /// On-axis intensity of one unit \[cd\] (peak, if pulsed).
    pub intensity_cd: f64,
    /// Co-located identical units; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<u32>,
    /// Pulse timing of a pulsed (PPLF) source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pulse: Option<PulseSection>,
}

/// `[sources.pulse]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PulseSection {
    /// Pulse width \[s\].
    pub width_s: f64,
    /// Pulse rate \[Hz\].
    pub rate_hz: f64,
    /// The first pulse starts with the exposure; default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub synchronized: Option<bool>,
}

/// `[design]`: the design method (docs/model.md §8).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSection {
    /// Design range [m] (or `range_al`); default the target's range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_m: Option<f64>,
    /// Design range [AL of c_ref].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_al: Option<f64>,
    /// Name of the source to design; default the first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Sweep: least divergence [rad]; default 0.02.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_min_rad: Option<f64>,
    /// Sweep: largest divergence [rad]; default 0.6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_max_rad: Option<f64>,
    /// Sweep: divergences; default 256.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_steps: Option<usize>,
    /// Sweep: least intensity [cd]; default 1e3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity_min_cd: Option<f64>,
    /// Sweep: largest intensity [cd]; default 1e6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity_max_cd: Option<f64>,
    /// Sweep: intensities (log spaced); default 256.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity_steps: Option<usize>,
    /// `min-flux` (default), `min-intensity` or `max-range`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy: Option<String>,
    /// Intensity budget of `max-range` [cd]; default `intensity_max_cd`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity_budget_cd: Option<f64>,
    /// Least beam width at the design point [m]; default the target's diagonal; 0: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage_width_m: Option<f64>,
    /// The lens light source unit: intensity [cd] (or `lamp_flux_lm` with `lens_efficiency`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit_intensity_cd: Option<f64>,
    /// The unit's lamp flux [lm].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lamp_flux_lm: Option<f64>,
    /// The unit's lens efficiency, in (0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lens_efficiency: Option<f64>,
    /// The unit's divergence [rad].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit_divergence_rad: Option<f64>,
    /// Values of each water quantity given as a range the design samples; default 2 (its ends).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub water_points: Option<usize>,
    /// Units per array; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units_per_array: Option<u32>,
    /// The design must meet this factor times `E_th`; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_margin: Option<f64>,
    /// The design must meet this factor times `C_th`; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contrast_margin: Option<f64>,
}
