//! The suite's tables from the run files of its configurations: the rows of `suite.csv` /
//! `suite.json` (one per scenario, range, quantity and reading, [`SuiteRow`]), `detection.csv`,
//! `errors.csv`, and the counts per reading and scenario ([`Summary`]).

use serde::Serialize;

use super::{ConfigurationRun, Failure};
use crate::check::{AGREEMENT, QUANTITIES, READINGS, Verdict, cell, point};
use crate::error::{Error, Result};
use crate::table::safe_csv;

fn csv_error(e: impl std::fmt::Display) -> Error {
    Error::Io { what: "formatting CSV".into(), error: std::io::Error::other(e.to_string()) }
}

/// One row of suite.csv / suite.json.
#[derive(Debug, Clone, Serialize)]
pub struct SuiteRow {
    /// The configuration's name.
    pub scenario: String,
    /// The camera in the pool.
    pub pool: bool,
    /// The range [m].
    pub range_m: f64,
    /// The range [AL of the scenario's `c_ref`].
    pub range_al: f64,
    /// The quantity's key (`e_rsum_lx`, …, `contrast`).
    pub quantity: &'static str,
    /// The reading of the model.
    pub reading: &'static str,
    /// The model's value.
    pub model: Option<f64>,
    /// Monte Carlo's value.
    pub mc: Option<f64>,
    /// Its standard error.
    pub mc_stderr: Option<f64>,
    /// `(model − MC) / |MC|`.
    pub relative_error: Option<f64>,
    /// Holds, fails or undecided.
    pub verdict: Verdict,
    /// The largest single path's share of a run.
    pub mc_largest_path_share: f64,
    /// Paths of the Monte Carlo run the value comes from (the background's for the background,
    /// else the run with the board; 0 in a run recorded before they were kept).
    pub mc_paths: u64,
}

pub(crate) fn suite_rows(done: &[ConfigurationRun]) -> Vec<SuiteRow> {
    let mut out = Vec::new();
    for d in done {
        for row in &d.rows {
            for q in &QUANTITIES {
                for (k, reading) in READINGS.iter().enumerate() {
                    let p = point(row, q, k);
                    out.push(SuiteRow {
                        scenario: d.configuration.name.clone(),
                        pool: d.configuration.pool,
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
                        mc_paths: if q.key == "background_luminance_cd_m2" {
                            row.monte_carlo.background_paths
                        } else {
                            row.monte_carlo.paths
                        },
                    });
                }
            }
        }
    }
    out
}

/// The columns of suite.csv.
pub const SUITE_COLUMNS: [&str; 13] = [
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
    "mc_paths",
];

pub(crate) fn suite_csv(rows: &[SuiteRow]) -> Result<String> {
    let mut w = csv::Writer::from_writer(vec![]);
    w.write_record(SUITE_COLUMNS).map_err(csv_error)?;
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
            r.mc_paths.to_string(),
        ])
        .map_err(csv_error)?;
    }
    safe_csv(&String::from_utf8(w.into_inner().map_err(csv_error)?).expect("CSV of UTF-8 fields is UTF-8"))
}

pub(crate) fn detection_csv(done: &[ConfigurationRun]) -> Result<String> {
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
    w.write_record(&header).map_err(csv_error)?;
    let o = |x: Option<f64>| x.map_or(String::new(), cell);
    for d in done {
        let dd = &d.detection;
        // "At least the last range": the sampled value is only a bound, so no number.
        let mc = |x: Option<f64>| if dd.beyond_last_range { String::new() } else { o(x) };
        let mut rec = vec![
            d.configuration.name.clone(),
            d.configuration.pool.to_string(),
            cell(dd.last_range_m),
            dd.beyond_last_range.to_string(),
            mc(dd.monte_carlo_m),
            mc(dd.monte_carlo_low_m),
            mc(dd.monte_carlo_high_m),
            mc(d.monte_carlo_dd_al),
        ];
        rec.extend(dd.models_m.iter().map(|x| o(*x)));
        w.write_record(&rec).map_err(csv_error)?;
    }
    safe_csv(&String::from_utf8(w.into_inner().map_err(csv_error)?).expect("CSV of UTF-8 fields is UTF-8"))
}

pub(crate) fn errors_csv(failures: &[Failure]) -> Result<String> {
    let mut w = csv::Writer::from_writer(vec![]);
    w.write_record(["scenario", "file", "error"]).map_err(csv_error)?;
    for f in failures {
        w.write_record([&f.scenario, &f.file, &f.error]).map_err(csv_error)?;
    }
    safe_csv(&String::from_utf8(w.into_inner().map_err(csv_error)?).expect("CSV of UTF-8 fields is UTF-8"))
}

/// Counts and worst errors of a set of points.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Tally {
    /// Points with both a model and a Monte Carlo value.
    pub points: usize,
    /// Of them, `|relative error| ≤ AGREEMENT`.
    pub within: usize,
    /// Of them, where the reading holds.
    pub holds: usize,
    /// Where it fails.
    pub fails: usize,
    /// Where Monte Carlo cannot tell.
    pub undecided: usize,
    /// The largest `|relative error|` per quantity (by key), with where it is.
    pub worst: Vec<Worst>,
}

/// The largest relative error of one quantity, and where it is.
#[derive(Debug, Clone, Serialize)]
pub struct Worst {
    /// The quantity's key (`e_rsum_lx`, …, `contrast`).
    pub quantity: &'static str,
    /// `(model − MC) / |MC|`.
    pub relative_error: Option<f64>,
    /// The configuration's name.
    pub scenario: String,
    /// The range [AL of the scenario's `c_ref`].
    pub range_al: f64,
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

/// The counts of one reading over the whole suite.
#[derive(Debug, Clone, Serialize)]
pub struct ReadingSummary {
    /// The reading of the model.
    pub reading: &'static str,
    /// The counts.
    #[serde(flatten)]
    pub tally: Tally,
    /// `within / points`.
    pub share_within: Option<f64>,
}

impl ReadingSummary {
    /// The counts in words, as the summary prints them.
    pub fn text(&self) -> String {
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

/// The counts of one reading on one scenario.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioSummary {
    /// The reading of the model.
    pub reading: &'static str,
    /// The configuration's name.
    pub scenario: String,
    /// The counts.
    #[serde(flatten)]
    pub tally: Tally,
    /// `within / points`.
    pub share_within: Option<f64>,
}

/// The counts per reading and per reading and scenario.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// One a reading.
    pub per_reading: Vec<ReadingSummary>,
    /// One a reading and scenario.
    pub per_scenario: Vec<ScenarioSummary>,
}

impl Summary {
    pub(crate) fn of(done: &[ConfigurationRun], rows: &[SuiteRow]) -> Self {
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
                let tally = Tally::of(
                    rows.iter().filter(|x| x.reading == r.name && x.scenario == d.configuration.name),
                );
                per_scenario.push(ScenarioSummary {
                    reading: r.name,
                    scenario: d.configuration.name.clone(),
                    share_within: tally.share(),
                    tally,
                });
            }
        }
        Summary { per_reading, per_scenario }
    }
}
