//! The suite's outputs from the files its configurations left: `suite.json`, `suite.csv`,
//! `detection.csv`, `errors.csv`, `maps/` and `report.html`, each written atomically.

use std::path::PathBuf;

use serde_json::json;

use super::report::{maps, report};
use super::tables::{detection_csv, errors_csv, suite_csv, suite_rows};
use super::{Configuration, ConfigurationRun, Failure, SuiteDir, SuiteOptions, SuiteRow, Summary};
use crate::check::{AGREEMENT, QUANTITIES, READINGS};
use crate::error::{IoContext, Result, write_atomic};

/// The assembled suite: what its tables hold.
#[derive(Debug, Clone)]
pub struct Suite {
    /// The configurations that ran, in the suite's order.
    pub runs: Vec<ConfigurationRun>,
    /// Those that failed (or never ran), in the suite's order.
    pub failures: Vec<Failure>,
    /// The rows of `suite.csv`.
    pub rows: Vec<SuiteRow>,
    /// The counts per reading and scenario.
    pub summary: Summary,
    /// Seconds of checking, summed over the configurations that ran (whichever run or
    /// machine ran each).
    pub wall_s: f64,
    /// The directory written.
    pub written: PathBuf,
}

impl SuiteDir {
    /// Reads the run file or failure of each of `all` and writes the suite's tables, maps and
    /// report. A configuration with neither is a failure, `not run`.
    pub fn assemble(&self, all: &[Configuration], o: &SuiteOptions) -> Result<Suite> {
        let mut runs = Vec::new();
        let mut failures = Vec::new();
        for c in all {
            if let Some(mut run) = self.done(c) {
                // The paths of this run's suite directory, as the tables name them.
                run.configuration = c.clone();
                runs.push(run);
            } else {
                failures.push(self.failure(c).unwrap_or_else(|| Failure {
                    scenario: c.name.clone(),
                    file: c.file.display().to_string(),
                    error: "not run".into(),
                }));
            }
        }
        let wall: f64 = runs.iter().map(|r| r.wall_s).sum();
        let rows = suite_rows(&runs);
        let summary = Summary::of(&runs, &rows);
        let t = &o.transport;
        let summary_json = json!({
            "uwllf_version": env!("CARGO_PKG_VERSION"),
            "suite_dir": o.suite_dir.display().to_string(),
            "samples_per_run": o.samples,
            "target_error": o.precision.map(|p| p.relative),
            "max_samples_per_run": o.precision.map(|p| p.max_samples),
            "max_scatter": t.max_scatter,
            "seed": t.seed,
            "estimator": t.estimator.name(),
            "agreement": AGREEMENT,
            "wall_s": wall,
            "readings": READINGS.iter().map(|r| json!({ "name": r.name, "description": r.description })).collect::<Vec<_>>(),
            "quantities": QUANTITIES.iter().map(|q| json!({ "name": q.name, "key": q.key })).collect::<Vec<_>>(),
            "scenarios": runs.iter().map(|d| json!({
                "name": d.configuration.name,
                "file": d.configuration.file.display().to_string(),
                "scenario_name": d.scenario_name,
                "pool": d.configuration.pool,
                "ranges_al": d.configuration.ranges_al,
                "ranges_m": d.rows.iter().map(|r| r.range_m).collect::<Vec<_>>(),
                "detection_distance": d.detection,
                "wall_s": d.wall_s,
            })).collect::<Vec<_>>(),
            "errors": failures,
            "summary": summary,
            "rows": rows,
        });
        let dir = self.path();
        let write = |name: &str, bytes: &[u8]| write_atomic(&dir.join(name), bytes);
        let text = serde_json::to_string_pretty(&summary_json).expect("JSON of plain values") + "\n";
        write("suite.json", text.as_bytes())?;
        write("suite.csv", suite_csv(&rows)?.as_bytes())?;
        write("detection.csv", detection_csv(&runs)?.as_bytes())?;
        write("errors.csv", errors_csv(&failures)?.as_bytes())?;
        let maps = if runs.is_empty() { Vec::new() } else { maps(&runs)? };
        let maps_dir = dir.join("maps");
        if maps.is_empty() {
            // No run, no map: none from an earlier assembly stays.
            if maps_dir.exists() {
                std::fs::remove_dir_all(&maps_dir).io(|| format!("removing {}", maps_dir.display()))?;
            }
        } else {
            std::fs::create_dir_all(&maps_dir).io(|| format!("creating {}", maps_dir.display()))?;
        }
        for m in &maps {
            write(&format!("maps/{}.svg", m.name), m.svg.as_bytes())?;
            write(&format!("maps/{}.png", m.name), &m.png)?;
        }
        let html = report(&runs, &failures, &summary, &maps, &o.effort_text(), wall);
        write("report.html", html.as_bytes())?;
        Ok(Suite { runs, failures, rows, summary, wall_s: wall, written: dir.to_path_buf() })
    }
}
