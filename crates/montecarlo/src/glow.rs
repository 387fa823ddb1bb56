//! The glow strategies (issue: Monte Carlo): sampling the light of a lamp scattered once
//! through a small angle, the lamp's forward glow, in proportion to the phase function's
//! forward peak.
//!
//! A ray from `o` along `v` passes a point lamp at `L`; `ψ` is the angle at `o` between `v`
//! and the lamp. Light leaving the lamp, scattered at `o + t v` back towards `o`, turns by
//! `θ = ψ + β`, `β` the angle the stretch `[0, t]` subtends at the lamp, so θ runs from ψ
//! (at `t = 0`) to π. With `l` the lamp's distance and `D = |L − o|`, the law of sines gives
//! `dt / l² = dθ / (D sin ψ)`, so the light scattered once along the ray is
//!
//! `L(ψ) = b I / (D sin ψ) ∫_ψ^π p(θ) e^{−c(t + l)} dθ`.
//!
//! - **Phase-weighted equiangular distances** ([`GlowSampler::sample_angle`]): θ drawn
//!   `∝ p(θ) dθ` on the stretch's part of `[ψ, π]`, which leaves only the transmittance and the
//!   cone in the weight. Plain equiangular sampling (θ uniform) leaves `p(θ)` in it, whose
//!   square is not integrable at small ψ for a peak steeper than `θ^{−1/2}`: Petzold's turbid
//!   harbor water goes as `θ^{−1.33}` below 0.1°, so a backward path that looks along a beam
//!   at its lamp got an estimate with infinite variance.
//! - **Glow-directed directions** ([`GlowSampler::sample_offset`]): the angle ψ from the lamp's
//!   direction drawn `∝ P(ψ) = ∫_ψ^π p(θ) dθ`, a density `P(ψ) / (2π sin ψ)` per steradian,
//!   which follows `L(ψ)` up to the transmittance; directions uniform in ψ leave `P(ψ)`
//!   (`∝ ψ^{−0.33}` there) in the weight.
//!
//! Both tables start at [`GLOW_FLOOR_RAD`]: the peak is not integrable in θ down to 0 for
//! Petzold's power law, and below 1e-7 rad the other strategies, with which these are combined
//! by multiple importance sampling, carry what little there is.

use std::cmp::Ordering;
use std::f64::consts::PI;

use uwllf_optics::Vec3;
use uwllf_optics::phase::{Phase, PhaseFunction};

use crate::inverse_cdf::InverseCdf;
use crate::sampling::{PEAK_END_RAD, grid};

/// Smallest angle the glow tables cover \[rad\].
pub const GLOW_FLOOR_RAD: f64 = 1e-7;

/// Widest angle from a lamp's direction that glow-directed directions take \[rad\].
pub const GLOW_OFFSET_MAX_RAD: f64 = 0.5;

/// The two tables of a phase function's forward glow.
#[derive(Debug, Clone, PartialEq)]
pub struct GlowSampler {
    /// θ on `[GLOW_FLOOR_RAD, π]`, density `∝ p(θ)` per radian.
    angle: InverseCdf,
    /// ψ on `[GLOW_FLOOR_RAD, GLOW_OFFSET_MAX_RAD]`, density `∝ P(ψ) = ∫_ψ^π p dθ`.
    offset: InverseCdf,
}

impl GlowSampler {
    /// The tables of `phase`, on the phase sampler's grid from [`GLOW_FLOOR_RAD`] up (a few
    /// thousand evaluations of `p`).
    pub fn new(phase: &Phase) -> Self {
        let nodes = floored_grid(phase, std::f64::consts::PI);
        let angle = InverseCdf::new(nodes, |theta| phase.value_at_angle(theta), PEAK_END_RAD);
        let tail = |psi: f64| (1.0 - angle.cdf_at(psi)).max(0.0);
        // Where P falls to 0 (ψ = π) the power-law cells need a positive value.
        let offset = InverseCdf::new(
            floored_grid(phase, GLOW_OFFSET_MAX_RAD),
            |psi| tail(psi).max(f64::MIN_POSITIVE),
            PEAK_END_RAD,
        );
        GlowSampler { angle, offset }
    }

    /// The scattering angles `[lo, hi]` \[rad\] clipped to `[GLOW_FLOOR_RAD, π]`, ready for
    /// drawing `∝ p(θ)`; `None` where they hold none of the table.
    pub fn angle_range(&self, lo: f64, hi: f64) -> Option<AngleRange> {
        let (lo, hi) = (lo.max(GLOW_FLOOR_RAD), hi.min(PI));
        if hi.partial_cmp(&lo) != Some(Ordering::Greater) {
            return None;
        }
        let (cdf_lo, cdf_hi) = (self.angle.cdf_at(lo), self.angle.cdf_at(hi));
        (cdf_hi > cdf_lo).then_some(AngleRange { lo, hi, cdf_lo, cdf_hi })
    }

    /// A scattering angle θ \[rad\] in `range` drawn `∝ p(θ)` for `xi` in [0, 1).
    pub fn sample_angle(&self, range: &AngleRange, xi: f64) -> f64 {
        let target = range.cdf_lo + xi * (range.cdf_hi - range.cdf_lo);
        self.angle.sample(target).clamp(range.lo, range.hi)
    }

    /// The density per radian that [`sample_angle`](Self::sample_angle) on `range` draws
    /// `theta` with (0 outside).
    pub fn angle_density(&self, range: &AngleRange, theta: f64) -> f64 {
        if theta >= range.lo && theta <= range.hi {
            self.angle.density(theta) / (range.cdf_hi - range.cdf_lo)
        } else {
            0.0
        }
    }

    /// An angle ψ \[rad\] from a lamp's direction, in `[GLOW_FLOOR_RAD, GLOW_OFFSET_MAX_RAD]`,
    /// drawn `∝ P(ψ)` for `xi` in [0, 1).
    pub fn sample_offset(&self, xi: f64) -> f64 {
        self.offset.sample(xi)
    }

    /// The density per steradian of directions at the angle `psi` \[rad\] from a lamp's
    /// direction that [`sample_offset`](Self::sample_offset) with a uniform azimuth gives.
    pub fn offset_pdf(&self, psi: f64) -> f64 {
        let sin = psi.sin();
        if sin > 0.0 { self.offset.density(psi) / (2.0 * PI * sin) } else { 0.0 }
    }
}

/// A range of scattering angles and the glow table's CDF at its ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleRange {
    lo: f64,
    hi: f64,
    cdf_lo: f64,
    cdf_hi: f64,
}

/// Part `[a, b]` of a line `o + t v` and a point source off it (a lamp, or a photon's vertex
/// lighting the camera's line of sight): light from the source scattered at `t` back along
/// the line towards `o` turns by `θ(t) = atan2(off, foot − t)`, `foot` the source's foot on
/// the line and `off` its distance from it, and `dθ/dt = off / l²` with `l` the distance to
/// the source. Equiangular sampling (Kulla & Fajardo 2012) draws θ uniformly on `[θ(a), θ(b)]`,
/// the phase-weighted technique `∝ p(θ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngularInterval {
    foot: f64,
    off: f64,
    a: f64,
    b: f64,
    theta_a: f64,
    theta_b: f64,
    /// The angles as a glow range, once [`weighted`](Self::weighted) has looked them up.
    range: Option<AngleRange>,
}

impl AngularInterval {
    /// The interval `[a, b]` (`b` may be infinite) of the line from `origin` along the unit
    /// `direction`, seen from `source`; `None` where the source lies on the line or the
    /// interval is empty.
    pub fn new(origin: Vec3, direction: Vec3, source: Vec3, a: f64, b: f64) -> Option<Self> {
        let foot = (source - origin).dot(direction);
        let off = (origin + direction * foot - source).length();
        if off.is_nan() || off <= 1e-12 || b.partial_cmp(&a) != Some(Ordering::Greater) {
            return None;
        }
        let theta_b = if b.is_finite() { libm::atan2(off, foot - b) } else { PI };
        let theta_a = libm::atan2(off, foot - a);
        (theta_b > theta_a).then_some(AngularInterval { foot, off, a, b, theta_a, theta_b, range: None })
    }

    /// The part of the interval where the angle is at least `theta_min` \[rad\], if any.
    pub fn from_angle(self, theta_min: f64) -> Option<Self> {
        if theta_min <= self.theta_a {
            return Some(self);
        }
        if theta_min >= self.theta_b {
            return None;
        }
        let a = self.t_at(theta_min);
        Some(AngularInterval { a, theta_a: theta_min, range: None, ..self })
    }

    /// The scattering angle at `t` \[rad\].
    pub fn angle_at(&self, t: f64) -> f64 {
        libm::atan2(self.off, self.foot - t)
    }

    /// Where on the line the angle is `theta`, clamped to the interval \[m\].
    fn t_at(&self, theta: f64) -> f64 {
        let (sin, cos) = theta.sin_cos();
        (self.foot - self.off * cos / sin).clamp(self.a, self.b)
    }

    fn contains(&self, t: f64) -> bool {
        t >= self.a && t <= self.b
    }

    fn dtheta_dt(&self, t: f64) -> f64 {
        self.off / (self.off * self.off + (t - self.foot) * (t - self.foot))
    }

    /// An equiangular distance for `xi` in [0, 1).
    pub fn sample_uniform(&self, xi: f64) -> f64 {
        self.t_at(self.theta_a + (self.theta_b - self.theta_a) * xi)
    }

    /// The density per metre of [`sample_uniform`](Self::sample_uniform) at `t`.
    pub fn pdf_uniform(&self, t: f64) -> f64 {
        if self.contains(t) { self.dtheta_dt(t) / (self.theta_b - self.theta_a) } else { 0.0 }
    }

    /// The interval ready for phase-weighted sampling by `glow` (looks its angles up once).
    pub fn weighted(self, glow: &GlowSampler) -> Self {
        AngularInterval { range: glow.angle_range(self.theta_a, self.theta_b), ..self }
    }

    /// A phase-weighted distance for `xi` in [0, 1), or `None` where the interval's angles
    /// lie outside the glow tables (or [`weighted`](Self::weighted) was not called).
    pub fn sample_phase(&self, glow: &GlowSampler, xi: f64) -> Option<f64> {
        self.range.map(|range| self.t_at(glow.sample_angle(&range, xi)))
    }

    /// The density per metre of [`sample_phase`](Self::sample_phase) at `t`.
    pub fn pdf_phase(&self, glow: &GlowSampler, t: f64) -> f64 {
        match self.range {
            Some(range) if self.contains(t) => {
                glow.angle_density(&range, self.angle_at(t)) * self.dtheta_dt(t)
            }
            _ => 0.0,
        }
    }
}

/// The phase sampler's grid cut to `[GLOW_FLOOR_RAD, end]`, both ends included.
fn floored_grid(phase: &Phase, end: f64) -> Vec<f64> {
    let mut nodes = vec![GLOW_FLOOR_RAD];
    nodes.extend(
        grid(phase).into_iter().filter(|&t| t > GLOW_FLOOR_RAD * (1.0 + 1e-12) && t < end * (1.0 - 1e-12)),
    );
    nodes.push(end);
    nodes
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::phase::{HenyeyGreenstein, PetzoldWater, Tabulated};

    fn phases() -> Vec<Phase> {
        vec![
            Phase::from(HenyeyGreenstein::new(0.92).unwrap()),
            Phase::from(Tabulated::petzold(PetzoldWater::TurbidHarbor)),
        ]
    }

    /// `∫_lo^hi f` by the midpoint rule in ln θ.
    fn log_integral(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> f64 {
        let (a, b) = (lo.ln(), hi.ln());
        let h = (b - a) / n as f64;
        (0..n)
            .map(|i| {
                let t = (a + (i as f64 + 0.5) * h).exp();
                f(t) * t * h
            })
            .sum()
    }

    #[test]
    fn angle_density_is_the_phase_function_on_the_interval() {
        for phase in phases() {
            let g = GlowSampler::new(&phase);
            for (lo, hi) in [(1e-4, 0.05), (0.01, 2.5), (1e-6, 3.0)] {
                let norm = log_integral(|t| phase.value_at_angle(t), lo, hi, 200_000);
                let range = g.angle_range(lo, hi).unwrap();
                for theta in [lo * 1.5, (lo * hi).sqrt(), 0.9 * hi] {
                    let want = phase.value_at_angle(theta) / norm;
                    let got = g.angle_density(&range, theta);
                    assert!((got - want).abs() < 1e-3 * want, "{lo}..{hi} at {theta}: {got} vs {want}");
                }
                assert_eq!(g.angle_density(&range, 0.5 * lo), 0.0);
                for j in 0..100 {
                    let t = g.sample_angle(&range, j as f64 / 100.0);
                    assert!(t >= lo && t <= hi);
                }
            }
        }
    }

    #[test]
    fn phase_weighted_distances_leave_a_constant_weight() {
        // Without attenuation the light scattered once along the line is ∫ p(θ(t)) / l(t)² dt,
        // and drawing θ ∝ p(θ) leaves the weight f/pdf the same for every sample: the integral
        // itself, here against brute-force quadrature in t.
        for phase in phases() {
            let g = GlowSampler::new(&phase);
            let source = Vec3::new(0.05, 0.0, 2.0);
            for (a, b) in [(0.0, 1.9), (0.5, 6.0), (2.5, 40.0)] {
                let interval = AngularInterval::new(Vec3::ZERO, Vec3::Z, source, a, b).unwrap().weighted(&g);
                let f = |t: f64| {
                    let d = Vec3::new(0.0, 0.0, t) - source;
                    let theta = interval.angle_at(t);
                    let direct = d.normalize().dot(-Vec3::Z).clamp(-1.0, 1.0).acos();
                    assert!((theta - direct).abs() < 1e-9, "θ({t}) = {theta}, directly {direct}");
                    phase.value_at_angle(theta) / d.length_squared()
                };
                let n = 400_000;
                let h = (b - a) / n as f64;
                let quadrature: f64 = (0..n).map(|i| f(a + (i as f64 + 0.5) * h) * h).sum();
                for j in 0..50 {
                    let t = interval.sample_phase(&g, (j as f64 + 0.5) / 50.0).unwrap();
                    assert!(t >= a && t <= b);
                    let w = f(t) / interval.pdf_phase(&g, t);
                    assert!(
                        (w - quadrature).abs() < 2e-3 * quadrature,
                        "{a}..{b} at {t}: {w} vs {quadrature}"
                    );
                    let u = interval.sample_uniform((j as f64 + 0.5) / 50.0);
                    assert!(u >= a && u <= b && interval.pdf_uniform(u) > 0.0);
                }
            }
        }
    }

    #[test]
    fn offset_density_follows_the_tail_integral_of_the_phase_function() {
        for phase in phases() {
            let g = GlowSampler::new(&phase);
            let tail = |psi: f64| log_integral(|t| phase.value_at_angle(t), psi, PI, 20_000);
            let norm = log_integral(tail, GLOW_FLOOR_RAD, GLOW_OFFSET_MAX_RAD, 400);
            for psi in [1e-5, 1e-3, 0.05, 0.4] {
                let want = tail(psi) / norm / (2.0 * PI * psi.sin());
                let got = g.offset_pdf(psi);
                assert!((got - want).abs() < 3e-3 * want, "ψ {psi}: {got} vs {want}");
            }
        }
    }
}
