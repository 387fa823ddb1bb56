//! `uwllf experiment simulate`: the paper's Table 3 (or a plan file) rendered, resumable.

use std::process::ExitCode;

use anyhow::Context;
use serde::Deserialize;
use uwllf_render::experiment::{Experiment, Plan};

use super::simulate_transport::{McTransport, RegionsRun, regions_only};
use crate::args::{EngineArg, ExperimentCommand, SimulateArgs};
use crate::output::{self, Format};
use crate::progress::Bar;
use crate::staging::claim_in_place;

/// A plan file: the three variables as lists.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanFile {
    distances_m: Vec<f64>,
    intensity_fractions: Vec<f64>,
    divergences_deg: Vec<f64>,
}

pub fn run(c: &ExperimentCommand) -> anyhow::Result<ExitCode> {
    match c {
        ExperimentCommand::Simulate(a) => simulate(a),
        ExperimentCommand::Analyze(a) => super::analyze::run(a),
        ExperimentCommand::Loop(a) => closed_loop(&a.simulate),
        ExperimentCommand::Curves(a) => super::curves::run(a),
        ExperimentCommand::Compare(a) => super::compare::run(a),
    }
}

/// The plan `spec` names: `paper` (Table 3) or a plan file.
pub(super) fn plan(spec: &str) -> anyhow::Result<Plan> {
    let plan = if spec == "paper" {
        Plan::paper()
    } else {
        // Anything that exists is read as a plan file (and refused there if it is not a regular
        // file); a name that is neither is an unknown plan.
        anyhow::ensure!(
            std::path::Path::new(spec).exists(),
            "unknown plan `{spec}`: neither `paper` (Table 3) nor a plan file (TOML with distances_m, \
             intensity_fractions, divergences_deg)"
        );
        // A plan is a few lists: 1 MiB is far more than any needs (the paper's is 300 bytes).
        let bytes = uwllf_imageio::read_regular_file(std::path::Path::new(spec), 1 << 20)
            .map_err(|e| anyhow::anyhow!("reading the plan: {e}"))?;
        let text = String::from_utf8(bytes).with_context(|| format!("reading the plan {spec}"))?;
        let f: PlanFile = toml::from_str(&text).with_context(|| format!("reading the plan {spec}"))?;
        Plan {
            distances_m: f.distances_m,
            intensity_fractions: f.intensity_fractions,
            divergences_deg: f.divergences_deg,
        }
    };
    plan.validated().with_context(|| format!("the plan {spec}"))
}

/// What a simulation did.
struct Simulation {
    /// The summary as table rows.
    rows: Vec<(String, String)>,
    /// The summary as JSON.
    json: serde_json::Value,
    /// The plan run.
    plan: Plan,
    /// Every image succeeded.
    ok: bool,
    /// The run directory, held until the caller is done with it.
    _lock: crate::lock::RunLock,
}

/// Runs the simulation of `a`.
fn run_simulation(a: &SimulateArgs) -> anyhow::Result<Simulation> {
    let (loaded, _) = super::load_with(a.scenario.as_deref(), a.spread, a.scattering)?;
    let plan = plan(&a.plan)?;
    let scene = loaded.resolved.scene.clone();
    let imaging = super::imaging::imaging(&a.imaging, &scene)?;
    let experiment = Experiment {
        scene,
        options: loaded.resolved.options,
        source_index: loaded.resolved.design.source_index,
        board: imaging.board,
        pool: imaging.pool,
        settings: imaging.settings,
        sensor: imaging.sensor,
        image_ext: if a.tiff { "tif" } else { "png" },
    };
    let montecarlo = a.engine == EngineArg::Montecarlo;
    anyhow::ensure!(
        montecarlo || !a.regions_only,
        "--regions-only needs --engine montecarlo (the model's regions are exact: use `uwllf experiment curves --engine model`)"
    );
    anyhow::ensure!(montecarlo || a.paths.is_none(), "--paths needs --engine montecarlo");
    // The renderer's own approximations and sampling, which photon transport has no use for.
    for (set, flag) in [
        (
            a.imaging.forward_scatter.is_some(),
            "--forward-scatter (photon transport traces forward scattering itself)",
        ),
        (a.imaging.exact, "--exact (the renderer's path integrals)"),
        (
            a.imaging.samples != 1,
            "--samples (the renderer's anti-aliasing; transport paths go through jittered points of each pixel, --paths a pixel)",
        ),
    ] {
        anyhow::ensure!(!(montecarlo && set), "--engine montecarlo takes no {flag}");
    }
    let trace = uwllf_montecarlo::TraceSettings::new(a.max_scatter, uwllf_montecarlo::Strategies::default())
        .context("--max-scatter")?;
    let (w, h) = (experiment.settings.width, experiment.settings.height);
    let bar = Bar::new(if a.regions_only { "regions" } else { "images" }, crate::progress::quiet());
    let transport = if montecarlo && !a.regions_only {
        Some(McTransport::new(trace, a.paths, a.imaging.seed, w, h, &bar)?)
    } else {
        None
    };
    let effort = if a.regions_only {
        Some(super::regions::effort("--paths", a.paths, a.target_error, a.max_paths)?)
    } else {
        None
    };
    let lock = claim_in_place(&a.output_dir, "experiment simulate", a.force.force)?;
    let mut options = simulate_options(a, &loaded, &plan, &experiment);
    if montecarlo {
        options.push(("--engine", a.engine.name().into()));
        options.push(("--max-scatter", a.max_scatter.to_string()));
        options.push(("--regions-only", a.regions_only.to_string()));
        match (&transport, &effort) {
            (Some(t), _) => options.push(("--paths", t.paths_per_pixel.to_string())),
            (None, Some(e)) => options.extend(super::regions::effort_options(e, "--paths")),
            (None, None) => {}
        }
    }
    let resume =
        crate::resume::check_and_record(&a.output_dir, "experiment simulate", &options, a.force.force)?;
    if resume == crate::resume::Resume::StartOver {
        uwllf_render::experiment::clear_outputs(&a.output_dir)?;
    }
    let start = std::time::Instant::now();
    if let Some(effort) = effort {
        let run = regions_only(
            &experiment,
            &plan,
            a.imaging.seed,
            trace,
            effort,
            &a.output_dir,
            resume == crate::resume::Resume::Same,
            &bar,
        )?;
        bar.finish();
        return Ok(regions_simulation(a, &loaded, plan, run, start.elapsed().as_secs_f64(), lock));
    }
    let summary = experiment.run_with(
        &plan,
        a.imaging.seed,
        &a.output_dir,
        &bar,
        transport.as_ref().map(|t| t as &dyn uwllf_render::experiment::Transport),
    )?;
    bar.finish();
    let seconds = start.elapsed().as_secs_f64();
    let total = summary.rendered + summary.skipped + summary.failed.len();
    let json = serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "scenario_name": loaded.resolved.name,
        "plan": a.plan,
        "images": total,
        "rendered": summary.rendered,
        "skipped": summary.skipped,
        "failed": summary.failed.len(),
        "seconds": seconds,
        "output_dir": a.output_dir.display().to_string(),
        "manifest": a.output_dir.join("manifest.csv").display().to_string(),
        "seed": a.imaging.seed,
    });
    let rows = vec![
        ("scenario".into(), loaded.resolved.name.clone()),
        ("plan".into(), format!("{} ({total} images)", a.plan)),
        ("rendered".into(), format!("{} in {seconds:.1} s", summary.rendered)),
        ("skipped (complete)".into(), summary.skipped.to_string()),
        ("failed".into(), summary.failed.len().to_string()),
        ("manifest".into(), a.output_dir.join("manifest.csv").display().to_string()),
    ];
    for (item, e) in &summary.failed {
        eprintln!(
            "error: image {} ({} m, {}, {}°): {e}",
            item.index, item.distance_m, item.intensity_fraction, item.divergence_deg
        );
    }
    Ok(Simulation { rows, json, plan, ok: summary.failed.is_empty(), _lock: lock })
}

/// The summary of a `--regions-only` simulation.
fn regions_simulation(
    a: &SimulateArgs,
    loaded: &crate::scenario::Loaded,
    plan: Plan,
    run: RegionsRun,
    seconds: f64,
    lock: crate::lock::RunLock,
) -> Simulation {
    for (item, e) in &run.failed {
        eprintln!(
            "error: image {} ({} m, {}, {}°): {e}",
            item.index, item.distance_m, item.intensity_fraction, item.divergence_deg
        );
    }
    let csv = a.output_dir.join(super::simulate_transport::REGIONS_CSV);
    let json = serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "scenario_name": loaded.resolved.name,
        "plan": a.plan,
        "engine": "montecarlo",
        "regions_only": true,
        "images": run.rows.len() + run.failed.len(),
        "estimated": run.rows.len(),
        "solutions_traced": run.solved,
        "solutions_resumed": run.resumed,
        "failed": run.failed.len(),
        "seconds": seconds,
        "output_dir": a.output_dir.display().to_string(),
        "regions_csv": csv.display().to_string(),
        "seed": a.imaging.seed,
    });
    let rows = vec![
        ("scenario".into(), loaded.resolved.name.clone()),
        ("plan".into(), format!("{} ({} images, regions only)", a.plan, run.rows.len() + run.failed.len())),
        ("solutions".into(), format!("{} traced in {seconds:.1} s, {} resumed", run.solved, run.resumed)),
        ("failed".into(), run.failed.len().to_string()),
        ("regions".into(), csv.display().to_string()),
    ];
    Simulation { rows, json, plan, ok: run.failed.is_empty(), _lock: lock }
}

pub(super) use uwllf_scenario::fingerprint;

/// The options that shape a simulation's images, as a user would type them: a resume with
/// any of them changed would mix two experiments.
fn simulate_options(
    a: &SimulateArgs,
    loaded: &crate::scenario::Loaded,
    plan: &Plan,
    e: &Experiment,
) -> Vec<(&'static str, String)> {
    let scenario = crate::scenario::to_toml(&loaded.resolved.filled);
    let i = &a.imaging;
    let g = &i.geometry;
    vec![
        ("scenario", format!("{} (resolved, fingerprint {})", loaded.resolved.name, fingerprint(&scenario))),
        (
            "--plan",
            format!(
                "distances_m {:?}, intensity_fractions {:?}, divergences_deg {:?}",
                plan.distances_m, plan.intensity_fractions, plan.divergences_deg
            ),
        ),
        ("--seed", i.seed.to_string()),
        ("--resolution", format!("{}x{}", e.settings.width, e.settings.height)),
        ("--samples", i.samples.to_string()),
        ("--exact", i.exact.to_string()),
        ("--noise", format!("{:?}", i.noise).to_lowercase()),
        ("--bits", i.bits.to_string()),
        ("--exposure", format!("{:?}", i.exposure).to_lowercase()),
        ("--cos4", i.cos4.to_string()),
        ("--gain", i.gain.map_or("default".into(), |v| v.to_string())),
        ("--forward-scatter", i.forward_scatter.map_or("off".into(), |v| v.to_string())),
        ("--ring-px", i.ring_px.to_string()),
        ("--tiff", a.tiff.to_string()),
    ]
    .into_iter()
    .chain(g.options())
    .collect()
}

fn simulate(a: &SimulateArgs) -> anyhow::Result<ExitCode> {
    let Simulation { rows, json, ok, .. } = run_simulation(a)?;
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&json)? + "\n",
        Format::Csv => output::json_csv(&json)?,
        Format::Table => output::key_value_table(&rows),
    };
    output::emit(&text, None)?;
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(2) })
}

/// The chance that the closed loop's noise check fails a correct analysis by chance: 0.27 %,
/// what 3σ is for one image.
const NOISE_ALPHA: f64 = 0.0027;

/// `|deviation| / stderr`, with a zero standard error allowing only rounding (1e-9).
fn z_score(deviation: f64, stderr: f64) -> f64 {
    if stderr > 0.0 {
        deviation.abs() / stderr
    } else if deviation.abs() <= 1e-9 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// The complementary error function, `erfc(x)` for `x >= 0`, to a relative 1.2e-7 (Numerical
/// Recipes' Chebyshev fit).
fn erfc(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.5 * x);
    let poly = -x * x - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    t * poly.exp()
}

/// The `z` whose two-sided normal tail `P(|Z| > z)` is `alpha / n`: the per-image threshold of a
/// family of `n` images held at the false-alarm rate `alpha` (Bonferroni). 3.0 for one image at
/// 0.27 %.
fn bonferroni_sigma(alpha: f64, n: usize) -> f64 {
    let target = alpha / n as f64;
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if erfc(mid / std::f64::consts::SQRT_2) > target { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// Simulate, analyse with the same scenario, and hold each configuration's measured detection
/// distance against the model's `detect`: they agree within one distance step of the plan. Where
/// the images show no detection at all, they agree when the model's own detectable range also
/// falls between the plan's distances (the model sampled at them, by the same rule, detects
/// nothing either).
fn closed_loop(a: &SimulateArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(!a.regions_only, "--regions-only makes no images for the loop to analyse");
    let Simulation { plan, ok, _lock, .. } = run_simulation(a)?;
    if !ok {
        return Ok(ExitCode::from(2));
    }
    let loaded = crate::scenario::load(a.scenario.as_deref())?;
    let dir = a.output_dir.join("analysis");
    let measure = crate::args::MeasureArgs {
        // The manifest's black_level_dn column: the sensor's.
        black_level: None,
        gamma: None,
        channel: "luminance".into(),
        ring_px: a.imaging.ring_px,
        contrast_threshold: None,
        energy_threshold_lx: None,
        c_ref_per_m: None,
        fig7_divergence_deg: 11.4,
        fig8_intensity: 1.0,
        max_pixels: uwllf_imageio::DEFAULT_MAX_PIXELS,
    };
    let done = super::analyze::analyze(
        &a.output_dir.join("manifest.csv"),
        &dir,
        Some(&loaded),
        &measure,
        crate::progress::quiet(),
        Format::Json,
        a.force.force,
    )?;
    let (code, summaries) = (done.code, &done.summaries);
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }
    let measure_c_th = loaded.resolved.options.thresholds.contrast();
    let mut d = plan.distances_m.clone();
    d.sort_by(f64::total_cmp);
    let step = d.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let last = d.last().copied().unwrap_or(0.0);
    let mut rows = Vec::new();
    let mut all = true;
    // (image, measured C, true C, |ΔC| / stderr) of every image with a known truth.
    let mut deviations_sigma: Vec<(String, f64, f64, f64)> = Vec::new();
    let mut reasons: Vec<String> = Vec::new();
    for s in summaries {
        let (m, p) = (s.detection_distance_m, s.model_detection_distance_m.map(|x| x.min(last)));
        // How closely the measured contrast follows the model's at the same distances, where
        // the model's contrast is at least the threshold (the curve a reader compares).
        let group: Vec<&super::analyze::Measured> = done
            .measured
            .iter()
            .filter(|x| x.intensity_fraction == s.intensity_fraction && x.divergence_deg == s.divergence_deg)
            .collect();
        let model = super::analyze::model_for(&loaded, s.intensity_fraction, s.divergence_deg)?;
        let distances: Vec<f64> = group.iter().map(|x| x.distance_m).collect();
        let predicted = model.curve(&distances)?;
        let mut deviations: Vec<f64> = group
            .iter()
            .zip(&predicted)
            .filter_map(|(x, e)| {
                e.contrast.filter(|c| c.abs() >= measure_c_th).map(|c| (x.contrast - c).abs() / c.abs())
            })
            .collect();
        deviations.sort_by(f64::total_cmp);
        let median = deviations.get(deviations.len() / 2).copied();
        // The analysis against the truth of each image: its noise-free scene contrast, within
        // three of the measurement's standard errors.
        let judged: Vec<bool> = group
            .iter()
            .filter_map(|x| {
                x.scene_contrast.map(|t| (x.contrast - t).abs() <= 3.0 * x.contrast_stderr + 1e-9)
            })
            .collect();
        let within_noise = judged.iter().filter(|&&ok| ok).count();
        for x in &group {
            if let Some(t) = x.scene_contrast {
                deviations_sigma.push((
                    format!(
                        "{} m, {} %, {}°",
                        crate::output::num(x.distance_m),
                        crate::output::num(100.0 * x.intensity_fraction),
                        crate::output::num(x.divergence_deg)
                    ),
                    x.contrast,
                    t,
                    z_score(x.contrast - t, x.contrast_stderr),
                ));
            }
        }
        let agree = match (m, p) {
            (Some(m), Some(p)) => (m - p).abs() <= step + 1e-9,
            (None, Some(_)) => s.model_sampled_detection_distance_m.is_none(),
            (None, None) => true,
            (Some(_), None) => false,
        };
        all &= agree;
        if !agree {
            reasons.push(format!(
                "{} %, {}°: measured DD {} m against the model's {} m (at the plan's distances {} m), more than one step ({} m) apart",
                crate::output::num(100.0 * s.intensity_fraction),
                crate::output::num(s.divergence_deg),
                crate::output::opt_num(m),
                crate::output::opt_num(p),
                crate::output::opt_num(s.model_sampled_detection_distance_m),
                crate::output::num(step)
            ));
        }
        rows.push(vec![
            crate::output::num(100.0 * s.intensity_fraction),
            crate::output::num(s.divergence_deg),
            crate::output::opt_num(m),
            crate::output::opt_num(p),
            crate::output::opt_num(s.model_sampled_detection_distance_m),
            crate::output::opt_num(median.map(|m| 100.0 * m)),
            format!("{within_noise}/{}", judged.len()),
            if agree { "yes".into() } else { "NO".into() },
        ]);
    }
    // The images against their truth, as one family: each image's |ΔC| / stderr against the
    // two-sided normal threshold that keeps the chance of any false alarm among all N images at
    // NOISE_ALPHA (Bonferroni), not 3σ for each (which fails by chance in a large run).
    let n = deviations_sigma.len();
    let threshold = bonferroni_sigma(NOISE_ALPHA, n.max(1));
    let mut outside: Vec<&(String, f64, f64, f64)> =
        deviations_sigma.iter().filter(|(_, _, _, z)| z.is_nan() || *z > threshold).collect();
    outside.sort_by(|a, b| b.3.total_cmp(&a.3));
    if !outside.is_empty() {
        all = false;
        let worst = outside[0];
        reasons.push(format!(
            "{} of {n} images differ from their noise-free scene contrast by more than {}σ (the threshold that \
             keeps the false-alarm rate of all {n} at {} %); the worst, at {}: C = {} against {} ({}σ)",
            outside.len(),
            crate::output::num(threshold),
            crate::output::num(100.0 * NOISE_ALPHA),
            worst.0,
            crate::output::num(worst.1),
            crate::output::num(worst.2),
            crate::output::num(worst.3)
        ));
    }
    for r in &reasons {
        eprintln!("closed loop fails: {r}");
    }
    const COLUMNS: [&str; 8] = [
        "intensity_%",
        "divergence_deg",
        "measured_dd_m",
        "model_dd_m",
        "model_at_plan_dd_m",
        "median_contrast_deviation_%",
        "images_within_3_stderr",
        "dd_within_step",
    ];
    let records = || -> Vec<serde_json::Map<String, serde_json::Value>> {
        rows.iter()
            .map(|r| {
                let mut o = serde_json::Map::new();
                o.insert("uwllf_version".into(), env!("CARGO_PKG_VERSION").into());
                for (k, v) in COLUMNS.iter().zip(r) {
                    o.insert(k.to_string(), v.clone().into());
                }
                o.insert("agree".into(), all.into());
                o
            })
            .collect()
    };
    let text = match a.format {
        Format::Csv => {
            let header: Vec<&str> = ["uwllf_version"].into_iter().chain(COLUMNS).chain(["agree"]).collect();
            let mut text = output::csv_record(&header);
            for r in records() {
                let cells: Vec<String> = header
                    .iter()
                    .map(|k| match &r[*k] {
                        serde_json::Value::String(s) => s.clone(),
                        v => v.to_string(),
                    })
                    .collect();
                text.push_str(&output::csv_record(&cells));
            }
            text
        }
        Format::Json => {
            serde_json::to_string_pretty(&serde_json::json!({
                "uwllf_version": env!("CARGO_PKG_VERSION"),
                "agree": all,
                "step_m": step,
                "noise_threshold_sigma": threshold,
                "images_judged": n,
                "reasons": reasons,
                "configurations": records(),
                "report": dir.join("report.html").display().to_string(),
            }))? + "\n"
        }
        Format::Table => table_text(&COLUMNS, &rows, step, &dir, threshold, n, &reasons),
    };
    output::emit(&text, None)?;
    Ok(if all { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// The closed loop's table and its explanation.
fn table_text(
    columns: &[&str],
    rows: &[Vec<String>],
    step: f64,
    dir: &std::path::Path,
    threshold: f64,
    n: usize,
    reasons: &[String],
) -> String {
    crate::output::column_table(columns, rows)
        + &format!(
            "closed loop: {} of {} configurations agree within one distance step ({} m); report {}\n\
         images_within_3_stderr: measured contrast against each image's noise-free scene contrast\n\
         (the loop fails only when an image lies beyond {}σ, the Bonferroni threshold for {} images);\n\
         median_contrast_deviation_%: the board's average against the model's on-axis point target\n\
         (a beam narrower than the board lights only part of it)\n",
            rows.iter().filter(|r| r[7] == "yes").count(),
            rows.len(),
            crate::output::num(step),
            dir.join("report.html").display(),
            crate::output::num(threshold),
            n
        )
        + &reasons.iter().map(|r| format!("fails: {r}\n")).collect::<String>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_threshold_holds_the_family_false_alarm_rate() {
        assert!((bonferroni_sigma(NOISE_ALPHA, 1) - 3.0).abs() < 1e-3);
        let t200 = bonferroni_sigma(NOISE_ALPHA, 200);
        assert!((4.2..4.4).contains(&t200), "{t200}");
        // One image of 200 at 3.2σ is what chance gives; the old all-within-3σ rule failed it.
        let mut z = vec![0.7; 199];
        z.push(3.2);
        assert!(z.iter().any(|&z| z > 3.0) && z.iter().all(|&z| z <= t200));
        assert_eq!(z_score(0.0, 0.0), 0.0);
        assert_eq!(z_score(1.0, 0.0), f64::INFINITY);
        assert!((z_score(-0.3, 0.1) - 3.0).abs() < 1e-12);
    }
}
