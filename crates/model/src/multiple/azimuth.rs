//! The azimuths of a cone's pencils (docs/multiple-scattering.md §3): each pencil's table is in
//! the frame of its own plane through the point's direction `r̂`, so the pencils of one circle
//! about `r̂` that lie in a lamp's cone, the arc `|β| ≤ π a`, add the pencil's field averaged
//! along that arc. [`add_arc`] gives that average as a map between azimuth nodes,
//! [`CellWeight`] a pencil cell's weight in a lamp's angle, and [`Azimuthal`] the cell's values
//! laid out so that the map is a sum of whole rows.

use std::sync::OnceLock;

use super::green::{CHI_NODES, PHI_NODES, PLANAR_CHI_NODES, PSI_CELLS, PencilField, TAU_CELLS, phi_node_rad};
use super::lamp_field::node;

/// Steps of the arc integral per azimuth-node spacing.
const ARC_STEPS_PER_NODE: usize = 32;
/// Arcs, from none to the whole circle, at which [`add_arc`]'s map is tabulated.
const ARC_TABLE_POINTS: usize = 1025;

/// `map[m][n]`: the weight of the pencil's azimuth node `n` in the lamp's node `m`.
pub(super) type AzimuthMap = [[f64; PHI_NODES]; PHI_NODES];

/// A pencil cell's weight in one angle of a lamp's table.
pub(super) enum CellWeight {
    /// Every pencil of the cell's circles about r̂ is in the cone: the weight of the whole
    /// circle, whose field does not depend on the azimuth (the pencil's mean over it).
    Circle(f64),
    /// Some circles only in part: the non-zero entries `(m, n, weight)` of the map of
    /// [`add_arc`] (a narrow arc reaches only the nodes beside each row's own).
    Arc(Vec<(usize, usize, f64)>),
}

impl CellWeight {
    /// The weight of a cell from its map.
    pub(super) fn arc(map: &AzimuthMap) -> Self {
        let entries = (0..PHI_NODES)
            .flat_map(|m| (0..PHI_NODES).map(move |n| (m, n)))
            .filter(|&(m, n)| map[m][n] != 0.0)
            .map(|(m, n)| (m, n, map[m][n]))
            .collect();
        CellWeight::Arc(entries)
    }

    /// Adds the weighted pencil cell `from` to the lamp's `to`.
    #[inline]
    pub(super) fn add(&self, from: &Azimuthal, to: &mut Azimuthal) {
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

/// One cell's values for every direction node, azimuth-major: row `m` holds the emission at
/// every `χ` node, the planar irradiance at every normal's node and the three shadow caps at
/// every `χ` node. Turning a pencil's
/// azimuths into a lamp's is then a sum of whole rows.
#[derive(Clone)]
pub(super) struct Azimuthal([f64; Azimuthal::ROW * PHI_NODES]);

/// The quantities of a cell, in their order in each of [`Azimuthal`]'s rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Quantity {
    /// The in-scatter emission.
    Emission,
    /// The planar irradiance.
    Planar,
    /// The emission of light scattered by less than `SHADOW_CAPS_RAD[c]`.
    Shadow(usize),
}

impl Quantity {
    fn offset(self) -> usize {
        match self {
            Quantity::Emission => 0,
            Quantity::Planar => CHI_NODES,
            Quantity::Shadow(c) => CHI_NODES + PLANAR_CHI_NODES + c * CHI_NODES,
        }
    }
}

impl Azimuthal {
    /// Values per azimuth: 4 quantities at each `χ` node and the planar irradiance at each
    /// normal's node.
    const ROW: usize = 4 * CHI_NODES + PLANAR_CHI_NODES;
    pub(super) const ZERO: Azimuthal = Azimuthal([0.0; Azimuthal::ROW * PHI_NODES]);

    /// `quantity` at azimuth node `m` and `χ` node `k` (of the normals' grid for the planar
    /// irradiance).
    #[inline]
    pub(super) fn at(&self, quantity: Quantity, k: usize, m: usize) -> f64 {
        self.0[m * Self::ROW + quantity.offset() + k]
    }

    fn row(&self, m: usize) -> &[f64] {
        &self.0[m * Self::ROW..(m + 1) * Self::ROW]
    }

    fn row_mut(&mut self, m: usize) -> &mut [f64] {
        &mut self.0[m * Self::ROW..(m + 1) * Self::ROW]
    }

    /// Pencil cell `(i, j)`.
    pub(super) fn of_pencil(pencil: &PencilField, i: usize, j: usize) -> Self {
        let (e, p, sh) = (pencil.emission(i, j), pencil.planar(i, j), pencil.shadow(i, j));
        let mut out = Azimuthal::ZERO;
        for m in 0..PHI_NODES {
            let row = out.row_mut(m);
            for k in 0..CHI_NODES {
                let n = k * PHI_NODES + m;
                row[k] = e[n];
                for c in 0..3 {
                    row[Quantity::Shadow(c).offset() + k] = sh[3 * n + c];
                }
            }
            for k in 0..PLANAR_CHI_NODES {
                row[Quantity::Planar.offset() + k] = p[k * PHI_NODES + m];
            }
        }
        out
    }
}

/// A pencil table's cells azimuth-major ([`Azimuthal`]), made on first use and shared by every
/// lamp of the water: a derived copy, not part of the table's value (equal to any other, and
/// not printed).
#[derive(Default)]
pub(super) struct PencilRows(OnceLock<Vec<Azimuthal>>);

impl PencilRows {
    /// Cell `(i, j)` of `pencil` (whose rows these are).
    #[inline]
    pub(super) fn cell<'a>(&'a self, pencil: &PencilField, i: usize, j: usize) -> &'a Azimuthal {
        let cells = self.0.get_or_init(|| {
            (0..TAU_CELLS * PSI_CELLS)
                .map(|at| Azimuthal::of_pencil(pencil, at / PSI_CELLS, at % PSI_CELLS))
                .collect()
        });
        &cells[i * PSI_CELLS + j]
    }
}

impl Clone for PencilRows {
    fn clone(&self) -> Self {
        PencilRows::default()
    }
}

impl PartialEq for PencilRows {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for PencilRows {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("PencilRows")
    }
}

/// Adds `weight · ∫ f(φ_m − β) dβ` over `|β| ≤ half_arc` to `map[m]`, for `f` the linear
/// interpolation between azimuth nodes (even in φ and 2π-periodic, as the pencil's table is),
/// as weights on `f`'s nodes. A full circle (`half_arc = π`) gives every node the same row:
/// the pencils all round r̂ make a field that does not depend on the azimuth. The map is
/// interpolated linearly in `half_arc` from [`arc_map`] at [`ARC_TABLE_POINTS`] arcs, made once
/// per process.
pub(super) fn add_arc(map: &mut AzimuthMap, weight: f64, half_arc: f64) {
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

#[cfg(test)]
mod tests {
    use super::{Azimuthal, CellWeight, PHI_NODES, add_arc, arc_map, phi_node_rad};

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
}
