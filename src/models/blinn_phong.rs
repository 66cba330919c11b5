//! The Blinn–Phong BRDF with Ngan's normalisation (Blinn 1977; Ngan,
//! Durand & Matusik 2005).
//!
//! R = ρd/π + ρs · (n + 2)/(2π) · cosⁿθh,  cos θh = n̂·ĥ, ĥ = (ωi + ωv)/|ωi + ωv|
//!
//! This is the form in which Ngan et al. 2005 publish their fitted halfway
//! exponents (bsdfbenchmark/bbm's `blinnphong.h` is a readable reference).
//! It is *not* `phong lobe=halfway norm=energy`, whose factor is the usual
//! (n + 8)/(8π): the same lobe shape, a different scale, so Ngan's ρs and n
//! are used here as published.
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `rho_d` | spectrum | [0, 1] | diffuse albedo |
//! | `rho_s` | spectrum | [0, 1] | specular coefficient |
//! | `n` | scalar | [1, 10⁸] | halfway exponent, shared by all channels (fitter's search: [1, 10⁶], log) |
//!
//! Directional albedo of the lobe (ρs = 1, ρd = 0; `tests/models_blinn_phong.rs`,
//! quadrature over half vectors, error bound below 10⁻⁸):
//!
//! | n | θi = 0° | 45° | 80° |
//! |---|---|---|---|
//! | 10 | 2.8661 | 1.7396 | 0.5054 |
//! | 100 | 3.8462 | 1.9615 | 0.1902 |
//! | 1000 | 3.9841 | 1.9960 | 0.1279 |
//!
//! So this normalisation does not conserve energy: (n + 2)/(2π) normalises
//! cosⁿθh·cos θh over *half vectors*, and the map to ωv (dωv = 4 (ωi·ĥ) dωh)
//! makes the albedo of a sharp lobe ≈ 4 cos²θi — near 4 at normal incidence.
//! A fitted ρs of about 1/4 is a lobe of albedo 1 there.
//!
//! Reciprocal: ĥ is symmetric in ωi and ωv.
//!
//! Numerics: cosⁿθh = exp(n ln cos θh) with [`crate::fastmath`]'s exp and
//! ln, an exact 0 where it underflows (n = 10⁶ far from the peak), never NaN;
//! the half vector's length is rescaled before it is squared, so a grazing
//! pair ωi ≈ −ωv does not underflow to 0/0.

use crate::bases::{eval_pair, FitModel, Fixed, ModelValue, ParamSpec};
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The parameter table.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::coefficient("rho_d", "diffuse albedo"),
    ParamSpec::coefficient("rho_s", "specular coefficient"),
    ParamSpec::log_shape(
        "n",
        (1.0, 1e8),
        false,
        (1.0, 1e6),
        "halfway exponent, shared by all channels",
    ),
];

const N: &ParamSpec = &PARAMS[2];

/// cos θh of a pair of unit directions above the horizon, clamped to
/// [0, 1]: the z of the normalised half vector, from the unnormalised sum
/// (rescaled first when its squared length would underflow).
#[inline]
#[must_use]
pub fn cos_theta_h(wi: DVec3, wv: DVec3) -> f64 {
    let mut s = wi + wv;
    if s.length_squared() < 1e-200 {
        let m = s.abs().max_element();
        if m == 0.0 {
            return 0.0;
        }
        s /= m;
    }
    (s.z / s.length()).clamp(0.0, 1.0)
}

/// The Blinn–Phong BRDF (Ngan's normalisation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BlinnPhongParams")]
pub struct BlinnPhong {
    rho_d: Spectrum,
    rho_s: Spectrum,
    n: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BlinnPhongParams {
    rho_d: Spectrum,
    rho_s: Spectrum,
    n: f64,
}

impl TryFrom<BlinnPhongParams> for BlinnPhong {
    type Error = Error;
    fn try_from(p: BlinnPhongParams) -> Result<Self> {
        BlinnPhong::new(p.rho_d, p.rho_s, p.n)
    }
}

impl BlinnPhong {
    /// A Blinn–Phong BRDF; ρd, ρs ∈ [0, 1], n ∈ [1, 10⁸].
    ///
    /// ```
    /// # use brdfkit::models::BlinnPhong;
    /// # use brdfkit::Brdf;
    /// let b = BlinnPhong::new(0.0.into(), 1.0.into(), 10.0).unwrap();
    /// // ωi = ωv = n: cos θh = 1, R = (n + 2)/(2π)
    /// let r = b.eval(550.0, 0.0, 0.0, 0.0, 0.0);
    /// assert!((r - 12.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-14);
    /// assert!(BlinnPhong::new(0.1.into(), 0.1.into(), 0.5).is_err());
    /// ```
    pub fn new(rho_d: Spectrum, rho_s: Spectrum, n: f64) -> Result<Self> {
        PARAMS[0].check_spectrum(&rho_d)?;
        PARAMS[1].check_spectrum(&rho_s)?;
        N.check(n)?;
        Ok(BlinnPhong { rho_d, rho_s, n })
    }

    /// Diffuse albedo ρd.
    #[must_use]
    pub fn rho_d(&self) -> &Spectrum {
        &self.rho_d
    }
    /// Specular coefficient ρs.
    #[must_use]
    pub fn rho_s(&self) -> &Spectrum {
        &self.rho_s
    }
    /// Exponent n.
    #[must_use]
    pub fn n(&self) -> f64 {
        self.n
    }
}

/// n and (n + 2)/(2π), prepared once per exponent.
#[derive(Debug, Clone, Copy)]
pub struct BlinnPhongPrepared {
    n: f64,
    norm: f64,
}

impl FitModel for BlinnPhong {
    type Options = ();
    /// ln cos θh (−∞ where cos θh = 0).
    type Geom = f64;
    type Prepared = BlinnPhongPrepared;
    const NAME: &'static str = "blinn-phong";
    const PARAMS: &'static [ParamSpec] = PARAMS;

    fn options(_: &Fixed) -> Result<()> {
        Ok(())
    }

    fn options_text(_: &()) -> String {
        String::new()
    }

    #[inline(always)]
    fn geom(_: &(), wi: DVec3, wv: DVec3) -> f64 {
        crate::fastmath::ln(cos_theta_h(wi, wv))
    }

    #[inline(always)]
    fn prepare(_: &(), shape: &[f64]) -> BlinnPhongPrepared {
        let n = shape[0];
        BlinnPhongPrepared {
            n,
            norm: (n + 2.0) / (2.0 * PI),
        }
    }

    /// (n + 2)/(2π)·e^(n ln cos θh): exactly 0 where cos θh = 0 (e^−∞) and
    /// where the exponent underflows.
    #[inline(always)]
    fn lobe(_: &(), ln_c: &f64, p: &BlinnPhongPrepared) -> [f64; 2] {
        [p.norm * crate::fastmath::exp(p.n * ln_c), 0.0]
    }

    /// ∂/∂ln n of N(n)·cⁿ = n (1/(2π) + N ln c) cⁿ.
    #[inline(always)]
    fn lobe_grad(o: &(), ln_c: &f64, shape: &[f64], grad: &mut [[f64; 2]]) -> [f64; 2] {
        let p = Self::prepare(o, shape);
        let e = crate::fastmath::exp(p.n * ln_c);
        if e == 0.0 {
            grad[0] = [0.0, 0.0];
            return [0.0, 0.0];
        }
        grad[0] = [p.n * (1.0 / (2.0 * PI) + p.norm * ln_c) * e, 0.0];
        [p.norm * e, 0.0]
    }

    /// −ln cos θh: the lobe is cosⁿθh = e^(−n·reach).
    fn reach(_: &(), ln_c: &f64) -> f64 {
        -ln_c.min(0.0)
    }

    fn sharpness(_: &(), shape: &[f64]) -> f64 {
        shape[0]
    }

    fn assemble(
        _: &(),
        rho_d: Spectrum,
        rho_s: Spectrum,
        shape: &[f64],
        _mix: Option<Spectrum>,
    ) -> Result<Self> {
        BlinnPhong::new(rho_d, rho_s, shape[0])
    }

    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        vec![
            ("rho_d", ModelValue::Spectrum(self.rho_d.clone())),
            ("rho_s", ModelValue::Spectrum(self.rho_s.clone())),
            ("n", ModelValue::Number(self.n)),
        ]
    }
}

impl Brdf for BlinnPhong {
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        let p = <BlinnPhong as FitModel>::prepare(&(), &[self.n]);
        eval_pair::<BlinnPhong>(
            &(),
            &p,
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            0.0,
            wi,
            wv,
        )
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = pairs.len().min(out.len());
        let p = <BlinnPhong as FitModel>::prepare(&(), &[self.n]);
        let (kd, ks) = (self.rho_d.at(lambda_nm), self.rho_s.at(lambda_nm));
        for (k, v) in out.iter_mut().enumerate().take(n) {
            *v = eval_pair::<BlinnPhong>(&(), &p, kd, ks, 0.0, pairs.wi(k), pairs.wv(k));
        }
    }
}
