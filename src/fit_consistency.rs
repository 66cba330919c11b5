//! The tests that hold the single source of truth in place: for every model
//! and option combination the fitter's own prediction at its optimum equals
//! the fitted material's `eval`, and a noiseless round trip recovers the
//! parameters; a two-lobe table gives both lobes back; iteration limits show
//! as `converged = false`.

use crate::bases::{FitModel, Fixed};
use crate::fit::solve::fit_steps;
use crate::fit::synth::{synthesize, Scheme, SynthConfig};
use crate::fit::{FitConfig, Metric, ParamValue};
use crate::models::{CookTorrance, Lambert, Material, ModelKind, Phong, Sum};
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
