//! The Lambertian (ideal diffuse) BRDF.
//!
//! R = ρd/π above the horizon, 0 below (the lecture's "diffuse reflector
//! reflects incident light equally in all directions"; Lambert 1760). The
//! lecture's `lambert = max(0, s·n/(|s||n|))` factor is the cosine of the
//! rendering equation, not part of the BRDF.
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `rho_d` | spectrum | [0, 1] | diffuse albedo |
//!
//! Directional albedo: exactly ρd for every θi. Reciprocal.

use crate::bases::{FitModel, Fixed, ModelValue, ParamSpec};
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::geometry::INV_PI;
use crate::{Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The Lambertian BRDF ρd/π.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LambertParams")]
pub struct Lambert {
    rho_d: Spectrum,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LambertParams {
    rho_d: Spectrum,
}

impl TryFrom<LambertParams> for Lambert {
    type Error = crate::Error;
    fn try_from(p: LambertParams) -> Result<Self> {
        Lambert::new(p.rho_d)
    }
}

/// The parameter table.
pub const PARAMS: &[ParamSpec] = &[ParamSpec::coefficient("rho_d", "diffuse albedo")];

impl Lambert {
    /// A Lambertian BRDF; ρd must lie in [0, 1].
    pub fn new(rho_d: Spectrum) -> Result<Self> {
        PARAMS[0].check_spectrum(&rho_d)?;
        Ok(Lambert { rho_d })
    }

    /// The diffuse albedo ρd.
    #[must_use]
    pub fn rho_d(&self) -> &Spectrum {
        &self.rho_d
    }
}

impl Brdf for Lambert {
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        if wi.z <= 0.0 || wv.z <= 0.0 {
            return 0.0;
        }
        self.rho_d.at(lambda_nm) * INV_PI
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let kd = self.rho_d.at(lambda_nm) * INV_PI;
        for ((o, &zi), &zv) in out.iter_mut().zip(pairs.wi_z).zip(pairs.wv_z) {
            *o = if zi > 0.0 && zv > 0.0 { kd } else { 0.0 };
        }
    }
}

/// No lobe: the fitter solves ρd alone.
impl FitModel for Lambert {
    type Options = ();
    type Geom = ();
    type Prepared = ();
    const NAME: &'static str = "lambert";
    const PARAMS: &'static [ParamSpec] = PARAMS;
    const HAS_LOBE: bool = false;

    fn options(_: &Fixed) -> Result<()> {
        Ok(())
    }
    fn geom(_: &(), _: DVec3, _: DVec3) {}
    fn prepare(_: &(), _: &[f64]) {}
    fn lobe(_: &(), _: &(), _: &()) -> [f64; 2] {
        [0.0, 0.0]
    }
    fn assemble(
        _: &(),
        rho_d: Spectrum,
        _: Spectrum,
        _: &[f64],
        _: Option<Spectrum>,
    ) -> Result<Self> {
        Lambert::new(rho_d)
    }
    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        vec![("rho_d", ModelValue::Spectrum(self.rho_d.clone()))]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn closed_form() {
        let l = Lambert::new(0.5.into()).unwrap();
        // ρd/π = 0.5/π anywhere above the horizon.
        assert!((l.eval(550.0, 0.0, 0.0, 0.0, 0.0) - 0.5 / PI).abs() < 1e-16);
        assert!((l.eval(550.0, 1.0, 1.2, 3.0, 0.4) - 0.5 / PI).abs() < 1e-16);
        assert_eq!(l.eval(550.0, 0.0, PI / 2.0, 0.0, 0.3), 0.0);
        assert_eq!(l.eval(550.0, 0.0, 0.3, 0.0, 2.0), 0.0);
        assert!(Lambert::new(1.5.into()).is_err());
        assert!(Lambert::new(f64::NAN.into()).is_err());
    }
}
