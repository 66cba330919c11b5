//! Fresnel reflectance: Schlick's approximation and the exact unpolarised
//! forms for dielectrics and conductors.

use serde::{Deserialize, Serialize};

/// Schlick (1994): F = F0 + (1 − F0)(1 − cos θ)^5.
#[inline]
#[must_use]
pub fn schlick(f0: f64, cos_theta: f64) -> f64 {
    let c = (1.0 - cos_theta.clamp(0.0, 1.0)).powi(5);
    f0 + (1.0 - f0) * c
}

/// Exact unpolarised Fresnel reflectance of a dielectric with relative index
/// η = η_t/η_i, for the incident cosine `cos_i` ∈ [0, 1] (Born & Wolf; pbrt-v4
/// `FrDielectric`). Total internal reflection (η < 1) gives 1.
#[inline]
#[must_use]
pub fn dielectric(eta: f64, cos_i: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (r_par * r_par + r_perp * r_perp)
}

/// Exact unpolarised Fresnel reflectance of a conductor with complex index
/// η + ik, for `cos_i` ∈ [0, 1] (the closed form of pbrt-v3 `FrConductor`,
/// Mitsuba 3 `fresnel_conductor`; derivation in Lazányi & Szirmay-Kalos 2005).
#[inline]
#[must_use]
pub fn conductor(eta: f64, k: f64, cos_i: f64) -> f64 {
    let c = cos_i.clamp(0.0, 1.0);
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let eta2 = eta * eta;
    let k2 = k * k;
    let t0 = eta2 - k2 - s2;
    let a2pb2 = (t0 * t0 + 4.0 * eta2 * k2).max(0.0).sqrt();
    // a² = (a2pb2 + t0)/2, which cancels when t0 < 0 (η ≪ k); then use the
    // equal form 2η²k²/(a2pb2 − t0)
    let a2 = if t0 >= 0.0 {
        0.5 * (a2pb2 + t0)
    } else {
        let den = a2pb2 - t0;
        if den > 0.0 {
            2.0 * eta2 * k2 / den
        } else {
            0.0
        }
    };
    let a = a2.max(0.0).sqrt();
    let t1 = a2pb2 + c2;
    let t2 = 2.0 * c * a;
    let rs = if t1 + t2 > 0.0 {
        (t1 - t2) / (t1 + t2)
    } else {
        1.0
    };
    let t3 = c2 * a2pb2 + s2 * s2;
    let t4 = t2 * s2;
    let rp = if t3 + t4 > 0.0 {
        rs * (t3 - t4) / (t3 + t4)
    } else {
        rs
    };
    0.5 * (rp + rs)
}

/// Which Fresnel term a Cook–Torrance model uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum FresnelKind {
    /// Schlick's approximation with F0.
    #[default]
    Schlick,
    /// Exact dielectric with η.
    Dielectric,
    /// Exact conductor with η and k.
    Conductor,
}

impl FresnelKind {
    /// The name used in parameters and reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            FresnelKind::Schlick => "schlick",
            FresnelKind::Dielectric => "dielectric",
            FresnelKind::Conductor => "conductor",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_values() {
        // (η−1)²/(η+1)² = 0.04 for η = 1.5
        assert!((dielectric(1.5, 1.0) - 0.04).abs() < 1e-15);
        // ((η−1)² + k²)/((η+1)² + k²)
        let (eta, k) = (0.2, 3.0);
        let f0 = ((eta - 1.0) * (eta - 1.0) + k * k) / ((eta + 1.0) * (eta + 1.0) + k * k);
        assert!((conductor(eta, k, 1.0) - f0).abs() < 1e-14);
        // conductor with k = 0 is the dielectric
        for c in [0.1, 0.5, 0.9] {
            assert!((conductor(1.5, 0.0, c) - dielectric(1.5, c)).abs() < 1e-14);
        }
        assert_eq!(schlick(0.04, 1.0), 0.04);
        assert_eq!(schlick(0.04, 0.0), 1.0);
    }

    #[test]
    fn grazing_is_one() {
        assert!((dielectric(1.5, 0.0) - 1.0).abs() < 1e-12);
        assert!((conductor(0.2, 3.0, 0.0) - 1.0).abs() < 1e-12);
        assert_eq!(dielectric(1.0 / 1.5, 0.1), 1.0); // total internal reflection
    }
}
