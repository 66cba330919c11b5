//! The Phong reflection model as a BRDF (Phong 1975; the lecture's
//! "Reflected Specular Intensity").
//!
//! R = ρd/π + ρs · N(f) · max(0, cos α)^f
//!
//! with the lobe cosine
//! - `mirror` (default): cos α = r̂·v̂, r = −s + 2 (s·n)/|n|² n the mirror
//!   direction of the light direction s = ωi;
//! - `halfway`: cos α = n̂·ĥ, h = (s + v)/|s + v| — the lecture's cheaper
//!   variant (Blinn 1977);
//!
//! and the normalisation
//! - `energy` (default): N = (f + 2)/(2π) for `mirror` (the lobe's albedo is
//!   exactly 1 at normal incidence: Lewis 1994), (f + 8)/(8π) for `halfway`
//!   (the usual approximation; its lobe albedo at normal incidence is 1.024,
//!   1.075, 1.018, 1.002 for f = 1, 10, 100, 1000);
//! - `none`: N = 1, the lecture's raw lobe ρs·phong^f.
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `rho_d` | spectrum | [0, 1] | diffuse albedo |
//! | `rho_s` | spectrum | [0, 1] | specular coefficient |
//! | `f` | scalar | [1, 10⁸] | specular exponent, shared by all channels ("big highlight 1 ≤ f ≤ 200 small highlight"; measured chrome needs ≈ 10⁵) |
//! | `lobe` | `mirror` \| `halfway` | | lobe cosine |
//! | `norm` | `energy` \| `none` | | normalisation |
//!
//! As written here — a BRDF, without the lecture's cosine `lambert` factor in
//! the specular term — both lobes are symmetric in ωi and ωv, so the model is
//! reciprocal. (The lecture's shading equation, which applies ρs·phong^f to
//! the irradiance without dividing by cos θi, corresponds to a non-reciprocal
//! BRDF; that form lives in the renderer.)
//!
//! Numerics: cos α^f is evaluated as exp(f ln cos α), which underflows to an
//! exact 0 for sharp lobes far from the peak (f = 10⁶), never NaN; cos α is
//! clamped to ≤ 1 against rounding. `eval_batch` uses the vectorisable
//! [`crate::fastmath`] exp and ln (within 4·10⁻¹⁶ of the library functions).

use crate::bases::{eval_pair, geoms_with, FitModel, Fixed, ModelValue, ParamSpec};
use crate::brdf::{Brdf, DirectionPairs, DirectionPairsRef};
use crate::geometry::INV_PI;
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which cosine the specular lobe raises to the power f.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Lobe {
    /// r̂·v̂ with r the mirror direction of ωi.
    #[default]
    Mirror,
    /// n̂·ĥ with h the halfway vector.
    Halfway,
}

impl Lobe {
    /// The name used in parameters and reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Lobe::Mirror => "mirror",
            Lobe::Halfway => "halfway",
        }
    }

    /// The lobe cosine of a pair of unit directions, clamped to [0, 1]; 0
    /// unless both are above the horizon.
    #[inline]
    #[must_use]
    pub fn cosine(self, wi: DVec3, wv: DVec3) -> f64 {
        lobe_cosine(self, wi.x, wi.y, wi.z, wv.x, wv.y, wv.z)
    }
}

/// The lobe cosine from components (see [`Lobe::cosine`]).
#[inline(always)]
fn lobe_cosine(lobe: Lobe, ix: f64, iy: f64, iz: f64, vx: f64, vy: f64, vz: f64) -> f64 {
    let c = match lobe {
        // r = (−ix, −iy, iz) is the seed's mirror direction for n = z.
        Lobe::Mirror => -ix * vx - iy * vy + iz * vz,
        Lobe::Halfway => {
            let (hx, hy, hz) = (ix + vx, iy + vy, iz + vz);
            // hz > 0 where both z > 0, so the length is > 0 there (below
            // the horizon a NaN here is discarded by the select)
            hz / (hx * hx + hy * hy + hz * hz).sqrt()
        }
    };
    // a select, not an early return: the fitter's set-up loop over every
    // pair vectorises only without a branch
    let above = (iz > 0.0) & (vz > 0.0);
    if above {
        c.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// How the specular lobe is normalised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Norm {
    /// (f+2)/(2π) for `mirror`, (f+8)/(8π) for `halfway`.
    #[default]
    Energy,
    /// 1 (the lecture's raw lobe).
    None,
}

impl Norm {
    /// The name used in parameters and reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Norm::Energy => "energy",
            Norm::None => "none",
        }
    }

    /// The factor N(f) and its derivative dN/df for `lobe`.
    #[inline]
    #[must_use]
    pub fn factor(self, lobe: Lobe, f: f64) -> (f64, f64) {
        match (self, lobe) {
            (Norm::None, _) => (1.0, 0.0),
            (Norm::Energy, Lobe::Mirror) => ((f + 2.0) / (2.0 * PI), 1.0 / (2.0 * PI)),
            (Norm::Energy, Lobe::Halfway) => ((f + 8.0) / (8.0 * PI), 1.0 / (8.0 * PI)),
        }
    }
}

/// The Phong BRDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PhongParams")]
pub struct Phong {
    rho_d: Spectrum,
    rho_s: Spectrum,
    f: f64,
    #[serde(default)]
    lobe: Lobe,
    #[serde(default)]
    norm: Norm,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PhongParams {
    rho_d: Spectrum,
    rho_s: Spectrum,
    f: f64,
    #[serde(default)]
    lobe: Lobe,
    #[serde(default)]
    norm: Norm,
}

impl TryFrom<PhongParams> for Phong {
    type Error = Error;
    fn try_from(p: PhongParams) -> Result<Self> {
        Phong::new(p.rho_d, p.rho_s, p.f, p.lobe, p.norm)
    }
}

/// The parameter table.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::coefficient("rho_d", "diffuse albedo"),
    ParamSpec::coefficient("rho_s", "specular coefficient"),
    ParamSpec::log_shape(
        "f",
        (1.0, 1e8),
        false,
        (1.0, 1e6),
        "specular exponent, shared by all channels",
    ),
    ParamSpec::choice("lobe", &["mirror", "halfway"], "lobe cosine: r̂·v̂ or n̂·ĥ"),
    ParamSpec::choice(
        "norm",
        &["energy", "none"],
        "normalisation: (f+2)/(2π) | (f+8)/(8π), or 1",
    ),
];

const F: &ParamSpec = &PARAMS[2];

impl Phong {
    /// A Phong BRDF; ρd, ρs ∈ [0, 1], f ∈ [1, 10⁸] (the table's ranges).
    pub fn new(rho_d: Spectrum, rho_s: Spectrum, f: f64, lobe: Lobe, norm: Norm) -> Result<Self> {
        PARAMS[0].check_spectrum(&rho_d)?;
        PARAMS[1].check_spectrum(&rho_s)?;
        F.check(f)?;
        Ok(Phong {
            rho_d,
            rho_s,
            f,
            lobe,
            norm,
        })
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
    /// Exponent f.
    #[must_use]
    pub fn f(&self) -> f64 {
        self.f
    }
    /// Lobe cosine.
    #[must_use]
    pub fn lobe(&self) -> Lobe {
        self.lobe
    }
    /// Normalisation.
    #[must_use]
    pub fn norm(&self) -> Norm {
        self.norm
    }

    fn options(&self) -> PhongOptions {
        PhongOptions {
            lobe: self.lobe,
            norm: self.norm,
        }
    }
}

/// The options of a Phong fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhongOptions {
    /// The lobe cosine.
    pub lobe: Lobe,
    /// The normalisation.
    pub norm: Norm,
}

/// N(f), dN/df and f, prepared once per exponent.
#[derive(Debug, Clone, Copy)]
pub struct PhongPrepared {
    f: f64,
    n: f64,
    dn: f64,
}

fn parse_lobe(w: &str) -> Option<Lobe> {
    match w {
        "mirror" => Some(Lobe::Mirror),
        "halfway" => Some(Lobe::Halfway),
        _ => None,
    }
}

fn parse_norm(w: &str) -> Option<Norm> {
    match w {
        "energy" => Some(Norm::Energy),
        "none" => Some(Norm::None),
        _ => None,
    }
}

impl FitModel for Phong {
    type Options = PhongOptions;
    /// ln cos α (−∞ where cos α ≤ 0).
    type Geom = f64;
    type Prepared = PhongPrepared;
    const NAME: &'static str = "phong";
    const PARAMS: &'static [ParamSpec] = PARAMS;

    fn options(fixed: &Fixed) -> Result<PhongOptions> {
        Ok(PhongOptions {
            lobe: fixed.option(PARAMS, "lobe", parse_lobe)?,
            norm: fixed.option(PARAMS, "norm", parse_norm)?,
        })
    }

    /// Both lobes when `lobe` is not fixed: the fitter keeps the better.
    fn candidates(fixed: &Fixed) -> Result<Vec<PhongOptions>> {
        let o = <Phong as FitModel>::options(fixed)?;
        if fixed.choice("lobe").is_some() {
            return Ok(vec![o]);
        }
        Ok(vec![
            PhongOptions {
                lobe: Lobe::Mirror,
                ..o
            },
            PhongOptions {
                lobe: Lobe::Halfway,
                ..o
            },
        ])
    }

    fn options_text(o: &PhongOptions) -> String {
        format!("lobe={}", o.lobe.name())
    }

    #[inline(always)]
    fn geom(o: &PhongOptions, wi: DVec3, wv: DVec3) -> f64 {
        crate::fastmath::ln(o.lobe.cosine(wi, wv))
    }

    /// The lobe chosen once, outside the loop (see [`FitModel::geoms`]).
    #[inline(always)]
    fn geoms(o: &PhongOptions, p: &DirectionPairs, start: usize, out: &mut [f64]) {
        #[inline(always)]
        fn with<const MIRROR: bool>(
            o: &PhongOptions,
            p: &DirectionPairs,
            s: usize,
            out: &mut [f64],
        ) {
            let lobe = if MIRROR { Lobe::Mirror } else { Lobe::Halfway };
            let o = PhongOptions { lobe, ..*o };
            geoms_with(
                p,
                s,
                out,
                #[inline(always)]
                |wi, wv| Phong::geom(&o, wi, wv),
            );
        }
        match o.lobe {
            Lobe::Mirror => with::<true>(o, p, start, out),
            Lobe::Halfway => with::<false>(o, p, start, out),
        }
    }

    #[inline(always)]
    fn prepare(o: &PhongOptions, shape: &[f64]) -> PhongPrepared {
        let f = shape[0];
        let (n, dn) = o.norm.factor(o.lobe, f);
        PhongPrepared { f, n, dn }
    }

    /// N(f)·e^(f ln cos α): exactly 0 where cos α ≤ 0 (e^−∞) and where the
    /// exponent underflows.
    #[inline(always)]
    fn lobe(_: &PhongOptions, ln_c: &f64, p: &PhongPrepared) -> [f64; 2] {
        [p.n * crate::fastmath::exp(p.f * ln_c), 0.0]
    }

    /// ∂/∂ln f of N(f)·c^f = f (N' + N ln c) c^f.
    #[inline(always)]
    fn lobe_grad(o: &PhongOptions, ln_c: &f64, shape: &[f64], grad: &mut [[f64; 2]]) -> [f64; 2] {
        let p = Self::prepare(o, shape);
        let e = crate::fastmath::exp(p.f * ln_c);
        // where the lobe underflows (ln c = −∞ included) its derivative is
        // 0 too; a select, not a branch, so that loops over pairs vectorise
        let ln_c = if e == 0.0 { 0.0 } else { *ln_c };
        grad[0] = [p.f * (p.dn + p.n * ln_c) * e, 0.0];
        [p.n * e, 0.0]
    }

    /// −ln cos α: the lobe is c^f = e^(−f·reach).
    fn reach(_: &PhongOptions, ln_c: &f64) -> f64 {
        -ln_c.min(0.0)
    }

    fn sharpness(_: &PhongOptions, shape: &[f64]) -> f64 {
        shape[0]
    }

    fn assemble(
        o: &PhongOptions,
        rho_d: Spectrum,
        rho_s: Spectrum,
        shape: &[f64],
        _mix: Option<Spectrum>,
    ) -> Result<Self> {
        Phong::new(rho_d, rho_s, shape[0], o.lobe, o.norm)
    }

    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        vec![
            ("rho_d", ModelValue::Spectrum(self.rho_d.clone())),
            ("rho_s", ModelValue::Spectrum(self.rho_s.clone())),
            ("f", ModelValue::Number(self.f)),
            ("lobe", ModelValue::Word(self.lobe.name())),
            ("norm", ModelValue::Word(self.norm.name())),
        ]
    }
}

impl Brdf for Phong {
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        let o = self.options();
        let p = <Phong as FitModel>::prepare(&o, &[self.f]);
        eval_pair::<Phong>(
            &o,
            &p,
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            0.0,
            wi,
            wv,
        )
    }

    fn eval_batch(&self, lambda_nm: f64, p: DirectionPairsRef<'_>, out: &mut [f64]) {
        let kd = self.rho_d.at(lambda_nm) * INV_PI;
        let ks = self.rho_s.at(lambda_nm);
        let o = self.options();
        let prep = <Phong as FitModel>::prepare(&o, &[self.f]);
        crate::simd::wide(
            #[inline(always)]
            move || batch(o, prep, kd, ks, p, out),
        );
    }
}

/// The loop of [`Phong::eval_batch`]: the same geometry and lobe as
/// `eval_dir`, from components.
#[inline(always)]
fn batch(
    o: PhongOptions,
    prep: PhongPrepared,
    kd: f64,
    ks: f64,
    p: DirectionPairsRef<'_>,
    out: &mut [f64],
) {
    let n = p.len().min(out.len());
    let (ix, iy, iz) = (&p.wi_x[..n], &p.wi_y[..n], &p.wi_z[..n]);
    let (vx, vy, vz) = (&p.wv_x[..n], &p.wv_y[..n], &p.wv_z[..n]);
    let out = &mut out[..n];
    for k in 0..n {
        let above = iz[k] > 0.0 && vz[k] > 0.0;
        let c = lobe_cosine(o.lobe, ix[k], iy[k], iz[k], vx[k], vy[k], vz[k]);
        let [a, _] = <Phong as FitModel>::lobe(&o, &crate::fastmath::ln(c), &prep);
        let v = if ks == 0.0 { kd } else { kd + ks * a };
        out[k] = if above { v } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::spherical_to_dir;

    fn phong(rd: f64, rs: f64, f: f64, lobe: Lobe, norm: Norm) -> Phong {
        Phong::new(rd.into(), rs.into(), f, lobe, norm).unwrap()
    }

    #[test]
    fn closed_form_values() {
        let t = 60f64.to_radians();
        // Exact mirror at 60°/60°: cos α = 1 → R = ρd/π + ρs (f+2)/(2π).
        let p = phong(0.2, 0.6, 10.0, Lobe::Mirror, Norm::Energy);
        let r = p.eval(550.0, 0.0, t, PI, t);
        assert!(
            (r - (0.2 / PI + 0.6 * 12.0 / (2.0 * PI))).abs() < 1e-12,
            "{r}"
        );
        // Normal incidence, viewer at 60° in-plane: r = n so cos α = cos 60° = 0.5.
        let r = p.eval(550.0, 0.0, 0.0, 0.0, t);
        let expected = 0.2 / PI + 0.6 * 12.0 / (2.0 * PI) * 0.5f64.powi(10);
        assert!((r - expected).abs() < 1e-14, "{r} vs {expected}");
        // Off-specular 60°/60° with φv = φi (retro-reflection): r·v = cos(120°) < 0 → diffuse only.
        let r = p.eval(550.0, 0.0, t, 0.0, t);
        assert!((r - 0.2 / PI).abs() < 1e-15);
        // Halfway lobe, light at 0°, view at 60° in-plane: h at 30°, n·h = cos 30°.
        let q = phong(0.0, 1.0, 4.0, Lobe::Halfway, Norm::None);
        let r = q.eval(550.0, 0.0, 0.0, 0.0, t);
        assert!((r - 30f64.to_radians().cos().powi(4)).abs() < 1e-14, "{r}");
        // Grazing: exactly π/2 is on the horizon → 0; just above is finite.
        assert_eq!(p.eval(550.0, 0.0, PI / 2.0, PI, PI / 2.0), 0.0);
        let g = p.eval(550.0, 0.0, PI / 2.0 - 1e-9, PI, PI / 2.0 - 1e-9);
        assert!((g - (0.2 / PI + 0.6 * 12.0 / (2.0 * PI))).abs() < 1e-9);
    }

    #[test]
    fn batch_matches_scalar() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut pairs = crate::DirectionPairs::default();
        for _ in 0..2000 {
            let a = spherical_to_dir(rng.random_range(0.0..1.7), rng.random_range(0.0..6.3));
            let b = spherical_to_dir(rng.random_range(0.0..1.7), rng.random_range(0.0..6.3));
            pairs.push(a, b);
        }
        for lobe in [Lobe::Mirror, Lobe::Halfway] {
            for norm in [Norm::Energy, Norm::None] {
                for (rs, f) in [(0.5, 30.0), (0.0, 10.0), (1.0, 1e6)] {
                    let p = phong(0.3, rs, f, lobe, norm);
                    let mut out = vec![0.0; pairs.len()];
                    p.eval_batch(550.0, pairs.as_ref(), &mut out);
                    for (k, o) in out.iter().enumerate() {
                        let s = p.eval_dir(550.0, pairs.wi(k), pairs.wv(k));
                        assert!((o - s).abs() <= 1e-12 * s.abs().max(1.0), "{o} {s}");
                    }
                }
            }
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(Phong::new(0.1.into(), 0.1.into(), 0.5, Lobe::Mirror, Norm::Energy).is_err());
        assert!(Phong::new(0.1.into(), 0.1.into(), f64::NAN, Lobe::Mirror, Norm::Energy).is_err());
        assert!(Phong::new((-0.1).into(), 0.1.into(), 2.0, Lobe::Mirror, Norm::Energy).is_err());
    }
}
