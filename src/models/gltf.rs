//! The glTF 2.0 metallic-roughness BRDF (glTF 2.0 specification, appendix B
//! "BRDF implementation"), with the `KHR_materials_ior` and
//! `KHR_materials_specular` extensions (white `specularColorFactor`).
//!
//! With c the base colour, m the metallic factor, α = roughness²,
//! x = (1 − |ωv·ĥ|)⁵ and S = D·V the specular BRDF of appendix B.3.2
//! (GGX D = α²/(π ((n·h)²(α² − 1) + 1)²), V = G/(4 |n·l| |n·v|)):
//!
//! - `metal_brdf = S · (c + (1 − c)·x)` (conductor Fresnel, F0 = c; B.3.3),
//! - `dielectric_brdf = (1 − w·F)·c/π + w·F·S` with F = f0 + (1 − f0)·x,
//!   f0 = ((ior − 1)/(ior + 1))² (0.04 for the default ior 1.5;
//!   `KHR_materials_ior`), w the `KHR_materials_specular` specularFactor (1
//!   without the extension: then this is appendix B's
//!   `mix(diffuse_brdf, specular_brdf, F)`; with a white specularColorFactor
//!   the extension's `max_value(F)` is F itself),
//! - `material = mix(dielectric_brdf, metal_brdf, m)`.
//!
//! V is the formula the specification writes in B.3.2,
//! V = 1/((|n·l| + √(α² + (1 − α²)(n·l)²)) (|n·v| + √(α² + (1 − α²)(n·v)²))),
//! i.e. separable Smith G1·G1 of GGX (`g=smith`, the default). The glTF Sample
//! Viewer and Filament use the height-correlated form instead
//! (`g=smith-correlated`, 0.5/(n·l √(α² + (1−α²)(n·v)²) + n·v √(α² + (1−α²)(n·l)²))).
//!
//! ## How it fits the fitter's form
//!
//! Collecting the terms per channel, R = A + c·B with two parts that depend
//! only on the geometry and the shape values (roughness, metallic):
//!
//! A = (1 − m)·w·F·S + m·S·x,  B = (1 − m)(1 − w·F)/π + m·S·(1 − x).
//!
//! So the lobe of [`FitModel::lobe`] is [A, B], the base colour is the mix
//! parameter t, and a glTF material is the fitter's
//! R = ρd/π + ρs·(A + t·B) **with ρd = 0 and ρs = 1**. The table therefore
//! carries two parameters that are not glTF's: `rho_d` (an extra Lambertian
//! term; 0 in a glTF material, the default) and `rho_s` (a per-channel scale
//! of the whole BRDF; 1 in a glTF material, the default). What the fitter fits:
//!
//! - `fit --model gltf --fix rho_d=0,rho_s=1` fits a glTF material exactly,
//!   with roughness and metallic searched (metallic is a linear shape
//!   parameter in [0, 1]) and one base colour shared by the channels (the
//!   fitter fits a mix value shared by the channels) — a grey base colour;
//! - a coloured base colour is fitted exactly when it is fixed
//!   (`--fix base_color=r:g:b`), or by alternating the two:
//!   [`crate::export::refit`] does this for `export --refit`;
//! - without those fixes the fitter fits the larger family
//!   ρd/π + ρs·(A + t·B), which is not a glTF material unless ρd = 0 and
//!   ρs = 1; its export is approximate (and says by how much).
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `base_color` | spectrum | [0, 1] | baseColorFactor (linear) |
//! | `roughness` | scalar | (0, 1] | roughnessFactor; α = roughness² |
//! | `metallic` | scalar | [0, 1] | metallicFactor |
//! | `ior` | scalar | [1, 10] | KHR_materials_ior (default 1.5) |
//! | `specular` | scalar | [0, 1] | KHR_materials_specular specularFactor (default 1) |
//! | `rho_d` | spectrum | [0, 1] | not glTF: extra Lambertian ρd/π (default 0) |
//! | `rho_s` | spectrum | [0, 1] | not glTF: scale of the glTF BRDF (default 1) |
//! | `g` | `smith` \| `smith-correlated` | | V term (default: the specification's) |
//!
//! α is clamped to ≥ 10⁻⁷ in evaluation. Reciprocal.

use crate::bases::{eval_pair, FitModel, Fixed, ModelValue, ParamSpec, Role};
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::microfacet::{DShape, Distribution, HalfGeom, Masking};
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Smallest α = roughness² used in evaluation.
pub const ALPHA_MIN: f64 = 1e-7;

/// The parameter table (shape rows: roughness, then metallic).
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::coefficient(
        "rho_d",
        "not glTF: an extra Lambertian term ρd/π (0 in a glTF material)",
    ),
    ParamSpec::coefficient(
        "rho_s",
        "not glTF: a per-channel scale of the glTF BRDF (1 in a glTF material)",
    ),
    ParamSpec::log_shape(
        "roughness",
        (0.0, 1.0),
        true,
        (0.01, 1.0),
        "roughnessFactor; α = roughness²",
    ),
    ParamSpec::with("metallic", Role::Shape, (0.0, 1.0), false, "metallicFactor"),
    ParamSpec::with(
        "base_color",
        Role::Mix,
        (0.0, 1.0),
        false,
        "baseColorFactor (linear RGB)",
    ),
    ParamSpec::with(
        "ior",
        Role::Constant,
        (1.0, 10.0),
        false,
        "KHR_materials_ior: index of refraction of the dielectric (1.5)",
    ),
    ParamSpec::with(
        "specular",
        Role::Constant,
        (0.0, 1.0),
        false,
        "KHR_materials_specular: specularFactor of the dielectric (1)",
    ),
    ParamSpec::choice(
        "g",
        &["smith", "smith-correlated"],
        "V term: the specification's separable form, or height-correlated",
    ),
];

const IOR: &ParamSpec = &PARAMS[5];
const SPECULAR: &ParamSpec = &PARAMS[6];

/// The default index of refraction (glTF core: F0 = 0.04).
pub const DEFAULT_IOR: f64 = 1.5;

/// The glTF 2.0 metallic-roughness BRDF (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GltfParams", into = "GltfParams")]
pub struct Gltf {
    base_color: Spectrum,
    roughness: f64,
    metallic: f64,
    ior: f64,
    specular: f64,
    rho_d: Spectrum,
    rho_s: Spectrum,
    g: Masking,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GltfParams {
    base_color: Spectrum,
    roughness: f64,
    metallic: f64,
    #[serde(default = "default_ior")]
    ior: f64,
    #[serde(default = "one")]
    specular: f64,
    #[serde(default = "zero_spectrum")]
    rho_d: Spectrum,
    #[serde(default = "one_spectrum")]
    rho_s: Spectrum,
    #[serde(default = "default_g")]
    g: String,
}

fn default_ior() -> f64 {
    DEFAULT_IOR
}
fn one() -> f64 {
    1.0
}
fn zero_spectrum() -> Spectrum {
    Spectrum::Constant(0.0)
}
fn one_spectrum() -> Spectrum {
    Spectrum::Constant(1.0)
}
fn default_g() -> String {
    "smith".into()
}

impl TryFrom<GltfParams> for Gltf {
    type Error = Error;
    fn try_from(p: GltfParams) -> Result<Self> {
        let g = parse_g(&p.g).ok_or_else(|| {
            Error::param(
                "g",
                format!("`{}` is not one of smith|smith-correlated", p.g),
            )
        })?;
        Gltf::new(p.base_color, p.roughness, p.metallic)?
            .with_ior(p.ior)?
            .with_specular(p.specular)?
            .with_extra(p.rho_d, p.rho_s)?
            .with_masking(g)
    }
}

impl From<Gltf> for GltfParams {
    fn from(m: Gltf) -> Self {
        GltfParams {
            base_color: m.base_color,
            roughness: m.roughness,
            metallic: m.metallic,
            ior: m.ior,
            specular: m.specular,
            rho_d: m.rho_d,
            rho_s: m.rho_s,
            g: m.g.name().to_string(),
        }
    }
}

fn parse_g(w: &str) -> Option<Masking> {
    match w {
        "smith" => Some(Masking::Smith),
        "smith-correlated" => Some(Masking::SmithCorrelated),
        _ => None,
    }
}

/// Dielectric normal reflectance ((ior − 1)/(ior + 1))².
#[inline]
#[must_use]
pub fn ior_to_f0(ior: f64) -> f64 {
    let r = (ior - 1.0) / (ior + 1.0);
    r * r
}

impl Gltf {
    /// A core glTF material (ior 1.5, specular 1, the specification's V).
    pub fn new(base_color: Spectrum, roughness: f64, metallic: f64) -> Result<Self> {
        PARAMS[4].check_spectrum(&base_color)?;
        PARAMS[2].check(roughness)?;
        PARAMS[3].check(metallic)?;
        Ok(Gltf {
            base_color,
            roughness,
            metallic,
            ior: DEFAULT_IOR,
            specular: 1.0,
            rho_d: Spectrum::Constant(0.0),
            rho_s: Spectrum::Constant(1.0),
            g: Masking::Smith,
        })
    }

    /// With `KHR_materials_ior`'s ior.
    pub fn with_ior(mut self, ior: f64) -> Result<Self> {
        self.ior = IOR.check(ior)?;
        Ok(self)
    }

    /// With `KHR_materials_specular`'s specularFactor.
    pub fn with_specular(mut self, specular: f64) -> Result<Self> {
        self.specular = SPECULAR.check(specular)?;
        Ok(self)
    }

    /// With the terms that are not glTF's (ρd = 0, ρs = 1 in a glTF material).
    pub fn with_extra(mut self, rho_d: Spectrum, rho_s: Spectrum) -> Result<Self> {
        PARAMS[0].check_spectrum(&rho_d)?;
        PARAMS[1].check_spectrum(&rho_s)?;
        self.rho_d = rho_d;
        self.rho_s = rho_s;
        Ok(self)
    }

    /// With the V term (`Smith`: the specification's; `SmithCorrelated`).
    pub fn with_masking(mut self, g: Masking) -> Result<Self> {
        if g == Masking::Vcavity {
            return Err(Error::param("g", "not one of smith|smith-correlated"));
        }
        self.g = g;
        Ok(self)
    }

    /// baseColorFactor.
    #[must_use]
    pub fn base_color(&self) -> &Spectrum {
        &self.base_color
    }
    /// roughnessFactor.
    #[must_use]
    pub fn roughness(&self) -> f64 {
        self.roughness
    }
    /// metallicFactor.
    #[must_use]
    pub fn metallic(&self) -> f64 {
        self.metallic
    }
    /// KHR_materials_ior's ior.
    #[must_use]
    pub fn ior(&self) -> f64 {
        self.ior
    }
    /// KHR_materials_specular's specularFactor.
    #[must_use]
    pub fn specular(&self) -> f64 {
        self.specular
    }
    /// The extra Lambertian coefficient (not glTF).
    #[must_use]
    pub fn rho_d(&self) -> &Spectrum {
        &self.rho_d
    }
    /// The per-channel scale (not glTF).
    #[must_use]
    pub fn rho_s(&self) -> &Spectrum {
        &self.rho_s
    }
    /// The V term.
    #[must_use]
    pub fn masking(&self) -> Masking {
        self.g
    }
    /// True when the material is a glTF material: ρd = 0 and ρs = 1.
    #[must_use]
    pub fn is_pure(&self) -> bool {
        self.rho_d.values().iter().all(|&v| v == 0.0)
            && self.rho_s.values().iter().all(|&v| v == 1.0)
    }

    fn opts(&self) -> GltfOptions {
        GltfOptions {
            g: self.g,
            ior: self.ior,
            specular: self.specular,
        }
    }
}

/// The options of a glTF fit: the V term and the extension constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfOptions {
    /// V term.
    pub g: Masking,
    /// KHR_materials_ior.
    pub ior: f64,
    /// KHR_materials_specular specularFactor.
    pub specular: f64,
}

/// Per-pair geometry.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GltfGeom {
    h: HalfGeom,
    cos_i: f64,
    cos_v: f64,
    v_h: f64,
    /// (1 − |ωv·ĥ|)⁵.
    x5: f64,
    /// false for the default geometry (below the horizon).
    valid: bool,
}

/// Per-shape constants.
#[derive(Debug, Clone, Copy)]
pub struct GltfPrepared {
    alpha: f64,
    ds: DShape,
    metallic: f64,
    f0: f64,
    w: f64,
}

/// S = D·V of appendix B.3.2 at a pair (capped at `f64::MAX`).
#[inline(always)]
fn specular(o: &GltfOptions, g: &GltfGeom, p: &GltfPrepared) -> f64 {
    let d = p.ds.eval(&g.h);
    if d == 0.0 {
        return 0.0;
    }
    let v = o.g.g_over_4cos(
        Distribution::Ggx,
        p.alpha,
        g.cos_i,
        g.cos_v,
        g.h.cos_h,
        g.v_h,
    );
    (d * v).min(f64::MAX)
}

/// A channel-independent constant, or its default.
fn constant(fixed: &Fixed, spec: &ParamSpec, default: f64) -> Result<f64> {
    match fixed.spectrum(spec.name) {
        None => Ok(default),
        Some(Spectrum::Constant(v)) => Ok(*v),
        Some(_) => Err(Error::param(
            spec.name,
            "a glTF extension factor is one number",
        )),
    }
}

impl FitModel for Gltf {
    type Options = GltfOptions;
    type Geom = GltfGeom;
    type Prepared = GltfPrepared;
    const NAME: &'static str = "gltf";
    const PARAMS: &'static [ParamSpec] = PARAMS;

    fn options(fixed: &Fixed) -> Result<GltfOptions> {
        Ok(GltfOptions {
            g: fixed.option(PARAMS, "g", parse_g)?,
            ior: constant(fixed, IOR, DEFAULT_IOR)?,
            specular: constant(fixed, SPECULAR, 1.0)?,
        })
    }

    fn options_text(o: &GltfOptions) -> String {
        format!("g={},ior={},specular={}", o.g.name(), o.ior, o.specular)
    }

    fn mixes(_: &GltfOptions) -> bool {
        true
    }

    #[inline]
    fn geom(_: &GltfOptions, wi: DVec3, wv: DVec3) -> GltfGeom {
        // both z > 0 (the caller's contract), so the sum is not 0
        let h = crate::geometry::unit_half(wi, wv);
        let v_h = wv.dot(h).abs().min(1.0);
        GltfGeom {
            h: HalfGeom::new(h.z),
            cos_i: wi.z,
            cos_v: wv.z,
            v_h,
            x5: (1.0 - v_h).powi(5),
            valid: true,
        }
    }

    #[inline]
    fn prepare(o: &GltfOptions, shape: &[f64]) -> GltfPrepared {
        let alpha = (shape[0] * shape[0]).max(ALPHA_MIN);
        GltfPrepared {
            alpha,
            ds: DShape::new(Distribution::Ggx, alpha),
            metallic: shape[1],
            f0: ior_to_f0(o.ior).min(1.0),
            w: o.specular,
        }
    }

    /// [A, B] of the module docs: R = A + c·B.
    #[inline]
    fn lobe(o: &GltfOptions, g: &GltfGeom, p: &GltfPrepared) -> [f64; 2] {
        if !g.valid {
            return [0.0, 0.0];
        }
        let s = specular(o, g, p);
        let m = p.metallic;
        let f = p.f0 + (1.0 - p.f0) * g.x5;
        let a = (1.0 - m) * p.w * f * s + m * s * g.x5;
        let b = (1.0 - m) * (1.0 - p.w * f) * crate::geometry::INV_PI + m * s * (1.0 - g.x5);
        [a, b]
    }

    /// Analytic: with S = D·V (α = roughness², so d ln α = 2 d ln roughness),
    /// ∂S/∂ln r = 2 S (d ln D/d ln α + d ln V/d ln α) and A, B affine in m.
    fn lobe_grad(o: &GltfOptions, g: &GltfGeom, shape: &[f64], grad: &mut [[f64; 2]]) -> [f64; 2] {
        let p = Self::prepare(o, shape);
        let v = Self::lobe(o, g, &p);
        if !g.valid {
            grad[0] = [0.0, 0.0];
            grad[1] = [0.0, 0.0];
            return v;
        }
        let s = specular(o, g, &p);
        let (m, f) = (p.metallic, p.f0 + (1.0 - p.f0) * g.x5);
        // α is clamped below: there it does not move with the roughness
        let ds_du = if shape[0] * shape[0] < ALPHA_MIN || s == 0.0 {
            0.0
        } else {
            let dl = p.ds.dlog_dlogm(&g.h)
                + o.g.dlog_dlogm(Distribution::Ggx, p.alpha, g.cos_i, g.cos_v);
            2.0 * s * dl
        };
        grad[0] = [
            ((1.0 - m) * p.w * f + m * g.x5) * ds_du,
            m * (1.0 - g.x5) * ds_du,
        ];
        grad[1] = [
            -p.w * f * s + s * g.x5,
            -(1.0 - p.w * f) * crate::geometry::INV_PI + s * (1.0 - g.x5),
        ];
        v
    }

    fn assemble(
        o: &GltfOptions,
        rho_d: Spectrum,
        rho_s: Spectrum,
        shape: &[f64],
        mix: Option<Spectrum>,
    ) -> Result<Self> {
        Gltf::new(
            mix.unwrap_or(Spectrum::Constant(0.0)),
            shape[0].min(1.0),
            shape[1].clamp(0.0, 1.0),
        )?
        .with_ior(o.ior)?
        .with_specular(o.specular)?
        .with_extra(rho_d, rho_s)?
        .with_masking(o.g)
    }

    /// Defaults: ρd = 0, ρs = 1 (a glTF material), ior 1.5, specular 1.
    fn from_fixed(fixed: &Fixed) -> Result<Self> {
        let o = <Gltf as FitModel>::options(fixed)?;
        let number = |name: &str| {
            fixed
                .number(name)
                .ok_or_else(|| Error::param(name, "missing"))
        };
        let base = fixed
            .spectrum("base_color")
            .cloned()
            .ok_or_else(|| Error::param("base_color", "missing"))?;
        let rho_d = fixed
            .spectrum("rho_d")
            .cloned()
            .unwrap_or(Spectrum::Constant(0.0));
        let rho_s = fixed
            .spectrum("rho_s")
            .cloned()
            .unwrap_or(Spectrum::Constant(1.0));
        Gltf::new(base, number("roughness")?, number("metallic")?)?
            .with_ior(o.ior)?
            .with_specular(o.specular)?
            .with_extra(rho_d, rho_s)?
            .with_masking(o.g)
    }

    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        vec![
            ("rho_d", ModelValue::Spectrum(self.rho_d.clone())),
            ("rho_s", ModelValue::Spectrum(self.rho_s.clone())),
            ("roughness", ModelValue::Number(self.roughness)),
            ("metallic", ModelValue::Number(self.metallic)),
            ("base_color", ModelValue::Spectrum(self.base_color.clone())),
            ("ior", ModelValue::Spectrum(Spectrum::Constant(self.ior))),
            (
                "specular",
                ModelValue::Spectrum(Spectrum::Constant(self.specular)),
            ),
            ("g", ModelValue::Word(self.g.name())),
        ]
    }
}

impl Brdf for Gltf {
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        let o = self.opts();
        let p = <Gltf as FitModel>::prepare(&o, &[self.roughness, self.metallic]);
        eval_pair::<Gltf>(
            &o,
            &p,
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            self.base_color.at(lambda_nm),
            wi,
            wv,
        )
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = pairs.len().min(out.len());
        let o = self.opts();
        let p = <Gltf as FitModel>::prepare(&o, &[self.roughness, self.metallic]);
        let (kd, ks, c) = (
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            self.base_color.at(lambda_nm),
        );
        for (k, v) in out.iter_mut().enumerate().take(n) {
            *v = eval_pair::<Gltf>(&o, &p, kd, ks, c, pairs.wi(k), pairs.wv(k));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn normal_incidence_closed_form() {
        // ωi = ωv = n: h = n, x = 0, D = 1/(π α²), V = 1/(2·2) = 1/4 (α-free
        // at cos = 1), so S = 1/(4π α²); dielectric: (1 − 0.04) c/π + 0.04 S.
        let (c, r) = (0.5, 0.4);
        let a = r * r;
        let s = 1.0 / (4.0 * PI * a * a);
        let m = Gltf::new(c.into(), r, 0.0).unwrap();
        let want = 0.96 * c / PI + 0.04 * s;
        let got = m.eval(550.0, 0.0, 0.0, 0.0, 0.0);
        assert!((got - want).abs() < 1e-13 * want, "{got} vs {want}");
        let metal = Gltf::new(c.into(), r, 1.0).unwrap();
        let got = metal.eval(550.0, 0.0, 0.0, 0.0, 0.0);
        assert!((got - c * s).abs() < 1e-13 * c * s, "{got}");
    }

    #[test]
    fn ranges_are_checked() {
        assert!(Gltf::new(0.5.into(), 0.0, 0.0).is_err());
        assert!(Gltf::new(0.5.into(), 0.5, 1.5).is_err());
        assert!(Gltf::new(1.5.into(), 0.5, 0.5).is_err());
        assert!(Gltf::new(0.5.into(), 0.5, 0.5)
            .unwrap()
            .with_ior(0.5)
            .is_err());
    }
}
