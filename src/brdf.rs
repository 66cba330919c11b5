//! The [`Brdf`] trait: the seed's general BRDF R(λ, φi, θi, φv, θv).
//!
//! `eval` returns the pure BRDF in 1/sr — reflected radiance per unit incident
//! irradiance — with no hidden cosine factor (pbrt's convention; Mitsuba's
//! `eval` multiplies by cos θo, brdfkit does not).

use crate::geometry::spherical_to_dir_horizon;
use glam::DVec3;

/// Direction pairs stored as columns (struct of arrays) of unit vectors, the
/// input of [`Brdf::eval_batch`].
///
/// Build it once per sample table; models derive their geometry terms from it
/// without trigonometry. Directions on or below the horizon are stored with
/// z ≤ 0 (exactly 0 at θ = π/2), so every model evaluates them to 0.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DirectionPairs {
    /// x of ωi.
    pub wi_x: Vec<f64>,
    /// y of ωi.
    pub wi_y: Vec<f64>,
    /// z of ωi (cos θi).
    pub wi_z: Vec<f64>,
    /// x of ωv.
    pub wv_x: Vec<f64>,
    /// y of ωv.
    pub wv_y: Vec<f64>,
    /// z of ωv (cos θv).
    pub wv_z: Vec<f64>,
}

impl DirectionPairs {
    /// An empty table with room for `n` pairs.
    #[must_use]
    pub fn with_capacity(n: usize) -> Self {
        DirectionPairs {
            wi_x: Vec::with_capacity(n),
            wi_y: Vec::with_capacity(n),
            wi_z: Vec::with_capacity(n),
            wv_x: Vec::with_capacity(n),
            wv_y: Vec::with_capacity(n),
            wv_z: Vec::with_capacity(n),
        }
    }

    /// Pairs from angle columns (radians), in the seed's (θ, φ) convention.
    ///
    /// # Panics
    /// When the four slices differ in length.
    #[must_use]
    pub fn from_angles(theta_i: &[f64], phi_i: &[f64], theta_v: &[f64], phi_v: &[f64]) -> Self {
        let n = theta_i.len();
        assert!(
            phi_i.len() == n && theta_v.len() == n && phi_v.len() == n,
            "angle columns differ in length"
        );
        // the trigonometry in parallel chunks (with the `parallel` feature),
        // written to the columns in place
        let mut p = Self {
            wi_x: vec![0.0; n],
            wi_y: vec![0.0; n],
            wi_z: vec![0.0; n],
            wv_x: vec![0.0; n],
            wv_y: vec![0.0; n],
            wv_z: vec![0.0; n],
        };
        let cols = [
            &mut p.wi_x[..],
            &mut p.wi_y[..],
            &mut p.wi_z[..],
            &mut p.wv_x[..],
            &mut p.wv_y[..],
            &mut p.wv_z[..],
        ];
        crate::par::fill_columns(cols, 1 << 13, |start, [ix, iy, iz, vx, vy, vz]| {
            for (j, k) in (start..start + ix.len()).enumerate() {
                let a = spherical_to_dir_horizon(theta_i[k], phi_i[k]);
                let b = spherical_to_dir_horizon(theta_v[k], phi_v[k]);
                (ix[j], iy[j], iz[j]) = (a.x, a.y, a.z);
                (vx[j], vy[j], vz[j]) = (b.x, b.y, b.z);
            }
        });
        p
    }

    /// Appends one pair.
    #[inline]
    pub fn push(&mut self, wi: DVec3, wv: DVec3) {
        self.wi_x.push(wi.x);
        self.wi_y.push(wi.y);
        self.wi_z.push(wi.z);
        self.wv_x.push(wv.x);
        self.wv_y.push(wv.y);
        self.wv_z.push(wv.z);
    }

    /// Number of pairs.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.wi_z.len()
    }

    /// True when there are no pairs.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.wi_z.is_empty()
    }

    /// ωi of pair `k`.
    #[inline]
    #[must_use]
    pub fn wi(&self, k: usize) -> DVec3 {
        DVec3::new(self.wi_x[k], self.wi_y[k], self.wi_z[k])
    }

    /// ωv of pair `k`.
    #[inline]
    #[must_use]
    pub fn wv(&self, k: usize) -> DVec3 {
        DVec3::new(self.wv_x[k], self.wv_y[k], self.wv_z[k])
    }

    /// The sub-table of pairs `range`.
    #[must_use]
    pub fn slice(&self, range: std::ops::Range<usize>) -> DirectionPairsRef<'_> {
        DirectionPairsRef {
            wi_x: &self.wi_x[range.clone()],
            wi_y: &self.wi_y[range.clone()],
            wi_z: &self.wi_z[range.clone()],
            wv_x: &self.wv_x[range.clone()],
            wv_y: &self.wv_y[range.clone()],
            wv_z: &self.wv_z[range],
        }
    }

    /// A borrowed view of the whole table.
    #[must_use]
    pub fn as_ref(&self) -> DirectionPairsRef<'_> {
        self.slice(0..self.len())
    }
}

/// A borrowed view of [`DirectionPairs`] columns (all the same length).
#[derive(Debug, Clone, Copy)]
pub struct DirectionPairsRef<'a> {
    /// x of ωi.
    pub wi_x: &'a [f64],
    /// y of ωi.
    pub wi_y: &'a [f64],
    /// z of ωi.
    pub wi_z: &'a [f64],
    /// x of ωv.
    pub wv_x: &'a [f64],
    /// y of ωv.
    pub wv_y: &'a [f64],
    /// z of ωv.
    pub wv_z: &'a [f64],
}

impl DirectionPairsRef<'_> {
    /// Number of pairs.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.wi_z.len()
    }

    /// True when there are no pairs.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.wi_z.is_empty()
    }

    /// ωi of pair `k`.
    #[inline]
    #[must_use]
    pub fn wi(&self, k: usize) -> DVec3 {
        DVec3::new(self.wi_x[k], self.wi_y[k], self.wi_z[k])
    }

    /// ωv of pair `k`.
    #[inline]
    #[must_use]
    pub fn wv(&self, k: usize) -> DVec3 {
        DVec3::new(self.wv_x[k], self.wv_y[k], self.wv_z[k])
    }
}

/// A bidirectional reflectance distribution function R(λ, φi, θi, φv, θv).
///
/// Every reflection model and every measured (tabulated) BRDF implements it,
/// so fitting and comparison treat them alike.
///
/// Contract: values are finite and ≥ 0 for every input; a direction on or
/// below the horizon (θ ≥ π/2, or z ≤ 0 in vector form) gives exactly 0.
pub trait Brdf: Send + Sync {
    /// R(λ, φi, θi, φv, θv) in 1/sr; λ in nm, angles in radians, θ ∈ [0, π].
    #[inline]
    fn eval(&self, lambda_nm: f64, phi_i: f64, theta_i: f64, phi_v: f64, theta_v: f64) -> f64 {
        self.eval_dir(
            lambda_nm,
            spherical_to_dir_horizon(theta_i, phi_i),
            spherical_to_dir_horizon(theta_v, phi_v),
        )
    }

    /// R for unit directions ωi (towards the light) and ωv (towards the viewer)
    /// in the local frame (normal +z).
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64;

    /// R at λ for every pair of `pairs`, written to `out` (same length).
    ///
    /// Models override this with a loop that computes each coefficient once,
    /// derives geometry without trigonometry and skips a zero lobe.
    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate().take(pairs.len()) {
            *o = self.eval_dir(lambda_nm, pairs.wi(k), pairs.wv(k));
        }
    }

    /// Whether R(ωi, ωv) = R(ωv, ωi) holds for this BRDF.
    fn is_reciprocal(&self) -> bool {
        true
    }
}

/// True when both directions are strictly above the surface.
#[inline]
#[must_use]
pub fn same_upper_hemisphere(wi: DVec3, wv: DVec3) -> bool {
    wi.z > 0.0 && wv.z > 0.0
}

impl<T: Brdf + ?Sized> Brdf for Box<T> {
    fn eval(&self, lambda_nm: f64, phi_i: f64, theta_i: f64, phi_v: f64, theta_v: f64) -> f64 {
        (**self).eval(lambda_nm, phi_i, theta_i, phi_v, theta_v)
    }
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        (**self).eval_dir(lambda_nm, wi, wv)
    }
    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        (**self).eval_batch(lambda_nm, pairs, out)
    }
    fn is_reciprocal(&self) -> bool {
        (**self).is_reciprocal()
    }
}
