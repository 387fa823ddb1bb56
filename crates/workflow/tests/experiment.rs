//! The experiment's workflows called as a library (docs/model.md §9): a small plan simulated
//! into a temporary directory, analysed with the model beside it, held against the model by
//! the closed loop, analysed again from its contrast.csv, and curves by the Monte Carlo that a
//! rerun resumes.

use std::path::Path;

use uwllf_render::RenderSettings;
use uwllf_render::experiment::{Experiment, Plan};
use uwllf_render::sensor::Sensor;
use uwllf_workflow::experiment::analyze::{AnalyzeOptions, AnalyzeRequest, analyze};
use uwllf_workflow::experiment::closed_loop::judge;
use uwllf_workflow::experiment::curves::{CurvesRequest, Effort, curves};
use uwllf_workflow::experiment::simulate::{Luminance, Made, SimulateRequest, simulate};
use uwllf_workflow::experiment::{Engine, model_for};
use uwllf_workflow::geometry::GeometryOptions;
use uwllf_workflow::observer::Silent;
use uwllf_workflow::transport::TransportOptions;

/// The closed loop's plan of `crates/cli/tests/analyze.rs`, cut to one configuration: three
/// distances about the paper rig's detection distance, full intensity, 7.6°.
fn plan() -> Plan {
    Plan { distances_m: vec![4.0, 5.0, 6.0], intensity_fractions: vec![1.0], divergences_deg: vec![7.6] }
}

/// Simulates [`plan`] with the default scenario at 48 × 36 px into `dir`.
fn simulated(loaded: &uwllf_scenario::Loaded, dir: &Path) {
    let r = &loaded.resolved;
    let (board, pool) = GeometryOptions::default().surfaces(&r.scene).unwrap();
    let experiment = Experiment {
        scene: r.scene.clone(),
        options: r.options,
        source_index: r.design.source_index,
        board,
        pool,
        settings: RenderSettings::new(48, 36),
        sensor: Sensor::default(),
        image_ext: "png",
    };
    let run = simulate(
        SimulateRequest {
            plan: plan(),
            experiment,
            seed: 1,
            luminance: Luminance::Model,
            shaping: vec![("test", "experiment.rs".into())],
            output_dir: dir.to_path_buf(),
            force: false,
        },
        &Silent,
    )
    .unwrap();
    assert!(run.ok());
    let Made::Images(summary) = &run.made else { panic!("images were asked for") };
    assert_eq!(summary.rendered, 3);
}

#[test]
fn a_simulated_plan_analysed_agrees_with_the_model_and_resumes() {
    let loaded = uwllf_scenario::load(None).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    simulated(&loaded, &run);
    let request = AnalyzeRequest {
        manifest: run.join("manifest.csv"),
        output_dir: tmp.path().join("analysis"),
        loaded: Some(&loaded),
        options: AnalyzeOptions::default(),
        force: false,
    };
    let done = analyze(&request, &Silent).unwrap();
    assert!(done.failures.is_empty(), "{:?}", done.failures);
    assert_eq!((done.measured.len(), done.rows, done.summaries.len()), (3, 3, 1));
    assert_eq!(done.black_level_warning, None, "uwllf's own images name their black level");
    // Each image's measured contrast against its noise-free scene contrast: within 3 of its
    // standard errors, the tolerance of crates/cli/tests/analyze.rs (a 0.27 % chance each of
    // failing a correct analysis; the seed is fixed, so it holds or fails for good).
    for m in &done.measured {
        let truth = m.scene_contrast.expect("a simulated image knows its scene contrast");
        assert!(
            (m.contrast - truth).abs() <= 3.0 * m.contrast_stderr,
            "{} m: C = {} ± {} against the scene's {truth}",
            m.distance_m,
            m.contrast,
            m.contrast_stderr
        );
    }
    // The model sampled at the same distances, by the same rule, detects what it predicts.
    let s = &done.summaries[0];
    let model = model_for(&loaded, 1.0, 7.6).unwrap().detect().unwrap();
    assert_eq!(s.model_detection_distance_m, model.detection_distance_m);
    assert!(s.detection_distance_m.is_some() && s.model_sampled_detection_distance_m.is_some(), "{s:?}");
    // The closed loop: the measured detection distance within one distance step (1 m) of the
    // model's, and no image beyond the family's noise threshold.
    let verdict = judge(&plan(), &loaded, &done).unwrap();
    assert!(verdict.agree, "{:?}", verdict.reasons);
    assert_eq!((verdict.step_m, verdict.images_judged, verdict.rows.len()), (1.0, 3, 1));
    for f in
        ["contrast.csv", "summary.csv", "summary.json", "report.html", "plots/fig7-contrast-vs-distance.svg"]
    {
        assert!(request.output_dir.join(f).is_file(), "missing {f}");
    }
    // A rerun takes every row from contrast.csv: the same measurements, bit for bit.
    let again = analyze(&request, &Silent).unwrap();
    let bits = |a: &uwllf_workflow::experiment::analyze::Analysis| -> Vec<(u64, u64)> {
        a.measured.iter().map(|m| (m.contrast.to_bits(), m.contrast_stderr.to_bits())).collect()
    };
    assert_eq!(bits(&done), bits(&again));
    // Other measuring options would mix two measurements: refused without force.
    let other =
        AnalyzeRequest { options: AnalyzeOptions { ring_px: 6, ..AnalyzeOptions::default() }, ..request };
    let e = analyze(&other, &Silent).unwrap_err().to_string();
    assert!(e.contains("--ring-px"), "{e}");
}

#[test]
fn bad_measuring_options_name_the_flag() {
    let tmp = tempfile::tempdir().unwrap();
    for (options, flag) in [
        (AnalyzeOptions { gamma: Some(0.0), ..AnalyzeOptions::default() }, "--gamma"),
        (AnalyzeOptions { black_level_dn: Some(-1.0), ..AnalyzeOptions::default() }, "--black-level"),
        (AnalyzeOptions { channel: "red".into(), ..AnalyzeOptions::default() }, "--channel"),
        (
            AnalyzeOptions { contrast_threshold: Some(0.0), ..AnalyzeOptions::default() },
            "--contrast-threshold",
        ),
    ] {
        let request = AnalyzeRequest {
            manifest: tmp.path().join("manifest.csv"),
            output_dir: tmp.path().join("analysis"),
            loaded: None,
            options,
            force: false,
        };
        let e = analyze(&request, &Silent).unwrap_err().to_string();
        assert!(e.starts_with(flag), "{flag}: {e}");
        assert!(!request.output_dir.exists(), "{flag}: refused before anything was written");
    }
    for (effort, flag) in [
        (Effort::new(Some(1), 0.05, 0.01, 20_000_000), "--samples must be at least 2 paths a run"),
        (Effort::new(None, 0.0, 0.01, 20_000_000), "--target-se"),
        (Effort::new(None, 0.05, -1.0, 20_000_000), "--target-se-abs"),
        (Effort::new(None, 0.05, 0.01, 10), "--max-paths"),
    ] {
        let e = effort.unwrap_err().to_string();
        assert!(e.starts_with(flag), "{flag}: {e}");
    }
}

#[test]
fn monte_carlo_curves_resume_their_solutions() {
    let loaded = uwllf_scenario::load(None).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let request = CurvesRequest {
        loaded: &loaded,
        plan_name: "test".into(),
        plan: Plan {
            distances_m: vec![2.0, 5.0],
            intensity_fractions: vec![0.25, 1.0],
            divergences_deg: vec![11.4],
        },
        engine: Engine::MonteCarlo,
        effort: Effort::new(Some(2000), 0.05, 0.01, 20_000_000).unwrap(),
        transport: TransportOptions { max_scatter: 4, ..TransportOptions::default() },
        geometry: GeometryOptions::default(),
        output_dir: tmp.path().join("curves"),
        force: false,
    };
    let first = curves(&request, &Silent).unwrap();
    assert!(first.failed.is_empty(), "{:?}", first.failed);
    assert_eq!((first.points.len(), first.configurations.len(), first.resumed), (4, 2, 0));
    // The fractions of one (distance, divergence) share a solution: C is the same, E scales.
    let (quarter, full) = (&first.points[0], &first.points[2]);
    assert_eq!((quarter.distance_m, full.distance_m), (2.0, 2.0));
    assert_eq!(quarter.contrast, full.contrast);
    assert!((quarter.e_rsum_lx / full.e_rsum_lx - 0.25).abs() < 1e-12);
    let again = curves(&request, &Silent).unwrap();
    assert_eq!(again.resumed, 1, "one solution for both fractions, taken from curves.json");
    let contrasts = |c: &uwllf_workflow::experiment::curves::Curves| -> Vec<Option<u64>> {
        c.points.iter().map(|p| p.contrast.map(f64::to_bits)).collect()
    };
    assert_eq!(contrasts(&first), contrasts(&again));
    assert_eq!(again.summary["paths_traced"], first.summary["paths_traced"]);
}
