//! The final polish: Levenberg–Marquardt steps on every free parameter at
//! once, on the true residuals.
//!
//! The variable-projection search works on Gram matrices, whose error
//! yy − 2xᵀr + xᵀGx loses digits to cancellation near a perfect fit; and for
//! the `log` metric its inner solve is only linearised. Starting from that
//! solution, these steps minimise Σ w·ρ(R, y)² directly (ρ the metric's
//! residual), with the Jacobian accumulated in one streaming pass (no n × p
//! matrix): per sample and channel only ρd_c, each lobe's ρs_c, the shape
//! coordinates and the mix are non-zero. The shape derivatives come from the
//! model's [`FitModel::lobe_grad`]. The steps stop when one moves no
//! parameter by more than 10⁻¹¹ (relative) or gains less than 10⁻¹² of the
//! error; a polish that stops on its iteration limit is reported as not
//! converged. Bounds are kept by projection; a parameter on a bound with its
//! gradient pointing outwards is held there for the step. Where the problem
//! has a smaller subsample (its screen), a long trial step is tried there
//! first, and one that grossly raises the error there is rejected without
//! a pass over the problem.

use super::metric::Metric;
use super::objective::ShapeSpace;
use super::problem::{Largest, Problem, Solution, TailView, MAX_LOBES, MAX_SHAPES};
use crate::bases::FitModel;
use crate::geometry::INV_PI;
use crate::simd::LANES;
use nalgebra::{DMatrix, DVector};
use std::cell::{Cell, RefCell};

/// Largest number of non-zero Jacobian entries per sample and channel.
const Q: usize = 10;

/// Which parameters move.
#[derive(Debug, Clone)]
pub(crate) struct Free {
    pub rho_d: Vec<bool>,
    /// `rho_s[l][c]`.
    pub rho_s: Vec<Vec<bool>>,
    /// The searched shape coordinates.
    pub space: ShapeSpace,
    /// A shared, free mix value.
    pub mix: bool,
}

/// The parameter layout: ρd_c, ρs_{l,c}, the shape axes, the mix.
struct Layout {
    nc: usize,
    lobes: usize,
    axes: usize,
    /// Whether the lobes carry the mix part (else the mix entry is never
    /// touched and the per-sample blocks leave it out).
    mix: bool,
}

impl Layout {
    fn len(&self) -> usize {
        self.nc * (1 + self.lobes) + self.axes + 1
    }
    fn axis(&self, a: usize) -> usize {
        self.nc * (1 + self.lobes) + a
    }
    fn mix(&self) -> usize {
        self.len() - 1
    }
    /// Number of non-zeros of a channel's Jacobian row: ρd, each lobe's
    /// ρs, the shape axes and the mix when there is one.
    fn block(&self) -> usize {
        1 + self.lobes + self.axes + usize::from(self.mix)
    }
    /// Global indices of the non-zeros of channel `c`'s Jacobian row.
    fn row(&self, c: usize) -> Vec<usize> {
        let mut v = vec![c];
        for l in 0..self.lobes {
            v.push(self.nc * (1 + l) + c);
        }
        for a in 0..self.axes {
            v.push(self.axis(a));
        }
        if self.mix {
            v.push(self.mix());
        }
        v
    }
}

/// The sums of one pass: JᵀWJ, JᵀWr, Σ w m² and the covariance sums.
#[derive(Clone)]
pub(crate) struct Acc {
    pub jtj: DMatrix<f64>,
    pub jtr: DVector<f64>,
    pub sse: f64,
    /// The sums of the covariance pass, when asked for.
    pub cov: Option<CovSums>,
}

/// The sums from which the covariance is estimated under the noise model
/// Var(y) = a + b·R² (additive and multiplicative noise), fitted to the
/// residuals: with d = ∂m/∂R the metric residual's derivative, Var(m) ≈
/// d²(a + b R²), and the meat of the sandwich is a·Bₐ + b·B_b.
#[derive(Clone)]
pub(crate) struct CovSums {
    /// Σ w² d² J Jᵀ.
    pub ba: DMatrix<f64>,
    /// Σ w² d² R² J Jᵀ.
    pub bb: DMatrix<f64>,
    /// Σ w, Σ w m²/d², and over the samples with R > 0: Σ w, Σ w m²/(d²R²),
    /// Σ w ln R² — the moments of the additive and the multiplicative noise
    /// model and the term that compares their likelihoods — and Σ w m²/d²
    /// over the samples with R = 0 (which rule out multiplicative noise when
    /// it is not 0).
    pub reg: [f64; 6],
    /// The sums of the fit's error measures at the point (see
    /// [`super::FitErrors::from_sums`]), which the covariance pass takes
    /// over every sample anyway (under a linear metric those out of every
    /// lobe's reach from the tail's sums).
    pub errors: [f64; 5],
    /// Each lobe's largest values (see [`Problem::lobe_support`]), which
    /// the pass computes the lobes for anyway.
    pub support: Vec<Largest>,
}

fn accumulate<M: FitModel>(
    pr: &Problem<'_, M>,
    metric: Metric,
    x: &Solution,
    free: &Free,
    range: std::ops::Range<usize>,
    cov: bool,
) -> Acc {
    // the block size as a constant, so the inner loops unroll: 3 for one
    // lobe with one shape parameter and no mix (ρd, ρs, u)
    // (compiled with the wider vector instructions where the CPU has them)
    macro_rules! run {
        ($qn:expr) => {
            run!($qn, false)
        };
        ($qn:expr, $one:expr) => {
            crate::simd::wide(
                #[inline(always)]
                move || {
                    if cov {
                        accumulate_lanes::<M, $qn, true, $one>(pr, metric, x, free, range)
                    } else {
                        accumulate_lanes::<M, $qn, false, $one>(pr, metric, x, free, range)
                    }
                },
            )
        };
    }
    // one lobe with one shape axis and no mix (Phong's f, Blinn–Phong's;
    // not Schlick's Cook–Torrance, whose F0 is a mix): the Jacobian row's
    // places are constants
    let one = pr.lobes == 1 && free.space.axes.len() == 1 && !pr.mix;
    match 1 + pr.lobes + free.space.axes.len() + usize::from(pr.mix) {
        3 if one => run!(3, true),
        q if q <= 3 => run!(3),
        4 => run!(4),
        5 => run!(5),
        6 => run!(6),
        _ => run!(Q),
    }
}

/// The covariance pass's per-channel blocks (upper triangles) and moments.
struct CovBlocks<'b, const QN: usize> {
    ba: &'b [[[f64; QN]; QN]],
    bb: &'b [[[f64; QN]; QN]],
    reg: [f64; 6],
    errors: [f64; 5],
    support: &'b [Largest],
}

/// The per-channel blocks (upper triangles) of JᵀWJ and JᵀWr placed into
/// the whole parameter layout.
fn assemble_acc<const QN: usize>(
    lay: &Layout,
    blocks: &[[[f64; QN]; QN]],
    rhs: &[[f64; QN]],
    sse: f64,
    cov: Option<CovBlocks<'_, QN>>,
) -> Acc {
    let q = lay.block();
    let p = lay.len();
    let mut jtj = DMatrix::<f64>::zeros(p, p);
    let mut jtr = DVector::<f64>::zeros(p);
    let mut sums = cov.as_ref().map(|c| CovSums {
        ba: DMatrix::<f64>::zeros(p, p),
        bb: DMatrix::<f64>::zeros(p, p),
        reg: c.reg,
        errors: c.errors,
        support: c.support.to_vec(),
    });
    for c in 0..lay.nc {
        let idx = lay.row(c);
        for a in 0..q {
            jtr[idx[a]] += rhs[c][a];
            for b in 0..q {
                let (lo, hi) = (a.min(b), a.max(b));
                jtj[(idx[a], idx[b])] += blocks[c][lo][hi];
                if let (Some(s), Some(cb)) = (sums.as_mut(), cov.as_ref()) {
                    s.ba[(idx[a], idx[b])] += cb.ba[c][lo][hi];
                    s.bb[(idx[a], idx[b])] += cb.bb[c][lo][hi];
                }
            }
        }
    }
    Acc {
        jtj,
        jtr,
        sse,
        cov: sums,
    }
}

/// Rows per stage of [`accumulate_lanes`].
const STAGE: usize = 256;

/// The sums of one pass over samples `range` (with the covariance pass's
/// when `COV`), with the block size `QN` ≥ the number of non-zeros,
/// arranged for the compiler's vectoriser: per stage of [`STAGE`] rows,
/// first every lobe's parts and gradients ([`Stage::fill`]), then per
/// channel the residuals and the sums in [`LANES`] independent lanes
/// ([`group_rows`], [`LaneSums::add`]: the innermost loops run over the
/// lanes, with selects instead of branches). Rows of weight 0 contribute
/// nothing.
#[inline(always)]
fn accumulate_lanes<M: FitModel, const QN: usize, const COV: bool, const ONE: bool>(
    pr: &Problem<'_, M>,
    metric: Metric,
    x: &Solution,
    free: &Free,
    range: std::ops::Range<usize>,
) -> Acc {
    let lay = Layout {
        nc: pr.channels(),
        lobes: pr.lobes,
        axes: free.space.axes.len(),
        mix: pr.mix,
    };
    debug_assert!(lay.block() <= QN);
    let mut sums = vec![LaneSums::<QN>::new(); lay.nc];
    let mut moments = Moments::default();
    let mut stage = Stage::new();
    let mut tops = vec![Largest::default(); if COV { pr.lobes } else { 0 }];
    // the rows from `split` on are out of every lobe's reach at `x` (each
    // lobe below e^−50 of its scale there, as for the tail sums): their
    // Jacobian rows hold the diffuse entry alone, summed by the lean loop
    // below
    let split = pr.active_end(&x.shape_refs()).clamp(range.start, range.end);
    for s in (range.start..split).step_by(STAGE) {
        let len = STAGE.min(split - s);
        stage.fill(pr, x, s, len);
        for (l, top) in tops.iter_mut().enumerate() {
            top.add_all(&stage.a[l][..len], &pr.wt[s..s + len]);
        }
        for (c, sum) in sums.iter_mut().enumerate() {
            for i0 in (0..len).step_by(LANES) {
                let g = Group::of(pr, c, s + i0..s + (i0 + LANES).min(len));
                let (r, jv) = group_rows::<QN, ONE>(&lay, free, x, c, &stage, i0, &g.b0);
                let (res, dres) = residuals(metric, &r, &g.y, &g.ci, pr.floor);
                if COV {
                    moments.add_errors(&g.w, &r, &g.y);
                }
                sum.add::<COV>(&mut moments, &g.w, &res, &dres, &r, jv);
            }
        }
    }
    let mut diffuse = vec![LaneSums::<1>::new(); lay.nc];
    for (c, sum) in diffuse.iter_mut().enumerate() {
        for i0 in (split..range.end).step_by(LANES) {
            let g = Group::of(pr, c, i0..(i0 + LANES).min(range.end));
            let r = g.b0.map(|b| x.rho_d[c] * b);
            let (res, dres) = residuals(metric, &r, &g.y, &g.ci, pr.floor);
            if COV {
                moments.add_errors(&g.w, &r, &g.y);
            }
            sum.add::<COV>(&mut moments, &g.w, &res, &dres, &r, [g.b0]);
        }
    }
    for (sum, d) in sums.iter_mut().zip(&diffuse) {
        sum.add_diffuse(d);
    }
    finish_lanes::<QN, COV>(&lay, &sums, &moments, &tops)
}

/// One group of [`LANES`] rows' columns for channel `c`; a partial group
/// (the last of a range) gets weight 0, data 0 and cos θi 1 in its missing
/// lanes.
struct Group {
    w: [f64; LANES],
    y: [f64; LANES],
    b0: [f64; LANES],
    ci: [f64; LANES],
}

impl Group {
    #[inline(always)]
    fn of<M: FitModel>(pr: &Problem<'_, M>, c: usize, rows: std::ops::Range<usize>) -> Group {
        // (a loop of constant length with a select: a loop over the rows
        // and `Problem::b0`'s branch cost 30 instructions a group)
        let mut b0 = [0.0; LANES];
        for (lane, b) in b0.iter_mut().enumerate() {
            let k = rows.start + lane;
            *b = if k < rows.end { pr.b0(k) } else { 0.0 };
        }
        Group {
            w: lanes_of(&pr.wt, rows.clone(), 0.0),
            y: lanes_of(&pr.y[c], rows.clone(), 0.0),
            b0,
            ci: if pr.cos_i.is_empty() {
                [1.0; LANES]
            } else {
                lanes_of(&pr.cos_i, rows, 1.0)
            },
        }
    }
}

/// One stage's lobe values: the parts A, B per [lobe][row] and their
/// derivatives in each shape coordinate per [lobe][coordinate][row].
struct Stage {
    a: [[f64; STAGE]; MAX_LOBES],
    b: [[f64; STAGE]; MAX_LOBES],
    da: [[[f64; STAGE]; MAX_SHAPES]; MAX_LOBES],
    db: [[[f64; STAGE]; MAX_SHAPES]; MAX_LOBES],
}

impl Stage {
    fn new() -> Self {
        Stage {
            a: [[0.0; STAGE]; MAX_LOBES],
            b: [[0.0; STAGE]; MAX_LOBES],
            da: [[[0.0; STAGE]; MAX_SHAPES]; MAX_LOBES],
            db: [[[0.0; STAGE]; MAX_SHAPES]; MAX_LOBES],
        }
    }

    /// Every lobe's parts and gradients at the `len` rows from `s` (all
    /// within some lobe's reach), through the model's own
    /// [`FitModel::lobe_grad`]; 0 from there up to the stage's last whole
    /// group of lanes.
    #[inline(always)]
    fn fill<M: FitModel>(&mut self, pr: &Problem<'_, M>, x: &Solution, s: usize, len: usize) {
        let geo = &pr.geo[s..s + len];
        let end = len.next_multiple_of(LANES);
        // The options and the shape are copied into locals, and every
        // output is cut to the stage's length, so that the row loop
        // vectorises. Read through `pr` and `x`, the compiler reloaded them
        // on every row (it cannot tell that the stage's stores leave them
        // be) and ran the model's set-up from them per row, in scalar code:
        // the 1M-row Phong fit's probe pass took 282.5M instructions with
        // its covariance pass (callgrind), now 207.2M.
        let opts = pr.opts.clone();
        for l in 0..pr.lobes {
            // (at most MAX_SHAPES coordinates: see that constant's test)
            let n = x.shape[l].len();
            let mut held = [0.0; MAX_SHAPES];
            held[..n].copy_from_slice(&x.shape[l]);
            let shape = &held[..n];
            let (a, b) = (&mut self.a[l][..end], &mut self.b[l][..end]);
            let [da0, da1, da2] = &mut self.da[l];
            let [db0, db1, db2] = &mut self.db[l];
            let (da0, da1, da2) = (&mut da0[..end], &mut da1[..end], &mut da2[..end]);
            let (db0, db1, db2) = (&mut db0[..end], &mut db1[..end], &mut db2[..end]);
            if !pr.mix && n == 1 {
                // one shape coordinate and no mix part (Phong, Blinn–Phong):
                // only A and ∂A are stored, the other parts stay the 0 of
                // `Stage::new` (the mix part B of a model without one is 0;
                // the 1M-row Phong fit: 425.0M instructions, now 417.7M)
                for (i, g) in geo.iter().enumerate().take(end) {
                    let mut d = [[0.0f64; 2]; 3];
                    [a[i], _] = M::lobe_grad(&opts, g, shape, &mut d);
                    da0[i] = d[0][0];
                }
                a[len..end].fill(0.0);
                da0[len..end].fill(0.0);
                continue;
            }
            for (i, g) in geo.iter().enumerate().take(end) {
                let mut d = [[0.0f64; 2]; 3];
                [a[i], b[i]] = M::lobe_grad(&opts, g, shape, &mut d);
                (da0[i], da1[i], da2[i]) = (d[0][0], d[1][0], d[2][0]);
                (db0[i], db1[i], db2[i]) = (d[0][1], d[1][1], d[2][1]);
            }
            for i in len..end {
                (a[i], b[i]) = (0.0, 0.0);
                (da0[i], da1[i], da2[i]) = (0.0, 0.0, 0.0);
                (db0[i], db1[i], db2[i]) = (0.0, 0.0, 0.0);
            }
        }
    }
}

/// The model values R and the Jacobian rows (before the metric's
/// derivative) of channel `c` at the group of lanes from stage row `i0`:
/// entries ρd, each lobe's ρs, the shape axes, the mix.
#[inline(always)]
fn group_rows<const QN: usize, const ONE: bool>(
    lay: &Layout,
    free: &Free,
    x: &Solution,
    c: usize,
    st: &Stage,
    i0: usize,
    b0: &[f64; LANES],
) -> ([f64; LANES], [[f64; LANES]; QN]) {
    // with `ONE` (one lobe, one shape axis, no mix) the loops' bounds and
    // the Jacobian row's places are constants, so the row stays in
    // registers
    let lobes = if ONE { 1 } else { lay.lobes };
    let axes = if ONE {
        &free.space.axes[..1]
    } else {
        &free.space.axes[..]
    };
    let (t, rs) = (x.mix[c], &x.rho_s);
    let mut jv = [[0.0f64; LANES]; QN];
    let mut r = [0.0f64; LANES];
    for lane in 0..LANES {
        r[lane] = x.rho_d[c] * b0[lane];
        jv[0][lane] = b0[lane];
    }
    let mut dmix = [0.0f64; LANES];
    for l in 0..lobes {
        for lane in 0..LANES {
            let i = i0 + lane;
            // (no mix with `ONE`: t = 0 and B is not read)
            let v = if ONE {
                st.a[l][i]
            } else {
                st.a[l][i] + t * st.b[l][i]
            };
            r[lane] += rs[l][c] * v;
            jv[1 + l][lane] = v;
            dmix[lane] += rs[l][c] * st.b[l][i];
        }
    }
    for (ai, ax) in axes.iter().enumerate() {
        let lobe = if ONE { 0 } else { ax.lobe };
        let sc = rs[lobe][c];
        for lane in 0..LANES {
            let i = i0 + lane;
            jv[1 + lobes + ai][lane] = if ONE {
                sc * st.da[lobe][ax.j][i]
            } else {
                sc * (st.da[lobe][ax.j][i] + t * st.db[lobe][ax.j][i])
            };
        }
    }
    if !ONE && lay.mix {
        jv[lay.block() - 1] = dmix;
    }
    (r, jv)
}

/// One channel's per-lane sums: the upper triangles of JᵀWJ and of the
/// covariance pass's Bₐ, B_b (see [`CovSums`]), and JᵀWr.
#[derive(Clone)]
struct LaneSums<const QN: usize> {
    jtj: [[[f64; LANES]; QN]; QN],
    jtr: [[f64; LANES]; QN],
    ba: [[[f64; LANES]; QN]; QN],
    bb: [[[f64; LANES]; QN]; QN],
}

/// The per-lane sums shared by the channels: Σ w m², and the covariance
/// pass's noise-model moments (see [`CovSums::reg`]) and error sums Σ w e²,
/// Σ w y², Σ w, max |e| with e = R − y (see [`CovSums::errors`]).
#[derive(Default)]
struct Moments {
    sse: [f64; LANES],
    reg: [[f64; LANES]; 6],
    err: [[f64; LANES]; 4],
}

impl Moments {
    /// Adds one group of lanes' error sums: weights `w`, model values `r`,
    /// data `y` (rows of weight 0 left out).
    #[inline(always)]
    fn add_errors(&mut self, w: &[f64; LANES], r: &[f64; LANES], y: &[f64; LANES]) {
        for lane in 0..LANES {
            let keep = w[lane] != 0.0;
            let e = if keep { r[lane] - y[lane] } else { 0.0 };
            let yl = if keep { y[lane] } else { 0.0 };
            self.err[0][lane] += w[lane] * e * e;
            self.err[1][lane] += w[lane] * yl * yl;
            self.err[2][lane] += w[lane];
            self.err[3][lane] = self.err[3][lane].max(e.abs());
        }
    }
}

impl<const QN: usize> LaneSums<QN> {
    fn new() -> Self {
        LaneSums {
            jtj: [[[0.0; LANES]; QN]; QN],
            jtr: [[0.0; LANES]; QN],
            ba: [[[0.0; LANES]; QN]; QN],
            bb: [[[0.0; LANES]; QN]; QN],
        }
    }

    /// Adds the sums of rows whose Jacobian rows hold the diffuse entry
    /// (the first) alone.
    fn add_diffuse(&mut self, d: &LaneSums<1>) {
        for lane in 0..LANES {
            self.jtj[0][0][lane] += d.jtj[0][0][lane];
            self.jtr[0][lane] += d.jtr[0][lane];
            self.ba[0][0][lane] += d.ba[0][0][lane];
            self.bb[0][0][lane] += d.bb[0][0][lane];
        }
    }

    /// Adds one group of lanes: weights `w`, the metric's residuals `res`
    /// and derivatives `dres` at the model values `r`, Jacobian rows `jv`.
    #[inline(always)]
    fn add<const COV: bool>(
        &mut self,
        mo: &mut Moments,
        w: &[f64; LANES],
        res: &[f64; LANES],
        dres: &[f64; LANES],
        r: &[f64; LANES],
        mut jv: [[f64; LANES]; QN],
    ) {
        for lane in 0..LANES {
            // rows of weight 0 are left out whatever their values
            // (selected away, not multiplied by 0: an infinite lobe value
            // there must not turn the sums into NaN)
            let keep = w[lane] != 0.0;
            let rl = if keep { res[lane] } else { 0.0 };
            let dl = if keep { dres[lane] } else { 0.0 };
            let rv = if keep { r[lane] } else { 0.0 };
            mo.sse[lane] += w[lane] * rl * rl;
            for a in 0..QN {
                jv[a][lane] = if keep { jv[a][lane] * dl } else { 0.0 };
            }
            for a in 0..QN {
                let wj = w[lane] * jv[a][lane];
                self.jtr[a][lane] += wj * rl;
                for b in a..QN {
                    self.jtj[a][b][lane] += wj * jv[b][lane];
                }
            }
            if COV {
                let (d2, r2) = (dl * dl, rv * rv);
                // additive noise: ε = m/d; multiplicative: ε = m/(d R)
                let on = d2 > 0.0;
                let pos = on && r2 > 0.0;
                let ea = if on { rl * rl / d2 } else { 0.0 };
                let wl = w[lane];
                mo.reg[0][lane] += if on { wl } else { 0.0 };
                mo.reg[1][lane] += wl * ea;
                mo.reg[2][lane] += if pos { wl } else { 0.0 };
                mo.reg[3][lane] += if pos { wl * ea / r2 } else { 0.0 };
                // only compares the two noise models' likelihoods: the
                // vectorisable ln (≈2e-16) is more than enough
                mo.reg[4][lane] += if pos {
                    wl * crate::fastmath::ln(r2)
                } else {
                    0.0
                };
                mo.reg[5][lane] += if on && !pos { wl * ea } else { 0.0 };
                let sa = wl * wl * d2;
                let sb = sa * r2;
                for a in 0..QN {
                    for b in a..QN {
                        let jj = jv[a][lane] * jv[b][lane];
                        self.ba[a][b][lane] += sa * jj;
                        self.bb[a][b][lane] += sb * jj;
                    }
                }
            }
        }
    }
}

/// The lanes summed and the channels' blocks placed in the parameter
/// layout.
fn finish_lanes<const QN: usize, const COV: bool>(
    lay: &Layout,
    sums: &[LaneSums<QN>],
    mo: &Moments,
    support: &[Largest],
) -> Acc {
    let lane_sum = |v: &[f64; LANES]| v.iter().sum::<f64>();
    let matrix = |m: &[[[f64; LANES]; QN]; QN]| -> [[f64; QN]; QN] {
        std::array::from_fn(|i| std::array::from_fn(|j| lane_sum(&m[i][j])))
    };
    let blocks: Vec<[[f64; QN]; QN]> = sums.iter().map(|s| matrix(&s.jtj)).collect();
    let rhs: Vec<[f64; QN]> = sums
        .iter()
        .map(|s| std::array::from_fn(|a| lane_sum(&s.jtr[a])))
        .collect();
    let ba: Vec<[[f64; QN]; QN]> = sums.iter().map(|s| matrix(&s.ba)).collect();
    let bb: Vec<[[f64; QN]; QN]> = sums.iter().map(|s| matrix(&s.bb)).collect();
    let cov = COV.then(|| CovBlocks {
        ba: &ba,
        bb: &bb,
        reg: std::array::from_fn(|i| lane_sum(&mo.reg[i])),
        errors: [
            lane_sum(&mo.sse),
            lane_sum(&mo.err[0]),
            lane_sum(&mo.err[1]),
            lane_sum(&mo.err[2]),
            mo.err[3].iter().fold(0.0, |a: f64, &b| a.max(b)),
        ],
        support,
    });
    assemble_acc::<QN>(lay, &blocks, &rhs, lane_sum(&mo.sse), cov)
}

/// `v[rows]` as one group of lanes, padded with `pad` (a whole group is a
/// plain load).
#[inline(always)]
fn lanes_of(v: &[f64], rows: std::ops::Range<usize>, pad: f64) -> [f64; LANES] {
    let part = &v[rows];
    match part.try_into() {
        Ok(group) => group,
        Err(_) => {
            let mut out = [pad; LANES];
            for (o, x) in out.iter_mut().zip(part) {
                *o = *x;
            }
            out
        }
    }
}

/// The metric's residuals and their derivatives in R for one group of lanes
/// (the metric a constant in each loop, so that the common ones vectorise).
#[inline(always)]
fn residuals(
    metric: Metric,
    r: &[f64; LANES],
    y: &[f64; LANES],
    ci: &[f64; LANES],
    floor: f64,
) -> ([f64; LANES], [f64; LANES]) {
    let mut res = [0.0; LANES];
    let mut dres = [0.0; LANES];
    let mut run = |m: Metric| {
        for l in 0..LANES {
            res[l] = m.residual(r[l], y[l], ci[l], floor);
            dres[l] = m.residual_derivative(r[l], y[l], ci[l], floor);
        }
    };
    match metric {
        Metric::L2 => run(Metric::L2),
        Metric::Cosine => run(Metric::Cosine),
        Metric::Relative => run(Metric::Relative),
        Metric::Log => run(Metric::Log),
    }
    (res, dres)
}

/// The sums of one pass over the whole problem at `x` (with the
/// covariance pass's when `cov`).
pub(crate) fn accumulate_all<M: FitModel>(
    pr: &Problem<'_, M>,
    metric: Metric,
    x: &Solution,
    free: &Free,
    cov: bool,
) -> Acc {
    // For a linear metric the samples out of every lobe's reach contribute
    // only diffuse residuals ρd·b0 − y, whose sums the problem holds per
    // bucket (those of the covariance pass too): visit only the samples
    // some lobe reaches. The covariance pass visits every sample where the
    // tail's residuals are at the rounding of its values (see
    // `TAIL_ROUNDING`).
    let tail = pr
        .tail_from(&x.shape_refs())
        .filter(|t| !cov || beyond_rounding(t, x));
    let n = tail.as_ref().map_or(pr.len(), |t| t.end);
    let add = |mut a: Acc, b: Acc| {
        a.jtj += b.jtj;
        a.jtr += b.jtr;
        a.sse += b.sse;
        if let (Some(s), Some(t)) = (a.cov.as_mut(), b.cov) {
            s.ba += t.ba;
            s.bb += t.bb;
            for i in 0..6 {
                s.reg[i] += t.reg[i];
            }
            s.errors = super::FitErrors::add_sums(s.errors, t.errors);
            s.support = std::mem::take(&mut s.support)
                .into_iter()
                .zip(&t.support)
                .map(|(a, b)| a.merge(b))
                .collect();
        }
        a
    };
    let mut acc = crate::par::chunked_reduce(
        n,
        32 * 1024,
        || accumulate(pr, metric, x, free, 0..0, cov),
        |r| accumulate(pr, metric, x, free, r, cov),
        add,
    );
    if let Some(tail) = tail {
        // centred sums (see `Tail`): the residual is d·b0 − u, d = ρd − r₀
        for (c, t) in tail.sums.iter().enumerate() {
            let d = x.rho_d[c] - tail.reference[c];
            let sse = centred_sse(t, d);
            acc.sse += sse;
            acc.jtj[(c, c)] += t[0];
            acc.jtr[c] += d * t[0] - t[1];
            if let Some(s) = acc.cov.as_mut() {
                s.errors[0] += sse;
                add_tail_cov(s, &tail, c, x.rho_d[c]);
            }
        }
    }
    acc
}

/// The tail's share Σ ω e² / Σ ω y² below which the covariance pass visits
/// its rows. Its error sums are what the report's error measures are made
/// of, and a residual e = R − y computed row by row, as the material's own
/// error measures compute it, carries a rounding of about ε·|y|: from the
/// centred sums the same sums come out rounded differently, by up to about
/// ε/ρ of themselves for a relative residual ρ (7·10⁻⁸ on a noiseless
/// Ward–Dür table with RMSE 2·10⁻¹⁴ against the 10⁻⁹ the round-trip tests
/// hold the report to). Below ρ = 3·10⁻⁷ the rows are visited.
const TAIL_ROUNDING: f64 = 1e-13;

/// Whether the tail's residuals at `x` are well above the rounding of its
/// values (see [`TAIL_ROUNDING`]): Σ ω e² > TAIL_ROUNDING · Σ ω y² over
/// its rows, from its centred sums (y = u + r₀·b0).
fn beyond_rounding(tail: &TailView<'_>, x: &Solution) -> bool {
    let (mut e2, mut y2) = (0.0, 0.0);
    for (c, t) in tail.sums.iter().enumerate() {
        let (r0, d) = (tail.reference[c], x.rho_d[c] - tail.reference[c]);
        e2 += centred_sse(t, d);
        y2 += (t[2] + 2.0 * r0 * t[1] + r0 * r0 * t[0]).max(0.0);
    }
    e2 > TAIL_ROUNDING * y2
}

/// Σ ω (d·b0 − u)² from the centred sums `t` = [Σ ω b0², Σ ω b0 u, Σ ω u²] of
/// the tail (see `Tail`), d = ρd − r₀; never below 0 for rounding.
fn centred_sse(t: &[f64; 3], d: f64) -> f64 {
    (d * d * t[0] - 2.0 * d * t[1] + t[2]).max(0.0)
}

/// Adds to the covariance pass's sums `s` what the rows of `tail` give in
/// channel `c` (diffuse ρd): what [`LaneSums::add`] and
/// [`Moments::add_errors`] add row by row, from the tail's sums (see
/// [`CovTail`]). Above the horizon R = ρd/π, below it R = 0 (u = y there);
/// the residual over the metric's derivative is R − y, and ε² of the noise
/// models is (R − y)².
fn add_tail_cov(s: &mut CovSums, tail: &TailView<'_>, c: usize, rho_d: f64) {
    let (a, b) = (&tail.cov[c], &tail.below[c]);
    let d = rho_d - tail.reference[c];
    let r = rho_d * INV_PI;
    let r2 = r * r;
    // Σ w (R − y)² = Σ w (d/π − u)² above the horizon
    let above =
        |t: &[f64; 3]| (d * d * INV_PI * INV_PI * t[0] - 2.0 * d * INV_PI * t[1] + t[2]).max(0.0);
    let (a_on, a_all) = (above(&a.on), above(&a.all));
    s.reg[0] += a.on[0] + b.on[0];
    s.reg[1] += a_on + b.on[2];
    if r2 > 0.0 {
        s.reg[2] += a.on[0];
        s.reg[3] += a_on / r2;
        s.reg[4] += a.on[0] * r2.ln();
        s.reg[5] += b.on[2];
    } else {
        s.reg[5] += a_on + b.on[2];
    }
    // the Jacobian row is (s·b0): Bₐ gets Σ ω² b0², B_b Σ ω² b0² R²
    let b0b0 = INV_PI * INV_PI;
    s.ba[(c, c)] += b0b0 * a.om2;
    s.bb[(c, c)] += b0b0 * a.om2 * r2;
    s.errors[1] += a_all + b.all[2];
    s.errors[2] += a.wy2 + b.wy2;
    s.errors[3] += a.all[0] + b.all[0];
    let mut most = s.errors[4];
    if a.y_lo <= a.y_hi {
        most = most.max((r - a.y_lo).abs()).max((a.y_hi - r).abs());
    }
    if b.y_lo <= b.y_hi {
        most = most.max(b.y_lo.abs()).max(b.y_hi.abs());
    }
    s.errors[4] = most;
}

/// What the polish found.
pub(crate) struct Polished {
    pub x: Solution,
    pub passes: u64,
    /// Passes over the run's screen (see [`Run::screen`]).
    pub screen_passes: u64,
    /// Whether it stopped on a criterion rather than its iteration limit.
    pub converged: bool,
    /// Standard errors in the layout ρd_c, ρs_{l,c}, shape axes (in their
    /// search coordinates), mix; `None` for parameters that are fixed, on a
    /// bound, or not determined by the data.
    pub std_err: Vec<Option<f64>>,
    /// JᵀWJ at the final point, in the same layout (for the identifiability
    /// checks).
    pub jtj: DMatrix<f64>,
    /// The noise model behind the standard errors.
    pub noise: Option<Noise>,
    /// The error measures at `x`, from the covariance pass (`None` without
    /// one).
    pub errors: Option<super::FitErrors>,
    /// Each lobe's support at `x` (see [`Problem::lobe_support`]), from the
    /// covariance pass (`None` without one).
    pub support: Option<Vec<usize>>,
}

/// The parameter accessors of the layout.
struct Params<'a> {
    lay: Layout,
    free: &'a Free,
}

impl<'a> Params<'a> {
    fn of<M: FitModel>(pr: &Problem<'_, M>, free: &'a Free) -> Params<'a> {
        Params {
            lay: Layout {
                nc: pr.channels(),
                lobes: pr.lobes,
                axes: free.space.axes.len(),
                mix: pr.mix,
            },
            free,
        }
    }

    fn is_free(&self, i: usize) -> bool {
        let (nc, l) = (self.lay.nc, self.lay.lobes);
        if i < nc {
            self.free.rho_d[i]
        } else if i < nc * (1 + l) {
            self.free.rho_s[(i - nc) / nc][(i - nc) % nc]
        } else if i < self.lay.mix() {
            true
        } else {
            self.free.mix
        }
    }
    /// Whether parameter `i` is a linear coefficient (a ρd or ρs).
    fn is_coefficient(&self, i: usize) -> bool {
        i < self.lay.axis(0)
    }
    fn bounds(&self, i: usize) -> (f64, f64) {
        let start = self.lay.axis(0);
        if i >= start && i < self.lay.mix() {
            self.free.space.axes[i - start].range
        } else {
            (0.0, 1.0)
        }
    }
    fn get(&self, x: &Solution, i: usize) -> f64 {
        let (nc, l) = (self.lay.nc, self.lay.lobes);
        if i < nc {
            x.rho_d[i]
        } else if i < nc * (1 + l) {
            x.rho_s[(i - nc) / nc][(i - nc) % nc]
        } else if i < self.lay.mix() {
            let a = &self.free.space.axes[i - self.lay.axis(0)];
            a.spec.to_coord(x.shape[a.lobe][a.j])
        } else {
            x.mix.first().copied().unwrap_or(0.0)
        }
    }
    fn set(&self, x: &mut Solution, i: usize, v: f64) {
        let (nc, l) = (self.lay.nc, self.lay.lobes);
        if i < nc {
            x.rho_d[i] = v;
        } else if i < nc * (1 + l) {
            x.rho_s[(i - nc) / nc][(i - nc) % nc] = v;
        } else if i < self.lay.mix() {
            let a = &self.free.space.axes[i - self.lay.axis(0)];
            x.shape[a.lobe][a.j] = a.spec.from_coord(v);
        } else {
            x.mix.iter_mut().for_each(|t| *t = v);
        }
    }
}

/// How a polish runs.
pub(crate) struct Run<'s, 'a, M: FitModel> {
    /// Levenberg–Marquardt steps at most.
    pub max_iter: usize,
    /// Whether the standard errors are computed at the end (a pass of its
    /// own).
    pub covariance: bool,
    /// A subsample of the problem on which a long trial step is tried
    /// first: a step whose error rises there by more than [`SCREEN_RISE`]
    /// is rejected without a pass over the problem.
    pub screen: Option<&'s Problem<'a, M>>,
}

/// Runs the Levenberg–Marquardt steps of `run` from `x`.
pub(crate) fn polish<'a, M: FitModel>(
    pr: &Problem<'a, M>,
    metric: Metric,
    x: Solution,
    free: &Free,
    run: &Run<'_, 'a, M>,
) -> Polished {
    let acc = accumulate_all(pr, metric, &x, free, false);
    polish_from(pr, metric, x, free, run, acc)
}

/// The first pass of a polish, and the share of the error its first step
/// (undamped, within the bounds) promises to remove: how far the start is
/// from the minimum, for the price of the pass the polish needs anyway.
pub(crate) struct Probe {
    acc: Acc,
    gain: f64,
}

impl Probe {
    pub fn new<M: FitModel>(
        pr: &Problem<'_, M>,
        metric: Metric,
        x: &Solution,
        free: &Free,
    ) -> Probe {
        let acc = accumulate_all(pr, metric, x, free, false);
        let ps = Params::of(pr, free);
        let active = active_set(&ps, x, &acc);
        let gain = match bounded_delta(&acc.jtj, &acc, &ps, x, &active, INITIAL_DAMPING) {
            Some((set, delta)) if acc.sse > 0.0 => {
                let pred = predicted_gain(&acc.jtr, &acc.jtj, &set, &delta);
                let step = Promise {
                    hessian: &acc.jtj,
                    acc: &acc,
                    active: &active,
                    lambda: INITIAL_DAMPING,
                };
                step.beyond_coefficients(metric, &ps, x, pred) / acc.sse
            }
            _ => 0.0,
        };
        Probe { acc, gain }
    }

    /// The promised share (0 where no step is possible; may be NaN); under a
    /// linear metric, the share beyond what the linear coefficients alone
    /// gain (see [`Promise::beyond_coefficients`]), so that a start whose
    /// coefficients come from a subsample is judged by its shapes.
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// The pass, for [`polish_from`] the probed start.
    pub fn into_pass(self) -> Acc {
        self.acc
    }
}

/// The damping of a polish's first step.
const INITIAL_DAMPING: f64 = 1e-9;

/// The parameters a step moves: free, and not pinned at a bound by an
/// outward gradient.
fn active_set(ps: &Params<'_>, x: &Solution, acc: &Acc) -> Vec<usize> {
    (0..ps.lay.len())
        .filter(|&i| ps.is_free(i) && acc.jtj[(i, i)] > 0.0)
        .filter(|&i| {
            let (lo, hi) = ps.bounds(i);
            let v = ps.get(x, i);
            let g = acc.jtr[i]; // descent direction is −g
            !((v <= lo && g > 0.0) || (v >= hi && g < 0.0))
        })
        .collect()
}

/// The decrease of the error the quadratic model with Hessian `hessian`
/// predicts for the step `delta` on `set`: −(2 gᵀδ + δᵀHδ).
fn predicted_gain(
    jtr: &DVector<f64>,
    hessian: &DMatrix<f64>,
    set: &[usize],
    delta: &DVector<f64>,
) -> f64 {
    let mut pred = 0.0;
    for (pi, &i) in set.iter().enumerate() {
        pred -= 2.0 * jtr[i] * delta[pi];
        for (qi, &j) in set.iter().enumerate() {
            pred -= delta[pi] * hessian[(i, j)] * delta[qi];
        }
    }
    pred
}

/// A step's quadratic model: the Hessian, the pass it was built from, the
/// parameters it moves and its damping.
struct Promise<'s> {
    hessian: &'s DMatrix<f64>,
    acc: &'s Acc,
    active: &'s [usize],
    lambda: f64,
}

impl Promise<'_> {
    /// The part of `pred`, the gain the step promises, that the linear
    /// coefficients moved alone would not get. Under a linear metric the
    /// error is exactly quadratic in the coefficients, so their part of a
    /// promise is kept to rounding and the rest measures how far the shapes
    /// (and the mix) are from their minimum. Under `log`, `pred` itself.
    fn beyond_coefficients(&self, metric: Metric, ps: &Params<'_>, x: &Solution, pred: f64) -> f64 {
        if !metric.is_linear() {
            return pred;
        }
        let alone: Vec<usize> = (self.active.iter().copied())
            .filter(|&i| ps.is_coefficient(i))
            .collect();
        let part = bounded_delta(self.hessian, self.acc, ps, x, &alone, self.lambda)
            .map_or(0.0, |(set, delta)| {
                predicted_gain(&self.acc.jtr, self.hessian, &set, &delta)
            });
        (pred - part).max(0.0)
    }
}

/// [`polish`] from the start's first pass `acc` (the pass at `x`).
pub(crate) fn polish_from<'a, M: FitModel>(
    pr: &Problem<'a, M>,
    metric: Metric,
    mut x: Solution,
    free: &Free,
    run: &Run<'_, 'a, M>,
    mut acc: Acc,
) -> Polished {
    let steps = Steps {
        pr,
        metric,
        free,
        ps: Params::of(pr, free),
        screen: run.screen,
        screen_passes: Cell::new(0),
        covariance: run.covariance,
        speculated_at: RefCell::new(None),
    };
    let p = steps.ps.lay.len();
    let mut passes = 1u64;
    let mut lambda = INITIAL_DAMPING;
    let mut converged = false;
    let mut secant = Secant::new(p);
    for _ in 0..run.max_iter {
        if acc.sse == 0.0 {
            converged = true;
            break;
        }
        let active = active_set(&steps.ps, &x, &acc);
        if active.is_empty() {
            converged = true;
            break;
        }
        let before: Vec<f64> = (0..p).map(|i| steps.ps.get(&x, i)).collect();
        let gradient = acc.jtr.clone();
        match steps.step(&active, &mut x, &mut acc, &mut secant, &mut lambda) {
            Step::Improved { passes: n } => {
                passes += n;
                let moved = DVector::from_fn(p, |i, _| steps.ps.get(&x, i) - before[i]);
                secant.update(&moved, &(&acc.jtr - &gradient), &acc.jtj);
            }
            Step::Done { passes: n } => {
                passes += n;
                converged = true;
                break;
            }
        }
    }
    let (std_err, noise, jtj, errors, support) = if run.covariance {
        // the covariance pass at the final point, over every sample (those
        // out of every lobe's reach from the tail's sums under a linear
        // metric; the last step's own pass where that was one, see
        // `SPECULATE`)
        let speculated = steps.speculated_at.borrow();
        let final_pass =
            if acc.cov.is_some() && speculated.as_ref().is_some_and(|a| a.same_point(&x)) {
                acc.clone()
            } else {
                passes += 1;
                accumulate_all(pr, metric, &x, free, true)
            };
        let (std_err, noise) = sandwich(pr, &steps.ps, &x, &final_pass);
        let cov = final_pass.cov.as_ref();
        let errors = cov.map(|c| super::FitErrors::from_sums(c.errors));
        let support = cov.map(|c| c.support.iter().map(Largest::support).collect());
        (std_err, noise, final_pass.jtj, errors, support)
    } else {
        (vec![None; p], None, acc.jtj.clone(), None, None)
    };
    acc.sse = acc.sse.max(0.0);
    x.sse = acc.sse;
    Polished {
        x,
        passes,
        screen_passes: steps.screen_passes.get(),
        converged,
        std_err,
        jtj,
        noise,
        errors,
        support,
    }
}

enum Step {
    /// A step was taken (after `passes` passes, the rejected trials
    /// included) and the fixed point is not reached yet.
    Improved { passes: u64 },
    /// The fixed point is reached (after `passes` extra passes).
    Done { passes: u64 },
}

/// A step promising less than this share of the error is near enough to
/// the minimum that its verifying pass is made the covariance pass (once a
/// polish): the next step then promises almost nothing, the polish stops,
/// and that pass serves as the final one (Phong on a 1M-row table: two
/// passes over the table instead of three). Under a linear metric only the
/// promise beyond the coefficients' part counts (see
/// [`Promise::beyond_coefficients`]): that part is exact, so a start whose
/// coefficients come from the search's subsample is one step from the
/// minimum too. A covariance pass adds the sandwich's and the error
/// measures' sums to a plain pass's, so a guess that turns out wrong costs
/// that difference.
const SPECULATE: f64 = 1e-6;

/// Largest damping tried before the point is taken as a minimum: the
/// damped step is then a gradient step 10⁻¹² of the Gauss–Newton one.
const LAMBDA_MAX: f64 = 1e12;

/// The secant estimate S of the second-order part Σ w r ∇²r of the
/// Hessian, which JᵀWJ leaves out (Dennis, Gay & Welsch 1981, NL2SOL): on a
/// table the model misses (every measured table), the residuals are large,
/// and Gauss–Newton alone converges only linearly, each step a fixed share
/// of the way (a Phong lobe fitted to a Cook–Torrance MERL table took seven
/// steps, each a thirteenth of the one before). With JᵀWJ + S the step is
/// quasi-Newton and converges superlinearly; the minimum it converges to is
/// the same (the gradient is the same), only the path is shorter.
///
/// The correction is used while it works: once a corrected step is no
/// descent (H not positive definite, no predicted gain, or the error rises),
/// it is dropped for the rest of the polish, which goes on as plain
/// Levenberg–Marquardt — in a long curved valley a rank-one estimate
/// rebuilt from each short step overshoots again and again.
struct Secant {
    s: DMatrix<f64>,
    dropped: bool,
}

impl Secant {
    fn new(p: usize) -> Secant {
        Secant {
            s: DMatrix::zeros(p, p),
            dropped: false,
        }
    }

    /// The symmetric rank-one update for a step `moved` over which the
    /// gradient JᵀWr changed by `change`, with JᵀWJ `jtj` at the new point:
    /// S·moved = change − JᵀWJ·moved afterwards (skipped when the update's
    /// denominator is too small to be trusted, as usual for SR1).
    fn update(&mut self, moved: &DVector<f64>, change: &DVector<f64>, jtj: &DMatrix<f64>) {
        if self.dropped {
            return;
        }
        let v = change - jtj * moved - &self.s * moved;
        let d = v.dot(moved);
        if d.abs() > 1e-8 * v.norm() * moved.norm() && d.is_finite() {
            self.s += &v * v.transpose() / d;
        }
        if !self.s.iter().all(|e| e.is_finite()) {
            self.s.fill(0.0);
        }
    }

    /// Whether the correction is in use (not dropped, and not 0 yet).
    fn in_use(&self) -> bool {
        self.s.iter().any(|&e| e != 0.0)
    }

    /// Drops the correction for the rest of the polish where it is in use;
    /// whether it was (the step is then retried without it).
    fn drop_if_used(&mut self) -> bool {
        if !self.in_use() {
            return false;
        }
        self.s.fill(0.0);
        self.dropped = true;
        true
    }
}

/// Nielsen's damping update after an accepted step whose gain was `ratio`
/// times the predicted one: a step the model predicted well (ratio near 1)
/// lowers the damping threefold, a poorer one less.
fn lowered_damping(lambda: f64, ratio: f64) -> f64 {
    let lower = (1.0 - (2.0 * ratio - 1.0).powi(3)).max(1.0 / 3.0);
    (lambda * lower).max(1e-12)
}

/// Takes the step to `xn`, deep in the quadratic regime (see
/// [`Steps::step`]), without a verifying pass: the error falls by the
/// predicted gain `pred`. Where the sums at `x` are the covariance pass's,
/// a step that promises below 10⁻¹² of the error (RMSE 5·10⁻¹³) is left
/// untaken and those sums serve as the final pass.
fn take_unverified(x: &mut Solution, sums: &mut Acc, xn: Solution, pred: f64) {
    if sums.cov.is_some() && pred < 1e-12 * sums.sse {
        return;
    }
    *x = xn;
    sums.sse -= pred;
}

/// A long trial step is rejected on the screen (see [`Run::screen`]) when
/// its error rises there by more than this share of the error plus
/// [`SCREEN_GAINS`] times the share the step promises to gain. Only a gross
/// rise is judged on the subsample: its minimum is not the table's, and from
/// the subsample's minimum (where the polish of the whole table starts) a
/// step that gains g on the table rises there by about g (Ward on the MERL
/// table: a step that gained 2.3·10⁻⁴ on the table rose 1.9·10⁻⁴ on the
/// subsample).
const SCREEN_RISE: f64 = 1e-4;

/// See [`SCREEN_RISE`].
const SCREEN_GAINS: f64 = 4.0;

/// A trial step moving some parameter by more than this (relative) is
/// tried on the screen first: a long step is the one the quadratic model is
/// least likely to predict (on a barely determined direction the
/// undamped step may cross the whole range).
const SCREEN_MOVE: f64 = 0.1;

/// What the steps of one polish share.
struct Steps<'s, 'p, 'a, M: FitModel> {
    pr: &'p Problem<'a, M>,
    metric: Metric,
    free: &'p Free,
    ps: Params<'p>,
    screen: Option<&'s Problem<'a, M>>,
    screen_passes: Cell<u64>,
    /// Whether the polish ends in a covariance pass.
    covariance: bool,
    /// The point of the verifying pass that was made the covariance pass
    /// (see [`SPECULATE`]; once a polish).
    speculated_at: RefCell<Option<Solution>>,
}

impl<M: FitModel> Steps<'_, '_, '_, M> {
    /// One Levenberg–Marquardt step on the `active` parameters, raising the
    /// damping tenfold until the error decreases (up to [`LAMBDA_MAX`]).
    /// The quadratic model is JᵀWJ + S; where that step is no descent (S
    /// misjudged the curvature), S is dropped (see [`Secant`]) and the step
    /// taken on JᵀWJ alone.
    fn step(
        &self,
        active: &[usize],
        x: &mut Solution,
        sums: &mut Acc,
        secant: &mut Secant,
        lambda: &mut f64,
    ) -> Step {
        let ps = &self.ps;
        let mut extra = 0;
        // the screen's error at x, once a long trial needs it
        let mut screened_at: Option<f64> = None;
        while *lambda <= LAMBDA_MAX {
            let acc = &*sums;
            let hessian = if secant.in_use() {
                &acc.jtj + &secant.s
            } else {
                acc.jtj.clone()
            };
            let Some((set, delta)) = bounded_delta(&hessian, acc, ps, x, active, *lambda) else {
                if !secant.drop_if_used() {
                    *lambda *= 100.0;
                }
                continue;
            };
            // below 1e-15 of the error the fixed point is reached to working
            // precision (a correction that predicts no gain is not trusted)
            let pred = predicted_gain(&acc.jtr, &hessian, &set, &delta);
            if pred.is_nan() || pred <= 1e-15 * acc.sse {
                if secant.drop_if_used() {
                    continue;
                }
                return Step::Done { passes: extra };
            }
            let Trial { xn, clamped, moved } = trial(ps, x, &set, &delta);
            if xn == *x {
                return Step::Done { passes: extra };
            }
            // A step whose predicted gain is below 1e-9 of the error, none
            // of whose parameters hit a bound and none moves by more than
            // 10⁻⁶ (relative), is deep in the quadratic regime: take it
            // without a verifying pass. (A long step with a tiny predicted
            // gain is not: a shape the data barely determine — ρs ≈ 0 — may
            // jump far.)
            if pred < 1e-9 * acc.sse && !clamped && moved <= 1e-6 {
                take_unverified(x, sums, xn, pred);
                return Step::Done { passes: extra };
            }
            let rejected_on_screen = moved > SCREEN_MOVE
                && self.rises_on_screen(x, &xn, pred / acc.sse, &mut screened_at);
            let an = if rejected_on_screen {
                None
            } else {
                extra += 1;
                let promise = Promise {
                    hessian: &hessian,
                    acc,
                    active,
                    lambda: *lambda,
                };
                Some(self.verify(x, &xn, &promise, pred))
            };
            if let Some(an) = an.filter(|an| an.sse.is_finite() && an.sse <= acc.sse) {
                let rel = (acc.sse - an.sse) / acc.sse.max(f64::MIN_POSITIVE);
                *lambda = lowered_damping(*lambda, (acc.sse - an.sse) / pred);
                *x = xn;
                *sums = an;
                return if rel > 1e-12 && moved > 1e-11 {
                    Step::Improved { passes: extra }
                } else {
                    Step::Done { passes: extra - 1 }
                };
            }
            // a corrected model that overshot is retried on JᵀWJ at this
            // damping
            if !secant.drop_if_used() {
                *lambda = (*lambda * 10.0).max(damping_scale(&hessian, acc, &set));
            }
        }
        // no decrease at any damping: the point is a minimum to working
        // precision
        Step::Done { passes: extra }
    }

    /// The pass that verifies the step from `x` to `xn` (predicted gain
    /// `pred`), made the covariance pass as well where the step promises
    /// less than [`SPECULATE`] of the error beyond the coefficients' part
    /// (once a polish).
    fn verify(&self, x: &Solution, xn: &Solution, promise: &Promise<'_>, pred: f64) -> Acc {
        let cov = self.covariance
            && self.speculated_at.borrow().is_none()
            && promise.beyond_coefficients(self.metric, &self.ps, x, pred)
                < SPECULATE * promise.acc.sse;
        if cov {
            *self.speculated_at.borrow_mut() = Some(xn.clone());
        }
        accumulate_all(self.pr, self.metric, xn, self.free, cov)
    }

    /// Whether the error on the screen rises from `x` (its error there kept
    /// in `at_x` once computed) to `xn` by more than [`SCREEN_RISE`] allows
    /// for a step that promises the share `gain`; false without a screen.
    fn rises_on_screen(
        &self,
        x: &Solution,
        xn: &Solution,
        gain: f64,
        at_x: &mut Option<f64>,
    ) -> bool {
        let Some(screen) = self.screen else {
            return false;
        };
        let sse = |x: &Solution| {
            self.screen_passes.set(self.screen_passes.get() + 1);
            accumulate_all(screen, self.metric, x, self.free, false).sse
        };
        let before = *at_x.get_or_insert_with(|| sse(x));
        let after = sse(xn);
        !(after.is_finite() && after <= before * (1.0 + SCREEN_RISE + SCREEN_GAINS * gain))
    }
}

/// A trial point of [`Steps::step`]: x + δ on the parameters stepped.
struct Trial {
    xn: Solution,
    /// Whether a bound clamped some parameter's step.
    clamped: bool,
    /// The largest move, relative to |x| + 10⁻³.
    moved: f64,
}

/// x + `delta` on the parameters `set`, each clamped to its bounds.
fn trial(ps: &Params<'_>, x: &Solution, set: &[usize], delta: &DVector<f64>) -> Trial {
    let mut xn = x.clone();
    for (pi, &i) in set.iter().enumerate() {
        let (lo, hi) = ps.bounds(i);
        ps.set(&mut xn, i, (ps.get(x, i) + delta[pi]).clamp(lo, hi));
    }
    let clamped = set
        .iter()
        .enumerate()
        .any(|(pi, &i)| ps.get(&xn, i) != ps.get(x, i) + delta[pi]);
    let moved = set
        .iter()
        .map(|&i| (ps.get(&xn, i) - ps.get(x, i)).abs() / (ps.get(x, i).abs() + 1e-3))
        .fold(0.0, f64::max);
    Trial { xn, clamped, moved }
}

/// The damping below which a step hardly differs from the undamped one:
/// the smallest eigenvalue of H scaled to unit diagonal JᵀWJ over `set` (0
/// when H is not positive definite there). After a rejected step the
/// damping jumps to at least this: raising a damping far below it tenfold
/// at a time repeats the rejected step — a pass each — until it gets there.
fn damping_scale(hessian: &DMatrix<f64>, acc: &Acc, set: &[usize]) -> f64 {
    let k = set.len();
    let scaled = DMatrix::<f64>::from_fn(k, k, |a, b| {
        let (i, j) = (set[a], set[b]);
        hessian[(i, j)] / (acc.jtj[(i, i)] * acc.jtj[(j, j)]).sqrt()
    });
    let low = scaled.symmetric_eigenvalues().min();
    if low.is_finite() {
        low.max(0.0)
    } else {
        0.0
    }
}

/// The damped step (H + λ·diag JᵀWJ) δ = −Jᵀr on the parameters
/// `active`, less every parameter that sits on a bound and whose step points
/// out of it (the step re-solved without it, until none does): a projected
/// step that would push such a parameter outwards is no descent direction
/// for the others. The parameters kept and their steps; `None` when the
/// matrix is not positive definite.
fn bounded_delta(
    hessian: &DMatrix<f64>,
    acc: &Acc,
    ps: &Params<'_>,
    x: &Solution,
    active: &[usize],
    lambda: f64,
) -> Option<(Vec<usize>, DVector<f64>)> {
    let mut set = active.to_vec();
    loop {
        let k = set.len();
        let mut a = DMatrix::<f64>::zeros(k, k);
        let mut b = DVector::<f64>::zeros(k);
        for (pi, &i) in set.iter().enumerate() {
            b[pi] = -acc.jtr[i];
            for (qi, &j) in set.iter().enumerate() {
                a[(pi, qi)] = hessian[(i, j)];
            }
            a[(pi, pi)] += lambda * acc.jtj[(i, i)];
        }
        let delta = a.cholesky()?.solve(&b);
        let keep: Vec<usize> = set
            .iter()
            .zip(delta.iter())
            .filter(|(&i, &d)| {
                let (lo, hi) = ps.bounds(i);
                let v = ps.get(x, i);
                !((v <= lo && d < 0.0) || (v >= hi && d > 0.0))
            })
            .map(|(&i, _)| i)
            .collect();
        if keep.len() == set.len() {
            return Some((set, delta));
        }
        set = keep;
    }
}

/// Standard errors from the sandwich covariance A⁻¹ B A⁻¹ with A = JᵀWJ and
/// the meat B = a·Bₐ + b·B_b of the noise model Var(y) = a + b·R² fitted to
/// the residuals (see [`CovSums`]), over the parameters that are free and
/// strictly inside their bounds; a, b carry the n/(n − p) correction.
///
/// The model-based meat replaces White's Σ (w r)² J Jᵀ, whose estimate is
/// dominated by a few grazing samples with huge values and residuals (it
/// under-reported the spread of Cook–Torrance estimates 2–8× on 3 %
/// multiplicative noise): a noise model fitted to all residuals at once
/// pools them, and multiplicative noise — the usual case in measurements —
/// is one of its two terms.
fn sandwich<M: FitModel>(
    pr: &Problem<'_, M>,
    ps: &Params<'_>,
    x: &Solution,
    acc: &Acc,
) -> (Vec<Option<f64>>, Option<Noise>) {
    let p = ps.lay.len();
    let mut std_err = vec![None; p];
    let Some(sums) = &acc.cov else {
        return (std_err, None);
    };
    let (a, b) = noise_model(&sums.reg);
    let noise = Some(if b > 0.0 {
        Noise::Multiplicative(b.sqrt())
    } else {
        Noise::Additive(a.sqrt())
    });
    let inside: Vec<usize> = (0..p)
        .filter(|&i| ps.is_free(i) && acc.jtj[(i, i)] > 0.0)
        .filter(|&i| {
            let (lo, hi) = ps.bounds(i);
            let v = ps.get(x, i);
            v > lo && v < hi
        })
        .collect();
    let n_obs = (pr.wt.iter().filter(|&&w| w > 0.0).count() * ps.lay.nc) as f64;
    let dof = n_obs - inside.len() as f64;
    if inside.is_empty() || dof <= 0.0 {
        return (std_err, noise);
    }
    let scale = n_obs / dof;
    let k = inside.len();
    let sub = |m: &DMatrix<f64>| DMatrix::<f64>::from_fn(k, k, |i, j| m[(inside[i], inside[j])]);
    let meat = sub(&sums.ba) * (a * scale) + sub(&sums.bb) * (b * scale);
    if let Some(inv) = sub(&acc.jtj).try_inverse() {
        let cov = &inv * meat * &inv;
        for (pi, &i) in inside.iter().enumerate() {
            let v = cov[(pi, pi)];
            if v.is_finite() && v >= 0.0 {
                std_err[i] = Some(v.sqrt());
            }
        }
    }
    (std_err, noise)
}

/// The noise model fitted to the residuals, with its σ: Var(y) = σ² or
/// Var(y) = σ²·R².
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Noise {
    /// Additive, σ in the units of R.
    Additive(f64),
    /// Multiplicative, σ relative.
    Multiplicative(f64),
}

/// The noise model (a, b) of Var(y) = a + b·R²: purely additive (a = the
/// mean of (m/d)²) or purely multiplicative (b = the mean of (m/(dR))²),
/// whichever has the larger Gaussian likelihood of the residuals. Each is a
/// mean of squared standardised residuals, which is stable where a fit of m²
/// itself is dominated by a few large values.
fn noise_model(s: &[f64; 6]) -> (f64, f64) {
    let [wa, sa, wb, sb, lr, e0] = *s;
    let a = if wa > 0.0 { sa / wa } else { 0.0 };
    let b = if wb > 0.0 { sb / wb } else { 0.0 };
    if b.is_nan() || b <= 0.0 || e0 > 0.0 {
        return (a, 0.0);
    }
    if a.is_nan() || a <= 0.0 {
        return (0.0, b);
    }
    // −2 log-likelihood per unit weight (constants dropped): additive
    // ln a + 1; multiplicative ln b + mean ln R² + 1
    let nll_a = a.ln();
    let nll_b = b.ln() + lr / wb;
    if nll_b < nll_a {
        (0.0, b)
    } else {
        (a, 0.0)
    }
}

/// The layout index of ρd_c, ρs_{l,c}, shape axis a and the mix, for
/// reading [`Polished::std_err`].
pub(crate) struct Index {
    pub nc: usize,
    pub lobes: usize,
    pub axes: usize,
}

impl Index {
    pub fn rho_d(&self, c: usize) -> usize {
        c
    }
    pub fn rho_s(&self, l: usize, c: usize) -> usize {
        self.nc * (1 + l) + c
    }
    pub fn axis(&self, a: usize) -> usize {
        self.nc * (1 + self.lobes) + a
    }
    pub fn mix(&self) -> usize {
        self.nc * (1 + self.lobes) + self.axes
    }
}
