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
//! | `m` | scalar | [10⁻⁷, 10] | roughness: RMS slope (Beckmann) or α (GGX); below 10⁻⁷ an error |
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

use crate::bases::{eval_pair, FitModel, Fixed, ModelValue, ParamSpec, Role};
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::fresnel::{self, FresnelKind};
use crate::microfacet::{DShape, Distribution, HalfGeom, Masking};
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Smallest accepted roughness (a smaller m is an error naming `m`, not a
/// silent clamp).
pub const M_MIN: f64 = 1e-7;

/// The parameter table.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::coefficient("rho_d", "diffuse albedo"),
    ParamSpec::coefficient("rho_s", "specular scale"),
    ParamSpec::log_shape(
        "m",
        (M_MIN, 10.0),
        false,
        (1e-3, 1.5),
        "roughness: RMS slope (Beckmann) or α (GGX), shared by all channels",
    ),
    ParamSpec::with(
        "f0",
        Role::Mix,
        (0.0, 1.0),
        false,
        "Schlick's normal-incidence reflectance",
    ),
    ParamSpec::with(
        "eta",
        Role::Constant,
        (1e-6, 1e3),
        false,
        "real index (dielectric, conductor)",
    ),
    ParamSpec::with(
        "k",
        Role::Constant,
        (0.0, 1e3),
        false,
        "extinction coefficient (conductor)",
    ),
    ParamSpec::choice("d", &["beckmann", "ggx"], "microfacet distribution"),
    ParamSpec::choice(
        "g",
        &["vcavity", "smith", "smith-correlated"],
        "masking–shadowing term",
    ),
    ParamSpec::choice(
        "fresnel",
        &["schlick", "dielectric", "conductor"],
        "Fresnel term",
    ),
];

const M: &ParamSpec = &PARAMS[2];
const F0: &ParamSpec = &PARAMS[3];
const ETA: &ParamSpec = &PARAMS[4];
const K: &ParamSpec = &PARAMS[5];

/// The Fresnel term with its coefficients: a wrong combination (a Schlick
/// term with an η) cannot be built.
#[derive(Debug, Clone, PartialEq)]
pub enum Fresnel {
    /// Schlick's approximation with F0.
    Schlick(Spectrum),
    /// Exact dielectric with η.
    Dielectric(Spectrum),
    /// Exact conductor with η and k.
    Conductor(Spectrum, Spectrum),
}

impl Fresnel {
    /// The kind.
    #[must_use]
    pub fn kind(&self) -> FresnelKind {
        match self {
            Fresnel::Schlick(_) => FresnelKind::Schlick,
            Fresnel::Dielectric(_) => FresnelKind::Dielectric,
            Fresnel::Conductor(..) => FresnelKind::Conductor,
        }
    }

    fn check(&self) -> Result<()> {
        match self {
            Fresnel::Schlick(f0) => F0.check_spectrum(f0),
            Fresnel::Dielectric(eta) => ETA.check_spectrum(eta),
            Fresnel::Conductor(eta, k) => {
                ETA.check_spectrum(eta)?;
                K.check_spectrum(k)
            }
        }
    }

    fn at(&self, lambda_nm: f64) -> (FresnelAt, f64) {
        match self {
            Fresnel::Schlick(f0) => (FresnelAt::Schlick, f0.at(lambda_nm)),
            Fresnel::Dielectric(eta) => (FresnelAt::Dielectric(eta.at(lambda_nm)), 0.0),
            Fresnel::Conductor(eta, k) => (
                FresnelAt::Conductor(eta.at(lambda_nm), k.at(lambda_nm)),
                0.0,
            ),
        }
    }
}

/// The Fresnel term at one wavelength, as the lobe uses it: Schlick's F0 is
/// the mix parameter (F = c⁵ + F0·(1 − c⁵), c = 1 − cos θd), the exact terms
/// carry their constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FresnelAt {
    /// Schlick (F0 mixes the lobe's two parts).
    Schlick,
    /// Exact dielectric with η.
    Dielectric(f64),
    /// Exact conductor with η and k.
    Conductor(f64, f64),
}

/// The Cook–Torrance BRDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "CookTorranceParams", into = "CookTorranceParams")]
pub struct CookTorrance {
    rho_d: Spectrum,
    rho_s: Spectrum,
    m: f64,
    d: Distribution,
    g: Masking,
    fresnel: Fresnel,
}

/// The JSON form: options as words, the Fresnel coefficients by name.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    f0: Option<Spectrum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    eta: Option<Spectrum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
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

impl From<CookTorrance> for CookTorranceParams {
    fn from(c: CookTorrance) -> Self {
        let (f0, eta, k) = match c.fresnel.clone() {
            Fresnel::Schlick(f0) => (Some(f0), None, None),
            Fresnel::Dielectric(eta) => (None, Some(eta), None),
            Fresnel::Conductor(eta, k) => (None, Some(eta), Some(k)),
        };
        CookTorranceParams {
            rho_d: c.rho_d,
            rho_s: c.rho_s,
            m: c.m,
            d: c.d,
            g: c.g,
            fresnel: c.fresnel.kind(),
            f0,
            eta,
            k,
        }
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
        self.with_fresnel(Fresnel::Schlick(f0))
    }

    /// Exact dielectric Fresnel with η.
    pub fn dielectric(self, eta: Spectrum) -> Result<CookTorrance> {
        self.with_fresnel(Fresnel::Dielectric(eta))
    }

    /// Exact conductor Fresnel with η and k.
    pub fn conductor(self, eta: Spectrum, k: Spectrum) -> Result<CookTorrance> {
        self.with_fresnel(Fresnel::Conductor(eta, k))
    }

    /// Completes the model with the Fresnel term `kind` and the parameters it
    /// needs (the others must be `None`): the form of `k=v` lists and JSON.
    pub fn fresnel(
        self,
        kind: FresnelKind,
        f0: Option<Spectrum>,
        eta: Option<Spectrum>,
        k: Option<Spectrum>,
    ) -> Result<CookTorrance> {
        let need = |spec: &ParamSpec, v: Option<Spectrum>| -> Result<Spectrum> {
            v.ok_or_else(|| Error::param(spec.name, format!("required by fresnel={}", kind.name())))
        };
        let forbid = |spec: &ParamSpec, v: &Option<Spectrum>| -> Result<()> {
            match v {
                Some(_) => Err(Error::param(
                    spec.name,
                    format!("not used by fresnel={}", kind.name()),
                )),
                None => Ok(()),
            }
        };
        let fresnel = match kind {
            FresnelKind::Schlick => {
                forbid(ETA, &eta)?;
                forbid(K, &k)?;
                Fresnel::Schlick(need(F0, f0)?)
            }
            FresnelKind::Dielectric => {
                forbid(F0, &f0)?;
                forbid(K, &k)?;
                Fresnel::Dielectric(need(ETA, eta)?)
            }
            FresnelKind::Conductor => {
                forbid(F0, &f0)?;
                let eta = need(ETA, eta)?;
                Fresnel::Conductor(eta, need(K, k)?)
            }
        };
        self.with_fresnel(fresnel)
    }

    fn with_fresnel(self, fresnel: Fresnel) -> Result<CookTorrance> {
        PARAMS[0].check_spectrum(&self.rho_d)?;
        PARAMS[1].check_spectrum(&self.rho_s)?;
        M.check(self.m)?;
        fresnel.check()?;
        Ok(CookTorrance {
            rho_d: self.rho_d,
            rho_s: self.rho_s,
            m: self.m,
            d: self.d,
            g: self.g,
            fresnel,
        })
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
    /// The Fresnel term.
    #[must_use]
    pub fn fresnel(&self) -> &Fresnel {
        &self.fresnel
    }
    /// Fresnel kind.
    #[must_use]
    pub fn fresnel_kind(&self) -> FresnelKind {
        self.fresnel.kind()
    }
    /// Schlick F0, when the Fresnel term is Schlick's.
    #[must_use]
    pub fn f0(&self) -> Option<&Spectrum> {
        match &self.fresnel {
            Fresnel::Schlick(f0) => Some(f0),
            _ => None,
        }
    }
    /// η, for the exact Fresnel terms.
    #[must_use]
    pub fn eta(&self) -> Option<&Spectrum> {
        match &self.fresnel {
            Fresnel::Dielectric(eta) | Fresnel::Conductor(eta, _) => Some(eta),
            Fresnel::Schlick(_) => None,
        }
    }
    /// k, for the conductor Fresnel term.
    #[must_use]
    pub fn k(&self) -> Option<&Spectrum> {
        match &self.fresnel {
            Fresnel::Conductor(_, k) => Some(k),
            _ => None,
        }
    }

    /// The options at one wavelength and the mix value (F0) there.
    fn options_at(&self, lambda_nm: f64) -> (CtOptions, f64) {
        let (fresnel, f0) = self.fresnel.at(lambda_nm);
        (
            CtOptions {
                d: self.d,
                g: self.g,
                fresnel,
            },
            f0,
        )
    }
}

/// The options of a Cook–Torrance fit: D, G and the Fresnel term (an exact
/// term with channel-independent constants).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CtOptions {
    /// Distribution.
    pub d: Distribution,
    /// Masking.
    pub g: Masking,
    /// Fresnel term.
    pub fresnel: FresnelAt,
}

/// Per-pair geometry of the lobe.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CtGeom {
    h: HalfGeom,
    cos_i: f64,
    cos_v: f64,
    /// cos θd = ωv·ĥ.
    v_h: f64,
    /// V-cavity's G/(4 cos θi cos θv), which does not depend on m.
    g4_vcavity: f64,
    /// Schlick's (1 − cos θd)⁵, or the exact F(θd).
    fr: f64,
}

/// The roughness with its distribution constants.
#[derive(Debug, Clone, Copy)]
pub struct CtPrepared {
    m: f64,
    ds: DShape,
}

fn parse_d(w: &str) -> Option<Distribution> {
    match w {
        "beckmann" => Some(Distribution::Beckmann),
        "ggx" => Some(Distribution::Ggx),
        _ => None,
    }
}

fn parse_g(w: &str) -> Option<Masking> {
    match w {
        "vcavity" => Some(Masking::Vcavity),
        "smith" => Some(Masking::Smith),
        "smith-correlated" => Some(Masking::SmithCorrelated),
        _ => None,
    }
}

fn parse_fresnel(w: &str) -> Option<FresnelKind> {
    match w {
        "schlick" => Some(FresnelKind::Schlick),
        "dielectric" => Some(FresnelKind::Dielectric),
        "conductor" => Some(FresnelKind::Conductor),
        _ => None,
    }
}

/// A channel-independent fixed constant.
fn scalar_constant(fixed: &Fixed, spec: &ParamSpec, kind: FresnelKind) -> Result<f64> {
    match fixed.spectrum(spec.name) {
        None => Err(Error::param(
            spec.name,
            format!("fix it to fit with fresnel={}", kind.name()),
        )),
        Some(Spectrum::Constant(v)) => Ok(*v),
        Some(_) => Err(Error::param(
            spec.name,
            "the fitter supports only a channel-independent value here",
        )),
    }
}

impl FitModel for CookTorrance {
    type Options = CtOptions;
    type Geom = CtGeom;
    type Prepared = CtPrepared;
    const NAME: &'static str = "cook-torrance";
    const PARAMS: &'static [ParamSpec] = PARAMS;

    fn options(fixed: &Fixed) -> Result<CtOptions> {
        let kind = fixed.option(PARAMS, "fresnel", parse_fresnel)?;
        let unused = |spec: &ParamSpec| -> Result<()> {
            match fixed.get(spec.name) {
                Some(_) => Err(Error::param(
                    spec.name,
                    format!("not used by fresnel={}", kind.name()),
                )),
                None => Ok(()),
            }
        };
        let fresnel = match kind {
            FresnelKind::Schlick => {
                unused(ETA)?;
                unused(K)?;
                FresnelAt::Schlick
            }
            FresnelKind::Dielectric => {
                unused(F0)?;
                unused(K)?;
                FresnelAt::Dielectric(scalar_constant(fixed, ETA, kind)?)
            }
            FresnelKind::Conductor => {
                unused(F0)?;
                FresnelAt::Conductor(
                    scalar_constant(fixed, ETA, kind)?,
                    scalar_constant(fixed, K, kind)?,
                )
            }
        };
        Ok(CtOptions {
            d: fixed.option(PARAMS, "d", parse_d)?,
            g: fixed.option(PARAMS, "g", parse_g)?,
            fresnel,
        })
    }

    fn mixes(o: &CtOptions) -> bool {
        o.fresnel == FresnelAt::Schlick
    }

    #[inline(always)]
    fn geom(o: &CtOptions, wi: DVec3, wv: DVec3) -> CtGeom {
        // both z > 0 (the caller's contract), so the sum is not 0
        let h = crate::geometry::unit_half(wi, wv);
        let v_h = wv.dot(h).clamp(0.0, 1.0);
        let fr = match o.fresnel {
            FresnelAt::Schlick => (1.0 - v_h).powi(5),
            FresnelAt::Dielectric(eta) => fresnel::dielectric(eta, v_h),
            FresnelAt::Conductor(eta, k) => fresnel::conductor(eta, k, v_h),
        };
        let g4_vcavity = if o.g == Masking::Vcavity {
            Masking::Vcavity.g_over_4cos(o.d, 1.0, wi.z, wv.z, h.z, v_h)
        } else {
            0.0
        };
        CtGeom {
            h: HalfGeom::new(h.z),
            cos_i: wi.z,
            cos_v: wv.z,
            v_h,
            g4_vcavity,
            fr,
        }
    }

    #[inline(always)]
    fn prepare(o: &CtOptions, shape: &[f64]) -> CtPrepared {
        let m = shape[0].max(M_MIN);
        CtPrepared {
            m,
            ds: DShape::new(o.d, m),
        }
    }

    /// D·G/(4 cos θi cos θv) times F = c⁵ + F0(1 − c⁵) (Schlick: the parts
    /// [D·G4·c⁵, D·G4·(1 − c⁵)]) or the exact F; capped at `f64::MAX`
    /// (V-cavity's exact value grows as 1/cos² at a grazing mirror pair).
    #[inline(always)]
    fn lobe(o: &CtOptions, g: &CtGeom, p: &CtPrepared) -> [f64; 2] {
        let d = p.ds.eval(&g.h);
        if d == 0.0 {
            return [0.0, 0.0];
        }
        let g4 = match o.g {
            Masking::Vcavity => g.g4_vcavity,
            smith => smith.g_over_4cos(o.d, p.m, g.cos_i, g.cos_v, g.h.cos_h, g.v_h),
        };
        let dg = (d * g4).min(f64::MAX);
        match o.fresnel {
            FresnelAt::Schlick => [dg * g.fr, dg * (1.0 - g.fr)],
            _ => [dg * g.fr, 0.0],
        }
    }

    /// Analytic in ln m: ∂ln D/∂ln m, plus for the Smith terms
    /// ∂ln(G/(4 cos θi cos θv))/∂ln m ([`Masking::dlog_dlogm`]; V-cavities
    /// do not depend on m). F does not depend on m.
    fn lobe_grad(o: &CtOptions, g: &CtGeom, shape: &[f64], grad: &mut [[f64; 2]]) -> [f64; 2] {
        let p = Self::prepare(o, shape);
        let v = Self::lobe(o, g, &p);
        if shape[0] < M_MIN {
            // clamped: the lobe does not move with m here
            grad[0] = [0.0, 0.0];
            return v;
        }
        // F does not depend on m: d ln lobe = d ln D + d ln (G/4 cos cos)
        let dl = p.ds.dlog_dlogm(&g.h) + o.g.dlog_dlogm(o.d, p.m, g.cos_i, g.cos_v);
        grad[0] = [v[0] * dl, v[1] * dl];
        v
    }

    /// Beckmann: 5/8·tan²θh, so that the reach test (reach/m² > 50) drops a
    /// pair only where exp(−tan²θh/m²) < e^−80 — far below any grazing
    /// factor 1/cos⁴θh ≤ 10¹⁶. GGX's polynomial tail reaches everywhere.
    fn reach(o: &CtOptions, g: &CtGeom) -> f64 {
        let zero = g.h.cos_h <= 0.0
            || (o.g == Masking::Vcavity && g.g4_vcavity == 0.0)
            || (o.d == Distribution::Beckmann && g.h.inv_c4 == 0.0);
        if zero {
            f64::INFINITY
        } else if o.d == Distribution::Beckmann {
            0.625 * g.h.tan2_h
        } else {
            0.0
        }
    }

    fn sharpness(o: &CtOptions, shape: &[f64]) -> f64 {
        match o.d {
            Distribution::Beckmann => 1.0 / (shape[0] * shape[0]),
            Distribution::Ggx => 0.0,
        }
    }

    fn assemble(
        o: &CtOptions,
        rho_d: Spectrum,
        rho_s: Spectrum,
        shape: &[f64],
        mix: Option<Spectrum>,
    ) -> Result<Self> {
        let b = CookTorrance::builder(rho_d, rho_s, shape[0])
            .distribution(o.d)
            .masking(o.g);
        match o.fresnel {
            FresnelAt::Schlick => b.schlick(mix.unwrap_or(Spectrum::Constant(0.0))),
            FresnelAt::Dielectric(eta) => b.dielectric(eta.into()),
            FresnelAt::Conductor(eta, k) => b.conductor(eta.into(), k.into()),
        }
    }

    /// η and k may be spectra in a material (the fitter needs them
    /// channel-independent).
    fn from_fixed(fixed: &Fixed) -> Result<Self> {
        let need = |spec: &ParamSpec| -> Result<Spectrum> {
            fixed
                .spectrum(spec.name)
                .cloned()
                .ok_or_else(|| Error::param(spec.name, "missing"))
        };
        let m = fixed
            .number(M.name)
            .ok_or_else(|| Error::param(M.name, "missing"))?;
        let spec = |s: &ParamSpec| fixed.spectrum(s.name).cloned();
        CookTorrance::builder(need(&PARAMS[0])?, need(&PARAMS[1])?, m)
            .distribution(fixed.option(PARAMS, "d", parse_d)?)
            .masking(fixed.option(PARAMS, "g", parse_g)?)
            .fresnel(
                fixed.option(PARAMS, "fresnel", parse_fresnel)?,
                spec(F0),
                spec(ETA),
                spec(K),
            )
    }

    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        let mut v = vec![
            ("rho_d", ModelValue::Spectrum(self.rho_d.clone())),
            ("rho_s", ModelValue::Spectrum(self.rho_s.clone())),
            ("m", ModelValue::Number(self.m)),
        ];
        match &self.fresnel {
            Fresnel::Schlick(f0) => v.push(("f0", ModelValue::Spectrum(f0.clone()))),
            Fresnel::Dielectric(eta) => v.push(("eta", ModelValue::Spectrum(eta.clone()))),
            Fresnel::Conductor(eta, k) => {
                v.push(("eta", ModelValue::Spectrum(eta.clone())));
                v.push(("k", ModelValue::Spectrum(k.clone())));
            }
        }
        v.push(("d", ModelValue::Word(self.d.name())));
        v.push(("g", ModelValue::Word(self.g.name())));
        v.push(("fresnel", ModelValue::Word(self.fresnel.kind().name())));
        v
    }
}

impl Brdf for CookTorrance {
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        let (o, f0) = self.options_at(lambda_nm);
        let p = <CookTorrance as FitModel>::prepare(&o, &[self.m]);
        eval_pair::<CookTorrance>(
            &o,
            &p,
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            f0,
            wi,
            wv,
        )
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = pairs.len().min(out.len());
        let (o, f0) = self.options_at(lambda_nm);
        let p = <CookTorrance as FitModel>::prepare(&o, &[self.m]);
        let (kd, ks) = (self.rho_d.at(lambda_nm), self.rho_s.at(lambda_nm));
        let out = &mut out[..n];
        // compiled with the wider vector instructions where the CPU has them
        // `eval_pair`'s arithmetic in two loops per chunk of pairs: the
        // geometry (with its branches), then the lobe and the sum. Both
        // stay scalar, but two short loop bodies schedule better than one
        // long one, which spilled registers (default terms: 37 → 42 M
        // pairs/s in `cargo bench --bench models`). A pair below the
        // horizon gives 0 and a zero ρs skips the lobe, as in `eval_pair`.
        crate::simd::wide(
            #[inline(always)]
            move || {
                const CHUNK: usize = 256;
                let mut geo = [CtGeom::default(); CHUNK];
                let mut above = [false; CHUNK];
                let diffuse = kd * crate::geometry::INV_PI;
                for (c, chunk) in out.chunks_mut(CHUNK).enumerate() {
                    let s = c * CHUNK;
                    for i in 0..chunk.len() {
                        let (wi, wv) = (pairs.wi(s + i), pairs.wv(s + i));
                        above[i] = !(wi.z <= 0.0 || wv.z <= 0.0);
                        geo[i] = if above[i] {
                            <CookTorrance as FitModel>::geom(&o, wi, wv)
                        } else {
                            CtGeom::default()
                        };
                    }
                    for (i, v) in chunk.iter_mut().enumerate() {
                        let r = if ks == 0.0 {
                            diffuse
                        } else {
                            let [a, b] = <CookTorrance as FitModel>::lobe(&o, &geo[i], &p);
                            diffuse + ks * (a + f0 * b)
                        };
                        *v = if above[i] { r } else { 0.0 };
                    }
                }
            },
        );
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
