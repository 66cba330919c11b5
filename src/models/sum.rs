//! [`Sum`]: materials added together — a model with several specular lobes
//! (ρd/π + ρs₁·lobe(θ₁) + ρs₂·lobe(θ₂), the two-lobe Cook–Torrance of Ngan
//! et al. 2005) is the sum of one material with the diffuse term and others
//! with ρd = 0.
//!
//! JSON: `{"model": "sum", "params": {"parts": [{"model": …}, …]}}`.

use super::Material;
use crate::bases::ModelValue;
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::{Error, Result};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A sum of materials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SumParams")]
pub struct Sum {
    parts: Vec<Material>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SumParams {
    parts: Vec<Material>,
}

impl TryFrom<SumParams> for Sum {
    type Error = Error;
    fn try_from(p: SumParams) -> Result<Self> {
        Sum::new(p.parts)
    }
}

impl Sum {
    /// The sum of `parts` (at least one).
    pub fn new(parts: Vec<Material>) -> Result<Self> {
        if parts.is_empty() {
            return Err(Error::param("parts", "a sum needs at least one material"));
        }
        Ok(Sum { parts })
    }

    /// The parts.
    #[must_use]
    pub fn parts(&self) -> &[Material] {
        &self.parts
    }

    /// The first part's parameters, then for part j ≥ 2 its coefficients and
    /// shape values with the suffix `_j` (options and values equal to the
    /// first part's are not repeated).
    pub(crate) fn param_values(&self) -> Vec<(String, ModelValue)> {
        let mut out = Vec::new();
        for (j, part) in self.parts.iter().enumerate() {
            for (k, v) in part.param_values() {
                if j == 0 {
                    out.push((k, v));
                } else if !(k == "rho_d" || out.iter().any(|(ok, ov)| *ok == k && *ov == v)) {
                    out.push((format!("{k}_{}", j + 1), v));
                }
            }
        }
        out
    }
}

impl Brdf for Sum {
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        self.parts
            .iter()
            .map(|p| p.eval_dir(lambda_nm, wi, wv))
            .sum()
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = pairs.len().min(out.len());
        out[..n].fill(0.0);
        let mut part = vec![0.0; n];
        for p in &self.parts {
            p.eval_batch(lambda_nm, pairs, &mut part);
            for (o, v) in out[..n].iter_mut().zip(&part) {
                *o += v;
            }
        }
    }

    fn is_reciprocal(&self) -> bool {
        self.parts.iter().all(|p| p.as_brdf().is_reciprocal())
    }
}
