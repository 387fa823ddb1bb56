//! A pinhole camera: one ray per pixel through the camera's field of view (docs/model.md §1 frame,
//! §7 field of view in water).
//!
//! The image plane is at unit distance along +z; pixel (x, y) spans
//! `[x, x + 1] × [y, y + 1]` of a `width × height` grid whose edges are at `±tan(h/2)` and
//! `±tan(v/2)`, with `h`, `v` the horizontal and vertical field of view in water. Row 0 is the
//! top of the image (+y up in the scene).

use crate::{Camera, UnitVec3, Vec3};

/// Ray directions of a camera's pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pinhole {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    tan_half_h: f64,
    tan_half_v: f64,
}

impl Pinhole {
    /// The pinhole of `camera` at `width × height` pixels (the field of view in water keeps
    /// the camera's diagonal, the aspect ratio the resolution's).
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let t = (0.5 * camera.fov_diagonal_water_rad()).tan();
        let (w, h) = (f64::from(width), f64::from(height));
        let diag = w.hypot(h);
        Pinhole { width, height, tan_half_h: t * w / diag, tan_half_v: t * h / diag }
    }

    /// The direction through the image-plane point `(u, v)` in pixel units (`u` from the left
    /// edge, `v` from the top).
    pub fn ray(&self, u: f64, v: f64) -> UnitVec3 {
        let x = (2.0 * u / f64::from(self.width) - 1.0) * self.tan_half_h;
        let y = (1.0 - 2.0 * v / f64::from(self.height)) * self.tan_half_v;
        UnitVec3::new("pixel ray", Vec3::new(x, y, 1.0)).expect("a pixel ray has a direction")
    }

    /// `(tan(h/2), tan(v/2))` of the horizontal and vertical field of view in water.
    pub fn tan_half_angles(&self) -> (f64, f64) {
        (self.tan_half_h, self.tan_half_v)
    }

    /// The ray through the centre of pixel `(x, y)`.
    pub fn centre_ray(&self, x: u32, y: u32) -> UnitVec3 {
        self.ray(f64::from(x) + 0.5, f64::from(y) + 0.5)
    }

    /// The pixel `(u, v)` position where direction `d` (z > 0) meets the image plane.
    pub fn project(&self, d: Vec3) -> (f64, f64) {
        let u = (d.x / d.z / self.tan_half_h + 1.0) * 0.5 * f64::from(self.width);
        let v = (1.0 - d.y / d.z / self.tan_half_v) * 0.5 * f64::from(self.height);
        (u, v)
    }

    /// `cos θ` of the ray through `(u, v)` against the optical axis (for the `cos⁴` fall-off).
    pub fn cos_to_axis(&self, u: f64, v: f64) -> f64 {
        self.ray(u, v).get().z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper;

    #[test]
    fn corners_span_the_diagonal_field_of_view() {
        let cam = paper::camera();
        let p = Pinhole::new(&cam, 640, 480);
        // The image corner's ray makes half the diagonal field of view (70°) with the axis.
        let corner = p.ray(0.0, 0.0).get();
        assert!((corner.z.acos().to_degrees() - 35.0).abs() < 1e-9);
        // The centre of an odd image is on the axis.
        let p = Pinhole::new(&cam, 641, 481);
        assert_eq!(p.centre_ray(320, 240).get(), Vec3::Z);
        let (u, v) = p.project(p.ray(100.25, 33.5).get());
        assert!((u - 100.25).abs() < 1e-9 && (v - 33.5).abs() < 1e-9);
    }
}
