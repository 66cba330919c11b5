//! Fit time of the field's model set on full MERL tables: each model's own
//! RGB material tabulated into a MERL `.binary` table (1.85M pairs with both
//! halves), read back and fitted with the same model (default settings; the
//! median of `RUNS` runs, 1 by default; `BRDFKIT_RUNS=3` for more).
//!
//! ```sh
//! cargo run --release --example field_merl_timing
//! ```

use brdfkit::fit::{fit, FitConfig};
use brdfkit::measured::merl::MerlTable;
use brdfkit::models::ModelKind;
use brdfkit::Material;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs: usize = std::env::var("BRDFKIT_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let cases = [
        (ModelKind::BlinnPhong, "rho_d=0.1:0.2:0.3,rho_s=0.2,n=300"),
        (ModelKind::Ward, "rho_d=0.1:0.2:0.3,rho_s=0.6,alpha=0.08"),
        (
            ModelKind::WardDuer,
            "rho_d=0.1:0.2:0.3,rho_s=0.6,alpha=0.08",
        ),
        (
            ModelKind::AshikhminShirley,
            "rho_d=0.1:0.2:0.3,rho_s=0.6,n=300,f0=0.1",
        ),
        (
            ModelKind::Lafortune,
            "rho_d=0.1:0.2:0.3,rho_s=0.6,cxy=-1,cz=0.95,n=300",
        ),
        (
            ModelKind::LowAbc,
            "rho_d=0.1:0.2:0.3,rho_s=0.6,b=3000,c=1.2,f0=0.1",
        ),
        (ModelKind::OrenNayar, "rho_d=0.2:0.4:0.6,sigma=0.5"),
    ];
    let dir = std::env::temp_dir().join(format!("brdfkit-field-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    for (model, params) in cases {
        let truth = Material::from_args(model.name(), params)?;
        let path = dir.join(format!("{model}.binary"));
        MerlTable::tabulate(truth.as_brdf())?.write(&path, true)?;
        let samples = MerlTable::read(&path)?.to_samples(None)?;
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..runs {
            let r = fit(&samples, model, &FitConfig::default())?;
            times.push(r.seconds);
            last = Some(r);
        }
        let r = last.ok_or("no run")?;
        println!(
            "{model}: {} pairs, fit {:.3} s, RMSE {:.3e}, params {}",
            samples.len(),
            median(times),
            r.error.rmse,
            serde_json::to_string(&r.params)?
        );
    }
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
