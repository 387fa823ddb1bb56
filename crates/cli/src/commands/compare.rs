//! `uwllf experiment compare RUN_DIR [--model-run DIR ...]`: the arguments as a
//! [`CompareRequest`], the comparison ([`uwllf_workflow::experiment::compare`]; docs/model.md
//! §9 "The comparison with the paper"), which writes report.html, findings.md, findings.json
//! and plots/ into the run directory, and the findings on stdout.

use std::process::ExitCode;

use uwllf_workflow::experiment::compare::{self, CompareRequest, JSON, MARKDOWN};

use crate::args::CompareArgs;
use crate::output::{self, Format};

pub fn run(a: &CompareArgs) -> anyhow::Result<ExitCode> {
    let request = CompareRequest { run_dir: a.run_dir.clone(), model_runs: a.model_runs.clone() };
    let done = compare::compare(&request)?;
    let text = match a.format {
        // The same text as findings.json.
        Format::Json => serde_json::to_string_pretty(&done.summary)? + "\n",
        Format::Csv => {
            let (header, rows) = compare::table(&done.findings, &done.models);
            let mut t = output::csv_record(&header);
            for r in rows {
                t.push_str(&output::csv_record(&r));
            }
            t
        }
        Format::Table => {
            let (header, rows) = compare::table(&done.findings, &done.models);
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            let mut t = output::column_table(&header, &rows);
            t.push_str(&output::key_value_table(&[(
                "written".into(),
                format!("{}, {MARKDOWN}, {JSON}, plots/compare-*", done.report.display()),
            )]));
            t
        }
    };
    output::emit(&text, None)?;
    Ok(ExitCode::SUCCESS)
}
