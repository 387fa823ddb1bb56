//! The target board: a Lambertian rectangle on the camera axis, facing the camera or tilted,
//! plain or printed with the black-white strips of the paper's Figure 9 (docs/model.md §9).

use crate::{Ray, Vec3};

/// What is printed on the board.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pattern {
    /// One reflectance all over.
    Plain,
    /// Black and white bands of `band_m` [m], white first from the board's left (or top)
    /// edge; black has reflectance `black_reflectance`.
    Strips {
        /// Band width [m] (the paper's 0.1 m).
        band_m: f64,
        /// Bands run up and down (`true`: the stripes alternate across x) or across.
        vertical: bool,
        /// Reflectance of the black bands.
        black_reflectance: f64,
    },
}

/// A board of `width × height` \[m\] centred on the axis at `range_m`, turned by `tilt_rad`
/// about the vertical axis (0: facing the camera; positive: its right edge comes nearer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Board {
    /// Centre [m].
    pub centre_m: Vec3,
    /// Width along the board's own x [m].
    pub width_m: f64,
    /// Height [m].
    pub height_m: f64,
    /// Rotation about y [rad].
    pub tilt_rad: f64,
    /// Reflectance of the board (of its white bands, if striped).
    pub reflectance: f64,
    /// The print.
    pub pattern: Pattern,
}

/// Where a ray meets the board.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardHit {
    /// Distance along the ray [m].
    pub distance_m: f64,
    /// Reflectance at the hit.
    pub reflectance: f64,
}

impl Board {
    fn axes(&self) -> (Vec3, Vec3, Vec3) {
        // A board facing the camera skips the sine and cosine: the Monte Carlo asks at every
        // stretch of every path. sin(±0) = ±0, so the axes are the same to the bit.
        let (s, c) = if self.tilt_rad == 0.0 { (self.tilt_rad, 1.0) } else { self.tilt_rad.sin_cos() };
        let across = Vec3::new(c, 0.0, -s);
        let up = Vec3::Y;
        let normal = Vec3::new(s, 0.0, c); // points away from the camera at tilt 0
        (across, up, normal)
    }

    /// The hit of `ray` on the board, if any.
    pub fn hit(&self, ray: &Ray) -> Option<BoardHit> {
        let (across, up, normal) = self.axes();
        let d = ray.direction.get();
        let denom = d.dot(normal);
        if denom.abs() < 1e-12 {
            return None;
        }
        let t = (self.centre_m - ray.origin).dot(normal) / denom;
        if t <= 0.0 {
            return None;
        }
        let local = ray.at(t) - self.centre_m;
        let (u, v) = (local.dot(across), local.dot(up));
        if u.abs() > 0.5 * self.width_m || v.abs() > 0.5 * self.height_m {
            return None;
        }
        let reflectance = match self.pattern {
            Pattern::Plain => self.reflectance,
            Pattern::Strips { band_m, vertical, black_reflectance } => {
                let along = if vertical { u + 0.5 * self.width_m } else { 0.5 * self.height_m - v };
                if ((along / band_m).floor() as i64) % 2 == 0 { self.reflectance } else { black_reflectance }
            }
        };
        Some(BoardHit { distance_m: t, reflectance })
    }

    /// The unit normal of the board's plane, pointing away from the camera at tilt 0.
    pub fn normal(&self) -> Vec3 {
        self.axes().2
    }

    /// Whether the camera (the origin) is on the lit face's side and not inside the board's
    /// plane: the board must face the camera.
    pub fn faces_camera(&self) -> bool {
        let (_, _, normal) = self.axes();
        self.centre_m.dot(normal) > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::UnitVec3;

    fn ray(x: f64, y: f64) -> Ray {
        Ray { origin: Vec3::ZERO, direction: UnitVec3::new("r", Vec3::new(x, y, 1.0)).unwrap() }
    }

    #[test]
    fn facing_board() {
        let b = Board {
            centre_m: Vec3::new(0.0, 0.0, 2.0),
            width_m: 0.54,
            height_m: 0.45,
            tilt_rad: 0.0,
            reflectance: 0.6,
            pattern: Pattern::Plain,
        };
        let h = b.hit(&ray(0.0, 0.0)).unwrap();
        assert!((h.distance_m - 2.0).abs() < 1e-12 && h.reflectance == 0.6);
        // The edge: x = 0.27 m at z = 2 is tan = 0.135.
        assert!(b.hit(&ray(0.134, 0.0)).is_some());
        assert!(b.hit(&ray(0.136, 0.0)).is_none());
        assert!(b.faces_camera());
    }

    #[test]
    fn strips_alternate_every_band() {
        let b = Board {
            centre_m: Vec3::new(0.0, 0.0, 1.0),
            width_m: 1.0,
            height_m: 0.4,
            tilt_rad: 0.0,
            reflectance: 0.9,
            pattern: Pattern::Strips { band_m: 0.1, vertical: true, black_reflectance: 0.05 },
        };
        // x from −0.5: bands [−0.5, −0.4) white, [−0.4, −0.3) black, …
        assert_eq!(b.hit(&ray(-0.45, 0.0)).unwrap().reflectance, 0.9);
        assert_eq!(b.hit(&ray(-0.35, 0.0)).unwrap().reflectance, 0.05);
        // x = 0.15: 0.65 m from the left edge, band 6, white.
        assert_eq!(b.hit(&ray(0.15, 0.0)).unwrap().reflectance, 0.9);
    }

    #[test]
    fn tilted_board_is_hit_further_on_one_side() {
        let b = Board {
            centre_m: Vec3::new(0.0, 0.0, 2.0),
            width_m: 0.54,
            height_m: 0.45,
            tilt_rad: 0.5,
            reflectance: 0.6,
            pattern: Pattern::Plain,
        };
        // A positive tilt turns the board's right edge towards the camera.
        let left = b.hit(&ray(-0.05, 0.0)).unwrap().distance_m;
        let right = b.hit(&ray(0.05, 0.0)).unwrap().distance_m;
        assert!(left > right, "{left} {right}");
    }
}
