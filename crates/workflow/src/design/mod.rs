//! The design method of docs/model.md §8 end to end (the paper's Section II-B and Fig. 2):
//! sweep the swept source's divergence `φ` and intensity `I` at the design range in every
//! sampled water, choose a point by the policy (or evaluate a given one), evaluate it exactly
//! (Eq. 1–7), split it over lens light sources in arrays (Eq. 10), check the coverage and say
//! why a design is infeasible; optionally check it by Monte Carlo ([`verify`]). [`design`]
//! returns all of it as data ([`Design`], whose [`Summary`] is `summary.json`); nothing here
//! prints. [`Design::write`] writes the report directory the `uwllf design` command writes:
//! `scenario.toml`, `sweep.csv`, `range.csv`, `plots/`, `report.html`, `summary.json`.
//!
//! The fronts (the `uwllf` binary, the Python module) turn their arguments into a [`Request`],
//! draw the progress an [`Observer`] is told, and print or return the summary.

pub mod figures;
mod outcome;
mod reasons;
pub mod report;
mod summary;
mod sweep_csv;
pub mod verify;

use uwllf_design::policy::choose_buildable_over;
use uwllf_design::sweep::{Depth, sweep_to, worst_case};
use uwllf_design::{
    Choice, DesignProblem, FeasibleRegion, Policy, SourceDesign, WaterSample, design_source, smallest_source,
};
use uwllf_model::record::{DetectionRecord, EvaluationRecord};
use uwllf_report::num;
use uwllf_scenario::Loaded;
use uwllf_scenario::resolve::DesignSettings;

use crate::check::Precision;
use crate::error::{Error, Result};
use crate::staging::Staging;
use crate::transport::TransportOptions;

pub use figures::{DesignField, design_figures};
pub use outcome::{Mode, Outcome};
pub use report::{DesignReport, design_report};
pub use summary::{PaperPoint, SmallestSource, Summary, WaterRecord, WaterSampleRecord, water_table};
pub use sweep_csv::sweep_csv;

/// The paper's own design point `(φ [rad], I [cd])` (Eq. 8–9).
pub const PAPER_POINT: (f64, f64) = (0.14, 2.24e5);

/// What to design: the settings, and what to do besides choosing.
#[derive(Debug, Clone)]
pub struct Request {
    /// The scenario's `[design]` with the front's overrides applied.
    pub settings: DesignSettings,
    /// A given point `(φ_A [rad], I_A [cd])` to evaluate instead of choosing from the sweep
    /// (mode `verified`).
    pub point: Option<(f64, f64)>,
    /// Compute the field maps of the report (the slowest part of a design).
    pub field: bool,
    /// The Monte Carlo's check of the design ([`verify`]), when wanted.
    pub verify: Option<VerifyRequest>,
}

/// The Monte Carlo's check of a design: its paths and transport options.
#[derive(Debug, Clone)]
pub struct VerifyRequest {
    /// Paths per range and run at the design range ([`verify::DEFAULT_SAMPLES`] by default).
    pub samples: u64,
    /// The transport's options.
    pub transport: TransportOptions,
    /// The design range's run and the background's taken on, in rounds, to a relative standard
    /// error (`--target-error`, with `--max-samples`) instead of their fixed counts; `None`:
    /// the counts.
    pub precision: Option<Precision>,
}

impl Request {
    /// Checks what can be checked before anything is swept or written: the given point and
    /// the Monte Carlo check's arguments.
    pub fn check(&self) -> Result<()> {
        if let Some((phi, i)) = self.point {
            if !(phi.is_finite() && phi > 0.0 && phi < std::f64::consts::PI) {
                return Err(Error::InvalidOption(format!("phi_rad must lie in (0, π), got {phi} rad")));
            }
            if !(i.is_finite() && i > 0.0) {
                return Err(Error::InvalidOption(format!(
                    "intensity_cd must be positive and finite, got {i} cd"
                )));
            }
        }
        if let Some(v) = &self.verify {
            verify::check_samples("--samples", v.samples)?;
            if let Some(p) = v.precision {
                p.check()?;
            }
            v.transport.settings()?;
            v.transport.estimator()?;
        }
        Ok(())
    }
}

// The design's observer is the one every workflow reports to.
pub use crate::observer::{Observer, Silent, Stage};

/// A design, as data: the sweeps, the point in every water, the light source, the summary.
pub struct Design<'a> {
    /// The scenario designed for.
    pub loaded: &'a Loaded,
    /// The settings used.
    pub settings: DesignSettings,
    /// The design problem in each sampled water, the nominal first.
    pub problems: Vec<DesignProblem>,
    /// The sampled waters, the nominal first.
    pub waters: Vec<WaterSample>,
    /// The sweep in each water (the extra waters at the design range only, unless max-range).
    pub regions: Vec<FeasibleRegion>,
    /// The worst case over the waters: what the policy chose from and the report shows.
    pub region: FeasibleRegion,
    /// The policy's choice (mode `chosen` with a feasible point).
    pub choice: Option<Choice>,
    /// The point in every water, the nominal first (empty without a point).
    pub in_waters: Vec<Outcome>,
    /// The paper's point in the nominal water.
    pub paper: Option<Outcome>,
    /// The light source of Eq. 10 with the scenario's `units_per_array` (with a unit).
    pub source: Option<SourceDesign>,
    /// The smallest build that meets `I_A` (with a unit).
    pub smallest: Option<SourceDesign>,
    /// The report's fields (with [`Request::field`]).
    pub field: Option<DesignField>,
    /// The summary (`output_dir` and `files` empty until [`Design::write`]).
    pub summary: Summary<'a>,
}

/// Runs the design method on `loaded` as `request` asks, telling `observer` its progress.
pub fn design<'a>(loaded: &'a Loaded, request: &Request, observer: &dyn Observer) -> Result<Design<'a>> {
    request.check()?;
    let r = &loaded.resolved;
    let s = request.settings.clone();
    let setup = |scene: uwllf_optics::Scene, which: &str| {
        DesignProblem::new(scene, r.options, s.source_index, s.range_m)
            .and_then(|p| p.with_margins(s.margins))
            .map_err(|e| Error::model(format!("setting up the design problem{which}"), e))
    };
    let problem = setup(r.scene.clone(), "")?;

    // The waters the design must hold in: the nominal (the scene's, the centre) first.
    let samples =
        r.water_range.samples().map_err(|e| Error::model("sampling the water range ([water])", e))?;
    let mut problems = vec![problem];
    for w in &samples[1..] {
        let mut scene = r.scene.clone();
        scene.water = w.water.clone();
        problems.push(setup(scene, &format!(" in the water {}", w.label()))?);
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
        let stage = observer.stage(&label);
        let d = if k == 0 { Depth::Full } else { depth };
        regions.push(sweep_to(p, s.bounds, d, &*stage).map_err(|e| {
            Error::model(format!("sweeping divergence and intensity in the water {}", names[k]), e)
        })?);
    }
    let region = worst_case(&regions);
    let (mode, choice) = match request.point {
        Some(_) => (Mode::Verified, None),
        // Among the divergences the scenario's lens unit can build (Eq. 10's check).
        None => (
            Mode::Chosen,
            choose_buildable_over(&regions, s.policy, s.coverage, s.unit.map(|u| u.divergence_rad)),
        ),
    };
    let point = request.point.or(choice.map(|c| (c.phi_rad, c.intensity_cd)));
    // The point in every water; the nominal's outcome draws the curves.
    let in_waters: Vec<Outcome> = match point {
        Some((phi, i)) => problems.iter().map(|p| Outcome::new(p, phi, i)).collect::<Result<_>>()?,
        None => Vec::new(),
    };
    let binding = reasons::binding_water(&in_waters, s.margins);
    let worst = in_waters.get(binding.unwrap_or(0));
    let sign_flip = reasons::contrast_sign_flip(&samples, &in_waters);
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
    let mut infeasible_because = reasons::explain(&region, worst, &s, problem, coverage_ok, source.as_ref());
    if let Some((a, b)) = &sign_flip {
        infeasible_because.push(format!(
            "contrast: C changes sign between the waters {a} and {b}, so |C| passes through 0 inside the range"
        ));
    }
    let water = reasons::water_record(&r.water_range, &samples, &in_waters, binding);
    let verify = match &request.verify {
        Some(v) => {
            check_design(v, &problems, binding, &in_waters, mode, source.as_ref(), &samples, observer)?
        }
        None => None,
    };
    let field = if request.field {
        let model = match outcome {
            Some(o) => &o.model,
            None => &problem
                .model_at(problem.swept_source().divergence_rad(), problem.swept_source().intensity_cd())?,
        };
        let design = {
            let stage = observer.stage("field map");
            crate::figures::default_field(model, &*stage)?
        };
        // The designed source in its rig's layered field (paper Fig. 1), at a coarser grid.
        let rig = crate::layered::in_context(model)?;
        let layered = crate::layered::figure(&rig.model, &crate::layered::light_map(&rig.model)?, &rig.what)?;
        Some(DesignField { layered, design })
    } else {
        None
    };

    let mut warnings: Vec<String> = outcome
        .as_ref()
        .map_or(Vec::new(), |o| o.detection.warnings.iter().map(ToString::to_string).collect());
    if mode == Mode::Chosen && outcome.is_none() {
        warnings.push("no point of the sweep meets both thresholds; see infeasible_because".into());
    }
    let edges = reasons::design_edges(
        &regions,
        &names,
        choice.as_ref(),
        outcome,
        source.as_ref(),
        r.options.scattering,
    );
    warnings.extend(edges.iter().cloned());
    if request.verify.is_some() && verify.is_none() {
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
        provenance: loaded.provenance(),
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
        infeasible_because,
        per_level: outcome.map(|o| EvaluationRecord::new(&o.at_design, &o.model).per_level),
        paper_point: PaperPoint {
            phi_rad: PAPER_POINT.0,
            intensity_cd: PAPER_POINT.1,
            feasible: paper.as_ref().is_some_and(|p| p.meets(s.margins)),
            contrast: paper.as_ref().and_then(|p| p.at_design.contrast),
            e_rsum_lx: paper.as_ref().map_or(0.0, |p| p.at_design.e_rsum_lx()),
            detection_distance_m: paper.as_ref().and_then(|p| p.detection.detection_distance_m),
        },
        output_dir: String::new(),
        files: Vec::new(),
        warnings,
        edges,
        water,
        verify,
    };
    Ok(Design {
        loaded,
        settings: s,
        problems,
        waters: samples,
        regions,
        region,
        choice,
        in_waters,
        paper,
        source,
        smallest,
        field,
        summary,
    })
}

impl Design<'_> {
    /// The design point in the nominal water (`None` without a point).
    pub fn outcome(&self) -> Option<&Outcome> {
        self.in_waters.first()
    }

    /// The report's figures (the field maps with [`Request::field`]).
    pub fn figures(&self) -> Result<Vec<crate::figures::Figure>> {
        let outcome = self.outcome();
        // The experiment's 100 %: the light source as built, else the design point, else the paper's.
        let experiment_intensity = self
            .source
            .map(|d| d.total_intensity_cd)
            .or(outcome.map(|o| o.intensity_cd))
            .unwrap_or(PAPER_POINT.1);
        design_figures(
            &self.problems[0],
            &self.region,
            outcome,
            self.paper.as_ref(),
            &self.settings,
            self.field.as_ref(),
            experiment_intensity,
        )
    }

    /// `range.csv`: the design against the ranges of its detection scan (`None` without a point).
    pub fn range_csv(&self) -> Result<Option<String>> {
        let Some(o) = self.outcome() else { return Ok(None) };
        let ranges = crate::figures::scan_ranges(&o.model);
        let curve: Vec<_> =
            o.model.curve(&ranges)?.iter().map(|e| EvaluationRecord::new(e, &o.model).csv_row()).collect();
        Ok(Some(crate::table::csv_text(&curve)?))
    }

    /// The report's HTML with `figures`.
    pub fn report_html(&self, figures: &[crate::figures::Figure]) -> String {
        let s = &self.summary;
        let detection_record = self.outcome().map(|o| DetectionRecord::new(&o.detection, &o.model));
        let rows = s.rows();
        design_report(
            &DesignReport {
                rows: &rows,
                infeasible: &s.infeasible_because,
                warnings: &s.warnings,
                detection: detection_record.as_ref(),
                source: self.source.as_ref().zip(self.smallest.as_ref()),
                per_level: s.per_level.as_ref(),
                water: (s.water.samples.len() > 1).then(|| water_table(&s.water)),
                scenario_name: &self.loaded.resolved.name,
                verify: s.verify.as_ref(),
            },
            figures,
        )
    }

    /// Writes the report into `staging` (begun for `design`; commit it after): the resolved
    /// scenario, the sweep, the design against range, the plots, the HTML and `summary.json`.
    /// The summary's `output_dir` becomes `output_dir` and its `files` what was written; the
    /// summary is returned with its JSON as written.
    pub fn write(&mut self, staging: &mut Staging, output_dir: &str) -> Result<String> {
        let r = &self.loaded.resolved;
        let filled = uwllf_scenario::to_toml(&r.filled);
        staging.write(
            "scenario.toml",
            format!("# resolved by uwllf {}\n{filled}", env!("CARGO_PKG_VERSION")).as_bytes(),
        )?;
        staging.write("sweep.csv", sweep_csv(&self.region)?.as_bytes())?;
        if let Some(csv) = self.range_csv()? {
            staging.write("range.csv", csv.as_bytes())?;
        }
        let figures = self.figures()?;
        for fig in &figures {
            staging.write(&format!("plots/{}.svg", fig.name), fig.svg.as_bytes())?;
            staging.write(&format!("plots/{}.png", fig.name), &fig.png)?;
        }
        staging.write("report.html", self.report_html(&figures).as_bytes())?;
        let mut files: Vec<String> = staging.files().iter().map(|p| p.display().to_string()).collect();
        files.push("summary.json".into());
        files.sort();
        self.summary.files = files;
        self.summary.output_dir = output_dir.to_string();
        let json = self.summary.json()?;
        staging.write("summary.json", json.as_bytes())?;
        Ok(json)
    }
}

impl Summary<'_> {
    /// The summary as `summary.json` holds it: pretty JSON with a final newline.
    pub fn json(&self) -> Result<String> {
        serde_json::to_string_pretty(self)
            .map(|j| j + "\n")
            .map_err(|e| Error::Io { what: "formatting summary.json".into(), error: e.into() })
    }
}

/// The Monte Carlo's check of the point and of the source Eq. 10 builds, in the binding water
/// (the nominal without a range). `None` when there is no point to check.
#[allow(clippy::too_many_arguments)]
fn check_design(
    v: &VerifyRequest,
    problems: &[DesignProblem],
    binding: Option<usize>,
    in_waters: &[Outcome],
    mode: Mode,
    source: Option<&SourceDesign>,
    waters: &[WaterSample],
    observer: &dyn Observer,
) -> Result<Option<verify::VerifyRecord>> {
    use verify::{Candidate, Settings};
    let b = binding.unwrap_or(0);
    let (Some(point), Some(problem)) = (in_waters.get(b), problems.get(b)) else { return Ok(None) };
    let scene_at = |phi: f64, i: f64| {
        problem.scene_at(phi, i).map_err(|e| Error::model("the design's scene for the Monte Carlo check", e))
    };
    let mut candidates = vec![Candidate {
        what: if mode == Mode::Chosen { "chosen point" } else { "given point" },
        phi_rad: point.phi_rad,
        intensity_cd: point.intensity_cd,
        scene: scene_at(point.phi_rad, point.intensity_cd)?,
        model_detection_distance_m: point.detection.detection_distance_m,
    }];
    if let Some(d) = source {
        let (phi, i) = (d.unit.divergence_rad, d.total_intensity_cd);
        candidates.push(Candidate {
            what: "built source (Eq. 10)",
            phi_rad: phi,
            intensity_cd: i,
            scene: scene_at(phi, i)?,
            model_detection_distance_m: Outcome::new(problem, phi, i)?.detection.detection_distance_m,
        });
    }
    let required = problem.required_thresholds();
    let settings = Settings {
        samples: v.samples,
        precision: v.precision,
        transport: &v.transport,
        options: *problem.options(),
        design_range_m: problem.design_range_m(),
        required_energy_lx: required.energy_lx(),
        required_contrast: required.contrast(),
        water: waters.get(b).map_or(String::new(), |w| {
            format!("c = {} 1/m, albedo = {}, {}", num(w.c_per_m), num(w.albedo), w.phase)
        }),
    };
    let total = verify::total_paths(&settings, &candidates);
    let stage = observer.stage("verify");
    let record = verify::run(&settings, &candidates, &|done, note| stage.note(done, total, note), &|| {
        stage.cancelled()
    })?;
    Ok(Some(record))
}
