//! Fit time of each model and solver on 10³ … 10⁵ synthetic samples
//! (`cargo bench --bench fit`). The 10⁶ row is in
//! `examples/error_vs_time.rs`, which also prints the errors.

use brdfkit::fit::{fit, synth, FitConfig, SolverKind};
use brdfkit::models::ModelKind;
use brdfkit::Material;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let cases = [
        (
            ModelKind::Phong,
            "phong",
            "rho_d=0.1:0.2:0.35,rho_s=0.5,f=80",
        ),
        (
            ModelKind::CookTorrance,
            "cook-torrance",
            "rho_d=0.1:0.2:0.35,rho_s=0.5,m=0.15,f0=0.05",
        ),
    ];
    for (kind, model, params) in cases {
        let truth = Material::from_args(model, params).expect("valid parameters");
        let mut group = c.benchmark_group(format!("fit/{model}"));
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(3));
        for n in [1_000usize, 10_000, 100_000] {
            let samples = synth::synthesize(
                &truth,
                &synth::SynthConfig {
                    samples: n,
                    noise: synth::Noise {
                        multiplicative: 0.01,
                        ..Default::default()
                    },
                    ..Default::default()
                },
            )
            .expect("synthetic table");
            group.throughput(Throughput::Elements(n as u64));
            for solver in SolverKind::ALL {
                let config = FitConfig {
                    solver,
                    ..FitConfig::default()
                };
                group.bench_with_input(BenchmarkId::new(solver.name(), n), &samples, |b, s| {
                    b.iter(|| fit(s, kind, &config).expect("fit"))
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
