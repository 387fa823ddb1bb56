//! A grid of values filled by evaluating where the values bend and interpolating where they do
//! not (docs/model.md §6, "the field's points").
//!
//! The grid is cut into blocks of `stride × stride` points. A block's 3 × 3 lattice (corners,
//! edge midpoints, centre) is evaluated. Where every lattice point lies within the tolerance of
//! the interpolation of the corners, the block's other points are interpolated from the
//! lattice; where one does not (or has no value), the block is cut in four and each quarter is
//! treated the same way, down to single points. The interpolation is bilinear in the logarithm
//! where the values are positive (light falling as `e^{−c r}/r²` bends far less so), bilinear
//! in the values elsewhere. A straight
//! edge (a cone's, a shadow's) that crosses a block separates its corners, so the lattice sees
//! it; what the lattice cannot see is a feature that enters and leaves a block between its
//! lattice points, which the field's lamps and targets (tens of centimetres against blocks of
//! centimetres) do not make. The error against evaluating every point is measured in
//! crates/model/tests/field.rs and BENCHMARKS.md.

use std::sync::OnceLock;

use rayon::prelude::*;

use crate::error::Error;
use crate::progress::Progress;

/// How a grid's points are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fill {
    /// Every point evaluated.
    EveryPoint,
    /// Evaluated where the values bend, interpolated elsewhere (module doc).
    Adaptive {
        /// Side of the coarsest blocks [points].
        stride: usize,
        /// Relative tolerance of a lattice point against the interpolation of its block's corners.
        tolerance: f64,
    },
}

impl Fill {
    /// The default: blocks of 8 × 8 points, lattice points within 3e-3 of the interpolation
    /// (the field's points then lie within about 5e-3 of their values, BENCHMARKS.md).
    pub const DEFAULT: Fill = Fill::Adaptive { stride: 8, tolerance: 3e-3 };
}

impl Fill {
    /// The coarsest blocks' side and the tolerance (1 and 0: every point).
    fn stride_and_tolerance(self) -> (usize, f64) {
        match self {
            Fill::Adaptive { stride, tolerance } if stride >= 2 && tolerance > 0.0 => (stride, tolerance),
            _ => (1, 0.0),
        }
    }

    /// How many coarsest blocks an `nx × nz` grid is cut into (the steps [`fill_grid`] reports).
    pub(crate) fn block_count(self, (nx, nz): (usize, usize)) -> usize {
        blocks((nx, nz), self.stride_and_tolerance().0).len()
    }
}

/// The coarsest blocks of an `nx × nz` grid, as inclusive index ranges `((x0, x1), (z0, z1))`.
fn blocks((nx, nz): (usize, usize), stride: usize) -> Vec<((usize, usize), (usize, usize))> {
    let cuts = |n: usize| -> Vec<(usize, usize)> {
        let mut edges: Vec<usize> = (0..n).step_by(stride).collect();
        if *edges.last().expect("n >= 1") != n - 1 {
            edges.push(n - 1);
        }
        if edges.len() == 1 {
            return vec![(0, 0)];
        }
        edges.windows(2).map(|w| (w[0], w[1])).collect()
    };
    cuts(nz).into_iter().flat_map(|z| cuts(nx).into_iter().map(move |x| (x, z))).collect()
}

/// The values of an `nx × nz` grid (row-major, `iz * nx + ix`) by `fill`: `eval(ix, iz)` gives a
/// point's values (`None` where it has none); `close(exact, interpolated, tolerance)` says
/// whether an interpolation is good enough. Reports finished blocks to `progress` as steps
/// `done_before + k` of `total`. Also returns how many points were evaluated.
pub(crate) fn fill_grid<V: GridValue>(
    (nx, nz): (usize, usize),
    fill: Fill,
    eval: &(dyn Fn(usize, usize) -> Option<V> + Sync),
    close: &(dyn Fn(&V, &V, f64) -> bool + Sync),
    progress: (&dyn Progress, usize, usize),
) -> Result<(Vec<Option<V>>, usize), Error> {
    let (progress, done_before, total) = progress;
    let (stride, tolerance) = fill.stride_and_tolerance();
    let exact: Vec<OnceLock<Option<V>>> = (0..nx * nz).map(|_| OnceLock::new()).collect();
    let grid = Lattice { nx, exact: &exact, eval, close, tolerance };
    let blocks = blocks((nx, nz), stride);
    let done = std::sync::atomic::AtomicUsize::new(done_before);
    let step = (blocks.len() / 256).max(1);
    let written: Vec<Vec<Interpolated<V>>> = blocks
        .par_iter()
        .enumerate()
        .map(|(k, &(x, z))| {
            if k % step == 0 && progress.cancelled() {
                return Err(Error::Cancelled);
            }
            let mut out = Vec::new();
            grid.block(x, z, &mut out);
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if k % step == 0 {
                progress.advance(d.min(total), total);
            }
            Ok(out)
        })
        .collect::<Result<_, _>>()?;
    // A point between two blocks may be interpolated by both; the finer block's value is kept
    // (blocks of one size give the same value there), and an evaluated value over either.
    let mut interpolated: Vec<Option<(usize, V)>> = vec![None; nx * nz];
    for w in written.into_iter().flatten() {
        let slot = &mut interpolated[w.index];
        if slot.as_ref().is_none_or(|(size, _)| w.block_size < *size) {
            *slot = Some((w.block_size, w.values));
        }
    }
    let evaluated = exact.iter().filter(|e| e.get().is_some()).count();
    let values = exact
        .into_iter()
        .zip(interpolated)
        .enumerate()
        .map(|(i, (e, interp))| match (e.into_inner(), interp) {
            (Some(v), _) => v,
            (None, Some((_, v))) => Some(v),
            // Not reached: every point is a lattice point or inside an accepted block.
            (None, None) => eval(i % nx, i / nx),
        })
        .collect();
    Ok((values, evaluated))
}

/// One point's interpolated values, with the side of the block that gave them.
struct Interpolated<V> {
    index: usize,
    block_size: usize,
    values: V,
}

struct Lattice<'a, V> {
    nx: usize,
    exact: &'a [OnceLock<Option<V>>],
    eval: &'a (dyn Fn(usize, usize) -> Option<V> + Sync),
    close: &'a (dyn Fn(&V, &V, f64) -> bool + Sync),
    tolerance: f64,
}

impl<V: GridValue> Lattice<'_, V> {
    fn at(&self, ix: usize, iz: usize) -> Option<&V> {
        self.exact[iz * self.nx + ix].get_or_init(|| (self.eval)(ix, iz)).as_ref()
    }

    /// The block `[x0, x1] × [z0, z1]` (inclusive indices): accepted and interpolated into
    /// `out`, or cut in four.
    fn block(&self, (x0, x1): (usize, usize), (z0, z1): (usize, usize), out: &mut Vec<Interpolated<V>>) {
        let (xm, zm) = ((x0 + x1) / 2, (z0 + z1) / 2);
        let xs = [x0, xm, x1];
        let zs = [z0, zm, z1];
        let lattice: [[Option<&V>; 3]; 3] = zs.map(|z| xs.map(|x| self.at(x, z)));
        if x1 - x0 <= 2 && z1 - z0 <= 2 {
            // Every point of the block is on its lattice.
            return;
        }
        if self.tolerance > 0.0 && self.smooth(&lattice, xs, zs) {
            let lattice = lattice.map(|row| row.map(|v| v.expect("smooth: every lattice point has values")));
            let size = (x1 - x0).max(z1 - z0);
            for z in z0..=z1 {
                for x in x0..=x1 {
                    if xs.contains(&x) && zs.contains(&z) {
                        continue;
                    }
                    let (i, tx) = piece(x, xs);
                    let (j, tz) = piece(z, zs);
                    let values = V::bilinear(
                        [lattice[j][i], lattice[j][i + 1], lattice[j + 1][i], lattice[j + 1][i + 1]],
                        tx,
                        tz,
                    );
                    out.push(Interpolated { index: z * self.nx + x, block_size: size, values });
                }
            }
            return;
        }
        let halves =
            |a: usize, m: usize, b: usize| if b - a <= 2 { vec![(a, b)] } else { vec![(a, m), (m, b)] };
        for z in halves(z0, zm, z1) {
            for x in halves(x0, xm, x1) {
                self.block(x, z, out);
            }
        }
    }

    /// Whether every lattice point has values within the tolerance of the corners' interpolation.
    fn smooth(&self, lattice: &[[Option<&V>; 3]; 3], xs: [usize; 3], zs: [usize; 3]) -> bool {
        let corner = |j: usize, i: usize| lattice[j][i];
        let (Some(c00), Some(c10), Some(c01), Some(c11)) =
            (corner(0, 0), corner(0, 2), corner(2, 0), corner(2, 2))
        else {
            return false;
        };
        let fraction = |v: usize, e: [usize; 3]| {
            if e[2] == e[0] { 0.0 } else { (v - e[0]) as f64 / (e[2] - e[0]) as f64 }
        };
        (0..3).all(|j| {
            (0..3).all(|i| match lattice[j][i] {
                None => false,
                Some(v) => {
                    let interpolated =
                        V::bilinear([c00, c10, c01, c11], fraction(xs[i], xs), fraction(zs[j], zs));
                    (self.close)(v, &interpolated, self.tolerance)
                }
            })
        })
    }
}

/// The piece of `[e0, e1, e2]` holding `v` and the fraction along it.
fn piece(v: usize, e: [usize; 3]) -> (usize, f64) {
    let i = if v < e[1] || e[2] == e[1] { 0 } else { 1 };
    let (a, b) = (e[i], e[i + 1]);
    (i, if b == a { 0.0 } else { (v - a) as f64 / (b - a) as f64 })
}

/// Values a grid interpolates, each component on its own.
pub(crate) trait GridValue: Clone + Send + Sync {
    /// The interpolation of `[v00, v10, v01, v11]` (x then z) at fractions `(tx, tz)`.
    fn bilinear(v: [&Self; 4], tx: f64, tz: f64) -> Self;
}

impl<const N: usize> GridValue for [f64; N] {
    fn bilinear(v: [&Self; 4], tx: f64, tz: f64) -> Self {
        std::array::from_fn(|k| mix([v[0][k], v[1][k], v[2][k], v[3][k]], tx, tz))
    }
}

/// One component's interpolation: geometric where the four values are positive (light falls
/// as `e^{−c r}/r²`, whose logarithm bends far less than itself), linear otherwise.
fn mix(a: [f64; 4], tx: f64, tz: f64) -> f64 {
    let lerp =
        |a: [f64; 4]| (1.0 - tz) * ((1.0 - tx) * a[0] + tx * a[1]) + tz * ((1.0 - tx) * a[2] + tx * a[3]);
    if a.iter().all(|&x| x > 0.0) { lerp(a.map(f64::ln)).exp() } else { lerp(a) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    fn relative(a: &[f64; 1], b: &[f64; 1], tol: f64) -> bool {
        (a[0] - b[0]).abs() <= tol * a[0].abs().max(1e-300)
    }

    /// Fills an `nx × nz` grid of `f` with blocks of 8 at `tolerance`, requires every point
    /// within rounding of `f`, and returns how many points were evaluated.
    fn fill_to_rounding(
        f: impl Fn(usize, usize) -> Option<[f64; 1]> + Sync,
        (nx, nz): (usize, usize),
        tolerance: f64,
    ) -> usize {
        let fill = Fill::Adaptive { stride: 8, tolerance };
        let (v, evaluated) = fill_grid::<[f64; 1]>((nx, nz), fill, &f, &relative, (&Silent, 0, 1)).unwrap();
        for z in 0..nz {
            for x in 0..nx {
                let (got, want) = (v[z * nx + x].unwrap()[0], f(x, z).unwrap()[0]);
                assert!((got - want).abs() < 1e-12 * want, "({x}, {z}): {got} vs {want}");
            }
        }
        evaluated
    }

    #[test]
    fn light_falling_exponentially_is_evaluated_on_the_coarse_lattice_only() {
        // Geometric interpolation is exact for e^{a x + b z}: the 4 × 8 blocks' lattice of
        // 17 × 9 points.
        let f = |x: usize, z: usize| Some([(0.3 * x as f64 - 0.2 * z as f64).exp()]);
        assert_eq!(fill_to_rounding(f, (65, 33), 1e-9), 17 * 9);
    }

    #[test]
    fn a_step_is_evaluated_along_its_edge_and_kept_exact() {
        // A cone's edge: a step along a slanted line; each side is kept to rounding.
        let f = |x: usize, z: usize| Some([if 3 * x + z > 100 { 5.0 } else { 1.0 }]);
        let evaluated = fill_to_rounding(f, (80, 50), 1e-3);
        assert!(evaluated < 80 * 50 / 2, "{evaluated}");
    }

    #[test]
    fn every_point_fill_evaluates_every_point() {
        let f = |x: usize, z: usize| Some([(x * z) as f64]);
        let (v, evaluated) =
            fill_grid::<[f64; 1]>((13, 7), Fill::EveryPoint, &f, &relative, (&Silent, 0, 1)).unwrap();
        assert_eq!(evaluated, 13 * 7);
        assert!(v.iter().enumerate().all(|(i, p)| p.unwrap()[0] == ((i % 13) * (i / 13)) as f64));
    }

    #[test]
    fn a_point_without_values_is_not_interpolated_over() {
        // (20, 12) is the centre of the block [16, 24] × [8, 16]: the blocks about it are cut
        // down to single points, which keep their values.
        let f = |x: usize, z: usize| if (x, z) == (20, 12) { None } else { Some([1.0]) };
        let (v, _) = fill_grid::<[f64; 1]>((41, 25), Fill::DEFAULT, &f, &relative, (&Silent, 0, 1)).unwrap();
        assert_eq!(v[12 * 41 + 20], None);
        assert!(v.iter().enumerate().all(|(i, p)| i == 12 * 41 + 20 || *p == Some([1.0])));
    }
}
