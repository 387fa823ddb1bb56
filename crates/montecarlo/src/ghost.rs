//! What a target board would hide of the open water's light, from the open water's own paths
//! (docs/multiple-scattering.md §6, "The blocked light"): the background run traces the water
//! without the board, and each of its paths also notes, for the board at each range, the light
//! it gathered only by passing through the board's place. That light is the background less
//! the path luminance in front of the board, `D = L_b − L(0, r0)`, measured on the same paths
//! as `L_b`; so
//!
//! ```text
//! C = (L_T + L(0, r0) − L_b) / L_b = (L_T − D) / L_b
//! ```
//!
//! has the background's error only through `C σ_b`, small where `C` is small, instead of the
//! two independent runs' `σ_a` and `σ_b`, each of which is several times `|C| L_b` near the
//! detection distance.
//!
//! A path passes through a ghost board when one of its stretches crosses the board's face
//! before the stretch's next vertex: from there on all its light is the board's to block. Light
//! scattered on a stretch beyond its crossing, and a lamp's light whose way to the point
//! crosses the board, are blocked too. A ghost draws no random numbers and changes no path: a
//! run with ghosts traces exactly the paths (and totals) of the run without them.

use uwllf_optics::{Board, Ray, Vec3};

use crate::estimate::{Accumulate, Estimate, Sums};
use crate::scene::McScene;
use crate::tracer::Tally;

/// The most boards one run can hold as ghosts (the bits of a path's crossed set).
pub const MAX_GHOSTS: usize = 16;

/// A board's place with no board in it: its face, to test crossings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ghost {
    centre_m: Vec3,
    across: Vec3,
    up: Vec3,
    normal: Vec3,
    half_w_m: f64,
    half_h_m: f64,
}

impl Ghost {
    /// The place of `board`.
    pub fn of(board: &Board) -> Self {
        let (s, c) = board.tilt_rad.sin_cos();
        Ghost {
            centre_m: board.centre_m,
            across: Vec3::new(c, 0.0, -s),
            up: Vec3::Y,
            normal: Vec3::new(s, 0.0, c),
            half_w_m: 0.5 * board.width_m,
            half_h_m: 0.5 * board.height_m,
        }
    }

    /// Where `ray` crosses the board's face \[m along it\], if it does ahead of its origin
    /// (the same test as [`Board::hit`]).
    #[inline]
    pub fn crossing(&self, ray: &Ray) -> Option<f64> {
        self.crossing_from(ray.origin, ray.direction.get())
    }

    #[inline]
    fn crossing_from(&self, origin: Vec3, d: Vec3) -> Option<f64> {
        let denom = d.dot(self.normal);
        if denom.abs() < 1e-12 {
            return None;
        }
        let t = (self.centre_m - origin).dot(self.normal) / denom;
        if t <= 0.0 {
            return None;
        }
        let local = origin + d * t - self.centre_m;
        (local.dot(self.across).abs() <= self.half_w_m && local.dot(self.up).abs() <= self.half_h_m)
            .then_some(t)
    }

    /// Whether the board would stand between `a` and `b`.
    #[inline]
    pub fn between(&self, a: Vec3, b: Vec3) -> bool {
        let to = b - a;
        let l = to.length();
        l > 0.0 && self.crossing_from(a, to * (1.0 / l)).is_some_and(|t| t < l * (1.0 - 1e-12))
    }
}

/// The ghosts of the boards of `scenes`, one a scene, in order; none unless every scene has a
/// board (a run then pairs nothing).
pub fn ghosts_of(scenes: &[McScene]) -> Vec<Ghost> {
    scenes.iter().map(|s| s.board().map(Ghost::of)).collect::<Option<Vec<_>>>().unwrap_or_default()
}

/// One path's tally with the light each ghost would have blocked \[cd/m²\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GhostTally {
    /// The path's light, as without ghosts.
    pub tally: Tally,
    /// The part of it each ghost blocks (the first `n` of the run's ghosts).
    pub blocked: [f64; MAX_GHOSTS],
}

impl Default for GhostTally {
    fn default() -> Self {
        GhostTally { tally: Tally::default(), blocked: [0.0; MAX_GHOSTS] }
    }
}

/// Sums of a run with ghosts: the plain [`Sums`], and per ghost the sums of the blocked light,
/// of its square and of its product with the path's total (their covariance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GhostSums {
    /// The paths' light, as a run without ghosts sums it.
    pub sums: Sums,
    blocked: [f64; MAX_GHOSTS],
    blocked_sq: [f64; MAX_GHOSTS],
    blocked_total: [f64; MAX_GHOSTS],
    total: f64,
}

impl Default for GhostSums {
    fn default() -> Self {
        GhostSums {
            sums: Sums::default(),
            blocked: [0.0; MAX_GHOSTS],
            blocked_sq: [0.0; MAX_GHOSTS],
            blocked_total: [0.0; MAX_GHOSTS],
            total: 0.0,
        }
    }
}

impl Accumulate for GhostSums {
    type Sample = GhostTally;

    fn add(&mut self, t: &GhostTally) {
        self.sums.add(&t.tally);
        let total = t.tally.total();
        self.total += total;
        for k in 0..MAX_GHOSTS {
            let d = t.blocked[k];
            self.blocked[k] += d;
            self.blocked_sq[k] += d * d;
            self.blocked_total[k] += d * total;
        }
    }

    fn merge(&mut self, o: &Self) {
        self.sums.merge(&o.sums);
        self.total += o.total;
        for k in 0..MAX_GHOSTS {
            self.blocked[k] += o.blocked[k];
            self.blocked_sq[k] += o.blocked_sq[k];
            self.blocked_total[k] += o.blocked_total[k];
        }
    }
}

impl GhostSums {
    /// What ghost `k` blocks, paired with the background on the same paths.
    pub fn blocked(&self, k: usize) -> Blocked {
        let n = self.sums.n;
        let light = Estimate::from_moments(self.blocked[k], self.blocked_sq[k], n);
        let covariance = if n < 2 {
            0.0
        } else {
            let nf = n as f64;
            let (d, b) = (self.blocked[k] / nf, self.total / nf);
            (self.blocked_total[k] / nf - d * b) / (nf - 1.0)
        };
        Blocked { light, covariance }
    }
}

/// The light a board would block, `D = L_b − L(0, r0)` \[cd/m²\], with the covariance of its
/// estimate and the background's (both from the same paths) \[(cd/m²)²\].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Blocked {
    /// `D` and its standard error.
    pub light: Estimate,
    /// The covariance of the estimates of `D` and of `L_b`.
    pub covariance: f64,
}

impl Blocked {
    /// `L(0, r0) = L_b − D` with its standard error, given the background of the same paths.
    pub fn path_luminance(&self, background: Estimate) -> Estimate {
        let var = background.stderr.powi(2) + self.light.stderr.powi(2) - 2.0 * self.covariance;
        Estimate { mean: background.mean - self.light.mean, stderr: var.max(0.0).sqrt() }
    }

    /// `C = (L_T − D) / L_b` with its first-order standard error, `target` from a run of its
    /// own (independent of the background's); `None` without background light.
    pub fn contrast(&self, target: Estimate, background: Estimate) -> Option<Estimate> {
        let b = background.mean;
        if b <= 0.0 {
            return None;
        }
        let c = (target.mean - self.light.mean) / b;
        // ∂C/∂L_T = 1/b, ∂C/∂D = −1/b, ∂C/∂L_b = −C/b.
        let var = (target.stderr.powi(2)
            + self.light.stderr.powi(2)
            + c * c * background.stderr.powi(2)
            + 2.0 * c * self.covariance)
            / (b * b);
        Some(Estimate { mean: c, stderr: var.max(0.0).sqrt() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::{Pattern, UnitVec3};

    fn board(tilt_rad: f64) -> Board {
        Board {
            centre_m: Vec3::new(0.1, -0.05, 3.0),
            width_m: 0.54,
            height_m: 0.45,
            tilt_rad,
            reflectance: 0.6,
            pattern: Pattern::Plain,
        }
    }

    #[test]
    fn a_ghost_is_crossed_where_its_board_is_hit() {
        for tilt in [0.0, 0.3, -0.7] {
            let (b, g) = (board(tilt), Ghost::of(&board(tilt)));
            for (i, j) in (0..11).flat_map(|i| (0..11).map(move |j| (i, j))) {
                let d = Vec3::new(0.02 * (i as f64 - 5.0), 0.02 * (j as f64 - 5.0), 1.0);
                let ray = Ray { origin: Vec3::new(0.0, 0.0, 0.2), direction: UnitVec3::new("d", d).unwrap() };
                let (hit, cross) = (b.hit(&ray).map(|h| h.distance_m), g.crossing(&ray));
                assert_eq!(hit.is_some(), cross.is_some(), "tilt {tilt}, ray {d:?}");
                if let (Some(h), Some(c)) = (hit, cross) {
                    assert!((h - c).abs() < 1e-12);
                }
            }
        }
        let g = Ghost::of(&board(0.0));
        assert!(g.between(Vec3::new(0.1, 0.0, 1.0), Vec3::new(0.1, 0.0, 5.0)));
        assert!(!g.between(Vec3::new(0.1, 0.0, 1.0), Vec3::new(0.1, 0.0, 2.9)));
        assert!(!g.between(Vec3::new(1.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 5.0)));
    }

    #[test]
    fn paired_sums_give_the_covariance_of_the_means() {
        // Paths (total, blocked): cov of the samples over n − 1, of the means over n more.
        let pairs = [(1.0, 0.0), (3.0, 1.0), (2.0, 0.5), (6.0, 2.5)];
        let mut s = GhostSums::default();
        for (total, d) in pairs {
            let mut t = GhostTally::default();
            t.tally.path_multiple = total;
            t.blocked[2] = d;
            s.add(&t);
        }
        let n = pairs.len() as f64;
        let (mt, md) =
            (pairs.iter().map(|p| p.0).sum::<f64>() / n, pairs.iter().map(|p| p.1).sum::<f64>() / n);
        let cov = pairs.iter().map(|p| (p.0 - mt) * (p.1 - md)).sum::<f64>() / (n - 1.0) / n;
        let b = s.blocked(2);
        assert!((b.covariance - cov).abs() < 1e-12, "{} vs {cov}", b.covariance);
        assert!((b.light.mean - md).abs() < 1e-12);
        assert_eq!(s.blocked(0).light, Estimate { mean: 0.0, stderr: 0.0 });
        // L(0, r0) = L_b − D is the mean of total − blocked, with its own sample error.
        let p = b.path_luminance(s.sums.estimate(6));
        let diffs: Vec<f64> = pairs.iter().map(|p| p.0 - p.1).collect();
        let md2 = diffs.iter().sum::<f64>() / n;
        let var = diffs.iter().map(|x| (x - md2).powi(2)).sum::<f64>() / (n - 1.0) / n;
        assert!((p.mean - md2).abs() < 1e-12 && (p.stderr - var.sqrt()).abs() < 1e-12, "{p:?}");
    }
}
