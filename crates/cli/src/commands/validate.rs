//! `uwllf validate`: the analytic model beside Monte Carlo transport along the range (issue:
//! Monte Carlo, "the check on the model"), on one scenario. The check itself (every reading of
//! the model in [`READINGS`] against the Monte Carlo values with standard errors, the verdicts
//! within [`AGREEMENT`], the detection distances) is `uwllf_workflow::check`; this front reads
//! the arguments and writes validation.csv, validation.json, plots and report.html with the
//! findings. `--suite` runs the same check over a directory of scenarios (`super::suite`).

use std::process::ExitCode;
use std::time::Instant;

use anyhow::ensure;
use serde::Serialize;
use uwllf_model::{Evaluation, Model};
use uwllf_montecarlo::Estimate;
use uwllf_optics::Scene;
use uwllf_report::{LinePlot, NoteKind, Plot, RefLine, Report, SeriesKind};
use uwllf_workflow::check::{
    AGREEMENT, Check, Checked, DEFAULT_SAMPLES, Detection, MAX_SAMPLES, QUANTITIES, READINGS, Row, SIGMAS,
    TAIL_SHARE, Verdict, cell, point,
};
use uwllf_workflow::geometry::GeometryOptions;
use uwllf_workflow::transport::TransportOptions;

use crate::args::ValidateArgs;
use crate::figures::{empty_line, line, render_figure};
use crate::output::{self, num};
use crate::progress::Bar;
use crate::staging::Staging;

/// One finding: a quantity under a reading over all ranges.
#[derive(Debug, Clone, Serialize)]
struct Finding {
    reading: &'static str,
    quantity: &'static str,
    holds_at_m: Vec<f64>,
    fails_at_m: Vec<f64>,
    undecided_at_m: Vec<f64>,
    ratio_min: Option<f64>,
    ratio_max: Option<f64>,
    text: String,
}

/// The ranges of `a` [m]: `--ranges-m`, `--ranges-al` in AL of the scenario's `c_ref`, or
/// 0.5 m to 1.2 × the design range in 8 points.
fn ranges(a: &ValidateArgs, scene: &Scene) -> Vec<f64> {
    match (&a.ranges_m, &a.ranges_al) {
        (Some(p), _) => p.0.clone(),
        (None, Some(al)) => al.0.iter().map(|&x| scene.water.range_m(x)).collect(),
        (None, None) => {
            let design_range = scene.target.range_m();
            (0..8).map(|i| 0.5 + (1.2 * design_range - 0.5) * f64::from(i) / 7.0).collect()
        }
    }
}

pub fn run(a: &ValidateArgs) -> anyhow::Result<ExitCode> {
    if a.suite {
        return super::suite::run(a);
    }
    let loaded = crate::scenario::load(a.scenario.as_deref())?;
    let scene = loaded.resolved.scene.clone();
    let options = loaded.resolved.options;
    let design_range = scene.target.range_m();
    let ranges = ranges(a, &scene);
    ensure!(!ranges.is_empty(), "--ranges-m gives no ranges");
    for &r in &ranges {
        ensure!(r.is_finite() && r > 0.0, "--ranges-m: every range must be positive and finite, got {r} m");
    }
    let samples = a.samples.unwrap_or(DEFAULT_SAMPLES);
    let precision = super::suite::precision(a, samples);
    let transport = TransportOptions::from(&a.transport);
    let geometry = GeometryOptions::from(&a.geometry);
    let check = Check {
        scene: &scene,
        options,
        ranges_m: &ranges,
        samples,
        range_samples: None,
        precise_ranges: None,
        precision,
        transport: &transport,
        geometry: &geometry,
    };
    // Checks the arguments before anything is written.
    uwllf_workflow::paths::check_at_least_two("--samples", "per range and run", samples)?;
    ensure!(
        samples <= MAX_SAMPLES,
        "--samples {samples} is more than the limit of {MAX_SAMPLES} paths per range and run \
         (about an hour of tracing per range)"
    );
    if let Some(p) = precision {
        p.check()?;
    }
    transport.settings()?;
    transport.estimator()?;
    geometry.surfaces(&scene)?;
    let mut staging = Staging::begin(&a.output, "validate", a.force.force)?;
    let bar = Bar::new("validate", crate::progress::quiet());
    let start = Instant::now();
    let total = check.paths();
    let Checked { rows, models, detection } = check.run(&|done, note| bar.set(done, total, note))?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish();

    let th = options.thresholds;
    let findings = findings(&rows);
    let summary = serde_json::json!({
        "provenance": super::provenance(&loaded),
        "readings": READINGS.iter().map(|r| r.name).collect::<Vec<_>>(),
        "samples_per_run": samples,
        "max_scatter": a.transport.max_scatter,
        "seed": a.transport.seed,
        "agreement": AGREEMENT,
        "wall_s": wall,
        "thresholds": { "energy_lx": th.energy_lx(), "contrast": th.contrast() },
        "detection_distance": detection,
        "findings": findings,
        "rows": rows,
    });
    staging.write("validation.json", (serde_json::to_string_pretty(&summary)? + "\n").as_bytes())?;
    staging.write("validation.csv", csv(&rows)?.as_bytes())?;
    let figures = figures(&rows, &models, design_range, th.contrast())?;
    for fig in &figures {
        staging.write(&format!("plots/{}.svg", fig.name), fig.svg.as_bytes())?;
        staging.write(&format!("plots/{}.png", fig.name), &fig.png)?;
    }
    let html = report(&loaded.resolved.name, &rows, &findings, &detection, &figures, samples, wall);
    staging.write("report.html", html.as_bytes())?;
    let written = staging.commit()?;

    let mut lines: Vec<(String, String)> = vec![
        ("scenario".into(), loaded.resolved.name.clone()),
        ("paths".into(), format!("{samples} per range and for the background, {wall:.1} s")),
    ];
    let dd = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{} m", num(x)));
    let mut text: Vec<String> =
        READINGS.iter().zip(&detection.models_m).map(|(r, d)| format!("{} {}", r.name, dd(*d))).collect();
    text.push(format!("Monte Carlo {}", detection.monte_carlo_text()));
    lines.push(("detection distance".into(), text.join(", ")));
    for f in &findings {
        lines.push((format!("{} {}", f.reading, f.quantity), f.text.clone()));
    }
    lines.push(("written".into(), written.display().to_string()));
    output::emit(&output::key_value_table(&lines), None)?;
    Ok(ExitCode::SUCCESS)
}

fn findings(rows: &[Row]) -> Vec<Finding> {
    let mut out = Vec::new();
    for (k, reading) in READINGS.iter().enumerate() {
        for q in &QUANTITIES {
            let mut f = Finding {
                reading: reading.name,
                quantity: q.name,
                holds_at_m: vec![],
                fails_at_m: vec![],
                undecided_at_m: vec![],
                ratio_min: None,
                ratio_max: None,
                text: String::new(),
            };
            for r in rows {
                let p = point(r, q, k);
                if p.model.is_none() || p.mc.is_none() {
                    continue;
                }
                if let Some(x) = p.ratio {
                    f.ratio_min = Some(f.ratio_min.map_or(x, |m: f64| m.min(x)));
                    f.ratio_max = Some(f.ratio_max.map_or(x, |m: f64| m.max(x)));
                }
                match p.verdict {
                    Verdict::Holds => f.holds_at_m.push(r.range_m),
                    Verdict::Fails => f.fails_at_m.push(r.range_m),
                    Verdict::Undecided => f.undecided_at_m.push(r.range_m),
                }
            }
            let list = |v: &[f64]| {
                if v.is_empty() {
                    "nowhere".to_string()
                } else {
                    format!("at {} m", v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", "))
                }
            };
            f.text = format!(
                "model / MC {} … {}; within {:.0} % {}; fails {}; undecided {}",
                f.ratio_min.map_or("–".into(), num),
                f.ratio_max.map_or("–".into(), num),
                100.0 * AGREEMENT,
                list(&f.holds_at_m),
                list(&f.fails_at_m),
                list(&f.undecided_at_m)
            );
            out.push(f);
        }
    }
    out
}

fn csv(rows: &[Row]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(vec![]);
    let mut header = vec!["range_m".to_string(), "range_al".to_string()];
    for q in &QUANTITIES {
        header.push(format!("mc_{}", q.key));
        header.push(format!("mc_{}_stderr", q.key));
    }
    header.push("mc_single_scatter_path_luminance_cd_m2".into());
    header.push("mc_single_scatter_background_luminance_cd_m2".into());
    header.push("mc_largest_path_share".into());
    for r in READINGS {
        for q in &QUANTITIES {
            header.push(format!("{}_{}", r.name, q.key));
        }
    }
    w.write_record(&header)?;
    for r in rows {
        let m = &r.monte_carlo;
        let mut rec = vec![cell(r.range_m), cell(r.range_al)];
        for q in &QUANTITIES {
            let e = (q.mc)(m);
            rec.push(e.map_or(String::new(), |e| cell(e.mean)));
            rec.push(e.map_or(String::new(), |e| cell(e.stderr)));
        }
        rec.push(cell(m.single_scatter_path_luminance_cd_m2.mean));
        rec.push(cell(m.single_scatter_background_luminance_cd_m2.mean));
        rec.push(cell(m.largest_path_share));
        for v in &r.models {
            for q in &QUANTITIES {
                rec.push(cell((q.model)(v).unwrap_or(f64::NAN)));
            }
        }
        w.write_record(&rec)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// How reading `k` is drawn: the first a line, the second dashed, the rest with dots.
fn reading_kind(k: usize) -> SeriesKind {
    match k {
        0 => SeriesKind::Line,
        1 => SeriesKind::Dashed,
        _ => SeriesKind::LineAndPoints,
    }
}

fn figures(
    rows: &[Row],
    models: &[Model],
    design_range: f64,
    c_th: f64,
) -> anyhow::Result<Vec<crate::figures::Figure>> {
    let last = rows.iter().map(|r| r.range_m).fold(design_range, f64::max);
    let fine: Vec<f64> = (0..=200).map(|i| 0.2 + (last - 0.2) * f64::from(i) / 200.0).collect();
    let curves = models.iter().map(|m| Ok(m.curve(&fine)?)).collect::<anyhow::Result<Vec<_>>>()?;
    let xs: Vec<f64> = rows.iter().map(|r| r.range_m).collect();
    let mc_series = |label: &str, values: Vec<Estimate>| {
        line(label, xs.clone(), values.iter().map(|e| e.mean).collect(), 2, SeriesKind::ErrorBars)
            .with_errors(values.iter().map(|e| SIGMAS * e.stderr).collect())
    };
    // One quantity of every reading: the first a line, the second dashed, ...; colours from
    // `first_color` on (skipping the Monte Carlo points' colour 2).
    let model_curves = |p: &mut LinePlot, what: &str, first_color: usize, f: fn(&Evaluation) -> f64| {
        for (k, (evaluations, reading)) in curves.iter().zip(READINGS).enumerate() {
            let mut color = first_color + k;
            if color >= 2 && first_color < 2 {
                color += 1;
            }
            let label =
                if what.is_empty() { reading.name.to_string() } else { format!("{what}, {}", reading.name) };
            p.series.push(line(
                &label,
                fine.clone(),
                evaluations.iter().map(f).collect(),
                color,
                reading_kind(k),
            ));
        }
    };
    let mut out = Vec::new();

    let mut p = empty_line("Apparent contrast along the axis", "range [m]", "C");
    model_curves(&mut p, "model", 0, |e| e.contrast.unwrap_or(f64::NAN));
    let pts: Vec<(f64, Estimate)> =
        rows.iter().filter_map(|r| r.monte_carlo.contrast.map(|e| (r.range_m, e))).collect();
    p.series.push(
        line(
            "Monte Carlo (±2σ)",
            pts.iter().map(|x| x.0).collect(),
            pts.iter().map(|x| x.1.mean).collect(),
            2,
            SeriesKind::ErrorBars,
        )
        .with_errors(pts.iter().map(|x| SIGMAS * x.1.stderr).collect()),
    );
    p.hlines.push(RefLine::new(c_th, "C_th"));
    p.hlines.push(RefLine::new(-c_th, "−C_th"));
    // The window the Monte Carlo points need: the cone option's contrasts run to thousands
    // where its background vanishes, and would flatten everything else.
    let lo = pts.iter().map(|x| x.1.mean - SIGMAS * x.1.stderr).fold(-2.0 * c_th, f64::min);
    let hi = pts.iter().map(|x| x.1.mean + SIGMAS * x.1.stderr).fold(2.0 * c_th, f64::max);
    if lo.is_finite() && hi.is_finite() {
        let pad = 0.1 * (hi - lo);
        p.y_range = Some((lo - pad, hi + pad));
    }
    out.push(render_figure(
        "contrast",
        "C(r): the model's readings and Monte Carlo with 2σ bars (the window fits the Monte Carlo points)",
        Plot::Line(p),
    )?);

    let mut p = empty_line("Luminances along the axis", "range [m]", "cd/m²");
    p.y_log = true;
    model_curves(&mut p, "L_T", 0, |e| e.target_luminance.total());
    model_curves(&mut p, "background", 3, |e| e.background_luminance.total());
    p.series.push(mc_series(
        "L_T, Monte Carlo",
        rows.iter().map(|r| r.monte_carlo.target_luminance_cd_m2).collect(),
    ));
    let mut bg = mc_series(
        "background, Monte Carlo",
        rows.iter().map(|r| r.monte_carlo.background_luminance_cd_m2).collect(),
    );
    bg.style.color = 2 + READINGS.len() + 3;
    p.series.push(bg);
    out.push(render_figure(
        "luminance",
        "Target and background luminance: model curves, Monte Carlo with 2σ bars",
        Plot::Line(p),
    )?);

    let mut p = empty_line("Received illuminance E_Rsum", "range [m]", "lx");
    p.y_log = true;
    model_curves(&mut p, "", 0, Evaluation::e_rsum_lx);
    p.series.push(mc_series("Monte Carlo", rows.iter().map(|r| r.monte_carlo.e_rsum_lx).collect()));
    out.push(render_figure(
        "illuminance",
        "E_Rsum (Eq. 5) against the Monte Carlo target luminance × π τ (D/f)² / 4",
        Plot::Line(p),
    )?);
    Ok(out)
}

fn report(
    name: &str,
    rows: &[Row],
    findings: &[Finding],
    detection: &Detection,
    figures: &[crate::figures::Figure],
    samples: u64,
    wall: f64,
) -> String {
    let mut r = Report::new(&format!("uwllf validate: {name}"));
    let readings: Vec<String> = READINGS.iter().map(|x| format!("{} ({})", x.name, x.description)).collect();
    r.paragraph(&format!(
        "The analytic model (readings: {}; single-scattering backscatter of Eq. 6) against Monte Carlo \
         photon transport in the same water and geometry, {samples} paths per range and for the background \
         ({wall:.1} s). An approximation holds where the model is within {:.0} % of Monte Carlo; it fails \
         where it is off by more even allowing {SIGMAS} standard errors or the largest single path's share \
         of the value, whichever is larger. It is not said to hold where one path holds more than {:.0} % \
         of a run (a heavy tail: the standard errors are then uncertain themselves).",
        readings.join("; "),
        100.0 * AGREEMENT,
        100.0 * TAIL_SHARE
    ));
    let dd = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{} m", num(x)));
    r.heading("Detection distance");
    let mut kv: Vec<(String, String)> = READINGS
        .iter()
        .zip(&detection.models_m)
        .map(|(x, d)| (format!("model, {}", x.name), dd(*d)))
        .collect();
    kv.push((
        "Monte Carlo".into(),
        format!("{} with |C| ∓ 2σ; {}", detection.monte_carlo_text(), detection.monte_carlo_note),
    ));
    r.key_values(&kv);
    r.heading("Where the approximations hold");
    for f in findings {
        let kind = if f.fails_at_m.is_empty() { NoteKind::Info } else { NoteKind::Warning };
        r.note(&format!("{}, {}: {}", f.reading, f.quantity, f.text), kind);
    }
    for fig in figures {
        r.figure(&fig.svg, &fig.caption);
    }
    r.heading("Values");
    let pm = |e: Estimate| format!("{} ± {}", num(e.mean), num(e.stderr));
    let mut header: Vec<String> = vec!["r [m]".into(), "r [AL]".into(), "MC L_T".into()];
    header.extend(READINGS.iter().map(|x| format!("{} L_T", x.name)));
    header.push("MC background".into());
    header.extend(READINGS.iter().map(|x| format!("{} bg", x.name)));
    header.push("MC C".into());
    header.extend(READINGS.iter().map(|x| format!("{} C", x.name)));
    header.push("largest path".into());
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|x| {
            let m = &x.monte_carlo;
            let mut row = vec![num(x.range_m), num(x.range_al), pm(m.target_luminance_cd_m2)];
            row.extend(x.models.iter().map(|v| num(v.target_luminance_cd_m2)));
            row.push(pm(m.background_luminance_cd_m2));
            row.extend(x.models.iter().map(|v| num(v.background_luminance_cd_m2)));
            row.push(m.contrast.map_or("–".into(), pm));
            row.extend(x.models.iter().map(|v| v.contrast.map_or("–".into(), num)));
            row.push(format!("{:.1} %", 100.0 * m.largest_path_share));
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    r.table(&header, &body);
    r.to_html()
}
