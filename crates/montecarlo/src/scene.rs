//! The scene photons move in (issue: Monte Carlo): homogeneous water, point lamps with top-hat
//! cones (docs/model.md §3), and the surfaces of the renderer (docs/model.md §9): the Lambertian target board
//! with its print, the pool's walls and floor, a backdrop wall. The water surface of the pool
//! ends a path: nothing comes back from the air.
//!
//! Only the board can stand between a point in the water and a lamp: the pool is a convex box
//! with the lamps inside, and a backdrop is a plane behind everything else.

use uwllf_optics::{Backdrop, Board, Cone, LightSource, Pool, PoolHit, Ray, UnitVec3, Vec3, Water};

use crate::error::McError;

/// A lamp as transport sees it: a point, its cone, and its intensity averaged over the
/// camera's exposure (docs/model.md §3: a pulsed lamp counts with its duty cycle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lamp {
    /// Position [m].
    pub position_m: Vec3,
    /// The beam's cone.
    pub cone: Cone,
    /// Intensity within the cone, exposure-averaged [cd].
    pub intensity_cd: f64,
}

/// What kind of surface a path met.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceKind {
    /// The target board.
    Target,
    /// A pool wall or the floor.
    Wall,
    /// The backdrop wall of the scenario.
    Backdrop,
}

/// A reflecting (Lambertian) surface where a ray meets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Unit normal on the side the ray came from.
    pub normal: Vec3,
    /// Reflectance at the point.
    pub reflectance: f64,
    /// Which surface.
    pub kind: SurfaceKind,
}

/// The end of a straight stretch of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boundary {
    /// Distance along the ray [m]; ∞ when the ray runs on through open water.
    pub distance_m: f64,
    /// The surface there; `None` for open water or the (absorbing) water surface.
    pub surface: Option<Surface>,
}

/// The scene of one Monte Carlo run.
#[derive(Debug, Clone)]
pub struct McScene {
    water: Water,
    lamps: Vec<Lamp>,
    board: Option<Board>,
    pool: Option<Pool>,
    backdrop: Option<Backdrop>,
}

impl McScene {
    /// The scene of `water` lit by `sources` over a camera exposure of `exposure_s` [s], with
    /// the surfaces given. The camera is at the origin and must be in the water.
    pub fn new(
        water: Water,
        sources: &[LightSource],
        exposure_s: f64,
        board: Option<Board>,
        pool: Option<Pool>,
        backdrop: Option<Backdrop>,
    ) -> Result<Self, McError> {
        if sources.is_empty() {
            return Err(McError::NoSources);
        }
        let lamps: Vec<Lamp> = sources
            .iter()
            .map(|s| Lamp {
                position_m: s.position_m(),
                cone: s.cone(),
                intensity_cd: s.exposure_averaged_intensity_cd(exposure_s),
            })
            .collect();
        if let Some(pool) = &pool {
            if !pool.contains(Vec3::ZERO) {
                return Err(McError::OutsidePool { what: "camera".into(), position_m: Vec3::ZERO });
            }
            if let Some(b) = &board
                && !pool.contains(b.centre_m)
            {
                return Err(McError::OutsidePool { what: "the target board".into(), position_m: b.centre_m });
            }
            for (s, lamp) in sources.iter().zip(&lamps) {
                if !pool.contains(lamp.position_m) {
                    return Err(McError::OutsidePool {
                        what: s.name().to_string(),
                        position_m: lamp.position_m,
                    });
                }
            }
        }
        Ok(McScene { water, lamps, board, pool, backdrop })
    }

    /// A scene of lamps given directly (cones of any half-angle up to a hemisphere: two
    /// opposite hemispheres make an isotropic source), with no surfaces.
    pub fn with_lamps(water: Water, lamps: Vec<Lamp>) -> Result<Self, McError> {
        if lamps.is_empty() {
            return Err(McError::NoSources);
        }
        Ok(McScene { water, lamps, board: None, pool: None, backdrop: None })
    }

    /// The water.
    pub fn water(&self) -> &Water {
        &self.water
    }

    /// The lamps.
    pub fn lamps(&self) -> &[Lamp] {
        &self.lamps
    }

    /// The target board, if any.
    pub fn board(&self) -> Option<&Board> {
        self.board.as_ref()
    }

    /// The pool, if any.
    pub fn pool(&self) -> Option<&Pool> {
        self.pool.as_ref()
    }

    /// The backdrop, if any.
    pub fn backdrop(&self) -> Option<&Backdrop> {
        self.backdrop.as_ref()
    }

    /// The same scene without its target board: the background of the apparent contrast.
    pub fn without_board(&self) -> Self {
        McScene { board: None, ..self.clone() }
    }

    /// Where `ray` (starting in the water) first meets a surface.
    pub fn boundary(&self, ray: &Ray) -> Boundary {
        let mut best = Boundary { distance_m: f64::INFINITY, surface: None };
        let d = ray.direction.get();
        if let Some(board) = &self.board
            && let Some(hit) = board.hit(ray)
        {
            let n = board.normal();
            let normal = if n.dot(d) > 0.0 { -n } else { n };
            best = Boundary {
                distance_m: hit.distance_m,
                surface: Some(Surface { normal, reflectance: hit.reflectance, kind: SurfaceKind::Target }),
            };
        }
        if let Some(pool) = &self.pool {
            match pool.hit(ray) {
                Some(PoolHit::Wall(t)) if t < best.distance_m => {
                    let p = ray.at(t);
                    best = Boundary {
                        distance_m: t,
                        surface: Some(Surface {
                            normal: wall_normal(pool, p),
                            reflectance: pool.reflectance,
                            kind: SurfaceKind::Wall,
                        }),
                    };
                }
                Some(PoolHit::Surface(t)) if t < best.distance_m => {
                    best = Boundary { distance_m: t, surface: None };
                }
                _ => {}
            }
        }
        if let Some(backdrop) = &self.backdrop
            && d.z > 0.0
        {
            let t = (backdrop.range_m() - ray.origin.z) / d.z;
            if t > 0.0 && t < best.distance_m {
                best = Boundary {
                    distance_m: t,
                    surface: Some(Surface {
                        normal: Vec3::NEG_Z,
                        reflectance: backdrop.reflectance(),
                        kind: SurfaceKind::Backdrop,
                    }),
                };
            }
        }
        best
    }

    /// Whether the straight line from `point` to `lamp` is clear of the board.
    pub fn lamp_visible(&self, point: Vec3, lamp: &Lamp) -> bool {
        self.clear_of_board(point, lamp.position_m)
    }

    /// Whether the segment from `a` to `b` is clear of the board; a hit within 1e-12 of the
    /// segment's length at `b` does not count (`b` may lie on the board: the end of a line
    /// of sight).
    pub fn clear_of_board(&self, a: Vec3, b: Vec3) -> bool {
        let Some(board) = &self.board else { return true };
        let to = b - a;
        let l = to.length();
        let Ok(direction) = UnitVec3::new("shadow ray", to) else { return true };
        !matches!(board.hit(&Ray { origin: a, direction }), Some(h) if h.distance_m < l * (1.0 - 1e-12))
    }
}

/// The inward normal of the pool wall (or floor) nearest `p`.
fn wall_normal(pool: &Pool, p: Vec3) -> Vec3 {
    let candidates = [
        ((p.x - pool.x_min).abs(), Vec3::X),
        ((pool.x_max - p.x).abs(), Vec3::NEG_X),
        ((p.y - pool.y_min).abs(), Vec3::Y),
        ((pool.z_max - p.z).abs(), Vec3::NEG_Z),
    ];
    candidates.into_iter().min_by(|a, b| a.0.total_cmp(&b.0)).map(|c| c.1).expect("four walls")
}

/// The stretch `[a, b]` of the segment `origin + t·direction`, `t ∈ [0, length]`, inside the
/// cone (a forward cone is convex, so a line meets it in one interval at most).
pub fn beam_interval(cone: &Cone, ray: &Ray, length: f64) -> Option<(f64, f64)> {
    let mut cuts = [0.0; 6];
    let mut n = 1;
    cone.crossings(ray, |s| {
        if s < length && n < cuts.len() - 1 {
            cuts[n] = s;
            n += 1;
        }
    });
    cuts[1..n].sort_by(f64::total_cmp);
    let mut inside: Option<(f64, f64)> = None;
    for k in 0..n {
        let a = cuts[k];
        let b = if k + 1 < n { cuts[k + 1] } else { length };
        if b <= a {
            continue;
        }
        let probe = if b.is_finite() { 0.5 * (a + b) } else { a + 1.0 + a.abs() };
        if cone.contains(ray.at(probe)) {
            inside = Some(match inside {
                Some((lo, _)) => (lo, b),
                None => (a, b),
            });
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::{Pattern, paper};

    fn board(range: f64) -> Board {
        Board {
            centre_m: Vec3::new(0.0, 0.0, range),
            width_m: 0.54,
            height_m: 0.45,
            tilt_rad: 0.0,
            reflectance: 0.6,
            pattern: Pattern::Plain,
        }
    }

    #[test]
    fn the_axis_meets_the_board_then_the_far_wall() {
        let water = paper::water(paper::ALBEDO);
        let lamp = paper::source(0.12, paper::I_A_CD);
        let pool = Pool::paper(0.5, 0.3);
        let scene =
            McScene::new(water, &[lamp], 0.04, Some(board(3.0)), Some(pool), None).expect("valid scene");
        let axis = Ray { origin: Vec3::ZERO, direction: UnitVec3::Z };
        let hit = scene.boundary(&axis);
        assert_eq!(hit.distance_m, 3.0);
        let s = hit.surface.unwrap();
        assert_eq!((s.kind, s.normal, s.reflectance), (SurfaceKind::Target, Vec3::NEG_Z, 0.6));
        let far = scene.without_board().boundary(&axis);
        assert_eq!(far.distance_m, 7.5);
        assert_eq!(far.surface.unwrap().normal, Vec3::NEG_Z);
    }

    #[test]
    fn the_board_shadows_what_lies_behind_it() {
        let water = paper::water(paper::ALBEDO);
        let lamp = paper::source(0.12, paper::I_A_CD);
        let scene = McScene::new(water, &[lamp], 0.04, Some(board(3.0)), None, None).unwrap();
        let lamp = scene.lamps()[0];
        // The lamp is at x = 1.35 m, z = 0: a point straight behind the board's near edge is
        // hidden, one in front of it is not.
        assert!(!scene.lamp_visible(Vec3::new(-0.2, 0.0, 4.0), &lamp));
        assert!(scene.lamp_visible(Vec3::new(0.0, 0.0, 2.5), &lamp));
    }

    #[test]
    fn a_lamp_outside_the_pool_is_refused() {
        let water = paper::water(paper::ALBEDO);
        let lamp = paper::source(0.12, paper::I_A_CD); // x = 1.35 m, inside the 3.6 m pool
        let narrow = Pool { x_max: 1.0, ..Pool::paper(0.5, 0.3) };
        let err = McScene::new(water, &[lamp], 0.04, None, Some(narrow), None).unwrap_err();
        assert!(err.to_string().contains("outside the pool"), "{err}");
    }

    #[test]
    fn the_axis_crosses_the_paper_beam_once() {
        let s = paper::source(paper::PHI_A_RAD, paper::I_A_CD);
        let ray = Ray { origin: Vec3::ZERO, direction: UnitVec3::Z };
        let (a, b) = beam_interval(&s.cone(), &ray, f64::INFINITY).expect("the axis crosses the beam");
        // The aim point 5.10 m is inside it.
        assert!(a < 5.10 && b > 5.10);
        // Cut at 5 m: the stretch ends there.
        assert_eq!(beam_interval(&s.cone(), &ray, 5.0).unwrap().1, 5.0);
        // Cut before the beam: nothing.
        assert_eq!(beam_interval(&s.cone(), &ray, 0.5 * a), None);
    }
}
