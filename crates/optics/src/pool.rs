//! The pool's walls and floor as Lambertian planes (the paper's pool is 8 m × 3.6 m × 2 m,
//! docs/model.md §9). The water surface ends a line of sight without sending light back.

use crate::{Ray, Vec3};

/// An axis-aligned pool around the camera: `x ∈ [x_min, x_max]` (walls), `y ∈ [y_min, y_max]`
/// (floor at `y_min`, water surface at `y_max`), `z <= z_max` (the far wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pool {
    /// Left wall [m].
    pub x_min: f64,
    /// Right wall [m].
    pub x_max: f64,
    /// Floor [m].
    pub y_min: f64,
    /// Water surface [m].
    pub y_max: f64,
    /// Far wall [m].
    pub z_max: f64,
    /// Reflectance of walls and floor.
    pub reflectance: f64,
}

/// What a ray meets in the pool.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoolHit {
    /// A wall or the floor, at a distance [m].
    Wall(f64),
    /// The water surface, at a distance [m]: the line of sight ends, nothing comes back.
    Surface(f64),
}

impl Pool {
    /// The paper's pool, 8 m long (along the axis), 3.6 m wide and 2 m deep, with the camera
    /// `camera_from_near_wall_m` from the near wall, centred across and at mid-depth.
    pub fn paper(camera_from_near_wall_m: f64, reflectance: f64) -> Self {
        Pool {
            x_min: -1.8,
            x_max: 1.8,
            y_min: -1.0,
            y_max: 1.0,
            z_max: 8.0 - camera_from_near_wall_m,
            reflectance,
        }
    }

    /// Whether `p` is inside the pool's water.
    pub fn contains(&self, p: Vec3) -> bool {
        p.x > self.x_min && p.x < self.x_max && p.y > self.y_min && p.y < self.y_max && p.z < self.z_max
    }

    /// The first wall, floor or surface along `ray` (which starts inside).
    pub fn hit(&self, ray: &Ray) -> Option<PoolHit> {
        let d = ray.direction.get();
        let o = ray.origin;
        let mut best: Option<PoolHit> = None;
        let mut consider = |t: f64, hit: PoolHit| {
            if t > 0.0 && t.is_finite() {
                let cur = match best {
                    Some(PoolHit::Wall(b) | PoolHit::Surface(b)) => b,
                    None => f64::INFINITY,
                };
                if t < cur {
                    best = Some(hit);
                }
            }
        };
        if d.x != 0.0 {
            for x in [self.x_min, self.x_max] {
                let t = (x - o.x) / d.x;
                consider(t, PoolHit::Wall(t));
            }
        }
        if d.y != 0.0 {
            let t = (self.y_min - o.y) / d.y;
            consider(t, PoolHit::Wall(t));
            let t = (self.y_max - o.y) / d.y;
            consider(t, PoolHit::Surface(t));
        }
        if d.z > 0.0 {
            let t = (self.z_max - o.z) / d.z;
            consider(t, PoolHit::Wall(t));
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::UnitVec3;

    #[test]
    fn axis_meets_the_far_wall() {
        let pool = Pool::paper(0.5, 0.3);
        let ray = Ray { origin: Vec3::ZERO, direction: UnitVec3::Z };
        assert_eq!(pool.hit(&ray), Some(PoolHit::Wall(7.5)));
        let up = Ray { origin: Vec3::ZERO, direction: UnitVec3::new("u", Vec3::new(0.0, 1.0, 0.2)).unwrap() };
        assert!(matches!(pool.hit(&up), Some(PoolHit::Surface(t)) if (t - 1.0198).abs() < 1e-3));
        assert!(pool.contains(Vec3::new(1.0, 0.0, 5.0)) && !pool.contains(Vec3::new(2.0, 0.0, 5.0)));
    }
}
