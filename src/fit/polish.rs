//! The final polish: a few Levenberg–Marquardt steps on every free parameter
//! at once, on the true residuals.
//!
//! The variable-projection search works on Gram matrices, whose error
//! yy − 2xᵀr + xᵀGx loses digits to cancellation near a perfect fit; and for
//! the `log` metric its inner solve is only linearised. Starting from that
//! solution, these steps minimise Σ w·ρ(R, y)² directly (ρ the metric's
//! residual), with the Jacobian accumulated in one streaming pass (no n × p
//! matrix): per sample and channel only ρd_c, ρs_c, the log-shape u and F0
//! are non-zero. ∂/∂u of the specular bases is analytic except for the Smith
//! masking terms (a central difference there, which changes the rate of
//! convergence, not the fixed point). The steps stop when one moves no
//! parameter by more than 10⁻¹¹ (relative) or gains less than 10⁻¹² of the
//! error.
//! Bounds are kept by projection; a parameter that sits on a bound with its
//! gradient pointing outwards is held there for the step.

use super::metric::Metric;
use super::problem::Problem;
use nalgebra::{DMatrix, DVector};

/// The full parameter vector of a polish.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Full {
    pub rho_d: Vec<f64>,
    pub rho_s: Vec<f64>,
    /// ln of the shape parameter (unused for Lambert).
    pub u: f64,
    /// Per-channel F0 (Schlick); ignored otherwise.
    pub f0: Vec<f64>,
}

/// Which parameters move.
#[derive(Debug, Clone)]
pub(crate) struct Free {
    pub rho_d: Vec<bool>,
    pub rho_s: Vec<bool>,
    pub u: bool,
    /// A shared, free F0.
    pub f0: bool,
    pub schlick: bool,
    pub u_range: (f64, f64),
}

struct Acc {
    jtj: DMatrix<f64>,
    jtr: DVector<f64>,
    sse: f64,
    /// Σ (w r)² J Jᵀ, the "meat" of the sandwich covariance (when asked for).
    meat: Option<DMatrix<f64>>,
}

fn index(nc: usize) -> (usize, usize) {
    // layout: ρd_0..ρd_{C-1}, ρs_0..ρs_{C-1}, u, F0
    (2 * nc, 2 * nc + 1)
}

fn accumulate(
    pr: &Problem<'_>,
    metric: Metric,
    floor: f64,
    x: &Full,
    free: &Free,
    range: std::ops::Range<usize>,
    with_meat: bool,
) -> Acc {
    let nc = pr.channels();
    let p = 2 * nc + 2;
    let (iu, if0) = index(nc);
    // Per channel, the Jacobian row has four non-zeros (ρd_c, ρs_c, u, F0):
    // accumulate 4 × 4 blocks on the stack and scatter them once at the end.
    let mut blocks = vec![[[0.0f64; 4]; 4]; nc];
    let mut meat_blocks = vec![[[0.0f64; 4]; 4]; if with_meat { nc } else { 0 }];
    let mut rhs = vec![[0.0f64; 4]; nc];
    let mut sse = 0.0;
    // the problem's own (bucket) order, consistently for every array
    let ys = &pr.y;
    let w = &pr.wt;
    let cos_i = &pr.cos_i;
    let shape = x.u.exp();
    let norm = pr.norm_factor_d(shape);
    for k in range {
        let wk = w[k];
        if wk == 0.0 {
            continue;
        }
        let (s1, s2, d1, d2) = pr.spec_bases_du(k, shape, norm);
        let b0 = pr.b0[k];
        for c in 0..nc {
            let (spec, dspec, df0) = if free.schlick {
                let f0 = x.f0[c];
                (
                    f0 * s1 + (1.0 - f0) * s2,
                    f0 * d1 + (1.0 - f0) * d2,
                    s1 - s2,
                )
            } else {
                (s1, d1, 0.0)
            };
            let r_model = x.rho_d[c] * b0 + x.rho_s[c] * spec;
            let y = ys[c][k];
            // (l2 and relative do not use cos θi and the problem omits it)
            let ci = if cos_i.is_empty() { 1.0 } else { cos_i[k] };
            let res = metric.residual(r_model, y, ci, floor);
            let dres = metric.residual_derivative(r_model, y, ci, floor);
            sse += wk * res * res;
            let jv = [
                dres * b0,
                dres * spec,
                dres * x.rho_s[c] * dspec,
                dres * x.rho_s[c] * df0,
            ];
            let blk = &mut blocks[c];
            let r = &mut rhs[c];
            for a in 0..4 {
                let wj = wk * jv[a];
                r[a] += wj * res;
                for b in 0..4 {
                    blk[a][b] += wj * jv[b];
                }
            }
            if with_meat {
                let wr2 = (wk * res) * (wk * res);
                let m = &mut meat_blocks[c];
                for a in 0..4 {
                    for b in 0..4 {
                        m[a][b] += wr2 * jv[a] * jv[b];
                    }
                }
            }
        }
    }
    let mut jtj = DMatrix::<f64>::zeros(p, p);
    let mut jtr = DVector::<f64>::zeros(p);
    let mut meat = with_meat.then(|| DMatrix::<f64>::zeros(p, p));
    for c in 0..nc {
        let idx = [c, nc + c, iu, if0];
        for a in 0..4 {
            jtr[idx[a]] += rhs[c][a];
            for b in 0..4 {
                jtj[(idx[a], idx[b])] += blocks[c][a][b];
                if let Some(m) = meat.as_mut() {
                    m[(idx[a], idx[b])] += meat_blocks[c][a][b];
                }
            }
        }
    }
    Acc {
        jtj,
        jtr,
        sse,
        meat,
    }
}

fn accumulate_all(
    pr: &Problem<'_>,
    metric: Metric,
    floor: f64,
    x: &Full,
    free: &Free,
    with_meat: bool,
) -> Acc {
    // For a linear metric the samples out of the lobe's reach (below e^−50
    // of its peak) contribute only diffuse residuals ρd·b0 − y, whose sums
    // the problem holds per bucket: visit only the samples the lobe reaches.
    let tail = pr.tail_from(x.u.exp());
    let n = tail.map_or(pr.samples.len(), |(end, _)| end);
    let mut acc = accumulate_range_all(pr, metric, floor, x, free, with_meat, n);
    if let Some((_, sums)) = tail {
        for (c, t) in sums.iter().enumerate() {
            let rd = x.rho_d[c];
            acc.sse += rd * rd * t[0] - 2.0 * rd * t[1] + t[2];
            acc.jtj[(c, c)] += t[0];
            acc.jtr[c] += rd * t[0] - t[1];
            if let Some(m) = acc.meat.as_mut() {
                m[(c, c)] += rd * rd * t[3] - 2.0 * rd * t[4] + t[5];
            }
        }
    }
    acc
}

/// [`accumulate`] over samples `0..n`, in parallel chunks when enabled.
fn accumulate_range_all(
    pr: &Problem<'_>,
    metric: Metric,
    floor: f64,
    x: &Full,
    free: &Free,
    with_meat: bool,
    n: usize,
) -> Acc {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        const CHUNK: usize = 32 * 1024;
        if n > 2 * CHUNK {
            let parts: Vec<Acc> = (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .map(|i| {
                    accumulate(
                        pr,
                        metric,
                        floor,
                        x,
                        free,
                        i * CHUNK..((i + 1) * CHUNK).min(n),
                        with_meat,
                    )
                })
                .collect();
            let mut it = parts.into_iter();
            // n > 0 here, so there is at least one part
            let mut acc = it
                .next()
                .unwrap_or_else(|| accumulate(pr, metric, floor, x, free, 0..0, with_meat));
            for a in it {
                acc.jtj += a.jtj;
                acc.jtr += a.jtr;
                acc.sse += a.sse;
                if let (Some(m), Some(b)) = (acc.meat.as_mut(), a.meat) {
                    *m += b;
                }
            }
            return acc;
        }
    }
    accumulate(pr, metric, floor, x, free, 0..n, with_meat)
}

pub(crate) struct Polished {
    pub x: Full,
    pub sse: f64,
    pub passes: u64,
    /// Standard errors of ρd_c, ρs_c, u = ln(shape) and F0 (in the layout of
    /// [`index`]); `None` for parameters that are fixed, on a bound, or not
    /// determined by the data.
    pub std_err: Vec<Option<f64>>,
}

/// Runs up to `max_iter` Levenberg–Marquardt steps from `x`.
pub(crate) fn polish(
    pr: &Problem<'_>,
    metric: Metric,
    floor: f64,
    mut x: Full,
    free: &Free,
    max_iter: usize,
) -> Polished {
    let nc = pr.channels();
    let p = 2 * nc + 2;
    let (iu, _) = index(nc);
    let is_free = |i: usize| -> bool {
        if i < nc {
            free.rho_d[i]
        } else if i < 2 * nc {
            free.rho_s[i - nc]
        } else if i == iu {
            free.u
        } else {
            free.f0
        }
    };
    let bounds = |i: usize| -> (f64, f64) {
        if i == iu {
            free.u_range
        } else {
            (0.0, 1.0)
        }
    };
    let get = |x: &Full, i: usize| -> f64 {
        if i < nc {
            x.rho_d[i]
        } else if i < 2 * nc {
            x.rho_s[i - nc]
        } else if i == iu {
            x.u
        } else {
            x.f0[0]
        }
    };
    let set = |x: &mut Full, i: usize, v: f64| {
        if i < nc {
            x.rho_d[i] = v;
        } else if i < 2 * nc {
            x.rho_s[i - nc] = v;
        } else if i == iu {
            x.u = v;
        } else {
            x.f0.iter_mut().for_each(|f| *f = v);
        }
    };
    let mut passes = 1u64;
    // every pass also gathers the sandwich's meat, so the accepted point's
    // pass gives the standard errors without another pass
    let mut acc = accumulate_all(pr, metric, floor, &x, free, true);
    let mut lambda = 1e-9;
    for _ in 0..max_iter {
        if acc.sse == 0.0 {
            break;
        }
        // active set: free, and not pinned at a bound by an outward gradient
        let active: Vec<usize> = (0..p)
            .filter(|&i| is_free(i) && acc.jtj[(i, i)] > 0.0)
            .filter(|&i| {
                let (lo, hi) = bounds(i);
                let v = get(&x, i);
                let g = acc.jtr[i]; // descent direction is −g
                !((v <= lo && g > 0.0) || (v >= hi && g < 0.0))
            })
            .collect();
        if active.is_empty() {
            break;
        }
        let k = active.len();
        let mut improved = false;
        for _ in 0..8 {
            let mut a = DMatrix::<f64>::zeros(k, k);
            let mut b = DVector::<f64>::zeros(k);
            for (pi, &i) in active.iter().enumerate() {
                b[pi] = -acc.jtr[i];
                for (qi, &j) in active.iter().enumerate() {
                    a[(pi, qi)] = acc.jtj[(i, j)];
                }
                a[(pi, pi)] *= 1.0 + lambda;
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&b)) else {
                lambda *= 100.0;
                continue;
            };
            // the decrease the linear model predicts for this step:
            // −(2 gᵀδ + δᵀAδ), g = Jᵀr; below 1e-15 of the error the fixed
            // point is reached to working precision and a pass would only see
            // rounding
            let mut pred = 0.0;
            for (pi, &i) in active.iter().enumerate() {
                pred -= 2.0 * acc.jtr[i] * step[pi];
                for (qi, &j) in active.iter().enumerate() {
                    pred -= step[pi] * acc.jtj[(i, j)] * step[qi];
                }
            }
            // (a NaN prediction stops too)
            if pred.is_nan() || pred <= 1e-15 * acc.sse {
                break;
            }
            let mut xn = x.clone();
            for (pi, &i) in active.iter().enumerate() {
                let (lo, hi) = bounds(i);
                set(&mut xn, i, (get(&x, i) + step[pi]).clamp(lo, hi));
            }
            if xn == x {
                break;
            }
            // A step whose predicted gain is below 1e-9 of the error, none of
            // whose parameters hit a bound, is deep in the quadratic regime
            // (the model's error is third order in the step): take it without
            // a verifying pass. The standard errors then come from the
            // Jacobian one tiny step before the final point.
            let clamped = active
                .iter()
                .enumerate()
                .any(|(pi, &i)| get(&xn, i) != get(&x, i) + step[pi]);
            if pred < 1e-9 * acc.sse && !clamped {
                x = xn;
                acc.sse -= pred;
                break;
            }
            let an = accumulate_all(pr, metric, floor, &xn, free, true);
            passes += 1;
            if an.sse.is_finite() && an.sse <= acc.sse {
                let rel = (acc.sse - an.sse) / acc.sse.max(f64::MIN_POSITIVE);
                let moved = active
                    .iter()
                    .map(|&i| (get(&xn, i) - get(&x, i)).abs() / (get(&x, i).abs() + 1e-3))
                    .fold(0.0, f64::max);
                x = xn;
                acc = an;
                lambda = (lambda / 10.0).max(1e-12);
                // stop once a step gains less than 1e-12 of the error: the
                // fixed point is reached to working precision
                improved = rel > 1e-12 && moved > 1e-11;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    // Standard errors from the sandwich (heteroscedasticity-consistent,
    // White 1980) covariance A⁻¹ B A⁻¹ with A = JᵀWJ and B = Σ (w r)² J Jᵀ,
    // over the parameters that are free and strictly inside their bounds;
    // scaled by n/(n − p). Multiplicative noise and outliers make the
    // residuals' variance vary with R, which s²(JᵀJ)⁻¹ would ignore.
    let inside: Vec<usize> = (0..p)
        .filter(|&i| is_free(i) && acc.jtj[(i, i)] > 0.0)
        .filter(|&i| {
            let (lo, hi) = bounds(i);
            let v = get(&x, i);
            v > lo && v < hi
        })
        .collect();
    let mut std_err = vec![None; p];
    let n_obs: f64 = (pr.wt.iter().filter(|&&w| w > 0.0).count() * nc) as f64;
    let dof = n_obs - inside.len() as f64;
    if !inside.is_empty() && dof > 0.0 {
        let final_pass = &acc;
        if let Some(meat) = &final_pass.meat {
            let k = inside.len();
            let sub =
                |m: &DMatrix<f64>| DMatrix::<f64>::from_fn(k, k, |a, b| m[(inside[a], inside[b])]);
            if let Some(inv) = sub(&final_pass.jtj).try_inverse() {
                let cov = &inv * sub(meat) * &inv * (n_obs / dof);
                for (pi, &i) in inside.iter().enumerate() {
                    let v = cov[(pi, pi)];
                    if v.is_finite() && v >= 0.0 {
                        std_err[i] = Some(v.sqrt());
                    }
                }
            }
        }
    }
    Polished {
        x,
        sse: acc.sse,
        passes,
        std_err,
    }
}
