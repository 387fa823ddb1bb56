//! The light field of a pencil beam in infinite water, in optical units, tabulated once per
//! water by photon transport (docs/multiple-scattering.md §2).
//!
//! A pencil of unit power leaves the origin along `+z` in water of attenuation 1 (lengths in
//! optical units `τ = c l`), single-scattering albedo `ω₀` and phase function `p`. Photons are
//! traced with the collision estimator: at every collision after the first, with weight `w`
//! and direction of travel `ω`, the light scattered there by the water is tallied in the cell
//! `(τ, ψ)` of the collision (`ψ` the angle from `+z`):
//!
//! ```text
//! emission  j(τ, ψ, o)  += ω₀ w · p(ω · o)     / (N V)   in-scatter towards the direction o
//! planar    e(τ, ψ, n)  += w · max(0, −ω · n) / (N V)   irradiance on a surface facing n
//! ```
//!
//! for a grid of directions `o` (and a finer one of surface normals `n`, [`PLANAR_CHI_NODES`])
//! given by their angle `χ` from the radial direction `r̂` and their azimuth `φ` about it,
//! measured from the plane of `r̂` and the beam's axis (the field is symmetric about that plane,
//! so a collision's azimuth is folded into `[0, π]`); `max(0, −ω · n)` is the light coming onto
//! the side the normal faces. The first collision is left out: the unscattered beam is exact in
//! the model. The same photons, taken as a ray from the camera, also give where the
//! scattered light first passes planes across the beam ([`super::return_spread`]): the spread
//! that carries a target's light back to the camera. The table depends on `ω₀` and `p` only,
//! so it is built once per water and kept on disk ([`PencilField::for_water`]).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use uwllf_optics::{Phase, PhaseFunction, Water};

use super::angle_sampler::AngleSampler;
use super::azimuth::{Azimuthal, PencilRows};
use super::forward_share::ForwardShare;
use super::return_spread::{PlaneCrossings, ReturnSpread};

/// Farthest optical distance tabulated.
pub const MAX_OPTICAL_DISTANCE: f64 = 30.0;
/// Radial cells: `[0, τ₀)` and then logarithmic up to [`MAX_OPTICAL_DISTANCE`].
pub const TAU_CELLS: usize = 56;
const TAU_FIRST: f64 = 0.02;
/// Polar cells, `ψ = π x²` for uniform `x`: fine near the beam.
pub const PSI_CELLS: usize = 40;
/// Outgoing directions (and surface normals), uniform in `χ` over `[0, π]`.
pub const CHI_NODES: usize = 13;
/// ... and in their azimuth `φ` about `r̂` from the plane of `r̂` and the beam's axis, over
/// `[0, π]` (the field is symmetric about that plane).
pub const PHI_NODES: usize = 7;
/// Directions per cell.
pub const DIRECTIONS: usize = CHI_NODES * PHI_NODES;
/// Surface normals of the planar irradiance, uniform in `χ` over `[0, π]` (5° apart), at the
/// same azimuths: a face lit at grazing incidence (a board beside a lamp, near the camera)
/// takes its light from a narrow fan of directions, and the irradiance bends sharply with the
/// normal there; read linearly between the emission's 15° nodes it was up to 1.6 times the
/// exact single scattering at 0.2 m in the suite's Henyey–Greenstein 0.8 case, 5 % at 5°
/// (docs/multiple-scattering.md §2).
pub const PLANAR_CHI_NODES: usize = 37;
/// Normals per cell.
pub const PLANAR_DIRECTIONS: usize = PLANAR_CHI_NODES * PHI_NODES;
/// Scattering angles \[rad\] (10°, 25°, 50°) below which the emission is also tallied apart: the
/// light a target in front of the line of sight would have blocked comes from within the
/// target's angular radius of the direction it is scattered into (docs/multiple-scattering.md §3).
pub const SHADOW_CAPS_RAD: [f64; 3] =
    [0.174_532_925_199_432_95, 0.436_332_312_998_582_4, 0.872_664_625_997_164_8];
/// Photons traced.
const PHOTONS: usize = 1_200_000;
const BATCH: usize = 10_000;
/// Collisions (tallied ones) a table may cost: in water that hardly absorbs, photons make
/// thousands and fewer are traced (at least [`MIN_BATCHES`] batches), so a build stays within
/// seconds whatever the albedo.
const COLLISION_BUDGET: u64 = 48_000_000;
const MIN_BATCHES: usize = 4;
/// Weight below which Russian roulette plays (survival 1 in 10).
const ROULETTE_BELOW: f64 = 1e-3;
/// The response tables' grid in `γ` and in the azimuth between two directions.
const GAMMA_NODES: usize = 181;
const DELTA_NODES: usize = 37;
const SEED: u64 = 0x6772_6565_6e5f_7431;
/// Bumped whenever the table's meaning or layout changes: a cache of another version is
/// rebuilt.
const FORMAT_VERSION: u32 = 8;
const MAGIC: &[u8; 8] = b"UWLLFGRN";

/// The tabulated field of a pencil beam (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PencilField {
    albedo: f64,
    /// Cell edges.
    tau_edges: Vec<f64>,
    psi_edges: Vec<f64>,
    /// `emission[(i · PSI + j) · DIRECTIONS + k · PHI + m]`, optical units (per unit power,
    /// volume and sr).
    emission: Vec<f64>,
    /// `planar[(i · PSI + j) · PLANAR_DIRECTIONS + k · PHI + m]`, optical units (per unit power
    /// and area).
    planar: Vec<f64>,
    /// `shadow[((i · PSI + j) · DIRECTIONS + n) · 3 + c]`: the emission of light scattered by
    /// less than `SHADOW_CAPS_RAD[c]` (cumulative).
    shadow: Vec<f64>,
    /// Where the pencil's scattered light first meets planes across it: the target's return.
    return_spread: ReturnSpread,
    /// The cells azimuth-major, for the lamps' sums over their cones (made on first use).
    rows: PencilRows,
    /// The phase function's share of scattering within an angle, for the shadow's caps
    /// (not stored on disk: made from the phase function in milliseconds).
    share: ForwardShare,
}

/// Where the tables were found or how they were made, for a note in the results.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Provenance {
    /// Read from this cache file.
    Cached(PathBuf),
    /// Built now (and written to the cache file, if it could be).
    Built(Option<PathBuf>),
    /// Built now because the cache file was unreadable, truncated or of another version.
    Rebuilt {
        /// The file.
        path: PathBuf,
        /// What was wrong with it.
        reason: String,
    },
}

impl PencilField {
    /// The table of `water` (its albedo and phase function): from this process's memory, else
    /// from the disk cache ([`cache_dir`]), else built (some seconds on two cores) and
    /// cached. A cache file that is truncated, corrupt or of another version is rebuilt.
    pub fn for_water(water: &Water) -> (Arc<PencilField>, Provenance) {
        type Cache = Mutex<Vec<(String, Arc<PencilField>)>>;
        static MEMORY: OnceLock<Cache> = OnceLock::new();
        let key = cache_key(water.albedo(), water.phase());
        let memory = MEMORY.get_or_init(|| Mutex::new(Vec::new()));
        if let Some((_, f)) = memory.lock().expect("field cache").iter().find(|(k, _)| *k == key) {
            return (f.clone(), Provenance::Cached(PathBuf::new()));
        }
        let path = cache_dir().map(|d| d.join(format!("pencil-{:016x}.bin", fnv1a(key.as_bytes()))));
        let (field, provenance) = match path.as_deref().map(|p| (p, read(p, &key, water.phase()))) {
            Some((p, Ok(f))) => (f, Provenance::Cached(p.to_path_buf())),
            Some((p, Err(reason))) => {
                let f = PencilField::build(water.albedo(), water.phase());
                let _ = write(p, &key, &f);
                let provenance = if p.exists() && reason != NOT_FOUND {
                    Provenance::Rebuilt { path: p.to_path_buf(), reason }
                } else {
                    Provenance::Built(Some(p.to_path_buf()))
                };
                (f, provenance)
            }
            None => (PencilField::build(water.albedo(), water.phase()), Provenance::Built(None)),
        };
        let field = Arc::new(field);
        memory.lock().expect("field cache").push((key, field.clone()));
        (field, provenance)
    }

    /// Traces the photons for albedo `albedo` and phase function `phase`.
    pub fn build(albedo: f64, phase: &Phase) -> PencilField {
        PencilField::build_with(albedo, phase, PHOTONS)
    }

    /// [`PencilField::build`] with `photons` photons (a multiple of 10 000; fewer for tests).
    pub fn build_with(albedo: f64, phase: &Phase, photons: usize) -> PencilField {
        PencilField::build_source(albedo, phase, photons, 0.0)
    }

    /// The same table for a top-hat cone of half-angle `alpha_rad` about `+z` instead of the
    /// pencil, of unit power, traced directly: the check of a lamp's sum over its pencils
    /// (`LampField`), which must give this table times the cone's solid angle.
    pub fn build_cone_with(albedo: f64, phase: &Phase, photons: usize, alpha_rad: f64) -> PencilField {
        PencilField::build_source(albedo, phase, photons, alpha_rad)
    }

    /// The table of a source into the cone of half-angle `alpha_rad` about `+z` (0: the pencil).
    fn build_source(albedo: f64, phase: &Phase, photons: usize, alpha_rad: f64) -> PencilField {
        let tau_edges = tau_edges();
        let psi_edges: Vec<f64> =
            (0..=PSI_CELLS).map(|j| std::f64::consts::PI * (j as f64 / PSI_CELLS as f64).powi(2)).collect();
        let cells = TAU_CELLS * PSI_CELLS * DIRECTIONS;
        let planar_cells = TAU_CELLS * PSI_CELLS * PLANAR_DIRECTIONS;
        if albedo <= 0.0 {
            return PencilField {
                albedo,
                tau_edges,
                psi_edges,
                emission: vec![0.0; cells],
                planar: vec![0.0; planar_cells],
                shadow: vec![0.0; 3 * cells],
                return_spread: ReturnSpread::none(),
                rows: PencilRows::default(),
                share: ForwardShare::new(phase),
            };
        }
        let sampler = AngleSampler::new(phase, std::f64::consts::PI);
        // A collision's cell by search among the edges (the radial edges past the first, the
        // polar edges' cosines, decreasing), which costs less than the logarithm and arc cosine.
        let inner_tau_edges = &tau_edges[1..TAU_CELLS];
        let cos_psi_edges: Vec<f64> = psi_edges[1..PSI_CELLS].iter().map(|p| p.cos()).collect();
        let tau_cell = |tau: f64| inner_tau_edges.partition_point(|&e| e <= tau);
        let psi_cell = |cos_psi: f64| cos_psi_edges.partition_point(|&e| e >= cos_psi);
        let response = Response::new(phase, albedo);
        // A pilot batch counts the collisions a photon makes in this water: in water that
        // hardly absorbs, photons wander long, so fewer are traced to keep the build bounded.
        let mut pilot = ChaCha8Rng::seed_from_u64(SEED);
        pilot.set_stream(0);
        let mut pilot_collisions = 0u64;
        for _ in 0..BATCH {
            trace_photon(
                &mut pilot,
                &sampler,
                albedo,
                alpha_rad,
                |_, _, _, _| pilot_collisions += 1,
                |_, _, _, _| {},
            );
        }
        let per_batch = pilot_collisions.max(1);
        let affordable = (COLLISION_BUDGET / per_batch).max(1) as usize;
        let batches = (photons / BATCH).clamp(1, affordable.max(MIN_BATCHES));
        let photons = batches * BATCH;
        // Each worker sums its batches' collisions by cell and direction bin; the bins are
        // tallied to the direction nodes once, after, which costs what a collision's own tally
        // did for each bin instead of each collision (docs/multiple-scattering.md §2).
        let workers = rayon::current_num_threads().clamp(1, MAX_WORKERS).min(batches);
        let (bins, crossings) = (0..workers)
            .into_par_iter()
            .map(|worker| {
                let mut bins = CellBins::new();
                let mut crossings = PlaneCrossings::default();
                for batch in (worker..batches).step_by(workers) {
                    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
                    rng.set_stream(batch as u64);
                    for _ in 0..BATCH {
                        // The deepest the photon has been; the unscattered step's planes are
                        // the exact `e^{−τ}` of the return, not tallied.
                        let mut deepest = 0.0;
                        let moved = |from, to: [f64; 3], w, scattered| match scattered {
                            true => crossings.step(from, to, w, &mut deepest),
                            false => deepest = to[2],
                        };
                        let collide = |pos: [f64; 3], tau: f64, dir, w: f64| {
                            let (cos_gamma, cos_phi) = local_angles(pos, tau, dir);
                            let cell = tau_cell(tau) * PSI_CELLS + psi_cell(pos[2] / tau);
                            bins.add(cell * BINS + response.bin(cos_gamma, cos_phi), w as f32);
                        };
                        trace_photon(&mut rng, &sampler, albedo, alpha_rad, collide, moved);
                    }
                }
                (bins.into_sums(), crossings)
            })
            .reduce_with(|(mut b1, mut c1), (b2, c2)| {
                b1.iter_mut().zip(&b2).for_each(|(a, b)| *a += b);
                c1.add(&c2);
                (b1, c1)
            })
            .expect("at least one worker");
        let mut tallied = vec![0.0; TAU_CELLS * PSI_CELLS * PER_CELL];
        tallied
            .par_chunks_mut(PER_CELL)
            .zip(bins.par_chunks(BINS))
            .for_each(|(out, bins)| response.expand(bins, out));
        drop(bins);
        let mut field = PencilField {
            albedo,
            tau_edges,
            psi_edges,
            emission: vec![0.0; cells],
            planar: vec![0.0; planar_cells],
            shadow: vec![0.0; 3 * cells],
            return_spread: crossings.into_spread(photons),
            rows: PencilRows::default(),
            share: ForwardShare::new(phase),
        };
        for i in 0..TAU_CELLS {
            for j in 0..PSI_CELLS {
                let (t0, t1) = (field.tau_edges[i], field.tau_edges[i + 1]);
                let (p0, p1) = (field.psi_edges[j], field.psi_edges[j + 1]);
                let volume = std::f64::consts::TAU / 3.0 * (t1.powi(3) - t0.powi(3)) * (p0.cos() - p1.cos());
                let scale = 1.0 / (photons as f64 * volume);
                let cell = i * PSI_CELLS + j;
                let out = &tallied[cell * PER_CELL..][..PER_CELL];
                for (m, node) in out.chunks_exact(PER_AZIMUTH).enumerate() {
                    for k in 0..CHI_NODES {
                        let at = cell * DIRECTIONS + k * PHI_NODES + m;
                        field.emission[at] = scale * node[k];
                        for c in 0..3 {
                            field.shadow[3 * at + c] = scale * node[SHADOW_AT + 3 * k + c];
                        }
                    }
                    for k in 0..PLANAR_CHI_NODES {
                        field.planar[cell * PLANAR_DIRECTIONS + k * PHI_NODES + m] =
                            scale * node[PLANAR_AT + k];
                    }
                }
            }
        }
        field
    }

    /// The albedo the table was made for.
    pub fn albedo(&self) -> f64 {
        self.albedo
    }

    /// Polar cell edges \[rad\].
    pub fn psi_edges(&self) -> &[f64] {
        &self.psi_edges
    }

    /// Radial cell edges (optical units).
    pub fn tau_edges(&self) -> &[f64] {
        &self.tau_edges
    }

    /// The emission of cell `(i, j)` towards every direction node (optical units), in the
    /// order `k · PHI_NODES + m`.
    pub fn emission(&self, i: usize, j: usize) -> &[f64] {
        let at = (i * PSI_CELLS + j) * DIRECTIONS;
        &self.emission[at..at + DIRECTIONS]
    }

    /// The planar irradiance of cell `(i, j)` on surfaces facing every normal node
    /// ([`PLANAR_CHI_NODES`] × [`PHI_NODES`], in the order `k · PHI_NODES + m`; optical units).
    pub fn planar(&self, i: usize, j: usize) -> &[f64] {
        let at = (i * PSI_CELLS + j) * PLANAR_DIRECTIONS;
        &self.planar[at..at + PLANAR_DIRECTIONS]
    }

    /// The emission of cell `(i, j)` of light scattered by less than each of
    /// [`SHADOW_CAPS_RAD`], for every direction node: `[n · 3 + c]`.
    pub fn shadow(&self, i: usize, j: usize) -> &[f64] {
        let at = 3 * (i * PSI_CELLS + j) * DIRECTIONS;
        &self.shadow[at..at + 3 * DIRECTIONS]
    }

    /// Where the pencil's scattered light first meets planes across it (the target's return,
    /// docs/multiple-scattering.md §4).
    pub fn return_spread(&self) -> &ReturnSpread {
        &self.return_spread
    }

    /// The water's share of scattering within an angle (the target's shadow below and
    /// between [`SHADOW_CAPS_RAD`]).
    pub fn forward_share(&self) -> &ForwardShare {
        &self.share
    }

    /// Cell `(i, j)` azimuth-major (made for the whole table on first use).
    pub(super) fn azimuthal(&self, i: usize, j: usize) -> &Azimuthal {
        self.rows.cell(self, i, j)
    }
}

/// The radial cell edges, shared by the pencil's table and a lamp's.
pub fn tau_edges() -> Vec<f64> {
    let mut edges = vec![0.0];
    let ratio = (MAX_OPTICAL_DISTANCE / TAU_FIRST).powf(1.0 / (TAU_CELLS - 1) as f64);
    edges.extend((0..TAU_CELLS).map(|i| TAU_FIRST * ratio.powi(i as i32)));
    edges
}

/// The angle `χ` \[rad\] of node `k`.
pub fn chi_node_rad(k: usize) -> f64 {
    std::f64::consts::PI * k as f64 / (CHI_NODES - 1) as f64
}

/// The angle `χ` \[rad\] of the planar irradiance's normal node `k`.
pub fn planar_chi_node_rad(k: usize) -> f64 {
    std::f64::consts::PI * k as f64 / (PLANAR_CHI_NODES - 1) as f64
}

/// The azimuth \[rad\] of node `m`.
pub fn phi_node_rad(m: usize) -> f64 {
    std::f64::consts::PI * m as f64 / (PHI_NODES - 1) as f64
}

/// The angle `γ` of a direction from `r̂` and its azimuth `φ` about `r̂` from the plane of `r̂`
/// and `+z`, folded into `[0, π]`, at position `pos` (`|pos| = tau`), as their cosines. On the
/// axis the plane is taken through `+x`; along `r̂` itself the azimuth is 0.
#[inline]
pub fn local_angles(pos: [f64; 3], tau: f64, dir: [f64; 3]) -> (f64, f64) {
    let r = [pos[0] / tau, pos[1] / tau, pos[2] / tau];
    let cos_gamma = r[0] * dir[0] + r[1] * dir[1] + r[2] * dir[2];
    // e2: +z made perpendicular to r̂ (towards the axis side); e3 = r̂ × e2.
    let mut e2 = [-r[2] * r[0], -r[2] * r[1], 1.0 - r[2] * r[2]];
    let mut n = (e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]).sqrt();
    if n < 1e-9 {
        e2 = [1.0 - r[0] * r[0], -r[0] * r[1], -r[0] * r[2]];
        n = (e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]).sqrt();
    }
    let e2 = [e2[0] / n, e2[1] / n, e2[2] / n];
    let e3 = [r[1] * e2[2] - r[2] * e2[1], r[2] * e2[0] - r[0] * e2[2], r[0] * e2[1] - r[1] * e2[0]];
    let x = dir[0] * e2[0] + dir[1] * e2[1] + dir[2] * e2[2];
    let y = dir[0] * e3[0] + dir[1] * e3[1] + dir[2] * e3[2];
    let across = (x * x + y * y).sqrt();
    (cos_gamma, if across > 0.0 { x / across } else { 1.0 })
}

/// A collision's direction bins: `γ` on [`GAMMA_NODES`] and its folded azimuth on
/// [`DELTA_NODES`]; a cell's collisions are summed by bin while photons are traced, and each
/// bin is tallied to every direction node once, after ([`Response::expand`]).
const BINS: usize = GAMMA_NODES * DELTA_NODES;
/// The azimuth grid's steps between two azimuth nodes: the nodes lie on the grid, so a bin's
/// azimuth from a node is a bin again.
const DELTA_PER_PHI: usize = (DELTA_NODES - 1) / (PHI_NODES - 1);
const _: () = assert!(DELTA_PER_PHI * (PHI_NODES - 1) == DELTA_NODES - 1);
/// What a bin gives each azimuth node: emission at its `χ` nodes, planar irradiance at the
/// normals' nodes ([`PLANAR_AT`]), and the emission within each shadow cap (`k · 3 + c`, from
/// [`SHADOW_AT`]).
const PER_AZIMUTH: usize = 4 * CHI_NODES + PLANAR_CHI_NODES;
const PLANAR_AT: usize = CHI_NODES;
const SHADOW_AT: usize = CHI_NODES + PLANAR_CHI_NODES;
/// What a cell's bins give all its nodes: [`PER_AZIMUTH`] for each azimuth node.
const PER_CELL: usize = PHI_NODES * PER_AZIMUTH;
/// Workers that trace a table at once, each with its own cell bins (60 MB).
const MAX_WORKERS: usize = 8;

/// Cells whose bins make one block (about 1 MB) of [`CellBins`].
const CELLS_PER_BLOCK: usize = 37;
/// Collisions that [`CellBins`] holds before it adds them to its bins.
const PENDING: usize = 1 << 22;

/// A worker's collision weights by cell and direction bin (60 MB). Collisions land in cells
/// all over the table, and adding each where it lands made a third of the build wait on
/// memory; so they are held by block of cells and added a block at a time, when some millions
/// are held, so that each block's memory is fetched once for many collisions.
struct CellBins {
    sums: Vec<f32>,
    /// `pending[b]`: the collisions of block `b` not yet added, `(bin index, weight)`.
    pending: Vec<Vec<(u32, f32)>>,
    held: usize,
}

impl CellBins {
    fn new() -> Self {
        let cells = TAU_CELLS * PSI_CELLS;
        CellBins {
            sums: vec![0.0; cells * BINS],
            pending: vec![Vec::new(); cells.div_ceil(CELLS_PER_BLOCK)],
            held: 0,
        }
    }

    #[inline]
    fn add(&mut self, index: usize, w: f32) {
        self.pending[index / (CELLS_PER_BLOCK * BINS)].push((index as u32, w));
        self.held += 1;
        if self.held == PENDING {
            self.flush();
        }
    }

    fn flush(&mut self) {
        for block in &mut self.pending {
            for &(i, w) in block.iter() {
                self.sums[i as usize] += w;
            }
            block.clear();
        }
        self.held = 0;
    }

    fn into_sums(mut self) -> Vec<f32> {
        self.flush();
        self.sums
    }
}

/// The responses of a collision to every direction node: the phase function (times the
/// albedo), the one-sided cosine, and the phase function within each shadow cap, on a grid
/// of `(γ, Δφ, χ)`.
struct Response {
    /// `rows[(g · DELTA + d) · PER_AZIMUTH + x]`: `x < CHI` the emission `ω₀ p` towards node
    /// `χ_x`, then `PLANAR_CHI` planar cosines, then `3 · CHI` shadow values (`ω₀ p` where the
    /// cap `c` holds the scattering angle, else 0).
    rows: Vec<f64>,
    /// The cosines halfway between the `γ` nodes (decreasing), and between the `Δφ` nodes.
    gamma_edges: Vec<f64>,
    delta_edges: Vec<f64>,
}

/// Half-angle \[rad\] of the cap over which the phase function is averaged for the direction
/// nodes (half their spacing in `χ`): a node stands for the directions about it, and a forward
/// peak that is singular at 0 stays finite.
const NODE_CAP_RAD: f64 = std::f64::consts::PI / (2.0 * (CHI_NODES - 1) as f64);

/// The phase function averaged over a cap of half-angle [`NODE_CAP_RAD`], on a grid of angles.
///
/// The average samples the function in rings of equal area and so misses most of a forward peak
/// steep within the cap's first two degrees: it holds 0.910 of Petzold's turbid harbour's
/// scattering over the sphere (Henyey–Greenstein 0.95: 0.9999). Averaging against the water's
/// cumulative share instead (which holds all of it) raised the suite's background 5–10 % above
/// the Monte Carlo's; with the table of 1.2e6 photons 475 of 730 points within 10 % against
/// this average's 518, the background a median 1.06 of the Monte Carlo's against 0.97
/// (docs/multiple-scattering.md §6). The excess it would uncover lies elsewhere and is not
/// found, so the table keeps this average until it is.
///
/// The grid's points from 0 to one step beyond `up_to_rad` (the whole grid for π).
pub(super) fn cap_averaged(phase: &Phase, up_to_rad: f64) -> Vec<f64> {
    const RINGS: usize = 16;
    const SPOKES: usize = 32;
    let step = cap_grid_angle_rad(1);
    // One point more than the ceiling, so rounding never leaves `up_to_rad` off the grid.
    let points = ((up_to_rad / step).ceil() as usize + 2).min(CAP_GRID);
    (0..points)
        .map(|i| {
            let theta0 = cap_grid_angle_rad(i);
            let (mut sum, mut weight) = (0.0, 0.0);
            for r in 0..RINGS {
                // Rings equal in area.
                let rho = NODE_CAP_RAD * ((r as f64 + 0.5) / RINGS as f64).sqrt();
                for a in 0..SPOKES {
                    let az = std::f64::consts::TAU * (a as f64 + 0.5) / SPOKES as f64;
                    let mu = theta0.cos() * rho.cos() + theta0.sin() * rho.sin() * az.cos();
                    sum += phase.value(mu.clamp(-1.0, 1.0));
                    weight += 1.0;
                }
            }
            sum / weight
        })
        .collect()
}

const CAP_GRID: usize = 721;

/// The whole grid of [`cap_averaged`] read at the cosine `mu` of the scattering angle,
/// linearly in the angle.
fn cap_averaged_at(averaged: &[f64], mu: f64) -> f64 {
    let x = mu.clamp(-1.0, 1.0).acos() / std::f64::consts::PI * (CAP_GRID - 1) as f64;
    let i = (x as usize).min(CAP_GRID - 2);
    averaged[i] + (x - i as f64) * (averaged[i + 1] - averaged[i])
}

/// The angle \[rad\] of point `i` of [`cap_averaged`]'s grid.
pub(super) fn cap_grid_angle_rad(i: usize) -> f64 {
    std::f64::consts::PI * i as f64 / (CAP_GRID - 1) as f64
}

impl Response {
    fn new(phase: &Phase, albedo: f64) -> Self {
        let averaged = cap_averaged(phase, std::f64::consts::PI);
        let value = |mu: f64| cap_averaged_at(&averaged, mu);
        let mut rows = vec![0.0; BINS * PER_AZIMUTH];
        for g in 0..GAMMA_NODES {
            let gamma = std::f64::consts::PI * g as f64 / (GAMMA_NODES - 1) as f64;
            for d in 0..DELTA_NODES {
                let delta = std::f64::consts::PI * d as f64 / (DELTA_NODES - 1) as f64;
                let row = &mut rows[(g * DELTA_NODES + d) * PER_AZIMUTH..][..PER_AZIMUTH];
                for k in 0..CHI_NODES {
                    let chi = chi_node_rad(k);
                    let mu =
                        (gamma.cos() * chi.cos() + gamma.sin() * chi.sin() * delta.cos()).clamp(-1.0, 1.0);
                    let e = albedo * value(mu);
                    row[k] = e;
                    let first_cap = SHADOW_CAPS_RAD.iter().position(|&c| mu.acos() < c).unwrap_or(3);
                    for c in first_cap..3 {
                        row[SHADOW_AT + 3 * k + c] = e;
                    }
                }
                for k in 0..PLANAR_CHI_NODES {
                    let chi = planar_chi_node_rad(k);
                    let mu = gamma.cos() * chi.cos() + gamma.sin() * chi.sin() * delta.cos();
                    row[PLANAR_AT + k] = (-mu).clamp(0.0, 1.0);
                }
            }
        }
        let halfway = |nodes: usize| -> Vec<f64> {
            (0..nodes - 1)
                .map(|i| (std::f64::consts::PI * (i as f64 + 0.5) / (nodes - 1) as f64).cos())
                .collect()
        };
        Response { rows, gamma_edges: halfway(GAMMA_NODES), delta_edges: halfway(DELTA_NODES) }
    }

    /// The bin of a collision whose direction makes `γ` with `r̂` and lies at azimuth `φ`
    /// about it (folded into `[0, π]`), from their cosines ([`local_angles`]): the nearest node
    /// of each.
    #[inline]
    fn bin(&self, cos_gamma: f64, cos_phi: f64) -> usize {
        let g = self.gamma_edges.partition_point(|&e| e >= cos_gamma);
        g * DELTA_NODES + self.delta_edges.partition_point(|&e| e >= cos_phi)
    }

    /// Adds a cell's binned collision weights `bins` ([`BINS`]) to every direction node:
    /// `out[m · PER_AZIMUTH + x]` for azimuth node `m` and the response `x` of [`Response::rows`].
    ///
    /// `φ` was folded into `[0, π]`: a collision stands for itself and its mirror image in the
    /// plane of `r̂` and the beam's axis, each with half the weight, and a node at azimuth `φ_m`
    /// sees the two at `|φ − φ_m|` and `φ + φ_m` (as an angle between azimuths, at most π).
    /// (Counting the folded collision whole at `|φ − φ_m|` gave every node off that plane the
    /// light scattered towards it by small angles twice and its mirror's not at all: in light
    /// the same from every direction, those nodes' shadow caps read up to twice the radiance
    /// in Petzold's water.)
    fn expand(&self, bins: &[f32], out: &mut [f64]) {
        let last = DELTA_NODES - 1;
        for g in 0..GAMMA_NODES {
            let row = &bins[g * DELTA_NODES..][..DELTA_NODES];
            if row.iter().all(|&v| v == 0.0) {
                continue;
            }
            // The row's weight at each node's azimuth difference.
            let mut at_delta = [[0.0f64; DELTA_NODES]; PHI_NODES];
            for (d, &v) in row.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                let half = 0.5 * v as f64;
                for (m, node) in at_delta.iter_mut().enumerate() {
                    let s = DELTA_PER_PHI * m;
                    node[d.abs_diff(s)] += half;
                    node[(d + s).min(2 * last - d - s)] += half;
                }
            }
            for (node, out) in at_delta.iter().zip(out.chunks_exact_mut(PER_AZIMUTH)) {
                for (d, &w) in node.iter().enumerate().filter(|(_, w)| **w != 0.0) {
                    let response = &self.rows[(g * DELTA_NODES + d) * PER_AZIMUTH..][..PER_AZIMUTH];
                    out.iter_mut().zip(response).for_each(|(o, r)| *o += w * r);
                }
            }
        }
    }
}

/// Traces one photon from the origin along `+z` (or, with `alpha_rad > 0`, along a direction
/// drawn uniformly in the cone of that half-angle about `+z`) to [`MAX_OPTICAL_DISTANCE`] or its
/// end by roulette, calling `collide(pos, τ, dir, w)` at every collision after the first (with
/// the weight and direction it arrives with), and `moved(from, to, w, scattered)` for every
/// straight step (`scattered`: not the first, unscattered one).
fn trace_photon(
    rng: &mut ChaCha8Rng,
    sampler: &AngleSampler,
    albedo: f64,
    alpha_rad: f64,
    mut collide: impl FnMut([f64; 3], f64, [f64; 3], f64),
    mut moved: impl FnMut([f64; 3], [f64; 3], f64, bool),
) {
    let mut pos = [0.0f64; 3];
    let mut dir = [0.0, 0.0, 1.0];
    if alpha_rad > 0.0 {
        let cos = 1.0 - rng.random::<f64>() * (1.0 - alpha_rad.cos());
        dir = turn(
            dir,
            cos.clamp(-1.0, 1.0).acos().sin_cos(),
            (std::f64::consts::TAU * rng.random::<f64>()).sin_cos(),
        );
    }
    let mut w = 1.0;
    let mut first = true;
    loop {
        let step = -(1.0 - rng.random::<f64>()).ln();
        let from = pos;
        for a in 0..3 {
            pos[a] += step * dir[a];
        }
        moved(from, pos, w, !first);
        let tau = (pos[0] * pos[0] + pos[1] * pos[1] + pos[2] * pos[2]).sqrt();
        if tau >= MAX_OPTICAL_DISTANCE {
            return;
        }
        if !first {
            collide(pos, tau, dir, w);
        }
        first = false;
        w *= albedo;
        if w < ROULETTE_BELOW {
            if rng.random::<f64>() >= 0.1 {
                return;
            }
            w *= 10.0;
        }
        dir = turn(
            dir,
            sampler.sample(rng.random()).sin_cos(),
            (std::f64::consts::TAU * rng.random::<f64>()).sin_cos(),
        );
    }
}

/// `dir` turned by the polar angle `θ` at azimuth `φ` about itself, each given as
/// `(sin, cos)`.
fn turn(dir: [f64; 3], (st, ct): (f64, f64), (sp, cp): (f64, f64)) -> [f64; 3] {
    let [x, y, z] = dir;
    if z.abs() > 0.999_999 {
        let s = z.signum();
        return [st * cp, st * sp, s * ct];
    }
    let d = (1.0 - z * z).sqrt();
    [st * (x * z * cp - y * sp) / d + x * ct, st * (y * z * cp + x * sp) / d + y * ct, -st * cp * d + z * ct]
}

/// The cache folder: `UWLLF_CACHE_DIR`, else `$XDG_CACHE_HOME/uwllf`, else `~/.cache/uwllf`;
/// `None` when none can be named.
pub fn cache_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("UWLLF_CACHE_DIR") {
        return Some(PathBuf::from(d));
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(d).join("uwllf"));
    }
    std::env::var_os("HOME").filter(|d| !d.is_empty()).map(|h| PathBuf::from(h).join(".cache").join("uwllf"))
}

fn cache_key(albedo: f64, phase: &Phase) -> String {
    format!(
        "v{FORMAT_VERSION} photons={PHOTONS} tau={TAU_CELLS} psi={PSI_CELLS} chi={CHI_NODES} \
         planar_chi={PLANAR_CHI_NODES} phi={PHI_NODES} \
         albedo={:016x} phase={phase:?}",
        albedo.to_bits()
    )
}

/// 64-bit FNV-1a: a stable file name for a key (the key itself is stored and compared).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

const NOT_FOUND: &str = "not found";

fn read(path: &Path, key: &str, phase: &Phase) -> Result<PencilField, String> {
    let meta = match std::fs::metadata(path) {
        Err(_) => return Err(NOT_FOUND.into()),
        Ok(m) => m,
    };
    let cells = TAU_CELLS * PSI_CELLS * DIRECTIONS;
    let planar_cells = TAU_CELLS * PSI_CELLS * PLANAR_DIRECTIONS;
    let values = 4 * cells + planar_cells + ReturnSpread::len() + 1;
    let expected = 8 + 4 + 8 + key.len() as u64 + 8 * values as u64 + 4;
    if !meta.is_file() || meta.len() != expected {
        return Err(format!("{} bytes, expected {expected}", meta.len()));
    }
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let (body, tail) = bytes.split_at(bytes.len() - 4);
    if crc32fast::hash(body).to_le_bytes() != tail {
        return Err("checksum mismatch".into());
    }
    if &body[..8] != MAGIC || u32::from_le_bytes(body[8..12].try_into().expect("4 bytes")) != FORMAT_VERSION {
        return Err("another format version".into());
    }
    let key_len = u64::from_le_bytes(body[12..20].try_into().expect("8 bytes")) as usize;
    if key_len != key.len() || &body[20..20 + key_len] != key.as_bytes() {
        return Err("made for another water".into());
    }
    let mut numbers =
        body[20 + key_len..].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")));
    let albedo = numbers.next().ok_or("truncated")?;
    let emission: Vec<f64> = numbers.by_ref().take(cells).collect();
    let planar: Vec<f64> = numbers.by_ref().take(planar_cells).collect();
    let shadow: Vec<f64> = numbers.by_ref().take(3 * cells).collect();
    let return_spread =
        ReturnSpread::from_values(numbers.collect()).ok_or("a return spread that is not a share")?;
    if emission.iter().chain(&planar).chain(&shadow).any(|v| !v.is_finite() || *v < 0.0) {
        return Err("a value that is negative or not finite".into());
    }
    let psi_edges =
        (0..=PSI_CELLS).map(|j| std::f64::consts::PI * (j as f64 / PSI_CELLS as f64).powi(2)).collect();
    Ok(PencilField {
        albedo,
        tau_edges: tau_edges(),
        psi_edges,
        emission,
        planar,
        shadow,
        return_spread,
        rows: PencilRows::default(),
        share: ForwardShare::new(phase),
    })
}

/// Writes the cache file atomically ([`uwllf_fsio::write_atomic`]: a temporary file, then a
/// rename), creating its directory first.
fn write(path: &Path, key: &str, field: &PencilField) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let mut body = Vec::with_capacity(32 + key.len() + 40 * field.emission.len());
    body.extend_from_slice(MAGIC);
    body.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    body.extend_from_slice(&(key.len() as u64).to_le_bytes());
    body.extend_from_slice(key.as_bytes());
    body.extend_from_slice(&field.albedo.to_le_bytes());
    for v in
        field.emission.iter().chain(&field.planar).chain(&field.shadow).chain(field.return_spread.values())
    {
        body.extend_from_slice(&v.to_le_bytes());
    }
    let crc = crc32fast::hash(&body);
    body.extend_from_slice(&crc.to_le_bytes());
    uwllf_fsio::write_atomic(path, &body).map_err(std::io::Error::other)
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwllf_optics::HenyeyGreenstein;

    fn hg(g: f64) -> Phase {
        Phase::HenyeyGreenstein(HenyeyGreenstein::new(g).unwrap())
    }

    #[test]
    fn light_the_same_from_every_direction_is_tallied_the_same_towards_every_direction() {
        // X-Val: in light of radiance 1 from every direction, the emission into any direction
        // is the whole of what the cap-averaged phase function holds (1 for Henyey-Greenstein,
        // 0.91 for Petzold's turbid harbour, green::cap_averaged), the same at every node, and
        // the emission scattered by less than a cap's angle is that cap's F̄, so E_k / F̄_k = 1:
        // the shadow reads the radiance. Directions on a grid uniform in cos γ and in φ over
        // [0, π], the folded azimuth of `local_angles`, binned and expanded as a build does.
        // (With the folded collision counted whole at |φ − φ_m|, the nodes off the plane
        // φ = 0, π got up to twice the light.) The caps' edges fall on the table's 1° × 5° grid
        // of (γ, Δφ), coarse for the 10° cap at nodes far from r̂ (there it reads 0.87 in
        // Henyey-Greenstein 0.8 water); the others within 3.5 %.
        for (phase, whole) in [
            (
                Phase::Tabulated(uwllf_optics::Tabulated::petzold(uwllf_optics::PetzoldWater::TurbidHarbor)),
                0.91,
            ),
            (hg(0.8), 1.0),
        ] {
            let response = Response::new(&phase, 1.0);
            let share = ForwardShare::new(&phase);
            let (rows, columns) = (720, 360);
            let w = 2.0 * std::f64::consts::TAU / (rows * columns) as f64;
            let mut bins = vec![0.0f32; BINS];
            for i in 0..rows {
                let cos_gamma = -1.0 + 2.0 * (i as f64 + 0.5) / rows as f64;
                for j in 0..columns {
                    let phi = std::f64::consts::PI * (j as f64 + 0.5) / columns as f64;
                    bins[response.bin(cos_gamma, phi.cos())] += w as f32;
                }
            }
            let mut out = vec![0.0; PER_CELL];
            response.expand(&bins, &mut out);
            for k in 0..CHI_NODES {
                for m in 0..PHI_NODES {
                    let node = &out[m * PER_AZIMUTH..][..PER_AZIMUTH];
                    let emission = node[k];
                    assert!((emission / whole - 1.0).abs() < 0.02, "{phase:?}, node {k}, {m}: {emission}");
                    for (c, tolerance) in [0.15, 0.035, 0.035].into_iter().enumerate() {
                        let radiance = node[SHADOW_AT + 3 * k + c] / share.tallied_at_cap(c);
                        assert!(
                            (radiance - 1.0).abs() < tolerance,
                            "{phase:?}, node {k}, {m}, cap {c}: {radiance}"
                        );
                    }
                }
            }
        }
    }

    /// The light scattered twice from a pencil, towards direction `(χ, φ)` of the local frame,
    /// averaged over cell `(i, j)`: `ω₀² ∫ e^{−z} p(θ₁) p̃(θ₂) e^{−d} / d² dz` over the pencil's
    /// points `Q = (0, 0, z)`, `d = |P − Q|`, `θ₁` the turn at `Q` from `+z` towards `P`, `θ₂`
    /// the turn at `P` towards the direction (`p̃` the cap-averaged function the table tallies).
    fn twice_scattered(f: &PencilField, phase: &Phase, i: usize, j: usize, chi: f64, phi: f64) -> f64 {
        let averaged = cap_averaged(phase, std::f64::consts::PI);
        let p_cap = |mu: f64| cap_averaged_at(&averaged, mu);
        let albedo = f.albedo();
        let (t0, t1) = (f.tau_edges()[i], f.tau_edges()[i + 1]);
        let (p0, p1) = (f.psi_edges()[j], f.psi_edges()[j + 1]);
        let n = 12;
        let (mut sum, mut weight) = (0.0, 0.0);
        for a in 0..n {
            let tau = t0 + (t1 - t0) * (a as f64 + 0.5) / n as f64;
            for b in 0..n {
                let psi = p0 + (p1 - p0) * (b as f64 + 0.5) / n as f64;
                let w = tau * tau * psi.sin();
                let pos = [tau * psi.sin(), 0.0, tau * psi.cos()];
                let r = [psi.sin(), 0.0, psi.cos()];
                // e2: +z made perpendicular to r̂; e3 = r̂ × e2 (local_angles' frame).
                let e2 = [-psi.cos() * psi.sin(), 0.0, 1.0 - psi.cos() * psi.cos()];
                let e2n = (e2[0] * e2[0] + e2[2] * e2[2]).sqrt();
                let e2 = [e2[0] / e2n, 0.0, e2[2] / e2n];
                let e3 =
                    [r[1] * e2[2] - r[2] * e2[1], r[2] * e2[0] - r[0] * e2[2], r[0] * e2[1] - r[1] * e2[0]];
                let o: [f64; 3] = std::array::from_fn(|k| {
                    chi.cos() * r[k] + chi.sin() * (phi.cos() * e2[k] + phi.sin() * e3[k])
                });
                let steps = 30_000;
                let dz = MAX_OPTICAL_DISTANCE / steps as f64;
                let mut line = 0.0;
                for s in 0..steps {
                    let z = (s as f64 + 0.5) * dz;
                    let u = [pos[0], pos[1], pos[2] - z];
                    let d = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                    if z + d >= MAX_OPTICAL_DISTANCE {
                        continue;
                    }
                    let cos1 = u[2] / d;
                    let cos2 = (u[0] * o[0] + u[1] * o[1] + u[2] * o[2]) / d;
                    line += (-z - d).exp() * phase.value(cos1) * p_cap(cos2) / (d * d) * dz;
                }
                sum += w * albedo * albedo * line;
                weight += w;
            }
        }
        sum / weight
    }

    #[test]
    fn at_low_albedo_the_table_is_the_light_scattered_twice() {
        // X-Val: with ω₀ = 0.002 the light scattered three times or more is a fraction of a
        // percent of the twice scattered, so the table's emission is the semi-analytic double
        // scattering of `twice_scattered` (Henyey-Greenstein 0.8; 0.986-1.029 of it at these
        // cells and nodes with 1.2e7 photons, 2026-12-25; at ω₀ = 0.02 the table is 4-13 % above
        // it from τ = 2 to 4.7, the third order that reaches beside the beam by two turns).
        let phase = hg(0.8);
        let f = PencilField::build_with(0.002, &phase, 12_000_000);
        for (i, j) in [(36, 14), (36, 26), (38, 20), (40, 14), (40, 20), (42, 20)] {
            for (k, m) in [(4, 0), (10, 3)] {
                let table = f.emission(i, j)[k * PHI_NODES + m];
                let exact = twice_scattered(&f, &phase, i, j, chi_node_rad(k), phi_node_rad(m));
                assert!(
                    (table / exact - 1.0).abs() < 0.05,
                    "cell ({i}, {j}), node ({k}, {m}): table {table:e} against {exact:e}"
                );
            }
        }
    }

    #[test]
    fn a_bin_is_the_nearest_node_in_each_angle() {
        // The search among halfway cosines against rounding the angles themselves.
        let response = Response::new(&hg(0.8), 1.0);
        for i in 0..2000 {
            let gamma = std::f64::consts::PI * (i as f64 + 0.37) / 2000.0;
            let phi = std::f64::consts::PI * ((i * 7919) % 2000) as f64 / 2000.0 + 1e-4;
            let g = (gamma / std::f64::consts::PI * (GAMMA_NODES - 1) as f64).round() as usize;
            let d = (phi.min(std::f64::consts::PI) / std::f64::consts::PI * (DELTA_NODES - 1) as f64).round()
                as usize;
            assert_eq!(response.bin(gamma.cos(), phi.cos()), g * DELTA_NODES + d, "γ {gamma}, φ {phi}");
        }
    }

    #[test]
    fn collisions_held_and_added_by_block_are_their_sums() {
        let mut bins = CellBins::new();
        let cells = TAU_CELLS * PSI_CELLS * BINS;
        let mut expected = vec![0.0f32; cells];
        // More than PENDING, so a flush falls in the middle.
        for n in 0..PENDING + 12_345 {
            let i = (n * 2_654_435_761) % cells;
            let w = 1.0 / (1 + n % 7) as f32;
            bins.add(i, w);
            expected[i] += w;
        }
        assert_eq!(bins.into_sums(), expected);
    }

    /// Net outward flux of the scattered light through the sphere through the middle of radial
    /// cell `i`, per unit power: the inward-facing irradiance minus the outward-facing, over
    /// the sphere, taken from the cell's volume average of a density falling as 1/τ².
    fn net_scattered_flux(f: &PencilField, i: usize) -> f64 {
        let (t0, t1) = (f.tau_edges()[i], f.tau_edges()[i + 1]);
        let shell = (t1.powi(3) - t0.powi(3)) / (3.0 * (t1 - t0));
        let outward = (PLANAR_CHI_NODES - 1) * PHI_NODES; // a face towards the source: χ = π
        (0..PSI_CELLS)
            .map(|j| {
                let (p0, p1) = (f.psi_edges()[j], f.psi_edges()[j + 1]);
                let p = f.planar(i, j);
                (p[outward] - p[0]) * std::f64::consts::TAU * (p0.cos() - p1.cos())
            })
            .sum::<f64>()
            * shell
    }

    #[test]
    fn without_absorption_the_flux_through_a_sphere_is_the_sources_power() {
        // X-Val: in water that does not absorb, the net flux through any sphere about the source
        // is its power; the unscattered part through the cell [t0, t1] is ∫e^{−τ}dτ / (t1 − t0).
        let f = PencilField::build_with(1.0, &hg(0.8), 40_000);
        for i in [28, 38, 46] {
            let (t0, t1) = (f.tau_edges()[i], f.tau_edges()[i + 1]);
            let direct = ((-t0).exp() - (-t1).exp()) / (t1 - t0);
            let total = direct + net_scattered_flux(&f, i);
            assert!((total - 1.0).abs() < 0.02, "cell {i} (τ {t0:.2}–{t1:.2}): {total}");
        }
    }

    #[test]
    fn absorption_takes_its_share() {
        // With albedo ω₀ the scattered flux is below the lossless one and above zero.
        let f = PencilField::build_with(0.5, &hg(0.8), 20_000);
        let i = 38;
        let s = net_scattered_flux(&f, i);
        assert!(s > 0.0 && s < 1.0, "{s}");
    }

    #[test]
    fn a_cache_file_that_is_truncated_corrupt_or_of_another_water_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pencil.bin");
        let f = PencilField::build_with(0.8, &hg(0.9), 10_000);
        let key = cache_key(0.8, &hg(0.9));
        write(&path, &key, &f).unwrap();
        assert_eq!(read(&path, &key, &hg(0.9)).unwrap(), f);
        assert!(read(&path, &cache_key(0.7, &hg(0.9)), &hg(0.9)).unwrap_err().contains("another water"));
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[100] ^= 0xff;
        std::fs::write(&path, &bytes).unwrap();
        assert!(read(&path, &key, &hg(0.9)).unwrap_err().contains("checksum"));
        std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
        assert!(read(&path, &key, &hg(0.9)).unwrap_err().contains("bytes"));
        assert_eq!(read(&dir.path().join("none.bin"), &key, &hg(0.9)).unwrap_err(), NOT_FOUND);
    }
}
