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
/// `FrDielectric`). Total internal reflection (η < 1) gives 1; η = 1 (no
/// interface) gives 0 at every angle, grazing included.
///
/// # Numerics
/// The textbook numerators ηcos θi − cos θt and cos θi − ηcos θt cancel when
/// η ≈ 1; they are computed in the equal forms
/// (η² − 1)((η² + 1)cos²θi − 1)/(η²(ηcos θi + cos θt)) and
/// (1 − η²)/(cos θi + ηcos θt), with η² − 1 = (η − 1)(η + 1) exact to rounding,
/// so F → 0 smoothly as η → 1.
///
/// ```
/// assert_eq!(brdfkit::fresnel::dielectric(1.0, 0.0), 0.0);
/// assert!((brdfkit::fresnel::dielectric(1.5, 1.0) - 0.04).abs() < 1e-15);
/// ```
#[inline]
#[must_use]
pub fn dielectric(eta: f64, cos_i: f64) -> f64 {
    let c = cos_i.clamp(0.0, 1.0);
    let e2m1 = (eta - 1.0) * (eta + 1.0);
    if e2m1 == 0.0 {
        return 0.0;
    }
    let eta2 = eta * eta;
    // cos²θt = 1 − sin²θi/η² = (η² − 1 + cos²θi)/η²
    let cos2_t = (e2m1 + c * c) / eta2;
    if cos2_t <= 0.0 || !cos2_t.is_finite() {
        return 1.0;
    }
    let cos_t = cos2_t.sqrt();
    let d_par = eta * c + cos_t;
    let d_perp = c + eta * cos_t;
    // r_par = (ηc − cos_t)/(ηc + cos_t), r_perp = (c − η cos_t)/(c + η cos_t)
    let r_par = e2m1 * ((eta2 + 1.0) * c * c - 1.0) / (eta2 * d_par * d_par);
    let r_perp = -e2m1 / (d_perp * d_perp);
    0.5 * (r_par * r_par + r_perp * r_perp)
}

/// Exact unpolarised Fresnel reflectance of a conductor with complex index
/// η + ik, for `cos_i` ∈ [0, 1] (the closed form of pbrt-v3 `FrConductor`,
/// Mitsuba 3 `fresnel_conductor`; derivation in Lazányi & Szirmay-Kalos 2005).
#[inline]
#[must_use]
pub fn conductor(eta: f64, k: f64, cos_i: f64) -> f64 {
    if k == 0.0 {
        // A conductor without absorption is a dielectric; its closed form
        // below would give 1 at grazing for η = 1.
        return dielectric(eta, cos_i);
    }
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

    /// The textbook form, for comparison away from η ≈ 1.
    fn dielectric_textbook(eta: f64, cos_i: f64) -> f64 {
        let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
        if sin2_t >= 1.0 {
            return 1.0;
        }
        let cos_t = (1.0 - sin2_t).sqrt();
        let r_par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
        let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
        0.5 * (r_par * r_par + r_perp * r_perp)
    }

    #[test]
    fn index_one_reflects_nothing() {
        for c in [0.0, 1e-300, 1e-9, 0.1, 0.5, 1.0] {
            assert_eq!(dielectric(1.0, c), 0.0, "cos {c}");
            assert_eq!(conductor(1.0, 0.0, c), 0.0, "cos {c}");
        }
        // Near η = 1 reflectance is tiny and smooth, not ≈ 1 at grazing
        // (except exactly at grazing, the physical limit for η ≠ 1).
        for eta in [1.0 + 1e-12, 1.0 - 1e-12, 1.0 + 1e-6] {
            let f = dielectric(eta, 0.5);
            assert!((0.0..1e-10).contains(&f), "η {eta}: {f}");
            assert!(dielectric(eta, 0.1) < 1e-8, "η {eta}");
        }
    }

    #[test]
    fn equals_the_textbook_form() {
        for eta in [1.1, 1.33, 1.5, 2.4, 0.8, 1.0 / 1.5, 5.0] {
            for k in 0..=100 {
                let c = f64::from(k) / 100.0;
                if eta < 1.0 && (c * c - (1.0 - eta * eta)).abs() < 1e-6 {
                    continue; // at the critical angle both forms are rounding
                }
                let (a, b) = (dielectric(eta, c), dielectric_textbook(eta, c));
                assert!(
                    (a - b).abs() <= 1e-12 * b.max(1e-3),
                    "η {eta}, cos {c}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn grazing_is_one() {
        assert!((dielectric(1.5, 0.0) - 1.0).abs() < 1e-12);
        assert!((conductor(0.2, 3.0, 0.0) - 1.0).abs() < 1e-12);
        assert_eq!(dielectric(1.0 / 1.5, 0.1), 1.0); // total internal reflection
    }
}
