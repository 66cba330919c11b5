//! The fitting driver: variable projection over the linear coefficients, a
//! coarse scan over the shape parameter, then an argmin solver.

use super::linear::Gram;
use super::metric::Metric;
use super::polish::{polish, Free, Full};
use super::problem::{mix, FixedFresnel, Grams, Problem, SpecKind};
use super::report::{ChannelsJson, FitErrors, FitReport, ParamValue};
use crate::fresnel::FresnelKind;
use crate::models::{
    parse_distribution, parse_fresnel, parse_lobe, parse_masking, parse_norm, CookTorrance,
    Distribution, Lambert, Lobe, Masking, Material, ModelKind, Norm, Params, Phong, OPTION_CHOICES,
};
use crate::spectrum::Channels;
use crate::{Error, Result, SampleSet, Spectrum};
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Executor, State, TerminationReason, TerminationStatus, KV};
use argmin::solver::brent::BrentOpt;
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The outer solver over the shape parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// Brent's method in log f (Phong) or log m (Cook–Torrance, with F0
    /// solved exactly inside by a second Brent on the Gram matrices).
    #[default]
    Brent,
    /// Nelder–Mead over log f, or over (log m, F0) jointly.
    NelderMead,
}

impl SolverKind {
    /// Every solver.
    pub const ALL: [SolverKind; 2] = [SolverKind::Brent, SolverKind::NelderMead];

    /// The solver's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Brent => "brent",
            SolverKind::NelderMead => "nelder-mead",
        }
    }

    /// The solver called `s`.
    pub fn parse(s: &str) -> Result<Self> {
        SolverKind::ALL
            .into_iter()
            .find(|k| k.name() == s.trim())
            .ok_or_else(|| Error::param("solver", format!("`{s}` is not one of brent|nelder-mead")))
    }
}

/// How to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitConfig {
    /// The error metric minimised.
    pub metric: Metric,
    /// The outer solver.
    pub solver: SolverKind,
    /// Fixed parameters and options (`f=50`, `lobe=halfway`, `f0=0.04`, …):
    /// not optimised.
    pub fixed: Params,
    /// Points of the coarse log-spaced scan of the shape parameter.
    pub scan_points: usize,
    /// Iteration limit of the outer solver.
    pub max_iters: u64,
    /// Range of the Phong exponent f.
    pub f_range: (f64, f64),
    /// Range of the Cook–Torrance roughness m.
    pub m_range: (f64, f64),
}

impl Default for FitConfig {
    fn default() -> Self {
        FitConfig {
            metric: Metric::L2,
            solver: SolverKind::Brent,
            fixed: Params::default(),
            scan_points: 25,
            max_iters: 200,
            f_range: (1.0, 1e6),
            m_range: (1e-3, 1.5),
        }
    }
}

/// Records (elapsed seconds, metric RMSE) after each iteration.
#[derive(Clone)]
struct Trace {
    start: Instant,
    points: Arc<Mutex<Vec<[f64; 2]>>>,
    /// SSE → RMSE: divide by this and take the square root.
    denom: f64,
}

impl Trace {
    fn push(&self, sse: f64) {
        let rmse = (sse.max(0.0) / self.denom).sqrt();
        if let Ok(mut p) = self.points.lock() {
            // keep the trace monotone in error: it records the best so far
            let best = p.last().map_or(f64::INFINITY, |l| l[1]);
            p.push([self.start.elapsed().as_secs_f64(), rmse.min(best)]);
        }
    }
}

impl<I: State<Float = f64>> Observe<I> for Trace {
    fn observe_iter(
        &mut self,
        state: &I,
        _kv: &KV,
    ) -> std::result::Result<(), argmin::core::Error> {
        self.push(state.get_best_cost());
        Ok(())
    }
}

/// Per-channel fixed values of a coefficient.
fn fixed_channels(p: &Params, key: &str, ch: &Channels) -> Result<Vec<Option<f64>>> {
    Ok(match p.spectrum_opt(key)? {
        None => vec![None; ch.len()],
        Some(s) => {
            s.check_range(key, 0.0, 1.0)?;
            (0..ch.len())
                .map(|c| Some(s.at(ch.wavelength(c))))
                .collect()
        }
    })
}

fn choices(key: &str) -> &'static [&'static str] {
    OPTION_CHOICES
        .iter()
        .find(|(k, _)| *k == key)
        .map_or(&[], |(_, c)| c)
}

/// The objective: shape parameter → (SSE, per-channel coefficients, F0).
struct Objective<'a> {
    problem: Problem<'a>,
    /// A subsample of `problem` for the coarse scan of large tables.
    scan: Option<Problem<'a>>,
    model: ModelKind,
    rho_d: Vec<Option<f64>>,
    rho_s: Vec<Option<f64>>,
    /// Fixed F0 per channel (Cook–Torrance with Schlick), None when fitted.
    f0_fixed: Option<Vec<f64>>,
    /// Whether the Cook–Torrance Fresnel is Schlick's (F0 mixes two bases).
    schlick: bool,
    evaluations: AtomicU64,
}

/// The linear part of a solution.
#[derive(Debug, Clone)]
struct Linear {
    sse: f64,
    rho_d: Vec<f64>,
    rho_s: Vec<f64>,
    f0: Vec<f64>,
}

impl Objective<'_> {
    fn grams(&self, shape: f64) -> Grams {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        self.problem.grams(shape)
    }

    /// Gram matrices on the scan's subsample (the full problem when there is
    /// none).
    fn scan_grams(&self, shape: f64) -> Grams {
        match &self.scan {
            None => self.grams(shape),
            Some(sub) => sub.grams(shape),
        }
    }

    /// [`Objective::linear`] on the scan's subsample (the full problem when
    /// there is none).
    fn scan_sse(&self, shape: f64) -> f64 {
        match &self.scan {
            None => self.linear(shape).sse,
            Some(sub) => self.linear_on(sub, shape).sse,
        }
    }

    /// Best coefficients for given Gram matrices and per-channel F0.
    fn solve_channels(&self, g: &Grams, f0: &[f64]) -> Linear {
        let mut out = Linear {
            sse: 0.0,
            rho_d: Vec::with_capacity(g.len()),
            rho_s: Vec::with_capacity(g.len()),
            f0: f0.to_vec(),
        };
        for (c, g3) in g.iter().enumerate() {
            let g2: Gram<2> = if self.schlick {
                mix(g3, f0[c], 1.0 - f0[c])
            } else {
                mix(g3, 1.0, 0.0)
            };
            let fixed_s = if self.model == ModelKind::Lambert {
                Some(0.0)
            } else {
                self.rho_s[c]
            };
            let (x, e) = g2.solve_box(&[0.0; 2], &[1.0; 2], &[self.rho_d[c], fixed_s]);
            out.sse += e;
            out.rho_d.push(x[0]);
            out.rho_s.push(x[1]);
        }
        out
    }

    /// Best linear part for one shape value; F0 (when free) solved on the Gram
    /// matrices by a scan and Brent's method, with no further pass over the data.
    fn linear(&self, shape: f64) -> Linear {
        self.linear_on(&self.problem, shape)
    }

    /// [`Objective::linear`] with the Gram sums of `problem`.
    fn linear_on(&self, problem: &Problem<'_>, shape: f64) -> Linear {
        if std::ptr::eq(problem, &self.problem) {
            self.evaluations.fetch_add(1, Ordering::Relaxed);
        }
        let g = problem.grams(shape);
        let nc = g.len();
        if !self.schlick {
            return self.solve_channels(&g, &vec![0.0; nc]);
        }
        if let Some(f0) = &self.f0_fixed {
            return self.solve_channels(&g, f0);
        }
        let at = |f0: f64| self.solve_channels(&g, &vec![f0; nc]);
        let n = 21;
        let mut best = (0usize, f64::INFINITY);
        let grid: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
        for (i, &f0) in grid.iter().enumerate() {
            let e = at(f0).sse;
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
            fn cost(&self, p: &f64) -> std::result::Result<f64, argmin::core::Error> {
                Ok((self.0)(*p))
            }
        }
        let f = |x: f64| at(x.clamp(0.0, 1.0)).sse;
        let solver = BrentOpt::new(lo, hi).set_tolerance(1e-12, 1e-14);
        let f0 = Executor::new(Inner(&f), solver)
            .configure(|s| s.max_iters(100))
            .run()
            .ok()
            .and_then(|r| r.state.best_param)
            .unwrap_or(grid[best.0]);
        let cand = at(f0.clamp(0.0, 1.0));
        let grid_best = at(grid[best.0]);
        if grid_best.sse < cand.sse {
            grid_best
        } else {
            cand
        }
    }
}

/// 1-D cost in u = ln(shape) for argmin.
struct LogShape<'a, 'b> {
    obj: &'b Objective<'a>,
    lo: f64,
    hi: f64,
}

impl CostFunction for LogShape<'_, '_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, u: &f64) -> std::result::Result<f64, argmin::core::Error> {
        let uc = u.clamp(self.lo, self.hi);
        Ok(self.obj.scan_sse(uc.exp()) * (1.0 + (u - uc).powi(2)) + (u - uc).powi(2))
    }
}

/// Nelder–Mead cost over [u] or [u, F0].
struct Simplex<'a, 'b> {
    obj: &'b Objective<'a>,
    lo: f64,
    hi: f64,
}

impl CostFunction for Simplex<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        let u = p[0];
        let uc = u.clamp(self.lo, self.hi);
        let mut pen = (u - uc).powi(2);
        let shape = uc.exp();
        let sse = if p.len() == 2 {
            let f0 = p[1].clamp(0.0, 1.0);
            pen += (p[1] - f0).powi(2);
            let g = self.obj.scan_grams(shape);
            self.obj.solve_channels(&g, &vec![f0; g.len()]).sse
        } else {
            self.obj.scan_sse(shape)
        };
        Ok(sse * (1.0 + pen) + pen)
    }
}

fn converged(status: &TerminationStatus) -> bool {
    !matches!(
        status,
        TerminationStatus::Terminated(TerminationReason::MaxItersReached)
            | TerminationStatus::NotTerminated
    )
}

/// Tables larger than this scan the shape on a subsample.
const SCAN_SUBSAMPLE_ABOVE: usize = 200_000;
/// Rows (before the sharp-lobe samples are added) of the scan's subsample.
const SCAN_SUBSAMPLE_ROWS: usize = 50_000;

/// Largest subsample used to choose the Phong lobe.
const LOBE_CHOICE_SAMPLES: usize = 10_000;

/// Fits `model` to `samples`.
///
/// Options that `config.fixed` leaves open are chosen by the fit: for Phong
/// without `lobe=…`, the coarse scan over f runs for both lobes on the table
/// (for a large table: every row near either lobe's peak and a reweighted
/// stride subsample of 10⁴ others) and the lobe with the lower
/// error is fitted, with a note saying so. Other options take their defaults (Beckmann, V-cavity,
/// Schlick, energy normalisation).
///
/// # Errors
/// An empty table, an unknown or malformed fixed parameter, or a parameter
/// combination the fitter does not support (a per-channel η).
pub fn fit(samples: &SampleSet, model: ModelKind, config: &FitConfig) -> Result<FitReport> {
    let start = Instant::now();
    if samples.is_empty() {
        return Err(Error::Data("the sample table is empty".into()));
    }
    config
        .fixed
        .check_known(model.name(), model.parameter_names())?;
    if model == ModelKind::Phong && config.fixed.get("lobe").is_none() {
        // every stride-th row (weight × stride) and every row near either
        // lobe's peak (cos α > 0.995, weight 1), so a sharp lobe is seen
        let stride = samples.len().div_ceil(LOBE_CHOICE_SAMPLES);
        let sub = if stride > 1 {
            let p = samples.pairs();
            let near = crate::par::map_collect(samples.len(), |k| {
                let (wi, wv) = (p.wi(k), p.wv(k));
                Lobe::Mirror.cosine(wi, wv) > 0.995 || Lobe::Halfway.cosine(wi, wv) > 0.995
            });
            let (mut idx, mut scale) = (Vec::new(), Vec::new());
            for (k, &near) in near.iter().enumerate() {
                if near || k % stride == 0 {
                    idx.push(k);
                    scale.push(if near { 1.0 } else { stride as f64 });
                }
            }
            samples.select_weighted(&idx, &scale)
        } else {
            samples.clone()
        };
        // The scan of each lobe on the subsample decides; then one fit.
        let norm = config
            .fixed
            .option("norm", Norm::Energy, choices("norm"), parse_norm)?;
        let mut errs = Vec::new();
        for lobe in [Lobe::Mirror, Lobe::Halfway] {
            errs.push((lobe, scan_error(&sub, lobe, norm, config)?));
        }
        let (best, other) = if errs[1].1 < errs[0].1 {
            (errs[1], errs[0])
        } else {
            (errs[0], errs[1])
        };
        let rmse = |sse: f64| {
            (sse / (sub.weight().iter().sum::<f64>() * sub.channels().len() as f64)
                .max(f64::MIN_POSITIVE))
            .sqrt()
        };
        let note = format!(
            "lobe={} chosen: scan RMSE {:.4e} against {:.4e} for lobe={} on {} rows",
            best.0.name(),
            rmse(best.1),
            rmse(other.1),
            other.0.name(),
            sub.len()
        );
        let mut c = config.clone();
        c.fixed
            .set("lobe", crate::models::Value::Word(best.0.name().into()));
        let mut report = fit_with_options(samples, model, &c, start)?;
        report.evaluations += 2 * config.scan_points.max(3) as u64;
        report.notes.insert(0, note);
        report.seconds = start.elapsed().as_secs_f64();
        return Ok(report);
    }
    fit_with_options(samples, model, config, start)
}

/// The smallest error of the coarse scan of a Phong lobe over f (with the
/// fixed coefficients of `config`), for choosing the lobe.
fn scan_error(samples: &SampleSet, lobe: Lobe, norm: Norm, config: &FitConfig) -> Result<f64> {
    let ch = samples.channels();
    let obj = Objective {
        problem: Problem::new(samples, config.metric, SpecKind::Phong { lobe, norm }),
        scan: None,
        model: ModelKind::Phong,
        rho_d: fixed_channels(&config.fixed, "rho_d", ch)?,
        rho_s: fixed_channels(&config.fixed, "rho_s", ch)?,
        f0_fixed: None,
        schlick: false,
        evaluations: AtomicU64::new(0),
    };
    let (lo, hi) = (config.f_range.0.ln(), config.f_range.1.ln());
    let n = config.scan_points.max(3);
    Ok((0..n)
        .map(|i| {
            obj.linear((lo + (hi - lo) * i as f64 / (n - 1) as f64).exp())
                .sse
        })
        .fold(f64::INFINITY, f64::min))
}

/// [`fit`] with every option either fixed or at its default.
fn fit_with_options(
    samples: &SampleSet,
    model: ModelKind,
    config: &FitConfig,
    start: Instant,
) -> Result<FitReport> {
    let fx = &config.fixed;
    let ch = samples.channels().clone();
    let nc = ch.len();
    let mut notes = Vec::new();

    // Options and the problem's geometry.
    let lobe = fx.option("lobe", Lobe::Mirror, choices("lobe"), parse_lobe)?;
    let norm = fx.option("norm", Norm::Energy, choices("norm"), parse_norm)?;
    let d = fx.option(
        "d",
        Distribution::Beckmann,
        choices("d"),
        parse_distribution,
    )?;
    let g = fx.option("g", Masking::Vcavity, choices("g"), parse_masking)?;
    let fresnel = fx.option(
        "fresnel",
        FresnelKind::Schlick,
        choices("fresnel"),
        parse_fresnel,
    )?;
    let scalar_of = |key: &str| -> Result<Option<f64>> {
        match fx.spectrum_opt(key)? {
            None => Ok(None),
            Some(Spectrum::Constant(v)) => Ok(Some(v)),
            Some(_) => Err(Error::param(
                key,
                "the fitter supports only a channel-independent value here",
            )),
        }
    };
    let fixed_fresnel = match (model, fresnel) {
        (ModelKind::CookTorrance, FresnelKind::Dielectric) => Some(FixedFresnel::Dielectric(
            scalar_of("eta")?
                .ok_or_else(|| Error::param("eta", "fix it for fresnel=dielectric"))?,
        )),
        (ModelKind::CookTorrance, FresnelKind::Conductor) => Some(FixedFresnel::Conductor(
            scalar_of("eta")?.ok_or_else(|| Error::param("eta", "fix it for fresnel=conductor"))?,
            scalar_of("k")?.ok_or_else(|| Error::param("k", "fix it for fresnel=conductor"))?,
        )),
        _ => None,
    };
    let spec = match model {
        ModelKind::Lambert => SpecKind::None,
        ModelKind::Phong => SpecKind::Phong { lobe, norm },
        ModelKind::CookTorrance => SpecKind::CookTorrance {
            d,
            g,
            fixed_fresnel,
        },
    };
    let problem = Problem::new(samples, config.metric, spec);
    let schlick = model == ModelKind::CookTorrance && fixed_fresnel.is_none();
    let f0_fixed = if schlick {
        fixed_channels(fx, "f0", &ch)?
            .into_iter()
            .collect::<Option<Vec<f64>>>()
    } else {
        None
    };
    // Large tables: the coarse scan and the outer solver run on a subsample
    // that keeps every sample a sharp lobe (f ≥ 10³, m ≤ 0.03) reaches; the
    // polish then finishes on the whole table.
    let scan = (samples.len() > SCAN_SUBSAMPLE_ABOVE && model != ModelKind::Lambert).then(|| {
        let sharp = if model == ModelKind::Phong { 1e3 } else { 0.03 };
        problem.subsample(sharp, samples.len().div_ceil(SCAN_SUBSAMPLE_ROWS))
    });
    let obj = Objective {
        problem,
        scan,
        model,
        rho_d: fixed_channels(fx, "rho_d", &ch)?,
        rho_s: fixed_channels(fx, "rho_s", &ch)?,
        f0_fixed,
        schlick,
        evaluations: AtomicU64::new(0),
    };
    let trace = Trace {
        start,
        points: Arc::new(Mutex::new(Vec::new())),
        denom: (obj.problem.weight_sum() * nc as f64).max(f64::MIN_POSITIVE),
    };

    // The shape parameter: fixed, or scanned and solved.
    let (shape_key, range) = match model {
        ModelKind::Lambert => ("", (1.0, 1.0)),
        ModelKind::Phong => ("f", config.f_range),
        ModelKind::CookTorrance => ("m", config.m_range),
    };
    let mut iterations = 0u64;
    let mut is_converged = true;
    let shape = if model == ModelKind::Lambert {
        1.0
    } else if let Some(v) = fx.get(shape_key) {
        v.number(shape_key)?
    } else {
        let (lo, hi) = (range.0.ln(), range.1.ln());
        let n = config.scan_points.max(3);
        let grid: Vec<f64> = (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect();
        let mut best = (0usize, f64::INFINITY);
        for (i, &u) in grid.iter().enumerate() {
            let e = obj.scan_sse(u.exp());
            trace.push(e);
            iterations += 1;
            if e < best.1 {
                best = (i, e);
            }
        }
        // a subsampled scan may misplace the minimum by a cell: widen the bracket
        let reach = if obj.scan.is_some() { 2 } else { 1 };
        let a = grid[best.0.saturating_sub(reach)];
        let b = grid[(best.0 + reach).min(n - 1)];
        let u0 = grid[best.0];
        if obj.scan.is_some() {
            best.1 = obj.linear(u0.exp()).sse;
        }
        let (u, status, iters) = match config.solver {
            SolverKind::Brent => {
                let cost = LogShape { obj: &obj, lo, hi };
                let solver = BrentOpt::new(a, b).set_tolerance(1e-6, 1e-9);
                let res = Executor::new(cost, solver)
                    .configure(|s| s.max_iters(config.max_iters))
                    .add_observer(trace.clone(), ObserverMode::Always)
                    .run()
                    .map_err(|e| Error::Fit(e.to_string()))?;
                let st = res.state;
                (st.best_param.unwrap_or(u0), st.termination_status, st.iter)
            }
            SolverKind::NelderMead => {
                let cost = Simplex { obj: &obj, lo, hi };
                let step = (b - a).max(1e-3) / 2.0;
                let free_f0 = schlick && obj.f0_fixed.is_none();
                let simplex = if free_f0 {
                    let f0 = obj.linear(u0.exp()).f0[0];
                    vec![
                        vec![u0, f0],
                        vec![u0 + step, f0],
                        vec![u0, (f0 + 0.2).min(1.0)],
                    ]
                } else {
                    vec![vec![u0], vec![u0 + step]]
                };
                let solver = NelderMead::new(simplex)
                    .with_sd_tolerance(1e-12)
                    .map_err(|e| Error::Fit(e.to_string()))?;
                let res = Executor::new(cost, solver)
                    .configure(|s| s.max_iters(config.max_iters))
                    .add_observer(trace.clone(), ObserverMode::Always)
                    .run()
                    .map_err(|e| Error::Fit(e.to_string()))?;
                let st = res.state;
                let p = st.best_param.clone().unwrap_or_else(|| vec![u0]);
                (p[0], st.termination_status, st.iter)
            }
        };
        iterations += iters;
        is_converged = converged(&status);
        let u = u.clamp(lo, hi);
        // never worse than the scan's best point
        if obj.linear(u.exp()).sse <= best.1 {
            u.exp()
        } else {
            u0.exp()
        }
    };
    let mut lin = obj.linear(shape);
    trace.push(lin.sse);

    // Polish every free parameter on the true residuals.
    let y_max = samples
        .all_values()
        .iter()
        .flat_map(|c| c.iter())
        .fold(0.0f64, |a, &b| a.max(b));
    let floor = Metric::relative_floor(y_max);
    let shape_free = model != ModelKind::Lambert && fx.get(shape_key).is_none();
    let free = Free {
        rho_d: obj.rho_d.iter().map(Option::is_none).collect(),
        rho_s: obj
            .rho_s
            .iter()
            .map(|v| v.is_none() && model != ModelKind::Lambert)
            .collect(),
        u: shape_free,
        f0: schlick && obj.f0_fixed.is_none(),
        schlick,
        u_range: if shape_free {
            (range.0.ln(), range.1.ln())
        } else {
            (shape.ln(), shape.ln())
        },
    };
    let start_point = Full {
        rho_d: lin.rho_d.clone(),
        rho_s: lin.rho_s.clone(),
        u: shape.ln(),
        f0: lin.f0.clone(),
    };
    let polished = polish(&obj.problem, config.metric, floor, start_point, &free, 12);
    let (x, sse, passes) = (polished.x, polished.sse, polished.passes);
    obj.evaluations.fetch_add(passes, Ordering::Relaxed);
    let shape = if shape_free { x.u.exp() } else { shape };
    lin.rho_d = x.rho_d;
    lin.rho_s = x.rho_s;
    lin.f0 = x.f0;
    lin.sse = sse;
    trace.push(sse);

    // Undetermined shape: no specular lobe in the data.
    let no_lobe = model != ModelKind::Lambert && lin.rho_s.iter().all(|&r| r <= 1e-12);
    let mut undetermined = Vec::new();
    let shape = if no_lobe && fx.get(shape_key).is_none() {
        undetermined.push(shape_key.to_string());
        notes.push(format!(
            "{shape_key} undetermined: the fitted specular coefficient is 0 (no lobe in the data); reported at its lower bound {}",
            range.0
        ));
        range.0
    } else {
        shape
    };
    if no_lobe && schlick && obj.f0_fixed.is_none() {
        undetermined.push("f0".into());
        notes.push("f0 undetermined: the fitted specular coefficient is 0".into());
    }

    let coef = |v: &[f64]| ch.coefficient(v);
    let material = match model {
        ModelKind::Lambert => Material::Lambert(Lambert::new(coef(&lin.rho_d))?),
        ModelKind::Phong => Material::Phong(Phong::new(
            coef(&lin.rho_d),
            coef(&lin.rho_s),
            shape,
            lobe,
            norm,
        )?),
        ModelKind::CookTorrance => {
            let b = CookTorrance::builder(coef(&lin.rho_d), coef(&lin.rho_s), shape)
                .distribution(d)
                .masking(g);
            Material::CookTorrance(match fixed_fresnel {
                None => {
                    let f0 = if lin.f0.iter().all(|&x| x == lin.f0[0]) {
                        Spectrum::Constant(lin.f0[0])
                    } else {
                        coef(&lin.f0)
                    };
                    b.schlick(f0)?
                }
                Some(FixedFresnel::Dielectric(eta)) => b.dielectric(eta.into())?,
                Some(FixedFresnel::Conductor(eta, k)) => b.conductor(eta.into(), k.into())?,
            })
        }
    };
    let error = obj
        .problem
        .errors(config.metric, floor, shape, &lin.rho_d, &lin.rho_s, &lin.f0);
    let mut params = BTreeMap::new();
    let per_channel = |v: &[f64]| {
        if nc == 1 {
            ParamValue::Number(v[0])
        } else {
            ParamValue::Channels(v.to_vec())
        }
    };
    params.insert("rho_d".to_string(), per_channel(&lin.rho_d));
    match model {
        ModelKind::Lambert => {}
        ModelKind::Phong => {
            params.insert("rho_s".into(), per_channel(&lin.rho_s));
            params.insert("f".into(), ParamValue::Number(shape));
            params.insert("lobe".into(), ParamValue::Word(lobe.name().into()));
            params.insert("norm".into(), ParamValue::Word(norm.name().into()));
        }
        ModelKind::CookTorrance => {
            params.insert("rho_s".into(), per_channel(&lin.rho_s));
            params.insert("m".into(), ParamValue::Number(shape));
            params.insert("d".into(), ParamValue::Word(d.name().into()));
            params.insert("g".into(), ParamValue::Word(g.name().into()));
            params.insert("fresnel".into(), ParamValue::Word(fresnel.name().into()));
            match fixed_fresnel {
                None => {
                    let f0 = if lin.f0.iter().all(|&x| x == lin.f0[0]) {
                        ParamValue::Number(lin.f0[0])
                    } else {
                        per_channel(&lin.f0)
                    };
                    params.insert("f0".into(), f0);
                }
                Some(FixedFresnel::Dielectric(eta)) => {
                    params.insert("eta".into(), ParamValue::Number(eta));
                }
                Some(FixedFresnel::Conductor(eta, k)) => {
                    params.insert("eta".into(), ParamValue::Number(eta));
                    params.insert("k".into(), ParamValue::Number(k));
                }
            }
        }
    }
    // Standard errors of the free parameters (layout: ρd_c, ρs_c, ln shape, F0).
    let se = &polished.std_err;
    let mut std_errors = BTreeMap::new();
    let channel_se = |off: usize| -> Option<ParamValue> {
        let v: Vec<f64> = (0..nc).map(|c| se[off + c].unwrap_or(0.0)).collect();
        if (0..nc).all(|c| se[off + c].is_none()) {
            None
        } else if nc == 1 {
            Some(ParamValue::Number(v[0]))
        } else {
            Some(ParamValue::Channels(v))
        }
    };
    if let Some(v) = channel_se(0) {
        std_errors.insert("rho_d".to_string(), v);
    }
    if let Some(v) = channel_se(nc) {
        std_errors.insert("rho_s".to_string(), v);
    }
    if let Some(su) = se[2 * nc] {
        // delta method: σ_shape = shape · σ_ln(shape)
        std_errors.insert(shape_key.to_string(), ParamValue::Number(shape * su));
    }
    if let Some(sf) = se[2 * nc + 1] {
        std_errors.insert("f0".to_string(), ParamValue::Number(sf));
    }
    // The colours of spectral coefficients, as reflectances under D65.
    let mut colours = BTreeMap::new();
    if let Channels::Spectral(_) = &ch {
        use crate::colour::{spectrum_summary, Illuminant};
        colours.insert(
            "rho_d".to_string(),
            spectrum_summary(&coef(&lin.rho_d), Illuminant::D65),
        );
        if model != ModelKind::Lambert {
            colours.insert(
                "rho_s".to_string(),
                spectrum_summary(&coef(&lin.rho_s), Illuminant::D65),
            );
        }
    }
    let channels = match &ch {
        Channels::Mono => None,
        Channels::Rgb => Some(ChannelsJson::Names(ch.names())),
        Channels::Spectral(l) => Some(ChannelsJson::Spectral {
            lambda_nm: l.clone(),
        }),
    };
    let trace_points = trace.points.lock().map(|p| p.clone()).unwrap_or_default();
    Ok(FitReport {
        model,
        params,
        channels,
        metric: config.metric.name().into(),
        solver: if model == ModelKind::Lambert {
            "linear".into()
        } else {
            config.solver.name().into()
        },
        error,
        converged: is_converged,
        iterations,
        evaluations: obj.evaluations.load(Ordering::Relaxed),
        seconds: start.elapsed().as_secs_f64(),
        trace: trace_points,
        std_errors,
        colours,
        notes,
        undetermined,
        samples: samples.len(),
        material,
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
    // (Σ w m², Σ w e², Σ w y², Σ w, max |e|) over a range of samples
    let part = |range: std::ops::Range<usize>| -> [f64; 5] {
        let mut acc = [0.0; 5];
        let mut r = vec![0.0; range.len()];
        for c in 0..ch.len() {
            brdf.eval_batch(ch.wavelength(c), pairs.slice(range.clone()), &mut r);
            let y = samples.values(c);
            for (i, k) in range.clone().enumerate() {
                let e = r[i] - y[k];
                let m = metric.residual(r[i], y[k], cos_i[k], floor);
                acc[0] += w[k] * m * m;
                acc[1] += w[k] * e * e;
                acc[2] += w[k] * y[k] * y[k];
                acc[3] += w[k];
                if w[k] > 0.0 {
                    acc[4] = acc[4].max(e.abs());
                }
            }
        }
        acc
    };
    FitErrors::from_sums(crate::par::chunked_reduce(
        samples.len(),
        1 << 15,
        || [0.0; 5],
        part,
        FitErrors::add_sums,
    ))
}
