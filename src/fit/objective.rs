//! The objective of the shape search: shape values → the best linear part
//! (variable projection, Golub & Pereyra 1973).
//!
//! For fixed shapes the coefficients (ρd, ρs₁, ρs₂) of every channel are a
//! bounded linear least-squares problem on the Gram matrices
//! ([`super::linear`]); a free mix value t (Schlick's F0, shared by the
//! channels) is solved on the same matrices by a scan and Brent's method,
//! with no further pass over the data.

use super::linear::Gram;
use super::problem::{Grams, Problem, Solution, MAX_RAW};
use crate::bases::{FitModel, ParamSpec};
use argmin::core::{CostFunction, Executor};
use argmin::solver::brent::BrentOpt;
use std::sync::atomic::{AtomicU64, Ordering};

/// One searched coordinate: shape parameter `j` of lobe `lobe`, in the
/// parameter's search coordinate (ln for log parameters), within `range`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    pub lobe: usize,
    pub j: usize,
    pub spec: &'static ParamSpec,
    pub range: (f64, f64),
}

/// The searched coordinates and the values of the others.
#[derive(Debug, Clone)]
pub(crate) struct ShapeSpace {
    pub axes: Vec<Axis>,
    /// Every lobe's shape values; the axes' entries are overwritten.
    pub base: Vec<Vec<f64>>,
}

impl ShapeSpace {
    /// The shapes of every lobe at coordinates `u` (clamped to the ranges).
    pub fn shapes(&self, u: &[f64]) -> Vec<Vec<f64>> {
        let mut s = self.base.clone();
        for (a, &x) in self.axes.iter().zip(u) {
            s[a.lobe][a.j] = a.spec.from_coord(x.clamp(a.range.0, a.range.1));
        }
        s
    }

    /// The squared distance of `u` outside the ranges (a penalty).
    pub fn outside(&self, u: &[f64]) -> f64 {
        self.axes
            .iter()
            .zip(u)
            .map(|(a, &x)| (x - x.clamp(a.range.0, a.range.1)).powi(2))
            .sum()
    }
}

/// Shape values → best linear part.
pub(crate) struct Objective<'a, M: FitModel> {
    pub problem: Problem<'a, M>,
    /// A subsample of `problem` for the search on large tables.
    pub scan: Option<Problem<'a, M>>,
    /// A larger subsample on which the polish runs before the whole table,
    /// on the largest tables: its minimum is closer to the table's than the
    /// search's is, and its passes cost a fraction of a full one. Built on
    /// first use (see [`Objective::refine`]).
    pub refine: Option<Refine<'a, M>>,
    /// Fixed ρd per channel.
    pub rho_d: Vec<Option<f64>>,
    /// Fixed ρs of the first lobe per channel.
    pub rho_s: Vec<Option<f64>>,
    /// A fixed mix per channel; `None` when it is fitted (or unused).
    pub mix_fixed: Option<Vec<f64>>,
    /// Passes over the whole table.
    pub evaluations: AtomicU64,
}

/// The polish's intermediate subsample: how to draw it, and once drawn, it.
pub(crate) struct Refine<'a, M: FitModel> {
    /// The sharpness whose reach is kept whole, and the stride of the rest.
    pub sharp: f64,
    pub stride: usize,
    pub drawn: std::sync::OnceLock<Problem<'a, M>>,
}

impl<'a, M: FitModel> Objective<'a, M> {
    /// The polish's intermediate subsample, drawn on first use; `None` on a
    /// table too small for one.
    pub fn refine(&self) -> Option<&Problem<'a, M>> {
        self.refine.as_ref().map(|r| {
            r.drawn
                .get_or_init(|| self.problem.subsample(r.sharp, r.stride))
        })
    }
}

impl<M: FitModel> Objective<'_, M> {
    /// The problem the search runs on: the subsample when there is one.
    pub fn search_problem(&self) -> &Problem<'_, M> {
        self.scan.as_ref().unwrap_or(&self.problem)
    }

    /// The same fixed values on another problem, searched whole.
    pub fn on<'b>(&self, problem: Problem<'b, M>) -> Objective<'b, M> {
        Objective {
            problem,
            scan: None,
            refine: None,
            rho_d: self.rho_d.clone(),
            rho_s: self.rho_s.clone(),
            mix_fixed: self.mix_fixed.clone(),
            evaluations: AtomicU64::new(0),
        }
    }

    /// The best linear part at `shapes` on the full table.
    pub fn linear(&self, shapes: &[Vec<f64>]) -> Solution {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        self.linear_on(&self.problem, shapes)
    }

    /// The best linear part at `shapes` on the search problem.
    pub fn search_linear(&self, shapes: &[Vec<f64>]) -> Solution {
        if self.scan.is_none() {
            self.evaluations.fetch_add(1, Ordering::Relaxed);
        }
        self.linear_on(self.search_problem(), shapes)
    }

    fn linear_on(&self, pr: &Problem<'_, M>, shapes: &[Vec<f64>]) -> Solution {
        let prepared: Vec<M::Prepared> = shapes.iter().map(|s| M::prepare(&pr.opts, s)).collect();
        let refs: Vec<&[f64]> = shapes.iter().map(Vec::as_slice).collect();
        let g = pr.grams(&prepared, &refs);
        let nc = g.len();
        let at = |t: &[f64]| self.solve_channels(pr, &g, t, shapes);
        if !pr.mix {
            return at(&vec![0.0; nc]);
        }
        if let Some(t) = &self.mix_fixed {
            return at(t);
        }
        best_mix(|t| at(&vec![t; nc]))
    }

    /// Best coefficients for raw Gram matrices `g` and per-channel mix `t`.
    fn solve_channels(
        &self,
        pr: &Problem<'_, M>,
        g: &Grams,
        t: &[f64],
        shapes: &[Vec<f64>],
    ) -> Solution {
        let lobes = pr.lobes;
        let mut out = Solution {
            rho_d: Vec::with_capacity(g.len()),
            rho_s: vec![Vec::with_capacity(g.len()); lobes],
            shape: shapes.to_vec(),
            mix: t.to_vec(),
            sse: 0.0,
        };
        let raw = pr.raw_index();
        for (c, g5) in g.iter().enumerate() {
            let g3 = project(g5, &raw, lobes, pr.mix, t[c]);
            let fixed = [
                self.rho_d[c],
                if lobes >= 1 { self.rho_s[c] } else { Some(0.0) },
                if lobes >= 2 { None } else { Some(0.0) },
            ];
            let (x, e) = g3.solve_box(&[0.0; 3], &[1.0; 3], &fixed);
            out.sse += e;
            out.rho_d.push(x[0]);
            for l in 0..lobes {
                out.rho_s[l].push(x[1 + l]);
            }
        }
        out
    }
}

/// The projection of raw Gram sums onto (ρd, ρs₁, ρs₂): lobe l's basis is
/// Aₗ + t·Bₗ.
fn project(g: &Gram<MAX_RAW>, raw: &[(usize, usize)], lobes: usize, mix: bool, t: f64) -> Gram<3> {
    // T: 3 × MAX_RAW
    let mut tm = [[0.0; MAX_RAW]; 3];
    tm[0][0] = 1.0;
    let step = 1 + usize::from(mix);
    for l in 0..lobes {
        let a = raw[1 + l * step].0;
        tm[1 + l][a] = 1.0;
        if mix {
            tm[1 + l][raw[2 + l * step].0] = t;
        }
    }
    let mut out = Gram::<3>::default();
    for i in 0..3 {
        for j in 0..3 {
            let mut s = 0.0;
            for p in 0..MAX_RAW {
                if tm[i][p] == 0.0 {
                    continue;
                }
                for q in 0..MAX_RAW {
                    s += tm[i][p] * g.g[p][q] * tm[j][q];
                }
            }
            out.g[i][j] = s;
        }
        out.r[i] = (0..MAX_RAW).map(|p| tm[i][p] * g.r[p]).sum();
    }
    out.yy = g.yy;
    out
}

/// The best mix value t ∈ [0, 1]: a 21-point scan, then Brent's method in
/// the bracket around the best point; never worse than the scan.
fn best_mix(at: impl Fn(f64) -> Solution) -> Solution {
    let n = 21;
    let grid: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let mut best = (0usize, f64::INFINITY);
    for (i, &t) in grid.iter().enumerate() {
        let e = at(t).sse;
        if e < best.1 {
            best = (i, e);
        }
    }
    let lo = grid[best.0.saturating_sub(1)];
    let hi = grid[(best.0 + 1).min(n - 1)];
    struct Inner<'b, F: Fn(f64) -> f64>(&'b F);
    impl<F: Fn(f64) -> f64> CostFunction for Inner<'_, F> {
        type Param = f64;
        type Output = f64;
        fn cost(&self, p: &f64) -> Result<f64, argmin::core::Error> {
            Ok((self.0)(*p))
        }
    }
    let f = |x: f64| at(x.clamp(0.0, 1.0)).sse;
    let solver = BrentOpt::new(lo, hi).set_tolerance(1e-12, 1e-14);
    let t = Executor::new(Inner(&f), solver)
        .configure(|s| s.max_iters(100))
        .run()
        .ok()
        .and_then(|r| r.state.best_param)
        .unwrap_or(grid[best.0]);
    let cand = at(t.clamp(0.0, 1.0));
    let grid_best = at(grid[best.0]);
    if grid_best.sse < cand.sse {
        grid_best
    } else {
        cand
    }
}
