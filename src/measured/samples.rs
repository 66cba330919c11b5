//! [`SampleSet`]: a table of BRDF measurements stored as columns.

use crate::brdf::{Brdf, DirectionPairs};
use crate::spectrum::Channels;
use crate::{Error, Result};
use std::f64::consts::FRAC_PI_2;

/// Rows of (θi, φi, θv, φv) direction pairs, each with one value per channel
/// (mono, RGB or spectral) and a weight ≥ 0, stored as columns (struct of
/// arrays) so batched evaluation runs over contiguous slices.
///
/// Invariants (checked by [`SampleSet::new`]): all columns have the same
/// length; θ ∈ [0, π/2]; φ finite; values finite and ≥ 0; weights finite and
/// ≥ 0. The unit direction vectors are derived once, at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSet {
    theta_i: Vec<f64>,
    phi_i: Vec<f64>,
    theta_v: Vec<f64>,
    phi_v: Vec<f64>,
    channels: Channels,
    values: Vec<Vec<f64>>,
    weight: Vec<f64>,
    pairs: DirectionPairs,
}

impl SampleSet {
    /// A validated sample table. `values[c][k]` is channel `c` of pair `k`;
    /// `weight` defaults to 1 for every pair.
    pub fn new(
        theta_i: Vec<f64>,
        phi_i: Vec<f64>,
        theta_v: Vec<f64>,
        phi_v: Vec<f64>,
        channels: Channels,
        values: Vec<Vec<f64>>,
        weight: Option<Vec<f64>>,
    ) -> Result<Self> {
        let n = theta_i.len();
        if phi_i.len() != n || theta_v.len() != n || phi_v.len() != n {
            return Err(Error::Data("angle columns differ in length".into()));
        }
        if channels.is_empty() {
            return Err(Error::Data(
                "a sample table needs at least one channel".into(),
            ));
        }
        if values.len() != channels.len() {
            return Err(Error::Data(format!(
                "{} value columns for {} channels",
                values.len(),
                channels.len()
            )));
        }
        let weight = weight.unwrap_or_else(|| vec![1.0; n]);
        if weight.len() != n || values.iter().any(|v| v.len() != n) {
            return Err(Error::Data(
                "value or weight column differs in length".into(),
            ));
        }
        for k in 0..n {
            for (name, t) in [("theta_i", theta_i[k]), ("theta_v", theta_v[k])] {
                if !(0.0..=FRAC_PI_2).contains(&t) {
                    return Err(Error::Data(format!(
                        "sample {k}: {name} = {t} is outside [0, π/2]"
                    )));
                }
            }
            for (name, p) in [("phi_i", phi_i[k]), ("phi_v", phi_v[k])] {
                if !p.is_finite() {
                    return Err(Error::Data(format!("sample {k}: {name} is not finite")));
                }
            }
            if !(weight[k].is_finite() && weight[k] >= 0.0) {
                return Err(Error::Data(format!(
                    "sample {k}: weight {} is not a finite number ≥ 0",
                    weight[k]
                )));
            }
        }
        for (c, col) in values.iter().enumerate() {
            if let Some(k) = col.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(Error::Data(format!(
                    "sample {k}, channel {}: value {} is not a finite number ≥ 0",
                    channels.names()[c],
                    col[k]
                )));
            }
        }
        let pairs = DirectionPairs::from_angles(&theta_i, &phi_i, &theta_v, &phi_v);
        Ok(SampleSet {
            theta_i,
            phi_i,
            theta_v,
            phi_v,
            channels,
            values,
            weight,
            pairs,
        })
    }

    /// Samples of `brdf` at the given direction pairs, one value per channel.
    pub fn from_brdf(
        brdf: &dyn Brdf,
        theta_i: Vec<f64>,
        phi_i: Vec<f64>,
        theta_v: Vec<f64>,
        phi_v: Vec<f64>,
        channels: Channels,
        weight: Option<Vec<f64>>,
    ) -> Result<Self> {
        let pairs = DirectionPairs::from_angles(&theta_i, &phi_i, &theta_v, &phi_v);
        let values = (0..channels.len())
            .map(|c| {
                let mut out = vec![0.0; pairs.len()];
                brdf.eval_batch(channels.wavelength(c), pairs.as_ref(), &mut out);
                out
            })
            .collect();
        Self::new(theta_i, phi_i, theta_v, phi_v, channels, values, weight)
    }

    /// Number of direction pairs.
    #[must_use]
    pub fn len(&self) -> usize {
        self.theta_i.len()
    }

    /// True when the table holds no pairs.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.theta_i.is_empty()
    }

    /// The channel layout.
    #[must_use]
    pub fn channels(&self) -> &Channels {
        &self.channels
    }

    /// θi column.
    #[must_use]
    pub fn theta_i(&self) -> &[f64] {
        &self.theta_i
    }
    /// φi column.
    #[must_use]
    pub fn phi_i(&self) -> &[f64] {
        &self.phi_i
    }
    /// θv column.
    #[must_use]
    pub fn theta_v(&self) -> &[f64] {
        &self.theta_v
    }
    /// φv column.
    #[must_use]
    pub fn phi_v(&self) -> &[f64] {
        &self.phi_v
    }

    /// Values of channel `c`.
    #[must_use]
    pub fn values(&self, c: usize) -> &[f64] {
        &self.values[c]
    }

    /// All value columns, channel-major.
    #[must_use]
    pub fn all_values(&self) -> &[Vec<f64>] {
        &self.values
    }

    /// Weights (≥ 0) per pair.
    #[must_use]
    pub fn weight(&self) -> &[f64] {
        &self.weight
    }

    /// The unit direction vectors of the pairs.
    #[must_use]
    pub fn pairs(&self) -> &DirectionPairs {
        &self.pairs
    }

    /// The rows for which `keep(k)` holds, as a new table.
    #[must_use]
    pub fn filter(&self, mut keep: impl FnMut(usize) -> bool) -> SampleSet {
        let idx: Vec<usize> = (0..self.len()).filter(|&k| keep(k)).collect();
        self.select(&idx, |k| self.weight[k])
    }

    /// Every `stride`-th row from the first (a stride of 0 is taken as 1),
    /// as a new table.
    #[must_use]
    pub fn every(&self, stride: usize) -> SampleSet {
        let idx: Vec<usize> = (0..self.len()).step_by(stride.max(1)).collect();
        self.select(&idx, |k| self.weight[k])
    }

    /// The rows `idx` (in that order), each weight multiplied by the
    /// matching `scale` (≥ 0): a reweighted subsample whose weighted sums
    /// estimate the full table's.
    ///
    /// # Panics
    /// When `idx` and `scale` differ in length or an index is out of range.
    #[must_use]
    pub fn select_weighted(&self, idx: &[usize], scale: &[f64]) -> SampleSet {
        assert_eq!(idx.len(), scale.len(), "one scale per row");
        let mut out = self.select(idx, |k| self.weight[k]);
        for (w, s) in out.weight.iter_mut().zip(scale) {
            *w *= s.max(0.0);
        }
        out
    }

    /// The rows `idx` (in that order) with weights `weight(k)`. The
    /// direction vectors are copied, not recomputed (the same bits as
    /// computing them from the copied angles, without the trigonometry).
    fn select(&self, idx: &[usize], weight: impl Fn(usize) -> f64 + Sync) -> SampleSet {
        let p = &self.pairs;
        let mut cols: Vec<&[f64]> = vec![
            &p.wi_x,
            &p.wi_y,
            &p.wi_z,
            &p.wv_x,
            &p.wv_y,
            &p.wv_z,
            &self.theta_i,
            &self.phi_i,
            &self.theta_v,
            &self.phi_v,
        ];
        cols.extend(self.values.iter().map(Vec::as_slice));
        // a column a task: on a large table the rows picked lie on as many
        // cache lines, and the reads wait on memory
        let mut picked = crate::par::map_each(cols.len() + 1, |c| match cols.get(c) {
            Some(col) => idx.iter().map(|&k| col[k]).collect::<Vec<_>>(),
            None => idx.iter().map(|&k| weight(k)).collect(),
        })
        .into_iter();
        let mut next = || picked.next().unwrap_or_default();
        let pairs = DirectionPairs {
            wi_x: next(),
            wi_y: next(),
            wi_z: next(),
            wv_x: next(),
            wv_y: next(),
            wv_z: next(),
        };
        SampleSet {
            theta_i: next(),
            phi_i: next(),
            theta_v: next(),
            phi_v: next(),
            channels: self.channels.clone(),
            values: (0..self.values.len()).map(|_| next()).collect(),
            weight: next(),
            pairs,
        }
    }

    /// Drops the rows with θi or θv greater than `max_theta` (radians), as
    /// Ngan et al. (2005) did at 80°.
    #[must_use]
    pub fn with_max_theta(&self, max_theta: f64) -> SampleSet {
        self.filter(|k| self.theta_i[k] <= max_theta && self.theta_v[k] <= max_theta)
    }

    /// Replaces the value columns (same shape), validating them.
    pub fn with_values(&self, values: Vec<Vec<f64>>) -> Result<SampleSet> {
        SampleSet::new(
            self.theta_i.clone(),
            self.phi_i.clone(),
            self.theta_v.clone(),
            self.phi_v.clone(),
            self.channels.clone(),
            values,
            Some(self.weight.clone()),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `every(k)` is the table of rows 0, k, 2k, … — every column, the
    /// weights and the copied direction vectors the same bits as the full
    /// table's rows and as vectors computed from the angles — and
    /// `select_weighted` scales the weights it copies.
    #[test]
    fn every_and_select_copy_the_rows_they_pick() {
        let n = 103;
        let f = |a: f64, b: f64| (0..n).map(|k| a + b * k as f64).collect::<Vec<_>>();
        let t = SampleSet::new(
            f(0.01, 0.013),
            f(-3.0, 0.05),
            f(0.02, 0.011),
            f(0.1, 0.06),
            Channels::Rgb,
            vec![f(1.0, 0.5), f(2.0, 0.25), f(3.0, 0.125)],
            Some(f(0.5, 0.01)),
        )
        .unwrap();
        for k in [1, 2, 7, 103, 500] {
            let e = t.every(k);
            let rows: Vec<usize> = (0..n).step_by(k).collect();
            assert_eq!(e.len(), rows.len());
            let fresh = DirectionPairs::from_angles(e.theta_i(), e.phi_i(), e.theta_v(), e.phi_v());
            for (i, &r) in rows.iter().enumerate() {
                assert_eq!(e.theta_v()[i], t.theta_v()[r]);
                assert_eq!(e.phi_i()[i], t.phi_i()[r]);
                assert_eq!(e.values(2)[i], t.values(2)[r]);
                assert_eq!(e.weight()[i], t.weight()[r]);
                assert_eq!(e.pairs().wi(i), t.pairs().wi(r));
                assert_eq!(e.pairs().wv(i), fresh.wv(i));
            }
        }
        assert_eq!(t.every(0).len(), n);
        let w = t.select_weighted(&[5, 2], &[2.0, -1.0]);
        assert_eq!(w.weight(), &[2.0 * t.weight()[5], 0.0]);
        assert_eq!(w.values(0), &[t.values(0)[5], t.values(0)[2]]);
    }

    #[test]
    fn rejects_bad_rows() {
        let ok = || {
            (
                vec![0.1, 0.2],
                vec![0.0, 0.0],
                vec![0.3, 0.4],
                vec![1.0, 2.0],
            )
        };
        let (a, b, c, d) = ok();
        assert!(SampleSet::new(a, b, c, d, Channels::Mono, vec![vec![0.1, 0.2]], None).is_ok());
        let (a, b, c, d) = ok();
        let e = SampleSet::new(a, b, c, d, Channels::Mono, vec![vec![0.1, f64::NAN]], None)
            .unwrap_err();
        assert!(e.to_string().contains("sample 1"), "{e}");
        let (a, b, c, d) = ok();
        assert!(SampleSet::new(a, b, c, d, Channels::Mono, vec![vec![0.1, -1.0]], None).is_err());
        let (mut a, b, c, d) = ok();
        a[0] = 2.0;
        assert!(SampleSet::new(a, b, c, d, Channels::Mono, vec![vec![0.1, 0.2]], None).is_err());
        let (a, b, c, d) = ok();
        assert!(SampleSet::new(a, b, c, d, Channels::Rgb, vec![vec![0.1, 0.2]], None).is_err());
    }

    #[test]
    fn max_theta_filters() {
        let s = SampleSet::new(
            vec![0.1, 1.5],
            vec![0.0, 0.0],
            vec![0.3, 0.4],
            vec![1.0, 2.0],
            Channels::Mono,
            vec![vec![0.1, 0.2]],
            None,
        )
        .unwrap();
        let f = s.with_max_theta(80f64.to_radians());
        assert_eq!(f.len(), 1);
        assert_eq!(f.values(0), &[0.1]);
    }
}
