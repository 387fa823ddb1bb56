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

use std::sync::Arc;

use rayon::prelude::*;
use uwllf_optics::{Cone, Vec3};

use super::azimuth::{Azimuthal, CellWeight, add_arc};
use super::green::{
    CHI_NODES, DIRECTIONS, PHI_NODES, PSI_CELLS, PencilField, SHADOW_CAPS_RAD, TAU_CELLS, chi_node_rad,
    phi_node_rad,
};

/// Sub-angles per pencil cell in the sum over the cone.
const SUBSTEPS: usize = 8;
/// Extra angles about the cone's edge in the lamp's table, over `[0, 2α]`.
const EDGE_NODES: usize = 12;

/// A lamp's scattered light, tabulated over `(τ, ψ, χ)` (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LampField {
    cone: Cone,
    c: f64,
    /// `ln τ` of each radial cell's centre.
    ln_tau: Vec<f64>,
    /// Angles from the aim of the table \[rad\], increasing.
    psi_rad: Vec<f64>,
    /// `emission[(i · ψ + j) · DIRECTIONS + k · PHI + m]` per unit intensity (optical units).
    emission: Vec<f64>,
    /// `planar[..]` in the same layout, per unit intensity (optical units).
    planar: Vec<f64>,
    /// `shadow[(..) · 3 + c]`: the emission of light scattered by less than
    /// `SHADOW_CAPS_RAD[c]`, per unit intensity (optical units).
    shadow: Vec<f64>,
    /// The last radial cell's outer edge (optical units): nothing is tabulated beyond.
    max_tau: f64,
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
        // The cone's weight on each pencil cell, for every angle of the table: a map from the
        // pencil's azimuth nodes to the lamp's (the pencils of one cell lie on an arc about r̂,
        // each with its own plane through r̂, so the lamp's field at azimuth φ is the pencil's
        // averaged over φ − β along the arc).
        let weights: Vec<Vec<(usize, CellWeight)>> = psi_rad
            .iter()
            .map(|&psi| {
                edges
                    .windows(2)
                    .enumerate()
                    .filter_map(|(j, cell)| {
                        let h = (cell[1] - cell[0]) / SUBSTEPS as f64;
                        let (mut full, mut map, mut partial) = (0.0, [[0.0; PHI_NODES]; PHI_NODES], false);
                        for s in 0..SUBSTEPS {
                            let p = cell[0] + (s as f64 + 0.5) * h;
                            let share = cap_share(p, psi, alpha);
                            if share >= 1.0 {
                                full += p.sin() * h;
                            } else if share > 0.0 {
                                add_arc(&mut map, p.sin() * h, std::f64::consts::PI * share);
                                partial = true;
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
            .collect();
        let n_psi = psi_rad.len();
        let cell_len = n_psi * DIRECTIONS;
        let mut emission = vec![0.0; TAU_CELLS * cell_len];
        let mut planar = vec![0.0; TAU_CELLS * cell_len];
        let mut shadow = vec![0.0; 3 * TAU_CELLS * cell_len];
        emission
            .par_chunks_mut(cell_len)
            .zip(planar.par_chunks_mut(cell_len))
            .zip(shadow.par_chunks_mut(3 * cell_len))
            .enumerate()
            .for_each(|(i, ((emission, planar), shadow))| {
                // This radius's pencil cells, azimuth-major (see `Azimuthal`).
                let cells: Vec<Azimuthal> =
                    (0..PSI_CELLS).map(|jp| Azimuthal::of_pencil(pencil, i, jp)).collect();
                for (j, weights) in weights.iter().enumerate() {
                    let mut lamp = Azimuthal::ZERO;
                    for (jp, weight) in weights {
                        weight.add(&cells[*jp], &mut lamp);
                    }
                    let at = j * DIRECTIONS;
                    lamp.store(
                        &mut emission[at..at + DIRECTIONS],
                        &mut planar[at..at + DIRECTIONS],
                        &mut shadow[3 * at..3 * (at + DIRECTIONS)],
                    );
                }
            });
        let tau = pencil.tau_edges();
        let ln_tau = tau.windows(2).map(|w| (0.5 * (w[0] + w[1])).ln()).collect();
        let max_tau = tau[tau.len() - 1];
        LampField { cone, c: c_per_m, ln_tau, psi_rad, emission, planar, shadow, max_tau }
    }

    /// Scattered light's emission towards `out` \[cd/m³ per cd\] at `d = Q − lamp`, `l = |d|`:
    /// the in-scatter radiance per unit length, per unit intensity of the lamp.
    #[inline]
    pub fn emission_per_cd(&self, d: Vec3, l: f64, out: Vec3) -> f64 {
        let c = self.c;
        c * c * c * self.lookup(&self.emission, 1, 0, d, l, out)
    }

    /// The part of [`LampField::emission_per_cd`] \[cd/m³ per cd\] from light scattered by
    /// less than `cap_rad`: the light that arrives from within `cap_rad` of `out` and that a
    /// surface there would block (interpolated linearly in the angle between the tabulated caps,
    /// 0 at 0 and the whole emission at π).
    pub fn emission_within_per_cd(&self, d: Vec3, l: f64, out: Vec3, cap_rad: f64) -> f64 {
        let caps = [0.0, SHADOW_CAPS_RAD[0], SHADOW_CAPS_RAD[1], SHADOW_CAPS_RAD[2], std::f64::consts::PI];
        let (c, f) = bracket(&caps, cap_rad);
        let Some(at) = self.locate(d, l, out) else { return 0.0 };
        let level = |c: usize| match c {
            0 => 0.0,
            4 => self.read(&self.emission, 1, 0, &at),
            c => self.read(&self.shadow, 3, c - 1, &at),
        };
        let c3 = self.c * self.c * self.c;
        c3 * ((1.0 - f) * level(c) + if f > 0.0 { f * level(c + 1) } else { 0.0 })
    }

    /// Scattered light's irradiance \[lx/cd\] on a surface at `d`, `l` facing `normal` (a unit
    /// vector into the water it faces).
    #[inline]
    pub fn planar_per_cd(&self, d: Vec3, l: f64, normal: Vec3) -> f64 {
        self.c * self.c * self.lookup(&self.planar, 1, 0, d, l, normal)
    }

    /// Interpolates `table`, whose entries per direction node are `stride` long, at entry
    /// `offset` of each.
    fn lookup(&self, table: &[f64], stride: usize, offset: usize, d: Vec3, l: f64, towards: Vec3) -> f64 {
        self.locate(d, l, towards).map_or(0.0, |at| self.read(table, stride, offset, &at))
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
        let cos_psi = (d.dot(axis) / l).clamp(-1.0, 1.0);
        let (j, fj) = bracket(&self.psi_rad, cos_psi.acos());
        // The direction in the frame of r̂ and the plane through the aim (as the pencil's).
        let r = d / l;
        let e2 = {
            let v = axis - r * r.dot(axis);
            if v.length() > 1e-9 { v.normalize() } else { r.any_orthonormal_vector() }
        };
        let chi = towards.dot(r).clamp(-1.0, 1.0).acos();
        let phi = towards.dot(r.cross(e2)).atan2(towards.dot(e2)).abs();
        let (k, fk) = node(chi / chi_node_rad(1), CHI_NODES);
        let (m, fm) = node(phi / phi_node_rad(1), PHI_NODES);
        Some(Located { i, fi, j, fj, k, fk, m, fm })
    }

    /// The interpolated value of `table` (entries `stride` long, entry `offset`) at `at`.
    #[inline]
    fn read(&self, table: &[f64], stride: usize, offset: usize, at: &Located) -> f64 {
        let Located { i, fi, j, fj, k, fk, m, fm } = *at;
        let n_psi = self.psi_rad.len();
        let mut v = 0.0;
        for (di, wi) in [(0, 1.0 - fi), (1, fi)] {
            for (dj, wj) in [(0, 1.0 - fj), (1, fj)] {
                let w = wi * wj;
                if w == 0.0 {
                    continue;
                }
                let at = stride * ((i + di) * n_psi + j + dj) * DIRECTIONS;
                let cell = |n: usize| table[at + stride * n + offset];
                let lo = (1.0 - fm) * cell(k * PHI_NODES + m) + fm * cell(k * PHI_NODES + m + 1);
                let hi = (1.0 - fm) * cell((k + 1) * PHI_NODES + m) + fm * cell((k + 1) * PHI_NODES + m + 1);
                v += w * ((1.0 - fk) * lo + fk * hi);
            }
        }
        v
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
    k: usize,
    fk: f64,
    m: usize,
    fm: f64,
}

/// The node below `x` (in node units) and the fraction towards the next, of `n` nodes.
#[inline]
pub(super) fn node(x: f64, n: usize) -> (usize, f64) {
    let k = (x.floor().max(0.0) as usize).min(n - 2);
    (k, (x - k as f64).clamp(0.0, 1.0))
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
    use super::{bracket, bracket_geometric, cap_share};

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
}
