//! `uwllf validate --suite`: every reading of the model against Monte Carlo over a directory
//! of scenarios and their ranges (`uwllf_workflow::suite`, which says what is written). This
//! front reads the arguments, draws the progress bar, prints the summary and sets the exit
//! code. The output directory is resumed: a rerun with the same options runs only the
//! configurations that have no result yet (other options are refused unless `--force`). A
//! scenario that cannot be read or run is recorded and the suite goes on; the command then
//! exits 2.

use std::process::ExitCode;

use anyhow::{bail, ensure};
use uwllf_workflow::check::Precision;
use uwllf_workflow::suite::{self, Outcome, SUITE_SAMPLES, SuiteDir, SuiteOptions};

use crate::args::ValidateArgs;
use crate::output;
use crate::progress::Bar;

/// `--target-error` and `--max-samples` (default 8 × `samples`).
pub fn precision(a: &ValidateArgs, samples: u64) -> Option<Precision> {
    a.target_error.map(|relative| Precision::to_target(relative, a.max_samples, samples))
}

/// The suite's options from the command line.
fn options(a: &ValidateArgs) -> SuiteOptions {
    let samples = a.samples.unwrap_or(SUITE_SAMPLES);
    SuiteOptions {
        suite_dir: a.suite_dir.clone(),
        samples,
        precision: precision(a, samples),
        ranges_al: a.ranges_al.as_ref().map(|p| p.0.clone()),
        only: a.only.clone(),
        transport: (&a.transport).into(),
        geometry: (&a.geometry).into(),
    }
}

pub fn run(a: &ValidateArgs) -> anyhow::Result<ExitCode> {
    if let Some(s) = &a.scenario {
        bail!("--suite takes its scenarios from --suite-dir, not a scenario file ({})", s.display());
    }
    ensure!(
        a.ranges_m.is_none(),
        "--suite takes ranges in AL (--ranges-al or the suite file), not --ranges-m"
    );
    let o = options(a);
    o.check()?;
    let all = suite::configurations(&o)?;
    let dir = SuiteDir::open(&a.output, &o, a.force.force)?;

    let pending = dir.pending(&all);
    let already = all.len() - pending.len();
    let mut prepared = Vec::new();
    for c in pending {
        match suite::prepare(&c, &o) {
            Ok(p) => {
                super::print_warnings(&p.warnings);
                prepared.push(p);
            }
            Err(e) => {
                dir.record_failure(&c, &e.to_string())?;
            }
        }
    }
    let total: u64 = prepared.iter().map(|p| p.paths(&o)).sum();
    let bar = Bar::new("suite", crate::progress::quiet());
    let mut offset = 0;
    for p in &prepared {
        let name = &p.configuration.name;
        let outcome = dir.run(p, &o, &|d, note| bar.set(offset + d, total, &format!("{name}: {note}")))?;
        if let Outcome::Failed(f) = outcome {
            bar.note(&format!("{name} failed: {}", f.error));
        }
        offset += p.paths(&o);
    }
    bar.finish();
    let done = dir.assemble(&all, &o)?;

    let mut lines: Vec<(String, String)> = vec![
        ("scenarios".into(), format!("{} run, {} failed", done.runs.len(), done.failures.len())),
        (
            "points".into(),
            format!(
                "{} (scenario × range × quantity × reading), {}, {:.1} s",
                done.rows.len(),
                o.effort_text(),
                done.wall_s
            ),
        ),
    ];
    if already > 0 {
        lines
            .push(("resumed".into(), format!("{already} of {} configurations were already done", all.len())));
    }
    for s in &done.summary.per_reading {
        lines.push((s.reading.into(), s.text()));
    }
    for f in &done.failures {
        lines.push((format!("failed: {}", f.scenario), f.error.clone()));
    }
    lines.push(("written".into(), done.written.display().to_string()));
    output::emit(&output::key_value_table(&lines), None)?;
    Ok(if done.failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(2) })
}
