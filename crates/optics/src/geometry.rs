//! Points, directions, rays and the beam cone (docs/model.md §1 frame, §4 cone test, §6 splitting).
//!
//! The frame is the camera's: origin at the camera, +z the optical axis, x right, y up.

use crate::error::Error;

/// A point or vector in the camera frame \[m\].
pub type Vec3 = glam::DVec3;

/// A direction of unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitVec3(Vec3);

impl UnitVec3 {
    /// The optical axis, +z.
    pub const Z: UnitVec3 = UnitVec3(Vec3::Z);

    /// Normalises `v`; `quantity` names it in the error when `v` is zero or not finite.
    pub fn new(quantity: &'static str, v: Vec3) -> Result<Self, Error> {
        if !v.is_finite() {
            return Err(Error::NonFiniteVector { quantity, x: v.x, y: v.y, z: v.z });
        }
        let len = v.length();
        if len == 0.0 || !len.is_finite() {
            return Err(Error::ZeroDirection { quantity, x: v.x, y: v.y, z: v.z });
        }
        Ok(UnitVec3(v / len))
    }

    /// The direction as a plain vector.
    pub fn get(self) -> Vec3 {
        self.0
    }
}

/// Checks that a position is finite.
pub fn finite_point(quantity: &'static str, p: Vec3) -> Result<Vec3, Error> {
    if p.is_finite() { Ok(p) } else { Err(Error::NonFiniteVector { quantity, x: p.x, y: p.y, z: p.z }) }
}

/// A half-line `origin + s · direction`, `s >= 0` \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Start point \[m\].
    pub origin: Vec3,
    /// Unit direction.
    pub direction: UnitVec3,
}

impl Ray {
    /// The point at distance `s` \[m\] along the ray.
    pub fn at(&self, s: f64) -> Vec3 {
        self.origin + self.direction.get() * s
    }

    /// Distance along the ray \[m\] of the point nearest to `p` (may be negative: behind the
    /// origin).
    pub fn closest_approach(&self, p: Vec3) -> f64 {
        (p - self.origin).dot(self.direction.get())
    }

    /// Distance \[m\] from `p` to the whole line through the ray (the miss distance).
    pub fn distance_to_line(&self, p: Vec3) -> f64 {
        (self.at(self.closest_approach(p)) - p).length()
    }

    /// Distance \[m\] from `p` to the half-line.
    pub fn distance_to(&self, p: Vec3) -> f64 {
        let s = self.closest_approach(p).max(0.0);
        (self.at(s) - p).length()
    }
}

/// A circular cone of light: apex at the source, axis along the aim, half-angle `φ/2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    /// Apex (the source position) \[m\].
    pub apex: Vec3,
    /// Unit axis (the aim).
    pub axis: UnitVec3,
    /// Cosine of the half apex angle, `cos(φ/2)`.
    pub cos_half_angle: f64,
}

impl Cone {
    /// The cone of a beam of full divergence `divergence_rad` (φ) aimed along `axis`.
    pub fn new(apex: Vec3, axis: UnitVec3, divergence_rad: f64) -> Self {
        Cone { apex, axis, cos_half_angle: (0.5 * divergence_rad).cos() }
    }

    /// The cone's solid angle `2π (1 − cos(φ/2))` [sr].
    pub fn solid_angle_sr(&self) -> f64 {
        2.0 * std::f64::consts::PI * (1.0 - self.cos_half_angle)
    }

    /// Whether `p` lies inside the (forward) cone: its angle from the axis is at most `φ/2`.
    pub fn contains(&self, p: Vec3) -> bool {
        let d = p - self.apex;
        let along = d.dot(self.axis.get());
        // along >= cos · |d| written without a square root; along must be positive first.
        along > 0.0 && along * along >= self.cos_half_angle * self.cos_half_angle * d.length_squared()
    }

    /// Whether `p` lies in front of the source: angle from the axis at most 90°.
    pub fn in_front(&self, p: Vec3) -> bool {
        (p - self.apex).dot(self.axis.get()) >= 0.0
    }

    /// Distances along `ray` where it crosses the cone's surface (either nappe: a spurious
    /// crossing of the backward nappe only adds a harmless split point) or the plane through
    /// the apex normal to the axis (where the hemisphere of the spread light ends).
    /// Calls `push` with each crossing at `s > 0`.
    pub fn crossings(&self, ray: &Ray, mut push: impl FnMut(f64)) {
        let a = self.axis.get();
        let d = ray.direction.get();
        let w = ray.origin - self.apex;
        let cos2 = self.cos_half_angle * self.cos_half_angle;
        let da = d.dot(a);
        let wa = w.dot(a);
        // ((w + s d)·a)² = cos² |w + s d|²  ⇒  A s² + 2 B s + C = 0.
        let qa = da * da - cos2;
        let qb = da * wa - cos2 * d.dot(w);
        let qc = wa * wa - cos2 * w.length_squared();
        let scale = 1.0 + w.length_squared();
        if qa.abs() > 1e-14 {
            let disc = qb * qb - qa * qc;
            if disc >= 0.0 {
                let root = disc.sqrt();
                // The numerically stable pair of roots.
                let q = -(qb + qb.signum() * root);
                if q != 0.0 {
                    push_positive(q / qa, &mut push);
                    push_positive(qc / q, &mut push);
                } else {
                    push_positive(0.0, &mut push);
                }
            }
        } else if qb.abs() > 1e-14 * scale {
            push_positive(-qc / (2.0 * qb), &mut push);
        }
        if da.abs() > 1e-14 {
            push_positive(-wa / da, &mut push);
        }
    }
}

fn push_positive(s: f64, push: &mut impl FnMut(f64)) {
    if s.is_finite() && s > 0.0 {
        push(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cones_solid_angle() {
        // 2π (1 − cos 0.07) = 0.015387 sr by hand; a hemisphere is 2π.
        let c = Cone::new(Vec3::ZERO, UnitVec3::Z, 0.14);
        assert!((c.solid_angle_sr() - 0.015_387).abs() < 1e-6);
        let h = Cone { apex: Vec3::ZERO, axis: UnitVec3::Z, cos_half_angle: 0.0 };
        assert!((h.solid_angle_sr() - 2.0 * std::f64::consts::PI).abs() < 1e-15);
    }

    fn paper_cone() -> Cone {
        // The paper's source: 1.35 m off axis, aimed at the design point 5.10 m out, φ = 0.14 rad.
        let apex = Vec3::new(1.35, 0.0, 0.0);
        let axis = UnitVec3::new("aim", Vec3::new(0.0, 0.0, 5.10) - apex).unwrap();
        Cone::new(apex, axis, 0.14)
    }

    #[test]
    fn aim_point_is_inside_and_camera_outside() {
        let cone = paper_cone();
        assert!(cone.contains(Vec3::new(0.0, 0.0, 5.10)));
        assert!(!cone.contains(Vec3::ZERO));
        assert!(cone.in_front(Vec3::new(0.0, 0.0, 0.1)));
        assert!(!cone.in_front(Vec3::new(3.0, 0.0, -1.0)));
    }

    #[test]
    fn crossings_are_where_containment_changes() {
        let cone = paper_cone();
        let ray = Ray { origin: Vec3::ZERO, direction: UnitVec3::Z };
        let mut cuts = Vec::new();
        cone.crossings(&ray, |s| cuts.push(s));
        cuts.sort_by(f64::total_cmp);
        // Brute force: walk the axis in 1e-5 m steps and record every change of containment.
        let mut changes = Vec::new();
        let mut inside = cone.contains(ray.at(0.0));
        for i in 1..2_000_000 {
            let s = i as f64 * 1e-5;
            let now = cone.contains(ray.at(s));
            if now != inside {
                changes.push(s);
                inside = now;
            }
        }
        assert_eq!(changes.len(), 2, "the axis enters and leaves the beam once");
        for c in changes {
            assert!(cuts.iter().any(|s| (s - c).abs() < 2e-5), "crossing near {c} m in {cuts:?}");
        }
    }

    #[test]
    fn plane_crossing_behind_camera_is_not_reported() {
        // A source aimed away from the axis: its front plane crosses the axis at s > 0.
        let apex = Vec3::new(1.0, 0.0, 0.0);
        let axis = UnitVec3::new("aim", Vec3::new(1.0, 0.0, -1.0)).unwrap();
        let cone = Cone::new(apex, axis, 0.5);
        let ray = Ray { origin: Vec3::ZERO, direction: UnitVec3::Z };
        let mut cuts = Vec::new();
        cone.crossings(&ray, |s| cuts.push(s));
        // (s ẑ − (1,0,0))·(1,0,−1)/√2 = 0 ⇒ s = −1: behind the camera, so only cone roots.
        assert!(cuts.iter().all(|&s| s > 0.0));
    }

    #[test]
    fn zero_direction_is_an_error() {
        assert!(matches!(UnitVec3::new("aim", Vec3::ZERO), Err(Error::ZeroDirection { .. })));
        assert!(matches!(
            UnitVec3::new("aim", Vec3::new(f64::NAN, 0.0, 1.0)),
            Err(Error::NonFiniteVector { .. })
        ));
    }

    #[test]
    fn ray_distance() {
        let ray = Ray { origin: Vec3::ZERO, direction: UnitVec3::Z };
        assert!((ray.distance_to(Vec3::new(1.35, 0.0, 3.0)) - 1.35).abs() < 1e-15);
        assert!((ray.distance_to(Vec3::new(0.0, 0.0, -2.0)) - 2.0).abs() < 1e-15);
    }
}
