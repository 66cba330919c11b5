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

use crate::brdf::{Brdf, DirectionPairsRef};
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
    if iz <= 0.0 || vz <= 0.0 {
        return 0.0;
    }
    let c = match lobe {
        // r = (−ix, −iy, iz) is the seed's mirror direction for n = z.
        Lobe::Mirror => -ix * vx - iy * vy + iz * vz,
        Lobe::Halfway => {
            let (hx, hy, hz) = (ix + vx, iy + vy, iz + vz);
            // hz > 0 since both z > 0, so the length is > 0.
            hz / (hx * hx + hy * hy + hz * hz).sqrt()
        }
    };
    c.clamp(0.0, 1.0)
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

/// `c^f` for c ∈ [0, 1], f ≥ 0, as exp(f ln c): exactly 0 for c = 0.
#[inline(always)]
#[must_use]
pub fn pow_lobe(c: f64, f: f64) -> f64 {
    if c <= 0.0 {
        0.0
    } else {
        (f * c.ln()).exp()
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

/// Smallest and largest accepted exponent.
pub const F_RANGE: (f64, f64) = (1.0, 1e8);

impl Phong {
    /// A Phong BRDF; ρd, ρs ∈ [0, 1], f ∈ [`F_RANGE`].
    pub fn new(rho_d: Spectrum, rho_s: Spectrum, f: f64, lobe: Lobe, norm: Norm) -> Result<Self> {
        rho_d.check_range("rho_d", 0.0, 1.0)?;
        rho_s.check_range("rho_s", 0.0, 1.0)?;
        if !(f.is_finite() && f >= F_RANGE.0 && f <= F_RANGE.1) {
            return Err(Error::param(
                "f",
                format!("exponent {f} is outside [{}, {:e}]", F_RANGE.0, F_RANGE.1),
            ));
        }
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
}

impl Brdf for Phong {
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        if wi.z <= 0.0 || wv.z <= 0.0 {
            return 0.0;
        }
        let diffuse = self.rho_d.at(lambda_nm) * INV_PI;
        let ks = self.rho_s.at(lambda_nm);
        if ks == 0.0 {
            return diffuse;
        }
        let c = self.lobe.cosine(wi, wv);
        diffuse + ks * self.norm.factor(self.lobe, self.f).0 * pow_lobe(c, self.f)
    }

    fn eval_batch(&self, lambda_nm: f64, p: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = p.len().min(out.len());
        let kd = self.rho_d.at(lambda_nm) * INV_PI;
        let ks = self.rho_s.at(lambda_nm) * self.norm.factor(self.lobe, self.f).0;
        let f = self.f;
        let lobe = self.lobe;
        let (ix, iy, iz) = (&p.wi_x[..n], &p.wi_y[..n], &p.wi_z[..n]);
        let (vx, vy, vz) = (&p.wv_x[..n], &p.wv_y[..n], &p.wv_z[..n]);
        let out = &mut out[..n];
        if ks == 0.0 {
            // No specular work for a material without a specular lobe.
            for k in 0..n {
                out[k] = if iz[k] > 0.0 && vz[k] > 0.0 { kd } else { 0.0 };
            }
            return;
        }
        for k in 0..n {
            let above = iz[k] > 0.0 && vz[k] > 0.0;
            let c = lobe_cosine(lobe, ix[k], iy[k], iz[k], vx[k], vy[k], vz[k]);
            let v = kd + ks * crate::fastmath::pow01(c, f);
            out[k] = if above { v } else { 0.0 };
        }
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
