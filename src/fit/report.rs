//! [`FitReport`]: what a fit found, how well it fits and what it cost.

use crate::models::{Material, ModelKind};
use crate::spectrum::Channels;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub use crate::bases::ParamValue;

/// The channel layout in a report: `null` (mono), `["r","g","b"]`, or
/// `{"lambda_nm": [...]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ChannelsJson {
    /// RGB (or other named channels).
    Names(Vec<String>),
    /// Spectral bands.
    Spectral {
        /// Band wavelengths in nm.
        lambda_nm: Vec<f64>,
    },
}

/// Error measures of a fit (DESIGN §7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct FitErrors {
    /// RMSE in the fit's metric.
    pub metric_rmse: f64,
    /// Plain (weighted) RMSE of R in 1/sr.
    pub rmse: f64,
    /// RMSE divided by the RMS of the data.
    pub relative_rmse: f64,
    /// Largest absolute error of R.
    pub max_abs: f64,
}

impl FitErrors {
    /// The measures from the sums over samples and channels (Σ w m², Σ w e²,
    /// Σ w y², Σ w, max |e|), m the metric's residual and e = R − y; the
    /// relative RMSE is 0 when the data and the error are both 0.
    pub(crate) fn from_sums([sm, s2, sy, ws, mx]: [f64; 5]) -> Self {
        let ws = ws.max(f64::MIN_POSITIVE);
        let rmse = (s2 / ws).sqrt();
        let rms_y = (sy / ws).sqrt();
        FitErrors {
            metric_rmse: (sm / ws).sqrt(),
            rmse,
            relative_rmse: if rms_y > 0.0 { rmse / rms_y } else { 0.0 },
            max_abs: mx,
        }
    }

    /// Combines two partial sums of [`FitErrors::from_sums`].
    pub(crate) fn add_sums(a: [f64; 5], b: [f64; 5]) -> [f64; 5] {
        [
            a[0] + b[0],
            a[1] + b[1],
            a[2] + b[2],
            a[3] + b[3],
            a[4].max(b[4]),
        ]
    }
}

/// How a fit's standard errors were estimated: the sandwich covariance of
/// the polish with the meat of a noise model fitted to the residuals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty {
    /// `sandwich-noise-model`.
    pub method: String,
    /// `additive` (Var y = σ²) or `multiplicative` (Var y = σ²R²).
    pub noise: String,
    /// σ of that model (1/sr for additive, relative for multiplicative).
    pub sigma: f64,
}

/// The result of one fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// Model family name (`lambert`, `phong`, `cook-torrance`).
    pub model: ModelKind,
    /// Fitted (and fixed) parameters and options, by name.
    pub params: BTreeMap<String, ParamValue>,
    /// Channel layout of the coefficients.
    pub channels: Option<ChannelsJson>,
    /// The metric (serialised by name).
    pub metric: super::Metric,
    /// The outer solver (serialised by name; `linear` for a fit without a
    /// shape search).
    pub solver: super::SolverKind,
    /// Error measures.
    pub error: FitErrors,
    /// Whether the outer solver met its tolerance and the polish reached
    /// its fixed point (not its iteration limit).
    pub converged: bool,
    /// Outer-solver iterations (scan included).
    pub iterations: u64,
    /// Passes over the whole table (each evaluates the model once per
    /// sample). For a table over 2·10⁵ rows the search runs on a subsample,
    /// and its passes are not counted here.
    pub evaluations: u64,
    /// Wall time of the fit in seconds (geometry precomputation included,
    /// file reading excluded).
    pub seconds: f64,
    /// (elapsed seconds, metric RMSE) after each iteration.
    pub trace: Vec<[f64; 2]>,
    /// Standard errors of the free parameters that are inside their bounds,
    /// from the sandwich covariance of the polish at the solution: the
    /// scale against which a recovered parameter is judged.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub std_errors: BTreeMap<String, ParamValue>,
    /// For spectral tables, the colours of the fitted ρd(λ) and ρs(λ) as
    /// reflectances under D65 (XYZ, xy, sRGB, hex, HSV).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub colours: BTreeMap<String, crate::colour::ColourSummary>,
    /// Remarks: undetermined parameters, bounds hit, skipped samples.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Parameters the data do not determine (e.g. `f` when ρs = 0); they
    /// have no standard error.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub undetermined: Vec<String>,
    /// How the standard errors were estimated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<Uncertainty>,
    /// The fitted material's directional albedo per channel at θi = 0°,
    /// 30°, 60°, 80° ([`crate::albedo::REPORT_ANGLES_DEG`]) with error
    /// bounds, and a note where it exceeds 1 (absent in reports written
    /// before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub albedo: Option<crate::albedo::AlbedoTable>,
    /// Number of samples (direction pairs) fitted.
    pub samples: usize,
    /// The fitted model, ready to evaluate.
    pub material: Material,
}

/// The channel layout of a table as a report writes it.
#[must_use]
pub fn channels_json(ch: &Channels) -> Option<ChannelsJson> {
    match ch {
        Channels::Mono => None,
        Channels::Rgb => Some(ChannelsJson::Names(ch.names())),
        Channels::Spectral(l) => Some(ChannelsJson::Spectral {
            lambda_nm: l.clone(),
        }),
    }
}

/// For a spectral table, the colours of a material's spectral coefficients
/// (`rho_d`, `rho_s`, …) as reflectances under D65; empty otherwise.
#[must_use]
pub fn colours(
    material: &Material,
    ch: &Channels,
) -> BTreeMap<String, crate::colour::ColourSummary> {
    use crate::bases::ModelValue;
    use crate::colour::{spectrum_summary, Illuminant};
    let mut out = BTreeMap::new();
    if !matches!(ch, Channels::Spectral(_)) {
        return out;
    }
    for (name, v) in material.param_values() {
        if let ModelValue::Spectrum(s @ crate::Spectrum::Sampled { .. }) = &v {
            if name.starts_with("rho_") {
                out.insert(name, spectrum_summary(s, Illuminant::D65));
            }
        }
    }
    out
}
