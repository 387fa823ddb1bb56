//! Path luminance along a line of sight (paper Eq. 6, docs/model.md §6).
//!
//! ```text
//! dL(s)   = Σ_i E_src_i(l_i(s)) · β(θ_i(s)) · exp(−c s) ds
//! L(a, b) = ∫_a^b dL
//! ```
//!
//! `P(s) = s v` is a volume element on the line of sight from the camera, `l_i = |P − p_i|`,
//! and `θ_i` is the angle between the light's direction of travel `(P − p_i) / l_i` and the
//! direction back to the camera `−v`.
//!
//! Departs from the paper: the printed Eq. 6 carries `I / l²` on the direct term only and an
//! extra `1 / l` on the scattered one; the project uses the same `E_src` as Eq. 3 for both,
//! which is what Duntley's formula says and keeps Eq. 3 and Eq. 6 consistent (docs/model.md §6).
//!
//! The top-hat cones make the integrand jump where the line of sight enters or leaves a beam,
//! and the hemisphere of spread light ends at the plane through the source; a tabulated phase
//! function has a kink at every tabulated angle. The integral is split at all those points and
//! at the point of closest approach to each source (a peak), and each smooth piece is
//! integrated adaptively. Beyond the last split point the line of sight
//! runs to infinity (or to a backdrop); that tail is integrated after the substitution
//! `s = s_last − ln(u) / λ`, `u ∈ (0, 1]`, which makes the exponential decay a finite interval.

use std::sync::atomic::{AtomicBool, Ordering};

use smallvec::SmallVec;
use uwllf_optics::{Phase, Ray, UnitVec3, Water};

use crate::beam_spread::Beam;
use crate::multiple::WallPath;
use crate::per_level::PerLevel;
use crate::quadrature;

/// Unused by the fixed rule of the shadow; a bare line of sight's nominal accuracy.
const DEFAULT_SHADOW_TOL: f64 = 1e-4;

/// Simpson steps of the target's shadow (even).
const SHADOW_STEPS: usize = 16;

/// Longest piece [m] of [`LineOfSight::cumulative_at`]'s fixed rule: a few centimetres, below
/// the scale on which a lamp's light changes away from the cuts (its cone's edges, its closest
/// approach, the phase table's angles).
pub const FIXED_PIECE_M: f64 = 0.05;

/// `∫_a^b f` by 4-point Gauss–Legendre on equal pieces of at most [`FIXED_PIECE_M`].
fn gauss_legendre4_pieces(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    if b <= a {
        return 0.0;
    }
    let n = ((b - a) / FIXED_PIECE_M).ceil().max(1.0);
    let h = (b - a) / n;
    (0..n as usize).map(|i| quadrature::gauss_legendre4(f, a + i as f64 * h, a + (i + 1) as f64 * h)).sum()
}

/// One step of the target shadow's rule ([`LineOfSight::target_shadow`]): the distance from
/// the camera \[m\], the target's angular radius \[rad\], the share of the target's light that
/// crosses the gap, and the rule's weight with the attenuation back to the camera.
#[derive(Debug, Clone, Copy, Default)]
struct Step {
    s: f64,
    cap: f64,
    beyond: f64,
    weight: f64,
}

/// The integrand and its split points along one line of sight from the camera.
#[derive(Debug)]
pub struct LineOfSight<'a> {
    beams: &'a [Beam],
    water: &'a Water,
    direction: UnitVec3,
    /// Sorted split points \[m\], all positive.
    cuts: SmallVec<[f64; 64]>,
    /// Where the line of sight ends: a backdrop \[m\], or `None` for open water.
    end_m: Option<f64>,
    rel_tol: f64,
    /// Set when an integral stopped at the quadrature's budget before meeting `rel_tol`.
    budget_reached: AtomicBool,
    /// A pool's walls' light along this line (docs/multiple-scattering.md §5), added to every
    /// integral.
    walls: Option<WallPath>,
}

impl Clone for LineOfSight<'_> {
    fn clone(&self) -> Self {
        LineOfSight {
            beams: self.beams,
            water: self.water,
            direction: self.direction,
            cuts: self.cuts.clone(),
            end_m: self.end_m,
            rel_tol: self.rel_tol,
            budget_reached: AtomicBool::new(self.budget_reached()),
            walls: self.walls.clone(),
        }
    }
}

impl<'a> LineOfSight<'a> {
    /// The line of sight from the camera along `direction`, lit by `beams`, ending at `end_m`
    /// (a backdrop) or running to infinity. `rel_tol` is the relative accuracy of each
    /// integral.
    pub fn new(
        beams: &'a [Beam],
        water: &'a Water,
        direction: UnitVec3,
        end_m: Option<f64>,
        rel_tol: f64,
    ) -> Self {
        let ray = Ray { origin: uwllf_optics::Vec3::ZERO, direction };
        let mut cuts: SmallVec<[f64; 64]> = SmallVec::new();
        let table = match water.phase() {
            Phase::Tabulated(t) => t.angles_deg(),
            _ => &[],
        };
        for beam in beams {
            beam.cone.crossings(&ray, |s| cuts.push(s));
            let closest = ray.closest_approach(beam.position_m);
            if closest > 0.0 {
                cuts.push(closest);
            }
            // A table is interpolated piecewise, so p(θ) has a kink at every tabulated angle.
            // Along the line the scattering angle grows monotonically: with q the distance to
            // the closest approach and d the miss distance, cos θ(s) = −(s − q) / √((s − q)² + d²),
            // so θ(s) = θ_k at s = q − d · cot θ_k. Cutting there leaves smooth pieces.
            let d = ray.distance_to_line(beam.position_m);
            if d > 0.0 {
                for &deg in table.iter().filter(|&&a| a < 180.0) {
                    let s = closest - d / deg.to_radians().tan();
                    if s > 0.0 && s.is_finite() {
                        cuts.push(s);
                    }
                }
            }
        }
        if let Some(end) = end_m {
            cuts.retain(|s| *s < end);
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        LineOfSight {
            beams,
            water,
            direction,
            cuts,
            end_m,
            rel_tol,
            budget_reached: AtomicBool::new(false),
            walls: None,
        }
    }

    /// The same line of sight with a pool's walls' light along it ([`WallPath`]).
    pub fn with_walls(self, walls: WallPath) -> Self {
        LineOfSight { walls: Some(walls), ..self }
    }

    /// The walls' part of `L(a, b)` (zero without walls).
    fn walls_between(&self, a: f64, b: f64) -> PerLevel {
        self.walls.as_ref().map_or(PerLevel::ZERO, |w| w.luminance(a, b))
    }

    /// Whether any integral along this line of sight so far stopped at the quadrature's
    /// budget ([`quadrature::MAX_RULES`]) before meeting its tolerance.
    pub fn budget_reached(&self) -> bool {
        self.budget_reached.load(Ordering::Relaxed)
    }

    /// The integral's value, noting a budget reached.
    fn noted(&self, i: quadrature::Integral) -> PerLevel {
        if i.budget_reached {
            self.budget_reached.store(true, Ordering::Relaxed);
        }
        i.value
    }

    /// The line of sight without its split points: enough for [`LineOfSight::target_shadow`],
    /// which integrates by a fixed rule.
    pub fn bare(beams: &'a [Beam], water: &'a Water, direction: UnitVec3) -> Self {
        LineOfSight {
            beams,
            water,
            direction,
            cuts: SmallVec::new(),
            end_m: None,
            rel_tol: DEFAULT_SHADOW_TOL,
            budget_reached: AtomicBool::new(false),
            walls: None,
        }
    }

    /// The split points \[m\].
    pub fn cuts(&self) -> &[f64] {
        &self.cuts
    }

    /// The distance \[m\] from the line of sight to the nearest source (0 when it passes
    /// through one, where the path luminance diverges).
    pub fn clearance_m(&self) -> f64 {
        let ray = Ray { origin: uwllf_optics::Vec3::ZERO, direction: self.direction };
        self.beams.iter().map(|b| ray.distance_to(b.position_m)).fold(f64::INFINITY, f64::min)
    }

    /// `dL/ds` per level [cd/m³] at distance `s` \[m\] (Eq. 6 integrand).
    #[inline]
    pub fn integrand(&self, s: f64) -> PerLevel {
        let v = self.direction.get();
        let p = v * s;
        let mut out = PerLevel::ZERO;
        let attenuation = (-self.water.c_per_m() * s).exp();
        for beam in self.beams {
            let d = p - beam.position_m;
            let l = d.length();
            if l == 0.0 {
                continue;
            }
            let e = beam.irradiance_at(d, l);
            // cos θ between the light's travel d / l and the way back to the camera −v.
            let cos_theta = -d.dot(v) / l;
            let mut dl = if e > 0.0 { e * self.water.volume_scattering(cos_theta) } else { 0.0 };
            if let Some(m) = &beam.multiple {
                // The lamp's scattered light, scattered once more towards the camera
                // (docs/multiple-scattering.md §3).
                dl += beam.intensity_cd * m.emission_per_cd(d, l, -v);
            }
            if dl != 0.0 {
                out.add_to(beam.level, dl * attenuation);
            }
        }
        out
    }

    /// `L(a, b)` per level [cd/m²], split at every cut inside `(a, b)`; `b` may be infinite
    /// (it is then clipped to the backdrop, if any).
    pub fn luminance(&self, a: f64, b: f64) -> PerLevel {
        self.luminance_after(0.0, a, b)
    }

    /// Where an integral asked to end at `b` ends: at the backdrop, if any, before it; and on
    /// the open line, past 40/c beyond the last cut, at infinity (the rest adds less than
    /// e^{-40} of what came before: such a range is integrated as the open line, never over a
    /// span of 1e200 m).
    fn end_of(&self, b: f64) -> f64 {
        match self.end_m {
            Some(end) => b.min(end),
            None if b > self.cuts.last().copied().unwrap_or(0.0) + 40.0 / self.water.c_per_m() => {
                f64::INFINITY
            }
            None => b,
        }
    }

    /// The first Gauss–Kronrod rule of `L(a, b)` and its error estimate, where the span is
    /// finite, ends before any backdrop and holds no cut (else `None`): what
    /// [`LineOfSight::luminance_after`] begins with. The pieces of a sum can so be ruled once,
    /// at the same time, and each finished ([`LineOfSight::finish_after`]) when the sum in front
    /// of it is known.
    pub fn first_rule(&self, a: f64, b: f64) -> Option<(PerLevel, f64)> {
        if b.partial_cmp(&a) != Some(std::cmp::Ordering::Greater)
            || !b.is_finite()
            || self.end_of(b) != b
            || !self.water.scatters()
        {
            return None;
        }
        if self.cuts.iter().any(|&c| c > a && c < b) {
            return None;
        }
        let (rule, error) = quadrature::gauss_kronrod_15(&|s: f64| self.integrand(s), a, b);
        Some((rule + self.walls_between(a, b), error))
    }

    /// [`LineOfSight::luminance_after`] from the span's [`LineOfSight::first_rule`]: the rule
    /// itself where it meets the tolerance, as `luminance_after` would take it, else the whole
    /// integral.
    pub fn finish_after(&self, before: f64, a: f64, b: f64, (first, error): (PerLevel, f64)) -> PerLevel {
        if error <= quadrature::tolerance(&first, self.rel_tol, self.rel_tol * before) {
            first
        } else {
            self.luminance_after(before, a, b)
        }
    }

    /// `L(a, b)` as the next piece of a sum whose pieces so far come to `before` [cd/m²]
    /// (`L(0, a)`, when a line is integrated piece by piece): each piece then needs no more
    /// absolute accuracy than the tolerance of the whole sum, so a piece far smaller than what
    /// lies in front of it costs one rule.
    pub fn luminance_after(&self, before: f64, a: f64, b: f64) -> PerLevel {
        let b = self.end_of(b);
        if b.partial_cmp(&a) != Some(std::cmp::Ordering::Greater) || !self.water.scatters() {
            return PerLevel::ZERO;
        }
        let f = |s: f64| self.integrand(s);
        let mut total = self.walls_between(a, b);
        let mut lo = a;
        // The integrand is non-negative, so a piece needs no more absolute accuracy than
        // rel_tol of the sum so far: far pieces, orders of magnitude smaller, cost one rule.
        let floor = |t: &PerLevel| self.rel_tol * (before + t.total());
        for &cut in self.cuts.iter().filter(|&&c| c > a && c < b) {
            total += self.noted(quadrature::integrate(&f, lo, cut, self.rel_tol, floor(&total)));
            lo = cut;
        }
        if b.is_finite() {
            total += self.noted(quadrature::integrate(&f, lo, b, self.rel_tol, floor(&total)));
        } else {
            total += self.tail(lo, floor(&total));
        }
        total
    }

    /// Under the multiple-scattering model, the part of `L(0, r0)` that the target at `r0` \[m\]
    /// blocks: at each point in front of it, the part of the lamps' scattered light arriving
    /// from within the target's angular radius `β = atan(R / (r0 − s))` that crossed the
    /// target's plane, scattered towards the camera. That part is the light arriving at the
    /// target's centre from within `β` (in the water without the target) carried over the gap
    /// by the transmittance `T(r0 − s, β)` of light leaving the target
    /// ([`crate::multiple::TargetReturn::beyond`]), and at most all that arrives at the point
    /// from within `β` (docs/multiple-scattering.md §3). Zero under Duntley's model.
    pub fn target_shadow(&self, r0: f64, target: &crate::multiple::TargetReturn) -> PerLevel {
        if !self.beams.iter().any(|b| b.multiple.is_some()) || !self.water.scatters() {
            return PerLevel::ZERO;
        }
        let v = self.direction.get();
        let c = self.water.c_per_m();
        let radius_m = target.radius_m();
        // The blocked share is concentrated near the target: integrate in u = ln(r0 − s), where
        // it is smooth, by Simpson's rule from a hundredth of the radius (the rest is ∝ gap²).
        let (lo, hi) = ((0.01 * radius_m).min(0.5 * r0).ln(), r0.ln());
        let n = SHADOW_STEPS;
        let h = (hi - lo) / n as f64;
        // What the steps share between lamps: each step's gap, the target's angular radius
        // there, the share of its light that crosses the gap, and Simpson's weight times the
        // Jacobian and the way back to the camera.
        let mut steps = [Step::default(); SHADOW_STEPS + 1];
        for (i, step) in steps.iter_mut().enumerate() {
            let gap = (lo + i as f64 * h).exp();
            let s = r0 - gap;
            let simpson = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            *step = Step {
                s,
                cap: (radius_m / gap).atan(),
                beyond: target.beyond(gap),
                weight: simpson * gap * (-c * s).exp(),
            };
        }
        let mut total = PerLevel::ZERO;
        for beam in self.beams {
            let Some(m) = &beam.multiple else { continue };
            // The lamp's light at the target's centre in the water without it: what arrives
            // there from beyond its plane, read at every angular radius below.
            let centre = v * r0 - beam.position_m;
            let at_lamp = centre.length();
            // A target centred on the lamp itself: no direction from the lamp to read.
            if at_lamp == 0.0 {
                continue;
            }
            let Some(at_target) = m.cap_radiances(centre, at_lamp, -v) else { continue };
            let mut sum = 0.0;
            for step in &steps {
                let d = v * step.s - beam.position_m;
                let l = d.length();
                if l == 0.0 {
                    continue;
                }
                // The light arriving here from within the cap that crossed the target's plane:
                // what arrives at the target's centre from beyond it, carried over the gap by
                // `T`, and never more than all that arrives here from within the cap.
                let here = m.emission_within_per_cd(d, l, -v, step.cap);
                let through = step.beyond * at_target.emission_within_per_cd(step.cap);
                sum += step.weight * here.min(through);
            }
            total.add_to(beam.level, beam.intensity_cd * sum);
        }
        total = total * (h / 3.0);
        total
    }

    /// `L(0, r2)`: the background, the whole line of sight to its end.
    pub fn background(&self) -> PerLevel {
        self.luminance(0.0, f64::INFINITY)
    }

    /// `L(0, r)` summed over levels at each of the increasing `radii` \[m\] (NaN from the
    /// line's end on), with `L(0, ∞)` summed likewise: what a field's shared rays need
    /// (docs/model.md §6). Between the radii and the cuts the integrand is smooth and the
    /// pieces short, so each piece (split to at most [`FIXED_PIECE_M`]) takes one 4-point
    /// Gauss–Legendre rule, a quarter of the adaptive rule's evaluations; past the last radius
    /// the line is integrated by the adaptive rule ([`LineOfSight::luminance_after`]).
    pub fn cumulative_at(&self, radii: &[f64]) -> (Vec<f64>, f64) {
        let end = self.end_of(f64::INFINITY);
        if !self.water.scatters() {
            let zero = |r: f64| if r < end { 0.0 } else { f64::NAN };
            return (radii.iter().map(|&r| zero(r)).collect(), 0.0);
        }
        let f = |s: f64| self.integrand(s).total();
        let mut cuts = self.cuts.iter().copied().peekable();
        let (mut acc, mut prev) = (0.0, 0.0);
        let path = radii
            .iter()
            .map(|&r| {
                if r >= end {
                    return f64::NAN;
                }
                let mut lo = prev;
                while let Some(cut) = cuts.next_if(|&c| c < r) {
                    if cut > lo {
                        acc += gauss_legendre4_pieces(&f, lo, cut);
                        lo = cut;
                    }
                }
                acc += gauss_legendre4_pieces(&f, lo, r) + self.walls_between(prev, r).total();
                prev = r;
                acc
            })
            .collect();
        // `prev` is below the end: the rest of the line, to the end or to infinity.
        let background = acc + self.luminance_after(acc, prev, f64::INFINITY).total();
        (path, background)
    }

    /// `∫_{s0}^{∞} dL` by the substitution `s = s0 − ln(u) / λ`, `ds = du / (λ u)`, with `λ`
    /// the slowest decay of the integrand (`c + min(k, c)`), which leaves a bounded integrand
    /// on `u ∈ (0, 1]`. The Kronrod nodes are interior, so `u = 0` (`s = ∞`) is never met.
    fn tail(&self, s0: f64, abs_floor: f64) -> PerLevel {
        let lambda = self.water.c_per_m() + self.water.k_per_m().min(self.water.c_per_m());
        let g = |u: f64| {
            let s = s0 - u.ln() / lambda;
            self.integrand(s) * (1.0 / (lambda * u))
        };
        self.noted(quadrature::integrate(&g, 0.0, 1.0, self.rel_tol, abs_floor))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam_spread::Spread;
    use uwllf_optics::paper;

    fn paper() -> (Vec<Beam>, Water) {
        let water = paper::water(paper::ALBEDO);
        let s = paper::source(paper::PHI_A_RAD, paper::I_A_CD);
        (vec![Beam::new(&s, &water, 0.04, Spread::Hemisphere)], water)
    }

    /// Midpoint rule with `n` cells: the brute-force reference of docs/model.md §6.
    fn midpoint(los: &LineOfSight, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        (0..n).map(|i| los.integrand(a + (i as f64 + 0.5) * h).total()).sum::<f64>() * h
    }

    #[test]
    fn a_rays_fixed_rule_follows_the_adaptive_one() {
        // On the axis (through the cone's edges) and across it beside the lamp, with and
        // without a backdrop; radii 2 cm apart as a 512-row field's, and 1 m apart.
        let (beams, water) = paper();
        let across = UnitVec3::new("dir", uwllf_optics::Vec3::new(0.6, 0.0, 0.8)).unwrap();
        for (direction, end) in [(UnitVec3::Z, None), (across, None), (UnitVec3::Z, Some(6.0))] {
            let los = LineOfSight::new(&beams, &water, direction, end, 1e-10);
            for step in [0.02, 1.0] {
                let radii: Vec<f64> = (0..(10.0 / step) as usize).map(|j| 0.1 + j as f64 * step).collect();
                let (path, background) = los.cumulative_at(&radii);
                let want = los.background().total();
                assert!(
                    (background / want - 1.0).abs() < 1e-6,
                    "{direction:?} {end:?}: {background} vs {want}"
                );
                for (&r, &p) in radii.iter().zip(&path) {
                    if end.is_some_and(|e| r >= e) {
                        assert!(p.is_nan(), "past the end at {r} m: {p}");
                    } else {
                        let want = los.luminance(0.0, r).total();
                        assert!((p - want).abs() < 1e-6 * want, "{direction:?} at {r} m: {p} vs {want}");
                    }
                }
            }
        }
    }

    #[test]
    fn split_integral_matches_brute_force() {
        let (beams, water) = paper();
        let los = LineOfSight::new(&beams, &water, UnitVec3::Z, None, 1e-10);
        assert!(los.cuts().len() >= 2, "{:?}", los.cuts());
        for (a, b) in [(0.0, 5.10), (0.0, 3.0), (4.0, 12.0)] {
            let fast = los.luminance(a, b).total();
            let slow = midpoint(&los, a, b, 2_000_000);
            assert!((fast / slow - 1.0).abs() < 1e-6, "[{a}, {b}]: {fast} vs {slow}");
        }
    }

    #[test]
    fn pieces_finished_with_the_path_in_front_sum_to_the_whole_line() {
        let (beams, water) = paper();
        let los = LineOfSight::new(&beams, &water, UnitVec3::Z, None, 1e-6);
        let whole = los.luminance(0.0, 8.0).total();
        // 1 cm pieces as the detection scan takes them; those with a cut in them are whole.
        let (mut sum, mut ruled) = (0.0, 0);
        for k in 0..800 {
            let (a, b) = (k as f64 * 0.01, (k + 1) as f64 * 0.01);
            sum += match los.first_rule(a, b) {
                Some(rule) => {
                    ruled += 1;
                    los.finish_after(sum, a, b, rule).total()
                }
                None => {
                    assert!(los.cuts().iter().any(|&c| c > a && c < b), "[{a}, {b}] has no cut");
                    los.luminance(a, b).total()
                }
            };
        }
        assert!(ruled >= 700, "{ruled} of 800 pieces ruled");
        assert!((sum / whole - 1.0).abs() < 1e-5, "{sum} vs {whole}");
        // A span past the backdrop, or open-ended, has no first rule.
        let walled = LineOfSight::new(&beams, &water, UnitVec3::Z, Some(6.0), 1e-6);
        assert!(walled.first_rule(5.9, 6.1).is_none() && los.first_rule(7.0, f64::INFINITY).is_none());
    }

    #[test]
    fn tail_matches_a_long_finite_integral() {
        let (beams, water) = paper();
        let los = LineOfSight::new(&beams, &water, UnitVec3::Z, None, 1e-10);
        let open = los.background().total();
        // By 40 m the integrand is below e^{−(c+k)·40} ≈ 1e−33 of its start.
        let finite = los.luminance(0.0, 40.0).total();
        assert!((open / finite - 1.0).abs() < 1e-9, "{open} vs {finite}");
    }

    #[test]
    fn backdrop_ends_the_line() {
        let (beams, water) = paper();
        let open = LineOfSight::new(&beams, &water, UnitVec3::Z, None, 1e-10);
        let walled = LineOfSight::new(&beams, &water, UnitVec3::Z, Some(6.0), 1e-10);
        let a = walled.background().total();
        let b = open.luminance(0.0, 6.0).total();
        assert!((a / b - 1.0).abs() < 1e-9);
    }
}
