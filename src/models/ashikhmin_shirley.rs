//! The isotropic Ashikhmin–Shirley BRDF (Ashikhmin & Shirley 2000, "An
//! anisotropic Phong BRDF model", with nu = nv = n; the form Ngan et al. 2005
//! fit).
//!
//! R = ρd/π + ρs · (n + 1)/(8π) · cosⁿθh · F(ωi·ĥ) / ((ωi·ĥ) · max(cos θi, cos θv))
//!
//! with Schlick's F(c) = F0 + (1 − F0)(1 − c)⁵. F0 is the model's mix
//! parameter: the lobe is A + F0·B with A = base·(1 − c)⁵ and
//! B = base·(1 − (1 − c)⁵), as Cook–Torrance's Schlick term.
//!
//! The diffuse part is Lambertian by default (as in Ngan's fits). Option
//! `diffuse=coupled` is the paper's coupled diffuse term (eq. 5, with Rd = ρd
//! and Rs = F0):
//!
//! ρd·28/(23π)·(1 − F0)·(1 − (1 − cos θi/2)⁵)·(1 − (1 − cos θv/2)⁵)
//!
//! for evaluation; the fitter refuses it, since that term's basis depends on
//! F0 and the angles instead of being ρd/π: it does not have the form
//! ρd/π + ρs·lobe that the fitter solves.
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `rho_d` | spectrum | [0, 1] | diffuse albedo (Rd) |
//! | `rho_s` | spectrum | [0, 1] | specular scale |
//! | `n` | scalar | [1, 10⁸] | exponent, shared by all channels (fitter's search: [1, 10⁶], log) |
//! | `f0` | spectrum | [0, 1] | Schlick's normal-incidence reflectance (Rs) |
//! | `diffuse` | `lambert` \| `coupled` | | diffuse term |
//!
//! Directional albedo of the lobe (ρs = 1, ρd = 0, F0 = 1 so F = 1;
//! `tests/models_ashikhmin_shirley.rs`, quadrature over half vectors, error
//! bound below 10⁻⁵ — the max(cos θi, cos θv) has a kink inside the domain):
//!
//! | n | θi = 0° | 45° | 80° |
//! |---|---|---|---|
//! | 10 | 0.6957 | 0.6591 | 0.5393 |
//! | 100 | 0.9612 | 0.9018 | 0.6598 |
//! | 1000 | 0.9960 | 0.9728 | 0.8556 |
//!
//! Over half vectors the albedo is (n + 1)/(2π)·∫cosⁿθh·min(1, cos θv/cos θi) dωh
//! (dωv = 4 (ωi·ĥ) dωh): ≈ 1 for a sharp lobe, never above 1; below 1
//! towards grazing incidence, where cos θv varies across the lobe and the
//! min is < 1 on half of it.
//!
//! Reciprocal: ωi·ĥ = ωv·ĥ, and cos θh, max(cos θi, cos θv) are symmetric
//! (the coupled diffuse term is symmetric too).
//!
//! Numerics: cosⁿθh = exp(n ln cos θh), an exact 0 where it underflows; the
//! denominator (ωi·ĥ)·max(cos θi, cos θv) is floored at
//! [`COS_PRODUCT_MIN`] = 10⁻⁴⁰ (far below any pair given by angles), so every
//! value is finite; below the horizon exactly 0.

use crate::bases::{eval_pair, FitModel, Fixed, ModelValue, ParamSpec, Role};
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::models::blinn_phong::cos_theta_h;
use crate::models::ward::{COS_PRODUCT_MIN, GRAZING_REACH};
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The parameter table.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::coefficient("rho_d", "diffuse albedo (Rd)"),
    ParamSpec::coefficient("rho_s", "specular scale"),
    ParamSpec::log_shape(
        "n",
        (1.0, 1e8),
        false,
        (1.0, 1e6),
        "exponent, shared by all channels",
    ),
    ParamSpec::with(
        "f0",
        Role::Mix,
        (0.0, 1.0),
        false,
        "Schlick's normal-incidence reflectance (Rs)",
    ),
    ParamSpec::choice(
        "diffuse",
        &["lambert", "coupled"],
        "diffuse term: ρd/π, or the paper's coupled term (eval only)",
    ),
];

const N: &ParamSpec = &PARAMS[2];
const F0: &ParamSpec = &PARAMS[3];

/// The diffuse term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Diffuse {
    /// ρd/π.
    #[default]
    Lambert,
    /// Ashikhmin & Shirley's coupled term (eq. 5).
    Coupled,
}

impl Diffuse {
    /// The name used in parameters and reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Diffuse::Lambert => "lambert",
            Diffuse::Coupled => "coupled",
        }
    }
}

fn parse_diffuse(w: &str) -> Option<Diffuse> {
    match w {
        "lambert" => Some(Diffuse::Lambert),
        "coupled" => Some(Diffuse::Coupled),
        _ => None,
    }
}

/// The coupled diffuse term of Ashikhmin & Shirley 2000 (eq. 5) per unit
/// ρd: 28/(23π)·(1 − F0)·(1 − (1 − cos θi/2)⁵)·(1 − (1 − cos θv/2)⁵).
#[inline]
#[must_use]
pub fn coupled_diffuse(f0: f64, cos_i: f64, cos_v: f64) -> f64 {
    let g = |c: f64| 1.0 - (1.0 - 0.5 * c).powi(5);
    28.0 / (23.0 * PI) * (1.0 - f0) * g(cos_i) * g(cos_v)
}

/// The isotropic Ashikhmin–Shirley BRDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AsParams")]
pub struct AshikhminShirley {
    rho_d: Spectrum,
    rho_s: Spectrum,
    n: f64,
    f0: Spectrum,
    #[serde(default)]
    diffuse: Diffuse,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AsParams {
    rho_d: Spectrum,
    rho_s: Spectrum,
    n: f64,
    f0: Spectrum,
    #[serde(default)]
    diffuse: Diffuse,
}

impl TryFrom<AsParams> for AshikhminShirley {
    type Error = Error;
    fn try_from(p: AsParams) -> Result<Self> {
        AshikhminShirley::new(p.rho_d, p.rho_s, p.n, p.f0, p.diffuse)
    }
}

impl AshikhminShirley {
    /// An Ashikhmin–Shirley BRDF; ρd, ρs, F0 ∈ [0, 1], n ∈ [1, 10⁸].
    ///
    /// ```
    /// # use brdfkit::models::{AshikhminShirley, ashikhmin_shirley::Diffuse};
    /// # use brdfkit::Brdf;
    /// let m = AshikhminShirley::new(0.0.into(), 1.0.into(), 10.0, 0.5.into(), Diffuse::Lambert).unwrap();
    /// // ωi = ωv = n: cos θh = ωi·ĥ = 1, F = F0: R = (n + 1)/(8π)·F0
    /// let r = m.eval(550.0, 0.0, 0.0, 0.0, 0.0);
    /// assert!((r - 11.0 / (8.0 * std::f64::consts::PI) * 0.5).abs() < 1e-14);
    /// ```
    pub fn new(
        rho_d: Spectrum,
        rho_s: Spectrum,
        n: f64,
        f0: Spectrum,
        diffuse: Diffuse,
    ) -> Result<Self> {
        PARAMS[0].check_spectrum(&rho_d)?;
        PARAMS[1].check_spectrum(&rho_s)?;
        N.check(n)?;
        F0.check_spectrum(&f0)?;
        Ok(AshikhminShirley {
            rho_d,
            rho_s,
            n,
            f0,
            diffuse,
        })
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
    /// Exponent n.
    #[must_use]
    pub fn n(&self) -> f64 {
        self.n
    }
    /// Schlick's F0.
    #[must_use]
    pub fn f0(&self) -> &Spectrum {
        &self.f0
    }
    /// The diffuse term.
    #[must_use]
    pub fn diffuse(&self) -> Diffuse {
        self.diffuse
    }
}

/// The options of the model: the diffuse term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AsOptions {
    /// The diffuse term.
    pub diffuse: Diffuse,
}

/// Per-pair geometry of the lobe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsGeom {
    /// ln cos θh (−∞ for a pair the lobe cannot reach).
    ln_ch: f64,
    /// Schlick's (1 − ωi·ĥ)⁵.
    fr: f64,
    /// 1/((ωi·ĥ)·max(cos θi, cos θv)), the product floored.
    inv_denom: f64,
}

impl Default for AsGeom {
    fn default() -> Self {
        AsGeom {
            ln_ch: f64::NEG_INFINITY,
            fr: 0.0,
            inv_denom: 0.0,
        }
    }
}

/// n and (n + 1)/(8π).
#[derive(Debug, Clone, Copy)]
pub struct AsPrepared {
    n: f64,
    norm: f64,
}

impl FitModel for AshikhminShirley {
    type Options = AsOptions;
    type Geom = AsGeom;
    type Prepared = AsPrepared;
    const NAME: &'static str = "ashikhmin-shirley";
    const PARAMS: &'static [ParamSpec] = PARAMS;

    fn options(fixed: &Fixed) -> Result<AsOptions> {
        Ok(AsOptions {
            diffuse: fixed.option(PARAMS, "diffuse", parse_diffuse)?,
        })
    }

    /// Refuses `diffuse=coupled`: its diffuse basis is not ρd/π.
    fn candidates(fixed: &Fixed) -> Result<Vec<AsOptions>> {
        let o = <Self as FitModel>::options(fixed)?;
        if o.diffuse == Diffuse::Coupled {
            return Err(Error::param(
                "diffuse",
                "diffuse=coupled cannot be fitted: its diffuse term 28ρd/(23π)·(1 − F0)·… \
                 depends on F0 and the angles, not the form ρd/π + ρs·lobe the fitter \
                 solves (fit with diffuse=lambert; coupled is for eval)",
            ));
        }
        Ok(vec![o])
    }

    fn options_text(o: &AsOptions) -> String {
        format!("diffuse={}", o.diffuse.name())
    }

    fn mixes(_: &AsOptions) -> bool {
        true
    }

    #[inline(always)]
    fn geom(_: &AsOptions, wi: DVec3, wv: DVec3) -> AsGeom {
        let s = wi + wv;
        // ωi·ĥ = |ωi + ωv|/2 for unit directions
        let i_h = (0.5 * s.length()).clamp(0.0, 1.0);
        let denom = (i_h * wi.z.max(wv.z)).max(COS_PRODUCT_MIN);
        AsGeom {
            ln_ch: crate::fastmath::ln(cos_theta_h(wi, wv)),
            fr: (1.0 - i_h).powi(5),
            inv_denom: 1.0 / denom,
        }
    }

    #[inline(always)]
    fn prepare(_: &AsOptions, shape: &[f64]) -> AsPrepared {
        let n = shape[0];
        AsPrepared {
            n,
            norm: (n + 1.0) / (8.0 * PI),
        }
    }

    /// [base·(1 − c)⁵, base·(1 − (1 − c)⁵)], base = (n + 1)/(8π)·cosⁿθh/denom.
    #[inline(always)]
    fn lobe(_: &AsOptions, g: &AsGeom, p: &AsPrepared) -> [f64; 2] {
        let e = crate::fastmath::exp(p.n * g.ln_ch);
        if e == 0.0 {
            return [0.0, 0.0];
        }
        let base = p.norm * e * g.inv_denom;
        [base * g.fr, base * (1.0 - g.fr)]
    }

    /// ∂/∂ln n of (n + 1)·cⁿ·k = n (1/(n + 1) + ln c)·lobe.
    #[inline(always)]
    fn lobe_grad(o: &AsOptions, g: &AsGeom, shape: &[f64], grad: &mut [[f64; 2]]) -> [f64; 2] {
        let p = Self::prepare(o, shape);
        let v = Self::lobe(o, g, &p);
        if v[0] == 0.0 && v[1] == 0.0 {
            grad[0] = [0.0, 0.0];
            return v;
        }
        let d = p.n * (1.0 / (p.n + 1.0) + g.ln_ch);
        grad[0] = [v[0] * d, v[1] * d];
        v
    }

    /// [`GRAZING_REACH`]·(−ln cos θh) (the denominator is floored as
    /// Ward's; see there).
    fn reach(_: &AsOptions, g: &AsGeom) -> f64 {
        if g.inv_denom == 0.0 || g.ln_ch == f64::NEG_INFINITY {
            f64::INFINITY
        } else {
            -GRAZING_REACH * g.ln_ch.min(0.0)
        }
    }

    fn sharpness(_: &AsOptions, shape: &[f64]) -> f64 {
        shape[0]
    }

    fn assemble(
        o: &AsOptions,
        rho_d: Spectrum,
        rho_s: Spectrum,
        shape: &[f64],
        mix: Option<Spectrum>,
    ) -> Result<Self> {
        AshikhminShirley::new(
            rho_d,
            rho_s,
            shape[0],
            mix.unwrap_or(Spectrum::Constant(0.0)),
            o.diffuse,
        )
    }

    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        vec![
            ("rho_d", ModelValue::Spectrum(self.rho_d.clone())),
            ("rho_s", ModelValue::Spectrum(self.rho_s.clone())),
            ("n", ModelValue::Number(self.n)),
            ("f0", ModelValue::Spectrum(self.f0.clone())),
            ("diffuse", ModelValue::Word(self.diffuse.name())),
        ]
    }
}

impl AshikhminShirley {
    /// R at one pair for coefficients at one wavelength: the lobe through
    /// [`eval_pair`], the coupled diffuse term added when chosen.
    #[inline]
    fn eval_at(&self, p: &AsPrepared, kd: f64, ks: f64, f0: f64, wi: DVec3, wv: DVec3) -> f64 {
        let o = AsOptions {
            diffuse: self.diffuse,
        };
        match self.diffuse {
            Diffuse::Lambert => eval_pair::<Self>(&o, p, kd, ks, f0, wi, wv),
            Diffuse::Coupled => {
                if !(wi.z > 0.0 && wv.z > 0.0) {
                    return 0.0;
                }
                eval_pair::<Self>(&o, p, 0.0, ks, f0, wi, wv) + kd * coupled_diffuse(f0, wi.z, wv.z)
            }
        }
    }
}

impl Brdf for AshikhminShirley {
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        let p = <Self as FitModel>::prepare(
            &AsOptions {
                diffuse: self.diffuse,
            },
            &[self.n],
        );
        self.eval_at(
            &p,
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            self.f0.at(lambda_nm),
            wi,
            wv,
        )
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = pairs.len().min(out.len());
        let p = <Self as FitModel>::prepare(
            &AsOptions {
                diffuse: self.diffuse,
            },
            &[self.n],
        );
        let (kd, ks, f0) = (
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            self.f0.at(lambda_nm),
        );
        for (k, v) in out.iter_mut().enumerate().take(n) {
            *v = self.eval_at(&p, kd, ks, f0, pairs.wi(k), pairs.wv(k));
        }
    }
}
