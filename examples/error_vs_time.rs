//! Error against run time: for N = 10³ … 10⁶ synthetic samples, every model
//! and solver, the median fit time and the final error, as a table.
//!
//! ```sh
//! cargo run --release --example error_vs_time            # N up to 10⁶
//! cargo run --release --example error_vs_time -- 100000  # N up to 10⁵
//! cargo run --release --example error_vs_time -- 1000000 lambert,phong,cook-torrance
//! ```
//!
//! A second argument picks the models (comma-separated; Lambert, the
//! baseline of the "× Lambert" column, is always fitted).
//!
//! The data are RGB Cook–Torrance samples (uniform in solid angle, 1 %
//! multiplicative noise, seed 1), so Lambert and Phong show what a wrong model
//! costs and Cook–Torrance what the right one does. Each fit runs 5 times; the
//! table gives the median wall time, the fit's RMSE (1/sr) and its relative
//! RMSE, and the ratio of each time to the Lambert fit's median on the same
//! table (a baseline measured in the same process).

use brdfkit::fit::{fit, synth, FitConfig, SolverKind};
use brdfkit::models::ModelKind;
use brdfkit::Material;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let n_max: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let picked: Option<Vec<ModelKind>> = std::env::args().nth(2).map(|list| {
        list.split(',')
            .map(|m| ModelKind::parse(m).expect("a model name"))
            .collect()
    });
    let wanted =
        |m: ModelKind| m == ModelKind::Lambert || picked.as_ref().is_none_or(|p| p.contains(&m));
    let truth = Material::from_args(
        "cook-torrance",
        "rho_d=0.1:0.2:0.35,rho_s=0.5,m=0.15,f0=0.05",
    )
    .expect("valid parameters");
    println!("| N | model | solver | median time (s) | × Lambert | RMSE (1/sr) | relative RMSE | iterations | evaluations |");
    println!("|---:|---|---|---:|---:|---:|---:|---:|---:|");
    let mut n = 1000;
    while n <= n_max {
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
        let mut baseline = None;
        for model in ModelKind::ALL.into_iter().filter(|&m| wanted(m)) {
            let solvers: &[SolverKind] = if model == ModelKind::Lambert {
                &[SolverKind::Brent]
            } else {
                &SolverKind::ALL
            };
            for &solver in solvers {
                let config = FitConfig {
                    solver,
                    ..FitConfig::default()
                };
                let mut times = Vec::new();
                let mut last = None;
                for _ in 0..5 {
                    let t = Instant::now();
                    let r = fit(&samples, model, &config).expect("fit");
                    times.push(t.elapsed().as_secs_f64());
                    last = Some(r);
                }
                let r = last.expect("five runs");
                let t = median(times);
                let base = *baseline.get_or_insert(t);
                println!(
                    "| {n} | {model} | {} | {t:.4} | {:.1} | {:.3e} | {:.3e} | {} | {} |",
                    r.solver,
                    t / base,
                    r.error.rmse,
                    r.error.relative_rmse,
                    r.iterations,
                    r.evaluations
                );
            }
        }
        n *= 10;
    }
}
