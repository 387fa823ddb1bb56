//! The paper's design method on its own case (Section II-B, Eq. 8–10; docs/model.md §8).

use uwllf_design::policy::choose;
use uwllf_design::sweep::sweep;
use uwllf_design::{Coverage, DesignProblem, Policy, Silent, SweepBounds, Unit, design_source};
use uwllf_model::ModelOptions;

fn paper_problem() -> DesignProblem {
    DesignProblem::new(uwllf_optics::paper::design_case(), ModelOptions::default(), 0, 5.10).unwrap()
}

#[test]
fn paper_light_source() {
    // Paper Eq. (10): 2.24e5 cd over units of 3.28e4 cd, 0.135 rad, 4 per array:
    // 8 units in 2 arrays, I_n = 8 × 3.28e4 = 2.624e5 cd >= 2.24e5 cd; 0.135 <= 0.14 rad.
    let d = design_source(0.14, 2.24e5, Unit::new(3.28e4, 0.135).unwrap(), 4).unwrap();
    assert_eq!((d.units, d.arrays), (8, 2));
    assert!((d.total_intensity_cd - 2.624e5).abs() < 1e-6);
    assert!(d.divergence_ok && d.intensity_ok);
}

#[test]
fn paper_point_is_feasible_and_the_sweep_agrees_with_the_model() {
    let problem = paper_problem();
    let bounds = SweepBounds { phi_steps: 30, intensity_steps: 40, ..SweepBounds::default() };
    let region = sweep(&problem, bounds, &Silent).unwrap();
    assert!(region.feasible_count() > 0);
    // Every cell's design-range numbers are the model's own (affine in I, docs/model.md §8).
    let (i, j) = (10, 25);
    let (phi, intensity) = (region.rows[i].phi_rad, region.intensities_cd[j]);
    let exact = problem.model_at(phi, intensity).unwrap().evaluate_range(5.10).unwrap();
    let cell = region.cell(i, j);
    assert!((cell.e_rsum_lx / exact.e_rsum_lx() - 1.0).abs() < 1e-9);
    assert!((cell.contrast.unwrap() - exact.contrast.unwrap()).abs() < 1e-9);
    // The sweep's DD (interpolated between 1 cm scan points) is within a step of the exact one.
    let exact_dd = problem.model_at(phi, intensity).unwrap().detect().unwrap().detection_distance_m.unwrap();
    assert!(
        (cell.detection_distance_m.unwrap() - exact_dd).abs() < 0.01,
        "{:?} vs {exact_dd}",
        cell.detection_distance_m
    );

    // The paper's point (Eq. 8–9) meets both thresholds at 7 AL.
    let paper = problem.model_at(0.14, 2.24e5).unwrap().evaluate_range(5.10).unwrap();
    assert!(paper.detectable);
}

#[test]
fn min_flux_meets_the_energy_threshold_exactly() {
    let problem = paper_problem();
    let bounds = SweepBounds { phi_steps: 60, intensity_steps: 20, ..SweepBounds::default() };
    let region = sweep(&problem, bounds, &Silent).unwrap();
    let diag = 0.54f64.hypot(0.45);
    let choice = choose(&region, Policy::MinFlux, Some(Coverage { min_width_m: diag })).unwrap();
    // The beam covers the board: 2 l tan(φ/2) >= 0.7029 m, l = 5.2757 m ⇒ φ >= 0.1331 rad.
    assert!(choice.phi_rad >= 0.1331);
    let e = problem.model_at(choice.phi_rad, choice.intensity_cd).unwrap().evaluate_range(5.10).unwrap();
    assert!((e.e_rsum_lx() / 0.005 - 1.0).abs() < 1e-9, "{}", e.e_rsum_lx());
    assert!(e.contrast.unwrap() >= 0.1);
    // No other covered, feasible grid point has less flux.
    for (i, row) in region.rows.iter().enumerate() {
        for (j, &intensity) in region.intensities_cd.iter().enumerate() {
            let omega = uwllf_design::light_source::cone_solid_angle_sr(row.phi_rad);
            if region.cell(i, j).feasible() && row.beam_width_m >= diag {
                assert!(intensity * omega >= choice.flux_lm * (1.0 - 1e-12));
            }
        }
    }
}

#[test]
fn min_intensity_and_max_range_policies() {
    let problem = paper_problem();
    let bounds = SweepBounds { phi_steps: 40, intensity_steps: 30, ..SweepBounds::default() };
    let region = sweep(&problem, bounds, &Silent).unwrap();
    // min-intensity: no covered, feasible point needs less intensity than the choice.
    let least = choose(&region, Policy::MinIntensity, None).unwrap();
    for (i, _) in region.rows.iter().enumerate() {
        for (j, &intensity) in region.intensities_cd.iter().enumerate() {
            if region.cell(i, j).feasible() {
                assert!(intensity >= least.intensity_cd * (1.0 - 1e-12));
            }
        }
    }
    let e = problem.model_at(least.phi_rad, least.intensity_cd).unwrap().evaluate_range(5.10).unwrap();
    assert!(e.detectable);
    // max-range within a budget: the largest sweep DD among feasible cells at or under it, and
    // a larger budget never gives less.
    let dd_at = |budget: f64| {
        let c = choose(&region, Policy::MaxRange { budget_cd: budget }, None).unwrap();
        assert!(c.intensity_cd <= budget);
        let best = region
            .cells
            .iter()
            .enumerate()
            .filter(|(k, c)| c.feasible() && region.intensities_cd[k % region.intensities_cd.len()] <= budget)
            .filter_map(|(_, c)| c.detection_distance_m)
            .fold(0.0f64, f64::max);
        assert_eq!(c.sweep_detection_distance_m, Some(best));
        best
    };
    let (small, large) = (dd_at(1e4), dd_at(1e6));
    assert!(large >= small, "{small} {large}");
    // Nothing under a budget below the least feasible intensity.
    assert!(choose(&region, Policy::MaxRange { budget_cd: least.intensity_cd * 0.5 }, None).is_none());
}

#[test]
fn an_energy_margin_scales_the_least_intensity() {
    // A lone source: E_Rsum is linear in I and C does not depend on it (docs/model.md §8), so
    // min-intensity with ×2 on E_th picks the same divergence at exactly twice the intensity,
    // and every cell that meets ×2 meets ×1 (the detection distance stays the threshold's).
    // A floor low enough that the least intensity is never clamped to it.
    let bounds =
        SweepBounds { phi_steps: 24, intensity_steps: 16, intensity_min_cd: 1.0, ..SweepBounds::default() };
    let plain = sweep(&paper_problem(), bounds, &Silent).unwrap();
    let margins = uwllf_design::Margins::new(2.0, 1.0).unwrap();
    let doubled = sweep(&paper_problem().with_margins(margins).unwrap(), bounds, &Silent).unwrap();
    assert!((doubled.required.energy_lx() - 0.01).abs() < 1e-15);
    let (a, b) = (
        choose(&plain, Policy::MinIntensity, None).unwrap(),
        choose(&doubled, Policy::MinIntensity, None).unwrap(),
    );
    assert_eq!(a.row, b.row);
    assert!((b.intensity_cd / a.intensity_cd - 2.0).abs() < 1e-9, "{} {}", a.intensity_cd, b.intensity_cd);
    for (p, d) in plain.cells.iter().zip(&doubled.cells) {
        assert!(!d.feasible() || p.feasible());
        assert_eq!(p.detection_distance_m, d.detection_distance_m);
    }
    assert!(doubled.feasible_count() < plain.feasible_count());
}
