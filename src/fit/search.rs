//! The shape search: a coarse grid over the searched coordinates (so a
//! sharp lobe is not missed), then an argmin solver from the grid's best
//! point — Brent's method in 1-D (cycled over the coordinates in n-D),
//! Nelder–Mead, or L-BFGS with a central-difference gradient.

use super::objective::{Objective, ShapeSpace};
use super::solve::SolverKind;
use super::trace::Trace;
use crate::bases::FitModel;
use crate::{Error, Result};
use argmin::core::observers::ObserverMode;
use argmin::core::{CostFunction, Executor, Gradient, TerminationReason, TerminationStatus};
use argmin::solver::brent::BrentOpt;
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::neldermead::NelderMead;
use argmin::solver::quasinewton::LBFGS;

/// What the search found.
pub(crate) struct Found {
    /// The best coordinates.
    pub u: Vec<f64>,
    /// The other local solutions (the solver from the grid's other local
    /// minima), best first: for a metric whose search objective is only
    /// linearised (`log`) the polish decides between them.
    pub others: Vec<Vec<f64>>,
    /// How many of `others` (the first ones) may hold the minimum: located
    /// to their basins only, their errors are within [`BASIN_MARGIN`] of the
    /// best's (0 where the minima are located exactly, see [`search`]).
    pub contenders: usize,
    /// Grid points and solver iterations.
    pub iterations: u64,
    /// Whether the solver met its tolerance.
    pub converged: bool,
}

/// Settings of one search.
#[derive(Clone)]
pub(crate) struct SearchSettings {
    pub solver: SolverKind,
    pub scan_points: usize,
    pub max_iters: u64,
    /// How closely the line searches locate a minimum.
    pub precision: Precision,
    /// Whether a polish follows (one that may take steps): a search on a
    /// whole table then leaves the last digits of a minimum in two or more
    /// coordinates to it (see [`search`]).
    pub polished: bool,
}

/// How closely the search locates its minima: to the working precision of
/// the search objective (the minimum itself), or to its basin only, where
/// polishes on a subsample follow and decide between the basins (the
/// re-linearised rounds of `log`: there the tight tolerances took a third
/// more search iterations — glTF on the MERL table, 460 against 300 — for
/// the same polished minima).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Precision {
    Exact,
    Basin,
}

impl Precision {
    /// Brent's relative and absolute tolerances on a line's parameter.
    fn line_tolerance(self) -> (f64, f64) {
        match self {
            Precision::Exact => (1e-6, 1e-9),
            Precision::Basin => (1e-3, 1e-6),
        }
    }

    /// The share of the error below which a cycle of line searches is the
    /// last.
    fn cycle_gain(self) -> f64 {
        match self {
            Precision::Exact => 1e-12,
            Precision::Basin => 1e-7,
        }
    }
}

/// The SSE of the search problem at coordinates `u`, with a penalty outside
/// the ranges (so unconstrained solvers stay inside).
fn cost<M: FitModel>(obj: &Objective<'_, M>, space: &ShapeSpace, u: &[f64]) -> f64 {
    let pen = space.outside(u);
    obj.search_linear(&space.shapes(u)).sse * (1.0 + pen) + pen
}

/// Grid points per axis for a `d`-dimensional search.
fn points_per_axis(d: usize, scan_points: usize) -> usize {
    match d {
        1 => scan_points.max(3),
        2 => 11,
        _ => 7,
    }
}

/// The grid's coordinates: every combination of the axes' points — `n`
/// even points over each range plus the parameter's [`marks`] inside it —
/// for two lobes of one model only those whose first lobe comes first in the
/// first shape coordinate (the lobes are interchangeable). The steps are
/// the even spacing.
///
/// [`marks`]: crate::bases::ParamSpec::marks
fn grid(space: &ShapeSpace, scan_points: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let d = space.axes.len();
    let n = points_per_axis(d, scan_points);
    let steps: Vec<f64> = space
        .axes
        .iter()
        .map(|a| (a.range.1 - a.range.0) / (n - 1) as f64)
        .collect();
    let coords: Vec<Vec<f64>> = space
        .axes
        .iter()
        .zip(&steps)
        .map(|(a, s)| {
            let mut c: Vec<f64> = (0..n).map(|i| a.range.0 + s * i as f64).collect();
            for &m in a.spec.marks {
                let u = a.spec.to_coord(m);
                if u > a.range.0 && u < a.range.1 && !c.contains(&u) {
                    c.push(u);
                }
            }
            c.sort_by(f64::total_cmp);
            c
        })
        .collect();
    let total: usize = coords.iter().map(Vec::len).product();
    let mut out = Vec::with_capacity(total);
    for idx in 0..total {
        let mut rest = idx;
        let u: Vec<f64> = coords
            .iter()
            .map(|c| {
                let i = rest % c.len();
                rest /= c.len();
                c[i]
            })
            .collect();
        out.push(u);
    }
    let ordered = |u: &Vec<f64>| {
        let first: Vec<usize> = (0..d).filter(|&i| space.axes[i].j == 0).collect();
        first
            .windows(2)
            .all(|w| space.axes[w[0]].lobe > space.axes[w[1]].lobe || u[w[0]] <= u[w[1]])
    };
    out.retain(ordered);
    (out, steps)
}

/// Runs the scan and the solver.
pub(crate) fn search<M: FitModel>(
    obj: &Objective<'_, M>,
    space: &ShapeSpace,
    settings: &SearchSettings,
    trace: &Trace,
) -> Result<Found> {
    let (points, steps) = grid(space, settings.scan_points);
    let costs: Vec<f64> = points
        .iter()
        .map(|u| {
            let e = cost(obj, space, u);
            trace.push(e);
            e
        })
        .collect();
    let mut iterations = points.len() as u64;
    // a subsampled scan may misplace the minimum by a cell: a wider bracket
    let reach = if obj.scan.is_some() { 2.0 } else { 1.0 };
    // The solver from each of the grid's best local minima: a narrow basin
    // (a sharp lobe) may sit a few cells from a broad one that the grid
    // rates better.
    let staged = is_staged(obj, space, settings);
    let first = SearchSettings {
        precision: if staged {
            Precision::Basin
        } else {
            settings.precision
        },
        ..settings.clone()
    };
    let mut found: Vec<Local> = Vec::new();
    for start in local_minima(&points, &costs, &steps, STARTS) {
        let u0 = points[start].clone();
        let (u, iters, converged) = match settings.solver {
            SolverKind::Brent | SolverKind::Linear => {
                coordinate_brent(obj, space, &u0, &steps, reach, &first, trace)?
            }
            SolverKind::NelderMead => {
                nelder_mead(obj, space, &u0, costs[start], &steps, settings, trace)?
            }
            SolverKind::Lbfgs => lbfgs(obj, space, &u0, settings, trace)?,
        };
        iterations += iters;
        // never worse than the start
        let (u, e) = match cost(obj, space, &u) {
            e if e <= costs[start] => (u, e),
            _ => (u0, costs[start]),
        };
        found.push((u, e, converged));
    }
    found.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (found, contenders) = if staged {
        contenders_first(found, &steps)
    } else {
        (found, 0)
    };
    let mut it = found.into_iter();
    let (u, _, converged) = it
        .next()
        .ok_or_else(|| Error::Fit("the shape grid is empty".into()))?;
    Ok(Found {
        u,
        others: it.map(|(u, _, _)| u).collect(),
        contenders,
        iterations,
        converged,
    })
}

/// One start's local minimum: its coordinates, its cost and whether the
/// solver met its tolerance.
type Local = (Vec<f64>, f64, bool);

/// Whether the search locates its starts' minima to their basins only and
/// names the contenders for the polish.
///
/// In two or more coordinates on a whole table that a polish follows,
/// Brent's line searches locate each start's minimum to its basin only,
/// and the starts close enough to the best that their minimum may be
/// lower (see [`BASIN_MARGIN`]) are named as contenders for the polish:
/// its Gauss–Newton steps cross a narrow valley in a few passes where the
/// coordinate cycles creep along it (glTF's roughness and metallic on a
/// 20k-row table: 3 starts of ~210 evaluations each after a 121-point
/// grid, 6 cycles of ~40 and still gaining). A search on a subsample
/// locates its minima exactly: the polish of the whole table, whose
/// passes cost the most, starts at the subsample's minimum (located to
/// the basin first and then exactly, the cycles crept twice: Löw's ABC
/// on the MERL table took 1351 search iterations against 966).
fn is_staged<M: FitModel>(
    obj: &Objective<'_, M>,
    space: &ShapeSpace,
    settings: &SearchSettings,
) -> bool {
    settings.precision == Precision::Exact
        && settings.polished
        && obj.scan.is_none()
        && space.axes.len() > 1
        && matches!(settings.solver, SolverKind::Brent | SolverKind::Linear)
}

/// The distinct basins (starts that ended in one are taken once) within
/// [`BASIN_MARGIN`] of the best, best first, then the other minima, and the
/// number of those basins after the best (`found` sorted by cost).
fn contenders_first(found: Vec<Local>, steps: &[f64]) -> (Vec<Local>, usize) {
    let best = found.first().map_or(f64::INFINITY, |f| f.1);
    let mut close: Vec<Local> = Vec::new();
    let mut rest = Vec::new();
    for f in found {
        let seen = close
            .iter()
            .any(|c| within_cells(&c.0, &f.0, steps, SAME_BASIN));
        if f.1 <= best * (1.0 + BASIN_MARGIN) && !seen {
            close.push(f);
        } else {
            rest.push(f);
        }
    }
    let contenders = close.len().saturating_sub(1);
    (close.into_iter().chain(rest).collect(), contenders)
}

/// Starts of the local solver: at most this many of the grid's local minima.
const STARTS: usize = 3;

/// A start whose minimum, located to its basin, is within this share of the
/// best start's may be the lower one: it is polished too. Located to its
/// basin, an error is above the basin's minimum by about the last cycle's
/// gain (10⁻⁷ of it), more where the cycles crawl along a valley up to their
/// limit (glTF on 20k-row tables: 5·10⁻⁸ and 10⁻¹²), so this is a wide
/// berth.
const BASIN_MARGIN: f64 = 1e-3;

/// Basin minima closer than this share of a grid cell along every axis are
/// one basin's (the basin tolerance places them within 10⁻³ of a line's
/// parameter).
const SAME_BASIN: f64 = 0.01;

/// Whether `a` and `b` are at most `cells` grid steps apart along every
/// axis.
fn within_cells(a: &[f64], b: &[f64], steps: &[f64], cells: f64) -> bool {
    a.iter()
        .zip(b)
        .zip(steps)
        .all(|((x, y), s)| (x - y).abs() <= cells * s)
}

/// The indices of the `k` lowest grid points that are local minima: no
/// point within one grid cell along every axis is lower.
fn local_minima(points: &[Vec<f64>], costs: &[f64], steps: &[f64], k: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
    let near = |a: usize, b: usize| within_cells(&points[a], &points[b], steps, 1.01);
    let mut out = Vec::new();
    for &i in &order {
        if out.len() == k {
            break;
        }
        let is_min = order
            .iter()
            .take_while(|&&j| costs[j] < costs[i])
            .all(|&j| !near(i, j));
        if is_min {
            out.push(i);
        }
    }
    out
}

fn met(status: &TerminationStatus) -> bool {
    !matches!(
        status,
        TerminationStatus::Terminated(TerminationReason::MaxItersReached)
            | TerminationStatus::NotTerminated
    )
}

/// Brent's method on each coordinate in turn (one pass for a 1-D search),
/// each cycle of several coordinates followed by a line search along the
/// cycle's displacement (Powell's idea: in a valley that lies across the
/// axes the coordinates move a little each cycle, the displacement runs
/// along it); cycled until a cycle gains less than 10⁻¹² of the error (at
/// most [`CYCLES`]). Each coordinate's line search starts `reach` grid steps
/// either side of the current point.
fn coordinate_brent<M: FitModel>(
    obj: &Objective<'_, M>,
    space: &ShapeSpace,
    u0: &[f64],
    steps: &[f64],
    reach: f64,
    settings: &SearchSettings,
    trace: &Trace,
) -> Result<(Vec<f64>, u64, bool)> {
    let d = u0.len();
    let mut p = LinePoint {
        e: cost(obj, space, u0),
        u: u0.to_vec(),
        iters: 0,
        converged: true,
    };
    let cycles = if d == 1 { 1 } else { CYCLES };
    for _ in 0..cycles {
        let (before, start) = (p.e, p.u.clone());
        for i in 0..d {
            let mut dir = vec![0.0; d];
            dir[i] = 1.0;
            p.along(obj, space, &dir, reach * steps[i], settings, trace)?;
        }
        if d > 1 {
            let dir: Vec<f64> = p.u.iter().zip(&start).map(|(a, b)| a - b).collect();
            if dir.iter().any(|&x| x != 0.0) {
                p.along(obj, space, &dir, 1.0, settings, trace)?;
            }
        }
        if before - p.e <= settings.precision.cycle_gain() * before {
            break;
        }
    }
    Ok((p.u, p.iters, p.converged))
}

/// Cycles of [`coordinate_brent`] at most.
const CYCLES: usize = 6;

/// Times a line search's step grows at most (see [`LinePoint::along`]).
const MAX_EXPANSIONS: usize = 24;

/// The current point of the line searches and their account.
struct LinePoint {
    u: Vec<f64>,
    e: f64,
    iters: u64,
    converged: bool,
}

impl LinePoint {
    /// A line search on u + s·dir within the ranges: the minimum bracketed
    /// from s = 0 with steps ±`step`, the step grown by the golden ratio
    /// while the cost falls (at most [`MAX_EXPANSIONS`] times, so that one
    /// search follows the line as far as its minimum lies), then Brent's
    /// method in the bracket. Moves to the best point when it is better.
    fn along<M: FitModel>(
        &mut self,
        obj: &Objective<'_, M>,
        space: &ShapeSpace,
        dir: &[f64],
        step: f64,
        settings: &SearchSettings,
        trace: &Trace,
    ) -> Result<()> {
        let (s_min, s_max) = line_span(space, &self.u, dir);
        if s_max <= s_min {
            return Ok(());
        }
        let origin = self.u.clone();
        let at = |s: f64| -> Vec<f64> { origin.iter().zip(dir).map(|(u, d)| u + s * d).collect() };
        let mut eval = |s: f64| {
            let e = cost(obj, space, &at(s));
            trace.push(e);
            self.iters += 1;
            e
        };
        let inside = |s: f64| s.clamp(s_min, s_max);
        // (a, b, c): b the lowest so far, the cost falling from a to b
        let (mut a, mut b) = (0.0, inside(step));
        let (f0, mut fb) = (self.e, eval(b));
        let bracket = if fb >= f0 {
            let c = inside(-step);
            let fc = eval(c);
            if fc >= f0 {
                (c, b)
            } else {
                b = c;
                fb = fc;
                expand(&mut eval, &mut a, &mut b, &mut fb, inside)
            }
        } else {
            expand(&mut eval, &mut a, &mut b, &mut fb, inside)
        };
        let (lo, hi) = (bracket.0.min(bracket.1), bracket.0.max(bracket.1));
        let (mut s_best, mut e_best) = if fb < f0 { (b, fb) } else { (0.0, f0) };
        // the tolerances are in the coordinates: s is in units of dir, whose
        // largest component is a unit of s in the coordinates
        let length = dir.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        let (rel, abs) = settings.precision.line_tolerance();
        let abs = abs / length.max(f64::MIN_POSITIVE);
        let tolerance = |s: f64| rel * s.abs() + abs;
        // The best point so far on a range's end (a parameter on its
        // bound): Brent's method in a bracket ending there only creeps up to
        // the end, a few per cent a step (30 evaluations from a cell away);
        // a point one tolerance inside settles it.
        let on_end = (s_best == s_min && lo == s_min) || (s_best == s_max && hi == s_max);
        let settled = on_end && {
            let inward = if s_best == s_max {
                s_best - tolerance(s_best)
            } else {
                s_best + tolerance(s_best)
            };
            eval(inside(inward)) >= e_best
        };
        if hi > lo && !settled {
            let line = Line {
                at: &at,
                bracket: (lo, hi),
                tolerance: (rel, abs),
            };
            let (s, e, n, met) = line_min(obj, space, &line, settings, trace)?;
            self.iters += n;
            self.converged &= met;
            if e < e_best {
                (s_best, e_best) = (s, e);
            }
        }
        if e_best < self.e {
            (self.u, self.e) = (at(s_best), e_best);
        }
        Ok(())
    }
}

/// Grows the step from a to b (cost `fb` at b, lower than at a) by the
/// golden ratio while the cost falls, within the ranges (`inside` clamps);
/// returns a bracket of the minimum.
fn expand(
    eval: &mut impl FnMut(f64) -> f64,
    a: &mut f64,
    b: &mut f64,
    fb: &mut f64,
    inside: impl Fn(f64) -> f64,
) -> (f64, f64) {
    const GOLDEN: f64 = 1.618_033_988_749_895;
    for _ in 0..MAX_EXPANSIONS {
        let c = inside(*b + GOLDEN * (*b - *a));
        if c == *b {
            // the range's end: the minimum is between a and it
            return (*a, *b);
        }
        let fc = eval(c);
        if fc >= *fb {
            return (*a, c);
        }
        (*a, *b, *fb) = (*b, c, fc);
    }
    (*a, *b)
}

/// The s for which u + s·dir lies in every axis's range.
fn line_span(space: &ShapeSpace, u: &[f64], dir: &[f64]) -> (f64, f64) {
    let mut span = (f64::NEG_INFINITY, f64::INFINITY);
    for ((a, &x), &d) in space.axes.iter().zip(u).zip(dir) {
        if d != 0.0 {
            let (p, q) = ((a.range.0 - x) / d, (a.range.1 - x) / d);
            span = (span.0.max(p.min(q)), span.1.min(p.max(q)));
        }
    }
    span
}

/// A line of the search: the coordinates `at(s)`, the bracket of s to
/// search and Brent's relative and absolute tolerances on s (the
/// precision's, in the coordinates: a short direction, such as a converging
/// cycle's displacement, needs fewer digits of s).
struct Line<'f> {
    at: &'f dyn Fn(f64) -> Vec<f64>,
    bracket: (f64, f64),
    tolerance: (f64, f64),
}

/// Brent's method on s ↦ the cost at `line.at(s)` within its bracket, to
/// its tolerances: the best s, its error, the iterations and whether it met
/// its tolerance.
fn line_min<M: FitModel>(
    obj: &Objective<'_, M>,
    space: &ShapeSpace,
    line: &Line<'_>,
    settings: &SearchSettings,
    trace: &Trace,
) -> Result<(f64, f64, u64, bool)> {
    struct OnLine<'b, 'a, M: FitModel> {
        obj: &'b Objective<'a, M>,
        space: &'b ShapeSpace,
        at: &'b dyn Fn(f64) -> Vec<f64>,
    }
    impl<M: FitModel> CostFunction for OnLine<'_, '_, M> {
        type Param = f64;
        type Output = f64;
        fn cost(&self, s: &f64) -> std::result::Result<f64, argmin::core::Error> {
            Ok(cost(self.obj, self.space, &(self.at)(*s)))
        }
    }
    let at = line.at;
    let res = Executor::new(OnLine { obj, space, at }, {
        let ((lo, hi), (rel, abs)) = (line.bracket, line.tolerance);
        BrentOpt::new(lo, hi).set_tolerance(rel, abs)
    })
    .configure(|s| s.max_iters(settings.max_iters))
    .add_observer(trace.clone(), ObserverMode::Always)
    .run()
    .map_err(|e| Error::Fit(e.to_string()))?;
    let st = res.state;
    let met = met(&st.termination_status);
    Ok(match st.best_param {
        Some(s) => (s, st.best_cost, st.iter, met),
        None => (0.0, f64::INFINITY, st.iter, met),
    })
}

/// The spread of a Nelder–Mead simplex's errors (their standard deviation)
/// at which it stops, as a share of the error at its start. An absolute
/// 10⁻¹², as argmin takes it, is below the rounding of a large table's
/// error: on the 1M-row Cook–Torrance table of `error_vs_time` (SSE 8087)
/// the search ran to its 200-iteration limit and the fit was reported as
/// not converged.
const SIMPLEX_SPREAD: f64 = 1e-12;

/// Nelder–Mead from a simplex of the grid's point `u0` (whose error is
/// `e0`) and half a grid step along each axis, until the simplex's errors
/// spread less than [`SIMPLEX_SPREAD`] of `e0`.
fn nelder_mead<M: FitModel>(
    obj: &Objective<'_, M>,
    space: &ShapeSpace,
    u0: &[f64],
    e0: f64,
    steps: &[f64],
    settings: &SearchSettings,
    trace: &Trace,
) -> Result<(Vec<f64>, u64, bool)> {
    struct Simplex<'b, 'a, M: FitModel> {
        obj: &'b Objective<'a, M>,
        space: &'b ShapeSpace,
    }
    impl<M: FitModel> CostFunction for Simplex<'_, '_, M> {
        type Param = Vec<f64>;
        type Output = f64;
        fn cost(&self, u: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
            Ok(cost(self.obj, self.space, u))
        }
    }
    let mut simplex = vec![u0.to_vec()];
    for i in 0..u0.len() {
        let mut v = u0.to_vec();
        let a = space.axes[i].range;
        // step inwards from a range end
        v[i] = if u0[i] + steps[i] / 2.0 <= a.1 {
            u0[i] + steps[i] / 2.0
        } else {
            u0[i] - steps[i] / 2.0
        };
        simplex.push(v);
    }
    let solver = NelderMead::new(simplex)
        // (a start of error 0 stops once every vertex has error 0)
        .with_sd_tolerance(SIMPLEX_SPREAD * e0.max(f64::MIN_POSITIVE))
        .map_err(|e| Error::Fit(e.to_string()))?;
    let res = Executor::new(Simplex { obj, space }, solver)
        .configure(|s| s.max_iters(settings.max_iters))
        .add_observer(trace.clone(), ObserverMode::Always)
        .run()
        .map_err(|e| Error::Fit(e.to_string()))?;
    let st = res.state;
    let u = st.best_param.clone().unwrap_or_else(|| u0.to_vec());
    Ok((u, st.iter, met(&st.termination_status)))
}

/// L-BFGS (argmin, More–Thuente line search) with a central-difference
/// gradient in the search coordinates.
fn lbfgs<M: FitModel>(
    obj: &Objective<'_, M>,
    space: &ShapeSpace,
    u0: &[f64],
    settings: &SearchSettings,
    trace: &Trace,
) -> Result<(Vec<f64>, u64, bool)> {
    struct Smooth<'b, 'a, M: FitModel> {
        obj: &'b Objective<'a, M>,
        space: &'b ShapeSpace,
    }
    impl<M: FitModel> CostFunction for Smooth<'_, '_, M> {
        type Param = Vec<f64>;
        type Output = f64;
        fn cost(&self, u: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
            Ok(cost(self.obj, self.space, u))
        }
    }
    impl<M: FitModel> Gradient for Smooth<'_, '_, M> {
        type Param = Vec<f64>;
        type Gradient = Vec<f64>;
        fn gradient(&self, u: &Vec<f64>) -> std::result::Result<Vec<f64>, argmin::core::Error> {
            let h = 1e-6;
            Ok((0..u.len())
                .map(|i| {
                    let (mut a, mut b) = (u.clone(), u.clone());
                    a[i] += h;
                    b[i] -= h;
                    (cost(self.obj, self.space, &a) - cost(self.obj, self.space, &b)) / (2.0 * h)
                })
                .collect())
        }
    }
    let ls = MoreThuenteLineSearch::new();
    let solver = LBFGS::new(ls, 5)
        .with_tolerance_grad(1e-12)
        .and_then(|s| s.with_tolerance_cost(1e-14))
        .map_err(|e| Error::Fit(e.to_string()))?;
    let res = Executor::new(Smooth { obj, space }, solver)
        .configure(|s| s.param(u0.to_vec()).max_iters(settings.max_iters))
        .add_observer(trace.clone(), ObserverMode::Always)
        .run();
    match res {
        Ok(r) => {
            let st = r.state;
            let u = st.best_param.clone().unwrap_or_else(|| u0.to_vec());
            Ok((u, st.iter, met(&st.termination_status)))
        }
        // a line search that cannot make progress from the grid's best
        // point: keep it, unconverged
        Err(_) => Ok((u0.to_vec(), 0, false)),
    }
}
