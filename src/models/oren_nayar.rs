//! The Oren–Nayar rough diffuse BRDF, the *qualitative* model of M. Oren
//! and S. K. Nayar, "Generalization of Lambert's Reflectance Model",
//! SIGGRAPH 1994, eq. 30 (the simplified form, not the full model with the
//! interreflection term of eq. 29):
//!
//! R = ρd/π · (A + B · max(0, cos(φi − φv)) · sin α · tan β),
//! α = max(θi, θv), β = min(θi, θv),
//! A = 1 − 0.5 σ²/(σ² + 0.33),  B = 0.45 σ²/(σ² + 0.09),
//!
//! σ the roughness: the standard deviation of the facets' slope angle, in
//! radians. σ = 0 gives A = 1, B = 0: Lambert's ρd/π exactly.
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `rho_d` | spectrum | [0, 1] | diffuse albedo (the coefficient of the whole model) |
//! | `sigma` | scalar | [0, π/2] | roughness σ: standard deviation of the facet slope angle, radians, shared by all channels (fitter's search: [0, π/2], linear) |
//!
//! ## How it fits the fitter's form
//!
//! ρd multiplies the σ-dependent term, so it is not the fitter's separate
//! diffuse term: the model sets [`FitModel::DIFFUSE`] to false, its lobe is
//! (A + B·g)/π with g = max(0, cos(φi − φv))·sin α·tan β, and the fitter fits
//! ρd as that lobe's coefficient. σ is searched on a linear scale: the model
//! depends on σ only through σ²/(σ² + 0.33) and σ²/(σ² + 0.09), smoothly and
//! with no sharp feature, so there is no narrow lobe that a log scale would
//! be needed to resolve; a log scale would also exclude σ = 0 (Lambert), a
//! legitimate value, and spend half its scan points on σ < 0.04, where A is
//! within 0.3 % of 1 and B below 0.01.
//!
//! When the fitted ρd is 0 in every channel σ is undetermined (reported at
//! 0); σ is also poorly determined where the data hardly see the B term —
//! every sample with θi = 0 or θv = 0 (tan β = 0), or every pair with
//! |φi − φv| ≥ π/2 — where A alone is confounded with ρd, which the
//! fitter's identifiability check reports. A *noiseless* Lambertian table
//! is a stiff case: the best σ is 0, on the bound, where ∂R/∂σ = 0 (the
//! model is quadratic in σ there), so each Gauss–Newton step of the polish
//! halves σ; the polish ends on its iteration limit at σ ≈ 10⁻⁸ with a
//! perfect fit and reports `converged = false`. With any noise the fit
//! converges (σ ≈ 0 within its standard error).
//!
//! Geometry without trigonometry: sin α·sin β = sin θi·sin θv and
//! sin θi·sin θv·cos(φi − φv) = ωi,x·ωv,x + ωi,y·ωv,y, so
//! g = max(0, ωi,x·ωv,x + ωi,y·ωv,y) / cos β with cos β = max(cos θi, cos θv).
//! g grows without bound as both directions approach the horizon (tan β →
//! ∞; g ≈ 5.7·10⁴ at θi = θv = 89.999°): the denominator is floored at
//! [`COS_BETA_MIN`] = 10⁻⁴⁰, far below any pair given by angles
//! (cos(fl(π/2)) ≈ 6·10⁻¹⁷), so every value is finite.
//!
//! Reciprocal: g is symmetric in ωi and ωv (tested).
//!
//! Directional albedo (ρd = 1; `tests/models_oren_nayar.rs`: Gauss–Legendre
//! over (θv, φv) split at the kinks θv = θi and |φv − φi| = π/2, error bound
//! below 10⁻⁹, equal to the closed form
//! A + (2B/π)·(sin θi (θi/2 − sin 2θi/4) + tan θi (1 − sin³θi)/3); the
//! crate's [`crate::albedo`] agrees within its stated bound):
//!
//! | σ | θi = 0° | 45° | 80° |
//! |---|---|---|---|
//! | 0 | 1.0000 | 1.0000 | 1.0000 |
//! | 0.3 | 0.8929 | 0.9382 | 0.9914 |
//! | 1.0 | 0.6241 | 0.7072 | 0.8049 |
//!
//! At θi = 0 the albedo is exactly A (tan β = 0). The qualitative model is
//! not energy-conserving in general: near grazing incidence its albedo tends
//! to A + B/2, which exceeds 1 for small σ (at most ≈ 1.015, σ ≈ 0.2,
//! θi → 90°).

use crate::bases::{eval_pair, FitModel, Fixed, ModelValue, ParamSpec, Role};
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::geometry::INV_PI;
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// The floor of cos β = max(cos θi, cos θv) in g's denominator.
pub const COS_BETA_MIN: f64 = 1e-40;

/// The parameter table.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::coefficient(
        "rho_d",
        "diffuse albedo (multiplies the whole model, the roughness term included)",
    ),
    ParamSpec::with(
        "sigma",
        Role::Shape,
        (0.0, FRAC_PI_2),
        false,
        "roughness: standard deviation of the facet slope angle (radians), shared by all channels",
    ),
];

const SIGMA: &ParamSpec = &PARAMS[1];

/// Oren and Nayar's A(σ) = 1 − 0.5 σ²/(σ² + 0.33) and B(σ) = 0.45 σ²/(σ² + 0.09).
///
/// ```
/// # use brdfkit::models::oren_nayar::coefficients;
/// assert_eq!(coefficients(0.0), (1.0, 0.0));
/// let (a, b) = coefficients(1.0);
/// assert!((a - (1.0 - 0.5 / 1.33)).abs() < 1e-15 && (b - 0.45 / 1.09).abs() < 1e-15);
/// ```
#[inline]
#[must_use]
pub fn coefficients(sigma: f64) -> (f64, f64) {
    let s2 = sigma * sigma;
    (1.0 - 0.5 * s2 / (s2 + 0.33), 0.45 * s2 / (s2 + 0.09))
}

/// dA/dσ = −0.33 σ/(σ² + 0.33)² and dB/dσ = 0.081 σ/(σ² + 0.09)².
#[inline]
#[must_use]
pub fn coefficient_derivatives(sigma: f64) -> (f64, f64) {
    let s2 = sigma * sigma;
    let (p, q) = (s2 + 0.33, s2 + 0.09);
    (-0.33 * sigma / (p * p), 0.081 * sigma / (q * q))
}

/// g = max(0, cos(φi − φv))·sin α·tan β of a pair above the horizon, from
/// the vectors: max(0, ωi,x ωv,x + ωi,y ωv,y)/max(cos θi, cos θv, 10⁻⁴⁰).
#[inline]
#[must_use]
pub fn roughness_term(wi: DVec3, wv: DVec3) -> f64 {
    let s = wi.x * wv.x + wi.y * wv.y;
    if s <= 0.0 {
        return 0.0;
    }
    s / wi.z.max(wv.z).max(COS_BETA_MIN)
}

/// The Oren–Nayar (qualitative) BRDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "OrenNayarParams", into = "OrenNayarParams")]
pub struct OrenNayar {
    rho_d: Spectrum,
    sigma: f64,
}

/// The JSON form.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OrenNayarParams {
    rho_d: Spectrum,
    sigma: f64,
}

impl TryFrom<OrenNayarParams> for OrenNayar {
    type Error = Error;
    fn try_from(p: OrenNayarParams) -> Result<Self> {
        OrenNayar::new(p.rho_d, p.sigma)
    }
}

impl From<OrenNayar> for OrenNayarParams {
    fn from(m: OrenNayar) -> Self {
        OrenNayarParams {
            rho_d: m.rho_d,
            sigma: m.sigma,
        }
    }
}

impl OrenNayar {
    /// An Oren–Nayar BRDF; ρd ∈ [0, 1], σ ∈ [0, π/2].
    ///
    /// ```
    /// # use brdfkit::models::OrenNayar;
    /// # use brdfkit::Brdf;
    /// let m = OrenNayar::new(0.5.into(), 0.0).unwrap();
    /// // σ = 0: Lambert
    /// assert!((m.eval(550.0, 0.0, 0.7, 2.0, 0.4) - 0.5 / std::f64::consts::PI).abs() < 1e-16);
    /// assert!(OrenNayar::new(0.5.into(), 2.0).is_err());
    /// ```
    pub fn new(rho_d: Spectrum, sigma: f64) -> Result<Self> {
        PARAMS[0].check_spectrum(&rho_d)?;
        SIGMA.check(sigma)?;
        Ok(OrenNayar { rho_d, sigma })
    }

    /// Diffuse albedo ρd.
    #[must_use]
    pub fn rho_d(&self) -> &Spectrum {
        &self.rho_d
    }

    /// Roughness σ (radians).
    #[must_use]
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
}

/// A/π and B/π, prepared once per σ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrenNayarPrepared {
    a: f64,
    b: f64,
}

/// No diffuse term of its own: R = ρd·(A + B·g)/π, ρd the lobe's coefficient.
impl FitModel for OrenNayar {
    type Options = ();
    /// g = max(0, cos(φi − φv))·sin α·tan β.
    type Geom = f64;
    type Prepared = OrenNayarPrepared;
    const NAME: &'static str = "oren-nayar";
    const PARAMS: &'static [ParamSpec] = PARAMS;
    const DIFFUSE: bool = false;

    fn options(_: &Fixed) -> Result<()> {
        Ok(())
    }

    fn options_text(_: &()) -> String {
        String::new()
    }

    #[inline(always)]
    fn geom(_: &(), wi: DVec3, wv: DVec3) -> f64 {
        roughness_term(wi, wv)
    }

    #[inline(always)]
    fn prepare(_: &(), shape: &[f64]) -> OrenNayarPrepared {
        let (a, b) = coefficients(shape[0]);
        OrenNayarPrepared {
            a: a * INV_PI,
            b: b * INV_PI,
        }
    }

    #[inline(always)]
    fn lobe(_: &(), g: &f64, p: &OrenNayarPrepared) -> [f64; 2] {
        [p.a + p.b * g, 0.0]
    }

    /// Analytic: ∂/∂σ of (A + B·g)/π = (A′ + B′·g)/π (σ is searched
    /// linearly).
    #[inline(always)]
    fn lobe_grad(o: &(), g: &f64, shape: &[f64], grad: &mut [[f64; 2]]) -> [f64; 2] {
        let (da, db) = coefficient_derivatives(shape[0]);
        grad[0] = [(da + db * g) * INV_PI, 0.0];
        Self::lobe(o, g, &Self::prepare(o, shape))
    }

    fn assemble(
        _: &(),
        rho_d: Spectrum,
        _rho_s: Spectrum,
        shape: &[f64],
        _mix: Option<Spectrum>,
    ) -> Result<Self> {
        OrenNayar::new(rho_d, shape[0])
    }

    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        vec![
            ("rho_d", ModelValue::Spectrum(self.rho_d.clone())),
            ("sigma", ModelValue::Number(self.sigma)),
        ]
    }
}

impl Brdf for OrenNayar {
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        let p = <Self as FitModel>::prepare(&(), &[self.sigma]);
        eval_pair::<Self>(&(), &p, self.rho_d.at(lambda_nm), 0.0, 0.0, wi, wv)
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = pairs.len().min(out.len());
        let p = <Self as FitModel>::prepare(&(), &[self.sigma]);
        let kd = self.rho_d.at(lambda_nm);
        for (k, v) in out.iter_mut().enumerate().take(n) {
            *v = eval_pair::<Self>(&(), &p, kd, 0.0, 0.0, pairs.wi(k), pairs.wv(k));
        }
    }
}
