//! The experiment's plan (docs/model.md §9, the paper's Table 3): its three variables, named
//! `paper` or read from a plan file (TOML with `distances_m`, `intensity_fractions`,
//! `divergences_deg` lists), checked before anything runs.

use serde::Deserialize;
use uwllf_render::experiment::Plan;

use crate::error::{Error, Result};

/// A plan file: the three variables as lists.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanFile {
    distances_m: Vec<f64>,
    intensity_fractions: Vec<f64>,
    divergences_deg: Vec<f64>,
}

/// The most a plan file may hold [bytes]: a plan is a few lists, and 1 MiB is far more than
/// any needs (the paper's is 300 bytes).
const MAX_PLAN_BYTES: u64 = 1 << 20;

/// The plan `spec` names: `paper` (Table 3) or a plan file, checked
/// ([`Plan::validated`]).
pub fn plan(spec: &str) -> Result<Plan> {
    let plan = if spec == "paper" {
        Plan::paper()
    } else {
        let path = std::path::Path::new(spec);
        // Anything that exists is read as a plan file (and refused there if it is not a regular
        // file); a name that is neither is an unknown plan.
        if !path.exists() {
            return Err(Error::InvalidOption(format!(
                "unknown plan `{spec}`: neither `paper` (Table 3) nor a plan file (TOML with distances_m, \
                 intensity_fractions, divergences_deg)"
            )));
        }
        let bytes = uwllf_imageio::read_regular_file(path, MAX_PLAN_BYTES)
            .map_err(|e| Error::Input(format!("reading the plan: {e}")))?;
        let text =
            String::from_utf8(bytes).map_err(|e| Error::Input(format!("reading the plan {spec}: {e}")))?;
        let f: PlanFile =
            toml::from_str(&text).map_err(|e| Error::Input(format!("reading the plan {spec}: {e}")))?;
        Plan {
            distances_m: f.distances_m,
            intensity_fractions: f.intensity_fractions,
            divergences_deg: f.divergences_deg,
        }
    };
    plan.validated().map_err(|e| Error::Input(format!("the plan {spec}: {}", crate::error::chain(&e))))
}

/// The plan as a run's option record shows it (`--plan`): a resume with another plan would
/// mix two experiments.
pub fn plan_record(plan: &Plan) -> String {
    format!(
        "distances_m {:?}, intensity_fractions {:?}, divergences_deg {:?}",
        plan.distances_m, plan.intensity_fractions, plan.divergences_deg
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_files_and_unknown_plans() {
        assert_eq!(plan("paper").unwrap(), Plan::paper());
        let e = plan("table9").unwrap_err().to_string();
        assert!(e.starts_with("unknown plan `table9`"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("plan.toml");
        std::fs::write(&p, "distances_m = [1.0]\nintensity_fractions = [1.0]\ndivergences_deg = [7.6]\n")
            .unwrap();
        let read = plan(p.to_str().unwrap()).unwrap();
        assert_eq!(plan_record(&read), "distances_m [1.0], intensity_fractions [1.0], divergences_deg [7.6]");
        std::fs::write(&p, "distances_m = [-1.0]\nintensity_fractions = [1.0]\ndivergences_deg = [7.6]\n")
            .unwrap();
        let e = plan(p.to_str().unwrap()).unwrap_err().to_string();
        assert!(e.starts_with(&format!("the plan {}: ", p.display())) && e.contains("distance_m"), "{e}");
        std::fs::write(&p, "distances = [1.0]\n").unwrap();
        assert!(plan(p.to_str().unwrap()).unwrap_err().to_string().contains("reading the plan"));
    }
}
