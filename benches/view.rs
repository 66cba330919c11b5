//! Time per 256² sphere as `brdfkit view` serves it (render + exposure + PNG
//! encoding, `brdfkit::view::sphere_png`), for the fits of the bundled
//! fixture's models and a MERL-layout table; the explorer's target is
//! < 50 ms per sphere.
//!
//! Run: `cargo bench --bench view`. Criterion prints [low median high] per
//! sphere.

use brdfkit::view::{sphere_png, SphereView};
use brdfkit::Material;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::time::Duration;

fn spheres(c: &mut Criterion) {
    let mut g = c.benchmark_group("view_sphere_256");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let view = SphereView::default();
    for (name, model, params) in [
        ("lambert", "lambert", "rho_d=0.12:0.18:0.45"),
        (
            "phong",
            "phong",
            "rho_d=0.1:0.16:0.43,rho_s=0.27,f=118,lobe=halfway",
        ),
        (
            "cook-torrance",
            "cook-torrance",
            "rho_d=0.12:0.18:0.45,rho_s=0.6,m=0.18,f0=0.04",
        ),
        (
            "cook-torrance-ggx-smith-conductor",
            "cook-torrance",
            "rho_d=0,rho_s=1,m=0.1,d=ggx,g=smith,fresnel=conductor,eta=0.2:0.9:1.1,k=3.9:2.4:2.2",
        ),
    ] {
        let m = Material::from_args(model, params).expect("valid bench material");
        g.bench_function(name, |b| {
            b.iter(|| black_box(sphere_png(&m, &view).expect("renders")))
        });
    }
    g.finish();
}

criterion_group!(benches, spheres);
criterion_main!(benches);
