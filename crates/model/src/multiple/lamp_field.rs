//! One lamp's scattered light in the multiple-scattering model (docs/multiple-scattering.md §3).
//!
//! A lamp of intensity `I` into a top-hat cone of half-angle `α` is a bundle of pencils, one
//! per direction `ω₀` inside the cone, each of power `I dω₀`. Its scattered light at a point at
//! optical distance `τ` and angle `ψ` from the aim is the pencil's ([`PencilField`]) summed
//! over the cone:
//!
//! ```text
//! j_lamp(τ, ψ, χ) = I ∫_cone j(τ, ψ'(ω₀), χ) dω₀ = I ∫ j(τ, ψ', χ) · 2π sin ψ' · a(ψ', ψ, α) dψ'
//! ```
//!
//! with `ψ'` the angle between the point's direction and `ω₀` (the angle `χ` to the radial
//! direction does not depend on `ω₀`) and `a` the share of the circle at `ψ'` about the point's
//! direction that lies inside the cone (spherical trigonometry, [`cap_share`]). The azimuth does
//! depend on `ω₀`: each pencil's table is in the frame of its own plane through `r̂`, turned by
//! the angle `β` of `ω₀` about `r̂` from the plane through the aim, so a cell's share is the
//! pencil's field averaged over `φ − β` along the arc `|β| ≤ π a` (`super::azimuth`). The sum is
//! done once per lamp for every cell; a point interpolates in `(ln τ, ψ, χ, φ)`.
//! Physical units: the tables are per unit power in optical units, so the emission at a
//! point is `c³ j` \[cd/m³ per cd of the lamp\] and the planar irradiance `c² e` \[lx/cd\].

use std::sync::{Arc, OnceLock};

use uwllf_optics::{Cone, Vec3};

use super::azimuth::{Azimuthal, CellWeight, Quantity, add_arc};
use super::forward_share::ForwardShare;
use super::green::{
    CHI_NODES, PHI_NODES, PLANAR_CHI_NODES, PencilField, SHADOW_CAPS_RAD, TAU_CELLS, chi_node_rad,
    phi_node_rad, planar_chi_node_rad,
};

/// Sub-angles per pencil cell in the sum over the cone, over the part of the cell that the
/// cone reaches.
const SUBSTEPS: usize = 8;
/// Extra angles about the cone's edge in the lamp's table, over `[0, 2α]`.
const EDGE_NODES: usize = 12;
/// Bins of `[0, π]` in the index that finds a point's angle in the table.
const PSI_BINS: usize = 4096;

/// A lamp's scattered light, tabulated over `(τ, ψ, χ, φ)` (see the module docs).
///
/// The table is made cell by cell on first use: a design sweep that evaluates each lamp on
/// one line of sight reads a few hundred of its 3 000 `(τ, ψ)` cells, and every cell, made
/// whenever, holds the same numbers (the sum over the cone is the same arithmetic in the
/// same order).
pub struct LampField {
    cone: Cone,
    c: f64,
    /// The cone's half-angle \[rad\].
    alpha: f64,
    pencil: Arc<PencilField>,
    /// `ln τ` of each radial cell's centre.
    ln_tau: Vec<f64>,
    /// Angles from the aim of the table \[rad\], increasing.
    psi_rad: Vec<f64>,
    /// `psi_index[b]`: the last angle of the table at or below bin `b`'s start (bins of
    /// `π / PSI_BINS`), where the search for a point's angle begins.
    psi_index: Vec<u16>,
    /// The cone's weights on the pencil's cells, per angle of the table (made on first use).
    weights: Vec<OnceLock<Vec<(usize, CellWeight)>>>,
    /// Cell `(i, j)` at `[i · ψ + j]`, per unit intensity in optical units (made on first use):
    /// the emission, the planar irradiance and the emission of light scattered by less than
    /// each of `SHADOW_CAPS_RAD`, for every direction node.
    cells: Vec<OnceLock<Box<Azimuthal>>>,
    /// The last radial cell's outer edge (optical units): nothing is tabulated beyond.
    max_tau: f64,
}

impl std::fmt::Debug for LampField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LampField")
            .field("cone", &self.cone)
            .field("c", &self.c)
            .field("alpha", &self.alpha)
            .field("angles", &self.psi_rad.len())
            .finish_non_exhaustive()
    }
}

impl PartialEq for LampField {
    /// The same lamp in the same water: the tables are a function of these.
    fn eq(&self, other: &Self) -> bool {
        self.cone == other.cone
            && self.c == other.c
            && self.alpha == other.alpha
            && (Arc::ptr_eq(&self.pencil, &other.pencil) || self.pencil == other.pencil)
    }
}

impl LampField {
    /// The scattered light of a lamp of cone `cone` (divergence `divergence_rad`) in water of
    /// attenuation `c_per_m`, from its water's pencil table.
    pub fn new(cone: Cone, divergence_rad: f64, c_per_m: f64, pencil: &Arc<PencilField>) -> Self {
        let alpha = 0.5 * divergence_rad;
        let edges = pencil.psi_edges();
        let mut psi_rad: Vec<f64> = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        psi_rad.push(0.0);
        psi_rad.extend((1..=EDGE_NODES).map(|m| 2.0 * alpha * m as f64 / EDGE_NODES as f64));
        psi_rad.sort_by(f64::total_cmp);
        psi_rad.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        let psi_index = (0..PSI_BINS)
            .map(|b| {
                let start = std::f64::consts::PI * b as f64 / PSI_BINS as f64;
                psi_rad.partition_point(|&v| v <= start).saturating_sub(1) as u16
            })
            .collect();
        let tau = pencil.tau_edges();
        let ln_tau = tau.windows(2).map(|w| (0.5 * (w[0] + w[1])).ln()).collect();
        let max_tau = tau[tau.len() - 1];
        let n_psi = psi_rad.len();
        LampField {
            cone,
            c: c_per_m,
            alpha,
            pencil: pencil.clone(),
            ln_tau,
            psi_index,
            weights: (0..n_psi).map(|_| OnceLock::new()).collect(),
            cells: (0..TAU_CELLS * n_psi).map(|_| OnceLock::new()).collect(),
            psi_rad,
            max_tau,
        }
    }

    /// The cone's weight on each pencil cell at the table's angle `j`: a map from the pencil's
    /// azimuth nodes to the lamp's (the pencils of one cell lie on an arc about r̂, each with
    /// its own plane through r̂, so the lamp's field at azimuth φ is the pencil's averaged over
    /// φ − β along the arc).
    fn weights(&self, j: usize) -> &[(usize, CellWeight)] {
        self.weights[j].get_or_init(|| {
            let (psi, alpha) = (self.psi_rad[j], self.alpha);
            // About the point's direction, the circles of angle ψ' below `α − ψ` lie wholly in
            // the cone and those between `|ψ − α|` and `ψ + α` partly; elsewhere none of the
            // cone. The partial band is integrated over `ψ' = mid + half · sin t`, uniform in
            // `t`: the share falls to 0 (or rises to 1) as a square root at the band's ends,
            // which the substitution makes smooth, and the substeps cover the band and not the
            // whole cell, however narrow the cone (docs/multiple-scattering.md §3).
            let whole_below = (alpha - psi).max(0.0);
            let (band_lo, band_hi) = ((psi - alpha).abs(), (psi + alpha).min(std::f64::consts::PI));
            let (mid, half) = (0.5 * (band_lo + band_hi), 0.5 * (band_hi - band_lo));
            let t_of = |x: f64| ((x - mid) / half).clamp(-1.0, 1.0).asin();
            self.pencil
                .psi_edges()
                .windows(2)
                .enumerate()
                .filter_map(|(j, cell)| {
                    let mut full = match (cell[0], cell[1].min(whole_below)) {
                        (lo, hi) if hi > lo => lo.cos() - hi.cos(),
                        _ => 0.0,
                    };
                    let (mut map, mut partial) = ([[0.0; PHI_NODES]; PHI_NODES], false);
                    let (lo, hi) = (cell[0].max(band_lo), cell[1].min(band_hi));
                    if hi > lo && half > 0.0 {
                        let (t0, t1) = (t_of(lo), t_of(hi));
                        let dt = (t1 - t0) / SUBSTEPS as f64;
                        for s in 0..SUBSTEPS {
                            let t = t0 + (s as f64 + 0.5) * dt;
                            let p = mid + half * t.sin();
                            let w = p.sin() * half * t.cos() * dt;
                            let share = cap_share(p, psi, alpha);
                            if share >= 1.0 {
                                full += w;
                            } else if share > 0.0 {
                                add_arc(&mut map, w, std::f64::consts::PI * share);
                                partial = true;
                            }
                        }
                    }
                    match (partial, full > 0.0) {
                        (false, false) => None,
                        (false, true) => Some((j, CellWeight::Circle(full))),
                        (true, _) => {
                            if full > 0.0 {
                                add_arc(&mut map, full, std::f64::consts::PI);
                            }
                            Some((j, CellWeight::arc(&map)))
                        }
                    }
                })
                .collect()
        })
    }

    /// The lamp's cell `(i, j)`: the pencil's cells of radius `i` summed with the cone's weights
    /// at angle `j`.
    #[inline]
    fn cell(&self, i: usize, j: usize) -> &Azimuthal {
        self.cells[i * self.psi_rad.len() + j].get_or_init(|| {
            let mut lamp = Box::new(Azimuthal::ZERO);
            for (jp, weight) in self.weights(j) {
                weight.add(self.pencil.azimuthal(i, *jp), &mut lamp);
            }
            lamp
        })
    }

    /// Scattered light's emission towards `out` \[cd/m³ per cd\] at `d = Q − lamp`, `l = |d|`:
    /// the in-scatter radiance per unit length, per unit intensity of the lamp.
    #[inline]
    pub fn emission_per_cd(&self, d: Vec3, l: f64, out: Vec3) -> f64 {
        let c = self.c;
        c * c * c * self.lookup(Quantity::Emission, d, l, out)
    }

    /// The part of [`LampField::emission_per_cd`] \[cd/m³ per cd\] from light scattered by
    /// less than `cap_rad`: the light that arrives from within `cap_rad` of `out` and that a
    /// surface there would block. The table holds it at three caps; at any other angle it is
    /// the caps' mean radiance, `E_k / F̄_k` (the emission within a cap over the water's share
    /// of scattering within it, constant below the first cap and linear in the angle between
    /// caps, the whole emission at π), times the share `F(β)` within `cap_rad`
    /// ([`super::forward_share`]): a forward peak puts most of the blocked light within a few
    /// degrees, where a share linear in the angle would miss it.
    pub fn emission_within_per_cd(&self, d: Vec3, l: f64, out: Vec3, cap_rad: f64) -> f64 {
        if cap_rad <= 0.0 {
            return 0.0;
        }
        let Some(at) = self.locate(d, l, out) else { return 0.0 };
        let c3 = self.c * self.c * self.c;
        // Only the caps the angle falls between, and the whole emission, are read.
        c3 * within_cap(cap_rad, self.pencil.forward_share(), |k| self.cap_radiance(k, &at))
    }

    /// `E_k / F̄_k` of cap `k` at `at` (the whole emission for `k = 3`, the cap of π).
    fn cap_radiance(&self, k: usize, at: &Located) -> f64 {
        match k {
            3 => self.read(Quantity::Emission, at),
            k => {
                let f = self.pencil.forward_share().tallied_at_cap(k);
                if f > 0.0 { self.read(Quantity::Shadow(k), at) / f } else { 0.0 }
            }
        }
    }

    /// The caps' mean radiances at `d`, `l` towards `out`, read once for
    /// [`CapRadiances::emission_within_per_cd`] at as many caps as needed (the target's shadow
    /// reads the light at the target's centre at every angular radius of its integral).
    pub fn cap_radiances(&self, d: Vec3, l: f64, out: Vec3) -> Option<CapRadiances<'_>> {
        let at = self.locate(d, l, out)?;
        let c = self.c;
        Some(CapRadiances {
            radiance: [0, 1, 2, 3].map(|k| self.cap_radiance(k, &at)),
            c3: c * c * c,
            share: self.pencil.forward_share(),
        })
    }

    /// Scattered light's irradiance \[lx/cd\] on a surface at `d`, `l` facing `normal` (a unit
    /// vector into the water it faces).
    #[inline]
    pub fn planar_per_cd(&self, d: Vec3, l: f64, normal: Vec3) -> f64 {
        self.c * self.c * self.lookup(Quantity::Planar, d, l, normal)
    }

    /// Interpolates `quantity` at `(d, l, towards)`.
    #[inline]
    fn lookup(&self, quantity: Quantity, d: Vec3, l: f64, towards: Vec3) -> f64 {
        self.locate(d, l, towards).map_or(0.0, |at| self.read(quantity, &at))
    }

    /// Where `(d, l, towards)` falls in the tables (`None` beyond the last radial cell).
    #[inline]
    fn locate(&self, d: Vec3, l: f64, towards: Vec3) -> Option<Located> {
        let tau = self.c * l;
        if tau >= self.max_tau {
            return None;
        }
        let (i, fi) = bracket_geometric(&self.ln_tau, tau.ln());
        let axis = self.cone.axis.get();
        let r = d * (1.0 / l);
        let cos_psi = r.dot(axis);
        // libm's acos and atan2 (musl's): within an ulp of the platform's, in half its time;
        // a field point makes some 70 of these look-ups (BENCHMARKS.md).
        let (j, fj) = self.bracket_psi(libm::acos(cos_psi.clamp(-1.0, 1.0)));
        // The direction in the frame of r̂ and the plane through the aim (as the pencil's); the
        // azimuth's atan2 needs that plane's normal only up to a positive factor.
        let e2 = {
            let v = axis - r * cos_psi;
            if v.length_squared() > 1e-18 { v } else { r.any_orthonormal_vector() }
        };
        let chi = libm::acos(towards.dot(r).clamp(-1.0, 1.0));
        let phi = libm::atan2(towards.dot(r.cross(e2)), towards.dot(e2)).abs();
        let (m, fm) = node(phi * (1.0 / phi_node_rad(1)), PHI_NODES);
        Some(Located { i, fi, j, fj, chi, m, fm })
    }

    /// [`bracket`] of `psi` \[rad\] in the table's angles, begun from the index.
    #[inline]
    fn bracket_psi(&self, psi: f64) -> (usize, f64) {
        let nodes = &self.psi_rad;
        let n = nodes.len();
        if psi <= nodes[0] {
            return (0, 0.0);
        }
        if psi >= nodes[n - 1] {
            return (n - 2, 1.0);
        }
        let bin = ((psi * (PSI_BINS as f64 / std::f64::consts::PI)) as usize).min(PSI_BINS - 1);
        let mut i = self.psi_index[bin] as usize;
        while nodes[i + 1] <= psi {
            i += 1;
        }
        while nodes[i] > psi {
            i -= 1;
        }
        (i, (psi - nodes[i]) / (nodes[i + 1] - nodes[i]))
    }

    /// The interpolated value of `quantity` at `at`: linear in the direction, and between
    /// cells linear in `ψ` and `ln τ`, except the planar irradiance, read geometrically between
    /// cells ([`geometric_mix`]). The light falls about as `e^{−kτ}/τ²`, convex in `ln τ`, and
    /// beside the beam convexly with `ψ`: read linearly a face's single scattering lies 1–8 %
    /// above the exact one from `τ` and 1–4 % from `ψ`, geometrically within 1 %
    /// (docs/multiple-scattering.md §6, the fourteenth session). The emission keeps the linear
    /// reading: read geometrically it lowers the suite's background below the Monte Carlo's
    /// (§6, the seventh and fourteenth sessions).
    #[inline]
    fn read(&self, quantity: Quantity, at: &Located) -> f64 {
        let Located { i, fi, j, fj, chi, m, fm } = *at;
        // The planar irradiance has its own, finer grid of normals (`PLANAR_CHI_NODES`).
        let (k, fk) = match quantity {
            Quantity::Planar => node(chi * (1.0 / planar_chi_node_rad(1)), PLANAR_CHI_NODES),
            _ => node(chi * (1.0 / chi_node_rad(1)), CHI_NODES),
        };
        let geometric = quantity == Quantity::Planar;
        let mix =
            |a: f64, b: f64, f: f64| if geometric { geometric_mix(a, b, f) } else { (1.0 - f) * a + f * b };
        let mut radial = [0.0; 2];
        for (di, value_at) in radial.iter_mut().enumerate() {
            if (di == 0 && fi == 1.0) || (di == 1 && fi == 0.0) {
                continue;
            }
            let mut polar = [0.0; 2];
            for (dj, v) in polar.iter_mut().enumerate() {
                if (dj == 0 && fj == 1.0) || (dj == 1 && fj == 0.0) {
                    continue;
                }
                let cell = self.cell(i + di, j + dj);
                let value = |k: usize, m: usize| cell.at(quantity, k, m);
                let lo = (1.0 - fm) * value(k, m) + fm * value(k, m + 1);
                let hi = (1.0 - fm) * value(k + 1, m) + fm * value(k + 1, m + 1);
                *v = (1.0 - fk) * lo + fk * hi;
            }
            *value_at = mix(polar[0], polar[1], fj);
        }
        mix(radial[0], radial[1], fi)
    }
}

/// A point's cells and fractions in a lamp's tables: `(τ, ψ)` cells `i`, `j` and the direction
/// nodes `k` (`χ`) and `m` (`φ`), each with the fraction towards the next.
#[derive(Debug, Clone, Copy)]
struct Located {
    i: usize,
    fi: f64,
    j: usize,
    fj: f64,
    /// The direction's (or normal's) angle from `r̂` \[rad\].
    chi: f64,
    m: usize,
    fm: f64,
}

/// `a (b/a)^f`, the geometric reading between two values, where both are positive (else the
/// linear one). Neighbouring cells differ by less than a factor 2 almost everywhere; there the
/// power is `exp(f ln(b/a))` by short series (`ln` from `atanh`; within 1e-6 of the power),
/// much cheaper than `powf`, which takes the rest (BENCHMARKS.md, the fourteenth session).
#[inline]
pub(super) fn geometric_mix(a: f64, b: f64, f: f64) -> f64 {
    if !(a > 0.0 && b > 0.0) || f <= 0.0 || f >= 1.0 {
        return (1.0 - f) * a + f * b;
    }
    let r = b / a;
    if !(0.5..=2.0).contains(&r) {
        return a * r.powf(f);
    }
    // ln r = 2 atanh(x), x = (r − 1)/(r + 1) within ±1/3: five odd terms, the sixth below 1e-6.
    let x = (r - 1.0) / (r + 1.0);
    let x2 = x * x;
    let ln_r = 2.0 * x * (1.0 + x2 * (1.0 / 3.0 + x2 * (1.0 / 5.0 + x2 * (1.0 / 7.0 + x2 * (1.0 / 9.0)))));
    // exp(y), |y| < ln 2: Taylor to the ninth power, the tenth below 1e-8.
    let y = f * ln_r;
    let e = 1.0
        + y * (1.0
            + y * (1.0 / 2.0
                + y * (1.0 / 6.0
                    + y * (1.0 / 24.0
                        + y * (1.0 / 120.0
                            + y * (1.0 / 720.0
                                + y * (1.0 / 5040.0 + y * (1.0 / 40320.0 + y * (1.0 / 362880.0)))))))));
    a * e
}

/// The node below `x` (in node units) and the fraction towards the next, of `n` nodes.
#[inline]
pub(super) fn node(x: f64, n: usize) -> (usize, f64) {
    // The cast truncates, which is the floor for x ≥ 0 (and a call to `floor` is not inlined
    // on the baseline x86-64 target).
    let k = (x.max(0.0) as usize).min(n - 2);
    (k, (x - k as f64).clamp(0.0, 1.0))
}

/// One point's light within the pencil table's caps ([`LampField::cap_radiances`]).
#[derive(Debug, Clone, Copy)]
pub struct CapRadiances<'a> {
    /// `E_k / F̄_k` at the three caps, and the whole emission (the cap of π).
    radiance: [f64; 4],
    c3: f64,
    share: &'a ForwardShare,
}

impl CapRadiances<'_> {
    /// [`LampField::emission_within_per_cd`] at this point, within `cap_rad`.
    pub fn emission_within_per_cd(&self, cap_rad: f64) -> f64 {
        if cap_rad <= 0.0 {
            return 0.0;
        }
        self.c3 * within_cap(cap_rad, self.share, |k| self.radiance[k])
    }
}

/// The emission within `cap_rad` \[per c³\] from the caps' mean radiances `radiance(k)`
/// ([`LampField::emission_within_per_cd`]): never more than the whole emission `radiance(3)`
/// (the radiances, read against the tallied shares `F̄_k` and interpolated, can give more at
/// wide caps).
#[inline]
fn within_cap(cap_rad: f64, share: &ForwardShare, radiance: impl Fn(usize) -> f64) -> f64 {
    let caps = [SHADOW_CAPS_RAD[0], SHADOW_CAPS_RAD[1], SHADOW_CAPS_RAD[2], std::f64::consts::PI];
    let mean = if cap_rad <= caps[0] {
        radiance(0)
    } else {
        let (k, f) = bracket(&caps, cap_rad);
        (1.0 - f) * radiance(k) + if f > 0.0 { f * radiance(k + 1) } else { 0.0 }
    };
    (mean * share.within(cap_rad)).min(radiance(3))
}

/// The cell `i` and fraction `f` with `x` between `nodes[i]` and `nodes[i + 1]`; clamped to the
/// ends (a value below the first node takes the first node's).
#[inline]
fn bracket(nodes: &[f64], x: f64) -> (usize, f64) {
    let n = nodes.len();
    if x <= nodes[0] {
        return (0, 0.0);
    }
    if x >= nodes[n - 1] {
        return (n - 2, 1.0);
    }
    let i = nodes.partition_point(|&v| v <= x) - 1;
    (i, (x - nodes[i]) / (nodes[i + 1] - nodes[i]))
}

/// [`bracket`] for nodes evenly spaced after the first two (the radial cells' centres, in
/// `ln τ`): the cell is computed from the spacing and then checked, so any nodes give the
/// same answer as the search.
#[inline]
fn bracket_geometric(nodes: &[f64], x: f64) -> (usize, f64) {
    let n = nodes.len();
    if n < 4 || x <= nodes[1] || x >= nodes[n - 1] {
        return bracket(nodes, x);
    }
    let step = nodes[2] - nodes[1];
    let mut i = (1 + ((x - nodes[1]) / step) as usize).min(n - 2);
    while i > 0 && nodes[i] > x {
        i -= 1;
    }
    while i + 2 < n && nodes[i + 1] <= x {
        i += 1;
    }
    (i, (x - nodes[i]) / (nodes[i + 1] - nodes[i]))
}

/// The share of the circle of directions at angle `w` about a direction at angle `psi` from a
/// cone's axis that lies inside the cone of half-angle `alpha` (all \[rad\], on the sphere).
#[inline]
pub fn cap_share(w: f64, psi: f64, alpha: f64) -> f64 {
    if w + psi <= alpha {
        1.0
    } else if w >= psi + alpha || psi >= w + alpha {
        0.0
    } else {
        let cos = (alpha.cos() - psi.cos() * w.cos()) / (psi.sin() * w.sin());
        cos.clamp(-1.0, 1.0).acos() / std::f64::consts::PI
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use uwllf_optics::{Cone, UnitVec3, Vec3};

    use super::super::green::PencilField;
    use super::{CellWeight, LampField, PHI_NODES, bracket, bracket_geometric, cap_share, geometric_mix};

    #[test]
    fn the_cones_weights_hold_its_solid_angle_however_narrow() {
        // X-Val: at every angle of the lamp's table, the weights on the pencil's cells sum to the
        // cone's solid angle 2π(1 − cos α), for cones far narrower than a pencil cell (a
        // midpoint rule over each cell's eighths gave 0 or up to 1.27 of it for α = 0.01 rad
        // at ψ near 90°).
        let phase = uwllf_optics::Phase::HenyeyGreenstein(uwllf_optics::HenyeyGreenstein::new(0.8).unwrap());
        let pencil = Arc::new(PencilField::build_with(0.0, &phase, 10_000));
        for divergence in [0.002, 0.02, 0.05, 0.14, 0.6, 2.0] {
            let cone = Cone::new(Vec3::ZERO, UnitVec3::new("axis", Vec3::Z).unwrap(), divergence);
            let lamp = LampField::new(cone, divergence, 1.0, &pencil);
            let solid_angle = std::f64::consts::TAU * (1.0 - (0.5 * divergence).cos());
            for j in 0..lamp.psi_rad.len() {
                let psi = lamp.psi_rad[j];
                if psi > std::f64::consts::PI - 0.5 * divergence {
                    continue;
                }
                let total: f64 = lamp
                    .weights(j)
                    .iter()
                    .map(|(_, w)| match w {
                        CellWeight::Circle(full) => std::f64::consts::TAU * full,
                        CellWeight::Arc(entries) => {
                            entries.iter().map(|&(_, _, v)| v).sum::<f64>() / PHI_NODES as f64
                        }
                    })
                    .sum();
                assert!(
                    (total / solid_angle - 1.0).abs() < 5e-3,
                    "divergence {divergence}, ψ {psi}: {total} against {solid_angle}"
                );
            }
        }
    }

    #[test]
    fn the_indexed_angle_bracket_agrees_with_the_search() {
        let phase = uwllf_optics::Phase::HenyeyGreenstein(uwllf_optics::HenyeyGreenstein::new(0.8).unwrap());
        let pencil = Arc::new(PencilField::build_with(0.0, &phase, 10_000));
        for divergence in [0.05, 0.177, 0.6, 2.0] {
            let cone = Cone::new(Vec3::ZERO, UnitVec3::new("axis", Vec3::Z).unwrap(), divergence);
            let lamp = LampField::new(cone, divergence, 1.0, &pencil);
            for k in 0..=20_000 {
                let psi = std::f64::consts::PI * k as f64 / 20_000.0;
                assert_eq!(lamp.bracket_psi(psi), bracket(&lamp.psi_rad, psi), "ψ = {psi}");
            }
            for &node in &lamp.psi_rad {
                assert_eq!(lamp.bracket_psi(node), bracket(&lamp.psi_rad, node), "at the node {node}");
            }
        }
    }

    #[test]
    fn the_geometric_bracket_agrees_with_the_search() {
        let mut nodes = vec![-3.0];
        nodes.extend((0..40).map(|i| -1.0 + 0.173 * i as f64 + if i == 7 { 1e-3 } else { 0.0 }));
        for k in 0..5000 {
            let x = -4.0 + 12.0 * k as f64 / 5000.0;
            assert_eq!(bracket_geometric(&nodes, x), bracket(&nodes, x), "x = {x}");
        }
    }

    #[test]
    fn cap_share_integrates_to_the_cone() {
        // ∫ 2π sin w · a(w, ψ, α) dw is the cone's solid angle 2π (1 − cos α), wherever ψ is.
        let alpha = 0.2_f64;
        let exact = std::f64::consts::TAU * (1.0 - alpha.cos());
        for psi in [0.0, 0.1, 0.2, 0.5, 1.5] {
            let n = 200_000;
            let h = std::f64::consts::PI / n as f64;
            let s: f64 = (0..n)
                .map(|i| {
                    let w = (i as f64 + 0.5) * h;
                    std::f64::consts::TAU * w.sin() * cap_share(w, psi, alpha) * h
                })
                .sum();
            assert!((s / exact - 1.0).abs() < 1e-4, "ψ = {psi}: {s} vs {exact}");
        }
    }

    /// The sum over the cone's pencils (with each pencil's frame turned about r̂) is the field
    /// of the cone itself, traced directly by the same photon transport: the paper's lamp
    /// (0.14 rad) in Petzold's turbid harbour water, compared over blocks of 6 radial × 8
    /// polar cells, apart for the directions towards the aim's side of r̂ (φ ≤ 90°) and away
    /// from it, so that a frame turned the wrong way shows. Measured: every block within 12 %
    /// at τ 0.2–10, 52 of 60 within 6 % (the noise of two tables of 300 000 photons, largest
    /// behind the lamp and nearest it).
    #[test]
    fn a_lamps_sum_over_its_pencils_is_its_cone_traced_directly() {
        use super::super::green::{CHI_NODES, PHI_NODES, chi_node_rad, phi_node_rad};
        use uwllf_optics::{PetzoldWater, Phase, Tabulated};
        let phase = Phase::Tabulated(Tabulated::petzold(PetzoldWater::TurbidHarbor));
        let (albedo, alpha) = (0.8328767123287671, 0.07_f64);
        let pencil = Arc::new(PencilField::build(albedo, &phase));
        let direct = PencilField::build_cone_with(albedo, &phase, 300_000, alpha);
        let solid_angle = std::f64::consts::TAU * (1.0 - alpha.cos());
        let cone = Cone::new(Vec3::ZERO, UnitVec3::new("axis", Vec3::Z).unwrap(), 2.0 * alpha);
        let lamp = LampField::new(cone, 2.0 * alpha, 1.0, &pencil);
        let (tau, psi) = (pencil.tau_edges(), pencil.psi_edges());
        let mut worst = (1.0_f64, String::new());
        for i0 in (18..48).step_by(6) {
            for j0 in (0..40).step_by(8) {
                for half in [0..PHI_NODES / 2 + 1, PHI_NODES / 2..PHI_NODES] {
                    let (mut summed, mut traced) = (0.0, 0.0);
                    for i in i0..i0 + 6 {
                        let t = 0.5 * (tau[i] + tau[i + 1]);
                        for j in j0..j0 + 8 {
                            let p = 0.5 * (psi[j] + psi[j + 1]);
                            let r = Vec3::new(p.sin(), 0.0, p.cos());
                            let e2 = Vec3::new(-p.cos(), 0.0, p.sin()); // towards the aim's side
                            let e3 = r.cross(e2);
                            for k in 0..CHI_NODES {
                                for m in half.clone() {
                                    let (chi, phi) = (chi_node_rad(k), phi_node_rad(m));
                                    let o = r * chi.cos() + (e2 * phi.cos() + e3 * phi.sin()) * chi.sin();
                                    summed += lamp.emission_per_cd(r * t, t, o);
                                    traced += direct.emission(i, j)[k * PHI_NODES + m] * solid_angle;
                                }
                            }
                        }
                    }
                    let ratio = summed / traced;
                    let at =
                        format!("τ {:.2}–{:.2}, ψ cells {j0}–{}, φ {half:?}", tau[i0], tau[i0 + 6], j0 + 7);
                    eprintln!("{at}: {ratio:.3}");
                    if (ratio - 1.0).abs() > (worst.0 - 1.0).abs() {
                        worst = (ratio, at);
                    }
                }
            }
        }
        assert!(
            (worst.0 - 1.0).abs() < 0.15,
            "the lamp's sum against the cone traced: {} at {}",
            worst.0,
            worst.1
        );
    }

    /// The light a target blocks follows the water's share of scattering within its angular
    /// radius below the first cap, is nothing at 0 and the whole emission at π, and grows with
    /// the radius.
    #[test]
    fn the_blocked_light_follows_the_waters_forward_share() {
        let phase = uwllf_optics::Phase::HenyeyGreenstein(uwllf_optics::HenyeyGreenstein::new(0.9).unwrap());
        let pencil = Arc::new(PencilField::build_with(0.8, &phase, 20_000));
        let share = pencil.forward_share().clone();
        let cone = Cone::new(Vec3::ZERO, UnitVec3::new("axis", Vec3::Z).unwrap(), 0.3);
        let lamp = LampField::new(cone, 0.3, 1.0, &pencil);
        let d = Vec3::new(0.4, 0.0, 1.5);
        let (l, out) = (d.length(), Vec3::new(0.0, 0.0, -1.0));
        let within = |b: f64| lamp.emission_within_per_cd(d, l, out, b);
        let (small, first) = (0.05_f64, super::SHADOW_CAPS_RAD[0]);
        let expected = share.within(small) / share.within(first);
        assert!((within(small) / within(first) / expected - 1.0).abs() < 1e-12);
        assert_eq!(within(0.0), 0.0);
        assert!((within(std::f64::consts::PI) / lamp.emission_per_cd(d, l, out) - 1.0).abs() < 1e-12);
        let mut last = 0.0;
        for k in 1..=180 {
            let b = std::f64::consts::PI * k as f64 / 180.0;
            assert!(within(b) >= last * (1.0 - 1e-9), "β = {b}: {} < {last}", within(b));
            last = within(b);
        }
    }

    /// A lamp's single scattering on a face towards `normal` at `point` \[per cd, optical
    /// units\]: `∫_cone dω ∫ ds e^{−s} ω₀ p(θ) e^{−r} / r² max(0, −v̂ · n)`, `v` from the beam's
    /// point to the face, by 8-point Gauss–Legendre over pieces of the cone's polar angle and of
    /// the range (`crate::quadrature::gauss_legendre8`), the midpoint rule in its azimuth.
    fn single_scattering_on_face(
        cone: &Cone,
        albedo: f64,
        phase: &uwllf_optics::Phase,
        point: Vec3,
        normal: Vec3,
    ) -> f64 {
        use crate::quadrature::gauss_legendre8;
        use uwllf_optics::PhaseFunction;
        // `∫_lo^hi f` as `pieces` 8-point rules side by side.
        let composite = |f: &dyn Fn(f64) -> f64, lo: f64, hi: f64, pieces: usize| -> f64 {
            let h = (hi - lo) / pieces as f64;
            (0..pieces).map(|q| gauss_legendre8(f, lo + q as f64 * h, lo + (q + 1) as f64 * h)).sum()
        };
        let axis = cone.axis.get();
        let e1 = axis.any_orthonormal_vector();
        let e2 = axis.cross(e1);
        let azimuths = 64;
        // Light scattered at `s` along `dir` onto the face.
        let along = |dir: Vec3, s: f64| {
            let v = point - (cone.apex + dir * s);
            let r = v.length();
            let v = v * (1.0 / r);
            let cos_in = (-v.dot(normal)).max(0.0);
            if cos_in > 0.0 {
                (-s).exp() * albedo * phase.value(dir.dot(v)) * (-r).exp() / (r * r) * cos_in
            } else {
                0.0
            }
        };
        let over_polar = |cos_t: f64| {
            let sin_t = (1.0 - cos_t * cos_t).sqrt();
            (0..azimuths)
                .map(|a| {
                    let phi = std::f64::consts::TAU * (a as f64 + 0.5) / azimuths as f64;
                    let dir = axis * cos_t + (e1 * phi.cos() + e2 * phi.sin()) * sin_t;
                    // The range in pieces, finer where the beam passes the face.
                    [(0.0, 1.0), (1.0, 3.0), (3.0, 8.0), (8.0, 30.0)]
                        .iter()
                        .map(|&(lo, hi)| composite(&|s| along(dir, s), lo, hi, 6))
                        .sum::<f64>()
                })
                .sum::<f64>()
                * std::f64::consts::TAU
                / azimuths as f64
        };
        composite(&over_polar, cone.cos_half_angle, 1.0, 3)
    }

    #[test]
    fn a_face_lit_at_grazing_incidence_beside_a_lamp_takes_its_single_scattering() {
        // X-Val: at ω₀ = 0.002 the table is single scattering (the second order is 0.2 % of
        // it), computed here by quadrature. The board of the suite's Henyey–Greenstein 0.8 case
        // near the camera, in optical units (c = 1.5 /m): a lamp 2.025 to the side, its 0.14 rad
        // cone aimed at 7.05 along the axis, the face towards the camera at 0.3 and 0.5. The
        // light comes from a narrow fan of directions near grazing, where the irradiance bends
        // sharply with the normal: read between normals 15° apart it was 1.6 and 1.16 times
        // this; with normals 5° apart and read geometrically between cells, 1.01–1.05 (measured).
        let phase = uwllf_optics::Phase::HenyeyGreenstein(uwllf_optics::HenyeyGreenstein::new(0.8).unwrap());
        let albedo = 0.002;
        let pencil = Arc::new(PencilField::build_with(albedo, &phase, 4_000_000));
        let apex = Vec3::new(2.025, 0.0, 0.0);
        let axis = UnitVec3::new("axis", Vec3::new(0.0, 0.0, 7.05) - apex).unwrap();
        let cone = Cone::new(apex, axis, 0.14);
        let lamp = LampField::new(cone, 0.14, 1.0, &pencil);
        let normal = Vec3::new(0.0, 0.0, -1.0);
        for point in [Vec3::new(0.0, 0.0, 0.3), Vec3::new(0.0, 0.0, 0.5), Vec3::new(0.405, 0.0, 0.5)] {
            let d = point - apex;
            let table = lamp.planar_per_cd(d, d.length(), normal);
            let exact = single_scattering_on_face(&cone, albedo, &phase, point, normal);
            assert!((table / exact - 1.0).abs() < 0.1, "at {point:?}: table {table:e} against {exact:e}");
        }
    }

    #[test]
    fn the_geometric_mix_is_the_power_within_its_series_bound() {
        // X-Val: against `powf` over the ratios the series takes and past them (where `powf`
        // itself is used), so the switch between them moves a value by no more than the bound.
        for i in 0..=400 {
            let r = 0.25 * 16f64.powf(i as f64 / 400.0);
            for k in 0..=20 {
                let f = k as f64 / 20.0;
                let exact = if f == 0.0 || f == 1.0 { (1.0 - f) + f * r } else { r.powf(f) };
                let mixed = geometric_mix(3.0, 3.0 * r, f) / 3.0;
                assert!((mixed / exact - 1.0).abs() < 1.1e-6, "r = {r}, f = {f}: {mixed} against {exact}");
            }
        }
        // Where a value is not positive, the linear reading.
        assert_eq!(geometric_mix(0.0, 2.0, 0.25), 0.5);
        assert_eq!(geometric_mix(2.0, 0.0, 0.25), 1.5);
    }
}
