//! Invariants the physics gives, as property tests:
//! - `E_Rsum`, `L_T` and the path luminance are linear in the intensity `I`; `C` does not
//!   depend on it (docs/model.md §8 step 2);
//! - in water that does not scatter, the target term is Beer–Lambert and there is no path
//!   luminance;
//! - the split integral of Eq. 6 agrees with a brute-force midpoint rule to 1e-6 (docs/model.md §6);
//! - a curve, a point on the axis and a single range give the same numbers.

mod common;

use common::*;
use proptest::prelude::*;
use uwllf_model::path::LineOfSight;
use uwllf_model::{Beam, Spread};
use uwllf_optics::{Aim, FournierForand, HenyeyGreenstein, Level, LightSource, Phase, UnitVec3, Vec3, Water};

fn spread() -> impl Strategy<Value = Spread> {
    prop_oneof![Just(Spread::Hemisphere), Just(Spread::Cone)]
}

/// A source somewhere beside the camera, aimed at a point ahead on the axis.
fn any_source() -> impl Strategy<Value = LightSource> {
    (0.3f64..2.0, -1.0f64..1.0, -0.5f64..0.5, 1.0f64..8.0, 0.05f64..1.2, 1e3f64..1e6).prop_map(
        |(x, y, z, aim_z, phi, i)| {
            LightSource::new(
                "s",
                Level::Rdlf,
                Vec3::new(x, y, z),
                Aim::Point(Vec3::new(0.0, 0.0, aim_z)),
                phi,
                i,
            )
            .unwrap()
        },
    )
}

fn any_phase() -> impl Strategy<Value = Phase> {
    prop_oneof![
        (-0.5f64..0.95).prop_map(|g| Phase::HenyeyGreenstein(HenyeyGreenstein::new(g).unwrap())),
        (1.05f64..1.2, 3.2f64..4.5)
            .prop_map(|(n, mu)| Phase::FournierForand(FournierForand::new(n, mu).unwrap())),
        Just(Phase::default()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn linear_in_intensity_and_contrast_independent_of_it(
        src in any_source(), scale in 0.01f64..100.0, r in 0.3f64..8.0, s in spread()
    ) {
        let scaled = src.with_unit_intensity_cd(src.unit_intensity_cd() * scale).unwrap();
        let a = model(scene_with(water(ALBEDO), vec![src]), s);
        let b = model(scene_with(water(ALBEDO), vec![scaled]), s);
        let (ea, eb) = (a.evaluate_range(r).unwrap(), b.evaluate_range(r).unwrap());
        let lin = |x: f64, y: f64| (x == 0.0 && y == 0.0) || (y / (x * scale) - 1.0).abs() < 1e-9;
        prop_assert!(lin(ea.e_rsum_lx(), eb.e_rsum_lx()));
        prop_assert!(lin(ea.target_luminance.total(), eb.target_luminance.total()));
        prop_assert!(lin(ea.background_luminance.total(), eb.background_luminance.total()));
        match (ea.contrast, eb.contrast) {
            (Some(ca), Some(cb)) => prop_assert!((ca - cb).abs() <= 1e-9 * ca.abs().max(1.0), "{ca} vs {cb}"),
            (None, None) => {}
            other => prop_assert!(false, "contrast defined in one only: {other:?}"),
        }
    }

    #[test]
    fn beer_lambert_without_scattering(src in any_source(), r in 0.3f64..8.0, s in spread()) {
        let m = model(scene_with(water(0.0), vec![src.clone()]), s);
        let e = m.evaluate_range(r).unwrap();
        let target = Vec3::new(0.0, 0.0, r);
        let l = (target - src.position_m()).length();
        let in_beam = src.cone().contains(target);
        // E_Rd = I exp(−c l) / l² · exp(−c r) · ρ τ (D/f)² / 4 inside the beam, 0 outside.
        let expect = if in_beam {
            src.intensity_cd() * (-C * l).exp() / (l * l) * (-C * r).exp() * 0.6 * 0.9 / 1.96 / 4.0
        } else {
            0.0
        };
        prop_assert!((e.received.direct_lx.total() - expect).abs() <= 1e-12 * expect.max(1e-300));
        prop_assert_eq!(e.received.scattered_lx.total(), 0.0);
        prop_assert_eq!(e.path_luminance.total(), 0.0);
        prop_assert_eq!(e.background_luminance.total(), 0.0);
        prop_assert!(e.contrast.is_none());
    }

    #[test]
    fn curve_point_and_range_agree(src in any_source(), s in spread()) {
        let m = model(scene_with(water(ALBEDO), vec![src]), s);
        let ranges: Vec<f64> = (0..12).map(|i| 0.25 + 0.6 * i as f64).collect();
        let curve = m.curve(&ranges).unwrap();
        for (r, c) in ranges.iter().zip(&curve) {
            let single = m.evaluate_range(*r).unwrap();
            let point = m.evaluate_point(Vec3::new(0.0, 0.0, *r)).unwrap();
            for other in [&single, &point] {
                let (a, b) = (c.path_luminance.total(), other.path_luminance.total());
                // Each integral is good to well within docs/model.md §6's 1e-6; summed pieces and one
                // adaptive integral then agree to 1e-7.
                prop_assert!((a - b).abs() <= 1e-7 * b.max(1e-300), "{r} m: {a} vs {b}");
                prop_assert!((c.e_rsum_lx() - other.e_rsum_lx()).abs() <= 1e-12 * c.e_rsum_lx().max(1e-300));
            }
        }
    }

    #[test]
    fn contrast_is_eq7(src in any_source(), r in 0.3f64..8.0) {
        let m = model(scene_with(water(ALBEDO), vec![src]), Spread::Hemisphere);
        let e = m.evaluate_range(r).unwrap();
        if let Some(c) = e.contrast {
            let lt = e.target_luminance.total();
            let lb = e.background_luminance.total();
            let behind = lb - e.path_luminance.total();
            // C = (L_T − L(r0, r2)) / L(0, r2), the second form of Eq. 7.
            prop_assert!((c - (lt - behind) / lb).abs() <= 1e-12 * c.abs().max(1.0));
        }
    }
}

proptest! {
    // Each case evaluates the integrand some 4e6 times: few cases.
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn split_integral_matches_brute_force(
        src in any_source(), phase in any_phase(), dir_x in -0.3f64..0.3, dir_y in -0.3f64..0.3, b in 1.0f64..10.0
    ) {
        let water = Water::with_default_k(C, ALBEDO, phase).unwrap();
        let beams = vec![Beam::new(&src, &water, 0.04, Spread::Hemisphere)];
        let dir = UnitVec3::new("los", Vec3::new(dir_x, dir_y, 1.0)).unwrap();
        let los = LineOfSight::new(&beams, &water, dir, None, 1e-10);
        let fast = los.luminance(0.0, b).total();
        let slow = brute_force(|s| los.integrand(s).total(), 0.0, b, 2_000_000);
        prop_assert!((fast - slow).abs() <= 1e-6 * slow, "{fast} vs {slow}: rel {}", (fast / slow - 1.0).abs());
    }
}
