//! The default scenario's scene for the examples: the paper's design case in open water, with
//! its plain target board on the axis at a range, or without it.

use uwllf_montecarlo::McScene;
use uwllf_optics::{Board, Pattern, Vec3, paper};

/// The design case's scene with its board facing the camera at `range_m` [m].
pub fn with_board(range_m: f64) -> McScene {
    let case = paper::design_case();
    let board = Board {
        centre_m: Vec3::new(0.0, 0.0, range_m),
        width_m: case.target.width_m(),
        height_m: case.target.height_m(),
        tilt_rad: 0.0,
        reflectance: case.target.reflectance(),
        pattern: Pattern::Plain,
    };
    McScene::new(case.water.clone(), &case.sources, case.camera.exposure_s(), Some(board), None, None)
        .expect("the design case is a valid scene")
}
