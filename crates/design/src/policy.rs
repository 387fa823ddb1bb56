//! Choosing the design point (`φ_A`, `I_A`) from the feasible region (docs/model.md §8 step 3).
//!
//! - `min-flux` (the default): least luminous flux `I · Ω(φ)` — least lamp power;
//! - `min-intensity`: least on-axis intensity;
//! - `max-range`: largest detection distance within an intensity budget.
//!
//! For the first two the intensity is not limited to the grid: the least intensity meeting
//! `E_th` at `φ` is solved from the affine model, `I_min(φ) = (E_th − E_o) / e(φ)` (docs/model.md §8:
//! `I_min = E_th · I / E_Rsum(φ, I)` for a lone source), then checked against the contrast
//! threshold and the bounds. An optional coverage constraint asks for a beam at least a given
//! width at the design point.

use crate::light_source::cone_solid_angle_sr;
use crate::sweep::{FeasibleRegion, worst_case};

/// How the design point is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Policy {
    /// Least luminous flux `I · Ω(φ)`.
    MinFlux,
    /// Least intensity.
    MinIntensity,
    /// Largest detection distance with `I <= budget_cd`.
    MaxRange {
        /// Intensity budget [cd].
        budget_cd: f64,
    },
}

impl Policy {
    /// `min-flux`, `min-intensity` or `max-range`.
    pub fn name(&self) -> &'static str {
        match self {
            Policy::MinFlux => "min-flux",
            Policy::MinIntensity => "min-intensity",
            Policy::MaxRange { .. } => "max-range",
        }
    }
}

/// The beam must be at least `min_width_m` wide at the design point (default: the target's
/// diagonal, so the whole board is lit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coverage {
    /// Least beam width at the design point [m].
    pub min_width_m: f64,
}

/// The chosen design point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// Index of its row (`φ`) in the region.
    pub row: usize,
    /// `φ_A` [rad].
    pub phi_rad: f64,
    /// `I_A` [cd].
    pub intensity_cd: f64,
    /// Luminous flux into the beam, `I · Ω(φ)` [lm].
    pub flux_lm: f64,
    /// Detection distance estimated by the sweep [m] (for `max-range`; the caller re-detects
    /// the chosen point exactly).
    pub sweep_detection_distance_m: Option<f64>,
}

/// Chooses a point of `region` by `policy` under `coverage`; `None` when no point qualifies.
pub fn choose(region: &FeasibleRegion, policy: Policy, coverage: Option<Coverage>) -> Option<Choice> {
    choose_buildable(region, policy, coverage, None)
}

/// [`choose`] among the divergences a lens unit of divergence `unit_divergence_rad` can build
/// (`φ ≥ φ'`, the check of Eq. 10, docs/model.md §8), when one is given.
pub fn choose_buildable(
    region: &FeasibleRegion,
    policy: Policy,
    coverage: Option<Coverage>,
    unit_divergence_rad: Option<f64>,
) -> Option<Choice> {
    choose_buildable_over(std::slice::from_ref(region), policy, coverage, unit_divergence_rad)
}

/// [`choose_buildable`] for a design that must hold in every water of `regions` (one region a
/// sampled water, all swept over the same bounds; docs/scenario.md, "Water as a range"): the
/// least intensity meeting energy is the largest of the waters', the contrast must hold in
/// each, and `max-range` ranks by the worst case ([`worst_case`]).
pub fn choose_buildable_over(
    regions: &[FeasibleRegion],
    policy: Policy,
    coverage: Option<Coverage>,
    unit_divergence_rad: Option<f64>,
) -> Option<Choice> {
    let worst;
    let region = match regions {
        [] => return None,
        [one] => one,
        _ => {
            worst = worst_case(regions);
            &worst
        }
    };
    let covered = |i: usize| {
        coverage.is_none_or(|c| region.rows[i].beam_width_m >= c.min_width_m)
            && unit_divergence_rad.is_none_or(|u| region.rows[i].phi_rad >= u)
    };
    let t = &region.required;
    let (i_lo, i_hi) = (region.bounds.intensity_min_cd, region.bounds.intensity_max_cd);
    // Scores compare lexicographically, least first.
    let mut best: Option<((f64, f64), Choice)> = None;
    let mut consider = |score: (f64, f64), choice: Choice| {
        if best.as_ref().is_none_or(|(s, _)| score < *s) {
            best = Some((score, choice));
        }
    };
    for (i, row) in region.rows.iter().enumerate() {
        if !covered(i) {
            continue;
        }
        let omega = cone_solid_angle_sr(row.phi_rad);
        match policy {
            Policy::MinFlux | Policy::MinIntensity => {
                // The least intensity meeting energy in every water.
                let least = regions.iter().try_fold(i_lo, |least, r| {
                    let e = r.rows[i].design_per_cd.e_rsum_lx;
                    let deficit = t.energy_lx() - r.fixed_design.e_rsum_lx;
                    if deficit <= 0.0 {
                        Some(least)
                    } else if e > 0.0 {
                        // A hair above the least, so the rounding of E(I) never puts it under E_th.
                        Some(((deficit / e) * (1.0 + 1e-12)).max(least))
                    } else {
                        None
                    }
                });
                let Some(least) = least else { continue };
                if least > i_hi {
                    continue;
                }
                // The least intensity meeting energy; with fixed sources the contrast may need
                // more, so step up the grid until it holds.
                let candidates = std::iter::once(least)
                    .chain(region.intensities_cd.iter().copied().filter(|&g| g > least));
                for intensity in candidates {
                    let holds = regions.iter().all(|reg| {
                        let r = reg.design_response(i, intensity);
                        let contrast_ok = match r.contrast() {
                            Some(c) => c.abs() >= t.contrast(),
                            None => r.target_luminance > 0.0,
                        };
                        contrast_ok && r.e_rsum_lx >= t.energy_lx() * (1.0 - 1e-12)
                    });
                    if holds {
                        let flux = intensity * omega;
                        let score =
                            if policy == Policy::MinFlux { (flux, intensity) } else { (intensity, flux) };
                        consider(
                            score,
                            Choice {
                                row: i,
                                phi_rad: row.phi_rad,
                                intensity_cd: intensity,
                                flux_lm: flux,
                                sweep_detection_distance_m: None,
                            },
                        );
                        break;
                    }
                }
            }
            Policy::MaxRange { budget_cd } => {
                for (j, &intensity) in region.intensities_cd.iter().enumerate() {
                    let cell = region.cell(i, j);
                    if intensity > budget_cd || !cell.feasible() {
                        continue;
                    }
                    let Some(dd) = cell.detection_distance_m else { continue };
                    let flux = intensity * omega;
                    // Largest DD first; among equal DDs the least flux.
                    consider(
                        (-dd, flux),
                        Choice {
                            row: i,
                            phi_rad: row.phi_rad,
                            intensity_cd: intensity,
                            flux_lm: flux,
                            sweep_detection_distance_m: Some(dd),
                        },
                    );
                }
            }
        }
    }
    best.map(|(_, c)| c)
}
