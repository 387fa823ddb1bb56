//! From a scenario file to the library's scene and model options, with every default filled
//! in and every value checked; errors name the key, the value and its unit.

use uwllf_model::{DetectionSettings, Levels, Model, ModelOptions, Spread, Thresholds};
use uwllf_optics::camera::N_WATER;
use uwllf_optics::{
    Aim, Backdrop, Camera, FieldOfView, FournierForand, HenyeyGreenstein, Level, LightSource, PetzoldWater,
    Phase, Pulse, Scene, Tabulated, Target, Vec3, Water,
};

use crate::error::KeyPath;
use crate::file::{PhaseItem, PhaseSection, PhaseSpec, SCHEMA_VERSION, ScenarioFile};
use uwllf_design::{Coverage, Interval, Margins, Policy, SweepBounds, Unit, WaterRange};

/// Default exposure \[s\]: 25 frames a second.
pub const DEFAULT_EXPOSURE_S: f64 = 0.04;
/// Default nearest range \[m\] (the experiment's, docs/model.md §7).
pub const DEFAULT_NEAR_RANGE_M: f64 = 0.2;
/// Default farthest range [AL of c_ref].
pub const DEFAULT_MAX_RANGE_AL: f64 = 15.0;
/// Default scan step \[m\].
pub const DEFAULT_SCAN_STEP_M: f64 = 0.01;
/// Default threshold margin (the paper's five-fold).
pub const DEFAULT_MARGIN: f64 = uwllf_model::detection::PAPER_MARGIN;

/// A problem with one key, before the file and line are attached.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyError {
    /// The key.
    pub key: KeyPath,
    /// What is wrong.
    pub message: String,
    /// The value refused, as the message shows it, where one value is at fault.
    pub value: Option<String>,
    /// Its unit (`1` for a pure number), where the value is a quantity.
    pub unit: Option<&'static str>,
}

impl KeyError {
    /// This error naming the value it refused, `value` of `unit` (`""` or `"1"`: a pure
    /// number), as fields beside the message.
    fn refusing(mut self, value: impl Into<String>, unit: &'static str) -> Self {
        self.value = Some(value.into());
        // A unit with a gloss (`m (as a range)`) is its first word.
        self.unit = Some(unit.split_whitespace().next().unwrap_or("1"));
        self
    }
}

fn err(key: KeyPath, message: impl Into<String>) -> KeyError {
    KeyError { key, message: message.into(), value: None, unit: None }
}

/// A library error at the table `at`, keyed by the quantity it names.
fn lib(at: &KeyPath, e: uwllf_optics::Error) -> KeyError {
    use uwllf_optics::Error as E;
    let quantity = match &e {
        E::NotPositive { quantity, .. }
        | E::Negative { quantity, .. }
        | E::OutOfRange(uwllf_optics::OutOfRange { quantity, .. })
        | E::NonFiniteVector { quantity, .. }
        | E::ZeroDirection { quantity, .. } => Some(*quantity),
        E::PulseLongerThanPeriod { .. } => Some("pulse_width_s"),
        _ => None,
    };
    let key = match quantity {
        Some("width_px" | "height_px") => at.key("resolution_px"),
        Some("pulse_width_s") => at.key("pulse").key("width_s"),
        Some("pulse_rate_hz") => at.key("pulse").key("rate_hz"),
        Some(q) => at.key(q),
        None => at.clone(),
    };
    named(key, e.to_string(), e.given())
}

/// A library's error (optics, model, design, phase) at `key`, with the value and unit it
/// names as fields.
fn named(key: KeyPath, message: String, given: Option<(String, &'static str)>) -> KeyError {
    match given {
        Some((value, unit)) => err(key, message).refusing(value, unit),
        None => err(key, message),
    }
}

fn one_of<T: Copy>(
    at: &KeyPath,
    a: (&'static str, Option<T>),
    b: (&'static str, Option<T>),
) -> Result<Option<Result<T, T>>, KeyError> {
    match (a.1, b.1) {
        (Some(_), Some(_)) => Err(err(at.clone(), format!("give either `{}` or `{}`, not both", a.0, b.0))),
        (Some(x), None) => Ok(Some(Ok(x))),
        (None, Some(y)) => Ok(Some(Err(y))),
        (None, None) => Ok(None),
    }
}

fn positive(at: KeyPath, v: f64, unit: &'static str) -> Result<f64, KeyError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else if v.is_nan() {
        Err(nan(at, unit))
    } else {
        Err(err(at, format!("must be positive and finite, got {}{}", g(v), suffix(unit)))
            .refusing(g(v), unit))
    }
}

/// The bounds every scenario number is held to; docs/scenario.md ("Bounds") gives the reason
/// for each. Beyond them a value describes no water, lamp or camera, and the integrals behind
/// the model lose their accuracy or their speed.
pub mod bounds {
    /// Beam attenuation `c` (and `c_ref`) [1/m]: from below pure water's own attenuation in
    /// the visible to thicker than harbour mud.
    pub const C_PER_M: (f64, f64) = (1e-3, 100.0);
    /// Largest range (target, backdrop, scan, design) \[m\]: the model's own limit.
    pub const RANGE_M: f64 = uwllf_model::model::MAX_RANGE_M;
    /// Least range (the nearest scan range, the target) \[m\].
    pub const MIN_RANGE_M: f64 = 1e-3;
    /// Largest |x|, |y| or |z| of a source's position or aim point \[m\].
    pub const POSITION_M: f64 = 1e3;
    /// Target width and height \[m\].
    pub const SIZE_M: (f64, f64) = (1e-3, 100.0);
    /// A source's (one unit's) on-axis intensity, and the design's intensities \[cd\].
    pub const INTENSITY_CD: f64 = 1e12;
    /// Full divergence of a beam \[rad\]: [least, π).
    pub const MIN_DIVERGENCE_RAD: f64 = 1e-4;
    /// Co-located units of a source, units per array.
    pub const UNITS: u32 = 10_000;
    /// `rel_tol` of the path integrals.
    pub const REL_TOL: (f64, f64) = (1e-12, 1e-3);
    /// Characters of a name (scenario, source, design source, phase column).
    pub const NAME_CHARS: usize = 256;
    /// Characters of the description.
    pub const DESCRIPTION_CHARS: usize = 4096;
    /// Points of the detection scan.
    pub const SCAN_POINTS: f64 = 1e6;
    /// Exposure \[s\].
    pub const EXPOSURE_S: (f64, f64) = (1e-9, 3600.0);
    /// Camera sensitivity and the energy threshold \[lx\].
    pub const ILLUMINANCE_LX: (f64, f64) = (1e-12, 1e6);
    /// Contrast threshold.
    pub const CONTRAST: (f64, f64) = (1e-6, 1e6);
    /// Aperture ratio `D/f` (f-number 0.5 to 1000).
    pub const APERTURE_RATIO: (f64, f64) = (1e-3, 2.0);
    /// Pixels a side (the renderer's limit).
    pub const RESOLUTION_PX: u32 = 8192;
    /// Sensor diagonal \[mm\].
    pub const SENSOR_MM: (f64, f64) = (0.1, 1000.0);
    /// Focal length \[mm\].
    pub const FOCAL_MM: (f64, f64) = (0.1, 10_000.0);
    /// Largest |g| of Henyey–Greenstein.
    pub const HG_G: f64 = 0.999;
    /// Pulse width \[s\].
    pub const PULSE_WIDTH_S: (f64, f64) = (1e-12, 3600.0);
    /// Pulse rate \[Hz\].
    pub const PULSE_RATE_HZ: (f64, f64) = (1e-6, 1e12);
    /// Level boundaries \[AL\].
    pub const LEVEL_AL: f64 = 1e3;
    /// Lamp flux of the design's unit \[lm\].
    pub const LAMP_FLUX_LM: f64 = 1e9;
    /// Coverage width \[m\].
    pub const COVERAGE_M: f64 = 1e3;
}

/// A number for a message: plain in [1e-3, 1e6), else in exponent form (`1e12`, `5e-324`).
fn g(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn suffix(unit: &str) -> String {
    uwllf_optics::units::unit_suffix(unit)
}

/// A NaN where a number of `unit` belongs.
fn nan(at: KeyPath, unit: &'static str) -> KeyError {
    err(at, format!("must be a finite number, got NaN{}", suffix(unit))).refusing("NaN", unit)
}

/// `v` in the closed interval [`lo`, `hi`] of `unit`.
fn within(at: KeyPath, v: f64, (lo, hi): (f64, f64), unit: &'static str) -> Result<f64, KeyError> {
    if v.is_nan() {
        Err(nan(at, unit))
    } else if v >= lo && v <= hi {
        Ok(v)
    } else {
        let u = suffix(unit);
        Err(err(at, format!("must lie in [{}, {}]{u}, got {}{u}", g(lo), g(hi), g(v))).refusing(g(v), unit))
    }
}

/// A full divergence \[rad\] in [`bounds::MIN_DIVERGENCE_RAD`, π).
fn divergence(at: KeyPath, rad: f64, given_deg: Option<f64>) -> Result<f64, KeyError> {
    let lo = bounds::MIN_DIVERGENCE_RAD;
    if rad.is_nan() {
        return Err(nan(at, if given_deg.is_some() { "deg" } else { "rad" }));
    }
    if rad >= lo && rad < std::f64::consts::PI {
        return Ok(rad);
    }
    Err(match given_deg {
        Some(deg) => err(at, format!("must lie in [{:.4}, 180) deg, got {} deg", lo.to_degrees(), g(deg)))
            .refusing(g(deg), "deg"),
        None => {
            err(at, format!("must lie in [{}, π) rad, got {} rad", g(lo), g(rad))).refusing(g(rad), "rad")
        }
    })
}

/// A point \[m\] within ±[`bounds::POSITION_M`] on each axis.
fn point(at: KeyPath, p: [f64; 3]) -> Result<[f64; 3], KeyError> {
    let max = bounds::POSITION_M;
    if p.iter().all(|v| v.is_finite() && v.abs() <= max) {
        Ok(p)
    } else {
        let [x, y, z] = p.map(g);
        Err(err(at, format!("must lie within ±{max} m on each axis, got ({x}, {y}, {z}) m"))
            .refusing(format!("({x}, {y}, {z})"), "m"))
    }
}

/// A name: at most `max` characters and no control characters (names reach terminals,
/// reports and file names); `allow_newlines` for free text.
fn text(at: KeyPath, s: &str, max: usize, allow_newlines: bool) -> Result<(), KeyError> {
    let n = s.chars().count();
    if n > max {
        return Err(err(at, format!("has {n} characters, more than the limit of {max}")));
    }
    if let Some((i, c)) =
        s.chars().enumerate().find(|(_, c)| c.is_control() && !(allow_newlines && matches!(c, '\n' | '\t')))
    {
        return Err(err(
            at,
            format!(
                "holds the control character U+{:04X} at character {}: names are printed to terminals and reports",
                c as u32,
                i + 1
            ),
        ));
    }
    Ok(())
}

/// A count in [`lo`, `hi`].
fn count<T: Into<u64> + Copy>(at: KeyPath, v: T, lo: u64, hi: u64) -> Result<T, KeyError> {
    let n: u64 = v.into();
    if (lo..=hi).contains(&n) {
        Ok(v)
    } else {
        Err(err(at, format!("must lie in {lo} to {hi}, got {n}")).refusing(n.to_string(), "1"))
    }
}

fn open_deg(at: KeyPath, deg: f64, max_deg: f64) -> Result<f64, KeyError> {
    if deg.is_finite() && deg > 0.0 && deg < max_deg {
        Ok(deg.to_radians())
    } else {
        Err(err(at, format!("must lie in (0, {max_deg:.2}) deg, got {deg} deg"))
            .refusing(deg.to_string(), "deg"))
    }
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

/// A scenario ready to run: the scene, the model options, the model, and the file with
/// every default filled in.
#[derive(Debug, Clone)]
pub struct Resolved {
    /// The scenario's name.
    pub name: String,
    /// The scene.
    pub scene: Scene,
    /// The model options.
    pub options: ModelOptions,
    /// The input with every default written out (what `scenario show` prints).
    pub filled: ScenarioFile,
    /// The design method's settings.
    pub design: DesignSettings,
    /// The waters a design must hold in; `scene.water` is its centre (the nominal water).
    pub water_range: WaterRange,
    /// What is allowed but likely a mistake (a source behind the camera, aimed away from the
    /// target): the key and the message.
    pub warnings: Vec<(KeyPath, String)>,
}

/// The resolved `[design]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSettings {
    /// Design range [m].
    pub range_m: f64,
    /// Index of the source to design.
    pub source_index: usize,
    /// Sweep bounds.
    pub bounds: SweepBounds,
    /// Selection policy.
    pub policy: Policy,
    /// Coverage constraint.
    pub coverage: Option<Coverage>,
    /// The lens light source unit, if given.
    pub unit: Option<Unit>,
    /// Units per array.
    pub units_per_array: u32,
    /// Margins on the thresholds the design must meet.
    pub margins: Margins,
    /// Values the design takes of each water quantity given as a range.
    pub water_points: usize,
}

impl Resolved {
    /// The model of the scene under the options (checked when resolving, so it builds).
    pub fn model(&self) -> Result<Model, uwllf_model::Error> {
        Model::new(self.scene.clone(), self.options)
    }
}

/// Resolves `file`; a phase table's path is taken relative to `base_dir`.
pub fn resolve(file: &ScenarioFile, base_dir: &std::path::Path) -> Result<Resolved, KeyError> {
    let mut filled = file.clone();
    if file.schema_version != SCHEMA_VERSION {
        return Err(err(
            KeyPath::of(&["schema_version"]),
            format!(
                "unsupported schema_version {}, this program reads {SCHEMA_VERSION}",
                file.schema_version
            ),
        ));
    }

    if let Some(n) = &file.name {
        text(KeyPath::of(&["name"]), n, bounds::NAME_CHARS, false)?;
    }
    if let Some(d) = &file.description {
        text(KeyPath::of(&["description"]), d, bounds::DESCRIPTION_CHARS, true)?;
    }

    // [water]: c, albedo and the phase function may each be a range (or a list): the scene's
    // water is its centre, the design samples the whole (docs/scenario.md, "Water as a range").
    let at = KeyPath::of(&["water"]);
    let w = &file.water;
    let phases = resolve_phases(&w.phase, &at.key("phase"), base_dir)?;
    let phase = phases[0].1.clone();
    let visibility = w.visibility_m.map(crate::file::Uncertain::Value);
    let c_range = match one_of(&at, ("c_per_m", w.c_per_m), ("visibility_m", visibility))? {
        Some(Ok(u)) => {
            let (lo, hi) = u.bounds();
            let lo = within(at.key("c_per_m"), lo, bounds::C_PER_M, "1/m")?;
            let hi = within(at.key("c_per_m"), hi, bounds::C_PER_M, "1/m")?;
            ordered(at.key("c_per_m"), lo, hi, "1/m")?
        }
        Some(Err(v)) => {
            let v = v.bounds().0;
            let (lo, hi) = bounds::C_PER_M;
            let s = uwllf_optics::units::SECCHI_CONSTANT;
            within(at.key("visibility_m"), v, (s / hi, s / lo), "m")?;
            let c =
                uwllf_optics::units::attenuation_from_visibility_m(positive(at.key("visibility_m"), v, "m")?);
            (c, c)
        }
        None => return Err(err(at, "missing `c_per_m` or `visibility_m`")),
    };
    let c = centre(c_range);
    let k = match w.k_per_m {
        None => c * uwllf_optics::water::DEFAULT_K_OVER_C,
        Some(k) if k.is_nan() => return Err(nan(at.key("k_per_m"), "1/m")),
        Some(k) if k > 0.0 && k <= c_range.0 => k,
        Some(k) => {
            return Err(err(
                at.key("k_per_m"),
                format!(
                    "must lie in (0, c] = (0, {}] 1/m{}, got {} 1/m: light spread out of the beam is \
                     attenuated no faster than the beam itself (docs/scenario.md)",
                    g(c_range.0),
                    if c_range.0 < c_range.1 { " (the least c of the range)" } else { "" },
                    g(k)
                ),
            )
            .refusing(g(k), "1/m"));
        }
    };
    let (a_lo, a_hi) = w.albedo.bounds();
    for a in [a_lo, a_hi] {
        if !(0.0..1.0).contains(&a) {
            return Err(err(
                at.key("albedo"),
                if a.is_nan() {
                    "must be a finite number, got NaN".to_string()
                } else {
                    format!("must lie in [0, 1), got {}: every water absorbs some light", g(a))
                },
            )
            .refusing(g(a), "1"));
        }
    }
    let albedo_range = ordered(at.key("albedo"), a_lo, a_hi, "")?;
    let albedo = centre(albedo_range);
    let water = Water::new(c, k, albedo, phase).map_err(|e| lib(&at, e))?;
    let c_ref = within(at.key("c_ref_per_m"), w.c_ref_per_m.unwrap_or(c), bounds::C_PER_M, "1/m")?;
    let water = water.with_reference_attenuation(c_ref).map_err(|e| lib(&at, e))?;
    // With a range of c and no k given, k is c / 2.7 in each sampled water: writing the
    // centre's k out would pin it.
    if w.k_per_m.is_some() || c_range.0 == c_range.1 {
        filled.water.k_per_m = Some(k);
    }
    filled.water.c_ref_per_m = Some(c_ref);
    let mut water_warnings = Vec::new();
    for (key, (lo, hi), mid, unit) in [("c_per_m", c_range, c, " 1/m"), ("albedo", albedo_range, albedo, "")]
    {
        if lo < hi {
            water_warnings.push((
                at.key(key),
                format!(
                    "a range [{}, {}]{unit}: `uwllf design` holds over all of it; the other commands use its centre, {}{unit}",
                    g(lo),
                    g(hi),
                    g(mid)
                ),
            ));
        }
    }
    if phases.len() > 1 {
        water_warnings.push((
            at.key("phase"),
            format!(
                "a list of {} phase functions: `uwllf design` holds for each; the other commands use the first, {}",
                phases.len(),
                phases[0].0
            ),
        ));
    }

    // [camera]
    let at = KeyPath::of(&["camera"]);
    let cam = &file.camera;
    let aperture_ratio =
        match one_of(&at, ("aperture_ratio", cam.aperture_ratio), ("f_number", cam.f_number))? {
            Some(Ok(r)) => within(at.key("aperture_ratio"), r, bounds::APERTURE_RATIO, "")?,
            Some(Err(n)) => {
                let (lo, hi) = bounds::APERTURE_RATIO;
                1.0 / within(at.key("f_number"), n, (1.0 / hi, 1.0 / lo), "")?
            }
            None => return Err(err(at, "missing `aperture_ratio` (D/f) or `f_number`")),
        };
    let fov = match (cam.fov_diagonal_deg, cam.sensor_diagonal_mm, cam.focal_length_mm) {
        (Some(deg), None, None) => match cam.fov_medium.as_deref().unwrap_or("water") {
            "water" => {
                // Beyond 2 asin(1 / n) no flat-port camera sees.
                let max = (2.0 * (1.0 / N_WATER).asin()).to_degrees();
                FieldOfView::DiagonalInWater(open_deg(at.key("fov_diagonal_deg"), deg, max)?)
            }
            "air" => FieldOfView::DiagonalInAir(open_deg(at.key("fov_diagonal_deg"), deg, 180.0)?),
            other => {
                return Err(err(
                    at.key("fov_medium"),
                    format!("unknown medium `{other}`, expected `water` or `air`"),
                ));
            }
        },
        (None, Some(d), Some(f)) => FieldOfView::Lens {
            sensor_diagonal_m: within(at.key("sensor_diagonal_mm"), d, bounds::SENSOR_MM, "mm")? * 1e-3,
            focal_length_m: within(at.key("focal_length_mm"), f, bounds::FOCAL_MM, "mm")? * 1e-3,
        },
        _ => {
            return Err(err(
                at,
                "give either `fov_diagonal_deg` (with `fov_medium`) or both `sensor_diagonal_mm` and `focal_length_mm`",
            ));
        }
    };
    let exposure_s =
        within(at.key("exposure_s"), cam.exposure_s.unwrap_or(DEFAULT_EXPOSURE_S), bounds::EXPOSURE_S, "s")?;
    within(at.key("sensitivity_lx"), cam.sensitivity_lx, bounds::ILLUMINANCE_LX, "lx")?;
    for side in cam.resolution_px {
        count(at.key("resolution_px"), side, 1, bounds::RESOLUTION_PX.into())?;
    }
    let camera = Camera::new(
        cam.tau,
        aperture_ratio,
        cam.sensitivity_lx,
        exposure_s,
        (cam.resolution_px[0], cam.resolution_px[1]),
        fov,
    )
    .map_err(|e| lib(&at, e))?;
    filled.camera.exposure_s = Some(exposure_s);
    if cam.fov_diagonal_deg.is_some() {
        filled.camera.fov_medium = Some(cam.fov_medium.clone().unwrap_or_else(|| "water".into()));
    }

    // [target]
    let at = KeyPath::of(&["target"]);
    let t = &file.target;
    let range_m = match one_of(&at, ("range_m", t.range_m), ("range_al", t.range_al))? {
        Some(Ok(m)) => within(at.key("range_m"), m, (bounds::MIN_RANGE_M, bounds::RANGE_M), "m")?,
        Some(Err(al)) => {
            let m = water.range_m(positive(at.key("range_al"), al, "AL")?);
            within(at.key("range_al"), m, (bounds::MIN_RANGE_M, bounds::RANGE_M), "m (as a range)")?
        }
        None => return Err(err(at, "missing `range_m` or `range_al` (the design range)")),
    };
    within(at.key("width_m"), t.width_m, bounds::SIZE_M, "m")?;
    within(at.key("height_m"), t.height_m, bounds::SIZE_M, "m")?;
    let target = Target::new(t.reflectance, t.width_m, t.height_m, range_m).map_err(|e| {
        let mut k = lib(&at, e);
        if t.range_al.is_some() && k.key == at.key("range_m") {
            k.key = at.key("range_al");
        }
        k
    })?;

    // [thresholds]
    let at = KeyPath::of(&["thresholds"]);
    let energy_lx = file.thresholds.energy_lx.unwrap_or(camera.sensitivity_lx() * DEFAULT_MARGIN);
    let contrast =
        file.thresholds.contrast.unwrap_or(uwllf_model::detection::EYE_CONTRAST_LIMIT * DEFAULT_MARGIN);
    let thresholds = Thresholds::new(
        within(at.key("energy_lx"), energy_lx, bounds::ILLUMINANCE_LX, "lx")?,
        within(at.key("contrast"), contrast, bounds::CONTRAST, "")?,
    )
    .map_err(|e| named(at.clone(), e.to_string(), e.given()))?;
    filled.thresholds.energy_lx = Some(energy_lx);
    filled.thresholds.contrast = Some(contrast);

    // [detection]
    let at = KeyPath::of(&["detection"]);
    let d = &file.detection;
    let ranges = (bounds::MIN_RANGE_M, bounds::RANGE_M);
    let near = within(at.key("near_range_m"), d.near_range_m.unwrap_or(DEFAULT_NEAR_RANGE_M), ranges, "m")?;
    let in_al = |key: &'static str, al: f64| -> Result<f64, KeyError> {
        let m = water.range_m(positive(at.key(key), al, "AL")?);
        if m > bounds::RANGE_M {
            return Err(err(
                at.key(key),
                format!(
                    "{} AL of c_ref is {} m, beyond the model's limit of {} m; give `max_range_m`",
                    g(al),
                    g(m),
                    bounds::RANGE_M
                ),
            ));
        }
        Ok(m)
    };
    let max = match one_of(&at, ("max_range_m", d.max_range_m), ("max_range_al", d.max_range_al))? {
        Some(Ok(m)) => within(at.key("max_range_m"), m, ranges, "m")?,
        Some(Err(al)) => in_al("max_range_al", al)?,
        None => {
            filled.detection.max_range_al = Some(DEFAULT_MAX_RANGE_AL);
            in_al("max_range_al", DEFAULT_MAX_RANGE_AL)?
        }
    };
    if max <= near {
        return Err(err(
            at.key(if d.max_range_al.is_some() || d.max_range_m.is_none() {
                "max_range_al"
            } else {
                "max_range_m"
            }),
            format!(
                "the scan from {} m to {} m is empty: the far end must lie beyond near_range_m",
                g(near),
                g(max)
            ),
        ));
    }
    let step = positive(at.key("scan_step_m"), d.scan_step_m.unwrap_or(DEFAULT_SCAN_STEP_M), "m")?;
    let points = ((max - near) / step).ceil() + 1.0;
    if points > bounds::SCAN_POINTS {
        return Err(err(
            at.key("scan_step_m"),
            format!(
                "{} m gives {} scan points from {} m to {} m, more than the limit of {}; the step must be at least {} m",
                g(step),
                g(points),
                g(near),
                g(max),
                bounds::SCAN_POINTS,
                g((max - near) / (bounds::SCAN_POINTS - 1.0))
            ),
        ));
    }
    let detection =
        DetectionSettings::new(near, max, step).map_err(|e| named(at.clone(), e.to_string(), e.given()))?;
    filled.detection.near_range_m = Some(near);
    filled.detection.scan_step_m = Some(step);

    // [levels], [model]
    let levels = match file.levels.boundaries_al {
        Some(b) => {
            for v in b {
                within(KeyPath::of(&["levels", "boundaries_al"]), v, (0.0, bounds::LEVEL_AL), "AL")?;
            }
            Levels::new(b)
                .map_err(|e| named(KeyPath::of(&["levels", "boundaries_al"]), e.to_string(), e.given()))?
        }
        None => Levels::default(),
    };
    filled.levels.boundaries_al = Some(levels.boundaries_al());
    let at = KeyPath::of(&["model"]);
    let spread = match file.model.spread.as_deref().unwrap_or("hemisphere") {
        "hemisphere" => Spread::Hemisphere,
        "cone" => Spread::Cone,
        other => {
            return Err(err(
                at.key("spread"),
                format!("unknown spread `{other}`, expected `hemisphere` or `cone`"),
            ));
        }
    };
    let scattering: uwllf_model::Scattering =
        file.model.scattering.as_deref().unwrap_or("multiple").parse().map_err(|e: String| {
            let given = file.model.scattering.as_deref().unwrap_or_default();
            err(at.key("scattering"), e).refusing(given, "1")
        })?;
    filled.model.scattering = Some(scattering.name().to_string());
    let rel_tol = file.model.rel_tol.unwrap_or(uwllf_model::model::DEFAULT_REL_TOL);
    within(at.key("rel_tol"), rel_tol, bounds::REL_TOL, "")?;
    filled.model.spread = Some(spread.name().to_string());
    filled.model.rel_tol = Some(rel_tol);

    // [backdrop]
    let backdrop = match &file.backdrop {
        None => None,
        Some(b) => {
            let at = KeyPath::of(&["backdrop"]);
            let range = match one_of(&at, ("range_m", b.range_m), ("range_al", b.range_al))? {
                Some(Ok(m)) => within(at.key("range_m"), m, (bounds::MIN_RANGE_M, bounds::RANGE_M), "m")?,
                Some(Err(al)) => {
                    let m = water.range_m(positive(at.key("range_al"), al, "AL")?);
                    within(at.key("range_al"), m, (bounds::MIN_RANGE_M, bounds::RANGE_M), "m (as a range)")?
                }
                None => return Err(err(at, "missing `range_m` or `range_al`")),
            };
            let reflectance = b.reflectance.unwrap_or(0.0);
            if let Some(fb) = filled.backdrop.as_mut() {
                fb.reflectance = Some(reflectance);
            }
            if range <= range_m {
                return Err(err(
                    at.key("range_m"),
                    format!("backdrop at {range} m must be beyond the target at {range_m} m"),
                ));
            }
            Some(Backdrop::new(range, reflectance).map_err(|e| lib(&at, e))?)
        }
    };

    // [[sources]]
    if file.sources.is_empty() {
        return Err(err(KeyPath::of(&["sources"]), "a scenario needs at least one [[sources]] entry"));
    }
    let mut sources = Vec::with_capacity(file.sources.len());
    let mut warnings = water_warnings;
    for (i, s) in file.sources.iter().enumerate() {
        let at = KeyPath::of(&["sources"]).index(i);
        if let Some(n) = &s.name {
            text(at.key("name"), n, bounds::NAME_CHARS, false)?;
        }
        let name = s.name.clone().unwrap_or_else(|| format!("source {}", i + 1));
        let position = point(at.key("position_m"), s.position_m)?;
        if !(s.intensity_cd > 0.0 && s.intensity_cd <= bounds::INTENSITY_CD) {
            return Err(if s.intensity_cd.is_nan() {
                nan(at.key("intensity_cd"), "cd")
            } else {
                err(
                    at.key("intensity_cd"),
                    format!("must lie in (0, {}] cd, got {} cd", g(bounds::INTENSITY_CD), g(s.intensity_cd)),
                )
                .refusing(g(s.intensity_cd), "cd")
            });
        }
        let level: Level =
            s.level.parse().map_err(|m: String| err(at.key("level"), m).refusing(s.level.as_str(), "1"))?;
        let aim = match one_of(&at, ("aim_point_m", s.aim_point_m), ("aim_direction", s.aim_direction))? {
            Some(Ok(p)) => Aim::Point(vec3(point(at.key("aim_point_m"), p)?)),
            Some(Err(d)) => {
                let n = vec3(d).length();
                if !(d.iter().all(|v| v.is_finite()) && n > 1e-9 && n < 1e9) {
                    let [x, y, z] = d.map(g);
                    return Err(err(
                        at.key("aim_direction"),
                        format!("must be a finite direction of length 1e-9 to 1e9, got ({x}, {y}, {z})"),
                    ));
                }
                Aim::Direction(vec3(d))
            }
            None => {
                // docs/model.md §3: by default a source is aimed at the design point on the camera axis.
                filled.sources[i].aim_point_m = Some([0.0, 0.0, range_m]);
                Aim::Point(Vec3::new(0.0, 0.0, range_m))
            }
        };
        let phi =
            match one_of(&at, ("divergence_deg", s.divergence_deg), ("divergence_rad", s.divergence_rad))? {
                Some(Ok(deg)) => divergence(at.key("divergence_deg"), deg.to_radians(), Some(deg))?,
                Some(Err(rad)) => divergence(at.key("divergence_rad"), rad, None)?,
                None => return Err(err(at, "missing `divergence_deg` or `divergence_rad`")),
            };
        if matches!(aim, Aim::Point(p) if p == vec3(s.position_m)) {
            let [x, y, z] = s.position_m;
            return Err(err(
                at.key("aim_point_m"),
                format!(
                    "aim point ({x}, {y}, {z}) m{} is the source's own position_m: the beam has no direction",
                    if s.aim_point_m.is_none() { " (the default: the target)" } else { "" }
                ),
            ));
        }
        let mut source = LightSource::new(name.clone(), level, vec3(s.position_m), aim, phi, s.intensity_cd)
            .map_err(|e| lib(&at, e))?;
        let units = count(at.key("units"), s.units.unwrap_or(1), 1, bounds::UNITS.into())?;
        source = source.with_units(units).map_err(|e| lib(&at, e))?;
        if let Some(p) = &s.pulse {
            within(at.key("pulse").key("width_s"), p.width_s, bounds::PULSE_WIDTH_S, "s")?;
            within(at.key("pulse").key("rate_hz"), p.rate_hz, bounds::PULSE_RATE_HZ, "Hz")?;
            let synchronized = p.synchronized.unwrap_or(true);
            let pulse = Pulse::new(p.width_s, p.rate_hz, synchronized).map_err(|e| lib(&at, e))?;
            source = source.with_pulse(pulse);
            if let Some(fp) = filled.sources[i].pulse.as_mut() {
                fp.synchronized = Some(synchronized);
            }
        }
        warnings.extend(source_warnings(&at, position, &source, range_m));
        filled.sources[i].name = Some(name);
        filled.sources[i].units = Some(units);
        sources.push(source);
    }

    let design = resolve_design(file, &mut filled, &water, &target, &sources)?;
    let water_range = WaterRange {
        c_per_m: Interval::point(c_range.0),
        albedo: Interval::point(albedo_range.0),
        k_per_m: w.k_per_m,
        c_ref_per_m: c_ref,
        phases,
        points_per_axis: design.water_points,
    };
    // Ordered and finite, so these cannot fail.
    let water_range = WaterRange {
        c_per_m: Interval::new("c_per_m", c_range.0, c_range.1, "1/m").unwrap_or(water_range.c_per_m),
        albedo: Interval::new("albedo", albedo_range.0, albedo_range.1, "").unwrap_or(water_range.albedo),
        ..water_range
    };
    let scene = Scene { water, camera, target, sources, backdrop };
    let board_cosine = file.model.board_cosine.unwrap_or(false);
    filled.model.board_cosine = Some(board_cosine);
    let options =
        ModelOptions { scattering, spread, levels, thresholds, detection, rel_tol, board_cosine, pool: None };
    let resolved = Resolved {
        name: file.name.clone().unwrap_or_else(|| "unnamed scenario".into()),
        scene,
        options,
        filled,
        design,
        water_range,
        warnings,
    };
    check_geometry(&resolved)?;
    Ok(resolved)
}

/// Warnings about a source at `position` \[m\] for a target at `range_m` \[m\] on the axis.
fn source_warnings(
    at: &KeyPath,
    position: [f64; 3],
    source: &LightSource,
    range_m: f64,
) -> Vec<(KeyPath, String)> {
    let mut out = Vec::new();
    let [x, y, z] = position.map(g);
    if position[2] < 0.0 {
        out.push((
            at.key("position_m"),
            format!(
                "({x}, {y}, {z}) m is behind the camera (z < 0): its light reaches the scene only past \
                 the camera's plane; check the sign of z"
            ),
        ));
    }
    let to_target = Vec3::new(0.0, 0.0, range_m) - vec3(position);
    let axis = source.aim_direction().get();
    let cos = axis.dot(to_target) / to_target.length();
    if cos <= 0.0 {
        out.push((
            at.clone(),
            format!(
                "the beam is aimed away from the target: its axis is {:.1} deg from the direction to the \
                 target at {} m, so the target gets none of its direct light",
                cos.clamp(-1.0, 1.0).acos().to_degrees(),
                g(range_m)
            ),
        ));
    }
    out
}

/// The checks only the model can make: a line of sight through a source, a target at one.
fn check_geometry(r: &Resolved) -> Result<(), KeyError> {
    let index_of = |name: &str| r.scene.sources.iter().position(|s| s.name() == name).unwrap_or(0);
    let at_model_error = |e: uwllf_model::Error| match e {
        uwllf_model::Error::LineOfSightThroughSource { ref source_name, .. } => {
            let i = index_of(source_name);
            let [x, y, z] = r.filled.sources[i].position_m;
            err(KeyPath::of(&["sources"]).index(i).key("position_m"), format!("({x}, {y}, {z}) m: {e}"))
        }
        uwllf_model::Error::TargetAtSource { .. } => err(KeyPath::of(&["target", "range_m"]), e.to_string()),
        other => err(KeyPath::default(), other.to_string()),
    };
    // The geometry does not depend on the scattering model: check it with the paper's, which
    // needs no table (resolving stays instant in a water never seen before).
    let options = uwllf_model::ModelOptions { scattering: uwllf_model::Scattering::Duntley, ..r.options };
    let model = uwllf_model::Model::new(r.scene.clone(), options).map_err(at_model_error)?;
    model.evaluate_range(r.scene.target.range_m()).map_err(at_model_error)?;
    Ok(())
}

/// `[lo, hi]` in order, else an error naming the key, both values and the unit.
fn ordered(at: KeyPath, lo: f64, hi: f64, unit: &str) -> Result<(f64, f64), KeyError> {
    if lo <= hi {
        Ok((lo, hi))
    } else {
        let u = suffix(unit);
        Err(err(at, format!("the range [{}, {}]{u} is reversed: give [min, max], min <= max", g(lo), g(hi))))
    }
}

/// The midpoint of `[lo, hi]` (the value itself for a point, exactly).
fn centre((lo, hi): (f64, f64)) -> f64 {
    if lo == hi { lo } else { 0.5 * (lo + hi) }
}

/// The phase functions of `phase`, each with its name for reports.
fn resolve_phases(
    p: &PhaseSpec,
    at: &KeyPath,
    base_dir: &std::path::Path,
) -> Result<Vec<(String, Phase)>, KeyError> {
    let name = |p: &PhaseSection| match p {
        PhaseSection::Petzold { water } => {
            water.parse::<PetzoldWater>().map_or(water.clone(), |w| w.name().to_string())
        }
        PhaseSection::Table { file, .. } => format!("table {file}"),
        PhaseSection::HenyeyGreenstein { g: asym } => format!("henyey-greenstein g = {asym}"),
        PhaseSection::FournierForand { n, junge_slope } => {
            format!("fournier-forand n = {n}, μ = {junge_slope}")
        }
    };
    match p {
        PhaseSpec::One(p) => Ok(vec![(name(p), resolve_phase(p, at, base_dir)?)]),
        PhaseSpec::List(items) => items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                let at = at.index(i);
                match item {
                    PhaseItem::Name(n) => {
                        text(at.clone(), n, bounds::NAME_CHARS, false)?;
                        let w: PetzoldWater = n.parse().map_err(|e: uwllf_optics::PhaseError| {
                            named(
                                at,
                                format!("{e} (a list names Petzold waters, or gives phase tables)"),
                                e.given(),
                            )
                        })?;
                        Ok((w.name().to_string(), Phase::Tabulated(Tabulated::petzold(w))))
                    }
                    PhaseItem::Table(p) => Ok((name(p), resolve_phase(p, &at, base_dir)?)),
                }
            })
            .collect(),
    }
}

fn resolve_phase(p: &PhaseSection, at: &KeyPath, base_dir: &std::path::Path) -> Result<Phase, KeyError> {
    Ok(match p {
        PhaseSection::Petzold { water } => {
            let w: PetzoldWater = water
                .parse()
                .map_err(|e: uwllf_optics::PhaseError| named(at.key("water"), e.to_string(), e.given()))?;
            Phase::Tabulated(Tabulated::petzold(w))
        }
        PhaseSection::Table { file, column } => {
            if let Some(c) = column {
                text(at.key("column"), c, bounds::NAME_CHARS, false)?;
            }
            let path = base_dir.join(file);
            Phase::Tabulated(
                Tabulated::from_file(&path, column.as_deref())
                    .map_err(|e| named(at.key("file"), e.to_string(), e.given()))?,
            )
        }
        PhaseSection::HenyeyGreenstein { g: asym } => {
            within(at.key("g"), *asym, (-bounds::HG_G, bounds::HG_G), "")?;
            Phase::HenyeyGreenstein(
                HenyeyGreenstein::new(*asym).map_err(|e| named(at.key("g"), e.to_string(), e.given()))?,
            )
        }
        PhaseSection::FournierForand { n, junge_slope } => Phase::FournierForand(
            FournierForand::new(*n, *junge_slope).map_err(|e| named(at.clone(), e.to_string(), e.given()))?,
        ),
    })
}

fn resolve_design(
    file: &ScenarioFile,
    filled: &mut ScenarioFile,
    water: &Water,
    target: &Target,
    sources: &[LightSource],
) -> Result<DesignSettings, KeyError> {
    let at = KeyPath::of(&["design"]);
    let d = &file.design;
    let f = &mut filled.design;
    let range_m = match one_of(&at, ("range_m", d.range_m), ("range_al", d.range_al))? {
        Some(Ok(m)) => within(at.key("range_m"), m, (bounds::MIN_RANGE_M, bounds::RANGE_M), "m")?,
        Some(Err(al)) => {
            let m = water.range_m(positive(at.key("range_al"), al, "AL")?);
            within(at.key("range_al"), m, (bounds::MIN_RANGE_M, bounds::RANGE_M), "m (as a range)")?
        }
        None => {
            f.range_m = Some(target.range_m());
            target.range_m()
        }
    };
    if let Some(name) = &d.source {
        text(at.key("source"), name, bounds::NAME_CHARS, false)?;
    }
    let source_index = match &d.source {
        None => 0,
        Some(name) => sources.iter().position(|s| s.name() == name).ok_or_else(|| {
            let names: Vec<&str> = sources.iter().map(|s| s.name()).collect();
            err(at.key("source"), format!("no source named `{name}`; the sources are {names:?}"))
        })?,
    };
    f.source = Some(sources[source_index].name().to_string());
    let def = SweepBounds::default();
    let intensity = (f64::MIN_POSITIVE, bounds::INTENSITY_CD);
    for (key, v) in [
        ("phi_min_rad", d.phi_min_rad),
        ("phi_max_rad", d.phi_max_rad),
        ("unit_divergence_rad", d.unit_divergence_rad),
    ] {
        if let Some(v) = v {
            divergence(at.key(key), v, None)?;
        }
    }
    for (key, v) in [("phi_steps", d.phi_steps), ("intensity_steps", d.intensity_steps)] {
        if let Some(v) = v {
            count(at.key(key), v as u64, 2, uwllf_design::sweep::MAX_STEPS as u64)?;
        }
    }
    for (key, v) in [
        ("intensity_min_cd", d.intensity_min_cd),
        ("intensity_max_cd", d.intensity_max_cd),
        ("intensity_budget_cd", d.intensity_budget_cd),
        ("unit_intensity_cd", d.unit_intensity_cd),
    ] {
        if let Some(v) = v {
            within(at.key(key), v, intensity, "cd")?;
        }
    }
    if let Some(v) = d.lamp_flux_lm {
        within(at.key("lamp_flux_lm"), v, (f64::MIN_POSITIVE, bounds::LAMP_FLUX_LM), "lm")?;
    }
    if let Some(v) = d.coverage_width_m {
        within(at.key("coverage_width_m"), v, (0.0, bounds::COVERAGE_M), "m")?;
    }
    if let Some(v) = d.units_per_array {
        count(at.key("units_per_array"), v, 1, bounds::UNITS.into())?;
    }
    let bounds = SweepBounds {
        phi_min_rad: d.phi_min_rad.unwrap_or(def.phi_min_rad),
        phi_max_rad: d.phi_max_rad.unwrap_or(def.phi_max_rad),
        phi_steps: d.phi_steps.unwrap_or(def.phi_steps),
        intensity_min_cd: d.intensity_min_cd.unwrap_or(def.intensity_min_cd),
        intensity_max_cd: d.intensity_max_cd.unwrap_or(def.intensity_max_cd),
        intensity_steps: d.intensity_steps.unwrap_or(def.intensity_steps),
    }
    .validated()
    .map_err(|e| named(at.clone(), e.to_string(), e.given()))?;
    f.phi_min_rad = Some(bounds.phi_min_rad);
    f.phi_max_rad = Some(bounds.phi_max_rad);
    f.phi_steps = Some(bounds.phi_steps);
    f.intensity_min_cd = Some(bounds.intensity_min_cd);
    f.intensity_max_cd = Some(bounds.intensity_max_cd);
    f.intensity_steps = Some(bounds.intensity_steps);
    let policy = match d.policy.as_deref().unwrap_or("min-flux") {
        "min-flux" => Policy::MinFlux,
        "min-intensity" => Policy::MinIntensity,
        "max-range" => {
            let budget = d.intensity_budget_cd.unwrap_or(bounds.intensity_max_cd);
            f.intensity_budget_cd = Some(budget);
            Policy::MaxRange { budget_cd: positive(at.key("intensity_budget_cd"), budget, "cd")? }
        }
        other => {
            return Err(err(
                at.key("policy"),
                format!("unknown policy `{other}`, expected `min-flux`, `min-intensity` or `max-range`"),
            ));
        }
    };
    f.policy = Some(policy.name().to_string());
    let width = d.coverage_width_m.unwrap_or(target.diagonal_m());
    if !(width.is_finite() && width >= 0.0) {
        return Err(err(
            at.key("coverage_width_m"),
            format!("must be non-negative and finite, got {width} m"),
        )
        .refusing(width.to_string(), "m"));
    }
    f.coverage_width_m = Some(width);
    let coverage = (width > 0.0).then_some(Coverage { min_width_m: width });
    let unit = match (d.unit_intensity_cd, d.lamp_flux_lm, d.lens_efficiency, d.unit_divergence_rad) {
        (None, None, None, None) => None,
        (Some(i), None, None, Some(phi)) => {
            Some(Unit::new(i, phi).map_err(|e| named(at.clone(), e.to_string(), e.given()))?)
        }
        (None, Some(flux), Some(eta), Some(phi)) => {
            Some(Unit::from_lamp(flux, eta, phi).map_err(|e| named(at.clone(), e.to_string(), e.given()))?)
        }
        _ => {
            return Err(err(
                at,
                "give the unit as `unit_intensity_cd` and `unit_divergence_rad`, or as `lamp_flux_lm`, \
                 `lens_efficiency` and `unit_divergence_rad`",
            ));
        }
    };
    let units_per_array = d.units_per_array.unwrap_or(1);
    if units_per_array == 0 {
        return Err(err(at.key("units_per_array"), "must be at least 1, got 0").refusing("0", "1"));
    }
    f.units_per_array = Some(units_per_array);
    let margin = |key: &'static str, v: Option<f64>, of: &str| match v {
        None => Ok(1.0),
        Some(v) if v.is_finite() && v > 0.0 && v <= uwllf_design::margin::MAX_MARGIN => Ok(v),
        Some(v) => {
            Err(err(at.key(key), format!("must be a factor in (0, 1e6] on {of}, got {} × {of}", g(v)))
                .refusing(g(v), "1"))
        }
    };
    let margins = Margins::new(
        margin("energy_margin", d.energy_margin, "E_th")?,
        margin("contrast_margin", d.contrast_margin, "C_th")?,
    )
    .map_err(|e| named(at.clone(), e.to_string(), e.given()))?;
    f.energy_margin = Some(margins.energy());
    f.contrast_margin = Some(margins.contrast());
    let water_points = match d.water_points {
        None => 2,
        Some(n) => {
            count(at.key("water_points"), n as u64, 2, uwllf_design::water_range::MAX_POINTS_PER_AXIS as u64)?
                as usize
        }
    };
    f.water_points = Some(water_points);
    Ok(DesignSettings {
        range_m,
        source_index,
        bounds,
        policy,
        coverage,
        unit,
        units_per_array,
        margins,
        water_points,
    })
}
