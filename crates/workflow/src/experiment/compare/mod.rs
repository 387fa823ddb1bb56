//! The comparison with the paper (`uwllf experiment compare`): a transport curves run set
//! beside the paper's stated results (Section III, Figs. 6(b), 7, 8; docs/model.md §9 "The
//! comparison with the paper") and the analytic model's curves on the same plan.
//!
//! [`compare`] reads the run directories of [`super::curves`] (the transport's and one per
//! scattering model), computes the findings ([`findings`]) and draws the figures, and writes
//! them into the transport's run directory, holding its lock: `report.html`, `findings.md`
//! (the table for a README), `findings.json` and `plots/compare-*.svg|png`, each file
//! atomically. A directory that is not such a run, or a missing or unreadable file, is
//! refused naming the file. It returns the findings and what it wrote; the fronts format them.

mod figures;
pub mod findings;
mod run;

use std::path::PathBuf;

use uwllf_report::{NoteKind, Report, num};

use crate::error::{Error, IoContext, Result, write_atomic};
use crate::figures::Figure;
use crate::lock::RunLock;
use findings::{Finding, Verdict};
use run::CurvesRun;

pub use findings::table;

/// The report written into the run directory.
pub const REPORT: &str = "report.html";
/// The findings table in Markdown, written into the run directory.
pub const MARKDOWN: &str = "findings.md";
/// The findings as JSON, written into the run directory.
pub const JSON: &str = "findings.json";
/// The command's name, in findings.json.
pub const COMMAND: &str = "experiment compare";

/// What to compare: a transport run and the model runs to set beside it.
#[derive(Debug, Clone)]
pub struct CompareRequest {
    /// The run directory of `experiment curves --engine montecarlo`; the comparison is
    /// written into it.
    pub run_dir: PathBuf,
    /// Run directories of `experiment curves --engine model` on the same scenario and plan,
    /// one per scattering model.
    pub model_runs: Vec<PathBuf>,
}

/// What the comparison found and wrote.
#[derive(Debug, Clone)]
pub struct Compared {
    /// One row a finding of the paper's.
    pub findings: Vec<Finding>,
    /// The model runs' scattering models, in the order given (the table's model columns).
    pub models: Vec<String>,
    /// findings.json as written.
    pub summary: serde_json::Value,
    /// report.html.
    pub report: PathBuf,
    /// findings.md.
    pub markdown: PathBuf,
    /// findings.json.
    pub json: PathBuf,
    /// The figures, `plots/compare-*.svg` and `.png`.
    pub plots: Vec<PathBuf>,
}

/// Compares the transport run of `request` with the paper and its model runs, and writes the
/// comparison into the transport's run directory. Nothing is written when a run is refused.
pub fn compare(request: &CompareRequest) -> Result<Compared> {
    let transport = CurvesRun::read(&request.run_dir)?;
    if transport.engine != "montecarlo" {
        return Err(Error::Input(format!(
            "{}: RUN_DIR must be a transport run (`experiment curves --engine montecarlo`), this one is --engine {}; \
             give a model run with --model-run",
            transport.file().display(),
            transport.engine
        )));
    }
    let mut models: Vec<CurvesRun> = Vec::new();
    for dir in &request.model_runs {
        let m = CurvesRun::read(dir)?;
        transport.check_beside(&m)?;
        if models.iter().any(|o| o.scattering == m.scattering) {
            return Err(Error::Input(format!(
                "{}: a second model run of scattering {}; give one run per scattering model",
                m.file().display(),
                m.scattering
            )));
        }
        models.push(m);
    }
    let found = findings::findings(&transport, &models);
    let names: Vec<String> = models.iter().map(|m| m.scattering.clone()).collect();
    let figures = figures::figures(&transport, &models)?;
    let md = markdown_file(&transport, &models, &found, &names);
    let summary = serde_json::json!({
        "uwllf_version": env!("CARGO_PKG_VERSION"),
        "command": COMMAND,
        "scenario": transport.scenario,
        "run_dir": transport.dir.display().to_string(),
        "model_runs": models.iter().map(|m| serde_json::json!({
            "dir": m.dir.display().to_string(), "scattering": m.scattering })).collect::<Vec<_>>(),
        "plan": {
            "distances_m": transport.distances_m,
            "intensity_fractions": transport.fractions,
            "divergences_deg": transport.divergences_deg,
            "is_paper_table_3": is_paper_plan(&transport),
        },
        "transport_complete": transport.complete,
        "points_short_of_target_se": transport.short_of_target,
        "findings": found,
    });
    let html = report(&transport, &models, &found, &names, &figures);

    let _lock = RunLock::take(&request.run_dir)?;
    let dir = &request.run_dir;
    let plots_dir = dir.join("plots");
    std::fs::create_dir_all(&plots_dir).io(|| format!("creating {}", plots_dir.display()))?;
    let mut plots = Vec::new();
    for f in &figures {
        for (ext, bytes) in [("svg", f.svg.as_bytes()), ("png", &f.png[..])] {
            let path = plots_dir.join(format!("{}.{ext}", f.name));
            write_atomic(&path, bytes)?;
            plots.push(path);
        }
    }
    let json_text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Io { what: format!("formatting {JSON}"), error: e.into() })?
        + "\n";
    let (json_file, md_file, html_file) = (dir.join(JSON), dir.join(MARKDOWN), dir.join(REPORT));
    write_atomic(&json_file, json_text.as_bytes())?;
    write_atomic(&md_file, md.as_bytes())?;
    write_atomic(&html_file, html.as_bytes())?;
    Ok(Compared {
        findings: found,
        models: names,
        summary,
        report: html_file,
        markdown: md_file,
        json: json_file,
        plots,
    })
}

/// Whether the run's plan is the paper's whole Table 3.
fn is_paper_plan(run: &CurvesRun) -> bool {
    let p = uwllf_render::experiment::Plan::paper();
    let sorted = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v
    };
    sorted(&p.distances_m) == run.distances_m
        && sorted(&p.intensity_fractions) == sorted(&run.fractions)
        && sorted(&p.divergences_deg) == sorted(&run.divergences_deg)
}
/// What the reader must know before trusting a row: a reduced plan, capped effort, an
/// unfinished run.
fn caveats(run: &CurvesRun) -> Vec<String> {
    let mut out = Vec::new();
    if !is_paper_plan(run) {
        out.push(format!(
            "A reduced plan, not the paper's Table 3: {} distances ({} – {} m), intensity fractions {}, divergences {}°. \
             Each DD is interpolated between the plan's distances, and the spread over divergence covers only the \
             plan's divergences.",
            run.distances_m.len(),
            num(run.distances_m[0]),
            num(*run.distances_m.last().unwrap_or(&0.0)),
            run.fractions.iter().map(|f| num(*f)).collect::<Vec<_>>().join(", "),
            run.divergences_deg.iter().map(|d| num(*d)).collect::<Vec<_>>().join(", "),
        ));
    }
    if let Some(n) = run.short_of_target.filter(|&n| n > 0) {
        out.push(format!(
            "Capped effort: {n} of {} points stopped at --max-paths short of --target-se; their standard errors \
             (and the intervals below) are as large as the cap left them.",
            run.points.len()
        ));
    }
    if !run.complete {
        out.push(format!(
            "The transport run is not complete ({} points so far): rerun `uwllf experiment curves` with its options to \
             finish it, then compare again.",
            run.points.len()
        ));
    }
    out
}

fn markdown_file(transport: &CurvesRun, models: &[CurvesRun], found: &[Finding], names: &[String]) -> String {
    let mut md = format!(
        "Findings of `uwllf experiment compare` for {} (scenario \"{}\"){}.\n\n",
        transport.dir.display(),
        transport.scenario,
        if models.is_empty() {
            String::new()
        } else {
            format!(
                ", models from {}",
                models.iter().map(|m| m.dir.display().to_string()).collect::<Vec<_>>().join(", ")
            )
        }
    );
    for c in caveats(transport) {
        md.push_str(&format!("> {c}\n\n"));
    }
    md.push_str(&findings::markdown(found, names));
    md
}

fn report(
    transport: &CurvesRun,
    models: &[CurvesRun],
    found: &[Finding],
    names: &[String],
    figures: &[Figure],
) -> String {
    let mut r = Report::new(&format!("uwllf experiment compare — {}", transport.scenario));
    r.paragraph(
        "The pool experiment of Sun et al. (IEEE Access 2018, Section III, Table 3) simulated by line-of-sight photon \
         transport (`uwllf experiment curves --engine montecarlo`), set beside the paper's stated results and the \
         analytic model's curves on the same plan (docs/model.md §9). The transport is judged against the paper; \
         each model against the transport, as `uwllf validate` judges it (inside the transport's ∓2σ interval or \
         within 10 %).",
    );
    for c in caveats(transport) {
        r.note(&c, NoteKind::Warning);
    }
    let disagree = found.iter().filter(|f| f.transport_vs_paper == Verdict::Disagrees).count();
    let agree = found.iter().filter(|f| f.transport_vs_paper == Verdict::Agrees).count();
    r.note(
        &format!(
            "Transport against the paper: {agree} of {} findings agree, {disagree} disagree, the rest are bounds or \
             undetermined.",
            found.len()
        ),
        if disagree > 0 { NoteKind::Failure } else { NoteKind::Info },
    );
    r.heading("Findings");
    let (header, rows) = findings::table(found, names);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    r.table(&header, &rows);
    r.heading("How each finding is judged");
    let rules: Vec<Vec<String>> =
        found.iter().map(|f| vec![f.finding.clone(), f.paper_source.into(), f.rule.clone()]).collect();
    r.table(&["finding", "paper", "transport against the paper"], &rules);
    r.heading("Runs");
    let mut rows = vec![
        ("transport run".to_string(), transport.dir.display().to_string()),
        (
            "transport effort".into(),
            format!(
                "{} paths in {} s; {} of {} points short of --target-se",
                transport.paths_traced.map_or("-".into(), |p| p.to_string()),
                num(transport.wall_s),
                transport.short_of_target.unwrap_or(0),
                transport.points.len()
            ),
        ),
    ];
    rows.extend(transport.options.iter().map(|(k, v)| (format!("  {k}"), v.clone())));
    for m in models {
        rows.push((format!("model run ({})", m.scattering), m.dir.display().to_string()));
    }
    r.key_values(&rows);
    r.heading("Figures");
    for f in figures {
        r.figure(&f.svg, &f.caption);
    }
    r.paragraph(&format!(
        "Files beside this page: {MARKDOWN} (the findings table in Markdown), {JSON}, plots/compare-*.svg and *.png, \
         and the run's own curves.csv and curves.json."
    ));
    r.to_html()
}
