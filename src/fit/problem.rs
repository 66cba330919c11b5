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
    Phong { ln_c: Vec<f64>, lobe: Lobe, norm: Norm },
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
#[derive(Debug, Clone)]
pub(crate) struct Problem<'a> {
    pub samples: &'a SampleSet,
    /// 1/π above the horizon, 0 on it.
    pub b0: Vec<f64>,
    /// Metric weights: one column shared by all channels, or one per channel.
    pub w: Vec<Vec<f64>>,
    pub spec: Specular,
}

/// Per-channel Gram accumulations for bases (b0, s1, s2).
pub(crate) type Grams = Vec<Gram<3>>;

impl<'a> Problem<'a> {
    /// Precomputes the geometry of `samples` for `spec_kind`.
    pub fn new(samples: &'a SampleSet, metric: Metric, spec: SpecKind) -> Self {
        let p = samples.pairs();
        let n = samples.len();
        let cos_i: Vec<f64> = p.wi_z.clone();
        let b0: Vec<f64> = (0..n)
            .map(|k| if p.wi_z[k] > 0.0 && p.wv_z[k] > 0.0 { INV_PI } else { 0.0 })
            .collect();
        let y_max = samples
            .all_values()
            .iter()
            .flat_map(|c| c.iter())
            .fold(0.0f64, |a, &b| a.max(b));
        let floor = Metric::relative_floor(y_max);
        let wt = samples.weight();
        let w = match metric {
            Metric::L2 | Metric::Cosine => vec![(0..n)
                .map(|k| metric.weight(wt[k], cos_i[k], 0.0, floor))
                .collect()],
            Metric::Log | Metric::Relative => (0..samples.channels().len())
                .map(|c| {
                    let y = samples.values(c);
                    (0..n)
                        .map(|k| metric.weight(wt[k], cos_i[k], y[k], floor))
                        .collect()
                })
                .collect(),
        };
        let spec = match spec {
            SpecKind::None => Specular::None,
            SpecKind::Phong { lobe, norm } => Specular::Phong {
                ln_c: (0..n)
                    .map(|k| {
                        let c = lobe.cosine(p.wi(k), p.wv(k));
                        if c > 0.0 {
                            c.ln()
                        } else {
                            f64::NEG_INFINITY
                        }
                    })
                    .collect(),
                lobe,
                norm,
            },
            SpecKind::CookTorrance { d, g, fixed_fresnel } => {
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
                for k in 0..n {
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
                            Some(FixedFresnel::Conductor(eta, kk)) => {
                                fresnel::conductor(eta, kk, v_h)
                            }
                        };
                    }
                    geo.tan2_h.push(t2);
                    geo.q.push(q);
                    geo.fresnel.push(fr);
                    if smith {
                        geo.cos_i.push(wi.z);
                        geo.cos_v.push(wv.z);
                    }
                }
                Specular::CookTorrance(geo)
            }
        };
        Problem {
            samples,
            b0,
            w,
            spec,
        }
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

    /// The Phong normalisation N(f) (1 for other models).
    pub(crate) fn norm_factor(&self, shape: f64) -> f64 {
        match &self.spec {
            Specular::Phong { lobe, norm, .. } => norm.factor(*lobe, shape).0,
            _ => 1.0,
        }
    }

    /// The specular bases of samples `range` into `s1`, `s2` (same length as
    /// the range), in a loop the compiler can vectorise.
    fn fill_bases(&self, shape: f64, norm_f: f64, range: std::ops::Range<usize>, s1: &mut [f64], s2: &mut [f64]) {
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
            Specular::CookTorrance(g) if matches!((g.d, g.g), (Distribution::Beckmann, Masking::Vcavity)) => {
                let m2 = shape * shape;
                let (inv_m2, scale) = (1.0 / m2, 1.0 / (PI * m2));
                let (t2, q, fr) = (&g.tan2_h[range.clone()], &g.q[range.clone()], &g.fresnel[range]);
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

    /// Accumulates the Gram matrices of bases (b0, s1, s2) over samples
    /// `range` for every channel.
    fn accumulate_range(&self, shape: f64, norm_f: f64, range: std::ops::Range<usize>) -> Grams {
        let nc = self.channels();
        let mut out = vec![Gram::<3>::default(); nc];
        let ys = self.samples.all_values();
        let len = range.len();
        let mut s1 = vec![0.0; len];
        let mut s2 = vec![0.0; len];
        self.fill_bases(shape, norm_f, range.clone(), &mut s1, &mut s2);
        let b0 = &self.b0[range.clone()];
        if self.w.len() == 1 {
            // Shared weights: one Gram matrix, per-channel right-hand sides.
            // Four independent lanes per sum let the compiler vectorise the
            // reductions without reassociating a single chain.
            let w = &self.w[0][range.clone()];
            const L: usize = 4;
            let mut g = [[0.0; L]; 6];
            let blocks = len / L;
            for blk in 0..blocks {
                for l in 0..L {
                    let k = blk * L + l;
                    let (wk, a, b, c) = (w[k], b0[k], s1[k], s2[k]);
                    g[0][l] += wk * a * a;
                    g[1][l] += wk * a * b;
                    g[2][l] += wk * a * c;
                    g[3][l] += wk * b * b;
                    g[4][l] += wk * b * c;
                    g[5][l] += wk * c * c;
                }
            }
            let mut gs = [0.0; 6];
            for (i, lanes) in g.iter().enumerate() {
                gs[i] = lanes.iter().sum();
            }
            for k in blocks * L..len {
                let (wk, a, b, c) = (w[k], b0[k], s1[k], s2[k]);
                gs[0] += wk * a * a;
                gs[1] += wk * a * b;
                gs[2] += wk * a * c;
                gs[3] += wk * b * b;
                gs[4] += wk * b * c;
                gs[5] += wk * c * c;
            }
            let gm = [[gs[0], gs[1], gs[2]], [gs[1], gs[3], gs[4]], [gs[2], gs[4], gs[5]]];
            for (c, o) in out.iter_mut().enumerate() {
                let y = &ys[c][range.clone()];
                let mut acc = [[0.0; L]; 4];
                for blk in 0..blocks {
                    for l in 0..L {
                        let k = blk * L + l;
                        let wy = w[k] * y[k];
                        acc[0][l] += wy * b0[k];
                        acc[1][l] += wy * s1[k];
                        acc[2][l] += wy * s2[k];
                        acc[3][l] += wy * y[k];
                    }
                }
                let mut a = [0.0; 4];
                for (i, lanes) in acc.iter().enumerate() {
                    a[i] = lanes.iter().sum();
                }
                for k in blocks * L..len {
                    let wy = w[k] * y[k];
                    a[0] += wy * b0[k];
                    a[1] += wy * s1[k];
                    a[2] += wy * s2[k];
                    a[3] += wy * y[k];
                }
                o.g = gm;
                o.r = [a[0], a[1], a[2]];
                o.yy = a[3];
            }
        } else {
            for (i, k) in range.enumerate() {
                let b = [b0[i], s1[i], s2[i]];
                for (c, o) in out.iter_mut().enumerate() {
                    let wk = self.w[c][k];
                    let y = ys[c][k];
                    for p in 0..3 {
                        for q in p..3 {
                            o.g[p][q] += wk * b[p] * b[q];
                        }
                        o.r[p] += wk * b[p] * y;
                    }
                    o.yy += wk * y * y;
                }
            }
            for o in &mut out {
                for p in 0..3 {
                    for q in 0..p {
                        o.g[p][q] = o.g[q][p];
                    }
                }
            }
        }
        out
    }

    /// Gram matrices of every channel for the shape parameter `shape`.
    pub fn grams(&self, shape: f64) -> Grams {
        let n = self.samples.len();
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
                return (0..chunks)
                    .into_par_iter()
                    .map(|i| self.accumulate_range(shape, norm_f, i * CHUNK..((i + 1) * CHUNK).min(n)))
                    .reduce(|| vec![Gram::<3>::default(); self.channels()], add);
            }
        }
        let _ = add;
        self.accumulate_range(shape, norm_f, 0..n)
    }
}

/// Which specular lobe a problem is built for.
#[derive(Debug, Clone, Copy)]
pub(crate) enum SpecKind {
    None,
    Phong { lobe: Lobe, norm: Norm },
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
