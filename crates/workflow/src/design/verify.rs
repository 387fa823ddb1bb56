//! The Monte Carlo's check of a design (`uwllf design --verify` (issue 12, "the Monte Carlo's
//! check of the chosen design"). The chosen point `(φ_A, I_A)` and the light source Eq. 10
//! builds are each traced by `validate`'s line-of-sight check ([`crate::check::Check`]):
//! `E_Rsum`, `L_T`, `L(0, r0)`, the background `L(0, r2)` and `C` of Eq. 1–7 (docs/model.md
//! §2–6) with standard errors at the design range, set beside the design's own reading of the
//! model with `validate`'s verdict, and the detection distance (docs/model.md §7) from the
//! Monte Carlo's values at ranges that bracket it, with its interval.
//!
//! The check runs in the water the design binds in (the nominal one without a range), in open
//! water (no pool), the board plain, as the model assumes.

use serde::Serialize;
use uwllf_model::ModelOptions;
use uwllf_montecarlo::Estimate;
use uwllf_optics::Scene;
use uwllf_report::num;
use uwllf_report::{NoteKind, Report};

use crate::check::{
    AGREEMENT, Check, Checked, MAX_SAMPLES, Point, Precision, QUANTITIES, READINGS, SIGMAS, Shift, Verdict,
    point, sampled_dd,
};
use crate::error::{Error, Result};
use crate::geometry::GeometryOptions;
use crate::transport::TransportOptions;

/// Paths per range and run when `--samples` is not given: about 5 % standard error on every
/// quantity at the design range for the default scenario's design (BENCHMARKS.md, "design
/// --verify").
pub const DEFAULT_SAMPLES: u64 = 1_000_000;

/// Ranges a design is traced at: the design range, two nearer and two further.
pub const RANGES: usize = 5;

/// The ranges off the design range, there only to bracket the detection distance, take this
/// fraction of the design range's paths (the design range's values are the check's point;
/// a bracketing range's error moves the distance's interval, not the verdicts).
pub const BRACKET_SHARE: f64 = 0.25;

/// The ranges `--target-error` takes on: the design range alone (with the background); the
/// others, there for the detection distance, keep their counts.
const PRECISE_RANGES: [bool; RANGES] = {
    let mut p = [false; RANGES];
    p[RANGES / 2] = true;
    p
};

/// Paths of each range's run: `samples` at the design range (the middle one), the
/// [`BRACKET_SHARE`] of it (at least 2) at the others.
pub fn range_samples(samples: u64) -> [u64; RANGES] {
    let bracket = ((samples as f64 * BRACKET_SHARE).round() as u64).max(2);
    std::array::from_fn(|k| if k == RANGES / 2 { samples } else { bracket })
}

/// One design to check: what it is and the scene with its source in place.
pub struct Candidate {
    /// `"chosen point"`, `"given point"` or `"built source (Eq. 10)"`.
    pub what: &'static str,
    /// The swept source's divergence [rad].
    pub phi_rad: f64,
    /// Its intensity [cd].
    pub intensity_cd: f64,
    /// The scene with the source at `phi_rad`, `intensity_cd` (in the water checked).
    pub scene: Scene,
    /// The design model's own detection distance [m] there, which the ranges bracket.
    pub model_detection_distance_m: Option<f64>,
}

/// The check of a design: the effort and one result a candidate.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyRecord {
    /// Paths of the design range's run and of the background run.
    pub samples_per_run: u64,
    /// Paths of each bracketing range's run (there for the detection distance).
    pub bracket_samples_per_run: u64,
    /// With `--target-error`: the relative standard error the design range's run and the
    /// background's were taken on to from those counts, in rounds (the target's luminance, the
    /// background); the paths each range took are in `monte_carlo_at_ranges`.
    pub target_error: Option<f64>,
    /// The most paths a run might take, with `target_error`.
    pub max_samples_per_run: Option<u64>,
    /// The seed of the random streams.
    pub seed: u64,
    /// Scattering events a path may take.
    pub max_scatter: u32,
    /// The reading of the model the design uses (the scenario's `[model]`), compared.
    pub reading: &'static str,
    /// The water the check ran in.
    pub water: String,
    /// The model holds where it is within this fraction of Monte Carlo.
    pub agreement: f64,
    /// Standard errors a verdict allows.
    pub sigmas: f64,
    /// Seconds the check took.
    pub wall_s: f64,
    /// One result a design checked.
    pub designs: Vec<VerifiedDesign>,
}

/// One design checked.
#[derive(Debug, Clone, Serialize)]
pub struct VerifiedDesign {
    /// What was checked (`chosen point`, `given point`, `built source (Eq. 10)`).
    pub design: &'static str,
    /// Its divergence [rad].
    pub phi_rad: f64,
    /// Its intensity [cd].
    pub intensity_cd: f64,
    /// The design range [m].
    pub design_range_m: f64,
    /// The ranges traced [m] (the design range among them).
    pub ranges_m: Vec<f64>,
    /// Monte Carlo's `E_Rsum` and `C` at each range traced, whence its detection distance.
    pub monte_carlo_at_ranges: Vec<RangeValues>,
    /// Each quantity at the design range: the model's value, Monte Carlo's and the verdict.
    pub at_design_range: Vec<QuantityCheck>,
    /// The largest single path's share of a run at the design range (above 10 % the
    /// standard errors are themselves uncertain).
    pub largest_path_share: f64,
    /// Whether Monte Carlo's values meet the required thresholds (margins included) at the
    /// design range: `meets`, `fails` (each by more than [`SIGMAS`] standard errors) or
    /// `undecided`.
    pub thresholds: &'static str,
    /// [`VerifiedDesign::thresholds`] in words, with the numbers.
    pub thresholds_text: String,
    /// The detection distance, the model's and Monte Carlo's.
    pub detection_distance: DetectionCheck,
}

/// Monte Carlo's values at one range traced.
#[derive(Debug, Clone, Serialize)]
pub struct RangeValues {
    /// The range [m].
    pub range_m: f64,
    /// Paths of the run with the board.
    pub samples: u64,
    /// `E_Rsum` [lx].
    pub e_rsum_lx: Estimate,
    /// `C` (`None` without background light).
    pub contrast: Option<Estimate>,
    /// The largest single path's share of the run.
    pub largest_path_share: f64,
}

/// One quantity at the design range.
#[derive(Debug, Clone, Serialize)]
pub struct QuantityCheck {
    /// The quantity's name (`E_Rsum`, `C`, …).
    pub quantity: &'static str,
    /// Its key with the unit (`e_rsum_lx`).
    pub key: &'static str,
    /// The model's value.
    pub model: Option<f64>,
    /// Monte Carlo's, with its standard error.
    pub monte_carlo: Option<Estimate>,
    /// `monte_carlo.stderr / |monte_carlo.mean|`.
    pub relative_stderr: Option<f64>,
    /// `model / monte_carlo`.
    pub model_over_monte_carlo: Option<f64>,
    pub(crate) verdict: Verdict,
}

/// The detection distance: the model's and Monte Carlo's with its interval.
#[derive(Debug, Clone, Serialize)]
pub struct DetectionCheck {
    /// The model's [m].
    pub model_m: Option<f64>,
    /// Monte Carlo's, interpolated between the ranges traced [m].
    pub monte_carlo_m: Option<f64>,
    /// The low end of its interval [m].
    pub monte_carlo_low_m: Option<f64>,
    /// The high end of its interval [m].
    pub monte_carlo_high_m: Option<f64>,
    /// Monte Carlo's target is still detectable at the furthest range traced.
    pub beyond_last_range: bool,
    /// Monte Carlo's target is not detectable even at the nearest range traced.
    pub below_first_range: bool,
    /// The distance in words.
    pub text: String,
}

/// The checks' settings.
pub struct Settings<'a> {
    /// Paths at the design range and for the background.
    pub samples: u64,
    /// The design range's run and the background's taken on to a relative standard error from
    /// their counts (`None`: the counts).
    pub precision: Option<Precision>,
    /// The transport's options (seed, scattering events, estimator).
    pub transport: &'a TransportOptions,
    /// The design's model options (the reading compared).
    pub options: ModelOptions,
    /// The design range [m].
    pub design_range_m: f64,
    /// The required thresholds (margins included): `X·E_th` [lx], `Y·C_th`.
    pub required_energy_lx: f64,
    /// `Y·C_th`.
    pub required_contrast: f64,
    /// The water's name in the record.
    pub water: String,
}

/// The check's paths checked before anything runs: at least 2 (a standard error needs two), at
/// most validate's cap; `name` is the argument as the front calls it (`--samples`, `samples`).
pub fn check_samples(name: &str, samples: u64) -> Result<()> {
    crate::paths::check_at_least_two(name, "per range and run", samples)?;
    if samples > MAX_SAMPLES {
        return Err(Error::InvalidOption(format!(
            "{name} must be at most {MAX_SAMPLES} paths per range and run (about an hour of tracing per range), got {samples} paths"
        )));
    }
    Ok(())
}

/// The ranges of one candidate [m]: the design range `r`, two nearer down to
/// 0.6 × min(r, DD), two further up to 1.3 × max(r, DD), `DD` the model's detection distance;
/// so the Monte Carlo's distance is bracketed where the model is off by up to about ±40 %.
pub fn ranges(design_range_m: f64, model_dd_m: Option<f64>) -> Vec<f64> {
    let r = design_range_m;
    let dd = model_dd_m.filter(|d| d.is_finite() && *d > 0.0).unwrap_or(r);
    let (near, far) = (0.6 * r.min(dd), 1.3 * r.max(dd));
    vec![near, 0.5 * (near + r), r, r + 0.5 * (far - r), far]
}

/// The geometry of the check: the board the scenario's target, plain, in open water (the
/// command line's defaults).
fn open_water() -> GeometryOptions {
    GeometryOptions::default()
}

/// The index in [`READINGS`] of the reading that is `options` itself.
fn reading_of(options: ModelOptions) -> Result<usize> {
    READINGS.iter().position(|r| (r.options)(options) == options).ok_or_else(|| {
        Error::InvalidOption("the design's model options match no reading that validate compares".into())
    })
}

/// The check of candidate `c` at `ranges` ([`ranges`]), `per_range` paths a range
/// ([`range_samples`]), to `s`'s precision at the design range alone.
fn check_of<'a>(
    s: &'a Settings,
    c: &'a Candidate,
    ranges: &'a [f64],
    per_range: &'a [u64; RANGES],
    geometry: &'a GeometryOptions,
) -> Check<'a> {
    Check {
        scene: &c.scene,
        options: s.options,
        ranges_m: ranges,
        samples: s.samples,
        range_samples: Some(per_range),
        precision: s.precision,
        precise_ranges: Some(&PRECISE_RANGES),
        transport: s.transport,
        geometry,
    }
}

/// Paths all the checks of `candidates` trace (what the progress bar counts to).
pub fn total_paths(s: &Settings, candidates: &[Candidate]) -> u64 {
    let geometry = open_water();
    candidates
        .iter()
        .map(|c| {
            let ranges = ranges(s.design_range_m, c.model_detection_distance_m);
            check_of(s, c, &ranges, &range_samples(s.samples), &geometry).paths()
        })
        .sum()
}

/// Runs the check of every candidate; `progress(done, note)` counts the paths traced; ends
/// with [`Error::Cancelled`] after the round of paths in which `cancelled()` turns true.
pub fn run(
    s: &Settings,
    candidates: &[Candidate],
    progress: &(dyn Fn(u64, &str) + Sync),
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<VerifyRecord> {
    let start = std::time::Instant::now();
    let k = reading_of(s.options)?;
    let geometry = open_water();
    let mut designs = Vec::with_capacity(candidates.len());
    let mut offset = 0;
    for c in candidates {
        let ranges = ranges(s.design_range_m, c.model_detection_distance_m);
        let per_range = range_samples(s.samples);
        let check = check_of(s, c, &ranges, &per_range, &geometry);
        let checked = check
            .run_until(&|done, note| progress(offset + done, &format!("{}: {note}", c.what)), cancelled)
            .map_err(|e| Error::model(format!("the Monte Carlo check of the {}", c.what), e))?;
        offset += check.paths();
        designs.push(verified(c, s, k, &ranges, &checked));
    }
    Ok(VerifyRecord {
        samples_per_run: s.samples,
        bracket_samples_per_run: range_samples(s.samples)[0],
        target_error: s.precision.map(|p| p.relative),
        max_samples_per_run: s.precision.map(|p| p.max_samples),
        seed: s.transport.seed,
        max_scatter: s.transport.max_scatter,
        reading: READINGS[k].name,
        water: s.water.clone(),
        agreement: AGREEMENT,
        sigmas: SIGMAS,
        wall_s: start.elapsed().as_secs_f64(),
        designs,
    })
}

fn verified(c: &Candidate, s: &Settings, k: usize, ranges: &[f64], checked: &Checked) -> VerifiedDesign {
    let at = RANGES / 2;
    let row = &checked.rows[at];
    let at_design_range: Vec<QuantityCheck> = QUANTITIES
        .iter()
        .map(|q| {
            let Point { model, mc, ratio, verdict } = point(row, q, k);
            QuantityCheck {
                quantity: q.name,
                key: q.key,
                model,
                monte_carlo: mc,
                relative_stderr: mc.filter(|e| e.mean != 0.0).map(|e| e.relative_error()),
                model_over_monte_carlo: ratio,
                verdict,
            }
        })
        .collect();
    let (thresholds, thresholds_text) = thresholds(row, s);
    let d = &checked.detection;
    // sampled_dd finds no range where both thresholds are met: not even the nearest.
    // validate's interval moves |C| alone; a design is often limited by energy, so here E
    // moves by as many standard errors too.
    let th = s.options.thresholds;
    let bound = |k: f64| {
        sampled_dd(
            &checked.rows.iter().map(|r| r.sample()).collect::<Vec<_>>(),
            th.energy_lx(),
            th.contrast(),
            Shift { contrast: k * SIGMAS, energy: k * SIGMAS },
        )
    };
    let (low, high) = (bound(-1.0), bound(1.0));
    let below_first_range = d.monte_carlo_m.is_none() && checked.rows[0].monte_carlo.contrast.is_some();
    let text = if below_first_range {
        format!("below {} m (not detectable at the nearest range traced)", num(ranges[0]))
    } else {
        crate::check::Detection { monte_carlo_low_m: low, monte_carlo_high_m: high, ..d.clone() }
            .monte_carlo_text()
    };
    let per_range = range_samples(s.samples);
    let monte_carlo_at_ranges = checked
        .rows
        .iter()
        .zip(per_range)
        .map(|(r, samples)| RangeValues {
            range_m: r.range_m,
            // Taken to a precision, what the run took.
            samples: if s.precision.is_some() { r.monte_carlo.paths } else { samples },
            e_rsum_lx: r.monte_carlo.e_rsum_lx,
            contrast: r.monte_carlo.contrast,
            largest_path_share: r.monte_carlo.largest_path_share,
        })
        .collect();
    VerifiedDesign {
        design: c.what,
        phi_rad: c.phi_rad,
        intensity_cd: c.intensity_cd,
        design_range_m: s.design_range_m,
        ranges_m: ranges.to_vec(),
        monte_carlo_at_ranges,
        at_design_range,
        largest_path_share: row.monte_carlo.largest_path_share,
        thresholds,
        thresholds_text,
        detection_distance: DetectionCheck {
            model_m: d.models_m[k],
            monte_carlo_m: d.monte_carlo_m,
            monte_carlo_low_m: low,
            monte_carlo_high_m: high,
            beyond_last_range: d.beyond_last_range,
            below_first_range,
            text,
        },
    }
}

/// Whether Monte Carlo's `E` and `|C|` at the design range meet the required thresholds,
/// each judged by [`SIGMAS`] standard errors: `meets` when both are above by more, `fails`
/// when either is below by more, else `undecided`.
fn thresholds(row: &crate::check::Row, s: &Settings) -> (&'static str, String) {
    let e = row.monte_carlo.e_rsum_lx;
    let (e_req, c_req) = (s.required_energy_lx, s.required_contrast);
    let e_text = format!("E = {} ± {} lx against {} lx", num(e.mean), num(e.stderr), num(e_req));
    let (c_above, c_below, c_text) = match row.monte_carlo.contrast {
        Some(c) => (
            c.mean.abs() - SIGMAS * c.stderr >= c_req,
            c.mean.abs() + SIGMAS * c.stderr < c_req,
            format!("|C| = {} ± {} against {}", num(c.mean.abs()), num(c.stderr), num(c_req)),
        ),
        // No background light: C is undefined and, as in the model, energy alone decides.
        None => (true, false, "C undefined (no background light)".to_string()),
    };
    let e_above = e.mean - SIGMAS * e.stderr >= e_req;
    let e_below = e.mean + SIGMAS * e.stderr < e_req;
    let verdict = if e_below || c_below {
        "fails"
    } else if e_above && c_above {
        "meets"
    } else {
        "undecided"
    };
    (verdict, format!("{verdict} the required thresholds by {SIGMAS}σ: {e_text}; {c_text}"))
}

impl VerifyRecord {
    /// `", the design range's and the background's runs taken on to …"` with
    /// `--target-error`, else nothing.
    fn precision_text(&self) -> String {
        match (self.target_error, self.max_samples_per_run) {
            (Some(f), Some(n)) => format!(
                ", the design range's and the background's runs taken on to a relative standard error of {} % (the target's luminance, the background), at most {n} paths a run",
                num(100.0 * f)
            ),
            _ => String::new(),
        }
    }

    /// The summary's rows: the effort, and per design its values at the design range, the
    /// thresholds' verdict and the detection distance.
    pub fn rows(&self) -> Vec<(String, String)> {
        let mut rows = vec![(
            "Monte Carlo check".to_string(),
            format!(
                "{} paths at the design range and for the background, {} at each of {} more ranges \
                 for the detection distance{}, seed {}, {:.1} s; model reading {}; water {}",
                self.samples_per_run,
                self.bracket_samples_per_run,
                RANGES - 1,
                self.precision_text(),
                self.seed,
                self.wall_s,
                self.reading,
                self.water
            ),
        )];
        for d in &self.designs {
            let values: Vec<String> = d.at_design_range.iter().map(QuantityCheck::text).collect();
            rows.push((format!("MC {} at {} m", d.design, num(d.design_range_m)), values.join("; ")));
            rows.push((format!("MC {} thresholds", d.design), d.thresholds_text.clone()));
            rows.push((
                format!("MC {} DD", d.design),
                format!(
                    "{} (model {})",
                    d.detection_distance.text,
                    d.detection_distance.model_m.map_or("none".into(), |m| format!("{} m", num(m)))
                ),
            ));
        }
        rows
    }
}

impl VerifyRecord {
    /// The report's section: what was traced, then per design a table of the quantities at
    /// the design range and the verdicts.
    pub fn report_section(&self, r: &mut Report) {
        r.heading("The Monte Carlo's check of the design");
        r.paragraph(&format!(
            "Monte Carlo photon transport (uwllf validate's line-of-sight check) in the water {}, open water, \
             the board plain: {} paths at the design range and for the background, {} at each of {} more ranges \
             that bracket the detection distance{}; seed {}, up to {} scattering events, {:.1} s. It is set beside \
             the design's own model (reading {}). The model holds where it is within {:.0} % of Monte Carlo; it \
             fails where it is off by more even allowing {} standard errors or the largest single path's share; \
             else the Monte Carlo error is too large to tell. Monte Carlo's detection distance is interpolated \
             between the traced ranges, its interval with |C| and E moved by ∓{} standard errors.",
            self.water,
            self.samples_per_run,
            self.bracket_samples_per_run,
            RANGES - 1,
            self.precision_text(),
            self.seed,
            self.max_scatter,
            self.wall_s,
            self.reading,
            100.0 * self.agreement,
            self.sigmas,
            self.sigmas,
        ));
        for d in &self.designs {
            let kind = match d.thresholds {
                "meets" => NoteKind::Info,
                "fails" => NoteKind::Failure,
                _ => NoteKind::Warning,
            };
            r.note(
                &format!(
                    "The {} (φ = {} rad, I = {} cd) by Monte Carlo at {} m: {}. Detection distance {} (model {}).",
                    d.design,
                    num(d.phi_rad),
                    num(d.intensity_cd),
                    num(d.design_range_m),
                    d.thresholds_text,
                    d.detection_distance.text,
                    d.detection_distance.model_m.map_or("none".into(), |m| format!("{} m", num(m)))
                ),
                kind,
            );
            let body: Vec<Vec<String>> = d
                .at_design_range
                .iter()
                .map(|q| {
                    vec![
                        q.quantity.to_string(),
                        q.model.map_or("–".into(), num),
                        q.monte_carlo
                            .map_or("–".into(), |e| format!("{} ± {}", num(e.mean), num(e.stderr))),
                        q.relative_stderr.map_or("–".into(), |x| format!("{:.1} %", 100.0 * x)),
                        q.model_over_monte_carlo.map_or("–".into(), num),
                        q.verdict.name().to_string(),
                    ]
                })
                .collect();
            r.table(
                &[
                    &format!("{} at {} m", d.design, num(d.design_range_m)),
                    "model",
                    "Monte Carlo ± σ",
                    "σ / |MC|",
                    "model / MC",
                    "verdict",
                ],
                &body,
            );
        }
    }
}

impl QuantityCheck {
    /// `E_Rsum 0.0026 ± 1.1e-4 (model 0.005, ×1.9, fails)`.
    pub fn text(&self) -> String {
        let mc = self.monte_carlo.map_or("–".into(), |e| format!("{} ± {}", num(e.mean), num(e.stderr)));
        format!(
            "{} {mc} (model {}, ×{}, {})",
            self.quantity,
            self.model.map_or("–".into(), num),
            self.model_over_monte_carlo.map_or("–".into(), num),
            self.verdict.name()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_bracket_the_design_range_and_the_model_distance() {
        let r = ranges(5.0, Some(8.0));
        assert_eq!(r.len(), RANGES);
        assert_eq!(r[RANGES / 2], 5.0);
        assert!((r[0] - 3.0).abs() < 1e-12 && (r[RANGES - 1] - 10.4).abs() < 1e-12);
        assert!(r.windows(2).all(|w| w[0] < w[1]));
        // No model distance: around the design range alone.
        let r = ranges(5.0, None);
        assert!((r[0] - 3.0).abs() < 1e-12 && (r[RANGES - 1] - 6.5).abs() < 1e-12);
    }

    #[test]
    fn samples_name_the_flag_value_and_unit() {
        let e = check_samples("--samples", 0).unwrap_err().to_string();
        assert!(e.contains("--samples") && e.contains("got 0 paths"), "{e}");
        assert!(check_samples("--samples", 2).is_ok());
        assert!(check_samples("--samples", super::MAX_SAMPLES + 1).is_err());
    }
}
