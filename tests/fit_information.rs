//! Tables that cannot decide a fit (issue: "no information, reported as
//! success") and tables whose numbers would overflow the fitter's sums: the
//! fit says `undetermined` for what the data cannot fix, reports no
//! standard error for it, is not `converged` when nothing was fitted, and
//! never prints a non-finite error measure.

use brdfkit::fit::{fit, synth, FitConfig, FitReport, Metric};
use brdfkit::models::ModelKind;
use brdfkit::spectrum::Channels;
use brdfkit::{Material, SampleSet};

fn uniform(truth: &str, model: &str, n: usize) -> SampleSet {
    synth::synthesize(
        &Material::from_args(model, truth).unwrap(),
        &synth::SynthConfig {
            samples: n,
            seed: 4,
            ..Default::default()
        },
    )
    .unwrap()
}

fn table(rows: &[[f64; 5]], weight: Option<Vec<f64>>) -> SampleSet {
    let col = |i: usize| rows.iter().map(|r| r[i]).collect::<Vec<_>>();
    SampleSet::new(
        col(0),
        col(1),
        col(2),
        col(3),
        Channels::Mono,
        vec![col(4)],
        weight,
    )
    .unwrap()
}

fn finite(r: &FitReport) {
    let e = r.error;
    for v in [e.metric_rmse, e.rmse, e.relative_rmse, e.max_abs] {
        assert!(v.is_finite(), "{e:?}");
    }
}

#[test]
fn all_zero_weights_are_an_error() {
    let s = uniform("rho_d=0.3,rho_s=0.5,f=20", "phong", 200);
    let s = s.select_weighted(&(0..s.len()).collect::<Vec<_>>(), &vec![0.0; s.len()]);
    let e = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap_err();
    assert!(e.to_string().contains("weight 0"), "{e}");
}

#[test]
fn grazing_only_samples_determine_nothing() {
    // every sample exactly on the horizon: R = 0 whatever the parameters
    let rows: Vec<[f64; 5]> = (0..50)
        .map(|k| [std::f64::consts::FRAC_PI_2, 0.1 * k as f64, 0.3, 1.0, 0.1])
        .collect();
    let s = table(&rows, None);
    for kind in ModelKind::ALL {
        let r = fit(&s, kind, &FitConfig::default()).unwrap();
        assert!(!r.converged, "{kind}: {:?}", r.notes);
        assert!(
            r.undetermined.contains(&"rho_d".to_string()),
            "{kind}: {:?}",
            r.undetermined
        );
        assert!(r.std_errors.is_empty(), "{kind}: {:?}", r.std_errors);
        assert!(
            r.notes.iter().any(|n| n.contains("nothing was fitted")),
            "{:?}",
            r.notes
        );
        finite(&r);
    }
    // the cosine metric with θi = π/2 everywhere likewise (cos θi = 0)
    let r = fit(
        &s,
        ModelKind::Lambert,
        &FitConfig {
            metric: Metric::Cosine,
            ..FitConfig::default()
        },
    )
    .unwrap();
    assert!(!r.converged);
    finite(&r);
}

#[test]
fn identical_rows_leave_the_lobe_undetermined() {
    let rows = vec![[0.4, 0.0, 0.4, std::f64::consts::PI, 0.8]; 100];
    let s = table(&rows, None);
    let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
    // one direction pair cannot separate ρd from ρs·lobe nor fix f
    for k in ["f", "rho_s"] {
        assert!(
            r.undetermined.iter().any(|u| u == k),
            "{k}: {:?} {:?}",
            r.undetermined,
            r.params
        );
        assert!(!r.std_errors.contains_key(k), "{k}: {:?}", r.std_errors);
    }
    finite(&r);
}

#[test]
fn a_lobe_on_two_samples_is_undetermined() {
    // Cook–Torrance with m = 10⁻³ sampled uniformly: a handful of samples
    // fall on the lobe, which cannot fix m and F0 (the case: F0
    // reported as 0.588 ± 0.004 against a truth of 0.04)
    let s = uniform("rho_d=0.3,rho_s=0.5,m=0.001,f0=0.04", "cook-torrance", 3000);
    let r = fit(&s, ModelKind::CookTorrance, &FitConfig::default()).unwrap();
    assert!(
        r.undetermined.iter().any(|u| u == "f0"),
        "{:?} {:?}",
        r.undetermined,
        r.notes
    );
    assert!(!r.std_errors.contains_key("f0"));
    // ρd is still determined
    assert!(r.std_errors.contains_key("rho_d"), "{:?}", r.std_errors);
}

#[test]
fn a_sharp_phong_lobe_no_sample_sees_is_undetermined() {
    // f = 10⁶ on 2000 uniform pairs: no sample on the lobe
    let s = uniform("rho_d=0.3,rho_s=0.5,f=1e6", "phong", 2000);
    let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
    assert!(
        r.undetermined.iter().any(|u| u == "f"),
        "{:?} {:?}",
        r.undetermined,
        r.params
    );
    assert!(
        !r.std_errors.contains_key("f"),
        "{:?} {:?} {:?}",
        r.std_errors,
        r.params,
        r.undetermined
    );
}

#[test]
fn huge_weights_and_values_give_finite_measures_or_a_clear_error() {
    let mut s = uniform("rho_d=0.3,rho_s=0.5,f=20", "phong", 500);
    // weights of 10³⁰⁸ overflow Σ w unless scaled
    s = s.select_weighted(&(0..s.len()).collect::<Vec<_>>(), &vec![1e308; s.len()]);
    let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
    finite(&r);
    assert!(r.converged);
    // one value of 10³⁰⁰: refused, naming the sample
    let mut v = s.values(0).to_vec();
    v[17] = 1e300;
    let bad = s.with_values(vec![v]).unwrap();
    for kind in ModelKind::ALL {
        let e = fit(&bad, kind, &FitConfig::default()).unwrap_err();
        assert!(e.to_string().contains("sample 17"), "{e}");
    }
    // and the error measures of any material against it stay finite
    let m = Material::from_args("lambert", "rho_d=0.3").unwrap();
    for metric in Metric::ALL {
        let e = brdfkit::fit::errors(&m, &bad, metric);
        for x in [e.metric_rmse, e.rmse, e.relative_rmse, e.max_abs] {
            assert!(x.is_finite(), "{metric}: {e:?}");
        }
    }
}
