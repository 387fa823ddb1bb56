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
//! pencil's field averaged over `φ − β` along the arc `|β| ≤ π a` ([`add_arc`]). The sum is
//! done once per lamp for every cell; a point interpolates in `(ln τ, ψ, χ, φ)`.
//! Physical units: the tables are per unit power in optical units, so the emission at a
//! point is `c³ j` \[cd/m³ per cd of the lamp\] and the planar irradiance `c² e` \[lx/cd\].

use std::sync::{Arc, OnceLock};

use rayon::prelude::*;
use uwllf_optics::{Cone, Vec3};

use super::green::{
    CHI_NODES, DIRECTIONS, PHI_NODES, PSI_CELLS, PencilField, SHADOW_CAPS_RAD, TAU_CELLS, chi_node_rad,
    phi_node_rad,
};

/// Sub-angles per pencil cell in the sum over the cone.
const SUBSTEPS: usize = 8;
/// Steps of the arc integral per azimuth-node spacing.
const ARC_STEPS_PER_NODE: usize = 32;
/// Arcs, from none to the whole circle, at which [`add_arc`]'s map is tabulated.
const ARC_TABLE_POINTS: usize = 1025;
/// Extra angles about the cone's edge in the lamp's table, over `[0, 2α]`.
const EDGE_NODES: usize = 12;

/// `map[m][n]`: the weight of the pencil's azimuth node `n` in the lamp's node `m`.
type AzimuthMap = [[f64; PHI_NODES]; PHI_NODES];

/// A pencil cell's weight in one angle of a lamp's table.
enum CellWeight {
    /// Every pencil of the cell's circles about r̂ is in the cone: the weight of the whole
    /// circle, whose field does not depend on the azimuth (the pencil's mean over it).
    Circle(f64),
    /// Some circles only in part: the non-zero entries `(m, n, weight)` of the map of
    /// [`add_arc`] (a narrow arc reaches only the nodes beside each row's own).
    Arc(Vec<(usize, usize, f64)>),
}

impl CellWeight {
    /// The weight of a cell from its map.
    fn arc(map: &AzimuthMap) -> Self {
        let entries = (0..PHI_NODES)
            .flat_map(|m| (0..PHI_NODES).map(move |n| (m, n)))
            .filter(|&(m, n)| map[m][n] != 0.0)
            .map(|(m, n)| (m, n, map[m][n]))
            .collect();
        CellWeight::Arc(entries)
    }

    /// Adds the weighted pencil cell `from` to the lamp's `to`.
    #[inline]
    fn add(&self, from: &Azimuthal, to: &mut Azimuthal) {
        match self {
            CellWeight::Circle(w) => {
                // 2π times the mean over φ of the linear interpolant: trapezoid weights.
                let node = w * phi_node_rad(1);
                let mut mean = [0.0; Azimuthal::ROW];
                for m in 0..PHI_NODES {
                    let wm = if m == 0 || m == PHI_NODES - 1 { node } else { 2.0 * node };
                    for (a, b) in mean.iter_mut().zip(from.row(m)) {
                        *a += wm * b;
                    }
                }
                for m in 0..PHI_NODES {
                    for (a, b) in to.row_mut(m).iter_mut().zip(&mean) {
                        *a += b;
                    }
                }
            }
            CellWeight::Arc(entries) => {
                for &(m, n, w) in entries {
                    for (a, b) in to.row_mut(m).iter_mut().zip(from.row(n)) {
                        *a += w * b;
                    }
                }
            }
        }
    }
}

/// One cell's values for every direction node, azimuth-major: row `m` holds, for every `χ`
/// node, the emission, the planar irradiance and the three shadow caps. Turning a pencil's
/// azimuths into a lamp's is then a sum of whole rows.
#[derive(Clone)]
struct Azimuthal([f64; Azimuthal::ROW * PHI_NODES]);

impl Azimuthal {
    /// Values per azimuth: 5 quantities at each `χ` node.
    const ROW: usize = 5 * CHI_NODES;
    const ZERO: Azimuthal = Azimuthal([0.0; Azimuthal::ROW * PHI_NODES]);

    fn row(&self, m: usize) -> &[f64] {
        &self.0[m * Self::ROW..(m + 1) * Self::ROW]
    }

    fn row_mut(&mut self, m: usize) -> &mut [f64] {
        &mut self.0[m * Self::ROW..(m + 1) * Self::ROW]
    }

    /// Pencil cell `(i, j)`.
    fn of_pencil(pencil: &PencilField, i: usize, j: usize) -> Self {
        let (e, p, sh) = (pencil.emission(i, j), pencil.planar(i, j), pencil.shadow(i, j));
        let mut out = Azimuthal::ZERO;
        for m in 0..PHI_NODES {
            let row = out.row_mut(m);
            for k in 0..CHI_NODES {
                let n = k * PHI_NODES + m;
                row[k] = e[n];
                row[CHI_NODES + k] = p[n];
                for c in 0..3 {
                    row[(2 + c) * CHI_NODES + k] = sh[3 * n + c];
                }
            }
        }
        out
    }

    /// Writes the values into a lamp's tables, in the pencil's layout.
    fn store(&self, emission: &mut [f64], planar: &mut [f64], shadow: &mut [f64]) {
        for m in 0..PHI_NODES {
            let row = self.row(m);
            for k in 0..CHI_NODES {
                let n = k * PHI_NODES + m;
                emission[n] = row[k];
                planar[n] = row[CHI_NODES + k];
                for c in 0..3 {
                    shadow[3 * n + c] = row[(2 + c) * CHI_NODES + k];
                }
            }
        }
    }
}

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
                let mut lamp = Azimuthal::ZERO;
                for (j, weights) in weights.iter().enumerate() {
                    lamp.0.fill(0.0);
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
fn node(x: f64, n: usize) -> (usize, f64) {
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

/// Adds `weight · ∫ f(φ_m − β) dβ` over `|β| ≤ half_arc` to `map[m]`, for `f` the linear
/// interpolation between azimuth nodes (even in φ and 2π-periodic, as the pencil's table is),
/// as weights on `f`'s nodes. A full circle (`half_arc = π`) gives every node the same row:
/// the pencils all round r̂ make a field that does not depend on the azimuth. The map is
/// interpolated linearly in `half_arc` from [`arc_map`] at [`ARC_TABLE_POINTS`] arcs, made once
/// per process.
fn add_arc(map: &mut AzimuthMap, weight: f64, half_arc: f64) {
    // Tabulated per unit length of arc, which tends to the identity for a short arc (all of it
    // at the row's own node) and so interpolates well from nothing up.
    static TABLE: OnceLock<Vec<AzimuthMap>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        (0..ARC_TABLE_POINTS)
            .map(|i| {
                let half_arc = std::f64::consts::PI * i as f64 / (ARC_TABLE_POINTS - 1) as f64;
                let mut map = arc_map(half_arc.max(1e-9));
                map.iter_mut().flatten().for_each(|v| *v /= 2.0 * half_arc.max(1e-9));
                map
            })
            .collect()
    });
    let half_arc = half_arc.clamp(0.0, std::f64::consts::PI);
    let x = half_arc / std::f64::consts::PI * (ARC_TABLE_POINTS - 1) as f64;
    let (i, f) = node(x, ARC_TABLE_POINTS);
    let w = weight * 2.0 * half_arc;
    for ((row, lo), hi) in map.iter_mut().zip(&table[i]).zip(&table[i + 1]) {
        for ((o, a), b) in row.iter_mut().zip(lo).zip(hi) {
            *o += w * ((1.0 - f) * a + f * b);
        }
    }
}

/// The map of [`add_arc`] for a unit weight, by the midpoint rule at [`ARC_STEPS_PER_NODE`]
/// steps per node spacing.
fn arc_map(half_arc: f64) -> AzimuthMap {
    let mut map = [[0.0; PHI_NODES]; PHI_NODES];
    if half_arc <= 0.0 {
        return map;
    }
    let spacing = phi_node_rad(1);
    let steps = ((2.0 * half_arc / spacing).ceil() as usize * ARC_STEPS_PER_NODE).max(2);
    let db = 2.0 * half_arc / steps as f64;
    for (m, row) in map.iter_mut().enumerate() {
        for s in 0..steps {
            let beta = -half_arc + (s as f64 + 0.5) * db;
            // Folded into [0, π]: the table is even in the azimuth.
            let phi = (phi_node_rad(m) - beta).rem_euclid(std::f64::consts::TAU);
            let phi = if phi > std::f64::consts::PI { std::f64::consts::TAU - phi } else { phi };
            let (n, f) = node(phi / spacing, PHI_NODES);
            row[n] += db * (1.0 - f);
            row[n + 1] += db * f;
        }
    }
    map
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
    use super::{
        Azimuthal, CellWeight, PHI_NODES, add_arc, arc_map, bracket, bracket_geometric, cap_share,
        phi_node_rad,
    };

    #[test]
    fn an_arc_keeps_its_weight_and_a_full_circle_forgets_the_azimuth() {
        let mut map = [[0.0; PHI_NODES]; PHI_NODES];
        add_arc(&mut map, 0.5, 0.3);
        for row in &map {
            let sum: f64 = row.iter().sum();
            assert!((sum - 0.5 * 0.6).abs() < 1e-12, "{sum}");
        }
        let mut full = [[0.0; PHI_NODES]; PHI_NODES];
        add_arc(&mut full, 1.0, std::f64::consts::PI);
        for row in &full {
            for (a, b) in row.iter().zip(&full[0]) {
                assert!((a - b).abs() < 1e-12, "{row:?} vs {:?}", full[0]);
            }
        }
        // The end nodes stand for half a spacing each: the circle's mean of a linear interpolant.
        let spacing = phi_node_rad(1);
        assert!((full[0][0] - spacing).abs() < 1e-12 && (full[0][3] - 2.0 * spacing).abs() < 1e-12);
        // A narrow arc centred on a node leaves the azimuth where it was.
        let mut narrow = [[0.0; PHI_NODES]; PHI_NODES];
        add_arc(&mut narrow, 1.0, 0.01);
        assert!(narrow[3][3] > 0.0198 && narrow[3][2] < 2e-4, "{:?}", narrow[3]);
    }

    #[test]
    fn a_whole_circle_adds_what_its_arc_map_adds() {
        let mut from = Azimuthal::ZERO;
        for (i, v) in from.0.iter_mut().enumerate() {
            *v = ((i * 7919) % 97) as f64 / 97.0;
        }
        let mut map = [[0.0; PHI_NODES]; PHI_NODES];
        add_arc(&mut map, 0.3, std::f64::consts::PI);
        let (mut a, mut b) = (Azimuthal::ZERO, Azimuthal::ZERO);
        CellWeight::Circle(0.3).add(&from, &mut a);
        CellWeight::arc(&map).add(&from, &mut b);
        for (x, y) in a.0.iter().zip(&b.0) {
            assert!((x - y).abs() < 1e-12 * x.abs().max(1.0), "{x} vs {y}");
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
    fn the_tabulated_arc_is_the_integral() {
        for half_arc in [1e-3, 0.05, 0.3, 1.0, 2.2, 3.1] {
            let mut map = [[0.0; PHI_NODES]; PHI_NODES];
            add_arc(&mut map, 1.0, half_arc);
            let exact = arc_map(half_arc);
            for (a, b) in map.iter().flatten().zip(exact.iter().flatten()) {
                assert!((a - b).abs() < 1e-5 * half_arc, "{half_arc}: {a} vs {b}");
            }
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
