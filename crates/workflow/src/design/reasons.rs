//! The design's verdicts in words and numbers (docs/model.md §8): why a design is infeasible,
//! the caveats of its place in the sweep (`uwllf_design::edge`), and over a water range the
//! water that binds and where the contrast changes sign (docs/scenario.md, "Water as a range").

use uwllf_design::{DesignProblem, FeasibleRegion, Margins, SourceDesign, WaterRange, WaterSample};
use uwllf_model::Thresholds;
use uwllf_report::num;
use uwllf_scenario::resolve::DesignSettings;

use super::outcome::Outcome;
use super::summary::{WaterRecord, WaterSampleRecord};

/// Why there is no feasible design, in numbers.
pub(super) fn explain(
    region: &FeasibleRegion,
    outcome: Option<&Outcome>,
    s: &DesignSettings,
    problem: &DesignProblem,
    coverage_ok: bool,
    source: Option<&SourceDesign>,
) -> Vec<String> {
    let t = &region.required;
    let (e_th, c_th) = required_labels(s.margins, t);
    let mut why = Vec::new();
    match outcome {
        Some(o) => {
            let r_design = num(problem.design_range_m());
            let e = o.at_design.e_rsum_lx();
            if !(o.at_design.energy_ok && o.energy_margin() >= s.margins.energy() * (1.0 - 1e-9)) {
                why.push(format!(
                    "energy: E_Rsum = {} lx at {r_design} m, {:.1} % below {e_th}",
                    num(e),
                    100.0 * (1.0 - e / t.energy_lx()),
                ));
            }
            let c_short = o.contrast_margin().is_some_and(|m| m < s.margins.contrast() * (1.0 - 1e-9));
            if !o.at_design.contrast_ok || c_short {
                let c = o.at_design.contrast.map(f64::abs);
                why.push(format!(
                    "contrast: |C| = {} at {r_design} m, {:.1} % below {c_th}",
                    c.map_or("undefined".into(), num),
                    100.0 * (1.0 - c.unwrap_or(0.0) / t.contrast()),
                ));
            }
            if !coverage_ok && let Some(c) = s.coverage {
                why.push(format!(
                    "coverage: the beam is {} m wide at the design point, less than {} m",
                    num(o.beam_width_m),
                    num(c.min_width_m)
                ));
            }
            if let Some(d) = source {
                if !d.divergence_ok {
                    why.push(format!(
                        "light source: unit divergence {} rad > φ_A = {} rad",
                        num(d.unit.divergence_rad),
                        num(o.phi_rad)
                    ));
                }
                if !d.intensity_ok {
                    why.push(format!(
                        "light source: I_n = {} cd < I_A = {} cd",
                        num(d.total_intensity_cd),
                        num(o.intensity_cd)
                    ));
                }
            }
        }
        None => {
            let best_e = region.cells.iter().map(|c| c.e_rsum_lx).fold(0.0, f64::max);
            let best_c = region.cells.iter().filter_map(|c| c.contrast.map(f64::abs)).fold(0.0, f64::max);
            if best_e < t.energy_lx() {
                why.push(format!(
                    "energy: the most any swept point receives is {} lx, {:.1} % below {e_th} (raise --intensity-max-cd)",
                    num(best_e),
                    100.0 * (1.0 - best_e / t.energy_lx()),
                ));
            }
            if best_c < t.contrast() {
                why.push(format!(
                    "contrast: the best |C| of any swept point is {}, {:.1} % below {c_th}",
                    num(best_c),
                    100.0 * (1.0 - best_c / t.contrast()),
                ));
            }
            if why.is_empty() {
                let covered = region
                    .rows
                    .iter()
                    .filter(|r| s.coverage.is_none_or(|c| r.beam_width_m >= c.min_width_m))
                    .count();
                why.push(format!(
                    "each threshold is met somewhere, never both at once under the coverage constraint \
                     ({} of {} divergences wide enough, {} feasible points in all)",
                    covered,
                    region.rows.len(),
                    region.feasible_count()
                ));
            }
        }
    }
    why
}

/// The caveats of the design's place (uwllf_design::edge): bounds and neighbours of a chosen
/// point, and under Duntley's model the divergences near `F(φ) = 0`.
pub(super) fn design_edges(
    regions: &[FeasibleRegion],
    names: &[String],
    choice: Option<&uwllf_design::Choice>,
    outcome: Option<&Outcome>,
    source: Option<&SourceDesign>,
    scattering: uwllf_model::Scattering,
) -> Vec<String> {
    use uwllf_design::edge::{Edge, edges, near_spread_factor_zero};
    let mut out: Vec<Edge> = choice.map_or(Vec::new(), |c| edges(regions, names, c));
    if scattering == uwllf_model::Scattering::Duntley {
        let divergences =
            [("φ_A", outcome.map(|o| o.phi_rad)), ("the unit's φ'", source.map(|d| d.unit.divergence_rad))];
        for (what, phi) in divergences {
            if let Some(phi) = phi.filter(|&p| near_spread_factor_zero(p)) {
                out.push(Edge::NearSpreadFactorZero { what, divergence_rad: phi });
            }
        }
    }
    out.iter().map(ToString::to_string).collect()
}

/// The water whose margin over the requirement, `min(E / (X E_th), |C| / (Y C_th))`, is least.
pub(super) fn binding_water(in_waters: &[Outcome], m: Margins) -> Option<usize> {
    let slack = |o: &Outcome| {
        let e = o.energy_margin() / m.energy();
        o.contrast_margin().map_or(e, |c| e.min(c / m.contrast()))
    };
    (0..in_waters.len()).min_by(|&a, &b| slack(&in_waters[a]).total_cmp(&slack(&in_waters[b])))
}

/// Two waters of one phase function whose contrasts have opposite signs: `C` is continuous
/// in `c` and the albedo, so `|C|` is 0 somewhere between them, inside the range.
pub(super) fn contrast_sign_flip(samples: &[WaterSample], in_waters: &[Outcome]) -> Option<(String, String)> {
    for (i, (si, oi)) in samples.iter().zip(in_waters).enumerate() {
        for (sj, oj) in samples.iter().zip(in_waters).skip(i + 1) {
            if let (Some(a), Some(b)) = (oi.at_design.contrast, oj.at_design.contrast)
                && si.phase == sj.phase
                && a * b < 0.0
            {
                return Some((si.label(), sj.label()));
            }
        }
    }
    None
}

pub(super) fn water_record(
    range: &WaterRange,
    samples: &[WaterSample],
    in_waters: &[Outcome],
    binding: Option<usize>,
) -> WaterRecord {
    let samples = samples
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let o = in_waters.get(k);
            WaterSampleRecord {
                c_per_m: w.c_per_m,
                albedo: w.albedo,
                phase: w.phase.clone(),
                centre: w.centre,
                e_rsum_lx: o.map(|o| o.at_design.e_rsum_lx()),
                contrast: o.and_then(|o| o.at_design.contrast),
                energy_margin: o.map(Outcome::energy_margin),
                contrast_margin: o.and_then(Outcome::contrast_margin),
                detection_distance_m: o.and_then(|o| o.detection.detection_distance_m),
                binding: binding == Some(k),
            }
        })
        .collect();
    WaterRecord { sampling: range.sampling(), binding, samples }
}

/// How the required thresholds read in a message: `E_th = 0.005 lx` without a margin,
/// `2 × E_th = 0.01 lx` with one.
pub(super) fn required_labels(m: Margins, t: &Thresholds) -> (String, String) {
    let times = |x: f64| if x == 1.0 { String::new() } else { format!("{} × ", num(x)) };
    (
        format!("{}E_th = {} lx", times(m.energy()), num(t.energy_lx())),
        format!("{}C_th = {}", times(m.contrast()), num(t.contrast())),
    )
}
