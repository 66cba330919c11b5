//! Fit time of every model of `ModelKind::ALL` on a full MERL-format table:
//! an RGB Cook–Torrance material tabulated on the 90 × 90 × 180 grid, turned
//! into a sample set over both halves of the domain (every valid cell twice:
//! (ωi, ωv) and (ωv, ωi)), fitted under `cosine` and `log`; the median of
//! `RUNS` fits per model (the report's own `seconds`: geometry and search,
//! file reading excluded). Prints a Markdown table.
//!
//! ```sh
//! cargo run --release --example merl_fit_times
//! cargo run --release --example merl_fit_times -- gltf,phong log   # some only
//! ```

use brdfkit::fit::{fit, FitConfig, Metric};
use brdfkit::measured::merl::MerlTable;
use brdfkit::models::ModelKind;
use brdfkit::Material;

const RUNS: usize = 3;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let truth = Material::from_args(
        "cook-torrance",
        "rho_d=0.1:0.2:0.3,rho_s=0.6,m=0.15,f0=0.05",
    )?;
    let samples = MerlTable::tabulate(truth.as_brdf())?.to_samples(None)?;
    println!(
        "table: {} pairs × {} channels (both halves), threads: {}\n",
        samples.len(),
        samples.channels().len(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!("| model | metric | median fit time (s) | runs | metric RMSE | passes | search iterations | converged |");
    println!("|---|---|---|---|---|---|---|---|");
    // optional filters: model names and metric names, comma-separated
    let args: Vec<String> = std::env::args().skip(1).collect();
    let wanted = |i: usize, name: &str| args.get(i).is_none_or(|a| a.split(',').any(|w| w == name));
    for kind in ModelKind::ALL.into_iter().filter(|k| wanted(0, k.name())) {
        for metric in [Metric::Cosine, Metric::Log]
            .into_iter()
            .filter(|m| wanted(1, m.name()))
        {
            let config = FitConfig {
                metric,
                ..FitConfig::default()
            };
            let mut times = Vec::new();
            let (mut err, mut passes, mut iters, mut conv) = (0.0, 0, 0, false);
            for _ in 0..RUNS {
                let r = fit(&samples, kind, &config)?;
                times.push(r.seconds);
                (err, passes, iters, conv) = (
                    r.error.metric_rmse,
                    r.evaluations,
                    r.iterations,
                    r.converged,
                );
                if std::env::var_os("NOTES").is_some() {
                    eprintln!("{}: {:?}", kind.name(), r.notes);
                }
            }
            println!(
                "| {} | {} | {:.3} | {RUNS} | {err:.4e} | {passes} | {iters} | {conv} |",
                kind.name(),
                metric.name(),
                median(times)
            );
        }
    }
    Ok(())
}
