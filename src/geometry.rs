//! Directions, the local shading frame and the angle parametrisations.
//!
//! Conventions (DESIGN §2): the normal is n = +z; θ ∈ [0, π/2] is measured from
//! the normal and φ ∈ [0, 2π) around it; a direction is
//! (sin θ cos φ, sin θ sin φ, cos θ). Both ωi (towards the light, the seed's `s`)
//! and ωv (towards the viewer) point away from the surface. Angles are radians.

use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The surface normal of the local frame.
pub const NORMAL: DVec3 = DVec3::Z;

/// Unit vector of the spherical direction (θ, φ).
///
/// ```
/// # use brdfkit::geometry::spherical_to_dir;
/// let w = spherical_to_dir(0.0, 1.0);
/// assert!((w.z - 1.0).abs() < 1e-15);
/// ```
#[inline]
#[must_use]
pub fn spherical_to_dir(theta: f64, phi: f64) -> DVec3 {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    DVec3::new(st * cp, st * sp, ct)
}

/// Spherical angles (θ, φ) of a unit vector, θ ∈ [0, π], φ ∈ [0, 2π).
#[inline]
#[must_use]
pub fn dir_to_spherical(w: DVec3) -> (f64, f64) {
    // atan2 stays accurate near the pole, where acos(z) loses half the digits.
    let theta = (w.x * w.x + w.y * w.y).sqrt().atan2(w.z);
    let mut phi = w.y.atan2(w.x);
    if phi < 0.0 {
        phi += TAU;
    }
    if phi >= TAU {
        phi -= TAU;
    }
    (theta, phi)
}

/// The cosine of a polar angle θ, with the horizon rule of DESIGN §2 applied:
/// θ ≥ π/2 (on or below the horizon) gives exactly 0 or a negative value, so
/// the `cos(π/2) = 6e-17` of floating point never counts as "above".
#[inline]
#[must_use]
pub fn horizon_cos(theta: f64) -> f64 {
    apply_horizon(theta, theta.cos())
}

/// [`horizon_cos`] from cos θ already computed.
#[inline]
fn apply_horizon(theta: f64, cos_theta: f64) -> f64 {
    if theta.abs() >= FRAC_PI_2 {
        cos_theta.min(0.0)
    } else {
        cos_theta
    }
}

/// Unit vector of (θ, φ) with the horizon rule of [`horizon_cos`]: a direction
/// at θ = π/2 has z exactly 0, so every model evaluates it to 0.
#[inline]
#[must_use]
pub fn spherical_to_dir_horizon(theta: f64, phi: f64) -> DVec3 {
    // the horizon rule on the cos θ of `sin_cos`, which is `cos`'s own
    // (the test `horizon_direction_is_horizon_cos_to_the_bit`)
    let mut w = spherical_to_dir(theta, phi);
    w.z = apply_horizon(theta, w.z);
    w
}

/// The seed's mirror direction r = −s + 2 (s·n)/|n|² n.
///
/// `n` need not be unit length; for unit `s` and any non-zero `n` the result
/// is unit length. A zero `n` gives `-s` (no reflection is defined).
#[inline]
#[must_use]
pub fn mirror(s: DVec3, n: DVec3) -> DVec3 {
    let nn = n.length_squared();
    if nn == 0.0 {
        return -s;
    }
    -s + 2.0 * s.dot(n) / nn * n
}

/// The unit half vector of two directions above the horizon (so that
/// their sum is not 0): the sum rescaled first when its squared length would
/// underflow (a grazing mirror pair), then normalised with one division.
#[inline(always)]
#[must_use]
pub fn unit_half(wi: DVec3, wv: DVec3) -> DVec3 {
    let mut hs = wi + wv;
    if hs.length_squared() < 1e-200 {
        hs /= hs.abs().max_element();
    }
    hs * (1.0 / hs.length())
}

/// The halfway vector h = (s + v)/|s + v|, or `None` when s = −v.
#[inline]
#[must_use]
pub fn halfway(s: DVec3, v: DVec3) -> Option<DVec3> {
    (s + v).try_normalize()
}

/// The cosine of the angle between two vectors, a·b/(|a||b|), 0 for a zero vector.
#[inline]
#[must_use]
pub fn cos_between(a: DVec3, b: DVec3) -> f64 {
    let d = (a.length_squared() * b.length_squared()).sqrt();
    if d > 0.0 {
        (a.dot(b) / d).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// `sqrt(max(0, x))`.
#[inline]
#[must_use]
pub fn safe_sqrt(x: f64) -> f64 {
    x.max(0.0).sqrt()
}

/// Rusinkiewicz (1998) half/difference angles of a direction pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfDiff {
    /// Polar angle of the half vector, θh ∈ [0, π/2] for an upper-hemisphere pair.
    pub theta_h: f64,
    /// Azimuth of the half vector, φh ∈ [0, 2π).
    pub phi_h: f64,
    /// Polar angle of ωi in the half-vector frame, θd ∈ [0, π/2].
    pub theta_d: f64,
    /// Azimuth of ωi in the half-vector frame, φd ∈ [0, 2π).
    pub phi_d: f64,
}

#[inline]
fn rotate_z(v: DVec3, a: f64) -> DVec3 {
    let (s, c) = a.sin_cos();
    DVec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

#[inline]
fn rotate_y(v: DVec3, a: f64) -> DVec3 {
    let (s, c) = a.sin_cos();
    DVec3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
}

impl HalfDiff {
    /// Half/difference angles of unit directions ωi, ωv; `None` when ωi = −ωv.
    #[must_use]
    pub fn from_dirs(wi: DVec3, wv: DVec3) -> Option<Self> {
        let h = halfway(wi, wv)?;
        let (theta_h, phi_h) = dir_to_spherical(h);
        let d = rotate_y(rotate_z(wi, -phi_h), -theta_h);
        let (theta_d, phi_d) = dir_to_spherical(d.normalize());
        Some(HalfDiff {
            theta_h,
            phi_h,
            theta_d,
            phi_d,
        })
    }

    /// The unit directions (ωi, ωv) of these angles: ωi = R_z(φh) R_y(θh) d(θd, φd)
    /// and ωv its mirror about h.
    #[must_use]
    pub fn to_dirs(&self) -> (DVec3, DVec3) {
        let h = spherical_to_dir(self.theta_h, self.phi_h);
        let d = spherical_to_dir(self.theta_d, self.phi_d);
        let wi = rotate_z(rotate_y(d, self.theta_h), self.phi_h);
        let wv = 2.0 * wi.dot(h) * h - wi;
        (wi, wv)
    }
}

/// π, re-exported for formula code.
pub const INV_PI: f64 = 1.0 / PI;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random_upper(rng: &mut impl Rng) -> DVec3 {
        let ct: f64 = rng.random_range(1e-6..1.0);
        let phi: f64 = rng.random_range(0.0..TAU);
        spherical_to_dir(ct.acos(), phi)
    }

    #[test]
    fn unit_half_is_the_normalised_sum_even_at_a_grazing_mirror_pair() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..1000 {
            let (wi, wv) = (random_upper(&mut rng), random_upper(&mut rng));
            let (h, want) = (unit_half(wi, wv), (wi + wv).normalize());
            assert!((h - want).length() < 4e-16, "{wi} {wv}: {h} vs {want}");
        }
        // the sum's squared length underflows: (1e-170)² = 0 in f64
        for z in [1e-170, 1e-300, 5e-324] {
            let (wi, wv) = (DVec3::new(1.0, 0.0, z), DVec3::new(-1.0, 0.0, z));
            let h = unit_half(wi, wv);
            assert_eq!(h, DVec3::Z, "z = {z:e}");
        }
    }

    #[test]
    fn spherical_round_trip() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for _ in 0..10_000 {
            let w = random_upper(&mut rng);
            let (t, p) = dir_to_spherical(w);
            let w2 = spherical_to_dir(t, p);
            assert!((w - w2).length() < 1e-12, "{w} vs {w2}");
        }
    }

    #[test]
    fn mirror_is_the_seed_formula() {
        // s at 30° in the xz-plane mirrors to the opposite azimuth at 30°.
        let s = spherical_to_dir(30f64.to_radians(), 0.0);
        let r = mirror(s, NORMAL);
        let expected = spherical_to_dir(30f64.to_radians(), PI);
        assert!((r - expected).length() < 1e-15);
        // An unnormalised normal gives the same direction (the |n|² divides it out).
        let r2 = mirror(s, 3.0 * NORMAL);
        assert!((r - r2).length() < 1e-15);
        assert!((r.length() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn halfway_of_opposite_is_none() {
        let s = spherical_to_dir(0.3, 0.2);
        assert!(halfway(s, -s).is_none());
        let h = halfway(s, s).unwrap();
        assert!((h - s).length() < 1e-15);
    }

    #[test]
    fn half_diff_round_trip() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        for _ in 0..10_000 {
            let wi = random_upper(&mut rng);
            let wv = random_upper(&mut rng);
            let hd = HalfDiff::from_dirs(wi, wv).unwrap();
            let (wi2, wv2) = hd.to_dirs();
            assert!((wi - wi2).length() < 1e-12, "{wi} {wi2}");
            assert!((wv - wv2).length() < 1e-12, "{wv} {wv2}");
            // and angles -> dirs -> angles
            let hd2 = HalfDiff::from_dirs(wi2, wv2).unwrap();
            assert!((hd.theta_h - hd2.theta_h).abs() < 1e-9);
            assert!((hd.theta_d - hd2.theta_d).abs() < 1e-9);
        }
    }

    #[test]
    fn half_diff_of_mirror_pair_has_zero_theta_h() {
        let wi = spherical_to_dir(0.7, 0.0);
        let wv = mirror(wi, NORMAL);
        let hd = HalfDiff::from_dirs(wi, wv).unwrap();
        assert!(hd.theta_h.abs() < 1e-12);
        assert!((hd.theta_d - 0.7).abs() < 1e-12);
    }

    #[test]
    fn horizon_rule() {
        assert_eq!(horizon_cos(FRAC_PI_2), 0.0);
        assert!(horizon_cos(FRAC_PI_2 - 1e-9) > 0.0);
        assert!(horizon_cos(2.0) < 0.0);
        assert_eq!(spherical_to_dir_horizon(FRAC_PI_2, 0.3).z, 0.0);
    }

    /// The direction's z, taken from `sin_cos`, is `horizon_cos` to the
    /// bit (θ across [0, π], the horizon and its neighbours among them), and
    /// x and y are those of `spherical_to_dir`.
    #[test]
    fn horizon_direction_is_horizon_cos_to_the_bit() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(29);
        let edges = [
            0.0,
            1e-300,
            FRAC_PI_2,
            FRAC_PI_2.next_down(),
            FRAC_PI_2.next_up(),
            PI,
        ];
        let random = (0..100_000).map(|_| rng.random_range(0.0..PI));
        for theta in edges.into_iter().chain(random) {
            let phi = theta * 7.0 % TAU;
            let (w, plain) = (
                spherical_to_dir_horizon(theta, phi),
                spherical_to_dir(theta, phi),
            );
            assert_eq!(w.z.to_bits(), horizon_cos(theta).to_bits(), "θ = {theta:e}");
            assert_eq!(
                (w.x.to_bits(), w.y.to_bits()),
                (plain.x.to_bits(), plain.y.to_bits())
            );
        }
    }
}
