//! Running one configuration of the suite and keeping its result: the output directory
//! ([`SuiteDir`]: the marker, the recorded options, the lock), the run file of each
//! configuration (`runs/NAME.json`, [`ConfigurationRun`]) or its failure (`failed/NAME.json`),
//! each written atomically, so that a killed run leaves only whole files and a rerun with the
//! same options skips what is done.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use uwllf_model::ModelOptions;
use uwllf_optics::Scene;

use super::{COMMAND, Configuration, OPTIONS_COMMAND, SuiteOptions};
use crate::check::{Check, Checked, Detection, Row};
use crate::error::{Error, IoContext, Result, write_atomic};
use crate::geometry::GeometryOptions;
use crate::lock::RunLock;
use crate::resume::{self, Resume};
use crate::staging::{self, MARKER};

/// The folder of the run files of configurations that ran.
const RUNS: &str = "runs";
/// The folder of the records of configurations that failed.
const FAILED: &str = "failed";

/// A configuration ready to run: its scenario read and resolved, its ranges in metres, its
/// surfaces checked.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The configuration.
    pub configuration: Configuration,
    /// The scenario's own name (its `name` key).
    pub scenario_name: String,
    /// The scenario's warnings (for the front to show).
    pub warnings: Vec<String>,
    /// The resolved scenario's [`uwllf_scenario::fingerprint`].
    fingerprint: String,
    scene: Scene,
    options: ModelOptions,
    ranges_m: Vec<f64>,
    geometry: GeometryOptions,
}

/// Reads `c`'s scenario and checks its ranges and surfaces under `o`.
pub fn prepare(c: &Configuration, o: &SuiteOptions) -> Result<Prepared> {
    let loaded = uwllf_scenario::load(Some(&c.file))?;
    let scene = loaded.resolved.scene.clone();
    if c.ranges_al.is_empty() {
        return Err(Error::InvalidOption("ranges_al: no ranges".into()));
    }
    for &r in &c.ranges_al {
        if !(r.is_finite() && r > 0.0) {
            return Err(Error::InvalidOption(format!(
                "ranges_al: every range must be positive and finite, got {r} AL"
            )));
        }
    }
    let ranges_m: Vec<f64> = c.ranges_al.iter().map(|&al| scene.water.range_m(al)).collect();
    let mut geometry = o.geometry.clone();
    geometry.pool |= c.pool;
    geometry.surfaces(&scene)?;
    Ok(Prepared {
        configuration: c.clone(),
        scenario_name: loaded.resolved.name.clone(),
        warnings: loaded.warnings(),
        fingerprint: loaded.fingerprint(),
        scene,
        options: loaded.resolved.options,
        ranges_m,
        geometry,
    })
}

impl Prepared {
    fn check<'a>(&'a self, o: &'a SuiteOptions) -> Check<'a> {
        Check {
            scene: &self.scene,
            options: self.options,
            ranges_m: &self.ranges_m,
            samples: o.samples,
            range_samples: None,
            precise_ranges: None,
            precision: o.precision,
            transport: &o.transport,
            geometry: &self.geometry,
        }
    }

    /// Paths the run traces (what its progress counts to).
    pub fn paths(&self, o: &SuiteOptions) -> u64 {
        self.check(o).paths()
    }

    /// Runs the check; `progress(done, note)` counts the paths traced so far. Writes nothing.
    pub fn run(&self, o: &SuiteOptions, progress: &(dyn Fn(u64, &str) + Sync)) -> Result<ConfigurationRun> {
        self.run_until(o, progress, &|| false)
    }

    /// [`Prepared::run`] that ends with [`Error::Cancelled`] after the round of paths in which
    /// `cancelled()` turns true (the Python module's Ctrl-C).
    pub fn run_until(
        &self,
        o: &SuiteOptions,
        progress: &(dyn Fn(u64, &str) + Sync),
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<ConfigurationRun> {
        let start = Instant::now();
        let Checked { rows, models, detection } = self.check(o).run_until(progress, cancelled)?;
        let water = &models[0].scene().water;
        Ok(ConfigurationRun {
            uwllf_version: env!("CARGO_PKG_VERSION").into(),
            configuration: canonical(&self.configuration),
            scenario_name: self.scenario_name.clone(),
            scenario_fingerprint: self.fingerprint.clone(),
            monte_carlo_dd_al: detection.monte_carlo_m.map(|m| water.range_al(m)),
            last_range_al: water.range_al(detection.last_range_m),
            detection,
            rows,
            wall_s: start.elapsed().as_secs_f64(),
        })
    }
}

/// What one configuration found: the run file `runs/NAME.json`, everything the suite's tables
/// and report take from it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ConfigurationRun {
    /// The uwllf that ran it.
    pub uwllf_version: String,
    /// The configuration, as it was run.
    pub configuration: Configuration,
    /// The scenario's own name.
    pub scenario_name: String,
    /// The [`uwllf_scenario::fingerprint`] of the scenario as resolved when it ran: a scenario
    /// file edited since runs again.
    pub scenario_fingerprint: String,
    /// Monte Carlo's detection distance [AL of the scenario's `c_ref`].
    pub monte_carlo_dd_al: Option<f64>,
    /// The last range [AL of the scenario's `c_ref`].
    pub last_range_al: f64,
    /// The detection distances.
    pub detection: Detection,
    /// One row a range.
    pub rows: Vec<Row>,
    /// Seconds the check took.
    pub wall_s: f64,
}

/// A configuration that could not be read or run: a row of `errors.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The configuration's name.
    pub scenario: String,
    /// Its scenario file.
    pub file: String,
    /// Why it failed.
    pub error: String,
}

/// `failed/NAME.json`.
#[derive(Debug, Serialize, Deserialize)]
struct FailureRecord {
    uwllf_version: String,
    configuration: Configuration,
    error: String,
}

/// How one configuration ended.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// It ran; its run file is written.
    Done(Box<ConfigurationRun>),
    /// It could not be read or run; its failure is recorded.
    Failed(Failure),
}

/// A suite's output directory, claimed for this run: its marker written and the options
/// recorded, the lock held until it is dropped.
#[derive(Debug)]
pub struct SuiteDir {
    dir: PathBuf,
    resume: Resume,
    _lock: RunLock,
}

impl SuiteDir {
    /// Claims `dir` ([`staging::claim_in_place`]: nothing, an empty directory or a run of
    /// `uwllf validate` there, anything with `force`) and records `o`'s options. A directory
    /// that holds a run with other options is refused unless `force`; without recorded options
    /// (a new directory, an older uwllf's) or with `force`, what it held is removed.
    pub fn open(dir: &Path, o: &SuiteOptions, force: bool) -> Result<Self> {
        let lock = staging::claim_in_place(dir, COMMAND, force)?;
        let resume = resume::check_and_record(dir, OPTIONS_COMMAND, &o.record(), force)?;
        if resume == Resume::StartOver {
            clear(dir)?;
        }
        Ok(SuiteDir { dir: dir.to_path_buf(), resume, _lock: lock })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Whether this run resumes one with the same options.
    pub fn resumed(&self) -> bool {
        self.resume == Resume::Same
    }

    /// The configurations of `all` that have no run file of their own yet (a failed one runs
    /// again).
    pub fn pending(&self, all: &[Configuration]) -> Vec<Configuration> {
        all.iter().filter(|c| read_run(&self.dir, c).is_none()).cloned().collect()
    }

    /// Runs `p` and writes its run file, or records why it failed.
    pub fn run(
        &self,
        p: &Prepared,
        o: &SuiteOptions,
        progress: &(dyn Fn(u64, &str) + Sync),
    ) -> Result<Outcome> {
        match p.run(o, progress) {
            Ok(run) => {
                write_run(&self.dir, &run)?;
                Ok(Outcome::Done(Box::new(run)))
            }
            Err(e) => Ok(Outcome::Failed(self.record_failure(&p.configuration, &e.to_string())?)),
        }
    }

    /// Records that `c` failed with `error` (`failed/NAME.json`); it stays pending.
    pub fn record_failure(&self, c: &Configuration, error: &str) -> Result<Failure> {
        write_failure(&self.dir, c, error)
    }

    /// The run file of `c` in this directory, if it has one of its own.
    pub fn done(&self, c: &Configuration) -> Option<ConfigurationRun> {
        read_run(&self.dir, c)
    }

    /// The recorded failure of `c`, if any.
    pub(crate) fn failure(&self, c: &Configuration) -> Option<Failure> {
        let text = std::fs::read_to_string(failure_path(&self.dir, c)).ok()?;
        let r: FailureRecord = serde_json::from_str(&text).ok()?;
        same_configuration(&r.configuration, c).then(|| Failure {
            scenario: c.name.clone(),
            file: c.file.display().to_string(),
            error: r.error,
        })
    }
}

/// Runs configuration `c` into `dir`, a suite directory that another process claimed with the
/// same options ([`SuiteDir::open`]); for the workers of a distributed run, which share the
/// directory and take no lock. Refuses a directory that does not record `o`'s options. A
/// configuration that cannot be read or run is recorded as failed, not an error.
pub fn run_configuration(
    dir: &Path,
    c: &Configuration,
    o: &SuiteOptions,
    progress: &(dyn Fn(u64, &str) + Sync),
) -> Result<Outcome> {
    run_configuration_until(dir, c, o, progress, &|| false)
}

/// [`run_configuration`] that ends with [`Error::Cancelled`] after the round of paths in which
/// `cancelled()` turns true; a cancelled configuration writes nothing and stays pending (it is
/// not a failure of the configuration).
pub fn run_configuration_until(
    dir: &Path,
    c: &Configuration,
    o: &SuiteOptions,
    progress: &(dyn Fn(u64, &str) + Sync),
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<Outcome> {
    check_claimed(dir, o)?;
    let run = prepare(c, o).and_then(|p| p.run_until(o, progress, cancelled));
    match run {
        Ok(run) => {
            write_run(dir, &run)?;
            Ok(Outcome::Done(Box::new(run)))
        }
        Err(Error::Cancelled) => Err(Error::Cancelled),
        Err(e) => Ok(Outcome::Failed(write_failure(dir, c, &e.to_string())?)),
    }
}

/// [`SuiteDir::record_failure`] in a directory another process claimed with `o`'s options
/// (a distributed task that failed for good).
pub fn record_failure(dir: &Path, c: &Configuration, o: &SuiteOptions, error: &str) -> Result<Failure> {
    check_claimed(dir, o)?;
    write_failure(dir, c, error)
}

/// Refuses `dir` unless it carries the suite's marker and records `o`'s options.
fn check_claimed(dir: &Path, o: &SuiteOptions) -> Result<()> {
    if staging::marker_command(dir).as_deref() != Some(COMMAND) {
        return Err(Error::OutputDir(format!(
            "{} is not a suite run directory (no {MARKER} of `uwllf {COMMAND}`): open it first",
            dir.display()
        )));
    }
    resume::check_recorded(dir, OPTIONS_COMMAND, &o.record())
}

/// Removes what a run directory held, but its marker and options (a run starting over).
fn clear(dir: &Path) -> Result<()> {
    for entry in std::fs::read_dir(dir).io(|| format!("reading {}", dir.display()))?.flatten() {
        let name = entry.file_name();
        if name == MARKER || name == resume::OPTIONS_FILE {
            continue;
        }
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) }
            .io(|| format!("removing {}", path.display()))?;
    }
    Ok(())
}

fn run_path(dir: &Path, c: &Configuration) -> PathBuf {
    dir.join(RUNS).join(format!("{}.json", c.name))
}

fn failure_path(dir: &Path, c: &Configuration) -> PathBuf {
    dir.join(FAILED).join(format!("{}.json", c.name))
}

/// Writes `run`'s file and removes an earlier failure of the same configuration.
fn write_run(dir: &Path, run: &ConfigurationRun) -> Result<()> {
    let path = run_path(dir, &run.configuration);
    let runs = dir.join(RUNS);
    std::fs::create_dir_all(&runs).io(|| format!("creating {}", runs.display()))?;
    let text = serde_json::to_string_pretty(run)
        .map_err(|e| Error::Record { path: path.clone(), message: e.to_string() })?
        + "\n";
    write_atomic(&path, text.as_bytes())?;
    let failed = failure_path(dir, &run.configuration);
    match std::fs::remove_file(&failed) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(e).io(|| format!("removing {}", failed.display()))
        }
        _ => Ok(()),
    }
}

fn write_failure(dir: &Path, c: &Configuration, error: &str) -> Result<Failure> {
    let path = failure_path(dir, c);
    let failed = dir.join(FAILED);
    std::fs::create_dir_all(&failed).io(|| format!("creating {}", failed.display()))?;
    let record = FailureRecord {
        uwllf_version: env!("CARGO_PKG_VERSION").into(),
        configuration: canonical(c),
        error: error.into(),
    };
    let text = serde_json::to_string_pretty(&record)
        .map_err(|e| Error::Record { path: path.clone(), message: e.to_string() })?
        + "\n";
    write_atomic(&path, text.as_bytes())?;
    Ok(Failure { scenario: c.name.clone(), file: c.file.display().to_string(), error: error.into() })
}

/// The run file of `c` in `dir`, if there is a readable one for this very configuration
/// (same name, file, pool and ranges; the file compared canonically) of the scenario as it
/// reads now (same fingerprint; a scenario that no longer reads is not done).
fn read_run(dir: &Path, c: &Configuration) -> Option<ConfigurationRun> {
    let text = std::fs::read_to_string(run_path(dir, c)).ok()?;
    let run: ConfigurationRun = serde_json::from_str(&text).ok()?;
    if !same_configuration(&run.configuration, c) {
        return None;
    }
    let now = uwllf_scenario::load(Some(&c.file)).ok()?.fingerprint();
    (run.scenario_fingerprint == now).then_some(run)
}

fn same_configuration(a: &Configuration, b: &Configuration) -> bool {
    let (a, b) = (canonical(a), canonical(b));
    a.name == b.name
        && a.pool == b.pool
        && a.ranges_al.len() == b.ranges_al.len()
        && a.ranges_al.iter().zip(&b.ranges_al).all(|(x, y)| x.to_bits() == y.to_bits())
        && a.file == b.file
}

/// `c` with its scenario file's canonical path, as the files record it: a run begun from one
/// working directory (`uwllf validate --suite-dir scenarios/validation`) is recognised from
/// another (a Dask driver's absolute paths).
fn canonical(c: &Configuration) -> Configuration {
    let file = std::fs::canonicalize(&c.file).unwrap_or_else(|_| c.file.clone());
    Configuration { file, ..c.clone() }
}
