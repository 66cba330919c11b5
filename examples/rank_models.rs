//! Ranks every model of `ModelKind::ALL` on each Cornell ASTM table of
//! `../shared/data/cornell` under the `cosine` and `log` metrics, and prints
//! a Markdown table (the README's ranking; skips with a notice when the data
//! are absent).
//!
//! ```sh
//! cargo run --release --example rank_models
//! ```

use brdfkit::fit::{compare, FitConfig, Metric, SolverKind};
use brdfkit::measured::{load_samples, LoadOptions};
use brdfkit::models::ModelKind;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/cornell");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        println!("skipped: {} is absent", dir.display());
        return Ok(());
    };
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "astm"))
        .collect();
    files.sort();
    let n = ModelKind::ALL.len();
    print!("| table | metric |");
    for k in 1..=n {
        print!(" {k}. model (metric RMSE, s) |");
    }
    println!("\n|---|---|{}", "---|".repeat(n));
    for f in files {
        let samples = load_samples(&f, &LoadOptions::default())?;
        let name = f.file_name().map(|s| s.to_string_lossy().into_owned());
        for metric in [Metric::Cosine, Metric::Log] {
            let config = FitConfig {
                metric,
                ..FitConfig::default()
            };
            let ranked = compare(&samples, &ModelKind::ALL, &[SolverKind::Brent], &config)?;
            print!("| {} | {} |", name.as_deref().unwrap_or("?"), metric.name());
            for r in ranked {
                print!(
                    " {} ({:.4e}, {:.2}) |",
                    r.model.name(),
                    r.error.metric_rmse,
                    r.seconds
                );
            }
            println!();
        }
    }
    Ok(())
}
