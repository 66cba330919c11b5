//! Fitting reflection models to sample tables.
//!
//! The coefficients ρd and ρs enter every model linearly: for fixed shape
//! parameters (Phong f; Cook–Torrance m, F0) the best bounded ρd, ρs per
//! channel are a tiny linear least-squares problem ([`linear`]), so the
//! solvers search only the shape — one value shared by all channels — after
//! a coarse log-spaced scan that finds sharp lobes (variable projection,
//! Golub & Pereyra 1973).
//!
//! ```
//! use brdfkit::fit::{fit, synth, FitConfig};
//! use brdfkit::models::ModelKind;
//! use brdfkit::Material;
//!
//! let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=50").unwrap();
//! let samples = synth::synthesize(&truth, &synth::SynthConfig { samples: 5000, ..Default::default() }).unwrap();
//! let report = fit(&samples, ModelKind::Phong, &FitConfig::default()).unwrap();
//! assert!(report.converged);
//! let brdfkit::fit::ParamValue::Number(f) = report.params["f"] else { panic!() };
//! assert!((f - 50.0).abs() < 1e-4);
//! ```

mod assemble;
pub mod linear;
pub mod metric;
mod objective;
pub(crate) mod polish;
pub(crate) mod problem;
pub mod report;
mod search;
pub mod solve;
pub mod synth;
mod trace;

pub use metric::Metric;
pub use report::{ChannelsJson, FitErrors, FitReport, ParamValue};
pub use solve::{errors, fit, fit_model, validate, FitConfig, SolverKind};

use crate::models::ModelKind;
use crate::{Result, SampleSet};

/// Fits every model in `models` with every solver in `solvers` (a fit
/// without a shape search once) and returns the reports sorted by the
/// metric's RMSE, best first. Fixed parameters apply to the models that
/// have them (`f=50` fixes Phong's exponent and is ignored for the others);
/// a name no model in `models` has is an error.
pub fn compare(
    samples: &SampleSet,
    models: &[ModelKind],
    solvers: &[SolverKind],
    config: &FitConfig,
) -> Result<Vec<FitReport>> {
    for name in config.fixed.names() {
        if !models
            .iter()
            .any(|m| m.parameter_names().any(|n| n == name))
        {
            return Err(crate::Error::param(
                name,
                format!(
                    "not a parameter of any compared model ({})",
                    models
                        .iter()
                        .map(|m| m.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    let mut out = Vec::new();
    for &m in models {
        let cfg = FitConfig {
            fixed: config.fixed.restricted(m.params()),
            ..config.clone()
        };
        for (i, &s) in solvers.iter().enumerate() {
            let r = fit(
                samples,
                m,
                &FitConfig {
                    solver: s,
                    ..cfg.clone()
                },
            )?;
            let searched = r.solver != SolverKind::Linear;
            out.push(r);
            if !searched || i + 1 == solvers.len() {
                break;
            }
        }
    }
    out.sort_by(|a, b| a.error.metric_rmse.total_cmp(&b.error.metric_rmse));
    Ok(out)
}
