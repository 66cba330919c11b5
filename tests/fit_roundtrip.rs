//! Round trips: synthetic tables from known parameters (seeded), fitted back.
//!
//! Noiseless tables must give the parameters back to 1e-6 relative (f, m,
//! F0) and 1e-8 absolute (ρ). Noisy tables must give them back within a
//! tolerance derived from the noise: k standard errors from s²(JᵀJ)⁻¹ at the
//! solution, the fitter's own `std_errors`.

use brdfkit::bases::Fixed;
use brdfkit::fit::{fit, synth, FitConfig, FitReport, ParamValue, SolverKind};
use brdfkit::models::ModelKind;
use brdfkit::spectrum::Channels;
use brdfkit::{Material, Spectrum};

fn table(
    m: &Material,
    n: usize,
    seed: u64,
    noise: synth::Noise,
    channels: Option<Channels>,
) -> brdfkit::SampleSet {
    synth::synthesize(
        m,
        &synth::SynthConfig {
            samples: n,
            seed,
            noise,
            channels,
            ..Default::default()
        },
    )
    .unwrap()
}

fn num(r: &FitReport, k: &str) -> f64 {
    match &r.params[k] {
        ParamValue::Number(x) => *x,
        ParamValue::Channels(v) => v[0],
        ParamValue::Word(w) => panic!("{k} is {w}"),
    }
}

fn chans(r: &FitReport, k: &str) -> Vec<f64> {
    match &r.params[k] {
        ParamValue::Number(x) => vec![*x],
        ParamValue::Channels(v) => v.clone(),
        ParamValue::Word(w) => panic!("{k} is {w}"),
    }
}

fn se(r: &FitReport, k: &str) -> f64 {
    match r.std_errors.get(k) {
        Some(ParamValue::Number(x)) => *x,
        Some(ParamValue::Channels(v)) => v[0],
        _ => panic!("no standard error for {k}: {:?}", r.std_errors),
    }
}

fn cfg(fixed: &str) -> FitConfig {
    FitConfig {
        fixed: Fixed::parse(fixed, &ModelKind::all_params()).unwrap(),
        ..FitConfig::default()
    }
}

#[test]
fn phong_noiseless_grid() {
    // 40 000 uniform pairs: even for f = 10⁴ (lobe half-width ≈ 1/√f ≈ 0.01 rad)
    // a few dozen samples see the lobe, which determines f exactly on
    // noiseless data.
    for lobe in ["mirror", "halfway"] {
        for &f in &[1.0, 3.0, 30.0, 300.0, 3000.0, 1e4] {
            for &rs in &[0.0, 0.01, 0.5, 1.0] {
                let rd: f64 = if rs == 1.0 { 0.0 } else { 0.3f64.min(1.0 - rs) };
                let params = format!("rho_d={rd},rho_s={rs},f={f},lobe={lobe}");
                let truth = Material::from_args("phong", &params).unwrap();
                let s = table(&truth, 40_000, 11, synth::Noise::default(), None);
                let r = fit(&s, ModelKind::Phong, &cfg(&format!("lobe={lobe}"))).unwrap();
                assert!(
                    (num(&r, "rho_d") - rd).abs() < 1e-8,
                    "{params}: {:?}",
                    r.params
                );
                assert!(
                    (num(&r, "rho_s") - rs).abs() < 1e-8,
                    "{params}: {:?}",
                    r.params
                );
                if rs == 0.0 {
                    // no lobe: f is reported undetermined, not a garbage value
                    assert_eq!(r.undetermined, vec!["f".to_string()], "{params}");
                    assert!(r.notes.iter().any(|n| n.contains("undetermined")));
                } else {
                    let fe = (num(&r, "f") - f).abs() / f;
                    assert!(fe < 1e-6, "{params}: f = {} ({fe:e})", num(&r, "f"));
                }
                assert!(r.error.rmse < 1e-10, "{params}: {:?}", r.error);
            }
        }
    }
}

#[test]
fn phong_extreme_exponents() {
    // f = 10⁶ (a chrome-like lobe, width ≈ 1e-3 rad) needs samples near the
    // mirror direction: the `merl` scheme's half-angle grid puts them there.
    for &f in &[1e5, 1e6] {
        let truth =
            Material::from_args("phong", &format!("rho_d=0.1,rho_s=0.9,f={f},lobe=halfway"))
                .unwrap();
        let s = synth::synthesize(
            &truth,
            &synth::SynthConfig {
                samples: 200_000,
                scheme: synth::Scheme::Merl,
                ..Default::default()
            },
        )
        .unwrap();
        let r = fit(&s, ModelKind::Phong, &cfg("lobe=halfway")).unwrap();
        assert!((num(&r, "f") - f).abs() / f < 1e-6, "f = {}", num(&r, "f"));
        assert!((num(&r, "rho_s") - 0.9).abs() < 1e-8);
        for v in [num(&r, "f"), r.error.rmse, r.error.max_abs] {
            assert!(v.is_finite());
        }
    }
}

#[test]
fn cook_torrance_noiseless_grid() {
    for &m in &[0.005, 0.05, 0.3, 1.0] {
        for &f0 in &[0.02, 0.5, 1.0] {
            let params = format!("rho_d=0.2,rho_s=0.7,m={m},f0={f0}");
            let truth = Material::from_args("cook-torrance", &params).unwrap();
            // m = 0.005 is a lobe 0.3° wide: the half-angle grid samples it.
            let scheme = if m < 0.01 {
                synth::Scheme::Merl
            } else {
                synth::Scheme::Uniform
            };
            let s = synth::synthesize(
                &truth,
                &synth::SynthConfig {
                    samples: 40_000,
                    scheme,
                    seed: 5,
                    ..Default::default()
                },
            )
            .unwrap();
            let r = fit(&s, ModelKind::CookTorrance, &FitConfig::default()).unwrap();
            assert!(
                (num(&r, "m") - m).abs() / m < 1e-6,
                "{params}: m {}",
                num(&r, "m")
            );
            assert!(
                (num(&r, "f0") - f0).abs() / f0 < 1e-6,
                "{params}: f0 {}",
                num(&r, "f0")
            );
            assert!(
                (num(&r, "rho_d") - 0.2).abs() < 1e-8,
                "{params}: {:?}",
                r.params
            );
            assert!(
                (num(&r, "rho_s") - 0.7).abs() < 1e-8,
                "{params}: {:?}",
                r.params
            );
        }
    }
}

#[test]
fn lambert_and_degenerate_tables() {
    let truth = Material::from_args("lambert", "rho_d=0.42").unwrap();
    let s = table(&truth, 5_000, 3, synth::Noise::default(), None);
    for model in ModelKind::ALL {
        let r = fit(&s, model, &FitConfig::default()).unwrap();
        assert!(
            (num(&r, "rho_d") - 0.42).abs() < 1e-8,
            "{model}: {:?}",
            r.params
        );
        if model == ModelKind::OrenNayar {
            // no separate diffuse term: Lambert is its σ = 0
            assert!(num(&r, "sigma") < 1e-4, "{model}: {:?}", r.params);
        } else if model != ModelKind::Lambert {
            assert!(num(&r, "rho_s").abs() < 1e-8, "{model}: {:?}", r.params);
            assert!(!r.undetermined.is_empty(), "{model}");
        }
        assert!(r.error.rmse < 1e-12);
    }
    // all-zero table: defined result, zero coefficients, no NaN
    let black = Material::from_args("phong", "rho_d=0,rho_s=0,f=10").unwrap();
    let s = table(&black, 100, 3, synth::Noise::default(), None);
    let r = fit(&s, ModelKind::CookTorrance, &FitConfig::default()).unwrap();
    assert_eq!(num(&r, "rho_d"), 0.0);
    assert_eq!(num(&r, "rho_s"), 0.0);
    assert_eq!(r.error.relative_rmse, 0.0);
    assert!(serde_json::to_string(&r).unwrap().contains("undetermined"));
    // a single sample and duplicated samples: finite, in bounds
    let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=20").unwrap();
    let one = table(&truth, 1, 9, synth::Noise::default(), None);
    let twice = one.filter(|_| true);
    for s in [one, twice] {
        for model in ModelKind::ALL {
            let r = fit(&s, model, &FitConfig::default()).unwrap();
            for (k, v) in &r.params {
                if let ParamValue::Number(x) = v {
                    assert!(x.is_finite(), "{model} {k}");
                }
            }
            let rd = num(&r, "rho_d");
            assert!((0.0..=1.0).contains(&rd));
        }
    }
}

#[test]
fn rgb_and_spectral_tables_share_the_shape() {
    // RGB Phong with one exponent shared by the channels.
    let truth = Material::from_args("phong", "rho_d=0.1:0.2:0.3,rho_s=0.6:0.5:0.4,f=120").unwrap();
    let s = table(&truth, 20_000, 4, synth::Noise::default(), None);
    let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
    let rd = chans(&r, "rho_d");
    let rs = chans(&r, "rho_s");
    for c in 0..3 {
        assert!((rd[c] - [0.1, 0.2, 0.3][c]).abs() < 1e-8);
        assert!((rs[c] - [0.6, 0.5, 0.4][c]).abs() < 1e-8);
    }
    assert!((num(&r, "f") - 120.0).abs() / 120.0 < 1e-6);

    // 31-band spectral Cook–Torrance: ρd(λ) and ρs(λ) per band, m and F0 shared.
    let lambda: Vec<f64> = (0..31).map(|i| 400.0 + 10.0 * i as f64).collect();
    let rho_d: Vec<f64> = lambda
        .iter()
        .map(|l| 0.1 + 0.5 * ((l - 400.0) / 300.0))
        .collect();
    let rho_s: Vec<f64> = lambda
        .iter()
        .map(|l| 0.8 - 0.4 * ((l - 400.0) / 300.0).powi(2))
        .collect();
    let truth = Material::CookTorrance(
        brdfkit::models::CookTorrance::new(
            Spectrum::sampled(lambda.clone(), rho_d.clone()).unwrap(),
            Spectrum::sampled(lambda.clone(), rho_s.clone()).unwrap(),
            0.15,
            0.04.into(),
        )
        .unwrap(),
    );
    let s = table(
        &truth,
        5_000,
        6,
        synth::Noise::default(),
        Some(Channels::Spectral(lambda)),
    );
    let r = fit(&s, ModelKind::CookTorrance, &FitConfig::default()).unwrap();
    let (frd, frs) = (chans(&r, "rho_d"), chans(&r, "rho_s"));
    assert_eq!(frd.len(), 31);
    for b in 0..31 {
        assert!((frd[b] - rho_d[b]).abs() < 1e-8, "band {b}");
        assert!((frs[b] - rho_s[b]).abs() < 1e-8, "band {b}");
    }
    assert!((num(&r, "m") - 0.15).abs() / 0.15 < 1e-6);
    assert!((num(&r, "f0") - 0.04).abs() / 0.04 < 1e-6);
}

/// |estimate − truth| ≤ k·σ with σ the fit's standard error: k = 5 makes a
/// false alarm a < 1e-6 event for Gaussian errors; a wrong estimator (biased
/// by more than a few σ) fails.
fn within(r: &FitReport, key: &str, truth: f64, k: f64) {
    let (v, s) = (num(r, key), se(r, key));
    assert!(
        (v - truth).abs() <= k * s,
        "{key}: {v} vs {truth}, σ = {s:e}, {:.1}σ",
        (v - truth).abs() / s
    );
}

#[test]
fn noisy_tables_within_their_standard_errors() {
    for &noise in &[0.01, 0.05] {
        let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=50").unwrap();
        let s = table(
            &truth,
            20_000,
            21,
            synth::Noise {
                multiplicative: noise,
                ..Default::default()
            },
            None,
        );
        let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
        within(&r, "rho_d", 0.3, 5.0);
        within(&r, "rho_s", 0.5, 5.0);
        within(&r, "f", 50.0, 5.0);
        // the standard errors scale with the noise
        assert!(se(&r, "f") > 0.0 && se(&r, "f") < 50.0 * noise);

        let truth =
            Material::from_args("cook-torrance", "rho_d=0.2,rho_s=0.6,m=0.2,f0=0.3").unwrap();
        let s = table(
            &truth,
            20_000,
            22,
            synth::Noise {
                multiplicative: noise,
                ..Default::default()
            },
            None,
        );
        let r = fit(&s, ModelKind::CookTorrance, &FitConfig::default()).unwrap();
        within(&r, "rho_d", 0.2, 5.0);
        within(&r, "rho_s", 0.6, 5.0);
        within(&r, "m", 0.2, 5.0);
        within(&r, "f0", 0.3, 5.0);
    }
}

#[test]
fn outliers_bias_l2_as_predicted() {
    // 1 % of the values multiplied by U[2, 10): E[factor] = 1 + 0.01·(6 − 1)
    // = 1.05, so the least-squares coefficients are 1.05× the truth in
    // expectation and the exponent is unbiased (the outliers scale values, not
    // the lobe's shape). Tolerance: 6σ from the fit's standard errors, which
    // see the outliers' variance through the residuals.
    let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=50").unwrap();
    let s = table(
        &truth,
        40_000,
        23,
        synth::Noise {
            outliers: 0.01,
            ..Default::default()
        },
        None,
    );
    let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
    within(&r, "rho_d", 0.3 * 1.05, 6.0);
    within(&r, "rho_s", 0.5 * 1.05, 6.0);
    within(&r, "f", 50.0, 6.0);
}

#[test]
fn each_model_wins_on_its_own_data() {
    // Lafortune with (Cxy, Cz) = (−1, 1) is Phong's mirror lobe exactly: it
    // ties with Phong on Phong's data, so it is left out of the margin check
    let cases = [
        (
            "cook-torrance",
            "rho_d=0.2,rho_s=0.6,m=0.25,f0=0.1",
            ModelKind::CookTorrance,
            &[][..],
        ),
        (
            "phong",
            "rho_d=0.2,rho_s=0.6,f=40",
            ModelKind::Phong,
            &[ModelKind::Lafortune][..],
        ),
    ];
    for (model, params, winner, equivalent) in cases {
        let truth = Material::from_args(model, params).unwrap();
        let s = table(&truth, 10_000, 8, synth::Noise::default(), None);
        let ranked = brdfkit::fit::compare(
            &s,
            &ModelKind::ALL,
            &[SolverKind::Brent],
            &FitConfig::default(),
        )
        .unwrap();
        assert_eq!(
            ranked[0].model,
            winner,
            "{model}: {:?}",
            ranked
                .iter()
                .map(|r| (r.model, r.error.metric_rmse))
                .collect::<Vec<_>>()
        );
        let others: Vec<_> = ranked[1..]
            .iter()
            .filter(|r| !equivalent.contains(&r.model))
            .collect();
        assert!(ranked[0].error.metric_rmse < 1e-3 * others[0].error.metric_rmse);
    }
}

#[test]
fn fixed_parameters_are_not_optimised() {
    let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=50,lobe=halfway").unwrap();
    let s = table(&truth, 5_000, 2, synth::Noise::default(), None);
    let r = fit(&s, ModelKind::Phong, &cfg("f=20,lobe=halfway")).unwrap();
    assert_eq!(num(&r, "f"), 20.0);
    assert!(!r.std_errors.contains_key("f"));
    let r = fit(&s, ModelKind::Phong, &cfg("rho_d=0.3,lobe=halfway")).unwrap();
    assert_eq!(num(&r, "rho_d"), 0.3);
    assert!((num(&r, "f") - 50.0).abs() < 1e-6);
    // an unknown fixed parameter is an error naming it
    let e = fit(&s, ModelKind::Phong, &cfg("m=0.2")).unwrap_err();
    assert!(e.to_string().contains("`m`"), "{e}");
}

#[test]
fn metrics_and_solvers_agree_on_noiseless_data() {
    let truth = Material::from_args("cook-torrance", "rho_d=0.25,rho_s=0.5,m=0.1,f0=0.2").unwrap();
    let s = table(&truth, 8_000, 12, synth::Noise::default(), None);
    for metric in brdfkit::fit::Metric::ALL {
        for solver in SolverKind::ALL {
            let c = FitConfig {
                metric,
                solver,
                ..FitConfig::default()
            };
            let r = fit(&s, ModelKind::CookTorrance, &c).unwrap();
            assert_eq!(r.metric, metric);
            assert!(
                (num(&r, "m") - 0.1).abs() < 1e-6,
                "{metric} {solver:?}: {:?}",
                r.params
            );
            assert!(
                (num(&r, "f0") - 0.2).abs() < 1e-6,
                "{metric} {solver:?}: {:?}",
                r.params
            );
            // The trace records the best error so far (monotone by
            // construction, so not asserted): check what it can get wrong —
            // it starts at a real error and ends at the reported one.
            let (first, last) = (r.trace[0], r.trace[r.trace.len() - 1]);
            assert!(first[1].is_finite() && first[1] >= 0.0, "{:?}", r.trace);
            assert!(
                (last[1] - r.error.metric_rmse).abs() <= 1e-9 + 1e-6 * r.error.metric_rmse,
                "{metric} {solver:?}: trace ends at {}, the fit reports {}",
                last[1],
                r.error.metric_rmse
            );
        }
    }
}

#[test]
fn phong_lobe_is_chosen_when_not_fixed() {
    for (lobe, f) in [("halfway", 3.0), ("mirror", 800.0), ("halfway", 4200.0)] {
        let truth = Material::from_args("phong", &format!("rho_d=0.2,rho_s=0.3,f={f},lobe={lobe}"))
            .unwrap();
        let s = table(&truth, 30_000, 31, synth::Noise::default(), None);
        let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
        assert_eq!(
            r.params["lobe"],
            ParamValue::Word(lobe.into()),
            "{:?}",
            r.notes
        );
        assert!(r.notes[0].contains("chosen"), "{:?}", r.notes);
        assert!(
            (num(&r, "f") - f).abs() / f < 1e-6,
            "{lobe} {f}: {}",
            num(&r, "f")
        );
    }
}

#[test]
fn large_tables_screen_the_lobes_on_a_subsample() {
    // Above 2·10⁵ rows both lobes are first scored on a 1-in-k stride
    // subsample, and only the one within 1 % of the best there is fitted to
    // the whole table; the note gives the other's score, which must be the
    // metric RMSE of that lobe's own fit to the same subsample.
    for (truth_lobe, other, f) in [("halfway", "mirror", 200.0), ("mirror", "halfway", 50.0)] {
        let truth = Material::from_args(
            "phong",
            &format!("rho_d=0.3,rho_s=0.5,f={f},lobe={truth_lobe}"),
        )
        .unwrap();
        let noise = synth::Noise {
            multiplicative: 0.02,
            ..Default::default()
        };
        let s = table(&truth, 250_000, 43, noise, None);
        let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
        assert_eq!(r.params["lobe"], ParamValue::Word(truth_lobe.into()));
        let tail = format!(" for lobe={other} on a 1-in-10 subsample");
        let note = &r.notes[0];
        let at = note.find(&tail).unwrap_or_else(|| panic!("{note}"));
        let score: f64 = note[..at].rsplit(' ').next().unwrap().parse().unwrap();
        let own = fit(
            &s.every(10),
            ModelKind::Phong,
            &cfg(&format!("lobe={other}")),
        )
        .unwrap();
        assert!(
            (score - own.error.metric_rmse).abs() <= 1e-4 * own.error.metric_rmse,
            "{note}: {} from the subsample's own fit",
            own.error.metric_rmse
        );
        assert!(score > 1.01 * r.error.metric_rmse, "{note}");
    }
}

#[test]
fn large_tables_take_the_subsampled_search_and_still_recover_exactly() {
    // Above 2·10⁵ rows the scan and the outer solver run on a subsample
    // (every row a sharp lobe reaches, plus a reweighted stride sample) and
    // the polish finishes on the whole table: noiseless data must still give
    // the parameters back to the grid's tolerances, sharp lobes included.
    for (model, params, key, value) in [
        ("phong", "rho_d=0.2,rho_s=0.7,f=300", "f", 300.0),
        (
            "phong",
            "rho_d=0.2,rho_s=0.7,f=20000,lobe=halfway",
            "f",
            20000.0,
        ),
        (
            "cook-torrance",
            "rho_d=0.2,rho_s=0.7,m=0.05,f0=0.3",
            "m",
            0.05,
        ),
    ] {
        let truth = Material::from_args(model, params).unwrap();
        let s = table(&truth, 250_000, 41, synth::Noise::default(), None);
        let r = fit(&s, ModelKind::parse(model).unwrap(), &FitConfig::default()).unwrap();
        assert!(
            (num(&r, key) - value).abs() / value < 1e-6,
            "{params}: {key} = {}",
            num(&r, key)
        );
        assert!(
            (num(&r, "rho_d") - 0.2).abs() < 1e-8,
            "{params}: {:?}",
            r.params
        );
        assert!(
            (num(&r, "rho_s") - 0.7).abs() < 1e-8,
            "{params}: {:?}",
            r.params
        );
    }
    // and with 2 % noise, within 5σ
    let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=50,lobe=mirror").unwrap();
    let s = table(
        &truth,
        250_000,
        42,
        synth::Noise {
            multiplicative: 0.02,
            ..Default::default()
        },
        None,
    );
    let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
    within(&r, "f", 50.0, 5.0);
    within(&r, "rho_d", 0.3, 5.0);
    within(&r, "rho_s", 0.5, 5.0);
}

#[test]
fn reported_errors_are_the_materials_errors() {
    // The fit computes its error measures from its own precomputed bases;
    // they must equal those of the returned material evaluated afresh.
    let truth =
        Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.12,f0=0.1").unwrap();
    let s = table(
        &truth,
        6_000,
        17,
        synth::Noise {
            multiplicative: 0.03,
            ..Default::default()
        },
        None,
    );
    for model in ModelKind::ALL {
        for metric in brdfkit::fit::Metric::ALL {
            let c = FitConfig {
                metric,
                ..FitConfig::default()
            };
            let r = fit(&s, model, &c).unwrap();
            let e = brdfkit::fit::errors(&r.material, &s, metric);
            for (a, b) in [
                (r.error.metric_rmse, e.metric_rmse),
                (r.error.rmse, e.rmse),
                (r.error.relative_rmse, e.relative_rmse),
                (r.error.max_abs, e.max_abs),
            ] {
                assert!(
                    (a - b).abs() <= 1e-10 * b.abs().max(1e-300),
                    "{model} {metric}: {a} vs {b}"
                );
            }
        }
    }
}
