//! `uwllf validate`: the analytic model beside Monte Carlo transport along the range (issue:
//! Monte Carlo, "the check on the model"). For both spread options of docs/model.md §4 it sets the
//! model's `E_Rsum`, `L_T`, `L(0, r0)`, the background `L(0, r2)` and `C` (Eq. 1–7) against
//! the Monte Carlo values with standard errors, and the detection distance each implies
//! (docs/model.md §7); it states where each approximation holds (within [`AGREEMENT`]) and where it
//! fails, and writes validation.csv, validation.json, plots and report.html.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, ensure};
use serde::Serialize;
use uwllf_model::{Evaluation, Model, Spread};
use uwllf_montecarlo::Estimate;
use uwllf_montecarlo::line_of_sight::{BACKGROUND_STREAM, RayEstimate};
use uwllf_optics::{Scene, UnitVec3};
use uwllf_report::{LinePlot, NoteKind, Plot, RefLine, Report, SeriesKind};

use super::imaging::surfaces;
use super::transport::{mc_scene, settings};
use crate::args::ValidateArgs;
use crate::figures::{empty_line, line, render_figure};
use crate::output::{self, num};
use crate::progress::Bar;
use crate::staging::Staging;

/// An approximation "holds" where the model is within this fraction of Monte Carlo.
pub const AGREEMENT: f64 = 0.10;
/// Standard errors a Monte Carlo value may be off when deciding that the model fails.
const SIGMAS: f64 = 2.0;
/// A range whose largest single path holds more than this share of a run's total is
/// heavy-tailed there: its standard errors are themselves uncertain, so the model is not
/// said to hold there, only to fail by more than the share allows.
pub const TAIL_SHARE: f64 = 0.1;

/// The model's values at one range under one spread option.
#[derive(Debug, Clone, Copy, Serialize)]
struct ModelValues {
    e_rsum_lx: f64,
    target_luminance_cd_m2: f64,
    path_luminance_cd_m2: f64,
    background_luminance_cd_m2: f64,
    contrast: Option<f64>,
}

impl ModelValues {
    fn of(e: &Evaluation) -> Self {
        ModelValues {
            e_rsum_lx: e.e_rsum_lx(),
            target_luminance_cd_m2: e.target_luminance.total(),
            path_luminance_cd_m2: e.path_luminance.total(),
            background_luminance_cd_m2: e.background_luminance.total(),
            contrast: e.contrast,
        }
    }
}

/// The Monte Carlo values at one range.
#[derive(Debug, Clone, Copy, Serialize)]
struct McValues {
    e_rsum_lx: Estimate,
    target_luminance_cd_m2: Estimate,
    target_direct_luminance_cd_m2: Estimate,
    path_luminance_cd_m2: Estimate,
    single_scatter_path_luminance_cd_m2: Estimate,
    background_luminance_cd_m2: Estimate,
    single_scatter_background_luminance_cd_m2: Estimate,
    contrast: Option<Estimate>,
    /// The largest single path's (or photon's) share of a run's total, the worse of the two
    /// runs: above [`TAIL_SHARE`] the estimate is dominated by a few paths.
    largest_path_share: f64,
}

/// One range of the check.
#[derive(Debug, Clone, Copy, Serialize)]
struct Row {
    range_m: f64,
    range_al: f64,
    monte_carlo: McValues,
    hemisphere: ModelValues,
    cone: ModelValues,
}

/// How the model compares with Monte Carlo on one quantity at one range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
enum Verdict {
    /// Within [`AGREEMENT`].
    Holds,
    /// Off by more than [`AGREEMENT`] even allowing [`SIGMAS`] standard errors.
    Fails,
    /// Neither: the Monte Carlo error is too large to tell.
    Undecided,
}

/// `model / mc` and the verdict, given the largest single path's share `tail` of the Monte
/// Carlo value. Removing that path would move the value by about that fraction, so the
/// Monte Carlo value is taken as known to `u = max(SIGMAS σ, tail |mc|)`. The model holds
/// within [`AGREEMENT`] of it (and only where `tail` ≤ [`TAIL_SHARE`] and `SIGMAS σ` ≤
/// [`AGREEMENT`] of it, so that 10 % can be told apart). It fails where it
/// is further off than that even after `u`.
fn compare(model: f64, mc: Estimate, tail: f64) -> (Option<f64>, Verdict) {
    if mc.mean == 0.0 {
        return (None, if model == 0.0 { Verdict::Holds } else { Verdict::Fails });
    }
    let scale = mc.mean.abs();
    let u = (SIGMAS * mc.stderr).max(tail * scale);
    let off = (model - mc.mean).abs();
    // Holding needs a Monte Carlo value known well enough to tell 10 % apart.
    let verdict = if off <= AGREEMENT * scale && tail <= TAIL_SHARE && SIGMAS * mc.stderr <= AGREEMENT * scale
    {
        Verdict::Holds
    } else if off - u > AGREEMENT * scale {
        Verdict::Fails
    } else {
        Verdict::Undecided
    };
    (Some(model / mc.mean), verdict)
}

/// One finding: a quantity under a spread option over all ranges.
#[derive(Debug, Clone, Serialize)]
struct Finding {
    spread: &'static str,
    quantity: &'static str,
    holds_at_m: Vec<f64>,
    fails_at_m: Vec<f64>,
    undecided_at_m: Vec<f64>,
    ratio_min: Option<f64>,
    ratio_max: Option<f64>,
    text: String,
}

/// The detection distance of a sampled curve (docs/model.md §7), the last range where `E ≥ E_th` and
/// `|C| ≥ C_th`, refined by linear interpolation towards the next, undetectable range;
/// `shift` moves `|C|` by that many standard errors (for bounds).
fn sampled_dd(rows: &[Row], e_th: f64, c_th: f64, shift: f64) -> Option<f64> {
    let margin = |r: &Row| -> Option<f64> {
        let c = r.monte_carlo.contrast?;
        let e = r.monte_carlo.e_rsum_lx.mean;
        Some(((c.mean.abs() + shift * c.stderr) / c_th - 1.0).min(e / e_th - 1.0))
    };
    let mut dd = None;
    for (k, r) in rows.iter().enumerate() {
        let Some(m) = margin(r) else { continue };
        if m >= 0.0 {
            dd = Some(match rows.get(k + 1).and_then(|n| margin(n).map(|mn| (n, mn))) {
                Some((n, mn)) if mn < 0.0 => r.range_m + (n.range_m - r.range_m) * m / (m - mn),
                _ => r.range_m,
            });
        }
    }
    dd
}

fn model_for(scene: &Scene, mut options: uwllf_model::ModelOptions, spread: Spread) -> anyhow::Result<Model> {
    options.spread = spread;
    Model::new(scene.clone(), options).with_context(|| format!("the model with spread = {}", spread.name()))
}

pub fn run(a: &ValidateArgs) -> anyhow::Result<ExitCode> {
    let loaded = crate::scenario::load(a.scenario.as_deref())?;
    let scene = loaded.resolved.scene.clone();
    let options = loaded.resolved.options;
    let design_range = scene.target.range_m();
    let ranges: Vec<f64> = match &a.ranges_m {
        Some(p) => p.0.clone(),
        None => (0..8).map(|i| 0.5 + (1.2 * design_range - 0.5) * f64::from(i) / 7.0).collect(),
    };
    ensure!(!ranges.is_empty(), "--ranges-m gives no ranges");
    for &r in &ranges {
        ensure!(r.is_finite() && r > 0.0, "--ranges-m: every range must be positive and finite, got {r} m");
    }
    ensure!(a.samples >= 2, "--samples must be at least 2 (a standard error needs two), got {}", a.samples);
    let trace = settings(&a.transport)?;
    let hemisphere = model_for(&scene, options, Spread::Hemisphere)?;
    let cone = model_for(&scene, options, Spread::Cone)?;
    let mut staging = Staging::begin(&a.output, "validate", a.force.force)?;
    let bar = Bar::new("validate", a.quiet);
    let start = Instant::now();
    // Each run counts its paths (and, combined, as many photons) towards the bar.
    let per_run =
        if a.transport.estimator == crate::args::EstimatorArg::Combined { 2 * a.samples } else { a.samples };
    let total = (ranges.len() as u64 + 1) * per_run;

    // The background has no target: one run serves every range.
    let (_, pool) = surfaces(&a.geometry, &scene)?;
    let open = mc_scene(&scene, None, pool)?;
    let estimator = super::transport::estimator(&a.transport)?;
    let background = estimator.estimate(
        &open,
        trace,
        UnitVec3::Z,
        a.samples,
        a.transport.seed,
        BACKGROUND_STREAM,
        |done, _, s| {
            bar.set(
                done,
                total,
                &format!("background ±{:.1} %", 100.0 * RayEstimate::from_sums(s).total.relative_error()),
            )
        },
    );
    let l2e = scene.camera.luminance_to_illuminance();
    let mut rows = Vec::with_capacity(ranges.len());
    for (k, &r) in ranges.iter().enumerate() {
        let mut at = scene.clone();
        at.target = at.target.at_range(r).context("--ranges-m")?;
        let (board, pool) = surfaces(&a.geometry, &at)?;
        let mc = mc_scene(&at, Some(board), pool)?;
        let done = (k as u64 + 1) * per_run;
        let with_target = estimator.estimate(
            &mc,
            trace,
            UnitVec3::Z,
            a.samples,
            a.transport.seed,
            2 * k as u64,
            |d, _, s| {
                bar.set(
                    done + d,
                    total,
                    &format!(
                        "{} m ±{:.1} %",
                        num(r),
                        100.0 * RayEstimate::from_sums(s).total.relative_error()
                    ),
                )
            },
        );
        let los = uwllf_montecarlo::LineOfSightEstimate { with_target, background };
        let lt = los.target_luminance();
        rows.push(Row {
            range_m: r,
            range_al: scene.water.range_al(r),
            monte_carlo: McValues {
                e_rsum_lx: Estimate { mean: lt.mean * l2e, stderr: lt.stderr * l2e },
                target_luminance_cd_m2: lt,
                target_direct_luminance_cd_m2: with_target.target_direct,
                path_luminance_cd_m2: los.path_luminance(),
                single_scatter_path_luminance_cd_m2: with_target.path_single,
                background_luminance_cd_m2: los.background_luminance(),
                single_scatter_background_luminance_cd_m2: background.path_single,
                contrast: los.contrast(),
                largest_path_share: with_target.largest_share.max(background.largest_share),
            },
            hemisphere: ModelValues::of(&hemisphere.evaluate_range(r)?),
            cone: ModelValues::of(&cone.evaluate_range(r)?),
        });
    }
    let wall = start.elapsed().as_secs_f64();
    bar.finish();

    let th = options.thresholds;
    let findings = findings(&rows);
    let dd_model = |m: &Model| -> anyhow::Result<Option<f64>> { Ok(m.detect()?.detection_distance_m) };
    let detection = serde_json::json!({
        "hemisphere_m": dd_model(&hemisphere)?,
        "cone_m": dd_model(&cone)?,
        "monte_carlo_m": sampled_dd(&rows, th.energy_lx(), th.contrast(), 0.0),
        "monte_carlo_low_m": sampled_dd(&rows, th.energy_lx(), th.contrast(), -SIGMAS),
        "monte_carlo_high_m": sampled_dd(&rows, th.energy_lx(), th.contrast(), SIGMAS),
        "monte_carlo_note": format!(
            "interpolated between the {} sampled ranges; low/high: |C| moved by ∓{SIGMAS} standard errors",
            rows.len()
        ),
    });
    let summary = serde_json::json!({
        "provenance": super::provenance(&loaded),
        "samples_per_run": a.samples,
        "max_scatter": trace.max_scatter,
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
    let figures = figures(&rows, &hemisphere, &cone, design_range, th.contrast())?;
    for fig in &figures {
        staging.write(&format!("plots/{}.svg", fig.name), fig.svg.as_bytes())?;
        staging.write(&format!("plots/{}.png", fig.name), &fig.png)?;
    }
    let html = report(&loaded.resolved.name, &rows, &findings, &detection, &figures, a.samples, wall);
    staging.write("report.html", html.as_bytes())?;
    let written = staging.commit()?;

    let mut lines: Vec<(String, String)> = vec![
        ("scenario".into(), loaded.resolved.name.clone()),
        ("paths".into(), format!("{} per range and for the background, {wall:.1} s", a.samples)),
    ];
    let dd = |v: &serde_json::Value| v.as_f64().map_or("none".to_string(), |x| format!("{} m", num(x)));
    lines.push((
        "detection distance".into(),
        format!(
            "hemisphere {}, cone {}, Monte Carlo {} ({} … {})",
            dd(&detection["hemisphere_m"]),
            dd(&detection["cone_m"]),
            dd(&detection["monte_carlo_m"]),
            dd(&detection["monte_carlo_low_m"]),
            dd(&detection["monte_carlo_high_m"])
        ),
    ));
    for f in &findings {
        lines.push((format!("{} {}", f.spread, f.quantity), f.text.clone()));
    }
    lines.push(("written".into(), written.display().to_string()));
    output::emit(&output::key_value_table(&lines), None)?;
    Ok(ExitCode::SUCCESS)
}

type Pick = fn(&Row) -> (f64, f64, Option<Estimate>);

/// The quantities compared: (model hemisphere, model cone, Monte Carlo).
fn quantities() -> [(&'static str, Pick); 5] {
    [
        ("E_Rsum", |r| (r.hemisphere.e_rsum_lx, r.cone.e_rsum_lx, Some(r.monte_carlo.e_rsum_lx))),
        ("L_T", |r| {
            (
                r.hemisphere.target_luminance_cd_m2,
                r.cone.target_luminance_cd_m2,
                Some(r.monte_carlo.target_luminance_cd_m2),
            )
        }),
        ("L(0, r0)", |r| {
            (
                r.hemisphere.path_luminance_cd_m2,
                r.cone.path_luminance_cd_m2,
                Some(r.monte_carlo.path_luminance_cd_m2),
            )
        }),
        ("background", |r| {
            (
                r.hemisphere.background_luminance_cd_m2,
                r.cone.background_luminance_cd_m2,
                Some(r.monte_carlo.background_luminance_cd_m2),
            )
        }),
        ("C", |r| {
            (
                r.hemisphere.contrast.unwrap_or(f64::NAN),
                r.cone.contrast.unwrap_or(f64::NAN),
                r.monte_carlo.contrast,
            )
        }),
    ]
}

fn findings(rows: &[Row]) -> Vec<Finding> {
    let mut out = Vec::new();
    for (spread, which) in [("hemisphere", 0usize), ("cone", 1)] {
        for (quantity, pick) in quantities() {
            let mut f = Finding {
                spread,
                quantity,
                holds_at_m: vec![],
                fails_at_m: vec![],
                undecided_at_m: vec![],
                ratio_min: None,
                ratio_max: None,
                text: String::new(),
            };
            for r in rows {
                let (h, c, mc) = pick(r);
                let model = if which == 0 { h } else { c };
                let Some(mc) = mc.filter(|_| model.is_finite()) else { continue };
                let (ratio, verdict) = compare(model, mc, r.monte_carlo.largest_path_share);
                if let Some(q) = ratio {
                    f.ratio_min = Some(f.ratio_min.map_or(q, |m: f64| m.min(q)));
                    f.ratio_max = Some(f.ratio_max.map_or(q, |m: f64| m.max(q)));
                }
                match verdict {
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
    let names = [
        "e_rsum_lx",
        "target_luminance_cd_m2",
        "path_luminance_cd_m2",
        "background_luminance_cd_m2",
        "contrast",
    ];
    for n in names {
        header.push(format!("mc_{n}"));
        header.push(format!("mc_{n}_stderr"));
    }
    header.push("mc_single_scatter_path_luminance_cd_m2".into());
    header.push("mc_single_scatter_background_luminance_cd_m2".into());
    header.push("mc_largest_path_share".into());
    for s in ["hemisphere", "cone"] {
        for n in names {
            header.push(format!("{s}_{n}"));
        }
    }
    w.write_record(&header)?;
    let f = |x: f64| if x.is_finite() { format!("{x:e}") } else { String::new() };
    for r in rows {
        let m = &r.monte_carlo;
        let mut rec = vec![f(r.range_m), f(r.range_al)];
        for e in [
            Some(m.e_rsum_lx),
            Some(m.target_luminance_cd_m2),
            Some(m.path_luminance_cd_m2),
            Some(m.background_luminance_cd_m2),
            m.contrast,
        ] {
            rec.push(e.map_or(String::new(), |e| f(e.mean)));
            rec.push(e.map_or(String::new(), |e| f(e.stderr)));
        }
        rec.push(f(m.single_scatter_path_luminance_cd_m2.mean));
        rec.push(f(m.single_scatter_background_luminance_cd_m2.mean));
        rec.push(f(m.largest_path_share));
        for v in [r.hemisphere, r.cone] {
            for x in [
                v.e_rsum_lx,
                v.target_luminance_cd_m2,
                v.path_luminance_cd_m2,
                v.background_luminance_cd_m2,
                v.contrast.unwrap_or(f64::NAN),
            ] {
                rec.push(f(x));
            }
        }
        w.write_record(&rec)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

fn figures(
    rows: &[Row],
    hemisphere: &Model,
    cone: &Model,
    design_range: f64,
    c_th: f64,
) -> anyhow::Result<Vec<crate::figures::Figure>> {
    let last = rows.iter().map(|r| r.range_m).fold(design_range, f64::max);
    let fine: Vec<f64> = (0..=200).map(|i| 0.2 + (last - 0.2) * f64::from(i) / 200.0).collect();
    let (h, c) = (hemisphere.curve(&fine)?, cone.curve(&fine)?);
    let xs: Vec<f64> = rows.iter().map(|r| r.range_m).collect();
    let mc_series = |label: &str, values: Vec<Estimate>| {
        line(label, xs.clone(), values.iter().map(|e| e.mean).collect(), 2, SeriesKind::ErrorBars)
            .with_errors(values.iter().map(|e| SIGMAS * e.stderr).collect())
    };
    // One quantity of both spread options: the hemisphere's a line, the cone's dashed.
    let model_curves =
        |p: &mut LinePlot, labels: [&str; 2], colors: [usize; 2], f: fn(&Evaluation) -> f64| {
            for ((evaluations, kind), (label, color)) in [(&h, SeriesKind::Line), (&c, SeriesKind::Dashed)]
                .into_iter()
                .zip(labels.into_iter().zip(colors))
            {
                p.series.push(line(label, fine.clone(), evaluations.iter().map(f).collect(), color, kind));
            }
        };
    let mut out = Vec::new();

    let mut p = empty_line("Apparent contrast along the axis", "range [m]", "C");
    model_curves(&mut p, ["model, hemisphere spread", "model, cone spread"], [0, 1], |e| {
        e.contrast.unwrap_or(f64::NAN)
    });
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
        "C(r): the model's two spread options and Monte Carlo with 2σ bars (the window fits the Monte Carlo points)",
        Plot::Line(p),
    )?);

    let mut p = empty_line("Luminances along the axis", "range [m]", "cd/m²");
    p.y_log = true;
    model_curves(&mut p, ["L_T, hemisphere", "L_T, cone"], [0, 1], |e| e.target_luminance.total());
    model_curves(&mut p, ["background, hemisphere", "background, cone"], [3, 4], |e| {
        e.background_luminance.total()
    });
    p.series.push(mc_series(
        "L_T, Monte Carlo",
        rows.iter().map(|r| r.monte_carlo.target_luminance_cd_m2).collect(),
    ));
    let mut bg = mc_series(
        "background, Monte Carlo",
        rows.iter().map(|r| r.monte_carlo.background_luminance_cd_m2).collect(),
    );
    bg.style.color = 5;
    p.series.push(bg);
    out.push(render_figure(
        "luminance",
        "Target and background luminance: model curves, Monte Carlo with 2σ bars",
        Plot::Line(p),
    )?);

    let mut p = empty_line("Received illuminance E_Rsum", "range [m]", "lx");
    p.y_log = true;
    model_curves(&mut p, ["hemisphere", "cone"], [0, 1], Evaluation::e_rsum_lx);
    p.series.push(mc_series("Monte Carlo", rows.iter().map(|r| r.monte_carlo.e_rsum_lx).collect()));
    out.push(render_figure(
        "illuminance",
        "E_Rsum (Eq. 5) against the Monte Carlo target luminance × π τ (D/f)² / 4",
        Plot::Line(p),
    )?);
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn report(
    name: &str,
    rows: &[Row],
    findings: &[Finding],
    detection: &serde_json::Value,
    figures: &[crate::figures::Figure],
    samples: u64,
    wall: f64,
) -> String {
    let mut r = Report::new(&format!("uwllf validate: {name}"));
    r.paragraph(&format!(
        "The analytic model (Duntley's beam spread with both spread options of docs/model.md §4, single-scattering \
         backscatter of Eq. 6) against Monte Carlo photon transport in the same water and geometry, \
         {samples} paths per range and for the background ({wall:.1} s). An approximation holds where the \
         model is within {:.0} % of Monte Carlo; it fails where it is off by more even allowing {SIGMAS} \
         standard errors or the largest single path's share of the value, whichever is larger. It is \
         not said to hold where one path holds more than {:.0} % of a run (a heavy tail: the \
         standard errors are then uncertain themselves).",
        100.0 * AGREEMENT,
        100.0 * TAIL_SHARE
    ));
    let dd = |v: &serde_json::Value| v.as_f64().map_or("none".to_string(), |x| format!("{} m", num(x)));
    r.heading("Detection distance");
    r.key_values(&[
        ("model, hemisphere".into(), dd(&detection["hemisphere_m"])),
        ("model, cone".into(), dd(&detection["cone_m"])),
        (
            "Monte Carlo".into(),
            format!(
                "{} (with |C| ∓ 2σ: {} … {}); {}",
                dd(&detection["monte_carlo_m"]),
                dd(&detection["monte_carlo_low_m"]),
                dd(&detection["monte_carlo_high_m"]),
                detection["monte_carlo_note"].as_str().unwrap_or("")
            ),
        ),
    ]);
    r.heading("Where the approximations hold");
    for f in findings {
        let kind = if f.fails_at_m.is_empty() { NoteKind::Info } else { NoteKind::Warning };
        r.note(&format!("{} spread, {}: {}", f.spread, f.quantity, f.text), kind);
    }
    for fig in figures {
        r.figure(&fig.svg, &fig.caption);
    }
    r.heading("Values");
    let pm = |e: Estimate| format!("{} ± {}", num(e.mean), num(e.stderr));
    let header = [
        "r [m]",
        "r [AL]",
        "MC L_T",
        "hemi L_T",
        "cone L_T",
        "MC background",
        "hemi bg",
        "cone bg",
        "MC C",
        "hemi C",
        "cone C",
    ];
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|x| {
            let m = &x.monte_carlo;
            vec![
                num(x.range_m),
                num(x.range_al),
                pm(m.target_luminance_cd_m2),
                num(x.hemisphere.target_luminance_cd_m2),
                num(x.cone.target_luminance_cd_m2),
                pm(m.background_luminance_cd_m2),
                num(x.hemisphere.background_luminance_cd_m2),
                num(x.cone.background_luminance_cd_m2),
                m.contrast.map_or("–".into(), pm),
                x.hemisphere.contrast.map_or("–".into(), num),
                x.cone.contrast.map_or("–".into(), num),
                format!("{:.1} %", 100.0 * m.largest_path_share),
            ]
        })
        .collect();
    r.table(&header, &body);
    r.to_html()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_allow_for_the_monte_carlo_error() {
        let e = |mean, stderr| Estimate { mean, stderr };
        assert_eq!(compare(1.05, e(1.0, 0.01), 0.0).1, Verdict::Holds);
        assert_eq!(compare(2.0, e(1.0, 0.01), 0.0).1, Verdict::Fails);
        // 30 % off but the Monte Carlo value is only known to 20 %: cannot tell.
        assert_eq!(compare(1.3, e(1.0, 0.2), 0.0).1, Verdict::Undecided);
        assert_eq!(compare(0.0, e(0.0, 0.0), 0.0).1, Verdict::Holds);
        assert_eq!(compare(1.0, e(0.0, 0.0), 0.0), (None, Verdict::Fails));
        // A heavy tail: within 10 % is not good enough to hold, a factor 4 still fails.
        assert_eq!(compare(1.05, e(1.0, 0.01), 0.3).1, Verdict::Undecided);
        assert_eq!(compare(4.0, e(1.0, 0.05), 0.3).1, Verdict::Fails);
        assert_eq!(compare(1.3, e(1.0, 0.01), 0.3).1, Verdict::Undecided);
        // Equal means, but the Monte Carlo value is known to ±100 %: cannot tell.
        assert_eq!(compare(0.07, e(0.068, 0.067), 0.03).1, Verdict::Undecided);
        // One path holding nearly all of a value with a huge error: nothing can be said.
        assert_eq!(compare(8.0, e(331.0, 320.0), 0.97).1, Verdict::Undecided);
        // A contrast of the wrong sign, known well, fails.
        assert_eq!(compare(0.5, e(-0.7, 0.05), 0.05).1, Verdict::Fails);
    }
}
