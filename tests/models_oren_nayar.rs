//! Oren–Nayar (qualitative, SIGGRAPH 1994 eq. 30): closed forms worked by
//! hand from the angles, σ = 0 is Lambert, reciprocity, the extremes, batch
//! = per call, the analytic σ gradient, the albedo of the doc comment, and
//! round trips through the fitter (noiseless RGB and mono, noisy, fixed
//! parameters, tables that cannot determine σ).

mod common;

use brdfkit::albedo::directional_albedo;
use brdfkit::bases::FitModel;
use brdfkit::fit::{fit, synth, FitConfig, FitReport, Metric, ParamValue};
use brdfkit::models::{Lambert, ModelKind, OrenNayar};
use brdfkit::spectrum::Channels;
use brdfkit::{Brdf, Material, SampleSet, Spectrum};
use common::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn on(rho: &str, sigma: f64) -> Material {
    Material::from_args("oren-nayar", &format!("rho_d={rho},sigma={sigma}")).unwrap()
}

/// Eq. 30 written plainly from the angles (independent of the model's
/// vector form).
fn by_hand(rho: f64, sigma: f64, ti: f64, pi_: f64, tv: f64, pv: f64) -> f64 {
    let s2 = sigma * sigma;
    let a = 1.0 - 0.5 * s2 / (s2 + 0.33);
    let b = 0.45 * s2 / (s2 + 0.09);
    let (alpha, beta) = (ti.max(tv), ti.min(tv));
    rho / PI * (a + b * (pi_ - pv).cos().max(0.0) * alpha.sin() * beta.tan())
}

#[test]
fn closed_forms_at_hand_worked_configurations() {
    let m = on("0.6", 0.5);
    // σ = 0.5: σ² = 0.25, A = 1 − 0.125/0.58, B = 0.1125/0.34
    let (a, b) = (1.0 - 0.125 / 0.58, 0.1125 / 0.34);
    let k = 0.6 / PI;
    // 1. normal incidence, view at 60°: β = 0, tan β = 0: R = ρA/π
    let r = m.eval(LAMBDA, 0.0, 0.0, 1.0, 60f64.to_radians());
    assert!((r - k * a).abs() < 1e-15, "{r} vs {}", k * a);
    // 2. θi = θv = 60° in the same azimuth (back-scatter): cos Δφ = 1,
    //    sin 60°·tan 60° = (√3/2)·√3 = 3/2
    let t = 60f64.to_radians();
    let r = m.eval(LAMBDA, 0.4, t, 0.4, t);
    assert!((r - k * (a + 1.5 * b)).abs() < 1e-14, "{r}");
    // 3. θi = 30°, θv = 45°, Δφ = 60°: cos Δφ = 1/2, α = 45°, β = 30°:
    //    g = ½·(√2/2)·(1/√3) = √2/(4√3) = 0.2041241452…
    let g = 2f64.sqrt() / (4.0 * 3f64.sqrt());
    let r = m.eval(
        LAMBDA,
        0.0,
        30f64.to_radians(),
        60f64.to_radians(),
        45f64.to_radians(),
    );
    assert!((r - k * (a + b * g)).abs() < 1e-14, "{r}");
    // the same with the directions exchanged (α, β swap roles)
    let r2 = m.eval(
        LAMBDA,
        60f64.to_radians(),
        45f64.to_radians(),
        0.0,
        30f64.to_radians(),
    );
    assert!((r2 - r).abs() < 1e-15, "{r2} vs {r}");
    // 4. Δφ = 120° (cos < 0) and the mirror configuration (Δφ = π): R = ρA/π
    for dphi in [120f64.to_radians(), PI] {
        let r = m.eval(LAMBDA, 0.0, 0.5, dphi, 1.1);
        assert!((r - k * a).abs() < 1e-15, "{dphi}: {r}");
    }
    // 5. Δφ = 90°: cos Δφ = 0 exactly in exact arithmetic; the model's
    //    vector form gives ~1e-17, so R = ρA/π to rounding
    let r = m.eval(LAMBDA, 0.0, 0.5, FRAC_PI_2, 1.1);
    assert!((r - k * a).abs() < 1e-15, "{r}");
    // against the plain formula on a grid of configurations
    for ti in [0.0, 0.2, 0.7, 1.2, 1.5] {
        for tv in [0.0, 0.3, 0.9, 1.4] {
            for dphi in [0.0, 0.5, 1.5, 2.0, 3.1] {
                let r = m.eval(LAMBDA, 0.3, ti, 0.3 + dphi, tv);
                let want = by_hand(0.6, 0.5, ti, 0.3, tv, 0.3 + dphi);
                assert!(
                    (r - want).abs() <= 1e-12 * want,
                    "{ti} {tv} {dphi}: {r} vs {want}"
                );
            }
        }
    }
    assert!(OrenNayar::new(0.5.into(), -0.1).is_err());
    assert!(OrenNayar::new(0.5.into(), FRAC_PI_2 + 1e-9).is_err());
    assert!(OrenNayar::new(1.5.into(), 0.3).is_err());
    assert!(OrenNayar::new(0.5.into(), f64::NAN).is_err());
    assert!(Material::from_args("oren-nayar", "rho_d=0.5").is_err());
    assert!(Material::from_args("oren-nayar", "rho_d=0.5,sigma=0.3,rho_s=0.1").is_err());
}

#[test]
fn sigma_zero_is_lambert_exactly() {
    let l = Lambert::new(Spectrum::Rgb([0.2, 0.5, 0.9])).unwrap();
    let o = OrenNayar::new(Spectrum::Rgb([0.2, 0.5, 0.9]), 0.0).unwrap();
    let pairs = random_pairs(2, 3000);
    for k in 0..pairs.len() {
        for lambda in brdfkit::spectrum::RGB_WAVELENGTHS_NM {
            let (wi, wv) = (pairs.wi(k), pairs.wv(k));
            assert_eq!(o.eval_dir(lambda, wi, wv), l.eval_dir(lambda, wi, wv));
        }
    }
}

#[test]
fn reciprocity_extremes_batch_and_json() {
    for sigma in [0.0, 1e-6, 0.3, 1.0, FRAC_PI_2] {
        for rho in ["0.7", "0.1:0.4:0.9"] {
            let m = on(rho, sigma);
            check_reciprocal(&m);
            check_extremes(&m);
            check_batch(&m);
            check_json(&m);
        }
    }
    // θi = θv = 89.999°, same azimuth: tan β ≈ 5.7·10⁴, finite and as
    // written, at σ at both bounds
    let t = 89.999f64.to_radians();
    for sigma in [0.0, FRAC_PI_2] {
        let r = on("1", sigma).eval(LAMBDA, 0.0, t, 0.0, t);
        let want = by_hand(1.0, sigma, t, 0.0, t, 0.0);
        assert!(
            r.is_finite() && (r - want).abs() <= 1e-9 * want,
            "{r} vs {want}"
        );
    }
    let r = on("1", FRAC_PI_2).eval(LAMBDA, 0.0, t, 0.0, t);
    assert!(r > 1e3, "{r}: the B term grows as tan β at grazing pairs");
}

#[test]
fn eval_goes_through_the_fitters_bases_and_the_gradient_is_analytic() {
    let m = OrenNayar::new(0.4.into(), 0.7).unwrap();
    let pairs = random_pairs(3, 500);
    for k in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(k), pairs.wv(k));
        let above = wi.z > 0.0 && wv.z > 0.0;
        let g = OrenNayar::geom(&(), wi, wv);
        let l = OrenNayar::lobe(&(), &g, &OrenNayar::prepare(&(), &[0.7]))[0];
        let want = if above { 0.4 * l } else { 0.0 };
        assert_eq!(m.eval_dir(LAMBDA, wi, wv), want);
        if !above {
            continue;
        }
        // ∂lobe/∂σ against a central difference of the lobe
        for sigma in [0.0, 0.05, 0.4, 1.0, 1.5] {
            let mut grad = [[0.0; 2]];
            let v = OrenNayar::lobe_grad(&(), &g, &[sigma], &mut grad);
            let at = |s: f64| OrenNayar::lobe(&(), &g, &OrenNayar::prepare(&(), &[s]))[0];
            assert_eq!(v[0], at(sigma));
            let h = 1e-6;
            let fd = (at(sigma + h) - at(sigma - h)) / (2.0 * h);
            assert!(
                (grad[0][0] - fd).abs() <= 1e-7 * (1.0 + fd.abs()),
                "σ {sigma} g {g}: {} vs {fd}",
                grad[0][0]
            );
        }
    }
}

/// The albedo of eq. 30 at θi as a 1-D closed form: ∫ max(0, cos Δφ) dΔφ
/// = 2, and in θv the integrand is sin θi sin²θv below θi and tan θi sin²θv
/// cos θv above it.
fn albedo_closed_form(sigma: f64, ti: f64) -> f64 {
    let s2 = sigma * sigma;
    let a = 1.0 - 0.5 * s2 / (s2 + 0.33);
    let b = 0.45 * s2 / (s2 + 0.09);
    let below = ti.sin() * (ti / 2.0 - (2.0 * ti).sin() / 4.0);
    let above = ti.tan() * (1.0 - ti.sin().powi(3)) / 3.0;
    a + 2.0 * b / PI * (below + above)
}

/// a(θi) of `m` by Gauss–Legendre over (θv, φv), split where the integrand
/// has kinks (θv = θi, where α and β swap; |φv − φi| = π/2, where
/// max(0, cos Δφ) starts), with `panels` panels per piece.
fn albedo_split(m: &Material, ti: f64, panels: usize) -> f64 {
    let rule = gauss_legendre(20);
    let inner = |pv: f64| {
        let f = |tv: f64| m.eval(LAMBDA, 0.0, ti, pv, tv) * tv.cos() * tv.sin();
        composite(&rule, 0.0, ti, panels, f) + composite(&rule, ti, FRAC_PI_2, panels, f)
    };
    composite(&rule, -FRAC_PI_2, FRAC_PI_2, panels, inner)
        + composite(&rule, FRAC_PI_2, 1.5 * PI, panels, inner)
}

#[test]
fn albedo_as_stated() {
    // the doc comment's table (ρd = 1)
    let rows: [(f64, [f64; 3]); 3] = [
        (0.0, [1.0, 1.0, 1.0]),
        (0.3, [0.8929, 0.9382, 0.9914]),
        (1.0, [0.6241, 0.7072, 0.8049]),
    ];
    for (sigma, want) in rows {
        let m = on("1", sigma);
        for (t, w) in [0.0, 45.0, 80.0].into_iter().zip(want) {
            let ti = f64::to_radians(t);
            let fine = albedo_split(&m, ti, 8);
            let err = (fine - albedo_split(&m, ti, 4)).abs() + 1e-12;
            let c = albedo_closed_form(sigma, ti);
            let q = directional_albedo(&m, LAMBDA, ti);
            println!(
                "σ {sigma} θi {t}°: split quadrature {fine:.6} ± {err:.1e}, closed form {c:.6}, crate {:.6} ± {:.1e}",
                q.value, q.error
            );
            assert!(err < 1e-9, "σ {sigma} θi {t}: bound {err}");
            assert!(
                (fine - w).abs() <= 5e-5 + err,
                "σ {sigma} θi {t}: {fine} vs stated {w}"
            );
            assert!((fine - c).abs() <= err + 1e-9, "{fine} vs closed form {c}");
            // the crate's own quadrature, within its stated bound
            assert!(
                (q.value - fine).abs() <= q.error + err,
                "σ {sigma} θi {t}: crate {} ± {} vs {fine}",
                q.value,
                q.error
            );
        }
    }
    // normal incidence: exactly A
    let a = albedo_split(&on("1", 1.0), 0.0, 8);
    assert!((a - (1.0 - 0.5 / 1.33)).abs() < 1e-12, "{a}");
}

fn chans(r: &FitReport, k: &str) -> Vec<f64> {
    match &r.params[k] {
        ParamValue::Number(x) => vec![*x],
        ParamValue::Channels(v) => v.clone(),
        ParamValue::Word(w) => panic!("{k} is {w}"),
    }
}

fn table(truth: &Material, n: usize, seed: u64, noise: synth::Noise) -> SampleSet {
    synth::synthesize(
        truth,
        &synth::SynthConfig {
            samples: n,
            seed,
            noise,
            channels: truth.is_rgb().then_some(Channels::Rgb),
            ..Default::default()
        },
    )
    .unwrap()
}

#[test]
fn noiseless_round_trips_recover_rho_and_sigma() {
    // RGB through every solver and two metrics
    let truth = on("0.2:0.5:0.8", 0.45);
    let s = table(&truth, 20_000, 5, synth::Noise::default());
    for solver in brdfkit::fit::SolverKind::ALL {
        for metric in [Metric::L2, Metric::Cosine] {
            let c = FitConfig {
                solver,
                metric,
                ..FitConfig::default()
            };
            let r = fit(&s, ModelKind::OrenNayar, &c).unwrap();
            let ctx = format!("{solver} {metric}: {:?} {:?}", r.params, r.notes);
            assert!(r.converged, "{ctx}");
            for (got, want) in chans(&r, "rho_d").iter().zip([0.2, 0.5, 0.8]) {
                assert!((got - want).abs() < 1e-6, "{ctx}");
            }
            assert!((chans(&r, "sigma")[0] - 0.45).abs() < 1e-6, "{ctx}");
            assert!(!r.params.contains_key("rho_s"), "{ctx}");
            assert!(r.undetermined.is_empty(), "{ctx}");
            assert!(r.std_errors.contains_key("rho_d") && r.std_errors.contains_key("sigma"));
        }
    }
    // mono, large σ and the common round trip (report = material's eval)
    for sigma in [0.1, 1.3] {
        round_trip(
            &on("0.65", sigma),
            ModelKind::OrenNayar,
            20_000,
            &FitConfig::default(),
            &[("rho_d", 0.65), ("sigma", sigma)],
        );
    }
}

#[test]
fn noisy_round_trip_is_within_its_standard_errors() {
    let truth = on("0.3:0.5:0.7", 0.6);
    let noise = synth::Noise {
        multiplicative: 0.02,
        ..Default::default()
    };
    let s = table(&truth, 30_000, 9, noise);
    let r = fit(&s, ModelKind::OrenNayar, &FitConfig::default()).unwrap();
    assert!(r.converged, "{:?}", r.notes);
    let se = |k: &str| match &r.std_errors[k] {
        ParamValue::Number(x) => vec![*x],
        ParamValue::Channels(v) => v.clone(),
        ParamValue::Word(w) => panic!("{w}"),
    };
    let (rd, rd_se) = (chans(&r, "rho_d"), se("rho_d"));
    for c in 0..3 {
        let want = [0.3, 0.5, 0.7][c];
        assert!(rd_se[c] > 0.0 && rd_se[c] < 0.01, "{rd_se:?}");
        assert!((rd[c] - want).abs() < 5.0 * rd_se[c], "{rd:?} ± {rd_se:?}");
    }
    let (sg, sg_se) = (chans(&r, "sigma")[0], se("sigma")[0]);
    assert!(sg_se > 0.0 && sg_se < 0.05, "{sg_se}");
    assert!((sg - 0.6).abs() < 5.0 * sg_se, "{sg} ± {sg_se}");
}

#[test]
fn fixed_parameters_are_honoured() {
    let truth = on("0.35", 0.8);
    let s = table(&truth, 10_000, 4, synth::Noise::default());
    let cfg = |fix: &str| FitConfig::with_fixed(ModelKind::OrenNayar, fix).unwrap();
    let r = fit(&s, ModelKind::OrenNayar, &cfg("rho_d=0.35")).unwrap();
    assert_eq!(num(&r, "rho_d"), 0.35);
    assert!((num(&r, "sigma") - 0.8).abs() < 1e-6, "{:?}", r.params);
    assert!(!r.std_errors.contains_key("rho_d"));
    let r = fit(&s, ModelKind::OrenNayar, &cfg("sigma=0.8")).unwrap();
    assert_eq!(num(&r, "sigma"), 0.8);
    assert!((num(&r, "rho_d") - 0.35).abs() < 1e-8, "{:?}", r.params);
    assert!(FitConfig::with_fixed(ModelKind::OrenNayar, "rho_s=0.1").is_err());
}

#[test]
fn tables_that_cannot_determine_sigma_say_so() {
    // black: ρd = 0, σ undetermined (reported at 0)
    let s = table(&on("0", 0.5), 2_000, 1, synth::Noise::default());
    let r = fit(&s, ModelKind::OrenNayar, &FitConfig::default()).unwrap();
    assert_eq!(num(&r, "rho_d"), 0.0);
    assert!(
        r.undetermined.iter().any(|u| u == "sigma"),
        "{:?}",
        r.undetermined
    );
    assert_eq!(num(&r, "sigma"), 0.0);
    assert!(!r.std_errors.contains_key("sigma"));
    // every view along the normal (θv = 0): tan β = 0, R = ρd·A(σ)/π: σ is
    // confounded with ρd
    let truth = on("0.5", 0.7);
    let n = 400;
    let ti: Vec<f64> = (0..n).map(|k| 1.4 * k as f64 / n as f64).collect();
    let pi_: Vec<f64> = (0..n).map(|k| 0.37 * k as f64).collect();
    let s = SampleSet::from_brdf(
        truth.as_brdf(),
        ti,
        pi_,
        vec![0.0; n],
        vec![0.0; n],
        Channels::Mono,
        None,
    )
    .unwrap();
    let r = fit(&s, ModelKind::OrenNayar, &FitConfig::default()).unwrap();
    assert!(r.error.rmse < 1e-12, "{:?}", r.error);
    assert!(
        r.undetermined.iter().any(|u| u == "sigma"),
        "{:?} {:?}",
        r.undetermined,
        r.params
    );
    assert!(!r.std_errors.contains_key("sigma"));
}
