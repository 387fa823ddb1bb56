//! Where a chosen design sits too near an edge to be trusted (docs/model.md §8 step 3;
//! docs/scenario.md, `[design]`): on a bound of the sweep (the best point may lie beyond it),
//! one sweep step from a point that fails a threshold (a lens a little off its divergence, a
//! lamp a little dim, and the design fails), or, under Duntley's model, near the divergence
//! where its beam-spread factor `F(φ)` crosses 0 and the model's numbers jump (Eq. 3,
//! docs/model.md §4).
//!
//! Caveats are data: [`Edge`] carries the numbers and prints its own message.

use std::fmt;

use uwllf_model::Thresholds;
use uwllf_model::beam_spread::SPREAD_FACTOR_ZERO_RAD;

use crate::policy::Choice;
use crate::problem::Response;
use crate::sweep::FeasibleRegion;

/// How near `F(φ) = 0` a divergence may come before it is flagged: 5 % of 0.1354 rad.
pub const SPREAD_FACTOR_ZERO_TOLERANCE: f64 = 0.05;

/// One caveat about a chosen design.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Edge {
    /// The choice lies on a bound of the sweep.
    OnSweepBound {
        /// `φ_A` or `I_A`.
        quantity: &'static str,
        /// The bound's key (`phi_min_rad`, …).
        key: &'static str,
        /// Its value.
        value: f64,
        /// Its unit.
        unit: &'static str,
        /// Which way a better design may lie (`below`, `above`).
        beyond: &'static str,
    },
    /// One sweep step away the design fails a threshold (without margins).
    NextToFailure {
        /// The step (`one step wider in φ`, …).
        step: &'static str,
        /// The neighbour's divergence [rad].
        phi_rad: f64,
        /// The neighbour's intensity [cd].
        intensity_cd: f64,
        /// `E_Rsum` [lx] and `E_th` [lx] where energy fails.
        energy: Option<(f64, f64)>,
        /// `|C|` (`None`: undefined) and `C_th` where contrast fails.
        contrast: Option<(Option<f64>, f64)>,
        /// The water sample that fails (`None` for a single water).
        water: Option<String>,
    },
    /// A divergence within 5 % of Duntley's `F(φ) = 0`.
    NearSpreadFactorZero {
        /// Which divergence (`φ_A`, the unit's `φ'`).
        what: &'static str,
        /// Its value [rad].
        divergence_rad: f64,
    },
}

impl fmt::Display for Edge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Edge::OnSweepBound { quantity, key, value, unit, beyond } => write!(
                f,
                "{quantity} = {value} {unit} lies on the sweep's bound {key}: a better design may lie {beyond} it; \
                 widen the sweep"
            ),
            Edge::NextToFailure { step, phi_rad, intensity_cd, energy, contrast, water } => {
                write!(f, "{step} ({phi_rad:.6} rad, {intensity_cd:.6e} cd) the design fails")?;
                if let Some((e, th)) = energy {
                    write!(f, " energy, E_Rsum = {e:.6e} lx < E_th = {th} lx")?;
                }
                if let Some((c, th)) = contrast {
                    let c = c.map_or("undefined".to_string(), |c| format!("{c:.6}"));
                    write!(
                        f,
                        "{} contrast, |C| = {c} < C_th = {th}",
                        if energy.is_some() { " and" } else { "" }
                    )?;
                }
                match water {
                    Some(w) => write!(f, " (water {w})"),
                    None => Ok(()),
                }
            }
            Edge::NearSpreadFactorZero { what, divergence_rad } => write!(
                f,
                "{what} = {divergence_rad:.4} rad is within 5 % of {SPREAD_FACTOR_ZERO_RAD:.4} rad, where Duntley's \
                 F(φ) = 2.5 − 1.5 log10(2π/φ) crosses 0 (docs/model.md §4): below it the model drops the \
                 beam-spread light, so its numbers jump there; check the design with --scattering multiple"
            ),
        }
    }
}

/// Whether `divergence_rad` lies within [`SPREAD_FACTOR_ZERO_TOLERANCE`] of `F(φ) = 0`.
pub fn near_spread_factor_zero(divergence_rad: f64) -> bool {
    (divergence_rad - SPREAD_FACTOR_ZERO_RAD).abs() <= SPREAD_FACTOR_ZERO_TOLERANCE * SPREAD_FACTOR_ZERO_RAD
}

/// The edges of `choice` in the sweep over the waters of `regions` (one region a water
/// sample, all on one grid; `names` names them): the bounds it lies on, and each neighbour
/// one step away in `φ` or (log) `I` where, in some water, the design fails the thresholds
/// themselves.
pub fn edges(regions: &[FeasibleRegion], names: &[String], choice: &Choice) -> Vec<Edge> {
    let Some(first) = regions.first() else { return Vec::new() };
    let b = &first.bounds;
    let mut out = Vec::new();
    let last_row = first.rows.len() - 1;
    // Relative slack for "on the bound": the least intensity is solved, not gridded.
    const ON: f64 = 1e-9;
    if choice.row == 0 {
        out.push(bound("φ_A", "phi_min_rad", b.phi_min_rad, "rad", "below"));
    }
    if choice.row == last_row {
        out.push(bound("φ_A", "phi_max_rad", b.phi_max_rad, "rad", "above"));
    }
    if choice.intensity_cd <= b.intensity_min_cd * (1.0 + ON) {
        out.push(bound("I_A", "intensity_min_cd", b.intensity_min_cd, "cd", "below"));
    }
    if choice.intensity_cd >= b.intensity_max_cd * (1.0 - ON) {
        out.push(bound("I_A", "intensity_max_cd", b.intensity_max_cd, "cd", "above"));
    }

    let ratio = (b.intensity_max_cd / b.intensity_min_cd).powf(1.0 / (b.intensity_steps - 1) as f64);
    let i = choice.intensity_cd;
    let mut neighbours = Vec::new();
    if choice.row > 0 {
        neighbours.push(("one step narrower in φ", choice.row - 1, i));
    }
    if choice.row < last_row {
        neighbours.push(("one step wider in φ", choice.row + 1, i));
    }
    if i / ratio >= b.intensity_min_cd * (1.0 - ON) {
        neighbours.push(("one step lower in I", choice.row, i / ratio));
    }
    if i * ratio <= b.intensity_max_cd * (1.0 + ON) {
        neighbours.push(("one step higher in I", choice.row, i * ratio));
    }
    for (step, row, intensity) in neighbours {
        for (region, name) in regions.iter().zip(names) {
            let r = region.design_response(row, intensity);
            if let Some(edge) = failure(&r, &region.thresholds) {
                let (energy, contrast) = edge;
                out.push(Edge::NextToFailure {
                    step,
                    phi_rad: region.rows[row].phi_rad,
                    intensity_cd: intensity,
                    energy,
                    contrast,
                    water: (regions.len() > 1).then(|| name.clone()),
                });
                // One water is enough to make the point: the first that fails.
                break;
            }
        }
    }
    out
}

fn bound(
    quantity: &'static str,
    key: &'static str,
    value: f64,
    unit: &'static str,
    beyond: &'static str,
) -> Edge {
    Edge::OnSweepBound { quantity, key, value, unit, beyond }
}

type Failure = (Option<(f64, f64)>, Option<(Option<f64>, f64)>);

/// Which thresholds `r` fails, with the numbers; `None` when it meets both.
fn failure(r: &Response, t: &Thresholds) -> Option<Failure> {
    let energy = (r.e_rsum_lx < t.energy_lx()).then_some((r.e_rsum_lx, t.energy_lx()));
    let contrast = match r.contrast() {
        Some(c) if c.abs() < t.contrast() => Some((Some(c.abs()), t.contrast())),
        None if r.target_luminance <= 0.0 => Some((None, t.contrast())),
        _ => None,
    };
    (energy.is_some() || contrast.is_some()).then_some((energy, contrast))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_factor_zero_band() {
        // 2π · 10^(−5/3) = 0.135 35 rad; 5 % is ±0.006 77 rad.
        assert!(
            near_spread_factor_zero(0.1354)
                && near_spread_factor_zero(0.129)
                && near_spread_factor_zero(0.142)
        );
        assert!(!near_spread_factor_zero(0.128) && !near_spread_factor_zero(0.143));
    }
}
