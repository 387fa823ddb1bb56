//! The paper's design case reproduced by the model (Table 2, Eq. 3–9; docs/model.md §4–7).
//!
//! X-Val: every number marked so comes from `tools/reference_model.py`, an independent
//! plain-Python implementation of docs/model.md §1–7 that interpolates Petzold's table itself and
//! integrates Eq. 6 by a 2e6-point composite Simpson rule with no splitting.

mod common;

use common::*;
use uwllf_model::{Limit, Spread};
use uwllf_optics::Level;

#[test]
fn received_illuminance_at_the_design_range() {
    let e = paper_model().evaluate_range(5.10).unwrap();
    // X-Val: E_Rd = 1.043435843e-3 lx, E_Rs = 1.979041983e-1 lx, E_Rsum = 1.989476342e-1 lx.
    assert_rel(e.received.direct_lx.total(), 1.043_435_843e-3, 1e-8, "E_Rd");
    assert_rel(e.received.scattered_lx.total(), 1.979_041_983e-1, 1e-8, "E_Rs");
    assert_rel(e.e_rsum_lx(), 1.989_476_342e-1, 1e-8, "E_Rsum");
    // The paper's energy threshold (0.005 lx) is met 40-fold at its own design point.
    assert!(e.energy_ok);
}

#[test]
fn contrast_at_the_design_range() {
    let e = paper_model().evaluate_range(5.10).unwrap();
    // X-Val: L_T = 0.5516485228, L(0, r0) = 3.952058655, L(0, r2) = 3.952078341 cd/m²,
    // C = 0.139579429. Simpson across the cone's jumps is good to about 1e-7 here.
    assert_rel(e.target_luminance.total(), 0.551_648_522_8, 1e-8, "L_T");
    assert_rel(e.path_luminance.total(), 3.952_058_655, 1e-6, "L(0, r0)");
    assert_rel(e.background_luminance.total(), 3.952_078_341, 1e-6, "L(0, r2)");
    assert_rel(e.contrast.unwrap(), 0.139_579_429, 1e-6, "C");
    // Paper Fig. 4(b): φ_A = 0.14 rad passes the contrast threshold 0.1 at 7 AL.
    assert!(e.contrast_ok && e.detectable);
    // 5.10 m is 7 optical lengths of c but 7.293 AL of c_ref = 1.43 /m: the PPLF by docs/model.md §2.
    assert!((e.range_al - 7.293).abs() < 1e-12);
    assert_eq!(e.layer, Level::Pplf);
}

#[test]
fn contrast_nearer_the_camera() {
    let m = paper_model();
    // X-Val: r = 1 m: E_Rsum = 97.56909422 lx, L(0, r) = 3.608859865, C = 68.368979974;
    //        r = 3 m: E_Rsum = 4.231589601 lx, L(0, r) = 3.949622376, C = 2.968320314.
    let cases = [
        (1.0, 97.569_094_22, 3.608_859_865, 68.368_979_974),
        (3.0, 4.231_589_601, 3.949_622_376, 2.968_320_314),
    ];
    for (r, e_rsum, path, c) in cases {
        let e = m.evaluate_range(r).unwrap();
        assert_rel(e.e_rsum_lx(), e_rsum, 1e-8, "E_Rsum");
        assert_rel(e.path_luminance.total(), path, 1e-6, "L(0, r)");
        assert_rel(e.contrast.unwrap(), c, 1e-6, "C");
    }
}

#[test]
fn detection_is_limited_by_contrast_at_7_to_8_al() {
    // docs/model.md §4: with hemisphere spread the model reproduces the paper's design-level finding,
    // contrast (not energy) limiting DD at about 7–8 AL; the experiment found 7.9 AL (Fig. 6b).
    let d = paper_model().detect().unwrap();
    let dd = d.detection_distance_al.unwrap();
    assert!((7.0..8.0).contains(&dd), "DD = {dd} AL");
    assert_eq!(d.limited_by, Limit::Contrast);
    // The energy threshold alone would carry much farther.
    assert!(d.energy_limit_m.unwrap() > d.detection_distance_m.unwrap() + 1.0);
    // Paper Section III: full depth of field.
    assert!(d.full_dof, "{:?}", d.dof_intervals_m);
}

#[test]
fn detection_distance_falls_with_divergence() {
    // Paper Fig. 6(b): DD trends down as the divergence grows over the experiment's stops
    // (3.8° … 29.9°), by more than 1 AL between the largest and the smallest DD.
    let dd = |deg: f64| {
        let m = model(scene_with(water(ALBEDO), vec![source(deg.to_radians(), 2.24e5)]), Spread::Hemisphere);
        m.detect().unwrap().detection_distance_m.unwrap()
    };
    let stops = [3.8, 7.6, 11.4, 15.2, 18.9, 22.6, 26.3, 29.9];
    let dds: Vec<f64> = stops.iter().map(|&d| dd(d)).collect();
    let narrow = dds[..2].iter().copied().fold(f64::INFINITY, f64::min);
    let wide = dds[2..].iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(narrow > wide, "the two narrowest stops out-detect every wider one: {dds:?}");
    let (max, min) = dds.iter().fold((f64::MIN, f64::MAX), |(a, b), &d| (a.max(d), b.min(d)));
    assert!((max - min) * 1.43 > 1.0, "gap {} AL", (max - min) * 1.43);
    // The model's trend is not monotonic: beyond about 0.2 rad the spread factor F(φ) lights
    // the target and the water alike and DD creeps up again by a few centimetres. Recorded,
    // not hidden: DD(11.4°) < DD(29.9°) < DD(7.6°).
    assert!(dds[2] < dds[7] && dds[7] < dds[1]);
}

#[test]
fn detection_distance_rises_with_intensity() {
    // Paper Fig. 6(b): 1 % intensity detects less far than 100 % (6.8 vs 7.9 AL).
    let dd = |fraction: f64| {
        let m = model(scene_with(water(ALBEDO), vec![source(0.14, 2.24e5 * fraction)]), Spread::Hemisphere);
        m.detect().unwrap()
    };
    let full = dd(1.0);
    let dim = dd(0.01);
    assert!(dim.detection_distance_m.unwrap() < full.detection_distance_m.unwrap());
    // At 1 % the energy threshold is what stops it.
    assert_eq!(dim.limited_by, Limit::Energy);
}

#[test]
fn cone_spread_gives_negative_contrast_near_the_camera() {
    // docs/model.md §4, §6: with spread = "cone" the target outside the beam is dark against the lit
    // water behind it — the paper's negative contrast within ≈ 0.8 AL (Fig. 5d, 0.4 m).
    let m = model(paper_scene(), Spread::Cone);
    let e = m.evaluate_range(0.4).unwrap();
    assert!(e.contrast.unwrap() < 0.0);
    let d = m.detect().unwrap();
    assert!(d.negative_contrast_until_m.is_some());
}

#[test]
fn absurd_ranges_are_refused_and_far_ones_stay_finite() {
    // 1e200 m is an input error with a message, not a hang or a NaN.
    let err = paper_model().evaluate_range(1e200).unwrap_err().to_string();
    assert!(err.contains("range_m") && err.contains("m"), "{err}");
    // 10 km, the limit: no light, contrast 0 (L_T = 0 and L(0, r0) = L(0, r2)), all finite.
    let e = paper_model().evaluate_range(1e4).unwrap();
    assert_eq!(e.e_rsum_lx(), 0.0);
    assert!(e.contrast.unwrap().abs() < 1e-12);
    let far = paper_model().evaluate_range(200.0).unwrap();
    assert!(far.path_luminance.total().is_finite() && far.contrast.unwrap().is_finite());
}
