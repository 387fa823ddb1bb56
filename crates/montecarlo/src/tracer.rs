//! Backward path tracing from the camera (issue: Monte Carlo): one sample of the radiance
//! [cd/m²] arriving at a point along a direction, split by what the light did on the way.
//!
//! A path is a chain of straight stretches, each ending at a surface (target board, pool
//! wall, backdrop) or running on through open water. On every stretch:
//!
//! - **light scattered in the water** (next-event estimation over the stretch): for each lamp,
//!   the direct beam `I/l² e^{−c l}`, scattered once by `b p(θ)` towards the path and carried
//!   back by `e^{−c t}`, integrated over the part of the stretch inside the lamp's cone. The
//!   distance `t` comes from three strategies, one sample each, combined by the balance
//!   heuristic of multiple importance sampling (Veach 1997): **equiangular** sampling towards
//!   the lamp (Kulla & Fajardo 2012), clipped to the cone, which follows the `1/l²` of a lamp
//!   the stretch passes close to; **phase-weighted equiangular** sampling, which follows
//!   `p(θ)/l²` where the stretch looks along a beam at its lamp (`crate::glow`); and **free
//!   flight**, `c e^{−c t}`, which follows the transmittance;
//! - **light reflected by the surface** at its end (Lambertian `ρ/π`, next-event estimation to
//!   each lamp whose cone holds the point and which the board does not hide), carried back by
//!   the transmittance of the whole stretch;
//! - **the next vertex**: the free-flight distance decides. Short of the surface the path
//!   scatters in the water (weight `ω₀`); otherwise it reflects off the surface (weight `ρ`)
//!   or ends (open water, the water's surface).
//!
//! **Splitting at the board.** On the camera's own ray, where it ends on the target board at
//! `R`, the path takes both branches instead of one: it goes on from the board with the weight
//! `e^{−c R}` (the chance the free flight gave it) and scatters in the water at a distance
//! drawn from the exponential cut at `R`, with the weight `1 − e^{−c R}`. Each branch's
//! expectation is the unsplit path's on that branch, so the sum is unbiased; but the board's
//! scattered light, which the free flight reached with probability `e^{−7}` at the paper's
//! design range, is now gathered by every path that sees the board (`L_T` where the board is
//! lit by scattered light only; BENCHMARKS.md, "Splitting at the board").
//!
//! A new direction, in the water or off a surface, is drawn from the vertex's own lobe (the
//! phase function; the cosine) with probability [`LOBE_SHARE`], or about the direction to a
//! lamp: the angle uniform in `[0, 0.5 rad]`, or **glow-directed**, `∝ P(α) = ∫_α^π p dθ`,
//! which follows the lamp's forward glow (`crate::glow`). The balance heuristic over all keeps
//! the weight `f/pdf` below `1/LOBE_SHARE = 1.25`. A stretch passing a distance `D` from a
//! point lamp gets an in-water estimate ∝ `1/D`, and one looking along a beam at its lamp an
//! estimate `∝ α^{−1.33}` in Petzold's water; drawn from the lobe alone, both have an
//! infinite variance, the lamp-directed densities make it finite.
//!
//! Two choices keep the weights of long paths from spreading (measured with
//! `cargo run --release -p uwllf-montecarlo --example estimators`, BENCHMARKS.md):
//! - the lobe's share is 0.8, not ½: with ½ a direction drawn from the phase function far
//!   from the lamps weighs 2, so the mean square weight grew by `2 ω₀² = 1.39` a vertex along
//!   the forward-scattered paths to the target and back, which carry most of its light;
//! - Russian roulette starts at a weight of [`ROULETTE_WEIGHT`] = 2e-4, and plays after the
//!   estimates of the stretch a direction has just opened, not before: a survivor carries
//!   the floor's weight into a lamp's glow of up to 1e9 cd/m² (looking straight at the lamp
//!   from inside its beam), so a higher floor, or roulette on a direction of small weight
//!   aimed into the glow, turned the few paths that reach it into a heavy tail.
//!
//! **Splitting in the glow** ([`Strategies::glow_splitting`]): the backward paths that carry
//! most of the board's light at the paper's design range leave the board towards a lamp and
//! follow its beam back, turning a degree or two a vertex; the glow each stretch sees grows
//! tenfold a vertex as the path closes in (the transmittance the path no longer pays). Unsplit,
//! the 0.5 % heaviest of them held 91–95 % of `L_T`'s sum. A path whose light has grown
//! [`GLOW_SPLIT_GROWTH`] times over the first it gathered goes on as several paths of a part of
//! its weight (unbiased: each copy's expectation is the path's), so that stretch of the
//! integral is drawn many times over.
//!
//! [`Tracer::with_split`] can leave the paths that start in the lamp's forward glow to the
//! light tracer (`crate::light_tracing`), the cross-check estimator.
//!
//! Surfaces and volume vertices both count as scattering events; `max_scatter = 1` gives exact
//! single scattering (the direct beam scattered once in the water, and the directly lit target
//! seen through the water). Russian roulette ends low-weight paths without bias.
//!
//! Everything is allocation-free: a path draws its numbers from the stream it is handed.

use rand::Rng;
use uwllf_optics::{PhaseFunction, Ray, UnitVec3, Vec3};

use crate::error::McError;
use crate::ghost::{Ghost, GhostTally, MAX_GHOSTS};
use crate::glow::{AngularInterval, GLOW_OFFSET_MAX_RAD, GlowSampler};
use crate::light_tracing::Split;
use crate::sampling::{PhaseSampler, cosine_direction, orthonormal_basis};
use crate::scene::{McScene, Surface, SurfaceKind, beam_interval};

/// Which sampling strategies a run uses; all on by default. Turning one off measures what it
/// buys (`cargo run --release -p uwllf-montecarlo --example strategies`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Strategies {
    /// Equiangular distance sampling towards each lamp, clipped to its cone.
    pub equiangular: bool,
    /// Free-flight distance sampling for the in-water next-event estimate.
    pub free_flight: bool,
    /// New directions drawn around the lamps' directions as well as from the phase function.
    pub lamp_directed: bool,
    /// Phase-weighted equiangular distances: the scattering angle towards each lamp drawn
    /// `∝ p(θ)` ([`GlowSampler::sample_angle`]).
    pub phase_equiangular: bool,
    /// Half of the lamp-directed directions drawn `∝ P(ψ)` about the lamp, for its forward
    /// glow ([`GlowSampler::sample_offset`]); needs `lamp_directed`.
    pub glow_directed: bool,
    /// Splitting at the board: a path whose first stretch (the camera's ray) ends on the
    /// target board goes on from both ends of the choice the free flight makes there, from
    /// the board with the stretch's transmittance `e^{−c R}` as its weight and in the water at
    /// a distance drawn short of the board with weight `1 − e^{−c R}`. Without it the free
    /// flight picks one, and at the paper's 7 optical lengths only `e^{−7}` of the paths
    /// reach the board to gather its scattered light.
    pub board_splitting: bool,
    /// Splitting in a lamp's glow: a path whose stretch has just gathered in-water light `x`
    /// (at its unsplit weight) goes on from its next water vertex as `n` paths of `1/n` its
    /// weight, `n` the growth of `x / (GLOW_SPLIT_GROWTH · x₀)` since its last split, `x₀`
    /// the first light it gathered (at least [`GLOW_SPLIT_FLOOR`] of the scene's scale), at
    /// most [`GLOW_SPLIT_MOST`] over the path. The paths that follow a beam back towards its
    /// lamp see a glow that grows tenfold a vertex; unsplit, a few of them carried most of
    /// the target's light (BENCHMARKS.md, "Splitting in the glow").
    pub glow_splitting: bool,
}

impl Strategies {
    /// Each strategy by its name (the field's) and whether it is on, in the fields' order.
    pub fn named(&self) -> [(&'static str, bool); 7] {
        [
            ("equiangular", self.equiangular),
            ("free_flight", self.free_flight),
            ("lamp_directed", self.lamp_directed),
            ("phase_equiangular", self.phase_equiangular),
            ("glow_directed", self.glow_directed),
            ("board_splitting", self.board_splitting),
            ("glow_splitting", self.glow_splitting),
        ]
    }
}

impl Default for Strategies {
    fn default() -> Self {
        Strategies {
            equiangular: true,
            free_flight: true,
            lamp_directed: true,
            phase_equiangular: true,
            glow_directed: true,
            board_splitting: true,
            glow_splitting: true,
        }
    }
}

/// How paths are traced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceSettings {
    /// Most scattering events (water and surfaces) on a path; 1: single scattering.
    pub max_scatter: u32,
    /// The strategies.
    pub strategies: Strategies,
}

impl TraceSettings {
    /// Settings after checking them.
    pub fn new(max_scatter: u32, strategies: Strategies) -> Result<Self, McError> {
        if max_scatter == 0 {
            return Err(McError::OutOfRange(uwllf_optics::OutOfRange {
                quantity: "max_scatter",
                value: 0.0,
                unit: "1",
                range: "1 … 4294967295",
            }));
        }
        if !strategies.equiangular && !strategies.free_flight {
            return Err(McError::NoDistanceStrategy);
        }
        Ok(TraceSettings { max_scatter, strategies })
    }
}

/// Share of new directions drawn from the vertex's lobe (phase function or cosine) where a
/// lamp can be aimed at (the rest are drawn around the lamps' directions); bounds the weight
/// `f/pdf` by 1.25.
pub const LOBE_SHARE: f64 = 0.8;

/// Widest angle about a lamp's direction that lamp-directed scattering draws, uniformly in
/// the angle \[rad\]: a density `1/(2π α_max sin α)` per steradian, singular at the lamp,
/// so that a stretch passing a distance `D ∝ α` from the point lamp, whose in-water estimate
/// goes as `1/D`, keeps a finite variance. The glow-directed directions share it.
const LAMP_CONE_RAD: f64 = GLOW_OFFSET_MAX_RAD;

/// Most paths one path from the camera becomes by splitting in the glow (beside the board's
/// two branches).
pub const GLOW_SPLIT_MOST: f64 = 64.0;

/// How far a stretch's light must outgrow the first a path gathered before the path splits
/// in two under [`Strategies::glow_splitting`]: 1e4 gave the most paths' worth a second on
/// the default scenario's axis at 5.1 m, against 1e2, 1e3, 3e3 and 1e5 (BENCHMARKS.md,
/// "Splitting in the glow").
pub const GLOW_SPLIT_GROWTH: f64 = 1e4;

/// The least first light [`GLOW_SPLIT_GROWTH`] is taken of, as a share of the scene's glow
/// scale `b c Σ I / 4π` (the light scattered once, evenly, within one attenuation length of
/// all its lamps' intensity): a path whose first light only grazed a beam does not split
/// wherever it goes after. 1e-8 keeps what splitting buys at 5.1 m in the default scenario and
/// costs little where it buys nothing (Henyey–Greenstein 0.8 at 3.5 m); 3e-6 lost the former.
pub const GLOW_SPLIT_FLOOR: f64 = 1e-8;

/// Below this path weight Russian roulette plays; survivors carry this weight.
pub const ROULETTE_WEIGHT: f64 = 2e-4;

/// Offset of a path leaving a surface, along its normal \[m\], so it does not meet the same
/// surface again at distance 0.
const SURFACE_OFFSET_M: f64 = 1e-9;

/// The radiance of one path, split four ways [cd/m²]. "Target" is light that met the target
/// board on the way; the rest is path luminance (water, walls, backdrop).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tally {
    /// The directly lit target seen straight through the water: its Beer–Lambert term.
    pub target_direct: f64,
    /// Every other path that met the target.
    pub target_scattered: f64,
    /// Light of a lamp's beam scattered once in the water, no surface on the way.
    pub path_single: f64,
    /// Everything else that never met the target (several events, walls, backdrop).
    pub path_multiple: f64,
    /// Vertices the path visited (surfaces and water), for the speed figure.
    pub vertices: u64,
}

impl Tally {
    /// The four parts in order: target direct, target scattered, path single, path multiple.
    pub fn parts(&self) -> [f64; 4] {
        [self.target_direct, self.target_scattered, self.path_single, self.path_multiple]
    }

    /// Light that met the target.
    pub fn target(&self) -> f64 {
        self.target_direct + self.target_scattered
    }

    /// Light that did not.
    pub fn path(&self) -> f64 {
        self.path_single + self.path_multiple
    }

    /// All of it.
    pub fn total(&self) -> f64 {
        self.target() + self.path()
    }
}

/// What a path has done so far, which decides where its light is tallied.
#[derive(Debug, Clone, Copy)]
struct History {
    events: u32,
    volume_events: u32,
    surface_events: u32,
    met_target: bool,
}

impl History {
    /// A path at the camera.
    const START: History = History { events: 0, volume_events: 0, surface_events: 0, met_target: false };

    /// Adds `x`, which has one event more than the history: in the water or at a surface.
    fn tally(&self, tally: &mut Tally, x: f64, in_water: bool, at_target: bool) {
        let (volume, surface) =
            (self.volume_events + u32::from(in_water), self.surface_events + u32::from(!in_water));
        if self.met_target || at_target {
            if volume == 0 && surface == 1 {
                tally.target_direct += x;
            } else {
                tally.target_scattered += x;
            }
        } else if volume == 1 && surface == 0 {
            tally.path_single += x;
        } else {
            tally.path_multiple += x;
        }
    }
}

/// A path on its way: the stretch it is about to draw, its weight and its roulette floor, and
/// what it has done so far.
#[derive(Debug, Clone, Copy)]
struct Walk {
    ray: Ray,
    beta: f64,
    floor: f64,
    history: History,
    /// Whether the glow is left to the light tracer: not on paths whose first turn, on the
    /// camera's ray, is small (see [`Tracer::with_split`]).
    glow_elsewhere: bool,
    /// The ghosts the path has passed through, a bit each (`crate::ghost`).
    crossed: u64,
    /// How many paths this one became a share of by splitting in the glow (its weight is
    /// already divided by it).
    split: f64,
    /// The in-water light of the stretch just drawn, at the weight the path would have
    /// unsplit [cd/m²].
    seen: f64,
    /// The first such light the path gathered that was not 0 (0 until then).
    first: f64,
}

impl Walk {
    /// A path leaving the camera at `origin` along `direction`.
    fn start(origin: Vec3, direction: UnitVec3) -> Self {
        Walk {
            ray: Ray { origin, direction },
            beta: 1.0,
            floor: ROULETTE_WEIGHT,
            history: History::START,
            glow_elsewhere: true,
            crossed: 0,
            split: 1.0,
            seen: 0.0,
            first: 0.0,
        }
    }
}

/// What a walk tells the ghost boards of its run (`crate::ghost`): nothing, for a plain run.
trait Ghosts {
    /// Where `ray`'s stretch of `length` crosses each ghost not yet `crossed` (∞ where not).
    fn crossings(&self, ray: &Ray, length: f64, crossed: u64) -> [f64; MAX_GHOSTS];
    /// The ghosts crossed once the path has gone `distance` along the stretch.
    fn crossed_by(&self, crossings: &[f64; MAX_GHOSTS], crossed: u64, distance: f64) -> u64;
    /// Light `x` gathered at `distance` along the stretch, from the lamp at `lamp` by way of
    /// `point`: blocked by each ghost already crossed, crossed short of `distance`, or standing
    /// between `point` and the lamp.
    fn note(
        &mut self,
        crossings: &[f64; MAX_GHOSTS],
        crossed: u64,
        distance: f64,
        point: Vec3,
        lamp: Vec3,
        x: f64,
    );
}

/// A run without ghosts.
struct NoGhosts;

impl Ghosts for NoGhosts {
    #[inline(always)]
    fn crossings(&self, _: &Ray, _: f64, _: u64) -> [f64; MAX_GHOSTS] {
        [f64::INFINITY; MAX_GHOSTS]
    }

    #[inline(always)]
    fn crossed_by(&self, _: &[f64; MAX_GHOSTS], crossed: u64, _: f64) -> u64 {
        crossed
    }

    #[inline(always)]
    fn note(&mut self, _: &[f64; MAX_GHOSTS], _: u64, _: f64, _: Vec3, _: Vec3, _: f64) {}
}

/// A run that notes what its ghosts block.
struct Noting<'g> {
    ghosts: &'g [Ghost],
    blocked: &'g mut [f64; MAX_GHOSTS],
}

impl Ghosts for Noting<'_> {
    fn crossings(&self, ray: &Ray, length: f64, crossed: u64) -> [f64; MAX_GHOSTS] {
        let mut at = [f64::INFINITY; MAX_GHOSTS];
        for (k, g) in self.ghosts.iter().enumerate() {
            if crossed & (1 << k) == 0
                && let Some(t) = g.crossing(ray)
                && t < length
            {
                at[k] = t;
            }
        }
        at
    }

    fn crossed_by(&self, crossings: &[f64; MAX_GHOSTS], mut crossed: u64, distance: f64) -> u64 {
        for (k, &t) in crossings.iter().enumerate().take(self.ghosts.len()) {
            if t < distance {
                crossed |= 1 << k;
            }
        }
        crossed
    }

    fn note(
        &mut self,
        crossings: &[f64; MAX_GHOSTS],
        crossed: u64,
        distance: f64,
        point: Vec3,
        lamp: Vec3,
        x: f64,
    ) {
        for (k, g) in self.ghosts.iter().enumerate() {
            if crossed & (1 << k) != 0 || crossings[k] < distance || g.between(point, lamp) {
                self.blocked[k] += x;
            }
        }
    }
}

/// The transport context of a scene: the scene and its phase sampler.
#[derive(Debug, Clone)]
pub struct Tracer<'a> {
    scene: &'a McScene,
    sampler: PhaseSampler,
    glow: GlowSampler,
    settings: TraceSettings,
    split: Split,
    /// The least first light a path's importance is taken of [cd/m²] ([`GLOW_SPLIT_FLOOR`]).
    glow_floor_cd_m2: f64,
}

impl<'a> Tracer<'a> {
    /// Prepares tracing in `scene` (builds the phase sampler once).
    pub fn new(scene: &'a McScene, settings: TraceSettings) -> Self {
        let phase = scene.water().phase();
        Tracer {
            scene,
            sampler: PhaseSampler::new(phase),
            glow: GlowSampler::new(phase),
            settings,
            split: Split::glow(0.0),
            glow_floor_cd_m2: glow_floor(scene),
        }
    }

    /// Takes this tracer's share of the light paths under `split`: all but the two-event-or-more
    /// paths whose first scattering after the lamp is a small turn (the lamp's forward glow),
    /// unless their first event on the camera's ray is a small turn too (which backward tracing
    /// draws from the phase function). The light tracer
    /// ([`LightTracer::with_split`](crate::light_tracing::LightTracer::with_split)) takes the
    /// rest, so the two add up to every path once. The default, `Split::glow(0)`, keeps all.
    pub fn with_split(mut self, split: Split) -> Self {
        self.split = split;
        self
    }

    /// The scene.
    pub fn scene(&self) -> &McScene {
        self.scene
    }

    /// One sample of the radiance arriving at `origin` from `direction` (the path runs along
    /// `direction`, the light against it).
    pub fn radiance(&self, origin: Vec3, direction: UnitVec3, rng: &mut impl Rng) -> Tally {
        let mut tally = Tally::default();
        self.walk(Walk::start(origin, direction), &mut tally, &mut NoGhosts, rng);
        tally
    }

    /// [`Tracer::radiance`] with the places of `ghosts` boards noted: the same path and tally,
    /// and the part of its light each ghost would block (`crate::ghost`). At most
    /// [`MAX_GHOSTS`] ghosts (the rest are not looked at).
    pub fn radiance_with_ghosts(
        &self,
        origin: Vec3,
        direction: UnitVec3,
        ghosts: &[Ghost],
        rng: &mut impl Rng,
    ) -> GhostTally {
        let mut out = GhostTally::default();
        let mut noting =
            Noting { ghosts: &ghosts[..ghosts.len().min(MAX_GHOSTS)], blocked: &mut out.blocked };
        self.walk(Walk::start(origin, direction), &mut out.tally, &mut noting, rng);
        out
    }

    /// Follows a path from `walk` to its end, adding its light to `tally`. With
    /// [`Strategies::board_splitting`] the first stretch, if it ends on the target board, also
    /// hands the board's branch to a second call (which never splits again).
    fn walk(&self, mut walk: Walk, tally: &mut Tally, ghosts: &mut impl Ghosts, rng: &mut impl Rng) {
        let scene = self.scene;
        let water = scene.water();
        let (c, albedo) = (water.c_per_m(), water.albedo());
        let max = self.settings.max_scatter;
        loop {
            tally.vertices += 1;
            let ray = walk.ray;
            let boundary = scene.boundary(&ray);
            let length = boundary.distance_m;
            // One free-flight distance: the next vertex and the second in-water strategy.
            let flight = -(1.0 - rng.random::<f64>()).ln() / c;
            let crossings = ghosts.crossings(&ray, length, walk.crossed);
            if albedo > 0.0 {
                let later = walk.history.events > 0 && walk.glow_elsewhere;
                let beta = walk.beta;
                let x = self.in_water_estimate(&ray, length, flight, later, rng, |t, point, lamp, x| {
                    ghosts.note(&crossings, walk.crossed, t, point, lamp, beta * x)
                });
                walk.history.tally(tally, walk.beta * x, true, false);
                walk.seen = walk.beta * walk.split * x;
                if walk.first == 0.0 {
                    walk.first = walk.seen;
                }
            }
            if let Some(surface) = boundary.surface {
                let point = ray.at(length);
                let carried = walk.beta * (-c * length).exp();
                let x = carried
                    * self.surface_estimate(point, surface.normal, |lamp, e| {
                        ghosts.note(
                            &crossings,
                            walk.crossed,
                            length,
                            point,
                            lamp,
                            carried * e * surface.reflectance,
                        )
                    });
                walk.history.tally(
                    tally,
                    x * surface.reflectance,
                    false,
                    surface.kind == SurfaceKind::Target,
                );
            }
            walk.history.events += 1;
            if walk.history.events >= max {
                break;
            }
            // Roulette decides whether the path goes on, after the estimates of the stretch
            // it has just drawn: a direction of small weight aimed into a lamp's glow gets
            // its estimate with that weight, not with a survivor's floor.
            if walk.beta < walk.floor {
                if rng.random::<f64>() * walk.floor >= walk.beta {
                    break;
                }
                walk.beta = walk.floor;
            }
            let board = boundary.surface.filter(|s| {
                s.kind == SurfaceKind::Target
                    && walk.history.events == 1
                    && self.settings.strategies.board_splitting
            });
            let (flight, in_water) = if let Some(surface) = board {
                // Both branches: the board's, weighted by the transmittance (its roulette
                // floor too, so that its paths play as the unsplit ones that reached the
                // board did), and the water's, at a distance drawn on [0, R) by the
                // exponential cut there.
                let transmittance = (-c * length).exp();
                let mut branch =
                    Walk { beta: walk.beta * transmittance, floor: walk.floor * transmittance, ..walk };
                branch.crossed = ghosts.crossed_by(&crossings, walk.crossed, length);
                self.reflect(&mut branch, length, surface, rng);
                self.walk(branch, tally, ghosts, rng);
                walk.beta *= 1.0 - transmittance;
                (-(1.0 - rng.random::<f64>() * (1.0 - transmittance)).ln() / c, true)
            } else {
                (flight, flight < length)
            };
            if in_water {
                if albedo == 0.0 {
                    break;
                }
                walk.beta *= albedo;
                walk.history.volume_events += 1;
                walk.crossed = ghosts.crossed_by(&crossings, walk.crossed, flight);
                let point = ray.at(flight);
                let incoming = ray.direction.get();
                let copies = self.copies(&walk);
                if copies > 1 {
                    let n = copies as f64;
                    walk.beta /= n;
                    walk.floor /= n;
                    walk.split *= n;
                    for _ in 1..copies {
                        let mut copy = walk;
                        self.scatter(&mut copy, point, incoming, rng);
                        self.walk(copy, tally, ghosts, rng);
                    }
                }
                self.scatter(&mut walk, point, incoming, rng);
            } else if let Some(surface) = boundary.surface {
                walk.crossed = ghosts.crossed_by(&crossings, walk.crossed, length);
                self.reflect(&mut walk, length, surface, rng);
            } else {
                break;
            }
        }
    }

    /// How many paths `walk` goes on as from its next water vertex under
    /// [`Strategies::glow_splitting`]: the growth of its importance, the light it has just
    /// seen over [`GLOW_SPLIT_GROWTH`] times the first it gathered (at most
    /// [`GLOW_SPLIT_MOST`]), since its last split, rounded down; 1 where it has not doubled.
    fn copies(&self, walk: &Walk) -> usize {
        if !self.settings.strategies.glow_splitting || walk.first <= 0.0 {
            return 1;
        }
        let reference = walk.first.max(self.glow_floor_cd_m2);
        let importance = (walk.seen / (GLOW_SPLIT_GROWTH * reference)).min(GLOW_SPLIT_MOST);
        let growth = importance / walk.split;
        if growth >= 2.0 { growth as usize } else { 1 }
    }

    /// Scatters `walk` in the water at `point`, where it arrived along `incoming`: a new
    /// direction and its weight.
    fn scatter(&self, walk: &mut Walk, point: Vec3, incoming: Vec3, rng: &mut impl Rng) {
        let (next, weight) = self.new_direction(point, Lobe::Phase { incoming }, rng);
        if walk.history.events == 1 && angle_between(next.get(), incoming) < self.split.camera_angle_rad {
            walk.glow_elsewhere = false;
        }
        walk.beta *= weight;
        walk.ray = Ray { origin: point, direction: next };
    }

    /// Turns `walk` off `surface`, met at `length` along its ray: the reflectance, a new
    /// direction from the cosine lobe (or about a lamp) and its weight.
    fn reflect(&self, walk: &mut Walk, length: f64, surface: Surface, rng: &mut impl Rng) {
        walk.beta *= surface.reflectance;
        walk.history.surface_events += 1;
        walk.history.met_target |= surface.kind == SurfaceKind::Target;
        let point = walk.ray.at(length) + surface.normal * SURFACE_OFFSET_M;
        let (reflected, weight) = self.new_direction(point, Lobe::Lambert { normal: surface.normal }, rng);
        walk.beta *= weight;
        walk.ray = Ray { origin: point, direction: reflected };
    }

    /// The lamps' direct beams scattered once towards the path on `ray`'s stretch
    /// `[0, length]`, by the distance strategies in use, one sample each, combined by the
    /// balance heuristic.
    ///
    /// With `foot` the lamp's foot on the line and `off` its distance from it, the scattering
    /// angle at `t` is `θ(t) = atan2(off, foot − t)` (0 looking straight at the lamp, π
    /// straight away), and `dθ/dt = off / l²`: equiangular sampling draws θ uniformly on the
    /// stretch's part of the cone, the phase-weighted one `∝ p(θ)` (`crate::glow`).
    fn in_water_estimate(
        &self,
        ray: &Ray,
        length: f64,
        flight: f64,
        later: bool,
        rng: &mut impl Rng,
        mut each: impl FnMut(f64, Vec3, Vec3, f64),
    ) -> f64 {
        let glow = if later { self.split.glow_angle_rad } else { 0.0 };
        let water = self.scene.water();
        let c = water.c_per_m();
        let strategies = self.settings.strategies;
        let v = ray.direction.get();
        let mut total = 0.0;
        for lamp in self.scene.lamps() {
            let Some((a, b)) = beam_interval(&lamp.cone, ray, length) else { continue };
            let interval = AngularInterval::new(ray.origin, v, lamp.position_m, a, b)
                .map(|i| if strategies.phase_equiangular { i.weighted(&self.glow) } else { i });
            let pdf_equiangular = |t: f64| match interval {
                Some(i) if strategies.equiangular => i.pdf_uniform(t),
                _ => 0.0,
            };
            // Zero unless the interval was weighted, i.e. the strategy is on.
            let pdf_phase = |t: f64| interval.map_or(0.0, |i| i.pdf_phase(&self.glow, t));
            let pdf_flight = |t: f64| if strategies.free_flight { c * (-c * t).exp() } else { 0.0 };
            let mis = |t: f64| pdf_equiangular(t) + pdf_phase(t) + pdf_flight(t);
            let contribution = |t: f64| -> f64 {
                let point = ray.at(t);
                let d = point - lamp.position_m;
                let l = d.length();
                if l == 0.0 || !self.scene.lamp_visible(point, lamp) {
                    return 0.0;
                }
                // The angle between the light's travel d̂ and the way back to the camera −v.
                let theta = angle_between(d / l, -v);
                if theta < glow {
                    return 0.0;
                }
                lamp.intensity_cd / (l * l)
                    * (-c * l).exp()
                    * water.b_per_m()
                    * water.phase().value_at_angle(theta)
                    * (-c * t).exp()
            };
            let mut add = |t: f64| {
                let q = mis(t);
                if q > 0.0 {
                    let x = contribution(t) / q;
                    if x != 0.0 {
                        each(t, ray.at(t), lamp.position_m, x);
                    }
                    total += x;
                }
            };
            if let Some(i) = interval {
                if strategies.equiangular {
                    add(i.sample_uniform(rng.random()));
                }
                if strategies.phase_equiangular
                    && let Some(t) = i.sample_phase(&self.glow, rng.random())
                {
                    add(t);
                }
            }
            if strategies.free_flight && flight >= a && flight <= b && flight < length {
                add(flight);
            }
        }
        total
    }

    /// The illuminance [lx] of the lamps on a surface point with unit normal `normal` (on the
    /// side the path came from): `Σ I cos/l² e^{−c l}` over lamps whose cone holds the point
    /// and which the board does not hide.
    fn surface_estimate(&self, point: Vec3, normal: Vec3, mut each: impl FnMut(Vec3, f64)) -> f64 {
        let c = self.scene.water().c_per_m();
        let mut e = 0.0;
        for lamp in self.scene.lamps() {
            let to = lamp.position_m - point;
            let l = to.length();
            let cos = to.dot(normal) / l;
            if l > 0.0 && cos > 0.0 && lamp.cone.contains(point) && self.scene.lamp_visible(point, lamp) {
                let x = lamp.intensity_cd * cos / (l * l) * (-c * l).exp();
                each(lamp.position_m, x / std::f64::consts::PI);
                e += x;
            }
        }
        e / std::f64::consts::PI
    }

    /// A new direction at a vertex and its weight `f / pdf`: from the vertex's own lobe (the
    /// phase function in the water, the cosine on a surface), or about the direction to a lamp
    /// (on the surface's lit side), the angle `α` uniform in `[0, LAMP_CONE_RAD]` or
    /// (glow-directed) drawn `∝ P(α)`; the balance heuristic over all. `f` is `p(θ)` in the
    /// water and `cos/π` on a surface (whose reflectance the caller applies).
    fn new_direction(&self, point: Vec3, lobe: Lobe, rng: &mut impl Rng) -> (UnitVec3, f64) {
        let lamps = self.scene.lamps();
        let strategies = self.settings.strategies;
        let aimable = |i: usize| {
            let to = lamps[i].position_m - point;
            to.length_squared() > 0.0
                && match lobe {
                    Lobe::Phase { .. } => true,
                    Lobe::Lambert { normal } => to.dot(normal) > 0.0,
                }
        };
        let candidates =
            if strategies.lamp_directed { (0..lamps.len()).filter(|&i| aimable(i)).count() } else { 0 };
        let lobe_share = if candidates == 0 { 1.0 } else { LOBE_SHARE };
        // Of the lamp-directed directions, the share uniform in α (the rest follow the glow).
        let uniform_share = if strategies.glow_directed { 0.5 } else { 1.0 };
        let choice = rng.random::<f64>();
        let next = if choice < lobe_share {
            match lobe {
                Lobe::Phase { incoming } => {
                    self.sampler.sample_direction(incoming, rng.random(), rng.random())
                }
                Lobe::Lambert { normal } => cosine_direction(normal, rng),
            }
        } else {
            let k = (((choice - lobe_share) / (1.0 - lobe_share) * candidates as f64) as usize)
                .min(candidates - 1);
            let i = (0..lamps.len()).filter(|&i| aimable(i)).nth(k).expect("k < candidates");
            let axis = (lamps[i].position_m - point).normalize();
            let alpha = if rng.random::<f64>() < uniform_share {
                LAMP_CONE_RAD * rng.random::<f64>()
            } else {
                self.glow.sample_offset(rng.random())
            };
            let (s, c) = (2.0 * std::f64::consts::PI * rng.random::<f64>()).sin_cos();
            let (t1, t2) = orthonormal_basis(axis);
            (axis * alpha.cos() + (t1 * c + t2 * s) * alpha.sin()).normalize()
        };
        let (f, lobe_pdf) = match lobe {
            Lobe::Phase { incoming } => {
                let theta = angle_between(next, incoming);
                (self.scene.water().phase().value_at_angle(theta), self.sampler.pdf_at_angle(theta))
            }
            Lobe::Lambert { normal } => {
                let cos = next.dot(normal).max(0.0) / std::f64::consts::PI;
                (cos, cos)
            }
        };
        let mut pdf = lobe_share * lobe_pdf;
        if candidates > 0 {
            let each = (1.0 - lobe_share) / candidates as f64;
            for (i, lamp) in lamps.iter().enumerate() {
                if aimable(i) {
                    let alpha = angle_between(next, (lamp.position_m - point).normalize());
                    if alpha <= LAMP_CONE_RAD && alpha > 0.0 {
                        pdf +=
                            each * uniform_share / (2.0 * std::f64::consts::PI * LAMP_CONE_RAD * alpha.sin());
                    }
                    if uniform_share < 1.0 && alpha <= LAMP_CONE_RAD {
                        pdf += each * (1.0 - uniform_share) * self.glow.offset_pdf(alpha);
                    }
                }
            }
        }
        let direction = UnitVec3::new("new direction", next).expect("a sampled direction is a unit vector");
        (direction, if pdf > 0.0 { f / pdf } else { 0.0 })
    }
}

/// [`GLOW_SPLIT_FLOOR`] of `scene`'s glow scale `b c Σ I / 4π` [cd/m²].
fn glow_floor(scene: &McScene) -> f64 {
    let water = scene.water();
    let intensity: f64 = scene.lamps().iter().map(|l| l.intensity_cd).sum();
    GLOW_SPLIT_FLOOR * water.b_per_m() * water.c_per_m() * intensity / (4.0 * std::f64::consts::PI)
}

/// What a vertex scatters with, besides the lamp-directed strategies.
#[derive(Debug, Clone, Copy)]
enum Lobe {
    /// The water's phase function about the direction the path arrived along.
    Phase { incoming: Vec3 },
    /// A Lambertian surface with this unit normal, on the side the path came from.
    Lambert { normal: Vec3 },
}

/// The angle between unit vectors, accurate near 0 and π: `2 atan2(|a − b|, |a + b|)`, by
/// `libm`'s (musl's) `atan2`, within an ulp of the platform's and faster: the tracer asks for
/// it several times a vertex (BENCHMARKS.md, "Speed").
pub fn angle_between(a: Vec3, b: Vec3) -> f64 {
    2.0 * libm::atan2((a - b).length(), (a + b).length())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use uwllf_optics::paper;

    /// `E[f / pdf] = ∫ f dω = 1` for the phase function and for `cos/π` on the lit side: the
    /// mixture's density is the one it draws from, whatever the strategies.
    #[test]
    fn new_directions_are_weighted_to_integrate_their_lobe() {
        let case = paper::design_case();
        let scene =
            McScene::new(case.water.clone(), &case.sources, case.camera.exposure_s(), None, None, None)
                .unwrap();
        let lamp = scene.lamps()[0].position_m;
        let in_beam = lamp + scene.lamps()[0].cone.axis.get() * 1.5;
        let towards_lamp = (in_beam - lamp).normalize() * -1.0;
        let cases = [
            ("in the beam, looking at the lamp", in_beam, Lobe::Phase { incoming: towards_lamp }),
            ("in the beam, looking away", in_beam, Lobe::Phase { incoming: -towards_lamp }),
            ("beside the camera", Vec3::new(0.0, 0.0, 0.5), Lobe::Phase { incoming: Vec3::Z }),
            ("a board facing the lamp", Vec3::new(0.0, 0.0, 5.1), Lobe::Lambert { normal: -Vec3::Z }),
        ];
        for strategies in [
            Strategies::default(),
            Strategies { glow_directed: false, ..Strategies::default() },
            Strategies { lamp_directed: false, glow_directed: false, ..Strategies::default() },
        ] {
            let tracer = Tracer::new(&scene, TraceSettings::new(64, strategies).unwrap());
            for (name, point, lobe) in cases {
                let mut rng = ChaCha8Rng::seed_from_u64(7);
                let n = 400_000;
                let (mut sum, mut sum_sq) = (0.0, 0.0);
                for _ in 0..n {
                    let (_, w) = tracer.new_direction(point, lobe, &mut rng);
                    sum += w;
                    sum_sq += w * w;
                }
                let mean = sum / n as f64;
                let err = ((sum_sq / n as f64 - mean * mean) / n as f64).sqrt();
                assert!(
                    (mean - 1.0).abs() < 4.0 * err + 1e-3 && err < 0.01,
                    "{name}, {strategies:?}: {mean} ± {err}"
                );
            }
        }
    }
}
