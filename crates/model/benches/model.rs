//! Speed targets of the model (issue: optics model; results in BENCHMARKS.md):
//! `C` at one range < 20 µs, a whole `detect` < 5 ms, a 1000-point curve < 20 ms, on the
//! embedded default scenario (the paper's design case, Table 2).
//!
//! The multiple-scattering model (docs/multiple-scattering.md; issue: a light-field model that
//! multiple scattering confirms): `C` at one range ≤ 100 µs, `detect` ≤ 20 ms, on the same scene.
//!
//! Run: `cargo bench -p uwllf-model --bench model`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use uwllf_model::{Model, ModelOptions, Scattering, Spread};
use uwllf_optics::{Scene, Vec3};

fn paper_scene() -> Scene {
    uwllf_optics::paper::design_case()
}

fn benches(c: &mut Criterion) {
    let options = ModelOptions { spread: Spread::Hemisphere, ..ModelOptions::default() };
    let model = Model::new(paper_scene(), options).unwrap();

    c.bench_function("contrast at 5.10 m (prepared model)", |b| {
        b.iter(|| black_box(model.evaluate_range(black_box(5.10)).unwrap().contrast))
    });
    c.bench_function("contrast at 5.10 m (model built each time, background included)", |b| {
        b.iter(|| {
            let m = Model::new(paper_scene(), options).unwrap();
            black_box(m.evaluate_range(black_box(5.10)).unwrap().contrast)
        })
    });
    c.bench_function("contrast at an off-axis point (own line of sight and background)", |b| {
        b.iter(|| black_box(model.evaluate_point(black_box(Vec3::new(0.3, 0.1, 4.0))).unwrap().contrast))
    });
    c.bench_function("detect (default scan, 0.2 m to 15 AL in 1 cm steps)", |b| {
        b.iter(|| black_box(model.detect().unwrap().detection_distance_m))
    });
    let ranges: Vec<f64> = (0..1000).map(|i| 0.2 + i as f64 * 0.01).collect();
    c.bench_function("curve of 1000 ranges (0.2 m to 10.19 m)", |b| {
        b.iter(|| black_box(model.curve(black_box(&ranges)).unwrap().len()))
    });
}

fn multiple(c: &mut Criterion) {
    let options = ModelOptions { scattering: Scattering::Multiple, ..ModelOptions::default() };
    let model = Model::new(paper_scene(), options).unwrap();
    c.bench_function("multiple: contrast at 5.10 m (prepared model)", |b| {
        b.iter(|| black_box(model.evaluate_range(black_box(5.10)).unwrap().contrast))
    });
    c.bench_function("multiple: model built (water's tables cached in memory), background included", |b| {
        b.iter(|| black_box(Model::new(paper_scene(), options).unwrap().axis_background()))
    });
    c.bench_function("multiple: detect (default scan, 0.2 m to 15 AL in 1 cm steps)", |b| {
        b.iter(|| black_box(model.detect().unwrap().detection_distance_m))
    });
    let mut slow = c.benchmark_group("multiple: the water's pencil table built from nothing");
    slow.sample_size(10);
    let water = paper_scene().water;
    slow.bench_function("Petzold turbid harbor, albedo 0.833", |b| {
        b.iter(|| {
            black_box(uwllf_model::multiple::PencilField::build(water.albedo(), water.phase()).albedo())
        })
    });
    slow.finish();
}

criterion_group!(model_benches, benches, multiple);
criterion_main!(model_benches);
