//! Samples per second of each model on 1M random direction pairs, per call
//! (`eval_dir` in a loop) and batched (`eval_batch`).
//!
//! Run: `cargo bench --bench models`. Criterion reports the throughput
//! (elements = direction pairs) as [low median high].

use brdfkit::brdf::DirectionPairs;
use brdfkit::microfacet::{Distribution, Masking};
use brdfkit::models::{CookTorrance, Lambert, Lobe, Norm, Phong};
use brdfkit::Brdf;
use criterion::{
    black_box, criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput,
};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use std::time::Duration;

const N: usize = 1_000_000;
const LAMBDA: f64 = 550.0;

/// N pairs of directions uniform over the upper hemisphere (seeded).
fn random_pairs(n: usize) -> DirectionPairs {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2024);
    let dir = |rng: &mut rand_chacha::ChaCha8Rng| {
        let z: f64 = rng.random_range(0.0..1.0);
        let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let s = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    };
    let mut p = DirectionPairs::with_capacity(n);
    for _ in 0..n {
        let wi = dir(&mut rng);
        let wv = dir(&mut rng);
        p.push(wi, wv);
    }
    p
}

fn bench_model<B: Brdf>(
    g: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    model: &B,
    pairs: &DirectionPairs,
    out: &mut [f64],
) {
    g.bench_function(format!("{name}/per-call"), |b| {
        b.iter(|| {
            for (k, o) in out.iter_mut().enumerate() {
                *o = model.eval_dir(LAMBDA, pairs.wi(k), pairs.wv(k));
            }
            black_box(&out[..]);
        })
    });
    g.bench_function(format!("{name}/batched"), |b| {
        b.iter(|| {
            model.eval_batch(LAMBDA, pairs.as_ref(), out);
            black_box(&out[..]);
        })
    });
}

fn models(c: &mut Criterion) {
    let pairs = random_pairs(N);
    let mut out = vec![0.0; N];
    let mut g = c.benchmark_group("models");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements(N as u64));

    let lambert = Lambert::new(0.5.into()).unwrap();
    bench_model(&mut g, "lambert", &lambert, &pairs, &mut out);

    let mirror = Phong::new(0.3.into(), 0.5.into(), 50.0, Lobe::Mirror, Norm::Energy).unwrap();
    bench_model(&mut g, "phong-mirror", &mirror, &pairs, &mut out);

    let halfway = Phong::new(0.3.into(), 0.5.into(), 50.0, Lobe::Halfway, Norm::Energy).unwrap();
    bench_model(&mut g, "phong-halfway", &halfway, &pairs, &mut out);

    let ct_default = CookTorrance::builder(0.1.into(), 0.8.into(), 0.2)
        .distribution(Distribution::Beckmann)
        .masking(Masking::Vcavity)
        .schlick(0.04.into())
        .unwrap();
    bench_model(
        &mut g,
        "ct-beckmann-vcavity-schlick",
        &ct_default,
        &pairs,
        &mut out,
    );

    let ct_pbr = CookTorrance::builder(0.0.into(), 1.0.into(), 0.2)
        .distribution(Distribution::Ggx)
        .masking(Masking::Smith)
        .conductor(0.2.into(), 3.0.into())
        .unwrap();
    bench_model(&mut g, "ct-ggx-smith-conductor", &ct_pbr, &pairs, &mut out);

    g.finish();
}

criterion_group!(benches, models);
criterion_main!(benches);
