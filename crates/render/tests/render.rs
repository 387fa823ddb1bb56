//! The renderer against the model, and its images' invariants (issue: renderer).

use uwllf_model::{Model, ModelOptions, Silent};
use uwllf_optics::{Vec3, paper};
use uwllf_render::{Board, PathMethod, Pattern, Pool, RenderScene, RenderSettings, render};

fn board(range_m: f64) -> Board {
    Board {
        centre_m: Vec3::new(0.0, 0.0, range_m),
        width_m: 0.54,
        height_m: 0.45,
        tilt_rad: 0.0,
        reflectance: 0.6,
        pattern: Pattern::Plain,
    }
}

fn scene(range_m: f64) -> RenderScene {
    let mut s = paper::design_case();
    s.target = s.target.at_range(range_m).unwrap();
    RenderScene::new(Model::new(s, ModelOptions::default()).unwrap(), board(range_m), None).unwrap()
}

#[test]
fn the_axis_pixel_is_the_model() {
    // An odd image: the centre pixel's ray is the optical axis. Its surface term is the model's
    // L_T and its path term the model's L(0, r0), to 1e-6 (issue requirement).
    for r in [1.0, 3.0, 5.10] {
        let sc = scene(r);
        let settings = RenderSettings { path: PathMethod::Exact, ..RenderSettings::new(41, 31) };
        let img = render(&sc, &settings, &Silent).unwrap();
        let e = sc.model.evaluate_range(r).unwrap();
        let (s, p) = (img.surface.get(20, 15), img.path.get(20, 15));
        assert!(
            (s / e.target_luminance.total() - 1.0).abs() < 1e-6,
            "{r} m: L_T {s} vs {}",
            e.target_luminance.total()
        );
        assert!(
            (p / e.path_luminance.total() - 1.0).abs() < 1e-6,
            "{r} m: path {p} vs {}",
            e.path_luminance.total()
        );
        assert_eq!(img.mask.get(20, 15), 255);
    }
}

#[test]
fn interpolated_path_follows_the_exact_one() {
    let sc = scene(3.0);
    let exact =
        render(&sc, &RenderSettings { path: PathMethod::Exact, ..RenderSettings::new(80, 60) }, &Silent)
            .unwrap();
    let fast = render(&sc, &RenderSettings::new(80, 60), &Silent).unwrap();
    let mut worst: f64 = 0.0;
    let mut sum = 0.0;
    for (a, b) in exact.path.data.iter().zip(&fast.path.data) {
        let rel = (a - b).abs() / a;
        worst = worst.max(rel);
        sum += rel;
    }
    let mean = sum / exact.path.data.len() as f64;
    eprintln!("interpolated path luminance: mean error {mean:.2e}, worst {worst:.2e}");
    assert!(mean < 5e-3, "mean {mean}");
    assert!(worst < 5e-2, "worst {worst}");
    // The surface term is computed exactly either way.
    assert_eq!(exact.surface, fast.surface);
    assert_eq!(exact.mask, fast.mask);
}

#[test]
fn the_mask_covers_the_board() {
    let sc = scene(2.0);
    let img = render(&sc, &RenderSettings::new(640, 480), &Silent).unwrap();
    let target = img.mask.data.iter().filter(|&&v| v == 255).count() as f64;
    // The board subtends 0.54 / 2 × 0.45 / 2 in tangent; a pixel is 2 tan(h/2) / 640 wide.
    let cam = &sc.model.scene().camera;
    let (h, v) = cam.fov_water_horizontal_vertical_rad();
    let px_w = 2.0 * (0.5 * h).tan() / 640.0;
    let px_h = 2.0 * (0.5 * v).tan() / 480.0;
    let expect = (0.27 / px_w) * (0.225 / px_h);
    assert!((target / expect - 1.0).abs() < 0.02, "{target} pixels vs {expect}");
    assert!(img.mask.data.contains(&128));
}

#[test]
fn the_same_bytes_whatever_the_thread_count() {
    let sc = scene(4.0);
    let settings = RenderSettings { samples_per_side: 2, ..RenderSettings::new(64, 48) };
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let a = one.install(|| render(&sc, &settings, &Silent).unwrap());
    let b = two.install(|| render(&sc, &settings, &Silent).unwrap());
    assert_eq!(a, b);
}

#[test]
fn strips_alternate_across_the_board() {
    // A wide beam lights the whole board, so only the print changes the brightness across it.
    let mut s = paper::scene_with(paper::water(paper::ALBEDO), vec![paper::source(1.4, 2.24e5)]);
    s.target = s.target.at_range(2.4).unwrap();
    let b = Board {
        width_m: 2.0,
        height_m: 0.4,
        pattern: Pattern::Strips { band_m: 0.1, vertical: true, black_reflectance: 0.04 },
        ..board(2.4)
    };
    let sc = RenderScene::new(Model::new(s, ModelOptions::default()).unwrap(), b, None).unwrap();
    let img = render(&sc, &RenderSettings::new(320, 240), &Silent).unwrap();
    // Along the centre row the surface term switches at every band edge: 20 bands, 19 edges.
    let row: Vec<f64> = (0..320).map(|x| img.surface.get(x, 120)).collect();
    let mut edges = 0;
    for w in row.windows(2) {
        if w[0] > 0.0 && w[1] > 0.0 && (w[0] / w[1]).ln().abs() > 1.5 {
            edges += 1;
        }
    }
    assert_eq!(edges, 19, "{row:?}");
}

#[test]
fn impossible_geometry_is_refused() {
    let m = || Model::new(paper::design_case(), ModelOptions::default()).unwrap();
    // A board behind the camera.
    assert!(RenderScene::new(m(), board(-1.0), None).is_err());
    // The target beyond the pool's far wall (7.5 m from the camera).
    assert!(RenderScene::new(m(), board(7.9), Some(Pool::paper(0.5, 0.3))).is_err());
    // A source outside a narrower pool.
    let narrow = Pool { x_min: -1.0, x_max: 1.0, ..Pool::paper(0.5, 0.3) };
    let err = RenderScene::new(m(), board(3.0), Some(narrow)).unwrap_err().to_string();
    assert!(err.contains("source `RDLF`"), "{err}");
    // Resolution 0.
    let sc = scene(3.0);
    assert!(render(&sc, &RenderSettings::new(0, 10), &Silent).is_err());
}

#[test]
fn pool_walls_light_up_and_end_the_line_of_sight() {
    let mut s = paper::design_case();
    s.target = s.target.at_range(3.0).unwrap();
    let sc = RenderScene::new(
        Model::new(s, ModelOptions::default()).unwrap(),
        board(3.0),
        Some(Pool::paper(0.5, 0.3)),
    )
    .unwrap();
    let img = render(&sc, &RenderSettings::new(80, 60), &Silent).unwrap();
    // A corner pixel sees a wall or the floor: a surface term, and less path than open water.
    let open = render(&scene(3.0), &RenderSettings::new(80, 60), &Silent).unwrap();
    assert!(img.surface.get(0, 59) > 0.0);
    assert!(img.path.get(0, 59) <= open.path.get(0, 59));
}

#[test]
fn forward_scatter_blurs_only_the_scattered_share() {
    let sc = scene(3.0);
    let sharp = render(&sc, &RenderSettings::new(160, 120), &Silent).unwrap();
    let settings = RenderSettings {
        forward_scatter: Some(uwllf_render::ForwardScatter { damping_rad_per_m: 0.01 }),
        ..RenderSettings::new(160, 120)
    };
    let blurred = render(&sc, &settings, &Silent).unwrap();
    // Light is conserved (up to what spills past the image edges), the board's edge softens,
    // and the path luminance is untouched.
    let sum = |g: &uwllf_render::image_io::Gray<f64>| g.data.iter().sum::<f64>();
    assert!((sum(&blurred.surface) / sum(&sharp.surface) - 1.0).abs() < 0.02);
    assert_eq!(blurred.path, sharp.path);
    let outside_edge = |img: &uwllf_render::SceneImage| {
        (0..160)
            .map(|x| img.surface.get(x, 60))
            .zip(sharp.mask.data[60 * 160..61 * 160].iter())
            .filter(|(_, m)| **m != 255)
            .map(|(v, _)| v)
            .sum::<f64>()
    };
    assert!(outside_edge(&blurred) > outside_edge(&sharp));
}

#[test]
fn a_board_that_fills_the_frame_against_its_background_frame_is_the_models_contrast() {
    // A 1 × 1 frame: its one ray is the optical axis, the board fills it (no ring), and the
    // background frame — the same rig without the board — sees the open water behind it. Their
    // contrast is Eq. 7's, (L_T + L(0, r0) − L_B) / L_B, the model's at that range: the
    // renderer's surface and path terms are the model's to 1e-6 (the_axis_pixel_is_the_model),
    // and the model's background ends at its scan's far end, 15 AL (10.5 m), beyond which
    // exp(−c · 10.5 m) = 6e-7 of the light is left: 1e-5 holds both.
    for r in [0.2, 0.4] {
        let sc = scene(r);
        let settings = RenderSettings { path: PathMethod::Exact, ..RenderSettings::new(1, 1) };
        let img = render(&sc, &settings, &Silent).unwrap();
        let bg = render(&sc.clone().without_board(), &settings, &Silent).unwrap();
        assert_eq!((img.mask.data[0], bg.mask.data[0]), (255, 0));
        assert_eq!(img.mask_contrast(), None, "no ring: the frame alone gives no contrast");
        let c = img.contrast_against(&bg).unwrap();
        let model = sc.model.evaluate_range(r).unwrap().contrast.unwrap();
        assert!((c / model - 1.0).abs() < 1e-5, "{r} m: {c} against the model's {model}");
    }
}
