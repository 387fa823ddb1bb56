//! The scene description peers read (`scene.json`, for `bench/peers/mitsuba_pool.py`); the
//! Monte Carlo engine's scene and settings are `uwllf_workflow::transport`'s.

use serde_json::{Value, json};
use uwllf_montecarlo::{McScene, TraceSettings};
use uwllf_optics::{Pattern, Phase, PhaseFunction, Pinhole};

pub use uwllf_workflow::transport::mc_scene;

/// `p(θ)` on a grid dense in the forward peak: 0, then 1e-7 to 0.1 rad logarithmically
/// (100 nodes a decade), then every 0.0025 rad to π; the table holds the whole mass.
fn phase_table(phase: &Phase) -> Value {
    let mut theta: Vec<f64> = vec![0.0];
    theta.extend((0..600).map(|i| 1e-7 * 1e6f64.powf(f64::from(i) / 600.0)));
    let mut t = 0.1;
    while t < std::f64::consts::PI {
        theta.push(t);
        t += 0.0025;
    }
    theta.push(std::f64::consts::PI);
    let p: Vec<f64> = theta.iter().map(|&t| phase.value_at_angle(t)).collect();
    json!({ "theta_rad": theta, "p_per_sr": p })
}

/// The scene as peers read it (camera frame, SI units, photometric quantities).
pub fn scene_json(
    scene: &McScene,
    names: &[&str],
    pinhole: &Pinhole,
    run: &TraceSettings,
    samples_per_pixel: u64,
    seed: u64,
) -> Value {
    let water = scene.water();
    let table = phase_table(water.phase());
    let phase = match water.phase() {
        Phase::HenyeyGreenstein(hg) => json!({ "kind": "henyey-greenstein", "g": hg.g() }),
        _ => {
            let mut t = table.clone();
            t["kind"] = json!("table");
            t
        }
    };
    let v = |p: uwllf_optics::Vec3| json!([p.x, p.y, p.z]);
    let lamps: Vec<Value> = scene
        .lamps()
        .iter()
        .zip(names.iter().chain(std::iter::repeat(&"")))
        .map(|(l, name)| {
            json!({
                "name": name,
                "position_m": v(l.position_m),
                "direction": v(l.cone.axis.get()),
                "half_angle_rad": l.cone.cos_half_angle.acos(),
                "intensity_cd": l.intensity_cd,
            })
        })
        .collect();
    let board = scene.board().map(|b| {
        let n = b.normal();
        let across = uwllf_optics::Vec3::new(n.z, 0.0, -n.x);
        json!({
            "centre_m": v(b.centre_m),
            "width_m": b.width_m,
            "height_m": b.height_m,
            "across": v(across),
            "up": [0.0, 1.0, 0.0],
            "normal": v(n),
            "reflectance": b.reflectance,
            "pattern": match b.pattern {
                Pattern::Plain => json!("plain"),
                Pattern::Strips { band_m, vertical, black_reflectance } =>
                    json!({ "strips": { "band_m": band_m, "vertical": vertical, "black_reflectance": black_reflectance } }),
            },
        })
    });
    let pool = scene.pool().map(|p| {
        json!({
            "x_min": p.x_min, "x_max": p.x_max, "y_min": p.y_min, "y_max": p.y_max, "z_max": p.z_max,
            "reflectance": p.reflectance,
        })
    });
    let backdrop = scene.backdrop().map(|b| json!({ "z_m": b.range_m(), "reflectance": b.reflectance() }));
    let (th, tv) = pinhole.tan_half_angles();
    json!({
        "frame": "camera at the origin, optical axis +z, x right, y up; metres",
        "image": {
            "width_px": pinhole.width, "height_px": pinhole.height,
            "tan_half_horizontal": th, "tan_half_vertical": tv,
            "pixel_to_direction": "(x, y, 1) with x = (2u/W − 1) tan_half_horizontal, y = (1 − 2v/H) tan_half_vertical; u from the left, v from the top [px]",
        },
        "water": {
            "c_per_m": water.c_per_m(), "b_per_m": water.b_per_m(), "albedo": water.albedo(),
            "phase": phase, "phase_table": table,
        },
        "lamps": lamps,
        "board": board,
        "pool": pool,
        "backdrop": backdrop,
        "run": { "samples_per_pixel": samples_per_pixel, "max_scatter": run.max_scatter, "seed": seed },
    })
}
