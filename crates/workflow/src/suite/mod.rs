//! The validation suite (`uwllf validate --suite`): every reading of the model
//! ([`READINGS`](crate::check::READINGS)) against Monte Carlo over a directory of scenarios
//! and their ranges, the check of [`crate::check`] on many rigs at once.
//!
//! One scenario of the suite is one *configuration* ([`Configuration`]); each runs on its own
//! ([`SuiteDir::run`], or [`run_configuration`] in another process) and leaves its result as a
//! file in the output directory (`runs/NAME.json`, or `failed/NAME.json` for one that could not
//! be read or run), so a run can be resumed, or spread over machines that share the
//! directory. [`SuiteDir::assemble`] reads those files and writes the tables: `suite.csv` /
//! `suite.json` (one row per scenario, range, quantity and reading), `detection.csv`, the
//! error maps (`maps/*.svg|png`), `errors.csv` and `report.html`.

mod assembly;
mod report;
mod run;
mod tables;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use assembly::Suite;
pub use run::{
    ConfigurationRun, Failure, Outcome, Prepared, SuiteDir, prepare, record_failure, run_configuration,
    run_configuration_until,
};
pub use tables::{ReadingSummary, SUITE_COLUMNS, ScenarioSummary, SuiteRow, Summary, Tally, Worst};

use uwllf_report::num;

use crate::check::Precision;
use crate::error::{Error, Result};
use crate::geometry::GeometryOptions;
use crate::transport::TransportOptions;

/// Paths per range and run when none are given: about 3 % standard error on the default
/// scenario's background at 5.1 m (measured: 3.05 % with 5e5 paths, 2.25 % with 2e6; the
/// target luminance there is 15 % and 9.6 %, see BENCHMARKS.md).
pub const SUITE_SAMPLES: u64 = 500_000;
/// The ranges of a scenario the suite file gives none for [AL of the scenario's `c_ref`].
pub const DEFAULT_RANGES_AL: [f64; 9] = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0];
/// The suite file's name inside the suite directory.
pub const SUITE_FILE: &str = "suite.toml";
/// The command whose marker a suite's output directory carries (`uwllf validate`).
pub const COMMAND: &str = "validate";
/// The command its options are recorded under (`.uwllf-options.json`).
pub const OPTIONS_COMMAND: &str = "validate --suite";

/// The options of a suite run; every one but `only` shapes the results, and a run directory
/// is resumed only with the options that started it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteOptions {
    /// The suite directory: `suite.toml` and its scenario files, or scenario files alone.
    pub suite_dir: PathBuf,
    /// Paths per range and run (each range's run with the board, and the background's).
    pub samples: u64,
    /// Runs extended to a precision, from `samples` paths (`None`: `samples` each).
    #[serde(default)]
    pub precision: Option<Precision>,
    /// Ranges of every scenario [AL of its `c_ref`], in place of the suite file's.
    pub ranges_al: Option<Vec<f64>>,
    /// Only these configurations (by name); empty: all.
    #[serde(default)]
    pub only: Vec<String>,
    /// The Monte Carlo transport.
    #[serde(default)]
    pub transport: TransportOptions,
    /// The board and the pool (`pool` puts every scenario in the pool).
    #[serde(default)]
    pub geometry: GeometryOptions,
}

impl SuiteOptions {
    /// The options of a suite in `suite_dir` with the defaults of `uwllf validate --suite`.
    pub fn new(suite_dir: impl Into<PathBuf>) -> Self {
        SuiteOptions {
            suite_dir: suite_dir.into(),
            samples: SUITE_SAMPLES,
            precision: None,
            ranges_al: None,
            only: Vec::new(),
            transport: TransportOptions::default(),
            geometry: GeometryOptions::default(),
        }
    }

    /// Refuses options no configuration could run with (before anything is written).
    pub fn check(&self) -> Result<()> {
        crate::paths::check_paths("--samples", "per range and run", self.samples, crate::check::MAX_SAMPLES)?;
        if let Some(p) = self.precision {
            p.check()?;
        }
        self.transport.settings()?;
        self.transport.estimator()?;
        Ok(())
    }

    /// The Monte Carlo effort in words: `500000 paths a run`, or the precision runs are taken to.
    pub fn effort_text(&self) -> String {
        match self.precision {
            None => format!("{} paths a run", self.samples),
            Some(p) => format!(
                "each run from {} paths to a standard error of {} % (at most {} paths)",
                self.samples,
                num(100.0 * p.relative),
                p.max_samples
            ),
        }
    }

    /// The options that shape the results, as recorded in the run directory (flags as typed;
    /// the suite directory canonical, so a run started from one working directory resumes
    /// from another).
    pub fn record(&self) -> Vec<(&'static str, String)> {
        let dir = std::fs::canonicalize(&self.suite_dir).unwrap_or_else(|_| self.suite_dir.clone());
        let mut out = vec![
            ("--suite-dir", dir.display().to_string()),
            ("--samples", self.samples.to_string()),
            ("--ranges-al", format!("{:?}", self.ranges_al)),
        ];
        // Recorded only when given, so a run made without it resumes as it was.
        if let Some(p) = self.precision {
            out.push(("--target-error", p.relative.to_string()));
            out.push(("--max-samples", p.max_samples.to_string()));
        }
        out.extend(self.transport.options());
        out.extend(self.geometry.options());
        out
    }
}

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

/// One configuration of the suite: a scenario file with its options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Configuration {
    /// The name in the tables, in `--only` and in the run files (`runs/NAME.json`).
    pub name: String,
    /// The scenario file (the suite directory joined with the suite file's `file`).
    pub file: PathBuf,
    /// The camera in the paper's pool.
    pub pool: bool,
    /// The ranges [AL of the scenario's `c_ref`].
    pub ranges_al: Vec<f64>,
}

/// The configurations of `o`'s suite, in the suite's order, `only`, `ranges_al` and `pool`
/// applied. Without a `suite.toml`, every `*.toml` of the directory (sorted) with the
/// default ranges.
pub fn configurations(o: &SuiteOptions) -> Result<Vec<Configuration>> {
    let dir = &o.suite_dir;
    let suite = |m: String| Error::Suite(m);
    if !dir.is_dir() {
        return Err(suite(format!("--suite-dir {}: not a directory", dir.display())));
    }
    let listing = dir.join(SUITE_FILE);
    let mut out: Vec<Configuration> = if listing.is_file() {
        let text = std::fs::read_to_string(&listing)
            .map_err(|e| suite(format!("reading {}: {e}", listing.display())))?;
        let f: SuiteFile = toml::from_str(&text).map_err(|e| suite(format!("{}: {e}", listing.display())))?;
        let common = f.ranges_al.unwrap_or_else(|| DEFAULT_RANGES_AL.to_vec());
        f.scenario
            .into_iter()
            .map(|e| Configuration {
                name: e.name.unwrap_or_else(|| stem(&e.file)),
                file: dir.join(&e.file),
                pool: e.pool,
                ranges_al: e.ranges_al.unwrap_or_else(|| common.clone()),
            })
            .collect()
    } else {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| suite(format!("listing {}: {e}", dir.display())))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        files
            .into_iter()
            .map(|p| Configuration {
                name: stem(&p),
                file: p,
                pool: false,
                ranges_al: DEFAULT_RANGES_AL.to_vec(),
            })
            .collect()
    };
    let mut seen = std::collections::BTreeSet::new();
    for c in &out {
        if !seen.insert(c.name.clone()) {
            return Err(suite(format!("the suite names `{}` twice", c.name)));
        }
        // The name is a file name under runs/ and failed/.
        let odd = c.name.is_empty()
            || c.name.starts_with('.')
            || c.name.chars().any(|ch| ch == '/' || ch == '\\' || ch.is_control());
        if odd {
            return Err(suite(format!(
                "the suite names a scenario `{}`: a name must be a file name (not empty, no leading `.`, no `/`)",
                c.name
            )));
        }
    }
    if !o.only.is_empty() {
        for n in &o.only {
            if !out.iter().any(|c| &c.name == n) {
                return Err(Error::InvalidOption(format!(
                    "--only {n}: no such scenario in the suite (it has {})",
                    out.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
                )));
            }
        }
        out.retain(|c| o.only.contains(&c.name));
    }
    for c in &mut out {
        if let Some(al) = &o.ranges_al {
            c.ranges_al = al.clone();
        }
        // `--pool` puts every scenario in the pool.
        c.pool |= o.geometry.pool;
    }
    if out.is_empty() {
        return Err(suite(format!("the suite in {} has no scenarios", dir.display())));
    }
    Ok(out)
}

fn stem(p: &Path) -> String {
    p.file_stem().map_or_else(|| p.display().to_string(), |s| s.to_string_lossy().to_string())
}
