//! `uwllf experiment compare` end to end: a small transport curves run and the two model runs
//! on the same plan, set beside the paper's stated results; the files it writes and what it
//! refuses.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;
use tempfile::TempDir;

// The shared bad-input check wants an empty directory; these runs need run directories to refuse.
#[allow(dead_code)]
mod common;
use common::{ok_json, uwllf};

fn paper_pool() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-pool.toml")
}

/// A plan with the paper's 1 % and 100 %, its 7.6° and 11.4° and one wider stop, over
/// distances from inside the negative zone to past the DD.
fn plan(dir: &Path, distances: &str) -> PathBuf {
    let plan = dir.join(format!("plan-{}.toml", distances.len()));
    fs::write(
        &plan,
        format!(
            "distances_m = [{distances}]\nintensity_fractions = [0.01, 1.0]\ndivergences_deg = [7.6, 11.4, 22.6]\n"
        ),
    )
    .unwrap();
    plan
}

const DISTANCES: &str = "0.3, 0.6, 1.5, 3.0, 5.0, 6.0";

fn curves(dir: &Path, out: &str, plan: &Path, engine: &[&str]) -> Value {
    let scenario = paper_pool();
    let mut args = vec![
        "experiment",
        "curves",
        scenario.to_str().unwrap(),
        "--plan",
        plan.to_str().unwrap(),
        "-o",
        out,
        "--format",
        "json",
        "-q",
    ];
    args.extend_from_slice(engine);
    ok_json(&uwllf(dir, &args, None))
}

#[test]
fn a_transport_run_is_set_beside_the_paper_and_the_models() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let p = plan(d, DISTANCES);
    curves(d, "mc", &p, &["--engine", "montecarlo", "--samples", "3000", "--seed", "2"]);
    curves(d, "multiple", &p, &["--engine", "model", "--scattering", "multiple"]);
    curves(d, "duntley", &p, &["--engine", "model", "--scattering", "duntley"]);
    let args = [
        "experiment",
        "compare",
        "mc",
        "--model-run",
        "multiple",
        "--model-run",
        "duntley",
        "--format",
        "json",
    ];
    let out = ok_json(&uwllf(d, &args, None));
    let ids: Vec<&str> =
        out["findings"].as_array().unwrap().iter().map(|f| f["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "dd_full_intensity",
            "dd_lowest_intensity",
            "dd_spread_over_divergence",
            "negative_contrast_zone",
            "full_dof",
            "near_contrast_vs_intensity"
        ]
    );
    for f in out["findings"].as_array().unwrap() {
        let verdict = f["transport_vs_paper"].as_str().unwrap();
        assert!(["agrees", "consistent", "disagrees", "undetermined"].contains(&verdict), "{f}");
        let models = f["models"].as_array().unwrap();
        assert_eq!(models.len(), 2, "{f}");
        assert_eq!(models[0]["scattering"], "multiple");
        assert!(models[1]["scattering"].as_str().unwrap().starts_with("duntley"), "{f}");
    }
    // The DD at 100 % and 7.6° is the transport run's own configuration's DD, in AL.
    let runs: Value = serde_json::from_str(&fs::read_to_string(d.join("mc/curves.json")).unwrap()).unwrap();
    let config = runs["configurations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["intensity_fraction"] == 1.0 && c["divergence_deg"] == 7.6)
        .unwrap();
    let dd = &out["findings"][0]["transport"];
    assert_eq!(dd["value"].as_f64(), config["detection_distance_al"].as_f64(), "{dd} vs {config}");
    assert_eq!(out["plan"]["is_paper_table_3"], false);

    for file in ["report.html", "findings.md", "findings.json"] {
        assert!(d.join("mc").join(file).is_file(), "{file}");
    }
    let svgs = fs::read_dir(d.join("mc/plots"))
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("compare-"))
        .count();
    assert!(svgs >= 6, "the figures, SVG and PNG: {svgs}");
    let md = fs::read_to_string(d.join("mc/findings.md")).unwrap();
    assert!(md.contains("A reduced plan"), "the caveat of a reduced plan: {md}");
    let html = fs::read_to_string(d.join("mc/report.html")).unwrap();
    assert!(html.contains("7.9") && html.contains("6.8"), "the paper's values are in the report");
}

#[test]
fn runs_that_cannot_be_compared_are_refused_naming_the_file() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let p = plan(d, DISTANCES);
    let other = plan(d, "0.3, 0.6");
    curves(d, "mc", &p, &["--engine", "montecarlo", "--samples", "500"]);
    curves(d, "model", &p, &["--engine", "model"]);
    curves(d, "model-b", &p, &["--engine", "model"]);
    curves(d, "short", &other, &["--engine", "model"]);
    fs::create_dir(d.join("empty")).unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["experiment", "compare", "model"], "must be a transport run"),
        (&["experiment", "compare", "empty"], "not a run directory of `uwllf experiment curves`"),
        (&["experiment", "compare", "mc", "--model-run", "short"], "short"),
        (
            &["experiment", "compare", "mc", "--model-run", "model", "--model-run", "model-b"],
            "a second model run",
        ),
    ];
    for (args, message) in cases {
        let out = uwllf(d, args, None);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    assert!(!d.join("model/report.html").exists(), "a refused run writes nothing");
}
