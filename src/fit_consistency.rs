//! The tests that hold the single source of truth in place: for every model
//! and option combination the fitter's own prediction at its optimum equals
//! the fitted material's `eval`, and a noiseless round trip recovers the
//! parameters; a two-lobe table gives both lobes back; iteration limits show
//! as `converged = false`.

use crate::bases::{FitModel, Fixed};
use crate::fit::solve::fit_steps;
use crate::fit::synth::{synthesize, Scheme, SynthConfig};
use crate::fit::{FitConfig, Metric, ParamValue};
use crate::models::{CookTorrance, Lambert, Material, ModelKind, OrenNayar, Phong, Sum};
use crate::spectrum::Channels;
use crate::{Brdf, SampleSet};

fn table(truth: &Material, n: usize, channels: Option<Channels>) -> SampleSet {
    synthesize(
        truth,
        &SynthConfig {
            samples: n,
            seed: 11,
            channels,
            scheme: Scheme::Uniform,
            ..Default::default()
        },
    )
    .unwrap()
}

fn num(v: &ParamValue) -> Vec<f64> {
    match v {
        ParamValue::Number(x) => vec![*x],
        ParamValue::Channels(c) => c.clone(),
        ParamValue::Word(w) => panic!("{w}"),
    }
}

/// Fits `truth`'s family with `fix` fixed to its own noiseless table and
/// checks the prediction against `eval` (1e-12 relative) and the recovered
/// parameters (1e-6 relative for shapes and mixes, 1e-8 absolute for ρ).
fn check<M: FitModel + Into<Material>>(truth_args: &str, fix: &str, metric: Metric) {
    let truth = Material::from_args(M::NAME, truth_args).unwrap();
    let ch = truth.is_rgb().then_some(Channels::Rgb);
    let s = table(&truth, 12_000, ch);
    let config = FitConfig {
        metric,
        fixed: Fixed::parse(fix, &[M::PARAMS]).unwrap(),
        ..FitConfig::default()
    };
    let (report, pred) = fit_steps::<M>(&s, &config).unwrap();
    let ctx = format!("{} {truth_args} fix={fix} {metric}", M::NAME);
    // the fitter's prediction = the fitted material's eval, on every sample
    let mut out = vec![0.0; s.len()];
    for (c, col) in pred.iter().enumerate() {
        report
            .material
            .eval_batch(s.channels().wavelength(c), s.pairs().as_ref(), &mut out);
        for (k, (&p, &e)) in col.iter().zip(&out).enumerate() {
            assert!(
                (p - e).abs() <= 1e-12 * e.abs().max(1e-300),
                "{ctx}: sample {k} channel {c}: predicted {p}, eval {e}"
            );
        }
    }
    // the round trip
    let want = Material::from_args(M::NAME, truth_args).unwrap();
    for (name, v) in want.param_values() {
        let got = &report.params[&name];
        if let crate::bases::ModelValue::Word(w) = v {
            assert_eq!(got, &ParamValue::Word(w.to_string()), "{ctx}: {name}");
            continue;
        }
        let truth_v: Vec<f64> = match &v {
            crate::bases::ModelValue::Number(x) => vec![*x],
            crate::bases::ModelValue::Spectrum(sp) => (0..s.channels().len())
                .map(|c| sp.at(s.channels().wavelength(c)))
                .collect(),
            crate::bases::ModelValue::Word(_) => unreachable!(),
        };
        let got = num(got);
        for (g, t) in got.iter().cycle().zip(&truth_v) {
            let tol = if name.starts_with("rho") {
                1e-8
            } else {
                1e-6 * t.abs()
            };
            assert!((g - t).abs() <= tol, "{ctx}: {name} = {g}, truth {t}");
        }
    }
}

#[test]
fn lambert_predicts_as_it_evaluates() {
    check::<Lambert>("rho_d=0.1:0.4:0.7", "", Metric::L2);
    check::<Lambert>("rho_d=0.35", "", Metric::Log);
}

#[test]
fn phong_predicts_as_it_evaluates_for_every_option() {
    for lobe in ["mirror", "halfway"] {
        for norm in ["energy", "none"] {
            let rho_s = if norm == "none" { 0.05 } else { 0.5 };
            let args = format!("rho_d=0.3,rho_s={rho_s},f=40,lobe={lobe},norm={norm}");
            check::<Phong>(&args, &format!("lobe={lobe},norm={norm}"), Metric::L2);
            check::<Phong>(&args, &format!("norm={norm}"), Metric::Cosine);
        }
    }
}

#[test]
fn cook_torrance_predicts_as_it_evaluates_for_every_option() {
    for d in ["beckmann", "ggx"] {
        for g in ["vcavity", "smith", "smith-correlated"] {
            let base = format!("rho_d=0.2,rho_s=0.7,m=0.15,d={d},g={g}");
            check::<CookTorrance>(
                &format!("{base},f0=0.3"),
                &format!("d={d},g={g}"),
                Metric::L2,
            );
            check::<CookTorrance>(
                &format!("{base},fresnel=dielectric,eta=1.6"),
                &format!("d={d},g={g},fresnel=dielectric,eta=1.6"),
                Metric::L2,
            );
            check::<CookTorrance>(
                &format!("{base},fresnel=conductor,eta=0.2,k=3"),
                &format!("d={d},g={g},fresnel=conductor,eta=0.2,k=3"),
                Metric::Relative,
            );
        }
    }
    // a fixed RGB F0
    check::<CookTorrance>(
        "rho_d=0.1:0.2:0.3,rho_s=0.6,m=0.1,f0=0.9:0.6:0.3",
        "f0=0.9:0.6:0.3",
        Metric::L2,
    );
}

#[test]
fn oren_nayar_predicts_as_it_evaluates() {
    // a model without the separate diffuse term: ρd is the lobe's
    // coefficient
    check::<OrenNayar>("rho_d=0.2:0.5:0.8,sigma=0.6", "", Metric::L2);
    check::<OrenNayar>("rho_d=0.4,sigma=1.2", "", Metric::Cosine);
    check::<OrenNayar>("rho_d=0.4,sigma=0.3", "", Metric::Relative);
    check::<OrenNayar>("rho_d=0.6,sigma=0.9", "rho_d=0.6", Metric::L2);
}

#[test]
fn iteration_limits_are_not_converged_and_the_trace_ends_at_the_error() {
    let truth = Material::from_args("cook-torrance", "rho_d=0.2,rho_s=0.6,m=0.07,f0=0.1").unwrap();
    let s = table(&truth, 5_000, None);
    let full = crate::fit::fit(&s, ModelKind::CookTorrance, &FitConfig::default()).unwrap();
    assert!(full.converged);
    assert_eq!(full.trace.last().unwrap()[1], full.error.metric_rmse);
    // the outer solver stopped on its limit
    let c = FitConfig {
        max_iters: 1,
        ..FitConfig::default()
    };
    let r = crate::fit::fit(&s, ModelKind::CookTorrance, &c).unwrap();
    assert!(!r.converged, "{:?}", r.notes);
    // the polish stopped on its limit
    let c = FitConfig {
        polish_iters: 0,
        scan_points: 3,
        solver: crate::fit::SolverKind::NelderMead,
        max_iters: 2,
        ..FitConfig::default()
    };
    let r = crate::fit::fit(&s, ModelKind::CookTorrance, &c).unwrap();
    assert!(!r.converged);
    assert_eq!(r.trace.last().unwrap()[1], r.error.metric_rmse);
}

/// Nelder–Mead stops on the spread of its simplex's errors as a share of
/// its start's error, so a large table converges: on the 1M-row RGB
/// Cook–Torrance table of `error_vs_time` (SSE ≈ 8 × 10³) an absolute spread
/// of 10⁻¹² is below the rounding of the error, and the search ran to its
/// iteration limit (225 iterations, not converged). It must converge, to
/// the minimum that the default search (Brent) finds.
#[test]
fn nelder_mead_converges_on_a_table_of_a_million_rows() {
    let truth = Material::from_args(
        "cook-torrance",
        "rho_d=0.1:0.2:0.35,rho_s=0.5,m=0.15,f0=0.05",
    )
    .unwrap();
    let s = synthesize(
        &truth,
        &SynthConfig {
            samples: 1_000_000,
            noise: crate::fit::synth::Noise {
                multiplicative: 0.01,
                ..Default::default()
            },
            ..Default::default()
        },
    )
    .unwrap();
    let simplex = FitConfig {
        solver: crate::fit::SolverKind::NelderMead,
        ..FitConfig::default()
    };
    let nm = crate::fit::fit(&s, ModelKind::CookTorrance, &simplex).unwrap();
    let brent = crate::fit::fit(&s, ModelKind::CookTorrance, &FitConfig::default()).unwrap();
    assert!(nm.converged, "{} iterations", nm.iterations);
    let (a, b) = (nm.error.metric_rmse, brent.error.metric_rmse);
    assert!((a - b).abs() <= 1e-9 * b, "Nelder–Mead {a}, Brent {b}");
}

/// A two-coordinate shape (glTF's roughness and metallic, the base colour
/// fixed) whose minimum lies on a bound or just inside one is located
/// there: by the search alone (no polish; a bound's end is settled by one
/// point inside it) and by the search and polish (the search on this whole
/// table locates its basin, the polish the rest). The search alone is held
/// to 10⁻⁴: its coordinate cycles stop at their limit along the valley
/// (1.6·10⁻⁵ off at metallic = 0.004), while a settle that took the end
/// wrongly lands 5·10⁻³ off at 0.995.
#[test]
fn a_shape_on_or_near_its_bound_is_located_there() {
    let fixed = Fixed::parse(
        "rho_d=0,rho_s=1,base_color=0.6",
        &[ModelKind::Gltf.params()],
    )
    .unwrap();
    for metallic in [1.0, 0.995, 0.0, 0.004] {
        let args = format!("base_color=0.6,roughness=0.35,metallic={metallic}");
        let s = table(&Material::from_args("gltf", &args).unwrap(), 4_000, None);
        for (polish_iters, tol) in [(0, 1e-4), (100, 1e-8)] {
            let c = FitConfig {
                fixed: fixed.clone(),
                polish_iters,
                ..FitConfig::default()
            };
            let r = crate::fit::fit(&s, ModelKind::Gltf, &c).unwrap();
            let m = num(&r.params["metallic"])[0];
            let rough = num(&r.params["roughness"])[0];
            let ctx = format!("{args}, polish_iters {polish_iters}");
            assert!((m - metallic).abs() <= tol, "{ctx}: metallic {m}");
            assert!(
                (rough - 0.35).abs() <= tol * 0.35,
                "{ctx}: roughness {rough}"
            );
        }
    }
}

#[test]
fn two_lobes_of_different_sharpness_are_both_recovered() {
    let lobe = |rd: f64, rs: f64, m: f64| {
        Material::CookTorrance(CookTorrance::new(rd.into(), rs.into(), m, 0.5.into()).unwrap())
    };
    let truth = Material::Sum(Sum::new(vec![lobe(0.2, 0.3, 0.05), lobe(0.0, 0.6, 0.4)]).unwrap());
    let s = synthesize(
        &truth,
        &SynthConfig {
            samples: 40_000,
            seed: 5,
            scheme: Scheme::Uniform,
            ..Default::default()
        },
    )
    .unwrap();
    let c = FitConfig {
        lobes: 2,
        fixed: Fixed::parse("f0=0.5", &[ModelKind::CookTorrance.params()]).unwrap(),
        ..FitConfig::default()
    };
    for solver in crate::fit::SolverKind::ALL {
        let r = crate::fit::fit(
            &s,
            ModelKind::CookTorrance,
            &FitConfig {
                solver,
                ..c.clone()
            },
        )
        .unwrap();
        let p = |k: &str| num(&r.params[k])[0];
        let ctx = format!("{solver}: {:?}", r.params);
        assert!((p("m") - 0.05).abs() < 1e-6 * 0.05, "{ctx}");
        assert!((p("m_2") - 0.4).abs() < 1e-6 * 0.4, "{ctx}");
        assert!((p("rho_s") - 0.3).abs() < 1e-8, "{ctx}");
        assert!((p("rho_s_2") - 0.6).abs() < 1e-8, "{ctx}");
        assert!((p("rho_d") - 0.2).abs() < 1e-8, "{ctx}");
        // the fitted material evaluates as the truth
        let w = glam::DVec3::new(0.3, 0.1, 0.95).normalize();
        let v = glam::DVec3::new(-0.2, 0.0, 0.98).normalize();
        let (a, b) = (
            r.material.eval_dir(550.0, w, v),
            truth.eval_dir(550.0, w, v),
        );
        assert!((a - b).abs() < 1e-6 * b, "{a} {b}");
    }
}

/// The bucketed sums and the search subsample against brute force.
mod problem_sums {
    use crate::bases::FitModel;
    use crate::fit::metric::Metric;
    use crate::fit::problem::*;
    use crate::fit::synth::{synthesize, SynthConfig};
    use crate::geometry::INV_PI;
    use crate::models::{CookTorrance, Phong};
    use crate::Material;
    use crate::SampleSet;

    fn table(m: &str, p: &str, n: usize) -> SampleSet {
        let truth = Material::from_args(m, p).unwrap();
        synthesize(
            &truth,
            &SynthConfig {
                samples: n,
                seed: 3,
                ..Default::default()
            },
        )
        .unwrap()
    }

    /// Brute-force Gram entries over every sample, in the table's order.
    /// Per channel: Σ w A², Σ w A y, Σ w A b0 over every pair, and the
    /// bounds Σ w, Σ w |y| that scale what the skipped pairs may hold.
    fn brute<M: FitModel>(pr: &Problem<'_, M>, shape: &[f64]) -> Vec<[f64; 5]> {
        let s = pr.samples;
        let p = M::prepare(&pr.opts, shape);
        (0..s.channels().len())
            .map(|c| {
                let mut g = [0.0; 5];
                for k in 0..s.len() {
                    let (wi, wv) = (s.pairs().wi(k), s.pairs().wv(k));
                    if !(wi.z > 0.0 && wv.z > 0.0) {
                        continue;
                    }
                    let [a, _] = M::lobe(&pr.opts, &M::geom(&pr.opts, wi, wv), &p);
                    let w = s.weight()[k];
                    g[0] += w * a * a;
                    g[1] += w * a * s.values(c)[k];
                    g[2] += w * a * INV_PI;
                    g[3] += w;
                    g[4] += w * s.values(c)[k].abs();
                }
                g
            })
            .collect()
    }

    fn check_against_brute<M: FitModel>(pr: &Problem<'_, M>, shape: &[f64]) {
        let p = [M::prepare(&pr.opts, shape)];
        let g = pr.grams(&p, &[shape]);
        // the lobe's scale: its parts at the peak of every model here
        // (ωi = ωv = n: the mirror direction and the half vector are n)
        let n = glam::DVec3::Z;
        let [a, b] = M::lobe(&pr.opts, &M::geom(&pr.opts, n, n), &p[0]);
        let scale = a.abs().max(b.abs());
        let skipped = (-NEGLIGIBLE).exp() * scale;
        for (c, b) in brute(pr, shape).iter().enumerate() {
            for (got, want, bound) in [
                (g[c].g[1][1], b[0], skipped * scale * b[3]),
                (g[c].r[1], b[1], skipped * b[4]),
                (g[c].g[0][1], b[2], skipped * INV_PI * b[3]),
            ] {
                // the skipped samples hold lobe values below e^−50 of the
                // lobe's scale; beyond what they may hold, a relative 1e-8
                // is far below any bucketing mistake
                assert!(
                    (got - want).abs() <= 1e-8 * want.abs() + bound,
                    "{shape:?}: {got} vs {want} (skipped pairs may hold {bound:e})"
                );
            }
        }
    }

    /// The L2 problem of a mirror Phong lobe with one lobe.
    fn mirror_phong_problem(s: &SampleSet) -> Problem<'_, Phong> {
        Problem::<Phong>::new(
            s,
            Metric::L2,
            crate::models::phong::PhongOptions {
                lobe: crate::models::Lobe::Mirror,
                norm: crate::models::Norm::Energy,
            },
            1,
        )
    }

    #[test]
    fn bucketed_sums_equal_brute_force_sums() {
        let s = table("phong", "rho_d=0.2,rho_s=0.6,f=300", 20_000);
        let pr = mirror_phong_problem(&s);
        for f in [1.0, 30.0, 300.0, 1e4, 1e6] {
            check_against_brute(&pr, &[f]);
            // the skipped samples really are negligible there
            let end = pr.active_end(&[&[f]]);
            let p = Phong::prepare(&pr.opts, &[f]);
            for k in end..pr.len() {
                let [a, _] = <Phong as FitModel>::lobe(&pr.opts, &pr.geo[k], &p);
                assert!(a <= (-NEGLIGIBLE).exp() * p_scale(f), "{f} {k} {a}");
            }
        }
        let s = table("cook-torrance", "rho_d=0.2,rho_s=0.6,m=0.05,f0=0.1", 20_000);
        let fixed = crate::bases::Fixed::none();
        let pr =
            Problem::<CookTorrance>::new(&s, Metric::L2, CookTorrance::options(&fixed).unwrap(), 1);
        for m in [1e-3, 0.01, 0.05, 0.3, 1.5] {
            check_against_brute(&pr, &[m]);
        }
    }

    /// The lobe parts come from buffers a thread's pool lends again with
    /// what the last user wrote: a Gram sum must not depend on what was
    /// evaluated before it, over longer or shorter ranges of rows (the
    /// active rows of a broad and of a sharp lobe), nor on a table too
    /// small for chunks (one range) or large enough for them.
    #[test]
    fn gram_sums_do_not_depend_on_earlier_evaluations() {
        for n in [5_000, 80_000] {
            let s = table("phong", "rho_d=0.2,rho_s=0.6,f=300", n);
            let pr = mirror_phong_problem(&s);
            let at = |f: f64| {
                let g = pr.grams(&[Phong::prepare(&pr.opts, &[f])], &[&[f]]);
                g.iter().map(|g| (g.g, g.r)).collect::<Vec<_>>()
            };
            let first = at(30.0);
            for f in [1e6, 1.0, 3e3] {
                assert_ne!(pr.active_end(&[&[f]]), pr.active_end(&[&[30.0]]));
                at(f);
                assert_eq!(at(30.0), first, "{n} rows, after f = {f}");
            }
        }
    }

    #[test]
    fn tail_sums_give_diffuse_residuals_without_cancellation() {
        // Noiseless Lambert: at the true ρd every tail residual is rounding
        // only, and the uncentred form ρd²Σb0² − 2ρdΣb0y + Σy² would leave
        // 10⁻¹⁶·Σy² of cancellation error in their sum.
        let s = table("lambert", "rho_d=0.3", 20_000);
        let pr = mirror_phong_problem(&s);
        let shape: &[f64] = &[1e4];
        let tail = pr.tail_from(&[shape]).unwrap();
        let (end, sums, reference) = (tail.end, tail.sums, tail.reference);
        assert!(end < pr.len() / 2, "the test needs a long tail ({end})");
        let w = pr.weights(0);
        let yy: f64 = (end..pr.len()).map(|k| w[k] * pr.y[0][k].powi(2)).sum();
        for rd in [0.3, 0.3 + 1e-9, 0.3 - 1e-6, 0.31] {
            let want: f64 = (end..pr.len())
                .map(|k| w[k] * (rd * pr.b0(k) - pr.y[0][k]).powi(2))
                .sum();
            let t = sums[0];
            let d = rd - reference[0];
            let got = d * d * t[0] - 2.0 * d * t[1] + t[2];
            // each residual itself carries rounding of ε·y, so the direct sum
            // is only good to about 2ε·√(Σr²·Σy²)
            let rounding = 4.0 * f64::EPSILON * (want * yy).sqrt();
            assert!(
                (got - want).abs() <= 1e-12 * want + rounding + 1e-28 * yy,
                "ρd = {rd}: {got:e} vs {want:e} (Σy² = {yy:e})"
            );
        }
    }

    /// The tail sums from every bucket boundary, for every channel, equal
    /// the plain sums over the rows from it on: an RGB table of 60 000 rows
    /// (chunks of the set-up's pass straddle the buckets), uneven weights.
    #[test]
    fn tail_sums_match_plain_sums_at_every_boundary() {
        let full = table(
            "cook-torrance",
            "rho_d=0.1:0.2:0.3,rho_s=0.5:0.4:0.3,m=0.2,f0=0.1",
            60_000,
        );
        let idx: Vec<usize> = (0..full.len()).collect();
        let scale: Vec<f64> = idx.iter().map(|k| 0.25 * (k % 7) as f64).collect();
        let s = full.select_weighted(&idx, &scale);
        let fixed = crate::bases::Fixed::none();
        let opts = CookTorrance::options(&fixed).unwrap();
        let pr = Problem::<CookTorrance>::new(&s, Metric::L2, opts, 1);
        let (starts, tail) = pr.tails();
        let (sums, reference) = (&tail.sums, &tail.reference);
        let n = pr.len();
        let mut checked = 0;
        for (b, &from) in starts.iter().enumerate() {
            for c in 0..3 {
                let w = pr.weights(c);
                // the sums and the sums of the terms' magnitudes (the
                // middle one cancels: its rounding scales with the latter)
                let (mut want, mut size) = ([0.0f64; 3], [0.0f64; 3]);
                for k in from..n {
                    let u = pr.y[c][k] - reference[c] * pr.b0(k);
                    let t = [
                        w[k] * pr.b0(k) * pr.b0(k),
                        w[k] * pr.b0(k) * u,
                        w[k] * u * u,
                    ];
                    for i in 0..3 {
                        want[i] += t[i];
                        size[i] += t[i].abs();
                    }
                }
                for i in 0..3 {
                    let g = sums[b][c][i];
                    assert!(
                        // (the bound of a recursive sum of n terms, n·ε·Σ|t|)
                        (g - want[i]).abs() <= n as f64 * f64::EPSILON * size[i],
                        "boundary {b} (row {from}), channel {c}, sum {i}: {g:e} vs {:e}",
                        want[i]
                    );
                }
            }
            checked += usize::from(from > 0 && from < n);
        }
        assert!(
            checked > 10,
            "the table must spread over many buckets ({checked})"
        );
    }

    fn p_scale(f: f64) -> f64 {
        (f + 2.0) / (2.0 * std::f64::consts::PI)
    }

    #[test]
    fn subsample_keeps_the_sharp_lobe_and_reweights_the_rest() {
        let s = table("phong", "rho_d=0.2,rho_s=0.6,f=300", 30_000);
        let opts = crate::models::phong::PhongOptions {
            lobe: crate::models::Lobe::Mirror,
            norm: crate::models::Norm::Energy,
        };
        let pr = Problem::<Phong>::new(&s, Metric::L2, opts, 1);
        let sub = pr.subsample(1e3, 7);
        // every sample a lobe with f = 10³ reaches is kept with weight 1
        let keep = pr.active_end(&[&[1e3]]);
        assert_eq!(sub.active_end(&[&[1e3]]), keep);
        assert!(sub.wt[..keep].iter().all(|&w| w == 1.0));
        // the others: every 7th, weight 7, so Σ w is estimated without bias
        let rest = pr.len() - keep;
        assert_eq!(sub.len() - keep, rest.div_ceil(7));
        assert!(sub.wt[keep..].iter().all(|&w| w == 7.0));
        let ratio = sub.weight_sum() / pr.weight_sum();
        assert!((ratio - 1.0).abs() < 1e-3, "{ratio}");
    }

    #[test]
    fn buckets_are_monotone_and_conservative() {
        let mut last = 0;
        for e in -20..10 {
            let b = bucket_of(10f64.powi(e));
            assert!(b >= last);
            last = b;
        }
        assert_eq!(bucket_of(0.0), 0);
        assert_eq!(bucket_of(f64::INFINITY), BUCKETS + 1);
        // the ends, which the branch-free form reaches by selects
        assert_eq!(bucket_of(f64::NAN), BUCKETS + 1);
        assert_eq!(bucket_of(-1.0), 0);
        assert_eq!(bucket_of(f64::MIN_POSITIVE / 8.0), 0);
        assert_eq!(bucket_of(1e300), BUCKETS);
        assert_eq!(bucket_of(f64::MAX), BUCKETS);
        // a bucket counted inactive at sharpness s holds only reach > 50/s
        for s in [1.0, 10.0, 1e3, 1e6, 1e8] {
            let b = first_inactive_bucket(s);
            if b <= BUCKETS {
                assert!(bucket_floor(b) * s > NEGLIGIBLE);
            }
        }
        assert_eq!(first_inactive_bucket(0.0), BUCKETS + 1);
    }

    #[test]
    fn every_reach_lies_within_its_bucket() {
        // reach values spread over the whole span and beyond, with the
        // boundaries themselves and their neighbours
        let mut reaches: Vec<f64> = (0..20_000)
            .map(|i| 10f64.powf(-16.0 + 23.0 * f64::from(i) / 20_000.0))
            .collect();
        for b in 1..=BUCKETS {
            let f = bucket_floor(b);
            reaches.extend([f, f * (1.0 + 1e-15), f * (1.0 - 1e-15)]);
        }
        for r in reaches {
            let b = bucket_of(r);
            if b == 0 {
                assert!(r < bucket_floor(1), "{r}");
                continue;
            }
            assert!(b <= BUCKETS, "{r}");
            assert!(bucket_floor(b) <= r, "{r} below the floor of bucket {b}");
            if b < BUCKETS {
                assert!(r < bucket_floor(b + 1), "{r} at or above bucket {}", b + 1);
            }
        }
        // the span: the first floor below 1e-14, the last above 1e5
        assert!(bucket_floor(1) < 1e-14 && bucket_floor(BUCKETS) > 1e5);
    }

    /// The lobe support (weighted samples at ≥ 10⁻³ of the lobe's peak)
    /// against a count over every active sample, from a lobe so sharp that
    /// a few samples hold it to one wide enough that the count saturates.
    #[test]
    fn lobe_support_equals_a_plain_count() {
        let s = table("phong", "rho_d=0.2,rho_s=0.6,f=300", 40_000);
        // every third sample unweighted: they must not count
        let idx: Vec<usize> = (0..s.len()).collect();
        let scale: Vec<f64> = idx
            .iter()
            .map(|k| if k % 3 == 0 { 0.0 } else { 1.0 })
            .collect();
        let s = s.select_weighted(&idx, &scale);
        let pr = mirror_phong_problem(&s);
        let mut seen_small = false;
        for f in [1.0, 100.0, 1e4, 1e5, 1e6, 1e7] {
            let x = Solution {
                rho_d: vec![0.2],
                rho_s: vec![vec![0.6]],
                shape: vec![vec![f]],
                mix: vec![0.0],
                sse: 0.0,
            };
            let end = pr.active_end(&[&[f]]);
            let p = Phong::prepare(&pr.opts, &[f]);
            let a: Vec<f64> = (0..end)
                .map(|k| <Phong as FitModel>::lobe(&pr.opts, &pr.geo[k], &p)[0].abs())
                .collect();
            let peak = a.iter().fold(0.0f64, |m, &v| m.max(v));
            let count = (0..end)
                .filter(|&k| pr.wt[k] > 0.0 && a[k] >= 1e-3 * peak)
                .count();
            seen_small |= count < SUPPORT_CAP;
            assert_eq!(pr.lobe_support(&x), vec![count.min(SUPPORT_CAP)], "f = {f}");
        }
        assert!(seen_small, "no case counted fewer than the cap");
    }
}

/// The polish's pass sums (`src/fit/polish.rs`), held to the models here so
/// that `src/fit/` names none.
#[cfg(test)]
mod polish_sums {
    use crate::fit::metric::Metric;
    use crate::fit::polish::{accumulate_all, Free};
    use crate::fit::problem::{Problem, Solution};
    use crate::fit::synth::{synthesize, SynthConfig};
    use crate::fit::FitConfig;
    use crate::models::phong::PhongOptions;
    use crate::models::{Lobe, Material, Norm, Phong};

    /// The polish's stage holds `MAX_SHAPES` shape coordinates per lobe:
    /// no model's table may have more shape parameters.
    #[test]
    fn every_model_has_at_most_max_shapes() {
        for kind in crate::models::ModelKind::ALL {
            let n = crate::bases::shape_specs(kind.params()).len();
            assert!(
                n <= crate::fit::problem::MAX_SHAPES,
                "{}: {n} shape parameters",
                kind.name()
            );
        }
    }

    /// Mirror Phong with the energy normalisation.
    fn mirror_phong() -> PhongOptions {
        PhongOptions {
            lobe: Lobe::Mirror,
            norm: Norm::Energy,
        }
    }

    /// Every parameter of a one-channel Phong fit free.
    fn phong_free() -> Free {
        Free {
            rho_d: vec![true],
            rho_s: vec![vec![true]],
            space: crate::fit::solve::shape_space::<Phong>(&FitConfig::default(), 1).unwrap(),
            mix: false,
        }
    }

    /// A one-channel Phong point.
    fn phong_at(rho_d: f64, rho_s: f64, f: f64) -> Solution {
        Solution {
            rho_d: vec![rho_d],
            rho_s: vec![vec![rho_s]],
            shape: vec![vec![f]],
            mix: vec![0.0],
            sse: 0.0,
        }
    }

    /// `samples` rows of Phong ρd = 0.3, ρs = 0.5, f = 40 with
    /// multiplicative noise `noise`.
    fn noisy_phong(samples: usize, seed: u64, noise: f64) -> crate::SampleSet {
        let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=40").unwrap();
        let config = SynthConfig {
            samples,
            seed,
            noise: crate::fit::synth::Noise {
                multiplicative: noise,
                ..Default::default()
            },
            ..Default::default()
        };
        synthesize(&truth, &config).unwrap()
    }

    /// A polish of up to 50 steps ending in its covariance pass.
    fn covariance_run() -> crate::fit::polish::Run<'static, 'static, Phong> {
        crate::fit::polish::Run {
            max_iter: 50,
            covariance: true,
            screen: None,
        }
    }

    /// A row of weight 0 is left out whatever its values: with a lobe value
    /// there that overflows to ∞, every sum of a pass (and of the
    /// covariance pass) is finite and equal, bit for bit, to the sums with
    /// that row's lobe finite.
    #[test]
    fn rows_of_weight_zero_cannot_poison_the_sums() {
        let truth = Material::from_args("phong", "rho_d=0.2,rho_s=0.6,f=30").unwrap();
        let config = SynthConfig {
            samples: 5000,
            seed: 3,
            ..Default::default()
        };
        let s = synthesize(&truth, &config).unwrap();
        let opts = mirror_phong();
        let mut good = Problem::<Phong>::new(&s, Metric::L2, opts, 1);
        // the first row is the sharpest, so every pass visits it
        good.wt[0] = 0.0;
        let mut bad = good.clone();
        bad.geo[0] = 800.0; // ln cos α: c^f = e^24000 = ∞
        let free = phong_free();
        let x = phong_at(0.2, 0.6, 30.0);
        for cov in [false, true] {
            let a = accumulate_all(&good, Metric::L2, &x, &free, cov);
            let b = accumulate_all(&bad, Metric::L2, &x, &free, cov);
            assert!(b.sse.is_finite() && b.jtj.iter().all(|v| v.is_finite()));
            assert_eq!(a.sse.to_bits(), b.sse.to_bits());
            assert_eq!(a.jtj, b.jtj);
            assert_eq!(a.jtr, b.jtr);
            if cov {
                let (sa, sb) = (a.cov.unwrap(), b.cov.unwrap());
                assert_eq!(sa.ba, sb.ba);
                assert_eq!(sa.bb, sb.bb);
                assert_eq!(sa.reg, sb.reg);
                assert_eq!(sa.errors, sb.errors);
            }
        }
    }

    /// A polish's final sums — the error measures and JᵀWJ behind the
    /// standard errors — are those of a covariance pass at the point it
    /// returns, also where its last step's verifying pass served as that pass
    /// (a start next to the minimum: two passes, not three) and where a step
    /// was taken after it (a start far from the minimum). Phong on a noisy
    /// table, under a linear and a non-linear metric.
    #[test]
    fn polish_final_sums_are_those_of_its_final_point() {
        use crate::fit::polish::polish;
        let s = noisy_phong(20_000, 5, 0.02);
        let opts = mirror_phong();
        let free = phong_free();
        let run = covariance_run();
        for metric in [Metric::L2, Metric::Log] {
            let pr = Problem::<Phong>::new(&s, metric, opts, 1);
            let best = polish(&pr, metric, phong_at(0.25, 0.6, 30.0), &free, &run);
            let (rd, rs, f) = (best.x.rho_d[0], best.x.rho_s[0][0], best.x.shape[0][0]);
            for (start, near) in [
                (phong_at(0.25, 0.6, 30.0), false),
                (
                    phong_at(rd * (1.0 + 2e-5), rs * (1.0 - 2e-5), f * (1.0 + 2e-5)),
                    true,
                ),
            ] {
                let p = polish(&pr, metric, start, &free, &run);
                assert!(p.converged, "{metric:?}");
                if near {
                    assert_eq!(p.passes, 2, "{metric:?}: one step, its pass the last");
                }
                let fresh = accumulate_all(&pr, metric, &p.x, &free, true);
                let want = pr.errors(metric, &p.x);
                let got = p.errors.expect("the polish ran with its covariance");
                for (name, g, w) in [
                    ("metric_rmse", got.metric_rmse, want.metric_rmse),
                    ("rmse", got.rmse, want.rmse),
                    ("max_abs", got.max_abs, want.max_abs),
                ] {
                    assert!(
                        (g - w).abs() <= 1e-12 * w,
                        "{metric:?} {name}: {g:e} vs {w:e}"
                    );
                }
                let scale = fresh.jtj.abs().max();
                assert!(
                    (&p.jtj - &fresh.jtj).abs().max() <= 1e-12 * scale,
                    "{metric:?}: JᵀWJ of the polish {} vs at its point {}",
                    p.jtj,
                    fresh.jtj
                );
            }
        }
    }

    /// The sums of a pass — JᵀWJ, JᵀWr, Σ w m² and the covariance pass's
    /// Bₐ, B_b and noise-model moments — against a plain loop over every row
    /// with the lobe evaluated everywhere (the pass evaluates it only where
    /// it reaches and sums the other rows' diffuse entry alone). Phong on a
    /// noisy table with uneven weights and zeros, under l2 and log, at a
    /// sharp and a wide lobe.
    #[test]
    fn pass_sums_equal_a_plain_loop_over_every_row() {
        use crate::bases::FitModel;
        let full = noisy_phong(7000, 17, 0.03);
        let idx: Vec<usize> = (0..full.len()).collect();
        let scale: Vec<f64> = idx.iter().map(|k| 0.5 * (k % 4) as f64).collect();
        let s = full.select_weighted(&idx, &scale);
        let free = phong_free();
        for metric in [Metric::L2, Metric::Log] {
            let pr = Problem::<Phong>::new(&s, metric, mirror_phong(), 1);
            for f in [2000.0, 8.0] {
                let x = phong_at(0.28, 0.55, f);
                assert!(
                    pr.active_end(&[&[f]]) < pr.len(),
                    "f = {f}: some rows must be out of the lobe's reach"
                );
                // the plain loop
                let mut jtj = [[0.0; 3]; 3];
                let mut jtr = [0.0; 3];
                let (mut ba, mut bb) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
                let (mut sse, mut reg0, mut reg1) = (0.0, 0.0, 0.0);
                for k in 0..pr.len() {
                    let w = pr.wt[k];
                    if w == 0.0 {
                        continue;
                    }
                    let b0 = pr.b0(k);
                    let mut g = [[0.0; 2]; 3];
                    let [a, _] = if b0 > 0.0 {
                        <Phong as FitModel>::lobe_grad(&pr.opts, &pr.geo[k], &[f], &mut g)
                    } else {
                        [0.0, 0.0]
                    };
                    let r = x.rho_d[0] * b0 + x.rho_s[0][0] * a;
                    let ci = if pr.cos_i.is_empty() {
                        1.0
                    } else {
                        pr.cos_i[k]
                    };
                    let m = metric.residual(r, pr.y[0][k], ci, pr.floor);
                    let d = metric.residual_derivative(r, pr.y[0][k], ci, pr.floor);
                    let j = [b0 * d, a * d, x.rho_s[0][0] * g[0][0] * d];
                    sse += w * m * m;
                    if d != 0.0 {
                        reg0 += w;
                        reg1 += w * m * m / (d * d);
                    }
                    for p in 0..3 {
                        jtr[p] += w * j[p] * m;
                        for q in 0..3 {
                            jtj[p][q] += w * j[p] * j[q];
                            ba[p][q] += w * w * d * d * j[p] * j[q];
                            bb[p][q] += w * w * d * d * r * r * j[p] * j[q];
                        }
                    }
                }
                let close = |what: &str, got: f64, want: f64, scale: f64| {
                    assert!(
                        (got - want).abs() <= 1e-11 * scale,
                        "{metric:?} f = {f} {what}: {got:e} from the pass, {want:e} from the loop"
                    );
                };
                for cov in [false, true] {
                    let pass = accumulate_all(&pr, metric, &x, &free, cov);
                    close("Σ w m²", pass.sse, sse, sse);
                    let top = jtj.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
                    let rhs = jtr.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    for p in 0..3 {
                        close("Jᵀr", pass.jtr[p], jtr[p], rhs);
                        for q in 0..3 {
                            close("JᵀJ", pass.jtj[(p, q)], jtj[p][q], top);
                        }
                    }
                    let Some(c) = pass.cov else { continue };
                    let (ta, tb) = (
                        ba.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs())),
                        bb.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs())),
                    );
                    for p in 0..3 {
                        for q in 0..3 {
                            close("Bₐ", c.ba[(p, q)], ba[p][q], ta);
                            close("B_b", c.bb[(p, q)], bb[p][q], tb);
                        }
                    }
                    close("Σ w", c.reg[0], reg0, reg0);
                    close("Σ w m²/d²", c.reg[1], reg1, reg1);
                }
            }
        }
    }

    /// The covariance pass takes the rows no lobe reaches from the tail's
    /// sums (`CovTail`); visiting them one by one instead (the problem
    /// without its tail sums) gives every sum of the pass — JᵀWJ, JᵀWr,
    /// Σ w m², Bₐ, B_b, the six noise-model moments and the error sums and
    /// largest error — to rounding. Phong on a noisy table with uneven
    /// weights and zeros and an outlier out of the lobe's reach, under each
    /// linear metric, at a sharp and a wide lobe and at a point whose
    /// diffuse misses the table.
    #[test]
    fn covariance_pass_from_the_tail_sums_equals_one_row_by_row() {
        let table = noisy_phong(9000, 31, 0.05);
        // an outlier where the mirror cosine is below 0.1, out of every
        // lobe's reach here, holds the largest error
        let p = table.pairs();
        let far = (1..table.len())
            .find(|&k| {
                k % 4 != 0
                    && -p.wi_x[k] * p.wv_x[k] - p.wi_y[k] * p.wv_y[k] + p.wi_z[k] * p.wv_z[k] < 0.1
            })
            .expect("a row far from the mirror direction");
        let mut values = table.all_values().to_vec();
        values[0][far] = 50.0;
        let full = table.with_values(values).unwrap();
        let idx: Vec<usize> = (0..full.len()).collect();
        let scale: Vec<f64> = idx.iter().map(|k| 0.5 * (k % 4) as f64).collect();
        let s = full.select_weighted(&idx, &scale);
        let free = phong_free();
        for metric in [Metric::L2, Metric::Cosine, Metric::Relative] {
            let pr = Problem::<Phong>::new(&s, metric, mirror_phong(), 1);
            let rows = pr.clone().without_tail();
            for (rho_d, rho_s, f) in [(0.31, 0.45, 2200.0), (0.31, 0.45, 8.8), (2.0, 0.5, 40.0)] {
                let x = phong_at(rho_d, rho_s, f);
                assert!(
                    pr.active_end(&[&[f]]) < pr.len(),
                    "f = {f}: some rows must be out of the lobe's reach"
                );
                let got = accumulate_all(&pr, metric, &x, &free, true);
                let want = accumulate_all(&rows, metric, &x, &free, true);
                let close = |what: &str, g: &[f64], w: &[f64]| {
                    let scale = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    assert!(scale > 0.0, "{metric:?} f = {f} {what}: all 0");
                    for (i, (a, b)) in g.iter().zip(w).enumerate() {
                        assert!(
                            (a - b).abs() <= 1e-11 * scale,
                            "{metric:?} f = {f} {what}[{i}]: {a:e} from the tail sums, \
                             {b:e} row by row"
                        );
                    }
                };
                close("Σ w m²", &[got.sse], &[want.sse]);
                close("JᵀWJ", got.jtj.as_slice(), want.jtj.as_slice());
                close("JᵀWr", got.jtr.as_slice(), want.jtr.as_slice());
                let (g, w) = (got.cov.expect("covariance"), want.cov.expect("covariance"));
                close("Bₐ", g.ba.as_slice(), w.ba.as_slice());
                close("B_b", g.bb.as_slice(), w.bb.as_slice());
                for i in 0..6 {
                    if i == 5 {
                        // every row's R > 0: none adds to the last moment
                        assert_eq!((g.reg[5], w.reg[5]), (0.0, 0.0), "{metric:?}");
                    } else {
                        close(&format!("moment {i}"), &[g.reg[i]], &[w.reg[i]]);
                    }
                }
                for i in 0..5 {
                    close(&format!("error sum {i}"), &[g.errors[i]], &[w.errors[i]]);
                }
            }
        }
    }

    /// The tail sums are computed at the first lobe asked for, from an
    /// octave below its reach: a lobe sharper than that, asked for next,
    /// gets the first row they cover (beyond its reach, so its pass visits
    /// the rows in between as diffuse only), and its passes equal those row
    /// by row; a fresh problem asked for the sharp lobe first ends its
    /// tail at the lobe's reach.
    #[test]
    fn tail_first_computed_for_a_wide_lobe_serves_a_sharp_one() {
        let s = noisy_phong(9000, 37, 0.05);
        let free = phong_free();
        let (wide, sharp) = (4.0, 3000.0);
        let pr = Problem::<Phong>::new(&s, Metric::L2, mirror_phong(), 1);
        let first = pr
            .tail_from(&[&[wide]])
            .expect("a linear metric's tail")
            .end;
        assert_eq!(first, pr.active_end(&[&[wide]]));
        let end = pr.tail_from(&[&[sharp]]).expect("the same tail").end;
        let reach = pr.active_end(&[&[sharp]]);
        assert!(
            reach < end && end < first,
            "the sums start between the sharp lobe's reach and the wide one's: \
             {reach} < {end} < {first}"
        );
        let fresh = Problem::<Phong>::new(&s, Metric::L2, mirror_phong(), 1);
        assert_eq!(fresh.tail_from(&[&[sharp]]).map(|t| t.end), Some(reach));
        let rows = pr.clone().without_tail();
        for cov in [false, true] {
            let x = phong_at(0.3, 0.5, sharp);
            let got = accumulate_all(&pr, Metric::L2, &x, &free, cov);
            let want = accumulate_all(&rows, Metric::L2, &x, &free, cov);
            let scale = want.jtj.amax().max(want.sse);
            assert!(scale > 0.0);
            for (a, b) in got
                .jtj
                .iter()
                .chain(got.jtr.iter())
                .zip(want.jtj.iter().chain(want.jtr.iter()))
                .chain(std::iter::once((&got.sse, &want.sse)))
            {
                assert!(
                    (a - b).abs() <= 1e-11 * scale,
                    "cov = {cov}: {a:e} from the tail sums, {b:e} row by row"
                );
            }
        }
    }

    /// The covariance pass counts each lobe's support as
    /// [`Problem::lobe_support`] does (which the test above holds to a plain
    /// count), from a lobe a few samples hold to one wide enough that the
    /// count saturates.
    #[test]
    fn covariance_pass_counts_the_lobe_support() {
        let truth = Material::from_args("phong", "rho_d=0.2,rho_s=0.6,f=300").unwrap();
        let config = SynthConfig {
            samples: 30_000,
            seed: 23,
            ..Default::default()
        };
        let full = synthesize(&truth, &config).unwrap();
        let idx: Vec<usize> = (0..full.len()).collect();
        let scale: Vec<f64> = idx
            .iter()
            .map(|k| if k % 3 == 0 { 0.0 } else { 1.0 })
            .collect();
        let s = full.select_weighted(&idx, &scale);
        let pr = Problem::<Phong>::new(&s, Metric::L2, mirror_phong(), 1);
        let free = phong_free();
        let mut counts = Vec::new();
        for f in [1.0, 100.0, 1e4, 1e6, 1e7] {
            let x = phong_at(0.2, 0.6, f);
            let pass = accumulate_all(&pr, Metric::L2, &x, &free, true);
            let got: Vec<usize> = pass
                .cov
                .expect("a covariance pass")
                .support
                .iter()
                .map(crate::fit::problem::Largest::support)
                .collect();
            let want = pr.lobe_support(&x);
            assert_eq!(got, want, "f = {f}");
            counts.push(want[0]);
        }
        assert!(
            counts.iter().any(|&n| n < crate::fit::problem::SUPPORT_CAP),
            "no case counted fewer than the cap: {counts:?}"
        );
    }

    /// Under a linear metric the probe judges a start by its shapes: with
    /// the shape at the table's optimum and coefficients off by 10⁻³ (a
    /// subsample's), it promises almost nothing beyond the coefficients'
    /// part, and the polish takes one step to the optimum, its verifying
    /// pass the covariance pass — two passes. Under `log` the promise is
    /// the whole step's.
    #[test]
    fn a_start_off_in_its_coefficients_alone_is_one_step_away() {
        use crate::fit::polish::{polish, Probe};
        let s = noisy_phong(20_000, 29, 0.02);
        let free = phong_free();
        let run = covariance_run();
        for metric in [Metric::L2, Metric::Log] {
            let pr = Problem::<Phong>::new(&s, metric, mirror_phong(), 1);
            let best = polish(&pr, metric, phong_at(0.25, 0.6, 30.0), &free, &run);
            let (rd, rs, f) = (best.x.rho_d[0], best.x.rho_s[0][0], best.x.shape[0][0]);
            let start = phong_at(rd * (1.0 + 1e-3), rs * (1.0 - 1e-3), f);
            let whole = {
                let far = Probe::new(&pr, metric, &phong_at(0.25, 0.6, 30.0), &free);
                far.gain()
            };
            let gain = Probe::new(&pr, metric, &start, &free).gain();
            if metric.is_linear() {
                assert!(
                    gain < 1e-10,
                    "{metric:?}: promised {gain:e} beyond the coefficients"
                );
                let p = polish(&pr, metric, start, &free, &run);
                assert_eq!(p.passes, 2, "{metric:?}: one step, its pass the last");
                for (g, w) in [
                    (p.x.rho_d[0], rd),
                    (p.x.rho_s[0][0], rs),
                    (p.x.shape[0][0], f),
                ] {
                    assert!((g - w).abs() <= 1e-7 * w, "{metric:?}: {g} vs {w}");
                }
            } else {
                assert!(gain > 1e-8, "{metric:?}: the whole step promises {gain:e}");
            }
            assert!(whole > 1e-4, "{metric:?}: a far start promises {whole:e}");
        }
    }

    /// The covariance pass's error sums give the error measures of the
    /// separate error pass ([`Problem::errors`]) at the same point, for
    /// every metric: on an RGB table with a mix (Cook–Torrance's F0), uneven
    /// weights with zeros among them, and a point off the table's optimum.
    #[test]
    fn covariance_pass_errors_equal_the_error_pass() {
        use crate::bases::{FitModel, Fixed};
        use crate::models::CookTorrance;
        let truth = Material::from_args(
            "cook-torrance",
            "rho_d=0.1:0.2:0.3,rho_s=0.5:0.4:0.3,m=0.2,f0=0.1",
        )
        .unwrap();
        let config = SynthConfig {
            samples: 6000,
            seed: 11,
            ..Default::default()
        };
        let full = synthesize(&truth, &config).unwrap();
        // every row, weights 0, 0.5, …, 2 in turn
        let idx: Vec<usize> = (0..full.len()).collect();
        let scale: Vec<f64> = idx.iter().map(|k| 0.5 * (k % 5) as f64).collect();
        let s = full.select_weighted(&idx, &scale);
        let opts = CookTorrance::options(&Fixed::default()).unwrap();
        let space =
            crate::fit::solve::shape_space::<CookTorrance>(&FitConfig::default(), 1).unwrap();
        let free = Free {
            rho_d: vec![true; 3],
            rho_s: vec![vec![true; 3]],
            space,
            mix: true,
        };
        let x = Solution {
            rho_d: vec![0.12, 0.18, 0.33],
            rho_s: vec![vec![0.45, 0.5, 0.2]],
            shape: vec![vec![0.27]],
            mix: vec![0.06; 3],
            sse: 0.0,
        };
        for metric in [Metric::L2, Metric::Cosine, Metric::Log, Metric::Relative] {
            let pr = Problem::<CookTorrance>::new(&s, metric, opts, 1);
            let pass = accumulate_all(&pr, metric, &x, &free, true);
            let got = crate::fit::FitErrors::from_sums(pass.cov.unwrap().errors);
            let want = pr.errors(metric, &x);
            for (name, g, w) in [
                ("metric_rmse", got.metric_rmse, want.metric_rmse),
                ("rmse", got.rmse, want.rmse),
                ("relative_rmse", got.relative_rmse, want.relative_rmse),
                ("max_abs", got.max_abs, want.max_abs),
            ] {
                assert!(w > 0.0, "{metric:?} {name}: the point must miss the table");
                assert!(
                    (g - w).abs() <= 1e-12 * w,
                    "{metric:?} {name}: {g:e} from the covariance pass, {w:e} from the error pass"
                );
            }
        }
    }
}
