//! `uwllf design`: the design method of docs/model.md §8 end to end, with its report.

use std::process::ExitCode;

use anyhow::Context;
use serde::Serialize;
use uwllf_design::policy::choose_buildable_over;
use uwllf_design::sweep::{Depth, sweep_to, worst_case};
use uwllf_design::{
    Coverage, DesignProblem, FeasibleRegion, Policy, SourceDesign, SweepBounds, Unit, design_source,
    smallest_source,
};
use uwllf_model::{Detection, Evaluation, Model};
use uwllf_workflow::transport::TransportOptions;

use crate::args::{DesignArgs, PolicyArg};
use crate::output::{self, Format, num, opt_num};
use crate::progress::Bar;
use crate::record::{DetectionRecord, EvaluationRecord, Provenance};
use crate::scenario::resolve::DesignSettings;
use crate::staging::Staging;

/// The paper's own design point (Eq. 8–9).
pub const PAPER_POINT: (f64, f64) = (0.14, 2.24e5);

/// How the point came about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Chosen from the sweep by the policy.
    Chosen,
    /// Given on the command line and verified.
    Verified,
}

/// A design point evaluated exactly by the model.
pub struct Outcome {
    /// `φ_A` [rad].
    pub phi_rad: f64,
    /// `I_A` [cd].
    pub intensity_cd: f64,
    /// The model with the swept source at the point.
    pub model: Model,
    /// At the design range.
    pub at_design: Evaluation,
    /// The detection scan.
    pub detection: Detection,
    /// Beam width at the design point [m].
    pub beam_width_m: f64,
}

impl Outcome {
    fn new(problem: &DesignProblem, phi: f64, intensity: f64) -> anyhow::Result<Self> {
        let model = problem.model_at(phi, intensity).context("building the model at the design point")?;
        let at_design = model.evaluate_range(problem.design_range_m())?;
        let detection = model.detect()?;
        let beam_width_m = 2.0 * problem.source_to_design_point_m() * (0.5 * phi).tan();
        Ok(Outcome { phi_rad: phi, intensity_cd: intensity, model, at_design, detection, beam_width_m })
    }

    /// `E_Rsum / E_th` at the design range.
    pub fn energy_margin(&self) -> f64 {
        self.at_design.e_rsum_lx() / self.model.options().thresholds.energy_lx()
    }

    /// `|C| / C_th` at the design range (`None` when C is undefined).
    pub fn contrast_margin(&self) -> Option<f64> {
        self.at_design.contrast.map(|c| c.abs() / self.model.options().thresholds.contrast())
    }

    /// Detectable at the design range with `margins` on both thresholds (within the rounding
    /// of the policy's least intensity; an undefined contrast is judged on energy alone, as
    /// the model does).
    pub fn meets(&self, margins: uwllf_design::Margins) -> bool {
        const ROUNDING: f64 = 1.0 - 1e-9;
        self.at_design.detectable
            && self.energy_margin() >= margins.energy() * ROUNDING
            && self.contrast_margin().is_none_or(|m| m >= margins.contrast() * ROUNDING)
    }
}

/// The summary: `summary.json` and `--format json`.
#[derive(Serialize)]
struct Summary<'a> {
    #[serde(flatten)]
    provenance: Provenance<'a>,
    mode: Mode,
    policy: &'static str,
    feasible: bool,
    point_feasible: bool,
    source_feasible: Option<bool>,
    coverage_ok: bool,
    coverage_width_m: Option<f64>,
    phi_a_rad: Option<f64>,
    i_a_cd: Option<f64>,
    flux_lm: Option<f64>,
    beam_width_m: Option<f64>,
    design_range_m: f64,
    design_range_al: f64,
    e_rsum_lx: Option<f64>,
    contrast: Option<f64>,
    energy_margin: Option<f64>,
    contrast_margin: Option<f64>,
    energy_margin_required: f64,
    contrast_margin_required: f64,
    detection_distance_m: Option<f64>,
    detection_distance_al: Option<f64>,
    limited_by: Option<&'static str>,
    dof_intervals_m: Vec<[f64; 2]>,
    full_dof: Option<bool>,
    units: Option<u32>,
    arrays: Option<u32>,
    units_per_array: Option<u32>,
    unit_intensity_cd: Option<f64>,
    unit_divergence_rad: Option<f64>,
    i_n_cd: Option<f64>,
    i_n_over_i_a: Option<f64>,
    built_source_detection_distance_m: Option<f64>,
    smallest_source: Option<SmallestSource>,
    feasible_points: Option<usize>,
    sweep_points: Option<usize>,
    infeasible_because: Vec<String>,
    per_level: Option<std::collections::BTreeMap<&'static str, crate::record::LevelRecord>>,
    paper_point: PaperPoint,
    output_dir: String,
    files: Vec<String>,
    warnings: Vec<String>,
    /// The warnings about the design's edges (also in `warnings`): on a sweep bound, next to
    /// a failing point, near Duntley's `F(φ) = 0`.
    edges: Vec<String>,
    /// The waters the design holds in, and the one that binds.
    water: WaterRecord,
    /// The Monte Carlo's check of the design (`--verify`); absent without it.
    #[serde(skip_serializing_if = "Option::is_none")]
    verify: Option<super::verify::VerifyRecord>,
}

/// The water range: how it was sampled, the design in each sampled water, the binding one.
#[derive(Serialize)]
struct WaterRecord {
    sampling: String,
    /// Index into `samples` of the water with the least margin over the requirement.
    binding: Option<usize>,
    samples: Vec<WaterSampleRecord>,
}

#[derive(Serialize)]
struct WaterSampleRecord {
    c_per_m: f64,
    albedo: f64,
    phase: String,
    centre: bool,
    e_rsum_lx: Option<f64>,
    contrast: Option<f64>,
    energy_margin: Option<f64>,
    contrast_margin: Option<f64>,
    detection_distance_m: Option<f64>,
    binding: bool,
}

/// The smallest build of the lens unit that meets `I_A` (Eq. 10 fitted to the need).
#[derive(Serialize, Clone, Copy)]
struct SmallestSource {
    units: u32,
    arrays: u32,
    units_per_array: u32,
    i_n_cd: f64,
    i_n_over_i_a: f64,
    detection_distance_m: Option<f64>,
}

#[derive(Serialize)]
struct PaperPoint {
    phi_rad: f64,
    intensity_cd: f64,
    feasible: bool,
    contrast: Option<f64>,
    e_rsum_lx: f64,
    detection_distance_m: Option<f64>,
}

/// `--c-per-m`, `--albedo`, `--phase`, `--water-points` set in the scenario file as its
/// keys (docs/scenario.md, "Water as a range"); a given c replaces the file's c and its k.
fn water_flags(a: &DesignArgs, f: &mut crate::scenario::ScenarioFile) {
    use crate::scenario::file::{PhaseItem, PhaseSection, PhaseSpec};
    if let Some(c) = a.c_per_m {
        f.water.c_per_m = Some(c);
        f.water.visibility_m = None;
        f.water.k_per_m = None;
    }
    if let Some(albedo) = a.albedo {
        f.water.albedo = albedo;
    }
    if let Some(names) = &a.phase {
        f.water.phase = match names.as_slice() {
            [one] => PhaseSpec::One(PhaseSection::Petzold { water: one.clone() }),
            many => PhaseSpec::List(many.iter().cloned().map(PhaseItem::Name).collect()),
        };
    }
    if let Some(n) = a.water_points {
        f.design.water_points = Some(n);
    }
}

fn settings(a: &DesignArgs, s: &DesignSettings) -> anyhow::Result<DesignSettings> {
    let mut s = s.clone();
    let b = SweepBounds {
        phi_min_rad: a.phi_min_rad.unwrap_or(s.bounds.phi_min_rad),
        phi_max_rad: a.phi_max_rad.unwrap_or(s.bounds.phi_max_rad),
        phi_steps: a.phi_steps.unwrap_or(s.bounds.phi_steps),
        intensity_min_cd: a.intensity_min_cd.unwrap_or(s.bounds.intensity_min_cd),
        intensity_max_cd: a.intensity_max_cd.unwrap_or(s.bounds.intensity_max_cd),
        intensity_steps: a.intensity_steps.unwrap_or(s.bounds.intensity_steps),
    };
    s.bounds = b.validated().context("invalid sweep bounds (--phi-*, --intensity-*)")?;
    let budget = |s: &DesignSettings| match s.policy {
        Policy::MaxRange { budget_cd } => budget_cd,
        _ => s.bounds.intensity_max_cd,
    };
    s.policy = match a.policy {
        None => s.policy,
        Some(PolicyArg::MinFlux) => Policy::MinFlux,
        Some(PolicyArg::MinIntensity) => Policy::MinIntensity,
        Some(PolicyArg::MaxRange) => Policy::MaxRange { budget_cd: budget(&s) },
    };
    if let Some(b) = a.budget_cd {
        anyhow::ensure!(b.is_finite() && b > 0.0, "--budget-cd must be positive and finite, got {b} cd");
        anyhow::ensure!(
            matches!(s.policy, Policy::MaxRange { .. }),
            "--budget-cd applies to --policy max-range only"
        );
        s.policy = Policy::MaxRange { budget_cd: b };
    }
    if let Some(w) = a.coverage_width_m {
        anyhow::ensure!(
            w.is_finite() && w >= 0.0,
            "--coverage-width-m must be non-negative and finite, got {w} m"
        );
        s.coverage = (w > 0.0).then_some(Coverage { min_width_m: w });
    }
    let margin = |flag: &str, v: Option<f64>, default: f64, of: &str| -> anyhow::Result<f64> {
        match v {
            None => Ok(default),
            Some(v) if v.is_finite() && v > 0.0 && v <= uwllf_design::margin::MAX_MARGIN => Ok(v),
            Some(v) => anyhow::bail!("{flag} must be a factor in (0, 1e6] on {of}, got {v} × {of}"),
        }
    };
    s.margins = uwllf_design::Margins::new(
        margin("--energy-margin", a.energy_margin, s.margins.energy(), "E_th")?,
        margin("--contrast-margin", a.contrast_margin, s.margins.contrast(), "C_th")?,
    )?;
    if let Some(n) = a.units_per_array {
        anyhow::ensure!(n > 0, "--units-per-array must be at least 1, got 0");
        s.units_per_array = n;
    }
    let phi_unit = a.unit_divergence_rad.or(s.unit.map(|u| u.divergence_rad));
    if let Some(i) = a.unit_intensity_cd {
        let phi = phi_unit.context("--unit-intensity-cd needs --unit-divergence-rad")?;
        s.unit = Some(Unit::new(i, phi).context("the lens light source unit (--unit-*)")?);
    } else if let (Some(flux), Some(eta)) = (a.lamp_flux_lm, a.lens_efficiency) {
        let phi = phi_unit.context("--lamp-flux-lm needs --unit-divergence-rad")?;
        s.unit =
            Some(Unit::from_lamp(flux, eta, phi).context("the lens light source unit (--lamp-flux-lm)")?);
    } else if let (Some(phi), Some(u)) = (a.unit_divergence_rad, s.unit) {
        s.unit = Some(Unit::new(u.intensity_cd, phi).context("--unit-divergence-rad")?);
    }
    Ok(s)
}

pub fn run(a: &DesignArgs) -> anyhow::Result<ExitCode> {
    let apply = |f: &mut crate::scenario::ScenarioFile| water_flags(a, f);
    let edit = crate::scenario::Edit {
        apply: Some(&apply),
        // Only the flags given: a key the file set is the file's to answer for.
        flags: [
            (a.c_per_m.is_some(), "water.c_per_m", "--c-per-m"),
            (a.albedo.is_some(), "water.albedo", "--albedo"),
            (a.phase.is_some(), "water.phase", "--phase"),
            (a.water_points.is_some(), "design.water_points", "--water-points"),
        ]
        .into_iter()
        .filter(|(given, _, _)| *given)
        .map(|(_, key, flag)| (key, flag))
        .collect(),
    };
    let (loaded, _) = super::load_edited(a.scenario.as_deref(), &edit, a.spread, a.scattering)?;
    let s = settings(a, &loaded.resolved.design)?;
    if let Some(phi) = a.phi_rad {
        anyhow::ensure!(
            phi.is_finite() && phi > 0.0 && phi < std::f64::consts::PI,
            "--phi-rad must lie in (0, π), got {phi} rad"
        );
    }
    if let Some(i) = a.intensity_cd {
        anyhow::ensure!(i.is_finite() && i > 0.0, "--intensity-cd must be positive and finite, got {i} cd");
    }
    let verify_samples = a.samples.unwrap_or(super::verify::DEFAULT_SAMPLES);
    if a.verify {
        // The check's arguments before anything is swept or written.
        super::verify::check_samples(verify_samples)?;
        TransportOptions::from(&a.transport).settings()?;
        TransportOptions::from(&a.transport).estimator()?;
    }
    let r = &loaded.resolved;
    let problem = DesignProblem::new(r.scene.clone(), r.options, s.source_index, s.range_m)
        .and_then(|p| p.with_margins(s.margins))
        .context("setting up the design problem")?;
    let mut staging = Staging::begin(&a.output_dir, "design", a.force.force)?;

    // The waters the design must hold in: the nominal (the scene's, the centre) first.
    let samples = r.water_range.samples().context("sampling the water range ([water])")?;
    let mut problems = vec![problem];
    for w in &samples[1..] {
        let mut scene = r.scene.clone();
        scene.water = w.water.clone();
        let p = DesignProblem::new(scene, r.options, s.source_index, s.range_m)
            .and_then(|p| p.with_margins(s.margins))
            .with_context(|| format!("setting up the design problem in the water {}", w.label()))?;
        problems.push(p);
    }
    let names: Vec<String> = samples.iter().map(|w| w.label()).collect();
    let problem = &problems[0];

    // Step 3: sweep (always, for the report) and choose, or verify the given point. The extra
    // waters are swept at the design range only, unless max-range ranks by their scans.
    let depth = if matches!(s.policy, Policy::MaxRange { .. }) { Depth::Full } else { Depth::DesignRange };
    let mut regions = Vec::with_capacity(problems.len());
    for (k, p) in problems.iter().enumerate() {
        let label = if problems.len() == 1 {
            "sweep".to_string()
        } else {
            format!("sweep, water {}/{}", k + 1, problems.len())
        };
        let bar = Bar::new(&label, crate::progress::quiet());
        let d = if k == 0 { Depth::Full } else { depth };
        regions.push(
            sweep_to(p, s.bounds, d, &bar)
                .with_context(|| format!("sweeping divergence and intensity in the water {}", names[k]))?,
        );
        bar.finish();
    }
    let region = worst_case(&regions);
    let (mode, choice) = match (a.phi_rad, a.intensity_cd) {
        (Some(_), Some(_)) => (Mode::Verified, None),
        // Among the divergences the scenario's lens unit can build (Eq. 10's check).
        _ => (
            Mode::Chosen,
            choose_buildable_over(&regions, s.policy, s.coverage, s.unit.map(|u| u.divergence_rad)),
        ),
    };
    let point = match (a.phi_rad, a.intensity_cd) {
        (Some(phi), Some(i)) => Some((phi, i)),
        _ => choice.map(|c| (c.phi_rad, c.intensity_cd)),
    };
    // The point in every water; the nominal's outcome draws the curves.
    let in_waters: Vec<Outcome> = match point {
        Some((phi, i)) => problems.iter().map(|p| Outcome::new(p, phi, i)).collect::<anyhow::Result<_>>()?,
        None => Vec::new(),
    };
    let binding = binding_water(&in_waters, s.margins);
    let worst = in_waters.get(binding.unwrap_or(0));
    let sign_flip = contrast_sign_flip(&samples, &in_waters);
    let outcome = in_waters.first();
    let paper = Outcome::new(problem, PAPER_POINT.0, PAPER_POINT.1).ok();

    // Step 4: the light source.
    let source = match (outcome, s.unit) {
        (Some(o), Some(unit)) => Some(design_source(o.phi_rad, o.intensity_cd, unit, s.units_per_array)?),
        _ => None,
    };
    let built = match &source {
        Some(d) => Some(Outcome::new(problem, d.unit.divergence_rad, d.total_intensity_cd)?),
        None => None,
    };
    // Eq. 10 fitted to the need: the least units, in the fewest arrays no larger than the given.
    let smallest = match (outcome, s.unit) {
        (Some(o), Some(unit)) => Some(smallest_source(o.phi_rad, o.intensity_cd, unit, s.units_per_array)?),
        _ => None,
    };
    let smallest_record = match (smallest, &built) {
        (Some(d), Some(b)) => Some(SmallestSource {
            units: d.units,
            arrays: d.arrays,
            units_per_array: d.units_per_array,
            i_n_cd: d.total_intensity_cd,
            i_n_over_i_a: d.excess_ratio(),
            detection_distance_m: if source.is_some_and(|g| g.units == d.units) {
                b.detection.detection_distance_m
            } else {
                Outcome::new(problem, d.unit.divergence_rad, d.total_intensity_cd)?
                    .detection
                    .detection_distance_m
            },
        }),
        _ => None,
    };

    let coverage_ok = match (outcome, s.coverage) {
        (Some(o), Some(c)) => o.beam_width_m >= c.min_width_m,
        (Some(_), None) => true,
        (None, _) => false,
    };
    let point_feasible =
        !in_waters.is_empty() && in_waters.iter().all(|o| o.meets(s.margins)) && sign_flip.is_none();
    let feasible = point_feasible && coverage_ok && source.is_none_or(|d| d.feasible());
    let mut infeasible_because = explain(&region, worst, &s, problem, coverage_ok, source.as_ref());
    if let Some((a, b)) = &sign_flip {
        infeasible_because.push(format!(
            "contrast: C changes sign between the waters {a} and {b}, so |C| passes through 0 inside the range"
        ));
    }
    let water = water_record(&r.water_range, &samples, &in_waters, binding);
    let verify = if a.verify {
        verify_design(a, verify_samples, &problems, binding, &in_waters, mode, source.as_ref(), &samples)?
    } else {
        None
    };

    // Files.
    let filled = crate::scenario::to_toml(&r.filled);
    staging.write(
        "scenario.toml",
        format!("# resolved by uwllf {}\n{filled}", env!("CARGO_PKG_VERSION")).as_bytes(),
    )?;
    staging.write("sweep.csv", sweep_csv(&region)?.as_bytes())?;
    if let Some(o) = outcome {
        let ranges = crate::figures::scan_ranges(&o.model);
        let curve: Vec<_> =
            o.model.curve(&ranges)?.iter().map(|e| EvaluationRecord::new(e, &o.model).csv_row()).collect();
        staging.write("range.csv", output::csv_text(&curve)?.as_bytes())?;
    }
    let field = if a.no_field {
        None
    } else {
        let model = match outcome {
            Some(o) => &o.model,
            None => &problem
                .model_at(problem.swept_source().divergence_rad(), problem.swept_source().intensity_cd())?,
        };
        let bar = Bar::new("field map", crate::progress::quiet());
        let design = crate::figures::default_field(model, &bar)?;
        bar.finish();
        // The designed source in its rig's layered field (paper Fig. 1), at a coarser grid.
        let rig = crate::layered::in_context(model)?;
        let layered = crate::layered::figure(&rig.model, &crate::layered::light_map(&rig.model)?, &rig.what)?;
        Some(crate::figures::DesignField { layered, design })
    };
    // The experiment's 100 %: the light source as built, else the design point, else the paper's.
    let experiment_intensity =
        source.map(|d| d.total_intensity_cd).or(outcome.map(|o| o.intensity_cd)).unwrap_or(PAPER_POINT.1);
    let figures = crate::figures::design_figures(
        problem,
        &region,
        outcome,
        paper.as_ref(),
        &s,
        field.as_ref(),
        experiment_intensity,
    )?;
    for fig in &figures {
        staging.write(&format!("plots/{}.svg", fig.name), fig.svg.as_bytes())?;
        staging.write(&format!("plots/{}.png", fig.name), &fig.png)?;
    }

    let mut warnings: Vec<String> = outcome
        .as_ref()
        .map_or(Vec::new(), |o| o.detection.warnings.iter().map(ToString::to_string).collect());
    if mode == Mode::Chosen && outcome.is_none() {
        warnings.push("no point of the sweep meets both thresholds; see infeasible_because".into());
    }
    let edges =
        design_edges(&regions, &names, choice.as_ref(), outcome, source.as_ref(), r.options.scattering);
    warnings.extend(edges.iter().cloned());
    if a.verify && verify.is_none() {
        warnings.push("--verify: no design point to check".into());
    }
    for d in verify.iter().flat_map(|v| &v.designs).filter(|d| d.thresholds == "fails") {
        warnings.push(format!("the Monte Carlo check: the {} {}", d.design, d.thresholds_text));
    }
    // The water where the target is lost first (never detectable counts as nearest).
    let nearest = in_waters.iter().min_by(|a, b| {
        let key = |o: &Outcome| o.detection.detection_distance_m.unwrap_or(-1.0);
        key(a).total_cmp(&key(b))
    });
    let summary = Summary {
        provenance: super::provenance(&loaded),
        mode,
        policy: s.policy.name(),
        feasible,
        point_feasible,
        source_feasible: source.map(|d| d.feasible()),
        coverage_ok,
        coverage_width_m: s.coverage.map(|c| c.min_width_m),
        phi_a_rad: outcome.map(|o| o.phi_rad),
        i_a_cd: outcome.map(|o| o.intensity_cd),
        flux_lm: outcome
            .as_ref()
            .map(|o| o.intensity_cd * uwllf_design::light_source::cone_solid_angle_sr(o.phi_rad)),
        beam_width_m: outcome.map(|o| o.beam_width_m),
        design_range_m: s.range_m,
        design_range_al: r.scene.water.range_al(s.range_m),
        // The worst case over the waters (the one water's values without a range).
        e_rsum_lx: in_waters.iter().map(|o| o.at_design.e_rsum_lx()).reduce(f64::min),
        contrast: in_waters
            .iter()
            .filter_map(|o| o.at_design.contrast)
            .reduce(|a, b| if b.abs() < a.abs() { b } else { a }),
        energy_margin: in_waters.iter().map(Outcome::energy_margin).reduce(f64::min),
        contrast_margin: in_waters.iter().filter_map(Outcome::contrast_margin).reduce(f64::min),
        energy_margin_required: s.margins.energy(),
        contrast_margin_required: s.margins.contrast(),
        detection_distance_m: nearest.and_then(|o| o.detection.detection_distance_m),
        detection_distance_al: nearest.and_then(|o| o.detection.detection_distance_al),
        limited_by: nearest.map(|o| o.detection.limited_by.name()),
        dof_intervals_m: outcome
            .as_ref()
            .map_or(Vec::new(), |o| o.detection.dof_intervals_m.iter().map(|&(a, b)| [a, b]).collect()),
        full_dof: outcome.map(|o| o.detection.full_dof),
        units: source.map(|d| d.units),
        arrays: source.map(|d| d.arrays),
        units_per_array: source.map(|d| d.units_per_array),
        unit_intensity_cd: source.map(|d| d.unit.intensity_cd),
        unit_divergence_rad: source.map(|d| d.unit.divergence_rad),
        i_n_cd: source.map(|d| d.total_intensity_cd),
        i_n_over_i_a: source.map(|d| d.excess_ratio()),
        built_source_detection_distance_m: built.as_ref().and_then(|b| b.detection.detection_distance_m),
        smallest_source: smallest_record,
        feasible_points: Some(region.feasible_count()),
        sweep_points: Some(region.cells.len()),
        infeasible_because: infeasible_because.clone(),
        per_level: outcome.map(|o| EvaluationRecord::new(&o.at_design, &o.model).per_level),
        paper_point: PaperPoint {
            phi_rad: PAPER_POINT.0,
            intensity_cd: PAPER_POINT.1,
            feasible: paper.as_ref().is_some_and(|p| p.meets(s.margins)),
            contrast: paper.as_ref().and_then(|p| p.at_design.contrast),
            e_rsum_lx: paper.as_ref().map_or(0.0, |p| p.at_design.e_rsum_lx()),
            detection_distance_m: paper.as_ref().and_then(|p| p.detection.detection_distance_m),
        },
        output_dir: a.output_dir.display().to_string(),
        files: Vec::new(),
        warnings,
        edges,
        water,
        verify,
    };
    let detection_record = outcome.map(|o| DetectionRecord::new(&o.detection, &o.model));
    let rows = summary_rows(&summary);
    let html = crate::figures::design_report(
        &crate::figures::DesignReport {
            rows: &rows,
            infeasible: &infeasible_because,
            warnings: &summary.warnings,
            detection: detection_record.as_ref(),
            source: source.as_ref().zip(smallest.as_ref()),
            per_level: summary.per_level.as_ref(),
            water: (summary.water.samples.len() > 1).then(|| water_table(&summary.water)),
            scenario_name: &loaded.resolved.name,
            verify: summary.verify.as_ref(),
        },
        &figures,
    );
    staging.write("report.html", html.as_bytes())?;
    let mut files: Vec<String> = staging.files().iter().map(|p| p.display().to_string()).collect();
    files.push("summary.json".into());
    files.sort();
    let summary = Summary { files, ..summary };
    let json = serde_json::to_string_pretty(&summary)? + "\n";
    staging.write("summary.json", json.as_bytes())?;
    let dir = staging.commit()?;

    let text = match a.format {
        Format::Json => json,
        Format::Csv => output::csv_text(&[serde_json::json!({
            "phi_a_rad": summary.phi_a_rad, "i_a_cd": summary.i_a_cd, "feasible": summary.feasible,
            "detection_distance_m": summary.detection_distance_m, "detection_distance_al": summary.detection_distance_al,
            "limited_by": summary.limited_by, "energy_margin": summary.energy_margin, "contrast_margin": summary.contrast_margin,
            "units": summary.units, "arrays": summary.arrays, "i_n_cd": summary.i_n_cd,
        })])
        .unwrap_or_default(),
        Format::Table => {
            // The edges are the design's own caveats: they go in its table, the rest to stderr.
            let others: Vec<String> =
                summary.warnings.iter().filter(|w| !summary.edges.contains(w)).cloned().collect();
            super::print_warnings(&others);
            let mut rows = summary_rows(&summary);
            rows.extend(summary.edges.iter().map(|e| ("caution".to_string(), e.clone())));
            rows.extend(summary.verify.iter().flat_map(super::verify::VerifyRecord::rows));
            rows.push(("report".into(), dir.join("report.html").display().to_string()));
            output::key_value_table(&rows)
        }
    };
    output::emit(&text, None)?;
    Ok(if feasible { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn summary_rows(s: &Summary) -> Vec<(String, String)> {
    let mut rows = vec![
        ("scenario".to_string(), s.provenance.scenario_name.to_string()),
        ("mode".into(), format!("{:?}", s.mode).to_lowercase() + &format!(" (policy {})", s.policy)),
        ("design range".into(), format!("{} m = {} AL", num(s.design_range_m), num(s.design_range_al))),
        ("feasible".into(), s.feasible.to_string()),
    ];
    if let (Some(phi), Some(i)) = (s.phi_a_rad, s.i_a_cd) {
        rows.push(("φ_A".into(), format!("{} rad = {}°", num(phi), num(phi.to_degrees()))));
        rows.push(("I_A".into(), format!("{} cd (flux {} lm)", num(i), opt_num(s.flux_lm))));
        rows.push((
            "E_Rsum at design".into(),
            format!(
                "{} lx (margin ×{}, required ×{})",
                opt_num(s.e_rsum_lx),
                opt_num(s.energy_margin),
                num(s.energy_margin_required)
            ),
        ));
        rows.push((
            "C at design".into(),
            format!(
                "{} (margin ×{}, required ×{})",
                opt_num(s.contrast),
                opt_num(s.contrast_margin),
                num(s.contrast_margin_required)
            ),
        ));
        rows.push((
            "beam width at design".into(),
            format!(
                "{} m (coverage {})",
                opt_num(s.beam_width_m),
                if s.coverage_ok { "met" } else { "not met" }
            ),
        ));
        rows.push((
            "detection distance".into(),
            format!(
                "{} m = {} AL, limited by {}",
                opt_num(s.detection_distance_m),
                opt_num(s.detection_distance_al),
                s.limited_by.unwrap_or("-")
            ),
        ));
        let dof: Vec<String> =
            s.dof_intervals_m.iter().map(|[a, b]| format!("[{}, {}] m", num(*a), num(*b))).collect();
        rows.push((
            "depth of field".into(),
            format!("{} (full: {})", dof.join(", "), s.full_dof.unwrap_or(false)),
        ));
    }
    if let (Some(n), Some(arrays), Some(i_n)) = (s.units, s.arrays, s.i_n_cd) {
        rows.push((
            "light source (Eq. 10)".into(),
            format!(
                "{n} units of {} cd at {} rad in {arrays} arrays: I_n = {} cd = ×{} the need ({})",
                opt_num(s.unit_intensity_cd),
                opt_num(s.unit_divergence_rad),
                num(i_n),
                opt_num(s.i_n_over_i_a),
                if s.source_feasible == Some(true) { "φ' <= φ_A and I_n >= I_A" } else { "checks fail" }
            ),
        ));
        rows.push(("built source DD".into(), format!("{} m", opt_num(s.built_source_detection_distance_m))));
        if let (Some(f), Some(unit_cd), Some(i_a)) = (s.smallest_source, s.unit_intensity_cd, s.i_a_cd) {
            let mut text = format!(
                "{} unit{} in {} array{} of {}: I_n = {} cd = ×{} the need, DD {} m",
                f.units,
                if f.units == 1 { "" } else { "s" },
                f.arrays,
                if f.arrays == 1 { "" } else { "s" },
                f.units_per_array,
                num(f.i_n_cd),
                num(f.i_n_over_i_a),
                opt_num(f.detection_distance_m)
            );
            if f.units == 1 && f.i_n_over_i_a > 2.0 {
                text += &format!(
                    "; one unit of {} cd alone is ×{} the need: a unit of {} cd would fit it",
                    num(unit_cd),
                    num(f.i_n_over_i_a),
                    num(i_a)
                );
            }
            rows.push(("smallest source that fits".into(), text));
        }
    }
    if s.water.samples.len() > 1 {
        rows.push(("water".into(), s.water.sampling.clone()));
        if let Some(w) = s.water.binding.and_then(|k| s.water.samples.get(k)) {
            rows.push((
                "binding water".into(),
                format!(
                    "c = {} 1/m, albedo = {}, {}{}: margins ×{} (energy), ×{} (contrast)",
                    num(w.c_per_m),
                    num(w.albedo),
                    w.phase,
                    if w.centre { " (centre)" } else { "" },
                    opt_num(w.energy_margin),
                    opt_num(w.contrast_margin)
                ),
            ));
        }
    }
    if let (Some(f), Some(n)) = (s.feasible_points, s.sweep_points) {
        rows.push(("sweep".into(), format!("{f} of {n} (φ, I) points meet both thresholds")));
    }
    rows.push((
        "paper's point".into(),
        format!(
            "φ = 0.14 rad, I = 2.24e5 cd: {} (C = {}, DD = {} m)",
            if s.paper_point.feasible { "feasible" } else { "infeasible" },
            opt_num(s.paper_point.contrast),
            opt_num(s.paper_point.detection_distance_m)
        ),
    ));
    for why in &s.infeasible_because {
        rows.push(("infeasible because".into(), why.clone()));
    }
    rows
}

/// Why there is no feasible design, in numbers.
fn explain(
    region: &FeasibleRegion,
    outcome: Option<&Outcome>,
    s: &DesignSettings,
    problem: &DesignProblem,
    coverage_ok: bool,
    source: Option<&SourceDesign>,
) -> Vec<String> {
    let t = &region.required;
    let (e_th, c_th) = required_labels(s.margins, t);
    let mut why = Vec::new();
    match outcome {
        Some(o) => {
            let r_design = num(problem.design_range_m());
            let e = o.at_design.e_rsum_lx();
            if !(o.at_design.energy_ok && o.energy_margin() >= s.margins.energy() * (1.0 - 1e-9)) {
                why.push(format!(
                    "energy: E_Rsum = {} lx at {r_design} m, {:.1} % below {e_th}",
                    num(e),
                    100.0 * (1.0 - e / t.energy_lx()),
                ));
            }
            let c_short = o.contrast_margin().is_some_and(|m| m < s.margins.contrast() * (1.0 - 1e-9));
            if !o.at_design.contrast_ok || c_short {
                let c = o.at_design.contrast.map(f64::abs);
                why.push(format!(
                    "contrast: |C| = {} at {r_design} m, {:.1} % below {c_th}",
                    c.map_or("undefined".into(), num),
                    100.0 * (1.0 - c.unwrap_or(0.0) / t.contrast()),
                ));
            }
            if !coverage_ok && let Some(c) = s.coverage {
                why.push(format!(
                    "coverage: the beam is {} m wide at the design point, less than {} m",
                    num(o.beam_width_m),
                    num(c.min_width_m)
                ));
            }
            if let Some(d) = source {
                if !d.divergence_ok {
                    why.push(format!(
                        "light source: unit divergence {} rad > φ_A = {} rad",
                        num(d.unit.divergence_rad),
                        num(o.phi_rad)
                    ));
                }
                if !d.intensity_ok {
                    why.push(format!(
                        "light source: I_n = {} cd < I_A = {} cd",
                        num(d.total_intensity_cd),
                        num(o.intensity_cd)
                    ));
                }
            }
        }
        None => {
            let best_e = region.cells.iter().map(|c| c.e_rsum_lx).fold(0.0, f64::max);
            let best_c = region.cells.iter().filter_map(|c| c.contrast.map(f64::abs)).fold(0.0, f64::max);
            if best_e < t.energy_lx() {
                why.push(format!(
                    "energy: the most any swept point receives is {} lx, {:.1} % below {e_th} (raise --intensity-max-cd)",
                    num(best_e),
                    100.0 * (1.0 - best_e / t.energy_lx()),
                ));
            }
            if best_c < t.contrast() {
                why.push(format!(
                    "contrast: the best |C| of any swept point is {}, {:.1} % below {c_th}",
                    num(best_c),
                    100.0 * (1.0 - best_c / t.contrast()),
                ));
            }
            if why.is_empty() {
                let covered = region
                    .rows
                    .iter()
                    .filter(|r| s.coverage.is_none_or(|c| r.beam_width_m >= c.min_width_m))
                    .count();
                why.push(format!(
                    "each threshold is met somewhere, never both at once under the coverage constraint \
                     ({} of {} divergences wide enough, {} feasible points in all)",
                    covered,
                    region.rows.len(),
                    region.feasible_count()
                ));
            }
        }
    }
    why
}

/// The caveats of the design's place (uwllf_design::edge): bounds and neighbours of a chosen
/// point, and under Duntley's model the divergences near `F(φ) = 0`.
fn design_edges(
    regions: &[FeasibleRegion],
    names: &[String],
    choice: Option<&uwllf_design::Choice>,
    outcome: Option<&Outcome>,
    source: Option<&SourceDesign>,
    scattering: uwllf_model::Scattering,
) -> Vec<String> {
    use uwllf_design::edge::{Edge, edges, near_spread_factor_zero};
    let mut out: Vec<Edge> = choice.map_or(Vec::new(), |c| edges(regions, names, c));
    if scattering == uwllf_model::Scattering::Duntley {
        let divergences =
            [("φ_A", outcome.map(|o| o.phi_rad)), ("the unit's φ'", source.map(|d| d.unit.divergence_rad))];
        for (what, phi) in divergences {
            if let Some(phi) = phi.filter(|&p| near_spread_factor_zero(p)) {
                out.push(Edge::NearSpreadFactorZero { what, divergence_rad: phi });
            }
        }
    }
    out.iter().map(ToString::to_string).collect()
}

/// `--verify`: the Monte Carlo's check of the point and of the source Eq. 10 builds, in the
/// binding water (the nominal without a range). `None` when there is no point to check.
#[allow(clippy::too_many_arguments)]
fn verify_design(
    a: &DesignArgs,
    samples: u64,
    problems: &[DesignProblem],
    binding: Option<usize>,
    in_waters: &[Outcome],
    mode: Mode,
    source: Option<&SourceDesign>,
    waters: &[uwllf_design::WaterSample],
) -> anyhow::Result<Option<super::verify::VerifyRecord>> {
    use super::verify::{Candidate, Settings};
    let b = binding.unwrap_or(0);
    let (Some(point), Some(problem)) = (in_waters.get(b), problems.get(b)) else { return Ok(None) };
    let mut candidates = vec![Candidate {
        what: if mode == Mode::Chosen { "chosen point" } else { "given point" },
        phi_rad: point.phi_rad,
        intensity_cd: point.intensity_cd,
        scene: problem.scene_at(point.phi_rad, point.intensity_cd)?,
        model_detection_distance_m: point.detection.detection_distance_m,
    }];
    if let Some(d) = source {
        let (phi, i) = (d.unit.divergence_rad, d.total_intensity_cd);
        candidates.push(Candidate {
            what: "built source (Eq. 10)",
            phi_rad: phi,
            intensity_cd: i,
            scene: problem.scene_at(phi, i)?,
            model_detection_distance_m: Outcome::new(problem, phi, i)?.detection.detection_distance_m,
        });
    }
    let required = problem.required_thresholds();
    let transport = TransportOptions::from(&a.transport);
    let settings = Settings {
        samples,
        transport: &transport,
        options: *problem.options(),
        design_range_m: problem.design_range_m(),
        required_energy_lx: required.energy_lx(),
        required_contrast: required.contrast(),
        water: waters.get(b).map_or(String::new(), |w| {
            format!("c = {} 1/m, albedo = {}, {}", num(w.c_per_m), num(w.albedo), w.phase)
        }),
    };
    let total = super::verify::total_paths(&settings, &candidates);
    let bar = Bar::new("verify", crate::progress::quiet());
    let record = super::verify::run(&settings, &candidates, &|done, note| bar.set(done, total, note))?;
    bar.finish();
    Ok(Some(record))
}

/// The water whose margin over the requirement, `min(E / (X E_th), |C| / (Y C_th))`, is least.
fn binding_water(in_waters: &[Outcome], m: uwllf_design::Margins) -> Option<usize> {
    let slack = |o: &Outcome| {
        let e = o.energy_margin() / m.energy();
        o.contrast_margin().map_or(e, |c| e.min(c / m.contrast()))
    };
    (0..in_waters.len()).min_by(|&a, &b| slack(&in_waters[a]).total_cmp(&slack(&in_waters[b])))
}

/// Two waters of one phase function whose contrasts have opposite signs: `C` is continuous
/// in `c` and the albedo, so `|C|` is 0 somewhere between them, inside the range.
fn contrast_sign_flip(
    samples: &[uwllf_design::WaterSample],
    in_waters: &[Outcome],
) -> Option<(String, String)> {
    for (i, (si, oi)) in samples.iter().zip(in_waters).enumerate() {
        for (sj, oj) in samples.iter().zip(in_waters).skip(i + 1) {
            if let (Some(a), Some(b)) = (oi.at_design.contrast, oj.at_design.contrast)
                && si.phase == sj.phase
                && a * b < 0.0
            {
                return Some((si.label(), sj.label()));
            }
        }
    }
    None
}

fn water_record(
    range: &uwllf_design::WaterRange,
    samples: &[uwllf_design::WaterSample],
    in_waters: &[Outcome],
    binding: Option<usize>,
) -> WaterRecord {
    let samples = samples
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let o = in_waters.get(k);
            WaterSampleRecord {
                c_per_m: w.c_per_m,
                albedo: w.albedo,
                phase: w.phase.clone(),
                centre: w.centre,
                e_rsum_lx: o.map(|o| o.at_design.e_rsum_lx()),
                contrast: o.and_then(|o| o.at_design.contrast),
                energy_margin: o.map(Outcome::energy_margin),
                contrast_margin: o.and_then(Outcome::contrast_margin),
                detection_distance_m: o.and_then(|o| o.detection.detection_distance_m),
                binding: binding == Some(k),
            }
        })
        .collect();
    WaterRecord { sampling: range.sampling(), binding, samples }
}

/// The report's table of the sampled waters: the sampling, the header and a row a water.
fn water_table(w: &WaterRecord) -> (String, Vec<Vec<String>>) {
    let rows = w
        .samples
        .iter()
        .map(|x| {
            vec![
                num(x.c_per_m),
                num(x.albedo),
                x.phase.clone(),
                if x.centre { "centre" } else { "corner" }.into(),
                opt_num(x.e_rsum_lx),
                opt_num(x.contrast),
                format!("×{}", opt_num(x.energy_margin)),
                format!("×{}", opt_num(x.contrast_margin)),
                opt_num(x.detection_distance_m),
                if x.binding { "binds" } else { "" }.into(),
            ]
        })
        .collect();
    (w.sampling.clone(), rows)
}

/// How the required thresholds read in a message: `E_th = 0.005 lx` without a margin,
/// `2 × E_th = 0.01 lx` with one.
fn required_labels(m: uwllf_design::Margins, t: &uwllf_model::Thresholds) -> (String, String) {
    let times = |x: f64| if x == 1.0 { String::new() } else { format!("{} × ", num(x)) };
    (
        format!("{}E_th = {} lx", times(m.energy()), num(t.energy_lx())),
        format!("{}C_th = {}", times(m.contrast()), num(t.contrast())),
    )
}

fn sweep_csv(region: &FeasibleRegion) -> anyhow::Result<String> {
    #[derive(Serialize)]
    struct Row {
        phi_rad: f64,
        intensity_cd: f64,
        e_rsum_lx: f64,
        contrast: Option<f64>,
        energy_ok: bool,
        contrast_ok: bool,
        feasible: bool,
        beam_width_m: f64,
        detection_distance_m: Option<f64>,
        limited_by: &'static str,
    }
    let mut rows = Vec::with_capacity(region.cells.len());
    for (i, row) in region.rows.iter().enumerate() {
        for (j, &intensity) in region.intensities_cd.iter().enumerate() {
            let c = region.cell(i, j);
            rows.push(Row {
                phi_rad: row.phi_rad,
                intensity_cd: intensity,
                e_rsum_lx: c.e_rsum_lx,
                contrast: c.contrast,
                energy_ok: c.energy_ok,
                contrast_ok: c.contrast_ok,
                feasible: c.feasible(),
                beam_width_m: row.beam_width_m,
                detection_distance_m: c.detection_distance_m,
                limited_by: c.limited_by.map_or("", uwllf_model::Limit::name),
            });
        }
    }
    output::csv_text(&rows)
}
