//! The fitting problem of one model: the table's geometry computed once
//! through the model's own [`FitModel::geom`], and the Gram sums of the
//! linear coefficients for given shape values.
//!
//! The model is R = ρd·b0 + Σₗ ρsₗ·(Aₗ + t·Bₗ): b0 = 1/π (0 below the
//! horizon); the lobe parts Aₗ, Bₗ come from [`FitModel::lobe`] at lobe l's
//! shape values. The raw bases (b0, A₁, B₁, A₂, B₂, …) are accumulated into a
//! Gram matrix per channel; the objective projects it onto (ρd, ρs₁, ρs₂)
//! for a mix value t.
//!
//! The samples are stored in their own order: sorted into buckets by the
//! model's [`FitModel::reach`], so that at a shape whose sharpness is s only
//! the prefix of samples with reach·s ≤ [`NEGLIGIBLE`] holds lobe values
//! above e^−50 of the lobe's scale, and the sums skip the rest. The diffuse
//! parts of the sums do not depend on the shape and are computed once.

use super::linear::Gram;
use super::metric::Metric;
use crate::bases::FitModel;
use crate::geometry::INV_PI;
use crate::simd::LANES;
use crate::SampleSet;

/// Samples per work item of the parallel accumulation.
const CHUNK: usize = 16 * 1024;

/// At most this many raw bases: b0 and two parts for each of two lobes.
pub(crate) const MAX_RAW: usize = 5;
/// At most this many lobes.
pub const MAX_LOBES: usize = 2;
/// At most this many shape parameters per lobe (a model's table holds no
/// more: `every_model_has_at_most_max_shapes`).
pub(crate) const MAX_SHAPES: usize = 3;

/// Per-channel Gram accumulations of the raw bases.
pub(crate) type Grams = Vec<Gram<MAX_RAW>>;

/// A lobe below e^−NEGLIGIBLE of its scale is left out of the search's sums
/// (the final error pass and the polish of a non-linear metric visit every
/// sample).
pub(crate) const NEGLIGIBLE: f64 = 50.0;
/// The table with its metric weights and precomputed geometry.
#[derive(Debug, Clone)]
pub(crate) struct Problem<'a, M: FitModel> {
    pub samples: &'a SampleSet,
    pub opts: M::Options,
    /// Number of specular lobes (0 for a model without a lobe).
    pub lobes: usize,
    /// Whether the lobes carry the mix part B.
    pub mix: bool,
    /// The model's geometry per sample (problem order).
    pub geo: Vec<M::Geom>,
    /// The first row below the horizon (they are sorted last): the diffuse
    /// basis b0 is 1/π before it and 0 from it on (see [`Problem::b0`]).
    pub above: usize,
    /// Values per channel (problem order).
    pub y: Vec<Vec<f64>>,
    /// The table's weights (problem order).
    pub wt: Vec<f64>,
    /// cos θi (problem order) for the metrics that use it; empty for l2 and
    /// relative.
    pub cos_i: Vec<f64>,
    /// Metric weights: none (l2: the table's weights serve), one column
    /// shared by all channels (cosine), or one per channel.
    pub w: Vec<Vec<f64>>,
    /// The floor of the relative metric.
    pub floor: f64,
    /// Start of each reach bucket, and the total at the end.
    bucket_start: Vec<usize>,
    /// The table row of each problem row (kept for tests).
    #[cfg(test)]
    order: Vec<usize>,
    /// The shape-independent (diffuse) part of every channel's Gram matrix,
    /// computed at the first [`Problem::grams`] (the whole table of a large
    /// fit is searched on its subsample and never asks).
    static_part: std::sync::OnceLock<Grams>,
    /// The metric the weights are for.
    metric: Metric,
    /// For the linear metrics, the sums from which the polish adds the
    /// diffuse-only residuals of the samples no lobe reaches: computed at
    /// the first [`Problem::tail_from`], from [`TAIL_MARGIN`] buckets below
    /// the one asked for (an empty `Tail` for a problem that keeps none).
    tail: std::sync::OnceLock<Tail>,
}

/// How far below the first boundary asked for the lazily computed tail
/// sums start: an octave of reach ([`PER_OCTAVE`] boundaries), so a polish
/// that sharpens its lobe by up to 2× still finds them. (A lobe sharper
/// still is served too, and exactly: its pass visits the rows between its
/// reach and the sums' start as rows out of reach, diffuse only. A wider
/// lobe's boundary is above the first.) The search of a large table runs
/// on its subsample, so the table's tail is first asked for at the
/// polish's start: sums from there, not from the first boundary, skip most
/// of the rows the lobe reaches (47% of the 1M-row Phong table).
const TAIL_MARGIN: usize = PER_OCTAVE;

/// The samples no lobe reaches, from [`Problem::tail_from`].
pub(crate) struct TailView<'p> {
    /// The first of them (they run to the end).
    pub end: usize,
    /// Their centred sums per channel (see [`Tail`]).
    pub sums: &'p [[f64; 3]],
    /// The reference diffuse per channel.
    pub reference: &'p [f64],
    /// Per channel, the sums of those above the horizon that the
    /// covariance pass needs (see [`CovTail`]).
    pub cov: &'p [CovTail],
    /// Per channel, the same sums of the rows below the horizon.
    pub below: &'p [CovTail],
}

/// Per bucket boundary b (from a first one on) and channel c, sums over
/// the samples from
/// `bucket_start[b]` on of ω b0², ω b0 u, ω u² with u = y − r₀(c)·b0 (ω the
/// metric weight). Centred on a reference diffuse r₀ near the fitted one, the
/// residual sum Σ ω (ρd b0 − y)² = d² Σω b0² − 2d Σω b0 u + Σω u² with
/// d = ρd − r₀ suffers no cancellation: uncentred, Σ ω y² − … loses every
/// digit below 10⁻¹⁶·Σ ω y², which on a noiseless table is all of it.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tail {
    /// The first bucket boundary the sums cover: `sums[i]` and `cov[i]`
    /// are from boundary `first + i`.
    pub first: usize,
    /// r₀ per channel: the diffuse least-squares fit to the quarter of the
    /// samples that lobes reach least.
    pub reference: Vec<f64>,
    /// Indexed [bucket boundary][channel].
    pub sums: Vec<Vec<[f64; 3]>>,
    /// Indexed [bucket boundary][channel]: the rows from `bucket_start[b]`
    /// up to the horizon (the first row below it), where b0 = 1/π.
    pub cov: Vec<Vec<CovTail>>,
    /// Per channel: the rows below the horizon, where b0 = 0.
    pub below: Vec<CovTail>,
}

/// What the covariance pass adds up over rows whose Jacobian rows hold the
/// diffuse entry alone (see `polish::accumulate_all`), for one channel and
/// a set of rows with one diffuse basis b0, u = y − r₀·b0 as in [`Tail`]:
/// under a linear metric the residual is s·(ρd b0 − y) with s the metric's
/// derivative, so every sum of the pass is a quadratic in ρd over these,
/// and the largest |ρd b0 − y| is at the smallest or the largest y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CovTail {
    /// Σ w, Σ w u, Σ w u² over the rows whose s is not 0 (the pass's
    /// noise-model moments), w the table's weight.
    pub on: [f64; 3],
    /// Σ w, Σ w u, Σ w u² over every row (the error measures).
    pub all: [f64; 3],
    /// Σ ω², ω = w·s² the metric weight (the sandwich's Bₐ and B_b).
    pub om2: f64,
    /// Σ w y².
    pub wy2: f64,
    /// The smallest and the largest y of weight ≠ 0 (+∞ and −∞ for none).
    pub y_lo: f64,
    pub y_hi: f64,
}

impl Default for CovTail {
    fn default() -> Self {
        CovTail {
            on: [0.0; 3],
            all: [0.0; 3],
            om2: 0.0,
            wy2: 0.0,
            y_lo: f64::INFINITY,
            y_hi: f64::NEG_INFINITY,
        }
    }
}

impl CovTail {
    fn merge(&mut self, o: &CovTail) {
        for i in 0..3 {
            self.on[i] += o.on[i];
            self.all[i] += o.all[i];
        }
        self.om2 += o.om2;
        self.wy2 += o.wy2;
        self.y_lo = self.y_lo.min(o.y_lo);
        self.y_hi = self.y_hi.max(o.y_hi);
    }
}

/// The sums of one channel over a run of rows with one diffuse basis b0
/// for [`Tail`] (`t`) and [`CovTail`] (the rest), in [`LANES`] lanes of
/// independent sums without branches (selects), run inside the AVX2 path:
/// on the Phong 1M fit 11.5M instructions fewer than one sum per row
/// added in order (callgrind, README "What changed for speed").
struct RunLanes {
    t: [[f64; LANES]; 3],
    on: [[f64; LANES]; 3],
    all: [[f64; LANES]; 3],
    om2: [f64; LANES],
    wy2: [f64; LANES],
    lo: [f64; LANES],
    hi: [f64; LANES],
}

impl RunLanes {
    fn new() -> RunLanes {
        RunLanes {
            t: [[0.0; LANES]; 3],
            on: [[0.0; LANES]; 3],
            all: [[0.0; LANES]; 3],
            om2: [0.0; LANES],
            wy2: [0.0; LANES],
            lo: [f64::INFINITY; LANES],
            hi: [f64::NEG_INFINITY; LANES],
        }
    }

    /// Adds to lane `l` one row: weight `w`, metric weight `om`, value `y`,
    /// metric derivative `s`; u = y − r₀·b0.
    #[inline(always)]
    fn add(&mut self, l: usize, [w, om, y, s]: [f64; 4], b0: f64, r0: f64) {
        let u = y - r0 * b0;
        self.t[0][l] += om * b0 * b0;
        self.t[1][l] += om * b0 * u;
        self.t[2][l] += om * u * u;
        // rows of weight 0 are left out, as in the pass
        let keep = w != 0.0;
        let wo = if keep && s * s > 0.0 { w } else { 0.0 };
        self.on[0][l] += wo;
        self.on[1][l] += wo * u;
        self.on[2][l] += wo * u * u;
        self.all[0][l] += w;
        self.all[1][l] += w * u;
        self.all[2][l] += w * u * u;
        self.om2[l] += om * om;
        self.wy2[l] += w * y * y;
        self.lo[l] = if keep && y < self.lo[l] {
            y
        } else {
            self.lo[l]
        };
        self.hi[l] = if keep && y > self.hi[l] {
            y
        } else {
            self.hi[l]
        };
    }

    fn finish(self) -> RunTail {
        let sum = |v: [f64; LANES]| v.iter().sum::<f64>();
        let cov = CovTail {
            on: self.on.map(sum),
            all: self.all.map(sum),
            om2: sum(self.om2),
            wy2: sum(self.wy2),
            y_lo: self.lo.iter().fold(f64::INFINITY, |a, &b| a.min(b)),
            y_hi: self.hi.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)),
        };
        (self.t.map(sum), cov)
    }
}

/// One channel's sums over a run of rows: the [`Tail`] part and the
/// [`CovTail`] part.
type RunTail = ([f64; 3], CovTail);

/// One channel's columns over a run of rows (see [`run_sums`]).
struct RunRows<'a> {
    /// Metric weights.
    om: &'a [f64],
    /// The table's weights.
    wt: &'a [f64],
    y: &'a [f64],
    /// cos θi, empty where the metric does not use it.
    cos_i: &'a [f64],
}

/// The [`RunLanes`] sums of `rows` (one diffuse basis `b0` over them,
/// reference diffuse `r0`) under `metric`, a linear one: its derivative
/// does not depend on the model value. `COS`: the derivative reads
/// `rows.cos_i`, of the rows' length (else cos θi = 1). Inlined where
/// `metric` is a constant, so that the derivative's `match` folds away.
#[inline(always)]
fn run_sums<const COS: bool>(
    rows: &RunRows<'_>,
    b0: f64,
    r0: f64,
    metric: Metric,
    floor: f64,
) -> RunTail {
    let n = rows.y.len();
    let (om, wt, y) = (&rows.om[..n], &rows.wt[..n], rows.y);
    // (without `COS` a column of the same length stands in, unread)
    let ci = if COS { &rows.cos_i[..n] } else { wt };
    let row = |w: f64, om: f64, y: f64, c: f64| {
        let c = if COS { c } else { 1.0 };
        [w, om, y, metric.residual_derivative(0.0, y, c, floor)]
    };
    let mut acc = RunLanes::new();
    let blocks = om
        .chunks_exact(LANES)
        .zip(wt.chunks_exact(LANES))
        .zip(y.chunks_exact(LANES))
        .zip(ci.chunks_exact(LANES));
    for (((om, wt), y), ci) in blocks {
        for l in 0..LANES {
            acc.add(l, row(wt[l], om[l], y[l], ci[l]), b0, r0);
        }
    }
    for k in n - n % LANES..n {
        acc.add(0, row(wt[k], om[k], y[k], ci[k]), b0, r0);
    }
    acc.finish()
}

/// Reach buckets per octave: the boundaries are 2^e·(1 + j/4), read off a
/// reach's exponent and two leading mantissa bits (exact, and no logarithm
/// in the set-up's per-sample pass).
const PER_OCTAVE: usize = 4;
/// The octaves of finite buckets: reach in [2^MIN_EXP, 2^MAX_EXP) — about
/// 7·10⁻¹⁵ to 10⁶; below goes to bucket 0, above to the last finite one.
const MIN_EXP: i32 = -47;
const MAX_EXP: i32 = 20;
/// Number of finite reach buckets.
pub(crate) const BUCKETS: usize = (MAX_EXP - MIN_EXP) as usize * PER_OCTAVE;

/// The sort key of the rows below the horizon (after every reach bucket
/// and the rows where the lobe is exactly 0): b0 = 0 from its start on.
pub(crate) const BELOW: usize = BUCKETS + 2;

/// The table's rows stably sorted by the reach of the model's lobe, those
/// below the horizon last.
struct Sorted<G> {
    /// The model's geometry in the sorted order.
    geo: Vec<G>,
    /// The columns given to [`sort_rows`], in the sorted order.
    columns: Vec<Vec<f64>>,
    /// The table row of each sorted row.
    #[cfg(test)]
    order: Vec<usize>,
    /// The start of each key 0..=[`BELOW`] in the sorted order, and the
    /// number of rows at the end.
    bucket_start: Vec<usize>,
}

/// Rows per work item of [`value_range`].
const SCAN_CHUNK: usize = 64 * 1024;

/// The largest value of any channel (0 for none above it), and whether
/// every weight equals the first: one parallel pass over the columns, in
/// loops without early exits that the compiler vectorises (the values are
/// finite, see `check_fittable`, so a comparison is a maximum).
fn value_range(samples: &SampleSet) -> (f64, bool) {
    let (values, weights) = (samples.all_values(), samples.weight());
    let w0 = weights.first().copied().unwrap_or(0.0);
    crate::par::chunked_reduce(
        samples.len(),
        SCAN_CHUNK,
        || (0.0, true),
        |r| {
            let most = |c: &[f64]| {
                let mut lanes = [0.0f64; 8];
                let mut parts = c.chunks_exact(8);
                for group in &mut parts {
                    for (m, &v) in lanes.iter_mut().zip(group) {
                        *m = if v > *m { v } else { *m };
                    }
                }
                let rest = parts.remainder().iter().fold(0.0f64, |a, &b| a.max(b));
                lanes.iter().fold(rest, |a, &b| a.max(b))
            };
            let y_max = values
                .iter()
                .map(|c| most(&c[r.clone()]))
                .fold(0.0, f64::max);
            let same = weights[r].iter().fold(true, |a, &w| a & (w == w0));
            (y_max, same)
        },
        |a, b| (a.0.max(b.0), a.1 && b.1),
    )
}

/// Rows per block of the set-up's first pass (a power of two; small enough
/// that the allocator reuses the blocks' memory from one fit to the next).
const BLOCK_BITS: u32 = 13;

/// The model's geometry, the sort key and the count of each key of the
/// pairs of one block.
struct Block<G> {
    geo: Vec<G>,
    key: Vec<u16>,
    /// Rows per key 0..=[`BELOW`].
    count: Vec<usize>,
}

/// The model's geometry and the sort key of pairs `start..start + len`: the
/// default geometry and key [`BELOW`] where a pair is below the horizon,
/// key `BUCKETS + 1` for a model without a lobe. The geometry is computed
/// for every pair first, in a loop without branches that the compiler
/// vectorises (a model's geometry is plain arithmetic on any directions).
#[inline(always)]
fn block<M: FitModel>(
    opts: &M::Options,
    p: &crate::brdf::DirectionPairs,
    start: usize,
    len: usize,
) -> Block<M::Geom> {
    let mut geo = vec![M::Geom::default(); len];
    if M::HAS_LOBE {
        M::geoms(opts, p, start, &mut geo);
    }
    let mut key = vec![0u16; len];
    let (iz, vz) = (&p.wi_z[start..start + len], &p.wv_z[start..start + len]);
    for (i, (k, g)) in key.iter_mut().zip(geo.iter_mut()).enumerate() {
        // selects, not branches (the keys are at most BELOW = 270, well
        // inside u16)
        let above = (iz[i] > 0.0) & (vz[i] > 0.0);
        let b = if M::HAS_LOBE {
            bucket_of(M::reach(opts, g))
        } else {
            BUCKETS + 1
        };
        *k = if above { b as u16 } else { BELOW as u16 };
        *g = if above { *g } else { M::Geom::default() };
    }
    let mut count = vec![0usize; BELOW + 1];
    for &k in &key {
        count[usize::from(k)] += 1;
    }
    Block { geo, key, count }
}

/// Sorts the rows of `p` by reach bucket, and `columns` (one value per
/// row each) with them: a counting sort, with one parallel pass for the
/// keys, their counts per block and the geometry, and one to scatter the
/// geometry and the columns to their places (the geometry on one thread,
/// the columns on another, each placing the rows from the keys as it
/// goes: no array of places is stored).
fn sort_rows<M: FitModel>(
    opts: &M::Options,
    p: &crate::brdf::DirectionPairs,
    columns: &[&[f64]],
) -> Sorted<M::Geom> {
    let n = p.len();
    let size = 1usize << BLOCK_BITS;
    let blocks: Vec<Block<M::Geom>> = crate::par::map_each(n.div_ceil(size), |b| {
        let start = b * size;
        crate::simd::wide(
            #[inline(always)]
            || block::<M>(opts, p, start, size.min(n - start)),
        )
    });
    let mut start = vec![0usize; BELOW + 2];
    for b in &blocks {
        for (s, c) in start[1..].iter_mut().zip(&b.count) {
            *s += c;
        }
    }
    for i in 1..start.len() {
        start[i] += start[i - 1];
    }
    let (geo, columns) = crate::par::join(
        || {
            let runs = blocks.iter().map(|b| (&b.key[..], &b.geo[..]));
            scatter(&start, runs)
        },
        || {
            columns
                .iter()
                .map(|c| scatter(&start, column_runs(&blocks, c)))
                .collect()
        },
    );
    Sorted {
        geo,
        columns,
        #[cfg(test)]
        order: {
            let rows: Vec<usize> = (0..n).collect();
            scatter(&start, column_runs(&blocks, &rows))
        },
        bucket_start: start,
    }
}

/// The lobe parts of a range of rows ([`Problem::lobe_parts`]), in buffers
/// lent by the thread's pool and given back when dropped. The search asks
/// for them once per chunk of rows and evaluation; fresh ones cost a zero
/// fill (2 × 128 KiB a chunk for one lobe) and a copy of it (`vec![v; n]`
/// clones `v`): about 45 MB written per 1M-row Phong fit (callgrind).
struct LobeParts {
    /// The buffers, each at least `len` long (a pooled buffer keeps the
    /// longest length it was given: no fill when it is lent again).
    bufs: Vec<Vec<f64>>,
    len: usize,
}

thread_local! {
    static PARTS_POOL: std::cell::RefCell<Vec<Vec<f64>>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// Buffers longer than this are not kept in the pool (a call over a
/// whole small table is one range; a pool keeps every buffer it gets).
const POOLED_MAX: usize = 4 * CHUNK;

impl LobeParts {
    /// `count` buffers of `len` values each; their values are not reset,
    /// every caller writes all of them.
    fn new(count: usize, len: usize) -> Self {
        let mut bufs = PARTS_POOL
            .try_with(|pool| {
                let mut pool = pool.borrow_mut();
                let keep = pool.len().saturating_sub(count);
                pool.split_off(keep)
            })
            .unwrap_or_default();
        bufs.resize_with(count, Vec::new);
        for v in &mut bufs {
            if v.len() < len {
                v.resize(len, 0.0);
            }
        }
        LobeParts { bufs, len }
    }

    /// Parts `j` and `j + 1`, to be written.
    fn pair_mut(&mut self, j: usize) -> (&mut [f64], &mut [f64]) {
        let (a, b) = self.bufs.split_at_mut(j + 1);
        (&mut a[j][..self.len], &mut b[0][..self.len])
    }
}

impl std::ops::Index<usize> for LobeParts {
    type Output = [f64];
    fn index(&self, j: usize) -> &[f64] {
        &self.bufs[j][..self.len]
    }
}

impl Drop for LobeParts {
    fn drop(&mut self) {
        let bufs = std::mem::take(&mut self.bufs);
        // (a thread being torn down has no pool left: the buffers are freed)
        let _ = PARTS_POOL.try_with(|pool| {
            pool.borrow_mut()
                .extend(bufs.into_iter().filter(|v| v.len() <= POOLED_MAX));
        });
    }
}

/// Each block's keys with its rows of `column` (one value per row of the
/// table).
fn column_runs<'v, G, T>(
    blocks: &'v [Block<G>],
    column: &'v [T],
) -> impl Iterator<Item = (&'v [u16], &'v [T])> {
    let size = 1usize << BLOCK_BITS;
    blocks
        .iter()
        .zip(column.chunks(size))
        .map(|(b, c)| (&b.key[..], c))
}

/// The values of `runs` (each block's keys with its values) at their sorted
/// places, key `k`'s rows from `start[k]` on in their order. A scatter: the
/// reads are in order and the writes go to one run per bucket, each on its
/// own cache line; a loop per block, not a flattened iterator over all of
/// them (which cost a branch per row). (The gather through the inverse
/// permutation read every value from another cache line: 11 ms for the
/// Phong geometry of 1M rows.)
fn scatter<'v, T: Copy + Default + 'v>(
    start: &[usize],
    runs: impl Iterator<Item = (&'v [u16], &'v [T])>,
) -> Vec<T> {
    // (the last entry is the number of rows)
    let Some((&n, starts)) = start.split_last() else {
        return Vec::new();
    };
    let mut next = starts.to_vec();
    let mut out = vec![T::default(); n];
    for (keys, values) in runs {
        for (&k, &v) in keys.iter().zip(values) {
            let d = &mut next[usize::from(k)];
            out[*d] = v;
            *d += 1;
        }
    }
    out
}

/// The bucket of a reach value: 0 below the first boundary, `BUCKETS + 1`
/// for a lobe that is exactly zero there (reach +∞ or NaN). Every reach r
/// in bucket b ≥ 1 has `bucket_floor(b) ≤ r`.
#[inline]
pub(crate) fn bucket_of(reach: f64) -> usize {
    // selects, not branches, so that the set-up's key loop vectorises: the
    // index of the reach clamped into the finite span (NaN to its lower end)
    // from its exponent and two leading mantissa bits, then the ends
    let lo = f64::from_bits(((1023 + MIN_EXP) as u64) << 52);
    let hi = f64::from_bits(((1023 + MAX_EXP) as u64) << 52);
    let bits = reach
        .max(lo)
        .min(f64::from_bits(hi.to_bits() - 1))
        .to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023 - i64::from(MIN_EXP);
    let q = ((bits >> 50) & 3) as i64;
    let b = (e * PER_OCTAVE as i64 + q) as usize + 1;
    let b = if reach < lo { 0 } else { b };
    let b = if reach >= hi { BUCKETS } else { b };
    if reach.is_nan() || reach == f64::INFINITY {
        BUCKETS + 1
    } else {
        b
    }
}

/// The lower reach boundary of bucket `b` in 1..=`BUCKETS` (exact).
pub(crate) fn bucket_floor(b: usize) -> f64 {
    let j = b - 1;
    let e = MIN_EXP + (j / PER_OCTAVE) as i32;
    f64::from(e).exp2() * (1.0 + (j % PER_OCTAVE) as f64 / PER_OCTAVE as f64)
}

/// The first bucket no lobe of sharpness `s` reaches: every sample in it and
/// after it has reach·s > NEGLIGIBLE.
pub(crate) fn first_inactive_bucket(s: f64) -> usize {
    if s.is_nan() || s <= 0.0 {
        return BUCKETS + 1;
    }
    let x = NEGLIGIBLE / s;
    // the first b ≥ 1 whose floor exceeds x
    (1..=BUCKETS)
        .find(|&b| bucket_floor(b) > x)
        .unwrap_or(BUCKETS + 1)
}

impl<'a, M: FitModel> Problem<'a, M> {
    /// Precomputes the geometry of `samples` for a model with `opts` and
    /// `lobes` lobes.
    pub fn new(samples: &'a SampleSet, metric: Metric, opts: M::Options, lobes: usize) -> Self {
        let p = samples.pairs();
        let n = samples.len();
        let lobes = if M::HAS_LOBE {
            lobes.clamp(1, MAX_LOBES)
        } else {
            0
        };
        let (y_max, uniform) = value_range(samples);
        let floor = Metric::relative_floor(y_max);

        // the weights over their largest (every sum is a ratio or scales
        // out; weights of 10³⁰⁸ would overflow Σ w): equal weights, the usual
        // case, become 1 without a scatter
        let weights = samples.weight();
        let mut columns: Vec<&[f64]> = samples.all_values().iter().map(Vec::as_slice).collect();
        if !uniform {
            columns.push(weights);
        }
        if metric.uses_cos_i() {
            columns.push(&p.wi_z);
        }
        let mut sorted = sort_rows::<M>(&opts, p, &columns);
        let cos_i = if metric.uses_cos_i() {
            sorted.columns.pop().unwrap_or_default()
        } else {
            Vec::new()
        };
        let wt = if uniform {
            crate::par::map_collect(n, |_| 1.0)
        } else {
            let mut wt = sorted.columns.pop().unwrap_or_default();
            let w_max = wt.iter().fold(0.0f64, |a, &b| a.max(b));
            let s = if w_max > 0.0 { 1.0 / w_max } else { 1.0 };
            wt.iter_mut().for_each(|w| *w *= s);
            wt
        };
        let y = sorted.columns;
        let w = metric_weights(metric, &wt, &cos_i, &y, floor);
        Problem {
            samples,
            mix: M::HAS_LOBE && M::mixes(&opts),
            opts,
            lobes,
            geo: sorted.geo,
            // the rows below the horizon are sorted last
            above: sorted.bucket_start[BELOW],
            y,
            wt,
            cos_i,
            w,
            floor,
            bucket_start: sorted.bucket_start,
            #[cfg(test)]
            order: sorted.order,
            static_part: std::sync::OnceLock::new(),
            metric,
            // (`log` keeps no tail: its residual depends on the model value)
            tail: if metric.is_linear() {
                std::sync::OnceLock::new()
            } else {
                std::sync::OnceLock::from(Tail::default())
            },
        }
    }

    /// This problem without its tail sums, so that every pass visits every
    /// row (for the tests that hold those sums to the rows').
    #[cfg(test)]
    pub(crate) fn without_tail(mut self) -> Self {
        self.tail = std::sync::OnceLock::from(Tail::default());
        self
    }

    /// The table row of each problem row.
    #[cfg(test)]
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.y.len()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.geo.len()
    }

    /// The start of every reach bucket and the tail sums from each (see
    /// [`Tail`], computed afresh from the first boundary), with the
    /// reference diffuse, for tests.
    #[cfg(test)]
    pub(crate) fn tails(&self) -> (&[usize], Tail) {
        (&self.bucket_start, self.tail_sums(self.metric, 0))
    }

    /// The diffuse basis at row `k`: 1/π above the horizon, 0 below it.
    #[inline(always)]
    pub(crate) fn b0(&self, k: usize) -> f64 {
        if k < self.above {
            INV_PI
        } else {
            0.0
        }
    }

    /// Σ w over samples.
    pub fn weight_sum(&self) -> f64 {
        self.wt.iter().sum()
    }

    /// The metric weights of channel `c`.
    pub(crate) fn weights(&self, c: usize) -> &[f64] {
        match self.w.len() {
            0 => &self.wt,
            1 => &self.w[0],
            _ => &self.w[c],
        }
    }

    /// The bucket boundary from which no lobe at these shapes reaches the
    /// samples, for the sharpness of each lobe.
    fn first_inactive(&self, shapes: &[&[f64]]) -> usize {
        shapes
            .iter()
            .map(|s| first_inactive_bucket(M::sharpness(&self.opts, s)))
            .max()
            .unwrap_or(0)
    }

    /// Number of leading samples some lobe at `shapes` may reach (0 without
    /// a lobe).
    pub fn active_end(&self, shapes: &[&[f64]]) -> usize {
        if self.lobes == 0 {
            return 0;
        }
        self.bucket_start[self.first_inactive(shapes)]
    }

    /// The first sample no lobe at `shapes` reaches and the tail sums from
    /// there, when the metric is linear.
    /// The sums are computed at the first call (see [`TAIL_MARGIN`]); a
    /// later call for a lobe wider than they cover gets the first sample
    /// they cover, beyond the lobe's reach.
    pub(crate) fn tail_from(&self, shapes: &[&[f64]]) -> Option<TailView<'_>> {
        let b = if self.lobes == 0 {
            0
        } else {
            self.first_inactive(shapes)
        };
        let tail = self
            .tail
            .get_or_init(|| self.tail_sums(self.metric, b.saturating_sub(TAIL_MARGIN)));
        if tail.sums.is_empty() {
            return None;
        }
        let b = b.max(tail.first);
        Some(TailView {
            end: self.bucket_start[b],
            sums: &tail.sums[b - tail.first],
            reference: &tail.reference,
            cov: &tail.cov[b - tail.first],
            below: &tail.below,
        })
    }

    /// A cheaper problem for the search on a large table: every sample that
    /// a lobe of sharpness `sharp` still reaches kept whole, and every
    /// `stride`-th of the others with its weight multiplied by `stride`, so
    /// each sum is estimated without bias and the samples that decide a
    /// sharp lobe are all there. Only the Gram sums use it; the polish runs
    /// on the full problem.
    pub fn subsample(&self, sharp: f64, stride: usize) -> Problem<'a, M> {
        let stride = stride.max(1);
        let n = self.len();
        // a lobe that reaches most samples (a polynomial tail: GGX, Löw's
        // ABC) gives no sharp subset to keep: a plain stride subsample
        let keep_all = match self.bucket_start[first_inactive_bucket(sharp)] {
            k if k > n / 4 => 0,
            k => k,
        };
        let mut idx: Vec<usize> = (0..keep_all).collect();
        idx.extend((keep_all..n).step_by(stride));
        let scale = |i: usize| {
            if idx[i] < keep_all {
                1.0
            } else {
                stride as f64
            }
        };
        let pick = |v: &[f64]| crate::par::map_collect(idx.len(), |i| v[idx[i]]);
        let pick_w = |v: &[f64]| crate::par::map_collect(idx.len(), |i| v[idx[i]] * scale(i));
        // idx is increasing, so the bucket order is kept
        let bucket_start = self
            .bucket_start
            .iter()
            .map(|&b| idx.partition_point(|&k| k < b))
            .collect();
        Problem {
            samples: self.samples,
            opts: self.opts.clone(),
            lobes: self.lobes,
            mix: self.mix,
            geo: crate::par::map_collect(idx.len(), |i| self.geo[idx[i]]),
            // (idx is increasing)
            above: idx.partition_point(|&k| k < self.above),
            y: self.y.iter().map(|c| pick(c)).collect(),
            wt: pick_w(&self.wt),
            cos_i: if self.cos_i.is_empty() {
                Vec::new()
            } else {
                pick(&self.cos_i)
            },
            w: self.w.iter().map(|c| pick_w(c)).collect(),
            floor: self.floor,
            bucket_start,
            #[cfg(test)]
            order: idx.iter().map(|&k| self.order[k]).collect(),
            static_part: std::sync::OnceLock::new(),
            metric: self.metric,
            // the subsample's polishes visit every row
            tail: std::sync::OnceLock::from(Tail::default()),
        }
    }

    /// This problem with its values and metric weights replaced, per
    /// channel in problem order: the least-squares problem Σ w (R − y)² that
    /// a non-linear metric becomes when linearised at a model. Only its
    /// Gram sums are used (it is searched, never polished).
    pub fn with_targets(&self, y: Vec<Vec<f64>>, w: Vec<Vec<f64>>) -> Problem<'a, M> {
        Problem {
            samples: self.samples,
            opts: self.opts.clone(),
            lobes: self.lobes,
            mix: self.mix,
            geo: self.geo.clone(),
            above: self.above,
            y,
            wt: self.wt.clone(),
            cos_i: self.cos_i.clone(),
            w,
            floor: self.floor,
            bucket_start: self.bucket_start.clone(),
            #[cfg(test)]
            order: self.order.clone(),
            static_part: std::sync::OnceLock::new(),
            metric: self.metric,
            tail: std::sync::OnceLock::from(Tail::default()),
        }
    }

    /// The diffuse (b0, y) parts of every channel's Gram matrix.
    fn diffuse_sums(&self) -> Grams {
        (0..self.channels())
            .map(|c| {
                let (w, y) = (self.weights(c), &self.y[c]);
                let [bb, by, yy] = self.sums(0..self.len(), |k| {
                    let (b0, wb) = (self.b0(k), w[k] * self.b0(k));
                    [wb * b0, wb * y[k], w[k] * y[k] * y[k]]
                });
                let mut g = Gram::<MAX_RAW>::default();
                g.g[0][0] = bb;
                g.r[0] = by;
                g.yy = yy;
                g
            })
            .collect()
    }

    /// Σ f(k) over `range`, in parallel chunks.
    fn sums<const N: usize>(
        &self,
        range: std::ops::Range<usize>,
        f: impl Fn(usize) -> [f64; N] + Sync + Send,
    ) -> [f64; N] {
        let add = |mut a: [f64; N], b: [f64; N]| {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
            a
        };
        let start = range.start;
        crate::par::chunked_reduce(
            range.len(),
            CHUNK,
            || [0.0; N],
            |r| {
                let mut acc = [0.0; N];
                for k in r.start + start..r.end + start {
                    acc = add(acc, f(k));
                }
                acc
            },
            add,
        )
    }

    /// See [`Tail`]: suffix sums over whole buckets from boundary `first`
    /// on, under the linear `metric`.
    fn tail_sums(&self, metric: Metric, first: usize) -> Tail {
        debug_assert!(metric.is_linear());
        // (BELOW, the rows below the horizon, is always covered)
        let first = first.min(BELOW);
        let (nb, nc, n) = (self.bucket_start.len() - first, self.channels(), self.len());
        let reference = self.tail_reference();
        // one parallel pass over chunks of rows for every channel, each
        // chunk's sums per bucket it overlaps (instead of a pass per channel
        // and bucket, most of them tiny; 5 ms on a 1M-row RGB table)
        let lo = self.bucket_start[first];
        let per_chunk = crate::par::map_each((n - lo).div_ceil(CHUNK), |i| {
            let start = lo + i * CHUNK;
            self.chunk_tail(start..(start + CHUNK).min(n), metric, &reference)
        });
        let mut sums = vec![vec![[0.0f64; 3]; nc]; nb];
        let mut cov = vec![vec![CovTail::default(); nc]; nb];
        for (b, part) in per_chunk.into_iter().flatten() {
            let b = b - first;
            for ((s, v), (t, w)) in sums[b].iter_mut().zip(cov[b].iter_mut()).zip(part) {
                for i in 0..3 {
                    s[i] += t[i];
                }
                v.merge(&w);
            }
        }
        // suffix sums: entry b covers bucket_start[b]..n, and for `cov` up
        // to the horizon (the start of key BELOW), the rows below it apart
        let below = std::mem::replace(&mut cov[BELOW - first], vec![CovTail::default(); nc]);
        for b in (0..nb - 1).rev() {
            for c in 0..nc {
                for i in 0..3 {
                    sums[b][c][i] += sums[b + 1][c][i];
                }
                let next = cov[b + 1][c];
                cov[b][c].merge(&next);
            }
        }
        Tail {
            first,
            reference,
            sums,
            cov,
            below,
        }
    }

    /// The tail's reference diffuse r₀ per channel: the diffuse fit
    /// Σ w b0 y / Σ w b0² of the last quarter of the rows (0 where that is
    /// not a number).
    fn tail_reference(&self) -> Vec<f64> {
        let n = self.len();
        (0..self.channels())
            .map(|c| {
                let (w, y) = (self.weights(c), &self.y[c]);
                let [bb, by] = self.sums(n - n / 4..n, |k| {
                    let (b0, wb) = (self.b0(k), w[k] * self.b0(k));
                    [wb * b0, wb * y[k]]
                });
                if bb > 0.0 && (by / bb).is_finite() {
                    by / bb
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The tail's sums of rows `lo..hi` (one chunk) per bucket they
    /// overlap and channel.
    fn chunk_tail(
        &self,
        std::ops::Range { start: lo, end: hi }: std::ops::Range<usize>,
        metric: Metric,
        reference: &[f64],
    ) -> Vec<(usize, Vec<RunTail>)> {
        // the bucket of row lo (the last whose start is ≤ lo; the first
        // start is 0)
        let mut b = self.bucket_start.partition_point(|&s| s <= lo) - 1;
        let mut out = Vec::new();
        let mut k = lo;
        while k < hi {
            let end = self.bucket_start[b + 1].min(hi);
            if end > k {
                let part = (0..self.channels())
                    .map(|c| self.run_tail(c, k..end, metric, reference[c]))
                    .collect();
                out.push((b, part));
                k = end;
            }
            b += 1;
        }
        out
    }

    /// The tail's sums of channel `c` over `rows`, a run within one bucket
    /// (so on one side of the horizon: one b0 over the run), reference
    /// diffuse `r0`.
    fn run_tail(&self, c: usize, rows: std::ops::Range<usize>, metric: Metric, r0: f64) -> RunTail {
        let (b0, floor) = (self.b0(rows.start), self.floor);
        let cos = self.cos_i.len() >= rows.end;
        let rows = RunRows {
            om: &self.weights(c)[rows.clone()],
            wt: &self.wt[rows.clone()],
            y: &self.y[c][rows.clone()],
            cos_i: self.cos_i.get(rows).unwrap_or_default(),
        };
        // (one call per linear metric, each a constant there; cosine has
        // the cos θi column, so the last arm, cos θi = 1, is only a
        // fallback)
        crate::simd::wide(
            #[inline(always)]
            || match (metric, cos) {
                (Metric::L2, _) => run_sums::<false>(&rows, b0, r0, Metric::L2, floor),
                (Metric::Relative, _) => run_sums::<false>(&rows, b0, r0, Metric::Relative, floor),
                (Metric::Cosine, true) => run_sums::<true>(&rows, b0, r0, Metric::Cosine, floor),
                (m, _) => run_sums::<false>(&rows, b0, r0, m, floor),
            },
        )
    }

    /// The lobe parts of lobe `prepared` over samples `range` into `a`, `b`
    /// (same length as the range), through the model's own lobe.
    #[inline(always)]
    fn fill_lobe(
        &self,
        prepared: &M::Prepared,
        range: std::ops::Range<usize>,
        a: &mut [f64],
        b: &mut [f64],
    ) {
        // the options and the shape's constants copied into locals and the
        // outputs cut to the range, as in the polish's `Stage::fill`, where
        // read through the problem they were reloaded on every row
        let (opts, prepared) = (self.opts.clone(), *prepared);
        let geo = &self.geo[range];
        let (a, b) = (&mut a[..geo.len()], &mut b[..geo.len()]);
        for (i, g) in geo.iter().enumerate() {
            [a[i], b[i]] = M::lobe(&opts, g, &prepared);
        }
    }

    /// The lobe parts of every lobe over `range`: `parts[2l]` = Aₗ,
    /// `parts[2l + 1]` = Bₗ.
    #[inline(always)]
    fn lobe_parts(&self, prepared: &[M::Prepared], range: std::ops::Range<usize>) -> LobeParts {
        let mut parts = LobeParts::new(2 * self.lobes, range.len());
        for (l, p) in prepared.iter().enumerate().take(self.lobes) {
            let (a, b) = parts.pair_mut(2 * l);
            self.fill_lobe(p, range.clone(), a, b);
        }
        parts
    }

    /// Accumulates the shape-dependent entries of the Gram matrices over
    /// samples `range`, for every channel.
    #[inline(always)]
    fn accumulate_range(&self, prepared: &[M::Prepared], range: std::ops::Range<usize>) -> Grams {
        let nc = self.channels();
        let mut out = vec![Gram::<MAX_RAW>::default(); nc];
        if range.is_empty() {
            return out;
        }
        let parts = self.lobe_parts(prepared, range.clone());
        // the lobes' rows are all above the horizon (sorted before it)
        debug_assert!(range.end <= self.above);
        let b0 = INV_PI;
        let shared = self.w.len() <= 1;
        let mut gm = [0.0; 5];
        let mut general = [[0.0; MAX_RAW]; MAX_RAW];
        for (c, o) in out.iter_mut().enumerate() {
            let y = &self.y[c][range.clone()];
            let w = &self.weights(c)[range.clone()];
            let first = c == 0 || !shared;
            if self.lobes == 1 {
                // The hot path: specialised lane sums without the unused
                // second part, and only the first channel of shared weights
                // computes the Gram entries (flags are constants inside).
                let (s1, s2) = (&parts[0], &parts[1]);
                let t = match (self.mix, first) {
                    (false, false) => lane_sums::<false, false>(w, b0, s1, s2, y),
                    (false, true) => lane_sums::<false, true>(w, b0, s1, s2, y),
                    (true, false) => lane_sums::<true, false>(w, b0, s1, s2, y),
                    (true, true) => lane_sums::<true, true>(w, b0, s1, s2, y),
                };
                if first {
                    gm = [t[2], t[3], t[4], t[5], t[6]];
                }
                o.g[0][1] = gm[0];
                o.g[1][0] = gm[0];
                o.g[0][2] = gm[1];
                o.g[2][0] = gm[1];
                o.g[1][1] = gm[2];
                o.g[1][2] = gm[3];
                o.g[2][1] = gm[3];
                o.g[2][2] = gm[4];
                o.r[1] = t[0];
                o.r[2] = t[1];
            } else {
                let raw = self.raw_index();
                if first {
                    general = [[0.0; MAX_RAW]; MAX_RAW];
                }
                for k in 0..w.len() {
                    let mut v = [0.0; MAX_RAW];
                    v[0] = b0;
                    for &(i, part) in &raw[1..] {
                        v[i] = parts[part][k];
                    }
                    let wk = w[k];
                    for &(i, _) in &raw[1..] {
                        o.r[i] += wk * v[i] * y[k];
                        if first {
                            for &(j, _) in &raw {
                                general[i][j] += wk * v[i] * v[j];
                            }
                        }
                    }
                }
                for &(i, _) in &raw[1..] {
                    for &(j, _) in &raw {
                        o.g[i][j] = general[i][j];
                        o.g[j][i] = general[i][j];
                    }
                }
            }
        }
        out
    }

    /// (raw basis index, lobe part index) of b0 and every lobe part in use.
    pub(crate) fn raw_index(&self) -> Vec<(usize, usize)> {
        let mut v = vec![(0, usize::MAX)];
        for l in 0..self.lobes {
            v.push((v.len(), 2 * l));
            if self.mix {
                v.push((v.len(), 2 * l + 1));
            }
        }
        v
    }

    /// Gram matrices of every channel for the lobes' prepared shapes.
    pub fn grams(&self, prepared: &[M::Prepared], shapes: &[&[f64]]) -> Grams {
        let n = self.active_end(shapes);
        let add = |mut a: Grams, b: Grams| {
            for (x, y) in a.iter_mut().zip(&b) {
                x.add(y);
            }
            a
        };
        let nc = self.channels();
        let dynamic = if n > 2 * CHUNK {
            crate::par::chunked_reduce(
                n,
                CHUNK,
                || vec![Gram::<MAX_RAW>::default(); nc],
                |r| {
                    crate::simd::wide(
                        #[inline(always)]
                        move || self.accumulate_range(prepared, r),
                    )
                },
                add,
            )
        } else {
            crate::simd::wide(
                #[inline(always)]
                move || self.accumulate_range(prepared, 0..n),
            )
        };
        let diffuse = self.static_part.get_or_init(|| self.diffuse_sums());
        add(dynamic, diffuse.clone())
    }

    /// The model's prediction R for every channel at samples `range`:
    /// R_c = ρd_c·b0 + Σₗ ρsₗ_c·(Aₗ + t_c·Bₗ), the lobes evaluated once per
    /// sample for all channels and only where some lobe reaches.
    pub(crate) fn predict_range(
        &self,
        x: &Solution,
        prepared: &[M::Prepared],
        active: usize,
        range: std::ops::Range<usize>,
        mut visit: impl FnMut(usize, usize, f64),
    ) {
        let lobe_end = active.clamp(range.start, range.end);
        let parts = self.lobe_parts(prepared, range.start..lobe_end);
        for (i, k) in range.enumerate() {
            for c in 0..self.channels() {
                let mut r = x.rho_d[c] * self.b0(k);
                if k < lobe_end {
                    for l in 0..self.lobes {
                        let t = x.mix[c];
                        r += x.rho_s[l][c] * (parts[2 * l][i] + t * parts[2 * l + 1][i]);
                    }
                }
                visit(k, c, r);
            }
        }
    }

    /// For each lobe, the number of samples with weight > 0 where its part A
    /// is at least 10⁻³ of its largest value (counted up to
    /// [`SUPPORT_CAP`]): the samples that carry information about its shape.
    /// One parallel pass in chunks, each keeping its lobes' peaks and their
    /// largest values, so no column of lobe values is held.
    pub(crate) fn lobe_support(&self, x: &Solution) -> Vec<usize> {
        let prepared = x.prepared::<M>(&self.opts);
        let active = self.active_end(&x.shape_refs());
        let part = |range: std::ops::Range<usize>| -> Vec<Largest> {
            let parts = self.lobe_parts(&prepared, range.clone());
            (0..self.lobes)
                .map(|l| {
                    let mut top = Largest::default();
                    top.add_all(&parts[2 * l], &self.wt[range.clone()]);
                    top
                })
                .collect()
        };
        let merge = |a: Vec<Largest>, b: Vec<Largest>| -> Vec<Largest> {
            if a.is_empty() {
                return b;
            }
            a.into_iter().zip(b).map(|(a, b)| a.merge(&b)).collect()
        };
        let tops = crate::par::chunked_reduce(active, 1 << 14, Vec::new, part, merge);
        (0..self.lobes)
            .map(|l| tops.get(l).map_or(0, Largest::support))
            .collect()
    }

    /// The error measures of a solution (DESIGN §7) from the problem's own
    /// bases in one pass; equal to [`crate::fit::errors`] of the fitted
    /// material to rounding (a lobe is below e^−50 of its scale where it is
    /// skipped).
    pub(crate) fn errors(&self, metric: Metric, x: &Solution) -> super::FitErrors {
        let prepared = x.prepared::<M>(&self.opts);
        let shapes = x.shape_refs();
        let active = self.active_end(&shapes);
        let part = |range: std::ops::Range<usize>| -> [f64; 5] {
            let mut acc = [0.0; 5];
            self.predict_range(x, &prepared, active, range, |k, c, r| {
                let w = self.wt[k];
                let ci = if self.cos_i.is_empty() {
                    1.0
                } else {
                    self.cos_i[k]
                };
                let y = self.y[c][k];
                let e = r - y;
                let m = metric.residual(r, y, ci, self.floor);
                acc[0] += w * m * m;
                acc[1] += w * e * e;
                acc[2] += w * y * y;
                acc[3] += w;
                if w > 0.0 {
                    acc[4] = acc[4].max(e.abs());
                }
            });
            acc
        };
        super::FitErrors::from_sums(crate::par::chunked_reduce(
            self.len(),
            1 << 15,
            || [0.0; 5],
            part,
            super::FitErrors::add_sums,
        ))
    }
}

/// The most samples [`Problem::lobe_support`] counts: far more than the
/// parameters of one lobe, which is all its count is compared with.
pub(crate) const SUPPORT_CAP: usize = 32;

/// A lobe's largest |value| over some samples, and its [`SUPPORT_CAP`]
/// largest values at samples of weight > 0 (in decreasing order).
#[derive(Clone, Default)]
pub(crate) struct Largest {
    peak: f64,
    top: Vec<f64>,
}

impl Largest {
    /// Takes in the value `a` (≥ 0; NaN is never kept), at a sample of
    /// weight > 0 if `weighted`.
    pub(crate) fn add(&mut self, a: f64, weighted: bool) {
        self.peak = self.peak.max(a);
        if weighted && a > self.threshold() {
            self.insert(a);
        }
    }

    /// Takes in the values |a[i]|, at samples of weights `w[i]`: the same as
    /// [`Largest::add`] on each in turn, with the peak taken first over all
    /// of them (a reduction that vectorises) and a row's branch taken only
    /// for a value above the least one kept.
    pub(crate) fn add_all(&mut self, a: &[f64], w: &[f64]) {
        self.peak = a.iter().fold(self.peak, |m, v| m.max(v.abs()));
        let mut bar = self.threshold();
        for (v, w) in a.iter().zip(w) {
            let v = v.abs();
            // (false for NaN, as `add` leaves NaN out)
            if v > bar && *w > 0.0 {
                self.insert(v);
                bar = self.threshold();
            }
        }
    }

    /// The value a new one must exceed to be kept: the least kept once
    /// [`SUPPORT_CAP`] are, −∞ before.
    fn threshold(&self) -> f64 {
        if self.top.len() == SUPPORT_CAP {
            self.top[SUPPORT_CAP - 1]
        } else {
            f64::NEG_INFINITY
        }
    }

    /// Keeps `a` (not NaN, above [`Largest::threshold`]) in order, dropping
    /// the least when [`SUPPORT_CAP`] are kept.
    fn insert(&mut self, a: f64) {
        if self.top.len() == SUPPORT_CAP {
            self.top.pop();
        }
        let at = self.top.partition_point(|&t| t >= a);
        self.top.insert(at, a);
    }

    /// Both sets of samples' values.
    pub(crate) fn merge(mut self, other: &Largest) -> Largest {
        self.peak = self.peak.max(other.peak);
        for &a in &other.top {
            self.add(a, true);
        }
        self
    }

    /// Values at least 10⁻³ of the peak (0 for a lobe that is 0 or NaN
    /// everywhere).
    pub(crate) fn support(&self) -> usize {
        if self.peak.is_nan() || self.peak <= 0.0 {
            return 0;
        }
        self.top.iter().filter(|&&a| a >= 1e-3 * self.peak).count()
    }
}

/// The metric weights of the linear solve: none for l2 (the table's weights
/// serve), one column shared by the channels for cosine, one per channel for
/// log and relative.
fn metric_weights(
    metric: Metric,
    wt: &[f64],
    cos_i: &[f64],
    y: &[Vec<f64>],
    floor: f64,
) -> Vec<Vec<f64>> {
    let n = wt.len();
    let ci = |k: usize| if cos_i.is_empty() { 1.0 } else { cos_i[k] };
    match metric {
        Metric::L2 => Vec::new(),
        Metric::Cosine => vec![crate::par::map_collect(n, |k| {
            metric.weight(wt[k], ci(k), 0.0, floor)
        })],
        Metric::Log | Metric::Relative => y
            .iter()
            .map(|yc| crate::par::map_collect(n, |k| metric.weight(wt[k], ci(k), yc[k], floor)))
            .collect(),
    }
}

/// A point of the full parameter space: per-channel coefficients, the shape
/// values of each lobe and the per-channel mix value.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Solution {
    pub rho_d: Vec<f64>,
    /// `rho_s[l][c]`.
    pub rho_s: Vec<Vec<f64>>,
    /// `shape[l]`: lobe l's shape values in table order.
    pub shape: Vec<Vec<f64>>,
    /// Per-channel mix (all equal when fitted; 0 without a mix).
    pub mix: Vec<f64>,
    /// The weighted sum of squares of the metric's residuals.
    pub sse: f64,
}

impl Solution {
    /// Whether `other` has the same parameters (its `sse` aside).
    pub fn same_point(&self, other: &Solution) -> bool {
        self.rho_d == other.rho_d
            && self.rho_s == other.rho_s
            && self.shape == other.shape
            && self.mix == other.mix
    }

    /// Each lobe's prepared constants.
    pub fn prepared<M: FitModel>(&self, opts: &M::Options) -> Vec<M::Prepared> {
        self.shape.iter().map(|s| M::prepare(opts, s)).collect()
    }

    /// Each lobe's shape values as slices.
    pub fn shape_refs(&self) -> Vec<&[f64]> {
        self.shape.iter().map(Vec::as_slice).collect()
    }
}

/// The sums Σ w y s1, Σ w y s2 and (when `FIRST`) Σ w s1 b0, Σ w s2 b0,
/// Σ w s1², Σ w s1 s2, Σ w s2² over the slices, in four independent lanes
/// so the compiler vectorises the reductions without reassociating one
/// chain; `TWO = false` skips every s2 term.
#[inline(always)]
fn lane_sums<const TWO: bool, const FIRST: bool>(
    w: &[f64],
    b0: f64,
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
            let (wk, a, b) = (w[k], b0, s1[k]);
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
        let (wk, a, b, d) = (w[k], b0, s1[k], s2[k]);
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
