//! Ward and Ward–Dür: closed forms, the shared term, reciprocity, the
//! extremes (α → 10⁻³, θ → π/2), batch = per call, the lobe albedo of the
//! doc comment, and noiseless round trips through the fitter.

mod common;

use brdfkit::bases::FitModel;
use brdfkit::fit::FitConfig;
use brdfkit::models::{ModelKind, Ward, WardDuer};
use brdfkit::{Brdf, Material};
use common::*;
use std::f64::consts::PI;

fn ward(model: &str, rd: f64, rs: f64, a: f64) -> Material {
    Material::from_args(model, &format!("rho_d={rd},rho_s={rs},alpha={a}")).unwrap()
}

#[test]
fn closed_forms() {
    let a: f64 = 0.15;
    let k = 1.0 / (4.0 * PI * a * a);
    // ωi = ωv = n: tan θh = 0, cosines 1
    for model in ["ward", "ward-duer"] {
        let r = ward(model, 0.2, 0.6, a).eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
        assert!((r - (0.2 / PI + 0.6 * k)).abs() < 1e-12 * r, "{model}");
    }
    // mirror pair at 60°: θh = 0, cos θi cos θv = 1/4:
    // ward 1/√(1/4) = 2, ward-duer 1/(1/4) = 4
    let t = 60f64.to_radians();
    let r = ward("ward", 0.0, 1.0, a).eval(LAMBDA, 0.3, t, 0.3 + PI, t);
    assert!((r - 2.0 * k).abs() < 1e-11 * r, "{r}");
    let r = ward("ward-duer", 0.0, 1.0, a).eval(LAMBDA, 0.3, t, 0.3 + PI, t);
    assert!((r - 4.0 * k).abs() < 1e-11 * r, "{r}");
    // light at 0°, viewer at 50° in the plane: θh = 25°, cos θi cos θv = cos 50°
    let tv = 50f64.to_radians();
    let e = (-(25f64.to_radians().tan().powi(2)) / (a * a)).exp() * k;
    let r = ward("ward", 0.0, 1.0, a).eval(LAMBDA, 0.0, 0.0, 0.0, tv);
    assert!((r - e / tv.cos().sqrt()).abs() < 1e-12 * r, "{r}");
    let r = ward("ward-duer", 0.0, 1.0, a).eval(LAMBDA, 0.0, 0.0, 0.0, tv);
    assert!((r - e / tv.cos()).abs() < 1e-12 * r, "{r}");
    // the two differ by exactly √(cos θi cos θv) everywhere
    let pairs = random_pairs(5, 1000);
    let (w, d) = (ward("ward", 0.0, 1.0, a), ward("ward-duer", 0.0, 1.0, a));
    for i in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(i), pairs.wv(i));
        let (x, y) = (w.eval_dir(LAMBDA, wi, wv), d.eval_dir(LAMBDA, wi, wv));
        if wi.z > 0.0 && wv.z > 0.0 {
            let want = y * (wi.z * wv.z).sqrt();
            assert!((x - want).abs() <= 1e-12 * want.max(1e-300), "{x} {want}");
        }
    }
    assert!(Ward::new(0.1.into(), 0.1.into(), 0.0).is_err());
    assert!(WardDuer::new(0.1.into(), 0.1.into(), 10.5).is_err());
}

#[test]
fn reciprocity_extremes_and_batch() {
    for model in ["ward", "ward-duer"] {
        for a in [1e-3, 0.01, 0.2, 1.0, 10.0] {
            let m = ward(model, 0.25, 0.6, a);
            check_reciprocal(&m);
            check_extremes(&m);
            check_batch(&m);
            check_json(&m);
        }
        // α = 10⁻³ at the peak: 1/(4πα²) exactly; off the peak an exact 0
        let m = ward(model, 0.0, 1.0, 1e-3);
        let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
        assert!((r - 1.0 / (4.0 * PI * 1e-6)).abs() < 1e-9 * r);
        assert_eq!(m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.3), 0.0);
        // a grazing mirror pair stays finite and grows at most as the floor allows
        let g = m.eval(LAMBDA, 0.0, PI / 2.0 - 1e-12, PI, PI / 2.0 - 1e-12);
        assert!(g.is_finite() && g > 0.0, "{g}");
    }
}

#[test]
fn eval_goes_through_the_fitters_bases() {
    let w = Ward::new(0.1.into(), 0.5.into(), 0.2).unwrap();
    let d = WardDuer::new(0.1.into(), 0.5.into(), 0.2).unwrap();
    let pairs = random_pairs(3, 500);
    for k in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(k), pairs.wv(k));
        let above = wi.z > 0.0 && wv.z > 0.0;
        let lw = Ward::lobe(&(), &Ward::geom(&(), wi, wv), &0.2)[0];
        let ld = WardDuer::lobe(&(), &WardDuer::geom(&(), wi, wv), &0.2)[0];
        let f = |l: f64| if above { 0.1 / PI + 0.5 * l } else { 0.0 };
        assert_eq!(w.eval_dir(LAMBDA, wi, wv), f(lw));
        assert_eq!(d.eval_dir(LAMBDA, wi, wv), f(ld));
    }
}

#[test]
fn lobe_albedo_as_stated() {
    for (model, a, rows) in [
        (
            "ward",
            0.05,
            [(0.0, 0.9926), (45.0, 0.7023), (80.0, 0.1756)],
        ),
        ("ward", 0.2, [(0.0, 0.8949), (45.0, 0.6381), (80.0, 0.2162)]),
        ("ward", 0.5, [(0.0, 0.5855), (45.0, 0.4374), (80.0, 0.2665)]),
        (
            "ward-duer",
            0.05,
            [(0.0, 0.9950), (45.0, 0.9950), (80.0, 0.9921)],
        ),
        (
            "ward-duer",
            0.2,
            [(0.0, 0.9283), (45.0, 0.9276), (80.0, 0.9178)],
        ),
        (
            "ward-duer",
            0.5,
            [(0.0, 0.6947), (45.0, 0.6627), (80.0, 0.8803)],
        ),
    ] {
        let m = ward(model, 0.0, 1.0, a);
        check_albedo_table(&format!("{model} α={a}"), 1e-6, &rows, |t| {
            lobe_albedo_h(&m, t, a)
        });
    }
    // independent: at normal incidence θh = θv/2, a 1-D integral
    // 2π ∫ e^(−tan²(θ/2)/α²)/(4πα²) cos^(1/2 | 0)θ sin θ dθ
    let rule = gauss_legendre(20);
    for (p, a, want) in [(0.5, 0.2, 0.8949), (0.0, 0.2, 0.9283)] {
        let v = 2.0
            * PI
            * composite(&rule, 0.0, PI / 2.0, 256, |t: f64| {
                (-(t / 2.0).tan().powi(2) / (a * a)).exp() / (4.0 * PI * a * a)
                    * t.cos().powf(p)
                    * t.sin()
            });
        assert!((v - want).abs() < 5e-5, "{v} vs {want}");
    }
}

#[test]
fn round_trip_recovers_the_parameters() {
    for (kind, model) in [
        (ModelKind::Ward, "ward"),
        (ModelKind::WardDuer, "ward-duer"),
    ] {
        for (rd, rs, a, samples) in [(0.3, 0.5, 0.12, 20_000), (0.1, 0.8, 0.01, 100_000)] {
            let truth = ward(model, rd, rs, a);
            round_trip(
                &truth,
                kind,
                samples,
                &FitConfig::default(),
                &[("rho_d", rd), ("rho_s", rs), ("alpha", a)],
            );
        }
    }
}
