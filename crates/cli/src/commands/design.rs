//! `uwllf design`: the design method of docs/model.md §8 end to end, with its report. The
//! method is the library's (`uwllf_workflow::design`, which says what it computes and writes);
//! this front turns the arguments into its request, draws the progress bars, prints the
//! summary and sets the exit code (1 when the design is infeasible).

use std::process::ExitCode;

use anyhow::Context;
use uwllf_design::{Coverage, Policy, SweepBounds, Unit};
use uwllf_workflow::check::Precision;
use uwllf_workflow::design::{self, Request, VerifyRequest};
use uwllf_workflow::transport::TransportOptions;

use crate::args::{DesignArgs, PolicyArg};
use crate::output::{self, Format};
use crate::progress::Stages;
use crate::scenario::resolve::DesignSettings;
use crate::staging::Staging;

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
    let request = Request {
        settings: s,
        point: a.phi_rad.zip(a.intensity_cd),
        field: !a.no_field,
        verify: a.verify.then(|| {
            let samples = a.samples.unwrap_or(design::verify::DEFAULT_SAMPLES);
            VerifyRequest {
                samples,
                transport: TransportOptions::from(&a.transport),
                precision: a.target_error.map(|f| Precision::to_target(f, a.max_samples, samples)),
            }
        }),
    };
    // The check's arguments before anything is swept or written.
    request.check()?;
    let mut staging = Staging::begin(&a.output_dir, "design", a.force.force)?;
    let mut d = design::design(&loaded, &request, &Stages)?;
    let json = d.write(&mut staging, &a.output_dir.display().to_string())?;
    let dir = staging.commit()?;
    let summary = &d.summary;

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
            let mut rows = summary.rows();
            rows.extend(summary.edges.iter().map(|e| ("caution".to_string(), e.clone())));
            rows.extend(summary.verify.iter().flat_map(design::verify::VerifyRecord::rows));
            rows.push(("report".into(), dir.join("report.html").display().to_string()));
            output::key_value_table(&rows)
        }
    };
    output::emit(&text, None)?;
    Ok(if summary.feasible { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
