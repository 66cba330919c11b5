//! One isotropic Lafortune lobe: the literal formula (independent
//! reference), the direction parameterisation, reciprocity, the extremes
//! (n → 10⁶ where bbm's literal form is NaN), batch = per call, the lobe
//! albedo of the doc comment, and noiseless round trips through the
//! fitter's 2-D search (ψ, n).

mod common;

use brdfkit::bases::FitModel;
use brdfkit::fit::FitConfig;
use brdfkit::models::{Lafortune, ModelKind};
use brdfkit::{Brdf, Material};
use common::*;
use glam::DVec3;
use std::f64::consts::PI;

fn laf(rd: f64, rs: f64, cxy: f64, cz: f64, n: f64) -> Material {
    Material::from_args(
        "lafortune",
        &format!("rho_d={rd},rho_s={rs},cxy={cxy},cz={cz},n={n}"),
    )
    .unwrap()
}

/// The published formula written literally (fine for moderate n).
fn literal(rd: f64, rs: f64, cxy: f64, cz: f64, n: f64, wi: DVec3, wv: DVec3) -> f64 {
    if wi.z <= 0.0 || wv.z <= 0.0 {
        return 0.0;
    }
    let g = cxy * (wi.x * wv.x + wi.y * wv.y) + cz * wi.z * wv.z;
    rd / PI
        + rs * (n + 2.0) / (2.0 * PI * (cz * cz).max(cxy * cxy).powf(n / 2.0)) * g.max(0.0).powf(n)
}

#[test]
fn equals_the_literal_formula() {
    let pairs = random_pairs(9, 3000);
    for (cxy, cz, n) in [
        (-1.0, 1.0, 10.0),
        (-0.8, 0.6, 25.0),
        (-1.3, 0.9, 60.0),
        (0.7, 1.1, 8.0),
        (-2.0, 0.5, 3.0),
    ] {
        let m = laf(0.2, 0.6, cxy, cz, n);
        for k in 0..pairs.len() {
            let (wi, wv) = (pairs.wi(k), pairs.wv(k));
            let want = literal(0.2, 0.6, cxy, cz, n, wi, wv);
            let got = m.eval_dir(LAMBDA, wi, wv);
            assert!(
                (got - want).abs() <= 1e-12 * want.max(1e-3),
                "{cxy} {cz} {n}: {got} vs {want}"
            );
        }
    }
    // (−1, 1) is Phong's mirror lobe
    let p = Material::from_args("phong", "rho_d=0.2,rho_s=0.6,f=33").unwrap();
    let l = laf(0.2, 0.6, -1.0, 1.0, 33.0);
    for k in 0..pairs.len() {
        let (a, b) = (
            p.eval_dir(LAMBDA, pairs.wi(k), pairs.wv(k)),
            l.eval_dir(LAMBDA, pairs.wi(k), pairs.wv(k)),
        );
        assert!((a - b).abs() <= 1e-12 * a.max(1e-3), "{a} vs {b}");
    }
}

#[test]
fn only_the_direction_of_the_coefficients_matters() {
    let a = laf(0.1, 0.5, -0.92, 0.89, 95.0);
    let b = laf(0.1, 0.5, -9.2, 8.9, 95.0);
    let psi = (-0.92f64).atan2(0.89);
    let c =
        Material::from_args("lafortune", &format!("rho_d=0.1,rho_s=0.5,psi={psi},n=95")).unwrap();
    let pairs = random_pairs(4, 1000);
    for k in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(k), pairs.wv(k));
        let x = a.eval_dir(LAMBDA, wi, wv);
        for y in [b.eval_dir(LAMBDA, wi, wv), c.eval_dir(LAMBDA, wi, wv)] {
            assert!((x - y).abs() <= 1e-12 * x.max(1e-3), "{x} vs {y}");
        }
    }
    // reported scaled to max(|Cxy|, |Cz|) = 1
    let Material::Lafortune(l) = &a else { panic!() };
    assert_eq!(l.cxy(), -1.0);
    assert!((l.cz() - 0.89 / 0.92).abs() < 1e-15);
    // JSON: cxy and cz, and back
    let j = serde_json::to_string(&a).unwrap();
    assert!(j.contains("\"cxy\":-1.0") && !j.contains("psi"), "{j}");
    let back: Material = serde_json::from_str(&j).unwrap();
    assert_eq!(back, a);
    // psi and cxy/cz together, one of cxy/cz alone, both 0: errors naming it
    for (p, key) in [
        ("rho_d=0.1,rho_s=0.5,psi=0.3,cxy=1,cz=1,n=5", "psi"),
        ("rho_d=0.1,rho_s=0.5,cxy=1,n=5", "cz"),
        ("rho_d=0.1,rho_s=0.5,n=5", "cxy"),
        ("rho_d=0.1,rho_s=0.5,cxy=0,cz=0,n=5", "cxy"),
        ("rho_d=0.1,rho_s=0.5,psi=4,n=5", "psi"),
    ] {
        let e = Material::from_args("lafortune", p).unwrap_err();
        assert!(e.to_string().contains(&format!("`{key}`")), "{p}: {e}");
    }
    // a fit refuses a fixed cxy/cz and names psi
    let e = FitConfig::with_fixed(ModelKind::Lafortune, "cxy=-1,cz=1")
        .and_then(|c| brdfkit::fit::validate(ModelKind::Lafortune, &c));
    assert!(e.is_err_and(|e| e.to_string().contains("psi")));
}

#[test]
fn reciprocity_extremes_and_batch() {
    for (cxy, cz) in [(-1.0, 1.0), (-1.0, 0.7), (0.5, 1.0), (-0.3, -1.0)] {
        for n in [1.0, 10.0, 1e4, 1e6] {
            let m = laf(0.25, 0.6, cxy, cz, n);
            check_reciprocal(&m);
            check_extremes(&m);
            check_batch(&m);
            check_json(&m);
        }
    }
    // n = 10⁶ in the generalised mirror direction with |Cxy| = |Cz|: finite,
    // the peak (n + 2)/(2π) (the literal form gives 0·∞ = NaN here)
    let m = laf(0.0, 1.0, -1.0, 1.0, 1e6);
    let t = 0.7;
    let r = m.eval(LAMBDA, 0.0, t, PI, t);
    assert!((r - (1e6 + 2.0) / (2.0 * PI)).abs() < 1e-6 * r, "{r}");
    assert!(literal(0.0, 1.0, -1.0, 1.0, 1e6, dir(t, 0.0), dir(t, PI)).is_finite());
    let lit = literal(0.0, 1.0, -1.5, 1.5, 1e6, dir(t, 0.0), dir(t, PI));
    assert!(lit.is_nan(), "the literal form: {lit}");
    let r = laf(0.0, 1.0, -1.5, 1.5, 1e6).eval(LAMBDA, 0.0, t, PI, t);
    assert!((r - (1e6 + 2.0) / (2.0 * PI)).abs() < 1e-6 * r, "{r}");
}

#[test]
fn eval_goes_through_the_fitters_bases() {
    let psi = 1.0f64.atan2(-0.6) - PI / 2.0; // some direction with Cz > 0
    let m = Lafortune::from_angle(0.1.into(), 0.5.into(), psi, 40.0).unwrap();
    let p = Lafortune::prepare(&(), &[psi, 40.0]);
    let pairs = random_pairs(3, 500);
    for k in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(k), pairs.wv(k));
        let want = if wi.z > 0.0 && wv.z > 0.0 {
            0.1 / PI + 0.5 * Lafortune::lobe(&(), &Lafortune::geom(&(), wi, wv), &p)[0]
        } else {
            0.0
        };
        assert_eq!(m.eval_dir(LAMBDA, wi, wv), want);
    }
}

#[test]
fn reach_bounds_the_lobe_for_every_direction() {
    // the fitter skips pairs by reach·n: the bound lobe ≤ N·e^(−n·reach)
    // must hold whatever ψ
    let pairs = random_pairs(17, 2000);
    for k in 0..pairs.len() {
        let (wi, wv) = (pairs.wi(k), pairs.wv(k));
        if wi.z <= 0.0 || wv.z <= 0.0 {
            continue;
        }
        let g = Lafortune::geom(&(), wi, wv);
        let reach = Lafortune::reach(&(), &g);
        for i in 0..=40 {
            let psi = -PI + 2.0 * PI * i as f64 / 40.0;
            for n in [1.0, 30.0, 1e3] {
                let v = Lafortune::lobe(&(), &g, &Lafortune::prepare(&(), &[psi, n]))[0];
                let bound = (n + 2.0) / (2.0 * PI) * (-n * reach).exp();
                assert!(v <= bound * (1.0 + 1e-12), "ψ={psi} n={n}: {v} > {bound}");
            }
        }
    }
    assert_eq!(Lafortune::sharpness(&(), &[0.3, 77.0]), 77.0);
}

#[test]
fn analytic_gradient_matches_differences() {
    let pairs = random_pairs(21, 400);
    for shape in [[-0.7, 30.0], [-1.1, 12.0], [0.4, 5.0], [-0.2, 300.0]] {
        for k in 0..pairs.len() {
            let (wi, wv) = (pairs.wi(k), pairs.wv(k));
            if wi.z <= 0.0 || wv.z <= 0.0 {
                continue;
            }
            let g = Lafortune::geom(&(), wi, wv);
            let mut grad = [[0.0; 2]; 2];
            let v = Lafortune::lobe_grad(&(), &g, &shape, &mut grad);
            let h = 1e-6;
            let at = |s: [f64; 2]| Lafortune::lobe(&(), &g, &Lafortune::prepare(&(), &s))[0];
            let d_psi = (at([shape[0] + h, shape[1]]) - at([shape[0] - h, shape[1]])) / (2.0 * h);
            let d_ln_n = (at([shape[0], shape[1] * h.exp()])
                - at([shape[0], shape[1] * (-h).exp()]))
                / (2.0 * h);
            let scale = v[0].abs().max(1e-6) * shape[1];
            assert!(
                (grad[0][0] - d_psi).abs() < 1e-5 * scale,
                "{shape:?}: {} vs {d_psi}",
                grad[0][0]
            );
            assert!(
                (grad[1][0] - d_ln_n).abs() < 1e-5 * scale,
                "{shape:?}: {} vs {d_ln_n}",
                grad[1][0]
            );
        }
    }
}

#[test]
// 0.7071 is a quadrature value (≈ cos 45° for a sharp lobe), not 1/√2 itself
#[allow(clippy::approx_constant)]
fn lobe_albedo_as_stated() {
    for (cxy, cz, n, rows) in [
        (
            -1.0,
            1.0,
            10.0f64,
            [(0.0, 1.0000), (45.0, 0.7074), (80.0, 0.2281)],
        ),
        (
            -1.0,
            1.0,
            100.0,
            [(0.0, 1.0000), (45.0, 0.7071), (80.0, 0.1752)],
        ),
        (
            -1.0,
            0.9,
            100.0,
            [(0.0, 0.0000), (45.0, 0.0045), (80.0, 0.1194)],
        ),
    ] {
        let m = laf(0.0, 1.0, cxy, cz, n);
        check_albedo_table(
            &format!("lafortune ({cxy}, {cz}) n={n}"),
            1e-8,
            &rows,
            |t| {
                let wi = dir(t.to_radians(), 0.0);
                let axis = DVec3::new(cxy * wi.x, cxy * wi.y, cz * wi.z).normalize();
                albedo(m.as_brdf(), wi, axis, 1.0 / n.sqrt())
            },
        );
    }
}

#[test]
fn round_trip_recovers_the_parameters() {
    // forward near-mirror, forward towards grazing (|Cxy| > Cz), retro
    for (cxy, cz, n, samples) in [
        (-1.0, 0.93, 40.0, 20_000),
        (-1.0, 0.8, 300.0, 60_000),
        (0.6, 1.0, 15.0, 20_000),
    ] {
        let truth = laf(0.2, 0.6, cxy, cz, n);
        let r = round_trip(
            &truth,
            ModelKind::Lafortune,
            samples,
            &FitConfig::default(),
            &[
                ("rho_d", 0.2),
                ("rho_s", 0.6),
                ("cxy", cxy),
                ("cz", cz),
                ("n", n),
            ],
        );
        assert!(r.converged, "{:?}", r.params);
    }
}
