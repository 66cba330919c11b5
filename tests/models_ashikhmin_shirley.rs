//! Ashikhmin–Shirley (isotropic): closed forms, reciprocity, the extremes,
//! batch = per call, the coupled diffuse term (eval) and its refusal in a
//! fit, the lobe albedo of the doc comment, and a noiseless round trip.

mod common;

use brdfkit::bases::FitModel;
use brdfkit::fit::{fit, synth, FitConfig};
use brdfkit::models::ashikhmin_shirley::{AsOptions, Diffuse};
use brdfkit::models::{AshikhminShirley, ModelKind};
use brdfkit::{Brdf, Material};
use common::*;
use std::f64::consts::PI;

fn ashs(p: &str) -> Material {
    Material::from_args("ashikhmin-shirley", p).unwrap()
}

fn schlick(f0: f64, c: f64) -> f64 {
    f0 + (1.0 - f0) * (1.0 - c).powi(5)
}

#[test]
fn closed_forms() {
    let (n, f0) = (20.0f64, 0.1);
    let m = ashs("rho_d=0.2,rho_s=0.7,n=20,f0=0.1");
    let k = (n + 1.0) / (8.0 * PI);
    // ωi = ωv = n: θh = 0, ωi·ĥ = 1, max cos = 1, F = F0
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
    assert!((r - (0.2 / PI + 0.7 * k * f0)).abs() < 1e-13);
    // mirror pair at 60°: θh = 0, ωi·ĥ = cos 60° = 1/2, max cos = 1/2
    let t = 60f64.to_radians();
    let r = m.eval(LAMBDA, 0.0, t, PI, t);
    let want = 0.2 / PI + 0.7 * k * schlick(f0, 0.5) / (0.5 * 0.5);
    assert!((r - want).abs() < 1e-12 * want, "{r} vs {want}");
    // light at 0°, viewer at 50° in the plane: θh = 25°, ωi·ĥ = cos 25°,
    // max(cos 0°, cos 50°) = 1
    let (tv, th) = (50f64.to_radians(), 25f64.to_radians());
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, tv);
    let want = 0.2 / PI + 0.7 * k * th.cos().powf(n) * schlick(f0, th.cos()) / th.cos();
    assert!((r - want).abs() < 1e-12 * want, "{r} vs {want}");
    // the lobe is A + F0·B with A = base·(1−c)⁵, B = base·(1 − (1−c)⁵)
    let o = AsOptions {
        diffuse: Diffuse::Lambert,
    };
    let (wi, wv) = (dir(0.4, 0.0), dir(0.7, 2.5));
    let [a, b] = AshikhminShirley::lobe(
        &o,
        &AshikhminShirley::geom(&o, wi, wv),
        &AshikhminShirley::prepare(&o, &[n]),
    );
    let c = (wi + wv).length() / 2.0;
    let base = a + b;
    assert!((a - base * (1.0 - c).powi(5)).abs() < 1e-14 * base);
    let direct = ashs("rho_d=0,rho_s=1,n=20,f0=0.3").eval_dir(LAMBDA, wi, wv);
    assert!((direct - (a + 0.3 * b)).abs() < 1e-14 * direct);
}

#[test]
fn coupled_diffuse_for_eval_refused_in_a_fit() {
    let m = ashs("rho_d=0.5,rho_s=0,n=10,f0=0.2,diffuse=coupled");
    // at ωi = ωv = n: 28/(23π)·(1 − F0)·(1 − (1/2)⁵)²
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
    let want = 0.5 * 28.0 / (23.0 * PI) * 0.8 * (1.0 - 0.5f64.powi(5)).powi(2);
    assert!((r - want).abs() < 1e-14, "{r} vs {want}");
    check_reciprocal(&m);
    check_extremes(&m);
    check_batch(&m);
    let truth = ashs("rho_d=0.3,rho_s=0.5,n=30,f0=0.1");
    let s = synth::synthesize(
        &truth,
        &synth::SynthConfig {
            samples: 500,
            ..Default::default()
        },
    )
    .unwrap();
    let e = fit(
        &s,
        ModelKind::AshikhminShirley,
        &FitConfig::with_fixed(ModelKind::AshikhminShirley, "diffuse=coupled").unwrap(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("`diffuse`"), "{e}");
    assert!(e.to_string().contains("cannot be fitted"), "{e}");
}

#[test]
fn reciprocity_extremes_and_batch() {
    for n in [1.0, 10.0, 1e4, 1e6] {
        for f0 in [0.0, 0.04, 1.0] {
            let m = ashs(&format!("rho_d=0.25,rho_s=0.6,n={n},f0={f0}"));
            check_reciprocal(&m);
            check_extremes(&m);
            check_batch(&m);
            check_json(&m);
        }
    }
    let m = ashs("rho_d=0,rho_s=1,n=1e6,f0=1");
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
    assert!((r - (1e6 + 1.0) / (8.0 * PI)).abs() < 1e-9 * r);
    assert_eq!(m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.5), 0.0);
}

#[test]
fn eval_goes_through_the_fitters_bases() {
    let m =
        AshikhminShirley::new(0.1.into(), 0.5.into(), 70.0, 0.2.into(), Diffuse::Lambert).unwrap();
    let o = AsOptions {
        diffuse: Diffuse::Lambert,
    };
    let p = AshikhminShirley::prepare(&o, &[70.0]);
    let pairs = random_pairs(3, 500);
    for k in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(k), pairs.wv(k));
        let want = if wi.z > 0.0 && wv.z > 0.0 {
            let [a, b] = AshikhminShirley::lobe(&o, &AshikhminShirley::geom(&o, wi, wv), &p);
            0.1 / PI + 0.5 * (a + 0.2 * b)
        } else {
            0.0
        };
        assert_eq!(m.eval_dir(LAMBDA, wi, wv), want);
    }
}

#[test]
fn lobe_albedo_as_stated() {
    let res = |panels, n_beta| Resolution { panels, n_beta };
    for (n, rows) in [
        (10.0f64, [(0.0, 0.6957), (45.0, 0.6591), (80.0, 0.5393)]),
        (100.0, [(0.0, 0.9612), (45.0, 0.9018), (80.0, 0.6598)]),
        (1000.0, [(0.0, 0.9960), (45.0, 0.9728), (80.0, 0.8556)]),
    ] {
        let m = ashs(&format!("rho_d=0,rho_s=1,n={n},f0=1"));
        check_albedo_table(&format!("ashikhmin-shirley n={n}"), 1e-5, &rows, |t| {
            let wi = dir(t.to_radians(), 0.0);
            albedo_h_at(m.as_brdf(), wi, 1.0 / n.sqrt(), res(32, 128), res(64, 256))
        });
    }
}

#[test]
fn round_trip_recovers_the_parameters() {
    for (rd, rs, n, f0, samples) in [(0.3, 0.5, 40.0, 0.1, 20_000), (0.1, 0.8, 3e3, 0.6, 60_000)] {
        let truth = ashs(&format!("rho_d={rd},rho_s={rs},n={n},f0={f0}"));
        round_trip(
            &truth,
            ModelKind::AshikhminShirley,
            samples,
            &FitConfig::default(),
            &[("rho_d", rd), ("rho_s", rs), ("n", n), ("f0", f0)],
        );
    }
}
