//! The fitting driver: typed settings, then for one model type — generic,
//! monomorphised — the steps: problem set-up (`fit::problem`), the shape
//! search on the variable-projection objective (`fit::search`,
//! `fit::objective`), the polish (`fit::polish`) and the report
//! (`fit::assemble`); those modules are private to the fitter.

use super::assemble::{assemble, Fitted};
use super::metric::Metric;
use super::objective::{Axis, Objective, Refine, ShapeSpace};
use super::polish::{polish, polish_from, Free, Polished, Run};
use super::problem::{Problem, Solution, MAX_LOBES};
use super::report::{FitErrors, FitReport};
use super::search::{search, Precision, SearchSettings};
use super::trace::Trace;
use crate::bases::{first_coefficient, mix_spec, shape_specs, FitModel, Fixed};
use crate::models::{Material, ModelKind, ModelVisitor};
use crate::spectrum::Channels;
use crate::{Error, Result, SampleSet};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The outer solver over the shape parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// Brent's method on each shape coordinate (log f, log m, …) in turn;
    /// one pass for a one-parameter shape space.
    #[default]
    Brent,
    /// Nelder–Mead over the shape coordinates.
    NelderMead,
    /// L-BFGS (quasi-Newton, More–Thuente line search) with a
    /// central-difference gradient.
    Lbfgs,
    /// No shape search: the model has no free shape parameter and the
    /// linear solve is the fit (reported, not chosen).
    Linear,
}

impl SolverKind {
    /// Every solver that can be chosen.
    pub const ALL: [SolverKind; 3] = [SolverKind::Brent, SolverKind::NelderMead, SolverKind::Lbfgs];

    /// The solver's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Brent => "brent",
            SolverKind::NelderMead => "nelder-mead",
            SolverKind::Lbfgs => "lbfgs",
            SolverKind::Linear => "linear",
        }
    }

    /// The solver called `s`.
    pub fn parse(s: &str) -> Result<Self> {
        SolverKind::ALL
            .into_iter()
            .find(|k| k.name() == s.trim())
            .ok_or_else(|| {
                Error::param(
                    "solver",
                    format!("`{s}` is not one of brent|nelder-mead|lbfgs"),
                )
            })
    }
}

/// The name as reports write it (`linear` included).
impl std::str::FromStr for SolverKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        if s.trim() == SolverKind::Linear.name() {
            return Ok(SolverKind::Linear);
        }
        SolverKind::parse(s)
    }
}

impl std::fmt::Display for SolverKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How to fit: typed settings (the command line converts its text into
/// these once, checking every name and value against the models' tables).
#[derive(Debug, Clone, PartialEq)]
pub struct FitConfig {
    /// The error metric minimised.
    pub metric: Metric,
    /// The outer solver.
    pub solver: SolverKind,
    /// Fixed parameters and options (`f=50`, `lobe=halfway`, `f0=0.04`, …):
    /// not optimised. Options left open are chosen (Phong's lobe) or take
    /// their defaults.
    pub fixed: Fixed,
    /// Number of specular lobes (1 or 2): k lobes give k linear
    /// coefficients per channel and k sets of shape parameters.
    pub lobes: usize,
    /// Points of the coarse scan of a one-parameter shape space (a
    /// two-parameter space uses 11 per axis, more use 7).
    pub scan_points: usize,
    /// Iteration limit of the outer solver.
    pub max_iters: u64,
    /// Iteration limit of the polish.
    pub polish_iters: usize,
    /// Search ranges replacing the tables' defaults, by parameter name
    /// (`("f", (1.0, 1e4))`).
    pub search: Vec<(&'static str, (f64, f64))>,
}

impl Default for FitConfig {
    fn default() -> Self {
        FitConfig {
            metric: Metric::L2,
            solver: SolverKind::Brent,
            fixed: Fixed::none(),
            lobes: 1,
            scan_points: 25,
            max_iters: 200,
            polish_iters: 100,
            search: Vec::new(),
        }
    }
}

impl FitConfig {
    /// A configuration with the fixed values `text` (`k=v,…`), checked
    /// against `kind`'s parameter table.
    pub fn with_fixed(kind: ModelKind, text: &str) -> Result<Self> {
        Ok(FitConfig {
            fixed: Fixed::parse(text, &[kind.params()])?,
            ..FitConfig::default()
        })
    }
}

/// Tables larger than this search the shape on a subsample.
const SCAN_SUBSAMPLE_ABOVE: usize = 200_000;
/// Rows (before the sharp-lobe samples are added) of the search subsample.
const SCAN_SUBSAMPLE_ROWS: usize = 50_000;
/// Tables larger than this are polished on a subsample of about
/// [`REFINE_SUBSAMPLE_ROWS`] rows before the whole table.
const REFINE_SUBSAMPLE_ABOVE: usize = 800_000;
/// Rows (before the sharp-lobe samples are added) of the polish's
/// intermediate subsample.
const REFINE_SUBSAMPLE_ROWS: usize = 250_000;

/// Fits `model` to `samples`.
///
/// Options that `config.fixed` leaves open are chosen by the fit where the
/// model offers candidates (Phong's lobe: both lobes are scanned and the
/// better fitted, with a note), and take their defaults otherwise.
///
/// # Errors
/// An empty table, a fixed parameter the model does not have or does not
/// use, or a parameter combination the fitter does not support (a
/// per-channel η).
pub fn fit(samples: &SampleSet, model: ModelKind, config: &FitConfig) -> Result<FitReport> {
    struct Run<'a>(&'a SampleSet, &'a FitConfig);
    impl ModelVisitor for Run<'_> {
        type Output = Result<FitReport>;
        fn visit<M: FitModel + Into<Material>>(self) -> Result<FitReport> {
            fit_model::<M>(self.0, self.1)
        }
    }
    model.visit(Run(samples, config))
}

/// Checks `config` for `model` without fitting: every fixed name is the
/// model's, the options and constants make a model the fitter supports, the
/// lobe count and search ranges are valid. The command line calls it before
/// reading a file, so that a bad value given there is a usage error.
pub fn validate(model: ModelKind, config: &FitConfig) -> Result<()> {
    struct Check<'a>(&'a FitConfig);
    impl ModelVisitor for Check<'_> {
        type Output = Result<()>;
        fn visit<M: FitModel + Into<Material>>(self) -> Result<()> {
            let c = self.0;
            c.fixed.check_known(M::NAME, M::PARAMS)?;
            check_lobes(c.lobes)?;
            M::candidates(&c.fixed)?;
            shape_space::<M>(c, c.lobes.min(MAX_LOBES)).map(|_| ())
        }
    }
    model.visit(Check(config))
}

fn check_lobes(lobes: usize) -> Result<()> {
    if (1..=MAX_LOBES).contains(&lobes) {
        Ok(())
    } else {
        Err(Error::param(
            "lobes",
            format!("{lobes} is not in 1..={MAX_LOBES}"),
        ))
    }
}

/// [`fit`] for the model type `M`.
pub fn fit_model<M: FitModel + Into<Material>>(
    samples: &SampleSet,
    config: &FitConfig,
) -> Result<FitReport> {
    fit_steps::<M>(samples, config).map(|(r, _)| r)
}

/// The fit's report and the problem's own prediction at its solution, per
/// channel in the table's order (for the tests that hold the model and the
/// fitter to one formula).
pub(crate) fn fit_steps<M: FitModel + Into<Material>>(
    samples: &SampleSet,
    config: &FitConfig,
) -> Result<(FitReport, Vec<Vec<f64>>)> {
    let start = Instant::now();
    if samples.is_empty() {
        return Err(Error::Data("the sample table is empty".into()));
    }
    config.fixed.check_known(M::NAME, M::PARAMS)?;
    check_lobes(config.lobes)?;
    check_fittable(samples)?;
    let candidates = M::candidates(&config.fixed)?;
    if candidates.len() <= 1 {
        let opts = candidates
            .into_iter()
            .next()
            .ok_or_else(|| Error::Fit(format!("{} offers no option set to fit", M::NAME)))?;
        let (report, prediction, spent) =
            fit_options::<M>(samples, config, opts, start, Vec::new())?;
        return Ok((with_albedo(report, samples, start, spent), prediction));
    }
    // Options the configuration leaves open (Phong's lobe): every
    // candidate is fitted and the best kept — a choice by a coarse scan
    // alone missed the global optimum on measured tables. On a large table
    // the candidates are first fitted to a stride subsample, and only those
    // within CHOICE_MARGIN of the best there are fitted to the whole table.
    let (candidates, screened) = screen_candidates::<M>(samples, config, candidates)?;
    let mut fits = Vec::new();
    // only the last fit's tables are left to free during the albedo: an
    // earlier candidate's are freed before the next is built, so that no
    // two tables are held at once
    let mut spent = None;
    for o in candidates {
        drop(spent.take());
        let text = M::options_text(&o);
        let (report, prediction, left) = fit_options::<M>(samples, config, o, start, Vec::new())?;
        fits.push((text, (report, prediction)));
        spent = Some(left);
    }
    fits.sort_by(|a, b| {
        (a.1)
            .0
            .error
            .metric_rmse
            .total_cmp(&(b.1).0.error.metric_rmse)
    });
    let mut others: Vec<String> = fits[1..]
        .iter()
        .map(|(t, (r, _))| format!("{:.6e} for {t}", r.error.metric_rmse))
        .collect();
    others.extend(screened.notes);
    let evaluations: u64 =
        fits.iter().map(|(_, (r, _))| r.evaluations).sum::<u64>() + screened.evaluations;
    let iterations: u64 =
        fits.iter().map(|(_, (r, _))| r.iterations).sum::<u64>() + screened.iterations;
    let (text, (mut report, prediction)) = fits.swap_remove(0);
    report.notes.insert(
        0,
        format!(
            "{text} chosen: metric RMSE {:.6e} against {}",
            report.error.metric_rmse,
            others.join(", ")
        ),
    );
    report.evaluations = evaluations;
    report.iterations = iterations;
    Ok((with_albedo(report, samples, start, spent), prediction))
}

/// What a fit leaves to free: its objective, whose tables (the geometry,
/// values and weights of every row, sorted, and its subsamples) are
/// unmapped page by page — 2.4 ms for the 1M-row Phong table.
type Spent<'a> = Box<dyn Send + 'a>;

/// The report with the fitted material's directional albedo (computed once,
/// for the chosen fit) and the fit's time up to now; `spent` is freed while
/// the albedo is computed.
fn with_albedo(
    mut report: FitReport,
    samples: &SampleSet,
    start: Instant,
    spent: impl Send,
) -> FitReport {
    let ((), albedo) = crate::par::join(
        move || drop(spent),
        || {
            crate::albedo::AlbedoTable::new(
                &report.material,
                samples.channels(),
                &crate::albedo::REPORT_ANGLES_DEG,
            )
        },
    );
    report.albedo = Some(albedo);
    report.seconds = start.elapsed().as_secs_f64();
    report
}

/// Tables larger than this choose between option candidates on a stride
/// subsample first.
const CHOICE_SUBSAMPLE_ABOVE: usize = SCAN_SUBSAMPLE_ABOVE;
/// Rows of the candidate-choice subsample.
const CHOICE_SUBSAMPLE_ROWS: usize = 25_000;
/// Candidates whose metric RMSE on the choice subsample is within this
/// factor of the best are all fitted to the whole table.
const CHOICE_MARGIN: f64 = 1.01;

/// What the screening of candidates on a subsample left out.
#[derive(Default)]
struct Screened {
    /// One note per candidate left out, with its subsample error.
    notes: Vec<String>,
    evaluations: u64,
    iterations: u64,
}

/// The candidates worth fitting to the whole table: all of them on a small
/// table; on a large one, those whose fit to a 1-in-k stride subsample
/// ([`screen_score`]) comes within [`CHOICE_MARGIN`] of the best there.
/// A stride subsample may miss a very sharp lobe's few samples; then every
/// candidate fits it about equally badly and all stay in.
fn screen_candidates<M: FitModel + Into<Material>>(
    samples: &SampleSet,
    config: &FitConfig,
    candidates: Vec<M::Options>,
) -> Result<(Vec<M::Options>, Screened)> {
    if samples.len() <= CHOICE_SUBSAMPLE_ABOVE {
        return Ok((candidates, Screened::default()));
    }
    let stride = samples.len().div_ceil(CHOICE_SUBSAMPLE_ROWS);
    let sub = samples.every(stride);
    // one task per candidate: the subsample's passes are one or two
    // chunks, too few to keep both cores busy on one fit (each task frees
    // its fit's tables)
    let fitted = crate::par::map_each(candidates.len(), |k| {
        screen_score::<M>(&sub, config, candidates[k].clone())
    });
    let mut scored = Vec::with_capacity(candidates.len());
    let mut screened = Screened::default();
    for (fit, o) in fitted.into_iter().zip(candidates) {
        let r = fit?;
        screened.evaluations += r.evaluations;
        screened.iterations += r.iterations;
        scored.push((r.metric_rmse, o));
    }
    let best = scored.iter().map(|(e, _)| *e).fold(f64::INFINITY, f64::min);
    let mut kept = Vec::new();
    for (e, o) in scored {
        if e <= best * CHOICE_MARGIN || !best.is_finite() {
            kept.push(o);
        } else {
            screened.notes.push(format!(
                "{e:.6e} for {} on a 1-in-{stride} subsample",
                M::options_text(&o)
            ));
        }
    }
    Ok((kept, screened))
}

/// One candidate's score on the screen's subsample.
struct Score {
    metric_rmse: f64,
    evaluations: u64,
    iterations: u64,
}

/// The metric RMSE of candidate `opts` fitted to the screen's subsample
/// `sub`. Under a linear metric the search's objective is the metric's own
/// error with the coefficients solved exactly, so the search's minimum is
/// the score: located to its basin only ([`Precision::Basin`]: Brent's
/// tolerance 10⁻³ on each coordinate, where the error departs from its
/// minimum to second order), and with no polish after it (Phong's polish
/// and covariance pass took 0.8 ms of each candidate's 3.4–4.5 ms of
/// search and polish on 25k rows). Under `log` the search is linearised, so the candidate is fitted
/// in full and its polished error scores it.
fn screen_score<M: FitModel + Into<Material>>(
    sub: &SampleSet,
    config: &FitConfig,
    opts: M::Options,
) -> Result<Score> {
    if !config.metric.is_linear() {
        let (r, _, _) = fit_options::<M>(sub, config, opts, Instant::now(), Vec::new())?;
        return Ok(Score {
            metric_rmse: r.error.metric_rmse,
            evaluations: r.evaluations,
            iterations: r.iterations,
        });
    }
    let (obj, space) = set_up::<M>(sub, config, opts)?;
    let denom = obj.problem.weight_sum() * obj.problem.channels() as f64;
    let (u, iterations) = if space.axes.is_empty() {
        (Vec::new(), 0)
    } else {
        let settings = search_settings(config, Precision::Basin, false);
        let f = search(&obj, &space, &settings, &Trace::new(Instant::now(), denom))?;
        (f.u, f.iterations)
    };
    let sse = obj.search_linear(&space.shapes(&u)).sse;
    Ok(Score {
        metric_rmse: (sse.max(0.0) / denom.max(f64::MIN_POSITIVE)).sqrt(),
        evaluations: obj.evaluations.load(Ordering::Relaxed),
        iterations,
    })
}

/// The problem of `samples` for a model with `opts`, its shape space and
/// the objective on it (with its subsamples).
fn set_up<'a, M: FitModel>(
    samples: &'a SampleSet,
    config: &FitConfig,
    opts: M::Options,
) -> Result<(Objective<'a, M>, ShapeSpace)> {
    let problem = Problem::<M>::new(samples, config.metric, opts, config.lobes);
    let space = shape_space::<M>(config, problem.lobes)?;
    Ok((objective(problem, &space, config)?, space))
}

/// The search's settings from the configuration, to `precision`.
fn search_settings(config: &FitConfig, precision: Precision, polished: bool) -> SearchSettings {
    SearchSettings {
        solver: config.solver,
        scan_points: config.scan_points,
        max_iters: config.max_iters,
        precision,
        polished,
    }
}

/// One fit with the options fixed: set-up, search, polish, report.
fn fit_options<'a, M: FitModel + Into<Material>>(
    samples: &'a SampleSet,
    config: &FitConfig,
    opts: M::Options,
    start: Instant,
    notes: Vec<String>,
) -> Result<(FitReport, Vec<Vec<f64>>, Spent<'a>)> {
    let (obj, space) = set_up::<M>(samples, config, opts)?;
    let trace = Trace::new(
        start,
        obj.problem.weight_sum() * obj.problem.channels() as f64,
    );
    let settings = search_settings(config, Precision::Exact, config.polish_iters > 0);
    let free = Free {
        rho_d: obj.rho_d.iter().map(Option::is_none).collect(),
        rho_s: (0..obj.problem.lobes)
            .map(|l| obj.rho_s.iter().map(|v| l > 0 || v.is_none()).collect())
            .collect(),
        space: space.clone(),
        mix: obj.problem.mix && obj.mix_fixed.is_none(),
    };
    // With re-linearised rounds to come on a table polished on a subsample
    // first, the rounds compare their basins on that subsample and only the
    // last winner is polished on the whole table.
    let upto = if relinearises(config, &space) && obj.refine.is_some() {
        Upto::Refine
    } else {
        Upto::Table
    };
    let steps = Search {
        obj: &obj,
        space: &space,
        settings: &settings,
        free: &free,
        config,
        trace: &trace,
        upto,
    };
    let located = steps.locate()?;
    let (report, prediction) = steps.report(samples, located, start, notes)?;
    Ok((report, prediction, Box::new(obj)))
}

/// Whether the fit re-linearises its search at the polished model: for a
/// metric the search only linearises (`log`), with a shape to search.
fn relinearises(config: &FitConfig, space: &ShapeSpace) -> bool {
    !config.metric.is_linear() && !space.axes.is_empty()
}

/// What the search and the polish found.
struct Located {
    /// The polished solution.
    polished: Polished,
    /// The search's iterations, over every round.
    iterations: u64,
    /// Whether the first search ended on its tolerance.
    searched_converged: bool,
}

/// The sandwich covariance's noise model for the report, with a note on the
/// relative metric's bias under multiplicative noise.
fn uncertainty(
    noise: Option<super::polish::Noise>,
    metric: Metric,
    notes: &mut Vec<String>,
) -> Option<super::report::Uncertainty> {
    let (noise, sigma) = match noise? {
        super::polish::Noise::Additive(s) => ("additive", s),
        super::polish::Noise::Multiplicative(s) => ("multiplicative", s),
    };
    if metric == Metric::Relative && noise == "multiplicative" {
        notes.push(format!(
            "the relative metric's coefficients are biased by about −2σ² = {:.2e} (relative) under multiplicative noise σ = {sigma:.3e}; the standard errors do not include it",
            -2.0 * sigma * sigma
        ));
    }
    Some(super::report::Uncertainty {
        method: "sandwich-noise-model".into(),
        noise: noise.into(),
        sigma,
    })
}

/// The best of `starts` polished on the whole table, when it beats
/// `incumbent` (always, without one). On a table the search subsamples,
/// with several starts or an incumbent to beat, each start is polished on
/// the subsample first (a pass there costs a fortieth of a full one) and
/// only the best of them, if it beats the incumbent polished there too, is
/// polished on the whole table. On the largest tables that start is first
/// polished on the intermediate subsample (`Objective::refine`): the whole
/// table's polish then starts near its minimum and takes a few passes where
/// it took up to 27 from the search's point (Ward–Dür on a MERL table).
fn polish_best<'a, M: FitModel>(
    obj: &Objective<'a, M>,
    starts: Vec<Solution>,
    free: &Free,
    config: &FitConfig,
    incumbent: Option<&Polished>,
    upto: Upto,
) -> Option<Polished> {
    // a subsample's polish is a start for the next, without its covariance
    let on = |pr: &Problem<'a, M>, screen, x: Solution| {
        polish_on(obj, pr, screen, x, free, config, false)
    };
    let best_of = |pr: &Problem<'a, M>, screen, starts: Vec<Solution>| {
        starts
            .into_iter()
            .map(|x| on(pr, screen, x))
            .min_by(|a, b| a.x.sse.total_cmp(&b.x.sse))
    };
    // a start that ends in the incumbent's basin on the subsample matches
    // its error there to rounding; only a clear gain is worth the passes
    // over the whole table
    let beats = |p: &Polished, q: Option<&Polished>| {
        q.is_none_or(|q| p.x.sse < q.x.sse * (1.0 - CLEAR_GAIN))
    };
    let kept = match &obj.scan {
        Some(sub) if starts.len() > 1 || incumbent.is_some() => {
            let best = best_of(sub, None, starts)?;
            if let Some(inc) = incumbent {
                if !beats(&best, Some(&on(sub, None, inc.x.clone()))) {
                    return None;
                }
            }
            vec![best.x]
        }
        _ => starts,
    };
    if upto == Upto::Refine {
        if let Some(mid) = obj.refine() {
            return best_of(mid, obj.scan.as_ref(), kept).filter(|p| beats(p, incumbent));
        }
    }
    kept.into_iter()
        .map(|x| polish_table(obj, x, free, config))
        .min_by(|a, b| a.x.sse.total_cmp(&b.x.sse))
        .filter(|p| beats(p, incumbent))
}

/// A start whose first Gauss–Newton step on the whole table promises more
/// than this share of its error is first polished on the intermediate
/// subsample: it is far from the table's minimum, and the passes that get
/// near it are cheaper there. (From the search's point on the MERL table
/// Ward–Dür promises 10⁻³ and took up to 27 passes over every row;
/// Cook–Torrance on its own noisy 1M-row table promises 10⁻⁸ and takes one
/// step.) Under a linear metric the share is the one beyond what the
/// coefficients alone gain (`Probe::gain`): a start keeps the search
/// subsample's coefficients, and their error is no distance to cover.
const FAR_GAIN: f64 = 1e-5;

/// The polish of `x` on the whole table with its covariance; a start far
/// from the table's minimum (see [`FAR_GAIN`]) goes by the intermediate
/// subsample first, where the table has one.
fn polish_table<M: FitModel>(
    obj: &Objective<'_, M>,
    x: Solution,
    free: &Free,
    config: &FitConfig,
) -> Polished {
    let table = &obj.problem;
    if obj.refine.is_none() {
        return polish_on(obj, table, table_screen(obj), x, free, config, true);
    }
    let first = super::polish::Probe::new(table, config.metric, &x, free);
    count_passes(obj, table, 1);
    if first.gain() <= FAR_GAIN {
        let run = Run {
            max_iter: config.polish_iters,
            covariance: true,
            screen: table_screen(obj),
        };
        let p = polish_from(table, config.metric, x, free, &run, first.into_pass());
        // (the probe's pass, counted above, is the polish's first)
        count_polish(obj, table, run.screen, &p, 1);
        return p;
    }
    let x = match obj.refine() {
        Some(mid) => polish_on(obj, mid, obj.scan.as_ref(), x, free, config, false).x,
        None => x, // (not reached: the table has the subsample)
    };
    polish_on(obj, table, table_screen(obj), x, free, config, true)
}

/// The screen of a polish on the whole table (see [`Run::screen`]): the
/// largest of its subsamples drawn so far.
fn table_screen<'s, 'a, M: FitModel>(obj: &'s Objective<'a, M>) -> Option<&'s Problem<'a, M>> {
    obj.refine
        .as_ref()
        .and_then(|r| r.drawn.get())
        .or(obj.scan.as_ref())
}

/// Where [`polish_best`] stops: on the whole table, or on the intermediate
/// subsample (`Objective::refine`) where there is one.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Upto {
    Table,
    Refine,
}

/// The polish of `x` on `pr` (the table or one of its subsamples) with
/// `screen` (a smaller subsample, see [`Run::screen`]), its passes added to
/// the objective's by their share of the table; with `covariance`, its
/// standard errors too.
fn polish_on<'a, M: FitModel>(
    obj: &Objective<'a, M>,
    pr: &Problem<'a, M>,
    screen: Option<&Problem<'a, M>>,
    x: Solution,
    free: &Free,
    config: &FitConfig,
    covariance: bool,
) -> Polished {
    let run = Run {
        max_iter: config.polish_iters,
        covariance,
        screen,
    };
    let p = polish(pr, config.metric, x, free, &run);
    count_polish(obj, pr, screen, &p, 0);
    p
}

/// Adds the passes of the polish `p` on `pr` with `screen`, less `counted`
/// passes over `pr` already added, to the objective's (see
/// [`count_passes`]).
fn count_polish<'a, M: FitModel>(
    obj: &Objective<'a, M>,
    pr: &Problem<'a, M>,
    screen: Option<&Problem<'a, M>>,
    p: &Polished,
    counted: u64,
) {
    count_passes(obj, pr, p.passes - counted);
    if let Some(screen) = screen {
        count_passes(obj, screen, p.screen_passes);
    }
}

/// Adds `passes` over `pr` to the objective's passes over the whole table,
/// a subsample's by its share of the rows.
fn count_passes<M: FitModel>(obj: &Objective<'_, M>, pr: &Problem<'_, M>, passes: u64) {
    let share = (passes as usize * pr.len()).div_ceil(obj.problem.len().max(1));
    obj.evaluations.fetch_add(share as u64, Ordering::Relaxed);
}

/// The relative gain over an incumbent below which a polished start is
/// taken to have found the incumbent's own minimum (far below the 10⁻⁶ to
/// which the fits are held to the global optimum).
const CLEAR_GAIN: f64 = 1e-9;

/// Rounds of the search re-linearised at the polished model (`log`).
const RELINEARISE_ROUNDS: usize = 3;

/// What a fit's steps after the set-up need: the search and its rounds,
/// the polish and the report.
struct Search<'s, 'a, M: FitModel> {
    obj: &'s Objective<'a, M>,
    space: &'s ShapeSpace,
    settings: &'s SearchSettings,
    free: &'s Free,
    config: &'s FitConfig,
    trace: &'s Trace,
    /// Where each round's polish stops.
    upto: Upto,
}

impl<M: FitModel + Into<Material>> Search<'_, '_, M> {
    /// The shape search from the grid, the polish of its best starts, the
    /// re-linearised rounds where the metric needs them, and for a table
    /// polished on its subsample first the final polish on the whole table.
    fn locate(&self) -> Result<Located> {
        let (obj, space, config) = (self.obj, self.space, self.config);
        let (u, others, contenders, mut iterations, searched_converged) = if space.axes.is_empty() {
            (Vec::new(), Vec::new(), 0, 0, true)
        } else {
            let f = search(obj, space, self.settings, self.trace)?;
            (f.u, f.others, f.contenders, f.iterations, f.converged)
        };
        let starts = self.starts(u, others, contenders);
        let mut polished = polish_best(obj, starts, self.free, config, None, self.upto)
            .ok_or_else(|| Error::Fit("no start for the polish".into()))?;
        if relinearises(config, space) {
            let (p, iters) = self.relinearised(polished)?;
            polished = p;
            iterations += iters;
        }
        if self.upto == Upto::Refine {
            polished = polish_on(
                obj,
                &obj.problem,
                table_screen(obj),
                polished.x,
                self.free,
                config,
                true,
            );
            self.trace.push(polished.x.sse);
        }
        Ok(Located {
            polished,
            iterations,
            searched_converged,
        })
    }

    /// The polish's starts from the search's best point `u`, its other
    /// local minima and how many of them are `contenders`.
    fn starts(&self, u: Vec<f64>, others: Vec<Vec<f64>>, contenders: usize) -> Vec<Solution> {
        let (obj, space, metric) = (self.obj, self.space, self.config.metric);
        // A linear metric's search objective is exact: its best point is the
        // one to polish, with the contenders where the search located its
        // minima to their basins only. For `log` the search is linearised,
        // so each local solution is polished on the true residuals and the
        // best kept.
        let starts: Vec<Vec<f64>> = if metric.is_linear() {
            std::iter::once(u)
                .chain(others.into_iter().take(contenders))
                .collect()
        } else {
            std::iter::once(u).chain(others).collect()
        };
        // Under a linear metric the polish's first step gets the coefficients
        // exactly (the error is quadratic in them), so a start searched on
        // the subsample keeps the subsample's, and the table's pass of a
        // linear solve is saved (see `Promise::beyond_coefficients`).
        let from_search = metric.is_linear() && obj.scan.is_some() && !space.axes.is_empty();
        starts
            .iter()
            .map(|u| {
                let x = if from_search {
                    obj.search_linear(&space.shapes(u))
                } else {
                    obj.linear(&space.shapes(u))
                };
                self.trace.push(x.sse);
                x
            })
            .collect()
    }

    /// The report of the located fit — its errors, the fitted material and
    /// its parameters, standard errors and notes — and (in tests) the
    /// problem's own prediction at the solution.
    fn report(
        &self,
        samples: &SampleSet,
        found: Located,
        start: Instant,
        mut notes: Vec<String>,
    ) -> Result<(FitReport, Vec<Vec<f64>>)> {
        let (obj, config, free) = (self.obj, self.config, self.free);
        let polished = found.polished;
        // (the final polish's covariance pass has summed them)
        let error = polished
            .errors
            .unwrap_or_else(|| obj.problem.errors(config.metric, &polished.x));
        self.trace.finish(error.metric_rmse);
        let solver = if self.space.axes.is_empty() {
            SolverKind::Linear
        } else {
            config.solver
        };
        let fitted = Fitted {
            opts: &obj.problem.opts,
            channels: samples.channels(),
            x: &polished.x,
            std_err: &polished.std_err,
            free,
            mix_fixed: obj.mix_fixed.as_deref(),
            jtj: &polished.jtj,
            // (the final polish's covariance pass has counted it)
            support: polished
                .support
                .clone()
                .unwrap_or_else(|| obj.problem.lobe_support(&polished.x)),
        };
        let (material, params, std_errors, undetermined, more_notes) = assemble::<M>(&fitted)?;
        notes.extend(more_notes);
        let fitted_something = params_free(free) > undetermined.len();
        if !fitted_something {
            notes.push("nothing was fitted: the data determine none of the free parameters".into());
        }
        let uncertainty = uncertainty(polished.noise, config.metric, &mut notes);
        #[cfg(test)]
        let prediction = prediction(&obj.problem, &polished.x);
        #[cfg(not(test))]
        let prediction = Vec::new();
        let report = FitReport {
            model: material.kind(),
            params,
            channels: super::report::channels_json(samples.channels()),
            metric: config.metric,
            solver,
            error,
            converged: found.searched_converged && polished.converged && fitted_something,
            iterations: found.iterations,
            evaluations: obj.evaluations.load(Ordering::Relaxed),
            seconds: start.elapsed().as_secs_f64(),
            trace: self.trace.points(),
            std_errors,
            colours: super::report::colours(&material, samples.channels()),
            notes,
            undetermined,
            uncertainty,
            // filled in for the chosen fit by `with_albedo`
            albedo: None,
            samples: samples.len(),
            material,
        };
        Ok((report, prediction))
    }

    /// For a metric the search only linearises (`log`): the shape search
    /// again on the metric linearised at the polished model — the
    /// Gauss–Newton least-squares problem there — and each of its local
    /// solutions polished on the true residuals, the best kept; repeated
    /// while the polish gains (at most [`RELINEARISE_ROUNDS`] times). The
    /// first search linearises at the data, which misjudges the samples the
    /// model misses: a peak the model does not reach weighs (1 + y cos θi)⁻²
    /// there instead of (1 + R cos θi)⁻², and that search can end in another
    /// basin than the metric's. Returns the best polish and the search
    /// iterations spent.
    fn relinearised(&self, mut best: Polished) -> Result<(Polished, u64)> {
        let mut iterations = 0;
        for _ in 0..RELINEARISE_ROUNDS {
            // the search of a large table runs on its subsample: only that
            // is linearised (the same rows and weights as a subsample of the
            // whole table linearised)
            let base = self.obj.search_problem();
            let sobj = self
                .obj
                .on(linearised_at(base, self.config.metric, &best.x));
            // its minima are polished on a subsample next: their basins are
            // what the search must find
            let basin = SearchSettings {
                precision: Precision::Basin,
                ..self.settings.clone()
            };
            let found = search(&sobj, self.space, &basin, self.trace)?;
            iterations += found.iterations;
            let before = best.x.sse;
            let starts = std::iter::once(found.u)
                .chain(found.others)
                .map(|u| sobj.search_linear(&self.space.shapes(&u)))
                .collect();
            if let Some(p) = polish_best(
                self.obj,
                starts,
                self.free,
                self.config,
                Some(&best),
                self.upto,
            ) {
                self.trace.push(p.x.sse);
                best = p;
            }
            // (passes over a subsample are not passes over the table)
            if self.obj.scan.is_none() {
                self.obj
                    .evaluations
                    .fetch_add(sobj.evaluations.load(Ordering::Relaxed), Ordering::Relaxed);
            }
            if best.x.sse >= before * (1.0 - 1e-12) {
                break;
            }
        }
        Ok((best, iterations))
    }
}

/// The least-squares problem of `metric` linearised at the solution `x`:
/// per sample and channel, with R the model's value there, ρ the metric's
/// residual and g = ∂ρ/∂R, the weight w·g² and the target R − ρ/g (weight 0
/// where g is 0).
fn linearised_at<'a, M: FitModel>(
    pr: &Problem<'a, M>,
    metric: Metric,
    x: &super::problem::Solution,
) -> Problem<'a, M> {
    let (nc, n) = (pr.channels(), pr.len());
    let mut y = vec![vec![0.0; n]; nc];
    let mut w = vec![vec![0.0; n]; nc];
    let prepared = x.prepared::<M>(&pr.opts);
    let active = pr.active_end(&x.shape_refs());
    pr.predict_range(x, &prepared, active, 0..n, |k, c, r| {
        let ci = pr.cos_i.get(k).copied().unwrap_or(1.0);
        let yk = pr.y[c][k];
        let g = metric.residual_derivative(r, yk, ci, pr.floor);
        let res = metric.residual(r, yk, ci, pr.floor);
        if g != 0.0 && g.is_finite() && res.is_finite() {
            y[c][k] = r - res / g;
            w[c][k] = pr.wt[k] * g * g;
        } else {
            y[c][k] = yk;
        }
    });
    pr.with_targets(y, w)
}

/// The problem's prediction at `x` for every sample and channel, in the
/// table's order.
#[cfg(test)]
fn prediction<M: FitModel>(pr: &Problem<'_, M>, x: &super::problem::Solution) -> Vec<Vec<f64>> {
    let prepared = x.prepared::<M>(&pr.opts);
    let active = pr.active_end(&x.shape_refs());
    let mut out = vec![vec![0.0; pr.len()]; pr.channels()];
    let mut k_of = vec![0usize; pr.len()];
    pr.predict_range(x, &prepared, active, 0..pr.len(), |k, c, r| {
        out[c][k] = r;
    });
    // back to the table's order
    for (i, k) in pr.order().iter().enumerate() {
        k_of[*k] = i;
    }
    out.iter()
        .map(|col| k_of.iter().map(|&i| col[i]).collect())
        .collect()
}

/// Largest value the fitter takes: its sums hold squares of values, which
/// must stay far inside the f64 range.
pub const MAX_VALUE: f64 = 1e100;

/// Refuses a table the fitter cannot use: every weight 0, or a value above
/// [`MAX_VALUE`] (no reflection model reaches it; such a value is a broken
/// measurement).
fn check_fittable(samples: &SampleSet) -> Result<()> {
    if samples.weight().iter().all(|&w| w == 0.0) {
        return Err(Error::Data(
            "every sample has weight 0: there is nothing to fit".into(),
        ));
    }
    for (c, col) in samples.all_values().iter().enumerate() {
        // a test without a branch per value (it vectorises), then the
        // first offending value's place only where there is one
        let beyond = |vs: &[f64]| vs.iter().fold(false, |a, &v| a | (v > MAX_VALUE));
        if !col.chunks(4096).any(beyond) {
            continue;
        }
        if let Some(k) = col.iter().position(|&v| v > MAX_VALUE) {
            return Err(Error::Data(format!(
                "sample {k}, channel {}: value {:e} is beyond what a reflection model reaches (the fitter takes values ≤ {MAX_VALUE:e} 1/sr)",
                samples.channels().names()[c],
                col[k]
            )));
        }
    }
    Ok(())
}

/// The number of free parameters by report name (per-channel ones once).
fn params_free(free: &Free) -> usize {
    usize::from(free.rho_d.iter().any(|&f| f))
        + free.rho_s.iter().filter(|l| l.iter().any(|&f| f)).count()
        + free.space.axes.len()
        + usize::from(free.mix)
}

/// The searched coordinates: every shape parameter of every lobe that is
/// not fixed (a fixed value applies to the first lobe), over the table's
/// search range or the configuration's.
pub(crate) fn shape_space<M: FitModel>(config: &FitConfig, lobes: usize) -> Result<ShapeSpace> {
    let specs = shape_specs(M::PARAMS);
    let mut axes = Vec::new();
    let mut base = vec![vec![0.0; specs.len()]; lobes];
    for (l, b) in base.iter_mut().enumerate() {
        for (j, spec) in specs.iter().enumerate() {
            let range = config
                .search
                .iter()
                .find(|(n, _)| *n == spec.name)
                .map_or(spec.search, |(_, r)| *r);
            if !(spec.accepts(range.0) && spec.accepts(range.1) && range.0 <= range.1) {
                return Err(Error::param(
                    spec.name,
                    format!(
                        "search range [{}, {}] is outside {}",
                        range.0,
                        range.1,
                        spec.range_text()
                    ),
                ));
            }
            match config.fixed.number(spec.name) {
                Some(v) if l == 0 => b[j] = v,
                _ => {
                    b[j] = spec.from_coord(0.5 * (spec.to_coord(range.0) + spec.to_coord(range.1)));
                    axes.push(Axis {
                        lobe: l,
                        j,
                        spec,
                        range: (spec.to_coord(range.0), spec.to_coord(range.1)),
                    });
                }
            }
        }
    }
    Ok(ShapeSpace { axes, base })
}

/// The fixed coefficient `name` per channel (`None` entries when free).
fn fixed_channels(fixed: &Fixed, name: &str, ch: &Channels) -> Vec<Option<f64>> {
    match fixed.spectrum(name) {
        None => vec![None; ch.len()],
        Some(s) => (0..ch.len())
            .map(|c| Some(s.at(ch.wavelength(c))))
            .collect(),
    }
}

/// The objective on `problem`, with a search subsample for large tables
/// that keeps every sample a lobe at the middle of the search range reaches.
fn objective<'a, M: FitModel>(
    problem: Problem<'a, M>,
    space: &ShapeSpace,
    config: &FitConfig,
) -> Result<Objective<'a, M>> {
    let samples = problem.samples;
    let ch = samples.channels();
    let searched = !space.axes.is_empty();
    let sharp = || {
        let mid = space.shapes(
            &space
                .axes
                .iter()
                .map(|a| 0.5 * (a.range.0 + a.range.1))
                .collect::<Vec<_>>(),
        );
        mid.iter()
            .map(|s| M::sharpness(&problem.opts, s))
            .fold(0.0, f64::max)
    };
    let scan = (samples.len() > SCAN_SUBSAMPLE_ABOVE && searched)
        .then(|| problem.subsample(sharp(), samples.len().div_ceil(SCAN_SUBSAMPLE_ROWS)));
    let refine = (samples.len() > REFINE_SUBSAMPLE_ABOVE && searched).then(|| Refine {
        sharp: sharp(),
        stride: samples.len().div_ceil(REFINE_SUBSAMPLE_ROWS),
        drawn: std::sync::OnceLock::new(),
    });
    let mix_fixed = match mix_spec(M::PARAMS) {
        Some(spec) if problem.mix => fixed_channels(&config.fixed, spec.name, ch)
            .into_iter()
            .collect::<Option<Vec<f64>>>(),
        _ => None,
    };
    // a model without the diffuse term: its coefficient (the table's first)
    // is the lobe's, the diffuse one is held at 0
    let (rho_d, rho_s) = if M::DIFFUSE {
        (
            fixed_channels(&config.fixed, "rho_d", ch),
            fixed_channels(&config.fixed, "rho_s", ch),
        )
    } else {
        (
            vec![Some(0.0); ch.len()],
            fixed_channels(&config.fixed, first_coefficient(M::PARAMS), ch),
        )
    };
    Ok(Objective {
        rho_d,
        rho_s,
        mix_fixed,
        problem,
        scan,
        refine,
        evaluations: AtomicU64::new(0),
    })
}

/// Error measures of `brdf` against `samples` in `metric` (DESIGN §7):
/// weighted RMSE in the metric, plain weighted RMSE, RMSE relative to the
/// data's RMS (0 when both are 0), and the largest absolute error.
#[must_use]
pub fn errors(brdf: &dyn crate::Brdf, samples: &SampleSet, metric: Metric) -> FitErrors {
    let w = samples.weight();
    let cos_i = &samples.pairs().wi_z;
    let ch = samples.channels();
    let y_max = samples
        .all_values()
        .iter()
        .flat_map(|c| c.iter())
        .fold(0.0f64, |a, &b| a.max(b));
    let floor = Metric::relative_floor(y_max);
    let pairs = samples.pairs();
    // Sums of squares in scaled units, so that any finite table gives finite
    // measures: weights over their largest, values (and the metrics in the
    // units of R) over the largest value when it exceeds 1.
    let w_max = w.iter().fold(0.0f64, |a, &b| a.max(b));
    let w_scale = if w_max > 0.0 { 1.0 / w_max } else { 1.0 };
    let y_scale = y_max.max(1.0);
    let m_scale = if matches!(metric, Metric::L2 | Metric::Cosine) {
        y_scale
    } else {
        1.0
    };
    // (Σ w m², Σ w e², Σ w y², Σ w, max |e|) over a range of samples
    let part = |range: std::ops::Range<usize>| -> [f64; 5] {
        let mut acc = [0.0; 5];
        let mut r = vec![0.0; range.len()];
        for c in 0..ch.len() {
            brdf.eval_batch(ch.wavelength(c), pairs.slice(range.clone()), &mut r);
            let y = samples.values(c);
            for (i, k) in range.clone().enumerate() {
                let e = r[i] - y[k];
                let m = metric.residual(r[i], y[k], cos_i[k], floor) / m_scale;
                let (es, ys, wk) = (e / y_scale, y[k] / y_scale, w[k] * w_scale);
                acc[0] += wk * m * m;
                acc[1] += wk * es * es;
                acc[2] += wk * ys * ys;
                acc[3] += wk;
                if w[k] > 0.0 {
                    acc[4] = acc[4].max(e.abs());
                }
            }
        }
        acc
    };
    let e = FitErrors::from_sums(crate::par::chunked_reduce(
        samples.len(),
        1 << 15,
        || [0.0; 5],
        part,
        FitErrors::add_sums,
    ));
    FitErrors {
        metric_rmse: e.metric_rmse * m_scale,
        rmse: e.rmse * y_scale,
        ..e
    }
}
