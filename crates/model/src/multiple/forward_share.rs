//! The share of a water's scattering that turns light by less than an angle, `F(β)`, with
//! which the model reads the target's shadow at any angular radius from the pencil table's
//! three caps (docs/multiple-scattering.md §3, "The target's shadow").
//!
//! The table holds, per direction, the emission of light scattered by less than 10°, 25° and
//! 50° (`E_k`). The light a target of angular radius `β` blocks is `E(β) = ω₀ ∫_{θ<β} p(θ) L dω`;
//! where the radiance `L` arriving about the direction is smooth over the cap, `E(β) = L̄ F(β)`
//! with `L̄ = E_k / F̄_k` the cap's mean radiance. Below the first cap and between caps, the
//! model takes `L̄` from the caps (constant below 10°, linear in `β` between) and multiplies by
//! `F(β)`. A forward-peaked phase function puts most of its scattering within a few degrees
//! (Petzold's turbid harbour: 34 % within 2°, 51 % within 5°, 66 % within 10°), so the share
//! a small target blocks is far from linear in `β`.
//!
//! `F̄_k` is the same share for the phase function as the table tallied it, averaged over the
//! direction nodes' caps ([`super::green`]), so that `E_k / F̄_k` is the radiance and not the
//! cap-averaging's smear of the peak.

use uwllf_optics::Phase;

use super::angle_sampler::AngleSampler;
use super::green::{SHADOW_CAPS_RAD, cap_averaged, cap_grid_angle_rad};

/// Angles of the cumulative's table, logarithmic from [`FIRST_ANGLE_RAD`] to π.
const ANGLES: usize = 512;
const FIRST_ANGLE_RAD: f64 = 1e-5;

/// `F(β)` and the tallied `F̄` at the table's caps (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardShare {
    /// `ln β` of the table, increasing by `ln_step`.
    ln_angles: Vec<f64>,
    ln_step: f64,
    /// `F` at each angle (0 … 1).
    cumulative: Vec<f64>,
    /// `F̄` at each of [`SHADOW_CAPS_RAD`].
    tallied_at_caps: [f64; 3],
}

impl ForwardShare {
    /// The shares of `phase`.
    pub fn new(phase: &Phase) -> Self {
        let sampler = AngleSampler::new(phase, std::f64::consts::PI);
        let ratio = (std::f64::consts::PI / FIRST_ANGLE_RAD).ln() / (ANGLES - 1) as f64;
        let ln_angles: Vec<f64> = (0..ANGLES).map(|i| FIRST_ANGLE_RAD.ln() + ratio * i as f64).collect();
        let total = sampler.share_below(std::f64::consts::PI);
        let cumulative = ln_angles.iter().map(|a| (sampler.share_below(a.exp()) / total).min(1.0)).collect();
        // F̄_k: the trapezoid of the cap-averaged function within cap k (quarter-degree steps),
        // not divided by what that function holds over the sphere (0.91 of the scattering in
        // Petzold's turbid harbour, green::cap_averaged): the caps tallied the function as it
        // is, so E_k / F̄_k is the radiance. Computed up to the last cap only: the average costs
        // some 512 phase evaluations a point, paid on every start that reads a cached table.
        let averaged = cap_averaged(phase, SHADOW_CAPS_RAD[2]);
        let density = |i: usize| averaged[i] * std::f64::consts::TAU * cap_grid_angle_rad(i).sin();
        let mut tallied_at_caps = [0.0; 3];
        let (mut acc, mut k) = (0.0, 0);
        for i in 1..averaged.len() {
            let (a, b) = (cap_grid_angle_rad(i - 1), cap_grid_angle_rad(i));
            let piece = 0.5 * (density(i - 1) + density(i)) * (b - a);
            while k < 3 && SHADOW_CAPS_RAD[k] <= b {
                let f = (SHADOW_CAPS_RAD[k] - a) / (b - a);
                tallied_at_caps[k] = acc + f * piece;
                k += 1;
            }
            acc += piece;
        }
        debug_assert_eq!(k, 3, "the averaged grid reaches the last cap");
        ForwardShare { ln_angles, ln_step: ratio, cumulative, tallied_at_caps }
    }

    /// `F(β)`: the share of scattering by less than `beta_rad`.
    pub fn within(&self, beta_rad: f64) -> f64 {
        if beta_rad <= 0.0 {
            return 0.0;
        }
        let x = beta_rad.ln();
        let n = self.ln_angles.len();
        if x <= self.ln_angles[0] {
            // Below the table the share grows as β² (a forward peak that is finite at 0).
            return self.cumulative[0] * (beta_rad / FIRST_ANGLE_RAD).powi(2);
        }
        if x >= self.ln_angles[n - 1] {
            return 1.0;
        }
        // The angles are even in ln β: the index at once, then mended for rounding.
        let mut i = (((x - self.ln_angles[0]) / self.ln_step) as usize).min(n - 2);
        while i > 0 && self.ln_angles[i] > x {
            i -= 1;
        }
        while i + 2 < n && self.ln_angles[i + 1] <= x {
            i += 1;
        }
        let f = (x - self.ln_angles[i]) / (self.ln_angles[i + 1] - self.ln_angles[i]);
        self.cumulative[i] + f * (self.cumulative[i + 1] - self.cumulative[i])
    }

    /// `F̄` at cap `k` of [`SHADOW_CAPS_RAD`], as the table tallied it.
    pub fn tallied_at_cap(&self, k: usize) -> f64 {
        self.tallied_at_caps[k]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::{HenyeyGreenstein, PetzoldWater, Tabulated};

    #[test]
    fn henyey_greensteins_share_is_its_closed_form() {
        // X-Val: ∫_0^β p 2π sin θ dθ = (1 − g²)/(2g) · [1/(1 − g) − 1/√(1 + g² − 2g cos β)].
        let g: f64 = 0.9;
        let share = ForwardShare::new(&Phase::HenyeyGreenstein(HenyeyGreenstein::new(g).unwrap()));
        for beta in [0.01_f64, 0.05, 0.1745, 0.5, 1.0, 2.0, 3.1] {
            let exact = (1.0 - g * g) / (2.0 * g)
                * (1.0 / (1.0 - g) - 1.0 / (1.0 + g * g - 2.0 * g * beta.cos()).sqrt());
            assert!(
                (share.within(beta) - exact).abs() < 2e-4,
                "β = {beta}: {} vs {exact}",
                share.within(beta)
            );
        }
        assert_eq!(share.within(0.0), 0.0);
        assert_eq!(share.within(std::f64::consts::PI), 1.0);
    }

    #[test]
    fn the_tallied_share_smears_the_peak_outwards() {
        // Averaging over the nodes' 7.5° caps moves a sharp forward peak's scattering outwards:
        // less of it lies within 10°; at wide angles the shares differ by what the average
        // misses of the peak (0.09 of the whole in Petzold's turbid harbour, green::cap_averaged).
        let share = ForwardShare::new(&Phase::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor)));
        let (true_10, tallied_10) = (share.within(SHADOW_CAPS_RAD[0]), share.tallied_at_cap(0));
        assert!(tallied_10 < true_10, "{tallied_10} vs {true_10}");
        assert!(true_10 > 0.5 && true_10 < 0.8, "Petzold's turbid harbour within 10°: {true_10}");
        let (true_50, tallied_50) = (share.within(SHADOW_CAPS_RAD[2]), share.tallied_at_cap(2));
        assert!((true_50 - tallied_50 - 0.09).abs() < 0.02, "{tallied_50} vs {true_50}");
    }
}
