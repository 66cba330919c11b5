//! The Cook–Torrance microfacet BRDF (Cook & Torrance 1982; Walter et al. 2007).
//!
//! R = ρd/π + ρs · F(θd) · D(θh) · G(ωi, ωv) / (4 cos θi cos θv)
//!
//! - D: [`Distribution`] — Beckmann (default) D = exp(−tan²θh/m²)/(π m² cos⁴θh)
//!   with m the RMS slope, or GGX.
//! - G: [`Masking`] — the V-cavity term of Cook & Torrance (default)
//!   min(1, 2(n·h)(n·v)/(v·h), 2(n·h)(n·l)/(v·h)), separable Smith
//!   G1(ωi)G1(ωv) of the chosen D (Walter et al. 2007), or height-correlated
//!   Smith (pbrt-v4).
//! - F: Schlick F0 + (1 − F0)(1 − cos θd)^5 (default), or exact unpolarised
//!   Fresnel of a dielectric (η) or a conductor (η, k); cos θd = ωi·h.
//!
//! With ρs = 1, Smith G and the conductor Fresnel this is the rough-conductor
//! BRDF of physically based renderers (pbrt, Mitsuba).
//!
//! **The 1982 paper's form** is R_s = F·D'·G / (π (n·l)(n·v)) with
//! D' = π·D (its Beckmann has no 1/π); written with this module's normalised D
//! that is F·D·G/((n·l)(n·v)) — 4 times this module's lobe. So the paper's
//! specular coefficient s corresponds to ρs = 4s here.
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `rho_d` | spectrum | [0, 1] | diffuse albedo |
//! | `rho_s` | spectrum | [0, 1] | specular scale |
//! | `m` | scalar | (0, 10] | roughness: RMS slope (Beckmann) or α (GGX); clamped to ≥ 10⁻⁷ |
//! | `d` | `beckmann` \| `ggx` | | distribution |
//! | `g` | `vcavity` \| `smith` \| `smith-correlated` | | masking |
//! | `fresnel` | `schlick` \| `dielectric` \| `conductor` | | Fresnel term |
//! | `f0` | spectrum | [0, 1] | Schlick's normal-incidence reflectance |
//! | `eta` | spectrum | (0, ∞) | real index (dielectric, conductor) |
//! | `k` | spectrum | [0, ∞) | extinction coefficient (conductor) |
//!
//! Numerics: D is evaluated in log-space and is 0 where cos⁴θh < 10⁻¹⁶; the
//! 1/(4 cos θi cos θv) factor is applied only when both cosines are > 0, and
//! the G terms vanish at least as fast as the cosines, so grazing angles stay
//! finite.

use crate::brdf::{Brdf, DirectionPairsRef};
use crate::fresnel::{self, FresnelKind};
use crate::geometry::INV_PI;
use crate::microfacet::{Distribution, Masking};
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Smallest roughness used in evaluation (larger m are used as given).
pub const M_MIN: f64 = 1e-7;

/// The Cook–Torrance BRDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "CookTorranceParams")]
pub struct CookTorrance {
    rho_d: Spectrum,
    rho_s: Spectrum,
    m: f64,
    d: Distribution,
    g: Masking,
    fresnel: FresnelKind,
    #[serde(skip_serializing_if = "Option::is_none")]
    f0: Option<Spectrum>,
    #[serde(skip_serializing_if = "Option::is_none")]
    eta: Option<Spectrum>,
    #[serde(skip_serializing_if = "Option::is_none")]
    k: Option<Spectrum>,
}

#[derive(Deserialize)]
struct CookTorranceParams {
    rho_d: Spectrum,
    rho_s: Spectrum,
    m: f64,
    #[serde(default)]
    d: Distribution,
    #[serde(default)]
    g: Masking,
    #[serde(default)]
    fresnel: FresnelKind,
    f0: Option<Spectrum>,
    eta: Option<Spectrum>,
    k: Option<Spectrum>,
}

impl TryFrom<CookTorranceParams> for CookTorrance {
    type Error = Error;
    fn try_from(p: CookTorranceParams) -> Result<Self> {
        CookTorrance::builder(p.rho_d, p.rho_s, p.m)
            .distribution(p.d)
            .masking(p.g)
            .fresnel(p.fresnel, p.f0, p.eta, p.k)
    }
}

/// Chooses D and G before the Fresnel term completes a [`CookTorrance`].
#[derive(Debug, Clone)]
pub struct CookTorranceBuilder {
    rho_d: Spectrum,
    rho_s: Spectrum,
    m: f64,
    d: Distribution,
    g: Masking,
}

impl CookTorranceBuilder {
    /// Sets the distribution D.
    #[must_use]
    pub fn distribution(mut self, d: Distribution) -> Self {
        self.d = d;
        self
    }

    /// Sets the masking term G.
    #[must_use]
    pub fn masking(mut self, g: Masking) -> Self {
        self.g = g;
        self
    }

    /// Schlick Fresnel with F0.
    pub fn schlick(self, f0: Spectrum) -> Result<CookTorrance> {
        self.fresnel(FresnelKind::Schlick, Some(f0), None, None)
    }

    /// Exact dielectric Fresnel with η.
    pub fn dielectric(self, eta: Spectrum) -> Result<CookTorrance> {
        self.fresnel(FresnelKind::Dielectric, None, Some(eta), None)
    }

    /// Exact conductor Fresnel with η and k.
    pub fn conductor(self, eta: Spectrum, k: Spectrum) -> Result<CookTorrance> {
        self.fresnel(FresnelKind::Conductor, None, Some(eta), Some(k))
    }

    /// Completes the model with the Fresnel term `kind` and the parameters it
    /// needs (others must be `None`).
    pub fn fresnel(
        self,
        kind: FresnelKind,
        f0: Option<Spectrum>,
        eta: Option<Spectrum>,
        k: Option<Spectrum>,
    ) -> Result<CookTorrance> {
        self.rho_d.check_range("rho_d", 0.0, 1.0)?;
        self.rho_s.check_range("rho_s", 0.0, 1.0)?;
        if !(self.m.is_finite() && self.m > 0.0 && self.m <= 10.0) {
            return Err(Error::param(
                "m",
                format!("roughness {} is outside (0, 10]", self.m),
            ));
        }
        let need = |name: &str, v: &Option<Spectrum>| -> Result<()> {
            if v.is_none() {
                return Err(Error::param(
                    name,
                    format!("required by fresnel={}", kind.name()),
                ));
            }
            Ok(())
        };
        let forbid = |name: &str, v: &Option<Spectrum>| -> Result<()> {
            if v.is_some() {
                return Err(Error::param(
                    name,
                    format!("not used by fresnel={}", kind.name()),
                ));
            }
            Ok(())
        };
        match kind {
            FresnelKind::Schlick => {
                need("f0", &f0)?;
                forbid("eta", &eta)?;
                forbid("k", &k)?;
            }
            FresnelKind::Dielectric => {
                need("eta", &eta)?;
                forbid("f0", &f0)?;
                forbid("k", &k)?;
            }
            FresnelKind::Conductor => {
                need("eta", &eta)?;
                need("k", &k)?;
                forbid("f0", &f0)?;
            }
        }
        if let Some(f0) = &f0 {
            f0.check_range("f0", 0.0, 1.0)?;
        }
        if let Some(eta) = &eta {
            eta.check_range("eta", 1e-6, 1e3)?;
        }
        if let Some(k) = &k {
            k.check_range("k", 0.0, 1e3)?;
        }
        Ok(CookTorrance {
            rho_d: self.rho_d,
            rho_s: self.rho_s,
            m: self.m,
            d: self.d,
            g: self.g,
            fresnel: kind,
            f0,
            eta,
            k,
        })
    }
}

/// The Fresnel term with its coefficients evaluated at one wavelength.
#[derive(Debug, Clone, Copy)]
enum FresnelAt {
    Schlick(f64),
    Dielectric(f64),
    Conductor(f64, f64),
}

impl FresnelAt {
    #[inline(always)]
    fn eval(self, cos_d: f64) -> f64 {
        match self {
            FresnelAt::Schlick(f0) => fresnel::schlick(f0, cos_d),
            FresnelAt::Dielectric(eta) => fresnel::dielectric(eta, cos_d),
            FresnelAt::Conductor(eta, k) => fresnel::conductor(eta, k, cos_d),
        }
    }
}

impl CookTorrance {
    /// Starts a model with Beckmann D and V-cavity G; finish with
    /// [`CookTorranceBuilder::schlick`], `dielectric` or `conductor`.
    #[must_use]
    pub fn builder(rho_d: Spectrum, rho_s: Spectrum, m: f64) -> CookTorranceBuilder {
        CookTorranceBuilder {
            rho_d,
            rho_s,
            m,
            d: Distribution::Beckmann,
            g: Masking::Vcavity,
        }
    }

    /// Beckmann, V-cavity, Schlick: the fitter's default model.
    pub fn new(rho_d: Spectrum, rho_s: Spectrum, m: f64, f0: Spectrum) -> Result<Self> {
        Self::builder(rho_d, rho_s, m).schlick(f0)
    }

    /// Diffuse albedo ρd.
    #[must_use]
    pub fn rho_d(&self) -> &Spectrum {
        &self.rho_d
    }
    /// Specular scale ρs.
    #[must_use]
    pub fn rho_s(&self) -> &Spectrum {
        &self.rho_s
    }
    /// Roughness m.
    #[must_use]
    pub fn m(&self) -> f64 {
        self.m
    }
    /// Distribution D.
    #[must_use]
    pub fn distribution(&self) -> Distribution {
        self.d
    }
    /// Masking G.
    #[must_use]
    pub fn masking(&self) -> Masking {
        self.g
    }
    /// Fresnel kind.
    #[must_use]
    pub fn fresnel_kind(&self) -> FresnelKind {
        self.fresnel
    }
    /// Schlick F0, when the Fresnel term is Schlick's.
    #[must_use]
    pub fn f0(&self) -> Option<&Spectrum> {
        self.f0.as_ref()
    }
    /// η, for the exact Fresnel terms.
    #[must_use]
    pub fn eta(&self) -> Option<&Spectrum> {
        self.eta.as_ref()
    }
    /// k, for the conductor Fresnel term.
    #[must_use]
    pub fn k(&self) -> Option<&Spectrum> {
        self.k.as_ref()
    }

    fn fresnel_at(&self, lambda_nm: f64) -> FresnelAt {
        let at = |s: &Option<Spectrum>| s.as_ref().map_or(0.0, |s| s.at(lambda_nm));
        match self.fresnel {
            FresnelKind::Schlick => FresnelAt::Schlick(at(&self.f0)),
            FresnelKind::Dielectric => FresnelAt::Dielectric(at(&self.eta)),
            FresnelKind::Conductor => FresnelAt::Conductor(at(&self.eta), at(&self.k)),
        }
    }

    /// The specular factor F·D·G/(4 cos θi cos θv) without ρs, capped at
    /// `f64::MAX` (V-cavity's exact value grows as 1/cos² at a grazing mirror
    /// pair and leaves the f64 range below cos θ ≈ 1e-154).
    #[inline(always)]
    fn lobe(&self, fr: FresnelAt, m: f64, wi: DVec3, wv: DVec3) -> f64 {
        let mut hs = wi + wv;
        let len2 = hs.length_squared();
        if len2 < 1e-200 {
            // a grazing mirror pair: rescale before normalising so the
            // squared length does not underflow
            hs /= hs.abs().max_element();
        }
        // both z > 0 here, so |hs| > 0
        let h = hs / hs.length();
        let cos_h = h.z;
        let d = self.d.d(cos_h, m);
        if d == 0.0 {
            return 0.0;
        }
        let v_h = wv.dot(h).clamp(0.0, 1.0);
        let g = self.g.g_over_4cos(self.d, m, wi.z, wv.z, cos_h, v_h);
        if g == 0.0 {
            return 0.0;
        }
        (fr.eval(v_h) * d * g).min(f64::MAX)
    }
}

impl Brdf for CookTorrance {
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        if wi.z <= 0.0 || wv.z <= 0.0 {
            return 0.0;
        }
        let diffuse = self.rho_d.at(lambda_nm) * INV_PI;
        let ks = self.rho_s.at(lambda_nm);
        if ks == 0.0 {
            return diffuse;
        }
        let m = self.m.max(M_MIN);
        diffuse + ks * self.lobe(self.fresnel_at(lambda_nm), m, wi, wv)
    }

    fn eval_batch(&self, lambda_nm: f64, p: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = p.len().min(out.len());
        let kd = self.rho_d.at(lambda_nm) * INV_PI;
        let ks = self.rho_s.at(lambda_nm);
        let fr = self.fresnel_at(lambda_nm);
        let m = self.m.max(M_MIN);
        for (k, o) in out.iter_mut().enumerate().take(n) {
            let wi = p.wi(k);
            let wv = p.wv(k);
            *o = if wi.z <= 0.0 || wv.z <= 0.0 {
                0.0
            } else if ks == 0.0 {
                kd
            } else {
                kd + ks * self.lobe(fr, m, wi, wv)
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn closed_form_at_normal_incidence() {
        // ωi = ωv = n: h = n, θh = 0, D = 1/(π m²), G = 1 (V-cavity: 2·1·1/1 ≥ 1),
        // F = F0 (cos θd = 1), R = ρd/π + ρs F0 /(π m²) / 4.
        let (m, f0) = (0.3, 0.05);
        let ct = CookTorrance::new(0.2.into(), 0.7.into(), m, f0.into()).unwrap();
        let r = ct.eval(550.0, 0.0, 0.0, 0.0, 0.0);
        let expected = 0.2 / PI + 0.7 * f0 / (PI * m * m) / 4.0;
        assert!((r - expected).abs() < 1e-13 * expected, "{r} vs {expected}");
    }

    #[test]
    fn closed_form_at_60_degrees_mirror() {
        // θi = θv = 60° in the mirror configuration: h = n, D = 1/(π m²);
        // θd = 60°, Schlick F = F0 + (1−F0)·0.5⁵; V-cavity G = min(1, 2·1·0.5/0.5, …) = 1;
        // 1/(4 cos θi cos θv) = 1/(4·0.25) = 1.
        let (m, f0) = (0.2, 0.04);
        let t = 60f64.to_radians();
        let ct = CookTorrance::new(0.0.into(), 1.0.into(), m, f0.into()).unwrap();
        let r = ct.eval(550.0, 0.0, t, PI, t);
        let f = f0 + (1.0 - f0) * 0.5f64.powi(5);
        let expected = f / (PI * m * m);
        assert!((r - expected).abs() < 1e-12 * expected, "{r} vs {expected}");
    }

    #[test]
    fn builder_checks_fresnel_parameters() {
        let b = || CookTorrance::builder(0.1.into(), 0.5.into(), 0.2);
        assert!(b().fresnel(FresnelKind::Schlick, None, None, None).is_err());
        assert!(b()
            .fresnel(FresnelKind::Conductor, None, Some(0.2.into()), None)
            .is_err());
        assert!(b().conductor(0.2.into(), 3.0.into()).is_ok());
        assert!(CookTorrance::new(0.1.into(), 0.5.into(), 0.0, 0.5.into()).is_err());
        assert!(CookTorrance::new(0.1.into(), 0.5.into(), 0.2, 1.5.into()).is_err());
    }

    #[test]
    fn zero_specular_is_lambert() {
        let ct = CookTorrance::new(0.4.into(), 0.0.into(), 0.2, 0.5.into()).unwrap();
        assert!((ct.eval(550.0, 0.0, 0.3, PI, 0.3) - 0.4 / PI).abs() < 1e-16);
    }
}
