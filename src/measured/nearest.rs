//! [`NearestSampleBrdf`]: a measured sample table as a [`Brdf`], by
//! nearest-neighbour lookup over its direction pairs.

use crate::brdf::Brdf;
use crate::spectrum::{rgb_band, Channels};
use crate::SampleSet;
use glam::DVec3;

/// A [`Brdf`] that returns the values of the measured pair nearest to the
/// query, for tables that are not on a grid (ASTM gonioreflectometer files,
/// CSV).
///
/// - **Isotropy**: pairs are compared after rotating both directions about the
///   normal so that ωi has φ = 0, and reflecting about the plane of incidence
///   (|y| of ωv): the distance is |ωi − ωi,k|² + |ωv − ωv,k|² over those
///   canonical vectors. **Reciprocity**: the swapped query (ωv, ωi) is tried
///   too, and the nearer of the two wins.
/// - **Channels**: mono tables give their value at every λ; RGB tables use the
///   band mapping ([`rgb_band`]); spectral tables interpolate linearly in λ
///   between the two nearest wavelengths (constant beyond the ends).
/// - A query direction on or below the horizon gives 0.
/// - Cost: a linear scan, O(pairs) per evaluation — meant for the ~10³–10⁴ pairs
///   of gonioreflectometer tables, not for million-row CSVs.
#[derive(Debug, Clone)]
pub struct NearestSampleBrdf {
    samples: SampleSet,
    keys: Vec<[f64; 6]>,
}

/// The canonical form of a pair: ωi rotated to φ = 0 and ωv rotated with it,
/// reflected to y ≥ 0.
#[inline]
fn canonical(wi: DVec3, wv: DVec3) -> [f64; 6] {
    let rho = (wi.x * wi.x + wi.y * wi.y).sqrt();
    let (c, s) = if rho > 1e-12 {
        (wi.x / rho, wi.y / rho)
    } else {
        (1.0, 0.0)
    };
    let vx = c * wv.x + s * wv.y;
    let vy = -s * wv.x + c * wv.y;
    [rho, 0.0, wi.z, vx, vy.abs(), wv.z]
}

#[inline]
fn dist2(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl NearestSampleBrdf {
    /// A nearest-neighbour BRDF over `samples`; `None` for an empty table.
    #[must_use]
    pub fn new(samples: SampleSet) -> Option<Self> {
        if samples.is_empty() {
            return None;
        }
        let p = samples.pairs();
        let keys = (0..samples.len())
            .map(|k| canonical(p.wi(k), p.wv(k)))
            .collect();
        Some(NearestSampleBrdf { samples, keys })
    }

    /// The sample table.
    #[must_use]
    pub fn samples(&self) -> &SampleSet {
        &self.samples
    }

    /// Index of the pair nearest to (ωi, ωv), with reciprocity.
    #[must_use]
    pub fn nearest(&self, wi: DVec3, wv: DVec3) -> usize {
        let q = canonical(wi, wv);
        let r = canonical(wv, wi);
        let mut best = (f64::INFINITY, 0);
        for (k, key) in self.keys.iter().enumerate() {
            let d = dist2(&q, key).min(dist2(&r, key));
            if d < best.0 {
                best = (d, k);
            }
        }
        best.1
    }

    /// The value of pair `k` at wavelength λ (channel rules in the type docs).
    #[must_use]
    pub fn value_at(&self, k: usize, lambda_nm: f64) -> f64 {
        let s = &self.samples;
        match s.channels() {
            Channels::Mono => s.values(0)[k],
            Channels::Rgb => s.values(rgb_band(lambda_nm))[k],
            Channels::Spectral(l) => {
                let n = l.len();
                if n == 1 || lambda_nm.is_nan() || lambda_nm <= l[0] {
                    return s.values(0)[k];
                }
                if lambda_nm >= l[n - 1] {
                    return s.values(n - 1)[k];
                }
                let hi = l.partition_point(|&x| x <= lambda_nm).clamp(1, n - 1);
                let (a, b) = (l[hi - 1], l[hi]);
                let t = ((lambda_nm - a) / (b - a)).clamp(0.0, 1.0);
                let (va, vb) = (s.values(hi - 1)[k], s.values(hi)[k]);
                va + t * (vb - va)
            }
        }
    }
}

impl Brdf for NearestSampleBrdf {
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        if !(wi.z > 0.0 && wv.z > 0.0) {
            return 0.0;
        }
        self.value_at(self.nearest(wi, wv), lambda_nm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::spherical_to_dir;

    #[test]
    fn finds_the_rotated_and_swapped_pair() {
        let s = SampleSet::new(
            vec![0.2, 0.8],
            vec![0.0, 0.0],
            vec![0.5, 0.3],
            vec![3.0, 1.0],
            Channels::Spectral(vec![400.0, 500.0]),
            vec![vec![1.0, 10.0], vec![3.0, 30.0]],
            None,
        )
        .unwrap();
        let b = NearestSampleBrdf::new(s).unwrap();
        // Pair 1 rotated by 1 rad about the normal, reflected, and swapped.
        let wi = spherical_to_dir(0.8, 1.0);
        let wv = spherical_to_dir(0.3, 1.0 - 1.0);
        assert_eq!(b.nearest(wv, wi), 1);
        assert_eq!(b.eval_dir(450.0, wv, wi), 20.0);
        assert_eq!(b.eval_dir(300.0, wi, wv), 10.0);
        assert_eq!(b.eval_dir(450.0, wi, -wv), 0.0);
    }
}
