//! A run directory of `uwllf experiment curves` read back: its marker, curves.json (the points
//! and each configuration's DD, DOF and negative-contrast zone) and the options it recorded.
//! Anything that is not such a run is refused naming the file ([`Error::Input`], or
//! [`Error::Record`] for a curves.json that cannot be used).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, IoContext, Result};
use crate::experiment::curves::{COMMAND, ConfigRow, JSON, PointRow};
use crate::staging::{MARKER, marker_command};

/// A curves run as `experiment compare` needs it.
#[derive(Debug, Clone)]
pub(super) struct CurvesRun {
    /// The run directory.
    pub dir: PathBuf,
    /// `montecarlo` or `model`.
    pub engine: String,
    /// The scattering model of a model run (`multiple`, `duntley`), with its spread reading
    /// for `duntley`.
    pub scattering: String,
    /// The scenario's name.
    pub scenario: String,
    /// Whether the run finished its plan.
    pub complete: bool,
    /// The plan (distances sorted).
    pub distances_m: Vec<f64>,
    pub fractions: Vec<f64>,
    pub divergences_deg: Vec<f64>,
    /// The thresholds the run judged with.
    pub c_th: f64,
    pub e_th_lx: f64,
    pub points: Vec<PointRow>,
    pub configurations: Vec<ConfigRow>,
    /// Monte Carlo: paths traced, and points that stopped at `--max-paths` short of
    /// `--target-se`.
    pub paths_traced: Option<u64>,
    pub short_of_target: Option<u64>,
    pub wall_s: f64,
    /// Metres in one attenuation length (the scenario's `c_ref`).
    pub m_per_al: f64,
    /// The options the run recorded (`.uwllf-options.json`), as typed.
    pub options: Vec<(String, String)>,
}

/// curves.json as `experiment curves` writes it (the parts read here).
#[derive(Deserialize)]
struct File {
    command: String,
    engine: String,
    provenance: Provenance,
    distances_m: Vec<f64>,
    intensity_fractions: Vec<f64>,
    divergences_deg: Vec<f64>,
    thresholds: Thresholds,
    complete: bool,
    wall_s: f64,
    paths_traced: Option<u64>,
    points_short_of_target_se: Option<u64>,
    configurations: Vec<ConfigRow>,
    points: Vec<PointRow>,
}

#[derive(Deserialize)]
struct Provenance {
    scenario_name: String,
    scattering: String,
    spread: String,
}

#[derive(Deserialize)]
struct Thresholds {
    energy_lx: f64,
    contrast: f64,
}

impl CurvesRun {
    /// Reads the run in `dir`; an error names the file that is missing or wrong.
    pub fn read(dir: &Path) -> Result<Self> {
        if !dir.is_dir() {
            return Err(Error::Input(format!(
                "{}: no such run directory (a run of `uwllf {COMMAND}`)",
                dir.display()
            )));
        }
        let marker = dir.join(MARKER);
        match marker_command(dir) {
            Some(c) if c == COMMAND => {}
            Some(c) => {
                return Err(Error::Input(format!(
                    "{}: a run of `uwllf {c}`, not of `uwllf {COMMAND}`",
                    marker.display()
                )));
            }
            None => {
                return Err(Error::Input(format!(
                    "{}: missing or unreadable: {} is not a run directory of `uwllf {COMMAND}`",
                    marker.display(),
                    dir.display()
                )));
            }
        }
        let path = dir.join(JSON);
        let text = std::fs::read_to_string(&path)
            .io(|| format!("{}: cannot read the run's curves (has the run written any?)", path.display()))?;
        // Each refusal of the file's content names it.
        let bad = |message: String| Error::Record { path: path.clone(), message };
        let f: File = serde_json::from_str(&text)
            .map_err(|e| bad(format!("not the curves.json of `uwllf {COMMAND}`: {e}")))?;
        if f.command != COMMAND {
            return Err(bad(format!("written by `uwllf {}`, not `uwllf {COMMAND}`", f.command)));
        }
        if f.points.is_empty() {
            return Err(bad("holds no points (no divergence of the plan finished)".into()));
        }
        let m_per_al = f
            .points
            .iter()
            .find(|p| p.distance_al > 0.0 && p.distance_m > 0.0)
            .map(|p| p.distance_m / p.distance_al)
            .ok_or_else(|| bad("no point with a positive distance in AL".into()))?;
        if !(m_per_al.is_finite() && f.thresholds.contrast > 0.0 && f.thresholds.energy_lx >= 0.0) {
            return Err(bad(format!(
                "its thresholds or distances are not usable (C_th {}, E_th {} lx, {} m per AL)",
                f.thresholds.contrast, f.thresholds.energy_lx, m_per_al
            )));
        }
        let mut distances_m = f.distances_m;
        distances_m.sort_by(f64::total_cmp);
        distances_m.dedup();
        let scattering = if f.provenance.scattering == "duntley" {
            format!("duntley ({})", f.provenance.spread)
        } else {
            f.provenance.scattering
        };
        Ok(CurvesRun {
            dir: dir.to_path_buf(),
            engine: f.engine,
            scattering,
            scenario: f.provenance.scenario_name,
            complete: f.complete,
            distances_m,
            fractions: f.intensity_fractions,
            divergences_deg: f.divergences_deg,
            c_th: f.thresholds.contrast,
            e_th_lx: f.thresholds.energy_lx,
            points: f.points,
            configurations: f.configurations,
            paths_traced: f.paths_traced,
            short_of_target: f.points_short_of_target_se,
            wall_s: f.wall_s,
            m_per_al,
            options: recorded_options(dir),
        })
    }

    /// The curves.json of the run, for messages.
    pub fn file(&self) -> PathBuf {
        self.dir.join(JSON)
    }

    /// Refuses a model run that is not on this (transport) run's scenario and plan.
    pub fn check_beside(&self, model: &CurvesRun) -> Result<()> {
        let file = model.file();
        if model.engine != "model" {
            return Err(Error::Input(format!(
                "{}: --model-run needs a run of `uwllf {COMMAND} --engine model`, this one is --engine {}",
                file.display(),
                model.engine
            )));
        }
        if model.scenario != self.scenario {
            return Err(Error::Input(format!(
                "{}: the model run is of the scenario \"{}\", the transport run of \"{}\"",
                file.display(),
                model.scenario,
                self.scenario
            )));
        }
        let same = |a: &[f64], b: &[f64]| {
            let sorted = |v: &[f64]| {
                let mut v = v.to_vec();
                v.sort_by(f64::total_cmp);
                v.dedup();
                v
            };
            sorted(a) == sorted(b)
        };
        for (what, a, b) in [
            ("distances_m", &model.distances_m, &self.distances_m),
            ("intensity_fractions", &model.fractions, &self.fractions),
            ("divergences_deg", &model.divergences_deg, &self.divergences_deg),
        ] {
            if !same(a, b) {
                return Err(Error::Input(format!(
                    "{}: the model run's plan has {what} {a:?}, the transport run's {b:?}: run the model on the \
                     transport run's plan",
                    file.display()
                )));
            }
        }
        Ok(())
    }

    /// The configuration (`fraction`, `divergence_deg`), where the run has it.
    pub fn configuration(&self, fraction: f64, divergence_deg: f64) -> Option<&ConfigRow> {
        self.configurations
            .iter()
            .find(|c| c.intensity_fraction == fraction && c.divergence_deg == divergence_deg)
    }

    /// The points of (`fraction`, `divergence_deg`), by distance.
    pub fn curve(&self, fraction: f64, divergence_deg: f64) -> Vec<&PointRow> {
        let mut v: Vec<&PointRow> = self
            .points
            .iter()
            .filter(|p| p.intensity_fraction == fraction && p.divergence_deg == divergence_deg)
            .collect();
        v.sort_by(|a, b| a.distance_m.total_cmp(&b.distance_m));
        v
    }

    /// A distance in AL.
    pub fn al(&self, m: f64) -> f64 {
        m / self.m_per_al
    }
}

/// The options recorded in `dir`, as `(flag, value)`; none where the file is missing.
fn recorded_options(dir: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(dir.join(crate::resume::OPTIONS_FILE)).unwrap_or_default();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
    v.get("options")
        .and_then(|o| o.as_object())
        .map(|o| o.iter().map(|(k, v)| (k.clone(), v.as_str().unwrap_or_default().to_string())).collect())
        .unwrap_or_default()
}
