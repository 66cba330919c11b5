//! Microfacet distributions and their masking–shadowing terms.
//!
//! A distribution is its own type, held by value inside the model (pbrt-v4's
//! `TrowbridgeReitzDistribution`, Mitsuba's `MicrofacetDistribution`):
//! [`Distribution::d`] is the normal distribution D(h), normalised so that
//! ∫ D(h) cos θh dω = 1, and [`Distribution::lambda`] Smith's Λ, from which
//! G1 = 1/(1 + Λ).
//!
//! Guards: Beckmann's D is 0 where cos⁴θh < 1e-16 (pbrt-v4's guard; the
//! value there is below e^−10⁶ anyway); GGX needs none in the form used here.
//! Smith's Λ is carried as cos θ·Λ, which stays finite at the horizon, so the
//! masking terms keep their grazing limits. The roughness must be > 0 (the
//! models clamp it to ≥ 1e-7).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The microfacet normal distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Beckmann (1963): D = exp(−tan²θh / m²) / (π m² cos⁴θh), m the RMS slope.
    #[default]
    Beckmann,
    /// GGX / Trowbridge–Reitz (Walter et al. 2007):
    /// D = m² / (π cos⁴θh (m² + tan²θh)²).
    Ggx,
}

impl Distribution {
    /// D(h) for cos θh = `cos_h` and roughness `m` > 0.
    ///
    /// Beckmann is 0 where cos⁴θh < 10⁻¹⁶ (there exp(−tan²θh/m²) < e^−10⁶
    /// for every accepted m ≤ 10). GGX is written as
    /// m²/(π (m² cos²θh + sin²θh)²), which has no 1/cos⁴θh and keeps its tail
    /// up to the horizon. Both go through [`HalfGeom`] and [`DShape`], the
    /// forms the models and the fitter share.
    #[inline]
    #[must_use]
    pub fn d(self, cos_h: f64, m: f64) -> f64 {
        DShape::new(self, m).eval(&HalfGeom::new(cos_h))
    }
    /// Smith's Λ scaled by cos θ: L = cos θ · Λ(θ), finite down to the
    /// horizon (where Λ itself diverges); see [`Distribution::lambda`].
    ///
    /// With s = sin θ, c = cos θ:
    /// Beckmann L = (c (erf(a) − 1) + m s e^(−a²)/√π)/2, a = c/(m s);
    /// GGX L = (√(c² + m² s²) − c)/2.
    #[inline]
    #[must_use]
    pub fn lambda_scaled(self, cos_t: f64, m: f64) -> f64 {
        let Some((c, s)) = self.lambda_angles(cos_t, m) else {
            return 0.0;
        };
        match self {
            Distribution::Beckmann => {
                let a = c / (m * s);
                0.5 * (-c * libm::erfc(a) + m * s * (-a * a).exp() / PI.sqrt())
            }
            Distribution::Ggx => 0.5 * ((c * c + m * m * s * s).sqrt() - c),
        }
    }

    /// (cos θ, sin θ) for the Λ forms, `None` where L is exactly 0: at the
    /// normal, and for Beckmann where a = c/(m s) > 26 (erfc(a) and e^(−a²)
    /// are below 1e-300 there).
    #[inline]
    fn lambda_angles(self, cos_t: f64, m: f64) -> Option<(f64, f64)> {
        if cos_t >= 1.0 {
            return None;
        }
        let c = cos_t.max(0.0);
        let s = (1.0 - c * c).max(0.0).sqrt();
        if self == Distribution::Beckmann && c > 26.0 * m * s {
            return None;
        }
        Some((c, s))
    }

    /// m·∂L/∂m for [`Distribution::lambda_scaled`]'s L (what d ln m moves
    /// it by). GGX: m² s²/(2√(c² + m² s²)); Beckmann: m s e^(−a²)/(2√π)
    /// (the erfc term's derivative cancels the rest of the exponential's).
    #[inline]
    #[must_use]
    pub fn lambda_scaled_dlogm(self, cos_t: f64, m: f64) -> f64 {
        let Some((c, s)) = self.lambda_angles(cos_t, m) else {
            return 0.0;
        };
        match self {
            Distribution::Beckmann => {
                let a = c / (m * s);
                0.5 * m * s * (-a * a).exp() / PI.sqrt()
            }
            Distribution::Ggx => {
                let q = (c * c + m * m * s * s).sqrt();
                if q == 0.0 {
                    0.0
                } else {
                    0.5 * m * m * s * s / q
                }
            }
        }
    }

    /// Smith's Λ for a direction with cos θ = `cos_t` (exact forms).
    ///
    /// Beckmann: Λ = (erf(a) − 1)/2 + exp(−a²)/(2a√π), a = 1/(m tan θ).
    /// GGX: Λ = (√(1 + m² tan²θ) − 1)/2. Infinite at and below the horizon.
    #[inline]
    #[must_use]
    pub fn lambda(self, cos_t: f64, m: f64) -> f64 {
        if cos_t <= 0.0 {
            return f64::INFINITY;
        }
        self.lambda_scaled(cos_t, m) / cos_t
    }

    /// Smith's G1 = 1/(1 + Λ) = cos θ/(cos θ + L) for one direction.
    #[inline]
    #[must_use]
    pub fn g1(self, cos_t: f64, m: f64) -> f64 {
        if cos_t <= 0.0 {
            return 0.0;
        }
        cos_t / (cos_t + self.lambda_scaled(cos_t, m))
    }

    /// The name used in parameters and reports (`beckmann`, `ggx`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Beckmann => "beckmann",
            Distribution::Ggx => "ggx",
        }
    }
}

/// The half-vector geometry a distribution needs, computed once per pair.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HalfGeom {
    /// cos θh (0 on or below the horizon).
    pub cos_h: f64,
    /// tan²θh (0 where Beckmann's guard zeroes D).
    pub tan2_h: f64,
    /// 1/cos⁴θh, or 0 where cos⁴θh < 10⁻¹⁶ (Beckmann's guard).
    pub inv_c4: f64,
}

impl HalfGeom {
    /// The geometry of cos θh.
    #[inline]
    #[must_use]
    pub fn new(cos_h: f64) -> Self {
        if cos_h <= 0.0 {
            return HalfGeom::default();
        }
        let c2 = (cos_h * cos_h).min(1.0);
        let c4 = c2 * c2;
        if c4 < 1e-16 {
            return HalfGeom {
                cos_h,
                tan2_h: 0.0,
                inv_c4: 0.0,
            };
        }
        // one division per pair (the batched loops are bound by them)
        let inv_c2 = 1.0 / c2;
        HalfGeom {
            cos_h,
            tan2_h: (1.0 - c2).max(0.0) * inv_c2,
            inv_c4: inv_c2 * inv_c2,
        }
    }
}

/// A distribution at one roughness, with its per-roughness constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DShape {
    d: Distribution,
    m2: f64,
    inv_m2: f64,
    /// 1/(π m²).
    scale: f64,
}

impl DShape {
    /// `d` at roughness `m` > 0.
    #[inline]
    #[must_use]
    pub fn new(d: Distribution, m: f64) -> Self {
        let m2 = m * m;
        DShape {
            d,
            m2,
            inv_m2: 1.0 / m2,
            scale: 1.0 / (PI * m2),
        }
    }

    /// D at a pair's half-vector geometry. Beckmann: exp(−tan²θh/m²)/(π m²
    /// cos⁴θh) with the vectorisable exp, which underflows to an exact 0 for
    /// sharp lobes (never 0·∞: 1/(π m² cos⁴θh) ≤ 10³⁰ under the guards).
    #[inline(always)]
    #[must_use]
    pub fn eval(&self, h: &HalfGeom) -> f64 {
        if h.cos_h <= 0.0 {
            return 0.0;
        }
        match self.d {
            Distribution::Beckmann => {
                if h.inv_c4 == 0.0 {
                    return 0.0;
                }
                crate::fastmath::exp(-h.tan2_h * self.inv_m2) * self.scale * h.inv_c4
            }
            Distribution::Ggx => {
                let c2 = (h.cos_h * h.cos_h).min(1.0);
                let t = self.m2 * c2 + (1.0 - c2);
                self.m2 / (PI * t * t)
            }
        }
    }

    /// d ln D / d ln m at a pair.
    #[inline(always)]
    #[must_use]
    pub fn dlog_dlogm(&self, h: &HalfGeom) -> f64 {
        match self.d {
            Distribution::Beckmann => 2.0 * h.tan2_h * self.inv_m2 - 2.0,
            Distribution::Ggx => {
                let c2 = (h.cos_h * h.cos_h).min(1.0);
                let s2 = 1.0 - c2;
                // D = m²/(π (m² c² + s²)²): 2 − 4 m² c²/(m² c² + s²)
                2.0 - 4.0 * self.m2 * c2 / (self.m2 * c2 + s2)
            }
        }
    }
}

/// The masking–shadowing term G.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Masking {
    /// Cook & Torrance (1982) V-cavities:
    /// G = min(1, 2(n·h)(n·v)/(v·h), 2(n·h)(n·l)/(v·h)).
    #[default]
    Vcavity,
    /// Separable Smith, G = G1(ωi) G1(ωv) with the exact G1 of the chosen D
    /// (Walter et al. 2007, eq. 23; Mitsuba 3's rough conductor).
    Smith,
    /// Height-correlated Smith, G = 1/(1 + Λ(ωi) + Λ(ωv)) (Heitz 2014; pbrt-v4).
    SmithCorrelated,
}

impl Masking {
    /// G for cosines n·l, n·v, n·h and v·h (= l·h).
    #[inline]
    #[must_use]
    pub fn g(self, d: Distribution, m: f64, cos_i: f64, cos_v: f64, cos_h: f64, v_h: f64) -> f64 {
        match self {
            Masking::Vcavity => {
                if v_h <= 0.0 {
                    return 0.0;
                }
                let k = 2.0 * cos_h / v_h;
                (k * cos_v).min(k * cos_i).min(1.0)
            }
            Masking::Smith => d.g1(cos_i, m) * d.g1(cos_v, m),
            Masking::SmithCorrelated => {
                if cos_i <= 0.0 || cos_v <= 0.0 {
                    return 0.0;
                }
                let (li, lv) = (d.lambda_scaled(cos_i, m), d.lambda_scaled(cos_v, m));
                cos_i * cos_v / (cos_i * cos_v + li * cos_v + lv * cos_i)
            }
        }
    }

    /// G/(4 cos θi cos θv), the factor of the Cook–Torrance lobe, in forms
    /// that stay finite as the cosines go to 0 (the Smith terms cancel the
    /// cosines analytically; V-cavity's min is taken term by term).
    #[inline]
    #[must_use]
    pub fn g_over_4cos(
        self,
        d: Distribution,
        m: f64,
        cos_i: f64,
        cos_v: f64,
        cos_h: f64,
        v_h: f64,
    ) -> f64 {
        if cos_i <= 0.0 || cos_v <= 0.0 {
            return 0.0;
        }
        match self {
            Masking::Vcavity => {
                if v_h <= 0.0 {
                    return 0.0;
                }
                // min(1, 2(n·h)(n·v)/(v·h), 2(n·h)(n·l)/(v·h)) / (4 cos θi cos θv),
                // with three divisions
                let (inv_i, inv_v) = (1.0 / cos_i, 1.0 / cos_v);
                let k = cos_h * (0.5 / v_h);
                (0.25 * inv_i * inv_v).min(k * inv_i).min(k * inv_v)
            }
            // G1(i) G1(v) / (4 ci cv) = 1 / (4 (ci + Li)(cv + Lv))
            Masking::Smith => {
                0.25 / ((cos_i + d.lambda_scaled(cos_i, m)) * (cos_v + d.lambda_scaled(cos_v, m)))
            }
            // 1 / ((1 + Λi + Λv) 4 ci cv) = 1 / (4 (ci cv + Li cv + Lv ci))
            Masking::SmithCorrelated => {
                let (li, lv) = (d.lambda_scaled(cos_i, m), d.lambda_scaled(cos_v, m));
                0.25 / (cos_i * cos_v + li * cos_v + lv * cos_i)
            }
        }
    }

    /// d ln(G/(4 cos θi cos θv)) / d ln m for [`Masking::g_over_4cos`]'s
    /// arguments: 0 for V-cavities (no m in them), and from
    /// [`Distribution::lambda_scaled_dlogm`] for the Smith forms; 0 where the
    /// term itself is 0.
    #[inline]
    #[must_use]
    pub fn dlog_dlogm(self, d: Distribution, m: f64, cos_i: f64, cos_v: f64) -> f64 {
        if cos_i <= 0.0 || cos_v <= 0.0 {
            return 0.0;
        }
        let l = |c: f64| (d.lambda_scaled(c, m), d.lambda_scaled_dlogm(c, m));
        match self {
            Masking::Vcavity => 0.0,
            Masking::Smith => {
                let ((li, dli), (lv, dlv)) = (l(cos_i), l(cos_v));
                -(dli / (cos_i + li) + dlv / (cos_v + lv))
            }
            Masking::SmithCorrelated => {
                let ((li, dli), (lv, dlv)) = (l(cos_i), l(cos_v));
                -(dli * cos_v + dlv * cos_i) / (cos_i * cos_v + li * cos_v + lv * cos_i)
            }
        }
    }

    /// The name used in parameters and reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Masking::Vcavity => "vcavity",
            Masking::Smith => "smith",
            Masking::SmithCorrelated => "smith-correlated",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ D(h) cos θh dω over the hemisphere, by Gauss–Legendre-free
    /// substitution: with u = tan θh the integral is
    /// 2π ∫₀^∞ D cos θ sin θ dθ; integrate in t = θ with a fine midpoint rule,
    /// refined near 0 where sharp lobes live (θ = m·s).
    fn normalisation(d: Distribution, m: f64) -> f64 {
        let n = 200_000;
        let mut sum = 0.0;
        // substitution θ = atan(m·x), x ∈ [0, X]: dθ = m/(1+m²x²) dx
        let x_max = 2000.0;
        let dx = x_max / n as f64;
        for i in 0..n {
            let x = (i as f64 + 0.5) * dx;
            let th = (m * x).atan();
            let jac = m / (1.0 + m * m * x * x);
            sum += d.d(th.cos(), m) * th.cos() * th.sin() * jac * dx;
        }
        2.0 * PI * sum
    }

    #[test]
    fn distributions_are_normalised() {
        for d in [Distribution::Beckmann, Distribution::Ggx] {
            for m in [0.05, 0.2, 0.5, 1.0] {
                let s = normalisation(d, m);
                // GGX's tail beyond x = 2000 holds ≈ 1/(1+x²) ≈ 2.5e-7 of the mass.
                assert!((s - 1.0).abs() < 1e-5, "{d:?} m={m}: {s}");
            }
        }
    }

    #[test]
    fn smith_limits() {
        for d in [Distribution::Beckmann, Distribution::Ggx] {
            assert_eq!(d.g1(1.0, 0.3), 1.0);
            assert_eq!(d.g1(0.0, 0.3), 0.0);
            let g = d.g1(1e-9, 0.3);
            assert!(g.is_finite() && (0.0..1e-6).contains(&g), "{g}");
            // Smooth surface: (almost) no masking away from grazing angles;
            // GGX's long tail leaves Λ = (√(1 + 3e-8) − 1)/2 ≈ 7.5e-9 at 60°.
            assert!((d.g1(0.5, 1e-4) - 1.0).abs() < 1e-8);
        }
    }

    #[test]
    fn sharp_beckmann_is_finite() {
        let d = Distribution::Beckmann;
        assert!(d.d(1.0, 1e-4).is_finite());
        assert_eq!(d.d(0.99, 1e-4), 0.0);
        assert_eq!(d.d(1e-5, 1.0), 0.0);
    }
}
