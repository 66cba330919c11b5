//! Löw's smooth-surface ABC model: closed forms, the normalisation N(B, C)
//! (independent quadrature), reciprocity, the extremes, batch = per call,
//! the lobe albedo of the doc comment, and a noiseless round trip through
//! the fitter's 2-D search (B, C) with F0.

mod common;

use brdfkit::bases::FitModel;
use brdfkit::fit::FitConfig;
use brdfkit::models::low_abc::normal_albedo_integral;
use brdfkit::models::{LowAbc, ModelKind};
use brdfkit::{Brdf, Material};
use common::*;
use std::f64::consts::PI;

fn abc(rd: f64, rs: f64, b: f64, c: f64, f0: f64) -> Material {
    Material::from_args(
        "low-abc",
        &format!("rho_d={rd},rho_s={rs},b={b},c={c},f0={f0}"),
    )
    .unwrap()
}

fn schlick(f0: f64, c: f64) -> f64 {
    f0 + (1.0 - f0) * (1.0 - c).powi(5)
}

#[test]
fn normalisation_is_an_independent_integral() {
    let rule = gauss_legendre(20);
    for (b, c) in [
        (0.01f64, 0.3f64),
        (1.0, 1.0),
        (10.0, 1.0 + 1e-10),
        (1e3, 0.8),
        (1e6, 2.5),
        (1e12, 0.05),
    ] {
        // ∫₀¹ (1 + B u)^−C du numerically, in v = ln(1 + B u) (the integrand
        // lives within 1/B of u = 0): u = (e^v − 1)/B, du = e^v/B dv
        let top = (1.0 + b).ln();
        let e = composite(&rule, 0.0, top, 400, |v: f64| {
            let u = (v.exp() - 1.0) / b;
            (1.0 + b * u).powf(-c) * v.exp() / b
        });
        let got = normal_albedo_integral(b, c);
        assert!((got - e).abs() < 1e-7 * e, "B={b} C={c}: {got} vs {e}");
    }
}

#[test]
fn closed_forms() {
    let (b, c, f0) = (200.0f64, 1.3, 0.05);
    let m = abc(0.2, 0.7, b, c, f0);
    let n = 1.0 / (PI * normal_albedo_integral(b, c));
    // ωi = ωv = n: f = 0, S = 1, ωi·ĥ = 1, F = F0
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
    assert!((r - (0.2 / PI + 0.7 * n * f0)).abs() < 1e-12 * r);
    // mirror pair at 60°: f = 0, ωi·ĥ = 1/2
    let t = 60f64.to_radians();
    let r = m.eval(LAMBDA, 0.4, t, 0.4 + PI, t);
    let want = 0.2 / PI + 0.7 * n * schlick(f0, 0.5);
    assert!((r - want).abs() < 1e-12 * want, "{r} vs {want}");
    // light at 0°, viewer at 50° in the plane: f = sin 50°, ωi·ĥ = cos 25°
    let tv = 50f64.to_radians();
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, tv);
    let s = (1.0 + b * tv.sin().powi(2)).powf(-c);
    let want = 0.2 / PI + 0.7 * n * s * schlick(f0, 25f64.to_radians().cos());
    assert!((r - want).abs() < 1e-12 * want, "{r} vs {want}");
    // retro pair 40°/40°: ωi + ωv = 2ωi, f = 2 sin 40°, ωi·ĥ = 1
    let t = 40f64.to_radians();
    let r = m.eval(LAMBDA, 0.0, t, 0.0, t);
    let want = 0.2 / PI + 0.7 * n * (1.0 + b * 4.0 * t.sin().powi(2)).powf(-c) * f0;
    assert!((r - want).abs() < 1e-12 * want, "{r} vs {want}");
    assert!(LowAbc::new(0.1.into(), 0.1.into(), 0.0, 1.0, 0.1.into()).is_err());
    assert!(LowAbc::new(0.1.into(), 0.1.into(), 1.0, 0.0, 0.1.into()).is_err());
}

#[test]
fn reciprocity_extremes_and_batch() {
    for (b, c) in [(1e-3, 0.05), (10.0, 1.0), (1e6, 3.0), (1e12, 100.0)] {
        for f0 in [0.0, 1.0] {
            let m = abc(0.25, 0.6, b, c, f0);
            check_reciprocal(&m);
            check_extremes(&m);
            check_batch(&m);
            check_json(&m);
        }
    }
}

#[test]
fn eval_goes_through_the_fitters_bases() {
    let m = LowAbc::new(0.1.into(), 0.5.into(), 300.0, 0.9, 0.2.into()).unwrap();
    let p = LowAbc::prepare(&(), &[300.0, 0.9]);
    let pairs = random_pairs(3, 500);
    for k in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(k), pairs.wv(k));
        let want = if wi.z > 0.0 && wv.z > 0.0 {
            let [a, b] = LowAbc::lobe(&(), &LowAbc::geom(&(), wi, wv), &p);
            0.1 / PI + 0.5 * (a + 0.2 * b)
        } else {
            0.0
        };
        assert_eq!(m.eval_dir(LAMBDA, wi, wv), want);
    }
}

#[test]
fn analytic_gradient_matches_differences() {
    let pairs = random_pairs(21, 400);
    for shape in [[50.0, 1.2], [2e4, 0.7], [0.3, 1.0 + 1e-6], [1e6, 4.0]] {
        let at = |s: [f64; 2], g: &<LowAbc as FitModel>::Geom| {
            LowAbc::lobe(&(), g, &LowAbc::prepare(&(), &s))
        };
        for k in 0..pairs.len() {
            let (wi, wv) = (pairs.wi(k), pairs.wv(k));
            if wi.z <= 0.0 || wv.z <= 0.0 {
                continue;
            }
            let g = LowAbc::geom(&(), wi, wv);
            let mut grad = [[0.0; 2]; 2];
            let v = LowAbc::lobe_grad(&(), &g, &shape, &mut grad);
            let h = 1e-6;
            for j in 0..2 {
                let (mut up, mut dn) = (shape, shape);
                up[j] *= f64::exp(h);
                dn[j] *= f64::exp(-h);
                let (a, b) = (at(up, &g), at(dn, &g));
                for part in 0..2 {
                    let d = (a[part] - b[part]) / (2.0 * h);
                    let scale = v[part].abs().max(1e-300) * (1.0 + shape[1] * 30.0);
                    assert!(
                        (grad[j][part] - d).abs() < 1e-5 * scale,
                        "{shape:?} j={j}: {} vs {d}",
                        grad[j][part]
                    );
                }
            }
        }
    }
}

#[test]
fn lobe_albedo_as_stated() {
    for (b, c, rows) in [
        (
            10.0f64,
            1.0,
            [(0.0, 1.0000), (45.0, 0.7958), (80.0, 0.5603)],
        ),
        (1000.0, 0.8, [(0.0, 1.0000), (45.0, 0.8662), (80.0, 0.5761)]),
        (1e5, 1.5, [(0.0, 1.0000), (45.0, 0.9977), (80.0, 0.9345)]),
    ] {
        let m = abc(0.0, 1.0, b, c, 1.0);
        check_albedo_table(&format!("low-abc B={b} C={c}"), 1e-8, &rows, |t| {
            lobe_albedo_h(&m, t, 0.5 / b.sqrt())
        });
    }
}

#[test]
fn round_trip_recovers_the_parameters() {
    for (rd, rs, b, c, f0, samples) in [
        (0.3, 0.5, 50.0, 1.2, 0.1, 20_000),
        (0.1, 0.8, 2e4, 0.7, 0.5, 60_000),
    ] {
        let truth = abc(rd, rs, b, c, f0);
        round_trip(
            &truth,
            ModelKind::LowAbc,
            samples,
            &FitConfig::default(),
            &[("rho_d", rd), ("rho_s", rs), ("b", b), ("c", c), ("f0", f0)],
        );
    }
}
