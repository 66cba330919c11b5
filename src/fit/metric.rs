//! Error metrics (DESIGN §7), selectable by name and reported by name.
//!
//! Each metric is an integral over all pairs (ωi, ωv) of both hemispheres
//! (θi, θv ≤ `--max-theta` where given), estimated by the table's weights
//! w_k (each row's measure: a MERL cell's exact solid-angle measure, 1 for
//! a table without weights):
//!
//! E = ∫∫ ρ(R, R_meas)² dωi dωv / ∫∫ dωi dωv ≈ Σ w_k ρ_k² / Σ w_k,
//!
//! and a fit reports the metric RMSE √E. The residual ρ of each metric:
//!
//! | name | ρ(R, y) | reference |
//! |---|---|---|
//! | `l2` | R − y | plain least squares on R |
//! | `cosine` | (R − y) cos θi | Ngan et al. 2005's cosine-weighted L2 (they cut θi, θv at 80°: `--max-theta 80`) |
//! | `log` | ln(1 + R cos θi) − ln(1 + y cos θi) | Löw et al. 2012's E2: compresses the specular peak so diffuse part and tails count |
//! | `relative` | (R − y)/max(y, ε) | relative error, ε = 10⁻⁶·max y |
//!
//! Over a table that holds both orientations of every pair (a MERL-derived
//! set), a reciprocal model's `cosine` term of a pair is
//! (R − y)²(cos²θi + cos²θv). Löw et al.'s E1 weights the squared
//! difference by cos θi as `cosine` does and differs from it only in the
//! measure (the data's own sample density instead of the solid angle); with
//! per-row measures as weights it is `cosine`, so brdfkit has no separate
//! `low-e1`.
//!
//! All but `log` are linear in R, so the variable projection of the fitter
//! is exact for them; for `log` the inner linear solve uses the first-order
//! weights cos θi/(1 + y cos θi) and the final polish minimises the true log
//! residual.

use serde::{Deserialize, Serialize};

/// An error metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// Least squares on R.
    #[default]
    L2,
    /// Ngan et al. 2005's cosine-weighted L2: least squares on R·cos θi.
    Cosine,
    /// Löw et al. 2012's E2: least squares on ln(1 + R·cos θi).
    Log,
    /// Least squares on (R − y)/y.
    Relative,
}

impl Metric {
    /// Every metric.
    pub const ALL: [Metric; 4] = [Metric::L2, Metric::Cosine, Metric::Log, Metric::Relative];

    /// The metric's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Metric::L2 => "l2",
            Metric::Cosine => "cosine",
            Metric::Log => "log",
            Metric::Relative => "relative",
        }
    }

    /// The metric called `s`.
    pub fn parse(s: &str) -> crate::Result<Self> {
        Metric::ALL
            .into_iter()
            .find(|m| m.name() == s.trim())
            .ok_or_else(|| {
                crate::Error::param(
                    "metric",
                    format!("`{s}` is not one of l2|cosine|log|relative"),
                )
            })
    }

    /// True when the residual is linear in R (the projection is exact).
    #[must_use]
    pub fn is_linear(self) -> bool {
        !matches!(self, Metric::Log)
    }

    /// True when the residual uses cos θi (cosine, log).
    #[must_use]
    pub fn uses_cos_i(self) -> bool {
        matches!(self, Metric::Cosine | Metric::Log)
    }

    /// The transform's floor for the relative metric from the data's maximum.
    #[must_use]
    pub fn relative_floor(y_max: f64) -> f64 {
        (1e-6 * y_max).max(1e-300)
    }

    /// The least-squares weight of the linearised residual for one value:
    /// w·(d transform/dR)² at the data value y (exact for the linear metrics).
    #[inline]
    #[must_use]
    pub fn weight(self, w: f64, cos_i: f64, y: f64, floor: f64) -> f64 {
        match self {
            Metric::L2 => w,
            Metric::Cosine => w * cos_i * cos_i,
            Metric::Log => {
                let d = cos_i / (1.0 + y * cos_i);
                w * d * d
            }
            Metric::Relative => {
                let d = 1.0 / y.max(floor);
                w * d * d
            }
        }
    }

    /// The metric's residual (without √w) for a model value `r` and data `y`.
    #[inline]
    #[must_use]
    pub fn residual(self, r: f64, y: f64, cos_i: f64, floor: f64) -> f64 {
        match self {
            Metric::L2 => r - y,
            Metric::Cosine => (r - y) * cos_i,
            Metric::Log => (r * cos_i).ln_1p() - (y * cos_i).ln_1p(),
            Metric::Relative => (r - y) / y.max(floor),
        }
    }

    /// d residual / dR at model value `r`.
    #[inline]
    #[must_use]
    pub fn residual_derivative(self, r: f64, y: f64, cos_i: f64, floor: f64) -> f64 {
        match self {
            Metric::L2 => 1.0,
            Metric::Cosine => cos_i,
            Metric::Log => cos_i / (1.0 + r * cos_i),
            Metric::Relative => 1.0 / y.max(floor),
        }
    }
}

impl std::str::FromStr for Metric {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        Metric::parse(s)
    }
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
