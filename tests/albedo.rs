//! `brdfkit::albedo`: the directional albedo of any Brdf against closed forms
//! and independent references; the stated error bound must cover the true
//! error and be small.

use brdfkit::albedo::{directional_albedo, AlbedoTable};
use brdfkit::{Brdf, Material};
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI};

const LAMBDA: f64 = 550.0;

/// Asserts |a − exact| ≤ bound and bound ≤ `max_bound`.
fn check(what: &str, brdf: &dyn Brdf, theta_i: f64, exact: f64, max_bound: f64) {
    let a = directional_albedo(brdf, LAMBDA, theta_i);
    let err = (a.value - exact).abs();
    assert!(
        err <= a.error.max(1e-14),
        "{what} at θi = {theta_i}: {} vs exact {exact}: error {err:e} exceeds the bound {:e}",
        a.value,
        a.error
    );
    assert!(
        a.error <= max_bound,
        "{what} at θi = {theta_i}: bound {:e} > {max_bound:e}",
        a.error
    );
}

fn mat(model: &str, params: &str) -> Material {
    Material::from_args(model, params).unwrap()
}

#[test]
fn lambert_is_rho_d_exactly() {
    let m = mat("lambert", "rho_d=0.37");
    for t in [0.0, 0.5, 1.0, 1.4, 1.55] {
        check("lambert", &m, t, 0.37, 1e-9);
    }
}

#[test]
fn energy_mirror_phong_at_normal_incidence_is_rho_d_plus_rho_s() {
    for f in [1.0, 10.0, 1000.0, 1e6, 1e8] {
        let m = mat("phong", &format!("rho_d=0.25,rho_s=0.6,f={f}"));
        check(&format!("phong f={f}"), &m, 0.0, 0.85, 1e-8);
    }
}

#[test]
fn sharp_phong_at_oblique_incidence() {
    // the lobe cap α < π/2 − θi is all above the horizon where cos^f is
    // not ~0, and there the unclipped albedo is exactly cos θr = cos θi
    for f in [1e4, 1e6] {
        for t in [0.5f64, 1.0, 1.3] {
            let m = mat("phong", &format!("rho_d=0.1,rho_s=0.8,f={f}"));
            check(&format!("phong f={f}"), &m, t, 0.1 + 0.8 * t.cos(), 1e-8);
        }
    }
}

/// Ward–Dür written plainly: ρs·exp(−tan²θh/α²)/(4πα² cos θi cos θv).
struct WardDuer {
    alpha: f64,
}

impl Brdf for WardDuer {
    fn eval_dir(&self, _l: f64, wi: DVec3, wv: DVec3) -> f64 {
        if wi.z <= 0.0 || wv.z <= 0.0 {
            return 0.0;
        }
        let h = (wi + wv).normalize();
        let t2 = (1.0 - h.z * h.z) / (h.z * h.z);
        let a2 = self.alpha * self.alpha;
        (-t2 / a2).exp() / (4.0 * PI * a2 * wi.z * wv.z)
    }
}

/// Ward–Dür at normal incidence: (1/α²)∫₀¹ e^{−t/α²}/(1+t)² dt (t = tan²θh,
/// ωv = 2(n·h)h − n reaches the horizon at θh = π/4). With s = t/α² it is
/// ∫₀^{1/α²} e^{−s}/(1 + α²s)² ds, integrated here by Simpson on [0, 60]
/// (the tail beyond is below e^{−60}).
fn ward_duer_normal(alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let top = (1.0 / a2).min(60.0);
    let n = 200_000;
    let h = top / n as f64;
    let f = |s: f64| (-s).exp() / (1.0 + a2 * s).powi(2);
    let mut sum = f(0.0) + f(top);
    for k in 1..n {
        sum += f(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

#[test]
fn ward_duer_sharp_lobe_against_a_1d_reference() {
    for alpha in [1e-3, 0.05, 0.3] {
        let exact = ward_duer_normal(alpha);
        check(
            &format!("ward-duer α={alpha}"),
            &WardDuer { alpha },
            0.0,
            exact,
            1e-7,
        );
    }
    // the reference itself: 1 − 2α² + O(α⁴) for small α
    assert!((ward_duer_normal(1e-3) - (1.0 - 2e-6)).abs() < 1e-10);
}

/// GGX's weak white furnace (Heitz 2014): D(h)·G1(ωi)/(4 cos θi cos θv).
/// Over all microfacet normals it integrates to 1; at normal incidence ωv is
/// above the horizon exactly for θh < π/4, and GGX's projected-area CDF
/// tan²θ/(α² + tan²θ) there gives the albedo 1/(1 + α²). Written plainly.
struct GgxWeakFurnace {
    alpha: f64,
}

impl Brdf for GgxWeakFurnace {
    fn eval_dir(&self, _l: f64, wi: DVec3, wv: DVec3) -> f64 {
        if wi.z <= 0.0 || wv.z <= 0.0 {
            return 0.0;
        }
        let h = (wi + wv).normalize();
        let a2 = self.alpha * self.alpha;
        let c2 = h.z * h.z;
        let d = a2 / (PI * (c2 * (a2 - 1.0) + 1.0).powi(2));
        let tan2 = (1.0 - wi.z * wi.z) / (wi.z * wi.z);
        let g1 = 2.0 / (1.0 + (1.0 + a2 * tan2).sqrt());
        d * g1 / (4.0 * wi.z * wv.z)
    }
}

#[test]
fn ggx_weak_white_furnace_at_normal_incidence() {
    for alpha in [1e-3, 0.02, 0.2, 0.8] {
        check(
            &format!("ggx weak furnace α={alpha}"),
            &GgxWeakFurnace { alpha },
            0.0,
            1.0 / (1.0 + alpha * alpha),
            1e-7,
        );
    }
    // at oblique incidence the same lobe against the half-vector reference
    for alpha in [0.1, 0.4] {
        for t in [0.6, 1.2] {
            let b = GgxWeakFurnace { alpha };
            let a = directional_albedo(&b, LAMBDA, t);
            let r = half_vector_albedo(&b, t, 1500);
            assert!(
                (a.value - r).abs() < 2e-5,
                "α={alpha} θi={t}: {} vs {r}",
                a.value
            );
            assert!(a.error < 1e-6, "{}", a.error);
        }
    }
}

/// An independent reference for a microfacet BRDF: the integral over half
/// vectors, ωv = 2(ωi·h)h − ωi, dωv = 4(ωi·h) dωh, on a plain dense product
/// rule in (θh, φh) with θh = (π/2)·s², midpoint in s and φh.
fn half_vector_albedo(brdf: &dyn Brdf, theta_i: f64, n: usize) -> f64 {
    let wi = DVec3::new(theta_i.sin(), 0.0, theta_i.cos());
    let mut sum = 0.0;
    let (ds, dp) = (1.0 / n as f64, 2.0 * PI / (2 * n) as f64);
    for a in 0..n {
        let s = (a as f64 + 0.5) * ds;
        let th = FRAC_PI_2 * s * s;
        let dth = FRAC_PI_2 * 2.0 * s * ds;
        for b in 0..2 * n {
            let ph = (b as f64 + 0.5) * dp;
            let h = DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
            let ih = wi.dot(h);
            if ih <= 0.0 {
                continue;
            }
            let wv = 2.0 * ih * h - wi;
            if wv.z <= 0.0 {
                continue;
            }
            sum += brdf.eval_dir(LAMBDA, wi, wv) * wv.z * 4.0 * ih * th.sin() * dth * dp;
        }
    }
    sum
}

#[test]
fn cook_torrance_ggx_white_furnace_against_half_vector_quadrature() {
    for m in [0.1, 0.3, 0.7] {
        let ct = mat(
            "cook-torrance",
            &format!("rho_d=0,rho_s=1,m={m},f0=1,d=ggx,g=smith"),
        );
        for t in [0.0, 0.7, 1.3] {
            let a = directional_albedo(&ct, LAMBDA, t);
            let r = half_vector_albedo(&ct, t, 1500);
            // the plain midpoint reference is good to ~1e-5 at these widths
            assert!(
                (a.value - r).abs() < 2e-5 + a.error,
                "m={m} θi={t}: {} ± {} vs {r}",
                a.value,
                a.error
            );
            assert!(a.error < 1e-6, "m={m} θi={t}: bound {}", a.error);
            // masking loses energy: below 1
            assert!(a.value < 1.0, "{}", a.value);
        }
    }
}

#[test]
fn table_notes_energy_creation() {
    // the raw halfway Phong with no normalisation and f = 1 creates energy
    let m = mat(
        "phong",
        "rho_d=0.9:0.1:0.1,rho_s=1,f=1,lobe=halfway,norm=none",
    );
    let t = AlbedoTable::of_material(&m, &[0.0, 30.0, 60.0, 80.0]);
    assert_eq!(t.channels, ["r", "g", "b"]);
    assert_eq!(t.rows.len(), 4);
    assert!(!t.notes.is_empty());
    assert!(
        t.notes.iter().any(|n| n.contains("channel r")),
        "{:?}",
        t.notes
    );
    let ok = mat("phong", "rho_d=0.3,rho_s=0.5,f=100");
    let t = AlbedoTable::of_material(&ok, &[0.0, 30.0, 60.0, 80.0]);
    assert!(t.notes.is_empty(), "{:?}", t.notes);
    assert_eq!(t.channels, ["value"]);
    assert!((t.rows[0].albedo[0] - 0.8).abs() < 1e-8);
}
