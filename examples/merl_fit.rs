//! A full MERL table end to end: tabulate a known RGB Cook–Torrance material
//! into a `.binary` file, read it back, turn it into a sample table and fit
//! Phong and Cook–Torrance to all valid cells, timing each step (medians of
//! 3 runs).
//!
//! ```sh
//! cargo run --release --example merl_fit
//! ```

use brdfkit::fit::{fit, FitConfig};
use brdfkit::measured::merl::MerlTable;
use brdfkit::models::ModelKind;
use brdfkit::Material;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let truth = Material::from_args(
        "cook-torrance",
        "rho_d=0.1:0.2:0.3,rho_s=0.6,m=0.15,f0=0.05",
    )?;
    let dir = std::env::temp_dir().join(format!("brdfkit-merl-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("ct.binary");
    MerlTable::tabulate(truth.as_brdf())?.write(&path, true)?;
    let (mut t_read, mut t_samples) = (Vec::new(), Vec::new());
    let mut samples = None;
    for _ in 0..3 {
        let t = Instant::now();
        let table = MerlTable::read(&path)?;
        t_read.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        samples = Some(table.to_samples(None)?);
        t_samples.push(t.elapsed().as_secs_f64());
    }
    let samples = samples.ok_or("no run")?;
    println!("MERL file: {} valid cells", samples.len());
    println!(
        "read: {:.3} s, to samples: {:.3} s",
        median(t_read),
        median(t_samples)
    );
    for model in [ModelKind::Phong, ModelKind::CookTorrance] {
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..3 {
            let r = fit(&samples, model, &FitConfig::default())?;
            times.push(r.seconds);
            last = Some(r);
        }
        let r = last.ok_or("no run")?;
        println!(
            "{model}: fit {:.3} s, RMSE {:.3e}, params {}",
            median(times),
            r.error.rmse,
            serde_json::to_string(&r.params)?
        );
    }
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
