//! `uwllf validate --suite`: every reading of the model ([`READINGS`]) against Monte Carlo
//! over a directory of scenarios and their ranges — the check of `uwllf validate` on many
//! rigs at once. Writes `suite.csv` / `suite.json` (one row per scenario, range, quantity and
//! reading), `detection.csv` (per scenario the Monte Carlo detection distance with its
//! interval, or "at least" the last range), error maps per reading and quantity
//! (`maps/*.svg|png`), `errors.csv` and `report.html`. A scenario that cannot be read or run
//! is recorded and the suite goes on; the command then exits 2.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail, ensure};
use serde::{Deserialize, Serialize};
use uwllf_report::{Heatmap, NoteKind, Plot, Report};

use super::validate::{AGREEMENT, Check, Checked, QUANTITIES, READINGS, Verdict, cell, point};
use crate::args::{GeometryArgs, ValidateArgs};
use crate::figures::{Figure, render_figure};
use crate::output::{self, num};
use crate::progress::Bar;
use crate::staging::Staging;

/// Paths per range and run when `--samples` is not given: about 3 % standard error on the
/// default scenario's background at 5.1 m (measured: 3.05 % with 5e5 paths, 2.25 % with 2e6;
/// the target luminance there is 15 % and 9.6 %, see BENCHMARKS.md).
pub const SUITE_SAMPLES: u64 = 500_000;
/// The ranges of a scenario the suite file gives none for [AL of the scenario's `c_ref`].
pub const DEFAULT_RANGES_AL: [f64; 9] = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0];
/// The suite file's name inside the suite directory.
pub const SUITE_FILE: &str = "suite.toml";

/// `suite.toml`: the scenarios of the suite and their options.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SuiteFile {
    /// Ranges of every scenario that gives none [AL].
    ranges_al: Option<Vec<f64>>,
    #[serde(default)]
    scenario: Vec<Entry>,
}

/// One scenario of `suite.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    /// The scenario file, relative to the suite directory.
    file: PathBuf,
    /// The name in the suite's tables; default the file's stem.
    name: Option<String>,
    /// Put the camera in the paper's pool (as `--pool`).
    #[serde(default)]
    pool: bool,
    /// Ranges [AL of the scenario's `c_ref`].
    ranges_al: Option<Vec<f64>>,
}

/// One scenario to run.
#[derive(Debug, Clone)]
struct Item {
    name: String,
    file: PathBuf,
    pool: bool,
    ranges_al: Vec<f64>,
}

/// The scenarios of `a`'s suite, `--only` and `--ranges-al` applied.
fn items(a: &ValidateArgs) -> anyhow::Result<Vec<Item>> {
    let dir = &a.suite_dir;
    ensure!(dir.is_dir(), "--suite-dir {}: not a directory", dir.display());
    let listing = dir.join(SUITE_FILE);
    let mut out: Vec<Item> = if listing.is_file() {
        let text =
            std::fs::read_to_string(&listing).with_context(|| format!("reading {}", listing.display()))?;
        let f: SuiteFile = toml::from_str(&text).with_context(|| format!("{}", listing.display()))?;
        let common = f.ranges_al.unwrap_or_else(|| DEFAULT_RANGES_AL.to_vec());
        f.scenario
            .into_iter()
            .map(|e| Item {
                name: e.name.unwrap_or_else(|| stem(&e.file)),
                file: dir.join(&e.file),
                pool: e.pool,
                ranges_al: e.ranges_al.unwrap_or_else(|| common.clone()),
            })
            .collect()
    } else {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("listing {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        files
            .into_iter()
            .map(|p| Item { name: stem(&p), file: p, pool: false, ranges_al: DEFAULT_RANGES_AL.to_vec() })
            .collect()
    };
    let mut seen = std::collections::BTreeSet::new();
    for i in &out {
        ensure!(seen.insert(i.name.clone()), "the suite names `{}` twice", i.name);
    }
    if !a.only.is_empty() {
        for n in &a.only {
            ensure!(
                out.iter().any(|i| &i.name == n),
                "--only {n}: no such scenario in the suite (it has {})",
                out.iter().map(|i| i.name.as_str()).collect::<Vec<_>>().join(", ")
            );
        }
        out.retain(|i| a.only.contains(&i.name));
    }
    for i in &mut out {
        if let Some(al) = &a.ranges_al {
            i.ranges_al = al.0.clone();
        }
        // `--pool` puts every scenario in the pool.
        i.pool |= a.geometry.pool;
    }
    ensure!(!out.is_empty(), "the suite in {} has no scenarios", dir.display());
    Ok(out)
}

fn stem(p: &Path) -> String {
    p.file_stem().map_or_else(|| p.display().to_string(), |s| s.to_string_lossy().to_string())
}

/// A scenario ready to run.
struct Prepared {
    item: Item,
    scenario_name: String,
    scene: uwllf_optics::Scene,
    options: uwllf_model::ModelOptions,
    ranges_m: Vec<f64>,
    geometry: GeometryArgs,
}

/// A scenario that ran.
struct Done {
    item: Item,
    scenario_name: String,
    checked: Checked,
    wall_s: f64,
}

/// A scenario that could not be read or run.
#[derive(Debug, Clone, Serialize)]
struct Failure {
    scenario: String,
    file: String,
    error: String,
}

/// One row of suite.csv / suite.json.
#[derive(Debug, Clone, Serialize)]
struct SuiteRow {
    scenario: String,
    pool: bool,
    range_m: f64,
    range_al: f64,
    quantity: &'static str,
    reading: &'static str,
    model: Option<f64>,
    mc: Option<f64>,
    mc_stderr: Option<f64>,
    relative_error: Option<f64>,
    verdict: Verdict,
    mc_largest_path_share: f64,
}

fn prepare(item: &Item, g: &GeometryArgs) -> anyhow::Result<Prepared> {
    let loaded = crate::scenario::load(Some(&item.file))?;
    let scene = loaded.resolved.scene.clone();
    ensure!(!item.ranges_al.is_empty(), "no ranges");
    for &r in &item.ranges_al {
        ensure!(r.is_finite() && r > 0.0, "ranges_al: every range must be positive and finite, got {r} AL");
    }
    let ranges_m: Vec<f64> = item.ranges_al.iter().map(|&al| scene.water.range_m(al)).collect();
    let mut geometry = g.clone();
    geometry.pool |= item.pool;
    super::imaging::surfaces(&geometry, &scene)?;
    Ok(Prepared {
        item: item.clone(),
        scenario_name: loaded.resolved.name.clone(),
        scene,
        options: loaded.resolved.options,
        ranges_m,
        geometry,
    })
}

pub fn run(a: &ValidateArgs) -> anyhow::Result<ExitCode> {
    if let Some(s) = &a.scenario {
        bail!("--suite takes its scenarios from --suite-dir, not a scenario file ({})", s.display());
    }
    ensure!(
        a.ranges_m.is_none(),
        "--suite takes ranges in AL (--ranges-al or the suite file), not --ranges-m"
    );
    let samples = a.samples.unwrap_or(SUITE_SAMPLES);
    ensure!(samples >= 2, "--samples must be at least 2 (a standard error needs two), got {samples}");
    super::transport::settings(&a.transport)?;
    super::transport::estimator(&a.transport)?;
    let items = items(a)?;

    let mut failures = Vec::new();
    let mut prepared = Vec::new();
    for item in &items {
        match prepare(item, &a.geometry) {
            Ok(p) => prepared.push(p),
            Err(e) => failures.push(Failure {
                scenario: item.name.clone(),
                file: item.file.display().to_string(),
                error: format!("{e:#}"),
            }),
        }
    }
    let mut staging = Staging::begin(&a.output, "validate", a.force.force)?;
    let checks: Vec<Check> = prepared
        .iter()
        .map(|p| Check {
            scene: &p.scene,
            options: p.options,
            ranges_m: &p.ranges_m,
            samples,
            range_samples: None,
            transport: &a.transport,
            geometry: &p.geometry,
        })
        .collect();
    let total: u64 = checks.iter().map(Check::paths).sum();
    let bar = Bar::new("suite", crate::progress::quiet());
    let start = Instant::now();
    let mut done = Vec::new();
    let mut offset = 0;
    for (p, check) in prepared.iter().zip(&checks) {
        let t0 = Instant::now();
        let name = &p.item.name;
        match check.run(&|d, note| bar.set(offset + d, total, &format!("{name}: {note}"))) {
            Ok(checked) => done.push(Done {
                item: p.item.clone(),
                scenario_name: p.scenario_name.clone(),
                checked,
                wall_s: t0.elapsed().as_secs_f64(),
            }),
            Err(e) => failures.push(Failure {
                scenario: name.clone(),
                file: p.item.file.display().to_string(),
                error: format!("{e:#}"),
            }),
        }
        offset += check.paths();
    }
    let wall = start.elapsed().as_secs_f64();
    bar.finish();
    // The suite's order, whatever failed where.
    let order = |n: &str| items.iter().position(|i| i.name == n).unwrap_or(usize::MAX);
    failures.sort_by_key(|f| order(&f.scenario));

    let rows = suite_rows(&done);
    let summary = Summary::of(&done, &rows);
    let json = serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "suite_dir": a.suite_dir.display().to_string(),
        "samples_per_run": samples,
        "max_scatter": a.transport.max_scatter,
        "seed": a.transport.seed,
        "estimator": format!("{:?}", a.transport.estimator).to_lowercase(),
        "agreement": AGREEMENT,
        "wall_s": wall,
        "readings": READINGS.iter().map(|r| serde_json::json!({ "name": r.name, "description": r.description })).collect::<Vec<_>>(),
        "quantities": QUANTITIES.iter().map(|q| serde_json::json!({ "name": q.name, "key": q.key })).collect::<Vec<_>>(),
        "scenarios": done.iter().map(|d| serde_json::json!({
            "name": d.item.name,
            "file": d.item.file.display().to_string(),
            "scenario_name": d.scenario_name,
            "pool": d.item.pool,
            "ranges_al": d.item.ranges_al,
            "ranges_m": d.checked.rows.iter().map(|r| r.range_m).collect::<Vec<_>>(),
            "detection_distance": d.checked.detection,
            "wall_s": d.wall_s,
        })).collect::<Vec<_>>(),
        "errors": failures,
        "summary": summary,
        "rows": rows,
    });
    staging.write("suite.json", (serde_json::to_string_pretty(&json)? + "\n").as_bytes())?;
    staging.write("suite.csv", suite_csv(&rows)?.as_bytes())?;
    staging.write("detection.csv", detection_csv(&done)?.as_bytes())?;
    staging.write("errors.csv", errors_csv(&failures)?.as_bytes())?;
    let maps = if done.is_empty() { Vec::new() } else { maps(&done)? };
    for m in &maps {
        staging.write(&format!("maps/{}.svg", m.name), m.svg.as_bytes())?;
        staging.write(&format!("maps/{}.png", m.name), &m.png)?;
    }
    let html = report(&done, &failures, &summary, &maps, samples, wall);
    staging.write("report.html", html.as_bytes())?;
    let written = staging.commit()?;

    let mut lines: Vec<(String, String)> = vec![
        ("scenarios".into(), format!("{} run, {} failed", done.len(), failures.len())),
        (
            "points".into(),
            format!(
                "{} (scenario × range × quantity × reading), {samples} paths a run, {wall:.1} s",
                rows.len()
            ),
        ),
    ];
    for s in &summary.per_reading {
        lines.push((s.reading.into(), s.text()));
    }
    for f in &failures {
        lines.push((format!("failed: {}", f.scenario), f.error.clone()));
    }
    lines.push(("written".into(), written.display().to_string()));
    output::emit(&output::key_value_table(&lines), None)?;
    Ok(if failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(2) })
}

fn suite_rows(done: &[Done]) -> Vec<SuiteRow> {
    let mut out = Vec::new();
    for d in done {
        for row in &d.checked.rows {
            for q in &QUANTITIES {
                for (k, reading) in READINGS.iter().enumerate() {
                    let p = point(row, q, k);
                    out.push(SuiteRow {
                        scenario: d.item.name.clone(),
                        pool: d.item.pool,
                        range_m: row.range_m,
                        range_al: row.range_al,
                        quantity: q.key,
                        reading: reading.name,
                        model: p.model,
                        mc: p.mc.map(|e| e.mean),
                        mc_stderr: p.mc.map(|e| e.stderr),
                        relative_error: p.relative_error(),
                        verdict: p.verdict,
                        mc_largest_path_share: row.monte_carlo.largest_path_share,
                    });
                }
            }
        }
    }
    out
}

/// The columns of suite.csv.
pub const SUITE_COLUMNS: [&str; 12] = [
    "scenario",
    "pool",
    "range_m",
    "range_al",
    "quantity",
    "reading",
    "model",
    "mc",
    "mc_stderr",
    "relative_error",
    "verdict",
    "mc_largest_path_share",
];

fn suite_csv(rows: &[SuiteRow]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(vec![]);
    w.write_record(SUITE_COLUMNS)?;
    let o = |x: Option<f64>| x.map_or(String::new(), cell);
    for r in rows {
        w.write_record([
            r.scenario.clone(),
            r.pool.to_string(),
            cell(r.range_m),
            cell(r.range_al),
            r.quantity.to_string(),
            r.reading.to_string(),
            o(r.model),
            o(r.mc),
            o(r.mc_stderr),
            o(r.relative_error),
            r.verdict.name().to_string(),
            cell(r.mc_largest_path_share),
        ])?;
    }
    crate::output::safe_csv(&String::from_utf8(w.into_inner()?)?)
}

fn detection_csv(done: &[Done]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(vec![]);
    let mut header: Vec<String> = [
        "scenario",
        "pool",
        "last_range_m",
        "mc_beyond_last_range",
        "mc_dd_m",
        "mc_dd_low_m",
        "mc_dd_high_m",
        "mc_dd_al",
    ]
    .map(String::from)
    .to_vec();
    header.extend(READINGS.iter().map(|r| format!("{}_dd_m", r.name)));
    w.write_record(&header)?;
    let o = |x: Option<f64>| x.map_or(String::new(), cell);
    for d in done {
        let dd = &d.checked.detection;
        let water = &d.checked.models[0].scene().water;
        // "At least the last range": the sampled value is only a bound, so no number.
        let mc = |x: Option<f64>| if dd.beyond_last_range { String::new() } else { o(x) };
        let mut rec = vec![
            d.item.name.clone(),
            d.item.pool.to_string(),
            cell(dd.last_range_m),
            dd.beyond_last_range.to_string(),
            mc(dd.monte_carlo_m),
            mc(dd.monte_carlo_low_m),
            mc(dd.monte_carlo_high_m),
            mc(dd.monte_carlo_m.map(|m| water.range_al(m))),
        ];
        rec.extend(dd.models_m.iter().map(|x| o(*x)));
        w.write_record(&rec)?;
    }
    crate::output::safe_csv(&String::from_utf8(w.into_inner()?)?)
}

fn errors_csv(failures: &[Failure]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(vec![]);
    w.write_record(["scenario", "file", "error"])?;
    for f in failures {
        w.write_record([&f.scenario, &f.file, &f.error])?;
    }
    crate::output::safe_csv(&String::from_utf8(w.into_inner()?)?)
}

/// Counts and worst errors of a set of points.
#[derive(Debug, Clone, Default, Serialize)]
struct Tally {
    /// Points with both a model and a Monte Carlo value.
    points: usize,
    /// Of them, `|relative error| ≤ AGREEMENT`.
    within: usize,
    holds: usize,
    fails: usize,
    undecided: usize,
    /// The largest `|relative error|` per quantity (by key), with where it is.
    worst: Vec<Worst>,
}

#[derive(Debug, Clone, Serialize)]
struct Worst {
    quantity: &'static str,
    relative_error: Option<f64>,
    scenario: String,
    range_al: f64,
}

impl Tally {
    fn of<'a>(rows: impl Iterator<Item = &'a SuiteRow> + Clone) -> Self {
        let mut t = Tally::default();
        for r in rows.clone() {
            let Some(e) = r.relative_error else { continue };
            t.points += 1;
            t.within += usize::from(e.abs() <= AGREEMENT);
            match r.verdict {
                Verdict::Holds => t.holds += 1,
                Verdict::Fails => t.fails += 1,
                Verdict::Undecided => t.undecided += 1,
            }
        }
        for q in &QUANTITIES {
            let w = rows
                .clone()
                .filter(|r| r.quantity == q.key)
                .filter_map(|r| r.relative_error.map(|e| (e, r)))
                .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
            t.worst.push(Worst {
                quantity: q.key,
                relative_error: w.map(|x| x.0),
                scenario: w.map_or(String::new(), |x| x.1.scenario.clone()),
                range_al: w.map_or(f64::NAN, |x| x.1.range_al),
            });
        }
        t
    }

    fn share(&self) -> Option<f64> {
        (self.points > 0).then(|| self.within as f64 / self.points as f64)
    }
}

#[derive(Debug, Clone, Serialize)]
struct ReadingSummary {
    reading: &'static str,
    #[serde(flatten)]
    tally: Tally,
    share_within: Option<f64>,
}

impl ReadingSummary {
    fn text(&self) -> String {
        let t = &self.tally;
        format!(
            "{} of {} points within {:.0} % ({}); holds {}, fails {}, undecided {}",
            t.within,
            t.points,
            100.0 * AGREEMENT,
            self.share_within.map_or("–".into(), |s| format!("{:.0} %", 100.0 * s)),
            t.holds,
            t.fails,
            t.undecided
        )
    }
}

#[derive(Debug, Clone, Serialize)]
struct ScenarioSummary {
    reading: &'static str,
    scenario: String,
    #[serde(flatten)]
    tally: Tally,
    share_within: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
struct Summary {
    per_reading: Vec<ReadingSummary>,
    per_scenario: Vec<ScenarioSummary>,
}

impl Summary {
    fn of(done: &[Done], rows: &[SuiteRow]) -> Self {
        let per_reading = READINGS
            .iter()
            .map(|r| {
                let tally = Tally::of(rows.iter().filter(|x| x.reading == r.name));
                ReadingSummary { reading: r.name, share_within: tally.share(), tally }
            })
            .collect();
        let mut per_scenario = Vec::new();
        for r in READINGS {
            for d in done {
                let tally =
                    Tally::of(rows.iter().filter(|x| x.reading == r.name && x.scenario == d.item.name));
                per_scenario.push(ScenarioSummary {
                    reading: r.name,
                    scenario: d.item.name.clone(),
                    share_within: tally.share(),
                    tally,
                });
            }
        }
        Summary { per_reading, per_scenario }
    }
}

/// The error maps: one a reading and quantity, rows the scenarios (bottom to top in the
/// suite's order), columns the ranges in AL, colour `|model − MC| / |MC|` on a log scale.
fn maps(done: &[Done]) -> anyhow::Result<Vec<Figure>> {
    let mut xs: Vec<f64> = done.iter().flat_map(|d| d.checked.rows.iter().map(|r| r.range_al)).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
    let ys: Vec<f64> = (1..=done.len()).map(|i| i as f64).collect();
    let legend: Vec<String> =
        done.iter().enumerate().map(|(i, d)| format!("{} = {}", i + 1, d.item.name)).collect();
    let mut out = Vec::new();
    for (k, reading) in READINGS.iter().enumerate() {
        for q in &QUANTITIES {
            let mut values = vec![f64::NAN; xs.len() * ys.len()];
            for (iy, d) in done.iter().enumerate() {
                for row in &d.checked.rows {
                    let Some(ix) =
                        xs.iter().position(|&x| (x - row.range_al).abs() <= 1e-9 * x.abs().max(1.0))
                    else {
                        continue;
                    };
                    if let Some(e) = point(row, q, k).relative_error() {
                        // A perfect match still shows: the colour bar starts at 0.1 %.
                        values[iy * xs.len() + ix] = e.abs().max(1e-3);
                    }
                }
            }
            let map = Heatmap {
                title: format!("{}: {} against Monte Carlo", reading.name, q.name),
                x_label: "range [AL of c_ref]".into(),
                y_label: "scenario (see the caption)".into(),
                color_label: "|model − MC| / |MC|".into(),
                xs: xs.clone(),
                ys: ys.clone(),
                values,
                x_log: false,
                y_log: false,
                log_color: true,
                color_range: Some((1e-2, 10.0)),
                contours: Vec::new(),
                markers: Vec::new(),
                overlays: Vec::new(),
                categorical: None,
                ..Default::default()
            };
            let name = format!("{}-{}", reading.name, q.key);
            let caption = format!(
                "{}, {}: relative error against Monte Carlo (log colour, 1 % to ×10; {:.0} % is the agreement \
                 line); no colour: no value. Rows: {}",
                reading.name,
                q.name,
                100.0 * AGREEMENT,
                legend.join(", ")
            );
            out.push(render_figure(&name, &caption, Plot::Heat(map))?);
        }
    }
    Ok(out)
}

/// A relative error in words: a percentage, or the ratio `×q` where the model is more than
/// twice Monte Carlo.
fn pct(x: Option<f64>) -> String {
    match x {
        None => "–".into(),
        Some(e) if e > 1.0 => format!("×{}", num(1.0 + e)),
        Some(e) => format!("{:+.0} %", 100.0 * e),
    }
}

fn report(
    done: &[Done],
    failures: &[Failure],
    summary: &Summary,
    maps: &[Figure],
    samples: u64,
    wall: f64,
) -> String {
    let mut r = Report::new("uwllf validate --suite");
    let readings: Vec<String> = READINGS.iter().map(|x| format!("{} ({})", x.name, x.description)).collect();
    r.paragraph(&format!(
        "Every reading of the analytic model — {} — against Monte Carlo photon transport over {} scenarios \
         and their ranges, {samples} paths a run (one run a range with the board, one for the background), \
         {wall:.1} s in all. Relative error: (model − MC) / |MC|. A reading holds at a point where it is \
         within {:.0} % and the Monte Carlo value is known well enough to tell; it fails where it is off by \
         more even allowing 2 standard errors or the largest path's share (as in uwllf validate).",
        readings.join("; "),
        done.len(),
        100.0 * AGREEMENT
    ));
    if !failures.is_empty() {
        r.heading("Scenarios that failed");
        for f in failures {
            r.note(&format!("{} ({}): {}", f.scenario, f.file, f.error), NoteKind::Warning);
        }
    }
    let worst_cells = |t: &Tally, with_place: bool| -> Vec<String> {
        t.worst
            .iter()
            .map(|w| {
                if with_place && w.relative_error.is_some() {
                    format!("{} ({}, {} AL)", pct(w.relative_error), w.scenario, num(w.range_al))
                } else {
                    pct(w.relative_error)
                }
            })
            .collect()
    };
    let q_names: Vec<String> = QUANTITIES.iter().map(|q| format!("worst {}", q.name)).collect();
    r.heading("Summary per reading");
    let mut header: Vec<&str> =
        vec!["reading", "points", "within 10 %", "share", "holds", "fails", "undecided"];
    header.extend(q_names.iter().map(String::as_str));
    let body: Vec<Vec<String>> = summary
        .per_reading
        .iter()
        .map(|s| {
            let t = &s.tally;
            let mut row = vec![
                s.reading.to_string(),
                t.points.to_string(),
                t.within.to_string(),
                s.share_within.map_or("–".into(), |x| format!("{:.0} %", 100.0 * x)),
                t.holds.to_string(),
                t.fails.to_string(),
                t.undecided.to_string(),
            ];
            row.extend(worst_cells(t, true));
            row
        })
        .collect();
    r.table(&header, &body);

    r.heading("Per reading and scenario");
    let mut header: Vec<&str> = vec!["reading", "scenario", "within 10 %", "holds", "fails"];
    header.extend(q_names.iter().map(String::as_str));
    let body: Vec<Vec<String>> = summary
        .per_scenario
        .iter()
        .map(|s| {
            let t = &s.tally;
            let mut row = vec![
                s.reading.to_string(),
                s.scenario.clone(),
                s.share_within.map_or("–".into(), |x| format!("{:.0} % of {}", 100.0 * x, t.points)),
                t.holds.to_string(),
                t.fails.to_string(),
            ];
            row.extend(worst_cells(t, false));
            row
        })
        .collect();
    r.table(&header, &body);

    r.heading("Detection distance");
    r.paragraph(
        "Monte Carlo's detection distance is interpolated between the sampled ranges, with the interval \
         from |C| moved by ∓2 standard errors; where the target is still detectable at the last range, it \
         is at least that range. The readings' come from the model's own scan (docs/model.md §7).",
    );
    let dd = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{} m", num(x)));
    let mut header: Vec<String> =
        ["scenario", "pool", "ranges [AL]", "Monte Carlo DD", "Monte Carlo DD [AL]"]
            .map(String::from)
            .to_vec();
    header.extend(READINGS.iter().map(|x| format!("{} DD", x.name)));
    let body: Vec<Vec<String>> = done
        .iter()
        .map(|d| {
            let det = &d.checked.detection;
            let water = &d.checked.models[0].scene().water;
            let rows = &d.checked.rows;
            let mut row = vec![
                d.item.name.clone(),
                if d.item.pool { "yes".into() } else { "no".into() },
                format!(
                    "{} … {} ({})",
                    num(rows[0].range_al),
                    num(rows[rows.len() - 1].range_al),
                    rows.len()
                ),
                det.monte_carlo_text(),
                if det.beyond_last_range {
                    format!("≥ {}", num(water.range_al(det.last_range_m)))
                } else {
                    det.monte_carlo_m.map_or("none".into(), |m| num(water.range_al(m)))
                },
            ];
            row.extend(det.models_m.iter().map(|x| dd(*x)));
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    r.table(&header, &body);

    r.heading("Error maps");
    for m in maps {
        r.figure(&m.svg, &m.caption);
    }
    r.heading("Scenarios");
    let body: Vec<Vec<String>> = done
        .iter()
        .enumerate()
        .map(|(i, d)| {
            vec![
                (i + 1).to_string(),
                d.item.name.clone(),
                d.scenario_name.clone(),
                d.item.file.display().to_string(),
                format!("{:.1} s", d.wall_s),
            ]
        })
        .collect();
    r.table(&["row", "name", "scenario", "file", "wall"], &body);
    r.to_html()
}
