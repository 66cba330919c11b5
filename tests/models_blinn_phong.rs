//! Blinn–Phong with Ngan's normalisation: closed forms, reciprocity, the
//! extremes, batch = per call, the lobe albedo of the doc comment, and a
//! noiseless round trip through the fitter.

mod common;

use brdfkit::fit::FitConfig;
use brdfkit::models::{BlinnPhong, ModelKind};
use brdfkit::{Brdf, Material};
use common::*;
use std::f64::consts::PI;

fn bp(rd: f64, rs: f64, n: f64) -> Material {
    Material::from_args("blinn-phong", &format!("rho_d={rd},rho_s={rs},n={n}")).unwrap()
}

#[test]
fn closed_forms() {
    let m = bp(0.2, 0.7, 20.0);
    let norm = 22.0 / (2.0 * PI);
    // ωi = ωv = n: ĥ = n, cos θh = 1.
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
    assert!((r - (0.2 / PI + 0.7 * norm)).abs() < 1e-13);
    // light at 0°, viewer at 60° in the plane: θh = 30°.
    let t = 60f64.to_radians();
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, t);
    let want = 0.2 / PI + 0.7 * norm * (PI / 6.0).cos().powi(20);
    assert!((r - want).abs() < 1e-13 * want, "{r} vs {want}");
    // 40°/40° mirror pair at any φ: θh = 0.
    let t = 40f64.to_radians();
    let r = m.eval(LAMBDA, 1.1, t, 1.1 + PI, t);
    assert!((r - (0.2 / PI + 0.7 * norm)).abs() < 1e-12);
    // retro pair 40°/40° same φ: ĥ = ωi, θh = 40°.
    let r = m.eval(LAMBDA, 0.3, t, 0.3, t);
    let want = 0.2 / PI + 0.7 * norm * t.cos().powi(20);
    assert!((r - want).abs() < 1e-13 * want.max(1.0));
    // not phong lobe=halfway norm=energy: that one's factor is (n+8)/(8π)
    let ph = Material::from_args("phong", "rho_d=0,rho_s=1,f=20,lobe=halfway").unwrap();
    let b = bp(0.0, 1.0, 20.0);
    let (x, y) = (
        b.eval(LAMBDA, 0.0, 0.3, 2.0, 0.5),
        ph.eval(LAMBDA, 0.0, 0.3, 2.0, 0.5),
    );
    assert!((x / y - (22.0 / (2.0 * PI)) / (28.0 / (8.0 * PI))).abs() < 1e-12);
    assert!(BlinnPhong::new(0.1.into(), 0.1.into(), 0.99).is_err());
}

#[test]
fn reciprocity_extremes_and_batch() {
    for n in [1.0, 10.0, 1e4, 1e6] {
        let m = bp(0.25, 0.6, n);
        check_reciprocal(&m);
        check_extremes(&m);
        check_batch(&m);
        check_json(&m);
    }
    // n = 10⁶ at the peak and just off it: finite, the peak exact
    let m = bp(0.0, 1.0, 1e6);
    let r = m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
    assert!((r - (1e6 + 2.0) / (2.0 * PI)).abs() < 1e-9 * r);
    assert_eq!(m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.5), 0.0);
}

#[test]
fn eval_goes_through_the_fitters_bases() {
    use brdfkit::bases::FitModel;
    let b = BlinnPhong::new(0.1.into(), 0.5.into(), 70.0).unwrap();
    let pairs = random_pairs(3, 500);
    let p = BlinnPhong::prepare(&(), &[70.0]);
    for k in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(k), pairs.wv(k));
        let want = if wi.z > 0.0 && wv.z > 0.0 {
            0.1 / PI + 0.5 * BlinnPhong::lobe(&(), &BlinnPhong::geom(&(), wi, wv), &p)[0]
        } else {
            0.0
        };
        assert_eq!(b.eval_dir(LAMBDA, wi, wv), want);
    }
}

#[test]
fn lobe_albedo_as_stated() {
    for (n, rows) in [
        (10.0_f64, [(0.0, 2.8661), (45.0, 1.7396), (80.0, 0.5054)]),
        (100.0, [(0.0, 3.8462), (45.0, 1.9615), (80.0, 0.1902)]),
        (1000.0, [(0.0, 3.9841), (45.0, 1.9960), (80.0, 0.1279)]),
    ] {
        let m = bp(0.0, 1.0, n);
        // independent: at normal incidence θh = θv/2 exactly, so the albedo is
        // (n + 2)·∫₀^{π/2} cosⁿ(θ/2) cos θ sin θ dθ, a 1-D integral
        let rule = gauss_legendre(20);
        let one_d = (n + 2.0)
            * composite(&rule, 0.0, PI / 2.0, 64, |t| {
                (t / 2.0).cos().powf(n) * t.cos() * t.sin()
            });
        assert!((one_d - rows[0].1).abs() < 5e-5, "{n}: {one_d}");
        check_albedo_table(&format!("blinn-phong n={n}"), 1e-8, &rows, |t| {
            lobe_albedo_h(&m, t, 1.0 / f64::sqrt(n))
        });
    }
}

#[test]
fn round_trip_recovers_the_parameters() {
    for (rd, rs, n, samples) in [(0.3, 0.5, 40.0, 20_000), (0.1, 0.8, 2e4, 60_000)] {
        let truth = bp(rd, rs, n);
        round_trip(
            &truth,
            ModelKind::BlinnPhong,
            samples,
            &FitConfig::default(),
            &[("rho_d", rd), ("rho_s", rs), ("n", n)],
        );
    }
}
