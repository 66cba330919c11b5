//! The fitting problem: geometry precomputed once per table, and the Gram
//! accumulation of the linear coefficients for given shape parameters.
//!
//! The model is R = ρd·b0 + ρs·(s1 + F0-mix of s2): b0 = 1/π (0 below the
//! horizon) and the specular bases s1, s2 depend only on the geometry and the
//! shape parameters. Everything that depends on the geometry alone — the lobe
//! cosine's logarithm for Phong; tan²θh, the masking term over
//! 4 cos θi cos θv cos⁴θh and Schlick's (1 − cos θd)⁵ for Cook–Torrance — is
//! computed here once, so an evaluation of the outer objective is one pass of
//! an exp (or a rational function) and a few multiply-adds per sample.

use super::linear::Gram;
use super::metric::Metric;
use crate::fastmath;
use crate::fresnel;
use crate::geometry::INV_PI;
use crate::microfacet::{Distribution, Masking};
use crate::models::{Lobe, Norm};
use crate::SampleSet;
use std::f64::consts::PI;

/// Samples per work item of the parallel accumulation.
const CHUNK: usize = 16 * 1024;

/// The specular part of the model, with its per-sample geometry.
#[derive(Debug, Clone)]
pub(crate) enum Specular {
    /// No specular lobe (Lambert).
    None,
    /// Phong: ln(cos α) per sample (−∞ where cos α ≤ 0).
    Phong {
        ln_c: Vec<f64>,
        lobe: Lobe,
        norm: Norm,
    },
    /// Cook–Torrance.
    CookTorrance(CtGeometry),
}

/// Per-sample geometry of the Cook–Torrance lobe.
#[derive(Debug, Clone)]
pub(crate) struct CtGeometry {
    pub d: Distribution,
    pub g: Masking,
    /// tan²θh.
    pub tan2_h: Vec<f64>,
    /// For V-cavity: G/(4 cos θi cos θv cos⁴θh); for Smith:
    /// 1/(4 cos θi cos θv cos⁴θh). 0 where the lobe vanishes.
    pub q: Vec<f64>,
    /// cos θi and cos θv (Smith only; empty otherwise).
    pub cos_i: Vec<f64>,
    pub cos_v: Vec<f64>,
    /// The Fresnel factor: Schlick's (1 − cos θd)⁵ (`schlick` true) or the
    /// fixed exact F per sample.
    pub fresnel: Vec<f64>,
    /// Whether `fresnel` holds Schlick's factor (F0 then mixes two bases).
    pub schlick: bool,
}

/// The table with its metric weights and precomputed geometry.
///
/// The samples are stored in their own order: sorted into buckets by how
/// long their specular basis stays non-negligible as the lobe sharpens, so
/// that for a shape parameter only a prefix holds samples whose basis exceeds
/// e^−[`NEGLIGIBLE`] — a Phong lobe c^f with f·ln c < −50, a Beckmann
/// exp(−tan²θh/m²) with tan²θh/m² > 50 — and the Gram sums skip the rest.
/// The diffuse parts of the sums do not depend on the shape and are
/// computed once.
#[derive(Debug, Clone)]
pub(crate) struct Problem<'a> {
    pub samples: &'a SampleSet,
    /// 1/π above the horizon, 0 on it (problem order).
    pub b0: Vec<f64>,
    /// Values per channel (problem order).
    pub y: Vec<Vec<f64>>,
    /// The table's weights (problem order).
    pub wt: Vec<f64>,
    /// cos θi (problem order) for the metrics that use it; empty for l2 and
    /// relative.
    pub cos_i: Vec<f64>,
    /// Metric weights: none (l2: the table's weights serve), one column
    /// shared by all channels (cosine), or one per channel; see
    /// [`Problem::weights`].
    pub w: Vec<Vec<f64>>,
    pub spec: Specular,
    /// Start of each activity bucket, and the total at the end.
    bucket_start: Vec<usize>,
    /// The shape-independent (diffuse) part of every channel's Gram matrix.
    static_part: Grams,
    /// For the linear metrics, per bucket boundary b and channel, sums over
    /// the samples from `bucket_start[b]` on (the tail a sharp lobe does not
    /// reach) of ω b0², ω b0 y, ω y², ω² b0⁴, ω² b0³ y, ω² b0² y² with ω the
    /// metric weight: the polish adds the tail's diffuse-only residuals from
    /// these instead of visiting it.
    tail: Vec<Vec<[f64; 6]>>,
}

/// A basis below e^−NEGLIGIBLE of its peak is left out of the search's sums
/// (the final polish uses every sample).
pub(crate) const NEGLIGIBLE: f64 = 50.0;
/// Number of activity buckets between the ends of the shape range.
const BUCKETS: usize = 48;
/// The shape range the buckets span (wider than any fitting range).
const PHONG_SPAN: (f64, f64) = (0.5, 1e8);
const CT_SPAN: (f64, f64) = (1e-7, 10.0);

/// Per-channel Gram accumulations for bases (b0, s1, s2).
pub(crate) type Grams = Vec<Gram<3>>;

impl<'a> Problem<'a> {
    /// Precomputes the geometry of `samples` for `spec`.
    pub fn new(samples: &'a SampleSet, metric: Metric, spec: SpecKind) -> Self {
        let p = samples.pairs();
        let n = samples.len();
        let y_max = samples
            .all_values()
            .iter()
            .flat_map(|c| c.iter())
            .fold(0.0f64, |a, &b| a.max(b));
        let floor = Metric::relative_floor(y_max);

        // Geometry in the table's order, and each sample's activity bucket.
        let mut ln_c = Vec::new();
        let mut ct: Option<CtGeometry> = None;
        let bucket: Vec<usize>;
        let never = BUCKETS + 1;
        match spec {
            SpecKind::None => {
                bucket = vec![never; n];
            }
            SpecKind::Phong { lobe, .. } => {
                let (lo, hi) = (PHONG_SPAN.0.ln(), PHONG_SPAN.1.ln());
                let step = (hi - lo) / BUCKETS as f64;
                ln_c = crate::par::map_collect(n, |k| {
                    let c = lobe.cosine(p.wi(k), p.wv(k));
                    if c > 0.0 {
                        c.ln()
                    } else {
                        f64::NEG_INFINITY
                    }
                });
                bucket = crate::par::map_collect(n, |k| {
                    // needed while f < F = NEGLIGIBLE / (−ln c); descending F
                    let l = ln_c[k];
                    if l == f64::NEG_INFINITY {
                        never
                    } else if l >= 0.0 {
                        0
                    } else {
                        let big_f = (NEGLIGIBLE / -l).ln();
                        ((hi - big_f) / step).floor().clamp(0.0, BUCKETS as f64) as usize
                    }
                });
            }
            SpecKind::CookTorrance {
                d,
                g,
                fixed_fresnel,
            } => {
                let geo = ct_geometry(samples, d, g, fixed_fresnel);
                let (lo, hi) = (CT_SPAN.0.ln(), CT_SPAN.1.ln());
                let step = (hi - lo) / BUCKETS as f64;
                let skips = matches!(d, Distribution::Beckmann);
                bucket = crate::par::map_collect(n, |k| {
                    // Beckmann: needed while m > M = sqrt(tan²θh / NEGLIGIBLE); ascending M
                    if geo.q[k] == 0.0 {
                        never
                    } else if !skips || geo.tan2_h[k] == 0.0 {
                        0
                    } else {
                        let big_m = (geo.tan2_h[k] / NEGLIGIBLE).sqrt().ln();
                        ((big_m - lo) / step).floor().clamp(0.0, BUCKETS as f64) as usize
                    }
                });
                ct = Some(geo);
            }
        }
        // Counting sort into buckets (stable).
        let mut count = vec![0usize; BUCKETS + 3];
        for &b in &bucket {
            count[b + 1] += 1;
        }
        for i in 1..count.len() {
            count[i] += count[i - 1];
        }
        let bucket_start = count.clone();
        let mut order = vec![0usize; n];
        let mut next = count;
        for (k, &b) in bucket.iter().enumerate() {
            order[next[b]] = k;
            next[b] += 1;
        }
        let permute = |v: &[f64]| crate::par::map_collect(n, |i| v[order[i]]);

        // cos θi only where the metric uses it (cosine, log)
        let cos_i = if matches!(metric, Metric::Cosine | Metric::Log) {
            permute(&p.wi_z)
        } else {
            Vec::new()
        };
        let b0: Vec<f64> = crate::par::map_collect(n, |i| {
            let k = order[i];
            if p.wi_z[k] > 0.0 && p.wv_z[k] > 0.0 {
                INV_PI
            } else {
                0.0
            }
        });
        let y: Vec<Vec<f64>> = samples.all_values().iter().map(|c| permute(c)).collect();
        let weights = samples.weight();
        // equal weights (the usual case) need no gather
        let wt = match weights.first() {
            Some(&w0) if weights.iter().all(|&x| x == w0) => vec![w0; n],
            _ => permute(weights),
        };
        let w = match metric {
            // l2's metric weights are the table's: no copy
            Metric::L2 => Vec::new(),
            Metric::Cosine => vec![crate::par::map_collect(n, |k| {
                metric.weight(wt[k], cos_i[k], 0.0, floor)
            })],
            Metric::Log | Metric::Relative => y
                .iter()
                .map(|yc| {
                    (0..n)
                        .map(|k| {
                            let ci = if cos_i.is_empty() { 1.0 } else { cos_i[k] };
                            metric.weight(wt[k], ci, yc[k], floor)
                        })
                        .collect()
                })
                .collect(),
        };
        let spec = match spec {
            SpecKind::None => Specular::None,
            SpecKind::Phong { lobe, norm } => Specular::Phong {
                ln_c: permute(&ln_c),
                lobe,
                norm,
            },
            SpecKind::CookTorrance { .. } => {
                // `ct` is set in the Cook–Torrance arm above
                let geo = ct.unwrap_or_else(|| {
                    ct_geometry(samples, Distribution::Beckmann, Masking::Vcavity, None)
                });
                let opt = |v: &[f64]| if v.is_empty() { Vec::new() } else { permute(v) };
                Specular::CookTorrance(CtGeometry {
                    tan2_h: permute(&geo.tan2_h),
                    q: permute(&geo.q),
                    cos_i: opt(&geo.cos_i),
                    cos_v: opt(&geo.cos_v),
                    fresnel: permute(&geo.fresnel),
                    ..geo
                })
            }
        };
        let mut pr = Problem {
            samples,
            b0,
            y,
            wt,
            cos_i,
            w,
            spec,
            bucket_start,
            static_part: Vec::new(),
            tail: Vec::new(),
        };
        pr.static_part = pr.diffuse_sums();
        if metric.is_linear() {
            pr.tail = pr.tail_sums();
        }
        pr
    }

    /// See [`Problem::tail`]: suffix sums over whole buckets.
    fn tail_sums(&self) -> Vec<Vec<[f64; 6]>> {
        let nb = self.bucket_start.len();
        let nc = self.channels();
        let mut per_bucket = vec![vec![[0.0f64; 6]; nc]; nb];
        for b in 0..nb - 1 {
            for c in 0..nc {
                let w = self.weights(c);
                let y = &self.y[c];
                let mut t = [0.0f64; 6];
                for k in self.bucket_start[b]..self.bucket_start[b + 1] {
                    let (om, b0, yk) = (w[k], self.b0[k], y[k]);
                    let ob = om * b0;
                    t[0] += ob * b0;
                    t[1] += ob * yk;
                    t[2] += om * yk * yk;
                    let o2b2 = ob * ob;
                    t[3] += o2b2 * b0 * b0;
                    t[4] += o2b2 * b0 * yk;
                    t[5] += o2b2 * yk * yk;
                }
                per_bucket[b][c] = t;
            }
        }
        // suffix sums: entry b covers bucket_start[b]..n
        for b in (0..nb - 1).rev() {
            for c in 0..nc {
                for i in 0..6 {
                    per_bucket[b][c][i] += per_bucket[b + 1][c][i];
                }
            }
        }
        per_bucket
    }

    /// The bucket boundary from which the samples are out of reach of a lobe
    /// with `shape`, and the tail sums from there, when the metric is linear.
    pub(crate) fn tail_from(&self, shape: f64) -> Option<(usize, &[[f64; 6]])> {
        if self.tail.is_empty() {
            return None;
        }
        let b = self.first_inactive_bucket(shape);
        Some((self.bucket_start[b], &self.tail[b]))
    }

    /// Number of leading samples whose specular basis may matter at `shape`.
    pub fn active_end(&self, shape: f64) -> usize {
        self.bucket_start[self.first_inactive_bucket(shape)]
    }

    /// The first bucket whose samples a lobe with `shape` cannot reach (0
    /// without a lobe; the "never" bucket of samples without any lobe is
    /// always after it).
    fn first_inactive_bucket(&self, shape: f64) -> usize {
        let b = match &self.spec {
            Specular::None => return 0,
            Specular::Phong { .. } => {
                let (lo, hi) = (PHONG_SPAN.0.ln(), PHONG_SPAN.1.ln());
                let step = (hi - lo) / BUCKETS as f64;
                ((hi - shape.ln()) / step).floor()
            }
            Specular::CookTorrance(_) => {
                let (lo, hi) = (CT_SPAN.0.ln(), CT_SPAN.1.ln());
                let step = (hi - lo) / BUCKETS as f64;
                ((shape.ln() - lo) / step).floor()
            }
        };
        let b = if b.is_nan() {
            BUCKETS as f64
        } else {
            b.clamp(0.0, BUCKETS as f64)
        } as usize;
        b + 1
    }

    /// A cheaper problem for the coarse scan: every sample that a lobe as
    /// sharp as `sharp` (a Phong f or a Cook–Torrance m) still reaches — the
    /// leading buckets — kept whole, and every `stride`-th of the others with
    /// its weight multiplied by `stride`, so each sum is estimated without
    /// bias and the samples that decide a sharp lobe are all there. Only the
    /// Gram sums use it ([`Problem::grams`]); the polish always runs on the
    /// full problem.
    pub fn subsample(&self, sharp: f64, stride: usize) -> Problem<'a> {
        let stride = stride.max(1);
        let n = self.b0.len();
        let keep_all = self.active_end(sharp);
        let mut idx: Vec<usize> = (0..keep_all).collect();
        idx.extend((keep_all..n).filter(|k| (k - keep_all) % stride == 0));
        let scale: Vec<f64> = idx
            .iter()
            .map(|&k| if k < keep_all { 1.0 } else { stride as f64 })
            .collect();
        let pick = |v: &[f64]| idx.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        let pick_w = |v: &[f64]| {
            idx.iter()
                .zip(&scale)
                .map(|(&k, s)| v[k] * s)
                .collect::<Vec<f64>>()
        };
        // bucket boundaries of the kept samples (idx is increasing, so the
        // bucket order is kept)
        let bucket_start = self
            .bucket_start
            .iter()
            .map(|&b| idx.partition_point(|&k| k < b))
            .collect();
        let spec = match &self.spec {
            Specular::None => Specular::None,
            Specular::Phong { ln_c, lobe, norm } => Specular::Phong {
                ln_c: pick(ln_c),
                lobe: *lobe,
                norm: *norm,
            },
            Specular::CookTorrance(g) => Specular::CookTorrance(CtGeometry {
                tan2_h: pick(&g.tan2_h),
                q: pick(&g.q),
                cos_i: if g.cos_i.is_empty() {
                    Vec::new()
                } else {
                    pick(&g.cos_i)
                },
                cos_v: if g.cos_v.is_empty() {
                    Vec::new()
                } else {
                    pick(&g.cos_v)
                },
                fresnel: pick(&g.fresnel),
                ..g.clone()
            }),
        };
        let mut sub = Problem {
            samples: self.samples,
            b0: pick(&self.b0),
            y: self.y.iter().map(|c| pick(c)).collect(),
            wt: pick_w(&self.wt),
            cos_i: if self.cos_i.is_empty() {
                Vec::new()
            } else {
                pick(&self.cos_i)
            },
            w: self.w.iter().map(|c| pick_w(c)).collect(),
            spec,
            bucket_start,
            static_part: Vec::new(),
            // the subsample is only scanned, never polished
            tail: Vec::new(),
        };
        sub.static_part = sub.diffuse_sums();
        sub
    }

    /// The diffuse (b0, y) parts of every channel's Gram matrix.
    fn diffuse_sums(&self) -> Grams {
        let n = self.b0.len();
        (0..self.channels())
            .map(|c| {
                let w = self.weights(c);
                let y = &self.y[c];
                let mut g = Gram::<3>::default();
                for k in 0..n {
                    let wb = w[k] * self.b0[k];
                    g.g[0][0] += wb * self.b0[k];
                    g.r[0] += wb * y[k];
                    g.yy += w[k] * y[k] * y[k];
                }
                g
            })
            .collect()
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.samples.channels().len()
    }

    /// Σ w over samples (per channel the same for shared weights).
    pub fn weight_sum(&self) -> f64 {
        self.samples.weight().iter().sum()
    }

    /// The specular bases (s1, s2) of sample `k` for the shape parameter
    /// `shape` (f for Phong, m for Cook–Torrance).
    #[inline(always)]
    pub(crate) fn spec_bases(&self, k: usize, shape: f64, norm_f: f64) -> (f64, f64) {
        match &self.spec {
            Specular::None => (0.0, 0.0),
            Specular::Phong { ln_c, .. } => (norm_f * fastmath::exp(shape * ln_c[k]), 0.0),
            Specular::CookTorrance(g) => {
                let q = g.q[k];
                if q == 0.0 {
                    return (0.0, 0.0);
                }
                let m2 = shape * shape;
                let t2 = g.tan2_h[k];
                let d = match g.d {
                    Distribution::Beckmann => fastmath::exp(-t2 / m2) / (PI * m2),
                    Distribution::Ggx => {
                        let t = m2 + t2;
                        m2 / (PI * t * t)
                    }
                };
                let gm = match g.g {
                    Masking::Vcavity => 1.0,
                    other => other.g(g.d, shape, g.cos_i[k], g.cos_v[k], 1.0, 1.0),
                };
                let bd = d * q * gm;
                if g.schlick {
                    (bd, bd * g.fresnel[k])
                } else {
                    (bd * g.fresnel[k], 0.0)
                }
            }
        }
    }

    /// The specular bases of sample `k` and their derivatives with respect to
    /// u = ln(shape): (s1, s2, ∂s1/∂u, ∂s2/∂u). Analytic for Phong and for
    /// Cook–Torrance with V-cavity G; a central difference in u (step 10⁻⁵)
    /// for the Smith terms, whose G depends on m.
    #[inline(always)]
    pub(crate) fn spec_bases_du(
        &self,
        k: usize,
        shape: f64,
        norm: (f64, f64),
    ) -> (f64, f64, f64, f64) {
        match &self.spec {
            Specular::None => (0.0, 0.0, 0.0, 0.0),
            Specular::Phong { ln_c, .. } => {
                let e = fastmath::exp(shape * ln_c[k]);
                if e == 0.0 {
                    return (0.0, 0.0, 0.0, 0.0);
                }
                // s = N(f) e^{f ln c};  ds/du = f (N' + N ln c) e^{f ln c}
                let s1 = norm.0 * e;
                (s1, 0.0, shape * (norm.1 + norm.0 * ln_c[k]) * e, 0.0)
            }
            Specular::CookTorrance(g) => {
                let (s1, s2) = self.spec_bases(k, shape, 1.0);
                if s1 == 0.0 && s2 == 0.0 {
                    return (0.0, 0.0, 0.0, 0.0);
                }
                if matches!(g.g, Masking::Vcavity) {
                    let m2 = shape * shape;
                    let t2 = g.tan2_h[k];
                    // d ln D / d ln m
                    let dl = match g.d {
                        Distribution::Beckmann => 2.0 * t2 / m2 - 2.0,
                        Distribution::Ggx => 2.0 - 4.0 * m2 / (m2 + t2),
                    };
                    (s1, s2, s1 * dl, s2 * dl)
                } else {
                    let h: f64 = 1e-5;
                    let (a1, a2) = self.spec_bases(k, shape * h.exp(), 1.0);
                    let (b1, b2) = self.spec_bases(k, shape * (-h).exp(), 1.0);
                    (s1, s2, (a1 - b1) / (2.0 * h), (a2 - b2) / (2.0 * h))
                }
            }
        }
    }

    /// The Phong normalisation N(f) and dN/df ((1, 0) for other models).
    pub(crate) fn norm_factor_d(&self, shape: f64) -> (f64, f64) {
        match &self.spec {
            Specular::Phong { lobe, norm, .. } => norm.factor(*lobe, shape),
            _ => (1.0, 0.0),
        }
    }

    /// The Phong normalisation N(f) (1 for other models).
    pub(crate) fn norm_factor(&self, shape: f64) -> f64 {
        self.norm_factor_d(shape).0
    }

    /// The specular bases of samples `range` into `s1`, `s2` (same length as
    /// the range), in a loop the compiler can vectorise.
    fn fill_bases(
        &self,
        shape: f64,
        norm_f: f64,
        range: std::ops::Range<usize>,
        s1: &mut [f64],
        s2: &mut [f64],
    ) {
        match &self.spec {
            Specular::None => {
                s1.fill(0.0);
                s2.fill(0.0);
            }
            Specular::Phong { ln_c, .. } => {
                for (o, &l) in s1.iter_mut().zip(&ln_c[range]) {
                    // l = −∞ (cos α ≤ 0) gives exactly 0
                    *o = norm_f * fastmath::exp(shape * l);
                }
                s2.fill(0.0);
            }
            Specular::CookTorrance(g)
                if matches!((g.d, g.g), (Distribution::Beckmann, Masking::Vcavity)) =>
            {
                let m2 = shape * shape;
                let (inv_m2, scale) = (1.0 / m2, 1.0 / (PI * m2));
                let (t2, q, fr) = (
                    &g.tan2_h[range.clone()],
                    &g.q[range.clone()],
                    &g.fresnel[range],
                );
                for k in 0..s1.len() {
                    let bd = fastmath::exp(-t2[k] * inv_m2) * scale * q[k];
                    if g.schlick {
                        s1[k] = bd;
                        s2[k] = bd * fr[k];
                    } else {
                        s1[k] = bd * fr[k];
                        s2[k] = 0.0;
                    }
                }
            }
            Specular::CookTorrance(_) => {
                for (i, k) in range.enumerate() {
                    let (a, b) = self.spec_bases(k, shape, norm_f);
                    s1[i] = a;
                    s2[i] = b;
                }
            }
        }
    }

    /// Accumulates the shape-dependent entries of the Gram matrices (those
    /// with s1 or s2) over samples `range`, for every channel.
    fn accumulate_range(&self, shape: f64, norm_f: f64, range: std::ops::Range<usize>) -> Grams {
        let nc = self.channels();
        let mut out = vec![Gram::<3>::default(); nc];
        let len = range.len();
        let mut s1 = vec![0.0; len];
        let mut s2 = vec![0.0; len];
        self.fill_bases(shape, norm_f, range.clone(), &mut s1, &mut s2);
        let b0 = &self.b0[range.clone()];
        let shared = self.w.len() <= 1;
        let mut gm = [0.0; 5];
        for (c, o) in out.iter_mut().enumerate() {
            let y = &self.y[c][range.clone()];
            let w = &self.weights(c)[range.clone()];
            let first = c == 0 || !shared;
            // Specialised loops: Phong (and a fixed Fresnel) has no second
            // basis, and only the first channel of shared weights needs the
            // Gram entries; the flags are constants inside each loop.
            let two = self.has_second_basis();
            let t = match (two, first) {
                (false, false) => lane_sums::<false, false>(w, b0, &s1, &s2, y),
                (false, true) => lane_sums::<false, true>(w, b0, &s1, &s2, y),
                (true, false) => lane_sums::<true, false>(w, b0, &s1, &s2, y),
                (true, true) => lane_sums::<true, true>(w, b0, &s1, &s2, y),
            };
            if first {
                gm = [t[2], t[3], t[4], t[5], t[6]];
            }
            o.g = [
                [0.0, gm[0], gm[1]],
                [gm[0], gm[2], gm[3]],
                [gm[1], gm[3], gm[4]],
            ];
            o.r = [0.0, t[0], t[1]];
        }
        out
    }

    /// The metric weights of channel `c`: the table's weights for l2, one
    /// column shared by all channels for cosine, or the channel's own.
    pub(crate) fn weights(&self, c: usize) -> &[f64] {
        match self.w.len() {
            0 => &self.wt,
            1 => &self.w[0],
            _ => &self.w[c],
        }
    }

    /// Whether the specular part has a second basis (Schlick's F0 mix).
    fn has_second_basis(&self) -> bool {
        matches!(&self.spec, Specular::CookTorrance(g) if g.schlick)
    }

    /// The error measures of a solution (DESIGN §7), from the problem's own
    /// bases in one pass: R_c = ρd_c·b0 + ρs_c·(F0_c·s1 + (1 − F0_c)·s2)
    /// (Schlick) or ρd_c·b0 + ρs_c·s1, the lobe evaluated once per sample for
    /// every channel. Matches [`crate::fit::errors`] on the fitted material
    /// to rounding (the lobe is below e^−50 of its peak where it is skipped).
    pub(crate) fn errors(
        &self,
        metric: Metric,
        floor: f64,
        shape: f64,
        rho_d: &[f64],
        rho_s: &[f64],
        f0: &[f64],
    ) -> super::FitErrors {
        let n = self.b0.len();
        let nc = self.channels();
        let active = self.active_end(shape);
        let norm_f = self.norm_factor(shape);
        let schlick = self.has_second_basis();
        let part = |range: std::ops::Range<usize>| -> [f64; 5] {
            let len = range.len();
            let (mut s1, mut s2) = (vec![0.0; len], vec![0.0; len]);
            let lobe_end = active.clamp(range.start, range.end);
            if lobe_end > range.start {
                let m = lobe_end - range.start;
                self.fill_bases(
                    shape,
                    norm_f,
                    range.start..lobe_end,
                    &mut s1[..m],
                    &mut s2[..m],
                );
            }
            let mut acc = [0.0; 5];
            for (i, k) in range.enumerate() {
                let w = self.wt[k];
                let ci = if self.cos_i.is_empty() {
                    1.0
                } else {
                    self.cos_i[k]
                };
                for c in 0..nc {
                    let spec = if schlick {
                        f0[c] * s1[i] + (1.0 - f0[c]) * s2[i]
                    } else {
                        s1[i]
                    };
                    let r = rho_d[c] * self.b0[k] + rho_s[c] * spec;
                    let y = self.y[c][k];
                    let e = r - y;
                    let m = metric.residual(r, y, ci, floor);
                    acc[0] += w * m * m;
                    acc[1] += w * e * e;
                    acc[2] += w * y * y;
                    acc[3] += w;
                    if w > 0.0 {
                        acc[4] = acc[4].max(e.abs());
                    }
                }
            }
            acc
        };
        super::FitErrors::from_sums(crate::par::chunked_reduce(
            n,
            1 << 15,
            || [0.0; 5],
            part,
            super::FitErrors::add_sums,
        ))
    }

    /// Gram matrices of every channel for the shape parameter `shape`.
    pub fn grams(&self, shape: f64) -> Grams {
        let n = self.active_end(shape);
        let norm_f = self.norm_factor(shape);
        let add = |mut a: Grams, b: Grams| {
            for (x, y) in a.iter_mut().zip(&b) {
                x.add(y);
            }
            a
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            if n > 2 * CHUNK {
                let chunks = n.div_ceil(CHUNK);
                let dynamic = (0..chunks)
                    .into_par_iter()
                    .map(|i| {
                        self.accumulate_range(shape, norm_f, i * CHUNK..((i + 1) * CHUNK).min(n))
                    })
                    .reduce(|| vec![Gram::<3>::default(); self.channels()], add);
                return add(dynamic, self.static_part.clone());
            }
        }
        add(
            self.accumulate_range(shape, norm_f, 0..n),
            self.static_part.clone(),
        )
    }
}

/// The sums Σ w y s1, Σ w y s2 and (when `FIRST`) Σ w s1 b0, Σ w s2 b0,
/// Σ w s1², Σ w s1 s2, Σ w s2² over the slices, in four independent lanes
/// so the compiler vectorises the reductions without reassociating one
/// chain; `TWO = false` skips every s2 term.
fn lane_sums<const TWO: bool, const FIRST: bool>(
    w: &[f64],
    b0: &[f64],
    s1: &[f64],
    s2: &[f64],
    y: &[f64],
) -> [f64; 7] {
    const L: usize = 4;
    let len = w.len();
    let blocks = len / L;
    let mut acc = [[0.0f64; L]; 7];
    for blk in 0..blocks {
        for l in 0..L {
            let k = blk * L + l;
            let (wk, a, b) = (w[k], b0[k], s1[k]);
            let wy = wk * y[k];
            let wb = wk * b;
            acc[0][l] += wy * b;
            if FIRST {
                acc[2][l] += wb * a;
                acc[4][l] += wb * b;
            }
            if TWO {
                let d = s2[k];
                let wd = wk * d;
                acc[1][l] += wy * d;
                if FIRST {
                    acc[3][l] += wd * a;
                    acc[5][l] += wb * d;
                    acc[6][l] += wd * d;
                }
            }
        }
    }
    let mut t = [0.0; 7];
    for (i, lanes) in acc.iter().enumerate() {
        t[i] = lanes.iter().sum();
    }
    for k in blocks * L..len {
        let (wk, a, b, d) = (w[k], b0[k], s1[k], s2[k]);
        let wy = wk * y[k];
        t[0] += wy * b;
        t[1] += wy * d;
        if FIRST {
            t[2] += wk * b * a;
            t[3] += wk * d * a;
            t[4] += wk * b * b;
            t[5] += wk * b * d;
            t[6] += wk * d * d;
        }
    }
    t
}

/// The Cook–Torrance geometry of every sample, in the table's order.
fn ct_geometry(
    samples: &SampleSet,
    d: Distribution,
    g: Masking,
    fixed_fresnel: Option<FixedFresnel>,
) -> CtGeometry {
    let p = samples.pairs();
    let n = samples.len();
    let mut geo = CtGeometry {
        d,
        g,
        tan2_h: Vec::with_capacity(n),
        q: Vec::with_capacity(n),
        cos_i: Vec::new(),
        cos_v: Vec::new(),
        fresnel: Vec::with_capacity(n),
        schlick: fixed_fresnel.is_none(),
    };
    let smith = !matches!(g, Masking::Vcavity);
    // (tan²θh, q, Fresnel factor) per sample, in parallel
    let rows = crate::par::map_collect(n, |k| {
        let (wi, wv) = (p.wi(k), p.wv(k));
        let (mut t2, mut q, mut fr) = (0.0, 0.0, 0.0);
        if wi.z > 0.0 && wv.z > 0.0 {
            let h = (wi + wv).normalize();
            let c2 = h.z * h.z;
            let c4 = c2 * c2;
            let v_h = wv.dot(h).clamp(0.0, 1.0);
            if c4 >= 1e-16 {
                t2 = (1.0 - c2).max(0.0) / c2;
                let gv = if smith {
                    1.0
                } else {
                    Masking::Vcavity.g(d, 1.0, wi.z, wv.z, h.z, v_h)
                };
                q = gv / (4.0 * wi.z * wv.z * c4);
            }
            fr = match fixed_fresnel {
                None => (1.0 - v_h).powi(5),
                Some(FixedFresnel::Dielectric(eta)) => fresnel::dielectric(eta, v_h),
                Some(FixedFresnel::Conductor(eta, kk)) => fresnel::conductor(eta, kk, v_h),
            };
        }
        [t2, q, fr]
    });
    for r in rows {
        geo.tan2_h.push(r[0]);
        geo.q.push(r[1]);
        geo.fresnel.push(r[2]);
    }
    if smith {
        geo.cos_i = p.wi_z.clone();
        geo.cos_v = p.wv_z.clone();
    }
    geo
}

/// Which specular lobe a problem is built for.
#[derive(Debug, Clone, Copy)]
pub(crate) enum SpecKind {
    None,
    Phong {
        lobe: Lobe,
        norm: Norm,
    },
    CookTorrance {
        d: Distribution,
        g: Masking,
        fixed_fresnel: Option<FixedFresnel>,
    },
}

/// An exact Fresnel term with fixed, channel-independent parameters.
#[derive(Debug, Clone, Copy)]
pub(crate) enum FixedFresnel {
    Dielectric(f64),
    Conductor(f64, f64),
}

/// Projects 3-basis Gram matrices onto the 2 bases (b0, s1 + mix·s2 ...):
/// basis 1 becomes a·s1 + b·s2.
#[must_use]
pub(crate) fn mix(g3: &Gram<3>, a: f64, b: f64) -> Gram<2> {
    let t = [[1.0, 0.0, 0.0], [0.0, a, b]];
    let mut g2 = Gram::<2>::default();
    for i in 0..2 {
        for j in 0..2 {
            let mut s = 0.0;
            for p in 0..3 {
                for q in 0..3 {
                    s += t[i][p] * g3.g[p][q] * t[j][q];
                }
            }
            g2.g[i][j] = s;
        }
        g2.r[i] = (0..3).map(|p| t[i][p] * g3.r[p]).sum();
    }
    g2.yy = g3.yy;
    g2
}
