//! The fitter reaches the global optimum: for every model of
//! `ModelKind::ALL`, on the Cornell ASTM tables of `/work/shared/data` (when
//! present) and on seeded noisy MERL-grid tables synthesised from each model,
//! under the `cosine` and `log` metrics, brdfkit's loss is ≤ the loss of an
//! independent dense search × (1 + 1e-6).
//!
//! The dense search is written here, plainly, on nothing of the fitter's:
//! - a grid over the shape space — every `Role::Shape` row of the model's
//!   parameter table over its search range (log-spaced where the table says
//!   so) and the mix parameter (F0) over [0, 1]; 240 points for one axis,
//!   32 per axis for two, 14 for three, 8 beyond — for every option set the
//!   fitter may choose between (Phong's two lobes);
//! - at each point, per channel, the exact bounded solve of (ρd, ρs) ∈ [0, 1]²:
//!   for `cosine` the 2-variable least-squares problem is solved by
//!   enumerating the KKT cases (interior, four edges, four corners); for
//!   `log` (nonlinear in ρ) projected Gauss–Newton steps, each an exact
//!   bounded solve of the linearised problem, with step halving;
//! - a Nelder–Mead polish from the two best grid points, with converged
//!   inner solves.
//!
//! Both losses are computed by this file's `loss` (Σ channels Σ samples
//! w·residual², the metric's residual written out), brdfkit's at its fitted
//! material. The model is evaluated only through its public `Brdf` (basis
//! materials ρd = 0, ρs = 1 built with `FitModel::assemble`).

use brdfkit::bases::{mix_spec, shape_specs, FitModel, Fixed, ParamSpec};
use brdfkit::fit::synth::{synthesize, Noise, Scheme, SynthConfig};
use brdfkit::fit::{fit, FitConfig, Metric};
use brdfkit::measured::{load_samples, LoadOptions};
use brdfkit::models::{Material, ModelKind, ModelVisitor};
use brdfkit::{Brdf, SampleSet, Spectrum};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

const METRICS: [Metric; 2] = [Metric::Cosine, Metric::Log];

/// The families held to the global optimum here: every one (ashikhmin-
/// shirley with its default, fittable `diffuse=lambert`; cook-torrance and
/// phong with the options the fitter chooses between by default).
const CHECKED: &[ModelKind] = &ModelKind::ALL;

/// The metric's residual, written out (DESIGN §7).
fn residual(metric: Metric, r: f64, y: f64, cos_i: f64) -> f64 {
    match metric {
        Metric::Cosine => (r - y) * cos_i,
        Metric::Log => (r * cos_i).ln_1p() - (y * cos_i).ln_1p(),
        _ => unreachable!("only cosine and log are tested"),
    }
}

/// Σ_c Σ_k w_k residual² of `brdf` on `s`.
fn loss(brdf: &dyn Brdf, s: &SampleSet, metric: Metric) -> f64 {
    let mut r = vec![0.0; s.len()];
    let cos_i = &s.pairs().wi_z;
    let mut total = 0.0;
    for c in 0..s.channels().len() {
        brdf.eval_batch(s.channels().wavelength(c), s.pairs().as_ref(), &mut r);
        let y = s.values(c);
        for k in 0..s.len() {
            let e = residual(metric, r[k], y[k], cos_i[k]);
            total += s.weight()[k] * e * e;
        }
    }
    total
}

/// min over (a, b) ∈ [0, 1]² (b = 0 when `!lobe`) of
/// Σ w (a·d + b·l − y)², exactly: the unconstrained minimiser if feasible,
/// else the best of the 1-D minimisers on the four edges and the corners.
/// `sums` = (Σw d², Σw d l, Σw l², Σw d y, Σw l y, Σw y²).
fn bounded_ls(sums: [f64; 6], lobe: bool) -> (f64, f64) {
    let [dd, dl, ll, dy, ly, yy] = sums;
    let q = |a: f64, b: f64| {
        a * a * dd + 2.0 * a * b * dl + b * b * ll - 2.0 * a * dy - 2.0 * b * ly + yy
    };
    let clamp = |x: f64| x.clamp(0.0, 1.0);
    let mut cands: Vec<(f64, f64)> = Vec::new();
    if lobe {
        let det = dd * ll - dl * dl;
        if det > 1e-300 * (dd * ll).max(1e-300) {
            let a = (dy * ll - ly * dl) / det;
            let b = (ly * dd - dy * dl) / det;
            if (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) {
                cands.push((a, b));
            }
        }
        for e in [0.0, 1.0] {
            // a = e: minimise over b; b = e: minimise over a
            if ll > 0.0 {
                cands.push((e, clamp((ly - e * dl) / ll)));
            }
            if dd > 0.0 {
                cands.push((clamp((dy - e * dl) / dd), e));
            }
        }
        for a in [0.0, 1.0] {
            for b in [0.0, 1.0] {
                cands.push((a, b));
            }
        }
    } else {
        cands.push((if dd > 0.0 { clamp(dy / dd) } else { 0.0 }, 0.0));
        cands.push((0.0, 0.0));
        cands.push((1.0, 0.0));
    }
    cands
        .into_iter()
        .min_by(|x, y| q(x.0, x.1).total_cmp(&q(y.0, y.1)))
        .unwrap_or((0.0, 0.0))
}

/// A table prepared for the inner solves: per sample the weight, cos θi
/// and per channel the data.
struct Table<'a> {
    s: &'a SampleSet,
    /// ln(1 + y cos θi) per channel and sample: the data's half of the `log`
    /// residual, the same at every grid point.
    log_y: Vec<Vec<f64>>,
}

impl<'a> Table<'a> {
    fn new(s: &'a SampleSet) -> Self {
        let cos = &s.pairs().wi_z;
        let log_y = (0..s.channels().len())
            .map(|c| {
                let y = s.values(c);
                (0..s.len()).map(|k| (y[k] * cos[k]).ln_1p()).collect()
            })
            .collect();
        Table { s, log_y }
    }
}

impl Table<'_> {
    /// The best loss of channel `c` for bases `d` (diffuse) and `l` (lobe),
    /// and the coefficients. `iters` Gauss–Newton steps for `log`.
    fn channel(
        &self,
        metric: Metric,
        c: usize,
        d: &[f64],
        l: &[f64],
        lobe: bool,
        iters: usize,
    ) -> (f64, (f64, f64)) {
        let (w, cos, y) = (self.s.weight(), &self.s.pairs().wi_z, self.s.values(c));
        let n = self.s.len();
        let log_y = &self.log_y[c];
        // the metric's residual (see `residual`), the data's log term cached
        let res = |r: f64, k: usize| -> f64 {
            match metric {
                Metric::Log => (r * cos[k]).ln_1p() - log_y[k],
                _ => residual(metric, r, y[k], cos[k]),
            }
        };
        let eval = |ab: (f64, f64)| -> f64 {
            (0..n)
                .map(|k| {
                    let e = res(ab.0 * d[k] + ab.1 * l[k], k);
                    w[k] * e * e
                })
                .sum()
        };
        // weighted linear problem: residual ≈ g·(a d + b l − t)
        let solve = |g_of: &dyn Fn(usize) -> (f64, f64)| -> (f64, f64) {
            let mut s = [0.0; 6];
            for k in 0..n {
                let (g, t) = g_of(k);
                let ww = w[k] * g * g;
                s[0] += ww * d[k] * d[k];
                s[1] += ww * d[k] * l[k];
                s[2] += ww * l[k] * l[k];
                s[3] += ww * d[k] * t;
                s[4] += ww * l[k] * t;
                s[5] += ww * t * t;
            }
            bounded_ls(s, lobe)
        };
        match metric {
            Metric::Cosine => {
                let ab = solve(&|k| (cos[k], y[k]));
                (eval(ab), ab)
            }
            _ => {
                // start: the linearisation at the data (weight cos/(1 + y cos))
                let mut ab = solve(&|k| (cos[k] / (1.0 + y[k] * cos[k]), y[k]));
                let mut best = eval(ab);
                for _ in 0..iters {
                    // linearise at the current R: res ≈ res0 + g (R' − R)
                    let step = solve(&|k| {
                        let r = ab.0 * d[k] + ab.1 * l[k];
                        let g = cos[k] / (1.0 + r * cos[k]);
                        let res0 = res(r, k);
                        (g, r - res0 / g)
                    });
                    let mut t = 1.0;
                    let mut moved = false;
                    while t > 1e-4 {
                        let cand = (ab.0 + t * (step.0 - ab.0), ab.1 + t * (step.1 - ab.1));
                        let v = eval(cand);
                        if v < best {
                            (ab, best, moved) = (cand, v, true);
                            break;
                        }
                        t *= 0.5;
                    }
                    if !moved {
                        break;
                    }
                }
                (best, ab)
            }
        }
    }
}

/// The dense search of the module docs on `s`, for the model type `M`.
struct Dense<'a> {
    s: &'a SampleSet,
    metric: Metric,
}

/// One searched coordinate: (spec, low, high) in search coordinates.
type Axis = (&'static ParamSpec, f64, f64);

impl ModelVisitor for Dense<'_> {
    /// The best loss, and where: the options and the shape coordinates.
    type Output = (f64, String);
    fn visit<M: FitModel + Into<Material>>(self) -> (f64, String) {
        let table = Table::new(self.s);
        // a model without the separate diffuse term (Oren–Nayar) is its
        // coefficient times the lobe alone: a zero diffuse basis, and the
        // lobe built with that coefficient at 1
        let diffuse = vec![if M::DIFFUSE { 1.0 / PI } else { 0.0 }; self.s.len()];
        let (unit_d, unit_s) = if M::DIFFUSE { (0.0, 1.0) } else { (1.0, 0.0) };
        let mut best_overall = (f64::INFINITY, String::new());
        for opts in M::candidates(&Fixed::none()).expect("default options") {
            let mut axes: Vec<Axis> = shape_specs(M::PARAMS)
                .into_iter()
                .map(|p| (p, p.to_coord(p.search.0), p.to_coord(p.search.1)))
                .collect();
            let n_shape = axes.len();
            let mixes = M::mixes(&opts);
            if let (true, Some(p)) = (mixes, mix_spec(M::PARAMS)) {
                axes.push((p, p.range.0, p.range.1));
            }
            // the loss at search coordinates u (clamped into the box)
            let profile = |u: &[f64], iters: usize| -> f64 {
                if !M::HAS_LOBE {
                    return (0..self.s.channels().len())
                        .map(|c| {
                            table
                                .channel(self.metric, c, &diffuse, &diffuse, false, iters)
                                .0
                        })
                        .sum();
                }
                let x: Vec<f64> = u
                    .iter()
                    .zip(&axes)
                    .map(|(v, (p, lo, hi))| p.from_coord(v.clamp(*lo, *hi)))
                    .collect();
                let mix = mixes.then(|| Spectrum::Constant(x[n_shape]));
                let Ok(lobe) = M::assemble(
                    &opts,
                    Spectrum::Constant(unit_d),
                    Spectrum::Constant(unit_s),
                    &x[..n_shape],
                    mix,
                ) else {
                    return f64::INFINITY;
                };
                let mut l = vec![0.0; self.s.len()];
                lobe.eval_batch(550.0, self.s.pairs().as_ref(), &mut l);
                (0..self.s.channels().len())
                    .map(|c| table.channel(self.metric, c, &diffuse, &l, true, iters).0)
                    .sum()
            };
            let dims = axes.len();
            let per_axis: usize = match dims {
                0 => 1,
                1 => 240,
                2 => 32,
                3 => 14,
                _ => 8,
            };
            // the grid, with a few Gauss–Newton steps for log
            let mut scored: Vec<(f64, Vec<f64>)> = Vec::new();
            let total = per_axis.pow(dims as u32);
            for idx in 0..total {
                let mut rem = idx;
                let u: Vec<f64> = axes
                    .iter()
                    .map(|(_, lo, hi)| {
                        let i = rem % per_axis;
                        rem /= per_axis;
                        lo + (hi - lo) * i as f64 / (per_axis - 1).max(1) as f64
                    })
                    .collect();
                scored.push((profile(&u, 1), u));
            }
            scored.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (_, u0) in scored.iter().take(2) {
                let (v, u) = if dims == 0 {
                    (profile(u0, 100), u0.clone())
                } else {
                    let steps: Vec<f64> = axes
                        .iter()
                        .map(|(_, lo, hi)| (hi - lo) / (per_axis - 1).max(1) as f64)
                        .collect();
                    nelder_mead(&|u| profile(u, 100), u0, &steps, 400)
                };
                if v < best_overall.0 {
                    let at: Vec<String> = u
                        .iter()
                        .zip(&axes)
                        .map(|(v, (p, lo, hi))| {
                            format!("{}={:.6e}", p.name, p.from_coord(v.clamp(*lo, *hi)))
                        })
                        .collect();
                    best_overall = (v, format!("{} {}", M::options_text(&opts), at.join(",")));
                }
            }
        }
        best_overall
    }
}

/// Nelder–Mead (standard coefficients) from `x0` with initial steps
/// `steps`; returns the best value found and its point.
fn nelder_mead(
    f: &dyn Fn(&[f64]) -> f64,
    x0: &[f64],
    steps: &[f64],
    iters: usize,
) -> (f64, Vec<f64>) {
    let n = x0.len();
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(x0.to_vec(), f(x0))];
    for j in 0..n {
        let mut x = x0.to_vec();
        x[j] += steps[j];
        let v = f(&x);
        simplex.push((x, v));
    }
    for _ in 0..iters {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (lo, hi) = (simplex[0].1, simplex[n].1);
        if hi - lo <= 1e-13 * lo.abs().max(1e-300) {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|j| simplex[..n].iter().map(|p| p.0[j]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            (0..n)
                .map(|j| centroid[j] + t * (simplex[n].0[j] - centroid[j]))
                .collect()
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < simplex[0].1 {
            let xe = along(-2.0);
            let fe = f(&xe);
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            let xc = along(if fr < simplex[n].1 { -0.5 } else { 0.5 });
            let fc = f(&xc);
            if fc < simplex[n].1.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                let best = simplex[0].0.clone();
                for p in simplex.iter_mut().skip(1) {
                    p.0 = (0..n).map(|j| best[j] + 0.5 * (p.0[j] - best[j])).collect();
                    p.1 = f(&p.0);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (x, v) = simplex.swap_remove(0);
    (v, x)
}

/// A truth material of model `M`: RGB coefficients and every shape at 40 %
/// of its search range (in search coordinates), the mix at 0.3.
struct Truth;

impl ModelVisitor for Truth {
    type Output = Material;
    fn visit<M: FitModel + Into<Material>>(self) -> Material {
        let opts = M::candidates(&Fixed::none()).expect("options").remove(0);
        let shape: Vec<f64> = shape_specs(M::PARAMS)
            .into_iter()
            .map(|p| {
                let (a, b) = (p.to_coord(p.search.0), p.to_coord(p.search.1));
                p.from_coord(a + 0.4 * (b - a))
            })
            .collect();
        let mix = M::mixes(&opts).then_some(Spectrum::Constant(0.3));
        M::assemble(
            &opts,
            Spectrum::Rgb([0.2, 0.3, 0.4]),
            Spectrum::Rgb([0.5, 0.4, 0.3]),
            &shape,
            mix,
        )
        .expect("a valid truth")
        .into()
    }
}

/// A stride subsample of at most `max` rows, weights scaled to keep the
/// table's total.
fn subsample(s: &SampleSet, max: usize) -> SampleSet {
    if s.len() <= max {
        return s.clone();
    }
    let stride = s.len().div_ceil(max);
    let idx: Vec<usize> = (0..s.len()).step_by(stride).collect();
    let scale = vec![stride as f64; idx.len()];
    s.select_weighted(&idx, &scale)
}

/// Fits every model under every metric and compares with the dense search;
/// returns one line per case where brdfkit's loss is above the dense
/// search's × (1 + 1e-6). The cases run on every core (an atomic counter
/// hands them out): the dense searches take minutes in all.
fn check_table(name: &str, s: &SampleSet) -> Vec<String> {
    let cases: Vec<(ModelKind, Metric)> = CHECKED
        .iter()
        .flat_map(|&k| METRICS.map(|m| (k, m)))
        .collect();
    let next = AtomicUsize::new(0);
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let mut results: Vec<(usize, Option<String>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&(kind, metric)) = cases.get(i) else {
                            break;
                        };
                        out.push((i, check_case(name, s, kind, metric)));
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a case panicked"))
            .collect()
    });
    results.sort_by_key(|r| r.0);
    results.into_iter().filter_map(|r| r.1).collect()
}

/// One model under one metric on `s`: the failure line, if brdfkit's loss
/// is above the dense search's × (1 + 1e-6).
fn check_case(name: &str, s: &SampleSet, kind: ModelKind, metric: Metric) -> Option<String> {
    let t = std::time::Instant::now();
    let config = FitConfig {
        metric,
        ..FitConfig::default()
    };
    let report = fit(s, kind, &config).expect("fit");
    let ours = loss(&report.material, s, metric);
    let (dense, at) = kind.visit(Dense { s, metric });
    println!(
        "{name:>22} {:>14} {:>7}: brdfkit {ours:.10e}  dense {dense:.10e}  ({:.2} s)",
        kind.name(),
        metric.name(),
        t.elapsed().as_secs_f64()
    );
    if ours <= dense * (1.0 + 1e-6) {
        return None;
    }
    let shapes: Vec<String> = report
        .params
        .iter()
        .filter(|(k, _)| !k.starts_with("rho_"))
        .map(|(k, v)| format!("{k}={v:?}"))
        .collect();
    Some(format!(
        "{name}, {kind}, {}: brdfkit's loss {ours:.8e} > the dense search's \
         {dense:.8e} (×{:.6}); brdfkit at {}, the dense search at {at}",
        metric.name(),
        ours / dense,
        shapes.join(",")
    ))
}

fn assert_none(failures: &[String]) {
    assert!(
        failures.is_empty(),
        "the fit missed the global optimum in {} case(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn global_optimum_on_the_cornell_tables() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/cornell");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        println!("skipped: {} is absent", dir.display());
        return;
    };
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "astm"))
        .collect();
    files.sort();
    if files.is_empty() {
        println!("skipped: no .astm file in {}", dir.display());
    }
    let mut failures = Vec::new();
    for f in files {
        let s = load_samples(&f, &LoadOptions::default()).expect("a Cornell table");
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        failures.extend(check_table(&name, &s));
    }
    assert_none(&failures);
}

#[test]
fn global_optimum_on_noisy_merl_grid_tables() {
    let mut failures = Vec::new();
    for &kind in CHECKED {
        let truth = kind.visit(Truth);
        let s = synthesize(
            &truth,
            &SynthConfig {
                samples: 4000,
                scheme: Scheme::Merl,
                noise: Noise {
                    multiplicative: 0.03,
                    additive: 1e-3,
                    outliers: 0.0,
                },
                seed: 11,
                channels: None,
                // lower edges (DESIGN §6): θh = 0 exactly, where a GGX table
                // fitted by Lafortune has its optimum at the ψ = −π/4 kink
                // with n at its bound (the parameter's grid mark finds it)
                merl_cell: brdfkit::measured::merl::MerlCell::LowerEdge,
            },
        )
        .expect("synthesis");
        failures.extend(check_table(
            &format!("merl-grid {}", kind.name()),
            &subsample(&s, 4000),
        ));
    }
    assert_none(&failures);
}

#[test]
fn the_inner_solve_is_exact() {
    // against a brute-force grid over [0, 1]² of Σ (a d + b l − y)²
    let d = [0.3, 0.1, 0.5, 0.9, 0.2];
    let l = [1.0, 4.0, 0.1, 0.0, 2.0];
    for y in [
        [0.5, 2.0, 0.3, 0.4, 1.0],
        [3.0, 9.0, 2.0, 2.0, 5.0],
        [0.0; 5],
        [-1.0, 0.0, 0.2, -0.5, 0.0],
    ] {
        let mut s = [0.0; 6];
        for k in 0..5 {
            s[0] += d[k] * d[k];
            s[1] += d[k] * l[k];
            s[2] += l[k] * l[k];
            s[3] += d[k] * y[k];
            s[4] += l[k] * y[k];
            s[5] += y[k] * y[k];
        }
        let q = |a: f64, b: f64| {
            (0..5)
                .map(|k| (a * d[k] + b * l[k] - y[k]).powi(2))
                .sum::<f64>()
        };
        let (a, b) = bounded_ls(s, true);
        let mut brute = f64::INFINITY;
        for i in 0..=1000 {
            for j in 0..=1000 {
                brute = brute.min(q(f64::from(i) / 1000.0, f64::from(j) / 1000.0));
            }
        }
        assert!(q(a, b) <= brute + 1e-12, "{y:?}: {} > {brute}", q(a, b));
        assert!((0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b));
    }
}
