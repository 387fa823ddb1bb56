//! The field of view from images of a striped board at a known FOV (docs/model.md §7, issue: fov).
//!
//! The images are pinhole projections made here, independently of the renderer (this crate has
//! no physics and cannot run the binary; `crates/cli/tests/fov.rs` checks the renderer's
//! images): pixel `(x, y)` covers `[x, x + 1) × [y, y + 1)` and sees the board point
//! `d · ((2u / W − 1) tan(h/2), (1 − 2v / H) tan(v/2))`, each pixel the mean of 4 × 4 samples
//! so that the edges fall between pixel boundaries. X-Val: the true angles are those of the
//! projection, `tan(h/2) = tan(diag/2) · W / √(W² + H²)`.

use uwllf_imageio::{Decoded, Gray, encode_png16, read_image, write_atomic};
use uwllf_lab::fov::{FovError, Profile, measure_fov};

/// A camera looking at a board of bands at `distance_m`.
#[derive(Clone, Copy)]
struct Scene {
    width_px: u32,
    height_px: u32,
    diagonal_deg: f64,
    distance_m: f64,
    band_m: f64,
    /// Bands run up and down (alternate across x); else across.
    vertical_bands: bool,
    /// A hard-edged beam spot ten times as bright: centre [m on the board] and radius [m].
    spot: Option<([f64; 2], f64)>,
    /// Print bands (else a plain board).
    striped: bool,
}

impl Scene {
    fn default_camera() -> Self {
        Scene {
            width_px: 640,
            height_px: 480,
            diagonal_deg: 70.0,
            distance_m: 2.4,
            band_m: 0.1,
            vertical_bands: true,
            spot: None,
            striped: true,
        }
    }

    fn tan_half(&self) -> (f64, f64) {
        let t = (0.5 * self.diagonal_deg.to_radians()).tan();
        let (w, h) = (f64::from(self.width_px), f64::from(self.height_px));
        (t * w / w.hypot(h), t * h / w.hypot(h))
    }

    /// The true horizontal, vertical and diagonal angles [deg].
    fn truth(&self) -> [f64; 3] {
        let (th, tv) = self.tan_half();
        let deg = |t: f64| 2.0 * t.atan().to_degrees();
        [deg(th), deg(tv), self.diagonal_deg]
    }

    /// Scene radiance at board point (x, y) [m], in relative units: the bands (white 0.6, black
    /// 0.04, the renderer's), a light falling off from the centre, and the spot.
    fn radiance(&self, x: f64, y: f64) -> f64 {
        let along = if self.vertical_bands { x } else { -y };
        // Bands start at the board's edge 2 m left of (or above) the axis, white first.
        let band = ((along + 2.0) / self.band_m).floor() as i64;
        let r = if !self.striped || band % 2 == 0 { 0.6 } else { 0.04 };
        let falloff = 1.0 / (1.0 + 0.4 * (x * x + y * y));
        let spot = match self.spot {
            Some(([cx, cy], rad)) if (x - cx).hypot(y - cy) < rad => 10.0,
            _ => 1.0,
        };
        r * falloff * spot + 0.002 // a little path radiance
    }

    /// The linear image, 4 × 4 samples a pixel, scaled so the brightest pixel is `peak`.
    fn image(&self, peak: f64) -> Gray<f64> {
        const SS: u32 = 4;
        let (th, tv) = self.tan_half();
        let (w, h) = (f64::from(self.width_px), f64::from(self.height_px));
        let mut img = Gray::new(self.width_px, self.height_px);
        for py in 0..self.height_px {
            for px in 0..self.width_px {
                let mut sum = 0.0;
                for sy in 0..SS {
                    for sx in 0..SS {
                        let u = f64::from(px) + (f64::from(sx) + 0.5) / f64::from(SS);
                        let v = f64::from(py) + (f64::from(sy) + 0.5) / f64::from(SS);
                        let x = self.distance_m * (2.0 * u / w - 1.0) * th;
                        let y = self.distance_m * (1.0 - 2.0 * v / h) * tv;
                        sum += self.radiance(x, y);
                    }
                }
                img.set(px, py, sum / f64::from(SS * SS));
            }
        }
        let max = img.data.iter().copied().fold(0.0, f64::max);
        for v in &mut img.data {
            *v *= peak / max;
        }
        img
    }
}

/// A grey image of integer DN: `black + value`, with Gaussian-ish noise of `noise_dn` (sum of
/// uniforms from a fixed-seed generator), rounded and clipped to the bit depth.
fn quantise(img: &Gray<f64>, bits: u8, black_dn: f64, noise_dn: f64) -> Decoded {
    let max = 2f64.powi(i32::from(bits)) - 1.0;
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let samples = img
        .data
        .iter()
        .map(|v| {
            // Twelve uniforms less six: mean 0, variance 1.
            let g: f64 = (0..12).map(|_| uniform()).sum::<f64>() - 6.0;
            (black_dn + v + noise_dn * g).round().clamp(0.0, max)
        })
        .collect();
    Decoded::new(img.width, img.height, 1, bits, samples).unwrap()
}

/// Tolerance on a noise-free image [deg]. Each edge lands in a pixel partly white (a quarter,
/// a half, three quarters with 4 × 4 samples), and the linear interpolation between centres
/// places it up to about 0.2 px off; over the ~570 px between the first and the last edge at
/// 58° that is ±0.4 px, ±0.04°. Twice that.
const TOL_DEG: f64 = 0.08;

fn check(m: &uwllf_lab::fov::FovMeasurement, truth: [f64; 3], tol_deg: f64) -> [f64; 3] {
    let got = [m.horizontal_deg, m.vertical_deg, m.diagonal_deg];
    let err = [got[0] - truth[0], got[1] - truth[1], got[2] - truth[2]];
    for (e, name) in err.iter().zip(["horizontal", "vertical", "diagonal"]) {
        assert!(e.abs() < tol_deg, "{name}: measured {got:?}, true {truth:?}");
    }
    err
}

#[test]
fn a_pinhole_image_gives_the_true_angles() {
    let s = Scene::default_camera();
    let img = quantise(&s.image(50000.0), 16, 0.0, 0.0);
    let m = measure_fov(&img, Profile::MiddleRow, s.distance_m, s.band_m, 0.0).unwrap();
    // 70° diagonal at 4:3: 58.512° × 45.577°. The view is 2.69 m wide at 2.4 m, 26.9 bands;
    // the edges within 0.75 band of the sides are given up, so 24 to 26 are used.
    assert!((24..=26).contains(&m.bands_used), "{}", m.bands_used);
    let err = check(&m, s.truth(), TOL_DEG);
    eprintln!("pinhole: errors {err:?} deg");
}

#[test]
fn a_beam_spot_and_fall_off_do_not_move_the_edges() {
    // The spot 0.72 m right of the axis, 0.18 m in radius: where the paper's light lands at
    // 2.4 m. Inside it the black bands outshine the white ones outside.
    let s = Scene { spot: Some(([0.715, 0.0], 0.18)), ..Scene::default_camera() };
    let img = quantise(&s.image(60000.0), 16, 0.0, 0.0);
    let m = measure_fov(&img, Profile::MiddleRow, s.distance_m, s.band_m, 0.0).unwrap();
    assert!(m.bands_used >= 24, "{}", m.bands_used);
    let err = check(&m, s.truth(), TOL_DEG);
    eprintln!("beam spot: errors {err:?} deg");
}

#[test]
fn noise_eight_bits_and_a_black_level() {
    // 8 bits, a black level of 16 DN, noise of 2 DN on a peak of 230 DN (the dim white bands at
    // the side are some 18 DN above the black ones).
    let s = Scene { spot: Some(([0.715, 0.0], 0.18)), ..Scene::default_camera() };
    let img = quantise(&s.image(214.0), 8, 16.0, 2.0);
    let m = measure_fov(&img, Profile::MiddleRow, s.distance_m, s.band_m, 16.0).unwrap();
    // Noise moves each edge by about σ / slope ≈ 2 / 18 px in the dimmest bands: within
    // 2 · TOL_DEG.
    let err = check(&m, s.truth(), 2.0 * TOL_DEG);
    eprintln!("8 bits with noise: errors {err:?} deg, {} bands", m.bands_used);
}

#[test]
fn another_camera_and_distance() {
    let s = Scene { diagonal_deg: 50.0, distance_m: 1.5, ..Scene::default_camera() };
    let img = quantise(&s.image(50000.0), 16, 0.0, 0.0);
    let m = measure_fov(&img, Profile::Row(300), s.distance_m, s.band_m, 0.0).unwrap();
    // 50° diagonal: 40.916° × 31.262°; 1.12 m across at 1.5 m, 11.2 bands of 57 px; the edges
    // at ±0.5 m lie 34 px from the sides, within the 43 px window, so 8 bands are used.
    assert_eq!(m.bands_used, 8);
    let err = check(&m, s.truth(), TOL_DEG);
    eprintln!("50° at 1.5 m: errors {err:?} deg");
}

#[test]
fn bands_across_are_measured_down_a_column() {
    let s = Scene { vertical_bands: false, width_px: 480, height_px: 640, ..Scene::default_camera() };
    let img = quantise(&s.image(50000.0), 16, 0.0, 0.0);
    let m = measure_fov(&img, Profile::Column(240), s.distance_m, s.band_m, 0.0).unwrap();
    assert!(!m.along_width);
    // A portrait 3:4 image: the long side is now vertical.
    let err = check(&m, s.truth(), TOL_DEG);
    eprintln!("column: errors {err:?} deg");
    // Along a row the bands do not change: no edges.
    let e = measure_fov(&img, Profile::MiddleRow, s.distance_m, s.band_m, 0.0).unwrap_err();
    assert!(e.to_string().contains("band edges"), "{e}");
}

#[test]
fn a_png_round_trip() {
    let s = Scene::default_camera();
    let q = quantise(&s.image(50000.0), 16, 0.0, 0.0);
    let g = Gray::from_vec(q.width, q.height, q.samples.iter().map(|&v| v as u16).collect()).unwrap();
    let dir = tempfile::TempDir::new().unwrap();
    let path = dir.path().join("strips.png");
    write_atomic(&path, &encode_png16(&g).unwrap()).unwrap();
    let back = read_image(&path).unwrap();
    let a = measure_fov(&back, Profile::MiddleRow, 2.4, 0.1, 0.0).unwrap();
    let b = measure_fov(&q, Profile::MiddleRow, 2.4, 0.1, 0.0).unwrap();
    assert_eq!(a, b);
}

#[test]
fn a_plain_board_yields_no_number() {
    // The plain board with the beam spot: one bright blob, two edges.
    let s = Scene { striped: false, spot: Some(([0.715, 0.0], 0.18)), ..Scene::default_camera() };
    let img = quantise(&s.image(50000.0), 16, 0.0, 20.0);
    let e = measure_fov(&img, Profile::MiddleRow, 2.4, 0.1, 0.0).unwrap_err();
    assert!(matches!(e, FovError::TooFewEdges { .. } | FovError::UnevenBands { .. }), "{e}");
    assert!(e.to_string().contains("band edges"), "{e}");
    // Nor does a flat image.
    let flat = Decoded::new(64, 48, 1, 8, vec![100.0; 64 * 48]).unwrap();
    let e = measure_fov(&flat, Profile::MiddleRow, 2.4, 0.1, 0.0).unwrap_err();
    assert!(matches!(e, FovError::Flat { .. }) && e.to_string().contains("band edges"), "{e}");
}

#[test]
fn rgb_images_use_the_luminance() {
    let s = Scene::default_camera();
    let grey = quantise(&s.image(50000.0), 16, 0.0, 0.0);
    // The same scene in a bluish RGB: Y = 0.2126 R + 0.7152 G + 0.0722 B.
    let samples: Vec<f64> = grey.samples.iter().flat_map(|&v| [0.5 * v, 0.8 * v, v]).collect();
    let rgb = Decoded::new(grey.width, grey.height, 3, 16, samples).unwrap();
    let a = measure_fov(&rgb, Profile::MiddleRow, 2.4, 0.1, 0.0).unwrap();
    let b = measure_fov(&grey, Profile::MiddleRow, 2.4, 0.1, 0.0).unwrap();
    assert_eq!(a.edges_px.len(), b.edges_px.len());
    assert!((a.horizontal_deg - b.horizontal_deg).abs() < 1e-9);
}
