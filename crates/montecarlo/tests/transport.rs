//! The path tracer against physics it must reproduce exactly or on average (issue: Monte
//! Carlo, tests): single scattering equal to the model's direct-beam Eq. 6 (the tracer with
//! one event and the plain estimator of `single_scatter`; the model is made direct-beam-only
//! by beams narrower than 0.1354 rad, where Duntley's F(φ) clamps to 0, docs/model.md §4), albedo 0 giving
//! Beer–Lambert and nothing else, energy conservation around an isotropic source in a
//! non-absorbing medium, and results independent of the thread count.

use uwllf_model::{Model, ModelOptions};
use uwllf_montecarlo::estimate::run_samples;
use uwllf_montecarlo::image::{Region, region_mean, regions, render};
use uwllf_montecarlo::light_tracing::{Split, combined};
use uwllf_montecarlo::line_of_sight::{AXIS_STREAM, Estimator, estimate_ray};
use uwllf_montecarlo::scene::Lamp;
use uwllf_montecarlo::single_scatter::path_luminance;
use uwllf_montecarlo::{
    Estimate, LineOfSightEstimate, McScene, RayEstimate, Strategies, TraceSettings, Tracer,
};
use uwllf_optics::{
    Aim, Board, Cone, FournierForand, HenyeyGreenstein, Level, LightSource, Pattern, Phase, Pinhole,
    UnitVec3, Vec3, Water, paper,
};

/// The difference of two independent estimates in standard errors of the difference; a part
/// without noise (the board's direct light is an expected value) must be the same number
/// (0, else infinite).
fn z_score(a: Estimate, b: Estimate) -> f64 {
    let sigma = a.stderr.hypot(b.stderr);
    if sigma > 0.0 {
        (a.mean - b.mean) / sigma
    } else if a.mean == b.mean {
        0.0
    } else {
        f64::INFINITY
    }
}

fn narrow(x: f64, y: f64, aim_z: f64, phi: f64) -> LightSource {
    LightSource::new(
        "s",
        Level::Rdlf,
        Vec3::new(x, y, 0.0),
        Aim::Point(Vec3::new(0.0, 0.0, aim_z)),
        phi,
        2.24e5,
    )
    .unwrap()
}

/// A wide board across the line of sight at distance `s` along `direction`, so the path
/// luminance runs over `[0, s]` exactly.
fn stop_at(direction: UnitVec3, s: f64) -> Board {
    Board {
        centre_m: direction.get() * s,
        width_m: 40.0,
        height_m: 40.0,
        tilt_rad: 0.0,
        reflectance: 0.5,
        pattern: Pattern::Plain,
    }
}

fn single(strategies: Strategies) -> TraceSettings {
    TraceSettings::new(1, strategies).unwrap()
}

/// The tracer with one event against the model's direct-beam path luminance; each case has its
/// own seed so the z-scores are independent.
fn check(water: Water, sources: Vec<LightSource>, direction: Vec3, s_max: f64, label: &str, seed: u64) {
    let scene = paper::scene_with(water.clone(), sources.clone());
    let model = Model::new(scene, ModelOptions::default()).unwrap();
    let dir = UnitVec3::new("los", direction).unwrap();
    let los = uwllf_model::path::LineOfSight::new(model.beams(), &model.scene().water, dir, None, 1e-10);
    let exact = los.luminance(0.0, s_max).total();
    // The plain equiangular estimator of `single_scatter`, kept apart from the tracer.
    let plain = path_luminance(&water, &sources, 0.04, dir, s_max, 20_000, seed);
    let z = (plain.mean - exact) / plain.stderr;
    eprintln!(
        "{label}, plain: model {exact:.6e}, MC {:.6e} ± {:.2e} (z = {z:+.2})",
        plain.mean, plain.stderr
    );
    assert!(z.abs() < 3.0, "{label}, plain: z = {z}");
    assert!(plain.stderr / exact < 0.01, "{label}, plain: relative error {}", plain.stderr / exact);
    let board = s_max.is_finite().then(|| stop_at(dir, s_max));
    let mc = McScene::new(water, &sources, 0.04, board, None, None).unwrap();
    for (name, strategies) in [
        ("MIS", Strategies::default()),
        ("equiangular", Strategies { free_flight: false, ..Strategies::default() }),
    ] {
        let tracer = Tracer::new(&mc, single(strategies));
        let r = estimate_ray(&tracer, dir, 20_000, seed, AXIS_STREAM, |_| {});
        let e = r.path_single;
        let z = (e.mean - exact) / e.stderr;
        eprintln!("{label}, {name}: model {exact:.6e}, MC {:.6e} ± {:.2e} (z = {z:+.2})", e.mean, e.stderr);
        assert!(z.abs() < 3.0, "{label}, {name}: z = {z}");
        assert!(e.stderr / exact < 0.02, "{label}, {name}: relative error {}", e.stderr / exact);
        assert_eq!(r.path_multiple.mean, 0.0, "one event: nothing multiple");
        assert_eq!(r.target_scattered.mean, 0.0);
    }
}

#[test]
fn one_event_is_the_models_single_scattering() {
    let petzold = paper::water(paper::ALBEDO);
    let hg = Water::with_default_k(
        paper::C_PER_M,
        0.8,
        Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.85).unwrap()),
    )
    .unwrap();
    let ff =
        Water::with_default_k(0.6, 0.7, Phase::FournierForand(FournierForand::new(1.10, 3.5835).unwrap()))
            .unwrap();
    check(
        petzold.clone(),
        vec![narrow(1.35, 0.0, 5.10, 0.12)],
        Vec3::Z,
        f64::INFINITY,
        "Petzold, axis, open",
        11,
    );
    check(
        petzold.clone(),
        vec![narrow(1.35, 0.0, 5.10, 0.12)],
        Vec3::Z,
        5.10,
        "Petzold, axis, to the target",
        12,
    );
    check(
        petzold,
        vec![narrow(1.35, 0.0, 5.10, 0.13), narrow(-1.35, 0.2, 4.0, 0.1)],
        Vec3::new(0.05, 0.02, 1.0),
        f64::INFINITY,
        "Petzold, off axis, two sources",
        13,
    );
    check(hg, vec![narrow(0.8, -0.3, 3.0, 0.1)], Vec3::new(-0.03, 0.0, 1.0), 6.0, "HG 0.85, off axis", 14);
    check(ff, vec![narrow(1.0, 0.0, 8.0, 0.08)], Vec3::Z, f64::INFINITY, "FF 1.10 / 3.5835", 15);
}

#[test]
fn without_scattering_only_beer_lambert_is_left() {
    let water = paper::water(0.0);
    let lamp = paper::source(paper::PHI_A_RAD, paper::I_A_CD);
    let range = 4.0;
    let mc =
        McScene::new(water, std::slice::from_ref(&lamp), 0.04, Some(paper_board(range)), None, None).unwrap();
    let tracer = Tracer::new(&mc, TraceSettings::new(64, Strategies::default()).unwrap());
    let r = estimate_ray(&tracer, UnitVec3::Z, 2_000, 3, AXIS_STREAM, |_| {});
    assert_eq!(r.path.mean, 0.0, "no path luminance at all");
    assert_eq!(r.target_scattered.mean, 0.0);
    // By hand: the lamp at (1.35, 0, 0) lights the board's centre at l = √(1.35² + 4²) m
    // with cos = 4 / l, then ρ/π and e^{−c r} back to the camera.
    let c = paper::C_PER_M;
    let l = (1.35f64 * 1.35 + range * range).sqrt();
    let e = paper::I_A_CD * (range / l) / (l * l) * (-c * l).exp();
    let expected = 0.6 / std::f64::consts::PI * e * (-c * range).exp();
    assert!(
        (r.target_direct.mean - expected).abs() <= 1e-12 * expected,
        "{} vs {expected}",
        r.target_direct.mean
    );
    assert!(r.target_direct.stderr <= 1e-12 * expected, "no randomness left: {}", r.target_direct.stderr);
}

#[test]
fn an_isotropic_source_in_a_non_absorbing_medium_keeps_its_flux() {
    // Two opposite hemispherical lamps at the origin make an isotropic source of I cd.
    let intensity = 1.0;
    let hemisphere = |axis: UnitVec3| Lamp {
        position_m: Vec3::ZERO,
        cone: Cone { apex: Vec3::ZERO, axis, cos_half_angle: 0.0 },
        intensity_cd: intensity,
    };
    let down = UnitVec3::new("−z", Vec3::NEG_Z).unwrap();
    let (c, radius) = (1.0, 1.0);
    let water = Water::new(c, c, 1.0, Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.5).unwrap())).unwrap();
    let scene = McScene::with_lamps(water, vec![hemisphere(UnitVec3::Z), hemisphere(down)]).unwrap();
    let tracer = Tracer::new(&scene, TraceSettings::new(400, Strategies::default()).unwrap());
    // Net outward flux of scattered light through the sphere of `radius`: a uniform point on
    // it, a cosine-distributed path direction into one hemisphere or the other, and the sign of
    // the light's travel (a path going inwards sees light going outwards).
    let sums = run_samples(
        200_000,
        5,
        0,
        |rng, _| {
            use rand::Rng;
            let u: f64 = 2.0 * rng.random::<f64>() - 1.0;
            let phi = 2.0 * std::f64::consts::PI * rng.random::<f64>();
            let s = (1.0 - u * u).sqrt();
            let n = Vec3::new(s * phi.cos(), s * phi.sin(), u);
            let inwards = rng.random::<f64>() < 0.5;
            let axis = if inwards { -n } else { n };
            let (a, b): (f64, f64) = (rng.random(), rng.random());
            let (t1, t2) = uwllf_montecarlo::sampling::orthonormal_basis(axis);
            let r = a.sqrt();
            let dir = axis * (1.0 - a).sqrt()
                + t1 * (r * (2.0 * std::f64::consts::PI * b).cos())
                + t2 * (r * (2.0 * std::f64::consts::PI * b).sin());
            let mut t = tracer.radiance(n * radius, UnitVec3::new("d", dir.normalize()).unwrap(), rng);
            let sign = if inwards { 1.0 } else { -1.0 };
            // ∫ L cos dω over a hemisphere is π E[L] under cosine sampling; one hemisphere of
            // two at random doubles it; the sphere's area 4π R² scales it to a flux.
            let scale = sign * 2.0 * std::f64::consts::PI * 4.0 * std::f64::consts::PI * radius * radius;
            t.path_single *= scale;
            t.path_multiple *= scale;
            t
        },
        |_| {},
    );
    let flux = sums.estimate(5);
    let source = 4.0 * std::f64::consts::PI * intensity;
    // The unscattered light crosses the sphere too: Φ e^{−c R}.
    let scattered_expected = source * (1.0 - (-c * radius).exp());
    let z = (flux.mean - scattered_expected) / flux.stderr;
    eprintln!(
        "scattered flux {:.5} ± {:.5} lm, expected {scattered_expected:.5} lm (z = {z:+.2})",
        flux.mean, flux.stderr
    );
    assert!(z.abs() < 3.0, "z = {z}");
    assert!(flux.stderr < 0.03 * scattered_expected, "too noisy to mean anything: {}", flux.stderr);
}

/// The experiment's 0.54 m × 0.45 m board of reflectance 0.6 on the axis at `range` [m].
fn paper_board(range: f64) -> Board {
    Board {
        centre_m: Vec3::new(0.0, 0.0, range),
        width_m: 0.54,
        height_m: 0.45,
        tilt_rad: 0.0,
        reflectance: 0.6,
        pattern: Pattern::Plain,
    }
}

fn paper_scene(range: f64) -> McScene {
    let case = paper::design_case();
    McScene::new(case.water.clone(), &case.sources, 0.04, Some(paper_board(range)), None, None).unwrap()
}

#[test]
fn the_same_seed_gives_the_same_result_on_any_number_of_threads() {
    let scene = paper_scene(3.5);
    let settings = TraceSettings::new(16, Strategies::default()).unwrap();
    let t = Tracer::new(&scene, settings);
    let pinhole = Pinhole::new(&paper::camera(), 12, 9);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
            let los = [Estimator::DEFAULT, Estimator::CROSS_CHECK].map(|estimator| {
                LineOfSightEstimate::run(
                    &scene,
                    settings,
                    estimator,
                    UnitVec3::Z,
                    3_000,
                    9,
                    AXIS_STREAM,
                    |_, _, _| {},
                )
            });
            let image = render(&t, &pinhole, 4, 9, || {});
            (los, image)
        })
    };
    let (one, three) = (run(1), run(3));
    assert_eq!(one.0, three.0);
    assert_eq!(one.1, three.1);
    // A different seed differs.
    let other = LineOfSightEstimate::run(
        &scene,
        settings,
        Estimator::DEFAULT,
        UnitVec3::Z,
        3_000,
        10,
        AXIS_STREAM,
        |_, _, _| {},
    );
    assert_ne!(one.0[0].with_target.total, other.with_target.total);
}

#[test]
fn the_image_sees_the_board_where_the_regions_say() {
    let scene = paper_scene(paper::DESIGN_RANGE_M);
    let tracer = Tracer::new(&scene, TraceSettings::new(1, Strategies::default()).unwrap());
    let pinhole = Pinhole::new(&paper::camera(), 32, 24);
    let image = render(&tracer, &pinhole, 8, 1, || {});
    let region = regions(&pinhole, scene.board());
    let target = region_mean(&image, &region, Region::Target).expect("the board is in view");
    let ring = region_mean(&image, &region, Region::BackgroundRing).expect("a ring around it");
    // Where the beam lights it, the board outshines the single scattering beside it.
    assert!(target.mean > 2.0 * ring.mean, "{target:?} vs {ring:?}");
    assert!(image.luminance.iter().chain(&image.stderr).all(|v| v.is_finite() && *v >= 0.0));
}

#[test]
fn more_events_add_light_and_the_parts_add_up() {
    let scene = paper_scene(paper::DESIGN_RANGE_M);
    let one = Tracer::new(&scene, TraceSettings::new(1, Strategies::default()).unwrap());
    let many = Tracer::new(&scene, TraceSettings::new(64, Strategies::default()).unwrap());
    let a = estimate_ray(&one, UnitVec3::Z, 20_000, 2, AXIS_STREAM, |_| {});
    let b = estimate_ray(&many, UnitVec3::Z, 20_000, 2, AXIS_STREAM, |_| {});
    assert_eq!(a.path_multiple.mean, 0.0);
    assert!(b.path_multiple.mean > 0.0 && b.path.mean > a.path.mean, "{a:?} {b:?}");
    assert!(b.target.mean > a.target.mean, "scattered light reaches the board too");
    for r in [a, b] {
        let parts =
            r.target_direct.mean + r.target_scattered.mean + r.path_single.mean + r.path_multiple.mean;
        assert!((parts - r.total.mean).abs() <= 1e-12 * r.total.mean);
    }
}

/// A scene where every estimator converges quickly: a wide 100 cd lamp, HG 0.6, a 1 m board.
fn benign(board: bool) -> McScene {
    let water = Water::with_default_k(0.8, 0.7, Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.6).unwrap()))
        .unwrap();
    let lamp = LightSource::new(
        "s",
        Level::Rdlf,
        Vec3::new(0.5, 0.0, 0.0),
        Aim::Point(Vec3::new(0.0, 0.0, 2.0)),
        1.0,
        100.0,
    )
    .unwrap();
    let board = board.then(|| Board {
        centre_m: Vec3::new(0.0, 0.0, 2.0),
        width_m: 1.0,
        height_m: 1.0,
        tilt_rad: 0.0,
        reflectance: 0.6,
        pattern: Pattern::Plain,
    });
    McScene::new(water, &[lamp], 0.04, board, None, None).unwrap()
}

#[test]
fn light_tracing_and_backward_tracing_agree() {
    let settings = TraceSettings::new(32, Strategies::default()).unwrap();
    for with_board in [false, true] {
        let scene = benign(with_board);
        let backward =
            combined(&scene, settings, UnitVec3::Z, 40_000, 0, Split::glow(0.0), 4, 0, |_, _, _| {});
        // Everything but the exact one-event paths by light tracing, and a split at 0.3 rad.
        for split in [
            Split::glow(f64::INFINITY),
            Split::glow(0.3),
            Split { glow_angle_rad: 0.3, camera_angle_rad: 0.3 },
        ] {
            let glow = split.glow_angle_rad;
            let other = combined(&scene, settings, UnitVec3::Z, 40_000, 100_000, split, 5, 0, |_, _, _| {});
            for (what, a, b) in
                [("target", backward.target, other.target), ("path", backward.path, other.path)]
            {
                if a.mean == 0.0 && b.mean == 0.0 {
                    continue;
                }
                let z = z_score(a, b);
                eprintln!("board {with_board}, {split:?}, {what}: {a:?} vs {b:?} (z = {z:+.2})");
                assert!(z.abs() < 3.0, "board {with_board}, {split:?}, {what}: z = {z}");
                // Light tracing alone is the noisier of the two (tracks running along the line
                // of sight near it); the split one must be precise enough to mean something.
                if glow < 1.0 {
                    assert!(b.stderr < 0.05 * b.mean, "{what}: too noisy to mean anything");
                }
            }
        }
    }
}

#[test]
fn a_zero_glow_angle_leaves_everything_to_the_backward_tracer() {
    let scene = benign(true);
    let settings = TraceSettings::new(16, Strategies::default()).unwrap();
    let tracer = Tracer::new(&scene, settings);
    let backward = estimate_ray(&tracer, UnitVec3::Z, 5_000, 6, 0, |_| {});
    let split = combined(&scene, settings, UnitVec3::Z, 5_000, 5_000, Split::glow(0.0), 6, 0, |_, _, _| {});
    assert_eq!(split.total.mean, backward.total.mean, "the photons add exactly nothing");
}

#[test]
fn a_camera_angle_of_pi_leaves_no_path_to_the_photons() {
    // Every path whose first event on the camera's ray is a scattering turns by less than π
    // there, so the backward tracer keeps them all, glow included, and in open water the
    // photons must add exactly nothing: a photon connecting to the line would count a path
    // twice.
    let scene = benign(false);
    let settings = TraceSettings::new(16, Strategies::default()).unwrap();
    let backward = combined(&scene, settings, UnitVec3::Z, 5_000, 0, Split::glow(0.0), 6, 0, |_, _, _| {});
    let split = Split { glow_angle_rad: f64::INFINITY, camera_angle_rad: std::f64::consts::PI };
    let both = combined(&scene, settings, UnitVec3::Z, 5_000, 5_000, split, 6, 0, |_, _, _| {});
    assert_eq!(both.total.mean, backward.total.mean);
}

/// Splitting at the board changes how the paths that reach the board are drawn, not what
/// they estimate: with it on and off, each part of the line of sight agrees within 3 standard
/// errors of the difference (a false alarm 0.27 % a comparison), on a board in a wide beam
/// (`benign`) and on the paper's board at 1.5 m, outside the narrow beam and lit by
/// scattered light only. In the benign case it is also the less noisy on the light that met
/// the board. On the paper's board it is not, by its error: the board's scattered light is
/// heavy-tailed there (2.6 and 2.8 cd/m² unsplit, 4.1 and 6.3 split, two pairs of seeds of
/// 20 000 paths), and the
/// unsplit run, with a seventh of the paths reaching the board, meets the tail less often and
/// so understates both its mean and its error.
#[test]
fn splitting_at_the_board_leaves_the_means_as_they_were() {
    let switch = |board_splitting| Strategies { board_splitting, ..Strategies::default() };
    for (name, scene) in [("benign, 2 m", benign(true)), ("paper, 1.5 m", paper_scene(1.5))] {
        let (off, on) = same_means_on_and_off(name, &scene, switch, [21, 22]);
        assert!(
            name.starts_with("paper") || on.target_scattered.stderr < off.target_scattered.stderr,
            "{name}: splitting is the less noisy on the board's scattered light: {on:?} vs {off:?}"
        );
    }
}

/// Splitting in the glow changes how many paths go on from a vertex, not what they estimate:
/// with it on and off, each part of the line of sight agrees within 3 standard errors of the
/// difference, on a board in a wide beam and on the paper's board at 3 m, lit by the beam's
/// scattered light; and on the paper's board it does split (more vertices a path).
#[test]
fn splitting_in_the_glow_leaves_the_means_as_they_were() {
    let switch = |glow_splitting| Strategies { glow_splitting, ..Strategies::default() };
    for (name, scene) in [("benign, 2 m", benign(true)), ("paper, 3 m", paper_scene(3.0))] {
        let (off, on) = same_means_on_and_off(name, &scene, switch, [31, 32]);
        if name.starts_with("paper") {
            assert!(
                on.vertices > off.vertices,
                "{name}: {} vertices split, {} not",
                on.vertices,
                off.vertices
            );
        }
    }
}

/// 20 000 paths on the axis of `scene` with a strategy `switch`ed off and on (seeds `seeds`),
/// each part of the line of sight asserted to agree within 3 standard errors of the difference
/// (a false alarm 0.27 % a comparison); the two runs.
fn same_means_on_and_off(
    name: &str,
    scene: &McScene,
    switch: impl Fn(bool) -> Strategies,
    seeds: [u64; 2],
) -> (RayEstimate, RayEstimate) {
    let run = |on: bool, seed: u64| {
        let tracer = Tracer::new(scene, TraceSettings::new(16, switch(on)).unwrap());
        estimate_ray(&tracer, UnitVec3::Z, 20_000, seed, AXIS_STREAM, |_| {})
    };
    let (off, on) = (run(false, seeds[0]), run(true, seeds[1]));
    for (what, a, b) in [
        ("target direct", off.target_direct, on.target_direct),
        ("target scattered", off.target_scattered, on.target_scattered),
        ("path", off.path, on.path),
    ] {
        let z = z_score(a, b);
        eprintln!("{name}, {what}: off {a:?}, on {b:?} (z = {z:+.2})");
        assert!(z.abs() < 3.0, "{name}, {what}: off {a:?}, on {b:?}, z = {z}");
    }
    (off, on)
}

#[test]
fn the_background_less_what_a_ghost_blocks_is_the_path_in_front_of_the_board() {
    use std::ops::ControlFlow;
    use uwllf_montecarlo::ghost::Ghost;
    use uwllf_montecarlo::line_of_sight::{BACKGROUND_STREAM, open_run_until};
    // A broad-scattering water, the paper's lamp and board, the pool's walls (whose light a
    // board hides too): small tails, so a few thousand paths decide.
    let water =
        Water::new(1.2, 1.2, 0.8, Phase::HenyeyGreenstein(HenyeyGreenstein::new(0.6).unwrap())).unwrap();
    let lamp = paper::source(0.3, paper::I_A_CD);
    let pool = uwllf_optics::Pool::paper(0.5, 0.3);
    let settings = TraceSettings::new(32, Strategies::default()).unwrap();
    let open =
        McScene::new(water.clone(), std::slice::from_ref(&lamp), 0.04, None, Some(pool), None).unwrap();
    let ranges = [0.4, 1.5, 3.0];
    let ghosts = ranges.map(|r| Ghost::of(&paper_board(r)));
    let noted =
        open_run_until(&open, settings, UnitVec3::Z, &ghosts, 20_000, 5, BACKGROUND_STREAM, |_, _, _| {
            ControlFlow::Continue(())
        })
        .unwrap();
    // The ghosts change no path: the same sums as the plain run.
    let tracer = Tracer::new(&open, settings);
    let plain = estimate_ray(&tracer, UnitVec3::Z, 20_000, 5, BACKGROUND_STREAM, |_| {});
    assert_eq!(RayEstimate::from_sums(&noted.sums), plain);
    for (k, &r) in ranges.iter().enumerate() {
        let with = McScene::new(
            water.clone(),
            std::slice::from_ref(&lamp),
            0.04,
            Some(paper_board(r)),
            Some(pool),
            None,
        )
        .unwrap();
        let run = estimate_ray(&Tracer::new(&with, settings), UnitVec3::Z, 20_000, 6, AXIS_STREAM, |_| {});
        let blocked = noted.blocked(k);
        let paired = blocked.path_luminance(plain.total);
        let z = z_score(paired, run.path);
        assert!(z.abs() < 4.0, "{r} m: L_b − D {paired:?} vs the board's run {:?} (z = {z:.1})", run.path);
        assert!(blocked.light.mean > 0.0 && blocked.light.mean < plain.total.mean, "{r} m: {blocked:?}");
        // Paired on the same paths, L_b − D is known better than the two runs' difference.
        assert!(paired.stderr < plain.total.stderr.hypot(run.path.stderr), "{r} m: {paired:?}");
    }
    // What a nearer board blocks includes what a farther one does.
    assert!(noted.blocked(0).light.mean > noted.blocked(1).light.mean);
    assert!(noted.blocked(1).light.mean > noted.blocked(2).light.mean);
}
